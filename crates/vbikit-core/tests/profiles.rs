//! Profiles and the not-a-knot spline against independent references: exact reproduction of
//! cubics, the full not-a-knot system solved densely here, finite differences, validation.

use nalgebra::{DMatrix, DVector};
use serde_json::json;
use vbikit_core::excitation::spline::{solve_tridiagonal, CubicSpline};
use vbikit_core::excitation::{Profile, ProfileSpec};
use vbikit_core::CoreError;

/// xorshift64*: reproducible random numbers without a dependency.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Random strictly increasing knots: n points with gaps in [0.2, 3] (ratio up to 15).
fn random_knots(rng: &mut Rng, n: usize) -> Vec<f64> {
    random_knots_gaps(rng, n, 0.2, 3.0)
}

fn random_knots_gaps(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    let mut x = vec![rng.uniform(-5.0, 5.0)];
    for _ in 1..n {
        let last = *x.last().unwrap();
        x.push(last + rng.uniform(lo, hi));
    }
    x
}

/// Test points: every knot, interval midpoints and random interior points.
fn probe_points(rng: &mut Rng, x: &[f64]) -> Vec<f64> {
    let mut p: Vec<f64> = x.to_vec();
    p.extend(x.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    p.extend((0..50).map(|_| rng.uniform(x[0], x[x.len() - 1])));
    p
}

/// max |error| / max |reference| for each of r, r', r''.
fn rel_errors(points: &[f64], got: impl Fn(f64) -> [f64; 3], want: impl Fn(f64) -> [f64; 3]) -> [f64; 3] {
    let mut err = [0.0f64; 3];
    let mut scale = [0.0f64; 3];
    for &x in points {
        let (g, w) = (got(x), want(x));
        for k in 0..3 {
            err[k] = err[k].max((g[k] - w[k]).abs());
            scale[k] = scale[k].max(w[k].abs());
        }
    }
    [0, 1, 2].map(|k| if scale[k] > 0.0 { err[k] / scale[k] } else { err[k] })
}

#[test]
fn not_a_knot_spline_reproduces_cubics_exactly() {
    // r'' of an interpolant is a second difference of the data, and uneven knots condition the
    // not-a-knot system worse, so even the exact spline of the rounded samples carries a
    // relative r'' error growing like eps (L / h_min)^2. Here: uniform knots up to n = 73 and
    // random gaps in [0.5, 2] up to n = 24 stay below 1e-12; random gaps in [0.2, 3] over
    // 35 m reach ~2e-12, and the dense LU solve of the full system shows the same (the data's
    // conditioning, not the algorithm). Cubics are written about the middle of the knots.
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut worst = [0.0f64; 3];
    for trial in 0..300 {
        let uniform = trial % 3 == 0;
        let n = if uniform { 4 + trial % 70 } else { 4 + trial % 21 };
        let x: Vec<f64> = if uniform { (0..n).map(|i| -2.0 + 0.2 * i as f64).collect() } else { random_knots_gaps(&mut rng, n, 0.5, 2.0) };
        let mid = 0.5 * (x[0] + x[n - 1]);
        let c = [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
        let p = move |t: f64| {
            let t = t - mid;
            [c[0] + t * (c[1] + t * (c[2] + t * c[3])), c[1] + t * (2.0 * c[2] + 3.0 * t * c[3]), 2.0 * c[2] + 6.0 * t * c[3]]
        };
        let y: Vec<f64> = x.iter().map(|&t| p(t)[0]).collect();
        let s = CubicSpline::new(x.clone(), &y).unwrap();
        let e = rel_errors(&probe_points(&mut rng, &x), |t| s.eval(t), p);
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
    }
    println!("cubic reproduction, worst relative errors (r, r', r''): {worst:?}");
    assert!(worst.iter().all(|e| *e <= 1e-12), "{worst:?}");
}

#[test]
fn short_samples_behave_as_matlab_line_and_parabola() {
    let mut rng = Rng(7);
    for _ in 0..50 {
        // n = 2: the straight line through the two points.
        let x = random_knots(&mut rng, 2);
        let (a, b) = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        let s = CubicSpline::new(x.clone(), &[a + b * x[0], a + b * x[1]]).unwrap();
        let e = rel_errors(&probe_points(&mut rng, &x), |t| s.eval(t), |t| [a + b * t, b, 0.0]);
        assert!(e.iter().all(|e| *e <= 1e-12), "line {e:?}");
        // n = 3: the parabola through the three points.
        let x = random_knots(&mut rng, 3);
        let c = [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
        let p = move |t: f64| [c[0] + t * (c[1] + t * c[2]), c[1] + 2.0 * c[2] * t, 2.0 * c[2]];
        let y: Vec<f64> = x.iter().map(|&t| p(t)[0]).collect();
        let s = CubicSpline::new(x.clone(), &y).unwrap();
        let e = rel_errors(&probe_points(&mut rng, &x), |t| s.eval(t), p);
        assert!(e.iter().all(|e| *e <= 1e-12), "parabola {e:?}");
    }
}

/// The not-a-knot spline written as its full linear system in the 4 (n - 1) coefficients
/// (local form a + b t + c t^2 + d t^3 per interval): interpolation at both ends of every
/// interval, C1 and C2 continuity at interior knots, C3 continuity at x_1 and x_{n-2}.
/// Solved densely by LU; returns the coefficients per interval.
fn dense_not_a_knot(x: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = x.len();
    let m = 4 * (n - 1);
    let mut a = DMatrix::zeros(m, m);
    let mut b = DVector::zeros(m);
    let mut row = 0;
    for i in 0..n - 1 {
        let h = x[i + 1] - x[i];
        a[(row, 4 * i)] = 1.0;
        b[row] = y[i];
        row += 1;
        for k in 0..4 {
            a[(row, 4 * i + k)] = h.powi(k as i32);
        }
        b[row] = y[i + 1];
        row += 1;
    }
    // Derivative j of interval i at its right end minus that of interval i+1 at its left end.
    let mut continuity = |row: &mut usize, i: usize, j: usize| {
        let h = x[i + 1] - x[i];
        for k in j..4 {
            let fall: f64 = (0..j).map(|q| (k - q) as f64).product();
            a[(*row, 4 * i + k)] = fall * h.powi((k - j) as i32);
        }
        let fact: f64 = (1..=j).map(|q| q as f64).product();
        a[(*row, 4 * (i + 1) + j)] = -fact;
        *row += 1;
    };
    for i in 0..n - 2 {
        continuity(&mut row, i, 1);
        continuity(&mut row, i, 2);
    }
    continuity(&mut row, 0, 3);
    continuity(&mut row, n - 3, 3);
    assert_eq!(row, m);
    let c = a.lu().solve(&b).expect("dense not-a-knot system");
    (0..n - 1).map(|i| [c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]]).collect()
}

#[test]
fn spline_equals_dense_not_a_knot_solution_on_random_data() {
    let mut rng = Rng(0xDEAD_BEEF);
    let mut worst = [0.0f64; 3];
    for trial in 0..100 {
        let n = 4 + trial % 30;
        let x = random_knots(&mut rng, n);
        let y: Vec<f64> = (0..n).map(|_| rng.uniform(-0.01, 0.01)).collect();
        let s = CubicSpline::new(x.clone(), &y).unwrap();
        let c = dense_not_a_knot(&x, &y);
        let reference = |t: f64| {
            let i = x.partition_point(|&k| k <= t).clamp(1, n - 1) - 1;
            let [a, b, cc, d] = c[i];
            let u = t - x[i];
            [a + u * (b + u * (cc + u * d)), b + u * (2.0 * cc + 3.0 * u * d), 2.0 * cc + 6.0 * u * d]
        };
        let e = rel_errors(&probe_points(&mut rng, &x), |t| s.eval(t), reference);
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
    }
    println!("spline vs dense not-a-knot system, worst relative errors: {worst:?}");
    assert!(worst.iter().all(|e| *e <= 1e-11), "{worst:?}");
}

#[test]
fn pivoting_tridiagonal_solver_equals_dense_lu() {
    let mut rng = Rng(42);
    for n in [1usize, 2, 3, 5, 17] {
        // Sub-diagonal larger than the diagonal on purpose: forces row interchanges.
        let sub: Vec<f64> = (0..n - 1).map(|_| rng.uniform(1.0, 3.0)).collect();
        let diag: Vec<f64> = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
        let sup: Vec<f64> = (0..n - 1).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let rhs: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                diag[i]
            } else if i == j + 1 {
                sub[j]
            } else if j == i + 1 {
                sup[i]
            } else {
                0.0
            }
        });
        let want = a.lu().solve(&DVector::from_vec(rhs.clone())).unwrap();
        let (mut s, mut d, mut u, mut x) = (sub, diag, sup, rhs);
        solve_tridiagonal(&mut s, &mut d, &mut u, &mut x).unwrap();
        let err = (DVector::from_vec(x) - &want).amax() / want.amax();
        assert!(err <= 1e-12, "n = {n}: {err}");
    }
}

