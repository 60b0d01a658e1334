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
