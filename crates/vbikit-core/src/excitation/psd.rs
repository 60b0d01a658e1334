//! Every spectral convention of the road and rail excitations, in one place.
//!
//! **Internal convention**: a [`Spectrum`] returns the *one-sided displacement PSD* `G(n)` in
//! m^3 = m^2 / (cycle/m), as a function of the spatial frequency `n` in cycles/m, with
//! `sigma^2 = int_0^inf G(n) dn`. Every source spectrum is converted to it here, once:
//!
//! - **ISO 8608** (roads): `Gd(n) = Gd(n0) (n/n0)^-w`, n0 = 0.1 cycle/m, w = 2 by default.
//!   Gd(n0) per class is the geometric mean of the class bounds (ISO 8608 table), in m^3:
//!   A 16e-6, B 64e-6, C 256e-6, D 1024e-6, E 4096e-6, F 16384e-6, G 65536e-6, H 262144e-6.
//!   Class k (A = 0) spans [8e-6 4^k, 32e-6 4^k) (class A from 0, class H unbounded above).
//! - **FRA classes 1-6** (Hamid & Yang 1981, as tabulated by Lei & Noda 2002
//!   3.1): `S_v(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))` in cm^2/(rad/m),
//!   k = 0.25, Omega_c = 0.8245 rad/m, A_v [cm^2 rad/m] = 1.2107, 1.0181, 0.6816, 0.5376,
//!   0.2095, 0.0339; taken as one-sided in rad/m (sigma^2 = int_0^inf S_v dOmega), so
//!   `G(n) = 2 pi * 1e-4 * S_v(2 pi n)` (dOmega = 2 pi dn, 1 cm^2 = 1e-4 m^2).
//!   Default band: wavelengths 1.524-304.8 m.
//! - **German low / high disturbance** (ORE B176):
//!   `S_v = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))` in m^2/(rad/m),
//!   Omega_c = 0.8246, Omega_r = 0.0206 rad/m, A_v = 4.032e-7 (low) / 1.080e-6 (high) m rad;
//!   one-sided in rad/m, so `G(n) = 2 pi S_v(2 pi n)`. Default band: wavelengths 1-80 m.
//! - **The eccentric flexible vehicle paper, eq 12**: `S(Omega) = S(Omega0) Omega0^2 / (Omega^2 + Omega_L^2)`. Eq 10 uses
//!   `cos(2 pi Omega x)`, so its Omega is in cycles/m despite the paper's "rad/m" label, and its
//!   amplitudes `sqrt(2 S dOmega)` (eq 11) make S one-sided in the same unit: S is taken as a
//!   G(n) directly (m^3), Omega0 = 1/(2 pi) cycle/m by default.
//! - **The energy-harvesting suspension paper** time-domain road (filtered white noise, [`first_order_filter_psd`]).
//!
//! Harmonic amplitudes from a one-sided PSD are `A = sqrt(2 G(n) dn)` (the eccentric flexible vehicle paper eq 11, the vehicle-track-soil paper
//! eq 17), so that each harmonic carries the power `A^2/2 = G dn` of its band.

use crate::error::{CoreError, Result};

/// ISO 8608 reference spatial frequency [cycle/m].
pub const ISO_N0: f64 = 0.1;
/// ISO 8608 class letters, A (smoothest) to H.
pub const ISO_CLASSES: [&str; 8] = ["A", "B", "C", "D", "E", "F", "G", "H"];
/// FRA A_v [cm^2 rad/m] for classes 1..6.
pub const FRA_AV: [f64; 6] = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339];
/// FRA Omega_c [rad/m] and k.
pub const FRA_OMEGA_C: f64 = 0.8245;
pub const FRA_K: f64 = 0.25;
/// German spectra: Omega_c, Omega_r [rad/m], A_v low/high [m rad].
pub const GERMAN_OMEGA_C: f64 = 0.8246;
pub const GERMAN_OMEGA_R: f64 = 0.0206;
pub const GERMAN_AV_LOW: f64 = 4.032e-7;
pub const GERMAN_AV_HIGH: f64 = 1.080e-6;

