//! One-column triangular sweeps of a half-bandwidth-3 or -4 `L D L^T` factor, four rows at a
//! time.
//!
//! Why: the coupled step solves one column a step (`x0`, see `coupling/structure_side.rs`),
//! and a row-by-row sweep is one serial chain: row `i` waits for row `i - 1` (a multiply and
//! a subtract, ~8 cycles without FMA), so 40 DOFs cost ~640 cycles of latency a solve
//! however few instructions it has. In blocks of four rows `B = i0..i0+4`,
//!
//! ```text
//! L_BB x_B = r_B - L_BW w        (w = the b unknowns before the block, b = 3 or 4)
//! x_B = (L_BB^-1 r_B) - G w,     G = L_BB^-1 L_BW   (4 x b, precomputed)
//! ```
//!
//! `L_BB^-1 r_B` does not depend on earlier blocks (the out-of-order core runs it ahead),
//! and the four rows of `x_B` are independent given `w`: the chain is one multiply and two
//! adds per *block*. The backward sweep (`L^T`, with the `D^-1` scaling folded in) is the
//! same from the bottom. Cost at b = 3: 4.5 multiply-adds a row instead of 3, and 36 stored
//! values per block (b = 4, bending-torsion beams: 5.5 instead of 4, 44 values); the results
//! differ from the row-by-row sweep by round-off only (the tests compare them and check the
//! residual).
//!
//! Decision: used for single columns only; groups of columns already overlap their chains
//! (`BandedLdlt::solve_group`).

/// Rows per block.
const ROWS: usize = 4;

/// Values stored per block for half-bandwidth `b`: the strict triangle of `L_BB^-1` (6), then
/// `G` column-major (`4 b`: the four rows' coefficients of `w_0`, then of `w_1`, ..., so that
/// pairs of rows are contiguous and the compiler's two-lane vectors need no shuffles).
pub(super) const fn per_block(b: usize) -> usize {
    6 + ROWS * b
}

/// The half-bandwidths with blocked sweeps: 3 (node-major bending beams) and 4 (bending-torsion
/// beams, `structure/torsion.rs`: `(w, theta, phi)` a node). The window `w` of the previous
/// unknowns must fit in one block (`b <= 4`).
pub const BLOCKED_HALF_BANDWIDTHS: [usize; 2] = [3, 4];

/// The precomputed block operators of one factor (see the module doc).
#[derive(Debug, Clone)]
pub struct BlockedSweeps {
    n: usize,
    /// Half-bandwidth, one of [`BLOCKED_HALF_BANDWIDTHS`].
    b: usize,
    /// Forward blocks, rows `4j..4j+4`, top down: `[m10, m20, m21, m30, m31, m32, G]`.
    /// (`G` column-major, see [`per_block`].)
    fwd: Vec<f64>,
    /// Backward blocks, rows `n-4j-4..n-4j`, bottom up: `[u01, u02, u03, u12, u13, u23, H]`.
    bwd: Vec<f64>,
}

impl BlockedSweeps {
    /// From the unit lower factor `L` of half-bandwidth `b` (one of
    /// [`BLOCKED_HALF_BANDWIDTHS`]) stored as `l[b i + (j + b - i)] = L[i][j]`
    /// (`i - b <= j < i`, zero before column 0), `n` rows. `None` for another `b`.
    pub fn new(l: &[f64], n: usize, b: usize) -> Option<BlockedSweeps> {
        if !BLOCKED_HALF_BANDWIDTHS.contains(&b) {
            return None;
        }
        debug_assert_eq!(l.len(), b * n);
        // L[i][j] for any i, j (1 on the diagonal, 0 outside the band or the matrix).
        let lij = |i: usize, j: usize| -> f64 {
            if i == j {
                1.0
            } else if j < i && i - j <= b && i < n {
                l[b * i + (j + b - i)]
            } else {
                0.0
            }
        };
        let n_blocks = n / ROWS;
        let mut fwd = Vec::with_capacity(n_blocks * per_block(b));
        for blk in 0..n_blocks {
            let i0 = ROWS * blk;
            // Unit lower L_BB and its inverse by forward substitution on the identity.
            let lbb = |r: usize, c: usize| lij(i0 + r, i0 + c);
            let minv = unit_lower_inverse(&lbb);
            fwd.extend_from_slice(&[minv[1][0], minv[2][0], minv[2][1], minv[3][0], minv[3][1], minv[3][2]]);
            // L_BW[r][m] = L[i0 + r][i0 - b + m] (zero before column 0).
            for m in 0..b {
                for r in 0..ROWS {
                    let g: f64 = (0..=r)
                        .map(|c| {
                            let col = (i0 + m).checked_sub(b);
                            minv[r][c] * col.map_or(0.0, |j| lij(i0 + c, j))
                        })
                        .sum();
                    fwd.push(g);
                }
            }
        }
        let mut bwd = Vec::with_capacity(n_blocks * per_block(b));
        for blk in 0..n_blocks {
            let k0 = n - ROWS * blk - ROWS;
            // U = L^T: U_BB[r][c] = L[k0 + c][k0 + r]; its inverse is the transpose of the
            // inverse of the lower block L_BB[r][c] = L[k0 + r][k0 + c].
            let lbb = |r: usize, c: usize| lij(k0 + r, k0 + c);
            let minv = unit_lower_inverse(&lbb);
            let uinv = |r: usize, c: usize| minv[c][r];
            bwd.extend_from_slice(&[uinv(0, 1), uinv(0, 2), uinv(0, 3), uinv(1, 2), uinv(1, 3), uinv(2, 3)]);
            // U_BW[c][m] = L[k0 + 4 + m][k0 + c] (zero past the last row).
            for m in 0..b {
                for r in 0..ROWS {
                    let h: f64 = (r..ROWS).map(|c| uinv(r, c) * lij(k0 + ROWS + m, k0 + c)).sum();
                    bwd.push(h);
                }
            }
        }
        Some(BlockedSweeps { n, b, fwd, bwd })
    }

