//! Modal analysis on fine meshes: the lowest modes against closed forms and dense solves, the
//! modal form of a crossing against the FE run on the same mesh, and the accuracy check that
//! refuses a mode instead of returning it wrong. Measured errors are printed (`--nocapture`).

use std::f64::consts::PI;

use vbikit_core::simulation::{BridgeSpec, SimulationSpec, StructureForm, VehicleRunSpec};
use vbikit_core::structure::assembly::sparse_mul;
use vbikit_core::structure::eigen::{dense_generalized_eigen, subspace_iteration, Accurate, SUBSPACE_TOL};
use vbikit_core::structure::modal::{modal_analysis_with, EigenMethod};
use vbikit_core::structure::{modal_analysis, BeamSpec, FeBeam, Support, SupportKind};
use vbikit_core::vehicle::VehicleSpec;
use vbikit_core::CoreError;

/// Seed 000 bridge: EI [N m^2], rho A [kg/m], L [m].
const EI: f64 = 156e9;
const RHOA: f64 = 3000.0;
const L: f64 = 100.0;

fn beam(spans: &[f64], elements_per_span: usize) -> FeBeam {
    FeBeam::new(&BeamSpec::uniform_spans(spans, elements_per_span, EI, RHOA), "bridge").expect("valid beam")
}

