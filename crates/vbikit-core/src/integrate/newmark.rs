//! Newmark-beta in acceleration form (the VBI lecture, listing `newmark_beta`):
//!
//! ```text
//! v_{n+1} = v_n + dt (1-gamma) a_n + dt gamma a_{n+1}
//! x_{n+1} = x_n + dt v_n + dt^2 (1/2-beta) a_n + dt^2 beta a_{n+1}
//! [M + dt gamma C + dt^2 beta K] a_{n+1} = f_{n+1} - C (v_n + (1-gamma) dt a_n)
//!                                          - K (x_n + dt v_n + (1/2-beta) dt^2 a_n)
//! ```
//!
//! gamma = 1/2, beta = 1/4 (average acceleration) is unconditionally stable and second-order;
//! gamma = 1/2, beta = 0 is the explicit central-difference method, stable for
//! dt <= 2 / omega_max. For beta < gamma/2 the undamped stability limit is
//! dt omega_max <= 1 / sqrt(gamma/2 - beta).

use nalgebra::DMatrix;

use crate::error::{require_finite, require_non_negative, require_positive, CoreError, Result};

/// The Newmark-beta integrator with its time step: the predictor, the corrector and the
/// coefficients of the effective matrix `M + gamma dt C + beta dt^2 K`. One object for every
/// side of a coupled run (structure, vehicles) and for LTI systems ([`newmark_beta`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newmark {
    pub gamma: f64,
    pub beta: f64,
    pub dt: f64,
}

impl Newmark {
    /// Validate gamma >= 1/2 (smaller values amplify, i.e. negative numerical damping),
    /// beta >= 0, dt > 0. `field` prefixes the error paths (e.g. `scheme`).
    pub fn new(gamma: f64, beta: f64, dt: f64, field: &str) -> Result<Self> {
        require_positive("time_step", dt)?;
        require_finite(&format!("{field}.gamma"), gamma)?;
        require_non_negative(&format!("{field}.beta"), beta)?;
        if gamma < 0.5 {
            return Err(CoreError::config(format!("{field}.gamma"), gamma, "must be >= 1/2 (gamma < 1/2 makes Newmark's scheme unstable)"));
        }
        Ok(Newmark { gamma, beta, dt })
    }

    /// The explicit central-difference method (gamma = 1/2, beta = 0), stable for
    /// `dt omega_max <= 2`.
    pub fn central_difference(dt: f64) -> Result<Self> {
        Self::new(0.5, 0.0, dt, "scheme")
    }

    /// Largest stable `dt * omega_max` (infinite when unconditionally stable, beta >= gamma/2).
    pub fn stability_limit(&self) -> f64 {
        let d = 0.5 * self.gamma - self.beta;
        if d <= 0.0 {
            f64::INFINITY
        } else {
            1.0 / d.sqrt()
        }
    }

    /// Coefficient of C in the effective matrix (dt gamma).
    #[inline]
    pub fn c_coef(&self) -> f64 {
        self.dt * self.gamma
    }
    /// Coefficient of K in the effective matrix (dt^2 beta).
    #[inline]
    pub fn k_coef(&self) -> f64 {
        self.dt * self.dt * self.beta
    }

    /// Predictors: displacement and velocity at n+1 without the a_{n+1} terms.
    #[inline]
    pub fn predict(&self, x: f64, v: f64, a: f64) -> (f64, f64) {
        let dt = self.dt;
        (x + dt * v + dt * dt * (0.5 - self.beta) * a, v + dt * (1.0 - self.gamma) * a)
    }

    /// Correctors: from the predictors and a_{n+1}.
    #[inline]
    pub fn correct(&self, x_pred: f64, v_pred: f64, a_new: f64) -> (f64, f64) {
        (x_pred + self.k_coef() * a_new, v_pred + self.c_coef() * a_new)
    }
}

/// The former name of [`Newmark`].
#[deprecated(note = "renamed to `Newmark`")]
pub type NewmarkParams = Newmark;

/// Histories of an LTI run, row-major `n_t x n`.
#[derive(Debug, Clone, Default)]
pub struct LtiHistory {
    pub time: Vec<f64>,
    pub displacement: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
}

