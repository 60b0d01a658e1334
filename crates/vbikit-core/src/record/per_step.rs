//! One step's recording ([`Recorder::record`]): the reducers on every step, the histories on
//! the kept steps, and on each only what the histories and reductions asked for need.
//!
//! Decisions (README_BENCH.md, 2026-12-17 `record9` and `rec10`, says what they cost and
//! what limits them; every result bit for bit):
//! - A quantity is computed on a step only when its history is kept on that step or it is
//!   reduced (`outputs.histories`, `outputs.reductions`, `record/select.rs`); an output
//!   position's four modal sums are one pass over the modes (`record/modal_readout.rs`), the
//!   deck-peak scan's bound summed in it.
//! - History rows are written by index into arrays sized for the run (the row count is known
//!   before it: `n_steps / history_every + 1`, a streamed run's chunk likewise), grown by
//!   doubling if a run records more, and cut to the rows written at the hand-over: a step
//!   costs a store a value, no capacity check a value (one bounds check an array and step).
//!   The memory is that of the histories, as before.
//! - A quantity whose history is kept at every step is reduced from it at the hand-over
//!   (`record/reduced.rs`); the others online, all in one reducer row a step
//!   (`Extremes::update_row`: a pair of channels inside its bounds costs a compare, one
//!   outside two blends). With every position quantity online, their values are computed
//!   straight into the row.
//! - The quasi-static terms: a wheel's shape vector read once for both influence vectors of a
//!   position (interleaved `[K^-1 N_p, K^-1 m_p]`, two lanes), each wheel visited once for
//!   every position; the same sums in the same order as one dot per wheel, position and term
//!   (a beam element's four entries unrolled).
//! - A wheel history's row is sliced once a step (a flag and an index check a wheel, not a
//!   reload of the array); a vehicle's kept rows are copied per quantity (README_BENCH.md,
//!   2026-12-17 `rec12`: an array of the three rows and one length dispatch cost more).
//! - The deck-peak scan of a modal deck reads only the nodes that can raise the peak
//!   (`record/modal_readout.rs`); of an FE deck, a branch-free maximum over the free nodes.

