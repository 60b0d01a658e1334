//! The convective (D/Dt) contact terms, switched on and off (`BridgeSpec::convective_terms`):
//! their effect on a moving mass against a first-order semi-analytical reference, and its
//! size for a vehicle on an eccentric path of a bending–torsion bridge.

use vbikit_core::simulation::{BridgeSpec, OutputSpec, SimulationResult, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::{simulate, GRAVITY};

const L: f64 = 20.0;
const EI: f64 = 2.48e10;
const MB: f64 = 1.08e4;

fn case(beam: BeamSpec, vehicle: VehicleSpec, speed: f64, lateral: f64, convective: bool, dt: f64) -> SimulationSpec {
    SimulationSpec {
        outputs: OutputSpec { positions: Some(vec![0.5 * L]), lateral_positions: Some(vec![lateral]), ..OutputSpec::default() },
        ..SimulationSpec::new(
            Some(BridgeSpec { convective_terms: convective, ..BridgeSpec::fe(beam) }),
            vec![VehicleRunSpec { lateral_position: lateral, ..VehicleRunSpec::at_speed(vehicle, speed) }],
            dt,
        )
    }
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    simulate(spec, &mut |_, _| true).unwrap()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The first-order (in the mass `m`) effect of the convective terms on the midspan
/// deflection, semi-analytically. A mass crossing at speed V sees the deck `w(x, t)` of the
/// moving force `P = m g` (Fryba's modal series, undamped, from rest); following it, its
/// acceleration is `w_tt + 2 V w_xt + V^2 w_xx` at `x = V t`, of which the contact without the
/// convective terms keeps only `w_tt`. The difference loads the deck with the extra downward
/// force `m (2 V w_xt + V^2 w_xx)` at `x = V t`, whose response is integrated mode by mode
/// (RK4, 2e-5 s). `n_series` modes in the deck's series, `n_resp` in the response's (whose
/// midspan deflection converges like n^-4).
fn convective_effect_midspan(m: f64, v: f64, times: &[f64], n_series: usize, n_resp: usize) -> Vec<f64> {
    use std::f64::consts::PI;
    let p = m * GRAVITY;
    let k: Vec<f64> = (1..=n_series).map(|n| n as f64 * PI / L).collect();
    let om: Vec<f64> = k.iter().map(|kn| kn * kn * (EI / MB).sqrt()).collect();
    let big: Vec<f64> = k.iter().map(|kn| kn * v).collect();
    let c: Vec<f64> = (0..n_series).map(|i| 2.0 * p / (MB * L) / (om[i] * om[i] - big[i] * big[i])).collect();
    // Extra upward force on the deck at x = V t (the contact pushes down harder by m du).
    let force_up = |t: f64| {
        let x = v * t;
        let (mut w_xx, mut w_xt) = (0.0, 0.0);
        for i in 0..n_series {
            let q = c[i] * ((big[i] * t).sin() - big[i] / om[i] * (om[i] * t).sin());
            let qd = c[i] * big[i] * ((big[i] * t).cos() - (om[i] * t).cos());
            // w = -sum q_n sin(k_n x) (upward positive).
            w_xx += q * k[i] * k[i] * (k[i] * x).sin();
            w_xt -= qd * k[i] * (k[i] * x).cos();
        }
        -m * (v * v * w_xx + 2.0 * v * w_xt)
    };
    let t_exit = L / v;
    let h = 2e-5;
    let (mut q, mut qd) = (vec![0.0; n_resp], vec![0.0; n_resp]);
    let mut out = Vec::with_capacity(times.len());
    let mut t = 0.0;
    let mid = |q: &[f64]| (0..n_resp).map(|i| q[i] * (k[i] * 0.5 * L).sin()).sum::<f64>();
    let acc = |t: f64, f: f64, q: &[f64], i: usize| {
        let load = if t <= t_exit { 2.0 / (MB * L) * f * (k[i] * v * t).sin() } else { 0.0 };
        load - om[i] * om[i] * q[i]
    };
    for &t_out in times {
        while t + 0.5 * h < t_out {
            // RK4 on (q, q') of every mode with the shared force.
            let (f0, f1, f2) = (force_up(t), force_up(t + 0.5 * h), force_up(t + h));
            let n = n_resp;
            let k1q = qd.clone();
            let k1v: Vec<f64> = (0..n).map(|i| acc(t, f0, &q, i)).collect();
            let q2: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * h * k1q[i]).collect();
            let k2q: Vec<f64> = (0..n).map(|i| qd[i] + 0.5 * h * k1v[i]).collect();
            let k2v: Vec<f64> = (0..n).map(|i| acc(t + 0.5 * h, f1, &q2, i)).collect();
            let q3: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * h * k2q[i]).collect();
            let k3q: Vec<f64> = (0..n).map(|i| qd[i] + 0.5 * h * k2v[i]).collect();
            let k3v: Vec<f64> = (0..n).map(|i| acc(t + 0.5 * h, f1, &q3, i)).collect();
            let q4: Vec<f64> = (0..n).map(|i| q[i] + h * k3q[i]).collect();
            let k4q: Vec<f64> = (0..n).map(|i| qd[i] + h * k3v[i]).collect();
            let k4v: Vec<f64> = (0..n).map(|i| acc(t + h, f2, &q4, i)).collect();
            for i in 0..n {
                q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
            t += h;
        }
        out.push(mid(&q));
    }
    out
}

/// The switch works, and what it switches is the `2 V w_xt + V^2 w_xx` physics: for a moving
/// mass the midspan difference with and without the terms converges to the first-order
/// semi-analytical reference above as the mass falls. Most of the effect is not the
/// quasi-static centripetal term but the Coriolis term `2 V w_xt` of the deck's free
/// vibration, which it drives at resonance; so the second-order remainder (the mass lowers
/// the deck's frequency and the resonant part drifts in phase) is O(m) relative: measured
/// 21 % of the peak at m = 2000 kg (1 % of the span's mass) and 5.3 % at 500 kg, at 10 m/s.
/// The peaks agree within 2 % (1 % and 0.25 % measured); the pointwise error must fall
/// four-fold with the mass. FE curvature under the load: 100 elements (h / L = 1 %).
#[test]
fn moving_mass_convective_effect_converges_to_the_first_order_reference() {
    let beam = BeamSpec::uniform_spans(&[L], 100, EI, MB);
    let effect = |m: f64, v: f64| {
        let on = run(&case(beam.clone(), VehicleSpec::MovingMass { mass: m }, v, 0.0, true, 2e-4));
        let off = run(&case(beam.clone(), VehicleSpec::MovingMass { mass: m }, v, 0.0, false, 2e-4));
        let diff: Vec<f64> = on.displacement.iter().zip(&off.displacement).map(|(a, b)| a - b).collect();
        let reference = convective_effect_midspan(m, v, &on.time, 100, 30);
        let (pd, pr) = (peak(&diff), peak(&reference));
        let err = diff.iter().zip(&reference).fold(0.0f64, |e, (a, b)| e.max((a - b).abs())) / pr;
        println!(
            "m = {m} kg, V = {v} m/s: convective effect on the midspan deflection {pd:.4e} m (reference {pr:.4e} m, pointwise difference {err:.2e} of it), {:.3e} of the peak deflection {:.4e} m",
            pd / peak(&on.displacement),
            peak(&on.displacement)
        );
        assert!((pd / pr - 1.0).abs() < 0.02, "m = {m}, V = {v}: peak effect {pd:e} vs reference {pr:e}");
        err
    };
    let (e_big, e_small) = (effect(2000.0, 10.0), effect(500.0, 10.0));
    assert!((e_big / e_small - 4.0).abs() < 0.8, "pointwise error {e_big:e} (2000 kg) vs {e_small:e} (500 kg): not O(m)");
    assert!(e_small < 0.08);
    effect(500.0, 20.0);
}

/// On the eccentric path of a bending–torsion bridge (the lecture half car 1.5 m off the
/// centre line at 20 m/s, tyres without damping: only the wheel inertia terms act through the
/// vehicle's DOFs, so the carrier's convective terms are zero) switching the terms off changes
/// nothing; with a contact mass they act and stay small (printed).
#[test]
fn convective_terms_on_an_eccentric_torsion_crossing() {
    let beam = BeamSpec::uniform_spans(&[L], 20, EI, MB).with_uniform_torsion(1.24e10, 1.87e5);
    let on = run(&case(beam.clone(), lecture_half_car(), 20.0, 1.5, true, 1e-3));
    let off = run(&case(beam.clone(), lecture_half_car(), 20.0, 1.5, false, 1e-3));
    assert_eq!(on.displacement, off.displacement, "tyre springs alone have no convective terms");
    let on = run(&case(beam.clone(), VehicleSpec::MovingMass { mass: 4000.0 }, 20.0, 1.5, true, 1e-3));
    let off = run(&case(beam, VehicleSpec::MovingMass { mass: 4000.0 }, 20.0, 1.5, false, 1e-3));
    let dw = on.displacement.iter().zip(&off.displacement).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let dt = on.twist.iter().zip(&off.twist).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let (pw, pt) = (peak(&on.displacement), peak(&on.twist));
    println!("eccentric moving mass: convective effect {:.3e} of the kerb deflection, {:.3e} of the twist", dw / pw, dt / pt);
    assert!(dw > 0.0 && dt > 0.0);
    assert!(dw < 1e-2 * pw && dt < 1e-2 * pt);
}
