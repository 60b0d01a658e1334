//! The layered-soil provider (stiffness-matrix method, `track/layered_soil.rs`) against
//! independent references: Lamb's closed-form half-space compliance in (k, omega), the
//! closed-form band-limited half-space provider (Kausel 2013 / Pekeris 1955) for a profile
//! of identical layers, Boussinesq's static limit, and convergence in its grids.

use vbikit_core::track::greens::{GreensFunction, SurfacePoint};
use vbikit_core::track::half_space::HalfSpace;
use vbikit_core::track::layer_matrices::{half_space_compliance, surface_compliance, Base, Layer, Material, C64};
use vbikit_core::track::layered_soil::{LayeredSoil, LayeredSoilParams};

fn soil(c_s: f64, nu: f64, xi: f64) -> Material {
    Material { shear_wave_speed: c_s, poisson_ratio: nu, density: 2000.0, damping_ratio: xi }
}

fn pts(r: f64) -> (SurfacePoint, SurfacePoint) {
    (SurfacePoint { x: 0.0, y: 0.0 }, SurfacePoint { x: r * 0.6, y: r * 0.8 })
}

#[test]
fn identical_layers_reproduce_lambs_compliance_in_k_omega() {
    // Lamb's closed form (RAIL_REFERENCE-style formula in layer_matrices::half_space_compliance,
    // written independently of the stiffness matrices) against three identical layers on the
    // same half-space, damped and undamped, at real and windowed frequencies.
    for &xi in &[0.0, 0.03] {
        let m = soil(150.0, 0.3, xi);
        let layers = vec![Layer { material: m, thickness: 1.5 }, Layer { material: m, thickness: 0.7 }, Layer { material: m, thickness: 4.0 }];
        for &w in &[C64::new(2.0 * std::f64::consts::PI * 20.0, -5.0), C64::new(300.0, 0.0), C64::new(0.0, -8.0), C64::new(1000.0, -3.0)] {
            for &k in &[0.01, 0.5, 1.3, 2.9, 7.0, 20.0, 60.0] {
                let a = surface_compliance(&layers, &Base::HalfSpace(m), k, w).unwrap();
                let b = half_space_compliance(&m, k, w);
                // Both in double precision without cancellation: agreement to round-off.
                assert!((a - b).norm() <= 1e-12 * b.norm(), "xi {xi} w {w} k {k}: {a} vs {b}");
            }
        }
    }
}

fn profile(layers: &[(f64, Material)], base: Base, duration: f64, max_distance: f64) -> LayeredSoilParams {
    LayeredSoilParams {
        layers: layers.iter().map(|&(t, m)| Layer { material: m, thickness: t }).collect(),
        base,
        smoothing_time: 0.005,
        duration,
        max_distance,
        distance_step: None,
        time_step: None,
    }
}

/// Largest errors of the step and ramp samples against `reference`, relative to the
/// reference's peaks, over distances `rs` (1 ms samples, 0.4 s).
fn errors(a: &dyn GreensFunction, reference: &dyn GreensFunction, rs: &[f64]) -> (f64, f64) {
    let (dt, n) = (1e-3, 400);
    let (mut es, mut er) = (0.0f64, 0.0f64);
    for &r in rs {
        let (s, q) = pts(r);
        let (mut x, mut xr, mut y, mut yr) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        a.sample(s, q, dt, &mut x, &mut xr);
        reference.sample(s, q, dt, &mut y, &mut yr);
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rpeak = yr.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        es = es.max(x.iter().zip(&y).fold(0.0f64, |m, (u, v)| m.max((u - v).abs())) / peak);
        er = er.max(xr.iter().zip(&yr).fold(0.0f64, |m, (u, v)| m.max((u - v).abs())) / rpeak);
    }
    (es, er)
}

/// Distances on and between the default table rows (c_s sigma / 8 = 0.09375 m at 150 m/s).
const DISTANCES: [f64; 6] = [3.0, 8.0, 8.03, 17.0, 24.0, 29.0];

