//! The multibody core's Jacobians against finite differences, shared by
//! tests/multibody.rs and tests/sliders.rs: a trajectory from the settled
//! start, `Phi_q` and `(dPhi_q/dt) qd` against central differences of the
//! constraints, `A` and `B` against the dynamics solved afresh.

use mbkf::model::linkage::{Dynamics, Kinematics, Linkage, MotionState};
use nalgebra::DMatrix;

/// The start of `l`: its initial guess settled at its initial velocities.
pub fn initial_state(l: &Linkage, dy: &mut Dynamics) -> MotionState {
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    dy.settle(l, &l.initial_velocities, &vec![0.0; l.g()], &mut s)
        .unwrap();
    s
}

/// Runs `steps` steps of `dt` without external force; returns the states,
/// the start first.
pub fn simulate(l: &Linkage, dt: f64, steps: usize) -> Vec<MotionState> {
    let mut dy = Dynamics::new(l);
    let mut s = initial_state(l, &mut dy);
    let ext = vec![0.0; l.g()];
    let mut out = vec![s.clone()];
    let mut next = s.clone();
    for _ in 0..steps {
        dy.step(l, &s, &ext, dt, &mut next).unwrap();
        std::mem::swap(&mut s, &mut next);
        out.push(s.clone());
    }
    out
}

/// At `s`, a state of a trajectory of `l`: `Phi_q` against central
/// differences of `Phi`, `(dPhi_q/dt) qd` against the derivative of
/// `Phi_q(q + t qd) qd`, and the velocities satisfying `Phi_q qd = 0`.
pub fn check_constraint_jacobians(l: &Linkage, s: &MotionState) {
    let name = &l.description.name;
    let (nd, n) = (l.n_dependent(), l.n());
    let mut kin = Kinematics::new(l);
    kin.jacobian(l, &s.q);
    let (mut pp, mut pm) = (vec![0.0; nd], vec![0.0; nd]);
    let h = 1e-6;
    for c in 0..n {
        let (mut qp, mut qm) = (s.q.clone(), s.q.clone());
        qp[c] += h;
        qm[c] -= h;
        Kinematics::constraints(l, &qp, &mut pp);
        Kinematics::constraints(l, &qm, &mut pm);
        for r in 0..nd {
            let fd = (pp[r] - pm[r]) / (2.0 * h);
            let got = kin.jac[(r, c)];
            assert!(
                (got - fd).abs() < 1e-6,
                "{name}: Phi_q[{r},{c}] = {got} vs {fd}"
            );
        }
    }
    let mut dot = vec![0.0; nd];
    Kinematics::jacobian_dot_qd(l, &s.q, &s.qd, &mut dot);
    let jq = |q: &[f64], kin: &mut Kinematics| {
        kin.jacobian(l, q);
        (0..nd)
            .map(|r| (0..n).map(|c| kin.jac[(r, c)] * s.qd[c]).sum::<f64>())
            .collect::<Vec<_>>()
    };
    let qp: Vec<f64> = s.q.iter().zip(&s.qd).map(|(q, v)| q + h * v).collect();
    let qm: Vec<f64> = s.q.iter().zip(&s.qd).map(|(q, v)| q - h * v).collect();
    let (a, b) = (jq(&qp, &mut kin), jq(&qm, &mut kin));
    for r in 0..nd {
        let fd = (a[r] - b[r]) / (2.0 * h);
        assert!(
            (dot[r] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
            "{name}: (dPhi_q/dt) qd row {r}: {} vs {fd}",
            dot[r]
        );
    }
    kin.jacobian(l, &s.q);
    for r in 0..nd {
        let v: f64 = (0..n).map(|c| kin.jac[(r, c)] * s.qd[c]).sum();
        assert!(v.abs() < 1e-9, "{name}: velocity constraint {r}: {v}");
    }
}

/// `zdd` from scratch at `(z, zd)`: assembled from `guess` each time.
fn zdd_fresh(l: &Linkage, z: &[f64], zd: &[f64], guess: &[f64]) -> Vec<f64> {
    let mut dy = Dynamics::new(l);
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(guess);
    let nd = l.n_dependent();
    s.q[nd..].copy_from_slice(z);
    dy.settle(l, zd, &vec![0.0; l.g()], &mut s).unwrap();
    s.qdd[nd..].to_vec()
}

/// The state Jacobians `A = dzdd/dz`, `B = dzdd/dzd` of `l` at `s`
/// against central differences of the dynamics solved afresh, every DOF.
pub fn check_state_jacobians(l: &Linkage, s: &MotionState) {
    let name = &l.description.name;
    let (nd, g) = (l.n_dependent(), l.g());
    let mut dy = Dynamics::new(l);
    let mut work = s.clone();
    let (mut a, mut b) = (DMatrix::zeros(g, g), DMatrix::zeros(g, g));
    dy.state_jacobians(l, s, &vec![0.0; g], &mut work, &mut a, &mut b)
        .unwrap();
    let (z, zd) = (&s.q[nd..], &s.qd[nd..]);
    let h = 1e-4;
    for j in 0..g {
        for (col, jac) in [(0, &a), (1, &b)] {
            let (mut p, mut m) = ((z.to_vec(), zd.to_vec()), (z.to_vec(), zd.to_vec()));
            if col == 0 {
                p.0[j] += h;
                m.0[j] -= h;
            } else {
                p.1[j] += h;
                m.1[j] -= h;
            }
            let fp = zdd_fresh(l, &p.0, &p.1, &s.q);
            let fm = zdd_fresh(l, &m.0, &m.1, &s.q);
            for i in 0..g {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let got = jac[(i, j)];
                assert!(
                    (got - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                    "{name}: d zdd{i}/d {}{j}: {got} vs {fd}",
                    ["z", "zd"][col]
                );
            }
        }
    }
}
