//! The banded LDL^T factor of symmetric band matrices ([`SymBand`], `band_matrix.rs`, is
//! re-exported here), for beams.
//!
//! Why: with node-major DOF numbering (see `assembly.rs`) a beam's free-DOF matrices have
//! half-bandwidth <= 3, whatever the supports. faer has no banded storage or solver, and its
//! general sparse Cholesky pays per call (scratch stacks, supernodal dispatch, index
//! indirection) more than the arithmetic costs at 40 DOFs, and about twice the arithmetic at
//! 40 000. In band storage the factorisation is O(n b^2), a solve O(n b) per right-hand side,
//! a product O(n b), all with contiguous memory and no per-call set-up.
//!
//! Decisions:
//! - [`SymBand`] stores both triangles by diagonals, so a product is `2b + 1` contiguous,
//!   vectorisable multiply-adds; [`BandedLdlt`] stores the strict lower band of the unit `L`
//!   row-major (`b` values a row) and `1 / D`, so the solves multiply instead of divide.
//! - No reordering: the natural order is already the band order (AMD would not reduce fill
//!   for a band this narrow). Results differ from faer's sparse Cholesky by round-off only.
//! - Callers fall back to the sparse Cholesky above [`MAX_HALF_BANDWIDTH`], where the dense
//!   band would waste memory and time.

use super::band_blocked::BlockedSweeps;
use super::{FactoredMatrix, NotPositiveDefinite};

pub use super::band_matrix::{half_bandwidth, SymBand, MAX_HALF_BANDWIDTH};

/// `A = L D L^T` of a symmetric positive definite band matrix, `L` unit lower triangular.
///
/// LDL^T rather than L L^T: with a unit diagonal each row of the triangular recurrences is
/// one multiply-subtract on the serial dependency chain (the diagonal scaling is a separate,
/// parallel pass), and there are no square roots.
#[derive(Debug, Clone)]
pub struct BandedLdlt {
    n: usize,
    b: usize,
    /// `l[i b + (j + b - i)] = L[i][j]` for `i - b <= j < i` (zero before column 0).
    l: Vec<f64>,
    /// `1 / D[i]`.
    inv_d: Vec<f64>,
    /// Four-row block operators for one-column solves (half-bandwidths 3 and 4:
    /// `band_blocked::BLOCKED_HALF_BANDWIDTHS`).
    blocked: Option<BlockedSweeps>,
}

impl BandedLdlt {
    /// Factor `a`; fails if a pivot `D[i]` is not positive (or not finite), i.e. `a` is not
    /// numerically positive definite.
    pub fn new(a: &SymBand) -> std::result::Result<BandedLdlt, NotPositiveDefinite> {
        let (n, b) = (a.dim(), a.half_bandwidth());
        let mut l = vec![0.0; n * b];
        let mut d = vec![0.0; n];
        let mut inv_d = vec![0.0; n];
        for i in 0..n {
            let lo = i.saturating_sub(b);
            // L[i][j] D[j] = A[i][j] - sum_{k = lo}^{j-1} L[i][k] D[k] L[j][k]  (j < i).
            for j in lo..i {
                let mut s = a.get(i, j);
                for k in lo..j {
                    s -= l[i * b + (k + b - i)] * d[k] * l[j * b + (k + b - j)];
                }
                l[i * b + (j + b - i)] = s * inv_d[j];
            }
            let mut s = a.get(i, i);
            for k in lo..i {
                let lik = l[i * b + (k + b - i)];
                s -= lik * lik * d[k];
            }
            if !(s > 0.0 && s.is_finite()) {
                return Err(NotPositiveDefinite);
            }
            d[i] = s;
            inv_d[i] = 1.0 / s;
        }
        let blocked = BlockedSweeps::new(&l, n, b);
        Ok(BandedLdlt { n, b, l, inv_d, blocked })
    }

