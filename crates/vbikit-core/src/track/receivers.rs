//! The free field at receivers beside the track: the contact forces convolved with the ground
//! provider,
//!
//! ```text
//! u_R(t_n) = sum_i sum_m g(x_R - x_i(t_m), y_R - y_i, t_n - t_m) F_i(t_m)
//! ```
//!
//! Moving sources and a fixed receiver do not make a convolution. As in the original scheme,
//! the force of each contact is shared between the two nearest **source points** of its rail
//! line (spacing `l0`, linear shape functions `1 - eta`, `eta`); from each fixed source point
//! to each receiver the response is a convolution with that pair's weights (`kernel.rs`,
//! same quadrature as the track), added step by step into a ring of future displacements.
//!
//! Decisions:
//! - **Vertical always, horizontal when asked.** The vertical field is always recorded; the
//!   horizontal one (`x` along, `y` across the track) when the run asks for it and the ground
//!   provider gives a radial response ([`PreparedReceivers::with_horizontal`],
//!   `receivers_horizontal.rs`: a second kernel per pair, resolved with the pair's fixed
//!   direction cosines). Without it nothing here changes (same work, same numbers).
//! - **Point loads on the ground.** The ground is loaded by the contact forces at the contact
//!   points; the spreading of the load by rail, sleepers or slab is not modelled for the free
//!   field (it matters at short distances only).
//! - **Receivers off the rail lines.** The point-load response is singular under the load; a
//!   receiver closer to a rail line than the source spacing is refused (`ConfigError`).
//! - **Steady start.** Before `t = 0` the contacts carried their initial forces at the run's
//!   speed (as for the track): that prehistory is added before the first step, so the
//!   receivers start in the quasi-static field of the approaching vehicle.
//! - Each pair's weights are trimmed to their non-zero span (a half-space is silent before
//!   the P arrival and static after the Rayleigh one), so a step costs
//!   `2 n_contacts n_receivers` short vector additions.
//! - Velocity and acceleration are the central differences of the displacement history
//!   (one-sided at the ends).
//! - **Source spacing against the band limit.** A contact passing the source points at speed
//!   `v` switches their forces on and off at `v / l0`; with a band-limited ground (a Gaussian
//!   of standard deviation `sigma`) that spurious content is attenuated by
//!   `exp(-(2 pi sigma v / l0)^2 / 2)`. The spacing must make it negligible: `l0 <= 2 sigma |v|`
//!   (e.g. 0.1 m at 40 km/h with `sigma` = 5 ms), where the ripple at `v / l0` is attenuated to
//!   `exp(-pi^2 / 2)` = 0.72 % of its amplitude without the band limit; a coarser spacing is
//!   refused before computing ([`source_spacing`], a `ConfigError` on
//!   `track.source_spacing` naming the limit), and a track that gives no spacing takes the
//!   limit (at most 0.25 m), so that a default is never refused. A ground provider without a declared Gaussian
//!   band limit (`GreensFunction::band_limit`: user-sampled responses declare theirs with
//!   `smoothing_time`, optional) is not checked. A
//!   moving-source integration inside the provider would remove the rule (not built).

use rayon::prelude::*;

use super::greens::{GreensFunction, SurfacePoint};
use super::kernel::{check_samples, pair_weights, samples_needed, Quadrature};
use super::receivers_horizontal::{differences, split_xy, HorizontalKernels, PairLayout};
use crate::error::{CoreError, Result};

/// Source-point spacing [m] taken when a track gives none and the rule below allows more.
pub const DEFAULT_SOURCE_SPACING: f64 = 0.25;

