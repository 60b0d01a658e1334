//! A rail (Euler-Bernoulli beam) on a continuous Kelvin-Voigt support, one layer
//! ([`KelvinRail`]: foundation k, c) or two ([`TwoLayerRail`]: pad k_p, c_p, a smeared
//! sleeper mass m_s, ballast k_b, c_b): step and ramp responses from the wavenumber integral.
//!
//! Method. The rail deflection under a unit point force `H(t)` at `x = 0` is
//! `u(x, t) = (1/pi) int_0^inf cos(xi x) s(xi, t) d xi`, where `s(xi, t)` is the closed-form
//! step response of the rail's wavenumber component (an SDOF with stiffness `EI xi^4 + k`,
//! mass `m`, damping `c`; for two layers a 2-DOF rail/sleeper system). With the poles `p_i`
//! and residues `R_i` of its receptance `H(s) = sum R_i / (s - p_i)`:
//! - step: `s = H(0) + sum R_i e^{p_i t} / p_i`,
//! - ramp: `r = t H(0) + H'(0) + sum R_i e^{p_i t} / p_i^2` (the exact time integral).
//!
//! Decisions:
//! - The static parts are integrated exactly: `(1/pi) int cos(xi x) H(0) d xi` is Hetenyi's
//!   static line `lambda/(2k) e^{-lambda|x|}(cos lambda x + sin lambda|x|)`
//!   (`k` the series stiffness of the layers); `int cos(xi x) H'(0) d xi` (no oscillation in
//!   time, decaying like `xi^-8`) is Gauss-Legendre quadrature. Only the dynamic sums are
//!   truncated, at `xi_max = max(40 lambda, 12 / sqrt(a dt))`, `a = sqrt(EI/m)` (where
//!   the rail's modes above the sampling band have rung down within one step; the truncated
//!   ramp terms decay like `xi^-6`). The ramp is then within ~1e-7 of its converged value at
//!   `t = dt` and closer later (test `greens_kelvin_rail`).
//! - Wavenumber quadrature: composite 16-point Gauss-Legendre on panels whose width keeps the
//!   phase change `(2 a xi T + |x|) h` of the integrand below 12 rad (`T` the last time
//!   needed) and below `lambda/2` (the static structure), so the oscillating integrand is
//!   resolved up to the window's end (16-point rule on 12 rad: ~1e-11 per panel).
//! - Time samples: per node, `e^{p t_k}` by one complex multiplication per step (rounding
//!   drift ~k eps, 1e-11 at 10^5 steps). Once every dynamic term has decayed below 1e-14 of
//!   its start (`t > 32 / min(-Re p)`), the samples are the exact asymptotes `H(0)` and
//!   `t H(0) + H'(0)` integrated: the recurrence runs only over the damped transient.
//! - Two wavenumber bands (one-layer support): the quadrature must resolve a phase
//!   `~ a xi^2 T` that grows with the window, but the rail's high wavenumbers are
//!   dispersive waves that leave the receiver within `t_h ~ 80 / (a xi_c^2) + |x| / (a xi_c)`
//!   (`xi_c = 3 lambda`, a few ms). The integrand is split by a smooth window (a degree-7
//!   smooth step over `[xi_c, 2 xi_c]`, three continuous derivatives, so neither part has
//!   end-point terms): the low band `[0, 2 xi_c]` runs over the whole damped transient, the
//!   high band `[xi_c, xi_max]` only until `t_h`, after which its (windowed, dispersed)
//!   contribution is below the rule's accuracy (test: the split recurrence against the
//!   direct single-band evaluation). For two layers the high wavenumbers also carry the
//!   sleepers' non-dispersive resonance, which does not leave: one band, slower.
//! - Cost is about `n_low n_dyn + n_high n_h` complex multiply-adds with
//!   `n ~ 1.3 (a xi_top^2 T + |x| xi_top)` nodes a band: a few tens of ms for a damped
//!   support (`n_dyn` a few thousand steps); an undamped support rings for the whole window
//!   and is slow for long windows (a frequency-domain path would be the remedy; not built).
//! - The rail is a line: the response depends on `receiver.x - source.x` only; the lateral
//!   coordinates are ignored.

