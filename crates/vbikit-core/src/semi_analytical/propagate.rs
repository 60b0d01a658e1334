//! Exact propagation of `p' + A p = P(t)` over one interval of length h with A constant and
//! P linear in time (first-order hold between `P0` and `P1`), by the complex eigen
//! decomposition `A = U diag(alpha) U^-1` (faer): in modal coordinates `v = U^-1 p` each
//! equation `v_j' + alpha_j v_j = R_j(t)` (eq 36) integrates in closed form (eqs 38, 44),
//!
//! ```text
//! v_j(h) = e^{-alpha_j h} v_j(0) + phi1_j R_j(0) + phi2_j (R_j(h) - R_j(0))
//! phi1 = (1 - e^{-x}) / alpha,   phi2 = h (x - 1 + e^{-x}) / x^2,   x = alpha h
//! ```
//!
//! (series for small |x|, where the closed forms cancel). `U^-1` is never formed: U is
//! factored (LU) once per decomposition and each step solves for its three vectors. The
//! decomposition is refused (and the caller falls back to [`propagate_expm`]) when the
//! eigenvector matrix is too ill-conditioned (near-defective eigenvalues): its condition
//! number is estimated from below by `||U||_1 ||U^-1 e||_1 / ||e||_1` with `e` a vector of
//! ones, and must stay below 1e10.
//!
//! [`propagate_expm`] is the same step by the exponential of the augmented matrix (Van Loan),
//! independent of the eigen solver: the fallback and the tests' reference.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::{Mat, Par};
use nalgebra::{Complex, DMatrix, DVector};

use super::harmonic::HarmonicLoad;
use crate::linear::discrete::expm;

type C64 = Complex<f64>;

/// Largest accepted `||U||_1 ||U^-1||_1`.
pub const MAX_EIGVEC_CONDITION: f64 = 1e10;

/// `A = U diag(alpha) U^-1`.
#[derive(Debug, Clone)]
pub struct Decomposition {
    pub alpha: Vec<C64>,
    u: DMatrix<C64>,
    lu: nalgebra::LU<C64, nalgebra::Dyn, nalgebra::Dyn>,
}

/// The step factors of a decomposition for one h.
#[derive(Debug, Clone)]
pub struct StepFactors {
    pub h: f64,
    e: Vec<C64>,
    phi1: Vec<C64>,
    phi2: Vec<C64>,
}

fn norm1(m: &DMatrix<C64>) -> f64 {
    m.column_iter().map(|c| c.iter().map(|v| v.norm()).sum::<f64>()).fold(0.0, f64::max)
}

