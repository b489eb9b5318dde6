//! DEKF: the classic discrete EKF on the total state of the independent
//! coordinates (docs/ALGORITHMS.md, "DEKF").
//!
//! ```text
//! x  = [z; zd]  (2g), the dependent coordinates completed from it
//! x- = [z + dt zd; zd + dt zdd(z, zd)]          (forward Euler)
//! F  = [I, dt I; dt A, I + dt B]                 (A, B exact, at x)
//! P- = F P F^T + Q_VL,  per DOF j: sigma2 [dt^3/3, dt^2/2; dt^2/2, dt]
//! H  = dh/d(z, zd) at x- (accelerometers through A-, B-)
//! x+ = x- + K (y - h(x-)),  Joseph form for P+
//! ```
//!
//! The Euler prediction is first order where the other observers take the
//! trapezoidal step of the core: at dt = 5 ms it is much less accurate,
//! which the comparison shows as it is. The Kalman step is
//! `filter::ExtendedFilter`.

use super::{leading_block, leading_diagonal, Estimator, InnovationStatistics, ObserverInput};
use crate::filter::van_loan::van_loan;
use crate::filter::{DiscreteModel, ExtendedFilter};
use crate::model::at_state::LinkageAt;
use crate::model::linkage::MotionState;
use nalgebra::DMatrix;

/// The DEKF row's constructor.
pub fn build(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    let l = input.linkage;
    let (g, nd) = (l.g(), l.n_dependent());
    let model = DekfModel {
        at: LinkageAt::new(l.clone(), input.sensors.clone()),
        state: input.initial.clone(),
        dt: input.dt,
        a: DMatrix::zeros(g, g),
        b: DMatrix::zeros(g, g),
        plant_noise: vec![input.options.plant_noise; g],
        ones: vec![1.0; 3 * g],
    };
    let mut x0 = input.initial.q[nd..].to_vec();
    x0.extend_from_slice(&input.initial.qd[nd..]);
    let mut p0 = DMatrix::identity(2 * g, 2 * g);
    p0 *= input.options.initial_covariance;
    let q = van_loan(input.options.plant_noise, g, input.dt);
    Ok(Box::new(ExtendedFilter::new(model, x0, p0, q, None)?))
}

/// The linkage as the DEKF's model: the estimate completed to every
/// coordinate.
#[derive(Debug, Clone)]
pub struct DekfModel {
    at: LinkageAt,
    /// The consistent motion at the filter's state (after a prediction:
    /// at `x-`; after a correction: at `x+`).
    state: MotionState,
    dt: f64,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    plant_noise: Vec<f64>,
    ones: Vec<f64>,
}

impl DekfModel {
    /// Completes `state` at `x = [z; zd]`.
    fn complete(&mut self, x: &[f64]) -> Result<(), String> {
        let g = self.at.g();
        self.at.complete(&x[..g], &x[g..], &mut self.state)
    }
}

impl DiscreteModel for DekfModel {
    fn state_len(&self) -> usize {
        2 * self.at.g()
    }

    fn reading_len(&self) -> usize {
        self.at.sensors.len()
    }

    fn reading_std(&self) -> &[f64] {
        &self.at.sensors.stds
    }

    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let (g, dt) = (self.at.g(), self.dt);
        let nd = self.at.linkage.n_dependent();
        self.at.jacobians(&self.state, &mut self.a, &mut self.b)?;
        f.as_mut_slice().fill(0.0);
        for i in 0..2 * g {
            f[(i, i)] = 1.0;
        }
        for i in 0..g {
            f[(i, g + i)] = dt;
            for j in 0..g {
                f[(g + i, j)] += dt * self.a[(i, j)];
                f[(g + i, g + j)] += dt * self.b[(i, j)];
            }
        }
        for i in 0..g {
            let zdd = self.state.qdd[nd + i];
            x[i] += dt * x[g + i];
            x[g + i] += dt * zdd;
        }
        self.complete(x)
    }

    fn measure(&mut self, _x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        self.at.readings(&self.state, y);
        self.at.reading_jacobian(&self.state, h)
    }

    fn absorb(&mut self, x: &mut [f64]) -> Result<(), String> {
        self.complete(x)
    }
}

impl Estimator for ExtendedFilter<DekfModel> {
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        ExtendedFilter::step(self, reading)
    }
    fn state(&self) -> &MotionState {
        &self.model.state
    }
    fn force(&self) -> Option<&[f64]> {
        None
    }
    fn innovation(&self) -> &[f64] {
        ExtendedFilter::innovation(self)
    }
    fn plant_noise(&self) -> &[f64] {
        &self.model.plant_noise
    }
    fn weights(&self) -> &[f64] {
        &self.model.ones
    }
    fn covariance_diagonal(&self, out: &mut [f64]) {
        leading_diagonal(ExtendedFilter::covariance(self), out)
    }
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        ExtendedFilter::innovation_statistics(self)
    }
    fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        leading_block(ExtendedFilter::covariance(self), 2 * self.model.at.g(), out)
    }
    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
