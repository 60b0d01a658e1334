//! Online extremes and RMS of a set of channels over a run.
//!
//! Decisions:
//! - The peak (the seen value of largest magnitude, first reached) is not tracked itself: it
//!   is the maximum or the minimum, so each of those keeps the time it was first reached and
//!   [`Extremes::peak`] picks the one of larger magnitude, the earlier one on a tie. That is
//!   the per-step rule "replace the peak when `!(|peak| >= |x|)`" bit for bit (a value of
//!   largest magnitude `M` is `+M`, first seen when the maximum became `+M`, or `-M`, when
//!   the minimum did; a NaN restarts all three alike; tested against that rule), and a step
//!   that moves a bound costs two blends instead of three branches.
//! - Checkpoints keep the format of the per-step rule (maximum, minimum, peak, its time, sum
//!   of squares, count); the bound the peak is not gets "not reached before" (+inf) as its
//!   time on restore, which gives the same peaks from there on.

/// Per channel: maximum, minimum and the times they were first reached, and the sum of
/// squares (for the RMS over the steps seen). All `NaN` before the first step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extremes {
    pub max: Vec<f64>,
    pub min: Vec<f64>,
    /// Time [s] the maximum (minimum) was first reached.
    max_time: Vec<f64>,
    min_time: Vec<f64>,
    sum_sq: Vec<f64>,
    count: usize,
}

impl Extremes {
    pub fn new(n_channels: usize) -> Self {
        let nan = vec![f64::NAN; n_channels];
        Extremes { max: nan.clone(), min: nan.clone(), max_time: nan.clone(), min_time: nan, sum_sq: vec![0.0; n_channels], count: 0 }
    }

    pub fn n_channels(&self) -> usize {
        self.max.len()
    }

    /// Take channel `ch`'s value `x` at time `t` [s] (call once per channel and step, then
    /// [`Extremes::end_step`]).
    #[inline]
    pub fn update(&mut self, ch: usize, t: f64, x: f64) {
        bounds(&mut self.max[ch], &mut self.min[ch], &mut self.max_time[ch], &mut self.min_time[ch], t, x);
        self.sum_sq[ch] += x * x;
    }

