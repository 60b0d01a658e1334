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
//!   multiply-adds a wheel); the contact columns `A^-1 N_i` at those DOFs are a 4 x 4 block
//!   of the dense `A^-1` times `n_i` (16 products a pair of wheels, no solve ever, not even
//!   on a new element);
//! - the solved forces go back as `a = x0 - D^-1 Phi^T sum_i N_i R_i` (4 n a wheel) and the
//!   modal correctors (O(n)).
//!
//! **One pass over the modes a step.** The step's predictors depend only on the state the
//! previous step closed with, so `advance` closes the step and opens the next in one pass
//! (`linalg::lanes::correct_predict`): feedback, correctors, the next predictors and `x0`,
//! and each wheel's four rows times that `x0`, the rows read once for both uses. `predict`
//! then uses those four values for a wheel still in the same element (almost every step;
//! a wheel on a new element, or after a restore, reads them again). The pass is fixed-size
//! in the number of wheels on the deck (1 to 4, const generic; more take the separate
//! passes), AVX where present and SSE2 elsewhere on x86_64 (four entries at a time; the
//! entries run three times, feedback and `a`, correctors and predictors, row dots, so each
//! loop's constants and pointers stay in registers), every variant the same operations in
//! the same order per entry and the row dots in the four-lane order of `linalg/lanes.rs`
//! (the order every modal sum of the carrier and the recorder follows, `dots4` included):
//! the same bits on every machine.
//!
//! `predict` and `advance` are compiled for AVX where the CPU has it (a run-time test a call;
//! no FMA and no reassociation, so the same bits as the baseline build): the three-operand
//! forms drop most register copies of the per-wheel scalar work. Both are generic over the
//! register form (`lanes::Quad`: AVX, SSE2, scalar lanes): a wheel pair's `A^-1` block times
//! `n_i` is one register of four entries, a wheel's six free-response sums are formed four
//! at a time (products side by side, transposed, then the same adds in the same order), and
//! the closing pass runs on the carrier's **one modal buffer** (`q, qd, qdd, q_pred, v_pred,
//! x0` at fixed offsets: one base pointer and `n`, no length checked a step; AVX out of line,
//! where its loops keep every register). The recorder's `displacement()` etc. are views of it. Each element's left node,
//! length and inverse length are prepared with the modes (the values `hermite_shape` forms at
//! every call), and a wheel's DOFs are compared with its tracked ones once per element.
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
//! - **Only the contacts on the deck cost**: a contact outside the span of the nodes costs one
//!   range test a step (`predict` lists the others, in contact order, and every later loop
//!   runs over that list); a contact that has just left is cleared once. A wheel's element is
//!   searched from its last one (`FeBeam::bending_shape_from`: wheels move by less than an
//!   element a step).
//! - The 4 x 4 blocks of `A^-1` between two elements are laid out by element pair at
//!   preparation (`SpectralModes`; at most ~25 elements for 40 DOFs, under 80 kB), so a pair
//!   of wheels reads 16 contiguous values instead of gathering them row by row.
//! - Nothing here allocates after construction.

use std::sync::Arc;

use crate::contact::{Carrier, ContactPoint};
use crate::integrate::Newmark;

use super::assembly::hermite_shape_inv;
use super::fe::FeBeam;
use super::newmark_carrier::ContactWeights;
use super::{ShapeVec, Structure};

/// Rows of a wheel's element (a bending FE shape has at most 4 entries).
const R: usize = 4;

/// The vectors of the carrier's modal buffer, in order: `q, qd, qdd` (the state), then the
/// coming step's predictors `q_pred, v_pred` and free accelerations `x0`.
const STATE_VECTORS: usize = 6;
const STATE_Q: usize = 0;
const STATE_QD: usize = 1;
const STATE_QDD: usize = 2;
const STATE_X0: usize = 5;

pub use super::structure_step::{use_spectral, StructureStep, SPECTRAL_MAX_DOF};

