//! Deterministic profiles: smooth, sampled (cubic spline), ramp, step, bump, and sums.
//!
//! Decisions (each profile returns `[r, dr/dx, d2r/dx2]` in [m, -, 1/m]):
//! - **Sampled**: not-a-knot cubic spline through the samples (MATLAB `spline`, as in the VBI lecture's samples).
//!   Outside the sampled range the profile holds its end value with zero slope; the solver
//!   refuses runs whose wheels leave [`Profile::domain`], so the hold only keeps evaluation
//!   total and well-behaved. The VBI lecture also shifts its profile so that r(0) = 0; that is a
//!   choice of the run (vehicle DOFs are measured from equilibrium on the road as it is at the
//!   start), not of the profile, which returns the samples as given.
//! - **Ramp**: r rises linearly by `height` over `length`: slope `height/length` inside, 0
//!   outside, r'' = 0 everywhere. The two kinks are slope jumps; their impulsive curvature
//!   (a Dirac in r'') is not modelled. At a kink the slope is the right-hand one (slope at
//!   `start` is `height/length`, at `start + length` it is 0).
//! - **Step**: r jumps by `height` at `position` (r = height from `position` on); r' = r'' = 0.
//!   A tyre running over it sees a displacement jump (the jump's impulse is not modelled).
//! - **Bump**: `r = h/2 (1 - cos(2 pi xi))`, `xi = (x - start)/length` on `[start, start + length]`,
//!   with exact derivatives; r and r' are continuous, r'' jumps by `2 pi^2 h / length^2` at
//!   both ends (the cosine bump is C1, not C2).
//! - **Sum**: the sum of its parts (at least one); its domain is the intersection of theirs
//!   (refused if empty).
//! - Analytic shapes (smooth, ramp, step, bump) are defined on the whole real line.
//!
//! Evaluation never allocates (the solver calls it per wheel per step).

use serde::{Deserialize, Serialize};

use super::random::Harmonics;
use super::roads::{Built, DeckRoughnessSpec, FilteredNoiseSpec, Iso8608Spec, RailSpec};
use super::spline::{CubicSpline, SplineCursor};
use super::wheel::{ContactPatchSpec, DippedJointSpec, Wheel, WheelSpec};
use crate::error::{require_finite, require_positive, CoreError};
use crate::Result;

/// A profile as configured. Lengths and elevations in metres; elevation upward positive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ProfileSpec {
    /// r(x) = 0.
    Smooth,
    /// Samples r(x_i) [m] interpolated by a not-a-knot cubic spline (as MATLAB `spline`).
    /// Either `x` (strictly increasing) or `spacing` (with `x_start`) gives the abscissae.
    Sampled {
        /// Elevations r_i [m] (at least 2, finite).
        elevation: Vec<f64>,
        /// Abscissae x_i [m], strictly increasing, one per elevation.
        #[serde(default)]
        x: Option<Vec<f64>>,
        /// Sample spacing [m] > 0: x_i = x_start + i * spacing.
        #[serde(default)]
        spacing: Option<f64>,
        /// First abscissa [m] when `spacing` is given.
        #[serde(default)]
        x_start: f64,
    },
    /// Linear rise of `height` [m] over [start, start + length]; constant after.
    Ramp { start: f64, length: f64, height: f64 },
    /// Jump of `height` [m] at `position` (r' = 0 everywhere: the jump's impulse is not modelled).
    Step { position: f64, height: f64 },
    /// Cosine bump (negative `height`: a pothole) r = h/2 (1 - cos(2 pi (x - start)/length)) on
    /// [start, start + length].
    Bump { start: f64, length: f64, height: f64 },
    /// Sum of profiles.
    Sum { parts: Vec<ProfileSpec> },
    /// ISO 8608 random road (see [`super::roads`], conventions in [`super::psd`]).
    Iso8608(Iso8608Spec),
    /// Rail vertical irregularity (FRA 1-6, German low/high).
    RailIrregularity(RailSpec),
    /// Non-homogeneous bridge-deck roughness (the eccentric flexible vehicle paper: eq 12
    /// random part + eq A.2 parabolic mean); the tag `seed001_deck` is its former name.
    #[serde(alias = "seed001_deck")]
    DeckRoughness(DeckRoughnessSpec),
    /// Filtered white noise (the energy-harvesting suspension paper's road) laid on x = x_start + v t.
    FilteredWhiteNoise(FilteredNoiseSpec),
    /// A wheel's own profile: rail/road + out-of-roundness + flats (see [`super::wheel`]).
    Wheel(WheelSpec),
    /// Moving average of a profile over a tyre contact patch.
    ContactPatch(ContactPatchSpec),
    /// Dipped rail joint.
    DippedJoint(DippedJointSpec),
}

