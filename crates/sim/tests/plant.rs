//! The dual-arm plant of the paper scenario: rest, physics from the logs, energy, convergence.
#![allow(missing_docs)]

use dualarm_hydraulics::friction::FrictionCoefficients;
use dualarm_model::ValveCommands;
use dualarm_model::internal_force::{Weight, grasp_wrenches, optimal_internal_wrench};
use dualarm_plant::dynamics::{PlantOutputs, derivative};
use dualarm_plant::integrator::advance;
use dualarm_plant::model::PlantModel;
use dualarm_plant::state::{PlantState, StateVector};
use dualarm_sim::Scenario;
use dualarm_sim::setup::Setup;

const CLOSED: ValveCommands = [[0.0; 7]; 2];

fn paper() -> (PlantModel, PlantState) {
    let s = Scenario::load("paper").unwrap();
    let m = Setup::build(&s).unwrap().plant().clone();
    let x0 = m
        .rest_state(&Setup::build(&s).unwrap().path().start_pose())
        .unwrap();
    (m, x0)
}

fn outputs(m: &PlantModel, x: &StateVector) -> PlantOutputs {
    derivative(m, x, &CLOSED, true).unwrap().1
}

#[test]
fn rest_state_holds_with_the_minimum_contact_share_and_stays_at_rest() {
    let (m, s0) = paper();
    let x0 = s0.to_vector();
    let out = outputs(&m, &x0);
    let (u1, u2) = (m.object.grasp_left.u(), m.object.grasp_right.u());
    let weight = m.object.body.gravity_wrench(&(-m.gravity()));
    let eta = optimal_internal_wrench(&u1, &u2, &weight, &Weight::identity()).unwrap();
    let (f1, f2) = grasp_wrenches(&u1, &u2, &weight, &eta);
    assert!(
        (out.grasp_wrenches[0] - f1).norm() < 1e-6,
        "{:?}",
        out.grasp_wrenches[0]
    );
    assert!((out.grasp_wrenches[1] - f2).norm() < 1e-6);
    // The sign convention: the arms push the object up with half its weight each.
    let half = 0.5 * 402.726 * 9.81;
    assert!((f1.fixed_rows::<3>(0).norm() - half).abs() < 1e-6);
    // Round-off of the 12 × 12 solve only: gravity alone would accelerate the joints at ~10 rad/s².
    assert!(out.joint_accelerations.iter().all(|a| a.norm() < 1e-7));
    assert!(out.object_acceleration.norm() < 1e-7);
    // Without internal leakage nothing moves; with the scenario's 1e-16 m³/(s·Pa) the loaded
    // cylinders sag by their leakage flow, about a micrometre per second at the object.
    let mut tight = m.clone();
    for arm in &mut tight.arms {
        for a in &mut arm.actuators {
            a.model.chambers.leakage = 0.0;
        }
    }
    for (model, bound) in [(&tight, 1e-9), (&m, 1e-5)] {
        let mut x = x0;
        for _ in 0..1000 {
            x = advance(model, &x, &CLOSED, 1e-3, model.settings.substeps).unwrap();
        }
        let s = PlantState::from_vector(&x);
        let drift = (s.object.position - s0.object.position).norm();
        let leakage = if std::ptr::eq(model, &tight) {
            "off"
        } else {
            "on"
        };
        println!(
            "at rest, valves closed, leakage {leakage}: the object moves {drift:.2e} m in 1 s"
        );
        assert!(drift < bound, "the object drifted {drift:e} m in 1 s");
        for i in 0..2 {
            assert!((s.arms[i].q - s0.arms[i].q).norm() < 10.0 * bound);
        }
    }
}

/// The hold with every chamber pressure 3 % above equilibrium and the valves closed: the chain
/// rings on its oil columns.
fn ringing(s0: &PlantState) -> StateVector {
    let mut s = *s0;
    for arm in &mut s.arms {
        for a in &mut arm.actuators {
            a.pa *= 1.03;
            a.pb *= 1.03;
        }
    }
    s.to_vector()
}

