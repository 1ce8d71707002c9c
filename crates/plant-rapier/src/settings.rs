//! How rapier steps the machine.

/// The rapier engine's step and solver, and the tolerances a plant needs instead of a game's.
#[derive(Clone, Copy, Debug, PartialEq)]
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
