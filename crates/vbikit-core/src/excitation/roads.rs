//! Configured random and defect profiles (the random `ProfileSpec` variants) and how
//! they are turned into evaluable profiles.
//!
//! Every random profile becomes either a sampled profile (cubic spline through the synthesised
//! elevations on a grid of `spacing`, over [x_start, x_start + length]) or, for the harmonic
//! method without `spacing`, the analytic harmonic sum with exact r, r', r''. The solver sees
//! ordinary profiles: no special case. Front and rear wheels on the same path index see the
//! same profile at their own positions, so the rear wheel's input is the front's delayed by
//! wheelbase / v (automatic in the space domain).
//!
//! Rules first: [`plan`] holds every rule and memory claim of a random spec and resolves its
//! band and grid; [`synthesize`] computes from the plan, and a part checked on its own
//! (`Profile::check`) stops at it, so checking never synthesises.
//!
//! Two tracks (left/right wheel paths, left/right rails) are two profiles with the same
//! parameters and `track = {side = "right", coherence = ...}` on the right one: the left track
//! uses the phase stream of `(seed, sample)`, the right one mixes it with an independent
//! stream per frequency (`gamma e^{i th1} + sqrt(1 - gamma^2) e^{i th2}`), which gives the
//! cross-spectrum `gamma(n) G(n)`.

use serde::{Deserialize, Serialize};

use super::psd::{self, Spectrum};
use super::random::{self, Coherence, Harmonics};
use crate::error::{require_finite, require_positive, CoreError, Result};

/// Synthesis method.
///
/// The default, `Harmonic`, evaluates the harmonic sum once on a grid (`spacing`, default
/// [`default_spacing`]) and interpolates it with the cubic spline: the same realisation as
/// `HarmonicExact` (same frequencies, amplitudes and phases) to the spline's error, at a cost of
/// `n_harmonics` operations per grid point once instead of per wheel and step (the main job on a
/// 130 m class C road: 52 ms instead of 1.30 s through Python, a loaded 2-core machine).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Harmonic superposition at midpoint frequencies (the eccentric flexible vehicle paper's
    /// eqs 10-11, the vehicle-track-soil paper's eq 17), sampled on a grid and splined.
    #[default]
    Harmonic,
    /// The same harmonic sum evaluated exactly at every wheel position and step, with exact
    /// r' and r'' (no `spacing`; costs `n_harmonics` sines per wheel per step).
    HarmonicExact,
    /// Inverse FFT with random phases (for long profiles; needs `spacing`).
    Fft,
}

/// Grid points per shortest wavelength `1 / n_max` of the default grid of the `Harmonic`
/// method. With 16, the cubic spline reproduces a sinusoid at `n_max` to about 6e-5 in r and
/// 3e-3 in r' (errors O((2 pi / 16)^4) and O((2 pi / 16)^3)), and much better below.
pub const DEFAULT_POINTS_PER_WAVELENGTH: f64 = 16.0;

/// The default spacing [m] of the `Harmonic` method: the largest `length / m` (m whole, so the
/// grid ends exactly at `x_start + length`) not above `1 / (16 n_max)`.
pub fn default_spacing(length: f64, n_max: f64) -> f64 {
    let m = (length * DEFAULT_POINTS_PER_WAVELENGTH * n_max).ceil().max(3.0);
    length / m
}

/// Coherence between the left and right tracks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum CoherenceSpec {
    Identical,
    Independent,
    /// Constant `value` in [0, 1].
    Constant {
        value: f64,
    },
    /// `gamma(n) = exp(-n / n_c)`, n_c [cycle/m] > 0.
    Exponential {
        n_c: f64,
    },
}

/// Which track a profile is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackSpec {
    /// "left" (the phases of the seed, as without `track`) or "right".
    pub side: Side,
    /// Coherence with the left track (right side only); default independent.
    #[serde(default = "default_coherence")]
    pub coherence: CoherenceSpec,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

