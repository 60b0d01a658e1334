//! The coupled bridge–vehicle system in second-order form `M r'' + C(t) r' + K(t) r = F(t)`
//! and its first-order form `p' + A(t) p = P(t)`, `p = [r'; r]` (the eccentric flexible vehicle
//! paper, eqs 30–32).
//!
//! `r = [z (every vehicle's DOFs, from static equilibrium); q (bridge modes)]`. For wheel j on
//! vehicle DOF `d` (unit vector `g_j`), with the bridge shape vector `s_j = s(x_j(t), y_j)` and
//! its x-derivative `s'_j` (both zero off the deck), `a_j = s_j - g_j`, the contact force
//!
//! ```text
//! P_j = W_j + k_j (r_j + a_j . r) + c_j (r_j' + a_j . r' + x_j' s'_j . r)
//! ```
//!
//! (`r_j` the profile under the wheel, `r_j' = r_x x_j'`, the convective term `x_j' s'_j . r`
//! of the moving contact as in the Newmark carrier) pushes the vehicle up on `d` and the
//! bridge down, so that
//!
//! ```text
//! C = C0 + sum_j c_j a_j a_j^T
//! K = K0 + sum_j (k_j a_j a_j^T + c_j x_j' a_j s'_j^T)
//! F = -sum_j a_j (k_j r_j + c_j r_j') - sum_j s_j W_j
//! ```
//!
//! with `C0`, `K0` the vehicles' suspension and the bridge's modal matrices. A wheel without a
//! DOF (a moving force) has `a_j = s_j`, `k_j = c_j = 0`. The vehicles' mass and the bridge's
//! (identity) modal mass make `M` constant; only `C`, `K` and `F` move with the wheels, and
//! only while a wheel is on the deck.

use nalgebra::{DMatrix, DVector};

use super::bridge::ClosedFormBridge;
use crate::coupling::kinematics::Kinematics;
use crate::excitation::Profile;

/// One wheel of the run.
#[derive(Debug, Clone)]
pub struct SysWheel {
    /// Index of the owning vehicle (into the kinematics).
    pub vehicle: usize,
    /// Global index of the DOF the tyre acts on, if any.
    pub dof: Option<usize>,
    pub tyre_stiffness: f64,
    pub tyre_damping: f64,
    /// Static wheel load W_j [N].
    pub static_load: f64,
    /// Offset from the vehicle reference point [m], forward positive.
    pub x_offset: f64,
    /// Lateral position on the deck [m].
    pub y: f64,
    pub profile: usize,
}

/// What a wheel sees at a time (for the recording).
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelView {
    pub x: f64,
    pub r: f64,
    /// Bridge displacement under the wheel [m] (0 off the deck).
    pub w: f64,
    pub contact_force: f64,
}

/// The assembled coupled system (see the module doc).
#[derive(Clone)]
pub struct CoupledSystem {
    /// Number of vehicle DOFs (all vehicles) and of second-order DOFs in all.
    pub n_z: usize,
    pub n: usize,
    pub bridge: Option<ClosedFormBridge>,
    pub m_inv: DMatrix<f64>,
    pub c0: DMatrix<f64>,
    pub k0: DMatrix<f64>,
    pub wheels: Vec<SysWheel>,
    pub kinematics: Vec<Kinematics>,
    /// Scratch shape vectors (bridge modes).
    n_buf: Vec<f64>,
    dn_buf: Vec<f64>,
    ddn_buf: Vec<f64>,
}

impl CoupledSystem {
    pub fn new(
        n_z: usize,
        bridge: Option<ClosedFormBridge>,
        m: DMatrix<f64>,
        c_vehicle: DMatrix<f64>,
        k_vehicle: DMatrix<f64>,
        wheels: Vec<SysWheel>,
        kinematics: Vec<Kinematics>,
    ) -> Option<Self> {
        let n_q = bridge.as_ref().map_or(0, |b| b.n_modes());
        let n = n_z + n_q;
        let mut m_full = DMatrix::identity(n, n);
        m_full.view_mut((0, 0), (n_z, n_z)).copy_from(&m);
        let m_inv = m_full.try_inverse()?;
        let mut c0 = DMatrix::zeros(n, n);
        let mut k0 = DMatrix::zeros(n, n);
        c0.view_mut((0, 0), (n_z, n_z)).copy_from(&c_vehicle);
        k0.view_mut((0, 0), (n_z, n_z)).copy_from(&k_vehicle);
        if let Some(b) = &bridge {
            for i in 0..n_q {
                c0[(n_z + i, n_z + i)] = b.two_zeta_omega[i];
                k0[(n_z + i, n_z + i)] = b.omega2[i];
            }
        }
        Some(CoupledSystem { n_z, n, bridge, m_inv, c0, k0, wheels, kinematics, n_buf: vec![0.0; n_q], dn_buf: vec![0.0; n_q], ddn_buf: vec![0.0; n_q] })
    }

