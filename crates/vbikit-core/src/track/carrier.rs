//! A track known by its Green's functions as a [`Carrier`] of the contact seam: the
//! convolution recurrence of the original vehicle–track–soil scheme (history matrix `A(n)`,
//! current matrix `B(n)`), seen by the coupled step exactly as the FE bridge is.
//!
//! Per rail line, the downward displacement under contact `j` at step `n` is
//!
//! ```text
//! u_j(n) = A_j(n) + sum_i B_ji R_i(n),    A_j(n) = sum_i sum_{k>=1} h_ji[k] R_i(n-k),  B_ji = h_ji[0]
//! ```
//!
//! with the Toeplitz kernels `h_ji` of `kernel.rs` (contacts moving at one constant speed) and
//! the history sum of `convolution.rs` (direct or fast). Before `t = 0` the contacts carried
//! their initial forces at the same speed: the track starts in its steady state under them,
//! `u0_j = sum_i (sum_k h_ji[k]) R_i(0)`, and the vehicle (in its static equilibrium) sees the
//! fluctuation about it, so a smooth run at constant speed stays exactly in equilibrium.
//!
//! Decisions:
//! - **Sign, once.** Providers give downward displacement per downward force; the seam wants
//!   upward displacement with the contact force pushing down. Here, and only here:
//!   `u_up = -(u_down - u0)`, so `u_free = -(A - u0)` and `H_u = -B`.
//! - **Derivatives following the contact** (needed only by tyre damping or a contact mass) are
//!   backward differences of the displacement under the contact, which follows the moving
//!   point by construction: `u' = (3u(n) - 4u(n-1) + u(n-2))/(2 dt)` (second order),
//!   `u'' = (u(n) - 2u(n-1) + u(n-2))/dt^2` (first order at `t_n`); hence
//!   `H_v = 3 H_u / (2 dt)`, `H_a = H_u / dt^2`. Rail vehicles on linearised Hertz contact
//!   (wheelset masses as DOFs, no contact damping) use neither.
//! - **Nonlinear Hertz wheels** are given unit weights by the coupled step (stiffness 1, no
//!   damping or mass), so their rows of `fc` and `Hc` are the free displacement and the
//!   current compliance `-B` themselves: the Newton solve of `coupling/hertz.rs` works on the
//!   track as on a bridge, with `B` as the step's `H`.
//! - **Rail lines.** Contacts are grouped by their lateral position; each line is its own rail
//!   described by the rail provider (`y = 0` on it), and the lines do not interact through the
//!   track (two rails on independent supports; the ground couples them at the receivers).
//! - The x-slope of the rail under a contact is not computed (reported as 0): the Green's
//!   functions give the displacement under the contacts only.
//! - **A track periodic in the load position** (a discretely supported track,
//!   `GreensFunction::source_period`): each contact is `P` phase sources with Toeplitz
//!   kernels, `B` follows the contacts' phases step by step, and the track starts in its
//!   periodic steady state under the moving initial forces (`periodic.rs`). Any other
//!   provider that is not translation-invariant is refused.

use serde::{Deserialize, Serialize};

use super::convolution::{DirectHistory, FastHistory, History, Kernels};
use super::greens::{GreensFunction, SourcePeriod};
use super::kernel::{DistanceTable, Quadrature};
use super::periodic::{self, PeriodicLine, PhaseState};
use crate::contact::{Carrier, ContactPoint};
use crate::error::{CoreError, Result};

/// Which engine sums the history (both give the same numbers; see `convolution.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// Partitioned FFT convolution, `O(log^2 K)` a step.
    #[default]
    Fast,
    /// The sum as written, `O(K)` a step (reference).
    Direct,
}

/// A contact as the track sees it: initial position [m], lateral position [m], speed [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackContact {
    pub x0: f64,
    pub y: f64,
    pub speed: f64,
}

/// How a rail provider is tabulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tabulation {
    /// Time step [s].
    pub dt: f64,
    /// Kernel length in lags (`k = 0 .. n_lags`).
    pub n_lags: usize,
    /// Distance grid spacing [m].
    pub distance_step: f64,
    pub quadrature: Quadrature,
}

/// One rail line: its contacts (run indices) and their pair kernels (on a periodic track:
/// `P` phase sources per contact, see `periodic.rs`).
#[derive(Debug, Clone)]
pub struct RailLine {
    pub y: f64,
    pub contacts: Vec<usize>,
    pub kernels: Kernels,
    /// The phase family of a track periodic in the load position (`None`: translation-invariant).
    pub periodic: Option<PeriodicLine>,
}

/// The track's kernels for a run, prepared once (shared by every run of a prepared model).
#[derive(Debug, Clone)]
pub struct PreparedTrack {
    pub lines: Vec<RailLine>,
    pub n_contacts: usize,
    pub dt: f64,
    pub engine: Engine,
}

