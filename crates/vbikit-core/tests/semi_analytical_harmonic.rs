//! The closed-form harmonic roughness integrals of the semi-analytical solver
//! (`semi_analytical/harmonic.rs`): the same answer as the first-order hold as dt -> 0; at a
//! coarse step, where the sampled road is visibly wrong, still the answer of a fine-step
//! Newmark run; and a single harmonic under a quarter car (time-invariant: no bridge) at its
//! textbook steady-state amplitude.

use nalgebra::{DMatrix, DVector};
use serde_json::json;
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::semi_analytical::{RoughnessIntegrals, SemiAnalyticalSpec};
use vbikit_core::simulation::{BridgeSpec, SimulationResult, SimulationSpec, Solver, StructureForm, VehicleRunSpec};
use vbikit_core::structure::{BeamSpec, Damping};
use vbikit_core::vehicle::flexible_body::tata_3516c;
use vbikit_core::vehicle::VehicleSpec;

fn semi(r: RoughnessIntegrals) -> Solver {
    Solver::SemiAnalytical(SemiAnalyticalSpec { roughness_integrals: r, ..Default::default() })
}
const CLOSED: RoughnessIntegrals = RoughnessIntegrals::ClosedForm;
const FOH: RoughnessIntegrals = RoughnessIntegrals::FirstOrderHold;

