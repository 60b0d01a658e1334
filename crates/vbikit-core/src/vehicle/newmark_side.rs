//! One vehicle as its own block of the coupled step ([`VehicleSide`]), integrated by Newmark.
//!
//! With DOFs `z` measured from the static equilibrium on a rigid flat road, the vehicle obeys
//! `M z'' + C z' + K z = sum_j e_dj (R_j - W_j)`. Newmark's effective matrix
//! `A_v = M + gamma dt C + beta dt^2 K` is constant, so with predictors `z~`, `z~'`:
//!
//! ```text
//! z'' = u + A_v^-1 E R,    u = -A_v^-1 (C z~' + K z~) - A_v^-1 E W
//! z_dj  = z~_dj  + beta dt^2 z''_dj,      z_dj' = z~_dj' + gamma dt z''_dj
//! vc_j = k_j z~_dj + c_j z~_dj' + s_j u_dj,   Gc_ji = s_j A_v^-1[d_j, d_i],   s_j = k_j beta dt^2 + c_j gamma dt
//! ```
//!
//! Decisions:
//! - `A_v^-1`, `A_v^-1 C`, `A_v^-1 K` and `A_v^-1 E W` are formed once (a vehicle has a few
//!   DOFs; a dense inverse is the cheapest exact form, and it is checked for singularity).
//!   The free acceleration is `n` row dot products over contiguous storage (at `n = 4`
//!   nalgebra's dynamic gemv costs more than the arithmetic).
//! - Up to [`FIXED_MAX_DOF`] DOFs the predictor and corrector run with the DOF count a const
//!   generic (one match a call): unrolled, no index checks, the same operations in the same
//!   order as the general loops (the same bits); a half car's predictor measured 0.41 k
//!   instructions a step before, 0.26 k after.
//! - `Gc` is constant for the run and formed once.
//! - Wheels without a DOF (moving force, moving mass) have `k = c = 0`: no vehicle response.

use nalgebra::DMatrix;

use crate::contact::VehicleSide;
use crate::error::{CoreError, Result};
use crate::integrate::Newmark;
use crate::linalg::sum_of_squares;
use crate::vehicle::Vehicle;

/// A wheel as the vehicle block sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelBase {
    /// The vehicle DOF the tyre acts on (index into this vehicle's DOFs), if any.
    pub dof: Option<usize>,
    /// Tyre stiffness [N/m] and damping [N s/m] (zero without a DOF).
    pub stiffness: f64,
    pub damping: f64,
    /// Static wheel load W_j [N].
    pub static_load: f64,
}

/// A linear vehicle with constant matrices, stepped by Newmark (see the module doc).
#[derive(Debug, Clone)]
pub struct NewmarkVehicle {
    n: usize,
    newmark: Newmark,
    wheels: Vec<WheelBase>,
    /// `A_v^-1` column-major (`n x n`).
    a_inv: Vec<f64>,
    /// `[A_v^-1 C | A_v^-1 K]` row-major (`n x 2n`: a row is one dot product).
    a_inv_ck_rows: Vec<f64>,
    /// `A_v^-1 E W`.
    a_inv_ew: Vec<f64>,
    /// `s_j` per wheel.
    s: Vec<f64>,
    gc: Vec<f64>,
    // State.
    z: Vec<f64>,
    zd: Vec<f64>,
    zdd: Vec<f64>,
    // Work.
    z_pred: Vec<f64>,
    zv_pred: Vec<f64>,
    u: Vec<f64>,
    vc: Vec<f64>,
}

