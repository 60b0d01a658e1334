//! The finite-element beam: [`FeBeam`] implements [`Structure`] on the free DOFs.
//!
//! Decisions (see also `assembly.rs`):
//! - Factorisation: one symbolic sparse Cholesky (AMD ordering) computed at construction on
//!   the common M/K pattern and shared (`Arc`) by every numeric factorisation. Numeric
//!   factorisation and solves run sequentially (`Par::Seq`): the matrices are banded and
//!   small per solve, and batches parallelise one level up.
//! - The Newmark effective matrix and the per-step products use band storage
//!   (`banded.rs`) when the pattern's half-bandwidth is at most
//!   [`banded::MAX_HALF_BANDWIDTH`] (always, for node-major beams): O(n) with no per-call
//!   overhead. The sparse Cholesky stays for statics and the Lanczos estimate of `w_max`, and
//!   is the fallback.
//! - The lowest modes (modal analysis, Rayleigh fitting) do not read the assembled K: its
//!   rounding gives them relative errors growing roughly like `eps (k h)^-4` (2e-3 at 5000
//!   elements over 100 m). They use the strain form `K = A^T A` kept here
//!   (`strain_form.rs`). So does `factor(0, 0, c_k)` (statics, the quasi-static influence
//!   lines of a run): the static midspan deflection is within 1e-8 of `P L^3 / (48 EI)` up
//!   to 50 000 elements (with the assembled K: 4e-3 off at 5000 elements, 0.14 at 20 000).
//!   The FE time stepping still forms `K y` with the assembled K and carries that error on
//!   fine meshes (the FE crossing on 5000 elements is 7e-3 off Fryba's series): left open.
//! - `solve_in_place` keeps its own scratch (`MemBuffer`) sized for the widest right-hand
//!   side seen so far, so repeated solves never allocate.
//! - Rayleigh damping `C = a0 M + a1 K`; from (mode, ratio) pairs the two coefficients solve
//!   `zeta = a0/(2 w) + a1 w/2` at the two FE circular frequencies. Negative fitted
//!   coefficients are refused (they give negative damping in some frequency band).
//! - Bending moment `EI w''`: inside an element from that element's cubic; at an interior node
//!   the mean of the two adjacent elements' end values (the FE w'' jumps there; the mean is the
//!   usual nodal recovery and is exact for a linear moment diagram).
//! - `max_circular_frequency`: exact (dense eigenvalues) up to [`DENSE_OMEGA_MAX_DOF`] free
//!   DOFs; above, a Lanczos estimate (see [`super::eigen::lanczos_max_eigenvalue`]) times
//!   `1 + OMEGA_SAFETY`. Cached after the first call.

use std::sync::{Arc, OnceLock};

use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::{SparseColMat, SparseColMatRef};
use faer::Side;

use super::assembly::{assemble_layout, hermite_shape, sparse_mul, sparse_mul_combined, sparse_mul_damping_stiffness, DofMap};
use super::beam::{BeamSpec, Damping};
use super::eigen;
use super::strain_form::StrainForm;
use super::torsion::{linear_shape, DofLayout};
use super::{ShapeVec, Structure};
use crate::error::{CoreError, Result};
use crate::linalg::banded::{self, BandedLdlt, SymBand};
use crate::linalg::sparse_cholesky::SparseLlt;
use crate::linalg::FactoredMatrix;

/// Up to this many free DOFs the largest frequency is computed exactly (dense eigenvalues).
pub const DENSE_OMEGA_MAX_DOF: usize = 600;
/// Relative margin added to the Lanczos estimate of the largest circular frequency, so that
/// the estimate is not below the true value (Lanczos Ritz values approach it from below).
pub const OMEGA_SAFETY: f64 = 2e-3;

/// The shape vector of one point in FE form: at most 4 free DOFs (6 with torsion), on the stack.
#[derive(Debug, Clone, Copy, Default)]
pub struct LocalShape {
    pub len: usize,
    pub idx: [usize; 6],
    pub n: [f64; 6],
    pub dn: [f64; 6],
    pub ddn: [f64; 6],
}

/// `(beta K)^-1` through the strain-form factor `K = R^T R`.
#[derive(Debug, Clone)]
struct ScaledStiffness {
    factor: super::strain_form::StiffnessFactor,
    inv_scale: f64,
}

