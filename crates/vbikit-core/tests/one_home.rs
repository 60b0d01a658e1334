//! Rules and formulas that live in one place, checked from outside: the two trucks share their
//! per-axle rules, a train and a vehicle run share their run fields (and refuse unknown or bad
//! ones naming them), a train's expansion into runs, and a synthesised profile's samples are
//! the grid and values a run interpolates.

use serde_json::json;
use vbikit_core::excitation::samples::synthesis_samples;
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::simulation::VehicleRunSpec;
use vbikit_core::train::TrainSpec;
use vbikit_core::vehicle::VehicleSpec;

fn truck(kind: &str) -> serde_json::Value {
    // The same three axles on both bodies: offsets from the CG for the rigid truck, distances
    // from the front end of an 11 m body (CG at 5.5 m) for the flexible one.
    let mut v = json!({
        "unsprung_masses": [700.0, 900.0, 950.0],
        "suspension_stiffness": [1.1e6, 2.2e6, 2.0e6],
        "suspension_damping": [9e3, 1.4e4, 1.3e4],
        "tyre_stiffness": [3.5e6, 4.0e6, 4.2e6],
        "tyre_damping": [500.0, 800.0, 700.0],
    });
    let o = v.as_object_mut().unwrap();
    if kind == "rigid_truck" {
        o.insert("type".into(), json!("rigid_truck"));
        o.insert("body_mass".into(), json!(18700.0));
        o.insert("pitch_inertia".into(), json!(188558.0));
        o.insert("axle_offsets".into(), json!([4.3, -1.8, -3.1]));
    } else {
        o.insert("type".into(), json!("flexible_truck"));
        o.insert("length".into(), json!(11.0));
        o.insert("mass_per_length".into(), json!(1700.0));
        o.insert("n_modes".into(), json!(0));
        o.insert("axle_positions".into(), json!([1.2, 7.3, 8.6]));
    }
    v
}

fn build_err(v: &serde_json::Value) -> String {
    let spec: VehicleSpec = serde_json::from_value(v.clone()).unwrap();
    spec.build("v").unwrap_err().to_string()
}

#[test]
fn both_trucks_refuse_the_same_axle_values_naming_the_same_field() {
    // (list, axle, bad value, the rule's words): masses and stiffnesses > 0, dampings >= 0.
    let cases = [
        ("unsprung_masses", 1, 0.0, "> 0"),
        ("suspension_stiffness", 2, -1.0, "> 0"),
        ("suspension_damping", 0, -1.0, ">= 0"),
        ("tyre_stiffness", 1, f64::NAN, "> 0"),
        ("tyre_damping", 2, -5.0, ">= 0"),
    ];
    for (list, axle, bad, rule) in cases {
        let mut errors = vec![];
        for kind in ["rigid_truck", "flexible_truck"] {
            let mut v = truck(kind);
            if bad.is_nan() {
                // JSON has no NaN: build the struct and set it there.
                let mut spec: VehicleSpec = serde_json::from_value(truck(kind)).unwrap();
                match &mut spec {
                    VehicleSpec::RigidTruck(t) => t.tyre_stiffness[axle] = bad,
                    VehicleSpec::FlexibleTruck(t) => t.tyre_stiffness[axle] = bad,
                    _ => unreachable!(),
                }
                errors.push(spec.build("v").unwrap_err().to_string());
            } else {
                v[list][axle] = json!(bad);
                errors.push(build_err(&v));
            }
        }
        let field = format!("v.{list}[{axle}]");
        for e in &errors {
            assert!(e.contains(&field) && e.contains(rule), "{e}");
        }
        assert_eq!(errors[0], errors[1]);
    }
    // A list of the wrong length names the list and counts the truck's own positions.
    for (kind, positions) in [("rigid_truck", "axle_offsets"), ("flexible_truck", "axle_positions")] {
        let mut v = truck(kind);
        v["suspension_damping"] = json!([1.0, 2.0]);
        let e = build_err(&v);
        assert!(e.contains("v.suspension_damping = 2 values") && e.contains(&format!("needs one value per axle (3 {positions})")), "{e}");
        // An empty tyre damping list is 0 on every axle, for both.
        let mut v = truck(kind);
        v["tyre_damping"] = json!([]);
        let spec: VehicleSpec = serde_json::from_value(v).unwrap();
        assert!(spec.build("v").unwrap().wheels.iter().all(|w| w.tyre_damping == 0.0));
    }
}

