//! Transfer functions `H(s) = C (sI - A)^-1 B + D`: frequency responses for any system and
//! polynomials for a single input and output (denominator from the eigenvalues, numerator from
//! the transmission zeros of the Rosenbrock system matrix; no Faddeev–LeVerrier).

use nalgebra::{Complex, DMatrix};

use super::StateSpace;
use crate::error::{CoreError, Result};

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

/// Expand `prod (s - r_i)` (complex roots; conjugate pairs give real coefficients), highest
/// power first, real parts kept. For roots in the closed left half-plane (stable poles) every
/// coefficient is a sum of same-sign terms, so the expansion has no cancellation and each
/// coefficient is accurate to a few ulps relative.
pub fn poly_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for &r in roots {
        c.push(Complex::new(0.0, 0.0));
        for k in (1..c.len()).rev() {
            let prev = c[k - 1];
            c[k] -= r * prev;
        }
    }
    c.iter().map(|z| z.re).collect()
}

/// Set to exactly 0 the roots with `|r| <= sqrt(eps) * scale` (`scale`: the largest
/// eigenvalue magnitude of A). Rigid-body modes give a defective (Jordan) eigenvalue 0 of A,
/// which any backward-stable eigensolver returns split to `~sqrt(eps |A|)` (e.g. +-1e-7 rad/s
/// for a free two-inertia drive): `1/((s - e)(s + e))` instead of `1/s^2` is wrong by 100% at
/// `|s| ~ e`. A physical root that small (10^8 times slower than the fastest mode) is
/// indistinguishable from 0 in double precision anyway.
pub fn snap_rigid_body_roots(roots: &mut [Complex<f64>], scale: f64) {
    let tol = f64::EPSILON.sqrt() * scale;
    for r in roots.iter_mut() {
        if r.norm() <= tol {
            *r = Complex::new(0.0, 0.0);
        }
    }
}

fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    if a.nrows() == 0 {
        return vec![];
    }
    let mut ev: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    let scale = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    snap_rigid_body_roots(&mut ev, scale);
    ev
}

/// `det(sI - A)` as coefficients, highest power first (leading 1): the monic polynomial of
/// the eigenvalues of `A` (nalgebra's real Schur form, i.e. Hessenberg reduction plus QR),
/// expanded by [`poly_from_roots`], rigid-body eigenvalues set to exactly 0
/// ([`snap_rigid_body_roots`]). Backward stable in the roots, so it stays accurate for the
/// 30+ states of vehicle and chain models where Faddeev–LeVerrier does not (see
/// [`faddeev_leverrier`]).
pub fn characteristic_polynomial(a: &DMatrix<f64>) -> Vec<f64> {
    poly_from_roots(&eigenvalues(a))
}

/// `det(sI - A)` by Faddeev–LeVerrier (`M_k = A M_{k-1} + c_{k-1} I`,
/// `c_k = -tr(A M_k) / k`). Exact in exact arithmetic but numerically unstable: the traces
/// cancel catastrophically as n grows (for the 30-state chain of `tests/lumped.rs` its
/// H(j w) is wrong by orders of magnitude). Kept only as a reference for small systems;
/// [`characteristic_polynomial`] does not use it.
pub fn faddeev_leverrier(a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut coeffs = vec![1.0];
    let mut mk = DMatrix::<f64>::zeros(n, n);
    let id = DMatrix::<f64>::identity(n, n);
    for k in 1..=n {
        mk = a * &mk + &id * coeffs[k - 1];
        let c = -(a * &mk).trace() / k as f64;
        coeffs.push(c);
    }
    coeffs
}

/// Transmission zeros of the SISO system `(A, b, c, d)`: the finite generalized eigenvalues
/// of the Rosenbrock pencil `[[A, b], [c, d]] - s [[I, 0], [0, 0]]` (faer's QZ), together
/// with the numerator's leading coefficient `k`, so that `H(s) = k prod(s - z_i) / det(sI - A)`.
///
/// The number of finite zeros is `n - r` with `r` the relative degree: `r = 0` if `d != 0`,
/// else the first `r >= 1` with Markov parameter `c A^{r-1} b` non-zero (relative to its
/// rounding scale `|c| |A|^{r-1} |b|` taken entrywise, threshold 1e-8), and `k` is `d` or that Markov parameter. The `n - r`
/// pencil eigenvalues with the largest `|beta| / |(alpha, beta)|` are the finite ones. Returns
/// `None` when `H` is identically zero (all Markov parameters vanish).
pub fn siso_zeros(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: f64) -> Result<Option<(f64, Vec<Complex<f64>>)>> {
    let n = a.nrows();
    let (gain, r) = if d != 0.0 {
        (d, 0)
    } else {
        // Rounding scale of c A^{r-1} b: the same product with entrywise absolute values
        // (the sum of |path products|), so a structural zero (exact 0 plus rounding) is told
        // from a true Markov parameter whatever the spread of A's entries.
        let aa = a.abs();
        let mut v = b.clone();
        let mut va = b.abs();
        let (ca, mut found) = (c.abs(), None);
        for r in 1..=n {
            let mk = (c * &v)[(0, 0)];
            let bound = (&ca * &va)[(0, 0)];
            if bound > 0.0 && mk.abs() > 1e-8 * bound {
                found = Some((mk, r));
                break;
            }
            v = a * v;
            va = &aa * va;
        }
        match found {
            Some(x) => x,
            None => return Ok(None),
        }
    };
    let n_zeros = n - r;
    if n_zeros == 0 {
        return Ok(Some((gain, vec![])));
    }
    let p = faer::Mat::<f64>::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => b[(i, 0)],
        (false, true) => c[(0, j)],
        (false, false) => d,
    });
    let e = faer::Mat::<f64>::from_fn(n + 1, n + 1, |i, j| if i == j && i < n { 1.0 } else { 0.0 });
    let g =
        p.generalized_eigen(&e).map_err(|err| CoreError::Solver { step: 0, time: 0.0, message: format!("zeros: generalized eigenproblem failed: {err:?}") })?;
    let (sa, sb) = (g.S_a().column_vector(), g.S_b().column_vector());
    let mut ev: Vec<(f64, Complex<f64>)> = (0..n + 1)
        .map(|k| {
            let al = Complex::new(sa[k].re, sa[k].im);
            let be = Complex::new(sb[k].re, sb[k].im);
            let w = be.norm() / al.norm().hypot(be.norm()).max(f64::MIN_POSITIVE);
            (w, if be.norm() > 0.0 { al / be } else { Complex::new(f64::INFINITY, 0.0) })
        })
        .collect();
    ev.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut zeros: Vec<Complex<f64>> = ev[..n_zeros].iter().map(|x| x.1).collect();
    // Pair conjugates exactly (QZ returns them to rounding) so the expansion is real.
    for z in zeros.iter_mut() {
        if z.im.abs() <= 1e-14 * z.norm() {
            z.im = 0.0;
        }
    }
    Ok(Some((gain, zeros)))
}

