//! Eigen solvers for the generalized symmetric problem `K phi = w^2 M phi` of a beam.
//!
//! Why fine meshes lost their lowest modes (measured, 100 m simply supported beam, first
//! frequency): the Rayleigh quotient of the *exact* first mode with the assembled K is off by
//! 2.1e-3 at 5000 elements, -7.1e-2 at 20 000 and 4.3 at 50 000 -- the errors the former
//! solver returned -- while its strain energy summed element by element is exact to 1e-14. So
//! it was neither the sparse Cholesky nor lost M-orthogonality: the assembled floating-point K
//! itself has wrong low eigenvalues (see `strain_form.rs`), and every solver reading it
//! inherits them. (The former failure with 50 modes of a 260-element beam, "not positive
//! definite", was a second defect: Rayleigh–Ritz on the raw, nearly dependent K^-1 M X.)
//!
//! Decisions:
//! - Low modes use the stiffness only through its strain form `K = A^T A`: products and
//!   Rayleigh quotients as `|A x|^2`, solves with the QR factor R of A (`K = R^T R`, banded,
//!   O(n)). Shift-invert about 0 with that factor is well conditioned in the sense that
//!   matters (backward stable in A, row by row).
//! - Dense (small models, or more than half the DOFs asked for): reduction with `R^T`
//!   (resolves the low end to round-off); modes that fail the accuracy check there (the top of
//!   the spectrum) from the reduction with the Cholesky factor of M (see [`Accurate`]).
//! - Subspace iteration (large models): `p = max(2 n, n + 8)` vectors, each step
//!   `Y = K^-1 M X`, M-orthonormalisation (Gram–Schmidt twice), Rayleigh–Ritz with
//!   `(A Y)^T (A Y)`. O(n p^2) a step, linear in the mesh for a fixed number of modes; mode i
//!   converges like `(w_i / w_{p+1})^4` a step in w^2, fast for beam spectra (~k^4).
//! - Every mode returned passes a check ([`accurate_ritz_values`]): the error measure
//!   `eps_i^2 = w_i^2 (K^-1 M phi_i)^T M phi_i - 1` over the relative gap to its neighbours
//!   bounds the relative error of w_i^2 and must be below [`MODE_TOL`]; otherwise a
//!   `CoreError::Solver` names the mode. The plain residual `|K phi - w^2 M phi| / |K phi|` is
//!   no check on a fine mesh: round-off in phi alone makes it `eps (k h)^-4` (about 10 at
//!   50 000 elements) for an exact mode.
//! - Lanczos (largest eigenvalue only): three-term Lanczos on `M^-1 K` in the M inner
//!   product with local re-orthogonalisation, on the assembled K: the top of the spectrum is
//!   not a cancellation of large entries, and it keeps its relative accuracy there. Ritz
//!   values of a symmetric operator never exceed its largest eigenvalue, so the estimate
//!   approaches `w_max^2` from below; the caller adds a small margin.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors, SelfAdjointEvdParams};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::sparse::SparseColMatRef;
use faer::{Mat, MatRef, Par, Side, Spec};

use super::assembly::sparse_mul;
use super::fe::FeBeam;
use super::strain_form::StiffnessFactor;
use super::Structure;
use crate::error::{CoreError, Result};

/// Largest model (free DOFs) solved with the dense eigen solver in modal analysis.
/// Measured (2 cores, opt-level 2) on a 2501-DOF, 20-span beam, 20 modes: dense 17.8 s,
/// subspace iteration 0.09 s, frequencies agreeing to 1e-11. Dense costs O(n^3) for all n
/// modes and is kept where it is instantaneous, and as the reference path.
pub const DENSE_EIGEN_MAX_DOF: usize = 500;
/// Subspace iteration stops when the error measure `eps_i^2` of every requested mode is below
/// this (or stalls at its round-off floor below [`MODE_TOL`] times the mode's gap); the
/// relative eigenvalue error is of that order over the relative gap.
pub const SUBSPACE_TOL: f64 = 1e-13;
/// Iteration cap of subspace iteration.
pub const SUBSPACE_MAX_ITER: usize = 300;
/// Lanczos stops when the residual bound of its top Ritz value is below this (relative).
pub const LANCZOS_TOL: f64 = 1e-7;
/// Lanczos step cap.
pub const LANCZOS_MAX_STEPS: usize = 400;