fn default_coherence() -> CoherenceSpec {
    CoherenceSpec::Independent
}
fn default_n0() -> f64 {
    psd::ISO_N0
}
fn default_w() -> f64 {
    2.0
}
fn default_iso_n_min() -> f64 {
    0.011
}
fn default_iso_n_max() -> f64 {
    2.83
}
fn default_harmonics() -> usize {
    1000
}
fn default_omega0() -> f64 {
    1.0 / (2.0 * std::f64::consts::PI)
}

/// The synthesis grid and random-number parameters shared by all random profiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Synthesis {
    /// Band [cycle/m]; defaults per spectrum.
    #[serde(default)]
    pub n_min: Option<f64>,
    #[serde(default)]
    pub n_max: Option<f64>,
    /// Number of harmonics (harmonic method).
    #[serde(default = "default_harmonics")]
    pub n_harmonics: usize,
    /// Sample spacing [m]; without it the harmonic method uses [`default_spacing`] (the fft
    /// method needs one, the exact harmonic sum takes none).
    #[serde(default)]
    pub spacing: Option<f64>,
    /// Profile length [m] > 0, from `x_start` [m].
    pub length: f64,
    #[serde(default)]
    pub x_start: f64,
    /// Seed and ensemble member (sample k is drawn from (seed, k)).
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub sample: u64,
    #[serde(default)]
    pub method: Method,
    #[serde(default)]
    pub track: Option<TrackSpec>,
}

/// ISO 8608 road: `Gd(n) = Gd(n0) (n/n0)^-w`, Gd(n0) from `class` (A-H) or `gd_n0` [m^3].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Iso8608Spec {
    #[serde(default)]
    pub class: Option<String>,
    #[serde(default)]
    pub gd_n0: Option<f64>,
    #[serde(default = "default_n0")]
    pub n0: f64,
    #[serde(default = "default_w")]
    pub waviness: f64,
    #[serde(flatten)]
    pub synthesis: Synthesis,
}

/// Rail vertical irregularity: FRA class 1-6 or German low/high disturbance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RailSpec {
    /// "fra", "german_low" or "german_high".
    pub spectrum: RailSpectrum,
    /// FRA class 1..6 (FRA only).
    #[serde(default)]
    pub class: Option<u32>,
    #[serde(flatten)]
    pub synthesis: Synthesis,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RailSpectrum {
    Fra,
    GermanLow,
    GermanHigh,
}

/// The eccentric flexible vehicle paper's non-homogeneous deck: eq 12 random part plus the parabolic mean of eq A.2,
/// `h_m(x) = 4 h0 / L^2 (x - x_start)(L - (x - x_start))` over the deck [x_start, x_start + L]
/// (L = `length`), zero outside. Local defects are added with a `sum`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeckRoughnessSpec {
    /// S(Omega0) [m^3].
    pub s_omega0: f64,
    /// Omega0 [cycle/m], default 1/(2 pi).
    #[serde(default = "default_omega0")]
    pub omega0: f64,
    /// Parabolic mean rise h0 [m] at mid-deck (A.2); default 0.
    #[serde(default)]
    pub h0: f64,
    #[serde(flatten)]
    pub synthesis: Synthesis,
}

/// The energy-harvesting suspension paper's time-domain road, sampled every `dt` [s] over `duration` [s] and laid on
/// x = x_start + v t.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FilteredNoiseSpec {
    /// G0 [m^3] (the energy-harvesting suspension paper: 6e-6).
    pub g0: f64,
    /// v [m/s] (the energy-harvesting suspension paper: 20 km/h).
    pub speed: f64,
    /// f0 [Hz] (the energy-harvesting suspension paper: 0.06).
    pub f0: f64,
    pub dt: f64,
    pub duration: f64,
    #[serde(default)]
    pub x_start: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub sample: u64,
}

