//! The WebAssembly API under Node: `wasm-pack test --node` (or
//! `scripts/test-wasm.sh`).
//!
//! - Every method on both mechanisms gives the native results
//!   (`tests/fixtures/native-results.json`, written by
//!   `tests/wasm_fixture.rs`) to 1e-9.
//! - Every kind of bad input is a JS `Error` naming its field, never a panic.
//! - The presets' parameter ranges are those the validation enforces.
//! - The step-by-step session reproduces `runScenario`.
#![cfg(target_arch = "wasm32")]

use js_sys::{Float64Array, Function, Reflect};
use mbkf::wasm::{self, ProgressCallback, Session};
use serde_json::{json, Value};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

const FIXTURE: &str = include_str!("fixtures/native-results.json");

// ---------------------------------------------------------------------------
// Helpers

fn get(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

fn at(v: &JsValue, i: u32) -> JsValue {
    Reflect::get_u32(v, i).unwrap_or(JsValue::UNDEFINED)
}

fn len(v: &JsValue) -> u32 {
    get(v, "length").as_f64().unwrap_or(0.0) as u32
}

fn list(v: &JsValue) -> Vec<JsValue> {
    (0..len(v)).map(|i| at(v, i)).collect()
}

fn floats(v: &JsValue) -> Vec<f64> {
    assert!(
        v.is_instance_of::<Float64Array>(),
        "expected a Float64Array, got {v:?}"
    );
    v.unchecked_ref::<Float64Array>().to_vec()
}

fn to_json(v: &JsValue) -> Value {
    serde_wasm_bindgen::from_value(v.clone()).expect("a plain JS value")
}

fn js(text: &str) -> JsValue {
    js_sys::JSON::parse(text).expect("valid JSON")
}

fn sum(v: &[f64]) -> f64 {
    v.iter().filter(|x| !x.is_nan()).sum()
}

fn last(v: &[f64]) -> f64 {
    v.last().copied().unwrap_or(f64::NAN)
}

fn digest_array(v: &JsValue) -> Value {
    let f = floats(v);
    let abs: f64 = f.iter().filter(|x| !x.is_nan()).map(|x| x.abs()).sum();
    json!({
        "sum": sum(&f), "abs": abs, "last": last(&f), "len": f.len(),
        "weighted": json_compare::weighted_sum(&f),
        "samples": json_compare::sampled(&f),
    })
}

fn digest_series(v: &JsValue) -> Value {
    json!(list(v).iter().map(digest_array).collect::<Vec<_>>())
}

fn digest_motion(m: &JsValue) -> Value {
    json!({
        "position": digest_series(&get(m, "position")),
        "velocity": digest_series(&get(m, "velocity")),
        "acceleration": digest_series(&get(m, "acceleration")),
        "force": digest_series(&get(m, "force")),
        "coordinates": digest_series(&get(m, "coordinates")),
    })
}

/// The digest of `tests/wasm_fixture.rs`, from the JS result.
fn digest(r: &JsValue) -> Value {
    let h = get(r, "history");
    json!({
        "labels": to_json(&get(r, "labels")),
        "methods": list(&get(r, "methods")).iter().map(|m| {
            let inn = get(m, "innovation");
            json!({
                "method": to_json(&get(m, "method")),
                "rmse": to_json(&get(m, "rmse")),
                "lag1Autocorrelation": to_json(&get(&inn, "lag1Autocorrelation")),
                "ksDistance": to_json(&get(&inn, "ksDistance")),
                "band": to_json(&get(&inn, "band")),
                "samples": to_json(&get(&inn, "samples")),
            })
        }).collect::<Vec<_>>(),
        "history": {
            "stride": to_json(&get(&h, "stride")),
            "time": digest_array(&get(&h, "time")),
            "truth": digest_motion(&get(&h, "truth")),
            "model": digest_motion(&get(&h, "model")),
            "methods": list(&get(&h, "methods")).iter().map(|m| json!({
                "method": to_json(&get(m, "method")),
                "motion": digest_motion(&get(m, "motion")),
                "innovation": digest_series(&get(m, "innovation")),
                "plantNoise": digest_series(&get(m, "plantNoise")),
                "psi": digest_series(&get(m, "psi")),
                "covariance": digest_series(&get(m, "covariance")),
                "periodograms": list(&get(m, "periodograms")).iter().map(|p| if p.is_null() { Value::Null } else { json!({
                    "frequencies": digest_array(&get(p, "frequencies")),
                    "values": digest_array(&get(p, "values")),
                    "band": to_json(&get(p, "band")),
                    "ksDistance": to_json(&get(p, "ksDistance")),
                })}).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        },
    })
}

#[path = "common/json_compare.rs"]
mod json_compare;
use json_compare::{compare, Diffs};

fn message(e: &JsValue) -> String {
    assert!(e.is_instance_of::<js_sys::Error>(), "not an Error: {e:?}");
    String::from(e.unchecked_ref::<js_sys::Error>().message())
}

fn run(s: &JsValue) -> Result<JsValue, JsValue> {
    wasm::run_scenario(s.clone(), None, None)
}

fn callback(f: &Closure<dyn FnMut(f64, String) -> JsValue>) -> ProgressCallback {
    f.as_ref().clone().unchecked_into()
}

// ---------------------------------------------------------------------------
// Equality with the native build

#[wasm_bindgen_test]
fn every_method_on_both_mechanisms_matches_native() {
    let fixture: Value = serde_json::from_str(FIXTURE).expect("fixture is JSON");
    let cases = fixture["cases"].as_array().expect("cases");
    assert!(cases.len() >= 2);
    let mut mechanisms = std::collections::BTreeSet::new();
    for (i, case) in cases.iter().enumerate() {
        let name = case["name"].as_str().unwrap_or("?");
        let text = case["scenario"].to_string();
        // As a JSON string, and (every other case) as a JS object.
        let input = if i % 2 == 0 {
            JsValue::from_str(&text)
        } else {
            js(&text)
        };
        let r = run(&input).unwrap_or_else(|e| panic!("{name}: {}", message(&e)));
        let methods: Vec<String> = list(&get(&r, "methods"))
            .iter()
            .filter_map(|m| get(m, "method").as_string())
            .collect();
        assert_eq!(methods, ["errorEKF", "AerrorEKF", "AerrorEKF_SH"], "{name}");
        for m in list(&get(&r, "methods")) {
            for v in to_json(&get(&get(&m, "rmse"), "position"))
                .as_array()
                .into_iter()
                .flatten()
            {
                assert!(v.as_f64().is_some_and(f64::is_finite), "{name}: RMSE {v}");
            }
        }
        mechanisms.insert(
            get(&get(&r, "scenario"), "mechanism")
                .as_string()
                .unwrap_or_default(),
        );
        let mut diffs = Diffs::default();
        compare(name, &case["digest"], &digest(&r), 1e-9, &mut diffs);
        assert!(
            diffs.out.is_empty(),
            "wasm differs from native:\n{}",
            diffs.out.join("\n")
        );
        console_log!(
            "{name}: largest relative deviation from native {:.1e}",
            diffs.worst
        );
    }
    assert!(mechanisms.contains("four-bar") && mechanisms.contains("five-bar"));
}

#[wasm_bindgen_test]
fn histories_are_typed_arrays() {
    let r = run(&js(
        r#"{"duration": 1, "warmup": 0.2, "filter": {"mlWindow": 50, "shWindow": 50}}"#,
    ))
    .expect("runs");
    let h = get(&r, "history");
    assert_eq!(floats(&get(&h, "time")).len(), 201);
    let truth = get(&h, "truth");
    for key in [
        "position",
        "velocity",
        "acceleration",
        "force",
        "coordinates",
    ] {
        for s in list(&get(&truth, key)) {
            assert_eq!(floats(&s).len(), 201, "truth.{key}");
        }
    }
    assert_eq!(
        len(&get(&get(&h, "model"), "force")),
        0,
        "the model has no force"
    );
    for m in list(&get(&h, "methods")) {
        for key in ["innovation", "plantNoise", "psi", "covariance"] {
            assert!(len(&get(&m, key)) > 0);
            for s in list(&get(&m, key)) {
                assert_eq!(floats(&s).len(), 201, "{key}");
            }
        }
        let p = at(&get(&m, "periodograms"), 0);
        assert!(!floats(&get(&p, "values")).is_empty());
    }
    // The scenario comes back complete (defaults filled in).
    assert_eq!(get(&get(&r, "scenario"), "dt").as_f64(), Some(0.005));
}

// ---------------------------------------------------------------------------
// Bad input

/// `input` is rejected by validateScenario and runScenario, both naming
/// `path`, the run with an Error carrying `kind` and `problems`.
fn rejected(input: &JsValue, path: &str, words: &str) {
    let problems =
        to_json(&wasm::validate_scenario(input.clone()).expect("validateScenario never throws"));
    let problems = problems.as_array().cloned().unwrap_or_default();
    assert!(
        problems
            .iter()
            .any(|p| p["path"] == path && p["message"].as_str().is_some_and(|m| m.contains(words))),
        "validateScenario({input:?}): no problem at {path:?} mentioning {words:?}: {problems:?}"
    );
    let e = run(input).expect_err("runScenario rejects it");
    let msg = message(&e);
    assert!(
        msg.contains(path) && msg.contains(words),
        "message {msg:?} should name {path:?} and say {words:?}"
    );
    let kind = get(&e, "kind").as_string().unwrap_or_default();
    assert!(kind == "invalid" || kind == "parse", "kind {kind}");
    let listed = to_json(&get(&e, "problems"));
    assert!(
        listed
            .as_array()
            .is_some_and(|l| l.iter().any(|p| p["path"] == path)),
        "problems {listed}"
    );
}

const CUSTOM_FOUR_BAR: &str = r#"{
  "points": [{"name": "A", "x": 0, "y": 0, "fixed": true}, {"name": "B", "x": 10, "y": 0, "fixed": true},
             {"name": "P1", "x": 0, "y": 2}, {"name": "P2", "x": 10, "y": 5}],
  "bars": [{"name": "crank", "from": "A", "to": "P1", "mass": 2, "length": 2},
           {"name": "coupler", "from": "P1", "to": "P2", "mass": 8, "length": COUPLER},
           {"name": "rocker", "from": "B", "to": "P2", "mass": 5, "length": 5}],
  "dofs": [{"bar": "crank", "angle": 1.0471975511965976}]
}"#;

fn custom(coupler: &str, extra: &str) -> JsValue {
    let mech = CUSTOM_FOUR_BAR.replace("COUPLER", coupler);
    JsValue::from_str(&format!(
        r#"{{"mechanism": {mech}, "duration": 2, "warmup": 0.5, "filter": {{"mlWindow": 50, "shWindow": 50 {extra}}}}}"#
    ))
}

#[wasm_bindgen_test]
fn bad_json_and_wrong_types_name_the_field() {
    let s = |t: &str| JsValue::from_str(t);
    rejected(&s("{dt: }"), "", "key must be a string");
    rejected(&s("{} trailing"), "", "trailing characters");
    rejected(&s(""), "", "EOF");
    rejected(&s(r#"{"dt": "fast"}"#), "dt", "invalid type");
    rejected(&js(r#"{"dt": "fast"}"#), "dt", "invalid type");
    rejected(
        &js(r#"{"filter": {"mlWindow": 2.5}}"#),
        "filter.mlWindow",
        "invalid type",
    );
    rejected(&js(r#"{"seed": -1}"#), "seed", "invalid value");
    rejected(&js(r#"{"dtt": 0.01}"#), "dtt", "unknown field `dtt`");
    rejected(
        &js(r#"{"filter": {"mlwindow": 10}}"#),
        "filter.mlwindow",
        "unknown field `mlwindow`",
    );
    rejected(
        &js(r#"{"methods": ["KF"]}"#),
        "methods[0]",
        "unknown variant `KF`",
    );
    rejected(
        &js(r#"{"sensors": [{"kind": "lidar"}]}"#),
        "sensors[0].kind",
        "unknown variant `lidar`",
    );
    rejected(&js(r#"{"sensors": 3}"#), "sensors", "invalid type");
    rejected(&JsValue::from_f64(42.0), "", "invalid type");
    rejected(&JsValue::NULL, "", "invalid type");
    rejected(
        &JsValue::UNDEFINED,
        "",
        "expected a scenario object or a JSON string",
    );
    // Non-finite numbers from JS objects are named at their field.
    let o = js("{}");
    Reflect::set(&o, &"dt".into(), &JsValue::from_f64(f64::NAN)).unwrap();
    rejected(&o, "dt", "NaN");
    let o = js(r#"{"filter": {}}"#);
    Reflect::set(
        &get(&o, "filter"),
        &"initialPsi".into(),
        &JsValue::from_f64(f64::INFINITY),
    )
    .unwrap();
    rejected(&o, "filter.initialPsi", "Infinity");
}

#[wasm_bindgen_test]
fn unknown_names_are_listed_with_the_valid_ones() {
    rejected(
        &js(r#"{"mechanism": "six-bar"}"#),
        "mechanism",
        "four-bar, five-bar",
    );
    // ... and only that (no complaint about the custom linkage's plant noise).
    let only = to_json(&wasm::validate_scenario(js(r#"{"mechanism": "six-bar"}"#)).unwrap());
    assert_eq!(only.as_array().map(Vec::len), Some(1), "{only}");
    rejected(
        &js(r#"{"sensors": "lidar"}"#),
        "sensors",
        "encoder, gyro-crank",
    );
    rejected(
        &js(r#"{"sensors": [{"kind": "gyroscope", "bar": "nope"}]}"#),
        "sensors[0].bar",
        "crank",
    );
    rejected(
        &js(r#"{"sensors": [{"kind": "encoder", "dof": 3}]}"#),
        "sensors[0].dof",
        "no DOF 3",
    );
    rejected(
        &js(r#"{"modelErrors": {"bars": [{"bar": "nope"}]}}"#),
        "modelErrors.bars[0].bar",
        "no bar named",
    );
    rejected(&js(r#"{"methods": []}"#), "methods", "choose at least one");
    rejected(
        &js(r#"{"methods": ["errorEKF", "errorEKF"]}"#),
        "methods[1]",
        "twice",
    );
}

#[wasm_bindgen_test]
fn out_of_range_values_name_the_field() {
    rejected(&js(r#"{"dt": 0}"#), "dt", "(0, 0.05]");
    rejected(&js(r#"{"dt": -0.01}"#), "dt", "(0, 0.05]");
    rejected(&js(r#"{"dt": 0.1}"#), "dt", "(0, 0.05]");
    rejected(&js(r#"{"duration": 1e9}"#), "duration", "exceed");
    rejected(
        &js(r#"{"duration": 0.01}"#),
        "duration",
        "at least 10 steps",
    );
    rejected(&js(r#"{"warmup": 200}"#), "warmup", "< duration");
    rejected(&js(r#"{"warmup": -1}"#), "warmup", ">= 0");
    rejected(&js(r#"{"sampleEvery": 0}"#), "sampleEvery", ">= 1");
    rejected(
        &js(r#"{"filter": {"mlWindow": 1}}"#),
        "filter.mlWindow",
        ">= 2",
    );
    rejected(
        &js(r#"{"duration": 2, "warmup": 0.5, "filter": {"shWindow": 1000}}"#),
        "filter.shWindow",
        "number of readings",
    );
    rejected(
        &js(r#"{"filter": {"initialPsi": 2}}"#),
        "filter.initialPsi",
        "between 0 and 1",
    );
    rejected(
        &js(r#"{"filter": {"plantNoise": -1}}"#),
        "filter.plantNoise",
        "> 0",
    );
    rejected(
        &js(r#"{"modelErrors": {"damping": -1}}"#),
        "modelErrors.damping",
        ">= 0",
    );
    rejected(
        &js(r#"{"modelErrors": {"onset": {"time": 500}}}"#),
        "modelErrors.onset.time",
        "between 0 and duration",
    );
    rejected(
        &js(r#"{"modelErrors": {"bars": [{"bar": "crank", "massScale": 0}]}}"#),
        "modelErrors.bars[0].massScale",
        "> 0",
    );
    // Every problem at once.
    let problems = to_json(
        &wasm::validate_scenario(js(
            r#"{"dt": 0, "warmup": -1, "filter": {"initialPsi": 2}}"#,
        ))
        .unwrap(),
    );
    let paths: Vec<&str> = problems
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["path"].as_str())
        .collect();
    for p in ["dt", "warmup", "filter.initialPsi"] {
        assert!(paths.contains(&p), "{p} in {paths:?}");
    }
}

#[wasm_bindgen_test]
fn linkages_that_cannot_assemble_name_the_mechanism() {
    // A valid custom linkage (the four-bar) runs, given its plant noise.
    let ok = custom("8", r#", "plantNoise": 2.2907e-3"#);
    assert_eq!(
        to_json(&wasm::validate_scenario(ok.clone()).unwrap()),
        json!([])
    );
    run(&ok).expect("the custom four-bar runs");
    // Without one: the plant noise is required.
    rejected(
        &custom("8", ""),
        "filter.plantNoise",
        "required for a custom linkage",
    );
    // A coupler too short to close the loop.
    rejected(
        &custom("1", r#", "plantNoise": 2.2907e-3"#),
        "mechanism",
        "cannot be assembled",
    );
    // A model whose errors make it impossible to assemble.
    rejected(
        &js(r#"{"modelErrors": {"bars": [{"bar": "coupler", "lengthScale": 0.2}]}}"#),
        "modelErrors",
        "cannot be assembled",
    );
    // A description with unknown points.
    let bad = CUSTOM_FOUR_BAR
        .replace("COUPLER", "8")
        .replace(r#""from": "P1", "to": "P2""#, r#""from": "P1", "to": "Q""#);
    let s = JsValue::from_str(&format!(
        r#"{{"mechanism": {bad}, "filter": {{"plantNoise": 1}}}}"#
    ));
    let problems = to_json(&wasm::validate_scenario(s.clone()).unwrap());
    assert!(
        problems
            .as_array()
            .is_some_and(|l| l.iter().any(|p| p["path"]
                .as_str()
                .is_some_and(|p| p.starts_with("mechanism.bars[1]")))),
        "{problems}"
    );
    assert!(message(&run(&s).unwrap_err()).contains("mechanism.bars[1]"));
}

#[wasm_bindgen_test]
fn session_and_callbacks_reject_bad_arguments() {
    let s = js(r#"{"duration": 1, "warmup": 0.2, "filter": {"mlWindow": 50, "shWindow": 50}}"#);
    let e = Session::new(
        s.clone(),
        Some(JsValue::from_str("KF").unchecked_into()),
        None,
    )
    .err()
    .expect("unknown method");
    let msg = message(&e);
    assert!(
        msg.starts_with("method:") && msg.contains("AerrorEKF_SH"),
        "{msg}"
    );
    let e = Session::new(
        s.clone(),
        Some(JsValue::from_f64(1.0).unchecked_into()),
        None,
    )
    .err()
    .expect("not a string");
    assert!(message(&e).starts_with("method:"));
    let e = Session::new(js(r#"{"dt": 1}"#), None, None)
        .err()
        .expect("bad scenario");
    assert!(message(&e).starts_with("dt:"));
    let e = wasm::run_scenario(s, Some(JsValue::from_f64(3.0).unchecked_into()), None).unwrap_err();
    assert!(message(&e).starts_with("onProgress:"));
}

// ---------------------------------------------------------------------------
// Progress and cancellation

thread_local! {
    /// The injected clock (s): every reading advances it by `TICK`.
    static CLOCK: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
    static TICK: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

/// A clock that moves by `TICK` seconds at every reading.
fn ticking() -> f64 {
    CLOCK.with(|c| {
        c.set(c.get() + TICK.with(|t| t.get()));
        c.get()
    })
}

/// `runScenario` with the throttle's clock moving by `tick` seconds per
/// reading, recording the calls; `answer(calls so far)` is returned to the
/// run.
fn progress_calls(
    scenario: &str,
    tick: f64,
    answer: fn(usize) -> JsValue,
) -> (Result<JsValue, JsValue>, Vec<(f64, String)>) {
    TICK.with(|t| t.set(tick));
    let calls = std::rc::Rc::new(std::cell::RefCell::new(Vec::<(f64, String)>::new()));
    let seen = calls.clone();
    let cb = Closure::<dyn FnMut(f64, String) -> JsValue>::new(move |f, stage| {
        seen.borrow_mut().push((f, stage));
        answer(seen.borrow().len())
    });
    let r = wasm::run_scenario_with_clock(js(scenario), Some(callback(&cb)), None, ticking);
    let calls = calls.borrow().clone();
    (r, calls)
}

/// 4000 steps: the simulations report every 2000 steps, the methods every
/// 500 (src/experiment/simulation.rs, run.rs).
const SHORT: &str = r#"{"mechanism": "five-bar", "sensors": "gyro-crank", "duration": 20, "warmup": 1,
    "filter": {"mlWindow": 50, "shWindow": 50}}"#;

#[wasm_bindgen_test]
fn progress_is_reported_and_false_cancels() {
    // Every report passes the throttle: the first one cancels.
    let (r, calls) = progress_calls(SHORT, 1.0, |_| JsValue::FALSE);
    let e = r.unwrap_err();
    assert_eq!(message(&e), "cancelled");
    assert_eq!(get(&e, "kind").as_string().as_deref(), Some("cancelled"));
    assert_eq!(calls.len(), 1, "one call, which cancelled: {calls:?}");
    assert!(
        calls[0].0 > 0.0 && calls[0].0 < 0.1 && calls[0].1 == "ground truth",
        "{calls:?}"
    );
    // Cancelling at the n-th report stops there, whatever the stage.
    let (r, calls) = progress_calls(SHORT, 1.0, |n| JsValue::from_bool(n < 5));
    assert_eq!(message(&r.unwrap_err()), "cancelled");
    assert_eq!(calls.len(), 5);
    assert_eq!(calls[4].1, "errorEKF", "{calls:?}");

    // An exception in the callback cancels and reaches the caller as is.
    TICK.with(|t| t.set(1.0));
    let thrower = Function::new_with_args("f, stage", "throw new RangeError('stop at ' + stage)");
    let e = wasm::run_scenario_with_clock(js(SHORT), Some(thrower.unchecked_into()), None, ticking)
        .unwrap_err();
    assert!(e.is_instance_of::<js_sys::RangeError>(), "{e:?}");
    assert_eq!(message(&e), "stop at ground truth");
}

#[wasm_bindgen_test]
fn progress_is_throttled_and_ends_with_done() {
    // A clock that never moves: no report passes the throttle, only the
    // final (1, "done").
    let (r, calls) = progress_calls(SHORT, 0.0, |_| JsValue::UNDEFINED);
    r.expect("runs");
    assert_eq!(calls, [(1.0, "done".to_string())]);

    // Every report passes: two of each simulation, one per chunk of 500
    // steps of each method, in the order of the run, then "done".
    let (r, calls) = progress_calls(SHORT, 1.0, |_| JsValue::UNDEFINED);
    r.expect("runs");
    let steps = 4000;
    let mut stages: Vec<(String, usize)> = Vec::new();
    for (_, stage) in &calls {
        match stages.last_mut() {
            Some((s, n)) if s == stage => *n += 1,
            _ => stages.push((stage.clone(), 1)),
        }
    }
    let chunks = steps / 500;
    let want: Vec<(String, usize)> = [
        ("ground truth", steps / 2000),
        ("model with errors", steps / 2000),
        ("errorEKF", chunks),
        ("AerrorEKF", chunks),
        ("AerrorEKF_SH", chunks),
        ("done", 1),
    ]
    .iter()
    .map(|(s, n)| (s.to_string(), *n))
    .collect();
    assert_eq!(stages, want);
    assert!(
        calls.windows(2).all(|w| w[0].0 <= w[1].0),
        "fractions increase: {calls:?}"
    );
    assert_eq!(calls[1].0, 0.1, "the ground truth is the first tenth");
    // 1/32 s per reading (exact in binary), against a 50 ms throttle: a
    // report 1/32 s after the last call is held back, the next one (1/16 s)
    // passes, and the call itself reads the clock: every other report.
    let (r, half) = progress_calls(SHORT, 1.0 / 32.0, |_| JsValue::UNDEFINED);
    r.expect("runs");
    let reports = calls.len() - 1;
    assert_eq!(half.len(), reports / 2 + 1, "{half:?}");
    assert_eq!(half[0], calls[1]);
}

// ---------------------------------------------------------------------------
// Presets

#[wasm_bindgen_test]
fn presets_describe_both_mechanisms() {
    let p = to_json(&wasm::presets().unwrap());
    let mechs = p["mechanisms"].as_array().unwrap();
    // Every preset of the table, the paper's two first.
    let names: Vec<&str> = mechs.iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(names, mbkf::model::linkage::presets::NAMES);
    assert_eq!(&names[..2], mbkf::model::linkage::presets::PAPER_NAMES);
    let four = &mechs[0];
    assert_eq!(four["name"], "four-bar");
    assert_eq!(four["dofs"], json!(["crank"]));
    assert_eq!(four["plantNoise"], 2.2907e-3);
    let p1 = four["points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "P1")
        .unwrap();
    assert!(
        (p1["x"].as_f64().unwrap() - 1.0).abs() < 1e-9
            && (p1["y"].as_f64().unwrap() - 3f64.sqrt()).abs() < 1e-9,
        "{p1}"
    );
    assert_eq!(four["bars"].as_array().unwrap().len(), 3);
    let five = &mechs[1];
    assert_eq!(five["dofs"], json!(["left-crank", "right-crank"]));
    assert!((five["bars"][1]["length"].as_f64().unwrap() - 4.25f64.sqrt()).abs() < 1e-12);
    assert_eq!(five["sensorSets"].as_array().unwrap().len(), 4);
    assert_eq!(
        p["methods"],
        json!(["errorEKF", "AerrorEKF", "AerrorEKF_SH"])
    );
    assert_eq!(p["sensorSets"].as_array().unwrap().len(), 4);
    // The page's sensor editor offers every kind the core reads.
    let kinds: Vec<&str> = p["sensorKinds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, mbkf::model::sensors::SENSOR_KINDS);
    // The default scenario matches the parameters' defaults.
    let d = to_json(&wasm::default_scenario().unwrap());
    for param in p["parameters"].as_array().unwrap() {
        let path = param["path"].as_str().unwrap();
        let mut v = &d;
        for k in path.split('.') {
            v = &v[k];
        }
        if !param["optional"].as_bool().unwrap() {
            assert_eq!(v, &param["default"], "default of {path}");
        }
    }
}

/// Sets `path` (dotted) in a JSON object, creating objects on the way.
fn with(base: &Value, path: &str, value: f64) -> Value {
    let mut out = base.clone();
    let mut v = &mut out;
    for k in path.split('.') {
        if v.get(k).is_none() {
            v[k] = json!({});
        }
        v = &mut v[k];
    }
    // Whole numbers as JSON integers (integer fields reject 2.0).
    *v = if value.fract() == 0.0 && value.abs() < 1e15 {
        json!(value as i64)
    } else {
        json!(value)
    };
    if path.starts_with("modelErrors.onset.") && path != "modelErrors.onset.time" {
        out["modelErrors"]["onset"]["time"] = json!(1.0);
    }
    out
}

fn problems_at(s: &Value, path: &str) -> usize {
    let list = to_json(&wasm::validate_scenario(JsValue::from_str(&s.to_string())).unwrap());
    list.as_array()
        .unwrap()
        .iter()
        .filter(|p| p["path"] == path)
        .count()
}

#[wasm_bindgen_test]
fn parameter_ranges_are_the_validated_ones() {
    let base = json!({"duration": 10, "warmup": 1, "filter": {"mlWindow": 100, "shWindow": 100}});
    let readings = 2000.0;
    let p = to_json(&wasm::presets().unwrap());
    let mut checked = 0;
    for param in p["parameters"].as_array().unwrap() {
        let path = param["path"].as_str().unwrap();
        let integer = param["integer"].as_bool().unwrap();
        let step = if integer { 1.0 } else { 1e-6 };
        let max = param["max"].as_f64().or(match param["maxField"].as_str() {
            Some("duration") => Some(10.0),
            Some("readings") => Some(readings),
            _ => None,
        });
        for (bound, exclusive, outside) in [
            (
                param["min"].as_f64(),
                param["exclusiveMin"].as_bool().unwrap(),
                -step,
            ),
            (max, param["exclusiveMax"].as_bool().unwrap(), step),
        ] {
            let Some(b) = bound else { continue };
            let inside = if exclusive { b - outside } else { b };
            // The model's gravity is the true one plus the error, so the
            // model itself limits the error a little inside its bound.
            let inside = if path == "modelErrors.gravity" {
                0.98 * inside
            } else {
                inside
            };
            // The duration's real lower bound is limits.minSteps steps of dt.
            let inside = if path == "duration" && outside < 0.0 {
                10.0 * 0.005
            } else {
                inside
            };
            assert_eq!(
                problems_at(&with(&base, path, inside), path),
                0,
                "{path} = {inside} is valid"
            );
            let beyond = if exclusive { b } else { b + outside };
            if path == "seed" && beyond > b {
                continue; // u32::MAX + 1 is a type error, checked below
            }
            assert_ne!(
                problems_at(&with(&base, path, beyond), path),
                0,
                "{path} = {beyond} is invalid"
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} bounds checked");
    // The fields of modelErrors.bars entries (lengthScale's upper bound is
    // further limited by the linkage: a 2 km crank does not assemble).
    for param in p["barErrorParameters"].as_array().unwrap() {
        let name = param["name"].as_str().or(param["path"].as_str()).unwrap();
        let path = format!("modelErrors.bars[0].{name}");
        let at = |v: f64| {
            let mut s = base.clone();
            s["modelErrors"] = json!({"bars": [{"bar": "crank", name: v}]});
            if name == "inertiaScale" {
                // Bodies only: the four-bar with its crank a two-point body.
                let mut d = p["mechanisms"][0]["description"].clone();
                let crank = d["bars"].as_array_mut().unwrap().remove(0);
                d["bodies"] = json!([{"name": "crank", "points": [crank["from"], crank["to"]],
                                      "mass": crank["mass"], "length": crank["length"]}]);
                s["mechanism"] = d;
            }
            problems_at(&s, &path)
        };
        let min = param["min"].as_f64().unwrap();
        assert_eq!(at(min), 1, "{path} = {min} (exclusive)");
        assert_eq!(at(min + 1e-3), 0, "{path} just above its minimum");
        if name == "massScale" {
            let max = param["max"].as_f64().unwrap();
            assert_eq!(at(max), 0, "{path} = {max}");
            assert_ne!(at(max * 1.001), 0, "{path} above {max}");
        }
    }
    assert!(problems_at(&with(&base, "seed", 4294967296.0), "seed") >= 1);
}

// ---------------------------------------------------------------------------
// Session

#[wasm_bindgen_test]
fn session_reproduces_run_scenario() {
    let text = r#"{"mechanism": "five-bar", "sensors": "gyro-crank", "duration": 1, "warmup": 0.2, "filter": {"mlWindow": 50, "shWindow": 50}}"#;
    let r = run(&JsValue::from_str(text)).unwrap();
    let h = get(&r, "history");
    for (i, method) in ["errorEKF", "AerrorEKF", "AerrorEKF_SH"].iter().enumerate() {
        let mut s = Session::new(
            JsValue::from_str(text),
            Some(JsValue::from_str(method).unchecked_into()),
            None,
        )
        .unwrap();
        assert_eq!(s.steps(), 200);
        assert_eq!(s.method(), *method);
        assert!(s.step().unwrap());
        assert_eq!(s.step_index(), 1);
        assert_eq!(s.step_many(1000).unwrap(), 199);
        assert!(!s.step().unwrap(), "no step past the end");
        assert!((s.time() - 1.0).abs() < 1e-12);
        let state = s.state();
        let m = at(&get(&h, "methods"), i as u32);
        let motion = get(&m, "motion");
        for key in ["position", "velocity", "acceleration", "force"] {
            let got = floats(&get(&state, key));
            assert_eq!(got.len(), 2);
            for (j, g) in got.iter().enumerate() {
                let want = last(&floats(&at(&get(&motion, key), j as u32)));
                assert_eq!(*g, want, "{method} {key}[{j}]");
            }
        }
        let psi = floats(&get(&state, "psi"));
        assert_eq!(psi.len(), 6);
        let truth = s.truth();
        let t = get(&h, "truth");
        for key in ["position", "force"] {
            let got = floats(&get(&truth, key));
            assert_eq!(got[1], last(&floats(&at(&get(&t, key), 1))), "truth {key}");
        }
        assert_eq!(floats(&get(&truth, "coordinates")).len(), 8);
        assert_eq!(floats(&get(&s.model(), "force")).len(), 0);
        assert!(s.has_reading());
        assert_eq!(floats(&s.reading()).len(), 2);
        s.reset().unwrap();
        assert_eq!(s.step_index(), 0);
        assert!(s.reading().is_null());
        assert!(floats(&get(&s.state(), "innovation"))
            .iter()
            .all(|x| x.is_nan()));
    }
}

#[wasm_bindgen_test]
fn session_defaults_to_the_first_method() {
    let s = Session::new(js(r#"{"duration": 1, "warmup": 0.2, "methods": ["AerrorEKF"], "filter": {"mlWindow": 50, "shWindow": 50}}"#), None, None).unwrap();
    assert_eq!(s.method(), "AerrorEKF");
    let labels = to_json(&s.labels().unwrap());
    assert_eq!(labels["dofs"], json!(["crank"]));
    assert_eq!(
        labels["coordinates"],
        json!(["P1.x", "P1.y", "P2.x", "P2.y", "crank.angle"])
    );
}

// ---------------------------------------------------------------------------
// Small things

#[wasm_bindgen_test]
fn version_and_random_seed() {
    assert_eq!(wasm::version(), env!("CARGO_PKG_VERSION"));
    let seeds: Vec<u32> = (0..8).map(|_| wasm::random_seed().unwrap()).collect();
    assert!(seeds.windows(2).any(|w| w[0] != w[1]), "{seeds:?}");
    let d = wasm::default_scenario().unwrap();
    assert_eq!(
        get(&d, "mechanism").as_string().as_deref(),
        Some("four-bar")
    );
    assert_eq!(
        to_json(&wasm::validate_scenario(d.clone()).unwrap()),
        json!([])
    );
    // A round trip through JSON text is the same scenario.
    let text = js_sys::JSON::stringify(&d).unwrap().as_string().unwrap();
    assert_eq!(
        to_json(&wasm::validate_scenario(JsValue::from_str(&text)).unwrap()),
        json!([])
    );
}

// ---------------------------------------------------------------------------
// Studies

#[wasm_bindgen_test]
fn sweep_matches_native() {
    let fixture: Value = serde_json::from_str(FIXTURE).expect("fixture is JSON");
    let f = &fixture["sweep"];
    let grid = js(&f["grid"].to_string());
    let sweep = wasm::run_sweep(
        JsValue::from_str(&f["scenario"].to_string()),
        None,
        Some(grid.unchecked_into()),
    )
    .unwrap_or_else(|e| panic!("{}", message(&e)));
    let cells: Vec<Value> = list(&get(&sweep, "cells"))
        .iter()
        .map(|c| {
            let inn = get(c, "innovation");
            json!({
                "shWindow": to_json(&get(c, "shWindow")), "mlWindow": to_json(&get(c, "mlWindow")),
                "rmse": to_json(&get(c, "rmse")),
                "lag1Autocorrelation": to_json(&get(&inn, "lag1Autocorrelation")),
                "ksDistance": to_json(&get(&inn, "ksDistance")),
            })
        })
        .collect();
    let e = get(&sweep, "errorEkf");
    let got = json!({
        "scenario": f["scenario"], "grid": f["grid"], "cells": cells,
        "errorEkf": { "rmse": to_json(&get(&e, "rmse")), "lag1Autocorrelation": to_json(&get(&get(&e, "innovation"), "lag1Autocorrelation")) },
    });
    let mut diffs = Diffs::default();
    compare("sweep", f, &got, 1e-9, &mut diffs);
    assert!(
        diffs.out.is_empty(),
        "wasm sweep differs from native:\n{}",
        diffs.out.join("\n")
    );
    assert!(get(&sweep, "markdown")
        .as_string()
        .is_some_and(|m| m.contains('|')));
}

#[wasm_bindgen_test]
fn study_helpers() {
    let grid = to_json(&wasm::sweep_grid().unwrap());
    assert_eq!(
        grid,
        json!({"shWindows": [50, 250, 500, 750], "mlWindows": [50, 250, 500]})
    );
    let scenarios = wasm::paper_scenarios().unwrap();
    assert_eq!(len(&scenarios), 8);
    for s in list(&scenarios) {
        assert_eq!(to_json(&wasm::validate_scenario(s).unwrap()), json!([]));
    }
    let r = to_json(&wasm::paper_reference().unwrap());
    assert_eq!(r["sweeps"].as_array().map(Vec::len), Some(2));
    assert_eq!(r["sweeps"][0]["table"], "Table 4");
    let s = to_json(&wasm::sweep_scenario("five-bar", "gyro-crank").unwrap());
    assert_eq!(s["methods"], json!(["errorEKF", "AerrorEKF_SH"]));
    assert_eq!(s["sensors"], "gyro-crank");
}

#[wasm_bindgen_test]
fn bad_grids_and_options_name_the_field() {
    let s = || js(r#"{"duration": 2, "warmup": 0.5, "filter": {"mlWindow": 50, "shWindow": 50}}"#);
    let bad = |grid: &str| {
        let e = wasm::run_sweep(s(), None, Some(js(grid).unchecked_into())).unwrap_err();
        message(&e)
    };
    assert!(bad(r#"{"shWindows": [1]}"#).starts_with("grid.shWindows: must be >= 2"));
    assert!(bad(r#"{"mlWindows": [100000]}"#).starts_with("grid.mlWindows: must not exceed"));
    assert!(bad(r#"{"shWindows": []}"#).starts_with("grid.shWindows:"));
    assert!(bad(r#"{"sh": [50]}"#).contains("unknown field `sh`"));
    assert!(bad(r#"{"shWindows": [50.5]}"#).starts_with("grid.shWindows[0]:"));
    let e = wasm::run_scenario(s(), None, Some(js(r#"{"maxPoints": 1}"#).unchecked_into()))
        .unwrap_err();
    assert!(
        message(&e).starts_with("options.maxPoints:"),
        "{}",
        message(&e)
    );
    let e =
        wasm::run_scenario(s(), None, Some(js(r#"{"points": 1}"#).unchecked_into())).unwrap_err();
    assert!(
        message(&e).contains("unknown field `points`"),
        "{}",
        message(&e)
    );
    // Few points kept on request.
    let r =
        wasm::run_scenario(s(), None, Some(js(r#"{"maxPoints": 10}"#).unchecked_into())).unwrap();
    assert!(floats(&get(&get(&r, "history"), "time")).len() <= 10);
}

/// `{openLoop: false}`: the model's series are empty, the methods' results
/// (and the truth) those of the full run; a value that is not a boolean is
/// rejected at its field.
#[wasm_bindgen_test]
fn a_run_without_the_open_loop_model_keeps_the_methods_results() {
    let opts = |t: &str| Some(js(t).unchecked_into());
    let full = wasm::run_scenario(js(SHORT), None, opts(r#"{"maxPoints": 50}"#)).unwrap();
    let skipped = wasm::run_scenario(
        js(SHORT),
        None,
        opts(r#"{"maxPoints": 50, "openLoop": false}"#),
    )
    .unwrap();
    let series = |r: &JsValue, part: &str| -> Vec<Vec<f64>> {
        list(&get(&get(&get(r, "history"), part), "position"))
            .iter()
            .map(floats)
            .collect()
    };
    assert!(series(&full, "model").iter().all(|s| !s.is_empty()));
    assert!(series(&skipped, "model").iter().all(Vec::is_empty));
    assert_eq!(series(&skipped, "truth"), series(&full, "truth"));
    let methods = |r: &JsValue| {
        let estimates: Vec<Vec<f64>> = list(&get(&get(r, "history"), "methods"))
            .iter()
            .flat_map(|m| {
                list(&get(&get(m, "motion"), "position"))
                    .iter()
                    .map(floats)
                    .collect::<Vec<_>>()
            })
            .collect();
        let mut summaries = to_json(&get(r, "methods"));
        for m in summaries.as_array_mut().unwrap() {
            m.as_object_mut().unwrap().remove("observerSeconds");
            m.as_object_mut().unwrap().remove("costRatio");
        }
        (summaries, estimates)
    };
    assert_eq!(methods(&skipped), methods(&full));
    let e = wasm::run_scenario(js(SHORT), None, opts(r#"{"openLoop": "no"}"#)).unwrap_err();
    assert!(
        message(&e).starts_with("options.openLoop:"),
        "{}",
        message(&e)
    );
}

#[wasm_bindgen_test]
fn run_paper_reports_progress_and_cancels() {
    let calls = std::rc::Rc::new(std::cell::RefCell::new(Vec::<(f64, String)>::new()));
    let seen = calls.clone();
    let cb = Closure::<dyn FnMut(f64, String) -> JsValue>::new(move |f, stage| {
        seen.borrow_mut().push((f, stage));
        JsValue::from_bool(seen.borrow().len() < 3)
    });
    let e = wasm::run_paper(Some(callback(&cb))).unwrap_err();
    assert_eq!(message(&e), "cancelled");
    assert_eq!(calls.borrow().len(), 3);
}

// ---------------------------------------------------------------------------
// One scenario parser (the CLI's Scenario::parse) for the wasm API too

#[wasm_bindgen_test]
fn lists_where_objects_belong_are_rejected_as_by_the_cli() {
    // serde alone reads a struct from the list of its field values, so
    // these pass a parser that is not the CLI's.
    for (text, path) in [
        (r#"{"filter": [0.1]}"#, "filter"),
        (r#"{"modelErrors": [1, 2]}"#, "modelErrors"),
        (r#"{"modelErrors": {"onset": [1]}}"#, "modelErrors.onset"),
    ] {
        let native = mbkf::experiment::scenario::Scenario::from_json(text).unwrap_err();
        assert!(native.to_string().starts_with(path), "{native}");
        rejected(&JsValue::from_str(text), path, "a list");
        rejected(&js(text), path, "a list");
    }
}

#[wasm_bindgen_test]
fn history_columns_are_the_cli_names_at_the_result_series() {
    let s = js(
        r#"{"duration": 2, "warmup": 0.5, "methods": ["errorEKF", "AerrorEKF_SH"], "filter": {"mlWindow": 50, "shWindow": 50}}"#,
    );
    let r = run(&s).unwrap();
    let of = js("{}");
    Reflect::set(&of, &"labels".into(), &get(&r, "labels")).unwrap();
    Reflect::set(
        &of,
        &"methods".into(),
        &js(r#"["errorEKF", "AerrorEKF_SH"]"#),
    )
    .unwrap();
    let cols = to_json(&wasm::history_columns(of).unwrap());
    let cols = cols.as_array().unwrap();
    let names: Vec<&str> = cols.iter().map(|c| c["name"].as_str().unwrap()).collect();
    // The four-bar: 1 DOF (crank), 5 coordinates, 1 sensor; the CLI's
    // documented order (src/cli HISTORY_COLUMNS), readings left out.
    assert_eq!(
        &names[..6],
        [
            "t",
            "gt.crank.position",
            "gt.crank.velocity",
            "gt.crank.acceleration",
            "gt.crank.force",
            "gt.q.P1.x"
        ]
    );
    let per_method = 4 + 5 + 1 + 1 + 3 + 3;
    assert_eq!(
        names.len(),
        1 + (4 + 5) + (3 + 5) + 2 * per_method,
        "{names:?}"
    );
    assert!(names.contains(&"model.crank.acceleration") && !names.contains(&"model.crank.force"));
    assert_eq!(names[names.len() - 1], "AerrorEKF_SH.P.crank.acceleration");
    assert!(names.contains(&"AerrorEKF_SH.psi.crank.velocity"));
    // Every path leads to a series as long as the time.
    let h = get(&r, "history");
    let n = floats(&get(&h, "time")).len();
    let at = |path: &str| path.split('.').fold(h.clone(), |v, k| get(&v, k));
    for c in cols {
        let path = c["path"].as_str().unwrap();
        assert_eq!(floats(&at(path)).len(), n, "{path}");
    }
    let psi = cols
        .iter()
        .find(|c| c["name"] == "AerrorEKF_SH.psi.crank.velocity")
        .unwrap();
    assert_eq!(psi["path"], "methods.1.psi.1");
    let force = cols
        .iter()
        .find(|c| c["name"] == "errorEKF.crank.force")
        .unwrap();
    assert_eq!(force["path"], "methods.0.motion.force.0");
}

#[wasm_bindgen_test]
fn cost_ratios_are_relative_to_the_error_ekf() {
    let r = wasm::cost_ratios(js(
        r#"[{"method": "AerrorEKF", "observerSeconds": 5}, {"method": "errorEKF", "observerSeconds": 2, "rmse": {}}]"#,
    ))
    .unwrap();
    let r: Vec<Option<f64>> = serde_wasm_bindgen::from_value(r).unwrap();
    assert_eq!(r, [Some(2.5), Some(1.0)]);
    let r = wasm::cost_ratios(js(r#"[{"method": "AerrorEKF", "observerSeconds": 5}]"#)).unwrap();
    assert_eq!(to_json(&r), json!([null]));
}

// ---------------------------------------------------------------------------
// Recorded readings (src/wasm/observe.rs)

#[wasm_bindgen_test]
fn observe_readings_reproduces_run_scenario() {
    use mbkf::wasm::observe::{observe_readings, readings_csv};
    let text = r#"{"sensors": "accelerometers", "duration": 4, "warmup": 0.5, "sampleEvery": 2, "filter": {"mlWindow": 50, "shWindow": 50}}"#;
    let r = run(&JsValue::from_str(text)).unwrap();
    let csv = readings_csv(JsValue::from_str(text), None).unwrap();
    assert!(csv.starts_with("t,reading.0,reading.1,gt.crank.position,"));
    // More than one piece of the JS string (64 Ki code units).
    assert!(csv.len() > 1 << 16, "{}", csv.len());
    let o = observe_readings(JsValue::from_str(text), JsValue::from_str(&csv), None, None).unwrap();
    let (a, b) = (digest(&r), digest(&o));
    assert_eq!(
        a["methods"], b["methods"],
        "RMSE and whiteness, bit for bit"
    );
    assert_eq!(
        a["history"]["methods"], b["history"]["methods"],
        "the histories"
    );
    assert_eq!(a["history"]["model"], b["history"]["model"]);
    let info = to_json(&get(&o, "readings"));
    assert_eq!(info["rows"], 800);
    assert_eq!(info["readings"], json!([400, 400]));
    // Without the truth columns: NaN RMSE, no truth histories.
    let no_truth: String = csv
        .lines()
        .map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    let o = observe_readings(
        JsValue::from_str(text),
        JsValue::from_str(&no_truth),
        None,
        None,
    )
    .unwrap();
    let m0 = at(&get(&o, "methods"), 0);
    let rmse = get(&get(&m0, "rmse"), "position");
    assert!(at(&rmse, 0).as_f64().unwrap().is_nan());
    assert_eq!(len(&get(&get(&get(&o, "history"), "truth"), "position")), 0);
    assert_eq!(
        digest(&o)["history"]["methods"],
        a["history"]["methods"],
        "the same estimates"
    );
}

#[wasm_bindgen_test]
fn bad_readings_throw_errors_naming_row_and_column() {
    use mbkf::wasm::observe::observe_readings;
    let sc = || {
        JsValue::from_str(
            r#"{"duration": 2, "warmup": 0.01, "filter": {"mlWindow": 50, "shWindow": 50}}"#,
        )
    };
    let fails = |csv: JsValue, path: &str, message: &str| {
        let e = observe_readings(sc(), csv, None, None).unwrap_err();
        assert_eq!(get(&e, "kind").as_string().unwrap(), "invalid");
        let p = at(&get(&e, "problems"), 0);
        assert_eq!(get(&p, "path").as_string().unwrap(), path);
        let text = get(&e, "message").as_string().unwrap();
        assert!(text.contains(message), "{text}");
    };
    fails(JsValue::from_str(""), "readings", "the file is empty");
    fails(
        JsValue::from_str("t,reading.0\n0.01,1\n0.0099,2\n"),
        "row 3, column t",
        "times must not go back",
    );
    fails(
        JsValue::from_str("t,reading.0\n0.005,Infinity\n"),
        "row 2, column reading.0",
        "is not finite",
    );
    fails(JsValue::from_f64(1.0), "csv", "must be a string");
    // A surrogate pair across the 64 Ki pieces is read whole: the emoji is
    // reported as it is, not as broken halves.
    let padding = " ".repeat((1 << 16) - "t,reading.0\n0.005,".len() - 1);
    let csv = format!("t,reading.0\n0.005,{padding}\u{1F600}\n");
    fails(
        JsValue::from_str(&csv),
        "row 2, column reading.0",
        "\"\u{1F600}\" is not a number",
    );
}

// ---------------------------------------------------------------------------
// Statistics over seeds (src/wasm/seeds.rs against src/study/seeds.rs)

#[wasm_bindgen_test]
fn seeds_study_is_the_cores_on_a_tiny_case() {
    use mbkf::experiment::run::{Monitor, RunResult};
    use mbkf::experiment::scenario::Scenario;
    use mbkf::filter::ShapingRule;
    use mbkf::observers::Method;
    use mbkf::study::seeds::{seeded_scenarios, SeedsStudy};
    struct Still;
    impl Monitor for Still {
        fn now(&self) -> f64 {
            0.0
        }
    }
    let base_text = r#"{"duration": 2, "warmup": 0.5, "filter": {"mlWindow": 50, "shWindow": 50}}"#;
    let base = vec![Scenario::parse(base_text).unwrap()];
    let seeds = [1u32, 2];
    let rules = [ShapingRule::PAPER, ShapingRule::ROBUST];

    let native_scenarios = seeded_scenarios(&base, &seeds, &rules);
    let js_scenarios = wasm::seeded_scenarios(
        js(&format!("[{base_text}]")),
        js("[1, 2]"),
        js(r#"["paper", "robust"]"#),
    )
    .unwrap();
    // Both through JS numbers (serde_json tells 2 from 2.0).
    fn native_js<T: serde::Serialize>(v: &T) -> Value {
        to_json(&js(&serde_json::to_string(v).unwrap()))
    }
    assert_eq!(to_json(&js_scenarios), native_js(&native_scenarios));
    // 2 seeds x (the three methods, AerrorEKF_SH robust).
    assert_eq!(native_scenarios.len(), 4);

    let native_runs: Vec<RunResult> = native_scenarios
        .iter()
        .map(|s| mbkf::experiment::run::run(s, 2, &mut Still).unwrap())
        .collect();
    let native = SeedsStudy::from_runs(&seeds, &native_runs).unwrap();
    let js_runs = js_sys::Array::new();
    for s in list(&js_scenarios) {
        js_runs.push(&run(&s).unwrap());
    }
    let ours = wasm::seeds_study(js("[1, 2]"), js_runs.clone().into()).unwrap();
    assert_eq!(to_json(&ours), native_js(&native));

    // Pinned independently: a row's mean and std are those of its two runs.
    let row = native
        .rows
        .iter()
        .find(|r| r.method == Method::AERROR_EKF)
        .unwrap();
    let a = native_runs[0].methods[1].rmse.position[0];
    let b = native_runs[2].methods[1].rmse.position[0];
    assert_eq!(native_runs[0].methods[1].method, Method::AERROR_EKF);
    let st = &row.rmse.position[0];
    assert_eq!(st.seeds, vec![a, b]);
    assert!((st.mean - (a + b) / 2.0).abs() <= 1e-15 * a.abs().max(b.abs()));
    assert!((st.std - (a - b).abs() / 2f64.sqrt()).abs() <= 1e-12 * st.std.max(1e-300));
    assert!(st.std > 0.0, "two seeds, two noise draws");
    assert_eq!(
        native.rows.len(),
        4,
        "errorEKF, AerrorEKF, SH paper, SH robust"
    );

    // A missing seed and a malformed summary are errors naming the field.
    let e = wasm::seeds_study(js("[1, 2, 3]"), js_runs.clone().into()).unwrap_err();
    assert!(message(&e).contains("a seed is missing"), "{}", message(&e));
    let bad = at(&js_runs, 0);
    let rmse = get(&at(&get(&bad, "methods"), 0), "rmse");
    Reflect::set(&rmse, &JsValue::from_str("position"), &js("[]")).unwrap();
    let e = wasm::seeds_study(js("[1, 2]"), js_runs.into()).unwrap_err();
    let p = at(&get(&e, "problems"), 0);
    assert_eq!(get(&p, "path").as_string().unwrap(), "runs[0].methods[0]");
    let e = wasm::seeded_scenarios(js("[{}]"), js("[1, 1]"), js(r#"["paper"]"#)).unwrap_err();
    assert!(
        message(&e).contains("seed 1 is listed twice"),
        "{}",
        message(&e)
    );
}

// ---------------------------------------------------------------------------
// The Paper view's tables (src/wasm/tables.rs against src/study/tables/)

#[wasm_bindgen_test]
fn paper_tables_are_the_cores_for_the_same_runs() {
    use mbkf::experiment::run::{Monitor, RunResult};
    use mbkf::experiment::scenario::Scenario;
    use mbkf::filter::ShapingRule;
    use mbkf::observers::Method;
    use mbkf::study::seeds::{seeded_scenarios, SeedsStudy};
    use mbkf::study::tables::{paper_tables, Cell};
    use mbkf::study::{run_sweep, sweep_scenario, Sweep};
    // A clock that moves on each reading, so that the runs have observer
    // times and cost ratios (the same runs on both sides: no timing compared).
    struct Ticking(std::cell::Cell<f64>);
    impl Monitor for Ticking {
        fn now(&self) -> f64 {
            self.0.set(self.0.get() + 1e-3);
            self.0.get()
        }
    }
    fn clock() -> Ticking {
        Ticking(std::cell::Cell::new(0.0))
    }
    let short = |mech: &str, sensors: &str| {
        Scenario::parse(&format!(
            r#"{{"mechanism": "{mech}", "sensors": "{sensors}", "duration": 2, "warmup": 0.5,
                "filter": {{"mlWindow": 50, "shWindow": 50}}}}"#
        ))
        .unwrap()
    };
    // Part of the comparison (the page draws while runs are missing).
    let scenarios = [
        short("four-bar", "encoder"),
        short("four-bar", "gyro-crank"),
        short("five-bar", "gyro-crank"),
    ];
    let runs: Vec<RunResult> = scenarios
        .iter()
        .map(|s| mbkf::experiment::run::run(s, 2, &mut clock()).unwrap())
        .collect();
    // Table 4's configuration on two of its cells, in two parts as the
    // page's workers give them.
    let mut sc = sweep_scenario("four-bar", "encoder");
    sc.duration = 3.0;
    sc.warmup = 0.5;
    let whole = run_sweep(&sc, &[50], &[50, 250], &mut clock()).unwrap();
    let parts: Vec<Sweep> = whole
        .cells
        .iter()
        .map(|c| Sweep {
            ml_windows: vec![c.ml_window],
            cells: vec![c.clone()],
            ..whole.clone()
        })
        .collect();
    let seeds = [1u32, 2];
    let seeded_sc = seeded_scenarios(
        &[short("four-bar", "encoder")],
        &seeds,
        &[ShapingRule::PAPER, ShapingRule::ROBUST],
    );
    let seeded_runs: Vec<RunResult> = seeded_sc
        .iter()
        .map(|s| mbkf::experiment::run::run(s, 2, &mut clock()).unwrap())
        .collect();
    let study = SeedsStudy::from_runs(&seeds, &seeded_runs).unwrap();
    let native = paper_tables(&runs, &parts, Some(&study));

    // The same runs as runScenario and runSweep hand them to the page.
    let ser = serde_wasm_bindgen::Serializer::json_compatible();
    let arr = |v: &[RunResult]| {
        let a = js_sys::Array::new();
        for r in v {
            a.push(&wasm::run_result_to_js(r).unwrap());
        }
        JsValue::from(a)
    };
    let js_sweeps = js_sys::Array::new();
    for p in &parts {
        js_sweeps.push(&serde::Serialize::serialize(p, &ser).unwrap());
    }
    let seeded = js_sys::Object::new();
    Reflect::set(&seeded, &"seeds".into(), &js("[1, 2]")).unwrap();
    Reflect::set(&seeded, &"runs".into(), &arr(&seeded_runs)).unwrap();
    let ours = wasm::paper_tables(arr(&runs), js_sweeps.clone().into(), seeded.clone().into())
        .unwrap_or_else(|e| panic!("{}", message(&e)));
    let native_js = to_json(&js(&serde_json::to_string(&native).unwrap()));
    assert_eq!(to_json(&ours), native_js);

    // Pinned independently of the core's code: the four-bar's claims.
    let four = &native.accuracy[0];
    assert_eq!(four.mechanism, "four-bar");
    let (mut wins, mut cases, mut ratios) = (0, 0, Vec::new());
    for r in &runs[..2] {
        let m = |name: Method| r.methods.iter().find(|s| s.method == name).unwrap();
        let (e, a, sh) = (
            m(Method::ERROR_EKF),
            m(Method::AERROR_EKF),
            m(Method::AERROR_EKF_SH),
        );
        let levels = |s: &mbkf::experiment::run::MethodSummary| {
            let x = &s.rmse;
            [x.position[0], x.velocity[0], x.acceleration[0], x.force[0]]
        };
        for ((e, a), sh) in levels(e).iter().zip(levels(a)).zip(levels(sh)) {
            cases += 1;
            wins += usize::from(sh < a);
            ratios.push(sh / e);
        }
    }
    ratios.sort_by(f64::total_cmp);
    let claims = &four.claims.claims;
    assert_eq!(claims.len(), 3, "encoder, beats, reaches");
    let detail = to_json(&js(&serde_json::to_string(&claims[1].detail).unwrap()));
    assert_eq!(
        detail,
        json!([{ "text": format!("{wins} of {cases} (sensor set × level × DOF)") }])
    );
    assert_eq!(claims[1].holds, 2 * wins > cases);
    let median = ratios[ratios.len() / 2];
    assert_eq!(
        to_json(&js(&serde_json::to_string(&claims[2].detail[1]).unwrap()))["value"],
        json!(median)
    );
    assert_eq!(claims[2].holds, median < 1.5);
    let worst = runs[0]
        .methods
        .iter()
        .map(|m| m.rmse.position[0])
        .fold(0.0, f64::max);
    assert_eq!(claims[0].holds, worst < 1.745e-2);
    // The five-bar ran one set: the chart has the missing sets as null.
    let five = &native.accuracy[1];
    assert_eq!(five.categories.len(), 4 * 2);
    let enc = five.charts[0].values[0][0];
    assert!(enc.is_none(), "no five-bar encoder run, got {enc:?}");
    assert_eq!(
        five.charts[3].values[1][2],
        Some(runs[2].methods[1].rmse.force[0]),
        "AerrorEKF's force of the first DOF on gyro-crank"
    );

    // Table 4: ours over the paper's at the cells that ran; errorEKF from
    // the first part.
    let t4 = native
        .groups
        .iter()
        .flat_map(|g| &g.tables)
        .find(|t| t.id == "paper-table4")
        .expect("Table 4");
    let pair = |row: usize, col: usize| match &t4.rows[row][col] {
        Cell::Pair { value, paper, .. } => (*value, *paper),
        c => panic!("not a pair: {c:?}"),
    };
    let lag1 = |c: &mbkf::study::SweepCell| c.innovation.lag1_autocorrelation[0];
    assert_eq!(pair(0, 1), (Some(lag1(&whole.cells[0])), Some(0.0566)));
    assert_eq!(pair(0, 2), (Some(lag1(&whole.cells[1])), Some(0.0038)));
    assert_eq!(pair(1, 1), (None, Some(0.0567)), "SH 250 did not run");
    assert_eq!(
        pair(0, 4),
        (
            Some(whole.error_ekf.innovation.lag1_autocorrelation[0]),
            Some(0.0034)
        )
    );
    // The cost: the mean of the runs' ratios over the sets that ran.
    let cost = native.groups.last().unwrap();
    let Cell::Pair { value, paper, .. } = &cost.tables[0].rows[0][1] else {
        panic!("cost cell")
    };
    let ratio = |r: &RunResult| r.methods[1].cost_ratio.unwrap();
    assert_eq!(*value, Some((ratio(&runs[0]) + ratio(&runs[1])) / 2.0));
    assert_eq!(*paper, Some(1.82));
    // Over seeds: a row per method and rule, claims per rule.
    let seeds_table = native
        .groups
        .iter()
        .flat_map(|g| &g.tables)
        .find(|t| t.id == "paper-seeds-four-bar")
        .expect("seeds table");
    assert_eq!(seeds_table.rows.len(), 4);
    let robust = study
        .row(
            "four-bar",
            "encoder",
            Method::AERROR_EKF_SH,
            Some(ShapingRule::ROBUST),
        )
        .unwrap()
        .ratio_to(Method::AERROR_EKF, None)
        .unwrap();
    let r = &robust.rmse;
    let robust_wins = [&r.position, &r.velocity, &r.acceleration, &r.force]
        .iter()
        .filter(|l| l[0].mean < 1.0)
        .count();
    let group = native
        .groups
        .iter()
        .find(|g| g.tables[0].id == "paper-seeds-four-bar")
        .unwrap();
    let c = group
        .claims
        .as_ref()
        .unwrap()
        .claims
        .iter()
        .find(|c| c.statement.starts_with("AerrorEKF_SH (robust) beats"))
        .unwrap();
    assert_eq!(c.holds, 2 * robust_wins > 4);

    // Bad input names its field; an incomplete study over seeds is an error.
    Reflect::set(&seeded, &"seeds".into(), &js("[1, 2, 3]")).unwrap();
    let e = wasm::paper_tables(arr(&runs), js_sweeps.clone().into(), seeded.into()).unwrap_err();
    assert!(message(&e).contains("a seed is missing"), "{}", message(&e));
    let e = wasm::paper_tables(arr(&runs), js("[{}]"), JsValue::NULL).unwrap_err();
    let p = at(&get(&e, "problems"), 0);
    assert!(
        get(&p, "path")
            .as_string()
            .unwrap()
            .starts_with("sweeps[0]"),
        "{}",
        message(&e)
    );
    // Nothing ran yet: empty charts, no claims, no panic.
    let empty = to_json(&wasm::paper_tables(js("[]"), js("[]"), JsValue::UNDEFINED).unwrap());
    assert_eq!(empty["accuracy"][0]["claims"]["claims"], json!([]));
    assert_eq!(
        empty["csv"].as_array().map(Vec::len),
        Some(2),
        "the cost rows"
    );
}

// ---------------------------------------------------------------------------
// The fixed-interval smoother (scenario `smooth`, option `smooth`)

/// Four-bar, encoder, 10 s (2,001 recorded steps, stride 1), two methods
/// with force states, one without, one without a smoother.
const SMOOTH: &str = r#"{"duration": 10, "warmup": 2, "methods": ["errorEKF", "AerrorEKF_SH", "errorEKF_CF", "DEKF"],
    "filter": {"mlWindow": 50, "shWindow": 50}}"#;

/// `target/release/mbkf run` on SMOOTH with `"smooth": true`, `--json`
/// (2026-12-21): the filtered and smoothed RMSE (position, force) of
/// errorEKF, AerrorEKF_SH and errorEKF_CF (no force). The four-bar's
/// results are native's to the last bit (docs/API.md, "Equality with the
/// native build").
const SMOOTH_NATIVE: [(&str, [f64; 2], [f64; 2]); 3] = [
    (
        "errorEKF",
        [0.005008279464084144, 7.619330898604979],
        [0.0020480193154442613, 3.039980709889907],
    ),
    (
        "AerrorEKF_SH",
        [0.006139250497688813, 9.373538228261094],
        [0.002274150255914881, 4.328931789227038],
    ),
    (
        "errorEKF_CF",
        [0.005464718535947353, f64::NAN],
        [0.0022664206056633484, f64::NAN],
    ),
];

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

fn has(v: &JsValue, key: &str) -> bool {
    Reflect::has(v, &JsValue::from_str(key)).unwrap_or(false)
}

/// The RMSE of `estimate` against `truth` over the samples from `from` on.
fn rmse_from(estimate: &[f64], truth: &[f64], from: usize) -> f64 {
    assert_eq!(estimate.len(), truth.len());
    let sq: f64 = estimate[from..]
        .iter()
        .zip(&truth[from..])
        .map(|(e, t)| (e - t) * (e - t))
        .sum();
    (sq / (estimate.len() - from) as f64).sqrt()
}

fn smoothed_run(options: Option<&str>, scenario: &str) -> JsValue {
    wasm::run_scenario(js(scenario), None, options.map(|t| js(t).unchecked_into()))
        .unwrap_or_else(|e| panic!("{}", message(&e)))
}

#[wasm_bindgen_test]
fn smoothed_results_are_the_native_ones_and_their_series_run_forward() {
    let r = smoothed_run(Some(r#"{"smooth": true}"#), SMOOTH);
    assert_eq!(get(&get(&r, "scenario"), "smooth").as_bool(), Some(true));
    let summaries = list(&get(&r, "methods"));
    let h = get(&r, "history");
    let histories = list(&get(&h, "methods"));
    let n = floats(&get(&h, "time")).len();
    assert_eq!(n, 2001, "stride 1");
    let truth = |level: &str| floats(&at(&get(&get(&h, "truth"), level), 0));
    // Statistics from t = warmup (step 400) on, as the core's.
    let from = 400;
    for (i, (name, filtered, smoothed)) in SMOOTH_NATIVE.iter().enumerate() {
        let (s, mh) = (&summaries[i], &histories[i]);
        assert_eq!(get(s, "method").as_string().as_deref(), Some(*name));
        let rmse = to_json(&get(s, "rmse"));
        let sm = to_json(&get(&get(s, "smoothed"), "rmse"));
        let seconds = get(&get(s, "smoothed"), "seconds").as_f64().unwrap();
        assert!(seconds.is_finite() && seconds >= 0.0, "{name}: {seconds}");
        let pos = |v: &Value| v["position"][0].as_f64().unwrap();
        assert!(close(pos(&rmse), filtered[0], 1e-9), "{name}: {rmse}");
        assert!(close(pos(&sm), smoothed[0], 1e-9), "{name}: {sm}");
        assert!(pos(&sm) < pos(&rmse), "{name}: smoothing helps");
        if filtered[1].is_nan() {
            assert_eq!(sm["force"], "not estimated", "{name}");
        } else {
            let f = |v: &Value| v["force"][0].as_f64().unwrap();
            assert!(close(f(&sm), smoothed[1], 1e-9), "{name}: {sm}");
            assert!(f(&sm) < f(&rmse), "{name}: force smoothed better");
        }
        // The series: as long as the filtered ones, no coordinates, force
        // only where estimated, the covariance's 3g.
        let smh = get(mh, "smoothed");
        let motion = get(&smh, "motion");
        for level in ["position", "velocity", "acceleration"] {
            let a = floats(&at(&get(&motion, level), 0));
            assert_eq!(a.len(), n, "{name}.smoothed.{level}");
            assert_eq!(
                a.len(),
                floats(&at(&get(&get(mh, "motion"), level), 0)).len()
            );
        }
        assert_eq!(len(&get(&motion, "coordinates")), 0);
        assert_eq!(
            len(&get(&motion, "force")),
            u32::from(!filtered[1].is_nan()),
            "{name}"
        );
        let cov = list(&get(&smh, "covariance"));
        assert_eq!(cov.len(), 3);
        assert!(cov.iter().all(|c| floats(c).len() == n));
        // The series run forward in time: their RMSE against the truth at
        // the same samples is the summary's (a series left in the backward
        // pass's order would not be), as the filtered ones' is.
        let position = floats(&at(&get(&motion, "position"), 0));
        assert!(
            close(
                rmse_from(&position, &truth("position"), from),
                smoothed[0],
                1e-9
            ),
            "{name}: smoothed position series against the truth"
        );
        let fpos = floats(&at(&get(&get(mh, "motion"), "position"), 0));
        assert!(close(
            rmse_from(&fpos, &truth("position"), from),
            filtered[0],
            1e-9
        ));
        if !filtered[1].is_nan() {
            let force = floats(&at(&get(&motion, "force"), 0));
            assert!(
                close(rmse_from(&force, &truth("force"), from), smoothed[1], 1e-9),
                "{name}: smoothed force series against the reference force"
            );
        }
        // At the last step the smoothed estimate is the filtered one.
        assert!(
            (last(&position) - last(&fpos)).abs() <= 1e-9 * last(&fpos).abs().max(1.0),
            "{name}: {} vs {}",
            last(&position),
            last(&fpos)
        );
    }
    // DEKF has no smoother: nothing smoothed, and the keys are absent.
    assert_eq!(
        get(&summaries[3], "method").as_string().as_deref(),
        Some("DEKF")
    );
    assert!(!has(&summaries[3], "smoothed"));
    assert!(!has(&histories[3], "smoothed"));
}

#[wasm_bindgen_test]
fn the_smooth_option_overrides_the_scenario() {
    let short = r#"{"duration": 2, "warmup": 0.5, "methods": ["errorEKF"], "filter": {"mlWindow": 50, "shWindow": 50}"#;
    let smoothing = format!(r#"{short}, "smooth": true}}"#);
    let plain = format!("{short}}}");
    let smoothed = |r: &JsValue| {
        let m = at(&get(r, "methods"), 0);
        let h = at(&get(&get(r, "history"), "methods"), 0);
        assert_eq!(has(&m, "smoothed"), has(&h, "smoothed"));
        has(&m, "smoothed")
    };
    assert!(
        smoothed(&smoothed_run(None, &smoothing)),
        "the scenario's field"
    );
    assert!(!smoothed(&smoothed_run(None, &plain)), "default false");
    let off = smoothed_run(Some(r#"{"smooth": false}"#), &smoothing);
    assert!(!smoothed(&off));
    assert_eq!(get(&get(&off, "scenario"), "smooth").as_bool(), Some(false));
    assert!(smoothed(&smoothed_run(Some(r#"{"smooth": true}"#), &plain)));
    // The same numbers by the field and by the option.
    let a = smoothed_run(None, &smoothing);
    let b = smoothed_run(Some(r#"{"smooth": true, "maxPoints": 50}"#), &plain);
    let rmse = |r: &JsValue| to_json(&get(&get(&at(&get(r, "methods"), 0), "smoothed"), "rmse"));
    assert_eq!(rmse(&a), rmse(&b));
    let e = wasm::run_scenario(
        js(&plain),
        None,
        Some(js(r#"{"smooth": "yes"}"#).unchecked_into()),
    )
    .unwrap_err();
    assert!(
        message(&e).starts_with("options.smooth:"),
        "{}",
        message(&e)
    );
    assert_eq!(get(&e, "kind").as_string().as_deref(), Some("parse"));
    let e = wasm::run_scenario(js(&format!(r#"{short}, "smooth": 1}}"#)), None, None).unwrap_err();
    assert!(message(&e).starts_with("smooth:"), "{}", message(&e));
}

#[wasm_bindgen_test]
fn method_details_say_which_methods_smooth() {
    let p = to_json(&wasm::presets().unwrap());
    let smoothing: Vec<&str> = p["methodDetails"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["smooths"].as_bool().expect("smooths: a boolean"))
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        smoothing,
        [
            "errorEKF",
            "AerrorEKF",
            "AerrorEKF_SH",
            "errorEKF_SHaug",
            "AerrorEKF_SHaug",
            "errorEKF_CF",
            "errorEKF_EJ"
        ]
    );
}

#[wasm_bindgen_test]
fn observed_readings_smooth_as_the_simulated_run() {
    use mbkf::wasm::observe::{observe_readings, readings_csv};
    let text = r#"{"duration": 3, "warmup": 0.5, "methods": ["errorEKF", "errorEKF_CF", "DEKF"], "filter": {"mlWindow": 50, "shWindow": 50}}"#;
    let opts = || Some(js(r#"{"smooth": true}"#).unchecked_into());
    let r = wasm::run_scenario(JsValue::from_str(text), None, opts()).unwrap();
    let csv = readings_csv(JsValue::from_str(text), None).unwrap();
    let o = observe_readings(
        JsValue::from_str(text),
        JsValue::from_str(&csv),
        None,
        opts(),
    )
    .unwrap();
    let plain =
        observe_readings(JsValue::from_str(text), JsValue::from_str(&csv), None, None).unwrap();
    for i in 0..3 {
        let smoothed = |r: &JsValue| {
            let m = at(&get(r, "methods"), i);
            let h = at(&get(&get(r, "history"), "methods"), i);
            (
                to_json(&get(&get(&m, "smoothed"), "rmse")),
                digest_motion(&get(&get(&h, "smoothed"), "motion")),
                has(&m, "smoothed"),
            )
        };
        let (a, b) = (smoothed(&r), smoothed(&o));
        assert_eq!(a.2, i < 2, "method {i}");
        assert_eq!(a.2, b.2);
        if a.2 {
            assert_eq!(a.0, b.0, "the smoothed RMSE, bit for bit");
            assert_eq!(a.1, b.1, "the smoothed series");
        }
        assert!(!smoothed(&plain).2, "without the option, not smoothed");
    }
}

#[wasm_bindgen_test]
fn smoothed_history_columns_lead_to_the_smoothed_series() {
    let r = smoothed_run(
        Some(r#"{"smooth": true}"#),
        r#"{"duration": 2, "warmup": 0.5, "methods": ["errorEKF", "errorEKF_CF", "DEKF"], "filter": {"mlWindow": 50, "shWindow": 50}}"#,
    );
    let of = js(r#"{"methods": ["errorEKF", "errorEKF_CF", "DEKF"], "smooth": true}"#);
    Reflect::set(&of, &"labels".into(), &get(&r, "labels")).unwrap();
    let cols = to_json(&wasm::history_columns(of).unwrap());
    let cols = cols.as_array().unwrap();
    let smoothed: Vec<(&str, &str)> = cols
        .iter()
        .filter(|c| c["name"].as_str().unwrap().contains(".smoothed."))
        .map(|c| (c["name"].as_str().unwrap(), c["path"].as_str().unwrap()))
        .collect();
    assert!(
        smoothed.contains(&(
            "errorEKF.smoothed.crank.force",
            "methods.0.smoothed.motion.force.0"
        )),
        "{smoothed:?}"
    );
    assert!(smoothed
        .iter()
        .any(|(n, _)| n.starts_with("errorEKF_CF.smoothed.crank.position")));
    assert!(!smoothed
        .iter()
        .any(|(n, _)| n.starts_with("errorEKF_CF.smoothed.crank.force")));
    assert!(!smoothed.iter().any(|(n, _)| n.starts_with("DEKF.")));
    let h = get(&r, "history");
    let n = floats(&get(&h, "time")).len();
    let at = |path: &str| path.split('.').fold(h.clone(), |v, k| get(&v, k));
    for (name, path) in &smoothed {
        assert_eq!(floats(&at(path)).len(), n, "{name} at {path}");
    }
}

/// `checkLinkage` (the page's linkage editor): the core's problems at their
/// paths inside the description, the assembly, the assembled points; every
/// outcome a value, never a throw.
#[wasm_bindgen_test]
fn check_linkage_reports_problems_assembly_and_points_as_values() {
    let presets = to_json(&wasm::presets().unwrap());
    let four_bar = presets["mechanisms"][0]["description"].clone();
    assert_eq!(four_bar["name"], "four-bar");
    let check = |d: &Value| {
        let text = d.to_string();
        to_json(&wasm::check_linkage(JsValue::from_str(&text)).unwrap())
    };
    let ok = check(&four_bar);
    assert_eq!(ok["assembles"], true, "{ok}");
    assert_eq!(ok["problems"], json!([]));
    assert_eq!(ok["moving"], 2);
    // The crank's tip at pi/3 on its 2 m: (1, sqrt 3), not the drawn (0, 2).
    let p1 = &ok["points"][2];
    assert_eq!(p1["name"], "P1");
    assert!((p1["x"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{p1}");
    assert!(
        (p1["y"].as_f64().unwrap() - 3f64.sqrt()).abs() < 1e-9,
        "{p1}"
    );

    let with = |f: &dyn Fn(&mut Value)| {
        let mut d = four_bar.clone();
        f(&mut d);
        check(&d)
    };
    let missing = with(&|d| d["bars"][1]["to"] = json!("Q"));
    assert_eq!(missing["assembles"], false);
    assert_eq!(missing["problems"][0]["path"], "bars[1].to", "{missing}");
    let few = with(&|d| {
        d["bars"].as_array_mut().unwrap().pop();
    });
    assert_eq!(few["problems"][0]["path"], "bars", "{few}");
    assert!(few["problems"][0]["message"]
        .as_str()
        .unwrap()
        .contains("under-constrained"));
    let unhinged = with(&|d| d["dofs"][0]["bar"] = json!("coupler"));
    assert_eq!(unhinged["problems"][0]["path"], "dofs[0].bar", "{unhinged}");
    // Too short to close: valid, but it does not assemble.
    let open = with(&|d| {
        d["bars"][1]["length"] = json!(1.0);
        d["bars"][2]["length"] = json!(1.0);
    });
    assert_eq!(open["assembles"], false);
    assert_eq!(open["moving"], 2);
    assert_eq!(open["points"], Value::Null);
    assert_eq!(open["problems"][0]["path"], "", "{open}");
    assert!(open["problems"][0]["message"]
        .as_str()
        .unwrap()
        .contains("cannot be assembled"));
    // And the element to look at: one of the two shortened bars.
    let second = open["problems"][1]["path"].as_str().unwrap_or("");
    assert!(["bars[1]", "bars[2]"].contains(&second), "{open}");
    // Not a description at all: a problem, not a throw.
    for junk in [
        JsValue::from_f64(42.0),
        JsValue::UNDEFINED,
        JsValue::from_str("{\"points\":"),
    ] {
        let r = to_json(&wasm::check_linkage(junk).unwrap());
        assert_eq!(r["assembles"], false, "{r}");
        assert_eq!(r["problems"].as_array().map(Vec::len), Some(1), "{r}");
    }
}

// ---------------------------------------------------------------------------
// The streaming observer (src/wasm/live.rs)

#[wasm_bindgen_test]
fn live_observer_gives_observe_readings_numbers_and_errors_as_values() {
    use mbkf::wasm::observe::{observe_readings, readings_csv};
    use mbkf::wasm::LiveObserver;
    let text = r#"{"sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "coupler"}],
        "duration": 3, "warmup": 0.5, "sampleEvery": 2, "methods": ["AerrorEKF"], "filter": {"mlWindow": 50, "shWindow": 50}}"#;
    let csv = readings_csv(JsValue::from_str(text), None).unwrap();
    let o = observe_readings(JsValue::from_str(text), JsValue::from_str(&csv), None, None).unwrap();
    let mut live = LiveObserver::new(
        JsValue::from_str(text),
        Some(js(r#"{"historySeconds": 1}"#)),
    )
    .unwrap();
    assert_eq!(live.sensors(), ["encoder 0", "gyro coupler"]);
    let mut done = 0;
    for (i, line) in csv.lines().skip(1).enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        // A rig's clock: 30 % of dt either way, the same steps.
        let t = cells[0].parse::<f64>().unwrap() + [0.3, -0.3, 0.0][i % 3] * 0.005;
        let readings = js_sys::Array::new();
        for c in &cells[1..3] {
            readings.push(&c.parse::<f64>().map_or(JsValue::NULL, JsValue::from_f64));
        }
        done += live.push(t, readings.into()).unwrap();
    }
    // Errors are values, and the observer goes on.
    let e = live.push(0.1, js("[1, 2]")).unwrap_err();
    assert_eq!(
        get(&at(&get(&e, "problems"), 0), "path")
            .as_string()
            .unwrap(),
        "t"
    );
    assert!(message(&e).contains("must not go back"), "{}", message(&e));
    let e = live.push(3.1, js("[1]")).unwrap_err();
    assert_eq!(
        get(&at(&get(&e, "problems"), 0), "path")
            .as_string()
            .unwrap(),
        "readings"
    );
    assert_eq!(done, 599, "the last step is completed by close()");
    let summary = to_json(&live.close().unwrap());
    assert_eq!(summary["steps"], 600);
    assert_eq!(summary["skipped"], 2);
    assert_eq!(summary["offGrid"], 400);
    assert_eq!(
        summary["readings"],
        to_json(&get(&get(&o, "readings"), "readings"))
    );
    // The ring: the last second (200 steps), the batch history's values.
    let est = live.estimates();
    let columns: Vec<String> = list(&get(&est, "columns"))
        .iter()
        .map(|c| c.as_string().unwrap())
        .collect();
    let series = get(&est, "series");
    let motion = get(&at(&get(&get(&o, "history"), "methods"), 0), "motion");
    for (name, field) in [
        ("AerrorEKF.crank.position", "position"),
        ("AerrorEKF.crank.velocity", "velocity"),
    ] {
        let c = columns.iter().position(|n| n == name).unwrap() as u32;
        let ring = floats(&at(&series, c));
        let batch = floats(&at(&get(&motion, field), 0));
        assert_eq!(ring.len(), 200);
        assert_eq!(ring[..], batch[batch.len() - 200..], "{name}");
    }
    assert!(live.push(3.2, js("[1, 2]")).is_err(), "closed");
}

#[wasm_bindgen_test]
fn live_observer_push_many_is_push_in_turn_and_skips_a_bad_row() {
    use mbkf::wasm::observe::readings_csv;
    use mbkf::wasm::LiveObserver;
    let text = r#"{"sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "coupler"}],
        "duration": 3, "warmup": 0.5, "methods": ["errorEKF"]}"#;
    let csv = readings_csv(JsValue::from_str(text), None).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .take(3)
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let mut one = LiveObserver::new(JsValue::from_str(text), None).unwrap();
    for r in &rows {
        one.push(r[0], js_sys::Float64Array::from(&r[1..]).into())
            .unwrap();
    }
    // The same rows in one call, with a time that goes back after row 10
    // and a row with a value that is not finite after row 20.
    let (mut times, mut values) = (vec![], vec![]);
    for (i, r) in rows.iter().enumerate() {
        times.push(r[0]);
        values.extend_from_slice(&r[1..]);
        if i == 10 {
            times.push(0.01);
            values.extend_from_slice(&[0.0, 0.0]);
        }
        if i == 20 {
            times.push(r[0] + 0.001);
            values.extend_from_slice(&[f64::INFINITY, 0.0]);
        }
    }
    let mut many = LiveObserver::new(JsValue::from_str(text), None).unwrap();
    let out = many.push_many(&times, &values).unwrap();
    assert_eq!(
        get(&out, "steps").as_f64().unwrap(),
        f64::from(one.steps_done())
    );
    let skipped = get(&out, "skipped");
    assert_eq!(list(&skipped).len(), 2);
    assert_eq!(get(&at(&skipped, 0), "index").as_f64(), Some(11.0));
    assert_eq!(
        get(&at(&skipped, 0), "path").as_string().unwrap(),
        "times[11]"
    );
    assert_eq!(
        get(&at(&skipped, 1), "path").as_string().unwrap(),
        "readings[22]"
    );
    assert_eq!(to_json(&many.latest()), to_json(&one.latest()));
    let (a, b) = (
        to_json(&one.close().unwrap()),
        to_json(&many.close().unwrap()),
    );
    assert_eq!(a["steps"], b["steps"]);
    assert_eq!(b["skipped"], 2);
    // A length that does not match the sensors is an error at readings.
    let mut bad = LiveObserver::new(JsValue::from_str(text), None).unwrap();
    let e = bad.push_many(&[0.005, 0.01], &[1.0, 2.0, 3.0]).unwrap_err();
    assert!(message(&e).contains("2 numbers a time"), "{}", message(&e));
}
