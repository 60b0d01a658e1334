//! Natural frequencies and mode shapes (undamped, `K phi = w^2 M phi`) and damped eigenvalues
//! of a state matrix.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{CoreError, Result};

/// Undamped modes, ascending: frequencies [Hz], circular frequencies [rad/s] and mass-normalised
/// shapes (columns, `phi^T M phi = I`).
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    pub frequencies_hz: Vec<f64>,
    pub omega: Vec<f64>,
    pub shapes: DMatrix<f64>,
}

/// Solve `K phi = w^2 M phi` by reducing with the Cholesky factor `M = L L^T` to the symmetric
/// problem `L^-1 K L^-T y = w^2 y` (symmetric, so the eigenvectors are real and orthogonal).
/// Eigenvalues that are negative only by rounding (rigid-body modes) are reported as 0.
pub fn undamped_modes(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Result<Modes> {
    let l = mass.clone().cholesky().ok_or_else(|| CoreError::config("system.mass", "matrix", "must be positive definite"))?.l();
    let linv = l.clone().try_inverse().ok_or_else(|| CoreError::config("system.mass", "matrix", "must be positive definite"))?;
    let mut s = &linv * stiffness * linv.transpose();
    s = (&s + s.transpose()) * 0.5;
    let eig = s.symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let n = order.len();
    let mut shapes = DMatrix::zeros(n, n);
    let mut omega = Vec::with_capacity(n);
    for (j, &k) in order.iter().enumerate() {
        omega.push(eig.eigenvalues[k].max(0.0).sqrt());
        let mut phi: DVector<f64> = linv.transpose() * eig.eigenvectors.column(k);
        // Sign convention: the largest component positive, so shapes are reproducible.
        let imax = phi.iamax();
        if phi[imax] < 0.0 {
            phi = -phi;
        }
        shapes.set_column(j, &phi);
    }
    Ok(Modes { frequencies_hz: omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect(), omega, shapes })
}

/// One eigenvalue `lambda` of the state matrix: `|lambda|` [rad/s] as the (undamped-equivalent)
/// natural frequency, damping ratio `zeta = -Re(lambda) / |lambda|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedMode {
    pub eigenvalue: Complex<f64>,
    pub frequency_hz: f64,
    /// Damped frequency `|Im(lambda)| / 2 pi` [Hz].
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
}

/// Eigenvalues of `A` (complex Schur; nalgebra gives eigenvalues only, which is all this
/// needs), sorted by `|lambda|` then by imaginary part. A zero eigenvalue has `zeta = 1`.
pub fn damped_modes(a: &DMatrix<f64>) -> Vec<DampedMode> {
    let ev = a.complex_eigenvalues();
    let mut modes: Vec<DampedMode> = ev
        .iter()
        .map(|&l| {
            let r = l.norm();
            DampedMode {
                eigenvalue: l,
                frequency_hz: r / (2.0 * std::f64::consts::PI),
                damped_frequency_hz: l.im.abs() / (2.0 * std::f64::consts::PI),
                damping_ratio: if r > 0.0 { -l.re / r } else { 1.0 },
            }
        })
        .collect();
    modes.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz).then(x.eigenvalue.im.total_cmp(&y.eigenvalue.im)));
    modes
}
