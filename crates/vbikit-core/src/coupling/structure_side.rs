//! The structure's side of one coupled step: given the right-hand side `r` and the wheels on
//! the deck, the contact coupling terms `h_i . A_b^-1 N_j` and `h_i . A_b^-1 r` the Schur
//! complement needs, and then the new accelerations `a_b = A_b^-1 (r - sum_j N_j phi_j)`.
//!
//! `[x0, Y_1 .. Y_on] = A_b^-1 [r, N_1 .. N_on]` are solved together, then
//! `h_i . Y_j`, `h_i . x0` and `a_b = x0 - sum_j phi_j Y_j`.
//!
//! **Influence basis.** Inside one element a wheel's shape vector keeps its DOF set
//! `{p_1 .. p_4}` and only its values `n_q(x)` change, so `Y_j = sum_q n_q A^-1 e_{p_q}`: with
//! the four columns `B_j = A^-1 [e_{p_1} .. e_{p_4}]` solved once when the wheel enters the
//! element, `h_i . Y_j = sum_{p, q} h_ip n_jq B_j[p_ip, q]` costs 16 products and
//! `a_b = x0 - sum_q (phi_j n_jq) B_j[:, q]` four vectorised axpys; the step's solve shrinks to
//! `x0` alone. A wheel uses its basis when its previous element lasted at least
//! [`BASIS_MIN_STEPS`] steps (or on entering the deck), else its column is solved directly
//! as above (fine meshes, fast vehicles: an element per step would cost four columns a step).
//! Shapes with more than four entries (the modal bridge) always go direct.
//!
//! Decisions (wall time of `benches/examples/profile_step time`, same build, alternated runs
//! on seed 000 (20 elements) and on 2000 elements):
//! - The columns are column-major and go through the factor's multi-column solve
//!   ([`crate::structure::banded::BandedLdlt::solve`] groups them four at a time, so their
//!   recurrences overlap).
//! - Tried and dropped: (a) a "split" form sweeping only forward for the shape columns
//!   (`h_i^T A^-1 N_j = (L^-1 h_i)^T D^-1 (L^-1 N_j)`, one backward sweep a step): fewer
//!   multiply-adds, but single dependency chains, 1.6-1.7x slower; (b) columns interleaved
//!   four to a row (`[f64; 4]`) with a four-lane kernel: 1.1-1.8x slower (the compiler's
//!   SIMD for the baseline target did not pay for the shuffles).
//!
//! - Wheels with at most four shape entries (every FE beam) are copied once a step into
//!   fixed four-entry arrays padded with zero coefficients (`Pad4`), so the coupling sums and
//!   the basis update are fixed-length, unrolled loops instead of loops over `len` with a
//!   bounds check per entry (this halved the instructions of [`StructureSide::couple`]).
//!
//! - With at most two wheels on the deck, both on their bases, `a_b` and the Newmark
//!   correctors are one pass over the rows ([`StructureSide::accelerations_and_correct`]):
//!   seed 000 0.2 k fewer instructions a step and ~8% less wall time. Tried and dropped:
//!   (c) also writing the next step's predictors in that pass: 21% *more* instructions (the
//!   loop no longer vectorised); (d) filling column 0 with `-r` to save the step's negation
//!   pass (exact, since IEEE arithmetic is symmetric under negation): 85 fewer instructions
//!   a step, no wall-time gain that survived repeated alternated runs.
//! - The step's one-column solve of `x0` goes through the factor's four-row blocked sweeps
//!   (`structure/band_blocked.rs`): a single column is one serial dependency chain, and
//!   shortening it four-fold made seed 000 ~14% faster with about the same instructions.
//!
//! Nothing here allocates after construction.

use crate::integrate::NewmarkParams;
use crate::structure::{FactoredMatrix, ShapeVec};

/// One wheel's contact data for the structure side (filled by the step each time step).
#[derive(Debug, Clone)]
pub struct WheelCoupling {
    /// Shape vector at the wheel (empty off the deck).
    pub shape: ShapeVec,
    /// `h_j`, entry by entry with `shape` (see `step.rs`).
    pub h: Vec<f64>,
}

/// A wheel uses its cached influence basis when its previous element lasted at least this
/// many steps (break-even is four: four basis columns against one column a step).
pub const BASIS_MIN_STEPS: usize = 8;

/// Largest shape vector (entries) that gets an influence basis.
const BASIS_MAX_NNZ: usize = 4;

