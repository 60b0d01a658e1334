//! Criterion benchmarks of streamed runs and the cost of checkpointing them
//! (`vbikit_core::stream`, `vbikit_core::checkpoint`).
//!
//! The main job's half car and 100 m beam (20 elements, dt = 1e-3 s) run for 100 s on a smooth
//! road (1e5 steps: the car crosses, then drives on while the deck rings down), every history
//! kept, in chunks of 4096 steps (25 chunks):
//! - `streamed/no_checkpoint`: the rows handed to a sink that drops them, no checkpoint;
//! - `streamed/every_chunk`: the same with a checkpoint after every chunk (the worst case: the
//!   batch default is one every few seconds), its bytes kept by the sink;
//! - `in_memory/run`: `PreparedModel::run` of the same run (every history held), for the
//!   streamed vs in-memory comparison.
//!
//! The model is prepared once outside the timing. Run: `cargo bench -p vbikit-benches
//! --bench checkpoint` (about a minute on 2 cores).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};

use vbikit_core::observe::NamedArray;
use vbikit_core::simulation::SimulationSpec;
use vbikit_core::stream::StreamSink;
use vbikit_core::PreparedModel;

const CHUNK: usize = 4096;

fn spec() -> SimulationSpec {
    SimulationSpec { duration: Some(100.0), ..vbikit_benches::lecture_crossing(20) }
}

/// Drops the rows; keeps the latest checkpoint when `every_chunk`.
struct Sink {
    every_chunk: bool,
    rows: usize,
    last: Vec<u8>,
}

impl StreamSink for Sink {
    fn rows(&mut self, _: usize, rows: Vec<NamedArray>) -> vbikit_core::Result<bool> {
        self.rows += rows.len();
        black_box(rows);
        Ok(true)
    }
    fn wants_checkpoint(&mut self, _: usize) -> bool {
        self.every_chunk
    }
    fn checkpoint(&mut self, _: usize, state: Vec<u8>) -> vbikit_core::Result<()> {
        self.last = state;
        Ok(())
    }
}

fn benches(c: &mut Criterion) {
    let model = PreparedModel::new(&spec()).unwrap();
    assert_eq!(model.n_steps(), 100_000);
    let mut g = c.benchmark_group("streamed");
    g.sample_size(10).measurement_time(Duration::from_secs(8)).warm_up_time(Duration::from_secs(1));
    for (name, every_chunk) in [("no_checkpoint", false), ("every_chunk", true)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sink = Sink { every_chunk, rows: 0, last: Vec::new() };
                let rest = model.run_streamed(None, CHUNK, None, &mut sink).unwrap();
                black_box((rest, sink.rows, sink.last.len()))
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("in_memory");
    g.sample_size(10).measurement_time(Duration::from_secs(8)).warm_up_time(Duration::from_secs(1));
    g.bench_function("run", |b| b.iter(|| black_box(model.run(None, &mut |_, _| true).unwrap().n_steps)));
    g.finish();
}

criterion_group!(checkpoint, benches);
criterion_main!(checkpoint);
