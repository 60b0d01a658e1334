//! What the recorder reads of a carrier whose coordinates are all of an FE deck's modes
//! (the spectral structure step, `structure/spectral_carrier.rs`): its physical output
//! functionals as dense modal rows, and the deck-peak scan over the nodes in modal form.
//!
//! Decisions:
//! - Every functional `sum_t c_t y[i_t]` of the physical DOFs becomes the row
//!   `sum_t c_t Phi[i_t, :]` once per run; a position's w, w', w'' are one pass over its row.
//! - The deck-peak scan needs `|w|` at every node only on a step that can raise the peak.
//!   With `S = sum_k c_k |q_k|` (`c_k`: the largest `|Phi|` of mode `k` over the nodes) no node
//!   exceeds `S`, so a step with `S` (plus a round-off margin) at or below the peak reads no
//!   node. Otherwise the first [`LEAD`] modes are summed at every node and the rest bounded by
//!   their part of `S`; only nodes whose bound passes the peak are evaluated in full. The
//!   margin covers the round-off of the full sums (`4 n eps S`), so the peak, its node and its
//!   time are exactly those of evaluating every node every step (the first node in node order
//!   that raises it).

use crate::structure::SpectralModes;

/// Modes summed exactly at every node before the bound (the low modes carry the deflection).
const LEAD: usize = 4;

/// The recorder's functionals in modal form (see the module doc).
#[derive(Debug, Clone)]
pub(super) struct ModalReadout {
    n: usize,
    /// Per output position: the displacement and the bending-moment rows (n each).
    disp: Vec<f64>,
    moment: Vec<f64>,
    /// Every node's w row (zero for a restrained node).
    nodes: Vec<f64>,
    /// Nodes that read a coordinate, in node order.
    free: Vec<usize>,
    /// `lead[k * free.len() + i]`: mode `k < LEAD` of free node `i`.
    lead: Vec<f64>,
    /// Per mode, the largest `|Phi|` over the nodes.
    cmax: Vec<f64>,
    partial: Vec<f64>,
}

use crate::linalg::lanes::{abs_weighted_sum, dot, dot3};

impl ModalReadout {
    /// From the term lists of the recorder's position (displacement, moment) and node
    /// functionals.
    pub(super) fn new(modes: &SpectralModes, disp: &[&[(usize, f64)]], moment: &[&[(usize, f64)]], nodes: &[&[(usize, f64)]]) -> ModalReadout {
        let n = modes.n();
        let rows = |fs: &[&[(usize, f64)]]| fs.iter().flat_map(|t| modes.modal_row(t)).collect::<Vec<f64>>();
        let node_rows = rows(nodes);
        let free: Vec<usize> = (0..nodes.len()).filter(|&i| !nodes[i].is_empty()).collect();
        let lead_n = LEAD.min(n);
        let mut lead = vec![0.0; lead_n * free.len()];
        let mut cmax = vec![0.0f64; n];
        for (f, &i) in free.iter().enumerate() {
            let row = &node_rows[i * n..(i + 1) * n];
            for k in 0..n {
                cmax[k] = cmax[k].max(row[k].abs());
            }
            for k in 0..lead_n {
                lead[k * free.len() + f] = row[k];
            }
        }
        ModalReadout { n, disp: rows(disp), moment: rows(moment), nodes: node_rows, partial: vec![0.0; free.len()], free, lead, cmax }
    }

    /// The displacement, velocity and acceleration (one pass over each row) and the bending
    /// moment at the `n_p` output positions into `pv[0..4 n_p]` (quantity-major, as the
    /// recorder's row).
    pub(super) fn positions(&self, y: &[f64], yd: &[f64], ydd: &[f64], pv: &mut [f64], n_p: usize) {
        let n = self.n;
        let (y, yd, ydd) = (&y[..n], &yd[..n], &ydd[..n]);
        for p in 0..n_p {
            [pv[p], pv[n_p + p], pv[2 * n_p + p]] = dot3(&self.disp[p * n..(p + 1) * n], y, yd, ydd);
            pv[3 * n_p + p] = dot(&self.moment[p * n..(p + 1) * n], y);
        }
    }

    /// The deck-peak scan of one step: `Some((node, w))` of the node that raises the peak
    /// `peak_abs` (-1 before the first step: every node is read), `None` if none does.
    pub(super) fn scan(&mut self, y: &[f64], peak_abs: f64) -> Option<(usize, f64)> {
        let n = self.n;
        let y = &y[..n];
        let mut best: Option<(usize, f64)> = None;
        let mut peak = peak_abs;
        if peak_abs < 0.0 {
            for i in 0..self.nodes.len() / n.max(1) {
                let w = dot(&self.nodes[i * n..(i + 1) * n], y);
                if w.abs() > peak {
                    peak = w.abs();
                    best = Some((i, w));
                }
            }
            return best;
        }
        let lead_n = LEAD.min(n);
        let head = abs_weighted_sum(&self.cmax[..lead_n], &y[..lead_n]);
        let tail = abs_weighted_sum(&self.cmax[lead_n..], &y[lead_n..]);
        let total = head + tail;
        let margin = 4.0 * n as f64 * f64::EPSILON * total;
        if total + margin <= peak {
            return None;
        }
        let nf = self.free.len();
        let part = &mut self.partial[..nf];
        part.fill(0.0);
        for k in 0..lead_n {
            let (col, yk) = (&self.lead[k * nf..(k + 1) * nf], y[k]);
            part.iter_mut().zip(col).for_each(|(p, c)| *p += c * yk);
        }
        for (f, &i) in self.free.iter().enumerate() {
            if part[f].abs() + tail + margin > peak {
                let w = dot(&self.nodes[i * n..(i + 1) * n], y);
                if w.abs() > peak {
                    peak = w.abs();
                    best = Some((i, w));
                }
            }
        }
        best
    }
}
