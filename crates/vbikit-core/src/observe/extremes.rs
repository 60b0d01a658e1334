//! Online extremes and RMS of a set of channels over a run.

/// Per channel: maximum, minimum, the signed value of largest magnitude and its time, and the
/// sum of squares (for the RMS over the steps seen). All `NaN` before the first step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extremes {
    pub max: Vec<f64>,
    pub min: Vec<f64>,
    /// Signed value of the largest |x| seen, and the time [s] it was first reached.
    pub peak: Vec<f64>,
    pub peak_time: Vec<f64>,
    sum_sq: Vec<f64>,
    count: usize,
}

impl Extremes {
    pub fn new(n_channels: usize) -> Self {
        let nan = vec![f64::NAN; n_channels];
        Extremes { max: nan.clone(), min: nan.clone(), peak: nan.clone(), peak_time: nan, sum_sq: vec![0.0; n_channels], count: 0 }
    }

    pub fn n_channels(&self) -> usize {
        self.max.len()
    }

    /// Take channel `ch`'s value `x` at time `t` [s] (call once per channel and step, then
    /// [`Extremes::end_step`]).
    #[inline]
    pub fn update(&mut self, ch: usize, t: f64, x: f64) {
        // `!(a >= b)` also replaces the initial NaN.
        if !(self.max[ch] >= x) {
            self.max[ch] = x;
        }
        if !(self.min[ch] <= x) {
            self.min[ch] = x;
        }
        if !(self.peak[ch].abs() >= x.abs()) {
            self.peak[ch] = x;
            self.peak_time[ch] = t;
        }
        self.sum_sq[ch] += x * x;
    }

    /// Take one step's values of every channel (`xs[ch]` for channel `ch`, `xs.len()` channels
    /// at most) at time `t` [s] and end the step: the same comparisons and sums as
    /// [`Extremes::update`] per channel then [`Extremes::end_step`] (the recorder's reducers,
    /// every step).
    ///
    /// Decision: a value inside `[min, max]` changes nothing but the sum of squares, because
    /// `|peak| = max(|max|, |min|)` (the peak is the seen value of largest magnitude, which is
    /// the maximum or the minimum). So two channels at a time are tested against their bounds
    /// (`!(max >= x) | !(min <= x)`, two-lane SSE2, true for a NaN too) and only a pair with
    /// a value outside takes the channel-by-channel rule of [`Extremes::update`]: the same
    /// numbers bit for bit (tested against it), about 8 instructions a channel on a step that
    /// moves no bound instead of 20. Inlined into its callers (the recorder's five groups):
    /// the call and its five length checks cost as much as a few channels.
    #[inline(always)]
    pub fn update_row(&mut self, t: f64, xs: &[f64]) {
        let n = xs.len().min(self.max.len());
        let xs = &xs[..n];
        let (max, min) = (&mut self.max[..n], &mut self.min[..n]);
        let (peak, peak_time, sum_sq) = (&mut self.peak[..n], &mut self.peak_time[..n], &mut self.sum_sq[..n]);
        #[cfg(not(target_arch = "x86_64"))]
        let from = 0;
        #[cfg(target_arch = "x86_64")]
        let from = {
            use std::arch::x86_64::{_mm_add_pd, _mm_cmpnge_pd, _mm_cmpnle_pd, _mm_loadu_pd, _mm_movemask_pd, _mm_mul_pd, _mm_or_pd, _mm_storeu_pd};
            let m = n - n % 2;
            for ch in (0..m).step_by(2) {
                // SAFETY: SSE2 is part of x86_64; `ch + 2 <= m <= n`, the length of every slice.
                let outside = unsafe {
                    let x = _mm_loadu_pd(xs.as_ptr().add(ch));
                    let s = _mm_add_pd(_mm_loadu_pd(sum_sq.as_ptr().add(ch)), _mm_mul_pd(x, x));
                    _mm_storeu_pd(sum_sq.as_mut_ptr().add(ch), s);
                    let out = _mm_or_pd(_mm_cmpnge_pd(_mm_loadu_pd(max.as_ptr().add(ch)), x), _mm_cmpnle_pd(_mm_loadu_pd(min.as_ptr().add(ch)), x));
                    _mm_movemask_pd(out)
                };
                if outside != 0 {
                    for c in ch..ch + 2 {
                        bounds(&mut max[c], &mut min[c], &mut peak[c], &mut peak_time[c], t, xs[c]);
                    }
                }
            }
            m
        };
        for ch in from..n {
            let x = xs[ch];
            bounds(&mut max[ch], &mut min[ch], &mut peak[ch], &mut peak_time[ch], t, x);
            sum_sq[ch] += x * x;
        }
        self.count += 1;
    }

