//! Lumped-parameter builder, drive chains and the linear-analysis tools (issue 4).

use nalgebra::{Complex, DMatrix, DVector};
use serde_json::json;
use vbikit_core::linear::discrete::{impulse_response, step_response};
use vbikit_core::linear::{characteristic_polynomial, frequency_response, siso_polynomials, transfer::polyval, undamped_modes, Discrete, Hold, OutputRow};
use vbikit_core::lumped::drives::{drive_chain, three_mass_characteristic_polynomial, three_mass_resonances, two_mass_resonance};
use vbikit_core::lumped::SystemSpec;

fn sys(v: serde_json::Value) -> SystemSpec {
    serde_json::from_value(v).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// The mechanical modelling lecture: two-mass resonance sqrt(K12 (J1+J2)/(J1 J2)); three-mass resonances from a, b.
#[test]
fn drive_chain_resonances_match_seed003_closed_forms() {
    // Illustrative drive parameters (motor 0.02, load 0.05 kg m^2, shaft 800 N m/rad).
    let (j1, j2, k12) = (0.02, 0.05, 800.0);
    let s = drive_chain(&[j1, j2], &[k12], &[]).unwrap().build().unwrap();
    let m = undamped_modes(&s.model.mass, &s.model.stiffness).unwrap();
    assert!(m.omega[0].abs() < 1e-6 * m.omega[1], "rigid mode {}", m.omega[0]);
    let e2 = rel(m.omega[1], two_mass_resonance(j1, j2, k12));
    println!("two-mass resonance rel err {e2:e}");
    assert!(e2 < 1e-10);

    let (j1, j2, j3, k12, k23) = (0.02, 0.01, 0.05, 800.0, 300.0);
    let s = drive_chain(&[j1, j2, j3], &[k12, k23], &[]).unwrap().build().unwrap();
    let m = undamped_modes(&s.model.mass, &s.model.stiffness).unwrap();
    let (w1, w2) = three_mass_resonances(j1, j2, j3, k12, k23);
    let (e1, e3) = (rel(m.omega[1], w1), rel(m.omega[2], w2));
    println!("three-mass resonance rel errs {e1:e} {e3:e}");
    assert!(e1 < 1e-10 && e3 < 1e-10);

    // Characteristic polynomial: our state [theta; omega] adds one rigid (s) factor to the
    // lecture's D(s) of the [omega, T_s] model, and ours is monic: det(sI-A) = s D(s) / (J1 J2 J3).
    let ss = s.model.state_space(&s.model.displacement_outputs()).unwrap();
    let ours = characteristic_polynomial(&ss.a);
    let seed = three_mass_characteristic_polynomial(j1, j2, j3, k12, k23);
    let scale = seed.iter().map(|c| c.abs()).fold(0.0, f64::max) / seed[0];
    for (i, c) in seed.iter().enumerate() {
        let d = (ours[i] - c / seed[0]).abs() / scale;
        assert!(d < 1e-10, "coefficient {i}: {} vs {}", ours[i], c / seed[0]);
    }
    assert!(ours[6].abs() < 1e-10 * scale);
}

/// The mechanical modelling lecture two-mass drive with damping, sensor on J1: omega_1/T =
/// (J2/K s^2 + b/K s + 1) / ((J1+J2) s (J1 J2/(K (J1+J2)) s^2 + b/K s + 1)).
#[test]
fn two_mass_drive_transfer_function_matches_seed003() {
    let (j1, j2, k, b) = (0.02, 0.05, 800.0, 0.4);
    let s = drive_chain(&[j1, j2], &[k], &[b]).unwrap().build().unwrap();
    let mut o = OutputRow::zeros("omega1", 2, 3);
    o.vel[0] = 1.0;
    let ss = s.model.state_space(&[o]).unwrap().select(&[0], &[0]).unwrap();
    let freqs: Vec<f64> = (0..100).map(|i| 0.1 * 1.07f64.powi(i)).collect();
    let h = frequency_response(&ss, &freqs);
    let mut worst = 0.0f64;
    for (f, hf) in freqs.iter().zip(&h) {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let seed = (s * s * (j2 / k) + s * (b / k) + 1.0) / (s * (j1 + j2) * (s * s * (j1 * j2 / (k * (j1 + j2))) + s * (b / k) + 1.0));
        worst = worst.max((hf[(0, 0)] - seed).norm() / seed.norm());
    }
    println!("two-mass drive H rel err {worst:e}");
    assert!(worst < 1e-12);
}

fn two_mass_translational() -> (SystemSpec, [f64; 6]) {
    // The mechanical modelling lecture example: m1 x1'' = -k1 x1 - k2 (x1-x2) - b (x1'-x2') + u, m2 x2'' = -k3 x2 - ...
    let p = [1.5, 2.0, 40.0, 25.0, 60.0, 0.8]; // m1, m2, k1, k2, k3, b (illustrative)
    let s = sys(json!({
        "bodies": [{"type": "mass", "name": "x1", "mass": p[0]}, {"type": "mass", "name": "x2", "mass": p[1]}],
        "elements": [
            {"type": "spring", "a": "x1", "stiffness": p[2]},
            {"type": "spring", "a": "x1", "b": "x2", "stiffness": p[3]},
            {"type": "spring", "a": "x2", "stiffness": p[4]},
            {"type": "damper", "a": "x1", "b": "x2", "damping": p[5]},
            {"type": "force", "a": "x1", "input": "u"}
        ]
    }));
    (s, p)
}

/// The mechanical modelling lecture: X1/U = (m2 s^2 + b s + k2 + k3)/Delta, X2/U = (b s + k2)/Delta with
/// Delta = (m1 s^2 + b s + k1 + k2)(m2 s^2 + b s + k2 + k3) - (b s + k2)^2, at 100 frequencies.
#[test]
fn two_mass_translational_transfer_functions_match_seed003() {
    let (spec, [m1, m2, k1, k2, k3, b]) = two_mass_translational();
    let s = spec.build().unwrap();
    let ss = s.model.state_space(&s.model.displacement_outputs()).unwrap();
    let freqs: Vec<f64> = (0..100).map(|i| 0.01 * 1.08f64.powi(i)).collect();
    let h = frequency_response(&ss, &freqs);
    let (n1, d1) = siso_polynomials(&ss, 0, 0).unwrap();
    let (n2, d2) = siso_polynomials(&ss, 1, 0).unwrap();
    let (mut worst, mut worst_poly) = (0.0f64, 0.0f64);
    for (f, hf) in freqs.iter().zip(&h) {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let delta = (s * s * m1 + s * b + k1 + k2) * (s * s * m2 + s * b + k2 + k3) - (s * b + k2) * (s * b + k2);
        let g1 = (s * s * m2 + s * b + k2 + k3) / delta;
        let g2 = (s * b + k2) / delta;
        worst = worst.max((hf[(0, 0)] - g1).norm() / g1.norm()).max((hf[(1, 0)] - g2).norm() / g2.norm());
        let p1 = polyval(&n1, s) / polyval(&d1, s);
        let p2 = polyval(&n2, s) / polyval(&d2, s);
        worst_poly = worst_poly.max((p1 - g1).norm() / g1.norm()).max((p2 - g2).norm() / g2.norm());
    }
    println!("seed 003 two-mass H rel err: state space {worst:e}, polynomials {worst_poly:e}");
    assert!(worst < 1e-12 && worst_poly < 1e-12);
}

/// The mechanical modelling lecture cart example: m y'' + b y' + k y = b u' + k u, G = (b s + k)/(m s^2 + b s + k):
/// base motion through a damper (the u' input) handled exactly by the shifted state.
#[test]
fn base_motion_through_damper_matches_seed003_cart() {
    let (m, b, k) = (2.0, 3.0, 50.0);
    let s = sys(json!({
        "bodies": [{"type": "mass", "name": "y", "mass": m}],
        "elements": [
            {"type": "spring", "a": "y", "stiffness": k, "base_input": "u"},
            {"type": "damper", "a": "y", "damping": b, "base_input": "u"}
        ]
    }))
    .build()
    .unwrap();
    let ss = s.model.state_space(&s.model.displacement_outputs()).unwrap();
    let freqs: Vec<f64> = (0..100).map(|i| 0.01 * 1.08f64.powi(i)).collect();
    let mut worst = 0.0f64;
    for (f, hf) in freqs.iter().zip(frequency_response(&ss, &freqs)) {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let g = (s * b + k) / (s * s * m + s * b + k);
        worst = worst.max((hf[(0, 0)] - g).norm() / g.norm());
    }
    assert!(worst < 1e-12, "{worst:e}");
    // Step response of a base step: y(0+) = 0 (no impulse), y -> 1.
    let y = step_response(&ss, 0, 1e-3, 20001).unwrap();
    assert!(y[0].abs() < 1e-15 && (y[20000] - 1.0).abs() < 1e-6);
}

/// Gear: reflected inertia J_M + J_L (N1/N2)^2, load-side shaft stiffness reflected by
/// (N1/N2)^2; rack/pulley J = m r^2; series springs 1/(1/k1+1/k2); parallel dampers c1+c2.
#[test]
fn gear_rack_series_parallel() {
    let (jm, jl, r, kl) = (0.01, 0.4, 0.25, 900.0);
    let s = sys(json!({
        "bodies": [{"type": "rotor", "name": "motor", "inertia": jm}, {"type": "rotor", "name": "load", "inertia": jl}],
        "elements": [{"type": "gear", "driver": "motor", "driven": "load", "ratio": r}, {"type": "spring", "a": "load", "stiffness": kl}]
    }))
    .build()
    .unwrap();
    assert_eq!(s.model.n_dof(), 1);
    assert!(rel(s.model.mass[(0, 0)], jm + jl * r * r) < 1e-15);
    assert!(rel(s.model.stiffness[(0, 0)], kl * r * r) < 1e-15);

    let (m, rad) = (12.0, 0.15);
    let s = sys(json!({
        "bodies": [{"type": "rotor", "name": "drum", "inertia": jm}, {"type": "mass", "name": "cage", "mass": m}],
        "elements": [{"type": "rack_pinion", "rotor": "drum", "mass": "cage", "radius": rad}]
    }))
    .build()
    .unwrap();
    assert!(rel(s.model.mass[(0, 0)], jm + m * rad * rad) < 1e-15);

    let (k1, k2, c1, c2) = (300.0, 700.0, 4.0, 9.0);
    let s = sys(json!({
        "bodies": [{"type": "mass", "name": "a", "mass": 1.0}, {"type": "mass", "name": "b", "mass": 1.0}],
        "elements": [
            {"type": "series_springs", "a": "a", "b": "b", "stiffnesses": [k1, k2]},
            {"type": "parallel_dampers", "a": "a", "b": "b", "dampings": [c1, c2]},
            {"type": "parallel_springs", "a": "b", "stiffnesses": [k1, k2]},
            {"type": "series_dampers", "a": "b", "dampings": [c1, c2]}
        ]
    }))
    .build()
    .unwrap();
    let ks = 1.0 / (1.0 / k1 + 1.0 / k2);
    assert!(rel(s.model.stiffness[(0, 0)], ks) < 1e-15 && rel(s.model.stiffness[(0, 1)], -ks) < 1e-15);
    assert!(rel(s.model.stiffness[(1, 1)], ks + k1 + k2) < 1e-15);
    assert!(rel(s.model.damping[(0, 0)], c1 + c2) < 1e-15);
    assert!(rel(s.model.damping[(1, 1)], c1 + c2 + 1.0 / (1.0 / c1 + 1.0 / c2)) < 1e-15);
}

/// Exact ZOH/FOH stepping equals a fine RK4 integration of the same system to 1e-9, and
/// Newmark (average acceleration) at a small step agrees.
#[test]
fn exact_discrete_stepping_matches_fine_integration() {
    let (spec, _) = two_mass_translational();
    let s = spec.build().unwrap();
    let ss = s.model.state_space(&s.model.displacement_outputs()).unwrap();
    let dt = 0.01;
    let n_t = 501;
    let u: Vec<f64> = (0..n_t).map(|k| (1.3 * k as f64 * dt).sin() + 0.5).collect();
    for hold in [Hold::Zoh, Hold::Foh] {
        let d = Discrete::new(&ss, dt, hold).unwrap();
        let (_, xs) = d.simulate(&[0.0; 4], &u).unwrap();
        // RK4 with 100 sub-steps per sample, input held or interpolated the same way.
        let a = &ss.a;
        let b = ss.b.column(0).into_owned();
        let mut x = DVector::zeros(4);
        let sub = 100;
        let h = dt / sub as f64;
        let mut worst = 0.0f64;
        let scale = xs.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for k in 0..n_t - 1 {
            let (u0, u1) = (u[k], if hold == Hold::Foh { u[k + 1] } else { u[k] });
            let uf = |t: f64| u0 + (u1 - u0) * t / dt;
            for j in 0..sub {
                let t = j as f64 * h;
                let f = |x: &DVector<f64>, t: f64| a * x + &b * uf(t);
                let k1 = f(&x, t);
                let k2 = f(&(&x + &k1 * (h / 2.0)), t + h / 2.0);
                let k3 = f(&(&x + &k2 * (h / 2.0)), t + h / 2.0);
                let k4 = f(&(&x + &k3 * h), t + h);
                x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            }
            for i in 0..4 {
                worst = worst.max((x[i] - xs[(k + 1) * 4 + i]).abs() / scale);
            }
        }
        println!("{hold:?}: exact vs RK4 max rel err {worst:e}");
        assert!(worst < 1e-9);
    }
    // Newmark at dt/10 on the same (FOH-like, continuous) input.
    let fine = 10;
    let dtn = dt / fine as f64;
    let nn = (n_t - 1) * fine + 1;
    let un: Vec<f64> = (0..nn).map(|k| (1.3 * k as f64 * dtn).sin() + 0.5).collect();
    let f: Vec<f64> = un.iter().flat_map(|&v| [v, 0.0]).collect();
    let a0 = s.model.mass.clone().try_inverse().unwrap() * DVector::from_vec(vec![un[0], 0.0]);
    let nm = vbikit_core::integrate::newmark_beta(
        &s.model.mass,
        &s.model.damping,
        &s.model.stiffness,
        &f,
        dtn,
        [&[0.0, 0.0], &[0.0, 0.0], a0.as_slice()],
        0.5,
        0.25,
    )
    .unwrap();
    let d = Discrete::new(&ss, dtn, Hold::Foh).unwrap();
    let (_, xs) = d.simulate(&[0.0; 4], &un).unwrap();
    let scale = xs.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let worst = (0..nn).map(|k| (0..2).map(|i| (nm.displacement[k * 2 + i] - xs[k * 4 + i]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max) / scale;
    println!("Newmark (dt {dtn}) vs exact FOH max rel err {worst:e}");
    assert!(worst < 1e-4);
}

/// The impulse response is the derivative of the step response.
#[test]
fn impulse_is_derivative_of_step() {
    let (spec, _) = two_mass_translational();
    let s = spec.build().unwrap();
    let ss = s.model.state_space(&s.model.displacement_outputs()).unwrap();
    let dt = 1e-4;
    let st = step_response(&ss, 0, dt, 2001).unwrap();
    let im = impulse_response(&ss, 0, dt, 2001).unwrap().outputs;
    let k = 1000;
    let deriv = (st[(k + 1) * 2] - st[(k - 1) * 2]) / (2.0 * dt);
    assert!(rel(deriv, im[k * 2]) < 1e-6, "{deriv} vs {}", im[k * 2]);
}

#[test]
fn bad_input_names_the_element() {
    let err = |v: serde_json::Value| sys(v).build().unwrap_err().to_string();
    let e = err(json!({"bodies": [{"type": "mass", "name": "a", "mass": 1.0}, {"type": "mass", "name": "lonely", "mass": 1.0}],
        "elements": [{"type": "spring", "a": "a", "stiffness": 1.0}]}));
    assert!(e.contains("bodies[1]") && e.contains("not connected"), "{e}");
    let e = err(json!({"bodies": [{"type": "mass", "name": "a", "mass": 0.0}], "elements": [{"type": "spring", "a": "a", "stiffness": 1.0}]}));
    assert!(e.contains("bodies[0].mass"), "{e}");
    let e = err(json!({"bodies": [{"type": "rotor", "name": "m", "inertia": 1.0}, {"type": "rotor", "name": "l", "inertia": 1.0}],
        "elements": [{"type": "gear", "driver": "m", "driven": "l", "ratio": 0.0}]}));
    assert!(e.contains("elements[0].ratio"), "{e}");
    let e = err(json!({"bodies": [{"type": "mass", "name": "a", "mass": 1.0}], "elements": [{"type": "spring", "a": "nope", "stiffness": 1.0}]}));
    assert!(e.contains("elements[0].a"), "{e}");
    // A free two-mass chain (no stiffness to ground) has no static solution.
    let s = drive_chain(&[1.0, 2.0], &[10.0], &[]).unwrap().build().unwrap();
    let e = s.static_response(&[1.0, 0.0, 0.0]).unwrap_err().to_string();
    assert!(e.contains("mechanism") && e.contains("J1"), "{e}");
}

#[test]
fn static_response_of_grounded_chain() {
    let (spec, [_, _, k1, k2, k3, _]) = two_mass_translational();
    let s = spec.build().unwrap();
    let x = s.static_response(&[1.0]).unwrap();
    let k = DMatrix::from_row_slice(2, 2, &[k1 + k2, -k2, -k2, k2 + k3]);
    let exact = k.try_inverse().unwrap() * DVector::from_vec(vec![1.0, 0.0]);
    assert!((x - exact).norm() < 1e-14);
}

// ---- damped complex modes, robust transfer polynomials, impulse with feedthrough ----------

use vbikit_core::linear::ride::RideSpec;
use vbikit_core::linear::{complex_modes, faddeev_leverrier, SecondOrder, StateSpace};

fn second_order(m: DMatrix<f64>, c: DMatrix<f64>, k: DMatrix<f64>) -> SecondOrder {
    let n = m.nrows();
    let mut b0 = DMatrix::zeros(n, 1);
    b0[(0, 0)] = 1.0;
    SecondOrder {
        dof_names: (0..n).map(|i| format!("x{i}")).collect(),
        input_names: vec!["f".into()],
        mass: m,
        damping: c,
        stiffness: k,
        b0,
        b1: DMatrix::zeros(n, 1),
    }
}

/// `max_k ||A phi_k - lambda_k phi_k|| / (||A|| ||phi_k||)`.
fn eig_residual(a: &DMatrix<f64>, modes: &[vbikit_core::linear::ComplexMode]) -> f64 {
    let ac = a.map(|v| Complex::new(v, 0.0));
    let an = a.norm();
    modes.iter().map(|m| (&ac * &m.shape - &m.shape * m.mode.eigenvalue).norm() / (an * m.shape.norm())).fold(0.0, f64::max)
}

/// 1 DOF `m x'' + c x' + k x = f`: lambda = -zeta w +- j w sqrt(1 - zeta^2) and, normalised to
/// unit displacement, phi = [1, lambda] (closed form).
#[test]
fn complex_modes_one_dof_closed_form() {
    let (m, c, k) = (2.0, 3.0, 50.0);
    let so = second_order(DMatrix::from_element(1, 1, m), DMatrix::from_element(1, 1, c), DMatrix::from_element(1, 1, k));
    let ss = so.state_space(&so.displacement_outputs()).unwrap();
    let modes = complex_modes(&ss.a, 1).unwrap();
    let (w, z) = ((k / m).sqrt(), c / (2.0 * (k * m).sqrt()));
    assert_eq!(modes.len(), 2);
    for (md, sign) in modes.iter().zip([-1.0, 1.0]) {
        let l = Complex::new(-z * w, sign * w * (1.0 - z * z).sqrt());
        assert!((md.mode.eigenvalue - l).norm() < 1e-12 * w, "{} vs {l}", md.mode.eigenvalue);
        assert!((md.shape[0] - 1.0).norm() == 0.0 && (md.shape[1] - l).norm() < 1e-12 * w, "{:?}", md.shape);
        assert!((md.mode.damping_ratio - z).abs() < 1e-12);
    }
    assert!(eig_residual(&ss.a, &modes) < 1e-12);
}

/// Rayleigh damping C = alpha M + beta K on a 3-DOF chain: every complex mode's displacement
/// part is the undamped shape (scaled to unit largest component), and lambda follows from
/// zeta_i = alpha / (2 w_i) + beta w_i / 2.
#[test]
fn complex_modes_rayleigh_damping_keep_undamped_shapes() {
    let m = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 1.5, 1.0]));
    let (k1, k2, k3) = (400.0, 300.0, 200.0);
    let k = DMatrix::from_row_slice(3, 3, &[k1 + k2, -k2, 0.0, -k2, k2 + k3, -k3, 0.0, -k3, k3]);
    let (alpha, beta) = (0.8, 2e-3);
    let so = second_order(m.clone(), &m * alpha + &k * beta, k.clone());
    let ss = so.state_space(&so.displacement_outputs()).unwrap();
    let modes = complex_modes(&ss.a, 3).unwrap();
    let res = eig_residual(&ss.a, &modes);
    let und = undamped_modes(&m, &k).unwrap();
    let mut worst_shape = 0.0f64;
    let mut worst_lambda = 0.0f64;
    for (j, pair) in modes.chunks(2).enumerate() {
        let wj = und.omega[j];
        let zj = alpha / (2.0 * wj) + beta * wj / 2.0;
        let phi = und.shapes.column(j);
        let scale = phi[phi.iamax()];
        let phi = phi / scale;
        for md in pair {
            let l = Complex::new(-zj * wj, md.mode.eigenvalue.im.signum() * wj * (1.0 - zj * zj).sqrt());
            worst_lambda = worst_lambda.max((md.mode.eigenvalue - l).norm() / wj);
            for i in 0..3 {
                worst_shape = worst_shape.max((md.shape[i] - phi[i]).norm());
                // Velocity part = lambda x displacement part (state [q; q']).
                worst_shape = worst_shape.max((md.shape[3 + i] - md.shape[i] * md.mode.eigenvalue).norm() / md.mode.eigenvalue.norm());
            }
        }
    }
    println!("Rayleigh 3-DOF: eig residual {res:e}, shape err {worst_shape:e}, lambda err {worst_lambda:e}");
    assert!(res < 1e-10 && worst_shape < 1e-10 && worst_lambda < 1e-10);
}

