//! What the recorder reads of a carrier whose coordinates are all of an FE deck's modes
//! (the spectral structure step, `structure/spectral_carrier.rs`): its physical output
//! functionals as dense modal rows, and the deck-peak scan over the nodes in modal form.
//!
//! Decisions:
//! - Every functional `sum_t c_t y[i_t]` of the physical DOFs becomes the row
//!   `sum_t c_t Phi[i_t, :]` once per run; a position's w, w', w'' and its bending moment are
//!   one pass over the modes ([`ModalReadout::positions_and_tail`]: the position's two rows and the
//!   three state vectors loaded once, four four-lane sums, AVX where present), with the same
//!   sums in the same order as `dot3` and `dot` of `linalg/lanes.rs` (tested bit for bit):
//!   every modal sum of a displacement, here and at the nodes, follows that module's one rule.
//! - The deck-peak scan needs `|w|` at every node only on a step that can raise the peak.
//!   With `c_k` the largest `|Phi|` of mode `k` over the nodes, `S = sum_k c_k |q_k|` bounds
//!   every node, so a step with `S` (plus a round-off margin) at or below the peak reads no
//!   node. Otherwise the nodes are walked in decreasing `|Phi_i0|` (mode 0, the first bending
//!   mode, carries the deflection): node `i` is bounded by `|Phi_i0| |q_0| + sum_{k>=1} c_k
//!   |q_k|`, so the walk stops at the first node whose bound is at or below the peak (every
//!   later one has a smaller bound). A walked node has its first [`LEAD`] modes summed and the
//!   rest bounded by their part of `S`; only a node whose bound passes the peak is summed in
//!   full. The margin covers the round-off of the full sums and of the bounds (`4 n eps S`),
//!   so the peak, its node and its time are exactly those of evaluating every node every step
//!   in node order (of the nodes above the old peak, the largest `|w|`, the first in node order
//!   among equal ones; tested against that scan). While the peak rises (half of a crossing)
//!   this reads the few nodes near the deflection's crest instead of every node's leading
//!   modes.
//! - The bound's tail `sum_{k>=LEAD} c_k |q_k|` is summed in the positions' pass over the
//!   modes when that pass runs ([`ModalReadout::positions_and_tail`]: the displacement is
//!   loaded there anyway), in the same four-lane order as the scan's own sum, so the bound is
//!   the same number either way.

use crate::structure::SpectralModes;

/// Modes summed exactly at a walked node before the bound (the low modes carry the deflection).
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
    /// The nodes that read a coordinate, in decreasing `|Phi_i0|` (node order among equal
    /// ones), with `|Phi_i0|` and the node's first [`LEAD`] modes (`lead[r][k]` for the
    /// `r`-th node of the walk).
    walk: Vec<usize>,
    walk_a0: Vec<f64>,
    lead: Vec<[f64; LEAD]>,
    /// Per mode, the largest `|Phi|` over the nodes.
    cmax: Vec<f64>,
}

use crate::linalg::lanes::{self, abs_weighted_sum, combine, dot, Quad};

impl ModalReadout {
    /// From the term lists of the recorder's position (displacement, moment) and node
    /// functionals.
    pub(super) fn new(modes: &SpectralModes, disp: &[&[(usize, f64)]], moment: &[&[(usize, f64)]], nodes: &[&[(usize, f64)]]) -> ModalReadout {
        let n = modes.n();
        let rows = |fs: &[&[(usize, f64)]]| fs.iter().flat_map(|t| modes.modal_row(t)).collect::<Vec<f64>>();
        let node_rows = rows(nodes);
        let mut walk: Vec<usize> = (0..nodes.len()).filter(|&i| !nodes[i].is_empty()).collect();
        let mut cmax = vec![0.0f64; n];
        for &i in &walk {
            for (c, p) in cmax.iter_mut().zip(&node_rows[i * n..(i + 1) * n]) {
                *c = c.max(p.abs());
            }
        }
        let a0 = |i: usize| if n > 0 { node_rows[i * n].abs() } else { 0.0 };
        // Stable: node order among equal `|Phi_i0|`.
        walk.sort_by(|&a, &b| a0(b).total_cmp(&a0(a)));
        let walk_a0 = walk.iter().map(|&i| a0(i)).collect();
        let lead_n = LEAD.min(n);
        let mut lead = vec![[0.0; LEAD]; walk.len()];
        for (r, &i) in walk.iter().enumerate() {
            lead[r][..lead_n].copy_from_slice(&node_rows[i * n..i * n + lead_n]);
        }
        ModalReadout { n, disp: rows(disp), moment: rows(moment), nodes: node_rows, walk, walk_a0, lead, cmax }
    }

