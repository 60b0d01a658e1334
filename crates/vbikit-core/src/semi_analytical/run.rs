//! One semi-analytical run: the time loop over the steps (split at the events where a wheel
//! enters or leaves the deck), the propagation of each interval, and the recording into the
//! same [`SimulationResult`] the Newmark solver returns.

use nalgebra::{DMatrix, DVector};

use nalgebra::Complex;

use super::harmonic::{FlatHarmonics, HarmonicFactors, HarmonicLoad};
use super::propagate::{propagate_expm, Decomposition, StepFactors};
use super::system::CoupledSystem;
use crate::error::{CoreError, Result};
use crate::excitation::Profile;
use crate::simulation::{RoughnessIntegrals, SimulationResult, VehicleHistory};

type C64 = Complex<f64>;

/// Progress callback: `(steps done, steps in all)`; `false` interrupts (as `simulate`'s).
pub type Progress<'p> = &'p mut dyn FnMut(usize, usize) -> bool;

/// What the recording needs besides the system.
#[derive(Debug, Clone)]
pub struct RecordPlan {
    pub positions: Vec<f64>,
    /// Lateral coordinate y [m] of each output position (empty: the centre line).
    pub lateral: Vec<f64>,
    /// Record the twist at the output positions (the beam has torsion).
    pub twist: bool,
    pub node_x: Vec<f64>,
    pub all_nodes: bool,
    pub every: usize,
    pub vehicle_names: Vec<(String, Vec<String>, usize)>,
    pub wheel_vehicle: Vec<usize>,
}

/// Counters of how the intervals were propagated (for tests and the docs' cost statements).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PropagationCounts {
    /// Intervals with no wheel on the deck: one decomposition reused (time-invariant).
    pub invariant: usize,
    /// Intervals with wheels on the deck: one decomposition of the frozen matrix each.
    pub frozen: usize,
    /// Intervals that fell back to the augmented matrix exponential.
    pub expm_fallback: usize,
    /// Decompositions computed.
    pub decompositions: usize,
}

/// The decomposition of the time-invariant system (no wheel on the deck), computed once.
struct InvariantCache {
    dec: Option<Decomposition>,
    a: DMatrix<f64>,
    factors: Option<StepFactors>,
}

/// Times in (t0, t1) at which a wheel crosses a deck end, sorted (bisection on the on-deck
/// state, which changes at most once per end crossed: the motion is monotone).
fn events(sys: &CoupledSystem, t0: f64, t1: f64) -> Vec<f64> {
    let mut ev = Vec::new();
    let Some(b) = &sys.bridge else { return ev };
    for j in 0..sys.wheels.len() {
        let (xa, xb) = (sys.wheel_x(j, t0).0, sys.wheel_x(j, t1).0);
        for end in [0.0, b.length] {
            if (xa - end) * (xb - end) < 0.0 {
                let (mut lo, mut hi) = (t0, t1);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if (sys.wheel_x(j, mid).0 - end) * (xa - end) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo <= 1e-14 * t1.abs().max(1e-300) {
                        break;
                    }
                }
                let te = 0.5 * (lo + hi);
                if te > t0 && te < t1 {
                    ev.push(te);
                }
            }
        }
    }
    ev.sort_by(f64::total_cmp);
    ev.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * t1.abs().max(1.0));
    ev
}

/// The state of the road forcing between intervals: the harmonic parts of each profile, the
/// last forcing evaluated (reused as the next interval's start when its mask is the same) and
/// the harmonic factors of the time-invariant decomposition.
struct Road<'r> {
    profiles: &'r [Profile],
    flat: Vec<Option<FlatHarmonics>>,
    closed_form: bool,
    last: Option<(f64, Vec<bool>, DVector<f64>)>,
    invariant_factors: Vec<(usize, HarmonicFactors)>,
    g: Vec<C64>,
}

