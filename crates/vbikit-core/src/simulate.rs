//! A prepared model ([`PreparedModel`]): a [`SimulationSpec`] validated, its structure
//! assembled and factored, its vehicles and profiles built, once; then run as often as wanted
//! (`run`, one sample of its random profiles at a time; `crate::ensemble` runs many in
//! parallel). [`simulate`] is `PreparedModel::new(spec)?.run(None, progress)`.
//!
//! - A prepared model is immutable and `Send + Sync`: every run takes its own copy of the
//!   factored effective matrix (`FactoredMatrix::box_clone`) and builds its own state, so
//!   runs on several threads share the model and give exactly the serial results.
//! - `run(Some(k), ..)` draws every random profile's realisation `k` (its `sample` set to
//!   `k`, the seed kept); `run(None, ..)` uses the profiles as configured.
//!
//! Decisions:
//! - Every vehicle starts at rest, in static equilibrium with its wheels on the profile at
//!   their start positions; the structure starts undeformed and at rest. A vehicle stands
//!   still until its entry time. Wheels must start off the deck (approach_length >= 0).
//! - Default duration: until the last wheel of every vehicle has left the deck (on a rigid
//!   road: until every vehicle has travelled its approach length plus its wheelbase).
//! - The stability of conditionally stable schemes (central difference, beta < gamma/2) is
//!   checked against the highest natural frequency of the structure and of each vehicle on
//!   rigid ground; a time step above the limit is refused before computing. Coupling through
//!   the tyres can raise the highest frequency slightly; a run that still diverges stops with
//!   a `Solver` error naming the step.
//! - The quasi-static counterparts use the same structure form as the dynamic run (a modal
//!   run's static response is the truncated modal one), so a DAF compares like with like.

use nalgebra::{DMatrix, DVector};

use crate::coupling::kinematics::Kinematics;
use crate::coupling::step::{Contact, CoupledStep};
use crate::error::{require_non_negative, require_positive, CoreError, Result};
use crate::excitation::{Profile, ProfileSpec};
use crate::integrate::Newmark;
use crate::record::{Recorder, VehicleEnergyData};
use crate::simulation::{Scheme, SimulationResult, SimulationSpec, StructureForm};
use crate::structure::fe::FeBeam;
use crate::structure::modal::ModalBeam;
use crate::structure::{NewmarkCarrier, SpectralCarrier, Structure};
use crate::vehicle::{NewmarkVehicle, Vehicle};

/// The structure in the form the run uses.
pub enum BridgeModel {
    Fe(FeBeam),
    Modal(ModalBeam),
}

impl BridgeModel {
    pub fn structure(&self) -> &dyn Structure {
        match self {
            BridgeModel::Fe(b) => b,
            BridgeModel::Modal(b) => b,
        }
    }
}

/// Progress callback: `(steps done, steps in all)`; return `false` to interrupt the run.
pub type Progress<'p> = &'p mut dyn FnMut(usize, usize) -> bool;

/// Run a simulation. Validates everything before the first step.
pub fn simulate(spec: &SimulationSpec, progress: Progress<'_>) -> Result<SimulationResult> {
    let limit = crate::validate::resolve_limit(spec.memory_limit, "memory_limit")?;
    let model = crate::validate::with_budget(limit, || PreparedModel::new(spec))?;
    model.run(None, progress)
}

/// [`PreparedModel::new`] in the memory budget of `spec.memory_limit` (see `crate::validate`).
pub fn prepare(spec: &SimulationSpec) -> Result<PreparedModel> {
    let limit = crate::validate::resolve_limit(spec.memory_limit, "memory_limit")?;
    crate::validate::with_budget(limit, || PreparedModel::new(spec))
}

/// [`prepare`] for streamed runs ([`PreparedModel::run_streamed`]): the recording of the whole
/// run is not claimed against the memory budget (a streamed run holds one chunk), so a run
/// too long to record in memory can still be prepared. Its `run()` still works; its
/// histories are then reserved with `try_reserve` (an `OutOfMemory` error, never an abort).
pub fn prepare_streamed(spec: &SimulationSpec) -> Result<PreparedModel> {
    let limit = crate::validate::resolve_limit(spec.memory_limit, "memory_limit")?;
    crate::validate::with_budget(limit, || PreparedModel::build(spec, None, true))
}

