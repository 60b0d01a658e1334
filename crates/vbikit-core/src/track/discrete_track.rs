//! A discretely supported track ([`DiscreteTrack`]): the rail as the crate's Euler-Bernoulli
//! beam elements on rail pads (spring + dashpot), sleeper masses and ballast (spring +
//! dashpot to a rigid base) at a constant spacing, its step and ramp responses computed by
//! Newmark time integration of the finite model.
//!
//! Decisions:
//! - Geometry: `n_sleepers` sleepers at `x = m d` (the global track coordinate: sleeper `m`
//!   at `m d`); the finite model spans `n_sleepers - 1` bays with free rail ends at the
//!   outer sleepers, and the load stands in the middle bay, so the ends are ~n d / 2 away
//!   (choose `n_sleepers` so that the static line, ~`e^{-lambda x}`, has died out there and the
//!   support damping has absorbed what is reflected within the window).
//! - Elements: `elements_per_bay` cubic Hermite elements a bay (consistent mass); the DOFs
//!   are numbered node by node with a sleeper's DOF after its rail node, so M, C and K are
//!   band matrices (half-bandwidth 4) factored by the crate's banded LDL^T. The matrices are
//!   assembled in `structure/discrete_track_fe.rs` ([`DiscreteTrackFe`]), the same model a
//!   direct coupled FE run carries as a `Structure`.
//! - Time integration: Newmark average acceleration (gamma = 1/2, beta = 1/4, second order,
//!   unconditionally stable) with [`SUBSTEPS`] internal steps per requested `dt`; the step
//!   load is applied from `t = 0+` (consistent initial acceleration `M^-1 F`). The ramp is
//!   the cumulative trapezoid of the step response on the internal grid, i.e. the exact
//!   integral of its piecewise-linear interpolant (and, the trapezoidal rule being linear
//!   and time-invariant, the scheme's own response to a ramp load).
//! - The family over the load position within a bay: `positions_per_bay + 1` load positions
//!   at FE nodes `j d / positions_per_bay` (`j = 0..=positions_per_bay`) in the middle bay. For
//!   a source at `x_s`, `x_s mod d` selects the two neighbouring members and the response at
//!   the receiver's offset `receiver.x - source.x` from the load is interpolated linearly
//!   between them. Within a member the rail deflection is interpolated with the elements'
//!   Hermite shape functions. Receivers beyond the model's ends see 0.
//! - Runs are cached for the last few family members and `(dt, n)` (two per thread, plus
//!   one: the phases of a periodic track are tabulated in parallel, `track/periodic.rs`);
//!   a run asked for by several threads at once is computed once, the others wait for it
//!   (a carrier tabulating many distances for one source position runs the model once, or
//!   twice between members, the two on two threads); memory per member is `4 n_nodes n`
//!   values. A source within `1e-12` of a bay's phase is that phase's member alone (the
//!   interpolation weight of the other, `< 1e-12`, dropped: one run instead of two). Cost: `SUBSTEPS n` banded
//!   solves a member (about 1 s per member for 60 sleepers, 4 elements a bay and 10^4
//!   samples on a loaded 2-core machine): the slowest provider (partial: no faster
//!   per-step kernel for the half-bandwidth-4 pattern yet).
//! - The rail is a line: lateral coordinates are ignored.
//! - Periodic in the source position ([`GreensFunction::source_period`]: the spacing, with
//!   `positions_per_bay` exact phases between which the family is linear), so the
//!   recurrence can carry a moving load over it (`track/periodic.rs`).

use std::sync::Mutex;

use super::greens::{GreensFunction, SourcePeriod, SurfacePoint};
use crate::error::{CoreError, Result};
use crate::linalg::banded::{BandedLdlt, SymBand};
use crate::structure::discrete_track_fe::DiscreteTrackFe;
pub use crate::structure::discrete_track_fe::DiscreteTrackParams;

/// Newmark steps per requested time step.
pub const SUBSTEPS: usize = 4;

/// Step and ramp histories of every rail node for one load position: `[k][node]` (one
/// contiguous row a step: the run writes rows, a receiver reads four neighbours of a row).
#[derive(Debug)]
struct Run {
    w: Vec<f64>,
    th: Vec<f64>,
    w_ramp: Vec<f64>,
    th_ramp: Vec<f64>,
}

/// A discretely supported track (see the module doc).
#[derive(Debug)]
pub struct DiscreteTrack {
    p: DiscreteTrackParams,
    h: f64,
    n_nodes: usize,
    idx_w: Vec<usize>,
    idx_th: Vec<usize>,
    fe: DiscreteTrackFe,
    m_fact: BandedLdlt,
    k_fact: BandedLdlt,
    cache: Mutex<Vec<std::sync::Arc<Slot>>>,
}

