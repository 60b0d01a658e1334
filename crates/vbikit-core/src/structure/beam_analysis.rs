//! Beam analyses returned at the nodes, for users who want a bridge's modes or static
//! deflection without a vehicle: plain data in, plain arrays out.

use super::fe::FeBeam;
use super::modal::ModalBeam;
use super::{BeamSpec, ShapeVec, Structure};
use crate::error::{CoreError, Result};

/// Natural circular frequencies [rad/s] and mass-normalised mode shapes sampled at the nodes
/// (`nodal_shapes` row-major `n_nodes x n_modes`, the w component).
#[derive(Debug, Clone)]
pub struct BeamModes {
    pub circular_frequencies: Vec<f64>,
    pub node_x: Vec<f64>,
    pub nodal_shapes: Vec<f64>,
}

/// Nodal deflection w [m] and rotation [rad] of a static solution.
#[derive(Debug, Clone)]
pub struct StaticNodal {
    pub node_x: Vec<f64>,
    pub displacement: Vec<f64>,
    pub rotation: Vec<f64>,
}

/// The first `n_modes` modes of the beam.
pub fn modes(spec: &BeamSpec, n_modes: usize, prefix: &str) -> Result<BeamModes> {
    if n_modes == 0 {
        return Err(CoreError::config("n_modes", 0, "must be >= 1"));
    }
    let fe = FeBeam::new(spec, prefix)?;
    let modal = ModalBeam::new(&fe, n_modes, "n_modes")?;
    let omega = modal.circular_frequencies().to_vec();
    let mut sh = ShapeVec::with_capacity(modal.max_nnz());
    let mut nodal = vec![0.0; spec.node_x.len() * n_modes];
    for (i, &x) in spec.node_x.iter().enumerate() {
        modal.shape_at(x, 0.0, &mut sh);
        for q in 0..sh.len {
            nodal[i * n_modes + sh.idx[q]] = sh.n[q];
        }
    }
    Ok(BeamModes { circular_frequencies: omega, node_x: spec.node_x.clone(), nodal_shapes: nodal })
}

/// Static response to point forces `(x [m], force [N], upward positive)`.
pub fn static_nodal(spec: &BeamSpec, loads: &[(f64, f64)], prefix: &str) -> Result<StaticNodal> {
    let fe = FeBeam::new(spec, prefix)?;
    for (i, &(x, f)) in loads.iter().enumerate() {
        if !(x.is_finite() && x >= 0.0 && x <= fe.length()) {
            return Err(CoreError::config(format!("loads[{i}].x"), x, format!("must lie on the beam, 0 <= x <= {}", fe.length())));
        }
        if !f.is_finite() {
            return Err(CoreError::config(format!("loads[{i}].force"), f, "must be finite"));
        }
    }
    let q = super::statics::static_response(&fe, loads)?;
    let mut sh = ShapeVec::with_capacity(fe.max_nnz());
    let (mut w, mut th) = (Vec::new(), Vec::new());
    for &x in &spec.node_x {
        fe.shape_at(x, 0.0, &mut sh);
        w.push(sh.dot(&q));
        th.push(sh.dot_d1(&q));
    }
    Ok(StaticNodal { node_x: spec.node_x.clone(), displacement: w, rotation: th })
}
