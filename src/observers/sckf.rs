//! SCKF: the smoothly constrained Kalman filter on all natural coordinates
//! (docs/ALGORITHMS.md, "SCKF"; De Geeter et al. 1997, Teixeira et al.
//! 2009), on `filter::ExtendedFilter` with its
//! [`SmoothConstraints`] passes (defaults `a = 0.1`, `b = 10`, 5 passes,
//! tolerance `1e-3`).
//!
//! ```text
//! state      x = [q; qd]  (2n): every natural coordinate
//! predict    q- = q + dt qd,  qd- = qd + dt qdd,   F = [I, dt I; 0, I]
//!            qdd: the dynamics at the projection of the estimate, the
//!            consistent motion with the estimate's DOF coordinates
//!            z = q[nd..], zd = qd[nd..] (LinkageAt::complete)
//! noise      Q = [R Qzz R^T, R Qzzd R^T; R Qzzd R^T, R Qzdzd R^T] + eps
//!            Van Loan per DOF j: sigma2 [dt^3/3, dt^2/2; dt^2/2, dt],
//!            R = dq/dz at the projection of the current estimate
//! correct    h(x) = readings at (q, qd, qdd(projection of x))
//!            H = dh/d(q, qd): reading tangents along e_k of q and qd;
//!            an accelerometer's qdd moves with the DOFs only, by
//!            R (A dz + B dzd), dz = dq[nd..], dzd = dqd[nd..]
//! constrain  c = [Phi(q); Phi_q qd],  C = [Phi_q, 0; d(Phi_q qd)/dq, Phi_q]
//! report     q, qd of the estimate; qdd from the dynamics at the
//!            projection of the corrected estimate
//! ```
//!
//! Choices:
//! - The dynamics are evaluated at the projection, not at the estimate's own
//!   `q`: the accelerations of the model are only defined on the
//!   constraint manifold (the reduced mass matrix `R^T M R` and the
//!   acceleration bias need a consistent `q`, `qd`). The projection keeps
//!   the estimate's DOF coordinates and solves the position and velocity
//!   problems for the dependent ones; after the constraint passes the
//!   estimate is within their tolerance of it.
//! - `eps`: [`REGULARIZATION_POSITION`] and [`REGULARIZATION_VELOCITY`]
//!   added to the diagonal of `Q` on the dependent coordinates (positions
//!   and velocities). `R Q R^T` has rank g in each block and the constraint
//!   passes drive `P` towards singular in the constraints' directions, so
//!   without it `C P- C^T` (and with it `C P C^T + Xi`) loses positive
//!   definiteness; the regularization is a variance of (1e-4 m)^2 per step
//!   on a dependent position, (1e-3 m/s)^2 on a dependent velocity, small
//!   beside the sensors' and the constraint tolerance.
//! - The accelerometer's `H` takes qdd's change through the DOFs' `A`, `B`
//!   only (`dqdd = R (A dz + B dzd)`); the change of `R` and of `Rdot zd`
//!   with `z` at fixed `zdd` is left out (encoders and gyroscopes do not
//!   read accelerations and their `H` is exact).
//! - Initial covariance: `J (p0 I) J^T` (the DOFs' `p0` carried to every
//!   coordinate at the initial state) plus the regularization, plus `p0` on
//!   each dependent position: the prior the passes act on is not already
//!   constrained. The first correction moves the DOFs a long way along the
//!   tangent at `x-`; the passes must put the curvature's residual on the
//!   dependent positions, not read it as a measurement of the DOFs (which
//!   collapsed the crank's variance to 1e-7 rad² at the first step: the
//!   encoder was then ignored, and the crank stayed off by more than the
//!   encoder's std until 0.4 s). docs/ALGORITHMS.md, "SCKF".

use super::{ConstraintResidual, Estimator, InnovationStatistics, ObserverInput};
use crate::filter::{DiscreteModel, ExtendedFilter, SmoothConstraints};
use crate::model::at_state::LinkageAt;
use crate::model::linkage::{Kinematics, MotionState};
use nalgebra::DMatrix;

/// Variance added per step to a dependent position (m^2).
pub const REGULARIZATION_POSITION: f64 = 1e-6;
/// Variance added per step to a dependent velocity (m^2/s^2).
pub const REGULARIZATION_VELOCITY: f64 = 1e-2;

