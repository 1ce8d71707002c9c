//! The linearisation: A has one row and column per snapshot state, does not depend on the
//! number of threads, predicts one tick of a small perturbation, and a time outside the run is
//! refused by name.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop;
use dualarm_sim::closed_loop::ValveOverride;
use dualarm_sim::linearize::{ENVIRONMENT_ALONE, LinearizeOptions, linearize, typical_size};
use dualarm_sim::setup::Setup;

fn setup(duration: f64) -> Setup {
    Setup::build(
        &Scenario::from_toml(
            &format!("extends = \"paper\"\n[trajectory]\nduration = {duration}\n"),
            None,
        )
        .unwrap(),
    )
    .unwrap()
}

#[test]
fn a_is_independent_of_the_threads_and_predicts_one_tick() {
    let setup = setup(0.6);
    let one = LinearizeOptions {
        threads: 1,
        ..LinearizeOptions::default()
    };
    let m1 = linearize(&setup, Some("pc"), 0.5, &one).unwrap();
    let m2 = linearize(&setup, Some("pc"), 0.5, &LinearizeOptions::default()).unwrap();
    assert_eq!(m1.n, m1.names.len());
    assert_eq!(m1.a.len(), m1.n * m1.n);
    assert!((m1.at - 0.5).abs() < 1e-12, "{}", m1.at);
    assert_eq!(m1.controller, "pc");
    let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert!(
        bits(&m1.a) == bits(&m2.a),
        "A differs between 1 and 2 threads"
    );
    assert!(m1.a.iter().all(|v| v.is_finite()));

    // One tick of a perturbation of one pressure, against A's column.
    let i = m1.names.iter().position(|n| n == "arm1.J2.p_a").unwrap();
    let mut run = closed_loop::run(&setup, Some("pc")).unwrap();
    run.advance(500);
    let s0 = run.snapshot();
    run.advance(1);
    let base = run.snapshot().vector();
    let mut x = s0.vector();
    let dx = 1e3;
    x[i] += dx;
    run.restore(&s0.with_vector(&x).unwrap()).unwrap();
    run.advance(1);
    let moved = run.snapshot().vector();
    let (mut err, mut norm) = (0.0_f64, 0.0_f64);
    for r in 0..m1.n {
        let d = moved[r] - base[r];
        let p = m1.a[r * m1.n + i] * dx;
        err += (d - p).powi(2);
        norm += d.powi(2);
    }
    assert!(
        err.sqrt() < 1e-3 * norm.sqrt(),
        "{} vs {}",
        err.sqrt(),
        norm.sqrt()
    );
}

#[test]
fn a_time_outside_the_run_is_refused_by_name() {
    let setup = setup(0.1);
    for at in [0.1, 0.5, -1.0, f64::NAN] {
        let e = linearize(&setup, Some("pc"), at, &LinearizeOptions::default()).unwrap_err();
        assert_eq!(e.key, "at", "{at}: {e}");
    }
}

#[test]
fn the_steps_follow_the_table() {
    assert_eq!(typical_size("arm1.J2.p_a", 3e6), 1e7);
    assert_eq!(typical_size("arm2.J7.angle", 0.3), 1.0);
    assert_eq!(typical_size("pc.arm1.B5.theta[3]", 250.0), 250.0);
    assert_eq!(typical_size("cmc.eta_filtered[0]", 3.0), 100.0);
    assert_eq!(typical_size("object.position[x]", 0.0), 1.0);
}

#[test]
fn the_filters_steps_follow_the_table() {
    assert_eq!(typical_size("pc.arm1.J2.p_a_filter[1]", 3e6), 1e7);
    assert_eq!(typical_size("pc.arm1.J2.force_rate_filter[0]", 20.0), 1e4);
    assert_eq!(typical_size("pc.arm1.B3.required_rate_filter[7]", 0.2), 1.0);
}

