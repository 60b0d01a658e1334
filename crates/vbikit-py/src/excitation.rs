//! `evaluate_profile(profile_json, x) -> (r, dr/dx, d2r/dx2)`.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use vbikit_core::excitation::{Profile, ProfileSpec};

use crate::error::{guarded, parse_json, to_py_err};

#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn evaluate_profile<'py>(
    py: Python<'py>,
    profile_json: &str,
    x: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let xs: Vec<f64> = x.as_array().to_vec();
    let out = py
        .detach(|| {
            guarded(|| {
                let spec: ProfileSpec = parse_json("profile", profile_json)?;
                let p = Profile::from_spec(&spec, "profile")?;
                let mut r = Vec::with_capacity(xs.len());
                let mut d1 = Vec::with_capacity(xs.len());
                let mut d2 = Vec::with_capacity(xs.len());
                for &xi in &xs {
                    let [a, b, c] = p.eval(xi);
                    r.push(a);
                    d1.push(b);
                    d2.push(c);
                }
                Ok((r, d1, d2))
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    Ok((out.0.into_pyarray(py), out.1.into_pyarray(py), out.2.into_pyarray(py)))
}

/// `profile_samples(profile_json) -> (x, r)` [m]: the grid and elevations of a synthesised
/// profile, the grid a run interpolates (`excitation::samples`).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn profile_samples<'py>(py: Python<'py>, profile_json: &str) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let (x, r) = py
        .detach(|| {
            guarded(|| {
                let spec: ProfileSpec = parse_json("profile", profile_json)?;
                vbikit_core::excitation::samples::synthesis_samples(&spec, "profile")
            })
        })
        .map_err(|e| to_py_err(py, e))?;
    Ok((x.into_pyarray(py), r.into_pyarray(py)))
}

/// `iso_class_gd(class) -> Gd(n0)` [m^3] of an ISO 8608 class letter (A-H): the core's table
/// (`excitation::psd`); an unknown class is a ConfigError on `class`.
#[pyfunction]
pub fn iso_class_gd(py: Python<'_>, class: &str) -> PyResult<f64> {
    vbikit_core::excitation::psd::iso_class_gd(class, "class").map_err(|e| to_py_err(py, e))
}

/// `iso_class_bounds(k) -> (lower, upper)` [m^3]: the bounds of Gd(n0) of ISO 8608 class
/// index k (0 = A; k = 8 gives the upper bound of H as its lower one).
#[pyfunction]
pub fn iso_class_bounds(k: usize) -> (f64, f64) {
    vbikit_core::excitation::psd::iso_class_bounds(k)
}

/// `iso_class_of(gd_n0) -> letter`: the ISO 8608 class whose bounds hold Gd(n0) [m^3]
/// (clipped to A..H).
#[pyfunction]
pub fn iso_class_of(gd_n0: f64) -> &'static str {
    vbikit_core::excitation::psd::iso_class_of(gd_n0)
}
