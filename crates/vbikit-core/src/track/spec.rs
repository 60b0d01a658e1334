//! A run whose carrier is a track known by Green's functions ([`TrackSpec`]): the rail
//! provider, the ground provider and receivers beside the track, and how they are tabulated.
//! Its preparation for a run and the run's time loop (the bridge run's loop with the track as
//! carrier) are in `crate::track_run`, above the coupled step in the module layers.
//!
//! Decisions:
//! - A run has a bridge or a track, not both (a bridge on a track is a later carrier).
//! - The Toeplitz kernels need every contact on a rail line to move at one constant speed
//!   from `t = 0`: every vehicle of a track run has a constant speed, the same value and
//!   direction, and entry time 0. Speed histories and entry times on a track are refused
//!   (not implemented yet: they need the direct sum over a moving distance).
//! - The vehicle's DOFs are measured from its static equilibrium on the track (the track's
//!   steady deflection under the initial forces is in `deflection_under_wheel`, not in the
//!   vehicle's displacement; see `carrier.rs`).

use serde::{Deserialize, Serialize};

use super::carrier::Engine;
use super::greens::GreensFunction;
use super::greens_spec::GreensSpec;
use super::kernel::Quadrature;
use crate::error::{require_finite, require_positive, CoreError, Result};

fn default_kernel_duration() -> f64 {
    0.5
}
fn default_distance_step() -> f64 {
    0.05
}
fn default_ground_duration() -> f64 {
    1.0
}
fn default_receiver_every() -> usize {
    1
}
fn default_receiver_components() -> Vec<String> {
    vec!["z".to_string()]
}

/// A point beside the track where the free field is recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReceiverSpec {
    /// Position along the track [m] (the run's x).
    pub x: f64,
    /// Lateral position [m], positive to the left of +x (the track's rail lines are at the
    /// wheels' lateral positions).
    pub y: f64,
    /// A label for outputs; default `r<index>`.
    #[serde(default)]
    pub name: Option<String>,
}

/// The track as a carrier of the wheels (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// The rail line's response under the wheels (one provider for every rail line).
    pub rail: GreensSpec,
    /// The ground's surface response, for the receivers.
    #[serde(default)]
    pub ground: Option<GreensSpec>,
    #[serde(default)]
    pub receivers: Vec<ReceiverSpec>,
    /// Length of the rail kernels [s]: the response under a moving wheel must have settled
    /// within it (checked).
    #[serde(default = "default_kernel_duration")]
    pub kernel_duration: f64,
    /// Spacing of the distance grid on which the rail provider is sampled [m].
    #[serde(default = "default_distance_step")]
    pub distance_step: f64,
    /// Spacing of the source points that carry the contact forces into the ground [m]; at most
    /// `2 sigma |v|` for a band-limited ground. `None` (the default): that limit, at most
    /// 0.25 m (`receivers::source_spacing`).
    #[serde(default)]
    pub source_spacing: Option<f64>,
    /// Length of the ground kernels [s] (longer than the Rayleigh arrival from the farthest
    /// source point that matters).
    #[serde(default = "default_ground_duration")]
    pub ground_duration: f64,
    /// The receivers are computed every this many time steps (the ground's Green's functions
    /// sampled at that step; the contact forces hat-filtered onto it, see
    /// `receivers::Decimator`): the ground is band-limited far below the track's rate, and
    /// the receivers' cost falls with the square of it.
    #[serde(default = "default_receiver_every")]
    pub receiver_every: usize,
    /// Which components of the free field the receivers record: `["z"]` (vertical, the
    /// default) or `["x", "y", "z"]` (also along the track, `x`, and across it, `y`; needs a
    /// ground provider with a horizontal response, the half-space; costs a second, longer
    /// kernel per source point, `receivers_horizontal.rs`).
    #[serde(default = "default_receiver_components")]
    pub receiver_components: Vec<String>,
    #[serde(default)]
    pub quadrature: Quadrature,
    /// The fast path's history engine (`None`: `fast`); the reference path sums directly and
    /// refuses `fast`.
    #[serde(default)]
    pub engine: Option<Engine>,
    /// Which recurrence: the Toeplitz fast path (default; one constant speed from `t = 0`)
    /// or the scheme as written (`reference`: speed histories, entry times, several speeds;
    /// `O(N K)`, central differences only; `track/reference.rs`). `engine` is the fast path's.
    #[serde(default)]
    pub method: super::reference::TrackMethod,
    /// Split each step's receiver sums across threads (`None`, the default: by the size of
    /// the work, `receivers::parallel_by_size`); the results are bit-identical either way.
    #[serde(default)]
    pub parallel_receivers: Option<bool>,
}

