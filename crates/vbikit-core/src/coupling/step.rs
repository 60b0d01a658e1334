//! The coupled vehicle–structure Newmark step, done fast (DESIGN.md "Coupled Newmark step").
//!
//! Unknowns of a step are the accelerations `a_b` (structure) and `a_v` (vehicles) at
//! t_{n+1}. With Newmark predictors (`~`), every contact force is affine in them:
//!
//! ```text
//! P_j = P^_j + h_j . a_b - s_j a_v[d_j]
//! P^_j = W_j + k_j (r_j + N_j.y~ - z~_dj) + c_j (r'_j + N_j.v~ + x'_j N'_j.y~ - v~_dj)
//!        + m_j (r''_j + 2 x'_j N'_j.v~ + x'_j^2 N''_j.y~ + x''_j N'_j.y~)
//! h_j  = k_j b N_j + c_j (g N_j + x'_j b N'_j) + m_j (N_j + 2 x'_j g N'_j + (x'_j^2 N''_j + x''_j N'_j) b)
//! s_j  = k_j b + c_j g            (g = gamma dt, b = beta dt^2)
//! ```
//!
//! (k, c: tyre; m: mass rigidly following the contact; r'_j, r''_j: time derivatives of the
//! profile under the wheel; N_j: structure shape vector at the wheel, zero off the deck; the
//! x'_j terms are the convective parts of d/dt of the deflection under a moving point).
//! The structure carries `-sum N_j P_j`, the vehicle DOF `d_j` carries `P_j - W_j`. Writing
//! `phi_j = P_j - P^_j`, both blocks are solved with their constant, prefactored effective
//! matrices `A_b = M_b + g C_b + b K_b` and `A_v = M_v + g C_v + b K_v`:
//!
//! ```text
//! a_b = x0 - Y phi,      x0 = A_b^-1 rhs_b,  Y = A_b^-1 [N_1 .. N_nc]
//! a_v = u_v + A_v^-1 E phi,   u_v = A_v^-1 rhs_v
//! (I + H^T Y + S E^T A_v^-1 E) phi = H^T x0 - S E^T u_v
//! ```
//!
//! a Schur complement over the contacts only, O(n_b) per wheel on the deck and one dense
//! `n_c x n_c` system per step; `structure_side.rs` computes `H^T Y`, `H^T x0` and `a_b`
//! (with a per-element influence basis for wheels that stay in an element for a while).
//! Nothing is allocated inside `step`. A step runs in phases (predict, contact terms,
//! structure side, vehicles, Schur solve, correct), each a method below.
//!
//! Speed decisions (seed 000, `benches/examples/profile_step`, callgrind and alternated wall
//! times, README_BENCH.md): the vehicle block is `n_v` row dot products over contiguous
//! storage; a two-wheel Schur system is solved by Cramer's rule when well conditioned (one
//! division instead of three on the critical path; Gaussian elimination otherwise); the
//! divergence check sums squares with four accumulators (a single running sum is a serial
//! chain). Tried and dropped: the hot loops compiled a second time for AVX2 and chosen at
//! run time were 1.15x *slower* on this Xeon (not investigated further; a likely cause is
//! the clock reduction such CPUs apply to 256-bit work, on loops only 40 rows long); the
//! phases kept out of line (`#[inline(never)]`, handy for profiling) were slower than
//! inlined.

use nalgebra::{DMatrix, DVector};

use super::kinematics::Kinematics;
use crate::error::{CoreError, Result};
use crate::excitation::Profile;
use crate::integrate::NewmarkParams;
use super::structure_side::{StructureSide, WheelCoupling};
use crate::structure::{FactoredMatrix, ShapeVec, Structure};

/// One contact point, with its vehicle-level data resolved to global indices.
#[derive(Debug, Clone)]
pub struct Contact {
    /// Index of the owning vehicle (into the kinematics list).
    pub vehicle: usize,
    /// Global index of the vehicle DOF the tyre acts on.
    pub dof: Option<usize>,
    pub tyre_stiffness: f64,
    pub tyre_damping: f64,
    pub contact_mass: f64,
    /// Static wheel load W_j [N].
    pub static_load: f64,
    /// Offset from the vehicle reference point, forward positive [m].
    pub x_offset: f64,
    /// Index into the profile list.
    pub profile: usize,
}

/// The scalars that vary per wheel during a step (the vectors are in [`WheelCoupling`]).
#[derive(Debug, Clone, Copy, Default)]
struct ContactWork {
    s: f64,
    p_hat: f64,
}