/// A cached run: its key, and the run once computed (threads asking for it meanwhile wait).
#[derive(Debug)]
struct Slot {
    member: usize,
    dt: f64,
    n: usize,
    run: std::sync::OnceLock<Run>,
}

/// Interpolation weights between family members below this are dropped (module doc).
const SNAP: f64 = 1e-12;

impl DiscreteTrack {
    /// Assemble the finite model (parameters as validated by
    /// [`super::greens_spec::GreensSpec::validate`]).
    pub fn new(p: DiscreteTrackParams) -> Result<Self> {
        let field = "greens.discrete_track";
        let fe = DiscreteTrackFe::new(p, field)?;
        let m_fact = BandedLdlt::new(&fe.m)
            .map_err(|_| CoreError::config(format!("{field}.mass_per_length"), p.mass_per_length, "mass matrix not positive definite"))?;
        let k_fact = BandedLdlt::new(&fe.k)
            .map_err(|_| CoreError::config(format!("{field}.ballast_stiffness"), p.ballast_stiffness, "stiffness matrix not positive definite"))?;
        let (h, n_nodes, idx_w, idx_th) = (fe.h, fe.n_nodes, fe.idx_w.clone(), fe.idx_th.clone());
        Ok(DiscreteTrack { p, h, n_nodes, idx_w, idx_th, fe, m_fact, k_fact, cache: Mutex::new(Vec::new()) })
    }

    /// The finite model the responses are computed from.
    pub fn fe(&self) -> &DiscreteTrackFe {
        &self.fe
    }

    /// Number of FE degrees of freedom.
    pub fn n_dof(&self) -> usize {
        self.fe.n_dof()
    }

    /// Rail node of family member `j` (load position `j d / positions_per_bay` in the middle
    /// bay).
    fn load_node(&self, j: usize) -> usize {
        let bay = (self.p.n_sleepers - 1) / 2;
        bay * self.p.elements_per_bay + j * (self.p.elements_per_bay / self.p.positions_per_bay)
    }

    /// Rail deflection at `x` (model coordinate) from nodal values `w`, `th` (`[k][node]`
    /// layout), sample `k`.
    fn deflection(&self, w: &[f64], th: &[f64], k: usize, x: f64) -> f64 {
        let Some((e, sh, _, _)) = self.fe.element_shape(x) else { return 0.0 };
        let r = k * self.n_nodes;
        sh[0] * w[r + e] + sh[1] * th[r + e] + sh[2] * w[r + e + 1] + sh[3] * th[r + e + 1]
    }

    /// Newmark run of family member `j`: unit step force at its load node, `n` samples at `dt`.
    fn run(&self, j: usize, dt: f64, n: usize) -> Run {
        let nd = self.n_dof();
        let nn = self.n_nodes;
        let hdt = dt / SUBSTEPS as f64;
        let (a0, a1, a2) = (4.0 / (hdt * hdt), 2.0 / hdt, 4.0 / hdt);
        let s = SymBand::lin_comb(1.0, &self.fe.k, a1, &self.fe.c);
        let s = SymBand::lin_comb(1.0, &s, a0, &self.fe.m);
        // Positive definite by construction (K >= 0 grounded by the ballast, M > 0).
        let s_fact = BandedLdlt::new(&s).expect("effective Newmark matrix K + 2C/dt + 4M/dt^2 is positive definite");
        let load = self.idx_w[self.load_node(j)];
        let mut f = vec![0.0; nd];
        f[load] = 1.0;
        let (mut u, mut v) = (vec![0.0; nd], vec![0.0; nd]);
        let mut acc = f.clone();
        self.m_fact.solve(&mut acc, 1);
        let mut ur = vec![0.0; nd];
        let (mut t1, mut t2, mut rhs) = (vec![0.0; nd], vec![0.0; nd], vec![0.0; nd]);
        let mut out = Run { w: vec![0.0; nn * n], th: vec![0.0; nn * n], w_ramp: vec![0.0; nn * n], th_ramp: vec![0.0; nn * n] };
        for k in 1..n {
            for _ in 0..SUBSTEPS {
                for i in 0..nd {
                    t1[i] = a0 * u[i] + a2 * v[i] + acc[i];
                    t2[i] = a1 * u[i] + v[i];
                }
                SymBand::mul2(&self.fe.m, &t1, &self.fe.c, &t2, &mut rhs);
                rhs[load] += 1.0;
                s_fact.solve(&mut rhs, 1);
                for i in 0..nd {
                    let un = rhs[i];
                    let an = a0 * (un - u[i]) - a2 * v[i] - acc[i];
                    v[i] += 0.5 * hdt * (acc[i] + an);
                    ur[i] += 0.5 * hdt * (u[i] + un);
                    acc[i] = an;
                    u[i] = un;
                }
            }
            let row = k * nn;
            for i in 0..nn {
                out.w[row + i] = u[self.idx_w[i]];
                out.th[row + i] = u[self.idx_th[i]];
                out.w_ramp[row + i] = ur[self.idx_w[i]];
                out.th_ramp[row + i] = ur[self.idx_th[i]];
            }
        }
        out
    }

