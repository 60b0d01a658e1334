//! The coupled step: wheel kinematics and the contact law, the assembly of the two sides of
//! the contact seam (`crate::contact`) over the contacts, and its small solve. Nothing else:
//! the carrier (bridge, track) and each vehicle integrate themselves.
//!
//! One step to `t_{n+1}`: every moving vehicle predicts; the contact points (position, speed,
//! the tyre weights) go to the carrier, which predicts its free response and compliance; the
//! contact forces solve
//!
//! ```text
//! (I - Hc + Gc) R = W + k r + c r' + m r'' + fc - vc        (see `contact.rs`)
//! ```
//!
//! and go back to both sides, which advance. `r', r''` are the time derivatives of the
//! profile under the moving wheel (`r_x x'`, `r_xx x'^2 + r_x x''`).
//!
//! Decisions:
//! - The system splits by vehicle: `Gc` couples only a vehicle's own wheels and `Hc` only
//!   contacts on the carrier. So the vehicles with a wheel on the carrier form one system
//!   (usually one vehicle: two to a few wheels) and every other vehicle its own small one; a
//!   step costs what the wheels on the deck cost, plus a few dozen operations per vehicle
//!   elsewhere, however many vehicles the run holds.
//! - A vehicle off the carrier that has never been stepped is **parked** while the exact
//!   solution is its initial state: standing still before its entry time, or driving over a
//!   stretch of road that is flat where its wheels are (every wheel's profile elevation equal
//!   to its value at t = 0, slope and curvature zero; e.g. a smooth approach). It is then at
//!   rest in its static equilibrium (the equations give it zero acceleration, so stepping it
//!   would only add round-off to zero), so it is not stepped and its contact forces stay at
//!   their initial values; its wheels are located every step once it moves (their positions
//!   are recorded, and they tell when it reaches the carrier or a rough stretch). It costs
//!   its motion and one profile evaluation a wheel a step, none once it stands still.
//! - A vehicle whose response nobody asked for ([`CoupledStep::with_asked`]: the recorder
//!   asks for the vehicles of `outputs.vehicles`, and for all of them with the energy terms)
//!   is **retired** once it has left the carrier: every one of its wheels has been on the
//!   carrier and none is now (the motion is monotone, so it does not come back; a vehicle
//!   longer than the deck is not retired between its axle groups). A retired vehicle is no
//!   longer located or stepped: its wheels keep their last state, which is not recorded.
//!   Without `with_asked` every vehicle is asked (integrated to the run's end).
//! - A parked vehicle nobody asked for **sleeps** until a wake time fixed at set-up: the time
//!   its kinematics take it to `WAKE_MARGIN` (1 m) before its first wheel could reach the
//!   carrier's span ([`Carrier::carried_span`]) or road that is not flat
//!   ([`Profile::flat_distance`]). Asleep, it is not located or visited at all (its contact
//!   points, profile terms and wheel states keep their last values, which nobody records);
//!   awake, it is a parked vehicle located every step, so every recorded output is that of
//!   the run where it is located throughout (`tests/fixed_path.rs`, bit for bit). Which
//!   vehicles sleep follows from the time and the retired flags: nothing is checkpointed for
//!   it. A vehicle asked for is never put to sleep (its wheel positions are recorded).
//! - The step's loops run over the **awake** vehicles only (neither asleep nor retired; the
//!   list is rebuilt when one wakes or retires), so a step costs what the awake vehicles cost,
//!   however many wait or have gone.
//! - One vehicle awake and moving, with 2 to 4 linear wheels (the common crossing), takes the
//!   **fixed-size path** (`step_fixed.rs`): the same operations with the wheel count a const
//!   generic. The rule is `fixed_wheels`, one function, evaluated per vehicle at set-up.
//! - Two-wheel systems are solved by Cramer's rule when well conditioned (one division on the
//!   step's critical path instead of three in a chain); larger ones by Gaussian elimination
//!   with partial pivoting (`linalg::dense`).
//! - Nothing is allocated inside `step`.
//! - Contact laws are per contact ([`CoupledStep::with_contact_laws`]; default linear). A
//!   block holding a nonlinear Hertz contact is solved by Newton's method (`coupling/hertz.rs`);
//!   a block without one takes the linear path unchanged (one dense solve).

