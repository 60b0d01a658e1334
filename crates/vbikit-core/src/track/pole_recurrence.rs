//! The time samples of a wavenumber rail's dynamic terms (`kelvin_rail.rs`): the sums over
//! the terms of `Re(c_s e^{p t_k})` (step) and `Re(c_r e^{p t_k})` (ramp), advanced one step
//! at a time by one complex multiplication a term ([`Recurrence`]). This is most of the
//! preparation of a rail provider (tens of thousands of terms for hundreds of steps a
//! distance), so its layout is chosen for the processor:
//!
//! - **Blocks of eight terms** (`Block`: the six real arrays of eight terms side by side),
//!   so the loop over a block's lanes is a fixed-size one the compiler turns into vector
//!   operations; the terms past the last whole block are advanced one by one.
//! - Eight partial sums (one per lane), added at the end in lane order, then the remaining
//!   terms in their order: the summation order is fixed by the terms' order alone.
//! - **AVX2 where the processor has it** (checked at run time): the same loop compiled for
//!   the wider registers, with the same operations in the same order and no fused
//!   multiply-adds, so both give the same numbers to the bit.

use nalgebra::Complex;

type C64 = Complex<f64>;

const L: usize = 8;

/// Eight terms: the step and ramp terms `u = c_s e^{p t}`, `v = c_r e^{p t}` (real and
/// imaginary parts) and the one-step factor `e = e^{p dt}`.
#[derive(Debug, Clone, Copy, Default)]
struct Block {
    ur: [f64; L],
    ui: [f64; L],
    vr: [f64; L],
    vi: [f64; L],
    er: [f64; L],
    ei: [f64; L],
}

/// Terms `c e^{p t_k}` advanced one step at a time (module doc).
pub(super) struct Recurrence {
    blocks: Vec<Block>,
    /// The terms past the last whole block.
    tail: Vec<Block1>,
}

/// One term of the tail.
#[derive(Debug, Clone, Copy)]
struct Block1 {
    u: C64,
    v: C64,
    e: C64,
}

impl Recurrence {
    /// The terms `(c_s, c_r, p)`, starting at `t_1 = dt`.
    pub(super) fn new(terms: &[(C64, C64, C64)], dt: f64) -> Self {
        let start = |&(cs, cr, p): &(C64, C64, C64)| {
            let e = (p * dt).exp();
            Block1 { u: cs * e, v: cr * e, e }
        };
        let whole = terms.len() - terms.len() % L;
        let blocks = terms[..whole]
            .chunks_exact(L)
            .map(|c| {
                let mut b = Block::default();
                for (l, t) in c.iter().enumerate() {
                    let s = start(t);
                    (b.ur[l], b.ui[l], b.vr[l], b.vi[l], b.er[l], b.ei[l]) = (s.u.re, s.u.im, s.v.re, s.v.im, s.e.re, s.e.im);
                }
                b
            })
            .collect();
        Recurrence { blocks, tail: terms[whole..].iter().map(start).collect() }
    }

