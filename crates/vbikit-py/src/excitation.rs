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
