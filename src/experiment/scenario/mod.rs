//! The one scenario format (serde, camelCase) shared by the CLI, the wasm
//! API, the page and its URL. `Scenario::default()` is the paper's set-up:
//! four-bar, encoder on the crank, the three methods, 180 s at 200 Hz with
//! 20 s of warm-up, gravity error 1 m/s^2 and initial-angle error pi/16.

use crate::error::{Error, FieldError, Problems, Result};
use crate::experiment::json_path;
use crate::filter::ShapingRule;
use crate::model::linkage::limits::{MAX_BARS, MAX_DAMPING, MAX_GRAVITY, MAX_TORQUE, MAX_VELOCITY};
use crate::model::linkage::{presets, LinkageDescription};
use crate::model::sensors::{self, SensorSpec};
use crate::observers::{Method, PAPER_METHODS};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

mod forms;
mod per_method;

pub use per_method::{takes_reading_time, PerMethod};

/// Largest number of integration steps one run may take (2 h at 200 Hz).
pub const MAX_STEPS: usize = 1_440_000;
/// Fewest integration steps of a run.
pub const MIN_STEPS: usize = 10;
/// Largest integration step (s).
pub const MAX_DT: f64 = 0.05;
/// Largest plant-noise variance and initial covariance.
pub const MAX_VARIANCE: f64 = 1e6;
/// Largest `filter.readingTime` (s).
pub const MAX_READING_TIME: f64 = 1e6;
/// Largest |initial-angle error| (rad): a full turn.
pub const MAX_ANGLE_ERROR: f64 = 2.0 * PI;
/// Largest mass or length factor of a bar of the model.
pub const MAX_SCALE: f64 = 1e3;
/// Largest shaping threshold (in units of 1/sqrt(n)).
pub const MAX_SH_THRESHOLD: f64 = 1e3;

/// Which mechanism: a preset name or a full description.
#[derive(Debug, Clone, PartialEq)]
pub enum Mechanism {
    Preset(String),
    Custom(Box<LinkageDescription>),
}

/// Which sensors: a named set of the paper or a list.
#[derive(Debug, Clone, PartialEq)]
pub enum Sensors {
    Named(String),
    Custom(Vec<SensorSpec>),
}

/// A bar or body of the model with wrong mass, size or inertia.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct BarError {
    /// The name of a bar or a body.
    pub bar: String,
    /// The model's mass is the true mass times this factor.
    #[serde(default = "one")]
    #[schemars(range(max = MAX_SCALE), extend("exclusiveMinimum" = 0.0))]
    pub mass_scale: f64,
    /// The model's length is the true length times this factor (a body's
    /// every dimension: its points' places and its centre).
    #[serde(default = "one")]
    #[schemars(range(max = MAX_SCALE), extend("exclusiveMinimum" = 0.0))]
    pub length_scale: f64,
    /// A body's moment of inertia in the model is the true one times the
    /// mass factor, the length factor squared and this factor (a bar's is
    /// its `m l^2 / 12`: describe it as a body to change it alone).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    #[schemars(range(max = MAX_SCALE), extend("exclusiveMinimum" = 0.0))]
    pub inertia_scale: f64,
}

/// A fault of the real mechanism that starts during the run: unmodelled
/// damping and torque at every DOF from `time` on (to watch adaptation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Onset {
    /// When the fault starts (s); at most the duration.
    #[schemars(range(min = 0.0))]
    pub time: f64,
    /// Extra viscous damping (N m s/rad).
    #[serde(default)]
    #[schemars(range(min = 0.0, max = MAX_DAMPING))]
    pub damping: f64,
    /// Extra constant torque (N m).
    #[serde(default)]
    #[schemars(range(min = -MAX_TORQUE, max = MAX_TORQUE))]
    pub torque: f64,
}