/// A profile ready to evaluate.
#[derive(Debug, Clone)]
pub struct Profile {
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    Smooth,
    Sampled(CubicSpline),
    Ramp {
        start: f64,
        length: f64,
        height: f64,
    },
    Step {
        position: f64,
        height: f64,
    },
    Bump {
        start: f64,
        length: f64,
        height: f64,
    },
    Sum {
        parts: Vec<Profile>,
        domain: (f64, f64),
    },
    Harmonic {
        h: Box<Harmonics>,
        domain: (f64, f64),
    },
    /// A deck's parabolic mean `4 rise / L^2 xi (L - xi)`, `xi = x - start` on [0, L], zero
    /// outside (the deck roughness' eq A.2 beside its exact harmonic sum).
    Parabola {
        start: f64,
        length: f64,
        rise: f64,
    },
    Wheel(Wheel),
    DippedJoint(DippedJointSpec),
}

/// Distance [m] a point at `x` moving along `direction` travels before it enters `[lo, hi]`
/// (0 inside it, infinite when it moves away from it).
pub fn distance_to(x: f64, direction: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        if direction > 0.0 {
            lo - x
        } else {
            f64::INFINITY
        }
    } else if x > hi {
        if direction < 0.0 {
            x - hi
        } else {
            f64::INFINITY
        }
    } else {
        0.0
    }
}

fn built(b: Built, prefix: &str) -> Result<Kind> {
    Ok(match b {
        Built::Sampled { x_start, dx, r } => {
            let xs = (0..r.len()).map(|i| x_start + i as f64 * dx).collect();
            Kind::Sampled(CubicSpline::with_fields(xs, &r, &format!("{prefix}.x"), &format!("{prefix}.elevation"))?)
        }
        Built::Harmonic { h, domain, parabolic_mean: None } => Kind::Harmonic { h: Box::new(h), domain },
        Built::Harmonic { h, domain, parabolic_mean: Some([start, length, rise]) } => Kind::Sum {
            parts: vec![Profile { kind: Kind::Harmonic { h: Box::new(h), domain } }, Profile { kind: Kind::Parabola { start, length, rise } }],
            domain,
        },
    })
}

impl Profile {
    /// Build and validate (`prefix` is the field path, e.g. `profiles[0]`).
    pub fn from_spec(spec: &ProfileSpec, prefix: &str) -> Result<Profile> {
        let f = |name: &str| format!("{prefix}.{name}");
        let kind = match spec {
            ProfileSpec::Smooth => Kind::Smooth,
            ProfileSpec::Sampled { elevation, x, spacing, x_start } => {
                let xs = match (x, spacing) {
                    (Some(x), None) => x.clone(),
                    (None, Some(dx)) => {
                        require_positive(&f("spacing"), *dx)?;
                        require_finite(&f("x_start"), *x_start)?;
                        // x_start + i dx rather than a running sum: no accumulated rounding
                        // over long profiles (MATLAB's colon operator does the same).
                        (0..elevation.len()).map(|i| x_start + i as f64 * dx).collect()
                    }
                    (Some(_), Some(dx)) => return Err(CoreError::config(f("spacing"), dx, "give either x or spacing, not both")),
                    (None, None) => return Err(CoreError::config(f("x"), "missing", "give either x (abscissae) or spacing")),
                };
                if x.is_some() && *x_start != 0.0 {
                    // x_start is only read with spacing; a non-zero value beside x is a mistake.
                    return Err(CoreError::config(f("x_start"), x_start, "x_start applies only with spacing (x gives the abscissae)"));
                }
                Kind::Sampled(CubicSpline::with_fields(xs, elevation, &f("x"), &f("elevation"))?)
            }
            ProfileSpec::Ramp { start, length, height } => {
                require_finite(&f("start"), *start)?;
                require_positive(&f("length"), *length)?;
                require_finite(&f("height"), *height)?;
                Kind::Ramp { start: *start, length: *length, height: *height }
            }
            ProfileSpec::Step { position, height } => {
                require_finite(&f("position"), *position)?;
                require_finite(&f("height"), *height)?;
                Kind::Step { position: *position, height: *height }
            }
            ProfileSpec::Bump { start, length, height } => {
                require_finite(&f("start"), *start)?;
                require_positive(&f("length"), *length)?;
                require_finite(&f("height"), *height)?;
                Kind::Bump { start: *start, length: *length, height: *height }
            }
            ProfileSpec::Sum { parts } => {
                require_parts(parts, prefix)?;
                let parts = parts.iter().enumerate().map(|(i, p)| Profile::from_spec(p, &format!("{prefix}.parts[{i}]"))).collect::<Result<Vec<_>>>()?;
                let domain = sum_domain(parts.iter().map(Profile::domain), prefix)?;
                Kind::Sum { parts, domain }
            }
            ProfileSpec::Iso8608(s) => built(s.build(prefix)?, prefix)?,
            ProfileSpec::RailIrregularity(s) => built(s.build(prefix)?, prefix)?,
            ProfileSpec::DeckRoughness(s) => built(s.build(prefix)?, prefix)?,
            ProfileSpec::FilteredWhiteNoise(s) => built(s.build(prefix)?, prefix)?,
            ProfileSpec::Wheel(s) => Kind::Wheel(Wheel::from_spec(s, prefix)?),
            ProfileSpec::ContactPatch(s) => Kind::Sampled(super::wheel::contact_patch(s, prefix)?),
            ProfileSpec::DippedJoint(s) => {
                s.validate(prefix)?;
                Kind::DippedJoint(*s)
            }
        };
        Ok(Profile { kind })
    }

