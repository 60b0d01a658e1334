//! What a run records: the online reductions equal the same quantities taken from the full
//! histories, a reductions-only run gives bit-identical reductions with no history, decimated
//! histories are the kept rows of the full ones, peak memory of a reductions-only run is flat
//! in run length (counted by a global allocator that tracks the live bytes), and the ensemble
//! statistics equal the two-pass mean and standard deviation of the runs and do not depend on
//! the number of threads.

use vbikit_core::observe::find;
use vbikit_core::simulation::{OutputSpec, SimulationResult, SimulationSpec, VehicleRunSpec};
use vbikit_core::vehicle::library::lecture_half_car;
use vbikit_core::{ensemble, simulate, PreparedModel};

mod support;

#[global_allocator]
static GLOBAL: support::heap::Counting = support::heap::Counting;

/// The tests of this file run one at a time (so the measurements do not compete for the cores).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// The VBI lecture's half car on its 100 m bridge (EI = 156 GN m^2, rho A = 3000 kg/m, 20
/// elements) over an ISO 8608 class C deck at 20 m/s (with an explicit `duration`: a smooth
/// road, which covers any length).
fn lecture_case(duration: Option<f64>, outputs: OutputSpec) -> SimulationSpec {
    SimulationSpec {
        profiles: if duration.is_some() { vec![] } else { vec![support::iso_class_c(0)] },
        duration,
        outputs,
        ..SimulationSpec::new(Some(support::lecture_bridge(20)), vec![VehicleRunSpec::at_speed(lecture_half_car(), 20.0)], 1e-3)
    }
}

fn run(spec: &SimulationSpec) -> SimulationResult {
    simulate(spec, &mut |_, _| true).unwrap()
}

fn reduction<'a>(r: &'a SimulationResult, name: &str) -> &'a [f64] {
    r.reductions.iter().find(|a| a.name == name).unwrap_or_else(|| panic!("no reduction {name}")).as_f64()
}

/// Column `c` of a row-major `n x n_cols` history.
fn column(h: &[f64], n_cols: usize, c: usize) -> Vec<f64> {
    h.iter().skip(c).step_by(n_cols).copied().collect()
}

#[test]
fn reductions_equal_the_histories_and_need_none() {
    let _serial = serial();
    let full = run(&lecture_case(None, OutputSpec::default()));
    let n_p = full.output_positions.len();
    let n_w = full.wheel_vehicle.len();
    for (name, h, n) in [("displacement", &full.displacement, n_p), ("bending_moment", &full.bending_moment, n_p), ("contact_force", &full.contact_force, n_w)]
    {
        for c in 0..n {
            let col = column(h, n, c);
            let max = col.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = col.iter().copied().fold(f64::INFINITY, f64::min);
            let k = (0..col.len()).fold(0, |b, i| if col[i].abs() > col[b].abs() { i } else { b });
            let rms = (col.iter().map(|x| x * x).sum::<f64>() / col.len() as f64).sqrt();
            assert_eq!(reduction(&full, &format!("{name}.max"))[c], max, "{name}.max");
            assert_eq!(reduction(&full, &format!("{name}.min"))[c], min, "{name}.min");
            assert_eq!(reduction(&full, &format!("{name}.peak"))[c], col[k], "{name}.peak");
            assert_eq!(reduction(&full, &format!("{name}.peak_time"))[c], full.time[k], "{name}.peak_time");
            assert!((reduction(&full, &format!("{name}.rms"))[c] - rms).abs() <= 1e-12 * rms, "{name}.rms");
        }
    }
    // The DAF from the online peaks is the ratio of the history peaks.
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert_eq!(full.daf_displacement[0], peak(&full.displacement) / peak(&full.static_displacement));

    // Reductions only: no history at all, the same reductions and DAF bit for bit.
    let lean = run(&lecture_case(None, OutputSpec { histories: false.into(), ..OutputSpec::default() }));
    assert!(lean.time.is_empty() && lean.contact_force.is_empty() && lean.displacement.is_empty());
    assert!(lean.vehicles[0].acceleration.is_empty());
    assert_eq!(lean.reductions, full.reductions);
    assert_eq!(lean.daf_displacement, full.daf_displacement);
    assert_eq!(lean.deck_peak_displacement, full.deck_peak_displacement);
}

