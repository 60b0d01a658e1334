//! Deterministic profiles: smooth, sampled (cubic spline), ramp, step, bump, and sums.

use serde::{Deserialize, Serialize};

use crate::Result;

/// A profile as configured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ProfileSpec {
    /// r(x) = 0.
    Smooth,
    /// Samples r(x_i) [m] interpolated by a not-a-knot cubic spline (as MATLAB `spline`).
    /// Either `x` (strictly increasing) or `spacing` (with `x_start`) gives the abscissae.
    Sampled {
        elevation: Vec<f64>,
        #[serde(default)]
        x: Option<Vec<f64>>,
        #[serde(default)]
        spacing: Option<f64>,
        #[serde(default)]
        x_start: f64,
    },
    /// Linear rise of `height` [m] over [start, start + length]; constant after.
    Ramp { start: f64, length: f64, height: f64 },
    /// Jump of `height` [m] at `position` (r' = 0 everywhere: the jump's impulse is not modelled).
    Step { position: f64, height: f64 },
    /// Cosine bump (negative `height`: a pothole) r = h/2 (1 - cos(2 pi (x - start)/length)) on
    /// [start, start + length].
    Bump { start: f64, length: f64, height: f64 },
    /// Sum of profiles.
    Sum { parts: Vec<ProfileSpec> },
}

/// A profile ready to evaluate.
#[derive(Debug, Clone)]
pub struct Profile {
    _todo: (),
}

impl Profile {
    /// Build and validate (`prefix` is the field path, e.g. `profiles[0]`).
    pub fn from_spec(_spec: &ProfileSpec, _prefix: &str) -> Result<Profile> {
        todo!("implemented by the profiles work")
    }
    /// `[r, dr/dx, d2r/dx2]` at `x` [m, -, 1/m].
    pub fn eval(&self, _x: f64) -> [f64; 3] {
        todo!()
    }
    /// The x-range on which the profile is defined (infinite for analytic shapes).
    pub fn domain(&self) -> (f64, f64) {
        todo!()
    }
}
