//! The coupled step's structure side (`coupling/structure_side.rs`) two ways: with the
//! per-element influence basis (`A^-1 e_p` cached while a wheel stays in an element) and with
//! every wheel's column solved directly each step. Both are exact rearrangements of the same
//! linear algebra, so the histories must agree to round-off; on a coarse mesh the basis is
//! used, on a fine one (an element every step or two) the wheels go direct. Also: the same FE
//! beam behind a wrapper structure (the trait-object path of a user-defined structure).
//! The case, on a damped two-span beam: a tyre with damping and a contact mass (h_j not
//! proportional to N_j), a plain tyre, and a moving force meeting them, over two bumps.

use nalgebra::DMatrix;
use vbikit_core::coupling::kinematics::Kinematics;
use vbikit_core::coupling::step::{Contact, CoupledStep};
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::integrate::Newmark;
use vbikit_core::simulation::Speed;
use vbikit_core::structure::{BeamSpec, Damping, FactoredMatrix, FeBeam, ModalBeam, NewmarkCarrier, ShapeVec, Structure};
use vbikit_core::vehicle::{NewmarkVehicle, WheelBase};
use vbikit_core::Result;

/// A structure behind a wrapper and its factor behind a wrapper factor (as a user-defined
/// structure is seen: no band fast paths known to the carrier); `declared_nnz` optionally
/// declares longer shapes than it has (so the carrier takes the run-time-length path).
struct Wrapped<S: Structure> {
    inner: S,
    declared_nnz: Option<usize>,
}
struct Opaque(Box<dyn FactoredMatrix>);

impl FactoredMatrix for Opaque {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        self.0.solve_in_place(rhs, ncols)
    }
    fn box_clone(&self) -> Box<dyn FactoredMatrix> {
        Box::new(Opaque(self.0.box_clone()))
    }
}

impl<S: Structure> Structure for Wrapped<S> {
    fn n_dof(&self) -> usize {
        self.inner.n_dof()
    }
    fn length(&self) -> f64 {
        self.inner.length()
    }
    fn max_nnz(&self) -> usize {
        self.declared_nnz.unwrap_or_else(|| self.inner.max_nnz())
    }
    fn shape_at(&self, x: f64, y: f64, out: &mut ShapeVec) {
        self.inner.shape_at(x, y, out)
    }
    fn flexural_rigidity_at(&self, x: f64) -> f64 {
        self.inner.flexural_rigidity_at(x)
    }
    fn mul_mass(&self, q: &[f64], out: &mut [f64]) {
        self.inner.mul_mass(q, out)
    }
    fn mul_damping(&self, q: &[f64], out: &mut [f64]) {
        self.inner.mul_damping(q, out)
    }
    fn mul_stiffness(&self, q: &[f64], out: &mut [f64]) {
        self.inner.mul_stiffness(q, out)
    }
    fn factor(&self, c_m: f64, c_c: f64, c_k: f64) -> Result<Box<dyn FactoredMatrix>> {
        Ok(Box::new(Opaque(self.inner.factor(c_m, c_c, c_k)?)))
    }
    fn max_circular_frequency(&self) -> Result<f64> {
        self.inner.max_circular_frequency()
    }
}

