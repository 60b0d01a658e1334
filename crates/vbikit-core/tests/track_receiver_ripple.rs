//! The receivers' source-point spacing rule (`track/receivers.rs`): a spacing above
//! `2 sigma |v|` (sigma the half-space's Gaussian band limit) is refused before computing,
//! naming the field, the value and the limit; at the limit the ripple at `v / spacing` in
//! the receiver velocity is attenuated to the documented `exp(-pi^2/2)` = 0.72 % of its
//! amplitude without the band limit.

use serde_json::json;
use vbikit_core::simulation::{SimulationResult, SimulationSpec};
use vbikit_core::track::greens::{GreensFunction, SurfacePoint};
use vbikit_core::track::half_space::HalfSpace;
use vbikit_core::track::spec::TrackProviders;
use vbikit_core::{CoreError, PreparedModel};

/// The half-space without its declared band limit: the spacing rule is not checked, so the
/// ripple of a spacing far above the limit can be measured.
struct Unchecked(HalfSpace);

impl GreensFunction for Unchecked {
    fn sample(&self, source: SurfacePoint, receiver: SurfacePoint, dt: f64, step: &mut [f64], ramp: &mut [f64]) {
        self.0.sample(source, receiver, dt, step, ramp)
    }
    fn static_response(&self, source: SurfacePoint, receiver: SurfacePoint) -> Option<f64> {
        self.0.static_response(source, receiver)
    }
    fn translation_invariant(&self) -> bool {
        true
    }
}

const V: f64 = 20.0;

