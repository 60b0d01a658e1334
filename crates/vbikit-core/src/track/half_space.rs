//! The homogeneous elastic half-space: vertical surface displacement under a vertical point
//! load on the surface (Lamb's problem), band-limited in time ([`HalfSpace`]).
//!
//! Closed forms. With `tau = c_s t / r` and the normalised displacement
//! `u_bar = u_z G r / P` of a step load `P H(t)`:
//! - any nu: E. Kausel, "Lamb's problem at its simplest", Proc. R. Soc. A 469 (2013)
//!   20120462: with the roots `x_1, x_2, x_3` of `16(1-e^2)x^3 - 8(3-2e^2)x^2 + 8x - 1 = 0`
//!   (`e = c_s/c_p`; `x_3 = (c_s/c_R)^2`), `f = (1-nu)/(2 pi)` and
//!   `A_j = (x_j - 1/2)^2 sqrt(e^2 - x_j) / prod_{k != j}(x_j - x_k)` (`A_3` with
//!   `sqrt(x_3 - e^2)`): `u_bar = f/2 [1 - A_1/sqrt(tau^2-x_1) - A_2/sqrt(tau^2-x_2)
//!   - A_3/sqrt(x_3-tau^2)]` for `e < tau < 1`, `f [1 - A_3/sqrt(x_3 - tau^2)]` for
//!   `1 < tau < sqrt(x_3)`, `f` after (Boussinesq's static `(1-nu)/(2 pi G r)` per unit force);
//! - nu = 1/4: C. L. Pekeris, "The seismic surface pulse", PNAS 41 (1955) 469-480, in
//!   [`pekeris_step`] (an independent check of the general form).
//!
//! Decisions:
//! - The step response is singular (inverse square root) at the Rayleigh arrival, so a
//!   moving-load superposition of its samples does not converge. The provider returns the
//!   step response smoothed in time by a Gaussian `phi` of standard deviation
//!   `smoothing_time` (band-limited: the arrival becomes a finite pulse). The singularity is
//!   never sampled: the unsmoothed **ramp** response `R(t)` is continuous and known in closed
//!   form (the `1/sqrt` terms integrate to `ln(tau + sqrt(tau^2 - x))` and
//!   `asin(tau / sqrt(x_3))`), and the provider returns `R * phi` (the exact ramp of the
//!   smoothed step) and `R * phi'` (= `U * phi`, the smoothed step), integrals of a
//!   continuous function against a smooth kernel.
//! - Quadrature of those convolutions: 16-point Gauss-Legendre on panels no wider than
//!   `sigma`, split at the P, S and R arrivals; the panel that ends at the Rayleigh arrival
//!   (where `R` has a square-root cusp) in the variable `u = sqrt(t_R - s)`. The Gaussian is
//!   cut at 8 sigma (1e-14). Outside `[t_P - 8 sigma, t_R + 8 sigma]` the samples are exact
//!   without quadrature: zero before, the static value and the ramp's straight line after.
//! - The Gaussian is centred (no delay, so no bias of the arrivals) and thus not causal: the
//!   samples are exactly 0 at `t = 0` only for `r > 8 sigma c_p` ([`HalfSpace::min_distance`]);
//!   the carrier should refuse closer receivers. At `r = 0` (singular) the samples are NaN.
//! - The response depends on the horizontal distance `r = |receiver - source|` only.
//! - The radial (horizontal) component, outward positive, is in `half_space_radial.rs`
//!   (`GreensFunction::sample_radial`), band-limited by the same Gaussian.

use nalgebra::{Complex, Matrix3};

use super::greens::{GreensFunction, SurfacePoint};
use super::half_space_radial::RadialLamb;

type C64 = Complex<f64>;

const PI: f64 = std::f64::consts::PI;
/// The Gaussian is cut at this many standard deviations.
pub(crate) const CUT: f64 = 8.0;

/// The arrival times and coefficients of Kausel's closed form for one Poisson's ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambRoots {
    /// `e = c_s / c_p`: the P arrival in `tau`.
    pub tau_p: f64,
    /// `sqrt(x_3) = c_s / c_R`: the Rayleigh arrival in `tau`.
    pub tau_r: f64,
    x: [C64; 3],
    a: [C64; 3],
    f: f64,
}

