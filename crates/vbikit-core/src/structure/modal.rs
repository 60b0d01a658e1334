//! Modal analysis of an [`FeBeam`] and the modal form [`ModalBeam`] of the structure.
//!
//! Decisions:
//! - Up to [`DENSE_EIGEN_MAX_DOF`] free DOFs (or when more than half the DOFs would be in the
//!   subspace) the dense generalized eigen solver is used; above, subspace iteration. Both
//!   work on the strain form of K, not the assembled K, whose rounding spoils the lowest
//!   modes of fine meshes (`eigen.rs`, `strain_form.rs`), and every returned mode has passed an
//!   accuracy check (relative error bound of w^2 below `MODE_TOL` = 1e-8), else the analysis
//!   fails with a `CoreError::Solver` naming the mode.
//! - Shapes are mass-normalised (`phi^T M phi = I`) and signed so that the largest-magnitude
//!   vertical (w) entry of each mode is positive, which makes results reproducible across
//!   solvers and CPUs.
//! - Modal damping is the exact projection of the FE Rayleigh damping: for `C = a0 M + a1 K`,
//!   `phi_i^T C phi_i = a0 + a1 w_i^2 = 2 zeta_i w_i` and the projected C is diagonal.

use faer::Mat;

use super::eigen::{self, DENSE_EIGEN_MAX_DOF};
use super::fe::FeBeam;
use super::{FactoredMatrix, ShapeVec, Structure};
use crate::error::{CoreError, Result};

/// Natural modes of a beam.
#[derive(Debug, Clone)]
pub struct ModalAnalysis {
    /// Circular frequencies w_i [rad/s], ascending.
    pub circular_frequencies: Vec<f64>,
    /// Mode shapes on the free FE DOFs, `n_free x n_modes`, `phi^T M phi = I` [1/sqrt(kg)].
    pub shapes: Mat<f64>,
}

/// Which eigen solver [`modal_analysis_with`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EigenMethod {
    /// Dense up to [`DENSE_EIGEN_MAX_DOF`] free DOFs or when the subspace would hold more than
    /// half of them, subspace iteration otherwise.
    Auto,
    Dense,
    SubspaceIteration,
}

/// The first `n_modes` modes of `fe` (solver chosen by model size).
/// `n_modes` outside `1..=n_free` is refused naming `<prefix>.form.n_modes`.
pub fn modal_analysis(fe: &FeBeam, n_modes: usize) -> Result<ModalAnalysis> {
    modal_analysis_with(fe, n_modes, EigenMethod::Auto, &format!("{}.form.n_modes", fe.prefix()))
}

/// [`modal_analysis`] with an explicit solver; `field` names `n_modes` in error messages.
pub fn modal_analysis_with(fe: &FeBeam, n_modes: usize, method: EigenMethod, field: &str) -> Result<ModalAnalysis> {
    let n = fe.n_free();
    if n_modes == 0 || n_modes > n {
        return Err(CoreError::config(field, n_modes, format!("must be between 1 and the number of free DOFs of the FE model ({n})")));
    }
    let dense = match method {
        // Dense also when the subspace would hold more than half the model: its O(n p^2)
        // steps then cost as much as the O(n^3) dense solve, without its certainty.
        EigenMethod::Auto => n <= DENSE_EIGEN_MAX_DOF || 2 * eigen::subspace_size(n_modes, n) > n,
        EigenMethod::Dense => true,
        EigenMethod::SubspaceIteration => false,
    };
    let (lam, mut phi) = eigen::lowest_modes(fe, n_modes, dense)?;
    // Sign: largest |w| entry positive (rotation entries carry other units, so only w counts);
    // a mode with no w at all (the twist of a torsion beam) by its largest twist entry.
    let layout = fe.layout();
    let n_nodes = fe.node_x().len();
    let w_rows: Vec<usize> = if layout.bending { (0..n_nodes).filter_map(|i| fe.dof_map().free(layout.w(i))).collect() } else { Vec::new() };
    let phi_rows: Vec<usize> = if layout.torsion { (0..n_nodes).filter_map(|i| fe.dof_map().free(layout.phi(i))).collect() } else { Vec::new() };
    for j in 0..n_modes {
        let mut best = 0.0f64;
        for &r in &w_rows {
            if phi[(r, j)].abs() > best.abs() {
                best = phi[(r, j)];
            }
        }
        if best == 0.0 {
            for &r in &phi_rows {
                if phi[(r, j)].abs() > best.abs() {
                    best = phi[(r, j)];
                }
            }
        }
        if best < 0.0 {
            for i in 0..n {
                phi[(i, j)] = -phi[(i, j)];
            }
        }
    }
    let circular_frequencies = lam.iter().map(|&l| l.max(0.0).sqrt()).collect();
    Ok(ModalAnalysis { circular_frequencies, shapes: phi })
}

