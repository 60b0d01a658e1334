//! Four-lane f64 sums over the modes (dot products, four-row dots, the closing pass of the
//! spectral step) and the element-wise kernels of the spectral structure step's `O(n)` passes.
//!
//! **The summation order (one rule for every modal sum).** A sum `sum_k t_k` over `n` terms
//! is four partial sums: lane `j` (0..4) sums the terms `k = j mod 4` in increasing `k`,
//! starting from `+0`, and the result is `(s0 + s2) + (s1 + s3)`. Every product is rounded
//! on its own and then added (no FMA). The rule is the same on every target and in every
//! form: AVX (one register of four lanes), SSE2 (two registers of two lanes, entries
//! `4b, 4b+1` in the first and `4b+2, 4b+3` in the second) and the scalar lanes elsewhere;
//! the `n mod 4` last entries go to their lanes one by one in every form. The forms are
//! tested against each other bit for bit (AVX where the CPU has it), so a result does not
//! depend on the CPU. Every sum over the modes uses this rule, so sums of the same quantity
//! agree wherever they are formed: the carrier's rows of `x0` in the closing pass and in
//! `dots4`, the divergence test's `qdd . qdd` (in the closing pass and in `dot`), the entries
//! of `A^-1 = Phi D^-1 Phi^T` at preparation (`structure/spectral_modes.rs`), the recorder's
//! position sums and its node sums, and the deck-peak bound's tail (`record/modal_readout.rs`).
//! (The scan's few-term partial bounds over the first modes stay sequential: they only decide
//! which nodes are summed in full, and the bound's margin covers any order's round-off.)
//!
//! Passes that gain nothing: `SpectralCarrier::predict` has no sum over the modes on a step
//! (the rows of `x0` come from the closing pass; `dots4` runs when a wheel enters an element).
//!
//! Why four lanes: with AVX a block of four modes is one multiply and one add a sum, where
//! the former two-lane order needed two permutes and an extra add a pair of sums to keep
//! it (and the registers to hold both halves). Why no FMA: FMA is not on every x86_64 CPU
//! (nor part of its baseline), and its single rounding of `a b + c` cannot be reproduced
//! with SSE2's separate multiply and add, so a fused form would give other bits on other
//! machines. Four lanes without FMA is the widest order every x86_64 can compute exactly
//! alike (SSE2 is part of x86_64). The combination `(s0 + s2) + (s1 + s3)` is what AVX forms
//! cheapest (the high half added to the low half, then the two lanes).
//!
//! The element-wise kernels (`add_combination4`, `newmark_predict`, the correctors and
//! predictors of `correct_predict`) have no order to choose: each entry's operations are the
//! same in every form.
//!
//! The closing pass has three entry points with one body (`correct_predict_raw`): on slices
//! (`correct_predict`, the tests' reference), and on one buffer of the six state vectors
//! (`correct_predict_buffer`, the spectral carrier's form: one base pointer and `n`). Its AVX
//! form is out of line (`closing_pass_avx`): inlined into the carrier's `advance`, its loops
//! measured ~10 instructions more per four modes (pointers spilled among the caller's live
//! registers) than the call costs.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{__m128d, _mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd};

// The register forms (`Quad`, `Scalar`, `Sse2`, `Avx`).
#[path = "lanes_forms.rs"]
mod forms;
pub(crate) use forms::Quad;
#[cfg(target_arch = "x86_64")]
pub(crate) use forms::{Avx, Sse2};
// (On x86_64 the scalar lanes are the tests' reference only.)
#[cfg_attr(target_arch = "x86_64", allow(unused_imports))]
pub(crate) use forms::Scalar;

/// The AVX closing pass out of line: inlined into `SpectralCarrier::advance` its loops
/// measured ~11 instructions more per four modes (two wheels; pointers spilled and shuffled
/// among the caller's live registers) than the call costs.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline(never)]
unsafe fn closing_pass_avx<const W: usize>(
    rows: &[[*const f64; 4]; W],
    c: &[[f64; 4]; W],
    k: &StepCoefficients,
    coef: &[*const f64; 3],
    base: *mut f64,
    n: usize,
) -> ([[f64; 4]; W], f64) {
    // SAFETY: the caller's; AVX present.
    unsafe { closing_pass_body::<Avx, W>(rows, c, k, coef, base, n) }
}

