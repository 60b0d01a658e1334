//! Built-in vehicle models, each a constructor of the generic [`Vehicle`].
//!
//! Conventions shared by every model here (see also the crate docs):
//! - Vertical DOFs are upward positive [m], measured from static equilibrium.
//! - Rigid bodies carry a bounce DOF (vertical displacement of the centre of gravity, CG) and,
//!   where modelled, roll and pitch angles [rad]. A body point at longitudinal offset `x`
//!   (from the CG, forward positive) and lateral offset `y` (left positive) moves by
//!   `bounce + x * pitch + y * roll`: **pitch is positive nose up**, **roll is positive left side
//!   up**. One formula for every model keeps wheel geometry and DOFs consistent; the energy-harvesting suspension paper uses
//!   the opposite pitch sign (its `theta` is nose down), see [`FullCar`].
//! - `K`, `C` hold the suspension only; tyres live in the [`Wheel`]s and act on the unsprung
//!   DOF. `gravity_load` is `-m g` on vertical DOFs and 0 on rotations (the CG is the reference
//!   point, so gravity gives no moment).
//! - Wheels are ordered front to rear; `x_offset` is measured from the CG.
//!
//! Every parameter is validated and a bad one is refused with a [`crate::CoreError::Config`]
//! naming `prefix.field`. Parameter structs deny unknown fields, so a misspelt optional field
//! (e.g. `tyre_dampng`) is refused instead of silently taking its default.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::axles::{
    attach_corners, bare_wheel, car_with_front_rear_axles, require_positive_axle_loads, require_two_axles, truck_with_axle_lists, Body, Corner, AXLE_FIELDS,
};
use super::{Vehicle, VehicleSpec, Wheel};
use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};
use crate::GRAVITY;

/// A constant force `load` [N] (downward, > 0) crossing at the vehicle reference point.
pub fn moving_force(prefix: &str, load: f64) -> Result<Vehicle> {
    require_positive(&format!("{prefix}.load"), load)?;
    Ok(contact_only("moving_force", Wheel { applied_load: load, ..bare_wheel(0.0, 0.0) }))
}

/// A mass `mass` [kg] rigidly following the road/deck surface (no DOF of its own: its
/// inertia enters the structure through the wheel's `contact_mass`).
pub fn moving_mass(prefix: &str, mass: f64) -> Result<Vehicle> {
    require_positive(&format!("{prefix}.mass"), mass)?;
    Ok(contact_only("moving_mass", Wheel { contact_mass: mass, ..bare_wheel(0.0, 0.0) }))
}

fn contact_only(name: &str, wheel: Wheel) -> Vehicle {
    Vehicle {
        name: name.into(),
        dof_names: vec![],
        mass: DMatrix::zeros(0, 0),
        damping: DMatrix::zeros(0, 0),
        stiffness: DMatrix::zeros(0, 0),
        gravity_load: DVector::zeros(0),
        wheels: vec![wheel],
    }
}

/// The VBI lecture, sample 1: one mass on one spring and damper, `m z'' + c z' + k z = c r' + k r`.
///
/// The spring and damper are the wheel's "tyre" (they connect the body to the road), so the
/// model has one DOF (`body`), `K = C = 0`, and a wheel with `tyre_stiffness = stiffness`,
/// `tyre_damping = damping`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuarterCar1 {
    /// Body mass m [kg].
    pub mass: f64,
    /// Spring stiffness k [N/m] between body and road.
    pub stiffness: f64,
    /// Damping coefficient c [N s/m] between body and road (0 allowed).
    pub damping: f64,
}

impl QuarterCar1 {
    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        require_positive(&format!("{prefix}.mass"), self.mass)?;
        require_positive(&format!("{prefix}.stiffness"), self.stiffness)?;
        require_non_negative(&format!("{prefix}.damping"), self.damping)?;
        Ok(Vehicle {
            name: "quarter_car_1".into(),
            dof_names: vec!["body".into()],
            mass: DMatrix::from_element(1, 1, self.mass),
            damping: DMatrix::zeros(1, 1),
            stiffness: DMatrix::zeros(1, 1),
            gravity_load: DVector::from_element(1, -self.mass * GRAVITY),
            wheels: vec![Wheel { dof: Some(0), tyre_stiffness: self.stiffness, tyre_damping: self.damping, ..bare_wheel(0.0, 0.0) }],
        })
    }
}