/// Most harmonic factor sets kept for the time-invariant decomposition (each holds
/// 2 x harmonics x modes complex numbers).
const MAX_CACHED: usize = 8;

impl<'r> Road<'r> {
    fn new(profiles: &'r [Profile], mode: RoughnessIntegrals) -> Self {
        let closed_form = mode == RoughnessIntegrals::ClosedForm;
        let flat = profiles.iter().map(|p| if closed_form { FlatHarmonics::of(p) } else { None }).collect();
        Road { profiles, flat, closed_form, last: None, invariant_factors: Vec::new(), g: Vec::new() }
    }

    /// The forcing at t without the harmonic parts `mask` marks (the last one when it is it).
    fn forcing(&mut self, sys: &mut CoupledSystem, t: f64, mask: &[bool]) -> DVector<f64> {
        if let Some((tl, ml, f)) = &self.last {
            if *tl == t && ml == mask {
                return f.clone();
            }
        }
        sys.forcing_masked(t, self.profiles, mask)
    }

    /// Which wheels take their road's harmonics in closed form over `[ta, tb]`: a harmonic
    /// road, a tyre, a constant speed.
    fn mask(&self, sys: &CoupledSystem, ta: f64, tb: f64) -> Vec<bool> {
        (0..sys.wheels.len())
            .map(|j| {
                let w = &sys.wheels[j];
                self.closed_form
                    && self.flat[w.profile].is_some()
                    && w.dof.is_some()
                    && (w.tyre_stiffness != 0.0 || w.tyre_damping != 0.0)
                    && sys.constant_speed(j, ta, tb).is_some()
            })
            .collect()
    }

    /// The closed-form harmonic loads of the masked wheels over `[ta, tb]` for `dec`
    /// (`invariant`: its factors are cached across steps).
    #[allow(clippy::too_many_arguments)]
    fn loads(&mut self, sys: &mut CoupledSystem, dec: &Decomposition, f: &StepFactors, invariant: bool, mask: &[bool], ta: f64, tb: f64) -> Vec<HarmonicLoad> {
        let h = tb - ta;
        let nm = dec.alpha.len();
        let mut local: Vec<(usize, HarmonicFactors)> = Vec::new();
        let mut loads = Vec::new();
        for j in (0..sys.wheels.len()).filter(|&j| mask[j]) {
            let v = sys.constant_speed(j, ta, tb).expect("masked wheels run at constant speed");
            let (pi, kt, ct) = (sys.wheels[j].profile, sys.wheels[j].tyre_stiffness, sys.wheels[j].tyre_damping);
            let flat = self.flat[pi].as_ref().expect("masked wheels ride a harmonic road");
            flat.amplitudes(sys.wheel_x(j, ta).0, v, kt, ct, &mut self.g);
            // The time-invariant factors are kept for the run (a few step lengths: the step and
            // the pieces of the steps split at events, at most MAX_CACHED sets).
            let same = |(p, hf): &(usize, HarmonicFactors)| *p == pi && hf.speed == v && (hf.h - h).abs() <= 1e-12 * h;
            let cached = if invariant { self.invariant_factors.iter().position(same) } else { None };
            let factors = match cached {
                Some(i) => &self.invariant_factors[i].1,
                None => {
                    let store = if invariant && self.invariant_factors.len() < MAX_CACHED { &mut self.invariant_factors } else { &mut local };
                    match store.iter().position(same) {
                        Some(i) => &store[i].1,
                        None => {
                            store.push((pi, HarmonicFactors::new(&dec.alpha, Decomposition::decay(f), &flat.k, v, h)));
                            &store[store.len() - 1].1
                        }
                    }
                }
            };
            let (mut sa, mut sb) = (vec![C64::new(0.0, 0.0); nm], vec![C64::new(0.0, 0.0); nm]);
            factors.modal_sums(&self.g, &mut sa, &mut sb);
            loads.push(HarmonicLoad { b_a: sys.road_direction(j, ta), b_b: sys.road_direction(j, tb), sa, sb });
        }
        loads
    }
}

