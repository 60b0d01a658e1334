//! Which structure step an FE bridge run takes (`bridge.structure_step`): the one rule, and
//! the enum of the choice. The spectral step (`spectral_carrier.rs`) applies to beams in
//! bending alone without energy or every-node outputs, and pays on small decks.

use super::fe::FeBeam;
use super::Structure;
use crate::error::{CoreError, Result};

/// Largest free-DOF count for which `structure_step = "auto"` takes the spectral step
/// (measured, README_BENCH.md 2026-12-17 "spectral structure step").
pub const SPECTRAL_MAX_DOF: usize = 40;

/// Which structure step a bridge run uses (`bridge.structure_step`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StructureStep {
    /// The spectral step where it applies and pays (see [`use_spectral`]), else the banded one.
    #[default]
    Auto,
    /// Newmark on the FE DOFs with the banded factor (`NewmarkCarrier`).
    Banded,
    /// Newmark on all modal coordinates (`SpectralCarrier`); refused where it does not apply.
    Spectral,
}

impl StructureStep {
    pub fn is_auto(&self) -> bool {
        *self == StructureStep::Auto
    }
}

/// Why the spectral step does not apply to a run (`None`: it applies).
fn not_applicable(fe: &FeBeam, energy: bool, all_nodes: bool) -> Option<&'static str> {
    // (A bending element's shape has four entries; the spectral step's rows are four wide.)
    if fe.layout().torsion || fe.max_nnz() > 4 {
        Some("is for beams in bending alone (this beam has torsion properties)")
    } else if energy {
        Some("does not record the energy terms (outputs.energy)")
    } else if all_nodes {
        Some("does not record every node (outputs.all_nodes)")
    } else {
        None
    }
}

/// The one rule choosing the structure step of an FE bridge run: `Ok(true)` for the spectral
/// step. `Auto` takes it where it applies and the deck has at most [`SPECTRAL_MAX_DOF`] free
/// DOFs; `Spectral` where it applies (else a `ConfigError` on `bridge.structure_step`).
pub fn use_spectral(choice: StructureStep, fe: &FeBeam, energy: bool, all_nodes: bool) -> Result<bool> {
    let why = not_applicable(fe, energy, all_nodes);
    match choice {
        StructureStep::Banded => Ok(false),
        StructureStep::Auto => Ok(why.is_none() && fe.n_free() <= SPECTRAL_MAX_DOF),
        StructureStep::Spectral => match why {
            None => Ok(true),
            Some(rule) => Err(CoreError::config("bridge.structure_step", "spectral", format!("the spectral structure step {rule}"))),
        },
    }
}