#[test]
fn the_rigid_limit_of_the_flexible_truck_is_the_rigid_truck_axle_by_axle() {
    // Independent of the assembly code: the static axle loads of a rigid body on three
    // suspension-and-tyre pairs solved here by hand. With the body point sinking by
    // z + x_i theta, suspension i carries F_i = k_i (z + x_i theta - e_i), k_i the series
    // stiffness of suspension and tyre and e_i = m_u g / k_t the tyre's sink under its own
    // unsprung mass; force and moment balance about the CG give z and theta, and the tyre
    // carries F_i + m_u g.
    let rigid: VehicleSpec = serde_json::from_value(truck("rigid_truck")).unwrap();
    let flex: VehicleSpec = serde_json::from_value(truck("flexible_truck")).unwrap();
    let (x, ks, kt, mu) = ([4.3, -1.8, -3.1], [1.1e6, 2.2e6, 2.0e6], [3.5e6, 4.0e6, 4.2e6], [700.0, 900.0, 950.0]);
    let k: Vec<f64> = (0..3).map(|i| ks[i] * kt[i] / (ks[i] + kt[i])).collect();
    let w = 18700.0 * vbikit_core::GRAVITY;
    let e: Vec<f64> = (0..3).map(|i| mu[i] * vbikit_core::GRAVITY / kt[i]).collect();
    let sum = |f: &dyn Fn(usize) -> f64| (0..3).map(f).sum::<f64>();
    let (s0, s1, s2) = (sum(&|i| k[i]), sum(&|i| k[i] * x[i]), sum(&|i| k[i] * x[i] * x[i]));
    let (b0, b1) = (w + sum(&|i| k[i] * e[i]), sum(&|i| k[i] * x[i] * e[i]));
    let det = s0 * s2 - s1 * s1;
    let (z, th) = ((b0 * s2 - b1 * s1) / det, (s0 * b1 - s1 * b0) / det);
    for v in [rigid.build("v").unwrap(), flex.build("v").unwrap()] {
        let loads = v.static_wheel_loads().unwrap();
        for i in 0..3 {
            let expected = k[i] * (z + x[i] * th - e[i]) + mu[i] * vbikit_core::GRAVITY;
            assert!((loads[i] - expected).abs() < 1e-9 * expected, "{}: axle {i}: {} vs {expected}", v.name, loads[i]);
            assert!((v.wheels[i].x_offset - x[i]).abs() < 1e-12);
            assert_eq!(v.wheels[i].dof, Some(v.n_dof() - 3 + i));
        }
    }
}

fn train_json() -> serde_json::Value {
    let wagon = serde_json::to_value(vbikit_core::vehicle::rail::preset("manchester_benchmark").unwrap()).unwrap();
    json!({
        "wagons": [{"wagon": wagon, "offset": 0.0}, {"wagon": wagon, "offset": 25.5}, {"wagon": wagon, "offset": 51.0}],
        "speed": {"type": "constant", "value": 30.0},
        "entry_time": 0.25, "direction": -1, "approach_length": 3.5, "lateral_position": 0.75,
        "wheel_profiles": [0, 1, 0, 1, 0, 1, 0, 1],
    })
}

