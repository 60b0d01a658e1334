//! What several of the core's test files share: the VBI lecture's bridge and road, and a heap
//! counter for the memory tests. Each test file that needs it declares `mod support;` (the
//! Cargo convention for shared integration-test code: a folder with a `mod.rs` is not a test
//! crate of its own). Not every file uses every item, hence the `dead_code` allowance.
#![allow(dead_code)]

pub mod heap;

use vbikit_core::excitation::roads::{Iso8608Spec, Method, Synthesis};
use vbikit_core::excitation::ProfileSpec;
use vbikit_core::simulation::BridgeSpec;
use vbikit_core::structure::BeamSpec;

/// Span [m] of the VBI lecture's simply supported bridge.
pub const LECTURE_SPAN: f64 = 100.0;
/// Its flexural rigidity EI [N m^2].
pub const LECTURE_EI: f64 = 156e9;
/// Its mass per length rho A [kg/m].
pub const LECTURE_RHO_A: f64 = 3000.0;

/// The lecture's 100 m simply supported bridge (EI = 156 GN m^2, rho A = 3000 kg/m) in
/// `n_el` FE elements, every FE DOF, the default structure step.
pub fn lecture_bridge(n_el: usize) -> BridgeSpec {
    BridgeSpec::fe(BeamSpec::uniform_spans(&[LECTURE_SPAN], n_el, LECTURE_EI, LECTURE_RHO_A))
}

/// An ISO 8608 class C road (waviness 2, n0 = 0.1 cycles/m) over [-10, 120] m, 400 harmonics
/// at 0.05 cycles/m spacing by FFT, seed 7: sample `sample` of the ensemble the Monte Carlo
/// tests draw from.
pub fn iso_class_c(sample: u64) -> ProfileSpec {
    iso_class_c_over(-10.0, 130.0, 7, sample)
}

/// [`iso_class_c`] from `x_start` [m] over `length` [m] with the random seed `seed`.
pub fn iso_class_c_over(x_start: f64, length: f64, seed: u64, sample: u64) -> ProfileSpec {
    ProfileSpec::Iso8608(Iso8608Spec {
        class: Some("C".into()),
        gd_n0: None,
        n0: 0.1,
        waviness: 2.0,
        synthesis: Synthesis {
            n_min: None,
            n_max: None,
            n_harmonics: 400,
            spacing: Some(0.05),
            length,
            x_start,
            seed,
            sample,
            method: Method::Fft,
            track: None,
        },
    })
}
