//! An accelerometer: the specific force (or, without gravity, the
//! acceleration) along an axis at a point of a bar (m/s^2).

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::{cross, diff, dot, Site, MAX_AXIS_ANGLE, MAX_OFFSET};
use crate::error::Problems;
use crate::model::linkage::{MotionState, PointRef};

/// m/s^2
pub const ACCELEROMETER_STD: f64 = 5.638e-2;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::Accelerometer,
    name: "accelerometer",
    label: "Accelerometer",
    unit: "m/s^2",
    default_std: ACCELEROMETER_STD,
    derivative_order: 2,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField {
            options: &[],
            name: "bar",
            label: "Bar",
            ty: "bar",
            unit: "",
            default: None,
            min: None,
            help: "The bar carrying the accelerometer.",
        },
        SensorField {
            options: &[],
            name: "distance",
            label: "Distance",
            ty: "number",
            unit: "m",
            default: None,
            min: Some(0.0),
            help: "From the bar's `from` point, between 0 and the bar's length.",
        },
        SensorField {
            options: &[],
            name: "offsetAcross",
            label: "Offset across",
            ty: "number",
            unit: "m",
            default: Some(0.0),
            min: None,
            help: "Normal to the bar, +90 degrees from its direction (0: on the bar's line).",
        },
        SensorField {
            options: &[],
            name: "axisAngle",
            label: "Axis angle",
            ty: "number",
            unit: "rad",
            default: Some(0.0),
            min: None,
            help: "The axis from the bar direction: 0 along the bar, pi/2 normal to it.",
        },
        SensorField {
            options: &[],
            name: "gravity",
            label: "Gravity",
            ty: "boolean",
            unit: "",
            default: None,
            min: None,
            help: "On (default): the specific force, which reads -g at rest; off: the kinematic acceleration only.",
        },
        SensorField::std(ACCELEROMETER_STD, "m/s^2"),
    ],
};

/// Where an accelerometer sits and what it reads, as its spec gives it.
pub(super) struct Mount<'a> {
    pub bar: &'a str,
    pub distance: f64,
    pub offset_across: f64,
    pub axis_angle: f64,
    pub gravity: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Accelerometer {
    from: PointRef,
    to: PointRef,
    distance: f64,
    across: f64,
    cos: f64,
    sin: f64,
    gravity: bool,
}

impl Accelerometer {
    pub(super) fn new(m: &Mount, at: &Site, p: &mut Problems) -> Option<Self> {
        p.magnitude_at_most(at.path("axisAngle"), m.axis_angle, MAX_AXIS_ANGLE);
        p.magnitude_at_most(at.path("offsetAcross"), m.offset_across, MAX_OFFSET);
        let (from, to, length) = at.ends(m.bar, p)?;
        at.along(m.distance, length, p);
        Some(Self {
            from,
            to,
            distance: m.distance,
            across: m.offset_across,
            cos: libm::cos(m.axis_angle),
            sin: libm::sin(m.axis_angle),
            gravity: m.gravity,
        })
    }

    /// The reading, `gravity` the model's.
    #[inline]
    pub(super) fn measure(&self, s: &MotionState, gravity: [f64; 2]) -> f64 {
        let Self {
            from,
            to,
            distance,
            across,
            cos,
            sin,
            ..
        } = *self;
        let d = diff(to, from, &s.q, true);
        let (dd, ddd) = (diff(to, from, &s.qd, false), diff(to, from, &s.qdd, false));
        let len2 = dot(d, d);
        let len = len2.sqrt();
        let u = [d[0] / len, d[1] / len];
        let nrm = [-u[1], u[0]];
        let omega = cross(d, dd) / len2;
        let alpha = cross(d, ddd) / len2;
        let a1 = from.get(&s.qdd, false);
        let g = if self.gravity { gravity } else { [0.0; 2] };
        let mut a = [0.0; 2];
        for c in 0..2 {
            let mut v = a1[c] + distance * (alpha * nrm[c] - omega * omega * u[c]);
            // Skipped at 0 so that an accelerometer on the bar's
            // line reads bit for bit what it read before offsets.
            if across != 0.0 {
                v += across * (-alpha * u[c] - omega * omega * nrm[c]);
            }
            a[c] = v - g[c];
        }
        let axis = [cos * u[0] + sin * nrm[0], cos * u[1] + sin * nrm[1]];
        dot(a, axis)
    }

    /// The change of the reading along the tangent `ds`.
    #[inline]
    pub(super) fn tangent(&self, s: &MotionState, ds: &MotionState, gravity: [f64; 2]) -> f64 {
        let Self {
            from,
            to,
            distance,
            across,
            cos,
            sin,
            ..
        } = *self;
        let d = diff(to, from, &s.q, true);
        let (dd, ddd) = (diff(to, from, &s.qd, false), diff(to, from, &s.qdd, false));
        let t = diff(to, from, &ds.q, false);
        let (td, tdd) = (
            diff(to, from, &ds.qd, false),
            diff(to, from, &ds.qdd, false),
        );
        let len2 = dot(d, d);
        let dlen2 = 2.0 * dot(d, t);
        let len = len2.sqrt();
        let dlen = dlen2 / (2.0 * len);
        let u = [d[0] / len, d[1] / len];
        let du = [(t[0] - u[0] * dlen) / len, (t[1] - u[1] * dlen) / len];
        let (nrm, dnrm) = ([-u[1], u[0]], [-du[1], du[0]]);
        let omega = cross(d, dd) / len2;
        let domega = (cross(t, dd) + cross(d, td) - omega * dlen2) / len2;
        let alpha = cross(d, ddd) / len2;
        let dalpha = (cross(t, ddd) + cross(d, tdd) - alpha * dlen2) / len2;
        let a1 = from.get(&s.qdd, false);
        let da1 = from.get(&ds.qdd, false);
        let g = if self.gravity { gravity } else { [0.0; 2] };
        let mut a = [0.0; 2];
        let mut da = [0.0; 2];
        for c in 0..2 {
            let mut v = a1[c] + distance * (alpha * nrm[c] - omega * omega * u[c]);
            da[c] = da1[c]
                + distance
                    * (dalpha * nrm[c] + alpha * dnrm[c]
                        - 2.0 * omega * domega * u[c]
                        - omega * omega * du[c]);
            // As in `measure`: nothing added on the bar's line.
            if across != 0.0 {
                v += across * (-alpha * u[c] - omega * omega * nrm[c]);
                da[c] += across
                    * (-dalpha * u[c]
                        - alpha * du[c]
                        - 2.0 * omega * domega * nrm[c]
                        - omega * omega * dnrm[c]);
            }
            a[c] = v - g[c];
        }
        let axis = [cos * u[0] + sin * nrm[0], cos * u[1] + sin * nrm[1]];
        let daxis = [cos * du[0] + sin * dnrm[0], cos * du[1] + sin * dnrm[1]];
        dot(da, axis) + dot(a, daxis)
    }
}

pub(super) fn label(
    bar: &str,
    distance: f64,
    offset_across: f64,
    axis_angle: f64,
    gravity: bool,
) -> String {
    let across = if offset_across != 0.0 {
        format!(" {offset_across:+} m across")
    } else {
        String::new()
    };
    let kinematic = if gravity { "" } else { " no g" };
    format!(
        "accel {bar} @{distance} m{across} {:.0}°{kinematic}",
        axis_angle.to_degrees()
    )
}
