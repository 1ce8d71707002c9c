//! Snapshots of the whole closed loop: a run restored from a snapshot taken at tick k continues
//! bit for bit as the uninterrupted run, under every controller, with sensor noise and a fault
//! active at k, at ticks before, at and inside the step window; its vector names every
//! continuous state once, and a vector written back changes exactly what it changed.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::{self, ClosedLoop};
use dualarm_sim::setup::Setup;
use dualarm_sim::snapshot::SnapshotError;

type Run = Box<dyn ClosedLoop + Sync>;

/// `base` run for 2.3 s (through the velocity step at 2 s) with `extra` TOML.
fn scenario(base: &str, extra: &str) -> Scenario {
    Scenario::from_toml(
        &format!("extends = \"{base}\"\n[trajectory]\nduration = 2.3\n{extra}"),
        None,
    )
    .unwrap()
}

fn run(s: &Scenario, kind: &str) -> Run {
    closed_loop::run(&Setup::build(s).unwrap(), Some(kind)).unwrap()
}

/// Every channel's rows as bits, by name.
fn rows(r: &dyn ClosedLoop) -> Vec<(&'static str, Vec<u64>)> {
    r.log()
        .channels()
        .map(|(spec, d)| (spec.name, d.iter().map(|v| v.to_bits()).collect()))
        .collect()
}

/// The metrics but the wall time, as exact text.
fn metrics(r: &dyn ClosedLoop) -> Vec<String> {
    r.metrics()
        .unwrap()
        .iter()
        .filter(|(spec, _)| spec.key != "wall_s")
        .map(|(spec, v)| format!("{} {v:?}", spec.key))
        .collect()
}

fn assert_same_tail(
    got: &[(&str, Vec<u64>)],
    want: &[(&str, Vec<u64>)],
    rows: usize,
    want_rows: usize,
    what: &str,
) {
    assert_eq!(got.len(), want.len());
    for ((name, g), (_, w)) in got.iter().zip(want) {
        let width = w.len() / want_rows;
        assert_eq!(g.len(), rows * width, "{what}: {name}");
        assert!(
            g[..] == w[w.len() - g.len()..],
            "{what}: channel {name} differs after the restore"
        );
    }
}

/// The contract: snapshots at `ticks` of a run of `kind`; the run finished, then restored to each
/// and finished again, logs and scores as the uninterrupted run, bit for bit; and a new run
/// restored from the middle one logs the uninterrupted run's rows from it on.
fn restores_bit_for_bit(s: &Scenario, kind: &str, ticks: [usize; 3]) {
    let mut r = run(s, kind);
    let mut snaps = Vec::new();
    for k in ticks {
        r.advance(k - r.log().ticks());
        let snap = r.snapshot();
        assert_eq!(snap.tick(), k);
        snaps.push(snap);
    }
    r.advance(usize::MAX);
    assert!(r.finished(), "{kind}: {:?}", r.error());
    let (want, want_metrics, want_rows) = (rows(&*r), metrics(&*r), r.log().rows());
    for snap in &snaps {
        r.restore(snap).unwrap();
        assert_eq!(r.log().ticks(), snap.tick());
        r.advance(usize::MAX);
        let what = format!("{kind} restored at tick {}", snap.tick());
        assert!(rows(&*r) == want, "{what}: the log differs");
        assert_eq!(metrics(&*r), want_metrics, "{what}");
    }
    let mut fresh = run(s, kind);
    fresh.restore(&snaps[1]).unwrap();
    fresh.advance(usize::MAX);
    let what = format!("a new {kind} run restored at tick {}", snaps[1].tick());
    assert_same_tail(&rows(&*fresh), &want, fresh.log().rows(), want_rows, &what);
    assert_eq!(metrics(&*fresh), want_metrics, "{what}");
}