impl NewmarkVehicle {
    /// `mass`, `damping`, `stiffness`: the suspension matrices (tyres excluded); `z0`: the
    /// initial displacement from static equilibrium (at rest). `field` names the vehicle in
    /// errors.
    pub fn new(
        mass: &DMatrix<f64>,
        damping: &DMatrix<f64>,
        stiffness: &DMatrix<f64>,
        wheels: Vec<WheelBase>,
        z0: &[f64],
        newmark: Newmark,
        field: &str,
    ) -> Result<Self> {
        let n = mass.nrows();
        let a = mass + damping * newmark.c_coef() + stiffness * newmark.k_coef();
        let a_inv = if n > 0 {
            a.try_inverse()
                .ok_or_else(|| CoreError::config(format!("{field}.mass"), "matrix", "vehicle effective matrix M + dt gamma C + dt^2 beta K is singular"))?
        } else {
            DMatrix::zeros(0, 0)
        };
        let (a_inv_c, a_inv_k) = (&a_inv * damping, &a_inv * stiffness);
        let mut a_inv_ck_rows = Vec::with_capacity(2 * n * n);
        for i in 0..n {
            a_inv_ck_rows.extend((0..n).map(|k| a_inv_c[(i, k)]));
            a_inv_ck_rows.extend((0..n).map(|k| a_inv_k[(i, k)]));
        }
        let mut a_inv_ew = vec![0.0; n];
        for w in &wheels {
            if let Some(d) = w.dof {
                for (i, v) in a_inv_ew.iter_mut().enumerate() {
                    *v += a_inv[(i, d)] * w.static_load;
                }
            }
        }
        let s: Vec<f64> = wheels.iter().map(|w| if w.dof.is_some() { w.stiffness * newmark.k_coef() + w.damping * newmark.c_coef() } else { 0.0 }).collect();
        let n_w = wheels.len();
        let mut gc = vec![0.0; n_w * n_w];
        for (j, wj) in wheels.iter().enumerate() {
            for (i, wi) in wheels.iter().enumerate() {
                if let (Some(dj), Some(di)) = (wj.dof, wi.dof) {
                    gc[j * n_w + i] = s[j] * a_inv[(dj, di)];
                }
            }
        }
        assert!(z0.len() == n, "z0 has {} values for {n} DOFs", z0.len());
        Ok(NewmarkVehicle {
            n,
            newmark,
            wheels,
            a_inv: a_inv.as_slice().to_vec(),
            a_inv_ck_rows,
            a_inv_ew,
            s,
            gc,
            z: z0.to_vec(),
            zd: vec![0.0; n],
            zdd: vec![0.0; n],
            z_pred: vec![0.0; n],
            zv_pred: vec![0.0; n],
            u: vec![0.0; n],
            vc: vec![0.0; n_w],
        })
    }

    /// The block of a built vehicle with its static wheel loads `loads` (one per wheel).
    pub fn from_vehicle(v: &Vehicle, loads: &[f64], z0: &[f64], newmark: Newmark, field: &str) -> Result<Self> {
        let wheels = v
            .wheels
            .iter()
            .zip(loads)
            .map(|(w, &static_load)| match w.dof {
                // A nonlinear Hertz wheel is weighted by 1: its `vc`, `Gc` rows are the wheel
                // DOF's free displacement and compliance (see `coupling/hertz.rs`).
                Some(_) if !w.contact.is_linear() => WheelBase { dof: w.dof, stiffness: 1.0, damping: 0.0, static_load },
                Some(_) => WheelBase { dof: w.dof, stiffness: w.tyre_stiffness, damping: w.tyre_damping, static_load },
                None => WheelBase { dof: None, stiffness: 0.0, damping: 0.0, static_load },
            })
            .collect();
        Self::new(&v.mass, &v.damping, &v.stiffness, wheels, z0, newmark, field)
    }

    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.n
    }
    /// Displacement [m, rad], velocity and acceleration of the DOFs from static equilibrium.
    pub fn displacement(&self) -> &[f64] {
        &self.z
    }
    pub fn velocity(&self) -> &[f64] {
        &self.zd
    }
    pub fn acceleration(&self) -> &[f64] {
        &self.zdd
    }
    pub fn wheels(&self) -> &[WheelBase] {
        &self.wheels
    }
}