/// The states one tick after `s0` with the valves overridden, and that tick's log row of
/// `channel`.
fn one_tick(
    run: &mut dyn closed_loop::ClosedLoop,
    s0: &dualarm_sim::snapshot::Snapshot,
    valves: ValveOverride,
    channel: &str,
) -> (Vec<f64>, Vec<f64>) {
    run.restore(s0).unwrap();
    run.set_valve_override(valves).unwrap();
    let row = run.log().rows();
    assert_eq!(run.advance(1), 1);
    let out = run.log().row_by_name(channel, row).unwrap().to_vec();
    (run.snapshot().vector(), out)
}

#[test]
fn b_predicts_a_valve_offset_and_c_a_state_perturbation() {
    let setup = setup(0.6);
    let m = linearize(&setup, Some("cmc"), 0.5, &LinearizeOptions::default()).unwrap();
    assert_eq!(m.inputs.len(), 14);
    assert_eq!(m.inputs[8], "arm2.J2.valve");
    assert_eq!(m.b.len(), m.n * 14);
    assert_eq!(m.outputs.len(), 12);
    assert_eq!(m.outputs[6], "internal_force[x]");
    let mut run = closed_loop::run(&setup, Some("cmc")).unwrap();
    run.advance(500);
    let s0 = run.snapshot();
    let none = ValveOverride::Controller;
    let (base, _) = one_tick(&mut *run, &s0, none.clone(), "time");
    // Arm 2's J2 valve opened by 1e-3 of its range for one period, against B's column.
    let mut offset = vec![0.0; 14];
    offset[8] = 1e-3;
    let (moved, _) = one_tick(&mut *run, &s0, ValveOverride::Offset(offset), "time");
    let (mut err, mut norm) = (0.0_f64, 0.0_f64);
    for r in 0..m.n {
        let d = moved[r] - base[r];
        err += (d - m.b[r * 14 + 8] * 1e-3).powi(2);
        norm += d.powi(2);
    }
    assert!(
        norm > 0.0 && err.sqrt() < 1e-3 * norm.sqrt(),
        "{err} {norm}"
    );
    // The internal force's row of C against a pressure step's effect on the logged η − η_opt.
    let i = m.names.iter().position(|n| n == "arm1.J2.p_a").unwrap();
    let (_, y0) = one_tick(&mut *run, &s0, none.clone(), "internal_wrench_excess");
    let mut x = s0.vector();
    x[i] += 1e3;
    let s1 = s0.with_vector(&x).unwrap();
    let (_, y1) = one_tick(&mut *run, &s1, none, "internal_wrench_excess");
    for k in 0..6 {
        let predicted = m.c[(6 + k) * m.n + i] * 1e3;
        let d = y1[k] - y0[k];
        assert!(
            (d - predicted).abs() <= 1e-3 * d.abs().max(1e-6),
            "output {k}: {d} vs {predicted}"
        );
    }
}

#[test]
fn the_environment_alone_is_the_loops_plant_rows_and_has_its_closure() {
    let setup = setup(0.6);
    let options = LinearizeOptions::default();
    // The scenario's own controller brings the loop to the point.
    let closed = linearize(&setup, None, 0.5, &options).unwrap();
    let alone = linearize(&setup, Some(ENVIRONMENT_ALONE), 0.5, &options).unwrap();
    assert_eq!(alone.controller, "none");
    assert_eq!(alone.n, 2 * 7 * 9 + 12);
    assert_eq!(alone.names[..], closed.names[..alone.n]);
    assert_eq!(alone.constraints.len(), 24);
    assert_eq!(alone.closure.len(), 24 * alone.n);
    // Over one period a valve command reaches the plant only: the loop's plant rows of B are
    // the environment's, whatever the controller does with them a tick later.
    for r in 0..alone.n {
        for c in 0..14 {
            let (a, b) = (alone.b[r * 14 + c], closed.b[r * 14 + c]);
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1e-9),
                "{r} {c}: {a} {b}"
            );
        }
    }
    // With the commands held, a pressure's step moves the plant as A's column says.
    let i = alone.names.iter().position(|n| n == "arm2.J4.p_b").unwrap();
    let mut run = closed_loop::run(&setup, None).unwrap();
    run.advance(500);
    let s0 = run.snapshot();
    let held = ValveOverride::Hold(alone.u0.clone());
    let (base, _) = one_tick(&mut *run, &s0, held.clone(), "time");
    let mut x = s0.vector();
    x[i] += 1e3;
    let (moved, _) = one_tick(&mut *run, &s0.with_vector(&x).unwrap(), held, "time");
    let (mut err, mut norm) = (0.0_f64, 0.0_f64);
    for r in 0..alone.n {
        let d = moved[r] - base[r];
        err += (d - alone.a[r * alone.n + i] * 1e3).powi(2);
        norm += d.powi(2);
    }
    assert!(
        norm > 0.0 && err.sqrt() < 1e-3 * norm.sqrt(),
        "{err} {norm}"
    );
}

