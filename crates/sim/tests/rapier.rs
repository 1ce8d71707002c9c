//! The rapier engine against the exact one on the machine both simulate (the cylinders lumped
//! onto their links): a static hold read through the welds' impulses, and whole `paper` runs
//! under CMC and PC.
#![allow(missing_docs)]

use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_plant::sensors::SensorModel;
use dualarm_plant_rapier::{RapierPlant, RapierSettings, Surroundings};
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::dual_arm_run::DualArmRun;
use dualarm_sim::metrics::MetricValue;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::engine_model;

fn paper(extra: &str) -> Scenario {
    Scenario::from_toml(&format!("extends = \"paper\"\n{extra}"), None).unwrap()
}

/// Valves closed for 1 s, the object's centre of mass 5 cm off {O} in every axis and the grasps
/// squeezing it by 3 kN: a frame, sign or moment-arm error in reading the welds' impulses would
/// show in the moments (which the offset makes large) or the squeeze. Both engines start from
/// the same state; the wrenches agree within 0.5 % and the object stays put in both.
#[test]
fn a_held_object_with_an_offset_centre_of_mass_reads_the_same_wrenches() {
    let s = paper("[object]\ncom = [0.05, 0.05, 0.05]\n");
    let setup = Setup::build(&s).unwrap();
    let model = engine_model(&setup, true).unwrap();
    let state = model
        .rest_state_holding(&setup.path().start_pose(), 1.0, 3000.0)
        .unwrap();
    let mut exact = RigidPlant::new(model.clone(), &state).unwrap();
    let mut rapier = RapierPlant::new(
        model,
        &state,
        SensorModel::default(),
        RapierSettings::default(),
        Surroundings::default(),
    )
    .unwrap();
    let closed = [[0.0; 7]; 2];
    for period in 0..=1000 {
        let (a, b) = (exact.truth(), rapier.truth());
        // After the first 20 ms, in which rapier's welds settle from the start.
        if period >= 20 && period % 50 == 0 {
            for i in 0..2 {
                let (fa, fb) = (a.grasp_wrenches[i], b.grasp_wrenches[i]);
                let force = (fa.fixed_rows::<3>(0) - fb.fixed_rows::<3>(0)).norm();
                let moment = (fa.fixed_rows::<3>(3) - fb.fixed_rows::<3>(3)).norm();
                assert!(
                    force <= 5e-3 * fa.fixed_rows::<3>(0).norm()
                        && moment <= 5e-3 * fa.fixed_rows::<3>(3).norm(),
                    "t = {} s, arm {}: exact {fa:?}, rapier {fb:?}",
                    exact.time(),
                    i + 1
                );
            }
            // The offset makes real moments: the test would not see a moment error otherwise.
            assert!(a.grasp_wrenches[0].fixed_rows::<3>(3).norm() > 100.0);
            let drift = (b.object.position - state.object.position).norm();
            assert!(drift < 1e-5, "rapier's object drifted {drift} m");
            let drift = (a.object.position - state.object.position).norm();
            assert!(drift < 1e-5, "the exact engine's object drifted {drift} m");
        }
        exact.step(&closed).unwrap();
        rapier.step(&closed).unwrap();
    }
}

fn run(kind: &str, engine: &str) -> DualArmRun {
    let s = paper(&format!(
        "[plant]\nengine = \"{engine}\"\nlumped_cylinders = true\n"
    ));
    let mut r = DualArmRun::new(&Setup::build(&s).unwrap(), Some(kind)).unwrap();
    r.advance(usize::MAX);
    assert!(r.finished(), "{kind} on {engine}: {:?}", r.error());
    r
}

/// `paper` on both engines: {O} within 0.05 mm RMS of each other over the run (0.5 mm asked),
/// every RMS metric within 3 % (5 % asked), the final mass estimate within 1 % (the maxima, which sit on friction transients,
/// are compared in docs/engines.md, not here).
#[test]
fn paper_runs_the_same_on_both_engines() {
    for kind in ["cmc", "pc"] {
        let (a, b) = (run(kind, "exact"), run(kind, "rapier"));
        let (pa, pb) = (
            a.log().find("object_position").unwrap().1,
            b.log().find("object_position").unwrap().1,
        );
        assert_eq!(pa.len(), pb.len());
        let rows = pa.len() / 3;
        let squares: f64 = pa
            .chunks(3)
            .zip(pb.chunks(3))
            .map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).powi(2)).sum::<f64>())
            .sum();
        let rms = (squares / rows as f64).sqrt();
        // The bound is 0.5 mm; measured 0.011 (CMC) and 0.022 mm (PC).
        assert!(rms < 5e-5, "{kind}: {{O}} differs by {rms} m RMS");
        let (ma, mb) = (a.metrics().unwrap(), b.metrics().unwrap());
        let mut compared = 0;
        for (spec, v) in ma.iter() {
            let tolerance = if spec.key.ends_with("_rms_m")
                || spec.key.ends_with("_rms_deg")
                || spec.key.ends_with("_rms_n")
                || spec.key.ends_with("_rms_nm")
            {
                // 5 % asked for; at most 1.5 % measured.
                0.03
            } else if spec.key == "mass_estimate_final_kg" {
                0.01
            } else {
                continue;
            };
            let (MetricValue::Number(x), Some(MetricValue::Number(y))) = (v, mb.get(spec.key))
            else {
                continue;
            };
            assert!(
                (y - x).abs() <= tolerance * x.abs(),
                "{kind}: {} exact {x}, rapier {y}",
                spec.key
            );
            compared += 1;
        }
        // Four RMS metrics and the mass estimate under CMC (PC has no estimate).
        assert!(
            compared >= 5 - usize::from(kind == "pc"),
            "{kind}: {compared}"
        );
    }
}

