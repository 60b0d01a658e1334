//! `simulate(spec_json, progress=None) -> dict` of numpy arrays, and `PreparedModel`
//! (`prepare(spec_json)`): `run(sample=None, progress=None) -> dict`,
//! `run_many(samples, threads=None, progress=None) -> list[dict]`.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vbikit_core::simulation::{SimulationResult, SimulationSpec};
use vbikit_core::{CoreError, PreparedModel as CoreModel};

use crate::error::{guarded, parse_json, to_py_err};

/// Row-major `n_t x n` vector to a 2-D array.
pub fn matrix<'py>(py: Python<'py>, v: Vec<f64>, n_cols: usize) -> PyResult<Bound<'py, PyAny>> {
    let n_rows = v.len().checked_div(n_cols).unwrap_or(0);
    Ok(v.into_pyarray(py).reshape([n_rows, n_cols])?.into_any())
}

/// Python is attached (GIL taken, signals checked, `progress` called) at most this often
/// during a run, and at its end: the core offers a report every 1/200 of the run, and taking
/// the GIL each time cost ~2% of a 13 ms run.
const REPORT_INTERVAL: Duration = Duration::from_millis(50);

/// The core's progress reports turned into Python: at most every [`REPORT_INTERVAL`] (and at
/// the end) it attaches to Python, checks for signals and calls `progress(done, total)`; the
/// first Python error of either (Ctrl-C, a raising callback) is kept and the report asks the
/// run to stop. Shared by reference between the workers of a pool (`run_many.rs`).
pub struct Reporter {
    progress: Option<Py<PyAny>>,
    last: Mutex<Instant>,
    interrupt: Mutex<Option<PyErr>>,
}

impl Reporter {
    pub fn new(progress: Option<Py<PyAny>>) -> Self {
        Reporter { progress, last: Mutex::new(Instant::now()), interrupt: Mutex::new(None) }
    }

    /// One report from the core: `false` asks the run to stop (a Python error is kept).
    pub fn report(&self, done: usize, total: usize) -> bool {
        {
            let mut last = self.last.lock().unwrap_or_else(|p| p.into_inner());
            if done < total && last.elapsed() < REPORT_INTERVAL {
                return true;
            }
            *last = Instant::now();
        }
        Python::attach(|py| {
            let outcome = py.check_signals().and_then(|_| match &self.progress {
                Some(cb) => cb.call1(py, (done, total)).map(|_| ()),
                None => Ok(()),
            });
            match outcome {
                Ok(()) => true,
                Err(e) => {
                    self.keep(e);
                    false
                }
            }
        })
    }

    /// Keep `e` as the run's interrupt unless one is kept already.
    pub fn keep(&self, e: PyErr) {
        let mut slot = self.interrupt.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    /// The kept interrupt, if any.
    pub fn into_interrupt(self) -> Option<PyErr> {
        self.interrupt.into_inner().unwrap_or_else(|p| p.into_inner())
    }
}

/// Run `f` with the GIL released, reporting through a [`Reporter`]: a Python error from a
/// report (Ctrl-C, a raising callback) interrupts the run and is re-raised.
fn detached<T: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    f: impl FnOnce(&mut (dyn FnMut(usize, usize) -> bool + Send)) -> Result<T, CoreError> + Send,
) -> PyResult<T> {
    let reporter = Reporter::new(progress);
    let result = py.detach(|| {
        let mut report = |done: usize, total: usize| reporter.report(done, total);
        let report = std::panic::AssertUnwindSafe(&mut report);
        let f = std::panic::AssertUnwindSafe(f);
        guarded(move || {
            let (report, f) = (report, f);
            (f.0)(report.0)
        })
    });
    if let Some(e) = reporter.into_interrupt() {
        return Err(e);
    }
    result.map_err(|e| to_py_err(py, e))
}

/// Run a simulation described by `spec_json` (the serde form of `SimulationSpec`). The GIL is
/// released while stepping; `progress(done, total)` is called at most every 50 ms and at
/// the end; Ctrl-C stops the run with KeyboardInterrupt (within 50 ms).
#[pyfunction]
#[pyo3(signature = (spec_json, progress=None))]
pub fn simulate<'py>(py: Python<'py>, spec_json: &str, progress: Option<Py<PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let spec: SimulationSpec = parse_json("simulation", spec_json).map_err(|e| to_py_err(py, e))?;
    let r = detached(py, progress, |report| vbikit_core::simulate(&spec, report))?;
    result_to_dict(py, r)
}

