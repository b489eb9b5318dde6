//! Matrix-R dynamics and the trapezoidal integrator (docs/ALGORITHMS.md,
//! "Dynamics", paper Eqs. 1-4).

use super::kinematics::{mul_r, Kinematics, MotionState};
use super::predictor::MissHistory;
use super::Linkage;
use crate::linalg::{mul_tr_into, Cholesky, Lu};
use nalgebra::DMatrix;

/// Newton iterations allowed per integrator step.
const MAX_ITERATIONS: usize = 50;
/// Convergence of the step: the residual of the accelerations relative to
/// `1 + |zdd1|` (near round-off; the velocities carry dt/2 of it).
const STEP_TOLERANCE: f64 = 1e-13;

/// Dynamics workspace for one linkage, allocated once and reused by every
/// step: kinematics, `R`, `Mbar = R^T M R` and the force vectors.
#[derive(Debug, Clone)]
pub struct Dynamics {
    pub kin: Kinematics,
    /// `R` (n x g) at the last evaluated point.
    pub r: DMatrix<f64>,
    mr: DMatrix<f64>,
    /// `Mbar = R^T M R` (g x g) at the last evaluated point.
    pub mbar: DMatrix<f64>,
    chol: Cholesky,
    /// The positions of the last evaluation of `R` and `Mbar`, and the
    /// kinematics' stamp then: an evaluation at the same positions with the
    /// same factorization is skipped (the observer evaluates each state
    /// more than once: the prediction, its readings, the correction and the
    /// next step's Jacobians).
    evaluated_q: Vec<f64>,
    evaluated_stamp: Option<u64>,
    bias: BiasCache,
    /// Whether `chol` holds the factorization of the current `Mbar`.
    mass_factored: bool,
    w: Vec<f64>,
    qbar: Vec<f64>,
    zd: Vec<f64>,
    z1: Vec<f64>,
    zdd_next: Vec<f64>,
    /// Tangent of the motion along one direction (exact Jacobians).
    tangent: MotionState,
    /// `M qdd - Q` (n) and the multipliers `Phi_d^-T (M qdd - Q)_d` (nd).
    residual: Vec<f64>,
    nu: Vec<f64>,
    unit: Vec<f64>,
    zeros: Vec<f64>,
    column: Vec<f64>,
    mu: Vec<f64>,
    /// Newton on the trapezoidal step: A, B at the iterate, the iteration
    /// matrix and its LU.
    na: DMatrix<f64>,
    nb: DMatrix<f64>,
    newton: DMatrix<f64>,
    newton_lu: Lu,
    newton_scratch: Vec<f64>,
    step_residual: Vec<f64>,
    linearization: Linearization,
    /// The linearized predictor's first iterate of the current step and the
    /// misses of the last steps (src/model/linkage/predictor.rs).
    first_iterate: Vec<f64>,
    misses: MissHistory,
}

/// `qd = R zd` and `Rdot zd` of the last [`Dynamics::kinematics_at`] or
/// acceleration evaluation: the factorization's stamp and `zd` they belong to.
#[derive(Debug, Clone)]
struct BiasCache {
    stamp: Option<u64>,
    zd: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

/// The dynamics linearized at the state of the last
/// [`Dynamics::state_jacobians`]: the key (positions, velocities, force)
/// and `f0`, `A`, `B` there.
#[derive(Debug, Clone)]
struct Linearization {
    valid: bool,
    q: Vec<f64>,
    zd: Vec<f64>,
    external: Vec<f64>,
    zdd: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
}

impl Dynamics {
    pub fn new(l: &Linkage) -> Self {
        let (n, g) = (l.n(), l.g());
        Self {
            kin: Kinematics::new(l),
            r: DMatrix::zeros(n, g),
            mr: DMatrix::zeros(n, g),
            mbar: DMatrix::zeros(g, g),
            chol: Cholesky::new(g),
            evaluated_q: vec![0.0; n],
            evaluated_stamp: None,
            bias: BiasCache {
                stamp: None,
                zd: vec![0.0; g],
                qd: vec![0.0; n],
                qdd: vec![0.0; n],
            },
            mass_factored: false,
            w: vec![0.0; n],
            qbar: vec![0.0; g],
            zd: vec![0.0; g],
            z1: vec![0.0; g],
            zdd_next: vec![0.0; g],
            tangent: MotionState::zeros(n),
            residual: vec![0.0; n],
            nu: vec![0.0; l.n_dependent()],
            unit: vec![0.0; g],
            zeros: vec![0.0; g],
            column: vec![0.0; g],
            mu: vec![0.0; n],
            na: DMatrix::zeros(g, g),
            nb: DMatrix::zeros(g, g),
            newton: DMatrix::zeros(g, g),
            newton_lu: Lu::new(g),
            newton_scratch: vec![0.0; g],
            step_residual: vec![0.0; g],
            first_iterate: vec![0.0; g],
            misses: MissHistory::new(g),
            linearization: Linearization {
                valid: false,
                q: vec![0.0; n],
                zd: vec![0.0; g],
                external: vec![0.0; g],
                zdd: vec![0.0; g],
                a: DMatrix::zeros(g, g),
                b: DMatrix::zeros(g, g),
            },
        }
    }

