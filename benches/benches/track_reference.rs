//! Criterion benchmark of the reference path of a track run against the Toeplitz fast path
//! (group `track_reference`): a quarter car crossing a bump on a Kelvin rail, whole runs of
//! N steps (dt = 1e-4) with a kernel as long as the run, so the reference's direct sum over
//! the moving distances is `O(N^2)` and the fast path's partitioned FFT `O(N log^2 N)`.
//! Only `PreparedModel::run` is timed (the tabulation of the rail is prepared once per N).
//!
//! - `track_reference/reference/N`, `track_reference/toeplitz/N` for N = 1000, 2000, 4000,
//!   8000.
//!
//! Run: `cargo bench -p vbikit-benches --bench track_reference` (a few minutes on 2 cores).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};

use vbikit_core::simulation::SimulationSpec;
use vbikit_core::PreparedModel;

fn model(n: usize, method: &str) -> PreparedModel {
    let dt = 1e-4;
    let duration = n as f64 * dt;
    let spec = serde_json::json!({
        "profiles": [{"type": "bump", "start": 0.3, "length": 0.5, "height": 1e-3}],
        "vehicles": [{"vehicle": {"type": "quarter_car_2", "sprung_mass": 4000.0, "unsprung_mass": 600.0, "suspension_stiffness": 4e5,
                                  "suspension_damping": 1e4, "tyre_stiffness": 1e9},
                      "speed": {"type": "constant", "value": 15.0}, "approach_length": 0.0}],
        "scheme": {"type": "central_difference"},
        "time_step": dt, "duration": duration,
        "track": {"rail": {"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.3, "foundation_stiffness": 5e7,
                           "foundation_damping": 1.2e5},
                  "kernel_duration": duration, "distance_step": 0.1, "method": method, "engine": "fast"}
    });
    let spec: SimulationSpec = serde_json::from_value(spec).expect("spec parses");
    PreparedModel::new(&spec).expect("model")
}

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("track_reference");
    g.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_millis(200)).measurement_time(Duration::from_secs(5));
    for n in [1000usize, 2000, 4000, 8000] {
        for method in ["toeplitz", "reference"] {
            let m = model(n, method);
            g.bench_function(format!("{method}/{n}"), |b| b.iter(|| black_box(m.run(None, &mut |_, _| true).expect("run").contact_force[n])));
        }
    }
    g.finish();
}

criterion_group!(benches, runs);
criterion_main!(benches);