    /// Solve `L D L^T x = r` in place (`x` holds `r` on entry). `l`, `inv_d`: the factor.
    pub fn solve(&self, l: &[f64], inv_d: &[f64], x: &mut [f64]) {
        match self.b {
            3 => self.solve_b3(l, inv_d, x),
            4 => super::band_blocked_b4::solve(self.n, &self.fwd, &self.bwd, l, inv_d, x),
            b => unreachable!("no blocked sweeps at half-bandwidth {b}"),
        }
    }

    /// Half-bandwidth 3, the window of three previous unknowns in scalars. (Measured: the
    /// same sweeps written once for any `B` with the window in a `[f64; B]` array ran the
    /// 200-element bending crossing 30 % slower at `B = 3` for fewer instructions, the
    /// window's loop-carried array not kept in registers; so each bandwidth has its own
    /// kernel, `band_blocked_b4.rs` for 4.)
    fn solve_b3(&self, l: &[f64], inv_d: &[f64], x: &mut [f64]) {
        const PER_BLOCK: usize = per_block(3);
        let n = self.n;
        let nb = 4 * (n / 4);
        // Forward: L z = r.
        let (mut w0, mut w1, mut w2) = (0.0, 0.0, 0.0);
        for (blk, xs) in self.fwd.chunks_exact(PER_BLOCK).zip(x[..nb].chunks_exact_mut(4)) {
            let (r0, r1, r2, r3) = (xs[0], xs[1], xs[2], xs[3]);
            let t1 = r1 + blk[0] * r0;
            let t2 = r2 + blk[1] * r0 + blk[2] * r1;
            let t3 = r3 + blk[3] * r0 + blk[4] * r1 + blk[5] * r2;
            let (g, t) = (&blk[6..18], [r0, t1, t2, t3]);
            for r in 0..4 {
                xs[r] = (t[r] - g[r] * w0) - (g[4 + r] * w1 + g[8 + r] * w2);
            }
            (w0, w1, w2) = (xs[1], xs[2], xs[3]);
        }
        for i in nb..n {
            let r = &l[3 * i..3 * i + 3];
            let s = x[i] - r[0] * w0 - r[1] * w1 - r[2] * w2;
            x[i] = s;
            (w0, w1, w2) = (w1, w2, s);
        }
        // Backward: L^T x = D^-1 z, bottom up; the window is the three unknowns below.
        let top = n - nb;
        let (mut v0, mut v1, mut v2) = (0.0, 0.0, 0.0);
        for (blk, (xs, ds)) in self.bwd.chunks_exact(PER_BLOCK).zip(x[top..].rchunks_exact_mut(4).zip(inv_d[top..].rchunks_exact(4))) {
            let (z0, z1, z2, z3) = (xs[0] * ds[0], xs[1] * ds[1], xs[2] * ds[2], xs[3] * ds[3]);
            let t0 = z0 + blk[0] * z1 + blk[1] * z2 + blk[2] * z3;
            let t1 = z1 + blk[3] * z2 + blk[4] * z3;
            let t2 = z2 + blk[5] * z3;
            let (h, t) = (&blk[6..18], [t0, t1, t2, z3]);
            for r in 0..4 {
                xs[r] = (t[r] - h[r] * v0) - (h[4 + r] * v1 + h[8 + r] * v2);
            }
            (v0, v1, v2) = (xs[0], xs[1], xs[2]);
        }
        for k in (0..top).rev() {
            // x_k = z_k - sum_{i = k+1}^{k+3} L[i][k] x_i, the window (v0, v1, v2) = x_{k+1..k+3}.
            let lk = |i: usize| if i < n { l[3 * i + (k + 3 - i)] } else { 0.0 };
            let s = x[k] * inv_d[k] - lk(k + 1) * v0 - lk(k + 2) * v1 - lk(k + 3) * v2;
            x[k] = s;
            (v0, v1, v2) = (s, v0, v1);
        }
    }
}

