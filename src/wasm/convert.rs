//! Crossing the boundary: JS values in (scenarios and options as objects
//! or JSON text, parsed by the core's parser), JS values out (plain
//! objects by serde, long series as `Float64Array`s), and errors as JS
//! `Error`s with `kind` and `problems`.

use crate::error::{Error, FieldError};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::run::{Motion, RunResult};
use crate::experiment::scenario::{parse_located, Scenario};
use js_sys::{Array, Float64Array, JsString, Object, Reflect};
use serde::Serialize;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
extern "C" {
    /// `performance.now()` (ms): browsers, workers and Node all have it.
    #[wasm_bindgen(js_namespace = ["globalThis", "performance"], js_name = now)]
    fn performance_now() -> f64;

    /// `(fraction, stage) => boolean | void` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "ProgressCallback")]
    pub type ProgressCallback;

    /// `{maxPoints?, openLoop?, smooth?}` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "RunOptions")]
    pub type RunOptionsArg;

    /// `{shWindows?, mlWindows?}` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "SweepGrid")]
    pub type SweepGridArg;

    /// A method name (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "MethodName")]
    pub type MethodNameArg;
}

pub(crate) fn now_seconds() -> f64 {
    performance_now() / 1000.0
}

pub(crate) fn hook() {
    console_error_panic_hook::set_once();
}

pub(crate) fn set(target: &JsValue, key: &str, value: &JsValue) {
    // Setting a property of a fresh plain object cannot fail.
    let _ = Reflect::set(target, &JsValue::from_str(key), value);
}

/// A plain object built key by key.
pub(crate) struct Obj(pub(crate) Object);

impl Obj {
    pub(crate) fn new() -> Self {
        Obj(Object::new())
    }
    pub(crate) fn with(self, key: &str, value: impl Into<JsValue>) -> Self {
        set(&self.0, key, &value.into());
        self
    }
    pub(crate) fn into_js(self) -> JsValue {
        self.0.into()
    }
}

pub(crate) fn f64_array(v: &[f64]) -> JsValue {
    Float64Array::from(v).into()
}

pub(crate) fn series(v: &[Vec<f64>]) -> JsValue {
    v.iter().map(|s| f64_array(s)).collect::<Array>().into()
}

/// Serializes `value` as a plain JS object (maps as objects, `None` as
/// null, NaN kept as NaN).
pub(crate) fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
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

pub(crate) fn js_error(message: &str, kind: &str, problems: Option<&[FieldError]>) -> JsValue {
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
pub(crate) fn error_to_js(e: &Error) -> JsValue {
    let message = e.to_string();
    match e {
        Error::Invalid(list) => js_error(&message, "invalid", Some(list)),
        Error::Parse(_) => js_error(&message, "parse", None),
        Error::Numerical { .. } => js_error(&message, "numerical", None),
        Error::Cancelled => js_error(&message, "cancelled", None),
    }
}

pub(crate) fn parse_error_to_js(fe: &FieldError) -> JsValue {
    js_error(&fe.to_string(), "parse", Some(std::slice::from_ref(fe)))
}

/// A `T` from a JS object or a JSON string, parsed by `parse` (the
/// core's parser); the problem's path goes under `prefix`.
pub(crate) fn read_with<T>(
    input: &JsValue,
    prefix: &str,
    what: &str,
    parse: impl Fn(&str) -> Result<T, FieldError>,
) -> Result<T, FieldError> {
    let text = match input.as_string() {
        Some(text) => text,
        None if input.is_undefined() || input.is_function() || input.is_symbol() => {
            return Err(FieldError::new(prefix, format!("expected {what}")));
        }
        None => stringify(input, prefix)?,
    };
    parse(&text).map_err(|e| match (prefix.is_empty(), e.path.is_empty()) {
        (true, _) => e,
        (false, true) => FieldError::new(prefix, e.message),
        (false, false) => FieldError::new(format!("{prefix}.{}", e.path), e.message),
    })
}

/// A scenario from a JS object or a JSON string: `Scenario::parse`, the
/// CLI's parser.
pub(crate) fn read_scenario(input: &JsValue) -> Result<Scenario, FieldError> {
    read_with(
        input,
        "",
        "a scenario object or a JSON string",
        Scenario::parse,
    )
}

/// The scenario and its check ([`CheckedScenario::new`]: assembly of both
/// linkages included), as JS errors.
pub(crate) fn scenario_and_setup(input: &JsValue) -> Result<(Scenario, CheckedScenario), JsValue> {
    scenario_and_setup_smoothing(input, None)
}

/// [`scenario_and_setup`] with the scenario's `smooth` replaced by
/// `smooth` when given (the run options' override), before the checks:
/// the memory a run needs depends on it.
pub(crate) fn scenario_and_setup_smoothing(
    input: &JsValue,
    smooth: Option<bool>,
) -> Result<(Scenario, CheckedScenario), JsValue> {
    let mut scenario = read_scenario(input).map_err(|e| parse_error_to_js(&e))?;
    if let Some(smooth) = smooth {
        scenario.smooth = smooth;
    }
    let setup = CheckedScenario::new(&scenario).map_err(|e| error_to_js(&e))?;
    Ok((scenario, setup))
}

/// JSON text of a JS value, keeping non-finite numbers as strings so
/// that they are reported at their field instead of as `null`.
pub(crate) fn stringify(value: &JsValue, prefix: &str) -> Result<String, FieldError> {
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

/// An optional argument read like a scenario (undefined/null: default).
pub(crate) fn read_optional<T: serde::de::DeserializeOwned + Default>(
    v: Option<JsValue>,
    name: &str,
) -> Result<T, JsValue> {
    match v {
        None => Ok(T::default()),
        Some(v) if v.is_undefined() || v.is_null() => Ok(T::default()),
        Some(v) => read_with(&v, name, "an object", |t| parse_located(t, ""))
            .map_err(|e| parse_error_to_js(&e)),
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
            let out = Obj::new()
                .with("method", m.method.name())
                .with("motion", motion_to_js(&m.motion))
                .with("innovation", series(&m.innovation))
                .with("plantNoise", series(&m.plant_noise))
                .with("psi", series(&m.psi))
                .with("covariance", series(&m.covariance))
                .with("periodograms", periodograms);
            // Absent (not null) when the method did not smooth, as in the
            // summaries' JSON.
            match &m.smoothed {
                Some(sm) => out
                    .with(
                        "smoothed",
                        Obj::new()
                            .with("motion", motion_to_js(&sm.motion))
                            .with("covariance", series(&sm.covariance))
                            .into_js(),
                    )
                    .into_js(),
                None => out.into_js(),
            }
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
        .with("failures", to_js(&r.failures)?)
        .with("sensors", to_js(&r.sensors)?)
        .with("history", history.into_js())
        .into_js())
}

pub(crate) fn motion_to_js(m: &Motion) -> JsValue {
    Obj::new()
        .with("position", series(&m.position))
        .with("velocity", series(&m.velocity))
        .with("acceleration", series(&m.acceleration))
        .with("force", series(&m.force))
        .with("coordinates", series(&m.coordinates))
        .into_js()
}