/// A wheel's shape vector and `h` with at most four entries, padded to four with zero
/// coefficients (at a repeated, valid index).
#[derive(Debug, Clone, Copy, Default)]
struct Pad4 {
    idx: [usize; 4],
    n: [f64; 4],
    h: [f64; 4],
}

impl Pad4 {
    /// `None` if the shape has more than four entries (or none).
    #[inline]
    fn of(w: &WheelCoupling) -> Option<Pad4> {
        let sh = &w.shape;
        if sh.len == 0 || sh.len > 4 {
            return None;
        }
        // Element by element: `copy_from_slice` of a run-time length is a `memcpy` call.
        let mut p = Pad4 { idx: [sh.idx[0]; 4], ..Pad4::default() };
        for q in 0..sh.len {
            (p.idx[q], p.n[q], p.h[q]) = (sh.idx[q], sh.n[q], w.h[q]);
        }
        Some(p)
    }
    /// `h . col` (col indexed by structure DOF).
    #[inline]
    fn h_dot(&self, col: &[f64]) -> f64 {
        (self.h[0] * col[self.idx[0]] + self.h[1] * col[self.idx[1]]) + (self.h[2] * col[self.idx[2]] + self.h[3] * col[self.idx[3]])
    }
}

/// A wheel's cached `A^-1 [e_{p_1} .. e_{p_len}]` (column-major `n_b x len`) and the run
/// length bookkeeping that decides whether to use one.
#[derive(Debug, Clone)]
struct Basis {
    idx: [usize; BASIS_MAX_NNZ],
    len: usize,
    cols: Vec<f64>,
    valid: bool,
    /// Steps spent in the current element, and in the previous one (`usize::MAX` before the
    /// wheel first enters the deck).
    run: usize,
    prev_run: usize,
}

/// How wheel `j`'s coupling is done this step.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Route {
    Off,
    /// Solved column `1 + slot`.
    Direct(usize),
    Basis,
}

/// Work buffers and results of the structure side (see the module doc).
pub struct StructureSide {
    n_b: usize,
    n_c: usize,
    /// Column-major `n_b x (1 + n_c)`: column 0 holds `r` on entry, then `x0`; then `Y_j` of
    /// the wheels solved directly, in slot order.
    cols: Vec<f64>,
    route: Vec<Route>,
    /// This step's padded shapes (`None`: off the deck or more than four entries).
    pad: Vec<Option<Pad4>>,
    basis: Vec<Basis>,
    use_basis: bool,
    /// `h_i . A^-1 N_j`, row-major `n_c x n_c` (zero rows and columns for wheels off the deck).
    pub coupling: Vec<f64>,
    /// `h_i . A^-1 r`.
    pub load_term: Vec<f64>,
}

impl StructureSide {
    /// `max_nnz`: the structure's largest shape vector (see [`crate::structure::Structure`]).
    pub fn new(n_b: usize, n_c: usize, max_nnz: usize) -> Self {
        let basis = Basis { idx: [0; BASIS_MAX_NNZ], len: 0, cols: vec![0.0; n_b * BASIS_MAX_NNZ], valid: false, run: 0, prev_run: usize::MAX };
        StructureSide {
            n_b,
            n_c,
            cols: vec![0.0; n_b * (1 + n_c)],
            route: vec![Route::Off; n_c],
            pad: vec![None; n_c],
            basis: vec![basis; if max_nnz <= BASIS_MAX_NNZ { n_c } else { 0 }],
            use_basis: max_nnz <= BASIS_MAX_NNZ,
            coupling: vec![0.0; n_c * n_c],
            load_term: vec![0.0; n_c],
        }
    }

    /// Turn the influence basis off (every wheel direct) or back on; for tests and
    /// benchmarks, the results agree to round-off.
    pub fn set_influence_basis(&mut self, on: bool) {
        self.use_basis = on && self.basis.len() == self.n_c;
    }

    /// The right-hand side `r` (length `n_b`) to fill before [`Self::couple`].
    pub fn rhs_mut(&mut self) -> &mut [f64] {
        &mut self.cols[..self.n_b]
    }

