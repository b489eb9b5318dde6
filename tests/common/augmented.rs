//! The augmented shaping filter's system written out for the textbook
//! filters of the tests (docs/ALGORITHMS.md, "The earlier shaping filter by
//! state augmentation"): `X = [x; w]`, `F_aug = [A I; 0 W]`, `H_aug = [C 0]`,
//! `Q_aug` with `S` on the last noise state only.

use nalgebra::DMatrix;

/// `(F_aug, H_aug, Q_aug)` of an `n`-state system `A`, `C` with every
/// noise state's weight `weight` and `s` on the last noise state.
pub fn augmented_system(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    weight: f64,
    s: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), c.nrows());
    let mut fa = DMatrix::zeros(2 * n, 2 * n);
    fa.view_mut((0, 0), (n, n)).copy_from(a);
    let mut ca = DMatrix::zeros(m, 2 * n);
    ca.view_mut((0, 0), (m, n)).copy_from(c);
    for i in 0..n {
        fa[(i, n + i)] = 1.0;
        fa[(n + i, n + i)] = weight;
    }
    let mut qa = DMatrix::zeros(2 * n, 2 * n);
    qa[(2 * n - 1, 2 * n - 1)] = s;
    (fa, ca, qa)
}
