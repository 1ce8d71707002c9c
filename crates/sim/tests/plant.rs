//! The dual-arm plant of the paper scenario: rest, physics from the logs, energy, convergence.
#![allow(missing_docs)]

use dualarm_plant::dynamics::{Commands, PlantOutputs, derivative};
use dualarm_plant::integrator::advance;
use dualarm_plant::model::PlantModel;
use dualarm_plant::state::{PlantState, StateVector};
use dualarm_sim::Scenario;
use dualarm_sim::plant_setup::{plant_model, start_pose};
use dualarm_vdc_core::internal_force::{Weight, grasp_wrenches, optimal_internal_wrench};

const CLOSED: Commands = [[0.0; 7]; 2];

fn paper() -> (PlantModel, PlantState) {
    let s = Scenario::load("paper").unwrap();
    let m = plant_model(&s).unwrap();
    let x0 = m.rest_state(&start_pose(&s)).unwrap();
    (m, x0)
}

fn outputs(m: &PlantModel, x: &StateVector) -> PlantOutputs {
    derivative(m, x, &CLOSED, true).unwrap().1
}

#[test]
fn rest_state_holds_with_the_minimum_contact_share_and_stays_at_rest() {
    let (m, s0) = paper();
    let x0 = s0.to_vector();
    let out = outputs(&m, &x0);
    let (u1, u2) = (m.object.grasp_left.u(), m.object.grasp_right.u());
    let weight = m.object.body.gravity_wrench(&(-m.gravity));
    let eta = optimal_internal_wrench(&u1, &u2, &weight, &Weight::identity()).unwrap();
    let (f1, f2) = grasp_wrenches(&u1, &u2, &weight, &eta);
    assert!(
        (out.grasp_wrenches[0] - f1).norm() < 1e-6,
        "{:?}",
        out.grasp_wrenches[0]
    );
    assert!((out.grasp_wrenches[1] - f2).norm() < 1e-6);
    // The sign convention: the arms push the object up with half its weight each.
    let half = 0.5 * 402.726 * 9.81;
    assert!((f1.fixed_rows::<3>(0).norm() - half).abs() < 1e-6);
    // Round-off of the 12 × 12 solve only: gravity alone would accelerate the joints at ~10 rad/s².
    assert!(out.joint_accelerations.iter().all(|a| a.norm() < 1e-7));
    assert!(out.object_acceleration.norm() < 1e-7);
    // Without internal leakage nothing moves; with the scenario's 1e-16 m³/(s·Pa) the loaded
    // cylinders sag by their leakage flow, about a micrometre per second at the object.
    let mut tight = m.clone();
    for arm in &mut tight.arms {
        for a in &mut arm.actuators {
            a.model.chambers.leakage = 0.0;
        }
    }
    for (model, bound) in [(&tight, 1e-9), (&m, 1e-5)] {
        let mut x = x0;
        for _ in 0..1000 {
            x = advance(model, &x, &CLOSED, 1e-3, model.settings.substeps).unwrap();
        }
        let s = PlantState::from_vector(&x);
        let drift = (s.object.position - s0.object.position).norm();
        assert!(drift < bound, "the object drifted {drift:e} m in 1 s");
        for i in 0..2 {
            assert!((s.arms[i].q - s0.arms[i].q).norm() < 10.0 * bound);
        }
    }
}