/// Logs the state and outputs at every integrator step over `duration`.
fn log(
    m: &PlantModel,
    x0: &StateVector,
    h: f64,
    duration: f64,
) -> Vec<(StateVector, PlantOutputs)> {
    let n = (duration / h).round() as usize;
    let mut x = *x0;
    let mut out = vec![(x, outputs(m, &x))];
    for _ in 0..n {
        x = advance(m, &x, &CLOSED, h, 1).unwrap();
        out.push((x, outputs(m, &x)));
    }
    out
}

#[test]
fn newton_euler_of_the_object_and_of_each_arm_hold_along_the_ringing() {
    let (m, s0) = paper();
    let h = 1e-4;
    let trace = log(&m, &ringing(&s0), h, 0.3);
    let (u1, u2) = (m.object.grasp_left.u(), m.object.grasp_right.u());
    let body = &m.object.body;
    let mut worst_object: f64 = 0.0;
    let mut worst_arm: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for k in 1..trace.len() - 1 {
        let (s_prev, s_next) = (
            PlantState::from_vector(&trace[k - 1].0),
            PlantState::from_vector(&trace[k + 1].0),
        );
        let (x, out) = &trace[k];
        let s = PlantState::from_vector(x);
        // Object: the logged wrist wrenches moved to {O} against M V̇ + C V + G from the logged twists.
        let vdot = (s_next.object.twist - s_prev.object.twist) / (2.0 * h);
        let v = s.object.twist;
        let omega = v.fixed_rows::<3>(3).into_owned();
        let g_up = s.object.orientation.inverse() * (-m.gravity());
        let inertial = body.mass_matrix() * vdot
            + body.coriolis_matrix(&omega) * v
            + body.gravity_wrench(&g_up);
        let applied = u1 * out.grasp_wrenches[0] + u2 * out.grasp_wrenches[1];
        worst_object = worst_object.max((applied - inertial).norm());
        scale = scale.max((body.mass_matrix() * vdot).norm());
        // Each arm: τ − ID(q, q̇, q̈_fd) = Jᵀ F.
        for i in 0..2 {
            let a = &m.arms[i].model;
            let qdd = (s_next.arms[i].qd - s_prev.arms[i].qd) / (2.0 * h);
            let lhs =
                out.joint_torques[i] - a.inverse_dynamics(&s.arms[i].q, &s.arms[i].qd, &qdd, true);
            let rhs = a.jacobian_flange(&s.arms[i].q).transpose() * out.grasp_wrenches[i];
            worst_arm = worst_arm.max((lhs - rhs).norm());
        }
    }
    println!(
        "object residual {worst_object:.3e} N (inertial wrench up to {scale:.3e}), arm residual {worst_arm:.3e} N·m"
    );
    assert!(scale > 100.0, "the ringing accelerates the object");
    assert!(
        worst_object < 1e-4 * scale,
        "object Newton–Euler residual {worst_object:e}"
    );
    assert!(
        worst_arm < 1e-4 * scale,
        "arm Newton–Euler residual {worst_arm:e}"
    );
}

/// Work ∫ p dV that a closed chamber does on its piston from volume `v0` (at `p0`) to `v`, with
/// ṗ = −β V̇/V, so p = p0 − β ln(V/V0); the oil's stored energy is its negative.
fn oil_energy(p0: f64, v0: f64, v: f64, beta: f64) -> f64 {
    p0 * (v - v0) - beta * (v * (v / v0).ln() - v + v0)
}

fn frictionless_and_tight(m: &mut PlantModel) {
    for arm in &mut m.arms {
        for a in &mut arm.actuators {
            let c = &mut a.model.friction.coefficients;
            c.coulomb_pos = 0.0;
            c.coulomb_neg = 0.0;
            c.viscous_pos = 0.0;
            c.viscous_neg = 0.0;
            c.static_pos = 0.0;
            c.static_neg = 0.0;
            c.offset = 0.0;
            a.model.chambers.leakage = 0.0;
        }
    }
}

