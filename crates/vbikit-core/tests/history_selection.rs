//! Histories only for what was asked (`outputs.histories = [names]`): on the lecture's half
//! car over its 100 m bridge on an ISO 8608 class C road, with the banded and the spectral
//! structure step, every asked-for history equals the full run's bit for bit, every array of
//! the table that is not a history (reductions, DAF, deck peak, contact-loss flags) equals
//! the full run's bit for bit, and the histories not asked for have no rows, their columns
//! kept (shape `0 x n`). The reference is the same run with `histories = true`, which is the
//! recorder every other test checks against closed forms and the dense solve.

use vbikit_core::observe::{NamedArray, Values};
use vbikit_core::simulation::{BridgeSpec, Histories, OutputSpec, Selection, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::StructureStep;
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::{simulate, CoreError};

mod support;

fn case(step: StructureStep, outputs: OutputSpec) -> SimulationSpec {
    let bridge = BridgeSpec { structure_step: step, ..support::lecture_bridge(20) };
    let car = VehicleRunSpec::at_speed(lecture_half_car(), 20.0);
    SimulationSpec { profiles: vec![support::iso_class_c_over(-10.0, 130.0, 11, 0)], outputs, ..SimulationSpec::new(Some(bridge), vec![car], 1e-3) }
}

fn only(names: &[&str]) -> Histories {
    Histories::Only(names.iter().map(|s| s.to_string()).collect())
}

fn table(spec: &SimulationSpec) -> Vec<NamedArray> {
    simulate(spec, &mut |_, _| true).unwrap().into_table()
}

fn bits(a: &NamedArray) -> Vec<u64> {
    match &a.values {
        Values::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
        Values::Bool(v) => v.iter().map(|&x| x as u64).collect(),
        Values::Index(v) => v.iter().map(|&x| x as u64).collect(),
        Values::Text(v) => v.iter().map(|s| s.len() as u64).collect(),
    }
}

/// The history name an array of the table stands for (`vehicles[0].velocity` ->
/// `vehicles.velocity`), `None` for an array that is not a per-step history.
fn history_name(a: &NamedArray) -> Option<String> {
    if a.dims.first() != Some(&"time") || a.name == "time" {
        return None;
    }
    Some(match a.name.split_once("].") {
        Some((_, q)) => format!("vehicles.{q}"),
        None => a.name.clone(),
    })
}

/// `asked`'s histories equal `full`'s, every non-history array equals `full`'s, and the
/// histories not asked for have no rows but `full`'s columns.
fn check(full: &[NamedArray], asked: &[NamedArray], names: &[&str], reductions_asked: bool) {
    let full_time = full.iter().find(|a| a.name == "time").unwrap();
    for a in full {
        let b = asked.iter().find(|b| b.name == a.name);
        let reduction = a.name.contains(".max") || a.name.contains(".min") || a.name.contains(".peak") || a.name.contains(".rms");
        if reduction && !a.name.starts_with("deck_peak") && !reductions_asked {
            assert!(b.is_none(), "reduction {} not asked for", a.name);
            continue;
        }
        let b = b.unwrap_or_else(|| panic!("{} missing", a.name));
        match history_name(a) {
            // No columns (the twist of a beam without torsion): n_t x 0 either way.
            Some(h) if !names.contains(&h.as_str()) && a.shape[1..].iter().product::<usize>() > 0 => {
                assert_eq!(b.shape[0], 0, "{}: not asked for, no rows", a.name);
                assert_eq!(b.shape[1..], a.shape[1..], "{}: columns kept", a.name);
                assert!(b.values.is_empty(), "{}", a.name);
            }
            _ => {
                let nan_unless_asked = a.name == "daf_displacement" || a.name == "daf_bending_moment" || a.name.starts_with("deck_peak");
                if nan_unless_asked && !reductions_asked {
                    continue; // NaN when not asked (the reductions' own rule)
                }
                assert_eq!(a.shape, b.shape, "{}", a.name);
                assert_eq!(bits(a), bits(b), "{} bit for bit", a.name);
            }
        }
    }
    assert!(full_time.shape[0] > 1000, "a whole crossing");
}

#[test]
fn asked_for_histories_equal_the_full_runs_and_the_others_are_empty() {
    for step in [StructureStep::Banded, StructureStep::Spectral] {
        let full = table(&case(step, OutputSpec::default()));
        for names in [
            &["displacement", "contact_force"][..],
            &["vehicles.acceleration", "static_bending_moment", "wheel_position", "velocity"][..],
            &["road_input", "deflection_under_wheel", "bending_moment", "acceleration", "static_displacement", "vehicles.displacement", "vehicles.velocity"][..],
        ] {
            let asked = table(&case(step, OutputSpec { histories: only(names), ..OutputSpec::default() }));
            check(&full, &asked, names, true);
        }
        // The main job of the numpy comparison: the two histories it computes, no reductions.
        let names = ["displacement", "contact_force"];
        let lean = OutputSpec { histories: only(&names), reductions: Some(Selection::List(vec![])), ..OutputSpec::default() };
        check(&full, &table(&case(step, lean)), &names, false);
    }
}

#[test]
fn the_energy_history_alone_equals_the_full_runs() {
    let energy = |histories: Histories| OutputSpec { energy: true, histories, ..OutputSpec::default() };
    let full = table(&case(StructureStep::Banded, energy(true.into())));
    let asked = table(&case(StructureStep::Banded, energy(only(&["energy"]))));
    check(&full, &asked, &["energy"], true);
    // An empty list is `false`: no time axis, the reductions as with every history.
    let none = table(&case(StructureStep::Spectral, OutputSpec { histories: only(&[]), ..OutputSpec::default() }));
    let off = table(&case(StructureStep::Spectral, OutputSpec { histories: false.into(), ..OutputSpec::default() }));
    assert_eq!(none.iter().map(bits).collect::<Vec<_>>(), off.iter().map(bits).collect::<Vec<_>>());
    assert_eq!(none.iter().find(|a| a.name == "time").unwrap().shape, vec![0]);
}

#[test]
fn a_bad_history_name_is_refused_naming_the_field() {
    for (names, energy, rule) in
        [(&["displacement", "moment"][..], false, "must be one of"), (&["energy"][..], false, "outputs.energy"), (&["twist", "twist"][..], false, "twice")]
    {
        let spec = case(StructureStep::Banded, OutputSpec { histories: only(names), energy, ..OutputSpec::default() });
        match simulate(&spec, &mut |_, _| true) {
            Err(e @ CoreError::Config { .. }) => {
                let m = e.to_string();
                assert!(m.contains("outputs.histories[") && m.contains(rule), "{m}");
            }
            other => panic!("expected a ConfigError, got {other:?}"),
        }
    }
    // JSON: true, false and a list all read; the default writes `true` as before.
    for (text, expect) in [("true", Histories::All(true)), ("false", Histories::All(false)), ("[\"displacement\"]", only(&["displacement"]))] {
        let o: OutputSpec = serde_json::from_str(&format!("{{\"histories\": {text}}}")).unwrap();
        assert_eq!(o.histories, expect);
    }
    assert!(serde_json::to_string(&OutputSpec::default()).unwrap().contains("\"histories\":true"));
}
