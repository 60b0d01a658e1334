//! The energy-harvesting suspension paper: the 7-DOF full car from the builder and from the library against the paper's
//! equations of motion, and the ride-comfort study (time vs frequency domain, damper power).

use nalgebra::{DMatrix, DVector};
use serde_json::json;
use vbikit_core::linear::ride::{log_frequencies, ride_frequency_domain, ride_time_domain, Controller, RideSpec, BODY_ACC, DAMPER_VELOCITY};
use vbikit_core::linear::undamped_modes;
use vbikit_core::lumped::SystemSpec;
use vbikit_core::vehicle::library::energy_harvesting_full_car;

// The energy-harvesting suspension paper Table 1.
const MB: f64 = 745.2;
const IX: f64 = 375.2;
const IY: f64 = 768.8;
const MF: f64 = 25.35;
const MR: f64 = 68.8;
const KF: f64 = 30000.0;
const KR: f64 = 32500.0;
const CF: f64 = 1000.0;
const CR: f64 = 1000.0;
const KT: f64 = 181000.0;
const A: f64 = 1.1161;
const B: f64 = 1.2319;
const C: f64 = 0.6280;
const D: f64 = 0.6490;

/// The right-hand sides of the energy-harvesting suspension paper section 3.2, transcribed term by term, in the paper's
/// coordinates `s = [x_b, phi, theta, x_w1, x_w2, x_w3, x_w4]` (1 FL, 2 FR, 3 RR, 4 RL;
/// theta nose down), with road inputs q1..q4 and damper forces u1..u4.
fn seed_rhs(s: &[f64; 7], sd: &[f64; 7], q: &[f64; 4], u: &[f64; 4]) -> [f64; 7] {
    let (xb, ph, th) = (s[0], s[1], s[2]);
    let (vb, vph, vth) = (sd[0], sd[1], sd[2]);
    let xbi = [xb - A * th + D * ph, xb - A * th - C * ph, xb + B * th - C * ph, xb + B * th + D * ph];
    let vbi = [vb - A * vth + D * vph, vb - A * vth - C * vph, vb + B * vth - C * vph, vb + B * vth + D * vph];
    let k = [KF, KF, KR, KR];
    let c = [CF, CF, CR, CR];
    let f: Vec<f64> = (0..4).map(|i| k[i] * (s[3 + i] - xbi[i]) + c[i] * (sd[3 + i] - vbi[i])).collect();
    let mut r = [0.0; 7];
    r[0] = f[0] + f[1] + f[2] + f[3] - u[0] - u[1] - u[2] - u[3];
    r[1] = D * (f[0] + f[3] - u[0] - u[3]) - C * (f[1] + f[2] - u[1] - u[2]);
    r[2] = B * (f[2] + f[3] - u[2] - u[3]) - A * (f[0] + f[1] - u[0] - u[1]);
    for i in 0..4 {
        r[3 + i] = KT * (q[i] - s[3 + i]) - f[i] + u[i];
    }
    r
}

/// Seed matrices by differentiating the RHS, mapped to our DOFs
/// `[bounce, roll, pitch (nose up), FL, FR, RL, RR]` (s = P z) and inputs ordered FL, FR, RL, RR.
fn seed_matrices() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let z7 = [0.0; 7];
    let z4 = [0.0; 4];
    let unit7 = |j: usize| {
        let mut e = [0.0; 7];
        e[j] = 1.0;
        e
    };
    let unit4 = |j: usize| {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        e
    };
    let ks = DMatrix::from_fn(7, 7, |i, j| -seed_rhs(&unit7(j), &z7, &z4, &z4)[i]);
    let cs = DMatrix::from_fn(7, 7, |i, j| -seed_rhs(&z7, &unit7(j), &z4, &z4)[i]);
    let bq = DMatrix::from_fn(7, 4, |i, j| seed_rhs(&z7, &z7, &unit4(j), &z4)[i]);
    let ms = DMatrix::from_diagonal(&DVector::from_vec(vec![MB, IX, IY, MF, MF, MR, MR]));
    let mut p = DMatrix::zeros(7, 7);
    for (si, zi, sign) in [(0, 0, 1.0), (1, 1, 1.0), (2, 2, -1.0), (3, 3, 1.0), (4, 4, 1.0), (5, 6, 1.0), (6, 5, 1.0)] {
        p[(si, zi)] = sign;
    }
    // Seed q order 1,2,3,4 = FL, FR, RR, RL; ours FL, FR, RL, RR.
    let mut qp = DMatrix::zeros(4, 4);
    for (s, z) in [(0, 0), (1, 1), (2, 3), (3, 2)] {
        qp[(s, z)] = 1.0;
    }
    (p.transpose() * ms * &p, p.transpose() * cs * &p, p.transpose() * ks * &p, p.transpose() * bq * qp)
}

