//! AerrorEKF's add-on: the plant noise by maximum likelihood over a sliding
//! window of `N` corrections (docs/ALGORITHMS.md, "AerrorEKF"; paper Eq. 18):
//!
//! ```text
//! Sigma^P_i = | mean over the window of ( dx_i^2 + P+_ii - (F P+_prev F^T)_ii ) |
//! ```
//!
//! for every noise state `i` of the model (`dx = K y`, the correction), the
//! absolute value keeping the variance positive (docs/ALGORITHMS.md, "AerrorEKF").

use super::hooks::Correction;
use super::hooks::Hook;
use super::window::SlidingMean;
use super::ErrorStateModel;
use std::ops::Range;

/// The ML plant-noise estimate of the noise states `states`.
#[derive(Debug, Clone)]
pub struct MlPlantNoise {
    states: Range<usize>,
    window: SlidingMean,
    sample: Vec<f64>,
}

impl MlPlantNoise {
    /// A window of `window` corrections on the noise states `states`.
    pub fn new(states: Range<usize>, window: usize) -> Self {
        let len = states.len();
        Self {
            states,
            window: SlidingMean::new(len, window),
            sample: vec![0.0; len],
        }
    }
}

impl<M: ErrorStateModel + ?Sized> Hook<M> for MlPlantNoise {
    fn after_correction(&mut self, _model: &mut M, c: &Correction<'_>, plant_noise: &mut [f64]) {
        for (k, i) in self.states.clone().enumerate() {
            self.sample[k] = c.correction[i] * c.correction[i] + c.p[(i, i)] - c.propagated[(i, i)];
        }
        self.window.push(&self.sample);
        self.window.mean(plant_noise);
        for v in plant_noise {
            *v = v.abs();
        }
    }
}
