//! The sensor monitor on `paper`: a frozen encoder, a frozen stroke sensor, an encoder bias
//! step, a frozen chamber pressure transducer and a pressure bias step are each flagged within
//! 20 ms of their start, naming the reading, and cleared once the reading is consistent again; fault-free runs raise nothing and log what they logged without it,
//! the single arm's (`single-arm-circle`) too, whose frozen encoder is flagged as the dual arm's.
//! A valve's 30 % flow loss is found by the valve check within 50 ms and handed back once the
//! valve recovers.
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
    // (fault, the reading flagged first, why, which record: 0 the angles', 1 the pressures',
    // how many flags it raises, the latest it clears).
    for (fault, sensor, cause, which, raised, clears_by) in [
        (
            "kind = \"encoder_freeze\"",
            Sensor::Encoder,
            Cause::Frozen,
            0,
            1,
            4.2,
        ),
        (
            "kind = \"stroke_freeze\"",
            Sensor::Stroke,
            Cause::Frozen,
            0,
            1,
            4.2,
        ),
        (
            "kind = \"encoder_bias\"\nsize = 0.01",
            Sensor::Encoder,
            Cause::Departed,
            0,
            1,
            4.2,
        ),
        (
            "kind = \"pressure_freeze\"",
            Sensor::PressureA,
            Cause::Frozen,
            1,
            1,
            4.2,
        ),
        // Both chambers step by 20 bar at 4.0 s and back at 4.1 s, each flagged once; handed
        // back once a reading has moved without a jump for 100 ms after its last step (an
        // offset that persists cannot be told from the pressure): 4.201 s.
        (
            "kind = \"pressure_bias\"\nsize = 2e6",
            Sensor::PressureA,
            Cause::Departed,
            1,
            2,
            4.21,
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
                for (joint, recs) in joints.iter().enumerate() {
                    for (k, rec) in recs.iter().enumerate() {
                        let at = (arm, joint, k) == (0, 1, which);
                        assert_eq!(
                            rec.raised,
                            if at { raised } else { 0 },
                            "{kind} {fault}: arm {arm} joint {joint} record {k}: {rec:?}"
                        );
                    }
                }
            }
            let rec = records[0][1][which];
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
                (4.09..clears_by).contains(&cleared),
                "{kind} {fault}: cleared at {cleared}: {rec:?} {:?}",
                r.warnings()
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

/// A wrist sensor that drops out (reads zero) is flagged 10 ms in, named, replaced by the one the
/// other wrist implies with the last net wrench, and handed back once it reads again.
#[test]
fn a_dead_wrist_is_flagged_10_ms_in_and_handed_back_when_it_reads_again() {
    for kind in ["pc", "cmc"] {
        let r = run(
            "[[faults]]\nkind = \"wrist_dropout\"\nstart = 4.0\nduration = 0.2\narm = 1\n",
            4.5,
            kind,
        );
        let m = r.monitor().unwrap();
        let [w1, w2] = m.wrist_records();
        assert_eq!((w1.raised, w2.raised), (1, 0), "{kind}");
        let (t, e) = w1.first.unwrap();
        assert_eq!(
            (e.arm, e.sensor, e.cause),
            (0, Sensor::Wrist, Some(Cause::Frozen))
        );
        assert!((t - 4.010).abs() < 1e-9, "{kind}: flagged at {t} s");
        let cleared = w1.cleared.unwrap();
        assert!(
            (4.2..4.22).contains(&cleared),
            "{kind}: cleared at {cleared} s"
        );
        assert!(
            m.records()
                .iter()
                .flatten()
                .flatten()
                .all(|r| r.raised == 0)
        );
        let (_, flags) = r.log().find("wrist_flags").unwrap();
        let flagged: Vec<usize> = (0..flags.len() / 2)
            .filter(|&k| flags[2 * k] != 0.0)
            .collect();
        assert_eq!(flagged.first(), Some(&4010), "{kind}");
        assert!(flags.iter().skip(1).step_by(2).all(|&f| f == 0.0));
        let warnings = r.warnings();
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("arm 1 wrist sensor stopped changing")),
            "{kind}: {warnings:?}"
        );
    }
}