impl Decomposition {
    /// Decompose `a`; `None` when the eigen solver fails or `U` is too ill-conditioned.
    pub fn new(a: &DMatrix<f64>) -> Option<Self> {
        let n = a.nrows();
        let fa = Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
        // Sequential (the matrices are small and runs parallelise one level up), right
        // eigenvectors only, in the real form: a complex pair j, j+1 (imaginary part of
        // eigenvalue j positive) is stored as columns (re, im).
        let (mut u_re, mut s_re, mut s_im) = (Mat::<f64>::zeros(n, n), Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
        let params = Default::default();
        let mut buf = MemBuffer::try_new(evd_scratch::<f64>(n, ComputeEigenvectors::No, ComputeEigenvectors::Yes, Par::Seq, params)).ok()?;
        evd_real(fa.as_ref(), s_re.as_mut(), s_im.as_mut(), None, Some(u_re.as_mut()), Par::Seq, MemStack::new(&mut buf), params).ok()?;
        let mut alpha = Vec::with_capacity(n);
        let mut u = DMatrix::<C64>::zeros(n, n);
        let mut j = 0;
        while j < n {
            if s_im[j] == 0.0 || j + 1 == n {
                alpha.push(C64::new(s_re[j], 0.0));
                for i in 0..n {
                    u[(i, j)] = C64::new(u_re[(i, j)], 0.0);
                }
                j += 1;
            } else {
                alpha.push(C64::new(s_re[j], s_im[j]));
                alpha.push(C64::new(s_re[j], -s_im[j]));
                for i in 0..n {
                    u[(i, j)] = C64::new(u_re[(i, j)], u_re[(i, j + 1)]);
                    u[(i, j + 1)] = C64::new(u_re[(i, j)], -u_re[(i, j + 1)]);
                }
                j += 2;
            }
        }
        let lu = u.clone().lu();
        let ones = DMatrix::<C64>::from_element(n, 1, C64::new(1.0, 0.0));
        let y = lu.solve(&ones)?;
        let cond = norm1(&u) * norm1(&y) / n as f64;
        if !(cond.is_finite() && cond <= MAX_EIGVEC_CONDITION) || alpha.iter().any(|x| !(x.re.is_finite() && x.im.is_finite())) {
            return None;
        }
        Some(Decomposition { alpha, u, lu })
    }

    pub fn factors(&self, h: f64) -> StepFactors {
        let mut e = Vec::with_capacity(self.alpha.len());
        let mut phi1 = Vec::with_capacity(self.alpha.len());
        let mut phi2 = Vec::with_capacity(self.alpha.len());
        for &al in &self.alpha {
            let x = al * h;
            let em = (-x).exp();
            let (f1, f2) = if x.norm() < 0.5 {
                // (1 - e^-x)/x = sum (-x)^k/(k+1)!, (x - 1 + e^-x)/x^2 = sum (-x)^k/(k+2)!.
                let (mut s1, mut s2) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
                let mut term = C64::new(1.0, 0.0); // (-x)^k / k!
                for k in 0..24 {
                    s1 += term / (k + 1) as f64;
                    s2 += term / ((k + 1) * (k + 2)) as f64;
                    term *= -x / (k + 1) as f64;
                }
                (s1, s2)
            } else {
                ((1.0 - em) / x, (x - 1.0 + em) / (x * x))
            };
            e.push(em);
            phi1.push(f1 * h);
            phi2.push(f2 * h);
        }
        StepFactors { h, e, phi1, phi2 }
    }

    /// `exp(-alpha_j h)` of every mode (the factors' first part).
    pub fn decay(f: &StepFactors) -> &[C64] {
        &f.e
    }

    /// [`Self::propagate`] plus the closed-form harmonic road loads of `loads`
    /// (`harmonic.rs`): `p(h) = Re U (v_FOH + sum_w (sa_w . U^-1 b_a,w + sb_w . U^-1 b_b,w))`.
    pub fn propagate_with(&self, f: &StepFactors, p0: &DVector<f64>, f0: &DVector<f64>, f1: &DVector<f64>, loads: &[HarmonicLoad]) -> DVector<f64> {
        if loads.is_empty() {
            return self.propagate(f, p0, f0, f1);
        }
        let n = p0.len();
        let cols = 3 + 2 * loads.len();
        let rhs = DMatrix::<C64>::from_fn(n, cols, |i, c| {
            let v = match c {
                0 => p0[i],
                1 => f0[i],
                2 => f1[i] - f0[i],
                _ => {
                    let l = &loads[(c - 3) / 2];
                    if (c - 3) % 2 == 0 {
                        l.b_a[i]
                    } else {
                        l.b_b[i]
                    }
                }
            };
            C64::new(v, 0.0)
        });
        let y = self.lu.solve(&rhs).expect("factor checked non-singular when decomposed");
        let v = DVector::<C64>::from_fn(n, |j, _| {
            let mut v = f.e[j] * y[(j, 0)] + f.phi1[j] * y[(j, 1)] + f.phi2[j] * y[(j, 2)];
            for (w, l) in loads.iter().enumerate() {
                v += l.sa[j] * y[(j, 3 + 2 * w)] + l.sb[j] * y[(j, 4 + 2 * w)];
            }
            v
        });
        let out = &self.u * v;
        DVector::from_fn(n, |i, _| out[i].re)
    }

    /// One step: `p(h)` from `p0` with `P` linear from `p_0` to `p_1`.
    pub fn propagate(&self, f: &StepFactors, p0: &DVector<f64>, f0: &DVector<f64>, f1: &DVector<f64>) -> DVector<f64> {
        let n = p0.len();
        let rhs = DMatrix::<C64>::from_fn(n, 3, |i, c| C64::new([p0[i], f0[i], f1[i] - f0[i]][c], 0.0));
        let y = self.lu.solve(&rhs).expect("factor checked non-singular when decomposed");
        let v = DVector::<C64>::from_fn(n, |j, _| f.e[j] * y[(j, 0)] + f.phi1[j] * y[(j, 1)] + f.phi2[j] * y[(j, 2)]);
        let out = &self.u * v;
        DVector::from_fn(n, |i, _| out[i].re)
    }
}

/// The same step by the matrix exponential of the augmented system (Van Loan):
/// `d/ds [p; 1; s] = [[-A h, P0 h, (P1 - P0) h], [0, 0, 0], [0, 1, 0]] [p; 1; s]` on s in [0, 1].
pub fn propagate_expm(a: &DMatrix<f64>, h: f64, p0: &DVector<f64>, f0: &DVector<f64>, f1: &DVector<f64>) -> DVector<f64> {
    let n = p0.len();
    let mut g = DMatrix::zeros(n + 2, n + 2);
    g.view_mut((0, 0), (n, n)).copy_from(&(-a * h));
    for i in 0..n {
        g[(i, n)] = f0[i] * h;
        g[(i, n + 1)] = (f1[i] - f0[i]) * h;
    }
    g[(n + 1, n)] = 1.0;
    let e = expm(&g);
    let mut z = DVector::zeros(n + 2);
    z.rows_mut(0, n).copy_from(p0);
    z[n] = 1.0;
    (e * z).rows(0, n).into_owned()
}