/// What a wheel sees at a time step (for output).
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelState {
    pub x: f64,
    pub dx: f64,
    /// Profile elevation and its x-slope under the wheel.
    pub r: f64,
    pub r_slope: f64,
    /// Structure displacement and slope under the wheel (0 off the deck).
    pub w: f64,
    pub w_slope: f64,
    pub contact_force: f64,
}

/// The coupled system and its state; call [`CoupledStepper::step`] once per time step.
pub struct CoupledStepper<'a> {
    structure: Option<&'a dyn Structure>,
    factored: Option<Box<dyn FactoredMatrix>>,
    profiles: &'a [Profile],
    kinematics: Vec<Kinematics>,
    contacts: Vec<Contact>,
    p: NewmarkParams,
    // Vehicle block (all vehicles, block diagonal): A_v^-1 (column-major), and
    // [A_v^-1 C_v | A_v^-1 K_v] row-major (`n_v x 2 n_v`: a row is one dot product).
    a_v_inv: DMatrix<f64>,
    a_v_inv_ck_rows: Vec<f64>,
    // State.
    pub time: f64,
    pub step_index: usize,
    pub y: Vec<f64>,
    pub yd: Vec<f64>,
    pub ydd: Vec<f64>,
    pub z: DVector<f64>,
    pub zd: DVector<f64>,
    pub zdd: DVector<f64>,
    pub wheels: Vec<WheelState>,
    // Work buffers.
    work: Vec<ContactWork>,
    coupling: Vec<WheelCoupling>,
    side: Option<StructureSide>,
    y_pred: Vec<f64>,
    v_pred: Vec<f64>,
    tmp_b: Vec<f64>,
    z_pred: DVector<f64>,
    zv_pred: DVector<f64>,
    u_v: DVector<f64>,
    schur: Vec<f64>,
    phi: Vec<f64>,
}