impl FactoredMatrix for ScaledStiffness {
    fn dim(&self) -> usize {
        self.factor.dim()
    }
    fn solve_in_place(&mut self, rhs: &mut [f64], ncols: usize) {
        assert!(rhs.len() == self.dim() * ncols, "solve_in_place: dimension mismatch");
        self.factor.solve_columns(rhs, ncols);
        rhs.iter_mut().for_each(|x| *x *= self.inv_scale);
    }
    fn box_clone(&self) -> Box<dyn FactoredMatrix> {
        Box::new(self.clone())
    }
}

/// A multi-span Euler–Bernoulli beam discretised with Hermitian elements.
#[derive(Debug, Clone)]
pub struct FeBeam {
    prefix: String,
    node_x: Vec<f64>,
    /// `n_el / L` when the nodes are equally spaced (to 1e-12 of an element), else 0: a
    /// first guess of the element under a point, corrected against `node_x`.
    uniform_inv_h: f64,
    ei: Vec<f64>,
    /// Torsional rigidity GJ per element [N m^2] (empty without torsion).
    gj: Vec<f64>,
    layout: DofLayout,
    dofs: DofMap,
    mass: SparseColMat<usize, f64>,
    stiffness: SparseColMat<usize, f64>,
    symbolic: Arc<SymbolicCholesky<usize>>,
    /// K in factored form `A^T A`, for accurate eigen solves on fine meshes (`strain_form.rs`).
    strain: Arc<StrainForm>,
    /// Whether the time step forms its elastic forces through `strain` (fine meshes) rather
    /// than the assembled K (see [`strain_forces_needed`]).
    strain_forces: bool,
    /// Band copies of M and K, and of C when damped (`None` if the band is too wide).
    bands: Option<Bands>,
    a0: f64,
    a1: f64,
    omega_max: OnceLock<f64>,
}

/// M, K and C = a0 M + a1 K in band storage (C `None` when a0 = a1 = 0).
#[derive(Debug, Clone)]
struct Bands {
    mass: SymBand,
    stiffness: SymBand,
    damping: Option<SymBand>,
}

/// DOFs from which a beam's set-up, and each later sparse factorisation, runs on a helper
/// thread so that an interrupt is seen while faer works or large matrices are copied (below
/// it the whole set-up takes well under a second).
const LONG_FACTOR_DOFS: usize = 200_000;

impl FeBeam {
    /// Validate `spec` (field paths start with `prefix`, e.g. `bridge`), assemble M and K,
    /// analyse their pattern and fit the damping.
    pub fn new(spec: &BeamSpec, prefix: &str) -> Result<FeBeam> {
        Self::with_layout(spec, prefix, DofLayout::of(spec))
    }

    /// [`Self::new`] on the DOFs of `layout` (the torsion part alone, for its modes: then
    /// undamped).
    pub fn with_layout(spec: &BeamSpec, prefix: &str, layout: DofLayout) -> Result<FeBeam> {
        spec.validate(prefix)?;
        if layout.per_node() * spec.n_nodes() < LONG_FACTOR_DOFS {
            return Self::build(spec, prefix, layout);
        }
        // A fine mesh: seconds of set-up, some of it in single library calls (faer's AMD
        // analysis and factorisation) and whole-matrix copies that cannot poll, so all of it
        // runs on a helper thread while this thread watches for Ctrl-C.
        let (spec, prefix) = (spec.clone(), prefix.to_string());
        crate::interrupt::interruptible(false, move || Self::build(&spec, &prefix, layout))?
    }

