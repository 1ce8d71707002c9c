//! Scenario errors that carry the dotted key of the offending entry.

use std::fmt;

/// An unknown, missing, malformed or physically impossible scenario entry.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// Dotted key of the entry, for example `arm.joints[1].cylinder.hydraulics.bore`.
    pub key: String,
    /// What is wrong with it.
    pub message: String,
}

impl ScenarioError {
    /// An error at `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Checks that every value is finite.
pub(crate) fn finite(key: &str, values: &[f64]) -> Result<(), ScenarioError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ScenarioError::new(key, "must be finite"))
    }
}
