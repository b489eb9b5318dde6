//! The sensor catalogue: one row per kind, read by every front end (the
//! scenario parser's kinds, CEKF's reading times, `presets().sensorKinds`,
//! the labels). Each row is its kind's file's `ROW`.

use super::kind::{KindRow, SensorKind};
use super::{
    accelerometer, angular_accelerometer, encoder, gyroscope, inclinometer, linear_encoder, marker,
    marker_velocity, slider_accelerometer,
};

/// Every row of the catalogue, in the order of [`SensorKind`].
pub const CATALOGUE: [KindRow; SensorKind::COUNT] = [
    encoder::ROW,
    gyroscope::ROW,
    accelerometer::ROW,
    inclinometer::ROW,
    marker::ROW,
    marker_velocity::ROW,
    angular_accelerometer::ROW,
    linear_encoder::ROW,
    slider_accelerometer::ROW,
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

impl SensorKind {
    pub const COUNT: usize = 9;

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
