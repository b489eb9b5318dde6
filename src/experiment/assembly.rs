//! A linkage at its initial angles: the position problem from the
//! described guess, the consistent initial state, and the constraint to
//! look at first when it does not assemble. The checked scenario asks it
//! of both linkages; the simulations and the observers start from it.

use crate::error::{Error, Result};
use crate::model::linkage::{Dynamics, Kinematics, Linkage, MotionState};

/// The consistent initial state of `l` (position problem at its
/// initial angles, velocity and acceleration problems).
pub fn initial_state(l: &Linkage, context: &str) -> Result<MotionState> {
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    let mut dy = Dynamics::new(l);
    assemble_from_guess(l, &mut dy.kin, &mut s.q)
        .and_then(|_| dy.accelerations(l, &l.initial_velocities, &vec![0.0; l.g()], &mut s))
        .map_err(|cause| Error::numerical(format!("{context}: assembly"), 0.0, cause))?;
    Ok(s)
}

/// The description field (`bars[1]`, `bodies[0].points[2]`, `dofs[0]`)
/// of the constraint farthest from closure where the position problem from
/// the initial guess stops (a length row's `|d^2 - L^2| / 2L` is about
/// `|d - L|` in m, like the other rows). None where it assembles or the
/// iterate is not finite.
pub fn farthest_constraint(l: &Linkage) -> Option<String> {
    let mut kin = Kinematics::new(l);
    let mut q = l.initial_guess.clone();
    if assemble_from_guess(l, &mut kin, &mut q).is_ok() {
        return None;
    }
    let mut phi = vec![0.0; l.n_dependent()];
    Kinematics::constraints(l, &q, &mut phi);
    let miss = |r: usize| match l.bars.get(r) {
        Some(b) => phi[r].abs() / (2.0 * b.length),
        None => phi[r].abs(),
    };
    let row = (0..phi.len())
        .filter(|&r| miss(r).is_finite())
        .max_by(|&a, &b| miss(a).total_cmp(&miss(b)))?;
    Some(l.constraint_field(row))
}

/// The position problem from a guess (`q`, its DOF angles fixed): from `q`
/// as it is, and if that fails, once more with the moving end of every DOF
/// bar placed at its angle. A described guess can make the Jacobian
/// singular although the linkage assembles: the four-bar's crank tip at
/// (0, 2) with the DOF's y form (crank angle below 0.775 rad) gives the
/// crank and DOF rows the same direction.
pub fn assemble_from_guess(
    l: &Linkage,
    kin: &mut Kinematics,
    q: &mut [f64],
) -> Result<usize, String> {
    let guess = q.to_vec();
    kin.assemble(l, q).or_else(|_| {
        q.copy_from_slice(&guess);
        let nd = l.n_dependent();
        for (k, d) in l.dofs.iter().enumerate() {
            let [x, y] = d.tip_at(q[nd + k]);
            q[d.tip] = x;
            q[d.tip + 1] = y;
        }
        kin.assemble(l, q)
    })
}
