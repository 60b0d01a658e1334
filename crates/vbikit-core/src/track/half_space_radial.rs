//! The homogeneous elastic half-space: **radial** surface displacement under a vertical point
//! load on the surface (Lamb's problem, horizontal component), its step and ramp responses
//! ([`RadialLamb`]) and their band-limited (Gaussian-smoothed) samples ([`smooth_radial`]).
//!
//! Convention: `u_bar_r = u_r G r / P` of a **downward** step load `P H(t)`, `u_r` positive
//! **away from the load** (outward), with `tau = c_s t / r`. Boussinesq's static limit is
//! inward: `u_bar_r -> -(1 - 2 nu)/(4 pi)`.
//!
//! Closed form (E. Kausel, "Lamb's problem at its simplest", Proc. R. Soc. A 469 (2013)
//! 20120462), with the roots `x_j` of his cubic (as for the vertical component,
//! `half_space.rs`), `a^2 = (c_s/c_p)^2`, `b^2 = 1 - a^2`, `n_j = b^2/(a^2 - x_j)`,
//! `g_j = (1 - 2x_j)(1 - x_j)/prod_{k != j}(x_j - x_k)` and the complete elliptic integrals
//! `K(m)`, `Pi(n, m) = int_0^{pi/2} d theta / ((1 + n sin^2) sqrt(1 - m sin^2))`:
//! `-u_bar_r = E(tau) + H(tau - tau_R) c_R tau / sqrt(tau^2 - x_3)`, where
//! - `E = tau/(8 pi^2 b^3) [2K(k^2) - sum_j g_j Pi(n_j k^2, k^2)]`, `k^2 = (tau^2 - a^2)/b^2`,
//!   for `tau_P < tau < 1`;
//! - `E = tau sqrt(m)/(8 pi^2 b^3) [2K(m) - sum_j g_j Pi(n_j, m)]`, `m = b^2/(tau^2 - a^2)`,
//!   for `tau > 1`, **after the Rayleigh arrival as well**;
//! - `c_R = N/(2 pi R')` at the Rayleigh slowness (`W = x_3`): the residue of the Rayleigh
//!   pole, `N = 1 - 2W + 2 sqrt(W - a^2) sqrt(W - 1)`, `R' = dR/dW` of
//!   `R(W) = (1 - 2W)^2 - 4W sqrt(W - a^2) sqrt(W - 1)`.
//!
//! Decisions and findings:
//! - The elliptic term `E` continues past the Rayleigh arrival; it tends to 0 there only for
//!   nu = 1/4 (where `2 c_R pi`... sums to the static value alone). A form that keeps only the
//!   pole term after `tau_R` misses the static limit for every other nu (by 19 % at nu = 1/3).
//!   Both pieces were checked against the Cagniard-de Hoop integral over the transverse
//!   slowness computed numerically (`tests/greens_half_space_radial.rs`: to 1e-9) and the sum
//!   against Boussinesq's limit.
//! - The radial step response is **bounded up to the Rayleigh arrival and singular just
//!   after it** (`1/sqrt(tau - tau_R)`, one-sided, the opposite side of the vertical one's),
//!   and it approaches the static value slowly (`O(tau^-2)`): its kernels are not trimmed
//!   after the Rayleigh arrival as the vertical ones are.
//! - As for the vertical component, the provider returns the step response smoothed by a
//!   Gaussian and computes it from the continuous **ramp** response `rho(tau)`: the pole
//!   term integrates to `c_R sqrt(tau^2 - x_3)` (a square-root cusp at `tau_R`), the elliptic
//!   term is integrated once per Poisson's ratio into a table of Chebyshev panels (degree 32;
//!   panels halving toward `tau = 1`, where `E` has `(1 - m) ln(1 - m)` terms, and toward
//!   `tau_P`, where a root near `a^2` makes a feature `1/n_j` wide; after
//!   `tau = 1` in the variable `v = sqrt(m) ~ 1/tau`, in which `E - E(inf)` is analytic at
//!   `tau = inf`). The table is built on first use (about 3000 evaluations of `E`).
//! - Elliptic integrals by Carlson's symmetric forms `R_F`, `R_J` (duplication; complex `p`
//!   for the complex pair of roots when nu > 0.2631).