    /// The displacement, velocity and acceleration and the bending moment at the `n_p` output
    /// positions into `pv[0..4 n_p]` (quantity-major, as the recorder's row), and the
    /// deck-peak scan's tail `sum_{k>=LEAD} c_k |y_k|` summed in the first position's pass
    /// (bit for bit the sum [`ModalReadout::scan`] makes).
    // Inlined into the recorder (one test and one call a step); the bodies stay out of line.
    #[inline]
    pub(super) fn positions_and_tail(&self, y: &[f64], yd: &[f64], ydd: &[f64], pv: &mut [f64], n_p: usize) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is present (checked).
            return unsafe { self.positions_and_tail_avx(y, yd, ydd, pv, n_p) };
        }
        self.positions_and_tail_portable(y, yd, ydd, pv, n_p)
    }

    /// [`ModalReadout::positions_and_tail`] where AVX is not present: SSE2 on x86_64, the scalar lanes
    /// elsewhere (the same bits).
    #[inline(never)]
    fn positions_and_tail_portable(&self, y: &[f64], yd: &[f64], ydd: &[f64], pv: &mut [f64], n_p: usize) -> f64 {
        #[cfg(target_arch = "x86_64")]
        return self.positions_and_tail_with::<lanes::Sse2>(y, yd, ydd, pv, n_p);
        #[cfg(not(target_arch = "x86_64"))]
        return self.positions_and_tail_with::<lanes::Scalar>(y, yd, ydd, pv, n_p);
    }

    /// [`ModalReadout::positions_and_tail`] compiled for AVX (the sums inline, one test a call).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline(never)]
    unsafe fn positions_and_tail_avx(&self, y: &[f64], yd: &[f64], ydd: &[f64], pv: &mut [f64], n_p: usize) -> f64 {
        self.positions_and_tail_with::<lanes::Avx>(y, yd, ydd, pv, n_p)
    }

    /// The body of [`ModalReadout::positions_and_tail`] in the register form `V` (which the
    /// CPU has: the callers'), the sums of [`dot3_and_dot_tail`] and `lanes::sums`.
    #[inline(always)]
    fn positions_and_tail_with<V: Quad>(&self, y: &[f64], yd: &[f64], ydd: &[f64], pv: &mut [f64], n_p: usize) -> f64 {
        let n = self.n;
        let (y, yd, ydd) = (&y[..n], &yd[..n], &ydd[..n]);
        let pv = &mut pv[..4 * n_p];
        if n_p == 0 {
            return self.tail(y);
        }
        let (d, m, c) = (&self.disp[..n], &self.moment[..n], &self.cmax[..n]);
        // SAFETY: every slice holds `n` entries; `V` is a form the CPU has (the callers').
        let (v, tail) = unsafe { dot3_and_dot_tail_with::<V>(d, m, y, yd, ydd, c) };
        [pv[0], pv[n_p], pv[2 * n_p], pv[3 * n_p]] = v;
        for p in 1..n_p {
            let (d, m) = (&self.disp[p * n..(p + 1) * n], &self.moment[p * n..(p + 1) * n]);
            // SAFETY: as above.
            [pv[p], pv[n_p + p], pv[2 * n_p + p], pv[3 * n_p + p]] = unsafe { lanes::sums_with::<V, 4>([(d, y), (d, yd), (d, ydd), (m, y)], n) };
        }
        tail
    }

    /// The scan's tail `sum_{k>=LEAD} c_k |y_k|` (four lanes, `linalg/lanes.rs`).
    fn tail(&self, y: &[f64]) -> f64 {
        let lead_n = LEAD.min(self.n);
        abs_weighted_sum(&self.cmax[lead_n..], &y[lead_n..self.n])
    }

    /// The displacement alone at the `n_p` output positions into `pv[0..n_p]` (the same values
    /// as [`ModalReadout::positions_and_tail`]).
    pub(super) fn displacements(&self, y: &[f64], pv: &mut [f64], n_p: usize) {
        let n = self.n;
        let y = &y[..n];
        for (p, v) in pv[..n_p].iter_mut().enumerate() {
            *v = dot(&self.disp[p * n..(p + 1) * n], y);
        }
    }

    /// The deck-peak scan of one step: `Some((node, w))` of the node that raises the peak
    /// `peak_abs` (-1 before the first step: every node is read), `None` if none does.
    pub(super) fn scan(&self, y: &[f64], peak_abs: f64) -> Option<(usize, f64)> {
        if peak_abs < 0.0 || self.n == 0 {
            return self.scan_all(&y[..self.n], peak_abs);
        }
        self.scan_with_tail(y, peak_abs, self.tail(y))
    }

    /// [`ModalReadout::scan`] with its tail already summed
    /// ([`ModalReadout::positions_and_tail`]).
    // Inlined into the recorder (one test and one call a step); the bodies stay out of line.
    #[inline]
    pub(super) fn scan_with_tail(&self, y: &[f64], peak_abs: f64, tail: f64) -> Option<(usize, f64)> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: AVX is present (checked).
            return unsafe { self.scan_with_tail_avx(y, peak_abs, tail) };
        }
        self.scan_with_tail_portable(y, peak_abs, tail)
    }

    /// [`ModalReadout::scan_with_tail`] where AVX is not present: SSE2 on x86_64, the scalar lanes
    /// elsewhere (the same bits).
    #[inline(never)]
    fn scan_with_tail_portable(&self, y: &[f64], peak_abs: f64, tail: f64) -> Option<(usize, f64)> {
        #[cfg(target_arch = "x86_64")]
        return self.scan_with_tail_with::<lanes::Sse2>(y, peak_abs, tail);
        #[cfg(not(target_arch = "x86_64"))]
        return self.scan_with_tail_with::<lanes::Scalar>(y, peak_abs, tail);
    }

    /// [`ModalReadout::scan_with_tail`] compiled for AVX (a node's full sum inline).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline(never)]
    unsafe fn scan_with_tail_avx(&self, y: &[f64], peak_abs: f64, tail: f64) -> Option<(usize, f64)> {
        self.scan_with_tail_with::<lanes::Avx>(y, peak_abs, tail)
    }

    /// The body of [`ModalReadout::scan_with_tail`] in the register form `V` (which the CPU
    /// has: the callers'); a node's full sum is `lanes::dot`'s.
    #[inline(always)]
    fn scan_with_tail_with<V: Quad>(&self, y: &[f64], peak_abs: f64, tail: f64) -> Option<(usize, f64)> {
        let n = self.n;
        let y = &y[..n];
        if peak_abs < 0.0 || n == 0 {
            return self.scan_all(y, peak_abs);
        }
        let lead_n = LEAD.min(n);
        // S = c_0 |q_0| + (modes 1..LEAD) + tail (modes LEAD..): sums of non-negative terms.
        let mut mid = 0.0;
        for k in 1..lead_n {
            mid += self.cmax[k] * y[k].abs();
        }
        let after0 = mid + tail;
        let y0 = y[0].abs();
        let total = self.cmax[0] * y0 + after0;
        let margin = 4.0 * n as f64 * f64::EPSILON * total;
        if total + margin <= peak_abs {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        let mut best_abs = peak_abs;
        // The leading modes as a fixed-size row (zero-padded when `n < LEAD`, as the walk's
        // rows are: a padded term adds `0 x 0 = +0`, which can only turn a `-0` part into
        // `+0`, and only `|part|` is used).
        let y_lead: [f64; LEAD] = match y.first_chunk::<LEAD>() {
            Some(head) => *head,
            None => std::array::from_fn(|k| if k < lead_n { y[k] } else { 0.0 }),
        };
        for ((&i, &a0), lead) in self.walk.iter().zip(&self.walk_a0).zip(&self.lead) {
            if a0 * y0 + after0 + margin <= peak_abs {
                break;
            }
            let mut part = 0.0;
            for (c, q) in lead.iter().zip(&y_lead) {
                part += c * q;
            }
            if part.abs() + tail + margin > peak_abs {
                // SAFETY: both slices hold `n` entries; the callers' `V`.
                let [w] = unsafe { lanes::sums_with::<V, 1>([(&self.nodes[i * n..(i + 1) * n], y)], n) };
                // The largest |w| above the old peak, the first node among equal ones.
                if w.abs() > best_abs || (w.abs() == best_abs && best.is_some_and(|(b, _)| i < b)) {
                    best_abs = w.abs();
                    best = Some((i, w));
                }
            }
        }
        best
    }

    /// Every node read, in node order (the first step, and the reference of the tests).
    fn scan_all(&self, y: &[f64], peak_abs: f64) -> Option<(usize, f64)> {
        let n = self.n;
        let mut best: Option<(usize, f64)> = None;
        let mut peak = peak_abs;
        for i in 0..self.nodes.len() / n.max(1) {
            let w = dot(&self.nodes[i * n..(i + 1) * n], y);
            if w.abs() > peak {
                peak = w.abs();
                best = Some((i, w));
            }
        }
        best
    }
}

