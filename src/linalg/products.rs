//! The dense products `out = alpha a b` and `out = a^T b`.

use nalgebra::DMatrix;

/// `out = alpha * a * b`. A plain triple loop: at these sizes it beats a
/// blocked kernel, and it never fuses multiply-adds, so native and
/// WebAssembly builds round identically.
pub fn mul_into(out: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    // The filters' state lengths (3g: 3 and 6 for the presets) known at
    // compile time, as in `Lu::solve_in_place`.
    // The square products of the covariance update (3g x 3g by 3g x 3g)
    // with all three sizes known. Natively also the SCKF's lengths on all
    // natural coordinates (2n: 10 and 16; its 2nd constraints: 8 and 12)
    // as rows: the same loops (the same bits), left out of the wasm build,
    // whose size budget they would cost (docs/PERFORMANCE.md, "Size").
    match (a.nrows(), a.ncols(), b.ncols()) {
        (3, 3, 3) => mul_columns(3, 3, 3, out, alpha, a, b),
        (6, 6, 6) => mul_columns(6, 6, 6, out, alpha, a, b),
        (3, k, m) => mul_columns(3, k, m, out, alpha, a, b),
        (6, k, m) => mul_columns(6, k, m, out, alpha, a, b),
        #[cfg(not(target_arch = "wasm32"))]
        (8, k, m) => mul_columns(8, k, m, out, alpha, a, b),
        #[cfg(not(target_arch = "wasm32"))]
        (10, k, m) => mul_columns(10, k, m, out, alpha, a, b),
        #[cfg(not(target_arch = "wasm32"))]
        (12, k, m) => mul_columns(12, k, m, out, alpha, a, b),
        #[cfg(not(target_arch = "wasm32"))]
        (16, k, m) => mul_columns(16, k, m, out, alpha, a, b),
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

/// `out = a * b` for a sparse `a` (at most 16 x 16; larger ones take
/// [`mul_into`]): the products of `a`'s nonzero entries only, each entry of
/// `out` summed over the same `p` in the same increasing order as
/// [`mul_into`]'s (a zero of `a` adds a zero there, which changes no sum
/// that starts at +0), so the bits are [`mul_into`]'s with `alpha = 1`.
/// The constraint Jacobian `C` of the SCKF's passes is two-thirds zeros.
pub fn mul_sparse_into(out: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    const MAX: usize = 16;
    let (n, k, m) = (a.nrows(), a.ncols(), b.ncols());
    debug_assert_eq!((b.nrows(), out.nrows(), out.ncols()), (k, n, m));
    if n > MAX || k > MAX {
        return mul_into(out, 1.0, a, b);
    }
    // Per column p of a, its nonzero rows.
    let mut rows = [[0u8; MAX]; MAX];
    let mut counts = [0usize; MAX];
    let a = &a.as_slice()[..n * k];
    for (p, column) in a.chunks_exact(n).enumerate() {
        for (i, v) in column.iter().enumerate() {
            if *v != 0.0 {
                rows[p][counts[p]] = i as u8;
                counts[p] += 1;
            }
        }
    }
    let (b, o) = (&b.as_slice()[..k * m], &mut out.as_mut_slice()[..n * m]);
    for (col, bj) in o.chunks_exact_mut(n).zip(b.chunks_exact(k)) {
        col.fill(0.0);
        for (p, &f) in bj.iter().enumerate() {
            if f != 0.0 {
                let ap = &a[p * n..(p + 1) * n];
                for &i in &rows[p][..counts[p]] {
                    col[i as usize] += f * ap[i as usize];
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
    use crate::linalg::sample;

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
        // The sparse product: mul_into's bits, zeros of a and b skipped.
        for (n, k, m) in [(12, 16, 12), (6, 8, 6), (3, 5, 2), (17, 4, 3)] {
            let a = DMatrix::from_fn(n, k, |i, j| {
                if (i * 5 + j * 3) % 3 == 0 {
                    libm::sin((i * k + j) as f64)
                } else {
                    0.0
                }
            });
            let b = DMatrix::from_fn(k, m, |i, j| {
                if (i + j) % 4 == 1 {
                    0.0
                } else {
                    libm::cos((i * m + j) as f64) - 0.3
                }
            });
            let (mut dense, mut sparse) = (DMatrix::zeros(n, m), DMatrix::from_element(n, m, 9.0));
            mul_into(&mut dense, 1.0, &a, &b);
            mul_sparse_into(&mut sparse, &a, &b);
            for (x, y) in dense.iter().zip(sparse.iter()) {
                assert_eq!(x.to_bits(), y.to_bits(), "{n} x {k} x {m}");
            }
        }
        let a = sample(5, 1).resize(5, 3, 0.5);
        let c = sample(5, 4).resize(5, 4, 2.0);
        let mut out = DMatrix::zeros(3, 4);
        mul_tr_into(&mut out, &a, &c);
        assert!((out - a.transpose() * &c).amax() < 1e-12);
    }
}
