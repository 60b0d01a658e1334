//! Any [`Structure`] (FE beam, modal beam, a user's structure) integrated by Newmark, as a
//! [`Carrier`] of the contact seam (`contact.rs`).
//!
//! With the effective matrix `A = M + gamma dt C + beta dt^2 K` factored once and the
//! predictors `y~`, `v~`, the new accelerations are `a = A^-1 (r - sum_i N_i R_i)` with
//! `r = -C v~ - K y~` (the contact forces `R_i` push the structure down through the shape
//! vectors `N_i`). The response under contact `j`, moving at `x'_j`, `x''_j`, is
//!
//! ```text
//! u_j   = N_j.y                       y = y~ + beta dt^2 a,  v = v~ + gamma dt a
//! u_j'  = N_j.v + x'_j N'_j.y
//! u_j'' = N_j.a + 2 x'_j N'_j.v + (x'_j^2 N''_j + x''_j N'_j).y
//! ```
//!
//! (the `x'` terms are the convective part of the time derivative following the contact). So
//! the tyre-weighted response `k u + c u' + m u''` is `p_j + h_j.a` with
//!
//! ```text
//! p_j = k N.y~ + c (N.v~ + x' N'.y~) + m (2 x' N'.v~ + (x'^2 N'' + x'' N').y~)
//! h_j = k b N + c (g N + x' b N') + m (N + 2 x' g N' + (x'^2 N'' + x'' N') b)   (g = gamma dt, b = beta dt^2)
//! ```
//!
//! and, with `x0 = A^-1 r` and `Y_i = A^-1 N_i`, the seam's `fc_j = p_j + h_j.x0` and
//! `Hc_ji = -h_j.Y_i`. `contact_columns.rs` computes `h_j.x0`, `h_j.Y_i` and then `a`, with its
//! per-element influence basis and fixed-length kernels; this file predicts, forms `p_j` and
//! `h_j`, and corrects.
//!
//! Decisions:
//! - The kernels' shape length is chosen once from [`Structure::max_nnz`] (the smallest of
//!   `contact_columns::SHAPE_LENGTHS` that holds it), so a bending beam runs 4-entry kernels
//!   and a bending–torsion or modal structure its own length, never a slow generic path by
//!   accident; above 16 entries the run-time-length path is used.
//! - The factor is passed in (a prepared model factors once and hands every run a copy).

use crate::contact::{Carrier, ContactPoint};
use crate::integrate::Newmark;
use crate::linalg::{sum_of_squares, FactoredMatrix};

use super::contact_columns::{ContactColumns, WheelCoupling};
use super::{ShapeVec, Structure};

/// One contact's tyre weights and motion in the formulas of the module doc: the one home of
/// `p_j` and `h_j` for every Newmark carrier (this one and `spectral_carrier.rs`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactWeights {
    k: f64,
    c: f64,
    m: f64,
    xd: f64,
    xdd: f64,
}

impl ContactWeights {
    /// The contact's stiffness, damping and mass, and its `x'`, `x''` (zero with the
    /// convective terms off).
    #[inline]
    pub(crate) fn new(pt: &ContactPoint, convective: bool) -> Self {
        let (xd, xdd) = if convective { (pt.dx, pt.ddx) } else { (0.0, 0.0) };
        ContactWeights { k: pt.stiffness, c: pt.damping, m: pt.mass, xd, xdd }
    }
    /// `p_j` from `[N.y~, N'.y~, N''.y~, N.v~, N'.v~]`.
    #[inline]
    pub(crate) fn free(&self, [u, u1, u2, uv, uv1]: [f64; 5]) -> f64 {
        let ContactWeights { k, c, m, xd, xdd } = *self;
        k * u + c * (uv + xd * u1) + m * (2.0 * xd * uv1 + xd * xd * u2 + xdd * u1)
    }
    /// The entry of `h_j` for a shape entry `(n, n', n'')`, with `g = gamma dt`, `b = beta dt^2`.
    #[inline]
    pub(crate) fn h_entry(&self, g: f64, b: f64, n: f64, n1: f64, n2: f64) -> f64 {
        let ContactWeights { k, c, m, xd, xdd } = *self;
        k * b * n + c * (g * n + xd * b * n1) + m * (n + 2.0 * xd * g * n1 + (xd * xd * n2 + xdd * n1) * b)
    }
    /// [`Self::h_entry`] of four shape entries (entry by entry, the same operations: the
    /// compiler computes two entries per instruction).
    #[inline(always)]
    pub(crate) fn h_entries4(&self, g: f64, b: f64, n: [f64; 4], n1: [f64; 4], n2: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|r| self.h_entry(g, b, n[r], n1[r], n2[r]))
    }
}

/// The fixed-length contact columns for the structure's shape length.
#[derive(Debug, Clone)]
enum Columns {
    N4(ContactColumns<4>),
    N6(ContactColumns<6>),
    N8(ContactColumns<8>),
    N12(ContactColumns<12>),
    N16(ContactColumns<16>),
    /// Longer shapes: the `N = 4` instance, whose pads are empty for them (run-time-length
    /// path, every column solved directly).
    Long(ContactColumns<4>),
}