    fn cached_run(&self, j: usize, dt: f64, n: usize) -> std::sync::Arc<Slot> {
        let slot = {
            let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
            match cache.iter().find(|r| r.member == j && r.dt == dt && r.n == n) {
                Some(r) => r.clone(),
                None => {
                    if cache.len() > 2 * rayon::current_num_threads() {
                        cache.remove(0);
                    }
                    let r = std::sync::Arc::new(Slot { member: j, dt, n, run: std::sync::OnceLock::new() });
                    cache.push(r.clone());
                    r
                }
            }
        };
        // Outside the lock: other members' runs proceed on other threads meanwhile.
        slot.run.get_or_init(|| self.run(j, dt, n));
        slot
    }

    /// The two family members around `source_x` and the weight of the second.
    fn members(&self, source_x: f64) -> (usize, usize, f64) {
        let pp = self.p.positions_per_bay;
        let u = source_x.rem_euclid(self.p.sleeper_spacing) / self.p.sleeper_spacing * pp as f64;
        let j = (u.floor() as usize).min(pp - 1);
        let th = (u - j as f64).clamp(0.0, 1.0);
        if th > 1.0 - SNAP {
            (j + 1, j + 1, 0.0)
        } else {
            (j, j + 1, if th < SNAP { 0.0 } else { th })
        }
    }

    /// Static rail deflection [m/N] at offset `dx` from a unit load at family member `j`.
    fn static_member(&self, j: usize, dx: f64) -> f64 {
        let mut u = vec![0.0; self.n_dof()];
        u[self.idx_w[self.load_node(j)]] = 1.0;
        self.k_fact.solve(&mut u, 1);
        let w: Vec<f64> = self.idx_w.iter().map(|&i| u[i]).collect();
        let th: Vec<f64> = self.idx_th.iter().map(|&i| u[i]).collect();
        self.deflection(&w, &th, 0, self.load_node(j) as f64 * self.h + dx)
    }
}

impl GreensFunction for DiscreteTrack {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        let n = step.len();
        assert!(ramp.len() == n, "sample: step and ramp lengths differ");
        if n == 0 {
            return;
        }
        let (j0, j1, th) = self.members(source.x);
        let dx = receiver.x - source.x;
        // The two members' runs are independent: on two threads when both are needed.
        let (s0, s1) = if th > 0.0 {
            let (a, b) = rayon::join(|| self.cached_run(j0, dt, n), || self.cached_run(j1, dt, n));
            (a, Some(b))
        } else {
            (self.cached_run(j0, dt, n), None)
        };
        let r0 = s0.run.get().expect("computed by cached_run");
        let r1 = s1.as_ref().map(|s| s.run.get().expect("computed by cached_run"));
        let x0 = self.load_node(j0) as f64 * self.h + dx;
        let x1 = self.load_node(j1) as f64 * self.h + dx;
        for k in 0..n {
            let mut s = self.deflection(&r0.w, &r0.th, k, x0);
            let mut q = self.deflection(&r0.w_ramp, &r0.th_ramp, k, x0);
            if let Some(r1) = r1 {
                s += th * (self.deflection(&r1.w, &r1.th, k, x1) - s);
                q += th * (self.deflection(&r1.w_ramp, &r1.th_ramp, k, x1) - q);
            }
            step[k] = s;
            ramp[k] = q;
        }
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        let (j0, j1, th) = self.members(source.x);
        let dx = receiver.x - source.x;
        let a = self.static_member(j0, dx);
        Some(a + th * (self.static_member(j1, dx) - a))
    }
    fn translation_invariant(&self) -> bool {
        false
    }
    fn source_period(&self) -> Option<SourcePeriod> {
        Some(SourcePeriod { period: self.p.sleeper_spacing, phases: self.p.positions_per_bay })
    }
}
