//! Physics checks of the beam FE, its modal form and the eigen solvers, each against an
//! independent reference named in the test. Measured errors are printed (`--nocapture`).

use std::f64::consts::PI;

use vbikit_core::structure::eigen::{dense_generalized_eigenvalues, lanczos_max_eigenvalue_with, sym_eigen, Accurate, DENSE_EIGEN_MAX_DOF};
use vbikit_core::structure::fe::DENSE_OMEGA_MAX_DOF;
use vbikit_core::structure::modal::{modal_analysis_with, EigenMethod};
use vbikit_core::structure::{modal_analysis, static_response, BeamSpec, Damping, FeBeam, ModalBeam, ShapeVec, Structure, Support, SupportKind};
use vbikit_core::CoreError;

/// The VBI lecture bridge: EI [N m^2], rho A [kg/m], L [m], 20 elements.
const EI: f64 = 156e9;
const RHOA: f64 = 3000.0;
const L: f64 = 100.0;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn simply_supported(n_el: usize) -> FeBeam {
    FeBeam::new(&BeamSpec::uniform_spans(&[L], n_el, EI, RHOA), "bridge").expect("valid beam")
}

fn with_supports(n_el: usize, supports: Vec<Support>) -> BeamSpec {
    let mut s = BeamSpec::uniform_spans(&[L], n_el, EI, RHOA);
    s.supports = supports;
    s
}

fn field_of(e: CoreError) -> String {
    match e {
        CoreError::Config { field, .. } => field,
        other => panic!("expected a ConfigError, got {other:?}"),
    }
}

/// Free-DOF index of the w DOF of `node`.
fn w_dof(fe: &FeBeam, node: usize) -> usize {
    fe.dof_map().free(2 * node).expect("free w")
}

#[test]
fn simply_supported_frequencies_match_euler_bernoulli() {
    // Reference: w_n = (n pi / L)^2 sqrt(EI / rhoA) (e.g. Clough & Penzien, Dynamics of
    // Structures, eq. 18-12).
    let fe = simply_supported(20);
    let modes = modal_analysis(&fe, 5).unwrap();
    for n in 1..=5 {
        let exact = (n as f64 * PI / L).powi(2) * (EI / RHOA).sqrt();
        let e = rel(modes.circular_frequencies[n - 1], exact);
        eprintln!("SS mode {n}: w = {:.6} rad/s, rel. error {e:.2e}", modes.circular_frequencies[n - 1]);
        assert!(e < 1e-3);
        // FE with consistent mass is an upper bound (Rayleigh–Ritz).
        assert!(modes.circular_frequencies[n - 1] >= exact * (1.0 - 1e-12));
    }
}

#[test]
fn two_span_first_frequency_equals_single_span() {
    // Reference: the first mode of two equal continuous spans is antisymmetric, with zero
    // moment at the middle support, i.e. each span vibrates as a simply supported beam:
    // w_1 = (pi / L_span)^2 sqrt(EI / rhoA).
    let fe = FeBeam::new(&BeamSpec::uniform_spans(&[L, L], 20, EI, RHOA), "bridge").unwrap();
    let modes = modal_analysis(&fe, 2).unwrap();
    let exact = (PI / L).powi(2) * (EI / RHOA).sqrt();
    let e = rel(modes.circular_frequencies[0], exact);
    eprintln!("two-span w1 rel. error {e:.2e}");
    assert!(e < 1e-3);
    // Second mode is symmetric (propped cantilever per span, beta L = 3.9266): w2 > w1.
    let w2 = (3.926_602_312 / L).powi(2) * (EI / RHOA).sqrt();
    assert!(rel(modes.circular_frequencies[1], w2) < 1e-3);
}

#[test]
fn central_point_load_simply_supported() {
    // Reference: midspan deflection -P L^3 / (48 EI), midspan moment P L / 4 (sagging
    // positive) (Roark's Formulas, table 8.1 case 1e). Nodal values are exact for Hermitian
    // elements under nodal loads.
    let p = 1.0e5;
    let fe = simply_supported(20);
    let u = static_response(&fe, &[(L / 2.0, -p)]).unwrap();
    let w_mid = fe.deflection_at(&u, L / 2.0);
    let exact = -p * L.powi(3) / (48.0 * EI);
    let e = rel(w_mid, exact);
    eprintln!("SS midspan deflection rel. error {e:.2e}");
    assert!(e < 1e-9);
    assert!(rel(fe.nodal_displacements(&u)[10], exact) < 1e-9);
    // Moment: linear between nodes, so the element cubic is exact everywhere.
    let em = rel(fe.moment_at(&u, L / 2.0), p * L / 4.0);
    let eq = rel(fe.moment_at(&u, 0.3 * L), p * 0.3 * L / 2.0);
    eprintln!("SS midspan moment rel. error {em:.2e}, at 0.3 L {eq:.2e}");
    assert!(em < 1e-9 && eq < 1e-9);
}

