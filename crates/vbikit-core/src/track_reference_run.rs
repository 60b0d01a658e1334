//! The reference path of a track run (`track.method = "reference"`): the original
//! vehicle–track–soil recurrence as written (eqs 26–44 of the scheme). The vehicles are
//! integrated by central differences with their DOFs split into internal ones `x1` (every
//! vehicle DOF: bodies, bogies, wheelsets) and contact ones `x2` (the rail surface under each
//! wheel, kinematically prescribed: `x2 = x_N + u_2t`, profile plus track displacement, eq 15);
//! the track by the direct history sum over the actual moving distances
//! (`track/reference.rs`). Each step `n`:
//!
//! ```text
//! u_2t(n) = A^(n) + B^(n) R(n)                    (upward fluctuation, A^ = u_ref - A - held)
//! W12 = C12 B^' + K12 B^          W22 = I - (M22 B^'' + C22 B^' + K22 B^)
//! F12 = -(G12 + D12)              F22 = W + G22 + D22      (G: profile, D: history A^)
//! W0 = W12 W22^-1,  M0 = M11,  C0 = C11 + W0 C21,  K0 = K11 + W0 K21,  F = F12 - W0 F22
//! S_MC x1(n+1) = dT F + S_MK x1(n) + S_CM x1(n-1)                                (eq 42)
//! R(n) = W22^-1 [F22 + C21 x1'(n) + K21 x1(n)]                                    (eq 44)
//! ```
//!
//! with `x1', x1''` the central differences (35–36) and the start (38) from rest. In the
//! crate's sign convention (displacements upward, `R` compression pushing the vehicle up) the
//! partition of a wheel `j` on DOF `d` with contact stiffness `k`, damping `c` and a mass `m`
//! rigidly following the contact is `K11 = K + k e_d e_d^T`, `K12 = -k e_d`, `K22 = k`,
//! `C..` alike, `M12 = 0`, `M22 = m`, and `R - W = K21 x1 + C21 x1' + K22 x2 + C22 x2' + M22 x2''`
//! (the paper writes the same with downward displacements, hence its signs).
//!
//! Decisions:
//! - **Central differences only** (`scheme = central_difference`, refused otherwise): the
//!   scheme is explicit in `x1`, and with the same integrator the fast path (Newmark with
//!   `gamma = 1/2, beta = 0` *is* the central-difference method) gives the same numbers to
//!   round-off at constant speed (tests: `tests/track_reference.rs`); against the fast path
//!   with average-acceleration Newmark the difference falls at second order as `dt` halves.
//! - **Derivatives of A and B** (needed only by contact damping or a contact mass, `C12, C22,
//!   M22`) are not the kernels' time derivatives (the rail's impulse response rises like
//!   `sqrt t`, its derivative is singular at `t = 0`) but the backward differences of the
//!   displacement under the moving contact the fast path uses (`carrier.rs`):
//!   `A^' = (3 A^ - 4 u(n-1) + u(n-2)) / (2 dT)`, `B^' = 3 B^ / (2 dT)`,
//!   `A^'' = (A^ - 2 u(n-1) + u(n-2)) / dT^2`, `B^'' = B^ / dT^2`.
//! - **Entry times.** A vehicle joins the run at its entry step (the first with
//!   `t_n >= entry_time`); before it, it is held in its static equilibrium (contact forces at
//!   their initial values, no response) while its loads approach along the track at its entry
//!   speed (the track's prehistory, `track/reference.rs`). Its contact displacements are
//!   measured from the track's deflection under it at its entry (with its own and every held
//!   contact at its initial force, the others at their last forces): at `t0 = 0` the steady
//!   deflection the fast path measures from. So a run with `t0 > 0` is the `t0 = 0` run
//!   shifted in time.
//! - **Speed histories** move the contacts by their kinematics (exact positions); the
//!   profile's time derivatives follow eq 16 (`r' = r_x v`, `r'' = r_xx v^2 + r_x a`).
//! - Every step is recorded, then reduced (`record::reduce_histories`) and decimated as
//!   `outputs.history_every` / `outputs.histories` ask. Not streamed or checkpointed (refused
//!   by the streamed and checkpointed runs, naming `track.method`).
//! - **Memory grows with the run's length**: per step `8 (1 + 4 n_c + 3 n_z)` bytes of
//!   histories ([`recording_bytes_per_step`]: time; force, position, profile and deflection
//!   of each of the `n_c` contacts; displacement, velocity and acceleration of each of the
//!   `n_z` vehicle DOFs), `16 n_c` of the track's positions and forces (`track/reference.rs`),
//!   and `32` a receiver (its histories). A tram (8 contacts, 17 DOFs) without receivers:
//!   672 + 128 = 800 bytes a step, 80 MB for 10^5 steps. All three are claimed at validation (`validate::claim`): a run too
//!   long for the memory limit is refused naming `duration` (or `time_step`, or
//!   `track.receivers`).
//! - **Linear contacts only.** The scheme is linear in the contact forces (eq 44 is one
//!   linear solve a step); a nonlinear Hertz wheel is refused naming its contact (the fast
//!   path solves it by Newton's method with the track's current compliance).
//! - `track.engine` is the fast path's history engine: the direct sum here takes `direct` or
//!   nothing, and `fast` is refused (no Toeplitz kernels to convolve by FFT).
//! - Each step solves small dense systems (contacts, vehicle DOFs on the track) with
//!   nalgebra's LU; the cost is the history sum (`O(K)` per pair and step).

