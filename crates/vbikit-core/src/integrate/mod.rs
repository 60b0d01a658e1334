//! Time integrators: the Newmark-beta family (central difference is its gamma = 1/2,
//! beta = 0 member) in the acceleration form of the VBI lecture, for linear time-invariant systems.
//! The coupled vehicle–structure step (`coupling::step`) uses the same predictor/corrector.

pub mod newmark;

pub use newmark::{newmark_beta, LtiHistory, NewmarkParams};