/// [`correct_predict_raw`] with the six state vectors at `base + v n`.
///
/// # Safety
/// As [`correct_predict_buffer`].
#[inline(always)]
unsafe fn closing_pass_body<V: Quad, const W: usize>(
    rows: &[[*const f64; 4]; W],
    c: &[[f64; 4]; W],
    k: &StepCoefficients,
    coef: &[*const f64; 3],
    base: *mut f64,
    n: usize,
) -> ([[f64; 4]; W], f64) {
    // SAFETY: the caller's bounds: `base` holds six `n`-entry vectors.
    unsafe {
        let state = [base, base.add(n), base.add(2 * n), base.add(3 * n), base.add(4 * n), base.add(5 * n)];
        correct_predict_raw::<V, W>(*rows, *c, *k, *coef, state, n)
    }
}

/// [`correct_predict_raw`] with `state` one buffer of six `n`-entry vectors at `base`, in the
/// order `q, qd, qdd, qp, vp, x0` (the spectral carrier's modal buffer): one base pointer
/// and `n` instead of six slices.
///
/// # Safety
/// `base` holds `6 n` entries, apart from the rows and `coef` (each `n` entries); `V` as
/// [`Quad`].
#[inline(always)]
pub(crate) unsafe fn correct_predict_buffer<V: Quad, const W: usize>(
    rows: &[[*const f64; 4]; W],
    c: &[[f64; 4]; W],
    k: &StepCoefficients,
    coef: &[*const f64; 3],
    base: *mut f64,
    n: usize,
) -> ([[f64; 4]; W], f64) {
    // SAFETY: the caller's.
    unsafe { V::closing_pass::<W>(rows, c, k, coef, base, n) }
}

/// The four lanes' sum: `(s0 + s2) + (s1 + s3)` (module doc).
#[inline(always)]
pub(crate) fn combine(l: [f64; 4]) -> f64 {
    (l[0] + l[2]) + (l[1] + l[3])
}

/// `[a_s . b_s]` for `S` pairs of slices over their first `n` entries, four lanes each.
///
/// # Safety
/// Every slice holds at least `n` entries; `V` as [`Quad`].
#[inline(always)]
pub(crate) unsafe fn sums_with<V: Quad, const S: usize>(terms: [(&[f64], &[f64]); S], n: usize) -> [f64; S] {
    let m4 = n - n % 4;
    // SAFETY (loads): `k + 4 <= m4 <= n`; the caller's `V`.
    let mut acc = [unsafe { V::splat(0.0) }; S];
    for k in (0..m4).step_by(4) {
        for s in 0..S {
            acc[s] = unsafe { acc[s].add(V::load(terms[s].0, k).mul(V::load(terms[s].1, k))) };
        }
    }
    let mut out = [0.0; S];
    for s in 0..S {
        let mut l = unsafe { acc[s].lanes() };
        for k in m4..n {
            l[k % 4] += terms[s].0[k] * terms[s].1[k];
        }
        out[s] = combine(l);
    }
    out
}

