//! Vehicles: one generic linear model ([`Vehicle`]) and the built-in models made from it
//! ([`library`]).
//!
//! The generic model is `M z'' + C z' + K z = F_g + sum_j e_dj P_j` with `z` the vehicle DOFs
//! (upward positive), `K`, `C` the suspension only (tyres are part of the wheels), `F_g` the
//! gravity load and `P_j` the contact force of wheel j (compression positive) acting upward
//! on DOF `d_j`. The static wheel loads `W_j` follow from gravity by solving the vehicle standing
//! on a rigid flat road; the solver then works with DOFs measured from that equilibrium.

mod axles;
pub mod contact_law;
pub mod flexible_body;
pub mod library;
pub mod newmark_side;
pub mod rail;

pub use newmark_side::{NewmarkVehicle, WheelBase};

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{require_finite, require_non_negative, CoreError, Result};
use crate::GRAVITY;
pub use contact_law::ContactLaw;

/// One wheel (or one contact point) of a vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wheel {
    /// Longitudinal position relative to the vehicle reference point [m], positive forward.
    pub x_offset: f64,
    /// Lateral position [m], positive to the left (selects the wheel path).
    #[serde(default)]
    pub y_offset: f64,
    /// The vehicle DOF the tyre acts on (an unsprung mass or body point), or `None` for a
    /// contact that carries a prescribed load and/or a rigidly attached mass.
    pub dof: Option<usize>,
    /// Tyre stiffness [N/m] (used when `dof` is set).
    #[serde(default)]
    pub tyre_stiffness: f64,
    /// Tyre damping [N s/m] (used when `dof` is set).
    #[serde(default)]
    pub tyre_damping: f64,
    /// Mass rigidly following the contact point [kg] (moving-mass model; only without `dof`).
    #[serde(default)]
    pub contact_mass: f64,
    /// Constant downward force at the contact [N] (moving-force model; only without `dof`).
    #[serde(default)]
    pub applied_load: f64,
    /// The contact law (default: the linear tyre). A nonlinear Hertz wheel keeps its
    /// linearised stiffness in `tyre_stiffness` (static equilibrium, stability check).
    #[serde(default, skip_serializing_if = "ContactLaw::is_linear")]
    pub contact: ContactLaw,
}

/// The generic linear vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub name: String,
    pub dof_names: Vec<String>,
    /// Mass matrix [kg, kg m^2], symmetric positive definite (n x n).
    pub mass: DMatrix<f64>,
    /// Suspension damping matrix [N s/m].
    pub damping: DMatrix<f64>,
    /// Suspension stiffness matrix [N/m] (tyres excluded).
    pub stiffness: DMatrix<f64>,
    /// Gravity load on each DOF [N, N m], upward positive (so `-m g` on a vertical DOF).
    pub gravity_load: DVector<f64>,
    /// Wheels ordered front to rear (non-increasing `x_offset`).
    pub wheels: Vec<Wheel>,
}

