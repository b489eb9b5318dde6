//! The linkage with its sensors as the filter's model
//! ([`ErrorStateModel`]): the error state is `x = [dz, dzd, dzdd]` of the
//! model's DOFs (3g), the nominal state the corrected motion and the force
//! estimate `Qm` at the DOFs (docs/ALGORITHMS.md, "errorEKF with force estimation").
//!
//! Everything the step needs is evaluated here, on this model's own
//! workspaces, and named for the state it belongs to.

use super::linkage::{Dynamics, Linkage, MotionState};
use super::sensors::{MeasurementJacobian, SensorSet};
use crate::filter::ErrorStateModel;
use crate::linalg::Cholesky;
use nalgebra::DMatrix;
use std::ops::Range;

/// A linkage (the model with errors) and the sensors on it, observed.
#[derive(Debug, Clone)]
pub struct LinkageModel {
    linkage: Linkage,
    sensors: SensorSet,
    dt: f64,
    dy: Dynamics,
    hjac: MeasurementJacobian,
    /// Corrected state.
    state: MotionState,
    /// The prediction of the last step (before correction).
    predicted: MotionState,
    work: MotionState,
    /// Force estimate `Qm` at the DOFs (N m), carried from step to step.
    force: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    /// `R` at the prediction (n x g), from [`ErrorStateModel::observe`].
    r_predicted: DMatrix<f64>,
    /// `Mbar` at the corrected state, when `mbar_fresh` (set by `absorb`).
    mbar_state: DMatrix<f64>,
    mbar_fresh: bool,
    mbar_chol: Cholesky,
    column: Vec<f64>,
    zd: Vec<f64>,
}

impl LinkageModel {
    /// `linkage` starting from its consistent state `initial`, stepping by
    /// `dt` (s), with no force estimate.
    pub fn new(linkage: Linkage, sensors: SensorSet, initial: MotionState, dt: f64) -> Self {
        let (n, g, m) = (linkage.n(), linkage.g(), sensors.len());
        Self {
            dy: Dynamics::new(&linkage),
            hjac: MeasurementJacobian::new(&linkage, m),
            work: initial.clone(),
            predicted: initial.clone(),
            state: initial,
            force: vec![0.0; g],
            a: DMatrix::zeros(g, g),
            b: DMatrix::zeros(g, g),
            r_predicted: DMatrix::zeros(n, g),
            mbar_state: DMatrix::zeros(g, g),
            mbar_fresh: false,
            mbar_chol: Cholesky::new(g),
            column: vec![0.0; g],
            zd: vec![0.0; g],
            linkage,
            sensors,
            dt,
        }
    }

    /// The corrected state.
    pub fn state(&self) -> &MotionState {
        &self.state
    }

    /// The estimated force at the DOFs (N m): the carried correction `Qm`.
    pub fn force(&self) -> &[f64] {
        &self.force
    }

    pub fn linkage(&self) -> &Linkage {
        &self.linkage
    }

    pub fn sensors(&self) -> &SensorSet {
        &self.sensors
    }
}

impl ErrorStateModel for LinkageModel {
    fn state_len(&self) -> usize {
        3 * self.linkage.g()
    }

    fn reading_len(&self) -> usize {
        self.sensors.len()
    }

    /// The accelerations: the force enters as a random walk on them.
    fn noise_states(&self) -> Range<usize> {
        let g = self.linkage.g();
        2 * g..3 * g
    }

    fn reading_std(&self) -> &[f64] {
        &self.sensors.stds
    }

    /// Shaping (Eq. 20): only the fraction `psi_a` of the force carries over.
    fn weight_carried(&mut self, weights: &[f64]) {
        let g = self.linkage.g();
        for k in 0..g {
            self.force[k] *= weights[2 * g + k];
        }
    }

    /// The model's step from the corrected state with the carried force, and
    /// `F` of the error's discretized kinematics (Eq. 5) with `A = dzdd/dz`,
    /// `B = dzdd/dzd` at the corrected state.
    fn predict(&mut self, x_prior: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let l = &self.linkage;
        let (g, dt) = (l.g(), self.dt);
        x_prior.fill(0.0);
        self.dy.state_jacobians(
            l,
            &self.state,
            &self.force,
            &mut self.work,
            &mut self.a,
            &mut self.b,
        )?;
        self.dy
            .step(l, &self.state, &self.force, dt, &mut self.predicted)?;
        f.as_mut_slice().fill(0.0);
        for i in 0..f.nrows() {
            f[(i, i)] = 1.0;
        }
        let h2 = 0.5 * dt * dt;
        for i in 0..g {
            f[(i, g + i)] += dt;
            f[(i, 2 * g + i)] += h2;
            f[(g + i, 2 * g + i)] += dt;
            for j in 0..g {
                f[(i, j)] += h2 * self.a[(i, j)];
                f[(i, g + j)] += h2 * self.b[(i, j)];
                f[(g + i, j)] += dt * self.a[(i, j)];
                f[(g + i, g + j)] += dt * self.b[(i, j)];
            }
        }
        Ok(())
    }

