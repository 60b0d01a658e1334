//! Streamed runs and run-state checkpoints (`stream.rs`, `checkpoint.rs`):
//! - the rows handed to the sink, concatenated, and the returned table equal `run()`'s table
//!   bit for bit;
//! - a run resumed in a fresh model from a checkpoint at the first step, at a chunk boundary
//!   in the middle and at the last-but-one chunk gives the uninterrupted rows and table bit for
//!   bit, and its own later checkpoints are byte for byte the uninterrupted run's;
//! - for an FE bridge with energy and nodal outputs, a modal bridge with decimated histories,
//!   a bending–torsion bridge, several vehicles with entry times, nonlinear Hertz wheels on a
//!   bridge, and the Green's-function track with the fast and the direct convolution and
//!   free-field receivers;
//! - checkpoints of another sample or spec, truncated or garbage bytes are refused with a
//!   ConfigError on `resume`;
//! - the semi-analytical solver streams its rows and is never asked for a checkpoint;
//! - the streamed run's peak heap is flat in run length (1e4 vs 1e6 steps, histories on;
//!   counted by a global allocator, as in `observers.rs`).

use vbikit_core::checkpoint::HEADER_LEN;
use vbikit_core::observe::{NamedArray, Values};
use vbikit_core::simulation::{SimulationSpec, Solver};
use vbikit_core::stream::{is_history, StreamSink};
use vbikit_core::{CoreError, PreparedModel, Result};

mod support;

#[global_allocator]
static GLOBAL: support::heap::Counting = support::heap::Counting;

