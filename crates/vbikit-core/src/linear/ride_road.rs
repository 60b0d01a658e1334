//! Roads of the ride study: the energy-harvesting suspension paper's filtered white noise (in `ride.rs`) or an ISO 8608 road
//! (this module), both wheel paths, rear wheels delayed by the wheelbase.
//!
//! ISO 8608: each wheel path is the harmonic synthesis of `excitation::random` (the same one
//! as the `iso8608` profiles of the bridge runs): `n_harmonics` harmonics at midpoint spatial
//! frequencies of `[n_min, n_max]`, amplitudes `sqrt(2 Gd(n) dn)`, phases from
//! `(seed, sample)`; the right path mixes in a second phase stream with coherence `gamma(n)`,
//! so its cross-spectrum with the left path is `gamma(n) Gd(n)`. A wheel at road position
//! `x = v t` (front) or `x = v t - (a + b)` (rear) sees the temporal PSD
//! `G_q(f) = Gd(f / v) / v` [m^2/Hz] for `f / v` in the band, zero outside: this is what the
//! frequency-domain path integrates, so both paths describe the same random process.
//! One realisation is not ergodic across the two paths: both use the same frequencies, so
//! its left/right cross-spectrum at harmonic s is `A_s^2 cos(th_L - th_R)`, not `gamma A_s^2`,
//! however long the record. A single time-domain run can differ from the frequency-domain RMS
//! by a few per cent (up to ~6% on corner deflections in `tests/ride.rs`); average over
//! `sample`s for the expectation.

use serde::{Deserialize, Serialize};

use crate::error::{require_positive, CoreError, Result};
use crate::excitation::psd::{self, Spectrum};
use crate::excitation::random::{harmonic_components, Coherence};
use crate::excitation::roads::{coherence, CoherenceSpec};

fn d_n0() -> f64 {
    psd::ISO_N0
}
fn d_w() -> f64 {
    2.0
}
fn d_n_min() -> f64 {
    0.011
}
fn d_n_max() -> f64 {
    2.83
}
fn d_harm() -> usize {
    1000
}
fn d_coh() -> CoherenceSpec {
    CoherenceSpec::Independent
}

/// The road of a ride study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum RideRoad {
    /// The energy-harvesting suspension paper's shaping filter with the study's `road_roughness`, `cutoff_frequency`,
    /// `coherence` and `seed` (the default).
    /// Tag `filtered_white_noise`; `seed004` is its former name, still read.
    #[default]
    #[serde(alias = "seed004")]
    FilteredWhiteNoise,
    /// ISO 8608 road `Gd(n) = Gd(n0) (n / n0)^-w` [m^3], class A-H or `gd_n0`.
    Iso8608 {
        #[serde(default)]
        class: Option<String>,
        #[serde(default)]
        gd_n0: Option<f64>,
        #[serde(default = "d_n0")]
        n0: f64,
        #[serde(default = "d_w")]
        waviness: f64,
        /// Band [cycle/m], default 0.011..2.83 (ISO 8608).
        #[serde(default = "d_n_min")]
        n_min: f64,
        #[serde(default = "d_n_max")]
        n_max: f64,
        #[serde(default = "d_harm")]
        n_harmonics: usize,
        #[serde(default)]
        seed: u64,
        #[serde(default)]
        sample: u64,
        /// Left/right coherence gamma(n) (cross-spectrum gamma G), default independent.
        #[serde(default = "d_coh")]
        coherence: CoherenceSpec,
    },
}

/// A validated ISO road.
pub struct IsoRoad {
    pub spectrum: Spectrum,
    pub n_min: f64,
    pub n_max: f64,
    pub n_harmonics: usize,
    pub seed: u64,
    pub sample: u64,
    pub coherence: Coherence,
}

impl RideRoad {
    /// The ISO road, validated (None for the energy-harvesting suspension paper's road).
    pub fn iso(&self) -> Result<Option<IsoRoad>> {
        let RideRoad::Iso8608 { class, gd_n0, n0, waviness, n_min, n_max, n_harmonics, seed, sample, coherence: coh } = self else { return Ok(None) };
        let gd = match (class, gd_n0) {
            (_, Some(g)) => {
                if !(g.is_finite() && *g >= 0.0) {
                    return Err(CoreError::config("road.gd_n0", g, "must be finite and >= 0"));
                }
                *g
            }
            (Some(c), None) => psd::iso_class_gd(c, "road.class")?,
            (None, None) => return Err(CoreError::config("road.class", "missing", "give an ISO 8608 class (A-H) or gd_n0")),
        };
        require_positive("road.n0", *n0)?;
        if !waviness.is_finite() {
            return Err(CoreError::config("road.waviness", waviness, "must be finite"));
        }
        require_positive("road.n_min", *n_min)?;
        require_positive("road.n_max", *n_max)?;
        if n_min >= n_max {
            return Err(CoreError::config("road.n_min", n_min, format!("must be < n_max ({n_max})")));
        }
        if *n_harmonics == 0 {
            return Err(CoreError::config("road.n_harmonics", 0, "must be >= 1"));
        }
        // Two wheel paths (left, right) of `n_harmonics` harmonics each, claimed before they are
        // synthesised (see `crate::validate`).
        let bytes = 2.0 * crate::excitation::roads::HARMONIC_BYTES * *n_harmonics as f64;
        crate::validate::claim("road.n_harmonics", n_harmonics, &format!("{n_harmonics} harmonics per wheel path"), bytes)?;
        let c = coherence(coh, &|n: &str| format!("road.{}", n.trim_start_matches("track.")))?;
        Ok(Some(IsoRoad {
            spectrum: Spectrum::Iso8608 { gd_n0: gd, n0: *n0, w: *waviness },
            n_min: *n_min,
            n_max: *n_max,
            n_harmonics: *n_harmonics,
            seed: *seed,
            sample: *sample,
            coherence: c,
        }))
    }
}

impl IsoRoad {
    /// Road under the four wheels (fl, fr, rl, rr) at `t_k = k dt`, row-major `n_t x 4`.
    pub fn paths(&self, speed: f64, wheelbase: f64, dt: f64, n_t: usize) -> Vec<f64> {
        let left = harmonic_components(&self.spectrum, self.n_min, self.n_max, self.n_harmonics, self.seed, self.sample, 0.0, None);
        let right = harmonic_components(&self.spectrum, self.n_min, self.n_max, self.n_harmonics, self.seed, self.sample, 0.0, Some(self.coherence));
        let dx = speed * dt;
        let cols = [left.sample(0.0, dx, n_t), right.sample(0.0, dx, n_t), left.sample(-wheelbase, dx, n_t), right.sample(-wheelbase, dx, n_t)];
        let mut out = vec![0.0; n_t * 4];
        for k in 0..n_t {
            for j in 0..4 {
                out[k * 4 + j] = cols[j][k];
            }
        }
        out
    }

    /// `(G_q(f), gamma)`: one-sided temporal PSD [m^2/Hz] of one wheel path at `f` [Hz] and the
    /// left/right cross-spectrum factor (`S_LR = gamma G_q`).
    pub fn psd(&self, speed: f64, f: f64) -> (f64, f64) {
        let n = f / speed;
        if n < self.n_min || n > self.n_max {
            return (0.0, 0.0);
        }
        (self.spectrum.eval(n) / speed, self.coherence.gamma(n))
    }
}
