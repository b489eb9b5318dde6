//! The step-by-step `Session`: the first two simulations and the readings
//! once, then the observer one step at a time (animations, teaching).

use super::convert::{
    error_to_js, f64_array, hook, js_error, scenario_and_setup, to_js, MethodNameArg, Obj,
    ProgressCallback,
};
use super::progress::JsMonitor;
use crate::error::{Error, FieldError};
use crate::experiment::result::NOT_ESTIMATED;
use crate::experiment::run::{self, OpenLoop, ThreeSimulations};
use crate::experiment::scenario::Scenario;
use crate::observers::{Method, Observer};
use wasm_bindgen::prelude::*;

fn method_from_js(method: &JsValue, scenario: &Scenario) -> Result<Method, JsValue> {
    if method.is_undefined() || method.is_null() {
        return Ok(scenario
            .methods
            .first()
            .copied()
            .unwrap_or(Method::ERROR_EKF));
    }
    let names = Method::names();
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
        let sims = ThreeSimulations::new(setup, 1, OpenLoop::Simulate, &mut monitor)
            .map_err(|e| monitor.error(&e))?;
        let observer = sims.observer(method).map_err(|e| monitor.error(&e))?;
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
    pub fn reset(&mut self) -> Result<(), JsValue> {
        self.observer = self
            .sims
            .observer(self.method)
            .map_err(|e| error_to_js(&e))?;
        self.k = 0;
        self.failed = None;
        Ok(())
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
        to_js(&run::Labels::of(&self.sims.setup))
    }

    /// The observer's estimate at the current step.
    #[wasm_bindgen(unchecked_return_type = "SessionState")]
    pub fn state(&mut self) -> JsValue {
        let o = &self.observer;
        let s = o.state();
        let nd = self.sims.setup.model.n_dependent();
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
            .with(
                "force",
                o.force()
                    .map_or_else(|| JsValue::from_str(NOT_ESTIMATED), f64_array),
            )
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
