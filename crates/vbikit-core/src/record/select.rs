//! What a run records, as asked for by `outputs.vehicles` and `outputs.reductions`: the one
//! home of their rules (Python coerces types only).
//!
//! Decisions:
//! - `outputs.vehicles` selects whose wheels and DOFs are recorded: the wheel columns of the
//!   histories and of the per-wheel results (`contact_force`, `wheel_position`, ...,
//!   `static_wheel_load`, `contact_lost`) are the selected vehicles' wheels in vehicle order,
//!   `wheel_vehicle` naming the owner of each column; `vehicles[i]` keeps its name and DOF
//!   names for every vehicle, with histories (zero rows) and reductions only for the selected
//!   ones. The deck's own outputs (positions, quasi-static response, DAF, deck peak) see every
//!   wheel on the deck whatever the selection.
//! - A vehicle is *asked for* when it is selected, or when the energy terms are recorded
//!   (they sum over every vehicle): the coupled step retires a vehicle not asked for once it
//!   has left the deck (`coupling/step.rs`).
//! - `outputs.reductions` names quantities (the prefixes of the reduction names, with
//!   `vehicles.q` for every selected vehicle's `vehicles[i].q`), plus `daf` (the dynamic
//!   amplification, which needs the peaks of the dynamic and quasi-static displacement and
//!   moment, computed for it whether listed or not) and `deck_peak` (the scan of every node).
//!   A name the run has no channels for (positions without a bridge, twist without torsion)
//!   gives no entries. Left-out `daf` and `deck_peak` are NaN.
//! - `outputs.histories` is `true` (every history), `false` (none) or a list of names from
//!   [`HISTORY_NAMES`]: the result's history arrays (`contact_force`, ..., `twist`, `energy`),
//!   with `vehicles.q` for every selected vehicle's `vehicles[i].q`. The time axis is kept
//!   whenever one history is; an array not listed has no rows (shape `0 x n`, its columns
//!   kept), and the recorder neither computes nor stores it on a kept step (what a step
//!   computes is what the listed histories and the asked reductions need). `energy` is the
//!   history of `outputs.energy`, listed only with it (refused otherwise: it would record
//!   nothing). An empty list is `false`. The reductions are asked for separately
//!   (`outputs.reductions`) and see every step either way.

use crate::error::{CoreError, Result};
use crate::simulation::{Histories, OutputSpec, Selection};

/// Every name `outputs.reductions` accepts, in the order of the result's reductions.
pub const REDUCTION_NAMES: [&str; 13] = [
    "contact_force",
    "displacement",
    "velocity",
    "acceleration",
    "bending_moment",
    "static_displacement",
    "static_bending_moment",
    "twist",
    "vehicles.displacement",
    "vehicles.velocity",
    "vehicles.acceleration",
    "daf",
    "deck_peak",
];

/// Every name `outputs.histories` accepts, in the order of the result's arrays.
pub const HISTORY_NAMES: [&str; 15] = [
    "contact_force",
    "wheel_position",
    "road_input",
    "deflection_under_wheel",
    "displacement",
    "velocity",
    "acceleration",
    "bending_moment",
    "static_displacement",
    "static_bending_moment",
    "twist",
    "vehicles.displacement",
    "vehicles.velocity",
    "vehicles.acceleration",
    "energy",
];

/// The resolved choice (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Requested {
    /// The recorded vehicles, ascending.
    pub vehicles: Vec<usize>,
    /// Every vehicle is recorded.
    pub all_vehicles: bool,
    /// Per entry of [`REDUCTION_NAMES`]: listed (or all by default).
    pub reductions: [bool; 13],
    /// Per entry of [`HISTORY_NAMES`]: kept (all with `histories = true`, none with `false`).
    pub histories: [bool; 15],
}