/// Every check and preparation step of [`simulate`] (profiles synthesised, models built and
/// factored, stability and memory checked), without stepping: everything `simulate` would
/// refuse before its first step is refused here, with the same error.
pub fn validate(spec: &SimulationSpec) -> Result<crate::validate::Summary> {
    let limit = crate::validate::resolve_limit(spec.memory_limit, "memory_limit")?;
    crate::validate::with_budget(limit, || {
        let p = PreparedModel::new(spec)?;
        Ok(crate::validate::Summary {
            n_steps: p.n_steps,
            duration: p.n_steps as f64 * p.params.dt,
            estimated_bytes: crate::validate::used(),
            memory_limit: limit,
        })
    })
}

/// A validated, assembled and factored run description, reusable (see the module doc).
pub struct PreparedModel {
    pub(crate) spec: SimulationSpec,
    pub(crate) profile_specs: Vec<ProfileSpec>,
    /// `M + gamma dt C + beta dt^2 K` of the structure, factored once (`None` when the runs
    /// take the spectral structure step, which never reads it).
    pub(crate) factored: Option<Box<dyn crate::linalg::FactoredMatrix>>,
    pub(crate) bridge: Option<BridgeModel>,
    pub(crate) node_x: Vec<f64>,
    pub(crate) profiles: Vec<Profile>,
    pub(crate) vehicles: Vec<Vehicle>,
    pub(crate) kinematics: Vec<Kinematics>,
    pub(crate) contacts: Vec<Contact>,
    /// The contact law of each contact (linear unless a wheel says otherwise).
    pub(crate) contact_laws: Vec<crate::vehicle::ContactLaw>,
    pub(crate) params: Newmark,
    pub(crate) n_steps: usize,
    /// The semi-analytical model when `spec.solver` asks for it (runs go there).
    pub(crate) semi: Option<crate::semi_analytical::SemiAnalyticalModel>,
    /// The track's tables when the carrier is a Green's-function track (`spec.track`).
    pub(crate) track: Option<crate::track_run::PreparedTrackRun>,
    /// The reference path's tables when `spec.track.method` is `reference`
    /// (`track_reference_run.rs`; then `track` is `None`).
    pub(crate) reference: Option<crate::track_reference_run::PreparedReference>,
    /// All modes of an FE deck when its runs take the spectral structure step
    /// (`structure::spectral_carrier::use_spectral`), for in-memory and streamed runs alike.
    pub(crate) spectral: Option<std::sync::Arc<crate::structure::SpectralModes>>,
    /// The recorder's set-up (functionals, influence vectors, reducers), built once when the
    /// outputs are validated; each bridge run copies it (`Recorder::for_run`).
    pub(crate) recorder: Option<Recorder<'static>>,
}

impl PreparedModel {
    /// Validate `spec` and build everything a run needs. Claims its memory against the
    /// budget in scope (`simulate` and `validate` open one; see `crate::validate`).
    pub fn new(spec: &SimulationSpec) -> Result<Self> {
        Self::build(spec, None, false)
    }

    /// [`PreparedModel::new`] for a track run (`spec.track`) with providers of the caller's
    /// own (a Rust user's Green's functions) instead of those the spec describes; the spec's
    /// `track.rail` and `track.ground` are still validated.
    pub fn with_track_providers(spec: &SimulationSpec, providers: crate::track::spec::TrackProviders) -> Result<Self> {
        Self::build(spec, Some(providers), false)
    }