#[test]
fn point_load_inside_an_element_gives_exact_nodal_deflections() {
    // Reference: simply supported beam, load P at x = a (b = L - a):
    // w(x) = -P b x (L^2 - b^2 - x^2) / (6 L EI) for x <= a, and the mirror image for x >= a
    // (Roark table 8.1 case 1e). Prismatic Hermitian elements with consistent loads reproduce
    // the nodal values exactly (Tong, AIAA J. 7, 1969).
    let p = 2.0e5;
    let n_el = 21; // midspan falls inside element 10
    let fe = simply_supported(n_el);
    let a = 0.5 * L;
    let b = L - a;
    let u = static_response(&fe, &[(a, -p)]).unwrap();
    let w = fe.nodal_displacements(&u);
    let mut worst = 0.0f64;
    for (i, &x) in fe.node_x().iter().enumerate() {
        let exact = if x <= a {
            -p * b * x * (L * L - b * b - x * x) / (6.0 * L * EI)
        } else {
            let xr = L - x;
            -p * a * xr * (L * L - a * a - xr * xr) / (6.0 * L * EI)
        };
        let scale = p * L.powi(3) / (48.0 * EI);
        worst = worst.max((w[i] - exact).abs() / scale);
    }
    eprintln!("off-node load: worst nodal deflection error / (PL^3/48EI) = {worst:.2e}");
    assert!(worst < 1e-9);
}

#[test]
fn cantilever_and_fixed_fixed() {
    let p = 1.0e5;
    // Reference: cantilever tip deflection -P L^3 / (3 EI) (Roark table 8.1 case 1a).
    let cant = FeBeam::new(&with_supports(20, vec![Support { node: 0, kind: SupportKind::Fixed }]), "bridge").unwrap();
    let u = static_response(&cant, &[(L, -p)]).unwrap();
    let e_tip = rel(cant.deflection_at(&u, L), -p * L.powi(3) / (3.0 * EI));
    // Reference: fixed-fixed midspan deflection -P L^3 / (192 EI) (Roark case 1d).
    let ff =
        FeBeam::new(&with_supports(20, vec![Support { node: 0, kind: SupportKind::Fixed }, Support { node: 20, kind: SupportKind::Fixed }]), "bridge").unwrap();
    let u = static_response(&ff, &[(L / 2.0, -p)]).unwrap();
    let e_ff = rel(ff.deflection_at(&u, L / 2.0), -p * L.powi(3) / (192.0 * EI));
    // Reference: cantilever w1 = (1.8751 / L)^2 sqrt(EI / rhoA), beta1 L = 1.875104068711961
    // the first root of cos(x) cosh(x) = -1.
    let w1 = modal_analysis(&cant, 1).unwrap().circular_frequencies[0];
    let e_w1 = rel(w1, (1.875_104_068_711_961 / L).powi(2) * (EI / RHOA).sqrt());
    eprintln!("cantilever tip rel. error {e_tip:.2e}, fixed-fixed midspan {e_ff:.2e}, cantilever w1 {e_w1:.2e}");
    assert!(e_tip < 1e-9 && e_ff < 1e-9 && e_w1 < 1e-3);
}

