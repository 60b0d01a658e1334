//! Closed-form roughness integrals of a harmonic road (the eccentric flexible vehicle paper,
//! eqs 41–45 and its appendix), step by step.
//!
//! A road given as a finite sum of harmonics (the exact harmonic synthesis, `method =
//! "harmonic_exact"`: `r(x) = sum_s A_s cos(k_s (x - x_ref) + theta_s)`) under a wheel moving at
//! constant speed `v` over a step is a sum of `exp(i Omega_s t)` terms, `Omega_s = k_s v`. The
//! road term of the forcing, `b_j(t) (k_j r_j + c_j r_j')` (`system.rs`), is then
//!
//! ```text
//! Re sum_s G_s exp(i Omega_s tau) b_j(tau),   G_s = A_s (k_j + i c_j Omega_s) exp(i psi_s(t0)),
//! ```
//!
//! `tau = t - t0`, `psi_s(t0)` the harmonic's phase under the wheel at the step's start. The
//! load direction `b_j` (the bridge's shape under the wheel and the vehicle DOF it acts on) is
//! taken linear over the step (it is constant off the deck), so each modal equation
//! `v_m' + alpha_m v_m = R_m(t)` receives, exactly,
//!
//! ```text
//! int_0^h exp(-alpha_m (h - tau)) exp(i Omega tau) (y_a + (y_b - y_a) tau / h) dtau
//!     = exp(i Omega h) [ phi1(beta) y_a + phi2(beta) (y_b - y_a) ],   beta = alpha_m + i Omega,
//! ```
//!
//! with the first-order-hold factors `phi1`, `phi2` of `propagate.rs` at `beta` and `y = U^-1 b`.
//! The near-resonant case `beta h -> 0` (`alpha_m ~ -i Omega`: a lightly damped mode driven
//! at its own frequency) takes the factors' series, which tend to `h` and `h / 2`. So the
//! roughness forcing is exact whatever its wavelength: a step no longer has to resolve
//! `wavelength / speed`. What is left is the method's own O(h^2) (the matrices frozen at the
//! midpoint, `b_j` linear), which does not grow with the roughness frequency.
//!
//! Cost: per step and mode one complex division per harmonic and speed, and two complex
//! multiply-adds per harmonic and wheel; while no wheel is on the deck the factors are those
//! of the one decomposition and are cached (per profile, speed and step length).

use nalgebra::Complex;

use crate::excitation::Profile;

type C64 = Complex<f64>;

/// `|beta h|` below which the factors take their series (the closed forms cancel there).
const SERIES_BELOW: f64 = 0.1;

/// A profile's harmonic parts, one entry per harmonic.
#[derive(Debug, Clone)]
pub struct FlatHarmonics {
    /// Wavenumber `2 pi freq` [rad/m], amplitude [m], phase [rad], phase origin [m].
    pub k: Vec<f64>,
    pub amp: Vec<f64>,
    pub phase: Vec<f64>,
    pub x_ref: Vec<f64>,
}

impl FlatHarmonics {
    /// The harmonic parts of `profile`, or `None` when it has none.
    pub fn of(profile: &Profile) -> Option<Self> {
        let parts = profile.harmonic_parts();
        if parts.is_empty() {
            return None;
        }
        let mut f = FlatHarmonics { k: vec![], amp: vec![], phase: vec![], x_ref: vec![] };
        for h in parts {
            for i in 0..h.freq.len() {
                f.k.push(2.0 * std::f64::consts::PI * h.freq[i]);
                f.amp.push(h.amp[i]);
                f.phase.push(h.phase[i]);
                f.x_ref.push(h.x_ref);
            }
        }
        Some(f)
    }

    pub fn len(&self) -> usize {
        self.k.len()
    }

    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }

    /// `G_s` (module doc) for a wheel at `x` [m] moving at `v` [m/s] on a tyre (`kt`, `ct`).
    pub fn amplitudes(&self, x: f64, v: f64, kt: f64, ct: f64, out: &mut Vec<C64>) {
        out.clear();
        for s in 0..self.len() {
            let (sn, cs) = (self.k[s] * (x - self.x_ref[s]) + self.phase[s]).sin_cos();
            out.push(C64::new(kt, ct * self.k[s] * v) * C64::new(cs, sn) * self.amp[s]);
        }
    }
}

/// The factors `exp(i Omega_s h) (phi1 - phi2)` and `exp(i Omega_s h) phi2` of every harmonic
/// and mode (row-major `[s][m]`), for one decomposition, speed and step length.
#[derive(Debug, Clone)]
pub struct HarmonicFactors {
    pub speed: f64,
    pub h: f64,
    n_modes: usize,
    fa: Vec<C64>,
    fb: Vec<C64>,
}

