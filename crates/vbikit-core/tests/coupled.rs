//! The coupled solver through `vbikit_core::simulate`, against closed forms.

use vbikit_core::simulation::{BridgeSpec, Scheme, SimulationSpec, StructureForm, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::VehicleSpec;

const EI: f64 = 156e9;
const RHO_A: f64 = 3000.0;
const L: f64 = 100.0;

fn force_run(load: f64, speed: f64, direction: i32, entry_time: f64) -> VehicleRunSpec {
    VehicleRunSpec { entry_time, direction, ..VehicleRunSpec::at_speed(VehicleSpec::MovingForce { load }, speed) }
}

fn spec(vehicles: Vec<VehicleRunSpec>, dt: f64, duration: f64, form: StructureForm, scheme: Scheme) -> SimulationSpec {
    SimulationSpec {
        scheme,
        duration: Some(duration),
        ..SimulationSpec::new(Some(BridgeSpec { form, ..BridgeSpec::fe(BeamSpec::uniform_spans(&[L], 20, EI, RHO_A)) }), vehicles, dt)
    }
}

/// Fryba (1972) modal series for a force P crossing a simply supported beam from rest,
/// midspan, while the force is on the beam (upward positive, so negative).
fn fryba_midspan(t: f64, p: f64, v: f64) -> f64 {
    let mut w = 0.0;
    for n in 1..=60 {
        let nf = n as f64;
        let wn = (nf * std::f64::consts::PI / L).powi(2) * (EI / RHO_A).sqrt();
        let big = nf * std::f64::consts::PI * v / L;
        let q = 2.0 * p / (RHO_A * L) / (wn * wn - big * big) * ((big * t).sin() - big / wn * (wn * t).sin());
        w += q * (nf * std::f64::consts::FRAC_PI_2).sin();
    }
    -w
}

#[test]
fn moving_force_matches_fryba_fe_and_modal() {
    let (p, v) = (100e3, 60.0);
    let t_exit = L / v;
    for form in [StructureForm::Fe, StructureForm::Modal { n_modes: 12 }] {
        let r = vbikit_core::simulate(&spec(vec![force_run(p, v, 1, 0.0)], t_exit / 2000.0, t_exit, form, Scheme::default()), &mut |_, _| true).unwrap();
        let exact: Vec<f64> = r.time.iter().map(|&t| fryba_midspan(t, p, v)).collect();
        let peak = exact.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err = r.displacement.iter().zip(&exact).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 0.01 * peak, "{form:?}: error {err} vs peak {peak}");
    }
}

#[test]
fn opposite_forces_superpose() {
    let a = force_run(100e3, 20.0, 1, 0.0);
    let b = force_run(60e3, 15.0, -1, 1.3);
    let run = |v: Vec<VehicleRunSpec>| vbikit_core::simulate(&spec(v, 2e-3, 8.0, StructureForm::Fe, Scheme::default()), &mut |_, _| true).unwrap().displacement;
    let (both, ra, rb) = (run(vec![a.clone(), b.clone()]), run(vec![a]), run(vec![b]));
    let peak = both.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..both.len() {
        assert!((both[i] - ra[i] - rb[i]).abs() < 1e-9 * peak);
    }
}

#[test]
fn central_difference_above_its_limit_is_refused() {
    let e = vbikit_core::simulate(&spec(vec![force_run(1e5, 10.0, 1, 0.0)], 1e-2, 1.0, StructureForm::Fe, Scheme::CentralDifference), &mut |_, _| true)
        .unwrap_err();
    let text = e.to_string();
    assert!(text.contains("time_step") && text.contains("stability limit"), "{text}");
}
