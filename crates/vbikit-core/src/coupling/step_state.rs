//! The coupled step's state for a checkpoint (`checkpoint.rs`): what [`CoupledStep`] needs
//! to go on from a step exactly as if it had not stopped.

use super::*;

impl<C, V> crate::checkpoint::RunState for CoupledStep<'_, C, V>
where
    C: Carrier + crate::checkpoint::RunState,
    V: VehicleSide + crate::checkpoint::RunState,
{
    /// The step's time and index, the wheels, which vehicles are parked, the contact points
    /// and profile terms (a parked vehicle keeps those of t = 0), the forces (Newton's start),
    /// the open contacts, then the carrier and every vehicle.
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"STEP");
        w.f64(self.time);
        w.usize(self.step_index);
        w.usize(self.wheels.len());
        for s in &self.wheels {
            for v in [s.x, s.dx, s.r, s.r_slope, s.w, s.w_slope, s.contact_force] {
                w.f64(v);
            }
            w.bool(s.separated);
        }
        w.bools(&self.parked);
        w.bools(&self.flat);
        w.bools(&self.retired);
        w.bools(&self.was_carried);
        w.bools(&self.vehicle_on);
        w.usize(self.motions.len());
        for m in &self.motions {
            for v in [m.x, m.dx, m.ddx] {
                w.f64(v);
            }
        }
        w.usize(self.points.len());
        for p in &self.points {
            for v in [p.x, p.y, p.dx, p.ddx, p.stiffness, p.damping, p.mass] {
                w.f64(v);
            }
        }
        w.f64s(&self.base);
        w.f64s(&self.forces);
        w.bools(&self.on_carrier);
        w.bools(&self.open);
        w.bool(self.carrier.is_some());
        if let Some(c) = &self.carrier {
            c.save_state(w);
        }
        w.usize(self.vehicles.len());
        for v in &self.vehicles {
            v.save_state(w);
        }
    }

    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"STEP")?;
        self.time = r.f64()?;
        self.step_index = r.usize()?;
        r.len_of("wheels", self.wheels.len())?;
        for s in &mut self.wheels {
            for v in [&mut s.x, &mut s.dx, &mut s.r, &mut s.r_slope, &mut s.w, &mut s.w_slope, &mut s.contact_force] {
                *v = r.f64()?;
            }
            s.separated = r.bool()?;
        }
        r.bools_into("parked vehicles", &mut self.parked)?;
        r.bools_into("vehicles on flat road", &mut self.flat)?;
        r.bools_into("retired vehicles", &mut self.retired)?;
        r.bools_into("contacts that have been on the carrier", &mut self.was_carried)?;
        r.bools_into("vehicles on the carrier", &mut self.vehicle_on)?;
        r.len_of("vehicle motions", self.motions.len())?;
        for m in &mut self.motions {
            for v in [&mut m.x, &mut m.dx, &mut m.ddx] {
                *v = r.f64()?;
            }
        }
        r.len_of("contact points", self.points.len())?;
        for p in &mut self.points {
            for v in [&mut p.x, &mut p.y, &mut p.dx, &mut p.ddx, &mut p.stiffness, &mut p.damping, &mut p.mass] {
                *v = r.f64()?;
            }
        }
        r.f64s_into("profile terms", &mut self.base)?;
        r.f64s_into("contact forces", &mut self.forces)?;
        r.bools_into("contacts on the carrier", &mut self.on_carrier)?;
        r.bools_into("open contacts", &mut self.open)?;
        let has = r.bool()?;
        match (&mut self.carrier, has) {
            (Some(c), true) => c.restore_state(r)?,
            (None, false) => {}
            _ => return Err(crate::checkpoint::resume_error(has, "checkpoint layout mismatch: carrier present in one run only")),
        }
        r.len_of("vehicles", self.vehicles.len())?;
        for v in &mut self.vehicles {
            v.restore_state(r)?;
        }
        // Which vehicles sleep follows from the time and the retired flags.
        self.awake_stale = true;
        Ok(())
    }
}
