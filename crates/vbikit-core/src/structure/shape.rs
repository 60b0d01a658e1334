//! A shape vector with its derivatives at one point of a structure, stored sparse.

/// Sparse shape vector: `len` entries `(idx[k], n[k], dn[k], ddn[k])`; the buffers are
/// preallocated to the structure's `max_nnz` so filling it never allocates.
#[derive(Debug, Clone)]
pub struct ShapeVec {
    pub len: usize,
    pub idx: Vec<usize>,
    /// N(x): displacement interpolation [-] (rotation DOFs carry [m]).
    pub n: Vec<f64>,
    /// dN/dx [1/m].
    pub dn: Vec<f64>,
    /// d2N/dx2 [1/m^2].
    pub ddn: Vec<f64>,
}

impl ShapeVec {
    pub fn with_capacity(cap: usize) -> Self {
        ShapeVec { len: 0, idx: vec![0; cap], n: vec![0.0; cap], dn: vec![0.0; cap], ddn: vec![0.0; cap] }
    }
    pub fn clear(&mut self) {
        self.len = 0;
    }
    /// `sum_k n[k] q[idx[k]]`.
    #[inline]
    pub fn dot(&self, q: &[f64]) -> f64 {
        (0..self.len).map(|k| self.n[k] * q[self.idx[k]]).sum()
    }
    #[inline]
    pub fn dot_d1(&self, q: &[f64]) -> f64 {
        (0..self.len).map(|k| self.dn[k] * q[self.idx[k]]).sum()
    }
    #[inline]
    pub fn dot_d2(&self, q: &[f64]) -> f64 {
        (0..self.len).map(|k| self.ddn[k] * q[self.idx[k]]).sum()
    }
    /// `[N.y, N'.y, N''.y, N.v, N'.v]` in one pass (each entry of `y` and `v` gathered once);
    /// the same sums, in the same order, as the single dots.
    #[inline]
    pub fn dots_yv(&self, y: &[f64], v: &[f64]) -> [f64; 5] {
        let mut out = [0.0; 5];
        for k in 0..self.len {
            let (yk, vk) = (y[self.idx[k]], v[self.idx[k]]);
            out[0] += self.n[k] * yk;
            out[1] += self.dn[k] * yk;
            out[2] += self.ddn[k] * yk;
            out[3] += self.n[k] * vk;
            out[4] += self.dn[k] * vk;
        }
        out
    }
}
