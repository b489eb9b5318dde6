//! The rigid bodies: their points, their shape in the body's frame (the
//! further points' constraints) and their centre and inertia
//! (docs/ALGORITHMS.md, "Rigid bodies").

use super::{check_duplicate, check_name, described_length, find_point, unknown_point};
use crate::error::Problems;
use crate::model::linkage::limits::{MAX_BODY_POINTS, MAX_LENGTH};
use crate::model::linkage::{Bar, BodySpec, LinkageDescription, PointRef, Ranged, RigidPoint};

/// Appends the valid bodies to `bars`; their points beyond the first two,
/// body by body.
pub(super) fn compile(
    d: &LinkageDescription,
    points: &[PointRef],
    bars: &mut Vec<Bar>,
    p: &mut Problems,
) -> Vec<RigidPoint> {
    let mut rigid = Vec::new();
    for (i, body) in d.bodies.iter().enumerate() {
        check_fields(d, i, body, p);
        let Some(members) = members(d, i, body, p) else {
            continue;
        };
        let (f, t) = (members[0], members[1]);
        let length = match body.length {
            Some(l) => l,
            None => described_length(d, p, format!("bodies[{i}].length"), f, t),
        };
        // The described shape in the body's frame, per unit length.
        let (ox, oy) = (d.points[f].x, d.points[f].y);
        let (ux, uy) = (d.points[t].x - ox, d.points[t].y - oy);
        let u2 = ux * ux + uy * uy;
        if !(u2 > 0.0) || !u2.is_finite() {
            continue;
        }
        let local: Vec<[f64; 2]> = members
            .iter()
            .map(|&m| {
                let (rx, ry) = (d.points[m].x - ox, d.points[m].y - oy);
                [(rx * ux + ry * uy) / u2, (ry * ux - rx * uy) / u2]
            })
            .collect();
        for (&m, &[a, b]) in members.iter().zip(&local).skip(2) {
            rigid.push(RigidPoint {
                point: points[m],
                from: points[f],
                to: points[t],
                a,
                b,
            });
        }
        let scaled: Vec<[f64; 2]> = local
            .iter()
            .map(|[a, b]| [a * length, b * length])
            .collect();
        let (outline_centre, outline_inertia) = outline(&scaled, body.mass);
        let centre = body.centre.unwrap_or(outline_centre);
        let shift =
            (centre[0] - outline_centre[0]).powi(2) + (centre[1] - outline_centre[1]).powi(2);
        let inertia = body.inertia.unwrap_or(outline_inertia + body.mass * shift);
        let slender = members.len() == 2 && body.centre.is_none() && body.inertia.is_none();
        bars.push(Bar {
            name: body.name.clone(),
            from: points[f],
            to: points[t],
            mass: body.mass,
            length,
            members,
            centre,
            inertia,
            slender,
        });
    }
    rigid
}

/// The checks of body `i`'s own values: name, mass, length, centre,
/// inertia.
fn check_fields(d: &LinkageDescription, i: usize, body: &BodySpec, p: &mut Problems) {
    let at = |field: &str| format!("bodies[{i}].{field}");
    check_name(p, at("name"), &body.name);
    check_duplicate(d, p, at("name"), &body.name, d.bars.len() + i);
    Ranged::Mass.check(p, at("mass"), body.mass);
    if let Some(l) = body.length {
        Ranged::Length.check(p, at("length"), l);
    }
    if let Some(c) = body.centre {
        for (k, ck) in c.iter().enumerate() {
            p.magnitude_at_most(format!("bodies[{i}].centre[{k}]"), *ck, MAX_LENGTH);
        }
    }
    if let Some(inertia) = body.inertia {
        Ranged::Inertia.check(p, at("inertia"), inertia);
    }
}

/// Body `i`'s points as indices of the described points, or `None` (with
/// the problem) when they are too few or many, unknown, repeated, or hold
/// more than one fixed point.
fn members(
    d: &LinkageDescription,
    i: usize,
    body: &BodySpec,
    p: &mut Problems,
) -> Option<Vec<usize>> {
    let at = |field: &str| format!("bodies[{i}].{field}");
    if body.points.len() < 2 || body.points.len() > MAX_BODY_POINTS {
        p.push(
            at("points"),
            format!(
                "a body needs 2 to {MAX_BODY_POINTS} points (got {})",
                body.points.len()
            ),
        );
        return None;
    }
    let mut members = Vec::with_capacity(body.points.len());
    for (k, pn) in body.points.iter().enumerate() {
        match find_point(d, pn) {
            None => p.push(format!("bodies[{i}].points[{k}]"), unknown_point(d, pn)),
            Some(f) if members.contains(&f) => p.push(
                format!("bodies[{i}].points[{k}]"),
                format!("point \"{pn}\" is already in this body"),
            ),
            Some(f) => members.push(f),
        }
    }
    if members.len() != body.points.len() {
        return None;
    }
    if members.iter().filter(|&&m| d.points[m].fixed).count() > 1 {
        p.push(
            at("points"),
            "two fixed points hold the body still: the ground is implicit, leave it out or free all but one point",
        );
        return None;
    }
    Some(members)
}

/// Centre (m, in the frame of `points`) and moment of inertia about it
/// (kg m^2) of `mass` spread evenly along the closed outline through
/// `points` in their order: each side a uniform slender bar. Two points give
/// the slender bar (each side counted once per direction).
fn outline(points: &[[f64; 2]], mass: f64) -> ([f64; 2], f64) {
    let n = points.len();
    let sides: Vec<([f64; 2], f64)> = (0..n)
        .map(|k| {
            let (p, q) = (points[k], points[(k + 1) % n]);
            let mid = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
            (mid, ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt())
        })
        .collect();
    let total: f64 = sides.iter().map(|s| s.1).sum();
    let share = |len: f64| mass * len / total;
    let mut centre = [0.0; 2];
    for (mid, len) in &sides {
        for axis in 0..2 {
            centre[axis] += share(*len) * mid[axis] / mass;
        }
    }
    let inertia = sides
        .iter()
        .map(|(mid, len)| {
            let d2 = (mid[0] - centre[0]).powi(2) + (mid[1] - centre[1]).powi(2);
            share(*len) * (len * len / 12.0 + d2)
        })
        .sum();
    (centre, inertia)
}
