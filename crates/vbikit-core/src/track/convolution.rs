//! The history part of the convolution recurrence: for the next step `n`, the displacement
//! every receiver (a contact) has from the forces of the steps before it,
//!
//! ```text
//! A_r(n) = sum_i sum_{k=1}^{K-1} h_ri[k] f_i[n-k]         f_i[m] = f0_i for m < 0
//! ```
//!
//! (the original vehicle–track–soil recurrence's history matrix `A(n)` applied to the force
//! history; the current term `h_ri[0] f_i[n]` is its `B(n)` and is the carrier's). `h_ri` are
//! Toeplitz kernels (`kernel.rs`: pairs moving at one constant speed), `K` lags long; before
//! the run the forces are taken at their initial values `f0` (the track was in its steady
//! state under them).
//!
//! Two engines give the same numbers:
//! - [`DirectHistory`]: the sum as written, `O(n K)` a step (`O(N^2)` for a kernel as long as
//!   the run): the reference.
//! - [`FastHistory`]: non-uniformly partitioned convolution. Lags `1 .. B` are summed directly
//!   each step; lags `[S, 2S)` for `S = B, 2B, 4B, ...` by FFT blocks of `S` forces: when a
//!   block is complete its linear convolution with that kernel segment (one real FFT of size
//!   `2S` per source, one product per pair, one inverse per receiver) is added to the future
//!   steps it reaches. A segment of size `S` starting at lag `S` is needed first exactly when
//!   its block completes, so nothing waits. Cost `O(log^2 K)` a step (amortised) instead of
//!   `O(K)`; equal to the direct sum to FFT round-off (tests: 1e-10 relative).
//!
//! Decisions:
//! - The prehistory is a precomputed suffix sum: `f0_i sum_{k > n} h_ri[k]`, the same in both
//!   engines.
//! - All buffers are allocated at construction; `push` and `history` allocate nothing. The
//!   force history is a window of the last `2 K + 1` steps at most (it slides by one copy of
//!   `K` rows every `K + 1` steps), so memory is flat in run length.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// Toeplitz kernels `h_ri[k]`, `k = 0 .. n_lags`, for `n_rcv` receivers and `n_src` sources
/// (`None`: the pair does not interact).
#[derive(Debug, Clone)]
pub struct Kernels {
    pub n_src: usize,
    pub n_rcv: usize,
    pub n_lags: usize,
    /// Index `r * n_src + i`.
    pub h: Vec<Option<Vec<f64>>>,
}

impl Kernels {
    pub fn get(&self, r: usize, i: usize) -> Option<&[f64]> {
        self.h[r * self.n_src + i].as_deref()
    }
    /// `sum_{k > n} h[k]` for `n = 0 .. n_lags` (the prehistory's weight at step `n`).
    fn tails(&self) -> Vec<Option<Vec<f64>>> {
        self.h
            .iter()
            .map(|h| {
                h.as_ref().map(|h| {
                    let mut t = vec![0.0; h.len() + 1];
                    for n in (0..h.len()).rev() {
                        t[n] = t[n + 1] + if n + 1 < h.len() { h[n + 1] } else { 0.0 };
                    }
                    t
                })
            })
            .collect()
    }
}

/// The history sum of the recurrence (see the module doc).
pub trait History: Send {
    /// Append the forces of the newest step, one per source.
    fn push(&mut self, f: &[f64]);
    /// `out[r] = A_r(n)` for the next step `n` (the number of steps pushed).
    fn history(&mut self, out: &mut [f64]);
    /// Number of steps pushed.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Save what the next steps read: the forces of the last `n_lags` steps (older ones are
    /// never read again) and the engine's own carried state (checkpoints, `checkpoint.rs`).
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter);
    /// Restore into a history freshly built for the same run.
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()>;
}

/// State both engines share: the kernels, the forces so far, the prehistory.
struct Common {
    k: Kernels,
    tails: Vec<Option<Vec<f64>>>,
    f0: Vec<f64>,
    /// `f[(m - base) * n_src + i]` for the steps `m = base .. n`: a window of the last steps
    /// (at least `n_lags`, at most `window` rows, so memory is flat in run length).
    f: Vec<f64>,
    base: usize,
    window: usize,
    n: usize,
}

