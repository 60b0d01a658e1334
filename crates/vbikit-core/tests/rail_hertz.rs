//! The nonlinear Hertz contact in the coupled step: the law holds at every step (rigid rail
//! and FE bridge) and the wheel settles at the Hertz static compression `(W / C_H)^{2/3}`; a
//! small harmonic irregularity gives the linearised result (the difference is second order in
//! the amplitude); a deep dip lifts the wheel off within the free-fall bounds and it lands
//! when free flight says.

use vbikit_core::excitation::wheel::WheelSpec;
use vbikit_core::excitation::ProfileSpec;
use vbikit_core::simulation::{BridgeSpec, SimulationResult, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::rail::{preset, RailContact};
use vbikit_core::vehicle::{ContactLaw, VehicleSpec, Wheel};
use vbikit_core::{simulate, GRAVITY};

const C_H: f64 = 8.606e10;

fn hertz_wheel(load: f64) -> Wheel {
    Wheel {
        x_offset: 0.0,
        y_offset: 0.0,
        dof: Some(0),
        tyre_stiffness: 1.5 * C_H.powf(2.0 / 3.0) * load.cbrt(),
        tyre_damping: 0.0,
        contact_mass: 0.0,
        applied_load: 0.0,
        contact: ContactLaw::Hertz { coefficient: C_H },
    }
}

/// An unsprung mass `mu` on the Hertz contact carrying, through a damped suspension, a
/// sprung mass `ms` (`ms = 0`: the unsprung mass alone, one DOF).
fn vehicle(mu: f64, ms: f64) -> VehicleSpec {
    let w = hertz_wheel((mu + ms) * GRAVITY);
    if ms == 0.0 {
        return VehicleSpec::Generic {
            name: None,
            dof_names: None,
            mass: vec![vec![mu]],
            damping: vec![vec![0.0]],
            stiffness: vec![vec![0.0]],
            gravity_load: vec![-mu * GRAVITY],
            wheels: vec![w],
        };
    }
    let (k, c) = (1e6, 3e4);
    VehicleSpec::Generic {
        name: None,
        dof_names: None,
        mass: vec![vec![mu, 0.0], vec![0.0, ms]],
        damping: vec![vec![c, -c], vec![-c, c]],
        stiffness: vec![vec![k, -k], vec![-k, k]],
        gravity_load: vec![-mu * GRAVITY, -ms * GRAVITY],
        wheels: vec![w],
    }
}

fn spec(bridge: Option<BridgeSpec>, profile: ProfileSpec, v: VehicleSpec, speed: f64, dt: f64, duration: f64) -> SimulationSpec {
    SimulationSpec {
        profiles: vec![profile],
        duration: Some(duration),
        ..SimulationSpec::new(bridge, vec![VehicleRunSpec { approach_length: 1.0, ..VehicleRunSpec::at_speed(v, speed) }], dt)
    }
}

fn run(s: &SimulationSpec) -> SimulationResult {
    simulate(s, &mut |_, _| true).unwrap()
}

/// Compression d = d0 + r + w - z of the (single) wheel at each recorded step.
fn compression(r: &SimulationResult, d0: f64) -> Vec<f64> {
    let n = r.vehicles[0].dof_names.len();
    (0..r.time.len()).map(|t| d0 + r.road_input[t] + r.deflection_under_wheel[t] - r.vehicles[0].displacement[t * n]).collect()
}

#[test]
fn the_law_holds_every_step_and_the_wheel_settles_at_the_hertz_compression() {
    let (mu, ms) = (1000.0, 5000.0);
    let w = (mu + ms) * GRAVITY;
    let d0 = (w / C_H).powf(2.0 / 3.0);
    // A 1 mm ramp down, then level rail: the damped wheel settles where F = W again.
    let ramp = ProfileSpec::Ramp { start: 3.0, length: 0.5, height: -1e-3 };
    let beam = BeamSpec::uniform_spans(&[20.0], 20, 2e10, 8000.0);
    for bridge in [None, Some(BridgeSpec::fe(beam))] {
        let on_bridge = bridge.is_some();
        let r = run(&spec(bridge, ramp.clone(), vehicle(mu, ms), 10.0, 1e-4, 4.0));
        let d = compression(&r, d0);
        for (t, (&f, &dt)) in r.contact_force.iter().zip(&d).enumerate() {
            let law = C_H * dt.max(0.0).powf(1.5);
            assert!((f - law).abs() < 1e-7 * w, "step {t}: force {f} vs C_H d^1.5 = {law} (bridge: {on_bridge})");
        }
        assert!(!r.contact_lost[0]);
        if on_bridge {
            assert!(r.deflection_under_wheel.iter().any(|x| x.abs() > 1e-4), "the bridge deflects under the wheel");
        }
        // Settled (the vehicle is 30 m past the ramp, off the bridge): F = W, d = (W/C_H)^(2/3).
        let (f_end, d_end) = (r.contact_force[r.time.len() - 1], d[d.len() - 1]);
        assert!((f_end - w).abs() < 1e-5 * w, "settled force {f_end} vs W {w}");
        assert!((d_end - d0).abs() < 1e-5 * d0, "settled compression {d_end} vs (W/C_H)^(2/3) = {d0}");
    }
}

fn tram_over_wheel_roughness(contact: RailContact, amplitude: f64) -> SimulationResult {
    let mut w = preset("tram_105na").unwrap();
    w.contact = contact;
    // Every wheel sees a 20th-order out-of-roundness of its 0.33 m radius (10 cm wavelength,
    // 107 Hz at 40 km/h).
    let profile = ProfileSpec::Wheel(WheelSpec {
        profile: Box::new(ProfileSpec::Smooth),
        radius: 0.33,
        orders: vec![20],
        amplitudes: vec![amplitude],
        phases: Some(vec![0.0]),
        flats: vec![],
        x_ref: 0.0,
        seed: 0,
        sample: 0,
    });
    run(&spec(None, profile, VehicleSpec::RailWagon(w), 40.0 / 3.6, 1e-4, 0.6))
}

#[test]
fn small_harmonic_irregularity_gives_the_linearised_result() {
    let mut errors = vec![];
    for a in [2e-7, 8e-7] {
        let lin = tram_over_wheel_roughness(RailContact::LinearisedHertz, a);
        let non = tram_over_wheel_roughness(RailContact::NonlinearHertz, a);
        let w = &lin.static_wheel_load;
        let fluct = lin.contact_force.iter().enumerate().map(|(i, f)| (f - w[i % 8]).abs()).fold(0.0, f64::max);
        let diff = lin.contact_force.iter().zip(&non.contact_force).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!("amplitude {a:e}: force fluctuation {fluct:.1} N ({:.2} % of W), nonlinear - linearised {diff:.3} N", 100.0 * fluct / w[0]);
        assert!(fluct > 1e-3 * w[0], "the irregularity loads the wheels");
        assert!(diff < 2e-2 * fluct, "nonlinear vs linearised: {diff} vs fluctuation {fluct}");
        errors.push(diff / fluct);
    }
    // Second order: the relative difference grows with the amplitude (4x here).
    let ratio = errors[1] / errors[0];
    assert!(ratio > 3.0 && ratio < 5.0, "relative difference grows by {ratio}, expected about 4");
}

#[test]
fn deep_dip_lifts_the_wheel_off_when_free_fall_says() {
    // A 1 t wheel directly on the contact (free fall at g), 10 m/s into a cosine dip of depth
    // H over L = 1 m: the rail's downward acceleration at its start, v^2 (H/2)(2 pi/L)^2, is
    // five times g, so the wheel cannot follow.
    let (mu, v, big_l, depth) = (1000.0, 10.0, 1.0, 0.025);
    let w = mu * GRAVITY;
    let d0 = (w / C_H).powf(2.0 / 3.0);
    let start = 1.0;
    let dip = ProfileSpec::Bump { start, length: big_l, height: -depth };
    let dt = 1e-5;
    let r = run(&spec(None, dip, vehicle(mu, 0.0), v, dt, 0.35));
    assert!(r.contact_lost[0], "the wheel lifts off");
    // Until the contact opens, the compression d0 falls like d0 - (a_r - z'') t^2/2 with the
    // wheel's own acceleration z'' between -g and 0: the opening time lies between
    // sqrt(2 d0 / a_r) and sqrt(2 d0 / (a_r - g)) after the dip's start (the wheel starts at x = -1 m).
    let t0 = (start + 1.0) / v;
    let a_r = v * v * depth / 2.0 * (2.0 * std::f64::consts::PI / big_l).powi(2);
    let (lo, hi) = (t0 + (2.0 * d0 / a_r).sqrt(), t0 + (2.0 * d0 / (a_r - GRAVITY)).sqrt());
    let t_loss = r.first_loss_time[0];
    println!("loss of contact at {t_loss:.6} s, free-fall bounds [{lo:.6}, {hi:.6}] s");
    assert!(t_loss >= lo - dt && t_loss <= hi + dt, "loss at {t_loss}, free-fall bounds [{lo}, {hi}]");
    // In flight: no force, and the wheel falls freely from its state at the opening; it lands
    // when that parabola meets the rail (d = d0 + r - z = 0).
    let i_loss = r.time.iter().position(|&t| t == t_loss).unwrap();
    let z = &r.vehicles[0].displacement;
    let zd = &r.vehicles[0].velocity;
    let (zl, vl) = (z[i_loss], zd[i_loss]);
    let rail = |t: f64| {
        let x = v * t - 1.0 - start;
        if (0.0..big_l).contains(&x) {
            -depth / 2.0 * (1.0 - (2.0 * std::f64::consts::PI * x / big_l).cos())
        } else {
            0.0
        }
    };
    let gap = |t: f64| d0 + rail(t) - (zl + vl * (t - t_loss) - GRAVITY * (t - t_loss).powi(2) / 2.0);
    let mut t_land = t_loss + dt;
    while gap(t_land) <= 0.0 {
        t_land += dt / 10.0;
    }
    let i_back = (i_loss..r.time.len()).find(|&i| r.contact_force[i] > 0.0).unwrap();
    assert!(r.contact_force[i_loss..i_back].iter().all(|&f| f == 0.0), "no force in flight");
    let t_back = r.time[i_back];
    println!("landing at {t_back:.6} s, free flight says {t_land:.6} s");
    assert!((t_back - t_land).abs() <= 2.0 * dt, "lands at {t_back}, free flight says {t_land}");
}
