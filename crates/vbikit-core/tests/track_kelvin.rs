//! A constant load moving on a rail on a Kelvin foundation, through the whole track run (the
//! spec's `kelvin_rail` provider, the carrier, the coupled step): the steady deflection under
//! the load against the moving-frame solution, and that solution against the undamped closed
//! form of the reference sheet (EI = 6.4 MN m^2, m = 60.3 kg/m, k = 50 MN/m^2, F = 100 kN:
//! lambda = 1.1822 1/m, v_cr = 770.3 m/s, w(0) = 1.1822 / 1.3651 / 2.7121 mm at
//! alpha = v / v_cr = 0 / 0.5 / 0.9).

use serde_json::json;
use vbikit_core::simulation::SimulationSpec;

const EI: f64 = 6.4e6;
const M: f64 = 60.3;
const K: f64 = 5e7;
const F: f64 = 1e5;

/// Steady deflection under a load moving at `v` on the damped Kelvin rail, from the moving
/// frame `EI w'''' + m v^2 w'' - c v w' + k w = F delta`: `w(0) = (1/pi) int_0^inf Re[F / (EI q^4
/// - m v^2 q^2 + k - i c v q)] dq` (composite Simpson on a fine grid plus the `q^-4` tail).
fn moving_frame_w0(v: f64, c: f64) -> f64 {
    let lambda = (K / (4.0 * EI)).powf(0.25);
    let q_max = 400.0 * lambda;
    let n = 2_000_000;
    let h = q_max / n as f64;
    let f = |q: f64| {
        let (re, im) = (EI * q.powi(4) - M * v * v * q * q + K, -c * v * q);
        F * re / (re * re + im * im)
    };
    let mut s = f(0.0) + f(q_max);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    (s * h / 3.0 + F / (3.0 * EI * q_max.powi(3))) / std::f64::consts::PI
}

fn closed_form_w0(alpha: f64) -> f64 {
    let lambda = (K / (4.0 * EI)).powf(0.25);
    F * lambda / (2.0 * K * (1.0 - alpha * alpha).sqrt())
}

#[test]
fn moving_frame_reference_reproduces_the_closed_form() {
    let v_cr = (4.0 * K * EI / (M * M)).powf(0.25);
    assert!((v_cr - 770.3).abs() < 0.05, "v_cr = {v_cr}");
    for (alpha, sheet) in [(0.0, 1.1822e-3), (0.5, 1.3651e-3), (0.9, 2.7121e-3)] {
        let w = moving_frame_w0(alpha * v_cr, 0.0);
        assert!((w - closed_form_w0(alpha)).abs() < 1e-6 * w, "alpha {alpha}: {w} vs {}", closed_form_w0(alpha));
        assert!((w - sheet).abs() < 1e-7, "alpha {alpha}: {w} vs the sheet's {sheet}");
    }
}

fn run_moving_load(alpha: f64, c: f64, dt: f64, kernel: f64, h: f64) -> f64 {
    let v_cr = (4.0 * K * EI / (M * M)).powf(0.25);
    let v = alpha * v_cr;
    let spec = json!({
        "vehicles": [{"vehicle": {"type": "moving_force", "load": F}, "speed": {"type": "constant", "value": v}}],
        "scheme": {"type": "central_difference"},
        "time_step": dt, "duration": 4.0 * dt,
        "track": {"rail": {"type": "kelvin_rail", "bending_stiffness": EI, "mass_per_length": M, "foundation_stiffness": K, "foundation_damping": c},
                  "kernel_duration": kernel, "distance_step": h}
    });
    let spec: SimulationSpec = serde_json::from_value(spec).unwrap();
    let res = vbikit_core::simulate(&spec, &mut |_, _| true).unwrap();
    -res.deflection_under_wheel[0]
}

#[test]
fn moving_constant_load_on_a_kelvin_rail() {
    let v_cr = (4.0 * K * EI / (M * M)).powf(0.25);
    // Track damping (c = 1.2e5 N s/m^2, decay rate c / 2m = 1000 1/s) settles the kernel in
    // ~10 ms; the damped moving-frame solution is the reference, and in the static limit the
    // Hetenyi value (damping-free). The static limit is a creeping load (alpha = 1e-6, 0.8 mm/s:
    // it moves 0.15 um in the run), as a vehicle that never moves is refused (Speed::validate).
    let c = 1.2e5;
    for (alpha, dt, kernel, h) in [(1e-6, 2e-4, 0.03, 0.05), (0.5, 2e-4, 0.025, 0.05), (0.9, 2e-4, 0.025, 0.1)] {
        let t0 = std::time::Instant::now();
        let w = run_moving_load(alpha, c, dt, kernel, h);
        let reference = moving_frame_w0(alpha * v_cr, c);
        let rel = (w - reference) / reference;
        println!(
            "alpha {alpha}: w(0) = {w:.6e} m, moving frame {reference:.6e} m (undamped closed form {:.6e}), rel {rel:.2e} ({:.1} s)",
            closed_form_w0(alpha),
            t0.elapsed().as_secs_f64()
        );
        assert!(rel.abs() < 1e-2, "alpha {alpha}: relative error {rel:e}");
        if alpha < 1e-3 {
            assert!((w - closed_form_w0(0.0)).abs() < 1e-2 * w, "Hetenyi static limit");
        }
    }
}
