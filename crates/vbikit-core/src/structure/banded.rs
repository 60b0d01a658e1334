//! Symmetric banded matrices and their banded Cholesky factor, for beams.
//!
//! Why: with node-major DOF numbering (see `assembly.rs`) a beam's free-DOF matrices have
//! half-bandwidth <= 3, whatever the supports. faer has no banded storage or solver, and its
//! general sparse Cholesky pays per call (scratch stacks, supernodal dispatch, index
//! indirection) more than the arithmetic costs at 40 DOFs, and about twice the arithmetic at
//! 40 000. In band storage the factorisation is O(n b^2), a solve O(n b) per right-hand side,
//! a product O(n b), all with contiguous memory and no per-call set-up.
//!
//! Decisions:
//! - Storage is row-major over the band. [`SymBand`] keeps both triangles (`2b + 1` values a
//!   row, zero-padded past the matrix edges) so a product row is one contiguous dot product.
//!   [`BandedCholesky`] keeps the lower triangle of `L` (`b + 1` values a row) and the
//!   reciprocals of its diagonal, so the solves multiply instead of divide.
//! - No reordering: the natural order is already the band order (AMD would not reduce fill
//!   for a band this narrow). Results differ from faer's sparse Cholesky by round-off only.
//! - Callers fall back to the sparse Cholesky above [`MAX_HALF_BANDWIDTH`], where the dense
//!   band would waste memory and time.
//! - Multi-column solves interleave the right-hand sides row by row: each column's
//!   recurrence is a serial dependency chain, and interleaving lets the CPU overlap them.

use faer::sparse::SparseColMatRef;

use super::fe::NotPositiveDefinite;
use super::FactoredMatrix;

/// Largest half-bandwidth for which band storage is used (beams have at most 3).
pub const MAX_HALF_BANDWIDTH: usize = 8;

/// Half-bandwidth `max |i - j|` over the stored entries of `a`'s pattern.
pub fn half_bandwidth(a: SparseColMatRef<'_, usize, f64>) -> usize {
    let col_ptr = a.symbolic().col_ptr();
    let row_idx = a.symbolic().row_idx();
    let mut b = 0;
    for j in 0..a.ncols() {
        for &i in &row_idx[col_ptr[j]..col_ptr[j + 1]] {
            b = b.max(i.abs_diff(j));
        }
    }
    b
}

/// Symmetric `n x n` matrix with half-bandwidth `b`, both triangles stored row-major:
/// `band[i (2b+1) + (j + b - i)] = A[i][j]` for `|i - j| <= b`, zero outside the matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct SymBand {
    n: usize,
    b: usize,
    band: Vec<f64>,
}

impl SymBand {
    /// Band copy of `a` (square, symmetric, both triangles stored, pattern within `b`).
    /// Panics if an entry lies outside the band (a caller error: use [`half_bandwidth`]).
    pub fn from_sparse(a: SparseColMatRef<'_, usize, f64>, b: usize) -> SymBand {
        let n = a.ncols();
        assert!(a.nrows() == n, "SymBand::from_sparse: matrix is not square");
        let w = 2 * b + 1;
        let mut band = vec![0.0; n * w];
        let col_ptr = a.symbolic().col_ptr();
        let row_idx = a.symbolic().row_idx();
        let val = a.val();
        for j in 0..n {
            for p in col_ptr[j]..col_ptr[j + 1] {
                let i = row_idx[p];
                assert!(i.abs_diff(j) <= b, "SymBand::from_sparse: entry ({i}, {j}) outside half-bandwidth {b}");
                band[i * w + (j + b - i)] += val[p];
            }
        }
        SymBand { n, b, band }
    }

    /// `alpha X + beta Y` (same size and bandwidth).
    pub fn lin_comb(alpha: f64, x: &SymBand, beta: f64, y: &SymBand) -> SymBand {
        assert!(x.n == y.n && x.b == y.b, "SymBand::lin_comb: shape mismatch");
        let band = x.band.iter().zip(&y.band).map(|(a, c)| alpha * a + beta * c).collect();
        SymBand { n: x.n, b: x.b, band }
    }

