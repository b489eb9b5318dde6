//! The paper's studies: the comparison of Section 3.2 (both mechanisms x
//! the four sensor sets x the three methods) and the window-size study of
//! Section 3.1 (Tables 4-5), with the values the paper reports
//! (docs/ALGORITHMS.md section 10) and Markdown renderers shared by the CLI, the
//! wasm API and `docs/RESULTS.md`.
//!
//! Nothing here spawns threads, touches files or reads a clock: every
//! function takes a [`Monitor`], and the independent pieces (the scenarios
//! of [`paper_scenarios`], the cells of a sweep) are exposed separately so
//! that the caller may run them in parallel. [`run_paper`] and [`run_sweep`]
//! run everything in sequence (for WebAssembly).
//!
//! A sweep simulates the ground truth, the bad model and the readings once
//! ([`sweep_simulations`]); every cell ([`sweep_cell`]) and the errorEKF
//! reference row ([`sweep_reference`]) run their observer on that one
//! [`ThreeSimulations`].

pub mod seeds;
pub mod tables;

use crate::error::{Problems, Result};
use crate::experiment::run::{
    observer_options, run_method, run_observer, run_with, sensor_label, MethodSummary, Monitor,
    OpenLoop, Rmse, RunResult, Scaled, ThreeSimulations, Whiteness,
};
use crate::experiment::scenario::{Mechanism, Scenario, Sensors};
use crate::experiment::simulation::Setup;
use crate::filter::{Method, ObserverOptions, PAPER_METHODS};
use crate::model::sensors::{ENCODER_STD, SET_NAMES};
use serde::Serialize;
use std::fmt::Write as _;

/// Shaping-filter windows n of the window study (rows of Tables 4-5).
pub const SWEEP_SH: [usize; 4] = [50, 250, 500, 750];
/// ML windows N of the window study (columns of Tables 4-5).
pub const SWEEP_ML: [usize; 3] = [50, 250, 500];
/// The paper's mechanisms, in the order of its figures.
pub const PAPER_MECHANISMS: [&str; 2] = ["four-bar", "five-bar"];
/// Histories kept per series by the paper runs (they only need summaries).
pub const PAPER_HISTORY_POINTS: usize = 2;

// ---------------------------------------------------------------------------
// Section 3.2: the comparison
// ---------------------------------------------------------------------------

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

/// The name of a scenario's mechanism (a preset name or the description's).
pub fn mechanism_name(sc: &Scenario) -> String {
    match &sc.mechanism {
        Mechanism::Preset(name) => name.clone(),
        Mechanism::Custom(d) if !d.name.is_empty() => d.name.clone(),
        Mechanism::Custom(_) => "custom".into(),
    }
}

/// The name of a scenario's sensor set ("custom" for a list).
pub fn sensors_name(sc: &Scenario) -> String {
    match &sc.sensors {
        Sensors::Named(name) => name.clone(),
        Sensors::Custom(_) => "custom".into(),
    }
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

// ---------------------------------------------------------------------------
// Section 3.1: the window study
// ---------------------------------------------------------------------------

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
    let setup = Setup::new(scenario)?;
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
    options.adaptation = Some(ml);
    if let Some(shaping) = &mut options.shaping {
        shaping.window = sh;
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
        dofs: setup
            .truth
            .dofs
            .iter()
            .map(|d| setup.truth.bars[d.bar].name.clone())
            .collect(),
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

// ---------------------------------------------------------------------------
// What the paper reports (docs/ALGORITHMS.md section 10)
// ---------------------------------------------------------------------------

/// A window-study table of the paper: lag-1 autocorrelation of each
/// innovation component.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ReferenceSweep {
    /// "Table 4", "Table 5".
    pub table: String,
    pub mechanism: String,
    pub sensors: String,
    pub sh_windows: Vec<usize>,
    pub ml_windows: Vec<usize>,
    /// AerrorEKF_SH, `[sensor][sh][ml]`.
    pub lag1: Vec<Vec<Vec<f64>>>,
    /// errorEKF, per sensor.
    pub error_ekf_lag1: Vec<f64>,
    /// Decimals the paper prints (4 in Table 4, 3 in Table 5).
    pub decimals: usize,
}

impl ReferenceSweep {
    /// A value with the paper's number of decimals.
    pub fn format(&self, x: f64) -> String {
        format!("{x:.*}", self.decimals)
    }

    /// AerrorEKF_SH's lag-1 autocorrelation per sensor at windows (sh, ml).
    pub fn lag1_at(&self, sh: usize, ml: usize) -> Option<Vec<f64>> {
        let i = self.sh_windows.iter().position(|&w| w == sh)?;
        let j = self.ml_windows.iter().position(|&w| w == ml)?;
        Some(self.lag1.iter().map(|t| t[i][j]).collect())
    }
}

/// The paper's observer cost relative to errorEKF (Figure 16, MATLAB).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ReferenceCost {
    pub mechanism: String,
    pub method: Method,
    pub ratio: f64,
}

