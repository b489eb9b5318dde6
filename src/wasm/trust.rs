//! `observability`: the scenario's sensor set checked before any run, per
//! DOF and method family (docs/ALGORITHMS.md, "Observability"); the same
//! value as `mbkf run --json`'s field `observability`.

use super::convert::{error_to_js, hook, scenario_and_setup, to_js};
use crate::trust::observability::observability as observe;
use wasm_bindgen::prelude::*;

/// The observability of a scenario (object or JSON string): per family of
/// methods the Gramian's rank and conditioning, per DOF the verdicts on
/// its position, velocity and force and, when not all observed, a reason
/// naming the sensors. Throws the scenario's problems like `runScenario`.
#[wasm_bindgen(js_name = observability, unchecked_return_type = "Observability")]
pub fn observability(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    let (_, setup) = scenario_and_setup(&scenario)?;
    let found = observe(&setup).map_err(|e| error_to_js(&e))?;
    to_js(&found)
}
