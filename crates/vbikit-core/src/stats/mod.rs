//! Statistics of responses: dynamic amplification.

pub mod daf;