/// Two vehicles meeting on a damped two-span beam over a bumpy road: a 2-DOF car whose front
/// tyre is damped and carries a contact mass (h_j not proportional to N_j) and whose rear tyre
/// is a plain spring (proportional), and a moving force in the other direction.
fn run(structure: &dyn Structure, n_steps: usize, basis: bool) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let profiles = vec![Profile::from_spec(
        &ProfileSpec::Sum {
            parts: vec![ProfileSpec::Bump { start: 6.0, length: 1.5, height: 0.02 }, ProfileSpec::Bump { start: 31.0, length: 2.0, height: -0.015 }],
        },
        "profiles[0]",
    )
    .unwrap()];
    let kin = vec![
        Kinematics::new(&Speed::Constant { value: 15.0 }, 0.0, 1, -1.0, "vehicles[0]").unwrap(),
        Kinematics::new(&Speed::Constant { value: 12.0 }, 0.2, -1, structure.length() + 0.5, "vehicles[1]").unwrap(),
    ];
    let contacts = vec![
        Contact { vehicle: 0, dof: Some(0), tyre_stiffness: 8e5, tyre_damping: 3e3, contact_mass: 40.0, static_load: 3e4, x_offset: 1.2, y: 0.0, profile: 0 },
        Contact { vehicle: 0, dof: Some(1), tyre_stiffness: 9e5, tyre_damping: 0.0, contact_mass: 0.0, static_load: 3.2e4, x_offset: -1.3, y: 0.0, profile: 0 },
        Contact { vehicle: 1, dof: None, tyre_stiffness: 0.0, tyre_damping: 0.0, contact_mass: 0.0, static_load: 5e4, x_offset: 0.0, y: 0.0, profile: 0 },
    ];
    let m = DMatrix::from_row_slice(2, 2, &[400.0, 0.0, 0.0, 450.0]);
    let c = DMatrix::from_row_slice(2, 2, &[2e3, -5e2, -5e2, 2e3]);
    let k = DMatrix::from_row_slice(2, 2, &[3e4, -1e4, -1e4, 3.5e4]);
    let p = Newmark::new(0.5, 0.25, 2e-3, "scheme").unwrap();
    let base = |c: &Contact| WheelBase { dof: c.dof, stiffness: c.tyre_stiffness, damping: c.tyre_damping, static_load: c.static_load };
    let car = NewmarkVehicle::new(&m, &c, &k, contacts[..2].iter().map(base).collect(), &[0.0, 0.0], p, "vehicles[0]").unwrap();
    let force =
        NewmarkVehicle::new(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 0), &DMatrix::zeros(0, 0), vec![base(&contacts[2])], &[], p, "vehicles[1]").unwrap();
    // Both vehicles start at rest on flat road (the bumps are further on): P = W.
    let initial: Vec<f64> = contacts.iter().map(|c| c.static_load).collect();
    let carrier = NewmarkCarrier::new(structure, structure.factor(1.0, p.c_coef(), p.k_coef()).unwrap(), p, contacts.len());
    let mut st = CoupledStep::new(Some(carrier), &profiles, kin, vec![car, force], contacts, &initial, p.dt).unwrap();
    st.carrier_mut().unwrap().set_influence_basis(basis);
    let (mut ys, mut forces) = (vec![], vec![]);
    for _ in 0..n_steps {
        st.step().unwrap();
        ys.push(st.carrier().unwrap().displacement().to_vec());
        forces.push(st.wheels.iter().map(|w| w.contact_force).collect());
    }
    (ys, forces)
}

/// Max |a - b| over all entries, and max |b|.
fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64) {
    let d = a.iter().flatten().zip(b.iter().flatten()).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    (d, b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())))
}

fn beam(elements_per_span: usize) -> BeamSpec {
    let mut spec = BeamSpec::uniform_spans(&[20.0, 25.0], elements_per_span, 4e9, 2500.0);
    spec.damping = Damping::Rayleigh { modes: [1, 3], ratios: [0.02, 0.03] };
    spec
}

/// 2-norm condition number of the Newmark effective matrix `A = M + g C + b K` of `fe` for
/// the run's step (dt = 2e-3 s, gamma = 1/2, beta = 1/4), assembled densely column by column.
fn effective_condition(fe: &FeBeam) -> f64 {
    let n = fe.n_dof();
    let (dt, gamma, beta) = (2e-3, 0.5, 0.25);
    let mut a = DMatrix::zeros(n, n);
    let (mut e, mut m, mut c, mut k) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        e.fill(0.0);
        e[j] = 1.0;
        fe.mul_mass(&e, &mut m);
        fe.mul_damping(&e, &mut c);
        fe.mul_stiffness(&e, &mut k);
        for i in 0..n {
            a[(i, j)] = m[i] + gamma * dt * c[i] + beta * dt * dt * k[i];
        }
    }
    let eig = a.symmetric_eigenvalues();
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    hi / lo
}

