//! `vehicle_model(vehicle_json) -> dict`: the generic matrices a built-in model expands to.
//! `builtin_vehicle(name) -> str`: the JSON spec of a built-in flexible truck by name.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vbikit_core::vehicle::VehicleSpec;

use crate::error::{guarded, parse_json, to_py_err};
use crate::simulation::matrix;

#[pyfunction]
pub fn vehicle_model<'py>(py: Python<'py>, vehicle_json: &str) -> PyResult<Bound<'py, PyDict>> {
    let (v, loads, total_mass) = guarded(|| {
        let spec: VehicleSpec = parse_json("vehicle", vehicle_json)?;
        let v = spec.build("vehicle")?;
        let loads = v.static_wheel_loads()?;
        let total_mass = spec.total_mass(&v);
        Ok((v, loads, total_mass))
    })
    .map_err(|e| to_py_err(py, e))?;
    let n = v.n_dof();
    let row_major = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> { (0..n).flat_map(|i| (0..n).map(move |j| m[(i, j)])).collect() };
    let d = PyDict::new(py);
    d.set_item("name", &v.name)?;
    d.set_item("dof_names", &v.dof_names)?;
    d.set_item("mass", matrix(py, row_major(&v.mass), n)?)?;
    d.set_item("damping", matrix(py, row_major(&v.damping), n)?)?;
    d.set_item("stiffness", matrix(py, row_major(&v.stiffness), n)?)?;
    d.set_item("gravity_load", v.gravity_load.as_slice().to_vec())?;
    let wheels = PyList::empty(py);
    for w in &v.wheels {
        let wd = PyDict::new(py);
        wd.set_item("x_offset", w.x_offset)?;
        wd.set_item("y_offset", w.y_offset)?;
        wd.set_item("dof", w.dof)?;
        wd.set_item("tyre_stiffness", w.tyre_stiffness)?;
        wd.set_item("tyre_damping", w.tyre_damping)?;
        wd.set_item("contact_mass", w.contact_mass)?;
        wd.set_item("applied_load", w.applied_load)?;
        wheels.append(wd)?;
    }
    d.set_item("wheels", wheels)?;
    d.set_item("static_wheel_loads", loads)?;
    d.set_item("total_mass", total_mass)?;
    Ok(d)
}

/// The JSON spec (`{"type": "flexible_truck", ...}`) of a built-in flexible truck by name.
#[pyfunction]
pub fn builtin_vehicle(py: Python<'_>, name: &str) -> PyResult<String> {
    let spec = vbikit_core::vehicle::flexible_body::builtin(name, "name").map_err(|e| to_py_err(py, e))?;
    serde_json::to_string(&VehicleSpec::FlexibleTruck(spec)).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}
