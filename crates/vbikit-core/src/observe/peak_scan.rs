//! The largest magnitude over a set of single-coordinate channels, for the deck-peak scan of
//! the recorder (every node of an FE deck, every step).

/// `max_k |coef[k] y[idx[k]]|` (0 for none; NaN products are skipped, as a strict `>`
/// comparison skips them), in four independent running maxima: a maximum does not depend on
/// the order it is taken in, and four chains overlap where one would wait on each compare.
#[inline]
pub fn max_abs_product(idx: &[usize], coef: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (i4, c4) = (idx.chunks_exact(4), coef.chunks_exact(4));
    let (ir, cr) = (i4.remainder(), c4.remainder());
    for (i, c) in i4.zip(c4) {
        for l in 0..4 {
            let a = (c[l] * y[i[l]]).abs();
            if a > acc[l] {
                acc[l] = a;
            }
        }
    }
    for (&i, &c) in ir.iter().zip(cr) {
        let a = (c * y[i]).abs();
        if a > acc[0] {
            acc[0] = a;
        }
    }
    acc.into_iter().fold(0.0, |m, a| if a > m { a } else { m })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maximum_equals_the_sequential_scan() {
        // Reference: the recorder's former scan, node by node with a strict `>`.
        let y: Vec<f64> = (0..23).map(|k| ((k * 7919) % 23) as f64 * if k % 3 == 0 { -1.0 } else { 1.0 } - 4.0).collect();
        for n in 0..12 {
            let idx: Vec<usize> = (0..n).map(|k| (2 * k + 1) % y.len()).collect();
            let coef: Vec<f64> = (0..n).map(|k| 0.5 + k as f64).collect();
            let mut reference = 0.0f64;
            for (&i, &c) in idx.iter().zip(&coef) {
                if (c * y[i]).abs() > reference {
                    reference = (c * y[i]).abs();
                }
            }
            assert_eq!(max_abs_product(&idx, &coef, &y).to_bits(), reference.to_bits(), "n = {n}");
        }
        let with_nan = [f64::NAN, 2.0, -3.0, f64::NAN, 1.0];
        assert_eq!(max_abs_product(&[0, 1, 2, 3, 4], &[1.0; 5], &with_nan), 3.0);
    }
}