#[test]
fn decimated_histories_are_the_kept_rows() {
    let _serial = serial();
    let full = run(&lecture_case(None, OutputSpec { energy: true, ..OutputSpec::default() }));
    let every = 7;
    let thin = run(&lecture_case(None, OutputSpec { energy: true, history_every: every, ..OutputSpec::default() }));
    let n_rows = full.n_steps / every + 1;
    assert_eq!(thin.time.len(), n_rows);
    let n_w = full.wheel_vehicle.len();
    for (i, t) in thin.time.iter().enumerate() {
        let k = i * every;
        assert_eq!(*t, full.time[k]);
        assert_eq!(thin.contact_force[i * n_w..(i + 1) * n_w], full.contact_force[k * n_w..(k + 1) * n_w]);
        // The contact work is integrated over every step, not over the kept ones.
        assert_eq!(thin.energy[i * 7..(i + 1) * 7], full.energy[k * 7..(k + 1) * 7]);
    }
    assert_eq!(thin.reductions, full.reductions);
}

/// Peak live heap bytes while running `spec`.
fn peak_bytes(spec: &SimulationSpec) -> usize {
    let model = PreparedModel::new(spec).unwrap();
    let (r, peak) = support::heap::peak_above_start(|| model.run(None, &mut |_, _| true).unwrap());
    drop(r);
    peak
}

#[test]
fn memory_of_a_reductions_only_run_is_flat_in_run_length() {
    let _serial = serial();
    let lean = OutputSpec { histories: false.into(), ..OutputSpec::default() };
    // 1e4 and 1e6 steps (the vehicle runs on past the deck on the smooth road).
    let short = peak_bytes(&lecture_case(Some(10.0), lean.clone()));
    let long = peak_bytes(&lecture_case(Some(1000.0), lean));
    // The same few kilobytes whatever the length (a 100x longer run may differ by a few
    // allocator-rounding bytes, not by its length).
    assert!(long <= short + 1024, "reductions only: {short} B at 1e4 steps, {long} B at 1e6 steps");
    eprintln!("peak heap of one run, reductions only: {short} B at 1e4 steps, {long} B at 1e6 steps");
    // With histories the recording grows with the run: the check is not vacuous.
    let with = peak_bytes(&lecture_case(Some(100.0), OutputSpec::default()));
    eprintln!("with histories: {with} B at 1e5 steps");
    assert!(with > 20 * short, "histories: {with} B at 1e5 steps vs {short} B reductions only");
}

#[test]
fn ensemble_statistics_are_the_two_pass_ones_for_any_thread_count() {
    let _serial = serial();
    let spec = lecture_case(None, OutputSpec::default());
    let model = PreparedModel::new(&spec).unwrap();
    let samples: Vec<u64> = (0..9).collect();
    let runs = ensemble::run_many(&model, &samples, Some(2), &|_, _| true).unwrap();
    let one = ensemble::statistics(&model, &samples, Some(1), &|_, _| true).unwrap();
    let two = ensemble::statistics(&model, &samples, Some(2), &|_, _| true).unwrap();
    assert_eq!(one.arrays, two.arrays, "statistics depend on the number of threads");
    let n = samples.len() as f64;
    let mean = find(&one.arrays, "displacement.mean").unwrap().as_f64();
    let std = find(&one.arrays, "displacement.std").unwrap().as_f64();
    let scale = runs.iter().flat_map(|r| r.displacement.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 0..mean.len() {
        let m = runs.iter().map(|r| r.displacement[k]).sum::<f64>() / n;
        let v = runs.iter().map(|r| (r.displacement[k] - m).powi(2)).sum::<f64>() / (n - 1.0);
        assert!((mean[k] - m).abs() <= 1e-13 * scale, "mean at {k}");
        assert!((std[k] - v.sqrt()).abs() <= 1e-9 * scale, "std at {k}");
    }
    // Peak statistics: the mean of the per-run peak magnitudes.
    let peaks: Vec<f64> = runs.iter().map(|r| reduction(r, "displacement.peak")[0].abs()).collect();
    let pm = find(&one.arrays, "displacement.peak_abs.mean").unwrap().as_f64()[0];
    assert!((pm - peaks.iter().sum::<f64>() / n).abs() <= 1e-15 * pm.max(1e-300) * 10.0);
    // The ensemble DAF exceeds 1 and is consistent with its definition.
    let daf = find(&one.arrays, "daf_ensemble").unwrap().as_f64()[0];
    let stat = find(&one.arrays, "static_displacement.mean").unwrap().as_f64();
    let ys = stat.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let yd = (0..mean.len()).fold(0.0f64, |m, k| m.max((mean[k] - stat[k] + std[k]).abs()));
    assert_eq!(daf, (ys + yd) / ys);
    assert!(daf > 1.0);
}
