//! A sensor as a scenario describes it: `SensorSpec`, the serde form of
//! every kind (docs/scenario.schema.json is derived from it), and what a
//! spec gives without its kind's model (its kind, noise, label). The rest
//! of a kind lives in its own file beside this one.

use super::kind::SensorKind;
use super::{
    accelerometer, angular_accelerometer, encoder, gyroscope, inclinometer, linear_encoder, marker,
    marker_velocity, slider_accelerometer, MAX_AXIS_ANGLE, MAX_OFFSET, MAX_STD,
};
use super::{
    ACCELEROMETER_STD, ANGULAR_ACCELEROMETER_STD, ENCODER_STD, GYROSCOPE_STD, INCLINOMETER_STD,
    LINEAR_ENCODER_STD, MARKER_STD, MARKER_VELOCITY_STD,
};
use crate::model::linkage::{DofKind, Linkage};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A coordinate axis of the plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase")]
pub enum Axis {
    X,
    Y,
}

impl Axis {
    pub(super) fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
        }
    }
}

/// One sensor as a user describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(
    tag = "kind",
    rename_all = "camelCase",
    rename_all_fields = "camelCase",
    deny_unknown_fields
)]
pub enum SensorSpec {
    /// The angle of DOF `dof` (0-based), rad; of a slider DOF, its
    /// displacement along the guide, m (a linear encoder).
    Encoder {
        dof: usize,
        /// Noise standard deviation (rad).
        #[serde(default = "encoder_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The angular velocity of a bar, rad/s.
    Gyroscope {
        bar: String,
        /// Noise standard deviation (rad/s).
        #[serde(default = "gyroscope_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The specific force (or, with `gravity: false`, the acceleration)
    /// along an axis at `distance` (m) from the bar's `from` point along
    /// the bar and `offsetAcross` (m) normal to it (+90 degrees from the
    /// bar's direction), the axis at `axisAngle` (rad) from the bar
    /// direction (0: along the bar, pi/2: normal to it), m/s^2.
    Accelerometer {
        bar: String,
        /// At most the bar's length.
        #[schemars(range(min = 0.0))]
        distance: f64,
        /// Normal to the bar, +90 degrees from its direction (m); default 0.
        #[serde(default, skip_serializing_if = "is_zero")]
        #[schemars(range(min = -MAX_OFFSET, max = MAX_OFFSET))]
        offset_across: f64,
        #[schemars(range(min = -MAX_AXIS_ANGLE, max = MAX_AXIS_ANGLE))]
        axis_angle: f64,
        /// true (default): the specific force, which reads `-g` at rest;
        /// false: the kinematic acceleration only.
        #[serde(default = "yes", skip_serializing_if = "is_true")]
        gravity: bool,
        /// Noise standard deviation (m/s^2).
        #[serde(default = "accelerometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The absolute angle of a bar's direction (from `from` to `to`, rad
    /// from +x), on the branch continuous with the motion
    /// (docs/ALGORITHMS.md, "Sensors").
    Inclinometer {
        bar: String,
        /// Noise standard deviation (rad).
        #[serde(default = "inclinometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The `axis` coordinate (m) of a point: a linkage point (`point`) or
    /// a point of a bar (`bar`, `distance` along it from its `from` point,
    /// `offsetAcross` normal to it).
    Marker {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bar: Option<String>,
        /// With `bar`: along it from its `from` point (m), default 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = 0.0))]
        distance: Option<f64>,
        /// With `bar`: normal to it, +90 degrees from its direction (m),
        /// default 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = -MAX_OFFSET, max = MAX_OFFSET))]
        offset_across: Option<f64>,
        axis: Axis,
        /// Noise standard deviation (m).
        #[serde(default = "marker_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The `axis` velocity (m/s) of a point, placed as a marker's.
    MarkerVelocity {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bar: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = 0.0))]
        distance: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = -MAX_OFFSET, max = MAX_OFFSET))]
        offset_across: Option<f64>,
        axis: Axis,
        /// Noise standard deviation (m/s).
        #[serde(default = "marker_velocity_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The angular acceleration of a bar, rad/s^2.
    AngularAccelerometer {
        bar: String,
        /// Noise standard deviation (rad/s^2).
        #[serde(default = "angular_accelerometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The displacement (m) of slider `slider` along its guide: from the
    /// guide's `through` on a fixed guide, from the guide bar's first point
    /// on a moving one.
    LinearEncoder {
        slider: String,
        /// Noise standard deviation (m).
        #[serde(default = "linear_encoder_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The specific force (or, with `gravity: false`, the acceleration) of
    /// slider `slider`'s point along its guide, m/s^2.
    SliderAccelerometer {
        slider: String,
        /// true (default): the specific force, which reads `-g` along the
        /// guide at rest; false: the kinematic acceleration only.
        #[serde(default = "yes", skip_serializing_if = "is_true")]
        gravity: bool,
        /// Noise standard deviation (m/s^2).
        #[serde(default = "accelerometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
fn is_true(v: &bool) -> bool {
    *v
}
fn yes() -> bool {
    true
}
fn encoder_std() -> f64 {
    ENCODER_STD
}
fn gyroscope_std() -> f64 {
    GYROSCOPE_STD
}
fn accelerometer_std() -> f64 {
    ACCELEROMETER_STD
}
fn inclinometer_std() -> f64 {
    INCLINOMETER_STD
}
fn marker_std() -> f64 {
    MARKER_STD
}
fn marker_velocity_std() -> f64 {
    MARKER_VELOCITY_STD
}
fn angular_accelerometer_std() -> f64 {
    ANGULAR_ACCELEROMETER_STD
}
fn linear_encoder_std() -> f64 {
    LINEAR_ENCODER_STD
}

impl SensorSpec {
    pub fn std(&self) -> f64 {
        match self {
            SensorSpec::Encoder { std, .. }
            | SensorSpec::Gyroscope { std, .. }
            | SensorSpec::Accelerometer { std, .. }
            | SensorSpec::Inclinometer { std, .. }
            | SensorSpec::Marker { std, .. }
            | SensorSpec::MarkerVelocity { std, .. }
            | SensorSpec::AngularAccelerometer { std, .. }
            | SensorSpec::LinearEncoder { std, .. }
            | SensorSpec::SliderAccelerometer { std, .. } => *std,
        }
    }

    /// Its kind: its row of the catalogue.
    pub fn sensor_kind(&self) -> SensorKind {
        match self {
            SensorSpec::Encoder { .. } => SensorKind::Encoder,
            SensorSpec::Gyroscope { .. } => SensorKind::Gyroscope,
            SensorSpec::Accelerometer { .. } => SensorKind::Accelerometer,
            SensorSpec::Inclinometer { .. } => SensorKind::Inclinometer,
            SensorSpec::Marker { .. } => SensorKind::Marker,
            SensorSpec::MarkerVelocity { .. } => SensorKind::MarkerVelocity,
            SensorSpec::AngularAccelerometer { .. } => SensorKind::AngularAccelerometer,
            SensorSpec::LinearEncoder { .. } => SensorKind::LinearEncoder,
            SensorSpec::SliderAccelerometer { .. } => SensorKind::SliderAccelerometer,
        }
    }

    /// The unit of the reading.
    pub fn unit(&self) -> &'static str {
        self.sensor_kind().row().unit
    }

    /// The unit of the reading on `l`: the row's, but an encoder on a
    /// slider DOF reads its displacement, in m (docs/ALGORITHMS.md,
    /// "Sliders").
    pub fn unit_on(&self, l: &Linkage) -> &'static str {
        match self {
            SensorSpec::Encoder { dof, .. } => match l.dofs.get(*dof) {
                Some(d) if d.kind == DofKind::Slider => "m",
                _ => self.unit(),
            },
            _ => self.unit(),
        }
    }

    /// The kind (the JSON `kind`, one of [`SENSOR_KINDS`](super::SENSOR_KINDS)).
    pub fn kind(&self) -> &'static str {
        self.sensor_kind().name()
    }

    /// The highest time derivative of the coordinates the reading depends
    /// on: 0 (positions), 1 (velocities), 2 (accelerations).
    pub fn derivative_order(&self) -> usize {
        self.sensor_kind().row().derivative_order
    }

    /// A short label: "encoder 0", "gyro crank", "accel crank @2 m 90°".
    pub fn label(&self) -> String {
        match self {
            SensorSpec::Encoder { dof, .. } => encoder::label(*dof),
            SensorSpec::Gyroscope { bar, .. } => gyroscope::label(bar),
            SensorSpec::Accelerometer {
                bar,
                distance,
                offset_across,
                axis_angle,
                gravity,
                ..
            } => accelerometer::label(bar, *distance, *offset_across, *axis_angle, *gravity),
            SensorSpec::Inclinometer { bar, .. } => inclinometer::label(bar),
            SensorSpec::Marker {
                point,
                bar,
                distance,
                offset_across,
                axis,
                ..
            } => marker::label(&marker::place(point, bar, distance, offset_across), *axis),
            SensorSpec::MarkerVelocity {
                point,
                bar,
                distance,
                offset_across,
                axis,
                ..
            } => {
                let at = marker::place(point, bar, distance, offset_across);
                marker_velocity::label(&at, *axis)
            }
            SensorSpec::AngularAccelerometer { bar, .. } => angular_accelerometer::label(bar),
            SensorSpec::LinearEncoder { slider, .. } => linear_encoder::label(slider),
            SensorSpec::SliderAccelerometer {
                slider, gravity, ..
            } => slider_accelerometer::label(slider, *gravity),
        }
    }
}

/// A short label of a sensor ([`SensorSpec::label`]).
pub fn sensor_label(s: &SensorSpec) -> String {
    s.label()
}

#[cfg(test)]
mod kinds {
    use super::*;
    use crate::model::sensors::SENSOR_KINDS;

