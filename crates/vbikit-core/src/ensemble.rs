//! A prepared model run many times: Monte Carlo samples of its random profiles, in parallel.
//!
//! Decisions:
//! - Samples run on a rayon pool (`threads`, default: rayon's, one per core); each run is
//!   independent and deterministic, so the results are exactly those of serial runs, returned
//!   in input order.
//! - A failing sample stops the ensemble with its error, its message prefixed by the sample.
//! - `progress(done, total)` counts finished runs; it is called from the worker threads, and
//!   returning `false` stops the remaining runs.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::error::{CoreError, Result};
use crate::simulate::PreparedModel;
use crate::simulation::SimulationResult;

/// Run `model` once per entry of `samples` on `threads` threads (`None`: one per core).
pub fn run_many(
    model: &PreparedModel,
    samples: &[u64],
    threads: Option<usize>,
    progress: &(dyn Fn(usize, usize) -> bool + Sync),
) -> Result<Vec<SimulationResult>> {
    if threads == Some(0) {
        return Err(CoreError::config("threads", 0, "must be >= 1 (or None for one per core)"));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| CoreError::config("threads", threads.unwrap_or(0), format!("cannot start the thread pool: {e}")))?;
    let (done, stop) = (AtomicUsize::new(0), AtomicBool::new(false));
    let total = samples.len();
    pool.install(|| {
        samples
            .par_iter()
            .map(|&k| {
                if stop.load(Ordering::Relaxed) {
                    return Err(CoreError::Solver { step: 0, time: 0.0, message: format!("sample {k}: interrupted") });
                }
                let r = model.run(Some(k), &mut |_, _| !stop.load(Ordering::Relaxed)).map_err(|e| match e {
                    CoreError::Solver { step, time, message } => CoreError::Solver { step, time, message: format!("sample {k}: {message}") },
                    other => other,
                })?;
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if !progress(n, total) {
                    stop.store(true, Ordering::Relaxed);
                }
                Ok(r)
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    /// A prepared model is shared by the threads of an ensemble.
    #[test]
    fn prepared_model_is_send_and_sync() {
        fn shareable<T: Send + Sync>() {}
        shareable::<crate::PreparedModel>();
    }
}
