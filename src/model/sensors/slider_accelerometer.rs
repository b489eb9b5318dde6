//! An accelerometer on a slider: the specific force (or, without gravity,
//! the acceleration) of the sliding point along its guide (m/s^2). The
//! accelerometer of a bar reads along an axis turning with the bar; a
//! piston is a point on a fixed guide, its axis the guide's.

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::{diff, dot, Site, ACCELEROMETER_STD};
use crate::error::Problems;
use crate::model::linkage::{Guide, MotionState, PointRef};

pub const ROW: KindRow = KindRow {
    kind: SensorKind::SliderAccelerometer,
    name: "sliderAccelerometer",
    label: "Accelerometer on a slider",
    unit: "m/s^2",
    default_std: ACCELEROMETER_STD,
    derivative_order: 2,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField::slider("The slider carrying the accelerometer, its axis along the guide."),
        SensorField {
            options: &[],
            name: "gravity",
            label: "Gravity",
            ty: "boolean",
            unit: "",
            default: None,
            min: None,
            help: "On (default): the specific force, which reads -g along the guide at rest; off: the kinematic acceleration only.",
        },
        SensorField::std(ACCELEROMETER_STD, "m/s^2"),
    ],
};

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SliderAccelerometer {
    point: PointRef,
    guide: Guide,
    gravity: bool,
}

impl SliderAccelerometer {
    pub(super) fn new(slider: &str, gravity: bool, at: &Site, p: &mut Problems) -> Option<Self> {
        let (point, guide) = at.slider(slider, p)?;
        Some(Self {
            point,
            guide,
            gravity,
        })
    }

    /// `(P'' - g) . u`, `u` the guide's unit direction: the guide's own,
    /// or `(to - from) / |to - from|` on a moving guide.
    #[inline]
    pub(super) fn measure(&self, s: &MotionState, gravity: [f64; 2]) -> f64 {
        let a = self.specific_force(s, gravity);
        let u = match self.guide {
            Guide::Fixed { direction, .. } => direction,
            Guide::Moving { from, to } => {
                let d = diff(to, from, &s.q, true);
                let len = dot(d, d).sqrt();
                [d[0] / len, d[1] / len]
            }
        };
        dot(a, u)
    }

    /// The change of the reading along the tangent `ds`.
    #[inline]
    pub(super) fn tangent(&self, s: &MotionState, ds: &MotionState, gravity: [f64; 2]) -> f64 {
        let da = self.point.get(&ds.qdd, false);
        match self.guide {
            Guide::Fixed { direction, .. } => dot(da, direction),
            Guide::Moving { from, to } => {
                let a = self.specific_force(s, gravity);
                let d = diff(to, from, &s.q, true);
                let t = diff(to, from, &ds.q, false);
                let len = dot(d, d).sqrt();
                let u = [d[0] / len, d[1] / len];
                let dlen = dot(u, t);
                let du = [(t[0] - u[0] * dlen) / len, (t[1] - u[1] * dlen) / len];
                dot(da, u) + dot(a, du)
            }
        }
    }

    fn specific_force(&self, s: &MotionState, gravity: [f64; 2]) -> [f64; 2] {
        let a = self.point.get(&s.qdd, false);
        let g = if self.gravity { gravity } else { [0.0; 2] };
        [a[0] - g[0], a[1] - g[1]]
    }
}

pub(super) fn label(slider: &str, gravity: bool) -> String {
    let kinematic = if gravity { "" } else { " no g" };
    format!("accel {slider} along its guide{kinematic}")
}
