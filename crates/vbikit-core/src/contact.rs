//! The contact seam: what carries the wheels (an FE or modal bridge, a Green's-function track,
//! a bridge on a track) and what rides on it (each vehicle), both seen only through the
//! contact points. The coupled step (`coupling::step`) assembles the two sides over the
//! contacts and solves one small system; it knows nothing else of either side.
//!
//! At a step to `t_{n+1}`, for the current contact points, a carrier gives the response it
//! would have at `t_{n+1}` with no contact forces ("free") and how the response changes with
//! the contact forces `R` (compression positive, pushing the carrier down):
//!
//! ```text
//! u_c = u_free + H_u R,   u_c' = u_free' + H_v R,   u_c'' = u_free'' + H_a R
//! ```
//!
//! (`u_c`: carrier displacement under each contact, upward positive [m]; `'`: total time
//! derivative following the moving contact). A vehicle's side gives the same for the tyre
//! bases (`z = z_free + G_z R`, `z' = z_free' + G_v R`, `R` pushing the vehicle up). With the
//! contact law of each wheel
//!
//! ```text
//! R_j = W_j + k_j (r_j + u_j - z_j) + c_j (r_j' + u_j' - z_j') + m_j (r_j'' + u_j'')
//! ```
//!
//! (`W_j` static load, `k_j`, `c_j` tyre stiffness and damping, `m_j` mass rigidly following the
//! contact, `r_j` the profile under the wheel) the step's unknown forces solve
//!
//! ```text
//! (I - Hc + Gc) R = W + k r + c r' + m r'' + fc - vc
//! Hc = k H_u + c H_v + m H_a      fc = k u_free + c u_free' + m u_free''
//! Gc = k G_z + c G_v              vc = k z_free + c z_free'
//! ```
//!
//! Decisions:
//! - The sides return the tyre-**weighted** combinations (`Hc`, `fc`, `Gc`, `vc`) rather than
//!   three compliances each: the step needs only those, and a Newmark FE carrier computes them
//!   in one pass per contact (`h_j . A^-1 N_i`, see `structure/newmark_carrier.rs`), a third of
//!   the work of three separate matrices. The weights are given with the contact points.
//! - A contact that is not on the carrier (a wheel on the approach road) has zero rows and
//!   columns in `Hc` and zero `fc`; the carrier says which contacts it carries.
//! - Each vehicle is its own block: its `Gc` couples only its own wheels, so the system
//!   splits into one block per vehicle off the carrier and one block over the vehicles with a
//!   wheel on it; fifty vehicles cost fifty small solves, not one dense one.

/// One contact point at `t_{n+1}`, as the coupled step hands it to the carrier.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactPoint {
    /// Longitudinal position [m] (global: the deck runs from 0 to its length).
    pub x: f64,
    /// Lateral position [m], positive to the left of the +x direction (0: the centre line).
    pub y: f64,
    /// dx/dt [m/s] and d^2x/dt^2 [m/s^2] of the point.
    pub dx: f64,
    pub ddx: f64,
    /// Weights of the carrier's response in the contact force: dR/du [N/m] (tyre stiffness),
    /// dR/du' [N s/m] (tyre damping), dR/du'' [kg] (mass rigidly following the contact).
    pub stiffness: f64,
    pub damping: f64,
    pub mass: f64,
}

/// What carries the wheels, in contact space (see the module doc).
///
/// Protocol of one step: [`Carrier::predict`] with the contact points at `t_{n+1}`, then the
/// step reads [`Carrier::weighted_free`] and [`Carrier::weighted_compliance`], solves the
/// contact forces and calls [`Carrier::advance`] with them. Implementations must not allocate
/// inside `predict` or `advance`.
pub trait Carrier: Send {
    /// Prepare the step to `t_{n+1}` for `points` (one per contact, in a fixed order for the
    /// whole run).
    fn predict(&mut self, points: &[ContactPoint]);
    /// Whether contact `j` is on the carrier this step (its rows of `Hc` and `fc` may be
    /// non-zero).
    fn carries(&self, j: usize) -> bool;
    /// `fc_j = k_j u_free_j + c_j u_free_j' + m_j u_free_j''`, one per contact [N] (zero for
    /// contacts not carried).
    fn weighted_free(&self) -> &[f64];
    /// `Hc`, row-major `n_c x n_c` [-]: entry `(j, i)` is `k_j dU_j/dR_i + c_j dU_j'/dR_i +
    /// m_j dU_j''/dR_i`. Only entries with both contacts carried are read (the others are
    /// zero by definition and need not be written).
    fn weighted_compliance(&self) -> &[f64];
    /// Take the solved contact forces [N] and advance the carrier's state to `t_{n+1}`.
    fn advance(&mut self, forces: &[f64]);
    /// Displacement [m] and its x-slope [-] under contact `j` at the current time (after
    /// `advance`; zero for contacts not carried).
    fn response_under(&self, j: usize) -> (f64, f64);
    /// `false` when the carrier's state diverged (non-finite, or accelerations beyond 1e12).
    fn is_finite(&self) -> bool;
    /// The x-range `[lo, hi]` [m] outside which no contact point is carried (the coupled
    /// step lets a parked vehicle that cannot reach it for a while sleep, `coupling/step.rs`).
    /// Default: anywhere.
    fn carried_span(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
}

/// What rides on the carrier, one vehicle at a time, in contact space (see the module doc).
///
/// The block's wheels are a contiguous range of the run's contacts. Protocol of one step:
/// [`VehicleSide::predict`], then [`VehicleSide::weighted_free`] (and the constant
/// [`VehicleSide::weighted_compliance`]), then [`VehicleSide::advance`] with the block's forces.
pub trait VehicleSide: Send {
    /// Number of wheels (contacts) of this vehicle.
    fn n_wheels(&self) -> usize;
    /// Prepare the step to `t_{n+1}`.
    fn predict(&mut self);
    /// `vc_j = k_j z_free_j + c_j z_free_j'` per wheel [N]: the response with no contact
    /// forces (the DOFs are measured from static equilibrium, so `R = W` is what holds the
    /// vehicle there).
    fn weighted_free(&self) -> &[f64];
    /// `Gc`, row-major `n_w x n_w`: entry `(j, i)` is `k_j dz_j/dR_i + c_j dz_j'/dR_i`.
    /// Constant over a run for a time-invariant vehicle.
    fn weighted_compliance(&self) -> &[f64];
    /// Take the block's solved contact forces [N] and advance to `t_{n+1}`.
    fn advance(&mut self, forces: &[f64]);
    /// `false` when the vehicle's state diverged (non-finite, or accelerations beyond 1e12).
    fn is_finite(&self) -> bool;
}
