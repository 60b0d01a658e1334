//! (placeholder until the structure branch lands)
use super::{BeamSpec, FactoredMatrix, ShapeVec, Structure};
use crate::Result;
pub struct ModalBeam;
impl ModalBeam { pub fn new(_s: &super::fe::FeBeam, _n: usize, _p: &str) -> Result<ModalBeam> { todo!() } }
impl Structure for ModalBeam {
    fn n_dof(&self) -> usize { todo!() }
    fn length(&self) -> f64 { todo!() }
    fn max_nnz(&self) -> usize { todo!() }
    fn shape_at(&self, _x: f64, _out: &mut ShapeVec) { todo!() }
    fn flexural_rigidity_at(&self, _x: f64) -> f64 { todo!() }
    fn mul_mass(&self, _q: &[f64], _o: &mut [f64]) { todo!() }
    fn mul_damping(&self, _q: &[f64], _o: &mut [f64]) { todo!() }
    fn mul_stiffness(&self, _q: &[f64], _o: &mut [f64]) { todo!() }
    fn factor(&self, _a: f64, _b: f64, _c: f64) -> Result<Box<dyn FactoredMatrix>> { todo!() }
    fn max_circular_frequency(&self) -> Result<f64> { todo!() }
}
