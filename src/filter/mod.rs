//! The filter, apart from the multibody model.
//!
//! - [`ErrorStateModel`]: what the Kalman step needs from a model — propagate
//!   one step and give the transition Jacobian `F`, the predicted readings
//!   and their Jacobian `H`, absorb a correction. The linkage with its
//!   sensors implements it once (`crate::model::observed`); a linear model in
//!   `tests/kalman.rs` implements it in a few lines.
//! - [`KalmanFilter`] (`kalman.rs`): the error-state Kalman step (prediction,
//!   gain, Joseph update, checks; docs/ALGORITHMS.md, "errorEKF with force estimation"), generic over
//!   the model and over its add-ons.
//! - [`Hook`] (`hooks.rs`): the add-ons, called at fixed points of the step,
//!   with a no-op `impl for ()`: the ML plant noise (`adaptation.rs`,
//!   AerrorEKF), the shaping weights psi (`shaping/`, AerrorEKF_SH, one file
//!   per rule), the augmented shaping filter of the earlier work
//!   (`augmented.rs`).
//!
//! - `extended.rs` (the total-state discrete EKF with the SCKF's
//!   constraint passes), `unscented.rs` (the scaled UKF; its sigma-point
//!   sums in `sigma_sums.rs`), `continuous/` (the continuous-time EKF,
//!   CEKF and CEKF_TR): the other observers' filters, each generic over
//!   its own small model trait.
//! - The pieces two or more filters share: `gain.rs` (the gain `K = C S^-1`
//!   row by row, errorEKF's and the UKF's), `innovation.rs` (the NIS sample
//!   and `ln det S` from the factor of `S`), `van_loan.rs` (the exact
//!   discretization of a white acceleration on `(z, zd)`).
//!
//! The multibody observers built from these pieces, and the table of
//! methods, are in `crate::observers`.

pub mod adaptation;
pub mod augmented;
pub mod continuous;
pub mod extended;
pub mod gain;
pub mod hooks;
pub mod innovation;
pub mod kalman;
pub(crate) mod names;
pub mod shaping;
mod sigma_sums;
pub mod smoother;
pub mod unscented;
pub mod van_loan;
pub mod window;

use nalgebra::DMatrix;
use std::ops::Range;

pub use continuous::{ContinuousFilter, ContinuousModel, CovarianceRule};
pub use extended::{ConstraintResidual, DiscreteModel, ExtendedFilter, SmoothConstraints};
pub use hooks::{Correction, Hook};
pub use kalman::KalmanFilter;
pub use shaping::{PsiRule, Shaping, ShapingRule, SHAPING_RULES};
pub use smoother::SmootherRecord;
pub use unscented::{UnscentedFilter, UnscentedModel, UnscentedParameters};

/// A model observed by an error-state Kalman filter.
///
/// The model carries the nominal state (for a linkage: the corrected motion
/// and the force estimate); the filter carries the covariance `P` of the
/// error `x` around it. A step is: [`predict`](Self::predict) (the model moves
/// to its prediction and gives `F` and the prior mean of `x`, zero for an
/// errorEKF whose error is absorbed after every correction), then either
/// [`observe`](Self::observe) + [`absorb`](Self::absorb) with a reading, or
/// [`skip_correction`](Self::skip_correction) without one. Errors are
/// messages; the filter adds the method and the time.
pub trait ErrorStateModel {
    /// Dimension `n` of the error state `x`.
    fn state_len(&self) -> usize;
    /// Number `m` of readings of a step.
    fn reading_len(&self) -> usize;
    /// The entries of `x` whose plant noise the filter carries (one value
    /// each in the plant-noise vector, which the add-ons adapt).
    fn noise_states(&self) -> Range<usize>;
    /// Adds the plant noise `Q` to the propagated covariance:
    /// `P- = F P F^T + Q`. The default puts `plant_noise` on the diagonal
    /// at [`noise_states`](Self::noise_states); a model whose noise has
    /// off-diagonal terms (the Van Loan blocks of a white acceleration
    /// noise on positions and velocities) writes its full matrix.
    fn add_plant_noise(&self, plant_noise: &[f64], p: &mut DMatrix<f64>) {
        for (i, q) in self.noise_states().zip(plant_noise) {
            p[(i, i)] += q;
        }
    }
    /// Standard deviations of the readings' noise (`m`), `R = diag(std^2)`.
    fn reading_std(&self) -> &[f64];
    /// Weights the part of the nominal state that carries over between
    /// steps (the force estimate), one weight per entry of `x`: called by a
    /// shaping add-on before the prediction. The default carries nothing.
    fn weight_carried(&mut self, _weights: &[f64]) {}
    /// How the error state's prediction responds to the carry weights:
    /// column `j` (one per noise state) is the change of the error state,
    /// before the transition, per unit of the weight of noise state `j`
    /// (a linkage: `Mbar^-1 e_j Qm_j` on the accelerations). `Ok(false)`
    /// when the model carries nothing (the default).
    fn carried_response(&mut self, _out: &mut DMatrix<f64>) -> Result<bool, String> {
        Ok(false)
    }
    /// Moves the model one step to its prediction; writes the prior mean of
    /// `x` (`n`) and `F` (`n x n`).
    fn predict(&mut self, x_prior: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String>;
    /// The predicted readings `h` (`m`) and `H = dh/dx` (`m x n`) at the
    /// prediction.
    fn observe(&mut self, expected: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String>;
    /// Takes the corrected mean `x+` (`n`) into the nominal state.
    fn absorb(&mut self, x: &[f64]) -> Result<(), String>;
    /// No reading this step: the prior (mean `x_prior` around the
    /// prediction) becomes the state.
    fn skip_correction(&mut self, x_prior: &[f64]) -> Result<(), String>;

    /// The mean of the error the model keeps after [`absorb`](Self::absorb)
    /// or [`skip_correction`](Self::skip_correction) (`n`): zero for a model
    /// that takes the whole correction into its nominal state (the
    /// default); the augmented model keeps its noise states'.
    fn retained_mean(&self, out: &mut [f64]) {
        out.fill(0.0);
    }

    /// How many values [`save_nominal`](Self::save_nominal) writes: the
    /// nominal state the smoother composes its estimate with
    /// (`smoother.rs`); 0, the default, for a model without a smoother.
    fn nominal_len(&self) -> usize {
        0
    }

    /// The nominal state after the last correction (`nominal_len` values).
    fn save_nominal(&self, _out: &mut [f64]) {}

    /// Sets the model's state to `nominal` (from
    /// [`save_nominal`](Self::save_nominal)) moved by the error `dx` (`n`),
    /// the move [`absorb`](Self::absorb) makes from a prediction. The
    /// smoother's last use of a model: its prediction is overwritten.
    fn compose(&mut self, _nominal: &[f64], _dx: &[f64]) -> Result<(), String> {
        Err("this model has no smoother".into())
    }
}
