//! The built-in faults on `paper` under PC and CMC: every run completes, and the peaks and the
//! recovery are bounded against the fault-free run; two at once within twice the bounds.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::faults::{CASES, COMBINATIONS, case_entries, case_scenario, cases_scenario};
use dualarm_sim::scenario::faults::check;
use dualarm_sim::setup::Setup;

struct Outcome {
    finished: bool,
    /// Peaks of the position error norm and of the internal force from `from` s on.
    peak_error: f64,
    peak_force: f64,
    /// RMS of the position error norm over each 1 s window [k, k + 1) s.
    windows: Vec<f64>,
}

fn outcome(scenario: &Scenario, kind: &str, from: f64) -> Outcome {
    let mut r = DualArmRun::new(&Setup::build(scenario).unwrap(), Some(kind)).unwrap();
    r.advance(usize::MAX);
    let log = r.log();
    let e = log.find("position_error").unwrap().1;
    let f = log.find("internal_wrench_excess").unwrap().1;
    let n = log.rows();
    let first = ((from * 1000.0).round() as usize).min(n);
    let norm = |k: usize| (e[3 * k].powi(2) + e[3 * k + 1].powi(2) + e[3 * k + 2].powi(2)).sqrt();
    let windows = (0..n / 1000)
        .map(|w| {
            ((w * 1000..(w + 1) * 1000)
                .map(|k| norm(k).powi(2))
                .sum::<f64>()
                / 1000.0)
                .sqrt()
        })
        .collect();
    Outcome {
        finished: r.finished(),
        peak_error: (first..n).map(norm).fold(0.0, f64::max),
        peak_force: (first..n)
            .flat_map(|k| f[6 * k..6 * k + 3].iter())
            .fold(0.0_f64, |m, x| m.max(x.abs())),
        windows,
    }
}

/// The (controller, case) pairs whose runs disagree with `outside` (those listed outside
/// `factor` times the bounds) against the fault-free runs: peak error within 3×, peak internal
/// force within 2× from 4 s on, and every 1 s RMS from 2 s after the faults' end within 1.2×
/// (the time doubled with the factor). Each case, (name, scenario), starts at 4 s: the peaks
/// compare from there on, past the velocity step. Prints every run's figures.
fn mismatches(cases: &[(String, Scenario)], factor: f64, outside: &[(&str, &str)]) -> Vec<String> {
    let base = Scenario::load("paper").unwrap();
    let mut out = Vec::new();
    for kind in ["pc", "cmc"] {
        let clean = outcome(&base, kind, 4.0);
        for (name, s) in cases {
            let faults = check(&s.spec.faults).unwrap();
            assert!(faults.iter().all(|f| f.start == 4.0), "{name}");
            // An added mass stays: its recovery is judged from 2 s after it arrives.
            let end = faults
                .iter()
                .map(|f| if f.end.is_finite() { f.end } else { f.start })
                .fold(0.0, f64::max);
            let o = outcome(s, kind, 4.0);
            let first = (end + 2.0 * factor).ceil() as usize;
            let worst = (first..o.windows.len())
                .map(|w| o.windows[w] / clean.windows[w])
                .fold(0.0, f64::max);
            println!(
                "{kind:3} {name:38} finished {} peak error {:.2} mm ({:.2}x), peak internal force {:.0} N ({:.2}x), worst 1 s RMS after {first} s {:.2}x",
                o.finished,
                1e3 * o.peak_error,
                o.peak_error / clean.peak_error,
                o.peak_force,
                o.peak_force / clean.peak_force,
                worst
            );
            assert!(o.finished, "{kind} {name}");
            let within = o.peak_error <= 3.0 * factor * clean.peak_error
                && o.peak_force <= 2.0 * factor * clean.peak_force
                && worst <= 1.2;
            if within == outside.contains(&(kind, name.as_str())) {
                out.push(format!(
                    "{kind} {name}: within {factor} x the bounds = {within}"
                ));
            }
        }
    }
    out
}

/// The (controller, case) pairs outside the bounds, with what was measured (peak error and peak
/// internal force from 4 s on, and the worst 1 s RMS from 2 s after the fault, each against the
/// fault-free run's; docs/results.md, "Faults"). A mass that stays is permanent; a wrist force
/// bias shifts CMC's internal-force loop. The frozen sensors are caught by the sensor monitor,
/// the supply drop is measured and the valve's flow loss is found by the valve check, so that
/// those are within the bounds.
const OUT_OF_BOUNDS: &[(&str, &str)] = &[
    ("pc", "50 kg added"),      // 1.89x, 1.13x, 2.31x
    ("cmc", "50 kg added"),     // 1.67x, 0.92x, 1.45x
    ("cmc", "wrist bias step"), // 0.98x, 1.57x, 1.31x
];

#[test]
fn every_built_in_fault_is_survived_by_pc_and_cmc() {
    let cases: Vec<_> = CASES
        .iter()
        .map(|(name, entry)| (name.to_string(), case_scenario("paper", entry).unwrap()))
        .collect();
    let m = mismatches(&cases, 1.0, OUT_OF_BOUNDS);
    assert!(m.is_empty(), "OUT_OF_BOUNDS is out of date: {m:#?}");
}

/// The (controller, combination) pairs outside twice the bounds (peaks 6× and 4×, recovered
/// 4 s after the faults' end): none since the valve check (CMC's frozen encoder with the flow
/// loss was 3.73x, 2.69x and 1.66x before it, its valve estimates following the loss and
/// returning slowly).
const OUT_OF_TWICE_THE_BOUNDS: &[(&str, &str)] = &[];