/// Everything the paper reports as numbers (its RMSE are bar charts only,
/// Figures 10 and 15; the one quantitative accuracy claim is that the
/// position estimate with the encoder beats the encoder's own noise).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperReference {
    /// Tables 4 and 5.
    pub sweeps: Vec<ReferenceSweep>,
    /// Figure 16.
    pub cost_ratios: Vec<ReferenceCost>,
    /// The encoder's noise std (rad): the paper's position RMSE with the
    /// encoder is below it.
    pub encoder_std: f64,
    /// The windows of Section 3.2 (N = n = 500).
    pub sh_window: usize,
    pub ml_window: usize,
}

impl PaperReference {
    /// The window table of a mechanism and sensor set, if the paper has one.
    pub fn sweep(&self, mechanism: &str, sensors: &str) -> Option<&ReferenceSweep> {
        self.sweeps
            .iter()
            .find(|s| s.mechanism == mechanism && s.sensors == sensors)
    }

    /// The paper's lag-1 autocorrelations of `method` in the comparison of
    /// Section 3.2 (windows 500/500), where it gives numbers: errorEKF and
    /// AerrorEKF_SH on the configurations of Tables 4 and 5.
    pub fn lag1(&self, mechanism: &str, sensors: &str, method: Method) -> Option<Vec<f64>> {
        let s = self.sweep(mechanism, sensors)?;
        match method {
            Method::ERROR_EKF => Some(s.error_ekf_lag1.clone()),
            Method::AERROR_EKF_SH => s.lag1_at(self.sh_window, self.ml_window),
            _ => None,
        }
    }

    /// The paper's cost ratio of `method` on `mechanism` (1 for errorEKF).
    pub fn cost_ratio(&self, mechanism: &str, method: Method) -> Option<f64> {
        if method == Method::ERROR_EKF && PAPER_MECHANISMS.contains(&mechanism) {
            return Some(1.0);
        }
        self.cost_ratios
            .iter()
            .find(|c| c.mechanism == mechanism && c.method == method)
            .map(|c| c.ratio)
    }
}