/// `[d . y, d . yd, d . ydd, m . y]` in one pass over the modes: the four-lane sums of
/// `linalg/lanes.rs` (`lanes::sums`), so each equals `dot3` / `dot` bit for bit.
#[cfg(test)]
fn dot3_and_dot(d: &[f64], m: &[f64], y: &[f64], yd: &[f64], ydd: &[f64]) -> [f64; 4] {
    let n = y.len();
    lanes::sums([(d, y), (d, &yd[..n]), (d, &ydd[..n]), (m, y)])
}

/// [`dot3_and_dot`] and `sum_{k>=LEAD} c_k |y_k|` in the same pass, in the form the CPU has
/// (`positions_and_tail` inlines the body of its form; this is the tests' entry):
/// the tail in the lanes of `abs_weighted_sum(&c[LEAD..], &y[LEAD..])` (`LEAD` is a multiple
/// of four, so mode `k` is in lane `k mod 4` in both), so both equal theirs bit for bit.
#[cfg(test)]
fn dot3_and_dot_tail(d: &[f64], m: &[f64], y: &[f64], yd: &[f64], ydd: &[f64], c: &[f64]) -> ([f64; 4], f64) {
    let n = y.len();
    let (d, mo, yd, ydd, c) = (&d[..n], &m[..n], &yd[..n], &ydd[..n], &c[..n]);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present (checked); every slice holds `n` entries.
        return unsafe { dot3_and_dot_tail_avx(d, mo, y, yd, ydd, c) };
    }
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86_64; every slice holds `n` entries.
    return unsafe { dot3_and_dot_tail_with::<lanes::Sse2>(d, mo, y, yd, ydd, c) };
    #[cfg(not(target_arch = "x86_64"))]
    // SAFETY: the scalar form; every slice holds `n` entries.
    return unsafe { dot3_and_dot_tail_with::<lanes::Scalar>(d, mo, y, yd, ydd, c) };
}

