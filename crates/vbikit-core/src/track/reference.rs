//! The reference path's track: the convolution of the original vehicle–track–soil scheme as
//! written, with the kernel evaluated at the **actual** distance between where each contact is
//! now and where the source contact was at each earlier step (eqs 26–29 of the scheme):
//!
//! ```text
//! u_j(n) = A_j(n) + sum_i B_ji(n) R_i(n)                                   (downward)
//! A_j(n) = sum_i sum_{k=1}^{K-1} w(x_j(n) - x_i(n-k), k; x_i(n-k)) R_i(n-k)
//! B_ji(n) = w(x_j(n) - x_i(n), 0; x_i(n))
//! ```
//!
//! `x_i(m)` comes from each vehicle's own kinematics (any speed history, any entry time), so
//! nothing is Toeplitz and the sum is done directly: `O(K)` per pair and step, `O(N K)` a
//! run (`O(N^2)` for a kernel as long as the run). This is the reference the fast path
//! (`carrier.rs`, Toeplitz kernels for one constant speed) is checked against; it is the only
//! path for speed histories, entry times and vehicles at different speeds on a track.
//!
//! Decisions:
//! - **Same weights as the fast path.** `w(d, k)` is the provider's tabulation of `kernel.rs`
//!   (the same distance grid, cubic interpolation between rows and quadrature: product
//!   integration by default); a provider periodic in the load position (a discretely
//!   supported track) is its phase family of `periodic.rs` with the cubic phase weights of
//!   the source position `x_i(n-k)`. So at one constant speed the two paths differ only in
//!   how the history is summed (the rays of the fast path are these very weights).
//! - **Prehistory.** Before a vehicle's entry (and before `t = 0`) its contact forces are
//!   their initial values and its loads approach along the track at its entry speed (the
//!   speed law's value at 0): `x(t) = x(t0) + v0 (t - t0)`. At `t0 = 0` and constant speed
//!   this is the steady start of the fast path.
//! - Rail lines are grouped by lateral position and do not interact (as in `carrier.rs`).
//! - Memory: the force history of the whole run and every contact's positions over the run
//!   plus the kernel's length are kept (claimed against the budget): the reference is for
//!   checks and moderate runs, not for memory flat in run length.

use serde::{Deserialize, Serialize};

use super::greens::{GreensFunction, SourcePeriod};
use super::kernel::{DistanceTable, Quadrature};
use super::periodic::{phase_weights, Shifted};
use crate::error::Result;

/// Which recurrence a track run uses (`track.method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackMethod {
    /// The fast path: Toeplitz kernels of contacts moving at one constant speed from `t = 0`
    /// (`carrier.rs`; its history engine is `track.engine`).
    #[default]
    Toeplitz,
    /// The scheme as written: the vehicles by central differences with the W matrices, the
    /// history by the direct sum over the actual moving distances (`reference.rs`). Takes
    /// speed histories, entry times and several speeds.
    Reference,
}

/// The weights `w(d, k; x_src)` of the rail provider (see the module doc).
enum Weights {
    Invariant(DistanceTable),
    Periodic { period: SourcePeriod, tables: Vec<DistanceTable> },
}

/// One rail line: its contacts (run indices).
#[derive(Debug, Clone)]
pub struct ReferenceLine {
    pub y: f64,
    pub contacts: Vec<usize>,
}

/// The reference track of a run, prepared once: the weights and the contacts' positions over
/// the run. A run's state is its [`ForceHistory`]; per step [`ReferenceTrack::history`] and
/// [`ReferenceTrack::current`], then [`ForceHistory::push`].
pub struct ReferenceTrack {
    weights: Weights,
    pub lines: Vec<ReferenceLine>,
    /// Line of each contact.
    pub line_of: Vec<usize>,
    n_lags: usize,
    n_c: usize,
    /// `pos[(m + K) * n_c + j]`: position of contact `j` at step `m`, `m = -K .. n_steps + 1`.
    pos: Vec<f64>,
    n_steps: usize,
}

