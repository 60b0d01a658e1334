//! Lumped-parameter mechanical systems (the mechanical modelling lecture): bodies, springs, dampers, gears,
//! rack/pulley, applied forces and base motion, assembled into `M q'' + C q' + K q = B0 u + B1 u'`
//! ([`crate::linear::SecondOrder`]) and convertible to the generic [`crate::vehicle::Vehicle`].
//! [`drives`] holds the mechanical modelling lecture's one-, two- and three-mass motor-drive chains.

pub mod builder;
pub mod drives;

pub use builder::{Attachment, BodySpec, ElementSpec, LumpedSystem, OutputSpec, SystemSpec, WheelSpec};
