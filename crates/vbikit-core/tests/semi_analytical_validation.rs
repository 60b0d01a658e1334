//! The semi-analytical solver against independent references: the Van Loan exponential, the
//! closed-form moving force, our Newmark runs (the paper's validation case at dt = 0.005 s,
//! and both converged), its observed order of convergence, torsion symmetry, and the cases it
//! refuses.

use nalgebra::{DMatrix, DVector};
use serde_json::json;
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::semi_analytical::propagate::{propagate_expm, Decomposition};
use vbikit_core::semi_analytical::{SemiAnalyticalSpec, TorsionSpec};
use vbikit_core::simulation::{BridgeSpec, SimulationResult, SimulationSpec, Solver, StructureForm, VehicleRunSpec};
use vbikit_core::structure::{BeamSpec, Damping};
use vbikit_core::vehicle::flexible_body::{tata_3516c, validation_two_axle};
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::CoreError;

fn run_spec(
    vehicle: VehicleSpec,
    beam: BeamSpec,
    n_modes: usize,
    speed: f64,
    lateral: f64,
    profiles: Vec<ProfileSpec>,
    dt: f64,
    solver: Solver,
) -> SimulationSpec {
    SimulationSpec {
        profiles,
        solver,
        ..SimulationSpec::new(
            Some(BridgeSpec { form: StructureForm::Modal { n_modes }, ..BridgeSpec::fe(beam) }),
            vec![VehicleRunSpec { approach_length: 1.0, lateral_position: lateral, ..VehicleRunSpec::at_speed(vehicle, speed) }],
            dt,
        )
    }
}

fn semi(torsion: Option<TorsionSpec>) -> Solver {
    Solver::SemiAnalytical(SemiAnalyticalSpec { torsion, ..Default::default() })
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    vbikit_core::simulate(spec, &mut |_, _| true).expect("run")
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The paper's validation bridge (section 4.1) as printed: L = 16.764 m, m = 1.08e4 kg/m,
/// EI = 2.48e12 N m^2 (84.7 Hz fundamental: likely a misprint, run as printed). Damping is
/// not printed: 2% in modes 1 and 2 (assumed).
fn validation_beam(n_el: usize) -> BeamSpec {
    let mut b = BeamSpec::uniform_spans(&[16.764], n_el, 2.48e12, 1.08e4);
    b.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    b
}

/// The paper's parametric bridge (section 4.2): L = 20 m, m = 11.15e3 kg/m, EI = 3.7e10.
fn parametric_beam(n_el: usize) -> BeamSpec {
    let mut b = BeamSpec::uniform_spans(&[20.0], n_el, 3.7e10, 11150.0);
    b.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    b
}

/// GJ = 1.695e10 N m^2 (section 4.2); I_b is not printed: m b^2 / 12 with the 8.6 m deck
/// (6.87e4 kg m^2/m, assumed); 2% damping (assumed).
fn parametric_torsion(n_modes: usize) -> TorsionSpec {
    TorsionSpec { torsional_rigidity: 1.695e10, polar_inertia: 11150.0 * 8.6 * 8.6 / 12.0, n_modes, damping_ratio: 0.02 }
}

fn bump() -> ProfileSpec {
    serde_json::from_value(json!({"type": "bump", "start": 5.0, "length": 2.0, "height": 0.01})).unwrap()
}

#[test]
fn eigen_propagation_equals_the_van_loan_exponential() {
    // A damped 3-DOF chain with a non-symmetric (convective-like) stiffness term.
    let m_inv = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0 / 2.0, 1.0, 1.0 / 3.0]));
    let c = DMatrix::from_row_slice(3, 3, &[3.0, -1.0, 0.0, -1.0, 2.0, -0.5, 0.0, -0.5, 0.7]);
    let k = DMatrix::from_row_slice(3, 3, &[400.0, -150.0, 0.0, -150.0, 300.0, -90.0, 10.0, -90.0, 250.0]);
    let mut a = DMatrix::zeros(6, 6);
    a.view_mut((0, 0), (3, 3)).copy_from(&(&m_inv * c));
    a.view_mut((0, 3), (3, 3)).copy_from(&(&m_inv * k));
    for i in 0..3 {
        a[(3 + i, i)] = -1.0;
    }
    let p0 = DVector::from_vec(vec![0.1, -0.2, 0.3, 0.01, 0.02, -0.03]);
    let f0 = DVector::from_vec(vec![1.0, 0.5, -2.0, 0.0, 0.0, 0.0]);
    let f1 = DVector::from_vec(vec![-1.0, 0.7, 1.0, 0.0, 0.0, 0.0]);
    let dec = Decomposition::new(&a).expect("well-conditioned");
    for h in [1e-4, 1e-2, 0.3] {
        let x = dec.propagate(&dec.factors(h), &p0, &f0, &f1);
        let y = propagate_expm(&a, h, &p0, &f0, &f1);
        let err = (&x - &y).amax() / y.amax();
        assert!(err < 1e-11, "h = {h}: {err}");
    }
}