/// Kinetic + gravitational + oil-compression energy of the full plant, valves closed.
fn total_energy(m: &PlantModel, s0: &PlantState, x: &StateVector) -> f64 {
    let s = PlantState::from_vector(x);
    let mut e = 0.0;
    for i in 0..2 {
        let a = &m.arms[i];
        let (q, qd) = (&s.arms[i].q, &s.arms[i].qd);
        e += 0.5 * qd.dot(&(a.model.mass_matrix(q, true) * qd));
        let poses = a.model.body_poses(q);
        for (b, body) in a.model.bodies().iter().enumerate() {
            e -= body.inertia.mass
                * m.gravity()
                    .dot(&poses[b].transform_point(&body.inertia.com));
        }
        for j in 0..7 {
            let act = &a.actuators[j].model;
            let c = &act.chambers;
            let (x0, _, _) = a.stroke(j, s0.arms[i].q[j], 0.0);
            let (xs, _, _) = a.stroke(j, q[j], 0.0);
            let (va0, vb0) = c.volumes(x0);
            let (va, vb) = c.volumes(xs);
            let beta = c.fluid.bulk_modulus;
            let p0 = &s0.arms[i].actuators[j];
            e -= oil_energy(p0.pa, va0, va, beta) + oil_energy(p0.pb, vb0, vb, beta);
        }
    }
    let body = &m.object.body;
    e += body.kinetic_energy(&s.object.twist);
    e -= body.mass * m.gravity().dot(&s.object.position);
    e
}

#[test]
fn energy_of_the_ringing_plant_is_conserved_without_friction_and_leakage() {
    let (mut m, s0) = paper();
    frictionless_and_tight(&mut m);
    let x0 = ringing(&s0);
    let s_ring = PlantState::from_vector(&x0);
    let e0 = total_energy(&m, &s_ring, &x0);
    let mut x = x0;
    let (mut worst, mut peak_kinetic): (f64, f64) = (0.0, 0.0);
    for _ in 0..2000 {
        x = advance(&m, &x, &CLOSED, 1e-3, m.settings.substeps).unwrap();
        let e = total_energy(&m, &s_ring, &x);
        worst = worst.max((e - e0).abs());
        let s = PlantState::from_vector(&x);
        let ke = 0.5
            * s.arms[0]
                .qd
                .dot(&(m.arms[0].model.mass_matrix(&s.arms[0].q, true) * s.arms[0].qd));
        peak_kinetic = peak_kinetic.max(ke);
    }
    println!(
        "energy {e0:.6e} J, largest change {worst:.3e} J, peak arm-1 kinetic energy {peak_kinetic:.3e} J"
    );
    assert!(peak_kinetic > 1e-3, "the chain rings");
    assert!(
        worst < 1e-7 * e0.abs(),
        "energy changed by {worst:e} J of {e0:e} J"
    );
    assert!(
        worst < 1e-4 * peak_kinetic,
        "energy changed by {worst:e} J against {peak_kinetic:e} J of motion"
    );
}

#[test]
fn kinetic_energy_of_the_free_mechanics_is_conserved() {
    use dualarm_model::ik::damped_pseudo_inverse;
    let (mut m, s0) = paper();
    frictionless_and_tight(&mut m);
    m.set_gravity(nalgebra::Vector3::zeros());
    let mut s = s0;
    // No actuator force: empty, nearly incompressible-free chambers (β → 0, p = 0).
    for (arm, st) in m.arms.iter_mut().zip(&mut s.arms) {
        for (a, sa) in arm.actuators.iter_mut().zip(&mut st.actuators) {
            a.model.chambers.fluid.bulk_modulus = 1e-9;
            sa.pa = 0.0;
            sa.pb = 0.0;
        }
    }
    // Seeded rates that satisfy the closure: an object twist, mapped to each arm, plus self-motion.
    let v_o = dualarm_model::Twist::new(0.01, -0.006, 0.012, 0.015, -0.01, 0.006);
    s.object.twist = v_o;
    for (i, z) in [(0usize, 0.03), (1, -0.02)] {
        let j = m.arms[i].model.jacobian_flange(&s.arms[i].q);
        let jp = damped_pseudo_inverse(&j, 0.0);
        let u = m.object.grasp(i).u();
        let null = nalgebra::SMatrix::<f64, 7, 7>::identity() - jp * j;
        let self_motion =
            null * dualarm_model::JointVector::from_fn(|k, _| z * (k as f64 - 3.0) / 3.0);
        s.arms[i].qd = jp * u.transpose() * v_o + self_motion;
        assert!(s.arms[i].qd.amax() <= 0.2, "rates at most 0.2 rad/s");
    }
    let kinetic = |x: &StateVector| {
        let s = PlantState::from_vector(x);
        (0..2)
            .map(|i| {
                0.5 * s.arms[i]
                    .qd
                    .dot(&(m.arms[i].model.mass_matrix(&s.arms[i].q, true) * s.arms[i].qd))
            })
            .sum::<f64>()
            + m.object.body.kinetic_energy(&s.object.twist)
    };
    let mut x = s.to_vector();
    let e0 = kinetic(&x);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        x = advance(&m, &x, &CLOSED, 1e-3, m.settings.substeps).unwrap();
        worst = worst.max((kinetic(&x) - e0).abs());
        let o = outputs(&m, &x);
        let stops = o
            .actuator_forces
            .iter()
            .flatten()
            .map(|f| f.end_stop.abs())
            .fold(0.0, f64::max);
        assert!(stops == 0.0, "an actuator reached its end stop");
    }
    println!(
        "kinetic energy {e0:.6e} J, largest change {worst:.3e} J ({:.2e} relative)",
        worst / e0
    );
    assert!(
        worst < 1e-7 * e0,
        "kinetic energy changed by {worst:e} of {e0:e} J"
    );
}