impl Vehicle {
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }

    /// Stiffness with the tyres added (vehicle on a rigid road).
    pub fn stiffness_on_ground(&self) -> DMatrix<f64> {
        let mut k = self.stiffness.clone();
        for w in &self.wheels {
            if let Some(d) = w.dof {
                k[(d, d)] += w.tyre_stiffness;
            }
        }
        k
    }

    /// Damping with the tyre dampers added (vehicle on a rigid road).
    pub fn damping_on_ground(&self) -> DMatrix<f64> {
        let mut c = self.damping.clone();
        for w in &self.wheels {
            if let Some(d) = w.dof {
                c[(d, d)] += w.tyre_damping;
            }
        }
        c
    }

    /// Static wheel loads W_j [N] (compression positive) of the vehicle on a rigid flat road.
    pub fn static_wheel_loads(&self) -> Result<Vec<f64>> {
        let n = self.n_dof();
        let z = if n > 0 {
            self.stiffness_on_ground().lu().solve(&self.gravity_load).ok_or_else(|| {
                CoreError::config(format!("vehicle '{}'", self.name), "stiffness", "the vehicle on its tyres has no static equilibrium (singular stiffness)")
            })?
        } else {
            DVector::zeros(0)
        };
        Ok(self
            .wheels
            .iter()
            .map(|w| match w.dof {
                Some(d) => -w.tyre_stiffness * z[d],
                None => w.applied_load + w.contact_mass * GRAVITY,
            })
            .collect())
    }

    /// Total mass [kg]: what the wheels carry (the static wheel loads sum to its weight).
    pub fn total_mass(&self) -> f64 {
        self.wheels.iter().map(|w| w.contact_mass).sum::<f64>() - self.gravity_load.iter().sum::<f64>() / GRAVITY
    }

    /// Refuse a vehicle that cannot be simulated. `prefix` is its field path.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let n = self.n_dof();
        for (name, m) in [("mass", &self.mass), ("damping", &self.damping), ("stiffness", &self.stiffness)] {
            if m.nrows() != n || m.ncols() != n {
                return Err(CoreError::config(format!("{prefix}.{name}"), format!("{}x{}", m.nrows(), m.ncols()), format!("must be {n}x{n}")));
            }
            for i in 0..n {
                for j in 0..n {
                    require_finite(&format!("{prefix}.{name}[{i}][{j}]"), m[(i, j)])?;
                    let scale = m[(i, j)].abs().max(m[(j, i)].abs());
                    if (m[(i, j)] - m[(j, i)]).abs() > 1e-12 * scale {
                        return Err(CoreError::config(
                            format!("{prefix}.{name}"),
                            format!("[{i}][{j}] = {} vs [{j}][{i}] = {}", m[(i, j)], m[(j, i)]),
                            "must be symmetric",
                        ));
                    }
                }
            }
        }
        if self.gravity_load.len() != n {
            return Err(CoreError::config(format!("{prefix}.gravity_load"), self.gravity_load.len(), format!("needs {n} values")));
        }
        if n > 0 && self.mass.clone().cholesky().is_none() {
            return Err(CoreError::config(format!("{prefix}.mass"), "matrix", "must be positive definite (every DOF needs mass or inertia > 0)"));
        }
        if self.wheels.is_empty() {
            return Err(CoreError::config(format!("{prefix}.wheels"), "[]", "a vehicle needs at least one wheel"));
        }
        for (j, w) in self.wheels.iter().enumerate() {
            let p = format!("{prefix}.wheels[{j}]");
            require_finite(&format!("{p}.x_offset"), w.x_offset)?;
            require_finite(&format!("{p}.y_offset"), w.y_offset)?;
            if j > 0 && w.x_offset > self.wheels[j - 1].x_offset {
                return Err(CoreError::config(
                    format!("{p}.x_offset"),
                    w.x_offset,
                    format!("wheels must be ordered front to rear (x_offset non-increasing; previous wheel at {})", self.wheels[j - 1].x_offset),
                ));
            }
            match w.dof {
                Some(d) => {
                    if d >= n {
                        return Err(CoreError::config(format!("{p}.dof"), d, format!("must be a vehicle DOF index < {n}")));
                    }
                    if !(w.tyre_stiffness.is_finite() && w.tyre_stiffness > 0.0) {
                        return Err(CoreError::config(format!("{p}.tyre_stiffness"), w.tyre_stiffness, "must be finite and > 0 for a wheel on a vehicle DOF"));
                    }
                    require_non_negative(&format!("{p}.tyre_damping"), w.tyre_damping)?;
                    w.contact.validate(&p)?;
                    if !w.contact.is_linear() && w.tyre_damping != 0.0 {
                        return Err(CoreError::config(
                            format!("{p}.tyre_damping"),
                            w.tyre_damping,
                            "must be 0 with the nonlinear Hertz contact (it has no damping)",
                        ));
                    }
                    if w.contact_mass != 0.0 || w.applied_load != 0.0 {
                        return Err(CoreError::config(
                            format!("{p}.contact_mass"),
                            w.contact_mass,
                            "contact_mass and applied_load are for wheels without a DOF",
                        ));
                    }
                }
                None => {
                    require_non_negative(&format!("{p}.contact_mass"), w.contact_mass)?;
                    require_finite(&format!("{p}.applied_load"), w.applied_load)?;
                    if w.tyre_stiffness != 0.0 || w.tyre_damping != 0.0 {
                        return Err(CoreError::config(format!("{p}.tyre_stiffness"), w.tyre_stiffness, "a wheel without a DOF has no tyre"));
                    }
                    if !w.contact.is_linear() {
                        return Err(CoreError::config(format!("{p}.contact"), "hertz", "the nonlinear Hertz contact needs a wheel DOF"));
                    }
                }
            }
        }
        Ok(())
    }
}