    /// [`Self::with_layout`] after validation, on this thread.
    fn build(spec: &BeamSpec, prefix: &str, layout: DofLayout) -> Result<FeBeam> {
        let asm = assemble_layout(spec, layout)?;
        let symbolic = factorize_symbolic_cholesky(asm.stiffness.symbolic(), Side::Lower, SymmetricOrdering::Amd, Default::default())
            .map_err(|e| format!("{e:?}"))
            .map_err(|e| CoreError::config(format!("{prefix}.node_x"), format!("{} nodes", spec.n_nodes()), format!("symbolic factorisation failed: {e}")))?;
        let strain = Arc::new(StrainForm::new(spec, &asm.dofs));
        let mut fe = FeBeam {
            prefix: prefix.to_string(),
            node_x: spec.node_x.clone(),
            uniform_inv_h: uniform_inverse_spacing(&spec.node_x),
            ei: spec.flexural_rigidity.clone(),
            gj: if layout.torsion { spec.torsional_stiffness.clone().unwrap_or_default() } else { Vec::new() },
            layout,
            dofs: asm.dofs,
            mass: asm.mass,
            stiffness: asm.stiffness,
            symbolic: Arc::new(symbolic),
            strain,
            strain_forces: strain_forces_needed(&spec.node_x),
            bands: None,
            a0: 0.0,
            a1: 0.0,
            omega_max: OnceLock::new(),
        };
        // K must be positive definite: validation excludes mechanisms, this catches the rest
        // (e.g. springs so soft that K is singular in floating point).
        fe.factor_values(0.0, 1.0)?;
        let (a0, a1) = match &spec.damping {
            _ if !layout.bending => (0.0, 0.0),
            Damping::None => (0.0, 0.0),
            Damping::RayleighCoefficients { mass_coefficient, stiffness_coefficient } => (*mass_coefficient, *stiffness_coefficient),
            // Mode numbers count bending modes (`torsion.rs`): fitted on the bending part.
            Damping::Rayleigh { .. } if layout.torsion => FeBeam::new(&spec.bending_part(), prefix)?.rayleigh_coefficients(),
            Damping::Rayleigh { modes, ratios } => fe.fit_rayleigh(*modes, *ratios)?,
        };
        fe.a0 = a0;
        fe.a1 = a1;
        let b = banded::half_bandwidth(fe.stiffness());
        if b <= banded::MAX_HALF_BANDWIDTH {
            let mass = SymBand::from_sparse(fe.mass(), b);
            let stiffness = SymBand::from_sparse(fe.stiffness(), b);
            let damping = (a0 != 0.0 || a1 != 0.0).then(|| SymBand::lin_comb(a0, &mass, a1, &stiffness));
            fe.bands = Some(Bands { mass, stiffness, damping });
        }
        Ok(fe)
    }

    fn fit_rayleigh(&self, modes: [usize; 2], ratios: [f64; 2]) -> Result<(f64, f64)> {
        let p = &self.prefix;
        let n_needed = modes[0].max(modes[1]);
        if n_needed > self.n_free() {
            let k = if modes[0] > self.n_free() { 0 } else { 1 };
            return Err(CoreError::config(format!("{p}.damping.modes[{k}]"), modes[k], format!("the model has only {} modes (free DOFs)", self.n_free())));
        }
        let w2 = eigen::lowest_eigenvalues(self, n_needed)?;
        let (wi, wj) = (w2[modes[0] - 1].sqrt(), w2[modes[1] - 1].sqrt());
        let (zi, zj) = (ratios[0], ratios[1]);
        let den = wj * wj - wi * wi;
        if den.abs() <= 1e-10 * wi.max(wj).powi(2) {
            return Err(CoreError::config(
                format!("{p}.damping.modes"),
                format!("{modes:?}"),
                "the two modes have the same frequency: choose modes with distinct frequencies",
            ));
        }
        let a0 = 2.0 * wi * wj * (zi * wj - zj * wi) / den;
        let a1 = 2.0 * (zj * wj - zi * wi) / den;
        if a0 < 0.0 || a1 < 0.0 {
            return Err(CoreError::config(
                format!("{p}.damping.ratios"),
                format!("{ratios:?}"),
                format!("the fitted Rayleigh coefficients (a0 = {a0:.4e} 1/s, a1 = {a1:.4e} s) must be >= 0; negative values damp some modes negatively"),
            ));
        }
        Ok((a0, a1))
    }

    /// Numeric Cholesky of `alpha M + beta K`.
    fn factor_values(&self, alpha: f64, beta: f64) -> Result<SparseLlt> {
        let small = self.n_free() < LONG_FACTOR_DOFS;
        if small {
            let vals: Vec<f64> = self.mass.val().iter().zip(self.stiffness.val()).map(|(m, k)| alpha * m + beta * k).collect();
            let a = SparseColMatRef::new(self.stiffness.symbolic(), &vals);
            return SparseLlt::new(self.symbolic.clone(), a).map_err(|_| self.not_positive_definite(alpha, beta));
        }
        // A fine mesh: faer's numeric factorisation takes seconds, run so that Ctrl-C is seen.
        let mut a = self.stiffness.clone();
        for (v, m) in a.val_mut().iter_mut().zip(self.mass.val()) {
            *v = alpha * m + beta * *v;
        }
        let symbolic = self.symbolic.clone();
        crate::interrupt::interruptible(false, move || SparseLlt::new(symbolic, a.as_ref()))?.map_err(|_| self.not_positive_definite(alpha, beta))
    }