/// Fryba's modal series for a force P crossing a simply supported beam from rest, midspan.
fn fryba_midspan(t: f64, p: f64, v: f64, l: f64, ei: f64, m: f64) -> f64 {
    let mut w = 0.0;
    for n in 1..=8 {
        let nf = n as f64;
        let wn = (nf * std::f64::consts::PI / l).powi(2) * (ei / m).sqrt();
        let big = nf * std::f64::consts::PI * v / l;
        w += 2.0 * p / (m * l) / (wn * wn - big * big) * ((big * t).sin() - big / wn * (wn * t).sin()) * (nf * std::f64::consts::FRAC_PI_2).sin();
    }
    -w
}

#[test]
fn moving_force_matches_the_closed_form() {
    let (p, v, l, ei, m) = (1e5, 30.0, 20.0, 3.7e10, 11150.0);
    let beam = BeamSpec::uniform_spans(&[l], 20, ei, m);
    let mut spec = run_spec(VehicleSpec::MovingForce { load: p }, beam, 8, v, 0.0, vec![], l / v / 400.0, semi(None));
    spec.vehicles[0].approach_length = 0.0;
    spec.duration = Some(l / v);
    let r = run(&spec);
    let exact: Vec<f64> = r.time.iter().map(|&t| fryba_midspan(t, p, v, l, ei, m)).collect();
    let err = r.displacement.iter().zip(&exact).fold(0.0f64, |e, (a, b)| e.max((a - b).abs())) / peak(&exact);
    println!("moving force vs Fryba (8 modes): {err:.2e} of peak");
    assert!(err < 1e-4, "{err}");
}

#[test]
fn validation_case_matches_newmark_at_the_papers_time_step() {
    let dt = 0.005;
    let v = 15.0; // not printed in the paper; assumed
    let case = |solver| {
        let mut s = run_spec(VehicleSpec::FlexibleTruck(validation_two_axle()), validation_beam(40), 6, v, 0.0, vec![], dt, solver);
        // The whole crossing (22.0 m at 15 m/s), a duration both time steps divide.
        s.duration = Some(1.5);
        s
    };
    let newmark = run(&case(Solver::Newmark));
    let sa = run(&case(semi(None)));
    let (pn, ps) = (peak(&newmark.displacement), peak(&sa.displacement));
    let f1 = (std::f64::consts::PI / 16.764).powi(2) * (2.48e12f64 / 1.08e4).sqrt() / (2.0 * std::f64::consts::PI);
    println!(
        "validation bridge f1 = {f1:.1} Hz; midspan peak at dt = {dt}: Newmark {pn:.6e} m, semi-analytical {ps:.6e} m, difference {:.3}%",
        100.0 * (ps - pn).abs() / pn
    );
    assert!((f1 - 84.7).abs() < 0.05);
    // The paper's criterion: the peaks agree.
    assert!((ps - pn).abs() < 0.005 * pn, "peaks {pn} vs {ps}");
    // Both converge to one answer at a small step (each has its own error at dt = 0.005 s).
    let small = 2.5e-4;
    let mut a = case(Solver::Newmark);
    a.time_step = small;
    let mut b = case(semi(None));
    b.time_step = small;
    let (na, sb) = (run(&a), run(&b));
    let d = na.displacement.iter().zip(&sb.displacement).fold(0.0f64, |e, (x, y)| e.max((x - y).abs())) / peak(&na.displacement);
    let dc = na.contact_force.iter().zip(&sb.contact_force).fold(0.0f64, |e, (x, y)| e.max((x - y).abs())) / peak(&na.contact_force);
    println!("dt = {small}: Newmark vs semi-analytical, midspan {:.2e}, contact force {:.2e} of peak", d, dc);
    assert!(d < 1e-3 && dc < 1e-3, "{d} {dc}");
    // At dt = 0.005 s the semi-analytical history is the closer one to the converged answer:
    // Newmark's error there comes from its period elongation of the 84.7 Hz mode (w dt = 2.7).
    let (en, es) = (history_error(&newmark, &sb) / pn, history_error(&sa, &sb) / pn);
    println!("history error at dt = {dt} against the converged run: Newmark {:.3}%, semi-analytical {:.3}% of peak", 100.0 * en, 100.0 * es);
    assert!(es < en, "semi-analytical {es} vs Newmark {en}");
}

