//! The single-arm VDC experiment (issue 4): closed-loop tracking, adaptation, goals.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::single_arm_run::SingleArmRun;

fn run(text: &str) -> SingleArmRun {
    let scenario = Scenario::from_toml(&format!("extends = \"single-arm-circle\"\n{text}"), None)
        .expect("scenario builds");
    let mut r = SingleArmRun::new(&scenario).expect("run builds");
    r.advance(usize::MAX);
    assert!(r.error().is_none(), "plant failed: {:?}", r.error());
    assert!(r.finished());
    r
}

/// Issue 4's goals, asserted with a margin: RMS position error 0.83 mm measured (goal 1 mm), the
/// maximum outside the velocity step 1.92 mm (goal 3 mm), the step window's 4.01 mm (reported),
/// payload estimate within 2.9 % (goal 5 %), no saturation (goal < 1 %).
#[test]
fn single_arm_circle_tracks_and_identifies_the_payload() {
    let r = run("");
    let m = r.metrics().unwrap();
    let payload = r.payload_mass_estimate();
    let error = (payload - r.payload_mass()).abs() / r.payload_mass();
    println!(
        "{m:#?}\npayload estimate {payload:.3} kg of {:.3} kg",
        r.payload_mass()
    );
    assert!(
        m.position_error_rms_m < 0.9e-3,
        "{}",
        m.position_error_rms_m
    );
    assert!(
        m.position_error_max_excl_step_m < 2.5e-3,
        "{}",
        m.position_error_max_excl_step_m
    );
    assert!(m.position_error_step_window_max_m < 5e-3);
    assert!(m.orientation_error_max_deg < 0.35);
    assert!(
        error < 0.04,
        "payload estimate off by {:.1} %",
        100.0 * error
    );
    assert!(m.valve_saturation_fraction < 0.01);
    // The estimate moved from its 0.9 x nominal start towards the truth.
    let start = r.log().row("payload_mass_estimate", 0).unwrap()[0];
    assert!(start < 0.9 * r.payload_mass() + 1e-6 && payload > start + 10.0);
}

/// With the plant's valve flow coefficients at 0.8 x the controller's nominal (the nominal 1.25 x
/// the truth), the cylinders' valve estimates move at least halfway to the truth in 12 s, and no
/// estimate moves the wrong way.
#[test]
fn valve_coefficients_adapt_towards_the_truth_in_the_arm() {
    let r = run("[controller.uncertainty]\nvalve_flow = 1.25\n");
    let s = r.controller_state();
    let log = r.log();
    let first = log.row("valve_estimates", 0).unwrap();
    let cylinders: Vec<usize> = r
        .controller()
        .model
        .cylinders
        .iter()
        .map(|c| c.joint)
        .collect();
    let mut halfway = 0;
    for (j, a) in s.actuators.iter().enumerate() {
        let ratio: Vec<f64> = (0..4)
            .map(|k| a.estimates.valve[k] / first[4 * j + k] * 1.25)
            .collect();
        println!("J{}: estimate / truth {:?}", j + 1, ratio);
        for &x in &ratio {
            assert!(
                x <= 1.25 + 1e-9,
                "an estimate moved away from the truth: {x}"
            );
            assert!(x > 0.9, "an estimate overshot far below the truth: {x}");
            if cylinders.contains(&j) && x <= 1.125 {
                halfway += 1;
            }
        }
    }
    // Measured: 9 of the cylinders' 12 edges; the vanes' estimates move by less than 2 % with
    // their scenario gains (README, "Adaptation").
    println!("cylinder edges at least halfway: {halfway} of 12");
    assert!(halfway >= 9, "{halfway}");
}

/// Virtual power flows along a real closed-loop run (notes §1.8): at every tick, with the
/// controller's required twists V_r,b = J_b q̇_r and required net forces F*_r,b, and the plant's
/// true twists V_b, accelerations and inertias (net forces F*_b = M V̇ + C V + G), the bodies' net
/// virtual powers Σ_b (V_r,b − V_b)ᵀ (F*_r,b − F*_b) equal the joints' (q̇_r − q̇)ᵀ (τ_r − τ), with
/// τ_r the controller's required torques and τ the actuator torques the plant applied: the flows
/// at all cuts inside the arm cancel.
#[test]
fn virtual_power_flows_cancel_along_a_closed_loop_run() {
    use dualarm_sim::trajectory::path_point;
    use dualarm_vdc_core::arm_controller::FlangeCommand;
    use dualarm_vdc_core::arm_model::BODIES;
    use dualarm_vdc_core::{Pose, Twist, Wrench};

    let scenario = Scenario::load("single-arm-circle").unwrap();
    let run = SingleArmRun::new(&scenario).unwrap();
    let controller = run.controller().clone();
    let mut state = *run.controller_state();
    let mut plant = run.plant().clone();
    let truth_model = plant.loaded_arm().clone();
    let grasp = dualarm_sim::object::object_model(&scenario.spec.object)
        .unwrap()
        .grasp_left;
    let g_up = -(truth_model.base.rotation.inverse() * truth_model.gravity);
    let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
    for k in 0..4000 {
        let t = k as f64 * 1e-3;
        let p = path_point(&scenario.spec.trajectory, t);
        let pose = Pose::new(nalgebra::Rotation3::identity(), p.position).compose(&grasp);
        let twist = Twist::new(p.velocity.x, p.velocity.y, p.velocity.z, 0.0, 0.0, 0.0);
        let m = plant.measurements();
        let out = controller.tick(
            &mut state,
            &m,
            &FlangeCommand::Pose { pose, twist },
            &Wrench::zeros(),
        );
        let s = plant.state();
        let qdd = plant.outputs().joint_accelerations;
        let motion = truth_model.motion(&s.q, &s.qd, &qdd);
        let mut bodies = 0.0;
        for b in 0..BODIES {
            let body = &truth_model.bodies()[b].inertia;
            let g = motion.tree.pose[b].rotation.inverse() * g_up;
            let net = body.net_wrench(&motion.tree.twist[b], &motion.tree.accel[b], &g);
            let e = motion.tree.jacobian[b] * out.required_rates - motion.tree.twist[b];
            bodies += e.dot(&(out.required_net_forces[b] - net));
        }
        let joints = (out.required_rates - s.qd)
            .dot(&(out.required_torques - plant.outputs().joint_torques));
        worst = worst.max((bodies - joints).abs());
        scale = scale.max(bodies.abs().max(joints.abs()));
        plant.step(&out.commands).unwrap();
    }
    println!("largest |bodies − joints| {worst:.3e} W of {scale:.3e} W");
    assert!(scale > 1.0, "the run exchanges virtual power");
    assert!(worst < 1e-8 * scale, "{worst} of {scale}");
}
