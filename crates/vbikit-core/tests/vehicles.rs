//! Built-in vehicles against independent references: the matrices re-derived here from the
//! seeds' free-body equations, static loads from lever arms, closed-form natural frequencies.

use nalgebra::{DMatrix, SymmetricEigen};
use serde_json::{json, Value};
use vbikit_core::vehicle::library::{energy_harvesting_full_car, lecture_half_car, FullCar, HalfCar, QuarterCar2, RigidTruck};
use vbikit_core::vehicle::{Vehicle, VehicleSpec};
use vbikit_core::{CoreError, GRAVITY};

/// max |a - b| / max(|b|, tiny): the error relative to the reference matrix's largest entry.
fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    let scale = b.amax().max(1e-300);
    (a - b).amax() / scale
}

fn build(spec: &VehicleSpec) -> Vehicle {
    spec.build("v").expect("valid vehicle")
}

fn half_car_params(spec: &VehicleSpec) -> HalfCar {
    match spec {
        VehicleSpec::HalfCar(p) => p.clone(),
        _ => unreachable!(),
    }
}

/// An asymmetric half car: every front/rear parameter differs, so a swapped index shows.
fn asymmetric_half_car() -> HalfCar {
    HalfCar {
        sprung_mass: 9000.0,
        pitch_inertia: Some(21000.0),
        front_distance: 1.3,
        rear_distance: 2.1,
        front_unsprung_mass: 450.0,
        rear_unsprung_mass: 620.0,
        front_suspension_stiffness: 4500.0,
        rear_suspension_stiffness: 5300.0,
        front_suspension_damping: 2000.0,
        rear_suspension_damping: 2600.0,
        front_tyre_stiffness: 60000.0,
        rear_tyre_stiffness: 75000.0,
        front_tyre_damping: 110.0,
        rear_tyre_damping: 170.0,
    }
}

/// The VBI lecture's half-car equations, row by row, in its coordinates p = (s1, s2, z1, z2):
/// translation, rotation (moments about G), front and rear unsprung mass. Returns (M, C, K)
/// with the tyre terms (k_u, and a tyre damper c_u the lecture leaves out) on the unsprung rows.
fn seed000_half_car_rows(h: &HalfCar, inertia: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (ms, d1, d2) = (h.sprung_mass, h.front_distance, h.rear_distance);
    let l = d1 + d2;
    let m = DMatrix::from_row_slice(
        4,
        4,
        &[d2 * ms / l, d1 * ms / l, 0.0, 0.0, inertia / l, -inertia / l, 0.0, 0.0, 0.0, 0.0, h.front_unsprung_mass, 0.0, 0.0, 0.0, 0.0, h.rear_unsprung_mass],
    );
    // m_s s_G'' = -F1 - F2, I th'' = -d1 F1 + d2 F2, m_u1 z1'' = F1 - k_u1 (z1 - r1), ...
    // with F_i = c_si (s_i' - z_i') + k_si (s_i - z_i); moved to the left-hand side.
    let rows = |s1: f64, s2: f64, u1: f64, u2: f64| {
        DMatrix::from_row_slice(4, 4, &[s1, s2, -s1, -s2, d1 * s1, -d2 * s2, -d1 * s1, d2 * s2, -s1, 0.0, s1 + u1, 0.0, 0.0, -s2, 0.0, s2 + u2])
    };
    let c = rows(h.front_suspension_damping, h.rear_suspension_damping, h.front_tyre_damping, h.rear_tyre_damping);
    let k = rows(h.front_suspension_stiffness, h.rear_suspension_stiffness, h.front_tyre_stiffness, h.rear_tyre_stiffness);
    (m, c, k)
}