/// The values the paper reports (docs/ALGORITHMS.md section 10).
pub fn paper_reference() -> PaperReference {
    let table4 = vec![vec![
        vec![0.0566, 0.0038, 0.0075],
        vec![0.0567, 0.0040, 0.0080],
        vec![0.0559, 0.0038, 0.0074],
        vec![0.0563, 0.0038, 0.0074],
    ]];
    let table5 = vec![
        vec![
            vec![0.628, 0.135, 0.116],
            vec![0.222, 0.126, 0.113],
            vec![0.221, 0.126, 0.110],
            vec![0.221, 0.126, 0.110],
        ],
        vec![
            vec![0.187, 0.064, 0.056],
            vec![0.109, 0.067, 0.061],
            vec![0.108, 0.065, 0.059],
            vec![0.108, 0.064, 0.059],
        ],
    ];
    let cost = |mechanism: &str, method, ratio| ReferenceCost {
        mechanism: mechanism.into(),
        method,
        ratio,
    };
    PaperReference {
        sweeps: vec![
            ReferenceSweep {
                table: "Table 4".into(),
                mechanism: "four-bar".into(),
                sensors: "encoder".into(),
                sh_windows: SWEEP_SH.to_vec(),
                ml_windows: SWEEP_ML.to_vec(),
                lag1: table4,
                error_ekf_lag1: vec![0.0034],
                decimals: 4,
            },
            ReferenceSweep {
                table: "Table 5".into(),
                mechanism: "five-bar".into(),
                sensors: "gyro-crank".into(),
                sh_windows: SWEEP_SH.to_vec(),
                ml_windows: SWEEP_ML.to_vec(),
                lag1: table5,
                error_ekf_lag1: vec![0.824, 0.443],
                decimals: 3,
            },
        ],
        cost_ratios: vec![
            cost("four-bar", Method::AERROR_EKF, 1.82),
            cost("five-bar", Method::AERROR_EKF, 1.92),
            cost("four-bar", Method::AERROR_EKF_SH, 2.41),
            cost("five-bar", Method::AERROR_EKF_SH, 2.62),
        ],
        encoder_std: ENCODER_STD,
        sh_window: 500,
        ml_window: 500,
    }
}

// ---------------------------------------------------------------------------
// Markdown
// ---------------------------------------------------------------------------

/// A number with 3 significant digits (scientific outside [1e-3, 1e5)).
pub fn sig3(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A lag-1 autocorrelation, to 4 decimals like the paper's tables.
pub fn corr4(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        format!("{x}")
    }
}

/// A Markdown table with padded columns (readable as plain text too).
pub fn markdown_table(header: &[String], rows: &[Vec<String>]) -> String {
    let cols = header.len();
    let mut width: Vec<usize> = header.iter().map(|h| h.chars().count().max(3)).collect();
    for r in rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::from("|");
        for (i, w) in width.iter().enumerate() {
            let c = cells.get(i).map_or("", String::as_str);
            let pad = w - c.chars().count();
            let _ = write!(s, " {c}{} |", " ".repeat(pad));
        }
        s.push('\n');
        s
    };
    let mut out = line(header);
    out.push('|');
    for w in width.iter().take(cols) {
        let _ = write!(out, "{}|", "-".repeat(w + 2));
    }
    out.push('\n');
    for r in rows {
        out.push_str(&line(r));
    }
    out
}

fn list(v: &[f64], f: fn(f64) -> String) -> String {
    v.iter().map(|&x| f(x)).collect::<Vec<_>>().join(", ")
}

const LEVELS: [(&str, &str); 4] = [
    ("position", "rad"),
    ("velocity", "rad/s"),
    ("acceleration", "rad/s²"),
    ("force", "N m"),
];

/// The RMSE of level `i` (position, velocity, acceleration, force), per DOF.
pub(crate) fn rmse_level(r: &Rmse, i: usize) -> &[f64] {
    match i {
        0 => &r.position,
        1 => &r.velocity,
        2 => &r.acceleration,
        _ => &r.force,
    }
}

