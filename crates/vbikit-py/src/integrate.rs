//! `newmark_beta(m, c, k, f, dt, x0, gamma, beta)`: the VBI lecture's listing for LTI systems.

use nalgebra::DMatrix;
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::prelude::*;
use vbikit_core::integrate::newmark_beta as core_newmark;
use vbikit_core::CoreError;

use crate::error::{guarded, to_py_err};
use crate::simulation::matrix;

fn square(name: &str, a: &PyReadonlyArray2<'_, f64>) -> Result<DMatrix<f64>, CoreError> {
    let s = a.as_array();
    let (r, c) = s.dim();
    if r != c {
        return Err(CoreError::config(name, format!("{r}x{c}"), "must be square"));
    }
    Ok(DMatrix::from_fn(r, c, |i, j| s[[i, j]]))
}

/// Integrate `m x'' + c x' + k x = f` (m, c, k: n x n; f: n_t x n; x0: 3 x n rows of
/// displacement, velocity, acceleration). Returns (t, x, dx, ddx) with x etc. n_t x n.
#[pyfunction]
#[pyo3(signature = (m, c, k, f, dt, x0, gamma=0.5, beta=0.25))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn newmark_beta<'py>(
    py: Python<'py>,
    m: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    k: PyReadonlyArray2<'py, f64>,
    f: PyReadonlyArray2<'py, f64>,
    dt: f64,
    x0: PyReadonlyArray2<'py, f64>,
    gamma: f64,
    beta: f64,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let conv = || -> Result<_, CoreError> {
        let (m, c, k) = (square("m", &m)?, square("c", &c)?, square("k", &k)?);
        let f: Vec<f64> = f.as_array().iter().cloned().collect();
        let x0a = x0.as_array();
        if x0a.dim().0 != 3 {
            return Err(CoreError::config("x0", format!("{} rows", x0a.dim().0), "needs 3 rows: displacement, velocity, acceleration"));
        }
        let rows: Vec<Vec<f64>> = (0..3).map(|i| x0a.row(i).to_vec()).collect();
        Ok((m, c, k, f, rows))
    };
    let (m, c, k, f, rows) = conv().map_err(|e| to_py_err(py, e))?;
    let n = m.nrows();
    let h = py.detach(|| guarded(|| core_newmark(&m, &c, &k, &f, dt, [&rows[0], &rows[1], &rows[2]], gamma, beta))).map_err(|e| to_py_err(py, e))?;
    Ok((h.time.into_pyarray(py).into_any(), matrix(py, h.displacement, n)?, matrix(py, h.velocity, n)?, matrix(py, h.acceleration, n)?))
}