    /// The error for a factorisation of `alpha M + beta K` that failed (sparse or banded).
    /// On a mesh so fine that K's condition number, about `(L / h_min)^4`, is beyond double
    /// precision (`eps (L/h)^4 > 1`), that is the reason given: K is then positive definite
    /// in exact arithmetic but not in floating point.
    fn not_positive_definite(&self, alpha: f64, beta: f64) -> CoreError {
        let x = &self.node_x;
        let length = x.last().copied().unwrap_or(0.0) - x.first().copied().unwrap_or(0.0);
        let h_min = x.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let ratio = length / h_min;
        if ratio.is_finite() && f64::EPSILON * ratio.powi(4) > 1.0 {
            let h_limit = length * f64::EPSILON.powf(0.25);
            return CoreError::config(
                format!("{}.node_x", self.prefix),
                format!("{} elements, shortest {h_min:.3e} m", x.len() - 1),
                format!(
                    "too fine for double precision: the stiffness matrix's condition number, about (L/h)^4 = {:.1e}, exceeds 1/eps = {:.1e}, so its Cholesky factorisation fails in floating point; use elements longer than about L eps^(1/4) = {h_limit:.2e} m (the accuracy of a crossing does not improve beyond a few thousand elements)",
                    ratio.powi(4),
                    1.0 / f64::EPSILON
                ),
            );
        }
        CoreError::config(
            format!("{}.supports", self.prefix),
            format!("{} support(s)", self.n_supports_hint()),
            format!("the matrix {alpha:.3e} M + {beta:.3e} K is not positive definite: the beam is (numerically) a mechanism or the supports are too soft"),
        )
    }

    fn n_supports_hint(&self) -> usize {
        self.dofs.as_slice().iter().filter(|d| d.is_none()).count()
    }

    /// Field-path prefix given at construction (e.g. `bridge`).
    pub fn prefix(&self) -> &str {
        &self.prefix
    }
    /// Node coordinates [m].
    pub fn node_x(&self) -> &[f64] {
        &self.node_x
    }
    /// Number of free DOFs (the length of every state vector).
    pub fn n_free(&self) -> usize {
        self.dofs.n_free()
    }
    /// Full DOF (node-major: `w = 2i`, `theta = 2i+1`; with torsion `3i`, `3i+1`, `phi = 3i+2`)
    /// -> free DOF index.
    pub fn dof_map(&self) -> &DofMap {
        &self.dofs
    }
    /// The DOFs each node has (bending, and the twist when the beam has torsion).
    pub fn layout(&self) -> DofLayout {
        self.layout
    }
    /// Consistent mass matrix of the free DOFs (both triangles stored).
    pub fn mass(&self) -> SparseColMatRef<'_, usize, f64> {
        self.mass.as_ref()
    }
    /// Stiffness matrix of the free DOFs (both triangles stored, same pattern as [`Self::mass`]).
    pub fn stiffness(&self) -> SparseColMatRef<'_, usize, f64> {
        self.stiffness.as_ref()
    }
    /// The symbolic Cholesky analysis of the common pattern.
    pub fn symbolic(&self) -> &Arc<SymbolicCholesky<usize>> {
        &self.symbolic
    }
    /// Rayleigh coefficients `(a0 [1/s], a1 [s])` of `C = a0 M + a1 K` (zeros if undamped).
    pub fn rayleigh_coefficients(&self) -> (f64, f64) {
        (self.a0, self.a1)
    }
    /// The stiffness in factored form `K = A^T A` (element strain rows, springs), which eigen
    /// solvers use instead of the assembled K (see `strain_form.rs` for why).
    pub fn strain_form(&self) -> &StrainForm {
        &self.strain
    }
    /// Sparse Cholesky of `alpha M + beta K` (for eigen solvers and statics).
    pub fn factor_mk(&self, alpha: f64, beta: f64) -> Result<SparseLlt> {
        self.factor_values(alpha, beta)
    }

    fn compute_max_omega(&self) -> Result<f64> {
        if self.n_free() <= DENSE_OMEGA_MAX_DOF {
            let w2 = eigen::dense_generalized_eigenvalues(self.mass(), self.stiffness(), eigen::Accurate::High)?;
            Ok(w2.last().copied().unwrap_or(0.0).max(0.0).sqrt())
        } else {
            let lam = eigen::lanczos_max_eigenvalue(self)?;
            Ok(lam.max(0.0).sqrt() * (1.0 + OMEGA_SAFETY))
        }
    }
}

