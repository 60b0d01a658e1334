//! The FE bridge's Newmark step in the coordinates of all its (K, M) eigenvectors: the
//! same step as [`super::NewmarkCarrier`] on the FE DOFs, to round-off, at a fraction of
//! the work on small decks.
//!
//! With `K Phi = M Phi Lambda`, `Phi^T M Phi = I` (all `n` modes, dense) and Rayleigh damping
//! `C = a0 M + a1 K` (every FE beam here; none is the case `a0 = a1 = 0`), `y = Phi q`
//! diagonalises M, C and K, and Newmark is linear, so Newmark on the `n` modal coordinates
//! *is* the FE Newmark step: the effective matrix is `D = diag(1 + gamma dt c_k + beta dt^2
//! w_k^2)` (`c_k = a0 + a1 w_k^2`), the free accelerations `x0_k = -(c_k v~_k + w_k^2 q~_k) /
//! D_k`, and `A^-1 = Phi D^-1 Phi^T`. Per step:
//!
//! - modal predictors and `x0`: O(n), no factor, no band product;
//! - each wheel's element DOFs `p_1..p_4` read `x0` through four rows of `Phi` (4 n
//!   multiply-adds a wheel); the contact columns `A^-1 N_i` at those DOFs are entries of the
//!   dense `A^-1` (16 products a pair of wheels, no solve ever, not even on a new element);
//! - the solved forces go back as `a = x0 - D^-1 Phi^T sum_i N_i R_i` (4 n a wheel) and the
//!   modal correctors (O(n)).
//!
//! The physical displacement, velocity and acceleration at each wheel's element DOFs (which the
//! contact needs: `N.y~`, `N'.v~`, ...) are **tracked** rather than read through `Phi` every
//! step: `a[p] = x0[p] - sum_i (A^-1 N_i)[p] R_i` is exact from the quantities above, and `y[p]`,
//! `v[p]` follow by the Newmark correctors on those four values. On entering an element a
//! wheel reads `y, v, a` at its new DOFs from the modal state (12 rows, once per element).
//! The tracked values are the same Newmark sums as the modal ones (they differ at round-off,
//! which adds up like the sums themselves, never grows).
//!
//! Decisions:
//! - **When** (one rule, [`use_spectral`]): FE bending decks (4-entry shapes) with at most
//!   [`SPECTRAL_MAX_DOF`] free DOFs, run by Newmark (in memory or streamed and checkpointed
//!   alike: [`RunState`] below); `bridge.structure_step` forces
//!   either path (`banded`, `spectral`; forcing `spectral` where it does not apply is refused
//!   naming the reason). The banded carrier keeps: decks with torsion (6-entry shapes),
//!   larger decks (dense `Phi` costs `n^2` memory and the per-wheel rows `O(n)` against the
//!   banded step's `O(b n)`), energy outputs and every-node
//!   histories (the recorder reads them from physical coordinates).
//! - The recorder reads the modal state through [`SpectralModes`] (`RecordedCarrier::modes`):
//!   its output functionals become dense modal rows once, and the deck-peak scan is bounded
//!   mode by mode before any node is evaluated (`record/modal_readout.rs`).
//! - The modes come from the dense modal analysis (`eigen::lowest_modes`, every mode checked
//!   to round-off), once at preparation, shared by every run.
//! - Nothing here allocates after construction.

use std::sync::Arc;

use crate::contact::{Carrier, ContactPoint};
use crate::error::{CoreError, Result};
use crate::integrate::Newmark;

use super::fe::FeBeam;
use super::newmark_carrier::ContactWeights;
use super::{ShapeVec, Structure};

/// Largest free-DOF count for which `structure_step = "auto"` takes the spectral step
/// (measured, README_BENCH.md 2026-12-17 "spectral structure step").
pub const SPECTRAL_MAX_DOF: usize = 40;

/// Rows of a wheel's element (a bending FE shape has at most 4 entries).
const R: usize = 4;

/// Which structure step a bridge run uses (`bridge.structure_step`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StructureStep {
    /// The spectral step where it applies and pays (see [`use_spectral`]), else the banded one.
    #[default]
    Auto,
    /// Newmark on the FE DOFs with the banded factor (`NewmarkCarrier`).
    Banded,
    /// Newmark on all modal coordinates (`SpectralCarrier`); refused where it does not apply.
    Spectral,
}

impl StructureStep {
    pub fn is_auto(&self) -> bool {
        *self == StructureStep::Auto
    }
}

