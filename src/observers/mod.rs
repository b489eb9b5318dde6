//! The multibody observers: every method that estimates a linkage's motion
//! from its sensors, behind one interface.
//!
//! - [`Estimator`]: what the experiment reads of a running observer,
//!   whatever its filter: one step on a reading, the estimated motion of
//!   every coordinate, the force where the method estimates it, the
//!   innovation, the plant noise, the covariance. Object-safe: a method
//!   picked by name is one type, `Box<dyn Estimator>`.
//! - [`methods`]: the table [`METHODS`], one row per method with its
//!   constructor, read by the CLI, the wasm API, the page and the docs;
//!   [`Method`], the handle of a row.
//! - [`options`]: what a constructor receives, [`ObserverOptions`]: the
//!   plant noise, `P0` and its family's own options ([`OwnOptions`]).
//! - [`tuned`]: the methods' values tuned per preset, keyed by [`Method`].
//! - One file per family of methods: [`error_state`] (errorEKF,
//!   AerrorEKF, AerrorEKF_SH and the augmented shaping filters, on
//!   `filter::KalmanFilter`), [`force_free`] (errorEKF_CF, errorEKF_EJ),
//!   [`dekf`] (DEKF, on `filter::ExtendedFilter`), [`ukf`] (UKF, on
//!   `filter::UnscentedFilter`), [`cekf`] (CEKF, CEKF_TR, on
//!   `filter::ContinuousFilter`).
//!
//! Adding a method is one file (its filter on the linkage) and one row of
//! [`METHODS`] with its [`Method`] variant, and its tuned values in
//! [`tuned`] (docs/ALGORITHMS.md, "The observer family"); the test
//! `methods::tests::a_new_method_is_one_row_and_its_tuned_values` lists
//! the places.

pub mod cekf;
pub mod dekf;
pub mod error_state;
pub mod force_free;
pub mod methods;
pub mod options;
pub mod sckf;
pub mod tuned;
pub mod ukf;

use crate::error::{Error, Result};
use crate::model::linkage::{Linkage, MotionState};
use crate::model::sensors::SensorSet;
use nalgebra::DMatrix;

pub use methods::{Method, MethodSpec, PlantNoiseMeaning, ShapingAddOn, METHODS, PAPER_METHODS};
pub use options::{ErrorStateOptions, ObserverOptions, OptionsKind, OwnOptions};