impl LambRoots {
    /// Kausel's roots and coefficients for Poisson's ratio `nu` (0 <= nu < 1/2).
    pub fn new(nu: f64) -> Self {
        let e2 = (1.0 - 2.0 * nu) / (2.0 - 2.0 * nu);
        let c = [16.0 * (1.0 - e2), -8.0 * (3.0 - 2.0 * e2), 8.0, -1.0];
        let (a3, a2, a1, a0) = (c[0], c[1], c[2], c[3]);
        #[rustfmt::skip]
        let comp = Matrix3::new(
            0.0, 0.0, -a0 / a3,
            1.0, 0.0, -a1 / a3,
            0.0, 1.0, -a2 / a3,
        );
        let poly = |x: C64| ((x * a3 + a2) * x + a1) * x + a0;
        let dpoly = |x: C64| (x * (3.0 * a3) + 2.0 * a2) * x + a1;
        let mut roots: Vec<C64> = comp
            .complex_eigenvalues()
            .iter()
            .map(|&r| {
                let mut x = r;
                for _ in 0..3 {
                    let d = dpoly(x);
                    if d.norm() > 0.0 {
                        x -= poly(x) / d;
                    }
                }
                x
            })
            .collect();
        // x_3: the real root above 1 (the largest real part; the others are below e^2 < 1).
        roots.sort_by(|p, q| p.re.partial_cmp(&q.re).unwrap_or(std::cmp::Ordering::Equal));
        let x3 = C64::new(roots[2].re, 0.0);
        let x = [roots[0], roots[1], x3];
        let mut a = [C64::new(0.0, 0.0); 3];
        for j in 0..3 {
            let mut den = C64::new(1.0, 0.0);
            for k in 0..3 {
                if k != j {
                    den *= x[j] - x[k];
                }
            }
            let s = if j < 2 { (C64::new(e2, 0.0) - x[j]).sqrt() } else { (x3 - e2).sqrt() };
            a[j] = (x[j] - 0.5) * (x[j] - 0.5) * s / den;
        }
        LambRoots { tau_p: e2.sqrt(), tau_r: x3.re.sqrt(), x, a, f: (1.0 - nu) / (2.0 * PI) }
    }

    /// The roots `x_1, x_2, x_3` of the cubic (the first two real or a complex pair, `x_3`
    /// real: `(c_s/c_R)^2`).
    pub fn cubic_roots(&self) -> [C64; 3] {
        self.x
    }

    /// `c_R / c_s`.
    pub fn rayleigh_ratio(&self) -> f64 {
        1.0 / self.tau_r
    }

    /// Normalised step response `u_bar(tau) = u_z G r / P` (singular at `tau_r`).
    pub fn step(&self, tau: f64) -> f64 {
        let (x, a, f) = (&self.x, &self.a, self.f);
        if tau <= self.tau_p {
            0.0
        } else if tau < 1.0 {
            let t2 = C64::new(tau * tau, 0.0);
            let s = a[0] / (t2 - x[0]).sqrt() + a[1] / (t2 - x[1]).sqrt() + a[2] / (x[2] - t2).sqrt();
            0.5 * f * (1.0 - s.re)
        } else if tau < self.tau_r {
            f * (1.0 - (a[2] / (x[2].re - tau * tau).sqrt()).re)
        } else {
            f
        }
    }

    /// `int_0^tau u_bar d tau'` in closed form (continuous; a square-root cusp at `tau_r`).
    pub fn ramp(&self, tau: f64) -> f64 {
        let (x, a, f, tp, tr) = (&self.x, &self.a, self.f, self.tau_p, self.tau_r);
        let log_term = |t: f64, xj: C64| (C64::new(t, 0.0) + (C64::new(t * t, 0.0) - xj).sqrt()).ln();
        let asin_term = |t: f64| (t / tr).min(1.0).asin();
        let first = |t: f64| {
            let s = a[0] * (log_term(t, x[0]) - log_term(tp, x[0])) + a[1] * (log_term(t, x[1]) - log_term(tp, x[1])) + a[2] * (asin_term(t) - asin_term(tp));
            0.5 * f * ((t - tp) - s.re)
        };
        let second = |t: f64| f * ((t - 1.0) - a[2].re * (asin_term(t) - asin_term(1.0)));
        if tau <= tp {
            0.0
        } else if tau < 1.0 {
            first(tau)
        } else if tau < tr {
            first(1.0) + second(tau)
        } else {
            first(1.0) + second(tr) + f * (tau - tr)
        }
    }
}

/// Pekeris' closed form for nu = 1/4 (normalised as [`LambRoots::step`]).
pub fn pekeris_step(tau: f64) -> f64 {
    let s3 = 3f64.sqrt();
    let g2 = (3.0 + s3) / 4.0;
    if tau < 1.0 / s3 {
        0.0
    } else if tau < 1.0 {
        (6.0 - s3 / (tau * tau - 0.25).sqrt() - (3.0 * s3 + 5.0).sqrt() / (g2 - tau * tau).sqrt()
            + (3.0 * s3 - 5.0).sqrt() / (tau * tau - (3.0 - s3) / 4.0).sqrt())
            / (32.0 * PI)
    } else if tau < g2.sqrt() {
        (6.0 - (3.0 * s3 + 5.0).sqrt() / (g2 - tau * tau).sqrt()) / (16.0 * PI)
    } else {
        3.0 / (8.0 * PI)
    }
}

