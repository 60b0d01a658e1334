//! The interface every Green's-function provider implements: the vertical response of a
//! linear, time-invariant, causal surface (a rail on its support, the ground surface) to a
//! vertical unit point force.
//!
//! Decisions:
//! - A provider returns the response to a unit force **step** and to a unit force **ramp**
//!   (`F(t) = t H(t)`, the time integral of the step response), both evaluated exactly by the
//!   provider (closed form, or a quadrature of the provider's own), never by summing samples.
//!   Product integration of the convolution with piecewise-linear forces needs exactly the
//!   ramp response: `u_n = sum_k w_k F_{n-k}` with `w_0 = rho(dt)/dt` and
//!   `w_k = (rho(t_{k+1}) - 2 rho(t_k) + rho(t_{k-1}))/dt`; the step response serves the
//!   rectangle rule of the original recurrence and the static checks. (The impulse response
//!   of a rail rises like `sqrt(t)` and that of the half-space is singular at the Rayleigh
//!   arrival: integrated forms are the ones that can be sampled.)
//! - Responses are sampled over a whole time series at once (`sample`), so a provider that
//!   computes per wavenumber or per frequency does its transform once per point pair.
//! - Points carry a lateral coordinate: the free field beside the track is the same interface
//!   with a receiver off the rail line.
//! - Sign: **downward displacement per unit downward force** [m/N]: a compliance, positive in
//!   the static limit.
//! - Horizontal components: a provider that has them (the half-space) also gives the
//!   **radial** surface displacement under its vertical force, positive away from the source
//!   (`horizontal`, `sample_radial`); the receivers resolve it along and across the track.

/// A point on the surface: `x` along the track [m], `y` lateral [m] (positive to the left of
/// the direction of travel; 0 on the rail line the provider describes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SurfacePoint {
    pub x: f64,
    pub y: f64,
}

/// How the response of a provider that is not translation-invariant depends on the source
/// position: the same after a shift of the source and receiver by `period` [m], exact at the
/// `phases` source positions `q period / phases` (`q = 0 .. phases`) of a period and linear in
/// the source position between them (a discretely supported track: the sleeper spacing and
/// the load positions of its family within a bay).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourcePeriod {
    pub period: f64,
    pub phases: usize,
}

/// A Green's-function provider (see the module doc).
pub trait GreensFunction: Send + Sync {
    /// Fill `step[k]` with the downward displacement [m/N] at `receiver` at `t_k = k dt` after
    /// a unit downward force step applied at `source` at `t = 0`, and `ramp[k]` with the
    /// response to a unit ramp force `F = t H(t)` [m per N/s] (the time integral of the step
    /// response). `k = 0 .. step.len()`; both slices have the same length; causal, so both
    /// are 0 at `k = 0`. `dt` [s] > 0.
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]);
    /// The static limit of the step response [m/N] (the `t -> inf` value), where finite.
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64>;
    /// Whether the response depends on `receiver - source` only (a continuously supported
    /// rail, a homogeneous half-space); `false` for a discretely supported track, whose
    /// response depends on where the load stands within a sleeper bay.
    fn translation_invariant(&self) -> bool;
    /// For a provider that is not translation-invariant, whether (and how) it is periodic in
    /// the source position ([`SourcePeriod`]); `None` (the default) if not periodic, or if
    /// translation-invariant.
    fn source_period(&self) -> Option<SourcePeriod> {
        None
    }
    /// The standard deviation [s] of the Gaussian that band-limits the response in time, for
    /// a provider that is band-limited so (the elastic half-space); `None` (the default)
    /// otherwise. The receivers' source-point spacing is checked against it
    /// (`receivers::source_spacing`).
    fn band_limit(&self) -> Option<f64> {
        None
    }
    /// Whether the response depends on the horizontal distance `|receiver - source|` only
    /// (a homogeneous half-space, a sampled response): source–receiver pairs at one distance
    /// are then sampled once. `false` (the default) otherwise.
    fn isotropic(&self) -> bool {
        false
    }
    /// Whether the provider gives the **horizontal** surface response to its vertical force
    /// ([`Self::sample_radial`]): the elastic half-space does; the rail providers (the rail's
    /// own vertical response) and user-sampled responses do not (`false`, the default), and a
    /// horizontal receiver output asked of them is refused (`ConfigError`).
    fn horizontal(&self) -> bool {
        false
    }
    /// Only for a provider with [`Self::horizontal`]: the **radial** displacement [m/N] at
    /// `receiver`, positive away from `source` (horizontally), after a unit downward force
    /// step at `source` (`step`), and after a unit ramp force (`ramp`), as [`Self::sample`]
    /// (same lengths, causal). The receiver's `x` and `y` components are this times the
    /// direction cosines of `receiver - source`. The default (no horizontal response) fills
    /// NaN, which the sample checks refuse.
    fn sample_radial(&self, _source: SurfacePoint, _receiver: SurfacePoint, _dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        step.fill(f64::NAN);
        ramp.fill(f64::NAN);
    }
}
