//! Recording a run: per-step histories at the output positions, per wheel, per vehicle DOF,
//! optionally every node and the energy terms; the quasi-static counterparts by influence
//! lines; dynamic amplification at the end.
//!
//! Decisions:
//! - Default output positions: the middle of every span (between consecutive vertical
//!   supports), so a continuous bridge is not reported at its interior support; besides, the
//!   deck's overall peak |w| is scanned at every node every step (with where and when it
//!   occurred; nodal resolution, O(n_nodes) a step, one coordinate per node on an FE beam).
//! - Bending moment at a point is `EI w''` from the shape functions; where the point is an
//!   element node (curvature of cubic elements jumps there) the moments of the two adjacent
//!   elements are averaged.
//! - The quasi-static response at output point p is `sum_j (-W_j) N_j . psi_p` with the
//!   influence vector `psi_p = K^-1 N_p` (Maxwell–Betti), computed once: O(n_wheels) per step.

use nalgebra::{DMatrix, DVector};

use crate::contact::Carrier;
use crate::error::{CoreError, Result};
use crate::observe::Extremes;
use crate::simulation::{OutputSpec, SimulationResult, SimulationSpec, VehicleHistory, ENERGY_TERMS};
use crate::structure::beam::SupportKind;
use crate::structure::{NewmarkCarrier, ShapeVec, Structure};
use crate::vehicle::Vehicle;

// The shared time loop, draining rows and the checkpoint state (streamed runs, `stream.rs`).
mod streamed;
pub(crate) use streamed::advance;
// The reductions of a result from its full histories, and the table rows of a reducer.
mod reduce;
// The recorder's functionals in modal form, for a carrier in modal coordinates.
mod modal_readout;
use reduce::push_extremes;
pub(crate) use reduce::reduce_histories;
// What `outputs.vehicles` and `outputs.reductions` ask for, and their rules.
pub mod select;
use select::Requested;

/// What the recorder reads of a carrier beyond the seam: the structure's coordinates and the
/// shape vectors under the contacts. A carrier without structure coordinates (a
/// Green's-function track) gives empty ones; its runs record no structure histories.
pub trait RecordedCarrier: Carrier {
    fn displacement(&self) -> &[f64];
    fn velocity(&self) -> &[f64];
    fn acceleration(&self) -> &[f64];
    fn shape_under(&self, j: usize) -> &ShapeVec;
    /// The deck's modes when the coordinates above are all of them, modal (the spectral
    /// structure step): the recorder then reads its functionals as modal rows
    /// (`record/modal_readout.rs`). `None`: the structure's own coordinates.
    fn modes(&self) -> Option<&crate::structure::SpectralModes> {
        None
    }
}

impl RecordedCarrier for NewmarkCarrier<'_> {
    fn displacement(&self) -> &[f64] {
        NewmarkCarrier::displacement(self)
    }
    fn velocity(&self) -> &[f64] {
        NewmarkCarrier::velocity(self)
    }
    fn acceleration(&self) -> &[f64] {
        NewmarkCarrier::acceleration(self)
    }
    fn shape_under(&self, j: usize) -> &ShapeVec {
        NewmarkCarrier::shape_under(self, j)
    }
}

/// The spectral structure step: modal coordinates, read through its modes.
impl RecordedCarrier for crate::structure::SpectralCarrier<'_> {
    fn displacement(&self) -> &[f64] {
        crate::structure::SpectralCarrier::displacement(self)
    }
    fn velocity(&self) -> &[f64] {
        crate::structure::SpectralCarrier::velocity(self)
    }
    fn acceleration(&self) -> &[f64] {
        crate::structure::SpectralCarrier::acceleration(self)
    }
    fn shape_under(&self, j: usize) -> &ShapeVec {
        crate::structure::SpectralCarrier::shape_under(self, j)
    }
    fn modes(&self) -> Option<&crate::structure::SpectralModes> {
        Some(crate::structure::SpectralCarrier::modes(self))
    }
}

static NO_SHAPE: std::sync::LazyLock<ShapeVec> = std::sync::LazyLock::new(|| ShapeVec::with_capacity(0));

