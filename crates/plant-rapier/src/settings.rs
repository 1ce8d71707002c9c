//! How rapier steps the machine: the settings a scenario's `[plant.rapier]` table holds, their
//! defaults and their checks, in one place that the scenario, its key table and the plant read.

use dualarm_plant::error::PlantError;
use serde::Deserialize;

/// The rapier engine's step and solver, and the tolerances a plant needs instead of a game's.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RapierSettings {
    /// One rapier step (s): a whole number of them per control period. The actuators' states
    /// advance by one RK4 step over each.
    pub step: f64,
    /// rapier's solver substeps per step (`num_solver_iterations`).
    pub solver_iterations: usize,
    /// Projected Gauss–Seidel sweeps per substep (`num_internal_pgs_iterations`).
    pub pgs_iterations: usize,
}

impl Default for RapierSettings {
    fn default() -> Self {
        Self {
            step: 2.5e-4,
            solver_iterations: 4,
            pgs_iterations: 1,
        }
    }
}

impl RapierSettings {
    /// The most rapier steps per control period (a tick stays finite in time).
    pub const MAX_STEPS: usize = 10_000;
    /// The most solver substeps and Gauss–Seidel sweeps.
    pub const MAX_ITERATIONS: usize = 1000;

    /// The rapier steps per `control_period` (s), if the settings can run at it; the error
    /// names the scenario's key.
    pub fn steps_per_period(&self, control_period: f64) -> Result<usize, PlantError> {
        let steps = control_period / self.step;
        if !(self.step.is_finite()
            && self.step > 0.0
            && (1.0 - 1e-9..=Self::MAX_STEPS as f64).contains(&steps))
            || (steps - steps.round()).abs() > 1e-9 * steps
        {
            return Err(PlantError::InvalidInput {
                field: "plant.rapier.step",
                requirement: "a whole fraction of plant.control_period, from 1 to 10000 steps",
            });
        }
        for (field, n) in [
            ("plant.rapier.solver_iterations", self.solver_iterations),
            ("plant.rapier.pgs_iterations", self.pgs_iterations),
        ] {
            if !(1..=Self::MAX_ITERATIONS).contains(&n) {
                return Err(PlantError::InvalidInput {
                    field,
                    requirement: "an integer from 1 to 1000",
                });
            }
        }
        Ok(steps.round() as usize)
    }
}
