//! The column passes of [`super::Extremes::fold_rows`] in four AVX lanes (compiled for AVX;
//! the caller tests for it at run time): four neighbouring channels of a history's rows, or
//! four consecutive rows of a single contiguous channel.
//!
//! Decisions:
//! - Each lane does what the two-lane SSE2 pass does per channel: the sum of squares in row
//!   order (a multiply then an add, no FMA), `maxpd`/`minpd` (`x > max ? x : max`,
//!   `x < min ? x : min`: the first of equal values, signed zeros included) and the row where
//!   the lane's bound was first reached, kept by a blend. So every channel's numbers are the
//!   two-lane pass's bit for bit (tested against the per-step rule in `extremes.rs`).
//! - Fewer than four channels (the two wheels' contact forces): a masked load (the lanes past
//!   the channels read nothing and hold zeros, whose results are dropped); more than four and
//!   not a multiple of four: the last group of four overlaps the one before it and only its
//!   new channels are kept (the overlapping ones are recomputed from the updated state and
//!   dropped). No channel takes the scalar pass any more.
//! - One channel (an output position's history): its rows are contiguous, so lane `j` takes
//!   rows `4 i + j` for the bounds and their rows, and the sum of squares stays one scalar
//!   sum in row order (the four squares of a load added one after the other); the lanes'
//!   bounds are merged at the end (the largest value, the earliest row among equal ones: the
//!   first row holding the column's extreme, as a pass in row order finds it).

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{
    __m256d, _mm256_add_pd, _mm256_blendv_pd, _mm256_castpd256_pd128, _mm256_cmp_pd, _mm256_extractf128_pd, _mm256_loadu_pd, _mm256_maskload_pd, _mm256_max_pd,
    _mm256_min_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setr_epi64x, _mm256_setr_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm_cvtsd_f64, _mm_unpackhi_pd,
    _CMP_LT_OS,
};

/// Per lane: the sum of squares, the largest and the smallest value, and the rows (exact in
/// f64) where each was first reached.
#[derive(Debug, Clone, Copy)]
pub(super) struct Lanes {
    pub s: [f64; 4],
    pub top: [f64; 4],
    pub bottom: [f64; 4],
    pub at_top: [f64; 4],
    pub at_bottom: [f64; 4],
}

/// Channels `c0..c0 + 4` of the `k` rows of `n` channels in `rows` (`rows[r n + c]`), the sums
/// of squares from `s0`. `MASKED`: `c0 = 0` and `n < 4`, the lanes `n..4` read nothing (their
/// results are zeros' and meaningless).
///
/// # Safety
/// AVX is present.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
pub(super) unsafe fn channels4_avx<const MASKED: bool>(rows: &[f64], n: usize, c0: usize, k: usize, s0: [f64; 4]) -> Lanes {
    assert!(rows.len() >= k * n);
    if MASKED {
        assert!(c0 == 0 && n < 4);
    } else {
        assert!(c0 + 4 <= n);
    }
    let mut out = Lanes { s: [0.0; 4], top: [0.0; 4], bottom: [0.0; 4], at_top: [0.0; 4], at_bottom: [0.0; 4] };
    // SAFETY: AVX is present (the caller's); row `r < k` reads entries `r n + c0 .. r n + c0 + 4`
    // (MASKED: only the `n` enabled lanes, `r n .. r n + n`), below `k n <= rows.len()`
    // (asserted above); the stores write four f64 into each array of `out`.
    unsafe {
        let mask = {
            let on = |l: usize| if l < n { -1i64 } else { 0 };
            _mm256_setr_epi64x(on(0), on(1), on(2), on(3))
        };
        let mut sv = _mm256_loadu_pd(s0.as_ptr());
        let (mut tv, mut bv) = (_mm256_set1_pd(f64::NEG_INFINITY), _mm256_set1_pd(f64::INFINITY));
        let (mut it, mut ib, mut rv, one) = (_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_set1_pd(1.0));
        // (The row's address formed inside the loop: with no rows, none is formed.)
        let p = rows.as_ptr();
        for r in 0..k {
            let at = p.add(r * n + c0);
            let x = if MASKED { _mm256_maskload_pd(at, mask) } else { _mm256_loadu_pd(at) };
            step(x, &mut sv, &mut tv, &mut bv, &mut it, &mut ib, rv);
            rv = _mm256_add_pd(rv, one);
        }
        for (a, v) in [(&mut out.s, sv), (&mut out.top, tv), (&mut out.bottom, bv), (&mut out.at_top, it), (&mut out.at_bottom, ib)] {
            _mm256_storeu_pd(a.as_mut_ptr(), v);
        }
    }
    out
}

