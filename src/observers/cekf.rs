//! CEKF and CEKF_TR: the continuous-time EKF on `x = [z; zd]`, the first
//! multibody observer (Cuadrado, Dopico, Barreiro, Delgado, J. Mech. Sci.
//! Technol. 23, 2009); docs/ALGORITHMS.md, "CEKF and CEKF_TR". On
//! `filter::ContinuousFilter`:
//!
//! ```text
//! f(x) = [zd; zdd(z, zd)],   F = [0, I; A, B]   (A, B exact)
//! h(x), H = dh/d(z, zd)      (accelerometers through A, B)
//! Qc = per DOF [0, 0; 0, sigma2]   (a white acceleration of intensity sigma2)
//! Rc = diag(sensor variances)      (the literature's choice: an intensity
//!                                   taken equal to the variances, a tunable)
//! ```
//!
//! CEKF integrates `P` by forward Euler over the step, CEKF_TR by the
//! trapezoidal rule inside the state's Newton loop; the state, gain term
//! included, by the trapezoidal rule in both.

use super::{leading_diagonal, Estimator, ObserverInput};
use crate::filter::{ContinuousFilter, ContinuousModel, CovarianceRule};
use crate::model::at_state::LinkageAt;
use crate::model::linkage::MotionState;
use nalgebra::DMatrix;

/// The relative residual at which the state's Newton iterations stop.
const NEWTON_TOLERANCE: f64 = 1e-10;

/// The CEKF row's constructor (`P` by forward Euler).
pub fn build_euler(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    build(input, CovarianceRule::Euler)
}

/// The CEKF_TR row's constructor (`P` by the trapezoidal rule).
pub fn build_trapezoidal(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    build(input, CovarianceRule::Trapezoidal)
}

fn build(input: &ObserverInput, rule: CovarianceRule) -> Result<Box<dyn Estimator>, String> {
    let l = input.linkage;
    let (g, nd) = (l.g(), l.n_dependent());
    let mut x0 = input.initial.q[nd..].to_vec();
    x0.extend_from_slice(&input.initial.qd[nd..]);
    let model = CekfModel {
        at: LinkageAt::new(l.clone(), input.sensors.clone()),
        state: input.initial.clone(),
        completed_at: vec![f64::NAN; 2 * g],
        a: DMatrix::zeros(g, g),
        b: DMatrix::zeros(g, g),
        plant_noise: vec![input.options.plant_noise; g],
        ones: vec![1.0; 3 * g],
    };
    let mut p0 = DMatrix::identity(2 * g, 2 * g);
    p0 *= input.options.initial_covariance;
    let mut qc = DMatrix::zeros(2 * g, 2 * g);
    for j in 0..g {
        qc[(g + j, g + j)] = input.options.plant_noise;
    }
    let mut filter = ContinuousFilter::new(model, x0, p0, qc, input.dt, rule)?;
    // Each evaluation solves the position problem to its own tolerance
    // (1e-12 of the bars' squared lengths): the state's residual stalls
    // near 1e-12, so Newton stops at 1e-10.
    filter.set_newton(NEWTON_TOLERANCE, 50)?;
    Ok(Box::new(filter))
}

/// The linkage as the continuous filter's model.
#[derive(Debug, Clone)]
pub struct CekfModel {
    at: LinkageAt,
    /// The consistent motion at `completed_at`.
    state: MotionState,
    completed_at: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    plant_noise: Vec<f64>,
    ones: Vec<f64>,
}

impl CekfModel {
    /// `state` at `x`, solved again only when `x` changed (Newton evaluates
    /// `f` and `h` at the same iterate).
    fn complete(&mut self, x: &[f64]) -> Result<(), String> {
        if self
            .completed_at
            .iter()
            .zip(x)
            .all(|(a, b)| a.to_bits() == b.to_bits())
        {
            return Ok(());
        }
        let g = self.at.g();
        self.completed_at.fill(f64::NAN);
        self.at.complete(&x[..g], &x[g..], &mut self.state)?;
        self.completed_at.copy_from_slice(x);
        Ok(())
    }
}

impl ContinuousModel for CekfModel {
    fn state_len(&self) -> usize {
        2 * self.at.g()
    }

    fn reading_len(&self) -> usize {
        self.at.sensors.len()
    }

    fn reading_std(&self) -> &[f64] {
        &self.at.sensors.stds
    }

    fn derivative(
        &mut self,
        x: &[f64],
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        self.complete(x)?;
        let g = self.at.g();
        let nd = self.at.linkage.n_dependent();
        self.at.jacobians(&self.state, &mut self.a, &mut self.b)?;
        f[..g].copy_from_slice(&x[g..]);
        f[g..].copy_from_slice(&self.state.qdd[nd..]);
        jac.as_mut_slice().fill(0.0);
        for i in 0..g {
            jac[(i, g + i)] = 1.0;
            for j in 0..g {
                jac[(g + i, j)] = self.a[(i, j)];
                jac[(g + i, g + j)] = self.b[(i, j)];
            }
        }
        Ok(())
    }

    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        self.complete(x)?;
        self.at.readings(&self.state, y);
        self.at.reading_jacobian(&self.state, h)
    }

    fn absorb(&mut self, x: &mut [f64]) -> Result<(), String> {
        self.complete(x)
    }
}

impl Estimator for ContinuousFilter<CekfModel> {
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        ContinuousFilter::step(self, reading)
    }
    fn state(&self) -> &MotionState {
        &self.model.state
    }
    fn force(&self) -> Option<&[f64]> {
        None
    }
    fn innovation(&self) -> &[f64] {
        ContinuousFilter::innovation(self)
    }
    fn plant_noise(&self) -> &[f64] {
        &self.model.plant_noise
    }
    fn weights(&self) -> &[f64] {
        &self.model.ones
    }
    fn covariance_diagonal(&self, out: &mut [f64]) {
        leading_diagonal(ContinuousFilter::covariance(self), out)
    }
    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