pub(crate) fn numerical(message: impl Into<String>) -> CoreError {
    // Eigen solves run before time stepping: report them as failures at step 0.
    CoreError::Solver { step: 0, time: 0.0, message: message.into() }
}

/// Which end of the spectrum a dense solve must resolve to full *relative* accuracy.
///
/// A dense symmetric eigen solver is accurate to `eps * ||A||`. Reducing with the Cholesky
/// factor of M gives `||A|| = w_max^2`, so the low eigenvalues of a fine mesh lose up to
/// `w_max^2 / w_1^2` (1e12 and more) in relative accuracy; reducing with the factor of K gives
/// `||A|| = 1 / w_1^2` and resolves the low modes instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Accurate {
    /// Lowest modes (modal analysis, Rayleigh fitting): reduce with `K = L L^T`.
    Low,
    /// Highest eigenvalue (stability limits): reduce with `M = L L^T`.
    High,
}

/// All eigenpairs of the dense pencil (K, M), eigenvalues ascending; `phi^T M phi = I`.
/// `vectors = false` skips the eigenvectors (cheaper). Both matrices must be positive definite.
pub fn dense_generalized_eigen(m: MatRef<'_, f64>, k: MatRef<'_, f64>, accurate: Accurate, vectors: bool) -> Result<(Vec<f64>, Option<Mat<f64>>)> {
    let n = m.nrows();
    if n == 0 {
        return Ok((Vec::new(), vectors.then(|| Mat::zeros(0, 0))));
    }
    // Reduce the pencil with the factor of `f` to the standard problem of L^-1 g L^-T.
    let (f, g) = match accurate {
        Accurate::High => (m, k),
        Accurate::Low => (k, m),
    };
    let llt = f
        .llt(Side::Lower)
        .map_err(|e| numerical(format!("{} matrix is not positive definite ({e:?})", if accurate == Accurate::High { "mass" } else { "stiffness" })))?;
    let l = llt.L();
    match accurate {
        Accurate::Low => dense_eigen_low_factored(g, l, vectors),
        Accurate::High => {
            let (s, y) = sym_eigen(reduced(g, l).as_ref(), vectors)?;
            // K phi = lam M phi with phi = L_M^-T y: phi^T M phi = y^T y = 1.
            let phi = y.map(|mut y| {
                solve_upper_triangular_in_place(l.transpose(), y.as_mut(), Par::Seq);
                y
            });
            Ok((s, phi))
        }
    }
}

/// `L^-1 g L^-T` (symmetrised) for a symmetric `g` and a lower triangular `L`.
fn reduced(g: MatRef<'_, f64>, l: MatRef<'_, f64>) -> Mat<f64> {
    let n = g.nrows();
    let mut x = g.to_owned();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq); // L^-1 g
    let mut a = x.transpose().to_owned(); // g L^-T (g symmetric)
    solve_lower_triangular_in_place(l, a.as_mut(), Par::Seq); // L^-1 g L^-T
    Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// Symmetric eigen decomposition (ascending). With vectors, faer's divide-and-conquer result
