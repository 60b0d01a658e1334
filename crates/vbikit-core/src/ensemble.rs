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
use crate::observe::{find, NamedArray, Values, Welford};
use crate::simulate::PreparedModel;
use crate::simulation::SimulationResult;
use crate::stats::daf::ensemble_amplification;

/// Run `model` once per entry of `samples` on `threads` threads (`None`: one per core).
pub fn run_many(
    model: &PreparedModel,
    samples: &[u64],
    threads: Option<usize>,
    progress: &(dyn Fn(usize, usize) -> bool + Sync),
) -> Result<Vec<SimulationResult>> {
    let mut out = Vec::with_capacity(samples.len());
    for_each_in_order(model, samples, threads, samples.len().max(1), progress, |_, r| {
        out.push(r);
        Ok(())
    })?;
    Ok(out)
}

/// The pool of `threads` threads (`None`: one per core).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(CoreError::config("threads", 0, "must be >= 1 (or None for one per core)"));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    builder.build().map_err(|e| CoreError::config("threads", threads.unwrap_or(0), format!("cannot start the thread pool: {e}")))
}

/// The counters of an ensemble's runs: finished runs (for `progress`) and the stop flag.
struct Runs<'a> {
    model: &'a PreparedModel,
    progress: &'a (dyn Fn(usize, usize) -> bool + Sync),
    done: AtomicUsize,
    stop: AtomicBool,
    total: usize,
}

impl Runs<'_> {
    /// Sample `k`, its error prefixed by the sample; "interrupted" once the runs are stopped.
    fn run(&self, k: u64) -> Result<SimulationResult> {
        if self.stop.load(Ordering::Relaxed) {
            return Err(CoreError::Solver { step: 0, time: 0.0, message: format!("sample {k}: interrupted") });
        }
        let r = self.model.run(Some(k), &mut |_, _| !self.stop.load(Ordering::Relaxed)).map_err(|e| match e {
            CoreError::Solver { step, time, message } => CoreError::Solver { step, time, message: format!("sample {k}: {message}") },
            other => other,
        })?;
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if !(self.progress)(n, self.total) {
            self.stop.store(true, Ordering::Relaxed);
        }
        Ok(r)
    }
}

/// Run the samples in chunks of `chunk` on the pool and hand each result to `sink` in sample
/// order (so what `sink` folds does not depend on the number of threads), keeping at most one
/// chunk of results alive.
fn for_each_in_order(
    model: &PreparedModel,
    samples: &[u64],
    threads: Option<usize>,
    chunk: usize,
    progress: &(dyn Fn(usize, usize) -> bool + Sync),
    mut sink: impl FnMut(u64, SimulationResult) -> Result<()>,
) -> Result<()> {
    let pool = pool(threads)?;
    let runs = Runs { model, progress, done: AtomicUsize::new(0), stop: AtomicBool::new(false), total: samples.len() };
    for block in samples.chunks(chunk.max(1)) {
        let results: Vec<Result<SimulationResult>> = pool.install(|| block.par_iter().map(|&k| runs.run(k)).collect());
        for (&k, r) in block.iter().zip(results) {
            sink(k, r?)?;
        }
    }
    Ok(())
}

/// Run `model` once per entry of `samples` on `threads` threads, handing each outcome to
/// `deliver(i, result)` (`i`: the index into `samples`) on the worker thread that ran it, as
/// soon as it is done: in no particular order. `deliver` returning `false` stops the runs
/// not yet started (they are delivered as interrupted errors) and interrupts those under way.
///
/// For a caller that consumes the results while the pool works (the Python binding converts
/// each to Python objects, in sample order, while the later samples run): the runs are those
/// of [`run_many`], so a caller that puts them in input order has `run_many`'s results.
pub fn run_each(
    model: &PreparedModel,
    samples: &[u64],
    threads: Option<usize>,
    progress: &(dyn Fn(usize, usize) -> bool + Sync),
    deliver: &(dyn Fn(usize, Result<SimulationResult>) -> bool + Sync),
) -> Result<()> {
    let pool = pool(threads)?;
    let runs = Runs { model, progress, done: AtomicUsize::new(0), stop: AtomicBool::new(false), total: samples.len() };
    // Each thread takes the next sample in input order (not rayon's halving of the range,
    // which runs the second half's first sample at the start): the results arrive in about
    // input order, so a caller consuming them in order is never far behind the pool, and
    // the threads end within one run of each other.
    let next = AtomicUsize::new(0);
    pool.broadcast(|_| loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(&k) = samples.get(i) else { break };
        if !deliver(i, runs.run(k)) {
            runs.stop.store(true, Ordering::Relaxed);
        }
    });
    Ok(())
}