impl RecordedCarrier for crate::track::carrier::GreensCarrier {
    fn displacement(&self) -> &[f64] {
        &[]
    }
    fn velocity(&self) -> &[f64] {
        &[]
    }
    fn acceleration(&self) -> &[f64] {
        &[]
    }
    fn shape_under(&self, _j: usize) -> &ShapeVec {
        &NO_SHAPE
    }
}

/// One vehicle's data for the energy terms.
#[derive(Debug, Clone)]
pub struct VehicleEnergyData {
    pub mass: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// Gravity load [N], upward positive.
    pub gravity: DVector<f64>,
    /// Static displacement of the vehicle DOFs from their unloaded positions (on rigid ground).
    pub z_static: DVector<f64>,
}

/// A fixed linear functional of the structure's coordinates: `sum coef * q[idx]`.
#[derive(Debug, Clone, Default)]
struct Functional {
    terms: Vec<(usize, f64)>,
}

impl Functional {
    #[inline]
    fn apply(&self, q: &[f64]) -> f64 {
        self.terms.iter().map(|&(i, c)| c * q[i]).sum()
    }
    /// [`Functional::apply`] to three vectors in one pass over the terms (the same sums, in
    /// the same order, from the same start as `Iterator::sum`).
    #[inline]
    fn apply3(&self, a: &[f64], b: &[f64], c: &[f64]) -> [f64; 3] {
        let zero: f64 = std::iter::empty::<f64>().sum();
        let mut s = [zero; 3];
        for &(i, k) in &self.terms {
            s[0] += k * a[i];
            s[1] += k * b[i];
            s[2] += k * c[i];
        }
        s
    }
    fn add(&mut self, i: usize, c: f64) {
        match self.terms.iter_mut().find(|t| t.0 == i) {
            Some(t) => t.1 += c,
            None => self.terms.push((i, c)),
        }
    }
}

/// Number of recorded rows of the per-step histories of a run of `n_steps` steps.
fn history_rows(o: &OutputSpec, n_steps: usize) -> usize {
    if o.histories.any() {
        n_steps / o.history_every.max(1) + 1
    } else {
        0
    }
}

/// The bytes the recorder reserves for a run of `n_steps` steps (the histories are kept for
/// every `outputs.history_every`-th step, the nodal ones every `outputs.every`-th): claimed
/// during validation, so that a two-day recording is refused naming the field instead of
/// aborting.
/// Only the vehicles of `outputs.vehicles` count (`vehicles`: the run's built vehicles).
pub fn estimated_bytes(spec: &SimulationSpec, n_steps: usize, vehicles: &[Vehicle], n_nodes: usize) -> Result<f64> {
    let o = &spec.outputs;
    let req = select::resolve(o, vehicles.len())?;
    let n_wheels: usize = req.vehicles.iter().map(|&i| vehicles[i].wheels.len()).sum();
    let n_vehicle_dofs: usize = req.vehicles.iter().map(|&i| vehicles[i].n_dof()).sum();
    let n_t = history_rows(o, n_steps) as f64;
    let has_bridge = spec.bridge.is_some();
    let n_p = if has_bridge { o.positions.as_ref().map_or_else(|| default_positions(spec).len(), |p| p.len()) } else { 0 } as f64;
    // time; 4 per wheel; 3 per vehicle DOF; 6 per position (7 with the twist); 7 energy
    // terms; 4 per node (w, its rate and acceleration, and the rotation dw/dx).
    // Only the histories `outputs.histories` asks for (`record/select.rs`).
    let count = |r: std::ops::Range<usize>| req.histories[r].iter().filter(|&&h| h).count() as f64;
    let twist = if spec.bridge.as_ref().is_some_and(|b| b.beam.has_torsion()) { count(10..11) } else { 0.0 };
    let per_position = count(4..10) + twist;
    let energy = if req.energy_history() { ENERGY_TERMS.len() as f64 } else { 0.0 };
    let per_step = 1.0 + count(0..4) * n_wheels as f64 + count(11..14) * n_vehicle_dofs as f64 + per_position * n_p + energy;
    let nodal = if o.all_nodes && has_bridge { (n_steps / o.every.max(1)) as f64 + 1.0 } else { 0.0 } * (1.0 + 4.0 * n_nodes as f64);
    Ok(8.0 * (n_t * per_step + nodal))
}

