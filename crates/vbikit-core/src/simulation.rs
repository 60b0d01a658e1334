//! A whole run as configured ([`SimulationSpec`]) and what it returns ([`SimulationResult`]).
//!
//! The spec is plain data (serde), so the Python front can hand it over as JSON and Rust users
//! can build it directly. `simulate` validates everything before the first step.

use serde::{Deserialize, Serialize};

use crate::excitation::ProfileSpec;
use crate::observe::{NamedArray, Values};
use crate::structure::BeamSpec;
use crate::vehicle::VehicleSpec;

/// The structure: a beam and the form in which the solver uses it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BridgeSpec {
    pub beam: BeamSpec,
    #[serde(default)]
    pub form: StructureForm,
    /// Include the convective (D/Dt) terms of the wheels' motion over the deformed deck in
    /// the contact: `x' w'` in the tyre damper's rate and `2 x' w_t' + x'^2 w'' + x'' w'` in
    /// the contact mass's acceleration (on by default; off only to measure their effect).
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub convective_terms: bool,
    /// Which Newmark step runs an FE deck: `auto` (default) the spectral one (all modal
    /// coordinates, the same step to round-off) on small bending decks, else the banded one;
    /// `banded` / `spectral` force either (`structure::spectral_carrier::use_spectral`).
    #[serde(default, skip_serializing_if = "crate::structure::StructureStep::is_auto")]
    pub structure_step: crate::structure::StructureStep,
}

fn default_true() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum StructureForm {
    /// Every free FE DOF (the reference).
    #[default]
    Fe,
    /// The first `n_modes` mass-normalised modes of the FE beam (with torsion: the lowest of
    /// the whole beam, bending and torsion alike).
    Modal { n_modes: usize },
    /// A beam with torsion in modal form: its first `bending_modes` bending and first
    /// `torsion_modes` torsion modes (`structure/torsion.rs`).
    BendingTorsionModal { bending_modes: usize, torsion_modes: usize },
}

/// Vehicle speed [m/s] along its direction of travel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Speed {
    Constant {
        value: f64,
    },
    /// Speed piecewise linear in time between the points (time [s] since entry, speed [m/s]);
    /// held constant after the last point. The acceleration is piecewise constant.
    History {
        time: Vec<f64>,
        speed: Vec<f64>,
    },
}

impl Speed {
    /// The speed's rules; `field` names it (`vehicles[0].speed`). A constant speed is > 0
    /// and a history has as many times as speeds (at least one), times from 0 strictly
    /// increasing, speeds >= 0 and not all 0: a vehicle that never moves crosses nothing (a
    /// standing load is a static case, not a run of this solver).
    pub fn validate(&self, field: &str) -> crate::Result<()> {
        use crate::error::{require_finite, require_non_negative, require_positive, CoreError};
        match self {
            Speed::Constant { value } => require_positive(&format!("{field}.value"), *value),
            Speed::History { time, speed } => {
                if time.len() != speed.len() || time.is_empty() {
                    return Err(CoreError::config(
                        format!("{field}.time"),
                        format!("{} times, {} speeds", time.len(), speed.len()),
                        "a speed history needs as many times as speeds, at least one",
                    ));
                }
                if time[0] != 0.0 {
                    return Err(CoreError::config(format!("{field}.time[0]"), time[0], "speed history times are since entry and start at 0"));
                }
                for i in 0..time.len() {
                    require_finite(&format!("{field}.time[{i}]"), time[i])?;
                    require_non_negative(&format!("{field}.speed[{i}]"), speed[i])?;
                    if i > 0 && time[i] <= time[i - 1] {
                        return Err(CoreError::config(format!("{field}.time[{i}]"), time[i], "times must be strictly increasing"));
                    }
                }
                if speed.iter().all(|&v| v == 0.0) {
                    return Err(CoreError::config(format!("{field}.speed"), format!("{speed:?}"), "the vehicle never moves (all speeds are 0)"));
                }
                Ok(())
            }
        }
    }
}

crate::run_fields::with_run_fields! {
    /// One vehicle in the run: the vehicle, then the run fields (`crate::run_fields`).
    /// Unknown fields are refused (a misspelt `directon` is not silently defaulted), as in a
    /// train.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct VehicleRunSpec {
        pub vehicle: VehicleSpec,
    }
}

