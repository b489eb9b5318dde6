//! The methods: one table, [`METHODS`], of a name, the add-ons and a
//! one-line description, read by the CLI, the wasm API (`presets()`), the
//! page and the docs. The paper's three methods are [`PAPER_METHODS`], the
//! subset used by `mbkf paper`, the default scenario and the fixtures: a new
//! method joins them only when it is added there too.
//!
//! [`Observer`] is what a method builds on a model: a [`KalmanFilter`] with
//! the method's hooks behind one object-safe interface.

use super::adaptation::MlPlantNoise;
use super::augmented::{AugmentedModel, AugmentedShaping, AugmentedWeights};
use super::kalman::KalmanFilter;
use super::shaping::{PsiShaping, Shaping};
use super::{ErrorStateModel, Hook};
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// How a method shapes the plant noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapingAddOn {
    None,
    /// The paper's shaping weights psi on the carried force
    /// (`filter/shaping/`, rule from `filter.shapingRule`).
    Weights,
    /// The earlier filter: the state augmented with coloured-noise states
    /// (`filter/augmented.rs`).
    Augmented,
}

/// One row of the methods table.
#[derive(Debug, PartialEq, Eq)]
pub struct MethodSpec {
    /// The paper's name, used in scenarios, tables and the API.
    pub name: &'static str,
    /// A short label for menus.
    pub label: &'static str,
    /// ML plant noise (Eq. 18).
    pub adaptation: bool,
    pub shaping: ShapingAddOn,
    /// One line for the docs, the CLI and the page.
    pub description: &'static str,
}

/// Every method.
pub const METHODS: &[MethodSpec] = &[
    MethodSpec {
        name: "errorEKF",
        label: "errorEKF (hand-tuned plant noise)",
        adaptation: false,
        shaping: ShapingAddOn::None,
        description: "error-state EKF with force estimation, constant hand-tuned plant noise",
    },
    MethodSpec {
        name: "AerrorEKF",
        label: "AerrorEKF (ML-adaptive plant noise)",
        adaptation: true,
        shaping: ShapingAddOn::None,
        description: "errorEKF with the plant noise estimated by maximum likelihood over N corrections",
    },
    MethodSpec {
        name: "AerrorEKF_SH",
        label: "AerrorEKF_SH (adaptive + shaping filter)",
        adaptation: true,
        shaping: ShapingAddOn::Weights,
        description: "AerrorEKF plus the paper's shaping filter: the carried force weighted by psi from the innovation's autocorrelation",
    },
    MethodSpec {
        name: "errorEKF_SHaug",
        label: "errorEKF_SHaug (augmented shaping filter)",
        adaptation: false,
        shaping: ShapingAddOn::Augmented,
        description: "the earlier shaping filter: state augmented with coloured-noise states, weights from the acceleration corrections' autocorrelation",
    },
    MethodSpec {
        name: "AerrorEKF_SHaug",
        label: "AerrorEKF_SHaug (adaptive + augmented shaping filter)",
        adaptation: true,
        shaping: ShapingAddOn::Augmented,
        description: "errorEKF_SHaug with the noise states' plant noise estimated by maximum likelihood",
    },
];

/// The paper's three methods, in its order.
pub const PAPER_METHODS: [Method; 3] =
    [Method::ERROR_EKF, Method::AERROR_EKF, Method::AERROR_EKF_SH];

/// A method: a handle to a row of [`METHODS`], by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Method(&'static str);

impl Method {
    pub const ERROR_EKF: Method = Method("errorEKF");
    pub const AERROR_EKF: Method = Method("AerrorEKF");
    pub const AERROR_EKF_SH: Method = Method("AerrorEKF_SH");

    /// Every method of the table, in its order.
    pub fn all() -> impl Iterator<Item = Method> {
        METHODS.iter().map(|m| Method(m.name))
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::all().find(|m| m.0 == name)
    }

    /// The method's name.
    pub fn name(self) -> &'static str {
        self.0
    }

    /// The method's row.
    pub fn spec(self) -> &'static MethodSpec {
        METHODS
            .iter()
            .find(|m| m.name == self.0)
            .expect("a Method is made from a row of METHODS")
    }

    /// Whether the plant noise is estimated by maximum likelihood.
    pub fn adapts(self) -> bool {
        self.spec().adaptation
    }

    /// Whether the scenario's `filter.shapingRule` moves its weights.
    pub fn uses_shaping_rule(self) -> bool {
        self.spec().shaping == ShapingAddOn::Weights
    }

    /// Whether one of the paper's three.
    pub fn in_paper(self) -> bool {
        PAPER_METHODS.contains(&self)
    }

    /// Every method's name, joined by ", " (for messages).
    pub fn names() -> String {
        Self::all().map(Method::name).collect::<Vec<_>>().join(", ")
    }
}

impl Serialize for Method {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        super::names::deserialize_name(d, Method::all().map(Method::name).collect()).map(Method)
    }
}