/// Accuracy demanded of a returned polynomial pair: relative error of `num/den` against the
/// direct solve of `(jw I - A) x = b` at every check frequency.
pub const POLYNOMIAL_CHECK_TOLERANCE: f64 = 1e-6;

/// Numerator and denominator (highest power first, both of length n+1) of the SISO transfer
/// function from input `i` to output `o`: denominator `det(sI - A)` from the eigenvalues
/// ([`characteristic_polynomial`]), numerator `k prod(s - z_i)` from the transmission zeros
/// ([`siso_zeros`]), zero-padded to length n+1. Uncontrollable/unobservable modes appear as
/// zeros cancelling poles, so `num/den` equals `H` even then.
///
/// Every result is verified before it is returned: `num/den` must match `H(j w)` from the
/// direct solve to [`POLYNOMIAL_CHECK_TOLERANCE`] at 60 log-spaced frequencies from
/// `min|lambda| / 10` to `10 max|lambda|`. Otherwise a `ConfigError` names the pair and the
/// error found: the polynomial form is then numerically meaningless (its coefficients span
/// too many decades, e.g. far outputs of a long chain, whose numerator's leading coefficient
/// comes from a weak damper path); use [`frequency_response`] instead. Measured
/// (`tests/lumped.rs`): the 14-state car matches to 1.4e-10 for every pair tried; on a
/// 30-state chain the driving point and the next two masses match to 1.7e-8, farther ones are
/// refused (the check finds 1.1e-6 .. 3e-5). A Faddeev–LeVerrier numerator is off by 2e-2 even
/// at the driving point.
pub fn siso_polynomials(ss: &StateSpace, o: usize, i: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = ss.n_states();
    if o >= ss.c.nrows() || i >= ss.b.ncols() {
        return Err(CoreError::config(
            "transfer_function",
            format!("output {o}, input {i}"),
            format!("needs output < {} and input < {}", ss.c.nrows(), ss.b.ncols()),
        ));
    }
    let ev = eigenvalues(&ss.a);
    let den = poly_from_roots(&ev);
    let b = ss.b.columns(i, 1).into_owned();
    let c = ss.c.rows(o, 1).into_owned();
    let mut num = vec![0.0; n + 1];
    let Some((k, mut zeros)) = siso_zeros(&ss.a, &b, &c, ss.d[(o, i)])? else { return Ok((num, den)) };
    // A zero cancelling a rigid-body pole (velocity output of a free body) must cancel it exactly.
    snap_rigid_body_roots(&mut zeros, ev.iter().map(|l| l.norm()).fold(0.0, f64::max));
    let p = poly_from_roots(&zeros);
    let off = n + 1 - p.len();
    for (j, v) in p.iter().enumerate() {
        num[off + j] = k * v;
    }
    // A-posteriori check against the direct solve.
    let mags: Vec<f64> = ev.iter().map(|l| l.norm()).filter(|&r| r > 0.0).collect();
    if !mags.is_empty() {
        let (lo, hi) = (mags.iter().cloned().fold(f64::INFINITY, f64::min) / 10.0, mags.iter().cloned().fold(0.0, f64::max) * 10.0);
        let tau = 2.0 * std::f64::consts::PI;
        let freqs: Vec<f64> = (0..60).map(|j| lo * (hi / lo).powf(j as f64 / 59.0) / tau).collect();
        let sub = ss.select(&[i], &[o])?;
        let h = frequency_response(&sub, &freqs);
        for (f, hf) in freqs.iter().zip(&h) {
            let s = Complex::new(0.0, tau * f);
            let hp = polyval(&num, s) / polyval(&den, s);
            let (hd, scale) = (hf[(0, 0)], hf[(0, 0)].norm());
            let e = (hp - hd).norm() / scale.max(f64::MIN_POSITIVE);
            if scale > 0.0 && !(e <= POLYNOMIAL_CHECK_TOLERANCE) {
                return Err(CoreError::config(
                    "transfer_function",
                    format!("output {o} ({}), input {i} ({})", ss.output_names.get(o).map(String::as_str).unwrap_or("?"), ss.input_names.get(i).map(String::as_str).unwrap_or("?")),
                    format!("polynomial form is numerically unreliable for this {n}-state system (relative error {e:.1e} at {f:.3e} Hz > {POLYNOMIAL_CHECK_TOLERANCE:e}); use the frequency response instead"),
                ));
            }
        }
    }
    Ok((num, den))
}