/// Inverse of a 4 x 4 unit lower triangular matrix given entry by entry (`a(r, c)`, used
/// for `c < r` only).
fn unit_lower_inverse(a: &dyn Fn(usize, usize) -> f64) -> [[f64; 4]; 4] {
    let mut inv = [[0.0; 4]; 4];
    for c in 0..4 {
        inv[c][c] = 1.0;
        for r in c + 1..4 {
            inv[r][c] = -(c..r).map(|k| a(r, k) * inv[k][c]).sum::<f64>();
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use crate::linalg::banded::{BandedLdlt, SymBand};

    /// A random-ish SPD band matrix of half-bandwidth `b` (diagonally dominant).
    fn band_matrix(n: usize, b: usize) -> SymBand {
        let mut dense = vec![0.0; n * n];
        for i in 0..n {
            for j in i.saturating_sub(b)..=i {
                let v = if i == j { 10.0 + (i % 7) as f64 } else { ((i * 31 + j * 17) % 11) as f64 / 11.0 - 0.5 };
                dense[i * n + j] = v;
                dense[j * n + i] = v;
            }
        }
        SymBand::from_dense(&dense, n, b)
    }

    /// Against the row-by-row sweep (to round-off: 1e-13 of the solution) and through the
    /// residual, at half-bandwidths 3 and 4 (bending-torsion), for sizes with every remainder
    /// `n mod 4` and fewer rows than a block (or than the bandwidth). The reference at b = 3
    /// is the dedicated row recurrence, at b = 4 the generic any-bandwidth solve.
    #[test]
    fn blocked_sweeps_solve_like_the_row_recurrence() {
        for b in super::BLOCKED_HALF_BANDWIDTHS {
            for n in [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 40, 41, 42, 43, 403, 600, 601, 602, 603] {
                let a = band_matrix(n, b);
                let f = BandedLdlt::new(&a).expect("SPD");
                let rhs: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
                let mut rowwise = rhs.clone();
                f.solve_rows(&mut rowwise);
                let mut blocked = rhs.clone();
                f.blocked().expect("b = 3 or 4").solve(f.l(), f.inv_d(), &mut blocked);
                // The factor's own one-column solve takes the blocked sweeps.
                let mut solved = rhs.clone();
                f.solve(&mut solved, 1);
                assert_eq!(solved, blocked, "b = {b}, n = {n}: solve(.., 1) is not the blocked sweep");
                let scale = rowwise.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let diff = rowwise.iter().zip(&blocked).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(diff <= 1e-13 * scale, "b = {b}, n = {n}: blocked and row-wise differ by {diff:e} (scale {scale:e})");
                let mut ax = vec![0.0; n];
                a.mul(&blocked, &mut ax);
                let res = ax.iter().zip(&rhs).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(res <= 1e-12 * 20.0 * scale, "b = {b}, n = {n}: residual {res:e}");
            }
        }
    }

    /// The fixed-bandwidth products (`mul`, `mul2`) at b = 3 and 4 give the bits of the
    /// diagonal-by-diagonal loop, and agree with a dense product, for sizes around the
    /// kernels' threshold `n > 2 b`.
    #[test]
    fn band_products_equal_the_diagonal_loop() {
        for b in [2, 3, 4, 5] {
            for n in [1, 2, 5, 6, 7, 8, 9, 10, 17, 600, 603] {
                let a = band_matrix(n, b);
                let c = SymBand::lin_comb(-1.4, &a, 0.0, &a);
                let q: Vec<f64> = (0..n).map(|i| ((i * 37) % 17) as f64 / 3.0 - 2.5).collect();
                let y: Vec<f64> = (0..n).map(|i| ((i * 53) % 19) as f64 / 7.0 - 1.0).collect();
                let (mut fast, mut slow) = (vec![f64::NAN; n], vec![f64::NAN; n]);
                a.mul(&q, &mut fast);
                a.mul_by_diagonals(&q, None, &mut slow);
                assert_eq!(fast.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), slow.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "mul, b = {b}, n = {n}");
                let dense: Vec<f64> = (0..n).map(|i| (0..n).map(|j| a.get(i, j) * q[j]).sum()).collect();
                let scale = dense.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                assert!(fast.iter().zip(&dense).all(|(f, d)| (f - d).abs() <= 1e-14 * 20.0 * scale), "mul against dense, b = {b}, n = {n}");
                let (mut fast2, mut slow2) = (vec![f64::NAN; n], vec![f64::NAN; n]);
                SymBand::mul2(&a, &q, &c, &y, &mut fast2);
                a.mul_by_diagonals(&q, Some((&c, &y)), &mut slow2);
                assert_eq!(
                    fast2.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    slow2.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "mul2, b = {b}, n = {n}"
                );
            }
        }
    }
}