/// The energy-harvesting suspension paper's car (non-proportional damping): A phi = lambda phi for all 14 complex modes.
#[test]
fn complex_modes_of_seed004_car_satisfy_eigen_equation() {
    let rm = RideSpec::default().model().unwrap();
    let modes = complex_modes(&rm.ss.a, 7).unwrap();
    let res = eig_residual(&rm.ss.a, &modes);
    println!("seed 004 car: eig residual {res:e}");
    assert!(res < 1e-10);
    for md in &modes {
        let (imax, _) = md.shape.rows(0, 7).iter().enumerate().fold((0, 0.0), |b, (i, z)| if z.norm() > b.1 { (i, z.norm()) } else { b });
        assert!(md.shape[imax] == Complex::new(1.0, 0.0));
    }
}

/// Relative error of `num/den (j w)` against `H(j w)` from the direct solve of
/// (jw I - A) x = b, at each frequency, with the Horner forward-error scale of each point:
/// `kappa = sum|num_i||s|^i / |num(s)| + sum|den_i||s|^i / |den(s)|` (a polynomial evaluated
/// from coefficients exact to rounding u is wrong by up to ~ 2 n u kappa, whatever algorithm
/// produced the coefficients). Returns `(max error, max error / (u kappa))`.
fn poly_vs_direct(ss: &StateSpace, o: usize, i: usize, freqs: &[f64], poly: Option<(Vec<f64>, Vec<f64>)>) -> (f64, f64) {
    let (num, den) = poly.unwrap_or_else(|| siso_polynomials(ss, o, i).unwrap());
    let h = frequency_response(ss, freqs);
    let absval = |c: &[f64], s: f64| c.iter().fold(0.0, |acc, &v| acc * s + v.abs());
    let (mut worst, mut worst_scaled) = (0.0f64, 0.0f64);
    for (&f, hf) in freqs.iter().zip(&h) {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let (pn, pd) = (polyval(&num, s), polyval(&den, s));
        let e = (pn / pd - hf[(o, i)]).norm() / hf[(o, i)].norm();
        let kappa = absval(&num, s.im) / pn.norm() + absval(&den, s.im) / pd.norm();
        worst = worst.max(e);
        worst_scaled = worst_scaled.max(e / (f64::EPSILON * kappa));
    }
    (worst, worst_scaled)
}