/// One row `x` into the lanes: the sums of squares, the bounds and the rows they were first
/// reached at (`rv`, this row's index).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
fn step(x: __m256d, sv: &mut __m256d, tv: &mut __m256d, bv: &mut __m256d, it: &mut __m256d, ib: &mut __m256d, rv: __m256d) {
    *sv = _mm256_add_pd(*sv, _mm256_mul_pd(x, x));
    bounds_step(x, tv, bv, it, ib, rv);
}

/// The bounds part of [`step`]: `maxpd`/`minpd` and the rows of the lanes that moved.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline]
fn bounds_step(x: __m256d, tv: &mut __m256d, bv: &mut __m256d, it: &mut __m256d, ib: &mut __m256d, rv: __m256d) {
    let up = _mm256_cmp_pd::<_CMP_LT_OS>(*tv, x);
    *tv = _mm256_max_pd(x, *tv);
    *it = _mm256_blendv_pd(*it, rv, up);
    let down = _mm256_cmp_pd::<_CMP_LT_OS>(x, *bv);
    *bv = _mm256_min_pd(x, *bv);
    *ib = _mm256_blendv_pd(*ib, rv, down);
}

/// One contiguous channel `x`: its sum of squares from `s0` in row order, and its largest and
/// smallest value with the first row holding each (`None` for no rows).
///
/// # Safety
/// AVX is present.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[allow(clippy::type_complexity)]
pub(super) unsafe fn column_avx(x: &[f64], s0: f64) -> (f64, Option<((f64, usize), (f64, usize))>) {
    let k = x.len();
    let k4 = k - k % 4;
    let mut s = s0;
    let mut lanes = Lanes { s: [0.0; 4], top: [f64::NEG_INFINITY; 4], bottom: [f64::INFINITY; 4], at_top: [0.0; 4], at_bottom: [0.0; 4] };
    if k4 > 0 {
        // SAFETY: AVX is present (the caller's); the load at `r < k4` reads `r .. r + 4 <= k4
        // <= x.len()`; the stores write four f64 into each array of `lanes`.
        unsafe {
            let (mut tv, mut bv) = (_mm256_set1_pd(f64::NEG_INFINITY), _mm256_set1_pd(f64::INFINITY));
            let mut rv = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
            let (mut it, mut ib, four) = (rv, rv, _mm256_set1_pd(4.0));
            let p = x.as_ptr();
            for r in (0..k4).step_by(4) {
                let v = _mm256_loadu_pd(p.add(r));
                let sq = _mm256_mul_pd(v, v);
                let (lo, hi) = (_mm256_castpd256_pd128(sq), _mm256_extractf128_pd::<1>(sq));
                // Row order: rows r, r + 1, r + 2, r + 3.
                s += _mm_cvtsd_f64(lo);
                s += _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
                s += _mm_cvtsd_f64(hi);
                s += _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi));
                bounds_step(v, &mut tv, &mut bv, &mut it, &mut ib, rv);
                rv = _mm256_add_pd(rv, four);
            }
            for (a, v) in [(&mut lanes.top, tv), (&mut lanes.bottom, bv), (&mut lanes.at_top, it), (&mut lanes.at_bottom, ib)] {
                _mm256_storeu_pd(a.as_mut_ptr(), v);
            }
        }
    }
    // The rows after the last four, as a fifth lane.
    let (mut top, mut bottom) = ((f64::NEG_INFINITY, k4), (f64::INFINITY, k4));
    for (r, &v) in x.iter().enumerate().skip(k4) {
        s += v * v;
        if v > top.0 {
            top = (v, r);
        }
        if v < bottom.0 {
            bottom = (v, r);
        }
    }
    if k == 0 {
        return (s, None);
    }
    if k4 > 0 {
        // Lane `l` holds rows `l, l + 4, ...`; its bound's first row is exact in f64. The
        // column's extreme is the lanes' and the tail's, its first row the earliest among
        // those holding it (equal values: `==`, so either zero of a signed pair, as the
        // row-order pass).
        let (tail_top, tail_bottom) = (top, bottom);
        (top, bottom) = ((lanes.top[0], lanes.at_top[0] as usize), (lanes.bottom[0], lanes.at_bottom[0] as usize));
        let cands = (1..4).map(|l| ((lanes.top[l], lanes.at_top[l] as usize), (lanes.bottom[l], lanes.at_bottom[l] as usize)));
        let tail = (k4 < k).then_some((tail_top, tail_bottom));
        for (t, b) in cands.chain(tail) {
            if t.0 > top.0 || (t.0 == top.0 && t.1 < top.1) {
                top = t;
            }
            if b.0 < bottom.0 || (b.0 == bottom.0 && b.1 < bottom.1) {
                bottom = b;
            }
        }
    }
    (s, Some((top, bottom)))
}
