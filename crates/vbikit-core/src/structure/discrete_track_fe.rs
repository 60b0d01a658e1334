//! The finite model of a discretely supported track ([`DiscreteTrackFe`]): the rail as the
//! crate's Euler-Bernoulli beam elements on rail pads (spring + dashpot), sleeper masses and
//! ballast (spring + dashpot to a rigid base) at a constant spacing. One home for the track's
//! matrices: the Green's-function provider (`track::discrete_track`) integrates them for its
//! step responses, and as a [`Structure`] the same model is carried by
//! [`super::NewmarkCarrier`] in the coupled Newmark step (the direct FE run that the
//! recurrence is checked against, `tests/two_method_track.rs`).
//!
//! Decisions:
//! - Geometry: `n_sleepers` sleepers at `x = m d`, `m = 0 .. n_sleepers` (the model's own
//!   coordinate, from 0 to `(n_sleepers - 1) d`); the rail ends are free at the outer
//!   sleepers.
//! - Elements: `elements_per_bay` cubic Hermite elements a bay, consistent mass. DOFs node by
//!   node, `(w, theta)` of a rail node and then, on a sleeper node, the sleeper's vertical
//!   displacement `z`: M, C and K are band matrices (half-bandwidth 4), assembled from
//!   triplets (never a dense `n x n` array: a direct run's track has thousands of DOFs).
//! - Damping is the pads' and the ballast's dashpots only (no Rayleigh term on the rail).
//! - As a [`Structure`]: wheels are on the rail for `0 <= x <= length`; `shape_at` is the
//!   rail element's Hermite interpolation of `w` (lateral position ignored: one rail line);
//!   `max_circular_frequency` is estimated by power iteration on `M^-1 K` (only a
//!   central-difference run needs it, and a rail mesh makes that run impractical anyway).

use std::sync::OnceLock;

use faer::sparse::{SparseColMat, Triplet};

use super::assembly::{element_mass, element_stiffness, hermite_shape};
use super::{ShapeVec, Structure};
use crate::error::{CoreError, Result};
use crate::linalg::banded::{half_bandwidth, BandedLdlt, SymBand};
use crate::linalg::FactoredMatrix;

/// Parameters of a discretely supported track (per rail line; see
/// `track::greens_spec::GreensSpec::DiscreteTrack` for the rules).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteTrackParams {
    /// Rail flexural rigidity EI [N m^2].
    pub bending_stiffness: f64,
    /// Rail mass per length [kg/m].
    pub mass_per_length: f64,
    /// Stiffness [N/m] and viscous damping [N s/m] of one rail pad.
    pub pad_stiffness: f64,
    pub pad_damping: f64,
    /// Sleeper spacing d [m].
    pub sleeper_spacing: f64,
    /// Mass of one sleeper (the share carried by this rail) [kg].
    pub sleeper_mass: f64,
    /// Stiffness [N/m] and viscous damping [N s/m] of the ballast under one sleeper.
    pub ballast_stiffness: f64,
    pub ballast_damping: f64,
    /// Number of sleepers of the finite model.
    pub n_sleepers: usize,
    /// Beam elements per sleeper bay.
    pub elements_per_bay: usize,
    /// Load positions per bay of the Green's-function family (the provider's; unused here).
    pub positions_per_bay: usize,
}

/// An element index and its Hermite shape functions `N`, `N'`, `N''` at a point.
pub type ElementShape = (usize, [f64; 4], [f64; 4], [f64; 4]);

/// The assembled finite track (see the module doc).
#[derive(Debug, Clone)]
pub struct DiscreteTrackFe {
    pub params: DiscreteTrackParams,
    /// Element length [m].
    pub h: f64,
    pub n_nodes: usize,
    /// DOF index of each rail node's `w`, `theta`, and of each sleeper's `z`.
    pub idx_w: Vec<usize>,
    pub idx_th: Vec<usize>,
    pub idx_z: Vec<usize>,
    pub m: SymBand,
    pub c: SymBand,
    pub k: SymBand,
    omega_max: OnceLock<f64>,
}

fn band(trip: &[Triplet<usize, usize, f64>], n: usize, b: usize, field: &str) -> Result<SymBand> {
    let sp = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, trip).map_err(|_| CoreError::config(field, n, "internal: sparse pattern"))?;
    Ok(SymBand::from_sparse(sp.as_ref(), b))
}