    /// Take one step's values of every channel (`xs[ch]` for channel `ch`, `xs.len()` channels
    /// at most) at time `t` [s] and end the step: the same comparisons and sums as
    /// [`Extremes::update`] per channel then [`Extremes::end_step`] (the recorder's reducers,
    /// every step).
    ///
    /// Decision: two channels at a time (two-lane SSE2): the sum of squares, and the bounds
    /// tested (`!(max >= x)`, `!(min <= x)`, true for a NaN too); a pair with a value outside
    /// its bounds blends `x` and `t` into the bounds and their times (no branch a channel):
    /// the same numbers bit for bit (tested against [`Extremes::update`]).
    #[inline(always)]
    pub fn update_row(&mut self, t: f64, xs: &[f64]) {
        let n = xs.len().min(self.max.len());
        let xs = &xs[..n];
        let (max, min) = (&mut self.max[..n], &mut self.min[..n]);
        let (max_time, min_time, sum_sq) = (&mut self.max_time[..n], &mut self.min_time[..n], &mut self.sum_sq[..n]);
        #[cfg(not(target_arch = "x86_64"))]
        let from = 0;
        #[cfg(target_arch = "x86_64")]
        let from = {
            use std::arch::x86_64::{
                _mm_add_pd, _mm_and_pd, _mm_andnot_pd, _mm_cmpnge_pd, _mm_cmpnle_pd, _mm_loadu_pd, _mm_movemask_pd, _mm_mul_pd, _mm_or_pd, _mm_set1_pd,
                _mm_storeu_pd,
            };
            let m = n - n % 2;
            // SAFETY: SSE2 is part of x86_64; `ch + 2 <= m <= n`, the length of every slice.
            unsafe {
                let tv = _mm_set1_pd(t);
                for ch in (0..m).step_by(2) {
                    let x = _mm_loadu_pd(xs.as_ptr().add(ch));
                    let s = _mm_add_pd(_mm_loadu_pd(sum_sq.as_ptr().add(ch)), _mm_mul_pd(x, x));
                    _mm_storeu_pd(sum_sq.as_mut_ptr().add(ch), s);
                    let (hi, lo) = (_mm_loadu_pd(max.as_ptr().add(ch)), _mm_loadu_pd(min.as_ptr().add(ch)));
                    let up = _mm_cmpnge_pd(hi, x);
                    let down = _mm_cmpnle_pd(lo, x);
                    if _mm_movemask_pd(_mm_or_pd(up, down)) != 0 {
                        let blend = |m, a, b| _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b));
                        _mm_storeu_pd(max.as_mut_ptr().add(ch), blend(up, x, hi));
                        _mm_storeu_pd(max_time.as_mut_ptr().add(ch), blend(up, tv, _mm_loadu_pd(max_time.as_ptr().add(ch))));
                        _mm_storeu_pd(min.as_mut_ptr().add(ch), blend(down, x, lo));
                        _mm_storeu_pd(min_time.as_mut_ptr().add(ch), blend(down, tv, _mm_loadu_pd(min_time.as_ptr().add(ch))));
                    }
                }
            }
            m
        };
        for ch in from..n {
            let x = xs[ch];
            bounds(&mut max[ch], &mut min[ch], &mut max_time[ch], &mut min_time[ch], t, x);
            sum_sq[ch] += x * x;
        }
        self.count += 1;
    }

    /// Take the rows of a history (`rows[r n + ch]` for channel `ch` at `times[r]`, as many
    /// rows as `times`), as [`Extremes::update`] on every channel of each row in turn then
    /// [`Extremes::end_step`]: the same numbers bit for bit (tested against it). No channels:
    /// nothing.
    ///
    /// Decision: channel by channel, one pass for the sum of squares (in row order, as the
    /// steps add it) and the column's largest and smallest value (`x > max`, `x < min`: the
    /// first of equal values, signed zeros included) with the first row holding each, which
    /// gives the moved bound's time. Without a NaN that is the per-step rule's outcome (a bound
    /// moves to the first value past it, then to each later one past that: it ends at the first
    /// occurrence of the column's extreme if that passes the old bound); a column with a NaN
    /// (its sum of squares is NaN) takes the per-step rule itself. Four channels a pass with
    /// AVX (run-time test; `observe/fold_lanes.rs`), else two (SSE2) and the odd one alone:
    /// the same numbers in every form (tested).
    pub fn fold_rows(&mut self, times: &[f64], rows: &[f64]) {
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        self.fold_rows_in(avx, times, rows);
    }

    /// [`Extremes::fold_rows`] in four AVX lanes (`avx`: the CPU has it) or the portable form.
    fn fold_rows_in(&mut self, avx: bool, times: &[f64], rows: &[f64]) {
        let n = self.n_channels();
        if n == 0 {
            return;
        }
        let k = times.len();
        let rows = &rows[..k * n];
        #[cfg(target_arch = "x86_64")]
        if avx {
            // SAFETY: AVX is present (the caller's test).
            unsafe { self.fold_rows_avx(times, rows) };
            self.count += k;
            return;
        }
        let _ = avx;
        self.fold_rows_portable(times, rows);
        self.count += k;
    }

    /// Channel `c`'s state (max, min, their times, sum of squares).
    fn state(&self, c: usize) -> (f64, f64, f64, f64, f64) {
        (self.max[c], self.min[c], self.max_time[c], self.min_time[c], self.sum_sq[c])
    }

    fn set_state(&mut self, c: usize, f: (f64, f64, f64, f64, f64)) {
        (self.max[c], self.min[c], self.max_time[c], self.min_time[c], self.sum_sq[c]) = f;
    }

    /// Channel `c` folded from a lane's sum of squares `s`, its column's largest and smallest
    /// value and their first rows (`None`: no rows), or by the per-step rule on `x(r)` when
    /// `s` is NaN.
    fn settle(&mut self, c: usize, times: &[f64], x: impl Fn(usize) -> f64, s: f64, bounds: Option<((f64, usize), (f64, usize))>) {
        let state = self.state(c);
        let folded = match bounds {
            _ if s.is_nan() => fold_channel(x, times, state),
            None => state,
            Some(((top, at_top), (bottom, at_bottom))) => {
                let (mut hi, mut lo, mut t_hi, mut t_lo, _) = state;
                if !(hi >= top) {
                    (hi, t_hi) = (top, times[at_top]);
                }
                if !(lo <= bottom) {
                    (lo, t_lo) = (bottom, times[at_bottom]);
                }
                (hi, lo, t_hi, t_lo, s)
            }
        };
        self.set_state(c, folded);
    }

    /// [`Extremes::fold_rows`]'s state update in four AVX lanes (`observe/fold_lanes.rs`).
    ///
    /// # Safety
    /// AVX is present.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn fold_rows_avx(&mut self, times: &[f64], rows: &[f64]) {
        use super::fold_lanes::{channels4_avx, column_avx, Lanes};
        let n = self.n_channels();
        let k = times.len();
        let rows = &rows[..k * n];
        if n == 1 {
            // SAFETY: AVX is present (the caller's).
            let (s, b) = unsafe { column_avx(rows, self.sum_sq[0]) };
            self.settle(0, times, |r| rows[r], s, b);
            return;
        }
        // Lane `l` of `f` into channel `c`.
        let lane = |e: &mut Self, f: &Lanes, l: usize, c: usize| {
            let b = (k > 0).then(|| ((f.top[l], f.at_top[l] as usize), (f.bottom[l], f.at_bottom[l] as usize)));
            e.settle(c, times, |r| rows[r * n + c], f.s[l], b);
        };
        if n < 4 {
            let mut s0 = [0.0; 4];
            s0[..n].copy_from_slice(&self.sum_sq);
            // SAFETY: AVX is present (the caller's).
            let f = unsafe { channels4_avx::<true>(rows, n, 0, k, s0) };
            for c in 0..n {
                lane(self, &f, c, c);
            }
            return;
        }
        // Groups of four, the last one overlapping the one before (its new channels kept).
        for c0 in (0..n).step_by(4) {
            let start = c0.min(n - 4);
            let s0 = std::array::from_fn(|l| self.sum_sq[start + l]);
            // SAFETY: AVX is present (the caller's).
            let f = unsafe { channels4_avx::<false>(rows, n, start, k, s0) };
            for l in c0 - start..4 {
                lane(self, &f, l, start + l);
            }
        }
    }

    /// [`Extremes::fold_rows`]'s state update without AVX: two channels at a time (SSE2 on
    /// x86_64), the last odd one alone.
    fn fold_rows_portable(&mut self, times: &[f64], rows: &[f64]) {
        let n = self.n_channels();
        let state = |e: &Self, ch: usize| e.state(ch);
        #[cfg(target_arch = "x86_64")]
        let from = {
            let m = n - n % 2;
            for ch in (0..m).step_by(2) {
                let folded = fold_pair(rows, n, ch, times, [state(self, ch), state(self, ch + 1)]);
                for (c, f) in [ch, ch + 1].into_iter().zip(folded) {
                    // A NaN (now or before): the per-step rule, value by value.
                    let f = f.unwrap_or_else(|| fold_channel(|r| rows[r * n + c], times, state(self, c)));
                    self.set_state(c, f);
                }
            }
            m
        };
        #[cfg(not(target_arch = "x86_64"))]
        let from = 0;
        for ch in from..n {
            let folded = if n == 1 { fold_channel(|r| rows[r], times, state(self, ch)) } else { fold_channel(|r| rows[r * n + ch], times, state(self, ch)) };
            self.set_state(ch, folded);
        }
    }

    /// Channels `range` as reducers of their own (the same values and step count).
    pub fn channels(&self, range: std::ops::Range<usize>) -> Extremes {
        Extremes {
            max: self.max[range.clone()].to_vec(),
            min: self.min[range.clone()].to_vec(),
            max_time: self.max_time[range.clone()].to_vec(),
            min_time: self.min_time[range.clone()].to_vec(),
            sum_sq: self.sum_sq[range].to_vec(),
            count: self.count,
        }
    }

    /// Overwrite channels `offset..offset + part.n_channels()` and the step count with `part`'s
    /// (the inverse of [`Extremes::channels`]).
    pub fn set_channels(&mut self, offset: usize, part: &Extremes) {
        let r = offset..offset + part.n_channels();
        self.max[r.clone()].copy_from_slice(&part.max);
        self.min[r.clone()].copy_from_slice(&part.min);
        self.max_time[r.clone()].copy_from_slice(&part.max_time);
        self.min_time[r.clone()].copy_from_slice(&part.min_time);
        self.sum_sq[r].copy_from_slice(&part.sum_sq);
        self.count = part.count;
    }

    /// One more step seen (for the RMS).
    #[inline]
    pub fn end_step(&mut self) {
        self.count += 1;
    }

    /// Steps seen.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Root mean square over the steps seen (NaN before the first).
    pub fn rms(&self) -> Vec<f64> {
        self.sum_sq.iter().map(|s| if self.count > 0 { (s / self.count as f64).sqrt() } else { f64::NAN }).collect()
    }

    /// Channel `ch`'s peak and the time [s] it was first reached (see the module doc).
    fn peak_of(&self, ch: usize) -> (f64, f64) {
        let (hi, lo, t_hi, t_lo) = (self.max[ch], self.min[ch], self.max_time[ch], self.min_time[ch]);
        // A NaN bound: both are (a NaN value sets both), and so was the peak, at that time.
        if hi.is_nan() || lo.is_nan() {
            return (hi, t_hi);
        }
        let (a, b) = (hi.abs(), lo.abs());
        if a > b || (a == b && !(t_lo < t_hi)) {
            (hi, t_hi)
        } else {
            (lo, t_lo)
        }
    }

    /// Per channel, the signed value of the largest |x| seen (NaN before the first step).
    pub fn peak(&self) -> Vec<f64> {
        (0..self.n_channels()).map(|c| self.peak_of(c).0).collect()
    }

    /// Per channel, the time [s] the peak was first reached.
    pub fn peak_time(&self) -> Vec<f64> {
        (0..self.n_channels()).map(|c| self.peak_of(c).1).collect()
    }

    /// Largest |x| per channel (NaN before the first step).
    pub fn peak_abs(&self) -> Vec<f64> {
        self.peak().iter().map(|p| p.abs()).collect()
    }
}

