//! The flexible-body truck against independent references: the free–free beam frequency
//! table, an FE free–free beam assembled here, orthonormality by quadrature, and the rigid
//! truck as its n_v = 0 limit (matrices after the change of coordinates, and a whole run).

use nalgebra::{DMatrix, DVector};
use vbikit_core::simulation::{BridgeSpec, SimulationSpec, VehicleRunSpec};
use vbikit_core::structure::{BeamSpec, Damping};
use vbikit_core::vehicle::flexible_body::{free_free_roots, tata_3516c, validation_two_axle, FlexibleTruck, FreeFreeMode};
use vbikit_core::vehicle::library::RigidTruck;
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::CoreError;

/// beta_n L of a free–free beam, the standard table (Blevins, Formulas for Natural Frequency
/// and Mode Shape, table 8-1; Inman, Engineering Vibration, table 6.4).
const TABLE: [f64; 5] = [4.730041, 7.853205, 10.995608, 14.137165, 17.278760];

#[test]
fn roots_match_the_table() {
    let r = free_free_roots(5);
    for (b, t) in r.iter().zip(TABLE) {
        assert!((b - t).abs() < 2e-6, "{b} vs {t}");
    }
    // Higher roots tend to (n + 1/2) pi.
    let r = free_free_roots(30);
    assert!((r[29] - 30.5 * std::f64::consts::PI).abs() < 1e-10);
}

