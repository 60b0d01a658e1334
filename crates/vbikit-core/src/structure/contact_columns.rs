//! The columns a Newmark structure needs at the contacts in one coupled step: given the
//! right-hand side `r` and the wheels on the deck, the coupling terms `h_i . A_b^-1 N_j` and
//! `h_i . A_b^-1 r` of the contact system, and then the new accelerations
//! `a_b = A_b^-1 (r - sum_j N_j R_j)` from the solved contact forces `R`
//! (`structure/newmark_carrier.rs` turns them into the contact seam's `Hc` and `fc`).
//!
//! `[x0, Y_1 .. Y_on] = A_b^-1 [r, N_1 .. N_on]` are solved together, then
//! `h_i . Y_j`, `h_i . x0` and `a_b = x0 - sum_j R_j Y_j`.
//!
//! **Influence basis.** Inside one element a wheel's shape vector keeps its DOF set
//! `{p_1 .. p_N}` and only its values `n_q(x)` change, so `Y_j = sum_q n_q A^-1 e_{p_q}`: with
//! the `N` columns `B_j = A^-1 [e_{p_1} .. e_{p_N}]` solved once when the wheel enters the
//! element, `h_i . Y_j = sum_{p, q} h_ip n_jq B_j[p_ip, q]` costs `N^2` products and
//! `a_b = x0 - sum_q (R_j n_jq) B_j[:, q]` `N` vectorised axpys; the step's solve shrinks to
//! `x0` alone. A wheel uses its basis when its previous element lasted at least
//! [`BASIS_MIN_STEPS`] steps (or on entering the deck), else its column is solved directly
//! as above (fine meshes, fast vehicles: an element per step would cost `N` columns a step).
//! A modal structure's shape always has the same DOF set (every mode), so its basis is
//! solved once per wheel and kept.
//!
//! **Shape length.** The fixed-length kernels are generic over the shape length `N` (const
//! generics); [`ContactColumns`] is instantiated for the lengths in [`SHAPE_LENGTHS`] and the
//! carrier picks the smallest that holds the structure's longest shape (4: FE beams in
//! bending; 6: bending with torsion; up to 16: modal bridges). Longer shapes go through the
//! run-time-length path with every column solved directly.
//!
//! Decisions (measured, with the variants tried and dropped, in README_BENCH.md):
//! - The columns are column-major and go through the factor's multi-column solve
//!   ([`crate::linalg::banded::BandedLdlt::solve`] groups them four at a time, so their
//!   recurrences overlap).
//! - Wheels with at most `N` shape entries are copied once a step into fixed `N`-entry arrays
//!   padded with zero coefficients (`Pad`), so the coupling sums and the basis update are
//!   fixed-length, unrolled loops instead of loops over `len` with a bounds check per entry.
//! - With at most two wheels on the deck, both on their bases, `a_b` and the Newmark
//!   correctors are one pass over the rows ([`ContactColumns::accelerations_and_correct`]).
//! - The step's one-column solve of `x0` goes through the factor's four-row blocked sweeps
//!   (`linalg/band_blocked.rs`): a single column is one serial dependency chain, and the
//!   blocks shorten it four-fold.
//!
//! Nothing here allocates after construction.

use crate::integrate::Newmark;
use crate::linalg::FactoredMatrix;
use crate::structure::ShapeVec;

/// One wheel's contact data for the structure side (filled by the step each time step).
#[derive(Debug, Clone)]
pub struct WheelCoupling {
    /// Shape vector at the wheel (empty off the deck).
    pub shape: ShapeVec,
    /// `h_j`, entry by entry with `shape` (see `newmark_carrier.rs`).
    pub h: Vec<f64>,
}

/// A wheel uses its cached influence basis when its previous element lasted at least this
/// many steps (break-even is `N`: `N` basis columns against one column a step).
pub const BASIS_MIN_STEPS: usize = 8;

