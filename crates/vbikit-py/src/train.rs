//! `train_runs(train_json)`: a train's expansion into vehicle runs, the core's
//! (`TrainSpec::runs`), so that Python computes none of it.

use pyo3::prelude::*;
use vbikit_core::train::TrainSpec;

use crate::error::{guarded, parse_json, to_py_err};

/// The vehicle runs of a train (the serde form of `TrainSpec`), one per wagon in train order,
/// as the JSON list of their `VehicleRunSpec`s. Raises ConfigError naming the field from
/// `train` (`train.wagons[1].offset`).
#[pyfunction]
pub fn train_runs(py: Python<'_>, train_json: &str) -> PyResult<String> {
    py.detach(|| {
        guarded(|| {
            let runs = parse_json::<TrainSpec>("train", train_json)?.runs("train")?;
            serde_json::to_string(&runs).map_err(|e| vbikit_core::CoreError::config("train", "runs", format!("cannot be written as JSON: {e}")))
        })
    })
    .map_err(|e| to_py_err(py, e))
}
