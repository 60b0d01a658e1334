//! The rail wagon against independent references: static wheel loads = weight shares, body
//! bounce and pitch frequencies against the two-stage chain (in closed form and as an exact
//! reduced model), left/right symmetry (roll stays zero on a symmetric case, mirrors when the
//! rails are swapped), the wagon on the FE bridge, a train as several runs.

use nalgebra::DMatrix;
use vbikit_core::excitation::wheel::WheelSpec;
use vbikit_core::excitation::ProfileSpec;
use vbikit_core::simulation::{BridgeSpec, SimulationResult, SimulationSpec, Speed, StructureForm, VehicleRunSpec};
use vbikit_core::structure::BeamSpec;
use vbikit_core::vehicle::rail::{preset, RailWagon, PRESETS};
use vbikit_core::vehicle::{Vehicle, VehicleSpec};
use vbikit_core::{simulate, GRAVITY};

fn wagon(name: &str) -> RailWagon {
    preset(name).unwrap()
}

fn build(w: &RailWagon) -> Vehicle {
    VehicleSpec::RailWagon(w.clone()).build("v").unwrap()
}

/// Natural circular frequencies of `K x = w^2 M x` (ascending).
fn frequencies(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    let l = m.clone().cholesky().unwrap().l();
    let li = l.try_inverse().unwrap();
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let mut w: Vec<f64> = a.symmetric_eigenvalues().iter().map(|x| x.max(0.0).sqrt()).collect();
    w.sort_by(|a, b| a.partial_cmp(b).unwrap());
    w
}

#[test]
fn static_wheel_loads_are_the_weight_shares() {
    for name in PRESETS {
        let w = wagon(name);
        let v = build(&w);
        let share = (w.body_mass / 8.0 + w.bogie_mass / 4.0 + w.wheelset_mass / 2.0) * GRAVITY;
        let loads = v.static_wheel_loads().unwrap();
        assert_eq!(loads.len(), 8);
        for (j, l) in loads.iter().enumerate() {
            assert!((l - share).abs() < 1e-9 * share, "{name} wheel {j}: {l} vs {share}");
        }
        let total: f64 = loads.iter().sum();
        assert!((total - w.total_mass() * GRAVITY).abs() < 1e-9 * total);
        // The contact stiffness is Hertz linearised at that load.
        let k_h = 1.5 * w.hertz_coefficient.powf(2.0 / 3.0) * share.cbrt();
        for wh in &v.wheels {
            assert!((wh.tyre_stiffness - k_h).abs() < 1e-9 * k_h, "{name}: k_H {} vs {k_h}", wh.tyre_stiffness);
        }
    }
}

/// The three-mass chain of the symmetric (bounce) or antisymmetric (pitch) body mode: body
/// `m1` on the secondary springs `4 k2`, the bogies `2 m_t` on `8 k1`, the wheelsets `4 m_w`
/// on the contacts `8 k_H`.
fn chain(m1: f64, w: &RailWagon, k_h: f64) -> Vec<f64> {
    let (ks, kp, kc) = (4.0 * w.secondary_stiffness, 8.0 * w.primary_stiffness, 8.0 * k_h);
    let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![m1, 2.0 * w.bogie_mass, 4.0 * w.wheelset_mass]));
    let k = DMatrix::from_row_slice(3, 3, &[ks, -ks, 0.0, -ks, ks + kp, -kp, 0.0, -kp, kp + kc]);
    frequencies(&k, &m)
}