    /// Evaluates the kinematic quantities at the assembled positions `s.q`
    /// for independent velocities `zd`: `R`, `qd = R zd` and the bias
    /// `Rdot zd` (left in `s.qdd`), plus `Mbar`.
    pub fn kinematics_at(
        &mut self,
        l: &Linkage,
        zd: &[f64],
        s: &mut MotionState,
    ) -> Result<(), String> {
        self.evaluate(l, &s.q)?;
        self.velocities_and_bias(l, zd, s);
        Ok(())
    }

    /// The factorization of `Phi_d`, `R` and `Mbar` at the assembled
    /// positions `q`, skipped when they are those of the last evaluation
    /// with the kinematics' factorization unchanged. For callers that need
    /// `R` (or `Mbar`) alone: `H` and the carried force's response.
    pub fn evaluate(&mut self, l: &Linkage, q: &[f64]) -> Result<(), String> {
        let fresh = self.evaluated_stamp == Some(self.kin.stamp())
            && self
                .evaluated_q
                .iter()
                .zip(q)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if !fresh {
            self.evaluated_stamp = None;
            self.mass_factored = false;
            self.kin.factor(l, q)?;
            self.kin.velocity_matrix(&mut self.r);
            l.mass_rows().mul_into(&mut self.mr, &self.r);
            mul_tr_into(&mut self.mbar, &self.r, &self.mr);
            self.evaluated_q.copy_from_slice(q);
            self.evaluated_stamp = Some(self.kin.stamp());
        }
        Ok(())
    }

    /// `s.qd = R zd` and `s.qdd = Rdot zd` at the evaluated positions,
    /// from the last call's if it had the same factorization and `zd` (bit
    /// for bit): the observer's correction computes them at the corrected
    /// state, and the next prediction's Jacobians again.
    fn velocities_and_bias(&mut self, l: &Linkage, zd: &[f64], s: &mut MotionState) {
        let b = &mut self.bias;
        let same = b.stamp == Some(self.kin.stamp())
            && b.zd.iter().zip(zd).all(|(a, c)| a.to_bits() == c.to_bits());
        if !same {
            mul_r(&self.r, zd, &mut b.qd);
            self.kin.acceleration_bias(l, &b.qd, &mut b.qdd);
            b.zd.copy_from_slice(zd);
            b.stamp = Some(self.kin.stamp());
        }
        s.qd.copy_from_slice(&b.qd);
        s.qdd.copy_from_slice(&b.qdd);
    }

    /// Sets the DOF angles of `q` to `z`, moving the dependent coordinates
    /// to first order along `R` of the last evaluation (which must be at
    /// `q`), so that the position problem starts O(dz^2) off the
    /// constraints instead of O(dz): one chord step instead of a few with
    /// refactorizations.
    pub fn move_dofs(&self, l: &Linkage, z: &[f64], q: &mut [f64]) {
        let nd = l.n_dependent();
        for (k, &zk) in z.iter().enumerate() {
            let dz = zk - q[nd + k];
            for (i, qi) in q[..nd].iter_mut().enumerate() {
                *qi += self.r[(i, k)] * dz;
            }
            q[nd + k] = zk;
        }
    }