impl Common {
    fn new(kernels: Kernels, f0: &[f64], n_steps: usize) -> Self {
        assert_eq!(f0.len(), kernels.n_src);
        let tails = kernels.tails();
        // Twice the kernel: the window slides (one copy of `n_lags` rows) every `n_lags` steps.
        let window = (n_steps + 1).min(2 * kernels.n_lags + 1).max(1);
        let f = Vec::with_capacity(window * kernels.n_src);
        Common { k: kernels, tails, f0: f0.to_vec(), f, base: 0, window, n: 0 }
    }
    fn push(&mut self, f: &[f64]) {
        let ns = self.k.n_src;
        debug_assert_eq!(f.len(), ns);
        if self.f.len() == self.window * ns {
            // Keep the last `n_lags` steps (the sums reach `n_lags - 1` back).
            let keep = self.k.n_lags.min(self.window);
            let drop = self.window - keep;
            self.f.copy_within(drop * ns.., 0);
            self.f.truncate(keep * ns);
            self.base += drop;
        }
        self.f.extend_from_slice(f);
        self.n += 1;
    }
    /// The forces of step `m` (one per source; `base <= m < n`).
    #[inline]
    fn forces_at(&self, m: usize) -> &[f64] {
        let ns = self.k.n_src;
        &self.f[(m - self.base) * ns..(m - self.base + 1) * ns]
    }
    /// Direct sum over lags `lo .. hi` (clipped to the forces pushed), plus the prehistory.
    #[inline]
    fn direct(&self, r: usize, lo: usize, hi: usize) -> f64 {
        let (n, ns) = (self.n, self.k.n_src);
        // Index of step `n - k` in the window is `nb - k`.
        let nb = n - self.base;
        let mut acc = 0.0;
        for i in 0..ns {
            let Some(h) = self.k.get(r, i) else { continue };
            let hi = hi.min(h.len()).min(n + 1);
            let mut s = 0.0;
            for k in lo..hi {
                s += h[k] * self.f[(nb - k) * ns + i];
            }
            let tail = self.tails[r * ns + i].as_ref().map_or(0.0, |t| t[n.min(t.len() - 1)]);
            acc += s + tail * self.f0[i];
        }
        acc
    }
}

impl Common {
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        let ns = self.k.n_src;
        let first = self.n.saturating_sub(self.k.n_lags);
        w.usize(self.n);
        w.usize(first);
        w.f64s(&self.f[(first - self.base) * ns..(self.n - self.base) * ns]);
    }
    /// The restored window starts at the first saved step (the sums reach `n_lags - 1` steps
    /// back).
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        let ns = self.k.n_src;
        let (n, first) = (r.usize()?, r.usize()?);
        if first > n || n - first > self.window || first != n.saturating_sub(self.k.n_lags) {
            return Err(crate::checkpoint::resume_error(
                format!("{n} steps pushed"),
                "checkpoint layout mismatch: force history of another run length or kernel",
            ));
        }
        self.f.clear();
        self.base = first;
        r.f64s_extend(&mut self.f)?;
        if self.f.len() != (n - first) * ns {
            return Err(crate::checkpoint::resume_error(self.f.len(), "checkpoint layout mismatch: force history length"));
        }
        self.n = n;
        Ok(())
    }
}

/// The history sum as written (the reference engine).
pub struct DirectHistory {
    c: Common,
}

impl DirectHistory {
    /// `f0`: the forces before the run; `n_steps`: the run's length (buffer capacity).
    pub fn new(kernels: Kernels, f0: &[f64], n_steps: usize) -> Self {
        DirectHistory { c: Common::new(kernels, f0, n_steps) }
    }
}

impl History for DirectHistory {
    fn push(&mut self, f: &[f64]) {
        self.c.push(f);
    }
    fn history(&mut self, out: &mut [f64]) {
        for (r, o) in out.iter_mut().enumerate() {
            *o = self.c.direct(r, 1, usize::MAX);
        }
    }
    fn len(&self) -> usize {
        self.c.n
    }
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"DHIS");
        self.c.save_state(w);
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        r.tag(b"DHIS")?;
        self.c.restore_state(r)
    }
}

/// One FFT segment: kernel lags `[size, 2 size)`.
struct Segment {
    size: usize,
    fwd: Arc<dyn RealToComplex<f64>>,
    inv: Arc<dyn ComplexToReal<f64>>,
    /// Spectra of the kernel segments, scaled by `1/(2 size)`, index `r * n_src + i`.
    h_spec: Vec<Option<Vec<Complex<f64>>>>,
    /// Spectra of the newest block of each source.
    x_spec: Vec<Vec<Complex<f64>>>,
    y_spec: Vec<Complex<f64>>,
    time: Vec<f64>,
    scratch: Vec<Complex<f64>>,
}

/// Non-uniformly partitioned FFT convolution (see the module doc).
pub struct FastHistory {
    c: Common,
    head: usize,
    segments: Vec<Segment>,
    /// Per receiver, a ring of future contributions (`ring_len` long, a power of two).
    ring: Vec<Vec<f64>>,
    mask: usize,
}

/// Lags summed directly each step by [`FastHistory`] (the first FFT segment's size).
pub const FAST_HEAD: usize = 32;

