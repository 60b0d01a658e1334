//! Recording a run: per-step histories at the output positions, per wheel, per vehicle DOF,
//! optionally every node and the energy terms; the quasi-static counterparts by influence
//! lines; dynamic amplification at the end.
//!
//! Decisions:
//! - Bending moment at a point is `EI w''` from the shape functions; where the point is an
//!   element node (curvature of cubic elements jumps there) the moments of the two adjacent
//!   elements are averaged.
//! - The quasi-static response at output point p is `sum_j (-W_j) N_j . psi_p` with the
//!   influence vector `psi_p = K^-1 N_p` (Maxwell–Betti), computed once: O(n_wheels) per step.

use nalgebra::{DMatrix, DVector};

use crate::coupling::step::CoupledStepper;
use crate::error::{CoreError, Result};
use crate::simulation::{SimulationResult, SimulationSpec, VehicleHistory, ENERGY_TERMS};
use crate::stats::daf::dynamic_amplification;
use crate::structure::{ShapeVec, Structure};
use crate::vehicle::Vehicle;

/// Vehicle data the energy terms need (global, block diagonal over vehicles).
pub struct VehicleEnergyData<'a> {
    pub mass: &'a DMatrix<f64>,
    pub stiffness: &'a DMatrix<f64>,
    /// Gravity load [N], upward positive.
    pub gravity: &'a DVector<f64>,
    /// Static displacement of the vehicle DOFs from their unloaded positions (on rigid ground).
    pub z_static: &'a DVector<f64>,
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
    fn add(&mut self, i: usize, c: f64) {
        match self.terms.iter_mut().find(|t| t.0 == i) {
            Some(t) => t.1 += c,
            None => self.terms.push((i, c)),
        }
    }
}

pub struct Recorder<'a> {
    structure: Option<&'a dyn Structure>,
    every: usize,
    all_nodes: bool,
    energy_on: bool,
    ev: VehicleEnergyData<'a>,
    n_wheels: usize,
    vehicle_dofs: Vec<(usize, usize)>,
    static_loads: Vec<f64>,
    positions: Vec<f64>,
    disp_fn: Vec<Functional>,
    moment_fn: Vec<Functional>,
    node_fn: Vec<Functional>,
    /// Influence vectors K^-1 N_p and K^-1 m_p, each n_b long.
    psi_disp: Vec<Vec<f64>>,
    psi_moment: Vec<Vec<f64>>,
    buf: Vec<f64>,
    work_power_prev: f64,
    work: f64,
    out: SimulationResult,
}

