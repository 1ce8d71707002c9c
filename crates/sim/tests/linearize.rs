//! The linearisation: A has one row and column per snapshot state, does not depend on the
//! number of threads, predicts one tick of a small perturbation, and a time outside the run is
//! refused by name.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop;
use dualarm_sim::linearize::{LinearizeOptions, linearize, typical_size};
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