/// The SCKF row's constructor.
pub fn build(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    let o = input.options;
    if !(o.plant_noise >= 0.0 && o.plant_noise.is_finite()) {
        return Err(format!(
            "the plant noise must be finite and >= 0, got {}",
            o.plant_noise
        ));
    }
    if !(o.initial_covariance > 0.0 && o.initial_covariance.is_finite()) {
        return Err(format!(
            "the initial covariance must be finite and > 0, got {}",
            o.initial_covariance
        ));
    }
    let mut model = SckfModel::new(
        LinkageAt::new(input.linkage.clone(), input.sensors.clone()),
        input.initial,
        input.dt,
    );
    let (n, g) = (model.n, model.g);
    let mut x0 = vec![0.0; 2 * n];
    x0[..n].copy_from_slice(&input.initial.q);
    x0[n..].copy_from_slice(&input.initial.qd);
    model.report_at(&x0)?;
    // P0 = J (p0 I) J^T: the DOFs' initial variance carried to every
    // coordinate along the constraint manifold; then the regularization and
    // the dependent positions' own p0 off it (the module's doc, "Initial
    // covariance").
    let mut p0 = DMatrix::zeros(2 * n, 2 * n);
    let j = &model.tangent_map;
    for col in 0..2 * g {
        for r in 0..2 * n {
            for c in 0..2 * n {
                p0[(r, c)] += o.initial_covariance * j[(r, col)] * j[(c, col)];
            }
        }
    }
    model.regularize(&mut p0);
    for i in 0..model.nd {
        p0[(i, i)] += o.initial_covariance;
    }
    let mut q = DMatrix::zeros(2 * n, 2 * n);
    model.plant_noise_into(o.plant_noise, &mut q);
    let filter = ExtendedFilter::new(model, x0, p0, q, Some(SmoothConstraints::default()))?;
    Ok(Box::new(Sckf {
        filter,
        sigma2: vec![o.plant_noise; g],
        ones: vec![1.0; 3 * g],
        residual: ConstraintResidual::default(),
        x: vec![0.0; 2 * n],
    }))
}

/// The linkage as a total-state model on `[q; qd]`.
#[derive(Debug, Clone)]
pub struct SckfModel {
    at: LinkageAt,
    n: usize,
    nd: usize,
    g: usize,
    dt: f64,
    /// The projection of the last state given (consistent motion).
    projection: MotionState,
    /// `R` at `projection`.
    r: DMatrix<f64>,
    /// `J = d(q, qd)/d(z, zd) = [R, 0; dR[.] zd, R]` (2n x 2g) at the last
    /// report's projection: the directions in which `[q; qd]` can move
    /// and stay on both the position and the velocity constraints.
    tangent_map: DMatrix<f64>,
    /// The state `projection` was computed from.
    projected_at: Vec<f64>,
    unit: Vec<f64>,
    nothing: Vec<f64>,
    motion_change: MotionState,
    /// The reported motion: the estimate's `q`, `qd`, the projection's
    /// `qdd`.
    report: MotionState,
    /// The state at which the readings are taken (`h(x-)`).
    at_reading: MotionState,
    tangent: MotionState,
    column: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    z: Vec<f64>,
    zd: Vec<f64>,
    reads_accelerations: bool,
    /// Per column of `H` (2n): whether a reading can depend on it. A
    /// dependent coordinate no sensor reads has a zero column, structurally
    /// (probed once at generic states: `reading_columns`); its tangent is
    /// not evaluated each step. The DOFs' columns are always evaluated.
    reads_column: Vec<bool>,
}

/// Which columns of `H = dh/d(q, qd)` can be nonzero: a column is zero if
/// the readings' tangent along it is exactly zero at two generic states
/// (no consistent motion: the tangent is a formula in the points a sensor
/// reads, so an exact zero there is a coordinate it does not read). The
/// DOFs' columns count as read (an accelerometer's reaches every
/// coordinate through the dynamics).
fn reading_columns(at: &LinkageAt, n: usize, nd: usize) -> Vec<bool> {
    let m = at.sensors.len();
    let mut reads = vec![false; 2 * n];
    let (mut s, mut ds) = (MotionState::zeros(n), MotionState::zeros(n));
    let mut out = vec![0.0; m];
    for probe in 0..2 {
        let c = 1.0 + probe as f64;
        for i in 0..n {
            let x = i as f64;
            s.q[i] = 0.37 * c + 0.61 * x + 0.013 * x * x;
            s.qd[i] = -0.29 * c + 0.43 * x - 0.017 * x * x;
            s.qdd[i] = 0.53 * c - 0.31 * x + 0.011 * x * x;
        }
        for (k, read) in reads.iter_mut().enumerate() {
            let dof = (nd..n).contains(&k) || k >= n + nd;
            if dof {
                *read = true;
                continue;
            }
            ds.q.fill(0.0);
            ds.qd.fill(0.0);
            ds.qdd.fill(0.0);
            if k < n {
                ds.q[k] = 1.0;
            } else {
                ds.qd[k - n] = 1.0;
            }
            at.reading_tangent(&s, &ds, &mut out);
            *read |= out.iter().any(|v| *v != 0.0);
        }
    }
    reads
}