impl Requested {
    pub fn contact_force(&self) -> bool {
        self.reductions[0]
    }
    /// The reductions of position quantity `q` (the order of `POSITION_QUANTITIES`).
    pub fn position(&self, q: usize) -> bool {
        self.reductions[1 + q]
    }
    pub fn twist(&self) -> bool {
        self.reductions[7]
    }
    /// The reductions of vehicle quantity `q` (displacement, velocity, acceleration).
    pub fn vehicle(&self, q: usize) -> bool {
        self.reductions[8 + q]
    }
    pub fn daf(&self) -> bool {
        self.reductions[11]
    }
    pub fn deck_peak(&self) -> bool {
        self.reductions[12]
    }
    /// Some history is kept (then so is the time axis).
    pub fn any_history(&self) -> bool {
        self.histories.iter().any(|&h| h)
    }
    /// The history of wheel quantity `k` (contact force, wheel position, road input,
    /// deflection under the wheel).
    pub fn wheel_history(&self, k: usize) -> bool {
        self.histories[k]
    }
    /// The history of position quantity `q` (the order of `POSITION_QUANTITIES`).
    pub fn position_history(&self, q: usize) -> bool {
        self.histories[4 + q]
    }
    pub fn twist_history(&self) -> bool {
        self.histories[10]
    }
    /// The history of vehicle quantity `q` (displacement, velocity, acceleration).
    pub fn vehicle_history(&self, q: usize) -> bool {
        self.histories[11 + q]
    }
    pub fn energy_history(&self) -> bool {
        self.histories[14]
    }
}

fn word(field: &str, w: &str, what: &str) -> Result<()> {
    if w == "all" {
        Ok(())
    } else {
        Err(CoreError::config(field, format!("{w:?}"), format!("must be \"all\" or a list of {what}")))
    }
}

/// Check `outputs.vehicles` and `outputs.reductions` for a run of `n_vehicles` vehicles.
pub fn resolve(o: &OutputSpec, n_vehicles: usize) -> Result<Requested> {
    let (vehicles, all_vehicles) = match &o.vehicles {
        None => ((0..n_vehicles).collect(), true),
        Some(Selection::Word(w)) => {
            word("outputs.vehicles", w, "vehicle indices")?;
            ((0..n_vehicles).collect(), true)
        }
        Some(Selection::List(list)) => {
            let mut seen = vec![false; n_vehicles];
            for (k, &i) in list.iter().enumerate() {
                let field = format!("outputs.vehicles[{k}]");
                if i >= n_vehicles {
                    return Err(CoreError::config(field, i, format!("must be a vehicle index < {n_vehicles}")));
                }
                if seen[i] {
                    return Err(CoreError::config(field, i, "lists a vehicle twice"));
                }
                seen[i] = true;
            }
            let v: Vec<usize> = (0..n_vehicles).filter(|&i| seen[i]).collect();
            let all = v.len() == n_vehicles;
            (v, all)
        }
    };
    let reductions = match &o.reductions {
        None => [true; 13],
        Some(Selection::Word(w)) => {
            word("outputs.reductions", w, "reduction names")?;
            [true; 13]
        }
        Some(Selection::List(list)) => {
            let mut r = [false; 13];
            for (k, name) in list.iter().enumerate() {
                let field = format!("outputs.reductions[{k}]");
                let Some(q) = REDUCTION_NAMES.iter().position(|n| n == name) else {
                    return Err(CoreError::config(field, format!("{name:?}"), format!("must be one of {}", REDUCTION_NAMES.join(", "))));
                };
                if r[q] {
                    return Err(CoreError::config(field, format!("{name:?}"), "is listed twice"));
                }
                r[q] = true;
            }
            r
        }
    };
    let histories = match &o.histories {
        Histories::All(keep) => [*keep; 15],
        Histories::Only(list) => {
            let mut h = [false; 15];
            for (k, name) in list.iter().enumerate() {
                let field = format!("outputs.histories[{k}]");
                let Some(q) = HISTORY_NAMES.iter().position(|n| n == name) else {
                    return Err(CoreError::config(field, format!("{name:?}"), format!("must be one of {}", HISTORY_NAMES.join(", "))));
                };
                if h[q] {
                    return Err(CoreError::config(field, format!("{name:?}"), "is listed twice"));
                }
                if q == 14 && !o.energy {
                    return Err(CoreError::config(field, format!("{name:?}"), "needs outputs.energy = true (the energy terms are recorded only then)"));
                }
                h[q] = true;
            }
            h
        }
    };
    // Without `outputs.energy` there is no energy history to keep.
    let histories = {
        let mut h = histories;
        h[14] &= o.energy;
        h
    };
    Ok(Requested { vehicles, all_vehicles, reductions, histories })
}

