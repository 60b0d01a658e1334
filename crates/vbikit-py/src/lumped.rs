//! Lumped systems, linear analysis and ride comfort: JSON specs in, dicts of numpy
//! arrays out (core modules `lumped` and `linear`).

use nalgebra::DMatrix;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vbikit_core::linear::discrete::{impulse_response, step_response};
use vbikit_core::linear::iso2631::{comfort_label, comfort_reactions};
use vbikit_core::linear::ride::{ride_frequency_domain, ride_time_domain, RideSpec, RideStats};
use vbikit_core::linear::{complex_modes, frequency_response, siso_polynomials, undamped_modes, StateSpace};
use vbikit_core::lumped::{LumpedSystem, OutputSpec, SystemSpec};

use crate::error::{guarded, parse_json, to_py_err};
use crate::simulation::matrix;

fn rows(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)])).collect()
}

fn build(system_json: &str, outputs_json: Option<&str>) -> Result<(LumpedSystem, StateSpace), vbikit_core::CoreError> {
    let spec: SystemSpec = parse_json("system", system_json)?;
    let sys = spec.build()?;
    let outs = match outputs_json {
        Some(j) => {
            let o: Vec<OutputSpec> = parse_json("outputs", j)?;
            sys.outputs(&o)?
        }
        None => sys.model.displacement_outputs(),
    };
    let ss = sys.model.state_space(&outs)?;
    Ok((sys, ss))
}

