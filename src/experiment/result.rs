//! What a run gives back ([`RunResult`]): the labels, one summary per
//! method (RMSE at every level, innovation whiteness, cost) and the
//! histories for plots. The CLI's tables and JSON, the wasm API and the
//! page read these types; `experiment/run.rs` fills them.

use crate::experiment::run::sensor_label;
use crate::experiment::scenario::Scenario;
use crate::experiment::simulation::Setup;
use crate::filter::Method;
use crate::model::sensors::SensorSpec;
use serde::Serialize;

/// Names of the DOFs, sensors and coordinates, for tables and plots.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Labels {
    pub dofs: Vec<String>,
    pub sensors: Vec<String>,
    pub sensor_units: Vec<String>,
    pub coordinates: Vec<String>,
}

impl Labels {
    /// The labels of a set-up: the DOF bars, the sensors and the
    /// coordinates of the real mechanism.
    pub fn of(setup: &Setup) -> Self {
        let t = &setup.truth;
        let specs = &setup.truth_sensors.specs;
        Labels {
            dofs: t.dofs.iter().map(|d| t.bars[d.bar].name.clone()).collect(),
            sensors: specs.iter().map(sensor_label).collect(),
            sensor_units: specs.iter().map(|s| s.unit().to_string()).collect(),
            coordinates: t.coordinate_labels(),
        }
    }
}

/// RMSE per DOF over t >= warmup.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Rmse {
    /// rad
    pub position: Vec<f64>,
    /// rad/s
    pub velocity: Vec<f64>,
    /// rad/s^2
    pub acceleration: Vec<f64>,
    /// N m (estimated force against the reference force)
    pub force: Vec<f64>,
}

/// Whiteness of each innovation component over t >= warmup.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Whiteness {
    pub lag1_autocorrelation: Vec<f64>,
    /// Kolmogorov-Smirnov distance of the cumulative periodogram from the
    /// white-noise line.
    pub ks_distance: Vec<f64>,
    /// The 95% band of the KS distance, 1.36 / sqrt(q).
    pub band: Vec<f64>,
    pub samples: usize,
}

/// The summary of one method.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodSummary {
    pub method: Method,
    pub rmse: Rmse,
    pub innovation: Whiteness,
    /// Wall time of the observer loop alone (s).
    pub observer_seconds: f64,
    /// Observer time relative to errorEKF's (when errorEKF ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_ratio: Option<f64>,
}

/// Per-DOF series (one Vec per DOF) at the recorded steps.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Motion {
    pub position: Vec<Vec<f64>>,
    pub velocity: Vec<Vec<f64>>,
    pub acceleration: Vec<Vec<f64>>,
    /// Truth: the reference force; a method: its estimate; model: empty.
    pub force: Vec<Vec<f64>>,
    /// Every coordinate of q (one Vec per coordinate), for drawing.
    pub coordinates: Vec<Vec<f64>>,
}

/// A plotted cumulative periodogram.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Periodogram {
    /// cycles per sample
    pub frequencies: Vec<f64>,
    pub values: Vec<f64>,
    pub band: f64,
    pub ks_distance: f64,
}

/// The histories of one method.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodHistory {
    pub method: Method,
    pub motion: Motion,
    /// Per sensor; NaN at steps without a reading.
    pub innovation: Vec<Vec<f64>>,
    /// Plant-noise variance per DOF.
    pub plant_noise: Vec<Vec<f64>>,
    /// psi per state (3g).
    pub psi: Vec<Vec<f64>>,
    /// Diagonal of P per state (3g).
    pub covariance: Vec<Vec<f64>>,
    /// Per sensor.
    pub periodograms: Vec<Option<Periodogram>>,
}

/// Everything recorded, every `stride` steps.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct History {
    pub stride: usize,
    pub time: Vec<f64>,
    pub truth: Motion,
    pub model: Motion,
    pub methods: Vec<MethodHistory>,
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RunResult {
    pub scenario: Scenario,
    pub labels: Labels,
    pub methods: Vec<MethodSummary>,
    /// The sensors read (a named set expanded by the core), for drawing.
    #[serde(skip)]
    pub sensors: Vec<SensorSpec>,
    #[serde(skip)]
    pub history: History,
}
