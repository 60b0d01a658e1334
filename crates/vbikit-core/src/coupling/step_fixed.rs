//! The coupled step's fixed-size path: one linear vehicle with a few wheels (a quarter car,
//! a half car, a two- or four-wheel truck), the common case of a crossing.
//!
//! [`CoupledStep::step`] takes it when [`CoupledStep::fixed_wheels`] (the one rule) chose a
//! wheel count at set-up and the vehicle is moving (not parked) and not retired; otherwise
//! the general path runs, unchanged. The step is the general one with the wheel count `NW`
//! a const generic: the vehicle's contacts, points, profile terms and its `NW x NW` contact
//! system are fixed-size arrays (no index checks, the loops unrolled), the per-vehicle loops
//! (ranges, parked and retired flags, the on-carrier search) are gone, and the system is
//! solved by [`solve_dense_fixed`]. Every operation is the general path's, in the same order,
//! so the two give the same bits (`tests/fixed_path.rs`: the main job, a four-wheel car,
//! a vehicle that waits, enters and leaves unasked, and the cases the rule refuses).
//!
//! The vehicle's own predictor and corrector are fixed-size in
//! `vehicle/newmark_side.rs` on both paths (chosen by its DOF count).

use super::*;
use crate::linalg::dense::solve_dense_fixed;

/// Largest wheel count of the fixed-size path.
pub const FIXED_MAX_WHEELS: usize = 4;