impl SckfModel {
    /// The model of `at` from the consistent motion `initial`, stepping by `dt`.
    pub fn new(at: LinkageAt, initial: &MotionState, dt: f64) -> Self {
        let l = &at.linkage;
        let (n, nd, g, m) = (l.n(), l.n_dependent(), l.g(), at.sensors.len());
        Self {
            n,
            nd,
            g,
            dt,
            projection: initial.clone(),
            r: DMatrix::zeros(n, g),
            tangent_map: DMatrix::zeros(2 * n, 2 * g),
            projected_at: vec![f64::NAN; 2 * n],
            unit: vec![0.0; g],
            nothing: vec![0.0; g],
            motion_change: MotionState::zeros(n),
            report: initial.clone(),
            at_reading: initial.clone(),
            tangent: MotionState::zeros(n),
            column: vec![0.0; m],
            a: DMatrix::zeros(g, g),
            b: DMatrix::zeros(g, g),
            z: vec![0.0; g],
            zd: vec![0.0; g],
            reads_accelerations: at.sensors.derivative_order() == 2,
            reads_column: reading_columns(&at, n, nd),
            at,
        }
    }

    /// The consistent motion with the DOF coordinates of `x` (its dependent
    /// positions the position problem's starting point), and `R` there.
    fn project(&mut self, x: &[f64]) -> Result<(), String> {
        let (n, nd) = (self.n, self.nd);
        self.projected_at.copy_from_slice(x);
        self.projection.q.copy_from_slice(&x[..n]);
        self.z.copy_from_slice(&x[nd..n]);
        self.zd.copy_from_slice(&x[n + nd..]);
        self.at.complete(&self.z, &self.zd, &mut self.projection)?;
        self.r.copy_from(self.at.velocity_matrix());
        Ok(())
    }

    /// The reported motion at `x`: its `q`, `qd`, the dynamics' `qdd` at
    /// its projection (and `R` there, for the next step's plant noise).
    fn report_at(&mut self, x: &[f64]) -> Result<(), String> {
        let n = self.n;
        self.project(x)?;
        self.report.q.copy_from_slice(&x[..n]);
        self.report.qd.copy_from_slice(&x[n..]);
        self.report.qdd.copy_from_slice(&self.projection.qdd);
        self.tangent_map_at_projection();
        Ok(())
    }

    /// `J` at the projection (the kinematics are factored there by
    /// [`SckfModel::project`]): column `j` the motion's change along
    /// `dz = e_j`, column `g + j` along `dzd = e_j`.
    fn tangent_map_at_projection(&mut self) {
        let (n, g) = (self.n, self.g);
        for j in 0..2 * g {
            self.unit.fill(0.0);
            self.unit[j % g] = 1.0;
            let (dz, dzd) = if j < g {
                (&self.unit, &self.nothing)
            } else {
                (&self.nothing, &self.unit)
            };
            self.at
                .motion_tangent(&self.projection, dz, dzd, &mut self.motion_change);
            for i in 0..n {
                self.tangent_map[(i, j)] = self.motion_change.q[i];
                self.tangent_map[(n + i, j)] = self.motion_change.qd[i];
            }
        }
    }

    /// Adds the regularization to the dependent coordinates' diagonal.
    fn regularize(&self, p: &mut DMatrix<f64>) {
        for i in 0..self.nd {
            p[(i, i)] += REGULARIZATION_POSITION;
            p[(self.n + i, self.n + i)] += REGULARIZATION_VELOCITY;
        }
    }

