//! The WebAssembly API (wasm-bindgen): the same core and scenario format
//! as the CLI, for the browser, bundlers and Node. See `docs/API.md`.
//!
//! - Structured values (scenarios, presets, summaries) cross the boundary
//!   as plain JS objects (camelCase, the same as the JSON).
//! - Long series (histories, periodograms) cross as `Float64Array`s.
//! - Every failure is thrown as a JS `Error` whose message names the
//!   field; invalid input also carries `kind` and a `problems` array of
//!   `{path, message}`. Input is validated so that no panic can happen;
//!   `console_error_panic_hook` is installed once as a safety net.
//!
//! Scenarios given as objects are turned into JSON (`JSON.stringify`, with
//! non-finite numbers kept as the strings "NaN"/"Infinity" so that their
//! error names the field) and parsed by the same serde code as the CLI:
//! unknown fields are rejected and the numbers are exactly those the
//! native build reads from the same JSON.

use crate::error::{Error, FieldError};
use crate::experiment::run::{
    self, Monitor, Motion, RunResult, ThreeSimulations, MAX_HISTORY_POINTS,
};
use crate::experiment::scenario::{
    Mechanism, Scenario, MAX_ANGLE_ERROR, MAX_DT, MAX_SCALE, MAX_SH_THRESHOLD, MAX_STEPS,
    MAX_VARIANCE, MIN_STEPS,
};
use crate::experiment::simulation::Setup;
use crate::filter::{Method, Observer};
use crate::model::linkage::limits::{MAX_DAMPING, MAX_GRAVITY, MAX_TORQUE, MAX_VELOCITY};
use crate::model::linkage::{presets, Linkage, PointRef};
use crate::model::sensors::{self, SensorSpec};
use crate::study;
use js_sys::{Array, Float64Array, Function, JsString, Object, Reflect};
use serde::Serialize;
use wasm_bindgen::prelude::*;

// ---------------------------------------------------------------------------
// Clock, errors, conversions

#[wasm_bindgen]
extern "C" {
    /// `performance.now()` (ms): browsers, workers and Node all have it.
    #[wasm_bindgen(js_namespace = ["globalThis", "performance"], js_name = now)]
    fn performance_now() -> f64;

    /// `(fraction, stage) => boolean | void` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "ProgressCallback")]
    pub type ProgressCallback;

    /// `{maxPoints?}` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "RunOptions")]
    pub type RunOptionsArg;

    /// `{shWindows?, mlWindows?}` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "SweepGrid")]
    pub type SweepGridArg;

    /// A method name (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "MethodName")]
    pub type MethodNameArg;
}

fn now_seconds() -> f64 {
    performance_now() / 1000.0
}

fn hook() {
    console_error_panic_hook::set_once();
}

fn set(target: &JsValue, key: &str, value: &JsValue) {
    // Setting a property of a fresh plain object cannot fail.
    let _ = Reflect::set(target, &JsValue::from_str(key), value);
}

/// A plain object built key by key.
struct Obj(Object);

impl Obj {
    fn new() -> Self {
        Obj(Object::new())
    }
    fn with(self, key: &str, value: impl Into<JsValue>) -> Self {
        set(&self.0, key, &value.into());
        self
    }
    fn into_js(self) -> JsValue {
        self.0.into()
    }
}

fn f64_array(v: &[f64]) -> JsValue {
    Float64Array::from(v).into()
}

fn series(v: &[Vec<f64>]) -> JsValue {
    v.iter().map(|s| f64_array(s)).collect::<Array>().into()
}

/// Serializes `value` as a plain JS object (maps as objects, `None` as
/// null, NaN kept as NaN).
fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| {
            js_error(
                &format!("internal: cannot convert a result to JS: {e}"),
                "internal",
                None,
            )
        })
}

fn js_error(message: &str, kind: &str, problems: Option<&[FieldError]>) -> JsValue {
    let err = js_sys::Error::new(message);
    set(&err, "kind", &JsValue::from_str(kind));
    if let Some(list) = problems {
        let arr: Array = list
            .iter()
            .map(|p| {
                Obj::new()
                    .with("path", p.path.as_str())
                    .with("message", p.message.as_str())
                    .into_js()
            })
            .collect();
        set(&err, "problems", &arr);
    }
    err.into()
}

/// The JS `Error` of a core error: `kind` is "invalid", "parse",
/// "numerical" or "cancelled"; invalid and parse errors carry `problems`.
fn error_to_js(e: &Error) -> JsValue {
    let message = e.to_string();
    match e {
        Error::Invalid(list) => js_error(&message, "invalid", Some(list)),
        Error::Parse(_) => js_error(&message, "parse", None),
        Error::Numerical { .. } => js_error(&message, "numerical", None),
        Error::Cancelled => js_error(&message, "cancelled", None),
    }
}

fn parse_error_to_js(fe: &FieldError) -> JsValue {
    js_error(&fe.to_string(), "parse", Some(std::slice::from_ref(fe)))
}

// ---------------------------------------------------------------------------
// Scenario input

/// Parses `text` as a `T`; a failure is one problem at the path serde
/// reports ("" for the whole document), under `prefix`.
fn parse_json<T: serde::de::DeserializeOwned>(text: &str, prefix: &str) -> Result<T, FieldError> {
    let located = |path: String, message: String| {
        let path = clean_path(&path);
        let path = match (prefix.is_empty(), path.is_empty()) {
            (true, _) => path,
            (false, true) => prefix.to_string(),
            (false, false) => format!("{prefix}.{path}"),
        };
        FieldError::new(path, message)
    };
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| located(e.path().to_string(), e.into_inner().to_string()))?;
    // `deserialize` stops after the value: reject trailing characters.
    de.end()
        .map_err(|e| located(String::new(), e.to_string()))?;
    Ok(value)
}

/// A `T` from a JS object or a JSON string.
fn read_js<T: serde::de::DeserializeOwned>(
    input: &JsValue,
    prefix: &str,
    what: &str,
) -> Result<T, FieldError> {
    if let Some(text) = input.as_string() {
        return parse_json(&text, prefix);
    }
    if input.is_undefined() || input.is_function() || input.is_symbol() {
        return Err(FieldError::new(prefix, format!("expected {what}")));
    }
    parse_json(&stringify(input, prefix)?, prefix)
}

