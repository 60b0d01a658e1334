//! Validation that used to abort or panic (issue 11 items 2-4): allocations estimated and
//! refused naming the field, sizes compared before casts, `validate` = `simulate` without
//! stepping, per-span default output positions and the deck's peak.

use serde_json::json;
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::simulation::SimulationSpec;
use vbikit_core::CoreError;

fn profile(v: serde_json::Value) -> ProfileSpec {
    serde_json::from_value(v).expect("a profile spec")
}

fn config_field(r: vbikit_core::Result<impl std::fmt::Debug>) -> (String, String) {
    match r {
        Err(CoreError::Config { field, rule, .. }) => (field, rule),
        other => panic!("expected a ConfigError, got {other:?}"),
    }
}

#[test]
fn harmonics_beyond_any_memory_are_refused_not_a_capacity_overflow() {
    let p = profile(json!({"type": "iso8608", "class": "C", "length": 100.0, "n_harmonics": 1u64 << 63}));
    let (field, rule) = config_field(Profile::from_spec(&p, "p"));
    assert_eq!(field, "p.n_harmonics");
    assert!(rule.contains("bytes") && rule.contains("memory_limit"), "{rule}");
}

#[test]
fn a_nanometre_spacing_is_refused_naming_spacing() {
    let p = profile(json!({"type": "iso8608", "class": "C", "length": 200.0, "x_start": -50.0, "spacing": 1e-9}));
    let (field, rule) = config_field(Profile::from_spec(&p, "p"));
    assert_eq!(field, "p.spacing");
    assert!(rule.contains("2.0000e11 samples"), "{rule}");
}

#[test]
fn a_contact_patch_of_1e20_m_is_an_input_error_not_an_index_out_of_bounds() {
    let p = profile(json!({"type": "contact_patch", "length": 1e20,
        "profile": {"type": "iso8608", "class": "F", "length": 54.0, "x_start": -21.0}}));
    let (field, rule) = config_field(Profile::from_spec(&p, "p"));
    assert_eq!(field, "p.length");
    assert!(rule.contains("too short"), "{rule}");
}

fn quarter_car_run(duration: f64, dt: f64, memory_limit: Option<f64>) -> SimulationSpec {
    serde_json::from_value(json!({
        "vehicles": [{"vehicle": {"type": "quarter_car_1", "mass": 1e4, "stiffness": 1e4, "damping": 2e3},
                      "speed": {"type": "constant", "value": 10.0}}],
        "time_step": dt, "duration": duration, "memory_limit": memory_limit,
    }))
    .expect("a simulation spec")
}

#[test]
fn the_recording_is_estimated_before_it_is_reserved() {
    // 1.81e8 steps: 1 time + 4 wheel + 3 DOF values a step, 8 bytes each = 11.6 GB.
    let spec = quarter_car_run(181_000.0, 1e-3, Some(4.0 * 1024.0 * 1024.0 * 1024.0));
    let (field, rule) = config_field(vbikit_core::simulate::validate(&spec));
    assert_eq!(field, "duration");
    assert!(rule.contains("recording 181000000 steps") && rule.contains("1.1584e10 bytes"), "{rule}");
    let (field, _) = config_field(vbikit_core::simulate(&spec, &mut |_, _| true));
    assert_eq!(field, "duration");
}

#[test]
fn validate_reports_what_the_run_will_do_and_refuses_what_it_refuses() {
    let s = vbikit_core::simulate::validate(&quarter_car_run(2.0, 1e-3, None)).expect("valid");
    assert_eq!(s.n_steps, 2000);
    assert!((s.duration - 2.0).abs() < 1e-12);
    // 2001 records of 8 f64.
    assert_eq!(s.estimated_bytes, 2001.0 * 8.0 * 8.0);
    let (field, rule) = config_field(vbikit_core::simulate::validate(&quarter_car_run(0.5, 1.0, None)));
    assert_eq!((field.as_str(), rule.as_str()), ("time_step", "must not exceed the duration (0.5 s)"));
    let (field, _) = config_field(vbikit_core::simulate::validate(&quarter_car_run(1.0, 1e-3, Some(-1.0))));
    assert_eq!(field, "memory_limit");
}

#[test]
fn two_spans_are_reported_at_their_middles_with_the_decks_peak() {
    let beam = vbikit_core::structure::BeamSpec::uniform_spans(&[40.0, 40.0], 8, 156e9, 3000.0);
    let spec: SimulationSpec = serde_json::from_value(json!({
        "bridge": {"beam": beam},
        "vehicles": [{"vehicle": {"type": "moving_force", "load": 1e5}, "speed": {"type": "constant", "value": 20.0}}],
        "time_step": 2e-3,
    }))
    .expect("a simulation spec");
    let r = vbikit_core::simulate(&spec, &mut |_, _| true).expect("runs");
    assert_eq!(r.output_positions, vec![20.0, 40.0 + 20.0]);
    assert!(r.daf_displacement.iter().all(|d| d.is_finite() && *d > 0.9));
    // The deck's peak is the largest nodal |w| of the run: at least each position's peak
    // (both positions are nodes of this mesh).
    let n_p = r.output_positions.len();
    let peak_at = |p: usize| r.displacement.iter().skip(p).step_by(n_p).fold(0.0f64, |m, w| m.max(w.abs()));
    assert!(r.deck_peak_displacement.abs() >= peak_at(0).max(peak_at(1)));
    assert!(r.deck_peak_x > 0.0 && r.deck_peak_x < 80.0 && r.deck_peak_time > 0.0);
}

/// A ride study's ISO road claims its harmonics before synthesising them: 10^12 harmonics
/// (2 x 56 TB) are refused naming `road.n_harmonics` and the bytes, not an aborted allocation.
#[test]
fn a_ride_road_with_a_trillion_harmonics_is_refused() {
    let road: vbikit_core::linear::ride_road::RideRoad =
        serde_json::from_value(json!({"type": "iso8608", "class": "C", "n_harmonics": 1_000_000_000_000u64})).unwrap();
    let (field, rule) = config_field(road.iso().map(|r| r.is_some()));
    assert_eq!(field, "road.n_harmonics");
    assert!(rule.contains("bytes"), "{rule}");
}