fn profile(spec: serde_json::Value) -> Profile {
    Profile::from_spec(&serde_json::from_value(spec).unwrap(), "p").unwrap()
}

/// Central differences of r and r' against r' and r''.
fn assert_derivatives_consistent(p: &Profile, points: &[f64], tol: f64) {
    let h = 1e-5;
    for &x in points {
        let [r, d1, d2] = p.eval(x);
        let (rp, rm) = (p.eval(x + h), p.eval(x - h));
        let fd1 = (rp[0] - rm[0]) / (2.0 * h);
        let fd2 = (rp[1] - rm[1]) / (2.0 * h);
        assert!((fd1 - d1).abs() <= tol * d1.abs().max(1e-3), "x = {x}: r' = {d1}, fd {fd1} (r = {r})");
        assert!((fd2 - d2).abs() <= tol * d2.abs().max(1e-3), "x = {x}: r'' = {d2}, fd {fd2}");
    }
}

#[test]
fn bump_ramp_and_spline_derivatives_match_finite_differences() {
    let bump = profile(json!({"type": "bump", "start": 2.0, "length": 0.8, "height": 0.03}));
    let pts: Vec<f64> = (1..40).map(|i| 2.0 + 0.8 * i as f64 / 40.0).collect();
    assert_derivatives_consistent(&bump, &pts, 1e-6);
    assert_eq!(bump.eval(2.4)[0], 0.03); // crest at mid-length
    assert_eq!((bump.eval(1.9), bump.eval(2.9)), ([0.0; 3], [0.0; 3]));
    // Ramp: away from the kinks (the slope there is one-sided by design).
    let ramp = profile(json!({"type": "ramp", "start": 1.0, "length": 4.0, "height": -0.02}));
    let pts = [0.0, 0.5, 1.3, 2.0, 3.7, 4.9, 5.2, 10.0];
    assert_derivatives_consistent(&ramp, &pts, 1e-6);
    assert_eq!((ramp.eval(3.0), ramp.eval(6.0)), ([-0.01, -0.005, 0.0], [-0.02, 0.0, 0.0]));
    // Sampled: slope and curvature are the derivatives of the interpolant itself.
    let mut rng = Rng(3);
    let elevation: Vec<f64> = (0..60).map(|_| rng.uniform(-0.005, 0.005)).collect();
    let sampled = profile(json!({"type": "sampled", "elevation": elevation, "spacing": 0.2, "x_start": 1.0}));
    let pts: Vec<f64> = (0..200).map(|_| rng.uniform(1.01, 12.79)).filter(|x| ((x - 1.0) / 0.2 - ((x - 1.0) / 0.2).round()).abs() > 1e-3).collect();
    assert_derivatives_consistent(&sampled, &pts, 1e-5);
    assert_eq!(sampled.domain(), (1.0, 1.0 + 59.0 * 0.2));
}

