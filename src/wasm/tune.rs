//! `tuneScenario(scenario, {methods, onProgress, signal})`: the tuning on
//! any scenario of `mbkf tune SCENARIO.json` (`study/tuning/scenario.rs`,
//! the same search and scores), one scenario run at a time. Between runs
//! it yields to the event loop (a `setTimeout(0)`), so that the caller's
//! `AbortSignal` can be aborted and the page stays responsive; docs/API.md,
//! `tuneScenario`.

use super::convert::{error_to_js, hook, read_scenario, to_js, ProgressCallback};
use super::progress::JsMonitor;
use super::seeds::{field, invalid, value};
use crate::error::{Error, FieldError};
use crate::experiment::run::Scaled;
use crate::observers::Method;
use crate::study::compare::run_compare_scenario;
use crate::study::tuning::scenario::{outcomes_of, ScenarioSearch};
use crate::study::tuning::search::MAX_RUNS;
use crate::study::tuning::JUDGING_SEEDS;
use js_sys::{Function, Promise, Reflect};
use wasm_bindgen::prelude::*;
use wasm_bindgen_futures::JsFuture;

#[wasm_bindgen]
extern "C" {
    /// `{methods?, onProgress?, signal?}` (typed in the .d.ts).
    #[wasm_bindgen(typescript_type = "TuneOptions")]
    pub type TuneOptionsArg;
}

/// Tunes every chosen method of `scenario` (`options.methods`, names of
/// its methods; absent: all of them). `onProgress(fraction, stage)` as
/// `runScenario`'s (returning `false` cancels); an aborted
/// `options.signal` cancels at the next run. Resolves to
/// `{score, methods, patch, runs}` (`ScenarioTuning` in the .d.ts).
#[wasm_bindgen(js_name = tuneScenario, unchecked_return_type = "Promise<ScenarioTuning>")]
pub async fn tune_scenario(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
    options: Option<TuneOptionsArg>,
) -> Result<JsValue, JsValue> {
    hook();
    let options: JsValue = options.map_or(JsValue::UNDEFINED, Into::into);
    let scenario = read_scenario(&scenario).map_err(invalid)?;
    let methods_arg = field_of(&options, "methods");
    let methods: Vec<Method> = if methods_arg.is_undefined() || methods_arg.is_null() {
        Vec::new()
    } else {
        value(methods_arg, "methods")?
    };
    let signal = field_of(&options, "signal");
    let callback = field_of(&options, "onProgress");
    let callback =
        (!callback.is_undefined()).then(|| callback.unchecked_into::<ProgressCallback>());
    let mut monitor = JsMonitor::new(callback)?;
    let mut search =
        ScenarioSearch::new(&scenario, &methods, false).map_err(|e| error_to_js(&e))?;
    // The runs a search takes at most: the references and the judging on
    // every seed, the searches on the tuning seed.
    let seeds = JUDGING_SEEDS.count() as f64;
    let readings = scenario
        .methods
        .iter()
        .any(|m| crate::experiment::scenario::takes_reading_time(*m));
    let total = 2.0 * seeds + 1.0 + MAX_RUNS as f64 * if readings { 2.0 } else { 1.0 };
    let mut done = 0.0;
    while let Some(batch) = search.next_batch() {
        let mut outcomes = Vec::with_capacity(batch.len());
        for sc in &batch {
            yield_to_event_loop().await?;
            if aborted(&signal) {
                return Err(error_to_js(&Error::Cancelled));
            }
            let mut scaled = Scaled {
                inner: &mut monitor,
                start: (done / total).min(1.0),
                span: 1.0 / total,
            };
            let run = run_compare_scenario(sc, &mut scaled).map_err(|e| monitor.error(&e))?;
            outcomes.push(outcomes_of(&run));
            done += 1.0;
        }
        search.record(outcomes).map_err(|e| error_to_js(&e))?;
    }
    monitor.done();
    to_js(&search.finish())
}

fn field_of(options: &JsValue, key: &str) -> JsValue {
    if options.is_object() {
        field(options, key)
    } else {
        JsValue::UNDEFINED
    }
}

/// Whether `signal` (an `AbortSignal`, or undefined) is aborted.
fn aborted(signal: &JsValue) -> bool {
    signal.is_object()
        && Reflect::get(signal, &JsValue::from_str("aborted"))
            .map(|v| v.is_truthy())
            .unwrap_or(false)
}

/// A macrotask's wait (`setTimeout(resolve, 0)`): events queued meanwhile
/// (an abort, a worker's message) are handled before the next run.
async fn yield_to_event_loop() -> Result<(), JsValue> {
    let set_timeout = Reflect::get(&js_sys::global(), &JsValue::from_str("setTimeout"))?;
    let Some(set_timeout) = set_timeout.dyn_ref::<Function>() else {
        return Err(invalid(FieldError::new("", "setTimeout is not available")));
    };
    let wait = Promise::new(&mut |resolve, _| {
        let _ = set_timeout.call2(&JsValue::NULL, &resolve, &JsValue::from_f64(0.0));
    });
    JsFuture::from(wait).await.map(|_| ())
}
