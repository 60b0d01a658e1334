//! The sparse Cholesky factor (faer) on a fixed symbolic analysis: for the structure's
//! eigen solvers and statics, and for matrices too wide for band storage.
//!
//! Decisions: the symbolic analysis (AMD ordering) is shared (`Arc`) by every numeric
//! factorisation of the same pattern; numeric factorisation and solves run sequentially
//! (`Par::Seq`), because batches parallelise one level up; the solve scratch is kept and grown
//! to the widest right-hand side seen, so repeated solves never allocate.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky};
use faer::sparse::SparseColMatRef;
use faer::{Conj, MatMut, Par, Side};

use super::{FactoredMatrix, NotPositiveDefinite};

/// Sparse Cholesky factor `A = L L^T` on a fixed symbolic analysis, with its own solve scratch.
pub struct SparseLlt {
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
    scratch: MemBuffer,
    scratch_ncols: usize,
}

impl SparseLlt {
    /// Numeric factorisation of `a` (pattern of the symbolic analysis, lower triangle read).
    /// Fails if `a` is not numerically positive definite.
    pub fn new(symbolic: Arc<SymbolicCholesky<usize>>, a: SparseColMatRef<'_, usize, f64>) -> std::result::Result<Self, NotPositiveDefinite> {
        let mut values = vec![0.0; symbolic.len_val()];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut buf = MemBuffer::try_new(req).map_err(|_| NotPositiveDefinite)?;
        symbolic
            .factorize_numeric_llt(&mut values, a, Side::Lower, LltRegularization::default(), Par::Seq, MemStack::new(&mut buf), Default::default())
            .map_err(|_| NotPositiveDefinite)?;
        let scratch = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        Ok(SparseLlt { symbolic, values, scratch, scratch_ncols: 1 })
    }
    pub fn dim(&self) -> usize {
        self.symbolic.nrows()
    }
    /// Solve `A X = B` in place, `rhs` column-major `dim x ncols`.
    pub fn solve(&mut self, rhs: &mut [f64], ncols: usize) {
        let n = self.dim();
        assert!(rhs.len() == n * ncols, "solve_in_place: rhs has {} values, expected {n} x {ncols}", rhs.len());
        if ncols == 0 || n == 0 {
            return;
        }
        if ncols > self.scratch_ncols {
            self.scratch = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(ncols, Par::Seq));
            self.scratch_ncols = ncols;
        }
        let llt = LltRef::<'_, usize, f64>::new(&self.symbolic, &self.values);
        let x = MatMut::from_column_major_slice_mut(rhs, n, ncols);
        llt.solve_in_place_with_conj(Conj::No, x, Par::Seq, MemStack::new(&mut self.scratch));
    }
}

impl FactoredMatrix for SparseLlt {
    fn dim(&self) -> usize {
        SparseLlt::dim(self)
    }
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        self.solve(rhs, ncols)
    }
    fn box_clone(&self) -> Box<dyn FactoredMatrix> {
        let scratch = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(self.scratch_ncols, Par::Seq));
        Box::new(SparseLlt { symbolic: self.symbolic.clone(), values: self.values.clone(), scratch, scratch_ncols: self.scratch_ncols })
    }
}
