//! Eigen solvers for the generalized symmetric problem `K phi = w^2 M phi` of a beam.
//!
//! - Dense (small models): Cholesky `M = L L^T`, symmetric eigen of `L^-1 K L^-T`,
//!   `phi = L^-T y`. Exact to round-off, mass-orthonormal by construction; O(n^3).
//! - Subspace iteration (large models, lowest modes): Bathe's algorithm with the sparse
//!   Cholesky factor of K, `p = max(2 n, n + 8)` iteration vectors, Rayleigh–Ritz each step.
//!   Mode i converges like `(w_i / w_{p+1})^2` per step for the vector and its square for the
//!   eigenvalue; beam spectra grow like k^4, so this is fast. Stopped when every requested
//!   eigenvalue changes by less than `SUBSPACE_TOL` (relative) between two steps.
//! - Lanczos (largest eigenvalue only): three-term Lanczos on `M^-1 K` in the M inner
//!   product with local re-orthogonalisation. Ritz values of a symmetric operator never exceed
//!   its largest eigenvalue, so the estimate approaches `w_max^2` from below; the caller adds a
//!   small margin.

use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::sparse::SparseColMatRef;
use faer::{Mat, MatRef, Par, Side};

use super::assembly::sparse_mul;
use super::fe::FeBeam;
use crate::error::{CoreError, Result};

/// Largest model (free DOFs) solved with the dense eigen solver in modal analysis.
pub const DENSE_EIGEN_MAX_DOF: usize = 2500;
/// Relative eigenvalue change at which subspace iteration stops.
pub const SUBSPACE_TOL: f64 = 1e-12;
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

/// All eigenpairs of the dense pencil (K, M), eigenvalues ascending; `phi^T M phi = I`.
/// `vectors = false` skips the eigenvectors (cheaper).
pub fn dense_generalized_eigen(m: MatRef<'_, f64>, k: MatRef<'_, f64>, vectors: bool) -> Result<(Vec<f64>, Option<Mat<f64>>)> {
    let n = m.nrows();
    if n == 0 {
        return Ok((Vec::new(), vectors.then(|| Mat::zeros(0, 0))));
    }
    let llt = m.llt(Side::Lower).map_err(|e| numerical(format!("mass matrix is not positive definite ({e:?})")))?;
    let l = llt.L();
    let mut x = k.to_owned();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq); // L^-1 K
    let mut a = x.transpose().to_owned(); // K L^-T (K symmetric)
    solve_lower_triangular_in_place(l, a.as_mut(), Par::Seq); // L^-1 K L^-T
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    if vectors {
        let evd = a.self_adjoint_eigen(Side::Lower).map_err(|e| numerical(format!("dense eigen solver: {e:?}")))?;
        let lam: Vec<f64> = evd.S().column_vector().iter().copied().collect();
        let mut phi = evd.U().to_owned();
        solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
        Ok((lam, Some(phi)))
    } else {
        let lam = a.self_adjoint_eigenvalues(Side::Lower).map_err(|e| numerical(format!("dense eigen solver: {e:?}")))?;
        Ok((lam, None))
    }
}

/// All eigenvalues `w^2` [rad^2/s^2] of the sparse pencil (K, M), ascending (dense solve).
pub fn dense_generalized_eigenvalues(m: SparseColMatRef<'_, usize, f64>, k: SparseColMatRef<'_, usize, f64>, _prefix: &str) -> Result<Vec<f64>> {
    Ok(dense_generalized_eigen(m.to_dense().as_ref(), k.to_dense().as_ref(), false)?.0)
}