/// A run's contact forces: `f[(m + K) * n_c + j]` for contact `j` at step `m` (the
/// prehistory `m < 0` is the initial forces).
pub struct ForceHistory {
    f: Vec<f64>,
    /// Steps pushed (the next step is `n`).
    n: usize,
    n_c: usize,
}

impl ForceHistory {
    /// The history of a run of `track` starting from `initial_forces` [N].
    pub fn new(track: &ReferenceTrack, initial_forces: &[f64]) -> Self {
        let n_c = initial_forces.len();
        assert_eq!(n_c, track.n_c);
        let mut f = Vec::with_capacity((track.n_steps + 2 + track.n_lags) * n_c);
        for _ in 0..track.n_lags {
            f.extend_from_slice(initial_forces);
        }
        ForceHistory { f, n: 0, n_c }
    }

    /// Append the forces of step `n` [N], one per contact.
    pub fn push(&mut self, forces: &[f64]) {
        debug_assert_eq!(forces.len(), self.n_c);
        self.f.extend_from_slice(forces);
        self.n += 1;
    }

    /// Steps pushed.
    pub fn len(&self) -> usize {
        self.n
    }
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

impl ReferenceTrack {
    /// `positions(j, m)`: contact `j`'s position [m] at step `m` (`m` from `-n_lags` to
    /// `n_steps + 1`); `ys`: its lateral position [m]. `field` names the rail provider in
    /// errors.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        rail: &dyn GreensFunction,
        ys: &[f64],
        positions: &dyn Fn(usize, i64) -> f64,
        n_steps: usize,
        dt: f64,
        n_lags: usize,
        distance_step: f64,
        quadrature: Quadrature,
        field: &str,
    ) -> Result<Self> {
        let n_c = ys.len();
        let period = super::carrier::rail_period(rail, field)?;
        let rows = n_steps + 2 + n_lags;
        crate::validate::claim("duration", n_steps as f64 * dt, "the reference track's positions and force history", 16.0 * rows as f64 * n_c as f64)?;
        let mut pos = vec![0.0; rows * n_c];
        for m in 0..rows {
            for j in 0..n_c {
                pos[m * n_c + j] = positions(j, m as i64 - n_lags as i64);
            }
        }
        let mut lines: Vec<ReferenceLine> = Vec::new();
        let mut line_of = vec![0; n_c];
        for (j, &y) in ys.iter().enumerate() {
            match lines.iter().position(|l| (l.y - y).abs() <= 1e-9 * (1.0 + y.abs())) {
                Some(l) => {
                    lines[l].contacts.push(j);
                    line_of[j] = l;
                }
                None => {
                    line_of[j] = lines.len();
                    lines.push(ReferenceLine { y, contacts: vec![j] });
                }
            }
        }
        // Distances each pair covers: d = D(n) + S(n, k), D = x_j(n) - x_i(n), S = x_i(n) -
        // x_i(n - k); the motion is monotone, so S lies between 0 and its value at the
        // kernel's last lag.
        let at = |m: usize, j: usize| pos[m * n_c + j];
        let mut ranges = Vec::new();
        let last = n_lags.saturating_sub(1);
        for line in &lines {
            for &j in &line.contacts {
                for &i in &line.contacts {
                    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                    for m in n_lags..rows {
                        let d = at(m, j) - at(m, i);
                        let s = at(m, i) - at(m - last, i);
                        lo = lo.min(d + s.min(0.0));
                        hi = hi.max(d + s.max(0.0));
                    }
                    ranges.push((lo, hi));
                }
            }
        }
        let weights = match period {
            None => Weights::Invariant(DistanceTable::new(rail, 0.0, 0.0, &ranges, distance_step, dt, n_lags, quadrature, field)?),
            Some(sp) => {
                let mut tables = Vec::with_capacity(sp.phases);
                for ph in 0..sp.phases {
                    let shifted = Shifted { inner: rail, shift: ph as f64 * sp.period / sp.phases as f64 };
                    tables.push(DistanceTable::new(&shifted, 0.0, 0.0, &ranges, distance_step, dt, n_lags, quadrature, field)?);
                }
                Weights::Periodic { period: sp, tables }
            }
        };
        Ok(ReferenceTrack { weights, lines, line_of, n_lags, n_c, pos, n_steps })
    }