    /// `streamed`: the whole run's recording is not claimed (see [`prepare_streamed`]).
    fn build(spec: &SimulationSpec, providers: Option<crate::track::spec::TrackProviders>, streamed: bool) -> Result<Self> {
        check_run(spec)?;
        let dt = spec.time_step;
        require_positive("time_step", dt)?;
        let params = match spec.scheme {
            Scheme::Newmark { gamma, beta } => Newmark::new(gamma, beta, dt, "scheme")?,
            Scheme::CentralDifference => Newmark::new(0.5, 0.0, dt, "scheme")?,
        };
        if spec.vehicles.is_empty() {
            return Err(CoreError::config("vehicles", "[]", "at least one vehicle is needed"));
        }

        let (bridge, node_x) = match &spec.bridge {
            None => (None, vec![]),
            Some(b) => {
                crate::validate::claim_beam("bridge.beam.node_x", b.beam.node_x.len().saturating_sub(1) as f64)?;
                let fe = FeBeam::new(&b.beam, "bridge.beam")?;
                let node_x = b.beam.node_x.clone();
                let model = match b.form {
                    StructureForm::Fe => BridgeModel::Fe(fe),
                    StructureForm::Modal { n_modes } => {
                        if n_modes == 0 {
                            return Err(CoreError::config("bridge.form.n_modes", 0, "must be >= 1"));
                        }
                        BridgeModel::Modal(ModalBeam::new(&fe, n_modes, "bridge")?)
                    }
                    StructureForm::BendingTorsionModal { bending_modes, torsion_modes } => {
                        let modes = crate::structure::torsion::bending_torsion_modes(&b.beam, &fe, bending_modes, torsion_modes, "bridge")?;
                        BridgeModel::Modal(ModalBeam::from_modes(&fe, modes))
                    }
                };
                (Some(model), node_x)
            }
        };
        crate::interrupt::check()?;
        let deck_length = spec.bridge.as_ref().map_or(0.0, |b| b.beam.length());

        let profile_specs: Vec<ProfileSpec> = if spec.profiles.is_empty() { vec![ProfileSpec::Smooth] } else { spec.profiles.clone() };
        let profiles = profile_specs.iter().enumerate().map(|(i, p)| Profile::from_spec(p, &format!("profiles[{i}]"))).collect::<Result<Vec<_>>>()?;

        crate::interrupt::check()?;
        let mut vehicles = Vec::new();
        let mut kinematics = Vec::new();
        let mut contacts = Vec::new();
        for (i, run) in spec.vehicles.iter().enumerate() {
            let prefix = format!("vehicles[{i}]");
            let v = run.vehicle.build(&format!("{prefix}.vehicle"))?;
            require_non_negative(&format!("{prefix}.approach_length"), run.approach_length)?;
            let front = v.wheels[0].x_offset;
            let x_start = if run.direction >= 0 { -run.approach_length - front } else { deck_length + run.approach_length + front };
            let kin = Kinematics::new(&run.speed, run.entry_time, run.direction, x_start, &prefix)?;
            let loads = v.static_wheel_loads()?;
            let wheel_profiles = match &run.wheel_profiles {
                None => vec![0; v.wheels.len()],
                Some(wp) => {
                    if wp.len() != v.wheels.len() {
                        return Err(CoreError::config(
                            format!("{prefix}.wheel_profiles"),
                            format!("{} entries", wp.len()),
                            format!("needs one profile index per wheel ({})", v.wheels.len()),
                        ));
                    }
                    wp.clone()
                }
            };
            for (j, (w, &pi)) in v.wheels.iter().zip(&wheel_profiles).enumerate() {
                if pi >= profiles.len() {
                    return Err(CoreError::config(format!("{prefix}.wheel_profiles[{j}]"), pi, format!("profile index must be < {}", profiles.len())));
                }
                let has_dof = w.dof.is_some();
                contacts.push(Contact {
                    vehicle: i,
                    dof: w.dof,
                    tyre_stiffness: if has_dof { w.tyre_stiffness } else { 0.0 },
                    tyre_damping: if has_dof { w.tyre_damping } else { 0.0 },
                    contact_mass: w.contact_mass,
                    static_load: loads[j],
                    x_offset: w.x_offset,
                    // The wheel's left is the deck's left when travelling toward +x.
                    y: run.lateral_position + kin.direction() * w.y_offset,
                    profile: pi,
                });
            }
            vehicles.push(v);
            kinematics.push(kin);
        }

        let duration = match spec.duration {
            Some(d) => {
                require_positive("duration", d)?;
                d
            }
            None => default_duration(&vehicles, &kinematics, &spec.vehicles, deck_length)?,
        };
        let ratio = duration / dt;
        let n_steps = if (ratio - ratio.round()).abs() < 1e-9 * ratio.max(1.0) { ratio.round() as usize } else { ratio.ceil() as usize };
        if n_steps == 0 || n_steps > 500_000_000 {
            return Err(CoreError::config("time_step", dt, format!("gives {n_steps} steps over duration {duration} s; must give between 1 and 5e8 steps")));
        }
        let t_end = n_steps as f64 * dt;

        // Every wheel must stay on its profile's domain over the run (motion is monotone).
        for (j, c) in contacts.iter().enumerate() {
            let kin = &kinematics[c.vehicle];
            let xa = kin.motion(0.0).x + kin.direction() * c.x_offset;
            let xb = kin.motion(t_end).x + kin.direction() * c.x_offset;
            let (lo, hi) = (xa.min(xb), xa.max(xb));
            let (d0, d1) = profiles[c.profile].domain();
            let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
            if lo < d0 - tol || hi > d1 + tol {
                return Err(CoreError::config(
                    format!("profiles[{}]", c.profile),
                    format!("defined on [{d0}, {d1}] m"),
                    format!("too short: wheel {j} travels over [{lo:.3}, {hi:.3}] m during the run; the profile must cover it"),
                ));
            }
        }

        let record_bytes = crate::record::estimated_bytes(spec, n_steps, &vehicles, node_x.len())?;
        let run_field = if spec.duration.is_some() { "duration" } else { "time_step" };
        let run_value = if spec.duration.is_some() { duration } else { dt };
        if !streamed {
            crate::validate::claim(run_field, run_value, &format!("recording {n_steps} steps (outputs)"), record_bytes)?;
        }
        // The Newmark effective matrix is factored only for runs that step with it: a run that
        // takes the spectral structure step (decided below on the same conditions) never reads
        // it, and its modes already prove the pencil positive definite.
        let spectral_planned = match (&bridge, &spec.bridge) {
            (Some(BridgeModel::Fe(fe)), Some(b)) if spec.track.is_none() && matches!(spec.solver, crate::simulation::Solver::Newmark) => {
                matches!(crate::structure::spectral_carrier::use_spectral(b.structure_step, fe, spec.outputs.energy, spec.outputs.all_nodes), Ok(true))
            }
            _ => false,
        };
        let factored = match &bridge {
            Some(b) if !spectral_planned => Some(b.structure().factor(1.0, params.c_coef(), params.k_coef())?),
            _ => None,
        };
        let (track, reference) = match &spec.track {
            None => (None, None),
            Some(t) => {
                let providers = match providers {
                    Some(p) => p,
                    None => crate::track::spec::TrackProviders::from_spec(t, "track")?,
                };
                if t.method == crate::track::reference::TrackMethod::Reference {
                    (None, Some(crate::track_reference_run::prepare(spec, t, &providers, &vehicles, &contacts, &kinematics, dt, n_steps)?))
                } else {
                    (Some(crate::track_run::prepare(spec, t, &providers, &contacts, &kinematics, dt, n_steps)?), None)
                }
            }
        };
        let semi = match &spec.solver {
            crate::simulation::Solver::Newmark => None,
            crate::simulation::Solver::SemiAnalytical(sa) => {
                let rayleigh = match &bridge {
                    Some(BridgeModel::Modal(m)) => m.fe().rayleigh_coefficients(),
                    _ => (0.0, 0.0),
                };
                let positions = spec.outputs.positions.clone().unwrap_or_else(|| crate::record::default_positions(spec));
                let positions = if spec.bridge.is_some() { positions } else { vec![] };
                Some(crate::semi_analytical::SemiAnalyticalModel::new(spec, sa, rayleigh, &vehicles, &kinematics, &contacts, positions, n_steps)?)
            }
        };
        let contact_laws: Vec<crate::vehicle::ContactLaw> = vehicles.iter().flat_map(|v| v.wheels.iter().map(|w| w.contact)).collect();
        let spectral = match (&bridge, &spec.bridge) {
            (Some(BridgeModel::Fe(fe)), Some(b)) if semi.is_none() && track.is_none() && reference.is_none() => {
                let o = &spec.outputs;
                let on = crate::structure::spectral_carrier::use_spectral(b.structure_step, fe, o.energy, o.all_nodes)?;
                if on {
                    debug_assert!(spectral_planned, "the spectral decision before factoring must agree");
                    Some(crate::setup_cache::spectral_modes(&b.beam, fe, &params)?)
                } else {
                    None
                }
            }
            (_, Some(b)) if b.structure_step == crate::structure::StructureStep::Spectral => {
                return Err(CoreError::config("bridge.structure_step", "spectral", "the spectral structure step is for FE bridges (form = fe) run by Newmark"));
            }
            _ => None,
        };
        if spec.outputs.energy && contact_laws.iter().any(|l| !l.is_linear()) {
            return Err(CoreError::config("outputs.energy", true, "the energy terms are for linear contacts (a vehicle has a nonlinear Hertz wheel)"));
        }
        if semi.is_some() && contact_laws.iter().any(|l| !l.is_linear()) {
            return Err(CoreError::config(
                "solver",
                "semi_analytical",
                "the semi-analytical solver is for linear contacts (a vehicle has a nonlinear Hertz wheel)",
            ));
        }
        let req = crate::record::select::resolve(&spec.outputs, vehicles.len())?;
        if (semi.is_some() || reference.is_some()) && !(req.all_vehicles && req.reductions.iter().all(|&r| r)) {
            let field = if req.all_vehicles { "outputs.reductions" } else { "outputs.vehicles" };
            return Err(CoreError::config(field, "a selection", "choosing vehicles or reductions is for the Newmark time loop (not the semi-analytical solver or the track's reference method): leave it \"all\""));
        }
        if (semi.is_some() || reference.is_some()) && matches!(spec.outputs.histories, crate::simulation::Histories::Only(_)) {
            return Err(CoreError::config(
                "outputs.histories",
                "a list",
                "choosing histories by name is for the Newmark time loop (not the semi-analytical solver or the track's reference method): use true or false",
            ));
        }
        if (track.is_some() || reference.is_some()) && semi.is_some() {
            return Err(CoreError::config("solver", "semi_analytical", "the semi-analytical solver runs bridges, not tracks: use solver = newmark"));
        }
        let mut prepared = PreparedModel {
            spec: spec.clone(),
            profile_specs,
            factored,
            bridge,
            node_x,
            profiles,
            vehicles,
            kinematics,
            contacts,
            contact_laws,
            params,
            n_steps,
            semi,
            track,
            reference,
            spectral,
            recorder: None,
        };
        prepared.check_stability()?;
        // Everything a run builds from the spec is checked once here (vehicle equilibrium,
        // effective matrices, outputs), so that a run can only fail numerically.
        let (_, energy, _) = prepared.run_parts(&prepared.profiles)?;
        let structure = prepared.bridge.as_ref().map(|b| b.structure());
        let recorder = Recorder::set_up(spec, structure, &prepared.node_x, &prepared.vehicles, 0, energy)?;
        prepared.recorder = Some(recorder);
        // A stop asked for in any stage is sticky: refuse to hand out a model built from
        // partial work (a loop that saw it may have stopped early without saying so).
        crate::interrupt::check()?;
        Ok(prepared)
    }