impl Structure for FeBeam {
    fn n_dof(&self) -> usize {
        self.n_free()
    }
    fn length(&self) -> f64 {
        *self.node_x.last().unwrap_or(&0.0)
    }
    fn max_nnz(&self) -> usize {
        2 * self.layout.per_node()
    }
    fn shape_at(&self, x: f64, y: f64, out: &mut ShapeVec) {
        if !self.layout.torsion && out.idx.len() >= 4 {
            // Bending only (every wheel, every step): the element's Hermite functions
            // written straight into `out`, the same values as `element_shape` without the
            // copy through a `LocalShape` (~100 instructions a wheel fewer).
            match self.element_at(x) {
                Some(e) => self.fill_bending_shape(e, x, out),
                None => out.len = 0,
            }
            return;
        }
        let s = self.local_shape_at(x, y);
        out.len = s.len;
        // Element by element: `copy_from_slice` of a run-time length is a `memcpy` call.
        for k in 0..s.len {
            (out.idx[k], out.n[k], out.dn[k], out.ddn[k]) = (s.idx[k], s.n[k], s.dn[k], s.ddn[k]);
        }
    }
    /// The nodes' span: `element_at` refuses every point outside it.
    fn contact_span(&self) -> (f64, f64) {
        (self.node_x[0], self.node_x[self.node_x.len() - 1])
    }
    fn flexural_rigidity_at(&self, x: f64) -> f64 {
        match self.element_at(x) {
            Some(e) => self.ei[e],
            None => 0.0,
        }
    }
    fn mul_mass(&self, q: &[f64], out: &mut [f64]) {
        match &self.bands {
            Some(b) => b.mass.mul(q, out),
            None => sparse_mul(self.mass(), q, out),
        }
    }
    fn mul_damping(&self, q: &[f64], out: &mut [f64]) {
        match &self.bands {
            Some(Bands { damping: Some(c), .. }) => c.mul(q, out),
            Some(Bands { damping: None, .. }) => out.fill(0.0),
            None => sparse_mul_combined(self.mass(), Some(self.stiffness()), self.a0, self.a1, q, out),
        }
    }
    /// On fine meshes (see [`strain_forces_needed`]) `K q` as `A^T (A q)` through the strain
    /// form, not with the assembled K: the elastic
    /// force of a smooth deflection is a cancellation of assembled entries of size `EI/h^3`
    /// (relative error ~ `eps (k h)^-4`), while the strain rows cancel only to
    /// `eps (k h)^-2` (`strain_form.rs`). Measured: a 100 kN force crossing a 5000-element
    /// beam was 7.3e-3 of the peak off Fryba's series with the assembled K.
    fn mul_stiffness(&self, q: &[f64], out: &mut [f64]) {
        if self.strain_forces {
            return self.strain.mul(q, out);
        }
        match &self.bands {
            Some(b) => b.stiffness.mul(q, out),
            None => sparse_mul(self.stiffness(), q, out),
        }
    }
    /// `C v + K y`, with `K y` through the strain form (see [`FeBeam::mul_stiffness`]); the
    /// damping term keeps the assembled matrices (it is small against `K y` on the low modes
    /// that carry the response).
    fn mul_damping_stiffness(&self, v: &[f64], y: &[f64], out: &mut [f64], scratch: &mut [f64]) {
        if !self.strain_forces {
            // Coarse mesh: the assembled matrices are exact enough; one fused pass.
            return match &self.bands {
                Some(Bands { stiffness, damping: Some(c), .. }) => SymBand::mul2(c, v, stiffness, y, out),
                Some(Bands { stiffness, damping: None, .. }) => stiffness.mul(y, out),
                None => sparse_mul_damping_stiffness(self.mass(), self.stiffness(), self.a0, self.a1, v, y, out),
            };
        }
        match &self.bands {
            Some(Bands { damping: Some(c), .. }) => c.mul(v, out),
            Some(Bands { damping: None, .. }) => out.fill(0.0),
            None => sparse_mul_combined(self.mass(), Some(self.stiffness()), self.a0, self.a1, v, out),
        }
        self.strain.mul(y, scratch);
        for (o, s) in out.iter_mut().zip(scratch.iter()) {
            *o += s;
        }
    }
    fn factor(&self, c_m: f64, c_c: f64, c_k: f64) -> Result<Box<dyn FactoredMatrix>> {
        for (name, c) in [("c_m", c_m), ("c_c", c_c), ("c_k", c_k)] {
            if !c.is_finite() {
                return Err(CoreError::config(format!("{}.factor.{name}", self.prefix), c, "must be finite"));
            }
        }
        let (alpha, beta) = (c_m + c_c * self.a0, c_k + c_c * self.a1);
        // Stiffness alone (statics, influence lines): from the strain form, not the assembled
        // K, whose rounding ruins the smooth (low-mode) part of the solution on fine meshes.
        if alpha == 0.0 && beta > 0.0 {
            if let Some(f) = self.strain.factor() {
                return Ok(Box::new(ScaledStiffness { factor: f, inv_scale: 1.0 / beta }));
            }
        }
        match &self.bands {
            Some(b) => {
                let a = SymBand::lin_comb(alpha, &b.mass, beta, &b.stiffness);
                let f = BandedLdlt::new(&a).map_err(|_| self.not_positive_definite(alpha, beta))?;
                Ok(Box::new(f))
            }
            None => Ok(Box::new(self.factor_values(alpha, beta)?)),
        }
    }
    fn max_circular_frequency(&self) -> Result<f64> {
        if let Some(w) = self.omega_max.get() {
            return Ok(*w);
        }
        let w = self.compute_max_omega()?;
        Ok(*self.omega_max.get_or_init(|| w))
    }
}

