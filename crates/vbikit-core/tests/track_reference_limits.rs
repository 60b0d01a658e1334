//! The reference path's limits (`track.method = "reference"`), each refused before computing
//! with a ConfigError naming the field and saying why: the fast path's FFT engine, a
//! nonlinear Hertz contact, a run whose every-step histories do not fit the memory limit. (A streamed
//! run is refused naming `track.method`: `stream.rs`.) And what it honours: `track.engine` left out or `direct`, bit for bit alike.

use serde_json::{json, Value};
use vbikit_core::simulation::SimulationSpec;
use vbikit_core::vehicle::rail::preset;
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::{CoreError, PreparedModel};

fn tram(contact: &str) -> Value {
    let mut v = serde_json::to_value(VehicleSpec::RailWagon(preset("tram_105na").unwrap())).unwrap();
    v["contact"] = json!(contact);
    v
}

fn spec(vehicle: Value, duration: f64, track_extra: Value) -> SimulationSpec {
    let mut track = json!({"rail": {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.3,
                                    "foundation_stiffness": 5e7, "foundation_damping": 1.2e5},
                           "kernel_duration": 0.03, "distance_step": 0.1, "method": "reference"});
    for (k, v) in track_extra.as_object().unwrap() {
        track[k] = v.clone();
    }
    serde_json::from_value(json!({
        "profiles": [{"type": "bump", "start": 1.0, "length": 0.5, "height": 1e-3}],
        "vehicles": [{"vehicle": vehicle, "speed": {"type": "constant", "value": 15.0}, "approach_length": 0.0}],
        "scheme": {"type": "central_difference"}, "time_step": 2e-4, "duration": duration,
        "outputs": {"histories": false},
        "track": track
    }))
    .unwrap()
}

fn refusal(spec: &SimulationSpec) -> (String, String) {
    match PreparedModel::new(spec).err().expect("refused") {
        CoreError::Config { field, rule, .. } => (field, rule),
        e => panic!("not a ConfigError: {e}"),
    }
}

#[test]
fn the_fast_engine_is_refused_direct_or_none_is_the_same_run() {
    let (field, rule) = refusal(&spec(tram("linearised_hertz"), 0.05, json!({"engine": "fast"})));
    assert_eq!(field, "track.engine");
    assert!(rule.contains("directly") && rule.contains("\"direct\""), "{rule}");
    let run = |extra: Value| {
        let mut s = spec(tram("linearised_hertz"), 0.05, extra);
        s.outputs.histories = true.into();
        PreparedModel::new(&s).unwrap().run(None, &mut |_, _| true).unwrap()
    };
    let (a, b) = (run(json!({})), run(json!({"engine": "direct"})));
    assert!(!a.contact_force.is_empty());
    assert!(a.contact_force.iter().zip(&b.contact_force).all(|(x, y)| x.to_bits() == y.to_bits()));
}

#[test]
fn nonlinear_hertz_is_refused_naming_the_contact() {
    let (field, rule) = refusal(&spec(tram("nonlinear_hertz"), 0.05, json!({})));
    assert_eq!(field, "vehicles[0].vehicle.contact");
    assert!(rule.contains("linear in the contact forces") && rule.contains("toeplitz"), "{rule}");
}

#[test]
fn a_run_too_long_for_memory_is_refused_naming_its_duration() {
    // A tram (8 contacts, 17 DOFs): 8 (1 + 32 + 51) = 672 bytes a step of histories
    // (module doc of `track_reference_run.rs`); 2.5e8 steps (5e4 s at 2e-4 s) are 168 GB, above any limit here.
    let (field, rule) = refusal(&spec(tram("linearised_hertz"), 5e4, json!({})));
    assert_eq!(field, "duration", "{rule}");
    assert!(rule.contains("every-step histories"), "{rule}");
}
