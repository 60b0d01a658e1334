//! Linear algebra the solvers share, knowing nothing of beams, vehicles or tracks: symmetric
//! band matrices and their LDL^T factor with blocked one-column sweeps, the sparse Cholesky
//! wrapper (faer), and small dense solves.
//!
//! Decisions:
//! - A factor is used through [`FactoredMatrix`] (solve many right-hand sides in place,
//!   allocation-free after the first call of a width), so the structure chooses its storage
//!   (band, sparse, diagonal for modal coordinates) and the time steppers never see it.
//! - Factors are `Clone` where they are data only, so a prepared model factors once and every
//!   run (and every thread of a parallel ensemble) takes its own copy.

pub mod band_blocked;
mod band_blocked_b4;
pub mod band_matrix;
pub mod banded;
pub mod dense;
pub mod lanes;
pub mod sparse_cholesky;

pub use band_matrix::SymBand;
pub use banded::BandedLdlt;
pub use dense::{solve_dense_in_place, sum_of_squares};
pub use sparse_cholesky::SparseLlt;

/// A numeric factorisation failed: the matrix is not (numerically) positive definite, or its
/// workspace could not be allocated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite;

/// A factored symmetric positive definite matrix.
pub trait FactoredMatrix: Send + Sync {
    /// Matrix size.
    fn dim(&self) -> usize;
    /// Solve `A X = B` in place for `ncols` column-major right-hand sides stored in `rhs`
    /// (`rhs.len() == dim * ncols`). Must not allocate after the first call with a given `ncols`.
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize);
    /// An independent copy (its own scratch), for another run or thread.
    fn box_clone(&self) -> Box<dyn FactoredMatrix>;
}