/// `(phi1, phi2) / h` at `x = beta h` (see `propagate.rs`), given `em = exp(-x)`.
#[inline]
fn phi(x: C64, em: C64) -> (C64, C64) {
    if x.norm() < SERIES_BELOW {
        // (1 - e^-x)/x = sum (-x)^k/(k+1)!, (x - 1 + e^-x)/x^2 = sum (-x)^k/(k+2)!.
        let (mut s1, mut s2) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        let mut term = C64::new(1.0, 0.0); // (-x)^k / k!
        for k in 0..12 {
            s1 += term / (k + 1) as f64;
            s2 += term / ((k + 1) * (k + 2)) as f64;
            term *= -x / (k + 1) as f64;
        }
        (s1, s2)
    } else {
        let ix = x.inv();
        ((1.0 - em) * ix, (x - 1.0 + em) * ix * ix)
    }
}

impl HarmonicFactors {
    /// For the eigenvalues `alpha` (and `e_alpha = exp(-alpha h)`), the wavenumbers `k` at
    /// speed `speed` over a step `h`.
    pub fn new(alpha: &[C64], e_alpha: &[C64], k: &[f64], speed: f64, h: f64) -> Self {
        let nm = alpha.len();
        let mut fa = Vec::with_capacity(k.len() * nm);
        let mut fb = Vec::with_capacity(k.len() * nm);
        for &ks in k {
            let omega = ks * speed;
            let (sn, cs) = (omega * h).sin_cos();
            let (eiwh, emiwh) = (C64::new(cs, sn), C64::new(cs, -sn));
            for m in 0..nm {
                let x = (alpha[m] + C64::new(0.0, omega)) * h;
                let (p1, p2) = phi(x, e_alpha[m] * emiwh);
                let w = eiwh * h;
                fa.push(w * (p1 - p2));
                fb.push(w * p2);
            }
        }
        HarmonicFactors { speed, h, n_modes: nm, fa, fb }
    }

    /// Add `sum_s g_s fa[s][m]` to `sa[m]` and `sum_s g_s fb[s][m]` to `sb[m]`.
    pub fn modal_sums(&self, g: &[C64], sa: &mut [C64], sb: &mut [C64]) {
        let nm = self.n_modes;
        for (s, &gs) in g.iter().enumerate() {
            let (ra, rb) = (&self.fa[s * nm..(s + 1) * nm], &self.fb[s * nm..(s + 1) * nm]);
            for m in 0..nm {
                sa[m] += gs * ra[m];
                sb[m] += gs * rb[m];
            }
        }
    }
}

/// One wheel's harmonic road load over a step: its load directions at the step's ends
/// (`b_a`, `b_b`, first-order, real) and its modal sums (`sa` multiplies `U^-1 b_a`, `sb`
/// multiplies `U^-1 b_b`).
#[derive(Debug, Clone)]
pub struct HarmonicLoad {
    pub b_a: nalgebra::DVector<f64>,
    pub b_b: nalgebra::DVector<f64>,
    pub sa: Vec<C64>,
    pub sb: Vec<C64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `int_0^h exp(-alpha (h - tau)) exp(i w tau) (1 - tau/h, tau/h) dtau` by Simpson's rule.
    fn quadrature(alpha: C64, w: f64, h: f64) -> (C64, C64) {
        let n = 20000;
        let (mut a, mut b) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        for i in 0..=n {
            let tau = h * i as f64 / n as f64;
            let wt = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let f = (-alpha * (h - tau)).exp() * C64::new(0.0, w * tau).exp() * (wt * h / (3.0 * n as f64));
            a += f * (1.0 - tau / h);
            b += f * (tau / h);
        }
        (a, b)
    }

    #[test]
    fn factors_are_the_integrals_also_at_resonance() {
        let h = 0.01;
        // Damped, fast, and exactly resonant (alpha = -i w: beta = 0, the series' limit) or
        // just around the series threshold |beta h| = 0.1 on both sides.
        for (alpha, w) in
            [(C64::new(3.0, 40.0), 250.0), (C64::new(0.0, -50.0), 50.0), (C64::new(0.0, -50.0), 50.0 + 9.99), (C64::new(0.0, -50.0), 50.0 + 10.01)]
        {
            let f = HarmonicFactors::new(&[alpha], &[(-alpha * h).exp()], &[w], 1.0, h);
            let (a, b) = quadrature(alpha, w, h);
            let scale = a.norm().max(b.norm());
            assert!((f.fa[0] - a).norm() < 1e-12 * scale && (f.fb[0] - b).norm() < 1e-12 * scale, "alpha {alpha}, w {w}: {} {} vs {a} {b}", f.fa[0], f.fb[0]);
        }
        // At resonance the forcing is exactly in phase with the mode: the factors are h/2 e^{i w h}.
        let f = HarmonicFactors::new(&[C64::new(0.0, -50.0)], &[C64::new(0.0, 50.0 * h).exp()], &[50.0], 1.0, h);
        let half = C64::new(0.0, 50.0 * h).exp() * (0.5 * h);
        assert!((f.fa[0] - half).norm() < 1e-16 && (f.fb[0] - half).norm() < 1e-16);
    }
}