/// 7-DOF (14-state) car: every output from front-left road input and from a damper force, at
/// 200 log-spaced frequencies 0.05..100 Hz.
#[test]
fn transfer_polynomials_of_14_state_car_match_direct_solve() {
    let rm = RideSpec::default().model().unwrap();
    let freqs: Vec<f64> = (0..200).map(|i| 0.05 * (2000f64).powf(i as f64 / 199.0)).collect();
    let mut worst = 0.0f64;
    for o in 0..15 {
        for i in [0, 2, 4] {
            let e = poly_vs_direct(&rm.ss, o, i, &freqs, None).0;
            if e > 1e-8 {
                println!("pair o={o} i={i}: {e:e} num {:?}", siso_polynomials(&rm.ss, o, i).unwrap().0);
            }
            worst = worst.max(e);
        }
    }
    println!("14-state car: polynomial vs direct H max rel err {worst:e}");
    assert!(worst < 1e-8);
}

/// A 15-mass chain (30 states), grounded at mass 0, dampers in parallel with the springs:
/// force at mass 0 to every displacement, against the direct solve at 200 frequencies
/// 0.01..100 Hz. Each returned pair must match (to 1e-6, the check tolerance); far outputs are
/// refused with a ConfigError (their numerator spans too many decades) rather than returned
/// wrong. Faddeev–LeVerrier's error on the driving point is printed for comparison.
#[test]
fn transfer_polynomials_of_30_state_chain_match_direct_solve_or_refuse() {
    let n = 15;
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    for i in 0..n {
        m[(i, i)] = 1.0 + 0.1 * i as f64;
        let (ki, ci) = (1000.0 + 50.0 * i as f64, 2.0 + 0.3 * i as f64);
        k[(i, i)] += ki;
        c[(i, i)] += ci;
        if i > 0 {
            k[(i - 1, i - 1)] += ki;
            k[(i - 1, i)] -= ki;
            k[(i, i - 1)] -= ki;
            c[(i - 1, i - 1)] += ci;
            c[(i - 1, i)] -= ci;
            c[(i, i - 1)] -= ci;
        }
    }
    let so = second_order(m, c, k);
    let ss = so.state_space(&so.displacement_outputs()).unwrap();
    let freqs: Vec<f64> = (0..200).map(|i| 0.01 * (1e4f64).powf(i as f64 / 199.0)).collect();
    let (mut worst, mut ok) = (0.0f64, vec![]);
    for o in 0..n {
        match siso_polynomials(&ss, o, 0) {
            Ok(p) => {
                let (e, sc) = poly_vs_direct(&ss, o, 0, &freqs, Some(p));
                println!("chain output {o}: {e:e} (/ u kappa: {sc:e})");
                worst = worst.max(e);
                ok.push(o);
            }
            Err(err) => {
                let msg = err.to_string();
                println!("chain output {o}: refused: {msg}");
                assert!(msg.contains("transfer_function") && msg.contains("numerically unreliable"), "{msg}");
            }
        }
    }
    let sub = ss.select(&[0], &[0]).unwrap();
    let den_fl = faddeev_leverrier(&sub.a);
    let shifted = faddeev_leverrier(&(&sub.a - &sub.b * &sub.c));
    let num_fl: Vec<f64> = shifted.iter().zip(&den_fl).map(|(s, p)| s - p).collect();
    let fl = poly_vs_direct(&sub, 0, 0, &freqs, Some((num_fl, den_fl))).0;
    println!("30-state chain: outputs {ok:?} returned, max rel err {worst:e} (Faddeev-LeVerrier on output 0: {fl:e})");
    assert!(ok.contains(&0) && ok.contains(&1), "the driving point and its neighbour must be representable");
    assert!(worst < 1e-6);
}

