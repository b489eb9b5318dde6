//! The statistics of one correction's innovation `nu` under the filter's
//! own innovation covariance `S` (docs/ALGORITHMS.md, "Consistency: NEES
//! and NIS"): the NIS sample `nu^T S^-1 nu` and `ln det S`, on the
//! readings present, from the factor of `S` the gain was solved with (no
//! second factorization, no inverse).

use crate::linalg::Cholesky;
use crate::observers::InnovationStatistics;
use nalgebra::DMatrix;

/// The statistics of `innovation` (`m`) under `s`, factored in `chol`,
/// where an absent reading's row and column of `s` are zero off the
/// diagonal (the filters decouple it so): its entry of `nu` is left out
/// and its diagonal divided out of `det S`. `work` is `m` long. `None`
/// when no reading is present.
pub fn innovation_statistics(
    chol: &Cholesky,
    s: &DMatrix<f64>,
    innovation: &[f64],
    present: impl Fn(usize) -> bool,
    work: &mut [f64],
) -> Option<InnovationStatistics> {
    let m = innovation.len();
    let mut log_det = chol.log_det();
    let mut dimension = 0;
    for i in 0..m {
        if present(i) {
            work[i] = innovation[i];
            dimension += 1;
        } else {
            work[i] = 0.0;
            log_det -= libm::log(s[(i, i)]);
        }
    }
    if dimension == 0 {
        return None;
    }
    // With L L^T = S, nu^T S^-1 nu = |L^-1 nu|^2.
    chol.forward_in_place(&mut work[..m]);
    let normalized = work[..m].iter().map(|v| v * v).sum();
    Some(InnovationStatistics {
        normalized,
        log_det,
        dimension,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against `S^-1` by LU and `det S` by nalgebra, with one reading
    /// absent (its row and column decoupled as the filters do).
    #[test]
    fn the_statistics_are_the_quadratic_form_and_log_determinant() {
        let full = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0]);
        let nu = [0.3, -1.2, 0.7];
        let mut chol = Cholesky::new(3);
        chol.factor(&full).unwrap();
        let mut work = [0.0; 3];
        let got = innovation_statistics(&chol, &full, &nu, |_| true, &mut work).unwrap();
        let v = nalgebra::DVector::from_column_slice(&nu);
        let want = (v.transpose() * full.clone().lu().try_inverse().unwrap() * &v)[0];
        assert!((got.normalized - want).abs() < 1e-13, "{got:?} {want}");
        assert!((got.log_det - full.determinant().ln()).abs() < 1e-13);
        assert_eq!(got.dimension, 3);

        // Reading 1 absent: S decoupled there with a variance of 9.
        let mut s = full.clone();
        for j in 0..3 {
            s[(1, j)] = 0.0;
            s[(j, 1)] = 0.0;
        }
        s[(1, 1)] = 9.0;
        chol.factor(&s).unwrap();
        let nu_absent = [0.3, 0.0, 0.7];
        let got = innovation_statistics(&chol, &s, &nu_absent, |i| i != 1, &mut work).unwrap();
        let kept = DMatrix::from_row_slice(2, 2, &[4.0, 0.5, 0.5, 2.0]);
        let v = nalgebra::DVector::from_column_slice(&[0.3, 0.7]);
        let want = (v.transpose() * kept.clone().lu().try_inverse().unwrap() * &v)[0];
        assert!((got.normalized - want).abs() < 1e-13);
        assert!((got.log_det - kept.determinant().ln()).abs() < 1e-13);
        assert_eq!(got.dimension, 2);
        assert!(innovation_statistics(&chol, &s, &nu_absent, |_| false, &mut work).is_none());
    }
}