    pub fn n_lags(&self) -> usize {
        self.n_lags
    }

    /// Position of contact `j` at step `m` [m] (`-n_lags <= m <= n_steps + 1`).
    #[inline]
    pub fn position(&self, j: usize, m: i64) -> f64 {
        self.pos[(m + self.n_lags as i64) as usize * self.n_c + j]
    }

    /// Scratch for the phase weights of a periodic provider.
    fn phase_scratch(&self) -> Vec<f64> {
        match &self.weights {
            Weights::Invariant(_) => vec![],
            Weights::Periodic { period, .. } => vec![0.0; period.phases],
        }
    }

    /// `w(d, k; x_src)` [m/N]; `phase`: scratch from [`Self::phase_scratch`].
    #[inline]
    fn weight(&self, d: f64, k: usize, x_src: f64, phase: &mut [f64]) -> f64 {
        match &self.weights {
            Weights::Invariant(t) => t.weight(d, k),
            Weights::Periodic { period, tables } => {
                phase_weights(*period, x_src, phase);
                let mut w = 0.0;
                for (c, t) in phase.iter().zip(tables) {
                    if *c != 0.0 {
                        w += c * t.weight(d, k);
                    }
                }
                w
            }
        }
    }

    /// `out[j] = A_j(n)` for the next step `n` of `h` (the number of steps pushed) [m,
    /// downward]: the direct sum over lags `1 .. K` at the actual distances.
    pub fn history(&self, h: &ForceHistory, out: &mut [f64]) {
        let n = h.n as i64;
        let (nl, k_len, n_c) = (self.n_lags as i64, self.n_lags, self.n_c);
        let mut phase = self.phase_scratch();
        for line in &self.lines {
            for &j in &line.contacts {
                let xj = self.position(j, n);
                let mut acc = 0.0;
                for &i in &line.contacts {
                    for k in 1..k_len {
                        let row = (n - k as i64 + nl) as usize * n_c;
                        let (xi, fi) = (self.pos[row + i], h.f[row + i]);
                        acc += self.weight(xj - xi, k, xi, &mut phase) * fi;
                    }
                }
                out[j] = acc;
            }
        }
    }

    /// `B(n)` for the next step `n` of `h`, row-major `n_c x n_c` (zero across lines) [m/N].
    pub fn current(&self, h: &ForceHistory, b: &mut [f64]) {
        let n = h.n as i64;
        let mut phase = self.phase_scratch();
        b.fill(0.0);
        for line in &self.lines {
            for &j in &line.contacts {
                for &i in &line.contacts {
                    let (xj, xi) = (self.position(j, n), self.position(i, n));
                    b[j * self.n_c + i] = self.weight(xj - xi, 0, xi, &mut phase);
                }
            }
        }
    }

    /// The settling rule of the fast path (`PreparedTrack::settling`) on the self weights at
    /// the run's first positions: the worst relative change over the kernel's last tenth and
    /// its contact.
    pub fn settling(&self) -> (f64, usize) {
        let mut worst = (0.0, 0);
        let k_len = self.n_lags;
        let mut phase = self.phase_scratch();
        for j in 0..self.n_c {
            let x0 = self.position(j, 0);
            let w: Vec<f64> = (0..k_len)
                .map(|k| {
                    let xs = self.position(j, -(k as i64));
                    self.weight(x0 - xs, k, xs, &mut phase)
                })
                .collect();
            let total: f64 = w.iter().sum();
            let last: f64 = w[k_len * 9 / 10..].iter().sum();
            let rel = if total != 0.0 { (last / total).abs() } else { 0.0 };
            if rel > worst.0 {
                worst = (rel, j);
            }
        }
        worst
    }
}