    /// The reduced force `Qbar = R^T (Q - M Rdot zd)` (g values) after
    /// [`Dynamics::kinematics_at`] (which left `Rdot zd` in `s.qdd`), with an
    /// external generalized force `external` at the DOFs (N m).
    pub fn reduced_force(
        &mut self,
        l: &Linkage,
        zd: &[f64],
        external: &[f64],
        s: &MotionState,
    ) -> &[f64] {
        let nd = l.n_dependent();
        self.w
            .as_mut_slice()
            .copy_from_slice(l.gravity_force.as_slice());
        // s.qdd = Rdot zd is zero at the DOFs, which carry no mass anyway.
        l.mass_rows().mul_vec(&s.qdd, &mut self.mu);
        // On slices: nalgebra's vector iterators cost several instructions
        // an entry.
        let w = self.w.as_mut_slice();
        for (w, mb) in w.iter_mut().zip(&self.mu) {
            *w -= mb;
        }
        for (k, d) in l.dofs.iter().enumerate() {
            w[nd + k] += d.torque - d.damping * zd[k] + external[k];
        }
        let n = l.n();
        for (k, v) in self.qbar.as_mut_slice().iter_mut().enumerate() {
            *v = self.r.as_slice()[k * n..(k + 1) * n]
                .iter()
                .zip(w.iter())
                .map(|(r, w)| r * w)
                .sum();
        }
        self.qbar.as_slice()
    }

    /// Forward dynamics at the assembled positions `s.q` with independent
    /// velocities `zd` and an external generalized force `external` at the
    /// DOFs (N m): fills `s.qd`, `s.qdd` (Eq. 4:
    /// `zdd = (R^T M R)^-1 R^T (Q - M Rdot zd)`).
    pub fn accelerations(
        &mut self,
        l: &Linkage,
        zd: &[f64],
        external: &[f64],
        s: &mut MotionState,
    ) -> Result<(), String> {
        self.evaluate(l, &s.q)?;
        self.factor_mass()?;
        self.accelerations_at_factored(l, zd, external, s);
        Ok(())
    }

    fn factor_mass(&mut self) -> Result<(), String> {
        if self.mass_factored {
            return Ok(());
        }
        self.chol
            .factor(&self.mbar)
            .map_err(|_| "the reduced mass matrix R^T M R is not positive definite".to_string())?;
        self.mass_factored = true;
        Ok(())
    }

    /// [`Dynamics::accelerations`] for new velocities at the positions of the
    /// last call: reuses the factorizations, `R` and `Mbar`.
    fn accelerations_at_factored(
        &mut self,
        l: &Linkage,
        zd: &[f64],
        external: &[f64],
        s: &mut MotionState,
    ) {
        self.velocities_and_bias(l, zd, s);
        self.reduced_force(l, zd, external, s);
        self.chol.solve_in_place(self.qbar.as_mut_slice());
        for i in 0..l.n() {
            for k in 0..l.g() {
                s.qdd[i] += self.r[(i, k)] * self.qbar[k];
            }
        }
    }

    /// Assembles `s.q` (its DOF angles fixed) and evaluates the dynamics:
    /// a consistent state from positions and independent velocities.
    pub fn settle(
        &mut self,
        l: &Linkage,
        zd: &[f64],
        external: &[f64],
        s: &mut MotionState,
    ) -> Result<(), String> {
        self.kin.assemble(l, &mut s.q)?;
        self.accelerations(l, zd, external, s)
    }