/// Transform the VBI lecture's rows to (bounce, pitch, z1, z2): p = T q with s1 = s_G + d1 th,
/// s2 = s_G - d2 th. The rows already are the force and moment balances conjugate to s_G and
/// th, so the matrices in q are the lecture's times T (no left factor).
fn half_car_reference(h: &HalfCar, inertia: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (d1, d2) = (h.front_distance, h.rear_distance);
    let t = DMatrix::from_row_slice(4, 4, &[1.0, d1, 0.0, 0.0, 1.0, -d2, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let (m, c, k) = seed000_half_car_rows(h, inertia);
    (m * &t, c * &t, k * &t)
}

#[test]
fn half_car_matrices_equal_seed000_free_body_equations() {
    let seed = half_car_params(&lecture_half_car());
    for (h, inertia) in [(seed.clone(), seed.sprung_mass * seed.front_distance * seed.rear_distance), (asymmetric_half_car(), 21000.0)] {
        let v = build(&VehicleSpec::HalfCar(h.clone()));
        let (m, c, k) = half_car_reference(&h, inertia);
        let errs = [rel_err(&v.mass, &m), rel_err(&v.damping_on_ground(), &c), rel_err(&v.stiffness_on_ground(), &k)];
        println!("half car M, C, K relative errors: {errs:?}");
        assert!(errs.iter().all(|e| *e <= 1e-12), "{errs:?}");
        // Suspension alone: the same equations without the tyre terms.
        let bare = HalfCar { front_tyre_stiffness: 0.0, rear_tyre_stiffness: 0.0, front_tyre_damping: 0.0, rear_tyre_damping: 0.0, ..h.clone() };
        let (_, c0, k0) = half_car_reference(&bare, inertia);
        assert!(rel_err(&v.damping, &c0) <= 1e-12 && rel_err(&v.stiffness, &k0) <= 1e-12);
        assert_eq!(v.dof_names, ["bounce", "pitch", "front_unsprung", "rear_unsprung"]);
        assert_eq!((v.wheels[0].x_offset, v.wheels[0].dof), (h.front_distance, Some(2)));
        assert_eq!((v.wheels[1].x_offset, v.wheels[1].dof), (-h.rear_distance, Some(3)));
        let g = &v.gravity_load;
        assert_eq!([g[0], g[1], g[2], g[3]], [-h.sprung_mass * GRAVITY, 0.0, -h.front_unsprung_mass * GRAVITY, -h.rear_unsprung_mass * GRAVITY]);
    }
}

#[test]
fn half_car_static_wheel_loads_split_by_lever_arms() {
    for h in [half_car_params(&lecture_half_car()), asymmetric_half_car()] {
        let v = build(&VehicleSpec::HalfCar(h.clone()));
        let w = v.static_wheel_loads().unwrap();
        let l = h.front_distance + h.rear_distance;
        let front = (h.sprung_mass * h.rear_distance / l + h.front_unsprung_mass) * GRAVITY;
        let rear = (h.sprung_mass * h.front_distance / l + h.rear_unsprung_mass) * GRAVITY;
        let total = (h.sprung_mass + h.front_unsprung_mass + h.rear_unsprung_mass) * GRAVITY;
        let e = [(w[0] - front).abs() / front, (w[1] - rear).abs() / rear, (w[0] + w[1] - total).abs() / total];
        println!("half car static loads {w:?}, relative errors {e:?}");
        assert!(e.iter().all(|e| *e <= 1e-12));
        assert!(((v.total_mass() * GRAVITY) - total).abs() <= 1e-12 * total);
    }
    // The VBI lecture: the 10 t vehicle rests 50 kN per axle (the lecture's "about 50 kN").
    let w = build(&lecture_half_car()).static_wheel_loads().unwrap();
    assert!((w[0] - 5000.0 * GRAVITY).abs() < 1e-8 && (w[1] - 5000.0 * GRAVITY).abs() < 1e-8);
}

/// The energy-harvesting suspension paper's equations of motion (passive: u_i = 0), in its coordinates
/// (x_b, phi, theta, x_w1, x_w2, x_w3, x_w4) with wheels 1 FL, 2 FR, 3 RR, 4 RL: returns the
/// right-hand sides (m_b x_b'', I_x phi'', I_y theta'', m_i x_wi'') for displacements `q`,
/// velocities `qd` and a flat road (q_i = 0).
fn seed004_rhs(p: &FullCar, q: &[f64; 7], qd: &[f64; 7]) -> [f64; 7] {
    let (a, b, c, d) = (p.front_distance, p.rear_distance, p.right_distance, p.left_distance);
    let k = [p.front_suspension_stiffness, p.front_suspension_stiffness, p.rear_suspension_stiffness, p.rear_suspension_stiffness];
    let cs = [p.front_suspension_damping, p.front_suspension_damping, p.rear_suspension_damping, p.rear_suspension_damping];
    let kt = [p.front_tyre_stiffness, p.front_tyre_stiffness, p.rear_tyre_stiffness, p.rear_tyre_stiffness];
    let ct = [p.front_tyre_damping, p.front_tyre_damping, p.rear_tyre_damping, p.rear_tyre_damping];
    let body = |v: &[f64; 7]| {
        let (xb, phi, th) = (v[0], v[1], v[2]);
        [xb - a * th + d * phi, xb - a * th - c * phi, xb + b * th - c * phi, xb + b * th + d * phi]
    };
    let (xb, xbd) = (body(q), body(qd));
    // Suspension force on the body at corner i: k_i (x_wi - x_bi) + c_i (x_wi' - x_bi').
    let f: Vec<f64> = (0..4).map(|i| k[i] * (q[3 + i] - xb[i]) + cs[i] * (qd[3 + i] - xbd[i])).collect();
    [
        f[0] + f[1] + f[2] + f[3],
        d * (f[0] + f[3]) - c * (f[1] + f[2]),
        b * (f[2] + f[3]) - a * (f[0] + f[1]),
        // m_i x_wi'' = k_ti (q_i - x_wi) - [suspension force]; tyre damper c_ti (q_i' - x_wi') added
        // (zero in the paper).
        -kt[0] * q[3] - ct[0] * qd[3] - f[0],
        -kt[1] * q[4] - ct[1] * qd[4] - f[1],
        -kt[2] * q[5] - ct[2] * qd[5] - f[2],
        -kt[3] * q[6] - ct[3] * qd[6] - f[3],
    ]
}

/// (M, C, K) in our DOFs (bounce, roll, pitch, FL, FR, RL, RR) from the energy-harvesting suspension paper's equations:
/// columns of K (C) are minus the right-hand sides for unit displacements (velocities); then
/// q_seed = T q with theta = -pitch and wheels 3, 4 = our RR, RL, and X_ours = T^T X_seed T.
fn full_car_reference(p: &FullCar) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut ks = DMatrix::zeros(7, 7);
    let mut cs = DMatrix::zeros(7, 7);
    for j in 0..7 {
        let mut e = [0.0; 7];
        e[j] = 1.0;
        let rk = seed004_rhs(p, &e, &[0.0; 7]);
        let rc = seed004_rhs(p, &[0.0; 7], &e);
        for i in 0..7 {
            ks[(i, j)] = -rk[i];
            cs[(i, j)] = -rc[i];
        }
    }
    let m_diag = [p.body_mass, p.roll_inertia, p.pitch_inertia, p.front_unsprung_mass, p.front_unsprung_mass, p.rear_unsprung_mass, p.rear_unsprung_mass];
    let ms = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&m_diag));
    // seed index <- ours: x_b <- 0, phi <- 1, theta <- -2, w1 <- 3, w2 <- 4, w3 (RR) <- 6, w4 (RL) <- 5.
    let mut t = DMatrix::zeros(7, 7);
    for (s, o, sign) in [(0, 0, 1.0), (1, 1, 1.0), (2, 2, -1.0), (3, 3, 1.0), (4, 4, 1.0), (5, 6, 1.0), (6, 5, 1.0)] {
        t[(s, o)] = sign;
    }
    let tt = t.transpose();
    (&tt * ms * &t, &tt * cs * &t, &tt * ks * &t)
}