    /// The strict lower band of `L`, row-major (`b` values a row), and `1 / D`.
    #[cfg(test)]
    pub(crate) fn l(&self) -> &[f64] {
        &self.l
    }
    #[cfg(test)]
    pub(crate) fn inv_d(&self) -> &[f64] {
        &self.inv_d
    }
    #[cfg(test)]
    pub(crate) fn blocked(&self) -> Option<&BlockedSweeps> {
        self.blocked.as_ref()
    }

    /// One column by the row-by-row recurrences (the reference for the blocked sweeps).
    #[cfg(test)]
    pub(crate) fn solve_rows(&self, x: &mut [f64]) {
        if self.b == 3 && self.n > 3 {
            self.solve_b3_single(x)
        } else {
            self.solve_any(x, 0)
        }
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    /// Solve `A X = B` in place, `rhs` column-major `dim x ncols`. Allocation-free.
    /// Columns go through in groups of up to 4 ([`Self::solve_group`]); a single column of a
    /// half-bandwidth-3 or -4 factor through the four-row blocked sweeps (`band_blocked.rs`:
    /// one column alone is a single dependency chain, which the blocks shorten four-fold);
    /// other single columns skip their leading zeros in the forward pass.
    pub fn solve(&self, rhs: &mut [f64], ncols: usize) {
        let n = self.n;
        assert!(rhs.len() == n * ncols, "solve_in_place: rhs has {} values, expected {n} x {ncols}", rhs.len());
        if n == 0 {
            return;
        }
        if ncols == 1 {
            if let Some(blocked) = &self.blocked {
                return blocked.solve(&self.l, &self.inv_d, rhs);
            }
        }
        // Columns in groups of up to 4 through the fixed-size kernels: the factor's rows are
        // read once per group and the groups' recurrences are independent chains, so the
        // latency of one hides behind the others.
        let mut rest = &mut rhs[..];
        while !rest.is_empty() {
            let k = (rest.len() / n).min(4);
            let (group, tail) = rest.split_at_mut(k * n);
            rest = tail;
            match (self.b, k) {
                (3, 4) => self.solve_group::<3, 4>(group),
                (3, 3) => self.solve_group::<3, 3>(group),
                (3, 2) => self.solve_group::<3, 2>(group),
                (2, 4) => self.solve_group::<2, 4>(group),
                (2, 3) => self.solve_group::<2, 3>(group),
                (2, 2) => self.solve_group::<2, 2>(group),
                // Bending-torsion beams (`structure/torsion.rs`): (w, theta, phi) per node.
                (4, 4) => self.solve_group::<4, 4>(group),
                (4, 3) => self.solve_group::<4, 3>(group),
                (4, 2) => self.solve_group::<4, 2>(group),
                (4, _) => group.chunks_exact_mut(n).for_each(|x| self.solve_fixed::<4>(x, leading_zeros(x))),
                (3, _) => group.chunks_exact_mut(n).for_each(|x| self.solve_fixed::<3>(x, leading_zeros(x))),
                (2, _) => group.chunks_exact_mut(n).for_each(|x| self.solve_fixed::<2>(x, leading_zeros(x))),
                _ => group.chunks_exact_mut(n).for_each(|x| self.solve_any(x, leading_zeros(x))),
            }
        }
    }

    /// The row-by-row reference for the blocked sweeps of `band_blocked.rs` (tests only).
    /// One column, half-bandwidth 3 (every node-major beam): the three previous unknowns of
    /// each recurrence live in registers, so a row is three multiply-subtracts, three loads
    /// of the factor and one of the right-hand side. The backward pass reads `L` by columns
    /// (`x_k = z_k - sum_{i = k+1}^{k+3} L[i][k] x_i`). Rows before column 0 read the stored
    /// zeros of `l`.
    #[cfg(test)]
    fn solve_b3_single(&self, x: &mut [f64]) {
        let (n, l) = (self.n, &self.l[..]);
        let (mut w0, mut w1, mut w2) = (0.0, 0.0, 0.0);
        for (xi, r) in x.iter_mut().zip(l.chunks_exact(3)) {
            let s = *xi - r[0] * w0 - r[1] * w1 - r[2] * w2;
            *xi = s;
            (w0, w1, w2) = (w1, w2, s);
        }
        x.iter_mut().zip(&self.inv_d).for_each(|(v, d)| *v *= d);
        // Last three rows: fewer successors.
        for k in (n - 3..n).rev() {
            let mut s = x[k];
            for i in k + 1..n {
                s -= l[i * 3 + (k + 3 - i)] * x[i];
            }
            x[k] = s;
        }
        let (mut x1, mut x2, mut x3) = (x[n - 3], x[n - 2], x[n - 1]);
        for (k, xk) in x[..n - 3].iter_mut().enumerate().rev() {
            // L[k+1][k], L[k+2][k], L[k+3][k] are l[3k + 5], l[3k + 7], l[3k + 9].
            let w: &[f64; 5] = l[3 * k + 5..3 * k + 10].try_into().unwrap_or_else(|_| unreachable!());
            let s = *xk - w[0] * x1 - w[2] * x2 - w[4] * x3;
            *xk = s;
            (x1, x2, x3) = (s, x1, x2);
        }
    }

    /// `K` columns (column-major in `group`) at once, bandwidth `B`: per row of `L`, `K`
    /// independent fixed-size multiply-subtracts. Rows `< B` as in [`Self::solve_any`].
    fn solve_group<const B: usize, const K: usize>(&self, group: &mut [f64]) {
        let n = self.n;
        if n <= B {
            group.chunks_exact_mut(n).for_each(|x| self.solve_any(x, 0));
            return;
        }
        let mut it = group.chunks_exact_mut(n);
        let mut cols: [&mut [f64]; K] = std::array::from_fn(|_| it.next().unwrap_or_else(|| unreachable!()));
        for x in cols.iter_mut() {
            for i in 1..B {
                let mut s = x[i];
                for k in 0..i {
                    s -= self.l[i * B + (k + B - i)] * x[k];
                }
                x[i] = s;
            }
        }
        for i in B..n {
            let row: &[f64; B] = self.l[i * B..i * B + B].try_into().unwrap_or_else(|_| unreachable!());
            for x in cols.iter_mut() {
                let win: &mut [f64] = &mut x[i - B..=i];
                let mut s = win[B];
                for k in 0..B {
                    s -= row[k] * win[k];
                }
                win[B] = s;
            }
        }
        for x in cols.iter_mut() {
            x.iter_mut().zip(&self.inv_d).for_each(|(v, d)| *v *= d);
        }
        for i in (B..n).rev() {
            let row: &[f64; B] = self.l[i * B..i * B + B].try_into().unwrap_or_else(|_| unreachable!());
            for x in cols.iter_mut() {
                let win: &mut [f64] = &mut x[i - B..=i];
                let xi = win[B];
                for k in 0..B {
                    win[k] -= row[k] * xi;
                }
            }
        }
        for x in cols.iter_mut() {
            for i in (1..B).rev() {
                let xi = x[i];
                for k in 0..i {
                    x[k] -= self.l[i * B + (k + B - i)] * xi;
                }
            }
        }
    }

    /// Any bandwidth: `L z = x`, `z /= D`, `L^T x = z`, rows `first..` in the forward pass.
    fn solve_any(&self, x: &mut [f64], first: usize) {
        let (n, b) = (self.n, self.b);
        for i in first..n {
            let lo = i.saturating_sub(b).max(first);
            let row = &self.l[i * b + (lo + b - i)..i * b + b];
            let mut s = x[i];
            for (a, z) in row.iter().zip(&x[lo..i]) {
                s -= a * z;
            }
            x[i] = s;
        }
        x.iter_mut().zip(&self.inv_d).for_each(|(v, d)| *v *= d);
        // Backward by rows of L (contiguous): once x_i is final, remove L[i][k] x_i from k < i.
        for i in (0..n).rev() {
            let lo = i.saturating_sub(b);
            let row = &self.l[i * b + (lo + b - i)..i * b + b];
            let xi = x[i];
            x[lo..i].iter_mut().zip(row).for_each(|(xk, a)| *xk -= a * xi);
        }
    }

    /// Bandwidth `B` known at compile time: rows `>= B` use fixed-size windows (unrolled, no
    /// per-row range arithmetic); the first `B` rows go through [`Self::solve_any`]'s logic.
    fn solve_fixed<const B: usize>(&self, x: &mut [f64], first: usize) {
        let n = self.n;
        let head = B.min(n);
        for i in first.min(head)..head {
            let lo = first.max(i.saturating_sub(B));
            let mut s = x[i];
            for k in lo..i {
                s -= self.l[i * B + (k + B - i)] * x[k];
            }
            x[i] = s;
        }
        let rows = self.l.chunks_exact(B);
        for (i, row) in rows.enumerate().skip(first.max(head)) {
            let win: &[f64; B] = (&x[i - B..i]).try_into().unwrap_or_else(|_| unreachable!());
            let row: &[f64; B] = row.try_into().unwrap_or_else(|_| unreachable!());
            let mut s = x[i];
            for k in 0..B {
                s -= row[k] * win[k];
            }
            x[i] = s;
        }
        x.iter_mut().zip(&self.inv_d).for_each(|(v, d)| *v *= d);
        for i in (head..n).rev() {
            let row: &[f64; B] = self.l[i * B..i * B + B].try_into().unwrap_or_else(|_| unreachable!());
            let xi = x[i];
            let win: &mut [f64; B] = (&mut x[i - B..i]).try_into().unwrap_or_else(|_| unreachable!());
            for k in 0..B {
                win[k] -= row[k] * xi;
            }
        }
        for i in (0..head).rev() {
            let xi = x[i];
            for k in 0..i {
                x[k] -= self.l[i * B + (k + B - i)] * xi;
            }
        }
    }
}

/// Index of the first non-zero of `x` (`x.len()` if none): the forward pass starts there.
fn leading_zeros(x: &[f64]) -> usize {
    x.iter().position(|&v| v != 0.0).unwrap_or(x.len())
}

impl FactoredMatrix for BandedLdlt {
    fn dim(&self) -> usize {
        self.n
    }
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        self.solve(rhs, ncols)
    }
    fn box_clone(&self) -> Box<dyn FactoredMatrix> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: a 3x3 indefinite matrix (eigenvalues of [[1,2],[2,1]] are 3 and -1) and a
    /// matrix with a zero pivot both fail; the hand-factored [[4,2],[2,5]] = L D L^T with
    /// L = [[1,0],[0.5,1]], D = (4, 4) solves [[4,2],[2,5]] x = (8, 9) as x = (1.375, 1.25).
    #[test]
    fn small_cases_and_failures() {
        let mk = |n: usize, b: usize, entries: &[(usize, usize, f64)]| {
            let mut dense = vec![0.0; n * n];
            for &(i, j, v) in entries {
                dense[i * n + j] = v;
                dense[j * n + i] = v;
            }
            SymBand::from_dense(&dense, n, b)
        };
        let spd = mk(2, 1, &[(0, 0, 4.0), (1, 0, 2.0), (1, 1, 5.0)]);
        let f = BandedLdlt::new(&spd).unwrap();
        assert_eq!((f.l.clone(), f.inv_d.clone()), (vec![0.0, 0.5], vec![0.25, 0.25]));
        let mut x = vec![8.0, 9.0];
        f.solve(&mut x, 1);
        assert!((x[0] - 1.375).abs() < 1e-15 && (x[1] - 1.25).abs() < 1e-15);
        assert!(BandedLdlt::new(&mk(3, 1, &[(0, 0, 1.0), (1, 0, 2.0), (1, 1, 1.0), (2, 2, 1.0)])).is_err());
        assert!(BandedLdlt::new(&mk(2, 1, &[(0, 0, 1.0), (1, 0, 1.0), (1, 1, 1.0)])).is_err());
    }
}
