//! An angular accelerometer: the angular acceleration of a bar (rad/s^2).

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::{cross, diff, dot, Site};
use crate::error::Problems;
use crate::model::linkage::{MotionState, PointRef};

/// rad/s^2: two of the paper's accelerometers 1 m apart, normal to the
/// bar, their difference over the baseline: `sqrt(2) ACCELEROMETER_STD`.
pub const ANGULAR_ACCELEROMETER_STD: f64 = 7.973e-2;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::AngularAccelerometer,
    name: "angularAccelerometer",
    label: "Angular accelerometer",
    unit: "rad/s^2",
    default_std: ANGULAR_ACCELEROMETER_STD,
    derivative_order: 2,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField::bar("The bar whose angular acceleration is read."),
        SensorField::std(ANGULAR_ACCELEROMETER_STD, "rad/s^2"),
    ],
};

/// `cross(d, ddd) / |d|^2`, `d` the bar from its `from` to its `to` point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct AngularAccelerometer {
    from: PointRef,
    to: PointRef,
}

impl AngularAccelerometer {
    pub(super) fn new(bar: &str, at: &Site, p: &mut Problems) -> Option<Self> {
        let (from, to, _) = at.ends(bar, p)?;
        Some(Self { from, to })
    }

    #[inline]
    pub(super) fn measure(&self, s: &MotionState) -> f64 {
        let (from, to) = (self.from, self.to);
        let (d, ddd) = (diff(to, from, &s.q, true), diff(to, from, &s.qdd, false));
        cross(d, ddd) / dot(d, d)
    }

    #[inline]
    pub(super) fn tangent(&self, s: &MotionState, ds: &MotionState) -> f64 {
        let (from, to) = (self.from, self.to);
        let (d, ddd) = (diff(to, from, &s.q, true), diff(to, from, &s.qdd, false));
        let (t, tdd) = (diff(to, from, &ds.q, false), diff(to, from, &ds.qdd, false));
        let len2 = dot(d, d);
        let alpha = cross(d, ddd) / len2;
        (cross(t, ddd) + cross(d, tdd) - alpha * 2.0 * dot(d, t)) / len2
    }
}

pub(super) fn label(bar: &str) -> String {
    format!("ang accel {bar}")
}
