//! A track run (`SimulationSpec.track`): its rules and tables, prepared once
//! ([`prepare`]), and its time loop ([`step_and_record`]): the coupled step with the
//! Green's-function track as carrier, the vehicles' Newmark blocks, the recorder and the
//! receivers. (Above `coupling` and `simulation` in the module layers; `crate::track` holds
//! the pieces and the spec.)
//!
//! Decisions:
//! - A run has a bridge or a track, not both (a bridge on a track is a later carrier).
//! - The Toeplitz kernels need every contact on a rail line to move at one constant speed
//!   from `t = 0`: every vehicle of a track run has a constant speed, the same value and
//!   direction, and entry time 0. Speed histories, entry times and several speeds on a track
//!   take the direct sum over the moving distances: `track.method = "reference"`
//!   (`track_reference_run.rs`); here they are refused, naming that option.
//! - Every contact law of the coupled step works on a track: the nonlinear Hertz contact with
//!   loss of contact (flagged per wheel with its first time) is solved by Newton's method with
//!   the track's current compliance `B` (`coupling/hertz.rs`).
//! - The vehicle's DOFs are measured from its static equilibrium on the track (the track's
//!   steady deflection under the initial forces is in `deflection_under_wheel`, not in the
//!   vehicle's displacement; see `track/carrier.rs`).

use crate::contact::Carrier;
use crate::coupling::hertz::ContactLaw;
use crate::coupling::kinematics::Kinematics;
use crate::coupling::step::{Contact, CoupledStep};
use crate::error::{CoreError, Result};
use crate::excitation::Profile;
use crate::record::{Recorder, VehicleEnergyData};
use crate::simulation::{SimulationResult, SimulationSpec, Speed};
use crate::track::carrier::{GreensCarrier, PreparedTrack, Tabulation, TrackContact};
use crate::track::greens::SurfacePoint;
use crate::track::receivers::{Decimator, PreparedReceivers, ReceiverState, SourceContact};
use crate::track::spec::{TrackProviders, TrackSpec};
use crate::vehicle::{NewmarkVehicle, Vehicle};

/// A track run's tables, prepared once.
pub struct PreparedTrackRun {
    pub track: PreparedTrack,
    pub receivers: Option<PreparedReceivers>,
    pub(crate) sources: Vec<SourceContact>,
    pub(crate) line_of: Vec<usize>,
    pub(crate) receiver_names: Vec<String>,
    pub(crate) receiver_every: usize,
    /// `TrackSpec::parallel_receivers` (`None`: by size).
    pub(crate) parallel_receivers: Option<bool>,
}

/// Number of lags of a kernel `duration` [s] long at step `dt` (at least 2; either recurrence).
pub(crate) fn lags(duration: f64, dt: f64) -> usize {
    ((duration / dt).ceil() as usize + 1).max(2)
}

/// The rules of every track run, either recurrence: the track's own, no bridge beside it, no
/// energy output.
pub(crate) fn run_rules(run: &SimulationSpec, spec: &TrackSpec) -> Result<()> {
    spec.validate("track")?;
    if run.bridge.is_some() {
        return Err(CoreError::config("track", "a track and a bridge", "a run has either a bridge or a track, not both"));
    }
    if run.outputs.energy {
        return Err(CoreError::config(
            "outputs.energy",
            true,
            "energy terms are not available on a track (the Green's functions carry no energy of the track)",
        ));
    }
    Ok(())
}

/// The kernel-length rule of either recurrence: the response under every wheel must settle
/// within the kernel (`settling` = the largest relative change over the kernel's last tenth
/// and its wheel).
pub(crate) fn require_settled((worst, j): (f64, usize), kernel_duration: f64) -> Result<()> {
    if worst > 1e-3 {
        return Err(CoreError::config(
            "track.kernel_duration",
            kernel_duration,
            format!("too short: the response under wheel {j} still changes by {:.2e} of its value over the kernel's last tenth; give a longer kernel (it must settle within it)", worst),
        ));
    }
    Ok(())
}

