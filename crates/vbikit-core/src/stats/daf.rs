//! Dynamic amplification factor of one response history.

/// DAF = max_t |dynamic| / max_t |quasi-static| for column `col` of two row-major `n_t x n_cols`
/// histories. NaN when the quasi-static response is identically zero (e.g. at a support).
pub fn dynamic_amplification(dynamic: &[f64], quasi_static: &[f64], n_cols: usize, col: usize) -> f64 {
    let peak = |v: &[f64]| v.iter().skip(col).step_by(n_cols.max(1)).fold(0.0f64, |m, x| m.max(x.abs()));
    let s = peak(quasi_static);
    if s > 0.0 {
        peak(dynamic) / s
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_of_peaks_per_column() {
        // Two columns: the second is dynamic 1.5x the static peak.
        let dynamic = [0.0, -1.0, 0.5, -3.0];
        let quasi = [0.0, -2.0, 1.0, -1.0];
        assert_eq!(dynamic_amplification(&dynamic, &quasi, 2, 0), 0.5);
        assert_eq!(dynamic_amplification(&dynamic, &quasi, 2, 1), 1.5);
    }
}
