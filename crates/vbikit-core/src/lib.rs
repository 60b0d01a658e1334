//! vbikit-core: the numerics of vehicles crossing structures. Pure Rust, no Python.
//!
//! Conventions used everywhere in this crate (SI units throughout):
//! - Vertical displacements of the structure, of vehicle DOFs and of road profiles are
//!   **positive upward** [m]. A bridge sagging under traffic has negative displacement.
//! - Contact (wheel) forces are **positive in compression** [N]: a wheel pressing on the deck
//!   with force `P > 0` loads the structure with `-P` (downward). `P < 0` is loss of contact;
//!   it is reported, never clipped (the model stays linear).
//! - Bending moment is `EI w''`, so a sagging moment is positive [N m].
//! - Longitudinal coordinate `x` [m] is global: the deck runs from `x = 0` to `x = L`;
//!   road profiles are functions of the same `x`.
//! - Vehicle DOFs are measured from the static equilibrium of the vehicle standing on a rigid,
//!   flat road; gravity enters through the static wheel loads `W_j`.

pub mod checkpoint;
pub mod contact;
pub mod coupling;
pub mod ensemble;
pub mod error;
pub mod excitation;
pub mod integrate;
pub mod interrupt;
pub mod linalg;
pub mod linear;
pub mod lumped;
pub mod observe;
mod record;
mod run_fields;
pub mod semi_analytical;
pub mod setup_cache;
pub mod simulate;
pub mod simulation;
pub mod stats;
pub mod stream;
pub mod structure;
pub mod track;
mod track_reference_run;
mod track_run;
pub mod train;
pub mod validate;
pub mod vehicle;

pub use error::{CoreError, Result};
pub use simulate::{prepare, simulate, validate, PreparedModel};

/// Standard gravity [m/s^2].
pub const GRAVITY: f64 = 9.81;