/// The channels of `on` are those of `off` bit for bit, and its monitor's flags (`sensor_flags`,
/// and a dual-arm run's `wrist_flags`), all zeros.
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
    let flag_channels = ["sensor_flags", "wrist_flags"];
    let mut added = 0;
    for name in flag_channels {
        if let Some((_, flags)) = on.find(name) {
            assert!(flags.iter().all(|&f| f == 0.0), "{name}");
            added += 1;
        }
    }
    assert!(on.find("sensor_flags").is_some());
    assert_eq!(logged.len(), off.channels().count() + added);
}

#[test]
fn a_fault_free_run_raises_nothing_and_logs_what_it_logged_without_the_monitor() {
    // Past the velocity step (2 s) and into the circle.
    let on = run("", 3.0, "cmc");
    let off = run("[monitor]\nenabled = false\n", 3.0, "cmc");
    let monitor = on.monitor().unwrap();
    assert!(
        monitor
            .records()
            .iter()
            .flatten()
            .flatten()
            .all(|r| r.raised == 0)
    );
    assert!(monitor.wrist_records().iter().all(|r| r.raised == 0));
    assert!(on.log().find("wrist_flags").is_some());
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
    assert!(records[0].iter().flatten().all(|r| r.raised == 0));
    assert!(off.monitor().is_none());
    same_but_the_flags(on.log(), off.log());
    assert_eq!(on.log().find("sensor_flags").unwrap().0.shape, [7]);
}

/// The single arm's joints fit the monitor as the dual arm's do: its encoders, strokes and
/// chamber pressures of a run (noise-free: the logged values are the readings), J2's encoder
/// held from 2.5 s (on the circle), are flagged 10 ms in, and the angle its stroke implies
/// replaces it to rounding. J4's chamber A transducer held from 2.7 s is flagged 10 ms in too, and
/// the pressure the required force implies with chamber B replaces it: given the force the true
/// pressures make (A_a p_a − A_b p_b), that is the true pressure to rounding. Nothing else is
/// flagged.
#[test]
fn the_single_arm_s_frozen_encoder_and_pressure_are_flagged_10_ms_in_and_replaced() {
    let r = single_arm("");
    let log = r.log();
    let (q, x, p) = (
        log.find("joint_angles").unwrap().1,
        log.find("strokes").unwrap().1,
        log.find("pressures").unwrap().1,
    );
    let s = Scenario::load("single-arm-circle").unwrap();
    let setup = Setup::build(&s).unwrap();
    let arm = setup.plant().arms[0].clone();
    let chambers = arm.actuators[3].model.chambers;
    let monitor = SensorMonitor::<1> {
        arms: [arm],
        settings: MonitorSettings {
            angle_threshold: 2e-3,
            freeze_ticks: 10,
            freeze_motion: 1e-4,
            pressure_threshold: 1e6,
            wrist_threshold: 200.0,
        },
    };
    let mut state = [[JointWatch::default(); DOF]; 1];
    let (freeze, frozen_pressure, ticks) = (2500, 2700, log.rows());
    let pressures = |k: usize| -> [[f64; 2]; DOF] {
        std::array::from_fn(|j| [p[2 * (DOF * k + j)], p[2 * (DOF * k + j) + 1]])
    };
    let mut events = Vec::new();
    let (mut worst, mut worst_pressure): (f64, f64) = (0.0, 0.0);
    for k in 0..ticks {
        let truth = pressures(k);
        let mut m = [ArmMeasurements {
            q: JointVector::from_column_slice(&q[DOF * k..DOF * (k + 1)]),
            strokes: x[DOF * k..DOF * (k + 1)].try_into().unwrap(),
            pressures: truth,
            ..Default::default()
        }];
        if k >= freeze {
            m[0].q[1] = q[DOF * freeze + 1];
        }
        if k >= frozen_pressure {
            m[0].pressures[3][0] = pressures(frozen_pressure)[3][0];
        }
        // The force the pressures make, as a controller tracking it perfectly would require.
        state[0][3].required_force =
            Some(chambers.area_a * truth[3][0] - chambers.area_b * truth[3][1]);
        let flagged = monitor.check(&mut state, &mut m, |e| events.push((k, e)));
        if flagged[0][1].any() {
            worst = worst.max((m[0].q[1] - q[DOF * k + 1]).abs());
        }
        if flagged[0][3].pressure {
            worst_pressure = worst_pressure.max((m[0].pressures[3][0] - truth[3][0]).abs());
        }
    }
    assert_eq!(events.len(), 2, "{events:?}");
    let (k, e) = events[0];
    assert_eq!((k, e.arm, e.joint), (freeze + 10, 0, 1));
    assert_eq!((e.sensor, e.cause), (Sensor::Encoder, Some(Cause::Frozen)));
    assert!(worst < 1e-9, "the replacement is {worst:.3e} rad off");
    let (k, e) = events[1];
    assert_eq!((k, e.arm, e.joint), (frozen_pressure + 10, 0, 3));
    assert_eq!(
        (e.sensor, e.cause),
        (Sensor::PressureA, Some(Cause::Frozen))
    );
    assert!(worst_pressure > 0.0);
    assert!(
        worst_pressure < 1e-6 * truth_scale(p),
        "the replacement is {worst_pressure:.3e} Pa off"
    );
}

