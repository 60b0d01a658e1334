//! A history array sized for its run before the run starts, its zeros from a zeroed
//! allocation rather than a fill (the recorder writes each row by index, `record/per_step.rs`).

use crate::error::{CoreError, Result};

/// Size a history written by index (`record/per_step.rs`) for `rows` rows of `width` values.
/// The zeros come from the allocator's zeroed allocation (`calloc`), not a fill: memory fresh
/// from the system is zero already, so a run's histories cost no `memset` (1.0 M
/// instructions of the main job's 61 M, README_BENCH.md `step11`); every row is written
/// before it is read, as before.
pub(super) fn presize(v: &mut Vec<f64>, rows: usize, width: usize) -> Result<()> {
    *v = zeroed(rows.saturating_mul(width))?;
    Ok(())
}

/// `n` zeros in a vector of capacity `n`, or the recorder's out-of-memory error (field `outputs`).
fn zeroed(n: usize) -> Result<Vec<f64>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let oom = || CoreError::OutOfMemory { field: "outputs".into(), bytes: n.saturating_mul(std::mem::size_of::<f64>()) };
    let layout = std::alloc::Layout::array::<f64>(n).map_err(|_| oom())?;
    // SAFETY: `layout` has a non-zero size (n > 0).
    let ptr = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<f64>();
    if ptr.is_null() {
        return Err(oom());
    }
    // SAFETY: `ptr` was allocated by the global allocator with the layout of `n` f64 (a
    // `Vec<f64>`'s own for capacity `n`), and all `n` values are initialised (all-zero bits
    // are 0.0).
    Ok(unsafe { Vec::from_raw_parts(ptr, n, n) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_presized_history_is_zeros_of_its_size() {
        for (rows, width) in [(0, 3), (5, 0), (1, 1), (10_351, 2), (70_000, 4)] {
            let mut v = vec![1.0; 7];
            presize(&mut v, rows, width).expect("allocated");
            assert_eq!(v.len(), rows * width);
            assert!(v.capacity() >= rows * width);
            assert!(v.iter().all(|x| x.to_bits() == 0), "{rows} x {width}");
        }
        let mut v = Vec::new();
        assert!(matches!(presize(&mut v, usize::MAX / 4, 4), Err(CoreError::OutOfMemory { .. })));
    }
}
