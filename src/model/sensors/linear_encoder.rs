//! A linear encoder: a slider's displacement along its guide (m), from the
//! guide's `through` on a fixed guide, from the guide bar's first point on
//! a moving one (docs/ALGORITHMS.md, "Sliders").

use super::kind::{KindRow, SensorField, SensorKind};
use super::{diff, dot, Site};
use crate::error::Problems;
use crate::model::linkage::{Guide, MotionState, PointRef};

/// m: one count of a magnetic linear scale of 10 µm resolution, the
/// common grade of an industrial one (optical scales reach 1 µm). One
/// count rather than its quantization alone (`10 µm / sqrt(12)`) leaves
/// room for the scale's mounting (docs/ALGORITHMS.md, "Sensors").
pub const LINEAR_ENCODER_STD: f64 = 1e-5;

/// CEKF's and CEKF_TR's reading time (s). Euler's first step from `P0 =
/// 7.6e-3` keeps `P` positive only for `tau > dt p0 / std^2` = 3.8e5 s
/// (docs/ALGORITHMS.md, "CEKF and CEKF_TR": why precise sensors need a
/// longer time); at 3e5 s CEKF loses `P` on the offset slider-crank, at
/// 1e6 s both run on the three slider presets (the piston set) with a
/// factor 2.6 of `p0` in hand.
pub const LINEAR_ENCODER_READING_TIME: f64 = 1e6;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::LinearEncoder,
    name: "linearEncoder",
    label: "Linear encoder",
    unit: "m",
    default_std: LINEAR_ENCODER_STD,
    derivative_order: 0,
    reading_time: LINEAR_ENCODER_READING_TIME,
    fields: &[
        SensorField::slider("The slider whose displacement along its guide is read."),
        SensorField::std(LINEAR_ENCODER_STD, "m"),
    ],
};

/// The sliding point and its guide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LinearEncoder {
    point: PointRef,
    guide: Guide,
}

impl LinearEncoder {
    pub(super) fn new(slider: &str, at: &Site, p: &mut Problems) -> Option<Self> {
        let (point, guide) = at.slider(slider, p)?;
        Some(Self { point, guide })
    }

    /// `direction . (P - through)`, or `(P - from) . (to - from) / |to -
    /// from|` on a moving guide.
    #[inline]
    pub(super) fn measure(&self, s: &MotionState) -> f64 {
        match self.guide {
            Guide::Fixed { through, direction } => {
                let at = self.point.get(&s.q, true);
                dot([at[0] - through[0], at[1] - through[1]], direction)
            }
            Guide::Moving { from, to } => {
                let r = diff(self.point, from, &s.q, true);
                let d = diff(to, from, &s.q, true);
                dot(r, d) / dot(d, d).sqrt()
            }
        }
    }

    #[inline]
    pub(super) fn tangent(&self, s: &MotionState, ds: &MotionState) -> f64 {
        match self.guide {
            Guide::Fixed { direction, .. } => dot(self.point.get(&ds.q, false), direction),
            Guide::Moving { from, to } => {
                let r = diff(self.point, from, &s.q, true);
                let d = diff(to, from, &s.q, true);
                let (tr, td) = (
                    diff(self.point, from, &ds.q, false),
                    diff(to, from, &ds.q, false),
                );
                let len = dot(d, d).sqrt();
                let along = dot(r, d);
                let dalong = dot(tr, d) + dot(r, td);
                let dlen = dot(d, td) / len;
                dalong / len - along * dlen / (len * len)
            }
        }
    }
}

pub(super) fn label(slider: &str) -> String {
    format!("linear encoder {slider}")
}