/// (from its recursion threshold, 128, on; below it faer takes the QR algorithm and nothing
/// is checked) is accepted only if its residual `max_i ||A u_i - s_i u_i||` is at round-off level
/// (`1e-12 ||A||` with norms in max-abs); otherwise (see `tridiagonal_top` for the measured
/// faer defect) it is recomputed with the tridiagonal QR algorithm, which is slower but sound.
pub fn sym_eigen(a: MatRef<'_, f64>, vectors: bool) -> Result<(Vec<f64>, Option<Mat<f64>>)> {
    let n = a.nrows();
    if !vectors {
        let s = a.self_adjoint_eigenvalues(Side::Lower).map_err(|e| numerical(format!("dense eigen solver: {e:?}")))?;
        return Ok((s, None));
    }
    let run = |force_qr: bool| -> Result<(Vec<f64>, Mat<f64>)> {
        let mut params: Spec<SelfAdjointEvdParams, f64> = Default::default();
        if force_qr {
            params.recursion_threshold = usize::MAX;
        }
        let mut buf = MemBuffer::try_new(self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, Par::Seq, params))
            .map_err(|_| numerical(format!("out of memory for a {n} x {n} eigen solve")))?;
        let mut s = Diag::<f64>::zeros(n);
        let mut u = Mat::<f64>::zeros(n, n);
        self_adjoint_evd(a, s.as_mut(), Some(u.as_mut()), Par::Seq, MemStack::new(&mut buf), params)
            .map_err(|e| numerical(format!("dense eigen solver: {e:?}")))?;
        Ok((s.column_vector().iter().copied().collect(), u))
    };
    let (s, u) = run(false)?;
    // Below faer's recursion threshold the first run already took the QR algorithm: a second
    // would repeat it bit for bit, so the check could not change the answer (it cost an n^3
    // product, on faer's global thread pool, on every small model's set-up).
    let defaults: Spec<SelfAdjointEvdParams, f64> = Default::default();
    if n < defaults.recursion_threshold || residual_max(a, &s, &u) <= 1e-12 * a.norm_max() * (n as f64).sqrt() {
        return Ok((s, Some(u)));
    }
    let (s, u) = run(true)?;
    Ok((s, Some(u)))
}

/// `max_ij |(A U - U diag(s))_ij|`, sequentially (on the calling thread: a set-up runs inside
/// a batch's own parallelism) and without forming `diag(s)` as a matrix.
fn residual_max(a: MatRef<'_, f64>, s: &[f64], u: &Mat<f64>) -> f64 {
    let n = a.nrows();
    let mut au = Mat::<f64>::zeros(n, n);
    faer::linalg::matmul::matmul(au.as_mut(), faer::Accum::Replace, a, u.as_ref(), 1.0, Par::Seq);
    let mut r = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            r = r.max((au[(i, j)] - u[(i, j)] * s[j]).abs());
        }
    }
    r
}

/// All eigenvalues `w^2` [rad^2/s^2] of the sparse pencil (K, M), ascending (dense solve),
/// resolving the `accurate` end of the spectrum.
pub fn dense_generalized_eigenvalues(m: SparseColMatRef<'_, usize, f64>, k: SparseColMatRef<'_, usize, f64>, accurate: Accurate) -> Result<Vec<f64>> {
    Ok(dense_generalized_eigen(m.to_dense().as_ref(), k.to_dense().as_ref(), accurate, false)?.0)
}

/// Largest model for which [`lowest_eigenvalues`] (a few modes, e.g. for Rayleigh fitting)
/// uses the dense solver; above, subspace iteration is far cheaper for a handful of modes.
pub const DENSE_FEW_MODES_MAX_DOF: usize = 400;

/// The lowest `n` eigenvalues `w^2` of the beam, dense or by subspace iteration by size
/// (both on the factored stiffness, see [`lowest_modes`]).
pub fn lowest_eigenvalues(fe: &FeBeam, n: usize) -> Result<Vec<f64>> {
    if fe.n_free() <= DENSE_FEW_MODES_MAX_DOF {
        let r = stiffness_factor(fe)?.dense_upper();
        let mut lam = dense_eigen_low_factored(fe.mass().to_dense().as_ref(), r.transpose(), false)?.0;
        lam.truncate(n);
        Ok(lam)
    } else {
        Ok(subspace_iteration(fe, n, SUBSPACE_TOL, SUBSPACE_MAX_ITER)?.0)
    }
}

