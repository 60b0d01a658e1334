//! Streamed runs ([`PreparedModel::run_streamed`]): the histories handed to a [`StreamSink`]
//! chunk by chunk while the run goes, so only one chunk is ever held, and the whole run state
//! offered as a checkpoint (`checkpoint.rs`) after any chunk; a run resumed from one
//! continues bit for bit.
//!
//! - The rows handed over are those of [`SimulationResult::into_table`] whose first dimension
//!   is `time`, `receiver_time` or `nodal_time`, same names, dimensions and units, only the new
//!   rows. Concatenated over the calls they equal `run()`'s table bit for bit, and the table
//!   `run_streamed` returns is the rest of it (static arrays, reductions, DAF, `n_steps`).
//! - Calls come at step 0 (the initial row), at every multiple of `chunk_steps` and at the
//!   last step. A resumed run continues at the next multiple, so the chunks stay aligned.
//! - The steps are those of `run()`: both go through one loop, `record::advance` (`CoupledStep`,
//!   `Recorder`, the receivers), called per progress interval by `run()` and per chunk here;
//!   only the chunk's hand-over and the checkpoint are this file's. A model for long streamed
//!   runs is prepared with `simulate::prepare_streamed` (the whole recording not claimed).
//!
//! Decisions:
//! - Receiver histories lag by one row: their velocity and acceleration are central
//!   differences, so row `m` leaves once row `m + 1` exists (row 0 once row 2 does); the last
//!   rows (one-sided differences) leave with the final call.
//! - A checkpoint is taken right after a `rows` call, so it holds no history except the few
//!   receiver rows not yet handed on; the Green's-function track's force history is saved as
//!   far back as its kernels reach.
//! - **Semi-analytical solver:** its loop (interval propagation with cached decompositions)
//!   is not checkpointed: `wants_checkpoint` is never asked and a `resume` is refused. Its
//!   rows still stream, but after the run: the whole history is held meanwhile (memory is not
//!   flat for that solver).
//! - Memory is flat in run length (tested at 1e4 vs 1e6 steps for a bridge, 5e3 vs 5e4 for
//!   the track with receivers): the recorder holds one chunk, the track's force history is a
//!   window of twice its kernel, the receivers a ring.

use crate::checkpoint::{self, RunState, StateReader, StateWriter};
use crate::coupling::step::{CoupledStep, WheelState};
use crate::error::{CoreError, Result};
use crate::excitation::Profile;
use crate::observe::NamedArray;
use crate::record::{advance, RecordedCarrier, Recorder};
use crate::simulate::PreparedModel;
use crate::simulation::SimulationResult;
use crate::track::receivers::{Decimator, PreparedReceivers, ReceiverState};
use crate::vehicle::NewmarkVehicle;

/// Where a streamed run's histories and checkpoints go (see the module doc).
pub trait StreamSink {
    /// The history rows recorded since the previous call (steps prev+1..=step; the first
    /// call, step 0, carries the initial row). Every array of `into_table()` whose first
    /// dimension is "time", "receiver_time" or "nodal_time", same names/dims/units, with
    /// only the new rows (an array may have 0 new rows on a call). Ok(false) interrupts the run.
    fn rows(&mut self, step: usize, rows: Vec<NamedArray>) -> Result<bool>;
    /// Asked right after `rows` at a step s < n_steps: write a checkpoint at s now?
    fn wants_checkpoint(&mut self, step: usize) -> bool;
    /// The whole run state at step s (the rows up to s have all been given to `rows`).
    fn checkpoint(&mut self, step: usize, state: Vec<u8>) -> Result<()>;
}