impl DiscreteTrackFe {
    /// Assemble the model. `field` names the parameters in errors. Needs `n_sleepers >= 2`,
    /// `elements_per_bay >= 1` and positive masses, stiffnesses and spacing (the provider's
    /// spec validates the full rules).
    pub fn new(p: DiscreteTrackParams, field: &str) -> Result<Self> {
        if p.n_sleepers < 2 || p.elements_per_bay == 0 {
            return Err(CoreError::config(format!("{field}.n_sleepers"), p.n_sleepers, "needs at least 2 sleepers and 1 element a bay"));
        }
        if !(p.sleeper_spacing > 0.0 && p.sleeper_spacing.is_finite()) {
            return Err(CoreError::config(format!("{field}.sleeper_spacing"), p.sleeper_spacing, "must be finite and > 0"));
        }
        let ne = p.elements_per_bay;
        let h = p.sleeper_spacing / ne as f64;
        let n_el = (p.n_sleepers - 1) * ne;
        let n_nodes = n_el + 1;
        let (mut idx_w, mut idx_th, mut idx_z) = (Vec::with_capacity(n_nodes), Vec::with_capacity(n_nodes), Vec::with_capacity(p.n_sleepers));
        let mut n = 0;
        for i in 0..n_nodes {
            idx_w.push(n);
            idx_th.push(n + 1);
            n += 2;
            if i % ne == 0 {
                idx_z.push(n);
                n += 1;
            }
        }
        let (mut tm, mut tc, mut tk) = (Vec::new(), Vec::new(), Vec::new());
        let ke = element_stiffness(p.bending_stiffness, h);
        let me = element_mass(p.mass_per_length, h);
        for e in 0..n_el {
            let d = [idx_w[e], idx_th[e], idx_w[e + 1], idx_th[e + 1]];
            for a in 0..4 {
                for b in 0..4 {
                    tk.push(Triplet::new(d[a], d[b], ke[a][b]));
                    tm.push(Triplet::new(d[a], d[b], me[a][b]));
                }
            }
        }
        for (s, &z) in idx_z.iter().enumerate() {
            let w = idx_w[s * ne];
            for (t, val) in [(&mut tk, p.pad_stiffness), (&mut tc, p.pad_damping)] {
                t.push(Triplet::new(w, w, val));
                t.push(Triplet::new(z, z, val));
                t.push(Triplet::new(w, z, -val));
                t.push(Triplet::new(z, w, -val));
            }
            tk.push(Triplet::new(z, z, p.ballast_stiffness));
            tc.push(Triplet::new(z, z, p.ballast_damping));
            tm.push(Triplet::new(z, z, p.sleeper_mass));
        }
        // One bandwidth for all three (C's pattern lies inside K's).
        let pattern = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &tk).map_err(|_| CoreError::config(field, n, "internal: sparse pattern"))?;
        let b = half_bandwidth(pattern.as_ref());
        let (m, c, k) = (band(&tm, n, b, field)?, band(&tc, n, b, field)?, band(&tk, n, b, field)?);
        Ok(DiscreteTrackFe { params: p, h, n_nodes, idx_w, idx_th, idx_z, m, c, k, omega_max: OnceLock::new() })
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.m.dim()
    }

    /// Rail length [m] (first to last sleeper).
    pub fn rail_length(&self) -> f64 {
        self.h * (self.n_nodes - 1) as f64
    }

    /// Element under `x` [m] and the Hermite shape functions there (`None` off the rail).
    #[inline]
    pub fn element_shape(&self, x: f64) -> Option<ElementShape> {
        if !(0.0..=self.rail_length()).contains(&x) {
            return None;
        }
        let e = ((x / self.h).floor() as usize).min(self.n_nodes - 2);
        let (n, dn, ddn) = hermite_shape(self.h, x - e as f64 * self.h);
        Some((e, n, dn, ddn))
    }

    fn estimate_omega_max(&self) -> Result<f64> {
        let n = self.n_dof();
        let m_fact = BandedLdlt::new(&self.m)
            .map_err(|_| CoreError::config("track.mass_per_length", self.params.mass_per_length, "mass matrix not positive definite"))?;
        // Power iteration on M^-1 K from an alternating start (the highest modes alternate
        // node to node); the Rayleigh quotient converges from below.
        let mut x: Vec<f64> = (0..n).map(|i| if (i / 2) % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let (mut kx, mut mx) = (vec![0.0; n], vec![0.0; n]);
        let mut lambda = 0.0f64;
        for _ in 0..5000 {
            self.k.mul(&x, &mut kx);
            self.m.mul(&x, &mut mx);
            let (num, den): (f64, f64) = (x.iter().zip(&kx).map(|(a, b)| a * b).sum(), x.iter().zip(&mx).map(|(a, b)| a * b).sum());
            let l = num / den;
            let done = (l - lambda).abs() <= 1e-9 * l;
            lambda = l;
            if done {
                break;
            }
            m_fact.solve(&mut kx, 1);
            let s = kx.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            x.iter_mut().zip(&kx).for_each(|(xi, v)| *xi = v / s);
        }
        Ok(lambda.max(0.0).sqrt())
    }
}