    /// Position and speed of wheel j at t.
    pub fn wheel_x(&self, j: usize, t: f64) -> (f64, f64) {
        let w = &self.wheels[j];
        let kin = &self.kinematics[w.vehicle];
        let m = kin.motion(t);
        (m.x + kin.direction() * w.x_offset, m.dx)
    }

    /// Whether wheel j is on the deck at t.
    pub fn on_deck(&self, j: usize, t: f64) -> bool {
        self.bridge.as_ref().is_some_and(|b| b.on_deck(self.wheel_x(j, t).0))
    }

    /// Whether any wheel is on the deck at t.
    pub fn any_on_deck(&self, t: f64) -> bool {
        (0..self.wheels.len()).any(|j| self.on_deck(j, t))
    }

    /// Fill the bridge shape buffers for wheel j at x; returns false off the deck.
    fn shape(&mut self, j: usize, x: f64) -> bool {
        match &self.bridge {
            Some(b) if b.on_deck(x) => {
                b.shape_at(x, self.wheels[j].y, &mut self.n_buf, &mut self.dn_buf, &mut self.ddn_buf);
                true
            }
            _ => false,
        }
    }

    /// `F(t)` (len n), and with `matrices` also `C(t)`, `K(t)` into `c`, `k`.
    pub fn assemble(&mut self, t: f64, profiles: &[Profile], matrices: Option<(&mut DMatrix<f64>, &mut DMatrix<f64>)>) -> DVector<f64> {
        self.assemble_masked(t, profiles, matrices, &[])
    }

    /// [`Self::assemble`] with the road's harmonic parts left out under every wheel `j` with
    /// `without_harmonics[j]` (those are integrated in closed form, `harmonic.rs`).
    pub fn assemble_masked(
        &mut self,
        t: f64,
        profiles: &[Profile],
        matrices: Option<(&mut DMatrix<f64>, &mut DMatrix<f64>)>,
        without_harmonics: &[bool],
    ) -> DVector<f64> {
        let (n, n_z) = (self.n, self.n_z);
        let mut f = DVector::zeros(n);
        let mut mats = matrices.map(|(c, k)| {
            c.copy_from(&self.c0);
            k.copy_from(&self.k0);
            (c, k)
        });
        let mut a = DVector::zeros(n);
        let mut sp = DVector::zeros(n);
        for j in 0..self.wheels.len() {
            let (x, dx) = self.wheel_x(j, t);
            let on = self.shape(j, x);
            a.fill(0.0);
            sp.fill(0.0);
            if on {
                for i in 0..self.n_buf.len() {
                    a[n_z + i] = self.n_buf[i];
                    sp[n_z + i] = self.dn_buf[i];
                }
            }
            let w = &self.wheels[j];
            if let Some(d) = w.dof {
                a[d] -= 1.0;
            }
            let prof =
                if without_harmonics.get(j).copied().unwrap_or(false) { profiles[w.profile].eval_without_harmonics(x) } else { profiles[w.profile].eval(x) };
            let (kt, ct) = (w.tyre_stiffness, w.tyre_damping);
            let drive = kt * prof[0] + ct * prof[1] * dx;
            for i in 0..n {
                // -a (k r + c r') - s W, with s = a + g (the g part carries no W).
                let s_i = if i >= n_z { a[i] } else { 0.0 };
                f[i] -= a[i] * drive + s_i * w.static_load;
            }
            if let Some((c, k)) = mats.as_mut() {
                if w.dof.is_some() {
                    c.ger(ct, &a, &a, 1.0);
                    k.ger(kt, &a, &a, 1.0);
                    if on && ct != 0.0 {
                        k.ger(ct * dx, &a, &sp, 1.0);
                    }
                }
            }
        }
        f
    }