/// The largest logged pressure (Pa), the scale of a pressure's rounding.
fn truth_scale(p: &[f64]) -> f64 {
    p.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn a_valve_s_flow_loss_is_found_within_50_ms_and_handed_back_when_it_recovers() {
    let fault = "[[faults]]\nkind = \"valve_flow_drop\"\nstart = 4.0\nduration = 1.0\narm = 1\njoint = 2\nsize = 0.7\n";
    for kind in ["pc", "cmc"] {
        let r = run(fault, 5.5, kind);
        let records = r.monitor().unwrap().valve_records();
        for (i, arm) in records.iter().enumerate() {
            for (j, (record, scale)) in arm.iter().enumerate() {
                if (i, j) != (0, 1) {
                    assert!(
                        record.first.is_none() && *scale == 1.0,
                        "{kind}: arm {i} J{j}"
                    );
                    continue;
                }
                let (t, e) = record.first.expect("the lossy valve is flagged");
                assert!((4.030..4.050).contains(&t), "{kind}: flagged at {t}");
                assert_eq!((e.arm, e.joint, e.sensor), (0, 1, Sensor::Valve));
                // The first rescaling is the ratio read then: between the loss and the
                // threshold, the averages still catching up with it.
                assert!((-0.3..-0.2).contains(&e.disagreement), "{kind}: {e:?}");
                assert_eq!(record.raised, 1, "{kind}");
                let cleared = record.cleared.expect("handed back");
                assert!(
                    (5.0..5.1).contains(&cleared),
                    "{kind}: cleared at {cleared}"
                );
                // Handed back within half the threshold of where it started (the gradient law
                // learns the rest), and no further.
                assert!((0.9..=1.0).contains(scale), "{kind}: {scale}");
            }
        }
        // The flags channel shows code 5 on arm 1's J2 alone, while the valve is flagged.
        let (_, flags) = r.log().find("sensor_flags").unwrap();
        let flagged: Vec<usize> = flags
            .chunks(2 * DOF)
            .enumerate()
            .filter(|(_, row)| row.iter().any(|&f| f != 0.0))
            .map(|(k, row)| {
                assert!(
                    row.iter()
                        .enumerate()
                        .all(|(c, &f)| f == if c == 1 { 5.0 } else { 0.0 })
                );
                k
            })
            .collect();
        let (first, last) = (flagged[0], flagged[flagged.len() - 1]);
        assert_eq!(last - first + 1, flagged.len(), "{kind}: one stretch");
        assert!(
            (4030..4050).contains(&first) && (5000..5100).contains(&last),
            "{kind}: {first}..{last}"
        );
    }
}