/// The structure in modal coordinates: `q` (len n) with `w = Phi q` on the FE DOFs;
/// M = I, C = diag(2 zeta_i w_i), K = diag(w_i^2).
#[derive(Debug, Clone)]
pub struct ModalBeam {
    fe: FeBeam,
    modes: ModalAnalysis,
    /// Mode shapes row-major (`phi_rm[dof * n + i]`) so a shape-vector projection reads
    /// contiguous memory.
    phi_rm: Vec<f64>,
    omega2: Vec<f64>,
    two_zeta_omega: Vec<f64>,
}

impl ModalBeam {
    /// Modal form of `fe` on its first `n_modes` modes; `n_modes` errors name
    /// `<prefix>.form.n_modes`.
    pub fn new(fe: &FeBeam, n_modes: usize, prefix: &str) -> Result<ModalBeam> {
        let modes = modal_analysis_with(fe, n_modes, EigenMethod::Auto, &format!("{prefix}.form.n_modes"))?;
        Ok(Self::from_modes(fe, modes))
    }

    /// Modal form from an already computed modal analysis of `fe`.
    pub fn from_modes(fe: &FeBeam, modes: ModalAnalysis) -> ModalBeam {
        let n = modes.circular_frequencies.len();
        let nf = fe.n_free();
        let mut phi_rm = vec![0.0; nf * n];
        for d in 0..nf {
            for i in 0..n {
                phi_rm[d * n + i] = modes.shapes[(d, i)];
            }
        }
        let (a0, a1) = fe.rayleigh_coefficients();
        let omega2 = modes.circular_frequencies.iter().map(|w| w * w).collect();
        // phi_i^T (a0 M + a1 K) phi_i = a0 + a1 w_i^2 = 2 zeta_i w_i.
        let two_zeta_omega = modes.circular_frequencies.iter().map(|w| a0 + a1 * w * w).collect();
        ModalBeam { fe: fe.clone(), modes, phi_rm, omega2, two_zeta_omega }
    }

    /// The FE beam the modes belong to (moments, nodal outputs).
    pub fn fe(&self) -> &FeBeam {
        &self.fe
    }
    pub fn modes(&self) -> &ModalAnalysis {
        &self.modes
    }
    pub fn n_modes(&self) -> usize {
        self.omega2.len()
    }
    /// Circular frequencies [rad/s].
    pub fn circular_frequencies(&self) -> &[f64] {
        &self.modes.circular_frequencies
    }
    /// Modal damping ratios zeta_i = a0/(2 w_i) + a1 w_i/2 [-].
    pub fn damping_ratios(&self) -> Vec<f64> {
        self.two_zeta_omega.iter().zip(&self.modes.circular_frequencies).map(|(c, w)| c / (2.0 * w)).collect()
    }
    /// Expand modal coordinates to the free FE DOFs: `out = Phi q` (len n_free).
    pub fn to_fe_dofs(&self, q: &[f64], out: &mut [f64]) {
        let n = self.n_modes();
        assert!(q.len() == n && out.len() == self.fe.n_free(), "to_fe_dofs: dimension mismatch");
        for (d, o) in out.iter_mut().enumerate() {
            *o = self.phi_rm[d * n..(d + 1) * n].iter().zip(q).map(|(p, qi)| p * qi).sum();
        }
    }
}

