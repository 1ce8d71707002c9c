//! Parameter errors that name the offending field.

use std::fmt;

/// An invalid or unknown parameter, named by its field so that a user can find it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The field's name as the user spells it (for example `bore`).
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl ParamError {
    /// An error on `field` with a human-readable `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

impl std::error::Error for ParamError {}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!("must be finite and > 0, got {value}"),
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!("must be finite and >= 0, got {value}"),
        ))
    }
}