/// The comparison of Section 3.2 as Markdown: per mechanism, the RMSE
/// (per level and DOF), the innovation whiteness with the paper's lag-1
/// values alongside where it gives numbers, the encoder claim, and the
/// observer cost with the paper's ratios.
pub fn paper_markdown(study: &PaperStudy) -> String {
    let reference = paper_reference();
    let mut out = String::new();
    let mut mechanisms: Vec<&str> = Vec::new();
    for r in &study.rows {
        if !mechanisms.contains(&r.mechanism.as_str()) {
            mechanisms.push(&r.mechanism);
        }
    }
    for mech in mechanisms {
        let rows: Vec<&PaperRow> = study.rows.iter().filter(|r| r.mechanism == mech).collect();
        let Some(first) = rows.first() else { continue };
        let sc_note = match first.summary.innovation.samples {
            0 => String::new(),
            n => format!(" ({n} innovation samples per sensor)"),
        };
        let _ = writeln!(out, "### {mech}: RMSE after the warm-up{sc_note}\n");
        let mut header = vec!["sensors".to_string(), "method".to_string()];
        for (name, unit) in LEVELS {
            for d in &first.dofs {
                header.push(if first.dofs.len() > 1 {
                    format!("{name} {d} ({unit})")
                } else {
                    format!("{name} ({unit})")
                });
            }
        }
        let body: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                let mut cells = vec![r.sensors.clone(), r.method.name().to_string()];
                for i in 0..4 {
                    cells.extend(rmse_level(&r.summary.rmse, i).iter().map(|&x| sig3(x)));
                }
                cells
            })
            .collect();
        out.push_str(&markdown_table(&header, &body));
        let _ = writeln!(
            out,
            "\nThe paper gives these RMSE as bar charts only (Figures 10 and 15), no numbers.\n"
        );

        let _ = writeln!(out, "### {mech}: innovation whiteness\n");
        let header: Vec<String> = [
            "sensors",
            "method",
            "sensor",
            "lag-1 (ours)",
            "lag-1 (paper)",
            "KS distance",
            "95% band",
            "white?",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let mut body = Vec::new();
        for r in &rows {
            let paper = reference.lag1(&r.mechanism, &r.sensors, r.method);
            let table = reference.sweep(&r.mechanism, &r.sensors);
            let w = &r.summary.innovation;
            for (j, label) in r.sensor_labels.iter().enumerate() {
                let ks = w.ks_distance.get(j).copied().unwrap_or(f64::NAN);
                let band = w.band.get(j).copied().unwrap_or(f64::NAN);
                body.push(vec![
                    r.sensors.clone(),
                    r.method.name().to_string(),
                    label.clone(),
                    corr4(w.lag1_autocorrelation.get(j).copied().unwrap_or(f64::NAN)),
                    paper
                        .as_ref()
                        .and_then(|p| p.get(j))
                        .zip(table)
                        .map_or("—".into(), |(&x, t)| t.format(x)),
                    sig3(ks),
                    sig3(band),
                    if ks <= band {
                        "yes".into()
                    } else {
                        "no".into()
                    },
                ]);
            }
        }
        out.push_str(&markdown_table(&header, &body));
        let _ = writeln!(
            out,
            "\nPaper values: Tables 4 and 5 (AerrorEKF_SH at SH = ML = 500, the windows of Section 3.2); the paper gives no lag-1 numbers for the other configurations.\n"
        );

        let enc: Vec<&&PaperRow> = rows.iter().filter(|r| r.sensors == "encoder").collect();
        if !enc.is_empty() {
            let _ = writeln!(
                out,
                "### {mech}: position with the encoder against the encoder's noise ({} rad)\n",
                sig3(reference.encoder_std)
            );
            let header: Vec<String> = ["method", "position RMSE (rad)", "below the encoder noise?"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            let body: Vec<Vec<String>> = enc
                .iter()
                .map(|r| {
                    let p = &r.summary.rmse.position;
                    let below = p.iter().all(|&x| x < reference.encoder_std);
                    vec![
                        r.method.name().to_string(),
                        list(p, sig3),
                        if below { "yes".into() } else { "no".into() },
                    ]
                })
                .collect();
            out.push_str(&markdown_table(&header, &body));
            out.push('\n');
        }

        let _ = writeln!(
            out,
            "### {mech}: observer cost (sum over the sensor sets)\n"
        );
        let header: Vec<String> = [
            "method",
            "observer time (s)",
            "ratio to errorEKF (ours)",
            "ratio (paper, MATLAB)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let total = |m: Method| {
            rows.iter()
                .filter(|r| r.method == m)
                .map(|r| r.summary.observer_seconds)
                .sum::<f64>()
        };
        let base = total(Method::ERROR_EKF);
        let mut body = Vec::new();
        for m in Method::all() {
            if !rows.iter().any(|r| r.method == m) {
                continue;
            }
            let t = total(m);
            body.push(vec![
                m.name().to_string(),
                format!("{t:.3}"),
                if base > 0.0 {
                    format!("{:.2}", t / base)
                } else {
                    "—".into()
                },
                reference
                    .cost_ratio(mech, m)
                    .map_or("—".into(), |x| format!("{x:.2}")),
            ]);
        }
        out.push_str(&markdown_table(&header, &body));
        out.push('\n');
    }
    out
}

