//! A user-sampled ground's declared band limit (`smoothing_time` of the `sampled` provider):
//! validated, and the receivers' ripple rule (source spacing at most `2 sigma |v|`,
//! `track/receivers.rs`) is checked against it exactly as against the half-space's own
//! smoothing; undeclared, the rule is not checked and the default spacing is taken.

use vbikit_core::track::greens::GreensFunction;
use vbikit_core::track::greens_spec::GreensSpec;
use vbikit_core::track::half_space::HalfSpace;
use vbikit_core::track::receivers::source_spacing;
use vbikit_core::CoreError;

fn sampled(smoothing_time: Option<f64>) -> GreensSpec {
    GreensSpec::Sampled { distances: vec![0.0, 10.0], dt: 1e-3, step: vec![0.0, 1e-9, 2e-9, 0.0, 0.5e-9, 1e-9], smoothing_time }
}

fn field_of(e: CoreError) -> String {
    match e {
        CoreError::Config { field, .. } => field,
        e => panic!("not a ConfigError: {e}"),
    }
}

#[test]
fn the_declared_band_limit_is_validated() {
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(field_of(sampled(Some(bad)).validate("track.ground").unwrap_err()), "track.ground.smoothing_time", "{bad}");
    }
    assert!(sampled(Some(5e-3)).validate("track.ground").is_ok());
    assert!(sampled(None).validate("track.ground").is_ok());
    // Round trip: an undeclared limit stays absent, a declared one is kept.
    let s = serde_json::to_value(sampled(None)).unwrap();
    assert_eq!(s["type"], "sampled");
    assert!(s.get("smoothing_time").is_none());
    let back: GreensSpec = serde_json::from_value(serde_json::to_value(sampled(Some(5e-3))).unwrap()).unwrap();
    assert_eq!(back, sampled(Some(5e-3)));
}

#[test]
fn the_ripple_rule_is_checked_against_a_declared_band_limit() {
    let (sigma, v) = (5e-3, 11.11);
    let declared = sampled(Some(sigma)).build_named("track.ground").unwrap();
    let half_space = HalfSpace::new(4.5e7, 0.25, 2000.0, sigma);
    assert_eq!(declared.band_limit(), Some(sigma));
    // The same limit and default as the half-space smoothed by the same Gaussian.
    let limit = 2.0 * sigma * v;
    for g in [declared.as_ref(), &half_space as &dyn GreensFunction] {
        assert_eq!(source_spacing(g, None, v, "track.source_spacing", "track.ground").unwrap(), limit);
        assert_eq!(source_spacing(g, Some(limit), v, "track.source_spacing", "track.ground").unwrap(), limit);
        let e = source_spacing(g, Some(1.5 * limit), v, "track.source_spacing", "track.ground").unwrap_err();
        assert_eq!(field_of(e), "track.source_spacing");
    }
    // Undeclared: not checked (the spacing as given), the default 0.25 m without one.
    let undeclared = sampled(None).build_named("track.ground").unwrap();
    assert_eq!(undeclared.band_limit(), None);
    assert_eq!(source_spacing(undeclared.as_ref(), Some(1.5 * limit), v, "track.source_spacing", "track.ground").unwrap(), 1.5 * limit);
    assert_eq!(source_spacing(undeclared.as_ref(), None, v, "track.source_spacing", "track.ground").unwrap(), 0.25);
}
