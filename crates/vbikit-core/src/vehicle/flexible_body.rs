//! A flexible-body truck: the body a free–free Euler–Bernoulli beam (length `l`, flexural
//! rigidity EI, mass per length m) described by its two rigid modes (bounce, pitch) and its
//! first `n_modes` elastic modes, on axles with unsprung masses, suspension springs and
//! dampers attached at body points, and tyres with springs and dampers (the eccentric flexible
//! vehicle paper, eqs 1–5 and 13–20). It is a constructor of the generic [`Vehicle`], so it
//! rides every carrier through the existing Newmark vehicle block and the semi-analytical
//! solver alike.
//!
//! Coordinates and conventions:
//! - `s` [m] is the distance along the body from its **front end** (`0 <= s <= l`); the CG of
//!   the uniform body is at `s = l/2`, the vehicle reference point of the generic model, so a
//!   body point at `s` has `x_offset = l/2 - s` (forward positive).
//! - DOFs: `[bounce_mode, pitch_mode, elastic_mode_1 .. elastic_mode_n, axle_0_unsprung, ..]`.
//!   The body modes are **mass-normalised** (`int_0^l m phi_i phi_j ds = delta_ij`), so the
//!   body's modal coordinates carry units sqrt(kg) m: body displacement at `s` is
//!   `z(s) = sum_i phi_i(s) eta_i` with `phi_bounce = 1/sqrt(m l)`,
//!   `phi_pitch = (l/2 - s)/sqrt(I)` (I = m l^3 / 12; pitch nose up positive, as every model in
//!   [`super::library`]), and the elastic modes
//!   `phi_n(s) = [cosh(b s) + cos(b s) - sigma_n (sinh(b s) + sin(b s))] / sqrt(m l)` with
//!   `b = beta_n / l`, `cos(beta_n) cosh(beta_n) = 1` (beta_n = 4.730, 7.853, 10.996, ...),
//!   `sigma_n = (cosh beta_n - cos beta_n)/(sinh beta_n - sin beta_n)`; the bracket has mean
//!   square 1 over the body, so the division normalises it. Each elastic mode is +2/sqrt(m l)
//!   at the front end.
//! - Body modal stiffness `diag(0, 0, w_n^2)` with `w_n = beta_n^2 sqrt(EI / (m l^4))` and
//!   modal damping `diag(0, 0, 2 zeta w_n)` (`body_damping_ratio`); each suspension i adds
//!   `k_i a_i a_i^T` (and `c_i a_i a_i^T`) with `a_i = [phi_0..(s_i), -1 on its axle]`, the
//!   point-attachment of eq 20, symmetric by construction.
//! - Gravity: `int -m g phi ds` is `-g sqrt(m l)` on bounce and zero on pitch (about the CG)
//!   and on every elastic mode (orthogonal to the bounce mode); `-m_u g` on each axle.
//!
//! With `n_modes = 0` the model is the rigid truck ([`super::library::RigidTruck`]) with
//! body mass `m l` and pitch inertia `m l^3 / 12`, in the coordinates
//! `eta = (sqrt(M) bounce, sqrt(I) pitch)`.
//!
//! Numerics: the mode shapes are evaluated in the overflow-free form
//! `cosh x - sigma sinh x = ((1 - sigma) e^x + (1 + sigma) e^-x) / 2` with `1 - sigma` computed
//! without cancellation, so high modes keep full accuracy.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::axles::{attach_corners, require_positive_axle_loads, require_two_axles, truck_with_axle_lists, Body};
use super::Vehicle;
use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};
use crate::GRAVITY;

/// Largest number of elastic body modes (beyond this the modes are far above any frequency a
/// truck body model is meant for, and a typo like 1000 is refused rather than computed).
pub const MAX_BODY_MODES: usize = 50;

