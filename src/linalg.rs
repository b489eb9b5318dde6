//! Small dense factorizations that work in place on preallocated matrices.
//!
//! The systems here are tiny (a handful of unknowns) and solved many times
//! per step, so the per-step loops factor into workspaces that were allocated
//! once instead of letting nalgebra allocate a new factorization each time.

use nalgebra::DMatrix;

/// Why a factorization failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Singular {
    /// A pivot vanished: the matrix is (numerically) singular.
    Pivot(usize),
    /// A diagonal entry was not positive: the matrix is not positive definite.
    NotPositiveDefinite(usize),
}

/// An LU factorization with partial pivoting, kept in a reusable workspace.
#[derive(Debug, Clone)]
pub struct Lu {
    lu: DMatrix<f64>,
    perm: Vec<usize>,
}

impl Lu {
    /// A workspace for `n x n` systems.
    pub fn new(n: usize) -> Self {
        Self { lu: DMatrix::zeros(n, n), perm: (0..n).collect() }
    }

    pub fn dim(&self) -> usize {
        self.perm.len()
    }

    /// Factors `a` (copied; `a` is untouched). Pivots below
    /// `1e-13 * max|a|` count as singular.
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        let n = self.dim();
        debug_assert_eq!(a.shape(), (n, n));
        self.lu.copy_from(a);
        let scale = a.amax().max(f64::MIN_POSITIVE);
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            let mut piv = k;
            let mut best = self.lu[(k, k)].abs();
            for r in k + 1..n {
                let v = self.lu[(r, k)].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            if !(best > 1e-13 * scale) {
                return Err(Singular::Pivot(k));
            }
            if piv != k {
                self.lu.swap_rows(k, piv);
                self.perm.swap(k, piv);
            }
            let d = self.lu[(k, k)];
            for r in k + 1..n {
                let f = self.lu[(r, k)] / d;
                self.lu[(r, k)] = f;
                if f != 0.0 {
                    for c in k + 1..n {
                        self.lu[(r, c)] -= f * self.lu[(k, c)];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `a x = b` in place (`b` becomes `x`) using `scratch` (length n).
    pub fn solve_in_place(&self, b: &mut [f64], scratch: &mut [f64]) {
        let n = self.dim();
        for i in 0..n {
            scratch[i] = b[self.perm[i]];
        }
        for i in 0..n {
            let mut s = scratch[i];
            for j in 0..i {
                s -= self.lu[(i, j)] * scratch[j];
            }
            scratch[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = scratch[i];
            for j in i + 1..n {
                s -= self.lu[(i, j)] * scratch[j];
            }
            scratch[i] = s / self.lu[(i, i)];
        }
        b[..n].copy_from_slice(&scratch[..n]);
    }
}

/// A Cholesky factorization `a = L L^T` of a symmetric positive-definite
/// matrix, kept in a reusable workspace.
#[derive(Debug, Clone)]
pub struct Cholesky {
    l: DMatrix<f64>,
}

impl Cholesky {
    pub fn new(n: usize) -> Self {
        Self { l: DMatrix::zeros(n, n) }
    }

    pub fn dim(&self) -> usize {
        self.l.nrows()
    }

    /// Factors the symmetric matrix `a` (only its lower triangle is read).
    pub fn factor(&mut self, a: &DMatrix<f64>) -> Result<(), Singular> {
        let n = self.dim();
        self.l.fill(0.0);
        for j in 0..n {
            let mut d = a[(j, j)];
            for k in 0..j {
                d -= self.l[(j, k)] * self.l[(j, k)];
            }
            if !(d > 0.0) || !d.is_finite() {
                return Err(Singular::NotPositiveDefinite(j));
            }
            let d = d.sqrt();
            self.l[(j, j)] = d;
            for i in j + 1..n {
                let mut s = a[(i, j)];
                for k in 0..j {
                    s -= self.l[(i, k)] * self.l[(j, k)];
                }
                self.l[(i, j)] = s / d;
            }
        }
        Ok(())
    }

    /// Solves `a x = b` in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.dim();
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= self.l[(i, k)] * b[k];
            }
            b[i] = s / self.l[(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= self.l[(k, i)] * b[k];
            }
            b[i] = s / self.l[(i, i)];
        }
    }

    /// log det(a) = 2 sum log L_ii.
    pub fn log_det(&self) -> f64 {
        (0..self.dim()).map(|i| 2.0 * libm::log(self.l[(i, i)])).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn sample(n: usize, seed: u64) -> DMatrix<f64> {
        // A deterministic, well-conditioned, non-symmetric matrix.
        DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 7 + j * 13) as u64 + seed) as f64;
            libm::sin(x) + if i == j { 3.0 } else { 0.0 }
        })
    }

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

    #[test]
    fn cholesky_solves_and_rejects_indefinite() {
        let n = 4;
        let b0 = sample(n, 3);
        let a = &b0 * b0.transpose() + DMatrix::identity(n, n);
        let rhs = DVector::from_fn(n, |i, _| 1.0 + i as f64);
        let expected = a.clone().lu().solve(&rhs).unwrap();
        let mut ch = Cholesky::new(n);
        ch.factor(&a).unwrap();
        let mut x = rhs.as_slice().to_vec();
        ch.solve_in_place(&mut x);
        for i in 0..n {
            assert!((x[i] - expected[i]).abs() < 1e-12);
        }
        assert!((ch.log_det() - a.determinant().ln()).abs() < 1e-10);
        let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(ch.factor(&bad.clone().resize(4, 4, 0.0)).is_err(), true);
        let mut c2 = Cholesky::new(2);
        assert_eq!(c2.factor(&bad), Err(Singular::NotPositiveDefinite(1)));
    }
}
