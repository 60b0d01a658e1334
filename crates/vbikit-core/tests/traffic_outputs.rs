//! Traffic and outputs written only for what was asked:
//! - a vehicle driving at rest over a smooth approach is not stepped (parked), and the run
//!   equals the run where it is stepped (its approach made a ramp of height 1e-200 m, which
//!   no computation can tell from flat but which makes it stepped) to round-off;
//! - a vehicle nobody asked for (`outputs.vehicles`) is retired once it has left the deck,
//!   and every output the two runs both record is bit for bit that of the run recording all;
//! - `outputs.reductions` gives exactly the reductions asked for, bit for bit those of the
//!   full run; left-out `daf` and `deck_peak` are NaN;
//! - peak heap of a reductions-only run with a selection is flat in run length (counted by
//!   a global allocator tracking the live bytes).

use vbikit_core::excitation::ProfileSpec;
use vbikit_core::observe::{find, NamedArray};
use vbikit_core::simulation::{OutputSpec, Selection, SimulationResult, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::fe::FeBeam;
use vbikit_core::structure::Structure;
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::{simulate, PreparedModel};

mod support;

#[global_allocator]
static GLOBAL: support::heap::Counting = support::heap::Counting;

fn vehicle(approach_length: f64, entry_time: f64, profile: usize) -> VehicleRunSpec {
    VehicleRunSpec { entry_time, approach_length, wheel_profiles: Some(vec![profile, profile]), ..VehicleRunSpec::at_speed(lecture_half_car(), 10.0) }
}

/// The lecture's half car on its 100 m bridge over a 10 mm bump at 30 m (profile 0); a second
/// car 50 m behind on `traffic_profile` (reaches the deck at 5 s, while the first is on it),
/// a third waiting at 5 m until after the run. 20 s: the first car leaves the deck at about
/// 10.4 s and drives on.
fn traffic(traffic_profile: usize, outputs: OutputSpec, duration: f64) -> SimulationSpec {
    let vehicles = vec![vehicle(0.0, 0.0, 0), vehicle(50.0, 0.0, traffic_profile), vehicle(5.0, 1000.0, traffic_profile)];
    SimulationSpec {
        profiles: vec![
            ProfileSpec::Bump { start: 30.0, length: 2.0, height: 0.01 },
            ProfileSpec::Smooth,
            // Not flat to the step's test (slope 5e-204), flat to any arithmetic on it.
            ProfileSpec::Ramp { start: -1000.0, length: 2000.0, height: 1e-200 },
        ],
        duration: Some(duration),
        outputs,
        ..SimulationSpec::new(Some(support::lecture_bridge(20)), vehicles, 1e-3)
    }
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    simulate(spec, &mut |_, _| true).unwrap()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn assert_close(name: &str, a: &[f64], b: &[f64], rel: f64) {
    assert_eq!(a.len(), b.len(), "{name}: lengths");
    let tol = rel * max_abs(b).max(f64::MIN_POSITIVE);
    let d = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(d <= tol, "{name}: differs by {d:e} (allowed {tol:e})");
}

#[test]
fn a_car_at_rest_on_a_smooth_approach_is_parked_and_equals_the_stepped_run() {
    let parked = run(&traffic(1, OutputSpec::default(), 20.0));
    let stepped = run(&traffic(2, OutputSpec::default(), 20.0));
    // The parked car's DOFs are exactly its equilibrium and its forces its static loads until
    // its front wheel reaches the deck (t = 5 s); stepped, they carry round-off.
    let v1 = &parked.vehicles[1];
    let n_dof = v1.dof_names.len();
    let k_enter = parked.time.iter().position(|&t| t >= 5.0).unwrap();
    assert!(v1.displacement[..k_enter * n_dof].iter().all(|&z| z == 0.0));
    assert!(v1.acceleration[..k_enter * n_dof].iter().all(|&z| z == 0.0));
    let n_w = parked.wheel_vehicle.len();
    for k in 0..k_enter {
        for j in 2..4 {
            assert_eq!(parked.contact_force[k * n_w + j], parked.static_wheel_load[j], "step {k} wheel {j}");
        }
    }
    // Everything both record, to round-off: the stepped car's equilibrium carries round-off
    // of order 1e-16 of its static state onto the deck, a smooth dynamic response scales it
    // by O(1); 1e-9 of each quantity's peak leaves room for the accumulation of 2e4 steps.
    for (name, a, b) in [
        ("contact_force", &parked.contact_force, &stepped.contact_force),
        ("wheel_position", &parked.wheel_position, &stepped.wheel_position),
        ("deflection_under_wheel", &parked.deflection_under_wheel, &stepped.deflection_under_wheel),
        ("displacement", &parked.displacement, &stepped.displacement),
        ("velocity", &parked.velocity, &stepped.velocity),
        ("bending_moment", &parked.bending_moment, &stepped.bending_moment),
        ("static_displacement", &parked.static_displacement, &stepped.static_displacement),
    ] {
        assert_close(name, a, b, 1e-9);
    }
    // The deck's acceleration: the trapezoidal rule does not damp the deck's highest mode, in
    // which the round-off of the displacement shows as omega_max^2 times itself (the free
    // vibration after the cars have left). So its bound is omega_max^2 times the largest
    // displacement difference (a few times 1e-15 m: round-off of the 1.8e-2 m peak).
    let omega_max = FeBeam::new(&support::lecture_bridge(20).beam, "beam").unwrap().max_circular_frequency().unwrap();
    let du = parked.displacement.iter().zip(&stepped.displacement).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(du <= 1e-12 * max_abs(&stepped.displacement), "displacement differs by {du:e}");
    let da = parked.acceleration.iter().zip(&stepped.acceleration).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(da <= omega_max * omega_max * du, "acceleration differs by {da:e} (omega_max {omega_max:e} rad/s, du {du:e} m)");
    // The waiting car: at rest in both, to the 1e-200 m of the ramp.
    assert!(parked.vehicles[2].displacement.iter().all(|&z| z == 0.0));
    assert!(max_abs(&stepped.vehicles[2].displacement) < 1e-190);
    for i in 0..2 {
        let (a, b) = (&parked.vehicles[i], &stepped.vehicles[i]);
        assert_close(&format!("vehicles[{i}].displacement"), &a.displacement, &b.displacement, 1e-9);
        assert_close(&format!("vehicles[{i}].acceleration"), &a.acceleration, &b.acceleration, 1e-9);
    }
    // The second car is on the deck with the first: the comparison is not vacuous.
    assert!(max_abs(&parked.vehicles[1].acceleration) > 1e-3, "the second car responds on the deck");
    assert_close("daf_displacement", &parked.daf_displacement, &stepped.daf_displacement, 1e-9);
}

fn columns(r: &SimulationResult, h: &[f64], keep: &[usize]) -> Vec<f64> {
    let n_w = r.wheel_vehicle.len();
    h.chunks_exact(n_w).flat_map(|row| keep.iter().map(move |&j| row[j])).collect()
}

fn reduction<'a>(r: &'a SimulationResult, name: &str) -> &'a NamedArray {
    r.reductions.iter().find(|a| a.name == name).unwrap_or_else(|| panic!("no reduction {name}"))
}

