//! Time integrators as their own objects, shared by every side of a coupled run and by LTI
//! systems: [`Newmark`] (the Newmark-beta family in the acceleration form of the VBI lecture's
//! `newmark_beta` listing; central difference is its gamma = 1/2, beta = 0 member). The exact
//! zero- and first-order-hold stepping of LTI state-space models is in
//! `linear::discrete`. The structure side (`structure::newmark_carrier`) and the vehicle
//! blocks (`vehicle::newmark_side`) use the same predictor and corrector.

pub mod newmark;

#[allow(deprecated)]
pub use newmark::NewmarkParams;
pub use newmark::{newmark_beta, LtiHistory, Newmark};
