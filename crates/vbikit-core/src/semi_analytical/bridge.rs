//! The closed-form modes of a simply supported uniform bridge in bending and torsion (the
//! eccentric flexible vehicle paper, eqs 6–9, 21–28), mass-normalised:
//!
//! ```text
//! bending  phi_k(x) = sqrt(2 / (m L)) sin(k pi x / L),    w_k = (k pi / L)^2 sqrt(EI / m)
//! torsion  psi_l(x) = sqrt(2 / (I_b L)) sin(l pi x / L),  w_l = (l pi / L) sqrt(GJ / I_b)
//! ```
//!
//! A deck point at lateral position `y` (positive to the left of +x) moves vertically by
//! `w(x) + y theta(x)`: the twist `theta` is positive when it lifts the left side.
//!
//! Where the modes come from (the bridge spec, as the Newmark path reads it):
//! - `form = modal` with `n_modes`: the lowest `n_modes` closed-form modes of the beam, bending
//!   and, when the beam has torsion properties (`torsional_stiffness` GJ and
//!   `polar_mass_per_length` I_b), torsion alike (the Newmark modal form's "lowest modes of the
//!   whole beam");
//! - `form = bending_torsion_modal`: its `bending_modes` bending and `torsion_modes` torsion
//!   modes (the Newmark path's `structure::torsion::bending_torsion_modes`).
//!
//! Damping: every mode takes the beam's one Rayleigh law projected mode by mode,
//! `2 zeta_i w_i = a0 + a1 w_i^2` (the coefficients the FE beam fits, on its bending modes
//! with torsion), which is what the Newmark modal form's `ModalBeam::damping_ratios` gives
//! bending and torsion modes alike. The deprecated `solver.torsion` table (GJ, I_b, n_T and one
//! modal damping ratio of its own) is still read when the beam has no torsion properties.

use crate::error::{require_non_negative, require_positive, CoreError, Result};
use crate::simulation::{StructureForm, TorsionSpec};
use crate::structure::beam::SupportKind;
use crate::structure::BeamSpec;

/// The bridge in closed-form modal coordinates `[q_1..q_nb, gamma_1..gamma_nT]`.
#[derive(Debug, Clone)]
pub struct ClosedFormBridge {
    pub length: f64,
    pub flexural_rigidity: f64,
    pub mass_per_length: f64,
    pub n_bending: usize,
    pub n_torsion: usize,
    /// w_i^2 [rad^2/s^2] and 2 zeta_i w_i [1/s] of every mode (bending, then torsion).
    pub omega2: Vec<f64>,
    pub two_zeta_omega: Vec<f64>,
    bending_amp: f64,
    torsion_amp: f64,
}

/// Largest number of closed-form modes of one kind.
pub const MAX_MODES: usize = 200;

