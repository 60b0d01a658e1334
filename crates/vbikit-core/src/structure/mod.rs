//! Structures that vehicles cross: Euler–Bernoulli beam FE (several spans, supports at any
//! node, properties per element), its modal reduction, the [`Structure`] interface (M, C, K,
//! shape vectors, a factor) both implement, and [`NewmarkCarrier`], which makes any
//! `Structure` a carrier of the contact seam (`crate::contact`).
//!
//! Decisions:
//! - Two-node Hermitian elements, DOFs (w, theta) per node, node-major ordering (banded).
//!   Consistent mass. Restrained DOFs (pinned: w; fixed: w and theta) are eliminated, so every
//!   vector the solver sees holds the *free* DOFs only. Springs add to the diagonal.
//! - With torsion properties, a twist DOF per node (w, theta, phi), linear St Venant torsion
//!   elements, fork supports, and shapes at lateral positions: `torsion.rs`.
//! - Rayleigh damping `C = a0 M + a1 K` fitted to two (mode number, damping ratio) pairs of the
//!   FE model; the modal form uses the same ratios mode by mode (`zeta_i = a0/(2 w_i) + a1 w_i/2`),
//!   which is the exact projection of the FE Rayleigh damping.

pub mod assembly;
pub mod beam;
pub mod beam_analysis;
pub mod contact_columns;
pub mod deck_shape;
pub mod discrete_track_fe;
pub mod eigen;
pub mod fe;
pub mod modal;
pub mod newmark_carrier;
pub mod shape;
pub mod spectral_carrier;
pub mod statics;
pub mod strain_form;
pub mod structure_step;
pub mod torsion;

pub use beam::{BeamSpec, Damping, Support, SupportKind};
pub use fe::FeBeam;
pub use modal::{modal_analysis, ModalAnalysis, ModalBeam};
pub use newmark_carrier::NewmarkCarrier;
pub use shape::ShapeVec;
pub use spectral_carrier::{SpectralCarrier, SpectralModes, StructureStep};
pub use statics::static_response;

use crate::Result;

/// What the coupled solver needs of a structure, whatever its form (FE or modal).
///
/// All vectors are in the structure's own generalized coordinates (free FE DOFs, or modal
/// coordinates), length [`Structure::n_dof`].
pub trait Structure: Send + Sync {
    /// Number of generalized coordinates.
    fn n_dof(&self) -> usize;
    /// Deck length [m]: wheels at `0 <= x <= length` are on the structure.
    fn length(&self) -> f64;
    /// Largest number of non-zero entries a shape vector can have (4 for FE, n_modes for modal).
    fn max_nnz(&self) -> usize;
    /// Fill `out` with the shape vector of the vertical displacement at the deck point
    /// `(x, y)` and its first two x-derivatives: `w(x, y) = sum_k out.n[k] * q[out.idx[k]]`,
    /// `dw/dx` with `out.dn`, `d2w/dx2` with `out.ddn`. `y` [m] is the lateral position from
    /// the centre line, positive to the left of +x (a wheel path off the centre line twists a
    /// bridge with torsion; a beam in bending alone ignores it). Leaves `out` empty
    /// (`len == 0`) when `x` is off the deck. Must not allocate.
    fn shape_at(&self, x: f64, y: f64, out: &mut ShapeVec);
    /// The x-range `[first, last]` [m] outside which [`Structure::shape_at`] is empty, so a
    /// carrier skips a contact outside it with one range test instead of asking (a wheel
    /// waiting on the approach or gone). Default: no range known, every point is asked.
    fn contact_span(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
    /// Flexural rigidity EI [N m^2] at `x` (for bending moment `EI w''`). At a node shared by
    /// two elements, the element to the right (the left one at the deck end).
    fn flexural_rigidity_at(&self, x: f64) -> f64;
    /// `out = M q`.
    fn mul_mass(&self, q: &[f64], out: &mut [f64]);
    /// `out = C q`.
    fn mul_damping(&self, q: &[f64], out: &mut [f64]);
    /// `out = K q`.
    fn mul_stiffness(&self, q: &[f64], out: &mut [f64]);
    /// `out = C v + K y`: the Newmark right-hand side needs both every step, and one pass
    /// over the shared pattern reads each index once (and an undamped structure can skip C).
    /// `scratch` (length `n_dof`) is for this default implementation only; overrides ignore it.
    fn mul_damping_stiffness(&self, v: &[f64], y: &[f64], out: &mut [f64], scratch: &mut [f64]) {
        self.mul_damping(v, scratch);
        self.mul_stiffness(y, out);
        out.iter_mut().zip(scratch.iter()).for_each(|(o, c)| *o += c);
    }
    /// Factor `A = c_m M + c_c C + c_k K` once for many solves (the Newmark effective matrix,
    /// or K alone for statics). Errors if A is not positive definite.
    fn factor(&self, c_m: f64, c_c: f64, c_k: f64) -> Result<Box<dyn FactoredMatrix>>;
    /// Largest natural circular frequency [rad/s] (for the central-difference stability limit).
    fn max_circular_frequency(&self) -> Result<f64>;
}

pub use crate::linalg::FactoredMatrix;