/// `w = (beta / span)^2 sqrt(EI / rhoA)` [rad/s] for a dimensionless root `beta` of the span.
fn closed_form(beta: f64, span: f64) -> f64 {
    (beta / span).powi(2) * (EI / RHOA).sqrt()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The table: 1000 to 50 000 elements, first five frequencies, against
/// `w_n = (n pi / L)^2 sqrt(EI / rhoA)` (Clough & Penzien, eq. 18-12). Hermite elements'
/// own error is about `(k h)^4 / 720` relative in w^2 (4e-11 for mode 5 at 1000 elements),
/// below the 1e-8 asked for, so the closed form is the reference on every mesh. Before the
/// strain-form solver the first frequency was off by 4e-7, 2.1e-3, 6.8e-2 and 3.8 here.
#[test]
fn lowest_frequencies_match_the_closed_form_up_to_100k_dofs() {
    for n_el in [1000, 5000, 20_000, 50_000] {
        let fe = beam(&[L], n_el);
        let t = std::time::Instant::now();
        let modes = modal_analysis(&fe, 5).expect("modal analysis");
        let errs: Vec<f64> = (1..=5).map(|n| rel(modes.circular_frequencies[n - 1], closed_form(n as f64 * PI, L))).collect();
        eprintln!(
            "{n_el:>6} elements ({} DOFs, {:.2?}): rel. errors {}",
            fe.n_free(),
            t.elapsed(),
            errs.iter().map(|e| format!("{e:.1e}")).collect::<Vec<_>>().join(" ")
        );
        for (n, e) in errs.iter().enumerate() {
            assert!(*e < 1e-8, "{n_el} elements, mode {}: relative error {e:e}", n + 1);
        }
    }
}

/// The same modes from the dense solve (on the factored stiffness) at 1000 elements (2000
/// DOFs) and from subspace iteration agree to 1e-10.
#[test]
fn subspace_iteration_matches_the_dense_solve_at_2000_dofs() {
    let fe = beam(&[L], 1000);
    let dense = modal_analysis_with(&fe, 5, EigenMethod::Dense, "n").expect("dense");
    let iter = modal_analysis_with(&fe, 5, EigenMethod::SubspaceIteration, "n").expect("subspace");
    for n in 0..5 {
        let exact = closed_form((n + 1) as f64 * PI, L);
        let (d, s) = (dense.circular_frequencies[n], iter.circular_frequencies[n]);
        eprintln!("mode {}: dense {:.1e}, subspace {:.1e}", n + 1, rel(d, exact), rel(s, exact));
        assert!(rel(s, d) < 1e-10, "mode {}: subspace {s} vs dense {d}", n + 1);
        assert!(rel(d, exact) < 1e-8);
    }
}

/// The cause, kept as a check of the strain form: the Rayleigh quotient of the exact first
/// mode (nodal `sin(pi x / L)` and its slope) is the closed form to its discretisation error
/// (< 1e-12 here) with the strain form's energy, while with the assembled K it is off by
/// 3.5e-8 at 1000 and 2.1e-3 at 5000 elements (what the former solvers returned).
#[test]
fn strain_form_energy_of_the_exact_mode_is_exact() {
    for n_el in [1000, 5000] {
        let fe = beam(&[L], n_el);
        let k = PI / L;
        let mut phi = vec![0.0; fe.n_free()];
        for (i, &x) in fe.node_x().iter().enumerate() {
            if let Some(j) = fe.dof_map().free(2 * i) {
                phi[j] = (k * x).sin();
            }
            if let Some(j) = fe.dof_map().free(2 * i + 1) {
                phi[j] = k * (k * x).cos();
            }
        }
        let (mut mp, mut kp) = (vec![0.0; phi.len()], vec![0.0; phi.len()]);
        sparse_mul(fe.mass(), &phi, &mut mp);
        sparse_mul(fe.stiffness(), &phi, &mut kp);
        let pm: f64 = phi.iter().zip(&mp).map(|(a, b)| a * b).sum();
        let assembled = (phi.iter().zip(&kp).map(|(a, b)| a * b).sum::<f64>() / pm).sqrt();
        let strain = (fe.strain_form().energy2(&phi) / pm).sqrt();
        let exact = closed_form(PI, L);
        eprintln!(
            "{n_el} elements: Rayleigh quotient of the exact mode, rel. error: strain form {:.1e}, assembled K {:.1e}",
            rel(strain, exact),
            rel(assembled, exact)
        );
        assert!(rel(strain, exact) < 1e-12);
    }
}

/// Statically indeterminate beams on a fine mesh (more strain rows than DOFs, so the QR
/// factor is not a square root of a square operator). Two equal 50 m spans: the first mode
/// is antisymmetric, each span a simply supported beam (beta = pi); the second is each span
/// pinned–clamped (tan beta = tanh beta, beta = 3.926602312). Clamped–clamped 100 m:
/// cos beta cosh beta = 1, beta = 4.730040745, 7.853204624 (Blevins, Formulas for Natural
/// Frequency and Mode Shape, table 8-1).
#[test]
fn indeterminate_beams_match_their_closed_forms_on_fine_meshes() {
    let two_span = beam(&[50.0, 50.0], 10_000);
    let w = modal_analysis(&two_span, 2).expect("two spans").circular_frequencies;
    let refs = [closed_form(PI, 50.0), closed_form(3.926_602_312_047_919, 50.0)];
    eprintln!("two spans, 20 000 elements: rel. errors {:.1e} {:.1e}", rel(w[0], refs[0]), rel(w[1], refs[1]));
    assert!(rel(w[0], refs[0]) < 1e-8 && rel(w[1], refs[1]) < 1e-8);

    let mut spec = BeamSpec::uniform_spans(&[L], 20_000, EI, RHOA);
    spec.supports = vec![Support { node: 0, kind: SupportKind::Fixed }, Support { node: 20_000, kind: SupportKind::Fixed }];
    let clamped = FeBeam::new(&spec, "bridge").expect("clamped beam");
    let w = modal_analysis(&clamped, 2).expect("clamped").circular_frequencies;
    let refs = [closed_form(4.730_040_744_862_704, L), closed_form(7.853_204_624_095_838, L)];
    eprintln!("clamped, 20 000 elements: rel. errors {:.1e} {:.1e}", rel(w[0], refs[0]), rel(w[1], refs[1]));
    assert!(rel(w[0], refs[0]) < 1e-8 && rel(w[1], refs[1]) < 1e-8);
}

/// `modal_analysis(Beam.uniform([100.0], 260, ...), 50)` used to fail ("stiffness matrix is
/// not positive definite", the projected matrices of nearly dependent iteration vectors).
/// Now subspace iteration gives all 50, M-orthonormal, matching the dense solve on the
/// factored stiffness to 1e-10, and the independent dense solve reduced with the Cholesky
/// factor of M on the assembled matrices to that solve's own accuracy, `n eps w_max^2 / w_i^2`
/// relative in w^2 (3e-8 for mode 1, 1e-12 from mode 10 on).
#[test]
fn fifty_modes_of_a_260_element_beam_match_the_dense_solve() {
    let fe = beam(&[L], 260);
    let iter = modal_analysis_with(&fe, 50, EigenMethod::SubspaceIteration, "n").expect("subspace");
    let auto = modal_analysis(&fe, 50).expect("auto");
    let dense = modal_analysis_with(&fe, 50, EigenMethod::Dense, "n").expect("dense");
    let (high, _) =
        dense_generalized_eigen(fe.mass().to_dense().as_ref(), fe.stiffness().to_dense().as_ref(), Accurate::High, false).expect("dense, M reduction");
    let lam_max = *high.last().expect("modes");
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..50 {
        let (s, d) = (iter.circular_frequencies[i], dense.circular_frequencies[i]);
        worst = (worst.0.max(rel(s, d)), worst.1.max(rel(s, high[i].sqrt())));
        assert!(rel(s, d) < 1e-10, "mode {}: subspace {s} vs dense {d}", i + 1);
        let high_accuracy = 1e-10f64.max(fe.n_free() as f64 * f64::EPSILON * lam_max / high[i]);
        assert!(rel(s * s, high[i]) < high_accuracy, "mode {}: subspace {s} vs dense (M reduction) {}", i + 1, high[i].sqrt());
        assert!(rel(auto.circular_frequencies[i], d) < 1e-10);
    }
    eprintln!("50 modes, 520 DOFs: worst rel. difference to dense {:.1e}, to the M-reduced dense {:.1e}", worst.0, worst.1);
    // M-orthonormal shapes.
    let n = fe.n_free();
    let mut mx = vec![0.0; n];
    let mut worst_orth = 0.0f64;
    for i in 0..50 {
        let xi: Vec<f64> = (0..n).map(|r| iter.shapes[(r, i)]).collect();
        sparse_mul(fe.mass(), &xi, &mut mx);
        for j in 0..50 {
            let g: f64 = (0..n).map(|r| iter.shapes[(r, j)] * mx[r]).sum();
            worst_orth = worst_orth.max((g - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    assert!(worst_orth < 1e-10, "M-orthonormality defect {worst_orth:e}");
}

/// A mode that has not converged is refused, naming the mode, never returned: one
/// iteration of subspace iteration cannot pass the accuracy check.
#[test]
fn failed_accuracy_check_names_the_mode() {
    let fe = beam(&[L], 2000);
    for max_iter in [1, 2] {
        match subspace_iteration(&fe, 5, SUBSPACE_TOL, max_iter) {
            Err(CoreError::Solver { message, .. }) => {
                eprintln!("max_iter = {max_iter}: {message}");
                assert!(message.contains("mode ") && message.contains("accuracy check"), "{message}");
            }
            other => panic!("expected a solver error naming the mode, got {:?}", other.map(|r| r.0)),
        }
    }
    // With the default cap the same call passes.
    assert!(subspace_iteration(&fe, 5, SUBSPACE_TOL, 300).is_ok());
}

fn crossing(n_el: usize, form: StructureForm) -> Vec<f64> {
    let t_exit = L / SPEED;
    let spec = SimulationSpec {
        duration: Some(t_exit),
        ..SimulationSpec::new(
            Some(BridgeSpec { form, ..BridgeSpec::fe(BeamSpec::uniform_spans(&[L], n_el, EI, RHOA)) }),
            vec![VehicleRunSpec::at_speed(VehicleSpec::MovingForce { load: FORCE }, SPEED)],
            t_exit / 1000.0,
        )
    };
    vbikit_core::simulate(&spec, &mut |_, _| true).expect("crossing").displacement
}

/// Crossing force [N] and speed [m/s].
const FORCE: f64 = 100e3;
const SPEED: f64 = 30.0;

/// Fryba (1972) modal series for a force P crossing a simply supported beam from rest,
/// midspan, while the force is on the beam (upward positive, so negative); 200 terms.
fn fryba_midspan(t: f64) -> f64 {
    let mut w = 0.0;
    for n in 1..=200 {
        let nf = n as f64;
        let wn = closed_form(nf * PI, L);
        let big = nf * PI * SPEED / L;
        let q = 2.0 * FORCE / (RHOA * L) / (wn * wn - big * big) * ((big * t).sin() - big / wn * (wn * t).sin());
        w += q * (nf * std::f64::consts::FRAC_PI_2).sin();
    }
    -w
}

/// `Modal(10)` on a 5000-element mesh (a 100 kN force at 30 m/s; before, wrong modes gave
/// 0.93 or 15.15 mm against 13.27 mm in the half-car case) against Fryba's series and the FE
/// run on a 200-element mesh. The references differ by the time step's error (4.6e-4 of the
/// peak, the same for FE and modal forms on coarse meshes). The FE run on the same
/// 5000-element mesh too: with the assembled K in its time stepping it was 7.3e-3 of the peak
/// off Fryba (the rounding `strain_form.rs` describes); its elastic forces now go through the
/// strain form.
#[test]
fn modal_crossing_on_a_5000_element_mesh_matches_fryba_and_fe() {
    let modal = crossing(5000, StructureForm::Modal { n_modes: 10 });
    let fe = crossing(200, StructureForm::Fe);
    let fe_fine = crossing(5000, StructureForm::Fe);
    let t_exit = L / SPEED;
    let exact: Vec<f64> = (0..modal.len()).map(|i| fryba_midspan(i as f64 * t_exit / 1000.0)).collect();
    let peak = |w: &[f64]| w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let max_diff = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    let pe = peak(&exact);
    let (d_exact, d_fe) = (max_diff(&modal, &exact) / pe, max_diff(&modal, &fe) / pe);
    eprintln!(
        "peak midspan: Modal(10) on 5000 elements {:.4} mm, FE on 200 {:.4} mm, Fryba {:.4} mm; max difference to Fryba {d_exact:.1e}, to FE {d_fe:.1e} of the peak",
        peak(&modal) * 1e3,
        peak(&fe) * 1e3,
        pe * 1e3
    );
    assert!(d_exact < 1e-3 && d_fe < 1e-3);
    let d_fine = max_diff(&fe_fine, &exact) / pe;
    eprintln!("FE on 5000 elements: max difference to Fryba {d_fine:.1e} of the peak");
    assert!(d_fine < 1e-3);
}

/// Largest eigenvalue w^2 [rad^2/s^2] of the uniform simply supported Hermite mesh, exactly:
/// its eigenvectors are `w_j = W sin(j phi)`, `theta_j = T cos(j phi)` with
/// `phi = n pi / n_el`, which turn the assembled rows into the 2 x 2 pencil
/// `K(phi) = EI/h^3 [[24 (1 - cos), -12 h sin], [-12 h sin, h^2 (8 + 4 cos)]]`,
/// `M(phi) = rhoA h/420 [[312 + 108 cos, 26 h sin], [26 h sin, h^2 (8 - 6 cos)]]`
/// (derived from the element matrices; the upper root is the one with a valid vector at
/// `phi = 0` and `pi` too).
fn top_eigenvalue_simply_supported(n_el: usize) -> f64 {
    let h = L / n_el as f64;
    let (c, m) = (EI / h.powi(3), RHOA * h / 420.0);
    (0..=n_el)
        .map(|n| {
            let (s, co) = ((n as f64 * PI / n_el as f64).sin(), (n as f64 * PI / n_el as f64).cos());
            let k = [c * 24.0 * (1.0 - co), -c * 12.0 * h * s, c * h * h * (8.0 + 4.0 * co)];
            let mm = [m * (312.0 + 108.0 * co), m * 26.0 * h * s, m * h * h * (8.0 - 6.0 * co)];
            // det(K - lam M) = a lam^2 + b lam + d.
            let a = mm[0] * mm[2] - mm[1] * mm[1];
            let b = -(k[0] * mm[2] + k[2] * mm[0] - 2.0 * k[1] * mm[1]);
            let d = k[0] * k[2] - k[1] * k[1];
            (-b + (b * b - 4.0 * a * d).max(0.0).sqrt()) / (2.0 * a)
        })
        .fold(0.0, f64::max)
}

/// `max_circular_frequency` (the central-difference limit) against the exact top of the
/// spectrum: exact on the dense path, and from Lanczos on fine meshes not below it and at
/// most `OMEGA_SAFETY` above (the top of the spectrum is not affected by the assembly
/// rounding that spoils the lowest modes).
#[test]
fn max_circular_frequency_matches_the_top_of_the_spectrum() {
    use vbikit_core::structure::fe::OMEGA_SAFETY;
    use vbikit_core::structure::Structure;
    for n_el in [200, 5000, 20_000] {
        let fe = beam(&[L], n_el);
        let exact = top_eigenvalue_simply_supported(n_el).sqrt();
        let w = fe.max_circular_frequency().expect("w_max");
        eprintln!("{n_el} elements: w_max {w:.6e} rad/s, exact {exact:.6e}, ratio - 1 = {:.2e}", w / exact - 1.0);
        assert!(w >= exact * (1.0 - 1e-12) && w <= exact * (1.0 + OMEGA_SAFETY + 1e-12), "{n_el}: {w} vs {exact}");
    }
}
