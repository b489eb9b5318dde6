//! Recorded readings from JavaScript (src/experiment/readings/,
//! docs/READINGS.md): `observeReadings` runs a scenario's methods on a
//! readings CSV, `readingsCsv` writes a simulated run's readings in that
//! format.

use super::api::RunOptions;
use super::convert::{
    hook, js_error, run_result_to_js, scenario_and_setup, scenario_and_setup_smoothing, set, to_js,
    ProgressCallback, RunOptionsArg,
};
use super::progress::JsMonitor;
use crate::error::FieldError;
use crate::experiment::readings;
use crate::experiment::run::{OpenLoop, ThreeSimulations};
use js_sys::JsString;
use std::io::{BufReader, Read};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// UTF-16 code units converted per piece of a JS string.
const CHUNK: u32 = 1 << 16;

/// A JS string read piece by piece as UTF-8, so that a long file is never
/// copied into WebAssembly memory whole.
struct JsText {
    text: JsString,
    at: u32,
    len: u32,
    piece: Vec<u8>,
    used: usize,
}

impl JsText {
    fn new(text: JsString) -> Self {
        let len = text.length();
        Self {
            text,
            at: 0,
            len,
            piece: Vec::new(),
            used: 0,
        }
    }
}

impl Read for JsText {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        if self.used == self.piece.len() {
            if self.at >= self.len {
                return Ok(0);
            }
            let mut end = (self.at + CHUNK).min(self.len);
            // Never split a surrogate pair between two pieces.
            if end < self.len
                && (0xD800..0xDC00).contains(&(self.text.char_code_at(end - 1) as u32))
            {
                end -= 1;
            }
            self.piece = String::from(self.text.slice(self.at, end)).into_bytes();
            self.used = 0;
            self.at = end;
        }
        let n = out.len().min(self.piece.len() - self.used);
        out[..n].copy_from_slice(&self.piece[self.used..self.used + n]);
        self.used += n;
        Ok(n)
    }
}

fn csv_text(csv: &JsValue) -> Result<JsString, JsValue> {
    csv.dyn_ref::<JsString>().cloned().ok_or_else(|| {
        let fe = FieldError::new("csv", "must be a string (the text of a readings CSV file)");
        js_error(&fe.to_string(), "invalid", Some(&[fe]))
    })
}

/// Runs the scenario's methods on recorded readings (a CSV text: `t`, one
/// column `reading.<j>` per sensor, optional truth columns
/// `gt.<dof>.<quantity>`; docs/READINGS.md), with the scenario's model
/// with errors from its initial state. The result is `runScenario`'s
/// (RMSE NaN and truth histories empty where the file gives no truth) plus
/// `readings: {rows, steps, duration, readings, truthColumns}`. A bad file
/// throws an Error whose `problems[0].path` names the row and column.
#[wasm_bindgen(js_name = observeReadings, unchecked_return_type = "ObservedRun")]
pub fn observe_readings(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] csv: JsValue,
    #[wasm_bindgen(js_name = onProgress)] on_progress: Option<ProgressCallback>,
    options: Option<RunOptionsArg>,
) -> Result<JsValue, JsValue> {
    hook();
    let mut monitor = JsMonitor::new(on_progress)?;
    let options = RunOptions::read(options)?;
    let text = csv_text(&csv)?;
    let (scenario, _) = scenario_and_setup_smoothing(&scenario, options.smooth)?;
    let size = u64::from(text.length());
    let input = BufReader::with_capacity(1 << 16, JsText::new(text));
    let result = readings::observe_readings(
        &scenario,
        input,
        Some(size),
        options.max_points,
        &mut monitor,
    )
    .map_err(|e| monitor.error(&e))?;
    let out = run_result_to_js(&result.run)?;
    set(&out, "readings", &to_js(&result.readings)?);
    monitor.done();
    Ok(out)
}

/// The readings of a scenario's three simulations as a readings CSV with
/// its truth columns (a row per step): what `mbkf run --readings-out`
/// writes; `observeReadings` on it gives the run's results.
#[wasm_bindgen(js_name = readingsCsv)]
pub fn readings_csv(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
    #[wasm_bindgen(js_name = onProgress)] on_progress: Option<ProgressCallback>,
) -> Result<String, JsValue> {
    hook();
    let mut monitor = JsMonitor::new(on_progress)?;
    let (_, setup) = scenario_and_setup(&scenario)?;
    let stride = setup.steps.max(1);
    let sims = ThreeSimulations::new(setup, stride, OpenLoop::Skip, &mut monitor)
        .map_err(|e| monitor.error(&e))?;
    let mut out = Vec::new();
    readings::write_readings(&mut out, &sims, true)
        .map_err(|e| js_error(&format!("internal: {e}"), "internal", None))?;
    monitor.done();
    String::from_utf8(out).map_err(|e| js_error(&format!("internal: {e}"), "internal", None))
}
