//! Euler–Bernoulli beam elements and their sparse assembly.
//!
//! Element DOFs are `(w1, theta1, w2, theta2)`: vertical displacement [m] (up positive) and
//! rotation `theta = dw/dx` [rad] at the two end nodes. Global numbering is node-major
//! (node `i`: `w = 2i`, `theta = 2i + 1`) so the matrices are banded. A beam with torsion
//! has a twist `phi` per node too (`w = 3i`, `theta = 3i + 1`, `phi = 3i + 2`; the torsion
//! element is in `torsion.rs`). Restrained DOFs are
//! eliminated; the free DOFs keep their node-major order, so the band survives elimination.
//!
//! M and K are assembled onto one *common* sparsity pattern (the union of all element blocks
//! plus the diagonal). Any combination `c_m M + c_c C + c_k K` with Rayleigh C then has that
//! same pattern, so one symbolic Cholesky analysis serves every factorisation of a run, and
//! the combined values are a plain element-wise sum of the two value arrays.

use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};

use super::beam::{BeamSpec, SupportKind};
use super::torsion::{element_torsion_mass, element_torsion_stiffness, DofLayout};
use crate::error::{CoreError, Result};

/// Hermitian cubic shape functions of an element of length `l` [m] at local coordinate
/// `s` [m] (`0 <= s <= l`), for the DOFs `(w1, theta1, w2, theta2)`.
///
/// Returns `(N, dN/dx, d2N/dx2)`; `N` is dimensionless for the `w` DOFs and in [m] for the
/// rotation DOFs, so `w(s) = N . (w1, th1, w2, th2)`.
#[inline]
pub fn hermite_shape(l: f64, s: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    // One division: this runs for every wheel at every time step.
    hermite_shape_inv(l, 1.0 / l, s)
}

/// [`hermite_shape`] with `il = 1.0 / l` given (kept per element by the spectral step: the
/// same values, no division a wheel and step).
#[inline]
pub fn hermite_shape_inv(l: f64, il: f64, s: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let il2 = il * il;
    let xi = s * il;
    let xi2 = xi * xi;
    let xi3 = xi2 * xi;
    let n = [1.0 - 3.0 * xi2 + 2.0 * xi3, l * (xi - 2.0 * xi2 + xi3), 3.0 * xi2 - 2.0 * xi3, l * (xi3 - xi2)];
    let dn = [(6.0 * xi2 - 6.0 * xi) * il, 1.0 - 4.0 * xi + 3.0 * xi2, (6.0 * xi - 6.0 * xi2) * il, 3.0 * xi2 - 2.0 * xi];
    let ddn = [(12.0 * xi - 6.0) * il2, (6.0 * xi - 4.0) * il, (6.0 - 12.0 * xi) * il2, (6.0 * xi - 2.0) * il];
    (n, dn, ddn)
}

/// Element stiffness matrix [N/m, N, N m] of a beam element with flexural rigidity `ei`
/// [N m^2] and length `l` [m].
pub fn element_stiffness(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let c = ei / (l * l * l);
    let l2 = l * l;
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [6.0 * l * c, 4.0 * l2 * c, -6.0 * l * c, 2.0 * l2 * c],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [6.0 * l * c, 2.0 * l2 * c, -6.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Consistent element mass matrix [kg, kg m, kg m^2] for mass per length `rho_a` [kg/m].
pub fn element_mass(rho_a: f64, l: f64) -> [[f64; 4]; 4] {
    let c = rho_a * l / 420.0;
    let l2 = l * l;
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * l2 * c, 13.0 * l * c, -3.0 * l2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * l2 * c, -22.0 * l * c, 4.0 * l2 * c],
    ]
}

/// Full DOF index -> free DOF index (`None` for a restrained DOF).
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    full_to_free: Vec<Option<usize>>,
    n_free: usize,
    layout: DofLayout,
}

