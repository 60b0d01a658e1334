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

use crate::checkpoint::RunState;

impl RunState for Recorder<'_> {
    /// The reducers, the deck peak, the contact-loss flags, the work integral and the time of
    /// the previous step. The histories are not saved: a checkpoint is taken right after
    /// they were handed over ([`Recorder::drain_rows`]).
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        debug_assert!(self.out.time.is_empty() && self.out.contact_force.is_empty(), "drain the rows before a checkpoint");
        w.tag(b"RCRD");
        w.f64(self.prev_time);
        self.wheel_extremes.save_state(w);
        // One reducer per reduced quantity, as before the quantities shared one reducer.
        let n_p = self.positions.len();
        for k in 0..self.position_reduced.len() {
            self.position_extremes.channels(k * n_p..(k + 1) * n_p).save_state(w);
        }
        w.usize(self.vehicle_extremes.len());
        for ext in &self.vehicle_extremes {
            for e in ext {
                e.save_state(w);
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
        self.wheel_extremes.restore_state(r)?;
        let n_p = self.positions.len();
        for k in 0..self.position_reduced.len() {
            let mut e = crate::observe::Extremes::new(n_p);
            e.restore_state(r)?;
            self.position_extremes.set_channels(k * n_p, &e);
        }
        r.len_of("vehicles", self.vehicle_extremes.len())?;
        for ext in &mut self.vehicle_extremes {
            for e in ext {
                e.restore_state(r)?;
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