#[test]
fn identical_layers_reproduce_the_closed_form_half_space() {
    // The headline two-methods check: three layers of the half-space's own material over it
    // against Kausel's closed form (2013; = Pekeris for nu = 1/4), band-limited by the same
    // 5 ms Gaussian. Measured on the default grid: step 3.1e-5 of its peak (the 4-point
    // interpolation in time and distance, ~1e-5 each, and the wavenumber truncation, ~5e-6:
    // see the convergence test), ramp 7e-7. Tolerances: 3x the measured.
    let m = soil(150.0, 0.25, 0.0);
    let p = profile(&[(2.0, m), (3.0, m), (1.0, m)], Base::HalfSpace(m), 0.4, 30.0);
    let t = std::time::Instant::now();
    let layered = LayeredSoil::new(&p, "ground").unwrap();
    println!("plan {:?}: {:.2} s", layered.plan_used(), t.elapsed().as_secs_f64());
    let hs = HalfSpace::new(m.shear_modulus(), 0.25, 2000.0, 0.005);
    let (es, er) = errors(&layered, &hs, &DISTANCES);
    println!("identical layers vs closed form: step {es:.2e}, ramp {er:.2e} of the peaks");
    assert!(es < 1e-4 && er < 2e-6, "step {es:.2e}, ramp {er:.2e}");
    // The static limit: Boussinesq's (1 - nu)/(2 pi G r) at the table's end (measured: up to
    // 1.3e-5, within the step samples' error above).
    for &r in &DISTANCES {
        let (s, q) = pts(r);
        let st = layered.static_response(s, q).unwrap();
        let exact = (1.0 - 0.25) / (2.0 * std::f64::consts::PI * m.shear_modulus() * r);
        assert!((st - exact).abs() < 5e-5 * exact, "r {r}: static {st:e} vs Boussinesq {exact:e}");
    }
}

#[test]
fn finer_grids_converge_to_the_closed_form() {
    // Halving the table's time and distance steps and widening the wavenumber range (the
    // three sources of the 3e-5 above) must bring the layered provider closer to the closed
    // form; the error of the default grid is then the interpolation's (fourth order: halving
    // both steps divides it by about 3 here, the rest being the wavenumber truncation).
    let m = soil(150.0, 0.25, 0.0);
    let hs = HalfSpace::new(m.shear_modulus(), 0.25, 2000.0, 0.005);
    let coarse = profile(&[(2.0, m), (4.0, m)], Base::HalfSpace(m), 0.4, 30.0);
    let mut fine = coarse.clone();
    let (dr, dt) = coarse.grid();
    fine.distance_step = Some(dr / 2.0);
    fine.time_step = Some(dt / 2.0);
    let e_coarse = errors(&LayeredSoil::new(&coarse, "g").unwrap(), &hs, &DISTANCES);
    let e_fine = errors(&LayeredSoil::new(&fine, "g").unwrap(), &hs, &DISTANCES);
    println!("steps (dr, dt) = ({dr}, {dt}): {:.2e} {:.2e}; halved: {:.2e} {:.2e}", e_coarse.0, e_coarse.1, e_fine.0, e_fine.1);
    assert!(e_fine.0 < 0.5 * e_coarse.0, "{e_fine:?} vs {e_coarse:?}");
}

/// Root of `1 / u_z(k)` near `k` (the surface-wave pole), secant iteration in complex `k`.
fn pole_near(layers: &[Layer], base: &Base, omega: f64, mut k0: f64) -> f64 {
    let f = |k: C64| -> C64 {
        // Real k only in the stiffness functions: evaluate on the real axis and extrapolate
        // linearly in the imaginary direction (the root is real for an undamped profile).
        1.0 / surface_compliance(layers, base, k.re, C64::new(omega, 0.0)).unwrap()
    };
    let mut k1 = k0 * 1.001;
    let (mut f0, mut f1) = (f(C64::new(k0, 0.0)), f(C64::new(k1, 0.0)));
    for _ in 0..60 {
        let k2 = k1 - (f1 * (k1 - k0) / (f1 - f0)).re;
        k0 = k1;
        f0 = f1;
        k1 = k2;
        f1 = f(C64::new(k1, 0.0));
        if (k1 - k0).abs() < 1e-14 * k1 {
            break;
        }
    }
    k1
}

