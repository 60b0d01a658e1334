//! Two-lane f64 kernels (dot products, four-row dots, four-row combinations) for the spectral
//! structure step's `O(n)` passes: the even and the odd entries are summed in separate lanes
//! and the lanes added at the end, explicitly with SSE2 on x86_64 (always present there) and
//! with the same operations in the same order elsewhere, so every target gives the same bits.
//! (Left to the compiler, these reductions stayed scalar: the order of a float sum is fixed.)

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_and_pd, _mm_castsi128_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_epi64x, _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd, _mm_sub_pd,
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

/// The step constants of [`correct_predict`]: the correctors' `beta dt^2` (`kb`) and
/// `gamma dt` (`kg`), and the predictors' `dt`, `dt^2 (1/2 - beta)` (`cq`), `dt (1 - gamma)`
/// (`cv`).
#[derive(Debug, Clone, Copy)]
pub struct StepCoefficients {
    pub kb: f64,
    pub kg: f64,
    pub dt: f64,
    pub cq: f64,
    pub cv: f64,
}

/// One pass over the modes of a diagonal system closing a step and opening the next, for `W`
/// wheels on four rows each:
///
/// - the feedback `fb = sum_w sum_r c[w][r] rows[w][r]` (wheel by wheel, as
///   [`add_combination4`] into a zeroed `fb`), `a = x0 - d_inv fb`, the correctors
///   `q = qp + kb a`, `qd = vp + kg a`, `qdd = a`;
/// - the next step's predictors and free accelerations into `qp, vp, x0`, as
///   [`newmark_predict`] forms them from the new `q, qd, qdd`;
/// - returned: `rows[w][r] . x0` with the new `x0`, as [`dots4`] sums them.
///
/// Every entry is the same operations in the same order as those separate passes (so the
/// same bits); the SSE2 form reads each row once for both uses, the AVX form runs the
/// entries three times (each loop's constants and pointers then fit the registers). Left to the compiler, the
/// two-lane sums stayed scalar, hence SSE2 on x86_64 (the scalar lanes elsewhere).
// Always inlined: out of line, its argument marshalling cost ~0.17 k instructions a step.
#[inline(always)]
pub fn correct_predict<const W: usize>(
    rows: [[&[f64]; 4]; W],
    c: [[f64; 4]; W],
    k: StepCoefficients,
    (d_inv, alpha, beta): (&[f64], &[f64], &[f64]),
    state: (&mut [f64], &mut [f64], &mut [f64]),
    pred: (&mut [f64], &mut [f64], &mut [f64]),
) -> [[f64; 4]; W] {
    let n = state.0.len();
    let (q, qd, qdd) = (state.0, &mut state.1[..n], &mut state.2[..n]);
    let (qp, vp, x0) = (&mut pred.0[..n], &mut pred.1[..n], &mut pred.2[..n]);
    let (di, al, be) = (&d_inv[..n], &alpha[..n], &beta[..n]);
    // Plain loops, not `[T; N]::map` (which stayed out of line: 0.44 k instructions a step).
    let mut rows = rows;
    for rw in rows.iter_mut() {
        for s in rw.iter_mut() {
            *s = &s[..n];
        }
    }
    let m = n - n % 2;
    #[allow(unused_assignments)]
    let mut acc = [[[0.0f64; 2]; 4]; W];
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present (checked); the kernel's loads and stores stay below `m`.
        acc = unsafe { correct_predict_avx(&rows, &c, k, (di, al, be), (q, qd, qdd), (qp, vp, x0), m) };
    } else {
        // SAFETY: as below.
        acc = unsafe { correct_predict_sse2(&rows, &c, k, (di, al, be), (q, qd, qdd), (qp, vp, x0), 0, m, [[_mm_setzero_pd(); 4]; W]) };
    }
    // The scalar lanes: entry `i` in lane `i % 2` (the odd last entry in lane 0, as the
    // kernels above sum their tails).
    let from = if cfg!(target_arch = "x86_64") { m } else { 0 };
    for i in from..n {
        let mut fb = 0.0;
        for w in 0..W {
            let (r, cw) = (&rows[w], &c[w]);
            fb += cw[0] * r[0][i] + cw[1] * r[1][i] + cw[2] * r[2][i] + cw[3] * r[3][i];
        }
        let a = x0[i] - di[i] * fb;
        (qdd[i], q[i], qd[i]) = (a, qp[i] + k.kb * a, vp[i] + k.kg * a);
        qp[i] = q[i] + k.dt * qd[i] + k.cq * a;
        vp[i] = qd[i] + k.cv * a;
        x0[i] = al[i] * qp[i] + be[i] * vp[i];
        for w in 0..W {
            for r in 0..4 {
                acc[w][r][i % 2] += rows[w][r][i] * x0[i];
            }
        }
    }
    let mut out = [[0.0; 4]; W];
    for (o, a) in out.iter_mut().zip(&acc) {
        for (o, a) in o.iter_mut().zip(a) {
            *o = a[0] + a[1];
        }
    }
    out
}

