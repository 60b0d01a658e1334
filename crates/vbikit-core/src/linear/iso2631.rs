//! ISO 2631-1:1997 frequency weighting Wk (vertical whole-body vibration, seated) and the
//! comfort reactions of its Annex C.
//!
//! Wk is the product of four analogue sections (ISO 2631-1 Annex A, Table A.2 parameters):
//! band limiting high-pass `s^2 / (s^2 + w1/Q1 s + w1^2)` and low-pass
//! `w2^2 / (s^2 + w2/Q1 s + w2^2)` (f1 = 0.4 Hz, f2 = 100 Hz, Q1 = 1/sqrt 2), the
//! acceleration–velocity transition `w4^2 (1 + s/w3) / (s^2 + w4/Q4 s + w4^2)`
//! (f3 = f4 = 12.5 Hz, Q4 = 0.63) and the upward step
//! `(s^2 + w5/Q5 s + w5^2) / (s^2 + w6/Q6 s + w6^2)` (f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz,
//! Q6 = 0.91). Its magnitude is ~0.48 at 1 Hz and peaks at ~1.05 near 6 Hz.

use nalgebra::{Complex, DMatrix};

use super::StateSpace;

const TAU: f64 = 2.0 * std::f64::consts::PI;

/// One biquad `(b2 s^2 + b1 s + b0) / (s^2 + a1 s + a0)`.
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

fn wk_sections() -> [Biquad; 4] {
    let q1 = std::f64::consts::FRAC_1_SQRT_2;
    let (w1, w2, w3, w4, w5, w6) = (0.4 * TAU, 100.0 * TAU, 12.5 * TAU, 12.5 * TAU, 2.37 * TAU, 3.35 * TAU);
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    [
        Biquad { b: [1.0, 0.0, 0.0], a: [w1 / q1, w1 * w1] },
        Biquad { b: [0.0, 0.0, w2 * w2], a: [w2 / q1, w2 * w2] },
        Biquad { b: [0.0, w4 * w4 / w3, w4 * w4], a: [w4 / q4, w4 * w4] },
        Biquad { b: [1.0, w5 / q5, w5 * w5], a: [w6 / q6, w6 * w6] },
    ]
}

/// `Wk(j 2 pi f)` (complex, dimensionless).
pub fn wk(f_hz: f64) -> Complex<f64> {
    let s = Complex::new(0.0, TAU * f_hz);
    wk_sections().iter().fold(Complex::new(1.0, 0.0), |acc, q| acc * (s * s * q.b[0] + s * q.b[1] + q.b[2]) / (s * s + s * q.a[0] + q.a[1]))
}

/// Wk as an 8-state SISO state space (the four sections in series, each in controllable
/// canonical form), for filtering a time history exactly with [`super::Discrete`].
pub fn wk_state_space() -> StateSpace {
    let secs = wk_sections();
    let n = 2 * secs.len();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 1);
    // Running output map of the chain so far: y = cy x + dy u.
    let mut cy = DMatrix::zeros(1, n);
    let mut dy = 1.0;
    for (k, q) in secs.iter().enumerate() {
        let i = 2 * k;
        // x' = [[0,1],[-a0,-a1]] x + [0;1] v, with v = cy x + dy u the previous output.
        a[(i, i + 1)] = 1.0;
        a[(i + 1, i)] = -q.a[1];
        a[(i + 1, i + 1)] = -q.a[0];
        for j in 0..n {
            a[(i + 1, j)] += cy[(0, j)];
        }
        b[(i + 1, 0)] += dy;
        // This section's output: (b0 - a0 b2) x1 + (b1 - a1 b2) x2 + b2 v.
        let (b2, b1, b0) = (q.b[0], q.b[1], q.b[2]);
        let mut c_new = &cy * b2;
        c_new[(0, i)] += b0 - q.a[1] * b2;
        c_new[(0, i + 1)] += b1 - q.a[0] * b2;
        cy = c_new;
        dy *= b2;
    }
    StateSpace { a, b, c: cy, d: DMatrix::from_element(1, 1, dy), input_names: vec!["a".into()], output_names: vec!["a_wk".into()] }
}

/// ISO 2631-1 Annex C comfort reaction to a weighted r.m.s. acceleration `a_w` [m/s^2]. The
/// standard's ranges overlap; each label is used up to the upper end of its range.
pub fn comfort_label(a_w: f64) -> &'static str {
    match a_w {
        x if x < 0.315 => "not uncomfortable",
        x if x < 0.63 => "a little uncomfortable",
        x if x < 1.0 => "fairly uncomfortable",
        x if x < 1.6 => "uncomfortable",
        x if x < 2.5 => "very uncomfortable",
        _ => "extremely uncomfortable",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 2631-1 Table 3 Wk factors (x1000): 1 Hz 482, 4 Hz 967, 6.3 Hz 1054, 16 Hz 768
    /// (tabulated values are the filter rounded to the band centre, hence 1%).
    #[test]
    fn wk_matches_iso_table() {
        for (f, w) in [(1.0, 0.482), (4.0, 0.967), (6.3, 1.054), (16.0, 0.768), (2.0, 0.531)] {
            let g = wk(f).norm();
            assert!((g - w).abs() / w < 0.01, "Wk({f}) = {g}, table {w}");
        }
        let ss = wk_state_space();
        for f in [0.3, 1.0, 5.0, 40.0] {
            let h = crate::linear::frequency_response(&ss, &[f])[0][(0, 0)];
            assert!((h - wk(f)).norm() < 1e-10 * wk(f).norm(), "state space Wk at {f}");
        }
    }
}
