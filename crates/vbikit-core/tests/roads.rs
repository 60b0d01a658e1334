//! Issue 3: random road and rail profiles against their target spectra, reproducibility,
//! class fit, the filtered white noise, wheel irregularity. The Welch PSD used as reference here is
//! this file's own (Hann, 50 % overlap), independent of the core's `random::welch`.

use serde_json::json;
use vbikit_core::excitation::psd::{self, Spectrum};
use vbikit_core::excitation::random;
use vbikit_core::excitation::{Profile, ProfileSpec};

fn build(v: serde_json::Value) -> vbikit_core::Result<Profile> {
    let spec: ProfileSpec = serde_json::from_value(v).expect("spec parses");
    Profile::from_spec(&spec, "p")
}

fn samples(v: serde_json::Value) -> Vec<f64> {
    build(v).unwrap().samples().unwrap().1
}

/// Welch PSD, one-sided (Hann window, 50 % overlap), by a direct O(N^2)-free route: the
/// forward real FFT of each windowed segment (the core's plain `random::real_fft`, not its
/// `welch`: this file's windowing, averaging and scaling are its own; calling the core's FFT
/// keeps rustfft's generic planner out of this test crate, whose compile time it dominated).
fn welch_ref(r: &[f64], dx: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    let w: Vec<f64> = (0..seg).map(|i| (std::f64::consts::PI * i as f64 / seg as f64).sin().powi(2)).collect();
    let u: f64 = w.iter().map(|a| a * a).sum();
    let mut p = vec![0.0; seg / 2 + 1];
    let mut k = 0;
    let mut s = 0;
    while s + seg <= r.len() {
        let m = r[s..s + seg].iter().sum::<f64>() / seg as f64;
        let buf: Vec<f64> = (0..seg).map(|i| (r[s + i] - m) * w[i]).collect();
        let out = random::real_fft(&buf);
        for (a, c) in p.iter_mut().zip(&out) {
            *a += 2.0 * c.norm_sqr() * dx / u;
        }
        k += 1;
        s += seg / 2;
    }
    let f = (0..p.len()).map(|i| i as f64 / (seg as f64 * dx)).collect();
    (f, p.iter().map(|a| a / k as f64).collect())
}

/// Octave-band deviations [dB] of the Welch PSD from the target, full octaves from n_min.
fn octave_db(r: &[f64], dx: f64, seg: usize, target: &Spectrum, n_min: f64, n_max: f64) -> Vec<f64> {
    let (f, p) = welch_ref(r, dx, seg);
    let mut out = vec![];
    let mut lo = n_min;
    while lo * 2.0 <= n_max * 1.0001 {
        let (mut a, mut b) = (0.0, 0.0);
        for (&n, &g) in f.iter().zip(&p) {
            if n >= lo && n < 2.0 * lo {
                a += g;
                b += target.eval(n);
            }
        }
        out.push(10.0 * (a / b).log10());
        lo *= 2.0;
    }
    out
}

fn variance(r: &[f64]) -> f64 {
    let m = r.iter().sum::<f64>() / r.len() as f64;
    r.iter().map(|v| (v - m).powi(2)).sum::<f64>() / r.len() as f64
}

fn iso(class: &str, method: &str, length: f64, nh: usize) -> serde_json::Value {
    json!({"type": "iso8608", "class": class, "spacing": 0.1, "length": length, "seed": class.as_bytes()[0],
           "method": method, "n_harmonics": nh})
}

#[test]
fn iso_classes_match_target_psd_and_variance() {
    for (k, c) in psd::ISO_CLASSES.iter().enumerate() {
        let target = Spectrum::Iso8608 { gd_n0: 16e-6 * 4f64.powi(k as i32), n0: 0.1, w: 2.0 };
        let var_t = target.band_variance(0.011, 2.83);
        for (method, len) in [("harmonic", 12000.0), ("fft", 26000.0)] {
            let r = samples(iso(c, method, len, 4000));
            let db = octave_db(&r, 0.1, 1 << 15, &target, 0.011, 2.83);
            let ve = variance(&r) / var_t - 1.0;
            let worst = db.iter().fold(0.0f64, |a, d| a.max(d.abs()));
            println!("ISO {c} {method}: octave dB {db:.3?}, worst {worst:.3} dB, variance error {:.3} %", 100.0 * ve);
            assert!(worst < 1.5, "class {c} {method}: {db:?}");
            assert!(ve.abs() < 0.03, "class {c} {method}: variance error {ve}");
        }
    }
}

