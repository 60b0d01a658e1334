//! The layered soil as the simulation spec holds it (`GreensSpec::LayeredSoil`): its layers
//! and base as plain data, their rules, and the build of the provider
//! (`layered_soil::LayeredSoil`).
//!
//! Decisions:
//! - A layer is given by its shear wave speed and Poisson's ratio (with the density), the
//!   quantities soil surveys report; `c_p > c_s` follows from `0 <= nu <= 0.49` (the rule
//!   names both). Hysteretic damping ratio per layer, default 0.
//! - The table's grid must resolve the band the Gaussian leaves: a time step above
//!   `smoothing_time / 3` or a distance step above `c_s,min smoothing_time / 2` is refused
//!   (the defaults are a quarter of that: `/ 8`, with errors ~1e-5 of the peak, see the tests).

use serde::{Deserialize, Serialize};

use super::greens::GreensFunction;
use super::layer_matrices::{Base, Layer, Material};
use super::layered_soil::{LayeredSoil, LayeredSoilParams};
use crate::error::{require_non_negative, require_positive, CoreError, Result};

pub fn default_duration() -> f64 {
    1.0
}
pub fn default_max_distance() -> f64 {
    60.0
}

/// At most this many layers.
pub const MAX_LAYERS: usize = 200;
/// At most this many FFT points of a table's period.
const MAX_FFT: usize = 1 << 20;

/// One layer of a layered soil, from the surface down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilLayerSpec {
    /// Thickness [m].
    pub thickness: f64,
    /// Shear wave speed c_s [m/s].
    pub shear_wave_speed: f64,
    /// Poisson's ratio nu [-], 0 <= nu <= 0.49.
    pub poisson_ratio: f64,
    /// Mass density rho [kg/m^3].
    pub density: f64,
    /// Hysteretic damping ratio xi [-] (`G* = G (1 + 2 i xi)`), 0 <= xi <= 0.25.
    #[serde(default)]
    pub damping_ratio: f64,
}

/// What lies below the last layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SoilBaseSpec {
    /// A homogeneous elastic half-space.
    HalfSpace {
        /// Shear wave speed c_s [m/s].
        shear_wave_speed: f64,
        /// Poisson's ratio nu [-], 0 <= nu <= 0.49.
        poisson_ratio: f64,
        /// Mass density rho [kg/m^3].
        density: f64,
        /// Hysteretic damping ratio xi [-], 0 <= xi <= 0.25.
        #[serde(default)]
        damping_ratio: f64,
    },
    /// A rigid base (bedrock): zero displacement under the last layer.
    Rigid,
}

/// The fields of `GreensSpec::LayeredSoil` (see there).
#[derive(Debug, Clone, PartialEq)]
pub struct LayeredSoilSpec {
    pub layers: Vec<SoilLayerSpec>,
    pub base: SoilBaseSpec,
    pub smoothing_time: f64,
    pub duration: f64,
    pub max_distance: f64,
    pub distance_step: Option<f64>,
    pub time_step: Option<f64>,
}

/// The rules of one material; `f` makes the dotted field of a name.
fn validate_material(f: &dyn Fn(&str) -> String, c_s: f64, nu: f64, rho: f64, xi: f64) -> Result<Material> {
    require_positive(&f("shear_wave_speed"), c_s)?;
    require_positive(&f("density"), rho)?;
    if !(nu.is_finite() && (0.0..=0.49).contains(&nu)) {
        return Err(CoreError::config(f("poisson_ratio"), nu, "must be in [0, 0.49] (a compressible solid: c_p > c_s)"));
    }
    require_non_negative(&f("damping_ratio"), xi)?;
    if xi > 0.25 {
        return Err(CoreError::config(f("damping_ratio"), xi, "must be at most 0.25 (hysteretic damping ratio)"));
    }
    Ok(Material { shear_wave_speed: c_s, poisson_ratio: nu, density: rho, damping_ratio: xi })
}