/// A field path as the API reports it: no leading dot, no unknown
/// segments ("?" where serde cannot name the key), "" for the whole input.
fn clean_path(path: &str) -> String {
    let mut p = path.trim_start_matches('.');
    while let Some(rest) = p.strip_suffix(".?") {
        p = rest;
    }
    if p == "?" {
        p = "";
    }
    p.to_string()
}

fn clean_paths(e: Error) -> Error {
    match e {
        Error::Invalid(list) => Error::Invalid(
            list.into_iter()
                .map(|f| FieldError {
                    path: clean_path(&f.path),
                    message: f.message,
                })
                .collect(),
        ),
        other => other,
    }
}

/// JSON text of a JS value, keeping non-finite numbers as strings so
/// that they are reported at their field instead of as `null`.
fn stringify(value: &JsValue, prefix: &str) -> Result<String, FieldError> {
    let mut replacer = |_key: JsString, v: JsValue| -> Result<Option<JsValue>, JsError> {
        Ok(Some(match v.as_f64() {
            Some(x) if x.is_nan() => JsValue::from_str("NaN"),
            Some(x) if x.is_infinite() => {
                JsValue::from_str(if x > 0.0 { "Infinity" } else { "-Infinity" })
            }
            _ => v,
        }))
    };
    match js_sys::JSON::stringify_with_replacer_func(value, &mut replacer, None) {
        Ok(s) => s
            .as_string()
            .ok_or_else(|| FieldError::new(prefix, "cannot be converted to JSON")),
        Err(e) => {
            let why = e
                .dyn_ref::<js_sys::Error>()
                .map_or_else(|| format!("{e:?}"), |e| String::from(e.message()));
            Err(FieldError::new(
                prefix,
                format!("cannot be converted to JSON: {why}"),
            ))
        }
    }
}

/// A scenario from a JS object or a JSON string.
fn read_scenario(input: &JsValue) -> Result<Scenario, FieldError> {
    read_js(input, "", "a scenario object or a JSON string")
}

/// Without the core's "filter.plantNoise: required for a custom linkage"
/// when the mechanism is merely an unknown preset name (the real problem,
/// at `mechanism`, is reported too).
fn drop_spurious(scenario: &Scenario, e: Error) -> Error {
    let unknown_preset =
        matches!(&scenario.mechanism, Mechanism::Preset(name) if presets::by_name(name).is_none());
    match e {
        Error::Invalid(list) if unknown_preset && list.len() > 1 => Error::Invalid(
            list.into_iter()
                .filter(|f| {
                    !(f.path == "filter.plantNoise"
                        && f.message.starts_with("required for a custom linkage"))
                })
                .collect(),
        ),
        other => other,
    }
}

/// Everything `Setup::new` checks (assembly of both linkages included),
/// with every problem naming its field.
fn check(scenario: &Scenario) -> Result<Setup, Error> {
    Setup::new(scenario).map_err(|e| drop_spurious(scenario, clean_paths(e)))
}

fn scenario_and_setup(input: &JsValue) -> Result<(Scenario, Setup), JsValue> {
    let scenario = read_scenario(input).map_err(|e| parse_error_to_js(&e))?;
    let setup = check(&scenario).map_err(|e| error_to_js(&e))?;
    Ok((scenario, setup))
}

// ---------------------------------------------------------------------------
// Progress

/// A monitor calling a JS `onProgress(fraction, stage)` at most every
/// `THROTTLE` seconds; `false` from the callback cancels, an exception in
/// it cancels and is re-thrown to the caller.
struct JsMonitor {
    callback: Option<Function>,
    last: f64,
    thrown: Option<JsValue>,
}

const THROTTLE: f64 = 0.05;

impl JsMonitor {
    fn new(callback: Option<ProgressCallback>) -> Result<Self, JsValue> {
        let callback = match callback.map(JsValue::from) {
            None => None,
            Some(f) if f.is_undefined() || f.is_null() => None,
            Some(f) if f.is_function() => Some(f.unchecked_into::<Function>()),
            Some(_) => {
                let fe = FieldError::new("onProgress", "must be a function");
                return Err(js_error(&fe.to_string(), "invalid", Some(&[fe])));
            }
        };
        Ok(Self {
            callback,
            last: now_seconds(),
            thrown: None,
        })
    }

    fn call(&mut self, fraction: f64, stage: &str) -> bool {
        let Some(cb) = &self.callback else {
            return true;
        };
        self.last = now_seconds();
        match cb.call2(
            &JsValue::NULL,
            &JsValue::from_f64(fraction),
            &JsValue::from_str(stage),
        ) {
            Ok(v) => v.as_bool() != Some(false),
            Err(e) => {
                self.thrown = Some(e);
                false
            }
        }
    }

    /// The final report (1, "done"); its return value is ignored.
    fn done(&mut self) {
        self.call(1.0, "done");
    }

    /// The JS error of a core error, or what the callback threw.
    fn error(&mut self, e: &Error) -> JsValue {
        match (e, self.thrown.take()) {
            (Error::Cancelled, Some(thrown)) => thrown,
            _ => error_to_js(e),
        }
    }
}

impl Monitor for JsMonitor {
    fn progress(&mut self, fraction: f64, stage: &str) -> bool {
        if self.callback.is_none() || now_seconds() - self.last < THROTTLE {
            return true;
        }
        self.call(fraction.clamp(0.0, 1.0), stage)
    }

    fn now(&self) -> f64 {
        now_seconds()
    }
}

// ---------------------------------------------------------------------------
// Functions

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
        Ok(s) => match check(&s) {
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
    hook();
    let mut monitor = JsMonitor::new(on_progress)?;
    let options = read_optional::<RunOptions>(options.map(Into::into), "options")?;
    let max_points = options.max_points.unwrap_or(MAX_HISTORY_POINTS);
    if !(2..=MAX_HISTORY_POINTS).contains(&max_points) {
        let fe = FieldError::new(
            "options.maxPoints",
            format!("must be between 2 and {MAX_HISTORY_POINTS} (got {max_points})"),
        );
        return Err(js_error(&fe.to_string(), "invalid", Some(&[fe])));
    }
    let (scenario, _) = scenario_and_setup(&scenario)?;
    let result = run::run(&scenario, max_points, &mut monitor).map_err(|e| monitor.error(&e))?;
    let out = run_result_to_js(&result)?;
    monitor.done();
    Ok(out)
}