/// Why the spectral step does not apply to a run (`None`: it applies).
fn not_applicable(fe: &FeBeam, energy: bool, all_nodes: bool) -> Option<&'static str> {
    if fe.layout().torsion || fe.max_nnz() > R {
        Some("is for beams in bending alone (this beam has torsion properties)")
    } else if energy {
        Some("does not record the energy terms (outputs.energy)")
    } else if all_nodes {
        Some("does not record every node (outputs.all_nodes)")
    } else {
        None
    }
}

/// The one rule choosing the structure step of an FE bridge run: `Ok(true)` for the spectral
/// step. `Auto` takes it where it applies and the deck has at most [`SPECTRAL_MAX_DOF`] free
/// DOFs; `Spectral` where it applies (else a `ConfigError` on `bridge.structure_step`).
pub fn use_spectral(choice: StructureStep, fe: &FeBeam, energy: bool, all_nodes: bool) -> Result<bool> {
    let why = not_applicable(fe, energy, all_nodes);
    match choice {
        StructureStep::Banded => Ok(false),
        StructureStep::Auto => Ok(why.is_none() && fe.n_free() <= SPECTRAL_MAX_DOF),
        StructureStep::Spectral => match why {
            None => Ok(true),
            Some(rule) => Err(CoreError::config("bridge.structure_step", "spectral", format!("the spectral structure step {rule}"))),
        },
    }
}

/// All modes of an FE deck with the Newmark constants of one time step (prepared once).
#[derive(Debug, Clone)]
pub struct SpectralModes {
    n: usize,
    /// `Phi`, row-major by physical DOF: `phi[i * n + k] = Phi[i, k]` [1/sqrt(kg)].
    phi: Vec<f64>,
    /// `A^-1 = Phi D^-1 Phi^T`, row-major `n x n` [1/kg].
    a_inv: Vec<f64>,
    /// `x0_k = alpha_k q~_k + beta_k v~_k` [1/s^2], [1/s].
    alpha: Vec<f64>,
    beta: Vec<f64>,
    /// `1 / D_k` [-].
    d_inv: Vec<f64>,
    /// `sum_ik Phi[i, k]^2`: bounds the physical `|a|^2` by `|a_modal|^2` times it.
    phi_frobenius2: f64,
}

impl SpectralModes {
    /// The modes of `fe`'s assembled M and K and the step constants of `newmark`.
    pub fn new(fe: &FeBeam, newmark: &Newmark) -> Result<SpectralModes> {
        let n = fe.n_free();
        let (w2, phi) = super::eigen::lowest_modes(fe, n, true)?;
        let (a0, a1) = fe.rayleigh_coefficients();
        let (g, b) = (newmark.c_coef(), newmark.k_coef());
        let (mut alpha, mut beta, mut d_inv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let c = a0 + a1 * w2[i];
            let d = 1.0 + g * c + b * w2[i];
            d_inv[i] = 1.0 / d;
            alpha[i] = -w2[i] / d;
            beta[i] = -c / d;
        }
        let rows: Vec<f64> = (0..n * n).map(|ik| phi[(ik / n, ik % n)]).collect();
        let mut a_inv = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a_inv[i * n + j] = (0..n).map(|k| rows[i * n + k] * d_inv[k] * rows[j * n + k]).sum();
            }
        }
        let phi_frobenius2 = rows.iter().map(|x| x * x).sum();
        Ok(SpectralModes { n, phi: rows, a_inv, alpha, beta, d_inv, phi_frobenius2 })
    }

    pub fn n(&self) -> usize {
        self.n
    }
    /// Row `i` of `Phi` (physical DOF `i` in every mode).
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.phi[i * self.n..(i + 1) * self.n]
    }
    /// `sum_t c_t Phi[i_t, :]`: a linear functional of the physical DOFs as a modal row.
    pub fn modal_row(&self, terms: &[(usize, f64)]) -> Vec<f64> {
        let mut r = vec![0.0; self.n];
        for &(i, c) in terms {
            r.iter_mut().zip(self.row(i)).for_each(|(r, p)| *r += c * p);
        }
        r
    }
}

use crate::linalg::lanes::{add_combination4, dots4, newmark_predict};