    /// The rules of `spec` on its own (the field paths of [`Profile::from_spec`]), without
    /// synthesising a random profile or smoothing a contact patch: what a configuration object
    /// checks when it is made. Left to building, where the extents are at hand: a sum's
    /// overlap of its parts and a patch's fit in the profile it smooths. The memory claims
    /// are made as when building (run it in [`crate::validate::rules_only`] to leave memory
    /// to the run's limit).
    pub fn check(spec: &ProfileSpec, prefix: &str) -> Result<()> {
        match spec {
            ProfileSpec::Iso8608(s) => s.check(prefix),
            ProfileSpec::RailIrregularity(s) => s.check(prefix),
            ProfileSpec::DeckRoughness(s) => s.check(prefix),
            ProfileSpec::FilteredWhiteNoise(s) => s.check(prefix),
            ProfileSpec::Sum { parts } => {
                require_parts(parts, prefix)?;
                parts.iter().enumerate().try_for_each(|(i, p)| Profile::check(p, &format!("{prefix}.parts[{i}]")))
            }
            ProfileSpec::Wheel(s) => {
                Profile::check(&s.profile, &format!("{prefix}.profile"))?;
                s.check_wheel(prefix)
            }
            ProfileSpec::ContactPatch(s) => {
                Profile::check(&s.profile, &format!("{prefix}.profile"))?;
                s.check_patch(prefix)
            }
            // Cheap to build (a sampled profile's spline is O(n)): their rules are those of
            // building them.
            ProfileSpec::Smooth
            | ProfileSpec::Sampled { .. }
            | ProfileSpec::Ramp { .. }
            | ProfileSpec::Step { .. }
            | ProfileSpec::Bump { .. }
            | ProfileSpec::DippedJoint(_) => Profile::from_spec(spec, prefix).map(|_| ()),
        }
    }

    /// `[r, dr/dx, d2r/dx2]` at `x` [m, -, 1/m].
    // Inline for the smooth road (a wheel on the approach or on a smooth deck: no call);
    // every other shape out of line.
    #[inline]
    pub fn eval(&self, x: f64) -> [f64; 3] {
        match &self.kind {
            Kind::Smooth => [0.0; 3],
            _ => self.eval_shaped(x),
        }
    }

    /// [`Profile::eval`] for a point that moves a little between calls (a wheel, step after
    /// step), through `cursor` (start with `SplineCursor::default()`, keep one per point and
    /// profile): on a sampled profile the spline's interval of the last call, so that a call
    /// inside it is a range test and the cubic, inline; a call outside it searches from it
    /// and moves the cursor. The same bits as `eval` ([`CubicSpline::eval_clamped_from`]);
    /// every other shape is `eval` (its cursor stays empty).
    #[inline(always)]
    pub fn eval_from(&self, x: f64, cursor: &mut SplineCursor) -> [f64; 3] {
        // Only a sampled profile fills a cursor.
        if let Some(r) = cursor.eval(x) {
            return r;
        }
        match &self.kind {
            Kind::Smooth => [0.0; 3],
            Kind::Sampled(s) => s.eval_clamped_from(x, cursor),
            _ => self.eval_shaped(x),
        }
    }