/// The source-point spacing of a run [m], and its rule (the module doc): a given `spacing`
/// must be at most `2 sigma |v|`, with `sigma` [s] the ground's Gaussian band limit and
/// `v_max` [m/s] the fastest speed of a contact in the run (no rule for a standing load, nor
/// for a ground without a declared band limit). Without a given spacing the run takes the
/// rule's limit, at most [`DEFAULT_SOURCE_SPACING`]: a default must never be refused, and
/// the limit keeps the ripple at `v / spacing` at its documented level (`exp(-pi^2 / 2)`).
/// `field` names the spacing, `gfield` the ground provider, in the error.
pub fn source_spacing(ground: &dyn GreensFunction, spacing: Option<f64>, v_max: f64, field: &str, gfield: &str) -> Result<f64> {
    let limit = ground.band_limit().filter(|_| v_max > 0.0).map(|sigma| (sigma, 2.0 * sigma * v_max));
    let Some(spacing) = spacing else {
        return Ok(limit.map_or(DEFAULT_SOURCE_SPACING, |(_, l)| l.min(DEFAULT_SOURCE_SPACING)));
    };
    if let Some((sigma, limit)) = limit {
        if spacing > limit * (1.0 + 1e-9) {
            return Err(CoreError::config(
                field,
                spacing,
                format!(
                    "must be at most 2 sigma |v| = {limit:.4e} m ({gfield} band-limited by a Gaussian of sigma = {sigma} s, contacts at up to {v_max} m/s): a coarser spacing shows a ripple at v / spacing = {:.1} Hz in the receivers' velocity and acceleration; leave it out to take the limit",
                    v_max / spacing
                ),
            ));
        }
    }
    Ok(spacing)
}

/// Multiply-adds of one receiver step above which splitting the receivers across threads
/// pays (measured on 2 cores, README_BENCH.md): below it the threads' hand-over costs more
/// than the work saved.
pub const PARALLEL_WORK: f64 = 5e4;

/// Whether a run's receivers are split across threads: `setting` if given
/// (`TrackSpec::parallel_receivers`), else by size (at least two receivers and
/// [`PARALLEL_WORK`] multiply-adds a step, on more than one thread).
pub fn parallel_by_size(setting: Option<bool>, prepared: &PreparedReceivers, n_contacts: usize) -> bool {
    setting.unwrap_or_else(|| prepared.n_receivers() >= 2 && rayon::current_num_threads() > 1 && prepared.work_per_record(n_contacts) >= PARALLEL_WORK)
}

/// Relative tolerance under which two source–receiver distances are one (a sample at a
/// distance `1e-12` relative off changes the weights by far less than `1e-12` of their size
/// for a band-limited ground: the arrivals move by `1e-12 r / c`, against a pulse `sigma` wide).
const SAME_DISTANCE: f64 = 1e-13;

/// The pairs `0 .. n_pairs` to sample (`jobs`, pair indices) and, for every pair, the job
/// whose samples it takes: every pair its own unless the provider depends on the distance
/// only (`GreensFunction::isotropic`), when pairs at one distance (to `SAME_DISTANCE`) share
/// the first one's.
pub(crate) fn distinct_pairs(ground: &dyn GreensFunction, n_pairs: usize, pair: &dyn Fn(usize) -> (SurfacePoint, SurfacePoint)) -> (Vec<usize>, Vec<usize>) {
    if !ground.isotropic() {
        return ((0..n_pairs).collect(), (0..n_pairs).collect());
    }
    let dist = |i: usize| {
        let (s, r) = pair(i);
        (r.x - s.x).hypot(r.y - s.y)
    };
    let mut order: Vec<(f64, usize)> = (0..n_pairs).map(|i| (dist(i), i)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let (mut jobs, mut job_of) = (Vec::new(), vec![0; n_pairs]);
    let mut group: Option<f64> = None;
    for &(d, i) in &order {
        match group {
            Some(g) if (d - g).abs() <= SAME_DISTANCE * g => {}
            _ => {
                group = Some(d);
                jobs.push(i);
            }
        }
        job_of[i] = jobs.len() - 1;
    }
    (jobs, job_of)
}

/// One source point's weights to one receiver: `w[q]` for lag `start + q`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Trimmed {
    pub(crate) start: usize,
    pub(crate) w: Vec<f64>,
}