/// Memory estimates [bytes] for the budget of [`crate::validate`]: a sampled profile holds its
/// samples, the abscissae handed to the spline and the spline's knots, values, coefficients and
/// solver work arrays (about nine f64 per point); the FFT its complex spectrum, output, bin
/// frequencies, phases and the planner's scratch (about six f64 per FFT point); the harmonic
/// sum its frequencies, amplitudes, phases and factors, for two tracks (seven f64 each).
pub const SAMPLED_BYTES_PER_POINT: f64 = 72.0;
pub const FFT_BYTES_PER_POINT: f64 = 48.0;
pub const HARMONIC_BYTES: f64 = 56.0;

/// What a random spec builds into.
pub enum Built {
    Sampled {
        x_start: f64,
        dx: f64,
        r: Vec<f64>,
    },
    /// `parabolic_mean`: `[x_start, length, h0]` of a deck's parabolic mean added to the sum.
    Harmonic {
        h: Harmonics,
        domain: (f64, f64),
        parabolic_mean: Option<[f64; 3]>,
    },
}

/// Validate a coherence spec (`f` prefixes field names for errors).
pub fn coherence(c: &CoherenceSpec, f: &dyn Fn(&str) -> String) -> Result<Coherence> {
    Ok(match *c {
        CoherenceSpec::Identical => Coherence::Identical,
        CoherenceSpec::Independent => Coherence::Independent,
        CoherenceSpec::Constant { value } => {
            if !(0.0..=1.0).contains(&value) {
                return Err(CoreError::config(f("track.coherence.value"), value, "must be in [0, 1]"));
            }
            Coherence::Constant(value)
        }
        CoherenceSpec::Exponential { n_c } => {
            require_positive(&f("track.coherence.n_c"), n_c)?;
            Coherence::Exponential { n_c }
        }
    })
}

/// The synthesis grid a random spec's rules resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Grid {
    /// The exact harmonic sum, evaluated at every wheel position (no grid).
    Exact,
    /// `n` samples every `dx` [m] from `x_start`.
    Sampled { dx: f64, n: usize },
}

/// What the rules of a random spec resolved, before anything is synthesised: the band
/// [cycle/m], the right track's coherence and the grid. [`plan`] makes it (every rule and
/// memory claim), [`synthesize`] computes from it; a check without synthesis
/// ([`super::Profile::check`]) stops at the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    pub n_min: f64,
    pub n_max: f64,
    pub right: Option<Coherence>,
    pub grid: Grid,
}

