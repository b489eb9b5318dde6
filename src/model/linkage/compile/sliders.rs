//! The prismatic joints: a moving point on a fixed guide (a line through a
//! point, with a direction) or on a moving one (the line through a bar's
//! first two points), docs/ALGORITHMS.md, "Sliders".

use super::{check_name, find_point, unknown_point};
use crate::error::Problems;
use crate::model::linkage::limits::MAX_COORDINATE;
use crate::model::linkage::{
    unknown_element, Bar, Guide, LinkageDescription, PointRef, Ranged, Slider, SliderSpec,
};

/// The valid sliders, in description order.
pub(super) fn compile(
    d: &LinkageDescription,
    points: &[PointRef],
    bars: &[Bar],
    p: &mut Problems,
) -> Vec<Slider> {
    let mut out = Vec::with_capacity(d.sliders.len());
    for (i, s) in d.sliders.iter().enumerate() {
        let at = |field: &str| format!("sliders[{i}].{field}");
        check_name(p, at("name"), &s.name);
        if d.sliders[..i].iter().any(|o| o.name == s.name) {
            p.push(at("name"), format!("duplicate slider name \"{}\"", s.name));
        }
        if s.mass != 0.0 {
            Ranged::Mass.check(p, at("mass"), s.mass);
        }
        let point = sliding_point(d, points, i, s, p);
        let guide = guide(d, bars, i, s, p);
        if let (Some(point), Some(guide)) = (point, guide) {
            if let Guide::Moving { from, to } = guide {
                if from == PointRef::Moving(point) || to == PointRef::Moving(point) {
                    p.push(
                        at("point"),
                        "the sliding point is one of the guide's two points: a slider needs another point",
                    );
                    continue;
                }
            }
            out.push(Slider {
                name: s.name.clone(),
                point,
                guide,
                mass: s.mass,
            });
        }
    }
    out
}

/// The index in `q` of slider `i`'s point: it exists, moves and is on no
/// earlier slider (one point on two guides would lock it or be redundant).
fn sliding_point(
    d: &LinkageDescription,
    points: &[PointRef],
    i: usize,
    s: &SliderSpec,
    p: &mut Problems,
) -> Option<usize> {
    let path = format!("sliders[{i}].point");
    let Some(k) = find_point(d, &s.point) else {
        p.push(path, unknown_point(d, &s.point));
        return None;
    };
    if let Some(j) = d.sliders[..i].iter().position(|o| o.point == s.point) {
        p.push(
            path,
            format!(
                "point \"{}\" already slides on sliders[{j}]: a point can be on one guide",
                s.point
            ),
        );
        return None;
    }
    match points[k] {
        PointRef::Moving(x) => Some(x),
        PointRef::Fixed(_) => {
            p.push(
                path,
                format!("point \"{}\" is fixed: a slider's point moves", s.point),
            );
            None
        }
    }
}

/// Slider `i`'s guide: `through` and `direction` (a non-zero direction,
/// made a unit vector), or `bar`, not both.
fn guide(
    d: &LinkageDescription,
    bars: &[Bar],
    i: usize,
    s: &SliderSpec,
    p: &mut Problems,
) -> Option<Guide> {
    let at = |field: &str| format!("sliders[{i}].{field}");
    match (s.through, s.direction, &s.bar) {
        (Some(through), Some(direction), None) => {
            for (k, v) in through.iter().enumerate() {
                p.magnitude_at_most(format!("sliders[{i}].through[{k}]"), *v, MAX_COORDINATE);
            }
            for (k, v) in direction.iter().enumerate() {
                p.magnitude_at_most(format!("sliders[{i}].direction[{k}]"), *v, MAX_COORDINATE);
            }
            let norm = (direction[0] * direction[0] + direction[1] * direction[1]).sqrt();
            if !(norm > 1e-9) || !norm.is_finite() {
                p.push(at("direction"), "the guide's direction must not be zero");
                return None;
            }
            Some(Guide::Fixed {
                through,
                direction: [direction[0] / norm, direction[1] / norm],
            })
        }
        (None, None, Some(bar)) => {
            let Some(b) = bars.iter().find(|b| &b.name == bar) else {
                if !d.bars.iter().any(|b| &b.name == bar)
                    && !d.bodies.iter().any(|b| &b.name == bar)
                {
                    p.push(at("bar"), unknown_element(d, bar, &super::element_names(d)));
                }
                return None;
            };
            Some(Guide::Moving {
                from: b.from,
                to: b.to,
            })
        }
        (_, _, Some(_)) => {
            p.push(
                at("bar"),
                "a guide is fixed (through, direction) or moving (bar), not both",
            );
            None
        }
        _ => {
            p.push(
                at("direction"),
                "a fixed guide needs both through and direction (or give bar, a moving guide)",
            );
            None
        }
    }
}