    /// Channels `range` as reducers of their own (the same values and step count).
    pub fn channels(&self, range: std::ops::Range<usize>) -> Extremes {
        Extremes {
            max: self.max[range.clone()].to_vec(),
            min: self.min[range.clone()].to_vec(),
            peak: self.peak[range.clone()].to_vec(),
            peak_time: self.peak_time[range.clone()].to_vec(),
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
        self.peak[r.clone()].copy_from_slice(&part.peak);
        self.peak_time[r.clone()].copy_from_slice(&part.peak_time);
        self.sum_sq[r].copy_from_slice(&part.sum_sq);
        self.count = part.count;
    }

    /// One more step seen (for the RMS).
    #[inline]
    pub fn end_step(&mut self) {
        self.count += 1;
    }

    /// Root mean square over the steps seen (NaN before the first).
    pub fn rms(&self) -> Vec<f64> {
        self.sum_sq.iter().map(|s| if self.count > 0 { (s / self.count as f64).sqrt() } else { f64::NAN }).collect()
    }

    /// Largest |x| per channel (NaN before the first step).
    pub fn peak_abs(&self) -> Vec<f64> {
        self.peak.iter().map(|p| p.abs()).collect()
    }
}

/// [`Extremes::update`]'s rule for the maximum, the minimum and the peak of one channel.
#[inline(always)]
fn bounds(max: &mut f64, min: &mut f64, peak: &mut f64, peak_time: &mut f64, t: f64, x: f64) {
    // `!(a >= b)` also replaces the initial NaN.
    if !(*max >= x) {
        *max = x;
    }
    if !(*min <= x) {
        *min = x;
    }
    if !(peak.abs() >= x.abs()) {
        *peak = x;
        *peak_time = t;
    }
}

impl crate::checkpoint::RunState for Extremes {
    fn save_state(&self, w: &mut crate::checkpoint::StateWriter) {
        for v in [&self.max, &self.min, &self.peak, &self.peak_time, &self.sum_sq] {
            w.f64s(v);
        }
        w.usize(self.count);
    }
    fn restore_state(&mut self, r: &mut crate::checkpoint::StateReader<'_>) -> crate::error::Result<()> {
        for v in [&mut self.max, &mut self.min, &mut self.peak, &mut self.peak_time, &mut self.sum_sq] {
            r.f64s_into("reducer channels", v)?;
        }
        self.count = r.usize()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!((e.peak[0] - a).abs() < 1e-12 && (e.peak_time[0] - 0.25).abs() < 1e-12);
        assert!((e.rms()[0] - a / 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_row_update_equals_the_channel_updates() {
        // Reference: `update` per channel then `end_step`; NaN first values and ties included.
        let mut rows = vec![[f64::NAN, 1.0, -2.0], [0.5, -1.0, 2.0], [-0.5, 3.0, -2.0], [0.5, f64::NAN, 1.0], [0.0, -0.0, 0.0], [-0.0, 0.0, -0.0]];
        // Pairs of channels inside and outside their bounds, in every combination.
        rows.extend((0..40).map(|k| [(k as f64 * 0.7).sin() * (1.0 + k as f64 * 0.05), (k as f64 * 1.3).cos(), -0.0]));
        let (mut a, mut b) = (Extremes::new(3), Extremes::new(3));
        for (k, row) in rows.iter().enumerate() {
            let t = 0.1 * k as f64;
            for (ch, &x) in row.iter().enumerate() {
                a.update(ch, t, x);
            }
            a.end_step();
            b.update_row(t, row);
        }
        let bits = |e: &Extremes| [&e.max, &e.min, &e.peak, &e.peak_time, &e.sum_sq].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(a.count, b.count);
        // Channels taken out and put back give the same reducers.
        let mut c = Extremes::new(3);
        c.set_channels(0, &b.channels(0..2));
        c.set_channels(2, &b.channels(2..3));
        assert_eq!(bits(&c), bits(&b));
        assert_eq!(c.count, b.count);
    }
}