impl<'a> CoupledStepper<'a> {
    /// Set up the coupled system. Vehicle matrices are global (block diagonal over vehicles);
    /// `z0` is the initial vehicle displacement from static equilibrium. The structure starts
    /// undeformed and at rest.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        structure: Option<&'a dyn Structure>,
        profiles: &'a [Profile],
        kinematics: Vec<Kinematics>,
        contacts: Vec<Contact>,
        mass_v: &DMatrix<f64>,
        damping_v: &DMatrix<f64>,
        stiffness_v: &DMatrix<f64>,
        z0: DVector<f64>,
        p: NewmarkParams,
    ) -> Result<Self> {
        let n_v = mass_v.nrows();
        let a_v = mass_v + damping_v * p.c_coef() + stiffness_v * p.k_coef();
        let a_v_inv = if n_v > 0 {
            a_v.try_inverse().ok_or_else(|| CoreError::config("vehicles", "mass", "vehicle effective matrix M + dt gamma C + dt^2 beta K is singular"))?
        } else {
            DMatrix::zeros(0, 0)
        };
        let (n_b, nnz, factored) = match structure {
            Some(s) => (s.n_dof(), s.max_nnz(), Some(s.factor(1.0, p.c_coef(), p.k_coef())?)),
            None => (0, 0, None),
        };
        let n_c = contacts.len();
        let coupling = (0..n_c).map(|_| WheelCoupling { shape: ShapeVec::with_capacity(nnz), h: vec![0.0; nnz] }).collect();
        let side = factored.as_ref().map(|_| StructureSide::new(n_b, n_c, nnz));
        let (a_v_inv_c, a_v_inv_k) = (&a_v_inv * damping_v, &a_v_inv * stiffness_v);
        let mut a_v_inv_ck_rows = Vec::with_capacity(2 * n_v * n_v);
        for i in 0..n_v {
            a_v_inv_ck_rows.extend((0..n_v).map(|k| a_v_inv_c[(i, k)]));
            a_v_inv_ck_rows.extend((0..n_v).map(|k| a_v_inv_k[(i, k)]));
        }
        let mut st = CoupledStepper {
            structure,
            factored,
            profiles,
            kinematics,
            contacts,
            p,
            a_v_inv,
            a_v_inv_ck_rows,
            time: 0.0,
            step_index: 0,
            y: vec![0.0; n_b],
            yd: vec![0.0; n_b],
            ydd: vec![0.0; n_b],
            z: z0,
            zd: DVector::zeros(n_v),
            zdd: DVector::zeros(n_v),
            wheels: vec![WheelState::default(); n_c],
            work: vec![ContactWork::default(); n_c],
            coupling,
            side,
            y_pred: vec![0.0; n_b],
            v_pred: vec![0.0; n_b],
            tmp_b: vec![0.0; n_b],
            z_pred: DVector::zeros(n_v),
            zv_pred: DVector::zeros(n_v),
            u_v: DVector::zeros(n_v),
            schur: vec![0.0; n_c * n_c],
            phi: vec![0.0; n_c],
        };
        st.record_initial_wheels();
        Ok(st)
    }

    /// Turn the structure side's influence basis off or on (`structure_side.rs`); the results
    /// agree to round-off either way (for tests and benchmarks).
    pub fn set_influence_basis(&mut self, on: bool) {
        if let Some(side) = self.side.as_mut() {
            side.set_influence_basis(on);
        }
    }

    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Structure shape vector at `wheels[j].x` at the current time (empty off the deck), as
    /// the step used it: the recorder reuses it rather than locating the wheel again.
    pub fn wheel_shape(&self, j: usize) -> &ShapeVec {
        &self.coupling[j].shape
    }

    /// Wheel states at t = 0 (the structure is at rest, the vehicle in equilibrium: P = W + the
    /// tyre's share of any static offset of z0 from the profile, which is zero by construction).
    fn record_initial_wheels(&mut self) {
        for j in 0..self.contacts.len() {
            let c = &self.contacts[j];
            let m = self.kinematics[c.vehicle].motion(0.0);
            let x = m.x + self.kinematics[c.vehicle].direction() * c.x_offset;
            let [r, r1, _] = self.profiles[c.profile].eval(x);
            match self.structure {
                Some(s) => s.shape_at(x, &mut self.coupling[j].shape),
                None => self.coupling[j].shape.clear(),
            }
            let zd = c.dof.map_or(0.0, |d| self.z[d]);
            let p = c.static_load + if c.dof.is_some() { c.tyre_stiffness * (r - zd) } else { 0.0 };
            self.wheels[j] = WheelState { x, dx: m.dx, r, r_slope: r1, w: 0.0, w_slope: 0.0, contact_force: p };
        }
    }

    /// Advance one time step to t + dt.
    pub fn step(&mut self) -> Result<()> {
        let t = (self.step_index + 1) as f64 * self.p.dt;
        self.predict();
        self.contacts_affine(t);
        self.structure_couple();
        self.vehicles_free();
        self.schur_solve(t)?;
        self.correct();
        self.step_index += 1;
        self.time = t;
        self.check_finite()
    }

    /// Newmark predictors of the structure and the vehicles.
    #[inline]
    fn predict(&mut self) {
        let p = self.p;
        let n_b = self.y.len();
        let n_v = self.z.len();
        {
            let (y, yd, ydd) = (&self.y[..n_b], &self.yd[..n_b], &self.ydd[..n_b]);
            let (yp, vp) = (&mut self.y_pred[..n_b], &mut self.v_pred[..n_b]);
            for i in 0..n_b {
                (yp[i], vp[i]) = p.predict(y[i], yd[i], ydd[i]);
            }
        }
        let (z, zd, zdd) = (self.z.as_slice(), self.zd.as_slice(), self.zdd.as_slice());
        let (zp, zvp) = (self.z_pred.as_mut_slice(), self.zv_pred.as_mut_slice());
        for i in 0..n_v {
            (zp[i], zvp[i]) = p.predict(z[i], zd[i], zdd[i]);
        }
    }

    /// Contact forces as affine functions of the new accelerations (`P^_j`, `h_j`, `s_j`).
    #[inline]
    fn contacts_affine(&mut self, t: f64) {
        let (g, b) = (self.p.c_coef(), self.p.k_coef());
        for j in 0..self.contacts.len() {
            let c = &self.contacts[j];
            let kin = &self.kinematics[c.vehicle];
            let m = kin.motion(t);
            let x = m.x + kin.direction() * c.x_offset;
            let (xd, xdd) = (m.dx, m.ddx);
            let [r, r1, r2] = self.profiles[c.profile].eval(x);
            let (rt, rtt) = (r1 * xd, r2 * xd * xd + r1 * xdd);
            let wc = &mut self.coupling[j];
            match self.structure {
                Some(s) => s.shape_at(x, &mut wc.shape),
                None => wc.shape.clear(),
            }
            let sh = &wc.shape;
            let [w, w1, w2, wv, wv1] = sh.dots_yv(&self.y_pred, &self.v_pred);
            let (k, cc, mc) = (c.tyre_stiffness, c.tyre_damping, c.contact_mass);
            let (zp, zvp) = c.dof.map_or((0.0, 0.0), |d| (self.z_pred[d], self.zv_pred[d]));
            let wk = &mut self.work[j];
            wk.p_hat = c.static_load
                + k * (r + w - zp)
                + cc * (rt + wv + xd * w1 - zvp)
                + mc * (rtt + 2.0 * xd * wv1 + xd * xd * w2 + xdd * w1);
            wk.s = k * b + cc * g;
            for q in 0..sh.len {
                let (n, n1, n2) = (sh.n[q], sh.dn[q], sh.ddn[q]);
                wc.h[q] = k * b * n + cc * (g * n + xd * b * n1) + mc * (n + 2.0 * xd * g * n1 + (xd * xd * n2 + xdd * n1) * b);
            }
            self.wheels[j] = WheelState { x, dx: xd, r, r_slope: r1, w: 0.0, w_slope: 0.0, contact_force: 0.0 };
        }
    }

    /// Structure: `r = -C v~ - K y~ - sum N P^`, and the coupling terms `h_i A^-1 N_j`,
    /// `h_i A^-1 r`.
    #[inline]
    fn structure_couple(&mut self) {
        if let (Some(s), Some(f), Some(side)) = (self.structure, self.factored.as_deref_mut(), self.side.as_mut()) {
            let rhs = side.rhs_mut();
            s.mul_damping_stiffness(&self.v_pred, &self.y_pred, rhs, &mut self.tmp_b);
            rhs.iter_mut().for_each(|v| *v = -*v);
            for (wc, wk) in self.coupling.iter().zip(&self.work) {
                let sh = &wc.shape;
                for q in 0..sh.len {
                    rhs[sh.idx[q]] -= sh.n[q] * wk.p_hat;
                }
            }
            side.couple(f, &self.coupling);
        }
    }

    /// Vehicles: `u_v = A_v^-1 (-C v~ - K z~ + sum e (P^ - W))`.
    #[inline]
    fn vehicles_free(&mut self) {
        let n_v = self.z.len();
        if n_v == 0 {
            return;
        }
        // Row by row over contiguous storage (nalgebra's dynamic gemv, or column axpys with
        // their alias checks, cost more than the arithmetic at n_v = 4).
        let u = self.u_v.as_mut_slice();
        let (zv, zp) = (self.zv_pred.as_slice(), self.z_pred.as_slice());
        for (ui, row) in u.iter_mut().zip(self.a_v_inv_ck_rows.chunks_exact(2 * n_v)) {
            let (rc, rk) = row.split_at(n_v);
            let mut acc = 0.0;
            for k in 0..n_v {
                acc += rc[k] * zv[k] + rk[k] * zp[k];
            }
            *ui = -acc;
        }
        let inv = self.a_v_inv.as_slice();
        for (c, wk) in self.contacts.iter().zip(&self.work) {
            if let Some(d) = c.dof {
                let f = wk.p_hat - c.static_load;
                for (ui, a) in u.iter_mut().zip(&inv[d * n_v..(d + 1) * n_v]) {
                    *ui += a * f;
                }
            }
        }
    }

    /// The Schur complement over the contacts, solved for `phi` (step `step_index + 1`, time
    /// `t`, for the error).
    #[inline]
    fn schur_solve(&mut self, t: f64) -> Result<()> {
        let n_c = self.contacts.len();
        let n_v = self.z.len();
        let inv = self.a_v_inv.as_slice();
        match &self.side {
            Some(side) => self.schur.copy_from_slice(&side.coupling),
            None => self.schur.fill(0.0),
        }
        for i in 0..n_c {
            let si = self.work[i].s;
            let row = &mut self.schur[i * n_c..(i + 1) * n_c];
            row[i] += 1.0;
            let mut rhs = self.side.as_ref().map_or(0.0, |side| side.load_term[i]);
            if let Some(di) = self.contacts[i].dof {
                for (v, cj) in row.iter_mut().zip(&self.contacts) {
                    if let Some(dj) = cj.dof {
                        *v += si * inv[dj * n_v + di];
                    }
                }
                rhs -= si * self.u_v[di];
            }
            self.phi[i] = rhs;
        }
        solve_dense_in_place(&mut self.schur, &mut self.phi, n_c).map_err(|message| CoreError::Solver { step: self.step_index + 1, time: t, message })
    }

    /// New accelerations, Newmark correctors, and the wheels' contact forces and deflections.
    #[inline]
    fn correct(&mut self) {
        let p = self.p;
        let n_v = self.z.len();
        if let Some(side) = self.side.as_mut() {
            side.accelerations_and_correct(&self.phi, &p, (&self.y_pred, &self.v_pred), (&mut self.y, &mut self.yd, &mut self.ydd));
        }
        if n_v > 0 {
            let (inv, zdd) = (self.a_v_inv.as_slice(), self.zdd.as_mut_slice());
            zdd.copy_from_slice(self.u_v.as_slice());
            for (c, &phi) in self.contacts.iter().zip(&self.phi) {
                if let Some(d) = c.dof {
                    zdd.iter_mut().zip(&inv[d * n_v..(d + 1) * n_v]).for_each(|(z, a)| *z += a * phi);
                }
            }
            let (z, zd) = (self.z.as_mut_slice(), self.zd.as_mut_slice());
            let (zp, zvp) = (self.z_pred.as_slice(), self.zv_pred.as_slice());
            for i in 0..n_v {
                (z[i], zd[i]) = p.correct(zp[i], zvp[i], zdd[i]);
            }
        }
        for j in 0..self.contacts.len() {
            let sh = &self.coupling[j].shape;
            let ws = &mut self.wheels[j];
            ws.contact_force = self.work[j].p_hat + self.phi[j];
            ws.w = sh.dot(&self.y);
            ws.w_slope = sh.dot_d1(&self.y);
        }
    }

    /// A diverging or NaN state is an error naming the step, never a silent result.
    fn check_finite(&self) -> Result<()> {
        // A sum of squares is NaN or infinite if any entry is, and above 1e24 if any entry is
        // above 1e12 in size; it vectorises, unlike a per-entry test with an early exit.
        let ok = |sq: f64| sq <= 1e24;
        let sq = |v: &[f64]| sum_of_squares(v);
        let fail = !ok(sq(&self.ydd)) || !ok(sq(self.zdd.as_slice())) || !self.wheels.iter().all(|w| ok(w.contact_force * w.contact_force));
        if fail {
            Err(CoreError::Solver {
                step: self.step_index,
                time: self.time,
                message: "the response diverged (non-finite or larger than 1e12); reduce the time step or check the model".into(),
            })
        } else {
            Ok(())
        }
    }
}

