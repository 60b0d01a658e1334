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

use faer::sparse::{SparseColMat, SymbolicSparseColMat};

use super::beam::{BeamSpec, SupportKind};
use super::torsion::{element_torsion_mass, element_torsion_stiffness, DofLayout};
use crate::error::Result;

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
pub fn assemble(spec: &BeamSpec) -> Result<Assembled> {
    assemble_layout(spec, DofLayout::of(spec))
}

/// [`assemble`] for the DOFs of `layout`.
///
/// The pattern is built column by column from the mesh (a free DOF of node `a` couples with
/// the free DOFs of its own kind, bending or twist, at nodes `a - 1`, `a`, `a + 1`), then the
/// element blocks are added into it: O(entries), no sort, and polled for Ctrl-C throughout
/// (a triplet list of a 1e6-element beam took a second to sort in one unpolled library call).
/// Values at one position are summed in element order, then springs.
pub fn assemble_layout(spec: &BeamSpec, layout: DofLayout) -> Result<Assembled> {
    let dofs = DofMap::with_layout(spec, layout);
    let torsion_elements = layout.torsion && spec.torsional_stiffness.is_some() && spec.polar_mass_per_length.is_some();
    let pattern = pattern(spec, &dofs, torsion_elements)?;
    let nnz = pattern.row_idx().len();
    let mut mv = vec![0.0; nnz];
    let mut kv = vec![0.0; nnz];
    {
        let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
        let add = |r: usize, c: usize, m: f64, k: f64| {
            let column = col_ptr[c]..col_ptr[c + 1];
            let p = column.start + row_idx[column].iter().position(|&i| i == r).expect("entry outside the beam's pattern");
            mv[p] += m;
            kv[p] += k;
        };
        element_entries(spec, &dofs, torsion_elements, add)?;
    }
    let mass = SparseColMat::new(pattern.clone(), mv);
    let stiffness = SparseColMat::new(pattern, kv);
    Ok(Assembled { dofs, mass, stiffness })
}

/// Every entry of the element blocks, in element order, then the springs', as
/// `add(row, col, mass, stiffness)` on free DOFs (polled for Ctrl-C).
fn element_entries(spec: &BeamSpec, dofs: &DofMap, torsion_elements: bool, mut add: impl FnMut(usize, usize, f64, f64)) -> Result<()> {
    let layout = dofs.layout();
    for e in 0..spec.n_elements() {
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
                    add(ra, cb, me[a][b], ke[a][b]);
                }
            }
        }
        if let (true, Some(gj), Some(ib)) = (torsion_elements, &spec.torsional_stiffness, &spec.polar_mass_per_length) {
            let ke = element_torsion_stiffness(gj[e], l);
            let me = element_torsion_mass(ib[e], l);
            let full = [layout.phi(e), layout.phi(e + 1)];
            for a in 0..2 {
                let Some(ra) = dofs.free(full[a]) else { continue };
                for b in 0..2 {
                    let Some(cb) = dofs.free(full[b]) else { continue };
                    add(ra, cb, me[a][b], ke[a][b]);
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
            add(i, i, 0.0, k);
        }
    }
    Ok(())
}