use nalgebra::{DMatrix, DVector};

use crate::coupling::kinematics::Kinematics;
use crate::coupling::step::Contact;
use crate::error::{CoreError, Result};
use crate::excitation::Profile;
use crate::simulation::{Scheme, SimulationResult, SimulationSpec, Speed, VehicleHistory};
use crate::track::carrier::Engine;
use crate::track::receivers::{Decimator, PreparedReceivers, SourceContact};
use crate::track::reference::{ForceHistory, ReferenceTrack};
use crate::track::spec::{TrackProviders, TrackSpec};
use crate::vehicle::{NewmarkVehicle, Vehicle, VehicleSpec};

/// A reference track run's tables, prepared once.
pub struct PreparedReference {
    pub track: ReferenceTrack,
    pub receivers: Option<PreparedReceivers>,
    sources: Vec<SourceContact>,
    receiver_names: Vec<String>,
    receiver_every: usize,
    /// First step of each vehicle (its entry).
    entry_step: Vec<usize>,
}

/// A vehicle's speed at its entry [m/s] (the speed law's value at 0).
fn entry_speed(speed: &Speed) -> f64 {
    match speed {
        Speed::Constant { value } => *value,
        Speed::History { speed, .. } => speed.first().copied().unwrap_or(0.0),
    }
}

/// The largest speed [m/s] of a speed law (its largest node for a piecewise-linear history).
fn max_speed(speed: &Speed) -> f64 {
    match speed {
        Speed::Constant { value } => value.abs(),
        Speed::History { speed, .. } => speed.iter().fold(0.0f64, |m, v| m.max(v.abs())),
    }
}

/// Position of a vehicle's reference point at `t` [s] on a track: its kinematics from its entry,
/// before it the approach at its entry speed (module doc).
fn reference_point(kin: &Kinematics, entry_time: f64, v0: f64, t: f64) -> f64 {
    if t >= entry_time {
        kin.motion(t).x
    } else {
        kin.x_start() + kin.direction() * v0 * (t - entry_time)
    }
}

