//! The horizontal free field at the receivers (`track/receivers_horizontal.rs`):
//! - a slow constant load gives Boussinesq's moving-load field: radial displacement
//!   `-(1 - 2 nu) F / (4 pi G d)` toward the load, resolved along and across the track, and
//!   the vertical `(1 - nu) F / (2 pi G d)` down;
//! - a symmetric case (load on the track axis, receivers at +y and -y) gives identical
//!   vertical and along-track histories and opposite across-track ones;
//! - the vertical field of a run is bit-identical whether the horizontals are asked or not;
//! - asking horizontals of a provider without them, or an unknown component set, is a
//!   `ConfigError` naming `track.receiver_components`.

use std::f64::consts::PI;

use serde_json::json;
use vbikit_core::simulation::{SimulationResult, SimulationSpec};
use vbikit_core::track::greens::SurfacePoint;
use vbikit_core::track::half_space::HalfSpace;
use vbikit_core::track::kernel::Quadrature;
use vbikit_core::track::receivers::{PreparedReceivers, SourceContact};
use vbikit_core::CoreError;

/// Largest deviation of a constant load `f` moving at `v` (steps `dt`, kernels 3 s) from
/// Boussinesq's static field, relative to the radial static value, over its passage.
fn deviation_from_boussinesq(v: f64, dt: f64) -> f64 {
    let (g, nu, f) = (4.5e7, 0.25, 1e5);
    let hs = HalfSpace::new(g, nu, 2000.0, 2e-3);
    let n_lags = (3.0 / dt) as usize + 1;
    let receivers = [SurfacePoint { x: 5.0, y: 8.0 }, SurfacePoint { x: 5.0, y: -5.0 }];
    let contacts = [SourceContact { line: 0, x0: 0.0, speed: v }];
    let n_steps = (10.0 / v / dt) as usize;
    let q = Quadrature::ProductIntegration;
    let prepared = PreparedReceivers::new(&hs, &receivers, &[0.0], &contacts, (0.0, v * n_steps as f64 * dt), 0.05, dt, n_lags, q, "ground", "receivers")
        .unwrap()
        .with_horizontal(&hs, dt, n_lags, q, "ground", "components")
        .unwrap();
    let mut st = prepared.start(&contacts, &[f], dt, n_steps);
    for n in 0..=n_steps {
        prepared.record(&mut st, n, &[0], &[v * n as f64 * dt], &[f]);
    }
    let [(ux, _, _), (uy, _, _)] = st.horizontal_histories(2, dt).unwrap();
    let (uz, _, _) = st.finish(2, dt);
    let mut worst: f64 = 0.0;
    for n in (0..=n_steps).step_by(10) {
        let x = v * n as f64 * dt;
        for (r, p) in receivers.iter().enumerate() {
            let (dx, dy) = (p.x - x, p.y);
            let d = dx.hypot(dy);
            let radial = -(1.0 - 2.0 * nu) * f / (4.0 * PI * g * d);
            let vertical = -(1.0 - nu) * f / (2.0 * PI * g * d); // upward positive
            let i = n * 2 + r;
            for (got, want) in [(ux[i], radial * dx / d), (uy[i], radial * dy / d), (uz[i], vertical)] {
                worst = worst.max((got - want).abs() / radial.abs());
            }
        }
    }
    worst
}

#[test]
fn a_slow_load_gives_the_boussinesq_moving_load_field() {
    // The moving load's field differs from the static one by O((v/c_R)^2) (c_R = 138 m/s):
    // halving the speed (same distance per step) divides the deviation by about four.
    let (d1, d2) = (deviation_from_boussinesq(1.0, 0.01), deviation_from_boussinesq(0.5, 0.02));
    eprintln!("slow load: largest deviation from Boussinesq {d1:.2e} at 1 m/s, {d2:.2e} at 0.5 m/s (of the radial static value)");
    assert!(d2 < 3e-4, "{d2}");
    assert!(d1 / d2 > 3.5, "O(v^2): {d1} / {d2}");
}

/// A 100 kN force at 11.1 m/s on a Kelvin rail over a half-space, receivers at +-8 m.
fn spec(components: &[&str], ground: serde_json::Value) -> SimulationSpec {
    serde_json::from_value(json!({
        "vehicles": [{"vehicle": {"type": "moving_force", "load": 1e5}, "speed": {"type": "constant", "value": 11.1111}, "approach_length": 0.0}],
        "scheme": {"type": "central_difference"},
        "time_step": 2.5e-4, "duration": 1.5,
        "track": {
            "rail": {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0, "foundation_stiffness": 1e8, "foundation_damping": 1e5},
            "kernel_duration": 0.05, "distance_step": 0.1,
            "ground": ground,
            "receivers": [{"x": 8.0, "y": 8.0}, {"x": 8.0, "y": -8.0}],
            "ground_duration": 0.4, "receiver_every": 4,
            "receiver_components": components
        }
    }))
    .unwrap()
}

fn half_space() -> serde_json::Value {
    json!({"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 1.0 / 3.0, "density": 2000.0, "smoothing_time": 3e-3})
}

fn run(s: &SimulationSpec) -> Result<SimulationResult, CoreError> {
    vbikit_core::simulate(s, &mut |_, _| true)
}

#[test]
fn a_symmetric_case_gives_equal_vertical_and_along_and_opposite_across() {
    let out = run(&spec(&["x", "y", "z"], half_space())).unwrap();
    let n_rt = out.receiver_time.len();
    assert!(n_rt > 100);
    assert_eq!(out.receiver_velocity_x.len(), 2 * n_rt);
    let peak = out.receiver_velocity_y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 0.0);
    for n in 0..n_rt {
        let (a, b) = (2 * n, 2 * n + 1);
        assert_eq!(out.receiver_velocity[a], out.receiver_velocity[b]);
        assert_eq!(out.receiver_velocity_x[a], out.receiver_velocity_x[b]);
        assert_eq!(out.receiver_velocity_y[a], -out.receiver_velocity_y[b]);
        assert_eq!(out.receiver_displacement_y[a], -out.receiver_displacement_y[b]);
    }
    // Receiver at +y: the across-track displacement is toward the track (negative) while the
    // load passes (Boussinesq: toward the load).
    let mid = out.receiver_time.iter().position(|&t| t >= 8.0 / 11.1111).unwrap();
    assert!(out.receiver_displacement_y[2 * mid] < 0.0);
    // The vertical field is the same whether the horizontals are asked or not (bit for bit).
    let z = run(&spec(&["z"], half_space())).unwrap();
    assert_eq!(z.receiver_displacement, out.receiver_displacement);
    assert_eq!(z.receiver_velocity, out.receiver_velocity);
    assert!(z.receiver_velocity_x.is_empty());
}

#[test]
fn horizontals_of_a_provider_without_them_and_unknown_components_are_refused() {
    let sampled = json!({"type": "sampled", "distances": [0.0, 10.0, 100.0], "dt": 1e-3, "step": vec![0.0; 3 * 50]});
    for (components, ground) in [(vec!["x", "y", "z"], sampled), (vec!["x", "z"], half_space()), (vec!["z", "w"], half_space())] {
        let e = run(&spec(&components, ground)).unwrap_err();
        let CoreError::Config { field, .. } = &e else { panic!("a configuration error: {e:?}") };
        assert_eq!(field, "track.receiver_components", "{e}");
    }
}
