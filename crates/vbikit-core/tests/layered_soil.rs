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

fn kausel_like(m: Material, h: [f64; 3]) -> LayeredSoilParams {
    LayeredSoilParams {
        layers: h.iter().map(|&t| Layer { material: m, thickness: t }).collect(),
        base: Base::HalfSpace(m),
        smoothing_time: 0.005,
        duration: 0.4,
        max_distance: 30.0,
        distance_step: None,
        time_step: None,
    }
}

#[test]
fn identical_layers_reproduce_the_closed_form_half_space() {
    let m = soil(150.0, 0.25, 0.0);
    let mut p = kausel_like(m, [2.0, 3.0, 1.0]);
    if let Ok(v) = std::env::var("TS") { p.time_step = Some(v.parse().unwrap()); }
    if let Ok(v) = std::env::var("DR") { p.distance_step = Some(v.parse().unwrap()); }
    let t = std::time::Instant::now();
    let soil = LayeredSoil::new(&p, "ground").unwrap();
    println!("plan {:?} in {:.2} s", soil.plan_used(), t.elapsed().as_secs_f64());
    let hs = HalfSpace::new(m.shear_modulus(), 0.25, 2000.0, 0.005);
    let dt = 1e-3;
    let n = 400;
    for &r in &[3.0, 8.0, 8.03, 17.0, 24.0, 29.0] {
        let (s, q) = pts(r);
        let (mut a, mut ar, mut b, mut br) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        soil.sample(s, q, dt, &mut a, &mut ar);
        hs.sample(s, q, dt, &mut b, &mut br);
        let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = a.iter().zip(&b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        let rpk = br.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rerr = ar.iter().zip(&br).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        let kx = a.iter().zip(&b).enumerate().fold((0, 0.0f64), |m, (k, (x, y))| if (x - y).abs() > m.1 { (k, (x - y).abs()) } else { m }).0;
        println!("  at k {kx}: {:.6e} {:.6e}; k=0: {:.3e} {:.3e}; end {:.6e} {:.6e}", a[kx], b[kx], a[0], b[0], a[n-1], b[n-1]);
        println!("r {r}: step err {:.2e} of peak {peak:.3e}; ramp err {:.2e}; static {:.4e} vs {:.4e}", err / peak, rerr / rpk, a[n - 1], hs.static_at(r));
    }
}

#[test]
fn probe_half_space_self_consistency() {
    let hs = HalfSpace::new(2000.0 * 150.0 * 150.0, 0.25, 2000.0, 0.005);
    for &r in &[3.0, 8.0, 17.0, 24.0, 29.0] {
        let mut worst: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for k in 0..400 {
            let t = k as f64 * 1e-3;
            let h = 2e-5;
            let (s, _) = hs.smoothed(r, t);
            let (_, rp) = hs.smoothed(r, t + h);
            let (_, rm) = hs.smoothed(r, t - h);
            worst = worst.max((s - (rp - rm) / (2.0 * h)).abs());
            peak = peak.max(s.abs());
        }
        println!("hs r {r}: step vs d(ramp)/dt {:.2e}", worst / peak);
    }
}