    /// `Q = J Qz J^T` from the Van Loan blocks of `sigma2` per DOF
    /// (`Qz` on `(z_j, zd_j)`: `sigma2 [dt^3/3, dt^2/2; dt^2/2, dt]`), plus
    /// the regularization.
    fn plant_noise_into(&self, sigma2: f64, q: &mut DMatrix<f64>) {
        let (n, g, dt) = (self.n, self.g, self.dt);
        let (qzz, qzzd, qzdzd) = (
            sigma2 * dt * dt * dt / 3.0,
            sigma2 * dt * dt / 2.0,
            sigma2 * dt,
        );
        let j = &self.tangent_map;
        q.fill(0.0);
        // Q is symmetric: its lower triangle, mirrored (half the work; the
        // upper triangle's products associated the other way round, so it
        // differed from the lower one in the last bits).
        let (l, js, qs) = (2 * n, j.as_slice(), q.as_mut_slice());
        for k in 0..g {
            let (pk, vk) = (&js[k * l..(k + 1) * l], &js[(g + k) * l..(g + k + 1) * l]);
            for c in 0..l {
                let (pc, vc) = (pk[c], vk[c]);
                let column = &mut qs[c * l + c..(c + 1) * l];
                for ((o, &pr), &vr) in column.iter_mut().zip(&pk[c..]).zip(&vk[c..]) {
                    *o += qzz * pr * pc + qzzd * (pr * vc + vr * pc) + qzdzd * vr * vc;
                }
            }
        }
        for c in 0..l {
            for r in c + 1..l {
                qs[r * l + c] = qs[c * l + r];
            }
        }
        self.regularize(q);
    }

    /// The reported motion.
    pub fn state(&self) -> &MotionState {
        &self.report
    }
}

impl DiscreteModel for SckfModel {
    fn state_len(&self) -> usize {
        2 * self.n
    }

    fn reading_len(&self) -> usize {
        self.at.sensors.len()
    }

    fn reading_std(&self) -> &[f64] {
        &self.at.sensors.stds
    }

    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let (n, dt) = (self.n, self.dt);
        // The step starts where the last one reported: its projection (and
        // qdd) is already there. A new one would agree to the position
        // problem's tolerance only (its chord steps reuse the last
        // factorization), and costs a third of the model's work a step.
        if self.projected_at != x {
            self.project(x)?;
        }
        for i in 0..n {
            x[i] += dt * x[n + i];
            x[n + i] += dt * self.projection.qdd[i];
        }
        // F is constant: written once (the filter keeps its matrix).
        if f[(2 * n - 1, 2 * n - 1)] != 1.0 {
            f.as_mut_slice().fill(0.0);
            for i in 0..2 * n {
                f[(i, i)] = 1.0;
            }
            for i in 0..n {
                f[(i, n + i)] = dt;
            }
        }
        Ok(())
    }

    /// With `F = [I, dt I; 0, I]` and `P = [A, B; B^T, C]`:
    /// `F P F^T = [A + dt (B + B^T) + dt^2 C, B + dt C; B^T + dt C, C]`.
    fn propagate_covariance(&self, p: &mut DMatrix<f64>) -> bool {
        let (n, dt) = (self.n, self.dt);
        for j in 0..n {
            for i in 0..n {
                p[(i, j)] += dt * (p[(i, n + j)] + p[(n + i, j)]) + dt * dt * p[(n + i, n + j)];
            }
        }
        for j in 0..n {
            for i in 0..n {
                let c = dt * p[(n + i, n + j)];
                p[(i, n + j)] += c;
                p[(n + j, i)] += c;
            }
        }
        true
    }

    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let (n, nd, g) = (self.n, self.nd, self.g);
        self.project(x)?;
        self.at_reading.q.copy_from_slice(&x[..n]);
        self.at_reading.qd.copy_from_slice(&x[n..]);
        self.at_reading.qdd.copy_from_slice(&self.projection.qdd);
        self.at.readings(&self.at_reading, y);
        if self.reads_accelerations {
            self.at
                .jacobians(&self.projection, &mut self.a, &mut self.b)?;
        }
        for k in 0..2 * n {
            if !self.reads_column[k] {
                // No reading depends on it: the tangent would be zero (a
                // zero of either sign, which adds nothing to `P H^T` or
                // `H P H^T`).
                for i in 0..self.column.len() {
                    h[(i, k)] = 0.0;
                }
                continue;
            }
            self.tangent.q.fill(0.0);
            self.tangent.qd.fill(0.0);
            self.tangent.qdd.fill(0.0);
            if k < n {
                self.tangent.q[k] = 1.0;
            } else {
                self.tangent.qd[k - n] = 1.0;
            }
            if self.reads_accelerations {
                // dzdd = A dz (k a DOF position) or B dzd (a DOF velocity).
                let dof = if (nd..n).contains(&k) {
                    Some((&self.a, k - nd))
                } else if k >= n + nd {
                    Some((&self.b, k - n - nd))
                } else {
                    None
                };
                if let Some((m, j)) = dof {
                    for i in 0..n {
                        self.tangent.qdd[i] = (0..g).map(|l| self.r[(i, l)] * m[(l, j)]).sum();
                    }
                }
            }
            self.at
                .reading_tangent(&self.at_reading, &self.tangent, &mut self.column);
            for (i, v) in self.column.iter().enumerate() {
                h[(i, k)] = *v;
            }
        }
        Ok(())
    }

    fn constraint_len(&self) -> usize {
        2 * self.nd
    }

    fn constraints(
        &mut self,
        x: &[f64],
        c: &mut [f64],
        cj: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        let (n, nd) = (self.n, self.nd);
        let (q, qd) = (&x[..n], &x[n..]);
        // `LinkageAt::constraints` and `constraint_jacobian` each compute
        // `Phi_q` at `q`; `C`'s first block is `Phi_q`, so `Phi_q qd` is
        // taken from it (the same products, summed in the same order).
        Kinematics::constraints(&self.at.linkage, q, &mut c[..nd]);
        self.at.constraint_jacobian(q, qd, cj);
        for r in 0..nd {
            c[nd + r] = (0..n).map(|k| cj[(r, k)] * qd[k]).sum();
        }
        Ok(())
    }
}