#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx")]
unsafe fn dot3_and_dot_tail_avx(d: &[f64], m: &[f64], y: &[f64], yd: &[f64], ydd: &[f64], c: &[f64]) -> ([f64; 4], f64) {
    // SAFETY: AVX present (the caller's test); the caller's bounds.
    unsafe { dot3_and_dot_tail_with::<lanes::Avx>(d, m, y, yd, ydd, c) }
}

/// The body of [`dot3_and_dot_tail`] in the register form `V`.
///
/// # Safety
/// Every slice holds at least `y.len()` entries; `V` as `lanes::Quad`.
#[inline(always)]
unsafe fn dot3_and_dot_tail_with<V: Quad>(d: &[f64], mo: &[f64], y: &[f64], yd: &[f64], ydd: &[f64], c: &[f64]) -> ([f64; 4], f64) {
    let n = y.len();
    let m4 = n - n % 4;
    let lead = LEAD.min(m4);
    // SAFETY (whole body): loads at `k + 4 <= m4 <= n`; the caller's `V`.
    unsafe {
        let z = V::splat(0.0);
        let (mut a0, mut a1, mut a2, mut a3, mut a4) = (z, z, z, z, z);
        for k in (0..lead).step_by(4) {
            let (dv, yv) = (V::load(d, k), V::load(y, k));
            a0 = a0.add(dv.mul(yv));
            a1 = a1.add(dv.mul(V::load(yd, k)));
            a2 = a2.add(dv.mul(V::load(ydd, k)));
            a3 = a3.add(V::load(mo, k).mul(yv));
        }
        for k in (lead..m4).step_by(4) {
            let (dv, yv) = (V::load(d, k), V::load(y, k));
            a0 = a0.add(dv.mul(yv));
            a1 = a1.add(dv.mul(V::load(yd, k)));
            a2 = a2.add(dv.mul(V::load(ydd, k)));
            a3 = a3.add(V::load(mo, k).mul(yv));
            a4 = a4.add(V::load(c, k).mul(yv.abs()));
        }
        let mut l = [a0.lanes(), a1.lanes(), a2.lanes(), a3.lanes(), a4.lanes()];
        for k in m4..n {
            for (l, (r, v)) in l.iter_mut().zip([(d, y), (d, yd), (d, ydd), (mo, y)]) {
                l[k % 4] += r[k] * v[k];
            }
            if k >= LEAD {
                l[4][k % 4] += c[k] * y[k].abs();
            }
        }
        let s = l.map(combine);
        ([s[0], s[1], s[2], s[3]], s[4])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::lanes::dot3;

    #[test]
    fn the_fused_position_pass_equals_dot3_and_dot() {
        for n in 0..11usize {
            let v = |s: f64| (0..n).map(|k| ((k as f64 + 1.0) * s).sin() * 10f64.powi(-(k as i32))).collect::<Vec<f64>>();
            let (d, m, y, yd, ydd) = (v(0.3), v(1.1), v(2.3), v(-0.7), v(5.9));
            let [a, b, c, e] = dot3_and_dot(&d, &m, &y, &yd, &ydd);
            let [ra, rb, rc] = dot3(&d, &y, &yd, &ydd);
            assert_eq!([a, b, c, e].map(f64::to_bits), [ra, rb, rc, dot(&m, &y)].map(f64::to_bits), "n = {n}");
        }
    }

    /// The position pass with the tail in every register form the CPU has, bit for bit.
    #[test]
    fn the_pass_with_the_tail_gives_the_same_bits_in_every_form() {
        for n in 0..19usize {
            let v = |s: f64| (0..n).map(|k| ((k as f64 + 1.0) * s).sin() * 10f64.powi(-((k % 5) as i32))).collect::<Vec<f64>>();
            let (d, m, y, yd, ydd, c) = (v(0.3), v(1.1), v(2.3), v(-0.7), v(5.9), v(0.9).iter().map(|x| x.abs()).collect::<Vec<_>>());
            let bits = |(a, t): ([f64; 4], f64)| (a.map(f64::to_bits), t.to_bits());
            // SAFETY: every slice holds `n` entries; the scalar form.
            let want = bits(unsafe { dot3_and_dot_tail_with::<lanes::Scalar>(&d, &m, &y, &yd, &ydd, &c) });
            #[cfg(target_arch = "x86_64")]
            {
                // SAFETY: as above; SSE2 is part of x86_64.
                assert_eq!(bits(unsafe { dot3_and_dot_tail_with::<lanes::Sse2>(&d, &m, &y, &yd, &ydd, &c) }), want, "sse2, n = {n}");
                if std::arch::is_x86_feature_detected!("avx") {
                    // SAFETY: AVX is present (checked).
                    assert_eq!(bits(unsafe { dot3_and_dot_tail_avx(&d, &m, &y, &yd, &ydd, &c) }), want, "avx, n = {n}");
                }
            }
            assert_eq!(bits(dot3_and_dot_tail(&d, &m, &y, &yd, &ydd, &c)), want, "n = {n}");
        }
    }

    #[test]
    fn the_pass_with_the_tail_equals_the_pass_and_the_scans_tail() {
        for n in 0..11usize {
            let v = |s: f64| (0..n).map(|k| ((k as f64 + 1.0) * s).sin() * 10f64.powi(-(k as i32))).collect::<Vec<f64>>();
            let (d, m, y, yd, ydd, c) = (v(0.3), v(1.1), v(2.3), v(-0.7), v(5.9), v(0.9).iter().map(|x| x.abs()).collect::<Vec<_>>());
            let (four, tail) = dot3_and_dot_tail(&d, &m, &y, &yd, &ydd, &c);
            let lead_n = LEAD.min(n);
            assert_eq!(four.map(f64::to_bits), dot3_and_dot(&d, &m, &y, &yd, &ydd).map(f64::to_bits), "n = {n}");
            assert_eq!(tail.to_bits(), abs_weighted_sum(&c[lead_n..], &y[lead_n..]).to_bits(), "n = {n}");
        }
    }

    /// A readout over made-up node rows (a decaying sine basis on 13 nodes, two of them
    /// restrained), without modes.
    fn readout(n: usize) -> ModalReadout {
        let n_nodes = 13;
        let mut nodes = vec![0.0; n_nodes * n];
        for i in 1..n_nodes - 1 {
            for k in 0..n {
                nodes[i * n + k] = ((k + 1) as f64 * std::f64::consts::PI * i as f64 / (n_nodes - 1) as f64).sin() / (1 + k * k) as f64;
            }
        }
        // Mirrored nodes (i, 12 - i) have equal |w| in the symmetric modes (ties).
        let mut walk: Vec<usize> = (1..n_nodes - 1).collect();
        let mut cmax = vec![0.0f64; n];
        for &i in &walk {
            for k in 0..n {
                cmax[k] = cmax[k].max(nodes[i * n + k].abs());
            }
        }
        walk.sort_by(|&a, &b| nodes[b * n].abs().total_cmp(&nodes[a * n].abs()));
        let walk_a0 = walk.iter().map(|&i| nodes[i * n].abs()).collect();
        let lead_n = LEAD.min(n);
        let mut lead = vec![[0.0; LEAD]; walk.len()];
        for (r, &i) in walk.iter().enumerate() {
            lead[r][..lead_n].copy_from_slice(&nodes[i * n..i * n + lead_n]);
        }
        ModalReadout { n, disp: vec![], moment: vec![], nodes, walk, walk_a0, lead, cmax }
    }

    #[test]
    fn the_bounded_scan_equals_the_scan_of_every_node() {
        for n in [1usize, 3, 4, 6, 9] {
            let r = readout(n);
            let (mut peak_a, mut peak_b) = (-1.0f64, -1.0f64);
            let (mut at_a, mut at_b) = (None, None);
            for step in 0..400 {
                let t = step as f64 * 0.01;
                // A growing, travelling deflection with high-mode content; exact symmetry on
                // some steps (only the symmetric modes), so that mirrored nodes tie.
                let y: Vec<f64> = (0..n)
                    .map(|k| {
                        let sym = step % 7 == 0 && k % 2 == 1;
                        if sym {
                            0.0
                        } else {
                            (1.0 + t) * ((k as f64 + 1.0) * t + k as f64).cos() * 0.5f64.powi(k as i32)
                        }
                    })
                    .collect();
                if let Some((i, w)) = r.scan(&y, peak_a) {
                    peak_a = w.abs();
                    at_a = Some((i, w.to_bits(), step));
                }
                if let Some((i, w)) = r.scan_all(&y, peak_b) {
                    peak_b = w.abs();
                    at_b = Some((i, w.to_bits(), step));
                }
                assert_eq!(at_a, at_b, "n = {n}, step {step}");
            }
        }
    }
}
