//! The sensor monitor on `paper`: a frozen encoder, a frozen stroke sensor and an encoder bias
//! step are each flagged within 20 ms of their start, naming the reading, and cleared once the
//! reading is consistent again; fault-free runs raise nothing and log what they logged without it,
//! the single arm's (`single-arm-circle`) too, whose frozen encoder is flagged as the dual arm's.
#![allow(missing_docs)]

use dualarm_model::{ArmMeasurements, DOF, JointVector};
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::log::Log;
use dualarm_sim::setup::Setup;
use dualarm_sim::single_arm_run::SingleArmRun;
use dualarm_vdc_core::monitor::{Cause, JointWatch, MonitorSettings, Sensor, SensorMonitor};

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

/// The channels of `on` are those of `off` bit for bit, and its `sensor_flags`, all zeros.
fn same_but_the_flags(on: &Log, off: &Log) {
    let logged: Vec<_> = on.channels().collect();
    for (spec, values) in off.channels() {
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
    let (_, flags) = on.find("sensor_flags").unwrap();
    assert!(flags.iter().all(|&f| f == 0.0));
    assert_eq!(logged.len(), off.channels().count() + 1);
}

#[test]
fn a_fault_free_run_raises_nothing_and_logs_what_it_logged_without_the_monitor() {
    // Past the velocity step (2 s) and into the circle.
    let on = run("", 3.0, "cmc");
    let off = run("[monitor]\nenabled = false\n", 3.0, "cmc");
    let records = on.monitor().unwrap().records();
    assert!(records.iter().flatten().all(|r| r.raised == 0));
    assert!(off.monitor().is_none());
    same_but_the_flags(on.log(), off.log());
}

/// `single-arm-circle` to 3 s with `edit` appended.
fn single_arm(edit: &str) -> SingleArmRun {
    let s = Scenario::from_toml(
        &format!("extends = \"single-arm-circle\"\n[trajectory]\nduration = 3.0\n{edit}"),
        None,
    )
    .unwrap();
    let mut r = SingleArmRun::new(&Setup::build(&s).unwrap()).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished());
    r
}

#[test]
fn a_fault_free_single_arm_run_raises_nothing_and_logs_what_it_logged_without_the_monitor() {
    let on = single_arm("");
    let off = single_arm("[monitor]\nenabled = false\n");
    let records = on.monitor().unwrap().records();
    assert_eq!(records.len(), 1);
    assert!(records[0].iter().all(|r| r.raised == 0));
    assert!(off.monitor().is_none());
    same_but_the_flags(on.log(), off.log());
    assert_eq!(on.log().find("sensor_flags").unwrap().0.shape, [7]);
}

/// The single arm's joints fit the monitor as the dual arm's do: its encoders and strokes of a
/// run (noise-free: the logged angles are the encoders'), J2's encoder held from 2.5 s (on the
/// circle), are flagged 10 ms in, and the angle its stroke implies replaces it to rounding.
#[test]
fn the_single_arm_s_frozen_encoder_is_flagged_10_ms_in_and_replaced_by_its_stroke_s_angle() {
    let r = single_arm("");
    let log = r.log();
    let (q, x) = (
        log.find("joint_angles").unwrap().1,
        log.find("strokes").unwrap().1,
    );
    let s = Scenario::load("single-arm-circle").unwrap();
    let setup = Setup::build(&s).unwrap();
    let monitor = SensorMonitor::<1> {
        arms: [setup.plant().arms[0].clone()],
        settings: MonitorSettings {
            angle_threshold: 2e-3,
            freeze_ticks: 10,
            freeze_motion: 1e-4,
        },
    };
    let mut state = [[JointWatch::default(); DOF]; 1];
    let (freeze, ticks) = (2500, log.rows());
    let mut events = Vec::new();
    let mut worst: f64 = 0.0;
    for k in 0..ticks {
        let mut m = [ArmMeasurements {
            q: JointVector::from_column_slice(&q[DOF * k..DOF * (k + 1)]),
            strokes: x[DOF * k..DOF * (k + 1)].try_into().unwrap(),
            ..Default::default()
        }];
        if k >= freeze {
            m[0].q[1] = q[DOF * freeze + 1];
        }
        let flagged = monitor.check(&mut state, &mut m, |e| events.push((k, e)));
        if flagged[0][1] {
            worst = worst.max((m[0].q[1] - q[DOF * k + 1]).abs());
        }
    }
    let (k, e) = events[0];
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!((k, e.arm, e.joint), (freeze + 10, 0, 1));
    assert_eq!((e.sensor, e.cause), (Sensor::Encoder, Some(Cause::Frozen)));
    assert!(worst < 1e-9, "the replacement is {worst:.3e} rad off");
}