#[test]
fn body_bounce_and_pitch_against_the_two_stage_estimates() {
    for name in ["manchester_benchmark", "stem_passengers_heavy", "tram_105na"] {
        let w = wagon(name);
        let v = build(&w);
        let k_h = v.wheels[0].tyre_stiffness;
        let full = frequencies(&v.stiffness_on_ground(), &v.mass);
        let lc = w.bogie_semi_spacing;
        for (mode, m1) in [("bounce", w.body_mass), ("pitch", w.body_pitch_inertia / (lc * lc))] {
            // Exact: every frequency of the reduced chain is one of the full model.
            for f in chain(m1, &w, k_h) {
                let nearest = full.iter().map(|g| (g - f).abs() / f).fold(f64::INFINITY, f64::min);
                assert!(nearest < 1e-9, "{name} {mode}: chain frequency {f} not in the full model (nearest rel. {nearest:e})");
            }
            // Closed-form two-stage estimate: the body on the secondary springs in series with
            // the primary ones and the contacts (bogies and wheelsets massless).
            let k_eff = 1.0 / (1.0 / (4.0 * w.secondary_stiffness) + 1.0 / (8.0 * w.primary_stiffness) + 1.0 / (8.0 * k_h));
            let estimate = (k_eff / m1).sqrt();
            let body = chain(m1, &w, k_h)[0];
            // The massless-bogie estimate neglects the bogies' inertia, of relative order
            // (m_bogies / m_body)(w_body / w_bogie)^2 ~ 0.16 * 0.02: a few 1e-3 here.
            let rel = (body - estimate).abs() / estimate;
            println!(
                "{name} {mode}: f = {:.4} Hz, estimate {:.4} Hz, rel {rel:.2e}",
                body / (2.0 * std::f64::consts::PI),
                estimate / (2.0 * std::f64::consts::PI)
            );
            assert!(rel < 5e-3, "{name} {mode}: {body} vs two-stage estimate {estimate}");
        }
    }
}

fn run_spec(w: &RailWagon, speed: f64, wheel_profiles: Option<Vec<usize>>) -> VehicleRunSpec {
    VehicleRunSpec { approach_length: 2.0, wheel_profiles, ..VehicleRunSpec::at_speed(VehicleSpec::RailWagon(w.clone()), speed) }
}

fn case(bridge: Option<BridgeSpec>, profiles: Vec<ProfileSpec>, vehicles: Vec<VehicleRunSpec>, duration: Option<f64>) -> SimulationSpec {
    SimulationSpec { profiles, duration, ..SimulationSpec::new(bridge, vehicles, 1e-3) }
}

fn peak(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Column `k` of a row-major history with `n` columns.
fn column(h: &[f64], n: usize, k: usize) -> impl Iterator<Item = f64> + '_ {
    h.iter().skip(k).step_by(n).copied()
}

fn bump(start: f64, height: f64) -> ProfileSpec {
    ProfileSpec::Bump { start, length: 1.0, height }
}

fn rolls(r: &SimulationResult) -> (f64, f64) {
    let vh = &r.vehicles[0];
    let n = vh.dof_names.len();
    let roll = [2usize, 5, 8].iter().map(|&k| peak(column(&vh.displacement, n, k))).fold(0.0, f64::max);
    let axle_roll = (0..4).map(|k| peak(vh.displacement.chunks(n).map(|row| row[9 + 2 * k] - row[10 + 2 * k]))).fold(0.0, f64::max);
    (roll, axle_roll)
}

