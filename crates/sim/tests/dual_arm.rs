//! The dual-arm experiment: PC against CMC on `paper`, the physics of the logged
//! wrenches, determinism, allocation-free ticks.
#![allow(missing_docs)]

use dualarm_model::body_tree::force_cross;
use dualarm_model::spatial::rotation_from_wxyz;
use dualarm_model::{Twist, Wrench};
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::metrics::MetricValue;
use dualarm_sim::metrics::Metrics;
use dualarm_sim::setup::Setup;
use nalgebra::Vector3;

fn run(kind: &str, ticks: usize) -> DualArmRun {
    let scenario = Scenario::load("paper").unwrap();
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
    r.advance(ticks);
    assert!(r.error().is_none(), "plant failed: {:?}", r.error());
    r
}

fn metrics(r: &DualArmRun) -> Metrics {
    r.metrics().unwrap()
}

/// A whole CMC run of `paper` with the TOML `overrides` on top.
fn cmc_run(overrides: &str) -> DualArmRun {
    let scenario = Scenario::from_toml(&format!("extends = \"paper\"\n{overrides}"), None).unwrap();
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some("cmc")).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished(), "{overrides}: {:?}", r.error());
    r
}

/// CMC against the paper's PC (half the initial estimate held fixed) on the paper's experiment,
/// asserted at what this implementation achieves (docs/results.md): CMC lower on every RMS, on
/// the orientation and internal-moment maxima and on every maximum outside the step window; the
/// position and internal-force maxima sit at the velocity step, equal for both. PC, which does not
/// know the object, sags under the path; CMC's mass estimate ends within 2.5 % of the truth.
#[test]
fn cmc_beats_pc_and_identifies_the_mass() {
    let pc = run("pc", usize::MAX);
    let cmc = run("cmc", usize::MAX);
    assert!(pc.finished() && cmc.finished());
    let (p, c) = (metrics(&pc), metrics(&cmc));
    println!("PC  {p:#?}\nCMC {c:#?}");
    let lower = |key: &str, factor: f64| {
        assert!(
            c[key] < factor * p[key],
            "{key}: CMC {} PC {}",
            c[key],
            p[key]
        );
    };
    // Measured (CMC / PC): 0.0172 / 0.0490 deg RMS, 0.057 / 0.131 deg max; 0.56 / 1.22 mm RMS,
    // 0.89 / 1.71 mm outside the step; 53.0 / 93.2 N RMS, 133 / 177 N outside the step;
    // 559 / 639 N·m max, 290 / 491 N·m outside the step, 119 / 457 N·m RMS.
    lower("orientation_error_rms_deg", 0.5);
    lower("orientation_error_max_deg", 0.6);
    lower("position_error_rms_m", 0.6);
    lower("position_error_max_excl_step_m", 0.7);
    lower("internal_force_rms_n", 0.7);
    lower("internal_force_max_excl_step_n", 0.85);
    lower("internal_moment_max_nm", 0.95);
    lower("internal_moment_max_excl_step_nm", 0.7);
    lower("internal_moment_rms_nm", 0.3);
    // Measured: 3.54 / 3.54 mm and 280 / 280 N, both at the step.
    for key in ["position_error_max_m", "internal_force_max_n"] {
        assert!((c[key] / p[key] - 1.0).abs() < 0.05, "{key}");
    }
    // Measured: mean z error after the step window 1.03 mm (PC) against −0.12 mm (CMC).
    assert!(p["position_error_z_mean_motion_m"] > 5.0 * c["position_error_z_mean_motion_m"].abs());
    for t in [&p, &c] {
        assert_eq!(t["valve_saturation_fraction"], 0.0);
    }
    assert!(
        p.get("mass_estimate_final_kg").is_none()
            && p.get("payload_mass_estimate_final_kg").is_none()
            && c.get("payload_mass_estimate_final_kg").is_none()
    );
    // Measured: 395.8 kg at 12 s (−1.7 %): not inside the 1.5 % of `mass_converged`
    // (docs/results.md, "The mass estimate").
    let m = c["mass_estimate_final_kg"];
    assert!((m / 402.726 - 1.0).abs() < 0.025, "{m}");
}

/// Eq. (14) literally (`controller.object.arm_feedback = false`): the arms' integral of q_d − q
/// removes the object's velocity error and θ̂_O barely moves from its 80 % start (docs/results.md, "The mass estimate").
#[test]
fn without_the_arm_feedback_the_mass_is_not_identified() {
    let r = cmc_run("[controller.object]\narm_feedback = false\n");
    let m = metrics(&r)["mass_estimate_final_kg"];
    println!("mass estimate at 12 s without the arm feedback: {m:.2} kg");
    // Measured: 326.0 kg from 322.2 kg.
    assert!(m > 322.1808 && m < 340.0, "{m}");
}