/// Options of `runScenario`.
#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct RunOptions {
    /// Samples kept per history series (2 ..= MAX_HISTORY_POINTS).
    max_points: Option<usize>,
}

/// An optional argument read like a scenario (undefined/null: default).
fn read_optional<T: serde::de::DeserializeOwned + Default>(
    v: Option<JsValue>,
    name: &str,
) -> Result<T, JsValue> {
    match v {
        None => Ok(T::default()),
        Some(v) if v.is_undefined() || v.is_null() => Ok(T::default()),
        Some(v) => read_js(&v, name, "an object").map_err(|e| parse_error_to_js(&e)),
    }
}

/// A `RunResult` as JS: the summaries by serde, the histories as typed
/// arrays.
pub fn run_result_to_js(r: &RunResult) -> Result<JsValue, JsValue> {
    let h = &r.history;
    let methods: Array = h
        .methods
        .iter()
        .map(|m| {
            let periodograms: Array = m
                .periodograms
                .iter()
                .map(|p| match p {
                    None => JsValue::NULL,
                    Some(p) => Obj::new()
                        .with("frequencies", f64_array(&p.frequencies))
                        .with("values", f64_array(&p.values))
                        .with("band", p.band)
                        .with("ksDistance", p.ks_distance)
                        .into_js(),
                })
                .collect();
            Obj::new()
                .with("method", m.method.name())
                .with("motion", motion_to_js(&m.motion))
                .with("innovation", series(&m.innovation))
                .with("plantNoise", series(&m.plant_noise))
                .with("psi", series(&m.psi))
                .with("covariance", series(&m.covariance))
                .with("periodograms", periodograms)
                .into_js()
        })
        .collect();
    let history = Obj::new()
        .with("stride", h.stride as f64)
        .with("time", f64_array(&h.time))
        .with("truth", motion_to_js(&h.truth))
        .with("model", motion_to_js(&h.model))
        .with("methods", methods);
    Ok(Obj::new()
        .with("scenario", to_js(&r.scenario)?)
        .with("labels", to_js(&r.labels)?)
        .with("methods", to_js(&r.methods)?)
        .with("history", history.into_js())
        .into_js())
}