/// What any observer gives the experiment, step by step.
///
/// States are reported in the linkage's natural coordinates, consistent
/// with its constraints as far as the filter makes them so (SCKF reports
/// what its constraint passes leave, [`Estimator::constraint_residual`]).
pub trait Estimator: Send {
    /// One step of `dt`: predict, then correct with `reading` if there is
    /// one (NaN for a sensor without a reading). Errors are messages; the
    /// [`Observer`] adds the method and the time.
    fn step(&mut self, reading: Option<&[f64]>) -> std::result::Result<(), String>;
    /// The estimated motion of every coordinate (positions, velocities,
    /// accelerations).
    fn state(&self) -> &MotionState;
    /// The estimated force at the DOFs (N m), or `None` when the method
    /// does not estimate it.
    fn force(&self) -> Option<&[f64]>;
    /// The last innovation `o - h` (one per reading).
    fn innovation(&self) -> &[f64];
    /// The plant noise in force, per DOF (its meaning is the method's: see
    /// [`MethodSpec::plant_noise`]).
    fn plant_noise(&self) -> &[f64];
    /// The shaping weights psi, 3g (position, velocity, acceleration
    /// blocks); ones for a method without shaping.
    fn weights(&self) -> &[f64];
    /// The diagonal of the covariance on the blocks position, velocity,
    /// acceleration of the DOFs (3g entries of `out`); NaN on a block the
    /// filter has no state for.
    fn covariance_diagonal(&self, out: &mut [f64]);
    /// The constraints' residual after the last correction, for the
    /// methods that enforce them as measurements (SCKF); `None` for the
    /// methods whose states are on the constraints by construction.
    fn constraint_residual(&self) -> Option<ConstraintResidual> {
        None
    }
    /// Keeps what the fixed-interval smoother needs over the next `steps`
    /// steps (docs/ALGORITHMS.md, "The fixed-interval smoother"); called
    /// before the first step. An error for a method without a smoother
    /// (the default; [`MethodSpec::smoother`] says which have one).
    fn keep_for_smoothing(&mut self, _steps: usize) -> std::result::Result<(), String> {
        Err("this method has no smoother".into())
    }
    /// The backward pass over the kept steps: `visit` receives each step's
    /// smoothed estimate, from the last step down to step 0. It ends the
    /// observer's use: its state is left at step 0's smoothed one.
    fn smooth(&mut self, _visit: &mut SmoothedVisit) -> std::result::Result<(), String> {
        Err("this method has no smoother".into())
    }
    /// What the last correction's innovation says of the filter's own
    /// innovation covariance `S` (docs/ALGORITHMS.md, "Consistency: NEES
    /// and NIS"): `None` before the first correction, after a step without
    /// readings, or for a method that does not form `S`.
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        None
    }
    /// The covariance of the DOFs' blocks the filter has, in the order
    /// position, velocity and, for a filter with acceleration states,
    /// acceleration, into the leading `d x d` of `out` (3g x 3g); returns
    /// `d` (2g or 3g), or 0 for a filter that does not give it (the
    /// default; then the run has no NEES).
    fn dof_covariance(&self, _out: &mut DMatrix<f64>) -> usize {
        0
    }
    fn clone_box(&self) -> Box<dyn Estimator>;
}

/// One correction's innovation `nu` (the readings that were applied) and
/// its predicted covariance `S`: the NIS sample, `ln det S` (together the
/// innovations' negative log-likelihood, `ln det S + nu^T S^-1 nu` up to a
/// constant) and the number of readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnovationStatistics {
    /// `nu^T S^-1 nu`.
    pub normalized: f64,
    /// `ln det S`.
    pub log_det: f64,
    /// The length of `nu`.
    pub dimension: usize,
}

/// What the smoother gives of step `k`: `visit(k, state, force, covariance)`,
/// the force `None` when the method does not estimate it, the covariance's
/// diagonal as [`Estimator::covariance_diagonal`]'s (3g).
pub type SmoothedVisit<'a> =
    dyn FnMut(usize, &MotionState, Option<&[f64]>, &[f64]) -> std::result::Result<(), String> + 'a;

/// What a constrained filter leaves of the constraints after a step: the
/// position constraints `Phi(q)` (m^2 for a bar, m for a DOF's angle) and
/// the velocity constraints `Phi_q q_dot`, their largest magnitude and
/// their RMS over the constraints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstraintResidual {
    /// `max |Phi(q)|`.
    pub position: f64,
    /// `max |Phi_q q_dot|`.
    pub velocity: f64,
    /// `sqrt(mean Phi(q)^2)`.
    pub position_rms: f64,
    /// `sqrt(mean (Phi_q q_dot)^2)`.
    pub velocity_rms: f64,
}

/// What a method's constructor receives: the model with errors, its
/// sensors, the consistent initial state, the step and the options.
#[derive(Debug, Clone, Copy)]
pub struct ObserverInput<'a> {
    pub linkage: &'a Linkage,
    pub sensors: &'a SensorSet,
    pub initial: &'a MotionState,
    /// s
    pub dt: f64,
    pub options: &'a ObserverOptions,
}

/// A running observer: a method's filter on a linkage, stepping by `dt`.
pub struct Observer {
    filter: Box<dyn Estimator>,
    dt: f64,
    time: f64,
}

impl Clone for Observer {
    fn clone(&self) -> Self {
        Self {
            filter: self.filter.clone_box(),
            dt: self.dt,
            time: self.time,
        }
    }
}

impl std::fmt::Debug for Observer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Observer")
            .field("dt", &self.dt)
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

