//! The window study of the paper's Section 3.1 (Tables 4-5, Figures 3-5):
//! AerrorEKF_SH over a grid of shaping windows n and ML windows N, with
//! the errorEKF alongside.
//!
//! A sweep simulates the ground truth, the bad model and the readings once
//! ([`sweep_simulations`]); every cell ([`sweep_cell`]) and the errorEKF
//! reference column ([`sweep_reference`]) run their observer on that one
//! [`ThreeSimulations`], so the CLI may run the cells in parallel.

use crate::error::{Problems, Result};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::run::{
    observer_options, run_method, run_observer, MethodSummary, Monitor, OpenLoop, Rmse, Scaled,
    ThreeSimulations, Whiteness,
};
use crate::experiment::scenario::{Mechanism, Scenario, Sensors};
use crate::model::sensors::sensor_label;
use crate::observers::{Method, ObserverOptions};
use serde::Serialize;

/// One cell of the window study: AerrorEKF_SH with shaping window
/// `sh_window` and ML window `ml_window`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SweepCell {
    pub sh_window: usize,
    pub ml_window: usize,
    pub rmse: Rmse,
    pub innovation: Whiteness,
    /// Wall time of the observer loop alone (s).
    pub observer_seconds: f64,
}

/// The window study on one scenario (Tables 4-5, Figures 3-5).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Sweep {
    pub scenario: Scenario,
    /// DOF names (one per RMSE entry).
    pub dofs: Vec<String>,
    /// Sensor labels (one per innovation component).
    pub sensor_labels: Vec<String>,
    pub sh_windows: Vec<usize>,
    pub ml_windows: Vec<usize>,
    /// Row-major: for each SH window, every ML window.
    pub cells: Vec<SweepCell>,
    /// The errorEKF on the same simulations (the right-hand column).
    pub error_ekf: MethodSummary,
}

impl Sweep {
    /// The cell of windows (sh, ml).
    pub fn cell(&self, sh: usize, ml: usize) -> Option<&SweepCell> {
        self.cells
            .iter()
            .find(|c| c.sh_window == sh && c.ml_window == ml)
    }
}

/// The base scenario of a sweep: the paper's defaults on `mechanism` with
/// the named sensor set `sensors`, errorEKF and AerrorEKF_SH.
pub fn sweep_scenario(mechanism: &str, sensors: &str) -> Scenario {
    Scenario {
        mechanism: Mechanism::Preset(mechanism.into()),
        sensors: Sensors::Named(sensors.into()),
        methods: vec![Method::ERROR_EKF, Method::AERROR_EKF_SH],
        ..Scenario::default()
    }
}

/// Validates `scenario` and simulates, once for the whole sweep, the ground
/// truth, the bad model and the readings.
pub fn sweep_simulations(
    scenario: &Scenario,
    monitor: &mut dyn Monitor,
) -> Result<ThreeSimulations> {
    let setup = CheckedScenario::new(scenario)?;
    // Positions of all coordinates are only kept for drawing: two samples;
    // the model's open-loop trajectory is not shown.
    let stride = setup.steps.max(1);
    ThreeSimulations::new(setup, stride, OpenLoop::Skip, monitor)
}

/// Checks that a shaping window `sh` and an ML window `ml` are valid for
/// the run of `sims` (errors name `filter.shWindow` / `filter.mlWindow`).
pub fn check_windows(sims: &ThreeSimulations, sh: usize, ml: usize) -> Result<()> {
    let sc = &sims.setup.scenario;
    let mut p = Problems::default();
    sc.check_window(&mut p, "filter.shWindow", sh);
    sc.check_window(&mut p, "filter.mlWindow", ml);
    p.into_result(())
}

/// AerrorEKF_SH with windows (sh, ml) on the shared simulations.
pub fn sweep_cell(
    sims: &ThreeSimulations,
    sh: usize,
    ml: usize,
    monitor: &mut dyn Monitor,
) -> Result<SweepCell> {
    check_windows(sims, sh, ml)?;
    let mut options = observer_options(&sims.setup, Method::AERROR_EKF_SH);
    if let Some(add_ons) = options.error_state_mut() {
        add_ons.adaptation = Some(ml);
        if let Some(shaping) = &mut add_ons.shaping {
            shaping.window = sh;
        }
    }
    let s = summarize(sims, Method::AERROR_EKF_SH, options, monitor)?;
    Ok(SweepCell {
        sh_window: sh,
        ml_window: ml,
        rmse: s.rmse,
        innovation: s.innovation,
        observer_seconds: s.observer_seconds,
    })
}