/// Propagate `p` from `ta` to `tb` (no event inside): time-invariant interval by the cached
/// decomposition, otherwise the matrix frozen at the midpoint (exponential midpoint rule,
/// second order) with the forcing linear between the ends (first-order hold, second order)
/// and a harmonic road's parts in closed form (`harmonic.rs`).
fn interval(
    sys: &mut CoupledSystem,
    cache: &mut InvariantCache,
    counts: &mut PropagationCounts,
    road: &mut Road<'_>,
    p: &DVector<f64>,
    ta: f64,
    tb: f64,
) -> DVector<f64> {
    let h = tb - ta;
    let tm = 0.5 * (ta + tb);
    let invariant = !sys.any_on_deck(tm);
    let frozen = if invariant {
        counts.invariant += 1;
        None
    } else {
        counts.frozen += 1;
        let (a, _) = sys.first_order(tm, road.profiles);
        let dec = Decomposition::new(&a);
        counts.decompositions += dec.is_some() as usize;
        Some((a, dec))
    };
    let dec = match &frozen {
        None => cache.dec.as_ref(),
        Some((_, d)) => d.as_ref(),
    };
    let mask = if dec.is_some() { road.mask(sys, ta, tb) } else { vec![false; sys.wheels.len()] };
    let fa = road.forcing(sys, ta, &mask);
    let fb = sys.forcing_masked(tb, road.profiles, &mask);
    let out = match dec {
        Some(dec) => {
            let owned;
            let f = if invariant {
                let reuse = cache.factors.as_ref().is_some_and(|f| (f.h - h).abs() <= 1e-12 * h);
                if reuse {
                    cache.factors.as_ref().expect("checked")
                } else {
                    owned = dec.factors(h);
                    if cache.factors.is_none() {
                        cache.factors = Some(owned.clone());
                    }
                    &owned
                }
            } else {
                owned = dec.factors(h);
                &owned
            };
            let loads = road.loads(sys, dec, f, invariant, &mask, ta, tb);
            dec.propagate_with(f, p, &fa, &fb, &loads)
        }
        None => {
            counts.expm_fallback += 1;
            let a = match &frozen {
                None => &cache.a,
                Some((a, _)) => a,
            };
            propagate_expm(a, h, p, &fa, &fb)
        }
    };
    road.last = Some((tb, mask, fb));
    out
}

/// Run `n_steps` steps of `dt` from `p0` and record. Returns the result and the counts.
#[allow(clippy::too_many_arguments)]
pub fn run(
    sys: &mut CoupledSystem,
    plan: &RecordPlan,
    profiles: &[Profile],
    roughness: RoughnessIntegrals,
    p0: DVector<f64>,
    dt: f64,
    n_steps: usize,
    progress: Progress<'_>,
) -> Result<(SimulationResult, PropagationCounts)> {
    // The time-invariant system: the matrices with no wheel on the deck (those do not depend
    // on time), decomposed once; at a time when no wheel is on the deck A(t) is exactly it.
    let t_off = (0..=n_steps).map(|n| n as f64 * dt).find(|&t| !sys.any_on_deck(t));
    let mut counts = PropagationCounts::default();
    let mut cache = match t_off {
        Some(t) => {
            let (a, _) = sys.first_order(t, profiles);
            let dec = Decomposition::new(&a);
            counts.decompositions += dec.is_some() as usize;
            InvariantCache { dec, a, factors: None }
        }
        None => InvariantCache { dec: None, a: DMatrix::zeros(0, 0), factors: None },
    };
    let mut rec = Recording::new(sys, plan, n_steps);
    let mut p = p0;
    rec.record(sys, plan, profiles, 0.0, &p, 0);
    let report_every = (n_steps / 200).max(1);
    let mut road = Road::new(profiles, roughness);
    for n in 1..=n_steps {
        let (t0, t1) = ((n - 1) as f64 * dt, n as f64 * dt);
        let mut bounds = vec![t0];
        bounds.extend(events(sys, t0, t1));
        bounds.push(t1);
        for w in bounds.windows(2) {
            p = interval(sys, &mut cache, &mut counts, &mut road, &p, w[0], w[1]);
        }
        if !p.iter().all(|v| v.is_finite()) {
            return Err(CoreError::Solver { step: n, time: t1, message: "the state became non-finite".into() });
        }
        rec.record(sys, plan, profiles, t1, &p, n);
        if (n % report_every == 0 || n == n_steps) && !progress(n, n_steps) {
            return Err(CoreError::Solver { step: n, time: t1, message: "interrupted".into() });
        }
    }
    Ok((rec.finish(plan, n_steps), counts))
}