/// The run's state at tick `k` as saved bits, loaded onto a run built anew: it finishes with
/// the uninterrupted run's rows from tick `k` on and its metrics, bit for bit.
fn continues_from_saved_bits(s: &Scenario, kind: &str, k: usize) {
    let mut whole = run(s, kind);
    whole.advance(k);
    let (names, words) = whole.snapshot().bits().unwrap();
    whole.advance(usize::MAX);
    assert!(whole.finished(), "{kind}: {:?}", whole.error());
    let mut fresh = run(s, kind);
    let saved = fresh.snapshot().with_bits(&names, &words).unwrap();
    fresh.restore(&saved).unwrap();
    assert_eq!((fresh.log().ticks(), fresh.log().rows()), (k, 0));
    fresh.advance(usize::MAX);
    let what = format!("a new {kind} run loaded with the bits of tick {k}");
    let want_rows = whole.log().rows();
    assert_same_tail(
        &rows(&*fresh),
        &rows(&*whole),
        fresh.log().rows(),
        want_rows,
        &what,
    );
    assert_eq!(
        fresh.log().rows_kept_total(),
        want_rows,
        "{what}: the rows count on"
    );
    assert_eq!(metrics(&*fresh), metrics(&*whole), "{what}");
}

/// Sensor noise from the plant's generator, and a fault spanning the middle snapshot.
const NOISY: &str = "[sensors]\nencoder_noise = 1e-5\npressure_noise = 1e4\nforce_noise = 2.0\n";

#[test]
fn pc_restores_bit_for_bit_with_noise_and_a_wrist_noise_fault() {
    let s = scenario(
        "paper",
        &format!(
            "{NOISY}[[faults]]\nkind = \"wrist_noise\"\nstart = 1.0\nduration = 1.5\nsize = 5.0\n"
        ),
    );
    restores_bit_for_bit(&s, "pc", [400, 1337, 2100]);
    continues_from_saved_bits(&s, "pc", 1337);
}

#[test]
fn pc_adaptive_restores_bit_for_bit_with_a_stuck_valve() {
    let s = scenario(
        "paper",
        &format!(
            "{NOISY}[[faults]]\nkind = \"valve_stuck\"\nstart = 1.2\nduration = 1.0\narm = 1\njoint = 2\n"
        ),
    );
    restores_bit_for_bit(&s, "pc-adaptive", [600, 1500, 2001]);
    continues_from_saved_bits(&s, "pc-adaptive", 1500);
}

#[test]
fn cmc_restores_bit_for_bit_with_a_decimated_log() {
    // log.every = 3: the restored run keeps the rows in the uninterrupted run's phase.
    let s = scenario(
        "paper",
        &format!(
            "{NOISY}[log]\nevery = 3\n[[faults]]\nkind = \"wrist_noise\"\nstart = 1.9\nduration = 0.4\nsize = 5.0\n"
        ),
    );
    restores_bit_for_bit(&s, "cmc", [250, 2000, 2222]);
    continues_from_saved_bits(&s, "cmc", 2000);
}

#[test]
fn vdc_restores_bit_for_bit() {
    let s = scenario("single-arm-circle", NOISY);
    restores_bit_for_bit(&s, "vdc", [300, 1200, 2050]);
    continues_from_saved_bits(&s, "vdc", 1201);
    continues_from_saved_bits(&s, "vdc", 0);
}

/// The faults that change the plant's parameters (a valve's flow, the supply's ramp, the
/// object's mass) and hold readings, active at the saved tick: their memory and the changed
/// parameters are in the bits.
#[test]
fn a_run_with_parameter_faults_continues_from_saved_bits() {
    let faults = "[[faults]]\nkind = \"valve_flow_drop\"\nstart = 0.8\nduration = 1.0\narm = 1\njoint = 2\nsize = 0.5\n\
                  [[faults]]\nkind = \"supply_drop\"\nstart = 1.0\nduration = 0.6\nsize = 150e5\n\
                  [[faults]]\nkind = \"mass_added\"\nstart = 1.1\nduration = 1.0\nsize = 20.0\n\
                  [[faults]]\nkind = \"encoder_freeze\"\nstart = 1.2\nduration = 0.5\narm = 2\njoint = 4\n";
    let s = scenario("paper", &format!("{NOISY}{faults}"));
    continues_from_saved_bits(&s, "cmc", 1300);
}