/// A 100 kN force at `V` on a Kelvin rail over a half-space (c_s = 150 m/s) smoothed by
/// `sigma`, one receiver 8 m beside the track at x = 10 m, the sources `spacing` apart.
fn spec(sigma: f64, spacing: f64) -> SimulationSpec {
    serde_json::from_value(json!({
        "vehicles": [{"vehicle": {"type": "moving_force", "load": 1e5}, "speed": {"type": "constant", "value": V}, "approach_length": 0.0}],
        "scheme": {"type": "central_difference"},
        "time_step": 2.5e-4, "duration": 1.0,
        "track": {
            "rail": {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0, "foundation_stiffness": 1e8, "foundation_damping": 1e5},
            "kernel_duration": 0.05, "distance_step": 0.1,
            "ground": {"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0, "smoothing_time": sigma},
            "receivers": [{"x": 10.0, "y": 8.0}],
            "source_spacing": spacing, "ground_duration": 0.3
        }
    }))
    .unwrap()
}

fn run(s: &SimulationSpec) -> Result<SimulationResult, CoreError> {
    vbikit_core::simulate(s, &mut |_, _| true)
}

#[test]
fn a_source_spacing_above_the_band_limit_rule_is_refused() {
    let sigma = 5e-3;
    let limit = 2.0 * sigma * V;
    let e = run(&spec(sigma, 1.5 * limit)).unwrap_err();
    let CoreError::Config { field, value, rule } = e else { panic!("a configuration error: {e:?}") };
    assert_eq!(field, "track.source_spacing");
    assert_eq!(value, format!("{}", 1.5 * limit));
    assert!(rule.contains("at most 2 sigma |v| = 2.0000e-1 m"), "{rule}");
    assert!(rule.contains("ripple"), "{rule}");
    // At the limit it is accepted.
    assert!(run(&spec(sigma, limit)).is_ok());
}

/// A track that gives no spacing takes the rule's limit (here 2 sigma |v| = 0.2 m, below the
/// 0.25 m cap): never refused, and the same run as the limit given explicitly, bit for bit.
#[test]
fn without_a_spacing_the_run_takes_the_rule_limit() {
    let sigma = 5e-3;
    let mut default = spec(sigma, 0.0);
    default.track.as_mut().unwrap().source_spacing = None;
    let a = run(&default).expect("a default spacing is never refused");
    let b = run(&spec(sigma, 2.0 * sigma * V)).unwrap();
    let (ta, tb) = (a.into_table(), b.into_table());
    assert_eq!(ta.len(), tb.len());
    for (x, y) in ta.iter().zip(&tb) {
        assert_eq!(x.name, y.name);
        assert!(x.as_f64().iter().zip(y.as_f64()).all(|(p, q)| p.to_bits() == q.to_bits()), "{} differs", x.name);
    }
    // Faster, the limit passes the cap: at 30 m/s 2 sigma |v| = 0.3 m, the run takes 0.25 m.
    let fast = |mut s: SimulationSpec| {
        s.vehicles[0].speed = serde_json::from_value(json!({"type": "constant", "value": 30.0})).unwrap();
        s
    };
    let mut capped = fast(spec(sigma, 0.0));
    capped.track.as_mut().unwrap().source_spacing = None;
    let c = run(&capped).unwrap().into_table();
    let d = run(&fast(spec(sigma, 0.25))).unwrap().into_table();
    assert_eq!(c.len(), d.len());
    for (x, y) in c.iter().zip(&d) {
        assert!(x.as_f64().iter().zip(y.as_f64()).all(|(p, q)| p.to_bits() == q.to_bits()), "{} differs", x.name);
    }
}

/// Largest amplitude of the discrete Fourier transform of `v` (sampled at `dt`) over the
/// band `[f_lo, f_hi]` [Hz], on a 0.25 Hz grid.
fn band_peak(v: &[f64], dt: f64, f_lo: f64, f_hi: f64) -> f64 {
    let mut peak = 0.0f64;
    let mut f = f_lo;
    while f <= f_hi {
        let w = 2.0 * std::f64::consts::PI * f * dt;
        let (mut re, mut im) = (0.0, 0.0);
        for (n, x) in v.iter().enumerate() {
            re += x * (w * n as f64).cos();
            im -= x * (w * n as f64).sin();
        }
        peak = peak.max((re * re + im * im).sqrt() * dt);
        f += 0.25;
    }
    peak
}

#[test]
fn at_the_limit_the_ripple_is_below_the_documented_level() {
    // The spacing at the limit for sigma = 5 ms (0.2 m: the ripple at v / spacing = 100 Hz).
    // The velocity of the quasi-static field passing 8 m away (a pulse ~0.4 s wide) has no
    // content near 100 Hz, so the band 50..150 Hz holds the ripple alone. Its amplitude
    // without the band limit is that of the same spacing with sigma = 0.25 ms (attenuation
    // exp(-(2 pi 0.25e-3 100)^2 / 2) = 0.988 at 100 Hz).
    let (sigma, sigma_0) = (5e-3, 2.5e-4);
    let spacing = 2.0 * sigma * V;
    let f0 = V / spacing;
    let band = |s: f64| {
        let sp = spec(s, spacing);
        let t = sp.track.as_ref().unwrap();
        let rail = t.rail.build_named("track.rail").unwrap();
        let ground = Box::new(Unchecked(HalfSpace::new(4.5e7, 0.25, 2000.0, s)));
        let model = PreparedModel::with_track_providers(&sp, TrackProviders { rail, ground: Some(ground) }).unwrap();
        let r = model.run(None, &mut |_, _| true).unwrap();
        let dt = r.receiver_time[1] - r.receiver_time[0];
        let peak = r.receiver_velocity.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        (band_peak(&r.receiver_velocity, dt, 0.5 * f0, 1.5 * f0), peak)
    };
    let (ripple, peak) = band(sigma);
    let (ripple_0, peak_0) = band(sigma_0);
    let documented = (-std::f64::consts::PI.powi(2) / 2.0).exp();
    let expected = documented / (-(2.0 * std::f64::consts::PI * sigma_0 * f0).powi(2) / 2.0).exp();
    let ratio = ripple / ripple_0;
    println!(
        "ripple near {f0} Hz: {ripple:.3e} (sigma {sigma} s) vs {ripple_0:.3e} (sigma {sigma_0} s): ratio {ratio:.3e}, \
         Gaussian at 100 Hz {expected:.3e}; velocity peaks {peak:.3e} / {peak_0:.3e} m/s"
    );
    assert!(ripple_0 > 0.0 && peak > 0.0);
    assert!(ratio <= documented, "at the limit the ripple is {ratio:.3e} of its unfiltered amplitude, documented <= {documented:.3e}");
}
