//! Per-wheel profiles: wheel out-of-roundness and flats on top of a rail/road profile, and
//! contact-patch smoothing; plus the dipped rail joint.
//!
//! **Wheel irregularity as a profile** (no solver change): the vehicle-track-soil paper writes the kinematic input
//! of a wheel as rail irregularity + wheel irregularity (x_N). A wheel of radius
//! `R(phi) = R0 + dR(phi)` rolling without slip has turned `phi = (x - x_ref)/R0` after the
//! rolled distance `x - x_ref`; its centre rises by `dR` at the contact, so the profile the wheel
//! sees is `r(x) = rail(x) + dR((x - x_ref)/R0)`, with eq 19 `dR(phi) = sum_k r_k sin(k phi + phi_0k)`
//! (phases given, or uniform from (seed, sample)). Give each wheel its own profile index
//! (`wheel_profiles`) whose `profile` is the shared rail: the rail part stays common, the
//! wheel part is the wheel's own. Order k excites the frequency `k v / (2 pi R0)`.
//!
//! **Wheel flat** of length L on radius R0: depth `d = L^2 / (16 R0)` (the usual wheel-flat relation),
//! haversine dip `-(d/2)(1 - cos(2 pi xi / L))` for the arc position xi in [0, L] of the flat,
//! repeated every wheel turn (circumference 2 pi R0). The dip is the flat's surface, not the
//! wheel-centre trajectory (which would be smoother).
//!
//! **Contact patch**: the profile a tyre sees is the moving average of the inner profile over
//! the patch length `a`: `r_a(x) = (1/a) int_{x-a/2}^{x+a/2} r`. Built once by sampling the inner
//! profile every `spacing`, integrating it (trapezoid), and splining the averages; the
//! domain shrinks by a/2 at both ends.
//!
//! **Dipped joint** at `position`: two straight ramps of length L/2 each meeting at depth
//! `depth` under the joint (piecewise linear, r'' = 0; the kink impulses are not modelled,
//! as for `ramp`).

use serde::{Deserialize, Serialize};

use super::profile::{Profile, ProfileSpec};
use super::random;
use super::spline::CubicSpline;
use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};

/// A wheel flat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlatSpec {
    /// Flat length [m] > 0 (chord), < the circumference.
    pub length: f64,
    /// Wheel angle at which the flat starts [rad] (phi = 0 at x = x_ref).
    #[serde(default)]
    pub angle: f64,
}

/// A wheel's own profile: `profile` (rail/road under the wheel) + out-of-roundness + flats.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelSpec {
    /// The rail or road under the wheel (default smooth).
    #[serde(default = "smooth_box")]
    pub profile: Box<ProfileSpec>,
    /// Nominal wheel radius R0 [m] > 0.
    pub radius: f64,
    /// Harmonic orders k >= 1.
    #[serde(default)]
    pub orders: Vec<u32>,
    /// Radius amplitudes r_k [m], one per order.
    #[serde(default)]
    pub amplitudes: Vec<f64>,
    /// Phases phi_0k [rad], one per order; default uniform from (seed, sample).
    #[serde(default)]
    pub phases: Option<Vec<f64>>,
    #[serde(default)]
    pub flats: Vec<FlatSpec>,
    /// Position [m] at which the wheel angle is 0.
    #[serde(default)]
    pub x_ref: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub sample: u64,
}

fn smooth_box() -> Box<ProfileSpec> {
    Box::new(ProfileSpec::Smooth)
}

#[derive(Debug, Clone)]
pub struct Wheel {
    base: Box<Profile>,
    radius: f64,
    x_ref: f64,
    orders: Vec<f64>,
    amp: Vec<f64>,
    phase: Vec<f64>,
    /// (start angle [rad], length [m], depth [m]).
    flats: Vec<(f64, f64, f64)>,
}

