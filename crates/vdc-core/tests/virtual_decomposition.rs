//! Two computations of the same physics: with exact parameters and V_r = V, the VDC backward
//! recursion of required forces (regressor, U transforms, virtual power at every joint, the cylinder
//! bodies included) gives the joint torques of the inverse dynamics (Σ Jᵀ(M a + C V + G)).
#![allow(missing_docs)]

#[path = "../../model/tests/common/mod.rs"]
mod common;
use common::{Rng, random_arm};
use dualarm_model::arm_model::BODIES;
use dualarm_model::arm_model::{ArmModel, BodyFrames};
use dualarm_model::regressor::Parameters;
use dualarm_model::spatial::Twist;
use dualarm_model::{JointVector, Wrench};
use dualarm_vdc_core::virtual_decomposition::{backward_recursion, required_net_forces};
use nalgebra::{Matrix6, Vector6};

/// Eq. (21)'s required net forces and adaptation signals of every body, as new arrays.
fn net_forces(
    arm: &ArmModel,
    frames: &BodyFrames,
    twist: &[Twist; BODIES],
    required: &[Twist; BODIES],
    rate: &[Twist; BODIES],
    theta: &[Parameters; BODIES],
    gains: &[Vector6<f64>; BODIES],
) -> ([Wrench; BODIES], [Parameters; BODIES]) {
    let mut out = ([Wrench::zeros(); BODIES], [Parameters::zeros(); BODIES]);
    required_net_forces(
        arm, frames, twist, required, rate, theta, gains, &mut out.0, &mut out.1,
    );
    out
}

#[test]
fn vdc_recursion_with_exact_parameters_is_the_inverse_dynamics() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let mut rng = Rng(seed + 30);
        let (q, qd, qdd) = (rng.joints(1.5), rng.joints(1.0), rng.joints(2.0));
        let m = arm.motion(&q, &qd, &qdd);
        let theta = arm.bodies().map(|b| b.inertia.parameters());
        let gains = [nalgebra::Vector6::repeat(5.0); BODIES];
        let f = arm.frames(&q);
        let v = &m.tree.twist;
        let (net, _) = net_forces(&arm, &f, v, v, &m.tree.accel, &theta, &gains);
        let tip = Wrench::new(120.0, -40.0, 900.0, 30.0, -15.0, 60.0);
        let vdc = backward_recursion(&arm, &f, &net, &tip);
        let id =
            arm.inverse_dynamics(&q, &qd, &qdd, true) + arm.jacobian_flange(&q).transpose() * tip;
        assert!(
            (vdc - id).norm() < 1e-9 * id.norm(),
            "seed {seed}: {vdc:?} vs {id:?}"
        );
    }
}

/// Changing one body's required twist by δ changes its required net force by (C(ω) + K) δ (the
/// regressor is linear in V_r) and its adaptation signal by Yᵀ δ; no other body changes.
#[test]
fn required_net_forces_are_linear_in_the_required_twist() {
    let arm = random_arm(3);
    let mut rng = Rng(8);
    let (q, qd) = (rng.joints(1.5), rng.joints(1.0));
    let m = arm.motion(&q, &qd, &JointVector::zeros());
    let theta = arm.bodies().map(|b| b.inertia.parameters());
    let gains = [nalgebra::Vector6::repeat(7.0); BODIES];
    let delta = nalgebra::Vector6::new(0.0, 0.0, 0.01, 0.0, 0.02, 0.0);
    let mut required = m.tree.twist;
    required[4] += delta;
    let (f, twist) = (arm.frames(&q), &m.tree.twist);
    let (net, s) = net_forces(&arm, &f, twist, &required, &m.tree.accel, &theta, &gains);
    let (exact, s0) = net_forces(&arm, &f, twist, twist, &m.tree.accel, &theta, &gains);
    assert!(
        s0.iter().all(|s| s.norm() == 0.0),
        "no error, no adaptation"
    );
    let v = m.tree.twist[4];
    let omega = nalgebra::Vector3::new(v[3], v[4], v[5]);
    let expect = (arm.bodies()[4].inertia.coriolis_matrix(&omega)
        + Matrix6::from_diagonal(&gains[4]))
        * delta;
    assert!((net[4] - exact[4] - expect).norm() < 1e-12 * expect.norm());
    for b in (0..BODIES).filter(|&b| b != 4) {
        assert_eq!(net[b], exact[b]);
        assert_eq!(s[b].norm(), 0.0);
    }
    assert!(s[4].norm() > 0.0);
}