/// `sum v_i^2` with four independent accumulators: a single running sum is a serial chain
/// of adds (~4 cycles each) that the compiler may not reassociate, and this check runs at
/// the end of every step.
fn sum_of_squares(v: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            acc[k] += c[k] * c[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest.iter().map(|x| x * x).sum::<f64>()
}

/// Gaussian elimination with partial pivoting, in place (`a` row-major n x n, `x` holds the
/// right-hand side on entry and the solution on exit). Allocation-free.
fn solve_dense_in_place(a: &mut [f64], x: &mut [f64], n: usize) -> std::result::Result<(), String> {
    // Two wheels (a half car, a two-axle truck) by Cramer's rule when well conditioned: one
    // division on the step's critical path instead of three in a chain.
    if n == 2 {
        let det = a[0] * a[3] - a[1] * a[2];
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if det.is_finite() && det.abs() > 1e-6 * scale * scale {
            let inv = 1.0 / det;
            let (b0, b1) = (x[0], x[1]);
            x[0] = (a[3] * b0 - a[1] * b1) * inv;
            x[1] = (a[0] * b1 - a[2] * b0) * inv;
            return Ok(());
        }
    }
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if a[r * n + col].abs() > a[piv * n + col].abs() {
                piv = r;
            }
        }
        let pv = a[piv * n + col];
        if !(pv.abs() > 1e-300) || !pv.is_finite() {
            return Err("singular contact system".into());
        }
        if piv != col {
            for k in 0..n {
                a.swap(col * n + k, piv * n + k);
            }
            x.swap(col, piv);
        }
        for r in col + 1..n {
            let f = a[r * n + col] / pv;
            if f != 0.0 {
                for k in col..n {
                    a[r * n + k] -= f * a[col * n + k];
                }
                x[r] -= f * x[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = x[col];
        for k in col + 1..n {
            s -= a[col * n + k] * x[k];
        }
        x[col] = s / a[col * n + col];
    }
    Ok(())
}
