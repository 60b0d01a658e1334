//! The roots of a two-layer rail's characteristic quartic, followed from one wavenumber to
//! the next ([`RootTracker`]): the wavenumber integral of `kelvin_rail.rs` needs the poles at
//! thousands of nodes a distance, and a 4x4 companion eigenvalue problem at every node was
//! two thirds of the two-layer provider's preparation (profiled: README_BENCH.md).
//!
//! Method. Along a band the nodes are close in wavenumber, so the poles are too: the two
//! roots in the upper half plane at the previous node start Newton's iteration on
//! `D(s) = d4 s^4 + ... + d0` at the next one, run until a step is below `1e-14 |s|`, then
//! one step more (the polishing the eigenvalue path does: the two converge to the same
//! floating-point root within a few units in the last place).
//!
//! Decisions:
//! - **Accepted only when provably all the roots**: both converged, both strictly in the
//!   upper half plane (`Im s > 1e-9 |s|`, the complex-pair test of the eigenvalue path),
//!   distinct (`|s1 - s2| > 1e-6 max |s|`: not one root found twice), and the quartic rebuilt
//!   from `s1, s1*, s2, s2*` matches `D`'s coefficients to `1e-8` of each coefficient's
//!   terms (Vieta). Otherwise (real or near-double roots, a start that ran to the wrong
//!   root) the caller takes the eigenvalue path, and its result seeds the next node.
//! - A real coefficient quartic's complex roots come in conjugate pairs, so two tracked roots
//!   are the four poles; a wavenumber with real (overdamped) poles always takes the
//!   eigenvalue path.

use nalgebra::Complex;

type C64 = Complex<f64>;

/// Newton iterations before giving up on a start.
const MAX_ITER: usize = 30;

/// The upper-half-plane roots of the previous wavenumber, if they were a complex pair each.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RootTracker {
    prev: Option<[C64; 2]>,
}

/// `D(s)` and `D'(s)` of the quartic with coefficients `d[0] .. d[4]` (ascending).
#[inline]
fn eval(d: &[f64; 5], s: C64) -> (C64, C64) {
    let p = (((s * d[4] + d[3]) * s + d[2]) * s + d[1]) * s + d[0];
    let dp = ((s * (4.0 * d[4]) + 3.0 * d[3]) * s + 2.0 * d[2]) * s + d[1];
    (p, dp)
}

/// Newton's iteration from `s` to a root of `d` (module doc), or `None`.
fn newton(d: &[f64; 5], mut s: C64) -> Option<C64> {
    for _ in 0..MAX_ITER {
        let (p, dp) = eval(d, s);
        if dp.norm_sqr() == 0.0 {
            return None;
        }
        let step = p / dp;
        s -= step;
        if !(s.re.is_finite() && s.im.is_finite()) {
            return None;
        }
        // (Squared norms: `norm` is a `hypot` call, a quarter of the time here.)
        if step.norm_sqr() <= 1e-28 * s.norm_sqr() {
            let (p, dp) = eval(d, s);
            if dp.norm_sqr() > 0.0 {
                s -= p / dp;
            }
            return Some(s);
        }
    }
    None
}

/// Whether the quartic with roots `s1, s1*, s2, s2*` is `d` (monic), to `1e-8` of each
/// coefficient's terms.
fn vieta_matches(d: &[f64; 5], s1: C64, s2: C64) -> bool {
    let (a1, b1, a2, b2) = (s1.re, s1.norm_sqr(), s2.re, s2.norm_sqr());
    // (s^2 - 2 a1 s + b1)(s^2 - 2 a2 s + b2), ascending, with the size of each one's terms.
    let rebuilt = [
        (b1 * b2, b1 * b2),
        (-2.0 * (a1 * b2 + a2 * b1), 2.0 * (a1.abs() * b2 + a2.abs() * b1)),
        (b1 + b2 + 4.0 * a1 * a2, b1 + b2 + 4.0 * (a1 * a2).abs()),
        (-2.0 * (a1 + a2), 2.0 * (a1.abs() + a2.abs())),
    ];
    rebuilt.iter().enumerate().all(|(i, &(c, size))| {
        let e = d[i] / d[4];
        (c - e).abs() <= 1e-8 * (size + e.abs())
    })
}

impl RootTracker {
    /// A tracker with no previous wavenumber (the first node takes the eigenvalue path).
    pub(crate) fn new() -> Self {
        RootTracker { prev: None }
    }

    /// The two upper-half-plane roots of `d` from the previous node's, if accepted (module
    /// doc); the previous roots are then these.
    pub(crate) fn follow(&mut self, d: &[f64; 5]) -> Option<[C64; 2]> {
        let [g1, g2] = self.prev?;
        let found = (|| {
            let (s1, s2) = (newton(d, g1)?, newton(d, g2)?);
            let scale2 = s1.norm_sqr().max(s2.norm_sqr());
            let upper = |s: C64| s.im > 0.0 && s.im * s.im > 1e-18 * s.norm_sqr();
            (upper(s1) && upper(s2) && (s1 - s2).norm_sqr() > 1e-12 * scale2 && vieta_matches(d, s1, s2)).then_some([s1, s2])
        })();
        self.prev = found;
        found
    }

    /// Seed the next node with the roots the eigenvalue path found: the upper-half-plane
    /// roots if there are exactly two, each a complex pair's (else no seed).
    pub(crate) fn seed(&mut self, upper: &[C64]) {
        self.prev = match upper {
            [a, b] if a.im > 1e-9 * a.norm() && b.im > 1e-9 * b.norm() => Some([*a, *b]),
            _ => None,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_roots_and_refuses_a_wrong_start() {
        // (s^2 + 2 s + 5)(s^2 + 0.4 s + 100.04): roots -1 +- 2i, -0.2 +- 10i.
        let q1 = [5.0, 2.0, 1.0];
        let q2 = [100.04, 0.4, 1.0];
        let d = [q1[0] * q2[0], q1[0] * q2[1] + q1[1] * q2[0], q1[0] + q1[1] * q2[1] + q2[0], q1[1] + q2[1], 1.0];
        let mut t = RootTracker::new();
        t.seed(&[C64::new(-1.1, 2.1), C64::new(-0.19, 9.8)]);
        let [s1, s2] = t.follow(&d).expect("close starts converge");
        assert!((s1 - C64::new(-1.0, 2.0)).norm() < 1e-14 && (s2 - C64::new(-0.2, 10.0)).norm() < 1e-13, "{s1} {s2}");
        // Both starts near one root: found twice, refused.
        t.seed(&[C64::new(-1.1, 2.1), C64::new(-0.9, 1.9)]);
        assert!(t.follow(&d).is_none());
        // A lower-half-plane start: refused.
        t.seed(&[C64::new(-1.1, -2.1), C64::new(-0.19, 9.8)]);
        assert!(t.follow(&d).is_none());
        // Real roots (s + 1)(s + 2)(s^2 + s + 1): no two complex pairs, no seed.
        t.seed(&[C64::new(-1.0, 0.0), C64::new(-0.5, 0.866)]);
        assert!(t.follow(&[2.0, 5.0, 6.0, 4.0, 1.0]).is_none());
    }
}