/// The controller's one-pass recursion of twists and required twists agrees with the forward pass
/// with Jacobians: V = J q̇ and V_r = J q̇_r for every body; its frames are the forward pass's
/// poses, bit for bit.
#[test]
#[allow(clippy::needless_range_loop)]
fn one_pass_velocities_match_the_body_jacobians() {
    for seed in 1..4 {
        let arm = random_arm(seed);
        let mut rng = Rng(seed + 50);
        let (q, qd, qr) = (rng.joints(1.5), rng.joints(1.0), rng.joints(1.0));
        let m = arm.motion(&q, &qd, &JointVector::zeros());
        let frames = arm.frames(&q);
        let (twist, required) = arm.velocities(&frames, &qd, &qr);
        for b in 0..BODIES {
            let vr = m.tree.jacobian[b] * qr;
            assert!((twist[b] - m.tree.twist[b]).norm() < 1e-12 * (1.0 + m.tree.twist[b].norm()));
            assert!(
                (required[b] - vr).norm() < 1e-12 * (1.0 + vr.norm()),
                "seed {seed} body {b}"
            );
        }
        assert_eq!(frames.pose, m.tree.pose);
        assert_eq!(frames.local, m.tree.local);
        assert_eq!(frames.triangles, m.triangles);
        // The links-only flange kinematics of the IK agree with the full forward pass, and the
        // tick's, from the frames of its forward recursion, are theirs to the bit.
        let (pose, jacobian) = arm.flange_kinematics(&q);
        assert_eq!(arm.flange_kinematics_at(&frames), (pose, jacobian));
        assert!((jacobian - arm.jacobian_flange(&q)).norm() < 1e-12 * jacobian.norm());
        let full = arm.flange_pose(&q);
        assert!((pose.translation - full.translation).norm() < 1e-12);
        assert!((pose.rotation.matrix() - full.rotation.matrix()).norm() < 1e-12);
    }
}

/// Virtual power flows (docs/theory.md §1.8): for any required and actual motions (V_r = J q̇_r, V = J q̇)
/// and any required and actual net forces, the flows at all cuts sum to zero: the bodies' net
/// virtual powers Σ_b (V_r,b − V_b)ᵀ (F*_r,b − F*_b) equal what the joints and the tip pass on,
/// (q̇_r − q̇)ᵀ (τ_r − τ) + (V_r,F − V_F)ᵀ (F_r,tip − F_tip), with τ and the tip's share from the
/// backward recursion. Each body's power is the difference of the flows at its two cuts.
#[test]
fn virtual_power_flows_of_all_cuts_sum_to_zero() {
    for seed in 1..6 {
        let arm = random_arm(seed);
        let mut rng = Rng(seed + 70);
        let (q, qd, qr) = (rng.joints(1.5), rng.joints(1.0), rng.joints(1.0));
        let frames = arm.frames(&q);
        let (twist, required) = arm.velocities(&frames, &qd, &qr);
        let net_r: [Wrench; BODIES] =
            std::array::from_fn(|_| Wrench::from_fn(|_, _| 200.0 * (rng.joints(1.0)[0])));
        let net: [Wrench; BODIES] =
            std::array::from_fn(|_| Wrench::from_fn(|_, _| 200.0 * (rng.joints(1.0)[0])));
        let (tip_r, tip) = (
            Wrench::new(50.0, -20.0, 300.0, 10.0, 5.0, -8.0),
            Wrench::new(45.0, -25.0, 310.0, 12.0, 4.0, -9.0),
        );
        let body_power: f64 = (0..BODIES)
            .map(|b| (required[b] - twist[b]).dot(&(net_r[b] - net[b])))
            .sum();
        let tau_r = backward_recursion(&arm, &frames, &net_r, &tip_r);
        let tau = backward_recursion(&arm, &frames, &net, &tip);
        let j = arm.jacobian_flange(&q);
        let joint_power = (qr - qd).dot(&(tau_r - tau));
        let tip_power = (j * (qr - qd)).dot(&(tip_r - tip));
        let scale = joint_power.abs() + tip_power.abs() + body_power.abs();
        assert!(
            (body_power - (joint_power - tip_power)).abs() < 1e-10 * scale,
            "seed {seed}: bodies {body_power}, joints {joint_power}, tip {tip_power}"
        );
    }
}
