//! The two failures a user can meet: an invalid configuration (refused before computing)
//! and a numerical failure during a run (diverging or NaN state).

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// Invalid input: `field` is the dotted path of the offending value as the user wrote it
    /// (e.g. `vehicles[0].wheels[1].tyre_stiffness`), `value` its printed value, `rule` what
    /// it must satisfy.
    #[error("invalid configuration: {field} = {value}: {rule}")]
    Config { field: String, value: String, rule: String },
    /// Numerical failure at time step `step` (time `time` [s]).
    #[error("solver failed at step {step} (t = {time} s): {message}")]
    Solver { step: usize, time: f64, message: String },
}

pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    pub fn config(field: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> Self {
        CoreError::Config { field: field.into(), value: value.to_string(), rule: rule.into() }
    }
}

/// Refuse a value that is not finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CoreError::config(field, value, "must be finite and > 0"))
    }
}

/// Refuse a value that is not finite and non-negative.
pub fn require_non_negative(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(CoreError::config(field, value, "must be finite and >= 0"))
    }
}

/// Refuse a value that is not finite.
pub fn require_finite(field: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(CoreError::config(field, value, "must be finite"))
    }
}