    pub fn dim(&self) -> usize {
        self.n
    }
    pub fn half_bandwidth(&self) -> usize {
        self.b
    }
    /// Entry `A[i][j]` (0 outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if i.abs_diff(j) > self.b {
            0.0
        } else {
            self.band[i * (2 * self.b + 1) + (j + self.b - i)]
        }
    }

    /// Row `i`'s stored values for columns `lo..=hi` and that column range.
    #[inline]
    fn row(&self, i: usize) -> (&[f64], usize, usize) {
        let (n, b) = (self.n, self.b);
        let lo = i.saturating_sub(b);
        let hi = (i + b).min(n - 1);
        let start = i * (2 * b + 1) + (lo + b - i);
        (&self.band[start..start + (hi - lo + 1)], lo, hi)
    }

    /// `out = A q`. Allocation-free.
    pub fn mul(&self, q: &[f64], out: &mut [f64]) {
        assert!(q.len() == self.n && out.len() == self.n, "SymBand::mul: dimension mismatch");
        for (i, o) in out.iter_mut().enumerate() {
            let (r, lo, hi) = self.row(i);
            *o = r.iter().zip(&q[lo..=hi]).map(|(a, x)| a * x).sum();
        }
    }

    /// `out = A v + B y` in one pass (`B` of the same size and bandwidth). Allocation-free.
    pub fn mul2(a: &SymBand, v: &[f64], b: &SymBand, y: &[f64], out: &mut [f64]) {
        let n = a.n;
        assert!(b.n == n && b.b == a.b && v.len() == n && y.len() == n && out.len() == n, "SymBand::mul2: dimension mismatch");
        for (i, o) in out.iter_mut().enumerate() {
            let (ra, lo, hi) = a.row(i);
            let (rb, _, _) = b.row(i);
            *o = ra.iter().zip(rb).zip(v[lo..=hi].iter().zip(&y[lo..=hi])).map(|((ca, cb), (vv, yy))| ca * vv + cb * yy).sum();
        }
    }
}

/// Cholesky factor `A = L L^T` of a symmetric positive definite band matrix.
#[derive(Debug, Clone)]
pub struct BandedCholesky {
    n: usize,
    b: usize,
    /// `l[i (b+1) + (j + b - i)] = L[i][j]` for `i - b <= j <= i` (zero before column 0).
    l: Vec<f64>,
    /// `1 / L[i][i]`.
    inv_diag: Vec<f64>,
}

impl BandedCholesky {
    /// Factor `a`; fails if a pivot is not positive (or not finite), i.e. `a` is not
    /// numerically positive definite.
    pub fn new(a: &SymBand) -> std::result::Result<BandedCholesky, NotPositiveDefinite> {
        let (n, b) = (a.n, a.b);
        let w = b + 1;
        let mut l = vec![0.0; n * w];
        let mut inv_diag = vec![0.0; n];
        for i in 0..n {
            let lo = i.saturating_sub(b);
            for j in lo..=i {
                // s = A[i][j] - sum_{k = lo}^{j-1} L[i][k] L[j][k]  (L[j][k] = 0 for k < j - b <= lo).
                let li = &l[i * w + (lo + b - i)..i * w + (j + b - i)];
                let lj = &l[j * w + (lo + b - j)..j * w + b];
                let s = a.get(i, j) - li.iter().zip(lj).map(|(x, y)| x * y).sum::<f64>();
                if j < i {
                    l[i * w + (j + b - i)] = s * inv_diag[j];
                } else {
                    if !(s > 0.0 && s.is_finite()) {
                        return Err(NotPositiveDefinite);
                    }
                    let d = s.sqrt();
                    l[i * w + b] = d;
                    inv_diag[i] = 1.0 / d;
                }
            }
        }
        Ok(BandedCholesky { n, b, l, inv_diag })
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    /// Solve `A X = B` in place, `rhs` column-major `dim x ncols`. Allocation-free.
    pub fn solve(&self, rhs: &mut [f64], ncols: usize) {
        let (n, b) = (self.n, self.b);
        assert!(rhs.len() == n * ncols, "solve_in_place: rhs has {} values, expected {n} x {ncols}", rhs.len());
        if n == 0 || ncols == 0 {
            return;
        }
        let w = b + 1;
        // Forward, L z = B: z_i = (b_i - sum_{k<i} L[i][k] z_k) / L[i][i], columns interleaved.
        for i in 0..n {
            let lo = i.saturating_sub(b);
            let row = &self.l[i * w + (lo + b - i)..i * w + b];
            let d = self.inv_diag[i];
            for x in rhs.chunks_exact_mut(n) {
                let s: f64 = row.iter().zip(&x[lo..i]).map(|(a, z)| a * z).sum();
                x[i] = (x[i] - s) * d;
            }
        }
        // Backward, L^T x = z, by columns of L^T (rows of L, contiguous): once x_i is final,
        // remove its contribution L[i][k] x_i from the entries k < i still to be solved.
        for i in (0..n).rev() {
            let lo = i.saturating_sub(b);
            let row = &self.l[i * w + (lo + b - i)..i * w + b];
            let d = self.inv_diag[i];
            for x in rhs.chunks_exact_mut(n) {
                let xi = x[i] * d;
                x[i] = xi;
                x[lo..i].iter_mut().zip(row).for_each(|(xk, a)| *xk -= a * xi);
            }
        }
    }
}

impl FactoredMatrix for BandedCholesky {
    fn dim(&self) -> usize {
        self.n
    }
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        self.solve(rhs, ncols)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::beam::{BeamSpec, Support, SupportKind};
    use crate::structure::fe::FeBeam;
    use crate::structure::Structure;