impl Trimmed {
    /// A pair's weights trimmed to their span above 1e-13 of their largest (a half-space is
    /// silent before the P arrival and static after the Rayleigh one).
    pub(crate) fn of(w: &[f64]) -> Trimmed {
        let max = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = 1e-13 * max;
        let start = w.iter().position(|v| v.abs() > tol).unwrap_or(0);
        let end = w.iter().rposition(|v| v.abs() > tol).map_or(start, |e| e + 1);
        Trimmed { start, w: w[start..end].to_vec() }
    }
}

/// The source-point kernels of a run's receivers, prepared once.
#[derive(Debug, Clone)]
pub struct PreparedReceivers {
    pub receivers: Vec<SurfacePoint>,
    lines: Vec<f64>,
    spacing: f64,
    p_lo: i64,
    n_nodes: usize,
    /// Index `(r * n_lines + line) * n_nodes + node`.
    kernels: Vec<Trimmed>,
    /// Lags of the longest kernel (the prehistory length and the ring's reach).
    reach: usize,
    /// The horizontal kernels, when asked ([`Self::with_horizontal`]).
    horizontal: Option<HorizontalKernels>,
}

/// A contact as the receivers see it: its rail line (index into the lines), initial position
/// [m] and speed [m/s].
#[derive(Debug, Clone, Copy)]
pub struct SourceContact {
    pub line: usize,
    pub x0: f64,
    pub speed: f64,
}

