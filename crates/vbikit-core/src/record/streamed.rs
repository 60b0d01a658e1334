//! The time loop shared by `run()` and the streamed runs ([`advance`]), and what a streamed
//! run (`stream.rs`) needs of the recorder: the rows recorded since the last hand-over, and
//! the recorder's state for a checkpoint (`checkpoint.rs`).

use super::{RecordedCarrier, Recorder};
use crate::coupling::step::CoupledStep;
use crate::error::Result;
use crate::simulation::{SimulationResult, VehicleHistory};
use crate::vehicle::NewmarkVehicle;

/// What runs after every step of [`advance`] (the receivers of a track run).
pub(crate) type EachStep<'f, C> = &'f mut dyn FnMut(&CoupledStep<'_, C, NewmarkVehicle>);

/// Steps `from + 1 ..= to` of a run: step, record, and `each` (the receivers) after every
/// step. The one loop over the steps of `run()` and of the streamed runs: a single
/// out-of-line copy per carrier, into which the step is inlined (`CoupledStep::step` is
/// `inline(always)`), as when `run()`'s loop was its only caller: two callers of an
/// out-of-line step measured 0.5 % more instructions in the main job; this form, next to
/// `Recorder::record`, 0.04 % (124.90 M -> 124.94 M).
#[inline(never)]
pub(crate) fn advance<C: RecordedCarrier>(
    stepper: &mut CoupledStep<'_, C, NewmarkVehicle>,
    recorder: &mut Recorder<'_>,
    from: usize,
    to: usize,
    mut each: Option<EachStep<'_, C>>,
) -> Result<()> {
    for _ in from + 1..=to {
        stepper.step()?;
        recorder.record(stepper);
        if let Some(f) = each.as_mut() {
            f(stepper);
        }
    }
    Ok(())
}

impl Recorder<'_> {
    /// The history rows recorded since the last call, as a result holding only those (and
    /// the static fields that fix the table's shapes: wheels, positions, nodes); the recorder
    /// keeps its buffers and their capacity (one chunk of a streamed run, `stream.rs`).
    pub(crate) fn drain_rows(&mut self) -> SimulationResult {
        fn take(v: &mut Vec<f64>) -> Vec<f64> {
            let out = v.clone();
            v.clear();
            out
        }
        // The reductions of the histories kept at every step take these rows first; the
        // fixed-width histories hand over the rows written and are sized again for as many.
        self.fold_histories();
        self.cut_histories();
        self.rows = 0;
        let o = &mut self.out;
        let mut s = SimulationResult {
            wheel_vehicle: o.wheel_vehicle.clone(),
            output_positions: o.output_positions.clone(),
            node_x: o.node_x.clone(),
            ..Default::default()
        };
        s.time = take(&mut o.time);
        for v in &mut o.vehicles {
            s.vehicles.push(VehicleHistory {
                name: v.name.clone(),
                dof_names: v.dof_names.clone(),
                displacement: take(&mut v.displacement),
                velocity: take(&mut v.velocity),
                acceleration: take(&mut v.acceleration),
            });
        }
        for (to, from) in [
            (&mut s.contact_force, &mut o.contact_force),
            (&mut s.wheel_position, &mut o.wheel_position),
            (&mut s.road_input, &mut o.road_input),
            (&mut s.deflection_under_wheel, &mut o.deflection_under_wheel),
            (&mut s.displacement, &mut o.displacement),
            (&mut s.velocity, &mut o.velocity),
            (&mut s.acceleration, &mut o.acceleration),
            (&mut s.bending_moment, &mut o.bending_moment),
            (&mut s.static_displacement, &mut o.static_displacement),
            (&mut s.static_bending_moment, &mut o.static_bending_moment),
            (&mut s.twist, &mut o.twist),
            (&mut s.nodal_time, &mut o.nodal_time),
            (&mut s.nodal_displacement, &mut o.nodal_displacement),
            (&mut s.nodal_velocity, &mut o.nodal_velocity),
            (&mut s.nodal_acceleration, &mut o.nodal_acceleration),
            (&mut s.nodal_rotation, &mut o.nodal_rotation),
            (&mut s.energy, &mut o.energy),
        ] {
            *to = take(from);
        }
        self.size_histories(self.rows_cap);
        s
    }

    /// Columns of the `twist` history of the whole run (0 without torsion or histories).
    pub(crate) fn twist_columns(&self) -> usize {
        if self.any_history && self.req.twist_history() {
            self.twist_fn.len()
        } else {
            0
        }
    }
}

use super::reduced::Source;
use crate::checkpoint::RunState;

impl Recorder<'_> {
    /// Read the checkpoint's reducer of `source` (no channels when it is not reduced).
    fn restore_reducer(&mut self, source: Source, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        let n = self.reducer(source).map_or(0, |e| e.n_channels());
        let mut e = crate::observe::Extremes::new(n);
        e.restore_state(r)?;
        self.set_reducer(source, &e);
        Ok(())
    }
}

impl RunState for Recorder<'_> {
    /// The reducers, the deck peak, the contact-loss flags, the work integral and the time of
    /// the previous step. The histories are not saved: a checkpoint is taken right after
    /// they were handed over ([`Recorder::drain_rows`]).
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        debug_assert!(self.rows == 0 && self.out.twist.is_empty(), "drain the rows before a checkpoint");
        w.tag(b"RCRD");
        w.f64(self.prev_time);
        // One reducer per reduced quantity, in the table order, as before the quantities
        // shared one reducer (`record/reduced.rs`).
        self.reducer_or_empty(Source::Wheels).save_state(w);
        for &q in &self.position_reduced {
            self.reducer_or_empty(Source::Position(q)).save_state(w);
        }
        w.usize(self.req.vehicles.len());
        for k in 0..self.req.vehicles.len() {
            for q in 0..3 {
                self.reducer_or_empty(Source::Vehicle(k, q)).save_state(w);
            }
        }
        self.twist_extremes.save_state(w);
        w.f64(self.deck_peak_abs);
        w.f64(self.work_power_prev);
        w.f64(self.work);
        let o = &self.out;
        w.bools(&o.contact_lost);
        w.f64s(&o.first_loss_time);
        for v in [o.deck_peak_displacement, o.deck_peak_x, o.deck_peak_time] {
            w.f64(v);
        }
    }

    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"RCRD")?;
        self.prev_time = r.f64()?;
        self.restore_reducer(Source::Wheels, r)?;
        for q in self.position_reduced.clone() {
            self.restore_reducer(Source::Position(q), r)?;
        }
        r.len_of("vehicles", self.req.vehicles.len())?;
        for k in 0..self.req.vehicles.len() {
            for q in 0..3 {
                self.restore_reducer(Source::Vehicle(k, q), r)?;
            }
        }
        self.twist_extremes.restore_state(r)?;
        self.deck_peak_abs = r.f64()?;
        self.work_power_prev = r.f64()?;
        self.work = r.f64()?;
        let o = &mut self.out;
        r.bools_into("contact-loss flags", &mut o.contact_lost)?;
        r.f64s_into("contact-loss times", &mut o.first_loss_time)?;
        for v in [&mut o.deck_peak_displacement, &mut o.deck_peak_x, &mut o.deck_peak_time] {
            *v = r.f64()?;
        }
        Ok(())
    }
}