/// [`fold_channel`] for channels `ch` and `ch + 1` of rows of `n` (two lanes, SSE2): per lane
/// the sum of squares in row order, the largest and smallest value (`maxpd`/`minpd` are
/// `x > max ? x : max`, `x < min ? x : min`) and the row where each was first reached, then
/// the bounds moved as there. `None` for a channel with a NaN (its sum of squares is NaN):
/// it takes the per-step rule.
#[cfg(target_arch = "x86_64")]
#[inline]
#[allow(clippy::type_complexity)]
fn fold_pair(rows: &[f64], n: usize, ch: usize, times: &[f64], state: [(f64, f64, f64, f64, f64); 2]) -> [Option<(f64, f64, f64, f64, f64)>; 2] {
    use std::arch::x86_64::{
        _mm_add_pd, _mm_and_pd, _mm_andnot_pd, _mm_cmplt_pd, _mm_loadu_pd, _mm_max_pd, _mm_min_pd, _mm_mul_pd, _mm_or_pd, _mm_set1_pd, _mm_setr_pd,
        _mm_setzero_pd, _mm_storeu_pd,
    };
    let k = times.len();
    assert!(ch + 2 <= n && rows.len() >= k * n);
    let (mut s, mut top, mut bottom, mut at_top, mut at_bottom) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    // SAFETY: SSE2 is part of x86_64; row `r < k` reads entries `r n + ch` and `r n + ch + 1`,
    // below `k n <= rows.len()` (asserted); the stores write two f64 into each array.
    unsafe {
        let mut sv = _mm_setr_pd(state[0].4, state[1].4);
        let (mut tv, mut bv) = (_mm_set1_pd(f64::NEG_INFINITY), _mm_set1_pd(f64::INFINITY));
        let (mut it, mut ib, mut rv, one) = (_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd(), _mm_set1_pd(1.0));
        let p = rows.as_ptr().add(ch);
        for r in 0..k {
            let x = _mm_loadu_pd(p.add(r * n));
            sv = _mm_add_pd(sv, _mm_mul_pd(x, x));
            let up = _mm_cmplt_pd(tv, x);
            tv = _mm_max_pd(x, tv);
            it = _mm_or_pd(_mm_and_pd(up, rv), _mm_andnot_pd(up, it));
            let down = _mm_cmplt_pd(x, bv);
            bv = _mm_min_pd(x, bv);
            ib = _mm_or_pd(_mm_and_pd(down, rv), _mm_andnot_pd(down, ib));
            rv = _mm_add_pd(rv, one);
        }
        for (a, v) in [(&mut s, sv), (&mut top, tv), (&mut bottom, bv), (&mut at_top, it), (&mut at_bottom, ib)] {
            _mm_storeu_pd(a.as_mut_ptr(), v);
        }
    }
    std::array::from_fn(|l| {
        let (mut hi, mut lo, mut t_hi, mut t_lo, _) = state[l];
        if s[l].is_nan() {
            return None;
        }
        // (Row indices are exact in f64.)
        if k > 0 && !(hi >= top[l]) {
            (hi, t_hi) = (top[l], times[at_top[l] as usize]);
        }
        if k > 0 && !(lo <= bottom[l]) {
            (lo, t_lo) = (bottom[l], times[at_bottom[l] as usize]);
        }
        Some((hi, lo, t_hi, t_lo, s[l]))
    })
}