/// The rail's rule for either recurrence: translation-invariant (`None`) or periodic in the
/// load position (its period); any other provider is refused. `field` names the rail.
pub(crate) fn rail_period(rail: &dyn GreensFunction, field: &str) -> Result<Option<SourcePeriod>> {
    match (rail.translation_invariant(), rail.source_period()) {
        (true, _) => Ok(None),
        (false, Some(sp)) if sp.phases >= 1 && sp.period > 0.0 && sp.period.is_finite() => Ok(Some(sp)),
        (false, _) => Err(CoreError::config(
            field,
            "a response that depends on the load position",
            "the recurrence needs a translation-invariant rail or one periodic in the load position (GreensFunction::source_period)",
        )),
    }
}

impl PreparedTrack {
    /// Tabulate `rail` for `contacts` (all at one constant speed; checked by the caller) and
    /// build the pair kernels. `field` names the rail provider in errors (e.g. `track.rail`).
    pub fn new(rail: &dyn GreensFunction, contacts: &[TrackContact], tab: Tabulation, engine: Engine, field: &str) -> Result<Self> {
        let period = rail_period(rail, field)?;
        let mut lines: Vec<RailLine> = Vec::new();
        for (j, c) in contacts.iter().enumerate() {
            match lines.iter_mut().find(|l| (l.y - c.y).abs() <= 1e-9 * (1.0 + c.y.abs())) {
                Some(l) => l.contacts.push(j),
                None => lines.push(RailLine { y: c.y, contacts: vec![j], kernels: Kernels { n_src: 0, n_rcv: 0, n_lags: 0, h: vec![] }, periodic: None }),
            }
        }
        let t_h = tab.n_lags as f64 * tab.dt;
        // Lines with the same contacts' geometry (two rails under the same wheelsets) share
        // their kernels: tabulated once.
        let mut done: Vec<(Vec<(f64, f64)>, Kernels)> = Vec::new();
        for line in &mut lines {
            let geometry: Vec<(f64, f64)> = line.contacts.iter().map(|&j| (contacts[j].x0, contacts[j].speed)).collect();
            line.periodic =
                period.map(|sp| PeriodicLine { period: sp, x0: geometry.iter().map(|g| g.0).collect(), speed: geometry.iter().map(|g| g.1).collect() });
            if let Some((_, k)) = done.iter().find(|(g, _)| *g == geometry) {
                line.kernels = k.clone();
                continue;
            }
            let n = line.contacts.len();
            let mut ranges = Vec::with_capacity(n * n);
            for &j in &line.contacts {
                for &i in &line.contacts {
                    let d0 = contacts[j].x0 - contacts[i].x0;
                    let d1 = d0 + contacts[i].speed * t_h;
                    ranges.push((d0.min(d1), d0.max(d1)));
                }
            }
            if let Some(sp) = period {
                let d0: Vec<f64> = line.contacts.iter().flat_map(|&j| line.contacts.iter().map(move |&i| contacts[j].x0 - contacts[i].x0)).collect();
                let speeds: Vec<f64> = line.contacts.iter().map(|&i| contacts[i].speed).collect();
                line.kernels = periodic::kernels(rail, sp, n, &d0, &speeds, &ranges, tab.distance_step, tab.dt, tab.n_lags, tab.quadrature, field)?;
                done.push((geometry, line.kernels.clone()));
                continue;
            }
            let table = DistanceTable::new(rail, 0.0, 0.0, &ranges, tab.distance_step, tab.dt, tab.n_lags, tab.quadrature, field)?;
            let mut h = Vec::with_capacity(n * n);
            for &j in &line.contacts {
                for &i in &line.contacts {
                    let mut k = vec![0.0; tab.n_lags];
                    table.ray(contacts[j].x0 - contacts[i].x0, contacts[i].speed, &mut k);
                    h.push(Some(k));
                }
            }
            line.kernels = Kernels { n_src: n, n_rcv: n, n_lags: tab.n_lags, h };
            done.push((geometry, line.kernels.clone()));
        }
        Ok(PreparedTrack { lines, n_contacts: contacts.len(), dt: tab.dt, engine })
    }

    /// The kernel horizon must hold the response under a moving wheel until it has settled:
    /// over the last tenth of the lags the self kernel's sum may change by at most `tol`
    /// (relative; on a periodic track, every phase's self kernel). Returns the worst relative
    /// change and its contact.
    pub fn settling(&self) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for line in &self.lines {
            let per = line.kernels.n_src / line.kernels.n_rcv.max(1);
            for (p, &j) in line.contacts.iter().enumerate() {
                for s in p * per..(p + 1) * per {
                    let Some(h) = line.kernels.get(p, s) else { continue };
                    let total: f64 = h.iter().sum();
                    let last: f64 = h[h.len() * 9 / 10..].iter().sum();
                    let rel = if total != 0.0 { (last / total).abs() } else { 0.0 };
                    if rel > worst.0 {
                        worst = (rel, j);
                    }
                }
            }
        }
        worst
    }

    /// A carrier at the start of a run with `initial_forces` [N] (one per contact), for a run
    /// of `n_steps` steps.
    pub fn carrier(&self, initial_forces: &[f64], n_steps: usize) -> GreensCarrier {
        GreensCarrier::new(self, initial_forces, n_steps)
    }
}