/// How the model differs from the ground truth (paper Section 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ModelErrors {
    /// Model gravity minus true gravity along y (m/s^2): +1 gives the
    /// model -8.81 for a true -9.81.
    #[schemars(range(min = -MAX_GRAVITY, max = MAX_GRAVITY))]
    pub gravity: f64,
    /// Added to every DOF's initial angle in the model (rad).
    #[schemars(range(min = -MAX_ANGLE_ERROR, max = MAX_ANGLE_ERROR))]
    pub initial_angle: f64,
    /// Added to every DOF's initial velocity in the model (rad/s).
    #[schemars(range(min = -MAX_VELOCITY, max = MAX_VELOCITY))]
    pub initial_velocity: f64,
    /// Bars of the model with wrong mass or length.
    #[schemars(length(max = MAX_BARS))]
    pub bars: Vec<BarError>,
    /// Viscous damping at every DOF of the real mechanism that the model
    /// lacks (N m s/rad).
    #[schemars(range(min = 0.0, max = MAX_DAMPING))]
    pub damping: f64,
    /// Constant torque at every DOF of the real mechanism that the model
    /// lacks (N m).
    #[schemars(range(min = -MAX_TORQUE, max = MAX_TORQUE))]
    pub torque: f64,
    /// A fault that appears in the real mechanism during the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub onset: Option<Onset>,
}

impl Default for ModelErrors {
    fn default() -> Self {
        Self {
            gravity: 1.0,
            initial_angle: PI / 16.0,
            initial_velocity: 0.0,
            bars: Vec::new(),
            damping: 0.0,
            torque: 0.0,
            onset: None,
        }
    }
}

/// Filter parameters (docs/ALGORITHMS.md, "errorEKF with force estimation" to "AerrorEKF_SH").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct FilterParams {
    /// errorEKF plant-noise variance of each DOF acceleration (rad^2/s^4),
    /// also the adaptive methods' starting value, and the force-free
    /// methods' intensity (rad^2/s^3): a number for every method or an
    /// object keyed by method name (`PerMethod`); default: the preset's
    /// tuned value (required for a custom linkage).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "per_method::plant_noise_schema")]
    pub plant_noise: Option<PerMethod>,
    /// Initial covariance P0 = p0 I.
    #[schemars(range(max = MAX_VARIANCE), extend("exclusiveMinimum" = 0.0))]
    pub initial_covariance: f64,
    /// ML window N (corrections); at most the number of readings of the run.
    #[schemars(range(min = 2))]
    pub ml_window: usize,
    /// Shaping-filter window n (innovations); at most the number of readings.
    #[schemars(range(min = 2))]
    pub sh_window: usize,
    /// Initial psi.
    #[schemars(range(min = 0.0, max = 1.0))]
    pub initial_psi: f64,
    /// Shaping threshold in units of the white-noise std 1/sqrt(n).
    #[schemars(range(min = 0.0, max = MAX_SH_THRESHOLD))]
    pub sh_threshold: f64,
    /// The rule that moves psi: `paper` (Eqs. 21-23 as specified) or
    /// `robust` (src/filter/shaping/robust.rs); the names are
    /// `filter::SHAPING_RULES`.
    #[schemars(schema_with = "rule_name_schema")]
    pub shaping_rule: ShapingRule,
    /// The augmented shaping filter (errorEKF_SHaug, AerrorEKF_SHaug):
    /// window of corrected acceleration errors for the weights.
    #[schemars(range(min = 2, max = MAX_STEPS))]
    pub sh_aug_window: usize,
    /// Its initial weight W (0: white noise, 1: random walk).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub sh_aug_initial_weight: f64,
    /// Its plant noise S on each DOF's acceleration noise state
    /// (rad^2/s^4); default: the preset's, or `plantNoise` for every DOF.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = 0.0, max = MAX_VARIANCE)), length(max = 8))]
    pub sh_aug_noise: Option<Vec<f64>>,
    /// Its initial covariance of the noise states.
    #[schemars(range(max = MAX_VARIANCE), extend("exclusiveMinimum" = 0.0))]
    pub sh_aug_initial_covariance: f64,
    /// CEKF's and CEKF_TR's reading intensity `Rc = tau Rv` as the time
    /// `tau` (s) for every sensor (`Rv` its variance); default: the
    /// preset's choice per sensor kind (`mbkf tune --reading-time`), or the
    /// literature's `Rc = Rv` (1 s) for a custom linkage. A number or an
    /// object keyed by CEKF, CEKF_TR (`PerMethod`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "per_method::reading_time_schema")]
    pub reading_time: Option<PerMethod>,
    /// The UKF's spread of the sigma points alpha (0 < alpha <= 1).
    #[schemars(range(max = 1.0), extend("exclusiveMinimum" = 0.0))]
    pub ukf_alpha: f64,
    /// The UKF's prior-knowledge weight beta (2: Gaussian).
    #[schemars(range(min = 0.0, max = 10.0))]
    pub ukf_beta: f64,
    /// The UKF's secondary scaling kappa; L + lambda = alpha^2 (L + kappa)
    /// must be > 0, L = 2 g.
    #[schemars(range(min = -10.0, max = 10.0))]
    pub ukf_kappa: f64,
}