/// The VBI lecture, sample 2: sprung mass on a suspension, on an unsprung mass, on a tyre.
/// DOFs `[sprung, unsprung]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuarterCar2 {
    /// Sprung (body) mass m_s [kg].
    pub sprung_mass: f64,
    /// Unsprung (wheel and axle) mass m_u [kg].
    pub unsprung_mass: f64,
    /// Suspension stiffness k_s [N/m].
    pub suspension_stiffness: f64,
    /// Suspension damping c_s [N s/m].
    pub suspension_damping: f64,
    /// Tyre stiffness k_u [N/m].
    pub tyre_stiffness: f64,
    /// Tyre damping [N s/m]; default 0 (the VBI lecture has none).
    #[serde(default)]
    pub tyre_damping: f64,
}

impl QuarterCar2 {
    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        let p = |f: &str| format!("{prefix}.{f}");
        require_positive(&p("sprung_mass"), self.sprung_mass)?;
        let corner = Corner {
            x: 0.0,
            y: 0.0,
            unsprung_mass: self.unsprung_mass,
            suspension_stiffness: self.suspension_stiffness,
            suspension_damping: self.suspension_damping,
            tyre_stiffness: self.tyre_stiffness,
            tyre_damping: self.tyre_damping,
        };
        corner.validate(prefix, ["unsprung_mass", "suspension_stiffness", "suspension_damping", "tyre_stiffness", "tyre_damping"])?;
        let mut v = sprung_body("quarter_car_2", self.sprung_mass, None, None, &[corner], &["unsprung".into()]);
        v.dof_names[0] = "sprung".into();
        Ok(v)
    }
}

car_with_front_rear_axles! {
    /// The VBI lecture, sample 3: half car, 4 DOF `[bounce, pitch, front_unsprung, rear_unsprung]`.
    ///
    /// The VBI lecture writes the body in the displacements `s1`, `s2` of the body above the front and
    /// rear axles; here the DOFs are the bounce of the CG and the pitch (nose up positive), so
    /// `s1 = bounce + front_distance * pitch` and `s2 = bounce - rear_distance * pitch`. The two
    /// forms give the same motion (the test checks the transformation). The axles' parameters
    /// (`vehicle::axles`) are the lecture's m_u1, m_u2, k_s1, k_s2, c_s1, c_s2, k_u1, k_u2.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct HalfCar {
        /// Sprung (body) mass m_s [kg].
        pub sprung_mass: f64,
        /// Pitch moment of inertia of the body about its CG [kg m^2]. Default
        /// `sprung_mass * front_distance * rear_distance`: the VBI lecture's body, two point masses
        /// `m_s d2/(d1+d2)` above the front axle and `m_s d1/(d1+d2)` above the rear one, whose
        /// inertia about the CG is exactly `m_s d1 d2`.
        #[serde(default)]
        pub pitch_inertia: Option<f64>,
        /// Distance d1 [m] from the CG forward to the front axle.
        pub front_distance: f64,
        /// Distance d2 [m] from the CG back to the rear axle.
        pub rear_distance: f64,
    }
}

impl HalfCar {
    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        let p = |f: &str| format!("{prefix}.{f}");
        require_positive(&p("sprung_mass"), self.sprung_mass)?;
        require_positive(&p("front_distance"), self.front_distance)?;
        require_positive(&p("rear_distance"), self.rear_distance)?;
        let inertia = match self.pitch_inertia {
            Some(i) => {
                require_positive(&p("pitch_inertia"), i)?;
                i
            }
            None => self.sprung_mass * self.front_distance * self.rear_distance,
        };
        let front = self.axle_corner(true, self.front_distance, 0.0);
        let rear = self.axle_corner(false, -self.rear_distance, 0.0);
        front.validate(prefix, AXLE_FIELDS[0])?;
        rear.validate(prefix, AXLE_FIELDS[1])?;
        Ok(sprung_body("half_car", self.sprung_mass, None, Some(inertia), &[front, rear], &["front_unsprung".into(), "rear_unsprung".into()]))
    }
}

/// The VBI lecture's half car (ms 9000 kg, mu 500 kg, cs 2000 N s/m, ks 4500 N/m, ku 60000 N/m,
/// d1 = d2 = 1.75 m; pitch inertia by the two-point-mass default).
pub fn lecture_half_car() -> VehicleSpec {
    VehicleSpec::HalfCar(HalfCar {
        sprung_mass: 9000.0,
        pitch_inertia: None,
        front_distance: 1.75,
        rear_distance: 1.75,
        front_unsprung_mass: 500.0,
        rear_unsprung_mass: 500.0,
        front_suspension_stiffness: 4500.0,
        rear_suspension_stiffness: 4500.0,
        front_suspension_damping: 2000.0,
        rear_suspension_damping: 2000.0,
        front_tyre_stiffness: 60000.0,
        rear_tyre_stiffness: 60000.0,
        front_tyre_damping: 0.0,
        rear_tyre_damping: 0.0,
    })
}

