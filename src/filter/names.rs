//! A table's name (a method, a shaping rule, a sensor's kind) read from a
//! JSON string: the one `Deserialize` of the handles that name a row of
//! their table (`methods.rs`, `shaping/mod.rs`) and the check of a
//! sensor's `kind` (`experiment/scenario/forms.rs`).
//!
//! The name is looked up while the string is read (a visitor, not a
//! `String` first): serde_json then places an unknown name's error right
//! after that string, where `experiment/json_path.rs` finds its path.

use serde::de::{self, DeserializeSeed, Deserializer, Visitor};
use std::fmt;

/// The name in `names` that the string equals; otherwise the error
/// "unknown variant `x`, expected one of `a`, `b`".
pub(crate) fn deserialize_name<'de, D: Deserializer<'de>>(
    d: D,
    names: Vec<&'static str>,
) -> Result<&'static str, D::Error> {
    d.deserialize_str(OneOf(names))
}

/// One of the names, as a seed (for a value read from a map).
pub(crate) struct OneOf(pub(crate) Vec<&'static str>);

impl<'de> DeserializeSeed<'de> for OneOf {
    type Value = &'static str;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        d.deserialize_str(self)
    }
}

impl Visitor<'_> for OneOf {
    type Value = &'static str;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a string")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<&'static str, E> {
        self.0.iter().find(|n| **n == v).copied().ok_or_else(|| {
            let names: Vec<String> = self.0.iter().map(|n| format!("`{n}`")).collect();
            E::custom(format!(
                "unknown variant `{v}`, expected one of {}",
                names.join(", ")
            ))
        })
    }
}