#[test]
fn stiff_vertical_springs_reproduce_pinned_supports_and_mechanism_is_refused() {
    // Reference: a spring support of stiffness k -> infinity is a pinned support; the
    // difference is O(EI / (k L^3)).
    let k = 1e9 * EI / L.powi(3);
    let springs = FeBeam::new(
        &with_supports(
            20,
            vec![
                Support { node: 0, kind: SupportKind::VerticalSpring { stiffness: k } },
                Support { node: 20, kind: SupportKind::VerticalSpring { stiffness: k } },
            ],
        ),
        "bridge",
    )
    .unwrap();
    let pinned = simply_supported(20);
    let p = 1.0e5;
    let us = static_response(&springs, &[(L / 2.0, -p)]).unwrap();
    let up = static_response(&pinned, &[(L / 2.0, -p)]).unwrap();
    let e_def = rel(springs.deflection_at(&us, L / 2.0), pinned.deflection_at(&up, L / 2.0));
    let ws = modal_analysis(&springs, 3).unwrap().circular_frequencies;
    let wp = modal_analysis(&pinned, 3).unwrap().circular_frequencies;
    let e_w = (0..3).map(|i| rel(ws[i], wp[i])).fold(0.0, f64::max);
    eprintln!("stiff springs vs pinned: deflection {e_def:.2e}, frequencies {e_w:.2e}");
    assert!(e_def < 1e-6 && e_w < 1e-6);

    // One pinned support leaves a rigid-body rotation: refused, naming the supports.
    let mech = with_supports(20, vec![Support { node: 10, kind: SupportKind::Pinned }]);
    let field = field_of(FeBeam::new(&mech, "bridge").unwrap_err());
    assert_eq!(field, "bridge.supports");
}

#[test]
fn rayleigh_damping_hits_the_requested_ratios() {
    // Reference: definition of modal damping, zeta_i = phi_i^T C phi_i / (2 w_i) for
    // mass-normalised phi_i; Rayleigh fitting must reproduce the two requested ratios.
    let mut spec = BeamSpec::uniform_spans(&[40.0, 60.0], 15, EI, RHOA);
    spec.damping = Damping::Rayleigh { modes: [1, 3], ratios: [0.02, 0.035] };
    let fe = FeBeam::new(&spec, "bridge").unwrap();
    let (a0, a1) = fe.rayleigh_coefficients();
    assert!(a0 > 0.0 && a1 > 0.0);
    let modes = modal_analysis(&fe, 4).unwrap();
    let n = fe.n_free();
    let mut cphi = vec![0.0; n];
    for (mode, target) in [(1usize, 0.02), (3, 0.035)] {
        let phi: Vec<f64> = (0..n).map(|i| modes.shapes[(i, mode - 1)]).collect();
        fe.mul_damping(&phi, &mut cphi);
        let zeta = phi.iter().zip(&cphi).map(|(a, b)| a * b).sum::<f64>() / (2.0 * modes.circular_frequencies[mode - 1]);
        eprintln!("Rayleigh mode {mode}: zeta = {zeta:.12} (target {target})");
        assert!(rel(zeta, target) < 1e-9);
    }
    // The modal form carries the same ratios (exact projection).
    let modal = ModalBeam::new(&fe, 4, "bridge").unwrap();
    let z = modal.damping_ratios();
    assert!(rel(z[0], 0.02) < 1e-9 && rel(z[2], 0.035) < 1e-9);

    // Ratios that need a negative coefficient are refused.
    spec.damping = Damping::Rayleigh { modes: [1, 3], ratios: [0.2, 0.001] };
    assert_eq!(field_of(FeBeam::new(&spec, "bridge").unwrap_err()), "bridge.damping.ratios");
}

