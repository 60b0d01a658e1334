//! Cubic spline interpolation with not-a-knot end conditions, the default of MATLAB `spline`
//! and scipy `CubicSpline` (the VBI lecture interpolates its road profile with MATLAB `spline`).
//!
//! - Built in O(n): the knot slopes solve a tridiagonal system (interior rows: continuity of
//!   the second derivative; end rows: continuity of the third derivative at the second and
//!   the second-last knot, written in the tridiagonal form scipy uses). The end rows are not
//!   diagonally dominant, so the solve is Gaussian elimination with partial pivoting on the
//!   band (LAPACK `dgtsv`), not the plain Thomas algorithm.
//! - Evaluated without allocating. The interval is found in O(1) on (nearly) uniform knots,
//!   the synthesised road profiles' case (a guess from the mean spacing, corrected by a step
//!   or two to the same interval the binary search gives), in O(log n) by binary search
//!   otherwise: the binary search was a third of a rough-road crossing's profile work.
//! - As MATLAB: 2 samples give the straight line, 3 samples the parabola through them (the
//!   not-a-knot conditions cannot be imposed on fewer than 4 knots).
//! - Outside `[x_0, x_{n-1}]` the spline is *not* extrapolated: [`CubicSpline::eval_clamped`]
//!   holds the end value with zero slope (what a road profile needs; a cubic extrapolation
//!   of a rough road diverges within a few sample spacings).

use crate::error::{CoreError, Result};

/// A piecewise cubic `y(x) = a + b t + c t^2 + d t^3`, `t = x - x_i` on `[x_i, x_{i+1}]`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Knots, strictly increasing.
    x: Vec<f64>,
    /// Per interval `[a, b, c, d]` (one fewer than the knots).
    coef: Vec<[f64; 4]>,
    /// `1 / mean spacing` [1/m] when every knot lies within half a mean spacing of the
    /// uniform grid `x_0 + i mean` (an interval guess is then at most two steps off); 0:
    /// binary search.
    inv_spacing: f64,
}

impl CubicSpline {
    /// Not-a-knot spline through `(x[i], y[i])`. Errors name the fields `x` and `y`.
    pub fn new(x: Vec<f64>, y: &[f64]) -> Result<Self> {
        Self::with_fields(x, y, "x", "y")
    }

    /// As [`CubicSpline::new`], naming the inputs `x_field`, `y_field` in errors (e.g.
    /// `profiles[0].x`, `profiles[0].elevation`).
    pub fn with_fields(x: Vec<f64>, y: &[f64], x_field: &str, y_field: &str) -> Result<Self> {
        let n = y.len();
        if n < 2 {
            return Err(CoreError::config(y_field, format!("{n} samples"), "needs at least 2 samples"));
        }
        if x.len() != n {
            return Err(CoreError::config(x_field, format!("{} values", x.len()), format!("must have as many values as {y_field} ({n})")));
        }
        for (i, v) in y.iter().enumerate() {
            if !v.is_finite() {
                return Err(CoreError::config(format!("{y_field}[{i}]"), v, "must be finite"));
            }
        }
        for i in 0..n {
            if !x[i].is_finite() {
                return Err(CoreError::config(format!("{x_field}[{i}]"), x[i], "must be finite"));
            }
            if i > 0 && !(x[i] > x[i - 1]) {
                return Err(CoreError::config(format!("{x_field}[{i}]"), x[i], format!("must be strictly increasing (previous value {})", x[i - 1])));
            }
        }
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let m: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let slopes = match n {
            2 => vec![m[0], m[0]],
            // The parabola through three points, y = y0 + m0 t + c t (t - h0) in Newton form
            // (c = second divided difference), has slope m0 + c (2 t - h0): exact knot
            // slopes, so the Hermite cubics below reproduce it exactly (their d is 0).
            3 => {
                let c = (m[1] - m[0]) / (h[0] + h[1]); // y'' / 2
                vec![m[0] - c * h[0], m[0] + c * h[0], m[1] + c * h[1]]
            }
            _ => not_a_knot_slopes(&x, &h, &m)
                .ok_or_else(|| CoreError::config(x_field, "knots", "the spline system is singular (duplicate or badly scaled knots)"))?,
        };
        let coef = (0..n - 1)
            .map(|i| {
                let (s0, s1, hi) = (slopes[i], slopes[i + 1], h[i]);
                [y[i], s0, (3.0 * m[i] - 2.0 * s0 - s1) / hi, (s0 + s1 - 2.0 * m[i]) / (hi * hi)]
            })
            .collect();
        let mean = (x[n - 1] - x[0]) / (n - 1) as f64;
        let uniform = x.iter().enumerate().all(|(i, &xi)| (xi - (x[0] + i as f64 * mean)).abs() <= 0.5 * mean);
        Ok(CubicSpline { x, coef, inv_spacing: if uniform { 1.0 / mean } else { 0.0 } })
    }