    /// [`SENSOR_KINDS`] are the variants' tags, as serde writes them.
    #[test]
    fn sensor_kinds_are_the_variants_tags() {
        let one_of_each = [
            SensorSpec::Encoder { dof: 0, std: 1.0 },
            SensorSpec::Gyroscope {
                bar: "b".into(),
                std: 1.0,
            },
            SensorSpec::Accelerometer {
                bar: "b".into(),
                distance: 0.0,
                offset_across: 0.0,
                axis_angle: 0.0,
                gravity: true,
                std: 1.0,
            },
            SensorSpec::Inclinometer {
                bar: "b".into(),
                std: 1.0,
            },
            SensorSpec::Marker {
                point: Some("p".into()),
                bar: None,
                distance: None,
                offset_across: None,
                axis: Axis::X,
                std: 1.0,
            },
            SensorSpec::MarkerVelocity {
                point: Some("p".into()),
                bar: None,
                distance: None,
                offset_across: None,
                axis: Axis::Y,
                std: 1.0,
            },
            SensorSpec::AngularAccelerometer {
                bar: "b".into(),
                std: 1.0,
            },
            SensorSpec::LinearEncoder {
                slider: "s".into(),
                std: 1.0,
            },
            SensorSpec::SliderAccelerometer {
                slider: "s".into(),
                gravity: true,
                std: 1.0,
            },
        ];
        let tags: Vec<String> = one_of_each
            .iter()
            .map(|s| {
                serde_json::to_value(s).unwrap()["kind"]
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect();
        assert_eq!(tags, SENSOR_KINDS);
        let kinds: Vec<&str> = one_of_each.iter().map(SensorSpec::kind).collect();
        assert_eq!(kinds, SENSOR_KINDS);
    }
}
