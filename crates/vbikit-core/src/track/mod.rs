//! Tracks and the ground known by their Green's functions: providers of the response to a
//! unit point force (`greens`); the convolution recurrence that makes a Green's-function
//! track a carrier of the contact seam and the free-field receivers are built on them.
//!
//! Sign convention: the providers return the **downward** displacement per unit **downward**
//! force (a compliance, positive in the static limit); the carrier turns it into the crate's
//! upward-positive displacement once, where it meets the contact seam.

pub mod carrier;
pub mod convolution;
pub mod discrete_track;
pub mod greens;
pub mod greens_spec;
pub mod half_space;
pub mod half_space_radial;
pub mod kelvin_rail;
pub mod kernel;
pub mod layer_matrices;
pub mod layered_soil;
pub mod layered_soil_spec;
pub mod periodic;
mod pole_recurrence;
mod quartic_roots;
pub mod receivers;
pub mod receivers_horizontal;
pub mod reference;
pub mod sampled;
pub mod spec;
