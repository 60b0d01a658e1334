//! One step's recording ([`Recorder::record`]): the reducers on every step, the histories on
//! the kept steps, and on each only what the histories and reductions asked for need.
//!
//! Decisions (the main job's recorder went from 2.80 k to 2.56 k instructions a step with the
//! default outputs, 0.51 k with only the midspan displacement and contact-force histories;
//! README_BENCH.md, 2026-12-17 `record9`, says what limits it; every result bit for bit):
//! - A quantity is computed on a step only when its history is kept on that step or it is
//!   reduced (`outputs.histories`, `outputs.reductions`, `record/select.rs`); an output
//!   position's four modal sums are one pass over the modes (`record/modal_readout.rs`).
//! - The reducers take each group's row at once (`Extremes::update_row`: a pair of channels
//!   inside its bounds costs a compare, the rest the exact per-channel rule).
//! - The quasi-static terms: a wheel's shape vector read once for both influence vectors of a
//!   position (interleaved `[K^-1 N_p, K^-1 m_p]`, two lanes), each wheel visited once for
//!   every position; the same sums in the same order as one dot per wheel, position and term.
//! - The deck-peak scan of a modal deck reads only the nodes that can raise the peak
//!   (`record/modal_readout.rs`); of an FE deck, a branch-free maximum over the free nodes.
//! - History rows of one value are pushed, longer ones extended (one capacity check a row).

use super::{RecordedCarrier, Recorder};
use crate::coupling::step::CoupledStep;
use crate::observe::Extremes;
use crate::simulation::VehicleHistory;
use crate::structure::ShapeVec;
use crate::vehicle::NewmarkVehicle;

/// Append `row` to a history (a one-value row as a push: `extend`'s set-up costs more).
#[inline(always)]
fn push_row(v: &mut Vec<f64>, row: &[f64]) {
    if let [x] = row {
        v.push(*x);
    } else {
        v.extend(row.iter().copied());
    }
}

/// `[sh . a, sh . b]` for `pairs[i] = [a_i, b_i]`: per lane the sum `Iterator::sum` gives
/// for `sh.dot(a)` (from its zero, the terms in order), both in one pass over the shape.
#[inline]
fn pair_dot(sh: &ShapeVec, pairs: &[[f64; 2]]) -> [f64; 2] {
    let zero: f64 = std::iter::empty::<f64>().sum();
    let (idx, n) = (&sh.idx[..sh.len], &sh.n[..sh.len]);
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd};
        let mut out = [0.0; 2];
        // SAFETY: SSE2 is part of x86_64; each load reads the two f64 of one `[f64; 2]`
        // (bounds-checked by the index), the store writes the two of `out`.
        unsafe {
            let mut acc = _mm_set1_pd(zero);
            for (&i, &c) in idx.iter().zip(n) {
                acc = _mm_add_pd(acc, _mm_mul_pd(_mm_set1_pd(c), _mm_loadu_pd(pairs[i].as_ptr())));
            }
            _mm_storeu_pd(out.as_mut_ptr(), acc);
        }
        out
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut out = [zero; 2];
        for (&i, &c) in idx.iter().zip(n) {
            out[0] += c * pairs[i][0];
            out[1] += c * pairs[i][1];
        }
        out
    }
}