/// One wheel's state on the spectral side.
#[derive(Debug, Clone)]
struct Wheel {
    shape: ShapeVec,
    /// The element's DOFs (padded with the first at zero weight) and whether `y, v, a` hold
    /// their values (false off the deck, and until the first element is entered).
    key: [usize; R],
    key_len: usize,
    tracked: bool,
    /// Shape values padded to `R` (zero beyond `shape.len`), and `h` (`newmark_carrier.rs`).
    n: [f64; R],
    h: [f64; R],
    /// Physical displacement, velocity, acceleration at `key` (tracked), their predictors, and
    /// `x0` there.
    y: [f64; R],
    v: [f64; R],
    a: [f64; R],
    yp: [f64; R],
    vp: [f64; R],
    x0: [f64; R],
}

/// The spectral Newmark step of an FE deck as a carrier of the contact seam (module doc).
pub struct SpectralCarrier<'s> {
    structure: &'s FeBeam,
    modes: Arc<SpectralModes>,
    newmark: Newmark,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    q_pred: Vec<f64>,
    v_pred: Vec<f64>,
    x0: Vec<f64>,
    /// `sum_i D^-1 Phi^T N_i R_i` accumulated in `advance`.
    feedback: Vec<f64>,
    wheels: Vec<Wheel>,
    /// `(A^-1 N_i)` at wheel `j`'s DOFs: `g[(j * n_c + i) * R + r]`.
    g: Vec<f64>,
    fc: Vec<f64>,
    hc: Vec<f64>,
    convective: bool,
}

impl<'s> SpectralCarrier<'s> {
    /// `modes` of `structure` for this run's Newmark constants; `n_contacts`: the run's
    /// contacts. The deck starts undeformed and at rest.
    pub fn new(structure: &'s FeBeam, modes: Arc<SpectralModes>, newmark: Newmark, n_contacts: usize) -> Self {
        let n = modes.n();
        let wheel = Wheel {
            shape: ShapeVec::with_capacity(structure.max_nnz()),
            key: [0; R],
            key_len: 0,
            tracked: false,
            n: [0.0; R],
            h: [0.0; R],
            y: [0.0; R],
            v: [0.0; R],
            a: [0.0; R],
            yp: [0.0; R],
            vp: [0.0; R],
            x0: [0.0; R],
        };
        SpectralCarrier {
            structure,
            modes,
            newmark,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
            q_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            x0: vec![0.0; n],
            feedback: vec![0.0; n],
            wheels: vec![wheel; n_contacts],
            g: vec![0.0; n_contacts * n_contacts * R],
            fc: vec![0.0; n_contacts],
            hc: vec![0.0; n_contacts * n_contacts],
            convective: true,
        }
    }

    /// See [`super::NewmarkCarrier::set_convective_terms`].
    pub fn set_convective_terms(&mut self, on: bool) {
        self.convective = on;
    }
    pub fn modes(&self) -> &SpectralModes {
        &self.modes
    }
    /// Modal displacement, velocity and acceleration (`y = Phi q`).
    pub fn displacement(&self) -> &[f64] {
        &self.q
    }
    pub fn velocity(&self) -> &[f64] {
        &self.qd
    }
    pub fn acceleration(&self) -> &[f64] {
        &self.qdd
    }
    /// Shape vector (physical FE DOFs) under contact `j` as the last step used it.
    pub fn shape_under(&self, j: usize) -> &ShapeVec {
        &self.wheels[j].shape
    }
    /// Locate the contacts at `points` without stepping (the state at t = 0).
    pub fn locate(&mut self, points: &[ContactPoint]) {
        for (w, pt) in self.wheels.iter_mut().zip(points) {
            self.structure.shape_at(pt.x, pt.y, &mut w.shape);
        }
    }

    /// Read `y, v, a` at wheel `w`'s (new) element DOFs from the modal state.
    fn track(modes: &SpectralModes, w: &mut Wheel, q: &[f64], qd: &[f64], qdd: &[f64]) {
        let sh = &w.shape;
        w.key_len = sh.len;
        for r in 0..R {
            w.key[r] = if r < sh.len { sh.idx[r] } else { sh.idx[0] };
        }
        let rows = [modes.row(w.key[0]), modes.row(w.key[1]), modes.row(w.key[2]), modes.row(w.key[3])];
        (w.y, w.v, w.a) = (dots4(rows, q), dots4(rows, qd), dots4(rows, qdd));
        w.tracked = true;
    }
}

