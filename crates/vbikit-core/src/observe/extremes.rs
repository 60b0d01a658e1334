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
    /// [`Extremes::update`] per channel then [`Extremes::end_step`], in one pass over the
    /// channels without an index check per array (the recorder's reducers, every step).
    #[inline]
    pub fn update_row(&mut self, t: f64, xs: &[f64]) {
        let n = xs.len().min(self.max.len());
        let (max, min) = (&mut self.max[..n], &mut self.min[..n]);
        let (peak, peak_time, sum_sq) = (&mut self.peak[..n], &mut self.peak_time[..n], &mut self.sum_sq[..n]);
        for ch in 0..n {
            let x = xs[ch];
            if !(max[ch] >= x) {
                max[ch] = x;
            }
            if !(min[ch] <= x) {
                min[ch] = x;
            }
            if !(peak[ch].abs() >= x.abs()) {
                peak[ch] = x;
                peak_time[ch] = t;
            }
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
        let rows = [[f64::NAN, 1.0, -2.0], [0.5, -1.0, 2.0], [-0.5, 3.0, -2.0], [0.5, f64::NAN, 1.0]];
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