/// The roots beta_n of `cos(beta) cosh(beta) = 1` (n = 1, 2, ...), by Newton's method on
/// `cos(beta) - 1/cosh(beta)` (bounded, unlike the product) from `(n + 1/2) pi`.
pub fn free_free_roots(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|k| {
            let mut b = (k as f64 + 0.5) * std::f64::consts::PI;
            for _ in 0..50 {
                let g = b.cos() - 1.0 / b.cosh();
                let dg = -b.sin() + b.tanh() / b.cosh();
                let step = g / dg;
                b -= step;
                if step.abs() < 1e-15 * b {
                    break;
                }
            }
            b
        })
        .collect()
}

/// One elastic free–free mode shape in the unit-mean-square normalisation (`int_0^l phi^2 ds
/// = l`): value, first and second derivative with respect to `s` at `s` (0 at the front end).
#[derive(Debug, Clone, Copy)]
pub struct FreeFreeMode {
    /// beta_n [-] (`beta_n L` of the tables).
    pub beta: f64,
    length: f64,
    one_minus_sigma: f64,
    sigma: f64,
}

impl FreeFreeMode {
    pub fn new(beta: f64, length: f64) -> Self {
        let (sh, ch, s, c) = (beta.sinh(), beta.cosh(), beta.sin(), beta.cos());
        let denom = sh - s;
        // 1 - sigma = (sinh - sin - cosh + cos)/(sinh - sin), and sinh - cosh = -e^-beta.
        let one_minus_sigma = (c - s - (-beta).exp()) / denom;
        FreeFreeMode { beta, length, one_minus_sigma, sigma: (ch - c) / denom }
    }

    /// `[phi, dphi/ds, d2phi/ds2]` at `s` [m] (phi dimensionless, mean square 1).
    pub fn eval(&self, s: f64) -> [f64; 3] {
        let b = self.beta / self.length;
        let x = b * s;
        let (ep, em) = (x.exp(), (-x).exp());
        let (a, bb) = (self.one_minus_sigma, 1.0 + self.sigma);
        // cosh x - sigma sinh x and its derivatives, overflow-free.
        let hyp = 0.5 * (a * ep + bb * em);
        let dhyp = 0.5 * (a * ep - bb * em);
        let (sn, cs) = x.sin_cos();
        let trig = cs - self.sigma * sn;
        let dtrig = -sn - self.sigma * cs;
        [hyp + trig, b * (dhyp + dtrig), b * b * (hyp - trig)]
    }
}

truck_with_axle_lists! {
    /// A truck whose body is a free–free Euler–Bernoulli beam (see the module doc); the
    /// per-axle lists (unsprung masses, suspension and tyre) are those of every truck
    /// (`vehicle::axles`).
    ///
    /// Requires at least two axles, ordered front to rear (strictly increasing `axle_positions`
    /// from the front end, within the body), with the CG (mid-length) strictly between the first
    /// and the last, and every static axle load positive.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct FlexibleTruck {
        /// Body length l [m].
        pub length: f64,
        /// Body mass per length m [kg/m] (uniform).
        pub mass_per_length: f64,
        /// Body flexural rigidity EI [N m^2]; needed when `n_modes > 0`.
        #[serde(default)]
        pub flexural_rigidity: Option<f64>,
        /// Number of elastic body modes n_v (0: a rigid body with bounce and pitch).
        pub n_modes: usize,
        /// Modal damping ratio of the elastic body modes [-]; default 0.
        #[serde(default)]
        pub body_damping_ratio: f64,
        /// Suspension attachment points: distance of each axle from the body's front end [m],
        /// front to rear.
        pub axle_positions: Vec<f64>,
    }
}

impl FlexibleTruck {
    /// Body mass m l [kg].
    pub fn body_mass(&self) -> f64 {
        self.mass_per_length * self.length
    }

    /// Pitch inertia of the uniform body about its CG, m l^3 / 12 [kg m^2].
    pub fn pitch_inertia(&self) -> f64 {
        self.mass_per_length * self.length.powi(3) / 12.0
    }

    /// Circular frequencies w_n [rad/s] of the elastic modes of the free body (no suspension).
    pub fn body_circular_frequencies(&self) -> Vec<f64> {
        let ei = self.flexural_rigidity.unwrap_or(0.0);
        let c = (ei / (self.mass_per_length * self.length.powi(4))).sqrt();
        free_free_roots(self.n_modes).iter().map(|b| b * b * c).collect()
    }