    /// The interval `i` in `0..n-1` whose cubic holds at `x`: the last knot `<= x`, clamped
    /// to the intervals (0 below the first knot and for NaN, the last interval at and past
    /// the last knot): what `partition_point(|k| k <= x)` minus one, clamped, gives.
    #[inline]
    fn interval(&self, x: f64) -> usize {
        let last = self.coef.len() - 1;
        if self.inv_spacing == 0.0 {
            return self.x.partition_point(|&k| k <= x).clamp(1, self.coef.len()) - 1;
        }
        // `as usize` saturates: negative and NaN give 0, beyond the knots `usize::MAX`.
        let mut i = (((x - self.x[0]) * self.inv_spacing) as usize).min(last);
        while i < last && self.x[i + 1] <= x {
            i += 1;
        }
        while i > 0 && self.x[i] > x {
            i -= 1;
        }
        i
    }

    /// Knots and the values at them.
    pub fn knots(&self) -> (Vec<f64>, Vec<f64>) {
        let mut y: Vec<f64> = self.coef.iter().map(|c| c[0]).collect();
        y.push(self.eval(self.x[self.x.len() - 1])[0]);
        (self.x.clone(), y)
    }

    /// The interpolation interval `(x_0, x_{n-1})` [m].
    pub fn domain(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// `[y, y', y'']` at `x` inside the domain; outside it, the cubic of the end interval is
    /// extrapolated (see [`CubicSpline::eval_clamped`] for the hold used by profiles).
    pub fn eval(&self, x: f64) -> [f64; 3] {
        self.eval_in(self.interval(x), x)
    }

    /// The cubic of interval `i` at `x`.
    #[inline(always)]
    fn eval_in(&self, i: usize, x: f64) -> [f64; 3] {
        cubic(&self.coef[i], x - self.x[i])
    }

    /// [`CubicSpline::eval_clamped`] for a point that moves a little between calls (a wheel,
    /// step after step), through `cursor`: the interval of the last call. The interval is
    /// searched from the cursor's (a compare or two: a wheel moves a fraction of a knot
    /// spacing a step) and the cursor set to it, so the next calls inside it are
    /// [`SplineCursor::eval`] alone. The interval found is the one
    /// [`CubicSpline::interval`] gives (the last knot `<= x`, clamped) whatever the cursor
    /// held, and the cubic is evaluated by the one formula, so the value is the same to the
    /// bit. A cursor belongs to one spline.
    #[inline(never)]
    pub fn eval_clamped_from(&self, x: f64, cursor: &mut SplineCursor) -> [f64; 3] {
        let (x0, x1) = self.domain();
        // Outside the domain, and NaN: the hold (or NaN) of `eval_clamped`, no search.
        if !(x >= x0 && x <= x1) {
            return self.eval_clamped(x);
        }
        let last = self.coef.len() - 1;
        let mut i = cursor.interval.min(last);
        // x0 <= x <= x1: walking up stops at the last knot <= x (or the last interval),
        // walking down at the last knot <= x (x_0 <= x ends it at 0 at the latest).
        while i < last && self.x[i + 1] <= x {
            i += 1;
        }
        while i > 0 && self.x[i] > x {
            i -= 1;
        }
        // Interval i holds [x_i, x_{i+1}); the last one [x_i, x_{n-1}], that is up to the
        // float after x_{n-1} excluded.
        let hi = if i < last { self.x[i + 1] } else { x1.next_up() };
        *cursor = SplineCursor { lo: self.x[i], hi, coef: self.coef[i], interval: i };
        cubic(&self.coef[i], x - self.x[i])
    }

    /// `[y, y', y'']` at `x`, holding the end value with zero slope and curvature outside
    /// the domain.
    pub fn eval_clamped(&self, x: f64) -> [f64; 3] {
        let (x0, x1) = self.domain();
        if x < x0 {
            [self.coef[0][0], 0.0, 0.0]
        } else if x > x1 {
            [self.eval(x1)[0], 0.0, 0.0]
        } else {
            self.eval(x)
        }
    }
}

/// `[y, y', y'']` of the cubic `[a, b, c, d]` at `t = x - x_i`: the one formula of every
/// evaluation (the same bits whichever search found the interval).
#[inline(always)]
fn cubic(&[a, b, c, d]: &[f64; 4], t: f64) -> [f64; 3] {
    [a + t * (b + t * (c + t * d)), b + t * (2.0 * c + 3.0 * t * d), 2.0 * c + 6.0 * t * d]
}

/// The interval of a spline where a moving point was last evaluated
/// ([`CubicSpline::eval_clamped_from`]): `[lo, hi)` and its cubic. A new cursor holds no
/// interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplineCursor {
    lo: f64,
    hi: f64,
    coef: [f64; 4],
    interval: usize,
}

