//! The mechanical modelling lecture's motor-drive chains: one-, two- and three-mass rotational models
//! (`J_1 ... J_n` [kg m^2] joined by shafts `K_i,i+1` [N m/rad] and dampers `b_i,i+1`
//! [N m s/rad]), motor torque `T` on `J_1` and load torques `T_Li` on each inertia.

use super::builder::{Attachment, BodySpec, ElementSpec, SystemSpec};
use crate::error::{CoreError, Result};

/// A chain of `inertias.len()` rotors `J1..Jn` with `stiffnesses[i]` and `dampings[i]` between
/// `J{i+1}` and `J{i+2}`. Inputs: `T` (motor torque on J1) then `T_L1..T_Ln` (load torques,
/// acting against the motion: `-T_Li` on `J_i`, hence the force element from ground).
pub fn drive_chain(inertias: &[f64], stiffnesses: &[f64], dampings: &[f64]) -> Result<SystemSpec> {
    let n = inertias.len();
    if n == 0 {
        return Err(CoreError::config("inertias", "[]", "a drive chain needs at least one inertia"));
    }
    if stiffnesses.len() != n - 1 || (!dampings.is_empty() && dampings.len() != n - 1) {
        return Err(CoreError::config("stiffnesses", stiffnesses.len(), format!("needs {} shaft values (and dampings empty or the same length)", n - 1)));
    }
    let name = |i: usize| format!("J{}", i + 1);
    let bodies = (0..n).map(|i| BodySpec::Rotor { name: name(i), inertia: inertias[i] }).collect();
    let mut elements = vec![ElementSpec::Force { a: Attachment::Body(name(0)), b: None, input: "T".into() }];
    for i in 0..n {
        // Load torque opposes: apply it with reversed sign through the point coefficient -1.
        elements.push(ElementSpec::Force { a: Attachment::Point(vec![(name(i), -1.0)]), b: None, input: format!("T_L{}", i + 1) });
    }
    for i in 0..n.saturating_sub(1) {
        elements.push(ElementSpec::Spring {
            a: Attachment::Body(name(i)),
            b: Some(Attachment::Body(name(i + 1))),
            stiffness: stiffnesses[i],
            base_input: None,
        });
        if let Some(&b) = dampings.get(i) {
            elements.push(ElementSpec::Damper { a: Attachment::Body(name(i)), b: Some(Attachment::Body(name(i + 1))), damping: b, base_input: None });
        }
    }
    Ok(SystemSpec { name: Some(format!("{n}_mass_drive")), bodies, elements, inputs: None, wheels: vec![] })
}

/// Two-mass resonance `omega_R1 = sqrt(K12 (J1 + J2) / (J1 J2))` [rad/s] (the mechanical modelling lecture).
pub fn two_mass_resonance(j1: f64, j2: f64, k12: f64) -> f64 {
    (k12 * (j1 + j2) / (j1 * j2)).sqrt()
}

/// The mechanical modelling lecture's two-mass characteristic polynomial (B12 = 0)
/// `D(s) = (J1 + J2) s (J1 J2 / (K12 (J1 + J2)) s^2 + 1)`, highest power first.
pub fn two_mass_characteristic_polynomial(j1: f64, j2: f64, k12: f64) -> [f64; 4] {
    [j1 * j2 / k12, 0.0, j1 + j2, 0.0]
}

/// The mechanical modelling lecture's three-mass resonances `(omega_R1, omega_R2)` [rad/s] (B12 = B23 = 0):
/// `omega^2 = a/2 (1 -+ sqrt(1 - 4 b / a^2))`, `a = (J3 K12 (J1+J2) + J1 K23 (J2+J3)) / (J1 J2 J3)`,
/// `b = K12 K23 (J1+J2+J3) / (J1 J2 J3)`.
pub fn three_mass_resonances(j1: f64, j2: f64, j3: f64, k12: f64, k23: f64) -> (f64, f64) {
    let jjj = j1 * j2 * j3;
    let a = (j3 * k12 * (j1 + j2) + j1 * k23 * (j2 + j3)) / jjj;
    let b = k12 * k23 * (j1 + j2 + j3) / jjj;
    let r = (1.0 - 4.0 * b / (a * a)).sqrt();
    ((a / 2.0 * (1.0 - r)).sqrt(), (a / 2.0 * (1.0 + r)).sqrt())
}

/// The mechanical modelling lecture's three-mass characteristic polynomial
/// `D(s) = s (J1 J2 J3 s^4 + [J1 K23 (J2+J3) + K12 J3 (J1+J2)] s^2 + K12 K23 (J1+J2+J3))`,
/// highest power first.
pub fn three_mass_characteristic_polynomial(j1: f64, j2: f64, j3: f64, k12: f64, k23: f64) -> [f64; 6] {
    [j1 * j2 * j3, 0.0, j1 * k23 * (j2 + j3) + k12 * j3 * (j1 + j2), 0.0, k12 * k23 * (j1 + j2 + j3), 0.0]
}
