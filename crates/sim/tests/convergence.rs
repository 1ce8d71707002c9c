//! The shipped plant integrator judged against itself refined: `paper` over its whole 12 s under
//! PC, CMC and PC-adaptive at the shipped step (1 ms, one RK4 step per control period), at h/2 and
//! h/4, against h/16. Table II's metrics must agree with the reference within 0.1 % (1 % under
//! PC-adaptive), and the state at 12 s must converge. Its observed order is the closed loop's, not
//! RK4's: the controller samples the plant at 1 ms and its friction, clamps and projections switch,
//! so the fourth order shows only while no kink is crossed (2.2–3.0 here; docs/speed.md). Where
//! none is, the step's own order is four: `plant.rs`, `the_step_is_fourth_order_where_no_kink_is_crossed`.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::metrics::MetricValue;
use dualarm_sim::setup::Setup;

const TABLE_II: [&str; 8] = [
    "position_error_max_m",
    "orientation_error_max_deg",
    "internal_force_max_n",
    "internal_moment_max_nm",
    "position_error_rms_m",
    "orientation_error_rms_deg",
    "internal_force_rms_n",
    "internal_moment_rms_nm",
];

struct Run {
    metrics: Vec<f64>,
    /// The true state's last logged row: joint angles (rad), object position (m), pressures (Pa).
    angles: Vec<f64>,
    position: Vec<f64>,
    pressures: Vec<f64>,
}

fn run(kind: &str, refinement: u32) -> Run {
    let step = 1e-3 / f64::from(refinement);
    let text = format!("extends = \"paper\"\n[plant]\nintegrator_step = {step:e}\n");
    let scenario = Scenario::from_toml(&text, None).unwrap();
    let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some(kind)).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished(), "{kind} at h/{refinement}");
    let m = r.metrics().unwrap();
    let metrics = TABLE_II
        .iter()
        .map(|k| match m.get(k) {
            Some(MetricValue::Number(x)) => x,
            other => panic!("{k}: {other:?}"),
        })
        .collect();
    let log = r.log();
    let last = |name: &str, width: usize| -> Vec<f64> {
        let v = log.find(name).unwrap().1;
        v[v.len() - width..].to_vec()
    };
    Run {
        metrics,
        angles: last("joint_angles", 14),
        position: last("object_position", 3),
        pressures: last("pressures", 28),
    }
}

/// The largest relative metric difference, and the state's difference (angles in rad, the object's
/// position in m, pressures relative to 100 bar), against `reference`.
fn errors(run: &Run, reference: &Run) -> (f64, f64) {
    let metric = run
        .metrics
        .iter()
        .zip(&reference.metrics)
        .map(|(a, b)| (a / b - 1.0).abs())
        .fold(0.0, f64::max);
    let diff = |a: &[f64], b: &[f64], scale: f64| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() / scale)
            .fold(0.0, f64::max)
    };
    let state = diff(&run.angles, &reference.angles, 1.0)
        .max(diff(&run.position, &reference.position, 1.0))
        .max(diff(&run.pressures, &reference.pressures, 1e7));
    (metric, state)
}

fn convergence(kind: &str, tolerance: f64) -> Vec<(u32, f64, f64)> {
    let refinements = [1, 2, 4, 16];
    let runs: Vec<Run> = std::thread::scope(|s| {
        let handles: Vec<_> = refinements
            .iter()
            .map(|&n| s.spawn(move || run(kind, n)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let reference = &runs[3];
    let table: Vec<(u32, f64, f64)> = refinements[..3]
        .iter()
        .zip(&runs)
        .map(|(&n, r)| {
            let (m, s) = errors(r, reference);
            (n, m, s)
        })
        .collect();
    for &(n, m, s) in &table {
        println!("{kind} h/{n}: Table II within {m:.2e} of h/16, state at 12 s within {s:.2e}");
    }
    assert!(
        table[0].1 < tolerance,
        "{kind}: Table II at the shipped step {:.2e} from the reference",
        table[0].1
    );
    table
}

#[test]
fn table_ii_at_the_shipped_step_is_within_a_thousandth_of_a_sixteen_times_finer_one() {
    for (kind, tolerance) in [("pc", 1e-3), ("cmc", 1e-3), ("pc-adaptive", 1e-2)] {
        let table = convergence(kind, tolerance);
        // The state converges as the step shrinks, at an order of at least two (measured 2.87,
        // 2.21 and 2.95: the kinks of friction, the valves' clip and the projections cap the
        // fourth order): a bug in a stage (a wrong weight, a stale reused stage, a first-order
        // Nyström position) leaves an error that refinement removes more slowly or not at all.
        let (e1, e4) = (table[0].2, table[2].2);
        println!(
            "{kind}: observed order of the state, h to h/4: {:.2}",
            (e1 / e4).log2() / 2.0
        );
        assert!(
            e4 < e1 / 16.0,
            "{kind}: the state converges below second order: {e1:.2e} → {e4:.2e}"
        );
    }
}
