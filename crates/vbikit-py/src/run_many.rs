//! `PreparedModel.run_many`: the runs on the core's pool while the calling thread converts
//! the finished ones to Python, in input order.
//!
//! Decisions:
//! - The core's pool runs on a thread of its own ([`vbikit_core::ensemble::run_each`], each
//!   worker taking the next sample in input order) with the GIL released; the calling thread
//!   waits for results with the GIL released too and converts each, as soon as it and every
//!   sample before it are done, to its dict (and through `wrap`, when given, to the object
//!   the caller keeps: the Python `Result`). Converting all results after the pool had
//!   finished left one core idle for that time (1000 class C crossings: the conversion and
//!   the Python wrapping ran for a tenth of the wall time after the last run).
//! - The result table (`SimulationResult::into_table`) is built on the worker that ran the
//!   sample, in parallel; the calling thread only makes the Python objects.
//! - The results are those of the core's `run_many` (each run is independent and
//!   deterministic), in input order, so the list is identical to serial runs.
//! - Errors as before: a Python interrupt (Ctrl-C, a raising `progress`) first, then the
//!   first failing sample in input order (the samples after it are stopped), then a failing
//!   `wrap`; `progress(done, total)` is called from a worker at most every 50 ms and at the
//!   end. Ctrl-C is looked for on the calling thread after every finished run (Python hands
//!   signals to its main thread only, so the workers' checks do not see them).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use pyo3::prelude::*;
use pyo3::types::PyList;
use vbikit_core::observe::NamedArray;
use vbikit_core::{CoreError, PreparedModel};

use crate::error::{guarded, to_py_err};
use crate::simulation::Reporter;

/// One finished sample: its index in `samples` and its table (or error).
type Delivered = (usize, Result<Vec<NamedArray>, CoreError>);

/// Run `samples` on `threads` threads, converting each result (in input order) to its dict,
/// passed through `wrap` when given, into the returned list.
pub fn run_many<'py>(
    py: Python<'py>,
    model: &PreparedModel,
    samples: &[u64],
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    wrap: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let n = samples.len();
    let reporter = Reporter::new(progress);
    // Set when the calling thread has its error (a failed sample or `wrap`): the rest stop.
    let failed_flag = AtomicBool::new(false);
    let report = |done: usize, total: usize| reporter.report(done, total);
    let out = PyList::empty(py);
    let mut failed: Option<PyErr> = None;
    let (tx, rx) = mpsc::channel::<Delivered>();
    let pool_result = std::thread::scope(|scope| {
        let (report, failed_flag) = (&report, &failed_flag);
        let worker = scope.spawn(move || {
            let deliver = |i: usize, r: Result<vbikit_core::simulation::SimulationResult, CoreError>| -> bool {
                let ok = tx.send((i, r.map(|r| r.into_table()))).is_ok();
                ok && !failed_flag.load(Ordering::Relaxed)
            };
            let run = std::panic::AssertUnwindSafe(|| vbikit_core::ensemble::run_each(model, samples, threads, report, &deliver));
            guarded(run)
            // `deliver`, and with it the sender, is dropped here: the receiver then ends.
        });
        let mut pending: Vec<Option<Result<Vec<NamedArray>, CoreError>>> = (0..n).map(|_| None).collect();
        let mut next = 0;
        let mut rx = rx;
        loop {
            // Wait without the GIL: the workers' progress reports attach meanwhile.
            let (back, got) = py.detach(move || {
                let got = rx.recv();
                (rx, got)
            });
            rx = back;
            let Ok((i, r)) = got else { break };
            pending[i] = Some(r);
            // Signals reach Python's main thread only (a worker's check sees none): Ctrl-C
            // is seen here, within one run, and stops the rest.
            if let Err(e) = py.check_signals() {
                reporter.keep(e);
                failed_flag.store(true, Ordering::Relaxed);
            }
            while let Some(r) = pending.get_mut(next).and_then(Option::take) {
                next += 1;
                if failed.is_some() {
                    continue; // results after the failing one are dropped
                }
                let converted = match r {
                    Ok(table) => crate::observe::table_to_dict(py, table).and_then(|d| match &wrap {
                        Some(w) => w.call1(py, (d,)).map(|o| o.into_bound(py)),
                        None => Ok(d.into_any()),
                    }),
                    Err(e) => Err(to_py_err(py, e)),
                };
                if let Err(e) = converted.and_then(|o| out.append(o)) {
                    failed = Some(e);
                    failed_flag.store(true, Ordering::Relaxed);
                }
            }
        }
        worker.join()
    });
    if let Some(e) = reporter.into_interrupt() {
        return Err(e);
    }
    match pool_result {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(to_py_err(py, e)),
        // `guarded` catches the core's panics; this is the thread itself failing.
        Err(_) => return Err(to_py_err(py, CoreError::Solver { step: 0, time: 0.0, message: "internal error (please report): the run thread failed".into() })),
    }
    match failed {
        Some(e) => Err(e),
        None => Ok(out),
    }
}
