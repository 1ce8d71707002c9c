//! One arm's VDC tick (IK mode (i), all adaptation, seven actuators) and the whole single-arm
//! closed loop, in the configuration that passed the accuracy tests (single-arm-circle).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dualarm_sim::Scenario;
use dualarm_sim::single_arm_run::SingleArmRun;
use dualarm_vdc_core::arm_controller::FlangeCommand;
use dualarm_vdc_core::{Twist, Wrench};
use std::hint::black_box;

fn controller(c: &mut Criterion) {
    let scenario = Scenario::load("single-arm-circle").unwrap();
    let mut run = SingleArmRun::new(&scenario).unwrap();
    // Into the circle, so that every filter, estimate and the IK are in a moving state.
    run.advance(3000);
    let controller = run.controller().clone();
    let start = *run.controller_state();
    let m = run.plant().measurements();
    let command = FlangeCommand::Pose {
        pose: run.plant().flange_pose(),
        twist: Twist::new(0.0, 0.13, 0.08, 0.0, 0.0, 0.0),
    };
    c.bench_function("arm VDC tick (IK mode i, adaptation, 7 actuators)", |b| {
        let mut state = start;
        b.iter(|| controller.tick(&mut state, black_box(&m), &command, &Wrench::zeros()))
    });
    let mut group = c.benchmark_group("single-arm-circle");
    group.sample_size(10);
    group.bench_function("12 s closed loop (plant, controller, log)", |b| {
        b.iter(|| {
            let mut r = SingleArmRun::new(&scenario).unwrap();
            r.advance(usize::MAX)
        })
    });
    group.finish();
}

criterion_group!(benches, controller);
criterion_main!(benches);
