//! The horizontal free field at the receivers: the radial surface response of the ground
//! provider (`GreensFunction::sample_radial`) resolved along (`x`) and across (`y`) the track,
//! for the same source points and forces as the vertical field (`receivers.rs`).
//!
//! ```text
//! u_x,R(t_n) = sum_pairs e_x (w_r * F)(t_n),   u_y,R(t_n) = sum_pairs e_y (w_r * F)(t_n)
//! ```
//!
//! with `w_r` the product-integration weights of the pair's radial step/ramp response and
//! `(e_x, e_y) = (x_R - x_s, y_R - y_s) / r` the direction from the source point to the
//! receiver: the source points are fixed, so the direction cosines are constants per pair.
//!
//! Decisions:
//! - **Asked for, not implied.** A run records horizontals only when asked
//!   (`TrackSpec::receiver_components`); a vertical-only run prepares, steps and stores exactly
//!   what it did before (bit-identical, same cost).
//! - **Providers without it.** A ground provider that gives no horizontal response (rail
//!   providers, user-sampled responses) is refused when horizontals are asked, naming the
//!   components field.
//! - **One kernel, two outputs.** The radial kernel of a pair is sampled once per distinct
//!   distance (isotropic providers) and scattered into an interleaved `(x, y)` ring in one
//!   pass, the two cosines applied to the force.
//! - **Long kernels.** The radial response approaches Boussinesq's static value as
//!   `(r / (c_s t))^2`, not abruptly as the vertical one does after the Rayleigh arrival, so
//!   its weights are trimmed only where they vanish (ahead of the P arrival); a run's
//!   horizontal cost grows with `track.ground_duration` (measured in README_BENCH.md), and a
//!   kernel shorter than the approach to static leaves the quasi-static horizontal field off
//!   by `step(T) - static`.
//! - Signs: `x` along the track (the run's x), `y` lateral, positive to the left of +x, as the
//!   receivers' coordinates; the ground is pushed down by the contact forces, and a point
//!   beside a static load moves toward it (Boussinesq).

use rayon::prelude::*;

use super::greens::{GreensFunction, SurfacePoint};
use super::kernel::{check_samples, pair_weights, samples_needed, Quadrature};
use super::receivers::{distinct_pairs, Trimmed};
use crate::error::{CoreError, Result};

/// The radial kernels and direction cosines of a run's receivers, prepared once.
#[derive(Debug, Clone)]
pub struct HorizontalKernels {
    /// Per pair (index as `PreparedReceivers::kernels`).
    pub(crate) kernels: Vec<Trimmed>,
    /// `(e_x, e_y)` per pair.
    pub(crate) dir: Vec<(f64, f64)>,
    /// Lags of the longest kernel.
    pub(crate) reach: usize,
}

/// The pairs' geometry as `PreparedReceivers` lays them out.
pub(crate) struct PairLayout<'a> {
    pub receivers: &'a [SurfacePoint],
    pub lines: &'a [f64],
    pub p_lo: i64,
    pub n_nodes: usize,
    pub spacing: f64,
}

impl PairLayout<'_> {
    fn n_pairs(&self) -> usize {
        self.receivers.len() * self.lines.len() * self.n_nodes
    }
    fn pair(&self, idx: usize) -> (SurfacePoint, SurfacePoint) {
        let nl = self.lines.len() * self.n_nodes;
        let (r, rest) = (idx / nl, idx % nl);
        let (y, node) = (self.lines[rest / self.n_nodes], rest % self.n_nodes);
        (SurfacePoint { x: (self.p_lo + node as i64) as f64 * self.spacing, y }, self.receivers[r])
    }
}

impl HorizontalKernels {
    /// Sample the radial kernels of every pair of `layout` (`dt` [s], `n_lags` lags). `field`
    /// names the ground provider, `cfield` the components option, in errors.
    pub(crate) fn new(
        ground: &dyn GreensFunction,
        layout: &PairLayout<'_>,
        dt: f64,
        n_lags: usize,
        quadrature: Quadrature,
        field: &str,
        cfield: &str,
    ) -> Result<Self> {
        if !ground.horizontal() {
            return Err(CoreError::config(
                cfield,
                "[\"x\", \"y\", \"z\"]",
                format!("the ground provider ({field}) gives no horizontal response (only the elastic half-space does); ask for [\"z\"]"),
            ));
        }
        let n_pairs = layout.n_pairs();
        crate::validate::claim(
            cfield,
            format!("{n_pairs} source-receiver pairs x {n_lags} lags"),
            "the ground's horizontal Green's functions at the receivers",
            8.0 * n_pairs as f64 * n_lags as f64,
        )?;
        let ns = samples_needed(n_lags);
        let pair = |i: usize| layout.pair(i);
        let (jobs, job_of) = distinct_pairs(ground, n_pairs, &pair);
        let sampled: Vec<Result<Trimmed>> = jobs
            .into_par_iter()
            .map_init(
                || (vec![0.0; ns], vec![0.0; ns], vec![0.0; n_lags]),
                |(step, ramp, w), idx| {
                    let (src, rcv) = pair(idx);
                    ground.sample_radial(src, rcv, dt, step, ramp);
                    check_radial(step, ramp, dt, (rcv.x - src.x).hypot(rcv.y - src.y), field)?;
                    pair_weights(step, ramp, dt, quadrature, w);
                    Ok(Trimmed::of(w))
                },
            )
            .collect();
        crate::interrupt::check()?;
        let sampled = sampled.into_iter().collect::<Result<Vec<Trimmed>>>()?;
        let kernels: Vec<Trimmed> = job_of.iter().map(|&j| sampled[j].clone()).collect();
        let dir = (0..n_pairs)
            .map(|i| {
                let (s, r) = pair(i);
                let d = (r.x - s.x).hypot(r.y - s.y);
                ((r.x - s.x) / d, (r.y - s.y) / d)
            })
            .collect();
        let reach = kernels.iter().map(|k| k.start + k.w.len()).max().unwrap_or(0);
        Ok(HorizontalKernels { kernels, dir, reach })
    }