use nalgebra::{Complex, Matrix4};

use super::greens::{GreensFunction, SurfacePoint};
use super::half_space::GL16;
use super::pole_recurrence::Recurrence;
use super::quartic_roots::RootTracker;

type C64 = Complex<f64>;

/// The support under the rail (per unit length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RailSupport {
    /// Foundation stiffness k [N/m^2] and damping c [N s/m^2].
    OneLayer { k: f64, c: f64 },
    /// Pad k_p, c_p; sleeper mass m_s [kg/m]; ballast k_b, c_b.
    TwoLayer { kp: f64, cp: f64, ms: f64, kb: f64, cb: f64 },
}

/// A rail on a continuous support, by its wavenumber integral (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct WavenumberRail {
    ei: f64,
    m: f64,
    support: RailSupport,
    /// Static series stiffness of the support [N/m^2].
    k_static: f64,
    /// Hetenyi's `(k / 4 EI)^(1/4)` [1/m].
    lambda: f64,
    /// Multiplier of the default truncation wavenumber (1 by default).
    xi_scale: f64,
    /// Phase change per Gauss-Legendre panel [rad] (12 by default).
    panel_phase: f64,
}

/// One pole of a wavenumber component's receptance with its residue, and the weight that
/// folds in its complex-conjugate partner (2) or not (1, a real pole).
#[derive(Debug, Clone, Copy)]
struct Pole {
    p: C64,
    res: C64,
    fold: f64,
}

/// Gauss-Legendre nodes and weights (16 points) of `[a, b]`, appended.
fn push_panel(a: f64, b: f64, xs: &mut Vec<f64>, ws: &mut Vec<f64>) {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    for &(x, w) in &GL16 {
        xs.push(c - h * x);
        ws.push(h * w);
        xs.push(c + h * x);
        ws.push(h * w);
    }
}

/// Phase change per panel of the 16-point rule [rad].
const PANEL_PHASE: f64 = 12.0;
/// A dynamic term is dropped once it has decayed by this factor (ln 1e14).
const DECAY_LOG: f64 = 32.236;

impl WavenumberRail {
    /// Parameters as validated by [`super::greens_spec::GreensSpec::validate`].
    pub fn new(ei: f64, m: f64, support: RailSupport) -> Self {
        let k_static = match support {
            RailSupport::OneLayer { k, .. } => k,
            RailSupport::TwoLayer { kp, kb, .. } => kp * kb / (kp + kb),
        };
        WavenumberRail { ei, m, support, k_static, lambda: (k_static / (4.0 * ei)).powf(0.25), xi_scale: 1.0, panel_phase: PANEL_PHASE }
    }

    /// The same rail with the quadrature changed: truncation wavenumber times `xi_scale`,
    /// `panel_phase` [rad] per 16-point panel (for convergence studies; the defaults are
    /// 1 and 12).
    pub fn with_quadrature(mut self, xi_scale: f64, panel_phase: f64) -> Self {
        self.xi_scale = xi_scale;
        self.panel_phase = panel_phase;
        self
    }

    /// Hetenyi's `lambda = (k / 4 EI)^(1/4)` [1/m] of the static series stiffness.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Hetenyi's static line [m/N] at distance `x` [m] (the exact static response).
    pub fn static_line(&self, x: f64) -> f64 {
        let u = self.lambda * x.abs();
        self.lambda / (2.0 * self.k_static) * (-u).exp() * (u.cos() + u.sin())
    }