/// The fingerprint of a run: its spec's JSON, its sample and the state layout.
pub fn fingerprint(spec: &crate::simulation::SimulationSpec, sample: Option<u64>) -> u64 {
    let mut h = checkpoint::Fnv64::default();
    // A spec that cannot be written as JSON (never for a validated one) hashes as empty.
    h.write(&serde_json::to_vec(spec).unwrap_or_default());
    match sample {
        None => h.write(b"|sample:none"),
        Some(k) => {
            h.write(b"|sample:");
            h.write(&k.to_le_bytes());
        }
    }
    h.write(b"|layout:");
    h.write(&checkpoint::STATE_LAYOUT.to_le_bytes());
    h.finish()
}

/// The first dimensions of the history arrays of a run's table.
pub const HISTORY_DIMS: [&str; 3] = ["time", "receiver_time", "nodal_time"];

/// Whether an array of a run's table is a history (streamed by rows).
pub fn is_history(a: &NamedArray) -> bool {
    a.dims.first().is_some_and(|d| HISTORY_DIMS.contains(d))
}

/// The history arrays of a partial result (one chunk), with the twist's columns fixed to the
/// whole run's (`twist_columns`: a chunk without rows would otherwise say 0).
fn history_table(shell: SimulationResult, twist_columns: usize) -> Vec<NamedArray> {
    let mut rows: Vec<NamedArray> = shell.into_table().into_iter().filter(is_history).collect();
    for a in &mut rows {
        if a.name == "twist" && a.shape.len() == 2 {
            a.shape[1] = twist_columns;
        }
    }
    rows
}

/// The non-history part of a finished run's table.
fn final_table(out: SimulationResult) -> Vec<NamedArray> {
    out.into_table().into_iter().filter(|a| !is_history(a)).collect()
}

fn interrupted(step: usize, time: f64) -> CoreError {
    CoreError::Solver { step, time, message: "interrupted".into() }
}

/// The receivers of a track run, streamed (see the module doc).
struct ReceiverStream<'m> {
    prepared: &'m PreparedReceivers,
    line_of: &'m [usize],
    state: ReceiverState,
    dec: Decimator,
    xs: Vec<f64>,
    fs: Vec<f64>,
    n_r: usize,
    dt_g: f64,
    /// Global row of `state.displacement`'s first row, and the rows handed on.
    base: usize,
    emitted: usize,
}

impl ReceiverStream<'_> {
    /// Add a step's contact forces (as `track_run::record_receivers`).
    fn after_step(&mut self, wheels: &[WheelState]) {
        for (j, w) in wheels.iter().enumerate() {
            self.xs[j] = w.x;
            self.fs[j] = w.contact_force;
        }
        if let Some(m) = self.dec.push(&self.xs, &self.fs) {
            self.prepared.record(&mut self.state, m, self.line_of, &self.dec.xs, &self.dec.fs);
        }
    }

    /// The rows that can leave now (all of them when `last`), into `shell`, with the
    /// differences of `ReceiverState::finish`, term for term.
    fn drain(&mut self, last: bool, shell: &mut SimulationResult) {
        if last {
            while let Some(m) = self.dec.finish() {
                self.prepared.record(&mut self.state, m, self.line_of, &self.dec.xs, &self.dec.fs);
            }
        }
        let (n_r, dt, base) = (self.n_r, self.dt_g, self.base);
        shell.receiver_x = self.prepared.receivers.iter().map(|p| p.x).collect();
        let buf = &self.state.displacement;
        let total = base + buf.len() / n_r;
        let end = if last {
            total
        } else if total >= 3 {
            total - 1
        } else {
            0
        };
        let at = |n: usize, r: usize| buf[(n - base) * n_r + r];
        let differences = !last || total >= 3;
        for m in self.emitted..end {
            shell.receiver_time.push(m as f64 * dt);
            for r in 0..n_r {
                shell.receiver_displacement.push(at(m, r));
            }
            for r in 0..n_r {
                let v = if differences {
                    let (p, q) = if m == 0 {
                        (0, 1)
                    } else if last && m == total - 1 {
                        (total - 2, total - 1)
                    } else {
                        (m - 1, m + 1)
                    };
                    (at(q, r) - at(p, r)) / ((q - p) as f64 * dt)
                } else {
                    0.0
                };
                shell.receiver_velocity.push(v);
            }
            for r in 0..n_r {
                let a = if differences {
                    let c = if last { m.clamp(1, total - 2) } else { m.max(1) };
                    (at(c + 1, r) - 2.0 * at(c, r) + at(c - 1, r)) / (dt * dt)
                } else {
                    0.0
                };
                shell.receiver_acceleration.push(a);
            }
        }
        self.emitted = self.emitted.max(end);
        // Keep the rows the next differences read (from the last one handed on).
        let keep_from = self.emitted.saturating_sub(1).max(base);
        self.state.displacement.drain(..(keep_from - base) * n_r);
        self.base = keep_from;
    }
}