#[test]
fn saved_bits_of_another_run_or_a_rapier_run_are_refused() {
    let s = scenario("paper", "");
    let (names, words) = run(&s, "pc").snapshot().bits().unwrap();
    let cmc = run(&s, "cmc").snapshot();
    let e = cmc.with_bits(&names, &words).unwrap_err().to_string();
    assert!(e.contains("not of this run"), "{e}");
    let mut shorter = names.clone();
    shorter.pop();
    let e = run(&s, "pc")
        .snapshot()
        .with_bits(&shorter, &words)
        .unwrap_err();
    assert!(e.to_string().contains("names for"), "{e}");
    let rapier = scenario(
        "paper",
        "[plant]\nengine = \"rapier\"\nlumped_cylinders = true\n",
    );
    let e = run(&rapier, "cmc")
        .snapshot()
        .bits()
        .unwrap_err()
        .to_string();
    assert!(e.contains("plant.engine"), "{e}");
}

#[test]
fn a_vector_written_back_unchanged_is_the_snapshot_and_a_changed_entry_changes_it_alone() {
    let s = scenario("paper", NOISY);
    let mut r = run(&s, "cmc");
    r.advance(2050);
    let snap = r.snapshot();
    let (names, v) = (snap.names(), snap.vector());
    assert_eq!(names.len(), v.len());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();

    // Unchanged: the copy continues as the snapshot does, bit for bit.
    let same = snap.with_vector(&v).unwrap();
    assert_eq!(bits(&same.vector()), bits(&v));
    r.advance(100);
    let want = rows(&*r);
    r.restore(&same).unwrap();
    r.advance(100);
    assert!(rows(&*r) == want, "with_vector(vector()) runs differently");

    // One entry each of the plant and of the controller: that entry changes, nothing else.
    for (name, delta) in [
        ("arm1.J2.p_a", 1.0e4),
        ("arm2.J7.rate", 1.0e-3),
        ("object.velocity[y]", 1.0e-3),
        ("cmc.theta_O[0]", 1.0),
        ("cmc.arm2.J3.theta_v[1]", 1.0e-9),
    ] {
        let i = names.iter().position(|n| n == name).unwrap();
        let mut p = v.clone();
        p[i] += delta;
        let back = snap.with_vector(&p).unwrap().vector();
        for (j, (a, b)) in back.iter().zip(&p).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "{name} changed: {}", names[j]);
        }
        let mut moved = run(&s, "cmc");
        moved.restore(&snap.with_vector(&p).unwrap()).unwrap();
        moved.advance(1);
        r.restore(&snap).unwrap();
        r.advance(1);
        assert!(
            moved.snapshot().vector() != r.snapshot().vector(),
            "{name} changed nothing a tick later"
        );
    }

    // The orientation: a rotation vector, read back within rounding.
    let i = names
        .iter()
        .position(|n| n == "object.rotation[z]")
        .unwrap();
    let mut p = v.clone();
    p[i] += 1e-4;
    let back = snap.with_vector(&p).unwrap().vector();
    assert!((back[i] - p[i]).abs() < 1e-15, "{} vs {}", back[i], p[i]);

    let e = snap.with_vector(&v[1..]).unwrap_err();
    assert_eq!(
        e,
        SnapshotError::Length {
            expected: v.len(),
            got: v.len() - 1
        }
    );
    assert!(e.to_string().starts_with("vector:"), "{e}");
    let mut nan = v.clone();
    nan[0] = f64::NAN;
    assert!(matches!(
        snap.with_vector(&nan),
        Err(SnapshotError::Plant(_))
    ));
}