/// A simulation validated, assembled and factored once (`prepare(spec_json)`), to run many
/// times: `run(sample=None)` one realisation of its random profiles, `run_many(samples,
/// threads=None)` several in parallel (GIL released, results in input order, identical to
/// serial runs).
#[pyclass(frozen, module = "vbikit._core", name = "PreparedModel")]
pub struct PreparedModel {
    model: CoreModel,
}

/// Validate and prepare `spec_json` (assembly, factorisation, vehicles, profiles);
/// `streamed=True`: for `run_streamed`, the whole run's recording not claimed against the
/// memory limit.
#[pyfunction]
#[pyo3(signature = (spec_json, streamed=false))]
pub fn prepare(py: Python<'_>, spec_json: &str, streamed: bool) -> PyResult<PreparedModel> {
    let spec: SimulationSpec = parse_json("simulation", spec_json).map_err(|e| to_py_err(py, e))?;
    let model = detached(py, None, |_| if streamed { vbikit_core::simulate::prepare_streamed(&spec) } else { vbikit_core::simulate::prepare(&spec) })?;
    Ok(PreparedModel { model })
}

#[pymethods]
impl PreparedModel {
    /// Number of time steps of one run.
    #[getter]
    fn n_steps(&self) -> usize {
        self.model.n_steps()
    }

    /// One run: the profiles as configured (`sample=None`) or realisation `sample` of every
    /// random profile.
    #[pyo3(signature = (sample=None, progress=None))]
    fn run<'py>(&self, py: Python<'py>, sample: Option<u64>, progress: Option<Py<PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        let r = detached(py, progress, |report| self.model.run(sample, report))?;
        result_to_dict(py, r)
    }

    /// One run streamed to `sink` in chunks of `chunk_steps` steps, resumable from a
    /// checkpoint's bytes (`resume`); returns the non-history table (see `stream.rs`).
    #[pyo3(signature = (sink, sample=None, chunk_steps=4096, resume=None))]
    fn run_streamed<'py>(
        &self,
        py: Python<'py>,
        sink: Py<PyAny>,
        sample: Option<u64>,
        chunk_steps: usize,
        resume: Option<std::borrow::Cow<'_, [u8]>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::stream::run_streamed(py, &self.model, sink, sample, chunk_steps, resume.as_deref())
    }

    /// One run per entry of `samples` on `threads` threads (None: one per core);
    /// `progress(runs_done, runs_total)`; `wrap(dict)`, when given, makes each list entry
    /// from its dict (called in input order while the later samples run: `run_many.rs`).
    #[pyo3(signature = (samples, threads=None, progress=None, wrap=None))]
    fn run_many<'py>(
        &self,
        py: Python<'py>,
        samples: Vec<u64>,
        threads: Option<usize>,
        progress: Option<Py<PyAny>>,
        wrap: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyList>> {
        crate::run_many::run_many(py, &self.model, &samples, threads, progress, wrap)
    }

    /// Ensemble statistics over `samples` (Welford, folded in sample order): a dict of named
    /// arrays (`NAME.mean`, `NAME.std`, `NAME.peak_abs.mean`, `daf_ensemble`, ...) with
    /// `n_samples`, `_units` and `_dims`.
    #[pyo3(signature = (samples, threads=None, progress=None))]
    fn statistics<'py>(&self, py: Python<'py>, samples: Vec<u64>, threads: Option<usize>, progress: Option<Py<PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        let stats = detached(py, progress, |report| {
            let report = Mutex::new(report);
            vbikit_core::ensemble::statistics(&self.model, &samples, threads, &|done, total| (report.lock().unwrap_or_else(|p| p.into_inner()))(done, total))
        })?;
        let d = crate::observe::table_to_dict(py, stats.arrays)?;
        d.set_item("n_samples", stats.n_samples)?;
        Ok(d)
    }
}

fn result_to_dict<'py>(py: Python<'py>, r: SimulationResult) -> PyResult<Bound<'py, PyDict>> {
    crate::observe::table_to_dict(py, r.into_table())
}