use std::f64::consts::PI;

use nalgebra::Complex;

use super::half_space::{gauss, LambRoots, CUT};

type C64 = Complex<f64>;

fn c(x: f64) -> C64 {
    C64::new(x, 0.0)
}

/// Carlson's `R_C(x, y)` (duplication), complex arguments off the cut.
fn carlson_rc(mut x: C64, mut y: C64) -> C64 {
    for _ in 0..60 {
        let lam = 2.0 * x.sqrt() * y.sqrt() + y;
        x = (x + lam) * 0.25;
        y = (y + lam) * 0.25;
        let a = (x + 2.0 * y) / 3.0;
        let s = (y - a) / a;
        if s.norm() < 1e-4 {
            // Carlson's series to s^6 (error ~ s^7 / ... < 1e-28).
            let poly =
                c(1.0) + s * s * (c(3.0 / 10.0) + s * (c(1.0 / 7.0) + s * (c(3.0 / 8.0) + s * (c(9.0 / 22.0) + s * (c(159.0 / 208.0) + s * (9.0 / 8.0))))));
            return poly / a.sqrt();
        }
    }
    C64::new(f64::NAN, f64::NAN)
}

/// Carlson's `R_F(x, y, z)` (duplication).
fn carlson_rf(mut x: C64, mut y: C64, mut z: C64) -> C64 {
    for _ in 0..60 {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sx * sz + sy * sz;
        x = (x + lam) * 0.25;
        y = (y + lam) * 0.25;
        z = (z + lam) * 0.25;
        let a = (x + y + z) / 3.0;
        let (dx, dy, dz) = ((a - x) / a, (a - y) / a, (a - z) / a);
        let m = dx.norm().max(dy.norm()).max(dz.norm());
        if m < 1e-4 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (c(1.0) - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - e2 * e3 * (3.0 / 44.0)) / a.sqrt();
        }
    }
    C64::new(f64::NAN, f64::NAN)
}

/// Carlson's `R_J(x, y, z, p)` (duplication, B. C. Carlson, Numer. Algorithms 10 (1995)).
fn carlson_rj(mut x: C64, mut y: C64, mut z: C64, mut p: C64) -> C64 {
    let a0 = (x + y + z + 2.0 * p) / 5.0;
    let delta = (p - x) * (p - y) * (p - z);
    let mut a = a0;
    let mut sum = c(0.0);
    let mut fac = 1.0; // 4^-m
    let q = (a0 - x).norm().max((a0 - y).norm()).max((a0 - z).norm()).max((a0 - p).norm()) * 1e4;
    for _ in 0..60 {
        let (sx, sy, sz, sp) = (x.sqrt(), y.sqrt(), z.sqrt(), p.sqrt());
        let lam = sx * sy + sx * sz + sy * sz;
        let d = (sp + sx) * (sp + sy) * (sp + sz);
        let e = delta * fac * fac * fac / (d * d);
        sum += carlson_rc(c(1.0), c(1.0) + e) * fac / d;
        x = (x + lam) * 0.25;
        y = (y + lam) * 0.25;
        z = (z + lam) * 0.25;
        p = (p + lam) * 0.25;
        a = (a + lam) * 0.25;
        fac *= 0.25;
        if q * fac < a.norm() {
            break;
        }
    }
    let (xx, yy, zz) = ((a0 - x) * fac / a, (a0 - y) * fac / a, (a0 - z) * fac / a);
    let pp = -(xx + yy + zz) / 2.0;
    let e2 = xx * yy + xx * zz + yy * zz - 3.0 * pp * pp;
    let e3 = xx * yy * zz + 2.0 * e2 * pp + 4.0 * pp * pp * pp;
    let e4 = (2.0 * xx * yy * zz + e2 * pp + 3.0 * pp * pp * pp) * pp;
    let e5 = xx * yy * zz * pp * pp;
    let series = c(1.0) - e2 * (3.0 / 14.0) + e3 / 6.0 + e2 * e2 * (9.0 / 88.0) - e4 * (3.0 / 22.0) - e2 * e3 * (9.0 / 52.0) + e5 * (3.0 / 26.0);
    series * fac / (a * a.sqrt()) + sum * 6.0
}

