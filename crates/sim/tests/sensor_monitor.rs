//! The sensor monitor on `paper`: a frozen encoder, a frozen stroke sensor and an encoder bias
//! step are each flagged within 20 ms of their start, naming the reading, and cleared once the
//! reading is consistent again; fault-free runs raise nothing and log what they logged without it.
#![allow(missing_docs)]

use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::setup::Setup;
use dualarm_vdc_core::monitor::{Cause, Sensor};

/// `paper` to `duration` s with `edit` appended.
fn run(edit: &str, duration: f64, kind: &str) -> DualArmRun {
    let s = Scenario::from_toml(
        &format!("extends = \"paper\"\n[trajectory]\nduration = {duration}\n{edit}"),
        None,
    )
    .unwrap();
    let mut r = DualArmRun::new(&Setup::build(&s).unwrap(), Some(kind)).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished());
    r
}

#[test]
fn each_sensor_fault_is_flagged_within_20_ms_naming_the_reading() {
    for (fault, sensor, cause) in [
        ("kind = \"encoder_freeze\"", Sensor::Encoder, Cause::Frozen),
        ("kind = \"stroke_freeze\"", Sensor::Stroke, Cause::Frozen),
        (
            "kind = \"encoder_bias\"\nsize = 0.01",
            Sensor::Encoder,
            Cause::Departed,
        ),
    ] {
        for kind in ["pc", "cmc"] {
            let r = run(
                &format!("[[faults]]\n{fault}\nstart = 4.0\nduration = 0.1\narm = 1\njoint = 2\n"),
                4.4,
                kind,
            );
            let records = r.monitor().unwrap().records();
            for (arm, joints) in records.iter().enumerate() {
                for (joint, rec) in joints.iter().enumerate() {
                    assert_eq!(
                        rec.raised,
                        usize::from((arm, joint) == (0, 1)),
                        "{kind} {fault}"
                    );
                }
            }
            let rec = records[0][1];
            let (t, first) = rec.first.unwrap();
            assert_eq!(
                (first.sensor, first.cause),
                (sensor, Some(cause)),
                "{kind} {fault}: {rec:?}"
            );
            assert!(
                (4.0..=4.020).contains(&t),
                "{kind} {fault}: flagged at {t} s"
            );
            // Cleared after the fault's end (4.1 s), once the readings agree again.
            let cleared = rec.cleared.unwrap();
            assert!(
                (4.1..4.2).contains(&cleared),
                "{kind} {fault}: cleared at {cleared}"
            );
            let warnings = r.warnings();
            let named = format!("arm 1 J2 {}", sensor.name());
            assert!(
                warnings.iter().any(|w| w.contains(&named)),
                "{kind} {fault}: {warnings:?}"
            );
        }
    }
}

#[test]
fn a_fault_free_run_raises_nothing_and_logs_what_it_logged_without_the_monitor() {
    // Past the velocity step (2 s) and into the circle.
    let on = run("", 3.0, "cmc");
    let off = run("[monitor]\nenabled = false\n", 3.0, "cmc");
    let records = on.monitor().unwrap().records();
    assert!(records.iter().flatten().all(|r| r.raised == 0));
    assert!(off.monitor().is_none());
    let logged: Vec<_> = on.log().channels().collect();
    for (spec, values) in off.log().channels() {
        let (_, with) = logged.iter().find(|(s, _)| s.name == spec.name).unwrap();
        assert_eq!(values.len(), with.len(), "{}", spec.name);
        assert!(
            values
                .iter()
                .zip(with.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{} differs",
            spec.name
        );
    }
    let (_, flags) = on.log().find("sensor_flags").unwrap();
    assert!(flags.iter().all(|&f| f == 0.0));
    assert_eq!(logged.len(), off.log().channels().count() + 1);
}