/// The VBI lecture's `newmark_beta(m, c, k, f, dt, X, G, B)` for `M x'' + C x' + K x = f(t)`:
/// `f` is row-major `n_t x n` (row 0 is t = 0 and is not used, as in the listing), `x0` holds
/// the initial displacement, velocity and acceleration. Like the listing, the effective
/// matrix is inverted once and the initial acceleration is taken as given.
pub fn newmark_beta(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>, f: &[f64], dt: f64, x0: [&[f64]; 3], gamma: f64, beta: f64) -> Result<LtiHistory> {
    let n = m.nrows();
    for (name, a) in [("m", m), ("c", c), ("k", k)] {
        if a.nrows() != n || a.ncols() != n {
            return Err(CoreError::config(name, format!("{}x{}", a.nrows(), a.ncols()), format!("must be {n}x{n}")));
        }
    }
    if n == 0 || !f.len().is_multiple_of(n) || f.is_empty() {
        return Err(CoreError::config("f", format!("{} values", f.len()), format!("must hold n_t rows of {n} values")));
    }
    for (name, v) in [("x0", x0[0]), ("dx0", x0[1]), ("ddx0", x0[2])] {
        if v.len() != n {
            return Err(CoreError::config(name, v.len(), format!("needs {n} values")));
        }
    }
    let p = Newmark::new(gamma, beta, dt, "newmark")?;
    let n_t = f.len() / n;
    let a_eff = m + c * p.c_coef() + k * p.k_coef();
    let inv = a_eff.try_inverse().ok_or_else(|| CoreError::config("m", "matrix", "M + dt gamma C + dt^2 beta K is singular"))?;
    let mut h = LtiHistory {
        time: (0..n_t).map(|i| i as f64 * dt).collect(),
        displacement: vec![0.0; n_t * n],
        velocity: vec![0.0; n_t * n],
        acceleration: vec![0.0; n_t * n],
    };
    h.displacement[..n].copy_from_slice(x0[0]);
    h.velocity[..n].copy_from_slice(x0[1]);
    h.acceleration[..n].copy_from_slice(x0[2]);
    let mut xp = nalgebra::DVector::zeros(n);
    let mut vp = nalgebra::DVector::zeros(n);
    let mut b = nalgebra::DVector::zeros(n);
    let mut a_new = nalgebra::DVector::zeros(n);
    for tt in 1..n_t {
        let (prev, next) = ((tt - 1) * n..tt * n, tt * n..(tt + 1) * n);
        for i in 0..n {
            let (x, v) = p.predict(h.displacement[prev.start + i], h.velocity[prev.start + i], h.acceleration[prev.start + i]);
            xp[i] = x;
            vp[i] = v;
        }
        // b = f - C vp - K xp, as the listing's b1 and b2.
        b.copy_from_slice(&f[next.clone()]);
        b.gemv(-1.0, c, &vp, 1.0);
        b.gemv(-1.0, k, &xp, 1.0);
        a_new.gemv(1.0, &inv, &b, 0.0);
        for i in 0..n {
            let (x, v) = p.correct(xp[i], vp[i], a_new[i]);
            h.displacement[next.start + i] = x;
            h.velocity[next.start + i] = v;
            h.acceleration[next.start + i] = a_new[i];
        }
        if !a_new.iter().all(|a| a.is_finite()) {
            return Err(CoreError::Solver { step: tt, time: tt as f64 * dt, message: "non-finite acceleration".into() });
        }
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Undamped SDOF under a constant force from rest: x = F/k (1 - cos w t). Average
    /// acceleration converges at second order: halving dt divides the error by ~4.
    #[test]
    fn sdof_step_load_second_order() {
        let (m, k, force) = (2.0f64, 50.0, 3.0);
        let w = (k / m).sqrt();
        let err = |dt: f64| {
            let n_t = (2.0 / dt).round() as usize + 1;
            let f = vec![force; n_t];
            let h = newmark_beta(
                &DMatrix::from_element(1, 1, m),
                &DMatrix::zeros(1, 1),
                &DMatrix::from_element(1, 1, k),
                &f,
                dt,
                [&[0.0], &[0.0], &[force / m]],
                0.5,
                0.25,
            )
            .unwrap();
            h.time.iter().zip(&h.displacement).map(|(t, x)| (x - force / k * (1.0 - (w * t).cos())).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(0.01), err(0.005));
        let order = (e1 / e2).log2();
        assert!((order - 2.0).abs() < 0.1, "order {order}");
    }

    #[test]
    fn gamma_below_half_is_refused() {
        let e = Newmark::new(0.4, 0.25, 1e-3, "scheme").unwrap_err();
        assert!(e.to_string().contains("scheme.gamma"));
    }
}
