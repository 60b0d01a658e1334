//! The part checks a configuration object runs when it is made (`Profile::check`,
//! `Speed::validate`, `TrackSpec::validate_own`) are the rules of building the part, reached
//! without synthesising: for every bad profile they refuse what `Profile::from_spec` refuses,
//! naming the same field with the same rule, and a vehicle that never moves is refused by the
//! run (no longer only by the Python front).

use serde_json::json;
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::simulation::{SimulationSpec, Speed};
use vbikit_core::track::spec::TrackSpec;
use vbikit_core::CoreError;

fn profile(v: serde_json::Value) -> ProfileSpec {
    serde_json::from_value(v).expect("a profile spec")
}

fn config_error(r: vbikit_core::Result<impl std::fmt::Debug>) -> (String, String) {
    match r {
        Err(CoreError::Config { field, rule, .. }) => (field, rule),
        other => panic!("expected a ConfigError, got {other:?}"),
    }
}

const ISO: &str = r#"{"type": "iso8608", "class": "C", "length": 100.0, "spacing": 0.1}"#;

fn iso(extra: serde_json::Value) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(ISO).unwrap();
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    v
}

/// (a bad profile, the field both paths must name).
fn bad_profiles() -> Vec<(serde_json::Value, &'static str)> {
    let right = |c: serde_json::Value| json!({"side": "right", "coherence": c});
    vec![
        (json!({"type": "sampled", "elevation": [0.0]}), "p.x"),
        (json!({"type": "sampled", "elevation": [0.0], "spacing": 0.2}), "p.elevation"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "x": [0.0, 1.0], "spacing": 0.2}), "p.spacing"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "x": [1.0, 1.0]}), "p.x[1]"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "spacing": 0.0}), "p.spacing"),
        (json!({"type": "ramp", "start": 0.0, "length": 0.0, "height": 0.01}), "p.length"),
        (json!({"type": "bump", "start": 0.0, "length": -1.0, "height": 0.01}), "p.length"),
        (json!({"type": "sum", "parts": []}), "p.parts"),
        (json!({"type": "sum", "parts": [{"type": "smooth"}, {"type": "ramp", "start": 0.0, "length": -1.0, "height": 0.0}]}), "p.parts[1].length"),
        (iso(json!({"gd_n0": -1e-6})), "p.gd_n0"),
        (iso(json!({"class": "Z"})), "p.class"),
        (iso(json!({"n_min": 2.0, "n_max": 1.0})), "p.n_min"),
        (iso(json!({"spacing": 0.2})), "p.spacing"),
        (iso(json!({"method": "fft", "spacing": null})), "p.spacing"),
        (iso(json!({"method": "harmonic_exact"})), "p.spacing"),
        (iso(json!({"n_harmonics": 0, "spacing": null})), "p.n_harmonics"),
        (iso(json!({"track": right(json!({"type": "constant", "value": 1.2}))})), "p.track.coherence.value"),
        (iso(json!({"track": right(json!({"type": "exponential", "n_c": 0.0}))})), "p.track.coherence.n_c"),
        (iso(json!({"track": {"side": "left", "coherence": {"type": "constant", "value": 0.5}}})), "p.track.coherence"),
        (json!({"type": "rail_irregularity", "spectrum": "fra", "class": 7, "length": 100.0}), "p.class"),
        (json!({"type": "rail_irregularity", "spectrum": "german_low", "class": 1, "length": 100.0}), "p.class"),
        (json!({"type": "deck_roughness", "s_omega0": -1.0, "length": 100.0}), "p.s_omega0"),
        (json!({"type": "deck_roughness", "s_omega0": 1e-6, "omega0": 0.0, "length": 20.0}), "p.omega0"),
        (json!({"type": "filtered_white_noise", "g0": 6e-6, "speed": 5.0, "f0": 0.06, "dt": 1.0, "duration": 2.0}), "p.dt"),
        (json!({"type": "wheel", "radius": 0.0}), "p.radius"),
        (json!({"type": "wheel", "radius": 0.45, "orders": [1, 0], "amplitudes": [1e-4, 1e-4]}), "p.orders[1]"),
        (json!({"type": "wheel", "radius": 0.45, "orders": [1], "amplitudes": []}), "p.amplitudes"),
        (json!({"type": "wheel", "radius": 0.45, "flats": [{"length": 3.0}]}), "p.flats[0].length"),
        (json!({"type": "wheel", "radius": 0.45, "profile": {"type": "bump", "start": 0.0, "length": 0.0, "height": 0.0}}), "p.profile.length"),
        (json!({"type": "contact_patch", "profile": serde_json::from_str::<serde_json::Value>(ISO).unwrap(), "length": -0.1}), "p.length"),
        (json!({"type": "contact_patch", "profile": serde_json::from_str::<serde_json::Value>(ISO).unwrap(), "length": 0.1, "spacing": 0.05}), "p.spacing"),
        (json!({"type": "dipped_joint", "position": 1.0, "depth": -1e-3, "length": 1.0}), "p.depth"),
    ]
}

