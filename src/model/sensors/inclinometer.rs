//! An inclinometer: the absolute angle of a bar's direction (rad), on the
//! branch continuous with the motion (docs/ALGORITHMS.md, "Sensors").

use super::kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
use super::{cross, diff, dot, wrap, Site};
use crate::error::Problems;
use crate::model::linkage::{Dof, DofKind, MotionState, PointRef};
use std::f64::consts::PI;

/// rad: the paper's encoder (about 1 degree), so that an inclinometer set
/// compares with the paper's encoder set (docs/ALGORITHMS.md, "Sensors").
pub const INCLINOMETER_STD: f64 = super::ENCODER_STD;

/// How close (rad) the true angle of an inclinometer on a bar that is not
/// a DOF's may come to its branch cut, `theta0 +- pi`, before the readings
/// are refused (`SensorSet::near_branch_cut`): an estimate that far off
/// has diverged anyway, and one nearer could read the other branch.
pub const BRANCH_MARGIN: f64 = 0.5;

pub const ROW: KindRow = KindRow {
    kind: SensorKind::Inclinometer,
    name: "inclinometer",
    label: "Inclinometer",
    unit: "rad",
    default_std: INCLINOMETER_STD,
    derivative_order: 0,
    reading_time: LITERATURE_READING_TIME,
    fields: &[
        SensorField::bar(
            "The bar whose absolute angle is read (from its `from` point to its `to` point, from +x).",
        ),
        SensorField::std(INCLINOMETER_STD, "rad"),
    ],
};

/// Which branch of `atan2` an inclinometer reads.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Branch {
    /// On a DOF's bar: the branch of the DOF's angle `q[coord]` plus
    /// `offset` (0, or pi when the bar runs from its moving end to its
    /// pivot): the reading follows the DOF through any number of turns.
    Dof { coord: usize, offset: f64 },
    /// On another bar: `(theta0 - pi, theta0 + pi]`, `theta0` the bar's
    /// angle between its described points (the assembly's initial guess).
    Fixed { theta0: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Inclinometer {
    from: PointRef,
    to: PointRef,
    branch: Branch,
}

impl Inclinometer {
    pub(super) fn new(bar: &str, at: &Site, p: &mut Problems) -> Option<Self> {
        let l = at.l;
        let b = at.bar_at(bar, p)?;
        let (from, to) = (l.bars[b].from, l.bars[b].to);
        let is_angle_of = |d: &Dof| d.bar == b && d.kind == DofKind::Angle;
        let branch = match l.dofs.iter().position(is_angle_of) {
            Some(k) => Branch::Dof {
                coord: l.n_dependent() + k,
                // The DOF's angle runs from the pivot.
                offset: if matches!(from, PointRef::Fixed(_)) {
                    0.0
                } else {
                    PI
                },
            },
            None => {
                let d = diff(to, from, &l.initial_guess, true);
                Branch::Fixed {
                    theta0: libm::atan2(d[1], d[0]),
                }
            }
        };
        Some(Self { from, to, branch })
    }

    /// On a bar that is not a DOF's, the angle at `s` from `theta0` when it
    /// is within [`BRANCH_MARGIN`] of the branch cut.
    pub(super) fn near_branch_cut(&self, s: &MotionState) -> Option<f64> {
        let Branch::Fixed { theta0 } = self.branch else {
            return None;
        };
        let d = diff(self.to, self.from, &s.q, true);
        let off = wrap(libm::atan2(d[1], d[0]) - theta0);
        (off.abs() > PI - BRANCH_MARGIN).then_some(off)
    }

    #[inline]
    pub(super) fn measure(&self, s: &MotionState) -> f64 {
        let d = diff(self.to, self.from, &s.q, true);
        let reference = match self.branch {
            Branch::Dof { coord, offset } => s.q[coord] + offset,
            Branch::Fixed { theta0 } => theta0,
        };
        reference + wrap(libm::atan2(d[1], d[0]) - reference)
    }

    /// The branch is constant where the reading is continuous: the change
    /// is atan2's, whatever the reference.
    #[inline]
    pub(super) fn tangent(&self, s: &MotionState, ds: &MotionState) -> f64 {
        let (from, to) = (self.from, self.to);
        let (d, t) = (diff(to, from, &s.q, true), diff(to, from, &ds.q, false));
        cross(d, t) / dot(d, d)
    }
}

pub(super) fn label(bar: &str) -> String {
    format!("incl {bar}")
}
