//! The semi-analytical solver (the eccentric flexible vehicle paper, eqs 30–45): the coupled
//! bridge (closed-form bending and torsion modes of a simply supported uniform beam) and
//! vehicles (any generic linear [`crate::vehicle::Vehicle`], e.g. a flexible truck) in
//! first-order form `p' + A(t) p = P(t)`, decoupled by the complex eigen decomposition of A and
//! integrated mode by mode in closed form.
//!
//! How the time dependence is handled (the method's order follows from it):
//! - **Time-invariant intervals.** While no wheel is on the deck, A does not depend on time
//!   (the vehicles ride the road, the bridge vibrates freely): A is decomposed **once** for
//!   the run and every such interval propagates exactly through `exp(-alpha h)`. With the
//!   forcing linear over a step (below) the response is exact for a piecewise-linear road
//!   input, and one complex multiply per mode per step.
//! - **Wheels on the deck.** A(t) moves with the wheel positions (the shape values under the
//!   wheels enter C and K). Within each interval A is **frozen at the interval's midpoint**
//!   (the exponential midpoint rule, the first term of the Magnus expansion) and decomposed;
//!   the forcing P(t) (road input, static loads moving along the modes) is taken **linear
//!   between the interval's ends** (first-order hold), and the frozen system integrates that
//!   exactly (`propagate.rs`). Both approximations have local error O(h^3): the method is
//!   **second order** in the time step (the test measures the observed order).
//! - **Events.** A step in which a wheel enters or leaves the deck is split at the crossing
//!   time, so the matrices never jump inside an interval (the convective damping term
//!   `c x' s'` jumps there) and the order holds through the events.
//!
//! The paper writes the particular solution of each modal equation as closed-form integrals
//! of its harmonic roughness (eqs 41–45, the appendix) with matrices constant over the whole
//! crossing. Here the same integrals are taken step by step (`harmonic.rs`): when a wheel's
//! road is a finite sum of harmonics (the exact harmonic synthesis, `method =
//! "harmonic_exact"`, alone or in a `sum`) and the wheel runs at constant speed over the
//! step, each harmonic is `exp(i Omega t)` under it and is integrated exactly against every
//! mode of the frozen system, so short wavelengths no longer need a step well below
//! wavelength / speed (while no wheel is on the deck the roughness response is then exact).
//! Every other profile part (sampled roads, bumps, the parabolic mean) takes the first-order
//! hold; `solver.roughness_integrals = "first_order_hold"` takes it for all.
//!
//! Scope, refused with a `ConfigError` otherwise: a bridge in modal form (`bridge.form =
//! modal` or `bending_torsion_modal`), one uniform span pinned at both ends (the closed-form
//! modes), or no bridge; wheels with a tyre on a vehicle DOF or moving forces (no
//! `contact_mass`); no energy output. The `scheme` of the spec is not used.
//! Torsion comes from the bridge, as the Newmark path reads it (`bridge.rs`): the beam's
//! `torsional_stiffness` GJ and `polar_mass_per_length` I_b, its Rayleigh damping, and the
//! modes of its form. A wheel at lateral position y then loads the torsion modes through
//! `y psi_l(x)`, and a deck point `(x, y)` (`outputs.lateral_positions`) moves by
//! `w + y theta`; the twist is recorded at the output positions. `solver.torsion` is a
//! deprecated alias for a beam without torsion properties (refused beside them).
//!
//! When to choose which: see the README's section on the solvers (measured costs there).

pub mod bridge;
pub mod harmonic;
pub mod propagate;
pub mod run;
pub mod system;

pub use crate::simulation::{RoughnessIntegrals, SemiAnalyticalSpec, TorsionSpec};
pub use bridge::ClosedFormBridge;
pub use run::PropagationCounts;

use nalgebra::{DMatrix, DVector};

use crate::coupling::kinematics::Kinematics;
use crate::coupling::step::Contact;
use crate::error::{CoreError, Result};
use crate::excitation::Profile;
use crate::simulation::{SimulationResult, SimulationSpec};
use crate::vehicle::Vehicle;
use run::Progress;
use run::RecordPlan;
use system::{CoupledSystem, SysWheel};

/// A prepared semi-analytical model (immutable; each run clones its system).
pub struct SemiAnalyticalModel {
    system: CoupledSystem,
    plan: RecordPlan,
    /// Static stiffness on rigid ground of each vehicle (for the initial equilibrium), its
    /// DOF offset and its wheels (indices into the system's wheels).
    vehicles: Vec<(DMatrix<f64>, usize, Vec<usize>)>,
    roughness: RoughnessIntegrals,
    dt: f64,
    n_steps: usize,
}

