//! The register forms of the four lanes (`linalg/lanes.rs`'s module doc): the [`Quad`]
//! operations in the scalar lanes, in SSE2 (two registers of two lanes) and in AVX (one
//! register of four), each lane by lane, so the three give the same bits.

#[cfg(target_arch = "x86_64")]
use super::closing_pass_avx;
use super::{closing_pass_body, StepCoefficients};

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{
    __m128d, __m256d, _mm256_add_pd, _mm256_and_pd, _mm256_castsi256_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_permute2f128_pd, _mm256_set1_epi64x,
    _mm256_set1_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd, _mm_add_pd, _mm_and_pd, _mm_castsi128_pd, _mm_loadu_pd,
    _mm_mul_pd, _mm_set1_epi64x, _mm_set1_pd, _mm_storeu_pd, _mm_sub_pd, _mm_unpackhi_pd, _mm_unpacklo_pd,
};

/// Four consecutive entries `4b..4b + 4` in one register form: the four lanes of the module
/// doc. Every operation is lane by lane (no lane meets another before [`combine`]).
///
/// # Safety
/// `load` needs `k + 4 <= s.len()`; the methods of [`Avx`] need a CPU with AVX.
pub(crate) trait Quad: Copy {
    unsafe fn load(s: &[f64], k: usize) -> Self;
    /// `load` and `store` at a pointer to four readable (writable) f64.
    unsafe fn load_at(p: *const f64) -> Self;
    unsafe fn store_at(self, p: *mut f64);
    unsafe fn splat(x: f64) -> Self;
    unsafe fn add(self, o: Self) -> Self;
    unsafe fn sub(self, o: Self) -> Self;
    unsafe fn mul(self, o: Self) -> Self;
    /// `|x|` lane by lane (the sign bit cleared: exact).
    unsafe fn abs(self) -> Self;
    unsafe fn lanes(self) -> [f64; 4];
    /// The 4 x 4 transpose: lane `r` of result `k` is lane `k` of `m[r]` (moves only, exact).
    unsafe fn transpose(m: [Self; 4]) -> [Self; 4];
    /// [`correct_predict_buffer`] in this form: inlined (the default), or out of line where
    /// the caller's own registers would crowd the pass's loops ([`Avx`]).
    #[inline(always)]
    unsafe fn closing_pass<const W: usize>(
        rows: &[[*const f64; 4]; W],
        c: &[[f64; 4]; W],
        k: &StepCoefficients,
        coef: &[*const f64; 3],
        base: *mut f64,
        n: usize,
    ) -> ([[f64; 4]; W], f64) {
        // SAFETY: the caller's (`correct_predict_buffer`).
        unsafe { closing_pass_body::<Self, W>(rows, c, k, coef, base, n) }
    }
}

/// The scalar lanes (targets without SSE2 or AVX code here; the reference of the tests).
// (Built on x86_64 only by the tests, the reference the SSE2 and AVX forms are checked against.)
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[derive(Clone, Copy)]
pub(crate) struct Scalar([f64; 4]);

impl Quad for Scalar {
    #[inline(always)]
    unsafe fn load(s: &[f64], k: usize) -> Self {
        Scalar([s[k], s[k + 1], s[k + 2], s[k + 3]])
    }
    #[inline(always)]
    unsafe fn load_at(p: *const f64) -> Self {
        // SAFETY: four readable f64 at `p` (the trait's contract).
        unsafe { Scalar([*p, *p.add(1), *p.add(2), *p.add(3)]) }
    }
    #[inline(always)]
    unsafe fn store_at(self, p: *mut f64) {
        // SAFETY: four writable f64 at `p`.
        unsafe { std::ptr::copy_nonoverlapping(self.0.as_ptr(), p, 4) }
    }
    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        Scalar([x; 4])
    }
    #[inline(always)]
    unsafe fn add(self, o: Self) -> Self {
        Scalar([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2], self.0[3] + o.0[3]])
    }
    #[inline(always)]
    unsafe fn sub(self, o: Self) -> Self {
        Scalar([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2], self.0[3] - o.0[3]])
    }
    #[inline(always)]
    unsafe fn mul(self, o: Self) -> Self {
        Scalar([self.0[0] * o.0[0], self.0[1] * o.0[1], self.0[2] * o.0[2], self.0[3] * o.0[3]])
    }
    #[inline(always)]
    unsafe fn abs(self) -> Self {
        Scalar(self.0.map(f64::abs))
    }
    #[inline(always)]
    unsafe fn lanes(self) -> [f64; 4] {
        self.0
    }
    #[inline(always)]
    unsafe fn transpose(m: [Self; 4]) -> [Self; 4] {
        std::array::from_fn(|k| Scalar(std::array::from_fn(|r| m[r].0[k])))
    }
}

/// Two SSE2 registers: lanes 0, 1 and lanes 2, 3 (SSE2 is part of x86_64).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Sse2(__m128d, __m128d);

