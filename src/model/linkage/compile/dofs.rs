//! The degrees of freedom (each the angle of a bar or body hinged at a
//! fixed point, or a slider's displacement along its fixed guide) and the
//! count of constraints against coordinates.

use crate::error::Problems;
use crate::model::linkage::limits::MAX_COORDINATE;
use crate::model::linkage::{
    unknown_element, Bar, Dof, DofKind, DofSpec, Guide, LinkageDescription, PointRef, Ranged,
    Slider,
};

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
    sliders: &[Slider],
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
        if let Some(name) = &dof.slider {
            if let Some((compiled, z)) = slider_dof(d, bars, sliders, i, dof, name, p) {
                dofs.push(compiled);
                initial_angles.push(z);
                initial_velocities.push(dof.velocity);
            }
            continue;
        }
        if dof.bar.is_empty() {
            p.push(
                format!("dofs[{i}].bar"),
                "a DOF needs bar (an angle) or slider (a displacement)",
            );
            continue;
        }
        if dof.position.is_some() {
            p.push(
                format!("dofs[{i}].position"),
                "an angle DOF starts at an angle (position is a slider DOF's)",
            );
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
            kind: DofKind::Angle,
            name: b.name.clone(),
            bar: bi,
            pivot: [pf.x, pf.y],
            tip: tip_index,
            length: b.length,
            direction: [0.0, 0.0],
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

/// DOF `i` on slider `name`, with its initial displacement: the slider's
/// guide is fixed, the DOF's `bar` empty, and a bar or body goes through
/// the sliding point (the named sensor sets use it).
fn slider_dof(
    d: &LinkageDescription,
    bars: &[Bar],
    sliders: &[Slider],
    i: usize,
    dof: &DofSpec,
    name: &str,
    p: &mut Problems,
) -> Option<(Dof, f64)> {
    let path = format!("dofs[{i}].slider");
    if !dof.bar.is_empty() {
        p.push(
            format!("dofs[{i}].bar"),
            "a DOF is a bar's angle or a slider's displacement: give bar or slider, not both",
        );
    }
    if dof.angle.is_some() {
        p.push(
            format!("dofs[{i}].angle"),
            "a slider DOF starts at a displacement: give position (m), not angle",
        );
    }
    if let Some(z) = dof.position {
        p.magnitude_at_most(format!("dofs[{i}].position"), z, MAX_COORDINATE);
    }
    if d.dofs[..i]
        .iter()
        .any(|o| o.slider.as_deref() == Some(name))
    {
        p.push(path.clone(), format!("slider \"{name}\" already has a DOF"));
    }
    let Some(spec) = d.sliders.iter().find(|s| s.name == name) else {
        let names: Vec<&str> = d.sliders.iter().map(|s| s.name.as_str()).collect();
        p.push(
            path,
            format!(
                "no slider named \"{name}\"; sliders are {}",
                names.join(", ")
            ),
        );
        return None;
    };
    // An invalid slider has its own problem already.
    let s = sliders.iter().find(|s| s.name == name)?;
    let Guide::Fixed { through, direction } = s.guide else {
        p.push(
            path,
            format!("slider \"{name}\" is on a moving guide: a slider DOF is a displacement along a fixed guide (make a bar's angle the DOF)"),
        );
        return None;
    };
    let at = super::find_point(d, &spec.point)?;
    let Some(bar) = bars.iter().position(|b| b.members.contains(&at)) else {
        p.push(
            path,
            format!(
                "no bar or body goes through point \"{}\": a slider DOF's point is a bar's or body's",
                spec.point
            ),
        );
        return None;
    };
    let pt = &d.points[at];
    let z = dof
        .position
        .unwrap_or(direction[0] * (pt.x - through[0]) + direction[1] * (pt.y - through[1]));
    let compiled = Dof {
        kind: DofKind::Slider,
        name: name.to_string(),
        bar,
        pivot: through,
        tip: s.point,
        length: 0.0,
        direction,
        damping: dof.damping,
        torque: dof.torque,
    };
    Some((compiled, z))
}

/// Gruebler's count in natural coordinates, once everything else is
/// valid: one constraint per bar and body, two per further point of a
/// body, one per slider and one per DOF must match the `2 moving`
/// coordinates of the points.
pub(super) fn check_count(d: &LinkageDescription, rigid: usize, moving: usize, p: &mut Problems) {
    let constraints = d.bars.len() + d.bodies.len() + 2 * rigid + d.sliders.len() + d.dofs.len();
    if constraints != 2 * moving && p.is_empty() {
        let count = if !d.sliders.is_empty() {
            format!(
                "found {} (bars, sliders, and 2 x points - 3 for each body)",
                constraints - d.dofs.len()
            )
        } else if d.bodies.is_empty() {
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