#[test]
fn modal_beam_is_mass_normalised_and_converges_to_fe_statics() {
    // Reference: phi^T M phi = I (definition of mass normalisation); the static modal sum
    // w = sum_i phi_i phi_i^T f / w_i^2 converges to K^-1 f and equals it with all modes.
    let fe = simply_supported(20);
    let n = fe.n_free();
    let all = modal_analysis(&fe, n).unwrap();
    let mut mphi = vec![0.0; n];
    let mut worst = 0.0f64;
    for j in 0..n {
        let phi_j: Vec<f64> = (0..n).map(|i| all.shapes[(i, j)]).collect();
        fe.mul_mass(&phi_j, &mut mphi);
        for k in 0..n {
            let g: f64 = (0..n).map(|i| all.shapes[(i, k)] * mphi[i]).sum();
            worst = worst.max((g - if j == k { 1.0 } else { 0.0 }).abs());
        }
    }
    eprintln!("max |phi^T M phi - I| = {worst:.2e}");
    assert!(worst < 1e-10);

    let p = 1.0e5;
    let u_fe = static_response(&fe, &[(L / 2.0, -p)]).unwrap();
    let w_fe = fe.deflection_at(&u_fe, L / 2.0);
    let mut errors = Vec::new();
    for n_modes in [1usize, 3, 5, 9, n] {
        let modal = ModalBeam::new(&fe, n_modes, "bridge").unwrap();
        // Modal static solve through the Structure interface: K_modal q = Phi^T f.
        let mut sv = ShapeVec::with_capacity(modal.max_nnz());
        modal.shape_at(L / 2.0, 0.0, &mut sv);
        let mut q = vec![0.0; n_modes];
        for k in 0..sv.len {
            q[sv.idx[k]] += sv.n[k] * (-p);
        }
        modal.factor(0.0, 0.0, 1.0).unwrap().solve_in_place(&mut q, 1);
        let w_modal = sv.dot(&q);
        let mut u = vec![0.0; n];
        modal.to_fe_dofs(&q, &mut u);
        assert!(rel(fe.deflection_at(&u, L / 2.0), w_modal) < 1e-12);
        errors.push(rel(w_modal, w_fe));
    }
    eprintln!("modal static midspan rel. error for 1,3,5,9,all modes: {errors:?}");
    // Continuum estimate: the odd-mode series for a central load truncated after mode 9
    // leaves sum_{k>=11, odd} k^-4 / (pi^4/96) ~ 2e-4.
    assert!(errors.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-12)));
    assert!(errors[0] < 0.02 && errors[3] < 5e-4 && errors[4] < 1e-9);
}

#[test]
fn dense_and_subspace_iteration_agree() {
    // Reference: two independent algorithms on the same pencil (dense Cholesky + symmetric
    // QR vs. subspace iteration with the sparse K factor). A three-span beam with a spring
    // and unequal spans has closely spaced frequencies, the harder case for iteration.
    let mut spec = BeamSpec::uniform_spans(&[30.0, 40.0, 35.0], 40, EI, RHOA);
    spec.supports.push(Support { node: 60, kind: SupportKind::VerticalSpring { stiffness: 5e7 } });
    let fe = FeBeam::new(&spec, "bridge").unwrap();
    let nm = 8;
    let dense = modal_analysis_with(&fe, nm, EigenMethod::Dense, "n").unwrap();
    let iter = modal_analysis_with(&fe, nm, EigenMethod::SubspaceIteration, "n").unwrap();
    let n = fe.n_free();
    let (mut ew, mut ephi) = (0.0f64, 0.0f64);
    for j in 0..nm {
        ew = ew.max(rel(iter.circular_frequencies[j], dense.circular_frequencies[j]));
        let scale = (0..n).map(|i| dense.shapes[(i, j)].abs()).fold(0.0, f64::max);
        for i in 0..n {
            ephi = ephi.max((iter.shapes[(i, j)] - dense.shapes[(i, j)]).abs() / scale);
        }
    }
    eprintln!("dense vs subspace ({n} DOF, {nm} modes): frequency rel. {ew:.2e}, shapes {ephi:.2e}");
    assert!(ew < 1e-10 && ephi < 1e-5);
}

#[test]
fn auto_method_switches_to_iteration_above_threshold() {
    // A 20-span continuous viaduct (equal 20 m spans, pinned at every support, 2501 DOF) above
    // the dense threshold, where `modal_analysis` uses subspace iteration. Its 20 lowest modes form
    // a tight cluster (the first pass band of a periodically supported beam), the hard case.
    // References: (1) the lowest mode has alternating spans with zero support moments, i.e. it
    // *is* the simply supported single-span mode, so it equals the single-span FE value with
    // the same elements (round-off only); (2) Miles (1956): the band lies between the
    // simply supported (beta L = pi) and clamped-clamped (beta L = 4.7300) span frequencies.
    let (span, per_span, n_spans) = (20.0, 63, 20);
    let fe = FeBeam::new(&BeamSpec::uniform_spans(&vec![span; n_spans], per_span, EI, RHOA), "bridge").unwrap();
    assert!(fe.n_free() > DENSE_EIGEN_MAX_DOF);
    let modes = modal_analysis(&fe, n_spans).unwrap();
    let single = FeBeam::new(&BeamSpec::uniform_spans(&[span], per_span, EI, RHOA), "bridge").unwrap();
    let w_ss = modal_analysis(&single, 1).unwrap().circular_frequencies[0];
    let e1 = rel(modes.circular_frequencies[0], w_ss);
    let c = (EI / RHOA).sqrt() / (span * span);
    let (lo, hi) = (PI * PI * c, 4.730_040_745 * 4.730_040_745 * c);
    eprintln!(
        "20-span viaduct ({} DOF): w1 vs single span rel. {e1:.2e}; band [{lo:.3}, {hi:.3}], modes 1..20 in [{:.3}, {:.3}]",
        fe.n_free(),
        modes.circular_frequencies[0],
        modes.circular_frequencies[n_spans - 1]
    );
    // Round-off floor of the assembled K for the lowest mode: ~ eps / (k h)^4 ~ 1e-10 here.
    assert!(e1 < 1e-9);
    assert!(modes.circular_frequencies.iter().all(|&w| w >= lo * (1.0 - 1e-9) && w < hi));
    let err = modal_analysis(&fe, fe.n_free() + 1).unwrap_err();
    assert_eq!(field_of(err), "bridge.form.n_modes");
}