impl WheelSpec {
    /// The wheel's own rules (radius, orders with their amplitudes and phases, flats), its
    /// base profile aside (checked first by the caller: [`Wheel::from_spec`],
    /// [`Profile::check`]).
    pub fn check_wheel(&self, prefix: &str) -> Result<()> {
        let f = |n: &str| format!("{prefix}.{n}");
        require_positive(&f("radius"), self.radius)?;
        require_finite(&f("x_ref"), self.x_ref)?;
        if self.amplitudes.len() != self.orders.len() {
            return Err(CoreError::config(
                f("amplitudes"),
                format!("{} values", self.amplitudes.len()),
                format!("needs one amplitude per order ({})", self.orders.len()),
            ));
        }
        for (i, &k) in self.orders.iter().enumerate() {
            if k == 0 {
                return Err(CoreError::config(format!("{prefix}.orders[{i}]"), k, "must be >= 1"));
            }
            require_finite(&format!("{prefix}.amplitudes[{i}]"), self.amplitudes[i])?;
        }
        if let Some(p) = &self.phases {
            if p.len() != self.orders.len() {
                return Err(CoreError::config(f("phases"), format!("{} values", p.len()), format!("needs one phase per order ({})", self.orders.len())));
            }
            for (i, v) in p.iter().enumerate() {
                require_finite(&format!("{prefix}.phases[{i}]"), *v)?;
            }
        }
        let circ = 2.0 * std::f64::consts::PI * self.radius;
        for (i, fl) in self.flats.iter().enumerate() {
            require_positive(&format!("{prefix}.flats[{i}].length"), fl.length)?;
            require_finite(&format!("{prefix}.flats[{i}].angle"), fl.angle)?;
            if fl.length >= circ {
                return Err(CoreError::config(format!("{prefix}.flats[{i}].length"), fl.length, format!("must be < the circumference {circ} m")));
            }
        }
        Ok(())
    }
}

impl Wheel {
    pub fn from_spec(s: &WheelSpec, prefix: &str) -> Result<Wheel> {
        let base = Box::new(Profile::from_spec(&s.profile, &format!("{prefix}.profile"))?);
        s.check_wheel(prefix)?;
        let phase = match &s.phases {
            Some(p) => p.clone(),
            None => random::phases(s.seed, s.sample, random::STREAM_WHEEL, s.orders.len()),
        };
        let flats = s.flats.iter().map(|fl| (fl.angle, fl.length, fl.length * fl.length / (16.0 * s.radius))).collect();
        Ok(Wheel { base, radius: s.radius, x_ref: s.x_ref, orders: s.orders.iter().map(|&k| k as f64).collect(), amp: s.amplitudes.clone(), phase, flats })
    }

    pub fn eval(&self, x: f64) -> [f64; 3] {
        let mut out = self.base.eval(x);
        let r = self.radius;
        let phi = (x - self.x_ref) / r;
        for i in 0..self.orders.len() {
            // d/dx of sin(k phi + p) = (k/R) cos(...)
            let k = self.orders[i];
            let (s, c) = (k * phi + self.phase[i]).sin_cos();
            let a = self.amp[i];
            out[0] += a * s;
            out[1] += a * (k / r) * c;
            out[2] -= a * (k / r) * (k / r) * s;
        }
        let tau = 2.0 * std::f64::consts::PI;
        for &(angle, len, depth) in &self.flats {
            let xi = r * (phi - angle).rem_euclid(tau);
            if xi <= len {
                let q = tau / len;
                let (s, c) = (q * xi).sin_cos();
                out[0] -= 0.5 * depth * (1.0 - c);
                out[1] -= 0.5 * depth * q * s;
                out[2] -= 0.5 * depth * q * q * c;
            }
        }
        out
    }

    pub fn domain(&self) -> (f64, f64) {
        self.base.domain()
    }
}

fn default_patch_spacing() -> f64 {
    0.005
}

/// Contact-patch smoothing of `profile` over `length` [m].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactPatchSpec {
    pub profile: Box<ProfileSpec>,
    /// Patch length a [m] > 0.
    pub length: f64,
    /// Resampling step [m] (default 5 mm; must be <= length / 4).
    #[serde(default = "default_patch_spacing")]
    pub spacing: f64,
}

/// Memory estimate [bytes] per point of the smoothing grid: inner samples, running integral,
/// abscissae, averages and the spline built on them (about thirteen f64).
pub const PATCH_BYTES_PER_POINT: f64 = 104.0;

/// The smoothing grid of a contact patch: windows of `m` steps of `h` [m], `n` points on the
/// inner profile's domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchGrid {
    pub m: usize,
    pub n: usize,
    pub h: f64,
}