#[test]
fn the_check_refuses_what_building_refuses_with_the_same_field_and_rule() {
    for (spec, field) in bad_profiles() {
        let p = profile(spec.clone());
        let checked = config_error(vbikit_core::validate::rules_only(|| Profile::check(&p, "p")));
        let built = config_error(Profile::from_spec(&p, "p"));
        assert_eq!(checked, built, "{spec}");
        assert_eq!(checked.0, field, "{spec}: {}", checked.1);
    }
}

#[test]
fn the_check_synthesises_nothing_and_leaves_memory_to_the_run() {
    // 2e11 samples: refused by building (the default limit), accepted as a part on its own
    // (the run's memory_limit decides), in no time.
    let p = profile(json!({"type": "iso8608", "class": "C", "length": 200.0, "x_start": -50.0, "spacing": 1e-9}));
    assert!(vbikit_core::validate::rules_only(|| Profile::check(&p, "p")).is_ok());
    assert_eq!(config_error(Profile::from_spec(&p, "p")).0, "p.spacing");
    // Outside `rules_only` the check claims what building would.
    assert_eq!(config_error(Profile::check(&p, "p")).0, "p.spacing");
    // Rules between a part and the extent of what it wraps are the build's: a patch longer
    // than its profile passes the check and is refused when built.
    let patch = profile(json!({"type": "contact_patch", "length": 1e20,
        "profile": {"type": "iso8608", "class": "F", "length": 54.0, "x_start": -21.0}}));
    assert!(Profile::check(&patch, "p").is_ok());
    let (field, rule) = config_error(Profile::from_spec(&patch, "p"));
    assert!(field == "p.length" && rule.contains("too short"), "{field}: {rule}");
}

fn run(speed: serde_json::Value, duration: Option<f64>) -> SimulationSpec {
    serde_json::from_value(json!({
        "vehicles": [{"vehicle": {"type": "quarter_car_1", "mass": 1e4, "stiffness": 1e4, "damping": 2e3}, "speed": speed}],
        "time_step": 1e-3, "duration": duration,
    }))
    .expect("a simulation spec")
}

#[test]
fn a_vehicle_that_never_moves_is_refused_even_with_a_duration() {
    let (field, rule) = config_error(vbikit_core::simulate::validate(&run(json!({"type": "constant", "value": 0.0}), Some(1.0))));
    assert_eq!((field.as_str(), rule.as_str()), ("vehicles[0].speed.value", "must be finite and > 0"));
    let (field, rule) = config_error(vbikit_core::simulate::validate(&run(json!({"type": "history", "time": [0.0, 1.0], "speed": [0.0, 0.0]}), Some(1.0))));
    assert_eq!(field, "vehicles[0].speed.speed");
    assert!(rule.contains("never moves"), "{rule}");
    // A history that starts from rest and moves is a run.
    assert!(vbikit_core::simulate::validate(&run(json!({"type": "history", "time": [0.0, 1.0], "speed": [0.0, 5.0]}), Some(1.0))).is_ok());
    // The speed checked on its own names the same rules.
    assert_eq!(config_error(Speed::Constant { value: -1.0 }.validate("speed")).0, "speed.value");
    assert_eq!(config_error(Speed::History { time: vec![0.0, 0.0], speed: vec![1.0, 1.0] }.validate("speed")).0, "speed.time[1]");
}

#[test]
fn a_tracks_own_rules_are_checked_apart_from_its_providers() {
    let track = |extra: serde_json::Value| -> TrackSpec {
        let mut v = json!({"rail": {"type": "sampled", "distances": [0.0, 1.0], "dt": 1e-3, "step": [1.0, 1.0, 1.0, 1.0]}});
        for (k, x) in extra.as_object().unwrap() {
            v[k] = x.clone();
        }
        serde_json::from_value(v).expect("a track spec")
    };
    // A non-causal sampled rail: the run's rule (validate), not the track's own.
    let t = track(json!({}));
    assert!(t.validate_own("track").is_ok());
    assert_eq!(config_error(t.validate("track")).0, "track.rail.step[0][0]");
    let t = track(json!({"receivers": [{"x": 0.0, "y": 8.0}]}));
    assert_eq!(config_error(t.validate_own("track")).0, "track.receivers");
    assert_eq!(config_error(track(json!({"kernel_duration": 0.0})).validate_own("track")).0, "track.kernel_duration");
    assert_eq!(config_error(track(json!({"receiver_every": 0})).validate_own("track")).0, "track.receiver_every");
}