/// Runs the ringing hold for `duration` at step `h`, returning the largest flange positions and grasp
/// wrenches seen, per step of the control period (1 ms).
fn ringing_maxima(
    m: &PlantModel,
    s0: &PlantState,
    substeps: usize,
    duration: f64,
) -> Vec<[f64; 4]> {
    let mut x = ringing(s0);
    let mut out = Vec::new();
    for _ in 0..(duration / 1e-3).round() as usize {
        x = advance(m, &x, &CLOSED, 1e-3, substeps).unwrap();
        let s = PlantState::from_vector(&x);
        let o = outputs(m, &x);
        let f = |i: usize| m.arms[i].model.flange_pose(&s.arms[i].q).translation;
        out.push([
            f(0).norm(),
            f(1).norm(),
            o.grasp_wrenches[0].norm(),
            o.grasp_wrenches[1].norm(),
        ]);
        let _ = (f(0), f(1));
    }
    out
}

#[test]
fn the_default_step_is_converged_on_the_ringing_hold() {
    let (m, s0) = paper();
    let base = m.settings.substeps;
    let runs: Vec<Vec<[f64; 4]>> = [1, 2, 4]
        .iter()
        .map(|k| ringing_maxima(&m, &s0, base * k, 2.0))
        .collect();
    let diff = |a: &Vec<[f64; 4]>, b: &Vec<[f64; 4]>, c: std::ops::Range<usize>| {
        a.iter()
            .zip(b)
            .map(|(x, y)| c.clone().map(|k| (x[k] - y[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    };
    let (dp1, dp2) = (
        diff(&runs[0], &runs[1], 0..2),
        diff(&runs[1], &runs[2], 0..2),
    );
    let (df1, df2) = (
        diff(&runs[0], &runs[1], 2..4),
        diff(&runs[1], &runs[2], 2..4),
    );
    println!(
        "h vs h/2: {dp1:.3e} m, {df1:.3e} N; h/2 vs h/4: {dp2:.3e} m, {df2:.3e} N; order {:.2} (position), {:.2} (wrench)",
        (dp1 / dp2).log2(),
        (df1 / df2).log2()
    );
    assert!(
        dp1 < 1e-6,
        "flange positions differ by {dp1:e} m between h and h/2"
    );
    assert!(
        df1 < 0.1,
        "grasp wrenches differ by {df1:e} N between h and h/2"
    );
}

/// The same with the valves moving: small opposite commands on the shoulders and elbows.
#[test]
fn the_default_step_is_converged_with_moving_valves() {
    let (m, s0) = paper();
    let mut cmd = CLOSED;
    cmd[0][3] = 0.05;
    cmd[1][3] = -0.05;
    cmd[0][1] = -0.03;
    cmd[1][1] = 0.03;
    let run = |substeps: usize| {
        let mut x = s0.to_vector();
        (0..500)
            .map(|_| {
                x = advance(&m, &x, &cmd, 1e-3, substeps).unwrap();
                let s = PlantState::from_vector(&x);
                let o = outputs(&m, &x);
                [
                    m.arms[0].model.flange_pose(&s.arms[0].q).translation.norm(),
                    m.arms[1].model.flange_pose(&s.arms[1].q).translation.norm(),
                    o.grasp_wrenches[0].norm(),
                    o.grasp_wrenches[1].norm(),
                ]
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(m.settings.substeps), run(2 * m.settings.substeps));
    let d = |c: std::ops::Range<usize>| {
        a.iter()
            .zip(&b)
            .map(|(x, y)| c.clone().map(|k| (x[k] - y[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    };
    let (dp, df) = (d(0..2), d(2..4));
    println!("moving valves, h vs h/2: {dp:.3e} m, {df:.3e} N");
    assert!(dp < 1e-6 && df < 0.1, "{dp:e} m, {df:e} N");
}

/// Closure residuals at position, velocity and acceleration level, and the share of the Baumgarte
/// terms in the reported wrenches, along the moving-valves run.
#[test]
fn closure_residuals_and_the_stabilisation_share_are_negligible() {
    use dualarm_plant::environment::{Environment, RigidPlant};
    let (m, s0) = paper();
    let mut plant = RigidPlant::new(m, &s0).unwrap();
    let mut cmd = CLOSED;
    cmd[0][3] = 0.05;
    cmd[1][3] = -0.05;
    let (mut e, mut ed, mut ea, mut share, mut wrench): (f64, f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0, 0.0);
    for _ in 0..1000 {
        plant.step(&cmd).unwrap();
        let o = *plant.outputs();
        let raw = plant.unstabilised_outputs().unwrap();
        for i in 0..2 {
            e = e.max(o.closure_error[i].norm());
            ed = ed.max(o.closure_rate_error[i].norm());
            ea = ea.max(o.closure_acceleration_residual[i].norm());
            share = share.max((o.grasp_wrenches[i] - raw.grasp_wrenches[i]).norm());
            wrench = wrench.max(o.grasp_wrenches[i].norm());
        }
    }
    assert!((plant.time() - 1.0).abs() < 1e-12);
    println!(
        "closure: |e| {e:.2e}, |ė| {ed:.2e}, acceleration residual {ea:.2e}; Baumgarte share {share:.2e} N of {wrench:.3e}"
    );
    assert!(e < 1e-9 && ed < 1e-8 && ea < 1e-6, "{e:e} {ed:e} {ea:e}");
    assert!(
        share < 1e-6 * wrench,
        "the stabilisation contributes {share:e} N"
    );
}

/// The compliant grasp: from the rigid rest state the wrist springs take up the load and settle at
/// the deflection that carries it; the net wrench then balances the object's weight.
#[test]
fn compliant_grasp_settles_carrying_the_weight() {
    // The springs want a finer step than the rigid weld's 1 ms (docs/model.md, "The grasp").
    let toml =
        "extends = \"paper\"\n[grasp]\nkind = \"compliant\"\n[plant]\nintegrator_step = 1.25e-4\n";
    let s = Scenario::from_toml(toml, None).unwrap();
    let m = Setup::build(&s).unwrap().plant().clone();
    assert!(matches!(
        m.grasp,
        dualarm_plant::model::Grasp::Compliant { .. }
    ));
    let mut x = m
        .rest_state(&Setup::build(&s).unwrap().path().start_pose())
        .unwrap()
        .to_vector();
    for _ in 0..1500 {
        x = advance(&m, &x, &CLOSED, 1e-3, m.settings.substeps).unwrap();
    }
    let o = outputs(&m, &x);
    let (u1, u2) = (m.object.grasp_left.u(), m.object.grasp_right.u());
    let net = u1 * o.grasp_wrenches[0] + u2 * o.grasp_wrenches[1];
    let weight = m.object.body.gravity_wrench(&(-m.gravity()));
    println!(
        "net {:?}, deflection {:.2e} m",
        net.as_slice(),
        o.closure_error[0].fixed_rows::<3>(0).norm()
    );
    // The oil columns (2.6 to 18 Hz) are still ringing lightly after 1.5 s.
    assert!(
        (net - weight).norm() < 1e-2 * weight.norm(),
        "net wrench {net:?}"
    );
    let sag = o.closure_error[0].fixed_rows::<3>(0).norm();
    assert!(
        sag > 1e-6 && sag < 1e-3,
        "the springs deflect a little: {sag:e} m"
    );
}

/// The plant reuses its sensor evaluation as the next period's first RK4 stage, with only the
/// spools' rates redone for the new commands: the trajectory is bit for bit the one of fresh
/// evaluations, with commands that change every period. The plant's stage buffers, kept from one
/// period to the next and never cleared, so hold nothing a fresh step's zeroed ones lack.
#[test]
fn reused_first_stage_is_bit_identical_to_a_fresh_one() {
    use dualarm_plant::environment::{Environment, RigidPlant};
    let (m, s0) = paper();
    let mut plant = RigidPlant::new(m.clone(), &s0).unwrap();
    let mut x = s0.to_vector();
    for k in 0..300 {
        let a = 0.1 * (0.05 * k as f64).sin();
        let cmd = [
            std::array::from_fn(|j| a * (1.0 + 0.1 * j as f64)),
            [-0.7 * a; 7],
        ];
        plant.step(&cmd).unwrap();
        x = advance(&m, &x, &cmd, 1e-3, m.settings.substeps).unwrap();
        // Through the same PlantState round trip (it renormalises the quaternion).
        let x = &PlantState::from_vector(&x).to_vector();
        let y = plant.truth().state().to_vector();
        assert!(
            x.iter()
                .zip(y.iter())
                .all(|(p, q)| p.to_bits() == q.to_bits()),
            "period {k}: largest difference {:e}",
            (x - y).amax()
        );
    }
}

/// The largest difference of the joint angles (rad), the object's position (m) and the chamber
/// pressures (per 100 bar) between two states.
fn state_difference(a: &PlantState, b: &PlantState) -> f64 {
    let mut e = (a.object.position - b.object.position).amax();
    for (x, y) in a.arms.iter().zip(&b.arms) {
        e = e.max((x.q - y.q).amax());
        for (p, r) in x.actuators.iter().zip(&y.actuators) {
            e = e.max((p.pa - r.pa).abs().max((p.pb - r.pb).abs()) / 1e7);
        }
    }
    e
}

/// The step's own order, where nothing it integrates has a kink: no friction (its unit steps and
/// clamps switch at every reversal) and 100 ms of the moving-valves run, which ends before the
/// first threshold is crossed (at 114 ms a chamber of the right arm's sixth joint, dragged by the
/// closed chain, falls below the cavitation pressure, where the bulk modulus is C¹ only). Both
/// with the spools held at their commands and moving from centre (their exact solution). A wrong
/// stage weight or a stale stage would show as an order of three or less.
#[test]
fn the_step_is_fourth_order_where_no_kink_is_crossed() {
    let (mut m, centred) = paper();
    for arm in &mut m.arms {
        for a in &mut arm.actuators {
            a.model.friction.coefficients = FrictionCoefficients {
                coulomb_pos: 0.0,
                coulomb_neg: 0.0,
                offset: 0.0,
                viscous_pos: 0.0,
                viscous_neg: 0.0,
                static_pos: 0.0,
                static_neg: 0.0,
            };
        }
    }
    let mut cmd = CLOSED;
    cmd[0][3] = 0.05;
    cmd[1][3] = -0.05;
    cmd[0][1] = -0.03;
    cmd[1][1] = 0.03;
    let mut held = centred;
    for (arm, commands) in held.arms.iter_mut().zip(&cmd) {
        for (a, &u) in arm.actuators.iter_mut().zip(commands) {
            a.spool.position = u;
            a.spool.reference = u;
        }
    }
    for (start, name) in [(held, "spools held"), (centred, "spools from centre")] {
        let run = |substeps: usize| {
            let mut x = start.to_vector();
            for _ in 0..100 {
                x = advance(&m, &x, &cmd, 1e-3, substeps).unwrap();
            }
            PlantState::from_vector(&x)
        };
        let reference = run(32);
        let e = [1, 2, 4, 8].map(|k| state_difference(&run(k), &reference));
        let order = [0, 1, 2].map(|k| (e[k] / e[k + 1]).log2());
        println!(
            "{name}: differences at h to h/8 {:.2e} {:.2e} {:.2e} {:.2e}, observed orders {order:.2?}",
            e[0], e[1], e[2], e[3]
        );
        assert!(
            order.iter().all(|o| (3.6..4.5).contains(o)),
            "{name}: observed orders {order:?} (differences {e:?})"
        );
    }
}