/// Every rule (and memory claim) of a spectrum with its synthesis parameters: the band, the
/// grid, the method, the coherence of the right track.
pub fn plan(spectrum: &Spectrum, s: &Synthesis, default_band: (f64, f64), prefix: &str) -> Result<Plan> {
    let f = |n: &str| format!("{prefix}.{n}");
    let n_min = s.n_min.unwrap_or(default_band.0);
    let n_max = s.n_max.unwrap_or(default_band.1);
    require_positive(&f("n_min"), n_min)?;
    require_positive(&f("n_max"), n_max)?;
    if n_min >= n_max {
        return Err(CoreError::config(f("n_min"), n_min, format!("must be < n_max ({n_max})")));
    }
    require_positive(&f("length"), s.length)?;
    require_finite(&f("x_start"), s.x_start)?;
    for n in [n_min, n_max] {
        let g = spectrum.eval(n);
        if !(g.is_finite() && g >= 0.0) {
            return Err(CoreError::config(f("n_min"), n, format!("the PSD is not finite and >= 0 on the band (G = {g})")));
        }
    }
    let right = match &s.track {
        Some(TrackSpec { side: Side::Right, coherence: c }) => Some(coherence(c, &f)?),
        Some(TrackSpec { side: Side::Left, coherence: c }) if *c != CoherenceSpec::Independent => {
            return Err(CoreError::config(f("track.coherence"), format!("{c:?}"), "applies to the right track only (the left one is the reference)"));
        }
        _ => None,
    };
    let given = match s.spacing {
        Some(dx) => {
            require_positive(&f("spacing"), dx)?;
            if n_max * 2.0 * dx >= 1.0 {
                return Err(CoreError::config(f("spacing"), dx, format!("cannot resolve the band: needs spacing < 1/(2 n_max) = {} m", 0.5 / n_max)));
            }
            let n_points_f = (s.length / dx + 1e-9).floor() + 1.0;
            crate::validate::claim(
                &f("spacing"),
                dx,
                &format!("the synthesised profile of {n_points_f:.4e} samples (length / spacing)"),
                SAMPLED_BYTES_PER_POINT * n_points_f,
            )?;
            if s.method == Method::Fft {
                let n_fft = n_points_f.log2().ceil().exp2();
                crate::validate::claim(&f("spacing"), dx, &format!("the FFT of {n_fft:.4e} points"), FFT_BYTES_PER_POINT * n_fft)?;
            }
            let n_points = n_points_f as usize;
            if n_points < 4 {
                return Err(CoreError::config(f("spacing"), dx, "gives fewer than 4 samples over the length"));
            }
            Some((dx, n_points))
        }
        None => None,
    };
    let grid = match s.method {
        Method::Harmonic | Method::HarmonicExact => {
            if s.n_harmonics == 0 {
                return Err(CoreError::config(f("n_harmonics"), 0, "must be >= 1"));
            }
            if s.method == Method::HarmonicExact {
                if let Some(dx) = s.spacing {
                    return Err(CoreError::config(
                        f("spacing"),
                        dx,
                        "the exact harmonic sum is evaluated at every wheel position: give no spacing (or method = \"harmonic\")",
                    ));
                }
            }
            crate::validate::claim(&f("n_harmonics"), s.n_harmonics, &format!("{} harmonics", s.n_harmonics), HARMONIC_BYTES * s.n_harmonics as f64)?;
            if s.method == Method::HarmonicExact {
                Grid::Exact
            } else {
                match given {
                    Some((dx, n)) => Grid::Sampled { dx, n },
                    None => {
                        // The default grid: its samples are claimed like a given spacing's.
                        let dx = default_spacing(s.length, n_max);
                        let n_f = (s.length / dx + 1e-9).floor() + 1.0;
                        crate::validate::claim(
                            &f("length"),
                            s.length,
                            &format!("the synthesised profile of {n_f:.4e} samples (default grid)"),
                            SAMPLED_BYTES_PER_POINT * n_f,
                        )?;
                        Grid::Sampled { dx, n: n_f as usize }
                    }
                }
            }
        }
        Method::Fft => {
            let (dx, n) = given.ok_or_else(|| CoreError::config(f("spacing"), "missing", "the fft method needs a spacing"))?;
            // The FFT grid must put bins inside the band: df = 1/(N dx) <= band width.
            let df = 1.0 / (n.next_power_of_two() as f64 * dx);
            if df > n_max - n_min {
                return Err(CoreError::config(f("length"), s.length, format!("too short for the band: the FFT resolution {df} cycle/m exceeds n_max - n_min")));
            }
            Grid::Sampled { dx, n }
        }
    };
    Ok(Plan { n_min, n_max, right, grid })
}

/// Validate ([`plan`]) and synthesise a spectrum with its synthesis parameters.
pub fn synthesize(spectrum: &Spectrum, s: &Synthesis, default_band: (f64, f64), prefix: &str) -> Result<Built> {
    let Plan { n_min, n_max, right, grid } = plan(spectrum, s, default_band, prefix)?;
    match (s.method, grid) {
        (Method::Fft, Grid::Sampled { dx, n }) => {
            Ok(Built::Sampled { x_start: s.x_start, dx, r: random::fft_profile(spectrum, n_min, n_max, dx, n, s.seed, s.sample, right) })
        }
        (_, grid) => {
            crate::interrupt::check()?;
            let h = random::harmonic_components(spectrum, n_min, n_max, s.n_harmonics, s.seed, s.sample, s.x_start, right);
            match grid {
                Grid::Exact => Ok(Built::Harmonic { h, domain: (s.x_start, s.x_start + s.length), parabolic_mean: None }),
                Grid::Sampled { dx, n } => {
                    let r = h.sample(s.x_start, dx, n);
                    // `sample` stops early when an interrupt was requested: its output is then unused.
                    crate::interrupt::check()?;
                    Ok(Built::Sampled { x_start: s.x_start, dx, r })
                }
            }
        }
    }
}

