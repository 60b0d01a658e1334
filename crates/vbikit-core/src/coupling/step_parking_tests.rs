//! Which vehicles the coupled step steps: counted on a rigid deck and vehicles that count
//! their steps (the numbers are the runs' own tests: `tests/traffic_outputs.rs`).

use super::*;
use crate::excitation::ProfileSpec;
use crate::simulation::Speed;

/// A rigid deck on [0, 10] m: carries the points on it, no response.
struct RigidDeck {
    on: Vec<bool>,
    zeros: Vec<f64>,
}

impl Carrier for RigidDeck {
    fn predict(&mut self, points: &[ContactPoint]) {
        for (on, p) in self.on.iter_mut().zip(points) {
            *on = (0.0..=10.0).contains(&p.x);
        }
    }
    fn carries(&self, j: usize) -> bool {
        self.on[j]
    }
    fn weighted_free(&self) -> &[f64] {
        &self.zeros
    }
    fn weighted_compliance(&self) -> &[f64] {
        &self.zeros
    }
    fn advance(&mut self, _forces: &[f64]) {}
    fn response_under(&self, _j: usize) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn is_finite(&self) -> bool {
        true
    }
}

/// One wheel, no response; counts its steps.
struct Counted {
    steps: usize,
    zero: [f64; 1],
}

impl VehicleSide for Counted {
    fn n_wheels(&self) -> usize {
        1
    }
    fn predict(&mut self) {
        self.steps += 1;
    }
    fn weighted_free(&self) -> &[f64] {
        &self.zero
    }
    fn weighted_compliance(&self) -> &[f64] {
        &self.zero
    }
    fn advance(&mut self, _forces: &[f64]) {}
    fn is_finite(&self) -> bool {
        true
    }
}

#[test]
fn waiting_coasting_and_gone_vehicles_are_not_stepped() {
    let profiles = vec![Profile::from_spec(&ProfileSpec::Smooth, "profiles[0]").unwrap()];
    // 10 m/s; x_start and entry time per vehicle: 0 crosses (asked), 1 crosses (not asked),
    // 2 coasts 20 m before the deck (not asked), 3 waits past the run.
    let starts = [(0.0, 0.0), (0.0, 0.0), (-20.0, 0.0), (-5.0, 100.0)];
    let kin = starts.iter().map(|&(x, t)| Kinematics::new(&Speed::Constant { value: 10.0 }, t, 1, x, "v").unwrap()).collect();
    let contacts = (0..4)
        .map(|i| Contact {
            vehicle: i,
            dof: None,
            tyre_stiffness: 0.0,
            tyre_damping: 0.0,
            contact_mass: 0.0,
            static_load: 1e4,
            x_offset: 0.0,
            y: 0.0,
            profile: 0,
        })
        .collect();
    let vehicles = (0..4).map(|_| Counted { steps: 0, zero: [0.0] }).collect();
    let deck = RigidDeck { on: vec![false; 4], zeros: vec![0.0; 16] };
    let mut st = CoupledStep::new(Some(deck), &profiles, kin, vehicles, contacts, &[1e4; 4], 0.01).unwrap().with_asked(&[true, false, false, false]).unwrap();
    for _ in 0..400 {
        st.step().unwrap();
    }
    let steps: Vec<usize> = st.vehicles().iter().map(|v| v.steps).collect();
    // 0: every step. 1: on the deck for t in (0, 1] s (100 steps), retired at the first step
    // off it. 2: parked on the smooth approach until its wheel reaches the deck at t = 2 s,
    // stepped on it for t in [2, 3] s (101 steps), then retired. 3: never.
    assert_eq!(steps, vec![400, 100, 101, 0]);
    assert_eq!(st.retired(), &[false, true, true, false]);
    assert_eq!(st.parked(), &[false, false, false, true]);
    // A parked or retired vehicle's force stays where it was (its static load).
    assert!(st.wheels.iter().all(|w| w.contact_force == 1e4));
}