#[test]
fn sampled_profile_holds_end_values_and_sums_add() {
    let p = profile(json!({"type": "sampled", "elevation": [0.0, 0.01, -0.02, 0.005, 0.0], "x": [0.0, 1.0, 2.5, 3.0, 4.0]}));
    assert_eq!(p.domain(), (0.0, 4.0));
    assert_eq!((p.eval(-1.0), p.eval(9.0)), ([0.0, 0.0, 0.0], [p.eval(4.0)[0], 0.0, 0.0]));
    assert!((p.eval(2.5)[0] + 0.02).abs() < 1e-15, "interpolates the samples");
    let parts = json!([
        {"type": "sampled", "elevation": [0.0, 0.01, -0.02, 0.005, 0.0], "x": [0.0, 1.0, 2.5, 3.0, 4.0]},
        {"type": "bump", "start": 1.0, "length": 1.0, "height": 0.02},
        {"type": "step", "position": 2.0, "height": 0.01},
        {"type": "sampled", "elevation": [0.0, 0.0], "x": [-1.0, 3.5]},
        {"type": "smooth"}
    ]);
    let sum = profile(json!({"type": "sum", "parts": parts}));
    assert_eq!(sum.domain(), (0.0, 3.5));
    let singles: Vec<Profile> = parts.as_array().unwrap().iter().map(|s| profile(s.clone())).collect();
    for x in [0.3, 1.2, 1.99, 2.0, 2.7, 3.4] {
        let want = singles.iter().fold([0.0; 3], |a, p| {
            let r = p.eval(x);
            [a[0] + r[0], a[1] + r[1], a[2] + r[2]]
        });
        assert_eq!(sum.eval(x), want);
    }
    let step = profile(json!({"type": "step", "position": 2.0, "height": 0.01}));
    assert_eq!((step.eval(1.999), step.eval(2.0)), ([0.0; 3], [0.01, 0.0, 0.0]));
}