#[test]
fn a_vehicle_not_asked_for_is_retired_and_the_rest_is_unchanged_bit_for_bit() {
    let all = run(&traffic(1, OutputSpec::default(), 20.0));
    let only_second = OutputSpec { vehicles: Some(Selection::List(vec![1])), ..OutputSpec::default() };
    let sel = run(&traffic(1, only_second, 20.0));
    // The wheel columns are the second car's.
    assert_eq!(sel.wheel_vehicle, vec![1, 1]);
    assert_eq!(sel.static_wheel_load, all.static_wheel_load[2..4]);
    for (name, a, b) in [
        ("contact_force", &sel.contact_force, &all.contact_force),
        ("wheel_position", &sel.wheel_position, &all.wheel_position),
        ("road_input", &sel.road_input, &all.road_input),
        ("deflection_under_wheel", &sel.deflection_under_wheel, &all.deflection_under_wheel),
    ] {
        assert_eq!(*a, columns(&all, b, &[2, 3]), "{name}");
    }
    // The first car (retired after about 10.4 s) and the third have no histories.
    assert!(sel.vehicles[0].displacement.is_empty() && sel.vehicles[2].displacement.is_empty());
    assert_eq!(sel.vehicles[0].name, all.vehicles[0].name);
    let (a, b) = (&sel.vehicles[1], &all.vehicles[1]);
    assert_eq!((&a.displacement, &a.velocity, &a.acceleration), (&b.displacement, &b.velocity, &b.acceleration));
    // The deck's outputs see every vehicle on it: unchanged.
    for (name, a, b) in [
        ("displacement", &sel.displacement, &all.displacement),
        ("velocity", &sel.velocity, &all.velocity),
        ("acceleration", &sel.acceleration, &all.acceleration),
        ("bending_moment", &sel.bending_moment, &all.bending_moment),
        ("static_displacement", &sel.static_displacement, &all.static_displacement),
        ("static_bending_moment", &sel.static_bending_moment, &all.static_bending_moment),
    ] {
        assert_eq!(a, b, "{name}");
    }
    assert_eq!((sel.deck_peak_displacement, sel.deck_peak_time), (all.deck_peak_displacement, all.deck_peak_time));
    assert_eq!(sel.daf_displacement, all.daf_displacement);
    // Reductions: the second car's, the same numbers; none of the others.
    for q in ["displacement", "velocity", "acceleration"] {
        for s in ["max", "min", "peak", "peak_time", "rms"] {
            let name = format!("vehicles[1].{q}.{s}");
            assert_eq!(reduction(&sel, &name).values, reduction(&all, &name).values, "{name}");
            assert!(find(&sel.reductions, &format!("vehicles[0].{q}.{s}")).is_none());
        }
    }
    assert_eq!(reduction(&sel, "contact_force.peak").as_f64(), &reduction(&all, "contact_force.peak").as_f64()[2..4]);
    assert_eq!(reduction(&sel, "contact_force.rms").as_f64(), &reduction(&all, "contact_force.rms").as_f64()[2..4]);
}

