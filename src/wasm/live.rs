//! `LiveObserver`: the streaming observer from JavaScript
//! (src/experiment/readings/live.rs; docs/API.md, "`class LiveObserver`"): push
//! readings at their own times, read the estimates of the last seconds
//! (a ring: memory stays flat however long the stream), close for the
//! summary.

use super::convert::{
    error_to_js, f64_array, hook, js_error, read_optional, scenario_and_setup, to_js,
};
use crate::error::FieldError;
use crate::experiment::readings::Live;
use crate::observers::Method;
use js_sys::{Array, Float64Array, Object, Reflect};
use serde::Deserialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// The ring's default length (s).
const DEFAULT_HISTORY_SECONDS: f64 = 10.0;
/// The most bytes the ring may take.
const MAX_RING_BYTES: usize = 64 << 20;

#[derive(Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct LiveOptions {
    method: Option<Method>,
    history_seconds: Option<f64>,
}

/// The last `capacity` rows, oldest first at `start`.
struct Ring {
    width: usize,
    capacity: usize,
    rows: Vec<f64>,
    start: usize,
    len: usize,
}

impl Ring {
    fn push(&mut self, row: &[f64]) {
        let slot = (self.start + self.len) % self.capacity;
        self.rows[slot * self.width..(slot + 1) * self.width].copy_from_slice(row);
        if self.len < self.capacity {
            self.len += 1;
        } else {
            self.start = (self.start + 1) % self.capacity;
        }
    }

    /// Row `i` of the ring, 0 the oldest.
    fn row(&self, i: usize) -> &[f64] {
        let slot = (self.start + i) % self.capacity;
        &self.rows[slot * self.width..(slot + 1) * self.width]
    }
}

/// A streaming observer of one method: `push(t, readings)` as readings
/// come, `estimates()` for the last `historySeconds`, `close()` for the
/// summary.
#[wasm_bindgen]
pub struct LiveObserver {
    live: Live,
    ring: Ring,
    names: Vec<String>,
    closed: bool,
}

fn invalid(path: &str, message: String) -> JsValue {
    let fe = FieldError::new(path, message);
    js_error(&fe.to_string(), "invalid", Some(&[fe]))
}

/// Numbers of a JS array or Float64Array (`null`/`undefined`/`NaN`: none);
/// `name` in messages.
fn numbers(value: &JsValue, name: &str) -> Result<Vec<f64>, JsValue> {
    if let Some(a) = value.dyn_ref::<Float64Array>() {
        return Ok(a.to_vec());
    }
    if !Array::is_array(value) {
        return Err(invalid(
            name,
            "must be an array or Float64Array of numbers in the sensors' order".into(),
        ));
    }
    Array::from(value)
        .iter()
        .enumerate()
        .map(|(j, v)| {
            if v.is_null() || v.is_undefined() {
                Ok(f64::NAN)
            } else {
                v.as_f64().ok_or_else(|| {
                    invalid(&format!("{name}[{j}]"), "must be a number or null".into())
                })
            }
        })
        .collect()
}