impl DofMap {
    /// Restrain `w` at pinned and fixed nodes, `theta` at fixed nodes, the twist (if any) at
    /// both (fork supports). Springs restrain nothing.
    pub fn from_spec(spec: &BeamSpec) -> Self {
        Self::with_layout(spec, DofLayout::of(spec))
    }
    /// [`Self::from_spec`] for the DOFs of `layout` (e.g. the torsion part alone).
    pub fn with_layout(spec: &BeamSpec, layout: DofLayout) -> Self {
        let n_full = layout.per_node() * spec.n_nodes();
        let mut restrained = vec![false; n_full];
        for sup in &spec.supports {
            let i = sup.node;
            match sup.kind {
                SupportKind::Pinned | SupportKind::Fixed => {
                    if layout.bending {
                        restrained[layout.w(i)] = true;
                        if sup.kind == SupportKind::Fixed {
                            restrained[layout.theta(i)] = true;
                        }
                    }
                    if layout.torsion {
                        restrained[layout.phi(i)] = true;
                    }
                }
                SupportKind::VerticalSpring { .. } | SupportKind::RotationalSpring { .. } => {}
            }
        }
        let mut n_free = 0;
        let full_to_free = restrained
            .iter()
            .map(|&r| {
                if r {
                    None
                } else {
                    n_free += 1;
                    Some(n_free - 1)
                }
            })
            .collect();
        DofMap { full_to_free, n_free, layout }
    }
    /// The DOFs each node has.
    pub fn layout(&self) -> DofLayout {
        self.layout
    }
    /// Number of free DOFs.
    pub fn n_free(&self) -> usize {
        self.n_free
    }
    /// Number of DOFs before elimination (`2 * nodes`, `3 * nodes` with torsion).
    pub fn n_full(&self) -> usize {
        self.full_to_free.len()
    }
    /// Free index of full DOF `full` (`None` if restrained).
    #[inline]
    pub fn free(&self, full: usize) -> Option<usize> {
        self.full_to_free[full]
    }
    /// The whole map, indexed by full DOF.
    pub fn as_slice(&self) -> &[Option<usize>] {
        &self.full_to_free
    }
}

/// Mass and stiffness of the free DOFs, stored with both triangles on one common pattern:
/// `mass.val()[p]` and `stiffness.val()[p]` are the entries at the same (row, col).
#[derive(Debug, Clone)]
pub struct Assembled {
    pub dofs: DofMap,
    /// Consistent mass matrix M [kg, kg m, kg m^2].
    pub mass: SparseColMat<usize, f64>,
    /// Stiffness matrix K (beam elements + springs) [N/m, N, N m/rad].
    pub stiffness: SparseColMat<usize, f64>,
}

/// Assemble M and K of the free DOFs. `spec` must have passed [`BeamSpec::validate`].
pub fn assemble(spec: &BeamSpec, prefix: &str) -> Result<Assembled> {
    assemble_layout(spec, prefix, DofLayout::of(spec))
}