/// A reproducible pseudo-random sequence in [-1, 1) (xorshift64*), for start vectors.
pub(crate) struct Xorshift(u64);
impl Xorshift {
    pub(crate) fn new(seed: u64) -> Self {
        Xorshift(seed.max(1))
    }
    pub(crate) fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Lowest `n_modes` eigenpairs `(w^2 ascending, phi n_free x n_modes)`, `phi^T M phi = I`,
/// by `method`; every mode passes [`check_modes`].
pub fn lowest_modes(fe: &FeBeam, n_modes: usize, dense: bool) -> Result<(Vec<f64>, Mat<f64>)> {
    if dense {
        dense_modes(fe, n_modes)
    } else {
        subspace_iteration(fe, n_modes, SUBSPACE_TOL, SUBSPACE_MAX_ITER)
    }
}

/// The QR factor of the strain form of K (`strain_form.rs`), or the not-positive-definite error.
pub(crate) fn stiffness_factor(fe: &FeBeam) -> Result<StiffnessFactor> {
    fe.strain_form().factor().ok_or_else(|| numerical("the stiffness matrix is singular to round-off (the beam is a mechanism or its springs are too soft)"))
}

/// Dense eigenpairs of (K, M) reduced with `K = L L^T`, `L` lower triangular (here `R^T` of the
/// strain form's QR factor, which, unlike a Cholesky factor of the assembled K, keeps the
/// lowest eigenvalues to round-off on fine meshes). See [`dense_generalized_eigen`].
pub fn dense_eigen_low_factored(m: MatRef<'_, f64>, l: MatRef<'_, f64>, vectors: bool) -> Result<(Vec<f64>, Option<Mat<f64>>)> {
    let n = m.nrows();
    if n == 0 {
        return Ok((Vec::new(), vectors.then(|| Mat::zeros(0, 0))));
    }
    let (s, y) = sym_eigen(reduced(m, l).as_ref(), vectors)?;
    // Eigenvalues mu = 1/lam of L^-1 M L^-T, descending lam = ascending mu, so reverse;
    // phi = L^-T y / sqrt(mu) gives phi^T M phi = y^T B y / mu = 1.
    let lam: Vec<f64> = s.iter().rev().map(|&mu| 1.0 / mu).collect();
    let phi = y.map(|y| {
        let mut phi = Mat::from_fn(n, n, |i, j| y[(i, n - 1 - j)] / s[n - 1 - j].sqrt());
        solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
        phi
    });
    Ok((lam, phi))
}

/// All modes densely, the first `n_modes` returned: reduced with the strain form's factor
/// (accurate at the low end); a mode that fails [`check_modes`] there (the top of the
/// spectrum, resolved only to `eps w_max^2 / w_1^2` by that reduction) is taken from the
/// reduction with the Cholesky factor of M instead, which resolves the high end.
fn dense_modes(fe: &FeBeam, n_modes: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let kf = stiffness_factor(fe)?;
    let m = fe.mass().to_dense();
    let (mut lam, phi) = dense_eigen_low_factored(m.as_ref(), kf.dense_upper().transpose(), true)?;
    let mut phi = phi.expect("vectors requested").subcols(0, n_modes).to_owned();
    let mut all = lam.clone();
    lam.truncate(n_modes);
    let mut measures = accurate_ritz_values(fe, Some(&kf), &mut phi, &mut lam);
    let bad: Vec<usize> = (0..n_modes).filter(|&i| measures[i] / relative_gap(&all, i) > MODE_TOL).collect();
    if !bad.is_empty() {
        let (lam_h, phi_h) = dense_generalized_eigen(m.as_ref(), fe.stiffness().to_dense().as_ref(), Accurate::High, true)?;
        let phi_h = phi_h.expect("vectors requested");
        for &i in &bad {
            let mut v = phi_h.subcols(i, 1).to_owned();
            let mut l = vec![lam_h[i]];
            let e = accurate_ritz_values(fe, Some(&kf), &mut v, &mut l)[0];
            if e < measures[i] {
                phi.subcols_mut(i, 1).copy_from(&v);
                (lam[i], all[i], measures[i]) = (l[0], l[0], e);
            }
        }
    }
    check_modes(&lam, &measures, &all, "dense eigen solve")?;
    Ok((lam, phi))
}

/// Relative gap of eigenvalue `i` to its neighbours in `all` (ascending):
/// `min_j |lam_j - lam_i| / lam_j`, at most 1.
fn relative_gap(all: &[f64], i: usize) -> f64 {
    let mut g = 1.0f64;
    for j in [i.wrapping_sub(1), i + 1] {
        if let Some(&lj) = all.get(j) {
            g = g.min((lj - all[i]).abs() / lj.abs().max(all[i].abs()));
        }
    }
    g
}

/// For each column of `phi`: M-normalise it, replace `lam[i]` by its Rayleigh quotient
/// `|A phi|^2 / phi^T M phi` from the strain form (accurate on fine meshes, see
/// `strain_form.rs`), and with the factor `kf` return the error measure
/// `eps_i^2 = lam_i (K^-1 M phi_i)^T M phi_i - 1` (>= 0 in exact arithmetic; empty without).
///
/// Why it bounds the error: with `phi = sum_j c_j u_j` over M-orthonormal eigenvectors,
/// `eps^2 >= c_i^2 sum_j c_j^2 (lam_j - lam_i)^2 / (lam_i lam_j)` while the Rayleigh
/// quotient's error is `sum_j c_j^2 (lam_j - lam_i)`, so
/// `|lam - lam_i| / lam_i <= eps^2 / (c_i^2 relgap_i)`, `relgap_i = min_j |lam_j - lam_i| / lam_j`.
/// Unlike the residual `|K phi - lam M phi|`, which round-off in `phi` alone makes
/// `eps (k h)^-4` relative on a fine mesh (1e1 at 50 000 elements), it is quadratic in the
/// vector error and weighs high-mode noise by `lam_i / lam_j`.
fn accurate_ritz_values(fe: &FeBeam, kf: Option<&StiffnessFactor>, phi: &mut Mat<f64>, lam: &mut [f64]) -> Vec<f64> {
    let (n, sf) = (fe.n_free(), fe.strain_form());
    let mut x = vec![0.0; n];
    let mut mx = vec![0.0; n];
    let mut t = vec![0.0; n];
    (0..phi.ncols())
        .map(|j| {
            for i in 0..n {
                x[i] = phi[(i, j)];
            }
            fe.mul_mass(&x, &mut mx);
            let nrm = dot(&x, &mx).sqrt();
            x.iter_mut().chain(mx.iter_mut()).for_each(|v| *v /= nrm);
            for i in 0..n {
                phi[(i, j)] = x[i];
            }
            lam[j] = sf.energy2(&x);
            kf.map(|kf| {
                t.copy_from_slice(&mx);
                kf.solve(&mut t);
                (lam[j] * dot(&t, &mx) - 1.0).abs()
            })
        })
        // Every column is normalised (no short-circuit), the measures kept when computed.
        .collect::<Vec<Option<f64>>>()
        .into_iter()
        .flatten()
        .collect()
}

/// Relative eigenvalue error that a mode may have (bound from [`accurate_ritz_values`]);
/// frequencies are then within half of it.
pub const MODE_TOL: f64 = 1e-8;

/// Refuse the result if a mode's error bound `eps_i^2 / relgap_i` exceeds [`MODE_TOL`]:
/// `CoreError::Solver` naming the first such mode (1-based), its bound and the solver.
fn check_modes(lam: &[f64], measures: &[f64], all: &[f64], solver: &str) -> Result<()> {
    for (i, (&l, &e)) in lam.iter().zip(measures).enumerate() {
        let bound = e / relative_gap(all, i);
        if !(bound <= MODE_TOL && l.is_finite() && l > 0.0) {
            return Err(numerical(format!(
                "mode {} (w^2 = {l:.6e} rad^2/s^2) failed its accuracy check: relative eigenvalue error bound {bound:.2e} > {MODE_TOL:e} ({solver})",
                i + 1
            )));
        }
    }
    Ok(())
}

/// Lowest `n_modes` eigenpairs by subspace iteration: `(w^2 ascending, phi n_free x n_modes)`,
/// `phi^T M phi = I`. Each step: `Y = K^-1 M X` with the strain form's QR factor, Y made
/// M-orthonormal (classical Gram–Schmidt twice, numerically dependent columns replaced by
/// fresh random ones), Rayleigh–Ritz with `Y^T K Y = (A Y)^T (A Y)` from the strain form.
/// Stops when every requested mode's error measure (see [`accurate_ritz_values`]) is below
/// `tol`, or it stalls below [`MODE_TOL`] times its gap, or after `max_iter` steps; then every
/// mode must pass [`check_modes`] (else `CoreError::Solver` naming the mode).
pub fn subspace_iteration(fe: &FeBeam, n_modes: usize, tol: f64, max_iter: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = fe.n_free();
    let p = subspace_size(n_modes, n);
    let kf = stiffness_factor(fe)?;
    let sf = fe.strain_form();
    let mut rng = Xorshift::new(0x9E37_79B9_7F4A_7C15);
    // Start vectors: pseudo-random columns (the first all ones on w and theta alike).
    let mut x: Vec<f64> = (0..n * p).map(|k| if k < n { 1.0 } else { rng.next_f64() }).collect();
    let mut y = vec![0.0; n * p];
    let mut my = vec![0.0; n * p];
    let mut s = vec![0.0; sf.n_rows() * p];
    let mut lam = vec![f64::INFINITY; p];
    let mut measures = vec![f64::INFINITY; n_modes];
    let mut worst_prev = f64::INFINITY;
    let mut done = 0;
    // Step `it` measures the Ritz pairs of `it` Rayleigh–Ritz steps, then takes one more
    // unless they are converged or `max_iter` steps are done.
    for it in 0..=max_iter {
        // Y = K^-1 M X (with M X kept: the error measure of the current Ritz pairs needs it).
        for j in 0..p {
            fe.mul_mass(&x[j * n..(j + 1) * n], &mut my[j * n..(j + 1) * n]);
        }
        y.copy_from_slice(&my);
        kf.solve_columns(&mut y, p);
        if it > 0 {
            for (i, e) in measures.iter_mut().enumerate() {
                *e = (lam[i] * dot(&y[i * n..(i + 1) * n], &my[i * n..(i + 1) * n]) - 1.0).abs();
            }
            let worst = (0..n_modes).map(|i| measures[i] / relative_gap(&lam, i)).fold(0.0f64, f64::max);
            let converged = measures.iter().all(|&e| e <= tol);
            // Round-off floor: no longer improving, and already within the promised accuracy.
            let stalled = it > 3 && worst <= MODE_TOL && worst > 0.5 * worst_prev;
            worst_prev = worst;
            if converged || stalled {
                break;
            }
        }
        if it == max_iter {
            break;
        }
        done = it + 1;
        m_orthonormalise(fe, &mut y, &mut my, n, p, &mut rng);
        for j in 0..p {
            sf.strains(&y[j * n..(j + 1) * n], &mut s[j * sf.n_rows()..(j + 1) * sf.n_rows()]);
        }
        let sm = MatRef::from_column_major_slice(&s, sf.n_rows(), p);
        let kr = sm.transpose() * sm;
        let kr = Mat::from_fn(p, p, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)]));
        let (_, q) = sym_eigen(kr.as_ref(), true)?;
        let q = q.expect("vectors requested");
        let xn = MatRef::from_column_major_slice(&y, n, p) * &q;
        let mut xm = xn;
        accurate_ritz_values(fe, None, &mut xm, &mut lam);
        // Ascending by the accurate Rayleigh quotients (they may reorder close pairs).
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&a, &b| lam[a].total_cmp(&lam[b]));
        let lam_sorted: Vec<f64> = order.iter().map(|&j| lam[j]).collect();
        lam.copy_from_slice(&lam_sorted);
        for (jn, &j) in order.iter().enumerate() {
            for i in 0..n {
                x[jn * n + i] = xm[(i, j)];
            }
        }
    }
    check_modes(&lam[..n_modes], &measures, &lam, &format!("subspace iteration ({done} step(s), {p} vectors)"))?;
    let phi = Mat::from_fn(n, n_modes, |i, j| x[j * n + i]);
    Ok((lam[..n_modes].to_vec(), phi))
}