fn motion_to_js(m: &Motion) -> JsValue {
    Obj::new()
        .with("position", series(&m.position))
        .with("velocity", series(&m.velocity))
        .with("acceleration", series(&m.acceleration))
        .with("force", series(&m.force))
        .with("coordinates", series(&m.coordinates))
        .into_js()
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
    let sweep = study::run_sweep(&scenario, &sh, &ml, &mut monitor)
        .map_err(|e| monitor.error(&grid_paths(e)))?;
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

/// The window problems of a sweep, at the grid's fields.
fn grid_paths(e: Error) -> Error {
    match e {
        Error::Invalid(list) => Error::Invalid(
            list.into_iter()
                .map(|f| {
                    let path = match f.path.as_str() {
                        "shWindows" | "filter.shWindow" => "grid.shWindows".to_string(),
                        "mlWindows" | "filter.mlWindow" => "grid.mlWindows".to_string(),
                        other => clean_path(other),
                    };
                    FieldError {
                        path,
                        message: f.message,
                    }
                })
                .collect(),
        ),
        other => other,
    }
}

fn with_markdown(value: JsValue, markdown: &str) -> JsValue {
    set(&value, "markdown", &JsValue::from_str(markdown));
    value
}

// ---------------------------------------------------------------------------
// Presets

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PresetsValue {
    mechanisms: Vec<MechanismInfo>,
    sensor_sets: Vec<SensorSetInfo>,
    sensor_kinds: Vec<SensorKindInfo>,
    methods: Vec<&'static str>,
    method_details: Vec<MethodInfo>,
    parameters: Vec<Parameter>,
    bar_error_parameters: Vec<Parameter>,
    model_error_kinds: Vec<ModelErrorKind>,
    limits: Limits,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Limits {
    max_steps: usize,
    min_steps: usize,
    max_history_points: usize,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MechanismInfo {
    name: String,
    description: crate::model::linkage::LinkageDescription,
    plant_noise: f64,
    dofs: Vec<String>,
    bars: Vec<BarInfo>,
    points: Vec<PointInfo>,
    /// Coordinate labels, in the order of `q` and of `Motion.coordinates`.
    coordinates: Vec<String>,
    sensor_sets: Vec<NamedSensors>,
}

#[derive(Serialize)]
struct BarInfo {
    name: String,
    from: String,
    to: String,
    length: f64,
    mass: f64,
}

#[derive(Serialize)]
struct PointInfo {
    name: String,
    x: f64,
    y: f64,
    fixed: bool,
}

#[derive(Serialize)]
struct NamedSensors {
    name: &'static str,
    sensors: Vec<SensorSpec>,
}

#[derive(Serialize)]
struct SensorSetInfo {
    name: &'static str,
    label: &'static str,
    help: &'static str,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SensorKindInfo {
    kind: &'static str,
    label: &'static str,
    unit: &'static str,
    default_std: f64,
    fields: Vec<SensorField>,
}

#[derive(Serialize)]
struct SensorField {
    name: &'static str,
    label: &'static str,
    /// "integer" (a DOF index), "number" or "bar" (a bar name).
    #[serde(rename = "type")]
    ty: &'static str,
    unit: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    default: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<f64>,
    help: &'static str,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MethodInfo {
    name: &'static str,
    label: &'static str,
    adapts: bool,
    shapes: bool,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct ModelErrorKind {
    name: &'static str,
    label: &'static str,
    help: &'static str,
    parameters: Vec<&'static str>,
}

/// One scalar field of the scenario with its valid range (the ranges of
/// `Scenario::check_ranges`; `maxField`: the bound is that field's value).
#[derive(Serialize, Clone, Debug)]
#[serde(rename_all = "camelCase")]
pub struct Parameter {
    pub path: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
    /// null: none (optional field, or the preset's value).
    pub default: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub exclusive_min: bool,
    pub exclusive_max: bool,
    /// The upper bound is the value of another field (e.g. "duration").
    pub max_field: Option<&'static str>,
    pub integer: bool,
    /// Whether the field may be absent.
    pub optional: bool,
    pub help: &'static str,
}

struct P(Parameter);

impl P {
    fn new(
        path: &'static str,
        label: &'static str,
        unit: &'static str,
        default: Option<f64>,
        help: &'static str,
    ) -> Self {
        P(Parameter {
            path,
            label,
            unit,
            default,
            min: None,
            max: None,
            exclusive_min: false,
            exclusive_max: false,
            max_field: None,
            integer: false,
            optional: false,
            help,
        })
    }
    fn min(mut self, v: f64, exclusive: bool) -> Self {
        self.0.min = Some(v);
        self.0.exclusive_min = exclusive;
        self
    }
    fn max(mut self, v: f64, exclusive: bool) -> Self {
        self.0.max = Some(v);
        self.0.exclusive_max = exclusive;
        self
    }
    fn max_field(mut self, f: &'static str, exclusive: bool) -> Self {
        self.0.max_field = Some(f);
        self.0.exclusive_max = exclusive;
        self
    }
    /// |value| <= limit.
    fn magnitude(self, limit: f64) -> Self {
        self.min(-limit, false).max(limit, false)
    }
    fn integer(mut self) -> Self {
        self.0.integer = true;
        self
    }
    fn optional(mut self) -> Self {
        self.0.optional = true;
        self
    }
}

/// Every scalar field of a scenario, with its default and valid range.
pub fn parameters() -> Vec<Parameter> {
    let d = Scenario::default();
    let (f, e) = (&d.filter, &d.model_errors);
    vec![
        P::new("dt", "Integration step", "s", Some(d.dt), "Step of the trapezoidal integrator and of the observer; readings come every sampleEvery steps.").min(0.0, true).max(MAX_DT, false),
        P::new("duration", "Duration", "s", Some(d.duration), "Simulated time: at least limits.minSteps and at most limits.maxSteps steps of dt.").min(0.0, true),
        P::new("warmup", "Warm-up", "s", Some(d.warmup), "Statistics use t >= warmup (lets the adaptive methods settle); must be less than the duration.").min(0.0, false).max_field("duration", true),
        P::new("seed", "Noise seed", "", Some(f64::from(d.seed)), "Seed of the sensor noise: the same seed gives the same readings on every platform.").min(0.0, false).max(f64::from(u32::MAX), false).integer(),
        P::new("sampleEvery", "Steps between readings", "", Some(d.sample_every as f64), "1: a reading every step (200 Hz at dt = 5 ms).").min(1.0, false).integer(),
        P::new("filter.plantNoise", "Plant noise (errorEKF)", "rad^2/s^4", None, "Variance of each DOF's acceleration noise: the errorEKF's hand-tuned value and the adaptive methods' start. Absent: the preset's tuned value (required for a custom linkage).").min(0.0, true).max(MAX_VARIANCE, false).optional(),
        P::new("filter.initialCovariance", "Initial covariance P0", "", Some(f.initial_covariance), "P0 = p0 I.").min(0.0, true).max(MAX_VARIANCE, false),
        P::new("filter.mlWindow", "ML window N", "corrections", Some(f.ml_window as f64), "Window of the maximum-likelihood plant-noise estimate (AerrorEKF, AerrorEKF_SH); at most the number of readings of the run.").min(2.0, false).max_field("readings", false).integer(),
        P::new("filter.shWindow", "Shaping window n", "innovations", Some(f.sh_window as f64), "Window of the innovation's lag-1 autocorrelation (AerrorEKF_SH); at most the number of readings of the run.").min(2.0, false).max_field("readings", false).integer(),
        P::new("filter.initialPsi", "Initial psi", "", Some(f.initial_psi), "Initial shaping weight of every state (AerrorEKF_SH).").min(0.0, false).max(1.0, false),
        P::new("filter.shThreshold", "Shaping threshold", "1/sqrt(n)", Some(f.sh_threshold), "Autocorrelations within threshold/sqrt(n) count as white (1.96: the 95% band).").min(0.0, false).max(MAX_SH_THRESHOLD, false),
        P::new("modelErrors.gravity", "Gravity error", "m/s^2", Some(e.gravity), "Model gravity minus true gravity along y: +1 gives the model -8.81 for a true -9.81.").magnitude(MAX_GRAVITY),
        P::new("modelErrors.initialAngle", "Initial-angle error", "rad", Some(e.initial_angle), "Added to every DOF's initial angle in the model.").magnitude(MAX_ANGLE_ERROR),
        P::new("modelErrors.initialVelocity", "Initial-velocity error", "rad/s", Some(e.initial_velocity), "Added to every DOF's initial velocity in the model.").magnitude(MAX_VELOCITY),
        P::new("modelErrors.damping", "Unmodelled damping", "N m s/rad", Some(e.damping), "Viscous damping at every DOF of the real mechanism that the model lacks.").min(0.0, false).max(MAX_DAMPING, false),
        P::new("modelErrors.torque", "Unmodelled torque", "N m", Some(e.torque), "Constant torque at every DOF of the real mechanism that the model lacks.").magnitude(MAX_TORQUE),
        P::new("modelErrors.onset.time", "Fault onset time", "s", None, "When a fault (extra damping and torque) appears in the real mechanism; absent: no fault.").min(0.0, false).max_field("duration", false).optional(),
        P::new("modelErrors.onset.damping", "Fault damping", "N m s/rad", Some(0.0), "Extra viscous damping at every DOF from the onset on.").min(0.0, false).max(MAX_DAMPING, false).optional(),
        P::new("modelErrors.onset.torque", "Fault torque", "N m", Some(0.0), "Extra constant torque at every DOF from the onset on.").magnitude(MAX_TORQUE).optional(),
    ]
    .into_iter()
    .map(|p| p.0)
    .collect()
}

/// The fields of one entry of `modelErrors.bars` (paths relative to it).
pub fn bar_error_parameters() -> Vec<Parameter> {
    vec![
        P::new(
            "massScale",
            "Mass factor",
            "",
            Some(1.0),
            "The model's mass is the true mass times this factor.",
        )
        .min(0.0, true)
        .max(MAX_SCALE, false),
        P::new(
            "lengthScale",
            "Length factor",
            "",
            Some(1.0),
            "The model's length is the true length times this factor.",
        )
        .min(0.0, true)
        .max(MAX_SCALE, false),
    ]
    .into_iter()
    .map(|p| p.0)
    .collect()
}

fn mechanism_info(name: &str) -> Option<MechanismInfo> {
    let description = presets::by_name(name)?;
    let linkage = Linkage::new(&description).ok()?;
    let state = Setup::initial_state(&linkage, name).ok()?;
    let points = description
        .points
        .iter()
        .zip(&linkage.points)
        .map(|(p, r)| {
            let [x, y] = r.get(&state.q, true);
            PointInfo {
                name: p.name.clone(),
                x,
                y,
                fixed: matches!(r, PointRef::Fixed(_)),
            }
        })
        .collect();
    let bars = linkage
        .bars
        .iter()
        .zip(&description.bars)
        .map(|(b, d)| BarInfo {
            name: b.name.clone(),
            from: d.from.clone(),
            to: d.to.clone(),
            length: b.length,
            mass: b.mass,
        })
        .collect();
    let sensor_sets = sensors::SET_NAMES
        .iter()
        .filter_map(|&set| {
            sensors::named_set(set, &linkage)
                .ok()
                .map(|sensors| NamedSensors { name: set, sensors })
        })
        .collect();
    Some(MechanismInfo {
        name: name.to_string(),
        plant_noise: presets::tuned_plant_noise(name).unwrap_or(f64::NAN),
        dofs: linkage
            .dofs
            .iter()
            .map(|d| linkage.bars[d.bar].name.clone())
            .collect(),
        bars,
        points,
        coordinates: linkage.coordinate_labels(),
        sensor_sets,
        description,
    })
}

fn presets_value() -> PresetsValue {
    let std_field = |default: f64, unit: &'static str| SensorField {
        name: "std",
        label: "Noise std",
        ty: "number",
        unit,
        default: Some(default),
        min: Some(0.0),
        help: "Standard deviation of the reading noise (> 0); default: the paper's Table 3.",
    };
    let bar_field = SensorField {
        name: "bar",
        label: "Bar",
        ty: "bar",
        unit: "",
        default: None,
        min: None,
        help: "The name of the bar carrying the sensor.",
    };
    PresetsValue {
        mechanisms: presets::NAMES.iter().filter_map(|n| mechanism_info(n)).collect(),
        sensor_sets: vec![
            SensorSetInfo { name: "encoder", label: "Encoder on each crank", help: "The angle of every DOF (rad)." },
            SensorSetInfo { name: "gyro-crank", label: "Gyroscope on each crank", help: "The angular velocity of every DOF bar (rad/s)." },
            SensorSetInfo { name: "gyro-coupler", label: "Gyroscope on each coupler", help: "The angular velocity of the bar hinged at each crank's tip (rad/s)." },
            SensorSetInfo { name: "accelerometers", label: "Accelerometers at each crank tip", help: "Normal and longitudinal specific force at each crank's tip (m/s^2)." },
        ],
        sensor_kinds: vec![
            SensorKindInfo {
                kind: "encoder",
                label: "Encoder",
                unit: "rad",
                default_std: sensors::ENCODER_STD,
                fields: vec![
                    SensorField { name: "dof", label: "DOF", ty: "integer", unit: "", default: Some(0.0), min: Some(0.0), help: "The index (0-based) of the DOF whose angle is read." },
                    std_field(sensors::ENCODER_STD, "rad"),
                ],
            },
            SensorKindInfo {
                kind: "gyroscope",
                label: "Gyroscope",
                unit: "rad/s",
                default_std: sensors::GYROSCOPE_STD,
                fields: vec![
                    SensorField { help: "The bar whose angular velocity is read.", ..bar_field },
                    std_field(sensors::GYROSCOPE_STD, "rad/s"),
                ],
            },
            SensorKindInfo {
                kind: "accelerometer",
                label: "Accelerometer",
                unit: "m/s^2",
                default_std: sensors::ACCELEROMETER_STD,
                fields: vec![
                    SensorField { name: "bar", label: "Bar", ty: "bar", unit: "", default: None, min: None, help: "The bar carrying the accelerometer." },
                    SensorField { name: "distance", label: "Distance", ty: "number", unit: "m", default: None, min: Some(0.0), help: "From the bar's `from` point, between 0 and the bar's length." },
                    SensorField { name: "axisAngle", label: "Axis angle", ty: "number", unit: "rad", default: Some(0.0), min: None, help: "The axis from the bar direction: 0 along the bar, pi/2 normal to it." },
                    std_field(sensors::ACCELEROMETER_STD, "m/s^2"),
                ],
            },
        ],
        methods: Method::ALL.iter().map(|m| m.name()).collect(),
        method_details: vec![
            MethodInfo { name: "errorEKF", label: "errorEKF (hand-tuned plant noise)", adapts: false, shapes: false },
            MethodInfo { name: "AerrorEKF", label: "AerrorEKF (ML-adaptive plant noise)", adapts: true, shapes: false },
            MethodInfo { name: "AerrorEKF_SH", label: "AerrorEKF_SH (adaptive + shaping filter)", adapts: true, shapes: true },
        ],
        parameters: parameters(),
        bar_error_parameters: bar_error_parameters(),
        model_error_kinds: vec![
            ModelErrorKind { name: "gravity", label: "Gravity", help: "The model's gravity differs from the true one.", parameters: vec!["modelErrors.gravity"] },
            ModelErrorKind { name: "initialAngle", label: "Initial angle", help: "The model starts at wrong angles.", parameters: vec!["modelErrors.initialAngle"] },
            ModelErrorKind { name: "initialVelocity", label: "Initial velocity", help: "The model starts at wrong angular velocities.", parameters: vec!["modelErrors.initialVelocity"] },
            ModelErrorKind { name: "bars", label: "Bar mass and length", help: "Bars of the model with wrong mass or length: entries {bar, massScale, lengthScale} of modelErrors.bars.", parameters: vec!["modelErrors.bars"] },
            ModelErrorKind { name: "damping", label: "Unmodelled damping", help: "Friction in the real mechanism that the model lacks.", parameters: vec!["modelErrors.damping"] },
            ModelErrorKind { name: "torque", label: "Unmodelled torque", help: "A constant torque in the real mechanism that the model lacks.", parameters: vec!["modelErrors.torque"] },
            ModelErrorKind {
                name: "onset",
                label: "Fault during the run",
                help: "Damping and torque that appear in the real mechanism at a given time (to watch the adaptation).",
                parameters: vec!["modelErrors.onset.time", "modelErrors.onset.damping", "modelErrors.onset.torque"],
            },
        ],
        limits: Limits { max_steps: MAX_STEPS, min_steps: MIN_STEPS, max_history_points: MAX_HISTORY_POINTS },
    }
}

// ---------------------------------------------------------------------------
// Step-by-step session

fn method_from_js(method: &JsValue, scenario: &Scenario) -> Result<Method, JsValue> {
    if method.is_undefined() || method.is_null() {
        return Ok(scenario
            .methods
            .first()
            .copied()
            .unwrap_or(Method::ErrorEkf));
    }
    let names = Method::ALL
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ");
    let fe = match method.as_string() {
        Some(name) => match Method::from_name(&name) {
            Some(m) => return Ok(m),
            None => FieldError::new(
                "method",
                format!("unknown method \"{name}\"; methods are {names}"),
            ),
        },
        None => FieldError::new("method", format!("must be a string, one of {names}")),
    };
    Err(js_error(&fe.to_string(), "invalid", Some(&[fe])))
}

/// A step-by-step observer for animations and teaching. The constructor
/// runs the first two simulations and draws the readings; `step()` runs
/// the observer one step on them.
#[wasm_bindgen]
pub struct Session {
    sims: ThreeSimulations,
    observer: Observer,
    method: Method,
    k: usize,
    failed: Option<Error>,
    p_diag: Vec<f64>,
}

#[wasm_bindgen]
impl Session {
    /// `new Session(scenario, method?, onProgress?)`: `method` defaults to
    /// the scenario's first.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
        method: Option<MethodNameArg>,
        #[wasm_bindgen(js_name = onProgress)] on_progress: Option<ProgressCallback>,
    ) -> Result<Session, JsValue> {
        hook();
        let mut monitor = JsMonitor::new(on_progress)?;
        let (scenario, setup) = scenario_and_setup(&scenario)?;
        let method = method_from_js(&method.map_or(JsValue::UNDEFINED, Into::into), &scenario)?;
        let sims = ThreeSimulations::new(setup, 1, &mut monitor).map_err(|e| monitor.error(&e))?;
        let observer = sims.observer(method);
        let p_diag = vec![0.0; 3 * sims.setup.model.g()];
        monitor.done();
        Ok(Session {
            sims,
            observer,
            method,
            k: 0,
            failed: None,
            p_diag,
        })
    }

    /// One step; `false` (and nothing done) at the end of the run.
    pub fn step(&mut self) -> Result<bool, JsValue> {
        Ok(self.step_many(1)? == 1)
    }

    /// Up to `k` steps; returns how many were taken.
    #[wasm_bindgen(js_name = stepMany)]
    pub fn step_many(&mut self, k: u32) -> Result<u32, JsValue> {
        if let Some(e) = &self.failed {
            return Err(error_to_js(e));
        }
        let todo = (k as usize).min(self.sims.setup.steps - self.k);
        for _ in 0..todo {
            let next = self.k + 1;
            if let Err(e) = self
                .observer
                .step(self.sims.reading(next), self.method.name())
            {
                let js = error_to_js(&e);
                self.failed = Some(e);
                return Err(js);
            }
            self.k = next;
        }
        Ok(todo as u32)
    }

    /// Back to time 0 (the same readings).
    pub fn reset(&mut self) {
        self.observer = self.sims.observer(self.method);
        self.k = 0;
        self.failed = None;
    }

    /// Time of the current step (s).
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.k as f64 * self.sims.setup.scenario.dt
    }

    /// The current step (0 at the start).
    #[wasm_bindgen(getter = stepIndex)]
    pub fn step_index(&self) -> u32 {
        self.k as u32
    }

    /// Number of steps of the run.
    #[wasm_bindgen(getter)]
    pub fn steps(&self) -> u32 {
        self.sims.setup.steps as u32
    }

    #[wasm_bindgen(getter)]
    pub fn dt(&self) -> f64 {
        self.sims.setup.scenario.dt
    }

    #[wasm_bindgen(getter, unchecked_return_type = "MethodName")]
    pub fn method(&self) -> String {
        self.method.name().to_string()
    }

    /// Whether a reading was taken at the current step.
    #[wasm_bindgen(getter = hasReading)]
    pub fn has_reading(&self) -> bool {
        self.sims.reading(self.k).is_some()
    }

    /// The reading at the current step, or null.
    #[wasm_bindgen(unchecked_return_type = "Float64Array | null")]
    pub fn reading(&self) -> JsValue {
        self.sims.reading(self.k).map_or(JsValue::NULL, f64_array)
    }

    /// The scenario (as validated, a plain object).
    #[wasm_bindgen(unchecked_return_type = "Scenario")]
    pub fn scenario(&self) -> Result<JsValue, JsValue> {
        to_js(&self.sims.setup.scenario)
    }

    /// Names of the DOFs, sensors and coordinates.
    #[wasm_bindgen(unchecked_return_type = "Labels")]
    pub fn labels(&self) -> Result<JsValue, JsValue> {
        let s = &self.sims.setup;
        to_js(&run::Labels {
            dofs: s
                .truth
                .dofs
                .iter()
                .map(|d| s.truth.bars[d.bar].name.clone())
                .collect(),
            sensors: s
                .truth_sensors
                .specs
                .iter()
                .map(run::sensor_label)
                .collect(),
            sensor_units: s
                .truth_sensors
                .specs
                .iter()
                .map(|x| x.unit().to_string())
                .collect(),
            coordinates: s.truth.coordinate_labels(),
        })
    }

    /// The observer's estimate at the current step.
    #[wasm_bindgen(unchecked_return_type = "SessionState")]
    pub fn state(&mut self) -> JsValue {
        let o = &self.observer;
        let s = o.state();
        let nd = o.model().n_dependent();
        let innovation: Vec<f64> = if self.k > 0 && self.has_reading() {
            o.innovation().to_vec()
        } else {
            vec![f64::NAN; o.innovation().len()]
        };
        o.covariance_diagonal(&mut self.p_diag);
        Obj::new()
            .with("position", f64_array(&s.q[nd..]))
            .with("velocity", f64_array(&s.qd[nd..]))
            .with("acceleration", f64_array(&s.qdd[nd..]))
            .with("force", f64_array(o.force()))
            .with("coordinates", f64_array(&s.q))
            .with("innovation", f64_array(&innovation))
            .with("psi", f64_array(o.psi()))
            .with("plantNoise", f64_array(o.plant_noise()))
            .with("covariance", f64_array(&self.p_diag))
            .into_js()
    }

    /// The ground truth at the current step (force: the reference force).
    #[wasm_bindgen(unchecked_return_type = "SessionTruth")]
    pub fn truth(&self) -> JsValue {
        let t = &self.sims.truth;
        let g = t.g;
        let f = &self.sims.reference_force;
        trajectory_at(t, self.k, Some(&f[self.k * g..(self.k + 1) * g]))
    }

    /// The model with errors, simulated without correction, at the current
    /// step (force: empty).
    #[wasm_bindgen(unchecked_return_type = "SessionTruth")]
    pub fn model(&self) -> JsValue {
        trajectory_at(&self.sims.model, self.k, None)
    }
}

fn trajectory_at(
    t: &crate::experiment::simulation::Trajectory,
    k: usize,
    force: Option<&[f64]>,
) -> JsValue {
    let (g, n) = (t.g, t.n);
    Obj::new()
        .with("position", f64_array(&t.z[k * g..(k + 1) * g]))
        .with("velocity", f64_array(&t.zd[k * g..(k + 1) * g]))
        .with("acceleration", f64_array(&t.zdd[k * g..(k + 1) * g]))
        .with("force", f64_array(force.unwrap_or(&[])))
        .with("coordinates", f64_array(&t.q[k * n..(k + 1) * n]))
        .into_js()
}

// ---------------------------------------------------------------------------
// TypeScript definitions of the structured values (appended to mbkf.d.ts).

#[wasm_bindgen(typescript_custom_section)]
const TYPESCRIPT: &str = r#"
/** The paper's methods. */
export type MethodName = "errorEKF" | "AerrorEKF" | "AerrorEKF_SH";
/** The preset mechanisms. */
export type MechanismName = "four-bar" | "five-bar";
/** The paper's named sensor sets, defined for any linkage from its DOF bars. */
export type SensorSetName = "encoder" | "gyro-crank" | "gyro-coupler" | "accelerometers";

export interface PointSpec {
  name: string;
  /** m; for a moving point, the initial guess for assembly. */
  x: number;
  y: number;
  fixed?: boolean;
}
export interface BarSpec {
  name: string;
  from: string;
  to: string;
  /** kg */
  mass: number;
  /** m; default: the distance between the initial points. */
  length?: number;
}
export interface DofSpec {
  bar: string;
  /** rad; default: the angle of the initial points. */
  angle?: number;
  /** rad/s */
  velocity?: number;
  /** N m s/rad */
  damping?: number;
  /** N m */
  torque?: number;
}
/** A planar linkage of uniform slender bars. */
export interface LinkageDescription {
  name?: string;
  /** m/s^2, default [0, -9.81]. */
  gravity?: [number, number];
  points: PointSpec[];
  bars: BarSpec[];
  dofs: DofSpec[];
}

export type SensorSpec =
  | { kind: "encoder"; /** 0-based DOF index */ dof: number; /** rad */ std?: number }
  | { kind: "gyroscope"; bar: string; /** rad/s */ std?: number }
  | {
      kind: "accelerometer";
      bar: string;
      /** m from the bar's `from` point */
      distance: number;
      /** rad from the bar direction (0 along, pi/2 normal) */
      axisAngle: number;
      /** m/s^2 */
      std?: number;
    };

export interface BarError {
  bar: string;
  massScale?: number;
  lengthScale?: number;
}
export interface Onset {
  /** s */
  time: number;
  /** N m s/rad */
  damping?: number;
  /** N m */
  torque?: number;
}
export interface ModelErrors {
  /** Model gravity minus true gravity along y (m/s^2). */
  gravity?: number;
  /** rad */
  initialAngle?: number;
  /** rad/s */
  initialVelocity?: number;
  bars?: BarError[];
  /** N m s/rad, in the real mechanism only */
  damping?: number;
  /** N m, in the real mechanism only */
  torque?: number;
  onset?: Onset;
}
export interface FilterParams {
  /** rad^2/s^4; absent: the preset's tuned value. */
  plantNoise?: number;
  initialCovariance?: number;
  mlWindow?: number;
  shWindow?: number;
  initialPsi?: number;
  shThreshold?: number;
  /** AerrorEKF_SH's rule for psi: "paper" (default, Eqs. 21-23) or "robust". */
  shapingRule?: "paper" | "robust";
}
/** A three-simulation scenario: every field has a default (the paper's). */
export interface Scenario {
  mechanism?: MechanismName | (string & {}) | LinkageDescription;
  sensors?: SensorSetName | (string & {}) | SensorSpec[];
  methods?: MethodName[];
  modelErrors?: ModelErrors;
  /** s */
  dt?: number;
  /** s */
  duration?: number;
  /** s */
  warmup?: number;
  /** u32 */
  seed?: number;
  sampleEvery?: number;
  filter?: FilterParams;
}

/** One problem with an input, located by a field path such as `filter.mlWindow`. */
export interface FieldError {
  path: string;
  message: string;
}
/** What every function of mbkf throws. */
export interface MbkfError extends Error {
  kind: "invalid" | "parse" | "numerical" | "cancelled" | "internal";
  /** For "invalid" and "parse": every problem. */
  problems?: FieldError[];
}
/** Called at most every 50 ms, and once with (1, "done"); return false to cancel. */
export type ProgressCallback = (fraction: number, stage: string) => boolean | void;

export interface Labels {
  dofs: string[];
  sensors: string[];
  sensorUnits: string[];
  coordinates: string[];
}
export interface Rmse {
  /** rad, per DOF */
  position: number[];
  /** rad/s */
  velocity: number[];
  /** rad/s^2 */
  acceleration: number[];
  /** N m */
  force: number[];
}
export interface Whiteness {
  lag1Autocorrelation: number[];
  ksDistance: number[];
  band: number[];
  samples: number;
}
export interface MethodSummary {
  method: MethodName;
  rmse: Rmse;
  innovation: Whiteness;
  /** Wall time of the observer loop alone (s). */
  observerSeconds: number;
  /** Relative to errorEKF's, when errorEKF ran. */
  costRatio?: number;
}
/** Per-DOF series (one Float64Array per DOF) at the recorded steps. */
export interface Motion {
  position: Float64Array[];
  velocity: Float64Array[];
  acceleration: Float64Array[];
  /** Truth: the reference force; a method: its estimate; model: empty. */
  force: Float64Array[];
  /** Every coordinate of q (labels.coordinates). */
  coordinates: Float64Array[];
}
export interface Periodogram {
  /** cycles per sample */
  frequencies: Float64Array;
  values: Float64Array;
  band: number;
  ksDistance: number;
}
export interface MethodHistory {
  method: MethodName;
  motion: Motion;
  /** Per sensor; NaN at steps without a reading. */
  innovation: Float64Array[];
  /** Per DOF. */
  plantNoise: Float64Array[];
  /** Per state (3g). */
  psi: Float64Array[];
  /** Diagonal of P per state (3g). */
  covariance: Float64Array[];
  /** Per sensor. */
  periodograms: (Periodogram | null)[];
}
export interface History {
  stride: number;
  time: Float64Array;
  truth: Motion;
  model: Motion;
  methods: MethodHistory[];
}
export interface RunResult {
  scenario: Scenario;
  labels: Labels;
  methods: MethodSummary[];
  history: History;
}

/** Options of runScenario. */
export interface RunOptions {
  /** Samples kept per history series, 2 ..= limits.maxHistoryPoints (default the maximum). */
  maxPoints?: number;
}

/** The window grid of a sweep (default: sweepGrid()). */
export interface SweepGrid {
  shWindows?: number[];
  mlWindows?: number[];
}
/** AerrorEKF_SH at one pair of windows. */
export interface SweepCell {
  shWindow: number;
  mlWindow: number;
  rmse: Rmse;
  innovation: Whiteness;
  observerSeconds: number;
}
/** The window study of one scenario (Tables 4-5, Figures 3-5). */
export interface Sweep {
  scenario: Scenario;
  dofs: string[];
  sensorLabels: string[];
  shWindows: number[];
  mlWindows: number[];
  /** Row-major: for each SH window, every ML window. */
  cells: SweepCell[];
  /** The errorEKF on the same simulations. */
  errorEkf: MethodSummary;
  /** The tables as Markdown, with the paper's values where it has them. */
  markdown: string;
}
/** One method on one scenario of the comparison. */
export interface PaperRow {
  mechanism: string;
  sensors: string;
  method: MethodName;
  dofs: string[];
  sensorLabels: string[];
  summary: MethodSummary;
}
/** The comparison of Section 3.2 (Figures 10, 14, 15 and 16). */
export interface PaperStudy {
  rows: PaperRow[];
  markdown: string;
}
export interface ReferenceSweep {
  /** "Table 4", "Table 5" */
  table: string;
  mechanism: string;
  sensors: string;
  shWindows: number[];
  mlWindows: number[];
  /** AerrorEKF_SH, [sensor][sh][ml]. */
  lag1: number[][][];
  /** errorEKF, per sensor. */
  errorEkfLag1: number[];
  decimals: number;
}
export interface ReferenceCost {
  mechanism: string;
  method: MethodName;
  ratio: number;
}
/** What the paper reports as numbers. */
export interface PaperReference {
  sweeps: ReferenceSweep[];
  costRatios: ReferenceCost[];
  /** rad */
  encoderStd: number;
  shWindow: number;
  mlWindow: number;
}

export interface SessionState {
  position: Float64Array;
  velocity: Float64Array;
  acceleration: Float64Array;
  force: Float64Array;
  coordinates: Float64Array;
  /** NaN where no reading was taken at this step. */
  innovation: Float64Array;
  psi: Float64Array;
  plantNoise: Float64Array;
  covariance: Float64Array;
}
export interface SessionTruth {
  position: Float64Array;
  velocity: Float64Array;
  acceleration: Float64Array;
  /** Truth: the reference force; model: empty. */
  force: Float64Array;
  coordinates: Float64Array;
}

export interface BarInfo {
  name: string;
  from: string;
  to: string;
  /** m */
  length: number;
  /** kg */
  mass: number;
}
export interface PointInfo {
  name: string;
  /** Assembled initial position (m). */
  x: number;
  y: number;
  fixed: boolean;
}
export interface MechanismInfo {
  name: MechanismName;
  description: LinkageDescription;
  /** The hand-tuned errorEKF plant noise (rad^2/s^4). */
  plantNoise: number;
  /** The DOF bars. */
  dofs: string[];
  bars: BarInfo[];
  points: PointInfo[];
  coordinates: string[];
  /** What each named sensor set is on this mechanism. */
  sensorSets: { name: SensorSetName; sensors: SensorSpec[] }[];
}
export interface SensorSetInfo {
  name: SensorSetName;
  label: string;
  help: string;
}
export interface SensorFieldInfo {
  name: string;
  label: string;
  type: "integer" | "number" | "bar";
  unit: string;
  default?: number;
  min?: number;
  help: string;
}
export interface SensorKindInfo {
  kind: "encoder" | "gyroscope" | "accelerometer";
  label: string;
  unit: string;
  defaultStd: number;
  fields: SensorFieldInfo[];
}
export interface MethodInfo {
  name: MethodName;
  label: string;
  adapts: boolean;
  shapes: boolean;
}
/** A scalar field of the scenario with its default and valid range. */
export interface ParameterInfo {
  path: string;
  label: string;
  unit: string;
  /** null: none (optional field, or the preset's value). */
  default: number | null;
  min: number | null;
  max: number | null;
  exclusiveMin: boolean;
  exclusiveMax: boolean;
  /** The upper bound is another value: "duration", or "readings" (duration / dt / sampleEvery). */
  maxField: string | null;
  integer: boolean;
  /** The field may be absent. */
  optional: boolean;
  help: string;
}
export interface ModelErrorKind {
  name: string;
  label: string;
  help: string;
  parameters: string[];
}
export interface Presets {
  mechanisms: MechanismInfo[];
  sensorSets: SensorSetInfo[];
  sensorKinds: SensorKindInfo[];
  methods: MethodName[];
  methodDetails: MethodInfo[];
  parameters: ParameterInfo[];
  /** Fields of an entry of modelErrors.bars (paths relative to it). */
  barErrorParameters: ParameterInfo[];
  modelErrorKinds: ModelErrorKind[];
  limits: { maxSteps: number; minSteps: number; maxHistoryPoints: number };
}
"#;