impl Default for FilterParams {
    fn default() -> Self {
        Self {
            plant_noise: None,
            initial_covariance: 7.6154e-3,
            ml_window: 500,
            sh_window: 500,
            initial_psi: 0.0,
            sh_threshold: 1.96,
            shaping_rule: ShapingRule::PAPER,
            sh_aug_window: 250,
            sh_aug_initial_weight: 0.0,
            sh_aug_noise: None,
            sh_aug_initial_covariance: 1e-3,
            reading_time: None,
            ukf_alpha: 1e-3,
            ukf_beta: 2.0,
            ukf_kappa: 0.0,
        }
    }
}

/// The warm-up of a run of `duration` s when its scenario gives none: the
/// paper's 20 s, or a fifth of a run shorter than 100 s, so that a short
/// run keeps most of its record (docs/API.md, `defaultWarmup`). The one rule of
/// the CLI, the scenario files and the wasm API (`defaultWarmup`).
pub fn default_warmup(duration: f64) -> f64 {
    DEFAULT_WARMUP.min(duration / 5.0)
}

/// The paper's warm-up (s), the default of a run of 100 s or more.
pub const DEFAULT_WARMUP: f64 = 20.0;

/// A three-simulation scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
#[schemars(title = "mbkf scenario")]
pub struct Scenario {
    pub mechanism: Mechanism,
    pub sensors: Sensors,
    /// The observers to run, each at most once (method names as in
    /// `mbkf run --method`).
    #[schemars(schema_with = "method_names_schema")]
    pub methods: Vec<Method>,
    pub model_errors: ModelErrors,
    /// Integration step (s); readings come every `sampleEvery` steps.
    #[schemars(range(max = MAX_DT), extend("exclusiveMinimum" = 0.0))]
    pub dt: f64,
    /// Simulated time (s): between MIN_STEPS and MAX_STEPS steps of dt.
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub duration: f64,
    /// Statistics use t >= warmup (s); below the duration. Absent: the
    /// default warm-up of the duration, min(20 s, duration / 5).
    #[schemars(range(min = 0.0))]
    pub warmup: f64,
    /// Seed of the sensor noise.
    #[schemars(range(max = u32::MAX))]
    pub seed: u32,
    /// Steps between readings (1: a reading every step, 200 Hz at 5 ms).
    #[schemars(range(min = 1))]
    pub sample_every: usize,
    pub filter: FilterParams,
    /// Also smooth: each method with a smoother (the error-state filters)
    /// runs the fixed-interval smoother over the whole record after its
    /// forward pass, and its smoothed estimates are evaluated beside the
    /// filtered ones (docs/ALGORITHMS.md, "The fixed-interval smoother").
    pub smooth: bool,
    /// The JSON Schema this file follows, for editors
    /// (`docs/scenario.schema.json`); ignored, and not written back.
    #[serde(rename = "$schema", skip_serializing)]
    #[schemars(with = "String")]
    pub schema: Option<String>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            mechanism: Mechanism::Preset("four-bar".into()),
            sensors: Sensors::Named("encoder".into()),
            methods: PAPER_METHODS.to_vec(),
            model_errors: ModelErrors::default(),
            dt: 0.005,
            duration: 180.0,
            warmup: default_warmup(180.0),
            seed: 1,
            sample_every: 1,
            filter: FilterParams::default(),
            smooth: false,
            schema: None,
        }
    }
}

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

