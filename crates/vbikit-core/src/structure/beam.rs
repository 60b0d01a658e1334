//! The beam as the user describes it: nodes, element properties, supports, damping.

use serde::{Deserialize, Serialize};

use crate::error::{require_non_negative, require_positive, CoreError, Result};

/// How a node is held.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SupportKind {
    /// w = 0, rotation free.
    Pinned,
    /// w = 0 and theta = 0.
    Fixed,
    /// Vertical spring to ground [N/m].
    VerticalSpring { stiffness: f64 },
    /// Rotational spring to ground [N m/rad].
    RotationalSpring { stiffness: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Support {
    /// Node index (0-based).
    pub node: usize,
    #[serde(flatten)]
    pub kind: SupportKind,
}

/// Structural damping of the beam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Damping {
    #[default]
    None,
    /// Rayleigh damping fitted to two (mode number (1-based), damping ratio) pairs.
    Rayleigh { modes: [usize; 2], ratios: [f64; 2] },
    /// Rayleigh damping from its coefficients: C = mass_coefficient M + stiffness_coefficient K.
    RayleighCoefficients { mass_coefficient: f64, stiffness_coefficient: f64 },
}

/// A multi-span Euler–Bernoulli beam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeamSpec {
    /// Node coordinates [m], strictly increasing, the first at x = 0.
    pub node_x: Vec<f64>,
    /// Flexural rigidity EI of each element [N m^2] (len = nodes - 1).
    pub flexural_rigidity: Vec<f64>,
    /// Mass per unit length rho A of each element [kg/m] (len = nodes - 1).
    pub mass_per_length: Vec<f64>,
    pub supports: Vec<Support>,
    /// Rayleigh damping of the whole beam. With torsion, `C = a0 M + a1 K` damps the twist
    /// too (one Rayleigh law for the whole structure, see `torsion.rs`); fitted mode numbers
    /// count the bending modes.
    #[serde(default)]
    pub damping: Damping,
    /// St Venant torsional rigidity GJ of each element [N m^2] (len = nodes - 1). Given with
    /// `polar_mass_per_length`, every node gets a twist DOF (`torsion.rs`); absent: bending only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsional_stiffness: Option<Vec<f64>>,
    /// Polar mass moment of inertia per length I_b of each element [kg m^2/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polar_mass_per_length: Option<Vec<f64>>,
}

impl BeamSpec {
    /// Uniform beam over consecutive spans [m], `elements_per_span` elements each, pinned at
    /// every span end (a simply supported or continuous beam).
    pub fn uniform_spans(spans: &[f64], elements_per_span: usize, flexural_rigidity: f64, mass_per_length: f64) -> Self {
        let mut node_x = vec![0.0];
        let mut supports = vec![Support { node: 0, kind: SupportKind::Pinned }];
        let mut x0 = 0.0;
        for &span in spans {
            for e in 1..=elements_per_span {
                node_x.push(x0 + span * e as f64 / elements_per_span as f64);
            }
            x0 += span;
            supports.push(Support { node: node_x.len() - 1, kind: SupportKind::Pinned });
        }
        let n_el = node_x.len() - 1;
        BeamSpec {
            node_x,
            flexural_rigidity: vec![flexural_rigidity; n_el],
            mass_per_length: vec![mass_per_length; n_el],
            supports,
            damping: Damping::None,
            torsional_stiffness: None,
            polar_mass_per_length: None,
        }
    }

    pub fn n_nodes(&self) -> usize {
        self.node_x.len()
    }
    pub fn n_elements(&self) -> usize {
        self.node_x.len().saturating_sub(1)
    }
    pub fn length(&self) -> f64 {
        *self.node_x.last().unwrap_or(&0.0)
    }
    /// Does the beam carry a twist DOF per node (torsional rigidity and polar mass given)?
    pub fn has_torsion(&self) -> bool {
        self.torsional_stiffness.is_some() || self.polar_mass_per_length.is_some()
    }
    /// The same beam without its torsion properties (its bending part).
    pub fn bending_part(&self) -> BeamSpec {
        BeamSpec { torsional_stiffness: None, polar_mass_per_length: None, ..self.clone() }
    }

