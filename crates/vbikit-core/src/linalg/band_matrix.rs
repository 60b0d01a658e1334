//! Symmetric band matrices for beams: storage by diagonals and the products of the step.
//!
//! Why band storage: see `banded.rs`, which factors these matrices. Decisions:
//! - Both triangles are stored by diagonals, so a product is `2b + 1` contiguous,
//!   vectorisable multiply-adds; half-bandwidths 3 (every node-major bending beam) and 4
//!   (bending-torsion beams) have a one-pass kernel ([`SymBand::mul`]).

use faer::sparse::SparseColMatRef;

/// Largest half-bandwidth for which band storage is used (bending beams have at most 3,
/// bending-torsion beams 4).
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

/// Symmetric `n x n` matrix with half-bandwidth `b`, both triangles stored by diagonals:
/// `band[k n + i] = A[i][i + k - b]` for `k = 0..=2b` (zero where `i + k - b` is outside
/// the matrix). A product is then `2b + 1` contiguous, vectorisable multiply-adds.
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
        let mut band = vec![0.0; n * (2 * b + 1)];
        let col_ptr = a.symbolic().col_ptr();
        let row_idx = a.symbolic().row_idx();
        let val = a.val();
        for j in 0..n {
            for p in col_ptr[j]..col_ptr[j + 1] {
                let i = row_idx[p];
                assert!(i.abs_diff(j) <= b, "SymBand::from_sparse: entry ({i}, {j}) outside half-bandwidth {b}");
                band[(j + b - i) * n + i] += val[p];
            }
        }
        SymBand { n, b, band }
    }

    /// Band copy of a dense row-major symmetric `n x n` matrix (entries outside `b` ignored).
    #[cfg(test)]
    pub(crate) fn from_dense(a: &[f64], n: usize, b: usize) -> SymBand {
        let mut band = vec![0.0; n * (2 * b + 1)];
        for i in 0..n {
            for j in i.saturating_sub(b)..(i + b + 1).min(n) {
                band[(j + b - i) * n + i] = a[i * n + j];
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
            self.band[(j + self.b - i) * self.n + i]
        }
    }

    /// Diagonal `k` (column offset `k - b`) restricted to the rows `i0..i1` whose column
    /// `i + k - b` exists, with that row range and the column of row `i0`.
    #[inline]
    fn diagonal(&self, k: usize) -> (&[f64], usize, usize, usize) {
        let (n, b) = (self.n, self.b);
        let i0 = b.saturating_sub(k).min(n);
        let i1 = (n + b).saturating_sub(k).min(n).max(i0);
        // (An empty range when n < b - k: its column start is then irrelevant, kept in range.)
        (&self.band[k * n + i0..k * n + i1], i0, i1, (i0 + k).saturating_sub(b).min(n))
    }

    /// `out = A q`. Allocation-free.
    pub fn mul(&self, q: &[f64], out: &mut [f64]) {
        assert!(q.len() == self.n && out.len() == self.n, "SymBand::mul: dimension mismatch");
        match self.b {
            3 if self.n > 6 => return SymBand::mul_b3(self, q, None, out),
            4 if self.n > 8 => return SymBand::mul_fixed::<4, 9>(self, q, None, out),
            _ => {}
        }
        out.fill(0.0);
        for k in 0..=2 * self.b {
            let (d, i0, i1, j0) = self.diagonal(k);
            out[i0..i1].iter_mut().zip(d).zip(&q[j0..j0 + (i1 - i0)]).for_each(|((o, a), x)| *o += a * x);
        }
    }

    /// `out = A v + B y` in one pass over the diagonals (`B` of the same size and
    /// bandwidth). Allocation-free.
    pub fn mul2(a: &SymBand, v: &[f64], b: &SymBand, y: &[f64], out: &mut [f64]) {
        let n = a.n;
        assert!(b.n == n && b.b == a.b && v.len() == n && y.len() == n && out.len() == n, "SymBand::mul2: dimension mismatch");
        match a.b {
            3 if n > 6 => return SymBand::mul_b3(a, v, Some((b, y)), out),
            4 if n > 8 => return SymBand::mul_fixed::<4, 9>(a, v, Some((b, y)), out),
            _ => {}
        }
        out.fill(0.0);
        for k in 0..=2 * a.b {
            let (da, i0, i1, j0) = a.diagonal(k);
            let (db, _, _, _) = b.diagonal(k);
            let m = i1 - i0;
            out[i0..i1]
                .iter_mut()
                .zip(da.iter().zip(db))
                .zip(v[j0..j0 + m].iter().zip(&y[j0..j0 + m]))
                .for_each(|((o, (ca, cb)), (vv, yy))| *o += ca * vv + cb * yy);
        }
    }

    /// `out = A q` (or `A q + B y` with `second = (B, y)`) for half-bandwidth 3, one pass over
    /// the rows: the interior rows `3..n-3` as seven (fourteen) multiply-adds each over
    /// equal-length slices, which the compiler vectorises across rows without bounds checks;
    /// the three rows at each end entry by entry. The same summation order as the
    /// diagonal-by-diagonal loop of [`Self::mul`], so the same bits. `n > 6`.
    fn mul_b3(a: &SymBand, q: &[f64], second: Option<(&SymBand, &[f64])>, out: &mut [f64]) {
        let n = a.n;
        let m = n - 6;
        fn diag(x: &SymBand, k: usize, n: usize, m: usize) -> &[f64] {
            &x.band[k * n + 3..k * n + 3 + m]
        }
        let da: [&[f64]; 7] = std::array::from_fn(|k| diag(a, k, n, m));
        let qa: [&[f64]; 7] = std::array::from_fn(|k| &q[k..k + m]);
        let o = &mut out[3..3 + m];
        match second {
            None => {
                for t in 0..m {
                    o[t] = da[0][t] * qa[0][t]
                        + da[1][t] * qa[1][t]
                        + da[2][t] * qa[2][t]
                        + da[3][t] * qa[3][t]
                        + da[4][t] * qa[4][t]
                        + da[5][t] * qa[5][t]
                        + da[6][t] * qa[6][t];
                }
            }
            Some((b, y)) => {
                let db: [&[f64]; 7] = std::array::from_fn(|k| diag(b, k, n, m));
                let yb: [&[f64]; 7] = std::array::from_fn(|k| &y[k..k + m]);
                for t in 0..m {
                    o[t] = (da[0][t] * qa[0][t] + db[0][t] * yb[0][t])
                        + (da[1][t] * qa[1][t] + db[1][t] * yb[1][t])
                        + (da[2][t] * qa[2][t] + db[2][t] * yb[2][t])
                        + (da[3][t] * qa[3][t] + db[3][t] * yb[3][t])
                        + (da[4][t] * qa[4][t] + db[4][t] * yb[4][t])
                        + (da[5][t] * qa[5][t] + db[5][t] * yb[5][t])
                        + (da[6][t] * qa[6][t] + db[6][t] * yb[6][t]);
                }
            }
        }
        // End rows: diagonals k with a column i + k - 3 inside the matrix only.
        for (i, ks) in [(0, 3..7), (1, 2..7), (2, 1..7), (n - 3, 0..6), (n - 2, 0..5), (n - 1, 0..4)] {
            let mut acc = 0.0;
            match second {
                None => {
                    for k in ks {
                        acc += a.band[k * n + i] * q[i + k - 3];
                    }
                }
                Some((b, y)) => {
                    for k in ks {
                        acc += a.band[k * n + i] * q[i + k - 3] + b.band[k * n + i] * y[i + k - 3];
                    }
                }
            }
            out[i] = acc;
        }
    }

    /// `out = A q` (or `A q + B y` with `second = (B, y)`) for half-bandwidth `B` with
    /// `D = 2 B + 1` diagonals (used at 4, bending-torsion beams; 3 keeps its hand-unrolled
    /// [`Self::mul_b3`], which this equals at 3 bit for bit), one pass over the rows: the
    /// interior rows `B..n-B` as `D` (`2 D`) multiply-adds each over equal-length slices,
    /// which the compiler vectorises across rows; the `B` rows at each end entry by entry.
    /// The same summation order as the diagonal-by-diagonal loop of [`Self::mul`], so the
    /// same bits (tested). `n > 2 B`.
    #[inline(always)]
    fn mul_fixed<const B: usize, const D: usize>(a: &SymBand, q: &[f64], second: Option<(&SymBand, &[f64])>, out: &mut [f64]) {
        debug_assert!(D == 2 * B + 1 && a.b == B && a.n > 2 * B);
        let n = a.n;
        let m = n - 2 * B;
        fn diag<const B: usize>(x: &SymBand, k: usize, n: usize, m: usize) -> &[f64] {
            &x.band[k * n + B..k * n + B + m]
        }
        let da: [&[f64]; D] = std::array::from_fn(|k| diag::<B>(a, k, n, m));
        let qa: [&[f64]; D] = std::array::from_fn(|k| &q[k..k + m]);
        let o = &mut out[B..B + m];
        match second {
            None => {
                for t in 0..m {
                    let mut acc = da[0][t] * qa[0][t];
                    for k in 1..D {
                        acc += da[k][t] * qa[k][t];
                    }
                    o[t] = acc;
                }
            }
            Some((b, y)) => {
                let db: [&[f64]; D] = std::array::from_fn(|k| diag::<B>(b, k, n, m));
                let yb: [&[f64]; D] = std::array::from_fn(|k| &y[k..k + m]);
                for t in 0..m {
                    let mut acc = da[0][t] * qa[0][t] + db[0][t] * yb[0][t];
                    for k in 1..D {
                        acc += da[k][t] * qa[k][t] + db[k][t] * yb[k][t];
                    }
                    o[t] = acc;
                }
            }
        }
        // End rows: diagonals k with a column i + k - B inside the matrix only.
        for j in 0..B {
            for (i, ks) in [(j, B - j..D), (n - B + j, 0..D - 1 - j)] {
                let mut acc = 0.0;
                match second {
                    None => {
                        for k in ks {
                            acc += a.band[k * n + i] * q[i + k - B];
                        }
                    }
                    Some((b, y)) => {
                        for k in ks {
                            acc += a.band[k * n + i] * q[i + k - B] + b.band[k * n + i] * y[i + k - B];
                        }
                    }
                }
                out[i] = acc;
            }
        }
    }

    /// `out = A q` diagonal by diagonal, whatever the bandwidth: the reference of the
    /// fixed-bandwidth kernels (tests).
    #[cfg(test)]
    pub(crate) fn mul_by_diagonals(&self, q: &[f64], second: Option<(&SymBand, &[f64])>, out: &mut [f64]) {
        out.fill(0.0);
        for k in 0..=2 * self.b {
            let (da, i0, i1, j0) = self.diagonal(k);
            let m = i1 - i0;
            match second {
                None => out[i0..i1].iter_mut().zip(da).zip(&q[j0..j0 + m]).for_each(|((o, a), x)| *o += a * x),
                Some((b, y)) => {
                    let (db, _, _, _) = b.diagonal(k);
                    out[i0..i1]
                        .iter_mut()
                        .zip(da.iter().zip(db))
                        .zip(q[j0..j0 + m].iter().zip(&y[j0..j0 + m]))
                        .for_each(|((o, (ca, cb)), (vv, yy))| *o += ca * vv + cb * yy)
                }
            }
        }
    }
}