/// Gd(n0) [m^3] of an ISO 8608 class letter: the geometric mean of the class bounds,
/// 16e-6 * 4^k for k = 0 (A) .. 7 (H).
pub fn iso_class_gd(class: &str, field: &str) -> Result<f64> {
    let k = ISO_CLASSES
        .iter()
        .position(|c| c.eq_ignore_ascii_case(class))
        .ok_or_else(|| CoreError::config(field, class, "unknown ISO 8608 class (expected one of A-H)"))?;
    Ok(16e-6 * 4f64.powi(k as i32))
}

/// Class bounds [m^3] of ISO 8608 class index k (0 = A): `[8e-6 4^k, 32e-6 4^k)`.
pub fn iso_class_bounds(k: usize) -> (f64, f64) {
    (8e-6 * 4f64.powi(k as i32), 32e-6 * 4f64.powi(k as i32))
}

/// The ISO class letter of a Gd(n0) [m^3] (A below 32e-6, H from 131072e-6 on).
pub fn iso_class_of(gd_n0: f64) -> &'static str {
    let k = ((gd_n0 / 8e-6).log(4.0)).floor();
    let k = if k.is_nan() { 0.0 } else { k.clamp(0.0, 7.0) };
    ISO_CLASSES[k as usize]
}

/// A one-sided displacement PSD G(n) [m^3] of the spatial frequency n [cycle/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spectrum {
    /// ISO 8608: `gd_n0 (n/n0)^-w`.
    Iso8608 { gd_n0: f64, n0: f64, w: f64 },
    /// FRA vertical profile, `av` in cm^2 rad/m (converted in [`Spectrum::eval`]).
    Fra { av: f64 },
    /// German vertical profile, `av` in m rad.
    German { av: f64 },
    /// The eccentric flexible vehicle paper eq 12 in cycles/m: `s0 omega0^2 / (n^2 + omega_l^2)`.
    DeckRoughness { s0: f64, omega0: f64, omega_l: f64 },
}

impl Spectrum {
    /// G(n) [m^3], n in cycle/m.
    pub fn eval(&self, n: f64) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Spectrum::Iso8608 { gd_n0, n0, w } => gd_n0 * (n / n0).powf(-w),
            Spectrum::Fra { av } => {
                let om = 2.0 * PI * n;
                let s_cm2 = FRA_K * av * FRA_OMEGA_C.powi(2) / (om * om * (om * om + FRA_OMEGA_C.powi(2)));
                2.0 * PI * 1e-4 * s_cm2
            }
            Spectrum::German { av } => {
                let om = 2.0 * PI * n;
                2.0 * PI * av * GERMAN_OMEGA_C.powi(2) / ((om * om + GERMAN_OMEGA_R.powi(2)) * (om * om + GERMAN_OMEGA_C.powi(2)))
            }
            Spectrum::DeckRoughness { s0, omega0, omega_l } => s0 * omega0 * omega0 / (n * n + omega_l * omega_l),
        }
    }

    /// `int_{n_min}^{n_max} G(n) dn` [m^2] by composite Simpson on a log grid (a reference
    /// for variance checks, independent of the synthesis grids).
    pub fn band_variance(&self, n_min: f64, n_max: f64) -> f64 {
        let m = 20000; // even; the integrand in u = ln n is smooth, error << 1e-8 relative
        let (a, b) = (n_min.ln(), n_max.ln());
        let h = (b - a) / m as f64;
        let f = |u: f64| {
            let n = u.exp();
            self.eval(n) * n
        };
        let mut s = f(a) + f(b);
        for i in 1..m {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }
}

/// One-sided PSD [m^2/Hz] at frequency f [Hz] of the energy-harvesting suspension paper's filtered white noise
/// `q' = -2 pi f0 q + 2 pi sqrt(g0 v) w(t)`, w unit white noise (E[w(t) w(t+tau)] = delta(tau),
/// two-sided PSD 1): `2 (2 pi)^2 g0 v / ((2 pi f0)^2 + (2 pi f)^2) = 2 g0 v / (f0^2 + f^2)`.
pub fn first_order_filter_psd(g0: f64, speed: f64, f0: f64, f: f64) -> f64 {
    2.0 * g0 * speed / (f0 * f0 + f * f)
}