/// Iteration vectors for `n_modes` modes of an `n`-DOF model: `max(2 n_modes, n_modes + 8)`
/// (Bathe), at most `n`.
pub fn subspace_size(n_modes: usize, n: usize) -> usize {
    (2 * n_modes).max(n_modes + 8).min(n)
}

/// Make the `p` columns of `y` (column-major, `n` rows) M-orthonormal in place, `my = M y`
/// kept alongside: classical Gram–Schmidt twice ("twice is enough"), a column that loses all
/// but `1e-10` of its M-norm to the previous ones replaced by a fresh pseudo-random vector.
fn m_orthonormalise(fe: &FeBeam, y: &mut [f64], my: &mut [f64], n: usize, p: usize, rng: &mut Xorshift) {
    for j in 0..p {
        let (done_y, rest_y) = y.split_at_mut(j * n);
        let (done_my, rest_my) = my.split_at_mut(j * n);
        let (yj, myj) = (&mut rest_y[..n], &mut rest_my[..n]);
        fe.mul_mass(yj, myj);
        for attempt in 0..4 {
            let norm0 = dot(yj, myj).max(0.0).sqrt();
            for _ in 0..2 {
                for k in 0..j {
                    let c = dot(&done_my[k * n..(k + 1) * n], yj);
                    yj.iter_mut().zip(&done_y[k * n..(k + 1) * n]).for_each(|(a, b)| *a -= c * b);
                }
            }
            fe.mul_mass(yj, myj);
            let norm = dot(yj, myj).max(0.0).sqrt();
            if norm > 1e-10 * norm0 && norm > 0.0 && norm.is_finite() {
                yj.iter_mut().chain(myj.iter_mut()).for_each(|v| *v /= norm);
                break;
            }
            // Numerically in the span of the previous columns: start a new direction.
            yj.iter_mut().for_each(|v| *v = rng.next_f64());
            fe.mul_mass(yj, myj);
            debug_assert!(attempt < 3, "m_orthonormalise: no independent direction found");
        }
    }
}