macro_rules! with_columns {
    ($cols:expr, $c:ident => $body:expr) => {
        match $cols {
            Columns::N4($c) => $body,
            Columns::N6($c) => $body,
            Columns::N8($c) => $body,
            Columns::N12($c) => $body,
            Columns::N16($c) => $body,
            Columns::Long($c) => $body,
        }
    };
}

impl Columns {
    fn new(n_b: usize, n_c: usize, max_nnz: usize) -> Columns {
        match max_nnz {
            0..=4 => Columns::N4(ContactColumns::new(n_b, n_c, max_nnz)),
            5..=6 => Columns::N6(ContactColumns::new(n_b, n_c, max_nnz)),
            7..=8 => Columns::N8(ContactColumns::new(n_b, n_c, max_nnz)),
            9..=12 => Columns::N12(ContactColumns::new(n_b, n_c, max_nnz)),
            13..=16 => Columns::N16(ContactColumns::new(n_b, n_c, max_nnz)),
            _ => Columns::Long(ContactColumns::new(n_b, n_c, max_nnz)),
        }
    }
    /// The fixed shape length of the kernels (0 for the run-time-length path).
    fn shape_length(&self) -> usize {
        match self {
            Columns::N4(_) => 4,
            Columns::N6(_) => 6,
            Columns::N8(_) => 8,
            Columns::N12(_) => 12,
            Columns::N16(_) => 16,
            Columns::Long(_) => 0,
        }
    }
}

/// A Newmark-integrated structure seen from its contacts (see the module doc).
pub struct NewmarkCarrier<'s> {
    structure: &'s dyn Structure,
    factored: Box<dyn FactoredMatrix>,
    newmark: Newmark,
    y: Vec<f64>,
    yd: Vec<f64>,
    ydd: Vec<f64>,
    y_pred: Vec<f64>,
    v_pred: Vec<f64>,
    tmp: Vec<f64>,
    wheels: Vec<WheelCoupling>,
    columns: Columns,
    fc: Vec<f64>,
    hc: Vec<f64>,
    /// Per contact: on the structure this step; and the contacts on it, in contact order.
    on: Vec<bool>,
    live: Vec<usize>,
    /// Include the contacts' convective terms (`x'`, `x''` above; on unless switched off).
    convective: bool,
}

impl<'s> NewmarkCarrier<'s> {
    /// `factored`: `A = M + gamma dt C + beta dt^2 K` of `structure` (see
    /// [`Structure::factor`]); `n_contacts`: the run's contact count. The structure starts
    /// undeformed and at rest.
    pub fn new(structure: &'s dyn Structure, factored: Box<dyn FactoredMatrix>, newmark: Newmark, n_contacts: usize) -> Self {
        let (n_b, nnz) = (structure.n_dof(), structure.max_nnz());
        NewmarkCarrier {
            structure,
            factored,
            newmark,
            y: vec![0.0; n_b],
            yd: vec![0.0; n_b],
            ydd: vec![0.0; n_b],
            y_pred: vec![0.0; n_b],
            v_pred: vec![0.0; n_b],
            tmp: vec![0.0; n_b],
            wheels: (0..n_contacts).map(|_| WheelCoupling { shape: ShapeVec::with_capacity(nnz), h: vec![0.0; nnz] }).collect(),
            columns: Columns::new(n_b, n_contacts, nnz),
            fc: vec![0.0; n_contacts],
            hc: vec![0.0; n_contacts * n_contacts],
            on: vec![false; n_contacts],
            live: Vec::with_capacity(n_contacts),
            convective: true,
        }
    }

    /// Switch the convective terms of the moving contacts off (`false`: the response under a
    /// wheel is differentiated as if the wheel stood still, `u' = N.v`, `u'' = N.a`) or back
    /// on; only to measure their effect (`tests/torsion_convective.rs`).
    pub fn set_convective_terms(&mut self, on: bool) {
        self.convective = on;
    }

    /// Turn the per-element influence basis off or on (`contact_columns.rs`); the results
    /// agree to round-off either way (for tests and benchmarks).
    pub fn set_influence_basis(&mut self, on: bool) {
        with_columns!(&mut self.columns, c => c.set_influence_basis(on))
    }

    /// The shape length of the step's fixed-length kernels (4, 6, 8, 12 or 16; 0 for the
    /// run-time-length path).
    pub fn kernel_shape_length(&self) -> usize {
        self.columns.shape_length()
    }

    pub fn structure(&self) -> &'s dyn Structure {
        self.structure
    }
    /// Generalized displacement, velocity and acceleration of the structure.
    pub fn displacement(&self) -> &[f64] {
        &self.y
    }
    pub fn velocity(&self) -> &[f64] {
        &self.yd
    }
    pub fn acceleration(&self) -> &[f64] {
        &self.ydd
    }
    /// Shape vector under contact `j` as the last step used it (empty off the deck).
    pub fn shape_under(&self, j: usize) -> &ShapeVec {
        &self.wheels[j].shape
    }
    /// Locate the contacts at `points` without stepping (the state at t = 0).
    pub fn locate(&mut self, points: &[ContactPoint]) {
        for ((w, pt), on) in self.wheels.iter_mut().zip(points).zip(&mut self.on) {
            self.structure.shape_at(pt.x, pt.y, &mut w.shape);
            *on = w.shape.len > 0;
        }
    }
}

