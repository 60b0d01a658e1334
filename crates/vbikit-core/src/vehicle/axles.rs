//! The per-axle part of the built-in vehicles on suspension, in one place: a suspension
//! corner (its attachment point, unsprung mass, suspension and tyre) and its rules, the
//! per-axle lists of the trucks and their rules, the assembly of each corner onto a body, and
//! the static-load check of a multi-axle layout.
//!
//! Every model built here ([`super::library`]'s quarter, half and full cars and the rigid
//! truck, [`super::flexible_body`]'s flexible truck) differs only in its body: how a body
//! point at `(x, y)` moves with the body DOFs (the lever-arm row `a_i` of its suspension).
//! The rest is the same for all and lives here once:
//! - corner `j` owns the unsprung DOF `nb + j` (after the `nb` body DOFs), its mass
//!   `m_u` on the diagonal and its weight `-m_u g` in the gravity load;
//! - its suspension acts on `a_j . z` with `a_j` the body's lever arms and `-1` on its
//!   unsprung DOF, adding `k_j a_j a_j^T` to K and `c_j a_j a_j^T` to C (symmetric by
//!   construction, Maxwell–Betti);
//! - its tyre is the wheel on that unsprung DOF, at the corner's `(x, y)` (x forward from
//!   the body's reference point, y left).
//!
//! Corners are assembled in order, each adding to the matrices the body already holds, so
//! every vehicle gets the same additions in the same order as before this module existed.

use nalgebra::{DMatrix, DVector};

use super::{Vehicle, Wheel};
use crate::error::{require_non_negative, require_positive, CoreError, Result};
use crate::GRAVITY;

/// One suspension corner: its attachment point (x forward, y left, from the body's reference
/// point) [m], unsprung mass [kg], suspension stiffness [N/m] and damping [N s/m], tyre
/// stiffness [N/m] and damping [N s/m].
pub(crate) struct Corner {
    pub x: f64,
    pub y: f64,
    pub unsprung_mass: f64,
    pub suspension_stiffness: f64,
    pub suspension_damping: f64,
    pub tyre_stiffness: f64,
    pub tyre_damping: f64,
}

impl Corner {
    /// The corner's rules, naming the fields `prefix.names[k]` in the order (unsprung mass,
    /// suspension stiffness, suspension damping, tyre stiffness, tyre damping): masses and
    /// stiffnesses > 0, dampings >= 0.
    pub fn validate(&self, prefix: &str, names: [&str; 5]) -> Result<()> {
        require_positive(&format!("{prefix}.{}", names[0]), self.unsprung_mass)?;
        require_positive(&format!("{prefix}.{}", names[1]), self.suspension_stiffness)?;
        require_non_negative(&format!("{prefix}.{}", names[2]), self.suspension_damping)?;
        require_positive(&format!("{prefix}.{}", names[3]), self.tyre_stiffness)?;
        require_non_negative(&format!("{prefix}.{}", names[4]), self.tyre_damping)
    }
}

/// A wheel with neither DOF nor tyre at `(x_offset, y_offset)` [m]; models fill in the rest.
pub(crate) fn bare_wheel(x_offset: f64, y_offset: f64) -> Wheel {
    Wheel { x_offset, y_offset, dof: None, tyre_stiffness: 0.0, tyre_damping: 0.0, contact_mass: 0.0, applied_load: 0.0, contact: Default::default() }
}