/// Largest eigenvalue `w_max^2` of (K, M) by Lanczos (a lower bound that converges to it).
pub fn lanczos_max_eigenvalue(fe: &FeBeam) -> Result<f64> {
    lanczos_max_eigenvalue_with(fe, LANCZOS_MAX_STEPS, LANCZOS_TOL)
}

/// Top eigenvalue of the symmetric tridiagonal (alpha, beta) and the last component of its
/// normalised eigenvector. The eigenvalue comes from faer's QR path (eigenvalues only); the
/// eigenvector from inverse iteration with a pivoted tridiagonal solve: faer 0.24's
/// divide-and-conquer eigenvectors (used from n = 128) were measured with backward errors of
/// 2e-5 ||T|| on Lanczos matrices (`tests/data/faer_dc_tridiagonal_130.txt`).
fn tridiagonal_top(alpha: &[f64], beta: &[f64]) -> Result<(f64, f64)> {
    let k = alpha.len();
    let t = Mat::from_fn(k, k, |i, j| {
        if i == j {
            alpha[i]
        } else if i == j + 1 {
            beta[j]
        } else if j == i + 1 {
            beta[i]
        } else {
            0.0
        }
    });
    let ev = t.self_adjoint_eigenvalues(Side::Lower).map_err(|e| numerical(format!("Lanczos tridiagonal eigen: {e:?}")))?;
    let theta = ev[k - 1];
    if k == 1 {
        return Ok((theta, 1.0));
    }
    let scale = alpha.iter().chain(beta).fold(0.0f64, |m, x| m.max(x.abs()));
    let mut x = vec![1.0; k];
    for _ in 0..3 {
        tridiagonal_solve_shifted(alpha, beta, theta, scale * 1e-15, &mut x);
        let nrm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return Err(numerical("Lanczos inverse iteration broke down"));
        }
        x.iter_mut().for_each(|v| *v /= nrm);
    }
    Ok((theta, x[k - 1]))
}

