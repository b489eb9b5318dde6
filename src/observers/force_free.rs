//! The error-state EKF before it estimated forces: errorEKF_CF (constant
//! transition) and errorEKF_EJ (transition from the exact Jacobians of the
//! dynamics); docs/ALGORITHMS.md, "errorEKF_CF and errorEKF_EJ".
//!
//! ```text
//! error state  x = [dz; dzd]  (2g); nominal state: the corrected motion
//! predict      nominal: one trapezoidal step of the dynamics (no force)
//!              F_CF = [I, dt I; 0, I]
//!              F_EJ = I + dt [0, I; A, B]   (A = dzdd/dz, B = dzdd/dzd
//!                                            at the corrected state)
//!              P- = F P F^T + Q_VL,  per DOF j: sigma2 [dt^3/3, dt^2/2;
//!                                                        dt^2/2, dt]
//! correct      H = [H_z + H_a A-, H_zd + H_a B-]: an accelerometer reads
//!              zdd(z, zd) of the dynamics, so its row moves with the
//!              positions and velocities through A-, B- at the prediction
//! absorb       q = q- + R dz back on the constraints, zd = zd- + dzd,
//!              accelerations from the dynamics at the corrected state
//! ```
//!
//! The Kalman step itself is `filter::KalmanFilter` (gain, Joseph form,
//! missing readings), with this model and no add-ons.

use super::{
    leading_block, leading_diagonal, Estimator, InnovationStatistics, ObserverInput, SmoothedVisit,
};
use crate::filter::van_loan::van_loan_block;
use crate::filter::{ErrorStateModel, KalmanFilter};
use crate::model::linkage::{Dynamics, Linkage, MotionState};
use crate::model::sensors::{MeasurementJacobian, SensorSet};
use nalgebra::DMatrix;
use std::ops::Range;

/// Which transition the error takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    /// `F = [I, dt I; 0, I]` (errorEKF_CF).
    Constant,
    /// `F = I + dt [0, I; A, B]` (errorEKF_EJ).
    ExactJacobians,
}

/// The errorEKF_CF row's constructor.
pub fn build_constant(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    build(input, Transition::Constant)
}

/// The errorEKF_EJ row's constructor.
pub fn build_exact(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    build(input, Transition::ExactJacobians)
}

fn build(input: &ObserverInput, transition: Transition) -> Result<Box<dyn Estimator>, String> {
    let model = ForceFreeModel::new(
        input.linkage.clone(),
        input.sensors.clone(),
        input.initial.clone(),
        input.dt,
        transition,
    );
    let n = model.state_len();
    let mut p0 = DMatrix::identity(n, n);
    p0 *= input.options.initial_covariance;
    let q = vec![input.options.plant_noise; model.noise_states().len()];
    Ok(Box::new(KalmanFilter::new(model, (), p0, q)))
}

/// The smoother record of errorEKF_CF and errorEKF_EJ: `x = [dz, dzd]`
/// and the nominal positions and DOF velocities.
pub fn smoother_size(n: usize, g: usize) -> (usize, usize) {
    (2 * g, n + g)
}

/// The linkage with its sensors as an error-state model without force
/// states.
#[derive(Debug, Clone)]
pub struct ForceFreeModel {
    linkage: Linkage,
    sensors: SensorSet,
    dt: f64,
    transition: Transition,
    dy: Dynamics,
    hjac: MeasurementJacobian,
    /// Corrected state.
    state: MotionState,
    /// The prediction of the last step.
    predicted: MotionState,
    /// No external force: the model's own dynamics.
    zeros: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    /// `H` on `[dz, dzd, dzdd]` (m x 3g).
    h3: DMatrix<f64>,
    /// `R` at the prediction (n x g).
    r_predicted: DMatrix<f64>,
    zd: Vec<f64>,
    /// Whether a sensor reads accelerations (then `H` needs `A-`, `B-`).
    reads_accelerations: bool,
    /// The weights reported (3g ones: no shaping).
    ones: Vec<f64>,
}

impl ForceFreeModel {
    /// `linkage` from its consistent state `initial`, stepping by `dt` (s).
    pub fn new(
        linkage: Linkage,
        sensors: SensorSet,
        initial: MotionState,
        dt: f64,
        transition: Transition,
    ) -> Self {
        let (n, g, m) = (linkage.n(), linkage.g(), sensors.len());
        Self {
            dy: Dynamics::new(&linkage),
            hjac: MeasurementJacobian::new(&linkage, m),
            predicted: initial.clone(),
            state: initial,
            zeros: vec![0.0; g],
            a: DMatrix::zeros(g, g),
            b: DMatrix::zeros(g, g),
            h3: DMatrix::zeros(m, 3 * g),
            r_predicted: DMatrix::zeros(n, g),
            zd: vec![0.0; g],
            reads_accelerations: sensors.derivative_order() == 2,
            ones: vec![1.0; 3 * g],
            linkage,
            sensors,
            dt,
            transition,
        }
    }

    /// The corrected state.
    pub fn state(&self) -> &MotionState {
        &self.state
    }
}

impl ErrorStateModel for ForceFreeModel {
    fn state_len(&self) -> usize {
        2 * self.linkage.g()
    }

    fn reading_len(&self) -> usize {
        self.sensors.len()
    }

    /// One plant-noise value per DOF (its white acceleration's intensity),
    /// entering at the velocities (and, through Van Loan, the positions).
    fn noise_states(&self) -> Range<usize> {
        let g = self.linkage.g();
        g..2 * g
    }

