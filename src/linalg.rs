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

    /// log det(a) = 2 sum log L_ii.
    pub fn log_det(&self) -> f64 {
        let n = self.n;
        (0..n).map(|i| 2.0 * libm::log(self.l[i * n + i])).sum()
    }
}

/// A sparse matrix by rows (compressed sparse rows). A linkage's mass
/// matrix in natural coordinates has 2-4 non-zeros per row of a point's
/// coordinate and none in the DOF angles' rows (src/model/linkage/mod.rs),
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

/// `out = alpha * a * b`. A plain triple loop: at these sizes it beats a
/// blocked kernel, and it never fuses multiply-adds, so native and
/// WebAssembly builds round identically.
pub fn mul_into(out: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    // The filters' state lengths (3g: 3 and 6 for the presets) known at
    // compile time, as in `Lu::solve_in_place`.
    // The square products of the covariance update (3g x 3g by 3g x 3g)
    // with all three sizes known.
    match (a.nrows(), a.ncols(), b.ncols()) {
        (3, 3, 3) => mul_columns(3, 3, 3, out, alpha, a, b),
        (6, 6, 6) => mul_columns(6, 6, 6, out, alpha, a, b),
        (3, k, m) => mul_columns(3, k, m, out, alpha, a, b),
        (6, k, m) => mul_columns(6, k, m, out, alpha, a, b),
        (n, k, m) => mul_columns(n, k, m, out, alpha, a, b),
    }
}

#[inline(always)]
fn mul_columns(
    n: usize,
    k: usize,
    m: usize,
    out: &mut DMatrix<f64>,
    alpha: f64,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) {
    debug_assert_eq!(
        (a.nrows(), b.nrows(), out.nrows(), out.ncols()),
        (n, k, n, m)
    );
    let (a, b, o) = (
        &a.as_slice()[..n * k],
        &b.as_slice()[..k * m],
        &mut out.as_mut_slice()[..n * m],
    );
    for (col, bj) in o.chunks_exact_mut(n).zip(b.chunks_exact(k)) {
        col.fill(0.0);
        for (ap, &bp) in a.chunks_exact(n).zip(bj) {
            let f = alpha * bp;
            if f != 0.0 {
                for (c, x) in col.iter_mut().zip(ap) {
                    *c += f * x;
                }
            }
        }
    }
}

/// `out = a^T * b`.
pub fn mul_tr_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (k, n, m) = (a.nrows(), a.ncols(), b.ncols());
    debug_assert_eq!((b.nrows(), out.nrows(), out.ncols()), (k, n, m));
    for j in 0..m {
        let bj = &b.as_slice()[j * k..(j + 1) * k];
        for i in 0..n {
            let ai = &a.as_slice()[i * k..(i + 1) * k];
            out[(i, j)] = ai.iter().zip(bj).map(|(x, y)| x * y).sum();
        }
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
    fn products_match_nalgebra() {
        // 3 and 6 rows take the fixed-size paths.
        for n in [3, 5, 6] {
            let (a, b) = (
                sample(n, 1).resize(n, 3, 0.5),
                sample(3, 2).resize(3, 4, -1.0),
            );
            let mut out = DMatrix::from_element(n, 4, f64::NAN);
            mul_into(&mut out, -2.0, &a, &b);
            assert!((out - (&a * &b) * -2.0).amax() < 1e-12, "n = {n}");
            // Square: the sizes of the covariance update.
            let (a, b) = (sample(n, 5), sample(n, 6));
            let mut out = DMatrix::from_element(n, n, f64::NAN);
            mul_into(&mut out, 1.0, &a, &b);
            assert!((out - &a * &b).amax() < 1e-12, "n = {n}");
        }
        let a = sample(5, 1).resize(5, 3, 0.5);
        let c = sample(5, 4).resize(5, 4, 2.0);
        let mut out = DMatrix::zeros(3, 4);
        mul_tr_into(&mut out, &a, &c);
        assert!((out - a.transpose() * &c).amax() < 1e-12);
    }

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
