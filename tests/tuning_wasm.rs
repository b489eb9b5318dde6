//! `tuneScenario` under Node (`CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=
//! wasm-bindgen-test-runner cargo test --target wasm32-unknown-unknown
//! --test tuning_wasm`): the promise's result, its errors at their fields,
//! and cancelling by an `AbortSignal`.
#![cfg(target_arch = "wasm32")]

use js_sys::{Array, Function, Reflect};
use mbkf::wasm;
use serde_json::{json, Value};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

fn js(v: &Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

fn to_json(v: &JsValue) -> Value {
    serde_json::from_str(&String::from(js_sys::JSON::stringify(v).unwrap())).unwrap()
}

fn scenario() -> Value {
    json!({
        "mechanism": "pendulum",
        "methods": ["errorEKF", "DEKF"],
        "duration": 4.0,
        "warmup": 1.0,
        "filter": {"plantNoise": 0.5, "mlWindow": 100, "shWindow": 100},
    })
}

fn options(v: Value) -> wasm::TuneOptionsArg {
    js(&v).unchecked_into()
}

#[wasm_bindgen_test]
async fn tune_scenario_resolves_to_the_patch_and_the_searches() {
    let calls = std::rc::Rc::new(std::cell::Cell::new(0));
    let counted = calls.clone();
    let progress = Closure::<dyn FnMut(f64, String) -> JsValue>::new(move |_f, _s| {
        counted.set(counted.get() + 1);
        JsValue::TRUE
    });
    let opts = js(&json!({"methods": ["DEKF"]}));
    Reflect::set(&opts, &"onProgress".into(), progress.as_ref()).unwrap();
    let r = wasm::tune_scenario(js(&scenario()), Some(opts.unchecked_into()))
        .await
        .unwrap();
    let r = to_json(&r);
    assert_eq!(r["score"], "rmse");
    let methods = r["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 1);
    assert_eq!(methods[0]["method"], "DEKF");
    let tried = methods[0]["plantNoise"]["tried"].as_array().unwrap();
    assert!(tried.len() >= 5 && tried.len() <= 11, "{tried:?}");
    assert_eq!(methods[0]["judged"].as_array().unwrap().len(), 9);
    let chosen = &methods[0]["plantNoise"]["chosen"];
    assert_eq!(
        r["patch"],
        json!({"filter": {"plantNoise": {"DEKF": chosen}}})
    );
    assert!(
        calls.get() >= 1,
        "onProgress was called (at least the final report)"
    );
}

#[wasm_bindgen_test]
async fn tune_scenario_rejects_bad_input_at_its_field() {
    let e = wasm::tune_scenario(js(&scenario()), Some(options(json!({"methods": ["UKF"]}))))
        .await
        .unwrap_err();
    let message = Reflect::get(&e, &"message".into())
        .unwrap()
        .as_string()
        .unwrap();
    assert!(
        message.starts_with("methods: UKF is not a method of the scenario"),
        "{message}"
    );

    let mut bad = scenario();
    bad["filter"]["plantNoise"] = json!({"UKF": 1.0});
    let e = wasm::tune_scenario(js(&bad), None).await.unwrap_err();
    let problems = to_json(&Reflect::get(&e, &"problems".into()).unwrap());
    assert_eq!(problems[0]["path"], "filter.plantNoise.UKF", "{problems}");
}

#[wasm_bindgen_test]
async fn an_aborted_signal_cancels_the_tuning() {
    let global = js_sys::global();
    let class: Function = Reflect::get(&global, &"AbortController".into())
        .unwrap()
        .unchecked_into();
    let controller = Reflect::construct(&class, &Array::new()).unwrap();
    let abort: Function = Reflect::get(&controller, &"abort".into())
        .unwrap()
        .unchecked_into();
    abort.call0(&controller).unwrap();
    let opts = js(&json!({}));
    let signal = Reflect::get(&controller, &"signal".into()).unwrap();
    Reflect::set(&opts, &"signal".into(), &signal).unwrap();
    let e = wasm::tune_scenario(js(&scenario()), Some(opts.unchecked_into()))
        .await
        .unwrap_err();
    let kind = Reflect::get(&e, &"kind".into()).unwrap();
    assert_eq!(
        kind.as_string().as_deref(),
        Some("cancelled"),
        "{:?}",
        to_json(&e)
    );
}
