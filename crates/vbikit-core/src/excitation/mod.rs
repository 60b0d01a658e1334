//! Excitations: road and rail profiles r(x) under each wheel path.
//!
//! A profile is a function of the global longitudinal coordinate x [m] returning the
//! elevation r [m] (upward positive) and its first two x-derivatives; the solver turns them
//! into the time derivatives a wheel sees (r' v, r'' v^2 + r' a).

pub mod profile;
pub mod spline;

pub use profile::{Profile, ProfileSpec};
