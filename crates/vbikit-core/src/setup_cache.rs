//! The modal analysis of the spectral structure step, kept per process for the beams last
//! prepared ([`spectral_modes`]): the part of a small model's set-up that costs the most
//! (every mode of the FE pencil, each checked, and `A^-1`'s element blocks: ~3.2 M
//! instructions of the 3.8 M a 40-DOF `prepare` took), the same for every call on the same
//! beam and time step.
//!
//! Decisions:
//! - The key is everything [`SpectralModes::new`] reads: the beam's spec, which fixes the FE
//!   model built from it (`FeBeam::new(&spec.bridge.beam, ..)`), exactly, by its `Debug`
//!   text (Rust prints every `f64` in its shortest round-trip form, so equal text means equal
//!   bits, `-0.0` and `0.0` apart), and the bits of the two Newmark coefficients the step
//!   constants use (`gamma dt`, `beta dt^2`). A hit returns the very modes a fresh
//!   computation would give (the computation is deterministic): results stay bit for bit.
//! - A few entries (LRU, [`CAPACITY`]): a spectral model has at most
//!   `spectral_carrier::SPECTRAL_MAX_DOF` DOFs, so an entry is at most ~0.1 MB. A sweep over
//!   speeds or vehicles on one bridge, or a benchmark repeating one call, hits; a sweep over
//!   bridges recomputes as before.
//! - Computed outside the lock (two threads preparing the same beam may both compute it, and
//!   get equal modes); a failed analysis is not kept (its error is returned each time).

use std::sync::{Arc, Mutex};

use crate::error::Result;
use crate::integrate::Newmark;
use crate::structure::fe::FeBeam;
use crate::structure::{BeamSpec, SpectralModes};

/// Entries kept (most recently used last).
pub const CAPACITY: usize = 8;

type Key = (String, u64, u64);

static MODES: Mutex<Vec<(Key, Arc<SpectralModes>)>> = Mutex::new(Vec::new());

/// The spectral modes of `fe` (built from `beam`) with the step constants of `newmark`: the
/// kept ones when this beam and step were prepared recently, else computed and kept.
pub fn spectral_modes(beam: &BeamSpec, fe: &FeBeam, newmark: &Newmark) -> Result<Arc<SpectralModes>> {
    let key: Key = (format!("{beam:?}"), newmark.c_coef().to_bits(), newmark.k_coef().to_bits());
    {
        let mut kept = MODES.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(i) = kept.iter().position(|(k, _)| *k == key) {
            let entry = kept.remove(i);
            let modes = entry.1.clone();
            kept.push(entry);
            return Ok(modes);
        }
    }
    let modes = Arc::new(SpectralModes::new(fe, newmark)?);
    let mut kept = MODES.lock().unwrap_or_else(|p| p.into_inner());
    if !kept.iter().any(|(k, _)| *k == key) {
        if kept.len() >= CAPACITY {
            kept.remove(0);
        }
        kept.push((key, modes.clone()));
    }
    Ok(modes)
}

/// Forget every kept analysis (tests, and a caller that wants the memory back).
pub fn clear() {
    MODES.lock().unwrap_or_else(|p| p.into_inner()).clear();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beam(ei: f64) -> BeamSpec {
        BeamSpec::uniform_spans(&[100.0], 20, ei, 3000.0)
    }

    #[test]
    fn a_kept_analysis_is_the_fresh_one_bit_for_bit() {
        let nm = Newmark::new(0.5, 0.25, 1e-3, "scheme").unwrap();
        let b = beam(156e9);
        let fe = FeBeam::new(&b, "bridge.beam").unwrap();
        let first = spectral_modes(&b, &fe, &nm).unwrap();
        let again = spectral_modes(&b, &fe, &nm).unwrap();
        assert!(Arc::ptr_eq(&first, &again), "the second call is served from the cache");
        let fresh = SpectralModes::new(&fe, &nm).unwrap();
        assert_eq!(format!("{fresh:?}"), format!("{:?}", *again));
        // Another EI (one ulp), another time step: other entries.
        let b2 = beam(f64::from_bits(156e9f64.to_bits() + 1));
        let fe2 = FeBeam::new(&b2, "bridge.beam").unwrap();
        assert!(!Arc::ptr_eq(&first, &spectral_modes(&b2, &fe2, &nm).unwrap()));
        let nm2 = Newmark::new(0.5, 0.25, 2e-3, "scheme").unwrap();
        assert!(!Arc::ptr_eq(&first, &spectral_modes(&b, &fe, &nm2).unwrap()));
    }
}
