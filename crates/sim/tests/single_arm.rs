//! The single-arm VDC experiment: closed-loop tracking, adaptation, goals.
#![allow(missing_docs)]

use dualarm_plant::single_arm::ArmEnvironment;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::setup::Setup;
use dualarm_sim::single_arm_run::SingleArmRun;

fn run(text: &str) -> SingleArmRun {
    let scenario = Scenario::from_toml(&format!("extends = \"single-arm-circle\"\n{text}"), None)
        .expect("scenario builds");
    let mut r = SingleArmRun::new(&Setup::build(&scenario).unwrap()).expect("run builds");
    r.advance(usize::MAX);
    assert!(r.error().is_none(), "plant failed: {:?}", r.error());
    assert!(r.finished());
    r
}

/// The single arm's goals, asserted with a margin: RMS position error 0.83 mm measured (goal 1 mm), the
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
        m["position_error_rms_m"] < 0.9e-3,
        "{}",
        m["position_error_rms_m"]
    );
    assert!(
        m["position_error_max_excl_step_m"] < 2.5e-3,
        "{}",
        m["position_error_max_excl_step_m"]
    );
    assert!(m["position_error_step_window_max_m"] < 5e-3);
    assert!(m["orientation_error_max_deg"] < 0.35);
    assert!(
        error < 0.04,
        "payload estimate off by {:.1} %",
        100.0 * error
    );
    assert!(m["valve_saturation_fraction"] < 0.01);
    // The estimate moved from its 0.9 x nominal start towards the truth.
    let start = r.log().row_by_name("payload_mass_estimate", 0).unwrap()[0];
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
    let first = log.row_by_name("valve_estimates", 0).unwrap();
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
            // Measured: 0.898 at the lowest.
            assert!(x > 0.85, "an estimate overshot far below the truth: {x}");
            if cylinders.contains(&j) && x <= 1.125 {
                halfway += 1;
            }
        }
    }
    // Measured: 9 of the cylinders' 12 edges; the vanes' estimates move by less than 2 % with
    // their scenario gains (docs/results.md, "Adaptation").
    println!("cylinder edges at least halfway: {halfway} of 12");
    assert!(halfway >= 9, "{halfway}");
}

/// One tick of single-arm-circle's loop, run outside `SingleArmRun` so that a test sees it all.
struct Tick<'a> {
    k: usize,
    m: dualarm_model::ArmMeasurements,
    out: dualarm_vdc_core::arm_controller::ArmTick,
    estimates_before: [dualarm_model::regressor::Parameters; dualarm_model::arm_model::BODIES],
    estimates_after: [dualarm_model::regressor::Parameters; dualarm_model::arm_model::BODIES],
    /// The plant before it applies this tick's commands.
    plant: &'a dualarm_plant::single_arm::SingleArmPlant,
}

/// Runs `ticks` periods of single-arm-circle, handing every tick to `visit`; returns the
/// controller and the plant's true (loaded) arm model.
fn visit_ticks(
    scenario: &Scenario,
    ticks: usize,
    mut visit: impl FnMut(&Tick),
) -> (
    dualarm_vdc_core::arm_controller::ArmController,
    dualarm_model::ArmModel,
) {
    use dualarm_model::{Pose, Twist, Wrench};
    use dualarm_sim::trajectory::Path;
    use dualarm_vdc_core::arm_controller::FlangeCommand;

    let run = SingleArmRun::new(&Setup::build(scenario).unwrap()).unwrap();
    let path = Path::from_spec(&scenario.spec.trajectory).unwrap();
    let controller = run.controller().clone();
    let mut state = *run.controller_state();
    let mut plant = run.plant().clone();
    let grasp = dualarm_sim::setup::object::object_model(&scenario.spec.object)
        .unwrap()
        .grasp_left;
    for k in 0..ticks {
        let p = path.at(k as f64 * 1e-3);
        let pose = Pose::new(nalgebra::Rotation3::identity(), p.position).compose(&grasp);
        let twist = Twist::new(p.velocity.x, p.velocity.y, p.velocity.z, 0.0, 0.0, 0.0);
        let m = plant.measurements();
        let estimates_before = state.bodies;
        let out = controller.tick(
            &mut state,
            &m,
            &FlangeCommand::Pose { pose, twist },
            &Wrench::zeros(),
        );
        visit(&Tick {
            k,
            m,
            out,
            estimates_before,
            estimates_after: state.bodies,
            plant: &plant,
        });
        plant.step(&out.commands).unwrap();
    }
    (controller, plant.loaded_arm().clone())
}