/// 16-point Gauss-Legendre nodes on [-1, 1] (positive half) and weights: the track's one copy
/// (the half-space's panels, the rails' and the layered soil's wavenumber integrals).
pub(crate) const GL16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_8, 0.095_158_511_682_492_79),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

/// `int_a^b g(s) ds` of a pair of integrands, 16-point Gauss-Legendre on
/// `ceil((b - a)/h)` panels.
pub(crate) fn gauss<F: FnMut(f64) -> (f64, f64)>(a: f64, b: f64, h: f64, mut g: F) -> (f64, f64) {
    if b <= a {
        return (0.0, 0.0);
    }
    let n = ((b - a) / h).ceil().max(1.0) as usize;
    let w = (b - a) / n as f64;
    let (mut s0, mut s1) = (0.0, 0.0);
    for i in 0..n {
        let c = a + (i as f64 + 0.5) * w;
        let hw = 0.5 * w;
        for &(x, wt) in &GL16 {
            let (p0, p1) = g(c - hw * x);
            let (q0, q1) = g(c + hw * x);
            s0 += wt * hw * (p0 + q0);
            s1 += wt * hw * (p1 + q1);
        }
    }
    (s0, s1)
}

/// The radial response's table, built on first use (a vertical-only run never builds it);
/// equal whenever the Poisson's ratios are (it is a function of nu alone).
#[derive(Debug, Clone, Default)]
struct LazyRadial(std::sync::OnceLock<RadialLamb>);