#[test]
fn harmonic_and_fft_agree_in_psd() {
    let a = samples(iso("D", "harmonic", 12000.0, 4000));
    let b = samples(iso("D", "fft", 12000.0, 4000));
    let t = Spectrum::Iso8608 { gd_n0: 1024e-6, n0: 0.1, w: 2.0 };
    let da = octave_db(&a, 0.1, 1 << 15, &t, 0.011, 2.83);
    let db = octave_db(&b, 0.1, 1 << 15, &t, 0.011, 2.83);
    for (x, y) in da.iter().zip(&db) {
        assert!((x - y).abs() < 1.5, "{da:?} vs {db:?}");
    }
}

#[test]
fn harmonic_variance_is_sum_of_mean_squares_exactly() {
    // n_min = dn/2 and length = 1/dn put every midpoint harmonic n_s = s dn (and every pair
    // sum/difference) on an integer number of cycles over the 1000 samples: discrete orthogonality.
    let t = Spectrum::Iso8608 { gd_n0: 256e-6, n0: 0.1, w: 2.0 };
    for seed in 0..6 {
        let h = random::harmonic_components(&t, 0.005, 2.005, 200, seed, 0, 0.0, None);
        let r = h.sample(0.0, 0.1, 1000);
        let mean = r.iter().sum::<f64>() / 1000.0;
        let var = r.iter().map(|v| v * v).sum::<f64>() / 1000.0;
        assert!(mean.abs() < 1e-12);
        assert!((var / h.variance() - 1.0).abs() < 1e-10, "seed {seed}: {var} vs {}", h.variance());
        // And through the profile API with the same grid.
        let p = samples(json!({"type": "iso8608", "class": "C", "n_min": 0.005, "n_max": 2.005, "n_harmonics": 200,
                               "spacing": 0.1, "length": 99.9, "seed": seed}));
        let var_p = p.iter().map(|v| v * v).sum::<f64>() / 1000.0;
        assert!((var_p / h.variance() - 1.0).abs() < 1e-10);
    }
}

#[test]
fn class_fit_returns_generating_class() {
    for c in psd::ISO_CLASSES {
        for method in ["fft", "harmonic"] {
            let r = samples(iso(c, method, 12000.0, 4000));
            let g = random::fit_gd_n0(&r, 0.1, 0.011, 2.83, 0.1, 2.0);
            let fit = psd::iso_class_of(g);
            println!("class {c} {method}: fitted Gd(n0) = {g:.4e} m^3 (class mean {:.4e}) -> {fit}", psd::iso_class_gd(c, "c").unwrap());
            assert_eq!(fit, c);
        }
    }
}

