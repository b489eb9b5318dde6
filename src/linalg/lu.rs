//! LU with partial pivoting on a reusable workspace.

use super::Singular;
use nalgebra::DMatrix;

/// An LU factorization with partial pivoting, kept in a reusable workspace
/// (column-major, like nalgebra, but indexed directly: these run millions
/// of times on 4x4 to 8x8 systems).
#[derive(Debug, Clone)]
pub struct Lu {
    n: usize,
    /// Row-major L\U factors.
    lu: Vec<f64>,
    /// `1 / U_ii`: the solves multiply (a division costs some 15 cycles,
    /// and a 4 x 4 solve has four in its chain of dependencies).
    inverse_pivots: Vec<f64>,
    perm: Vec<usize>,
}

impl Lu {
    /// A workspace for `n x n` systems.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            inverse_pivots: vec![0.0; n],
            perm: (0..n).collect(),
        }
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    /// Factors `a` (copied; `a` is untouched). Pivots below
    /// `1e-13 * max|a|` count as singular.
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        debug_assert_eq!(a.shape(), (self.n, self.n));
        self.factor_leading(a)
    }

    /// Factors the leading `n x n` block of `a` (n rows, at least n columns).
    pub fn factor_leading(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        debug_assert!(a.nrows() == self.n && a.ncols() >= self.n);
        // As in `solve_in_place`: the presets' sizes known at compile time.
        match self.n {
            1 => self.factor_fixed::<1>(a),
            2 => self.factor_fixed::<2>(a),
            3 => self.factor_fixed::<3>(a),
            4 => self.factor_fixed::<4>(a),
            6 => self.factor_fixed::<6>(a),
            // The five-bar's trapezoidal covariance step (`Lyapunov`,
            // 4 x 4: 10 unknowns), natively: the wasm build's size budget.
            #[cfg(not(target_arch = "wasm32"))]
            10 => self.factor_fixed::<10>(a),
            n => self.factor_any(a, n),
        }
    }

    #[inline(always)]
    fn factor_fixed<const N: usize>(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        self.factor_any(a, N)
    }

    /// The factorization for `n = self.n`; inlined with `n` a constant by
    /// [`Lu::factor_fixed`].
    #[inline(always)]
    fn factor_any(&mut self, a: &DMatrix<f64>, n: usize) -> Result<(), Singular> {
        let src = &a.as_slice()[..n * n];
        let lu = &mut self.lu[..n * n];
        let mut scale = f64::MIN_POSITIVE;
        for r in 0..n {
            for c in 0..n {
                let v = src[c * n + r];
                lu[r * n + c] = v;
                scale = scale.max(v.abs());
            }
        }
        let perm = &mut self.perm[..n];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            let mut piv = k;
            let mut best = lu[k * n + k].abs();
            for r in k + 1..n {
                let v = lu[r * n + k].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            if !(best > 1e-13 * scale) {
                return Err(Singular::Pivot(k));
            }
            if piv != k {
                for c in 0..n {
                    lu.swap(k * n + c, piv * n + c);
                }
                perm.swap(k, piv);
            }
            let (top, rest) = lu.split_at_mut((k + 1) * n);
            let pivot_row = &top[k * n..];
            let inverse = 1.0 / pivot_row[k];
            self.inverse_pivots[k] = inverse;
            for row in rest.chunks_exact_mut(n) {
                let f = row[k] * inverse;
                row[k] = f;
                if f != 0.0 {
                    for (x, p) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
                        *x -= f * p;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `a x = b` in place (`b` becomes `x`) using `scratch` (length n).
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        // The presets' sizes (4 and 6 dependent coordinates, 1 and 2 DOFs)
        // with the size known to the compiler: the loops unroll and the
        // bounds checks go (a third of the instructions of a 6 x 6 solve).
        match self.n {
            1 => self.solve_sized(b, &mut [0.0; 1], 1),
            2 => self.solve_sized(b, &mut [0.0; 2], 2),
            3 => self.solve_sized(b, &mut [0.0; 3], 3),
            4 => self.solve_sized(b, &mut [0.0; 4], 4),
            6 => self.solve_sized(b, &mut [0.0; 6], 6),
            #[cfg(not(target_arch = "wasm32"))]
            10 => self.solve_sized(b, &mut [0.0; 10], 10),
            n => self.solve_sized(b, scratch, n),
        }
    }

    /// The solve for `n = self.n` with `x` (length at least n) for the
    /// permuted right-hand side; inlined with `n` a constant and `x` on the
    /// stack for the presets' sizes.
    #[inline(always)]
    fn solve_sized(&self, b: &mut [f64], x: &mut [f64], n: usize) {
        let (lu, perm, inv) = (
            &self.lu[..n * n],
            &self.perm[..n],
            &self.inverse_pivots[..n],
        );
        let (b, x) = (&mut b[..n], &mut x[..n]);
        for (xi, &p) in x.iter_mut().zip(perm) {
            *xi = b[p];
        }
        for i in 0..n {
            let mut s = 0.0;
            for k in 0..i {
                s += lu[i * n + k] * x[k];
            }
            x[i] -= s;
        }
        for i in (0..n).rev() {
            let mut s = 0.0;
            for k in i + 1..n {
                s += lu[i * n + k] * x[k];
            }
            x[i] = (x[i] - s) * inv[i];
        }
        b.copy_from_slice(x);
    }

    /// Solves `a^T x = b` in place (`b` becomes `x`) using `scratch`
    /// (length n): `P a = L U`, so `U^T L^T (P x) = b`.
    pub fn solve_transpose_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        // The sizes of `solve_in_place`, known at compile time.
        match self.n {
            4 => self.solve_transpose_any(b, scratch, 4),
            6 => self.solve_transpose_any(b, scratch, 6),
            n => self.solve_transpose_any(b, scratch, n),
        }
    }

    #[inline(always)]
    fn solve_transpose_any(&self, b: &mut [f64], scratch: &mut [f64], n: usize) {
        let (b, w) = (&mut b[..n], &mut scratch[..n]);
        let (lu, inv, perm) = (
            &self.lu[..n * n],
            &self.inverse_pivots[..n],
            &self.perm[..n],
        );
        // U^T y = b (forward), then L^T w = y (backward, unit diagonal).
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= lu[k * n + i] * w[k];
            }
            w[i] = s * inv[i];
        }
        for i in (0..n).rev() {
            let mut s = w[i];
            for k in i + 1..n {
                s -= lu[k * n + i] * w[k];
            }
            w[i] = s;
        }
        for (i, &p) in perm.iter().enumerate() {
            b[p] = w[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::sample;
    use nalgebra::DVector;

    #[test]
    fn lu_solves_like_nalgebra() {
        for n in 1..9 {
            let a = sample(n, n as u64);
            let b = DVector::from_fn(n, |i, _| i as f64 - 1.5);
            let expected = a.clone().lu().solve(&b).unwrap();
            let mut lu = Lu::new(n);
            lu.factor(&a).unwrap();
            let mut x = b.as_slice().to_vec();
            let mut scratch = vec![0.0; n];
            lu.solve_in_place(&mut x, &mut scratch);
            for i in 0..n {
                assert!((x[i] - expected[i]).abs() < 1e-12, "n={n} i={i}");
            }
        }
    }

    #[test]
    fn lu_transpose_solve_matches_nalgebra() {
        for n in 1..9 {
            let a = sample(n, 5 + n as u64);
            let b = DVector::from_fn(n, |i, _| 0.5 * i as f64 - 1.0);
            let expected = a.transpose().lu().solve(&b).unwrap();
            let mut lu = Lu::new(n);
            lu.factor(&a).unwrap();
            let mut x = b.as_slice().to_vec();
            lu.solve_transpose_in_place(&mut x, &mut vec![0.0; n]);
            for i in 0..n {
                assert!((x[i] - expected[i]).abs() < 1e-12, "n={n} i={i}");
            }
        }
        // A permuted system: the transpose solve must undo the pivoting.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 0.0, 3.0, 4.0, 1.0, 0.0]);
        let mut lu = Lu::new(3);
        lu.factor(&a).unwrap();
        let mut x = [1.0, -2.0, 0.5];
        lu.solve_transpose_in_place(&mut x, &mut [0.0; 3]);
        let back = a.transpose() * DVector::from_column_slice(&x);
        assert!((back - DVector::from_column_slice(&[1.0, -2.0, 0.5])).amax() < 1e-13);
    }

    #[test]
    fn lu_needs_pivoting_and_detects_singular() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        let mut lu = Lu::new(2);
        lu.factor(&a).unwrap();
        let mut x = [2.0, 3.0];
        lu.solve_in_place(&mut x, &mut [0.0; 2]);
        assert_eq!(x, [3.0, 2.0]);
        let s = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(lu.factor(&s), Err(Singular::Pivot(1)));
    }
}
