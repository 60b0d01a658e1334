//! The reference path of a track run (`track.method = "reference"`: the original recurrence
//! as written, central differences with the W matrices, the direct history sum over the
//! actual moving distances) against the Toeplitz fast path, and what only it can run:
//! speed histories and entry times on a track.
//!
//! - Same numbers: with the same vehicle integrator (central differences, which the fast path
//!   runs as Newmark gamma = 1/2, beta = 0) the two paths give the same contact forces and
//!   receiver responses to 1e-10 of the static wheel load (a tram on a Kelvin rail; with a
//!   half-space and receivers; a quarter car on a discretely supported track, whose provider
//!   is periodic in the load position). Against the fast path with average-acceleration
//!   Newmark the difference falls at second order as dt halves.
//! - A speed history that is constant gives the constant-speed run; a wagon entering at
//!   t0 > 0 gives the t0 = 0 run shifted by t0; two cars at different speeds, one entering
//!   later, each run as if alone when the track does not couple them.
//! - A load accelerating on a Kelvin rail follows the steady moving-load deflection at its
//!   instantaneous speed (the moving-frame quadrature of `tests/track_kelvin.rs`, near the
//!   undamped closed form at low speed), and starts from the Hetenyi static value.

mod track_providers;

use serde_json::{json, Value};
use track_providers::SeparableOscillator;
use vbikit_core::simulation::{SimulationResult, SimulationSpec};
use vbikit_core::track::spec::TrackProviders;
use vbikit_core::vehicle::rail::preset;
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::{CoreError, PreparedModel};

const EI: f64 = 6.4e6;
const M: f64 = 60.3;
const K: f64 = 5e7;
/// Track damping [N s/m^2]: decay rate c / 2m = 1000 1/s, the kernel settles in ~10 ms.
const C: f64 = 1.2e5;

fn kelvin_rail() -> Value {
    json!({"type": "kelvin_rail", "bending_stiffness": EI, "mass_per_length": M, "foundation_stiffness": K, "foundation_damping": C})
}

fn tram() -> Value {
    serde_json::to_value(VehicleSpec::RailWagon(preset("tram_105na").unwrap())).unwrap()
}

fn bump() -> Value {
    json!({"type": "bump", "start": 1.0, "length": 0.5, "height": 1e-3})
}

fn run(spec: Value) -> Result<SimulationResult, CoreError> {
    let spec: SimulationSpec = serde_json::from_value(spec).expect("spec parses");
    PreparedModel::new(&spec)?.run(None, &mut |_, _| true)
}

/// A track run of one vehicle; `method` is `toeplitz` or `reference`, `scheme` a scheme spec.
#[allow(clippy::too_many_arguments)]
fn spec(vehicle: Value, speed: Value, entry_time: f64, scheme: Value, dt: f64, duration: f64, method: &str, engine: &str) -> Value {
    json!({
        "profiles": [bump()],
        "vehicles": [{"vehicle": vehicle, "speed": speed, "entry_time": entry_time, "approach_length": 0.0}],
        "scheme": scheme,
        "time_step": dt, "duration": duration,
        "track": {"rail": kelvin_rail(), "kernel_duration": 0.03, "distance_step": 0.1, "method": method, "engine": engine}
    })
}

fn central() -> Value {
    json!({"type": "central_difference"})
}

