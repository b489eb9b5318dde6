//! The one scenario format (serde, camelCase) shared by the CLI, the wasm
//! API, the page and its URL. `Scenario::default()` is the paper's set-up:
//! four-bar, encoder on the crank, the three methods, 180 s at 200 Hz with
//! 20 s of warm-up, gravity error 1 m/s^2 and initial-angle error pi/16.

use crate::error::{show, Error, Problems, Result};
use crate::filter::{Method, ShapingRule};
use crate::model::linkage::{presets, LinkageDescription};
use crate::model::sensors::{self, SensorSpec};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::f64::consts::PI;
use std::fmt;

/// Largest number of integration steps one run may take (2 h at 200 Hz).
pub const MAX_STEPS: usize = 1_440_000;
/// Fewest integration steps of a run.
pub const MIN_STEPS: usize = 10;
/// Largest integration step (s).
pub const MAX_DT: f64 = 0.05;
/// Largest plant-noise variance and initial covariance.
pub const MAX_VARIANCE: f64 = 1e6;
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

/// A bar of the model with wrong mass or length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct BarError {
    pub bar: String,
    /// The model's mass is the true mass times this factor.
    #[serde(default = "one")]
    pub mass_scale: f64,
    /// The model's length is the true length times this factor.
    #[serde(default = "one")]
    pub length_scale: f64,
}

/// A fault of the real mechanism that starts during the run: unmodelled
/// damping and torque at every DOF from `time` on (to watch adaptation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Onset {
    /// When the fault starts (s).
    pub time: f64,
    /// Extra viscous damping (N m s/rad).
    #[serde(default)]
    pub damping: f64,
    /// Extra constant torque (N m).
    #[serde(default)]
    pub torque: f64,
}

/// How the model differs from the ground truth (paper Section 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ModelErrors {
    /// Model gravity minus true gravity along y (m/s^2): +1 gives the
    /// model -8.81 for a true -9.81.
    pub gravity: f64,
    /// Added to every DOF's initial angle in the model (rad).
    pub initial_angle: f64,
    /// Added to every DOF's initial velocity in the model (rad/s).
    pub initial_velocity: f64,
    /// Bars of the model with wrong mass or length.
    pub bars: Vec<BarError>,
    /// Viscous damping at every DOF of the real mechanism that the model
    /// lacks (N m s/rad).
    pub damping: f64,
    /// Constant torque at every DOF of the real mechanism that the model
    /// lacks (N m).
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

/// Filter parameters (ALGORITHMS.md sections 6-8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct FilterParams {
    /// errorEKF plant-noise variance of each DOF acceleration (rad^2/s^4),
    /// also the adaptive methods' starting value; default: the preset's
    /// hand-tuned value (required for a custom linkage).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plant_noise: Option<f64>,
    /// Initial covariance P0 = p0 I.
    pub initial_covariance: f64,
    /// ML window N (corrections).
    pub ml_window: usize,
    /// Shaping-filter window n (innovations).
    pub sh_window: usize,
    /// Initial psi.
    pub initial_psi: f64,
    /// Shaping threshold in units of the white-noise std 1/sqrt(n).
    pub sh_threshold: f64,
    /// The rule that moves psi: `paper` (Eqs. 21-23 as specified) or
    /// `robust` (src/filter/robust.rs).
    pub shaping_rule: ShapingRule,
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
            shaping_rule: ShapingRule::Paper,
        }
    }
}

/// A three-simulation scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Scenario {
    pub mechanism: Mechanism,
    pub sensors: Sensors,
    pub methods: Vec<Method>,
    pub model_errors: ModelErrors,
    /// Integration step (s); readings come every `sample_every` steps.
    pub dt: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Statistics use t >= warmup (s).
    pub warmup: f64,
    /// Seed of the sensor noise.
    pub seed: u32,
    /// Steps between readings (1: a reading every step, 200 Hz at 5 ms).
    pub sample_every: usize,
    pub filter: FilterParams,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            mechanism: Mechanism::Preset("four-bar".into()),
            sensors: Sensors::Named("encoder".into()),
            methods: Method::ALL.to_vec(),
            model_errors: ModelErrors::default(),
            dt: 0.005,
            duration: 180.0,
            warmup: 20.0,
            seed: 1,
            sample_every: 1,
            filter: FilterParams::default(),
        }
    }
}

fn one() -> f64 {
    1.0
}