#[test]
fn influence_basis_equals_direct_columns() {
    // Coarse: 1.1-1.4 m elements, 0.024-0.03 m per step, ~40 steps per element (basis used).
    // Fine: 0.1-0.125 m elements, 3-5 steps per element (direct columns after the first).
    // Two backward-stable ways of applying A^-1 differ by up to ~cond(A) eps relative; the
    // fine mesh's A is much worse conditioned (its K grows as h^-4), so the bound is
    // 10 cond(A) eps of the peak, with cond(A) computed here, and at least 1e-12.
    for per_span in [18, 200] {
        let fe = FeBeam::new(&beam(per_span), "bridge.beam").unwrap();
        let n_steps = if per_span > 100 { 400 } else { 1500 };
        let (y_basis, f_basis) = run(&fe, n_steps, true);
        let (y_direct, f_direct) = run(&fe, n_steps, false);
        let (dy, peak) = max_diff(&y_basis, &y_direct);
        let (df, f_peak) = max_diff(&f_basis, &f_direct);
        let cond = effective_condition(&fe);
        let tol = (10.0 * cond * f64::EPSILON).max(1e-12);
        eprintln!(
            "{per_span} elements/span: cond(A) {cond:.3e}, basis vs direct max dy {dy:e} m (peak {peak:e} m), max dP {df:e} N (peak {f_peak:e} N), tol {tol:e}"
        );
        assert!(peak > 1e-4, "the beam must respond (peak {peak:e} m)");
        assert!(dy <= tol * peak && df <= tol * f_peak, "{per_span} elements/span: dy {dy:e}, dP {df:e}, relative tolerance {tol:e}");
    }
}

#[test]
fn wrapped_structure_equals_direct_run() {
    let spec = beam(18);
    let banded = FeBeam::new(&spec, "bridge.beam").unwrap();
    let opaque = Wrapped { inner: FeBeam::new(&spec, "bridge.beam").unwrap(), declared_nnz: None };
    // 1500 steps of 2 ms: the first car's wheels cross element boundaries and both bumps,
    // the force meets it on the deck.
    let (y_split, f_split) = run(&banded, 1500, true);
    let (y_full, f_full) = run(&opaque, 1500, true);
    let peak = y_full.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(peak > 1e-4, "the beam must respond (peak {peak:e} m)");
    let dy = y_split.iter().flatten().zip(y_full.iter().flatten()).fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
    eprintln!("wrapped vs direct: max dy {dy:e} m (peak {peak:e} m)");
    assert!(dy <= 1e-10 * peak, "wrapped vs direct: max |dy| = {dy:e} m, peak {peak:e} m");
    let f_peak = f_full.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    let df = f_split.iter().flatten().zip(f_full.iter().flatten()).fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
    assert!(df <= 1e-10 * f_peak, "wrapped vs direct: max |dP| = {df:e} N, peak {f_peak:e} N");
}

/// Six-entry shapes (a six-mode modal bridge, as long as a bending-torsion element's): the
/// carrier picks its six-entry kernels, and they agree with direct columns and with the
/// run-time-length path to round-off (the modal effective matrix is diagonal and well
/// conditioned, so 1e-12 of the peak).
#[test]
fn six_entry_shapes_take_their_own_kernels_and_agree_with_the_generic_path() {
    let fe = FeBeam::new(&beam(18), "bridge.beam").unwrap();
    let modal = ModalBeam::new(&fe, 6, "bridge.form").unwrap();
    let p = Newmark::new(0.5, 0.25, 2e-3, "scheme").unwrap();
    let kernel = |s: &dyn Structure| NewmarkCarrier::new(s, s.factor(1.0, p.c_coef(), p.k_coef()).unwrap(), p, 3).kernel_shape_length();
    let long = Wrapped { inner: ModalBeam::new(&fe, 6, "bridge.form").unwrap(), declared_nnz: Some(20) };
    assert_eq!((kernel(&fe), kernel(&modal), kernel(&long)), (4, 6, 0));
    let (y_fixed, f_fixed) = run(&modal, 1500, true);
    let (y_direct, f_direct) = run(&modal, 1500, false);
    let (y_long, f_long) = run(&long, 1500, true);
    for (name, y, f) in [("direct", &y_direct, &f_direct), ("run-time length", &y_long, &f_long)] {
        let (dy, peak) = max_diff(y, &y_fixed);
        let (df, f_peak) = max_diff(f, &f_fixed);
        eprintln!("six-entry kernels vs {name}: dy {dy:e} (peak {peak:e}), dP {df:e} N (peak {f_peak:e} N)");
        assert!(peak > 1e-4, "the beam must respond (peak {peak:e})");
        assert!(dy <= 1e-12 * peak && df <= 1e-12 * f_peak, "{name}: dy {dy:e}, dP {df:e}");
    }
}