/// Virtual power flows along a real closed-loop run (docs/theory.md §1.8): at every tick, with the
/// controller's required twists V_r,b = J_b q̇_r and required net forces F*_r,b, and the plant's
/// true twists V_b, accelerations and inertias (net forces F*_b = M V̇ + C V + G), the bodies' net
/// virtual powers Σ_b (V_r,b − V_b)ᵀ (F*_r,b − F*_b) equal the joints' (q̇_r − q̇)ᵀ (τ_r − τ), with
/// τ_r the controller's required torques and τ the actuator torques the plant applied: the flows
/// at all cuts inside the arm cancel.
#[test]
fn virtual_power_flows_cancel_along_a_closed_loop_run() {
    use dualarm_model::arm_model::BODIES;

    let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
    visit_ticks(
        &Scenario::load("single-arm-circle").unwrap(),
        4000,
        |tick| {
            let (out, plant) = (&tick.out, tick.plant);
            let truth_model = plant.loaded_arm();
            let g_up = -(truth_model.base.rotation.inverse() * truth_model.gravity);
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
        },
    );
    println!("largest |bodies − joints| {worst:.3e} W of {scale:.3e} W");
    assert!(scale > 1.0, "the run exchanges virtual power");
    assert!(worst < 1e-8 * scale, "{worst} of {scale}");
}

/// Virtual stability of every rigid body along a real closed-loop run (docs/theory.md §1.5). With
/// e = V_r − V from the plant's true twists, θ̃ = θ − θ̂ against the true parameters and
/// ν = ½ eᵀ M e + ½ Σ θ̃²/ρ, the ideal law gives ν̇ = −eᵀ K e + p with p = eᵀ (F*_r − F*), the net
/// virtual power at the body's cuts. The sampled law runs on filtered rates (e_m = V_r − V_m) and a
/// filtered d/dt V_r (its regressor Y^f instead of Y), updates θ̂ by Euler steps and projects:
///   ν̇ = −eᵀ K e + p + Δ + P + Q,  Δ = eᵀ K (e − e_m) + θ̃ᵀ Y^fᵀ (e − e_m) + eᵀ (Y − Y^f) θ,
///   P = θ̃ᵀ (Y^fᵀ e_m − ρ⁻¹ dθ̂/dt) ≤ 0 (the projection),  Q = ½ Σ (Δθ̂)²/(ρ Δt) ≥ 0 (the Euler step),
/// so the virtual-stability inequality holds up to the filter terms Δ and the O(Δt) term Q. Checked per body
/// and period (the velocity step at 2 s excluded): the kinetic part, d/dt ½ eᵀ M e = eᵀ (Y θ − F*)
/// written as −eᵀ K e + p + Δ − θ̃ᵀ Y^fᵀ e_m (which holds only if F*_r = Y^f θ̂ + K e_m and Y θ is the
/// body's M V̇_r + C V_r + G), by the trapezoid rule with d/dt V_r by central differences, to a
/// tolerance per body; and P ≤ 0 at every tick (the adaptation law and its projection). Run again
/// with faster rate filters, Δ shrinks: it is the filters' share.
#[test]
fn virtual_stability_of_every_body_along_a_closed_loop_run() {
    // The identity is the bodies'; its residual is the trapezoid rule's on the motion, which the
    // actuators' friction states shape. On the filtered measured rate (the HIAB crane model's
    // wiring) the motion is smoother at reversals and the bound below is tight enough to catch a
    // wrong K_b or θ.
    let pet = |s: Scenario| {
        s.with_overrides(&[(
            "controller.arm.friction_states".to_string(),
            toml::Value::String("measured".into()),
        )])
        .unwrap()
    };
    let default = virtual_stability(&Scenario::load("single-arm-circle").unwrap());
    println!("shipped: {default}");
    // Measured: 8.2e-3 at worst (body 6).
    assert!(default.ratio < 1e-2, "{default}");
    assert!(default.worst_projection < 1e-9, "{default}");
    let shipped = virtual_stability(&pet(Scenario::load("single-arm-circle").unwrap()));
    println!("friction states on the filtered rate: {shipped}");
    // Measured: 4.5e-3 at worst (body 0); with 1.5 K_b assumed instead of K_b, 9 of the 13 bodies
    // exceed 6e-3 (up to 0.11), with θ̂ for θ inside Δ or 1 % more true net force, the test fails too.
    assert!(shipped.ratio < 6e-3, "{shipped}");
    assert!(shipped.worst_projection < 1e-9, "{shipped}");
    // Δ is the filters' share: with the rate filters at 100 Hz instead of 24 Hz it shrinks with
    // their lag. Measured: |Δ| ≤ 0.87 W at 24 Hz, 0.49 W at 50 Hz, 0.29 W at 100 Hz, 0.13 W at
    // 150 Hz (the loop tracks worse beyond 100 Hz: 1.6 mm RMS with every filter at 200 Hz).
    let fast_rates: Vec<(String, toml::Value)> = [
        "rate_cutoff_hz",
        "required_rate_cutoff_hz",
        "force_rate_cutoff_hz",
    ]
    .iter()
    .map(|k| (format!("controller.filters.{k}"), toml::Value::Float(100.0)))
    .collect();
    let fast = virtual_stability(&pet(Scenario::load("single-arm-circle")
        .unwrap()
        .with_overrides(&fast_rates)
        .unwrap()));
    println!("rate filters at 100 Hz: {fast}");
    assert!(fast.ratio < 6e-3, "{fast}");
    assert!(fast.worst_projection < 1e-9, "{fast}");
    assert!(
        fast.largest_delta < 0.5 * shipped.largest_delta,
        "{} W against {} W",
        fast.largest_delta,
        shipped.largest_delta
    );
}

