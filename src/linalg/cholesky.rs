//! Cholesky `L L^T` on a reusable workspace.

use super::Singular;
use nalgebra::DMatrix;

/// A Cholesky factorization `a = L L^T` of a symmetric positive-definite
/// matrix, kept in a reusable workspace.
#[derive(Debug, Clone)]
pub struct Cholesky {
    n: usize,
    /// `L`, column-major (`L_ik` at `k * n + i`); only the lower triangle
    /// is written or read.
    l: Vec<f64>,
    /// `1 / L_ii`, so that the solves multiply (as `Lu`'s).
    inverse_diagonal: Vec<f64>,
}

impl Cholesky {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            inverse_diagonal: vec![0.0; n],
        }
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    /// Factors the symmetric matrix `a` (only its lower triangle is read).
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        debug_assert_eq!(a.shape(), (self.n, self.n));
        // As `Lu`'s: the sizes of the presets' `Mbar` (g = 1, 2) and of
        // small innovation covariances known at compile time.
        match self.n {
            1 => self.factor_fixed::<1>(a),
            2 => self.factor_fixed::<2>(a),
            3 => self.factor_fixed::<3>(a),
            // The SCKF's constraint passes (2nd: 8 and 12), natively.
            #[cfg(not(target_arch = "wasm32"))]
            8 => self.factor_fixed::<8>(a),
            #[cfg(not(target_arch = "wasm32"))]
            12 => self.factor_fixed::<12>(a),
            n => self.factor_any(a, n),
        }
    }

    #[inline(always)]
    fn factor_fixed<const N: usize>(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        self.factor_any(a, N)
    }

    #[inline(always)]
    fn factor_any(&mut self, a: &DMatrix<f64>, n: usize) -> Result<(), Singular> {
        let lda = a.nrows();
        let a = a.as_slice();
        let (l, inv) = (&mut self.l[..n * n], &mut self.inverse_diagonal[..n]);
        for j in 0..n {
            let mut d = a[j * lda + j];
            for k in 0..j {
                d -= l[k * n + j] * l[k * n + j];
            }
            if !(d > 0.0) || !d.is_finite() {
                return Err(Singular::NotPositiveDefinite(j));
            }
            let d = d.sqrt();
            let inverse = 1.0 / d;
            l[j * n + j] = d;
            inv[j] = inverse;
            for i in j + 1..n {
                let mut s = a[j * lda + i];
                for k in 0..j {
                    s -= l[k * n + i] * l[k * n + j];
                }
                l[j * n + i] = s * inverse;
            }
        }
        Ok(())
    }

    /// Solves `a x = b` in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        match self.n {
            1 => self.solve_any(b, 1),
            2 => self.solve_any(b, 2),
            3 => self.solve_any(b, 3),
            // The SCKF's constraint passes (2nd: 8 and 12 on the presets),
            // natively (as in `mul_into`).
            #[cfg(not(target_arch = "wasm32"))]
            8 => self.solve_any(b, 8),
            #[cfg(not(target_arch = "wasm32"))]
            12 => self.solve_any(b, 12),
            n => self.solve_any(b, n),
        }
    }

    #[inline(always)]
    fn solve_any(&self, b: &mut [f64], n: usize) {
        let (l, inv, b) = (&self.l[..n * n], &self.inverse_diagonal[..n], &mut b[..n]);
        // Column-major: L_ik at k * n + i.
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= l[k * n + i] * b[k];
            }
            b[i] = s * inv[i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= l[i * n + k] * b[k];
            }
            b[i] = s * inv[i];
        }
    }

    /// Replaces each row `b_i` of `b` (`r x n`) by `a^-1 b_i^T` (as a row:
    /// `b a^-1`, `a` symmetric), all rows at once. Each row gets exactly
    /// the arithmetic of [`Cholesky::solve_in_place`] (the same products
    /// and subtractions in the same order), so the bits are the same; the
    /// rows run side by side in the inner loops (contiguous in `b`'s
    /// columns) instead of one after the other.
    pub fn solve_rows_in_place(&self, b: &mut DMatrix<f64>) {
        let n = self.n;
        debug_assert_eq!(b.ncols(), n);
        match b.nrows() {
            #[cfg(not(target_arch = "wasm32"))]
            16 => self.solve_rows_any(b, 16),
            #[cfg(not(target_arch = "wasm32"))]
            10 => self.solve_rows_any(b, 10),
            r => self.solve_rows_any(b, r),
        }
    }

    /// `b <- b L^-T` for each row of `b` (`r x n`): the forward half of
    /// [`Cholesky::solve_rows_in_place`], `L y = b_i^T` per row. With
    /// `Y = B L^-T`, `B a^-1 B^T = Y Y^T`.
    pub fn forward_rows_in_place(&self, b: &mut DMatrix<f64>) {
        debug_assert_eq!(b.ncols(), self.n);
        match b.nrows() {
            #[cfg(not(target_arch = "wasm32"))]
            16 => self.forward_rows_any(b.as_mut_slice(), 16),
            #[cfg(not(target_arch = "wasm32"))]
            10 => self.forward_rows_any(b.as_mut_slice(), 10),
            r => self.forward_rows_any(b.as_mut_slice(), r),
        }
    }

    /// `b <- L^-1 b` (`n` values): the forward half of
    /// [`Cholesky::solve_in_place`].
    pub fn forward_in_place(&self, b: &mut [f64]) {
        self.forward_rows_any(b, 1);
    }

    #[inline(always)]
    fn solve_rows_any(&self, b: &mut DMatrix<f64>, r: usize) {
        let n = self.n;
        let b = b.as_mut_slice();
        self.forward_rows_any(b, r);
        let (l, inv) = (&self.l[..n * n], &self.inverse_diagonal[..n]);
        let b = &mut b[..r * n];
        // Backward, L^T x = y: x_i = (y_i - sum_{k > i} L_ki x_k) / L_ii,
        // the subtractions in increasing k.
        for i in (0..n).rev() {
            let (head, done) = b.split_at_mut((i + 1) * r);
            let col = &mut head[i * r..];
            for k in i + 1..n {
                let f = l[i * n + k];
                let y = &done[(k - i - 1) * r..(k - i) * r];
                for (x, y) in col.iter_mut().zip(y) {
                    *x -= f * y;
                }
            }
            for x in col.iter_mut() {
                *x *= inv[i];
            }
        }
    }

    /// Forward, `L y = b` for each of the `r` rows of `b` (column-major,
    /// `r x n`): `y_i = (b_i - sum_{k < i} L_ik y_k) / L_ii`, the
    /// subtractions in increasing k.
    #[inline(always)]
    fn forward_rows_any(&self, b: &mut [f64], r: usize) {
        let n = self.n;
        let (l, inv) = (&self.l[..n * n], &self.inverse_diagonal[..n]);
        let b = &mut b[..r * n];
        for i in 0..n {
            let (done, rest) = b.split_at_mut(i * r);
            let col = &mut rest[..r];
            for k in 0..i {
                let f = l[k * n + i];
                for (x, y) in col.iter_mut().zip(&done[k * r..(k + 1) * r]) {
                    *x -= f * y;
                }
            }
            for x in col.iter_mut() {
                *x *= inv[i];
            }
        }
    }

    /// log det(a) = 2 sum log L_ii.
    pub fn log_det(&self) -> f64 {
        let n = self.n;
        (0..n).map(|i| 2.0 * libm::log(self.l[i * n + i])).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::sample;
    use nalgebra::DVector;

    /// The rows solved together carry the bits of one solve each.
    #[test]
    fn rows_solved_together_equal_one_solve_each_bit_for_bit() {
        for (n, r) in [(1, 3), (3, 16), (4, 10), (5, 7), (12, 16)] {
            let b0 = sample(n, 7);
            let a = &b0 * b0.transpose() + DMatrix::identity(n, n);
            let mut ch = Cholesky::new(n);
            ch.factor(&a).unwrap();
            let rhs = DMatrix::from_fn(r, n, |i, j| libm::sin((i * n + j) as f64) + 0.25);
            let mut together = rhs.clone();
            ch.solve_rows_in_place(&mut together);
            for i in 0..r {
                let mut row: Vec<f64> = (0..n).map(|j| rhs[(i, j)]).collect();
                ch.solve_in_place(&mut row);
                for j in 0..n {
                    assert_eq!(together[(i, j)].to_bits(), row[j].to_bits(), "n={n} r={r}");
                }
            }
        }
    }

    /// The forward halves: `Y = B L^-T` gives `Y Y^T = B a^-1 B^T` and
    /// `Y (L^-1 c) = B a^-1 c` (the SCKF's passes), against nalgebra's LU.
    #[test]
    fn forward_halves_give_the_symmetric_products() {
        for (n, r) in [(1, 3), (3, 16), (4, 10), (12, 16)] {
            let b0 = sample(n, 5);
            let a = &b0 * b0.transpose() + DMatrix::identity(n, n);
            let mut ch = Cholesky::new(n);
            ch.factor(&a).unwrap();
            let bm = DMatrix::from_fn(r, n, |i, j| libm::cos((3 * i + j) as f64) - 0.1);
            let c: Vec<f64> = (0..n).map(|i| 0.5 - i as f64).collect();
            let a_inv = a.clone().lu().try_inverse().unwrap();
            let want_yy = &bm * &a_inv * bm.transpose();
            let want_kc = &bm * &a_inv * DVector::from_column_slice(&c);
            let mut y = bm.clone();
            ch.forward_rows_in_place(&mut y);
            let mut lc = c.clone();
            ch.forward_in_place(&mut lc);
            let yy = &y * y.transpose();
            let kc = &y * DVector::from_column_slice(&lc);
            assert!(
                (yy - &want_yy).amax() < 1e-12 * (1.0 + want_yy.amax()),
                "n={n}"
            );
            assert!(
                (kc - &want_kc).amax() < 1e-12 * (1.0 + want_kc.amax()),
                "n={n}"
            );
        }
    }

    #[test]
    fn cholesky_solves_and_rejects_indefinite() {
        // 1-3 take the fixed-size paths.
        for n in 1..6 {
            let b0 = sample(n, 3);
            let a = &b0 * b0.transpose() + DMatrix::identity(n, n);
            let rhs = DVector::from_fn(n, |i, _| 1.0 + i as f64);
            let expected = a.clone().lu().solve(&rhs).unwrap();
            let mut ch = Cholesky::new(n);
            ch.factor(&a).unwrap();
            let mut x = rhs.as_slice().to_vec();
            ch.solve_in_place(&mut x);
            for i in 0..n {
                assert!((x[i] - expected[i]).abs() < 1e-12, "n={n} i={i}");
            }
            assert!((ch.log_det() - a.determinant().ln()).abs() < 1e-10);
        }
        let n = 4;
        let mut ch = Cholesky::new(n);
        let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(ch.factor(&bad.clone().resize(4, 4, 0.0)).is_err());
        let mut c2 = Cholesky::new(2);
        assert_eq!(c2.factor(&bad), Err(Singular::NotPositiveDefinite(1)));
    }
}