/// Time integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Scheme {
    /// Newmark-beta (average acceleration: gamma = 1/2, beta = 1/4).
    Newmark { gamma: f64, beta: f64 },
    /// Explicit central difference (Newmark gamma = 1/2, beta = 0); dt must be below 2/omega_max.
    CentralDifference,
}

impl Default for Scheme {
    fn default() -> Self {
        Scheme::Newmark { gamma: 0.5, beta: 0.25 }
    }
}

/// What to record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputSpec {
    /// Deck positions [m] for displacement, velocity, acceleration and bending moment
    /// histories; default: midspan of the whole deck.
    #[serde(default)]
    pub positions: Option<Vec<f64>>,
    /// Lateral coordinate y [m] of each output position (positive to the left of +x: a girder
    /// line, the kerb); default: the centre line. Displacement, velocity and acceleration are
    /// those of the deck point `(x, y)`, `w + y phi`; the bending moment is the beam's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_positions: Option<Vec<f64>>,
    /// Record the displacement, velocity and acceleration of every node.
    #[serde(default)]
    pub all_nodes: bool,
    /// Record nodal histories every `every`-th step (decimation for long runs).
    #[serde(default = "default_every")]
    pub every: usize,
    /// Record the energy terms and the work of the moving contacts each step.
    #[serde(default)]
    pub energy: bool,
    /// Which per-step histories are kept (time, wheels, output positions, vehicle DOFs,
    /// energy): `true` (default) every one, `false` none (only the reductions: extremes with
    /// their times, RMS, dynamic amplification, so memory stays flat in run length), or a list
    /// of history names (`record/select.rs`, [`crate::record::select::HISTORY_NAMES`]): only
    /// those, the others empty (no rows), and the recorder does no work for them.
    #[serde(default)]
    pub histories: Histories,
    /// Keep every `history_every`-th step in the histories (decimation; the reductions still
    /// see every step).
    #[serde(default = "default_every")]
    pub history_every: usize,
    /// Whose wheels and DOFs are recorded (histories and reductions): `"all"` (default) or
    /// a list of vehicle indices. A vehicle left out is not recorded, and once it has left
    /// the deck it is no longer integrated (its response would not be seen); with
    /// `energy`, every vehicle is still integrated to the end. Rules: `record/select.rs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicles: Option<Selection<usize>>,
    /// Which reductions are computed: `"all"` (default) or a list of names from
    /// `contact_force`, `displacement`, `velocity`, `acceleration`, `bending_moment`,
    /// `static_displacement`, `static_bending_moment`, `twist`, `vehicles.displacement`,
    /// `vehicles.velocity`, `vehicles.acceleration`, `daf`, `deck_peak`. A quantity left out
    /// is not computed on a step whose histories are not kept; `daf` and `deck_peak` left
    /// out are NaN in the result.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reductions: Option<Selection<String>>,
}

/// `"all"` or a list (of vehicle indices, of reduction names): an [`OutputSpec`] choice.
/// The word is kept as written and checked with the rest of the outputs (`record/select.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Selection<T> {
    Word(String),
    List(Vec<T>),
}

/// `outputs.histories`: `true`, `false` or a list of history names (checked with the rest of
/// the outputs, `record/select.rs`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Histories {
    All(bool),
    Only(Vec<String>),
}

impl Default for Histories {
    fn default() -> Self {
        Histories::All(true)
    }
}

impl From<bool> for Histories {
    fn from(keep: bool) -> Self {
        Histories::All(keep)
    }
}

impl Histories {
    /// Some history is kept (`true`, or a list that is not empty).
    pub fn any(&self) -> bool {
        match self {
            Histories::All(keep) => *keep,
            Histories::Only(names) => !names.is_empty(),
        }
    }
}

fn default_every() -> usize {
    1
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            positions: None,
            lateral_positions: None,
            all_nodes: false,
            every: 1,
            energy: false,
            histories: Histories::All(true),
            history_every: 1,
            vehicles: None,
            reductions: None,
        }
    }
}