/// `K(m)` (parameter `m = k^2 < 1`).
pub fn elliptic_k(m: f64) -> f64 {
    carlson_rf(c(0.0), c(1.0 - m), c(1.0)).re
}

/// `Pi(n, m) = int_0^{pi/2} d theta / ((1 + n sin^2 theta) sqrt(1 - m sin^2 theta))` (the sign
/// convention of the module doc: `1 + n`, not `1 - n`), complex `n`, `m < 1`, `1 + n` off the
/// negative real axis.
pub fn elliptic_pi(n: C64, m: f64) -> C64 {
    let (x, y, z) = (c(0.0), c(1.0 - m), c(1.0));
    carlson_rf(x, y, z) - n / 3.0 * carlson_rj(x, y, z, c(1.0) + n)
}

const CHEB: usize = 32;

/// One Chebyshev panel of a cumulative integral: `F(s) = sum_k coef[k] T_k(x)` on `[a, b]`
/// (`x` the panel's local coordinate).
#[derive(Debug, Clone, PartialEq)]
struct Panel {
    a: f64,
    b: f64,
    coef: Vec<f64>,
}

impl Panel {
    /// The integral from `a` of `f` (smooth on `[a, b]`) as a Chebyshev series, plus `offset`.
    fn integral_of(a: f64, b: f64, offset: f64, f: &dyn Fn(f64) -> f64) -> Self {
        let n = CHEB;
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let vals: Vec<f64> = (0..n).map(|j| f(mid + half * (PI * (j as f64 + 0.5) / n as f64).cos())).collect();
        // Interpolant f = c_0/2 + sum c_k T_k.
        let cf: Vec<f64> = (0..n + 2)
            .map(|k| {
                if k >= n {
                    return 0.0;
                }
                2.0 / n as f64 * vals.iter().enumerate().map(|(j, v)| v * (PI * k as f64 * (j as f64 + 0.5) / n as f64).cos()).sum::<f64>()
            })
            .collect();
        // Integrated: C_k = half (c_{k-1} - c_{k+1}) / (2k); C_0 makes F(a) = offset.
        let mut coef = vec![0.0; n + 1];
        for k in 1..=n {
            coef[k] = half * (cf[k - 1] - cf[k + 1]) / (2.0 * k as f64);
        }
        let at_minus_one: f64 = (1..=n).map(|k| if k % 2 == 0 { coef[k] } else { -coef[k] }).sum();
        coef[0] = offset - at_minus_one;
        Panel { a, b, coef }
    }
    fn eval(&self, s: f64) -> f64 {
        let x = (2.0 * s - self.a - self.b) / (self.b - self.a);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &ck in self.coef[1..].iter().rev() {
            let b0 = 2.0 * x * b1 - b2 + ck;
            b2 = b1;
            b1 = b0;
        }
        // sum_{k>=1} coef_k T_k = b1 T_1 - b2 T_0 (Clenshaw with the k = 0 term apart).
        self.coef[0] + x * b1 - b2
    }
    fn end_value(&self) -> f64 {
        self.coef.iter().sum()
    }
}

/// A cumulative table over panels sorted by their variable.
#[derive(Debug, Clone, PartialEq)]
struct Table {
    panels: Vec<Panel>,
    total: f64,
}