/// The common pattern of M and K: every free DOF's diagonal and the element blocks, rows
/// sorted in each column. Free DOFs keep the node-major order of the full ones, so the
/// columns come out in order when the nodes are walked in order.
fn pattern(spec: &BeamSpec, dofs: &DofMap, torsion_elements: bool) -> Result<SymbolicSparseColMat<usize>> {
    let layout = dofs.layout();
    let n_nodes = spec.n_nodes();
    let bending = |b: usize| if layout.bending { [dofs.free(layout.w(b)), dofs.free(layout.theta(b))] } else { [None, None] };
    let twist = |b: usize| if layout.torsion { dofs.free(layout.phi(b)) } else { None };
    let n = dofs.n_free();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(3 * layout.per_node() * n);
    col_ptr.push(0);
    for a in 0..n_nodes {
        if crate::interrupt::poll() {
            crate::interrupt::check()?;
        }
        let neighbours = a.saturating_sub(1)..(a + 2).min(n_nodes);
        for _ in bending(a).into_iter().flatten() {
            row_idx.extend(neighbours.clone().flat_map(|b| bending(b).into_iter().flatten()));
            col_ptr.push(row_idx.len());
        }
        if twist(a).is_some() {
            if torsion_elements {
                row_idx.extend(neighbours.clone().filter_map(&twist));
            } else {
                row_idx.extend(twist(a));
            }
            col_ptr.push(row_idx.len());
        }
    }
    debug_assert_eq!(col_ptr.len(), n + 1);
    Ok(SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx))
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

    /// The same entries ([`element_entries`], the diagonal first) as a triplet list summed by
    /// faer (`try_new_from_indices`, which sorts each column stably by row: entries at one
    /// position add in list order).
    fn assembled_by_triplets(spec: &BeamSpec, layout: DofLayout) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
        use faer::sparse::Pair;
        let dofs = DofMap::with_layout(spec, layout);
        let n = dofs.n_free();
        let (mut idx, mut mv, mut kv) = (Vec::new(), Vec::new(), Vec::new());
        let mut push = |r: usize, c: usize, m: f64, k: f64| {
            idx.push(Pair::new(r, c));
            mv.push(m);
            kv.push(k);
        };
        for i in 0..n {
            push(i, i, 0.0, 0.0);
        }
        let torsion_elements = layout.torsion && spec.torsional_stiffness.is_some();
        element_entries(spec, &dofs, torsion_elements, &mut push).unwrap();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &idx).unwrap();
        (SparseColMat::new_from_argsort(symbolic.clone(), &argsort, &mv).unwrap(), SparseColMat::new_from_argsort(symbolic, &argsort, &kv).unwrap())
    }

    fn same_bits(a: &SparseColMat<usize, f64>, b: &SparseColMat<usize, f64>) -> bool {
        a.symbolic().col_ptr() == b.symbolic().col_ptr()
            && a.symbolic().row_idx() == b.symbolic().row_idx()
            && a.val().iter().zip(b.val()).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Reference: faer's triplet construction (a different method: the entries sorted and
    /// summed by the library) gives the same pattern and the same bits as the pattern built
    /// from the mesh and summed in place, on beams with every kind of support, non-uniform
    /// elements, two spans, torsion and the torsion part alone. (The element matrices are
    /// checked against their integrals above.)
    #[test]
    fn the_direct_assembly_equals_the_summed_triplet_list_bit_for_bit() {
        use super::super::beam::Support;
        let x: Vec<f64> = (0..=9).map(|i| (i as f64) * 1.3 + 0.01 * (i * i) as f64).collect();
        let n_el = x.len() - 1;
        let ei: Vec<f64> = (0..n_el).map(|e| 2.1e9 * (1.0 + 0.1 * e as f64)).collect();
        let rho: Vec<f64> = (0..n_el).map(|e| 900.0 + 37.0 * e as f64).collect();
        let sup = |node, kind| Support { node, kind };
        let supports = vec![
            sup(0, SupportKind::Fixed),
            sup(4, SupportKind::Pinned),
            sup(4, SupportKind::VerticalSpring { stiffness: 3e7 }),
            sup(6, SupportKind::VerticalSpring { stiffness: 2e7 }),
            sup(6, SupportKind::RotationalSpring { stiffness: 5e6 }),
            sup(9, SupportKind::Pinned),
        ];
        let mut spec = BeamSpec { node_x: x, flexural_rigidity: ei, mass_per_length: rho, supports, ..BeamSpec::uniform_spans(&[1.0], 1, 1.0, 1.0) };
        let two_spans = BeamSpec::uniform_spans(&[7.0, 9.0], 5, 3e9, 1200.0);
        let mut cases = vec![(spec.clone(), DofLayout::BENDING), (two_spans.clone(), DofLayout::BENDING)];
        spec.torsional_stiffness = Some((0..n_el).map(|e| 4e8 + 1e7 * e as f64).collect());
        spec.polar_mass_per_length = Some((0..n_el).map(|e| 150.0 + e as f64).collect());
        cases.push((spec.clone(), DofLayout::of(&spec)));
        cases.push((spec.clone(), DofLayout { bending: false, torsion: true }));
        for (spec, layout) in cases {
            spec.validate("beam").unwrap();
            let direct = assemble_layout(&spec, layout).unwrap();
            let (mass, stiffness) = assembled_by_triplets(&spec, layout);
            assert!(same_bits(&direct.mass, &mass), "{layout:?}");
            assert!(same_bits(&direct.stiffness, &stiffness), "{layout:?}");
        }
    }
}
