//! A user-supplied step response on a (distance, time) grid ([`Sampled`]): measured, or
//! computed by another program.
//!
//! Decisions:
//! - The grid is validated once ([`super::greens_spec::validate_sampled`]: distances >= 0
//!   and strictly increasing, dt > 0, finite, causal: every row 0 at t = 0).
//! - Interpolation in distance: linear between the two tabulated distances around the
//!   source-receiver distance `r = |receiver - source|` (horizontal); outside the table the
//!   nearest row is used (clamped: the carrier should keep receivers within
//!   [`Sampled::distance_range`]).
//! - In time, the step response is the piecewise-linear interpolant of the samples, held at
//!   its last value after the last sample (the static limit); the ramp is the exact integral
//!   of that interpolant (piecewise quadratic), so it needs no quadrature and is consistent
//!   with the step at any requested `dt`.
//! - A band limit is what the user declares (`smoothing_time`, the Gaussian's standard
//!   deviation their samples were smoothed by; [`GreensFunction::band_limit`]): the samples
//!   themselves are not analysed. Undeclared, the receivers' ripple rule is not checked.

use super::greens::{GreensFunction, SurfacePoint};

/// A tabulated step response (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    distances: Vec<f64>,
    dt: f64,
    n_t: usize,
    step: Vec<f64>,
    /// The declared band limit [s] (see the module doc).
    band_limit: Option<f64>,
}

impl Sampled {
    /// Distances [m], time step [s] and distance-major step samples [m/N], as validated by
    /// [`super::greens_spec::validate_sampled`].
    pub fn new(distances: Vec<f64>, dt: f64, step: Vec<f64>) -> Self {
        let n_t = step.len() / distances.len().max(1);
        Sampled { distances, dt, n_t, step, band_limit: None }
    }

    /// The same samples declared band-limited by a Gaussian of standard deviation `sigma` [s]
    /// (> 0, validated by the spec), or not (`None`).
    pub fn with_band_limit(mut self, sigma: Option<f64>) -> Self {
        self.band_limit = sigma;
        self
    }

    /// Smallest and largest tabulated distance [m].
    pub fn distance_range(&self) -> (f64, f64) {
        (self.distances[0], *self.distances.last().expect("validated: at least one distance"))
    }

    /// The step samples at distance `r`, linearly interpolated between the rows.
    fn row(&self, r: f64) -> Vec<f64> {
        let d = &self.distances;
        let n_t = self.n_t;
        let i = d.partition_point(|&x| x <= r);
        if i == 0 {
            return self.step[..n_t].to_vec();
        }
        if i == d.len() {
            return self.step[(i - 1) * n_t..i * n_t].to_vec();
        }
        let th = (r - d[i - 1]) / (d[i] - d[i - 1]);
        let (a, b) = (&self.step[(i - 1) * n_t..i * n_t], &self.step[i * n_t..(i + 1) * n_t]);
        a.iter().zip(b).map(|(x, y)| x + th * (y - x)).collect()
    }
}

impl GreensFunction for Sampled {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        assert!(step.len() == ramp.len(), "sample: step and ramp lengths differ");
        let r = (receiver.x - source.x).hypot(receiver.y - source.y);
        let row = self.row(r);
        let (n_t, h) = (self.n_t, self.dt);
        // Cumulative integral at the knots (trapezoids: exact for the linear interpolant).
        let mut cum = vec![0.0; n_t];
        for j in 1..n_t {
            cum[j] = cum[j - 1] + 0.5 * h * (row[j - 1] + row[j]);
        }
        for (k, (s, q)) in step.iter_mut().zip(ramp.iter_mut()).enumerate() {
            let t = k as f64 * dt;
            let u = t / h;
            let j = u.floor() as usize;
            if j + 1 >= n_t {
                let last = row[n_t - 1];
                *s = last;
                *q = cum[n_t - 1] + last * (t - (n_t - 1) as f64 * h);
            } else {
                let f = u - j as f64;
                let slope = row[j + 1] - row[j];
                *s = row[j] + f * slope;
                *q = cum[j] + h * (f * row[j] + 0.5 * f * f * slope);
            }
        }
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        let r = (receiver.x - source.x).hypot(receiver.y - source.y);
        self.row(r).last().copied()
    }
    fn translation_invariant(&self) -> bool {
        true
    }
    fn band_limit(&self) -> Option<f64> {
        self.band_limit
    }
}
