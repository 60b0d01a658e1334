//! Linear analysis of lumped (second-order) systems: state space, modes, transfer functions,
//! exact discrete-time stepping, and the ride-comfort study (after the energy-harvesting suspension paper) built on them.
//!
//! The common model is [`SecondOrder`]: `M q'' + C q' + K q = B0 u + B1 u'` with `u` the inputs
//! (forces/torques [N, N m] and base displacements [m, rad]). Base motion through a spring
//! `k` gives `k` in `B0`; through a damper `c` it gives `c` in `B1` (the input's derivative).

pub mod discrete;
pub mod iso2631;
pub mod modes;
pub mod ride;
pub mod ride_road;
pub mod state_space;
pub mod transfer;

pub use discrete::{expm, Discrete, Hold};
pub use modes::{complex_modes, damped_modes, undamped_modes, ComplexMode, DampedMode, Modes};
pub use state_space::{OutputRow, SecondOrder, StateSpace};
pub use transfer::{characteristic_polynomial, faddeev_leverrier, frequency_response, siso_polynomials, siso_zeros};