fn run(spec: &SimulationSpec) -> SimulationResult {
    vbikit_core::simulate(spec, &mut |_, _| true).expect("run")
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The dynamic contact forces `F - W` (n_t x n_w).
fn dynamic_force(r: &SimulationResult) -> Vec<f64> {
    let n_w = r.static_wheel_load.len();
    r.contact_force.iter().enumerate().map(|(i, f)| f - r.static_wheel_load[i % n_w]).collect()
}

/// max |a - reference| over a's times (the reference's step divides a's), relative to the
/// reference's peak.
fn rel_error(a: &[f64], a_steps: usize, reference: &[f64], ref_steps: usize, n_c: usize) -> f64 {
    let stride = ref_steps / a_steps;
    let e = (0..=a_steps).fold(0.0f64, |e, i| (0..n_c).fold(e, |e, c| e.max((a[i * n_c + c] - reference[i * stride * n_c + c]).abs())));
    e / peak(reference)
}

/// The TATA 3516C truck at 60 km/h over the parametric 20 m bridge (4 bending modes) on an
/// ISO 8608 class C road of 200 exact harmonics (0.011-2.83 cycle/m: wavelengths down to
/// 0.35 m, 0.021 s at this speed), 2.4 s (approach, crossing, part of the free vibration).
fn tata_on_a_harmonic_road(solver: Solver, dt: f64) -> SimulationSpec {
    tata_on(solver, dt, json!({}))
}

/// The same with the road's band (or other synthesis fields) replaced by `extra`.
fn tata_on(solver: Solver, dt: f64, extra: serde_json::Value) -> SimulationSpec {
    let mut beam = BeamSpec::uniform_spans(&[20.0], 20, 3.7e10, 11150.0);
    beam.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    let mut road = json!({
        "type": "iso8608", "class": "C", "n_harmonics": 200, "method": "harmonic_exact",
        "x_start": -20.0, "length": 80.0, "seed": 7
    });
    for (key, v) in extra.as_object().unwrap() {
        road[key] = v.clone();
    }
    let road: ProfileSpec = serde_json::from_value(road).unwrap();
    SimulationSpec {
        profiles: vec![road],
        duration: Some(2.4),
        solver,
        ..SimulationSpec::new(
            Some(BridgeSpec { form: StructureForm::Modal { n_modes: 4 }, ..BridgeSpec::fe(beam) }),
            vec![VehicleRunSpec { approach_length: 1.0, ..VehicleRunSpec::at_speed(VehicleSpec::FlexibleTruck(tata_3516c()), 60.0 / 3.6) }],
            dt,
        )
    }
}

#[test]
fn the_closed_form_is_the_first_order_hold_as_dt_goes_to_zero() {
    let dts = [2.4 / 960.0, 2.4 / 1920.0, 2.4 / 3840.0];
    let mut diffs = Vec::new();
    for &dt in &dts {
        let (c, f) = (run(&tata_on_a_harmonic_road(semi(CLOSED), dt)), run(&tata_on_a_harmonic_road(semi(FOH), dt)));
        let n = c.time.len() - 1;
        let d = rel_error(&f.displacement, n, &c.displacement, n, 1);
        let df = rel_error(&dynamic_force(&f), n, &dynamic_force(&c), n, 2);
        println!("dt = {dt:.2e}: first-order hold vs closed form, midspan {d:.3e}, dynamic contact force {df:.3e} of peak");
        diffs.push((d, df));
    }
    // Both converge to one answer. The difference falls at least like dt: the first-order
    // hold smears the road's velocity input, which jumps at the start from rest (t = 0), over
    // its first step (an O(dt) impulse that the truck carries onto the bridge), and is
    // otherwise O(dt^2): the observed orders lie between 1 and 2.
    for w in diffs.windows(2) {
        let (o, of) = ((w[0].0 / w[1].0).log2(), (w[0].1 / w[1].1).log2());
        println!("orders of the difference: midspan {o:.2}, contact force {of:.2}");
        assert!(o > 0.9 && of > 0.9, "{o} {of}");
    }
    assert!(diffs[2].0 < 2e-4 && diffs[2].1 < 2e-4, "{:?}", diffs[2]);
}

#[test]
fn at_a_coarse_step_the_closed_form_still_agrees_with_fine_newmark() {
    // The short waves of the class C road alone (0.3-2.83 cycle/m: 0.35-3.3 m, 0.021-0.2 s
    // at 60 km/h), which a step has to resolve when the road is sampled; 8 m of approach
    // (0.48 s with no wheel on the deck: the time-invariant system).
    let short = json!({"n_min": 0.3, "n_max": 2.83});
    let case = |solver, dt| {
        let mut s = tata_on(solver, dt, short.clone());
        s.vehicles[0].approach_length = 8.0;
        s
    };
    let fine = 2.4 / 96000.0;
    let reference = run(&case(Solver::Newmark, fine));
    let (nr, fr) = (reference.time.len() - 1, dynamic_force(&reference));
    let approach_steps = |dt: f64| (0.47 / dt) as usize;
    let fr_approach = &fr[..2 * (approach_steps(fine) + 1)];
    println!("reference: Newmark at dt = {fine:.1e} s, peak midspan {:.4e} m, peak dynamic contact force {:.4e} N", peak(&reference.displacement), peak(&fr));
    let mut table = Vec::new();
    for dt in [0.01, 0.005] {
        let mut row = vec![];
        for (name, solver) in [("closed form", semi(CLOSED)), ("first-order hold", semi(FOH)), ("Newmark", Solver::Newmark)] {
            let r = run(&case(solver, dt));
            let n = r.time.len() - 1;
            let fd = dynamic_force(&r);
            let (d, f) = (rel_error(&r.displacement, n, &reference.displacement, nr, 1), rel_error(&fd, n, &fr, nr, 2));
            let na = approach_steps(dt);
            let fa = rel_error(&fd[..2 * (na + 1)], na, fr_approach, na * (nr / n), 2);
            println!("dt = {dt}: {name:>16}: midspan {:.3}%, dynamic contact force {:.3}% (on the approach {:.4}%) of peak", 100.0 * d, 100.0 * f, 100.0 * fa);
            row.push((d, f, fa));
        }
        table.push(row);
    }
    // dt = 0.01 s is about half the period of the shortest wave. On the approach the system
    // is time-invariant: in closed form exact (the reference's own error is left), sampled
    // visibly wrong. On the deck the closed form keeps only the O(dt^2) of the frozen
    // matrices, which the short waves do not raise.
    let (closed, foh) = (table[0][0], table[0][1]);
    assert!(closed.2 < 1e-4 && foh.2 > 0.01, "approach: {closed:?} vs {foh:?}");
    assert!(closed.0 < 1e-3 && closed.1 < 1e-3, "{closed:?}");
    assert!(closed.0 < 0.1 * foh.0 && closed.1 < 0.1 * foh.1, "{closed:?} vs {foh:?}");
}

/// Least-squares fit of `c0 + a cos(w t) + b sin(w t)` to `(t, z)`: the amplitude `|a + i b|`.
fn harmonic_amplitude(t: &[f64], z: &[f64], w: f64) -> f64 {
    let a = DMatrix::from_fn(t.len(), 3, |i, j| [1.0, (w * t[i]).cos(), (w * t[i]).sin()][j]);
    let x = (a.transpose() * &a).lu().solve(&(a.transpose() * DVector::from_column_slice(z))).unwrap();
    x[1].hypot(x[2])
}

#[test]
fn a_single_harmonic_under_a_quarter_car_has_its_textbook_amplitude() {
    // The VBI lecture's quarter car (m = 1e4 kg, c = 2000 N s/m, k = 1e4 N/m: w_n = 1 rad/s,
    // zeta = 0.1) at 10 m/s on one harmonic of 0.02 cycle/m (w = 1.2566 rad/s, a 5 s period),
    // no bridge: the system is time-invariant. Steady state (the transient has decayed by
    // e^-10 after 100 s): |z| = A |k + i c w| / |k - m w^2 + i c w|.
    let (m, c, k, v) = (1e4, 2000.0, 1e4, 10.0);
    let road = json!({"type": "iso8608", "gd_n0": 1e-4, "n_min": 0.0199, "n_max": 0.0201, "n_harmonics": 1,
                      "method": "harmonic_exact", "x_start": -10.0, "length": 2100.0, "seed": 3});
    let profile: ProfileSpec = serde_json::from_value(road).unwrap();
    let built = Profile::from_spec(&profile, "profiles[0]").unwrap();
    let h = built.harmonic_parts()[0].clone();
    let (amp, w) = (h.amp[0], 2.0 * std::f64::consts::PI * h.freq[0] * v);
    let textbook = amp * (k * k + (c * w).powi(2)).sqrt() / ((k - m * w * w).powi(2) + (c * w).powi(2)).sqrt();
    let spec = |dt: f64, r| SimulationSpec {
        profiles: vec![profile.clone()],
        duration: Some(200.0),
        solver: semi(r),
        ..SimulationSpec::new(
            None,
            vec![VehicleRunSpec::at_speed(serde_json::from_value(json!({"type": "quarter_car_1", "mass": m, "stiffness": k, "damping": c})).unwrap(), v)],
            dt,
        )
    };
    for dt in [1.0, 0.25] {
        for (name, r) in [("closed form", CLOSED), ("first-order hold", FOH)] {
            let res = run(&spec(dt, r));
            let z = &res.vehicles[0].displacement;
            let from = res.time.iter().position(|&t| t >= 100.0).unwrap();
            let got = harmonic_amplitude(&res.time[from..], &z[from..], w);
            let e = (got - textbook).abs() / textbook;
            println!(
                "dt = {dt} s ({:.0} steps per period), {name}: amplitude {got:.6e} m, textbook {textbook:.6e} m, error {e:.2e}",
                2.0 * std::f64::consts::PI / w / dt
            );
            if r == CLOSED {
                assert!(e < 1e-4, "{e}");
            } else if dt == 1.0 {
                assert!(e > 1e-2, "the sampled road at 5 steps per period should be off: {e}");
            }
        }
    }
}

#[test]
fn the_exact_deck_roughness_keeps_its_parabolic_mean_and_its_harmonics() {
    // The paper's non-homogeneous deck (eq 12 random part + eq A.2 mean, h0 = 5 mm over 20 m)
    // with the exact harmonic sum: the mean is added beside the harmonics, which stay exact.
    let deck = |h0: f64| {
        let spec: ProfileSpec = serde_json::from_value(json!({"type": "deck_roughness", "s_omega0": 16e-6, "h0": h0, "length": 20.0,
                                                             "x_start": 0.0, "n_harmonics": 50, "method": "harmonic_exact", "seed": 2}))
        .unwrap();
        Profile::from_spec(&spec, "profiles[0]").unwrap()
    };
    let (with, without) = (deck(0.005), deck(0.0));
    assert_eq!(with.harmonic_parts().len(), 1);
    assert_eq!(with.harmonic_parts()[0], without.harmonic_parts()[0]);
    for x in [0.0, 3.7, 10.0, 19.2, 20.0] {
        let (a, b, m) = (with.eval(x), without.eval(x), with.eval_without_harmonics(x));
        let mean = 4.0 * 0.005 / 400.0 * x * (20.0 - x);
        assert!((a[0] - b[0] - mean).abs() < 1e-15 && (m[0] - mean).abs() < 1e-15, "x = {x}");
        assert!((a[1] - b[1] - 4.0 * 0.005 / 400.0 * (20.0 - 2.0 * x)).abs() < 1e-15);
    }
}
