//! The Kalman gain of the discrete filters that solve it one row at a
//! time: `K = C S^-1` for a cross covariance `C` (errorEKF's `P- H^T`, the
//! UKF's `Pxy`) and the factored innovation covariance `S` (`H P- H^T + R`,
//! `Pyy`). `filter/extended.rs` solves the same rows side by side
//! (`Cholesky::solve_rows_in_place`, the same bits per row).

use crate::linalg::Cholesky;
use nalgebra::DMatrix;

/// `k = cross s^-1`, row by row: `s k_i^T = cross_i^T` (`s` symmetric,
/// factored in `chol`), each row copied into `row` (`m` long, the
/// workspace) and solved there. `cross` and `k` are `r x m`.
pub fn gain_by_rows(chol: &Cholesky, cross: &DMatrix<f64>, row: &mut [f64], k: &mut DMatrix<f64>) {
    let m = row.len();
    for i in 0..cross.nrows() {
        for j in 0..m {
            row[j] = cross[(i, j)];
        }
        chol.solve_in_place(row);
        for j in 0..m {
            k[(i, j)] = row[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `k s` gives back `cross` for a symmetric positive-definite `s`.
    #[test]
    fn the_gain_times_s_is_the_cross_covariance() {
        let s = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        let cross = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, -1.0, 0.5, 0.0, 3.0]);
        let mut chol = Cholesky::new(2);
        chol.factor(&s).unwrap();
        let (mut row, mut k) = (vec![0.0; 2], DMatrix::zeros(3, 2));
        gain_by_rows(&chol, &cross, &mut row, &mut k);
        assert!((&k * &s - &cross).abs().max() < 1e-14, "{k}");
    }
}
