//! Benchmarks of the dual-arm plant of the paper scenario, in its converged configuration.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dualarm_plant::dynamics::{Dynamics, derivative};
use dualarm_plant::environment::{Environment, RigidPlant};
use dualarm_sim::Scenario;
use dualarm_sim::setup::Setup;
use dualarm_sim::setup::plant::{rapier_plant, rigid_plant};
use std::hint::black_box;

fn plant(c: &mut Criterion) {
    let s = Scenario::load("paper").unwrap();
    let model = Setup::build(&s).unwrap().plant().clone();
    let state = model
        .rest_state(&Setup::build(&s).unwrap().path().start_pose())
        .unwrap();
    let x = state.to_vector();
    let mut commands = [[0.0; 7]; 2];
    commands[0][3] = 0.05;
    commands[1][3] = -0.05;
    // The hot path of every derivative, once per arm: M, h, the flange Jacobian and motion.
    let arm = &state.arms[0];
    let qd = arm.qd.map(|_| 0.1);
    c.bench_function(
        "arm terms (mass matrix, bias, flange Jacobian and motion)",
        |b| b.iter(|| black_box(&model.arms[0].model).terms(black_box(&arm.q), black_box(&qd))),
    );
    c.bench_function("plant derivative (both arms, object, 14 actuators)", |b| {
        b.iter(|| derivative(black_box(&model), black_box(&x), black_box(&commands), true))
    });
    // As the integrator evaluates it: the object's constant terms prepared once per period.
    let dynamics = Dynamics::new(&model).unwrap();
    c.bench_function("plant derivative, object terms prepared", |b| {
        b.iter(|| dynamics.derivative(black_box(&x), black_box(&commands), true))
    });
    // Valves closed from the hold: the plant rings but stays bounded however long criterion runs.
    let mut p = RigidPlant::new(model.clone(), &state).unwrap();
    let closed = [[0.0; 7]; 2];
    let steps = model.settings.substeps;
    c.bench_function(
        &format!(
            "plant 1 ms control period ({steps} step{} and the sensor read, {} evaluations)",
            if steps == 1 { "" } else { "s" },
            4 * steps
        ),
        |b| b.iter(|| p.step(black_box(&closed)).unwrap()),
    );
    // The same period on the rapier engine, beside the exact engine on the machine it simulates
    // (the cylinders lumped), from the same hold.
    let lumped = "extends = \"paper\"\n[plant]\nlumped_cylinders = true\n";
    let s = Scenario::from_toml(lumped, None).unwrap();
    let mut exact = rigid_plant(&Setup::build(&s).unwrap()).unwrap();
    c.bench_function(
        "plant 1 ms control period, exact engine, cylinders lumped",
        |b| b.iter(|| exact.step(black_box(&closed)).unwrap()),
    );
    let mut rapier = rapier_plant(&Setup::build(&s).unwrap()).unwrap();
    c.bench_function(
        &format!(
            "plant 1 ms control period, rapier engine ({} steps of {} ms)",
            (1e-3 / rapier.settings().step).round(),
            rapier.settings().step * 1e3
        ),
        |b| b.iter(|| rapier.step(black_box(&closed)).unwrap()),
    );
}

criterion_group!(benches, plant);
criterion_main!(benches);
