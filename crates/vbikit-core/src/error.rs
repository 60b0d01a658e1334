//! The failures a user can meet: an invalid configuration (refused before computing), a
//! numerical failure during a run (diverging or NaN state), an allocation the machine could
//! not satisfy (after validation let it through: the memory limit was raised above what is
//! free), and an interrupt requested by the caller (Ctrl-C from Python).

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
    /// An allocation of `bytes` for `field` failed (`try_reserve`): a Python `MemoryError`,
    /// never an abort.
    #[error("out of memory: {field} needs {bytes} bytes that could not be allocated")]
    OutOfMemory { field: String, bytes: usize },
    /// The caller's interrupt check (see [`crate::interrupt`]) asked to stop.
    #[error("interrupted")]
    Interrupted,
}

pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    pub fn config(field: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> Self {
        CoreError::Config { field: field.into(), value: value.to_string(), rule: rule.into() }
    }
}

/// Reserve room for `additional` more elements in `v`, or fail with `OutOfMemory` naming
/// `field` (instead of the abort `Vec::reserve` gives).
pub fn try_reserve<T>(v: &mut Vec<T>, additional: usize, field: &str) -> Result<()> {
    v.try_reserve_exact(additional).map_err(|_| CoreError::OutOfMemory { field: field.into(), bytes: additional.saturating_mul(std::mem::size_of::<T>()) })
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
