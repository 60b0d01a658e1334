//! Fixed-work driver for instruction-count profiling (`valgrind --tool=callgrind`), where
//! criterion's adaptive iteration counts would make totals incomparable between builds.
//!
//! `profile_step main_job` runs the main job (the 10 t half car over the 100 m bridge) end to
//! end once (10 350 steps, incl. set-up and recording); `profile_step <n_el> <n_steps>` runs
//! `simulate` on the same car over an `n_el`-element beam for `n_steps` steps (front axle on
//! the deck from the first step; a last argument `hash` prints a hash of the result table);
//! `profile_step torsion [n_el] [n_steps]` the same on the bending-torsion beam (a twist DOF
//! per node, half-bandwidth 4); `profile_step time [repeats] [n_el]` times the main job end
//! to end (or the case on an `n_el` beam) `repeats` times and prints the minimum and median
//! wall time (a quick A/B check between builds; criterion's `coupled` bench is the reported
//! measurement). `profile_step ensemble FILE N [nohist]` prepares the run described by the
//! JSON spec FILE (e.g. `vbikit.spec.to_json(sim)`) and runs samples `0..N` one after the
//! other (serially, so that callgrind counts are per sample), timing the profile synthesis of
//! each sample apart from the whole run; `nohist` keeps only the reductions.
//!
//! `banded` or `spectral` among the arguments forces that structure step (default: auto).
//!
//! Build: `cargo build --release -p vbikit-benches --example profile_step`.

use vbikit_core::excitation::ProfileSpec;
use vbikit_core::simulation::SimulationSpec;
use vbikit_core::structure::StructureStep;

fn spec(n_el: usize, duration: Option<f64>) -> SimulationSpec {
    SimulationSpec { profiles: vec![ProfileSpec::Smooth], duration, ..vbikit_benches::lecture_crossing(n_el) }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("time") {
        let repeats: usize = args.get(1).map_or(30, |s| s.parse().expect("repeats"));
        let n_el: usize = args.get(2).map_or(20, |s| s.parse().expect("n_el"));
        let s = spec(n_el, None);
        let mut times: Vec<f64> = (0..repeats)
            .map(|_| {
                let t0 = std::time::Instant::now();
                let r = vbikit_core::simulate(&s, &mut |_, _| true).expect("run");
                std::hint::black_box(r);
                t0.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!("{n_el} elements, {repeats} runs: min {:.3} ms, median {:.3} ms", times[0] * 1e3, times[repeats / 2] * 1e3);
        return;
    }
    if args.first().map(String::as_str) == Some("ensemble") {
        ensemble(&args[1..]);
        return;
    }
    let s = match args.first().map(String::as_str) {
        Some("main_job") | Some("seed000") | None => spec(20, None),
        Some("torsion") => {
            // The bending-torsion beam of the `coupled` bench's `shape_length/fe_torsion_6`
            // (GJ = 1.24e10 N m^2, I_b = 1.87e5 kg m^2/m), the car on the centre line.
            let n_el: usize = args.get(1).map_or(200, |s| s.parse().expect("n_el"));
            let n_steps: usize = args.get(2).map_or(2000, |s| s.parse().expect("n_steps"));
            let mut s = spec(n_el, Some(n_steps as f64 * 1e-3));
            if let Some(b) = s.bridge.as_mut() {
                b.beam = b.beam.clone().with_uniform_torsion(1.24e10, 1.87e5);
            }
            s
        }
        Some(n) => {
            let n_el: usize = n.parse().expect("n_el");
            let n_steps: usize = args.get(1).map_or(200, |s| s.parse().expect("n_steps"));
            spec(n_el, Some(n_steps as f64 * 1e-3))
        }
    };
    let mut s = s;
    // `banded` / `spectral` anywhere in the arguments force the structure step (default auto).
    for (word, step) in [("banded", StructureStep::Banded), ("spectral", StructureStep::Spectral)] {
        if args.iter().any(|a| a == word) {
            s.bridge.as_mut().expect("a bridge").structure_step = step;
        }
    }
    let r = vbikit_core::simulate(&s, &mut |_, _| true).expect("run");
    let peak = r.displacement.iter().cloned().fold(0.0f64, f64::min);
    let (n_steps, table) = (r.n_steps, r.into_table());
    // The hash only on request: it costs 8% of the run's instructions.
    let hash = if args.iter().any(|a| a == "hash") { format!(" table hash {:016x}", table_hash(&table, 0xcbf2_9ce4_8422_2325)) } else { String::new() };
    println!("steps {n_steps} peak midspan {peak:.12e}{hash}");
}

/// FNV-1a over every array's name, shape and value bits (compares two builds' results bit
/// for bit).
fn table_hash(table: &[vbikit_core::observe::NamedArray], mut h: u64) -> u64 {
    use vbikit_core::observe::Values;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    };
    for a in table {
        eat(a.name.as_bytes());
        a.shape.iter().for_each(|n| eat(&n.to_le_bytes()));
        match &a.values {
            Values::F64(v) => v.iter().for_each(|x| eat(&x.to_bits().to_le_bytes())),
            Values::Bool(v) => v.iter().for_each(|&x| eat(&[x as u8])),
            Values::Index(v) => v.iter().for_each(|x| eat(&x.to_le_bytes())),
            Values::Text(v) => v.iter().for_each(|x| eat(x.as_bytes())),
        }
    }
    h
}

fn ensemble(args: &[String]) {
    let text = std::fs::read_to_string(&args[0]).expect("spec file");
    let mut s: SimulationSpec = serde_json::from_str(&text).expect("spec");
    let n: u64 = args.get(1).map_or(10, |a| a.parse().expect("N"));
    if args.get(2).map(String::as_str) == Some("nohist") {
        s.outputs.histories = false.into();
    }
    let model = vbikit_core::prepare(&s).expect("prepare");
    let (mut t_profiles, mut t_runs) = (0.0, 0.0);
    let mut hash = 0xcbf2_9ce4_8422_2325;
    for k in 0..n {
        let t0 = std::time::Instant::now();
        for p in &s.profiles {
            let built = vbikit_core::excitation::Profile::from_spec(&vbikit_core::excitation::with_sample(p, k), "profiles").expect("profile");
            std::hint::black_box(built);
        }
        let t1 = std::time::Instant::now();
        let r = model.run(Some(k), &mut |_, _| true).expect("run");
        hash = table_hash(&r.into_table(), hash);
        t_profiles += (t1 - t0).as_secs_f64();
        t_runs += t1.elapsed().as_secs_f64();
    }
    println!(
        "{n} samples: profile synthesis {:.3} ms a sample, run (incl. its synthesis) {:.3} ms a sample; table hash {hash:016x}",
        1e3 * t_profiles / n as f64,
        1e3 * t_runs / n as f64
    );
}