    /// Add the two source points' shares of force `f` at `x` on `line` to receiver `r`'s
    /// interleaved `(x, y)` ring (`ring[2 slot]`, `ring[2 slot + 1]`), applied at step `s`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn scatter_one(&self, layout: (i64, usize, usize, f64), r: usize, ring: &mut [f64], mask: usize, s: usize, line: usize, x: f64, f: f64) {
        let (p_lo, n_nodes, nl, spacing) = layout;
        let u = x / spacing;
        let p = u.floor();
        let eta = u - p;
        let node = (p as i64 - p_lo) as usize;
        for (dn, share) in [(0, 1.0 - eta), (1, eta)] {
            if node + dn >= n_nodes {
                continue;
            }
            let idx = (r * nl + line) * n_nodes + node + dn;
            let k = &self.kernels[idx];
            let c = share * f;
            if c == 0.0 {
                continue;
            }
            let (cx, cy) = (c * self.dir[idx].0, c * self.dir[idx].1);
            let base = s + k.start;
            for (q, w) in k.w.iter().enumerate() {
                let slot = (base + q) & mask;
                ring[2 * slot] += cx * w;
                ring[2 * slot + 1] += cy * w;
            }
        }
    }

    /// Mean multiply-adds of one contact's scatter to one receiver (both source points).
    pub(crate) fn mean_work(&self) -> f64 {
        4.0 * self.kernels.iter().map(|k| k.w.len()).sum::<usize>() as f64 / self.kernels.len().max(1) as f64
    }
}

/// Finite and causal radial samples, else a `ConfigError` naming `field`. Causal to 1e-6 of
/// the response at `t = 0`, not the vertical's 1e-9 (`kernel::check_samples`): the P wave's
/// motion at the surface is mostly horizontal, so the radial response's Gaussian tail ahead
/// of the P arrival is relatively larger (1e-8 of its size 8 m from the load for a 5 ms
/// smoothing and c_p = 260 m/s, against 1e-12 vertically); leaving out that tail before
/// `t = 0` is an error far below the quadrature's, and a value above 1e-6 is a non-causal
/// provider.
fn check_radial(step: &[f64], ramp: &[f64], dt: f64, d: f64, field: &str) -> Result<()> {
    let scale = step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if step[0].abs() <= 1e-6 * scale && ramp[0].abs() <= 1e-6 * scale * dt {
        // Finite: the vertical check with the first sample set aside.
        let (mut s, mut r) = (step.to_vec(), ramp.to_vec());
        s[0] = 0.0;
        r[0] = 0.0;
        return check_samples(&s, &r, dt, d, field);
    }
    check_samples(step, ramp, dt, d, field)
}

/// Velocity and acceleration of `n_c` interleaved columns of `u` (`n_t x n_c`, row-major)
/// by central differences (one-sided at the ends): the one home of the receivers' derivatives
/// (every component, `ReceiverState::finish` too).
pub(crate) fn differences(u: &[f64], n_c: usize, dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n_t = u.len().checked_div(n_c).unwrap_or(0);
    let mut v = vec![0.0; u.len()];
    let mut a = vec![0.0; u.len()];
    if n_t >= 3 {
        for col in 0..n_c {
            let at = |n: usize| u[n * n_c + col];
            for n in 0..n_t {
                let (p, q) = if n == 0 {
                    (0, 1)
                } else if n == n_t - 1 {
                    (n_t - 2, n_t - 1)
                } else {
                    (n - 1, n + 1)
                };
                v[n * n_c + col] = (at(q) - at(p)) / ((q - p) as f64 * dt);
                let c = n.clamp(1, n_t - 2);
                a[n * n_c + col] = (at(c + 1) - 2.0 * at(c) + at(c - 1)) / (dt * dt);
            }
        }
    }
    (v, a)
}

/// Split interleaved `(x, y)` rows (`n_t x n_r x 2`) into the `x` and `y` histories
/// (`n_t x n_r` each).
pub(crate) fn split_xy(h: &[f64]) -> (Vec<f64>, Vec<f64>) {
    (h.iter().step_by(2).copied().collect(), h.iter().skip(1).step_by(2).copied().collect())
}