thread_local! {
    /// Steppers set up on this thread take the general path only ([`general_path_only`]).
    static GENERAL_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Steppers set up on this thread let no vehicle sleep ([`no_sleeping`]).
    pub(super) static NO_SLEEPING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Run `f` with every coupled step set up inside it on this thread taking the general path
/// (a test comparing the two paths through a whole run, `simulate` and its recorder).
#[doc(hidden)]
pub fn general_path_only<R>(f: impl FnOnce() -> R) -> R {
    let before = GENERAL_ONLY.with(|g| g.replace(true));
    let r = f();
    GENERAL_ONLY.with(|g| g.set(before));
    r
}

/// Run `f` with every coupled step set up inside it on this thread locating every parked
/// vehicle every step (none sleeps; a test comparing the two through a whole run).
#[doc(hidden)]
pub fn no_sleeping<R>(f: impl FnOnce() -> R) -> R {
    let before = NO_SLEEPING.with(|g| g.replace(true));
    let r = f();
    NO_SLEEPING.with(|g| g.set(before));
    r
}

/// `[T; N]` views of the first `N` entries of a vector sized for the run's contacts.
#[inline(always)]
fn first<T, const N: usize>(v: &[T]) -> &[T; N] {
    v.first_chunk().unwrap_or_else(|| unreachable!("one entry per contact"))
}
#[inline(always)]
fn first_mut<T, const N: usize>(v: &mut [T]) -> &mut [T; N] {
    v.first_chunk_mut().unwrap_or_else(|| unreachable!("one entry per contact"))
}

impl<C: Carrier, V: VehicleSide> CoupledStep<'_, C, V> {
    /// The rule choosing the path, set up once per vehicle: the wheel count of the
    /// fixed-size path (linear contacts, 2 to [`FIXED_MAX_WHEELS`] wheels), or 0 for the
    /// general one. A step takes it when this vehicle is the only one awake and it moves.
    pub(super) fn fixed_wheels(&self) -> Vec<usize> {
        let general = GENERAL_ONLY.with(|g| g.get());
        let hertz = |i: usize| self.any_hertz && self.hertz_vehicle[i];
        let wheels = |(i, &(a, b)): (usize, &(usize, usize))| if general || hertz(i) || !(2..=FIXED_MAX_WHEELS).contains(&(b - a)) { 0 } else { b - a };
        self.ranges.iter().enumerate().map(wheels).collect()
    }

    /// Per vehicle: the wheel count of the fixed-size path it takes while it is the only
    /// vehicle awake and moving (0: the general path throughout).
    pub fn fixed_path_wheels(&self) -> &[usize] {
        &self.fixed
    }

    /// One step to `t` of the fixed-size path (module doc) for vehicle `v`, the only one
    /// awake, not parked or retired; the others are asleep or retired, which the general
    /// path would not visit either. `ALONE`: the run's only vehicle (its contacts `0..NW`,
    /// known at compile time).
    #[inline(always)]
    pub(super) fn step_fixed<const NW: usize, const ALONE: bool>(&mut self, v: usize, t: f64) -> Result<()> {
        let v = if ALONE { 0 } else { v };
        let a = if ALONE { 0 } else { self.ranges[v].0 };
        // `locate` for the one vehicle, moving: no parked or flat tests.
        let kin = &self.kinematics[v];
        let m = kin.motion(t);
        self.motions[v] = m;
        let dir = kin.direction();
        {
            let contacts = first::<Contact, NW>(&self.contacts[a..]);
            let (points, base, wheels, hints) = (
                first_mut::<ContactPoint, NW>(&mut self.points[a..]),
                first_mut::<f64, NW>(&mut self.base[a..]),
                first_mut::<WheelState, NW>(&mut self.wheels[a..]),
                first_mut::<SplineCursor, NW>(&mut self.profile_hints[a..]),
            );
            for j in 0..NW {
                let c = &contacts[j];
                let x = m.x + dir * c.x_offset;
                let [r, r1, r2] = self.profiles[c.profile].eval_from(x, &mut hints[j]);
                let (rt, rtt) = (r1 * m.dx, r2 * m.dx * m.dx + r1 * m.ddx);
                points[j] = ContactPoint { x, y: c.y, dx: m.dx, ddx: m.ddx, stiffness: c.tyre_stiffness, damping: c.tyre_damping, mass: c.contact_mass };
                base[j] = c.static_load + c.tyre_stiffness * r + c.tyre_damping * rt + c.contact_mass * rtt;
                wheels[j] = WheelState { x, dx: m.dx, r, r_slope: r1, w: 0.0, w_slope: 0.0, contact_force: 0.0, separated: false };
            }
        }
        self.flat[v] = false;
        let on = first_mut::<bool, NW>(&mut self.on_carrier[a..]);
        match self.carrier.as_mut() {
            Some(c) => {
                c.predict(&self.points);
                for (j, on) in on.iter_mut().enumerate() {
                    *on = c.carries(a + j);
                }
            }
            None => on.fill(false),
        }
        let on = *on;
        let on_any = on.iter().any(|&on| on);
        self.vehicle_on[v] = on_any;
        self.n_on = on_any as usize;
        if on_any {
            self.last_on = v;
        }
        let live = self.asked[v] || !left_carrier(&mut self.was_carried[a..a + NW], &on, on_any);
        if live {
            self.vehicles[v].predict();
            self.solve_fixed::<NW, ALONE>(v, t, &on, on_any)?;
        } else {
            self.retired[v] = true;
            self.awake_stale = true;
        }
        if let Some(c) = self.carrier.as_mut() {
            c.advance(&self.forces);
        }
        if live {
            self.vehicles[v].advance(&self.forces[a..a + NW]);
        }
        let (wheels, forces, open) =
            (first_mut::<WheelState, NW>(&mut self.wheels[a..]), first::<f64, NW>(&self.forces[a..]), first::<bool, NW>(&self.open[a..]));
        for j in 0..NW {
            let w = &mut wheels[j];
            w.contact_force = forces[j];
            w.separated = open[j];
            if on[j] {
                if let Some(c) = self.carrier.as_ref() {
                    (w.w, w.w_slope) = c.response_under(a + j);
                }
            }
        }
        self.step_index += 1;
        self.time = t;
        // `check_finite` for the one vehicle (not checked once retired; every force at the
        // first step, as there).
        let force_ok = |f: &f64| f * f <= 1e24;
        let forces_ok =
            if !ALONE && self.step_index == 1 { self.forces.iter().all(force_ok) } else { first::<f64, NW>(&self.forces[a..]).iter().all(force_ok) };
        let ok = self.carrier.as_ref().is_none_or(|c| c.is_finite()) && (!live || self.vehicles[v].is_finite()) && forces_ok;
        if ok {
            Ok(())
        } else {
            Err(self.diverged())
        }
    }

    /// The contact forces of the one vehicle: with the carrier's block when a wheel is on it
    /// (`solve_contacts`' one-vehicle branch), else alone (`solve_off_carrier`).
    #[inline(always)]
    fn solve_fixed<const NW: usize, const ALONE: bool>(&mut self, v: usize, t: f64, on: &[bool; NW], on_any: bool) -> Result<()> {
        let a = if ALONE { 0 } else { self.ranges[v].0 };
        let n_c = if ALONE { NW } else { self.contacts.len() };
        let vehicle = &self.vehicles[v];
        let gc = &vehicle.weighted_compliance().as_chunks::<NW>().0[..NW];
        let vc = first::<f64, NW>(vehicle.weighted_free());
        let base = first::<f64, NW>(&self.base[a..]);
        let mut sys = [[0.0; NW]; NW];
        let mut rhs = [0.0; NW];
        if on_any {
            let carrier = self.carrier.as_ref().unwrap_or_else(|| unreachable!("contacts on a carrier need a carrier"));
            let (hc, fc) = (carrier.weighted_compliance(), carrier.weighted_free());
            // The vehicle's contacts a..a + NW: its block of `Hc`, row p from (a + p, a).
            let fc = first::<f64, NW>(&fc[a..]);
            for p in 0..NW {
                let hc = first::<f64, NW>(&hc[(a + p) * n_c + a..]);
                for q in 0..NW {
                    let mut e = if on[p] && on[q] { -hc[q] } else { 0.0 };
                    if p == q {
                        e += 1.0;
                    }
                    sys[p][q] = e + gc[p][q];
                }
                rhs[p] = base[p] + fc[p] - vc[p];
            }
        } else {
            for p in 0..NW {
                sys[p] = gc[p];
                sys[p][p] += 1.0;
                rhs[p] = base[p] - vc[p];
            }
        }
        solve_dense_fixed(&mut sys, &mut rhs).map_err(|message| CoreError::Solver { step: self.step_index + 1, time: t, message })?;
        *first_mut::<f64, NW>(&mut self.forces[a..]) = rhs;
        Ok(())
    }
}