/// One rail line's state in a run.
struct LineState {
    contacts: Vec<usize>,
    history: Box<dyn History>,
    /// `B_ji = h_ji[0]`, row-major over the line's contacts.
    b: Vec<f64>,
    a: Vec<f64>,
    f: Vec<f64>,
    /// The phase weights of a line over a periodic track (`b` then changes every step).
    phase: Option<PhaseState>,
}

/// The Green's-function track as a carrier (see the module doc).
pub struct GreensCarrier {
    lines: Vec<LineState>,
    dt: f64,
    /// Initial steady downward displacement under each contact [m].
    u0: Vec<f64>,
    /// Upward fluctuation under each contact at the last two steps and the predicted free one.
    u1: Vec<f64>,
    u2: Vec<f64>,
    u_free: Vec<f64>,
    /// `H_u` row-major `n_c x n_c` (zero across lines).
    hu: Vec<f64>,
    fc: Vec<f64>,
    hc: Vec<f64>,
}

impl GreensCarrier {
    fn new(track: &PreparedTrack, initial_forces: &[f64], n_steps: usize) -> Self {
        let n_c = track.n_contacts;
        assert_eq!(initial_forces.len(), n_c);
        let mut u0 = vec![0.0; n_c];
        let mut hu = vec![0.0; n_c * n_c];
        let mut lines = Vec::with_capacity(track.lines.len());
        for line in &track.lines {
            let n = line.contacts.len();
            let f0: Vec<f64> = line.contacts.iter().map(|&j| initial_forces[j]).collect();
            if let Some(pl) = &line.periodic {
                lines.push(periodic_line_state(line, pl, track.engine, &f0, track.dt, n_steps, &mut u0));
                continue;
            }
            let mut b = vec![0.0; n * n];
            for (p, &j) in line.contacts.iter().enumerate() {
                for (q, &i) in line.contacts.iter().enumerate() {
                    if let Some(h) = line.kernels.get(p, q) {
                        b[p * n + q] = h[0];
                        hu[j * n_c + i] = -h[0];
                        u0[j] += h.iter().sum::<f64>() * f0[q];
                    }
                }
            }
            let mut history: Box<dyn History> = match track.engine {
                Engine::Fast => Box::new(FastHistory::new(line.kernels.clone(), &f0, n_steps + 1)),
                Engine::Direct => Box::new(DirectHistory::new(line.kernels.clone(), &f0, n_steps + 1)),
            };
            // The forces at t = 0 are step 0 of the history.
            history.push(&f0);
            lines.push(LineState { contacts: line.contacts.clone(), history, b, a: vec![0.0; n], f: vec![0.0; n], phase: None });
        }
        GreensCarrier {
            lines,
            dt: track.dt,
            u0,
            u1: vec![0.0; n_c],
            u2: vec![0.0; n_c],
            u_free: vec![0.0; n_c],
            hu,
            fc: vec![0.0; n_c],
            hc: vec![0.0; n_c * n_c],
        }
    }

    /// Initial steady downward displacement under contact `j` [m] (the track under the
    /// initial forces moving at the run's speed).
    pub fn initial_deflection(&self, j: usize) -> f64 {
        self.u0[j]
    }

    /// `B` of contact `j` on itself [m/N] (the instantaneous compliance).
    pub fn current_compliance(&self, j: usize) -> f64 {
        -self.hu[j * self.u0.len() + j]
    }
}

impl Carrier for GreensCarrier {
    fn predict(&mut self, points: &[ContactPoint]) {
        let n_c = self.u0.len();
        for line in &mut self.lines {
            line.history.history(&mut line.a);
            for (p, &j) in line.contacts.iter().enumerate() {
                // Sign conversion (module doc): upward fluctuation about the initial state.
                self.u_free[j] = -(line.a[p] - self.u0[j]);
            }
            if let Some(ph) = &mut line.phase {
                // The current matrix at the contacts' phases of this step.
                ph.locate(line.contacts.iter().map(|&j| points[j].x));
                ph.current(&mut line.b);
                let n = line.contacts.len();
                for (p, &j) in line.contacts.iter().enumerate() {
                    for (q, &i) in line.contacts.iter().enumerate() {
                        self.hu[j * n_c + i] = -line.b[p * n + q];
                    }
                }
            }
        }
        let (dt, dt2) = (self.dt, self.dt * self.dt);
        for (j, pt) in points.iter().enumerate() {
            let (k, c, m) = (pt.stiffness, pt.damping, pt.mass);
            let u = self.u_free[j];
            let v = (3.0 * u - 4.0 * self.u1[j] + self.u2[j]) / (2.0 * dt);
            let a = (u - 2.0 * self.u1[j] + self.u2[j]) / dt2;
            self.fc[j] = k * u + c * v + m * a;
            let w = k + 1.5 * c / dt + m / dt2;
            for i in 0..n_c {
                self.hc[j * n_c + i] = w * self.hu[j * n_c + i];
            }
        }
    }