    fn beams() -> Vec<BeamSpec> {
        let ss = BeamSpec::uniform_spans(&[100.0], 20, 156e9, 3000.0);
        let two_span = BeamSpec::uniform_spans(&[30.0, 40.0], 14, 2.1e10, 1800.0);
        let mut sprung = BeamSpec::uniform_spans(&[25.0], 10, 5e9, 900.0);
        sprung.supports = vec![
            Support { node: 0, kind: SupportKind::Fixed },
            Support { node: 5, kind: SupportKind::VerticalSpring { stiffness: 3e7 } },
            Support { node: 10, kind: SupportKind::RotationalSpring { stiffness: 4e8 } },
            Support { node: 10, kind: SupportKind::VerticalSpring { stiffness: 2e8 } },
        ];
        vec![ss, two_span, sprung]
    }

    fn rel_err(a: &[f64], b: &[f64]) -> f64 {
        let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
        let den: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
        num / den
    }

    /// Reference: faer's sparse Cholesky (`FeBeam::factor_mk`) on the same matrices, and the
    /// sparse CSC product; beams with pinned, fixed and spring supports.
    #[test]
    fn agrees_with_the_sparse_cholesky_and_product() {
        for spec in beams() {
            let fe = FeBeam::new(&spec, "bridge.beam").unwrap();
            let b = half_bandwidth(fe.stiffness());
            assert!(b <= 3, "node-major beam half-bandwidth is {b}");
            let (m, k) = (SymBand::from_sparse(fe.mass(), b), SymBand::from_sparse(fe.stiffness(), b));
            let n = fe.n_free();
            for (alpha, beta) in [(0.0, 1.0), (1.0, 2.5e-7), (1.0, 0.0)] {
                let band = BandedCholesky::new(&SymBand::lin_comb(alpha, &m, beta, &k)).unwrap();
                let mut sparse = fe.factor_mk(alpha, beta).unwrap();
                let rhs: Vec<f64> = (0..3 * n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
                let (mut x1, mut x2) = (rhs.clone(), rhs.clone());
                band.solve(&mut x1, 3);
                sparse.solve(&mut x2, 3);
                for c in 0..3 {
                    let e = rel_err(&x1[c * n..(c + 1) * n], &x2[c * n..(c + 1) * n]);
                    assert!(e < 1e-12, "alpha {alpha} beta {beta} column {c}: rel err {e:e}");
                }
            }
            let q: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let (mut y1, mut y2) = (vec![0.0; n], vec![0.0; n]);
            k.mul(&q, &mut y1);
            fe.mul_stiffness(&q, &mut y2);
            assert!(rel_err(&y1, &y2) < 1e-14);
            let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
            SymBand::mul2(&m, &v, &k, &q, &mut y1);
            let mut t = vec![0.0; n];
            fe.mul_mass(&v, &mut t);
            y2.iter_mut().zip(&t).for_each(|(a, b)| *a += b);
            assert!(rel_err(&y1, &y2) < 1e-14);
        }
    }

    /// Reference: a 3x3 indefinite matrix (eigenvalues of [[1,2],[2,1]] are 3 and -1) and a
    /// matrix with a zero pivot both fail; the hand-factored [[4,2],[2,5]] = L L^T with
    /// L = [[2,0],[1,2]] solves [[4,2],[2,5]] x = (8, 9) as x = (1.375, 1.25).
    #[test]
    fn small_cases_and_failures() {
        let mk = |n: usize, b: usize, entries: &[(usize, usize, f64)]| {
            let mut s = SymBand { n, b, band: vec![0.0; n * (2 * b + 1)] };
            for &(i, j, v) in entries {
                s.band[i * (2 * b + 1) + (j + b - i)] = v;
                s.band[j * (2 * b + 1) + (i + b - j)] = v;
            }
            s
        };
        let spd = mk(2, 1, &[(0, 0, 4.0), (1, 0, 2.0), (1, 1, 5.0)]);
        let f = BandedCholesky::new(&spd).unwrap();
        assert_eq!(f.l, vec![0.0, 2.0, 1.0, 2.0]);
        let mut x = vec![8.0, 9.0];
        f.solve(&mut x, 1);
        assert!((x[0] - 1.375).abs() < 1e-15 && (x[1] - 1.25).abs() < 1e-15);
        assert!(BandedCholesky::new(&mk(3, 1, &[(0, 0, 1.0), (1, 0, 2.0), (1, 1, 1.0), (2, 2, 1.0)])).is_err());
        assert!(BandedCholesky::new(&mk(2, 1, &[(0, 0, 1.0), (1, 0, 1.0), (1, 1, 1.0)])).is_err());
    }

    /// A matrix that is not positive definite (here `-M`) through `Structure::factor` gives
    /// the same ConfigError as the sparse path: field `<prefix>.supports`.
    #[test]
    fn factor_failure_is_the_same_config_error() {
        let fe = FeBeam::new(&beams()[0], "bridge.beam").unwrap();
        match fe.factor(-1.0, 0.0, 0.0) {
            Err(crate::CoreError::Config { field, .. }) => assert_eq!(field, "bridge.beam.supports"),
            Err(e) => panic!("unexpected error {e:?}"),
            Ok(_) => panic!("-M must not factor"),
        }
    }
}