/// Solve `(T - sigma I) y = x` in place for the symmetric tridiagonal T (diagonal `alpha`,
/// off-diagonal `beta`) by Gaussian elimination with partial pivoting (LAPACK dgttrf/dgtts2);
/// zero pivots are replaced by `tiny` (inverse iteration wants the near-singular solve).
fn tridiagonal_solve_shifted(alpha: &[f64], beta: &[f64], sigma: f64, tiny: f64, x: &mut [f64]) {
    let n = alpha.len();
    let mut d: Vec<f64> = alpha.iter().map(|a| a - sigma).collect();
    let mut dl: Vec<f64> = beta.to_vec();
    let mut du: Vec<f64> = beta.to_vec();
    let mut du2 = vec![0.0; n.saturating_sub(2)];
    let mut swapped = vec![false; n.saturating_sub(1)];
    for i in 0..n - 1 {
        if d[i].abs() >= dl[i].abs() {
            if d[i] == 0.0 {
                d[i] = tiny;
            }
            let f = dl[i] / d[i];
            dl[i] = f;
            d[i + 1] -= f * du[i];
        } else {
            let f = d[i] / dl[i];
            d[i] = dl[i];
            dl[i] = f;
            let tmp = du[i];
            du[i] = d[i + 1];
            d[i + 1] = tmp - f * d[i + 1];
            if i + 2 < n {
                du2[i] = du[i + 1];
                du[i + 1] *= -f;
            }
            swapped[i] = true;
        }
    }
    if d[n - 1] == 0.0 {
        d[n - 1] = tiny;
    }
    for i in 0..n - 1 {
        if swapped[i] {
            let tmp = x[i];
            x[i] = x[i + 1];
            x[i + 1] = tmp - dl[i] * x[i];
        } else {
            x[i + 1] -= dl[i] * x[i];
        }
    }
    x[n - 1] /= d[n - 1];
    if n >= 2 {
        x[n - 2] = (x[n - 2] - du[n - 2] * x[n - 1]) / d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        x[i] = (x[i] - du[i] * x[i + 1] - du2[i] * x[i + 2]) / d[i];
    }
}

