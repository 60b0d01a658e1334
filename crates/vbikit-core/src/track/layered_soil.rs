//! A horizontally layered soil (layers over a homogeneous half-space or a rigid base):
//! vertical surface displacement under a vertical surface point load, band-limited in time
//! like the homogeneous half-space ([`LayeredSoil`]).
//!
//! Method: the stiffness-matrix method (exact layer matrices, `layer_matrices.rs`) in the
//! frequency-wavenumber domain, a wavenumber integral per frequency, and an inverse FFT to
//! time with the exponential window (E. Kausel and J. M. Roesset, "Frequency domain analysis
//! of undamped systems", J. Eng. Mech. 118 (1992) 721-734: evaluate at `omega - i eta`,
//! multiply by `exp(eta t)`), tabulated once on the provider's (distance, time) grid.
//!
//! Why not the thin-layer method: its modal sums avoid the wavenumber integral, but a
//! half-space base needs a PML or a deep damped buffer whose sub-layers (h <= lambda_s/10 at
//! the band's top frequency, over a depth of the longest wavelength) make a dense quadratic
//! eigenproblem of several hundred DOFs per frequency; the exact layer matrices are exact for
//! any thickness, take the half-space as it is, and the wavenumber integrals of all distances
//! at once are one matrix product per block of frequencies.
//!
//! Decisions:
//! - **Band limit.** As the half-space provider: the response is the step response smoothed
//!   by a centred Gaussian of standard deviation `smoothing_time` (its spectrum
//!   `exp(-sigma^2 omega^2 / 2)`, analytically continued to the complex frequencies), so the
//!   two providers are comparable sample by sample and the receivers' source-spacing rule
//!   applies unchanged (`band_limit`). Frequencies where the Gaussian is below 1e-12 are
//!   dropped.
//! - **Wavenumber integral.** `u_z(r, omega) = (1/2 pi) int u_z(k, omega) J_0(k r) k dk`.
//!   The large-`k` asymptote of the top material (Boussinesq's `(1 - nu)/(G k)` and its
//!   `k_s^2/k^3` term, regularised, `layer_matrices::Asymptote`) is subtracted and added back
//!   by its exact Hankel transform, so the remainder decays like `k^-5` (and the deeper
//!   layers' part like `exp(-2 k h_1)`). 16-point Gauss-Legendre panels: narrower than the
//!   distance of the poles and branch points from the real axis (`eta / c_p,max`, which the
//!   window sets) up to the largest body wavenumber of the band, and narrower than
//!   `8 / max_distance` (the oscillation of `J_0`) after; truncated at
//!   `K_FACTOR |k_s,min(omega)|` (at least `K_LAYER / h_1`), where the remainder's tail is
//!   below ~1e-7 of the static response.
//! - **Time.** Window `eta T = 10` over the FFT period `T >= 3 (duration + 8 sigma)`: the
//!   wrap-around is damped by `e^-10` and the errors are amplified by at most `e^5` over the
//!   tabulated span. The impulse response is computed delayed by `t_0 = 8 sigma` (the
//!   Gaussian's lead stays inside the period), and the step and ramp responses are its
//!   exact integrals as a band-limited periodic function (division by `i omega` of its real
//!   spectrum, the mean integrated as a linear term), so they need no quadrature in time. The
//!   response must have decayed within the period (the duration must cover the arrivals of
//!   the farthest distance used, as for the half-space's kernels).
//! - **Tables.** `r S(r, t)` and `r R(r, t)` on `r = i dr` (`i = 1 .. n_r`), `t = k dt`
//!   (products with `r` are smooth down to `r -> 0`, where `S ~ 1/r`); between samples the
//!   4-point Lagrange interpolation in distance, then in time (fourth order; the band limit
//!   makes the samples smooth on the default grid `dr = c_s,min sigma / 8`,
//!   `dt = sigma / 8`). After `duration` the step is held at its last value and the ramp
//!   continues linearly (the response is taken as settled, as the sampled provider does).
//!   Beyond `max_distance`, and at `r = 0`, the samples are NaN, which the kernels refuse
//!   naming the distance. Below `dr` the distance interpolation extrapolates.
//! - **Causality.** Before the fastest P arrival `t_P = r / c_p,max` the samples are tapered
//!   to 0 between `t_P - 7 sigma` and `t_P - 4 sigma` (the true band-limited lead is below
//!   `e^-8` of the weak P arrival there; the computed one is the method's noise floor, ~1e-6
//!   of the peak); where `t_P < 4 sigma` a value at `t = 0` below 1e-5 of the row's peak is
//!   removed as a constant offset of the step (and its integral from the ramp).
//! - Hysteretic damping per layer (`layer_matrices::Material`); an undamped profile is
//!   computed exactly as well (the window moves its poles off the real axis).