impl TrackSpec {
    /// The rules that need no other part of the run; `field` is `track`.
    pub fn validate(&self, field: &str) -> Result<()> {
        let f = |n: &str| format!("{field}.{n}");
        self.rail.validate(&f("rail"))?;
        if let Some(g) = &self.ground {
            g.validate(&f("ground"))?;
        }
        self.validate_own(field)
    }

    /// The track's own rules, its providers' aside (what a track object checks when it is
    /// made; a provider's, a sampled table's above all, are checked with the run).
    pub fn validate_own(&self, field: &str) -> Result<()> {
        let f = |n: &str| format!("{field}.{n}");
        require_positive(&f("kernel_duration"), self.kernel_duration)?;
        require_positive(&f("distance_step"), self.distance_step)?;
        if let Some(spacing) = self.source_spacing {
            require_positive(&f("source_spacing"), spacing)?;
        }
        require_positive(&f("ground_duration"), self.ground_duration)?;
        if self.receiver_every == 0 {
            return Err(CoreError::config(f("receiver_every"), 0, "must be >= 1"));
        }
        self.horizontal_components(field)?;
        if !self.receivers.is_empty() && self.ground.is_none() {
            return Err(CoreError::config(f("receivers"), format!("{} receivers", self.receivers.len()), "receivers need a ground provider (track.ground)"));
        }
        for (i, r) in self.receivers.iter().enumerate() {
            require_finite(&format!("{field}.receivers[{i}].x"), r.x)?;
            require_finite(&format!("{field}.receivers[{i}].y"), r.y)?;
        }
        Ok(())
    }
}

impl TrackSpec {
    /// Whether the receivers record the horizontal components (`receiver_components` is
    /// `["x", "y", "z"]`, in any order) or not (`["z"]`); any other value is refused.
    pub fn horizontal_components(&self, field: &str) -> Result<bool> {
        let mut c: Vec<&str> = self.receiver_components.iter().map(|s| s.as_str()).collect();
        c.sort_unstable();
        match c.as_slice() {
            ["z"] => Ok(false),
            ["x", "y", "z"] => Ok(true),
            _ => Err(CoreError::config(
                format!("{field}.receiver_components"),
                format!("{:?}", self.receiver_components),
                "must be [\"z\"] (vertical) or [\"x\", \"y\", \"z\"] (also along and across the track): the vertical is always recorded, x and y come together (one radial kernel)",
            )),
        }
    }
}

/// The providers of a track run: built from the spec, or given by a Rust caller
/// (`PreparedModel::with_track_providers`).
pub struct TrackProviders {
    pub rail: Box<dyn GreensFunction>,
    pub ground: Option<Box<dyn GreensFunction>>,
}

impl TrackProviders {
    pub fn from_spec(spec: &TrackSpec, field: &str) -> Result<Self> {
        let rail = spec.rail.build_named(&format!("{field}.rail"))?;
        let ground = match &spec.ground {
            Some(g) => Some(g.build_named(&format!("{field}.ground"))?),
            None => None,
        };
        Ok(TrackProviders { rail, ground })
    }
}