impl Table {
    fn build(breaks: &[f64], f: &dyn Fn(f64) -> f64) -> Self {
        let mut panels = Vec::with_capacity(breaks.len());
        let mut offset = 0.0;
        for w in breaks.windows(2) {
            let p = Panel::integral_of(w[0], w[1], offset, f);
            offset = p.end_value();
            panels.push(p);
        }
        Table { panels, total: offset }
    }
    fn eval(&self, s: f64) -> f64 {
        let i = self.panels.partition_point(|p| p.b < s).min(self.panels.len() - 1);
        self.panels[i].eval(s)
    }
    fn total(&self) -> f64 {
        self.total
    }
}

/// Breakpoints from `lo` to `hi` halving toward `hi` down to a width of `2^-44 |hi - lo|`
/// (`hi < lo` allowed: decreasing).
fn graded(lo: f64, hi: f64) -> Vec<f64> {
    let mut b = vec![lo];
    let mut w = 0.5 * (hi - lo);
    while w.abs() > (hi - lo).abs() * 2f64.powi(-44) {
        b.push(hi - w);
        w *= 0.5;
    }
    b.push(hi);
    b
}

/// The radial step and ramp responses of one Poisson's ratio (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct RadialLamb {
    /// `c_s / c_p` and `c_s / c_R`: the P and Rayleigh arrivals in `tau`.
    pub tau_p: f64,
    pub tau_r: f64,
    a2: f64,
    b2: f64,
    x3: f64,
    /// `(n_j, g_j)` of the roots that contribute (`g_j != 0`).
    terms: Vec<(C64, C64)>,
    /// The pole term's coefficient `c_R`.
    pole: f64,
    /// `E(inf)`.
    e_inf: f64,
    /// `int_{tau_P}^{tau} E` for `tau_P <= tau <= 1`.
    near: Table,
    /// `H(v) = int_0^v (E - E(inf)) |d tau / d v|`, `v = sqrt(m)` in `[0, 1]`.
    far: Table,
}

impl RadialLamb {
    /// The closed form's constants and the ramp table for Poisson's ratio `nu` (0 <= nu < 1/2).
    pub fn new(nu: f64) -> Self {
        let roots = LambRoots::new(nu);
        let x = roots.cubic_roots();
        let a2 = roots.tau_p * roots.tau_p;
        let b2 = 1.0 - a2;
        let x3 = x[2].re;
        let mut terms = Vec::with_capacity(3);
        for j in 0..3 {
            let mut den = c(1.0);
            for k in 0..3 {
                if k != j {
                    den *= x[j] - x[k];
                }
            }
            let g = (c(1.0) - 2.0 * x[j]) * (c(1.0) - x[j]) / den;
            // nu = 0: a root at x = a^2 = 1/2 makes n infinite and g zero (no term).
            if (c(a2) - x[j]).norm() > 1e-12 {
                terms.push((c(b2) / (c(a2) - x[j]), g));
            }
        }
        let (sa, sb) = ((x3 - a2).sqrt(), (x3 - 1.0).sqrt());
        let big_n = 1.0 - 2.0 * x3 + 2.0 * sa * sb;
        let r_w = -4.0 * (1.0 - 2.0 * x3) - 4.0 * sa * sb - 2.0 * x3 * (sb / sa + sa / sb);
        let pole = big_n / (2.0 * PI * r_w);
        // E(inf): m -> 0, Pi(n, 0) = pi / (2 sqrt(1 + n)), tau sqrt(m) -> b.
        let s: C64 = terms.iter().map(|&(n, g)| g / (c(1.0) + n).sqrt()).sum();
        let e_inf = (PI - 0.5 * PI * s.re) * b2.sqrt() / (8.0 * PI * PI * b2.powf(1.5));
        let mut me = RadialLamb {
            tau_p: roots.tau_p,
            tau_r: roots.tau_r,
            a2,
            b2,
            x3,
            terms,
            pole,
            e_inf,
            near: Table { panels: vec![], total: 0.0 },
            far: Table { panels: vec![], total: 0.0 },
        };
        // Graded toward both ends: at tau_P, Pi(n_j k^2, k^2) of a large n_j (a root x_j
        // near a^2: n_j = 6358 at nu = 0.1) varies on a scale 1/n_j in k^2.
        let mid = 0.5 * (me.tau_p + 1.0);
        let mut nb: Vec<f64> = graded(mid, me.tau_p).into_iter().rev().collect();
        nb.pop();
        nb.extend(graded(mid, 1.0));
        let near = Table::build(&nb, &|t| me.elliptic(t));
        let mut vb = vec![0.0, 0.125];
        vb.extend(graded(0.25, 1.0));
        let far = Table::build(&vb, &|v| me.far_integrand(v));
        me.near = near;
        me.far = far;
        me
    }

