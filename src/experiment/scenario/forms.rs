//! The scenario's two fields that take a name or a description:
//! `mechanism` (a preset's name or a linkage description) and `sensors` (a
//! named set or a list). Their serde and JSON Schema forms are written by
//! hand so that errors stay precise (serde's untagged enums only say "did
//! not match any variant") and are placed at the sensor they concern
//! (`json_path.rs`).

use super::{Mechanism, Sensors};
use crate::filter::names::OneOf;
use crate::model::linkage::{presets, LinkageDescription};
use crate::model::sensors::{self, SensorSpec};
use schemars::JsonSchema;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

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
                    Vec::<SensorEntry>::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
                Ok(Sensors::Custom(list.into_iter().map(|e| e.0).collect()))
            }
        }
        d.deserialize_any(V)
    }
}

/// A sensor of a list, checked while its object is read: the sensor is an
/// internally tagged enum, which serde reads whole before checking it, and
/// serde_json then reports a problem after the list's next comma, where
/// its path could not be told from the next sensor's (`json_path.rs`).
/// Read as a map, the check fails before the object's end is passed, and
/// an unknown kind right after the kind.
struct SensorEntry(SensorSpec);

impl SensorEntry {
    /// The sensor the derived `SensorSpec` reads from `v` (its problem as
    /// the reader's error, placed where the reader is).
    fn from_value<E: de::Error>(v: serde_json::Value) -> std::result::Result<Self, E> {
        SensorSpec::deserialize(v)
            .map(SensorEntry)
            .map_err(E::custom)
    }
}

impl<'de> Deserialize<'de> for SensorEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SensorEntry;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("internally tagged enum SensorSpec")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<SensorEntry, A::Error> {
                let mut fields = serde_json::Map::new();
                while let Some(k) = map.next_key::<String>()? {
                    if fields.contains_key(&k) {
                        return Err(de::Error::custom(format!("duplicate field `{k}`")));
                    }
                    let v = if k == "kind" {
                        let kinds = sensors::SENSOR_KINDS.to_vec();
                        serde_json::Value::from(map.next_value_seed(OneOf(kinds))?)
                    } else {
                        map.next_value()?
                    };
                    fields.insert(k, v);
                }
                SensorEntry::from_value(serde_json::Value::Object(fields))
            }
            // serde also reads a tagged enum from a list (the tag first).
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<SensorEntry, A::Error> {
                let mut items = Vec::new();
                while let Some(v) = seq.next_element::<serde_json::Value>()? {
                    items.push(v);
                }
                SensorEntry::from_value(serde_json::Value::Array(items))
            }
        }
        d.deserialize_any(V)
    }
}

// The schema of the two hand-written forms: what their visitors accept.

impl JsonSchema for Mechanism {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Mechanism".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let custom = generator.subschema_for::<LinkageDescription>();
        schemars::json_schema!({
            "description": "A preset name or a linkage description.",
            "oneOf": [
                { "type": "string", "enum": presets::NAMES, "description": "A preset mechanism: the paper's four-bar and five-bar, or one of mbkf's own (docs/ALGORITHMS.md, Mechanisms)." },
                custom,
            ]
        })
    }
}

impl JsonSchema for Sensors {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Sensors".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let spec = generator.subschema_for::<SensorSpec>();
        schemars::json_schema!({
            "description": "A named sensor set of the paper (defined on any linkage from its DOF bars) or a list of sensors.",
            "oneOf": [
                { "type": "string", "enum": sensors::all_set_names().collect::<Vec<_>>(), "description": "A named sensor set: Figure 2 of the paper's four, and piston on a linkage with sliders." },
                { "type": "array", "items": spec, "minItems": 1, "maxItems": sensors::MAX_SENSORS },
            ]
        })
    }
}