/// The output positions without `outputs.positions`: the middle of every span between
/// consecutive vertical supports (pinned, fixed, vertical spring), or the middle of the deck
/// when there are fewer than two. (The deck's overall peak is recorded besides.)
pub fn default_positions(spec: &SimulationSpec) -> Vec<f64> {
    let Some(b) = &spec.bridge else { return vec![] };
    let x = &b.beam.node_x;
    let mut xs: Vec<f64> =
        b.beam.supports.iter().filter(|s| !matches!(s.kind, SupportKind::RotationalSpring { .. })).filter_map(|s| x.get(s.node).copied()).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < 2 {
        return vec![0.5 * b.beam.length()];
    }
    xs.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

fn reserve(v: &mut Vec<f64>, n: usize) -> Result<()> {
    crate::error::try_reserve(v, n, "outputs")
}

/// The per-position quantities, in the order of their channel groups in
/// the recorder's reducers (`record/reduced.rs`).
const POSITION_QUANTITIES: [(&str, &str); 6] = [
    ("displacement", "m"),
    ("velocity", "m/s"),
    ("acceleration", "m/s^2"),
    ("bending_moment", "N m"),
    ("static_displacement", "m"),
    ("static_bending_moment", "N m"),
];

#[derive(Clone)]
pub struct Recorder<'a> {
    /// The structure of the energy terms (`None` in a prepared model's set-up, [`Recorder::for_run`]).
    structure: Option<&'a dyn Structure>,
    every: usize,
    /// Some history is kept (`outputs.histories`; which ones: `req.histories`).
    any_history: bool,
    history_every: usize,
    /// Time of the previous step (the contact work's trapezoidal rule).
    prev_time: f64,
    /// What `outputs.vehicles` and `outputs.reductions` ask for (`record/select.rs`).
    req: Requested,
    /// The contact ranges of the recorded vehicles (consecutive ones merged): the wheel
    /// columns, in order.
    wheel_ranges: Vec<(usize, usize)>,
    /// The reduced quantities (contact force, the position quantities, the vehicles'), in
    /// their table order: each reduced online or from its history (`record/reduced.rs`).
    groups: Vec<reduced::Group>,
    /// Every online-reduced channel in one reducer (one row a step, `Extremes::update_row`):
    /// the wheels' contact forces first, then the position quantities, then the vehicles'.
    online: Extremes,
    /// Scratch: one step's row of `online`.
    online_row: Vec<f64>,
    /// The contact forces are reduced online (the first `n_wheels` channels of the row).
    online_wheels: bool,
    /// Every position quantity is reduced online: the step's position values are computed
    /// straight into the row (`6 n_p` channels from `n_wheels` on); else the online ones are
    /// copied from `position_values`: (quantity, offset in the row).
    online_positions_in_row: bool,
    online_positions: Vec<(usize, usize)>,
    /// (recorded vehicle's index, quantity, offset in the row) of the online vehicle groups.
    online_vehicles: Vec<(usize, usize, usize)>,
    /// The quantities of [`POSITION_QUANTITIES`] reduced (asked for, or needed by the DAF).
    position_reduced: Vec<usize>,
    /// Per quantity: computed on every step (reduced), not only on the kept ones.
    position_needed: [bool; 6],
    /// The histories asked for (`req.histories` when some is kept, else none).
    kept: [bool; 15],
    /// History rows written since the last hand-over, and the rows the fixed-width history
    /// arrays hold (they are sized for the run and written by index, `record/per_step.rs`).
    rows: usize,
    rows_cap: usize,
    /// The contact force is reduced with no recorded wheel: its (empty) reducer's group,
    /// which still counts the steps (as the checkpoints have it).
    empty_wheels: Option<usize>,
    /// The twist at the output positions (no channels without torsion).
    twist_extremes: Extremes,
    /// Scratch for one step's values at the output positions (6 quantities x n_p).
    position_values: Vec<f64>,
    all_nodes: bool,
    energy_on: bool,
    ev: Vec<VehicleEnergyData>,
    n_wheels: usize,
    static_loads: Vec<f64>,
    positions: Vec<f64>,
    disp_fn: Vec<Functional>,
    moment_fn: Vec<Functional>,
    /// The twist phi at each output position (empty without torsion).
    twist_fn: Vec<Functional>,
    node_fn: Vec<Functional>,
    /// dw/dx at every node (recorded with `all_nodes`: with w it fixes the deck's Hermite
    /// shape between the nodes, for the FE and the modal forms alike).
    node_slope_fn: Vec<Functional>,
    node_x: Vec<f64>,
    /// |w| of the deck's peak so far (-1 before the first record).
    deck_peak_abs: f64,
    /// The nodes whose w is one coordinate times a coefficient (every free node of an FE
    /// beam; restrained nodes read none and are left out, their |w| is 0), in node order:
    /// (node, coordinate, coefficient). `None` when some node reads more than one coordinate
    /// (a modal deck): the deck-peak scan then applies every node's functional.
    node_single: Option<(Vec<usize>, Vec<usize>, Vec<f64>)>,
    /// Scratch: one step's contact forces when they are not reduced online.
    wheel_values: Vec<f64>,
    /// Influence vectors K^-1 N_p and K^-1 m_p of each output position, interleaved by DOF:
    /// `psi[p n_b + i] = [(K^-1 N_p)_i, (K^-1 m_p)_i]` (both quasi-static terms of a wheel in
    /// one pass over its shape vector).
    psi: Vec<[f64; 2]>,
    buf: Vec<f64>,
    work_power_prev: f64,
    work: f64,
    out: SimulationResult,
    /// The functionals as modal rows when the carrier's coordinates are modal (built at the
    /// first record).
    modal: Option<modal_readout::ModalReadout>,
}