impl Observer {
    /// The filter of `method` on `input` at time 0. A parameter the filter
    /// rejects is an error naming the method.
    pub fn new(method: Method, input: &ObserverInput) -> Result<Self> {
        let filter = (method.spec().build)(input)
            .map_err(|cause| Error::numerical(method.name(), 0.0, cause))?;
        Ok(Self::from_estimator(filter, input.dt))
    }

    /// An observer around any estimator (a filter built outside the table).
    pub fn from_estimator(filter: Box<dyn Estimator>, dt: f64) -> Self {
        Self {
            filter,
            dt,
            time: 0.0,
        }
    }

    /// One step: predict with the model, correct with `reading` (if any;
    /// NaN for a sensor without a reading). `context` names the method in
    /// errors.
    pub fn step(&mut self, reading: Option<&[f64]>, context: &str) -> Result<()> {
        let t = self.time + self.dt;
        self.filter
            .step(reading)
            .map_err(|cause| Error::numerical(context, t, cause))?;
        self.time = t;
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// The estimated motion of every coordinate.
    pub fn state(&self) -> &MotionState {
        self.filter.state()
    }

    /// The estimated force at the DOFs, `None` when not estimated.
    pub fn force(&self) -> Option<&[f64]> {
        self.filter.force()
    }

    /// The last innovation `o - h` (one per reading).
    pub fn innovation(&self) -> &[f64] {
        self.filter.innovation()
    }

    /// The last correction's NIS sample and `ln det S`
    /// ([`Estimator::innovation_statistics`]).
    pub fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        self.filter.innovation_statistics()
    }

    /// [`Estimator::dof_covariance`].
    pub fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        self.filter.dof_covariance(out)
    }

    /// The plant noise in force, per DOF.
    pub fn plant_noise(&self) -> &[f64] {
        self.filter.plant_noise()
    }

    /// The shaping weights (3g; ones without shaping).
    pub fn psi(&self) -> &[f64] {
        self.filter.weights()
    }

    /// The first `out.len()` (at most 3g) entries of the diagonal of the
    /// covariance on the DOFs' position, velocity, acceleration blocks.
    pub fn covariance_diagonal(&self, out: &mut [f64]) {
        self.filter.covariance_diagonal(out)
    }

    /// The constraints' residual after the last correction (SCKF).
    pub fn constraint_residual(&self) -> Option<ConstraintResidual> {
        self.filter.constraint_residual()
    }

    /// [`Estimator::keep_for_smoothing`]; `context` names the method in
    /// errors.
    pub fn keep_for_smoothing(&mut self, steps: usize, context: &str) -> Result<()> {
        self.filter
            .keep_for_smoothing(steps)
            .map_err(|cause| Error::numerical(context, self.time, cause))
    }

    /// [`Estimator::smooth`]; an error names the method and the step's
    /// time.
    pub fn smooth(&mut self, context: &str, visit: &mut SmoothedVisit) -> Result<()> {
        let mut at = self.time;
        let dt = self.dt;
        self.filter
            .smooth(&mut |k, s, f, c| {
                at = k as f64 * dt;
                visit(k, s, f, c)
            })
            .map_err(|cause| Error::numerical(format!("{context} (smoother)"), at, cause))
    }
}

/// The leading `d x d` block of `p` into `out` (a filter whose state
/// starts with the DOFs' `d / g` blocks in order); `d`.
pub(crate) fn leading_block(p: &DMatrix<f64>, d: usize, out: &mut DMatrix<f64>) -> usize {
    for j in 0..d {
        for i in 0..d {
            out[(i, j)] = p[(i, j)];
        }
    }
    d
}

/// The diagonal of `p` on its first `out.len()` entries (a filter whose
/// state is the DOFs' three blocks in order).
pub(crate) fn leading_diagonal(p: &DMatrix<f64>, out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = if i < p.nrows() { p[(i, i)] } else { f64::NAN };
    }
}