/// A whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationSpec {
    /// The structure; `None` runs the vehicles on a rigid road.
    #[serde(default)]
    pub bridge: Option<BridgeSpec>,
    /// Profiles; default: one smooth profile.
    #[serde(default)]
    pub profiles: Vec<ProfileSpec>,
    pub vehicles: Vec<VehicleRunSpec>,
    #[serde(default)]
    pub scheme: Scheme,
    /// Time step [s].
    pub time_step: f64,
    /// Run length [s]; default: until the last wheel has left the deck (or, on a rigid road,
    /// until it has travelled the approach).
    #[serde(default)]
    pub duration: Option<f64>,
    #[serde(default)]
    pub outputs: OutputSpec,
    /// Memory limit [bytes] for the buffers that scale with the input (profiles, model,
    /// recording); default: half of the machine's memory (see [`crate::validate`]).
    #[serde(default)]
    pub memory_limit: Option<f64>,
    /// Which solver runs the case; default Newmark.
    #[serde(default)]
    pub solver: Solver,
    /// The carrier as a track known by its Green's functions (instead of a bridge), with the
    /// ground and receivers beside it (`crate::track::spec`).
    #[serde(default)]
    pub track: Option<crate::track::spec::TrackSpec>,
}

impl BridgeSpec {
    /// The beam with every free FE DOF, the convective contact terms on and the structure
    /// step chosen by `auto` (what a spec that names only `beam` deserialises to).
    pub fn fe(beam: BeamSpec) -> Self {
        BridgeSpec { beam, form: StructureForm::Fe, convective_terms: true, structure_step: Default::default() }
    }
}

impl VehicleRunSpec {
    /// `vehicle` at the constant `speed` [m/s] toward +x from t = 0, its front wheel at the
    /// deck entry, on the centre line, every wheel on profile 0 (the serde defaults of the
    /// run fields).
    pub fn at_speed(vehicle: VehicleSpec, speed: f64) -> Self {
        VehicleRunSpec {
            vehicle,
            speed: Speed::Constant { value: speed },
            entry_time: 0.0,
            direction: crate::run_fields::default_direction(),
            approach_length: 0.0,
            lateral_position: 0.0,
            wheel_profiles: None,
        }
    }
}

impl SimulationSpec {
    /// `vehicles` over `bridge` (`None`: a rigid road) with the time step `time_step` [s] and
    /// every other field at its serde default: one smooth profile, Newmark average
    /// acceleration, until the last wheel has left the deck, the default outputs and memory
    /// limit, the Newmark solver, no track. Change a field with struct update syntax.
    pub fn new(bridge: Option<BridgeSpec>, vehicles: Vec<VehicleRunSpec>, time_step: f64) -> Self {
        SimulationSpec {
            bridge,
            profiles: Vec::new(),
            vehicles,
            scheme: Scheme::default(),
            time_step,
            duration: None,
            outputs: OutputSpec::default(),
            memory_limit: None,
            solver: Solver::default(),
            track: None,
        }
    }
}

/// Which solver runs a case (the same spec runs either way where both apply).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Solver {
    /// Newmark time stepping of the coupled system through the contact seam (every case).
    #[default]
    Newmark,
    /// The semi-analytical solver: exact exponential stepping of the coupled modal system in
    /// first-order form (see the `semi_analytical` module); a modal, simply supported, uniform
    /// bridge (or none) and linear tyre contact only.
    SemiAnalytical(SemiAnalyticalSpec),
}

/// Options of the semi-analytical solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SemiAnalyticalSpec {
    /// Deprecated: give the torsion on the bridge (the beam's `torsional_stiffness` and
    /// `polar_mass_per_length`, `form = bending_torsion_modal`). Still read for a beam without
    /// torsion properties; refused beside them.
    #[serde(default)]
    pub torsion: Option<TorsionSpec>,
    /// How the road's harmonic parts enter each step (see `semi_analytical::harmonic`).
    #[serde(default)]
    pub roughness_integrals: RoughnessIntegrals,
}

/// How the semi-analytical solver integrates a road profile's harmonic parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RoughnessIntegrals {
    /// A harmonic road (the exact harmonic synthesis) in closed form over each step: every
    /// harmonic is `exp(i Omega t)` under a wheel at constant speed, integrated exactly against
    /// each mode (the eccentric flexible vehicle paper's eqs 41-45); other profiles, and wheels
    /// changing speed within a step, by the first-order hold.
    #[default]
    ClosedForm,
    /// Every profile sampled at the step ends and taken linear between them.
    FirstOrderHold,
}

