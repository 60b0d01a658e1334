//! The recorder's deck-peak scan, its energy terms and the end of a run (the reductions'
//! table rows, the DAF).

use nalgebra::DVector;

use super::reduced::Source;
use super::{push_extremes, RecordedCarrier, Recorder, POSITION_QUANTITIES};
use crate::coupling::step::CoupledStep;
use crate::observe::{max_abs_product, Extremes};
use crate::simulation::SimulationResult;
use crate::stats::daf::dynamic_amplification;
use crate::vehicle::NewmarkVehicle;

impl Recorder<'_> {
    /// The deck's overall peak |w| over the nodes, with where and when (nodal resolution):
    /// the first node, in node order, whose |w| exceeds the peak so far.
    #[inline]
    pub(super) fn scan_deck_peak(&mut self, y: &[f64], t: f64) {
        if let Some((node, idx, coef)) = &self.node_single {
            if self.deck_peak_abs >= 0.0 {
                // One product a node; the restrained nodes (|w| = 0) cannot raise a peak
                // that is already >= 0. A raised peak is > 0, so the node's w is the
                // product itself, bit for bit (a one-term sum).
                let m = max_abs_product(idx, coef, y);
                if m > self.deck_peak_abs {
                    let k = idx.iter().zip(coef).position(|(&i, &c)| (c * y[i]).abs() == m).expect("the maximum is attained");
                    self.deck_peak_abs = m;
                    let o = &mut self.out;
                    o.deck_peak_displacement = coef[k] * y[idx[k]];
                    o.deck_peak_x = self.node_x[node[k]];
                    o.deck_peak_time = t;
                }
                return;
            }
        }
        for (f, &x) in self.node_fn.iter().zip(&self.node_x) {
            let w = f.apply(y);
            if w.abs() > self.deck_peak_abs {
                self.deck_peak_abs = w.abs();
                let o = &mut self.out;
                o.deck_peak_displacement = w;
                o.deck_peak_x = x;
                o.deck_peak_time = t;
            }
        }
    }

    pub(super) fn record_energy<C: RecordedCarrier>(&mut self, st: &CoupledStep<'_, C, NewmarkVehicle>, keep: bool) {
        let mut e = [0.0; 7];
        if let (Some(s), Some(c)) = (self.structure, st.carrier()) {
            let (y, yd) = (c.displacement(), c.velocity());
            s.mul_mass(yd, &mut self.buf);
            e[0] = 0.5 * dot(yd, &self.buf);
            s.mul_stiffness(y, &mut self.buf);
            e[1] = 0.5 * dot(y, &self.buf);
        }
        let mut z_abs = Vec::with_capacity(st.vehicles().len());
        for (ev, v) in self.ev.iter().zip(st.vehicles()) {
            let za = &ev.z_static + DVector::from_column_slice(v.displacement());
            let zd = DVector::from_column_slice(v.velocity());
            e[2] += 0.5 * zd.dot(&(&ev.mass * &zd));
            e[3] += 0.5 * za.dot(&(&ev.stiffness * &za));
            e[5] -= ev.gravity.dot(&za);
            z_abs.push(za);
        }
        let mut power = 0.0;
        for (j, (w, c)) in st.wheels.iter().zip(st.contacts()).enumerate() {
            let u = w.r + w.w;
            match c.dof {
                Some(d) => {
                    let delta = u - z_abs[c.vehicle][d];
                    e[4] += 0.5 * c.tyre_stiffness * delta * delta;
                }
                None => {
                    e[5] += self.static_loads[j] * u;
                    if c.contact_mass > 0.0 {
                        let mut ud = w.r_slope * w.dx;
                        if let Some(carrier) = st.carrier() {
                            if carrier.carries(j) {
                                let sh = carrier.shape_under(j);
                                ud += sh.dot(carrier.velocity()) + w.dx * sh.dot_d1(carrier.displacement());
                            }
                        }
                        e[2] += 0.5 * c.contact_mass * ud * ud;
                    }
                }
            }
            power += w.contact_force * w.dx * (w.w_slope + w.r_slope);
        }
        if st.step_index > 0 {
            self.work += 0.5 * (self.work_power_prev + power) * (st.time - self.prev_time);
        }
        self.work_power_prev = power;
        e[6] = self.work;
        if keep {
            self.out.energy.extend_from_slice(&e);
        }
    }

    /// Close the recording: dynamic amplification (from the peaks, so it needs no history),
    /// the reductions (those of the histories kept at every step taken from them now), the
    /// step count.
    pub fn finish(mut self, n_steps: usize) -> SimulationResult {
        self.fold_histories();
        self.cut_histories();
        let n_p = self.positions.len();
        // Quantity q's reducer (None when it was not reduced).
        let mut pe: [Option<Extremes>; 6] = Default::default();
        for &q in &self.position_reduced {
            pe[q] = self.reducer(Source::Position(q));
        }
        let daf = |a: &Option<Extremes>, b: &Option<Extremes>| match (a, b) {
            (Some(a), Some(b)) => dynamic_amplification(&a.peak_abs(), &b.peak_abs()),
            _ => vec![f64::NAN; n_p],
        };
        let (mut daf_displacement, mut daf_bending_moment) = (daf(&pe[0], &pe[4]), daf(&pe[3], &pe[5]));
        if !self.req.daf() {
            daf_displacement.fill(f64::NAN);
            daf_bending_moment.fill(f64::NAN);
        }
        let mut red = Vec::new();
        if self.req.contact_force() {
            push_extremes(&mut red, "contact_force", "wheel", "N", &self.reducer_or_empty(Source::Wheels));
        }
        if !self.positions.is_empty() {
            for (q, ((name, unit), e)) in POSITION_QUANTITIES.iter().zip(pe.iter()).enumerate() {
                if let Some(e) = e.as_ref().filter(|_| self.req.position(q)) {
                    push_extremes(&mut red, name, "position", unit, e);
                }
            }
        }
        if self.twist_extremes.n_channels() > 0 {
            push_extremes(&mut red, "twist", "position", "rad", &self.twist_extremes);
        }
        for (k, &i) in self.req.vehicles.iter().enumerate() {
            for (q, name) in ["displacement", "velocity", "acceleration"].iter().enumerate() {
                if self.req.vehicle(q) {
                    // Units per DOF differ (m or rad): the vehicle's DOF names tell; "" here.
                    push_extremes(&mut red, &format!("vehicles[{i}].{name}"), "dof", "", &self.reducer_or_empty(Source::Vehicle(k, q)));
                }
            }
        }
        let o = &mut self.out;
        (o.daf_displacement, o.daf_bending_moment) = (daf_displacement, daf_bending_moment);
        o.n_steps = n_steps;
        o.reductions = red;
        let _ = self.n_wheels;
        self.out
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