fn builder_full_car() -> SystemSpec {
    let corners = [("fl", A, D, KF, CF, MF), ("fr", A, -C, KF, CF, MF), ("rl", -B, D, KR, CR, MR), ("rr", -B, -C, KR, CR, MR)];
    let mut bodies = vec![
        json!({"type": "mass", "name": "body", "mass": MB}),
        json!({"type": "rotor", "name": "roll", "inertia": IX}),
        json!({"type": "rotor", "name": "pitch", "inertia": IY}),
    ];
    let mut elements = vec![];
    let mut wheels = vec![];
    for (n, x, y, k, c, m) in corners {
        let w = format!("w_{n}");
        bodies.push(json!({"type": "mass", "name": w, "mass": m}));
        let mount = json!([["body", 1.0], ["roll", y], ["pitch", x]]);
        elements.push(json!({"type": "spring", "a": mount, "b": w, "stiffness": k}));
        elements.push(json!({"type": "damper", "a": mount, "b": w, "damping": c}));
        elements.push(json!({"type": "force", "a": w, "b": mount, "input": format!("u_{n}")}));
        wheels.push(json!({"body": w, "x_offset": x, "y_offset": y, "tyre_stiffness": KT}));
    }
    let mut with_tyres = elements.clone();
    for (n, ..) in corners {
        with_tyres.push(json!({"type": "spring", "a": format!("w_{n}"), "stiffness": KT, "base_input": format!("q_{n}")}));
    }
    let inputs: Vec<String> = ["q_fl", "q_fr", "q_rl", "q_rr", "u_fl", "u_fr", "u_rl", "u_rr"].iter().map(|s| s.to_string()).collect();
    serde_json::from_value(json!({"name": "full_car", "bodies": bodies, "elements": with_tyres, "inputs": inputs, "wheels": wheels})).unwrap()
}

fn max_rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

#[test]
fn seed004_car_from_builder_and_library_match_the_equations_of_motion() {
    let (m, c, k, bq) = seed_matrices();
    let s = builder_full_car().build().unwrap();
    let errs =
        [max_rel(&s.model.mass, &m), max_rel(&s.model.damping, &c), max_rel(&s.model.stiffness, &k), max_rel(&s.model.b0.columns(0, 4).into_owned(), &bq)];
    println!("builder vs seed 004 EOM (M, C, K, Bq): {errs:?}");
    assert!(errs.iter().all(|e| *e < 1e-12));
    let v = energy_harvesting_full_car().build("vehicle").unwrap();
    let errs = [max_rel(&v.mass, &m), max_rel(&v.damping_on_ground(), &c), max_rel(&v.stiffness_on_ground(), &k)];
    assert!(errs.iter().all(|e| *e < 1e-12), "library {errs:?}");
    // The builder's vehicle (tyres as wheels, not elements) equals the library's.
    let mut spec = builder_full_car();
    spec.elements.retain(|e| !matches!(e, vbikit_core::lumped::ElementSpec::Spring { b: None, .. }));
    let bv = spec.build().unwrap().to_vehicle().unwrap();
    assert!(max_rel(&bv.stiffness, &v.stiffness) < 1e-12 && (&bv.gravity_load - &v.gravity_load).amax() < 1e-12 * v.gravity_load.amax());
    let modes = undamped_modes(&m, &k).unwrap();
    println!("seed 004 undamped natural frequencies [Hz]: {:.4?}", modes.frequencies_hz);
}