/// [`Extremes::fold_rows`] for one channel: its values `x(r)` at `times[r]` folded into its
/// state (max, min, their times, sum of squares).
#[inline(always)]
fn fold_channel(x: impl Fn(usize) -> f64, times: &[f64], state: (f64, f64, f64, f64, f64)) -> (f64, f64, f64, f64, f64) {
    let k = times.len();
    let (mut hi, mut lo, mut t_hi, mut t_lo, s0) = state;
    let (mut s, mut top, mut bottom) = (s0, f64::NEG_INFINITY, f64::INFINITY);
    for r in 0..k {
        let v = x(r);
        s += v * v;
        top = if v > top { v } else { top };
        bottom = if v < bottom { v } else { bottom };
    }
    if s.is_nan() {
        // A NaN (now or before): the per-step rule, value by value.
        s = s0;
        for (r, &t) in times.iter().enumerate() {
            let v = x(r);
            bounds(&mut hi, &mut lo, &mut t_hi, &mut t_lo, t, v);
            s += v * v;
        }
        return (hi, lo, t_hi, t_lo, s);
    }
    if k > 0 {
        // A bound moves when the column's extreme passes it (a NaN bound: before the first
        // step, any value does): to the first value equal to that extreme.
        if !(hi >= top) {
            let r = (0..k).position(|r| x(r) == top).unwrap_or(0);
            (hi, t_hi) = (x(r), times[r]);
        }
        if !(lo <= bottom) {
            let r = (0..k).position(|r| x(r) == bottom).unwrap_or(0);
            (lo, t_lo) = (x(r), times[r]);
        }
    }
    (hi, lo, t_hi, t_lo, s)
}