impl Structure for DiscreteTrackFe {
    fn n_dof(&self) -> usize {
        self.m.dim()
    }
    fn length(&self) -> f64 {
        self.rail_length()
    }
    fn max_nnz(&self) -> usize {
        4
    }
    fn shape_at(&self, x: f64, _y: f64, out: &mut ShapeVec) {
        let Some((e, n, dn, ddn)) = self.element_shape(x) else {
            out.len = 0;
            return;
        };
        let idx = [self.idx_w[e], self.idx_th[e], self.idx_w[e + 1], self.idx_th[e + 1]];
        out.len = 4;
        for q in 0..4 {
            (out.idx[q], out.n[q], out.dn[q], out.ddn[q]) = (idx[q], n[q], dn[q], ddn[q]);
        }
    }
    /// `element_shape`'s range: the rail from 0 to its length.
    fn contact_span(&self) -> (f64, f64) {
        (0.0, self.rail_length())
    }
    fn flexural_rigidity_at(&self, _x: f64) -> f64 {
        self.params.bending_stiffness
    }
    fn mul_mass(&self, q: &[f64], out: &mut [f64]) {
        self.m.mul(q, out)
    }
    fn mul_damping(&self, q: &[f64], out: &mut [f64]) {
        self.c.mul(q, out)
    }
    fn mul_stiffness(&self, q: &[f64], out: &mut [f64]) {
        self.k.mul(q, out)
    }
    fn mul_damping_stiffness(&self, v: &[f64], y: &[f64], out: &mut [f64], _scratch: &mut [f64]) {
        SymBand::mul2(&self.c, v, &self.k, y, out)
    }
    fn factor(&self, c_m: f64, c_c: f64, c_k: f64) -> Result<Box<dyn FactoredMatrix>> {
        let a = SymBand::lin_comb(c_k, &self.k, c_c, &self.c);
        let a = SymBand::lin_comb(1.0, &a, c_m, &self.m);
        let f = BandedLdlt::new(&a).map_err(|_| CoreError::config("track", "effective matrix", "c_m M + c_c C + c_k K is not positive definite"))?;
        Ok(Box::new(f))
    }
    fn max_circular_frequency(&self) -> Result<f64> {
        if let Some(w) = self.omega_max.get() {
            return Ok(*w);
        }
        let w = self.estimate_omega_max()?;
        Ok(*self.omega_max.get_or_init(|| w))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn params(n_sleepers: usize, elements_per_bay: usize) -> DiscreteTrackParams {
        DiscreteTrackParams {
            bending_stiffness: 6.4e6,
            mass_per_length: 60.3,
            pad_stiffness: 1.2e8,
            pad_damping: 5e4,
            sleeper_spacing: 0.6,
            sleeper_mass: 150.0,
            ballast_stiffness: 5e7,
            ballast_damping: 8e4,
            n_sleepers,
            elements_per_bay,
            positions_per_bay: 1,
        }
    }

    /// The power-iteration estimate of the highest frequency against the dense generalized
    /// eigenproblem (Cholesky of M, symmetric eigenvalues), and the total static reaction:
    /// the ballast springs carry a unit load on the rail (K u = e: sum of k_b z = 1).
    #[test]
    fn highest_frequency_and_static_equilibrium() {
        let fe = DiscreteTrackFe::new(params(6, 3), "track").unwrap();
        let n = fe.n_dof();
        let dense = |a: &SymBand| DMatrix::from_fn(n, n, |i, j| a.get(i, j));
        let (m, k) = (dense(&fe.m), dense(&fe.k));
        let l = m.cholesky().unwrap().l();
        let li = l.clone().try_inverse().unwrap();
        let a = &li * k * li.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let w_dense = a.symmetric_eigenvalues().iter().cloned().fold(0.0, f64::max).sqrt();
        let w = fe.max_circular_frequency().unwrap();
        assert!((w - w_dense).abs() < 1e-4 * w_dense, "{w} vs dense {w_dense}");

        let kf = BandedLdlt::new(&fe.k).unwrap();
        let mut u = vec![0.0; n];
        u[fe.idx_w[7]] = 1.0;
        kf.solve(&mut u, 1);
        let reaction: f64 = fe.idx_z.iter().map(|&z| fe.params.ballast_stiffness * u[z]).sum();
        assert!((reaction - 1.0).abs() < 1e-12, "{reaction}");
    }
}
