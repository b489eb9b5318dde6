//! UKF: the scaled unscented Kalman filter on the total state `x = [z; zd]`
//! (docs/ALGORITHMS.md, "UKF"), on `filter::UnscentedFilter`.
//!
//! Each of the `4g + 1` sigma points is completed to a consistent motion
//! (the position and velocity problems, the dynamics' accelerations) and
//! propagated by one step of the core's trapezoidal integrator, the same
//! step the ground truth and the errorEKF take; its readings are taken at
//! the propagated motion (accelerometers with its own accelerations). No
//! Jacobians. Each point has its own `LinkageAt`, so the integrator's
//! history of one point never reaches another.

use super::{leading_block, leading_diagonal, Estimator, InnovationStatistics, ObserverInput};
use crate::filter::van_loan::van_loan;
use crate::filter::{UnscentedFilter, UnscentedModel};
use crate::model::at_state::LinkageAt;
use crate::model::linkage::MotionState;
use nalgebra::DMatrix;

/// The UKF row's constructor.
pub fn build(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    let l = input.linkage;
    let (g, nd) = (l.g(), l.n_dependent());
    let points = 4 * g + 1;
    let at = LinkageAt::new(l.clone(), input.sensors.clone());
    let model = UkfModel {
        points: vec![at.clone(); points],
        starts: vec![input.initial.clone(); points],
        ends: vec![input.initial.clone(); points],
        at,
        state: input.initial.clone(),
        dt: input.dt,
        plant_noise: vec![input.options.plant_noise; g],
        ones: vec![1.0; 3 * g],
    };
    let mut x0 = input.initial.q[nd..].to_vec();
    x0.extend_from_slice(&input.initial.qd[nd..]);
    let mut p0 = DMatrix::identity(2 * g, 2 * g);
    p0 *= input.options.initial_covariance;
    let q = van_loan(input.options.plant_noise, g, input.dt);
    let x = x0.clone();
    let filter = UnscentedFilter::new(model, x0, p0, q, input.options.unscented()?)?;
    Ok(Box::new(Ukf { filter, x }))
}

/// The linkage as the UKF's model.
#[derive(Debug, Clone)]
pub struct UkfModel {
    /// One evaluation workspace (and integrator history) per sigma point.
    points: Vec<LinkageAt>,
    starts: Vec<MotionState>,
    ends: Vec<MotionState>,
    /// The estimate's own workspace.
    at: LinkageAt,
    /// The consistent motion at the mean.
    state: MotionState,
    dt: f64,
    plant_noise: Vec<f64>,
    ones: Vec<f64>,
}

impl UkfModel {
    fn complete(&mut self, x: &[f64]) -> Result<(), String> {
        let g = self.at.g();
        self.at.complete(&x[..g], &x[g..], &mut self.state)
    }
}

impl UnscentedModel for UkfModel {
    fn state_len(&self) -> usize {
        2 * self.at.g()
    }

    fn reading_len(&self) -> usize {
        self.at.sensors.len()
    }

    fn reading_std(&self) -> &[f64] {
        &self.at.sensors.stds
    }

    /// The point completed from the estimate's dependent coordinates (a
    /// nearby start for the position problem), then one step.
    fn propagate(&mut self, point: usize, x: &mut [f64]) -> Result<(), String> {
        let g = self.at.g();
        let nd = self.at.linkage.n_dependent();
        let start = &mut self.starts[point];
        start.q.copy_from_slice(&self.state.q);
        let at = &mut self.points[point];
        at.complete(&x[..g], &x[g..], start)?;
        at.step(start, self.dt, &mut self.ends[point])?;
        let end = &self.ends[point];
        x[..g].copy_from_slice(&end.q[nd..]);
        x[g..].copy_from_slice(&end.qd[nd..]);
        Ok(())
    }

    fn measure(&mut self, point: usize, _x: &[f64], y: &mut [f64]) -> Result<(), String> {
        self.at.readings(&self.ends[point], y);
        Ok(())
    }

    fn absorb(&mut self, x: &mut [f64]) -> Result<(), String> {
        self.complete(x)
    }
}

/// The UKF with the motion at its mean kept consistent after every step.
#[derive(Debug, Clone)]
pub struct Ukf {
    filter: UnscentedFilter<UkfModel>,
    x: Vec<f64>,
}

impl Estimator for Ukf {
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        self.filter.step(reading)?;
        if reading.is_none() {
            // The filter absorbs only after a correction.
            self.x.copy_from_slice(self.filter.mean());
            self.filter.model.complete(&self.x)?;
        }
        Ok(())
    }
    fn state(&self) -> &MotionState {
        &self.filter.model.state
    }
    fn force(&self) -> Option<&[f64]> {
        None
    }
    fn innovation(&self) -> &[f64] {
        self.filter.innovation()
    }
    fn plant_noise(&self) -> &[f64] {
        &self.filter.model.plant_noise
    }
    fn weights(&self) -> &[f64] {
        &self.filter.model.ones
    }
    fn covariance_diagonal(&self, out: &mut [f64]) {
        leading_diagonal(self.filter.covariance(), out)
    }
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.filter.innovation_statistics()
    }
    fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        leading_block(self.filter.covariance(), self.x.len(), out)
    }
    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