impl LayeredSoilSpec {
    /// Every rule; the provider's parameters if they hold. `field` is the provider's.
    pub fn params(&self, field: &str) -> Result<LayeredSoilParams> {
        if self.layers.is_empty() || self.layers.len() > MAX_LAYERS {
            return Err(CoreError::config(format!("{field}.layers"), format!("{} layers", self.layers.len()), format!("needs 1 to {MAX_LAYERS} layers")));
        }
        let mut layers = Vec::with_capacity(self.layers.len());
        for (i, l) in self.layers.iter().enumerate() {
            let f = |n: &str| format!("{field}.layers[{i}].{n}");
            require_positive(&f("thickness"), l.thickness)?;
            let material = validate_material(&f, l.shear_wave_speed, l.poisson_ratio, l.density, l.damping_ratio)?;
            layers.push(Layer { material, thickness: l.thickness });
        }
        let base = match &self.base {
            SoilBaseSpec::HalfSpace { shear_wave_speed, poisson_ratio, density, damping_ratio } => {
                let f = |n: &str| format!("{field}.base.{n}");
                Base::HalfSpace(validate_material(&f, *shear_wave_speed, *poisson_ratio, *density, *damping_ratio)?)
            }
            SoilBaseSpec::Rigid => Base::Rigid,
        };
        let f = |n: &str| format!("{field}.{n}");
        let sigma = self.smoothing_time;
        require_positive(&f("smoothing_time"), sigma)?;
        require_positive(&f("duration"), self.duration)?;
        require_positive(&f("max_distance"), self.max_distance)?;
        let p = LayeredSoilParams {
            layers,
            base,
            smoothing_time: sigma,
            duration: self.duration,
            max_distance: self.max_distance,
            distance_step: self.distance_step,
            time_step: self.time_step,
        };
        let c_s_min = p.layers.iter().map(|l| l.material.shear_wave_speed).chain(match p.base {
            Base::HalfSpace(m) => Some(m.shear_wave_speed),
            Base::Rigid => None,
        });
        let c_s_min = c_s_min.fold(f64::INFINITY, f64::min);
        if let Some(dt) = self.time_step {
            require_positive(&f("time_step"), dt)?;
            if dt > sigma / 3.0 {
                return Err(CoreError::config(
                    f("time_step"),
                    dt,
                    format!("must be at most smoothing_time / 3 = {:.4e} s (the table must resolve the band the Gaussian leaves)", sigma / 3.0),
                ));
            }
        }
        if let Some(dr) = self.distance_step {
            require_positive(&f("distance_step"), dr)?;
            let limit = c_s_min * sigma / 2.0;
            if dr > limit {
                return Err(CoreError::config(
                    f("distance_step"),
                    dr,
                    format!("must be at most c_s,min smoothing_time / 2 = {limit:.4e} m (the table must resolve the shortest wavelength of the band)"),
                ));
            }
        }
        let (dr, _) = p.grid();
        if self.max_distance < 4.0 * dr {
            return Err(CoreError::config(f("max_distance"), self.max_distance, format!("must be at least 4 distance steps ({:.4e} m)", 4.0 * dr)));
        }
        let plan = LayeredSoil::plan(&p);
        if plan.n_fft > MAX_FFT {
            return Err(CoreError::config(
                f("duration"),
                self.duration,
                format!("with time_step {:.4e} s needs {} FFT points, above {MAX_FFT}: shorten the duration or coarsen the time step", p.grid().1, plan.n_fft),
            ));
        }
        Ok(p)
    }

    /// Refuse every invalid value with a `ConfigError` naming `field.<name>`.
    pub fn validate(&self, field: &str) -> Result<()> {
        self.params(field).map(|_| ())
    }

    /// Validate and compute the provider's tables.
    pub fn build(&self, field: &str) -> Result<Box<dyn GreensFunction>> {
        let p = self.params(field)?;
        Ok(Box::new(LayeredSoil::new(&p, field)?))
    }
}