impl RunState for ReceiverStream<'_> {
    fn save_state(&self, w: &mut StateWriter) {
        w.tag(b"RSTR");
        self.state.save_state(w);
        self.dec.save_state(w);
        w.usize(self.base);
        w.usize(self.emitted);
    }
    fn restore_state(&mut self, r: &mut StateReader<'_>) -> Result<()> {
        r.tag(b"RSTR")?;
        self.state.restore_state(r)?;
        self.dec.restore_state(r)?;
        self.base = r.usize()?;
        self.emitted = r.usize()?;
        if !self.state.displacement.len().is_multiple_of(self.n_r) || self.emitted > self.base + self.state.displacement.len() / self.n_r + 1 {
            return Err(checkpoint::resume_error("receiver rows", "checkpoint layout mismatch: receiver rows"));
        }
        Ok(())
    }
}

/// One streamed run's loop state, generic over the carrier.
struct Streamed<'p, 'm, C: RecordedCarrier + RunState> {
    stepper: CoupledStep<'p, C, NewmarkVehicle>,
    recorder: Recorder<'m>,
    receivers: Option<ReceiverStream<'m>>,
}

impl<C: RecordedCarrier + RunState> Streamed<'_, '_, C> {
    fn rows(&mut self, last: bool) -> Vec<NamedArray> {
        let mut shell = self.recorder.drain_rows();
        if let Some(r) = &mut self.receivers {
            r.drain(last, &mut shell);
        }
        history_table(shell, self.recorder.twist_columns())
    }

    fn save(&self) -> Vec<u8> {
        let mut w = StateWriter::new();
        self.stepper.save_state(&mut w);
        self.recorder.save_state(&mut w);
        w.tag(b"RECV");
        w.bool(self.receivers.is_some());
        if let Some(r) = &self.receivers {
            r.save_state(&mut w);
        }
        w.into_bytes()
    }

    fn restore(&mut self, payload: &[u8], step: usize) -> Result<()> {
        let mut r = StateReader::new(payload);
        self.stepper.restore_state(&mut r)?;
        self.recorder.restore_state(&mut r)?;
        r.tag(b"RECV")?;
        let has = r.bool()?;
        match (&mut self.receivers, has) {
            (Some(rs), true) => rs.restore_state(&mut r)?,
            (None, false) => {}
            _ => return Err(checkpoint::resume_error(has, "checkpoint layout mismatch: receivers in one run only")),
        }
        r.finish()?;
        if self.stepper.step_index != step {
            return Err(checkpoint::resume_error(self.stepper.step_index, format!("corrupt checkpoint: its state is not at its step {step}")));
        }
        Ok(())
    }

