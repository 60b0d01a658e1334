//! The half-space's radial surface displacement under a vertical point load (Lamb's problem,
//! horizontal component) against independent references:
//! - a second formulation: the Cagniard-de Hoop integral over the transverse slowness `q`,
//!   computed numerically here (derived independently of the closed form: the surface
//!   displacement as a double Fourier integral in slowness, the slowness along the range
//!   deformed around its branch cut; for `tau_P < tau` the radial step response is
//!   `(2/pi^2) int w A nu_b M / |R|^2 dq` over `sqrt(w^2 - 1) < |q| < sqrt(w^2 - a^2)`, with
//!   `w = tau`, `W = w^2 - q^2`, `A = sqrt(W - a^2)`, `nu_b = sqrt(1 - W)`, `M = 1 - 2W`,
//!   `|R|^2 = M^4 + 16 W^2 A^2 nu_b^2`; after the Rayleigh arrival the pole's residue adds
//!   `c_R tau / sqrt(tau^2 - x_3)`);
//! - the same integral for the vertical component against Pekeris' closed form (which checks
//!   the derivation's normalisation and sign);
//! - Boussinesq's static limit, `-(1 - 2 nu)/(4 pi)` (outward positive), for nu = 0.1, 1/4,
//!   1/3, 0.45;
//! - the ramp response against a quadrature of the step response; the arrivals; Carlson's
//!   elliptic integrals against a direct quadrature.

use std::f64::consts::PI;

use nalgebra::Complex;
use vbikit_core::track::greens::{GreensFunction, SurfacePoint};
use vbikit_core::track::half_space::{pekeris_step, HalfSpace, LambRoots};
use vbikit_core::track::half_space_radial::{elliptic_k, elliptic_pi, RadialLamb};

