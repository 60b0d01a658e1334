//! Static response of a beam to point forces.
//!
//! Forces are placed through the Hermitian shape vector (consistent nodal loads), so for
//! forces at nodes the nodal displacements are exact Euler–Bernoulli values; for forces inside
//! an element the nodal displacements are still exact (the Hermitian interpolation of the
//! load is the work-equivalent one and the element is exact for homogeneous solutions), while
//! w between nodes is the cubic interpolant.

use super::fe::FeBeam;
use crate::error::{CoreError, Result};

/// Free-DOF displacement [m, rad] of `fe` under point forces `(x [m], F [N], upward positive)`.
/// A force off the deck or not finite is refused naming `loads[i]`.
pub fn static_response(fe: &FeBeam, loads: &[(f64, f64)]) -> Result<Vec<f64>> {
    let length = *fe.node_x().last().unwrap_or(&0.0);
    for (i, &(x, f)) in loads.iter().enumerate() {
        if !(x.is_finite() && (0.0..=length).contains(&x)) {
            return Err(CoreError::config(format!("loads[{i}].x"), x, format!("the load must be on the deck, 0 <= x <= {length}")));
        }
        if !f.is_finite() {
            return Err(CoreError::config(format!("loads[{i}].force"), f, "must be finite"));
        }
    }
    let mut u = vec![0.0; fe.n_free()];
    fe.add_point_forces(loads, &mut u);
    // Through the strain-form factor (see `FeBeam::factor`): exact on fine meshes too.
    use super::Structure;
    fe.factor(0.0, 0.0, 1.0)?.solve_in_place(&mut u, 1);
    Ok(u)
}
