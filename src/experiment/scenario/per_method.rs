//! A filter value given for every method or per method:
//! `filter.plantNoise` and `filter.readingTime` are a number (every
//! method) or an object keyed by method name (docs/ALGORITHMS.md,
//! "Values per method"). A method resolves its value as its own key, else the
//! scenario's number, else its tuned default (`observers/tuned.rs`).
//!
//! The keys are read by the methods' name visitor (`filter/names.rs`), so
//! an unknown name is placed at `filter.plantNoise.<name>`; the checks
//! that need the rest of the scenario (a key for a method the scenario does
//! not run, a reading time for a method that takes none, each value's
//! range) are [`Scenario::check_per_method`].

use super::{Mechanism, Scenario, MAX_READING_TIME, MAX_VARIANCE};
use crate::error::Problems;
use crate::observers::{tuned, Method, OptionsKind, PlantNoiseMeaning};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

/// One value for every method, or one per named method.
#[derive(Debug, Clone, PartialEq)]
pub enum PerMethod {
    /// A number: every method's value.
    All(f64),
    /// An object: the methods named, in the order written; the others
    /// take their default.
    Each(Vec<(Method, f64)>),
}

impl From<f64> for PerMethod {
    fn from(v: f64) -> Self {
        PerMethod::All(v)
    }
}

impl PerMethod {
    /// The value `method` takes from this field, if any: its own key, or
    /// the number.
    pub fn of(&self, method: Method) -> Option<f64> {
        match self {
            PerMethod::All(v) => Some(*v),
            PerMethod::Each(list) => list.iter().find(|(m, _)| *m == method).map(|e| e.1),
        }
    }

    /// The number, when the field is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            PerMethod::All(v) => Some(*v),
            PerMethod::Each(_) => None,
        }
    }

    /// `method`'s value set to `v`: a number stays for the other methods
    /// (the field becomes an object with their keys only when it was one).
    pub fn set(&mut self, method: Method, v: f64) {
        let PerMethod::Each(list) = self else {
            *self = PerMethod::Each(vec![(method, v)]);
            return;
        };
        match list.iter_mut().find(|(m, _)| *m == method) {
            Some(entry) => entry.1 = v,
            None => list.push((method, v)),
        }
    }
}