    /// The mass-normalised body mode shapes at `s` [m from the front end]: the values of
    /// bounce, pitch and the elastic modes [1/sqrt(kg)], in DOF order.
    pub fn body_modes_at(&self, s: f64) -> Vec<f64> {
        let ml = self.body_mass();
        let mut out = vec![1.0 / ml.sqrt(), (0.5 * self.length - s) / self.pitch_inertia().sqrt()];
        for b in free_free_roots(self.n_modes) {
            out.push(FreeFreeMode::new(b, self.length).eval(s)[0] / ml.sqrt());
        }
        out
    }

    pub fn build(&self, prefix: &str) -> Result<Vehicle> {
        let p = |f: &str| format!("{prefix}.{f}");
        require_positive(&p("length"), self.length)?;
        require_positive(&p("mass_per_length"), self.mass_per_length)?;
        if self.n_modes > MAX_BODY_MODES {
            return Err(CoreError::config(p("n_modes"), self.n_modes, format!("at most {MAX_BODY_MODES} elastic body modes")));
        }
        match self.flexural_rigidity {
            Some(ei) => require_positive(&p("flexural_rigidity"), ei)?,
            None if self.n_modes > 0 => {
                return Err(CoreError::config(p("flexural_rigidity"), "None", "is needed for elastic body modes (n_modes > 0)"));
            }
            None => {}
        }
        require_non_negative(&p("body_damping_ratio"), self.body_damping_ratio)?;
        if self.body_damping_ratio >= 1.0 {
            return Err(CoreError::config(p("body_damping_ratio"), self.body_damping_ratio, "damping ratio must be < 1"));
        }
        let n_ax = self.axle_positions.len();
        require_two_axles(p("axle_positions"), n_ax, "a truck")?;
        for (i, &s) in self.axle_positions.iter().enumerate() {
            require_finite(&format!("{prefix}.axle_positions[{i}]"), s)?;
            if !(0.0..=self.length).contains(&s) {
                return Err(CoreError::config(format!("{prefix}.axle_positions[{i}]"), s, format!("must lie on the body: 0 <= s <= length ({})", self.length)));
            }
            if i > 0 && s <= self.axle_positions[i - 1] {
                return Err(CoreError::config(
                    format!("{prefix}.axle_positions[{i}]"),
                    s,
                    format!(
                        "axles must be ordered front to rear (strictly increasing distance from the front end; previous axle at {})",
                        self.axle_positions[i - 1]
                    ),
                ));
            }
        }
        let mid = 0.5 * self.length;
        if !(self.axle_positions[0] < mid && self.axle_positions[n_ax - 1] > mid) {
            return Err(CoreError::config(
                p("axle_positions"),
                format!("{:?}", self.axle_positions),
                format!("the CG (mid-length, {mid} m from the front end) must lie strictly between the first and the last axle"),
            ));
        }
        // Each axle's corner is the body point `x = l/2 - s` forward of the CG.
        let points: Vec<(f64, f64)> = self.axle_positions.iter().map(|&s| (mid - s, 0.0)).collect();
        let corners = self.axle_lists().corners(prefix, "axle_positions", &points)?;

        let nb = 2 + self.n_modes;
        let n = nb + n_ax;
        let mut body = Body { mass: DMatrix::identity(n, n), damping: DMatrix::zeros(n, n), stiffness: DMatrix::zeros(n, n), gravity_load: DVector::zeros(n) };
        for (j, w) in self.body_circular_frequencies().iter().enumerate() {
            body.stiffness[(2 + j, 2 + j)] = w * w;
            body.damping[(2 + j, 2 + j)] = 2.0 * self.body_damping_ratio * w;
        }
        body.gravity_load[0] = -GRAVITY * self.body_mass().sqrt();
        let mut dof_names: Vec<String> = vec!["bounce_mode".into(), "pitch_mode".into()];
        dof_names.extend((1..=self.n_modes).map(|j| format!("elastic_mode_{j}")));
        dof_names.extend((0..n_ax).map(|i| format!("axle_{i}_unsprung")));
        // A suspension's lever arms are the mass-normalised body modes at its attachment point.
        let v = attach_corners("flexible_truck", dof_names, body, nb, &corners, |i, a| {
            for (k, phi) in self.body_modes_at(self.axle_positions[i]).into_iter().enumerate() {
                a[k] = phi;
            }
        });
        require_positive_axle_loads(&v, p("axle_positions"), &self.axle_positions)?;
        Ok(v)
    }
}

