//! Issue 3 through `simulate`: wheel out-of-roundness excitation frequency, the filtered-noise road's
//! time-domain road (PSD, rear-wheel delay), contact patch, deck profile.

use serde_json::json;
use vbikit_core::excitation::psd;
use vbikit_core::excitation::random;
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::simulation::SimulationSpec;

fn build(v: serde_json::Value) -> Profile {
    let spec: ProfileSpec = serde_json::from_value(v).unwrap();
    Profile::from_spec(&spec, "p").unwrap()
}

fn run(v: serde_json::Value) -> vbikit_core::simulation::SimulationResult {
    let spec: SimulationSpec = serde_json::from_value(v).unwrap();
    vbikit_core::simulate(&spec, &mut |_, _| true).unwrap()
}

/// |DFT| peak frequency of a signal sampled every dt (mean removed). (The core's plain FFT:
/// instantiating rustfft's generic planner here dominated this test crate's compile time.)
fn peak_frequency(y: &[f64], dt: f64) -> f64 {
    let n = y.len();
    let m = y.iter().sum::<f64>() / n as f64;
    let buf: Vec<f64> = y.iter().map(|v| v - m).collect();
    let out = random::real_fft(&buf);
    let k = (1..out.len()).max_by(|&a, &b| out[a].norm().total_cmp(&out[b].norm())).unwrap();
    k as f64 / (n as f64 * dt)
}

#[test]
fn wheel_out_of_roundness_excites_n_v_over_2_pi_r() {
    // Quarter car (the VBI lecture 2-DOF values halved per wheel) on a smooth rail with a 7th-order
    // polygonal wheel, R = 0.45 m, v = 10 m/s: f = 7 * 10 / (2 pi 0.45) = 24.757 Hz.
    let (v, r, order) = (10.0, 0.45, 7u32);
    let expected = order as f64 * v / (2.0 * std::f64::consts::PI * r);
    let res = run(json!({
        "profiles": [{"type": "wheel", "radius": r, "orders": [order], "amplitudes": [1e-4], "seed": 5}],
        "vehicles": [{"vehicle": {"type": "quarter_car_2", "sprung_mass": 4500.0, "unsprung_mass": 500.0,
                                  "suspension_stiffness": 4500.0, "suspension_damping": 2000.0, "tyre_stiffness": 60000.0},
                      "speed": {"type": "constant", "value": v}}],
        "time_step": 1e-3, "duration": 8.0
    }));
    let f = peak_frequency(&res.contact_force, 1e-3);
    println!("OOR order {order}: contact-force peak {f:.3} Hz, expected {expected:.3} Hz");
    assert!((f - expected).abs() <= 1.0 / 8.0, "{f} vs {expected}");
    // The road input the wheel saw is the radius deviation at its rolled angle.
    let p = build(json!({"type": "wheel", "radius": r, "orders": [order], "amplitudes": [1e-4], "phases": [0.3]}));
    let x = 1.234;
    assert!((p.eval(x)[0] - 1e-4 * (7.0 * x / r + 0.3).sin()).abs() < 1e-16);
}

#[test]
fn wheel_flat_depth_and_period() {
    // Flat L = 0.05 m on R = 0.46 m: d = L^2 / (16 R) = 3.3967e-4 m (the usual wheel-flat relation).
    let p = build(json!({"type": "wheel", "radius": 0.46, "flats": [{"length": 0.05}]}));
    let d = 0.05f64.powi(2) / (16.0 * 0.46);
    assert!((p.eval(0.025)[0] + d).abs() < 1e-15);
    let circ = 2.0 * std::f64::consts::PI * 0.46;
    assert!((p.eval(0.025 + 3.0 * circ)[0] + d).abs() < 1e-12);
    assert_eq!(p.eval(0.1)[0], 0.0);
}

#[test]
fn seed004_noise_psd_matches_first_order_filter() {
    // The energy-harvesting suspension paper: G0 = 6e-6, v = 20 km/h, f0 = 0.06 Hz. Octave averages of the Welch PSD of
    // 2^20 samples at 100 Hz against 2 G0 v / (f0^2 + f^2).
    let (g0, v, f0, dt) = (6e-6, 20.0 / 3.6, 0.06, 0.01);
    let q = random::filtered_white_noise(g0, v, f0, dt, (1 << 20) - 1, 4, 0);
    let (f, p) = random::welch(&q, dt, 1 << 14);
    let mut lo = 0.05;
    while lo < 3.0 {
        let (mut a, mut b) = (0.0, 0.0);
        for (&fi, &pi) in f.iter().zip(&p) {
            if fi >= lo && fi < 2.0 * lo {
                a += pi;
                b += psd::first_order_filter_psd(g0, v, f0, fi);
            }
        }
        let db = 10.0 * (a / b).log10();
        println!("seed 004 octave {lo:.3}-{:.3} Hz: {db:.3} dB", 2.0 * lo);
        assert!(db.abs() < 0.5, "{lo}: {db}");
        lo *= 2.0;
    }
    // Stationary variance b^2/(2a) = (2 pi)^2 G0 v / (4 pi f0) = pi G0 v / f0.
    let var = q.iter().map(|x| x * x).sum::<f64>() / q.len() as f64;
    let var_t = std::f64::consts::PI * g0 * v / f0;
    println!("seed 004 variance {var:.4e} vs {var_t:.4e}");
    assert!((var / var_t - 1.0).abs() < 0.1);
}

