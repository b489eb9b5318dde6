//! Compressed sparse rows, for the mass matrix.

use nalgebra::DMatrix;

/// A sparse matrix by rows (compressed sparse rows). A linkage's mass
/// matrix in natural coordinates has 2-4 non-zeros per row of a point's
/// coordinate and none in the DOF angles' rows (src/model/linkage/compile/mass.rs),
/// and every step multiplies by it some ten times.
#[derive(Debug, Clone)]
pub struct SparseRows {
    /// Row `i`'s entries (column, value) are `start[i]..start[i + 1]` of
    /// `entries`.
    start: Vec<usize>,
    entries: Vec<(usize, f64)>,
    ncols: usize,
    /// The same matrix by pairs of rows, when it is `P ⊗ I_2` on its
    /// leading `2p x 2p` block and zero elsewhere (a mass matrix of points
    /// in the plane: the x and y rows of a point have the same entries, in
    /// the x and y columns): pair `i`'s entries (point, value) are
    /// `start[i]..start[i + 1]`. Each pair of sums in the order of the rows'.
    pairs: Option<Rows>,
}

/// Row starts and (column, value) entries of compressed sparse rows.
type Rows = (Vec<usize>, Vec<(usize, f64)>);

impl SparseRows {
    /// The non-zero entries of `a`, each row in ascending column order.
    pub fn from_dense(a: &DMatrix<f64>) -> Self {
        let mut m = Self {
            start: vec![0],
            entries: Vec::new(),
            ncols: a.ncols(),
            pairs: Self::pairs_of(a),
        };
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                if a[(i, j)] != 0.0 {
                    m.entries.push((j, a[(i, j)]));
                }
            }
            m.start.push(m.entries.len());
        }
        m
    }

    /// `a` by pairs of rows, if it is `P ⊗ I_2` on a leading block and
    /// zero outside it.
    fn pairs_of(a: &DMatrix<f64>) -> Option<Rows> {
        let n = a.nrows();
        if a.ncols() != n {
            return None;
        }
        let p = n / 2;
        let inside = |i: usize| i < 2 * p;
        let (mut start, mut entries) = (vec![0], Vec::new());
        for i in 0..n {
            for j in 0..n {
                let v = a[(i, j)];
                let ok = if !inside(i) || !inside(j) || i % 2 != j % 2 {
                    v == 0.0
                } else {
                    v.to_bits() == a[(i - i % 2, j - j % 2)].to_bits()
                };
                if !ok {
                    return None;
                }
            }
        }
        for i in 0..p {
            for j in 0..p {
                let v = a[(2 * i, 2 * j)];
                if v != 0.0 {
                    entries.push((j, v));
                }
            }
            start.push(entries.len());
        }
        Some((start, entries))
    }

    /// `out = a x`; each sum in ascending column order, as the dense
    /// product's (the zeros it skips add nothing).
    pub fn mul_vec(&self, x: &[f64], out: &mut [f64]) {
        debug_assert!(x.len() == self.ncols && out.len() + 1 >= self.start.len());
        let x = &x[..self.ncols];
        if let Some((start, entries)) = &self.pairs {
            let n = self.start.len() - 1;
            let out = &mut out[..n];
            let (paired, rest) = out.split_at_mut(2 * (start.len() - 1));
            for (o, w) in paired.chunks_exact_mut(2).zip(start.windows(2)) {
                let (mut sx, mut sy) = (0.0, 0.0);
                for &(j, v) in &entries[w[0]..w[1]] {
                    sx += v * x[2 * j];
                    sy += v * x[2 * j + 1];
                }
                o[0] = sx;
                o[1] = sy;
            }
            rest.fill(0.0);
            return;
        }
        for (o, w) in out.iter_mut().zip(self.start.windows(2)) {
            let mut s = 0.0;
            for &(j, v) in &self.entries[w[0]..w[1]] {
                s += v * x[j];
            }
            *o = s;
        }
    }

    /// `out = a b`, column by column.
    pub fn mul_into(&self, out: &mut DMatrix<f64>, b: &DMatrix<f64>) {
        let (n, k) = (self.start.len() - 1, self.ncols);
        debug_assert_eq!((b.nrows(), out.nrows(), out.ncols()), (k, n, b.ncols()));
        let (b, o) = (b.as_slice(), out.as_mut_slice());
        for (bj, oj) in b.chunks_exact(k).zip(o.chunks_exact_mut(n)) {
            self.mul_vec(bj, oj);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::sample;
    use nalgebra::DVector;

    #[test]
    fn sparse_rows_multiply_like_the_dense_matrix() {
        let mut a = sample(5, 7).resize(5, 4, 0.0);
        a[(1, 2)] = 0.0;
        a[(3, 0)] = 0.0;
        for j in 0..4 {
            a[(4, j)] = 0.0;
        }
        let sparse = SparseRows::from_dense(&a);
        let b = sample(4, 3).resize(4, 3, 0.25);
        let mut out = DMatrix::from_element(5, 3, f64::NAN);
        sparse.mul_into(&mut out, &b);
        assert!((&out - &a * &b).amax() < 1e-12, "{out}");
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut y = [f64::NAN; 5];
        sparse.mul_vec(&x, &mut y);
        let dense = &a * DVector::from_column_slice(&x);
        for i in 0..5 {
            assert!((y[i] - dense[i]).abs() < 1e-12);
        }
        assert_eq!(y[4], 0.0, "an empty row");
        assert!(sparse.pairs.is_none());
        // A mass matrix of two points (P ⊗ I_2) and an angle without mass
        // takes the paired rows.
        let p = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 3.0]);
        let mut m = DMatrix::zeros(5, 5);
        for i in 0..2 {
            for j in 0..2 {
                for axis in 0..2 {
                    m[(2 * i + axis, 2 * j + axis)] = p[(i, j)];
                }
            }
        }
        let sparse = SparseRows::from_dense(&m);
        assert!(sparse.pairs.is_some());
        let x = [1.0, -2.0, 0.5, 3.0, 7.0];
        let mut y = [f64::NAN; 5];
        sparse.mul_vec(&x, &mut y);
        let dense = &m * DVector::from_column_slice(&x);
        assert_eq!(y.as_slice(), dense.as_slice());
        // Not paired: the y rows differ from the x rows.
        m[(1, 3)] = 0.25;
        m[(3, 1)] = 0.25;
        let sparse = SparseRows::from_dense(&m);
        assert!(sparse.pairs.is_none());
        sparse.mul_vec(&x, &mut y);
        let dense = &m * DVector::from_column_slice(&x);
        assert_eq!(y.as_slice(), dense.as_slice());
    }
}