impl ContactPatchSpec {
    /// The patch's own rules (its inner profile aside).
    pub fn check_patch(&self, prefix: &str) -> Result<()> {
        let f = |n: &str| format!("{prefix}.{n}");
        require_positive(&f("length"), self.length)?;
        require_positive(&f("spacing"), self.spacing)?;
        if self.spacing > self.length / 4.0 {
            return Err(CoreError::config(f("spacing"), self.spacing, format!("must be <= length / 4 = {}", self.length / 4.0)));
        }
        Ok(())
    }

    /// The patch's rules on an inner profile of `domain` [m] (the patch's own, then its fit
    /// in the inner profile's extent, and the memory claim): the smoothing grid.
    pub fn grid(&self, domain: (f64, f64), prefix: &str) -> Result<PatchGrid> {
        let f = |n: &str| format!("{prefix}.{n}");
        self.check_patch(prefix)?;
        let (d0, d1) = domain;
        if !(d0.is_finite() && d1.is_finite()) {
            return Err(CoreError::config(
                f("profile"),
                "unbounded",
                "contact-patch smoothing needs a profile of finite extent (a sampled or random one, or a sum with one)",
            ));
        }
        // Averages over windows of m = length/spacing steps (rounded) on the inner grid. Sizes
        // are compared in f64 before any cast: a patch of 1e20 m must be refused, not wrap.
        let m_f = (self.length / self.spacing).round();
        let h = self.length / m_f;
        let n_f = ((d1 - d0) / h).floor() + 1.0;
        if n_f.is_nan() || n_f <= m_f + 4.0 {
            return Err(CoreError::config(
                f("length"),
                self.length,
                format!("the profile is too short for this patch: the patch must be shorter than the profile's extent ({} m) by 4 spacings", d1 - d0),
            ));
        }
        crate::validate::claim(
            &f("spacing"),
            self.spacing,
            &format!("contact-patch smoothing on {n_f:.4e} points (profile extent / spacing)"),
            PATCH_BYTES_PER_POINT * n_f,
        )?;
        Ok(PatchGrid { m: m_f as usize, n: n_f as usize, h })
    }
}

/// Build the smoothed profile as a spline.
pub fn contact_patch(s: &ContactPatchSpec, prefix: &str) -> Result<CubicSpline> {
    let f = |n: &str| format!("{prefix}.{n}");
    let inner = Profile::from_spec(&s.profile, &f("profile"))?;
    let (d0, _) = inner.domain();
    let PatchGrid { m, n, h } = s.grid(inner.domain(), prefix)?;
    let mut r: Vec<f64> = Vec::new();
    crate::error::try_reserve(&mut r, n, &f("spacing"))?;
    for j in 0..n {
        if j % 65_536 == 0 {
            crate::interrupt::check()?;
        }
        r.push(inner.eval(d0 + j as f64 * h)[0]);
    }
    let mut cum = vec![0.0; n];
    for j in 1..n {
        cum[j] = cum[j - 1] + 0.5 * h * (r[j] + r[j - 1]);
    }
    let xs: Vec<f64> = (0..n - m).map(|j| d0 + (j as f64 + m as f64 / 2.0) * h).collect();
    let avg: Vec<f64> = (0..n - m).map(|j| (cum[j + m] - cum[j]) / s.length).collect();
    CubicSpline::with_fields(xs, &avg, &f("x"), &f("profile"))
}

/// Dipped rail joint: depth [m] >= 0 under `position` [m], over `length` [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DippedJointSpec {
    pub position: f64,
    pub depth: f64,
    pub length: f64,
}

impl DippedJointSpec {
    pub fn validate(&self, prefix: &str) -> Result<()> {
        require_finite(&format!("{prefix}.position"), self.position)?;
        require_non_negative(&format!("{prefix}.depth"), self.depth)?;
        require_positive(&format!("{prefix}.length"), self.length)
    }

    pub fn eval(&self, x: f64) -> [f64; 3] {
        let half = self.length / 2.0;
        let u = x - self.position;
        if u.abs() >= half {
            return [0.0; 3];
        }
        let slope = self.depth / half;
        [-self.depth * (1.0 - u.abs() / half), if u < 0.0 { -slope } else { slope }, 0.0]
    }
}