impl PreparedReceivers {
    /// `lines`: lateral positions of the rail lines [m]; `x_range`: the interval the contacts
    /// cover during the run [m] (the prehistory is added here); `n_lags`: the ground kernels'
    /// length. `field` names the ground provider, `rfield` the receivers, in errors.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ground: &dyn GreensFunction,
        receivers: &[SurfacePoint],
        lines: &[f64],
        contacts: &[SourceContact],
        x_end: (f64, f64),
        spacing: f64,
        dt: f64,
        n_lags: usize,
        quadrature: Quadrature,
        field: &str,
        rfield: &str,
    ) -> Result<Self> {
        for (r, p) in receivers.iter().enumerate() {
            if !(p.x.is_finite() && p.y.is_finite()) {
                return Err(CoreError::config(format!("{rfield}[{r}]"), format!("({}, {})", p.x, p.y), "receiver coordinates must be finite"));
            }
            for &y in lines {
                if (p.y - y).abs() < spacing {
                    return Err(CoreError::config(
                        format!("{rfield}[{r}].y"),
                        p.y,
                        format!("lies {:.3} m from the rail line at y = {y} m: the point-load Green's function is singular on the track axis; receivers must be at least the source spacing ({spacing} m) from every rail line", (p.y - y).abs()),
                    ));
                }
            }
        }
        // The run's span plus the prehistory of the longest kernel.
        let t_pre = n_lags as f64 * dt;
        let mut lo = x_end.0.min(x_end.1);
        let mut hi = x_end.0.max(x_end.1);
        for c in contacts {
            let x_pre = c.x0 - c.speed * t_pre;
            lo = lo.min(x_pre);
            hi = hi.max(x_pre);
        }
        let p_lo = (lo / spacing).floor() as i64 - 1;
        let n_nodes = ((hi / spacing).ceil() as i64 + 2 - p_lo) as usize;
        let n_pairs = receivers.len() * lines.len() * n_nodes;
        crate::validate::claim(
            field,
            format!("{n_pairs} source-receiver pairs x {n_lags} lags"),
            "the ground's Green's functions at the receivers",
            8.0 * n_pairs as f64 * n_lags as f64,
        )?;
        let ns = samples_needed(n_lags);
        let pair = |idx: usize| {
            let (r, rest) = (idx / (lines.len() * n_nodes), idx % (lines.len() * n_nodes));
            let (y, node) = (lines[rest / n_nodes], rest % n_nodes);
            (SurfacePoint { x: (p_lo + node as i64) as f64 * spacing, y }, receivers[r])
        };
        // The pairs to sample: one per distinct distance when the response depends on the
        // distance only (source points mirrored about a receiver, rail lines at one offset).
        let (jobs, job_of) = distinct_pairs(ground, n_pairs, &pair);
        // Pairs are independent: sampled in parallel, each thread with its own buffers.
        let kernels: Vec<Result<Trimmed>> = jobs
            .into_par_iter()
            .map_init(
                || (vec![0.0; ns], vec![0.0; ns], vec![0.0; n_lags]),
                |(step, ramp, w), idx| {
                    let (src, rcv) = pair(idx);
                    let y = src.y;
                    ground.sample(src, rcv, dt, step, ramp);
                    check_samples(step, ramp, dt, ((rcv.x - src.x).powi(2) + (rcv.y - y).powi(2)).sqrt(), field)?;
                    pair_weights(step, ramp, dt, quadrature, w);
                    Ok(Trimmed::of(w))
                },
            )
            .collect();
        crate::interrupt::check()?;
        let sampled = kernels.into_iter().collect::<Result<Vec<Trimmed>>>()?;
        let kernels: Vec<Trimmed> = job_of.iter().map(|&j| sampled[j].clone()).collect();
        let reach = kernels.iter().map(|k| k.start + k.w.len()).max().unwrap_or(0);
        Ok(PreparedReceivers { receivers: receivers.to_vec(), lines: lines.to_vec(), spacing, p_lo, n_nodes, kernels, reach, horizontal: None })
    }

    /// The same receivers with their horizontal field as well (`x` along, `y` across the
    /// track): the ground's radial kernels for every pair (`receivers_horizontal.rs`), with
    /// the step `dt` and `n_lags` of [`Self::new`]. A provider without a horizontal response
    /// is refused, naming `cfield` (the components option).
    pub fn with_horizontal(mut self, ground: &dyn GreensFunction, dt: f64, n_lags: usize, quadrature: Quadrature, field: &str, cfield: &str) -> Result<Self> {
        let layout = PairLayout { receivers: &self.receivers, lines: &self.lines, p_lo: self.p_lo, n_nodes: self.n_nodes, spacing: self.spacing };
        let h = HorizontalKernels::new(ground, &layout, dt, n_lags, quadrature, field, cfield)?;
        self.reach = self.reach.max(h.reach);
        self.horizontal = Some(h);
        Ok(self)
    }

    /// Whether the horizontal field is recorded.
    pub fn has_horizontal(&self) -> bool {
        self.horizontal.is_some()
    }

    pub fn n_receivers(&self) -> usize {
        self.receivers.len()
    }

    /// The state of a run: rings holding the future displacements, with the prehistory of
    /// `contacts` carrying `initial_forces` added. `n_steps`: the run's length.
    pub fn start(&self, contacts: &[SourceContact], initial_forces: &[f64], dt: f64, n_steps: usize) -> ReceiverState {
        let len = (self.reach + 1).next_power_of_two();
        let n_r = self.receivers.len();
        let h = self.horizontal.is_some();
        let mut st = ReceiverState {
            ring: vec![vec![0.0; len]; n_r],
            mask: len - 1,
            offset: self.reach,
            displacement: Vec::with_capacity((n_steps + 1) * n_r),
            parallel: false,
            ring_h: if h { vec![vec![0.0; 2 * len]; n_r] } else { Vec::new() },
            horizontal: if h { Vec::with_capacity((n_steps + 1) * n_r * 2) } else { Vec::new() },
        };
        // Prehistory: steps -reach .. -1 at the initial forces, extrapolated positions.
        for m in 0..self.reach {
            let back = (self.reach - m) as f64 * dt;
            for (c, &f) in contacts.iter().zip(initial_forces) {
                self.scatter(&mut st, m, c.line, c.x0 - c.speed * back, f);
            }
            for ring in &mut st.ring {
                ring[m & st.mask] = 0.0;
            }
            for ring in &mut st.ring_h {
                ring[2 * (m & st.mask)] = 0.0;
                ring[2 * (m & st.mask) + 1] = 0.0;
            }
        }
        st
    }

    /// Add force `f` [N] at `x` on rail line `line`, applied at ring step `s`.
    #[inline]
    fn scatter(&self, st: &mut ReceiverState, s: usize, line: usize, x: f64, f: f64) {
        let mask = st.mask;
        for (r, ring) in st.ring.iter_mut().enumerate() {
            self.scatter_one(r, ring, mask, s, line, x, f);
        }
        if let Some(h) = &self.horizontal {
            let layout = (self.p_lo, self.n_nodes, self.lines.len(), self.spacing);
            for (r, ring) in st.ring_h.iter_mut().enumerate() {
                h.scatter_one(layout, r, ring, mask, s, line, x, f);
            }
        }
    }

    /// Multiply-adds of one [`Self::record`] with `n_contacts` contacts (each shared between
    /// two source points, every receiver): the size that decides whether the receivers are
    /// split across threads ([`parallel_by_size`]).
    pub fn work_per_record(&self, n_contacts: usize) -> f64 {
        let mean = self.kernels.iter().map(|k| k.w.len()).sum::<usize>() as f64 / self.kernels.len().max(1) as f64 * self.lines.len() as f64;
        let horizontal = self.horizontal.as_ref().map_or(0.0, |h| h.mean_work() * n_contacts as f64 * self.receivers.len() as f64);
        2.0 * n_contacts as f64 * mean * self.receivers.len() as f64 / self.lines.len().max(1) as f64 + horizontal
    }

    /// Add force `f` at `x` on `line` to receiver `r`'s ring only (the parallel path: every
    /// ring element receives the same additions in the same order as in [`Self::scatter`]).
    #[inline]
    fn scatter_one(&self, r: usize, ring: &mut [f64], mask: usize, s: usize, line: usize, x: f64, f: f64) {
        let u = x / self.spacing;
        let p = u.floor();
        let eta = u - p;
        let node = (p as i64 - self.p_lo) as usize;
        let nl = self.lines.len();
        for (dn, share) in [(0, 1.0 - eta), (1, eta)] {
            if node + dn >= self.n_nodes {
                continue;
            }
            let k = &self.kernels[(r * nl + line) * self.n_nodes + node + dn];
            let c = share * f;
            if c == 0.0 {
                continue;
            }
            let base = s + k.start;
            for (q, w) in k.w.iter().enumerate() {
                ring[(base + q) & mask] += c * w;
            }
        }
    }

    /// Step `n` (0 = the initial state): add the contact forces `forces` at `positions` and
    /// record the receivers' displacement at `t_n`. Call once per step, in order. With
    /// `st.parallel` the receivers are split across the threads (bit-identical: each
    /// receiver's additions in the same order).
    pub fn record(&self, st: &mut ReceiverState, n: usize, lines: &[usize], positions: &[f64], forces: &[f64]) {
        let s = n + st.offset;
        if st.parallel {
            let mask = st.mask;
            st.ring.par_iter_mut().enumerate().for_each(|(r, ring)| {
                for ((&line, &x), &f) in lines.iter().zip(positions).zip(forces) {
                    self.scatter_one(r, ring, mask, s, line, x, f);
                }
            });
            if let Some(h) = &self.horizontal {
                let layout = (self.p_lo, self.n_nodes, self.lines.len(), self.spacing);
                st.ring_h.par_iter_mut().enumerate().for_each(|(r, ring)| {
                    for ((&line, &x), &f) in lines.iter().zip(positions).zip(forces) {
                        h.scatter_one(layout, r, ring, mask, s, line, x, f);
                    }
                });
            }
        } else {
            for ((&line, &x), &f) in lines.iter().zip(positions).zip(forces) {
                self.scatter(st, s, line, x, f);
            }
        }
        for ring in &mut st.ring {
            let idx = s & st.mask;
            // Upward positive (providers give downward displacement per downward force).
            st.displacement.push(-ring[idx]);
            ring[idx] = 0.0;
        }
        // Horizontal: radial outward per downward force, resolved; no change of sign.
        for ring in &mut st.ring_h {
            let idx = 2 * (s & st.mask);
            st.horizontal.extend_from_slice(&ring[idx..idx + 2]);
            ring[idx] = 0.0;
            ring[idx + 1] = 0.0;
        }
    }
}