fn full_car_params(spec: &VehicleSpec) -> FullCar {
    match spec {
        VehicleSpec::FullCar(p) => p.clone(),
        _ => unreachable!(),
    }
}

#[test]
fn full_car_matrices_equal_seed004_equations_of_motion() {
    let seed = full_car_params(&energy_harvesting_full_car());
    // A second set where front and rear differ in every parameter and tyres are damped.
    let perturbed =
        FullCar { rear_suspension_damping: 1350.0, rear_tyre_stiffness: 200000.0, front_tyre_damping: 90.0, rear_tyre_damping: 140.0, ..seed.clone() };
    for p in [seed, perturbed] {
        let v = build(&VehicleSpec::FullCar(p.clone()));
        let (m, c, k) = full_car_reference(&p);
        let errs = [rel_err(&v.mass, &m), rel_err(&v.damping_on_ground(), &c), rel_err(&v.stiffness_on_ground(), &k)];
        println!("full car M, C, K relative errors: {errs:?}");
        assert!(errs.iter().all(|e| *e <= 1e-12), "{errs:?}");
        let bare = FullCar { front_tyre_stiffness: 0.0, rear_tyre_stiffness: 0.0, front_tyre_damping: 0.0, rear_tyre_damping: 0.0, ..p.clone() };
        let (_, c0, k0) = full_car_reference(&bare);
        assert!(rel_err(&v.damping, &c0) <= 1e-12 && rel_err(&v.stiffness, &k0) <= 1e-12);
        let geometry: Vec<(f64, f64, Option<usize>)> = v.wheels.iter().map(|w| (w.x_offset, w.y_offset, w.dof)).collect();
        let (a, b, c, d) = (p.front_distance, p.rear_distance, p.right_distance, p.left_distance);
        assert_eq!(geometry, [(a, d, Some(3)), (a, -c, Some(4)), (-b, d, Some(5)), (-b, -c, Some(6))]);
    }
}

