//! Progress of a run as JS callbacks: `onProgress(fraction, stage)`,
//! throttled; `false` or an exception from it cancels the run.

use super::convert::{error_to_js, js_error, now_seconds, ProgressCallback};
use crate::error::{Error, FieldError};
use crate::experiment::run::Monitor;
use js_sys::Function;
use wasm_bindgen::prelude::*;

/// A monitor calling a JS `onProgress(fraction, stage)` at most every
/// `THROTTLE` seconds; `false` from the callback cancels, an exception in
/// it cancels and is re-thrown to the caller.
pub(crate) struct JsMonitor {
    callback: Option<Function>,
    /// Seconds, for the throttle (`performance.now()`; tests inject one).
    clock: fn() -> f64,
    last: f64,
    thrown: Option<JsValue>,
}

const THROTTLE: f64 = 0.05;

impl JsMonitor {
    pub(crate) fn new(callback: Option<ProgressCallback>) -> Result<Self, JsValue> {
        Self::with_clock(callback, now_seconds)
    }

    pub(crate) fn with_clock(
        callback: Option<ProgressCallback>,
        clock: fn() -> f64,
    ) -> Result<Self, JsValue> {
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
            clock,
            last: clock(),
            thrown: None,
        })
    }

    fn call(&mut self, fraction: f64, stage: &str) -> bool {
        let Some(cb) = &self.callback else {
            return true;
        };
        self.last = (self.clock)();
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
    pub(crate) fn done(&mut self) {
        self.call(1.0, "done");
    }

    /// The JS error of a core error, or what the callback threw.
    pub(crate) fn error(&mut self, e: &Error) -> JsValue {
        match (e, self.thrown.take()) {
            (Error::Cancelled, Some(thrown)) => thrown,
            _ => error_to_js(e),
        }
    }
}

impl Monitor for JsMonitor {
    fn progress(&mut self, fraction: f64, stage: &str) -> bool {
        if self.callback.is_none() || (self.clock)() - self.last < THROTTLE {
            return true;
        }
        self.call(fraction.clamp(0.0, 1.0), stage)
    }

    fn now(&self) -> f64 {
        now_seconds()
    }
}
