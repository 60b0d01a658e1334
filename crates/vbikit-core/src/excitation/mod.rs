//! Excitations: road and rail profiles r(x) under each wheel path.
//!
//! A profile is a function of the global longitudinal coordinate x [m] returning the
//! elevation r [m] (upward positive) and its first two x-derivatives; the solver turns them
//! into the time derivatives a wheel sees (r' v, r'' v^2 + r' a).
//!
//! Random profiles (ISO 8608, rail, deck roughness, filtered white noise) are synthesised once when
//! the profile is built (`roads`, `random`; PSD conventions in `psd`) and evaluated as
//! sampled or analytic profiles; wheel irregularities and contact-patch smoothing are
//! per-wheel profiles (`wheel`).

pub mod ensemble_sample;
pub mod profile;
pub mod psd;
pub mod random;
pub mod roads;
pub mod samples;
pub mod spline;
pub mod wheel;

pub use ensemble_sample::with_sample;
pub use profile::{Profile, ProfileSpec};