impl Default for SplineCursor {
    fn default() -> Self {
        // No x (not even an infinite one or NaN) is in [inf, -inf).
        SplineCursor { lo: f64::INFINITY, hi: f64::NEG_INFINITY, coef: [0.0; 4], interval: 0 }
    }
}

impl SplineCursor {
    /// The spline at `x` when `x` is in the cursor's interval (the value
    /// [`CubicSpline::eval_clamped`] gives, to the bit), else `None`.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> Option<[f64; 3]> {
        if x >= self.lo && x < self.hi {
            Some(cubic(&self.coef, x - self.lo))
        } else {
            None
        }
    }
}

/// Knot slopes of the not-a-knot spline (n >= 4) from the tridiagonal system of scipy's
/// `CubicSpline`: interior row i (C2 continuity at x_i)
/// `h_i s_{i-1} + 2 (h_{i-1} + h_i) s_i + h_{i-1} s_{i+1} = 3 (h_i m_{i-1} + h_{i-1} m_i)`,
/// first row (C3 continuity at x_1, with d = x_2 - x_0)
/// `h_1 s_0 + d s_1 = ((h_0 + 2 d) h_1 m_0 + h_0^2 m_1) / d`, and the mirror image last row.
fn not_a_knot_slopes(x: &[f64], h: &[f64], m: &[f64]) -> Option<Vec<f64>> {
    let n = x.len();
    let mut sub = vec![0.0; n - 1]; // sub[i] = A[i+1][i]
    let mut diag = vec![0.0; n];
    let mut sup = vec![0.0; n - 1]; // sup[i] = A[i][i+1]
    let mut rhs = vec![0.0; n];
    let d0 = x[2] - x[0];
    diag[0] = h[1];
    sup[0] = d0;
    rhs[0] = ((h[0] + 2.0 * d0) * h[1] * m[0] + h[0] * h[0] * m[1]) / d0;
    for i in 1..n - 1 {
        sub[i - 1] = h[i];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        sup[i] = h[i - 1];
        rhs[i] = 3.0 * (h[i] * m[i - 1] + h[i - 1] * m[i]);
    }
    let dn = x[n - 1] - x[n - 3];
    sub[n - 2] = dn;
    diag[n - 1] = h[n - 3];
    rhs[n - 1] = (h[n - 2] * h[n - 2] * m[n - 3] + (2.0 * dn + h[n - 2]) * h[n - 3] * m[n - 2]) / dn;
    solve_tridiagonal(&mut sub, &mut diag, &mut sup, &mut rhs)?;
    Some(rhs)
}