    /// Number of time steps of a run.
    pub fn n_steps(&self) -> usize {
        self.n_steps
    }

    /// The semi-analytical model, when the spec's solver is `semi_analytical`.
    pub fn semi_analytical(&self) -> Option<&crate::semi_analytical::SemiAnalyticalModel> {
        self.semi.as_ref()
    }

    /// The spec this model was prepared from.
    pub fn spec(&self) -> &SimulationSpec {
        &self.spec
    }

    fn check_stability(&self) -> Result<()> {
        let spec = &self.spec;
        let limit = self.params.stability_limit();
        if !limit.is_finite() {
            return Ok(());
        }
        let mut omega = 0.0f64;
        let mut source = String::new();
        if let Some(b) = &self.bridge {
            let w = b.structure().max_circular_frequency()?;
            if w > omega {
                omega = w;
                source = "the bridge".into();
            }
        }
        for (i, v) in self.vehicles.iter().enumerate() {
            let w = vehicle_max_circular_frequency(v);
            if w > omega {
                omega = w;
                source = format!("vehicles[{i}] on its tyres");
            }
        }
        let dt_max = limit / omega;
        if self.params.dt > dt_max {
            let scheme = match spec.scheme {
                Scheme::CentralDifference => "central difference".to_string(),
                Scheme::Newmark { gamma, beta } => format!("Newmark gamma = {gamma}, beta = {beta}"),
            };
            return Err(CoreError::config(
                "time_step",
                self.params.dt,
                format!("exceeds the stability limit of {scheme}: dt <= {dt_max:.6e} s (omega_max = {omega:.6e} rad/s of {source})"),
            ));
        }
        Ok(())
    }