#[wasm_bindgen]
impl LiveObserver {
    /// `new LiveObserver(scenario, {method, historySeconds})`: the method
    /// (default the scenario's first) at its initial state; the ring keeps
    /// the last `historySeconds` (default 10 s) of estimates.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
        #[wasm_bindgen(unchecked_param_type = "LiveOptions")] options: Option<JsValue>,
    ) -> Result<LiveObserver, JsValue> {
        hook();
        let options: LiveOptions = read_optional(options, "options")?;
        let (mut scenario, _) = scenario_and_setup(&scenario)?;
        scenario.methods = vec![options
            .method
            .or(scenario.methods.first().copied())
            .unwrap_or(Method::ERROR_EKF)];
        let setup = crate::experiment::checked::CheckedScenario::new(&scenario)
            .map_err(|e| error_to_js(&e))?;
        let dt = setup.scenario.dt;
        let live = Live::new(setup, &[]).map_err(|e| error_to_js(&e))?;
        let names = live.column_names();
        let seconds = options.history_seconds.unwrap_or(DEFAULT_HISTORY_SECONDS);
        let width = names.len();
        let most = MAX_RING_BYTES / (8 * width);
        if !(seconds > 0.0 && seconds.is_finite() && (seconds / dt).ceil() <= most as f64) {
            return Err(invalid(
                "options.historySeconds",
                format!(
                    "must be > 0 and at most {} s (the ring's {} MB at dt = {dt} s)",
                    most as f64 * dt,
                    MAX_RING_BYTES >> 20
                ),
            ));
        }
        let capacity = ((seconds / dt).ceil() as usize).max(1);
        Ok(LiveObserver {
            live,
            ring: Ring {
                width,
                capacity,
                rows: vec![f64::NAN; capacity * width],
                start: 0,
                len: 0,
            },
            names,
            closed: false,
        })
    }

    /// A reading at time `t` (s): `readings` one number per sensor, in the
    /// scenario's order (`sensors()`), `null`/`NaN` where a sensor has
    /// none. Applied at its nearest step; returns the steps completed (the
    /// steps before this reading's). A time going back or a bad value
    /// throws an Error naming `t` or `readings[j]`, the reading is skipped
    /// and the observer goes on.
    pub fn push(
        &mut self,
        t: f64,
        #[wasm_bindgen(unchecked_param_type = "ArrayLike<number | null> | Float64Array")]
        readings: JsValue,
    ) -> Result<u32, JsValue> {
        if self.closed {
            return Err(invalid("push", "the observer is closed".into()));
        }
        let values = match numbers(&readings, "readings") {
            Ok(v) => v,
            Err(e) => {
                self.live.skip();
                return Err(e);
            }
        };
        let ring = &mut self.ring;
        let done = self
            .live
            .push(t, &values, &[], &mut |row| ring.push(row))
            .map_err(|e| error_to_js(&e))?;
        Ok(done as u32)
    }

    /// Many readings at once, each as [`LiveObserver::push`] in turn:
    /// `times` (s), and `readings` row-major, `sensors().length` numbers a
    /// time (NaN where a sensor has none). One call for a batch of lines
    /// crosses into wasm once, not once a reading (docs/PERFORMANCE.md,
    /// "The live observer"). A row `push` would refuse is skipped, counted
    /// and listed, and the rest are applied. Returns `{steps, skipped:
    /// [{index, path, message}]}`: the steps completed, and the rows
    /// skipped with the path of the field at fault (`times[i]`,
    /// `readings[i]`). An observer that fails throws, as `push` does.
    #[wasm_bindgen(js_name = pushMany, unchecked_return_type = "LivePushed")]
    pub fn push_many(&mut self, times: &[f64], readings: &[f64]) -> Result<JsValue, JsValue> {
        if self.closed {
            return Err(invalid("pushMany", "the observer is closed".into()));
        }
        let width = self.live.layout().labels.len();
        if readings.len() != times.len() * width {
            return Err(invalid(
                "readings",
                format!(
                    "must hold {width} numbers a time ({} for {} times), got {}",
                    times.len() * width,
                    times.len(),
                    readings.len()
                ),
            ));
        }
        let ring = &mut self.ring;
        let skipped = Array::new();
        let mut steps = 0;
        for (i, &t) in times.iter().enumerate() {
            let row = &readings[i * width..(i + 1) * width];
            match self.live.push(t, row, &[], &mut |r| ring.push(r)) {
                Ok(done) => steps += done,
                Err(e) if !self.live.has_failed() => {
                    let field = if e.field_errors().first().is_some_and(|f| f.path == "t") {
                        "times"
                    } else {
                        "readings"
                    };
                    let entry = Object::new();
                    let _ = Reflect::set(&entry, &"index".into(), &JsValue::from_f64(i as f64));
                    let _ = Reflect::set(&entry, &"path".into(), &format!("{field}[{i}]").into());
                    let _ = Reflect::set(&entry, &"message".into(), &e.to_string().into());
                    skipped.push(&entry);
                }
                Err(e) => return Err(error_to_js(&e)),
            }
        }
        let out = Object::new();
        let _ = Reflect::set(&out, &"steps".into(), &JsValue::from_f64(steps as f64));
        let _ = Reflect::set(&out, &"skipped".into(), &skipped);
        Ok(out.into())
    }

    /// The columns of a row: `t`, `reading.<j>`, then the method's
    /// (`errorEKF.crank.position`, ...): `mbkf observe --history`'s names.
    pub fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    /// The sensors' labels, in the order of `push`'s readings.
    pub fn sensors(&self) -> Vec<String> {
        self.live.layout().labels.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn dt(&self) -> f64 {
        self.live.setup().scenario.dt
    }

    /// The last step completed.
    #[wasm_bindgen(getter = stepsDone)]
    pub fn steps_done(&self) -> u32 {
        self.live.steps_done() as u32
    }

    /// The ring: `{columns, series}`, `series[c]` column `c` over the last
    /// `historySeconds` of completed steps, oldest first.
    #[wasm_bindgen(unchecked_return_type = "LiveEstimates")]
    pub fn estimates(&self) -> JsValue {
        let r = &self.ring;
        let series = Array::new();
        let mut column = vec![0.0; r.len];
        for c in 0..r.width {
            for (i, v) in column.iter_mut().enumerate() {
                *v = r.row(i)[c];
            }
            series.push(&f64_array(&column));
        }
        let out = Object::new();
        let columns: Array = self.names.iter().map(|n| JsValue::from_str(n)).collect();
        let _ = Reflect::set(&out, &"columns".into(), &columns);
        let _ = Reflect::set(&out, &"series".into(), &series);
        out.into()
    }

    /// The last completed step's row as `{column: value}` (NaN where
    /// none), or null before the first.
    #[wasm_bindgen(unchecked_return_type = "Record<string, number> | null")]
    pub fn latest(&self) -> JsValue {
        let r = &self.ring;
        if r.len == 0 {
            return JsValue::NULL;
        }
        let out = Object::new();
        for (name, v) in self.names.iter().zip(r.row(r.len - 1)) {
            let _ = Reflect::set(&out, &JsValue::from_str(name), &JsValue::from_f64(*v));
        }
        out.into()
    }

    /// Ends the stream (the last step's readings applied) and returns the
    /// summary: steps, rows, readings per sensor, replaced, off the grid,
    /// gaps, skipped, the method's RMSE (NaN: no truth is pushed).
    #[wasm_bindgen(unchecked_return_type = "LiveSummary")]
    pub fn close(&mut self) -> Result<JsValue, JsValue> {
        if self.closed {
            return to_js(&self.live.summary());
        }
        self.closed = true;
        let ring = &mut self.ring;
        let summary = self
            .live
            .close(&mut |row| ring.push(row))
            .map_err(|e| error_to_js(&e))?;
        to_js(&summary)
    }
}