use nalgebra::DMatrix;
use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

use super::greens::{GreensFunction, SurfacePoint};
use super::half_space::GL16;
use super::layer_matrices::{half_space_compliance, surface_compliance, Asymptote, Base, Layer, Material, C64};
use crate::error::{CoreError, Result};

const PI: f64 = std::f64::consts::PI;
/// `eta T` of the exponential window.
const WINDOW: f64 = 10.0;
/// Frequencies with `sigma omega` above this are dropped (the Gaussian below 1.2e-12).
const SIGMA_OMEGA_MAX: f64 = 7.4;
/// Lead of the delayed impulse response in standard deviations (the Gaussian 1.3e-14 there).
const LEAD: f64 = 8.0;
/// Truncation of the wavenumber integral: `K_FACTOR |k_s,min(omega)|`, at least `K_LAYER / h_1`.
const K_FACTOR: f64 = 14.0;
const K_LAYER: f64 = 25.0;
/// Beyond `K_DEEP / h_1` the layers below the top one do not contribute (`exp(-2 k h_1)`
/// below 1e-30) and the top material's closed-form half-space compliance is used.
const K_DEEP: f64 = 35.0;
/// The method's noise floor relative to a row's peak (the wavenumber truncation's, measured
/// ~1e-6): a step response at t = 0 below it is taken as noise (see the causality taper).
const NOISE: f64 = 1e-5;
/// Frequencies per block of the wavenumber-integral matrix products.
const BLOCK: usize = 16;

/// A layered soil as the provider takes it (validated by `GreensSpec::validate`).
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredSoilParams {
    /// From the surface down; at least one.
    pub layers: Vec<Layer>,
    pub base: Base,
    /// Standard deviation of the band-limiting Gaussian [s].
    pub smoothing_time: f64,
    /// Length of the tabulated responses [s].
    pub duration: f64,
    /// Largest tabulated source-receiver distance [m].
    pub max_distance: f64,
    /// Distance step of the table [m] (`None`: `c_s,min sigma / 8`).
    pub distance_step: Option<f64>,
    /// Time step of the table [s] (`None`: `sigma / 8`).
    pub time_step: Option<f64>,
}

impl LayeredSoilParams {
    fn materials(&self) -> impl Iterator<Item = &Material> {
        self.layers.iter().map(|l| &l.material).chain(match &self.base {
            Base::HalfSpace(m) => Some(m),
            Base::Rigid => None,
        })
    }
    fn c_s_min(&self) -> f64 {
        self.materials().map(|m| m.shear_wave_speed).fold(f64::INFINITY, f64::min)
    }
    fn c_p_max(&self) -> f64 {
        self.materials().map(|m| m.compression_wave_speed()).fold(0.0, f64::max)
    }
    /// The table's distance and time steps [m], [s].
    pub fn grid(&self) -> (f64, f64) {
        let s = self.smoothing_time;
        (self.distance_step.unwrap_or(self.c_s_min() * s / 8.0), self.time_step.unwrap_or(s / 8.0))
    }
}

/// The sizes of a preparation (`LayeredSoil::plan`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayeredPlan {
    /// FFT length and period [s].
    pub n_fft: usize,
    pub period: f64,
    /// Window exponent eta [1/s].
    pub eta: f64,
    /// Frequencies computed (`0 .. n_freq`, spacing `2 pi / period`).
    pub n_freq: usize,
    /// Wavenumber nodes of the widest frequency, and in all (sum over frequencies).
    pub n_k_max: usize,
    pub n_k_total: usize,
    /// Table rows (distances) and samples per row.
    pub n_r: usize,
    pub n_t: usize,
}