    /// The first-order form at t: `A = [[M^-1 C, M^-1 K], [-I, 0]]`, `P = [M^-1 F; 0]`.
    pub fn first_order(&mut self, t: f64, profiles: &[Profile]) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.n;
        let mut c = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        let f = self.assemble(t, profiles, Some((&mut c, &mut k)));
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, 0), (n, n)).copy_from(&(&self.m_inv * &c));
        a.view_mut((0, n), (n, n)).copy_from(&(&self.m_inv * &k));
        for i in 0..n {
            a[(n + i, i)] = -1.0;
        }
        (a, self.forcing_first_order(&f))
    }

    /// `P = [M^-1 F; 0]` of a second-order force.
    pub fn forcing_first_order(&self, f: &DVector<f64>) -> DVector<f64> {
        let n = self.n;
        let mut p = DVector::zeros(2 * n);
        p.rows_mut(0, n).copy_from(&(&self.m_inv * f));
        p
    }

    /// `P(t)` without the harmonic road parts under the wheels `without_harmonics` marks.
    pub fn forcing_masked(&mut self, t: f64, profiles: &[Profile], without_harmonics: &[bool]) -> DVector<f64> {
        let f = self.assemble_masked(t, profiles, None, without_harmonics);
        self.forcing_first_order(&f)
    }

    /// The first-order load `b_j(t) = -[M^-1 a_j; 0]` of wheel j's road input: the road term
    /// of `P(t)` is `b_j(t) (k_j r_j + c_j r_j')` (`a_j = s_j - g_j`, module doc).
    pub fn road_direction(&mut self, j: usize, t: f64) -> DVector<f64> {
        let (n, n_z) = (self.n, self.n_z);
        let (x, _) = self.wheel_x(j, t);
        let mut a = DVector::zeros(n);
        if self.shape(j, x) {
            for i in 0..self.n_buf.len() {
                a[n_z + i] = self.n_buf[i];
            }
        }
        if let Some(d) = self.wheels[j].dof {
            a[d] -= 1.0;
        }
        let mut b = DVector::zeros(2 * n);
        b.rows_mut(0, n).copy_from(&(-(&self.m_inv * a)));
        b
    }

    /// The speed of wheel j if it is constant over `[t0, t1]` (the road's harmonics are then
    /// `exp(i Omega t)` under it), else `None`: the speed inside the step (at its quarter
    /// points, so a start from rest at `t0` counts as moving) with the positions on its line.
    pub fn constant_speed(&self, j: usize, t0: f64, t1: f64) -> Option<f64> {
        let kin = &self.kinematics[self.wheels[j].vehicle];
        let h = t1 - t0;
        let x0 = kin.motion(t0).x;
        let inner = [kin.motion(t0 + 0.25 * h), kin.motion(t0 + 0.75 * h)];
        let v = inner[0].dx;
        let tol = 1e-12 * v.abs().max(1e-300);
        let same = inner.iter().all(|m| (m.dx - v).abs() <= tol && m.ddx == 0.0);
        let on_line = [(0.25, inner[0].x), (0.75, inner[1].x), (1.0, kin.motion(t1).x)]
            .iter()
            .all(|&(f, x)| (x - x0 - v * f * h).abs() <= 1e-12 * (1.0 + x0.abs().max(x.abs())));
        (same && on_line).then_some(v)
    }

    /// `P(t)` alone (no matrices).
    pub fn forcing(&mut self, t: f64, profiles: &[Profile]) -> DVector<f64> {
        let f = self.assemble(t, profiles, None);
        self.forcing_first_order(&f)
    }

    /// What wheel j sees at t for the state `p = [r'; r]`.
    pub fn wheel_view(&mut self, j: usize, t: f64, p: &DVector<f64>, profiles: &[Profile]) -> WheelView {
        let n = self.n;
        let (x, dx) = self.wheel_x(j, t);
        let on = self.shape(j, x);
        let (mut w_b, mut w_dot) = (0.0, 0.0);
        if on {
            for i in 0..self.n_buf.len() {
                let (v, d) = (p[self.n_z + i], p[n + self.n_z + i]);
                w_b += self.n_buf[i] * d;
                w_dot += self.n_buf[i] * v + dx * self.dn_buf[i] * d;
            }
        }
        let w = &self.wheels[j];
        let prof = profiles[w.profile].eval(x);
        let contact_force = match w.dof {
            Some(d) => w.static_load + w.tyre_stiffness * (prof[0] + w_b - p[n + d]) + w.tyre_damping * (prof[1] * dx + w_dot - p[d]),
            None => w.static_load,
        };
        WheelView { x, r: prof[0], w: w_b, contact_force }
    }
}