/// Ensemble statistics of `model` over `samples` (see [`statistics`]).
#[derive(Debug, Clone, Default)]
pub struct EnsembleStatistics {
    pub n_samples: usize,
    /// Named arrays: for every history of a run (`displacement`, `contact_force`,
    /// `vehicles[0].acceleration`, ...: dims starting with `time`), `NAME.mean` and
    /// `NAME.std` per recorded step (sample standard deviation); for every peak reduction
    /// (`displacement.peak`, ...), `NAME.peak_abs.mean` and `NAME.peak_abs.std` of the peak
    /// magnitudes; per output position the ensemble DAF `daf_ensemble` (see
    /// `stats::daf::ensemble_amplification`) and `static_displacement.peak_abs`.
    pub arrays: Vec<NamedArray>,
}

/// Mean and standard deviation across `samples` of every history and peak of `model`'s runs,
/// folded one sample at a time (Welford) in sample order: memory is one chunk of runs plus the
/// accumulators, and the numbers do not depend on `threads`.
pub fn statistics(
    model: &PreparedModel,
    samples: &[u64],
    threads: Option<usize>,
    progress: &(dyn Fn(usize, usize) -> bool + Sync),
) -> Result<EnsembleStatistics> {
    if samples.is_empty() {
        return Err(CoreError::config("samples", "[]", "must hold at least one sample"));
    }
    let chunk = 4 * threads.unwrap_or_else(rayon::current_num_threads).max(1);
    // (template array, accumulator) per history and per peak.
    let mut histories: Vec<(NamedArray, Welford)> = Vec::new();
    let mut peaks: Vec<(NamedArray, Welford)> = Vec::new();
    let mut static_peak: Vec<f64> = Vec::new();
    let mut first = true;
    for_each_in_order(model, samples, threads, chunk, progress, |_, r| {
        let table = r.into_table();
        if first {
            first = false;
            for a in &table {
                let is_history = a.dims.first() == Some(&"time") && matches!(a.values, Values::F64(_));
                if is_history {
                    histories.push((NamedArray { values: Values::F64(vec![]), ..a.clone() }, Welford::new(a.values.len())));
                } else if a.name.ends_with(".peak") {
                    peaks.push((NamedArray { values: Values::F64(vec![]), ..a.clone() }, Welford::new(a.values.len())));
                    if a.name == "static_displacement.peak" {
                        static_peak = a.as_f64().iter().map(|x| x.abs()).collect();
                    }
                }
            }
        }
        for (tpl, w) in histories.iter_mut() {
            let a = find(&table, &tpl.name).ok_or_else(|| CoreError::Solver { step: 0, time: 0.0, message: format!("run lost array {}", tpl.name) })?;
            w.push(a.as_f64());
        }
        for (tpl, w) in peaks.iter_mut() {
            let a = find(&table, &tpl.name).ok_or_else(|| CoreError::Solver { step: 0, time: 0.0, message: format!("run lost array {}", tpl.name) })?;
            let abs: Vec<f64> = a.as_f64().iter().map(|x| x.abs()).collect();
            w.push(&abs);
        }
        Ok(())
    })?;
    let mut arrays = Vec::new();
    // Mean and std of the displacement histories and the static ones, for the ensemble DAF.
    let (mut disp, mut stat) = (None, None);
    for (tpl, w) in histories {
        let (mean, std) = (w.mean().to_vec(), w.std());
        match tpl.name.as_str() {
            "displacement" => disp = Some((mean.clone(), std.clone())),
            "static_displacement" => stat = Some(mean.clone()),
            _ => {}
        }
        arrays.push(NamedArray { name: format!("{}.mean", tpl.name), values: Values::F64(mean), ..tpl.clone() });
        arrays.push(NamedArray { name: format!("{}.std", tpl.name), values: Values::F64(std), ..tpl });
    }
    for (tpl, w) in peaks {
        let base = tpl.name.clone();
        arrays.push(NamedArray { name: format!("{base}_abs.mean"), values: Values::F64(w.mean().to_vec()), ..tpl.clone() });
        arrays.push(NamedArray { name: format!("{base}_abs.std"), values: Values::F64(w.std()), ..tpl });
    }
    // The ensemble DAF per output position (needs the histories; NaN without them).
    let n_p = static_peak.len();
    let daf: Vec<f64> = match (disp, stat) {
        (Some((mean, std)), Some(stat)) if n_p > 0 => (0..n_p)
            .map(|p| {
                let col = |v: &[f64]| v.iter().skip(p).step_by(n_p).copied().collect::<Vec<f64>>();
                let increment: Vec<f64> = col(&mean).iter().zip(col(&stat)).map(|(m, s)| m - s).collect();
                ensemble_amplification(&increment, &col(&std), static_peak[p])
            })
            .collect(),
        _ => vec![f64::NAN; n_p],
    };
    arrays.push(NamedArray::f64("daf_ensemble", &["position"], "", daf, &[n_p]));
    arrays.push(NamedArray::f64("static_displacement.peak_abs", &["position"], "m", static_peak, &[n_p]));
    Ok(EnsembleStatistics { n_samples: samples.len(), arrays })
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