impl<'a> Recorder<'a> {
    pub fn new(
        spec: &SimulationSpec,
        structure: Option<&'a dyn Structure>,
        node_x: &[f64],
        vehicles: &[Vehicle],
        n_steps: usize,
        ev: Vec<VehicleEnergyData>,
    ) -> Result<Self> {
        let mut r = Recorder::set_up(spec, structure, node_x, vehicles, n_steps, ev)?;
        r.structure = structure;
        Ok(r)
    }

    /// A recorder for a run of `n_steps` steps on `structure` (the one this set-up was built
    /// on) from a set-up built once ([`Recorder::set_up`], kept by a prepared model): a copy
    /// with its histories sized for the run, the same recorder [`Recorder::new`] builds (its
    /// functionals, influence vectors and reducers are the spec's, not the run's).
    pub fn for_run(set_up: &Recorder<'static>, structure: Option<&'a dyn Structure>, n_steps: usize, ev: Vec<VehicleEnergyData>) -> Result<Self> {
        let mut r: Recorder<'a> = set_up.clone();
        debug_assert!(r.rows == 0 && r.prev_time == 0.0, "a set-up that has not recorded");
        r.structure = structure;
        r.ev = ev;
        r.presize_histories(n_steps)?;
        Ok(r)
    }

    /// Every history sized for a run of `n_steps` steps, as [`Recorder::set_up`] sizes them.
    fn presize_histories(&mut self, n_steps: usize) -> Result<()> {
        let n_t = if self.any_history { n_steps / self.history_every.max(1) + 1 } else { 0 };
        let (n_w, n_p, h) = (self.n_wheels, self.positions.len(), self.kept);
        let o = &mut self.out;
        if h.contains(&true) {
            presize(&mut o.time, n_t, 1)?;
        }
        for (k, v) in [&mut o.contact_force, &mut o.wheel_position, &mut o.road_input, &mut o.deflection_under_wheel].into_iter().enumerate() {
            if h[k] {
                presize(v, n_t, n_w)?;
            }
        }
        for (q, v) in
            [&mut o.displacement, &mut o.velocity, &mut o.acceleration, &mut o.bending_moment, &mut o.static_displacement, &mut o.static_bending_moment]
                .into_iter()
                .enumerate()
        {
            if h[4 + q] {
                presize(v, n_t, n_p)?;
            }
        }
        for &i in &self.req.vehicles {
            let vh = &mut o.vehicles[i];
            let n = vh.dof_names.len();
            for (q, v) in [&mut vh.displacement, &mut vh.velocity, &mut vh.acceleration].into_iter().enumerate() {
                if h[11 + q] {
                    presize(v, n_t, n)?;
                }
            }
        }
        if h[10] && !self.twist_fn.is_empty() {
            o.twist = Vec::new();
            reserve(&mut o.twist, n_t.saturating_mul(n_p))?;
        }
        if self.energy_on {
            o.energy = Vec::new();
            reserve(&mut o.energy, n_t.saturating_mul(ENERGY_TERMS.len()))?;
        }
        self.rows_cap = n_t;
        Ok(())
    }
}