#[test]
fn flexible_truck_on_a_rough_deck_matches_newmark_converged() {
    let profiles = vec![bump()];
    let case = |solver, dt| run_spec(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_beam(40), 5, 60.0 / 3.6, 0.0, profiles.clone(), dt, solver);
    let n = run(&case(Solver::Newmark, 2.5e-4));
    let s = run(&case(semi(None), 2.5e-4));
    let d = n.displacement.iter().zip(&s.displacement).fold(0.0f64, |e, (x, y)| e.max((x - y).abs())) / peak(&n.displacement);
    let dc = n.contact_force.iter().zip(&s.contact_force).fold(0.0f64, |e, (x, y)| e.max((x - y).abs())) / peak(&n.contact_force);
    let dv =
        n.vehicles[0].displacement.iter().zip(&s.vehicles[0].displacement).fold(0.0f64, |e, (x, y)| e.max((x - y).abs())) / peak(&n.vehicles[0].displacement);
    println!("TATA on the 20 m bridge over a bump, dt = 2.5e-4: midspan {d:.2e}, contact force {dc:.2e}, vehicle DOFs {dv:.2e}");
    assert!(d < 2e-3 && dc < 2e-3 && dv < 2e-3, "{d} {dc} {dv}");
}

/// max |midspan(dt) - midspan(reference)| over the common times.
fn history_error(a: &SimulationResult, reference: &SimulationResult) -> f64 {
    let stride = (reference.time.len() - 1) / (a.time.len() - 1);
    a.displacement.iter().enumerate().fold(0.0f64, |e, (i, x)| e.max((x - reference.displacement[i * stride]).abs()))
}

#[test]
fn second_order_convergence_as_dt_goes_to_zero() {
    let torsion = Some(parametric_torsion(3));
    let case = |dt| {
        let mut s = run_spec(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_beam(20), 5, 60.0 / 3.6, 1.0, vec![bump()], dt, semi(torsion.clone()));
        // A duration that every dt divides (0.96 s covers the bump and most of the crossing).
        s.duration = Some(0.96);
        s
    };
    let reference = run(&case(0.96 / 7680.0));
    let dts = [0.96 / 240.0, 0.96 / 480.0, 0.96 / 960.0];
    let errs: Vec<f64> = dts.iter().map(|&dt| history_error(&run(&case(dt)), &reference)).collect();
    let orders: Vec<f64> = errs.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    println!("errors {errs:?} (peak {:.3e}), observed orders {orders:?}", peak(&reference.displacement));
    for o in &orders {
        assert!((1.8..2.3).contains(o), "observed order {o}");
    }
}

