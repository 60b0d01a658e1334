//! The coupled step's sleeping cars (module doc of `coupling/step.rs`): which vehicles are
//! asked for, the time before which a parked vehicle nobody asked for sleeps, and the list
//! of awake vehicles a step visits.

use super::*;

/// A sleeping vehicle wakes this far [m] before its first wheel could reach the carrier or
/// road that is not flat: from then on it is located every step as a parked vehicle, so
/// the round-off of the wake time (`Kinematics::time_to_travel`) cannot change a result.
const WAKE_MARGIN: f64 = 1.0;

impl<C: Carrier, V: VehicleSide> CoupledStep<'_, C, V> {
    /// Say whose response is asked for (`asked[i]` for vehicle i; without this call, every
    /// vehicle's): a vehicle not asked for is retired once it has left the carrier (module
    /// doc).
    pub fn with_asked(mut self, asked: &[bool]) -> Result<Self> {
        if asked.len() != self.ranges.len() {
            return Err(CoreError::config("outputs.vehicles", format!("{} flags", asked.len()), format!("needs one per vehicle ({})", self.ranges.len())));
        }
        self.asked.copy_from_slice(asked);
        let span = self.carrier.as_ref().map(|c| c.carried_span());
        let never = super::fixed::NO_SLEEPING.with(|g| g.get());
        for i in 0..self.ranges.len() {
            self.wake[i] = if self.asked[i] || never { f64::NEG_INFINITY } else { self.sleeps_until(i, span) };
        }
        self.awake_stale = true;
        Ok(self)
    }

    /// The time [s] before which vehicle `i`, parked at t = 0, can sleep: every wheel stays
    /// off the carrier's span and on flat road until then (`WAKE_MARGIN` before either
    /// ends); `-inf` if it cannot sleep, `inf` if it never has to wake.
    fn sleeps_until(&self, i: usize, span: Option<(f64, f64)>) -> f64 {
        let kin = &self.kinematics[i];
        let dir = kin.direction();
        let (a, b) = self.ranges[i];
        let mut d = f64::INFINITY;
        for j in a..b {
            // The contact points of t = 0 (set up by `new`).
            let x = self.points[j].x;
            d = d.min(self.profiles[self.contacts[j].profile].flat_distance(x, dir));
            if let Some((lo, hi)) = span {
                d = d.min(crate::excitation::profile::distance_to(x, dir, lo, hi));
            }
        }
        let d = d - WAKE_MARGIN;
        if d > 0.0 {
            kin.time_to_travel(d).unwrap_or(f64::INFINITY)
        } else {
            f64::NEG_INFINITY
        }
    }

    /// The vehicles a step at `t` visits: those neither retired nor asleep.
    pub(super) fn refresh_awake(&mut self, t: f64) {
        self.awake.clear();
        self.next_wake = f64::INFINITY;
        for i in 0..self.ranges.len() {
            if self.retired[i] {
                continue;
            }
            if t < self.wake[i] {
                self.next_wake = self.next_wake.min(self.wake[i]);
                continue;
            }
            self.awake.push(i);
        }
        self.awake_stale = false;
    }
}