/// What [`virtual_stability`] measured over a run.
struct Stability {
    /// Worst residual of the kinetic identity over its body's scale, that body, residual, scale.
    ratio: f64,
    body: usize,
    worst: f64,
    scale: f64,
    /// Largest projection term P (W; ≤ 0 up to round-off) and Euler term Q (W).
    worst_projection: f64,
    largest_q: f64,
    /// Largest |Δ| (W), and the body-ticks where ν̇ exceeds the ideal bound, of those checked.
    largest_delta: f64,
    exceeded: usize,
    checked: usize,
}

impl std::fmt::Display for Stability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "kinetic identity: worst body {}, residual {:.3e} W of {:.3e} W ({:.2e}); largest \
             projection term {:.3e} W, largest Euler term {:.3e} W; the ideal bound is exceeded on \
             {} of {} body-ticks, the filter terms reaching |Δ| = {:.3e} W",
            self.body,
            self.worst,
            self.scale,
            self.ratio,
            self.worst_projection,
            self.largest_q,
            self.exceeded,
            self.checked,
            self.largest_delta
        )
    }
}

/// The terms of the accompanying functions of every body over 6 s of `scenario`'s loop.
fn virtual_stability(scenario: &Scenario) -> Stability {
    use dualarm_model::Twist;
    use dualarm_model::arm_model::BODIES;
    use dualarm_model::regressor::{Parameters, regressor};
    use nalgebra::{Matrix6, Vector3};

    /// What one body's terms are at one tick.
    #[derive(Clone, Copy)]
    struct Sample {
        e: Twist,
        e_m: Twist,
        v_r: Twist,
        v_r_rate_filtered: Twist,
        omega: Vector3<f64>,
        omega_m: Vector3<f64>,
        g: Vector3<f64>,
        p: f64,
        theta_hat: Parameters,
        theta_hat_next: Parameters,
    }

    let dt = 1e-3;
    let ticks = 6000;
    let mut samples: Vec<[Sample; BODIES]> = Vec::with_capacity(ticks);
    let (controller, truth) = visit_ticks(scenario, ticks, |tick| {
        let (m, out, plant) = (&tick.m, &tick.out, tick.plant);
        let truth = plant.loaded_arm();
        let g_up = -(truth.base.rotation.inverse() * truth.gravity);
        let s = plant.state();
        let qdd = plant.outputs().joint_accelerations;
        let motion = truth.motion(&s.q, &s.qd, &qdd);
        // V_m = J_b(q) q̇_f as the controller formed it (its geometry is the plant's, exactly).
        let (measured, _) =
            truth.velocities(&truth.frames(&m.q), &out.joint_rates, &out.required_rates);
        samples.push(std::array::from_fn(|b| {
            let v = motion.tree.twist[b];
            let g = motion.tree.pose[b].rotation.inverse() * g_up;
            let net = truth.bodies()[b]
                .inertia
                .net_wrench(&v, &motion.tree.accel[b], &g);
            let v_r = motion.tree.jacobian[b] * out.required_rates;
            let e = v_r - v;
            let v_m = measured[b];
            Sample {
                e,
                e_m: v_r - v_m,
                v_r,
                v_r_rate_filtered: out.required_twist_rates[b],
                omega: Vector3::new(v[3], v[4], v[5]),
                omega_m: Vector3::new(v_m[3], v_m[4], v_m[5]),
                g,
                p: e.dot(&(out.required_net_forces[b] - net)),
                theta_hat: tick.estimates_before[b],
                theta_hat_next: tick.estimates_after[b],
            }
        }));
        assert_eq!(samples.len(), tick.k + 1);
    });

    let mut worst_ratio = (0.0_f64, 0, 0.0_f64, 0.0_f64);
    let (mut worst_projection, mut largest_q, mut largest_delta) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut exceeded, mut checked) = (0, 0);
    for (b, truth_body) in truth.bodies().iter().enumerate() {
        let body = &truth_body.inertia;
        let mass = body.mass_matrix();
        let theta = body.parameters();
        let rho = controller.body_adaptation[b].gain;
        let k_b = Matrix6::from_diagonal(&controller.body_gains[b]);
        let adapted: Vec<usize> = (0..13).filter(|&i| rho[i] > 0.0).collect();
        let kinetic = |s: &Sample| 0.5 * s.e.dot(&(mass * s.e));
        // At tick j: the ideal bound −eᵀ K e + p, Δ, and the unprojected law's estimates part
        // −θ̃ᵀ Y^fᵀ e_m (d/dt V_r by central differences).
        let terms = |j: usize| {
            let s = &samples[j][b];
            let v_r_rate = (samples[j + 1][b].v_r - samples[j - 1][b].v_r) / (2.0 * dt);
            let y = regressor(&s.v_r, &v_r_rate, &s.omega, &s.g);
            let y_f = regressor(&s.v_r, &s.v_r_rate_filtered, &s.omega_m, &s.g);
            let theta_tilde = theta - s.theta_hat;
            let ideal = -s.e.dot(&(k_b * s.e)) + s.p;
            let delta = s.e.dot(&(k_b * (s.e - s.e_m)))
                + theta_tilde.dot(&(y_f.transpose() * (s.e - s.e_m)))
                + s.e.dot(&((y - y_f) * theta));
            let law = -theta_tilde.dot(&(y_f.transpose() * s.e_m));
            (ideal, delta, law, y_f)
        };
        let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
        // Each tick's terms serve two periods: computed once, all[j − 1] for tick j.
        let all: Vec<_> = (1..ticks - 1).map(terms).collect();
        for k in 1..ticks - 2 {
            let t = k as f64 * dt;
            if (1.99..2.6).contains(&t) || t < 0.1 {
                continue;
            }
            let (s, next) = (&samples[k][b], &samples[k + 1][b]);
            let (now, then) = (all[k - 1], all[k]);
            let kinetic_rate = (kinetic(next) - kinetic(s)) / dt;
            let predicted = 0.5 * (now.0 + now.1 - now.2 + then.0 + then.1 - then.2);
            // The estimates' part of ν over the period, exactly for the Euler step taken, is
            // law + P + Q.
            let step = s.theta_hat_next - s.theta_hat;
            let theta_tilde = theta - s.theta_hat;
            let y_f_s = now.3.transpose() * s.e_m;
            let projection: f64 = adapted
                .iter()
                .map(|&i| theta_tilde[i] * (y_f_s[i] - step[i] / (rho[i] * dt)))
                .sum();
            let q: f64 = adapted
                .iter()
                .map(|&i| 0.5 * step[i] * step[i] / (rho[i] * dt))
                .sum();
            let nu_rate = kinetic_rate + now.2 + projection + q;
            let ideal = 0.5 * (now.0 + then.0);
            let size = now.0.abs() + now.1.abs() + s.p.abs() + kinetic_rate.abs();
            scale = scale.max(size);
            worst = worst.max((kinetic_rate - predicted).abs());
            worst_projection = worst_projection.max(projection);
            largest_q = largest_q.max(q);
            largest_delta = largest_delta.max((0.5 * (now.1 + then.1)).abs());
            checked += 1;
            if nu_rate > ideal + 1e-3 * size {
                exceeded += 1;
            }
        }
        assert!(scale > 0.0, "body {b} exchanges no virtual power");
        if worst / scale > worst_ratio.0 {
            worst_ratio = (worst / scale, b, worst, scale);
        }
    }
    let (ratio, body, worst, scale) = worst_ratio;
    Stability {
        ratio,
        body,
        worst,
        scale,
        worst_projection,
        largest_q,
        largest_delta,
        exceeded,
        checked,
    }
}
