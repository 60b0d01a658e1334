//! The Green's-function provider as the simulation spec holds it ([`GreensSpec`]): plain data
//! (serde, tagged by `type`), validated with named errors, built into a
//! [`GreensFunction`].
//!
//! Decisions:
//! - One enum for every provider, so a run's track or ground is one spec field and a new
//!   provider is a new variant. Unknown fields are refused (a misspelt parameter must not
//!   silently fall back to a default).
//! - `validate(field)` applies every rule the builders rely on; `build` validates again
//!   (a Rust caller may skip `validate`), so no builder ever sees an invalid value.
//! - Quantities per unit length of track are for the rail line the provider describes (one
//!   rail, or the two-rail pair with summed properties: the provider does not care which).

use serde::{Deserialize, Serialize};

use super::discrete_track::{DiscreteTrack, DiscreteTrackParams};
use super::greens::GreensFunction;
use super::half_space::HalfSpace;
use super::kelvin_rail::WavenumberRail;
use super::layered_soil_spec::{LayeredSoilSpec, SoilBaseSpec, SoilLayerSpec};
use super::sampled::Sampled;
use crate::error::{require_non_negative, require_positive, CoreError, Result};

fn default_n_sleepers() -> usize {
    60
}
fn default_elements_per_bay() -> usize {
    4
}
fn default_positions_per_bay() -> usize {
    4
}

