//! Core errors and panics to the Python exceptions defined in `vbikit.errors`.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use vbikit_core::CoreError;

/// Map a core error to `vbikit.errors.ConfigError(field, value, rule)` or
/// `vbikit.errors.SolverError(message, step, time)` (plain ValueError/RuntimeError if the
/// Python package cannot be imported).
pub fn to_py_err(py: Python<'_>, e: CoreError) -> PyErr {
    let text = e.to_string();
    let class = |name: &str| py.import("vbikit.errors").and_then(|m| m.getattr(name));
    let made = match &e {
        CoreError::Config { field, value, rule } => class("ConfigError").and_then(|c| c.call1((field.as_str(), value.as_str(), rule.as_str()))),
        CoreError::Solver { step, time, message } => class("SolverError").and_then(|c| c.call1((message.as_str(), *step, *time))),
    };
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(_) => match e {
            CoreError::Config { .. } => PyValueError::new_err(text),
            CoreError::Solver { .. } => PyRuntimeError::new_err(text),
        },
    }
}

/// Run `f` catching panics, so no Rust panic reaches Python as a crash: a panic becomes a
/// `SolverError` that says it is an internal error.
pub fn guarded<T>(f: impl FnOnce() -> Result<T, CoreError> + std::panic::UnwindSafe) -> Result<T, CoreError> {
    match std::panic::catch_unwind(f) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(CoreError::Solver { step: 0, time: 0.0, message: format!("internal error (please report): {what}") })
        }
    }
}

/// Parse a JSON configuration, reporting serde's message as a ConfigError on `what`.
pub fn parse_json<T: serde::de::DeserializeOwned>(what: &str, json: &str) -> Result<T, CoreError> {
    serde_json::from_str(json).map_err(|e| CoreError::config(what, "JSON", format!("cannot be read: {e}")))
}