/// A streamed log (its rows cleared as they are written elsewhere): restored to a snapshot taken
/// after a clear, it drops the rows kept since; restored after a clear that followed the
/// snapshot, it holds none, and the rows it keeps from there on are the uninterrupted run's.
#[test]
fn a_streamed_log_restores_to_the_snapshot_s_rows() {
    let s = scenario("paper", "[log]\nevery = 2\n");
    let mut r = run(&s, "pc");
    r.advance(501);
    r.record_mut().log.clear_rows();
    r.advance(300);
    let snap = r.snapshot();
    let at_snapshot = rows(&*r);
    r.advance(200);
    r.restore(&snap).unwrap();
    assert!(rows(&*r) == at_snapshot);
    assert_eq!(r.log().rows_kept_total(), 401);
    r.advance(usize::MAX);
    let (want, want_rows) = (rows(&*r), r.log().rows());
    r.restore(&snap).unwrap();
    r.advance(100);
    r.record_mut().log.clear_rows();
    r.restore(&snap).unwrap();
    assert_eq!((r.log().rows(), r.log().ticks()), (0, 801));
    assert_eq!(r.log().rows_kept_total(), 401);
    r.advance(usize::MAX);
    assert_same_tail(&rows(&*r), &want, r.log().rows(), want_rows, "streamed");
    assert_eq!(r.log().rows(), want_rows - at_snapshot[0].1.len());
}

#[test]
fn names_are_unique_one_based_and_cover_plant_and_controller() {
    for (base, kind) in [
        ("paper", "pc"),
        ("paper", "pc-adaptive"),
        ("paper", "cmc"),
        ("single-arm-circle", "vdc"),
    ] {
        let snap = run(&scenario(base, ""), kind).snapshot();
        let names = snap.names();
        let unique: std::collections::HashSet<&String> = names.iter().collect();
        assert_eq!(unique.len(), names.len(), "{kind}: a name twice");
        assert_eq!(names.len(), snap.vector().len());
        assert_eq!(names[0], "arm1.J1.angle");
        for n in &names {
            assert!(
                !n.contains("arm0") && !n.contains("J0.") && !n.contains("B0."),
                "{n}"
            );
        }
        let has = |n: &str| names.iter().any(|m| m == n);
        assert!(has(&format!("{kind}.arm1.J1.q_d")), "{kind}");
        assert!(has(&format!("{kind}.arm1.B13.theta[12]")), "{kind}");
        assert!(has(&format!("{kind}.arm1.J7.friction.speed")), "{kind}");
        let dual = kind != "vdc";
        assert_eq!(has("arm2.J7.spool"), dual, "{kind}");
        assert_eq!(has("object.rotation[x]"), dual, "{kind}");
        assert_eq!(has("cmc.theta_O[12]"), kind == "cmc");
        assert_eq!(has("cmc.eta_desired_filtered[5]"), kind == "cmc");
        assert!(snap.discrete().iter().any(|(k, _)| *k == "tick"));
    }
}

#[test]
fn a_snapshot_of_another_kind_of_run_is_refused_and_changes_nothing() {
    let single = run(&scenario("single-arm-circle", ""), "vdc").snapshot();
    let mut dual = run(&scenario("paper", ""), "pc");
    dual.advance(10);
    assert!(matches!(
        dual.restore(&single),
        Err(SnapshotError::OtherRun(_))
    ));
    assert_eq!(dual.log().ticks(), 10);
    // Another controller has other log channels.
    let cmc = run(&scenario("paper", ""), "cmc").snapshot();
    assert!(matches!(
        dual.restore(&cmc),
        Err(SnapshotError::OtherRun(_))
    ));
    assert_eq!(dual.log().ticks(), 10);
}

/// rapier's world clones whole (its sets with their solver and contact history; new pipelines,
/// which hold a step's scratch alone): a rapier run restored continues bit for bit too.
#[test]
fn a_rapier_run_restores_bit_for_bit() {
    let s = scenario(
        "paper",
        "[plant]\nengine = \"rapier\"\nlumped_cylinders = true\n",
    )
    .with_overrides(&[("trajectory.duration".into(), toml::Value::Float(2.1))])
    .unwrap();
    restores_bit_for_bit(&s, "cmc", [300, 1000, 2020]);
}
