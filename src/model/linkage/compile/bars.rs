//! The described bars: uniform and slender, between two points.

use super::{check_duplicate, check_name, described_length, find_point, unknown_point};
use crate::error::Problems;
use crate::model::linkage::{Bar, LinkageDescription, PointRef, Ranged};

/// The bars whose two points exist, in description order (room for the
/// bodies after them).
pub(super) fn compile(d: &LinkageDescription, points: &[PointRef], p: &mut Problems) -> Vec<Bar> {
    let mut bars = Vec::with_capacity(d.bars.len() + d.bodies.len());
    for (i, b) in d.bars.iter().enumerate() {
        check_name(p, format!("bars[{i}].name"), &b.name);
        check_duplicate(d, p, format!("bars[{i}].name"), &b.name, i);
        let from = find_point(d, &b.from);
        let to = find_point(d, &b.to);
        if from.is_none() {
            p.push(format!("bars[{i}].from"), unknown_point(d, &b.from));
        }
        if to.is_none() {
            p.push(format!("bars[{i}].to"), unknown_point(d, &b.to));
        }
        Ranged::Mass.check(p, format!("bars[{i}].mass"), b.mass);
        if let Some(l) = b.length {
            Ranged::Length.check(p, format!("bars[{i}].length"), l);
        }
        let (Some(f), Some(t)) = (from, to) else {
            continue;
        };
        if f == t {
            p.push(format!("bars[{i}].to"), "a bar needs two different points");
        }
        if d.points[f].fixed && d.points[t].fixed {
            p.push(
                format!("bars[{i}]"),
                "both ends are fixed: the ground is implicit, leave this bar out",
            );
        }
        let length = match b.length {
            Some(l) => l,
            None if f != t => described_length(d, p, format!("bars[{i}].length"), f, t),
            None => 1.0,
        };
        bars.push(Bar {
            name: b.name.clone(),
            from: points[f],
            to: points[t],
            mass: b.mass,
            length,
            members: vec![f, t],
            centre: [0.5 * length, 0.0],
            inertia: b.mass * length * length / 12.0,
            slender: true,
        });
    }
    bars
}
