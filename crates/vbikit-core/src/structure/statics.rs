//! (placeholder until the structure branch lands)
use super::fe::FeBeam;
use crate::Result;
pub fn static_response(_fe: &FeBeam, _loads: &[(f64, f64)]) -> Result<Vec<f64>> { todo!() }
