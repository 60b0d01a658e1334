//! Transfer functions `H(s) = C (sI - A)^-1 B + D`: frequency responses for any system and
//! polynomials for a single input and output.

use nalgebra::{Complex, DMatrix};

use super::StateSpace;

/// `H(j 2 pi f)` at each frequency `f` [Hz], one p x m complex matrix per frequency, by a
/// complex LU solve of `(jw I - A) X = B` (no inverse, no eigen-decomposition, so it is
/// accurate for defective or lightly damped A).
pub fn frequency_response(ss: &StateSpace, freqs_hz: &[f64]) -> Vec<DMatrix<Complex<f64>>> {
    let n = ss.n_states();
    let ac = ss.a.map(|v| Complex::new(v, 0.0));
    let bc = ss.b.map(|v| Complex::new(v, 0.0));
    let cc = ss.c.map(|v| Complex::new(v, 0.0));
    let dc = ss.d.map(|v| Complex::new(v, 0.0));
    freqs_hz
        .iter()
        .map(|&f| {
            let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            let m = DMatrix::from_diagonal_element(n, n, s) - &ac;
            let x = m.lu().solve(&bc).unwrap_or_else(|| DMatrix::from_element(n, bc.ncols(), Complex::new(f64::NAN, f64::NAN)));
            &cc * x + &dc
        })
        .collect()
}

/// Evaluate a polynomial (coefficients highest power first) at complex `s` (Horner).
pub fn polyval(coeffs: &[f64], s: Complex<f64>) -> Complex<f64> {
    coeffs.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// `det(sI - A)` as coefficients, highest power first (leading 1), by Faddeev–LeVerrier.
/// Exact in exact arithmetic; fine for the small systems (n <= ~20) of lumped models.
pub fn characteristic_polynomial(a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut coeffs = vec![1.0];
    let mut mk = DMatrix::<f64>::zeros(n, n);
    let id = DMatrix::<f64>::identity(n, n);
    for k in 1..=n {
        // M_k = A M_{k-1} + c_{k-1} I, c_k = -tr(A M_k)/k.
        mk = a * &mk + &id * coeffs[k - 1];
        let c = -(a * &mk).trace() / k as f64;
        coeffs.push(c);
    }
    coeffs
}

/// Numerator and denominator (highest power first, both of length n+1) of the SISO transfer
/// function from input `i` to output `o`. By the matrix determinant lemma
/// `det(sI - A + b c) = det(sI - A) (1 + c (sI - A)^-1 b)`, so
/// `num = det(sI - A + b c) - det(sI - A) + d det(sI - A)`.
pub fn siso_polynomials(ss: &StateSpace, o: usize, i: usize) -> (Vec<f64>, Vec<f64>) {
    let b = ss.b.column(i);
    let c = ss.c.row(o);
    let den = characteristic_polynomial(&ss.a);
    let shifted = characteristic_polynomial(&(&ss.a - b * c));
    let d = ss.d[(o, i)];
    let num = shifted.iter().zip(&den).map(|(s, p)| s - p + d * p).collect();
    (num, den)
}
