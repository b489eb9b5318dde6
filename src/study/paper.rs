//! The comparison of the paper's Section 3.2: both mechanisms x the four
//! sensor sets x the three methods, one run per scenario.

use crate::error::Result;
use crate::experiment::run::{run_with, MethodSummary, Monitor, OpenLoop, RunResult, Scaled};
use crate::experiment::scenario::{Mechanism, Scenario, Sensors};
use crate::model::sensors::SET_NAMES;
use crate::observers::{Method, PAPER_METHODS};
use crate::study::{mechanism_name, sensors_name, PAPER_HISTORY_POINTS, PAPER_MECHANISMS};
use serde::Serialize;

/// The scenarios of Section 3.2: both mechanisms x the four sensor sets,
/// all three methods, 180 s, everything else the paper's defaults.
pub fn paper_scenarios() -> Vec<Scenario> {
    let mut out = Vec::new();
    for mechanism in PAPER_MECHANISMS {
        for sensors in SET_NAMES {
            out.push(Scenario {
                mechanism: Mechanism::Preset(mechanism.into()),
                sensors: Sensors::Named(sensors.into()),
                methods: PAPER_METHODS.to_vec(),
                ..Scenario::default()
            });
        }
    }
    out
}

/// Runs one scenario of the paper study (summaries only: the histories are
/// reduced to [`PAPER_HISTORY_POINTS`] points, without the model's
/// open-loop simulation).
pub fn run_paper_scenario(scenario: &Scenario, monitor: &mut dyn Monitor) -> Result<RunResult> {
    run_with(scenario, PAPER_HISTORY_POINTS, OpenLoop::Skip, monitor)
}

/// One method on one scenario of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperRow {
    pub mechanism: String,
    pub sensors: String,
    pub method: Method,
    /// DOF names (one per RMSE entry).
    pub dofs: Vec<String>,
    /// Sensor labels (one per innovation component).
    pub sensor_labels: Vec<String>,
    pub summary: MethodSummary,
}

/// The comparison of Section 3.2 (Figures 10, 14, 15 and 16).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperStudy {
    pub rows: Vec<PaperRow>,
}

impl PaperStudy {
    /// The rows of the runs, in their order (one per method of each run).
    pub fn from_runs(results: &[RunResult]) -> Self {
        let mut rows = Vec::new();
        for r in results {
            for s in &r.methods {
                rows.push(PaperRow {
                    mechanism: mechanism_name(&r.scenario),
                    sensors: sensors_name(&r.scenario),
                    method: s.method,
                    dofs: r.labels.dofs.clone(),
                    sensor_labels: r.labels.sensors.clone(),
                    summary: s.clone(),
                });
            }
        }
        Self { rows }
    }

    /// The row of a mechanism, sensor set and method.
    pub fn row(&self, mechanism: &str, sensors: &str, method: Method) -> Option<&PaperRow> {
        self.rows
            .iter()
            .find(|r| r.mechanism == mechanism && r.sensors == sensors && r.method == method)
    }
}

/// The whole comparison in sequence (the CLI runs the scenarios of
/// [`paper_scenarios`] in parallel instead).
pub fn run_paper(monitor: &mut dyn Monitor) -> Result<PaperStudy> {
    let scenarios = paper_scenarios();
    let span = 1.0 / scenarios.len() as f64;
    let mut results = Vec::with_capacity(scenarios.len());
    for (i, sc) in scenarios.iter().enumerate() {
        let mut m = Scaled {
            inner: &mut *monitor,
            start: i as f64 * span,
            span,
        };
        results.push(run_paper_scenario(sc, &mut m)?);
    }
    Ok(PaperStudy::from_runs(&results))
}