impl Recorder<'_> {
    /// Take the stepper's current state: reductions every step, histories on the kept steps
    /// (see the module doc).
    pub fn record<C: RecordedCarrier>(&mut self, st: &CoupledStep<'_, C, NewmarkVehicle>) {
        let t = st.time;
        let keep = self.any_history && st.step_index.is_multiple_of(self.history_every);
        let h = self.req.histories.map(|asked| keep && asked);
        let o = &mut self.out;
        if keep {
            o.time.push(t);
        }
        // The wheel columns: the recorded vehicles' wheels, in order (`record/select.rs`).
        let mut col = 0;
        for &(a, b) in &self.wheel_ranges {
            let wheels = &st.wheels[a..b];
            for (k, (w, f)) in wheels.iter().zip(self.wheel_values[col..col + (b - a)].iter_mut()).enumerate() {
                *f = w.contact_force;
                if (w.contact_force < 0.0 || w.separated) && !o.contact_lost[col + k] {
                    o.contact_lost[col + k] = true;
                    o.first_loss_time[col + k] = t;
                }
            }
            if h[0] {
                wheels.iter().for_each(|w| o.contact_force.push(w.contact_force));
            }
            if h[1] {
                wheels.iter().for_each(|w| o.wheel_position.push(w.x));
            }
            if h[2] {
                wheels.iter().for_each(|w| o.road_input.push(w.r));
            }
            if h[3] {
                wheels.iter().for_each(|w| o.deflection_under_wheel.push(w.w));
            }
            col += b - a;
        }
        if self.req.contact_force() {
            self.wheel_extremes.update_row(t, &self.wheel_values);
        }
        let vehicles = st.vehicles();
        let kept_vehicle = [h[11], h[12], h[13]];
        let record_vehicle = |vh: &mut VehicleHistory, v: &NewmarkVehicle, ext: &mut [Extremes; 3]| {
            let values = [v.displacement(), v.velocity(), v.acceleration()];
            for (e, x) in ext.iter_mut().zip(values) {
                if e.n_channels() > 0 {
                    e.update_row(t, x);
                }
            }
            for ((history, x), kept) in [&mut vh.displacement, &mut vh.velocity, &mut vh.acceleration].into_iter().zip(values).zip(kept_vehicle) {
                if kept {
                    push_row(history, x);
                }
            }
        };
        // Nothing asked of the vehicles (no reduction, no history kept): no pass over them.
        let any_vehicle = kept_vehicle.contains(&true) || self.vehicle_reduced;
        if !any_vehicle {
            // (nothing to record)
        } else if self.req.all_vehicles {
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
                fn terms(fs: &[super::Functional]) -> Vec<&[(usize, f64)]> {
                    fs.iter().map(|f| &f.terms[..]).collect()
                }
                self.modal = Some(super::modal_readout::ModalReadout::new(m, &terms(&self.disp_fn), &terms(&self.moment_fn), &terms(&self.node_fn)));
            }
        }
        let n_p = self.positions.len();
        // Per position quantity: computed on this step (kept or reduced).
        let need: [bool; 6] = std::array::from_fn(|q| h[4 + q] || self.position_needed[q]);
        if n_p > 0 && need.contains(&true) {
            let pv = &mut self.position_values;
            if let Some(m) = &self.modal {
                // A carrier in modal coordinates: the four modal sums of a position at once.
                if need[1] || need[2] || need[3] {
                    m.positions(y, yd, ydd, pv, n_p);
                } else if need[0] {
                    m.displacements(y, pv, n_p);
                }
            } else {
                if need[1] || need[2] {
                    for p in 0..n_p {
                        [pv[p], pv[n_p + p], pv[2 * n_p + p]] = self.disp_fn[p].apply3(y, yd, ydd);
                    }
                } else if need[0] {
                    // `apply3`'s first sum alone: the same value.
                    for p in 0..n_p {
                        pv[p] = self.disp_fn[p].apply(y);
                    }
                }
                if need[3] {
                    for p in 0..n_p {
                        pv[3 * n_p + p] = self.moment_fn[p].apply(y);
                    }
                }
            }
            // Quasi-static response: the wheels' shape vectors are the stepper's own (same x);
            // only the vehicles on the carrier have wheels with a shape (the others add no
            // term), visited in contact order as over every wheel (every vehicle at t = 0,
            // before the step has said which are on).
            if let Some(c) = st.carrier().filter(|_| need[4] || need[5]) {
                let n_b = self.buf.len();
                let (sd, sm) = pv[4 * n_p..6 * n_p].split_at_mut(n_p);
                sd.fill(0.0);
                sm.fill(0.0);
                let first = st.step_index == 0;
                for (i, _) in st.vehicle_on_carrier().iter().enumerate().filter(|v| first || *v.1) {
                    for j in st.vehicle_contacts(i) {
                        let sh = c.shape_under(j);
                        if sh.len == 0 {
                            continue;
                        }
                        let load = -self.static_loads[j];
                        for (p, (d, m)) in sd.iter_mut().zip(sm.iter_mut()).enumerate() {
                            let [a, b] = pair_dot(sh, &self.psi[p * n_b..(p + 1) * n_b]);
                            *d += load * a;
                            *m += load * b;
                        }
                    }
                }
            }
            if self.position_reduced.len() == 6 {
                self.position_extremes.update_row(t, pv);
            } else if !self.position_reduced.is_empty() {
                for (k, &q) in self.position_reduced.iter().enumerate() {
                    self.position_gather[k * n_p..(k + 1) * n_p].copy_from_slice(&pv[q * n_p..(q + 1) * n_p]);
                }
                self.position_extremes.update_row(t, &self.position_gather);
            }
            if keep {
                // One `if` a quantity (a loop over the six histories cost 35 instructions a
                // push in its index and bounds arithmetic).
                let row = |q: usize| &pv[q * n_p..(q + 1) * n_p];
                if h[4] {
                    push_row(&mut o.displacement, row(0));
                }
                if h[5] {
                    push_row(&mut o.velocity, row(1));
                }
                if h[6] {
                    push_row(&mut o.acceleration, row(2));
                }
                if h[7] {
                    push_row(&mut o.bending_moment, row(3));
                }
                if h[8] {
                    push_row(&mut o.static_displacement, row(4));
                }
                if h[9] {
                    push_row(&mut o.static_bending_moment, row(5));
                }
            }
        }
        if !self.twist_fn.is_empty() && (h[10] || self.req.twist()) {
            let reduce = self.twist_extremes.n_channels() > 0;
            for (p, f) in self.twist_fn.iter().enumerate() {
                let phi = f.apply(y);
                if reduce {
                    self.twist_extremes.update(p, t, phi);
                }
                if h[10] {
                    o.twist.push(phi);
                }
            }
            if reduce {
                self.twist_extremes.end_step();
            }
        }
        if self.req.deck_peak() {
            if let Some(m) = self.modal.as_ref() {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pair_dot_equals_two_shape_dots() {
        let mut sh = ShapeVec::with_capacity(6);
        sh.len = 5;
        sh.idx[..5].copy_from_slice(&[3, 0, 7, 2, 5]);
        sh.n[..5].copy_from_slice(&[0.25, -1.5, 3.0e-3, 0.0, -0.0]);
        let a: Vec<f64> = (0..8).map(|i| (i as f64 * 0.9).sin() * 1e-9).collect();
        let b: Vec<f64> = (0..8).map(|i| (i as f64 * 1.7).cos() * 1e3).collect();
        let pairs: Vec<[f64; 2]> = a.iter().zip(&b).map(|(&x, &y)| [x, y]).collect();
        for len in 0..=5 {
            sh.len = len;
            assert_eq!(pair_dot(&sh, &pairs).map(f64::to_bits), [sh.dot(&a), sh.dot(&b)].map(f64::to_bits), "len {len}");
        }
    }
}