#[test]
fn rear_wheel_sees_front_signal_delayed_by_wheelbase_over_v() {
    // Half car (the VBI lecture values), d1 + d2 = 3.5 m, v = 20 km/h: delay 0.63 s = 630 steps.
    let v = 20.0 / 3.6;
    let res = run(json!({
        "profiles": [{"type": "filtered_white_noise", "g0": 6e-6, "speed": v, "f0": 0.06, "dt": 0.01,
                      "duration": 30.0, "x_start": -10.0, "seed": 1}],
        "vehicles": [{"vehicle": {"type": "half_car", "sprung_mass": 9000.0, "pitch_inertia": 20000.0, "front_distance": 1.75, "rear_distance": 1.75,
            "front_unsprung_mass": 500.0, "rear_unsprung_mass": 500.0,
            "front_suspension_stiffness": 4500.0, "rear_suspension_stiffness": 4500.0,
            "front_suspension_damping": 2000.0, "rear_suspension_damping": 2000.0,
            "front_tyre_stiffness": 60000.0, "rear_tyre_stiffness": 60000.0},
            "speed": {"type": "constant", "value": v}}],
        "time_step": 1e-3, "duration": 15.0
    }));
    let nw = res.wheel_vehicle.len();
    assert_eq!(nw, 2);
    let col = |j: usize| res.road_input.iter().skip(j).step_by(nw).copied().collect::<Vec<f64>>();
    let (a, b) = (col(0), col(1));
    let lag = 630;
    let max_err = (lag..a.len()).map(|k| (b[k] - a[k - lag]).abs()).fold(0.0, f64::max);
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("rear vs delayed front: max diff {max_err:.3e} m (signal max {scale:.3e} m)");
    assert!(max_err < 1e-9 * scale.max(1e-3));
}

#[test]
fn contact_patch_averages_and_deck_mean() {
    // Moving average of a sinusoid of wavelength lambda over a: factor sinc(a / lambda).
    let lambda = 1.0;
    let a = 0.25;
    let base = json!({"type": "iso8608", "gd_n0": 1e-6, "n_min": 0.995, "n_max": 1.005, "n_harmonics": 1, "spacing": 0.005, "length": 20.0});
    let raw = build(base.clone());
    let sm = build(json!({"type": "contact_patch", "profile": base, "length": a, "spacing": 0.001}));
    let amp = |p: &Profile| (2000..18000).map(|i| p.eval(i as f64 * 1e-3)[0].abs()).fold(0.0, f64::max);
    let x = std::f64::consts::PI * a / lambda;
    let ratio = amp(&sm) / amp(&raw);
    assert!((ratio - x.sin() / x).abs() < 2e-3, "{ratio} vs {}", x.sin() / x);
    // The eccentric flexible vehicle paper A.2: mid-deck mean h0 with s_omega0 = 0.
    let deck = build(json!({"type": "seed001_deck", "s_omega0": 0.0, "h0": 0.01, "spacing": 0.1, "length": 20.0}));
    assert!((deck.eval(10.0)[0] - 0.01).abs() < 1e-12);
    assert!(deck.eval(0.0)[0].abs() < 1e-12);
    // Defects sum: pothole (bump with negative height) + joint step + settlement ramp + dip.
    let s = build(json!({"type": "sum", "parts": [
        {"type": "seed001_deck", "s_omega0": 1e-6, "h0": 0.005, "spacing": 0.05, "length": 20.0, "seed": 2},
        {"type": "bump", "start": 5.0, "length": 0.4, "height": -0.02},
        {"type": "step", "position": 19.5, "height": 0.01},
        {"type": "ramp", "start": 0.0, "length": 3.0, "height": -0.01},
        {"type": "dipped_joint", "position": 12.0, "depth": 0.002, "length": 0.6}]}));
    let j = build(json!({"type": "dipped_joint", "position": 12.0, "depth": 0.002, "length": 0.6}));
    assert!((j.eval(12.0)[0] + 0.002).abs() < 1e-15 && j.eval(12.3)[0] == 0.0);
    assert!(s.eval(10.0)[0].is_finite());
}

#[test]
fn variable_speed_enters_as_r_prime_v() {
    // Quarter car 1 (the VBI lecture: m = 10000, c = 2000, k = 10000) over an analytic harmonic road
    // (method harmonic_exact: exact r, r') with accelerating speed. The equation of motion
    // m z'' + c z' + k z = c r' v + k r must hold at every step with the solver's histories.
    let road = json!({"type": "iso8608", "gd_n0": 1e-4, "n_min": 0.05, "n_max": 0.5, "n_harmonics": 5, "length": 400.0, "x_start": -1.0, "seed": 9, "method": "harmonic_exact"});
    let p = build(road.clone());
    let res = run(json!({
        "profiles": [road],
        "vehicles": [{"vehicle": {"type": "quarter_car_1", "mass": 10000.0, "stiffness": 10000.0, "damping": 2000.0},
                      "speed": {"type": "history", "time": [0.0, 10.0], "speed": [5.0, 15.0]}}],
        "time_step": 1e-3, "duration": 10.0
    }));
    let h = &res.vehicles[0];
    let mut worst: f64 = 0.0;
    for k in 1..res.time.len() {
        let t = res.time[k];
        let v = 5.0 + t; // a = 1 m/s^2
        let [r, r1, _] = p.eval(res.wheel_position[k]);
        let lhs = 10000.0 * h.acceleration[k] + 2000.0 * h.velocity[k] + 10000.0 * h.displacement[k];
        let rhs = 2000.0 * r1 * v + 10000.0 * r;
        worst = worst.max((lhs - rhs).abs());
    }
    let r0 = p.eval(0.0)[0];
    println!("variable speed residual {worst:.3e} N (k r scale {:.3e} N)", 10000.0 * r0.abs());
    assert!(worst < 1e-6);
}