impl<'a> Recorder<'a> {
    pub fn new(
        spec: &SimulationSpec,
        structure: Option<&'a dyn Structure>,
        node_x: &[f64],
        vehicles: &[Vehicle],
        n_steps: usize,
        ev: VehicleEnergyData<'a>,
    ) -> Result<Self> {
        let o = &spec.outputs;
        if o.every == 0 {
            return Err(CoreError::config("outputs.every", 0, "must be >= 1"));
        }
        let positions = match (structure, &o.positions) {
            (None, Some(p)) if !p.is_empty() => return Err(CoreError::config("outputs.positions", format!("{p:?}"), "output positions need a bridge")),
            (None, _) => vec![],
            (Some(s), None) => vec![0.5 * s.length()],
            (Some(s), Some(p)) => {
                for (i, &x) in p.iter().enumerate() {
                    if !(x.is_finite() && x >= 0.0 && x <= s.length()) {
                        return Err(CoreError::config(format!("outputs.positions[{i}]"), x, format!("must lie on the deck, 0 <= x <= {}", s.length())));
                    }
                }
                p.clone()
            }
        };
        let mut shape = ShapeVec::with_capacity(structure.map_or(0, |s| s.max_nnz()));
        let mut disp_fn = Vec::new();
        let mut moment_fn = Vec::new();
        let mut psi_disp = Vec::new();
        let mut psi_moment = Vec::new();
        if let Some(s) = structure {
            let n_b = s.n_dof();
            let len = s.length();
            for &x in &positions {
                s.shape_at(x, &mut shape);
                disp_fn.push(Functional { terms: (0..shape.len).map(|k| (shape.idx[k], shape.n[k])).collect() });
                // Average the one-sided curvatures (they differ at element nodes).
                let delta = 1e-9 * len;
                let sides: Vec<f64> = [x - delta, x + delta].into_iter().filter(|&xs| xs >= 0.0 && xs <= len).collect();
                let mut m = Functional::default();
                for &xs in &sides {
                    s.shape_at(xs, &mut shape);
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
        let node_fn = if all_nodes {
            let s = structure.unwrap_or_else(|| unreachable!());
            node_x
                .iter()
                .map(|&x| {
                    s.shape_at(x, &mut shape);
                    Functional { terms: (0..shape.len).map(|k| (shape.idx[k], shape.n[k])).collect() }
                })
                .collect()
        } else {
            vec![]
        };

        let n_t = n_steps + 1;
        let n_wheels: usize = vehicles.iter().map(|v| v.wheels.len()).sum();
        let mut out = SimulationResult::default();
        let mut vehicle_dofs = Vec::new();
        let mut off = 0;
        for (i, v) in vehicles.iter().enumerate() {
            let n = v.n_dof();
            vehicle_dofs.push((off, n));
            off += n;
            out.vehicles.push(VehicleHistory {
                name: v.name.clone(),
                dof_names: v.dof_names.clone(),
                displacement: Vec::with_capacity(n_t * n),
                velocity: Vec::with_capacity(n_t * n),
                acceleration: Vec::with_capacity(n_t * n),
            });
            out.wheel_vehicle.extend(std::iter::repeat_n(i, v.wheels.len()));
        }
        let static_loads: Vec<f64> = vehicles.iter().map(|v| v.static_wheel_loads()).collect::<Result<Vec<_>>>()?.concat();
        out.static_wheel_load = static_loads.clone();
        let n_p = positions.len();
        out.output_positions = positions.clone();
        out.time.reserve(n_t);
        for v in [&mut out.contact_force, &mut out.wheel_position, &mut out.road_input, &mut out.deflection_under_wheel] {
            v.reserve(n_t * n_wheels);
        }
        for v in [
            &mut out.displacement,
            &mut out.velocity,
            &mut out.acceleration,
            &mut out.bending_moment,
            &mut out.static_displacement,
            &mut out.static_bending_moment,
        ] {
            v.reserve(n_t * n_p);
        }
        out.contact_lost = vec![false; n_wheels];
        out.first_loss_time = vec![f64::NAN; n_wheels];
        out.node_x = if all_nodes { node_x.to_vec() } else { vec![] };
        if o.energy {
            out.energy.reserve(n_t * ENERGY_TERMS.len());
        }
        let n_b = structure.map_or(0, |s| s.n_dof());
        Ok(Recorder {
            structure,
            every: o.every,
            all_nodes,
            energy_on: o.energy,
            ev,
            n_wheels,
            vehicle_dofs,
            static_loads,
            positions,
            disp_fn,
            moment_fn,
            node_fn,
            psi_disp,
            psi_moment,
            buf: vec![0.0; n_b],
            work_power_prev: 0.0,
            work: 0.0,
            out,
        })
    }

    /// Append the stepper's current state.
    pub fn record(&mut self, st: &CoupledStepper<'_>) {
        let t = st.time;
        let o = &mut self.out;
        o.time.push(t);
        for (j, w) in st.wheels.iter().enumerate() {
            o.contact_force.push(w.contact_force);
            o.wheel_position.push(w.x);
            o.road_input.push(w.r);
            o.deflection_under_wheel.push(w.w);
            if w.contact_force < 0.0 && !o.contact_lost[j] {
                o.contact_lost[j] = true;
                o.first_loss_time[j] = t;
            }
        }
        for (vh, &(off, n)) in o.vehicles.iter_mut().zip(&self.vehicle_dofs) {
            // `extend` over copied elements, not `extend_from_slice`: a few values each, and
            // the latter is a `memmove` call.
            vh.displacement.extend(st.z.as_slice()[off..off + n].iter().copied());
            vh.velocity.extend(st.zd.as_slice()[off..off + n].iter().copied());
            vh.acceleration.extend(st.zdd.as_slice()[off..off + n].iter().copied());
        }
        for p in 0..self.positions.len() {
            o.displacement.push(self.disp_fn[p].apply(&st.y));
            o.velocity.push(self.disp_fn[p].apply(&st.yd));
            o.acceleration.push(self.disp_fn[p].apply(&st.ydd));
            o.bending_moment.push(self.moment_fn[p].apply(&st.y));
        }
        // Quasi-static response: the wheels' shape vectors are the stepper's own (same x).
        if self.structure.is_some() {
            for p in 0..self.positions.len() {
                let (mut sd, mut sm) = (0.0, 0.0);
                for j in 0..st.wheels.len() {
                    let sh = st.wheel_shape(j);
                    if sh.len == 0 {
                        continue;
                    }
                    let load = -self.static_loads[j];
                    sd += load * sh.dot(&self.psi_disp[p]);
                    sm += load * sh.dot(&self.psi_moment[p]);
                }
                o.static_displacement.push(sd);
                o.static_bending_moment.push(sm);
            }
        }
        if self.all_nodes && st.step_index.is_multiple_of(self.every) {
            o.nodal_time.push(t);
            for f in &self.node_fn {
                o.nodal_displacement.push(f.apply(&st.y));
            }
            for f in &self.node_fn {
                o.nodal_velocity.push(f.apply(&st.yd));
            }
            for f in &self.node_fn {
                o.nodal_acceleration.push(f.apply(&st.ydd));
            }
        }
        if self.energy_on {
            self.record_energy(st);
        }
    }

    fn record_energy(&mut self, st: &CoupledStepper<'_>) {
        let mut e = [0.0; 7];
        if let Some(s) = self.structure {
            s.mul_mass(&st.yd, &mut self.buf);
            e[0] = 0.5 * dot(&st.yd, &self.buf);
            s.mul_stiffness(&st.y, &mut self.buf);
            e[1] = 0.5 * dot(&st.y, &self.buf);
        }
        let ev = &self.ev;
        let z_abs = ev.z_static + &st.z;
        e[2] = 0.5 * st.zd.dot(&(ev.mass * &st.zd));
        e[3] = 0.5 * z_abs.dot(&(ev.stiffness * &z_abs));
        e[5] = -ev.gravity.dot(&z_abs);
        let mut power = 0.0;
        for (j, (w, c)) in st.wheels.iter().zip(st.contacts()).enumerate() {
            let u = w.r + w.w;
            match c.dof {
                Some(d) => {
                    let delta = u - z_abs[d];
                    e[4] += 0.5 * c.tyre_stiffness * delta * delta;
                }
                None => {
                    e[5] += self.static_loads[j] * u;
                    if c.contact_mass > 0.0 {
                        let mut ud = w.r_slope * w.dx;
                        if self.structure.is_some() {
                            let sh = st.wheel_shape(j);
                            ud += sh.dot(&st.yd) + w.dx * sh.dot_d1(&st.y);
                        }
                        e[2] += 0.5 * c.contact_mass * ud * ud;
                    }
                }
            }
            power += w.contact_force * w.dx * (w.w_slope + w.r_slope);
        }
        if st.step_index > 0 {
            self.work += 0.5 * (self.work_power_prev + power) * (st.time - self.out.time[self.out.time.len() - 2]);
        }
        self.work_power_prev = power;
        e[6] = self.work;
        self.out.energy.extend_from_slice(&e);
    }

    /// Close the recording: dynamic amplification, step count.
    pub fn finish(mut self, n_steps: usize) -> SimulationResult {
        let n_p = self.positions.len();
        let o = &mut self.out;
        o.daf_displacement = (0..n_p).map(|p| dynamic_amplification(&o.displacement, &o.static_displacement, n_p, p)).collect();
        o.daf_bending_moment = (0..n_p).map(|p| dynamic_amplification(&o.bending_moment, &o.static_bending_moment, n_p, p)).collect();
        o.n_steps = n_steps;
        let _ = self.n_wheels;
        self.out
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