#[cfg(target_arch = "x86_64")]
impl Quad for Sse2 {
    #[inline(always)]
    unsafe fn load(s: &[f64], k: usize) -> Self {
        debug_assert!(k + 4 <= s.len());
        // SAFETY: `k + 4 <= s.len()` (the trait's contract).
        unsafe { Sse2(_mm_loadu_pd(s.as_ptr().add(k)), _mm_loadu_pd(s.as_ptr().add(k + 2))) }
    }
    #[inline(always)]
    unsafe fn load_at(p: *const f64) -> Self {
        // SAFETY: four readable f64 at `p` (the trait's contract).
        unsafe { Sse2(_mm_loadu_pd(p), _mm_loadu_pd(p.add(2))) }
    }
    #[inline(always)]
    unsafe fn store_at(self, p: *mut f64) {
        // SAFETY: four writable f64 at `p`.
        unsafe {
            _mm_storeu_pd(p, self.0);
            _mm_storeu_pd(p.add(2), self.1);
        }
    }
    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        let v = _mm_set1_pd(x);
        Sse2(v, v)
    }
    #[inline(always)]
    unsafe fn add(self, o: Self) -> Self {
        Sse2(_mm_add_pd(self.0, o.0), _mm_add_pd(self.1, o.1))
    }
    #[inline(always)]
    unsafe fn sub(self, o: Self) -> Self {
        Sse2(_mm_sub_pd(self.0, o.0), _mm_sub_pd(self.1, o.1))
    }
    #[inline(always)]
    unsafe fn mul(self, o: Self) -> Self {
        Sse2(_mm_mul_pd(self.0, o.0), _mm_mul_pd(self.1, o.1))
    }
    #[inline(always)]
    unsafe fn abs(self) -> Self {
        let mask = _mm_castsi128_pd(_mm_set1_epi64x(i64::MAX));
        Sse2(_mm_and_pd(self.0, mask), _mm_and_pd(self.1, mask))
    }
    #[inline(always)]
    unsafe fn lanes(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: `out` holds four f64.
        unsafe {
            _mm_storeu_pd(out.as_mut_ptr(), self.0);
            _mm_storeu_pd(out.as_mut_ptr().add(2), self.1);
        }
        out
    }
    #[inline(always)]
    unsafe fn transpose(m: [Self; 4]) -> [Self; 4] {
        let [a, b, c, d] = m;
        // SAFETY: SSE2 is part of x86_64.
        unsafe {
            [
                Sse2(_mm_unpacklo_pd(a.0, b.0), _mm_unpacklo_pd(c.0, d.0)),
                Sse2(_mm_unpackhi_pd(a.0, b.0), _mm_unpackhi_pd(c.0, d.0)),
                Sse2(_mm_unpacklo_pd(a.1, b.1), _mm_unpacklo_pd(c.1, d.1)),
                Sse2(_mm_unpackhi_pd(a.1, b.1), _mm_unpackhi_pd(c.1, d.1)),
            ]
        }
    }
}

/// One AVX register of four lanes (only where the CPU has AVX: run-time test at each entry).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Avx(__m256d);

#[cfg(target_arch = "x86_64")]
impl Quad for Avx {
    #[inline(always)]
    unsafe fn load(s: &[f64], k: usize) -> Self {
        debug_assert!(k + 4 <= s.len());
        // SAFETY: `k + 4 <= s.len()` and AVX present (the trait's contract).
        unsafe { Avx(_mm256_loadu_pd(s.as_ptr().add(k))) }
    }
    #[inline(always)]
    unsafe fn load_at(p: *const f64) -> Self {
        // SAFETY: four readable f64 at `p`; AVX present.
        unsafe { Avx(_mm256_loadu_pd(p)) }
    }
    #[inline(always)]
    unsafe fn store_at(self, p: *mut f64) {
        // SAFETY: four writable f64 at `p`; AVX present.
        unsafe { _mm256_storeu_pd(p, self.0) }
    }
    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        // SAFETY (these five): AVX present (the trait's contract).
        unsafe { Avx(_mm256_set1_pd(x)) }
    }
    #[inline(always)]
    unsafe fn add(self, o: Self) -> Self {
        unsafe { Avx(_mm256_add_pd(self.0, o.0)) }
    }
    #[inline(always)]
    unsafe fn sub(self, o: Self) -> Self {
        unsafe { Avx(_mm256_sub_pd(self.0, o.0)) }
    }
    #[inline(always)]
    unsafe fn mul(self, o: Self) -> Self {
        unsafe { Avx(_mm256_mul_pd(self.0, o.0)) }
    }
    #[inline(always)]
    unsafe fn abs(self) -> Self {
        unsafe { Avx(_mm256_and_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX)))) }
    }
    #[inline(always)]
    unsafe fn lanes(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: `out` holds four f64; AVX present.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
    #[inline(always)]
    unsafe fn transpose(m: [Self; 4]) -> [Self; 4] {
        let [a, b, c, d] = m.map(|v| v.0);
        // SAFETY: AVX present.
        unsafe {
            // [a0 b0 a2 b2], [a1 b1 a3 b3], [c0 d0 c2 d2], [c1 d1 c3 d3]
            let (t0, t1) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
            let (t2, t3) = (_mm256_unpacklo_pd(c, d), _mm256_unpackhi_pd(c, d));
            [
                Avx(_mm256_permute2f128_pd::<0x20>(t0, t2)),
                Avx(_mm256_permute2f128_pd::<0x20>(t1, t3)),
                Avx(_mm256_permute2f128_pd::<0x31>(t0, t2)),
                Avx(_mm256_permute2f128_pd::<0x31>(t1, t3)),
            ]
        }
    }
    #[inline(always)]
    unsafe fn closing_pass<const W: usize>(
        rows: &[[*const f64; 4]; W],
        c: &[[f64; 4]; W],
        k: &StepCoefficients,
        coef: &[*const f64; 3],
        base: *mut f64,
        n: usize,
    ) -> ([[f64; 4]; W], f64) {
        // SAFETY: the caller's; AVX present.
        unsafe { closing_pass_avx::<W>(rows, c, k, coef, base, n) }
    }
}