/// The errorEKF on the shared simulations (the reference column), run by
/// the core's own [`run_method`].
pub fn sweep_reference(
    sims: &ThreeSimulations,
    monitor: &mut dyn Monitor,
) -> Result<MethodSummary> {
    let stride = sims.setup.steps.max(1);
    run_method(sims, Method::ERROR_EKF, stride, monitor, (0.0, 1.0)).map(|(s, _)| s)
}

/// Puts the pieces of a sweep together (cells in any order: they are
/// sorted row-major by SH, then ML window).
pub fn assemble_sweep(
    sims: &ThreeSimulations,
    sh_windows: &[usize],
    ml_windows: &[usize],
    cells: Vec<SweepCell>,
    error_ekf: MethodSummary,
) -> Sweep {
    let pos = |v: &[usize], w: usize| v.iter().position(|&x| x == w).unwrap_or(usize::MAX);
    // In the grid's order; cells of equal windows keep their order (the
    // index in the key makes the unstable sort stable).
    let mut keyed: Vec<_> = cells
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            (
                (
                    pos(sh_windows, c.sh_window),
                    pos(ml_windows, c.ml_window),
                    i,
                ),
                c,
            )
        })
        .collect();
    keyed.sort_unstable_by_key(|(key, _)| *key);
    let cells: Vec<SweepCell> = keyed.into_iter().map(|(_, c)| c).collect();
    let setup = &sims.setup;
    Sweep {
        scenario: setup.scenario.clone(),
        dofs: setup.truth.dofs.iter().map(|d| d.name.clone()).collect(),
        sensor_labels: setup.truth_sensors.specs.iter().map(sensor_label).collect(),
        sh_windows: sh_windows.to_vec(),
        ml_windows: ml_windows.to_vec(),
        cells,
        error_ekf,
    }
}

/// The whole sweep in sequence (the CLI runs the cells in parallel).
pub fn run_sweep(
    scenario: &Scenario,
    sh_windows: &[usize],
    ml_windows: &[usize],
    monitor: &mut dyn Monitor,
) -> Result<Sweep> {
    let mut p = Problems::default();
    if sh_windows.is_empty() {
        p.push("shWindows", "give at least one shaping window");
    }
    if ml_windows.is_empty() {
        p.push("mlWindows", "give at least one ML window");
    }
    p.into_result(())?;
    let pieces = (sh_windows.len() * ml_windows.len() + 2) as f64;
    let sims = sweep_simulations(
        scenario,
        &mut Scaled {
            inner: &mut *monitor,
            start: 0.0,
            span: 1.0 / pieces,
        },
    )?;
    // The grid's own fields (the wasm API reports them under `grid`), at
    // the first pair of windows with a problem.
    for &sh in sh_windows {
        for &ml in ml_windows {
            let mut p = Problems::default();
            sims.setup.scenario.check_window(&mut p, "shWindows", sh);
            sims.setup.scenario.check_window(&mut p, "mlWindows", ml);
            p.into_result(())?;
        }
    }
    let error_ekf = sweep_reference(
        &sims,
        &mut Scaled {
            inner: &mut *monitor,
            start: 1.0 / pieces,
            span: 1.0 / pieces,
        },
    )?;
    let mut cells = Vec::new();
    for &sh in sh_windows {
        for &ml in ml_windows {
            let start = (cells.len() + 2) as f64 / pieces;
            cells.push(sweep_cell(
                &sims,
                sh,
                ml,
                &mut Scaled {
                    inner: &mut *monitor,
                    start,
                    span: 1.0 / pieces,
                },
            )?);
        }
    }
    Ok(assemble_sweep(
        &sims, sh_windows, ml_windows, cells, error_ekf,
    ))
}

/// One observer with explicit `options` over the whole run of `sims`: the
/// summary of [`run_method`] (same statistics, same definitions) without the
/// histories. `method` only names the run in errors and in the summary.
pub fn summarize(
    sims: &ThreeSimulations,
    method: Method,
    options: ObserverOptions,
    monitor: &mut dyn Monitor,
) -> Result<MethodSummary> {
    // A stride of the whole run keeps only the first and last samples.
    let stride = sims.setup.steps.max(1);
    run_observer(sims, method, options, stride, monitor, (0.0, 1.0)).map(|(summary, _)| summary)
}

/// The observer options of `method` with the windows of `sims`' scenario
/// (what [`run_method`] uses).
pub fn default_options(sims: &ThreeSimulations, method: Method) -> ObserverOptions {
    observer_options(&sims.setup, method)
}