/// Consistent-mass Hermite beam elements, free–free, dense generalized eigenvalues (Cholesky
/// reduction): an independent discretisation of the same beam.
fn fe_free_free_frequencies(l: f64, ei: f64, m: f64, n_el: usize) -> Vec<f64> {
    let n = 2 * (n_el + 1);
    let (mut kk, mut mm) = (DMatrix::<f64>::zeros(n, n), DMatrix::<f64>::zeros(n, n));
    let h = l / n_el as f64;
    let ke = DMatrix::from_row_slice(
        4,
        4,
        &[
            12.0,
            6.0 * h,
            -12.0,
            6.0 * h,
            6.0 * h,
            4.0 * h * h,
            -6.0 * h,
            2.0 * h * h,
            -12.0,
            -6.0 * h,
            12.0,
            -6.0 * h,
            6.0 * h,
            2.0 * h * h,
            -6.0 * h,
            4.0 * h * h,
        ],
    ) * (ei / h.powi(3));
    let me = DMatrix::from_row_slice(
        4,
        4,
        &[
            156.0,
            22.0 * h,
            54.0,
            -13.0 * h,
            22.0 * h,
            4.0 * h * h,
            13.0 * h,
            -3.0 * h * h,
            54.0,
            13.0 * h,
            156.0,
            -22.0 * h,
            -13.0 * h,
            -3.0 * h * h,
            -22.0 * h,
            4.0 * h * h,
        ],
    ) * (m * h / 420.0);
    for e in 0..n_el {
        for a in 0..4 {
            for b in 0..4 {
                kk[(2 * e + a, 2 * e + b)] += ke[(a, b)];
                mm[(2 * e + a, 2 * e + b)] += me[(a, b)];
            }
        }
    }
    let lc = mm.cholesky().unwrap().l();
    let li = lc.try_inverse().unwrap();
    let g: DMatrix<f64> = &li * kk * li.transpose();
    let g = (&g + g.transpose()) * 0.5;
    let mut w: Vec<f64> = g.symmetric_eigenvalues().iter().map(|x| x.max(0.0).sqrt()).collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn elastic_frequencies_within_a_tenth_of_a_percent() {
    let t = tata_3516c();
    let w = t.body_circular_frequencies();
    let (l, ei, m) = (t.length, t.flexural_rigidity.unwrap(), t.mass_per_length);
    let fe = fe_free_free_frequencies(l, ei, m, 60);
    // Two rigid modes at zero to rounding (the dense solve resolves w^2 to eps w_max^2, so
    // w to sqrt(eps) w_max ~ 1e-4 rad/s here), then the elastic ones.
    assert!(fe[0] < 1e-3 * fe[2] && fe[1] < 1e-3 * fe[2], "rigid modes {:?}", &fe[..2]);
    for j in 0..5 {
        let table = TABLE[j].powi(2) * (ei / (m * l.powi(4))).sqrt();
        assert!((w[j] / table - 1.0).abs() < 1e-3, "mode {}: {} vs table {}", j + 1, w[j], table);
        assert!((w[j] / fe[j + 2] - 1.0).abs() < 1e-3, "mode {}: {} vs FE {}", j + 1, w[j], fe[j + 2]);
        println!("mode {}: {:.6} rad/s, table {:.6}, FE {:.6}", j + 1, w[j], table, fe[j + 2]);
    }
}

/// Gauss–Legendre nodes and weights on [0, 1] (n = 20), by Newton on the Legendre polynomial.
fn gauss(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (0.5 * (1.0 + x), 1.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

#[test]
fn body_modes_are_mass_orthonormal_and_free_at_the_ends() {
    let mut t = tata_3516c();
    t.n_modes = 8;
    let (l, m) = (t.length, t.mass_per_length);
    let nm = 2 + t.n_modes;
    let mut gram = DMatrix::<f64>::zeros(nm, nm);
    // Composite 20-point Gauss over 40 panels: exact to rounding for these smooth shapes.
    let g = gauss(20);
    for panel in 0..40 {
        let (a, h) = (panel as f64 * l / 40.0, l / 40.0);
        for &(x, w) in &g {
            let phi = DVector::from_vec(t.body_modes_at(a + h * x));
            gram += m * w * h * &phi * phi.transpose();
        }
    }
    let err = (gram - DMatrix::identity(nm, nm)).amax();
    assert!(err < 1e-10, "mass orthonormality error {err}");
    for beta in free_free_roots(8) {
        let mode = FreeFreeMode::new(beta, l);
        for s in [0.0, l] {
            let [phi, _, d2] = mode.eval(s);
            // Free end: no moment (phi'' = 0); the shape is O(1) there.
            assert!(d2.abs() * (l / beta).powi(2) < 1e-9, "beta {beta}: phi''({s}) = {d2}");
            assert!((phi.abs() - 2.0).abs() < 1e-9, "beta {beta}: |phi({s})| = {phi}");
        }
    }
}

fn rigid_equivalent(f: &FlexibleTruck) -> RigidTruck {
    RigidTruck {
        body_mass: f.body_mass(),
        pitch_inertia: f.pitch_inertia(),
        axle_offsets: f.axle_positions.iter().map(|s| 0.5 * f.length - s).collect(),
        unsprung_masses: f.unsprung_masses.clone(),
        suspension_stiffness: f.suspension_stiffness.clone(),
        suspension_damping: f.suspension_damping.clone(),
        tyre_stiffness: f.tyre_stiffness.clone(),
        tyre_damping: f.tyre_damping.clone(),
    }
}

/// A three-axle flexible truck, asymmetric, with tyre damping (every term shows).
fn three_axle(n_modes: usize, ei: f64) -> FlexibleTruck {
    FlexibleTruck {
        length: 11.0,
        mass_per_length: 1700.0,
        flexural_rigidity: Some(ei),
        n_modes,
        body_damping_ratio: 0.03,
        axle_positions: vec![1.2, 7.3, 8.6],
        unsprung_masses: vec![700.0, 900.0, 950.0],
        suspension_stiffness: vec![1.1e6, 2.2e6, 2.0e6],
        suspension_damping: vec![9e3, 1.4e4, 1.3e4],
        tyre_stiffness: vec![3.5e6, 4.0e6, 4.2e6],
        tyre_damping: vec![500.0, 800.0, 700.0],
    }
}

#[test]
fn rigid_limit_has_the_rigid_truck_matrices() {
    for f in [three_axle(0, 1e7), validation_two_axle()] {
        let flex = VehicleSpec::FlexibleTruck(f.clone()).build("v").unwrap();
        let rigid = VehicleSpec::RigidTruck(rigid_equivalent(&f)).build("v").unwrap();
        // eta = T z_rigid with T = diag(sqrt(M), sqrt(I), 1, ...): M_flex = T^-T M_rigid T^-1.
        let n = rigid.n_dof();
        let mut t_inv = DMatrix::identity(n, n);
        t_inv[(0, 0)] = 1.0 / f.body_mass().sqrt();
        t_inv[(1, 1)] = 1.0 / f.pitch_inertia().sqrt();
        for (a, b, name) in [(&flex.mass, &rigid.mass, "M"), (&flex.damping, &rigid.damping, "C"), (&flex.stiffness, &rigid.stiffness, "K")] {
            let b = t_inv.transpose() * b * &t_inv;
            let err = (a - &b).amax() / b.amax();
            assert!(err < 1e-12, "{name}: {err}");
        }
        let g = t_inv.transpose() * &rigid.gravity_load;
        assert!((&flex.gravity_load - g).amax() < 1e-9 * flex.gravity_load.amax());
        let (wf, wr) = (flex.static_wheel_loads().unwrap(), rigid.static_wheel_loads().unwrap());
        for (a, b) in wf.iter().zip(&wr) {
            assert!((a - b).abs() < 1e-9 * b.abs(), "{a} vs {b}");
        }
        for (a, b) in flex.wheels.iter().zip(&rigid.wheels) {
            assert!((a.x_offset - b.x_offset).abs() < 1e-12);
        }
    }
}

fn run_on_bridge(vehicle: VehicleSpec, speed: f64, dt: f64) -> vbikit_core::simulation::SimulationResult {
    let mut beam = BeamSpec::uniform_spans(&[20.0], 16, 3.7e10, 11150.0);
    beam.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    let spec = SimulationSpec {
        profiles: vec![serde_json::from_value(serde_json::json!({"type": "bump", "start": 6.0, "length": 1.0, "height": 0.01})).unwrap()],
        ..SimulationSpec::new(Some(BridgeSpec::fe(beam)), vec![VehicleRunSpec { approach_length: 2.0, ..VehicleRunSpec::at_speed(vehicle, speed) }], dt)
    };
    vbikit_core::simulate(&spec, &mut |_, _| true).unwrap()
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

#[test]
fn rigid_limit_runs_like_the_rigid_truck() {
    let f = three_axle(0, 1e7);
    let a = run_on_bridge(VehicleSpec::FlexibleTruck(f.clone()), 16.0, 2e-3);
    let b = run_on_bridge(VehicleSpec::RigidTruck(rigid_equivalent(&f)), 16.0, 2e-3);
    let (dc, dw) = (max_rel_diff(&a.contact_force, &b.contact_force), max_rel_diff(&a.displacement, &b.displacement));
    println!("n_v = 0 vs rigid truck: contact force {dc:.2e}, midspan {dw:.2e}");
    assert!(dc < 1e-12 && dw < 1e-12, "contact force {dc}, midspan {dw}");
    // The vehicle DOFs agree after the change of coordinates.
    let (va, vb) = (&a.vehicles[0], &b.vehicles[0]);
    let n = va.dof_names.len();
    let scale: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 {
                f.body_mass().sqrt()
            } else if i == 1 {
                f.pitch_inertia().sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let conv: Vec<f64> = vb.displacement.iter().enumerate().map(|(k, z)| z * scale[k % n]).collect();
    let d = max_rel_diff(&va.displacement, &conv);
    assert!(d < 1e-11, "vehicle DOFs {d}");
}

#[test]
fn a_stiff_body_converges_to_the_rigid_truck() {
    // Elastic modes far above everything else: the response tends to the rigid one like 1/EI.
    let rigid = run_on_bridge(VehicleSpec::RigidTruck(rigid_equivalent(&three_axle(0, 1e7))), 16.0, 2e-3);
    let mut errs = vec![];
    for ei in [1e9, 1e10] {
        let flex = run_on_bridge(VehicleSpec::FlexibleTruck(three_axle(3, ei)), 16.0, 2e-3);
        errs.push(max_rel_diff(&flex.contact_force, &rigid.contact_force));
    }
    println!("stiff body vs rigid: contact force differences {errs:?}");
    assert!(errs[1] < 0.2 * errs[0] && errs[1] < 2e-3, "{errs:?}");
}

#[test]
fn invalid_bodies_are_refused_naming_the_field() {
    let field = |f: FlexibleTruck| match VehicleSpec::FlexibleTruck(f).build("vehicles[0].vehicle") {
        Err(CoreError::Config { field, .. }) => field,
        other => panic!("expected a config error, got {other:?}"),
    };
    let mut f = tata_3516c();
    f.flexural_rigidity = None;
    assert_eq!(field(f), "vehicles[0].vehicle.flexural_rigidity");
    let mut f = tata_3516c();
    f.axle_positions = vec![9.0, 1.4];
    assert_eq!(field(f), "vehicles[0].vehicle.axle_positions[1]");
    let mut f = tata_3516c();
    f.axle_positions = vec![1.0, 5.0];
    assert_eq!(field(f), "vehicles[0].vehicle.axle_positions");
    let mut f = tata_3516c();
    f.axle_positions = vec![1.0, 13.0];
    assert_eq!(field(f), "vehicles[0].vehicle.axle_positions[1]");
    let mut f = tata_3516c();
    f.tyre_stiffness = vec![1e6];
    assert_eq!(field(f), "vehicles[0].vehicle.tyre_stiffness");
    let mut f = tata_3516c();
    f.n_modes = 1000;
    assert_eq!(field(f), "vehicles[0].vehicle.n_modes");
    let mut f = tata_3516c();
    f.body_damping_ratio = 1.5;
    assert_eq!(field(f), "vehicles[0].vehicle.body_damping_ratio");
    // Unknown fields are refused by serde (a misspelt optional field is not ignored).
    let bad = serde_json::json!({"type": "flexible_truck", "length": 12.0, "mass_per_length": 1500.0, "n_modes": 0,
        "axle_positions": [1.0, 9.0], "unsprung_masses": [800.0, 800.0], "suspension_stiffness": [1e6, 1e6],
        "suspension_damping": [1e4, 1e4], "tyre_stiffness": [1e7, 1e7], "tyre_dampng": [1.0, 1.0]});
    assert!(serde_json::from_value::<VehicleSpec>(bad).is_err());
}
