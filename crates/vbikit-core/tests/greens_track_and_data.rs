//! The discretely supported FE track against the smeared (continuous two-layer) support for
//! a fine sleeper spacing, its family over the load position within a bay, the sampled
//! user-data provider (validation, interpolation, exact ramp), and the spec (serde, named
//! errors, build).

use vbikit_core::error::CoreError;
use vbikit_core::track::greens::{GreensFunction, SurfacePoint};
use vbikit_core::track::greens_spec::GreensSpec;
use vbikit_core::track::kelvin_rail::WavenumberRail;

const EI: f64 = 6.4e6;
const M: f64 = 60.3;

fn pt(x: f64) -> SurfacePoint {
    SurfacePoint { x, y: 0.0 }
}

fn discrete(d: f64, n_sleepers: usize, elements_per_bay: usize, positions_per_bay: usize) -> GreensSpec {
    // Per-sleeper values of a smeared support k_p = 200 MN/m^2, c_p = 50 kN s/m^2,
    // m_s = 270 kg/m, k_b = 80 MN/m^2, c_b = 60 kN s/m^2.
    GreensSpec::DiscreteTrack {
        bending_stiffness: EI,
        mass_per_length: M,
        pad_stiffness: 200e6 * d,
        pad_damping: 50e3 * d,
        sleeper_spacing: d,
        sleeper_mass: 270.0 * d,
        ballast_stiffness: 80e6 * d,
        ballast_damping: 60e3 * d,
        n_sleepers,
        elements_per_bay,
        positions_per_bay,
    }
}

