//! A marker: the `axis` coordinate (m) of a point, a linkage point or a
//! point of a bar (`distance` along it, `offsetAcross` normal to it). Its
//! velocity is `marker_velocity.rs`, on the same model.

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::{diff, Axis, Site, MAX_OFFSET};
use crate::error::Problems;
use crate::model::linkage::{MotionState, PointRef};

/// m: a camera that resolves a thousandth of its field, the four-bar's
/// 10 m (about the paper's encoder at the crank's 2 m tip, 3.5 cm).
pub const MARKER_STD: f64 = 1e-2;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::Marker,
    name: "marker",
    label: "Marker (position)",
    unit: "m",
    default_std: MARKER_STD,
    derivative_order: 0,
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
            help: "The point whose coordinate is read (a camera marker, a linear encoder).",
        },
        SensorField {
            options: &["x", "y"],
            name: "axis",
            label: "Axis",
            ty: "choice",
            unit: "",
            default: None,
            min: None,
            help: "The coordinate read: x or y.",
        },
        SensorField::std(MARKER_STD, "m"),
    ],
};

/// Where a marker is, as its spec gives it.
pub(super) struct Place<'a> {
    point: &'a Option<String>,
    bar: &'a Option<String>,
    distance: &'a Option<f64>,
    across: &'a Option<f64>,
}

/// The place of a marker's (or a marker velocity's) spec.
pub(super) fn place<'a>(
    point: &'a Option<String>,
    bar: &'a Option<String>,
    distance: &'a Option<f64>,
    offset_across: &'a Option<f64>,
) -> Place<'a> {
    Place {
        point,
        bar,
        distance,
        across: offset_across,
    }
}

/// The point `from + along d + across perp(d)`, `d = to - from`, `perp`
/// the +90 degree rotation: a constant combination of two points, as
/// natural coordinates place any point of a rigid body (`from == to`,
/// `along = across = 0` for a linkage point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Marker {
    from: PointRef,
    to: PointRef,
    along: f64,
    across: f64,
    axis: usize,
    velocity: bool,
}

impl Marker {
    /// The marker at `place` (its velocity with `velocity`).
    pub(super) fn new(
        place: &Place,
        axis: Axis,
        velocity: bool,
        at: &Site,
        p: &mut Problems,
    ) -> Option<Self> {
        let (from, to, along, across) = locate(place, at, p)?;
        Some(Self {
            from,
            to,
            along,
            across,
            axis: axis.index(),
            velocity,
        })
    }

    #[inline]
    pub(super) fn measure(&self, s: &MotionState) -> f64 {
        let (v, position) = if self.velocity {
            (&s.qd, false)
        } else {
            (&s.q, true)
        };
        self.at(v, position)
    }

    /// Linear in the coordinates: the same combination of the tangent's
    /// (fixed points do not move).
    #[inline]
    pub(super) fn tangent(&self, ds: &MotionState) -> f64 {
        let v = if self.velocity { &ds.qd } else { &ds.q };
        self.at(v, false)
    }

    /// The `axis` coordinate of the point in `v` (positions with
    /// `position`, else velocities, accelerations or a tangent: fixed
    /// points contribute nothing).
    #[inline]
    fn at(&self, v: &[f64], position: bool) -> f64 {
        let (from, to, axis) = (self.from, self.to, self.axis);
        let (p, d) = (from.get(v, position), diff(to, from, v, position));
        let perp = [-d[1], d[0]];
        p[axis] + self.along * d[axis] + self.across * perp[axis]
    }
}

/// The two points of `place` and the point's coordinates on them.
fn locate(place: &Place, at: &Site, p: &mut Problems) -> Option<(PointRef, PointRef, f64, f64)> {
    let l = at.l;
    match (place.point, place.bar) {
        (Some(_), Some(_)) => {
            p.push(
                at.path("point"),
                "give either a point or a bar (a point of a bar), not both",
            );
            None
        }
        (None, None) => {
            p.push(
                at.path("point"),
                "missing: the name of a point, or a bar (with distance and offsetAcross)",
            );
            None
        }
        (Some(name), None) => {
            for (field, given) in [("distance", place.distance), ("offsetAcross", place.across)] {
                if given.is_some() {
                    p.push(
                        at.path(field),
                        "only with a bar: a linkage point has no offset",
                    );
                }
            }
            let found = l.description.points.iter().position(|q| &q.name == name);
            match found {
                Some(k) => Some((l.points[k], l.points[k], 0.0, 0.0)),
                None => {
                    let names: Vec<&str> = l
                        .description
                        .points
                        .iter()
                        .map(|q| q.name.as_str())
                        .collect();
                    p.push(
                        at.path("point"),
                        format!("no point named \"{name}\"; points are {}", names.join(", ")),
                    );
                    None
                }
            }
        }
        (None, Some(bar)) => {
            let (distance, across) = (place.distance.unwrap_or(0.0), place.across.unwrap_or(0.0));
            p.magnitude_at_most(at.path("offsetAcross"), across, MAX_OFFSET);
            let (from, to, length) = at.ends(bar, p)?;
            at.along(distance, length, p);
            // The bar's own length: |d| = length on the constraints.
            Some((from, to, distance / length, across / length))
        }
    }
}

pub(super) fn label(at: &Place, axis: Axis) -> String {
    label_as("marker", at, axis)
}

/// The label of a marker-like sensor named `what` at `at`.
pub(super) fn label_as(what: &str, at: &Place, axis: Axis) -> String {
    let axis = match axis {
        Axis::X => "x",
        Axis::Y => "y",
    };
    let at = match (at.point, at.bar) {
        (Some(p), _) => p.clone(),
        (None, Some(b)) => format!(
            "{b} @{} m {:+} m across",
            at.distance.unwrap_or(0.0),
            at.across.unwrap_or(0.0)
        ),
        (None, None) => "?".into(),
    };
    format!("{what} {at} {axis}")
}
