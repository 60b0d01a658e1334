//! The samples of a synthesised profile (for plots, spectra and class fits): one grid, the
//! one a run interpolates, so what a user analyses is what the wheels roll over.
//!
//! A gridded random profile (the harmonic method on its default or given grid, the FFT, the
//! filtered white noise) returns the knots and values of the very spline the solver
//! evaluates ([`Profile::samples`]). The exact harmonic sum has no grid of its own: it is
//! shown on the grid the gridded harmonic method of the same parameters would use (its
//! default spacing, `roads::default_spacing`), with the exact sum's values there.

use super::profile::{Profile, ProfileSpec};
use super::roads::Method;
use crate::error::{CoreError, Result};

/// `(x [m], r [m])`: the grid and elevations of a synthesised profile (see the module doc).
/// A profile that is neither sampled nor a random one is refused on `prefix`.
pub fn synthesis_samples(spec: &ProfileSpec, prefix: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let profile = Profile::from_spec(spec, prefix)?;
    if let Some(knots) = profile.samples() {
        return Ok(knots);
    }
    let mut gridded = spec.clone();
    let synthesis = match &mut gridded {
        ProfileSpec::Iso8608(s) => &mut s.synthesis,
        ProfileSpec::RailIrregularity(s) => &mut s.synthesis,
        ProfileSpec::DeckRoughness(s) => &mut s.synthesis,
        _ => return Err(CoreError::config(prefix, "analytic", "has no samples: only sampled and random profiles have a grid")),
    };
    synthesis.method = Method::Harmonic;
    let (x, _) =
        Profile::from_spec(&gridded, prefix)?.samples().ok_or_else(|| CoreError::config(prefix, "analytic", "the gridded harmonic method built no grid"))?;
    let r = x.iter().map(|&xi| profile.eval(xi)[0]).collect();
    Ok((x, r))
}