#[test]
fn full_car_static_loads_split_by_lever_arms() {
    let p = full_car_params(&energy_harvesting_full_car());
    let v = build(&energy_harvesting_full_car());
    let w = v.static_wheel_loads().unwrap();
    let (a, b, c, d) = (p.front_distance, p.rear_distance, p.right_distance, p.left_distance);
    let (mb, mf, mr) = (p.body_mass, p.front_unsprung_mass, p.rear_unsprung_mass);
    // Four wheels are statically indeterminate, but the axle sums and the side sums are not:
    // moments about the CG fix them.
    let total = (mb + 2.0 * mf + 2.0 * mr) * GRAVITY;
    let front = (mb * b / (a + b) + 2.0 * mf) * GRAVITY;
    let left = (mb * c / (c + d) + mf + mr) * GRAVITY;
    let e = [(w.iter().sum::<f64>() - total).abs() / total, (w[0] + w[1] - front).abs() / front, (w[0] + w[2] - left).abs() / left];
    println!("full car static loads {w:?}, relative errors {e:?}");
    assert!(e.iter().all(|e| *e <= 1e-12));
}

#[test]
fn quarter_car_2_natural_frequencies_equal_closed_form() {
    let q = QuarterCar2 {
        sprung_mass: 4500.0,
        unsprung_mass: 500.0,
        suspension_stiffness: 4500.0,
        suspension_damping: 2000.0,
        tyre_stiffness: 60000.0,
        tyre_damping: 0.0,
    };
    let v = build(&VehicleSpec::QuarterCar2(q.clone()));
    // Undamped: det(K - w^2 M) = ms mu w^4 - (ks mu + (ks + kt) ms) w^2 + ks kt = 0.
    let (ms, mu, ks, kt) = (q.sprung_mass, q.unsprung_mass, q.suspension_stiffness, q.tyre_stiffness);
    let (qa, qb, qc) = (ms * mu, ks * mu + (ks + kt) * ms, ks * kt);
    let w2_high = (qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let w2_low = qc / (qa * w2_high); // product of the roots, avoiding cancellation
                                      // Numerical: eigenvalues of M^-1/2 K M^-1/2 from the library's matrices.
    let k = v.stiffness_on_ground();
    let s = DMatrix::from_diagonal(&v.mass.diagonal().map(|m| 1.0 / m.sqrt()));
    let mut ev: Vec<f64> = SymmetricEigen::new(&s * k * &s).eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    let e = [((ev[0].sqrt() - w2_low.sqrt()) / w2_low.sqrt()).abs(), ((ev[1].sqrt() - w2_high.sqrt()) / w2_high.sqrt()).abs()];
    println!("quarter car 2: omega = {:?} rad/s, relative errors {e:?}", [w2_low.sqrt(), w2_high.sqrt()]);
    assert!(e.iter().all(|e| *e <= 1e-12));
    assert_eq!(v.damping_on_ground(), DMatrix::from_row_slice(2, 2, &[2000.0, -2000.0, -2000.0, 2000.0]));
    assert_eq!(v.dof_names, ["sprung", "unsprung"]);
}

#[test]
fn one_dof_quarter_car_and_moving_loads_are_seed000_sample_1() {
    // m z'' + c z' + k z = c r' + k r: the spring and damper are the wheel's.
    let v = build(&serde_json::from_value(json!({"type": "quarter_car_1", "mass": 10000.0, "stiffness": 10000.0, "damping": 2000.0})).unwrap());
    assert_eq!((v.mass[(0, 0)], v.damping_on_ground()[(0, 0)], v.stiffness_on_ground()[(0, 0)]), (10000.0, 2000.0, 10000.0));
    assert_eq!((v.damping[(0, 0)], v.stiffness[(0, 0)]), (0.0, 0.0));
    assert!((v.static_wheel_loads().unwrap()[0] - 10000.0 * GRAVITY).abs() < 1e-9);
    let m = build(&serde_json::from_value(json!({"type": "moving_mass", "mass": 1200.0})).unwrap());
    assert_eq!((m.n_dof(), m.wheels[0].contact_mass, m.static_wheel_loads().unwrap()[0]), (0, 1200.0, 1200.0 * GRAVITY));
    let f = build(&serde_json::from_value(json!({"type": "moving_force", "load": 1e5})).unwrap());
    assert_eq!(f.static_wheel_loads().unwrap(), [1e5]);
}

fn truck() -> RigidTruck {
    RigidTruck {
        body_mass: 20000.0,
        pitch_inertia: 1.2e5,
        axle_offsets: vec![3.0, -1.5, -2.8],
        unsprung_masses: vec![700.0, 1000.0, 1000.0],
        suspension_stiffness: vec![4e5, 1e6, 1e6],
        suspension_damping: vec![1e4, 2e4, 2e4],
        tyre_stiffness: vec![1.75e6, 3.5e6, 3.5e6],
        tyre_damping: vec![],
    }
}

#[test]
fn rigid_truck_matrices_and_static_loads() {
    // Two axles: determinate, loads by lever arms.
    let t2 = RigidTruck {
        axle_offsets: vec![3.0, -2.0],
        unsprung_masses: vec![700.0, 900.0],
        suspension_stiffness: vec![4e5, 1e6],
        suspension_damping: vec![1e4, 2e4],
        tyre_stiffness: vec![1.75e6, 3.5e6],
        tyre_damping: vec![100.0, 200.0],
        ..truck()
    };
    let v = build(&VehicleSpec::RigidTruck(t2.clone()));
    let w = v.static_wheel_loads().unwrap();
    let front = (20000.0 * 2.0 / 5.0 + 700.0) * GRAVITY;
    let rear = (20000.0 * 3.0 / 5.0 + 900.0) * GRAVITY;
    assert!((w[0] - front).abs() <= 1e-12 * front && (w[1] - rear).abs() <= 1e-12 * rear, "{w:?}");
    // Hand-derived K: body point i moves z + x_i th; springs k_i between it and axle i.
    let (k1, k2, x1, x2) = (4e5, 1e6, 3.0, -2.0);
    let k_ref = DMatrix::from_row_slice(
        4,
        4,
        &[
            k1 + k2,
            k1 * x1 + k2 * x2,
            -k1,
            -k2,
            k1 * x1 + k2 * x2,
            k1 * x1 * x1 + k2 * x2 * x2,
            -k1 * x1,
            -k2 * x2,
            -k1,
            -k1 * x1,
            k1,
            0.0,
            -k2,
            -k2 * x2,
            0.0,
            k2,
        ],
    );
    assert!(rel_err(&v.stiffness, &k_ref) <= 1e-12);
    assert_eq!((v.wheels[1].tyre_damping, v.damping_on_ground()[(3, 3)]), (200.0, 2e4 + 200.0));
    // Three axles: indeterminate per axle, but the sum and the moment about the CG are not.
    let t3 = truck();
    let v = build(&VehicleSpec::RigidTruck(t3.clone()));
    let w = v.static_wheel_loads().unwrap();
    let total = (20000.0 + 2700.0) * GRAVITY;
    let moment: f64 = w.iter().zip(&t3.axle_offsets).zip(&t3.unsprung_masses).map(|((w, x), m)| (w - m * GRAVITY) * x).sum();
    assert!((w.iter().sum::<f64>() - total).abs() <= 1e-12 * total && moment.abs() <= 1e-10 * total);
    assert!(w.iter().all(|w| *w > 0.0));
}

fn config_field(r: vbikit_core::Result<Vehicle>) -> String {
    match r {
        Err(CoreError::Config { field, .. }) => field,
        other => panic!("expected a ConfigError, got {other:?}"),
    }
}

/// Set every numeric parameter in turn to each bad value; the error must name that field.
fn assert_every_field_checked(spec: &VehicleSpec, bad: &[f64]) {
    let base = serde_json::to_value(spec).unwrap();
    for (key, val) in base.as_object().unwrap() {
        let targets: Vec<(Vec<Value>, String)> = match val {
            Value::Number(_) | Value::Null => vec![(vec![], key.clone())],
            Value::Array(a) => (0..a.len()).map(|i| (vec![json!(i)], format!("{key}[{i}]"))).collect(),
            _ => continue,
        };
        for (path, field) in targets {
            if key == "axle_offsets" {
                continue; // offsets may be negative; checked separately
            }
            for &b in bad {
                let mut s = base.clone();
                match path.first() {
                    None => s[key] = json!(b),
                    Some(i) => s[key][i.as_u64().unwrap() as usize] = json!(b),
                }
                let spec: VehicleSpec = serde_json::from_value(s).unwrap();
                assert_eq!(config_field(spec.build("v")), format!("v.{field}"), "{key} = {b}");
            }
        }
    }
}

#[test]
fn every_bad_parameter_is_refused_naming_its_field() {
    let q2 = VehicleSpec::QuarterCar2(QuarterCar2 {
        sprung_mass: 1.0,
        unsprung_mass: 1.0,
        suspension_stiffness: 1.0,
        suspension_damping: 1.0,
        tyre_stiffness: 1.0,
        tyre_damping: 1.0,
    });
    let specs = [
        json!({"type": "moving_force", "load": 1.0}),
        json!({"type": "moving_mass", "mass": 1.0}),
        json!({"type": "quarter_car_1", "mass": 1.0, "stiffness": 1.0, "damping": 1.0}),
        serde_json::to_value(&q2).unwrap(),
        serde_json::to_value(VehicleSpec::HalfCar(HalfCar { pitch_inertia: Some(1.0), ..asymmetric_half_car() })).unwrap(),
        serde_json::to_value(energy_harvesting_full_car()).unwrap(),
        serde_json::to_value(VehicleSpec::RigidTruck(RigidTruck { tyre_damping: vec![1.0; 3], ..truck() })).unwrap(),
    ];
    for s in specs {
        let spec: VehicleSpec = serde_json::from_value(s).unwrap();
        // -1 and -1e300 break every rule (positive or non-negative); NaN and inf (not JSON) below.
        assert_every_field_checked(&spec, &[-1.0, -1e300]);
    }
    // Zero: refused where the rule is "> 0" (masses, stiffnesses, lengths), allowed for dampers.
    let zero_mass = HalfCar { front_unsprung_mass: 0.0, ..asymmetric_half_car() };
    assert_eq!(config_field(VehicleSpec::HalfCar(zero_mass).build("v")), "v.front_unsprung_mass");
    let undamped = HalfCar { front_suspension_damping: 0.0, rear_suspension_damping: 0.0, ..asymmetric_half_car() };
    assert!(VehicleSpec::HalfCar(undamped).build("v").is_ok());
    // NaN and infinity.
    let nan = FullCar { roll_inertia: f64::NAN, ..full_car_params(&energy_harvesting_full_car()) };
    assert_eq!(config_field(VehicleSpec::FullCar(nan).build("v")), "v.roll_inertia");
    let inf = HalfCar { rear_tyre_damping: f64::INFINITY, ..asymmetric_half_car() };
    assert_eq!(config_field(VehicleSpec::HalfCar(inf).build("v")), "v.rear_tyre_damping");
    // Truck: list lengths, axle order, CG position, too few axles.
    let cases = [
        (RigidTruck { unsprung_masses: vec![700.0, 1000.0], ..truck() }, "v.unsprung_masses"),
        (RigidTruck { tyre_stiffness: vec![1e6; 4], ..truck() }, "v.tyre_stiffness"),
        (RigidTruck { tyre_damping: vec![0.0; 2], ..truck() }, "v.tyre_damping"),
        (RigidTruck { suspension_damping: vec![], ..truck() }, "v.suspension_damping"),
        (RigidTruck { axle_offsets: vec![3.0, -2.8, -1.5], ..truck() }, "v.axle_offsets[2]"),
        (RigidTruck { axle_offsets: vec![3.0, 3.0, -1.5], ..truck() }, "v.axle_offsets[1]"),
        (RigidTruck { axle_offsets: vec![3.0, f64::NAN, -1.5], ..truck() }, "v.axle_offsets[1]"),
        (RigidTruck { axle_offsets: vec![5.0, 3.0, 1.5], ..truck() }, "v.axle_offsets"),
        (RigidTruck { axle_offsets: vec![3.0], unsprung_masses: vec![1.0], ..truck() }, "v.axle_offsets"),
    ];
    for (t, field) in cases {
        assert_eq!(config_field(VehicleSpec::RigidTruck(t).build("v")), field);
    }
    // A misspelt optional field is refused rather than defaulted.
    let mut s = serde_json::to_value(lecture_half_car()).unwrap();
    s["front_tyre_dampng"] = json!(10.0);
    assert!(serde_json::from_value::<VehicleSpec>(s).is_err());
}

#[test]
fn json_examples_deserialize() {
    let half: VehicleSpec = serde_json::from_value(json!({
        "type": "half_car", "sprung_mass": 9000.0, "front_distance": 1.75, "rear_distance": 1.75,
        "front_unsprung_mass": 500.0, "rear_unsprung_mass": 500.0,
        "front_suspension_stiffness": 4500.0, "rear_suspension_stiffness": 4500.0,
        "front_suspension_damping": 2000.0, "rear_suspension_damping": 2000.0,
        "front_tyre_stiffness": 60000.0, "rear_tyre_stiffness": 60000.0
    }))
    .unwrap();
    assert_eq!(half, lecture_half_car());
    let full: VehicleSpec = serde_json::from_value(json!({
        "type": "full_car", "body_mass": 745.2, "roll_inertia": 375.2, "pitch_inertia": 768.8,
        "front_unsprung_mass": 25.35, "rear_unsprung_mass": 68.8,
        "front_suspension_stiffness": 30000.0, "rear_suspension_stiffness": 32500.0,
        "front_suspension_damping": 1000.0, "rear_suspension_damping": 1000.0,
        "front_tyre_stiffness": 181000.0, "rear_tyre_stiffness": 181000.0,
        "front_distance": 1.1161, "rear_distance": 1.2319, "left_distance": 0.6490, "right_distance": 0.6280
    }))
    .unwrap();
    assert_eq!(full, energy_harvesting_full_car());
    let q2: VehicleSpec = serde_json::from_value(json!({
        "type": "quarter_car_2", "sprung_mass": 4500.0, "unsprung_mass": 500.0, "suspension_stiffness": 4500.0,
        "suspension_damping": 2000.0, "tyre_stiffness": 60000.0
    }))
    .unwrap();
    assert_eq!(build(&q2).n_dof(), 2);
    let truck: VehicleSpec = serde_json::from_value(json!({
        "type": "rigid_truck", "body_mass": 20000.0, "pitch_inertia": 1.2e5, "axle_offsets": [3.0, -1.5, -2.8],
        "unsprung_masses": [700.0, 1000.0, 1000.0], "suspension_stiffness": [4e5, 1e6, 1e6],
        "suspension_damping": [1e4, 2e4, 2e4], "tyre_stiffness": [1.75e6, 3.5e6, 3.5e6]
    }))
    .unwrap();
    assert_eq!(truck, VehicleSpec::RigidTruck(self::truck()));
}