/// Check the reference path's rules and tabulate its providers.
#[allow(clippy::too_many_arguments)]
pub fn prepare(
    run: &SimulationSpec,
    spec: &TrackSpec,
    providers: &TrackProviders,
    vehicles: &[Vehicle],
    contacts: &[Contact],
    kinematics: &[Kinematics],
    dt: f64,
    n_steps: usize,
) -> Result<PreparedReference> {
    crate::track_run::run_rules(run, spec)?;
    let central = match run.scheme {
        Scheme::CentralDifference => true,
        Scheme::Newmark { gamma, beta } => gamma == 0.5 && beta == 0.0,
    };
    if !central {
        return Err(CoreError::config(
            "scheme",
            format!("{:?}", run.scheme),
            "track.method = \"reference\" integrates the vehicles by central differences, as the original scheme: use scheme = central_difference",
        ));
    }
    if spec.engine == Some(Engine::Fast) {
        return Err(CoreError::config(
            "track.engine",
            "fast",
            "track.method = \"reference\" sums the history directly over the actual moving distances (its kernels are not Toeplitz, so there is no FFT convolution to take): leave track.engine out or give \"direct\"",
        ));
    }
    for (i, v) in vehicles.iter().enumerate() {
        if let Some(j) = v.wheels.iter().position(|w| !w.contact.is_linear()) {
            let field = match run.vehicles[i].vehicle {
                VehicleSpec::RailWagon(_) => format!("vehicles[{i}].vehicle.contact"),
                _ => format!("vehicles[{i}].vehicle.wheels[{j}].contact"),
            };
            return Err(CoreError::config(
                field,
                "nonlinear Hertz",
                "track.method = \"reference\" is the scheme as written, linear in the contact forces (eq 44 gives them by one linear solve a step, with no loss of contact): a nonlinear Hertz contact runs on the fast path (track.method = \"toeplitz\"), which solves it by Newton's method with the track's current compliance",
            ));
        }
    }
    let entry: Vec<(f64, f64)> = run.vehicles.iter().map(|v| (v.entry_time, entry_speed(&v.speed))).collect();
    let entry_step: Vec<usize> = entry.iter().map(|&(t0, _)| ((t0 / dt) - 1e-9).ceil().max(0.0) as usize).collect();
    let n_lags = crate::track_run::lags(spec.kernel_duration, dt);
    let position = |j: usize, m: i64| {
        let c = &contacts[j];
        let kin = &kinematics[c.vehicle];
        let (t0, v0) = entry[c.vehicle];
        reference_point(kin, t0, v0, m as f64 * dt) + kin.direction() * c.x_offset
    };
    let ys: Vec<f64> = contacts.iter().map(|c| c.y).collect();
    // Every step is recorded before the reductions (module doc): claimed like the other runs'
    // histories, named by the run's length.
    let n_dof: usize = vehicles.iter().map(|v| v.n_dof()).sum();
    let (run_field, run_value) = if run.duration.is_some() { ("duration", n_steps as f64 * dt) } else { ("time_step", dt) };
    crate::validate::claim(
        run_field,
        run_value,
        "the reference path's every-step histories",
        recording_bytes_per_step(contacts.len(), n_dof) * (n_steps as f64 + 1.0),
    )?;
    let track = ReferenceTrack::new(providers.rail.as_ref(), &ys, &position, n_steps, dt, n_lags, spec.distance_step, spec.quadrature, "track.rail")?;
    crate::track_run::require_settled(track.settling(), spec.kernel_duration)?;
    let sources: Vec<SourceContact> = contacts
        .iter()
        .enumerate()
        .map(|(j, c)| SourceContact { line: track.line_of[j], x0: track.position(j, 0), speed: kinematics[c.vehicle].direction() * entry[c.vehicle].1 })
        .collect();
    let receivers = {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..contacts.len() {
            for m in [0, n_steps as i64] {
                let x = track.position(j, m);
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        let lines: Vec<f64> = track.lines.iter().map(|l| l.y).collect();
        // The spacing rule with the fastest speed of the run (a speed history is piecewise
        // linear: its largest node), from the spec, so that a constant-speed run takes the
        // same spacing as the fast path, bit for bit.
        let v_max = run.vehicles.iter().map(|v| max_speed(&v.speed)).fold(0.0f64, f64::max);
        crate::track_run::prepare_receivers(spec, providers, &lines, &sources, (lo, hi), v_max, dt, n_steps)?
    };
    let receiver_names = spec.receivers.iter().enumerate().map(|(i, r)| r.name.clone().unwrap_or_else(|| format!("r{i}"))).collect();
    Ok(PreparedReference { track, receivers, sources, receiver_names, receiver_every: spec.receiver_every, entry_step })
}

/// Bytes a step of the every-step histories (module doc): the time, four values a contact
/// (force, position, profile, deflection) and three a vehicle DOF.
pub(crate) fn recording_bytes_per_step(n_contacts: usize, n_dof: usize) -> f64 {
    8.0 * (1 + 4 * n_contacts + 3 * n_dof) as f64
}

/// One vehicle's partitioned matrices (module doc).
struct Partition {
    /// Offset of its DOFs in the stacked DOF vector.
    offset: usize,
    m11: DMatrix<f64>,
    c11: DMatrix<f64>,
    k11: DMatrix<f64>,
}

/// Run the reference path: `sides` give each vehicle's initial displacement (static
/// equilibrium on its profile), `initial_forces` the contact forces there.
#[allow(clippy::too_many_arguments)]
pub fn run(
    prep: &PreparedReference,
    spec: &SimulationSpec,
    profiles: &[Profile],
    kinematics: &[Kinematics],
    vehicles: &[Vehicle],
    contacts: &[Contact],
    sides: &[NewmarkVehicle],
    initial_forces: &[f64],
    dt: f64,
    n_steps: usize,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<SimulationResult> {
    let n_c = contacts.len();
    let track = &prep.track;
    let mut parts = Vec::with_capacity(vehicles.len());
    let mut offset = 0;
    for v in vehicles {
        let (mut c11, mut k11) = (v.damping.clone(), v.stiffness.clone());
        for w in &v.wheels {
            if let Some(d) = w.dof {
                c11[(d, d)] += w.tyre_damping;
                k11[(d, d)] += w.tyre_stiffness;
            }
        }
        parts.push(Partition { offset, m11: v.mass.clone(), c11, k11 });
        offset += v.n_dof();
    }
    let n_z = offset;
    // State: x1 at n-1, n, n+1 (stacked), the upward fluctuation under each contact at n-1 and
    // n-2, the reference deflection, the forces.
    let mut z_prev = DVector::zeros(n_z);
    for (p, s) in parts.iter().zip(sides) {
        for (i, &z) in s.displacement().iter().enumerate() {
            z_prev[p.offset + i] = z;
        }
    }
    let z0 = z_prev.clone();
    let mut z_now = z0.clone();
    let mut z_next = z0.clone();
    let (mut u1, mut u2, mut u_ref) = (vec![0.0; n_c], vec![0.0; n_c], vec![0.0; n_c]);
    let mut forces = initial_forces.to_vec();
    let mut history = ForceHistory::new(track, initial_forces);
    let (mut a, mut b) = (vec![0.0; n_c], vec![0.0; n_c * n_c]);
    let mut rec = Recording::new(spec, vehicles, contacts, n_steps);
    let every = prep.receiver_every;
    let dt_g = dt * every as f64;
    let mut receivers =
        prep.receivers.as_ref().map(|r| (r, r.start(&prep.sources, initial_forces, dt_g, n_steps / every + 1), Decimator::new(every, initial_forces)));
    let lines_of: Vec<usize> = track.line_of.clone();
    let report_every = (n_steps / 200).max(1);
    let mut xs = vec![0.0; n_c];
    for n in 0..=n_steps {
        let t = n as f64 * dt;
        let active_v: Vec<bool> = prep.entry_step.iter().map(|&e| e <= n).collect();
        let starting_v: Vec<bool> = prep.entry_step.iter().map(|&e| e == n).collect();
        track.history(&history, &mut a);
        track.current(&history, &mut b);
        let active = |j: usize| active_v[contacts[j].vehicle];
        // Entering contacts: their displacements are measured from the deflection now.
        for j in 0..n_c {
            if starting_v[contacts[j].vehicle] {
                u_ref[j] = a[j]
                    + (0..n_c).map(|i| b[j * n_c + i] * if active(i) && !starting_v[contacts[i].vehicle] { forces[i] } else { initial_forces[i] }).sum::<f64>();
                u1[j] = 0.0;
                u2[j] = 0.0;
            }
        }
        let ac: Vec<usize> = (0..n_c).filter(|&j| active(j)).collect();
        // Stacked active DOFs: global index -> local.
        let mut dof_local = vec![usize::MAX; n_z];
        let mut ad = Vec::new();
        let mut start_dof = Vec::new();
        for (vi, p) in parts.iter().enumerate() {
            if active_v[vi] {
                for i in 0..vehicles[vi].n_dof() {
                    dof_local[p.offset + i] = ad.len();
                    ad.push(p.offset + i);
                    start_dof.push(starting_v[vi]);
                }
            }
        }
        let (na, nz) = (ac.len(), ad.len());
        let mut w22 = DMatrix::<f64>::identity(na, na);
        let mut rhs22 = DMatrix::<f64>::zeros(na, 1 + 2 * nz);
        let mut w12 = DMatrix::<f64>::zeros(nz, na);
        let mut f12 = DVector::<f64>::zeros(nz);
        let mut a_hat = vec![0.0; na];
        for (ai, &j) in ac.iter().enumerate() {
            let c = &contacts[j];
            let (k, cd, m) = (c.tyre_stiffness, c.tyre_damping, c.contact_mass);
            // A^: the known part of the upward fluctuation (held contacts at their initial forces).
            let held: f64 = (0..n_c).filter(|&i| !active(i)).map(|i| b[j * n_c + i] * initial_forces[i]).sum();
            let ah = u_ref[j] - a[j] - held;
            a_hat[ai] = ah;
            let ah1 = (3.0 * ah - 4.0 * u1[j] + u2[j]) / (2.0 * dt);
            let ah2 = (ah - 2.0 * u1[j] + u2[j]) / (dt * dt);
            let mo = kinematics[c.vehicle].motion(t);
            let [r, rx, rxx] = profiles[c.profile].eval(track.position(j, n as i64));
            let (r1, r2) = (rx * mo.dx, rxx * mo.dx * mo.dx + rx * mo.ddx);
            // B^ = -B: row j of W22 and W12.
            let weight22 = m / (dt * dt) + 1.5 * cd / dt + k;
            for (bi, &i) in ac.iter().enumerate() {
                w22[(ai, bi)] += weight22 * b[j * n_c + i];
            }
            rhs22[(ai, 0)] = c.static_load + (m * r2 + cd * r1 + k * r) + (m * ah2 + cd * ah1 + k * ah);
            if let Some(d) = c.dof {
                let g = dof_local[parts[c.vehicle].offset + d];
                rhs22[(ai, 1 + g)] = -k;
                rhs22[(ai, 1 + nz + g)] = -cd;
                let weight12 = 1.5 * cd / dt + k;
                for (bi, &i) in ac.iter().enumerate() {
                    w12[(g, bi)] += weight12 * b[j * n_c + i];
                }
                f12[g] += k * (r + ah) + cd * (r1 + ah1);
            }
        }
        let singular = |what: &str| CoreError::Solver { step: n, time: t, message: format!("the reference recurrence's {what} is singular") };
        // (nalgebra's LU does not take empty systems: no contact on the track yet.)
        let x = if na == 0 { rhs22.clone() } else { w22.lu().solve(&rhs22).ok_or_else(|| singular("W22"))? };
        let (xf, xk, xc) = (x.column(0).into_owned(), x.columns(1, nz).into_owned(), x.columns(1 + nz, nz).into_owned());
        let (mut m0, mut c0, mut k0) = (DMatrix::<f64>::zeros(nz, nz), DMatrix::<f64>::zeros(nz, nz), DMatrix::<f64>::zeros(nz, nz));
        for (vi, p) in parts.iter().enumerate() {
            if !active_v[vi] {
                continue;
            }
            let nd = vehicles[vi].n_dof();
            if nd == 0 {
                continue;
            }
            let l = dof_local[p.offset];
            m0.view_mut((l, l), (nd, nd)).copy_from(&p.m11);
            c0.view_mut((l, l), (nd, nd)).copy_from(&p.c11);
            k0.view_mut((l, l), (nd, nd)).copy_from(&p.k11);
        }
        c0 += &w12 * &xc;
        k0 += &w12 * &xk;
        let f = f12 - &w12 * &xf;
        let zn = DVector::from_iterator(nz, ad.iter().map(|&g| z_now[g]));
        let zp = DVector::from_iterator(nz, ad.iter().map(|&g| z_prev[g]));
        let s_mc = &m0 / dt + &c0 * 0.5;
        let s_mk = &m0 * (2.0 / dt) - &k0 * dt;
        let s_cm = &c0 * 0.5 - &m0 / dt;
        // A vehicle starting from rest: x1(n-1) = x1(n+1) (eq 38 with v0 = 0).
        let mut lhs = s_mc;
        let mut zp_known = zp.clone();
        for (l, &s) in start_dof.iter().enumerate() {
            if s {
                let col = s_cm.column(l).into_owned();
                let mut lc = lhs.column_mut(l);
                lc -= col;
                zp_known[l] = 0.0;
            }
        }
        let rhs = f * dt + &s_mk * &zn + &s_cm * &zp_known;
        let zn1 = if nz == 0 { rhs.clone() } else { lhs.lu().solve(&rhs).ok_or_else(|| singular("central-difference matrix S_MC"))? };
        let zp_eff = DVector::from_iterator(nz, (0..nz).map(|l| if start_dof[l] { zn1[l] } else { zp[l] }));
        let zd = (&zn1 - &zp_eff) / (2.0 * dt);
        let zdd = (&zn1 - &zn * 2.0 + &zp_eff) / (dt * dt);
        let r_act = &xf + &xk * &zn + &xc * &zd;
        for (ai, &j) in ac.iter().enumerate() {
            forces[j] = r_act[ai];
        }
        for j in 0..n_c {
            if !active(j) {
                forces[j] = initial_forces[j];
            }
        }
        if !(forces.iter().all(|f| f.is_finite()) && zn1.iter().all(|z| z.is_finite() && z.abs() <= 1e12)) {
            return Err(CoreError::Solver {
                step: n,
                time: t,
                message: "the reference recurrence diverged (non-finite contact forces or vehicle state)".into(),
            });
        }
        // The track under each contact with the solved forces.
        for j in 0..n_c {
            let u_down = a[j] + (0..n_c).map(|i| b[j * n_c + i] * forces[i]).sum::<f64>();
            rec.deflection[j] = -u_down;
            if active(j) {
                u2[j] = u1[j];
                u1[j] = u_ref[j] - u_down;
            }
            xs[j] = track.position(j, n as i64);
        }
        for (l, &g) in ad.iter().enumerate() {
            z_next[g] = zn1[l];
            rec.zd[g] = zd[l];
            rec.zdd[g] = zdd[l];
        }
        rec.record(t, &z_now, &forces, &xs, |j| profiles[contacts[j].profile].eval(xs[j])[0]);
        if let Some((r, state, dec)) = receivers.as_mut() {
            if let Some(m) = dec.push(&xs, &forces) {
                r.record(state, m, &lines_of, &dec.xs, &dec.fs);
            }
        }
        history.push(&forces);
        for &g in &ad {
            z_prev[g] = z_now[g];
            z_now[g] = z_next[g];
        }
        if n > 0 && (n % report_every == 0 || n == n_steps) && !progress(n, n_steps) {
            return Err(CoreError::Solver { step: n, time: t, message: "interrupted".into() });
        }
    }
    let _ = z0;
    let mut out = rec.finish(n_steps);
    crate::track_run::finish_receivers(&mut out, receivers, &lines_of, &prep.receiver_names, dt_g);
    Ok(out)
}

/// Every step's histories, reduced and decimated at the end (module doc).
struct Recording {
    out: SimulationResult,
    /// Per vehicle: its DOF range in the stacked vector.
    ranges: Vec<(usize, usize)>,
    deflection: Vec<f64>,
    zd: Vec<f64>,
    zdd: Vec<f64>,
    histories: bool,
    history_every: usize,
}

impl Recording {
    fn new(spec: &SimulationSpec, vehicles: &[Vehicle], contacts: &[Contact], n_steps: usize) -> Self {
        let mut out = SimulationResult::default();
        let mut ranges = Vec::new();
        let mut offset = 0;
        for v in vehicles {
            out.vehicles.push(VehicleHistory { name: v.name.clone(), dof_names: v.dof_names.clone(), ..Default::default() });
            ranges.push((offset, offset + v.n_dof()));
            offset += v.n_dof();
        }
        let n_c = contacts.len();
        out.wheel_vehicle = contacts.iter().map(|c| c.vehicle).collect();
        out.static_wheel_load = contacts.iter().map(|c| c.static_load).collect();
        out.contact_lost = vec![false; n_c];
        out.first_loss_time = vec![f64::NAN; n_c];
        out.deck_peak_displacement = f64::NAN;
        out.deck_peak_x = f64::NAN;
        out.deck_peak_time = f64::NAN;
        out.time.reserve(n_steps + 1);
        Recording {
            out,
            ranges,
            deflection: vec![0.0; n_c],
            zd: vec![0.0; offset],
            zdd: vec![0.0; offset],
            // (A list of history names is refused for this path, `simulate.rs`.)
            histories: spec.outputs.histories.any(),
            history_every: spec.outputs.history_every.max(1),
        }
    }

    /// Step `n` at `t`: vehicle displacements `z` (stacked; velocity and acceleration in
    /// `self.zd`, `self.zdd`), contact forces, positions and the profile under each wheel.
    fn record(&mut self, t: f64, z: &DVector<f64>, forces: &[f64], xs: &[f64], profile: impl Fn(usize) -> f64) {
        let o = &mut self.out;
        o.time.push(t);
        for (j, &f) in forces.iter().enumerate() {
            o.contact_force.push(f);
            o.wheel_position.push(xs[j]);
            o.road_input.push(profile(j));
            o.deflection_under_wheel.push(self.deflection[j]);
            if f < 0.0 && !o.contact_lost[j] {
                o.contact_lost[j] = true;
                o.first_loss_time[j] = t;
            }
        }
        for (vh, &(a, b)) in o.vehicles.iter_mut().zip(&self.ranges) {
            vh.displacement.extend(z.iter().skip(a).take(b - a));
            vh.velocity.extend(&self.zd[a..b]);
            vh.acceleration.extend(&self.zdd[a..b]);
        }
    }

    /// Reductions over every step, then the histories kept as the outputs ask.
    fn finish(mut self, n_steps: usize) -> SimulationResult {
        let o = &mut self.out;
        o.n_steps = n_steps;
        crate::record::reduce_histories(o);
        let n_w = o.wheel_vehicle.len();
        let keep = |h: &mut Vec<f64>, width: usize, every: usize, histories: bool| {
            if !histories {
                h.clear();
            } else if every > 1 && width > 0 {
                let rows: Vec<f64> = h.chunks_exact(width).step_by(every).flatten().copied().collect();
                *h = rows;
            }
        };
        let (e, hs) = (self.history_every, self.histories);
        keep(&mut o.time, 1, e, hs);
        for h in [&mut o.contact_force, &mut o.wheel_position, &mut o.road_input, &mut o.deflection_under_wheel] {
            keep(h, n_w, e, hs);
        }
        for v in &mut o.vehicles {
            let n = v.dof_names.len();
            for h in [&mut v.displacement, &mut v.velocity, &mut v.acceleration] {
                keep(h, n, e, hs);
            }
        }
        self.out
    }
}
