//! `PreparedModel.run_streamed(sink, sample=None, chunk_steps=4096, resume=None) -> dict`: a
//! run streamed to a Python sink (`vbikit_core::stream`), the GIL released while stepping and
//! taken for each call of the sink:
//!
//! - `sink.rows(step, rows) -> bool` (rows: the new history rows as `table_to_dict` gives
//!   them, with `_units` and `_dims`; a false return interrupts the run),
//! - `sink.wants_checkpoint(step) -> bool`,
//! - `sink.checkpoint(step, state: bytes) -> None`.
//!
//! Returns the non-history part of the run's table as a dict. An exception raised inside a
//! sink method is re-raised unchanged; Ctrl-C is seen at every chunk (and by the core's
//! interrupt check).

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use vbikit_core::observe::NamedArray;
use vbikit_core::stream::StreamSink;
use vbikit_core::{CoreError, PreparedModel};

use crate::error::{guarded, to_py_err};

/// The Python sink seen from the core; the first Python error is kept to be re-raised.
struct PySink {
    sink: Py<PyAny>,
    error: Option<PyErr>,
}

impl PySink {
    /// Call into Python; an error is kept and stops the run (`Interrupted` to the core).
    fn call<T>(&mut self, f: impl FnOnce(Python<'_>, &Py<PyAny>) -> PyResult<T>) -> Result<T, CoreError> {
        if self.error.is_some() {
            return Err(CoreError::Interrupted);
        }
        Python::attach(|py| match py.check_signals().and_then(|_| f(py, &self.sink)) {
            Ok(v) => Ok(v),
            Err(e) => {
                self.error = Some(e);
                Err(CoreError::Interrupted)
            }
        })
    }
}

impl StreamSink for PySink {
    fn rows(&mut self, step: usize, rows: Vec<NamedArray>) -> Result<bool, CoreError> {
        self.call(|py, sink| {
            let d = crate::observe::table_to_dict(py, rows)?;
            sink.call_method1(py, "rows", (step, d))?.is_truthy(py)
        })
    }

    fn wants_checkpoint(&mut self, step: usize) -> bool {
        // An error here stops the run at the next call (kept in `error`).
        self.call(|py, sink| sink.call_method1(py, "wants_checkpoint", (step,))?.is_truthy(py)).unwrap_or(false)
    }

    fn checkpoint(&mut self, step: usize, state: Vec<u8>) -> Result<(), CoreError> {
        self.call(|py, sink| sink.call_method1(py, "checkpoint", (step, PyBytes::new(py, &state))).map(|_| ()))
    }
}

/// The body of `PreparedModel.run_streamed` (see the module doc).
pub fn run_streamed<'py>(
    py: Python<'py>,
    model: &PreparedModel,
    sink: Py<PyAny>,
    sample: Option<u64>,
    chunk_steps: usize,
    resume: Option<&[u8]>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut sink = PySink { sink, error: None };
    let result = py.detach(|| {
        let run = std::panic::AssertUnwindSafe(|| model.run_streamed(sample, chunk_steps, resume, &mut sink));
        guarded(run)
    });
    if let Some(e) = sink.error.take() {
        return Err(e);
    }
    let table = result.map_err(|e| to_py_err(py, e))?;
    crate::observe::table_to_dict(py, table)
}
