//! The errorEKF family on `filter::KalmanFilter`: errorEKF, AerrorEKF,
//! AerrorEKF_SH (the linkage as an error-state model with force states,
//! `model/observed.rs`, and the add-ons of its row) and the augmented
//! shaping filters (the same model wrapped with coloured-noise states,
//! `filter/augmented.rs`); docs/ALGORITHMS.md, "errorEKF with force
//! estimation".

use super::{
    leading_block, leading_diagonal, Estimator, InnovationStatistics, ObserverInput, SmoothedVisit,
};
use crate::filter::adaptation::MlPlantNoise;
use crate::filter::augmented::{AugmentedModel, AugmentedWeights};
use crate::filter::shaping::PsiShaping;
use crate::filter::{ErrorStateModel, Hook, KalmanFilter};
use crate::model::linkage::MotionState;
use crate::model::observed::LinkageModel;
use nalgebra::DMatrix;

/// The filter of an errorEKF-family row: the add-ons are its options'
/// ([`super::ErrorStateOptions`], set from the row by
/// `experiment::run::observer_options`).
pub fn build(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    let model = LinkageModel::new(
        input.linkage.clone(),
        input.sensors.clone(),
        input.initial.clone(),
        input.dt,
    );
    let options = input.options;
    let add_ons = options.error_state()?;
    let (n, m) = (model.state_len(), model.reading_len());
    Ok(match &add_ons.augmented {
        None => {
            let mut p0 = DMatrix::identity(n, n);
            p0 *= options.initial_covariance;
            let q = vec![options.plant_noise; model.noise_states().len()];
            let ml = add_ons
                .adaptation
                .map(|w| MlPlantNoise::new(model.noise_states(), w));
            let carried = model.noise_states().len();
            let sh = add_ons.shaping.map(|s| PsiShaping::new(s, n, carried, m));
            Box::new(KalmanFilter::new(model, (ml, sh), p0, q))
        }
        Some(aug) => {
            let model = AugmentedModel::new(model, aug);
            let p0 = model.initial_covariance(options.initial_covariance, aug);
            let q = aug.noise.clone();
            let ml = add_ons
                .adaptation
                .map(|w| MlPlantNoise::new(model.noise_states(), w));
            let weights = AugmentedWeights::new(aug, model.dofs());
            Box::new(KalmanFilter::new(model, (ml, weights), p0, q))
        }
    })
}

/// The errorEKF's smoother record: `x = [dz, dzd, dzdd]` and
/// `LinkageModel`'s nominal state (positions, DOF velocities,
/// accelerations, force).
pub fn smoother_size(n: usize, g: usize) -> (usize, usize) {
    (3 * g, n + 3 * g)
}

/// The augmented filters': twice the error state (the noise states).
pub fn augmented_smoother_size(n: usize, g: usize) -> (usize, usize) {
    (6 * g, n + 3 * g)
}

/// The linkage model a filter reports: its own, or the one inside an
/// augmented model.
pub trait Reported {
    fn reported(&self) -> &LinkageModel;
}

impl Reported for LinkageModel {
    fn reported(&self) -> &LinkageModel {
        self
    }
}

impl Reported for AugmentedModel<LinkageModel> {
    fn reported(&self) -> &LinkageModel {
        self.inner()
    }
}

impl<W, H> Estimator for KalmanFilter<W, H>
where
    W: ErrorStateModel + Reported + Clone + Send + 'static,
    H: Hook<W> + Clone + Send + 'static,
{
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        KalmanFilter::step(self, reading)
    }
    fn state(&self) -> &MotionState {
        self.model.reported().state()
    }
    fn force(&self) -> Option<&[f64]> {
        Some(self.model.reported().force())
    }
    fn innovation(&self) -> &[f64] {
        KalmanFilter::innovation(self)
    }
    fn plant_noise(&self) -> &[f64] {
        KalmanFilter::plant_noise(self)
    }
    fn weights(&self) -> &[f64] {
        KalmanFilter::weights(self)
    }
    fn covariance_diagonal(&self, out: &mut [f64]) {
        leading_diagonal(KalmanFilter::covariance(self), out)
    }
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        KalmanFilter::innovation_statistics(self)
    }
    /// `[dz, dzd, dzdd]` lead the error state (the augmented model's
    /// noise states follow).
    fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        let g = self.model.reported().linkage().g();
        leading_block(KalmanFilter::covariance(self), 3 * g, out)
    }
    fn keep_for_smoothing(&mut self, steps: usize) -> Result<(), String> {
        KalmanFilter::keep_for_smoothing(self, steps)
    }
    fn smooth(&mut self, visit: &mut SmoothedVisit) -> Result<(), String> {
        let mut diagonal = vec![0.0; 3 * self.model.reported().linkage().g()];
        KalmanFilter::smooth(self, &mut |k, model, ps| {
            leading_diagonal(ps, &mut diagonal);
            let m = model.reported();
            visit(k, m.state(), Some(m.force()), &diagonal)
        })
    }
    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
