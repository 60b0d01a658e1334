//! All modes of an FE deck in bending with the Newmark constants of one time step, and the
//! element blocks of `A^-1 = Phi D^-1 Phi^T`: what the spectral structure step
//! (`spectral_carrier.rs`) and the recorder's modal readout read (module doc there).

use super::R;
use crate::error::Result;
use crate::integrate::Newmark;
use crate::structure::fe::FeBeam;

/// All modes of an FE deck with the Newmark constants of one time step (prepared once).
#[derive(Debug, Clone)]
pub struct SpectralModes {
    pub(super) n: usize,
    /// `Phi`, row-major by physical DOF: `phi[i * n + k] = Phi[i, k]` [1/sqrt(kg)].
    pub(super) phi: Vec<f64>,
    /// `x0_k = alpha_k q~_k + beta_k v~_k` [1/s^2], [1/s].
    pub(super) alpha: Vec<f64>,
    pub(super) beta: Vec<f64>,
    /// `1 / D_k` [-].
    pub(super) d_inv: Vec<f64>,
    /// `sum_ik Phi[i, k]^2`: bounds the physical `|a|^2` by `|a_modal|^2` times it.
    pub(super) phi_frobenius2: f64,
    /// Each element's DOFs as a wheel's rows (free DOFs in shape order, padded with the
    /// first) and their count.
    pub(super) elem_keys: Vec<([usize; R], usize)>,
    /// Each element's shape entries as local Hermite functions (`FeBeam::bending_element_locals`,
    /// padded with 0), and its left node, length and `1 / length` (the values `hermite_shape`
    /// forms from the nodes at every call) [m], [m], [1/m].
    pub(super) elem_locals: Vec<[usize; R]>,
    pub(super) elem_geometry: Vec<(f64, f64, f64)>,
    /// The `R x R` blocks of `A^-1` between two elements' rows: `blocks[ej * n_el + ei][q * R
    /// + r] = A^-1[key_ej[r], key_ei[q]]` (by column, so a wheel pair's `A^-1 N_i` at wheel
    /// `j`'s rows is four two-lane combinations of contiguous entries).
    pub(super) blocks: Vec<[f64; R * R]>,
}

impl SpectralModes {
    /// The modes of `fe`'s assembled M and K and the step constants of `newmark`.
    pub fn new(fe: &FeBeam, newmark: &Newmark) -> Result<SpectralModes> {
        let n = fe.n_free();
        let (w2, phi) = crate::structure::eigen::lowest_modes(fe, n, true)?;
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
        // `A^-1 = Phi D^-1 Phi^T`, row-major `n x n` [1/kg]: kept as its element blocks.
        // Entry (i, j) is `sum_k (Phi[i, k] D^-1_k) Phi[j, k]`, a sum over the modes in the
        // four-lane order of every modal sum (`lanes::dot`); the first products are formed
        // once per row, and the sums run over contiguous rows.
        let scaled: Vec<f64> = (0..n * n).map(|ik| rows[ik] * d_inv[ik % n]).collect();
        let mut a_inv = vec![0.0; n * n];
        for (i, out) in a_inv.chunks_exact_mut(n.max(1)).enumerate().take(n) {
            let si = &scaled[i * n..(i + 1) * n];
            for (o, rj) in out.iter_mut().zip(rows.chunks_exact(n.max(1))) {
                *o = crate::linalg::lanes::dot(si, rj);
            }
        }
        let phi_frobenius2 = rows.iter().map(|x| x * x).sum();
        let n_el = fe.n_elements();
        let elem_keys: Vec<([usize; R], usize)> = (0..n_el)
            .map(|e| {
                let (mut key, len) = fe.bending_element_dofs(e);
                for r in len..R {
                    key[r] = key[0];
                }
                (key, len)
            })
            .collect();
        let elem_locals = (0..n_el).map(|e| fe.bending_element_locals(e).0).collect();
        let nx = fe.node_x();
        let elem_geometry = (0..n_el)
            .map(|e| {
                let l = nx[e + 1] - nx[e];
                (nx[e], l, 1.0 / l)
            })
            .collect();
        let mut blocks = vec![[0.0; R * R]; n_el * n_el];
        for (ej, (kj, _)) in elem_keys.iter().enumerate() {
            for (ei, (ki, _)) in elem_keys.iter().enumerate() {
                for q in 0..R {
                    for r in 0..R {
                        blocks[ej * n_el + ei][q * R + r] = a_inv[kj[r] * n + ki[q]];
                    }
                }
            }
        }
        Ok(SpectralModes { n, phi: rows, alpha, beta, d_inv, phi_frobenius2, elem_keys, elem_locals, elem_geometry, blocks })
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

impl SpectralModes {
    /// The four rows of `Phi` at a wheel's DOFs.
    #[inline]
    pub(super) fn rows4(&self, key: &[usize; R]) -> [&[f64]; R] {
        let n = self.n;
        debug_assert!(key.iter().all(|&i| i < n.max(1)) && self.phi.len() == n * n);
        // SAFETY: every key a wheel holds is a free DOF of the deck, `< n` (`elem_keys`, or
        // checked by `restore_state`), or 0 with `n == 0` (an empty row); `phi` is `n x n`.
        // (The checked form cost ~8 instructions a row, up to 16 rows a step.)
        let row = |i: usize| unsafe { std::slice::from_raw_parts(self.phi.as_ptr().add(i * n), n) };
        [row(key[0]), row(key[1]), row(key[2]), row(key[3])]
    }
    /// [`Self::rows4`] as pointers to the rows' first entries (each row `n` entries).
    #[inline]
    pub(super) fn row_ptrs4(&self, key: &[usize; R]) -> [*const f64; R] {
        let n = self.n;
        debug_assert!(key.iter().all(|&i| i < n.max(1)) && self.phi.len() == n * n);
        // `wrapping_add`: no dereference here (the callers read `n` entries, `rows4`'s bound).
        let p = self.phi.as_ptr();
        [p.wrapping_add(key[0] * n), p.wrapping_add(key[1] * n), p.wrapping_add(key[2] * n), p.wrapping_add(key[3] * n)]
    }
}