/// The layered soil's tabulated response (see the module doc).
#[derive(Debug, Clone)]
pub struct LayeredSoil {
    dr: f64,
    dt: f64,
    n_r: usize,
    n_t: usize,
    sigma: f64,
    /// `r S` and `r R`, row `i - 1` for `r = i dr`, `n_t` samples each.
    rs: Vec<f64>,
    rr: Vec<f64>,
    plan: LayeredPlan,
}

/// Gauss-Legendre nodes and weights of `[a, b]` on panels no wider than `w`, appended.
fn panels(a: f64, b: f64, w: f64, nodes: &mut Vec<(f64, f64)>) {
    if b <= a {
        return;
    }
    let n = ((b - a) / w).ceil().max(1.0) as usize;
    let h = (b - a) / n as f64;
    for p in 0..n {
        let c = a + (p as f64 + 0.5) * h;
        for &(x, wt) in GL16.iter().rev() {
            nodes.push((c - 0.5 * h * x, 0.5 * h * wt));
        }
        for &(x, wt) in &GL16 {
            nodes.push((c + 0.5 * h * x, 0.5 * h * wt));
        }
    }
}

/// The smallest even `2^a 3^b 5^c >= n` (a fast FFT length; a power of two could double the
/// frequencies to compute).
fn smooth_length(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        let mut q = m;
        for f in [2, 3, 5] {
            while q.is_multiple_of(f) {
                q /= f;
            }
        }
        if q == 1 && m.is_multiple_of(2) {
            return m;
        }
        m += 1;
    }
}

/// Weights of the 4-point Lagrange interpolation at `u` on nodes `0, 1, 2, 3`.
#[inline]
fn lagrange4(u: f64) -> [f64; 4] {
    let (a, b, c, d) = (u, u - 1.0, u - 2.0, u - 3.0);
    [-b * c * d / 6.0, a * c * d / 2.0, -a * b * d / 2.0, a * b * c / 6.0]
}

/// The first stencil node and the weights of the 4-point interpolation at position `u`
/// (in grid units) on nodes `lo ..= hi` (at least 4).
#[inline]
fn stencil(u: f64, lo: usize, hi: usize) -> (usize, [f64; 4]) {
    let base = ((u.floor() as i64) - 1).clamp(lo as i64, hi as i64 - 3) as usize;
    (base, lagrange4(u - base as f64))
}

impl LayeredSoil {
    /// The grid sizes a preparation of `p` uses (without computing).
    pub fn plan(p: &LayeredSoilParams) -> LayeredPlan {
        let (dr, dt) = p.grid();
        let sigma = p.smoothing_time;
        let n0 = (LEAD * sigma / dt).ceil() as usize;
        let n_t = (p.duration / dt).ceil() as usize + 4;
        let n_fft = smooth_length(3 * (n0 + n_t)).max(64);
        let period = n_fft as f64 * dt;
        let d_omega = 2.0 * PI / period;
        let n_freq = ((SIGMA_OMEGA_MAX / sigma / d_omega).floor() as usize + 1).min(n_fft / 2);
        let eta = WINDOW / period;
        let n_r = ((p.max_distance / dr).ceil() as usize).max(4);
        let nodes = Self::wavenumbers(p, eta, (n_freq - 1) as f64 * d_omega);
        let k_max = |j: usize| Self::k_max(p, j as f64 * d_omega, eta);
        let count = |j: usize| nodes.partition_point(|&(k, _)| k <= k_max(j));
        let n_k_total = (0..n_freq).map(count).sum();
        LayeredPlan { n_fft, period, eta, n_freq, n_k_max: nodes.len(), n_k_total, n_r, n_t }
    }

    /// Truncation wavenumber [1/m] at frequency `omega` (see the module doc).
    fn k_max(p: &LayeredSoilParams, omega: f64, eta: f64) -> f64 {
        let ks = omega.hypot(eta) / p.c_s_min();
        (K_FACTOR * ks).max(K_LAYER / p.layers[0].thickness)
    }