/// Check the run's rules for a track and tabulate its providers.
#[allow(clippy::too_many_arguments)]
pub fn prepare(
    run: &SimulationSpec,
    spec: &TrackSpec,
    providers: &TrackProviders,
    contacts: &[Contact],
    kinematics: &[Kinematics],
    dt: f64,
    n_steps: usize,
) -> Result<PreparedTrackRun> {
    run_rules(run, spec)?;
    // One constant speed for every vehicle from t = 0 (module doc).
    let mut speed: Option<f64> = None;
    for (i, (v, kin)) in run.vehicles.iter().zip(kinematics).enumerate() {
        let Speed::Constant { value } = v.speed else {
            return Err(CoreError::config(
                format!("vehicles[{i}].speed"),
                "a speed history",
                "the Toeplitz fast path needs a constant speed (a speed history on a track runs with track.method = \"reference\")",
            ));
        };
        if v.entry_time != 0.0 {
            return Err(CoreError::config(
                format!("vehicles[{i}].entry_time"),
                v.entry_time,
                "the Toeplitz fast path needs every vehicle moving from t = 0 (entry times on a track run with track.method = \"reference\")",
            ));
        }
        let signed = kin.direction() * value;
        match speed {
            None => speed = Some(signed),
            Some(s) if (s - signed).abs() <= 1e-12 * s.abs().max(1.0) => {}
            Some(s) => {
                return Err(CoreError::config(
                    format!("vehicles[{i}].speed.value"),
                    value,
                    format!("the Toeplitz fast path needs one speed and direction for every vehicle (vehicles[0]: {s} m/s signed); several speeds on a track run with track.method = \"reference\""),
                ))
            }
        }
    }
    let v = speed.unwrap_or(0.0);
    let tcs: Vec<TrackContact> = contacts
        .iter()
        .map(|c| {
            let kin = &kinematics[c.vehicle];
            TrackContact { x0: kin.motion(0.0).x + kin.direction() * c.x_offset, y: c.y, speed: v }
        })
        .collect();
    let n_lags = lags(spec.kernel_duration, dt);
    let tab = Tabulation { dt, n_lags, distance_step: spec.distance_step, quadrature: spec.quadrature };
    let track = PreparedTrack::new(providers.rail.as_ref(), &tcs, tab, spec.engine.unwrap_or_default(), "track.rail")?;
    // Kernels and force histories per source: a contact on a periodic track is one source per
    // load position of the family (`track/periodic.rs`).
    let pairs: usize = track.lines.iter().map(|l| l.kernels.h.len()).sum();
    let sources: usize = track.lines.iter().map(|l| l.kernels.n_src).sum();
    crate::validate::claim("track.kernel_duration", spec.kernel_duration, "the pair kernels of the track", 8.0 * 3.0 * pairs as f64 * n_lags as f64)?;
    // The force history is a window of at most 2 K + 1 steps (`convolution.rs`), one column
    // per source (a periodic track has one source per load position in the bay).
    let history_rows = (n_steps + 1).min(2 * n_lags + 1) as f64;
    crate::validate::claim("duration", n_steps as f64 * dt, "the track's force history", 8.0 * history_rows * sources as f64)?;
    require_settled(track.settling(), spec.kernel_duration)?;
    let mut line_of = vec![0; contacts.len()];
    for (l, line) in track.lines.iter().enumerate() {
        for &j in &line.contacts {
            line_of[j] = l;
        }
    }
    let sources: Vec<SourceContact> = tcs.iter().zip(&line_of).map(|(c, &l)| SourceContact { line: l, x0: c.x0, speed: v }).collect();
    let receivers = {
        let t_end = n_steps as f64 * dt;
        let xs: Vec<f64> = tcs.iter().flat_map(|c| [c.x0, c.x0 + v * t_end]).collect();
        let x_range = (xs.iter().cloned().fold(f64::INFINITY, f64::min), xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
        let lines: Vec<f64> = track.lines.iter().map(|l| l.y).collect();
        prepare_receivers(spec, providers, &lines, &sources, x_range, v.abs(), dt, n_steps)?
    };
    let receiver_names = spec.receivers.iter().enumerate().map(|(i, r)| r.name.clone().unwrap_or_else(|| format!("r{i}"))).collect();
    Ok(PreparedTrackRun {
        track,
        receivers,
        sources,
        line_of,
        receiver_names,
        receiver_every: spec.receiver_every,
        parallel_receivers: spec.parallel_receivers,
    })
}

/// The receivers of either recurrence (`None` without a ground or without receivers): the
/// source spacing against the ground's band limit at the fastest speed `v_max` [m/s], the
/// receivers' histories claimed, the ground tabulated for source points over `x_range` [m]
/// on the rail lines at `lines` [m], every `spec.receiver_every` steps of `dt` [s].
#[allow(clippy::too_many_arguments)]
pub(crate) fn prepare_receivers(
    spec: &TrackSpec,
    providers: &TrackProviders,
    lines: &[f64],
    sources: &[SourceContact],
    x_range: (f64, f64),
    v_max: f64,
    dt: f64,
    n_steps: usize,
) -> Result<Option<PreparedReceivers>> {
    let (Some(g), false) = (&providers.ground, spec.receivers.is_empty()) else {
        return Ok(None);
    };
    let points: Vec<SurfacePoint> = spec.receivers.iter().map(|r| SurfacePoint { x: r.x, y: r.y }).collect();
    let dt_g = dt * spec.receiver_every as f64;
    let n_g = lags(spec.ground_duration, dt_g);
    let spacing = crate::track::receivers::source_spacing(g.as_ref(), spec.source_spacing, v_max, "track.source_spacing", "track.ground")?;
    // Four arrays of every step a component (the ring and u, v, a); x and y add two components.
    let components = if spec.horizontal_components("track")? { 3.0 } else { 1.0 };
    let bytes = components * 8.0 * 4.0 * (n_steps as f64 + 1.0) * points.len() as f64;
    crate::validate::claim("track.receivers", points.len(), "the receiver histories", bytes)?;
    let prepared =
        PreparedReceivers::new(g.as_ref(), &points, lines, sources, x_range, spacing, dt_g, n_g, spec.quadrature, "track.ground", "track.receivers")?;
    Ok(Some(with_components(prepared, spec, g.as_ref(), dt_g, n_g)?))
}

/// The time loop of a track run: the coupled step with the track as carrier, the vehicles'
/// Newmark blocks, the recorder, and the receivers.
#[allow(clippy::too_many_arguments)]
pub fn step_and_record(
    prepared: &PreparedTrackRun,
    spec: &SimulationSpec,
    profiles: &[Profile],
    kinematics: Vec<Kinematics>,
    vehicles: &[Vehicle],
    sides: Vec<NewmarkVehicle>,
    contacts: Vec<Contact>,
    energy: Vec<VehicleEnergyData>,
    initial_forces: &[f64],
    contact_laws: &[ContactLaw],
    dt: f64,
    n_steps: usize,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<SimulationResult> {
    let carrier = prepared.track.carrier(initial_forces, n_steps);
    // Each wheel's contact law (nonlinear Hertz too: its Newton solve sees the track's current
    // compliance `B` as the carrier's `H`, `coupling/hertz.rs`).
    let mut stepper = CoupledStep::new(Some(carrier), profiles, kinematics, sides, contacts, initial_forces, dt)?.with_contact_laws(contact_laws)?;
    let mut recorder = Recorder::new(spec, None, &[], vehicles, n_steps, energy)?;
    let every = prepared.receiver_every;
    let dt_g = dt * every as f64;
    let mut receivers = prepared.receivers.as_ref().map(|r| {
        let mut state = r.start(&prepared.sources, initial_forces, dt_g, n_steps / every + 1);
        state.parallel = crate::track::receivers::parallel_by_size(prepared.parallel_receivers, r, initial_forces.len());
        (r, state, Decimator::new(every, initial_forces))
    });
    let n_c = initial_forces.len();
    let (mut xs, mut fs) = (vec![0.0; n_c], vec![0.0; n_c]);
    // The wheels' state at t = 0: the track in its steady state under the initial forces.
    let w0: Vec<f64> = match stepper.carrier() {
        Some(c) => (0..n_c).map(|j| c.response_under(j).0).collect(),
        None => vec![0.0; n_c],
    };
    for (w, u) in stepper.wheels.iter_mut().zip(w0) {
        w.w = u;
    }
    recorder.record(&stepper);
    record_receivers(&prepared.line_of, &stepper, 0, &mut receivers, &mut xs, &mut fs);
    let report_every = (n_steps / 200).max(1);
    let mut n = 0;
    while n < n_steps {
        // The loop over the steps is shared with the streamed run (`record::advance`).
        let to = ((n / report_every + 1) * report_every).min(n_steps);
        let mut each = |st: &CoupledStep<'_, GreensCarrier, NewmarkVehicle>| record_receivers(&prepared.line_of, st, 0, &mut receivers, &mut xs, &mut fs);
        crate::record::advance(&mut stepper, &mut recorder, n, to, Some(&mut each))?;
        n = to;
        if !progress(n, n_steps) {
            return Err(CoreError::Solver { step: n, time: stepper.time, message: "interrupted".into() });
        }
    }
    let mut out = recorder.finish(n_steps);
    finish_receivers(&mut out, receivers, &prepared.line_of, &prepared.receiver_names, dt_g);
    Ok(out)
}

/// The receivers' horizontal kernels when the run asks for them (`track.receiver_components`),
/// for either recurrence.
pub(crate) fn with_components(
    prepared: PreparedReceivers,
    spec: &TrackSpec,
    ground: &dyn crate::track::greens::GreensFunction,
    dt_g: f64,
    n_g: usize,
) -> Result<PreparedReceivers> {
    if spec.horizontal_components("track")? {
        prepared.with_horizontal(ground, dt_g, n_g, spec.quadrature, "track.ground", "track.receiver_components")
    } else {
        Ok(prepared)
    }
}

/// The receivers' last decimated rows and their histories into the result (either recurrence).
pub(crate) fn finish_receivers(
    out: &mut SimulationResult,
    receivers: Option<(&PreparedReceivers, ReceiverState, Decimator)>,
    line_of: &[usize],
    names: &[String],
    dt_g: f64,
) {
    if let Some((r, mut state, mut dec)) = receivers {
        while let Some(m) = dec.finish() {
            r.record(&mut state, m, line_of, &dec.xs, &dec.fs);
        }
        let n_r = r.n_receivers();
        if let Some([(ux, vx, ax), (uy, vy, ay)]) = state.horizontal_histories(n_r, dt_g) {
            (out.receiver_displacement_x, out.receiver_velocity_x, out.receiver_acceleration_x) = (ux, vx, ax);
            (out.receiver_displacement_y, out.receiver_velocity_y, out.receiver_acceleration_y) = (uy, vy, ay);
        }
        let (u, v, a) = state.finish(n_r, dt_g);
        out.receiver_time = (0..u.len() / n_r.max(1)).map(|m| m as f64 * dt_g).collect();
        out.receiver_x = r.receivers.iter().map(|p| p.x).collect();
        out.receiver_y = r.receivers.iter().map(|p| p.y).collect();
        out.receiver_names = names.to_vec();
        out.receiver_displacement = u;
        out.receiver_velocity = v;
        out.receiver_acceleration = a;
    }
}

/// Add step `n`'s contact forces to the receivers and record them.
fn record_receivers(
    line_of: &[usize],
    st: &CoupledStep<'_, GreensCarrier, NewmarkVehicle>,
    n: usize,
    rec: &mut Option<(&PreparedReceivers, ReceiverState, Decimator)>,
    xs: &mut [f64],
    fs: &mut [f64],
) {
    let _ = n;
    if let Some((r, state, dec)) = rec.as_mut() {
        for (j, w) in st.wheels.iter().enumerate() {
            xs[j] = w.x;
            fs[j] = w.contact_force;
        }
        if let Some(m) = dec.push(xs, fs) {
            r.record(state, m, line_of, &dec.xs, &dec.fs);
        }
    }
}
