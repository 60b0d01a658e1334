//! The FE beam at a point: the element holding `x`, its shape functions (bending, and
//! bending with twist), readouts of a displacement vector at a point or at the nodes, and
//! point loads. Split from `fe.rs` (the beam's assembly, factors and `Structure`
//! implementation), whose module doc holds the decisions.

use super::*;

impl FeBeam {
    /// Element containing `x` (the right one at an interior node), or `None` off the deck.
    #[inline]
    pub(super) fn element_at(&self, x: f64) -> Option<usize> {
        let nx = &self.node_x;
        let n_el = nx.len() - 1;
        if !(x >= nx[0] && x <= nx[n_el]) {
            return None; // also rejects NaN
        }
        let mut e = if self.uniform_inv_h > 0.0 {
            // A guess off by at most one (round-off), corrected below to the same answer as
            // the search: the last node <= x, the right element at an interior node.
            (((x - nx[0]) * self.uniform_inv_h) as usize).min(n_el - 1)
        } else {
            nx.partition_point(|&xn| xn <= x).saturating_sub(1).min(n_el - 1)
        };
        while e + 1 < n_el && nx[e + 1] <= x {
            e += 1;
        }
        while e > 0 && nx[e] > x {
            e -= 1;
        }
        Some(e)
    }

    /// The bending shape at `x` (a beam without torsion, `out` holding at least 4 entries),
    /// the element searched from `*element` (the element of the previous call; updated):
    /// the same element and values as [`Structure::shape_at`], whose first guess comes from
    /// the node spacing instead. A wheel moves by less than an element a step, so the search
    /// is one comparison each way. `false` (and an empty `out`) off the deck.
    #[inline(always)]
    pub fn bending_shape_from(&self, x: f64, element: &mut usize, out: &mut ShapeVec) -> bool {
        debug_assert!(!self.layout.torsion && out.idx.len() >= 4);
        let nx = &self.node_x;
        let n_el = nx.len() - 1;
        if !(x >= nx[0] && x <= nx[n_el]) {
            out.len = 0;
            return false; // also rejects NaN
        }
        // The correction loops of `element_at` from another start: the same last node <= x.
        let mut e = (*element).min(n_el - 1);
        while e + 1 < n_el && nx[e + 1] <= x {
            e += 1;
        }
        while e > 0 && nx[e] > x {
            e -= 1;
        }
        *element = e;
        self.fill_bending_shape(e, x, out);
        true
    }

    /// Element `e`'s Hermite functions at `x` written straight into `out` (bending only),
    /// restrained DOFs dropped.
    #[inline(always)]
    pub(super) fn fill_bending_shape(&self, e: usize, x: f64, out: &mut ShapeVec) {
        let x0 = self.node_x[e];
        let l = self.node_x[e + 1] - x0;
        let (n, dn, ddn) = hermite_shape(l, (x - x0).clamp(0.0, l));
        let free = &self.dofs.as_slice()[2 * e..2 * e + 4];
        let (idx, on, odn, oddn) = (&mut out.idx[..4], &mut out.n[..4], &mut out.dn[..4], &mut out.ddn[..4]);
        let mut k = 0;
        for a in 0..4 {
            if let Some(i) = free[a] {
                (idx[k], on[k], odn[k], oddn[k]) = (i, n[a], dn[a], ddn[a]);
                k += 1;
            }
        }
        out.len = k;
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.node_x.len() - 1
    }

    /// The free DOFs of element `e` of a beam in bending, in the order of its shape vectors
    /// (restrained DOFs dropped), and their count.
    pub fn bending_element_dofs(&self, e: usize) -> ([usize; 4], usize) {
        let mut out = ([0; 4], 0);
        for i in self.dofs.as_slice()[2 * e..2 * e + 4].iter().flatten() {
            out.0[out.1] = *i;
            out.1 += 1;
        }
        out
    }

    /// The local indices (0..4 in `(w1, theta1, w2, theta2)`) of element `e`'s free bending
    /// DOFs, in the order of [`Self::bending_element_dofs`] (so shape entry `k` is Hermite
    /// function `local[k]`), and their count.
    pub fn bending_element_locals(&self, e: usize) -> ([usize; 4], usize) {
        let mut out = ([0; 4], 0);
        for (a, d) in self.dofs.as_slice()[2 * e..2 * e + 4].iter().enumerate() {
            if d.is_some() {
                out.0[out.1] = a;
                out.1 += 1;
            }
        }
        out
    }