    /// Van Loan's exact discretization over `dt` of a white acceleration
    /// of intensity `sigma2` on each DOF's (z, zd).
    fn add_plant_noise(&self, plant_noise: &[f64], p: &mut DMatrix<f64>) {
        let (g, dt) = (self.linkage.g(), self.dt);
        for (j, &s) in plant_noise.iter().enumerate() {
            let [zz, zzd, zdzd] = van_loan_block(s, dt);
            p[(j, j)] += zz;
            p[(j, g + j)] += zzd;
            p[(g + j, j)] += zzd;
            p[(g + j, g + j)] += zdzd;
        }
    }

    fn reading_std(&self) -> &[f64] {
        &self.sensors.stds
    }

    fn predict(&mut self, x_prior: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let l = &self.linkage;
        let (g, dt) = (l.g(), self.dt);
        x_prior.fill(0.0);
        if self.transition == Transition::ExactJacobians {
            // The corrected state's accelerations are the dynamics' (`absorb`).
            self.dy.consistent_state_jacobians(
                l,
                &self.state,
                &self.zeros,
                &mut self.a,
                &mut self.b,
            )?;
        }
        self.dy
            .step(l, &self.state, &self.zeros, dt, &mut self.predicted)?;
        f.as_mut_slice().fill(0.0);
        for i in 0..2 * g {
            f[(i, i)] = 1.0;
        }
        for i in 0..g {
            f[(i, g + i)] = dt;
        }
        if self.transition == Transition::ExactJacobians {
            for i in 0..g {
                for j in 0..g {
                    f[(g + i, j)] += dt * self.a[(i, j)];
                    f[(g + i, g + j)] += dt * self.b[(i, j)];
                }
            }
        }
        Ok(())
    }

    fn observe(&mut self, expected: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let l = &self.linkage;
        let g = l.g();
        if self.reads_accelerations {
            // A-, B- at the prediction (the step's end: its accelerations
            // are the dynamics'), before H: both leave the dynamics'
            // evaluation at the predicted positions.
            self.dy.consistent_state_jacobians(
                l,
                &self.predicted,
                &self.zeros,
                &mut self.a,
                &mut self.b,
            )?;
        }
        self.hjac.compute(
            &self.sensors,
            l,
            &mut self.dy,
            &self.predicted,
            &mut self.h3,
        )?;
        self.r_predicted
            .as_mut_slice()
            .copy_from_slice(self.hjac.r().as_slice());
        for i in 0..self.sensors.len() {
            for j in 0..g {
                let (mut hz, mut hzd) = (self.h3[(i, j)], self.h3[(i, g + j)]);
                if self.reads_accelerations {
                    for k in 0..g {
                        hz += self.h3[(i, 2 * g + k)] * self.a[(k, j)];
                        hzd += self.h3[(i, 2 * g + k)] * self.b[(k, j)];
                    }
                }
                h[(i, j)] = hz;
                h[(i, g + j)] = hzd;
            }
        }
        self.sensors.measure(&self.predicted, expected);
        Ok(())
    }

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
        self.dy
            .accelerations(l, &self.zd, &self.zeros, &mut self.state)?;
        if self.reads_accelerations {
            // A-, B- of `observe` linearize the next step's dynamics here.
            self.dy
                .linearized_near(l, &self.state, &self.zeros, &self.a, &self.b);
        }
        Ok(())
    }

    fn skip_correction(&mut self, _x_prior: &[f64]) -> Result<(), String> {
        self.state.copy_from(&self.predicted);
        Ok(())
    }

    /// The positions of every coordinate and the DOFs' velocities: `n + g`.
    fn nominal_len(&self) -> usize {
        self.linkage.n() + self.linkage.g()
    }

    fn save_nominal(&self, out: &mut [f64]) {
        let (n, nd) = (self.linkage.n(), self.linkage.n_dependent());
        out[..n].copy_from_slice(&self.state.q);
        out[n..].copy_from_slice(&self.state.qd[nd..]);
    }

    /// [`absorb`](ErrorStateModel::absorb) from `nominal` in place of the
    /// prediction, with `R` at its positions.
    fn compose(&mut self, nominal: &[f64], dx: &[f64]) -> Result<(), String> {
        let l = &self.linkage;
        let (n, nd) = (l.n(), l.n_dependent());
        self.predicted.q.copy_from_slice(&nominal[..n]);
        self.predicted.qd[nd..].copy_from_slice(&nominal[n..]);
        self.dy.evaluate(l, &self.predicted.q)?;
        self.r_predicted
            .as_mut_slice()
            .copy_from_slice(self.dy.r.as_slice());
        self.absorb(dx)
    }
}

impl Estimator for KalmanFilter<ForceFreeModel, ()> {
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        KalmanFilter::step(self, reading)
    }
    fn state(&self) -> &MotionState {
        self.model.state()
    }
    fn force(&self) -> Option<&[f64]> {
        None
    }
    fn innovation(&self) -> &[f64] {
        KalmanFilter::innovation(self)
    }
    fn plant_noise(&self) -> &[f64] {
        KalmanFilter::plant_noise(self)
    }
    fn weights(&self) -> &[f64] {
        &self.model.ones
    }
    fn covariance_diagonal(&self, out: &mut [f64]) {
        leading_diagonal(KalmanFilter::covariance(self), out)
    }
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        KalmanFilter::innovation_statistics(self)
    }
    fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        leading_block(
            KalmanFilter::covariance(self),
            2 * self.model.linkage.g(),
            out,
        )
    }
    fn keep_for_smoothing(&mut self, steps: usize) -> Result<(), String> {
        KalmanFilter::keep_for_smoothing(self, steps)
    }
    fn smooth(&mut self, visit: &mut SmoothedVisit) -> Result<(), String> {
        let mut diagonal = vec![0.0; 3 * self.model.linkage.g()];
        KalmanFilter::smooth(self, &mut |k, model, ps| {
            leading_diagonal(ps, &mut diagonal);
            visit(k, model.state(), None, &diagonal)
        })
    }
    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
