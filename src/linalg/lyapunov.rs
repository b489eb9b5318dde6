//! The Lyapunov equation `A D + D A^T = C` for a symmetric `D` (and a
//! symmetric `C`), solved on the half-vectorization `vech(D)`: the
//! `n (n + 1) / 2` entries of `D`'s lower triangle, one equation per entry
//! of `C`'s lower triangle, by LU with partial pivoting. The Kronecker
//! form `(I (x) A + A (x) I) vec(D) = vec(C)` has `n^2` unknowns; for a
//! symmetric `C` its solution is symmetric (the operator commutes with the
//! transpose), so both give the same `D`, to round-off, and the half form
//! factors a matrix of 10 rows instead of 16 at `n = 4` (a quarter of the
//! work) and of 3 instead of 4 at `n = 2`.
//!
//! Row `(i, j)`, `i >= j`, of the system: `sum_k A_ik D_kj + sum_k A_jk
//! D_ik = C_ij`, with `D_kj` and `D_ik` read from the lower triangle.

use super::{Lu, Singular};
use nalgebra::DMatrix;

/// A workspace for `n x n` Lyapunov equations with a symmetric solution.
#[derive(Debug, Clone)]
pub struct Lyapunov {
    n: usize,
    /// `index[c n + r]`: the position in `vech` of `D(r, c)` (and of
    /// `D(c, r)`).
    index: Vec<usize>,
    /// The half-vectorized operator (`N x N`, `N = n (n + 1) / 2`).
    system: DMatrix<f64>,
    lu: Lu,
    rhs: Vec<f64>,
    scratch: Vec<f64>,
}

impl Lyapunov {
    /// A workspace for `n x n` equations.
    pub fn new(n: usize) -> Self {
        let half = n * (n + 1) / 2;
        let mut index = vec![0; n * n];
        let mut next = 0;
        for c in 0..n {
            for r in c..n {
                index[c * n + r] = next;
                index[r * n + c] = next;
                next += 1;
            }
        }
        Self {
            n,
            index,
            system: DMatrix::zeros(half, half),
            lu: Lu::new(half),
            rhs: vec![0.0; half],
            scratch: vec![0.0; half],
        }
    }

    /// Solves `A D + D A^T = C` for `a` (`n x n`) and the symmetric part of
    /// `c` (column-major, `n^2`; `(C + C^T) / 2` is what is solved, `C` is
    /// meant symmetric up to round-off), writing the symmetric `D` into
    /// `d` (column-major, `n^2`). `Err` if the operator is singular (`A`
    /// has two eigenvalues adding to zero, to `Lu`'s tolerance).
    pub fn solve(&mut self, a: &DMatrix<f64>, c: &[f64], d: &mut [f64]) -> Result<(), Singular> {
        self.factor(a)?;
        self.solve_factored(c, d);
        Ok(())
    }

    /// Factors the operator of `a` (`n x n`) for [`Lyapunov::solve_factored`].
    /// `Err` as [`Lyapunov::solve`].
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        // The continuous filters' 2g (2 and 4 on the presets) known at
        // compile time, natively (as `Lu`'s sizes): the loops unroll.
        match self.n {
            #[cfg(not(target_arch = "wasm32"))]
            2 => self.factor_sized(a, 2),
            #[cfg(not(target_arch = "wasm32"))]
            4 => self.factor_sized(a, 4),
            n => self.factor_sized(a, n),
        }
    }

    #[inline(always)]
    fn factor_sized(&mut self, a: &DMatrix<f64>, n: usize) -> Result<(), Singular> {
        debug_assert_eq!(a.shape(), (n, n));
        let (index, a) = (&self.index[..n * n], &a.as_slice()[..n * n]);
        let half = n * (n + 1) / 2;
        let system = &mut self.system.as_mut_slice()[..half * half];
        system.fill(0.0);
        for j in 0..n {
            for i in j..n {
                let row = index[j * n + i];
                for k in 0..n {
                    // A_ik D_kj and A_jk D_ik (column-major system).
                    system[index[j * n + k] * half + row] += a[k * n + i];
                    system[index[k * n + i] * half + row] += a[k * n + j];
                }
            }
        }
        self.lu.factor(&self.system)
    }

    /// Solves `A D + D A^T = C` for the `A` last factored (`c`, `d` as in
    /// [`Lyapunov::solve`]).
    pub fn solve_factored(&mut self, c: &[f64], d: &mut [f64]) {
        let n = self.n;
        debug_assert_eq!((c.len(), d.len()), (n * n, n * n));
        let index = &self.index[..n * n];
        for j in 0..n {
            for i in j..n {
                self.rhs[index[j * n + i]] = 0.5 * (c[j * n + i] + c[i * n + j]);
            }
        }
        self.lu.solve_in_place(&mut self.rhs, &mut self.scratch);
        for (k, v) in d.iter_mut().enumerate() {
            *v = self.rhs[index[k]];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::sample;

    /// Against the Kronecker form solved by nalgebra, for the sizes of the
    /// presets' continuous filters (2, 4) and others.
    #[test]
    fn lyapunov_matches_the_kronecker_form() {
        for n in 1..7 {
            let a = sample(n, 3 + n as u64);
            let c0 = sample(n, 11 + n as u64);
            let c = &c0 + c0.transpose();
            let i = DMatrix::<f64>::identity(n, n);
            let k = i.kronecker(&a) + a.kronecker(&i);
            let expected = k
                .lu()
                .solve(&nalgebra::DVector::from_column_slice(c.as_slice()))
                .unwrap();
            let mut d = vec![f64::NAN; n * n];
            let mut lyapunov = Lyapunov::new(n);
            lyapunov.solve(&a, c.as_slice(), &mut d).unwrap();
            for (got, want) in d.iter().zip(expected.iter()) {
                assert!((got - want).abs() < 1e-12 * (1.0 + want.abs()), "n = {n}");
            }
            let dm = DMatrix::from_column_slice(n, n, &d);
            assert!(
                (&a * &dm + &dm * a.transpose() - &c).amax() < 1e-12,
                "n = {n}"
            );
            // A second right side on the same factorization (the
            // continuous filter's chord iterations).
            let c2 = c.map(|v| 1.0 - 2.0 * v);
            lyapunov.solve_factored(c2.as_slice(), &mut d);
            let dm = DMatrix::from_column_slice(n, n, &d);
            assert!(
                (&a * &dm + &dm * a.transpose() - &c2).amax() < 1e-12 * (1.0 + c2.amax()),
                "n = {n}, second right side"
            );
        }
        // A singular operator: A with eigenvalues 1 and -1.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let mut d = [0.0; 4];
        assert!(Lyapunov::new(2)
            .solve(&a, &[1.0, 0.0, 0.0, 1.0], &mut d)
            .is_err());
    }
}