#[test]
fn discrete_track_smeared_limit() {
    // Sleepers every 0.1 m (lambda d ~ 0.1): the discrete track is the continuous two-layer
    // support with the per-sleeper values smeared over the spacing.
    let d = 0.1;
    let track = discrete(d, 201, 2, 2).build().unwrap();
    assert!(!track.translation_invariant());
    let smeared = WavenumberRail::two_layer(EI, M, 200e6, 50e3, 270.0, 80e6, 60e3);
    let w0 = smeared.static_line(0.0);
    let src = pt(10.03);
    for dx in [0.0, 0.5, 1.5] {
        let s_fe = track.static_response(src, pt(src.x + dx)).unwrap();
        let s_c = smeared.static_line(dx);
        assert!((s_fe - s_c).abs() < 5e-3 * w0, "dx {dx}: static {s_fe} vs smeared {s_c}");
        let (dt, n) = (1e-4, 600);
        let (mut s, mut q, mut sc, mut qc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        track.sample(src, pt(src.x + dx), dt, &mut s, &mut q);
        smeared.sample(pt(0.0), pt(dx), dt, &mut sc, &mut qc);
        assert_eq!((s[0], q[0]), (0.0, 0.0));
        for k in [10, 30, 100, 300, n - 1] {
            let t = k as f64 * dt;
            assert!((s[k] - sc[k]).abs() < 1e-2 * w0, "dx {dx}, k {k}: step {} vs smeared {}", s[k], sc[k]);
            assert!((q[k] - qc[k]).abs() < 1e-2 * w0 * t, "dx {dx}, k {k}: ramp {} vs smeared {}", q[k], qc[k]);
        }
        // The ramp is the time integral of the step (trapezoids of the internal grid: at
        // the output grid to O(dt^2)).
        for k in 1..n - 1 {
            let slope = (q[k + 1] - q[k - 1]) / (2.0 * dt);
            assert!((slope - s[k]).abs() < 2e-2 * w0, "k {k}: {slope} vs {}", s[k]);
        }
    }
}

#[test]
fn discrete_track_on_stiff_pads_is_the_kelvin_rail() {
    // Sleepers every 0.1 m on stiff pads with a light sleeper: the rail rests on the ballast
    // springs alone, smeared k = k_b / d (the continuous Kelvin rail, its mass plus the
    // smeared sleeper mass). Lightly damped (10 %): the model is 80 m long so that what its
    // free ends reflect stays small within the window (with 20 m the difference reached 2 %
    // after 20 ms: the reflections, not the discretisation).
    let d = 0.1;
    let (k, c) = (50e6, 11e3);
    let spec = GreensSpec::DiscreteTrack {
        bending_stiffness: EI,
        mass_per_length: M,
        pad_stiffness: 1e9,
        pad_damping: 0.0,
        sleeper_spacing: d,
        sleeper_mass: 0.01,
        ballast_stiffness: k * d,
        ballast_damping: c * d,
        n_sleepers: 801,
        elements_per_bay: 2,
        positions_per_bay: 2,
    };
    let track = spec.build().unwrap();
    let kelvin = WavenumberRail::kelvin(EI, M + 0.01 / d, k, c);
    let w0 = kelvin.static_line(0.0);
    let src = pt(40.0);
    let (dt, n) = (1e-4, 500);
    for dx in [0.0, 1.0] {
        // Static: Hetenyi to the smearing error (k of a 1 GN/m pad in series: 0.05 %).
        let s_fe = track.static_response(src, pt(src.x + dx)).unwrap();
        assert!((s_fe - kelvin.static_line(dx)).abs() < 5e-3 * w0, "dx {dx}: {s_fe} vs Hetenyi {}", kelvin.static_line(dx));
        let (mut s, mut q, mut sc, mut qc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        track.sample(src, pt(src.x + dx), dt, &mut s, &mut q);
        kelvin.sample(pt(0.0), pt(dx), dt, &mut sc, &mut qc);
        let worst = (1..n).map(|k| (s[k] - sc[k]).abs()).fold(0.0, f64::max) / w0;
        eprintln!("dx {dx}: worst step difference FE - Kelvin {worst:.2e} of w0");
        assert!(worst < 1e-2, "dx {dx}: {worst:e}");
    }
}

#[test]
fn discrete_track_family_over_the_bay() {
    // Sleepers every 0.6 m: the static deflection under the load is larger mid-bay than
    // over a sleeper; the family is periodic in the source position (x mod d), and a
    // source between family positions interpolates them.
    let d = 0.6;
    let track = discrete(d, 41, 4, 4).build().unwrap();
    let at = |x: f64| track.static_response(pt(x), pt(x)).unwrap();
    let (over, mid) = (at(12.0), at(12.3));
    assert!(mid > over * 1.005, "mid-bay {mid} vs over a sleeper {over}");
    assert!((at(12.15) - at(12.75)).abs() < 1e-15 * over);
    let (a, b) = (at(12.0), at(12.15));
    assert!((at(12.06) - (a + 0.4 * (b - a))).abs() < 1e-12 * over);
    // Dynamic samples are periodic too.
    let (dt, n) = (1e-4, 200);
    let (mut s1, mut q1, mut s2, mut q2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    track.sample(pt(12.3), pt(12.8), dt, &mut s1, &mut q1);
    track.sample(pt(12.9), pt(13.4), dt, &mut s2, &mut q2);
    for k in 0..n {
        assert!((s1[k] - s2[k]).abs() < 1e-13 * over && (q1[k] - q2[k]).abs() < 1e-15 * over);
    }
}

#[test]
fn sampled_validation_interpolation_and_exact_ramp() {
    let dt = 1e-3;
    let n_t = 50;
    let distances = vec![0.0, 2.0, 5.0];
    // A known response: a(r) (1 - e^{-t/tau}) sampled, piecewise linear in between.
    let amp = |r: f64| 1e-8 / (1.0 + r);
    let f = |r: f64, t: f64| amp(r) * (1.0 - (-t / 0.01).exp());
    let mut step = Vec::new();
    for &r in &distances {
        for k in 0..n_t {
            step.push(f(r, k as f64 * dt));
        }
    }
    let spec = GreensSpec::Sampled { distances: distances.clone(), dt, step: step.clone(), smoothing_time: None };
    let g = spec.build().unwrap();
    assert!(g.translation_invariant());
    // At the tabulated distance and dt: the samples themselves; ramp = trapezoids.
    let (mut s, mut q) = (vec![0.0; 80], vec![0.0; 80]);
    g.sample(pt(0.0), SurfacePoint { x: 1.2, y: 1.6 }, dt, &mut s, &mut q);
    let mut cum = 0.0;
    for k in 0..80 {
        let kk = k.min(n_t - 1);
        let expect = step[n_t + kk];
        assert!((s[k] - expect).abs() < 1e-22, "k {k}");
        if k > 0 {
            let prev = step[n_t + (k - 1).min(n_t - 1)];
            cum += 0.5 * dt * (prev + expect);
        }
        assert!((q[k] - cum).abs() < 1e-24, "k {k}: {} vs {cum}", q[k]);
    }
    // Between distances (r = 3.5: halfway from 2 to 5) and between samples (dt / 4): linear
    // in distance, linear in time, the ramp the exact integral of the interpolant.
    let n = 4 * (n_t - 1) + 1;
    let (mut s, mut q) = (vec![0.0; n], vec![0.0; n]);
    g.sample(pt(1.0), pt(4.5), dt / 4.0, &mut s, &mut q);
    let row: Vec<f64> = (0..n_t).map(|k| 0.5 * (step[n_t + k] + step[2 * n_t + k])).collect();
    let mut integral = 0.0;
    for i in 0..n {
        let (j, fr) = (i / 4, (i % 4) as f64 / 4.0);
        let lin = if j + 1 < n_t { row[j] + fr * (row[j + 1] - row[j]) } else { row[n_t - 1] };
        assert!((s[i] - lin).abs() < 1e-22, "i {i}");
        if i > 0 {
            // Exact integral of a linear piece over dt/4: the trapezoid.
            let (jp, fp) = ((i - 1) / 4, ((i - 1) % 4) as f64 / 4.0);
            let prev = row[jp] + fp * (row[(jp + 1).min(n_t - 1)] - row[jp]);
            integral += 0.125 * dt * (prev + lin);
        }
        assert!((q[i] - integral).abs() < 1e-24, "i {i}: {} vs {integral}", q[i]);
    }
    assert!((g.static_response(pt(0.0), pt(3.5)).unwrap() - row[n_t - 1]).abs() < 1e-22);
}

fn config_field(e: CoreError) -> String {
    match e {
        CoreError::Config { field, .. } => field,
        other => panic!("expected a ConfigError, got {other:?}"),
    }
}

#[test]
fn sampled_refusals_name_the_field() {
    let ok = || (vec![0.0, 1.0], 1e-3, vec![0.0, 1.0, 2.0, 0.0, 0.5, 1.0]);
    let check = |d: Vec<f64>, dt: f64, s: Vec<f64>, field: &str| {
        let e = GreensSpec::Sampled { distances: d, dt, step: s, smoothing_time: None }.validate("track.greens").unwrap_err();
        assert_eq!(config_field(e), field);
    };
    let (d, dt, s) = ok();
    assert!(GreensSpec::Sampled { distances: d.clone(), dt, step: s.clone(), smoothing_time: None }.validate("g").is_ok());
    check(vec![0.0, 0.0], dt, s.clone(), "track.greens.distances[1]");
    check(vec![-1.0, 1.0], dt, s.clone(), "track.greens.distances[0]");
    check(d.clone(), 0.0, s.clone(), "track.greens.dt");
    check(d.clone(), f64::NAN, s.clone(), "track.greens.dt");
    check(d.clone(), dt, vec![0.0, 1.0, 2.0, 0.0, f64::NAN, 1.0], "track.greens.step[1][1]");
    check(d.clone(), dt, vec![0.0, 1.0, 2.0, 1e-9, 0.5, 1.0], "track.greens.step[1][0]");
    check(d.clone(), dt, vec![0.0, 1.0, 2.0, 0.0, 0.5], "track.greens.step");
    check(vec![], dt, vec![], "track.greens.distances");
}

#[test]
fn spec_serde_refusals_and_build() {
    let json = r#"{"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.3,
        "foundation_stiffness": 5e7, "foundation_damping": 1e4}"#;
    let spec: GreensSpec = serde_json::from_str(json).unwrap();
    assert_eq!(spec.type_name(), "kelvin_rail");
    assert!(spec.build().unwrap().translation_invariant());
    let back: GreensSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
    assert_eq!(back, spec);
    // A misspelt field is refused, not defaulted.
    assert!(serde_json::from_str::<GreensSpec>(&json.replace("foundation_damping", "foundation_dampng")).is_err());
    // Named refusals.
    let bad = GreensSpec::KelvinRail { bending_stiffness: 6.4e6, mass_per_length: 60.3, foundation_stiffness: -1.0, foundation_damping: 0.0 };
    assert_eq!(config_field(bad.validate("track").unwrap_err()), "track.foundation_stiffness");
    let bad = GreensSpec::HalfSpace { shear_modulus: 45e6, poisson_ratio: 0.5, density: 2000.0, smoothing_time: 2e-3 };
    assert_eq!(config_field(bad.build().err().expect("refused")), "greens.poisson_ratio");
    let bad = GreensSpec::HalfSpace { shear_modulus: 45e6, poisson_ratio: 0.25, density: 2000.0, smoothing_time: 0.0 };
    assert_eq!(config_field(bad.validate("soil").unwrap_err()), "soil.smoothing_time");
    let bad = discrete(0.6, 41, 6, 4);
    assert_eq!(config_field(bad.validate("track").unwrap_err()), "track.elements_per_bay");
    // Every variant builds.
    let hs: GreensSpec =
        serde_json::from_str(r#"{"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000, "smoothing_time": 0.002}"#).unwrap();
    assert!(hs.build().is_ok());
    let two: GreensSpec = serde_json::from_str(
        r#"{"type": "two_layer_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.3, "pad_stiffness": 2e8,
        "pad_damping": 5e4, "sleeper_mass": 270, "ballast_stiffness": 8e7, "ballast_damping": 6e4}"#,
    )
    .unwrap();
    assert!(two.build().is_ok());
    let dt: GreensSpec = serde_json::from_str(
        r#"{"type": "discrete_track", "bending_stiffness": 6.4e6, "mass_per_length": 60.3, "pad_stiffness": 1.2e8,
        "pad_damping": 3e4, "sleeper_spacing": 0.6, "sleeper_mass": 162, "ballast_stiffness": 4.8e7, "ballast_damping": 3.6e4}"#,
    )
    .unwrap();
    assert!(!dt.build().unwrap().translation_invariant());
}