/// Mass-normalised shape of the closed-form bridge at the deck point `(x, y)` (value and
/// second x-derivative), one entry per mode (bending, then torsion).
fn shape_rows(sys: &CoupledSystem, x: f64, y: f64) -> (Vec<f64>, Vec<f64>) {
    let Some(b) = &sys.bridge else { return (vec![], vec![]) };
    let nm = b.n_modes();
    let (mut n, mut dn, mut ddn) = (vec![0.0; nm], vec![0.0; nm], vec![0.0; nm]);
    b.shape_at(x, y, &mut n, &mut dn, &mut ddn);
    (n, ddn)
}

struct Recording {
    out: SimulationResult,
    /// Rows at the output points `(x, y)`: displacement, bending moment (centre line), twist.
    disp: Vec<Vec<f64>>,
    moment: Vec<Vec<f64>>,
    twist: Vec<Vec<f64>>,
    nodes: Vec<Vec<f64>>,
    deck_peak_abs: f64,
}

impl Recording {
    fn new(sys: &CoupledSystem, plan: &RecordPlan, n_steps: usize) -> Self {
        let mut out = SimulationResult::default();
        for (name, dofs, _) in &plan.vehicle_names {
            out.vehicles.push(VehicleHistory { name: name.clone(), dof_names: dofs.clone(), ..Default::default() });
        }
        out.wheel_vehicle = plan.wheel_vehicle.clone();
        out.static_wheel_load = sys.wheels.iter().map(|w| w.static_load).collect();
        out.output_positions = plan.positions.clone();
        out.contact_lost = vec![false; sys.wheels.len()];
        out.first_loss_time = vec![f64::NAN; sys.wheels.len()];
        out.node_x = if plan.all_nodes { plan.node_x.clone() } else { vec![] };
        out.deck_peak_displacement = f64::NAN;
        out.deck_peak_x = f64::NAN;
        out.deck_peak_time = f64::NAN;
        out.time.reserve(n_steps + 1);
        let ei = sys.bridge.as_ref().map_or(0.0, |b| b.flexural_rigidity);
        let y_of = |p: usize| plan.lateral.get(p).copied().unwrap_or(0.0);
        let disp = plan.positions.iter().enumerate().map(|(p, &x)| shape_rows(sys, x, y_of(p)).0).collect();
        let moment = plan.positions.iter().map(|&x| shape_rows(sys, x, 0.0).1.iter().map(|v| ei * v).collect()).collect();
        // theta = w(x, 1) - w(x, 0): the shape is linear in y.
        let twist = if plan.twist && sys.bridge.is_some() {
            plan.positions.iter().map(|&x| shape_rows(sys, x, 1.0).0.iter().zip(shape_rows(sys, x, 0.0).0).map(|(a, b)| a - b).collect()).collect()
        } else {
            vec![]
        };
        let nodes = if sys.bridge.is_some() { plan.node_x.iter().map(|&x| shape_rows(sys, x, 0.0).0).collect() } else { vec![] };
        Recording { out, disp, moment, twist, nodes, deck_peak_abs: -1.0 }
    }