    /// Run once: with the profiles as configured (`sample = None`) or with realisation `k` of
    /// every random profile. `progress(done, total)` is called every 1/200 of the run; it
    /// returns `false` to interrupt the run (an error naming the step).
    pub fn run(&self, sample: Option<u64>, progress: Progress<'_>) -> Result<SimulationResult> {
        // Each run claims its own buffers (resampled profiles, the recording) in a scope of
        // its own, so a run on another thread is checked like the first.
        let limit = crate::validate::resolve_limit(self.spec.memory_limit, "memory_limit")?;
        crate::validate::with_budget(limit, || self.run_in_budget(sample, progress))
    }

    /// Realisation `sample` of every random profile (`None`: the profiles as configured are
    /// used, nothing is built).
    pub(crate) fn sampled_profiles(&self, sample: Option<u64>) -> Result<Option<Vec<Profile>>> {
        let Some(k) = sample else { return Ok(None) };
        self.profile_specs
            .iter()
            .enumerate()
            .map(|(i, p)| Profile::from_spec(&crate::excitation::with_sample(p, k), &format!("profiles[{i}]")))
            .collect::<Result<Vec<_>>>()
            .map(Some)
    }

    fn run_in_budget(&self, sample: Option<u64>, progress: Progress<'_>) -> Result<SimulationResult> {
        let resampled = self.sampled_profiles(sample)?;
        let profiles = resampled.as_deref().unwrap_or(&self.profiles);
        if let Some(sa) = &self.semi {
            return sa.run(profiles, progress);
        }
        let (sides, energy, initial_forces) = self.run_parts(profiles)?;
        self.step_and_record(profiles, sides, energy, &initial_forces, progress)
    }