    /// The wavenumber nodes and weights up to the truncation of the highest frequency.
    fn wavenumbers(p: &LayeredSoilParams, eta: f64, omega_max: f64) -> Vec<(f64, f64)> {
        let k_end = Self::k_max(p, omega_max, eta);
        // Singularities lie below the slowest body wavenumber of the band (Rayleigh-type
        // poles a little above k_s,min).
        let k_sing = (1.3 * omega_max.hypot(eta) / p.c_s_min()).min(k_end);
        let w_fine = (2.0 * eta / p.c_p_max()).min(8.0 / p.max_distance);
        let w_coarse = 8.0 / p.max_distance;
        let mut nodes = Vec::new();
        panels(0.0, k_sing, w_fine, &mut nodes);
        panels(k_sing, k_end, w_coarse, &mut nodes);
        nodes
    }

    /// Compute the tables. `field` names the provider in errors (memory, singular matrices).
    pub fn new(p: &LayeredSoilParams, field: &str) -> Result<Self> {
        let plan = Self::plan(p);
        let LayeredPlan { n_fft, period, eta, n_freq, n_k_max, n_r, n_t, .. } = plan;
        let (dr, dt) = p.grid();
        let sigma = p.smoothing_time;
        let bytes =
            8.0 * (n_k_max as f64 * n_r as f64 + 2.0 * n_freq as f64 * n_r as f64 + 2.0 * n_r as f64 * n_t as f64 + 2.0 * BLOCK as f64 * n_k_max as f64);
        crate::validate::claim(field, format!("{n_r} distances x {n_t} samples, {n_k_max} wavenumbers"), "the layered soil's tables", bytes)?;
        let d_omega = 2.0 * PI / period;
        let nodes = Self::wavenumbers(p, eta, (n_freq - 1) as f64 * d_omega);
        let n_k = nodes.len();
        let radii: Vec<f64> = (1..=n_r).map(|i| i as f64 * dr).collect();
        // Bessel table, column-major n_k x n_r: w_q k_q J_0(k_q r_i) / (2 pi).
        let mut bessel = DMatrix::<f64>::zeros(n_k, n_r);
        bessel.as_mut_slice().par_chunks_mut(n_k).zip(radii.par_iter()).for_each(|(col, &r)| {
            for (c, &(k, w)) in col.iter_mut().zip(&nodes) {
                *c = w * k * libm::j0(k * r) / (2.0 * PI);
            }
        });
        crate::interrupt::check()?;
        let top = p.layers[0];
        let a_reg = |omega: C64| (omega.norm() / top.material.shear_wave_speed) + 1.0 / top.thickness;
        let k_deep = K_DEEP / top.thickness;
        // The frequency-distance spectrum, by blocks of frequencies.
        let blocks: Vec<usize> = (0..n_freq).step_by(BLOCK).collect();
        let spectra: Vec<Result<Vec<C64>>> = blocks
            .par_iter()
            .map(|&j0| {
                let js: Vec<usize> = (j0..(j0 + BLOCK).min(n_freq)).collect();
                let nb = js.len();
                let kb = nodes.partition_point(|&(k, _)| k <= Self::k_max(p, js[nb - 1] as f64 * d_omega, eta));
                let (mut re, mut im) = (DMatrix::<f64>::zeros(nb, kb), DMatrix::<f64>::zeros(nb, kb));
                let mut asym = Vec::with_capacity(nb);
                for (b, &j) in js.iter().enumerate() {
                    let omega = C64::new(j as f64 * d_omega, -eta);
                    let a = Asymptote::new(&top.material, omega, a_reg(omega));
                    let kj = nodes.partition_point(|&(k, _)| k <= Self::k_max(p, j as f64 * d_omega, eta));
                    for (q, &(k, _)) in nodes[..kj].iter().enumerate() {
                        let u = if k > k_deep {
                            half_space_compliance(&top.material, k, omega)
                        } else {
                            surface_compliance(&p.layers, &p.base, k, omega).ok_or_else(|| {
                                CoreError::config(
                                    field,
                                    format!("k = {k} 1/m, omega = {omega} rad/s"),
                                    "singular layer stiffness (a profile the method cannot take)",
                                )
                            })?
                        };
                        let v = u - a.at_k(k);
                        re[(b, q)] = v.re;
                        im[(b, q)] = v.im;
                    }
                    asym.push(a);
                }
                let bk = bessel.rows(0, kb);
                let (ur, ui) = (&re * bk, &im * bk);
                let mut out = vec![C64::new(0.0, 0.0); nb * n_r];
                for b in 0..nb {
                    for (i, &r) in radii.iter().enumerate() {
                        out[b * n_r + i] = C64::new(ur[(b, i)], ui[(b, i)]) + asym[b].at_r(r);
                    }
                }
                Ok(out)
            })
            .collect();
        crate::interrupt::check()?;
        let mut spec = Vec::with_capacity(n_freq * n_r);
        for s in spectra {
            spec.extend(s?);
        }
        // Time: per distance, the delayed band-limited impulse response, then its integrals.
        let n0 = (LEAD * sigma / dt).ceil() as usize;
        let t0 = n0 as f64 * dt;
        let c_p_max = p.c_p_max();
        let mut planner = RealFftPlanner::<f64>::new();
        let (fwd, inv) = (planner.plan_fft_forward(n_fft), planner.plan_fft_inverse(n_fft));
        let filt: Vec<Complex<f64>> = (0..n_freq)
            .map(|j| {
                let w = Complex::new(j as f64 * d_omega, -eta);
                (-(w * w) * (0.5 * sigma * sigma) - Complex::new(0.0, 1.0) * w * t0).exp()
            })
            .collect();
        let rows: Vec<(Vec<f64>, Vec<f64>)> = radii
            .par_iter()
            .enumerate()
            .map(|(i, &r)| {
                let mut buf = vec![Complex::new(0.0, 0.0); n_fft / 2 + 1];
                for j in 0..n_freq {
                    let u = spec[j * n_r + i];
                    buf[j] = filt[j] * Complex::new(u.re, u.im);
                }
                buf[0].im = 0.0;
                let mut g = vec![0.0; n_fft];
                inv.process(&mut buf, &mut g).expect("FFT sizes match");
                // Undo the window over the first half of the period only: the response has
                // decayed there (the duration and the lead fit in it), and after it the
                // window's amplification (up to e^WINDOW at the end) would bring the
                // round-off of the whole spectrum into the integrals' mean.
                for (k, v) in g.iter_mut().enumerate() {
                    *v = if k < n_fft / 2 { *v * (eta * k as f64 * dt).exp() / (n_fft as f64 * dt) } else { 0.0 };
                }
                // The integrals of the band-limited periodic g (see the module doc).
                fwd.process(&mut g, &mut buf).expect("FFT sizes match");
                let mean = buf[0].re / n_fft as f64; // g's mean over the period
                let (mut b1, mut b2) = (buf.clone(), buf);
                b1[0] = Complex::new(0.0, 0.0);
                b2[0] = Complex::new(0.0, 0.0);
                let last = n_fft / 2;
                b1[last] = Complex::new(0.0, 0.0);
                b2[last] = Complex::new(0.0, 0.0);
                for j in 1..last {
                    let iw = Complex::new(0.0, j as f64 * d_omega);
                    b1[j] /= iw * n_fft as f64;
                    b2[j] /= iw * iw * n_fft as f64;
                }
                let (mut p1, mut p2) = (vec![0.0; n_fft], vec![0.0; n_fft]);
                inv.process(&mut b1, &mut p1).expect("FFT sizes match");
                inv.process(&mut b2, &mut p2).expect("FFT sizes match");
                // Both from the delayed origin t' = 0 (t = -t_0): the ramp includes the
                // Gaussian's lead before t = 0, as the half-space provider's `R * phi` does.
                let (mut s, mut q) = (vec![0.0; n_t], vec![0.0; n_t]);
                for k in 0..n_t {
                    let m = k + n0;
                    let tp = m as f64 * dt;
                    s[k] = r * (mean * tp + p1[m] - p1[0]);
                    q[k] = r * (0.5 * mean * tp * tp + p2[m] - p2[0] - tp * p1[0]);
                }
                // Causality: nothing arrives before the fastest P wave, t_P = r / c_p,max;
                // the band-limited response leads it by the Gaussian's tail only, below
                // e^-8 (3e-4) of the weak P arrival 4 sigma ahead of it. The samples there
                // carry the method's noise floor (~1e-6 of the peak, the wavenumber
                // truncation's), which a causality check at t = 0 would refuse: they are
                // tapered to 0 between t_P - 7 sigma and t_P - 4 sigma.
                let t_p = r / c_p_max;
                for k in 0..n_t {
                    let x = ((k as f64 * dt - (t_p - 7.0 * sigma)) / (3.0 * sigma)).clamp(0.0, 1.0);
                    let w = x * x * (3.0 - 2.0 * x);
                    s[k] *= w;
                    q[k] *= w;
                }
                // Closer than 4 sigma c_p,max the taper does not reach t = 0: there a value
                // at t = 0 below NOISE of the row's peak is the noise floor as well (the true
                // lead is far below it unless the P arrival is within ~2 sigma), and it is
                // removed as a constant offset of the step (and its integral from the ramp):
                // a change below the noise floor at every sample.
                let peak = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let (s0, q0) = (s[0], q[0]);
                if s0.abs() <= NOISE * peak {
                    for k in 0..n_t {
                        s[k] -= s0;
                        q[k] -= q0 + s0 * k as f64 * dt;
                    }
                }
                (s, q)
            })
            .collect();
        let mut rs = Vec::with_capacity(n_r * n_t);
        let mut rr = Vec::with_capacity(n_r * n_t);
        for (s, q) in rows {
            rs.extend(s);
            rr.extend(q);
        }
        crate::interrupt::check()?;
        Ok(LayeredSoil { dr, dt, n_r, n_t, sigma, rs, rr, plan })
    }

