//! The recurrence over a track that is periodic in the load position (a discretely supported
//! track, [`SourcePeriod`]): the phase family as virtual sources of Toeplitz kernels.
//!
//! The weight of lag `k` between a source `i` at `x_i(m)` (step `m = n - k`) and a receiver
//! `j` at `x_j(n)` depends on the distance `d = x_j(n) - x_i(m)` **and** on where the source
//! stands within a period. The provider is exact at `P` phases `phi_p = p D / P` and linear in
//! the source position between them, so
//!
//! ```text
//! w(x_i(m); d, k) = sum_p c_p(x_i(m)) w_p(d, k)
//! ```
//!
//! with `w_p` the weights of a source fixed at phase `p` and `c_p` the interpolation weights
//! of the source position between phases: the cubic Lagrange polynomial through the four
//! phases around it, on the periodic phase grid (fourth order in the phase spacing; four
//! non-zero). For pairs moving at one constant speed `w_p(d0 + v k dt, k)` is Toeplitz in
//! `k`; so each contact is `P` virtual sources carrying the forces `c_p(x_i(m)) R_i(m)`, each
//! with its own Toeplitz kernel, and the history engines (`convolution.rs`, direct or fast)
//! are used unchanged with `P` times the sources. The current matrix varies with the step:
//! `B_ji(n) = sum_p c_p(x_i(n)) w_p(d_ji, 0)`.
//!
//! Decisions:
//! - **Cubic, not linear, between phases.** The provider itself interpolates its family
//!   linearly; a load moving through piecewise-linear weights sees a response with a kink at
//!   every phase, and each kink rings the wheel on its contact spring (measured against the
//!   direct FE run, `tests/two_method_track.rs`: the contact force off by 3e-3 of the static
//!   load at 20 m/s with 4 phases a bay, falling only like the phase spacing). The cubic
//!   weights use the same exact phase samples.
//! - The phase kernels are tabulated by the translation-invariant machinery (`kernel.rs`,
//!   [`super::kernel::DistanceTable`]) on the provider shifted by `phi_p` ([`Shifted`]).
//! - The family is closed periodically: phase `P` is phase 0 of the next period (the
//!   provider's own member at the next sleeper differs from it by the finite model's end
//!   effects only).
//! - Before `t = 0` the contacts carried their initial forces at the run's speed (as on a
//!   continuous track): the prehistory is pushed into the history as `n_lags - 1` steps of
//!   virtual forces at their phases, so the track starts in its periodic steady state under
//!   the moving initial forces, and `u0` (the reference the vehicle's equilibrium is measured
//!   from) is the displacement of that state at `t = 0`. On a smooth rail the vehicle then
//!   sees the parametric excitation of the sleepers (from its start, a small start-up).

use rayon::prelude::*;

use super::convolution::Kernels;
use super::greens::{GreensFunction, SourcePeriod, SurfacePoint};
use super::kernel::{DistanceTable, Quadrature};
use crate::error::Result;

/// A provider with source and receiver shifted by `shift` [m] along the track, presented as
/// translation-invariant (its distance table is sampled with the source at `x = 0`).
pub struct Shifted<'a> {
    pub inner: &'a dyn GreensFunction,
    pub shift: f64,
}

impl GreensFunction for Shifted<'_> {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        let s = SurfacePoint { x: source.x + self.shift, y: source.y };
        let r = SurfacePoint { x: receiver.x + self.shift, y: receiver.y };
        self.inner.sample(s, r, dt, step, ramp)
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        let s = SurfacePoint { x: source.x + self.shift, y: source.y };
        let r = SurfacePoint { x: receiver.x + self.shift, y: receiver.y };
        self.inner.static_response(s, r)
    }
    fn translation_invariant(&self) -> bool {
        true
    }
}

/// The phase weights of a source at `x` [m]: `out[p]` for `p = 0 .. P`, the cubic Lagrange
/// weights of the four phases around `x` on the periodic phase grid (see the module doc).
#[inline]
pub fn phase_weights(sp: SourcePeriod, x: f64, out: &mut [f64]) {
    let pp = sp.phases;
    let u = x.rem_euclid(sp.period) / sp.period * pp as f64;
    let j = (u.floor() as usize).min(pp - 1);
    let t = (u - j as f64).clamp(0.0, 1.0);
    let (tm, t1, t2) = (t + 1.0, t - 1.0, t - 2.0);
    let c = [-t * t1 * t2 / 6.0, tm * t1 * t2 / 2.0, -tm * t * t2 / 2.0, tm * t * t1 / 6.0];
    out.fill(0.0);
    for (a, ca) in c.iter().enumerate() {
        out[(j + pp + a - 1) % pp] += ca;
    }
}

/// A line's contacts as the periodic recurrence needs them.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicLine {
    pub period: SourcePeriod,
    /// Initial position [m] and speed [m/s] of each of the line's contacts.
    pub x0: Vec<f64>,
    pub speed: Vec<f64>,
}