    /// Shape functions of element `e` at global `x` and lateral `y`, restrained DOFs dropped:
    /// `w(x, y) = w(x) + y phi(x)` (`torsion.rs`).
    #[inline]
    pub(super) fn element_shape(&self, e: usize, x: f64, y: f64) -> LocalShape {
        let x0 = self.node_x[e];
        let l = self.node_x[e + 1] - x0;
        let s = (x - x0).clamp(0.0, l);
        let mut out = LocalShape::default();
        if !self.layout.torsion {
            let (n, dn, ddn) = hermite_shape(l, s);
            let free = &self.dofs.as_slice()[2 * e..2 * e + 4];
            for a in 0..4 {
                if let Some(i) = free[a] {
                    let k = out.len;
                    out.idx[k] = i;
                    out.n[k] = n[a];
                    out.dn[k] = dn[a];
                    out.ddn[k] = ddn[a];
                    out.len += 1;
                }
            }
            return out;
        }
        // Element DOFs in node-major order: (w1, theta1, phi1, w2, theta2, phi2), or
        // (phi1, phi2) for the torsion part alone.
        let (nt, dnt) = linear_shape(l, s);
        let mut vals = [(0.0, 0.0, 0.0); 6];
        let pn = self.layout.per_node();
        if self.layout.bending {
            let (n, dn, ddn) = hermite_shape(l, s);
            for (a, slot) in [0, 1, 3, 4].into_iter().enumerate() {
                vals[slot] = (n[a], dn[a], ddn[a]);
            }
            vals[2] = (y * nt[0], y * dnt[0], 0.0);
            vals[5] = (y * nt[1], y * dnt[1], 0.0);
        } else {
            vals[0] = (y * nt[0], y * dnt[0], 0.0);
            vals[1] = (y * nt[1], y * dnt[1], 0.0);
        }
        let free = &self.dofs.as_slice()[pn * e..pn * (e + 2)];
        for (a, &(n, dn, ddn)) in vals[..2 * pn].iter().enumerate() {
            if let Some(i) = free[a] {
                let k = out.len;
                (out.idx[k], out.n[k], out.dn[k], out.ddn[k]) = (i, n, dn, ddn);
                out.len += 1;
            }
        }
        out
    }

    /// FE shape vector at `x` on the centre line on the stack (`len == 0` off the deck).
    #[inline]
    pub fn local_shape(&self, x: f64) -> LocalShape {
        self.local_shape_at(x, 0.0)
    }

    /// FE shape vector at the deck point `(x, y)` on the stack (`len == 0` off the deck).
    #[inline]
    pub fn local_shape_at(&self, x: f64, y: f64) -> LocalShape {
        match self.element_at(x) {
            Some(e) => self.element_shape(e, x, y),
            None => LocalShape::default(),
        }
    }

    /// Twist phi(x) [rad] for free-DOF vector `q`; 0 off the deck or without torsion.
    pub fn twist_at(&self, q: &[f64], x: f64) -> f64 {
        let s = self.local_shape_at(x, 1.0);
        let c = self.local_shape_at(x, 0.0);
        (0..s.len).map(|k| (s.n[k] - c.n[k]) * q[s.idx[k]]).sum()
    }

    /// Twist [rad] at every node (0 at restrained ones and without torsion).
    pub fn nodal_twists(&self, q: &[f64]) -> Vec<f64> {
        let layout = self.layout;
        (0..self.node_x.len()).map(|i| if layout.torsion { self.dofs.free(layout.phi(i)).map_or(0.0, |k| q[k]) } else { 0.0 }).collect()
    }

    /// Torsional rigidity GJ [N m^2] at `x` (the element to the right at a node); 0 off the
    /// deck or without torsion.
    pub fn torsional_rigidity_at(&self, x: f64) -> f64 {
        match self.element_at(x) {
            Some(e) if self.layout.torsion => self.gj[e],
            _ => 0.0,
        }
    }

    /// Vertical displacement w(x) [m] for free-DOF vector `q`; 0 off the deck.
    pub fn deflection_at(&self, q: &[f64], x: f64) -> f64 {
        let s = self.local_shape(x);
        (0..s.len).map(|k| s.n[k] * q[s.idx[k]]).sum()
    }

    /// Bending moment `EI w''` [N m] (sagging positive) at `x`; at an interior node the mean of
    /// the two adjacent elements' values; 0 off the deck.
    pub fn moment_at(&self, q: &[f64], x: f64) -> f64 {
        let Some(e) = self.element_at(x) else { return 0.0 };
        let m_of = |e: usize| {
            let s = self.element_shape(e, x, 0.0);
            self.ei[e] * (0..s.len).map(|k| s.ddn[k] * q[s.idx[k]]).sum::<f64>()
        };
        if e > 0 && x == self.node_x[e] {
            0.5 * (m_of(e - 1) + m_of(e))
        } else {
            m_of(e)
        }
    }

    /// Vertical displacement [m] at every node (0 at restrained ones).
    pub fn nodal_displacements(&self, q: &[f64]) -> Vec<f64> {
        let layout = self.layout;
        (0..self.node_x.len()).map(|i| if layout.bending { self.dofs.free(layout.w(i)).map_or(0.0, |k| q[k]) } else { 0.0 }).collect()
    }

    /// Rotation [rad] at every node (0 at restrained ones).
    pub fn nodal_rotations(&self, q: &[f64]) -> Vec<f64> {
        let layout = self.layout;
        (0..self.node_x.len()).map(|i| if layout.bending { self.dofs.free(layout.theta(i)).map_or(0.0, |k| q[k]) } else { 0.0 }).collect()
    }

    /// Consistent nodal force vector of point forces `(x [m], F [N] upward)`, added to `out`.
    /// Forces off the deck contribute nothing.
    pub fn add_point_forces(&self, forces: &[(f64, f64)], out: &mut [f64]) {
        for &(x, f) in forces {
            let s = self.local_shape(x);
            for k in 0..s.len {
                out[s.idx[k]] += s.n[k] * f;
            }
        }
    }

    /// [`Self::add_point_forces`] for forces `(x [m], y [m], F [N] upward)` at lateral
    /// positions: with torsion each also applies the torque `F y` about +x (`torsion.rs`).
    pub fn add_point_forces_at(&self, forces: &[(f64, f64, f64)], out: &mut [f64]) {
        for &(x, y, f) in forces {
            let s = self.local_shape_at(x, y);
            for k in 0..s.len {
                out[s.idx[k]] += s.n[k] * f;
            }
        }
    }
}
