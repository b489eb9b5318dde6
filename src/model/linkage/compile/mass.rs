//! The constant mass matrix and gravity force in natural coordinates, added
//! bar by bar and body by body (docs/ALGORITHMS.md, "Rigid bodies").

use crate::model::linkage::{Bar, PointRef, Slider};
use nalgebra::{DMatrix, DVector};

/// `M` (n x n) and `Q_g` (n) of `bars`, added in their order (the order
/// fixes the sums' rounding), then the sliders' blocks: a point mass `m`
/// adds `m I` to its point's block and `m g` to its force.
pub(super) fn assemble(
    bars: &[Bar],
    sliders: &[Slider],
    gravity: [f64; 2],
    n: usize,
) -> (DMatrix<f64>, DVector<f64>) {
    let mut mass = DMatrix::zeros(n, n);
    let mut gravity_force = DVector::zeros(n);
    for b in bars {
        add_body_mass(b, gravity, &mut mass, &mut gravity_force);
    }
    for s in sliders.iter().filter(|s| s.mass != 0.0) {
        let i = s.point;
        mass[(i, i)] += s.mass;
        mass[(i + 1, i + 1)] += s.mass;
        gravity_force[i] += s.mass * gravity[0];
        gravity_force[i + 1] += s.mass * gravity[1];
    }
    (mass, gravity_force)
}

/// Adds a bar's or body's constant mass matrix and gravity force on its two
/// basic points `i = from`, `j = to` (docs/ALGORITHMS.md, "Rigid bodies").
/// With `a = along / L`, `b = across / L` of the centre and `I_i` the
/// moment of inertia about `i`:
///
/// `M_ii = (m - 2 m a + I_i / L^2) I`, `M_jj = (I_i / L^2) I`,
/// `M_ij = (m a - I_i / L^2) I + m b J`, `J` the rotation by +90 degrees;
/// `Q_i = m ((1 - a) g + b J g)`, `Q_j = m (a g - b J g)`.
///
/// A slender bar keeps the exact `m/3`, `m/6` and `m g / 2`.
fn add_body_mass(b: &Bar, gravity: [f64; 2], mass: &mut DMatrix<f64>, force: &mut DVector<f64>) {
    let ends = [b.from, b.to];
    let m = b.mass;
    // The 2 x 2 blocks [[s, -t], [t, s]] = s I + t J: (s, t) per pair.
    let (blocks, weights) = if b.slender {
        (
            [
                [m / 3.0, 0.0],
                [m / 6.0, 0.0],
                [m / 6.0, 0.0],
                [m / 3.0, 0.0],
            ],
            [[0.5, 0.0], [0.5, 0.0]],
        )
    } else {
        let l2 = b.length * b.length;
        let (a, c) = (b.centre[0] / b.length, b.centre[1] / b.length);
        let about_i = (b.inertia + m * (b.centre[0].powi(2) + b.centre[1].powi(2))) / l2;
        (
            [
                [m - 2.0 * m * a + about_i, 0.0],
                [m * a - about_i, m * c],
                [m * a - about_i, -m * c],
                [about_i, 0.0],
            ],
            // Q_i = m ((1 - a) g + b J g), Q_j = m (a g - b J g).
            [[1.0 - a, c], [a, -c]],
        )
    };
    for (ka, ea) in ends.iter().enumerate() {
        let PointRef::Moving(ia) = *ea else { continue };
        let [s, t] = weights[ka];
        // J g = (-g_y, g_x).
        force[ia] += m * (s * gravity[0] - t * gravity[1]);
        force[ia + 1] += m * (s * gravity[1] + t * gravity[0]);
        for (kb, eb) in ends.iter().enumerate() {
            let PointRef::Moving(ib) = *eb else { continue };
            let [s, t] = blocks[2 * ka + kb];
            mass[(ia, ib)] += s;
            mass[(ia + 1, ib + 1)] += s;
            mass[(ia, ib + 1)] -= t;
            mass[(ia + 1, ib)] += t;
        }
    }
}