    /// `tau(v)` for `v = sqrt(b^2/(tau^2 - a^2))`.
    fn tau_of(&self, v: f64) -> f64 {
        (self.a2 + self.b2 / (v * v)).sqrt()
    }

    /// `(E - E(inf)) |d tau/d v|`, finite at `v = 0` (never sampled there: the Chebyshev
    /// nodes are interior).
    fn far_integrand(&self, v: f64) -> f64 {
        let t = self.tau_of(v);
        (self.elliptic(t) - self.e_inf) * self.b2 / (v * v * v * t)
    }

    /// The elliptic term `E(tau)` (module doc), 0 before the P arrival.
    pub fn elliptic(&self, tau: f64) -> f64 {
        if tau <= self.tau_p {
            return 0.0;
        }
        let f = 1.0 / (8.0 * PI * PI * self.b2.powf(1.5));
        if tau < 1.0 {
            let k2 = ((tau * tau - self.a2) / self.b2).min(1.0 - 1e-300);
            let s: C64 = self.terms.iter().map(|&(n, g)| g * elliptic_pi(n * k2, k2)).sum();
            f * tau * (2.0 * elliptic_k(k2) - s.re)
        } else {
            let m = (self.b2 / (tau * tau - self.a2)).min(1.0 - 1e-16);
            let s: C64 = self.terms.iter().map(|&(n, g)| g * elliptic_pi(n, m)).sum();
            f * tau * m.sqrt() * (2.0 * elliptic_k(m) - s.re)
        }
    }

    /// Coefficient of the Rayleigh pole term `c_R tau / sqrt(tau^2 - x_3)`.
    pub fn pole_coefficient(&self) -> f64 {
        self.pole
    }
    /// `E(tau -> inf)`.
    pub fn elliptic_limit(&self) -> f64 {
        self.e_inf
    }
    /// `x_3 = tau_R^2`.
    pub fn rayleigh_x3(&self) -> f64 {
        self.x3
    }

    /// Normalised radial step response `u_bar_r(tau)` (outward positive, downward load;
    /// infinite just after `tau_R`).
    pub fn step(&self, tau: f64) -> f64 {
        let pole = if tau > self.tau_r { self.pole * tau / (tau * tau - self.x3).sqrt() } else { 0.0 };
        -(self.elliptic(tau) + pole)
    }

    /// Its static limit `-(1 - 2 nu)/(4 pi)` as the closed form gives it: `-(E(inf) + c_R)`.
    pub fn static_value(&self) -> f64 {
        -(self.e_inf + self.pole)
    }

    /// `int_0^tau u_bar_r d tau'` (continuous; a square-root cusp just after `tau_R`).
    pub fn ramp(&self, tau: f64) -> f64 {
        if tau <= self.tau_p {
            return 0.0;
        }
        let pe = if tau <= 1.0 {
            self.near.eval(tau)
        } else {
            let v = (self.b2 / (tau * tau - self.a2)).sqrt();
            self.near.total() + self.e_inf * (tau - 1.0) + (self.far.total() - self.far.eval(v))
        };
        let pole = if tau > self.tau_r { self.pole * (tau * tau - self.x3).sqrt() } else { 0.0 };
        -(pe + pole)
    }
}

/// Gauss-Hermite nodes and weights (8 points, `int e^{-x^2} f`), positive half.
const GH8: [(f64, f64); 4] = [
    (0.381_186_990_207_322_1, 0.661_147_012_558_241_3),
    (1.157_193_712_446_780_2, 0.207_802_325_814_891_9),
    (1.981_656_756_695_843, 0.017_077_983_007_413_47),
    (2.930_637_420_257_244, 0.000_199_604_072_211_367_6),
];