    fn record(&mut self, sys: &mut CoupledSystem, plan: &RecordPlan, profiles: &[Profile], t: f64, p: &DVector<f64>, step: usize) {
        let (n, n_z) = (sys.n, sys.n_z);
        // Accelerations from the equations of motion at t: r'' = P - A p (top half).
        let (a, pf) = sys.first_order(t, profiles);
        let pdot = pf - &a * p;
        let o = &mut self.out;
        o.time.push(t);
        for (vh, (_, _, off)) in o.vehicles.iter_mut().zip(&plan.vehicle_names) {
            let nd = vh.dof_names.len();
            vh.displacement.extend((0..nd).map(|i| p[n + off + i]));
            vh.velocity.extend((0..nd).map(|i| p[off + i]));
            vh.acceleration.extend((0..nd).map(|i| pdot[off + i]));
        }
        for j in 0..sys.wheels.len() {
            let w = sys.wheel_view(j, t, p, profiles);
            o.contact_force.push(w.contact_force);
            o.wheel_position.push(w.x);
            o.road_input.push(w.r);
            o.deflection_under_wheel.push(w.w);
            if w.contact_force < 0.0 && !o.contact_lost[j] {
                o.contact_lost[j] = true;
                o.first_loss_time[j] = t;
            }
        }
        let Some(b) = &sys.bridge else { return };
        let nq = b.n_modes();
        let q = |row: &[f64], base: usize, src: &DVector<f64>| -> f64 { (0..nq).map(|k| row[k] * src[base + n_z + k]).sum() };
        for (dr, mr) in self.disp.iter().zip(&self.moment) {
            o.displacement.push(q(dr, n, p));
            o.velocity.push(q(dr, 0, p));
            o.acceleration.push(q(dr, 0, &pdot));
            o.bending_moment.push(q(mr, n, p));
        }
        for tr in &self.twist {
            o.twist.push(q(tr, n, p));
        }
        // Quasi-static: the static wheel loads on the deck, the same truncated modes,
        // q_k = -sum_j W_j s_k(x_j, y_j) / w_k^2.
        let mut q_static = vec![0.0; nq];
        for j in 0..sys.wheels.len() {
            let (x, _) = sys.wheel_x(j, t);
            if b.on_deck(x) {
                let (row, _) = shape_rows(sys, x, sys.wheels[j].y);
                for k in 0..nq {
                    q_static[k] -= sys.wheels[j].static_load * row[k] / b.omega2[k];
                }
            }
        }
        for (dr, mr) in self.disp.iter().zip(&self.moment) {
            o.static_displacement.push((0..nq).map(|k| dr[k] * q_static[k]).sum());
            o.static_bending_moment.push((0..nq).map(|k| mr[k] * q_static[k]).sum());
        }
        for (row, &x) in self.nodes.iter().zip(&plan.node_x) {
            let w = q(row, n, p);
            if w.abs() > self.deck_peak_abs {
                self.deck_peak_abs = w.abs();
                o.deck_peak_displacement = w;
                o.deck_peak_x = x;
                o.deck_peak_time = t;
            }
        }
        if plan.all_nodes && step.is_multiple_of(plan.every) {
            o.nodal_time.push(t);
            for row in &self.nodes {
                o.nodal_displacement.push(q(row, n, p));
            }
            for row in &self.nodes {
                o.nodal_velocity.push(q(row, 0, p));
            }
            for row in &self.nodes {
                o.nodal_acceleration.push(q(row, 0, &pdot));
            }
        }
    }

    fn finish(mut self, plan: &RecordPlan, n_steps: usize) -> SimulationResult {
        let n_p = plan.positions.len();
        let o = &mut self.out;
        let _ = n_p;
        o.n_steps = n_steps;
        // The DAF and the reductions from the histories (this recorder always keeps them).
        crate::record::reduce_histories(&mut self.out);
        self.out
    }
}
