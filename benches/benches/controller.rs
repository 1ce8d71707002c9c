//! One arm's VDC tick (IK mode (i), all adaptation, seven actuators) and the whole single-arm
//! closed loop, in the configuration that passed the accuracy tests (single-arm-circle).
#![allow(missing_docs)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use dualarm_model::{Twist, Wrench};
use dualarm_plant::single_arm::ArmEnvironment;
use dualarm_sim::Scenario;
use dualarm_sim::closed_loop::ClosedLoop;
use dualarm_sim::setup::Setup;
use dualarm_sim::single_arm_run::SingleArmRun;
use dualarm_vdc_core::arm_controller::FlangeCommand;
use std::hint::black_box;

fn controller(c: &mut Criterion) {
    let scenario = Scenario::load("single-arm-circle").unwrap();
    let mut run = SingleArmRun::new(&Setup::build(&scenario).unwrap()).unwrap();
    // Into the circle, so that every filter, estimate and the IK are in a moving state.
    run.advance(3000);
    let controller = run.controller().clone();
    let start = *run.controller_state();
    let m = run.plant().measurements();
    let command = FlangeCommand::Pose {
        pose: run.plant().flange_pose(),
        twist: Twist::new(0.0, 0.13, 0.08, 0.0, 0.0, 0.0),
    };
    // Fed one reading tick after tick, the state walks away from any a run reaches (the reference
    // integrates, the estimates adapt): each batch of 1000 ticks starts from the run's state.
    let mut group = c.benchmark_group("arm VDC tick");
    group.bench_function(
        "IK mode i, adaptation, 7 actuators; 1000-tick batches from 3 s into the circle",
        |b| {
            b.iter_batched_ref(
                || start,
                |state| {
                    for _ in 0..1000 {
                        black_box(controller.tick(
                            state,
                            black_box(&m),
                            &command,
                            &Wrench::zeros(),
                        ));
                    }
                },
                BatchSize::SmallInput,
            )
        },
    );
    group.finish();
    let mut group = c.benchmark_group("single-arm-circle");
    group.sample_size(10);
    group.bench_function("12 s closed loop (plant, controller, log)", |b| {
        b.iter(|| {
            let mut r = SingleArmRun::new(&Setup::build(&scenario).unwrap()).unwrap();
            r.advance(usize::MAX)
        })
    });
    group.finish();
    dual(c);
}

/// The tick `dualarm reproduce` runs (both arms and the object, with all adaptation, IK and
/// actuator control) and a whole 12 s run of `paper` under CMC, plant in its default configuration.
fn dual(c: &mut Criterion) {
    use dualarm_sim::dual_arm_run::DualArmRun;
    use dualarm_sim::speed::tick_case;
    let scenario = Scenario::load("paper").unwrap();
    // CMC 3 s into the circle, driven as `DualArmRun` drives it (the case `dualarm bench` times).
    // Fed the same readings tick after tick, the controller's state walks away from any a run
    // reaches (its reference integrates, its estimates adapt): each batch of 1000 ticks starts
    // from a fresh case, as the speed report's batches do.
    let mut group = c.benchmark_group("CMC tick");
    group.sample_size(20);
    group.bench_function(
        "object level, both arms' VDC, IK mode ii; 1000-tick batches from 3 s into the run",
        |b| {
            b.iter_batched_ref(
                || tick_case(&Setup::build(&scenario).unwrap(), "cmc", 3000).unwrap(),
                |case| {
                    for _ in 0..1000 {
                        black_box(
                            case.control
                                .control()
                                .tick(black_box(&case.readings), &case.desired),
                        );
                    }
                },
                BatchSize::PerIteration,
            )
        },
    );
    group.finish();
    let mut group = c.benchmark_group("paper");
    group.sample_size(10);
    group.bench_function("12 s CMC closed loop (plant, controller, log)", |b| {
        b.iter(|| {
            let mut r = DualArmRun::new(&Setup::build(&scenario).unwrap(), Some("cmc")).unwrap();
            r.advance(usize::MAX)
        })
    });
    let rapier =
        Scenario::from_toml("extends = \"paper\"\n[plant]\nengine = \"rapier\"\n", None).unwrap();
    group.bench_function("12 s CMC closed loop on the rapier engine", |b| {
        b.iter(|| {
            let mut r = DualArmRun::new(&Setup::build(&rapier).unwrap(), Some("cmc")).unwrap();
            r.advance(usize::MAX)
        })
    });
    group.finish();
}

criterion_group!(benches, controller);
criterion_main!(benches);