use super::hertz::{ContactLaw, HertzContact, HertzWork};
use super::kinematics::{Kinematics, Motion};
use crate::contact::{Carrier, ContactPoint, VehicleSide};
use crate::error::{CoreError, Result};
use crate::excitation::spline::SplineCursor;
use crate::excitation::Profile;
use crate::linalg::solve_dense_in_place;

/// One contact point (wheel) of the run, with its vehicle-level data.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Index of the owning vehicle. A vehicle's contacts are consecutive, in vehicle order.
    pub vehicle: usize,
    /// The owning vehicle's DOF the tyre acts on (index into that vehicle's DOFs), if any.
    pub dof: Option<usize>,
    /// Tyre stiffness [N/m] and damping [N s/m] (zero without a DOF).
    pub tyre_stiffness: f64,
    pub tyre_damping: f64,
    /// Mass rigidly following the contact [kg].
    pub contact_mass: f64,
    /// Static wheel load W_j [N].
    pub static_load: f64,
    /// Offset from the vehicle reference point, forward positive [m].
    pub x_offset: f64,
    /// Lateral position on the deck [m], positive to the left of +x (the vehicle's lateral
    /// position plus the wheel's offset, turned with the direction of travel).
    pub y: f64,
    /// Index into the profile list.
    pub profile: usize,
}

/// What a wheel sees at a time step (for output).
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelState {
    pub x: f64,
    pub dx: f64,
    /// Profile elevation and its x-slope under the wheel.
    pub r: f64,
    pub r_slope: f64,
    /// Carrier displacement and slope under the wheel (0 off the carrier).
    pub w: f64,
    pub w_slope: f64,
    pub contact_force: f64,
    /// The wheel is off its rail this step (an open nonlinear Hertz contact, force 0).
    pub separated: bool,
}

/// The coupled system and its state; call [`CoupledStep::step`] once per time step.
pub struct CoupledStep<'a, C: Carrier, V: VehicleSide> {
    carrier: Option<C>,
    profiles: &'a [Profile],
    kinematics: Vec<Kinematics>,
    vehicles: Vec<V>,
    contacts: Vec<Contact>,
    /// Contact range of each vehicle.
    ranges: Vec<(usize, usize)>,
    dt: f64,
    pub time: f64,
    pub step_index: usize,
    pub wheels: Vec<WheelState>,
    /// At rest in the initial equilibrium, not stepped (module doc).
    parked: Vec<bool>,
    /// A parked vehicle that moves is on flat road this step (every wheel's `r` equals its
    /// `rest_r`, `r' = r'' = 0`): still at rest.
    flat: Vec<bool>,
    /// Each contact's profile elevation at t = 0 [m].
    rest_r: Vec<f64>,
    /// Each contact's profile cursor: the spline interval of its last evaluation
    /// ([`Profile::eval_from`]; a cache, not state: any cursor gives the same bits, so it is
    /// not checkpointed).
    profile_hints: Vec<SplineCursor>,
    /// Whether each vehicle's response is asked for (never retired), and which are retired.
    asked: Vec<bool>,
    retired: Vec<bool>,
    /// Per contact: has been on the carrier (retirement test of vehicles not asked for).
    was_carried: Vec<bool>,
    /// Per vehicle: some wheel on the carrier this step; how many are, and the last of them.
    vehicle_on: Vec<bool>,
    n_on: usize,
    last_on: usize,
    /// Each vehicle's motion at the current step.
    motions: Vec<Motion>,
    // Work buffers.
    points: Vec<ContactPoint>,
    /// `W + k r + c r' + m r''` per contact.
    base: Vec<f64>,
    forces: Vec<f64>,
    on_carrier: Vec<bool>,
    active: Vec<usize>,
    system: Vec<f64>,
    rhs: Vec<f64>,
    /// Nonlinear contacts (see `with_contact_laws`): per contact, per vehicle, any at all.
    hertz: Vec<Option<HertzContact>>,
    hertz_vehicle: Vec<bool>,
    any_hertz: bool,
    hertz_work: HertzWork,
    open: Vec<bool>,
    block_laws: Vec<Option<HertzContact>>,
    block_r: Vec<f64>,
    block_open: Vec<bool>,
    /// Per vehicle: the wheel count of the fixed-size path (`step_fixed.rs`), 0 for the
    /// general path.
    fixed: Vec<usize>,
    /// Per vehicle: a parked vehicle nobody asked for sleeps (is not located, stepped or
    /// visited) at the steps with `t < wake` (module doc); `-inf`: never sleeps.
    wake: Vec<f64>,
    /// The vehicles a step visits, ascending: neither retired nor asleep. Rebuilt when one
    /// wakes (the earliest wake time to come: `next_wake`) or retires (`awake_stale`).
    awake: Vec<usize>,
    next_wake: f64,
    awake_stale: bool,
}

