//! Built-in vehicle models, each a constructor of the generic [`Vehicle`].

use nalgebra::{DMatrix, DVector};

use super::{Vehicle, Wheel};
use crate::error::{require_positive, Result};

/// A constant force `load` [N] (downward, > 0) crossing at the vehicle reference point.
pub fn moving_force(prefix: &str, load: f64) -> Result<Vehicle> {
    require_positive(&format!("{prefix}.load"), load)?;
    Ok(Vehicle {
        name: "moving_force".into(),
        dof_names: vec![],
        mass: DMatrix::zeros(0, 0),
        damping: DMatrix::zeros(0, 0),
        stiffness: DMatrix::zeros(0, 0),
        gravity_load: DVector::zeros(0),
        wheels: vec![Wheel { x_offset: 0.0, y_offset: 0.0, dof: None, tyre_stiffness: 0.0, tyre_damping: 0.0, contact_mass: 0.0, applied_load: load }],
    })
}