impl ClosedFormBridge {
    /// Check that `beam` is one uniform span pinned at its two ends and build its modes.
    /// `form` is the bridge's form, `rayleigh` = (a0, a1) of the beam's damping, `alias` the
    /// deprecated `solver.torsion`; `prefix` names the bridge's field path (`bridge`).
    pub fn new(beam: &BeamSpec, form: &StructureForm, rayleigh: (f64, f64), alias: Option<&TorsionSpec>, prefix: &str) -> Result<Self> {
        let rule_ss = "the semi-analytical solver needs one simply supported span: pinned supports at the first and the last node only";
        let last = beam.n_nodes() - 1;
        let mut nodes: Vec<usize> = Vec::new();
        for (s, sup) in beam.supports.iter().enumerate() {
            if !matches!(sup.kind, SupportKind::Pinned) || (sup.node != 0 && sup.node != last) {
                return Err(CoreError::config(format!("{prefix}.beam.supports[{s}]"), format!("{:?} at node {}", sup.kind, sup.node), rule_ss));
            }
            nodes.push(sup.node);
        }
        nodes.sort_unstable();
        nodes.dedup();
        if nodes != [0, last] {
            return Err(CoreError::config(format!("{prefix}.beam.supports"), format!("nodes {nodes:?}"), rule_ss));
        }
        let empty = Vec::new();
        let gj = beam.torsional_stiffness.as_ref().unwrap_or(&empty);
        let ib = beam.polar_mass_per_length.as_ref().unwrap_or(&empty);
        for (name, v) in [
            ("flexural_rigidity", &beam.flexural_rigidity),
            ("mass_per_length", &beam.mass_per_length),
            ("torsional_stiffness", gj),
            ("polar_mass_per_length", ib),
        ] {
            if let Some((e, x)) = v.iter().enumerate().find(|(_, x)| (**x - v[0]).abs() > 1e-12 * v[0].abs()) {
                return Err(CoreError::config(
                    format!("{prefix}.beam.{name}[{e}]"),
                    x,
                    format!("the semi-analytical solver needs a uniform beam (element 0 has {})", v[0]),
                ));
            }
        }
        let (length, ei, m) = (beam.length(), beam.flexural_rigidity[0], beam.mass_per_length[0]);
        let pi = std::f64::consts::PI;
        let bending_w2 = |k: usize| (k as f64 * pi / length).powi(4) * ei / m;
        // The torsion of the beam (GJ, I_b) or of the deprecated alias, with its damping rule
        // (None: the beam's Rayleigh law).
        let torsion: Option<(f64, f64, Option<f64>)> = match (beam.has_torsion(), alias) {
            (true, Some(_)) => {
                return Err(CoreError::config(
                    "solver.torsion",
                    "given",
                    format!("the bridge beam has its own torsion ({prefix}.beam.torsional_stiffness): give the torsion once, on the bridge (solver.torsion is deprecated)"),
                ))
            }
            (true, None) => Some((gj[0], ib[0], None)),
            (false, Some(t)) => {
                require_positive("solver.torsion.torsional_rigidity", t.torsional_rigidity)?;
                require_positive("solver.torsion.polar_inertia", t.polar_inertia)?;
                require_non_negative("solver.torsion.damping_ratio", t.damping_ratio)?;
                if t.damping_ratio >= 1.0 {
                    return Err(CoreError::config("solver.torsion.damping_ratio", t.damping_ratio, "damping ratio must be < 1"));
                }
                if t.n_modes == 0 || t.n_modes > MAX_MODES {
                    return Err(CoreError::config("solver.torsion.n_modes", t.n_modes, format!("must be between 1 and {MAX_MODES}")));
                }
                Some((t.torsional_rigidity, t.polar_inertia, Some(t.damping_ratio)))
            }
            (false, None) => None,
        };
        let torsion_w = |l: usize, (gj, ib): (f64, f64)| l as f64 * pi / length * (gj / ib).sqrt();
        let (n_bending, n_torsion, field) = match (*form, alias) {
            (StructureForm::Modal { n_modes }, Some(t)) => (n_modes, t.n_modes, format!("{prefix}.form.n_modes")),
            (StructureForm::Modal { n_modes }, None) => match torsion {
                // The lowest n_modes of the two increasing sequences together.
                Some((gj, ib, _)) => {
                    let (mut nb, mut nt) = (0, 0);
                    while nb + nt < n_modes.min(2 * MAX_MODES) {
                        if bending_w2(nb + 1) <= torsion_w(nt + 1, (gj, ib)).powi(2) {
                            nb += 1;
                        } else {
                            nt += 1;
                        }
                    }
                    (nb, nt, format!("{prefix}.form.n_modes"))
                }
                None => (n_modes, 0, format!("{prefix}.form.n_modes")),
            },
            (StructureForm::BendingTorsionModal { bending_modes, torsion_modes }, _) => (bending_modes, torsion_modes, format!("{prefix}.form.bending_modes")),
            (StructureForm::Fe, _) => {
                return Err(CoreError::config(
                    format!("{prefix}.form"),
                    "fe",
                    "the semi-analytical solver works on the closed-form modes: give form = modal or bending_torsion_modal (or use solver = newmark)",
                ))
            }
        };
        if n_bending > MAX_MODES || n_torsion > MAX_MODES {
            return Err(CoreError::config(field, n_bending.max(n_torsion), format!("at most {MAX_MODES} closed-form modes of each kind")));
        }
        let mut omega2 = Vec::new();
        let mut two_zeta_omega = Vec::new();
        for k in 1..=n_bending {
            let w2 = bending_w2(k);
            omega2.push(w2);
            two_zeta_omega.push(rayleigh.0 + rayleigh.1 * w2);
        }
        let mut torsion_amp = 0.0;
        if let Some((gj, ib, ratio)) = torsion {
            torsion_amp = (2.0 / (ib * length)).sqrt();
            for l in 1..=n_torsion {
                let w = torsion_w(l, (gj, ib));
                omega2.push(w * w);
                two_zeta_omega.push(match ratio {
                    Some(z) => 2.0 * z * w,
                    None => rayleigh.0 + rayleigh.1 * w * w,
                });
            }
        }
        Ok(ClosedFormBridge {
            length,
            flexural_rigidity: ei,
            mass_per_length: m,
            n_bending,
            n_torsion,
            omega2,
            two_zeta_omega,
            bending_amp: (2.0 / (m * length)).sqrt(),
            torsion_amp,
        })
    }

    pub fn n_modes(&self) -> usize {
        self.n_bending + self.n_torsion
    }

    pub fn on_deck(&self, x: f64) -> bool {
        (0.0..=self.length).contains(&x)
    }

    /// Shape vector of the vertical displacement at the deck point `(x, y)`: `n[i]` and its
    /// x-derivative `dn[i]` (and `ddn[i]`, the second), for every mode; zero off the deck.
    pub fn shape_at(&self, x: f64, y: f64, n: &mut [f64], dn: &mut [f64], ddn: &mut [f64]) {
        let on = self.on_deck(x);
        let pi_l = std::f64::consts::PI / self.length;
        for i in 0..self.n_modes() {
            let (k, amp) = if i < self.n_bending { ((i + 1) as f64, self.bending_amp) } else { ((i - self.n_bending + 1) as f64, self.torsion_amp * y) };
            if !on {
                (n[i], dn[i], ddn[i]) = (0.0, 0.0, 0.0);
                continue;
            }
            let a = k * pi_l;
            let (s, c) = (a * x).sin_cos();
            n[i] = amp * s;
            dn[i] = amp * a * c;
            ddn[i] = -amp * a * a * s;
        }
    }
}