    /// Decide each wheel's route, refreshing bases of wheels that entered a new element.
    fn route_wheels(&mut self, factored: &mut dyn FactoredMatrix, wheels: &[WheelCoupling]) -> usize {
        let n = self.n_b;
        let mut n_direct = 0;
        for (j, w) in wheels.iter().enumerate() {
            let sh = &w.shape;
            if sh.len == 0 {
                if let Some(b) = self.basis.get_mut(j) {
                    b.valid = false;
                    b.run = 0;
                }
                self.route[j] = Route::Off;
                continue;
            }
            if !self.use_basis {
                self.route[j] = Route::Direct(n_direct);
                n_direct += 1;
                continue;
            }
            let b = &mut self.basis[j];
            let same = b.len == sh.len && (0..sh.len).all(|q| b.idx[q] == sh.idx[q]);
            if same {
                b.run += 1;
            } else {
                b.prev_run = if b.len == 0 { usize::MAX } else { b.run };
                b.run = 1;
                b.len = sh.len;
                for q in 0..sh.len {
                    b.idx[q] = sh.idx[q];
                }
                b.valid = false;
                if b.prev_run >= BASIS_MIN_STEPS {
                    // Unused columns stay zero: `accelerations` always runs four.
                    b.cols.fill(0.0);
                    let cols = &mut b.cols[..n * sh.len];
                    for q in 0..sh.len {
                        cols[q * n + sh.idx[q]] = 1.0;
                    }
                    factored.solve_in_place(cols, sh.len);
                    b.valid = true;
                }
            }
            self.route[j] = if b.valid {
                Route::Basis
            } else {
                n_direct += 1;
                Route::Direct(n_direct - 1)
            };
        }
        n_direct
    }

    /// `h_i . A^-1 N_j` for a wheel `i` with more than four shape entries (the modal bridge;
    /// every route of `j` is then direct).
    fn coupling_term_generic(&self, i: usize, j: usize, wheels: &[WheelCoupling]) -> f64 {
        let n = self.n_b;
        let (sh, h) = (&wheels[i].shape, &wheels[i].h);
        match self.route[j] {
            Route::Direct(s) => (0..sh.len).map(|q| h[q] * self.cols[(1 + s) * n + sh.idx[q]]).sum(),
            Route::Off => 0.0,
            // Bases exist only when every shape has at most four entries (then every wheel on
            // the deck has a pad and this function is not called).
            Route::Basis => {
                debug_assert!(false, "wheel {j} on a basis while wheel {i} has more than four shape entries");
                0.0
            }
        }
    }

    /// Compute [`Self::coupling`] and [`Self::load_term`] for the wheels in `wheels`
    /// (those with an empty shape are off the deck).
    pub fn couple(&mut self, factored: &mut dyn FactoredMatrix, wheels: &[WheelCoupling]) {
        let (n, n_c) = (self.n_b, self.n_c);
        let n_direct = self.route_wheels(factored, wheels);
        let used = &mut self.cols[..n * (1 + n_direct)];
        used[n..].fill(0.0);
        for (j, w) in wheels.iter().enumerate() {
            if let Route::Direct(s) = self.route[j] {
                let col = &mut used[(1 + s) * n..(2 + s) * n];
                for q in 0..w.shape.len {
                    col[w.shape.idx[q]] += w.shape.n[q];
                }
            }
        }
        factored.solve_in_place(used, 1 + n_direct);
        for (p, w) in self.pad.iter_mut().zip(wheels) {
            *p = Pad4::of(w);
        }
        self.coupling.fill(0.0);
        self.load_term.fill(0.0);
        let (x0, ys) = self.cols.split_at(n);
        for i in 0..n_c {
            if self.route[i] == Route::Off {
                continue;
            }
            let Some(pi) = self.pad[i] else {
                let (sh, h) = (&wheels[i].shape, &wheels[i].h);
                self.load_term[i] = (0..sh.len).map(|q| h[q] * x0[sh.idx[q]]).sum();
                for j in 0..n_c {
                    self.coupling[i * n_c + j] = self.coupling_term_generic(i, j, wheels);
                }
                continue;
            };
            self.load_term[i] = pi.h_dot(x0);
            for j in 0..n_c {
                self.coupling[i * n_c + j] = match self.route[j] {
                    Route::Off => 0.0,
                    Route::Direct(s) => pi.h_dot(&ys[s * n..(s + 1) * n]),
                    Route::Basis => {
                        // A basis wheel has at most four entries, so a pad; unused columns are zero.
                        let (c, nj) = (&self.basis[j].cols, self.pad[j].map_or([0.0; 4], |p| p.n));
                        (nj[0] * pi.h_dot(&c[..n]) + nj[1] * pi.h_dot(&c[n..2 * n])) + (nj[2] * pi.h_dot(&c[2 * n..3 * n]) + nj[3] * pi.h_dot(&c[3 * n..4 * n]))
                    }
                };
            }
        }
    }