/// A vehicle as configured: a built-in model with its parameters, or generic matrices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum VehicleSpec {
    /// User matrices (rows of lists) and wheel list.
    Generic {
        #[serde(default)]
        name: Option<String>,
        #[serde(default)]
        dof_names: Option<Vec<String>>,
        mass: Vec<Vec<f64>>,
        damping: Vec<Vec<f64>>,
        stiffness: Vec<Vec<f64>>,
        gravity_load: Vec<f64>,
        wheels: Vec<Wheel>,
    },
    // Built-in models: one variant each, parameters named as the user writes them, each
    // built by a constructor in `library`.
    /// A constant downward force crossing the structure (no DOF).
    MovingForce {
        /// Downward force [N], > 0.
        load: f64,
    },
    /// A mass rigidly following the surface (no DOF; its inertia loads the structure).
    MovingMass {
        /// Mass [kg], > 0.
        mass: f64,
    },
    /// The VBI lecture sample 1: 1-DOF quarter car (body directly on spring and damper).
    #[serde(rename = "quarter_car_1")]
    QuarterCar1(library::QuarterCar1),
    /// The VBI lecture sample 2: 2-DOF quarter car (sprung and unsprung mass).
    #[serde(rename = "quarter_car_2")]
    QuarterCar2(library::QuarterCar2),
    /// The VBI lecture sample 3: 4-DOF half car (bounce, pitch, front and rear unsprung).
    HalfCar(library::HalfCar),
    /// The energy-harvesting suspension paper: 7-DOF full car (bounce, roll, pitch, four unsprung masses).
    FullCar(library::FullCar),
    /// Rigid body (bounce, pitch) on any number of axles, one unsprung mass each.
    RigidTruck(library::RigidTruck),
    /// Free–free beam body (rigid and elastic modes) on any number of axles.
    FlexibleTruck(flexible_body::FlexibleTruck),
    /// A rail wagon: car body and two bogies (bounce, pitch, roll), four rigid wheelsets,
    /// eight wheels on the left and right rails (see [`rail`]).
    RailWagon(rail::RailWagon),
}

impl VehicleSpec {
    /// Total mass [kg] of the model `built` from this spec: a rail wagon's from its parts
    /// (exact), any other from what its wheels carry ([`Vehicle::total_mass`]).
    pub fn total_mass(&self, built: &Vehicle) -> f64 {
        match self {
            VehicleSpec::RailWagon(w) => w.total_mass(),
            _ => built.total_mass(),
        }
    }

    /// Build and validate the generic model. `prefix` is the field path (e.g. `vehicles[0]`).
    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        let v = match self {
            VehicleSpec::Generic { name, dof_names, mass, damping, stiffness, gravity_load, wheels } => {
                let n = mass.len();
                let to_mat = |field: &str, rows: &Vec<Vec<f64>>| -> Result<DMatrix<f64>> {
                    if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                        return Err(CoreError::config(format!("{prefix}.{field}"), format!("{} rows", rows.len()), format!("must be a square {n}x{n} matrix")));
                    }
                    Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
                };
                Vehicle {
                    name: name.clone().unwrap_or_else(|| "generic".into()),
                    dof_names: dof_names.clone().unwrap_or_else(|| (0..n).map(|i| format!("dof{i}")).collect()),
                    mass: to_mat("mass", mass)?,
                    damping: to_mat("damping", damping)?,
                    stiffness: to_mat("stiffness", stiffness)?,
                    gravity_load: DVector::from_vec(gravity_load.clone()),
                    wheels: wheels.clone(),
                }
            }
            VehicleSpec::MovingForce { load } => library::moving_force(prefix, *load)?,
            VehicleSpec::MovingMass { mass } => library::moving_mass(prefix, *mass)?,
            VehicleSpec::QuarterCar1(p) => p.build(prefix)?,
            VehicleSpec::QuarterCar2(p) => p.build(prefix)?,
            VehicleSpec::HalfCar(p) => p.build(prefix)?,
            VehicleSpec::FullCar(p) => p.build(prefix)?,
            VehicleSpec::RigidTruck(p) => p.build(prefix)?,
            VehicleSpec::FlexibleTruck(p) => p.build(prefix)?,
            VehicleSpec::RailWagon(p) => p.build(prefix)?,
        };
        v.validate(prefix)?;
        if v.dof_names.len() != v.n_dof() {
            return Err(CoreError::config(format!("{prefix}.dof_names"), v.dof_names.len(), format!("needs {} names", v.n_dof())));
        }
        Ok(v)
    }
}