impl Iso8608Spec {
    pub fn spectrum(&self, prefix: &str) -> Result<Spectrum> {
        let f = |n: &str| format!("{prefix}.{n}");
        let gd = match (&self.class, self.gd_n0) {
            (_, Some(g)) => {
                if !(g.is_finite() && g >= 0.0) {
                    return Err(CoreError::config(f("gd_n0"), g, "must be finite and >= 0"));
                }
                g
            }
            (Some(c), None) => psd::iso_class_gd(c, &f("class"))?,
            (None, None) => return Err(CoreError::config(f("class"), "missing", "give an ISO 8608 class (A-H) or gd_n0")),
        };
        require_positive(&f("n0"), self.n0)?;
        require_finite(&f("waviness"), self.waviness)?;
        Ok(Spectrum::Iso8608 { gd_n0: gd, n0: self.n0, w: self.waviness })
    }

    /// Every rule, without synthesising.
    pub fn check(&self, prefix: &str) -> Result<()> {
        plan(&self.spectrum(prefix)?, &self.synthesis, (default_iso_n_min(), default_iso_n_max()), prefix).map(|_| ())
    }

    pub fn build(&self, prefix: &str) -> Result<Built> {
        synthesize(&self.spectrum(prefix)?, &self.synthesis, (default_iso_n_min(), default_iso_n_max()), prefix)
    }
}

impl RailSpec {
    pub fn spectrum(&self, prefix: &str) -> Result<(Spectrum, (f64, f64))> {
        let f = format!("{prefix}.class");
        Ok(match self.spectrum {
            RailSpectrum::Fra => {
                let c = self.class.ok_or_else(|| CoreError::config(&f, "missing", "the FRA spectrum needs a class 1..6"))?;
                if !(1..=6).contains(&c) {
                    return Err(CoreError::config(&f, c, "unknown FRA class (expected 1..6)"));
                }
                (Spectrum::Fra { av: psd::FRA_AV[c as usize - 1] }, (1.0 / 304.8, 1.0 / 1.524))
            }
            RailSpectrum::GermanLow | RailSpectrum::GermanHigh => {
                if let Some(c) = self.class {
                    return Err(CoreError::config(&f, c, "the German spectra have no class (use german_low or german_high)"));
                }
                let av = if self.spectrum == RailSpectrum::GermanLow { psd::GERMAN_AV_LOW } else { psd::GERMAN_AV_HIGH };
                (Spectrum::German { av }, (1.0 / 80.0, 1.0))
            }
        })
    }

    /// Every rule, without synthesising.
    pub fn check(&self, prefix: &str) -> Result<()> {
        let (sp, band) = self.spectrum(prefix)?;
        plan(&sp, &self.synthesis, band, prefix).map(|_| ())
    }

    pub fn build(&self, prefix: &str) -> Result<Built> {
        let (sp, band) = self.spectrum(prefix)?;
        synthesize(&sp, &self.synthesis, band, prefix)
    }
}

impl DeckRoughnessSpec {
    pub fn spectrum(&self, prefix: &str) -> Result<Spectrum> {
        let f = |n: &str| format!("{prefix}.{n}");
        if !(self.s_omega0.is_finite() && self.s_omega0 >= 0.0) {
            return Err(CoreError::config(f("s_omega0"), self.s_omega0, "must be finite and >= 0"));
        }
        require_positive(&f("omega0"), self.omega0)?;
        require_finite(&f("h0"), self.h0)?;
        // Eq 12's Omega_L is the band's lower cut-off.
        let omega_l = self.synthesis.n_min.unwrap_or(0.01);
        Ok(Spectrum::DeckRoughness { s0: self.s_omega0, omega0: self.omega0, omega_l })
    }

    /// Every rule, without synthesising.
    pub fn check(&self, prefix: &str) -> Result<()> {
        let spectrum = self.spectrum(prefix)?;
        plan(&spectrum, &self.synthesis, DECK_BAND, prefix).map(|_| ())
    }