    fn observe(&mut self, expected: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let l = &self.linkage;
        self.hjac
            .compute(&self.sensors, l, &mut self.dy, &self.predicted, h)?;
        self.r_predicted
            .as_mut_slice()
            .copy_from_slice(self.hjac.r().as_slice());
        self.sensors.measure(&self.predicted, expected);
        Ok(())
    }

    /// Positions to first order through `R` at the prediction, then back
    /// onto the constraints; velocities `zd- + dzd` through `R` at the
    /// corrected positions; the force correction `Mbar dzdd` (Eq. 13) and the
    /// accelerations `R (zdd- + dzdd) + Rdot zd` with `Mbar`, `R` at the
    /// corrected positions (docs/ALGORITHMS.md, "Absorbing the correction into the model").
    fn absorb(&mut self, x: &[f64]) -> Result<(), String> {
        let l = &self.linkage;
        let (nd, g) = (l.n_dependent(), l.g());
        for i in 0..l.n() {
            let mut dq = 0.0;
            for k in 0..g {
                dq += self.r_predicted[(i, k)] * x[k];
            }
            self.state.q[i] = self.predicted.q[i] + dq;
        }
        self.dy.kin.assemble(l, &mut self.state.q)?;
        for k in 0..g {
            self.zd[k] = self.predicted.qd[nd + k] + x[g + k];
        }
        // R and Mbar at the corrected positions; Rdot zd left in qdd.
        self.dy.kinematics_at(l, &self.zd, &mut self.state)?;
        let (r, mbar) = (&self.dy.r, &self.dy.mbar);
        self.mbar_state
            .as_mut_slice()
            .copy_from_slice(mbar.as_slice());
        self.mbar_fresh = true;
        for i in 0..g {
            for k in 0..g {
                self.force[i] += mbar[(i, k)] * x[2 * g + k];
            }
        }
        for i in 0..l.n() {
            for k in 0..g {
                self.state.qdd[i] += r[(i, k)] * (self.predicted.qdd[nd + k] + x[2 * g + k]);
            }
        }
        Ok(())
    }

    /// The prior mean is zero: the prediction becomes the state.
    fn skip_correction(&mut self, _x_prior: &[f64]) -> Result<(), String> {
        self.state.copy_from(&self.predicted);
        self.mbar_fresh = false;
        Ok(())
    }

    /// The positions of every coordinate, the DOFs' velocities and
    /// accelerations, the force `Qm`: `n + 3g`.
    fn nominal_len(&self) -> usize {
        self.linkage.n() + 3 * self.linkage.g()
    }

    fn save_nominal(&self, out: &mut [f64]) {
        let (n, nd, g) = (
            self.linkage.n(),
            self.linkage.n_dependent(),
            self.linkage.g(),
        );
        out[..n].copy_from_slice(&self.state.q);
        out[n..n + g].copy_from_slice(&self.state.qd[nd..]);
        out[n + g..n + 2 * g].copy_from_slice(&self.state.qdd[nd..]);
        out[n + 2 * g..].copy_from_slice(&self.force);
    }

    /// [`absorb`](ErrorStateModel::absorb) from `nominal` in place of the
    /// prediction, with `R` at its positions (docs/ALGORITHMS.md, "The
    /// fixed-interval smoother").
    fn compose(&mut self, nominal: &[f64], dx: &[f64]) -> Result<(), String> {
        let l = &self.linkage;
        let (n, nd, g) = (l.n(), l.n_dependent(), l.g());
        self.predicted.q.copy_from_slice(&nominal[..n]);
        self.predicted.qd[nd..].copy_from_slice(&nominal[n..n + g]);
        self.predicted.qdd[nd..].copy_from_slice(&nominal[n + g..n + 2 * g]);
        self.force.copy_from_slice(&nominal[n + 2 * g..]);
        self.dy.evaluate(l, &self.predicted.q)?;
        self.r_predicted
            .as_mut_slice()
            .copy_from_slice(self.dy.r.as_slice());
        self.absorb(dx)
    }

    /// A carried force `Qm_j` enters the accelerations through `Mbar^-1`
    /// at the corrected state: column `j` is `Mbar^-1 e_j Qm_j` on the
    /// acceleration block.
    fn carried_response(&mut self, out: &mut DMatrix<f64>) -> Result<bool, String> {
        let l = &self.linkage;
        let g = l.g();
        if !self.mbar_fresh {
            self.dy.evaluate(l, &self.state.q)?;
            self.mbar_state
                .as_mut_slice()
                .copy_from_slice(self.dy.mbar.as_slice());
            self.mbar_fresh = true;
        }
        self.mbar_chol
            .factor(&self.mbar_state)
            .map_err(|_| "the reduced mass matrix R^T M R is not positive definite".to_string())?;
        out.as_mut_slice().fill(0.0);
        for j in 0..g {
            self.column.fill(0.0);
            self.column[j] = 1.0;
            self.mbar_chol.solve_in_place(&mut self.column);
            for k in 0..g {
                out[(2 * g + k, j)] = self.column[k] * self.force[j];
            }
        }
        Ok(true)
    }
}