impl Scenario {
    /// Parses JSON; type errors name the field path (`filter.mlWindow: ...`).
    /// Text after the scenario and lists where objects belong (serde would
    /// read a struct from the list of its field values in order) are
    /// errors too.
    pub fn from_json(text: &str) -> Result<Self> {
        Self::parse(text).map_err(|e| Error::Parse(e.to_string()))
    }

    /// [`Scenario::from_json`] with the problem as a located field error
    /// (path "" for the whole text): the CLI and the wasm API both parse
    /// scenarios here.
    pub fn parse(text: &str) -> std::result::Result<Self, FieldError> {
        let mut scenario: Self = parse_located(text, "after the scenario: ")?;
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| FieldError::new("", e.to_string()))?;
        if let Some(path) = list_for_object(&value) {
            return Err(if path.is_empty() {
                FieldError::new(
                    "",
                    "a scenario must be a JSON object with named fields, not a list",
                )
            } else {
                FieldError::new(
                    path,
                    "invalid type: a list, expected an object with named fields",
                )
            });
        }
        if value.get("warmup").is_none() {
            scenario.warmup = default_warmup(scenario.duration);
        }
        Ok(scenario)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scenario always serializes")
    }

    /// Number of integration steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// The linkage description of the mechanism.
    pub fn linkage(&self) -> Result<LinkageDescription> {
        match &self.mechanism {
            Mechanism::Preset(name) => presets::by_name(name).ok_or_else(|| {
                Error::field(
                    "mechanism",
                    format!(
                        "unknown mechanism \"{name}\"; presets are {}",
                        presets::NAMES.join(", ")
                    ),
                )
            }),
            Mechanism::Custom(d) => Ok((**d).clone()),
        }
    }

    /// The hand-tuned plant noise in force: the field's number, or the
    /// preset's; given per method only, the first method's
    /// ([`Scenario::plant_noise_for`] is each method's).
    pub fn plant_noise(&self) -> Option<f64> {
        let number = self.filter.plant_noise.as_ref().and_then(PerMethod::number);
        number
            .or(match &self.mechanism {
                Mechanism::Preset(name) => crate::observers::tuned::random_walk(name),
                Mechanism::Custom(_) => None,
            })
            .or_else(|| self.methods.first().and_then(|m| self.plant_noise_for(*m)))
    }

    /// The augmented filter's plant noise S per DOF for `g` DOFs with
    /// `method`: the field, the preset's, or the method's plant noise on
    /// every DOF.
    pub fn sh_aug_noise(&self, g: usize, method: Method) -> Option<Vec<f64>> {
        if let Some(v) = &self.filter.sh_aug_noise {
            return Some(v.clone());
        }
        if let Mechanism::Preset(name) = &self.mechanism {
            if let Some(v) = crate::observers::tuned::augmented_noise(name) {
                return Some(v);
            }
        }
        self.plant_noise_for(method).map(|q| vec![q; g])
    }

    /// The first step whose state counts in the statistics (t >= warmup).
    pub fn warmup_step(&self) -> usize {
        (self.warmup / self.dt - 1e-9).ceil().max(1.0) as usize
    }

    /// The number of readings of the run, when dt, duration and
    /// sampleEvery are valid (as check_ranges' step count).
    fn readings(&self) -> Option<usize> {
        let valid = self.dt.is_finite()
            && self.dt > 0.0
            && self.dt <= MAX_DT
            && self.duration.is_finite()
            && self.duration > 0.0
            && self.sample_every > 0;
        valid.then(|| self.steps() / self.sample_every)
    }

    /// Checks a window of `w` readings (the ML or the shaping window),
    /// reporting at `path` (`filter.mlWindow`; a sweep's grid names its own).
    pub fn check_window(&self, p: &mut Problems, path: &str, w: usize) {
        let readings = self.readings().unwrap_or(usize::MAX);
        if w < 2 {
            p.push(path, format!("must be >= 2 (got {w})"));
        } else if w > readings {
            p.push(
                path,
                format!("must not exceed the number of readings of the run ({readings}) (got {w})"),
            );
        }
    }
}