    /// The sums of the real parts at the current time, then one step on.
    pub(super) fn advance(&mut self) -> (f64, f64) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { self.advance_avx2() };
        }
        self.body()
    }

    /// [`Self::body`] in AVX2 intrinsics (the compiler's own vectorisation of it shuffles
    /// lanes): per lane the same multiplications, subtractions and additions in the same
    /// order, none fused.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn advance_avx2(&mut self) -> (f64, f64) {
        use std::arch::x86_64::{__m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd};
        // Four lanes of `acc += Re z; z *= e`.
        #[inline(always)]
        fn lanes(zr: &mut [f64], zi: &mut [f64], er: __m256d, ei: __m256d, acc: __m256d) -> __m256d {
            assert!(zr.len() >= 4 && zi.len() >= 4);
            // SAFETY: both slices hold at least four values (asserted); unaligned loads and stores.
            unsafe {
                let (r, i) = (_mm256_loadu_pd(zr.as_ptr()), _mm256_loadu_pd(zi.as_ptr()));
                let acc = _mm256_add_pd(acc, r);
                let x = _mm256_sub_pd(_mm256_mul_pd(r, er), _mm256_mul_pd(i, ei));
                let y = _mm256_add_pd(_mm256_mul_pd(r, ei), _mm256_mul_pd(i, er));
                _mm256_storeu_pd(zr.as_mut_ptr(), x);
                _mm256_storeu_pd(zi.as_mut_ptr(), y);
                acc
            }
        }
        let (mut s0, mut s1, mut r0, mut r1) = (_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd());
        for b in &mut self.blocks {
            // SAFETY: each array holds eight values: lanes 0..4 and 4..8.
            let (er0, er1, ei0, ei1) = unsafe {
                (_mm256_loadu_pd(b.er.as_ptr()), _mm256_loadu_pd(b.er.as_ptr().add(4)), _mm256_loadu_pd(b.ei.as_ptr()), _mm256_loadu_pd(b.ei.as_ptr().add(4)))
            };
            s0 = lanes(&mut b.ur[..4], &mut b.ui[..4], er0, ei0, s0);
            s1 = lanes(&mut b.ur[4..], &mut b.ui[4..], er1, ei1, s1);
            r0 = lanes(&mut b.vr[..4], &mut b.vi[..4], er0, ei0, r0);
            r1 = lanes(&mut b.vr[4..], &mut b.vi[4..], er1, ei1, r1);
        }
        let (mut ds, mut dr) = ([0.0; L], [0.0; L]);
        // SAFETY: each array holds eight values.
        unsafe {
            _mm256_storeu_pd(ds.as_mut_ptr(), s0);
            _mm256_storeu_pd(ds.as_mut_ptr().add(4), s1);
            _mm256_storeu_pd(dr.as_mut_ptr(), r0);
            _mm256_storeu_pd(dr.as_mut_ptr().add(4), r1);
        }
        self.finish(ds, dr)
    }

    fn body(&mut self) -> (f64, f64) {
        let (mut ds, mut dr) = ([0.0; L], [0.0; L]);
        for b in &mut self.blocks {
            for l in 0..L {
                ds[l] += b.ur[l];
                dr[l] += b.vr[l];
                let (x, y) = (b.ur[l] * b.er[l] - b.ui[l] * b.ei[l], b.ur[l] * b.ei[l] + b.ui[l] * b.er[l]);
                b.ur[l] = x;
                b.ui[l] = y;
                let (x, y) = (b.vr[l] * b.er[l] - b.vi[l] * b.ei[l], b.vr[l] * b.ei[l] + b.vi[l] * b.er[l]);
                b.vr[l] = x;
                b.vi[l] = y;
            }
        }
        self.finish(ds, dr)
    }

    /// The lanes' partial sums added in lane order, then the tail advanced and added.
    #[inline(always)]
    fn finish(&mut self, ds: [f64; L], dr: [f64; L]) -> (f64, f64) {
        let (mut s, mut r) = (ds.iter().sum::<f64>(), dr.iter().sum::<f64>());
        for t in &mut self.tail {
            s += t.u.re;
            r += t.v.re;
            t.u = C64::new(t.u.re * t.e.re - t.u.im * t.e.im, t.u.re * t.e.im + t.u.im * t.e.re);
            t.v = C64::new(t.v.re * t.e.re - t.v.im * t.e.im, t.v.re * t.e.im + t.v.im * t.e.re);
        }
        (s, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked recurrence against each term's `c e^{p t_k}` evaluated directly.
    #[test]
    fn sums_every_term_at_every_step() {
        let dt = 1e-3;
        let terms: Vec<(C64, C64, C64)> =
            (0..21).map(|i| (C64::new(1.0 + i as f64, 0.5), C64::new(-0.3, 0.1 * i as f64), C64::new(-2.0 - i as f64, 40.0 * i as f64))).collect();
        let mut r = Recurrence::new(&terms, dt);
        for k in 1..200 {
            let t = k as f64 * dt;
            let (s, q) = r.advance();
            let s_ref: f64 = terms.iter().map(|&(c, _, p)| (c * (p * t).exp()).re).sum();
            let q_ref: f64 = terms.iter().map(|&(_, c, p)| (c * (p * t).exp()).re).sum();
            assert!((s - s_ref).abs() < 1e-12 * 300.0 && (q - q_ref).abs() < 1e-12 * 30.0, "k {k}: {s} vs {s_ref}, {q} vs {q_ref}");
        }
    }
}