#[test]
fn a_valve_override_of_the_wrong_length_is_refused_by_name() {
    let setup = setup(0.1);
    let mut run = closed_loop::run(&setup, Some("pc")).unwrap();
    let e = run
        .set_valve_override(ValveOverride::Offset(vec![0.0; 7]))
        .unwrap_err();
    assert_eq!(e.key, "valves");
    assert!(e.message.contains("14"), "{e}");
    let e = run
        .set_valve_override(ValveOverride::Hold(vec![f64::NAN; 14]))
        .unwrap_err();
    assert_eq!(e.key, "valves");
}

#[test]
fn a_zero_valve_offset_changes_no_bit_and_a_large_one_is_clipped() {
    let setup = setup(0.3);
    let bits = |run: &dyn closed_loop::ClosedLoop| -> Vec<u64> {
        run.log()
            .channels()
            .flat_map(|(_, d)| d.iter().map(|v| v.to_bits()))
            .chain(run.snapshot().vector().iter().map(|v| v.to_bits()))
            .collect()
    };
    let mut plain = closed_loop::run(&setup, Some("cmc")).unwrap();
    plain.advance(300);
    let mut zero = closed_loop::run(&setup, Some("cmc")).unwrap();
    let mut offset = vec![0.0; 14];
    offset[3] = -0.0;
    zero.set_valve_override(ValveOverride::Offset(offset))
        .unwrap();
    zero.advance(300);
    assert!(
        bits(&*plain) == bits(&*zero),
        "a zero residual changed the run"
    );

    // Any offset beyond the valve's range opens it fully: 3 and 30 give the same tick.
    let mut run = closed_loop::run(&setup, Some("cmc")).unwrap();
    run.advance(100);
    let s0 = run.snapshot();
    let after = |run: &mut Box<dyn closed_loop::ClosedLoop + Sync>, d: f64| {
        run.restore(&s0).unwrap();
        let mut offset = vec![0.0; 14];
        offset[9] = d;
        run.set_valve_override(ValveOverride::Offset(offset))
            .unwrap();
        run.advance(1);
        run.snapshot().vector()
    };
    let (three, thirty, none) = (
        after(&mut run, 3.0),
        after(&mut run, 30.0),
        after(&mut run, 0.0),
    );
    assert!(three == thirty, "a clipped residual depends on its size");
    assert!(three != none, "the residual did not reach the valve");
}

#[test]
fn a_single_arm_has_its_own_outputs_and_no_closure() {
    let scenario = Scenario::from_toml(
        "extends = \"single-arm-circle\"\n[trajectory]\nduration = 0.3\n",
        None,
    )
    .unwrap();
    let m = linearize(
        &Setup::build(&scenario).unwrap(),
        None,
        0.2,
        &LinearizeOptions::default(),
    )
    .unwrap();
    assert_eq!(m.controller, "vdc");
    assert_eq!(m.inputs.len(), 7);
    assert_eq!(m.outputs.len(), 6, "{:?}", m.outputs);
    assert_eq!(m.c.len(), 6 * m.n);
    assert!(m.constraints.is_empty() && m.closure.is_empty());
}