/// Composite Gauss-Legendre (20 points per panel) of `f` on `[a, b]` in `n` panels.
fn gl(a: f64, b: f64, n: usize, f: &dyn Fn(f64) -> f64) -> f64 {
    // 20-point nodes from Golub-Welsch would be overkill here: use Newton on P_20.
    let m = 20;
    let mut nodes = Vec::with_capacity(m);
    for i in 0..m {
        let mut x = (PI * (i as f64 + 0.75) / (m as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=m {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = m as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    let h = (b - a) / n as f64;
    let mut s = 0.0;
    for i in 0..n {
        let c = a + (i as f64 + 0.5) * h;
        for &(x, w) in &nodes {
            s += w * 0.5 * h * f(c + 0.5 * h * x);
        }
    }
    s
}

/// The q-integral between `lo` and `hi` in `q = lo + (hi - lo)(1 - cos theta)/2` (removes the
/// square-root ends).
fn q_integral(lo: f64, hi: f64, f: &dyn Fn(f64) -> f64) -> f64 {
    let h = hi - lo;
    gl(0.0, PI, 40, &|th: f64| f(lo + 0.5 * h * (1.0 - th.cos())) * 0.5 * h * th.sin())
}

/// Radial step response (outward positive, downward load) from the Cagniard-de Hoop integral,
/// `tau_P < tau < tau_R` (no pole on the path).
fn cagniard_radial(tau: f64, nu: f64) -> f64 {
    let a2 = (1.0 - 2.0 * nu) / (2.0 - 2.0 * nu);
    let w = tau;
    let (qlo, qhi) = ((w * w - 1.0).max(0.0).sqrt(), (w * w - a2).sqrt());
    let v = q_integral(qlo, qhi, &|q| {
        let big_w = w * w - q * q;
        let a = (big_w - a2).max(0.0).sqrt();
        let nb = (1.0 - big_w).max(0.0).sqrt();
        let m = 1.0 - 2.0 * big_w;
        w * a * nb * m / (m.powi(4) + 16.0 * big_w * big_w * a * a * nb * nb)
    });
    2.0 / (PI * PI) * v
}

/// Vertical step response (downward per downward load) from the same integral.
fn cagniard_vertical(tau: f64, nu: f64) -> f64 {
    let a2 = (1.0 - 2.0 * nu) / (2.0 - 2.0 * nu);
    let w = tau;
    let (qlo, qhi) = ((w * w - 1.0).max(0.0).sqrt(), (w * w - a2).sqrt());
    let outer = q_integral(qlo, qhi, &|q| {
        let big_w = w * w - q * q;
        let a = (big_w - a2).max(0.0).sqrt();
        let nb = (1.0 - big_w).max(0.0).sqrt();
        let d = (1.0 - 2.0 * big_w).powi(2);
        a * d / (d * d + 16.0 * big_w * big_w * a * a * nb * nb)
    });
    let inner = if qlo > 0.0 {
        q_integral(0.0, qlo, &|q| {
            let big_w = w * w - q * q;
            let a = (big_w - a2).max(0.0).sqrt();
            let b = (big_w - 1.0).max(0.0).sqrt();
            a / ((1.0 - 2.0 * big_w).powi(2) - 4.0 * big_w * a * b)
        })
    } else {
        0.0
    };
    -(outer + inner) / PI / PI
}

const NUS: [f64; 4] = [0.1, 0.25, 1.0 / 3.0, 0.45];

#[test]
fn carlson_elliptic_integrals_match_a_direct_quadrature() {
    // K(1/2) = 1.854074677301372 (Abramowitz & Stegun table 17.1).
    assert!((elliptic_k(0.5) - 1.854_074_677_301_372).abs() < 1e-14);
    for &m in &[0.0, 0.3, 0.9, 0.999] {
        for n in [Complex::new(0.7, 0.0), Complex::new(-0.6, 0.0), Complex::new(0.4, 0.9), Complex::new(-0.3, -0.5)] {
            let direct_re = gl(0.0, PI / 2.0, 200, &|t| {
                let s = t.sin().powi(2);
                let d = Complex::new(1.0, 0.0) + n * s;
                (1.0 / (d * (1.0 - m * s).sqrt())).re
            });
            let direct_im = gl(0.0, PI / 2.0, 200, &|t| {
                let s = t.sin().powi(2);
                let d = Complex::new(1.0, 0.0) + n * s;
                (1.0 / (d * (1.0 - m * s).sqrt())).im
            });
            let p = elliptic_pi(n, m);
            assert!((p.re - direct_re).abs() < 1e-12 * direct_re.abs().max(1.0), "Pi({n}, {m}) = {p} vs {direct_re}");
            assert!((p.im - direct_im).abs() < 1e-12, "Pi({n}, {m}) = {p} vs {direct_im} i");
        }
    }
}

#[test]
fn cagniard_integral_reproduces_pekeris_vertical() {
    // Checks the derivation of the second formulation (normalisation, sign).
    for &tau in &[0.6, 0.7, 0.9, 0.99, 1.01, 1.05, 1.08] {
        let (c, p) = (cagniard_vertical(tau, 0.25), pekeris_step(tau));
        assert!((c - p).abs() < 1e-9 * p.abs().max(1e-2), "tau = {tau}: {c} vs Pekeris {p}");
    }
}

#[test]
fn closed_form_matches_cagniard_integral_before_the_rayleigh_arrival() {
    for &nu in &NUS {
        let lamb = RadialLamb::new(nu);
        let (tp, tr) = (lamb.tau_p, lamb.tau_r);
        let mut worst: f64 = 0.0;
        for i in 1..60 {
            let tau = tp + (tr - tp) * i as f64 / 60.0;
            let (a, b) = (lamb.step(tau), cagniard_radial(tau, nu));
            worst = worst.max((a - b).abs());
        }
        // Relative to the static value (the response's scale).
        let scale = (1.0 - 2.0 * nu) / (4.0 * PI);
        eprintln!("nu = {nu}: closed form vs Cagniard-de Hoop, largest difference {worst:.2e} (static {scale:.4e})");
        assert!(worst < 1e-12 * scale.max(0.01), "nu = {nu}: closed form vs Cagniard-de Hoop {worst:.2e}");
    }
}

#[test]
fn after_the_rayleigh_arrival_the_elliptic_term_continues_and_the_sum_is_boussinesq() {
    for &nu in &NUS {
        let lamb = RadialLamb::new(nu);
        let boussinesq = -(1.0 - 2.0 * nu) / (4.0 * PI);
        // The closed form's limit, E(inf) + c_R, is Boussinesq's.
        assert!((lamb.static_value() - boussinesq).abs() < 1e-12, "nu = {nu}: {} vs {boussinesq}", lamb.static_value());
        // The elliptic term after t_R is the Cagniard-de Hoop outer integral (no pole there).
        for &tau in &[1.2, 2.0, 5.0] {
            let outer = cagniard_radial(tau, nu);
            assert!((-lamb.elliptic(tau) - outer).abs() < 1e-9 * boussinesq.abs().max(0.01), "nu = {nu}, tau = {tau}");
        }
        // Late times: the step response tends to the static value as tau^-2.
        let late = lamb.step(1e4);
        assert!((late - boussinesq).abs() < 1e-6 * boussinesq.abs(), "nu = {nu}: {late} vs {boussinesq}");
        // Zero before the P arrival, finite up to the Rayleigh arrival.
        assert_eq!(lamb.step(0.99 * lamb.tau_p), 0.0);
        assert!(lamb.step(lamb.tau_r - 1e-9).is_finite());
    }
    // nu = 1/4: the elliptic term alone vanishes at late times (the pole term is static).
    let l4 = RadialLamb::new(0.25);
    assert!(l4.elliptic_limit().abs() < 1e-12);
    // nu = 1/3: it carries 19 % of the static value (a form without it misses Boussinesq).
    let l3 = RadialLamb::new(1.0 / 3.0);
    assert!((l3.elliptic_limit() / l3.static_value()).abs() > 0.15);
}

#[test]
fn ramp_is_the_integral_of_the_step() {
    for &nu in &NUS {
        let lamb = RadialLamb::new(nu);
        let (tp, tr, x3) = (lamb.tau_p, lamb.tau_r, lamb.rayleigh_x3());
        let scale = (1.0 - 2.0 * nu) / (4.0 * PI);
        for &(a, b) in &[(tp, 0.9), (0.9, 1.0), (1.0, 0.5 * (1.0 + tr)), (0.5 * (1.0 + tr), tr)] {
            // Panels halving toward both ends (the step response varies on a scale 1e-4 just
            // after tau_P for nu = 0.1, and has (1 - m) ln(1 - m) terms at tau = 1).
            let mut q = 0.0;
            let mut w = 0.5 * (b - a);
            while w > 1e-13 {
                q += gl(a + 0.5 * w, a + w, 2, &|t| lamb.step(t)) + gl(b - w, b - 0.5 * w, 2, &|t| lamb.step(t));
                w *= 0.5;
            }
            q += gl(a, a + w, 1, &|t| lamb.step(t)) + gl(b - w, b, 1, &|t| lamb.step(t));
            let d = lamb.ramp(b) - lamb.ramp(a);
            assert!((q - d).abs() < 1e-10 * scale, "nu = {nu} [{a}, {b}]: {q} vs {d}");
        }
        // After t_R: the singular pole term integrated exactly, the rest by quadrature.
        for &(a, b) in &[(tr, tr + 0.1), (1.5, 4.0), (4.0, 40.0)] {
            let smooth = gl(a, b, 64, &|t| -lamb.elliptic(t));
            let pole = -lamb.pole_coefficient() * ((b * b - x3).sqrt() - (a * a - x3).max(0.0).sqrt());
            let d = lamb.ramp(b) - lamb.ramp(a);
            assert!((smooth + pole - d).abs() < 1e-10 * scale * (b - a).max(1.0), "nu = {nu} [{a}, {b}]: {} vs {d}", smooth + pole);
        }
    }
}

#[test]
fn smoothed_radial_samples_settle_to_boussinesq_and_are_causal() {
    let (g, rho, sigma) = (4.5e7, 2000.0, 2e-3);
    for &nu in &[0.25, 1.0 / 3.0] {
        let hs = HalfSpace::new(g, nu, rho, sigma);
        let r = 8.0;
        let (tp, _, tr) = hs.arrivals(r);
        let st = hs.radial_static_at(r);
        assert!((st + (1.0 - 2.0 * nu) / (4.0 * PI * g * r)).abs() < 1e-12 * st.abs());
        // Zero ahead of the Gaussian's reach before the P arrival.
        assert_eq!(hs.smoothed_radial(r, tp - 8.5 * sigma), (0.0, 0.0));
        // Long after the Rayleigh arrival the smoothed step is the unsmoothed one (smooth
        // there: the Gaussian's effect is sigma^2 U''/2, below 1e-7 of it at 40 t_R here).
        let t = 40.0 * tr;
        let (s, q) = hs.smoothed_radial(r, t);
        let u = hs.radial_step_unsmoothed(r, t);
        assert!((s - u).abs() < 1e-7 * u.abs(), "nu = {nu}: {s} vs {u}");
        assert!((u - st).abs() < 1e-3 * st.abs(), "nu = {nu}: the step response approaches Boussinesq");
        assert!((q - hs.radial_ramp_unsmoothed(r, t)).abs() < 1e-7 * (st * t).abs());
        // The samples through the provider interface: causal, finite, outward x component
        // sign of a receiver ahead of the load (toward the load in the static limit).
        let mut step = vec![0.0; 400];
        let mut ramp = vec![0.0; 400];
        hs.sample_radial(SurfacePoint { x: 0.0, y: 0.0 }, SurfacePoint { x: 0.0, y: r }, 1e-3, &mut step, &mut ramp);
        assert_eq!(step[0], 0.0);
        assert!(step.iter().chain(&ramp).all(|v| v.is_finite()));
        assert!(step[399] < 0.0);
        assert!(hs.horizontal());
    }
    // Smoothing is the only approximation: halving sigma moves the smoothed step at a point
    // between the arrivals (bounded there) by O(sigma^2).
    let lamb = LambRoots::new(0.25);
    let hs2 = HalfSpace::new(g, 0.25, rho, 2e-3);
    let hs1 = HalfSpace::new(g, 0.25, rho, 1e-3);
    let r = 24.0;
    let (tp, ts, _) = hs2.arrivals(r);
    let t = 0.5 * (tp + ts);
    let (u, u2, u1) = (hs2.radial_step_unsmoothed(r, t), hs2.smoothed_radial(r, t).0, hs1.smoothed_radial(r, t).0);
    assert!(((u2 - u) / (u1 - u)).abs() > 3.0, "second order in sigma: {u} {u2} {u1}");
    assert!(lamb.tau_r > 1.0);
}

#[test]
fn the_smoothing_quadrature_agrees_with_a_finer_one() {
    use vbikit_core::track::half_space_radial::{smooth_radial, smooth_radial_panels};
    // The provider's quadrature (panels of 2 sigma near the arrivals, Gauss-Hermite after
    // t_R + 16 sigma) against panels of sigma / 2 everywhere.
    let (g, sigma) = (4.5e7, 5e-3);
    for &nu in &[0.25, 1.0 / 3.0] {
        let hs = HalfSpace::new(g, nu, 2000.0, sigma);
        for &r in &[8.0, 24.0] {
            let arr = hs.arrivals(r);
            let ramp = |s: f64| hs.radial_ramp_unsmoothed(r, s);
            let scale = hs.radial_static_at(r).abs();
            let mut worst: f64 = 0.0;
            for k in 0..400 {
                let t = arr.0 - 8.0 * sigma + k as f64 * 1e-3;
                let (a, b) = (smooth_radial(&ramp, arr, sigma, t), smooth_radial_panels(&ramp, arr, sigma, t, 0.5 * sigma));
                worst = worst.max((a.0 - b.0).abs() / scale).max((a.1 - b.1).abs() / (scale * sigma));
            }
            eprintln!("nu = {nu}, r = {r}: provider quadrature vs sigma/2 panels {worst:.2e} (of the static value)");
            // The ramp's (tau - 1)^2 ln|tau - 1| at the S arrival (a panel end) limits panel
            // quadratures to ~1e-9 (panels of sigma: 9e-10 at r = 8 m); the convolution
            // scheme's own error is orders of magnitude above.
            assert!(worst < 1e-8, "nu = {nu}, r = {r}: {worst}");
        }
    }
}
