//! Add-ons of the Kalman step: a [`Hook`] is called at fixed points of every
//! step (`kalman.rs`), and does nothing unless it says otherwise; `()` is
//! the hook of the plain errorEKF, `Option<H>` and pairs `(A, B)` compose
//! (in that order: `A` first).

use nalgebra::DMatrix;

/// What a correction computed, for the add-ons.
#[derive(Debug, Clone, Copy)]
pub struct Correction<'a> {
    /// Prior mean `x-` (n).
    pub x_prior: &'a [f64],
    /// The correction `K y` (n), so `x+ = x- + K y`.
    pub correction: &'a [f64],
    /// Posterior mean `x+` (n).
    pub x: &'a [f64],
    /// `F P+_prev F^T` (n x n), the propagated covariance before `Q`.
    pub propagated: &'a DMatrix<f64>,
    /// `P+` (n x n).
    pub p: &'a DMatrix<f64>,
    /// `K` (n x m).
    pub gain: &'a DMatrix<f64>,
    /// `H` (m x n; zero rows for sensors without a reading).
    pub h: &'a DMatrix<f64>,
    /// `S = H P- H^T + R` (m x m).
    pub s: &'a DMatrix<f64>,
    /// `y = o - h - H x-` (m; 0 where a sensor gave no reading).
    pub innovation: &'a [f64],
    /// Which sensors gave a reading (m).
    pub present: &'a [bool],
}

/// Behaviour added to [`super::KalmanFilter`] at fixed points of a step.
/// Every method has a no-op default.
pub trait Hook<M: ?Sized> {
    /// Before the prediction: may weight what the model carries over
    /// ([`super::ErrorStateModel::weight_carried`]) and set the plant noise
    /// (`Q`'s diagonal on the model's noise states).
    fn before_prediction(&mut self, _model: &mut M, _plant_noise: &mut [f64]) {}

    /// After the model wrote `F`, before `P- = F P F^T + Q`.
    fn transition(&mut self, _model: &mut M, _f: &mut DMatrix<f64>) {}

    /// After a correction with a reading, the correction absorbed into the
    /// model; may update the plant noise.
    fn after_correction(&mut self, _model: &mut M, _c: &Correction<'_>, _plant_noise: &mut [f64]) {}

    /// The shaping weights, one per entry of the error state, if this hook
    /// keeps some.
    fn weights(&self) -> Option<&[f64]> {
        None
    }
}

impl<M: ?Sized> Hook<M> for () {}

impl<M: ?Sized, H: Hook<M>> Hook<M> for Option<H> {
    fn before_prediction(&mut self, model: &mut M, plant_noise: &mut [f64]) {
        if let Some(h) = self {
            h.before_prediction(model, plant_noise);
        }
    }
    fn transition(&mut self, model: &mut M, f: &mut DMatrix<f64>) {
        if let Some(h) = self {
            h.transition(model, f);
        }
    }
    fn after_correction(&mut self, model: &mut M, c: &Correction<'_>, plant_noise: &mut [f64]) {
        if let Some(h) = self {
            h.after_correction(model, c, plant_noise);
        }
    }
    fn weights(&self) -> Option<&[f64]> {
        self.as_ref().and_then(|h| h.weights())
    }
}

impl<M: ?Sized, A: Hook<M>, B: Hook<M>> Hook<M> for (A, B) {
    fn before_prediction(&mut self, model: &mut M, plant_noise: &mut [f64]) {
        self.0.before_prediction(model, plant_noise);
        self.1.before_prediction(model, plant_noise);
    }
    fn transition(&mut self, model: &mut M, f: &mut DMatrix<f64>) {
        self.0.transition(model, f);
        self.1.transition(model, f);
    }
    fn after_correction(&mut self, model: &mut M, c: &Correction<'_>, plant_noise: &mut [f64]) {
        self.0.after_correction(model, c, plant_noise);
        self.1.after_correction(model, c, plant_noise);
    }
    fn weights(&self) -> Option<&[f64]> {
        self.0.weights().or_else(|| self.1.weights())
    }
}