/// A Green's-function provider (see the module doc and each variant).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum GreensSpec {
    /// Euler-Bernoulli rail on a continuous Kelvin-Voigt (Winkler) foundation:
    /// `EI w'''' + m w_tt + c w_t + k w = F delta(x) H(t)`. Translation-invariant.
    KelvinRail {
        /// Rail flexural rigidity EI [N m^2].
        bending_stiffness: f64,
        /// Rail mass per length [kg/m].
        mass_per_length: f64,
        /// Foundation stiffness per length k [N/m^2].
        foundation_stiffness: f64,
        /// Foundation viscous damping per length c [N s/m^2].
        foundation_damping: f64,
    },
    /// Rail on pads on a continuous (smeared) sleeper layer on ballast: per unit length, the
    /// rail (EI, m) on a pad Kelvin-Voigt layer (k_p, c_p) on a sleeper mass m_s on a ballast
    /// Kelvin-Voigt layer (k_b, c_b). Translation-invariant.
    TwoLayerRail {
        /// Rail flexural rigidity EI [N m^2].
        bending_stiffness: f64,
        /// Rail mass per length [kg/m].
        mass_per_length: f64,
        /// Pad stiffness per length k_p [N/m^2].
        pad_stiffness: f64,
        /// Pad viscous damping per length c_p [N s/m^2].
        pad_damping: f64,
        /// Sleeper mass per length m_s [kg/m] (sleeper mass / spacing).
        sleeper_mass: f64,
        /// Ballast stiffness per length k_b [N/m^2].
        ballast_stiffness: f64,
        /// Ballast viscous damping per length c_b [N s/m^2].
        ballast_damping: f64,
    },
    /// Homogeneous elastic half-space, vertical point load on the surface, vertical surface
    /// displacement (Lamb's problem; Pekeris for nu = 1/4, Kausel's closed form for any nu),
    /// the step response smoothed by a Gaussian of standard deviation `smoothing_time`.
    /// Translation-invariant (a function of the horizontal distance).
    HalfSpace {
        /// Shear modulus G [Pa].
        shear_modulus: f64,
        /// Poisson's ratio nu [-], 0 <= nu < 1/2.
        poisson_ratio: f64,
        /// Mass density rho [kg/m^3].
        density: f64,
        /// Standard deviation of the Gaussian that band-limits the step response [s] (a few
        /// ms).
        smoothing_time: f64,
    },
    /// A user-supplied step response on a (distance, time) grid: `step[i n_t + k]` [m/N] at
    /// horizontal distance `distances[i]` [m] and time `k dt` [s]. Translation-invariant.
    Sampled {
        /// Horizontal source-receiver distances [m], >= 0, strictly increasing.
        distances: Vec<f64>,
        /// Time step of the samples [s].
        dt: f64,
        /// Step responses [m/N], distance-major (`distances.len()` rows of `n_t` samples).
        step: Vec<f64>,
        /// The band limit the samples carry, declared by the user: the standard deviation
        /// [s] of the Gaussian they were smoothed by (as the half-space's `smoothing_time`;
        /// not applied here, the samples are used as given), > 0. When declared, the
        /// receivers' source spacing is checked against it (at most `2 sigma |v|`, else a
        /// ripple at `v / spacing` shows in the receivers' velocity and acceleration) and
        /// its limit is the default spacing. When not, no band limit is known: the rule is
        /// not checked and the default spacing is 0.25 m, so a response with content above
        /// about `|v| / (2 spacing)` Hz may show that ripple unchecked.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        smoothing_time: Option<f64>,
    },
    /// A rail (Euler-Bernoulli beam elements) on discrete pads, sleeper masses and ballast
    /// springs at a constant spacing, solved by the crate's own beam elements and Newmark
    /// time integration. Not translation-invariant: the response depends on where the load
    /// stands within a sleeper bay.
    DiscreteTrack {
        /// Rail flexural rigidity EI [N m^2].
        bending_stiffness: f64,
        /// Rail mass per length [kg/m].
        mass_per_length: f64,
        /// Stiffness of one rail pad [N/m].
        pad_stiffness: f64,
        /// Viscous damping of one rail pad [N s/m].
        pad_damping: f64,
        /// Sleeper spacing [m].
        sleeper_spacing: f64,
        /// Mass of one sleeper (the share carried by this rail) [kg].
        sleeper_mass: f64,
        /// Ballast stiffness under one sleeper [N/m].
        ballast_stiffness: f64,
        /// Ballast viscous damping under one sleeper [N s/m].
        ballast_damping: f64,
        /// Number of sleepers of the finite model (its length is this times the spacing).
        #[serde(default = "default_n_sleepers")]
        n_sleepers: usize,
        /// Beam elements per sleeper bay.
        #[serde(default = "default_elements_per_bay")]
        elements_per_bay: usize,
        /// Load positions per bay of the family (the bay's FE nodes are a multiple of them).
        #[serde(default = "default_positions_per_bay")]
        positions_per_bay: usize,
    },
    /// Horizontally layered soil over a homogeneous half-space or a rigid base, vertical
    /// point load on the surface, vertical surface displacement, band-limited by a Gaussian
    /// of standard deviation `smoothing_time` as the half-space (stiffness-matrix method with
    /// a wavenumber integral and the exponential window, tabulated once on a (distance, time)
    /// grid: `track/layered_soil.rs`). Translation-invariant (a function of the distance).
    LayeredSoil {
        /// The layers from the surface down (at least one).
        layers: Vec<SoilLayerSpec>,
        /// What lies below the last layer.
        base: SoilBaseSpec,
        /// Standard deviation of the Gaussian that band-limits the step response [s].
        smoothing_time: f64,
        /// Length of the tabulated response [s] (at least the ground kernels' length).
        #[serde(default = "super::layered_soil_spec::default_duration")]
        duration: f64,
        /// Largest tabulated source-receiver distance [m].
        #[serde(default = "super::layered_soil_spec::default_max_distance")]
        max_distance: f64,
        /// Distance step of the table [m]; default `c_s,min smoothing_time / 8`.
        #[serde(default)]
        distance_step: Option<f64>,
        /// Time step of the table [s]; default `smoothing_time / 8`.
        #[serde(default)]
        time_step: Option<f64>,
    },
}

/// The rail's bending stiffness EI [N m^2] and mass per length [kg/m]: both > 0.
fn require_rail(f: &dyn Fn(&str) -> String, bending_stiffness: f64, mass_per_length: f64) -> Result<()> {
    require_positive(&f("bending_stiffness"), bending_stiffness)?;
    require_positive(&f("mass_per_length"), mass_per_length)
}

/// Pad stiffness and damping, sleeper mass, ballast stiffness and damping of a two-layer
/// support (in that order): stiffnesses and the mass > 0, dampings >= 0.
fn require_two_layer_support(f: &dyn Fn(&str) -> String, [pad_k, pad_c, sleeper_m, ballast_k, ballast_c]: [f64; 5]) -> Result<()> {
    require_positive(&f("pad_stiffness"), pad_k)?;
    require_non_negative(&f("pad_damping"), pad_c)?;
    require_positive(&f("sleeper_mass"), sleeper_m)?;
    require_positive(&f("ballast_stiffness"), ballast_k)?;
    require_non_negative(&f("ballast_damping"), ballast_c)
}