    /// The poles (upper half plane and real axis) and residues of the rail receptance of
    /// wavenumber `xi`; a two-layer support's roots followed from the previous wavenumber of
    /// `tracker` where they can be (`quartic_roots.rs`; the eigenvalue path otherwise).
    fn poles_tracked(&self, xi: f64, tracker: &mut RootTracker, out: &mut Vec<Pole>) {
        out.clear();
        let kr = self.ei * xi.powi(4);
        match self.support {
            RailSupport::OneLayer { k, c } => {
                // m s^2 + c s + K = 0.
                let kk = kr + k;
                let disc = c * c - 4.0 * self.m * kk;
                if disc < 0.0 {
                    let p = C64::new(-c / (2.0 * self.m), (-disc).sqrt() / (2.0 * self.m));
                    out.push(Pole { p, res: 1.0 / (self.m * (p - p.conj())), fold: 2.0 });
                } else {
                    // Overdamped: two real poles (the stable root without cancellation).
                    let q = -0.5 * (c + disc.sqrt());
                    let (p1, p2) = (q / self.m, kk / q);
                    let r = 1.0 / (self.m * (p1 - p2));
                    out.push(Pole { p: C64::new(p1, 0.0), res: C64::new(r, 0.0), fold: 1.0 });
                    out.push(Pole { p: C64::new(p2, 0.0), res: C64::new(-r, 0.0), fold: 1.0 });
                }
            }
            RailSupport::TwoLayer { kp, cp, ms, kb, cb } => {
                // D(s) = (m s^2 + cp s + kr + kp)(ms s^2 + (cp + cb) s + kp + kb) - (kp + cp s)^2,
                // N(s) = ms s^2 + (cp + cb) s + kp + kb; H = N / D.
                let m = self.m;
                let a = [kr + kp, cp, m];
                let b = [kp + kb, cp + cb, ms];
                let d = [
                    a[0] * b[0] - kp * kp,
                    a[0] * b[1] + a[1] * b[0] - 2.0 * kp * cp,
                    a[0] * b[2] + a[1] * b[1] + a[2] * b[0] - cp * cp,
                    a[1] * b[2] + a[2] * b[1],
                    a[2] * b[2],
                ];
                let poly = |s: C64| (((s * d[4] + d[3]) * s + d[2]) * s + d[1]) * s + d[0];
                let dpoly = |s: C64| ((s * (4.0 * d[4]) + 3.0 * d[3]) * s + 2.0 * d[2]) * s + d[1];
                let num = |s: C64| (s * b[2] + b[1]) * s + b[0];
                if let Some(found) = tracker.follow(&d) {
                    for s in found {
                        out.push(Pole { p: s, res: num(s) / dpoly(s), fold: 2.0 });
                    }
                    return;
                }
                // Companion matrix of the polynomial in s / w_ref (scaled so its
                // coefficients are of one size: the eigenvalues are then accurate).
                let w_ref = (d[0] / d[4]).powf(0.25);
                let e: [f64; 5] = std::array::from_fn(|i| d[i] * w_ref.powi(i as i32) / (d[4] * w_ref.powi(4)));
                #[rustfmt::skip]
                let comp = Matrix4::new(
                    0.0, 0.0, 0.0, -e[0],
                    1.0, 0.0, 0.0, -e[1],
                    0.0, 1.0, 0.0, -e[2],
                    0.0, 0.0, 1.0, -e[3],
                );
                let roots = comp.complex_eigenvalues();
                for r in roots.iter() {
                    let mut s = *r * w_ref;
                    // Two Newton steps polish the eigenvalue to the polynomial's root.
                    for _ in 0..2 {
                        let dp = dpoly(s);
                        if dp.norm() > 0.0 {
                            s -= poly(s) / dp;
                        }
                    }
                    let scale = s.norm().max(1e-300);
                    if s.im > 1e-9 * scale {
                        out.push(Pole { p: s, res: num(s) / dpoly(s), fold: 2.0 });
                    } else if s.im.abs() <= 1e-9 * scale {
                        let s = C64::new(s.re, 0.0);
                        out.push(Pole { p: s, res: C64::new((num(s) / dpoly(s)).re, 0.0), fold: 1.0 });
                    }
                }
                let upper: Vec<C64> = out.iter().map(|p| if p.fold == 2.0 { p.p } else { C64::new(0.0, 0.0) }).collect();
                tracker.seed(&upper);
            }
        }
    }

    /// `H'(0)` [m s / N per unit wavenumber] of the receptance at wavenumber `xi`.
    fn dh0(&self, xi: f64) -> f64 {
        let kr = self.ei * xi.powi(4);
        match self.support {
            RailSupport::OneLayer { k, c } => -c / ((kr + k) * (kr + k)),
            RailSupport::TwoLayer { kp, cp, kb, cb, .. } => {
                let (a0, a1, b0, b1) = (kr + kp, cp, kp + kb, cp + cb);
                let d0 = a0 * b0 - kp * kp;
                let d1 = a0 * b1 + a1 * b0 - 2.0 * kp * cp;
                (b1 * d0 - b0 * d1) / (d0 * d0)
            }
        }
    }