    /// One step of `dt` (s) of the trapezoidal rule on the independent
    /// coordinates, from the consistent state `from` to `to`
    /// (docs/ALGORITHMS.md, "Dynamics"):
    ///
    /// `z1 = z + dt zd + dt^2/4 (zdd + zdd1)`, `zd1 = zd + dt/2 (zdd + zdd1)`,
    /// `zdd1 = f(z1, zd1)` (the position, velocity and acceleration
    /// problems), solved for `zdd1` by Newton's method on the residual
    /// `zdd1 - f(z1, zd1)` with the exact Jacobian `I - dt^2/4 A - dt/2 B`
    /// (taken at the first iterate) until the residual is at round-off: `to` is then the scheme's own
    /// solution, velocities and accelerations included, not only its
    /// positions. Returns the number of evaluations of `f`.
    pub fn step(
        &mut self,
        l: &Linkage,
        from: &MotionState,
        external: &[f64],
        dt: f64,
        to: &mut MotionState,
    ) -> Result<usize, String> {
        let (n, nd, g) = (l.n(), l.n_dependent(), l.g());
        for i in 0..n {
            to.q[i] = from.q[i] + dt * from.qd[i] + 0.5 * dt * dt * from.qdd[i];
        }
        let linear = self.predict(l, from, external, dt);
        let h2 = 0.25 * dt * dt;
        let mut last = f64::INFINITY;
        let mut last_refresh = f64::INFINITY;
        let mut na = std::mem::replace(&mut self.na, DMatrix::zeros(0, 0));
        let mut nb = std::mem::replace(&mut self.nb, DMatrix::zeros(0, 0));
        let result = (|| {
            for it in 1..=MAX_ITERATIONS {
                for k in 0..g {
                    let a = from.qdd[nd + k] + self.zdd_next[k];
                    self.z1[k] = from.q[nd + k] + dt * from.qd[nd + k] + h2 * a;
                    self.zd[k] = from.qd[nd + k] + 0.5 * dt * a;
                }
                if it > 1 {
                    // From the last solution, whose R this is.
                    self.move_dofs(l, &self.z1, &mut to.q);
                } else {
                    to.q[nd..].copy_from_slice(&self.z1);
                }
                let zd = std::mem::take(&mut self.zd);
                let result = self.settle(l, &zd, external, to);
                self.zd = zd;
                result?;
                let (mut res, mut size) = (0.0_f64, 0.0_f64);
                let mut finite = true;
                for k in 0..g {
                    let new = to.qdd[nd + k];
                    finite &= new.is_finite() && to.qd[nd + k].is_finite();
                    self.step_residual[k] = self.zdd_next[k] - new;
                    res = res.max(self.step_residual[k].abs());
                    size = size.max(new.abs());
                }
                if !finite || !res.is_finite() {
                    return Err("the integrator produced a non-finite acceleration".into());
                }
                let tol = STEP_TOLERANCE * (1.0 + size);
                // Converged, or at the round-off floor (the residual no
                // longer halves once it is within 1e4 of the tolerance).
                if res <= tol || (res <= 1e4 * tol && res > 0.5 * last) {
                    return Ok(it);
                }
                last = res;
                // Newton: (I - h2 A - dt/2 B) dx = residual, the matrix at
                // the first iterate only (it moves by O(dt^2) of the
                // residual afterwards, so the rate stays near quadratic),
                // and again if convergence slows.
                if it == 1 || res > 1e-3 * last_refresh {
                    self.jacobians_at(l, to, external, &mut na, &mut nb);
                    for i in 0..g {
                        for j in 0..g {
                            let id = if i == j { 1.0 } else { 0.0 };
                            self.newton[(i, j)] = id - h2 * na[(i, j)] - 0.5 * dt * nb[(i, j)];
                        }
                    }
                    self.newton_lu.factor(&self.newton).map_err(|_| {
                        "the trapezoidal iteration matrix is singular (time step too large)"
                            .to_string()
                    })?;
                    last_refresh = res;
                }
                self.newton_lu
                    .solve_in_place(&mut self.step_residual, &mut self.newton_scratch);
                for k in 0..g {
                    self.zdd_next[k] -= self.step_residual[k];
                }
            }
            Err(format!(
                "the trapezoidal iteration did not converge in {MAX_ITERATIONS} iterations"
            ))
        })();
        if result.is_ok() && linear {
            self.misses.record(&self.zdd_next, &self.first_iterate);
        } else {
            self.misses.clear();
        }
        if result.is_ok() {
            // For the next step if it starts here (a simulation): the
            // dynamics linearized at `to`, with the A, B of this step's
            // iteration matrix (a nearby point: enough for a first iterate).
            self.linearized_near(l, to, external, &na, &nb);
        }
        self.na = na;
        self.nb = nb;
        result
    }