use super::{RecordedCarrier, Recorder};
use crate::coupling::step::CoupledStep;
use crate::structure::ShapeVec;
use crate::vehicle::NewmarkVehicle;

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
            if let (Ok(idx), Ok(n)) = (<&[usize; 4]>::try_from(idx), <&[f64; 4]>::try_from(n)) {
                // A beam element's four entries (the common shape), unrolled: the same terms
                // in the same order, without the loop's count.
                for k in 0..4 {
                    acc = _mm_add_pd(acc, _mm_mul_pd(_mm_set1_pd(n[k]), _mm_loadu_pd(pairs[idx[k]].as_ptr())));
                }
            } else {
                for (&i, &c) in idx.iter().zip(n) {
                    acc = _mm_add_pd(acc, _mm_mul_pd(_mm_set1_pd(c), _mm_loadu_pd(pairs[i].as_ptr())));
                }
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

/// `dst.copy_from_slice(src)` with the short rows of a step (a vehicle's DOFs, the output
/// positions) as fixed-size copies: `copy_from_slice` calls `memcpy`, whose call and set-up
/// cost more than a few stores.
#[inline(always)]
fn copy_row(dst: &mut [f64], src: &[f64]) {
    macro_rules! fixed {
        ($($n:literal)*) => {
            match src.len() {
                $($n => {
                    let (d, s): (&mut [f64; $n], &[f64; $n]) = (dst.try_into().expect("equal lengths"), src.try_into().expect("equal lengths"));
                    *d = *s;
                })*
                _ => dst.copy_from_slice(src),
            }
        };
    }
    fixed!(1 2 3 4 5 6 7 8);
}

/// No history kept on a step.
const NONE_KEPT: [bool; 15] = [false; 15];

impl Recorder<'_> {
    /// Take the stepper's current state: reductions every step, histories on the kept steps
    /// (see the module doc).
    pub fn record<C: RecordedCarrier>(&mut self, st: &CoupledStep<'_, C, NewmarkVehicle>) {
        let t = st.time;
        let keep = self.any_history && st.step_index.is_multiple_of(self.history_every);
        // This step's history row.
        let r = self.rows;
        if keep {
            if r == self.rows_cap {
                self.grow_histories();
            }
            self.rows = r + 1;
        }
        let h: &[bool; 15] = if keep { &self.kept } else { &NONE_KEPT };
        let n_w = self.n_wheels;
        let o = &mut self.out;
        if keep {
            o.time[r] = t;
        }
        // The wheel columns: the recorded vehicles' wheels, in order (`record/select.rs`);
        // one pass a wheel for its reduced force, its contact-loss flag and its kept histories
        // (each history's row sliced once a step).
        {
            let forces = if self.online_wheels { &mut self.online_row[..n_w] } else { &mut self.wheel_values[..n_w] };
            let (lost, first_loss) = (&mut o.contact_lost[..n_w], &mut o.first_loss_time[..n_w]);
            let row = r * n_w..(r + 1) * n_w;
            let mut kept_rows = [
                h[0].then(|| &mut o.contact_force[row.clone()]),
                h[1].then(|| &mut o.wheel_position[row.clone()]),
                h[2].then(|| &mut o.road_input[row.clone()]),
                h[3].then(|| &mut o.deflection_under_wheel[row.clone()]),
            ];
            let any_kept = h[0] || h[1] || h[2] || h[3];
            let [cf, xw, rw, ww] = &mut kept_rows;
            let mut col = 0;
            for &(a, b) in &self.wheel_ranges {
                for w in &st.wheels[a..b] {
                    forces[col] = w.contact_force;
                    if (w.contact_force < 0.0 || w.separated) && !lost[col] {
                        lost[col] = true;
                        first_loss[col] = t;
                    }
                    if any_kept {
                        if let Some(d) = cf {
                            d[col] = w.contact_force;
                        }
                        if let Some(d) = xw {
                            d[col] = w.x;
                        }
                        if let Some(d) = rw {
                            d[col] = w.r;
                        }
                        if let Some(d) = ww {
                            d[col] = w.w;
                        }
                    }
                    col += 1;
                }
            }
        }
        let vehicles = st.vehicles();
        // The recorded vehicles' kept histories (a quantity's row sliced and copied in one go).
        if h[11] || h[12] || h[13] {
            for &i in &self.req.vehicles {
                let v = &vehicles[i];
                let n = v.n_dof();
                let vh = &mut o.vehicles[i];
                let span = r * n..(r + 1) * n;
                if h[11] {
                    copy_row(&mut vh.displacement[span.clone()], v.displacement());
                }
                if h[12] {
                    copy_row(&mut vh.velocity[span.clone()], v.velocity());
                }
                if h[13] {
                    copy_row(&mut vh.acceleration[span], v.acceleration());
                }
            }
        }
        for &(k, q, off) in &self.online_vehicles {
            let v = &vehicles[self.req.vehicles[k]];
            let x = [v.displacement(), v.velocity(), v.acceleration()][q];
            copy_row(&mut self.online_row[off..off + x.len()], x);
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
        // The deck-peak scan's tail when the positions' pass summed it.
        let mut scan_tail = None;
        // Per position quantity: computed on this step (kept or reduced).
        let need: [bool; 6] = std::array::from_fn(|q| h[4 + q] || self.position_needed[q]);
        if n_p > 0 && need.contains(&true) {
            let pv = if self.online_positions_in_row {
                let from = if self.online_wheels { n_w } else { 0 };
                &mut self.online_row[from..from + 6 * n_p]
            } else {
                &mut self.position_values[..6 * n_p]
            };
            if let Some(m) = &self.modal {
                // A carrier in modal coordinates: the four modal sums of a position at once.
                if need[1] || need[2] || need[3] {
                    scan_tail = Some(m.positions_and_tail(y, yd, ydd, pv, n_p));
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
                let first = st.step_index == 0;
                let (psi, loads) = (&self.psi[..n_p * n_b], &self.static_loads[..]);
                if n_p == 1 {
                    // One position: the two sums in registers (the same terms in the same order).
                    let (mut d, mut m) = (0.0, 0.0);
                    for (i, _) in st.vehicle_on_carrier().iter().enumerate().filter(|v| first || *v.1) {
                        for j in st.vehicle_contacts(i) {
                            let sh = c.shape_under(j);
                            if sh.len == 0 {
                                continue;
                            }
                            let load = -loads[j];
                            let [a, b] = pair_dot(sh, psi);
                            d += load * a;
                            m += load * b;
                        }
                    }
                    (sd[0], sm[0]) = (d, m);
                } else {
                    sd.fill(0.0);
                    sm.fill(0.0);
                    for (i, _) in st.vehicle_on_carrier().iter().enumerate().filter(|v| first || *v.1) {
                        for j in st.vehicle_contacts(i) {
                            let sh = c.shape_under(j);
                            if sh.len == 0 {
                                continue;
                            }
                            let load = -loads[j];
                            for ((d, m), pairs) in sd.iter_mut().zip(sm.iter_mut()).zip(psi.chunks_exact(n_b)) {
                                let [a, b] = pair_dot(sh, pairs);
                                *d += load * a;
                                *m += load * b;
                            }
                        }
                    }
                }
            }
            if keep {
                // The six histories' rows (by index: `record/per_step.rs` module doc).
                let kept = [
                    &mut o.displacement,
                    &mut o.velocity,
                    &mut o.acceleration,
                    &mut o.bending_moment,
                    &mut o.static_displacement,
                    &mut o.static_bending_moment,
                ];
                if n_p == 1 {
                    // One position: a store a quantity.
                    for ((history, &x), &kept) in kept.into_iter().zip(&pv[..6]).zip(&h[4..10]) {
                        if kept {
                            history[r] = x;
                        }
                    }
                } else {
                    for (q, (history, &kept)) in kept.into_iter().zip(&h[4..10]).enumerate() {
                        if kept {
                            copy_row(&mut history[r * n_p..(r + 1) * n_p], &pv[q * n_p..(q + 1) * n_p]);
                        }
                    }
                }
            }
            if !self.online_positions_in_row {
                for &(q, off) in &self.online_positions {
                    copy_row(&mut self.online_row[off..off + n_p], &self.position_values[q * n_p..(q + 1) * n_p]);
                }
            }
        }
        if !self.online_row.is_empty() {
            self.online.update_row(t, &self.online_row);
        }
        let o = &mut self.out;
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
        if let Some(g) = self.empty_wheels {
            self.groups[g].own.end_step();
        }
        if self.req.deck_peak() {
            if let Some(m) = self.modal.as_ref() {
                let found = match scan_tail {
                    Some(tail) => m.scan_with_tail(y, self.deck_peak_abs, tail),
                    None => m.scan(y, self.deck_peak_abs),
                };
                if let Some((node, w)) = found {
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

    /// Room for more history rows than the run was sized for (doubling).
    #[cold]
    fn grow_histories(&mut self) {
        self.size_histories((2 * self.rows_cap).max(16));
    }

    /// Every fixed-width history sized for `cap` rows (`record/per_step.rs`).
    pub(super) fn size_histories(&mut self, cap: usize) {
        let n_w = self.n_wheels;
        let n_p = self.positions.len();
        let h = self.kept;
        let o = &mut self.out;
        if h.contains(&true) {
            o.time.resize(cap, 0.0);
        }
        for (k, v) in [&mut o.contact_force, &mut o.wheel_position, &mut o.road_input, &mut o.deflection_under_wheel].into_iter().enumerate() {
            if h[k] {
                v.resize(cap * n_w, 0.0);
            }
        }
        for (q, v) in
            [&mut o.displacement, &mut o.velocity, &mut o.acceleration, &mut o.bending_moment, &mut o.static_displacement, &mut o.static_bending_moment]
                .into_iter()
                .enumerate()
        {
            if h[4 + q] {
                v.resize(cap * n_p, 0.0);
            }
        }
        for &i in &self.req.vehicles {
            let vh = &mut o.vehicles[i];
            let n = vh.dof_names.len();
            for (q, v) in [&mut vh.displacement, &mut vh.velocity, &mut vh.acceleration].into_iter().enumerate() {
                if h[11 + q] {
                    v.resize(cap * n, 0.0);
                }
            }
        }
        self.rows_cap = cap;
    }

    /// The fixed-width histories cut to the rows written (before they are handed over).
    pub(super) fn cut_histories(&mut self) {
        let rows = self.rows;
        let (n_w, n_p) = (self.n_wheels, self.positions.len());
        let h = self.kept;
        let o = &mut self.out;
        if h.contains(&true) {
            o.time.truncate(rows);
        }
        for (k, v) in [&mut o.contact_force, &mut o.wheel_position, &mut o.road_input, &mut o.deflection_under_wheel].into_iter().enumerate() {
            if h[k] {
                v.truncate(rows * n_w);
            }
        }
        for (q, v) in
            [&mut o.displacement, &mut o.velocity, &mut o.acceleration, &mut o.bending_moment, &mut o.static_displacement, &mut o.static_bending_moment]
                .into_iter()
                .enumerate()
        {
            if h[4 + q] {
                v.truncate(rows * n_p);
            }
        }
        for &i in &self.req.vehicles {
            let n = o.vehicles[i].dof_names.len();
            let vh = &mut o.vehicles[i];
            for (q, v) in [&mut vh.displacement, &mut vh.velocity, &mut vh.acceleration].into_iter().enumerate() {
                if h[11 + q] {
                    v.truncate(rows * n);
                }
            }
        }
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