/// Displacement, velocity and acceleration histories of one component (`n_t x n_R` each).
pub type Histories = (Vec<f64>, Vec<f64>, Vec<f64>);

/// A run's receiver state (see [`PreparedReceivers::start`]).
#[derive(Debug, Clone)]
pub struct ReceiverState {
    ring: Vec<Vec<f64>>,
    mask: usize,
    offset: usize,
    /// `n_t x n_R`, upward positive [m].
    pub displacement: Vec<f64>,
    /// Split each step's receivers across the threads (set after `start`; default serial).
    pub parallel: bool,
    /// Interleaved `(x, y)` rings of the horizontal field (empty without it).
    ring_h: Vec<Vec<f64>>,
    /// `n_t x n_R x 2` (`x`, `y` per receiver) [m]; empty without the horizontal field.
    pub horizontal: Vec<f64>,
}

impl ReceiverState {
    /// The horizontal histories `[x, y]`, each `(displacement, velocity, acceleration)`
    /// (`n_t x n_R`, row-major, by the central differences of [`Self::finish`]); `None`
    /// without the horizontal field.
    pub fn horizontal_histories(&self, n_r: usize, dt: f64) -> Option<[Histories; 2]> {
        if self.ring_h.is_empty() {
            return None;
        }
        let (ux, uy) = split_xy(&self.horizontal);
        let (vx, ax) = differences(&ux, n_r, dt);
        let (vy, ay) = differences(&uy, n_r, dt);
        Some([(ux, vx, ax), (uy, vy, ay)])
    }

