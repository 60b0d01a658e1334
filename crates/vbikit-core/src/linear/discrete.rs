//! Exact discrete-time stepping of an LTI state space.
//!
//! For inputs held constant over a step (zero-order hold, ZOH) or varying linearly between
//! samples (first-order hold, FOH) the sampled solution of `x' = A x + B u` is exact:
//! `x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}` with `Phi = e^{A dt}` and the input matrices read
//! off the exponential of an augmented matrix (Van Loan): for ZOH
//! `exp([[A, B], [0, 0]] dt) = [[Phi, Gamma1], [0, I]]`, and for FOH
//! `exp([[A, B, 0], [0, 0, I/dt], [0, 0, 0]] dt)` whose top row holds `Phi, Gamma1, Gamma2`
//! with `x_{k+1} = Phi x_k + Gamma1 u_k + Gamma2 (u_{k+1} - u_k)`. One matrix-vector product
//! per step: the fastest correct path for long runs.

use nalgebra::{DMatrix, DVector};

use super::StateSpace;
use crate::error::{require_positive, CoreError, Result};

/// Matrix exponential by scaling and squaring with the diagonal [6/6] Padé approximant.
/// Scaling until `||A / 2^s||_1 <= 1/2` makes the Padé truncation error below 1e-16 (its bound
/// is `(6!)^2 / (12! 13!) * 0.5^13 ~ 2e-17`), so the result is accurate to rounding.
pub fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let norm = a.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let s = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    let x = a / 2f64.powi(s);
    // Padé [6/6] coefficients c_k = (12-k)! 6! / (12! k! (6-k)!).
    let q = 6;
    let mut c = vec![1.0f64];
    for k in 1..=q {
        let prev = c[k - 1];
        c.push(prev * (q - k + 1) as f64 / (k * (2 * q - k + 1)) as f64);
    }
    let id = DMatrix::<f64>::identity(n, n);
    let mut num = &id * c[0];
    let mut den = &id * c[0];
    let mut p = id.clone();
    for (k, ck) in c.iter().enumerate().skip(1) {
        p = &p * &x;
        num += &p * *ck;
        den += &p * (if k % 2 == 0 { *ck } else { -*ck });
    }
    let mut e = den.lu().solve(&num).expect("Padé denominator is non-singular for ||X|| <= 1/2");
    for _ in 0..s {
        e = &e * &e;
    }
    e
}

/// How the input varies between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hold {
    /// Constant over each step (`u_k` on `[t_k, t_{k+1})`).
    Zoh,
    /// Linear between samples.
    Foh,
}

/// The sampled system `x_{k+1} = phi x_k + g0 u_k + g1 u_{k+1}`, `y_k = c x_k + d u_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    pub dt: f64,
    pub hold: Hold,
    pub phi: DMatrix<f64>,
    pub g0: DMatrix<f64>,
    pub g1: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    /// Gamma1 = int_0^dt e^{A s} ds B: the input matrix for a constant input (ZOH), also used
    /// for inputs computed from the state at each step (feedback control).
    pub gamma1: DMatrix<f64>,
}

