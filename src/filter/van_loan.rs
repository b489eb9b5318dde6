//! Van Loan's exact discretization of a white acceleration noise on one
//! DOF's position and velocity, shared by the filters on `(z, zd)` without
//! force states (DEKF, UKF, errorEKF_CF, errorEKF_EJ; docs/ALGORITHMS.md,
//! "The observer family").

use nalgebra::DMatrix;

/// Van Loan's exact discretization over `dt` of a white acceleration of
/// intensity `sigma2` on one DOF's `(z, zd)`: `[zz, zzd, zdzd]` of the
/// block `sigma2 [dt^3/3, dt^2/2; dt^2/2, dt]`.
pub fn van_loan_block(sigma2: f64, dt: f64) -> [f64; 3] {
    [
        sigma2 * dt * dt * dt / 3.0,
        sigma2 * dt * dt / 2.0,
        sigma2 * dt,
    ]
}

/// [`van_loan_block`] on each of `g` DOFs, on `[z; zd]` (2g x 2g).
pub fn van_loan(sigma2: f64, g: usize, dt: f64) -> DMatrix<f64> {
    let mut q = DMatrix::zeros(2 * g, 2 * g);
    let [zz, zzd, zdzd] = van_loan_block(sigma2, dt);
    for j in 0..g {
        q[(j, j)] = zz;
        q[(j, g + j)] = zzd;
        q[(g + j, j)] = zzd;
        q[(g + j, g + j)] = zdzd;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocks sit on each DOF's (z_j, zd_j) pairs, nothing between
    /// DOFs.
    #[test]
    fn each_dof_has_its_block_and_no_other_entry() {
        let (s, dt) = (3.0, 0.5);
        let q = van_loan(s, 2, dt);
        let [zz, zzd, zdzd] = van_loan_block(s, dt);
        assert_eq!((zz, zzd, zdzd), (0.125, 0.375, 1.5));
        for j in 0..2 {
            assert_eq!(q[(j, j)], zz);
            assert_eq!((q[(j, 2 + j)], q[(2 + j, j)]), (zzd, zzd));
            assert_eq!(q[(2 + j, 2 + j)], zdzd);
        }
        assert_eq!(q.iter().filter(|v| **v != 0.0).count(), 8);
    }
}
