//! The scaled UKF's sums over its sigma points (`unscented.rs`): the
//! deviations from the central point and their weighted outer products.

use nalgebra::DMatrix;

/// Columns `i > 0` of `points` minus column 0 into `dev` (column `i - 1`),
/// and `mean = w sum dev_i`.
pub(super) fn deviations(points: &DMatrix<f64>, dev: &mut DMatrix<f64>, w: f64, mean: &mut [f64]) {
    for r in 0..points.nrows() {
        let mut sum = 0.0;
        for i in 1..points.ncols() {
            let v = points[(r, i)] - points[(r, 0)];
            dev[(r, i - 1)] = v;
            sum += v;
        }
        mean[r] = w * sum;
    }
}

/// `out = w sum_i a_i b_i^T + c u v^T` over the columns of `a` and `b`;
/// exactly symmetric when `a` is `b` and `u` is `v` (the lower triangle is
/// mirrored).
pub(super) fn outer_sum(
    out: &mut DMatrix<f64>,
    w: f64,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: f64,
    u: &[f64],
    v: &[f64],
) {
    let same = std::ptr::eq(a, b) && std::ptr::eq(u, v);
    for r in 0..out.nrows() {
        let cols = if same { r + 1 } else { out.ncols() };
        for col in 0..cols {
            let mut sum = 0.0;
            for i in 0..a.ncols() {
                sum += a[(r, i)] * b[(col, i)];
            }
            let value = w * sum + c * u[r] * v[col];
            out[(r, col)] = value;
            if same {
                out[(col, r)] = value;
            }
        }
    }
}
