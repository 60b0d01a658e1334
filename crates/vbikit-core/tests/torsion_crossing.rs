//! Vehicles crossing a bending–torsion bridge off its centre line: a centred vehicle excites
//! no twist, left and right paths mirror, the quasi-static response at a kerb point against
//! the closed form, FE against the modal form, outputs at lateral points, and the energy
//! balance of an undamped eccentric crossing.

use vbikit_core::simulate;
use vbikit_core::simulation::{BridgeSpec, OutputSpec, SimulationResult, SimulationSpec, StructureForm, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::vehicle::VehicleSpec;

// A 20 m span with the seed's m_b and I_b and a tenth of its (misprinted) EI, GJ = EI / 2:
// first bending mode 5.95 Hz, first torsion mode 6.44 Hz.
const L: f64 = 20.0;
const EI: f64 = 2.48e10;
const GJ: f64 = 1.24e10;
const MB: f64 = 1.08e4;
const IB: f64 = 1.87e5;

fn bridge(form: StructureForm) -> BridgeSpec {
    BridgeSpec { form, ..BridgeSpec::fe(BeamSpec::uniform_spans(&[L], 20, EI, MB).with_uniform_torsion(GJ, IB)) }
}

fn run_spec(vehicle: VehicleSpec, speed: f64, lateral: f64) -> VehicleRunSpec {
    VehicleRunSpec { lateral_position: lateral, ..VehicleRunSpec::at_speed(vehicle, speed) }
}

fn case(bridge: BridgeSpec, vehicle: VehicleRunSpec, positions: Vec<f64>, lateral: Vec<f64>) -> SimulationSpec {
    SimulationSpec {
        outputs: OutputSpec { positions: Some(positions), lateral_positions: Some(lateral), ..OutputSpec::default() },
        ..SimulationSpec::new(Some(bridge), vec![vehicle], 1e-3)
    }
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    simulate(spec, &mut |_, _| true).unwrap()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn a_centred_vehicle_excites_no_twist() {
    let r = run(&case(bridge(StructureForm::Fe), run_spec(lecture_half_car(), 15.0, 0.0), vec![0.5 * L, 0.25 * L], vec![0.0, 2.0]));
    assert!(!r.twist.is_empty());
    assert!(r.twist.iter().all(|&t| t == 0.0), "twist {}", peak(&r.twist));
    // The same crossing on the beam without torsion: the same bending response.
    let mut plain = bridge(StructureForm::Fe);
    plain.beam = plain.beam.bending_part();
    let p = run(&case(plain, run_spec(lecture_half_car(), 15.0, 0.0), vec![0.5 * L, 0.25 * L], vec![0.0, 0.0]));
    assert!(p.twist.is_empty());
    let d = max_diff(&r.displacement, &p.displacement);
    assert!(d <= 1e-10 * peak(&p.displacement), "centred torsion bridge vs bending beam: {d:e} of {:e}", peak(&p.displacement));
}

#[test]
fn left_and_right_paths_mirror() {
    let e = 1.5;
    let pos = vec![0.5 * L, 0.3 * L];
    let left = run(&case(bridge(StructureForm::Fe), run_spec(lecture_half_car(), 15.0, e), pos.clone(), vec![0.0, 0.0]));
    let right = run(&case(bridge(StructureForm::Fe), run_spec(lecture_half_car(), 15.0, -e), pos, vec![0.0, 0.0]));
    let (pw, pt) = (peak(&left.displacement), peak(&left.twist));
    assert!(pt > 0.0);
    let dw = max_diff(&left.displacement, &right.displacement);
    let neg: Vec<f64> = right.twist.iter().map(|t| -t).collect();
    let dt = max_diff(&left.twist, &neg);
    assert!(dw <= 1e-12 * pw, "centre-line deflection differs by {dw:e} of {pw:e}");
    assert!(dt <= 1e-12 * pt, "twist not antisymmetric: {dt:e} of {pt:e}");
    assert!(max_diff(&left.contact_force, &right.contact_force) <= 1e-9 * peak(&left.contact_force));
}

/// The quasi-static response at the loaded kerb point `(x_o, e)` of a moving force at `e`:
/// `-P (G_b(x_o, a) + e^2 G_T(x_o, a))` with the Euler–Bernoulli influence
/// `G_b = b x (L^2 - b^2 - x^2) / (6 EI L)` (`b = L - a`, `x <= a`) and the twist influence
/// `G_T = x (L - a) / (GJ L)` (closed forms; the recorder's influence lines are the FE ones).
#[test]
fn quasi_static_kerb_response_matches_the_closed_form() {
    let (p, e, x_o) = (100e3, 1.8, 0.5 * L);
    let force = VehicleSpec::MovingForce { load: p };
    let r = run(&case(bridge(StructureForm::Fe), run_spec(force, 20.0, e), vec![x_o], vec![e]));
    let g_b = |x: f64, a: f64| {
        let (x, a) = if x <= a { (x, a) } else { (L - x, L - a) };
        let b = L - a;
        b * x * (L * L - b * b - x * x) / (6.0 * EI * L)
    };
    let g_t = |x: f64, a: f64| if x <= a { x * (L - a) / (GJ * L) } else { a * (L - x) / (GJ * L) };
    let mut worst = 0.0f64;
    for (k, &a) in r.wheel_position.iter().enumerate() {
        let exact = if (0.0..=L).contains(&a) { -p * (g_b(x_o, a) + e * e * g_t(x_o, a)) } else { 0.0 };
        worst = worst.max((r.static_displacement[k] - exact).abs());
    }
    let ref_peak = p * (g_b(x_o, x_o) + e * e * g_t(x_o, x_o));
    assert!(worst <= 1e-9 * ref_peak, "quasi-static kerb response off by {worst:e} of {ref_peak:e}");
}

/// FE against the modal form (10 bending modes): with every torsion mode of the mesh (19
/// free twist DOFs) the twist agrees to 1e-6 of its peak (5e-8 measured: only the bending
/// truncation, through the contact forces, is left) and the kerb deflection to 1e-3 (1e-4);
/// truncated, the twist converges slowly (the
/// twist under a moving torque has a kink, so its modal series falls off like 1/n^2, and
/// the error like 1/n_T), the deflection fast (1/n^4).
#[test]
fn fe_and_modal_forms_agree_on_an_eccentric_crossing() {
    let e = 1.5;
    let pos = vec![0.5 * L, 0.25 * L];
    let lat = vec![e, -e];
    let fe = run(&case(bridge(StructureForm::Fe), run_spec(lecture_half_car(), 15.0, e), pos.clone(), lat.clone()));
    let (pw, pt) = (peak(&fe.displacement), peak(&fe.twist));
    let mut twist_err = Vec::new();
    for n_t in [5, 10, 19] {
        let form = StructureForm::BendingTorsionModal { bending_modes: 10, torsion_modes: n_t };
        let modal = run(&case(bridge(form), run_spec(lecture_half_car(), 15.0, e), pos.clone(), lat.clone()));
        let (dw, dt) = (max_diff(&fe.displacement, &modal.displacement) / pw, max_diff(&fe.twist, &modal.twist) / pt);
        println!("FE vs modal (10 bending, {n_t} torsion modes): displacement {dw:.3e}, twist {dt:.3e} of the peak");
        twist_err.push(dt);
        if n_t == 19 {
            assert!(dw < 1e-3, "displacement: {dw:e} of the peak");
            assert!(dt < 1e-6, "twist: {dt:e} of the peak");
        }
    }
    assert!(twist_err[0] > twist_err[1] && twist_err[1] > twist_err[2], "{twist_err:?}");
}

/// An output point off the centre line reads `w + y phi`: two outputs at the same x on the
/// centre line and at `y = 2` differ by exactly twice the twist, step by step.
#[test]
fn outputs_at_lateral_points_are_centre_line_plus_y_times_twist() {
    let r = run(&case(bridge(StructureForm::Fe), run_spec(lecture_half_car(), 15.0, 1.2), vec![0.4 * L, 0.4 * L], vec![0.0, 2.0]));
    let n_p = 2;
    let scale = peak(&r.displacement);
    for (k, row) in r.displacement.chunks_exact(n_p).enumerate() {
        let phi = r.twist[k * n_p];
        assert!((row[1] - row[0] - 2.0 * phi).abs() <= 1e-12 * scale);
        assert_eq!(r.twist[k * n_p], r.twist[k * n_p + 1]);
    }
    for (a, v) in [(&r.velocity, "velocity"), (&r.acceleration, "acceleration")] {
        assert!(peak(a) > 0.0, "{v}");
    }
}

/// The energy balance of an undamped crossing 1.5 m off the centre line. The recorder's
/// contact work integrates `P x' (w' + r')` by the trapezoidal rule; the twist is piecewise
/// linear (`structure/torsion.rs`), so `w' = ... + y phi'` jumps by `y (phi_{k+1} - 2 phi_k +
/// phi_{k-1}) / h` where a wheel crosses node `k`, and a step over a node integrates that jump
/// with an error of up to half of `|P| |dx| |jump|` (exact: `(s - 1/2)` of it for a node at
/// the fraction `s` of the step; the signs vary, so it does not fall steadily with dt). The
/// balance must hold to the centred run's residual plus that bound, computed from the run's
/// own twist at every node; the bound is proportional to dt (1.2e-3 of the energy excursion
/// at dt = 1 ms).
#[test]
fn undamped_eccentric_crossing_conserves_energy_up_to_the_contact_work() {
    let VehicleSpec::HalfCar(mut car) = lecture_half_car() else { unreachable!() };
    car.front_suspension_damping = 0.0;
    car.rear_suspension_damping = 0.0;
    let n_el = 20;
    let h = L / n_el as f64;
    let nodes: Vec<f64> = (0..=n_el).map(|k| h * k as f64).collect();
    // (residual, excursion, kink bound) [J]
    let balance = |dt: f64, e: f64| {
        let mut spec = case(bridge(StructureForm::Fe), run_spec(VehicleSpec::HalfCar(car.clone()), 15.0, e), nodes.clone(), vec![0.0; nodes.len()]);
        spec.time_step = dt;
        spec.outputs.energy = true;
        let r = run(&spec);
        let rows: Vec<&[f64]> = r.energy.chunks_exact(7).collect();
        let stored = |e: &[f64]| e[..6].iter().sum::<f64>();
        let residual = rows.iter().map(|e| (stored(e) - stored(rows[0]) - e[6]).abs()).fold(0.0, f64::max);
        let excursion =
            (0..6).map(|k| rows.iter().map(|e| e[k]).fold(f64::MIN, f64::max) - rows.iter().map(|e| e[k]).fold(f64::MAX, f64::min)).fold(0.0, f64::max);
        let (n_w, n_p) = (r.static_wheel_load.len(), nodes.len());
        let mut bound = 0.0;
        for n in 0..r.time.len() - 1 {
            for j in 0..n_w {
                let (xa, xb) = (r.wheel_position[n * n_w + j], r.wheel_position[(n + 1) * n_w + j]);
                for k in 1..n_el {
                    if xa < nodes[k] && nodes[k] <= xb {
                        let phi = |m: usize| 0.5 * (r.twist[n * n_p + m] + r.twist[(n + 1) * n_p + m]);
                        let jump = e * (phi(k + 1) - 2.0 * phi(k) + phi(k - 1)) / h;
                        let p = 0.5 * (r.contact_force[n * n_w + j] + r.contact_force[(n + 1) * n_w + j]);
                        bound += 0.5 * p.abs() * (xb - xa) * jump.abs();
                    }
                }
            }
        }
        (residual, excursion, bound)
    };
    let mut bounds = Vec::new();
    let mut centred = Vec::new();
    for dt in [1e-3, 5e-4] {
        let (r0, ex0, b0) = balance(dt, 0.0);
        assert_eq!(b0, 0.0);
        centred.push((r0, ex0));
        let (r1, ex, b) = balance(dt, 1.5);
        println!("dt {dt}: residual {r1:.3e} J, centred {r0:.3e} J, kink bound {b:.3e} J, excursion {ex:.3e} J");
        assert!(r1 <= r0 + b, "dt {dt}: residual {r1:e} J above the centred residual {r0:e} J + the kink bound {b:e} J");
        bounds.push(b);
    }
    assert!((bounds[1] / bounds[0] - 0.5).abs() < 0.05, "kink bounds {bounds:?} must halve with dt");
    // The centred run (no kinks inside the deck): the residual falls with the time step.
    let ((r0, ex0), (r0b, _)) = (centred[0], centred[1]);
    assert!(r0b < r0 && r0 < 2e-4 * ex0, "centred residual {r0:e} J (dt 1e-3), {r0b:e} J (dt 5e-4) of {ex0:e} J");
}