fn long_spec() -> RideSpec {
    RideSpec { duration: 3000.0, time_step: 2e-3, seed: 7, ..RideSpec::default() }
}

/// Frequency-domain RMS values (|H|^2 times the road PSD, wheelbase delay, coherence) agree
/// with a long time-domain run within 3%.
#[test]
fn frequency_domain_rms_matches_long_time_run() {
    for coherence in [0.0, 0.5] {
        let spec = RideSpec { coherence, ..long_spec() };
        let run = ride_time_domain(&spec, false).unwrap();
        let (_, fd) = ride_frequency_domain(&spec, &log_frequencies(1e-3, 200.0, 4000)).unwrap();
        let mut worst = 0.0f64;
        for i in 0..15 {
            let e = (run.stats.rms[i] - fd.rms[i]).abs() / fd.rms[i];
            println!("coh {coherence} {:>22}: time {:.5e} freq {:.5e} ({:+.2}%)", fd.output_names[i], run.stats.rms[i], fd.rms[i], 100.0 * e);
            worst = worst.max(e);
        }
        let ew = (run.stats.weighted_rms - fd.weighted_rms).abs() / fd.weighted_rms;
        let ep: f64 = (0..4).map(|j| (run.stats.damper_power[j] - fd.damper_power[j]).abs() / fd.damper_power[j]).fold(0.0, f64::max);
        println!(
            "coh {coherence}: a_wk time {:.4} freq {:.4} ({}); power {:?} vs {:?}",
            run.stats.weighted_rms, fd.weighted_rms, fd.comfort, run.stats.damper_power, fd.damper_power
        );
        assert!(worst < 0.03 && ew < 0.03 && ep < 0.06, "worst {worst} wk {ew} power {ep}");
    }
}

/// Mean damper power from c (v_b - v_w)^2 equals the run's energy balance
/// (road work on the tyres minus the change of stored energy).
#[test]
fn damper_power_equals_energy_balance() {
    let spec = RideSpec { duration: 60.0, time_step: 5e-4, seed: 3, ..RideSpec::default() };
    let run = ride_time_domain(&spec, false).unwrap();
    let balance = run.energy_input - run.energy_change;
    let mean_power: f64 = run.stats.damper_power.iter().sum();
    let e = (mean_power * spec.duration - balance).abs() / balance;
    println!("dissipated {:.6} J, road work - dE {:.6} J, rel {e:e}", mean_power * spec.duration, balance);
    assert!(e < 1e-3);
}

/// Skyhook worked example: semi-active skyhook lowers the body acceleration and keeps the
/// damper dissipative; the linear skyhook's frequency-domain and time-domain RMS agree.
#[test]
fn skyhook_reduces_body_acceleration() {
    let base = RideSpec { duration: 600.0, time_step: 2e-3, seed: 11, ..RideSpec::default() };
    let passive = ride_time_domain(&base, false).unwrap();
    let sky = ride_time_domain(&RideSpec { controller: Controller::Skyhook { gain: 2500.0, semi_active: true }, ..base.clone() }, true).unwrap();
    println!("body acc rms passive {:.4} skyhook {:.4}", passive.stats.rms[BODY_ACC], sky.stats.rms[BODY_ACC]);
    assert!(sky.stats.rms[BODY_ACC] < 0.9 * passive.stats.rms[BODY_ACC]);
    let p = 19;
    for k in 0..sky.time.len() {
        for j in 0..4 {
            assert!(sky.control[k * 4 + j] * sky.outputs[k * p + DAMPER_VELOCITY + j] >= 0.0);
        }
    }
    let lin = RideSpec { controller: Controller::Skyhook { gain: 2500.0, semi_active: false }, duration: 3000.0, ..base };
    let run = ride_time_domain(&lin, false).unwrap();
    let (_, fd) = ride_frequency_domain(&lin, &log_frequencies(1e-3, 200.0, 4000)).unwrap();
    let e = (run.stats.rms[BODY_ACC] - fd.rms[BODY_ACC]).abs() / fd.rms[BODY_ACC];
    assert!(e < 0.03, "linear skyhook time {} freq {}", run.stats.rms[BODY_ACC], fd.rms[BODY_ACC]);
}