impl Discrete {
    /// Discretise `ss` with step `dt` [s].
    pub fn new(ss: &StateSpace, dt: f64, hold: Hold) -> Result<Self> {
        require_positive("time_step", dt)?;
        let (n, m) = (ss.n_states(), ss.b.ncols());
        let size = n + 2 * m;
        let mut aug = DMatrix::zeros(size, size);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&ss.a * dt));
        aug.view_mut((0, n), (n, m)).copy_from(&(&ss.b * dt));
        // The last block makes the second input block ramp: u(t) = u_k + (u_{k+1}-u_k) t/dt.
        aug.view_mut((n, n + m), (m, m)).fill_with_identity();
        let e = expm(&aug);
        let phi = e.view((0, 0), (n, n)).into_owned();
        let gamma1 = e.view((0, n), (n, m)).into_owned();
        let gamma2 = e.view((0, n + m), (n, m)).into_owned();
        let (g0, g1) = match hold {
            Hold::Zoh => (gamma1.clone(), DMatrix::zeros(n, m)),
            Hold::Foh => (&gamma1 - &gamma2, gamma2),
        };
        Ok(Discrete { dt, hold, phi, g0, g1, c: ss.c.clone(), d: ss.d.clone(), gamma1 })
    }

    /// Run from `x0` with input samples `u` (row-major `n_t x m`). Returns the outputs
    /// (row-major `n_t x p`) and the states (row-major `n_t x n`).
    pub fn simulate(&self, x0: &[f64], u: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
        let (n, m, p) = (self.phi.nrows(), self.g0.ncols(), self.c.nrows());
        if x0.len() != n {
            return Err(CoreError::config("x0", x0.len(), format!("needs {n} values")));
        }
        if m == 0 || !u.len().is_multiple_of(m) || u.is_empty() {
            return Err(CoreError::config("u", format!("{} values", u.len()), format!("must hold n_t rows of {m} inputs")));
        }
        let n_t = u.len() / m;
        let mut ys = vec![0.0; n_t * p];
        let mut xs = vec![0.0; n_t * n];
        let mut x = DVector::from_column_slice(x0);
        let mut xn = DVector::zeros(n);
        let mut y = DVector::zeros(p);
        for k in 0..n_t {
            let uk = DVector::from_column_slice(&u[k * m..(k + 1) * m]);
            y.gemv(1.0, &self.c, &x, 0.0);
            y.gemv(1.0, &self.d, &uk, 1.0);
            ys[k * p..(k + 1) * p].copy_from_slice(y.as_slice());
            xs[k * n..(k + 1) * n].copy_from_slice(x.as_slice());
            if k + 1 < n_t {
                xn.gemv(1.0, &self.phi, &x, 0.0);
                xn.gemv(1.0, &self.g0, &uk, 1.0);
                if self.hold == Hold::Foh {
                    let u1 = DVector::from_column_slice(&u[(k + 1) * m..(k + 2) * m]);
                    xn.gemv(1.0, &self.g1, &u1, 1.0);
                }
                std::mem::swap(&mut x, &mut xn);
                if !x.iter().all(|v| v.is_finite()) {
                    return Err(CoreError::Solver { step: k + 1, time: (k + 1) as f64 * self.dt, message: "non-finite state".into() });
                }
            }
        }
        Ok((ys, xs))
    }
}

/// Step response: unit step on input `i` from rest, outputs row-major `n_t x p` at
/// `t = k dt`, `k = 0..n_t` (exact: a step is constant over every step).
pub fn step_response(ss: &StateSpace, i: usize, dt: f64, n_t: usize) -> Result<Vec<f64>> {
    let m = ss.b.ncols();
    if i >= m {
        return Err(CoreError::config("input", i, format!("must be < {m}")));
    }
    let disc = Discrete::new(ss, dt, Hold::Zoh)?;
    let mut u = vec![0.0; n_t * m];
    for k in 0..n_t {
        u[k * m + i] = 1.0;
    }
    Ok(disc.simulate(&vec![0.0; ss.n_states()], &u)?.0)
}

/// The response to a unit impulse `u_i = delta(t)` from rest:
/// `y(t) = C e^{A t} b_i + d_i delta(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpulseResponse {
    /// The regular part `C e^{A t_k} b_i` at `t_k = k dt` (row-major `n_t x p`); the sample at
    /// `k = 0` is the limit `t -> 0+`, `C b_i`.
    pub outputs: Vec<f64>,
    /// `d_i` (length p): the weight of the Dirac `delta(t)` in each output (column `i` of `D`).
    /// A Dirac cannot be sampled, so it is reported here instead of in `outputs`; it is what
    /// makes the step response jump by `d_i` at `t = 0`.
    pub direct_feedthrough: Vec<f64>,
}

/// Impulse response on input `i` (see [`ImpulseResponse`]): the regular part is the free
/// response from `x(0+) = b_i`, stepped exactly with `Phi = e^{A dt}`.
pub fn impulse_response(ss: &StateSpace, i: usize, dt: f64, n_t: usize) -> Result<ImpulseResponse> {
    let m = ss.b.ncols();
    if i >= m {
        return Err(CoreError::config("input", i, format!("must be < {m}")));
    }
    let disc = Discrete::new(ss, dt, Hold::Zoh)?;
    let x0: Vec<f64> = ss.b.column(i).iter().copied().collect();
    // u = 0 after t = 0+, so simulate adds no D u term.
    let outputs = disc.simulate(&x0, &vec![0.0; n_t * m])?.0;
    Ok(ImpulseResponse { outputs, direct_feedthrough: ss.d.column(i).iter().copied().collect() })
}