#[test]
fn a_train_expands_into_runs_with_the_run_fields_of_a_vehicle_run() {
    let train: TrainSpec = serde_json::from_value(train_json()).unwrap();
    let runs = train.runs("train").unwrap();
    let offsets = [0.0, 25.5, 51.0];
    for (r, off) in runs.iter().zip(offsets) {
        assert_eq!(r.approach_length, 3.5 + off);
        assert_eq!((r.entry_time, r.direction, r.lateral_position), (0.25, -1, 0.75));
        assert_eq!(r.wheel_profiles.as_deref(), Some(&[0, 1, 0, 1, 0, 1, 0, 1][..]));
    }
    // A run's JSON keeps the schema it had: the vehicle, then the run fields.
    let keys: Vec<String> = serde_json::to_value(&runs[0]).unwrap().as_object().unwrap().keys().cloned().collect();
    let mut expected = ["vehicle", "speed", "entry_time", "direction", "approach_length", "lateral_position", "wheel_profiles"].map(String::from).to_vec();
    expected.sort();
    let mut keys = keys;
    keys.sort();
    assert_eq!(keys, expected);
    let back: VehicleRunSpec = serde_json::from_value(serde_json::to_value(&runs[1]).unwrap()).unwrap();
    assert_eq!(back, runs[1]);
}

#[test]
fn unknown_or_bad_run_fields_are_refused_naming_them() {
    for (key, value, words) in [
        ("approch_length", json!(1.0), "unknown field `approch_length`"),
        ("direction", json!(1.5), "invalid type: floating point `1.5`, expected i32"),
        ("entry_time", json!("soon"), "invalid type: string \"soon\", expected f64"),
    ] {
        let mut t = train_json();
        t[key] = value.clone();
        let e = serde_json::from_value::<TrainSpec>(t).unwrap_err().to_string();
        assert!(e.contains(words), "train: {e}");
        let mut r = json!({"vehicle": {"type": "moving_force", "load": 1e4}, "speed": {"type": "constant", "value": 10.0}});
        r[key] = value;
        let e = serde_json::from_value::<VehicleRunSpec>(r).unwrap_err().to_string();
        assert!(e.contains(words), "vehicle run: {e}");
    }
}

fn iso(method: &str, spacing: Option<f64>) -> ProfileSpec {
    let mut v = json!({"type": "iso8608", "class": "C", "length": 37.3, "x_start": -2.5, "n_harmonics": 300, "seed": 9, "method": method});
    if let Some(dx) = spacing {
        v["spacing"] = json!(dx);
    }
    serde_json::from_value(v).unwrap()
}

#[test]
fn a_synthesised_profiles_samples_are_the_grid_and_values_a_run_interpolates() {
    // The default grid of the gridded harmonic sum: 16 points per shortest wavelength 1/n_max
    // (ISO 8608 default n_max = 2.83 cycle/m), ending exactly at x_start + length.
    let m = (37.3f64 * 16.0 * 2.83).ceil();
    let dx = 37.3 / m;
    for (spec, dx) in [(iso("harmonic", None), dx), (iso("harmonic", Some(0.05)), 0.05), (iso("fft", Some(0.05)), 0.05)] {
        let (x, r) = synthesis_samples(&spec, "p").unwrap();
        let n = (37.3f64 / dx + 1e-9).floor() as usize + 1;
        assert_eq!(x.len(), n);
        let run = Profile::from_spec(&spec, "p").unwrap();
        for (i, (&xi, &ri)) in x.iter().zip(&r).enumerate() {
            assert_eq!(xi, -2.5 + i as f64 * dx);
            assert_eq!(ri.to_bits(), run.eval(xi)[0].to_bits(), "knot {i}");
        }
    }
    // The exact sum on the default grid, with its exact values there.
    let exact = iso("harmonic_exact", None);
    let (x, r) = synthesis_samples(&exact, "p").unwrap();
    assert_eq!(x, synthesis_samples(&iso("harmonic", None), "p").unwrap().0);
    let run = Profile::from_spec(&exact, "p").unwrap();
    assert!(x.iter().zip(&r).all(|(&xi, &ri)| ri.to_bits() == run.eval(xi)[0].to_bits()));
    // An analytic profile has no grid.
    let e = synthesis_samples(&ProfileSpec::Smooth, "p").unwrap_err().to_string();
    assert!(e.contains("p = analytic"), "{e}");
}