    /// Each vehicle's Newmark block in static equilibrium on `profiles` at its start
    /// position, its energy data and its initial contact forces.
    #[allow(clippy::type_complexity)]
    pub(crate) fn run_parts(&self, profiles: &[Profile]) -> Result<(Vec<NewmarkVehicle>, Vec<VehicleEnergyData>, Vec<f64>)> {
        let mut sides = Vec::with_capacity(self.vehicles.len());
        let mut energy = Vec::with_capacity(self.vehicles.len());
        let mut initial_forces = Vec::with_capacity(self.contacts.len());
        for (i, v) in self.vehicles.iter().enumerate() {
            let n = v.n_dof();
            let wheels: Vec<&Contact> = self.contacts.iter().filter(|c| c.vehicle == i).collect();
            let mut z0 = DVector::zeros(n);
            let mut z_static = DVector::zeros(n);
            if n > 0 {
                // Static equilibrium on the profile at the start positions, from the flat-road one.
                let k_ground = v.stiffness_on_ground();
                let lu = k_ground.clone().lu();
                let mut rhs = DVector::zeros(n);
                for c in &wheels {
                    if let Some(d) = c.dof {
                        rhs[d] += c.tyre_stiffness * self.profile_under(profiles, c, 0.0);
                    }
                }
                let singular = || CoreError::config(format!("vehicles[{i}].vehicle"), "stiffness", "no static equilibrium on the tyres (singular stiffness)");
                z0 = lu.solve(&rhs).ok_or_else(singular)?;
                z_static = lu.solve(&v.gravity_load).ok_or_else(singular)?;
            }
            for c in &wheels {
                // At rest in equilibrium: P = W + the tyre's share of z0's offset from the profile.
                let p = c.static_load + c.dof.map_or(0.0, |d| c.tyre_stiffness * (self.profile_under(profiles, c, 0.0) - z0[d]));
                initial_forces.push(p);
            }
            let loads: Vec<f64> = wheels.iter().map(|c| c.static_load).collect();
            sides.push(NewmarkVehicle::from_vehicle(v, &loads, z0.as_slice(), self.params, &format!("vehicles[{i}].vehicle"))?);
            energy.push(VehicleEnergyData { mass: v.mass.clone(), stiffness: v.stiffness.clone(), gravity: v.gravity_load.clone(), z_static });
        }
        Ok((sides, energy, initial_forces))
    }

