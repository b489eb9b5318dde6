//! The points: their checks and their place in `q` (a fixed position, or
//! the x, y of the next moving point).

use super::check_name;
use crate::error::Problems;
use crate::model::linkage::limits::MAX_COORDINATE;
use crate::model::linkage::{LinkageDescription, PointRef};

/// One [`PointRef`] per described point, and the number of moving points.
pub(super) fn layout(d: &LinkageDescription, p: &mut Problems) -> (Vec<PointRef>, usize) {
    let mut points = Vec::with_capacity(d.points.len());
    let mut moving = 0;
    for (i, pt) in d.points.iter().enumerate() {
        check_name(p, format!("points[{i}].name"), &pt.name);
        if d.points[..i].iter().any(|o| o.name == pt.name) {
            p.push(
                format!("points[{i}].name"),
                format!("duplicate point name \"{}\"", pt.name),
            );
        }
        p.magnitude_at_most(format!("points[{i}].x"), pt.x, MAX_COORDINATE);
        p.magnitude_at_most(format!("points[{i}].y"), pt.y, MAX_COORDINATE);
        if pt.fixed {
            points.push(PointRef::Fixed([pt.x, pt.y]));
        } else {
            points.push(PointRef::Moving(2 * moving));
            moving += 1;
        }
    }
    (points, moving)
}