/// Parses `text` as a `T`; a failure is one problem at the path of the
/// value serde_json's error points at ("" for the whole text;
/// `experiment/json_path.rs`). Text after the value is an error whose
/// message starts with `trailing` (e.g. "after the scenario: ").
pub fn parse_located<T: serde::de::DeserializeOwned>(
    text: &str,
    trailing: &str,
) -> std::result::Result<T, FieldError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let value = T::deserialize(&mut *de).map_err(|e| {
        // A syntax error is placed just past the byte it could not read.
        let back = usize::from(e.classify() != serde_json::error::Category::Data);
        let path = json_path::offset_of(text, e.line(), e.column())
            .map_or_else(String::new, |at| {
                json_path::path_at(text, at.saturating_sub(back))
            });
        FieldError::new(path, e.to_string())
    })?;
    // `deserialize` stops after the value: reject trailing characters.
    de.end()
        .map_err(|e| FieldError::new("", format!("{trailing}{e}")))?;
    Ok(value)
}

/// The path of the first list where the scenario format has an object
/// (`""`: the whole text), if any.
fn list_for_object(v: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    let Value::Object(root) = v else {
        return v.is_array().then(String::new);
    };
    let mut objects: Vec<(String, &Value)> = Vec::new();
    for key in ["filter", "modelErrors", "mechanism"] {
        if let Some(x) = root.get(key) {
            objects.push((key.to_string(), x));
        }
    }
    let mut lists: Vec<(String, &Value)> = Vec::new();
    if let Some(x) = root.get("sensors") {
        lists.push(("sensors".into(), x));
    }
    if let Some(Value::Object(e)) = root.get("modelErrors") {
        if let Some(x) = e.get("onset") {
            objects.push(("modelErrors.onset".into(), x));
        }
        if let Some(x) = e.get("bars") {
            lists.push(("modelErrors.bars".into(), x));
        }
    }
    if let Some(Value::Object(m)) = root.get("mechanism") {
        for key in ["points", "bars", "bodies", "dofs"] {
            if let Some(x) = m.get(key) {
                lists.push((format!("mechanism.{key}"), x));
            }
        }
    }
    for (path, list) in lists {
        if let Value::Array(a) = list {
            objects.extend(
                a.iter()
                    .enumerate()
                    .map(|(i, x)| (format!("{path}[{i}]"), x)),
            );
        }
    }
    objects
        .into_iter()
        .find(|(_, x)| x.is_array())
        .map(|(path, _)| path)
}

/// The schema of `methods`: names from the methods table (observers/methods.rs).
fn method_names_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let names: Vec<&str> = Method::all().map(Method::name).collect();
    schemars::json_schema!({
        "type": "array",
        "items": {"type": "string", "enum": names},
        "minItems": 1,
        "uniqueItems": true,
    })
}

/// The schema of `filter.shapingRule`: names from the rules table.
fn rule_name_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let names: Vec<&str> = ShapingRule::all().map(ShapingRule::name).collect();
    schemars::json_schema!({"type": "string", "enum": names})
}

pub(crate) fn method_names() -> String {
    Method::names()
}

/// The sensor specs of `sel` on linkage `l`.
pub fn sensor_specs(sel: &Sensors, l: &crate::model::linkage::Linkage) -> Result<Vec<SensorSpec>> {
    match sel {
        Sensors::Named(name) => sensors::named_set(name, l),
        Sensors::Custom(list) => Ok(list.clone()),
    }
}

/// The JSON Schema (draft 2020-12) of the scenario format, generated from
/// these types: `mbkf schema` prints it and `docs/scenario.schema.json`
/// is its published copy (tests/schema.rs keeps the two equal and checks
/// its ranges against [`Scenario::check_ranges`]). Cross-field bounds
/// (warm-up below the duration, windows at most the number of readings,
/// names of bars and points) are the core's alone.
pub fn json_schema() -> serde_json::Value {
    let mut schema = schemars::schema_for!(Scenario).to_value();
    if let Some(root) = schema.as_object_mut() {
        root.insert(
            "$id".into(),
            "https://github.com/mbkf/mbkf/blob/main/docs/scenario.schema.json".into(),
        );
    }
    schema
}