    /// The first iterate of a step's `zdd1`: `from`'s acceleration, or, if
    /// [`Dynamics::state_jacobians`] was last called at `from` with the same
    /// force or the last step ended there, the solution of the trapezoidal
    /// equations for the dynamics linearized there, `f(z1, zd1) ~ f0 + A (z1 - z) + B (zd1 - zd)`:
    /// `(I - h2 A - dt/2 B) x = f0 + A (dt zd + h2 a0) + dt/2 B a0`, plus
    /// the extrapolated miss of that linearization ([`MissHistory`]).
    /// Returns whether the linearization was used.
    fn predict(&mut self, l: &Linkage, from: &MotionState, external: &[f64], dt: f64) -> bool {
        let (nd, g) = (l.n_dependent(), l.g());
        let a0 = &from.qdd[nd..];
        self.zdd_next.copy_from_slice(a0);
        let c = &self.linearization;
        if !(c.valid && c.q == from.q && c.zd == from.qd[nd..] && c.external == external) {
            return false;
        }
        let h2 = 0.25 * dt * dt;
        for i in 0..g {
            let mut v = c.zdd[i];
            for j in 0..g {
                v += c.a[(i, j)] * (dt * c.zd[j] + h2 * a0[j]) + 0.5 * dt * c.b[(i, j)] * a0[j];
                let id = if i == j { 1.0 } else { 0.0 };
                self.newton[(i, j)] = id - h2 * c.a[(i, j)] - 0.5 * dt * c.b[(i, j)];
            }
            self.step_residual[i] = v;
        }
        if self.newton_lu.factor(&self.newton).is_err() {
            return false;
        }
        self.newton_lu
            .solve_in_place(&mut self.step_residual, &mut self.newton_scratch);
        if !self.step_residual.iter().all(|v| v.is_finite()) {
            return false;
        }
        self.first_iterate.copy_from_slice(&self.step_residual);
        self.zdd_next.copy_from_slice(&self.step_residual);
        self.misses.correct(&mut self.zdd_next);
        true
    }

    /// `d zdd / dz` (A) and `d zdd / d zd` (B), g x g each, of the dynamics
    /// at the consistent state `s` with external force `external` (`work` is
    /// scratch of the same size as `s`). Exact: differentiating
    /// `R^T (M qdd - Q) = 0` along a change of `z` or `zd` gives
    ///
    /// `Mbar dzdd = R^T (dQ - M u) - dR^T (M qdd - Q)`,
    ///
    /// with `u` the acceleration change at `dzdd = 0` from
    /// [`Kinematics::tangent`]. `M qdd - Q = Phi_q^T nu` (constraint forces),
    /// so `(dR^T (M qdd - Q))_k = -nu . (dPhi_q[dq] r_k)`: one transposed
    /// solve for `nu` serves every column. docs/ALGORITHMS.md, "Dynamics".
    pub fn state_jacobians(
        &mut self,
        l: &Linkage,
        s: &MotionState,
        external: &[f64],
        work: &mut MotionState,
        a: &mut DMatrix<f64>,
        b: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        let nd = l.n_dependent();
        work.copy_from(s);
        // The dynamics' own accelerations at (z, zd): s.qdd may be an
        // estimate.
        let mut zd = std::mem::take(&mut self.zd);
        zd.copy_from_slice(&s.qd[nd..]);
        let result = self.accelerations(l, &zd, external, work);
        self.zd = zd;
        result?;
        // `work` is `s` with the dynamics' accelerations, just evaluated.
        self.consistent_state_jacobians(l, work, external, a, b)
    }

    /// [`Dynamics::state_jacobians`] at a consistent state `s` whose
    /// accelerations are the dynamics' own under `external` (a step's end,
    /// a state completed by [`Dynamics::accelerations`]), without solving
    /// them again: the same `A`, `B`.
    pub fn consistent_state_jacobians(
        &mut self,
        l: &Linkage,
        s: &MotionState,
        external: &[f64],
        a: &mut DMatrix<f64>,
        b: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        // Both skipped when `s` is the last state evaluated.
        self.evaluate(l, &s.q)?;
        self.factor_mass()?;
        self.jacobians_at(l, s, external, a, b);
        // Kept for a step from this state (the observer's next call): its
        // predictor linearizes the dynamics here.
        self.linearized_near(l, s, external, a, b);
        Ok(())
    }