/// `sum_k c[k] |x[k]|` over the first `n` entries, four lanes.
///
/// # Safety
/// As [`sums_with`].
#[inline(always)]
pub(crate) unsafe fn abs_sum_with<V: Quad>(c: &[f64], x: &[f64], n: usize) -> f64 {
    let m4 = n - n % 4;
    // SAFETY: as in `sums_with`.
    let mut acc = unsafe { V::splat(0.0) };
    for k in (0..m4).step_by(4) {
        acc = unsafe { acc.add(V::load(c, k).mul(V::load(x, k).abs())) };
    }
    let mut l = unsafe { acc.lanes() };
    for k in m4..n {
        l[k % 4] += c[k] * x[k].abs();
    }
    combine(l)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn sums_avx<const S: usize>(terms: [(&[f64], &[f64]); S], n: usize) -> [f64; S] {
    // SAFETY: AVX present (the caller's test); the caller's bounds.
    unsafe { sums_with::<Avx, S>(terms, n) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn abs_sum_avx(c: &[f64], x: &[f64], n: usize) -> f64 {
    // SAFETY: as `sums_avx`.
    unsafe { abs_sum_with::<Avx>(c, x, n) }
}

/// `[a_s . b_s]` over the first `b_s.len()` entries (each `a_s` at least as long, every
/// `b_s` of the same length), in the form the CPU has (the same bits in every form).
#[inline]
pub fn sums<const S: usize>(terms: [(&[f64], &[f64]); S]) -> [f64; S] {
    let n = if S == 0 { 0 } else { terms[0].1.len() };
    let mut t = terms;
    for (a, b) in t.iter_mut() {
        (*a, *b) = (&a[..n], &b[..n]);
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX present; every slice holds `n` entries.
        return unsafe { sums_avx(t, n) };
    }
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86_64; every slice holds `n` entries.
    return unsafe { sums_with::<Sse2, S>(t, n) };
    #[cfg(not(target_arch = "x86_64"))]
    // SAFETY: the scalar form; every slice holds `n` entries.
    return unsafe { sums_with::<Scalar, S>(t, n) };
}

/// `[rows[r] . x]` for four rows (each at least `x.len()` long).
#[inline]
pub fn dots4(rows: [&[f64]; 4], x: &[f64]) -> [f64; 4] {
    sums([(rows[0], x), (rows[1], x), (rows[2], x), (rows[3], x)])
}

/// `r . x` (`r` at least `x.len()` long).
#[inline]
pub fn dot(r: &[f64], x: &[f64]) -> f64 {
    sums([(r, x)])[0]
}

/// `[r . y, r . yd, r . ydd]` in one pass over `r`.
#[inline]
pub fn dot3(r: &[f64], y: &[f64], yd: &[f64], ydd: &[f64]) -> [f64; 3] {
    let n = y.len();
    sums([(r, y), (r, &yd[..n]), (r, &ydd[..n])])
}

/// `sum_k c[k] |x[k]|` (`c` at least `x.len()` long).
#[inline]
pub fn abs_weighted_sum(c: &[f64], x: &[f64]) -> f64 {
    let n = x.len();
    let c = &c[..n];
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX present; both slices hold `n` entries.
        return unsafe { abs_sum_avx(c, x, n) };
    }
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86_64; both slices hold `n` entries.
    return unsafe { abs_sum_with::<Sse2>(c, x, n) };
    #[cfg(not(target_arch = "x86_64"))]
    // SAFETY: as above.
    return unsafe { abs_sum_with::<Scalar>(c, x, n) };
}

/// Two entries `k, k + 1` in an SSE2 register (the element-wise kernels).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn load(s: &[f64], k: usize) -> __m128d {
    debug_assert!(k + 2 <= s.len());
    // SAFETY: callers pass `k + 2 <= s.len()` (the loops below run over pairs below `n`).
    unsafe { _mm_loadu_pd(s.as_ptr().add(k)) }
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

/// The modal vectors of [`correct_predict`]: `(d_inv, alpha, beta)`, the state `(q, qd, qdd)`
/// and the predictors `(qp, vp, x0)`.
pub(crate) type Coefficients<'a> = (&'a [f64], &'a [f64], &'a [f64]);
pub(crate) type Vectors<'a> = (&'a mut [f64], &'a mut [f64], &'a mut [f64]);

