//! Two-lane f64 kernels (dot products, four-row dots, four-row combinations) for the spectral
//! structure step's `O(n)` passes: the even and the odd entries are summed in separate lanes
//! and the lanes added at the end, explicitly with SSE2 on x86_64 (always present there) and
//! with the same operations in the same order elsewhere, so every target gives the same bits.
//! (Left to the compiler, these reductions stayed scalar: the order of a float sum is fixed.)

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_and_pd, _mm_castsi128_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_epi64x, _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd,
};

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn load(s: &[f64], k: usize) -> __m128d {
    debug_assert!(k + 2 <= s.len());
    // SAFETY: callers pass `k + 2 <= s.len()` (the loops below run over pairs below `n`).
    unsafe { _mm_loadu_pd(s.as_ptr().add(k)) }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes(v: __m128d) -> [f64; 2] {
    let mut out = [0.0; 2];
    // SAFETY: `out` holds two f64.
    unsafe { _mm_storeu_pd(out.as_mut_ptr(), v) };
    out
}

/// `[rows[r] . x]` for four rows (each at least `x.len()` long).
#[inline]
pub fn dots4(rows: [&[f64]; 4], x: &[f64]) -> [f64; 4] {
    let n = x.len();
    let rows = [&rows[0][..n], &rows[1][..n], &rows[2][..n], &rows[3][..n]];
    let m = n - n % 2;
    #[allow(unused_assignments)]
    let mut acc = [[0.0f64; 2]; 4];
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of x86_64; the loads stay below `m <= n`.
        unsafe {
            let (mut a0, mut a1, mut a2, mut a3) = (_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd());
            for k in (0..m).step_by(2) {
                let xv = load(x, k);
                a0 = _mm_add_pd(a0, _mm_mul_pd(load(rows[0], k), xv));
                a1 = _mm_add_pd(a1, _mm_mul_pd(load(rows[1], k), xv));
                a2 = _mm_add_pd(a2, _mm_mul_pd(load(rows[2], k), xv));
                a3 = _mm_add_pd(a3, _mm_mul_pd(load(rows[3], k), xv));
            }
            acc = [lanes(a0), lanes(a1), lanes(a2), lanes(a3)];
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in (0..m).step_by(2) {
        for r in 0..4 {
            acc[r][0] += rows[r][k] * x[k];
            acc[r][1] += rows[r][k + 1] * x[k + 1];
        }
    }
    if m < n {
        for r in 0..4 {
            acc[r][0] += rows[r][m] * x[m];
        }
    }
    acc.map(|a| a[0] + a[1])
}

/// `r . x` (`r` at least `x.len()` long).
#[inline]
pub fn dot(r: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    let r = &r[..n];
    let m = n - n % 2;
    #[allow(unused_assignments)]
    let mut acc = [0.0f64; 2];
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: as in `dots4`.
        unsafe {
            let mut a = _mm_setzero_pd();
            for k in (0..m).step_by(2) {
                a = _mm_add_pd(a, _mm_mul_pd(load(r, k), load(x, k)));
            }
            acc = lanes(a);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in (0..m).step_by(2) {
        acc[0] += r[k] * x[k];
        acc[1] += r[k + 1] * x[k + 1];
    }
    if m < n {
        acc[0] += r[m] * x[m];
    }
    acc[0] + acc[1]
}

/// `sum_k c[k] |x[k]|` (`c` at least `x.len()` long).
#[inline]
pub fn abs_weighted_sum(c: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    let c = &c[..n];
    let m = n - n % 2;
    #[allow(unused_assignments)]
    let mut acc = [0.0f64; 2];
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: as in `dots4`; the mask clears the sign bits (|x|, exactly).
        unsafe {
            let mask = _mm_castsi128_pd(_mm_set1_epi64x(i64::MAX));
            let mut a = _mm_setzero_pd();
            for k in (0..m).step_by(2) {
                a = _mm_add_pd(a, _mm_mul_pd(load(c, k), _mm_and_pd(load(x, k), mask)));
            }
            acc = lanes(a);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in (0..m).step_by(2) {
        acc[0] += c[k] * x[k].abs();
        acc[1] += c[k + 1] * x[k + 1].abs();
    }
    if m < n {
        acc[0] += c[m] * x[m].abs();
    }
    acc[0] + acc[1]
}

/// `[r . y, r . yd, r . ydd]` in one pass over `r`.
#[inline]
pub fn dot3(r: &[f64], y: &[f64], yd: &[f64], ydd: &[f64]) -> [f64; 3] {
    let n = y.len();
    let (r, yd, ydd) = (&r[..n], &yd[..n], &ydd[..n]);
    let m = n - n % 2;
    #[allow(unused_assignments)]
    let mut acc = [[0.0f64; 2]; 3];
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: as in `dots4`.
        unsafe {
            let (mut a0, mut a1, mut a2) = (_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd());
            for k in (0..m).step_by(2) {
                let rv = load(r, k);
                a0 = _mm_add_pd(a0, _mm_mul_pd(rv, load(y, k)));
                a1 = _mm_add_pd(a1, _mm_mul_pd(rv, load(yd, k)));
                a2 = _mm_add_pd(a2, _mm_mul_pd(rv, load(ydd, k)));
            }
            acc = [lanes(a0), lanes(a1), lanes(a2)];
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in (0..m).step_by(2) {
        for (a, v) in acc.iter_mut().zip([y, yd, ydd]) {
            a[0] += r[k] * v[k];
            a[1] += r[k + 1] * v[k + 1];
        }
    }
    if m < n {
        for (a, v) in acc.iter_mut().zip([y, yd, ydd]) {
            a[0] += r[m] * v[m];
        }
    }
    acc.map(|a| a[0] + a[1])
}

/// `out[k] += c[0] rows[0][k] + c[1] rows[1][k] + c[2] rows[2][k] + c[3] rows[3][k]`.
#[inline]
pub fn add_combination4(out: &mut [f64], c: [f64; 4], rows: [&[f64]; 4]) {
    let n = out.len();
    let rows = [&rows[0][..n], &rows[1][..n], &rows[2][..n], &rows[3][..n]];
    let m = n - n % 2;
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `dots4`; the store writes the two entries just loaded.
    unsafe {
        let cv = c.map(|x| _mm_set1_pd(x));
        for k in (0..m).step_by(2) {
            let s01 = _mm_add_pd(_mm_mul_pd(cv[0], load(rows[0], k)), _mm_mul_pd(cv[1], load(rows[1], k)));
            let s = _mm_add_pd(_mm_add_pd(s01, _mm_mul_pd(cv[2], load(rows[2], k))), _mm_mul_pd(cv[3], load(rows[3], k)));
            _mm_storeu_pd(out.as_mut_ptr().add(k), _mm_add_pd(load(out, k), s));
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    for k in 0..m {
        out[k] += c[0] * rows[0][k] + c[1] * rows[1][k] + c[2] * rows[2][k] + c[3] * rows[3][k];
    }
    for k in m..n {
        out[k] += c[0] * rows[0][k] + c[1] * rows[1][k] + c[2] * rows[2][k] + c[3] * rows[3][k];
    }
}

/// Newmark predictors and the free accelerations of a diagonal system, entry by entry:
/// `qp = q + dt qd + cq qdd`, `vp = qd + cv qdd`, `x0 = alpha qp + beta vp` (the same
/// operations in the same order as `Newmark::predict` with `cq = dt^2 (1/2 - beta)`,
/// `cv = dt (1 - gamma)`).
#[inline]
pub fn newmark_predict(q: (&[f64], &[f64], &[f64]), (dt, cq, cv): (f64, f64, f64), (alpha, beta): (&[f64], &[f64]), out: (&mut [f64], &mut [f64], &mut [f64])) {
    let n = q.0.len();
    let (y, v, a) = (q.0, &q.1[..n], &q.2[..n]);
    let (al, be) = (&alpha[..n], &beta[..n]);
    let (qp, vp, x0) = (&mut out.0[..n], &mut out.1[..n], &mut out.2[..n]);
    let m = n - n % 2;
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86_64; loads and stores stay below `m <= n`.
    unsafe {
        let (dtv, cqv, cvv) = (_mm_set1_pd(dt), _mm_set1_pd(cq), _mm_set1_pd(cv));
        for k in (0..m).step_by(2) {
            let (yk, vk, ak) = (load(y, k), load(v, k), load(a, k));
            let p = _mm_add_pd(_mm_add_pd(yk, _mm_mul_pd(dtv, vk)), _mm_mul_pd(cqv, ak));
            let w = _mm_add_pd(vk, _mm_mul_pd(cvv, ak));
            _mm_storeu_pd(qp.as_mut_ptr().add(k), p);
            _mm_storeu_pd(vp.as_mut_ptr().add(k), w);
            _mm_storeu_pd(x0.as_mut_ptr().add(k), _mm_add_pd(_mm_mul_pd(load(al, k), p), _mm_mul_pd(load(be, k), w)));
        }
    }
    let from = if cfg!(target_arch = "x86_64") { m } else { 0 };
    for k in from..n {
        qp[k] = y[k] + dt * v[k] + cq * a[k];
        vp[k] = v[k] + cv * a[k];
        x0[k] = al[k] * qp[k] + be[k] * vp[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernels against the plain two-lane sums they stand for, bit for bit, every parity.
    #[test]
    fn kernels_equal_their_scalar_definitions() {
        for n in 0..9usize {
            let v = |s: f64| (0..n).map(|k| ((k as f64 + 1.0) * s).sin()).collect::<Vec<f64>>();
            let (x, y, z) = (v(0.7), v(1.3), v(2.1));
            let rows = [v(0.3), v(0.5), v(1.1), v(1.7)];
            let lane_dot = |r: &[f64], x: &[f64]| {
                let mut a = [0.0f64; 2];
                for k in 0..n {
                    a[k % 2] += r[k] * x[k];
                }
                a[0] + a[1]
            };
            let r = [&rows[0][..], &rows[1][..], &rows[2][..], &rows[3][..]];
            assert_eq!(dots4(r, &x), r.map(|r| lane_dot(r, &x)));
            assert_eq!(dot(&rows[0], &x), lane_dot(&rows[0], &x));
            let xa: Vec<f64> = x.iter().map(|v| v.abs()).collect();
            assert_eq!(abs_weighted_sum(&rows[2], &x), lane_dot(&rows[2], &xa));
            assert_eq!(dot3(&rows[1], &x, &y, &z), [lane_dot(&rows[1], &x), lane_dot(&rows[1], &y), lane_dot(&rows[1], &z)]);
            let mut out = z.clone();
            add_combination4(&mut out, [0.2, -1.5, 3.0, 0.7], r);
            let want: Vec<f64> = (0..n).map(|k| z[k] + (0.2 * r[0][k] + -1.5 * r[1][k] + 3.0 * r[2][k] + 0.7 * r[3][k])).collect();
            assert_eq!(out, want);
            let (mut qp, mut vp, mut x0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            newmark_predict((&x, &y, &z), (1e-3, 2.5e-7, 5e-4), (&rows[0], &rows[1]), (&mut qp, &mut vp, &mut x0));
            for k in 0..n {
                // `Newmark::predict` at gamma = 1/2, beta = 1/4, dt = 1e-3.
                let (p, w) = (x[k] + 1e-3 * y[k] + 2.5e-7 * z[k], y[k] + 5e-4 * z[k]);
                assert_eq!((qp[k], vp[k], x0[k]), (p, w, rows[0][k] * p + rows[1][k] * w));
            }
        }
    }
}