impl PartialEq for LazyRadial {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Elastic half-space, surface point load (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct HalfSpace {
    shear_modulus: f64,
    density: f64,
    sigma: f64,
    roots: LambRoots,
    c_s: f64,
    poisson_ratio: f64,
    radial: LazyRadial,
}

impl HalfSpace {
    /// G [Pa], nu [-], rho [kg/m^3], smoothing standard deviation [s] (as validated by
    /// [`super::greens_spec::GreensSpec::validate`]).
    pub fn new(shear_modulus: f64, poisson_ratio: f64, density: f64, smoothing_time: f64) -> Self {
        let c_s = (shear_modulus / density).sqrt();
        HalfSpace { shear_modulus, density, sigma: smoothing_time, roots: LambRoots::new(poisson_ratio), c_s, poisson_ratio, radial: LazyRadial::default() }
    }

    /// The radial (horizontal) response's closed form and ramp table
    /// (`half_space_radial.rs`), built on first use.
    pub fn radial(&self) -> &RadialLamb {
        self.radial.0.get_or_init(|| RadialLamb::new(self.poisson_ratio))
    }
    /// Boussinesq's static radial displacement [m/N] at distance `r` [m], outward positive:
    /// `-(1 - 2 nu)/(4 pi G r)` (toward the load).
    pub fn radial_static_at(&self, r: f64) -> f64 {
        self.radial().static_value() / (self.shear_modulus * r)
    }
    /// The unsmoothed radial step response [m/N] (outward positive) at `r` [m], `t` [s].
    pub fn radial_step_unsmoothed(&self, r: f64, t: f64) -> f64 {
        self.radial().step(self.c_s * t / r) / (self.shear_modulus * r)
    }
    /// The unsmoothed radial ramp response [m s/N]: `int_0^t` of the radial step.
    pub fn radial_ramp_unsmoothed(&self, r: f64, t: f64) -> f64 {
        self.radial().ramp(self.c_s * t / r) / (self.shear_modulus * self.c_s)
    }
    /// Smoothed radial step and ramp at distance `r` [m], time `t` [s] (the vertical's
    /// Gaussian; quadrature in [`super::half_space_radial::smooth_radial`]).
    pub fn smoothed_radial(&self, r: f64, t: f64) -> (f64, f64) {
        let lamb = self.radial();
        let (g, cs) = (self.shear_modulus, self.c_s);
        let ramp = |s: f64| lamb.ramp(cs * s / r) / (g * cs);
        super::half_space_radial::smooth_radial(&ramp, self.arrivals(r), self.sigma, t)
    }

    /// Shear and compression wave speeds [m/s].
    pub fn wave_speeds(&self) -> (f64, f64) {
        (self.c_s, self.c_s / self.roots.tau_p)
    }
    /// Mass density [kg/m^3].
    pub fn density(&self) -> f64 {
        self.density
    }
    /// The closed form's roots and arrivals.
    pub fn roots(&self) -> &LambRoots {
        &self.roots
    }
    /// P, S and Rayleigh arrival times [s] at distance `r` [m].
    pub fn arrivals(&self, r: f64) -> (f64, f64, f64) {
        let ts = r / self.c_s;
        (self.roots.tau_p * ts, ts, self.roots.tau_r * ts)
    }
    /// Closest distance [m] at which the smoothed response is still 0 at t = 0 (the P
    /// arrival 8 standard deviations after the start).
    pub fn min_distance(&self) -> f64 {
        CUT * self.sigma * self.c_s / self.roots.tau_p
    }
    /// Boussinesq's static displacement [m/N] at distance `r` [m]: `(1 - nu)/(2 pi G r)`.
    pub fn static_at(&self, r: f64) -> f64 {
        self.roots.f / (self.shear_modulus * r)
    }
    /// The unsmoothed step response [m/N] at distance `r` and time `t`.
    pub fn step_unsmoothed(&self, r: f64, t: f64) -> f64 {
        self.roots.step(self.c_s * t / r) / (self.shear_modulus * r)
    }
    /// The unsmoothed ramp response [m s/N]: `int_0^t step` (closed form).
    pub fn ramp_unsmoothed(&self, r: f64, t: f64) -> f64 {
        self.roots.ramp(self.c_s * t / r) / (self.shear_modulus * self.c_s)
    }

    /// Smoothed step and ramp at distance `r` [m], time `t` [s].
    pub fn smoothed(&self, r: f64, t: f64) -> (f64, f64) {
        let (tp, _, tr) = self.arrivals(r);
        let sg = self.sigma;
        let (lo, hi) = (t - CUT * sg, t + CUT * sg);
        if hi <= tp {
            return (0.0, 0.0);
        }
        let r_at_tr = self.ramp_unsmoothed(r, tr);
        let st = self.static_at(r);
        if lo >= tr {
            return (st, r_at_tr + st * (t - tr));
        }
        let phi = |u: f64| (-0.5 * (u / sg) * (u / sg)).exp() / (sg * (2.0 * PI).sqrt());
        // (R phi, R phi') at s: the integrands of the smoothed ramp and step.
        let both = |s: f64, rs: f64| {
            let d = t - s;
            let p = phi(d);
            (rs * p, rs * (d / (sg * sg)) * p)
        };
        let (mut ramp, mut step) = (0.0, 0.0);
        let mut add = |(a, b): (f64, f64)| {
            ramp += a;
            step += b;
        };
        let ts = r / self.c_s;
        // P to S arrival: R smooth between the breakpoints.
        add(gauss(tp.max(lo), ts.min(hi), sg, |s| both(s, self.ramp_unsmoothed(r, s))));
        // S to Rayleigh arrival: R has a square-root cusp at t_R; in u = sqrt(t_R - s)
        // (ds = -2u du) the integrand is smooth.
        let (a, b) = (ts.max(lo), tr.min(hi));
        if b > a {
            if tr <= hi {
                let ub = (tr - a).sqrt();
                add(gauss(0.0, ub, sg.sqrt().min(ub), |u| {
                    let s = tr - u * u;
                    let (x, y) = both(s, self.ramp_unsmoothed(r, s));
                    (2.0 * u * x, 2.0 * u * y)
                }));
            } else {
                add(gauss(a, b, sg, |s| both(s, self.ramp_unsmoothed(r, s))));
            }
        }
        // After t_R, R is the straight line R(t_R) + static (s - t_R).
        add(gauss(tr.max(lo), hi, sg, |s| both(s, r_at_tr + st * (s - tr))));
        // (d/dt phi(t - s) = -(t - s)/sigma^2 phi: the step is R * phi' with that sign.)
        (-step, ramp)
    }
}

/// `(step, ramp)` samples at `t = k dt` of a response that depends on the distance only
/// (NaN at `r = 0`, where it is singular): the vertical and the radial alike.
fn fill_samples(source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64], at: impl Fn(f64, f64) -> (f64, f64)) {
    assert!(step.len() == ramp.len(), "sample: step and ramp lengths differ");
    let r = (receiver.x - source.x).hypot(receiver.y - source.y);
    if r <= 0.0 {
        step.fill(f64::NAN);
        ramp.fill(f64::NAN);
        return;
    }
    for (k, (s, q)) in step.iter_mut().zip(ramp.iter_mut()).enumerate() {
        (*s, *q) = at(r, k as f64 * dt);
    }
}

impl GreensFunction for HalfSpace {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        fill_samples(source, receiver, dt, step, ramp, |r, t| self.smoothed(r, t));
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        let r = (receiver.x - source.x).hypot(receiver.y - source.y);
        (r > 0.0).then(|| self.static_at(r))
    }
    fn translation_invariant(&self) -> bool {
        true
    }
    fn band_limit(&self) -> Option<f64> {
        Some(self.sigma)
    }
    fn isotropic(&self) -> bool {
        true
    }
    fn horizontal(&self) -> bool {
        true
    }
    fn sample_radial(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        fill_samples(source, receiver, dt, step, ramp, |r, t| self.smoothed_radial(r, t));
    }
}