// The modes and the step constants, prepared once and shared by every run.
#[path = "spectral_modes.rs"]
mod spectral_modes;
pub use spectral_modes::SpectralModes;

#[cfg(not(target_arch = "x86_64"))]
use crate::linalg::lanes::Scalar;
use crate::linalg::lanes::{add_combination4, correct_predict_buffer, dot, dots4, newmark_predict, Quad, StepCoefficients};
#[cfg(target_arch = "x86_64")]
use crate::linalg::lanes::{Avx, Sse2};

/// One wheel's state on the spectral side.
#[derive(Debug, Clone)]
struct Wheel {
    shape: ShapeVec,
    /// The element under the wheel (the search's start next step), its DOFs (padded with the
    /// first at zero weight), and whether `y, v, a` hold their values (false off the deck,
    /// and until the first element is entered).
    element: usize,
    key: [usize; R],
    key_len: usize,
    tracked: bool,
    /// `x0` holds this element's rows times the modal `x0` of the coming step (computed by
    /// the previous step's closing pass).
    x0_ready: bool,
    /// The element whose DOFs were last compared with `key` (`usize::MAX`: none since the
    /// wheel was on the deck, or since a restore).
    checked_element: usize,
    /// Shape values and their x-derivatives padded to `R` (zero beyond `shape.len`), and `h`
    /// (`newmark_carrier.rs`).
    n: [f64; R],
    dn: [f64; R],
    ddn: [f64; R],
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

/// Wheels on the deck with the one-pass kernel of their count (`lanes::correct_predict`);
/// more go through the separate passes, with the same sums.
const FUSED_MAX_WHEELS: usize = 4;

/// The spectral Newmark step of an FE deck as a carrier of the contact seam (module doc).
pub struct SpectralCarrier<'s> {
    structure: &'s FeBeam,
    modes: Arc<SpectralModes>,
    newmark: Newmark,
    /// The modal state and the coming step's predictors in one buffer of six `n`-entry
    /// vectors at fixed offsets (`STATE_*`): `q, qd, qdd`, `q_pred, v_pred, x0`. One
    /// allocation of a fixed length, so the closing pass takes one base pointer and checks
    /// no length a step; the recorder reads `q, qd, qdd` as slices of it.
    modal: Box<[f64]>,
    /// The modes' count `n` (kept here: the recorder's reads of the state need no `modes`).
    n: usize,
    /// `qdd . qdd` (`lanes::dot`'s four-lane order), formed wherever `qdd` is: by the closing
    /// pass with the accelerations in registers, so the divergence test reads no vector.
    qdd_sq: f64,
    /// `q_pred, v_pred, x0` hold the predictors of the coming step (the previous `advance`
    /// formed them; false at the start and after a restore).
    predicted: bool,
    /// `sum_i D^-1 Phi^T N_i R_i` (the separate passes, more than [`FUSED_MAX_WHEELS`]).
    feedback: Vec<f64>,
    wheels: Vec<Wheel>,
    /// Per contact: on the deck this step; and the contacts on it, in contact order.
    on: Vec<bool>,
    live: Vec<usize>,
    /// `(A^-1 N_i)` at wheel `j`'s DOFs for the `p`-th and `q`-th live contacts `j`, `i`:
    /// `g[p * n_live + q][r]`.
    g: Vec<[f64; R]>,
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
            shape: ShapeVec::with_capacity(structure.max_nnz().max(R)),
            element: 0,
            key: [0; R],
            key_len: 0,
            tracked: false,
            x0_ready: false,
            checked_element: usize::MAX,
            n: [0.0; R],
            dn: [0.0; R],
            ddn: [0.0; R],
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
            modal: vec![0.0; STATE_VECTORS * n].into_boxed_slice(),
            n,
            qdd_sq: 0.0,
            predicted: false,
            feedback: vec![0.0; n],
            wheels: vec![wheel; n_contacts],
            on: vec![false; n_contacts],
            live: Vec::with_capacity(n_contacts),
            g: vec![[0.0; R]; n_contacts * n_contacts],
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
        self.vector(STATE_Q)
    }
    pub fn velocity(&self) -> &[f64] {
        self.vector(STATE_QD)
    }
    pub fn acceleration(&self) -> &[f64] {
        self.vector(STATE_QDD)
    }
    /// Vector `v` (`STATE_*`) of the modal buffer.
    #[inline]
    fn vector(&self, v: usize) -> &[f64] {
        state_vector(&self.modal, self.n, v)
    }
    /// The six vectors of the modal buffer, in `STATE_*` order.
    #[inline]
    fn vectors_mut(&mut self) -> [&mut [f64]; STATE_VECTORS] {
        split_state(&mut self.modal, self.modes.n)
    }
    /// Shape vector (physical FE DOFs) under contact `j` as the last step used it.
    pub fn shape_under(&self, j: usize) -> &ShapeVec {
        &self.wheels[j].shape
    }
    /// Locate the contacts at `points` without stepping (the state at t = 0).
    pub fn locate(&mut self, points: &[ContactPoint]) {
        for ((w, on), pt) in self.wheels.iter_mut().zip(&mut self.on).zip(points) {
            *on = self.structure.bending_shape_from(pt.x, &mut w.element, &mut w.shape) && w.shape.len > 0;
        }
    }

    /// Wheel `w`'s element and shape at `x` (on the span of the nodes): the element searched
    /// from its last one as `FeBeam::bending_shape_from` does, the Hermite functions from the
    /// element's prepared length and inverse (`hermite_shape`'s values), written padded into
    /// `w.n, w.dn, w.ddn` and into `w.shape` (the recorder's view). `false` on an element
    /// with every DOF restrained.
    #[inline(always)]
    fn shape(modes: &SpectralModes, nx: &[f64], x: f64, w: &mut Wheel) -> bool {
        let n_el = nx.len() - 1;
        let mut e = w.element.min(n_el - 1);
        while e + 1 < n_el && nx[e + 1] <= x {
            e += 1;
        }
        while e > 0 && nx[e] > x {
            e -= 1;
        }
        w.element = e;
        let ((key, len), locals, (x0, l, il)) = (modes.elem_keys[e], modes.elem_locals[e], modes.elem_geometry[e]);
        if len == 0 {
            w.shape.len = 0;
            return false;
        }
        let (n, dn, ddn) = hermite_shape_inv(l, il, (x - x0).clamp(0.0, l));
        if len == R {
            (w.n, w.dn, w.ddn) = (n, dn, ddn);
        } else {
            for r in 0..R {
                let (a, keep) = (locals[r], r < len);
                (w.n[r], w.dn[r], w.ddn[r]) = if keep { (n[a], dn[a], ddn[a]) } else { (0.0, 0.0, 0.0) };
            }
        }
        // Four fixed-length copies (entry by entry they were 16 scalar stores).
        let sh = &mut w.shape;
        sh.idx[..R].copy_from_slice(&key);
        sh.n[..R].copy_from_slice(&w.n);
        sh.dn[..R].copy_from_slice(&w.dn);
        sh.ddn[..R].copy_from_slice(&w.ddn);
        sh.len = len;
        true
    }

    /// Read `y, v, a` at wheel `w`'s (new) element DOFs from the modal state.
    fn track(modes: &SpectralModes, w: &mut Wheel, q: &[f64], qd: &[f64], qdd: &[f64]) {
        (w.key, w.key_len) = modes.elem_keys[w.element];
        let rows = modes.rows4(&w.key);
        (w.y, w.v, w.a) = (dots4(rows, q), dots4(rows, qd), dots4(rows, qdd));
        w.tracked = true;
    }
}

