//! Second-order systems and their first-order state space `x' = A x + B u, y = C x + D u`.

use nalgebra::{DMatrix, DVector};

use crate::error::{CoreError, Result};

/// `M q'' + C q' + K q = B0 u + B1 u'` (SI units: M [kg, kg m^2], C [N s/m, N m s/rad],
/// K [N/m, N m/rad]; `B0`, `B1` are n x m).
#[derive(Debug, Clone, PartialEq)]
pub struct SecondOrder {
    pub dof_names: Vec<String>,
    pub input_names: Vec<String>,
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// Input matrix of `u` (forces, and base displacements through springs).
    pub b0: DMatrix<f64>,
    /// Input matrix of `u'` (base displacements through dampers).
    pub b1: DMatrix<f64>,
}

/// One output `y = disp . q + vel . q' + acc . q'' + input . u`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputRow {
    pub name: String,
    pub disp: DVector<f64>,
    pub vel: DVector<f64>,
    pub acc: DVector<f64>,
    pub input: DVector<f64>,
}

impl OutputRow {
    /// A zero row for a system of `n` DOFs and `m` inputs.
    pub fn zeros(name: impl Into<String>, n: usize, m: usize) -> Self {
        OutputRow { name: name.into(), disp: DVector::zeros(n), vel: DVector::zeros(n), acc: DVector::zeros(n), input: DVector::zeros(m) }
    }
}

/// First-order LTI model `x' = A x + B u`, `y = C x + D u`.
///
/// Built from a [`SecondOrder`] the state is `x = [q; q' - M^-1 B1 u]`: shifting the velocity
/// by the base-damper term removes `u'` from the state equation exactly (so a step in a base
/// displacement through a damper is handled without an impulse).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub input_names: Vec<String>,
    pub output_names: Vec<String>,
}

impl SecondOrder {
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }
    pub fn n_inputs(&self) -> usize {
        self.b0.ncols()
    }

    /// `M^-1` by Cholesky; refuses a mass matrix that is not positive definite.
    fn mass_inverse(&self) -> Result<DMatrix<f64>> {
        self.mass
            .clone()
            .cholesky()
            .map(|c| c.inverse())
            .ok_or_else(|| CoreError::config("system.mass", "matrix", "must be positive definite (every DOF needs mass or inertia > 0)"))
    }

    /// State space for the given outputs (all inputs kept, in `input_names` order). An output
    /// that would need `u'` (the acceleration of a body tied to a moving base by a damper)
    /// cannot be written as `C x + D u` and is refused.
    pub fn state_space(&self, outputs: &[OutputRow]) -> Result<StateSpace> {
        let (n, m) = (self.n_dof(), self.n_inputs());
        let minv = self.mass_inverse()?;
        let mk = -&minv * &self.stiffness;
        let mc = -&minv * &self.damping;
        let mb0 = &minv * &self.b0;
        let mb1 = &minv * &self.b1;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&mk);
        a.view_mut((n, n), (n, n)).copy_from(&mc);
        let mut e = DMatrix::zeros(2 * n, m);
        e.view_mut((n, 0), (n, m)).copy_from(&mb1);
        let mut b = DMatrix::zeros(2 * n, m);
        b.view_mut((n, 0), (n, m)).copy_from(&mb0);
        b += &a * &e;
        let p = outputs.len();
        let mut c = DMatrix::zeros(p, 2 * n);
        let mut d = DMatrix::zeros(p, m);
        for (r, o) in outputs.iter().enumerate() {
            if o.disp.len() != n || o.vel.len() != n || o.acc.len() != n || o.input.len() != m {
                return Err(CoreError::config(format!("outputs[{r}]"), &o.name, format!("needs {n} DOF and {m} input coefficients")));
            }
            // y in terms of the unshifted state [q; q'] and u, u'.
            let mut cx = DVector::zeros(2 * n);
            cx.rows_mut(0, n).copy_from(&(&o.disp + mk.transpose() * &o.acc));
            cx.rows_mut(n, n).copy_from(&(&o.vel + mc.transpose() * &o.acc));
            let du = &o.input + mb0.transpose() * &o.acc;
            let dd = mb1.transpose() * &o.acc;
            if dd.amax() > 0.0 {
                return Err(CoreError::config(
                    format!("outputs[{r}]"),
                    &o.name,
                    "depends on the derivative of an input (acceleration of a body on a base damper); use its velocity or a relative output",
                ));
            }
            // Substitute x = x~ + E u.
            let du = du + e.transpose() * &cx;
            c.row_mut(r).copy_from(&cx.transpose());
            d.row_mut(r).copy_from(&du.transpose());
        }
        Ok(StateSpace { a, b, c, d, input_names: self.input_names.clone(), output_names: outputs.iter().map(|o| o.name.clone()).collect() })
    }

    /// Outputs "every DOF displacement" (a convenient default).
    pub fn displacement_outputs(&self) -> Vec<OutputRow> {
        let (n, m) = (self.n_dof(), self.n_inputs());
        (0..n)
            .map(|i| {
                let mut o = OutputRow::zeros(self.dof_names[i].clone(), n, m);
                o.disp[i] = 1.0;
                o
            })
            .collect()
    }
}

impl StateSpace {
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// The subsystem from the chosen input and output columns/rows.
    pub fn select(&self, inputs: &[usize], outputs: &[usize]) -> Result<StateSpace> {
        for (k, &i) in inputs.iter().enumerate() {
            if i >= self.b.ncols() {
                return Err(CoreError::config(format!("inputs[{k}]"), i, format!("must be < {}", self.b.ncols())));
            }
        }
        for (k, &o) in outputs.iter().enumerate() {
            if o >= self.c.nrows() {
                return Err(CoreError::config(format!("outputs[{k}]"), o, format!("must be < {}", self.c.nrows())));
            }
        }
        Ok(StateSpace {
            a: self.a.clone(),
            b: self.b.select_columns(inputs),
            c: self.c.select_rows(outputs),
            d: self.d.select_rows(outputs).select_columns(inputs),
            input_names: inputs.iter().map(|&i| self.input_names[i].clone()).collect(),
            output_names: outputs.iter().map(|&o| self.output_names[o].clone()).collect(),
        })
    }
}