fn spec(name: &str) -> SimulationSpec {
    let path = format!("{}/tests/data/checkpoint/{name}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A sink that keeps everything and checkpoints at the steps in `at`.
#[derive(Default)]
struct Keep {
    rows: Vec<(usize, Vec<NamedArray>)>,
    at: Vec<usize>,
    asked: Vec<usize>,
    checkpoints: Vec<(usize, Vec<u8>)>,
}

impl StreamSink for Keep {
    fn rows(&mut self, step: usize, rows: Vec<NamedArray>) -> Result<bool> {
        self.rows.push((step, rows));
        Ok(true)
    }
    fn wants_checkpoint(&mut self, step: usize) -> bool {
        self.asked.push(step);
        self.at.contains(&step)
    }
    fn checkpoint(&mut self, step: usize, state: Vec<u8>) -> Result<()> {
        self.checkpoints.push((step, state));
        Ok(())
    }
}

/// The calls' rows concatenated along their first dimension (names, dims, units and the
/// trailing shape the same on every call).
fn concat<'a>(calls: impl IntoIterator<Item = &'a Vec<NamedArray>>) -> Vec<NamedArray> {
    let mut out: Vec<NamedArray> = Vec::new();
    for rows in calls {
        if out.is_empty() {
            out = rows.clone();
            continue;
        }
        assert_eq!(rows.len(), out.len(), "every call carries every history");
        for (o, a) in out.iter_mut().zip(rows) {
            assert_eq!((&o.name, &o.dims, &o.unit, &o.shape[1..]), (&a.name, &a.dims, &a.unit, &a.shape[1..]), "{}", a.name);
            o.shape[0] += a.shape[0];
            match (&mut o.values, &a.values) {
                (Values::F64(x), Values::F64(y)) => x.extend_from_slice(y),
                (Values::Bool(x), Values::Bool(y)) => x.extend_from_slice(y),
                (Values::Index(x), Values::Index(y)) => x.extend_from_slice(y),
                (Values::Text(x), Values::Text(y)) => x.extend_from_slice(y),
                _ => panic!("{}: value kinds differ between calls", a.name),
            }
        }
    }
    out
}

/// Bitwise equality of two tables (by name; NaN equal to the same NaN).
fn assert_same(what: &str, got: &[NamedArray], want: &[NamedArray]) {
    let names = |t: &[NamedArray]| {
        let mut v: Vec<String> = t.iter().map(|a| a.name.clone()).collect();
        v.sort();
        v
    };
    assert_eq!(names(got), names(want), "{what}: names");
    for w in want {
        let g = got.iter().find(|a| a.name == w.name).unwrap();
        assert_eq!((&g.dims, &g.shape, &g.unit), (&w.dims, &w.shape, &w.unit), "{what}: {}", w.name);
        let same = match (&g.values, &w.values) {
            (Values::F64(a), Values::F64(b)) => a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
            (a, b) => a == b,
        };
        assert!(same, "{what}: {} differs", w.name);
    }
}

fn resume_field(e: CoreError) -> String {
    match e {
        CoreError::Config { field, rule, .. } => {
            assert!(!rule.is_empty());
            field
        }
        other => panic!("expected a ConfigError, got {other}"),
    }
}

/// Streamed == run(); resumed from the first step, a middle chunk boundary and the
/// last-but-one chunk == uninterrupted, with the resumed run's later checkpoints the same
/// bytes. Returns the model's checkpoints (for the refusal tests).
fn check_case(name: &str) -> Vec<(usize, Vec<u8>)> {
    let spec = spec(name);
    let model = PreparedModel::new(&spec).unwrap();
    let n = model.n_steps();
    let chunk = (n / 7).max(1) + 3;
    let want = model.run(None, &mut |_, _| true).unwrap().into_table();
    let (want_rows, want_rest): (Vec<NamedArray>, Vec<NamedArray>) = want.into_iter().partition(is_history);
    let n_chunks = n.div_ceil(chunk);
    let (mid, last_but_one) = ((n_chunks / 2) * chunk, (n_chunks - 1) * chunk);
    assert!(0 < mid && mid < last_but_one && last_but_one < n, "{name}: {n} steps in chunks of {chunk}");
    let mut sink = Keep { at: vec![0, mid, last_but_one], ..Keep::default() };
    let rest = model.run_streamed(None, chunk, None, &mut sink).unwrap();
    assert_same(&format!("{name}: streamed rows"), &concat(sink.rows.iter().map(|r| &r.1)), &want_rows);
    assert_same(&format!("{name}: streamed table"), &rest, &want_rest);
    let calls: Vec<usize> = sink.rows.iter().map(|r| r.0).collect();
    assert_eq!(calls.first(), Some(&0));
    assert_eq!(calls.last(), Some(&n));
    assert!(sink.asked.iter().all(|&s| s < n) && sink.asked.len() == calls.len() - 1, "{name}: asked at every chunk but the last");
    assert_eq!(sink.checkpoints.iter().map(|c| c.0).collect::<Vec<_>>(), vec![0, mid, last_but_one]);
    // A fresh model (as another process would build it), for every resume.
    let fresh = PreparedModel::new(&spec).unwrap();
    for (s, bytes) in &sink.checkpoints {
        let mut again = Keep { at: vec![last_but_one], ..Keep::default() };
        let rest = fresh.run_streamed(None, chunk, Some(bytes), &mut again).unwrap();
        let before = sink.rows.iter().filter(|r| r.0 <= *s).map(|r| &r.1);
        let rows = concat(before.chain(again.rows.iter().map(|r| &r.1)));
        assert_same(&format!("{name}: resumed at {s}"), &rows, &want_rows);
        assert_same(&format!("{name}: resumed table at {s}"), &rest, &want_rest);
        assert!(again.rows.first().is_some_and(|r| r.0 > *s));
        if *s < last_but_one {
            let original = &sink.checkpoints.iter().find(|c| c.0 == last_but_one).unwrap().1;
            assert_eq!(again.checkpoints.len(), 1);
            assert!(again.checkpoints[0].1 == *original, "{name}: resumed at {s}, its checkpoint at {last_but_one} differs");
        }
    }
    eprintln!("{name}: {n} steps, chunks of {chunk}, checkpoint of {} bytes", sink.checkpoints[1].1.len());
    sink.checkpoints
}

#[test]
fn fe_bridge_with_energy_and_nodal_outputs() {
    let ckpts = check_case("fe_energy_nodes");
    // Refusals, all on `resume`: another sample, another spec, truncated, garbage.
    let spec = spec("fe_energy_nodes");
    let model = PreparedModel::new(&spec).unwrap();
    let bytes = &ckpts[1].1;
    let field = |sample: Option<u64>, m: &PreparedModel, b: &[u8]| resume_field(m.run_streamed(sample, 100, Some(b), &mut Keep::default()).unwrap_err());
    assert_eq!(field(Some(1), &model, bytes), "resume");
    let mut other = spec.clone();
    other.vehicles[0].approach_length += 1.0;
    let other = PreparedModel::new(&other).unwrap();
    assert_eq!(field(None, &other, bytes), "resume");
    for cut in [0, 7, HEADER_LEN - 1, HEADER_LEN, HEADER_LEN + 5, bytes.len() / 2, bytes.len() - 1] {
        assert_eq!(field(None, &model, &bytes[..cut]), "resume", "cut at {cut}");
    }
    let mut padded = bytes.clone();
    padded.push(0);
    assert_eq!(field(None, &model, &padded), "resume");
    let mut flipped = bytes.clone();
    let k = flipped.len() - 9;
    flipped[k] ^= 0x10;
    assert_eq!(field(None, &model, &flipped), "resume");
    assert_eq!(field(None, &model, b"not a checkpoint at all, just some words"), "resume");
    let mut garbage: Vec<u8> = bytes.iter().enumerate().map(|(i, b)| b.wrapping_mul(31).wrapping_add(i as u8)).collect();
    garbage[..8].copy_from_slice(&bytes[..8]);
    assert_eq!(field(None, &model, &garbage), "resume");
    // A checkpoint of a sample resumes that sample only.
    let mut s1 = Keep { at: vec![200], ..Keep::default() };
    model.run_streamed(Some(1), 100, None, &mut s1).unwrap();
    assert!(model.run_streamed(Some(1), 100, Some(&s1.checkpoints[0].1), &mut Keep::default()).is_ok());
    assert_eq!(field(None, &model, &s1.checkpoints[0].1), "resume");
    assert!(matches!(model.run_streamed(None, 0, None, &mut Keep::default()), Err(CoreError::Config { field, .. }) if field == "chunk_steps"));
}

#[test]
fn modal_bridge_with_decimated_histories() {
    check_case("modal_decimated");
}

#[test]
fn bending_torsion_bridge() {
    check_case("torsion_modal");
}

#[test]
fn several_vehicles_with_entry_times() {
    check_case("vehicles_entry_times");
}

#[test]
fn traffic_with_sleeping_and_retired_cars() {
    // Cars nobody asked for sleep on the approach, wake, cross and retire; one waits past
    // the end; the first car takes the fixed-size path whenever it is the only one awake.
    check_case("traffic_sleeping");
}

#[test]
fn nonlinear_hertz_wheels_on_a_bridge() {
    check_case("hertz_on_bridge");
}

#[test]
fn greens_track_fast_convolution_with_receivers() {
    check_case("track_fast_receivers");
}

#[test]
fn discretely_supported_track_periodic_in_the_load_position() {
    // One source per load position in the sleeper bay (track/periodic.rs), with its pushed
    // prehistory: the phase forces' history is what the checkpoint must carry.
    check_case("discrete_track_periodic");
}

#[test]
fn greens_track_direct_convolution_with_decimated_receivers() {
    check_case("track_direct_receivers");
}

#[test]
fn semi_analytical_rows_stream_without_checkpoints() {
    let mut spec = spec("modal_decimated");
    spec.outputs.history_every = 1;
    spec.solver = Solver::SemiAnalytical(Default::default());
    let model = PreparedModel::new(&spec).unwrap();
    let want = model.run(None, &mut |_, _| true).unwrap().into_table();
    let (want_rows, want_rest): (Vec<NamedArray>, Vec<NamedArray>) = want.into_iter().partition(is_history);
    let mut sink = Keep { at: (0..model.n_steps()).collect(), ..Keep::default() };
    let rest = model.run_streamed(None, 500, None, &mut sink).unwrap();
    assert_same("semi-analytical rows", &concat(sink.rows.iter().map(|r| &r.1)), &want_rows);
    assert_same("semi-analytical table", &rest, &want_rest);
    assert!(sink.asked.is_empty() && sink.checkpoints.is_empty());
    assert!(sink.rows.len() > 2);
    let e = model.run_streamed(None, 500, Some(b"anything"), &mut Keep::default()).unwrap_err();
    assert_eq!(resume_field(e), "resume");
}

/// Discards the rows (a store would write them).
struct Discard;

impl StreamSink for Discard {
    fn rows(&mut self, _: usize, _: Vec<NamedArray>) -> Result<bool> {
        Ok(true)
    }
    fn wants_checkpoint(&mut self, _: usize) -> bool {
        false
    }
    fn checkpoint(&mut self, _: usize, _: Vec<u8>) -> Result<()> {
        Ok(())
    }
}

fn streamed_peak_bytes(spec: &SimulationSpec) -> usize {
    let model = PreparedModel::new(spec).unwrap();
    let (r, peak) = support::heap::peak_above_start(|| model.run_streamed(None, 4096, None, &mut Discard).unwrap());
    drop(r);
    peak
}

#[test]
fn streamed_memory_is_flat_in_run_length() {
    // The FE case on a smooth road past the deck, with every history kept: 1e4 and 1e6 steps.
    let mut spec = spec("fe_energy_nodes");
    spec.outputs.all_nodes = false;
    spec.profiles = vec![];
    spec.time_step = 1e-3;
    spec.duration = Some(10.0);
    let short = streamed_peak_bytes(&spec);
    spec.duration = Some(1000.0);
    let long = streamed_peak_bytes(&spec);
    eprintln!("peak heap of a streamed run (chunks of 4096 steps): {short} B at 1e4 steps, {long} B at 1e6 steps");
    assert!(long <= short + 4096, "streamed: {short} B at 1e4 steps, {long} B at 1e6 steps");
    // The Green's-function track with receivers: 5e3 and 5e4 steps (the force history is a
    // window of twice the kernel, the receiver rows leave with each chunk).
    let mut track = self::spec("track_fast_receivers");
    track.duration = Some(0.5);
    let track_short = streamed_peak_bytes(&track);
    track.duration = Some(5.0);
    let track_long = streamed_peak_bytes(&track);
    eprintln!("track with receivers: {track_short} B at 5e3 steps, {track_long} B at 5e4 steps");
    assert!(track_long <= track_short + 4096, "track: {track_short} B at 5e3 steps, {track_long} B at 5e4 steps");
    // The in-memory run of 1e5 steps holds them all: the check is not vacuous.
    spec.duration = Some(100.0);
    let model = PreparedModel::new(&spec).unwrap();
    let (r, in_memory) = support::heap::peak_above_start(|| model.run(None, &mut |_, _| true).unwrap());
    drop(r);
    assert!(in_memory > 5 * long, "in memory {in_memory} B at 1e5 steps vs streamed {long} B at 1e6");
}