/// The shape lengths with fixed-length kernels, smallest first.
pub const SHAPE_LENGTHS: [usize; 5] = [4, 6, 8, 12, 16];

/// A wheel's shape vector and `h` with at most `N` entries, padded to `N` with zero
/// coefficients (at a repeated, valid index).
#[derive(Debug, Clone, Copy)]
struct Pad<const N: usize> {
    idx: [usize; N],
    n: [f64; N],
    h: [f64; N],
}

impl<const N: usize> Pad<N> {
    /// `None` if the shape has more than `N` entries (or none).
    #[inline]
    fn of(w: &WheelCoupling) -> Option<Pad<N>> {
        let sh = &w.shape;
        if sh.len == 0 || sh.len > N {
            return None;
        }
        // Element by element: `copy_from_slice` of a run-time length is a `memcpy` call.
        let mut p = Pad { idx: [sh.idx[0]; N], n: [0.0; N], h: [0.0; N] };
        for q in 0..sh.len {
            (p.idx[q], p.n[q], p.h[q]) = (sh.idx[q], sh.n[q], w.h[q]);
        }
        Some(p)
    }
    /// `h . col` (col indexed by structure DOF), summed in pairs (shorter add chains).
    #[inline]
    fn h_dot(&self, col: &[f64]) -> f64 {
        let mut acc = [0.0; 2];
        for q in 0..N {
            acc[q % 2] += self.h[q] * col[self.idx[q]];
        }
        acc[0] + acc[1]
    }
}

/// The `N` columns (each `n` long) of a column-major basis, as slices of exactly `n`
/// values, so the per-row kernels index them without bounds checks and vectorise over rows.
#[inline(always)]
fn columns<const N: usize>(cols: &[f64], n: usize) -> [&[f64]; N] {
    let mut it = cols.chunks_exact(n.max(1));
    std::array::from_fn(|_| it.next().unwrap_or(&[]))
}

/// `sum_q c[q] b[q][m]`.
#[inline(always)]
fn combination<const N: usize>(c: &[f64; N], b: &[&[f64]; N], m: usize) -> f64 {
    let mut acc = [0.0; 2];
    for q in 0..N {
        acc[q % 2] += c[q] * b[q][m];
    }
    acc[0] + acc[1]
}