impl FastHistory {
    /// As [`DirectHistory::new`].
    pub fn new(kernels: Kernels, f0: &[f64], n_steps: usize) -> Self {
        let (ns, nr, k_len) = (kernels.n_src, kernels.n_rcv, kernels.n_lags);
        let head = FAST_HEAD;
        let mut planner = RealFftPlanner::<f64>::new();
        let mut segments = Vec::new();
        let mut size = head;
        while size < k_len {
            let n_fft = 2 * size;
            let fwd = planner.plan_fft_forward(n_fft);
            let inv = planner.plan_fft_inverse(n_fft);
            let scratch_len = fwd.get_scratch_len().max(inv.get_scratch_len());
            let mut time = vec![0.0; n_fft];
            let mut scratch = vec![Complex::default(); scratch_len];
            let scale = 1.0 / n_fft as f64;
            let h_spec = kernels
                .h
                .iter()
                .map(|h| {
                    h.as_ref().map(|h| {
                        time.fill(0.0);
                        let end = (2 * size).min(h.len());
                        for k in size..end {
                            time[k - size] = h[k] * scale;
                        }
                        let mut spec = vec![Complex::default(); size + 1];
                        fwd.process_with_scratch(&mut time, &mut spec, &mut scratch).expect("FFT lengths are planned");
                        spec
                    })
                })
                .collect();
            segments.push(Segment {
                size,
                fwd,
                inv,
                h_spec,
                x_spec: vec![vec![Complex::default(); size + 1]; ns],
                y_spec: vec![Complex::default(); size + 1],
                time,
                scratch,
            });
            size *= 2;
        }
        let max_size = segments.last().map_or(1, |s| s.size);
        let ring_len = (2 * max_size + 1).next_power_of_two();
        FastHistory { c: Common::new(kernels, f0, n_steps), head, segments, ring: vec![vec![0.0; ring_len]; nr], mask: ring_len - 1 }
    }
}

impl History for FastHistory {
    fn push(&mut self, f: &[f64]) {
        // The entry of the step just solved has been read: clear it for reuse.
        let done = self.c.n & self.mask;
        for ring in &mut self.ring {
            ring[done] = 0.0;
        }
        self.c.push(f);
        let n = self.c.n;
        let (ns, nr) = (self.c.k.n_src, self.c.k.n_rcv);
        for seg in &mut self.segments {
            let s = seg.size;
            if !n.is_multiple_of(s) {
                continue;
            }
            // The block f[n - s .. n) is complete: its contribution through lags [s, 2s)
            // reaches steps n .. n + 2s - 1.
            for i in 0..ns {
                seg.time.fill(0.0);
                for a in 0..s {
                    seg.time[a] = self.c.forces_at(n - s + a)[i];
                }
                seg.fwd.process_with_scratch(&mut seg.time, &mut seg.x_spec[i], &mut seg.scratch).expect("FFT lengths are planned");
            }
            for r in 0..nr {
                let mut any = false;
                seg.y_spec.fill(Complex::default());
                for i in 0..ns {
                    if let Some(h) = &seg.h_spec[r * ns + i] {
                        any = true;
                        for ((y, x), h) in seg.y_spec.iter_mut().zip(&seg.x_spec[i]).zip(h) {
                            *y += x * h;
                        }
                    }
                }
                if !any {
                    continue;
                }
                // A real signal's spectrum: zero imaginary parts at DC and Nyquist.
                seg.y_spec[0].im = 0.0;
                seg.y_spec[s].im = 0.0;
                seg.inv.process_with_scratch(&mut seg.y_spec, &mut seg.time, &mut seg.scratch).expect("FFT lengths are planned");
                let ring = &mut self.ring[r];
                for q in 0..2 * s - 1 {
                    ring[(n + q) & self.mask] += seg.time[q];
                }
            }
        }
    }

    fn history(&mut self, out: &mut [f64]) {
        let n = self.c.n;
        for (r, o) in out.iter_mut().enumerate() {
            *o = self.ring[r][n & self.mask] + self.c.direct(r, 1, self.head);
        }
    }

    fn len(&self) -> usize {
        self.c.n
    }
    /// The forces and the rings of future contributions (the segments' spectra are
    /// recomputed from the forces when their block completes).
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        w.tag(b"FHIS");
        self.c.save_state(w);
        w.usize(self.ring.len());
        for ring in &self.ring {
            w.f64s(ring);
        }
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        r.tag(b"FHIS")?;
        self.c.restore_state(r)?;
        r.len_of("receiver rings", self.ring.len())?;
        for ring in &mut self.ring {
            r.f64s_into("ring", ring)?;
        }
        Ok(())
    }
}
