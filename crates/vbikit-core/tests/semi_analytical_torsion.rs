//! The semi-analytical solver on bending–torsion bridges described on the bridge (the beam's
//! GJ and I_b, `form = bending_torsion_modal` or `modal`), against our Newmark runs of the same
//! spec: the paper's validation bridge with an eccentric vehicle (midspan deflection, twist and
//! a deck point off the centre line), the observed order of convergence, the lowest-modes
//! form, and the deprecated `solver.torsion` alias.

use vbikit_core::semi_analytical::{SemiAnalyticalSpec, TorsionSpec};
use vbikit_core::simulation::{BridgeSpec, OutputSpec, SimulationResult, SimulationSpec, Solver, StructureForm, VehicleRunSpec};
use vbikit_core::structure::{BeamSpec, Damping};
use vbikit_core::vehicle::flexible_body::{tata_3516c, validation_two_axle};
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::CoreError;

fn semi() -> Solver {
    Solver::SemiAnalytical(SemiAnalyticalSpec::default())
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    vbikit_core::simulate(spec, &mut |_, _| true).expect("run")
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Largest difference of column `c` of two `n_t x n_c` histories sampled at the same times.
fn column_diff(a: &[f64], b: &[f64], n_c: usize, c: usize) -> f64 {
    a.iter().skip(c).step_by(n_c).zip(b.iter().skip(c).step_by(n_c)).fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
}

fn column_peak(a: &[f64], n_c: usize, c: usize) -> f64 {
    peak(&a.iter().skip(c).step_by(n_c).copied().collect::<Vec<_>>())
}

/// The paper's validation bridge (section 4.1) as printed with its torsion: L = 16.764 m,
/// m = 1.08e4 kg/m, EI = GJ = 2.48e12 N m^2, I_b = 1.87e5 kg m^2/m (84.7 Hz in bending,
/// 108.6 Hz in torsion: the printed EI is likely a misprint; run as printed). Damping is not
/// printed: 2% in bending modes 1 and 2 (assumed), the one Rayleigh law damps the twist too.
fn validation_torsion_beam(n_el: usize) -> BeamSpec {
    let mut b = BeamSpec::uniform_spans(&[16.764], n_el, 2.48e12, 1.08e4).with_uniform_torsion(2.48e12, 1.87e5);
    b.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    b
}

/// The parametric bridge (section 4.2): L = 20 m, m = 11.15e3 kg/m, EI = 3.7e10,
/// GJ = 1.695e10; I_b is not printed: m b^2 / 12 with the 8.6 m deck (assumed).
fn parametric_torsion_beam(n_el: usize) -> BeamSpec {
    let mut b = BeamSpec::uniform_spans(&[20.0], n_el, 3.7e10, 11150.0).with_uniform_torsion(1.695e10, 11150.0 * 8.6 * 8.6 / 12.0);
    b.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    b
}

/// Outputs: midspan on the centre line and the deck point (L/4, -2 m) (a girder line).
fn case(vehicle: VehicleSpec, beam: BeamSpec, form: StructureForm, speed: f64, lateral: f64, dt: f64, solver: Solver) -> SimulationSpec {
    let l = beam.length();
    SimulationSpec {
        outputs: OutputSpec { positions: Some(vec![0.5 * l, 0.25 * l]), lateral_positions: Some(vec![0.0, -2.0]), ..OutputSpec::default() },
        solver,
        ..SimulationSpec::new(
            Some(BridgeSpec { form, ..BridgeSpec::fe(beam) }),
            vec![VehicleRunSpec { approach_length: 1.0, lateral_position: lateral, ..VehicleRunSpec::at_speed(vehicle, speed) }],
            dt,
        )
    }
}

#[test]
fn validation_bridge_with_an_eccentric_vehicle_matches_newmark() {
    let form = StructureForm::BendingTorsionModal { bending_modes: 6, torsion_modes: 4 };
    let spec = |solver, dt| {
        let mut s = case(VehicleSpec::FlexibleTruck(validation_two_axle()), validation_torsion_beam(40), form, 15.0, 1.0, dt, solver);
        s.duration = Some(1.5);
        s
    };
    let (n, s) = (run(&spec(Solver::Newmark, 0.005)), run(&spec(semi(), 0.005)));
    assert_eq!(s.twist.len(), n.twist.len());
    let wt = (std::f64::consts::PI / 16.764) * (2.48e12f64 / 1.87e5).sqrt() / (2.0 * std::f64::consts::PI);
    println!("validation bridge, first torsion mode {wt:.1} Hz; dt = 0.005 s, vehicle 1 m off the centre line:");
    for (name, a, b, c) in [
        ("midspan deflection", &n.displacement, &s.displacement, 0),
        ("deck point (L/4, -2 m)", &n.displacement, &s.displacement, 1),
        ("midspan twist", &n.twist, &s.twist, 0),
    ] {
        let (pn, ps) = (column_peak(a, 2, c), column_peak(b, 2, c));
        println!("  {name}: peak Newmark {pn:.6e}, semi-analytical {ps:.6e}, difference {:.3}% of peak", 100.0 * (ps - pn).abs() / pn);
        assert!((ps - pn).abs() < 0.005 * pn, "{name}: {pn} vs {ps}");
    }
    // Converged, the two solvers give one answer (histories, not only peaks).
    let small = 2.5e-4;
    let (n, s) = (run(&spec(Solver::Newmark, small)), run(&spec(semi(), small)));
    for (name, a, b, c) in
        [("midspan", &n.displacement, &s.displacement, 0), ("(L/4, -2 m)", &n.displacement, &s.displacement, 1), ("twist", &n.twist, &s.twist, 0)]
    {
        let d = column_diff(a, b, 2, c) / column_peak(a, 2, c);
        println!("  dt = {small}: {name} histories differ by {d:.2e} of peak");
        assert!(d < 2e-3, "{name}: {d}");
    }
}

/// max |column c of a - column c of reference| over a's times (the reference is finer).
fn history_error(a: &[f64], reference: &[f64], n_a: usize, n_ref: usize, n_c: usize, c: usize) -> f64 {
    let stride = (n_ref - 1) / (n_a - 1);
    (0..n_a).fold(0.0f64, |e, i| e.max((a[i * n_c + c] - reference[i * stride * n_c + c]).abs()))
}

#[test]
fn second_order_convergence_with_the_bridges_torsion() {
    let form = StructureForm::BendingTorsionModal { bending_modes: 4, torsion_modes: 3 };
    let spec = |dt| {
        let mut s = case(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_torsion_beam(20), form, 60.0 / 3.6, 1.0, dt, semi());
        s.duration = Some(0.96);
        s
    };
    let reference = run(&spec(0.96 / 7680.0));
    let dts = [0.96 / 240.0, 0.96 / 480.0, 0.96 / 960.0];
    let runs: Vec<SimulationResult> = dts.iter().map(|&dt| run(&spec(dt))).collect();
    for (name, pick) in [("deck point (L/4, -2 m)", 0usize), ("midspan twist", 1)] {
        let errs: Vec<f64> = runs
            .iter()
            .map(|r| {
                let (a, b) = if pick == 0 { (&r.displacement, &reference.displacement) } else { (&r.twist, &reference.twist) };
                history_error(a, b, r.time.len(), reference.time.len(), 2, 1 - pick)
            })
            .collect();
        let orders: Vec<f64> = errs.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
        println!("{name}: errors {errs:?}, observed orders {orders:.3?}");
        for o in &orders {
            assert!((1.8..2.3).contains(o), "{name}: observed order {o}");
        }
    }
}

#[test]
fn the_lowest_modes_form_is_newmarks_lowest_modes() {
    // Modal(4) of the parametric torsion beam: bending 7.15, 28.6 Hz and torsion 12.4, 24.8 Hz
    // are the lowest four (the FE modal form's "lowest modes of the whole beam").
    let spec = |solver, dt| {
        let mut s = case(VehicleSpec::FlexibleTruck(tata_3516c()), parametric_torsion_beam(40), StructureForm::Modal { n_modes: 4 }, 15.0, 1.0, dt, solver);
        s.duration = Some(2.0);
        s
    };
    let (n, s) = (run(&spec(Solver::Newmark, 2.5e-4)), run(&spec(semi(), 2.5e-4)));
    let d = column_diff(&n.displacement, &s.displacement, 2, 1) / column_peak(&n.displacement, 2, 1);
    let dt = column_diff(&n.twist, &s.twist, 2, 0) / column_peak(&n.twist, 2, 0);
    println!("Modal(4) on the torsion beam, dt = 2.5e-4: deck point {d:.2e}, twist {dt:.2e} of peak");
    assert!(d < 2e-3 && dt < 2e-3, "{d} {dt}");
}

fn refused(spec: &SimulationSpec) -> (String, String) {
    match vbikit_core::simulate::validate(spec) {
        Err(CoreError::Config { field, rule, .. }) => (field, rule),
        other => panic!("expected a config error, got {other:?}"),
    }
}

#[test]
fn the_deprecated_alias_equals_the_bridges_torsion_and_is_refused_beside_it() {
    let beam = parametric_torsion_beam(20);
    let ib = 11150.0 * 8.6 * 8.6 / 12.0;
    let alias = TorsionSpec { torsional_rigidity: 1.695e10, polar_inertia: ib, n_modes: 3, damping_ratio: 0.0 };
    let with_alias = |beam: BeamSpec| {
        let mut s = case(VehicleSpec::FlexibleTruck(tata_3516c()), beam, StructureForm::Modal { n_modes: 4 }, 15.0, 1.0, 2e-3, semi());
        s.solver = Solver::SemiAnalytical(SemiAnalyticalSpec { torsion: Some(alias.clone()), ..Default::default() });
        s
    };
    let (field, rule) = refused(&with_alias(beam.clone()));
    assert_eq!(field, "solver.torsion");
    assert!(rule.contains("give the torsion once"), "{rule}");
    // Undamped, the alias on a bending beam is the bridge's torsion with no damping.
    let mut undamped = beam.clone();
    undamped.damping = Damping::None;
    let mut bending = undamped.clone();
    bending.torsional_stiffness = None;
    bending.polar_mass_per_length = None;
    let a = run(&with_alias(bending));
    let b = run(&case(
        VehicleSpec::FlexibleTruck(tata_3516c()),
        undamped,
        StructureForm::BendingTorsionModal { bending_modes: 4, torsion_modes: 3 },
        15.0,
        1.0,
        2e-3,
        semi(),
    ));
    let d = column_diff(&a.displacement, &b.displacement, 2, 1) / column_peak(&b.displacement, 2, 1);
    assert!(d < 1e-12, "{d}");
    // A non-uniform torsional rigidity is outside the closed-form modes.
    let mut s = case(VehicleSpec::FlexibleTruck(tata_3516c()), beam, StructureForm::Modal { n_modes: 4 }, 15.0, 1.0, 2e-3, semi());
    s.bridge.as_mut().unwrap().beam.torsional_stiffness.as_mut().unwrap()[3] *= 2.0;
    assert_eq!(refused(&s).0, "bridge.beam.torsional_stiffness[3]");
}