    fn step_and_record(
        &self,
        profiles: &[Profile],
        sides: Vec<NewmarkVehicle>,
        energy: Vec<VehicleEnergyData>,
        initial_forces: &[f64],
        progress: Progress<'_>,
    ) -> Result<SimulationResult> {
        if let Some(r) = &self.reference {
            let dt = self.params.dt;
            return crate::track_reference_run::run(
                r,
                &self.spec,
                profiles,
                &self.kinematics,
                &self.vehicles,
                &self.contacts,
                &sides,
                initial_forces,
                dt,
                self.n_steps,
                progress,
            );
        }
        if let Some(t) = &self.track {
            let (kin, contacts) = (self.kinematics.clone(), self.contacts.clone());
            return crate::track_run::step_and_record(
                t,
                &self.spec,
                profiles,
                kin,
                &self.vehicles,
                sides,
                contacts,
                energy,
                initial_forces,
                &self.contact_laws,
                self.params.dt,
                self.n_steps,
                progress,
            );
        }
        if let Some(c) = self.spectral_carrier() {
            return self.run_bridge(Some(c), SpectralCarrier::locate, profiles, sides, energy, initial_forces, progress);
        }
        self.run_bridge(self.bridge_carrier(), NewmarkCarrier::locate, profiles, sides, energy, initial_forces, progress)
    }

    /// The time loop of a bridge run (or a run on rigid ground) with `carrier`; `locate`
    /// places its contacts at t = 0.
    fn run_bridge<C: crate::record::RecordedCarrier>(
        &self,
        carrier: Option<C>,
        locate: fn(&mut C, &[crate::contact::ContactPoint]),
        profiles: &[Profile],
        sides: Vec<NewmarkVehicle>,
        energy: Vec<VehicleEnergyData>,
        initial_forces: &[f64],
        progress: Progress<'_>,
    ) -> Result<SimulationResult> {
        let structure = self.bridge.as_ref().map(|b| b.structure());
        let mut stepper = CoupledStep::new(carrier, profiles, self.kinematics.clone(), sides, self.contacts.clone(), initial_forces, self.params.dt)?
            .with_contact_laws(&self.contact_laws)?
            .with_asked(&crate::record::select::asked_vehicles(&self.spec.outputs, self.vehicles.len())?)?;
        let points = stepper.points().to_vec();
        if let Some(c) = stepper.carrier_mut() {
            locate(c, &points);
        }
        let mut recorder = match &self.recorder {
            Some(r) => Recorder::for_run(r, structure, self.n_steps, energy)?,
            None => Recorder::new(&self.spec, structure, &self.node_x, &self.vehicles, self.n_steps, energy)?,
        };
        recorder.record(&stepper);
        let report_every = (self.n_steps / 200).max(1);
        let mut n = 0;
        while n < self.n_steps {
            // The loop over the steps is shared with the streamed run (`record::advance`).
            let to = ((n / report_every + 1) * report_every).min(self.n_steps);
            crate::record::advance(&mut stepper, &mut recorder, n, to, None)?;
            n = to;
            if !progress(n, self.n_steps) {
                return Err(CoreError::Solver { step: n, time: stepper.time, message: "interrupted".into() });
            }
        }
        Ok(recorder.finish(self.n_steps))
    }