/// A wheel's cached `A^-1 [e_{p_1} .. e_{p_len}]` (column-major `n_b x N`, unused columns
/// zero) and the run length bookkeeping that decides whether to use one.
#[derive(Debug, Clone)]
struct Basis<const N: usize> {
    idx: [usize; N],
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

/// Work buffers and results of the structure's contact columns (see the module doc), with
/// fixed-length kernels for shapes of at most `N` entries.
#[derive(Debug, Clone)]
pub struct ContactColumns<const N: usize> {
    n_b: usize,
    n_c: usize,
    /// Column-major `n_b x (1 + n_c)`: column 0 holds `r` on entry, then `x0`; then `Y_j` of
    /// the wheels solved directly, in slot order.
    cols: Vec<f64>,
    route: Vec<Route>,
    /// This step's padded shapes (`None`: off the deck or more than `N` entries).
    pad: Vec<Option<Pad<N>>>,
    basis: Vec<Basis<N>>,
    use_basis: bool,
    /// `h_i . A^-1 N_j`, row-major `n_c x n_c`: valid where both wheels are on the deck (the
    /// other entries are stale and never read).
    pub coupling: Vec<f64>,
    /// `h_i . A^-1 r` (valid for the wheels on the deck).
    pub load_term: Vec<f64>,
}

impl<const N: usize> ContactColumns<N> {
    /// `max_nnz`: the structure's largest shape vector (see [`crate::structure::Structure`]).
    pub fn new(n_b: usize, n_c: usize, max_nnz: usize) -> Self {
        let basis = Basis { idx: [0; N], len: 0, cols: vec![0.0; n_b * N], valid: false, run: 0, prev_run: usize::MAX };
        ContactColumns {
            n_b,
            n_c,
            cols: vec![0.0; n_b * (1 + n_c)],
            route: vec![Route::Off; n_c],
            pad: vec![None; n_c],
            basis: vec![basis; if max_nnz <= N { n_c } else { 0 }],
            use_basis: max_nnz <= N,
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

    /// Wheel `j` has left the structure (its shape is empty from this step until it is back):
    /// its route is off and its basis reset, once (what every step off it did before).
    pub fn leave(&mut self, j: usize) {
        if let Some(b) = self.basis.get_mut(j) {
            b.valid = false;
            b.run = 0;
        }
        self.route[j] = Route::Off;
        self.pad[j] = None;
    }

    /// Decide the route of each wheel in `live` (those with a shape, in contact order),
    /// refreshing bases of wheels that entered a new element. The others are off (see
    /// [`Self::leave`]).
    fn route_wheels(&mut self, factored: &mut dyn FactoredMatrix, wheels: &[WheelCoupling], live: &[usize]) -> usize {
        let n = self.n_b;
        let mut n_direct = 0;
        for &j in live {
            let sh = &wheels[j].shape;
            debug_assert!(sh.len > 0, "contact {j} is listed on the structure with an empty shape");
            if !self.use_basis {
                self.route[j] = Route::Direct(n_direct);
                n_direct += 1;
                continue;
            }
            let b = &mut self.basis[j];
            let same = b.len == sh.len && (0..sh.len).all(|q| b.idx[q] == sh.idx[q]);
            if same && (b.valid || b.run > 0) {
                b.run += 1;
            } else {
                b.prev_run = if b.len == 0 || b.run == 0 { usize::MAX } else { b.run };
                b.run = 1;
                b.len = sh.len;
                b.idx[..sh.len].copy_from_slice(&sh.idx[..sh.len]);
                b.valid = false;
                if b.prev_run >= BASIS_MIN_STEPS {
                    // Unused columns stay zero: the kernels always run `N`.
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

    /// `h_i . A^-1 N_j` for a wheel `i` with more than `N` shape entries (every route of `j`
    /// is then direct).
    fn coupling_term_generic(&self, i: usize, j: usize, wheels: &[WheelCoupling]) -> f64 {
        let n = self.n_b;
        let (sh, h) = (&wheels[i].shape, &wheels[i].h);
        match self.route[j] {
            Route::Direct(s) => (0..sh.len).map(|q| h[q] * self.cols[(1 + s) * n + sh.idx[q]]).sum(),
            Route::Off => 0.0,
            // Bases exist only when every shape has at most `N` entries (then every wheel on
            // the deck has a pad and this function is not called).
            Route::Basis => {
                debug_assert!(false, "wheel {j} on a basis while wheel {i} has more than {N} shape entries");
                0.0
            }
        }
    }

    /// Compute [`Self::coupling`] and [`Self::load_term`] for the wheels in `live` (the
    /// contacts on the structure, in contact order; the others have an empty shape): only
    /// their entries are written, the others are never read.
    pub fn couple(&mut self, factored: &mut dyn FactoredMatrix, wheels: &[WheelCoupling], live: &[usize]) {
        let (n, n_c) = (self.n_b, self.n_c);
        let n_direct = self.route_wheels(factored, wheels, live);
        let used = &mut self.cols[..n * (1 + n_direct)];
        used[n..].fill(0.0);
        for &j in live {
            let w = &wheels[j];
            if let Route::Direct(s) = self.route[j] {
                let col = &mut used[(1 + s) * n..(2 + s) * n];
                for q in 0..w.shape.len {
                    col[w.shape.idx[q]] += w.shape.n[q];
                }
            }
        }
        factored.solve_in_place(used, 1 + n_direct);
        for &j in live {
            self.pad[j] = Pad::of(&wheels[j]);
        }
        let (x0, ys) = self.cols.split_at(n);
        for &i in live {
            let Some(pi) = self.pad[i] else {
                let (sh, h) = (&wheels[i].shape, &wheels[i].h);
                self.load_term[i] = (0..sh.len).map(|q| h[q] * x0[sh.idx[q]]).sum();
                for &j in live {
                    self.coupling[i * n_c + j] = self.coupling_term_generic(i, j, wheels);
                }
                continue;
            };
            self.load_term[i] = pi.h_dot(x0);
            for &j in live {
                self.coupling[i * n_c + j] = match self.route[j] {
                    Route::Off => 0.0,
                    Route::Direct(s) => pi.h_dot(&ys[s * n..(s + 1) * n]),
                    Route::Basis => {
                        // A basis wheel has at most `N` entries, so a pad; unused columns are zero.
                        let (c, nj) = (&self.basis[j].cols, self.pad[j].map_or([0.0; N], |p| p.n));
                        let mut acc = [0.0; 2];
                        for q in 0..N {
                            acc[q % 2] += nj[q] * pi.h_dot(&c[q * n..(q + 1) * n]);
                        }
                        acc[0] + acc[1]
                    }
                };
            }
        }
    }

    /// The structure's new state: `a_b = x0 - sum_j R_j Y_j` from the contact forces `forces`
    /// (after [`Self::couple`] with the same wheels), and the Newmark correctors
    /// `y = y~ + beta dt^2 a_b`, `v = v~ + gamma dt a_b`, into `state = (y, v, a)` from
    /// `pred = (y~, v~)`.
    ///
    /// With at most two wheels on the deck, both on their bases (the common case), it is one
    /// pass over the rows (the basis updates and the correctors fused); otherwise a pass per
    /// wheel and one for the correctors. The sums are the same, in the same order, either way.
    pub fn accelerations_and_correct(
        &mut self,
        forces: &[f64],
        live: &[usize],
        p: &Newmark,
        pred: (&[f64], &[f64]),
        state: (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        let n = self.n_b;
        let (kb, kg) = (p.k_coef(), p.c_coef());
        let (yp, vp) = (&pred.0[..n], &pred.1[..n]);
        let (y, v, a) = (&mut state.0[..n], &mut state.1[..n], &mut state.2[..n]);
        // Basis wheels' column coefficients and index, in wheel order (fused only if every
        // wheel on the deck is one of at most two such).
        let mut groups: [([f64; N], usize); 2] = [([0.0; N], 0); 2];
        let mut n_groups = 0;
        let mut fusable = true;
        for &j in live {
            let f = forces[j];
            match self.route[j] {
                Route::Off => {}
                Route::Direct(_) => fusable = false,
                Route::Basis => {
                    if n_groups == 2 {
                        fusable = false;
                    } else {
                        let nj = self.pad[j].map_or([0.0; N], |p| p.n);
                        groups[n_groups] = (nj.map(|x| f * x), j);
                        n_groups += 1;
                    }
                }
            }
        }
        let x0 = &self.cols[..n];
        if fusable {
            let correct = |m: usize, am: f64, y: &mut [f64], v: &mut [f64], a: &mut [f64]| {
                a[m] = am;
                y[m] = yp[m] + kb * am;
                v[m] = vp[m] + kg * am;
            };
            if N == 4 {
                // Four explicit column slices: the loop over rows vectorises (the generic
                // form below measured ~0.1 k more instructions a step at N = 4).
                let four = |j: usize| {
                    let c = &self.basis[j].cols;
                    (&c[..n], &c[n..2 * n], &c[2 * n..3 * n], &c[3 * n..4 * n])
                };
                let coef = |c: &[f64; N]| [c[0], c[1], c[2], c[3]];
                match n_groups {
                    0 => (0..n).for_each(|m| correct(m, x0[m], y, v, a)),
                    1 => {
                        let (c, j) = (coef(&groups[0].0), groups[0].1);
                        let (b0, b1, b2, b3) = four(j);
                        for m in 0..n {
                            correct(m, x0[m] - (c[0] * b0[m] + c[1] * b1[m] + c[2] * b2[m] + c[3] * b3[m]), y, v, a);
                        }
                    }
                    _ => {
                        let (c, d) = (coef(&groups[0].0), coef(&groups[1].0));
                        let ((b0, b1, b2, b3), (e0, e1, e2, e3)) = (four(groups[0].1), four(groups[1].1));
                        for m in 0..n {
                            let first = x0[m] - (c[0] * b0[m] + c[1] * b1[m] + c[2] * b2[m] + c[3] * b3[m]);
                            correct(m, first - (d[0] * e0[m] + d[1] * e1[m] + d[2] * e2[m] + d[3] * e3[m]), y, v, a);
                        }
                    }
                }
                return;
            }
            match n_groups {
                0 => (0..n).for_each(|m| correct(m, x0[m], y, v, a)),
                1 => {
                    let (c, j) = groups[0];
                    let b: [&[f64]; N] = columns(&self.basis[j].cols, n);
                    for m in 0..n {
                        correct(m, x0[m] - combination(&c, &b, m), y, v, a);
                    }
                }
                _ => {
                    let ((c, j), (d, k)) = (groups[0], groups[1]);
                    let (b, e): ([&[f64]; N], [&[f64]; N]) = (columns(&self.basis[j].cols, n), columns(&self.basis[k].cols, n));
                    for m in 0..n {
                        let first = x0[m] - combination(&c, &b, m);
                        correct(m, first - combination(&d, &e, m), y, v, a);
                    }
                }
            }
            return;
        }
        a.copy_from_slice(x0);
        let ys = &self.cols[n..];
        for &j in live {
            let f = forces[j];
            match self.route[j] {
                Route::Off => {}
                Route::Direct(s) => a.iter_mut().zip(&ys[s * n..(s + 1) * n]).for_each(|(am, yc)| *am -= yc * f),
                Route::Basis => {
                    let nj = self.pad[j].map_or([0.0; N], |p| p.n);
                    let c = nj.map(|x| f * x);
                    let b: [&[f64]; N] = columns(&self.basis[j].cols, n);
                    for (m, am) in a.iter_mut().enumerate() {
                        *am -= combination(&c, &b, m);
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

impl<const N: usize> crate::checkpoint::RunState for ContactColumns<N> {
    /// Each wheel's influence basis and its run-length bookkeeping (the rest is rewritten
    /// every step).
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"COLS");
        w.bool(self.use_basis);
        w.usize(self.basis.len());
        for b in &self.basis {
            w.usizes(&b.idx);
            w.usize(b.len);
            w.f64s(&b.cols);
            w.bool(b.valid);
            w.usize(b.run);
            w.usize(b.prev_run);
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        r.tag(b"COLS")?;
        self.use_basis = r.bool()?;
        r.len_of("influence bases", self.basis.len())?;
        for b in &mut self.basis {
            r.usizes_into("basis index", &mut b.idx)?;
            b.len = r.usize()?;
            if b.len > N {
                return Err(crate::checkpoint::resume_error(b.len, format!("corrupt checkpoint: a basis holds at most {N} entries")));
            }
            r.f64s_into("basis columns", &mut b.cols)?;
            b.valid = r.bool()?;
            b.run = r.usize()?;
            b.prev_run = r.usize()?;
        }
        if b_idx_out_of_range(&self.basis, self.n_b) {
            return Err(crate::checkpoint::resume_error("basis index", "corrupt checkpoint: index beyond the structure's DOFs"));
        }
        Ok(())
    }
}

fn b_idx_out_of_range<const N: usize>(basis: &[Basis<N>], n_b: usize) -> bool {
    basis.iter().any(|b| b.idx.iter().any(|&i| i >= n_b.max(1)))
}