#[test]
fn symmetric_case_keeps_roll_zero_and_swapped_rails_mirror_it() {
    let w = wagon("manchester_benchmark");
    // The same bump under both rails: no roll, on the rigid rail and on the FE bridge.
    let bridge = BridgeSpec::fe(BeamSpec::uniform_spans(&[30.0], 30, 5e10, 12_000.0));
    for b in [None, Some(bridge)] {
        let r = simulate(&case(b.clone(), vec![bump(5.0, 0.01)], vec![run_spec(&w, 20.0, None)], Some(2.0)), &mut |_, _| true).unwrap();
        let vh = &r.vehicles[0];
        let bounce = peak(column(&vh.displacement, 17, 0));
        let (roll, axle_roll) = rolls(&r);
        assert!(bounce > 1e-4, "the bump moves the body ({bounce})");
        assert!(roll < 1e-12 && axle_roll < 1e-12 * 0.01, "roll {roll}, wheelset roll {axle_roll} on a symmetric case");
        // Left and right wheels carry the same force.
        for row in r.contact_force.chunks(8) {
            for k in 0..4 {
                assert!((row[2 * k] - row[2 * k + 1]).abs() < 1e-9 * row[2 * k].abs().max(1.0));
            }
        }
    }
    // A bump under the left rail only, then under the right only: the same bounce, opposite roll.
    let profiles = vec![ProfileSpec::Smooth, bump(5.0, 0.01)];
    let left = Some((0..8).map(|j| if j % 2 == 0 { 1 } else { 0 }).collect());
    let right = Some((0..8).map(|j| if j % 2 == 0 { 0 } else { 1 }).collect());
    let a = simulate(&case(None, profiles.clone(), vec![run_spec(&w, 20.0, left)], Some(2.0)), &mut |_, _| true).unwrap();
    let b = simulate(&case(None, profiles, vec![run_spec(&w, 20.0, right)], Some(2.0)), &mut |_, _| true).unwrap();
    let (da, db) = (&a.vehicles[0].displacement, &b.vehicles[0].displacement);
    let scale = peak(da.iter().copied());
    let roll_peak = peak(column(da, 17, 2));
    assert!(roll_peak > 1e-5, "a one-sided bump rolls the body ({roll_peak})");
    for (ra, rb) in da.chunks(17).zip(db.chunks(17)) {
        for (k, name) in a.vehicles[0].dof_names.iter().enumerate() {
            let mirrored = if name.ends_with("roll") {
                -rb[k]
            } else if name.ends_with("_left") {
                rb[k + 1]
            } else if name.ends_with("_right") {
                rb[k - 1]
            } else {
                rb[k]
            };
            assert!((ra[k] - mirrored).abs() < 1e-9 * scale, "{name}: {} vs mirrored {mirrored}", ra[k]);
        }
    }
}

#[test]
fn wagon_crosses_the_fe_and_modal_bridge_with_the_static_deflection_of_its_weight() {
    // A 30 m simply supported bridge; at 5 m/s the crossing is quasi-static, so the
    // midspan peak is close to the static one of the eight wheel loads in closed form.
    let (l, ei) = (30.0, 5e10);
    let w = wagon("manchester_benchmark");
    let loads = build(&w).static_wheel_loads().unwrap();
    let beam = BeamSpec::uniform_spans(&[l], 30, ei, 12_000.0);
    let mut peaks = vec![];
    for form in [StructureForm::Fe, StructureForm::Modal { n_modes: 10 }] {
        let r =
            simulate(&case(Some(BridgeSpec { form, ..BridgeSpec::fe(beam.clone()) }), vec![], vec![run_spec(&w, 5.0, None)], None), &mut |_, _| true).unwrap();
        peaks.push(peak(r.displacement.iter().copied()));
        let quasi = peak(r.static_displacement.iter().copied());
        // Closed form: max over positions of the midspan deflection of the eight loads.
        let offsets = w.axle_offsets();
        let mut closed = 0.0f64;
        for s in 0..=3000 {
            let x_cg = -20.0 + 70.0 * s as f64 / 3000.0;
            let mut d = 0.0;
            for (k, xo) in offsets.iter().enumerate() {
                let a = x_cg + xo;
                if (0.0..=l).contains(&a) {
                    let a = if a > l / 2.0 { l - a } else { a };
                    d += 2.0 * loads[2 * k] * a * (3.0 * l * l - 4.0 * a * a) / (48.0 * ei);
                }
            }
            closed = closed.max(d);
        }
        assert!((quasi - closed).abs() < 5e-3 * closed, "quasi-static {quasi} vs closed form {closed}");
        assert!(peaks.last().unwrap() / closed > 0.97 && peaks.last().unwrap() / closed < 1.1, "dynamic {} vs static {closed}", peaks.last().unwrap());
        assert!(r.contact_lost.iter().all(|&c| !c));
    }
    assert!((peaks[0] - peaks[1]).abs() < 1e-2 * peaks[0], "FE {} vs modal {}", peaks[0], peaks[1]);
}