    /// `(1/pi) int_0^inf cos(xi x) H'(0; xi) d xi` [m s/N]: the ramp's asymptotic offset.
    fn ramp_offset(&self, x: f64) -> f64 {
        let x = x.abs();
        let xi_end = 400.0 * self.lambda;
        let h_max = (0.5 * self.lambda).min(if x > 0.0 { PANEL_PHASE / x } else { f64::INFINITY });
        let (mut xs, mut ws) = (Vec::new(), Vec::new());
        let mut a = 0.0;
        while a < xi_end {
            let b = (a + h_max).min(xi_end);
            push_panel(a, b, &mut xs, &mut ws);
            a = b;
        }
        xs.iter().zip(&ws).map(|(&xi, &w)| w * (xi * x).cos() * self.dh0(xi)).sum::<f64>() / std::f64::consts::PI
    }

    fn xi_max(&self, t_min: f64) -> f64 {
        let a = (self.ei / self.m).sqrt();
        self.xi_scale * (40.0 * self.lambda).max(12.0 / (a * t_min).sqrt())
    }

    /// The slowest decay rate `min(-Re p)` [1/s] over the wavenumbers up to `xi_max`.
    fn slowest_decay(&self, xi_max: f64) -> f64 {
        let mut poles = Vec::new();
        let mut tracker = RootTracker::new();
        let mut sigma = f64::INFINITY;
        let n = 400;
        for i in 0..=n {
            // Denser at small wavenumbers, where the slow (foundation) poles are.
            let xi = xi_max * (i as f64 / n as f64).powi(2);
            self.poles_tracked(xi, &mut tracker, &mut poles);
            for p in &poles {
                sigma = sigma.min(-p.p.re);
            }
        }
        sigma.max(0.0)
    }

    /// Largest `|d Im p / d xi|` [rad/s per 1/m] of the non-rail poles over `[lo, hi]`
    /// (sampled at 400 points).
    fn other_branch_slope(&self, lo: f64, hi: f64) -> f64 {
        let mut poles = Vec::new();
        let mut tracker = RootTracker::new();
        let mut freq = |xi: f64, poles: &mut Vec<Pole>| {
            self.poles_tracked(xi, &mut tracker, poles);
            let top = poles.iter().map(|p| p.p.im).fold(f64::NEG_INFINITY, f64::max);
            poles.iter().filter(|p| p.p.im < top).map(|p| p.p.im).fold(0.0, f64::max)
        };
        let n = 400;
        let mut prev = freq(lo, &mut poles);
        let mut slope: f64 = 0.0;
        for i in 1..=n {
            let (x0, x1) = (lo + (hi - lo) * ((i - 1) as f64 / n as f64).powi(2), lo + (hi - lo) * (i as f64 / n as f64).powi(2));
            let f = freq(x1, &mut poles);
            slope = slope.max((f - prev).abs() / (x1 - x0));
            prev = f;
        }
        slope
    }

    /// Quadrature nodes and weights over `[lo, hi]` at distance `x`, with `t_end` the window of the dispersive rail branch (`0` for none)
    /// and `extra_rate` [rad per 1/m] a further phase rate (a non-dispersive branch over its
    /// own window).
    fn nodes_with(&self, x: f64, t_end: f64, extra_rate: f64, lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
        let a = (self.ei / self.m).sqrt();
        let (mut xs, mut ws) = (Vec::new(), Vec::new());
        let mut lo = lo;
        while lo < hi {
            let ph = self.panel_phase;
            let base = x.abs() + extra_rate + 1e-300;
            let mut h = (0.5 * self.lambda).min(ph / (2.0 * a * lo * t_end + base));
            h = h.min(ph / (2.0 * a * (lo + h) * t_end + base));
            let b = (lo + h).min(hi);
            push_panel(lo, b, &mut xs, &mut ws);
            lo = b;
        }
        (xs, ws)
    }

