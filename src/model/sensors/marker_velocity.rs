//! A marker's velocity: the `axis` velocity (m/s) of a point, placed as a
//! marker's (`marker.rs` holds the place and the model).

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::marker::{self, Marker, Place};
use super::{Axis, Site};
use crate::error::Problems;

/// m/s: a linear encoder's velocity output, or a camera's marker tracked
/// over its frames, to a centimetre per second.
pub const MARKER_VELOCITY_STD: f64 = 1e-2;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::MarkerVelocity,
    name: "markerVelocity",
    label: "Marker velocity",
    unit: "m/s",
    default_std: MARKER_VELOCITY_STD,
    derivative_order: 1,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField {
            options: &[],
            name: "point",
            label: "Point",
            ty: "point",
            unit: "",
            default: None,
            min: None,
            help: "The point whose velocity is read.",
        },
        SensorField {
            options: &["x", "y"],
            name: "axis",
            label: "Axis",
            ty: "choice",
            unit: "",
            default: None,
            min: None,
            help: "The velocity component read: x or y.",
        },
        SensorField::std(MARKER_VELOCITY_STD, "m/s"),
    ],
};

/// The marker model reading velocities.
pub(super) fn new(place: &Place, axis: Axis, at: &Site, p: &mut Problems) -> Option<Marker> {
    Marker::new(place, axis, true, at, p)
}

pub(super) fn label(at: &Place, axis: Axis) -> String {
    marker::label_as("marker vel", at, axis)
}
