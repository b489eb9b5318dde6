//! What a sensor kind is: its name in the catalogue ([`SensorKind`]) and
//! the row every front end reads of it ([`KindRow`], [`SensorField`]).
//! Each kind's file fills one row; `catalogue.rs` lists them.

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
    LinearEncoder,
    SliderAccelerometer,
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
    /// point name), "slider" (a slider name), "choice" (one of `options`)
    /// or "boolean".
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

    /// The slider carrying the sensor (field `slider`), with the kind's
    /// `help`.
    pub const fn slider(help: &'static str) -> Self {
        Self {
            options: &[],
            name: "slider",
            label: "Slider",
            ty: "slider",
            unit: "",
            default: None,
            min: None,
            help,
        }
    }
}