impl GreensSpec {
    /// The variant's name as written in a spec (`type`).
    pub fn type_name(&self) -> &'static str {
        match self {
            GreensSpec::KelvinRail { .. } => "kelvin_rail",
            GreensSpec::TwoLayerRail { .. } => "two_layer_rail",
            GreensSpec::HalfSpace { .. } => "half_space",
            GreensSpec::Sampled { .. } => "sampled",
            GreensSpec::DiscreteTrack { .. } => "discrete_track",
            GreensSpec::LayeredSoil { .. } => "layered_soil",
        }
    }

    /// Refuse every invalid value with a `ConfigError` naming `field.<name>`.
    pub fn validate(&self, field: &str) -> Result<()> {
        let f = |name: &str| format!("{field}.{name}");
        match self {
            GreensSpec::KelvinRail { bending_stiffness, mass_per_length, foundation_stiffness, foundation_damping } => {
                require_rail(&f, *bending_stiffness, *mass_per_length)?;
                require_positive(&f("foundation_stiffness"), *foundation_stiffness)?;
                require_non_negative(&f("foundation_damping"), *foundation_damping)?;
            }
            GreensSpec::TwoLayerRail { bending_stiffness, mass_per_length, pad_stiffness, pad_damping, sleeper_mass, ballast_stiffness, ballast_damping } => {
                require_rail(&f, *bending_stiffness, *mass_per_length)?;
                require_two_layer_support(&f, [*pad_stiffness, *pad_damping, *sleeper_mass, *ballast_stiffness, *ballast_damping])?;
            }
            GreensSpec::HalfSpace { shear_modulus, poisson_ratio, density, smoothing_time } => {
                require_positive(&f("shear_modulus"), *shear_modulus)?;
                require_positive(&f("density"), *density)?;
                require_positive(&f("smoothing_time"), *smoothing_time)?;
                if !(poisson_ratio.is_finite() && (0.0..=0.49).contains(poisson_ratio)) {
                    return Err(CoreError::config(f("poisson_ratio"), poisson_ratio, "must be in [0, 0.49] (the closed form needs a compressible solid)"));
                }
            }
            GreensSpec::Sampled { distances, dt, step, smoothing_time } => {
                validate_sampled(field, distances, *dt, step)?;
                if let Some(sigma) = smoothing_time {
                    require_positive(&f("smoothing_time"), *sigma)?;
                }
            }
            GreensSpec::LayeredSoil { .. } => self.layered_soil_spec().unwrap_or_else(|| unreachable!("matched LayeredSoil")).validate(field)?,
            GreensSpec::DiscreteTrack { .. } => {
                let p = self.discrete_track_params().unwrap_or_else(|| unreachable!("matched DiscreteTrack"));
                let (n_sleepers, elements_per_bay, positions_per_bay) = (&p.n_sleepers, &p.elements_per_bay, &p.positions_per_bay);
                require_rail(&f, p.bending_stiffness, p.mass_per_length)?;
                require_two_layer_support(&f, [p.pad_stiffness, p.pad_damping, p.sleeper_mass, p.ballast_stiffness, p.ballast_damping])?;
                require_positive(&f("sleeper_spacing"), p.sleeper_spacing)?;
                if !(8..=4000).contains(n_sleepers) {
                    return Err(CoreError::config(f("n_sleepers"), n_sleepers, "must be in 8..=4000"));
                }
                if !(1..=64).contains(positions_per_bay) {
                    return Err(CoreError::config(f("positions_per_bay"), positions_per_bay, "must be in 1..=64"));
                }
                if *elements_per_bay == 0 || *elements_per_bay > 256 || elements_per_bay % positions_per_bay != 0 {
                    return Err(CoreError::config(
                        f("elements_per_bay"),
                        elements_per_bay,
                        format!("must be in 1..=256 and a multiple of positions_per_bay = {positions_per_bay} (every family load position is an FE node)"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Validate (fields named under `greens`) and build the provider.
    pub fn build(&self) -> Result<Box<dyn GreensFunction>> {
        self.build_named("greens")
    }

    /// [`Self::build`] with the field prefix of the errors given.
    pub fn build_named(&self, field: &str) -> Result<Box<dyn GreensFunction>> {
        self.validate(field)?;
        Ok(match self {
            GreensSpec::KelvinRail { bending_stiffness, mass_per_length, foundation_stiffness, foundation_damping } => {
                Box::new(WavenumberRail::kelvin(*bending_stiffness, *mass_per_length, *foundation_stiffness, *foundation_damping))
            }
            GreensSpec::TwoLayerRail { bending_stiffness, mass_per_length, pad_stiffness, pad_damping, sleeper_mass, ballast_stiffness, ballast_damping } => {
                Box::new(WavenumberRail::two_layer(
                    *bending_stiffness,
                    *mass_per_length,
                    *pad_stiffness,
                    *pad_damping,
                    *sleeper_mass,
                    *ballast_stiffness,
                    *ballast_damping,
                ))
            }
            GreensSpec::HalfSpace { shear_modulus, poisson_ratio, density, smoothing_time } => {
                Box::new(HalfSpace::new(*shear_modulus, *poisson_ratio, *density, *smoothing_time))
            }
            GreensSpec::Sampled { distances, dt, step, smoothing_time } => {
                Box::new(Sampled::new(distances.clone(), *dt, step.clone()).with_band_limit(*smoothing_time))
            }
            GreensSpec::LayeredSoil { .. } => self.layered_soil_spec().unwrap_or_else(|| unreachable!("matched LayeredSoil")).build(field)?,
            GreensSpec::DiscreteTrack { .. } => {
                Box::new(DiscreteTrack::new(self.discrete_track_params().unwrap_or_else(|| unreachable!("matched DiscreteTrack")))?)
            }
        })
    }

    /// A layered soil's fields (`None` for the other variants).
    pub fn layered_soil_spec(&self) -> Option<LayeredSoilSpec> {
        match self {
            GreensSpec::LayeredSoil { layers, base, smoothing_time, duration, max_distance, distance_step, time_step } => Some(LayeredSoilSpec {
                layers: layers.clone(),
                base: base.clone(),
                smoothing_time: *smoothing_time,
                duration: *duration,
                max_distance: *max_distance,
                distance_step: *distance_step,
                time_step: *time_step,
            }),
            _ => None,
        }
    }

    /// A discretely supported track's parameters (`None` for the other variants).
    pub fn discrete_track_params(&self) -> Option<DiscreteTrackParams> {
        match *self {
            GreensSpec::DiscreteTrack {
                bending_stiffness,
                mass_per_length,
                pad_stiffness,
                pad_damping,
                sleeper_spacing,
                sleeper_mass,
                ballast_stiffness,
                ballast_damping,
                n_sleepers,
                elements_per_bay,
                positions_per_bay,
            } => Some(DiscreteTrackParams {
                bending_stiffness,
                mass_per_length,
                pad_stiffness,
                pad_damping,
                sleeper_spacing,
                sleeper_mass,
                ballast_stiffness,
                ballast_damping,
                n_sleepers,
                elements_per_bay,
                positions_per_bay,
            }),
            _ => None,
        }
    }
}

/// The rules of a sampled step response (see [`GreensSpec::Sampled`]): at least one
/// distance, finite, >= 0 and strictly increasing; `dt` finite and > 0; `distances.len()`
/// rows of at least 2 finite samples; causal (every row 0 at t = 0).
pub fn validate_sampled(field: &str, distances: &[f64], dt: f64, step: &[f64]) -> Result<()> {
    require_positive(&format!("{field}.dt"), dt)?;
    if distances.is_empty() {
        return Err(CoreError::config(format!("{field}.distances"), "[]", "needs at least one distance"));
    }
    for (i, d) in distances.iter().enumerate() {
        require_non_negative(&format!("{field}.distances[{i}]"), *d)?;
        if i > 0 && *d <= distances[i - 1] {
            return Err(CoreError::config(
                format!("{field}.distances[{i}]"),
                d,
                format!("must be > distances[{}] = {} (strictly increasing)", i - 1, distances[i - 1]),
            ));
        }
    }
    let n_d = distances.len();
    if step.len() < 2 * n_d || !step.len().is_multiple_of(n_d) {
        return Err(CoreError::config(
            format!("{field}.step"),
            format!("{} values", step.len()),
            format!("must hold {n_d} rows (one per distance) of the same number (>= 2) of time samples, distance-major"),
        ));
    }
    let n_t = step.len() / n_d;
    for (j, v) in step.iter().enumerate() {
        if !v.is_finite() {
            return Err(CoreError::config(format!("{field}.step[{}][{}]", j / n_t, j % n_t), v, "must be finite"));
        }
    }
    for i in 0..n_d {
        let v = step[i * n_t];
        if v != 0.0 {
            return Err(CoreError::config(format!("{field}.step[{i}][0]"), v, "must be 0 (causal: no response at t = 0 to a step applied at t = 0)"));
        }
    }
    Ok(())
}