/// `lumped_system(system_json, outputs_json=None) -> dict`: M, C, K, B0, B1, the state space
/// (A, B, C, D), undamped modes and damped eigenvalues.
#[pyfunction]
#[pyo3(signature = (system_json, outputs_json=None))]
pub fn lumped_system<'py>(py: Python<'py>, system_json: &str, outputs_json: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
    let (sys, ss, modes, damped) = py
        .detach(|| {
            guarded(|| {
                let (sys, ss) = build(system_json, outputs_json)?;
                let modes = undamped_modes(&sys.model.mass, &sys.model.stiffness)?;
                let damped = complex_modes(&ss.a, sys.model.n_dof())?;
                Ok((sys, ss, modes, damped))
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    let m = &sys.model;
    let d = PyDict::new(py);
    d.set_item("dof_names", &m.dof_names)?;
    d.set_item("input_names", &m.input_names)?;
    d.set_item("output_names", &ss.output_names)?;
    for (k, v) in [
        ("mass", &m.mass),
        ("damping", &m.damping),
        ("stiffness", &m.stiffness),
        ("b0", &m.b0),
        ("b1", &m.b1),
        ("a", &ss.a),
        ("b", &ss.b),
        ("c", &ss.c),
        ("d", &ss.d),
        ("mode_shapes", &modes.shapes),
    ] {
        d.set_item(k, matrix(py, rows(v), v.ncols())?)?;
    }
    d.set_item("frequencies_hz", modes.frequencies_hz)?;
    d.set_item("eigenvalues_re", damped.iter().map(|x| x.mode.eigenvalue.re).collect::<Vec<_>>())?;
    d.set_item("eigenvalues_im", damped.iter().map(|x| x.mode.eigenvalue.im).collect::<Vec<_>>())?;
    d.set_item("damped_frequencies_hz", damped.iter().map(|x| x.mode.damped_frequency_hz).collect::<Vec<_>>())?;
    d.set_item("damping_ratios", damped.iter().map(|x| x.mode.damping_ratio).collect::<Vec<_>>())?;
    // Complex mode shapes: column k is the right eigenvector of eigenvalue k (2n states).
    let ns = ss.a.nrows();
    let re: Vec<f64> = (0..ns).flat_map(|i| damped.iter().map(move |x| x.shape[i].re)).collect();
    let im: Vec<f64> = (0..ns).flat_map(|i| damped.iter().map(move |x| x.shape[i].im)).collect();
    d.set_item("complex_shapes_re", matrix(py, re, damped.len())?)?;
    d.set_item("complex_shapes_im", matrix(py, im, damped.len())?)?;
    Ok(d)
}

/// `lumped_frequency_response(system_json, outputs_json, freqs) -> (re, im)`, each
/// `n_f x (p*m)` row-major per frequency (reshape to `(n_f, p, m)`).
#[pyfunction]
#[pyo3(signature = (system_json, outputs_json, freqs))]
pub fn lumped_frequency_response<'py>(
    py: Python<'py>,
    system_json: &str,
    outputs_json: Option<&str>,
    freqs: Vec<f64>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let (re, im, pm) = py
        .detach(|| {
            guarded(|| {
                let (_, ss) = build(system_json, outputs_json)?;
                let h = frequency_response(&ss, &freqs);
                let pm = ss.c.nrows() * ss.b.ncols();
                let mut re = Vec::with_capacity(h.len() * pm);
                let mut im = Vec::with_capacity(h.len() * pm);
                for hk in &h {
                    for i in 0..hk.nrows() {
                        for j in 0..hk.ncols() {
                            re.push(hk[(i, j)].re);
                            im.push(hk[(i, j)].im);
                        }
                    }
                }
                Ok((re, im, pm))
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    Ok((matrix(py, re, pm)?, matrix(py, im, pm)?))
}

/// `lumped_transfer_polynomials(system_json, outputs_json, output, input) -> (num, den)`,
/// highest power first.
#[pyfunction]
#[pyo3(signature = (system_json, outputs_json, output, input))]
pub fn lumped_transfer_polynomials(
    py: Python<'_>,
    system_json: &str,
    outputs_json: Option<&str>,
    output: usize,
    input: usize,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    guarded(|| {
        let (_, ss) = build(system_json, outputs_json)?;
        let ss = ss.select(&[input], &[output])?;
        siso_polynomials(&ss, 0, 0)
    })
    .map_err(|e| to_py_err(py, e))
}

/// `lumped_time_response(system_json, outputs_json, input, dt, n_t, kind) -> (n_t x p,
/// direct_feedthrough)` for `kind` "step" or "impulse"; `direct_feedthrough` is column
/// `input` of D (the Dirac weight of the impulse response; the step's jump at t = 0).
#[pyfunction]
#[pyo3(signature = (system_json, outputs_json, input, dt, n_t, kind))]
pub fn lumped_time_response<'py>(
    py: Python<'py>,
    system_json: &str,
    outputs_json: Option<&str>,
    input: usize,
    dt: f64,
    n_t: usize,
    kind: &str,
) -> PyResult<(Bound<'py, PyAny>, Vec<f64>)> {
    let kind = kind.to_string();
    let (y, p, dft) = py
        .detach(|| {
            guarded(|| {
                let (_, ss) = build(system_json, outputs_json)?;
                let (y, dft) = match kind.as_str() {
                    "step" => (step_response(&ss, input, dt, n_t)?, ss.d.column(input).iter().copied().collect()),
                    "impulse" => {
                        let r = impulse_response(&ss, input, dt, n_t)?;
                        (r.outputs, r.direct_feedthrough)
                    }
                    other => return Err(vbikit_core::CoreError::config("kind", other, "must be \"step\" or \"impulse\"")),
                };
                Ok((y, ss.c.nrows(), dft))
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    Ok((matrix(py, y, p)?, dft))
}

/// `lumped_static_response(system_json, inputs) -> list` (reduced coordinates).
#[pyfunction]
pub fn lumped_static_response(py: Python<'_>, system_json: &str, inputs: Vec<f64>) -> PyResult<Vec<f64>> {
    guarded(|| {
        let spec: SystemSpec = parse_json("system", system_json)?;
        Ok(spec.build()?.static_response(&inputs)?.as_slice().to_vec())
    })
    .map_err(|e| to_py_err(py, e))
}

/// `lumped_vehicle(system_json) -> str`: the generic vehicle (JSON of a `generic`
/// VehicleSpec), so a user-built system can cross a bridge.
#[pyfunction]
pub fn lumped_vehicle(py: Python<'_>, system_json: &str) -> PyResult<String> {
    guarded(|| {
        let spec: SystemSpec = parse_json("system", system_json)?;
        let v = spec.build()?.to_vehicle()?;
        let n = v.n_dof();
        let m = |a: &DMatrix<f64>| (0..n).map(|i| (0..n).map(|j| a[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>();
        let g = vbikit_core::vehicle::VehicleSpec::Generic {
            name: Some(v.name.clone()),
            dof_names: Some(v.dof_names.clone()),
            mass: m(&v.mass),
            damping: m(&v.damping),
            stiffness: m(&v.stiffness),
            gravity_load: v.gravity_load.as_slice().to_vec(),
            wheels: v.wheels.clone(),
        };
        serde_json::to_string(&g).map_err(|e| vbikit_core::CoreError::config("system", "vehicle", e.to_string()))
    })
    .map_err(|e| to_py_err(py, e))
}

fn stats_dict<'py>(py: Python<'py>, s: &RideStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("output_names", &s.output_names)?;
    d.set_item("rms", &s.rms)?;
    d.set_item("peak", &s.peak)?;
    d.set_item("weighted_rms", s.weighted_rms)?;
    d.set_item("comfort", &s.comfort)?;
    d.set_item("damper_power", &s.damper_power)?;
    Ok(d)
}

/// `ride_time(ride_json, record) -> dict` (ride study, time domain).
#[pyfunction]
#[pyo3(signature = (ride_json, record=false))]
pub fn ride_time<'py>(py: Python<'py>, ride_json: &str, record: bool) -> PyResult<Bound<'py, PyDict>> {
    let run = py
        .detach(|| {
            guarded(|| {
                let spec: RideSpec = parse_json("ride", ride_json)?;
                ride_time_domain(&spec, record)
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    let d = stats_dict(py, &run.stats)?;
    let p = run.stats.output_names.len();
    d.set_item("time", run.time)?;
    d.set_item("outputs", matrix(py, run.outputs, p)?)?;
    d.set_item("road", matrix(py, run.road, 4)?)?;
    d.set_item("control", matrix(py, run.control, 4)?)?;
    d.set_item("energy_input", run.energy_input)?;
    d.set_item("energy_change", run.energy_change)?;
    d.set_item("energy_dissipated", run.energy_dissipated)?;
    Ok(d)
}

/// `ride_frequency(ride_json, freqs) -> dict` (response PSDs `n_f x p` and statistics).
#[pyfunction]
pub fn ride_frequency<'py>(py: Python<'py>, ride_json: &str, freqs: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
    let (psd, stats) = py
        .detach(|| {
            guarded(|| {
                let spec: RideSpec = parse_json("ride", ride_json)?;
                ride_frequency_domain(&spec, &freqs)
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    let d = stats_dict(py, &stats)?;
    d.set_item("psd", matrix(py, psd, stats.output_names.len())?)?;
    Ok(d)
}

/// `comfort(a_w) -> (label, reactions)`: ISO 2631-1 Annex C label (milder one in an overlap)
/// and every reaction whose range contains `a_w`.
#[pyfunction]
pub fn comfort(a_w: f64) -> (String, Vec<String>) {
    (comfort_label(a_w).to_string(), comfort_reactions(a_w).iter().map(|s| s.to_string()).collect())
}