impl SemiAnalyticalModel {
    /// Check that the case is in the solver's scope and build the coupled system.
    /// `rayleigh` is the beam's (a0, a1) damping (from its FE form).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        spec: &SimulationSpec,
        sa: &SemiAnalyticalSpec,
        rayleigh: (f64, f64),
        vehicles: &[Vehicle],
        kinematics: &[Kinematics],
        contacts: &[Contact],
        positions: Vec<f64>,
        n_steps: usize,
    ) -> Result<Self> {
        let bridge = match &spec.bridge {
            None => {
                if sa.torsion.is_some() {
                    return Err(CoreError::config("solver.torsion", "given", "torsion needs a bridge"));
                }
                None
            }
            Some(b) => Some(ClosedFormBridge::new(&b.beam, &b.form, rayleigh, sa.torsion.as_ref(), "bridge")?),
        };
        if spec.outputs.energy {
            return Err(CoreError::config("outputs.energy", true, "energy terms are recorded by the Newmark solver only"));
        }
        let mut offsets = Vec::with_capacity(vehicles.len());
        let n_z: usize = vehicles.iter().map(|v| v.n_dof()).sum();
        let mut m = DMatrix::zeros(n_z, n_z);
        let mut c = DMatrix::zeros(n_z, n_z);
        let mut k = DMatrix::zeros(n_z, n_z);
        let mut off = 0;
        for v in vehicles {
            let nd = v.n_dof();
            m.view_mut((off, off), (nd, nd)).copy_from(&v.mass);
            c.view_mut((off, off), (nd, nd)).copy_from(&v.damping);
            k.view_mut((off, off), (nd, nd)).copy_from(&v.stiffness);
            offsets.push(off);
            off += nd;
        }
        let mut wheels = Vec::with_capacity(contacts.len());
        let mut per_vehicle: Vec<Vec<usize>> = vec![vec![]; vehicles.len()];
        let mut counter = vec![0usize; vehicles.len()];
        for (j, ct) in contacts.iter().enumerate() {
            let wj = counter[ct.vehicle];
            counter[ct.vehicle] += 1;
            if ct.contact_mass != 0.0 {
                return Err(CoreError::config(
                    format!("vehicles[{}].vehicle.wheels[{wj}].contact_mass", ct.vehicle),
                    ct.contact_mass,
                    "the semi-analytical solver keeps the mass matrix constant: no mass may follow the contact (use solver = newmark)",
                ));
            }
            per_vehicle[ct.vehicle].push(j);
            wheels.push(SysWheel {
                vehicle: ct.vehicle,
                dof: ct.dof.map(|d| offsets[ct.vehicle] + d),
                tyre_stiffness: ct.tyre_stiffness,
                tyre_damping: ct.tyre_damping,
                static_load: ct.static_load,
                x_offset: ct.x_offset,
                y: ct.y,
                profile: ct.profile,
            });
        }
        let system = CoupledSystem::new(n_z, bridge, m, c, k, wheels, kinematics.to_vec())
            .ok_or_else(|| CoreError::config("vehicles", "mass", "the coupled mass matrix is singular"))?;
        let plan = RecordPlan {
            positions,
            node_x: spec.bridge.as_ref().map_or(vec![], |b| b.beam.node_x.clone()),
            all_nodes: spec.outputs.all_nodes && spec.bridge.is_some(),
            lateral: spec.outputs.lateral_positions.clone().unwrap_or_default(),
            twist: spec.bridge.as_ref().is_some_and(|b| b.beam.has_torsion()) || sa.torsion.is_some(),
            every: spec.outputs.every.max(1),
            vehicle_names: vehicles.iter().zip(&offsets).map(|(v, &o)| (v.name.clone(), v.dof_names.clone(), o)).collect(),
            wheel_vehicle: contacts.iter().map(|c| c.vehicle).collect(),
        };
        let vehicles = vehicles.iter().zip(offsets).zip(per_vehicle).map(|((v, o), w)| (v.stiffness_on_ground(), o, w)).collect();
        Ok(SemiAnalyticalModel { system, plan, vehicles, roughness: sa.roughness_integrals, dt: spec.time_step, n_steps })
    }

    /// Run once on `profiles`; also returns how the intervals were propagated.
    pub fn run_counted(&self, profiles: &[Profile], progress: Progress<'_>) -> Result<(SimulationResult, PropagationCounts)> {
        let mut sys = self.system.clone();
        let n = sys.n;
        // Every vehicle at rest in static equilibrium on the profile at its start position,
        // the bridge undeformed (wheels start off the deck): K_ground z0 = sum_j e_dj k_j r_j.
        let mut p0 = DVector::zeros(2 * n);
        for (i, (k_ground, off, wheels)) in self.vehicles.iter().enumerate() {
            let nd = k_ground.nrows();
            if nd == 0 {
                continue;
            }
            let mut rhs = DVector::zeros(nd);
            for &j in wheels {
                let w = &sys.wheels[j];
                if let Some(d) = w.dof {
                    let x = sys.wheel_x(j, 0.0).0;
                    rhs[d - off] += w.tyre_stiffness * profiles[w.profile].eval(x)[0];
                }
            }
            let z0 =
                k_ground.clone().lu().solve(&rhs).ok_or_else(|| {
                    CoreError::config(format!("vehicles[{i}].vehicle"), "stiffness", "no static equilibrium on the tyres (singular stiffness)")
                })?;
            for d in 0..nd {
                p0[n + off + d] = z0[d];
            }
        }
        run::run(&mut sys, &self.plan, profiles, self.roughness, p0, self.dt, self.n_steps, progress)
    }

    pub fn run(&self, profiles: &[Profile], progress: Progress<'_>) -> Result<SimulationResult> {
        self.run_counted(profiles, progress).map(|r| r.0)
    }
}