/// How an observer is configured: the method's add-ons with their
/// parameters (the scenario's `filter` fields; the window study varies them).
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverOptions {
    /// Initial (errorEKF: constant) plant-noise variance of every DOF's
    /// acceleration, `sigma_a` (rad^2/s^4).
    pub plant_noise: f64,
    /// Initial covariance `P0 = p0 I`.
    pub initial_covariance: f64,
    /// The ML window N, when the plant noise adapts.
    pub adaptation: Option<usize>,
    /// The shaping weights psi (AerrorEKF_SH).
    pub shaping: Option<Shaping>,
    /// The augmented shaping filter (…_SHaug).
    pub augmented: Option<AugmentedShaping>,
}

/// What the experiment reads of a running filter, whatever its model and
/// add-ons (object-safe, so a method picked by name is one type).
trait Estimator<M>: Send {
    fn step(&mut self, reading: Option<&[f64]>) -> std::result::Result<(), String>;
    fn model(&self) -> &M;
    fn innovation(&self) -> &[f64];
    fn plant_noise(&self) -> &[f64];
    fn weights(&self) -> &[f64];
    fn covariance(&self) -> &DMatrix<f64>;
    fn clone_box(&self) -> Box<dyn Estimator<M>>;
}

/// The model an observer reports: the filter's own, or the one inside an
/// augmented model.
trait Reported<M> {
    fn reported(&self) -> &M;
}

impl<M> Reported<M> for M {
    fn reported(&self) -> &M {
        self
    }
}

impl<M: ErrorStateModel> Reported<M> for AugmentedModel<M> {
    fn reported(&self) -> &M {
        self.inner()
    }
}

impl<M, W, H> Estimator<M> for KalmanFilter<W, H>
where
    W: ErrorStateModel + Reported<M> + Clone + Send + 'static,
    H: Hook<W> + Clone + Send + 'static,
{
    fn step(&mut self, reading: Option<&[f64]>) -> std::result::Result<(), String> {
        KalmanFilter::step(self, reading)
    }
    fn model(&self) -> &M {
        self.model.reported()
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
    fn covariance(&self) -> &DMatrix<f64> {
        KalmanFilter::covariance(self)
    }
    fn clone_box(&self) -> Box<dyn Estimator<M>> {
        Box::new(self.clone())
    }
}

/// A running observer: a method's filter on a model, stepping by `dt`.
pub struct Observer<M> {
    filter: Box<dyn Estimator<M>>,
    dt: f64,
    time: f64,
}

impl<M> Clone for Observer<M> {
    fn clone(&self) -> Self {
        Self {
            filter: self.filter.clone_box(),
            dt: self.dt,
            time: self.time,
        }
    }
}

impl<M> std::fmt::Debug for Observer<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Observer")
            .field("dt", &self.dt)
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

impl<M: ErrorStateModel + Clone + Send + 'static> Observer<M> {
    /// The filter of `options` on `model` at time 0, stepping by `dt` (s).
    pub fn new(model: M, dt: f64, options: &ObserverOptions) -> Self {
        let (n, m) = (model.state_len(), model.reading_len());
        let filter: Box<dyn Estimator<M>> = match &options.augmented {
            None => {
                let mut p0 = DMatrix::identity(n, n);
                p0 *= options.initial_covariance;
                let q = vec![options.plant_noise; model.noise_states().len()];
                let ml = options
                    .adaptation
                    .map(|w| MlPlantNoise::new(model.noise_states(), w));
                let carried = model.noise_states().len();
                let sh = options.shaping.map(|s| PsiShaping::new(s, n, carried, m));
                Box::new(KalmanFilter::new(model, (ml, sh), p0, q))
            }
            Some(aug) => {
                let model = AugmentedModel::new(model, aug);
                let p0 = model.initial_covariance(options.initial_covariance, aug);
                let q = aug.noise.clone();
                let ml = options
                    .adaptation
                    .map(|w| MlPlantNoise::new(model.noise_states(), w));
                let weights = AugmentedWeights::new(aug, model.dofs());
                Box::new(KalmanFilter::new(model, (ml, weights), p0, q))
            }
        };
        Self {
            filter,
            dt,
            time: 0.0,
        }
    }
}

impl<M> Observer<M> {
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

    /// The observed model (the nominal state).
    pub fn model(&self) -> &M {
        self.filter.model()
    }

    /// The last innovation `o - h` (one per reading).
    pub fn innovation(&self) -> &[f64] {
        self.filter.innovation()
    }

    /// The plant-noise variances on the noise states (per DOF).
    pub fn plant_noise(&self) -> &[f64] {
        self.filter.plant_noise()
    }

    /// The shaping weights (one per error state; ones without shaping).
    pub fn psi(&self) -> &[f64] {
        self.filter.weights()
    }

    /// The first `out.len()` entries of the diagonal of P.
    pub fn covariance_diagonal(&self, out: &mut [f64]) {
        let p = self.filter.covariance();
        for (i, o) in out.iter_mut().enumerate() {
            *o = p[(i, i)];
        }
    }
}