#[test]
fn same_seed_same_bytes_other_sample_differs_threads_irrelevant() {
    let spec = |k: u64| json!({"type": "iso8608", "class": "C", "spacing": 0.05, "length": 2000.0, "seed": 42, "sample": k, "method": "fft"});
    let a = samples(spec(0));
    let b = samples(spec(0));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let c = samples(spec(1));
    assert!(a.iter().zip(&c).filter(|(x, y)| x != y).count() > a.len() / 2);
    let h0 = samples(json!({"type": "iso8608", "class": "C", "spacing": 0.05, "length": 500.0, "seed": 42}));
    let hs: Vec<Vec<f64>> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..4).map(|_| s.spawn(|| samples(json!({"type": "iso8608", "class": "C", "spacing": 0.05, "length": 500.0, "seed": 42})))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for h in hs {
        assert!(h.iter().zip(&h0).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    // Phases are uniform in [0, 2 pi) (no golden values are pinned yet: see the issue note).
    let p = random::phases(1, 0, 0, 2);
    assert!(p.iter().all(|v| (0.0..2.0 * std::f64::consts::PI).contains(v)));
}

#[test]
fn fra_class_4_matches_target() {
    let target = Spectrum::Fra { av: 0.5376 };
    let (lo, hi) = (1.0 / 304.8, 1.0 / 1.524);
    let var_t = target.band_variance(lo, hi);
    for (method, len) in [("harmonic", 40000.0), ("fft", 65000.0)] {
        let r = samples(json!({"type": "rail_irregularity", "spectrum": "fra", "class": 4, "spacing": 0.25,
                                "length": len, "seed": 3, "method": method, "n_harmonics": 4000}));
        let db = octave_db(&r, 0.25, 1 << 15, &target, lo, hi);
        let ve = variance(&r) / var_t - 1.0;
        println!("FRA 4 {method}: octave dB {db:.3?}, variance error {:.3} % (target sigma {:.3} mm)", 100.0 * ve, 1e3 * var_t.sqrt());
        assert!(db.iter().all(|d| d.abs() < 1.5), "{db:?}");
        assert!(ve.abs() < 0.03);
    }
}

#[test]
fn german_and_rails() {
    let l = samples(json!({"type": "rail_irregularity", "spectrum": "german_high", "spacing": 0.25, "length": 2000.0, "seed": 1}));
    let r = samples(json!({"type": "rail_irregularity", "spectrum": "german_high", "spacing": 0.25, "length": 2000.0, "seed": 1,
                           "track": {"side": "right"}}));
    let same = samples(json!({"type": "rail_irregularity", "spectrum": "german_high", "spacing": 0.25, "length": 2000.0, "seed": 1,
                              "track": {"side": "right", "coherence": {"type": "identical"}}}));
    assert!(l.iter().zip(&same).all(|(a, b)| (a - b).abs() < 1e-15));
    let corr = l.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>() / (variance(&l) * variance(&r)).sqrt() / l.len() as f64;
    assert!(corr.abs() < 0.3, "independent rails correlate {corr}");
}

#[test]
fn bad_input_names_the_field() {
    let field = |v: serde_json::Value| match build(v) {
        Err(vbikit_core::CoreError::Config { field, .. }) => field,
        other => panic!("expected a config error, got {:?}", other.map(|_| ())),
    };
    assert_eq!(field(json!({"type": "iso8608", "gd_n0": -1e-6, "spacing": 0.1, "length": 100.0})), "p.gd_n0");
    // JSON has no NaN: set it on the parsed spec.
    let mut spec: ProfileSpec = serde_json::from_value(json!({"type": "iso8608", "gd_n0": 1e-6, "spacing": 0.1, "length": 100.0})).unwrap();
    if let ProfileSpec::Iso8608(s) = &mut spec {
        s.gd_n0 = Some(f64::NAN);
    }
    assert!(matches!(Profile::from_spec(&spec, "p"), Err(vbikit_core::CoreError::Config { field, .. }) if field == "p.gd_n0"));
    assert_eq!(field(json!({"type": "iso8608", "class": "Z", "spacing": 0.1, "length": 100.0})), "p.class");
    assert_eq!(field(json!({"type": "iso8608", "class": "A", "n_min": 2.0, "n_max": 1.0, "spacing": 0.1, "length": 100.0})), "p.n_min");
    assert_eq!(field(json!({"type": "iso8608", "class": "A", "spacing": 0.5, "length": 100.0})), "p.spacing");
    assert_eq!(field(json!({"type": "rail_irregularity", "spectrum": "fra", "class": 7, "spacing": 0.1, "length": 100.0})), "p.class");
    assert_eq!(field(json!({"type": "wheel", "radius": 0.0})), "p.radius");
    assert_eq!(field(json!({"type": "wheel", "radius": -0.4})), "p.radius");
}