/// Declares a truck's parameter struct: the fields given, then the per-axle lists every truck
/// shares (one value per axle, front to rear), with [`AxleLists`] to read them.
///
/// Why a macro and not a shared struct: the parameter structs deny unknown fields so that a
/// misspelt optional field is refused, and serde's `flatten` does not work with
/// `deny_unknown_fields`; declaring the shared fields in each struct keeps the derived
/// deserializer (its unknown-field errors name the field) and the flat schema users write.
macro_rules! truck_with_axle_lists {
    ($(#[$attr:meta])* pub struct $name:ident { $($(#[$fattr:meta])* pub $field:ident: $ty:ty,)* }) => {
        $(#[$attr])*
        pub struct $name {
            $($(#[$fattr])* pub $field: $ty,)*
            /// Unsprung (wheel and axle) mass of each axle [kg].
            pub unsprung_masses: Vec<f64>,
            /// Suspension stiffness of each axle [N/m].
            pub suspension_stiffness: Vec<f64>,
            /// Suspension damping of each axle [N s/m].
            pub suspension_damping: Vec<f64>,
            /// Tyre stiffness of each axle [N/m].
            pub tyre_stiffness: Vec<f64>,
            /// Tyre damping of each axle [N s/m]; default (empty list) 0 on every axle.
            #[serde(default)]
            pub tyre_damping: Vec<f64>,
        }

        impl $name {
            /// The per-axle lists, borrowed.
            pub(crate) fn axle_lists(&self) -> $crate::vehicle::axles::AxleLists<'_> {
                $crate::vehicle::axles::AxleLists {
                    unsprung_masses: &self.unsprung_masses,
                    suspension_stiffness: &self.suspension_stiffness,
                    suspension_damping: &self.suspension_damping,
                    tyre_stiffness: &self.tyre_stiffness,
                    tyre_damping: &self.tyre_damping,
                }
            }
        }
    };
}
pub(crate) use truck_with_axle_lists;

/// Declares a two-axle car's parameter struct: the fields given, then the front and rear
/// axles' parameters every such car shares (unsprung mass, suspension, tyre; for a full car
/// those of each wheel of the axle), with `axle_corner` to read them and `AXLE_FIELDS` naming
/// them (front, then rear) in [`Corner::validate`]'s order. A macro for the reason given at
/// [`truck_with_axle_lists`].
macro_rules! car_with_front_rear_axles {
    ($(#[$attr:meta])* pub struct $name:ident { $($(#[$fattr:meta])* pub $field:ident: $ty:ty,)* }) => {
        $(#[$attr])*
        pub struct $name {
            $($(#[$fattr])* pub $field: $ty,)*
            /// Front unsprung (wheel and axle) mass [kg].
            pub front_unsprung_mass: f64,
            /// Rear unsprung mass [kg].
            pub rear_unsprung_mass: f64,
            /// Front suspension stiffness [N/m].
            pub front_suspension_stiffness: f64,
            /// Rear suspension stiffness [N/m].
            pub rear_suspension_stiffness: f64,
            /// Front suspension damping [N s/m].
            pub front_suspension_damping: f64,
            /// Rear suspension damping [N s/m].
            pub rear_suspension_damping: f64,
            /// Front tyre stiffness [N/m].
            pub front_tyre_stiffness: f64,
            /// Rear tyre stiffness [N/m].
            pub rear_tyre_stiffness: f64,
            /// Front tyre damping [N s/m]; default 0 (neither source paper has any).
            #[serde(default)]
            pub front_tyre_damping: f64,
            /// Rear tyre damping [N s/m]; default 0.
            #[serde(default)]
            pub rear_tyre_damping: f64,
        }

        impl $name {
            /// The front (`front`) or rear axle's corner at `(x, y)` [m] from the CG.
            fn axle_corner(&self, front: bool, x: f64, y: f64) -> $crate::vehicle::axles::Corner {
                let (unsprung_mass, suspension_stiffness, suspension_damping, tyre_stiffness, tyre_damping) = if front {
                    (self.front_unsprung_mass, self.front_suspension_stiffness, self.front_suspension_damping, self.front_tyre_stiffness, self.front_tyre_damping)
                } else {
                    (self.rear_unsprung_mass, self.rear_suspension_stiffness, self.rear_suspension_damping, self.rear_tyre_stiffness, self.rear_tyre_damping)
                };
                $crate::vehicle::axles::Corner { x, y, unsprung_mass, suspension_stiffness, suspension_damping, tyre_stiffness, tyre_damping }
            }
        }
    };
}
pub(crate) use car_with_front_rear_axles;

/// Field names of a two-axle car's axle parameters, front then rear, in the order of
/// [`Corner::validate`] (for error messages).
pub(crate) const AXLE_FIELDS: [[&str; 5]; 2] = [
    ["front_unsprung_mass", "front_suspension_stiffness", "front_suspension_damping", "front_tyre_stiffness", "front_tyre_damping"],
    ["rear_unsprung_mass", "rear_suspension_stiffness", "rear_suspension_damping", "rear_tyre_stiffness", "rear_tyre_damping"],
];

/// A truck's per-axle lists as configured (one value per axle; `tyre_damping` empty means 0
/// on every axle), in the order of [`Corner::validate`]'s names.
pub(crate) struct AxleLists<'a> {
    pub unsprung_masses: &'a [f64],
    pub suspension_stiffness: &'a [f64],
    pub suspension_damping: &'a [f64],
    pub tyre_stiffness: &'a [f64],
    pub tyre_damping: &'a [f64],
}

impl AxleLists<'_> {
    /// One corner per attachment point `points[i] = (x, y)` [m]: every list must hold one
    /// value per axle (refused naming `prefix.list`, counting `positions_field`, the list
    /// the points come from), then each axle's values obey [`Corner::validate`] (refused
    /// naming `prefix.list[i]`).
    pub fn corners(&self, prefix: &str, positions_field: &str, points: &[(f64, f64)]) -> Result<Vec<Corner>> {
        let n = points.len();
        let zeros = vec![0.0; n];
        let tyre_damping = if self.tyre_damping.is_empty() { &zeros[..] } else { self.tyre_damping };
        let lists = [
            ("unsprung_masses", self.unsprung_masses),
            ("suspension_stiffness", self.suspension_stiffness),
            ("suspension_damping", self.suspension_damping),
            ("tyre_stiffness", self.tyre_stiffness),
            ("tyre_damping", tyre_damping),
        ];
        for (f, l) in lists {
            if l.len() != n {
                return Err(CoreError::config(
                    format!("{prefix}.{f}"),
                    format!("{} values", l.len()),
                    format!("needs one value per axle ({n} {positions_field})"),
                ));
            }
        }
        let mut corners = Vec::with_capacity(n);
        for (i, &(x, y)) in points.iter().enumerate() {
            let c = Corner {
                x,
                y,
                unsprung_mass: self.unsprung_masses[i],
                suspension_stiffness: self.suspension_stiffness[i],
                suspension_damping: self.suspension_damping[i],
                tyre_stiffness: self.tyre_stiffness[i],
                tyre_damping: tyre_damping[i],
            };
            let f = lists.map(|(f, _)| format!("{f}[{i}]"));
            c.validate(prefix, [&f[0], &f[1], &f[2], &f[3], &f[4]].map(|s| s.as_str()))?;
            corners.push(c);
        }
        Ok(corners)
    }
}

/// Refuse a truck with fewer than two axles (`field` names its positions, `what` the model):
/// its pitch would not be restrained.
pub(crate) fn require_two_axles(field: String, n: usize, what: &str) -> Result<()> {
    if n < 2 {
        return Err(CoreError::config(field, format!("{n} axles"), format!("{what} needs at least 2 axles (pitch must be restrained)")));
    }
    Ok(())
}

/// The body's matrices before its corners are attached: `n x n` mass, damping and stiffness
/// and the gravity load, with the body's own terms in the first `nb` DOFs.
pub(crate) struct Body {
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    pub gravity_load: DVector<f64>,
}

/// Attach `corners` in order to a body of `nb` DOFs (corner `j` on DOF `nb + j`; see the
/// module doc): `lever(j, a)` writes the body's lever arms of corner `j` into the first `nb`
/// entries of `a` (zero on entry). Returns the vehicle, its wheels in corner order.
pub(crate) fn attach_corners(
    name: &str,
    dof_names: Vec<String>,
    mut body: Body,
    nb: usize,
    corners: &[Corner],
    lever: impl Fn(usize, &mut DVector<f64>),
) -> Vehicle {
    let n = nb + corners.len();
    let mut wheels = Vec::with_capacity(corners.len());
    for (j, c) in corners.iter().enumerate() {
        let u = nb + j;
        body.mass[(u, u)] = c.unsprung_mass;
        body.gravity_load[u] = -c.unsprung_mass * GRAVITY;
        let mut a = DVector::zeros(n);
        lever(j, &mut a);
        a[u] = -1.0;
        let aat = &a * a.transpose();
        body.stiffness += c.suspension_stiffness * &aat;
        body.damping += c.suspension_damping * &aat;
        wheels.push(Wheel { dof: Some(u), tyre_stiffness: c.tyre_stiffness, tyre_damping: c.tyre_damping, ..bare_wheel(c.x, c.y) });
    }
    Vehicle { name: name.into(), dof_names, mass: body.mass, damping: body.damping, stiffness: body.stiffness, gravity_load: body.gravity_load, wheels }
}

/// Refuse a layout in which some axle would lift off at rest, naming `field` (the axle
/// positions, shown as `positions`). With more than two axles the axle loads are statically
/// indeterminate: they depend on the stiffnesses (and, for a flexible body, on its bending).
pub(crate) fn require_positive_axle_loads(v: &Vehicle, field: String, positions: &[f64]) -> Result<()> {
    let loads = v.static_wheel_loads()?;
    if let Some((i, w)) = loads.iter().enumerate().find(|(_, w)| !(**w > 0.0)) {
        return Err(CoreError::config(
            field,
            format!("{positions:?}"),
            format!("axle {i} would carry a static load of {w} N; every axle must carry a positive load"),
        ));
    }
    Ok(())
}