/// Panel width of the quadrature near the arrivals, in standard deviations.
pub const PANEL_SIGMAS: f64 = 2.0;

/// The smoothed radial step and ramp `(U * phi, R * phi)` at time `t` [s] of an unsmoothed
/// ramp `ramp(s)` [m s/N] with arrivals `(t_P, t_S, t_R)` [s], by a centred Gaussian `phi`
/// of standard deviation `sigma` [s] cut at 8 sigma. Quadrature: near the arrivals,
/// 16-point Gauss-Legendre on panels no wider than `PANEL_SIGMAS sigma`, split at the
/// arrivals, the piece after `t_R` (square-root cusp) in `u = sqrt(s - t_R)`; for
/// `t >= t_R + 16 sigma`, where the ramp is analytic within 16 sigma of `t`, 8-point
/// Gauss-Hermite on the whole Gaussian (its error there is below 1e-15 of the value, against
/// a cut Gaussian's 1e-15: `tests/greens_half_space_radial.rs` compares both ways).
pub fn smooth_radial(ramp: &dyn Fn(f64) -> f64, arrivals: (f64, f64, f64), sigma: f64, t: f64) -> (f64, f64) {
    if t >= arrivals.2 + 2.0 * CUT * sigma {
        let (mut rmp, mut stp) = (0.0, 0.0);
        let k = std::f64::consts::SQRT_2 * sigma;
        for &(x, w) in &GH8 {
            let (a, b) = (ramp(t - k * x), ramp(t + k * x));
            rmp += w * (a + b);
            // R * phi' = int R(s) (t - s)/sigma^2 phi(t - s) ds; t - s = +-k x.
            stp += w * (a - b) * k * x / (sigma * sigma);
        }
        let norm = 1.0 / PI.sqrt();
        return (-stp * norm, rmp * norm);
    }
    smooth_radial_panels(ramp, arrivals, sigma, t, PANEL_SIGMAS * sigma)
}

/// [`smooth_radial`] by panels only, of width at most `h` [s] (also the reference of the
/// Gauss-Hermite path in the tests).
pub fn smooth_radial_panels(ramp: &dyn Fn(f64) -> f64, (tp, ts, tr): (f64, f64, f64), sigma: f64, t: f64, h: f64) -> (f64, f64) {
    let sg = sigma;
    let (lo, hi) = (t - CUT * sg, t + CUT * sg);
    if hi <= tp {
        return (0.0, 0.0);
    }
    let phi = |u: f64| (-0.5 * (u / sg) * (u / sg)).exp() / (sg * (2.0 * PI).sqrt());
    let both = |s: f64| {
        let d = t - s;
        let p = phi(d);
        let rs = ramp(s);
        (rs * p, rs * (d / (sg * sg)) * p)
    };
    let (mut rmp, mut stp) = (0.0, 0.0);
    let mut add = |(a, b): (f64, f64)| {
        rmp += a;
        stp += b;
    };
    add(gauss(tp.max(lo), ts.min(hi), h, both));
    add(gauss(ts.max(lo), tr.min(hi), h, both));
    // [t_R, t_R + sigma] in u = sqrt(s - t_R) (ds = 2u du: smooth), the rest on panels.
    let (a, b) = (tr.max(lo), (tr + sg).min(hi));
    if b > a {
        let (ua, ub) = ((a - tr).sqrt(), (b - tr).sqrt());
        add(gauss(ua, ub, ub - ua, |u| {
            let (x, y) = both(tr + u * u);
            (2.0 * u * x, 2.0 * u * y)
        }));
    }
    add(gauss((tr + sg).max(lo), hi, h, both));
    // (d/dt phi(t - s) = -(t - s)/sigma^2 phi: the step is R * phi' with that sign.)
    (-stp, rmp)
}