car_with_front_rear_axles! {
    /// The energy-harvesting suspension paper: full car, 7 DOF `[bounce, roll, pitch, front_left_unsprung, front_right_unsprung,
    /// rear_left_unsprung, rear_right_unsprung]`; wheels in the same order (front left, front right,
    /// rear left, rear right).
    ///
    /// The energy-harvesting suspension paper allows the CG off the centre line: its `c` is the lateral distance from the CG to
    /// the right wheels and its `d` the distance to the left wheels (front and rear share them),
    /// hence `right_distance` and `left_distance`. Its body point displacements are
    /// `x_b1 = x_b - a theta + d phi` (front left), `x_b2 = x_b - a theta - c phi` (front right),
    /// `x_b3 = x_b + b theta - c phi` (rear right), `x_b4 = x_b + b theta + d phi` (rear left):
    /// `phi` matches our roll (left up), `theta` is nose **down**, so our `pitch = -theta`, and
    /// the paper's wheels 3 and 4 are our rear right and rear left. Its printed state-space
    /// matrices carry misprints; the model is built from its equations of motion. The axles'
    /// parameters (`vehicle::axles`) are those of each wheel of the axle, the paper's m_f, m_r,
    /// k_f, k_r, c_f, c_r, k_tf, k_tr.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct FullCar {
        /// Sprung (body) mass m_b [kg].
        pub body_mass: f64,
        /// Roll moment of inertia of the body about its CG, I_x [kg m^2].
        pub roll_inertia: f64,
        /// Pitch moment of inertia of the body about its CG, I_y [kg m^2].
        pub pitch_inertia: f64,
        /// Distance a [m] from the CG forward to the front axle.
        pub front_distance: f64,
        /// Distance b [m] from the CG back to the rear axle.
        pub rear_distance: f64,
        /// Lateral distance d [m] from the CG to the left wheels.
        pub left_distance: f64,
        /// Lateral distance c [m] from the CG to the right wheels.
        pub right_distance: f64,
    }
}

impl FullCar {
    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        let p = |f: &str| format!("{prefix}.{f}");
        for (f, v) in [
            ("body_mass", self.body_mass),
            ("roll_inertia", self.roll_inertia),
            ("pitch_inertia", self.pitch_inertia),
            ("front_distance", self.front_distance),
            ("rear_distance", self.rear_distance),
            ("left_distance", self.left_distance),
            ("right_distance", self.right_distance),
        ] {
            require_positive(&p(f), v)?;
        }
        let axle = |front: bool, y: f64| self.axle_corner(front, if front { self.front_distance } else { -self.rear_distance }, y);
        let (l, r) = (self.left_distance, -self.right_distance);
        let corners = [axle(true, l), axle(true, r), axle(false, l), axle(false, r)];
        corners[0].validate(prefix, AXLE_FIELDS[0])?;
        corners[2].validate(prefix, AXLE_FIELDS[1])?;
        let names: Vec<String> =
            ["front_left_unsprung", "front_right_unsprung", "rear_left_unsprung", "rear_right_unsprung"].iter().map(|s| s.to_string()).collect();
        Ok(sprung_body("full_car", self.body_mass, Some(self.roll_inertia), Some(self.pitch_inertia), &corners, &names))
    }
}

/// The energy-harvesting suspension paper's full car (Table 1): m_b 745.2 kg, I_x 375.2, I_y 768.8 kg m^2, m_f 25.35 kg,
/// m_r 68.8 kg, k_f 30000, k_r 32500 N/m, c_f = c_r = 1000 N s/m (printed "N/m"), k_t 181000
/// N/m, a 1.1161, b 1.2319, c (right) 0.6280, d (left) 0.6490 m.
pub fn energy_harvesting_full_car() -> VehicleSpec {
    VehicleSpec::FullCar(FullCar {
        body_mass: 745.2,
        roll_inertia: 375.2,
        pitch_inertia: 768.8,
        front_unsprung_mass: 25.35,
        rear_unsprung_mass: 68.8,
        front_suspension_stiffness: 30000.0,
        rear_suspension_stiffness: 32500.0,
        front_suspension_damping: 1000.0,
        rear_suspension_damping: 1000.0,
        front_tyre_stiffness: 181000.0,
        rear_tyre_stiffness: 181000.0,
        front_tyre_damping: 0.0,
        rear_tyre_damping: 0.0,
        front_distance: 1.1161,
        rear_distance: 1.2319,
        left_distance: 0.6490,
        right_distance: 0.6280,
    })
}