/// A state set from outside reads back as set (joints, actuators, the object's pose and twist in
/// {O} axes), and a new object mass acts on both engines alike: 100 kg added under closed valves
/// sinks the object the same way in both over 0.2 s.
#[test]
fn a_set_state_reads_back_and_a_new_object_acts_alike() {
    use dualarm_plant::environment::Parameter;
    // The centre of mass off {O}, so that the twist's conversion to and from rapier's
    // centre-of-mass velocity is exercised.
    let s = paper("[plant]\nlumped_cylinders = true\n[object]\ncom = [0.05, -0.03, 0.02]\n");
    let setup = Setup::build(&s).unwrap();
    let model = engine_model(&setup, true).unwrap();
    let state = model.rest_state(&setup.path().start_pose()).unwrap();
    let mut rapier = RapierPlant::new(
        model.clone(),
        &state,
        SensorModel::default(),
        RapierSettings::default(),
        Surroundings::default(),
    )
    .unwrap();
    let mut moved = state;
    moved.arms[0].qd[3] = 0.02;
    moved.arms[1].actuators[2].pa += 1e5;
    moved.object.twist = nalgebra::Vector6::new(0.01, -0.02, 0.03, 0.001, 0.002, -0.003);
    rapier.set_state(&moved, 4.0).unwrap();
    let back = rapier.truth().state();
    assert_eq!(rapier.time(), 4.0);
    assert_eq!(back.arms[1].actuators, moved.arms[1].actuators);
    assert!((back.arms[0].q - moved.arms[0].q).norm() < 1e-12);
    assert!((back.arms[0].qd - moved.arms[0].qd).norm() < 1e-12);
    assert!((back.object.position - moved.object.position).norm() < 1e-12);
    assert!(back.object.orientation.angle_to(&moved.object.orientation) < 1e-12);
    assert!(
        (back.object.twist - moved.object.twist).norm() < 1e-12,
        "{back:?}"
    );

    rapier.set_state(&state, 0.0).unwrap();
    let mut exact = RigidPlant::new(model.clone(), &state).unwrap();
    let mut heavier = model.object.body;
    heavier.mass += 100.0;
    for p in [&mut exact as &mut dyn Environment, &mut rapier] {
        p.set_parameter(Parameter::Object(heavier)).unwrap();
    }
    for _ in 0..200 {
        exact.step(&[[0.0; 7]; 2]).unwrap();
        rapier.step(&[[0.0; 7]; 2]).unwrap();
    }
    let (a, b) = (
        exact.truth().object.position,
        rapier.truth().object.position,
    );
    let sink = (state.object.position - a).norm();
    assert!(
        sink > 1e-4,
        "the extra mass should sink the object, moved {sink} m"
    );
    assert!((a - b).norm() < 0.05 * sink, "exact {a:?}, rapier {b:?}");
}

/// A plant rewound to its start runs as a fresh one, bit for bit: no solver or contact history
/// survives a set state.
#[test]
fn a_rewound_rapier_plant_runs_as_a_fresh_one() {
    let s = Scenario::load("pick-carry-place").unwrap();
    let build = || dualarm_sim::setup::plant::rapier_plant(&Setup::build(&s).unwrap()).unwrap();
    let mut commands = [[0.0; 7]; 2];
    commands[0][3] = 0.05;
    commands[1][3] = -0.05;
    let mut fresh = build();
    let start = fresh.truth().state();
    let mut rewound = build();
    for _ in 0..150 {
        rewound.step(&commands).unwrap();
    }
    rewound.set_state(&start, 0.0).unwrap();
    assert_eq!(rewound.truth(), fresh.truth());
    assert_eq!(rewound.measurements(), fresh.measurements());
    for _ in 0..100 {
        fresh.step(&[[0.0; 7]; 2]).unwrap();
        rewound.step(&[[0.0; 7]; 2]).unwrap();
    }
    assert_eq!(rewound.truth(), fresh.truth());
}
