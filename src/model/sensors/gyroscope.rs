//! A gyroscope: the angular velocity of a bar (rad/s).

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::{cross, diff, dot, Site};
use crate::error::Problems;
use crate::model::linkage::{MotionState, PointRef};

/// rad/s
pub const GYROSCOPE_STD: f64 = 9.839e-4;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::Gyroscope,
    name: "gyroscope",
    label: "Gyroscope",
    unit: "rad/s",
    default_std: GYROSCOPE_STD,
    derivative_order: 1,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField::bar("The bar whose angular velocity is read."),
        SensorField::std(GYROSCOPE_STD, "rad/s"),
    ],
};

/// `cross(d, dd) / |d|^2`, `d` the bar from its `from` to its `to` point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Gyroscope {
    from: PointRef,
    to: PointRef,
}

impl Gyroscope {
    pub(super) fn new(bar: &str, at: &Site, p: &mut Problems) -> Option<Self> {
        let (from, to, _) = at.ends(bar, p)?;
        Some(Self { from, to })
    }

    #[inline]
    pub(super) fn measure(&self, s: &MotionState) -> f64 {
        let (from, to) = (self.from, self.to);
        let (d, dd) = (diff(to, from, &s.q, true), diff(to, from, &s.qd, false));
        cross(d, dd) / dot(d, d)
    }

    #[inline]
    pub(super) fn tangent(&self, s: &MotionState, ds: &MotionState) -> f64 {
        let (from, to) = (self.from, self.to);
        let (d, dd) = (diff(to, from, &s.q, true), diff(to, from, &s.qd, false));
        let (t, td) = (diff(to, from, &ds.q, false), diff(to, from, &ds.qd, false));
        let len2 = dot(d, d);
        let omega = cross(d, dd) / len2;
        (cross(t, dd) + cross(d, td) - omega * 2.0 * dot(d, t)) / len2
    }
}

pub(super) fn label(bar: &str) -> String {
    format!("gyro {bar}")
}