    /// Keeps `a`, `b` (`d zdd / dz`, `d zdd / d zd` taken at a state near
    /// `s`) as the dynamics' linearization at the consistent state `s`
    /// under `external`: the next [`Dynamics::step`] from `s` predicts its
    /// first iterate with them, as after [`Dynamics::state_jacobians`] at
    /// `s` itself. A filter that has `A`, `B` at its prediction and then
    /// corrects by a little saves the integrator about one iteration.
    pub fn linearized_near(
        &mut self,
        l: &Linkage,
        s: &MotionState,
        external: &[f64],
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
    ) {
        let nd = l.n_dependent();
        let c = &mut self.linearization;
        c.q.copy_from_slice(&s.q);
        c.zd.copy_from_slice(&s.qd[nd..]);
        c.external.copy_from_slice(external);
        c.zdd.copy_from_slice(&s.qdd[nd..]);
        c.a.as_mut_slice().copy_from_slice(a.as_slice());
        c.b.as_mut_slice().copy_from_slice(b.as_slice());
        c.valid = true;
    }

    /// [`Dynamics::state_jacobians`] at the state `s` of the last
    /// [`Dynamics::accelerations`] (its factorizations, `R`, and `s.qdd`
    /// the dynamics' accelerations).
    fn jacobians_at(
        &mut self,
        l: &Linkage,
        s: &MotionState,
        external: &[f64],
        a: &mut DMatrix<f64>,
        b: &mut DMatrix<f64>,
    ) {
        let (nd, g) = (l.n_dependent(), l.g());
        // Q and the residual M qdd - Q.
        self.w
            .as_mut_slice()
            .copy_from_slice(l.gravity_force.as_slice());
        for (k, d) in l.dofs.iter().enumerate() {
            self.w[nd + k] += d.torque - d.damping * s.qd[nd + k] + external[k];
        }
        l.mass_rows().mul_vec(&s.qdd, &mut self.residual);
        for (r, w) in self.residual.iter_mut().zip(self.w.as_slice()) {
            *r -= w;
        }
        self.nu.copy_from_slice(&self.residual[..nd]);
        self.kin.solve_dependent_transpose(&mut self.nu);
        for j in 0..g {
            self.unit.fill(0.0);
            self.unit[j] = 1.0;
            // A: along z_j.
            self.kin.tangent(
                l,
                &self.r,
                s,
                &self.unit,
                &self.zeros,
                &self.zeros,
                &mut self.tangent,
            );
            self.reduced_change(l, true, None);
            for i in 0..g {
                a[(i, j)] = self.column[i];
            }
            // B: along zd_j.
            self.kin.tangent(
                l,
                &self.r,
                s,
                &self.zeros,
                &self.unit,
                &self.zeros,
                &mut self.tangent,
            );
            self.reduced_change(l, false, Some(j));
            for i in 0..g {
                b[(i, j)] = self.column[i];
            }
        }
    }

    /// `dzdd` (in `self.column`) from the tangent in `self.tangent`:
    /// `Mbar^-1 (R^T (dQ - M u) - dR^T (M qdd - Q))`; `moved` when the
    /// positions change (the `dR` term), `damped` the DOF whose velocity
    /// changes (`dQ = -c e_j`).
    fn reduced_change(&mut self, l: &Linkage, moved: bool, damped: Option<usize>) {
        let (n, nd, g) = (l.n(), l.n_dependent(), l.g());
        // u = dqdd - R dzdd with dzdd = 0: the tangent's acceleration.
        l.mass_rows().mul_vec(&self.tangent.qdd, &mut self.mu);
        for k in 0..g {
            let rk = &self.r.as_slice()[k * n..(k + 1) * n];
            let mut v = -rk.iter().zip(&self.mu).map(|(r, m)| r * m).sum::<f64>();
            if moved {
                self.kin.jacobian_derivative_at_factored(
                    l,
                    &self.tangent.q,
                    rk,
                    &mut self.w.as_mut_slice()[..nd],
                );
                v += self
                    .nu
                    .iter()
                    .zip(&self.w.as_slice()[..nd])
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            }
            if damped == Some(k) {
                v -= l.dofs[k].damping;
            }
            self.column[k] = v;
        }
        self.chol.solve_in_place(&mut self.column);
    }
}
