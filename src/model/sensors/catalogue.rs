//! The sensor catalogue: one row per kind, read by every front end (the
//! scenario parser's kinds, CEKF's reading times, `presets().sensorKinds`,
//! the labels). Each row is its kind's file's `ROW`.

use super::{
    accelerometer, angular_accelerometer, encoder, gyroscope, inclinometer, marker, marker_velocity,
};
use serde::Serialize;

/// The literature's reading intensity `Rc = Rv` (Cuadrado et al. 2009), as
/// a time: 1 s (docs/ALGORITHMS.md, "CEKF and CEKF_TR").
pub const LITERATURE_READING_TIME: f64 = 1.0;

/// A sensor kind, in the catalogue's order (the order of the `SensorSpec`
/// variants).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SensorKind {
    Encoder,
    Gyroscope,
    Accelerometer,
    Inclinometer,
    Marker,
    MarkerVelocity,
    AngularAccelerometer,
}

/// Every row of the catalogue, in the order of [`SensorKind`].
pub const CATALOGUE: [KindRow; SensorKind::COUNT] = [
    encoder::ROW,
    gyroscope::ROW,
    accelerometer::ROW,
    inclinometer::ROW,
    marker::ROW,
    marker_velocity::ROW,
    angular_accelerometer::ROW,
];

/// The `kind` of each `SensorSpec` variant, in their order (the scenario
/// parser checks it as it reads it: `SensorEntry` in
/// `experiment/scenario/forms.rs`).
pub const SENSOR_KINDS: [&str; SensorKind::COUNT] = kind_names();

const fn kind_names() -> [&'static str; SensorKind::COUNT] {
    let mut out = [""; SensorKind::COUNT];
    let mut i = 0;
    while i < SensorKind::COUNT {
        out[i] = CATALOGUE[i].name;
        i += 1;
    }
    out
}

/// What every front end knows of a kind.
#[derive(Debug, Clone, Copy)]
pub struct KindRow {
    pub kind: SensorKind,
    /// The JSON `kind`.
    pub name: &'static str,
    /// For a list (the page's sensor editor).
    pub label: &'static str,
    /// The unit of the reading.
    pub unit: &'static str,
    /// The noise standard deviation a spec without `std` has.
    pub default_std: f64,
    /// The highest time derivative of the coordinates the reading depends
    /// on: 0 (positions), 1 (velocities), 2 (accelerations).
    pub derivative_order: usize,
    /// CEKF's and CEKF_TR's reading time `tau` (s) where neither
    /// `filter.readingTime` nor a tuned row gives one.
    pub reading_time: f64,
    /// The spec's fields as the page's editor shows them
    /// (`presets().sensorKinds[i].fields`).
    pub fields: &'static [SensorField],
}

/// One field of a sensor's spec, for a form.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SensorField {
    pub name: &'static str,
    pub label: &'static str,
    /// "integer" (a DOF index), "number", "bar" (a bar name), "point" (a
    /// point name), "choice" (one of `options`) or "boolean".
    #[serde(rename = "type")]
    pub ty: &'static str,
    /// The values of a "choice".
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    pub options: &'static [&'static str],
    pub unit: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub default: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    pub help: &'static str,
}

impl SensorField {
    /// The noise standard deviation of a kind of default `default` (`unit`).
    pub const fn std(default: f64, unit: &'static str) -> Self {
        Self {
            options: &[],
            name: "std",
            label: "Noise std",
            ty: "number",
            unit,
            default: Some(default),
            min: Some(0.0),
            help: "Standard deviation of the reading noise (> 0); default: docs/ALGORITHMS.md, Sensors.",
        }
    }

    /// The bar carrying the sensor, with the kind's `help`.
    pub const fn bar(help: &'static str) -> Self {
        Self {
            options: &[],
            name: "bar",
            label: "Bar",
            ty: "bar",
            unit: "",
            default: None,
            min: None,
            help,
        }
    }
}

impl SensorKind {
    pub const COUNT: usize = 7;

    /// Every kind, in the catalogue's order.
    pub fn all() -> impl Iterator<Item = SensorKind> {
        CATALOGUE.iter().map(|r| r.kind)
    }

    /// Its row of the catalogue.
    pub fn row(self) -> &'static KindRow {
        &CATALOGUE[self.index()]
    }

    /// Its place in the catalogue.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The JSON `kind`.
    pub fn name(self) -> &'static str {
        self.row().name
    }

    /// The kind of JSON `kind` `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        CATALOGUE.iter().find(|r| r.name == name).map(|r| r.kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row `i` is the kind of index `i`: `SensorKind::row` reads the right
    /// one.
    #[test]
    fn the_rows_are_in_the_kinds_order() {
        for (i, r) in CATALOGUE.iter().enumerate() {
            assert_eq!(r.kind.index(), i, "{}", r.name);
            assert_eq!(SensorKind::from_name(r.name), Some(r.kind));
        }
        assert_eq!(SensorKind::from_name("sonar"), None);
    }
}