/// Torsion of the bridge (uniform, simply supported without warping restraint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionSpec {
    /// Torsional rigidity G J [N m^2].
    pub torsional_rigidity: f64,
    /// Polar mass moment of inertia per length I_b [kg m^2/m].
    pub polar_inertia: f64,
    /// Number of torsion modes n_T (>= 1).
    pub n_modes: usize,
    /// Modal damping ratio of every torsion mode [-]; default 0.
    #[serde(default)]
    pub damping_ratio: f64,
}

/// Everything a run returns. Matrices are row-major, one row per recorded time.
#[derive(Debug, Clone, Default)]
pub struct SimulationResult {
    /// Time [s], `n_t` values.
    pub time: Vec<f64>,
    /// Per vehicle: name, DOF names, and displacement / velocity / acceleration of its DOFs
    /// from static equilibrium (`n_t x n_dof`) [m, rad, /s, /s^2].
    pub vehicles: Vec<VehicleHistory>,
    /// Per wheel (all vehicles, in order): owning vehicle index.
    pub wheel_vehicle: Vec<usize>,
    /// Static wheel loads W_j [N].
    pub static_wheel_load: Vec<f64>,
    /// `n_t x n_w`: contact force [N] (compression positive), position x [m], road profile
    /// under the wheel r [m], structure displacement under the wheel [m] (0 off the deck).
    pub contact_force: Vec<f64>,
    pub wheel_position: Vec<f64>,
    pub road_input: Vec<f64>,
    pub deflection_under_wheel: Vec<f64>,
    /// Per wheel: did the contact force go negative, and when first (NaN if never).
    pub contact_lost: Vec<bool>,
    pub first_loss_time: Vec<f64>,
    /// Output positions [m] and `n_t x n_p` histories at them.
    pub output_positions: Vec<f64>,
    pub displacement: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub bending_moment: Vec<f64>,
    /// `n_t x n_p` twist phi [rad] of the cross-section at the output positions (rotation
    /// about +x; empty when the bridge has no torsion).
    pub twist: Vec<f64>,
    /// Quasi-static counterparts (static wheel loads at the current positions).
    pub static_displacement: Vec<f64>,
    pub static_bending_moment: Vec<f64>,
    /// Node coordinates [m] and nodal histories (`n_nodal_t x n_nodes`, w only, restrained
    /// nodes included as 0) when `outputs.all_nodes`.
    pub node_x: Vec<f64>,
    pub nodal_time: Vec<f64>,
    pub nodal_displacement: Vec<f64>,
    pub nodal_velocity: Vec<f64>,
    pub nodal_acceleration: Vec<f64>,
    /// `n_nodal_t x n_nodes` rotation dw/dx [rad] at every node (with `outputs.all_nodes`):
    /// with `nodal_displacement` it fixes the deck's cubic Hermite shape between the nodes.
    pub nodal_rotation: Vec<f64>,
    /// `n_t x 7` energy terms [J] named by [`ENERGY_TERMS`] (when `outputs.energy`): kinetic
    /// and strain energy of the structure, kinetic energy of the vehicles (and of contact
    /// masses), suspension and tyre strain energy, gravity potential of the vehicles (and the
    /// potential of applied wheel loads), and the work done by the moving contacts,
    /// `int sum_j P_j x'_j (w'(x_j) + r'(x_j)) dt` (trapezoidal rule). Energy balance:
    /// the sum of the first six minus their initial sum equals the last.
    pub energy: Vec<f64>,
    /// The deck's overall peak displacement [m] (signed: the value of largest |w| over the
    /// nodes and the run), where [m] and when [s] it occurred; NaN without a bridge.
    pub deck_peak_displacement: f64,
    pub deck_peak_x: f64,
    pub deck_peak_time: f64,
    /// Dynamic amplification per output position: max |dynamic| / max |quasi-static|
    /// (NaN where the quasi-static response is identically zero, e.g. over a support).
    pub daf_displacement: Vec<f64>,
    pub daf_bending_moment: Vec<f64>,
    /// Number of time steps taken.
    pub n_steps: usize,
    /// Online reductions over every step, named `quantity.reducer` (`contact_force.max`,
    /// `displacement.peak`, `displacement.peak_time`, `acceleration.rms`,
    /// `vehicles[0].acceleration.rms`, ...), present whether or not histories are kept.
    pub reductions: Vec<NamedArray>,
    /// Receivers beside a track (`track.receivers`): names, coordinates [m], and `n_rt x n_R`
    /// vertical free-field displacement [m] (upward positive), velocity [m/s] and
    /// acceleration [m/s^2].
    pub receiver_names: Vec<String>,
    /// Times [s] of the receiver histories (every `track.receiver_every`-th step).
    pub receiver_time: Vec<f64>,
    pub receiver_x: Vec<f64>,
    pub receiver_y: Vec<f64>,
    pub receiver_displacement: Vec<f64>,
    pub receiver_velocity: Vec<f64>,
    pub receiver_acceleration: Vec<f64>,
    /// The horizontal free field at the receivers, when asked
    /// (`track.receiver_components = ["x", "y", "z"]`; empty otherwise): `n_rt x n_R`
    /// displacement [m], velocity [m/s] and acceleration [m/s^2] along the track (`_x`, the
    /// run's x) and across it (`_y`, positive to the left of +x).
    pub receiver_displacement_x: Vec<f64>,
    pub receiver_displacement_y: Vec<f64>,
    pub receiver_velocity_x: Vec<f64>,
    pub receiver_velocity_y: Vec<f64>,
    pub receiver_acceleration_x: Vec<f64>,
    pub receiver_acceleration_y: Vec<f64>,
}

