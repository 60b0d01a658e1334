//! `validate(spec_json)`: every check and preparation step of `simulate` without stepping,
//! the one entry point through which Python reaches the rules of the core's schema; and the
//! memory checks Python needs before it builds something large itself.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use vbikit_core::linear::ride::RideSpec;
use vbikit_core::simulation::SimulationSpec;

use crate::error::{guarded, parse_json, to_py_err};

/// Validate a simulation (the serde form of `SimulationSpec`): builds the profiles, vehicles
/// and structure, checks stability, profile coverage and memory, and returns
/// `{n_steps, duration [s], estimated_bytes, memory_limit [bytes]}`. Raises ConfigError
/// naming the field, MemoryError, KeyboardInterrupt (Ctrl-C during preparation).
#[pyfunction]
pub fn validate<'py>(py: Python<'py>, spec_json: &str) -> PyResult<Bound<'py, PyDict>> {
    let summary = py
        .detach(|| {
            guarded(|| {
                let spec: SimulationSpec = parse_json("simulation", spec_json)?;
                vbikit_core::simulate::validate(&spec)
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    let d = PyDict::new(py);
    d.set_item("n_steps", summary.n_steps)?;
    d.set_item("duration", summary.duration)?;
    d.set_item("estimated_bytes", summary.estimated_bytes)?;
    d.set_item("memory_limit", summary.memory_limit)?;
    Ok(d)
}

/// Validate a ride study (the serde form of `RideSpec`): the car, its state space, the road.
#[pyfunction]
pub fn validate_ride(py: Python<'_>, ride_json: &str) -> PyResult<()> {
    py.detach(|| {
        guarded(|| {
            let spec: RideSpec = parse_json("ride", ride_json)?;
            spec.model().map(|_| ())
        })
    })
    .map_err(|e| to_py_err(py, e))
}

/// Refuse, before Python builds it, a beam of `n_elements` elements whose model would exceed
/// `memory_limit` [bytes] (default: half of the machine's memory); `field` names the input.
#[pyfunction]
#[pyo3(signature = (field, n_elements, memory_limit=None))]
pub fn check_beam_size(py: Python<'_>, field: &str, n_elements: f64, memory_limit: Option<f64>) -> PyResult<()> {
    let run = || {
        let limit = vbikit_core::validate::resolve_limit(memory_limit, "memory_limit")?;
        vbikit_core::validate::with_budget(limit, || vbikit_core::validate::claim_beam(field, n_elements))
    };
    run().map_err(|e| to_py_err(py, e))
}

/// The default memory limit [bytes]: half of the machine's (or cgroup's) memory.
#[pyfunction]
pub fn default_memory_limit() -> f64 {
    vbikit_core::validate::default_memory_limit()
}

/// Validate one part of a configuration on its own: `kind` "beam" (the beam's rules, the
/// mechanism check included), "vehicle" (the model built from it), "profile" (any road, rail
/// or wheel profile: every rule of building it, without synthesising a random one), "speed"
/// (a vehicle's speed, constant or history) or "track" (a track run's carrier: its own
/// rules; its Green's-function providers' are checked with the run) or "train" (its wagons and
/// offsets, `TrainSpec::runs`). Field paths in errors start with `kind`. Memory is
/// left to the run (its own limit): a part's claims are not counted here.
#[pyfunction]
pub fn check_part(py: Python<'_>, kind: &str, json: &str) -> PyResult<()> {
    let kind = kind.to_string();
    py.detach(|| {
        guarded(|| {
            vbikit_core::validate::rules_only(|| match kind.as_str() {
                "beam" => parse_json::<vbikit_core::structure::BeamSpec>("beam", json)?.validate("beam"),
                "vehicle" => parse_json::<vbikit_core::vehicle::VehicleSpec>("vehicle", json)?.build("vehicle").map(|_| ()),
                "profile" => {
                    let spec = parse_json::<vbikit_core::excitation::ProfileSpec>("profile", json)?;
                    vbikit_core::excitation::Profile::check(&spec, "profile").map(|_| ())
                }
                "speed" => parse_json::<vbikit_core::simulation::Speed>("speed", json)?.validate("speed"),
                "track" => parse_json::<vbikit_core::track::spec::TrackSpec>("track", json)?.validate_own("track"),
                "train" => parse_json::<vbikit_core::train::TrainSpec>("train", json)?.runs("train").map(|_| ()),
                other => Err(vbikit_core::CoreError::config("kind", other, "must be beam, vehicle, profile, speed, track or train")),
            })
        })
    })
    .map_err(|e| to_py_err(py, e))
}

/// `target_psd(profile_json, n) -> G(n)` [m^3]: the spectrum a random profile is synthesised
/// from, at spatial frequencies `n` [cycle/m].
#[pyfunction]
pub fn target_psd(py: Python<'_>, profile_json: &str, n: Vec<f64>) -> PyResult<Vec<f64>> {
    py.detach(|| {
        guarded(|| {
            let spec: vbikit_core::excitation::ProfileSpec = parse_json("profile", profile_json)?;
            vbikit_core::excitation::roads::target_psd(&spec, &n, "profile")
        })
    })
    .map_err(|e| to_py_err(py, e))
}