/// `A = diag(c_m + c_c 2 zeta w + c_k w^2)`: solving is a division.
#[derive(Debug, Clone)]
struct DiagonalFactor {
    inv: Vec<f64>,
}

impl FactoredMatrix for DiagonalFactor {
    fn dim(&self) -> usize {
        self.inv.len()
    }
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        let n = self.inv.len();
        assert!(rhs.len() == n * ncols, "solve_in_place: dimension mismatch");
        for col in rhs.chunks_mut(n.max(1)) {
            col.iter_mut().zip(&self.inv).for_each(|(x, d)| *x *= d);
        }
    }
    fn box_clone(&self) -> Box<dyn FactoredMatrix> {
        Box::new(self.clone())
    }
}

impl Structure for ModalBeam {
    fn n_dof(&self) -> usize {
        self.n_modes()
    }
    fn length(&self) -> f64 {
        self.fe.length()
    }
    fn max_nnz(&self) -> usize {
        self.n_modes()
    }
    /// The FE beam's span (`shape_at` below is empty where its element search is).
    fn contact_span(&self) -> (f64, f64) {
        self.fe.contact_span()
    }
    fn shape_at(&self, x: f64, y: f64, out: &mut ShapeVec) {
        let s = self.fe.local_shape_at(x, y);
        if s.len == 0 {
            out.len = 0;
            return;
        }
        let n = self.n_modes();
        out.len = n;
        for i in 0..n {
            out.idx[i] = i;
            out.n[i] = 0.0;
            out.dn[i] = 0.0;
            out.ddn[i] = 0.0;
        }
        for k in 0..s.len {
            let row = &self.phi_rm[s.idx[k] * n..(s.idx[k] + 1) * n];
            for i in 0..n {
                out.n[i] += s.n[k] * row[i];
                out.dn[i] += s.dn[k] * row[i];
                out.ddn[i] += s.ddn[k] * row[i];
            }
        }
    }
    fn flexural_rigidity_at(&self, x: f64) -> f64 {
        self.fe.flexural_rigidity_at(x)
    }
    fn mul_mass(&self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(q);
    }
    fn mul_damping(&self, q: &[f64], out: &mut [f64]) {
        out.iter_mut().zip(q.iter().zip(&self.two_zeta_omega)).for_each(|(o, (qi, c))| *o = c * qi);
    }
    fn mul_stiffness(&self, q: &[f64], out: &mut [f64]) {
        out.iter_mut().zip(q.iter().zip(&self.omega2)).for_each(|(o, (qi, k))| *o = k * qi);
    }
    fn mul_damping_stiffness(&self, v: &[f64], y: &[f64], out: &mut [f64], _scratch: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.two_zeta_omega[i] * v[i] + self.omega2[i] * y[i];
        }
    }
    fn factor(&self, c_m: f64, c_c: f64, c_k: f64) -> Result<Box<dyn FactoredMatrix>> {
        let mut inv = Vec::with_capacity(self.n_modes());
        for i in 0..self.n_modes() {
            let d = c_m + c_c * self.two_zeta_omega[i] + c_k * self.omega2[i];
            if !(d.is_finite() && d > 0.0) {
                return Err(CoreError::config(
                    format!("{}.supports", self.fe.prefix()),
                    format!("mode {}", i + 1),
                    format!("the modal matrix c_m + c_c 2 zeta w + c_k w^2 = {d:e} is not positive"),
                ));
            }
            inv.push(1.0 / d);
        }
        Ok(Box::new(DiagonalFactor { inv }))
    }
    fn max_circular_frequency(&self) -> Result<f64> {
        Ok(self.modes.circular_frequencies.last().copied().unwrap_or(0.0))
    }
}