/// Names of the columns of [`SimulationResult::energy`].
pub const ENERGY_TERMS: [&str; 7] =
    ["bridge_kinetic", "bridge_strain", "vehicle_kinetic", "suspension_strain", "tyre_strain", "gravity_potential", "contact_work"];

#[derive(Debug, Clone, Default)]
pub struct VehicleHistory {
    pub name: String,
    pub dof_names: Vec<String>,
    pub displacement: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

impl SimulationResult {
    /// The one table of what a run returns: every array with its name, dimensions, shape and
    /// unit (the binding converts it in one loop). Per-vehicle arrays are named
    /// `vehicles[i].name`, `vehicles[i].dof_names`, `vehicles[i].displacement`, ...; the
    /// reductions follow the histories. Histories not kept have a zero-length time dimension.
    pub fn into_table(self) -> Vec<NamedArray> {
        let n_t = self.time.len();
        let n_w = self.wheel_vehicle.len();
        let n_p = self.output_positions.len();
        let n_nodes = self.node_x.len();
        let n_nt = self.nodal_time.len();
        let mut t = vec![NamedArray::f64("time", &["time"], "s", self.time, &[n_t])];
        for (i, v) in self.vehicles.into_iter().enumerate() {
            let n = v.dof_names.len();
            t.push(NamedArray::new(format!("vehicles[{i}].name"), &[], "", Values::Text(vec![v.name]), &[]));
            t.push(NamedArray::new(format!("vehicles[{i}].dof_names"), &["dof"], "", Values::Text(v.dof_names), &[n]));
            // Units per DOF (m or rad) follow from the DOF names; "" here.
            for (q, h) in [("displacement", v.displacement), ("velocity", v.velocity), ("acceleration", v.acceleration)] {
                let rows = h.len().checked_div(n).unwrap_or(n_t);
                t.push(NamedArray::f64(format!("vehicles[{i}].{q}"), &["time", "dof"], "", h, &[rows, n]));
            }
        }
        t.push(NamedArray::new("wheel_vehicle", &["wheel"], "", Values::Index(self.wheel_vehicle), &[n_w]));
        t.push(NamedArray::f64("static_wheel_load", &["wheel"], "N", self.static_wheel_load, &[n_w]));
        for (name, unit, h) in [
            ("contact_force", "N", self.contact_force),
            ("wheel_position", "m", self.wheel_position),
            ("road_input", "m", self.road_input),
            ("deflection_under_wheel", "m", self.deflection_under_wheel),
        ] {
            // A history not asked for (`outputs.histories`) has no rows, its columns kept.
            let rows = h.len().checked_div(n_w).unwrap_or(n_t);
            t.push(NamedArray::f64(name, &["time", "wheel"], unit, h, &[rows, n_w]));
        }
        t.push(NamedArray::new("contact_lost", &["wheel"], "", Values::Bool(self.contact_lost), &[n_w]));
        t.push(NamedArray::f64("first_loss_time", &["wheel"], "s", self.first_loss_time, &[n_w]));
        t.push(NamedArray::f64("output_positions", &["position"], "m", self.output_positions, &[n_p]));
        for (name, unit, h) in [
            ("displacement", "m", self.displacement),
            ("velocity", "m/s", self.velocity),
            ("acceleration", "m/s^2", self.acceleration),
            ("bending_moment", "N m", self.bending_moment),
            ("static_displacement", "m", self.static_displacement),
            ("static_bending_moment", "N m", self.static_bending_moment),
        ] {
            let rows = h.len().checked_div(n_p).unwrap_or(n_t);
            t.push(NamedArray::f64(name, &["time", "position"], unit, h, &[rows, n_p]));
        }
        let n_twist = if self.twist.is_empty() { 0 } else { n_p };
        t.push(NamedArray::f64("twist", &["time", "position"], "rad", self.twist, &[n_t, n_twist]));
        let n_r = self.receiver_x.len();
        let n_rt = self.receiver_time.len();
        t.push(NamedArray::new("receiver_names", &["receiver"], "", Values::Text(self.receiver_names), &[n_r]));
        t.push(NamedArray::f64("receiver_time", &["receiver_time"], "s", self.receiver_time, &[n_rt]));
        t.push(NamedArray::f64("receiver_x", &["receiver"], "m", self.receiver_x, &[n_r]));
        t.push(NamedArray::f64("receiver_y", &["receiver"], "m", self.receiver_y, &[n_r]));
        for (name, unit, h) in [
            ("receiver_displacement", "m", self.receiver_displacement),
            ("receiver_velocity", "m/s", self.receiver_velocity),
            ("receiver_acceleration", "m/s^2", self.receiver_acceleration),
        ] {
            t.push(NamedArray::f64(name, &["receiver_time", "receiver"], unit, h, &[n_rt, n_r]));
        }
        // The horizontal components: no rows when not asked.
        for (name, unit, h) in [
            ("receiver_displacement_x", "m", self.receiver_displacement_x),
            ("receiver_displacement_y", "m", self.receiver_displacement_y),
            ("receiver_velocity_x", "m/s", self.receiver_velocity_x),
            ("receiver_velocity_y", "m/s", self.receiver_velocity_y),
            ("receiver_acceleration_x", "m/s^2", self.receiver_acceleration_x),
            ("receiver_acceleration_y", "m/s^2", self.receiver_acceleration_y),
        ] {
            let rows = h.len().checked_div(n_r).unwrap_or(0);
            t.push(NamedArray::f64(name, &["receiver_time", "receiver"], unit, h, &[rows, n_r]));
        }
        t.push(NamedArray::f64("node_x", &["node"], "m", self.node_x, &[n_nodes]));
        t.push(NamedArray::f64("nodal_time", &["nodal_time"], "s", self.nodal_time, &[n_nt]));
        for (name, unit, h) in [
            ("nodal_displacement", "m", self.nodal_displacement),
            ("nodal_velocity", "m/s", self.nodal_velocity),
            ("nodal_acceleration", "m/s^2", self.nodal_acceleration),
            ("nodal_rotation", "rad", self.nodal_rotation),
        ] {
            t.push(NamedArray::f64(name, &["nodal_time", "node"], unit, h, &[n_nt, n_nodes]));
        }
        let n_e = self.energy.len() / ENERGY_TERMS.len();
        t.push(NamedArray::f64("energy", &["time", "energy_term"], "J", self.energy, &[n_e, ENERGY_TERMS.len()]));
        t.push(NamedArray::new(
            "energy_terms",
            &["energy_term"],
            "",
            Values::Text(ENERGY_TERMS.iter().map(|s| s.to_string()).collect()),
            &[ENERGY_TERMS.len()],
        ));
        t.push(NamedArray::f64("deck_peak.displacement", &[], "m", vec![self.deck_peak_displacement], &[]));
        t.push(NamedArray::f64("deck_peak.x", &[], "m", vec![self.deck_peak_x], &[]));
        t.push(NamedArray::f64("deck_peak.time", &[], "s", vec![self.deck_peak_time], &[]));
        t.push(NamedArray::f64("daf_displacement", &["position"], "", self.daf_displacement, &[n_p]));
        t.push(NamedArray::f64("daf_bending_moment", &["position"], "", self.daf_bending_moment, &[n_p]));
        t.push(NamedArray::new("n_steps", &[], "", Values::Index(vec![self.n_steps]), &[]));
        t.extend(self.reductions);
        t
    }
}