/// [`assemble`] for the DOFs of `layout`.
pub fn assemble_layout(spec: &BeamSpec, prefix: &str, layout: DofLayout) -> Result<Assembled> {
    let dofs = DofMap::with_layout(spec, layout);
    let n = dofs.n_free();
    let n_el = spec.n_elements();
    let mut idx: Vec<Pair<usize, usize>> = Vec::with_capacity(16 * n_el + n);
    let mut mv: Vec<f64> = Vec::with_capacity(16 * n_el + n);
    let mut kv: Vec<f64> = Vec::with_capacity(16 * n_el + n);
    // The diagonal is always in the pattern, so a spring never changes it.
    for i in 0..n {
        idx.push(Pair::new(i, i));
        mv.push(0.0);
        kv.push(0.0);
    }
    for e in 0..n_el {
        // Ctrl-C during the set-up of a very large model (cheap: `poll` rarely reads the clock).
        if crate::interrupt::poll() {
            crate::interrupt::check()?;
        }
        let l = spec.node_x[e + 1] - spec.node_x[e];
        if layout.bending {
            let ke = element_stiffness(spec.flexural_rigidity[e], l);
            let me = element_mass(spec.mass_per_length[e], l);
            let full = [layout.w(e), layout.theta(e), layout.w(e + 1), layout.theta(e + 1)];
            for a in 0..4 {
                let Some(ra) = dofs.free(full[a]) else { continue };
                for b in 0..4 {
                    let Some(cb) = dofs.free(full[b]) else { continue };
                    idx.push(Pair::new(ra, cb));
                    mv.push(me[a][b]);
                    kv.push(ke[a][b]);
                }
            }
        }
        if let (true, Some(gj), Some(ib)) = (layout.torsion, &spec.torsional_stiffness, &spec.polar_mass_per_length) {
            let ke = element_torsion_stiffness(gj[e], l);
            let me = element_torsion_mass(ib[e], l);
            let full = [layout.phi(e), layout.phi(e + 1)];
            for a in 0..2 {
                let Some(ra) = dofs.free(full[a]) else { continue };
                for b in 0..2 {
                    let Some(cb) = dofs.free(full[b]) else { continue };
                    idx.push(Pair::new(ra, cb));
                    mv.push(me[a][b]);
                    kv.push(ke[a][b]);
                }
            }
        }
    }
    for sup in &spec.supports {
        let (full, k) = match sup.kind {
            SupportKind::VerticalSpring { stiffness } if layout.bending => (layout.w(sup.node), stiffness),
            SupportKind::RotationalSpring { stiffness } if layout.bending => (layout.theta(sup.node), stiffness),
            _ => continue,
        };
        // A spring on a DOF that another support already restrains carries no load.
        if let Some(i) = dofs.free(full) {
            idx.push(Pair::new(i, i));
            mv.push(0.0);
            kv.push(k);
        }
    }
    let internal = |what: &str| {
        CoreError::config(format!("{prefix}.node_x"), format!("{} nodes", spec.n_nodes()), format!("could not assemble the beam matrices ({what})"))
    };
    let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &idx).map_err(|_| internal("pattern"))?;
    let mass = SparseColMat::new_from_argsort(symbolic.clone(), &argsort, &mv).map_err(|_| internal("mass"))?;
    let stiffness = SparseColMat::new_from_argsort(symbolic, &argsort, &kv).map_err(|_| internal("stiffness"))?;
    Ok(Assembled { dofs, mass, stiffness })
}

/// `out = A q` for a sparse matrix stored with both triangles (CSC). Allocation-free.
pub fn sparse_mul(a: faer::sparse::SparseColMatRef<'_, usize, f64>, q: &[f64], out: &mut [f64]) {
    sparse_mul_combined(a, None, 1.0, 0.0, q, out)
}

/// `out = (alpha A + beta B) q` where `B` (if given) has exactly `A`'s pattern.
pub fn sparse_mul_combined(
    a: faer::sparse::SparseColMatRef<'_, usize, f64>,
    b: Option<faer::sparse::SparseColMatRef<'_, usize, f64>>,
    alpha: f64,
    beta: f64,
    q: &[f64],
    out: &mut [f64],
) {
    let n = a.ncols();
    assert!(q.len() == n && out.len() == a.nrows(), "sparse_mul: dimension mismatch");
    out.iter_mut().for_each(|o| *o = 0.0);
    let col_ptr = a.symbolic().col_ptr();
    let row_idx = a.symbolic().row_idx();
    let av = a.val();
    match b {
        None => {
            for j in 0..n {
                let qj = alpha * q[j];
                for p in col_ptr[j]..col_ptr[j + 1] {
                    out[row_idx[p]] += av[p] * qj;
                }
            }
        }
        Some(b) => {
            let bv = b.val();
            for j in 0..n {
                let qj = q[j];
                for p in col_ptr[j]..col_ptr[j + 1] {
                    out[row_idx[p]] += (alpha * av[p] + beta * bv[p]) * qj;
                }
            }
        }
    }
}

