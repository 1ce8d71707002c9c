//! What the controller sees: encoders, strokes, chamber pressures and the wrist wrenches.
//! No rate is measured; the controller differentiates.

use crate::dynamics::PlantOutputs;
use crate::model::PlantModel;
use crate::state::PlantState;
use dualarm_vdc_core::{DOF, JointVector, Wrench};

/// One sample of every sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurements {
    /// Joint encoders (rad).
    pub q: [JointVector; 2],
    /// Actuator strokes: cylinder stroke (m) or vane angle (rad), per joint.
    pub strokes: [[f64; DOF]; 2],
    /// Chamber pressures (p_a, p_b) per joint (Pa).
    pub pressures: [[[f64; 2]; DOF]; 2],
    /// Wrist force/torque sensors: ^{Ti}F, the wrench arm i applies to the object, in {Ti} axes.
    pub wrist: [Wrench; 2],
}

/// Reads every sensor at a state with its outputs (noise-free).
pub fn measure(model: &PlantModel, s: &PlantState, out: &PlantOutputs) -> Measurements {
    Measurements {
        q: [s.arms[0].q, s.arms[1].q],
        strokes: std::array::from_fn(|i| {
            std::array::from_fn(|j| model.arms[i].stroke(j, s.arms[i].q[j], 0.0).0)
        }),
        pressures: std::array::from_fn(|i| {
            std::array::from_fn(|j| [s.arms[i].actuators[j].pa, s.arms[i].actuators[j].pb])
        }),
        wrist: out.grasp_wrenches,
    }
}