/// Lanczos on `M^-1 K` (self-adjoint in the M inner product). Stops when the top Ritz value
/// theta has residual bound `beta_{j+1} |s_j| <= tol * theta` (then an eigenvalue lies within
/// that distance of theta), or after `max_steps`.
pub fn lanczos_max_eigenvalue_with(fe: &FeBeam, max_steps: usize, tol: f64) -> Result<f64> {
    let n = fe.n_free();
    let (m, k) = (fe.mass(), fe.stiffness());
    let mut mf = fe.factor_mk(1.0, 0.0)?;
    let mut rng = Xorshift::new(0xD1B5_4A32_D192_ED03);
    let mut v: Vec<f64> = (0..n).map(|_| rng.next_f64()).collect();
    let mut mv = vec![0.0; n];
    sparse_mul(m, &v, &mut mv);
    let nrm = dot(&v, &mv).sqrt();
    v.iter_mut().for_each(|a| *a /= nrm);
    mv.iter_mut().for_each(|a| *a /= nrm);
    let mut v_prev = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut mw = vec![0.0; n];
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut beta_prev = 0.0;
    let steps = max_steps.min(n).max(1);
    let mut theta = 0.0;
    for j in 0..steps {
        sparse_mul(k, &v, &mut w);
        let a = dot(&v, &w); // v^T K v = <v, M^-1 K v>_M
        mf.solve(&mut w, 1);
        for i in 0..n {
            w[i] -= a * v[i] + beta_prev * v_prev[i];
        }
        // Local re-orthogonalisation against v, twice ("twice is enough", Parlett): once is
        // not, when w cancels heavily (a converging Ritz value), and the lost local
        // orthogonality then produces Ritz values above the spectrum.
        let mut a_corr = a;
        for _ in 0..2 {
            let c = dot(&mv, &w);
            w.iter_mut().zip(&v).for_each(|(wi, vi)| *wi -= c * vi);
            a_corr += c;
        }
        alpha.push(a_corr);
        sparse_mul(m, &w, &mut mw);
        let b = dot(&w, &mw).max(0.0).sqrt();
        let last = j + 1 == steps;
        let invariant = b <= 1e-13 * alpha.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        if (j + 1) % 5 == 0 || last || invariant {
            let (th, s_last) = tridiagonal_top(&alpha, &beta)?;
            theta = th;
            if invariant || b * s_last.abs() <= tol * th.abs() {
                return Ok(theta);
            }
        }
        beta.push(b);
        for i in 0..n {
            v_prev[i] = v[i];
            v[i] = w[i] / b;
            mv[i] = mw[i] / b;
        }
        beta_prev = b;
    }
    Ok(theta)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
