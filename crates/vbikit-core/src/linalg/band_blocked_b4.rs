//! The four-row blocked one-column sweeps of `band_blocked.rs` at half-bandwidth 4
//! (bending-torsion beams, `structure/torsion.rs`: `(w, theta, phi)` a node), with the window
//! of the four previous unknowns in scalars (a loop-carried `[f64; B]` window is not kept in
//! registers: see `BlockedSweeps::solve_b3`).
//!
//! A block's four rows depend on exactly the four unknowns before it (row `i` reaches back
//! to `i - 4`), so the window after a block is the block itself. Per block: `G` is 4 x 4
//! (`per_block(4)` = 22 values), 5.5 multiply-adds a row against 4 row by row.

use super::band_blocked::per_block;

const PER_BLOCK: usize = per_block(4);

/// Solve `L D L^T x = r` in place with the block operators `fwd`, `bwd` of
/// `BlockedSweeps::new(l, n, 4)`; `l` (4 values a row), `inv_d`: the factor.
pub(super) fn solve(n: usize, fwd: &[f64], bwd: &[f64], l: &[f64], inv_d: &[f64], x: &mut [f64]) {
    let nb = 4 * (n / 4);
    // Forward: L z = r; (w0 .. w3) = the four unknowns before the block.
    let (mut w0, mut w1, mut w2, mut w3) = (0.0, 0.0, 0.0, 0.0);
    for (blk, xs) in fwd.chunks_exact(PER_BLOCK).zip(x[..nb].chunks_exact_mut(4)) {
        let (r0, r1, r2, r3) = (xs[0], xs[1], xs[2], xs[3]);
        let t1 = r1 + blk[0] * r0;
        let t2 = r2 + blk[1] * r0 + blk[2] * r1;
        let t3 = r3 + blk[3] * r0 + blk[4] * r1 + blk[5] * r2;
        let (g, t) = (&blk[6..PER_BLOCK], [r0, t1, t2, t3]);
        for r in 0..4 {
            xs[r] = (t[r] - g[r] * w0) - ((g[4 + r] * w1 + g[8 + r] * w2) + g[12 + r] * w3);
        }
        (w0, w1, w2, w3) = (xs[0], xs[1], xs[2], xs[3]);
    }
    for i in nb..n {
        let r = &l[4 * i..4 * i + 4];
        let s = x[i] - r[0] * w0 - r[1] * w1 - r[2] * w2 - r[3] * w3;
        x[i] = s;
        (w0, w1, w2, w3) = (w1, w2, w3, s);
    }
    // Backward: L^T x = D^-1 z, bottom up; (v0 .. v3) = the four unknowns below.
    let top = n - nb;
    let (mut v0, mut v1, mut v2, mut v3) = (0.0, 0.0, 0.0, 0.0);
    for (blk, (xs, ds)) in bwd.chunks_exact(PER_BLOCK).zip(x[top..].rchunks_exact_mut(4).zip(inv_d[top..].rchunks_exact(4))) {
        let (z0, z1, z2, z3) = (xs[0] * ds[0], xs[1] * ds[1], xs[2] * ds[2], xs[3] * ds[3]);
        let t0 = z0 + blk[0] * z1 + blk[1] * z2 + blk[2] * z3;
        let t1 = z1 + blk[3] * z2 + blk[4] * z3;
        let t2 = z2 + blk[5] * z3;
        let (h, t) = (&blk[6..PER_BLOCK], [t0, t1, t2, z3]);
        for r in 0..4 {
            xs[r] = (t[r] - h[r] * v0) - ((h[4 + r] * v1 + h[8 + r] * v2) + h[12 + r] * v3);
        }
        (v0, v1, v2, v3) = (xs[0], xs[1], xs[2], xs[3]);
    }
    for k in (0..top).rev() {
        // x_k = z_k - sum_{i = k+1}^{k+4} L[i][k] x_i, the window (v0 .. v3) = x_{k+1..k+4}.
        let lk = |i: usize| if i < n { l[4 * i + (k + 4 - i)] } else { 0.0 };
        let s = x[k] * inv_d[k] - lk(k + 1) * v0 - lk(k + 2) * v1 - lk(k + 3) * v2 - lk(k + 4) * v3;
        x[k] = s;
        (v0, v1, v2, v3) = (s, v0, v1, v2);
    }
}