#[test]
fn only_the_reductions_asked_for_are_computed_and_they_equal_the_full_ones() {
    let lean = OutputSpec { histories: false.into(), ..OutputSpec::default() };
    let full = run(&traffic(1, lean.clone(), 12.0));
    let asked = OutputSpec { reductions: Some(Selection::List(vec!["displacement".into(), "daf".into()])), ..lean };
    let some = run(&traffic(1, asked, 12.0));
    let names: Vec<&str> = some.reductions.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["displacement.max", "displacement.min", "displacement.peak", "displacement.peak_time", "displacement.rms"]);
    for a in &some.reductions {
        assert_eq!(a.values, reduction(&full, &a.name).values, "{}", a.name);
    }
    // The DAF needs the peaks of the static response and of the moments: computed for it.
    assert_eq!((&some.daf_displacement, &some.daf_bending_moment), (&full.daf_displacement, &full.daf_bending_moment));
    assert!(full.deck_peak_displacement.is_finite() && some.deck_peak_displacement.is_nan());
    // Neither DAF nor deck peak asked for: NaN.
    let none = OutputSpec { histories: false.into(), reductions: Some(Selection::List(vec![])), ..OutputSpec::default() };
    let none = run(&traffic(1, none, 12.0));
    assert!(none.reductions.is_empty());
    assert!(none.daf_displacement.iter().all(|d| d.is_nan()) && !none.daf_displacement.is_empty());
    // What no reduction needs is still what the full run gives (contact-loss flags).
    assert_eq!(none.contact_lost, full.contact_lost);
}

#[test]
fn a_selection_is_checked_before_computing() {
    let bad = OutputSpec { vehicles: Some(Selection::List(vec![0, 3])), ..OutputSpec::default() };
    let e = PreparedModel::new(&traffic(1, bad, 1.0)).err().expect("refused").to_string();
    assert!(e.contains("outputs.vehicles[1]") && e.contains("< 3"), "{e}");
    let bad = OutputSpec { reductions: Some(Selection::Word("some".into())), ..OutputSpec::default() };
    let e = PreparedModel::new(&traffic(1, bad, 1.0)).err().expect("refused").to_string();
    assert!(e.contains("outputs.reductions") && e.contains("\"all\""), "{e}");
    // JSON: "all" or a list.
    let o: OutputSpec = serde_json::from_str(r#"{"vehicles": "all", "reductions": ["daf"]}"#).unwrap();
    assert_eq!((o.vehicles, o.reductions), (Some(Selection::Word("all".into())), Some(Selection::List(vec!["daf".to_string()]))));
}

fn peak_bytes(spec: &SimulationSpec) -> usize {
    let model = PreparedModel::new(spec).unwrap();
    let (r, peak) = support::heap::peak_above_start(|| model.run(None, &mut |_, _| true).unwrap());
    drop(r);
    peak
}

#[test]
fn memory_of_a_run_asking_for_some_reductions_of_one_car_is_flat_in_run_length() {
    let lean = OutputSpec {
        histories: false.into(),
        vehicles: Some(Selection::List(vec![0])),
        reductions: Some(Selection::List(vec!["displacement".into(), "contact_force".into(), "vehicles.acceleration".into()])),
        ..OutputSpec::default()
    };
    // The three cars on smooth roads (profile 1 everywhere covers any length): 1e4 and 1e6
    // steps.
    let smooth = |d: f64| {
        let mut s = traffic(1, lean.clone(), d);
        s.profiles[0] = ProfileSpec::Smooth;
        s
    };
    let short = peak_bytes(&smooth(10.0));
    let long = peak_bytes(&smooth(1000.0));
    eprintln!("peak heap of one run, three cars, some reductions of one: {short} B at 1e4 steps, {long} B at 1e6 steps");
    assert!(long <= short + 1024, "{short} B at 1e4 steps, {long} B at 1e6 steps");
}