    /// Displacement, velocity and acceleration histories (`n_t x n_R`, row-major), the
    /// derivatives by central differences (one-sided at the ends).
    pub fn finish(self, n_r: usize, dt: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let u = self.displacement;
        let (v, a) = super::receivers_horizontal::differences(&u, n_r, dt);
        (u, v, a)
    }
}

/// The contact forces seen by receivers sampled every `k` time steps: force at coarse step
/// `m` is the hat-weighted mean of the fine forces around `m k`,
/// `F_m = sum_{|q|<k} (k - |q|)/k^2 F(m k + q)` (the projection on the piecewise-linear forces
/// of the coarse grid, so content above the coarse Nyquist frequency is filtered rather than
/// aliased), at the contact's position at `m k`. Forces before `t = 0` are the initial ones;
/// after the run's end the window is truncated and renormalised. `k = 1` passes through.
pub struct Decimator {
    k: usize,
    n_c: usize,
    /// Fine forces, ring of `2k + 1` steps.
    f: Vec<f64>,
    /// Positions at the coarse steps not yet released (ring of 2).
    x: Vec<f64>,
    f0: Vec<f64>,
    /// Fine steps pushed.
    count: usize,
    /// Next coarse step to release.
    next: usize,
    pub xs: Vec<f64>,
    pub fs: Vec<f64>,
}

impl Decimator {
    pub fn new(k: usize, initial_forces: &[f64]) -> Self {
        let n_c = initial_forces.len();
        let len = 2 * k + 1;
        Decimator {
            k,
            n_c,
            f: vec![0.0; len * n_c],
            x: vec![0.0; 2 * n_c],
            f0: initial_forces.to_vec(),
            count: 0,
            next: 0,
            xs: vec![0.0; n_c],
            fs: vec![0.0; n_c],
        }
    }