    pub fn build(&self, prefix: &str) -> Result<Built> {
        let mut built = synthesize(&self.spectrum(prefix)?, &self.synthesis, DECK_BAND, prefix)?;
        if self.h0 != 0.0 {
            let (x0, l, h0) = (self.synthesis.x_start, self.synthesis.length, self.h0);
            match &mut built {
                Built::Sampled { x_start, dx, r } => {
                    for (j, v) in r.iter_mut().enumerate() {
                        let xi = *x_start + j as f64 * *dx - x0;
                        *v += 4.0 * h0 / (l * l) * xi * (l - xi);
                    }
                }
                // The exact sum keeps the mean beside it (a sum of the two: its harmonics
                // stay exact, for the semi-analytical solver's closed-form integrals).
                Built::Harmonic { parabolic_mean, .. } => *parabolic_mean = Some([x0, l, h0]),
            }
        }
        Ok(built)
    }
}

/// Default band of the deck roughness [cycle/m]: 0.01-3 (wavelengths 0.33-100 m; the paper
/// gives no values).
const DECK_BAND: (f64, f64) = (0.01, 3.0);

impl FilteredNoiseSpec {
    /// Every rule (and the memory claim): the number of steps of the noise (samples - 1).
    fn n_steps(&self, prefix: &str) -> Result<usize> {
        let f = |n: &str| format!("{prefix}.{n}");
        require_positive(&f("g0"), self.g0)?;
        require_positive(&f("speed"), self.speed)?;
        require_positive(&f("f0"), self.f0)?;
        require_positive(&f("dt"), self.dt)?;
        require_positive(&f("duration"), self.duration)?;
        require_finite(&f("x_start"), self.x_start)?;
        let n_f = (self.duration / self.dt + 1e-9).floor();
        crate::validate::claim(
            &f("duration"),
            self.duration,
            &format!("the noise of {:.4e} samples (duration / dt)", n_f + 1.0),
            SAMPLED_BYTES_PER_POINT * (n_f + 1.0),
        )?;
        let n = n_f as usize;
        if n < 3 {
            return Err(CoreError::config(f("dt"), self.dt, "gives fewer than 4 samples over the duration"));
        }
        Ok(n)
    }

    /// Every rule, without synthesising.
    pub fn check(&self, prefix: &str) -> Result<()> {
        self.n_steps(prefix).map(|_| ())
    }

    pub fn build(&self, prefix: &str) -> Result<Built> {
        let n = self.n_steps(prefix)?;
        let q = random::filtered_white_noise(self.g0, self.speed, self.f0, self.dt, n, self.seed, self.sample);
        crate::interrupt::check()?;
        Ok(Built::Sampled { x_start: self.x_start, dx: self.speed * self.dt, r: q })
    }
}

/// The target one-sided PSD G(n) [m^3] at spatial frequencies `n` [cycle/m] of a random
/// profile spec (the spectrum it is synthesised from; for the filtered white noise, the
/// time PSD at f = n v times v, since G(n) dn = G_t(f) df). `prefix` names fields in errors;
/// a deterministic profile has no target and is refused on `prefix`.
pub fn target_psd(spec: &super::ProfileSpec, n: &[f64], prefix: &str) -> Result<Vec<f64>> {
    use super::ProfileSpec as P;
    let spectrum = match spec {
        P::Iso8608(s) => s.spectrum(prefix)?,
        P::RailIrregularity(s) => s.spectrum(prefix)?.0,
        P::DeckRoughness(s) => s.spectrum(prefix)?,
        P::FilteredWhiteNoise(s) => {
            let v = s.speed;
            return Ok(n.iter().map(|&k| v * psd::first_order_filter_psd(s.g0, v, s.f0, k * v)).collect());
        }
        _ => return Err(CoreError::config(prefix, "deterministic", "only random profiles have a target PSD")),
    };
    Ok(n.iter().map(|&k| spectrum.eval(k)).collect())
}