/// The SCKF as an [`Estimator`].
#[derive(Debug, Clone)]
pub struct Sckf {
    filter: ExtendedFilter<SckfModel>,
    sigma2: Vec<f64>,
    ones: Vec<f64>,
    residual: ConstraintResidual,
    /// The state after the step (a copy, so the model can read it).
    x: Vec<f64>,
}

impl Sckf {
    /// The filter (its state `[q; qd]`, covariance, model).
    pub fn filter(&self) -> &ExtendedFilter<SckfModel> {
        &self.filter
    }
}

impl Estimator for Sckf {
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        // Q with R at the current estimate (the last report's projection).
        let mut q = std::mem::take(self.filter.plant_noise_mut());
        self.filter.model.plant_noise_into(self.sigma2[0], &mut q);
        *self.filter.plant_noise_mut() = q;
        self.filter.step(reading)?;
        self.x.copy_from_slice(self.filter.state());
        // The passes evaluated c at the final state last.
        let (c, nd) = (self.filter.constraint_values(), self.filter.model.nd);
        let max = |c: &[f64]| c.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let rms = |c: &[f64]| (c.iter().map(|v| v * v).sum::<f64>() / c.len() as f64).sqrt();
        self.residual = ConstraintResidual {
            position: max(&c[..nd]),
            velocity: max(&c[nd..]),
            position_rms: rms(&c[..nd]),
            velocity_rms: rms(&c[nd..]),
        };
        self.filter.model.report_at(&self.x)
    }

    fn state(&self) -> &MotionState {
        self.filter.model.state()
    }

    fn force(&self) -> Option<&[f64]> {
        None
    }

    fn innovation(&self) -> &[f64] {
        self.filter.innovation()
    }

    fn plant_noise(&self) -> &[f64] {
        &self.sigma2
    }

    fn weights(&self) -> &[f64] {
        &self.ones
    }

    fn covariance_diagonal(&self, out: &mut [f64]) {
        let m = &self.filter.model;
        let (n, nd, g) = (m.n, m.nd, m.g);
        let p = self.filter.covariance();
        for (i, o) in out.iter_mut().enumerate() {
            *o = if i < g {
                p[(nd + i, nd + i)]
            } else if i < 2 * g {
                let j = n + nd + i - g;
                p[(j, j)]
            } else {
                f64::NAN
            };
        }
    }

    fn constraint_residual(&self) -> Option<ConstraintResidual> {
        Some(self.residual)
    }

    /// The readings' correction's, before the constraint passes.
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.filter.innovation_statistics()
    }

    /// The DOFs' entries of `[q; qd]`: the independent coordinates, last
    /// of `q` and of `qd`.
    fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        let m = &self.filter.model;
        let (n, nd, g) = (m.n, m.nd, m.g);
        let p = self.filter.covariance();
        let index = |i: usize| if i < g { nd + i } else { n + nd + i - g };
        for j in 0..2 * g {
            for i in 0..2 * g {
                out[(i, j)] = p[(index(i), index(j))];
            }
        }
        2 * g
    }

    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