/// One pass over the modes of a diagonal system closing a step and opening the next, for `W`
/// wheels on four rows each:
///
/// - the feedback `fb = sum_w sum_r c[w][r] rows[w][r]` (wheel by wheel, as
///   [`add_combination4`] into a zeroed `fb`), `a = x0 - d_inv fb`, the correctors
///   `q = qp + kb a`, `qd = vp + kg a`, `qdd = a`;
/// - the next step's predictors and free accelerations into `qp, vp, x0`, as
///   [`newmark_predict`] forms them from the new `q, qd, qdd`;
/// - returned: `rows[w][r] . x0` with the new `x0`, as [`dots4`] sums them (four lanes), and
///   `qdd . qdd` (the new accelerations' sum of squares, the carrier's divergence test) as
///   [`sums`] forms it.
///
/// Every entry is the same operations in the same order as those separate passes (so the
/// same bits). The entries run three times, four at a time (feedback and `a`; correctors and
/// predictors; the row dots), so each loop's constants and base pointers stay in registers;
/// the `n mod 4` last entries go through the same operations one by one (out of line: the
/// main job's 40 modes have none, and inline they cost register spills on every call).
// Always inlined: out of line, its argument marshalling cost ~0.17 k instructions a step.
#[inline(always)]
pub fn correct_predict<const W: usize>(
    rows: [[&[f64]; 4]; W],
    c: [[f64; 4]; W],
    k: StepCoefficients,
    coef: Coefficients,
    state: Vectors,
    pred: Vectors,
) -> ([[f64; 4]; W], f64) {
    let n = state.0.len();
    let (q, qd, qdd) = (state.0, &mut state.1[..n], &mut state.2[..n]);
    let (qp, vp, x0) = (&mut pred.0[..n], &mut pred.1[..n], &mut pred.2[..n]);
    let (di, al, be) = (&coef.0[..n], &coef.1[..n], &coef.2[..n]);
    // Plain loops, not `[T; N]::map` (which stayed out of line: 0.44 k instructions a step).
    let mut rows = rows;
    for rw in rows.iter_mut() {
        for s in rw.iter_mut() {
            *s = &s[..n];
        }
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present (checked); every slice holds `n` entries.
        return unsafe { correct_predict_avx(&rows, &c, k, (di, al, be), (q, qd, qdd), (qp, vp, x0)) };
    }
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86_64; every slice holds `n` entries.
    return unsafe { correct_predict_with::<Sse2, W>(&rows, &c, k, (di, al, be), (q, qd, qdd), (qp, vp, x0)) };
    #[cfg(not(target_arch = "x86_64"))]
    // SAFETY: the scalar form; every slice holds `n` entries.
    return unsafe { correct_predict_with::<Scalar, W>(&rows, &c, k, (di, al, be), (q, qd, qdd), (qp, vp, x0)) };
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
unsafe fn correct_predict_avx<const W: usize>(
    rows: &[[&[f64]; 4]; W],
    c: &[[f64; 4]; W],
    k: StepCoefficients,
    coef: Coefficients,
    state: Vectors,
    pred: Vectors,
) -> ([[f64; 4]; W], f64) {
    // SAFETY: AVX present (the caller's test); the caller's bounds.
    unsafe { correct_predict_with::<Avx, W>(rows, c, k, coef, state, pred) }
}

/// The body of [`correct_predict`] in the register form `V` (slices: the vectors of
/// [`correct_predict_raw`]).
///
/// # Safety
/// Every slice holds at least `state.0.len()` entries; `V` as [`Quad`].
#[inline(always)]
pub(crate) unsafe fn correct_predict_with<V: Quad, const W: usize>(
    rows: &[[&[f64]; 4]; W],
    c: &[[f64; 4]; W],
    k: StepCoefficients,
    (di, al, be): Coefficients,
    (q, qd, qdd): Vectors,
    (qp, vp, x0): Vectors,
) -> ([[f64; 4]; W], f64) {
    let n = q.len();
    let mut rp = [[std::ptr::null(); 4]; W];
    for (p, r) in rp.iter_mut().zip(rows) {
        for (p, r) in p.iter_mut().zip(r) {
            *p = r.as_ptr();
        }
    }
    let coef = [di.as_ptr(), al.as_ptr(), be.as_ptr()];
    let state = [q.as_mut_ptr(), qd.as_mut_ptr(), qdd.as_mut_ptr(), qp.as_mut_ptr(), vp.as_mut_ptr(), x0.as_mut_ptr()];
    // SAFETY: the caller's bounds (every slice `n` long, the six written ones distinct).
    unsafe { correct_predict_raw::<V, W>(rp, *c, k, coef, state, n) }
}

/// [`correct_predict`] on raw pointers: `rows[w][r]`, `coef = [d_inv, alpha, beta]` and
/// `state = [q, qd, qdd, qp, vp, x0]` each `n` entries (the six written vectors apart from
/// each other and from the read ones). The spectral carrier keeps its six state vectors in
/// one buffer and calls this inlined (nothing marshalled, no length checked a step).
///
/// # Safety
/// Those bounds; `V` as [`Quad`].
#[inline(always)]
pub(crate) unsafe fn correct_predict_raw<V: Quad, const W: usize>(
    rows: [[*const f64; 4]; W],
    c: [[f64; 4]; W],
    k: StepCoefficients,
    coef: [*const f64; 3],
    state: [*mut f64; 6],
    n: usize,
) -> ([[f64; 4]; W], f64) {
    let m4 = n - n % 4;
    let [di, al, be] = coef;
    let [q, qd, qdd, qp, vp, x0] = state;
    // SAFETY (whole body): loads and stores at `i + 4 <= m4 <= n`; the caller's `V`.
    unsafe {
        let mut cv = [[V::splat(0.0); 4]; W];
        for (v, c) in cv.iter_mut().zip(&c) {
            for (v, &c) in v.iter_mut().zip(c) {
                *v = V::splat(c);
            }
        }
        for i in (0..m4).step_by(4) {
            let mut fb = V::splat(0.0);
            for w in 0..W {
                let (r, cw) = (&rows[w], &cv[w]);
                let s01 = cw[0].mul(V::load_at(r[0].add(i))).add(cw[1].mul(V::load_at(r[1].add(i))));
                let s = s01.add(cw[2].mul(V::load_at(r[2].add(i)))).add(cw[3].mul(V::load_at(r[3].add(i))));
                fb = fb.add(s);
            }
            V::load_at(x0.add(i)).sub(V::load_at(di.add(i)).mul(fb)).store_at(qdd.add(i));
        }
        let (kbv, kgv, dtv, cqv, cvv) = (V::splat(k.kb), V::splat(k.kg), V::splat(k.dt), V::splat(k.cq), V::splat(k.cv));
        let mut sq = V::splat(0.0);
        for i in (0..m4).step_by(4) {
            let a = V::load_at(qdd.add(i));
            sq = sq.add(a.mul(a));
            let yn = V::load_at(qp.add(i)).add(kbv.mul(a));
            let vn = V::load_at(vp.add(i)).add(kgv.mul(a));
            let p = yn.add(dtv.mul(vn)).add(cqv.mul(a));
            let wv = vn.add(cvv.mul(a));
            let x = V::load_at(al.add(i)).mul(p).add(V::load_at(be.add(i)).mul(wv));
            yn.store_at(q.add(i));
            vn.store_at(qd.add(i));
            p.store_at(qp.add(i));
            wv.store_at(vp.add(i));
            x.store_at(x0.add(i));
        }
        let mut acc = [[V::splat(0.0); 4]; W];
        for i in (0..m4).step_by(4) {
            let x = V::load_at(x0.add(i));
            for w in 0..W {
                for r in 0..4 {
                    acc[w][r] = acc[w][r].add(V::load_at(rows[w][r].add(i)).mul(x));
                }
            }
        }
        let mut l = [[[0.0f64; 4]; 4]; W];
        for (l, a) in l.iter_mut().zip(&acc) {
            for (l, a) in l.iter_mut().zip(a) {
                *l = a.lanes();
            }
        }
        if m4 < n {
            // (The lanes go by value: passed by reference they were kept in memory on every call.)
            let rs = rows.map(|r| r.map(|p| std::slice::from_raw_parts(p, n)));
            let cf = (std::slice::from_raw_parts(di, n), std::slice::from_raw_parts(al, n), std::slice::from_raw_parts(be, n));
            let st = state.map(|p| std::slice::from_raw_parts_mut(p, n));
            let [q, qd, qdd, qp, vp, x0] = st;
            return correct_predict_tail(&rs, &c, k, cf, (q, qd, qdd), (qp, vp, x0), m4, l, sq.lanes());
        }
        let mut out = [[0.0; 4]; W];
        for (o, l) in out.iter_mut().zip(&l) {
            for (o, &l) in o.iter_mut().zip(l) {
                *o = combine(l);
            }
        }
        (out, combine(sq.lanes()))
    }
}

/// The entries `from..n` of [`correct_predict_with`] one by one (the same operations), each
/// row product into the entry's lane of `l`, each `a^2` into its lane of `sq`; then the
/// lanes combined (the pass's result).
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn correct_predict_tail<const W: usize>(
    rows: &[[&[f64]; 4]; W],
    c: &[[f64; 4]; W],
    k: StepCoefficients,
    (di, al, be): Coefficients,
    (q, qd, qdd): Vectors,
    (qp, vp, x0): Vectors,
    from: usize,
    mut l: [[[f64; 4]; 4]; W],
    mut sq: [f64; 4],
) -> ([[f64; 4]; W], f64) {
    for i in from..q.len() {
        let mut fb = 0.0;
        for w in 0..W {
            let (r, cw) = (&rows[w], &c[w]);
            fb += cw[0] * r[0][i] + cw[1] * r[1][i] + cw[2] * r[2][i] + cw[3] * r[3][i];
        }
        let a = x0[i] - di[i] * fb;
        (qdd[i], q[i], qd[i]) = (a, qp[i] + k.kb * a, vp[i] + k.kg * a);
        sq[i % 4] += a * a;
        qp[i] = q[i] + k.dt * qd[i] + k.cq * a;
        vp[i] = qd[i] + k.cv * a;
        x0[i] = al[i] * qp[i] + be[i] * vp[i];
        for w in 0..W {
            for r in 0..4 {
                l[w][r][i % 4] += rows[w][r][i] * x0[i];
            }
        }
    }
    let mut out = [[0.0; 4]; W];
    for (o, l) in out.iter_mut().zip(&l) {
        for (o, &l) in o.iter_mut().zip(l) {
            *o = combine(l);
        }
    }
    (out, combine(sq))
}

#[cfg(test)]
#[path = "lanes_tests.rs"]
mod tests;