impl Carrier for SpectralCarrier<'_> {
    // Out of line (one call a step): the main job measured 107.0 M instructions this way.
    #[inline(never)]
    fn predict(&mut self, points: &[ContactPoint]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is present (checked).
            return unsafe { self.predict_avx(points) };
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: SSE2 is part of x86_64.
        return unsafe { self.predict_body::<Sse2>(points) };
        #[cfg(not(target_arch = "x86_64"))]
        // SAFETY: the scalar lanes run everywhere.
        return unsafe { self.predict_body::<Scalar>(points) };
    }

    #[inline(never)]
    fn advance(&mut self, forces: &[f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is present (checked).
            return unsafe { self.advance_avx(forces) };
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: SSE2 is part of x86_64.
        return unsafe { self.advance_body::<Sse2>(forces) };
        #[cfg(not(target_arch = "x86_64"))]
        // SAFETY: the scalar lanes run everywhere.
        return unsafe { self.advance_body::<Scalar>(forces) };
    }

    #[inline]
    fn carries(&self, j: usize) -> bool {
        self.on[j]
    }

    fn weighted_free(&self) -> &[f64] {
        &self.fc
    }

    fn weighted_compliance(&self) -> &[f64] {
        &self.hc
    }

    fn response_under(&self, j: usize) -> (f64, f64) {
        let w = &self.wheels[j];
        if w.shape.len == 0 {
            return (0.0, 0.0);
        }
        // Over the padded entries (`predict`'s argument: the same sums as over `shape.len`).
        let (mut u, mut u1) = (0.0, 0.0);
        for r in 0..R {
            u += w.n[r] * w.y[r];
            u1 += w.dn[r] * w.y[r];
        }
        (u, u1)
    }

    fn carried_span(&self) -> (f64, f64) {
        // The structure's own range test, the one `predict` skips contacts with.
        self.structure.contact_span()
    }

    fn is_finite(&self) -> bool {
        // |a_physical|^2 <= |Phi|_F^2 |a_modal|^2: the banded carrier's bound on the former.
        self.qdd_sq * self.modes.phi_frobenius2 <= 1e24
    }
}