impl Serialize for PerMethod {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PerMethod::All(v) => s.serialize_f64(*v),
            PerMethod::Each(list) => {
                let mut map = s.serialize_map(Some(list.len()))?;
                for (m, v) in list {
                    map.serialize_entry(m.name(), v)?;
                }
                map.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for PerMethod {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PerMethod;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an object of numbers keyed by method name")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<PerMethod, E> {
                Ok(PerMethod::All(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<PerMethod, E> {
                Ok(PerMethod::All(v as f64))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<PerMethod, E> {
                Ok(PerMethod::All(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PerMethod, A::Error> {
                let mut list: Vec<(Method, f64)> = Vec::new();
                while let Some(m) = map.next_key::<Method>()? {
                    if list.iter().any(|(k, _)| *k == m) {
                        return Err(de::Error::custom(format!("{} is given twice", m.name())));
                    }
                    list.push((m, map.next_value()?));
                }
                Ok(PerMethod::Each(list))
            }
        }
        d.deserialize_any(V)
    }
}

/// The schema of a per-method field: a number in `(0, max]` or an object
/// of such numbers whose keys are method names (`names`: the ones allowed).
pub(super) fn schema(names: Vec<&'static str>, max: f64, what: &str) -> schemars::Schema {
    let number = serde_json::json!({"type": "number", "exclusiveMinimum": 0.0, "maximum": max});
    schemars::json_schema!({
        "description": format!("{what}: a number for every method, or an object keyed by method name (the others take their default)."),
        "oneOf": [
            number,
            {
                "type": "object",
                "propertyNames": {"enum": names},
                "additionalProperties": number,
            },
        ]
    })
}

pub(super) fn plant_noise_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let names = Method::all().map(Method::name).collect();
    schema(names, MAX_VARIANCE, "The plant noise")
}

pub(super) fn reading_time_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let names = Method::all()
        .filter(|m| takes_reading_time(*m))
        .map(Method::name)
        .collect();
    schema(names, MAX_READING_TIME, "CEKF's reading time (s)")
}

/// Whether `method` reads `filter.readingTime` (CEKF, CEKF_TR).
pub fn takes_reading_time(method: Method) -> bool {
    method.options() == OptionsKind::ReadingTimes
}

impl Scenario {
    /// The plant noise `method` runs with from the scenario and its preset:
    /// its own key, else the number, else the preset's value for the
    /// method's family (`observers/tuned.rs`; a force-free method without
    /// a tuned intensity takes the errorEKF family's). `None`: a custom
    /// linkage that gives `method` no value.
    pub fn plant_noise_for(&self, method: Method) -> Option<f64> {
        if let Some(v) = self.filter.plant_noise.as_ref().and_then(|f| f.of(method)) {
            return Some(v);
        }
        let Mechanism::Preset(name) = &self.mechanism else {
            return None;
        };
        let random_walk = tuned::random_walk(name);
        match method.spec().plant_noise {
            PlantNoiseMeaning::RandomWalk => random_walk,
            PlantNoiseMeaning::Intensity => tuned::intensity(name, method).or(random_walk),
        }
    }

    /// The reading time `method` takes for every sensor from the field (its
    /// own key, or the number); `None`: the tuned one per sensor kind.
    pub fn reading_time_for(&self, method: Method) -> Option<f64> {
        self.filter.reading_time.as_ref().and_then(|f| f.of(method))
    }

    /// The per-method checks of `filter.plantNoise` and
    /// `filter.readingTime` (their numbers are the parameter table's): each
    /// key names a method of `methods` (and, for a reading time, one that
    /// takes it), each value is in range, and on a custom linkage every
    /// method has a plant noise.
    pub fn check_per_method(&self, p: &mut Problems) {
        let f = &self.filter;
        let fields = [
            ("filter.plantNoise", &f.plant_noise, MAX_VARIANCE),
            ("filter.readingTime", &f.reading_time, MAX_READING_TIME),
        ];
        for (path, field, max) in fields {
            let Some(PerMethod::Each(list)) = field else {
                continue;
            };
            for &(m, v) in list {
                let at = format!("{path}.{}", m.name());
                if !self.methods.contains(&m) {
                    p.push(
                        &at,
                        format!(
                            "{} is not a method of the scenario ({}): add it to methods or remove its value",
                            m.name(),
                            self.methods.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ")
                        ),
                    );
                } else if path == "filter.readingTime" && !takes_reading_time(m) {
                    let takers: Vec<&str> = Method::all()
                        .filter(|m| takes_reading_time(*m))
                        .map(Method::name)
                        .collect();
                    p.push(
                        &at,
                        format!(
                            "{} takes no reading time (only {} do)",
                            m.name(),
                            takers.join(", ")
                        ),
                    );
                }
                p.positive_at_most(at, v, max);
            }
        }
        if !matches!(self.mechanism, Mechanism::Custom(_)) {
            return;
        }
        match &f.plant_noise {
            None => p.push(
                "filter.plantNoise",
                "required for a custom linkage (the errorEKF's hand-tuned value)",
            ),
            Some(PerMethod::All(_)) => {}
            Some(PerMethod::Each(_)) => {
                let missing: Vec<&str> = self
                    .methods
                    .iter()
                    .filter(|m| self.plant_noise_for(**m).is_none())
                    .map(|m| m.name())
                    .collect();
                if !missing.is_empty() {
                    p.push(
                        "filter.plantNoise",
                        format!(
                            "gives no value for {}: a custom linkage needs one for each method (or one number for all)",
                            missing.join(", ")
                        ),
                    );
                }
            }
        }
    }
}