/// Solve a tridiagonal system in place by Gaussian elimination with partial pivoting (the
/// algorithm of LAPACK `dgtsv`): `sub`, `diag`, `sup` are destroyed, `rhs` becomes the
/// solution. Row interchanges fill one extra superdiagonal, kept in `sub`. `None` if singular.
pub fn solve_tridiagonal(sub: &mut [f64], diag: &mut [f64], sup: &mut [f64], rhs: &mut [f64]) -> Option<()> {
    let n = diag.len();
    assert!(sub.len() + 1 == n && sup.len() + 1 == n && rhs.len() == n, "tridiagonal sizes");
    for i in 0..n - 1 {
        if diag[i].abs() >= sub[i].abs() {
            if diag[i] == 0.0 {
                return None;
            }
            let f = sub[i] / diag[i];
            diag[i + 1] -= f * sup[i];
            rhs[i + 1] -= f * rhs[i];
            sub[i] = 0.0; // now the second superdiagonal U[i][i+2]
        } else {
            // Interchange rows i and i+1.
            let f = diag[i] / sub[i];
            diag[i] = sub[i];
            let t = diag[i + 1];
            diag[i + 1] = sup[i] - f * t;
            if i + 2 < n {
                sub[i] = sup[i + 1];
                sup[i + 1] = -f * sub[i];
            } else {
                sub[i] = 0.0;
            }
            sup[i] = t;
            let t = rhs[i];
            rhs[i] = rhs[i + 1];
            rhs[i + 1] = t - f * rhs[i + 1];
        }
    }
    if diag[n - 1] == 0.0 {
        return None;
    }
    rhs[n - 1] /= diag[n - 1];
    if n > 1 {
        rhs[n - 2] = (rhs[n - 2] - sup[n - 2] * rhs[n - 1]) / diag[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        rhs[i] = (rhs[i] - sup[i] * rhs[i + 1] - sub[i] * rhs[i + 2]) / diag[i];
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::CubicSpline;

    /// The interval rule of the binary search, the reference for the uniform-knot guess.
    fn by_binary_search(s: &CubicSpline, x: f64) -> usize {
        s.x.partition_point(|&k| k <= x).clamp(1, s.coef.len()) - 1
    }

    #[test]
    fn the_interval_guess_finds_the_binary_searchs_interval() {
        // Uniform knots with the round-off of a synthesised grid (x_i = x0 + i h), knots
        // within half a spacing of a uniform grid, and irregular knots (binary search).
        let uniform: Vec<f64> = (0..2601).map(|i| -10.0 + i as f64 * 0.05).collect();
        let jittered: Vec<f64> = (0..400).map(|i| i as f64 + 0.4 * ((i * 7919 % 13) as f64 / 13.0 - 0.5)).collect();
        let irregular: Vec<f64> = (0..50).map(|i| (i * i) as f64 * 0.1).collect();
        for (knots, guessed) in [(uniform, true), (jittered, true), (irregular, false)] {
            let y: Vec<f64> = knots.iter().map(|x| (0.3 * x).sin()).collect();
            let s = CubicSpline::new(knots.clone(), &y).unwrap();
            assert_eq!(s.inv_spacing != 0.0, guessed);
            let (x0, x1) = s.domain();
            let mut xs: Vec<f64> = knots.clone();
            xs.extend(knots.iter().map(|k| k + 1e-12 * (1.0 + k.abs())));
            xs.extend(knots.iter().map(|k| k - 1e-12 * (1.0 + k.abs())));
            xs.extend((0..10_000).map(|i| x0 - 5.0 + (x1 - x0 + 10.0) * (i as f64 * 0.618_033_988_749_895).fract()));
            xs.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e300, 1e300]);
            for &x in &xs {
                assert_eq!(s.interval(x), by_binary_search(&s, x), "x = {x}");
            }
            // The search from a hint gives the same values to the bit, from any hint (the
            // last interval, none, the first, past the end) and along a monotone path.
            let mut along = super::SplineCursor::default();
            let mut path: Vec<f64> = (0..20_000).map(|i| x0 - 1.0 + (x1 - x0 + 2.0) * i as f64 / 20_000.0).collect();
            path.extend(xs.iter().copied());
            for x in path {
                let want = s.eval_clamped(x).map(f64::to_bits);
                let starts = [0, s.coef.len() / 2, usize::MAX].map(|interval| super::SplineCursor { interval, ..Default::default() });
                for mut cursor in [[along].as_slice(), &starts].concat() {
                    assert_eq!(s.eval_clamped_from(x, &mut cursor).map(f64::to_bits), want, "x = {x}, from {cursor:?}");
                }
                // Along the path: the cursor's own value when x is in its interval.
                let got = along.eval(x).unwrap_or_else(|| s.eval_clamped_from(x, &mut along));
                assert_eq!(got.map(f64::to_bits), want, "x = {x} along the path");
            }
        }
    }
}