#[test]
fn a_centred_truck_excites_no_torsion_and_offsets_mirror() {
    let case = |lateral: f64, torsion: Option<TorsionSpec>| {
        run(&run_spec(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_beam(20), 4, 15.0, lateral, vec![bump()], 2e-3, semi(torsion)))
    };
    let plain = case(0.0, None);
    let centred = case(0.0, Some(parametric_torsion(3)));
    let d = plain.contact_force.iter().zip(&centred.contact_force).fold(0.0f64, |e, (x, y)| e.max((x - y).abs()));
    assert!(d < 1e-9 * peak(&plain.contact_force), "centred wheel path with torsion differs by {d} N");
    let (left, right) = (case(1.0, Some(parametric_torsion(3))), case(-1.0, Some(parametric_torsion(3))));
    let m = left.contact_force.iter().zip(&right.contact_force).fold(0.0f64, |e, (x, y)| e.max((x - y).abs()));
    assert!(m < 1e-9 * peak(&left.contact_force), "left and right offsets differ by {m} N");
    // Off the centre line the wheels ride on the twisted deck: a softer path, more deflection.
    let (dl, dc) = (peak(&left.deflection_under_wheel), peak(&centred.deflection_under_wheel));
    println!("peak deflection under the wheels: centred {dc:.4e} m, 1 m off the centre line {dl:.4e} m");
    assert!(dl > dc);
}

#[test]
fn time_invariant_intervals_reuse_one_decomposition() {
    // Two seconds on the approach, then across: the approach steps are the time-invariant
    // system, decomposed once.
    let mut spec = run_spec(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_beam(20), 4, 15.0, 0.0, vec![], 0.01, semi(None));
    spec.vehicles[0].approach_length = 30.0;
    let model = vbikit_core::prepare(&spec).unwrap();
    let profiles = vec![Profile::from_spec(&ProfileSpec::Smooth, "profiles[0]").unwrap()];
    let (r, counts) = model.semi_analytical().unwrap().run_counted(&profiles, &mut |_, _| true).unwrap();
    println!("{counts:?} over {} steps", r.n_steps);
    assert!(counts.invariant >= 200, "{counts:?}");
    assert_eq!(counts.expm_fallback, 0);
    assert_eq!(counts.decompositions, 1 + counts.frozen);
}

fn refused(spec: &SimulationSpec) -> String {
    match vbikit_core::simulate::validate(spec) {
        Err(CoreError::Config { field, .. }) => field,
        other => panic!("expected a config error, got {other:?}"),
    }
}

#[test]
fn cases_outside_the_method_are_refused() {
    let base = || run_spec(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_beam(20), 4, 15.0, 0.0, vec![], 2e-3, semi(None));
    let mut s = base();
    s.bridge.as_mut().unwrap().form = StructureForm::Fe;
    assert_eq!(refused(&s), "bridge.form");
    let mut s = base();
    s.vehicles[0].vehicle = VehicleSpec::MovingMass { mass: 1e4 };
    assert_eq!(refused(&s), "vehicles[0].vehicle.wheels[0].contact_mass");
    let mut s = base();
    s.outputs.energy = true;
    assert_eq!(refused(&s), "outputs.energy");
    let mut s = base();
    s.bridge.as_mut().unwrap().beam.flexural_rigidity[3] *= 2.0;
    assert_eq!(refused(&s), "bridge.beam.flexural_rigidity[3]");
    let mut s = base();
    s.bridge.as_mut().unwrap().beam = BeamSpec::uniform_spans(&[10.0, 10.0], 10, 3.7e10, 11150.0);
    assert!(refused(&s).starts_with("bridge.beam.supports"));
    let mut s = base();
    s.solver = semi(Some(TorsionSpec { n_modes: 0, ..parametric_torsion(1) }));
    assert_eq!(refused(&s), "solver.torsion.n_modes");
    let mut s = base();
    s.bridge = None;
    s.solver = semi(Some(parametric_torsion(1)));
    assert_eq!(refused(&s), "solver.torsion");
    // The same spec through JSON: the solver tag and an unknown field.
    let mut j = serde_json::to_value(base()).unwrap();
    j["solver"] = json!({"type": "semi_analytical", "torsoin": null});
    assert!(serde_json::from_value::<SimulationSpec>(j).is_err());
}