/// Per vehicle: is its response asked for (never retired by the coupled step)?
pub fn asked_vehicles(o: &OutputSpec, n_vehicles: usize) -> Result<Vec<bool>> {
    let r = resolve(o, n_vehicles)?;
    let mut asked = vec![o.energy; n_vehicles];
    for &i in &r.vehicles {
        asked[i] = true;
    }
    Ok(asked)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outputs(vehicles: Option<Selection<usize>>, reductions: Option<Selection<String>>) -> OutputSpec {
        OutputSpec { vehicles, reductions, ..OutputSpec::default() }
    }

    #[test]
    fn defaults_ask_for_everything() {
        let r = resolve(&OutputSpec::default(), 3).unwrap();
        assert_eq!((r.vehicles, r.all_vehicles, r.reductions), (vec![0, 1, 2], true, [true; 13]));
        let r = resolve(&outputs(Some(Selection::Word("all".into())), Some(Selection::Word("all".into()))), 2).unwrap();
        assert!(r.all_vehicles && r.reductions == [true; 13]);
    }

    #[test]
    fn lists_are_sorted_and_checked() {
        let r = resolve(&outputs(Some(Selection::List(vec![2, 0])), Some(Selection::List(vec!["daf".into(), "contact_force".into()]))), 4).unwrap();
        assert_eq!(r.vehicles, vec![0, 2]);
        assert!(!r.all_vehicles && r.contact_force() && r.daf() && !r.position(0) && !r.deck_peak());
        assert_eq!(asked_vehicles(&outputs(Some(Selection::List(vec![1])), None), 3).unwrap(), vec![false, true, false]);
        let energy = OutputSpec { energy: true, vehicles: Some(Selection::List(vec![])), ..OutputSpec::default() };
        assert_eq!(asked_vehicles(&energy, 2).unwrap(), vec![true, true]);
    }

    #[test]
    fn histories_by_name() {
        let only = |names: &[&str], energy: bool| OutputSpec {
            histories: Histories::Only(names.iter().map(|s| s.to_string()).collect()),
            energy,
            ..OutputSpec::default()
        };
        let r = resolve(&OutputSpec::default(), 1).unwrap();
        assert!(r.histories[..14].iter().all(|&h| h) && !r.energy_history() && r.any_history());
        let r = resolve(&OutputSpec { histories: false.into(), energy: true, ..OutputSpec::default() }, 1).unwrap();
        assert_eq!(r.histories, [false; 15]);
        let r = resolve(&only(&["displacement", "contact_force", "vehicles.acceleration"], false), 1).unwrap();
        assert!(r.wheel_history(0) && !r.wheel_history(1) && r.position_history(0) && !r.position_history(1));
        assert!(r.vehicle_history(2) && !r.vehicle_history(0) && !r.twist_history() && r.any_history());
        assert!(!resolve(&only(&[], false), 1).unwrap().any_history());
        assert!(resolve(&only(&["energy"], true), 1).unwrap().energy_history());
        let e = resolve(&only(&["displacement", "peak"], false), 1).unwrap_err().to_string();
        assert!(e.contains("outputs.histories[1]") && e.contains("\"peak\"") && e.contains("deflection_under_wheel"), "{e}");
        let e = resolve(&only(&["velocity", "velocity"], false), 1).unwrap_err().to_string();
        assert!(e.contains("outputs.histories[1]") && e.contains("twice"), "{e}");
        let e = resolve(&only(&["energy"], false), 1).unwrap_err().to_string();
        assert!(e.contains("outputs.histories[0]") && e.contains("outputs.energy"), "{e}");
    }

    #[test]
    fn refusals_name_the_field_value_and_rule() {
        let e = resolve(&outputs(Some(Selection::List(vec![0, 5])), None), 2).unwrap_err().to_string();
        assert!(e.contains("outputs.vehicles[1]") && e.contains('5') && e.contains("< 2"), "{e}");
        let e = resolve(&outputs(Some(Selection::List(vec![1, 1])), None), 2).unwrap_err().to_string();
        assert!(e.contains("outputs.vehicles[1]") && e.contains("twice"), "{e}");
        let e = resolve(&outputs(Some(Selection::Word("some".into())), None), 2).unwrap_err().to_string();
        assert!(e.contains("outputs.vehicles") && e.contains("\"some\"") && e.contains("\"all\""), "{e}");
        let e = resolve(&outputs(None, Some(Selection::List(vec!["peak".into()]))), 2).unwrap_err().to_string();
        assert!(e.contains("outputs.reductions[0]") && e.contains("\"peak\"") && e.contains("deck_peak"), "{e}");
    }
}