/// The TATA 3516C-EX truck of the eccentric flexible vehicle paper (section 4.2), as printed:
/// l = 12 m, EI = 5.3e6 N m^2, m = 1500 kg/m, wheel masses 800 kg, suspension 3.6e7 N/m and
/// 7.2e4 N s/m, tyres 0.9e7 N/m and 0.7e4 N s/m, front and rear alike; five elastic modes (the
/// paper's largest case).
///
/// Assumptions (not printed in the text; its Figure 4 gives the geometry as a drawing only):
/// the front axle 1.4 m and the rear axle 9.0 m behind the body's front end, and body modal
/// damping 2%.
pub fn tata_3516c() -> FlexibleTruck {
    FlexibleTruck {
        length: 12.0,
        mass_per_length: 1500.0,
        flexural_rigidity: Some(5.3e6),
        n_modes: 5,
        body_damping_ratio: 0.02,
        axle_positions: vec![1.4, 9.0],
        unsprung_masses: vec![800.0, 800.0],
        suspension_stiffness: vec![3.6e7, 3.6e7],
        suspension_damping: vec![7.2e4, 7.2e4],
        tyre_stiffness: vec![0.9e7, 0.9e7],
        tyre_damping: vec![0.7e4, 0.7e4],
    }
}

/// The two-axle validation vehicle of the eccentric flexible vehicle paper (section 4.1, after
/// Deng and Cai), as printed: body mass 2.48e4 kg, pitch inertia 1.72e5 kg m^2, wheel masses
/// 725.4 kg, suspension 7.28e5 / 1.97e6 N/m and 2189.6 / 7181.8 N s/m, tyres 1.97e6 / 4.74e6
/// N/m (front / rear). A rigid body (`n_modes = 0`; no body EI is printed).
///
/// Assumptions: the body is the uniform beam with that mass and inertia (l = sqrt(12 I / M) =
/// 9.121 m); the axles (not printed) 3.0 m before and 1.27 m behind the CG (a 4.27 m
/// wheelbase, the front axle carrying 30% of the weight); no tyre damping (none printed).
pub fn validation_two_axle() -> FlexibleTruck {
    let (m, i): (f64, f64) = (2.48e4, 1.72e5);
    let l = (12.0 * i / m).sqrt();
    FlexibleTruck {
        length: l,
        mass_per_length: m / l,
        flexural_rigidity: None,
        n_modes: 0,
        body_damping_ratio: 0.0,
        axle_positions: vec![0.5 * l - 3.0, 0.5 * l + 1.27],
        unsprung_masses: vec![725.4, 725.4],
        suspension_stiffness: vec![7.28e5, 1.97e6],
        suspension_damping: vec![2189.6, 7181.8],
        tyre_stiffness: vec![1.97e6, 4.74e6],
        tyre_damping: vec![],
    }
}

/// Names of the built-in flexible trucks ([`builtin`]).
pub const BUILTIN_NAMES: [&str; 2] = ["tata_3516c", "validation_two_axle"];

/// A built-in flexible truck by name (see [`BUILTIN_NAMES`]); an unknown name is refused
/// naming `field`.
pub fn builtin(name: &str, field: &str) -> Result<FlexibleTruck> {
    match name {
        "tata_3516c" => Ok(tata_3516c()),
        "validation_two_axle" => Ok(validation_two_axle()),
        _ => Err(CoreError::config(field, name, format!("must be one of: {}", BUILTIN_NAMES.join(", ")))),
    }
}