/// The paper run's metrics do not depend on the integrator step it ships with: every metric of
/// the run (Table II's among them) within 0.1 % of the same step at a sixteenth of it (62.5 µs).
#[test]
fn paper_run_is_converged_in_the_integrator_step() {
    let shipped = Scenario::load("paper").unwrap().spec.plant.integrator_step;
    let metrics_at = |h: f64| metrics(&cmc_run(&format!("[plant]\nintegrator_step = {h:e}\n")));
    let (a, b) = (metrics_at(shipped), metrics_at(shipped / 16.0));
    let mut compared = 0;
    let mut worst = (0.0, "");
    for (spec, value) in a.iter() {
        let (MetricValue::Number(x), Some(MetricValue::Number(y))) = (value, b.get(spec.key))
        else {
            continue;
        };
        if spec.key.contains("wall") || y == 0.0 {
            continue;
        }
        compared += 1;
        let change = (x / y - 1.0).abs();
        assert!(change.is_finite(), "{}: {x} against {y}", spec.key);
        if change > worst.0 {
            worst = (change, spec.key);
        }
    }
    println!(
        "largest relative change of {compared} metrics, h = {shipped:e} against h/16: {:.2e} ({})",
        worst.0, worst.1
    );
    assert!(compared >= 20, "{compared}");
    assert!(worst.0 < 1e-3, "{worst:?}");
}

/// At every logged step the true wrist wrenches moved to {O} equal the object's inertial and
/// gravity wrench M V̇ + V ×* M V + G, with V̇ from central differences of the logged true twists.
#[test]
fn logged_wrenches_obey_newton_euler_of_the_object() {
    let r = run("cmc", 3000);
    let scenario = Scenario::load("paper").unwrap();
    let object = dualarm_sim::setup::object::object_model(&scenario.spec.object).unwrap();
    let (u1, u2) = (object.grasp_left.u(), object.grasp_right.u());
    let m_o = object.body.mass_matrix();
    let g = Vector3::from(scenario.spec.world.gravity);
    let log = r.log();
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for k in 1..log.rows() - 1 {
        let v = |k: usize| Twist::from_column_slice(log.row_by_name("object_twist", k).unwrap());
        let vdot = (v(k + 1) - v(k - 1)) / (2.0 * dt);
        let q = log.row_by_name("object_quaternion", k).unwrap();
        let rot = rotation_from_wxyz([q[0], q[1], q[2], q[3]]);
        let g_up = rot.inverse() * (-g);
        let inertial =
            m_o * vdot + force_cross(&v(k), &(m_o * v(k))) + object.body.gravity_wrench(&g_up);
        let w = log.row_by_name("true_grasp_wrenches", k).unwrap();
        let f = u1 * Wrench::from_column_slice(&w[..6]) + u2 * Wrench::from_column_slice(&w[6..]);
        worst = worst.max((f - inertial).norm());
        scale = scale.max(f.norm());
    }
    println!("largest Newton-Euler residual {worst:.3e} N of {scale:.1} N");
    // Central differences of a 1 ms log: O(dt²) of the jerk; the velocity step at 2 s is inside,
    // where eq. (20)'s impulse makes the jerk largest. Measured: 5.91 N of 5385 N over 3 s.
    assert!(worst < 2e-3 * scale, "{worst} of {scale}");
}

#[test]
fn two_runs_are_bit_identical() {
    let a = run("cmc", 2500);
    let b = run("cmc", 2500);
    for ((x, dx), (y, dy)) in a.log().channels().zip(b.log().channels()) {
        assert_eq!(x.name, y.name);
        assert!(
            dx.iter().zip(dy).all(|(p, q)| p.to_bits() == q.to_bits()),
            "channel {} differs",
            x.name
        );
    }
}

fn cmc_mass(overrides: &str) -> (f64, f64, f64) {
    let r = cmc_run(overrides);
    let m = r.log().find("mass_estimate").unwrap().1.to_vec();
    (m[0], m[m.len() - 1], r.object_mass())
}

/// The same object-adaptation gains from initial guesses of 50 % and 150 % and for a 250 kg and a
/// 600 kg object (centre of mass 5 cm off {O}): the mass estimate covers at least 70 % of the way
/// to the truth in 12 s and ends within 11 % of it (docs/results.md: 201 -> 369, 604 -> 445,
/// 322 -> 269 for 250 kg, 322 -> 560 for 600 kg).
#[test]
fn object_mass_estimates_converge_towards_the_truth() {
    for overrides in [
        "[controller.object_initial]\nmass = 201.363\n",
        "[controller.object_initial]\nmass = 604.089\n",
        "[object]\nmass = 250.0\n",
        "[object]\nmass = 600.0\ncom = [0.05, 0.0, 0.0]\n",
    ] {
        let (start, end, truth) = cmc_mass(overrides);
        println!("{overrides:?}: {start:.2} -> {end:.2} kg (truth {truth:.3})");
        assert!(
            (end - truth).abs() < 0.3 * (start - truth).abs(),
            "{overrides}"
        );
        assert!((end / truth - 1.0).abs() < 0.11, "{overrides}");
    }
}
