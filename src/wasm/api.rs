//! The exported functions: defaults, validation, a run, the paper's
//! studies, and small utilities. Presets are in `presets.rs`, the
//! step-by-step `Session` in `session.rs`.

use super::convert::{
    error_to_js, hook, js_error, now_seconds, parse_error_to_js, read_optional, read_scenario,
    read_with, run_result_to_js, scenario_and_setup, scenario_and_setup_smoothing, set, to_js,
    ProgressCallback, RunOptionsArg, SweepGridArg,
};
use super::presets::presets_value;
use super::progress::JsMonitor;
use crate::error::{Error, FieldError};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::columns;
use crate::experiment::run::{self, Labels, MAX_HISTORY_POINTS};
use crate::experiment::scenario::{self, parse_located, Scenario};
use crate::model::linkage::Linkage;
use crate::observers::Method;
use crate::study;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// The paper's default scenario (four-bar, encoder, the three methods,
/// 180 s at 200 Hz), as a plain object.
#[wasm_bindgen(js_name = defaultScenario, unchecked_return_type = "Scenario")]
pub fn default_scenario() -> Result<JsValue, JsValue> {
    hook();
    to_js(&Scenario::default())
}

/// Everything a UI needs to generate its controls.
#[wasm_bindgen(unchecked_return_type = "Presets")]
pub fn presets() -> Result<JsValue, JsValue> {
    hook();
    to_js(&presets_value())
}

/// Every problem of a scenario (object or JSON string), `[]` when it is
/// valid. Parse and type errors are one item at the path serde reports.
#[wasm_bindgen(js_name = validateScenario, unchecked_return_type = "FieldError[]")]
pub fn validate_scenario(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    to_js(&validate(&scenario))
}

/// The problems of `input` (also used by the tests).
pub fn validate(input: &JsValue) -> Vec<FieldError> {
    match read_scenario(input) {
        Err(e) => vec![e],
        Ok(s) => match CheckedScenario::new(&s) {
            Ok(_) => Vec::new(),
            Err(Error::Invalid(list)) => list,
            Err(other) => vec![FieldError::new("", other.to_string())],
        },
    }
}

/// Runs a scenario: the three simulations, every method, the evaluation.
/// Histories are `Float64Array`s. `onProgress(fraction, stage)` is called
/// at most every 50 ms and once with (1, "done"); returning `false`
/// cancels (throws an Error "cancelled").
#[wasm_bindgen(js_name = runScenario, unchecked_return_type = "RunResult")]
pub fn run_scenario(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
    #[wasm_bindgen(js_name = onProgress)] on_progress: Option<ProgressCallback>,
    options: Option<RunOptionsArg>,
) -> Result<JsValue, JsValue> {
    run_scenario_with_clock(scenario, on_progress, options, now_seconds)
}

/// [`run_scenario`] with the throttle's clock (s) given: the tests'
/// progress reports then do not depend on the machine's speed.
#[doc(hidden)]
pub fn run_scenario_with_clock(
    scenario: JsValue,
    on_progress: Option<ProgressCallback>,
    options: Option<RunOptionsArg>,
    clock: fn() -> f64,
) -> Result<JsValue, JsValue> {
    hook();
    let mut monitor = JsMonitor::with_clock(on_progress, clock)?;
    let options = RunOptions::read(options)?;
    let (_, checked) = scenario_and_setup_smoothing(&scenario, options.smooth)?;
    let result = run::run_checked(checked, options.max_points, options.open_loop, &mut monitor)
        .map_err(|e| monitor.error(&e))?;
    let out = run_result_to_js(&result)?;
    monitor.done();
    Ok(out)
}

/// The validated options of `runScenario`/`observeReadings`.
pub(crate) struct Validated {
    pub(crate) max_points: usize,
    pub(crate) open_loop: run::OpenLoop,
    /// Replaces the scenario's `smooth` when given.
    pub(crate) smooth: Option<bool>,
}

impl RunOptions {
    /// The validated options: `maxPoints` (default: every history point the
    /// core keeps), `openLoop` (default: simulated), `smooth` (default: the
    /// scenario's).
    pub(crate) fn read(options: Option<RunOptionsArg>) -> Result<Validated, JsValue> {
        let options = read_optional::<RunOptions>(options.map(Into::into), "options")?;
        let open_loop = match options.open_loop {
            Some(false) => run::OpenLoop::Skip,
            _ => run::OpenLoop::Simulate,
        };
        let max_points = options.max_points.unwrap_or(MAX_HISTORY_POINTS);
        if !(2..=MAX_HISTORY_POINTS).contains(&max_points) {
            let fe = FieldError::new(
                "options.maxPoints",
                format!("must be between 2 and {MAX_HISTORY_POINTS} (got {max_points})"),
            );
            return Err(js_error(&fe.to_string(), "invalid", Some(&[fe])));
        }
        Ok(Validated {
            max_points,
            open_loop,
            smooth: options.smooth,
        })
    }
}