    /// Step from `start` (`None`: a fresh run, its initial row already recorded; `Some(s)`:
    /// restored at step s) to `n_steps`, handing rows and checkpoints to `sink`. Returns the
    /// finished result (no histories).
    fn drive(mut self, resumed: Option<usize>, n_steps: usize, chunk: usize, fp: u64, sink: &mut dyn StreamSink) -> Result<SimulationResult> {
        let start = resumed.unwrap_or(0);
        if resumed.is_none() {
            let rows = self.rows(n_steps == 0);
            if !sink.rows(0, rows)? {
                return Err(interrupted(0, 0.0));
            }
            if n_steps > 0 && sink.wants_checkpoint(0) {
                sink.checkpoint(0, checkpoint::encode(fp, 0, n_steps, &self.save()))?;
            }
        }
        let mut n = start;
        while n < n_steps {
            let to = ((n / chunk + 1) * chunk).min(n_steps);
            match &mut self.receivers {
                Some(r) => advance(&mut self.stepper, &mut self.recorder, n, to, Some(&mut |st| r.after_step(&st.wheels)))?,
                None => advance(&mut self.stepper, &mut self.recorder, n, to, None)?,
            }
            n = to;
            crate::interrupt::check()?;
            let rows = self.rows(n == n_steps);
            if !sink.rows(n, rows)? {
                return Err(interrupted(n, self.stepper.time));
            }
            if n < n_steps && sink.wants_checkpoint(n) {
                sink.checkpoint(n, checkpoint::encode(fp, n, n_steps, &self.save()))?;
            }
        }
        Ok(self.recorder.finish(n_steps))
    }
}

impl PreparedModel {
    /// A run streamed in chunks of `chunk_steps` steps. `resume`: bytes from an earlier
    /// `checkpoint` of this model and sample; the run continues from their step. Returns the
    /// part of `into_table()` that is not a history (static arrays, reductions, DAF, n_steps).
    /// See the module doc.
    pub fn run_streamed(&self, sample: Option<u64>, chunk_steps: usize, resume: Option<&[u8]>, sink: &mut dyn StreamSink) -> Result<Vec<NamedArray>> {
        if chunk_steps == 0 {
            return Err(CoreError::config("chunk_steps", 0, "must be >= 1"));
        }
        let limit = crate::validate::resolve_limit(self.spec.memory_limit, "memory_limit")?;
        crate::validate::with_budget(limit, || self.streamed_in_budget(sample, chunk_steps, resume, sink))
    }

    /// The fingerprint a checkpoint of run `sample` of this model carries.
    pub fn checkpoint_fingerprint(&self, sample: Option<u64>) -> u64 {
        fingerprint(&self.spec, sample)
    }