/// ISO 8608 road (class C, 72 km/h, both wheel paths, rear delayed by the wheelbase): the
/// frequency-domain RMS values (road PSD Gd(f/v)/v on the band, coherence gamma) agree with
/// a long time-domain run (600 s, 34 periods of the 355 m harmonic road) within 3%.
/// Variance of each output (and of the Wk-weighted body acceleration) for a road that is a
/// sum of harmonics, summed harmonic by harmonic from the car's frequency response: the input
/// phasors at harmonic s are `[L_s, R_s, L_s e^{-i w tau}, R_s e^{-i w tau}]`.
/// `exact`: this realisation's phasors; otherwise the ensemble expectation over the phases
/// (`E[L L*] = E[R R*] = A^2`, `E[L R*] = gamma A^2`).
fn harmonic_sum_variance(spec: &RideSpec, exact: bool) -> (Vec<f64>, f64) {
    use nalgebra::Complex;
    use vbikit_core::excitation::random::harmonic_components;
    use vbikit_core::linear::{frequency_response, iso2631};
    let rm = spec.model().unwrap();
    let r = spec.road.iso().unwrap().unwrap();
    let left = harmonic_components(&r.spectrum, r.n_min, r.n_max, r.n_harmonics, r.seed, r.sample, 0.0, None);
    let right = harmonic_components(&r.spectrum, r.n_min, r.n_max, r.n_harmonics, r.seed, r.sample, 0.0, Some(r.coherence));
    let sub = rm.ss.select(&[0, 1, 2, 3], &(0..rm.n_out).collect::<Vec<_>>()).unwrap();
    let freqs: Vec<f64> = left.freq.iter().map(|n| n * spec.speed).collect();
    let h = frequency_response(&sub, &freqs);
    let mut var = vec![0.0; rm.n_out];
    let mut wvar = 0.0;
    for (s, hs) in h.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * freqs[s];
        let e = Complex::from_polar(1.0, -w * rm.delay);
        let wk2 = iso2631::wk(freqs[s]).norm_sqr();
        for i in 0..rm.n_out {
            let hl = hs[(i, 0)] + hs[(i, 2)] * e;
            let hr = hs[(i, 1)] + hs[(i, 3)] * e;
            let v = if exact {
                let l = Complex::from_polar(left.amp[s], left.phase[s]);
                let rr = Complex::from_polar(right.amp[s], right.phase[s]);
                0.5 * (hl * l + hr * rr).norm_sqr()
            } else {
                let a2 = left.amp[s] * left.amp[s];
                let g = r.coherence.gamma(left.freq[s]);
                0.5 * a2 * (hl.norm_sqr() + hr.norm_sqr() + 2.0 * g * (hl * hr.conj()).re)
            };
            var[i] += v;
            if i == BODY_ACC {
                wvar += v * wk2;
            }
        }
    }
    (var, wvar)
}