fn constant(v: f64) -> Value {
    json!({"type": "constant", "value": v})
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn dynamic_amplitude(r: &SimulationResult) -> f64 {
    let n_w = r.static_wheel_load.len();
    r.contact_force.iter().enumerate().map(|(i, p)| (p - r.static_wheel_load[i % n_w]).abs()).fold(0.0, f64::max)
}

#[test]
fn tram_on_a_kelvin_rail_same_numbers_as_the_fast_path() {
    let (dt, duration) = (2e-4, 0.8);
    let reference = run(spec(tram(), constant(15.0), 0.0, central(), dt, duration, "reference", "direct")).unwrap();
    let w = reference.static_wheel_load[0];
    let amp = dynamic_amplitude(&reference);
    assert!(amp > 1e-2 * w, "the bump excites the tram: {amp:e} N");
    for engine in ["direct", "fast"] {
        let fast = run(spec(tram(), constant(15.0), 0.0, central(), dt, duration, "toeplitz", engine)).unwrap();
        let err = max_diff(&fast.contact_force, &reference.contact_force);
        let err_w = max_diff(&fast.deflection_under_wheel, &reference.deflection_under_wheel);
        let err_z = max_diff(&fast.vehicles[0].displacement, &reference.vehicles[0].displacement);
        println!(
            "toeplitz ({engine}) - reference: contact force {err:.3e} N ({:.1e} W; dynamic amplitude {amp:.3e} N), deflection {err_w:.2e} m, DOFs {err_z:.2e}",
            err / w
        );
        assert!(err <= 1e-10 * w, "{engine}: contact forces differ by {err:e} N");
        assert!(err_w <= 1e-12, "{engine}: deflection differs by {err_w:e} m");
    }
}

#[test]
fn tram_on_a_half_space_same_receivers_as_the_fast_path() {
    let (dt, duration) = (2e-4, 0.6);
    let with_ground = |method: &str| {
        let engine = if method == "reference" { "direct" } else { "fast" };
        let mut s = spec(tram(), constant(11.1), 0.0, central(), dt, duration, method, engine);
        s["track"]["ground"] = json!({"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0, "smoothing_time": 0.004});
        s["track"]["receivers"] = json!([{"x": 2.0, "y": 8.0, "name": "near"}, {"x": 2.0, "y": -24.0, "name": "far"}]);
        s["track"]["receiver_every"] = json!(5);
        s["track"]["ground_duration"] = json!(0.4);
        run(s).unwrap()
    };
    let (a, b) = (with_ground("toeplitz"), with_ground("reference"));
    let w = a.static_wheel_load[0];
    let err = max_diff(&a.contact_force, &b.contact_force);
    let peak = a.receiver_displacement.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    let err_r = max_diff(&a.receiver_displacement, &b.receiver_displacement);
    let err_v = max_diff(&a.receiver_velocity, &b.receiver_velocity);
    println!("contact force {err:.2e} N ({:.1e} W); receivers: displacement {err_r:.2e} m of peak {peak:.3e} m, velocity {err_v:.2e} m/s", err / w);
    assert!(peak > 0.0 && a.receiver_names == b.receiver_names && a.receiver_time == b.receiver_time);
    assert!(err <= 1e-10 * w, "contact forces differ by {err:e} N");
    assert!(err_r <= 1e-10 * peak, "receiver displacements differ by {err_r:e} m");
}

/// The discretely supported track of `tests/two_method_track.rs` (a provider periodic in the
/// load position: 4 positions per 0.6 m bay), under a quarter car.
#[test]
fn discretely_supported_track_same_numbers_as_the_fast_path() {
    let rail = json!({"type": "discrete_track", "bending_stiffness": 6.4e6, "mass_per_length": 60.3, "pad_stiffness": 1.2e8, "pad_damping": 5e4,
        "sleeper_spacing": 0.6, "sleeper_mass": 150.0, "ballast_stiffness": 5e7, "ballast_damping": 8e4, "n_sleepers": 60,
        "elements_per_bay": 4, "positions_per_bay": 4});
    let car = json!({"type": "quarter_car_2", "sprung_mass": 4000.0, "unsprung_mass": 800.0, "suspension_stiffness": 4e6,
        "suspension_damping": 8e4, "tyre_stiffness": 1.4e9});
    let go = |method: &str| {
        let s = json!({
            "profiles": [{"type": "bump", "start": 2.0, "length": 0.5, "height": -5e-4}],
            "vehicles": [{"vehicle": car, "speed": constant(20.0), "approach_length": 0.0}],
            "scheme": central(), "time_step": 1e-4, "duration": 0.2,
            "track": {"rail": rail, "kernel_duration": 0.2, "distance_step": 0.025, "method": method, "engine": "direct"}
        });
        run(s).unwrap()
    };
    let (a, b) = (go("toeplitz"), go("reference"));
    let w = a.static_wheel_load[0];
    let err = max_diff(&a.contact_force, &b.contact_force);
    println!("periodic track: toeplitz - reference {err:.2e} N ({:.1e} W), dynamic amplitude {:.3e} N", err / w, dynamic_amplitude(&a));
    assert!(dynamic_amplitude(&a) > 1e-3 * w);
    assert!(err <= 1e-10 * w, "contact forces differ by {err:e} N");
}

/// Fast path with average-acceleration Newmark against the reference (central differences):
/// both integrators are second order, so their difference falls by ~4 per halving of dt.
#[test]
fn against_newmark_the_difference_converges_at_second_order() {
    let newmark = json!({"type": "newmark", "gamma": 0.5, "beta": 0.25});
    let mut diffs = vec![];
    for dt in [2e-4, 1e-4, 5e-5] {
        let a = run(spec(tram(), constant(15.0), 0.0, newmark.clone(), dt, 0.6, "toeplitz", "fast")).unwrap();
        let b = run(spec(tram(), constant(15.0), 0.0, central(), dt, 0.6, "reference", "direct")).unwrap();
        let d = max_diff(&a.contact_force, &b.contact_force);
        println!("dt = {dt:e}: max |P_newmark - P_reference| = {d:.4e} N (dynamic amplitude {:.3e} N)", dynamic_amplitude(&b));
        diffs.push(d);
    }
    let (r1, r2) = (diffs[0] / diffs[1], diffs[1] / diffs[2]);
    println!("ratios {r1:.3} {r2:.3}");
    assert!(r1 > 3.5 && r2 > 3.5 && r1 < 4.5 && r2 < 4.5, "second order: ratios {r1}, {r2}");
}

#[test]
fn a_constant_speed_history_is_the_constant_speed_run() {
    let history = json!({"type": "history", "time": [0.0, 0.3, 1.0], "speed": [15.0, 15.0, 15.0]});
    let a = run(spec(tram(), constant(15.0), 0.0, central(), 2e-4, 0.6, "reference", "direct")).unwrap();
    let b = run(spec(tram(), history.clone(), 0.0, central(), 2e-4, 0.6, "reference", "direct")).unwrap();
    let w = a.static_wheel_load[0];
    let err = max_diff(&a.contact_force, &b.contact_force);
    println!("constant history vs constant speed: {err:.2e} N");
    assert!(err <= 1e-10 * w, "{err:e} N");
    // The fast path refuses a speed history, naming the option that runs it.
    match run(spec(tram(), history, 0.0, central(), 2e-4, 0.6, "toeplitz", "fast")).unwrap_err() {
        CoreError::Config { field, rule, .. } => {
            assert_eq!(field, "vehicles[0].speed");
            assert!(rule.contains("track.method = \"reference\""), "{rule}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn a_wagon_entering_later_is_the_same_run_shifted() {
    let (dt, t0): (f64, f64) = (2e-4, 0.02);
    let shift = (t0 / dt).round() as usize;
    let accelerating = json!({"type": "history", "time": [0.0, 0.5], "speed": [10.0, 20.0]});
    let a = run(spec(tram(), accelerating.clone(), 0.0, central(), dt, 0.6, "reference", "direct")).unwrap();
    let b = run(spec(tram(), accelerating.clone(), t0, central(), dt, 0.6 + t0, "reference", "direct")).unwrap();
    let n_w = a.static_wheel_load.len();
    let w = a.static_wheel_load[0];
    assert!(dynamic_amplitude(&a) > 1e-2 * w);
    let err = max_diff(&a.contact_force, &b.contact_force[shift * n_w..]);
    let err_x = max_diff(&a.wheel_position, &b.wheel_position[shift * n_w..]);
    let held = max_diff(&b.contact_force[..shift * n_w], &b.contact_force[..n_w].repeat(shift));
    println!("entry at {t0} s vs 0 shifted: contact force {err:.2e} N, positions {err_x:.2e} m; held before entry: {held:.2e} N");
    assert!(err <= 1e-10 * w, "{err:e} N");
    assert!(err_x <= 1e-9, "{err_x:e} m");
    assert!(held == 0.0, "before its entry the wagon is held at its initial forces");
    // The fast path refuses an entry time, naming the option that runs it.
    match run(spec(tram(), constant(15.0), t0, central(), dt, 0.6, "toeplitz", "fast")).unwrap_err() {
        CoreError::Config { field, rule, .. } => {
            assert_eq!(field, "vehicles[0].entry_time");
            assert!(rule.contains("track.method = \"reference\""), "{rule}");
        }
        e => panic!("{e}"),
    }
}

/// Steady deflection under a load `F` moving at `v` on the damped Kelvin rail, from the moving
/// frame `EI w'''' + m v^2 w'' - c v w' + k w = F delta` (as `tests/track_kelvin.rs`):
/// `w(0) = (1/pi) int_0^inf Re[F / (EI q^4 - m v^2 q^2 + k - i c v q)] dq`.
fn moving_frame_w0(f: f64, v: f64) -> f64 {
    let lambda = (K / (4.0 * EI)).powf(0.25);
    let q_max = 400.0 * lambda;
    let n = 400_000;
    let h = q_max / n as f64;
    let g = |q: f64| {
        let (re, im) = (EI * q.powi(4) - M * v * v * q * q + K, -C * v * q);
        f * re / (re * re + im * im)
    };
    let mut s = g(0.0) + g(q_max);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(i as f64 * h);
    }
    (s * h / 3.0 + f / (3.0 * EI * q_max.powi(3))) / std::f64::consts::PI
}

#[test]
fn an_accelerating_load_follows_the_quasi_static_moving_load_deflection() {
    let f = 1e5;
    let (dt, a_acc, duration) = (2e-4, 40.0, 1.0);
    let s = json!({
        "vehicles": [{"vehicle": {"type": "moving_force", "load": f}, "speed": {"type": "history", "time": [0.0, 1.0], "speed": [0.0, a_acc]}}],
        "scheme": central(), "time_step": dt, "duration": duration,
        "track": {"rail": kelvin_rail(), "kernel_duration": 0.03, "distance_step": 0.05, "method": "reference"}
    });
    let res = run(s).unwrap();
    let lambda = (K / (4.0 * EI)).powf(0.25);
    let hetenyi = f * lambda / (2.0 * K);
    let w = |n: usize| -res.deflection_under_wheel[n];
    let rel0 = (w(0) - hetenyi) / hetenyi;
    println!("t = 0: w = {:.6e} m, Hetenyi {hetenyi:.6e} m, rel {rel0:.2e}", w(0));
    // Measured 1e-8: from rest the prehistory is the static load, the kernel's sum the static
    // compliance lambda / 2k.
    assert!(rel0.abs() < 1e-6, "static start: {rel0:e}");
    let v_cr = (4.0 * K * EI / (M * M)).powf(0.25);
    for t in [0.25f64, 0.5, 0.75, 1.0] {
        let n = (t / dt).round() as usize;
        let v = a_acc * t;
        let steady = moving_frame_w0(f, v);
        let alpha = v / v_cr;
        let undamped = hetenyi / (1.0 - alpha * alpha).sqrt();
        let rel = (w(n) - steady) / steady;
        println!("t = {t}: v = {v} m/s, w = {:.6e} m, steady moving load {steady:.6e} m (undamped closed form {undamped:.6e}), rel {rel:.2e}", w(n));
        // Measured within 1.4e-6 (dt = 2e-4, h = 0.05 m): the response follows the load's
        // steady state at its instantaneous speed; the acceleration leaves no visible lag.
        assert!(rel.abs() < 1e-5, "t = {t}: {rel:e}");
        // At alpha <= 0.052 the undamped closed form is within 1.4e-3 of Hetenyi, and this
        // heavy track damping lowers the steady value by under 3e-3 of it.
        assert!((steady - undamped).abs() < 5e-3 * undamped, "low speed: the damped steady value is near the closed form");
    }
}

#[test]
fn the_reference_path_needs_central_differences() {
    let newmark = json!({"type": "newmark", "gamma": 0.5, "beta": 0.25});
    match run(spec(tram(), constant(15.0), 0.0, newmark, 2e-4, 0.1, "reference", "direct")).unwrap_err() {
        CoreError::Config { field, rule, .. } => {
            assert_eq!(field, "scheme");
            assert!(rule.contains("central_difference"), "{rule}");
        }
        e => panic!("{e}"),
    }
}

/// Two quarter cars at different speeds on the same rails, 30 m apart and separating, each over
/// a bump of its own profile, the one ahead entering later: each runs as if alone, in the
/// stacked system of both (its DOFs and contacts beside the other's). The track is the
/// separable test provider with a 2 m Gaussian reach (`exp(-(30/2)^2)`: no interaction at all);
/// on the Kelvin rail the Euler-Bernoulli bending waves couple them at ~1e-7 of the wheel load.
#[test]
fn several_speeds_and_entry_times_on_one_track() {
    let car = json!({"type": "quarter_car_2", "sprung_mass": 4000.0, "unsprung_mass": 600.0, "suspension_stiffness": 4e5,
        "suspension_damping": 1e4, "tyre_stiffness": 1e9});
    let profiles = json!([{"type": "bump", "start": -27.0, "length": 0.5, "height": 1e-3}, {"type": "bump", "start": 3.0, "length": 0.5, "height": 1e-3}]);
    let vehicle = |speed: f64, entry: f64, approach: f64, profile: usize| json!({"vehicle": car, "speed": constant(speed), "entry_time": entry, "approach_length": approach, "wheel_profiles": [profile]});
    let go = |vehicles: Vec<Value>, method: &str| -> Result<SimulationResult, CoreError> {
        let spec: SimulationSpec = serde_json::from_value(json!({
            "profiles": profiles, "vehicles": vehicles, "scheme": central(), "time_step": 2e-4, "duration": 0.5,
            "track": {"rail": kelvin_rail(), "kernel_duration": 0.3, "distance_step": 0.1, "method": method}
        }))
        .expect("spec parses");
        let providers = TrackProviders { rail: Box::new(SeparableOscillator::rail_like()), ground: None };
        PreparedModel::with_track_providers(&spec, providers)?.run(None, &mut |_, _| true)
    };
    let (behind, ahead) = (vehicle(12.0, 0.0, 30.0, 0), vehicle(20.0, 0.1, 0.0, 1));
    let both = go(vec![behind.clone(), ahead.clone()], "reference").unwrap();
    let first = go(vec![behind.clone()], "reference").unwrap();
    let second = go(vec![ahead.clone()], "reference").unwrap();
    let w = both.static_wheel_load[0];
    assert!(dynamic_amplitude(&first) > 1e-2 * w && dynamic_amplitude(&second) > 1e-2 * w, "both cars cross their bumps");
    let col = |r: &SimulationResult, j: usize| -> Vec<f64> { r.contact_force.chunks_exact(r.static_wheel_load.len()).map(|row| row[j]).collect() };
    let e0 = max_diff(&col(&both, 0), &col(&first, 0));
    let e1 = max_diff(&col(&both, 1), &col(&second, 0));
    println!("two cars at 12 and 20 m/s, 30 m apart: {e0:.2e} N, {e1:.2e} N from each run alone");
    assert!(e0 <= 1e-10 * w && e1 <= 1e-10 * w, "{e0:e}, {e1:e}");
    // The fast path refuses two speeds, naming the option.
    match go(vec![behind, vehicle(20.0, 0.0, 0.0, 1)], "toeplitz").unwrap_err() {
        CoreError::Config { field, rule, .. } => {
            assert_eq!(field, "vehicles[1].speed.value");
            assert!(rule.contains("track.method = \"reference\""), "{rule}");
        }
        e => panic!("{e}"),
    }
}