/// Options of `runScenario`.
#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub(crate) struct RunOptions {
    /// Samples kept per history series (2 ..= MAX_HISTORY_POINTS).
    pub(crate) max_points: Option<usize>,
    /// `false`: skip the model's open-loop simulation (`history.model`
    /// empty; runScenario only).
    pub(crate) open_loop: Option<bool>,
    /// Replaces the scenario's `smooth` field: run the smoothing methods'
    /// fixed-interval smoother after their forward pass.
    pub(crate) smooth: Option<bool>,
}

/// A random u32 for a "new seed" button (the noise itself always comes
/// from the scenario's seed).
#[wasm_bindgen(js_name = randomSeed)]
pub fn random_seed() -> Result<u32, JsValue> {
    hook();
    let mut b = [0u8; 4];
    getrandom::getrandom(&mut b).map_err(|e| {
        js_error(
            &format!("randomSeed: no random source: {e}"),
            "internal",
            None,
        )
    })?;
    Ok(u32::from_le_bytes(b))
}

/// The warm-up of a scenario of `duration` s that gives none: the core's
/// one rule (`scenario::default_warmup`; docs/API.md under
/// `defaultWarmup`), for the page's form.
#[wasm_bindgen(js_name = defaultWarmup)]
pub fn default_warmup(duration: f64) -> f64 {
    crate::experiment::scenario::default_warmup(duration)
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

// ---------------------------------------------------------------------------
// The paper's studies (src/study.rs), in sequence; the grid and the
// scenarios are exposed so that a page can spread them over workers.

/// The window grid of a sweep.
#[derive(serde::Deserialize, Serialize, Default)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct Grid {
    #[serde(skip_serializing_if = "Option::is_none")]
    sh_windows: Option<Vec<usize>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ml_windows: Option<Vec<usize>>,
}

/// The paper's window grid (Section 3.1, Tables 4-5):
/// `{shWindows: [50, 250, 500, 750], mlWindows: [50, 250, 500]}`.
#[wasm_bindgen(js_name = sweepGrid, unchecked_return_type = "Required<SweepGrid>")]
pub fn sweep_grid() -> Result<JsValue, JsValue> {
    hook();
    to_js(&Grid {
        sh_windows: Some(study::SWEEP_SH.to_vec()),
        ml_windows: Some(study::SWEEP_ML.to_vec()),
    })
}

/// The base scenario of a window study on a preset and a named sensor set
/// (the paper's defaults, errorEKF and AerrorEKF_SH).
#[wasm_bindgen(js_name = sweepScenario, unchecked_return_type = "Scenario")]
pub fn sweep_scenario(mechanism: &str, sensors: &str) -> Result<JsValue, JsValue> {
    hook();
    to_js(&study::sweep_scenario(mechanism, sensors))
}

/// The window study of a scenario: AerrorEKF_SH at every (shWindow,
/// mlWindow) of `grid` (default: `sweepGrid()`) and errorEKF, all on the
/// same three simulations, in sequence. To use several workers, give each
/// a part of the grid and merge the `cells`.
#[wasm_bindgen(js_name = runSweep, unchecked_return_type = "Sweep")]
pub fn run_sweep(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
    #[wasm_bindgen(js_name = onProgress)] on_progress: Option<ProgressCallback>,
    grid: Option<SweepGridArg>,
) -> Result<JsValue, JsValue> {
    hook();
    let mut monitor = JsMonitor::new(on_progress)?;
    let grid = read_optional::<Grid>(grid.map(Into::into), "grid")?;
    let (scenario, _) = scenario_and_setup(&scenario)?;
    let sh = grid.sh_windows.unwrap_or_else(|| study::SWEEP_SH.to_vec());
    let ml = grid.ml_windows.unwrap_or_else(|| study::SWEEP_ML.to_vec());
    let sweep = study::run_sweep(&scenario, &sh, &ml, &mut monitor).map_err(|e| match e {
        // The scenario is valid (checked above), so invalid input is
        // the grid's: study::run_sweep names its fields.
        Error::Invalid(_) => monitor.error(&e.within("grid")),
        e => monitor.error(&e),
    })?;
    let out = with_markdown(to_js(&sweep)?, &study::sweep_markdown(&sweep));
    monitor.done();
    Ok(out)
}