/// The kernels of a line over a periodic provider: receiver `p` (the line's contact order),
/// virtual source `q P + ph` (contact `q`, phase `ph`). `pairs[p * n + q]` is the distance
/// `x_p(0) - x_q(0)` of each pair and `ranges` the distances each pair covers in the kernel
/// horizon (as for a translation-invariant provider).
#[allow(clippy::too_many_arguments)]
pub fn kernels(
    rail: &dyn GreensFunction,
    sp: SourcePeriod,
    n: usize,
    d0: &[f64],
    speeds: &[f64],
    ranges: &[(f64, f64)],
    distance_step: f64,
    dt: f64,
    n_lags: usize,
    quadrature: Quadrature,
    field: &str,
) -> Result<Kernels> {
    let pp = sp.phases;
    let mut h = vec![None; n * n * pp];
    // The phases are independent: tabulated in parallel (a discretely supported track runs
    // its finite model once per phase, serially in time); the first failure in phase order.
    let tables: Vec<Result<DistanceTable>> = (0..pp)
        .into_par_iter()
        .map(|ph| {
            let shifted = Shifted { inner: rail, shift: ph as f64 * sp.period / pp as f64 };
            DistanceTable::new(&shifted, 0.0, 0.0, ranges, distance_step, dt, n_lags, quadrature, field)
        })
        .collect();
    for (ph, table) in tables.into_iter().enumerate() {
        let table = table?;
        for p in 0..n {
            for q in 0..n {
                let mut k = vec![0.0; n_lags];
                table.ray(d0[p * n + q], speeds[q], &mut k);
                h[p * (n * pp) + q * pp + ph] = Some(k);
            }
        }
    }
    Ok(Kernels { n_src: n * pp, n_rcv: n, n_lags, h })
}

/// A periodic line's per-step state in a run: the phase weights of its contacts.
pub struct PhaseState {
    pub line: PeriodicLine,
    /// `c[q P + ph]`: the phase weights of contact `q` at the current step.
    pub c: Vec<f64>,
    /// Virtual forces of the step, `c[q P + ph] R_q`.
    pub fv: Vec<f64>,
    /// Lag-0 weights `h_{p, qP+ph}[0]`, row `p`, column `qP + ph` (0 where the pair does not
    /// interact).
    h0: Vec<f64>,
}

impl PhaseState {
    pub fn new(line: PeriodicLine, k: &Kernels) -> Self {
        let m = line.x0.len() * line.period.phases;
        let h0 = (0..k.n_rcv).flat_map(|p| (0..k.n_src).map(move |s| k.get(p, s).map_or(0.0, |h| h[0]))).collect();
        PhaseState { line, c: vec![0.0; m], fv: vec![0.0; m], h0 }
    }

    /// Phase weights for the contacts at `xs` (the line's contact order).
    pub fn locate(&mut self, xs: impl Iterator<Item = f64>) {
        let pp = self.line.period.phases;
        for (q, x) in xs.enumerate() {
            phase_weights(self.line.period, x, &mut self.c[q * pp..(q + 1) * pp]);
        }
    }

    /// Phase weights at step `m` of the run (`m < 0`: the prehistory), from the contacts'
    /// initial positions and speeds.
    pub fn locate_step(&mut self, m: i64, dt: f64) {
        let (x0, v) = (self.line.x0.clone(), self.line.speed.clone());
        self.locate(x0.iter().zip(&v).map(|(x, v)| x + v * m as f64 * dt));
    }

    /// The virtual forces for the contact forces `f` (line order) at the located step.
    pub fn spread(&mut self, f: &[f64]) -> &[f64] {
        let pp = self.line.period.phases;
        for (q, &fq) in f.iter().enumerate() {
            for ph in 0..pp {
                self.fv[q * pp + ph] = self.c[q * pp + ph] * fq;
            }
        }
        &self.fv
    }

    /// `B` at the located step, row-major over the line's contacts: `b[p n + q] = sum_ph
    /// c[q P + ph] h_{p, qP+ph}[0]`.
    pub fn current(&self, b: &mut [f64]) {
        let (n, pp) = (self.line.x0.len(), self.line.period.phases);
        for p in 0..n {
            let row = &self.h0[p * n * pp..(p + 1) * n * pp];
            for q in 0..n {
                b[p * n + q] = (0..pp).map(|ph| self.c[q * pp + ph] * row[q * pp + ph]).sum();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The phase weights sum to 1, pick the phase itself at a phase position, are periodic,
    /// and interpolate a smooth periodic function to fourth order (sin(2 pi x / D): the
    /// Lagrange remainder bound 0.5625 h^4 max|f^(4)| / 24 is 8.9e-3 with 8 phases;
    /// measured 7.8e-3, and 16 times less with 16 phases).
    #[test]
    fn phase_weights_interpolate_periodically() {
        let sp = SourcePeriod { period: 0.6, phases: 8 };
        let mut c = vec![0.0; 8];
        for &x in &[0.0, 0.075, 0.1234, 0.5999, 0.6, 1.3, -0.2] {
            phase_weights(sp, x, &mut c);
            assert!((c.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let mut c2 = vec![0.0; 8];
            phase_weights(sp, x + 3.0 * sp.period, &mut c2);
            assert!(c.iter().zip(&c2).all(|(a, b)| (a - b).abs() < 1e-9));
        }
        phase_weights(sp, 3.0 * 0.075, &mut c);
        assert!((c[3] - 1.0).abs() < 1e-12 && c.iter().enumerate().all(|(i, v)| i == 3 || v.abs() < 1e-12));
        let f = |x: f64| (2.0 * std::f64::consts::PI * x / 0.6).sin();
        let mut worst_of = vec![];
        for (phases, tol) in [(8usize, 8.9e-3), (16, 8.9e-3 / 16.0)] {
            let sp = SourcePeriod { period: 0.6, phases };
            let nodes: Vec<f64> = (0..phases).map(|p| f(p as f64 * 0.6 / phases as f64)).collect();
            let mut c = vec![0.0; phases];
            let worst = (0..1000)
                .map(|i| {
                    let x = i as f64 * 0.6 / 1000.0;
                    phase_weights(sp, x, &mut c);
                    (c.iter().zip(&nodes).map(|(a, b)| a * b).sum::<f64>() - f(x)).abs()
                })
                .fold(0.0, f64::max);
            assert!(worst < tol, "{phases} phases: {worst:e}");
            worst_of.push(worst);
        }
        assert!(worst_of[0] / worst_of[1] > 14.0, "fourth order: {worst_of:?}");
    }
}