impl Scenario {
    /// Parses JSON; type errors name the field path (`filter.mlWindow: ...`).
    /// Text after the scenario and lists where objects belong (serde would
    /// read a struct from the list of its field values in order) are
    /// errors too.
    pub fn from_json(text: &str) -> Result<Self> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scenario = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            if path == "." || path.is_empty() {
                Error::Parse(inner)
            } else {
                Error::Parse(format!("{path}: {inner}"))
            }
        })?;
        de.end()
            .map_err(|e| Error::Parse(format!("after the scenario: {e}")))?;
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| Error::Parse(e.to_string()))?;
        if let Some(path) = list_for_object(&value) {
            return Err(Error::Parse(if path.is_empty() {
                "a scenario must be a JSON object with named fields, not a list".to_string()
            } else {
                format!("{path}: invalid type: a list, expected an object with named fields")
            }));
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

    /// The hand-tuned plant noise in force: the field, or the preset's.
    pub fn plant_noise(&self) -> Option<f64> {
        self.filter.plant_noise.or(match &self.mechanism {
            Mechanism::Preset(name) => presets::tuned_plant_noise(name),
            Mechanism::Custom(_) => None,
        })
    }

    /// The first step whose state counts in the statistics (t >= warmup).
    pub fn warmup_step(&self) -> usize {
        (self.warmup / self.dt - 1e-9).ceil().max(1.0) as usize
    }

    /// Checks the scalar fields (the linkage and sensors are checked when
    /// they are built). All problems at once.
    pub fn check_ranges(&self, p: &mut Problems) {
        use crate::model::linkage::limits::{MAX_BARS, MAX_GRAVITY, MAX_TORQUE, MAX_VELOCITY};
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= MAX_DT) {
            p.push(
                "dt",
                format!("must be in (0, {MAX_DT}] s (got {})", show(self.dt)),
            );
        }
        p.positive("duration", self.duration);
        // The step count is known only for a valid dt and duration.
        let steps = p.is_empty().then(|| self.steps());
        if let Some(steps) = steps {
            if steps > MAX_STEPS {
                p.push("duration", format!("{steps} steps of dt exceed the limit of {MAX_STEPS}: shorten the run or enlarge dt"));
            } else if steps < MIN_STEPS {
                p.push(
                    "duration",
                    format!("must be at least {MIN_STEPS} steps of dt"),
                );
            }
        }
        if !(self.warmup.is_finite() && self.warmup >= 0.0 && self.warmup < self.duration) {
            p.push(
                "warmup",
                format!(
                    "must be >= 0 and < duration ({} s) (got {})",
                    show(self.duration),
                    show(self.warmup)
                ),
            );
        } else if let Some(steps) = steps.filter(|&s| self.warmup_step() > s) {
            p.push(
                "warmup",
                format!(
                    "leaves no step of dt for the statistics: must be at most {} s, the time of the last step (got {})",
                    show(steps as f64 * self.dt),
                    show(self.warmup)
                ),
            );
        }
        if self.sample_every == 0 {
            p.push("sampleEvery", "must be >= 1");
        } else if let Some(steps) = steps.filter(|&s| self.sample_every > s) {
            p.push(
                "sampleEvery",
                format!(
                    "must not exceed the number of steps ({steps}): the run would have no reading"
                ),
            );
        }
        if self.methods.is_empty() {
            p.push(
                "methods",
                format!("choose at least one of {}", method_names()),
            );
        }
        if self.methods.len() > Method::ALL.len() {
            p.push(
                "methods",
                format!(
                    "lists {} methods: each of {} at most once",
                    self.methods.len(),
                    method_names()
                ),
            );
        } else {
            for (i, m) in self.methods.iter().enumerate() {
                if self.methods[..i].contains(m) {
                    p.push(
                        format!("methods[{i}]"),
                        format!("{} is listed twice", m.name()),
                    );
                }
            }
        }
        let f = &self.filter;
        if let Some(q) = f.plant_noise {
            p.positive_at_most("filter.plantNoise", q, MAX_VARIANCE);
        } else if matches!(self.mechanism, Mechanism::Custom(_)) {
            p.push(
                "filter.plantNoise",
                "required for a custom linkage (the errorEKF's hand-tuned value)",
            );
        }
        p.positive_at_most(
            "filter.initialCovariance",
            f.initial_covariance,
            MAX_VARIANCE,
        );
        let readings = match steps {
            Some(s) if self.sample_every > 0 => s / self.sample_every,
            _ => usize::MAX,
        };
        for (name, w) in [
            ("filter.mlWindow", f.ml_window),
            ("filter.shWindow", f.sh_window),
        ] {
            if w < 2 {
                p.push(name, format!("must be >= 2 (got {w})"));
            } else if w > readings {
                p.push(
                    name,
                    format!(
                        "must not exceed the number of readings of the run ({readings}) (got {w})"
                    ),
                );
            }
        }
        p.in_range("filter.initialPsi", f.initial_psi, 0.0, 1.0);
        p.non_negative_at_most("filter.shThreshold", f.sh_threshold, MAX_SH_THRESHOLD);
        let e = &self.model_errors;
        p.magnitude_at_most("modelErrors.gravity", e.gravity, MAX_GRAVITY);
        p.magnitude_at_most("modelErrors.initialAngle", e.initial_angle, MAX_ANGLE_ERROR);
        p.magnitude_at_most(
            "modelErrors.initialVelocity",
            e.initial_velocity,
            MAX_VELOCITY,
        );
        p.magnitude_at_most("modelErrors.torque", e.torque, MAX_TORQUE);
        p.non_negative_at_most(
            "modelErrors.damping",
            e.damping,
            crate::model::linkage::limits::MAX_DAMPING,
        );
        if e.bars.len() > MAX_BARS {
            p.push(
                "modelErrors.bars",
                format!(
                    "at most {MAX_BARS} entries are supported (got {})",
                    e.bars.len()
                ),
            );
        } else {
            for (i, b) in e.bars.iter().enumerate() {
                p.positive_at_most(
                    format!("modelErrors.bars[{i}].massScale"),
                    b.mass_scale,
                    MAX_SCALE,
                );
                p.positive_at_most(
                    format!("modelErrors.bars[{i}].lengthScale"),
                    b.length_scale,
                    MAX_SCALE,
                );
                if e.bars[..i].iter().any(|o| o.bar == b.bar) {
                    p.push(
                        format!("modelErrors.bars[{i}].bar"),
                        format!("bar \"{}\" is listed twice", b.bar),
                    );
                }
            }
        }
        if let Some(o) = &e.onset {
            if !(o.time.is_finite() && o.time >= 0.0 && o.time <= self.duration) {
                p.push(
                    "modelErrors.onset.time",
                    format!(
                        "must be between 0 and duration ({} s) (got {})",
                        show(self.duration),
                        show(o.time)
                    ),
                );
            }
            p.magnitude_at_most("modelErrors.onset.torque", o.torque, MAX_TORQUE);
            p.non_negative_at_most(
                "modelErrors.onset.damping",
                o.damping,
                crate::model::linkage::limits::MAX_DAMPING,
            );
        }
    }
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
        for key in ["points", "bars", "dofs"] {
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

fn method_names() -> String {
    Method::ALL
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The sensor specs of `sel` on linkage `l`.
pub fn sensor_specs(sel: &Sensors, l: &crate::model::linkage::Linkage) -> Result<Vec<SensorSpec>> {
    match sel {
        Sensors::Named(name) => sensors::named_set(name, l),
        Sensors::Custom(list) => Ok(list.clone()),
    }
}

// A string or an object / a list: hand-written so that errors stay precise
// (serde's untagged enums only say "did not match any variant").

impl Serialize for Mechanism {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Mechanism::Preset(name) => s.serialize_str(name),
            Mechanism::Custom(d) => d.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Mechanism {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Mechanism;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "a preset name ({}) or a linkage description object",
                    presets::NAMES.join(", ")
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Mechanism, E> {
                Ok(Mechanism::Preset(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<Mechanism, A::Error> {
                let d =
                    LinkageDescription::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(Mechanism::Custom(Box::new(d)))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for Sensors {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Sensors::Named(name) => s.serialize_str(name),
            Sensors::Custom(list) => list.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Sensors {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Sensors;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "a sensor set name ({}) or a list of sensors",
                    sensors::SET_NAMES.join(", ")
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Sensors, E> {
                Ok(Sensors::Named(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                seq: A,
            ) -> std::result::Result<Sensors, A::Error> {
                let list =
                    Vec::<SensorSpec>::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
                Ok(Sensors::Custom(list))
            }
        }
        d.deserialize_any(V)
    }
}
