//! Trains: several rail wagons at given offsets, each with its own parameters, become one
//! vehicle run per wagon (why several runs and not one vehicle: see `vehicle::rail`).
//!
//! Wagon `i` runs with the train's speed, entry time, direction and lateral position; its
//! approach length is the train's plus its `offset`, the distance [m] of its front wheel
//! behind the train's front wheel (the first wagon usually at 0). All wagons move together:
//! the same speed history from the same entry time keeps the offsets fixed.
//!
//! The train's run fields are those of a vehicle run, declared once for both
//! (`crate::run_fields`, where the macro's reason is given); [`TrainSpec::runs`] is the one
//! expansion, which Python asks for (`_core.train_runs`) instead of repeating it.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, require_non_negative, CoreError, Result};
use crate::simulation::{Speed, VehicleRunSpec};
use crate::vehicle::rail::RailWagon;
use crate::vehicle::VehicleSpec;

/// One wagon of a train and its place in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainWagon {
    pub wagon: RailWagon,
    /// Distance [m] of this wagon's front wheel behind the train's front wheel, >= 0.
    pub offset: f64,
}

crate::run_fields::with_run_fields! {
    /// A train as configured: its wagons, then the run fields (`crate::run_fields`) of the
    /// train as a whole (its approach length is its first wheel's; `wheel_profiles` holds one
    /// index per wheel of a wagon, eight, see `vehicle::rail` for the order).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct TrainSpec {
        pub wagons: Vec<TrainWagon>,
    }
}

impl TrainSpec {
    /// The vehicle runs of the train, one per wagon, in train order. `prefix` names the train.
    pub fn runs(&self, prefix: &str) -> Result<Vec<VehicleRunSpec>> {
        if self.wagons.is_empty() {
            return Err(CoreError::config(format!("{prefix}.wagons"), "[]", "a train needs at least one wagon"));
        }
        require_non_negative(&format!("{prefix}.approach_length"), self.approach_length)?;
        let mut out = Vec::with_capacity(self.wagons.len());
        for (i, w) in self.wagons.iter().enumerate() {
            let f = format!("{prefix}.wagons[{i}].offset");
            require_finite(&f, w.offset)?;
            require_non_negative(&f, w.offset)?;
            out.push(VehicleRunSpec {
                vehicle: VehicleSpec::RailWagon(w.wagon.clone()),
                speed: self.speed.clone(),
                entry_time: self.entry_time,
                direction: self.direction,
                approach_length: self.approach_length + w.offset,
                lateral_position: self.lateral_position,
                wheel_profiles: self.wheel_profiles.clone(),
            });
        }
        Ok(out)
    }
}
