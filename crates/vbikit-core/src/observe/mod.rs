//! What a run records, as observers of the stepping: per-step histories (optionally
//! decimated), online reducers per channel (extremes with their times, RMS) that need no
//! history, and Welford statistics across the samples of an ensemble. Everything a run
//! returns leaves as one table of named arrays (name, dimensions, shape, unit), which the
//! Python binding converts in one loop.
//!
//! Decisions:
//! - The reducers run every step whatever is recorded: they cost a few flops per channel, and
//!   a reducer-only run (`outputs.histories = false`) then keeps memory flat in run length
//!   while still giving peaks, RMS and the dynamic amplification.
//! - Decimation keeps every `history_every`-th step (the first and the steps that are multiples
//!   of it); the reducers still see every step, so peaks are not lost by decimating.
//! - Welford's update (one pass, numerically stable) folds the samples **in sample order**, so
//!   the statistics of an ensemble are bit-identical whatever the number of threads.

mod extremes;
// The four-lane (AVX) passes of `Extremes::fold_rows`.
#[cfg(target_arch = "x86_64")]
mod fold_lanes;
mod peak_scan;
mod table;
mod welford;

pub use extremes::Extremes;
pub use peak_scan::max_abs_product;
pub use table::{find, NamedArray, Values};
pub use welford::Welford;