    /// Push fine step `count` (positions and forces); returns the coarse step whose filtered
    /// forces are now in `xs`, `fs`, if one is complete.
    pub fn push(&mut self, x: &[f64], f: &[f64]) -> Option<usize> {
        let (k, n_c) = (self.k, self.n_c);
        let n = self.count;
        let slot = n % (2 * k + 1);
        self.f[slot * n_c..(slot + 1) * n_c].copy_from_slice(f);
        if n.is_multiple_of(k) {
            let c = (n / k) % 2;
            self.x[c * n_c..(c + 1) * n_c].copy_from_slice(x);
        }
        self.count += 1;
        // Coarse step m is complete once fine step m k + k - 1 is in.
        let m = self.next;
        if self.count >= m * k + k {
            Some(self.release(m, self.count))
        } else {
            None
        }
    }

    /// After the last push: the coarse steps left (truncated windows), one per call.
    pub fn finish(&mut self) -> Option<usize> {
        let m = self.next;
        (m * self.k < self.count).then(|| self.release(m, self.count))
    }

    fn release(&mut self, m: usize, avail: usize) -> usize {
        let (k, n_c) = (self.k, self.n_c);
        let centre = m * k;
        let c = m % 2;
        self.xs.copy_from_slice(&self.x[c * n_c..(c + 1) * n_c]);
        self.fs.fill(0.0);
        let mut wsum = 0.0;
        for q in -(k as i64 - 1)..=(k as i64 - 1) {
            let i = centre as i64 + q;
            if i >= avail as i64 {
                continue;
            }
            let w = (k as i64 - q.abs()) as f64;
            wsum += w;
            if i < 0 {
                for (s, f0) in self.fs.iter_mut().zip(&self.f0) {
                    *s += w * f0;
                }
            } else {
                let slot = i as usize % (2 * k + 1);
                for (s, f) in self.fs.iter_mut().zip(&self.f[slot * n_c..(slot + 1) * n_c]) {
                    *s += w * f;
                }
            }
        }
        for s in &mut self.fs {
            *s /= wsum;
        }
        self.next += 1;
        m
    }
}

impl crate::checkpoint::RunState for ReceiverState {
    /// The rings of future displacements and the displacement rows not yet handed on.
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"RCVS");
        w.usize(self.ring.len());
        for ring in &self.ring {
            w.f64s(ring);
        }
        w.f64s(&self.displacement);
        // The horizontal field only where the run has it (the vertical-only layout unchanged).
        if !self.ring_h.is_empty() {
            w.tag(b"RCVH");
            for ring in &self.ring_h {
                w.f64s(ring);
            }
            w.f64s(&self.horizontal);
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"RCVS")?;
        r.len_of("receivers", self.ring.len())?;
        for ring in &mut self.ring {
            r.f64s_into("receiver ring", ring)?;
        }
        self.displacement.clear();
        r.f64s_extend(&mut self.displacement)?;
        if !self.ring_h.is_empty() {
            r.tag(b"RCVH")?;
            for ring in &mut self.ring_h {
                r.f64s_into("receiver horizontal ring", ring)?;
            }
            self.horizontal.clear();
            r.f64s_extend(&mut self.horizontal)?;
        }
        Ok(())
    }
}

impl crate::checkpoint::RunState for Decimator {
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"DECI");
        w.f64s(&self.f);
        w.f64s(&self.x);
        w.usize(self.count);
        w.usize(self.next);
        w.f64s(&self.xs);
        w.f64s(&self.fs);
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"DECI")?;
        r.f64s_into("decimator forces", &mut self.f)?;
        r.f64s_into("decimator positions", &mut self.x)?;
        self.count = r.usize()?;
        self.next = r.usize()?;
        r.f64s_into("decimator positions", &mut self.xs)?;
        r.f64s_into("decimator forces", &mut self.fs)
    }
}
