//! Random profile synthesis (harmonic superposition, FFT), the energy-harvesting suspension paper's filtered white noise,
//! the Welch PSD and the ISO 8608 class fit.
//!
//! Reproducibility: every draw comes from a named generator, `rand_pcg::Pcg64Mcg`, whose
//! 128-bit state is a fixed hash of `(seed, sample, stream)` (SplitMix64 finaliser). A profile is
//! a pure function of its parameters: no global state, no thread-dependent order, no
//! `StdRng` (whose algorithm may change between rand versions). Ensemble member k is
//! `sample = k` of the same seed; `stream` separates independent parts of one profile (phases
//! of the left track, of the independent part of the right track, white noise, ...).

use std::f64::consts::PI;

use rand_core::Rng;
use rand_pcg::Pcg64Mcg;
use realfft::RealFftPlanner;

use super::psd::Spectrum;

/// Streams of one `(seed, sample)`: phases of the main (left) track, of the independent part of
/// the right track / right rail, Gaussian white noise, wheel phases.
pub const STREAM_MAIN: u64 = 0;
pub const STREAM_SECOND: u64 = 1;
pub const STREAM_NOISE: u64 = 2;
pub const STREAM_WHEEL: u64 = 3;

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator of `(seed, sample, stream)`.
pub fn rng(seed: u64, sample: u64, stream: u64) -> Pcg64Mcg {
    let a = splitmix(seed ^ splitmix(sample ^ splitmix(stream)));
    let b = splitmix(a ^ 0xD1B5_4A32_D192_ED03);
    Pcg64Mcg::new(((a as u128) << 64) | b as u128)
}