/// `out = (a0 M + a1 K) v + K y` in one pass over the common pattern of `M` and `K`
/// (both triangles stored): `M (a0 v) + K (a1 v + y)`. Allocation-free.
pub fn sparse_mul_damping_stiffness(
    m: faer::sparse::SparseColMatRef<'_, usize, f64>,
    k: faer::sparse::SparseColMatRef<'_, usize, f64>,
    a0: f64,
    a1: f64,
    v: &[f64],
    y: &[f64],
    out: &mut [f64],
) {
    let n = m.ncols();
    assert!(v.len() == n && y.len() == n && out.len() == m.nrows(), "sparse_mul_damping_stiffness: dimension mismatch");
    out.fill(0.0);
    let col_ptr = m.symbolic().col_ptr();
    let row_idx = m.symbolic().row_idx();
    let (mv, kv) = (m.val(), k.val());
    for j in 0..n {
        let (sm, sk) = (a0 * v[j], a1 * v[j] + y[j]);
        for p in col_ptr[j]..col_ptr[j + 1] {
            out[row_idx[p]] += mv[p] * sm + kv[p] * sk;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the element matrices are the integrals of the Hermitian shape functions,
    /// K = int EI N''^T N'' dx and M = int rhoA N^T N dx (Przemieniecki, Theory of Matrix
    /// Structural Analysis, ch. 5/11). Gauss-Legendre with 4 points integrates the degree-6
    /// integrands exactly, so this checks the shape functions and the matrices together.
    #[test]
    fn element_matrices_are_integrals_of_shape_functions() {
        let (ei, rho_a, l) = (2.3e9, 1234.0, 3.7);
        let g = [
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ];
        let mut ki = [[0.0; 4]; 4];
        let mut mi = [[0.0; 4]; 4];
        for (t, w) in g {
            let s = 0.5 * l * (t + 1.0);
            let (n, _, ddn) = hermite_shape(l, s);
            for a in 0..4 {
                for b in 0..4 {
                    ki[a][b] += 0.5 * l * w * ei * ddn[a] * ddn[b];
                    mi[a][b] += 0.5 * l * w * rho_a * n[a] * n[b];
                }
            }
        }
        let ke = element_stiffness(ei, l);
        let me = element_mass(rho_a, l);
        for a in 0..4 {
            for b in 0..4 {
                assert!((ki[a][b] - ke[a][b]).abs() <= 1e-12 * ke[0][0].abs() * l * l);
                assert!((mi[a][b] - me[a][b]).abs() <= 1e-12 * me[0][0].abs() * l * l);
            }
        }
    }

    /// Reference: derivatives of the shape functions by central finite differences, and the
    /// interpolation conditions N_i(node_j) = delta_ij (w), N_i'(node_j) = delta_ij (theta).
    #[test]
    fn shape_function_derivatives_and_nodal_values() {
        let l = 2.5;
        let (n0, dn0, _) = hermite_shape(l, 0.0);
        let (n1, dn1, _) = hermite_shape(l, l);
        let expect_n0 = [1.0, 0.0, 0.0, 0.0];
        let expect_n1 = [0.0, 0.0, 1.0, 0.0];
        let expect_d0 = [0.0, 1.0, 0.0, 0.0];
        let expect_d1 = [0.0, 0.0, 0.0, 1.0];
        for k in 0..4 {
            assert!((n0[k] - expect_n0[k]).abs() < 1e-15 && (n1[k] - expect_n1[k]).abs() < 1e-14);
            assert!((dn0[k] - expect_d0[k]).abs() < 1e-15 && (dn1[k] - expect_d1[k]).abs() < 1e-14);
        }
        let h = 1e-5;
        for s in [0.3, 1.1, 2.2] {
            let (np, dnp, _) = hermite_shape(l, s + h);
            let (nm, dnm, _) = hermite_shape(l, s - h);
            let (_, dn, ddn) = hermite_shape(l, s);
            for k in 0..4 {
                assert!(((np[k] - nm[k]) / (2.0 * h) - dn[k]).abs() < 1e-8);
                assert!(((dnp[k] - dnm[k]) / (2.0 * h) - ddn[k]).abs() < 1e-8);
            }
        }
    }
}