    fn streamed_in_budget(&self, sample: Option<u64>, chunk: usize, resume: Option<&[u8]>, sink: &mut dyn StreamSink) -> Result<Vec<NamedArray>> {
        let fp = fingerprint(&self.spec, sample);
        let n_steps = self.n_steps;
        if self.reference.is_some() {
            return Err(CoreError::config("track.method", "reference", "the reference track path records every step in memory and runs whole (run()): it is not streamed or checkpointed (a streamed run of a track takes track.method = \"toeplitz\")"));
        }
        if self.semi.is_some() && resume.is_some() {
            return Err(checkpoint::resume_error("checkpoint bytes", "the semi-analytical solver does not checkpoint (resume a newmark run)"));
        }
        let resume = match resume {
            Some(bytes) => Some(checkpoint::decode(bytes, fp, n_steps)?),
            None => None,
        };
        let resampled = self.sampled_profiles(sample)?;
        let profiles: &[Profile] = resampled.as_deref().unwrap_or(&self.profiles);
        if let Some(sa) = &self.semi {
            return semi_streamed(sa, profiles, self.params.dt, n_steps, chunk, sink);
        }
        let (sides, energy, initial_forces) = self.run_parts(profiles)?;
        let out = if let Some(t) = &self.track {
            if t.receivers.as_ref().is_some_and(|r| r.has_horizontal()) {
                // Not streamed yet: the streamed rows carry the vertical field only.
                return Err(CoreError::config(
                    "track.receiver_components",
                    "[\"x\", \"y\", \"z\"]",
                    "the horizontal components are not available in a streamed run yet; run it whole (or ask for [\"z\"])",
                ));
            }
            let carrier = t.track.carrier(&initial_forces, n_steps);
            let stepper = CoupledStep::new(Some(carrier), profiles, self.kinematics.clone(), sides, self.contacts.clone(), &initial_forces, self.params.dt)?
                .with_contact_laws(&self.contact_laws)?;
            let recorder = Recorder::new(&self.spec, None, &[], &self.vehicles, chunk, energy)?;
            let every = t.receiver_every;
            let dt_g = self.params.dt * every as f64;
            let receivers = t.receivers.as_ref().map(|r| ReceiverStream {
                prepared: r,
                line_of: &t.line_of,
                state: {
                    let mut state = r.start(&t.sources, &initial_forces, dt_g, chunk / every + 4);
                    state.parallel = crate::track::receivers::parallel_by_size(t.parallel_receivers, r, initial_forces.len());
                    state
                },
                dec: Decimator::new(every, &initial_forces),
                xs: vec![0.0; initial_forces.len()],
                fs: vec![0.0; initial_forces.len()],
                n_r: r.n_receivers(),
                dt_g,
                base: 0,
                emitted: 0,
            });
            let mut s = Streamed { stepper, recorder, receivers };
            let start = match resume {
                Some((step, payload)) => {
                    s.restore(payload, step)?;
                    Some(step)
                }
                None => {
                    // The wheels at t = 0: the track in its steady state (as `track_run`).
                    let n_c = initial_forces.len();
                    let w0: Vec<f64> = match s.stepper.carrier() {
                        Some(c) => (0..n_c).map(|j| crate::contact::Carrier::response_under(c, j).0).collect(),
                        None => vec![0.0; n_c],
                    };
                    for (w, u) in s.stepper.wheels.iter_mut().zip(w0) {
                        w.w = u;
                    }
                    s.recorder.record(&s.stepper);
                    if let Some(r) = &mut s.receivers {
                        r.after_step(&s.stepper.wheels);
                    }
                    None
                }
            };
            let mut out = s.drive(start, n_steps, chunk, fp, sink)?;
            if let Some(r) = &t.receivers {
                out.receiver_x = r.receivers.iter().map(|p| p.x).collect();
                out.receiver_y = r.receivers.iter().map(|p| p.y).collect();
                out.receiver_names = t.receiver_names.clone();
            }
            out
        } else if let Some(c) = self.spectral_carrier() {
            let parts = (sides, energy, &initial_forces[..]);
            self.bridge_streamed(Some(c), crate::structure::SpectralCarrier::locate, profiles, parts, chunk, resume, fp, sink)?
        } else {
            let parts = (sides, energy, &initial_forces[..]);
            self.bridge_streamed(self.bridge_carrier(), crate::structure::NewmarkCarrier::locate, profiles, parts, chunk, resume, fp, sink)?
        };
        Ok(final_table(out))
    }

    /// A streamed bridge run (or one on rigid ground) with `carrier` (banded or spectral
    /// structure step, as `run()` takes it); `locate` places its contacts at t = 0.
    fn bridge_streamed<C: RecordedCarrier + RunState>(
        &self,
        carrier: Option<C>,
        locate: fn(&mut C, &[crate::contact::ContactPoint]),
        profiles: &[Profile],
        (sides, energy, initial_forces): (Vec<NewmarkVehicle>, Vec<crate::record::VehicleEnergyData>, &[f64]),
        chunk: usize,
        resume: Option<(usize, &[u8])>,
        fp: u64,
        sink: &mut dyn StreamSink,
    ) -> Result<SimulationResult> {
        let structure = self.bridge.as_ref().map(|b| b.structure());
        let mut stepper = CoupledStep::new(carrier, profiles, self.kinematics.clone(), sides, self.contacts.clone(), initial_forces, self.params.dt)?
            .with_contact_laws(&self.contact_laws)?
            // As in `run()`: vehicles nobody asked for retire, and sleep while parked.
            .with_asked(&crate::record::select::asked_vehicles(&self.spec.outputs, self.vehicles.len())?)?;
        let points = stepper.points().to_vec();
        if let Some(c) = stepper.carrier_mut() {
            locate(c, &points);
        }
        let recorder = Recorder::new(&self.spec, structure, &self.node_x, &self.vehicles, chunk, energy)?;
        let mut s = Streamed { stepper, recorder, receivers: None };
        let start = match resume {
            Some((step, payload)) => {
                s.restore(payload, step)?;
                Some(step)
            }
            None => {
                s.recorder.record(&s.stepper);
                None
            }
        };
        s.drive(start, self.n_steps, chunk, fp, sink)
    }
}

