//! The coupled solver's physics in the core crate: the VBI lecture's half car on its 100 m
//! bridge against the closed-form static response, FE against modal, the energy balance of an
//! undamped crossing, traffic (vehicles off the deck do not touch the deck's response; a
//! vehicle's own block gives the same response alone or in traffic), a prepared model's
//! samples against fresh runs, and an ensemble against serial runs.

use vbikit_core::simulation::{BridgeSpec, SimulationResult, SimulationSpec, StructureForm, VehicleRunSpec};
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::{simulate, PreparedModel, GRAVITY};

mod support;

// The lecture's bridge: EI = 156 GN m^2, rho A = 3000 kg/m, L = 100 m, 20 elements.
const EI: f64 = support::LECTURE_EI;
const L: f64 = support::LECTURE_SPAN;

fn lecture_case(vehicles: Vec<VehicleRunSpec>, form: StructureForm, duration: Option<f64>) -> SimulationSpec {
    let bridge = BridgeSpec { form, ..support::lecture_bridge(20) };
    SimulationSpec { duration, ..SimulationSpec::new(Some(bridge), vehicles, 1e-3) }
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    simulate(spec, &mut |_, _| true).unwrap()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Midspan deflection of a simply supported beam under a point load `p` at `a` (closed
/// form, downward positive): `p a (3 L^2 - 4 a^2) / (48 EI)` for `a <= L/2`, symmetric.
fn static_midspan(p: f64, a: f64) -> f64 {
    let a = if a > L / 2.0 { L - a } else { a };
    if !(0.0..=L).contains(&a) {
        return 0.0;
    }
    p * a * (3.0 * L * L - 4.0 * a * a) / (48.0 * EI)
}

#[test]
fn lecture_half_car_against_the_static_closed_form_and_the_modal_form() {
    let r = run(&lecture_case(vec![VehicleRunSpec::at_speed(lecture_half_car(), 10.0)], StructureForm::Fe, None));
    // Static axle loads: half the body plus one unsprung mass each, times g.
    let w = (9000.0 / 2.0 + 500.0) * GRAVITY;
    for &l in &r.static_wheel_load {
        assert!((l - w).abs() < 1e-9 * w, "static axle load {l} vs {w}");
    }
    // The quasi-static peak (axles 3.5 m apart, straddling midspan) in closed form, and the
    // run's own quasi-static history (influence lines of the FE model).
    let closed = 2.0 * static_midspan(w, L / 2.0 - 1.75);
    let quasi = peak(&r.static_displacement);
    assert!((quasi - closed).abs() < 2e-3 * closed, "FE quasi-static {quasi} vs closed form {closed}");
    // At v = 10 m/s the first bending mode (0.81 Hz) is driven far below resonance (the
    // crossing's 0.05 Hz): the dynamic peak exceeds the static one by a couple of per cent.
    let dynamic = peak(&r.displacement);
    assert!(dynamic > closed && dynamic < 1.03 * closed, "dynamic {dynamic} vs static {closed}");
    // The same crossing on the first ten modes agrees within 1 % of the peak.
    let m = run(&lecture_case(vec![VehicleRunSpec::at_speed(lecture_half_car(), 10.0)], StructureForm::Modal { n_modes: 10 }, None));
    let diff = r.displacement.iter().zip(&m.displacement).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    assert!(diff < 0.01 * dynamic, "FE vs modal: {diff} of {dynamic}");
    let df = r.contact_force.iter().zip(&m.contact_force).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    assert!(df < 0.01 * w, "FE vs modal contact forces: {df} N");
}

#[test]
fn undamped_crossing_conserves_energy_up_to_the_contact_work() {
    let VehicleSpec::HalfCar(mut car) = lecture_half_car() else { unreachable!() };
    car.front_suspension_damping = 0.0;
    car.rear_suspension_damping = 0.0;
    let balance = |dt: f64| {
        let mut spec = lecture_case(vec![VehicleRunSpec::at_speed(VehicleSpec::HalfCar(car.clone()), 10.0)], StructureForm::Fe, None);
        spec.time_step = dt;
        spec.outputs.energy = true;
        let r = run(&spec);
        let rows: Vec<&[f64]> = r.energy.chunks_exact(7).collect();
        let stored = |e: &[f64]| e[..6].iter().sum::<f64>();
        let residual = rows.iter().map(|e| (stored(e) - stored(rows[0]) - e[6]).abs()).fold(0.0, f64::max);
        let excursion =
            (0..6).map(|k| rows.iter().map(|e| e[k]).fold(f64::MIN, f64::max) - rows.iter().map(|e| e[k]).fold(f64::MAX, f64::min)).fold(0.0, f64::max);
        (residual, excursion)
    };
    let (r1, ex) = balance(1e-3);
    let (r2, _) = balance(5e-4);
    assert!(r1 < 1e-5 * ex, "residual {r1} J of an excursion of {ex} J");
    assert!(r2 < r1, "the residual must fall with the time step: {r2} vs {r1}");
}

#[test]
fn vehicles_off_the_deck_leave_the_deck_response_bit_for_bit() {
    let crossing = VehicleRunSpec::at_speed(lecture_half_car(), 10.0);
    let alone = run(&lecture_case(vec![crossing.clone()], StructureForm::Fe, Some(12.0)));
    // 30 cars waiting (they enter long after the run), and 9 driving toward the bridge on
    // the approach road, never reaching it within the run.
    let mut traffic = vec![crossing];
    for k in 0..30 {
        traffic.push(VehicleRunSpec { entry_time: 100.0 + k as f64, approach_length: 20.0, ..VehicleRunSpec::at_speed(lecture_half_car(), 10.0) });
    }
    for k in 0..9 {
        traffic.push(VehicleRunSpec { approach_length: 200.0 + 10.0 * k as f64, ..VehicleRunSpec::at_speed(lecture_half_car(), 5.0) });
    }
    let busy = run(&lecture_case(traffic, StructureForm::Fe, Some(12.0)));
    assert_eq!(alone.displacement, busy.displacement, "the deck must not see vehicles off it");
    assert_eq!(
        alone.contact_force[..],
        busy.contact_force.chunks_exact(busy.static_wheel_load.len()).flat_map(|row| row[..2].to_vec()).collect::<Vec<_>>()[..]
    );
    // A waiting car stays exactly in its static equilibrium.
    let waiting = &busy.vehicles[1];
    assert!(waiting.displacement.iter().all(|&z| z == waiting.displacement[0]) && waiting.acceleration.iter().all(|&a| a == 0.0));
}

#[test]
fn meeting_cars_mirror_each_other() {
    // Two half cars meeting mid-deck (the contact system then holds both, four wheels, with
    // two vehicle blocks): they are mirror images in space, so by the symmetry of the
    // simply supported beam their contact forces are equal at every step.
    let a = VehicleRunSpec::at_speed(lecture_half_car(), 10.0);
    let b = VehicleRunSpec { direction: -1, ..VehicleRunSpec::at_speed(lecture_half_car(), 10.0) };
    let r = run(&lecture_case(vec![a, b], StructureForm::Fe, Some(10.35)));
    let both_on = r.wheel_position.chunks_exact(4).any(|x| x.iter().all(|&x| (0.0..=L).contains(&x)));
    assert!(both_on, "the cars must meet on the deck");
    let n_w = 4;
    for row in r.contact_force.chunks_exact(n_w) {
        assert!((row[0] - row[2]).abs() < 1e-6 * row[0].abs() && (row[1] - row[3]).abs() < 1e-6 * row[1].abs(), "mirror forces {row:?}");
    }
}

#[test]
fn prepared_samples_equal_fresh_runs_and_an_ensemble_equals_serial_runs() {
    let mut spec = lecture_case(vec![VehicleRunSpec::at_speed(lecture_half_car(), 10.0)], StructureForm::Fe, None);
    spec.profiles = vec![support::iso_class_c(0)];
    let model = PreparedModel::new(&spec).unwrap();
    for k in [0u64, 3] {
        let mut fresh = spec.clone();
        fresh.profiles = vec![support::iso_class_c(k)];
        let a = run(&fresh);
        let b = model.run(Some(k), &mut |_, _| true).unwrap();
        assert_eq!(a.displacement, b.displacement, "sample {k}");
        assert_eq!(a.contact_force, b.contact_force, "sample {k}");
    }
    let samples: Vec<u64> = (0..6).collect();
    let parallel = vbikit_core::ensemble::run_many(&model, &samples, Some(2), &|_, _| true).unwrap();
    for (k, p) in samples.iter().zip(&parallel) {
        let serial = model.run(Some(*k), &mut |_, _| true).unwrap();
        assert_eq!(serial.displacement, p.displacement, "sample {k}");
    }
    // Different samples are different roads.
    assert_ne!(parallel[0].contact_force, parallel[1].contact_force);
}