/// The two-lane (SSE2) body of [`correct_predict`] over the pairs of entries `from..m`,
/// continuing the lane sums `av`; every slice holds at least `m` entries.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
#[allow(clippy::type_complexity)]
unsafe fn correct_predict_sse2<const W: usize>(
    rows: &[[&[f64]; 4]; W],
    c: &[[f64; 4]; W],
    k: StepCoefficients,
    (di, al, be): (&[f64], &[f64], &[f64]),
    (q, qd, qdd): (&mut [f64], &mut [f64], &mut [f64]),
    (qp, vp, x0): (&mut [f64], &mut [f64], &mut [f64]),
    from: usize,
    m: usize,
    mut av: [[__m128d; 4]; W],
) -> [[[f64; 2]; 4]; W] {
    // SAFETY (whole body): the caller's bounds; SSE2 is part of x86_64.
    unsafe {
        let mut out = [[[0.0; 2]; 4]; W];
        if from >= m {
            for (o, a) in out.iter_mut().zip(&av) {
                for (o, a) in o.iter_mut().zip(a) {
                    *o = lanes(*a);
                }
            }
            return out;
        }
        let mut cv = [[_mm_setzero_pd(); 4]; W];
        for (v, c) in cv.iter_mut().zip(c) {
            for (v, &c) in v.iter_mut().zip(c) {
                *v = _mm_set1_pd(c);
            }
        }
        let (kbv, kgv, dtv, cqv, cvv) = (_mm_set1_pd(k.kb), _mm_set1_pd(k.kg), _mm_set1_pd(k.dt), _mm_set1_pd(k.cq), _mm_set1_pd(k.cv));
        for i in (from..m).step_by(2) {
            let mut fb = _mm_setzero_pd();
            for w in 0..W {
                let (r, cw) = (&rows[w], &cv[w]);
                let s01 = _mm_add_pd(_mm_mul_pd(cw[0], load(r[0], i)), _mm_mul_pd(cw[1], load(r[1], i)));
                let s = _mm_add_pd(_mm_add_pd(s01, _mm_mul_pd(cw[2], load(r[2], i))), _mm_mul_pd(cw[3], load(r[3], i)));
                fb = _mm_add_pd(fb, s);
            }
            let a = _mm_sub_pd(load(x0, i), _mm_mul_pd(load(di, i), fb));
            let yn = _mm_add_pd(load(qp, i), _mm_mul_pd(kbv, a));
            let vn = _mm_add_pd(load(vp, i), _mm_mul_pd(kgv, a));
            _mm_storeu_pd(qdd.as_mut_ptr().add(i), a);
            _mm_storeu_pd(q.as_mut_ptr().add(i), yn);
            _mm_storeu_pd(qd.as_mut_ptr().add(i), vn);
            let p = _mm_add_pd(_mm_add_pd(yn, _mm_mul_pd(dtv, vn)), _mm_mul_pd(cqv, a));
            let wv = _mm_add_pd(vn, _mm_mul_pd(cvv, a));
            let x = _mm_add_pd(_mm_mul_pd(load(al, i), p), _mm_mul_pd(load(be, i), wv));
            _mm_storeu_pd(qp.as_mut_ptr().add(i), p);
            _mm_storeu_pd(vp.as_mut_ptr().add(i), wv);
            _mm_storeu_pd(x0.as_mut_ptr().add(i), x);
            for w in 0..W {
                for r in 0..4 {
                    av[w][r] = _mm_add_pd(av[w][r], _mm_mul_pd(load(rows[w][r], i), x));
                }
            }
        }
        for (o, a) in out.iter_mut().zip(&av) {
            for (o, a) in o.iter_mut().zip(a) {
                *o = lanes(*a);
            }
        }
        out
    }
}