impl Recorder<'static> {
    /// The recorder of a run of `n_steps` steps, built on `structure` but holding none (the
    /// energy terms' structure is given by [`Recorder::new`] or [`Recorder::for_run`]): a
    /// prepared model builds it once, to validate the outputs, and each run copies it.
    pub fn set_up(
        spec: &SimulationSpec,
        structure: Option<&dyn Structure>,
        node_x: &[f64],
        vehicles: &[Vehicle],
        n_steps: usize,
        ev: Vec<VehicleEnergyData>,
    ) -> Result<Self> {
        let o = &spec.outputs;
        if o.every == 0 {
            return Err(CoreError::config("outputs.every", 0, "must be >= 1"));
        }
        let positions = match (structure, &o.positions) {
            (None, Some(p)) if !p.is_empty() => return Err(CoreError::config("outputs.positions", format!("{p:?}"), "output positions need a bridge")),
            (None, _) => vec![],
            (Some(_), None) => default_positions(spec),
            (Some(s), Some(p)) => {
                for (i, &x) in p.iter().enumerate() {
                    if !(x.is_finite() && x >= 0.0 && x <= s.length()) {
                        return Err(CoreError::config(format!("outputs.positions[{i}]"), x, format!("must lie on the deck, 0 <= x <= {}", s.length())));
                    }
                }
                p.clone()
            }
        };
        let lateral = match &o.lateral_positions {
            None => vec![0.0; positions.len()],
            Some(ys) => {
                if ys.len() != positions.len() {
                    return Err(CoreError::config(
                        "outputs.lateral_positions",
                        format!("{} values", ys.len()),
                        format!("needs one lateral position per output position ({})", positions.len()),
                    ));
                }
                for (i, &y) in ys.iter().enumerate() {
                    crate::error::require_finite(&format!("outputs.lateral_positions[{i}]"), y)?;
                }
                ys.clone()
            }
        };
        let has_torsion = spec.bridge.as_ref().is_some_and(|b| b.beam.has_torsion());
        let mut shape = ShapeVec::with_capacity(structure.map_or(0, |s| s.max_nnz()));
        let mut disp_fn = Vec::new();
        let mut moment_fn = Vec::new();
        let mut twist_fn = Vec::new();
        let mut psi = Vec::new();
        if let Some(s) = structure {
            let n_b = s.n_dof();
            let len = s.length();
            for (&x, &y) in positions.iter().zip(&lateral) {
                s.shape_at(x, y, &mut shape);
                disp_fn.push(Functional { terms: (0..shape.len).map(|k| (shape.idx[k], shape.n[k])).collect() });
                if has_torsion {
                    // phi = w(x, 1) - w(x, 0): the shape is linear in y (`structure/torsion.rs`).
                    let mut f = Functional::default();
                    s.shape_at(x, 1.0, &mut shape);
                    (0..shape.len).for_each(|k| f.add(shape.idx[k], shape.n[k]));
                    s.shape_at(x, 0.0, &mut shape);
                    (0..shape.len).for_each(|k| f.add(shape.idx[k], -shape.n[k]));
                    twist_fn.push(f);
                }
                // Average the one-sided curvatures (they differ at element nodes).
                let delta = 1e-9 * len;
                let sides: Vec<f64> = [x - delta, x + delta].into_iter().filter(|&xs| xs >= 0.0 && xs <= len).collect();
                let mut m = Functional::default();
                for &xs in &sides {
                    s.shape_at(xs, 0.0, &mut shape);
                    let ei = s.flexural_rigidity_at(xs);
                    for k in 0..shape.len {
                        m.add(shape.idx[k], ei * shape.ddn[k] / sides.len() as f64);
                    }
                }
                moment_fn.push(m);
            }
            if !positions.is_empty() && n_b > 0 {
                let n_p = positions.len();
                let mut cols = vec![0.0; n_b * 2 * n_p];
                for p in 0..n_p {
                    for &(i, c) in &disp_fn[p].terms {
                        cols[p * n_b + i] += c;
                    }
                    for &(i, c) in &moment_fn[p].terms {
                        cols[(n_p + p) * n_b + i] += c;
                    }
                }
                s.factor(0.0, 0.0, 1.0)?.solve_in_place(&mut cols, 2 * n_p);
                for p in 0..n_p {
                    psi.extend((0..n_b).map(|i| [cols[p * n_b + i], cols[(n_p + p) * n_b + i]]));
                }
            }
        }
        let all_nodes = o.all_nodes && structure.is_some();
        // w at every node: recorded when `all_nodes`, and always scanned for the deck's peak
        // (zero coefficients dropped: a node of an FE beam reads one coordinate).
        let node_fn: Vec<Functional> = match structure {
            Some(s) => node_x
                .iter()
                .map(|&x| {
                    s.shape_at(x, 0.0, &mut shape);
                    Functional { terms: (0..shape.len).filter(|&k| shape.n[k] != 0.0).map(|k| (shape.idx[k], shape.n[k])).collect() }
                })
                .collect(),
            None => vec![],
        };
        let node_slope_fn: Vec<Functional> = match structure {
            Some(s) if all_nodes => node_x
                .iter()
                .map(|&x| {
                    s.shape_at(x, 0.0, &mut shape);
                    Functional { terms: (0..shape.len).filter(|&k| shape.dn[k] != 0.0).map(|k| (shape.idx[k], shape.dn[k])).collect() }
                })
                .collect(),
            _ => vec![],
        };

        let node_single = node_fn.iter().all(|f| f.terms.len() <= 1).then(|| {
            let terms: Vec<(usize, (usize, f64))> = node_fn.iter().enumerate().filter_map(|(n, f)| Some((n, *f.terms.first()?))).collect();
            (terms.iter().map(|t| t.0).collect(), terms.iter().map(|t| t.1 .0).collect(), terms.iter().map(|t| t.1 .1).collect())
        });
        let n_t = history_rows(o, n_steps);
        let req = select::resolve(o, vehicles.len())?;
        if o.history_every == 0 {
            return Err(CoreError::config("outputs.history_every", 0, "must be >= 1"));
        }
        let mut out = SimulationResult::default();
        let mut wheel_ranges: Vec<(usize, usize)> = Vec::new();
        let mut start = 0;
        let static_loads: Vec<f64> = vehicles.iter().map(|v| v.static_wheel_loads()).collect::<Result<Vec<_>>>()?.concat();
        for (i, v) in vehicles.iter().enumerate() {
            let (n, n_w) = (v.n_dof(), v.wheels.len());
            let recorded = req.vehicles.binary_search(&i).is_ok();
            let mut h = VehicleHistory { name: v.name.clone(), dof_names: v.dof_names.clone(), ..Default::default() };
            if recorded {
                for (q, a) in [&mut h.displacement, &mut h.velocity, &mut h.acceleration].into_iter().enumerate() {
                    if req.vehicle_history(q) {
                        presize(a, n_t, n)?;
                    }
                }
                out.wheel_vehicle.extend(std::iter::repeat_n(i, n_w));
                out.static_wheel_load.extend_from_slice(&static_loads[start..start + n_w]);
                match wheel_ranges.last_mut() {
                    Some(r) if r.1 == start => r.1 = start + n_w,
                    _ => wheel_ranges.push((start, start + n_w)),
                }
            }
            out.vehicles.push(h);
            start += n_w;
        }
        let n_wheels = out.wheel_vehicle.len();
        let n_p = positions.len();
        out.output_positions = positions.clone();
        if req.any_history() {
            presize(&mut out.time, n_t, 1)?;
        }
        for (k, v) in [&mut out.contact_force, &mut out.wheel_position, &mut out.road_input, &mut out.deflection_under_wheel].into_iter().enumerate() {
            if req.wheel_history(k) {
                presize(v, n_t, n_wheels)?;
            }
        }
        for (q, v) in [
            &mut out.displacement,
            &mut out.velocity,
            &mut out.acceleration,
            &mut out.bending_moment,
            &mut out.static_displacement,
            &mut out.static_bending_moment,
        ]
        .into_iter()
        .enumerate()
        {
            if req.position_history(q) {
                presize(v, n_t, n_p)?;
            }
        }
        if has_torsion && req.twist_history() {
            reserve(&mut out.twist, n_t.saturating_mul(n_p))?;
        }
        out.contact_lost = vec![false; n_wheels];
        out.first_loss_time = vec![f64::NAN; n_wheels];
        out.node_x = if all_nodes { node_x.to_vec() } else { vec![] };
        out.deck_peak_displacement = f64::NAN;
        out.deck_peak_x = f64::NAN;
        out.deck_peak_time = f64::NAN;
        if req.energy_history() {
            reserve(&mut out.energy, n_t.saturating_mul(ENERGY_TERMS.len()))?;
        }
        let n_b = structure.map_or(0, |s| s.n_dof());
        // The DAF needs the peaks of the displacement, the moment and their static parts.
        let position_needed: [bool; 6] = std::array::from_fn(|q| req.position(q) || (req.daf() && q != 1 && q != 2));
        let position_reduced: Vec<usize> = (0..6).filter(|&q| position_needed[q]).collect();
        // The reduced quantities, in table order; one kept at every step is reduced from its
        // history (`record/reduced.rs`), the others online in one row: wheels, positions,
        // vehicles.
        let every_step = req.any_history() && o.history_every == 1;
        let mut groups = Vec::new();
        let mut width = 0;
        let mut group = |source, n: usize, history: bool| {
            let online = (n > 0 && !(every_step && history)).then(|| {
                width += n;
                width - n
            });
            groups.push(reduced::Group { source, n, online, own: Extremes::new(if online.is_some() { 0 } else { n }) });
            online
        };
        let online_wheels_empty = req.contact_force() && n_wheels == 0;
        let online_wheels = req.contact_force() && group(reduced::Source::Wheels, n_wheels, req.wheel_history(0)).is_some();
        let mut online_positions = Vec::new();
        for &q in &position_reduced {
            if let Some(off) = group(reduced::Source::Position(q), n_p, req.position_history(q)) {
                online_positions.push((q, off));
            }
        }
        let mut online_vehicles = Vec::new();
        for (k, &i) in req.vehicles.iter().enumerate() {
            for q in (0..3).filter(|&q| req.vehicle(q)) {
                if let Some(off) = group(reduced::Source::Vehicle(k, q), vehicles[i].n_dof(), req.vehicle_history(q)) {
                    online_vehicles.push((k, q, off));
                }
            }
        }
        // Every position quantity online, right after the wheels: computed into the row.
        let online_positions_in_row = n_p > 0
            && online_positions.len() == 6
            && online_positions.iter().enumerate().all(|(k, &(_, off))| off == (if online_wheels { n_wheels } else { 0 }) + k * n_p);
        let kept = if req.any_history() { req.histories } else { [false; 15] };
        Ok(Recorder {
            structure: None,
            every: o.every,
            any_history: req.any_history(),
            history_every: o.history_every,
            prev_time: 0.0,
            online: Extremes::new(width),
            online_row: vec![0.0; width],
            online_wheels,
            online_positions_in_row,
            online_positions,
            online_vehicles,
            groups,
            position_reduced,
            position_needed,
            kept,
            rows: 0,
            rows_cap: n_t,
            empty_wheels: (online_wheels_empty).then_some(0),
            wheel_ranges,
            position_values: vec![0.0; 6 * n_p],
            twist_extremes: Extremes::new(if req.twist() { twist_fn.len() } else { 0 }),
            all_nodes,
            // The energy terms are a history only: not computed when it is not kept.
            energy_on: req.energy_history(),
            ev,
            n_wheels,
            static_loads,
            positions,
            disp_fn,
            moment_fn,
            twist_fn,
            node_fn,
            node_slope_fn,
            node_x: node_x.to_vec(),
            deck_peak_abs: -1.0,
            node_single,
            wheel_values: vec![0.0; n_wheels],
            psi,
            buf: vec![0.0; n_b],
            work_power_prev: 0.0,
            work: 0.0,
            out,
            req,
            modal: None,
        })
    }
}

// Histories sized for the run without a fill.
mod presize;
use presize::presize;

// One step's recording (`Recorder::record`).
mod per_step;
// The reduced quantities: online or from their kept histories.
mod reduced;
// The deck-peak scan, the energy terms and the end of a run.
mod finish;
