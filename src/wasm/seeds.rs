//! Multi-seed statistics for the page: the seeded
//! scenarios of `mbkf paper --seeds N --shaping-rule ...` and their
//! aggregation, both by `crate::study::seeds` (the page only runs the
//! scenarios on its workers).

use super::convert::{error_to_js, hook, js_error, parse_error_to_js, read_scenario, to_js};
use crate::error::FieldError;
use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::run::{History, Labels, MethodSummary, Motion, RunResult};
use crate::experiment::scenario::Scenario;
use crate::filter::ShapingRule;
use crate::study::seeds::{seeded_scenarios as core_seeded, SeedsStudy, MAX_SEEDS};
use serde::de::DeserializeOwned;
use wasm_bindgen::prelude::*;

pub(super) fn invalid(fe: FieldError) -> JsValue {
    parse_error_to_js(&fe)
}

pub(super) fn list(v: &JsValue, name: &str) -> Result<Vec<JsValue>, JsValue> {
    if !js_sys::Array::is_array(v) {
        return Err(invalid(FieldError::new(name, "expected an array")));
    }
    Ok(js_sys::Array::from(v).iter().collect())
}

pub(super) fn value<T: DeserializeOwned>(v: JsValue, path: &str) -> Result<T, JsValue> {
    serde_wasm_bindgen::from_value(v).map_err(|e| invalid(FieldError::new(path, e.to_string())))
}

pub(super) fn field(v: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(v, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

/// The seeds: 1..=MAX_SEEDS distinct whole numbers.
pub(super) fn read_seeds(v: JsValue) -> Result<Vec<u32>, JsValue> {
    let seeds: Vec<u32> = value(v, "seeds")?;
    let bad = |m: String| Err(invalid(FieldError::new("seeds", m)));
    if seeds.is_empty() || seeds.len() > MAX_SEEDS {
        return bad(format!("give 1..={MAX_SEEDS} seeds (got {})", seeds.len()));
    }
    for (i, s) in seeds.iter().enumerate() {
        if seeds[..i].contains(s) {
            return bad(format!("seed {s} is listed twice"));
        }
    }
    Ok(seeds)
}

/// Every scenario of `base` with every seed, and AerrorEKF_SH alone for
/// each rule after the first (`study::seeds::seeded_scenarios`).
#[wasm_bindgen(js_name = seededScenarios, unchecked_return_type = "Scenario[]")]
pub fn seeded_scenarios(
    #[wasm_bindgen(unchecked_param_type = "Scenario[]")] base: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number[]")] seeds: JsValue,
    #[wasm_bindgen(unchecked_param_type = "(\"paper\" | \"robust\")[]")] rules: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let base: Vec<Scenario> = list(&base, "base")?
        .iter()
        .enumerate()
        .map(|(i, s)| read_scenario(s).map_err(|e| invalid(within(&format!("base[{i}]"), e))))
        .collect::<Result<_, _>>()?;
    let seeds = read_seeds(seeds)?;
    let rules: Vec<ShapingRule> = value(rules, "rules")?;
    if rules.is_empty() {
        return Err(invalid(FieldError::new("rules", "give at least one rule")));
    }
    to_js(&core_seeded(&base, &seeds, &rules))
}

/// Reads runs given as `{scenario, labels, methods}` (a `RunResult` or
/// `runScenario`'s summary part); `name` is the argument's name in errors.
pub(super) fn read_runs(runs: &JsValue, name: &str) -> Result<Vec<RunResult>, JsValue> {
    let mut results = Vec::new();
    for (i, r) in list(runs, name)?.iter().enumerate() {
        if !r.is_object() {
            return Err(js_error(
                &format!("{name}[{i}]: expected an object"),
                "invalid",
                None,
            ));
        }
        let scenario = read_scenario(&field(r, "scenario"))
            .map_err(|e| invalid(within(&format!("{name}[{i}].scenario"), e)))?;
        let labels: Labels = value(field(r, "labels"), &format!("{name}[{i}].labels"))?;
        let methods: Vec<MethodSummary> =
            value(field(r, "methods"), &format!("{name}[{i}].methods"))?;
        // The core indexes the summaries by DOF and sensor: check their
        // lengths here so that bad input is an error, not a panic.
        for (j, m) in methods.iter().enumerate() {
            check_lengths(m, &labels, &format!("{name}[{i}].methods[{j}]"))?;
        }
        results.push(RunResult {
            scenario,
            labels,
            methods,
            failures: Vec::new(),
            sensors: Vec::new(),
            history: History {
                stride: 1,
                time: Vec::new(),
                truth: Motion::default(),
                model: Motion::default(),
                methods: Vec::new(),
            },
        });
    }
    Ok(results)
}

/// A field error of a nested value, under `prefix`.
pub(super) fn within(prefix: &str, e: FieldError) -> FieldError {
    let path = if e.path.is_empty() {
        prefix.to_string()
    } else {
        format!("{prefix}.{}", e.path)
    };
    FieldError::new(path, e.message)
}

/// A summary has one value per DOF in every RMSE level and one per sensor
/// in every innovation figure.
pub(super) fn check_lengths(m: &MethodSummary, labels: &Labels, path: &str) -> Result<(), JsValue> {
    let (d, c) = (labels.dofs.len(), labels.sensors.len());
    let r = &m.rmse;
    let w = &m.innovation;
    let ok = Level::ALL.iter().all(|&l| r.level(l).len() == d)
        && w.lag1_autocorrelation.len() == c
        && w.ks_distance.len() == c;
    if ok {
        Ok(())
    } else {
        Err(invalid(FieldError::new(
            path,
            format!("expected {d} values per RMSE level and {c} per innovation figure (labels)"),
        )))
    }
}

/// The statistics over seeds (`SeedsStudy::from_runs`) of runs given as
/// `{scenario, labels, methods}` (a `RunResult` or `runScenario`'s
/// summary part), in any order.
#[wasm_bindgen(js_name = seedsStudy, unchecked_return_type = "SeedsStudy")]
pub fn seeds_study(
    #[wasm_bindgen(unchecked_param_type = "number[]")] seeds: JsValue,
    #[wasm_bindgen(unchecked_param_type = "RunSummary[]")] runs: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let seeds = read_seeds(seeds)?;
    let results = read_runs(&runs, "runs")?;
    let study = SeedsStudy::from_runs(&seeds, &results).map_err(|e| error_to_js(&e))?;
    to_js(&study)
}