impl<'a, C: Carrier, V: VehicleSide> CoupledStep<'a, C, V> {
    /// Set up the coupled system at t = 0: the carrier (if any) at rest, each vehicle at rest
    /// in its static equilibrium on the profile, `initial_forces` the contact forces there.
    pub fn new(
        carrier: Option<C>,
        profiles: &'a [Profile],
        kinematics: Vec<Kinematics>,
        vehicles: Vec<V>,
        contacts: Vec<Contact>,
        initial_forces: &[f64],
        dt: f64,
    ) -> Result<Self> {
        let n_c = contacts.len();
        let mut ranges = Vec::with_capacity(vehicles.len());
        let mut start = 0;
        for (i, v) in vehicles.iter().enumerate() {
            let end = start + v.n_wheels();
            if end > n_c || contacts[start..end].iter().any(|c| c.vehicle != i) {
                return Err(CoreError::config(format!("vehicles[{i}]"), "contacts", "each vehicle's contacts must be consecutive, in vehicle order"));
            }
            ranges.push((start, end));
            start = end;
        }
        if start != n_c || kinematics.len() != vehicles.len() || initial_forces.len() != n_c {
            return Err(CoreError::config(
                "vehicles",
                format!("{n_c} contacts"),
                "every contact must belong to a vehicle with kinematics and an initial force",
            ));
        }
        let n_v = ranges.len();
        let mut st = CoupledStep {
            carrier,
            profiles,
            kinematics,
            parked: vec![true; ranges.len()],
            flat: vec![false; ranges.len()],
            rest_r: vec![0.0; n_c],
            profile_hints: vec![SplineCursor::default(); n_c],
            asked: vec![true; ranges.len()],
            retired: vec![false; ranges.len()],
            was_carried: vec![false; n_c],
            vehicle_on: vec![false; ranges.len()],
            n_on: 0,
            last_on: 0,
            motions: vec![Motion { x: 0.0, dx: 0.0, ddx: 0.0 }; ranges.len()],
            vehicles,
            contacts,
            ranges,
            dt,
            time: 0.0,
            step_index: 0,
            wheels: vec![WheelState::default(); n_c],
            points: vec![ContactPoint::default(); n_c],
            base: vec![0.0; n_c],
            forces: initial_forces.to_vec(),
            on_carrier: vec![false; n_c],
            active: Vec::with_capacity(n_c),
            system: vec![0.0; n_c * n_c],
            rhs: vec![0.0; n_c],
            hertz: vec![None; n_c],
            hertz_vehicle: Vec::new(),
            any_hertz: false,
            hertz_work: HertzWork::new(0),
            open: vec![false; n_c],
            block_laws: Vec::new(),
            block_r: Vec::new(),
            block_open: Vec::new(),
            fixed: Vec::new(),
            wake: vec![f64::NEG_INFINITY; n_v],
            awake: (0..n_v).collect(),
            next_wake: f64::INFINITY,
            awake_stale: false,
        };
        st.fixed = st.fixed_wheels();
        st.locate(0.0);
        for (j, w) in st.wheels.iter_mut().enumerate() {
            w.contact_force = initial_forces[j];
            st.rest_r[j] = w.r;
        }
        Ok(st)
    }