impl Carrier for NewmarkCarrier<'_> {
    #[inline]
    fn predict(&mut self, points: &[ContactPoint]) {
        let p = self.newmark;
        let n_b = self.y.len();
        {
            let (y, yd, ydd) = (&self.y[..n_b], &self.yd[..n_b], &self.ydd[..n_b]);
            let (yp, vp) = (&mut self.y_pred[..n_b], &mut self.v_pred[..n_b]);
            for i in 0..n_b {
                (yp[i], vp[i]) = p.predict(y[i], yd[i], ydd[i]);
            }
        }
        let (g, b) = (p.c_coef(), p.k_coef());
        // The contacts on the structure: one range test for each of the others (its contact
        // span), and nothing else unless it has just left.
        self.live.clear();
        let (x_first, x_last) = self.structure.contact_span();
        for (j, (pt, on)) in points.iter().zip(&mut self.on).enumerate() {
            if pt.x >= x_first && pt.x <= x_last {
                let w = &mut self.wheels[j];
                self.structure.shape_at(pt.x, pt.y, &mut w.shape);
                let sh = &w.shape;
                if sh.len > 0 {
                    let cw = ContactWeights::new(pt, self.convective);
                    self.fc[j] = cw.free(sh.dots_yv(&self.y_pred, &self.v_pred));
                    for q in 0..sh.len {
                        w.h[q] = cw.h_entry(g, b, sh.n[q], sh.dn[q], sh.ddn[q]);
                    }
                    *on = true;
                    self.live.push(j);
                    continue;
                }
            }
            if *on {
                // Just left: nothing of it is carried (the free response of an empty shape
                // is +0, as it was when every contact was visited every step). A contact
                // not on the structure has an empty shape.
                self.wheels[j].shape.len = 0;
                *on = false;
                self.fc[j] = 0.0;
                with_columns!(&mut self.columns, c => c.leave(j));
            }
        }
        let (structure, factored, wheels, live) = (self.structure, self.factored.as_mut(), &self.wheels, &self.live);
        let (v_pred, y_pred, tmp) = (&self.v_pred, &self.y_pred, &mut self.tmp);
        let (fc, hc) = (&mut self.fc, &mut self.hc);
        with_columns!(&mut self.columns, cols => {
            let rhs = cols.rhs_mut();
            structure.mul_damping_stiffness(v_pred, y_pred, rhs, tmp);
            rhs.iter_mut().for_each(|v| *v = -*v);
            cols.couple(factored, wheels, live);
            // Entries of contacts on the deck only (the others are never read: `Carrier`).
            let n_c = fc.len();
            for &j in live {
                fc[j] += cols.load_term[j];
                for &i in live {
                    hc[j * n_c + i] = -cols.coupling[j * n_c + i];
                }
            }
        })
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

    #[inline]
    fn advance(&mut self, forces: &[f64]) {
        let p = self.newmark;
        let pred = (&self.y_pred[..], &self.v_pred[..]);
        let state = (&mut self.y[..], &mut self.yd[..], &mut self.ydd[..]);
        let live = &self.live;
        with_columns!(&mut self.columns, c => c.accelerations_and_correct(forces, live, &p, pred, state))
    }

    fn response_under(&self, j: usize) -> (f64, f64) {
        let sh = &self.wheels[j].shape;
        (sh.dot(&self.y), sh.dot_d1(&self.y))
    }

    fn carried_span(&self) -> (f64, f64) {
        // The structure's own range test, the one `predict` skips contacts with.
        self.structure.contact_span()
    }

    fn is_finite(&self) -> bool {
        sum_of_squares(&self.ydd) <= 1e24
    }
}

use crate::checkpoint::RunState;

impl RunState for NewmarkCarrier<'_> {
    /// The structure's state and its predictors, and the contact columns' influence bases
    /// (carried from step to step); the shape vectors are recomputed by the next `predict`.
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"NMKC");
        for v in [&self.y, &self.yd, &self.ydd, &self.y_pred, &self.v_pred] {
            w.f64s(v);
        }
        w.bool(self.convective);
        with_columns!(&self.columns, c => c.save_state(w));
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        r.tag(b"NMKC")?;
        for (name, v) in [
            ("structure y", &mut self.y),
            ("structure y'", &mut self.yd),
            ("structure y''", &mut self.ydd),
            ("structure predictor", &mut self.y_pred),
            ("structure predictor'", &mut self.v_pred),
        ] {
            r.f64s_into(name, v)?;
        }
        self.convective = r.bool()?;
        // Every contact "leaves" at the next step unless it is on the structure: the influence
        // bases of the contacts off it are reset there, as they were at every step.
        self.on.fill(true);
        with_columns!(&mut self.columns, c => c.restore_state(r))
    }
}
