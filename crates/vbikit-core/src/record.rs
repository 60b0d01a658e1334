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
use crate::coupling::step::CoupledStep;
use crate::error::{CoreError, Result};
use crate::observe::Extremes;
use crate::simulation::{OutputSpec, SimulationResult, SimulationSpec, VehicleHistory, ENERGY_TERMS};
use crate::structure::beam::SupportKind;
use crate::structure::{NewmarkCarrier, ShapeVec, Structure};
use crate::vehicle::{NewmarkVehicle, Vehicle};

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
    if o.histories {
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
    let per_position = if spec.bridge.as_ref().is_some_and(|b| b.beam.has_torsion()) { 7.0 } else { 6.0 };
    let per_step = 1.0 + 4.0 * n_wheels as f64 + 3.0 * n_vehicle_dofs as f64 + per_position * n_p + if o.energy { ENERGY_TERMS.len() as f64 } else { 0.0 };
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
/// [`Recorder::position_extremes`].
const POSITION_QUANTITIES: [(&str, &str); 6] = [
    ("displacement", "m"),
    ("velocity", "m/s"),
    ("acceleration", "m/s^2"),
    ("bending_moment", "N m"),
    ("static_displacement", "m"),
    ("static_bending_moment", "N m"),
];

pub struct Recorder<'a> {
    structure: Option<&'a dyn Structure>,
    every: usize,
    histories: bool,
    history_every: usize,
    /// Time of the previous step (the contact work's trapezoidal rule).
    prev_time: f64,
    /// What `outputs.vehicles` and `outputs.reductions` ask for (`record/select.rs`).
    req: Requested,
    /// The contact ranges of the recorded vehicles (consecutive ones merged): the wheel
    /// columns, in order.
    wheel_ranges: Vec<(usize, usize)>,
    wheel_extremes: Extremes,
    /// The quantities of [`POSITION_QUANTITIES`] reduced at every output position (those
    /// asked for, and those the DAF needs), in that order: one reducer over `n_q n_p`
    /// channels (the `k`-th of them at position `p` is channel `k n_p + p`), so that a step
    /// updates them in one pass.
    position_extremes: Extremes,
    position_reduced: Vec<usize>,
    /// Per quantity: computed on every step (reduced), not only on the kept ones.
    position_needed: [bool; 6],
    /// Scratch: the reduced quantities' values when they are not all six.
    position_gather: Vec<f64>,
    /// Per recorded vehicle: displacement, velocity, acceleration of its DOFs (no channels
    /// for a quantity not asked for).
    vehicle_extremes: Vec<[Extremes; 3]>,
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
    /// Scratch: one step's contact forces (the wheels' reducers take a row).
    wheel_values: Vec<f64>,
    /// Influence vectors K^-1 N_p and K^-1 m_p, each n_b long.
    psi_disp: Vec<Vec<f64>>,
    psi_moment: Vec<Vec<f64>>,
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
        let mut psi_disp = Vec::new();
        let mut psi_moment = Vec::new();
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
                    psi_disp.push(cols[p * n_b..(p + 1) * n_b].to_vec());
                    psi_moment.push(cols[(n_p + p) * n_b..(n_p + p + 1) * n_b].to_vec());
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
        let mut out = SimulationResult::default();
        let mut wheel_ranges: Vec<(usize, usize)> = Vec::new();
        let mut start = 0;
        let static_loads: Vec<f64> = vehicles.iter().map(|v| v.static_wheel_loads()).collect::<Result<Vec<_>>>()?.concat();
        for (i, v) in vehicles.iter().enumerate() {
            let (n, n_w) = (v.n_dof(), v.wheels.len());
            let recorded = req.vehicles.binary_search(&i).is_ok();
            let mut h = VehicleHistory { name: v.name.clone(), dof_names: v.dof_names.clone(), ..Default::default() };
            if recorded {
                for a in [&mut h.displacement, &mut h.velocity, &mut h.acceleration] {
                    reserve(a, n_t.saturating_mul(n))?;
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
        reserve(&mut out.time, n_t)?;
        for v in [&mut out.contact_force, &mut out.wheel_position, &mut out.road_input, &mut out.deflection_under_wheel] {
            reserve(v, n_t.saturating_mul(n_wheels))?;
        }
        for v in [
            &mut out.displacement,
            &mut out.velocity,
            &mut out.acceleration,
            &mut out.bending_moment,
            &mut out.static_displacement,
            &mut out.static_bending_moment,
        ] {
            reserve(v, n_t.saturating_mul(n_p))?;
        }
        if has_torsion {
            reserve(&mut out.twist, n_t.saturating_mul(n_p))?;
        }
        out.contact_lost = vec![false; n_wheels];
        out.first_loss_time = vec![f64::NAN; n_wheels];
        out.node_x = if all_nodes { node_x.to_vec() } else { vec![] };
        out.deck_peak_displacement = f64::NAN;
        out.deck_peak_x = f64::NAN;
        out.deck_peak_time = f64::NAN;
        if o.energy {
            reserve(&mut out.energy, n_t.saturating_mul(ENERGY_TERMS.len()))?;
        }
        if o.history_every == 0 {
            return Err(CoreError::config("outputs.history_every", 0, "must be >= 1"));
        }
        let n_b = structure.map_or(0, |s| s.n_dof());
        // The DAF needs the peaks of the displacement, the moment and their static parts.
        let position_needed: [bool; 6] = std::array::from_fn(|q| req.position(q) || (req.daf() && q != 1 && q != 2));
        let position_reduced: Vec<usize> = (0..6).filter(|&q| position_needed[q]).collect();
        Ok(Recorder {
            structure,
            every: o.every,
            histories: o.histories,
            history_every: o.history_every,
            prev_time: 0.0,
            wheel_extremes: Extremes::new(if req.contact_force() { n_wheels } else { 0 }),
            position_extremes: Extremes::new(position_reduced.len() * n_p),
            position_gather: vec![0.0; position_reduced.len() * n_p],
            position_reduced,
            position_needed,
            vehicle_extremes: req
                .vehicles
                .iter()
                .map(|&i| std::array::from_fn(|q| Extremes::new(if req.vehicle(q) { vehicles[i].n_dof() } else { 0 })))
                .collect(),
            wheel_ranges,
            position_values: vec![0.0; 6 * n_p],
            twist_extremes: Extremes::new(if req.twist() { twist_fn.len() } else { 0 }),
            all_nodes,
            energy_on: o.energy,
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
            psi_disp,
            psi_moment,
            buf: vec![0.0; n_b],
            work_power_prev: 0.0,
            work: 0.0,
            out,
            req,
            modal: None,
        })
    }

    /// Take the stepper's current state: reductions every step, histories on the kept steps.
    ///
    /// The reducers take each group's row at once (`Extremes::update_row`), the output
    /// positions' displacement, velocity and acceleration come from one pass over their
    /// functional, and the deck-peak scan of an FE deck is a branch-free maximum over the
    /// free nodes, with the node found again only on a step that raises the peak: the same
    /// numbers as channel-by-channel updates (tested bit for bit against them), with a
    /// quarter fewer instructions on the main job (README_BENCH.md, 2026-12-17).
    pub fn record<C: RecordedCarrier>(&mut self, st: &CoupledStep<'_, C, NewmarkVehicle>) {
        let t = st.time;
        let keep = self.histories && st.step_index.is_multiple_of(self.history_every);
        let o = &mut self.out;
        if keep {
            o.time.push(t);
        }
        // The wheel columns: the recorded vehicles' wheels, in order (`record/select.rs`).
        let mut col = 0;
        for &(a, b) in &self.wheel_ranges {
            for (w, f) in st.wheels[a..b].iter().zip(self.wheel_values[col..col + (b - a)].iter_mut()) {
                *f = w.contact_force;
                if keep {
                    o.contact_force.push(w.contact_force);
                    o.wheel_position.push(w.x);
                    o.road_input.push(w.r);
                    o.deflection_under_wheel.push(w.w);
                }
                if (w.contact_force < 0.0 || w.separated) && !o.contact_lost[col] {
                    o.contact_lost[col] = true;
                    o.first_loss_time[col] = t;
                }
                col += 1;
            }
        }
        if self.req.contact_force() {
            self.wheel_extremes.update_row(t, &self.wheel_values);
        }
        let vehicles = st.vehicles();
        let record_vehicle = |vh: &mut VehicleHistory, v: &NewmarkVehicle, ext: &mut [Extremes; 3]| {
            for (e, values) in ext.iter_mut().zip([v.displacement(), v.velocity(), v.acceleration()]) {
                e.update_row(t, values);
            }
            if keep {
                // `extend` over copied elements, not `extend_from_slice`: a few values each,
                // and the latter is a `memmove` call.
                vh.displacement.extend(v.displacement().iter().copied());
                vh.velocity.extend(v.velocity().iter().copied());
                vh.acceleration.extend(v.acceleration().iter().copied());
            }
        };
        if self.req.all_vehicles {
            for ((vh, v), ext) in o.vehicles.iter_mut().zip(vehicles).zip(self.vehicle_extremes.iter_mut()) {
                record_vehicle(vh, v, ext);
            }
        } else {
            for (&i, ext) in self.req.vehicles.iter().zip(self.vehicle_extremes.iter_mut()) {
                record_vehicle(&mut o.vehicles[i], &vehicles[i], ext);
            }
        }
        let (y, yd, ydd) = match st.carrier() {
            Some(c) => (c.displacement(), c.velocity(), c.acceleration()),
            None => (&[][..], &[][..], &[][..]),
        };
        if self.modal.is_none() {
            if let Some(m) = st.carrier().and_then(|c| c.modes()) {
                fn terms(fs: &[Functional]) -> Vec<&[(usize, f64)]> {
                    fs.iter().map(|f| &f.terms[..]).collect()
                }
                self.modal = Some(modal_readout::ModalReadout::new(m, &terms(&self.disp_fn), &terms(&self.moment_fn), &terms(&self.node_fn)));
            }
        }
        let n_p = self.positions.len();
        let need = self.position_needed;
        let any_reduced = !self.position_reduced.is_empty();
        if n_p > 0 && (keep || any_reduced) {
            let pv = &mut self.position_values;
            if let Some(m) = &self.modal {
                // A carrier in modal coordinates: every quantity from the modal rows at once.
                m.positions(y, yd, ydd, pv, n_p);
            } else {
                if keep || need[1] || need[2] {
                    for p in 0..n_p {
                        [pv[p], pv[n_p + p], pv[2 * n_p + p]] = self.disp_fn[p].apply3(y, yd, ydd);
                    }
                } else if need[0] {
                    // `apply3`'s first sum alone: the same value.
                    for p in 0..n_p {
                        pv[p] = self.disp_fn[p].apply(y);
                    }
                }
                if keep || need[3] {
                    for p in 0..n_p {
                        pv[3 * n_p + p] = self.moment_fn[p].apply(y);
                    }
                }
            }
            // Quasi-static response: the wheels' shape vectors are the stepper's own (same x);
            // only the vehicles on the carrier have wheels with a shape (the others add no
            // term), visited in contact order as over every wheel (every vehicle at t = 0,
            // before the step has said which are on).
            if let Some(c) = st.carrier().filter(|_| keep || need[4] || need[5]) {
                for p in 0..n_p {
                    let (mut sd, mut sm) = (0.0, 0.0);
                    let first = st.step_index == 0;
                    for (i, _) in st.vehicle_on_carrier().iter().enumerate().filter(|v| first || *v.1) {
                        for j in st.vehicle_contacts(i) {
                            let sh = c.shape_under(j);
                            if sh.len == 0 {
                                continue;
                            }
                            let load = -self.static_loads[j];
                            sd += load * sh.dot(&self.psi_disp[p]);
                            sm += load * sh.dot(&self.psi_moment[p]);
                        }
                    }
                    pv[4 * n_p + p] = sd;
                    pv[5 * n_p + p] = sm;
                }
            }
            if self.position_reduced.len() == 6 {
                self.position_extremes.update_row(t, pv);
            } else if any_reduced {
                for (k, &q) in self.position_reduced.iter().enumerate() {
                    self.position_gather[k * n_p..(k + 1) * n_p].copy_from_slice(&pv[q * n_p..(q + 1) * n_p]);
                }
                self.position_extremes.update_row(t, &self.position_gather);
            }
            if keep {
                for (q, h) in
                    [&mut o.displacement, &mut o.velocity, &mut o.acceleration, &mut o.bending_moment, &mut o.static_displacement, &mut o.static_bending_moment]
                        .into_iter()
                        .enumerate()
                {
                    h.extend(pv[q * n_p..(q + 1) * n_p].iter().copied());
                }
            }
        }
        if !self.twist_fn.is_empty() && (keep || self.req.twist()) {
            let reduce = self.twist_extremes.n_channels() > 0;
            for (p, f) in self.twist_fn.iter().enumerate() {
                let phi = f.apply(y);
                if reduce {
                    self.twist_extremes.update(p, t, phi);
                }
                if keep {
                    o.twist.push(phi);
                }
            }
            if reduce {
                self.twist_extremes.end_step();
            }
        }
        if self.req.deck_peak() {
            if let Some(m) = self.modal.as_mut() {
                if let Some((node, w)) = m.scan(y, self.deck_peak_abs) {
                    self.deck_peak_abs = w.abs();
                    (self.out.deck_peak_displacement, self.out.deck_peak_x, self.out.deck_peak_time) = (w, self.node_x[node], t);
                }
            } else {
                self.scan_deck_peak(y, t);
            }
        }
        let o = &mut self.out;
        if self.all_nodes && st.step_index.is_multiple_of(self.every) {
            o.nodal_time.push(t);
            for f in &self.node_fn {
                o.nodal_displacement.push(f.apply(y));
            }
            for f in &self.node_fn {
                o.nodal_velocity.push(f.apply(yd));
            }
            for f in &self.node_fn {
                o.nodal_acceleration.push(f.apply(ydd));
            }
            for f in &self.node_slope_fn {
                o.nodal_rotation.push(f.apply(y));
            }
        }
        if self.energy_on {
            self.record_energy(st, keep);
        }
        self.prev_time = t;
    }
}

// The deck-peak scan, the energy terms and the end of a run.
mod finish;