    /// Which vehicles are parked (at rest in their initial equilibrium, not stepped) and
    /// which are retired (left the carrier, not asked for), at the current step.
    pub fn parked(&self) -> &[bool] {
        &self.parked
    }
    pub fn retired(&self) -> &[bool] {
        &self.retired
    }
    /// Per vehicle: some wheel on the carrier at the current step (all false before the
    /// first step: the carrier locates the points of t = 0 outside the step).
    pub fn vehicle_on_carrier(&self) -> &[bool] {
        &self.vehicle_on
    }
    /// The contacts of vehicle `i` (consecutive).
    pub fn vehicle_contacts(&self, i: usize) -> std::ops::Range<usize> {
        self.ranges[i].0..self.ranges[i].1
    }

    /// Give each contact its law (`laws[j]` for contact j; without this call every contact
    /// is linear). A nonlinear Hertz contact is weighted by 1 at its contact point (stiffness
    /// 1, no damping or following mass) and its row of the contact system is the law of
    /// `coupling/hertz.rs`; its static compression follows from its static load.
    pub fn with_contact_laws(mut self, laws: &[ContactLaw]) -> Result<Self> {
        let n_c = self.contacts.len();
        if laws.len() != n_c {
            return Err(CoreError::config("vehicles", format!("{} contact laws", laws.len()), format!("needs one law per contact ({n_c})")));
        }
        for (j, (law, c)) in laws.iter().zip(&self.contacts).enumerate() {
            self.hertz[j] = match *law {
                ContactLaw::Linear => None,
                ContactLaw::Hertz { coefficient } => {
                    if c.dof.is_none() || c.tyre_damping != 0.0 || !(coefficient > 0.0) {
                        return Err(CoreError::config(
                            format!("vehicles[{}].vehicle.wheels", c.vehicle),
                            format!("contact {j}"),
                            "a nonlinear Hertz contact needs a wheel DOF, no tyre damping and a coefficient > 0",
                        ));
                    }
                    Some(HertzContact::new(coefficient, c.static_load))
                }
            };
        }
        self.hertz_vehicle = self.ranges.iter().map(|&(a, b)| self.hertz[a..b].iter().any(|h| h.is_some())).collect();
        self.any_hertz = self.hertz_vehicle.iter().any(|&h| h);
        self.fixed = self.fixed_wheels();
        if self.any_hertz {
            self.hertz_work = HertzWork::new(n_c);
            self.block_laws = vec![None; n_c];
            self.block_r = vec![0.0; n_c];
            self.block_open = vec![false; n_c];
            // The contact points and profile terms at t = 0 with the Hertz weights.
            self.locate(0.0);
            for (w, f) in self.wheels.iter_mut().zip(&self.forces) {
                w.contact_force = *f;
            }
        }
        Ok(self)
    }

    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }
    pub fn carrier(&self) -> Option<&C> {
        self.carrier.as_ref()
    }
    pub fn carrier_mut(&mut self) -> Option<&mut C> {
        self.carrier.as_mut()
    }
    pub fn vehicles(&self) -> &[V] {
        &self.vehicles
    }
    /// The contact points of the last step (or of t = 0).
    pub fn points(&self) -> &[ContactPoint] {
        &self.points
    }

    /// Contact points, profile terms and wheel kinematics at time `t`.
    fn locate(&mut self, t: f64) {
        for &i in &self.awake {
            let (a, b) = self.ranges[i];
            if self.retired[i] {
                continue;
            }
            let kin = &self.kinematics[i];
            let m = kin.motion(t);
            self.motions[i] = m;
            // A parked vehicle has not moved since t = 0: its contact points, profile terms and
            // wheel states are those computed then.
            if t > 0.0 && self.parked[i] && m.dx == 0.0 && m.x == kin.x_start() {
                continue;
            }
            let dir = kin.direction();
            let parked = self.parked[i];
            let mut flat = parked;
            for j in a..b {
                let c = &self.contacts[j];
                let x = m.x + dir * c.x_offset;
                let [r, r1, r2] = self.profiles[c.profile].eval_from(x, &mut self.profile_hints[j]);
                if parked {
                    flat &= r == self.rest_r[j] && r1 == 0.0 && r2 == 0.0;
                }
                let (rt, rtt) = (r1 * m.dx, r2 * m.dx * m.dx + r1 * m.ddx);
                self.points[j] = ContactPoint { x, y: c.y, dx: m.dx, ddx: m.ddx, stiffness: c.tyre_stiffness, damping: c.tyre_damping, mass: c.contact_mass };
                self.base[j] = c.static_load + c.tyre_stiffness * r + c.tyre_damping * rt + c.contact_mass * rtt;
                self.wheels[j] = WheelState { x, dx: m.dx, r, r_slope: r1, w: 0.0, w_slope: 0.0, contact_force: 0.0, separated: false };
            }
            self.flat[i] = flat;
            if self.any_hertz && self.hertz_vehicle[i] {
                // A Hertz contact's row is in displacements: unit weights, and `base` the
                // profile alone (the law holds the static load through d0).
                for j in a..b {
                    if self.hertz[j].is_some() {
                        let p = &mut self.points[j];
                        (p.stiffness, p.damping, p.mass) = (1.0, 0.0, 0.0);
                        self.base[j] = self.wheels[j].r;
                    }
                }
            }
        }
    }

    /// Advance one time step to t + dt.
    // Inlined into the one time loop (`record::advance`, shared by `run` and the streamed
    // runs): measured fewer instructions than an out-of-line step.
    #[inline(always)]
    pub fn step(&mut self) -> Result<()> {
        let t = (self.step_index + 1) as f64 * self.dt;
        if self.awake_stale || t >= self.next_wake {
            self.refresh_awake(t);
        }
        // One vehicle awake, moving, with a few linear wheels: the fixed-size path.
        if let [v] = self.awake[..] {
            if !self.parked[v] && !self.retired[v] {
                match (self.fixed[v], self.ranges.len() == 1) {
                    (2, true) => return self.step_fixed::<2, true>(v, t),
                    (3, true) => return self.step_fixed::<3, true>(v, t),
                    (4, true) => return self.step_fixed::<4, true>(v, t),
                    (2, false) => return self.step_fixed::<2, false>(v, t),
                    (3, false) => return self.step_fixed::<3, false>(v, t),
                    (4, false) => return self.step_fixed::<4, false>(v, t),
                    _ => {}
                }
            }
        }
        self.locate(t);
        // The contacts of vehicles asleep or retired are off the carrier (`on_carrier` false
        // since they were last visited): only the awake ones are asked.
        match self.carrier.as_mut() {
            Some(c) => {
                c.predict(&self.points);
                for &i in &self.awake {
                    let (a, b) = self.ranges[i];
                    for j in a..b {
                        self.on_carrier[j] = c.carries(j);
                    }
                }
            }
            None => self.on_carrier.fill(false),
        }
        self.n_on = 0;
        for &i in &self.awake {
            let (a, b) = self.ranges[i];
            let on = self.on_carrier[a..b].iter().any(|&on| on);
            self.vehicle_on[i] = on;
            if on {
                self.n_on += 1;
                self.last_on = i;
            }
            if self.retired[i] {
                continue;
            }
            if self.parked[i] {
                let m = self.motions[i];
                let still = m.dx == 0.0 && m.x == self.kinematics[i].x_start();
                if !on && (still || self.flat[i]) {
                    continue;
                }
                self.parked[i] = false;
            }
            if !self.asked[i] && left_carrier(&mut self.was_carried[a..b], &self.on_carrier[a..b], on) {
                self.retired[i] = true;
                self.awake_stale = true;
                continue;
            }
            self.vehicles[i].predict();
        }
        self.solve_contacts(t)?;
        if let Some(c) = self.carrier.as_mut() {
            c.advance(&self.forces);
        }
        for &i in &self.awake {
            let (a, b) = self.ranges[i];
            if !self.parked[i] && !self.retired[i] {
                self.vehicles[i].advance(&self.forces[a..b]);
            }
        }
        // The wheels of vehicles asleep or retired keep their state (forces unchanged).
        for &i in &self.awake {
            let (a, b) = self.ranges[i];
            for j in a..b {
                let w = &mut self.wheels[j];
                w.contact_force = self.forces[j];
                w.separated = self.open[j];
                if self.on_carrier[j] {
                    if let Some(c) = self.carrier.as_ref() {
                        (w.w, w.w_slope) = c.response_under(j);
                    }
                }
            }
        }
        self.step_index += 1;
        self.time = t;
        self.check_finite()
    }

    /// The contact forces of this step: one system over the vehicles with a wheel on the
    /// carrier, one per other (moving) vehicle.
    fn solve_contacts(&mut self, t: f64) -> Result<()> {
        let n_c = self.contacts.len();
        let fail = |step: usize, message: String| CoreError::Solver { step, time: t, message };
        if self.n_on == 1 && !(self.any_hertz && self.hertz_vehicle[self.last_on]) {
            // The common case, one linear vehicle on the carrier: its block assembled in one
            // pass (the same additions in the same order as the general assembly below).
            let (a, b) = self.ranges[self.last_on];
            let n_w = b - a;
            let carrier = self.carrier.as_ref().unwrap_or_else(|| unreachable!("contacts on a carrier need a carrier"));
            let (hc, fc) = (carrier.weighted_compliance(), carrier.weighted_free());
            let v = &self.vehicles[self.last_on];
            let (gc, vc) = (&v.weighted_compliance()[..n_w * n_w], &v.weighted_free()[..n_w]);
            let (sys, rhs) = (&mut self.system[..n_w * n_w], &mut self.rhs[..n_w]);
            let on = &self.on_carrier[a..b];
            for p in 0..n_w {
                let j = a + p;
                for q in 0..n_w {
                    let mut e = if on[p] && on[q] { -hc[j * n_c + a + q] } else { 0.0 };
                    if p == q {
                        e += 1.0;
                    }
                    sys[p * n_w + q] = e + gc[p * n_w + q];
                }
                rhs[p] = self.base[j] + fc[j] - vc[p];
            }
            solve_dense_in_place(sys, rhs, n_w).map_err(|m| fail(self.step_index + 1, m))?;
            self.forces[a..b].copy_from_slice(rhs);
            return self.solve_off_carrier(t);
        }
        // Vehicles with a wheel on the carrier.
        self.active.clear();
        let mut hertz_active = false;
        for &i in &self.awake {
            let (a, b) = self.ranges[i];
            if !self.parked[i] && self.vehicle_on[i] {
                self.active.extend(a..b);
                hertz_active |= self.any_hertz && self.hertz_vehicle[i];
            }
        }
        let n_a = self.active.len();
        if n_a > 0 {
            let carrier = self.carrier.as_ref().unwrap_or_else(|| unreachable!("contacts on a carrier need a carrier"));
            let (hc, fc) = (carrier.weighted_compliance(), carrier.weighted_free());
            let sys = &mut self.system[..n_a * n_a];
            let identity = if hertz_active { 0.0 } else { 1.0 };
            for (p, &j) in self.active.iter().enumerate() {
                let row = &mut sys[p * n_a..(p + 1) * n_a];
                let on_j = self.on_carrier[j];
                for (q, &i) in self.active.iter().enumerate() {
                    row[q] = if on_j && self.on_carrier[i] { -hc[j * n_c + i] } else { 0.0 };
                }
                // A block with a Hertz contact is handed to Newton without the identity.
                row[p] += identity;
                self.rhs[p] = self.base[j] + fc[j];
            }
            let mut p0 = 0;
            for &i in &self.awake {
                let (a, b) = self.ranges[i];
                if self.parked[i] || !self.vehicle_on[i] {
                    continue;
                }
                let (gc, vc, n_w) = (self.vehicles[i].weighted_compliance(), self.vehicles[i].weighted_free(), b - a);
                for p in 0..n_w {
                    for q in 0..n_w {
                        sys[(p0 + p) * n_a + p0 + q] += gc[p * n_w + q];
                    }
                    self.rhs[p0 + p] -= vc[p];
                }
                p0 += n_w;
            }
            let rhs = &mut self.rhs[..n_a];
            if hertz_active {
                for (p, &j) in self.active.iter().enumerate() {
                    self.block_laws[p] = self.hertz[j];
                    self.block_r[p] = self.forces[j];
                }
                let (r, open) = (&mut self.block_r[..n_a], &mut self.block_open[..n_a]);
                open.fill(false);
                self.hertz_work.solve(sys, rhs, n_a, &self.block_laws[..n_a], r, open).map_err(|m| fail(self.step_index + 1, m))?;
                for (p, &j) in self.active.iter().enumerate() {
                    self.forces[j] = r[p];
                    self.open[j] = open[p];
                }
            } else {
                solve_dense_in_place(sys, rhs, n_a).map_err(|m| fail(self.step_index + 1, m))?;
                for (p, &j) in self.active.iter().enumerate() {
                    self.forces[j] = rhs[p];
                }
            }
        }
        self.solve_off_carrier(t)
    }

    /// The contact forces of every moving vehicle off the carrier, each alone.
    fn solve_off_carrier(&mut self, t: f64) -> Result<()> {
        let fail = |step: usize, message: String| CoreError::Solver { step, time: t, message };
        for k in 0..self.awake.len() {
            let i = self.awake[k];
            let (a, b) = self.ranges[i];
            if self.parked[i] || self.retired[i] || self.vehicle_on[i] {
                continue;
            }
            let (gc, vc, n_w) = (self.vehicles[i].weighted_compliance(), self.vehicles[i].weighted_free(), b - a);
            let sys = &mut self.system[..n_w * n_w];
            sys.copy_from_slice(gc);
            let hertz = self.any_hertz && self.hertz_vehicle[i];
            for p in 0..n_w {
                if !hertz {
                    sys[p * n_w + p] += 1.0;
                }
                self.rhs[p] = self.base[a + p] - vc[p];
            }
            let rhs = &mut self.rhs[..n_w];
            if hertz {
                let (r, open) = (&mut self.block_r[..n_w], &mut self.block_open[..n_w]);
                r.copy_from_slice(&self.forces[a..b]);
                open.fill(false);
                self.hertz_work.solve(sys, rhs, n_w, &self.hertz[a..b], r, open).map_err(|m| fail(self.step_index + 1, m))?;
                self.forces[a..b].copy_from_slice(r);
                self.open[a..b].copy_from_slice(open);
            } else {
                solve_dense_in_place(sys, rhs, n_w).map_err(|m| fail(self.step_index + 1, m))?;
                self.forces[a..b].copy_from_slice(rhs);
            }
        }
        Ok(())
    }

    /// A diverging or NaN state is an error naming the step, never a silent result.
    fn check_finite(&self) -> Result<()> {
        // Only the awake vehicles' states and forces changed this step (every force is
        // checked once, at the first step).
        let force_ok = |f: &f64| f * f <= 1e24;
        let ok = self.carrier.as_ref().is_none_or(|c| c.is_finite())
            && self.awake.iter().all(|&i| self.parked[i] || self.retired[i] || self.vehicles[i].is_finite())
            && if self.step_index == 1 {
                self.forces.iter().all(force_ok)
            } else {
                self.awake.iter().all(|&i| self.forces[self.ranges[i].0..self.ranges[i].1].iter().all(force_ok))
            };
        if ok {
            Ok(())
        } else {
            Err(self.diverged())
        }
    }

    #[cold]
    #[inline(never)]
    fn diverged(&self) -> CoreError {
        CoreError::Solver {
            step: self.step_index,
            time: self.time,
            message: "the response diverged (non-finite or larger than 1e12); reduce the time step or check the model".into(),
        }
    }
}

/// A vehicle (some wheel on the carrier this step: `on`; its wheels' `on_carrier` flags) has
/// left the carrier for good: each of its wheels has been on it and none is now. Updates
/// the wheels' `was_carried` flags.
fn left_carrier(was_carried: &mut [bool], on_carrier: &[bool], on: bool) -> bool {
    for (w, &c) in was_carried.iter_mut().zip(on_carrier) {
        *w |= c;
    }
    !on && was_carried.iter().all(|&w| w)
}

// Sleeping cars: whose response is asked for, the wake times, the awake list.
#[path = "step_sleep.rs"]
mod sleep;

// The fixed-size path of one vehicle with a few wheels.
#[path = "step_fixed.rs"]
mod fixed;
pub use fixed::{general_path_only, no_sleeping, FIXED_MAX_WHEELS};

// The step's checkpoint state (`checkpoint.rs`).
#[path = "step_state.rs"]
mod state;

#[cfg(test)]
#[path = "step_parking_tests.rs"]
mod parking_tests;
