//! The description as a whole: gravity, at least one DOF, and the sizes
//! the later stages rely on.

use crate::error::Problems;
use crate::model::linkage::limits::{MAX_BARS, MAX_DOFS, MAX_POINTS};
use crate::model::linkage::{LinkageDescription, Ranged};

/// Checks gravity, the DOFs' presence and the lists' sizes; `false` when
/// a list is too long to go on (the later checks compare names pairwise).
pub(super) fn check(d: &LinkageDescription, p: &mut Problems) -> bool {
    for (k, &gk) in d.gravity.iter().enumerate() {
        Ranged::Gravity.check(p, format!("gravity[{k}]"), gk);
    }
    if d.dofs.is_empty() {
        p.push("dofs", "a linkage needs at least one degree of freedom");
    }
    for (path, len, max) in [
        ("points", d.points.len(), MAX_POINTS),
        ("bars", d.bars.len(), MAX_BARS),
        ("bodies", d.bodies.len(), MAX_BARS),
        ("dofs", d.dofs.len(), MAX_DOFS),
    ] {
        if len > max {
            p.push(path, format!("at most {max} are supported (got {len})"));
        }
    }
    !(d.points.len() > MAX_POINTS
        || d.bars.len() > MAX_BARS
        || d.bodies.len() > MAX_BARS
        || d.dofs.len() > MAX_DOFS)
}