impl Carrier for SpectralCarrier<'_> {
    // Out of line (one call a step): the main job measured 107.0 M instructions this way.
    #[inline(never)]
    fn predict(&mut self, points: &[ContactPoint]) {
        let p = self.newmark;
        let modes = &*self.modes;
        let n = modes.n;
        // dt^2 (1/2 - beta) and dt (1 - gamma), as `Newmark::predict` forms them.
        let (cq, cv) = (p.dt * p.dt * (0.5 - p.beta), p.dt * (1.0 - p.gamma));
        newmark_predict((&self.q, &self.qd, &self.qdd), (p.dt, cq, cv), (&modes.alpha, &modes.beta), (&mut self.q_pred, &mut self.v_pred, &mut self.x0));
        let (g, b) = (p.c_coef(), p.k_coef());
        for (w, pt) in self.wheels.iter_mut().zip(points) {
            self.structure.shape_at(pt.x, pt.y, &mut w.shape);
            let len = w.shape.len;
            if len == 0 {
                w.tracked = false;
                continue;
            }
            if !w.tracked || w.key_len != len || (0..len).any(|r| w.key[r] != w.shape.idx[r]) {
                Self::track(modes, w, &self.q, &self.qd, &self.qdd);
            }
            let sh = &w.shape;
            for r in 0..R {
                (w.yp[r], w.vp[r]) = p.predict(w.y[r], w.v[r], w.a[r]);
            }
            w.x0 = dots4([modes.row(w.key[0]), modes.row(w.key[1]), modes.row(w.key[2]), modes.row(w.key[3])], &self.x0);
            let cw = ContactWeights::new(pt, self.convective);
            for r in 0..R {
                let (nr, n1, n2) = if r < sh.len { (sh.n[r], sh.dn[r], sh.ddn[r]) } else { (0.0, 0.0, 0.0) };
                w.n[r] = nr;
                w.h[r] = cw.h_entry(g, b, nr, n1, n2);
            }
        }
        // Contact columns at the wheels' DOFs (entries of A^-1), the free response and `Hc`.
        let n_c = self.wheels.len();
        for j in 0..n_c {
            let wj = &self.wheels[j];
            if wj.shape.len == 0 {
                self.fc[j] = 0.0;
                continue;
            }
            let sh = &wj.shape;
            let cw = ContactWeights::new(&points[j], self.convective);
            let [mut u, mut u1, mut u2, mut uv, mut uv1, mut load] = [0.0; 6];
            for r in 0..sh.len {
                u += sh.n[r] * wj.yp[r];
                u1 += sh.dn[r] * wj.yp[r];
                u2 += sh.ddn[r] * wj.yp[r];
                uv += sh.n[r] * wj.vp[r];
                uv1 += sh.dn[r] * wj.vp[r];
            }
            for r in 0..R {
                load += wj.h[r] * wj.x0[r];
            }
            self.fc[j] = cw.free([u, u1, u2, uv, uv1]) + load;
            // The rows of A^-1 at wheel j's DOFs, and wheel i's entries of them.
            let arow = |r: usize| &modes.a_inv[wj.key[r] * n..(wj.key[r] + 1) * n];
            let rows = [arow(0), arow(1), arow(2), arow(3)];
            for i in 0..n_c {
                let wi = &self.wheels[i];
                let gji = &mut self.g[(j * n_c + i) * R..(j * n_c + i + 1) * R];
                if wi.shape.len == 0 {
                    gji.fill(0.0);
                    self.hc[j * n_c + i] = 0.0;
                    continue;
                }
                let (key, ni) = (wi.key, wi.n);
                let mut hg = 0.0;
                for r in 0..R {
                    let row = rows[r];
                    let s = row[key[0]] * ni[0] + row[key[1]] * ni[1] + row[key[2]] * ni[2] + row[key[3]] * ni[3];
                    gji[r] = s;
                    hg += wj.h[r] * s;
                }
                self.hc[j * n_c + i] = -hg;
            }
        }
    }

    #[inline]
    fn carries(&self, j: usize) -> bool {
        self.wheels[j].shape.len > 0
    }

    fn weighted_free(&self) -> &[f64] {
        &self.fc
    }

    fn weighted_compliance(&self) -> &[f64] {
        &self.hc
    }

    #[inline(never)]
    fn advance(&mut self, forces: &[f64]) {
        let p = self.newmark;
        let (kb, kg) = (p.k_coef(), p.c_coef());
        let modes = &*self.modes;
        let n = modes.n;
        let n_c = self.wheels.len();
        // Tracked physical values at each wheel's DOFs: a = x0 - sum_i (A^-1 N_i) R_i.
        for j in 0..n_c {
            if self.wheels[j].shape.len == 0 {
                continue;
            }
            let mut a = self.wheels[j].x0;
            for (i, &f) in forces.iter().enumerate() {
                if self.wheels[i].shape.len == 0 {
                    continue;
                }
                let gji = &self.g[(j * n_c + i) * R..(j * n_c + i + 1) * R];
                for r in 0..R {
                    a[r] -= gji[r] * f;
                }
            }
            let w = &mut self.wheels[j];
            for r in 0..R {
                w.a[r] = a[r];
                (w.y[r], w.v[r]) = (w.yp[r] + kb * a[r], w.vp[r] + kg * a[r]);
            }
        }
        // Modal: a = x0 - D^-1 Phi^T sum_i N_i R_i, then the correctors.
        let fb = &mut self.feedback[..n];
        fb.fill(0.0);
        for (w, &f) in self.wheels.iter().zip(forces) {
            if w.shape.len == 0 {
                continue;
            }
            let c = [w.n[0] * f, w.n[1] * f, w.n[2] * f, w.n[3] * f];
            add_combination4(fb, c, [modes.row(w.key[0]), modes.row(w.key[1]), modes.row(w.key[2]), modes.row(w.key[3])]);
        }
        let (qp, vp, x0, di) = (&self.q_pred[..n], &self.v_pred[..n], &self.x0[..n], &modes.d_inv[..n]);
        let (q, qd, qdd) = (&mut self.q[..n], &mut self.qd[..n], &mut self.qdd[..n]);
        for k in 0..n {
            let a = x0[k] - di[k] * fb[k];
            qdd[k] = a;
            q[k] = qp[k] + kb * a;
            qd[k] = vp[k] + kg * a;
        }
    }

    fn response_under(&self, j: usize) -> (f64, f64) {
        let w = &self.wheels[j];
        let sh = &w.shape;
        let (mut u, mut u1) = (0.0, 0.0);
        for r in 0..sh.len {
            u += sh.n[r] * w.y[r];
            u1 += sh.dn[r] * w.y[r];
        }
        (u, u1)
    }

    fn carried_span(&self) -> (f64, f64) {
        // `Structure::length`: wheels at 0 <= x <= length are on the deck.
        (0.0, self.structure.length())
    }

    fn is_finite(&self) -> bool {
        // |a_physical|^2 <= |Phi|_F^2 |a_modal|^2: the banded carrier's bound on the former.
        crate::linalg::sum_of_squares(&self.qdd) * self.modes.phi_frobenius2 <= 1e24
    }
}