/// The lowest `n` eigenvalues `w^2` of the beam, dense or by subspace iteration by size.
pub fn lowest_eigenvalues(fe: &FeBeam, n: usize) -> Result<Vec<f64>> {
    if fe.n_free() <= DENSE_EIGEN_MAX_DOF {
        let mut lam = dense_generalized_eigenvalues(fe.mass(), fe.stiffness(), fe.prefix())?;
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

/// Lowest `n_modes` eigenpairs by subspace iteration: `(w^2 ascending, phi n_free x n_modes)`,
/// `phi^T M phi = I`.
pub fn subspace_iteration(fe: &FeBeam, n_modes: usize, tol: f64, max_iter: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = fe.n_free();
    let p = (2 * n_modes).max(n_modes + 8).min(n);
    let mut kf = fe.factor_mk(0.0, 1.0)?;
    let m = fe.mass();
    // Start vectors: diag(M) (excites every DOF) and pseudo-random columns, as Bathe suggests.
    let mut x = vec![0.0; n * p];
    let mut rng = Xorshift::new(0x9E37_79B9_7F4A_7C15);
    let col_ptr = m.symbolic().col_ptr();
    let row_idx = m.symbolic().row_idx();
    for j in 0..n {
        for q in col_ptr[j]..col_ptr[j + 1] {
            if row_idx[q] == j {
                x[j] = m.val()[q];
            }
        }
    }
    for v in x[n..].iter_mut() {
        *v = rng.next_f64();
    }
    let mut y = vec![0.0; n * p];
    let mut my = vec![0.0; n * p];
    let mut lam_old = vec![f64::INFINITY; n_modes];
    for it in 0..max_iter {
        for j in 0..p {
            sparse_mul(m, &x[j * n..(j + 1) * n], &mut y[j * n..(j + 1) * n]);
        }
        let mut xb = y.clone();
        kf.solve(&mut xb, p); // xb = K^-1 M x
        for j in 0..p {
            sparse_mul(m, &xb[j * n..(j + 1) * n], &mut my[j * n..(j + 1) * n]);
        }
        let xbm = MatRef::from_column_major_slice(&xb, n, p);
        // Projected stiffness xb^T K xb = xb^T (M x), projected mass xb^T M xb.
        let kr = xbm.transpose() * MatRef::from_column_major_slice(&y, n, p);
        let mr = xbm.transpose() * MatRef::from_column_major_slice(&my, n, p);
        let kr = Mat::from_fn(p, p, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)]));
        let mr = Mat::from_fn(p, p, |i, j| 0.5 * (mr[(i, j)] + mr[(j, i)]));
        let (lam, q) = dense_generalized_eigen(mr.as_ref(), kr.as_ref(), true)?;
        let q = q.expect("vectors requested");
        let xn = xbm * &q;
        for j in 0..p {
            for i in 0..n {
                x[j * n + i] = xn[(i, j)];
            }
        }
        let converged = (0..n_modes).all(|i| (lam[i] - lam_old[i]).abs() <= tol * lam[i].abs());
        lam_old.copy_from_slice(&lam[..n_modes]);
        if converged && it > 0 {
            let phi = Mat::from_fn(n, n_modes, |i, j| x[j * n + i]);
            return Ok((lam_old, phi));
        }
    }
    Err(numerical(format!("subspace iteration for {n_modes} modes did not converge to {tol:e} in {max_iter} iterations")))
}

/// Largest eigenvalue `w_max^2` of (K, M) by Lanczos (a lower bound that converges to it).
pub fn lanczos_max_eigenvalue(fe: &FeBeam) -> Result<f64> {
    lanczos_max_eigenvalue_with(fe, LANCZOS_MAX_STEPS, LANCZOS_TOL)
}

/// Top eigenvalue of the symmetric tridiagonal (alpha, beta) and the last component of its
/// normalised eigenvector.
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
    let evd = t.self_adjoint_eigen(Side::Lower).map_err(|e| numerical(format!("Lanczos tridiagonal eigen: {e:?}")))?;
    Ok((evd.S().column_vector()[k - 1], evd.U()[(k - 1, k - 1)]))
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
        // Local re-orthogonalisation against v keeps the recurrence accurate.
        let c = dot(&mv, &w);
        w.iter_mut().zip(&v).for_each(|(wi, vi)| *wi -= c * vi);
        alpha.push(a + c);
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
