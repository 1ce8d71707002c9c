//! The dual-arm experiment (issue 5): PC against CMC on `paper`, the physics of the logged
//! wrenches, determinism, allocation-free ticks.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::{DualArmRun, DualMetrics};
use dualarm_sim::scenario::ControllerKind;
use dualarm_vdc_core::body_tree::force_cross;
use dualarm_vdc_core::spatial::rotation_from_wxyz;
use dualarm_vdc_core::{Twist, Wrench};
use nalgebra::Vector3;

fn run(kind: ControllerKind, ticks: usize) -> DualArmRun {
    let scenario = Scenario::load("paper").unwrap();
    let mut r = DualArmRun::new(&scenario, Some(kind)).unwrap();
    r.advance(ticks);
    assert!(r.error().is_none(), "plant failed: {:?}", r.error());
    r
}

fn metrics(r: &DualArmRun) -> DualMetrics {
    r.metrics().unwrap()
}

/// CMC against PC on the paper's experiment, asserted at what this implementation achieves:
/// CMC lower on the maximum of each Table II quantity, and on the RMS of position, orientation
/// and internal moment (its internal-force RMS is not lower: README).
#[test]
fn cmc_beats_pc_on_the_table_ii_maxima() {
    let pc = run(ControllerKind::Pc, usize::MAX);
    let cmc = run(ControllerKind::Cmc, usize::MAX);
    assert!(pc.finished() && cmc.finished());
    let (p, c) = (metrics(&pc), metrics(&cmc));
    println!("PC  {p:#?}\nCMC {c:#?}");
    let (pt, ct) = (p.tracking, c.tracking);
    assert!(ct.position_error_max_m < pt.position_error_max_m);
    assert!(ct.orientation_error_max_deg < pt.orientation_error_max_deg);
    assert!(c.internal_force_max_n < p.internal_force_max_n);
    assert!(c.internal_moment_max_nm < 0.6 * p.internal_moment_max_nm);
    assert!(ct.position_error_rms_m < 0.7 * pt.position_error_rms_m);
    assert!(ct.orientation_error_rms_deg < 0.7 * pt.orientation_error_rms_deg);
    assert!(c.internal_moment_rms_nm < 0.5 * p.internal_moment_rms_nm);
    assert_eq!(pt.valve_saturation_fraction, 0.0);
    assert_eq!(ct.valve_saturation_fraction, 0.0);
    assert!(p.mass_estimate_final_kg.is_none() && c.payload_mass_estimate_final_kg.is_none());
    // The mass estimate moves up from its 80 % start, but does not converge in 12 s (README).
    let m = c.mass_estimate_final_kg.unwrap();
    assert!(m > 322.1808 + 1.0 && m < 402.726, "{m}");
}

/// At every logged step the true wrist wrenches moved to {O} equal the object's inertial and
/// gravity wrench M V̇ + V ×* M V + G, with V̇ from central differences of the logged true twists.
#[test]
fn logged_wrenches_obey_newton_euler_of_the_object() {
    let r = run(ControllerKind::Cmc, 3000);
    let scenario = Scenario::load("paper").unwrap();
    let object = dualarm_sim::object::object_model(&scenario.spec.object).unwrap();
    let (u1, u2) = (object.grasp_left.u(), object.grasp_right.u());
    let m_o = object.body.mass_matrix();
    let g = Vector3::from(scenario.spec.world.gravity);
    let log = r.log();
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for k in 1..log.rows() - 1 {
        let v = |k: usize| Twist::from_column_slice(log.row("object_twist", k).unwrap());
        let vdot = (v(k + 1) - v(k - 1)) / (2.0 * dt);
        let q = log.row("object_quaternion", k).unwrap();
        let rot = rotation_from_wxyz([q[0], q[1], q[2], q[3]]);
        let g_up = rot.inverse() * (-g);
        let inertial =
            m_o * vdot + force_cross(&v(k), &(m_o * v(k))) + object.body.gravity_wrench(&g_up);
        let w = log.row("wrist_wrenches", k).unwrap();
        let f = u1 * Wrench::from_column_slice(&w[..6]) + u2 * Wrench::from_column_slice(&w[6..]);
        worst = worst.max((f - inertial).norm());
        scale = scale.max(f.norm());
    }
    println!("largest Newton-Euler residual {worst:.3e} N of {scale:.1} N");
    // Central differences of a 1 ms log: O(dt²) of the jerk; the velocity step at 2 s is inside.
    // Measured: 1.47 N of 4468 N over the first 3 s.
    assert!(worst < 1e-3 * scale, "{worst} of {scale}");
}

#[test]
fn two_runs_are_bit_identical() {
    let a = run(ControllerKind::Cmc, 2500);
    let b = run(ControllerKind::Cmc, 2500);
    for (x, y) in a.log().channels.iter().zip(&b.log().channels) {
        assert_eq!(x.name, y.name);
        assert!(
            x.data
                .iter()
                .zip(&y.data)
                .all(|(p, q)| p.to_bits() == q.to_bits()),
            "channel {} differs",
            x.name
        );
    }
}

fn cmc_mass(overrides: &str) -> (f64, f64, f64) {
    let scenario = Scenario::from_toml(&format!("extends = \"paper\"\n{overrides}"), None).unwrap();
    let mut r = DualArmRun::new(&scenario, Some(ControllerKind::Cmc)).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished(), "{overrides}: {:?}", r.error());
    let m = r.log().channel("mass_estimate").unwrap().data.clone();
    (m[0], m[m.len() - 1], r.object_mass())
}

/// The same object-adaptation gains from initial guesses of 50 % and 150 % and for a 250 kg and a
/// 600 kg object (centre of mass 5 cm off {O}): the mass estimate moves towards the truth and
/// stays stable, but it does not converge in 12 s with the gain the loop tolerates (README:
/// 201 -> 218, 604 -> 591, 322 -> 320 for 250 kg, 322 -> 349 for 600 kg).
#[test]
fn object_mass_estimates_move_towards_the_truth() {
    for overrides in [
        "[controller.object_initial]\nmass = 201.363\n",
        "[controller.object_initial]\nmass = 604.089\n",
        "[object]\nmass = 250.0\n",
        "[object]\nmass = 600.0\ncom = [0.05, 0.0, 0.0]\n",
    ] {
        let (start, end, truth) = cmc_mass(overrides);
        println!("{overrides:?}: {start:.2} -> {end:.2} kg (truth {truth:.3})");
        assert!(
            (end - truth).abs() < (start - truth).abs() - 1.0,
            "{overrides}"
        );
        assert!((end - start).signum() == (truth - start).signum());
    }
}