    fn carries(&self, _j: usize) -> bool {
        true
    }

    fn weighted_free(&self) -> &[f64] {
        &self.fc
    }

    fn weighted_compliance(&self) -> &[f64] {
        &self.hc
    }

    fn advance(&mut self, forces: &[f64]) {
        for line in &mut self.lines {
            let n = line.contacts.len();
            for (q, &i) in line.contacts.iter().enumerate() {
                line.f[q] = forces[i];
            }
            for (p, &j) in line.contacts.iter().enumerate() {
                let mut bu = 0.0;
                for q in 0..n {
                    bu += line.b[p * n + q] * line.f[q];
                }
                self.u2[j] = self.u1[j];
                self.u1[j] = self.u_free[j] - bu;
            }
            match &mut line.phase {
                Some(ph) => line.history.push(ph.spread(&line.f)),
                None => line.history.push(&line.f),
            }
        }
    }

    fn response_under(&self, j: usize) -> (f64, f64) {
        // Absolute upward displacement: the fluctuation minus the initial steady deflection.
        (self.u1[j] - self.u0[j], 0.0)
    }

    fn is_finite(&self) -> bool {
        self.u1.iter().all(|u| u.is_finite() && u.abs() <= 1e12)
    }
}

impl crate::checkpoint::RunState for GreensCarrier {
    /// The displacement under each contact at the last two steps and every line's history
    /// (the rest is rewritten by `predict` and `advance`).
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"GRNC");
        w.f64s(&self.u1);
        w.f64s(&self.u2);
        w.usize(self.lines.len());
        for line in &self.lines {
            line.history.save_state(w);
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"GRNC")?;
        r.f64s_into("track displacement", &mut self.u1)?;
        r.f64s_into("track displacement", &mut self.u2)?;
        r.len_of("rail lines", self.lines.len())?;
        for line in &mut self.lines {
            line.history.restore_state(r)?;
        }
        Ok(())
    }
}

/// A line over a periodic track at the start of a run: the prehistory (the initial forces
/// moving at the run's speed for the kernel's length) pushed as virtual phase forces, and the
/// initial displacement `u0` of that steady state added for the line's contacts.
fn periodic_line_state(line: &RailLine, pl: &PeriodicLine, engine: Engine, f0: &[f64], dt: f64, n_steps: usize, u0: &mut [f64]) -> LineState {
    let n = line.contacts.len();
    let k = &line.kernels;
    let n_pre = k.n_lags.saturating_sub(1);
    let mut phase = PhaseState::new(pl.clone(), k);
    let zeros = vec![0.0; k.n_src];
    let mut history: Box<dyn History> = match engine {
        Engine::Fast => Box::new(FastHistory::new(k.clone(), &zeros, n_steps + 1 + n_pre)),
        Engine::Direct => Box::new(DirectHistory::new(k.clone(), &zeros, n_steps + 1 + n_pre)),
    };
    // u0_p = sum_k sum_s h_{p,s}[k] fv_s(-k), and the history holds the steps -n_pre .. 0.
    let mut fv_at = vec![0.0; (n_pre + 1) * k.n_src];
    for m in 0..=n_pre {
        phase.locate_step(-(m as i64), dt);
        fv_at[m * k.n_src..(m + 1) * k.n_src].copy_from_slice(phase.spread(f0));
    }
    for (p, &j) in line.contacts.iter().enumerate() {
        for s in 0..k.n_src {
            if let Some(h) = k.get(p, s) {
                u0[j] += h.iter().enumerate().take(n_pre + 1).map(|(lag, w)| w * fv_at[lag * k.n_src + s]).sum::<f64>();
            }
        }
    }
    for m in (0..=n_pre).rev() {
        history.push(&fv_at[m * k.n_src..(m + 1) * k.n_src]);
    }
    phase.locate_step(0, dt);
    let mut b = vec![0.0; n * n];
    phase.current(&mut b);
    LineState { contacts: line.contacts.clone(), history, b, a: vec![0.0; n], f: vec![0.0; n], phase: Some(phase) }
}