/// ISO 8608 road, two coherences. A harmonic synthesis has fixed amplitudes, and the left and
/// right paths share the same frequencies: in one realisation the left/right cross-spectrum at
/// harmonic s is `A_s^2 cos(th_L - th_R)` (random), not its expectation `gamma A_s^2`, and a
/// longer record does not average it out (the two cosines have the same frequency). So a single
/// run differs from the frequency-domain RMS by a few per cent whatever its length (up to 6% on
/// the corner deflections, which the body cannot follow in warp and which are dominated by a
/// few long waves). The check is therefore split into three sharp ones:
/// 1. the 600 s time-domain run against the exact variance of *this* realisation, summed
///    harmonic by harmonic from the frequency response (0.5%: what is left is the linear
///    interpolation of the road between 2 ms samples under FOH and the finite record);
/// 2. the frequency-domain integral against the ensemble expectation of the harmonic sum
///    (0.1%: trapezoid on 4000 log frequencies vs the midpoint sum of 1000 harmonics);
/// 3. the mean over 200 phase samples of the realisation variance against the frequency domain,
///    within 4 standard errors (the ensemble statement that 1 and 2 do not make on their own).
#[test]
fn iso8608_road_frequency_domain_matches_long_time_run() {
    use vbikit_core::excitation::roads::CoherenceSpec;
    use vbikit_core::linear::ride::RideRoad;
    let iso = |coherence: CoherenceSpec, sample: u64| RideRoad::Iso8608 {
        class: Some("C".into()),
        gd_n0: None,
        n0: 0.1,
        waviness: 2.0,
        n_min: 0.011,
        n_max: 2.83,
        n_harmonics: 1000,
        seed: 5,
        sample,
        coherence,
    };
    for coherence in [CoherenceSpec::Independent, CoherenceSpec::Constant { value: 0.6 }] {
        let spec = RideSpec { speed: 20.0, duration: 600.0, time_step: 2e-3, road: iso(coherence, 0), ..RideSpec::default() };
        let run = ride_time_domain(&spec, false).unwrap();
        let (_, fd) = ride_frequency_domain(&spec, &log_frequencies(1e-3, 200.0, 4000)).unwrap();
        let (ex, exw) = harmonic_sum_variance(&spec, true);
        let (en, enw) = harmonic_sum_variance(&spec, false);
        // Ensemble over phase samples of the realisation variance (no time stepping needed).
        let n_s = 200;
        let p = ex.len();
        let mut sum = vec![0.0; p + 1];
        let mut sum2 = vec![0.0; p + 1];
        for smp in 0..n_s {
            let sp = RideSpec { road: iso(coherence, 1000 + smp), ..spec.clone() };
            let (v, w) = harmonic_sum_variance(&sp, true);
            for (i, x) in v.iter().chain([&w]).enumerate() {
                sum[i] += x;
                sum2[i] += x * x;
            }
        }
        let (mut w1, mut w2, mut w3) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..=p {
            let (name, t, r, e, f) = if i < p {
                (fd.output_names[i].as_str(), run.stats.rms[i], ex[i].sqrt(), en[i].sqrt(), fd.rms[i])
            } else {
                ("a_wk", run.stats.weighted_rms, exw.sqrt(), enw.sqrt(), fd.weighted_rms)
            };
            let mean = sum[i] / n_s as f64;
            let se = ((sum2[i] / n_s as f64 - mean * mean).max(0.0) / (n_s - 1) as f64).sqrt();
            let z = (mean - f * f) / se;
            println!(
                "{coherence:?} {name:>22}: time {t:.5e} realisation {r:.5e} ({:+.3}%) | freq {f:.5e} ensemble sum {e:.5e} ({:+.3}%) | single run vs freq {:+.2}%, {n_s}-sample mean variance vs freq {:+.2}% ({z:+.2} s.e.)",
                100.0 * (t / r - 1.0),
                100.0 * (f / e - 1.0),
                100.0 * (t / f - 1.0),
                100.0 * (mean / (f * f) - 1.0)
            );
            w1 = w1.max((t / r - 1.0).abs());
            w2 = w2.max((f / e - 1.0).abs());
            w3 = w3.max(z.abs());
        }
        println!(
            "{coherence:?}: worst time vs realisation {:.3}%, freq vs ensemble sum {:.4}%, ensemble mean {w3:.2} s.e.; a_wk {} ",
            100.0 * w1,
            100.0 * w2,
            fd.comfort
        );
        assert!(w1 < 5e-3, "time domain vs this realisation: {w1}");
        assert!(w2 < 1e-3, "frequency domain vs the ensemble harmonic sum: {w2}");
        assert!(w3 < 4.0, "ensemble mean vs frequency domain: {w3} standard errors");
    }
    // Bad road input names the field.
    let bad = RideSpec {
        road: RideRoad::Iso8608 {
            class: Some("Z".into()),
            gd_n0: None,
            n0: 0.1,
            waviness: 2.0,
            n_min: 0.011,
            n_max: 2.83,
            n_harmonics: 10,
            seed: 0,
            sample: 0,
            coherence: CoherenceSpec::Independent,
        },
        ..RideSpec::default()
    };
    let e = ride_time_domain(&bad, false).unwrap_err().to_string();
    assert!(e.contains("road.class"), "{e}");
}
