//! The nonlinear Hertz wheel–rail contact on a Green's-function track (the Newton solve of
//! `coupling/hertz.rs` with the track's current compliance `B` as the carrier's `H`): the law
//! holds at every step with the track's displacement under the wheel; a small wheel
//! irregularity gives the linearised result (the difference second order in the amplitude); a
//! deep dip lifts the wheel off (F = 0, flagged with its first time), it falls freely in flight
//! and the impulse balances over the run; a symmetric tram stays symmetric left/right.

use serde_json::json;
use vbikit_core::simulation::{SimulationResult, SimulationSpec};
use vbikit_core::vehicle::rail::preset;
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::GRAVITY;

const C_H: f64 = 8.606e10;

/// The rail of the tram example: 60E1-class rail on a damped Kelvin support (per rail).
fn kelvin_rail() -> serde_json::Value {
    json!({"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0, "foundation_stiffness": 1e8, "foundation_damping": 1e5})
}

/// The tram preset on `contact` (`linearised_hertz` or `nonlinear_hertz`).
fn tram(contact: &str) -> serde_json::Value {
    let mut v = serde_json::to_value(VehicleSpec::RailWagon(preset("tram_105na").unwrap())).unwrap();
    v["contact"] = json!(contact);
    v
}

fn run(spec: serde_json::Value) -> SimulationResult {
    let spec: SimulationSpec = serde_json::from_value(spec).expect("spec parses");
    vbikit_core::simulate(&spec, &mut |_, _| true).unwrap()
}

fn track_spec(vehicle: serde_json::Value, profile: serde_json::Value, speed: f64, dt: f64, duration: f64) -> serde_json::Value {
    json!({
        "profiles": [profile],
        "vehicles": [{"vehicle": vehicle, "speed": {"type": "constant", "value": speed}, "approach_length": 0.0}],
        "scheme": {"type": "central_difference"},
        "time_step": dt, "duration": duration,
        "track": {"rail": kelvin_rail(), "kernel_duration": 0.05, "distance_step": 0.05}
    })
}

/// The tram preset with `contact` (linearised or nonlinear Hertz) over a 20th-order wheel
/// out-of-roundness of `amplitude` [m] (10 cm wavelength, 111 Hz at 40 km/h).
fn tram_over_wheel_roughness(contact: &str, amplitude: f64) -> SimulationResult {
    let profile = json!({"type": "wheel", "radius": 0.33, "orders": [20], "amplitudes": [amplitude], "phases": [0.0]});
    run(track_spec(tram(contact), profile, 40.0 / 3.6, 1e-4, 0.3))
}

#[test]
fn small_wheel_irregularity_on_a_track_gives_the_linearised_result() {
    let mut errors = vec![];
    for a in [2e-7, 8e-7] {
        let lin = tram_over_wheel_roughness("linearised_hertz", a);
        let non = tram_over_wheel_roughness("nonlinear_hertz", a);
        let w = &lin.static_wheel_load;
        let fluct = lin.contact_force.iter().enumerate().map(|(i, f)| (f - w[i % 8]).abs()).fold(0.0, f64::max);
        let diff = lin.contact_force.iter().zip(&non.contact_force).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let track = lin.deflection_under_wheel.iter().zip(&non.deflection_under_wheel).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!(
            "amplitude {a:e}: force fluctuation {fluct:.1} N ({:.2} % of W), nonlinear - linearised {diff:.3} N, track {track:.3e} m",
            100.0 * fluct / w[0]
        );
        assert!(fluct > 1e-3 * w[0], "the irregularity loads the wheels");
        assert!(diff < 2e-2 * fluct, "nonlinear vs linearised: {diff} vs fluctuation {fluct}");
        assert!(!non.contact_lost.iter().any(|&l| l), "small fluctuations keep contact");
        errors.push(diff / fluct);
    }
    // Second order: the relative difference grows with the amplitude (4x here).
    let ratio = errors[1] / errors[0];
    assert!(ratio > 3.0 && ratio < 5.0, "relative difference grows by {ratio}, expected about 4");
}

/// A 1 t wheel directly on its Hertz contact (one DOF), on the Kelvin rail.
fn wheel_mass(mu: f64) -> serde_json::Value {
    let w = mu * GRAVITY;
    let k_h = 1.5 * C_H.powf(2.0 / 3.0) * w.cbrt();
    json!({"type": "generic", "mass": [[mu]], "damping": [[0.0]], "stiffness": [[0.0]], "gravity_load": [-w],
           "wheels": [{"x_offset": 0.0, "dof": 0, "tyre_stiffness": k_h, "contact": {"type": "hertz", "coefficient": C_H}}]})
}

#[test]
fn deep_dip_on_a_track_lifts_the_wheel_off_and_the_impulse_balances() {
    // 10 m/s into a cosine dip 25 mm deep over 1 m: the rail's downward acceleration at its
    // start, v^2 (H/2)(2 pi/L)^2, is five times g, so the wheel cannot follow.
    let (mu, v, dt) = (1000.0, 10.0, 2e-5);
    let w = mu * GRAVITY;
    let d0 = (w / C_H).powf(2.0 / 3.0);
    let dip = json!({"type": "bump", "start": 1.0, "length": 1.0, "height": -0.025});
    let r = run(track_spec(wheel_mass(mu), dip, v, dt, 0.6));
    assert!(r.contact_lost[0], "the wheel lifts off");
    let t_loss = r.first_loss_time[0];
    assert!(t_loss > 0.1 && t_loss < 0.2, "lift-off in the dip (starts at t = 0.1 s): {t_loss}");
    // The law holds every step with the track's displacement under the wheel (measured from
    // its initial steady deflection w0): d = d0 + r + (w - w0) - z.
    let (z, zd) = (&r.vehicles[0].displacement, &r.vehicles[0].velocity);
    let w0 = r.deflection_under_wheel[0];
    let d: Vec<f64> = (0..r.time.len()).map(|n| d0 + r.road_input[n] + r.deflection_under_wheel[n] - w0 - z[n]).collect();
    for (n, (&f, &dn)) in r.contact_force.iter().zip(&d).enumerate() {
        let law = C_H * dn.max(0.0).powf(1.5);
        assert!((f - law).abs() < 1e-7 * w, "step {n}: force {f} vs C_H <d>^1.5 = {law}");
        assert_eq!(f == 0.0, dn <= 0.0, "step {n}: open exactly when d <= 0 (d = {dn:e}, F = {f})");
    }
    // In flight the wheel falls freely from its state at the opening.
    let i_loss = r.time.iter().position(|&t| t == t_loss).unwrap();
    let i_back = (i_loss..r.time.len()).find(|&i| r.contact_force[i] > 0.0).expect("the wheel lands");
    assert!(i_back - i_loss > 10, "a real flight ({} steps)", i_back - i_loss);
    let mut fall = 0.0f64;
    for n in i_loss + 1..i_back {
        let t = r.time[n] - t_loss;
        let free = z[i_loss] + zd[i_loss] * t - GRAVITY * t * t / 2.0;
        fall = fall.max((z[n] - free).abs());
    }
    println!("flight {t_loss:.5} .. {:.5} s; wheel against free fall {fall:.2e} m", r.time[i_back]);
    assert!(fall < 1e-3 * d0.max(1e-5) + 1e-8, "the wheel falls freely in flight: {fall:e} m");
    // The impulse balances: the weight's impulse missed in flight is made up by the contact
    // after landing (m (v_T - v_0) = int (F - W) dt, trapezoidal rule).
    let n_t = r.time.len();
    let impulse: f64 = (1..n_t).map(|n| 0.5 * (r.contact_force[n] + r.contact_force[n - 1] - 2.0 * w) * dt).sum();
    let momentum = mu * (zd[n_t - 1] - zd[0]);
    let flight_impulse = w * (r.time[i_back] - t_loss);
    println!("impulse of F - W {impulse:.4} N s, momentum change {momentum:.4} N s (weight over the flight {flight_impulse:.3} N s)");
    assert!((impulse - momentum).abs() < 1e-3 * flight_impulse, "impulse {impulse} vs momentum change {momentum}");
}

#[test]
fn symmetric_tram_on_nonlinear_contact_is_symmetric_left_right() {
    // A dip in both rails (one profile for every wheel) deep enough to lift the wheels off.
    let vehicle = tram("nonlinear_hertz");
    let dip = json!({"type": "bump", "start": 1.0, "length": 0.3, "height": -4e-3});
    let r = run(track_spec(vehicle, dip, 40.0 / 3.6, 1e-4, 0.4));
    let w = r.static_wheel_load[0];
    let (mut df, mut amp) = (0.0f64, 0.0f64);
    for n in 0..r.time.len() {
        for axle in 0..4 {
            let (left, right) = (r.contact_force[8 * n + 2 * axle], r.contact_force[8 * n + 2 * axle + 1]);
            df = df.max((left - right).abs());
            amp = amp.max((left - w).abs());
        }
    }
    println!("largest force fluctuation {amp:.0} N of W = {w:.0} N; left - right {df:.2e} N");
    assert!(amp > 0.1 * w, "the dip loads the wheels");
    assert!(df <= 1e-9 * w, "left/right contact forces differ by {df:e} N");
    // The front bogie's axles pass the dip within the run.
    assert!(r.contact_lost[0] && r.contact_lost[2], "the front wheels lift off in the dip: {:?}", r.contact_lost);
    for axle in 0..4 {
        let (left, right) = (r.first_loss_time[2 * axle], r.first_loss_time[2 * axle + 1]);
        println!("axle {}: first loss of contact at {left:.4} s (left), {right:.4} s (right)", axle + 1);
        assert_eq!(r.contact_lost[2 * axle], r.contact_lost[2 * axle + 1]);
        // (NaN for a wheel that kept contact.)
        assert_eq!(left.to_bits(), right.to_bits(), "axle {}: left and right lift off together", axle + 1);
    }
}