    /// A fresh carrier for one run on the bridge (its own copy of the factored effective
    /// matrix), `None` without a bridge.
    pub(crate) fn bridge_carrier(&self) -> Option<NewmarkCarrier<'_>> {
        let s = self.bridge.as_ref()?.structure();
        let f = self.factored.as_ref()?;
        let mut c = NewmarkCarrier::new(s, f.box_clone(), self.params, self.contacts.len());
        c.set_convective_terms(self.spec.bridge.as_ref().is_none_or(|b| b.convective_terms));
        Some(c)
    }

    /// A fresh spectral carrier for one run, when the model takes the spectral structure step.
    pub(crate) fn spectral_carrier(&self) -> Option<SpectralCarrier<'_>> {
        let (Some(BridgeModel::Fe(fe)), Some(modes)) = (self.bridge.as_ref(), self.spectral.as_ref()) else { return None };
        let mut c = SpectralCarrier::new(fe, modes.clone(), self.params, self.contacts.len());
        c.set_convective_terms(self.spec.bridge.as_ref().is_none_or(|b| b.convective_terms));
        Some(c)
    }

    /// Whether this model's bridge runs take the spectral structure step.
    pub fn uses_spectral_step(&self) -> bool {
        self.spectral.is_some()
    }

    /// Profile elevation under contact `c` at time `t` [m].
    fn profile_under(&self, profiles: &[Profile], c: &Contact, t: f64) -> f64 {
        let kin = &self.kinematics[c.vehicle];
        profiles[c.profile].eval(kin.motion(t).x + kin.direction() * c.x_offset)[0]
    }
}

/// Rules on the run as a whole that no builder owns (checked first).
fn check_run(spec: &SimulationSpec) -> Result<()> {
    require_positive("time_step", spec.time_step)?;
    if let Some(d) = spec.duration {
        require_positive("duration", d)?;
        if spec.time_step > d {
            return Err(CoreError::config("time_step", spec.time_step, format!("must not exceed the duration ({d} s)")));
        }
    }
    crate::validate::resolve_limit(spec.memory_limit, "memory_limit").map(|_| ())
}

/// Time at which the last wheel of every vehicle has left the deck.
fn default_duration(vehicles: &[Vehicle], kinematics: &[Kinematics], runs: &[crate::simulation::VehicleRunSpec], deck_length: f64) -> Result<f64> {
    let mut t_end = 0.0f64;
    for (i, (v, kin)) in vehicles.iter().zip(kinematics).enumerate() {
        let front = v.wheels[0].x_offset;
        let rear = v.wheels[v.wheels.len() - 1].x_offset;
        let distance = runs[i].approach_length + deck_length + (front - rear);
        let t = kin
            .time_to_travel(distance)
            .ok_or_else(|| CoreError::config(format!("vehicles[{i}].speed"), "stops", "the vehicle never leaves the deck: give `duration` explicitly"))?;
        t_end = t_end.max(t);
    }
    if t_end <= 0.0 {
        return Err(CoreError::config("duration", "None", "cannot infer a duration (zero travel): give `duration` explicitly"));
    }
    Ok(t_end)
}

/// Highest natural circular frequency of a vehicle standing on its tyres on rigid ground.
fn vehicle_max_circular_frequency(v: &Vehicle) -> f64 {
    let n = v.n_dof();
    if n == 0 {
        return 0.0;
    }
    let Some(chol) = v.mass.clone().cholesky() else { return 0.0 };
    let l_inv = chol.l().try_inverse().unwrap_or_else(|| DMatrix::zeros(n, n));
    let a = &l_inv * v.stiffness_on_ground() * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigenvalues();
    eig.iter().cloned().fold(0.0, f64::max).max(0.0).sqrt()
}