#[test]
fn fundamental_mode_of_a_layer_on_rigid_base_is_the_rayleigh_wave() {
    // RAIL_REFERENCE's dispersion check (a homogeneous 30 m layer on a rigid base, c_s = 100
    // m/s, nu = 0.25, 20 Hz): the exact Rayleigh speed 0.919402 c_s = 91.940 m/s (Pekeris'
    // gamma = 1.087664; the thin-layer method with h = 0.05 m gives 91.947). With exact layer
    // matrices the pole of the surface compliance is the Rayleigh wave's to the layer depth's
    // influence, exp(-2 k 30) ~ 1e-70.
    let m = soil(100.0, 0.25, 0.0);
    let layers = [Layer { material: m, thickness: 30.0 }];
    let omega = 2.0 * std::f64::consts::PI * 20.0;
    let k = pole_near(&layers, &Base::Rigid, omega, omega / 91.0);
    let c = omega / k;
    let exact = 100.0 / 1.087_664_3;
    println!("fundamental phase velocity at 20 Hz: {c:.6} m/s (Rayleigh {exact:.6})");
    assert!((c - exact).abs() < 1e-4, "{c} vs {exact}");
}

#[test]
fn kausel_profile_static_limit_matches_the_static_wavenumber_integral() {
    // The Kausel three-layer profile (c_s = 200, 141, 200 m/s; H = 2, 3 m; rho = 2000,
    // nu = 0.25). Reference: the static surface compliance integrated directly at a vanishing
    // imaginary frequency (omega = -1e-4 i rad/s, the Laplace-domain static limit: no poles on
    // the k axis, no window, no FFT, no time integration), (1/2 pi) int u_z(k) J_0(k r) k dk
    // with the top layer's Boussinesq term subtracted and added back exactly, composite
    // 4-point Gauss-Legendre on 1e5 panels to k = 20 1/m (the remainder decays like
    // exp(-2 k h_1)). The step response approaches it like t^-2 (the modes trapped in the
    // soft layer: 1.8e-4 of it at 0.6 s, 4.6e-5 at 1.2 s, 3.0e-5 at 1.5 s at r = 4 m), so the
    // check is the Richardson extrapolation of the samples at 1.2 and 1.5 s to t -> inf.
    let (a, b) = (soil(200.0, 0.25, 0.0), soil(141.0, 0.25, 0.0));
    let p = profile(&[(2.0, a), (3.0, b)], Base::HalfSpace(a), 1.5, 6.0);
    let layered = LayeredSoil::new(&p, "g").unwrap();
    let omega = C64::new(0.0, -1e-4);
    let amp = (1.0 - 0.25) / a.shear_modulus();
    let r = 4.0;
    let (n, kmax) = (100_000, 20.0);
    let h = kmax / n as f64;
    let gl = [
        (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        (-0.339_981_043_584_856, 0.652_145_154_862_546_1),
        (0.339_981_043_584_856, 0.652_145_154_862_546_1),
        (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    ];
    let mut sum = 0.0;
    for i in 0..n {
        let c = (i as f64 + 0.5) * h;
        for &(x, w) in &gl {
            let k = c + 0.5 * h * x;
            let u = surface_compliance(&p.layers, &p.base, k, omega).unwrap().re - amp / k;
            sum += 0.5 * h * w * u * libm::j0(k * r) * k;
        }
    }
    let reference = sum / (2.0 * std::f64::consts::PI) + amp / (2.0 * std::f64::consts::PI * r);
    let (s, q) = pts(r);
    let (mut x, mut xr) = (vec![0.0; 1501], vec![0.0; 1501]);
    layered.sample(s, q, 1e-3, &mut x, &mut xr);
    let (t1, t2) = (1.2, 1.5);
    let extrapolated = (x[1500] * t2 * t2 - x[1200] * t1 * t1) / (t2 * t2 - t1 * t1);
    println!(
        "r {r}: S(0.6, 1.2, 1.5 s) / static - 1 = {:.2e} {:.2e} {:.2e}; extrapolated {:.2e}",
        x[600] / reference - 1.0,
        x[1200] / reference - 1.0,
        x[1500] / reference - 1.0,
        extrapolated / reference - 1.0
    );
    // Bounds: between the Boussinesq values of the stiffest and the softest material.
    let bound = |m: &Material| 0.75 / (2.0 * std::f64::consts::PI * m.shear_modulus() * r);
    assert!(reference > bound(&a) && reference < bound(&b));
    assert!((x[1500] / reference - 1.0).abs() < 1e-4);
    assert!((extrapolated / reference - 1.0).abs() < 1e-5, "{extrapolated:e} vs {reference:e}");
}

#[test]
fn the_spec_refuses_invalid_profiles_naming_the_field() {
    use vbikit_core::track::greens_spec::GreensSpec;
    let good = serde_json::json!({
        "type": "layered_soil", "smoothing_time": 0.005, "duration": 0.2, "max_distance": 5.0,
        "base": {"type": "half_space", "shear_wave_speed": 200.0, "poisson_ratio": 0.25, "density": 2000.0},
        "layers": [{"thickness": 2.0, "shear_wave_speed": 141.0, "poisson_ratio": 0.25, "density": 2000.0, "damping_ratio": 0.02}]
    });
    let spec: GreensSpec = serde_json::from_value(good.clone()).unwrap();
    assert_eq!(spec.type_name(), "layered_soil");
    spec.validate("track.ground").unwrap();
    let cases: [(&str, serde_json::Value, &str); 7] = [
        ("/layers/0/thickness", serde_json::json!(0.0), "track.ground.layers[0].thickness"),
        ("/layers/0/shear_wave_speed", serde_json::json!(-1.0), "track.ground.layers[0].shear_wave_speed"),
        ("/layers/0/poisson_ratio", serde_json::json!(0.5), "track.ground.layers[0].poisson_ratio"),
        ("/layers/0/damping_ratio", serde_json::json!(0.3), "track.ground.layers[0].damping_ratio"),
        ("/base/density", serde_json::json!(0.0), "track.ground.base.density"),
        ("/time_step", serde_json::json!(0.004), "track.ground.time_step"),
        ("/layers", serde_json::json!([]), "track.ground.layers"),
    ];
    for (ptr, value, field) in cases {
        let mut v = good.clone();
        if ptr == "/time_step" {
            v["time_step"] = serde_json::Value::Null;
        }
        *v.pointer_mut(ptr).unwrap_or_else(|| panic!("{ptr}")) = value;
        let s: GreensSpec = serde_json::from_value(v).unwrap();
        match s.validate("track.ground") {
            Err(vbikit_core::error::CoreError::Config { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{ptr}: {other:?}"),
        }
    }
    // A rigid base needs no material; unknown fields are refused.
    let mut v = good.clone();
    v["base"] = serde_json::json!({"type": "rigid"});
    serde_json::from_value::<GreensSpec>(v).unwrap().validate("g").unwrap();
    let mut v = good;
    v["layers"][0]["thicknes"] = serde_json::json!(1.0);
    assert!(serde_json::from_value::<GreensSpec>(v).is_err());
}

#[test]
#[ignore = "cost measurement (README_BENCH.md): cargo test --release --test layered_soil -- --ignored --nocapture"]
fn preparation_cost_of_the_tram_example() {
    // examples/rail/tram_40kmh_layered.toml's ground: Kausel's profile, 0.6 s, 55 m.
    let (a, b) = (soil(200.0, 0.25, 0.0), soil(141.0, 0.25, 0.0));
    let p = profile(&[(2.0, a), (3.0, b)], Base::HalfSpace(a), 0.6, 55.0);
    let t = std::time::Instant::now();
    let l = LayeredSoil::new(&p, "g").unwrap();
    println!("{:?}: {:.2} s", l.plan_used(), t.elapsed().as_secs_f64());
}