impl NewmarkVehicle {
    /// The predictor for any number of DOFs (more than [`FIXED_MAX_DOF`]).
    fn predict_general(&mut self) {
        let n = self.n;
        if n == 0 {
            return;
        }
        let p = self.newmark;
        {
            // Slices of length `n` first: one bounds check each, not one per entry and field.
            let (z, zd, zdd) = (&self.z[..n], &self.zd[..n], &self.zdd[..n]);
            let (zp, zvp) = (&mut self.z_pred[..n], &mut self.zv_pred[..n]);
            for i in 0..n {
                (zp[i], zvp[i]) = p.predict(z[i], zd[i], zdd[i]);
            }
        }
        let (zv, zp) = (&self.zv_pred[..n], &self.z_pred[..n]);
        for ((ui, row), ew) in self.u.iter_mut().zip(self.a_inv_ck_rows.chunks_exact(2 * n)).zip(&self.a_inv_ew) {
            let (rc, rk) = row.split_at(n);
            let mut acc = 0.0;
            for k in 0..n {
                acc += rc[k] * zv[k] + rk[k] * zp[k];
            }
            *ui = -acc - ew;
        }
        for ((vc, w), s) in self.vc.iter_mut().zip(&self.wheels).zip(&self.s) {
            *vc = match w.dof {
                Some(d) => w.stiffness * self.z_pred[d] + w.damping * self.zv_pred[d] + s * self.u[d],
                None => 0.0,
            };
        }
    }

    /// The corrector for any number of DOFs (more than [`FIXED_MAX_DOF`]).
    fn advance_general(&mut self, forces: &[f64]) {
        let n = self.n;
        if n == 0 {
            return;
        }
        self.zdd.copy_from_slice(&self.u);
        for (w, &r) in self.wheels.iter().zip(forces) {
            if let Some(d) = w.dof {
                self.zdd.iter_mut().zip(&self.a_inv[d * n..(d + 1) * n]).for_each(|(a, g)| *a += g * r);
            }
        }
        let p = self.newmark;
        let (zp, zvp, zdd) = (&self.z_pred[..n], &self.zv_pred[..n], &self.zdd[..n]);
        let (z, zd) = (&mut self.z[..n], &mut self.zd[..n]);
        for i in 0..n {
            (z[i], zd[i]) = p.correct(zp[i], zvp[i], zdd[i]);
        }
    }
}

/// Largest number of DOFs whose predictor and corrector run on fixed-size arrays (a quarter
/// car has 2, a half car 4, a full car 7, the library's trucks up to 12).
pub const FIXED_MAX_DOF: usize = 12;

/// `$fixed` with the DOF count as a const generic when it is at most [`FIXED_MAX_DOF`],
/// else `$general`: one match a call, so the loops below unroll with no index checks.
macro_rules! fixed_or_general {
    ($n:expr, $s:ident.$fixed:ident($($arg:expr),*), $general:expr) => {
        match $n {
            1 => $s.$fixed::<1>($($arg),*),
            2 => $s.$fixed::<2>($($arg),*),
            3 => $s.$fixed::<3>($($arg),*),
            4 => $s.$fixed::<4>($($arg),*),
            5 => $s.$fixed::<5>($($arg),*),
            6 => $s.$fixed::<6>($($arg),*),
            7 => $s.$fixed::<7>($($arg),*),
            8 => $s.$fixed::<8>($($arg),*),
            9 => $s.$fixed::<9>($($arg),*),
            10 => $s.$fixed::<10>($($arg),*),
            11 => $s.$fixed::<11>($($arg),*),
            12 => $s.$fixed::<12>($($arg),*),
            _ => $general,
        }
    };
}

/// The first `N` entries of `v` as an array (`v` holds `n = N` of them).
#[inline(always)]
fn first<const N: usize>(v: &[f64]) -> &[f64; N] {
    v.first_chunk().unwrap_or_else(|| unreachable!("a vehicle vector holds one entry per DOF"))
}
#[inline(always)]
fn first_mut<const N: usize>(v: &mut [f64]) -> &mut [f64; N] {
    v.first_chunk_mut().unwrap_or_else(|| unreachable!("a vehicle vector holds one entry per DOF"))
}