    /// Refuse anything that cannot be assembled into a stable, positive definite beam.
    /// `prefix` is the field path of this beam in the user's configuration (e.g. `bridge`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let n = self.node_x.len();
        if n < 2 {
            return Err(CoreError::config(format!("{prefix}.node_x"), n, "needs at least 2 nodes (1 element)"));
        }
        if self.node_x[0] != 0.0 {
            return Err(CoreError::config(format!("{prefix}.node_x[0]"), self.node_x[0], "the deck starts at x = 0"));
        }
        for i in 1..n {
            let l = self.node_x[i] - self.node_x[i - 1];
            if !(l.is_finite() && l > 0.0) {
                return Err(CoreError::config(
                    format!("{prefix}.node_x[{i}]"),
                    self.node_x[i],
                    "node coordinates must be finite and strictly increasing (element length > 0)",
                ));
            }
        }
        let n_el = n - 1;
        for (name, v) in [("flexural_rigidity", &self.flexural_rigidity), ("mass_per_length", &self.mass_per_length)] {
            if v.len() != n_el {
                return Err(CoreError::config(format!("{prefix}.{name}"), format!("{} values", v.len()), format!("needs one value per element ({n_el})")));
            }
            for (e, &x) in v.iter().enumerate() {
                // The field's name is formatted only for the error (one string per element
                // was the largest share of a small model's validation).
                if !(x.is_finite() && x > 0.0) {
                    require_positive(&format!("{prefix}.{name}[{e}]"), x)?;
                }
            }
        }
        for (s, sup) in self.supports.iter().enumerate() {
            if sup.node >= n {
                return Err(CoreError::config(format!("{prefix}.supports[{s}].node"), sup.node, format!("support is off the beam: node index must be < {n}")));
            }
            match sup.kind {
                SupportKind::VerticalSpring { stiffness } | SupportKind::RotationalSpring { stiffness } => {
                    require_positive(&format!("{prefix}.supports[{s}].stiffness"), stiffness)?
                }
                _ => {}
            }
        }
        self.check_not_mechanism(prefix)?;
        super::torsion::validate_torsion(self, prefix)?;
        match &self.damping {
            Damping::None => {}
            Damping::Rayleigh { modes, ratios } => {
                for k in 0..2 {
                    if modes[k] == 0 {
                        return Err(CoreError::config(format!("{prefix}.damping.modes[{k}]"), modes[k], "mode numbers start at 1"));
                    }
                    require_non_negative(&format!("{prefix}.damping.ratios[{k}]"), ratios[k])?;
                    if ratios[k] >= 1.0 {
                        return Err(CoreError::config(format!("{prefix}.damping.ratios[{k}]"), ratios[k], "damping ratio must be < 1"));
                    }
                }
                if modes[0] == modes[1] {
                    return Err(CoreError::config(format!("{prefix}.damping.modes"), format!("{modes:?}"), "two different modes are needed"));
                }
            }
            Damping::RayleighCoefficients { mass_coefficient, stiffness_coefficient } => {
                require_non_negative(&format!("{prefix}.damping.mass_coefficient"), *mass_coefficient)?;
                require_non_negative(&format!("{prefix}.damping.stiffness_coefficient"), *stiffness_coefficient)?;
            }
        }
        Ok(())
    }

    /// A beam (no internal hinges) has two rigid-body modes, w = a + b x. The supports must
    /// restrain both: the restraint rows [1, x_i] (vertical) and [0, 1] (rotation) must have
    /// rank 2. Anything else is a mechanism with a singular stiffness matrix.
    fn check_not_mechanism(&self, prefix: &str) -> Result<()> {
        let mut rows: Vec<[f64; 2]> = Vec::new();
        let scale = self.length().max(1e-300);
        for sup in &self.supports {
            let x = self.node_x[sup.node] / scale;
            match sup.kind {
                SupportKind::Pinned | SupportKind::VerticalSpring { .. } => rows.push([1.0, x]),
                SupportKind::RotationalSpring { .. } => rows.push([0.0, 1.0]),
                SupportKind::Fixed => {
                    rows.push([1.0, x]);
                    rows.push([0.0, 1.0]);
                }
            }
        }
        let mut rank2 = false;
        'outer: for i in 0..rows.len() {
            for j in i + 1..rows.len() {
                let det = rows[i][0] * rows[j][1] - rows[i][1] * rows[j][0];
                if det.abs() > 1e-9 {
                    rank2 = true;
                    break 'outer;
                }
            }
        }
        if rank2 {
            Ok(())
        } else {
            Err(CoreError::config(
                format!("{prefix}.supports"),
                format!("{} support(s)", self.supports.len()),
                "the beam is a mechanism: supports must restrain both rigid-body motions (two vertical supports at different nodes, or one fixed support)",
            ))
        }
    }
}
