//! Why the plant could not go on: shared by the state's checks, the dynamics and every
//! environment.

/// Why the equations of motion could not be solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlantError {
    /// The closure system is singular: an arm's Jacobian lost rank.
    SingularClosure,
    /// The state holds a non-finite number.
    NonFinite,
    /// A state or parameter handed to the plant is not one it can take: `field` names it.
    InvalidInput {
        /// The field, as the caller spells it (`q`, `object_quaternion`, `supply_pressure`, ...).
        field: &'static str,
        /// What it must be.
        requirement: &'static str,
    },
}

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlantError::SingularClosure => {
                f.write_str("the closure is singular (an arm lost Jacobian rank)")
            }
            PlantError::NonFinite => f.write_str("the plant state became non-finite"),
            PlantError::InvalidInput { field, requirement } => {
                write!(f, "{field}: must be {requirement}")
            }
        }
    }
}

impl std::error::Error for PlantError {}