#[test]
fn max_circular_frequency_estimate_brackets_the_dense_value() {
    // Reference: the largest eigenvalue of the dense generalized problem. The estimate must be
    // no more than 0.1% below and at most ~1% above it.
    let mut nonuniform = BeamSpec::uniform_spans(&[30.0, 50.0], 170, EI, RHOA);
    for (e, ei) in nonuniform.flexural_rigidity.iter_mut().enumerate() {
        *ei *= 1.0 + 0.5 * ((e as f64) * 0.37).sin().abs();
    }
    nonuniform.supports.push(Support { node: 100, kind: SupportKind::VerticalSpring { stiffness: 1e12 } });
    for spec in [BeamSpec::uniform_spans(&[L], 320, EI, RHOA), nonuniform] {
        let fe = FeBeam::new(&spec, "bridge").unwrap();
        assert!(fe.n_free() > DENSE_OMEGA_MAX_DOF);
        let w2 = dense_generalized_eigenvalues(fe.mass(), fe.stiffness(), Accurate::High).unwrap();
        let exact = w2.last().unwrap().sqrt();
        let est = fe.max_circular_frequency().unwrap();
        let raw = lanczos_max_eigenvalue_with(&fe, 400, 1e-7).unwrap().sqrt();
        eprintln!("w_max: exact {exact:.6e}, Lanczos raw rel. {:.2e}, estimate rel. {:+.2e}", (raw - exact) / exact, (est - exact) / exact);
        assert!(est >= exact * (1.0 - 1e-3) && est <= exact * 1.01);
    }
    // Small model: exact path.
    let fe = simply_supported(20);
    let w2 = dense_generalized_eigenvalues(fe.mass(), fe.stiffness(), Accurate::High).unwrap();
    assert!(rel(fe.max_circular_frequency().unwrap(), w2.last().unwrap().sqrt()) < 1e-12);
}

