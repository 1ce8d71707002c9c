//! Benchmarks of the fluid-power models.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dualarm_hydraulics::loaded_cylinder::{LoadedCylinder, STANDARD_GRAVITY};
use dualarm_hydraulics::valve::SpoolState;
use dualarm_hydraulics::{ActuatorState, CylinderParams, RotaryParams};
use std::hint::black_box;

fn moving_state() -> ActuatorState {
    ActuatorState {
        pa: 120e5,
        pb: 40e5,
        spool: SpoolState {
            position: 0.3,
            velocity: 2.0,
            reference: 0.4,
        },
        ..Default::default()
    }
}

fn actuator_derivative(c: &mut Criterion) {
    let cylinder = CylinderParams::default().actuator();
    let rotary = RotaryParams::default().actuator();
    let s = moving_state();
    c.bench_function("cylinder derivative", |b| {
        b.iter(|| {
            cylinder.derivative(
                black_box(&s),
                black_box(0.3),
                black_box(0.05),
                black_box(0.4),
            )
        })
    });
    c.bench_function("rotary derivative", |b| {
        b.iter(|| {
            rotary.derivative(
                black_box(&s),
                black_box(1.0),
                black_box(0.2),
                black_box(0.4),
            )
        })
    });
}

/// One 1 ms control period of the standalone cylinder at its default 20 RK4 substeps.
fn loaded_cylinder_period(c: &mut Criterion) {
    let sys = LoadedCylinder {
        actuator: CylinderParams::default().actuator(),
        mass: 500.0,
        gravity: STANDARD_GRAVITY,
    };
    let start = sys.rest(0.3, 0.0, 47.5e5);
    c.bench_function("loaded cylinder 1 ms period (20 substeps)", |b| {
        b.iter(|| sys.simulate(black_box(&start), &[0.4], &[0.0], 1e-3, 20))
    });
}

criterion_group!(benches, actuator_derivative, loaded_cylinder_period);
criterion_main!(benches);