/// The scenarios of the paper's comparison (Section 3.2): both mechanisms
/// x the four sensor sets, the three methods, 180 s each.
#[wasm_bindgen(js_name = paperScenarios, unchecked_return_type = "Scenario[]")]
pub fn paper_scenarios() -> Result<JsValue, JsValue> {
    hook();
    to_js(&study::paper_scenarios())
}

/// The paper's comparison in sequence (summaries only; long: 8 runs of
/// 180 s). To use several workers, run `paperScenarios()` with
/// `runScenario(s, cb, {maxPoints: 2})` instead.
#[wasm_bindgen(js_name = runPaper, unchecked_return_type = "PaperStudy")]
pub fn run_paper(
    #[wasm_bindgen(js_name = onProgress)] on_progress: Option<ProgressCallback>,
) -> Result<JsValue, JsValue> {
    hook();
    let mut monitor = JsMonitor::new(on_progress)?;
    let paper = study::run_paper(&mut monitor).map_err(|e| monitor.error(&e))?;
    let out = with_markdown(to_js(&paper)?, &study::paper_markdown(&paper));
    monitor.done();
    Ok(out)
}

/// What the paper reports: Tables 4-5 (lag-1 autocorrelations of the
/// window study), Figure 16 (cost ratios), the encoder noise.
#[wasm_bindgen(js_name = paperReference, unchecked_return_type = "PaperReference")]
pub fn paper_reference() -> Result<JsValue, JsValue> {
    hook();
    to_js(&study::paper_reference())
}

fn with_markdown(value: JsValue, markdown: &str) -> JsValue {
    set(&value, "markdown", &JsValue::from_str(markdown));
    value
}

/// The arguments of `historyColumns`.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct ColumnsOf {
    labels: Labels,
    methods: Vec<Method>,
    /// Whether the run smoothed (its smoothing methods' smoothed columns).
    #[serde(default)]
    smooth: bool,
}

/// The columns of a run's history as `mbkf run --history` names them
/// (without its readings, which a `RunResult` does not carry): `{name,
/// path}` in the CLI's order, `path` the dotted path of the series in
/// `result.history` (`truth.position.0`, `methods.1.psi.2`).
#[wasm_bindgen(js_name = historyColumns, unchecked_return_type = "HistoryColumn[]")]
pub fn history_columns(
    #[wasm_bindgen(
        unchecked_param_type = "{ labels: Labels; methods: MethodName[]; smooth?: boolean }"
    )]
    of: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let of = read_with(&of, "", "an object {labels, methods}", |t| {
        parse_located::<ColumnsOf>(t, "")
    })
    .map_err(|e| parse_error_to_js(&e))?;
    let list: Vec<HistoryColumn> = columns::history_columns(&of.labels, &of.methods, 0, of.smooth)
        .into_iter()
        .filter_map(|c| {
            c.series
                .js_path()
                .map(|path| HistoryColumn { name: c.name, path })
        })
        .collect();
    to_js(&list)
}

#[derive(Serialize)]
struct HistoryColumn {
    name: String,
    path: String,
}

/// One method's observer time, for `costRatios`.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase")]
struct Timed {
    method: Method,
    observer_seconds: f64,
}

/// The cost ratios of method summaries (`{method, observerSeconds}`, e.g.
/// from runs split over workers): each observer time relative to
/// errorEKF's, null when errorEKF is not among them. Unknown fields of the
/// summaries are ignored.
#[wasm_bindgen(js_name = costRatios, unchecked_return_type = "(number | null)[]")]
pub fn cost_ratios(
    #[wasm_bindgen(
        unchecked_param_type = "Pick<MethodSummary, \"method\" | \"observerSeconds\">[]"
    )]
    summaries: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let list = read_with(&summaries, "", "a list of method summaries", |t| {
        parse_located::<Vec<Timed>>(t, "")
    })
    .map_err(|e| parse_error_to_js(&e))?;
    let timed: Vec<_> = list
        .iter()
        .map(|t| (t.method, t.observer_seconds))
        .collect();
    to_js(&run::cost_ratios(&timed))
}

/// The sensors of a scenario on its mechanism: a named set expanded by the
/// core's rule (`model::sensors::named_set`), with its errors (a set the
/// linkage cannot carry names `sensors`), or the custom list as given.
#[wasm_bindgen(js_name = sensorSpecs, unchecked_return_type = "SensorSpec[]")]
pub fn sensor_specs(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let s = read_scenario(&scenario).map_err(|e| parse_error_to_js(&e))?;
    let description = s.linkage().map_err(|e| error_to_js(&e))?;
    let linkage = Linkage::new(&description).map_err(|e| error_to_js(&e.within("mechanism")))?;
    let specs = scenario::sensor_specs(&s.sensors, &linkage).map_err(|e| error_to_js(&e))?;
    to_js(&specs)
}