use crate::checkpoint::RunState;

impl RunState for SpectralCarrier<'_> {
    /// The modal state and its predictors, and each wheel's tracked element values.
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"SPEC");
        for v in [&self.q, &self.qd, &self.qdd, &self.q_pred, &self.v_pred] {
            w.f64s(v);
        }
        w.bool(self.convective);
        w.usize(self.wheels.len());
        for wh in &self.wheels {
            w.bool(wh.tracked);
            w.usize(wh.key_len);
            w.usizes(&wh.key);
            for v in [&wh.y, &wh.v, &wh.a] {
                w.f64s(v);
            }
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> Result<()> {
        r.tag(b"SPEC")?;
        for (name, v) in [
            ("modal q", &mut self.q),
            ("modal q'", &mut self.qd),
            ("modal q''", &mut self.qdd),
            ("modal predictor", &mut self.q_pred),
            ("modal predictor'", &mut self.v_pred),
        ] {
            r.f64s_into(name, v)?;
        }
        self.convective = r.bool()?;
        r.len_of("spectral wheels", self.wheels.len())?;
        let n = self.modes.n();
        for wh in &mut self.wheels {
            wh.tracked = r.bool()?;
            wh.key_len = r.usize()?;
            r.usizes_into("wheel element DOFs", &mut wh.key)?;
            if wh.key_len > R || wh.key.iter().any(|&i| i >= n.max(1)) {
                return Err(crate::checkpoint::resume_error(wh.key_len, "corrupt checkpoint: a wheel's element DOFs are beyond the deck's"));
            }
            r.f64s_into("wheel y", &mut wh.y)?;
            r.f64s_into("wheel y'", &mut wh.v)?;
            r.f64s_into("wheel y''", &mut wh.a)?;
        }
        Ok(())
    }
}
