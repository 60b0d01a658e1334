//! Small dense solves: the contact system of a coupled step (a few wheels) and a vehicle's
//! effective matrix, where a general library's per-call set-up costs more than the arithmetic.

/// Gaussian elimination with partial pivoting, in place (`a` row-major n x n, `x` holds the
/// right-hand side on entry and the solution on exit). Allocation-free.
pub fn solve_dense_in_place(a: &mut [f64], x: &mut [f64], n: usize) -> std::result::Result<(), String> {
    // Two wheels (a half car, a two-axle truck) by Cramer's rule when well conditioned: one
    // division on the step's critical path instead of three in a chain.
    if n == 2 {
        let det = a[0] * a[3] - a[1] * a[2];
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if det.is_finite() && det.abs() > 1e-6 * scale * scale {
            let inv = 1.0 / det;
            let (b0, b1) = (x[0], x[1]);
            x[0] = (a[3] * b0 - a[1] * b1) * inv;
            x[1] = (a[0] * b1 - a[2] * b0) * inv;
            return Ok(());
        }
    }
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if a[r * n + col].abs() > a[piv * n + col].abs() {
                piv = r;
            }
        }
        let pv = a[piv * n + col];
        if !(pv.abs() > 1e-300) || !pv.is_finite() {
            return Err("singular contact system".into());
        }
        if piv != col {
            for k in 0..n {
                a.swap(col * n + k, piv * n + k);
            }
            x.swap(col, piv);
        }
        for r in col + 1..n {
            let f = a[r * n + col] / pv;
            if f != 0.0 {
                for k in col..n {
                    a[r * n + k] -= f * a[col * n + k];
                }
                x[r] -= f * x[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = x[col];
        for k in col + 1..n {
            s -= a[col * n + k] * x[k];
        }
        x[col] = s / a[col * n + col];
    }
    Ok(())
}

/// `sum v_i^2` with four independent accumulators: a single running sum is a serial chain
/// of adds (~4 cycles each) that the compiler may not reassociate, and divergence checks run
/// at the end of every step.
pub fn sum_of_squares(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k] * c[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest.iter().map(|x| x * x).sum::<f64>()
}

/// [`solve_dense_in_place`] for a system whose size `N` is known at compile time (the
/// coupled step's fixed-size path, one vehicle with a few wheels): the same operations in
/// the same order, so the same bits, with the loops unrolled and no index checks.
#[inline(always)]
pub fn solve_dense_fixed<const N: usize>(a: &mut [[f64; N]; N], x: &mut [f64; N]) -> std::result::Result<(), String> {
    if N == 2 {
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        if det.is_finite() && det.abs() > 1e-6 * scale * scale {
            let inv = 1.0 / det;
            let (b0, b1) = (x[0], x[1]);
            x[0] = (a[1][1] * b0 - a[0][1] * b1) * inv;
            x[1] = (a[0][0] * b1 - a[1][0] * b0) * inv;
            return Ok(());
        }
    }
    for col in 0..N {
        let mut piv = col;
        for r in col + 1..N {
            if a[r][col].abs() > a[piv][col].abs() {
                piv = r;
            }
        }
        let pv = a[piv][col];
        if !(pv.abs() > 1e-300) || !pv.is_finite() {
            return Err("singular contact system".into());
        }
        if piv != col {
            a.swap(col, piv);
            x.swap(col, piv);
        }
        for r in col + 1..N {
            let f = a[r][col] / pv;
            if f != 0.0 {
                for k in col..N {
                    a[r][k] -= f * a[col][k];
                }
                x[r] -= f * x[col];
            }
        }
    }
    for col in (0..N).rev() {
        let mut s = x[col];
        for k in col + 1..N {
            s -= a[col][k] * x[k];
        }
        x[col] = s / a[col][col];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixed-size solve against the general one, bit for bit, on systems of every size it
    /// serves: random ones (a linear congruential generator, so the test is reproducible),
    /// ones that need row exchanges, a two-wheel one too ill-conditioned for Cramer's rule,
    /// and a singular one (the same error).
    fn same_bits<const N: usize>(a: [[f64; N]; N], b: [f64; N]) {
        let (mut af, mut xf) = (a, b);
        let mut ag: Vec<f64> = a.iter().flatten().copied().collect();
        let mut xg = b.to_vec();
        let (rf, rg) = (solve_dense_fixed(&mut af, &mut xf), solve_dense_in_place(&mut ag, &mut xg, N));
        assert_eq!(rf, rg);
        if rf.is_ok() {
            assert_eq!(xf.map(f64::to_bits).to_vec(), xg.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "N = {N}");
        }
    }

    fn random<const N: usize>(seed: &mut u64) -> ([[f64; N]; N], [f64; N]) {
        let mut next = || {
            *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut a = [[0.0; N]; N];
        for row in a.iter_mut() {
            for v in row.iter_mut() {
                *v = next();
            }
        }
        let mut b = [0.0; N];
        b.iter_mut().for_each(|v| *v = next() * 1e5);
        (a, b)
    }

    #[test]
    fn the_fixed_size_solve_gives_the_general_solves_bits() {
        let mut seed = 7;
        for _ in 0..200 {
            let (a, b) = random::<2>(&mut seed);
            same_bits(a, b);
            let (a, b) = random::<3>(&mut seed);
            same_bits(a, b);
            let (a, b) = random::<4>(&mut seed);
            same_bits(a, b);
        }
        // Cramer's rule refused (det tiny against the entries): elimination with a row swap.
        same_bits([[1.0, 1.0], [1.0, 1.0 + 1e-9]], [1.0, 2.0]);
        // Pivoting on a zero leading entry; a singular system.
        same_bits([[0.0, 1.0, 2.0], [3.0, 0.0, 1.0], [1.0, 1.0, 0.0]], [1.0, 2.0, 3.0]);
        same_bits([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [1.0, 0.0, 1.0]], [1.0, 2.0, 3.0]);
    }
}
