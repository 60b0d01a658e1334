//! A/B timing of the checkpoint cost of a streamed run (criterion's `checkpoint` bench is
//! noisier than the cost itself on shared cores): the `checkpoint` bench's 1e5-step run
//! streamed in chunks of 4096 steps, without and with a checkpoint after every chunk,
//! alternated `repeats` times; prints the minimum wall time of each, their ratio and the
//! checkpoint's size.
//!
//! Run: `cargo run --release -p vbikit-benches --example checkpoint_cost [repeats]`.

use std::time::Instant;

use vbikit_core::observe::NamedArray;
use vbikit_core::simulation::SimulationSpec;
use vbikit_core::stream::StreamSink;
use vbikit_core::PreparedModel;

struct Sink {
    every_chunk: bool,
    bytes: usize,
    count: usize,
}

impl StreamSink for Sink {
    fn rows(&mut self, _: usize, rows: Vec<NamedArray>) -> vbikit_core::Result<bool> {
        std::hint::black_box(rows);
        Ok(true)
    }
    fn wants_checkpoint(&mut self, _: usize) -> bool {
        self.every_chunk
    }
    fn checkpoint(&mut self, _: usize, state: Vec<u8>) -> vbikit_core::Result<()> {
        self.bytes = state.len();
        self.count += 1;
        std::hint::black_box(state);
        Ok(())
    }
}

fn main() {
    let repeats: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(15);
    let spec = SimulationSpec { duration: Some(100.0), ..vbikit_benches::lecture_crossing(20) };
    let model = PreparedModel::new(&spec).unwrap();
    let mut best = [f64::INFINITY; 2];
    let (mut bytes, mut count) = (0, 0);
    for _ in 0..repeats {
        for (k, every_chunk) in [false, true].into_iter().enumerate() {
            let mut sink = Sink { every_chunk, bytes: 0, count: 0 };
            let t = Instant::now();
            model.run_streamed(None, 4096, None, &mut sink).unwrap();
            best[k] = best[k].min(t.elapsed().as_secs_f64());
            if every_chunk {
                (bytes, count) = (sink.bytes, sink.count);
            }
        }
    }
    println!(
        "{} steps: no checkpoint {:.2} ms, a checkpoint every chunk ({count} of {bytes} B) {:.2} ms: ratio {:.4} ({:.1} us per checkpoint)",
        model.n_steps(),
        best[0] * 1e3,
        best[1] * 1e3,
        best[1] / best[0],
        (best[1] - best[0]) / count as f64 * 1e6
    );
}