/// The semi-analytical solver's run, its rows handed over afterwards in chunks (module doc).
fn semi_streamed(
    sa: &crate::semi_analytical::SemiAnalyticalModel,
    profiles: &[Profile],
    dt: f64,
    n_steps: usize,
    chunk: usize,
    sink: &mut dyn StreamSink,
) -> Result<Vec<NamedArray>> {
    let out = sa.run(profiles, &mut |_, _| !crate::interrupt::poll())?;
    crate::interrupt::check()?;
    let (histories, rest): (Vec<NamedArray>, Vec<NamedArray>) = out.into_table().into_iter().partition(is_history);
    // Row times per time dimension: the rows of a chunk ending at step b are those at t <= b dt
    // (the solver records at exactly n dt).
    let times = |dim: &str| -> Vec<f64> {
        let name = match dim {
            "time" => "time",
            "nodal_time" => "nodal_time",
            _ => "receiver_time",
        };
        histories.iter().find(|a| a.name == name).map(|a| a.as_f64().to_vec()).unwrap_or_default()
    };
    let dim_times: Vec<(&str, Vec<f64>)> = HISTORY_DIMS.iter().map(|&d| (d, times(d))).collect();
    let mut from: Vec<usize> = vec![0; HISTORY_DIMS.len()];
    let mut b = 0;
    loop {
        let t_end = b as f64 * dt;
        let upto: Vec<usize> = dim_times.iter().map(|(_, ts)| ts.iter().take_while(|&&t| t <= t_end).count()).collect();
        let upto: Vec<usize> = if b == n_steps { dim_times.iter().map(|(_, ts)| ts.len()).collect() } else { upto };
        let rows = histories
            .iter()
            .map(|a| {
                let d = HISTORY_DIMS.iter().position(|d| Some(d) == a.dims.first()).unwrap_or(0);
                slice_rows(a, from[d], upto[d].max(from[d]))
            })
            .collect();
        if !sink.rows(b, rows)? {
            return Err(interrupted(b, t_end));
        }
        for (f, u) in from.iter_mut().zip(&upto) {
            *f = (*f).max(*u);
        }
        if b == n_steps {
            break;
        }
        b = ((b / chunk + 1) * chunk).min(n_steps);
    }
    Ok(rest)
}

/// Rows `lo..hi` of a history array.
fn slice_rows(a: &NamedArray, lo: usize, hi: usize) -> NamedArray {
    use crate::observe::Values;
    let per_row: usize = a.shape[1..].iter().product();
    let rows = a.shape.first().copied().unwrap_or(0);
    let (lo, hi) = (lo.min(rows), hi.min(rows));
    let r = lo * per_row..hi * per_row;
    let values = match &a.values {
        Values::F64(v) => Values::F64(v[r].to_vec()),
        Values::Bool(v) => Values::Bool(v[r].to_vec()),
        Values::Index(v) => Values::Index(v[r].to_vec()),
        Values::Text(v) => Values::Text(v[r].to_vec()),
    };
    let mut shape = a.shape.clone();
    shape[0] = hi - lo;
    NamedArray { name: a.name.clone(), dims: a.dims.clone(), shape, unit: a.unit.clone(), values }
}