/// 1 DOF, acceleration output: H = s^2 / (m s^2 + c s + k) = 1/m + regular part, so the
/// impulse response is delta(t)/m plus h''(t) with h(t) = e^{-a t} sin(wd t) / (m wd),
/// h''(t) = e^{-a t} ((a^2 - wd^2) sin(wd t) - 2 a wd cos(wd t)) / (m wd); displacement
/// output gives h(t) and no Dirac. Also: the step response jumps by D and its derivative is
/// the regular impulse response.
#[test]
fn impulse_response_one_dof_closed_form_with_feedthrough() {
    let (m, c, k) = (2.0, 3.0, 50.0);
    let so = second_order(DMatrix::from_element(1, 1, m), DMatrix::from_element(1, 1, c), DMatrix::from_element(1, 1, k));
    let mut disp = OutputRow::zeros("x", 1, 1);
    disp.disp[0] = 1.0;
    let mut acc = OutputRow::zeros("a", 1, 1);
    acc.acc[0] = 1.0;
    let ss = so.state_space(&[disp, acc]).unwrap();
    let (dt, n_t) = (1e-3, 3001);
    let imp = impulse_response(&ss, 0, dt, n_t).unwrap();
    assert!(imp.direct_feedthrough[0] == 0.0 && (imp.direct_feedthrough[1] - 1.0 / m).abs() < 1e-15, "{:?}", imp.direct_feedthrough);
    let a = c / (2.0 * m);
    let wd = (k / m - a * a).sqrt();
    let (mut e_x, mut e_a) = (0.0f64, 0.0f64);
    for j in 0..n_t {
        let t = j as f64 * dt;
        let (s, co) = (wd * t).sin_cos();
        let h = (-a * t).exp() * s / (m * wd);
        let h2 = (-a * t).exp() * ((a * a - wd * wd) * s - 2.0 * a * wd * co) / (m * wd);
        e_x = e_x.max((imp.outputs[j * 2] - h).abs() / (1.0 / (m * wd)));
        e_a = e_a.max((imp.outputs[j * 2 + 1] - h2).abs() / (wd / m));
    }
    println!("1-DOF impulse vs closed form: displacement {e_x:e}, acceleration {e_a:e}");
    assert!(e_x < 1e-10 && e_a < 1e-10);
    // Step: y(0) = D (the jump), and dy/dt = regular impulse part (central differences, O(dt^2)).
    let st = step_response(&ss, 0, dt, n_t).unwrap();
    assert!((st[1] - 1.0 / m).abs() < 1e-15 && st[0] == 0.0);
    let mut e_d = 0.0f64;
    for j in 1..n_t - 1 {
        for o in 0..2 {
            let d = (st[(j + 1) * 2 + o] - st[(j - 1) * 2 + o]) / (2.0 * dt);
            e_d = e_d.max((d - imp.outputs[j * 2 + o]).abs() / [1.0 / (m * wd), wd / m][o]);
        }
    }
    println!("d(step)/dt vs impulse: {e_d:e}");
    // Central-difference error ~ dt^2 |y'''| / 6 ~ 1e-6 * wd^2 relative to the scale used.
    assert!(e_d < 1e-5);
}