#[test]
fn two_faults_at_once_are_survived_within_twice_the_bounds() {
    let cases: Vec<_> = COMBINATIONS
        .iter()
        .map(|pair| {
            let entries = case_entries(pair).unwrap();
            (pair.join(" + "), cases_scenario("paper", &entries).unwrap())
        })
        .collect();
    let m = mismatches(&cases, 2.0, OUT_OF_TWICE_THE_BOUNDS);
    assert!(
        m.is_empty(),
        "OUT_OF_TWICE_THE_BOUNDS is out of date: {m:#?}"
    );
}

#[test]
fn faults_are_checked_naming_the_entry_and_field() {
    for (entry, key) in [
        (
            "kind = \"gremlin\"\nstart = 1.0\nduration = 1.0",
            "faults[0].kind",
        ),
        (
            "kind = \"valve_stuck\"\nstart = 1.0\nduration = 1.0\njoint = 2",
            "faults[0].arm",
        ),
        (
            "kind = \"valve_stuck\"\nstart = 1.0\nduration = 1.0\narm = 3\njoint = 2",
            "faults[0].arm",
        ),
        (
            "kind = \"valve_stuck\"\nstart = 1.0\nduration = 1.0\narm = 1\njoint = 8",
            "faults[0].joint",
        ),
        (
            "kind = \"encoder_noise\"\nstart = 1.0\nduration = 1.0",
            "faults[0].size",
        ),
        (
            "kind = \"encoder_noise\"\nstart = 1.0\nduration = 1.0\nsize = -1.0",
            "faults[0].size",
        ),
        (
            "kind = \"encoder_noise\"\nstart = -1.0\nduration = 1.0\nsize = 1.0",
            "faults[0].start",
        ),
        (
            "kind = \"encoder_noise\"\nstart = 1.0\nduration = 0.0\nsize = 1.0",
            "faults[0].duration",
        ),
    ] {
        let e = case_scenario("paper", entry).unwrap_err();
        assert_eq!(e.key, key, "{entry}: {e}");
    }
}

#[test]
fn sensor_faults_change_the_readings_in_their_window_only() {
    use dualarm_sim::setup::plant::environment;
    let s = case_scenario(
        "paper",
        "kind = \"wrist_dropout\"\nstart = 0.01\nduration = 0.01\narm = 2",
    )
    .unwrap();
    let mut plant = environment(&Setup::build(&s).unwrap()).unwrap();
    let hold = [[0.0; 7]; 2];
    let mut seen = Vec::new();
    for _ in 0..30 {
        let m = plant.measurements();
        seen.push((plant.time(), m.wrist[0].norm(), m.wrist[1].norm()));
        plant.step(&hold).unwrap();
    }
    for (t, left, right) in seen {
        assert!(left > 1000.0, "the other wrist reads on at {t}");
        let inside = (0.01 - 1e-9..0.02 - 1e-9).contains(&t);
        assert_eq!(right == 0.0, inside, "t = {t}: {right}");
    }
}

#[test]
fn a_single_arm_run_refuses_faults_instead_of_ignoring_them() {
    let s = case_scenario(
        "single-arm-circle",
        "kind = \"encoder_noise\"\nstart = 1.0\nduration = 1.0\nsize = 1e-4",
    )
    .unwrap();
    let e = dualarm_sim::single_arm_run::SingleArmRun::new(&Setup::build(&s).unwrap())
        .err()
        .unwrap();
    assert_eq!(e.key, "faults");
}

/// Setting a faulty environment's state starts its faults anew: rewound to the start after its
/// supply drop and added mass have applied, it reads exactly as a fresh one over the next ticks.
#[test]
fn a_state_set_from_outside_restarts_the_faults() {
    use dualarm_sim::setup::plant::environment;
    let scenario = Scenario::from_toml(
        "extends = \"paper\"\n[[faults]]\nkind = \"supply_drop\"\nstart = 0.1\nduration = 0.1\nsize = 1.5e7\n\
         [[faults]]\nkind = \"mass_added\"\nstart = 0.15\nduration = 1.0\nsize = 50.0\n\
         [[faults]]\nkind = \"encoder_freeze\"\nstart = 0.3\nduration = 0.1\narm = 1\njoint = 2\n",
        None,
    )
    .unwrap();
    let closed = [[0.0; 7]; 2];
    let mut fresh = environment(&Setup::build(&scenario).unwrap()).unwrap();
    let mut rewound = environment(&Setup::build(&scenario).unwrap()).unwrap();
    let start = rewound.truth().state();
    for _ in 0..350 {
        rewound.step(&closed).unwrap();
    }
    rewound.set_state(&start, 0.0).unwrap();
    for k in 0..400 {
        let (a, b) = (fresh.measurements(), rewound.measurements());
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "tick {k}");
        fresh.step(&closed).unwrap();
        rewound.step(&closed).unwrap();
    }
}

#[test]
fn a_supply_drop_to_the_return_pressure_is_refused_naming_it() {
    use dualarm_sim::setup::plant::environment;
    let scenario = Scenario::from_toml(
        "extends = \"paper\"\n[[faults]]\nkind = \"supply_drop\"\nstart = 1.0\nduration = 0.5\nsize = 1.0\n",
        None,
    )
    .unwrap();
    let e = environment(&Setup::build(&scenario).unwrap())
        .err()
        .expect("refused");
    assert_eq!(e.key, "faults[0].size");
    assert!(e.to_string().contains("return pressure"), "{e}");
}