    #[inline(never)]
    fn eval_shaped(&self, x: f64) -> [f64; 3] {
        match &self.kind {
            Kind::Smooth => [0.0; 3],
            Kind::Sampled(s) => s.eval_clamped(x),
            Kind::Ramp { start, length, height } => {
                if x < *start {
                    [0.0; 3]
                } else if x < start + length {
                    let slope = height / length;
                    [slope * (x - start), slope, 0.0]
                } else {
                    [*height, 0.0, 0.0]
                }
            }
            Kind::Step { position, height } => [if x < *position { 0.0 } else { *height }, 0.0, 0.0],
            Kind::Bump { start, length, height } => {
                let xi = (x - start) / length;
                if (0.0..=1.0).contains(&xi) {
                    let k = 2.0 * std::f64::consts::PI / length;
                    let (s, c) = (k * (x - start)).sin_cos();
                    [0.5 * height * (1.0 - c), 0.5 * height * k * s, 0.5 * height * k * k * c]
                } else {
                    [0.0; 3]
                }
            }
            Kind::Sum { parts, .. } => parts.iter().fold([0.0; 3], |acc, p| {
                let r = p.eval(x);
                [acc[0] + r[0], acc[1] + r[1], acc[2] + r[2]]
            }),
            Kind::Harmonic { h, .. } => h.eval(x),
            Kind::Parabola { start, length, rise } => {
                let xi = x - start;
                if (0.0..=*length).contains(&xi) {
                    let c = 4.0 * rise / (length * length);
                    [c * xi * (length - xi), c * (length - 2.0 * xi), -2.0 * c]
                } else {
                    [0.0; 3]
                }
            }
            Kind::Wheel(w) => w.eval(x),
            Kind::DippedJoint(j) => j.eval(x),
        }
    }

    /// The harmonic sums the profile holds (itself, or parts of a sum): the exact harmonic
    /// synthesis (`method = "harmonic_exact"`), whose every part is `amp cos(2 pi freq (x -
    /// x_ref) + phase)`. Empty for every other profile (sampled, analytic shapes, wheels).
    /// The semi-analytical solver integrates these parts in closed form.
    pub fn harmonic_parts(&self) -> Vec<&Harmonics> {
        match &self.kind {
            Kind::Harmonic { h, .. } => vec![h],
            Kind::Sum { parts, .. } => parts.iter().flat_map(Profile::harmonic_parts).collect(),
            _ => vec![],
        }
    }

    /// How far [m] a point at `x` can move along `direction` (+1 or -1) over road that is
    /// flat: every elevation equal to the one at `x`, slope and curvature zero (the smooth
    /// road: infinite; a ramp, step, bump or parabola: up to where it starts). A lower
    /// bound: 0 for shapes that do not say (sampled, harmonic, wheel and joint profiles).
    pub fn flat_distance(&self, x: f64, direction: f64) -> f64 {
        match &self.kind {
            Kind::Smooth => f64::INFINITY,
            Kind::Ramp { start, length, .. } | Kind::Bump { start, length, .. } | Kind::Parabola { start, length, .. } => {
                distance_to(x, direction, *start, start + length)
            }
            Kind::Step { position, .. } => distance_to(x, direction, *position, *position),
            Kind::Sum { parts, .. } => parts.iter().map(|p| p.flat_distance(x, direction)).fold(f64::INFINITY, f64::min),
            _ => 0.0,
        }
    }

    /// [`Profile::eval`] without the parts [`Profile::harmonic_parts`] lists.
    pub fn eval_without_harmonics(&self, x: f64) -> [f64; 3] {
        match &self.kind {
            Kind::Harmonic { .. } => [0.0; 3],
            Kind::Sum { parts, .. } => parts.iter().fold([0.0; 3], |acc, p| {
                let r = p.eval_without_harmonics(x);
                [acc[0] + r[0], acc[1] + r[1], acc[2] + r[2]]
            }),
            _ => self.eval(x),
        }
    }

    /// The samples of a sampled profile (knots, values), e.g. to plot or analyse a
    /// synthesised road; `None` for analytic profiles.
    pub fn samples(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        match &self.kind {
            Kind::Sampled(s) => Some(s.knots()),
            _ => None,
        }
    }

    /// The x-range on which the profile is defined (infinite for analytic shapes).
    pub fn domain(&self) -> (f64, f64) {
        match &self.kind {
            Kind::Sampled(s) => s.domain(),
            Kind::Sum { domain, .. } => *domain,
            Kind::Harmonic { domain, .. } => *domain,
            Kind::Wheel(w) => w.domain(),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }
}

/// The domain [m] of a sum: the intersection of its parts' (refused if empty).
fn sum_domain(parts: impl Iterator<Item = (f64, f64)>, prefix: &str) -> Result<(f64, f64)> {
    let domain = parts.fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), (c, d)| (a.max(c), b.min(d)));
    if domain.0 > domain.1 {
        return Err(CoreError::config(
            format!("{prefix}.parts"),
            format!("domains intersect in [{}, {}]", domain.0, domain.1),
            "the sampled parts must overlap",
        ));
    }
    Ok(domain)
}

/// A sum has at least one part.
fn require_parts(parts: &[ProfileSpec], prefix: &str) -> Result<()> {
    if parts.is_empty() {
        return Err(CoreError::config(format!("{prefix}.parts"), "[]", "a sum needs at least one profile"));
    }
    Ok(())
}