truck_with_axle_lists! {
    /// A rigid-body truck: DOFs `[bounce, pitch, axle_0_unsprung, axle_1_unsprung, ...]`, one
    /// unsprung mass per axle on the centre line (axles front to rear); the per-axle lists
    /// (unsprung masses, suspension and tyre) are those of every truck (`vehicle::axles`).
    ///
    /// Requires at least two axles at strictly decreasing offsets with the CG strictly between the
    /// first and the last, so that pitch is restrained and every static axle load is positive.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct RigidTruck {
        /// Body mass [kg].
        pub body_mass: f64,
        /// Pitch moment of inertia of the body about its CG [kg m^2].
        pub pitch_inertia: f64,
        /// Longitudinal axle positions from the CG [m], forward positive, front to rear.
        pub axle_offsets: Vec<f64>,
    }
}

impl RigidTruck {
    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        let p = |f: &str| format!("{prefix}.{f}");
        require_positive(&p("body_mass"), self.body_mass)?;
        require_positive(&p("pitch_inertia"), self.pitch_inertia)?;
        let n = self.axle_offsets.len();
        require_two_axles(p("axle_offsets"), n, "a rigid truck")?;
        for (i, &x) in self.axle_offsets.iter().enumerate() {
            require_finite(&format!("{prefix}.axle_offsets[{i}]"), x)?;
            if i > 0 && x >= self.axle_offsets[i - 1] {
                return Err(CoreError::config(
                    format!("{prefix}.axle_offsets[{i}]"),
                    x,
                    format!("axles must be ordered front to rear (strictly decreasing; previous axle at {})", self.axle_offsets[i - 1]),
                ));
            }
        }
        if !(self.axle_offsets[0] > 0.0 && self.axle_offsets[n - 1] < 0.0) {
            return Err(CoreError::config(
                p("axle_offsets"),
                format!("{:?}", self.axle_offsets),
                "the CG (offset 0) must lie strictly between the first and the last axle",
            ));
        }
        let points: Vec<(f64, f64)> = self.axle_offsets.iter().map(|&x| (x, 0.0)).collect();
        let corners = self.axle_lists().corners(prefix, "axle_offsets", &points)?;
        let names: Vec<String> = (0..n).map(|i| format!("axle_{i}_unsprung")).collect();
        let v = sprung_body("rigid_truck", self.body_mass, None, Some(self.pitch_inertia), &corners, &names);
        require_positive_axle_loads(&v, p("axle_offsets"), &self.axle_offsets)?;
        Ok(v)
    }
}

/// Assemble a rigid body (bounce, optional roll, optional pitch) on suspension corners, each
/// with its own unsprung DOF and tyre ([`attach_corners`]). DOF order: bounce, roll, pitch
/// (those present), then the unsprung masses in corner order (which must be front to rear).
///
/// The body's lever arms of corner i are `+1` on bounce, `+y_i` on roll and `+x_i` on pitch,
/// so the moments follow from the same lever arms as the kinematics.
fn sprung_body(name: &str, body_mass: f64, roll_inertia: Option<f64>, pitch_inertia: Option<f64>, corners: &[Corner], unsprung_names: &[String]) -> Vehicle {
    let mut dof_names = vec!["bounce".to_string()];
    let mut body_inertia = vec![body_mass];
    let roll = roll_inertia.map(|i| {
        dof_names.push("roll".into());
        body_inertia.push(i);
        body_inertia.len() - 1
    });
    let pitch = pitch_inertia.map(|i| {
        dof_names.push("pitch".into());
        body_inertia.push(i);
        body_inertia.len() - 1
    });
    let nb = body_inertia.len();
    let n = nb + corners.len();
    dof_names.extend(unsprung_names.iter().cloned());
    let mut body = Body { mass: DMatrix::zeros(n, n), damping: DMatrix::zeros(n, n), stiffness: DMatrix::zeros(n, n), gravity_load: DVector::zeros(n) };
    for (i, m) in body_inertia.iter().enumerate() {
        body.mass[(i, i)] = *m;
    }
    body.gravity_load[0] = -body_mass * GRAVITY;
    attach_corners(name, dof_names, body, nb, corners, |j, a| {
        a[0] = 1.0;
        if let Some(r) = roll {
            a[r] = corners[j].y;
        }
        if let Some(p) = pitch {
            a[p] = corners[j].x;
        }
    })
}

/// The former name of [`lecture_half_car`].
#[deprecated(note = "renamed to `lecture_half_car`")]
pub fn seed000_half_car() -> VehicleSpec {
    lecture_half_car()
}

/// The former name of [`energy_harvesting_full_car`].
#[deprecated(note = "renamed to `energy_harvesting_full_car`")]
pub fn seed004_full_car() -> VehicleSpec {
    energy_harvesting_full_car()
}