/// `n_el / (x_last - x_0)` if the nodes are equally spaced to 1e-12 of the mean spacing,
/// else 0 (see [`FeBeam::element_at`]).
fn uniform_inverse_spacing(node_x: &[f64]) -> f64 {
    let n_el = node_x.len().saturating_sub(1);
    if n_el == 0 {
        return 0.0;
    }
    let h = (node_x[n_el] - node_x[0]) / n_el as f64;
    let uniform = node_x.windows(2).all(|w| ((w[1] - w[0]) - h).abs() <= 1e-12 * h);
    if uniform && h > 0.0 {
        1.0 / h
    } else {
        0.0
    }
}

/// Whether the assembled K's rounding matters for the elastic forces of a mesh: the relative
/// error of `K y` for a smooth `y` grows like `eps (l / h)^4` (`l` the longest element run
/// between supports, approximated by the deck length, `h` the shortest element), the strain
/// form's like `eps (l / h)^2`. Above 1e-10 (about 27 elements over the deck) the time step
/// uses the strain form (its product costs about twice the fused band product); below, the
/// assembled matrices are exact to far better than any time-step error and cheaper.
fn strain_forces_needed(node_x: &[f64]) -> bool {
    let (Some(first), Some(last)) = (node_x.first(), node_x.last()) else { return false };
    let h_min = node_x.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    h_min > 0.0 && f64::EPSILON * ((last - first) / h_min).powi(4) > 1e-10
}

// The beam at a point: element search, shapes, readouts, point loads.
#[path = "fe_points.rs"]
mod points;

#[cfg(test)]
mod tests {
    use super::*;

    /// The uniform-spacing guess with its correction finds the same element as a search over
    /// the nodes (last node <= x, the right element at an interior node), at nodes, next to
    /// them and in between, on a uniform deck and on a three-span deck whose nodes are not
    /// equally spaced (the search path).
    #[test]
    fn element_lookup_matches_the_node_search() {
        for spans in [vec![100.0], vec![30.0, 40.0, 30.0], vec![12.5, 12.5]] {
            let fe = FeBeam::new(&BeamSpec::uniform_spans(&spans, 7, 1e9, 1e3), "bridge").expect("beam");
            let nx = fe.node_x().to_vec();
            let n_el = nx.len() - 1;
            let search = |x: f64| nx.partition_point(|&xn| xn <= x).saturating_sub(1).min(n_el - 1);
            let mut xs: Vec<f64> = nx.iter().flat_map(|&x| [x, x - 1e-12, x + 1e-12, x - 1e-9, x + 1e-9]).collect();
            xs.extend((0..=1000).map(|k| nx[n_el] * k as f64 / 1000.0));
            for x in xs.into_iter().filter(|&x| (0.0..=nx[n_el]).contains(&x)) {
                assert_eq!(fe.element_at(x), Some(search(x)), "x = {x:e} on spans {spans:?}");
            }
            assert_eq!(fe.element_at(-1e-12), None);
            assert_eq!(fe.element_at(nx[n_el] + 1e-9), None);
            assert_eq!(fe.element_at(f64::NAN), None);
        }
    }
}
