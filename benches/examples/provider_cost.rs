//! Preparation cost of the Green's-function providers of a track run: the tram case's rail
//! (Kelvin) and receivers (half-space), a two-layer rail, and a discretely supported track with
//! 16 load positions a bay; each timed through `PreparedModel::new` (median of `REPEAT`).
//! Also prints a few provider samples to 17 digits (`--samples`) to compare implementations.
//!
//! Run: cargo run --release -p vbikit-benches --example provider_cost [-- tram | two_layer |
//! discrete | run | --samples] (`run`: the run time with the receivers' per-step sums serial
//! and split across threads, bit-identical).

use serde_json::json;
use std::time::Instant;
use vbikit_core::simulation::SimulationSpec;
use vbikit_core::track::greens::SurfacePoint;
use vbikit_core::track::greens_spec::GreensSpec;
use vbikit_core::PreparedModel;

const REPEAT: usize = 3;

fn tram_vehicle() -> serde_json::Value {
    serde_json::to_value(vbikit_core::vehicle::VehicleSpec::RailWagon(vbikit_core::vehicle::rail::preset("tram_105na").unwrap())).unwrap()
}

fn kelvin() -> serde_json::Value {
    json!({"type": "kelvin_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0, "foundation_stiffness": 1e8, "foundation_damping": 1e5})
}

fn two_layer() -> serde_json::Value {
    json!({"type": "two_layer_rail", "bending_stiffness": 6.4e6, "mass_per_length": 60.0, "pad_stiffness": 2e8, "pad_damping": 5e4,
           "sleeper_mass": 250.0, "ballast_stiffness": 8e7, "ballast_damping": 1.3e5})
}

fn discrete(per_bay: usize) -> serde_json::Value {
    json!({"type": "discrete_track", "bending_stiffness": 6.4e6, "mass_per_length": 60.3, "pad_stiffness": 1.2e8, "pad_damping": 5e4,
           "sleeper_spacing": 0.6, "sleeper_mass": 150.0, "ballast_stiffness": 5e7, "ballast_damping": 8e4, "n_sleepers": 60,
           "elements_per_bay": per_bay, "positions_per_bay": per_bay})
}

fn half_space() -> serde_json::Value {
    json!({"type": "half_space", "shear_modulus": 4.5e7, "poisson_ratio": 0.25, "density": 2000.0, "smoothing_time": 0.005})
}

fn tram_spec(rail: serde_json::Value, ground: bool, kernel: f64, duration: f64) -> SimulationSpec {
    let mut track = json!({"rail": rail, "kernel_duration": kernel, "distance_step": 0.1, "source_spacing": 0.1,
                           "ground_duration": 0.6, "receiver_every": 10});
    if ground {
        track["ground"] = half_space();
        track["receivers"] = json!([{"x": 22.0, "y": 8.0, "name": "8m"}, {"x": 22.0, "y": 24.0, "name": "24m"}]);
    }
    serde_json::from_value(json!({
        "profiles": [{"type": "bump", "start": 20.0, "length": 1.0, "height": -0.5e-3}],
        "vehicles": [{"vehicle": tram_vehicle(), "speed": {"type": "constant", "value": 11.1111}, "approach_length": 0.0}],
        "scheme": {"type": "central_difference"}, "time_step": 1e-4, "duration": duration, "track": track
    }))
    .unwrap()
}

/// CPU time of this process (all threads, user + system) [s], from /proc (Linux; 0 elsewhere):
/// on a shared machine the wall time depends on the others' load, the CPU time much less.
fn cpu_time() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

fn time_prepare(name: &str, spec: &SimulationSpec) {
    let (mut t, mut c) = (Vec::new(), Vec::new());
    for _ in 0..REPEAT {
        let (t0, c0) = (Instant::now(), cpu_time());
        let m = PreparedModel::new(spec).unwrap();
        t.push(t0.elapsed().as_secs_f64());
        c.push(cpu_time() - c0);
        drop(m);
    }
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    c.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("{name}: prepare median wall {:.3} s (min {:.3}), cpu {:.2} s (min {:.2})", t[REPEAT / 2], t[0], c[REPEAT / 2], c[0]);
}

fn samples(name: &str, spec: serde_json::Value, src_x: f64, dxs: &[f64], dt: f64, n: usize) {
    let g: GreensSpec = serde_json::from_value(spec).unwrap();
    let p = g.build_named("rail").unwrap();
    for &dx in dxs {
        let (mut s, mut r) = (vec![0.0; n], vec![0.0; n]);
        p.sample(SurfacePoint { x: src_x, y: 0.0 }, SurfacePoint { x: src_x + dx, y: 0.0 }, dt, &mut s, &mut r);
        let pick: Vec<usize> = [1, 2, 5, 17, n / 3, n / 2, n - 1].into_iter().collect();
        let sv: Vec<String> = pick.iter().map(|&k| format!("{:.17e}", s[k])).collect();
        let rv: Vec<String> = pick.iter().map(|&k| format!("{:.17e}", r[k])).collect();
        println!("{name} x_s {src_x} dx {dx}: k {pick:?}\n  step [{}]\n  ramp [{}]", sv.join(", "), rv.join(", "));
    }
}

/// Run time (prepared once per setting) with the receivers' per-step sums serial and split
/// across threads, and whether the two agree bit for bit.
fn time_run(name: &str, mut spec: SimulationSpec) {
    let mut outs = Vec::new();
    for parallel in [false, true] {
        spec.track.as_mut().unwrap().parallel_receivers = Some(parallel);
        let m = PreparedModel::new(&spec).unwrap();
        let (mut t, mut c) = (Vec::new(), Vec::new());
        let mut out = None;
        for _ in 0..REPEAT {
            let (t0, c0) = (Instant::now(), cpu_time());
            out = Some(m.run(None, &mut |_, _| true).unwrap());
            t.push(t0.elapsed().as_secs_f64());
            c.push(cpu_time() - c0);
        }
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        c.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!("{name}, receivers parallel {parallel}: run median wall {:.3} s (min {:.3}), cpu {:.2} s", t[REPEAT / 2], t[0], c[REPEAT / 2]);
        outs.push(out.unwrap().receiver_displacement);
    }
    println!("  bit-identical: {}", outs[0].iter().zip(&outs[1]).all(|(a, b)| a.to_bits() == b.to_bits()));
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("run") {
        time_run("tram 10 s, 2 receivers", tram_spec(kelvin(), true, 0.05, 10.0));
        let mut big = tram_spec(kelvin(), true, 0.05, 2.0);
        let t = big.track.as_mut().unwrap();
        t.ground_duration = 0.3;
        t.receivers = (0..16).map(|i| serde_json::from_value(json!({"x": 10.0 + i as f64, "y": 8.0 + 2.0 * i as f64})).unwrap()).collect();
        time_run("tram 2 s, 16 receivers", big);
        return;
    }
    if args.iter().any(|a| a == "--samples") {
        samples("kelvin", kelvin(), 0.0, &[0.0, 0.35, -1.2], 1e-4, 500);
        samples("two_layer", two_layer(), 0.0, &[0.0, 0.35, -1.2], 1e-4, 500);
        samples("discrete4", discrete(4), 0.25, &[0.0, 0.35, -1.2], 1e-4, 300);
        return;
    }
    let which = args.get(1).map(String::as_str).unwrap_or("all");
    if which == "all" || which == "tram" {
        time_prepare("tram: kelvin rail, no receivers", &tram_spec(kelvin(), false, 0.05, 10.0));
        time_prepare("tram: kelvin rail + half-space receivers", &tram_spec(kelvin(), true, 0.05, 10.0));
    }
    if which == "all" || which == "two_layer" {
        time_prepare("tram: two-layer rail, no receivers", &tram_spec(two_layer(), false, 0.05, 10.0));
    }
    if which == "all" || which == "discrete" {
        time_prepare("tram: discrete track 16 positions a bay, kernel 0.1 s", &tram_spec(discrete(16), false, 0.1, 1.0));
    }
}