fn config_field(spec: serde_json::Value) -> String {
    let spec: ProfileSpec = serde_json::from_value(spec).unwrap();
    match Profile::from_spec(&spec, "profiles[2]") {
        Err(CoreError::Config { field, .. }) => field,
        other => panic!("expected a ConfigError, got {other:?}"),
    }
}

#[test]
fn invalid_profiles_are_refused_naming_the_field() {
    let cases = [
        (json!({"type": "sampled", "elevation": [0.0], "spacing": 0.2}), "profiles[2].elevation"),
        (json!({"type": "sampled", "elevation": [], "x": []}), "profiles[2].elevation"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0, 2.0], "x": [0.0, 1.0]}), "profiles[2].x"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0, 2.0], "x": [0.0, 1.0, 1.0]}), "profiles[2].x[2]"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0, 2.0], "x": [0.0, 2.0, 1.0]}), "profiles[2].x[2]"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "spacing": 0.0}), "profiles[2].spacing"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "spacing": -0.2}), "profiles[2].spacing"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "x": [0.0, 1.0], "spacing": 0.2}), "profiles[2].spacing"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0]}), "profiles[2].x"),
        (json!({"type": "sampled", "elevation": [0.0, 1.0], "x": [0.0, 1.0], "x_start": 3.0}), "profiles[2].x_start"),
        (json!({"type": "ramp", "start": 0.0, "length": 0.0, "height": 0.1}), "profiles[2].length"),
        (json!({"type": "ramp", "start": 0.0, "length": -1.0, "height": 0.1}), "profiles[2].length"),
        (json!({"type": "bump", "start": 0.0, "length": 0.0, "height": 0.1}), "profiles[2].length"),
        (json!({"type": "sum", "parts": [{"type": "smooth"}, {"type": "bump", "start": 0.0, "length": -2.0, "height": 0.1}]}), "profiles[2].parts[1].length"),
        (
            json!({"type": "sum", "parts": [
            {"type": "sampled", "elevation": [0.0, 1.0], "x": [0.0, 1.0]},
            {"type": "sampled", "elevation": [0.0, 1.0], "x": [2.0, 3.0]}]}),
            "profiles[2].parts",
        ),
    ];
    for (spec, field) in cases {
        assert_eq!(config_field(spec.clone()), field, "{spec}");
    }
    // Non-finite values cannot be written in JSON: build the specs directly.
    let nan = ProfileSpec::Sampled { elevation: vec![0.0, f64::NAN, 1.0], x: None, spacing: Some(0.2), x_start: 0.0 };
    let inf = ProfileSpec::Sampled { elevation: vec![0.0, 1.0], x: Some(vec![0.0, f64::INFINITY]), spacing: None, x_start: 0.0 };
    let inf_spacing = ProfileSpec::Sampled { elevation: vec![0.0, 1.0], x: None, spacing: Some(f64::INFINITY), x_start: 0.0 };
    let nan_height = ProfileSpec::Bump { start: 0.0, length: 1.0, height: f64::NAN };
    for (spec, field) in [(nan, "p.elevation[1]"), (inf, "p.x[1]"), (inf_spacing, "p.spacing"), (nan_height, "p.height")] {
        match Profile::from_spec(&spec, "p") {
            Err(CoreError::Config { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{other:?}"),
        }
    }
}