    /// The dynamic terms `(c_step, c_ramp, p)` of every node in `[lo, hi]` and pole at
    /// distance `x`, the quadrature weight, `window(xi)` and `1/pi` folded in.
    fn terms(&self, x: f64, t_end: f64, lo: f64, hi: f64, window: impl Fn(f64) -> f64) -> Vec<(C64, C64, C64)> {
        self.terms_of(x, t_end, 0.0, lo, hi, window, Branch::All)
    }

    /// [`Self::terms`] of the poles of one branch, on nodes resolving a phase rate
    /// `2 a xi t_end + rate0 t_end_other + |x|` (see `sample_impl`).
    #[allow(clippy::too_many_arguments)]
    fn terms_of(&self, x: f64, t_end: f64, extra_rate: f64, lo: f64, hi: f64, window: impl Fn(f64) -> f64, branch: Branch) -> Vec<(C64, C64, C64)> {
        let (xs, ws) = self.nodes_with(x, t_end, extra_rate, lo, hi);
        let mut poles = Vec::new();
        let mut tracker = RootTracker::new();
        let mut terms = Vec::with_capacity(xs.len() * 2);
        for (&xi, &w) in xs.iter().zip(&ws) {
            let g = w * window(xi) * (xi * x).cos() / std::f64::consts::PI;
            if g == 0.0 {
                continue;
            }
            self.poles_tracked(xi, &mut tracker, &mut poles);
            let top = poles.iter().map(|p| p.p.im).fold(f64::NEG_INFINITY, f64::max);
            for p in &poles {
                let is_rail = p.p.im == top && top > 0.0;
                if (branch == Branch::Rail && !is_rail) || (branch == Branch::Other && is_rail) {
                    continue;
                }
                let cs = p.res / p.p * (g * p.fold);
                terms.push((cs, cs / p.p, p.p));
            }
        }
        terms
    }

    /// Step [m/N] and ramp [m s/N] responses at distance `x` [m] at the given times [s]
    /// (each > 0), every term evaluated directly (no recurrence): the pointwise reference
    /// for [`GreensFunction::sample`], and cheap for a few times.
    pub fn evaluate(&self, x: f64, times: &[f64], step: &mut [f64], ramp: &mut [f64]) {
        let t_end = times.iter().cloned().fold(0.0, f64::max);
        let t_min = times.iter().cloned().filter(|t| *t > 0.0).fold(f64::INFINITY, f64::min);
        if !t_min.is_finite() {
            step.fill(0.0);
            ramp.fill(0.0);
            return;
        }
        let terms = self.terms(x, t_end, 0.0, self.xi_max(t_min), |_| 1.0);
        let (s0, r1) = (self.static_line(x), self.ramp_offset(x));
        for (i, &t) in times.iter().enumerate() {
            if t <= 0.0 {
                step[i] = 0.0;
                ramp[i] = 0.0;
                continue;
            }
            let (mut ds, mut dr) = (0.0, 0.0);
            for &(cs, cr, p) in &terms {
                let e = (p * t).exp();
                ds += (cs * e).re;
                dr += (cr * e).re;
            }
            step[i] = s0 + ds;
            ramp[i] = t * s0 + r1 + dr;
        }
    }

