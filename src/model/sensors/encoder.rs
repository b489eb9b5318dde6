//! An encoder: the angle of a DOF (rad), or a slider DOF's displacement
//! along its guide (m): a linear encoder (docs/ALGORITHMS.md, "Sliders").

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::Site;
use crate::error::Problems;
use crate::model::linkage::MotionState;

/// Noise standard deviations of the paper's sensors (Table 3).
pub const ENCODER_STD: f64 = 1.745e-2;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::Encoder,
    name: "encoder",
    label: "Encoder",
    unit: "rad",
    default_std: ENCODER_STD,
    derivative_order: 0,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField {
            options: &[],
            name: "dof",
            label: "DOF",
            ty: "integer",
            unit: "",
            default: Some(0.0),
            min: Some(0.0),
            help: "The index (0-based) of the DOF whose angle is read.",
        },
        SensorField::std(ENCODER_STD, "rad"),
    ],
};

/// The DOF's angle, the natural coordinate `coord`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Encoder {
    coord: usize,
}

impl Encoder {
    pub(super) fn new(dof: usize, at: &Site, p: &mut Problems) -> Option<Self> {
        let l = at.l;
        if dof >= l.g() {
            p.push(
                at.path("dof"),
                format!("no DOF {dof}; the linkage has {} (0-based)", l.g()),
            );
            return None;
        }
        Some(Self {
            coord: l.n_dependent() + dof,
        })
    }

    #[inline]
    pub(super) fn measure(&self, s: &MotionState) -> f64 {
        s.q[self.coord]
    }

    #[inline]
    pub(super) fn tangent(&self, ds: &MotionState) -> f64 {
        ds.q[self.coord]
    }
}

pub(super) fn label(dof: usize) -> String {
    format!("encoder {dof}")
}