    /// The structure's new state: `a_b = x0 - sum_j phi_j Y_j` from the contact force
    /// corrections `phi` (after [`Self::couple`] with the same wheels), and the Newmark
    /// correctors `y = y~ + beta dt^2 a_b`, `v = v~ + gamma dt a_b`, into `state = (y, v, a)`
    /// from `pred = (y~, v~)`.
    ///
    /// With at most two wheels on the deck, both on their bases (the common case), it is one
    /// pass over the rows (the basis updates and the correctors fused); otherwise a pass per
    /// wheel and one for the correctors. The sums are the same, in the same order, either way.
    pub fn accelerations_and_correct(&mut self, phi: &[f64], p: &NewmarkParams, pred: (&[f64], &[f64]), state: (&mut [f64], &mut [f64], &mut [f64])) {
        let n = self.n_b;
        let (kb, kg) = (p.k_coef(), p.c_coef());
        let (yp, vp) = (&pred.0[..n], &pred.1[..n]);
        let (y, v, a) = (&mut state.0[..n], &mut state.1[..n], &mut state.2[..n]);
        // Basis wheels' four column coefficients and index, in wheel order (fused only if
        // every wheel on the deck is one of at most two such).
        let mut groups: [([f64; 4], usize); 2] = [([0.0; 4], 0); 2];
        let mut n_groups = 0;
        let mut fusable = true;
        for (j, &f) in phi.iter().enumerate() {
            match self.route[j] {
                Route::Off => {}
                Route::Direct(_) => fusable = false,
                Route::Basis => {
                    if n_groups == 2 {
                        fusable = false;
                    } else {
                        let nj = self.pad[j].map_or([0.0; 4], |p| p.n);
                        groups[n_groups] = ([f * nj[0], f * nj[1], f * nj[2], f * nj[3]], j);
                        n_groups += 1;
                    }
                }
            }
        }
        let x0 = &self.cols[..n];
        if fusable {
            let cols = |j: usize| {
                let c = &self.basis[j].cols;
                (&c[..n], &c[n..2 * n], &c[2 * n..3 * n], &c[3 * n..4 * n])
            };
            let correct = |m: usize, am: f64, y: &mut [f64], v: &mut [f64], a: &mut [f64]| {
                a[m] = am;
                y[m] = yp[m] + kb * am;
                v[m] = vp[m] + kg * am;
            };
            match n_groups {
                0 => (0..n).for_each(|m| correct(m, x0[m], y, v, a)),
                1 => {
                    let (c, j) = groups[0];
                    let (b0, b1, b2, b3) = cols(j);
                    for m in 0..n {
                        correct(m, x0[m] - (c[0] * b0[m] + c[1] * b1[m] + c[2] * b2[m] + c[3] * b3[m]), y, v, a);
                    }
                }
                _ => {
                    let ((c, j), (d, k)) = (groups[0], groups[1]);
                    let ((b0, b1, b2, b3), (e0, e1, e2, e3)) = (cols(j), cols(k));
                    for m in 0..n {
                        let first = x0[m] - (c[0] * b0[m] + c[1] * b1[m] + c[2] * b2[m] + c[3] * b3[m]);
                        correct(m, first - (d[0] * e0[m] + d[1] * e1[m] + d[2] * e2[m] + d[3] * e3[m]), y, v, a);
                    }
                }
            }
            return;
        }
        a.copy_from_slice(x0);
        let ys = &self.cols[n..];
        for (j, &f) in phi.iter().enumerate() {
            match self.route[j] {
                Route::Off => {}
                Route::Direct(s) => a.iter_mut().zip(&ys[s * n..(s + 1) * n]).for_each(|(am, yc)| *am -= yc * f),
                Route::Basis => {
                    let nj = self.pad[j].map_or([0.0; 4], |p| p.n);
                    let c = [f * nj[0], f * nj[1], f * nj[2], f * nj[3]];
                    let b = &self.basis[j].cols;
                    let (b0, b1, b2, b3) = (&b[..n], &b[n..2 * n], &b[2 * n..3 * n], &b[3 * n..4 * n]);
                    for m in 0..n {
                        a[m] -= c[0] * b0[m] + c[1] * b1[m] + c[2] * b2[m] + c[3] * b3[m];
                    }
                }
            }
        }
        for m in 0..n {
            y[m] = yp[m] + kb * a[m];
            v[m] = vp[m] + kg * a[m];
        }
    }
}