    fn sample_impl(&self, x: f64, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        let n = step.len();
        assert!(ramp.len() == n, "sample: step and ramp lengths differ");
        if n == 0 {
            return;
        }
        let xi_max = self.xi_max(dt);
        let sigma = self.slowest_decay(xi_max);
        let n_dyn = if sigma > 0.0 { ((DECAY_LOG / sigma / dt).ceil() as usize + 1).min(n) } else { n };
        let (s0, r1) = (self.static_line(x), self.ramp_offset(x));
        // Two wavenumber bands (see the module doc): [0, 2 xi_c] with the window W, for the
        // whole damped transient, and [xi_c, xi_max] with 1 - W, its dispersive rail branch
        // only until its waves have left (`t_h`); a two-layer support's other (sleeper)
        // branch stays for the whole transient, on nodes resolving its own, slow phase.
        let a = (self.ei / self.m).sqrt();
        let xi_c = SPLIT_LAMBDAS * self.lambda;
        let t_dyn = n_dyn as f64 * dt;
        let split = 2.0 * xi_c < xi_max;
        let (low, high, other, n_high) = if split {
            let t_h = (HIGH_BAND_PHASE / (a * xi_c * xi_c) + x.abs() / (a * xi_c)).min(t_dyn);
            let n_h = ((t_h / dt).ceil() as usize + 1).min(n_dyn);
            let w_low = |xi: f64| 1.0 - smooth_step((xi - xi_c) / xi_c);
            let low = self.terms(x, t_dyn, 0.0, 2.0 * xi_c, w_low);
            let high = self.terms_of(x, n_h as f64 * dt, 0.0, xi_c, xi_max, |xi| 1.0 - w_low(xi), Branch::Rail);
            let other = match self.support {
                RailSupport::OneLayer { .. } => Vec::new(),
                RailSupport::TwoLayer { .. } => {
                    let rate = OTHER_RATE_SAFETY * self.other_branch_slope(xi_c, xi_max) * t_dyn;
                    self.terms_of(x, 0.0, rate, xi_c, xi_max, |xi| 1.0 - w_low(xi), Branch::Other)
                }
            };
            (low, high, other, n_h)
        } else {
            (self.terms(x, t_dyn, 0.0, xi_max, |_| 1.0), Vec::new(), Vec::new(), 0)
        };
        let mut other = Recurrence::new(&other, dt);
        let mut low = Recurrence::new(&low, dt);
        let mut high = Recurrence::new(&high, dt);
        step[0] = 0.0;
        ramp[0] = 0.0;
        for k in 1..n_dyn {
            let (mut ds, mut dr) = low.advance();
            let (os, or) = other.advance();
            ds += os;
            dr += or;
            if k < n_high {
                let (hs, hr) = high.advance();
                ds += hs;
                dr += hr;
            }
            let t = k as f64 * dt;
            step[k] = s0 + ds;
            ramp[k] = t * s0 + r1 + dr;
        }
        for k in n_dyn.max(1)..n {
            step[k] = s0;
            ramp[k] = k as f64 * dt * s0 + r1;
        }
    }
}

/// Which poles of a wavenumber component a set of terms holds: all, the rail's (the highest
/// frequency: dispersive), or the others (a sleeper resonance, overdamped poles).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Branch {
    All,
    Rail,
    Other,
}

/// Margin on the sampled slope of the non-dispersive branch's frequency.
const OTHER_RATE_SAFETY: f64 = 2.0;

/// The high band starts at this many lambda.
const SPLIT_LAMBDAS: f64 = 3.0;
/// The high band is kept until its lowest wavenumber has turned this many radians (plus
/// twice the travel time of its slowest waves to the receiver).
const HIGH_BAND_PHASE: f64 = 80.0;

/// `0` below 0, `1` above 1, `35u^4 - 84u^5 + 70u^6 - 20u^7` between (three continuous
/// derivatives: the windowed bands have no end-point terms).
fn smooth_step(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * u * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)))
}

impl GreensFunction for WavenumberRail {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        self.sample_impl(receiver.x - source.x, dt, step, ramp)
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        Some(self.static_line(receiver.x - source.x))
    }
    fn translation_invariant(&self) -> bool {
        true
    }
}

/// Rail on a one-layer Kelvin-Voigt foundation (see the module doc).
pub type KelvinRail = WavenumberRail;
/// Rail on pads, smeared sleepers and ballast (see the module doc).
pub type TwoLayerRail = WavenumberRail;

impl WavenumberRail {
    /// One layer: EI [N m^2], m [kg/m], k [N/m^2], c [N s/m^2].
    pub fn kelvin(ei: f64, m: f64, k: f64, c: f64) -> Self {
        Self::new(ei, m, RailSupport::OneLayer { k, c })
    }
    /// Two layers: rail EI, m; pad k_p, c_p; sleeper m_s [kg/m]; ballast k_b, c_b.
    #[allow(clippy::too_many_arguments)]
    pub fn two_layer(ei: f64, m: f64, kp: f64, cp: f64, ms: f64, kb: f64, cb: f64) -> Self {
        Self::new(ei, m, RailSupport::TwoLayer { kp, cp, ms, kb, cb })
    }
}