/// Uniform in [0, 1) with 53 random bits.
pub fn uniform(r: &mut Pcg64Mcg) -> f64 {
    (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Standard normal (Box-Muller; one of the pair is used, so the sequence is simple to reason
/// about).
pub fn normal(r: &mut Pcg64Mcg) -> f64 {
    let u1 = 1.0 - uniform(r); // (0, 1]: ln is finite
    let u2 = uniform(r);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// `n` phases uniform in [0, 2 pi).
pub fn phases(seed: u64, sample: u64, stream: u64, n: usize) -> Vec<f64> {
    let mut r = rng(seed, sample, stream);
    (0..n).map(|_| 2.0 * PI * uniform(&mut r)).collect()
}

/// Points between exact re-seeds of a harmonic's phasor recurrence in [`Harmonics::sample`].
const SAMPLE_BLOCK: usize = 512;
/// Harmonics advanced side by side in [`Harmonics::sample`] (8: the recurrences of 8
/// harmonics hide one another's multiply-add latency).
const HARMONIC_LANES: usize = 8;

/// Harmonic components `r(x) = sum_s amp_s cos(2 pi freq_s (x - x_ref) + phase_s)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonics {
    /// Spatial frequencies [cycle/m].
    pub freq: Vec<f64>,
    /// Amplitudes [m].
    pub amp: Vec<f64>,
    /// Phases [rad].
    pub phase: Vec<f64>,
    /// Phase reference abscissa [m].
    pub x_ref: f64,
}

/// Coherence between the two tracks of a path pair: `gamma(n)` in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coherence {
    /// The right track is the left one.
    Identical,
    /// Independent tracks.
    Independent,
    /// Constant coherence.
    Constant(f64),
    /// `gamma(n) = exp(-n / n_c)` (decays with frequency: long waves are shared by both tracks).
    Exponential { n_c: f64 },
}

impl Coherence {
    pub fn gamma(&self, n: f64) -> f64 {
        match *self {
            Coherence::Identical => 1.0,
            Coherence::Independent => 0.0,
            Coherence::Constant(g) => g,
            Coherence::Exponential { n_c } => (-n / n_c).exp(),
        }
    }
}

/// Combine per frequency the main-stream phase th1 and the second-stream phase th2 into the
/// right track: `gamma e^{i th1} + sqrt(1 - gamma^2) e^{i th2}` (cross-spectrum gamma G,
/// expected auto-spectrum G). Returns the amplitude factor and phase.
fn mix(gamma: f64, th1: f64, th2: f64) -> (f64, f64) {
    let s = (1.0 - gamma * gamma).max(0.0).sqrt();
    let (re, im) = (gamma * th1.cos() + s * th2.cos(), gamma * th1.sin() + s * th2.sin());
    (re.hypot(im), im.atan2(re))
}

/// Phases of the track: the left (or only) one, or the right one with a coherence.
fn track_phases(seed: u64, sample: u64, n: usize, freq: &[f64], right: Option<Coherence>) -> (Vec<f64>, Vec<f64>) {
    let th1 = phases(seed, sample, STREAM_MAIN, n);
    match right {
        None => (vec![1.0; n], th1),
        Some(c) => {
            let th2 = phases(seed, sample, STREAM_SECOND, n);
            (0..n).map(|i| mix(c.gamma(freq[i]), th1[i], th2[i])).unzip()
        }
    }
}

/// The eccentric flexible vehicle paper eqs 10-11 / the vehicle-track-soil paper eq 17: `n_harm` harmonics at the midpoints
/// `n_s = n_min + (s - 1/2) dn`, `dn = (n_max - n_min)/n_harm`, amplitudes
/// `sqrt(2 G(n_s) dn)`, phases uniform from `(seed, sample)`.
#[allow(clippy::too_many_arguments)] // the spectrum, band, count, seed pair, phase origin and track
pub fn harmonic_components(spec: &Spectrum, n_min: f64, n_max: f64, n_harm: usize, seed: u64, sample: u64, x_ref: f64, right: Option<Coherence>) -> Harmonics {
    let dn = (n_max - n_min) / n_harm as f64;
    let freq: Vec<f64> = (0..n_harm).map(|s| n_min + (s as f64 + 0.5) * dn).collect();
    let (fac, phase) = track_phases(seed, sample, n_harm, &freq, right);
    let amp = freq.iter().zip(&fac).map(|(&n, &f)| f * (2.0 * spec.eval(n) * dn).sqrt()).collect();
    Harmonics { freq, amp, phase, x_ref }
}

impl Harmonics {
    /// `[r, r', r'']` at x, exact.
    pub fn eval(&self, x: f64) -> [f64; 3] {
        let mut out = [0.0; 3];
        for i in 0..self.freq.len() {
            let k = 2.0 * PI * self.freq[i];
            let (s, c) = (k * (x - self.x_ref) + self.phase[i]).sin_cos();
            let a = self.amp[i];
            out[0] += a * c;
            out[1] -= a * k * s;
            out[2] -= a * k * k * c;
        }
        out
    }

    /// r at `x_start + j dx`, j < n_points (phasor recurrence, re-seeded exactly every 512
    /// points so that rounding does not accumulate over kilometres).
    ///
    /// Each harmonic's recurrence is one serial dependency chain over the points (a multiply
    /// and an add per point), so [`HARMONIC_LANES`] harmonics are advanced side by side: the
    /// chains overlap in the pipeline, and each point still receives `amp_i cos_i` for i in
    /// ascending order, every term computed as by one harmonic alone, so the sum is the same
    /// to the bit as harmonic after harmonic (`sample_one_by_one`, tested).
    pub fn sample(&self, x_start: f64, dx: f64, n_points: usize) -> Vec<f64> {
        let mut r = vec![0.0; n_points];
        let n = self.freq.len();
        let mut i = 0;
        while i < n {
            // One poll per harmonic, as when they went one by one.
            let lanes = HARMONIC_LANES.min(n - i);
            if (0..lanes).fold(false, |stop, _| crate::interrupt::poll() | stop) {
                // The caller checks `interrupt::check()` and discards the partial sum.
                break;
            }
            if lanes == HARMONIC_LANES {
                self.add_lanes::<HARMONIC_LANES>(i, &mut r, x_start, dx);
            } else {
                for j in i..n {
                    self.add_lanes::<1>(j, &mut r, x_start, dx);
                }
            }
            i += lanes;
        }
        r
    }

    /// Add harmonics `i0 .. i0 + L` to `r` (r[j] at `x_start + j dx`), in ascending order per
    /// point.
    #[inline(always)]
    fn add_lanes<const L: usize>(&self, i0: usize, r: &mut [f64], x_start: f64, dx: f64) {
        let (mut k, mut sd, mut cd, mut a, mut phase) = ([0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L]);
        for l in 0..L {
            k[l] = 2.0 * PI * self.freq[i0 + l];
            (sd[l], cd[l]) = (k[l] * dx).sin_cos();
            a[l] = self.amp[i0 + l];
            phase[l] = self.phase[i0 + l];
        }
        for (b, chunk) in r.chunks_mut(SAMPLE_BLOCK).enumerate() {
            let x0 = x_start + (b * SAMPLE_BLOCK) as f64 * dx;
            let (mut s, mut c) = ([0.0; L], [0.0; L]);
            for l in 0..L {
                (s[l], c[l]) = (k[l] * (x0 - self.x_ref) + phase[l]).sin_cos();
            }
            for v in chunk.iter_mut() {
                let mut acc = *v;
                for l in 0..L {
                    acc += a[l] * c[l];
                }
                *v = acc;
                for l in 0..L {
                    let c2 = c[l] * cd[l] - s[l] * sd[l];
                    s[l] = s[l] * cd[l] + c[l] * sd[l];
                    c[l] = c2;
                }
            }
        }
    }

    /// [`Harmonics::sample`] one harmonic after the other: the reference its interleaved
    /// lanes must equal bit for bit.
    #[cfg(test)]
    fn sample_one_by_one(&self, x_start: f64, dx: f64, n_points: usize) -> Vec<f64> {
        let mut r = vec![0.0; n_points];
        for i in 0..self.freq.len() {
            let k = 2.0 * PI * self.freq[i];
            let (sd, cd) = (k * dx).sin_cos();
            let a = self.amp[i];
            for (b, chunk) in r.chunks_mut(SAMPLE_BLOCK).enumerate() {
                let x0 = x_start + (b * SAMPLE_BLOCK) as f64 * dx;
                let (mut s, mut c) = (k * (x0 - self.x_ref) + self.phase[i]).sin_cos();
                for v in chunk.iter_mut() {
                    *v += a * c;
                    let c2 = c * cd - s * sd;
                    s = s * cd + c * sd;
                    c = c2;
                }
            }
        }
        r
    }

    /// The variance of the harmonic sum, `sum amp^2 / 2` [m^2].
    pub fn variance(&self) -> f64 {
        self.amp.iter().map(|a| a * a / 2.0).sum()
    }
}

thread_local! {
    /// The inverse real FFT plans of [`fft_profile`], built once per length and thread: a
    /// Monte Carlo sample draws one profile of the same length, and building the plan (the
    /// planner's algorithm choice, twiddle tables) was ~0.5 M instructions of a sample's
    /// ~1.7 M synthesis. A plan is chosen by the length alone, so a cached one computes what
    /// a new one would, to the bit; per thread, so a prepared model stays `Send + Sync`
    /// and the threads of `run_many` do not contend for a lock.
    static INVERSE_PLANS: std::cell::RefCell<RealFftPlanner<f64>> = std::cell::RefCell::new(RealFftPlanner::new());
}

/// FFT synthesis on `n_points` samples spaced `dx`: the inverse real FFT of a spectrum with
/// bins `n_k = k / (N dx)` (N = FFT length, the next power of two >= n_points), amplitude
/// `sqrt(2 G(n_k) df)` inside [n_min, n_max], zero outside, random phases. The result is
/// one period (N dx >= length) of a periodic realisation; its variance is exactly the sum of
/// the bins' `A^2 / 2`.
#[allow(clippy::too_many_arguments)] // the spectrum, band, grid, seed pair and track
pub fn fft_profile(spec: &Spectrum, n_min: f64, n_max: f64, dx: f64, n_points: usize, seed: u64, sample: u64, right: Option<Coherence>) -> Vec<f64> {
    let n = n_points.next_power_of_two().max(2);
    let df = 1.0 / (n as f64 * dx);
    let nb = n / 2 + 1;
    let freq: Vec<f64> = (0..nb).map(|k| k as f64 * df).collect();
    let (fac, phase) = track_phases(seed, sample, nb, &freq, right);
    let c2r = INVERSE_PLANS.with(|p| p.borrow_mut().plan_fft_inverse(n));
    let mut spec_buf = c2r.make_input_vec();
    for k in 1..nb - 1 {
        // Strictly below Nyquist: the Nyquist bin cannot carry a random phase.
        let nk = freq[k];
        if nk >= n_min && nk <= n_max {
            // Unnormalised inverse: x_j = sum over the full Hermitian spectrum, so a bin
            // X_k = (A/2) e^{i phi} gives A cos(2 pi n_k x_j + phi).
            let a = fac[k] * (2.0 * spec.eval(nk) * df).sqrt();
            spec_buf[k] = realfft::num_complex::Complex::from_polar(a / 2.0, phase[k]);
        }
    }
    let mut out = c2r.make_output_vec();
    c2r.process(&mut spec_buf, &mut out).expect("FFT sizes are consistent");
    out.truncate(n_points);
    out
}

/// The energy-harvesting suspension paper: `q' = -2 pi f0 q + 2 pi sqrt(g0 v) w(t)` sampled every `dt` [s], `n_steps + 1`
/// values from q(0) drawn from the stationary distribution (no start-up transient). The
/// discretisation is exact for the Ornstein-Uhlenbeck process:
/// `q_{k+1} = e^{-a dt} q_k + b sqrt((1 - e^{-2 a dt}) / (2 a)) xi_k`, a = 2 pi f0,
/// b = 2 pi sqrt(g0 v), xi_k standard normal; stationary variance b^2 / (2 a).
pub fn filtered_white_noise(g0: f64, speed: f64, f0: f64, dt: f64, n_steps: usize, seed: u64, sample: u64) -> Vec<f64> {
    let a = 2.0 * PI * f0;
    let b = 2.0 * PI * (g0 * speed).sqrt();
    let e = (-a * dt).exp();
    let sd = b * ((1.0 - e * e) / (2.0 * a)).sqrt();
    let mut r = rng(seed, sample, STREAM_NOISE);
    let mut q = Vec::with_capacity(n_steps + 1);
    let mut v = b / (2.0 * a).sqrt() * normal(&mut r);
    q.push(v);
    for k in 0..n_steps {
        if k % 65_536 == 0 && crate::interrupt::poll() {
            break; // the caller checks `interrupt::check()` and discards the partial series
        }
        v = e * v + sd * normal(&mut r);
        q.push(v);
    }
    q
}

/// Forward real FFT of `x`, unnormalised: `x.len() / 2 + 1` bins `X_k = sum_j x_j e^{-2 pi i j k / N}`.
/// The primitive under [`welch`], exposed so that other crates (the integration tests'
/// independent Welch reference) need not instantiate the generic FFT themselves: rustfft's
/// planner, monomorphised in a test crate at opt-level 3, was most of a clean `cargo test`.
pub fn real_fft(x: &[f64]) -> Vec<realfft::num_complex::Complex<f64>> {
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(x.len());
    let mut buf = x.to_vec();
    let mut out = fft.make_output_vec();
    fft.process(&mut buf, &mut out).expect("FFT sizes are consistent");
    out
}

/// Welch one-sided PSD of samples spaced `dx`: Hann window, 50 % overlap, segments of
/// `seg` samples (mean removed per segment). Returns (frequencies [1/unit of dx], PSD
/// [unit^2 * dx-unit]).
pub fn welch(r: &[f64], dx: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    let seg = seg.min(r.len()).max(2);
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(seg);
    let win: Vec<f64> = (0..seg).map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos()).collect();
    let u: f64 = win.iter().map(|w| w * w).sum();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut count = 0usize;
    let step = seg / 2;
    let mut start = 0;
    let mut buf = fft.make_input_vec();
    let mut out = fft.make_output_vec();
    while start + seg <= r.len() {
        let s = &r[start..start + seg];
        let mean = s.iter().sum::<f64>() / seg as f64;
        for i in 0..seg {
            buf[i] = (s[i] - mean) * win[i];
        }
        fft.process(&mut buf, &mut out).expect("FFT sizes are consistent");
        for (a, c) in acc.iter_mut().zip(&out) {
            *a += c.norm_sqr();
        }
        count += 1;
        start += step;
    }
    let scale = 2.0 * dx / (u * count.max(1) as f64);
    let last = acc.len() - 1;
    let psd = acc.iter().enumerate().map(|(k, a)| if k == 0 || (seg.is_multiple_of(2) && k == last) { a * scale / 2.0 } else { a * scale }).collect();
    let f = (0..=last).map(|k| k as f64 / (seg as f64 * dx)).collect();
    (f, psd)
}

/// Fitted ISO 8608 level: `Gd(n0) = int G_welch dn / int (n/n0)^-w dn` over the Welch bins in
/// [n_min, n_max] (a ratio of band powers: unbiased, unlike a fit of log periodogram values).
pub fn fit_gd_n0(r: &[f64], dx: f64, n_min: f64, n_max: f64, n0: f64, w: f64) -> f64 {
    // Segments long enough to put ~16 bins below 2 n_min.
    let want = (16.0 / (n_min * dx)).ceil() as usize;
    let seg = want.next_power_of_two().min(r.len().next_power_of_two() / 2).max(16);
    let (f, g) = welch(r, dx, seg);
    let (mut num, mut den) = (0.0, 0.0);
    for (&n, &p) in f.iter().zip(&g) {
        if n >= n_min && n <= n_max {
            num += p;
            den += (n / n0).powf(-w);
        }
    }
    num / den
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interleaved synthesis equals harmonic-after-harmonic to the bit: every count of
    /// harmonics modulo the lanes, fewer harmonics than lanes, grids shorter and longer than a
    /// re-seeding block and not a multiple of it.
    #[test]
    fn interleaved_sample_equals_one_by_one_bit_for_bit() {
        let spec = Spectrum::DeckRoughness { s0: 16e-6, omega0: 1.0 / (2.0 * PI), omega_l: 0.01 };
        for n_harm in [1, 3, 7, 8, 9, 16, 23, 1000] {
            let h = harmonic_components(&spec, 0.01, 3.0, n_harm, 7, 3, -20.0, None);
            for n_points in [1, 5, 511, 512, 513, 2881] {
                let (a, b) = (h.sample(-20.0, 1.0 / 48.0, n_points), h.sample_one_by_one(-20.0, 1.0 / 48.0, n_points));
                assert_eq!(a.len(), b.len());
                for (j, (x, y)) in a.iter().zip(&b).enumerate() {
                    assert_eq!(x.to_bits(), y.to_bits(), "n_harm {n_harm}, n_points {n_points}, point {j}: {x} != {y}");
                }
            }
        }
    }
}