impl NewmarkVehicle {
    /// [`Self::predict_general`] with `n = N` known at compile time: the same operations in
    /// the same order (the same bits), unrolled.
    #[inline(always)]
    fn predict_fixed<const N: usize>(&mut self) {
        let p = self.newmark;
        let (z, zd, zdd) = (first::<N>(&self.z), first::<N>(&self.zd), first::<N>(&self.zdd));
        let (mut zp, mut zv) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            (zp[i], zv[i]) = p.predict(z[i], zd[i], zdd[i]);
        }
        // Rows of `[A_v^-1 C | A_v^-1 K]`: row i is chunks 2i (C) and 2i + 1 (K).
        let rows = &self.a_inv_ck_rows.as_chunks::<N>().0[..2 * N];
        let ew = first::<N>(&self.a_inv_ew);
        let mut u = [0.0; N];
        for i in 0..N {
            let (rc, rk) = (&rows[2 * i], &rows[2 * i + 1]);
            let mut acc = 0.0;
            for k in 0..N {
                acc += rc[k] * zv[k] + rk[k] * zp[k];
            }
            u[i] = -acc - ew[i];
        }
        *first_mut::<N>(&mut self.z_pred) = zp;
        *first_mut::<N>(&mut self.zv_pred) = zv;
        *first_mut::<N>(&mut self.u) = u;
        for ((vc, w), s) in self.vc.iter_mut().zip(&self.wheels).zip(&self.s) {
            *vc = match w.dof {
                Some(d) => w.stiffness * zp[d] + w.damping * zv[d] + s * u[d],
                None => 0.0,
            };
        }
    }

    /// [`Self::advance_general`] with `n = N` known at compile time (the same bits).
    #[inline(always)]
    fn advance_fixed<const N: usize>(&mut self, forces: &[f64]) {
        let mut a = *first::<N>(&self.u);
        // `A_v^-1` column-major: column d is chunk d.
        let cols = &self.a_inv.as_chunks::<N>().0[..N];
        for (w, &r) in self.wheels.iter().zip(forces) {
            if let Some(d) = w.dof {
                let g = &cols[d];
                for i in 0..N {
                    a[i] += g[i] * r;
                }
            }
        }
        let p = self.newmark;
        let (zp, zvp) = (first::<N>(&self.z_pred), first::<N>(&self.zv_pred));
        let (mut z, mut zd) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            (z[i], zd[i]) = p.correct(zp[i], zvp[i], a[i]);
        }
        *first_mut::<N>(&mut self.zdd) = a;
        *first_mut::<N>(&mut self.z) = z;
        *first_mut::<N>(&mut self.zd) = zd;
    }
}

impl VehicleSide for NewmarkVehicle {
    fn n_wheels(&self) -> usize {
        self.wheels.len()
    }

    #[inline]
    fn predict(&mut self) {
        fixed_or_general!(self.n, self.predict_fixed(), self.predict_general())
    }

    fn weighted_free(&self) -> &[f64] {
        &self.vc
    }

    fn weighted_compliance(&self) -> &[f64] {
        &self.gc
    }

    #[inline]
    fn advance(&mut self, forces: &[f64]) {
        fixed_or_general!(self.n, self.advance_fixed(forces), self.advance_general(forces))
    }

    fn is_finite(&self) -> bool {
        sum_of_squares(&self.zdd) <= 1e24
    }
}

impl crate::checkpoint::RunState for NewmarkVehicle {
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"VEHI");
        for v in [&self.z, &self.zd, &self.zdd, &self.z_pred, &self.zv_pred, &self.u, &self.vc] {
            w.f64s(v);
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"VEHI")?;
        for (name, v) in [
            ("vehicle z", &mut self.z),
            ("vehicle z'", &mut self.zd),
            ("vehicle z''", &mut self.zdd),
            ("vehicle predictor", &mut self.z_pred),
            ("vehicle predictor'", &mut self.zv_pred),
            ("vehicle free acceleration", &mut self.u),
            ("vehicle vc", &mut self.vc),
        ] {
            r.f64s_into(name, v)?;
        }
        Ok(())
    }
}