#[test]
fn factored_matrix_solves_the_newmark_system() {
    // Reference: the residual ||A x - b|| / ||b|| of the solution, with A = c_m M + c_c C + c_k K
    // applied independently through mul_mass / mul_damping / mul_stiffness.
    let mut spec = BeamSpec::uniform_spans(&[25.0, 35.0], 30, EI, RHOA);
    spec.damping = Damping::Rayleigh { modes: [1, 2], ratios: [0.02, 0.02] };
    spec.supports.push(Support { node: 15, kind: SupportKind::RotationalSpring { stiffness: 1e9 } });
    let fe = FeBeam::new(&spec, "bridge").unwrap();
    let (dt, gamma, beta) = (1e-3, 0.5, 0.25);
    let (cm, cc, ck) = (1.0, gamma * dt, beta * dt * dt);
    let mut fac = fe.factor(cm, cc, ck).unwrap();
    let n = fe.n_free();
    assert_eq!(fac.dim(), n);
    let ncols = 3;
    let mut seed = 12345u64;
    let b: Vec<f64> = (0..n * ncols)
        .map(|_| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let mut worst = 0.0f64;
    for _repeat in 0..2 {
        let mut x = b.clone();
        fac.solve_in_place(&mut x, ncols);
        let (mut t1, mut t2, mut t3) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for c in 0..ncols {
            let xc = &x[c * n..(c + 1) * n];
            fe.mul_mass(xc, &mut t1);
            fe.mul_damping(xc, &mut t2);
            fe.mul_stiffness(xc, &mut t3);
            let bc = &b[c * n..(c + 1) * n];
            let r: f64 = (0..n).map(|i| (cm * t1[i] + cc * t2[i] + ck * t3[i] - bc[i]).powi(2)).sum::<f64>().sqrt();
            let nb: f64 = bc.iter().map(|v| v * v).sum::<f64>().sqrt();
            worst = worst.max(r / nb);
        }
    }
    eprintln!("factor residual ||Ax-b||/||b|| = {worst:.2e}");
    assert!(worst < 1e-10);
}

#[test]
fn shape_vector_interpolates_and_is_empty_off_deck() {
    // Reference: Hermitian interpolation is exact for cubics; w = x^3 - 2x (node values
    // w_i = x_i^3 - 2 x_i, theta_i = 3 x_i^2 - 2) must be reproduced with w' and w'' inside
    // elements. (Restrained DOFs carry zeros, so use a beam with springs only.)
    let spec = with_supports(
        7,
        vec![
            Support { node: 0, kind: SupportKind::VerticalSpring { stiffness: 1e8 } },
            Support { node: 7, kind: SupportKind::VerticalSpring { stiffness: 1e8 } },
        ],
    );
    let fe = FeBeam::new(&spec, "bridge").unwrap();
    let mut q = vec![0.0; fe.n_free()];
    for (i, &x) in fe.node_x().iter().enumerate() {
        q[w_dof(&fe, i)] = x.powi(3) - 2.0 * x;
        q[fe.dof_map().free(2 * i + 1).unwrap()] = 3.0 * x * x - 2.0;
    }
    let mut sv = ShapeVec::with_capacity(fe.max_nnz());
    for x in [0.0, 3.3, 14.28, 50.0, 77.7, 100.0] {
        fe.shape_at(x, 0.0, &mut sv);
        assert_eq!(sv.len, 4);
        assert!((sv.dot(&q) - (x.powi(3) - 2.0 * x)).abs() <= 1e-9 * L.powi(3));
        assert!((sv.dot_d1(&q) - (3.0 * x * x - 2.0)).abs() <= 1e-9 * L * L);
        assert!((sv.dot_d2(&q) - 6.0 * x).abs() <= 1e-9 * L);
    }
    for x in [-1e-9, 100.000001, f64::NAN] {
        fe.shape_at(x, 0.0, &mut sv);
        assert_eq!(sv.len, 0);
    }
    // Pinned ends drop the w DOF: 3 entries in the end elements.
    let ss = simply_supported(7);
    ss.shape_at(1.0, 0.0, &mut sv);
    assert_eq!(sv.len, 3);
}

#[test]
fn symmetric_eigen_is_backward_stable_on_a_lanczos_matrix() {
    // Reference: backward stability, ||T U - U S|| <= O(eps) ||T|| and U^T U = I. The matrix is
    // a 130 x 130 Lanczos tridiagonal on which faer 0.24's divide-and-conquer path returned
    // a residual of 2e-5 ||T||; `sym_eigen` must detect that and fall back to QR.
    let text = include_str!("data/faer_dc_tridiagonal_130.txt");
    let rows: Vec<(f64, f64)> = text
        .lines()
        .map(|l| {
            let mut it = l.split_whitespace().map(|v| v.parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect();
    let k = rows.len();
    let t = faer::Mat::from_fn(k, k, |i, j| {
        if i == j {
            rows[i].0
        } else if i == j + 1 {
            rows[j].1
        } else if j == i + 1 {
            rows[i].1
        } else {
            0.0
        }
    });
    let (s, u) = sym_eigen(t.as_ref(), true).unwrap();
    let u = u.unwrap();
    let mut r = 0.0f64;
    let mut o = 0.0f64;
    for j in 0..k {
        for i in 0..k {
            let tu: f64 = (0..k).map(|m| t[(i, m)] * u[(m, j)]).sum();
            r = r.max((tu - s[j] * u[(i, j)]).abs());
            let g: f64 = (0..k).map(|m| u[(m, i)] * u[(m, j)]).sum();
            o = o.max((g - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    let tn = t.norm_max();
    eprintln!("sym_eigen on the Lanczos matrix: residual {:.2e} ||T||, orthogonality {o:.2e}", r / tn);
    assert!(r <= 1e-12 * tn && o < 1e-12);
}
