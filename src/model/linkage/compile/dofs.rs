//! The degrees of freedom (each the angle of a bar or body hinged at a
//! fixed point) and the count of constraints against coordinates.

use crate::error::Problems;
use crate::model::linkage::{unknown_element, Bar, Dof, LinkageDescription, PointRef, Ranged};

/// The compiled DOFs with their initial angles and velocities.
pub(super) struct Dofs {
    pub dofs: Vec<Dof>,
    pub initial_angles: Vec<f64>,
    pub initial_velocities: Vec<f64>,
}

/// The DOFs on the compiled `bars` (bars, then bodies).
pub(super) fn compile(
    d: &LinkageDescription,
    points: &[PointRef],
    bars: &[Bar],
    p: &mut Problems,
) -> Dofs {
    let mut dofs = Vec::new();
    let mut initial_angles = Vec::new();
    let mut initial_velocities = Vec::new();
    for (i, dof) in d.dofs.iter().enumerate() {
        Ranged::Velocity.check(p, format!("dofs[{i}].velocity"), dof.velocity);
        Ranged::Torque.check(p, format!("dofs[{i}].torque"), dof.torque);
        Ranged::Damping.check(p, format!("dofs[{i}].damping"), dof.damping);
        if let Some(a) = dof.angle {
            Ranged::Angle.check(p, format!("dofs[{i}].angle"), a);
        }
        if d.dofs[..i].iter().any(|o| o.bar == dof.bar) {
            p.push(
                format!("dofs[{i}].bar"),
                format!("bar \"{}\" already has a DOF", dof.bar),
            );
        }
        let Some(bi) = bars.iter().position(|b| b.name == dof.bar) else {
            if !d.bars.iter().any(|b| b.name == dof.bar)
                && !d.bodies.iter().any(|b| b.name == dof.bar)
            {
                p.push(
                    format!("dofs[{i}].bar"),
                    unknown_element(d, &dof.bar, &super::element_names(d)),
                );
            }
            continue;
        };
        let b = &bars[bi];
        let (f, t) = (b.members[0], b.members[1]);
        let (fixed, tip) = match (d.points[f].fixed, d.points[t].fixed) {
            (true, false) => (f, t),
            (false, true) => (t, f),
            _ => {
                let why = if b.members.len() > 2 {
                    format!("body \"{}\" is not hinged at a fixed point by its first two points (list the fixed point first or second)", dof.bar)
                } else {
                    format!(
                        "bar \"{}\" is not hinged at a fixed point (exactly one end must be fixed)",
                        dof.bar
                    )
                };
                p.push(format!("dofs[{i}].bar"), why);
                continue;
            }
        };
        let (pf, pt) = (&d.points[fixed], &d.points[tip]);
        let angle = dof
            .angle
            .unwrap_or_else(|| libm::atan2(pt.y - pf.y, pt.x - pf.x));
        let PointRef::Moving(tip_index) = points[tip] else {
            unreachable!("checked above")
        };
        dofs.push(Dof {
            bar: bi,
            pivot: [pf.x, pf.y],
            tip: tip_index,
            length: b.length,
            damping: dof.damping,
            torque: dof.torque,
        });
        initial_angles.push(angle);
        initial_velocities.push(dof.velocity);
    }
    Dofs {
        dofs,
        initial_angles,
        initial_velocities,
    }
}

/// Gruebler's count, once everything else is valid: one constraint per bar
/// and body, two per further point of a body and one per DOF must match
/// the `2 moving` coordinates of the points.
pub(super) fn check_count(d: &LinkageDescription, rigid: usize, moving: usize, p: &mut Problems) {
    let constraints = d.bars.len() + d.bodies.len() + 2 * rigid + d.dofs.len();
    if constraints != 2 * moving && p.is_empty() {
        let count = if d.bodies.is_empty() {
            format!("found {}", d.bars.len())
        } else {
            format!(
                "found {} (bars, and 2 x points - 3 for each body)",
                constraints - d.dofs.len()
            )
        };
        p.push(
            if d.bodies.is_empty() { "bars" } else { "bodies" },
            format!(
                "{} moving points need {} bars for {} DOF(s) (2 x points - DOFs), {count}: the linkage is {}",
                moving,
                (2 * moving).saturating_sub(d.dofs.len()),
                d.dofs.len(),
                if constraints < 2 * moving { "under-constrained" } else { "over-constrained" }
            ),
        );
    }
}