    /// The sizes of this preparation.
    pub fn plan_used(&self) -> LayeredPlan {
        self.plan
    }
    /// The table's largest distance [m] and duration [s].
    pub fn extent(&self) -> (f64, f64) {
        (self.n_r as f64 * self.dr, (self.n_t - 1) as f64 * self.dt)
    }

    /// The rows of `r S` and `r R` at distance `r`, interpolated, divided by `r`.
    fn rows_at(&self, r: f64) -> (Vec<f64>, Vec<f64>) {
        // Row index i - 1 holds r = i dr: grid position u = r / dr - 1 on nodes 0 .. n_r - 1.
        let (base, w) = stencil(r / self.dr - 1.0, 0, self.n_r - 1);
        let n_t = self.n_t;
        let (mut s, mut q) = (vec![0.0; n_t], vec![0.0; n_t]);
        for (m, wm) in w.iter().enumerate() {
            let row = (base + m) * n_t;
            for k in 0..n_t {
                s[k] += wm * self.rs[row + k];
                q[k] += wm * self.rr[row + k];
            }
        }
        for k in 0..n_t {
            s[k] /= r;
            q[k] /= r;
        }
        (s, q)
    }
}

impl GreensFunction for LayeredSoil {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        assert!(step.len() == ramp.len(), "sample: step and ramp lengths differ");
        let r = (receiver.x - source.x).hypot(receiver.y - source.y);
        if !(r > 0.0 && r <= self.n_r as f64 * self.dr * (1.0 + 1e-12)) {
            step.fill(f64::NAN);
            ramp.fill(f64::NAN);
            return;
        }
        let (s, q) = self.rows_at(r);
        let n_t = self.n_t;
        let t_last = (n_t - 1) as f64 * self.dt;
        for (k, (sv, qv)) in step.iter_mut().zip(ramp.iter_mut()).enumerate() {
            let t = k as f64 * dt;
            if t >= t_last {
                *sv = s[n_t - 1];
                *qv = q[n_t - 1] + s[n_t - 1] * (t - t_last);
            } else {
                let (base, w) = stencil(t / self.dt, 0, n_t - 1);
                *sv = (0..4).map(|m| w[m] * s[base + m]).sum();
                *qv = (0..4).map(|m| w[m] * q[base + m]).sum();
            }
        }
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        let r = (receiver.x - source.x).hypot(receiver.y - source.y);
        (r > 0.0 && r <= self.n_r as f64 * self.dr).then(|| self.rows_at(r).0[self.n_t - 1])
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
}