/// The window study as Markdown, in the layout of Tables 4-5 (rows: SH
/// window, columns: ML window, then errorEKF): the lag-1 autocorrelation of
/// each innovation component (with the paper's value in parentheses where
/// the paper has the table), then the RMSE of each level and DOF.
pub fn sweep_markdown(sweep: &Sweep) -> String {
    let reference = paper_reference();
    let mech = mechanism_name(&sweep.scenario);
    let sensors = sensors_name(&sweep.scenario);
    let paper = reference.sweep(&mech, &sensors);
    let mut out = String::new();
    let mut header = vec!["SH \\ ML".to_string()];
    header.extend(sweep.ml_windows.iter().map(|w| w.to_string()));
    header.push("errorEKF".into());
    let table = |cell: &dyn Fn(&SweepCell) -> String, reference_value: String| {
        let body: Vec<Vec<String>> = sweep
            .sh_windows
            .iter()
            .map(|&sh| {
                let mut r = vec![sh.to_string()];
                for &ml in &sweep.ml_windows {
                    r.push(sweep.cell(sh, ml).map_or("—".into(), cell));
                }
                r.push(reference_value.clone());
                r
            })
            .collect();
        markdown_table(&header, &body)
    };
    for (j, label) in sweep.sensor_labels.iter().enumerate() {
        let _ = writeln!(
            out,
            "### {mech}, {sensors}: lag-1 autocorrelation of the innovation of {label}\n"
        );
        let paper_at = |sh: usize, ml: usize| {
            paper
                .and_then(|p| p.lag1_at(sh, ml))
                .and_then(|v| v.get(j).copied())
        };
        let cell = |c: &SweepCell| {
            let ours = corr4(c.innovation.lag1_autocorrelation[j]);
            match paper_at(c.sh_window, c.ml_window) {
                Some(x) => format!("{ours} ({})", paper.map_or(String::new(), |p| p.format(x))),
                None => ours,
            }
        };
        let ours = corr4(sweep.error_ekf.innovation.lag1_autocorrelation[j]);
        let ekf = match paper.and_then(|p| p.error_ekf_lag1.get(j)) {
            Some(&x) => format!("{ours} ({})", paper.map_or(String::new(), |p| p.format(x))),
            None => ours,
        };
        out.push_str(&table(&cell, ekf));
        match paper {
            Some(p) => {
                let _ = writeln!(out, "\nOurs (paper, {}).\n", p.table);
            }
            None => out.push('\n'),
        }
    }
    for (i, (name, unit)) in LEVELS.iter().enumerate() {
        for (d, dof) in sweep.dofs.iter().enumerate() {
            let _ = writeln!(
                out,
                "### {mech}, {sensors}: RMSE of {name} of {dof} ({unit})\n"
            );
            let cell = |c: &SweepCell| sig3(rmse_level(&c.rmse, i)[d]);
            out.push_str(&table(&cell, sig3(rmse_level(&sweep.error_ekf.rmse, i)[d])));
            out.push('\n');
        }
    }
    if paper.is_none() {
        let _ = writeln!(
            out,
            "The paper reports no numbers for this configuration (its Figures 3-5 plot the window study's RMSE of the four-bar with the encoder and of the five-bar with gyroscopes or accelerometers on the cranks).\n"
        );
    } else {
        let _ = writeln!(out, "The paper gives the RMSE of the window study as figures only (Figures 3-5), no numbers.\n");
    }
    out
}
