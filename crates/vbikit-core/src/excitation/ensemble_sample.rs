//! Ensemble members of a profile: the same profile drawn as another realisation of its seed
//! (for Monte Carlo runs of a prepared model).

use super::ProfileSpec;

/// `spec` with every random profile (and every random profile inside a sum, wheel or
/// contact patch) drawn as realisation `sample` of its seed.
pub fn with_sample(spec: &ProfileSpec, sample: u64) -> ProfileSpec {
    let mut p = spec.clone();
    set_sample(&mut p, sample);
    p
}

fn set_sample(spec: &mut ProfileSpec, sample: u64) {
    match spec {
        ProfileSpec::Iso8608(s) => s.synthesis.sample = sample,
        ProfileSpec::RailIrregularity(s) => s.synthesis.sample = sample,
        ProfileSpec::DeckRoughness(s) => s.synthesis.sample = sample,
        ProfileSpec::FilteredWhiteNoise(s) => s.sample = sample,
        ProfileSpec::Wheel(s) => {
            s.sample = sample;
            set_sample(&mut s.profile, sample);
        }
        ProfileSpec::ContactPatch(s) => set_sample(&mut s.profile, sample),
        ProfileSpec::Sum { parts } => parts.iter_mut().for_each(|p| set_sample(p, sample)),
        ProfileSpec::Smooth
        | ProfileSpec::Sampled { .. }
        | ProfileSpec::Ramp { .. }
        | ProfileSpec::Step { .. }
        | ProfileSpec::Bump { .. }
        | ProfileSpec::DippedJoint(_) => {}
    }
}