#[test]
fn out_of_roundness_order_n_excites_n_v_over_2_pi_r() {
    // One wheel (axle 0, left) with an 8th-order out-of-roundness of 20 um on R = 0.46 m, at
    // 20 m/s: f = 8 * 20 / (2 pi 0.46) = 55.4 Hz in its contact force.
    let (n, v, radius) = (8u32, 20.0, 0.46);
    let w = wagon("manchester_benchmark");
    let oor = ProfileSpec::Wheel(WheelSpec {
        profile: Box::new(ProfileSpec::Smooth),
        radius,
        orders: vec![n],
        amplitudes: vec![2e-5],
        phases: Some(vec![0.0]),
        flats: vec![],
        x_ref: 0.0,
        seed: 0,
        sample: 0,
    });
    let wp = Some((0..8).map(|j| if j == 0 { 1 } else { 0 }).collect());
    let mut spec = case(None, vec![ProfileSpec::Smooth, oor], vec![run_spec(&w, v, wp)], Some(2.0));
    spec.time_step = 5e-4;
    let r = simulate(&spec, &mut |_, _| true).unwrap();
    let f0: Vec<f64> = column(&r.contact_force, 8, 0).skip(200).collect();
    let mean = f0.iter().sum::<f64>() / f0.len() as f64;
    let x: Vec<f64> = f0.iter().map(|f| f - mean).collect();
    let (freq, amp) = vbikit_core::stats::vibration::amplitude_spectrum(&x, spec.time_step).unwrap();
    let k = (0..amp.len()).max_by(|&a, &b| amp[a].partial_cmp(&amp[b]).unwrap()).unwrap();
    let expected = n as f64 * v / (2.0 * std::f64::consts::PI * radius);
    let df = freq[1] - freq[0];
    assert!((freq[k] - expected).abs() <= df, "spectral peak at {} Hz, expected {expected} Hz (bin {df} Hz)", freq[k]);
    // The other wheels' forces are orders of magnitude smaller at that frequency.
    let f3: Vec<f64> = column(&r.contact_force, 8, 6).skip(200).collect();
    let m3 = f3.iter().sum::<f64>() / f3.len() as f64;
    let (_, amp3) = vbikit_core::stats::vibration::amplitude_spectrum(&f3.iter().map(|f| f - m3).collect::<Vec<_>>(), spec.time_step).unwrap();
    assert!(amp3[k] < 1e-2 * amp[k], "rear wheel {} vs excited wheel {}", amp3[k], amp[k]);
}

#[test]
fn a_train_is_one_run_per_wagon_at_its_offset() {
    use vbikit_core::train::{TrainSpec, TrainWagon};
    let (a, b) = (wagon("manchester_benchmark"), wagon("stem_freight_loaded"));
    let train = TrainSpec {
        wagons: vec![TrainWagon { wagon: a.clone(), offset: 0.0 }, TrainWagon { wagon: b.clone(), offset: 25.0 }],
        speed: Speed::Constant { value: 15.0 },
        entry_time: 0.0,
        direction: 1,
        approach_length: 1.0,
        lateral_position: 0.0,
        wheel_profiles: None,
    };
    let runs = train.runs("train").unwrap();
    assert_eq!(runs.len(), 2);
    let r = simulate(&case(None, vec![], runs, Some(1.0)), &mut |_, _| true).unwrap();
    assert_eq!(r.wheel_vehicle, [vec![0; 8], vec![1; 8]].concat());
    // The second wagon's front wheel is 25 m behind the first one's, at every step.
    for row in r.wheel_position.chunks(16) {
        assert!((row[0] - row[8] - 25.0).abs() < 1e-9);
    }
    // Each wagon's wheels carry its own weight share.
    let share = |w: &RailWagon| (w.body_mass / 8.0 + w.bogie_mass / 4.0 + w.wheelset_mass / 2.0) * GRAVITY;
    assert!((r.static_wheel_load[0] - share(&a)).abs() < 1e-9 * share(&a));
    assert!((r.static_wheel_load[8] - share(&b)).abs() < 1e-9 * share(&b));
    let bad = TrainSpec { wagons: vec![TrainWagon { wagon: a, offset: -1.0 }], ..train };
    let e = bad.runs("train").unwrap_err().to_string();
    assert!(e.contains("train.wagons[0].offset"), "{e}");
}
