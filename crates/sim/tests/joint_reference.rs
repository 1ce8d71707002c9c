//! Desired joint motion of the paper arm: closed-loop IK on the path, and twist integration.
#![allow(missing_docs)]

use dualarm_model::ik::{IkSettings, pose_error, solve};
use dualarm_model::{JointVector, Pose, Twist};
use dualarm_sim::Scenario;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::arm::left_arm;
use dualarm_sim::setup::object::object_model;
use dualarm_sim::trajectory::Path;
use dualarm_vdc_core::joint_reference::{JointReference, RedundancySettings};
use nalgebra::{Rotation3, Vector3};

fn settings() -> RedundancySettings {
    RedundancySettings {
        weights: JointVector::repeat(1.0),
        damping_threshold: 0.05,
        damping_max: 0.02,
        posture_gain: 1.0,
        pose_gain: 20.0,
    }
}

#[test]
fn closed_loop_ik_keeps_the_flange_on_the_paper_path() {
    let s = Scenario::load("paper").unwrap();
    let arm = left_arm(&s.spec).unwrap();
    let grasp = object_model(&s.spec.object).unwrap().grasp_left;
    let path = Path::from_spec(&s.spec.trajectory).unwrap();
    let target = |t: f64| {
        let p = path.at(t);
        (
            Pose::new(Rotation3::identity(), p.position).compose(&grasp),
            p.velocity,
        )
    };
    let q0 = solve(
        &arm.model,
        &target(0.0).0,
        &arm.posture,
        &arm.posture,
        &IkSettings::default(),
    )
    .unwrap();
    let mut r = JointReference::at(&q0);
    let dt = 1e-3;
    let (mut worst, mut residual): (f64, f64) = (0.0, 0.0);
    for k in 0..12_000 {
        let t = k as f64 * dt;
        let (pose, v) = target(t);
        // The flange origin moves with {O}: the object does not rotate, so its twist is pure v.
        let twist = Twist::new(v.x, v.y, v.z, 0.0, 0.0, 0.0);
        r.track_pose(&arm.model, &pose, &twist, &q0, &settings(), dt);
        residual = residual.max(r.residual);
        let e = pose_error(&target(t + dt).0, &arm.model.flange_pose(&r.q));
        if t > 2.1 {
            worst = worst.max(e.norm());
        }
    }
    println!(
        "closed-loop IK: largest pose error after the start {worst:.2e}, largest residual {residual:.2e}"
    );
    assert!(worst < 1e-5, "pose error {worst:e}");
    assert!(residual < 1e-9, "the arm realises the commanded twist");
}

#[test]
fn twist_integration_moves_the_flange_by_the_twist() {
    let s = Scenario::load("paper").unwrap();
    let arm = left_arm(&s.spec).unwrap();
    let grasp = object_model(&s.spec.object).unwrap().grasp_left;
    let q0 = solve(
        &arm.model,
        &Setup::build(&s)
            .unwrap()
            .path()
            .start_pose()
            .compose(&grasp),
        &arm.posture,
        &arm.posture,
        &IkSettings::default(),
    )
    .unwrap();
    let start = arm.model.flange_pose(&q0);
    let mut r = JointReference::at(&q0);
    let v_flange = Twist::new(0.02, -0.01, 0.03, 0.0, 0.0, 0.0);
    for _ in 0..1000 {
        r.follow_twist(&arm.model, &v_flange, &q0, &settings(), 1e-3);
    }
    let end = arm.model.flange_pose(&r.q);
    // Pure translation in flange axes, constant orientation: displacement = R v t.
    let expect = start.translation + start.rotation * Vector3::new(0.02, -0.01, 0.03);
    let err = (end.translation - expect).norm();
    println!("twist integration: {err:.2e} m after 1 s");
    assert!(err < 1e-4, "{err:e} m");
    assert!((end.rotation.inverse() * start.rotation).angle() < 1e-4);
}