/// [`Extremes::update`]'s rule for the maximum and the minimum of one channel and the times
/// they were first reached.
#[inline(always)]
fn bounds(max: &mut f64, min: &mut f64, max_time: &mut f64, min_time: &mut f64, t: f64, x: f64) {
    // `!(a >= b)` also replaces the initial NaN.
    if !(*max >= x) {
        *max = x;
        *max_time = t;
    }
    if !(*min <= x) {
        *min = x;
        *min_time = t;
    }
}

impl crate::checkpoint::RunState for Extremes {
    /// The per-step rule's format: maximum, minimum, peak, peak time, sum of squares, count.
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        for v in [&self.max, &self.min, &self.peak(), &self.peak_time(), &self.sum_sq] {
            w.f64s(v);
        }
        w.usize(self.count);
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        let n = self.n_channels();
        let (mut peak, mut peak_time) = (vec![0.0; n], vec![0.0; n]);
        for v in [&mut self.max, &mut self.min, &mut peak, &mut peak_time, &mut self.sum_sq] {
            r.f64s_into("reducer channels", v)?;
        }
        self.count = r.usize()?;
        // The bound the peak is keeps its time; the other was "not reached before" (+inf), so
        // that a tie with it keeps the saved peak (see the module doc).
        for c in 0..n {
            let (p, hi, lo) = (peak[c].to_bits(), self.max[c].to_bits(), self.min[c].to_bits());
            let later = f64::INFINITY;
            self.max_time[c] = if p == hi || peak[c].is_nan() { peak_time[c] } else { later };
            self.min_time[c] = if p == lo || peak[c].is_nan() { peak_time[c] } else { later };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checkpoint::RunState;

    #[test]
    fn extremes_of_a_sampled_sine_match_the_closed_form() {
        // x = A sin(2 pi t / T) over whole periods: max A at T/4, min -A, RMS A / sqrt 2.
        let (a, period, n) = (3.0, 1.0, 4000);
        let mut e = Extremes::new(1);
        for k in 0..n {
            let t = k as f64 * period / 1000.0;
            e.update(0, t, a * (2.0 * std::f64::consts::PI * t / period).sin());
            e.end_step();
        }
        assert!((e.max[0] - a).abs() < 1e-12 && (e.min[0] + a).abs() < 1e-12);
        assert!((e.peak()[0] - a).abs() < 1e-12 && (e.peak_time()[0] - 0.25).abs() < 1e-12);
        assert!((e.rms()[0] - a / 2f64.sqrt()).abs() < 1e-12);
    }

    /// The per-step rule the reducers replace: the peak itself replaced when
    /// `!(|peak| >= |x|)` (maximum, minimum, peak, peak time, sum of squares per channel).
    #[derive(Clone)]
    struct PerStep(Vec<[f64; 5]>);

    impl PerStep {
        fn new(n: usize) -> Self {
            PerStep(vec![[f64::NAN, f64::NAN, f64::NAN, f64::NAN, 0.0]; n])
        }
        fn update(&mut self, t: f64, row: &[f64]) {
            for (c, &x) in self.0.iter_mut().zip(row) {
                if !(c[0] >= x) {
                    c[0] = x;
                }
                if !(c[1] <= x) {
                    c[1] = x;
                }
                if !(c[2].abs() >= x.abs()) {
                    c[2] = x;
                    c[3] = t;
                }
                c[4] += x * x;
            }
        }
    }

    fn bits(e: &Extremes) -> [Vec<u64>; 5] {
        [e.max.clone(), e.min.clone(), e.peak(), e.peak_time(), e.sum_sq.clone()].map(|v| v.iter().map(|x| x.to_bits()).collect())
    }

    /// Every field's bits (NaN equal to itself) and the count.
    fn all_bits(e: &Extremes) -> (Vec<Vec<u64>>, usize) {
        ([&e.max, &e.min, &e.max_time, &e.min_time, &e.sum_sq].iter().map(|v| v.iter().map(|x| x.to_bits()).collect()).collect(), e.count)
    }

    fn reference_bits(r: &PerStep) -> [Vec<u64>; 5] {
        std::array::from_fn(|k| r.0.iter().map(|c| c[k].to_bits()).collect())
    }

    /// Rows with NaN first values, ties of equal magnitude and opposite sign (either first),
    /// signed zeros, infinities, and pairs inside and outside their bounds in every combination.
    fn rows() -> Vec<[f64; 5]> {
        let mut rows = vec![
            [f64::NAN, 1.0, -2.0, 0.0, -0.0],
            [0.5, -1.0, 2.0, -0.0, 0.0],
            [-0.5, 3.0, -2.0, 0.0, -3.0],
            [0.5, f64::NAN, 1.0, -0.0, 3.0],
            [0.0, -0.0, 0.0, 0.0, -3.0],
            [-0.0, 0.0, -0.0, -0.0, 1.0],
            [0.5, 3.0, f64::INFINITY, 0.0, -1.0],
            [-0.5, -3.0, f64::NEG_INFINITY, -0.0, f64::NAN],
            [0.25, 2.0, 1.0, 0.0, 2.0],
        ];
        rows.extend((0..60).map(|k| {
            let s = (k as f64 * 0.7).sin() * (1.0 + k as f64 * 0.05);
            [s, (k as f64 * 1.3).cos(), -0.0, if k % 5 == 0 { -s.round() } else { s.round() }, (k % 3) as f64 - 1.0]
        }));
        rows
    }

    #[test]
    fn the_derived_peak_equals_the_per_step_rule() {
        // Row by row and channel by channel, against the per-step peak rule, at every step.
        let (mut a, mut b, mut r) = (Extremes::new(5), Extremes::new(5), PerStep::new(5));
        for (k, row) in rows().iter().enumerate() {
            let t = 0.1 * k as f64;
            for (ch, &x) in row.iter().enumerate() {
                a.update(ch, t, x);
            }
            a.end_step();
            b.update_row(t, row);
            r.update(t, row);
            assert_eq!(bits(&a), reference_bits(&r), "step {k}");
            assert_eq!(bits(&b), reference_bits(&r), "step {k}");
        }
        assert_eq!(all_bits(&a), all_bits(&b));
        // Channels taken out and put back give the same reducers.
        let mut c = Extremes::new(5);
        c.set_channels(0, &b.channels(0..2));
        c.set_channels(2, &b.channels(2..5));
        assert_eq!(all_bits(&c), all_bits(&b));
    }

    /// The forms of `fold_rows` this CPU has: the portable one (SSE2 on x86_64) and AVX.
    fn forms() -> Vec<bool> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            return vec![false, true];
        }
        vec![false]
    }

    #[test]
    fn folding_the_rows_equals_the_row_updates() {
        for avx in forms() {
            // In pieces (as a streamed run's chunks), from a reducer that has seen rows already.
            let rows = rows();
            let times: Vec<f64> = (0..rows.len()).map(|k| 0.1 * k as f64).collect();
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            let mut a = Extremes::new(5);
            for (row, &t) in rows.iter().zip(&times) {
                a.update_row(t, row);
            }
            for cuts in [[0, 0, rows.len()], [3, 7, 30], [1, 2, rows.len() - 1]] {
                let mut b = Extremes::new(5);
                let mut from = 0;
                for to in cuts.into_iter().chain([rows.len()]) {
                    b.fold_rows_in(avx, &times[from..to], &flat[5 * from..5 * to]);
                    from = to;
                }
                assert_eq!(all_bits(&a), all_bits(&b), "{cuts:?}, avx {avx}");
            }
            // One channel (a contiguous column), each of the rows' columns and a few more.
            let mut columns: Vec<Vec<f64>> = (0..5).map(|c| rows.iter().map(|r| r[c]).collect()).collect();
            columns.push(vec![f64::NEG_INFINITY; 4]);
            columns.push(vec![f64::INFINITY, -0.0, 0.0, f64::NEG_INFINITY]);
            columns.push(vec![0.0, -0.0, -0.0, 0.0]);
            // Ties in different lanes of the four-row pass: equal values (and signed zeros)
            // at rows 4 i + j for every lane j, the extreme first reached in a later lane.
            columns.push(vec![-1.0, 2.0, 0.5, 2.0, 2.0, 1.0, -3.0, 0.0, -3.0, 2.0, -3.0]);
            columns.push(vec![-2.0, -0.0, -1.0, 0.0, -0.0, 0.0, -2.0, -0.0, -0.0]);
            columns.push(vec![f64::NEG_INFINITY; 9]);
            columns.push(vec![f64::INFINITY; 7]);
            for col in &columns {
                let t = &times[..col.len()];
                let mut a = Extremes::new(1);
                for (&x, &ti) in col.iter().zip(t) {
                    a.update_row(ti, &[x]);
                }
                for cut in [0, 1, 2, 3, col.len() / 2, col.len()] {
                    let mut b = Extremes::new(1);
                    b.fold_rows_in(avx, &t[..cut], &col[..cut]);
                    b.fold_rows_in(avx, &t[cut..], &col[cut..]);
                    assert_eq!(all_bits(&a), all_bits(&b), "{col:?}, cut {cut}, avx {avx}");
                }
            }
            // No channels: nothing, not even the count.
            let mut e = Extremes::new(0);
            e.fold_rows_in(avx, &times, &[]);
            assert_eq!(e.count(), 0);
        }
    }

    #[test]
    fn folding_any_number_of_channels_equals_the_row_updates() {
        // 1 to 11 channels (masked, whole and overlapping groups of four): the rows' columns
        // (NaN in some) and columns without NaN, of few distinct values (ties in every lane,
        // signed zeros, an infinity), against the row updates and the per-step rule.
        let base = rows();
        let tied = |k: usize, c: usize| match (k * (c + 1) + c) % 7 {
            0 if (k + c).is_multiple_of(2) => -0.0,
            6 if k == 40 + c => f64::INFINITY,
            v => v as f64 - 3.0,
        };
        for n in 1..=11usize {
            let rows: Vec<Vec<f64>> =
                base.iter().enumerate().map(|(k, r)| (0..n).map(|c| if (2..5).contains(&c) { r[c] } else { tied(k, c) }).collect()).collect();
            let times: Vec<f64> = (0..rows.len()).map(|k| 0.1 * k as f64).collect();
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            let (mut a, mut r) = (Extremes::new(n), PerStep::new(n));
            for (row, &t) in rows.iter().zip(&times) {
                a.update_row(t, row);
                r.update(t, row);
            }
            assert_eq!(bits(&a), reference_bits(&r), "n {n}");
            for avx in forms() {
                for cut in [0, 1, 5, 30, rows.len()] {
                    let mut b = Extremes::new(n);
                    b.fold_rows_in(avx, &times[..cut], &flat[..cut * n]);
                    b.fold_rows_in(avx, &times[cut..], &flat[cut * n..]);
                    assert_eq!(all_bits(&a), all_bits(&b), "n {n}, cut {cut}, avx {avx}");
                }
            }
        }
    }

    #[test]
    fn a_restored_checkpoint_goes_on_with_the_same_peaks() {
        // Saved after every step, restored into fresh reducers and continued: the same
        // numbers as the uninterrupted ones (and the per-step rule) at every later step.
        let rows = rows();
        for cut in 0..rows.len() {
            let (mut a, mut r) = (Extremes::new(5), PerStep::new(5));
            for (k, row) in rows[..cut].iter().enumerate() {
                a.update_row(0.1 * k as f64, row);
                r.update(0.1 * k as f64, row);
            }
            let mut w = crate::checkpoint::StateWriter::default();
            a.save_state(&mut w);
            let bytes = w.into_bytes();
            let mut b = Extremes::new(5);
            b.restore_state(&mut crate::checkpoint::StateReader::new(&bytes)).unwrap();
            assert_eq!(bits(&b), reference_bits(&r), "cut {cut}");
            for (k, row) in rows.iter().enumerate().skip(cut) {
                b.update_row(0.1 * k as f64, row);
                r.update(0.1 * k as f64, row);
                assert_eq!(bits(&b), reference_bits(&r), "cut {cut}, step {k}");
            }
        }
    }
}