/// [`correct_predict_sse2`] with the element-wise work four entries at a time (AVX) and
/// the lane sums kept two-lane: each four-entry product is added low pair first, then high
/// pair, the additions of the two-lane kernel in its order (the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
#[allow(clippy::type_complexity)]
unsafe fn correct_predict_avx<const W: usize>(
    rows: &[[&[f64]; 4]; W],
    c: &[[f64; 4]; W],
    k: StepCoefficients,
    coef: (&[f64], &[f64], &[f64]),
    state: (&mut [f64], &mut [f64], &mut [f64]),
    pred: (&mut [f64], &mut [f64], &mut [f64]),
    m: usize,
) -> [[[f64; 2]; 4]; W] {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_castpd256_pd128, _mm256_extractf128_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_permute2f128_pd, _mm256_set1_pd,
        _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd,
    };
    let (di, al, be) = coef;
    let (q, qd, qdd) = state;
    let (qp, vp, x0) = pred;
    let m4 = m - m % 4;
    let ld = |s: &[f64], i: usize| -> __m256d {
        debug_assert!(i + 4 <= s.len());
        // SAFETY: `i + 4 <= m4 <= s.len()`.
        unsafe { _mm256_loadu_pd(s.as_ptr().add(i)) }
    };
    let st = |s: &mut [f64], i: usize, v: __m256d| {
        debug_assert!(i + 4 <= s.len());
        // SAFETY: `i + 4 <= m4 <= s.len()`.
        unsafe { _mm256_storeu_pd(s.as_mut_ptr().add(i), v) }
    };
    // Three passes over the entries, each entry's operations in the order of the one-pass
    // form (so the same bits): the feedback and `a` (the rows and their coefficients), then
    // the correctors and the next predictors (the step constants), then the rows times the
    // new `x0`. Each pass keeps its constants and base pointers in registers; the one-pass
    // loop had more of both than x86_64 has registers and reloaded them every four entries.
    let mut cv = [[_mm256_setzero_pd(); 4]; W];
    for (v, c) in cv.iter_mut().zip(c) {
        for (v, &c) in v.iter_mut().zip(c) {
            *v = _mm256_set1_pd(c);
        }
    }
    for i in (0..m4).step_by(4) {
        let mut fb = _mm256_setzero_pd();
        for w in 0..W {
            let (r, cw) = (&rows[w], &cv[w]);
            let s01 = _mm256_add_pd(_mm256_mul_pd(cw[0], ld(r[0], i)), _mm256_mul_pd(cw[1], ld(r[1], i)));
            let s = _mm256_add_pd(_mm256_add_pd(s01, _mm256_mul_pd(cw[2], ld(r[2], i))), _mm256_mul_pd(cw[3], ld(r[3], i)));
            fb = _mm256_add_pd(fb, s);
        }
        st(qdd, i, _mm256_sub_pd(ld(x0, i), _mm256_mul_pd(ld(di, i), fb)));
    }
    let (kbv, kgv, dtv, cqv, cvv) = (_mm256_set1_pd(k.kb), _mm256_set1_pd(k.kg), _mm256_set1_pd(k.dt), _mm256_set1_pd(k.cq), _mm256_set1_pd(k.cv));
    for i in (0..m4).step_by(4) {
        let a = ld(qdd, i);
        let yn = _mm256_add_pd(ld(qp, i), _mm256_mul_pd(kbv, a));
        let vn = _mm256_add_pd(ld(vp, i), _mm256_mul_pd(kgv, a));
        let p = _mm256_add_pd(_mm256_add_pd(yn, _mm256_mul_pd(dtv, vn)), _mm256_mul_pd(cqv, a));
        let wv = _mm256_add_pd(vn, _mm256_mul_pd(cvv, a));
        let x = _mm256_add_pd(_mm256_mul_pd(ld(al, i), p), _mm256_mul_pd(ld(be, i), wv));
        st(q, i, yn);
        st(qd, i, vn);
        st(qp, i, p);
        st(vp, i, wv);
        st(x0, i, x);
    }
    // Two rows' two-lane sums in one register (`[r lane 0, r lane 1, r' lane 0, r' lane 1]`):
    // the low pairs of both products added first, then the high pairs, as the two-lane
    // kernel adds them.
    let mut acc = [[_mm256_setzero_pd(); 2]; W];
    for i in (0..m4).step_by(4) {
        let x = ld(x0, i);
        for w in 0..W {
            for h in 0..2 {
                let p0 = _mm256_mul_pd(ld(rows[w][2 * h], i), x);
                let p1 = _mm256_mul_pd(ld(rows[w][2 * h + 1], i), x);
                let lo = _mm256_permute2f128_pd::<0x20>(p0, p1);
                let hi = _mm256_permute2f128_pd::<0x31>(p0, p1);
                acc[w][h] = _mm256_add_pd(_mm256_add_pd(acc[w][h], lo), hi);
            }
        }
    }
    let mut av = [[_mm_setzero_pd(); 4]; W];
    for (v, a) in av.iter_mut().zip(&acc) {
        for h in 0..2 {
            (v[2 * h], v[2 * h + 1]) = (_mm256_castpd256_pd128(a[h]), _mm256_extractf128_pd::<1>(a[h]));
        }
    }
    // SAFETY: the remaining pair (if any) is below `m`.
    unsafe { correct_predict_sse2(rows, c, k, (di, al, be), (q, qd, qdd), (qp, vp, x0), m4, m, av) }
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
            // The fused pass against the separate kernels it stands for.
            let k = StepCoefficients { kb: 2.5e-7, kg: 5e-4, dt: 1e-3, cq: 2.5e-7, cv: 5e-4 };
            let (c0, c1) = ([0.2, -1.5, 3.0, 0.7], [1.1, 0.0, -0.4, 2.2]);
            let r2 = [&rows[3][..], &rows[1][..], &rows[0][..], &rows[2][..]];
            let (d, al, be) = (v(0.9), v(1.9), v(0.4));
            let mut fb = vec![0.0; n];
            add_combination4(&mut fb, c0, r);
            add_combination4(&mut fb, c1, r2);
            let a: Vec<f64> = (0..n).map(|i| x[i] - d[i] * fb[i]).collect();
            let q: Vec<f64> = (0..n).map(|i| y[i] + k.kb * a[i]).collect();
            let qd: Vec<f64> = (0..n).map(|i| z[i] + k.kg * a[i]).collect();
            let (mut qp2, mut vp2, mut x02) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            newmark_predict((&q, &qd, &a), (k.dt, k.cq, k.cv), (&al, &be), (&mut qp2, &mut vp2, &mut x02));
            let want = [dots4(r, &x02), dots4(r2, &x02)];
            let (mut sq, mut sqd, mut sqdd) = (vec![9.0; n], vec![9.0; n], vec![9.0; n]);
            let (mut pq, mut pv, mut px) = (y.clone(), z.clone(), x.clone());
            let got = correct_predict([r, r2], [c0, c1], k, (&d, &al, &be), (&mut sq, &mut sqd, &mut sqdd), (&mut pq, &mut pv, &mut px));
            assert_eq!(got, want);
            assert_eq!((sq, sqd, sqdd), (q, qd, a));
            assert_eq!((pq, pv, px), (qp2, vp2, x02));
        }
    }
}