/// `predict` and `advance` compiled for AVX where it is present: the same operations (no
/// FMA, no reassociation: the same bits), with three-operand instructions (fewer register
/// copies) and the closing pass's dispatch inlined.
impl SpectralCarrier<'_> {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn predict_avx(&mut self, points: &[ContactPoint]) {
        // SAFETY: AVX is present (the caller's test).
        unsafe { self.predict_body::<Avx>(points) }
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn advance_avx(&mut self, forces: &[f64]) {
        // SAFETY: AVX is present (the caller's test).
        unsafe { self.advance_body::<Avx>(forces) }
    }

    /// # Safety
    /// `V` runs on this CPU ([`Quad`]).
    #[inline(always)]
    unsafe fn predict_body<V: Quad>(&mut self, points: &[ContactPoint]) {
        let p = self.newmark;
        if !self.predicted {
            // dt^2 (1/2 - beta) and dt (1 - gamma), as `Newmark::predict` forms them.
            let (cq, cv) = (p.dt * p.dt * (0.5 - p.beta), p.dt * (1.0 - p.gamma));
            let modes = &*self.modes;
            let n = modes.n;
            let (state, pred) = self.modal.split_at_mut(3 * n);
            let (q, rest) = state.split_at(n);
            let (qd, qdd) = rest.split_at(n);
            let (qp, rest) = pred.split_at_mut(n);
            let (vp, x0) = rest.split_at_mut(n);
            newmark_predict((q, qd, qdd), (p.dt, cq, cv), (&modes.alpha, &modes.beta), (qp, vp, x0));
            self.wheels.iter_mut().for_each(|w| w.x0_ready = false);
            self.predicted = true;
        }
        // The contacts on the deck (the span of its nodes, as `shape_at` tests it): one range
        // test for each of the others, and nothing else unless it has just left.
        self.live.clear();
        let nx = self.structure.node_x();
        let (x_first, x_last) = (nx[0], nx[nx.len() - 1]);
        let modes = &*self.modes;
        for (j, (pt, on)) in points.iter().zip(&mut self.on).enumerate() {
            if pt.x >= x_first && pt.x <= x_last {
                let w = &mut self.wheels[j];
                // (An element with every DOF restrained carries nothing.)
                if Self::shape(modes, nx, pt.x, w) {
                    *on = true;
                    self.live.push(j);
                    continue;
                }
            }
            if *on {
                // The contact has left the deck: nothing of it is carried (nor computed until
                // it is back).
                let w = &mut self.wheels[j];
                w.shape.len = 0;
                (w.tracked, w.x0_ready, w.checked_element, *on) = (false, false, usize::MAX, false);
                self.fc[j] = 0.0;
            }
        }
        let (g, b) = (p.c_coef(), p.k_coef());
        let (modal, n) = (&self.modal[..], modes.n);
        let (q, qd, qdd, x0_modal) =
            (state_vector(modal, n, STATE_Q), state_vector(modal, n, STATE_QD), state_vector(modal, n, STATE_QDD), state_vector(modal, n, STATE_X0));
        for &j in &self.live {
            let (w, pt) = (&mut self.wheels[j], &points[j]);
            // The element's DOFs are compared with the tracked ones once per element entered
            // (and after a restore): within an element they stay equal.
            if !w.tracked || (w.element != w.checked_element && (w.key != modes.elem_keys[w.element].0 || w.key_len != w.shape.len)) {
                Self::track(modes, w, q, qd, qdd);
                w.x0_ready = false;
            }
            w.checked_element = w.element;
            for r in 0..R {
                (w.yp[r], w.vp[r]) = p.predict(w.y[r], w.v[r], w.a[r]);
            }
            if !w.x0_ready {
                w.x0 = dots4(modes.rows4(&w.key), x0_modal);
            }
            let cw = ContactWeights::new(pt, self.convective);
            w.h = cw.h_entries4(g, b, w.n, w.dn, w.ddn);
        }
        // Contact columns at the wheels' DOFs (entries of A^-1), the free response and `Hc`.
        let (n_c, n_live, n_el) = (self.wheels.len(), self.live.len(), self.structure.n_elements());
        for (pj, &j) in self.live.iter().enumerate() {
            let wj = &self.wheels[j];
            let cw = ContactWeights::new(&points[j], self.convective);
            // SAFETY: the caller's `V`.
            let [u, u1, u2, uv, uv1, load] = unsafe { free_sums::<V>(wj) };
            self.fc[j] = cw.free([u, u1, u2, uv, uv1]) + load;
            // Wheel i's `A^-1 N_i` at wheel j's rows: the block of their elements times n_i.
            let row = &modes.blocks[wj.element * n_el..(wj.element + 1) * n_el];
            let g_row = &mut self.g[pj * n_live..(pj + 1) * n_live];
            for (&i, g_ji) in self.live.iter().zip(g_row) {
                let wi = &self.wheels[i];
                // SAFETY: the caller's `V`.
                let gji = unsafe { block_times::<V>(&row[wi.element], &wi.n) };
                *g_ji = gji;
                let mut hg = 0.0;
                for r in 0..R {
                    hg += wj.h[r] * gji[r];
                }
                self.hc[j * n_c + i] = -hg;
            }
        }
    }

    /// # Safety
    /// `V` runs on this CPU ([`Quad`]).
    #[inline(always)]
    unsafe fn advance_body<V: Quad>(&mut self, forces: &[f64]) {
        let p = self.newmark;
        let (kb, kg) = (p.k_coef(), p.c_coef());
        let n_live = self.live.len();
        // Tracked physical values at each wheel's DOFs: a = x0 - sum_i (A^-1 N_i) R_i.
        for (pj, &j) in self.live.iter().enumerate() {
            let mut a = self.wheels[j].x0;
            for (&i, gji) in self.live.iter().zip(&self.g[pj * n_live..(pj + 1) * n_live]) {
                let f = forces[i];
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
        // Modal: a = x0 - D^-1 Phi^T sum_i N_i R_i, the correctors, and the next step's
        // predictors with each wheel's rows of its x0, in one pass where the count allows.
        let k = StepCoefficients { kb, kg, dt: p.dt, cq: p.dt * p.dt * (0.5 - p.beta), cv: p.dt * (1.0 - p.gamma) };
        match n_live {
            0 => unsafe { self.close_step::<V, 0>(forces, k) },
            1 => unsafe { self.close_step::<V, 1>(forces, k) },
            2 => unsafe { self.close_step::<V, 2>(forces, k) },
            3 => unsafe { self.close_step::<V, 3>(forces, k) },
            4 => unsafe { self.close_step::<V, FUSED_MAX_WHEELS>(forces, k) },
            _ => self.close_step_passes(forces, k),
        }
        self.predicted = true;
    }
}

/// Vector `v` (`STATE_*`) of a carrier's modal buffer of `n`-entry vectors.
#[inline(always)]
fn state_vector(modal: &[f64], n: usize, v: usize) -> &[f64] {
    debug_assert!(v < STATE_VECTORS && modal.len() == STATE_VECTORS * n);
    // SAFETY: a carrier's `modal` holds `STATE_VECTORS * n` entries from construction on (a
    // boxed slice, never resized) and `v < STATE_VECTORS` (the `STATE_*` constants). (The
    // checked form measured ~0.03 k instructions a step in the recorder's reads.)
    unsafe { std::slice::from_raw_parts(modal.as_ptr().add(v * n), n) }
}

/// A wheel's sums over its element's padded entries `r = 0..R`, in `r` order from `+0`
/// (`((((+0) + t_0) + t_1) + t_2) + t_3`): `N.y~, N'.y~, N''.y~, N.v~, N'.v~` (the predictors)
/// and `h . x0`.
/// A zero entry adds a signed zero to a sum that starts at +0 and is never -0, so the sums are
/// those over `shape.len` entries. The products of four sums are formed side by side and
/// transposed, so each add sums one term of four sums at once (the same adds in the same
/// order as the sums one by one).
///
/// # Safety
/// `V` runs on this CPU ([`Quad`]).
#[inline(always)]
unsafe fn free_sums<V: Quad>(w: &Wheel) -> [f64; 6] {
    // SAFETY: each load reads one `[f64; R]` (R = 4); the caller's `V`.
    unsafe {
        let ld = |a: &[f64; R]| V::load_at(a.as_ptr());
        let (n, dn, ddn, yp, vp) = (ld(&w.n), ld(&w.dn), ld(&w.ddn), ld(&w.yp), ld(&w.vp));
        let zero = V::splat(0.0);
        let first = V::transpose([n.mul(yp), dn.mul(yp), ddn.mul(yp), n.mul(vp)]);
        let second = V::transpose([dn.mul(vp), ld(&w.h).mul(ld(&w.x0)), zero, zero]);
        let (mut s, mut t) = (zero, zero);
        for r in 0..R {
            s = s.add(first[r]);
            t = t.add(second[r]);
        }
        let (s, t) = (s.lanes(), t.lanes());
        [s[0], s[1], s[2], s[3], t[0], t[1]]
    }
}

/// `sum_q block[:, q] n[q]` (a block by column, see [`SpectralModes`]), the products summed
/// in `q` order as the row-by-row gather did: entry `r` is `block[r] n[0]`, then `+=
/// block[q R + r] n[q]` for `q = 1..R`, the four entries side by side in `V` (one register
/// with AVX; the compiler's own form was two SSE2 halves).
///
/// # Safety
/// `V` runs on this CPU ([`Quad`]).
#[inline(always)]
unsafe fn block_times<V: Quad>(block: &[f64; R * R], n: &[f64; R]) -> [f64; R] {
    let b = block.as_ptr();
    // SAFETY: each load reads four of the block's `R * R = 16` entries; the caller's `V`.
    unsafe {
        let mut g = V::load_at(b).mul(V::splat(n[0]));
        for q in 1..R {
            g = g.add(V::load_at(b.add(q * R)).mul(V::splat(n[q])));
        }
        g.lanes()
    }
}

impl SpectralCarrier<'_> {
    /// The closing pass for `W` wheels on the deck (`lanes::correct_predict`); each wheel's
    /// rows of the next `x0` kept for the next step (used if it stays in its element).
    ///
    /// The pass is inlined into the caller in the register form `V` the caller was compiled
    /// for (`advance_avx`: AVX), so nothing is marshalled for an out-of-line kernel.
    ///
    /// # Safety
    /// `V` runs on this CPU ([`Quad`]).
    #[inline(always)]
    unsafe fn close_step<V: Quad, const W: usize>(&mut self, forces: &[f64], k: StepCoefficients) {
        let modes = &*self.modes;
        let n = modes.n;
        // Plain loops (`[T; N]::map` stayed out of line here).
        let mut rows: [[*const f64; R]; W] = [[std::ptr::null(); R]; W];
        let mut c = [[0.0; R]; W];
        for ((rw, cw), &j) in rows.iter_mut().zip(&mut c).zip(&self.live) {
            let w = &self.wheels[j];
            let f = forces[j];
            *rw = modes.row_ptrs4(&w.key);
            for r in 0..R {
                cw[r] = w.n[r] * f;
            }
        }
        debug_assert!(self.modal.len() == STATE_VECTORS * n && modes.d_inv.len() == n && modes.alpha.len() == n && modes.beta.len() == n);
        let coef = [modes.d_inv.as_ptr(), modes.alpha.as_ptr(), modes.beta.as_ptr()];
        let base = self.modal.as_mut_ptr();
        // SAFETY: `modal` is six `n`-entry vectors (fixed at construction), the modes' vectors
        // and rows (`row_ptrs4`) hold `n` entries each; the six written vectors are apart.
        // `V` as the caller's.
        let (next, qdd_sq) = unsafe { correct_predict_buffer::<V, W>(&rows, &c, &k, &coef, base, n) };
        self.qdd_sq = qdd_sq;
        for (&j, x0) in self.live.iter().zip(next) {
            (self.wheels[j].x0, self.wheels[j].x0_ready) = (x0, true);
        }
    }

    /// [`Self::close_step`] as separate passes (more wheels than the fused kernels take): the
    /// same sums in the same order.
    fn close_step_passes(&mut self, forces: &[f64], k: StepCoefficients) {
        let modes = &*self.modes;
        let n = modes.n;
        let [q, qd, qdd, q_pred, v_pred, x0] = split_state(&mut self.modal, n);
        let fb = &mut self.feedback[..n];
        fb.fill(0.0);
        for &j in &self.live {
            let w = &self.wheels[j];
            let f = forces[j];
            add_combination4(fb, [w.n[0] * f, w.n[1] * f, w.n[2] * f, w.n[3] * f], modes.rows4(&w.key));
        }
        let di = &modes.d_inv[..n];
        for i in 0..n {
            let a = x0[i] - di[i] * fb[i];
            qdd[i] = a;
            q[i] = q_pred[i] + k.kb * a;
            qd[i] = v_pred[i] + k.kg * a;
        }
        self.qdd_sq = dot(qdd, qdd);
        newmark_predict((q, qd, qdd), (k.dt, k.cq, k.cv), (&modes.alpha, &modes.beta), (q_pred, v_pred, x0));
        for &j in &self.live {
            let w = &mut self.wheels[j];
            (w.x0, w.x0_ready) = (dots4(modes.rows4(&w.key), x0), true);
        }
    }
}

// Checkpoints of a spectral run (the modal state and each wheel's tracked values).
#[path = "spectral_state.rs"]
mod spectral_state;

/// The six vectors of `n` modes each of a modal state buffer, in `STATE_*` order.
#[inline]
fn split_state(modal: &mut [f64], n: usize) -> [&mut [f64]; STATE_VECTORS] {
    let (q, rest) = modal.split_at_mut(n);
    let (qd, rest) = rest.split_at_mut(n);
    let (qdd, rest) = rest.split_at_mut(n);
    let (qp, rest) = rest.split_at_mut(n);
    let (vp, x0) = rest.split_at_mut(n);
    [q, qd, qdd, qp, vp, x0]
}
