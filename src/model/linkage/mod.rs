//! Planar linkages of slender bars and rigid bodies in natural coordinates.
//!
//! A [`LinkageDescription`] is the serde form a user writes (points, bars,
//! bodies, DOF angles); [`Linkage::new`] validates it and compiles it into
//! the coordinate layout the kinematics and dynamics work on:
//!
//! `q = [x1, y1, ..., xK, yK, theta1, ..., thetag]`
//!
//! the x, y of every moving point followed by one angle per degree of freedom
//! (the independent coordinates `z`). Constraints (docs/ALGORITHMS.md,
//! "Rigid bodies") are one per bar and per body (the constant distance of
//! its first two points), two per further point of a body (its place in
//! the body's frame, linear in `q`) and one per DOF (the angle of its bar),
//! `2K` in all.

mod dynamics;
mod kinematics;
mod predictor;
pub mod presets;

pub use dynamics::Dynamics;
pub use kinematics::{mul_r, Kinematics, MotionState};

use crate::error::{Problems, Result};
use crate::linalg::SparseRows;
use limits::*;
use nalgebra::{DMatrix, DVector};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A point of the description: fixed to the ground or moving.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PointSpec {
    #[schemars(length(min = 1, max = MAX_NAME))]
    pub name: String,
    /// Position (m); for a moving point, the initial guess for assembly.
    #[schemars(range(min = -MAX_COORDINATE, max = MAX_COORDINATE))]
    pub x: f64,
    #[schemars(range(min = -MAX_COORDINATE, max = MAX_COORDINATE))]
    pub y: f64,
    #[serde(default)]
    pub fixed: bool,
}

/// A uniform slender bar between two points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct BarSpec {
    #[schemars(length(min = 1, max = MAX_NAME))]
    pub name: String,
    /// The name of a point.
    pub from: String,
    /// The name of another point.
    pub to: String,
    /// Mass (kg).
    #[schemars(range(min = MIN_MASS, max = MAX_MASS))]
    pub mass: f64,
    /// Length (m); default: the distance between the initial points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = MIN_LENGTH, max = MAX_LENGTH))]
    pub length: Option<f64>,
}

/// A rigid body through two or more points (docs/ALGORITHMS.md, "Rigid
/// bodies"). Its frame has the origin at `points[0]` and the x axis towards
/// `points[1]`; the other points keep the place in that frame that their
/// described positions give (scaled with `length`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct BodySpec {
    #[schemars(length(min = 1, max = MAX_NAME))]
    pub name: String,
    /// The names of its points, at least two, at most one of them fixed.
    #[schemars(length(min = 2, max = MAX_BODY_POINTS))]
    pub points: Vec<String>,
    /// Mass (kg).
    #[schemars(range(min = MIN_MASS, max = MAX_MASS))]
    pub mass: f64,
    /// Distance of `points[0]` and `points[1]` (m); default: that of their
    /// described positions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = MIN_LENGTH, max = MAX_LENGTH))]
    pub length: Option<f64>,
    /// Centre of mass `[along, across]` in the body's frame (m); default:
    /// that of the mass spread evenly along the closed outline through the
    /// points in their order (for two points, the middle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = -MAX_LENGTH, max = MAX_LENGTH)))]
    pub centre: Option<[f64; 2]>,
    /// Moment of inertia about the centre of mass (kg m^2); default: that of
    /// the outline (for two points, the slender bar's `m l^2 / 12`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = MIN_INERTIA, max = MAX_INERTIA))]
    pub inertia: Option<f64>,
}

/// A degree of freedom: the angle (rad, from +x) of a bar hinged at a fixed
/// point, measured from the fixed end to the moving end; for a body, of the
/// line through its first two points, one of them fixed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct DofSpec {
    /// The name of a bar with exactly one fixed end, or of a body whose
    /// first or second point is fixed.
    pub bar: String,
    /// Initial angle (rad); default: the angle of the initial points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = -MAX_ANGLE, max = MAX_ANGLE))]
    pub angle: Option<f64>,
    /// Initial angular velocity (rad/s).
    #[serde(default)]
    #[schemars(range(min = -MAX_VELOCITY, max = MAX_VELOCITY))]
    pub velocity: f64,
    /// Viscous damping at this DOF (N m s/rad): torque `-c * thetadot`.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = MAX_DAMPING))]
    pub damping: f64,
    /// Constant torque at this DOF (N m).
    #[serde(default)]
    #[schemars(range(min = -MAX_TORQUE, max = MAX_TORQUE))]
    pub torque: f64,
}

/// Valid ranges of a linkage description (docs/RELIABILITY.md has the
/// table). They keep every simulation well inside `f64` and the per-step
/// cost small: a step factors a few `2K x 2K` matrices.
/// A ranged value of a description: its rule lives here once, for the
/// description's own fields and for the scenario fields that change it
/// (`modelErrors`, experiment/simulation.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ranged {
    Gravity,
    Mass,
    Length,
    Inertia,
    Angle,
    Velocity,
    Torque,
    Damping,
}

impl Ranged {
    /// Checks `value` of the field at `path`.
    pub fn check(self, p: &mut Problems, path: impl Into<String>, value: f64) {
        use limits::*;
        match self {
            Ranged::Gravity => p.magnitude_at_most(path, value, MAX_GRAVITY),
            Ranged::Mass => p.in_range(path, value, MIN_MASS, MAX_MASS),
            Ranged::Length => p.in_range(path, value, MIN_LENGTH, MAX_LENGTH),
            Ranged::Inertia => p.in_range(path, value, MIN_INERTIA, MAX_INERTIA),
            Ranged::Angle => p.magnitude_at_most(path, value, MAX_ANGLE),
            Ranged::Velocity => p.magnitude_at_most(path, value, MAX_VELOCITY),
            Ranged::Torque => p.magnitude_at_most(path, value, MAX_TORQUE),
            Ranged::Damping => p.non_negative_at_most(path, value, MAX_DAMPING),
        }
    }
}

pub mod limits {
    /// Points of a description (fixed and moving).
    pub const MAX_POINTS: usize = 64;
    /// Bars of a description; bodies likewise.
    pub const MAX_BARS: usize = 128;
    /// Points of one body.
    pub const MAX_BODY_POINTS: usize = 16;
    /// Degrees of freedom.
    pub const MAX_DOFS: usize = 8;
    /// Characters of a point or bar name.
    pub const MAX_NAME: usize = 64;
    /// |x|, |y| of a point (m).
    pub const MAX_COORDINATE: f64 = 1e3;
    /// Bar lengths (m).
    pub const MIN_LENGTH: f64 = 1e-3;
    pub const MAX_LENGTH: f64 = 1e3;
    /// Bar masses (kg).
    pub const MIN_MASS: f64 = 1e-6;
    pub const MAX_MASS: f64 = 1e6;
    /// A body's moment of inertia about its centre (kg m^2).
    pub const MIN_INERTIA: f64 = 1e-12;
    pub const MAX_INERTIA: f64 = 1e12;
    /// |g| of each gravity component (m/s^2).
    pub const MAX_GRAVITY: f64 = 1e3;
    /// |angle| of a DOF (rad).
    pub const MAX_ANGLE: f64 = 1e3;
    /// |velocity| of a DOF (rad/s).
    pub const MAX_VELOCITY: f64 = 1e3;
    /// Damping (N m s/rad) and |torque| (N m) at a DOF.
    pub const MAX_DAMPING: f64 = 1e6;
    pub const MAX_TORQUE: f64 = 1e6;
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}

/// The serde description of a planar linkage (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct LinkageDescription {
    #[serde(default)]
    pub name: String,
    /// Gravity acceleration vector (m/s^2).
    #[serde(default = "default_gravity")]
    #[schemars(inner(range(min = -MAX_GRAVITY, max = MAX_GRAVITY)))]
    pub gravity: [f64; 2],
    #[schemars(length(max = MAX_POINTS))]
    pub points: Vec<PointSpec>,
    #[schemars(length(max = MAX_BARS))]
    pub bars: Vec<BarSpec>,
    /// Rigid bodies of two or more points (a bar is the slender two-point
    /// case).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(length(max = MAX_BARS))]
    pub bodies: Vec<BodySpec>,
    #[schemars(length(min = 1, max = MAX_DOFS))]
    pub dofs: Vec<DofSpec>,
}

/// Where a point lives: a constant position or two entries of `q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointRef {
    Fixed([f64; 2]),
    /// Index of the x coordinate in `q` (y follows).
    Moving(usize),
}

impl PointRef {
    /// Position, velocity or acceleration of the point given the matching
    /// coordinate vector (zero velocity and acceleration for fixed points:
    /// pass `is_position = false`).
    #[inline]
    pub fn get(&self, v: &[f64], is_position: bool) -> [f64; 2] {
        match *self {
            PointRef::Fixed(p) => {
                if is_position {
                    p
                } else {
                    [0.0, 0.0]
                }
            }
            PointRef::Moving(i) => [v[i], v[i + 1]],
        }
    }
}

/// A compiled bar or body: `from`, `to` are its first two points (a
/// body's line, which sensors and DOFs on it use).
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    pub name: String,
    pub from: PointRef,
    pub to: PointRef,
    pub mass: f64,
    pub length: f64,
    /// Its points, as indices of the description's points (`from`, `to`
    /// first).
    pub members: Vec<usize>,
    /// Centre of mass `[along, across]` in the body's frame (m) and the
    /// moment of inertia about it (kg m^2).
    pub centre: [f64; 2],
    pub inertia: f64,
    /// A described bar: uniform and slender, its mass matrix the exact
    /// `m/3`, `m/6` (docs/ALGORITHMS.md, "Rigid bodies").
    pub slender: bool,
}

/// A further point of a body: `point = (1 - a) from + a to + b J (to -
/// from)`, `J` the rotation by +90 degrees, two constraints linear in `q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidPoint {
    pub point: PointRef,
    pub from: PointRef,
    pub to: PointRef,
    pub a: f64,
    pub b: f64,
}

/// A compiled degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Dof {
    /// Index of the bar.
    pub bar: usize,
    /// Position of the fixed end.
    pub pivot: [f64; 2],
    /// Index of the moving end's x in `q`.
    pub tip: usize,
    pub length: f64,
    pub damping: f64,
    pub torque: f64,
}

/// A validated linkage: coordinate layout, mass matrix, gravity forces.
#[derive(Debug, Clone)]
pub struct Linkage {
    pub description: LinkageDescription,
    /// One entry per described point.
    pub points: Vec<PointRef>,
    /// The described bars, then the bodies.
    pub bars: Vec<Bar>,
    /// The bodies' points beyond their first two, in body order.
    pub rigid: Vec<RigidPoint>,
    pub dofs: Vec<Dof>,
    pub gravity: [f64; 2],
    /// Number of moving points K.
    pub moving: usize,
    /// Constant mass matrix (n x n) in natural coordinates.
    mass: DMatrix<f64>,
    /// The same, by its non-zeros (the products in the dynamics).
    mass_rows: SparseRows,
    /// Constant generalized gravity force (n).
    pub gravity_force: DVector<f64>,
    /// The initial angles and velocities of the DOFs.
    pub initial_angles: Vec<f64>,
    pub initial_velocities: Vec<f64>,
    /// The initial guess of q for assembly.
    pub initial_guess: Vec<f64>,
}

impl Linkage {
    /// Validates `description` (every problem at once, each naming its
    /// field) and compiles it. It does not assemble: see
    /// [`Kinematics::assemble`].
    pub fn new(description: &LinkageDescription) -> Result<Self> {
        let d = description;
        let mut p = Problems::default();
        for (k, &gk) in d.gravity.iter().enumerate() {
            Ranged::Gravity.check(&mut p, format!("gravity[{k}]"), gk);
        }
        if d.dofs.is_empty() {
            p.push("dofs", "a linkage needs at least one degree of freedom");
        }
        // Sizes first: the checks below compare names pairwise.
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
        if d.points.len() > MAX_POINTS
            || d.bars.len() > MAX_BARS
            || d.bodies.len() > MAX_BARS
            || d.dofs.len() > MAX_DOFS
        {
            return Err(crate::Error::Invalid(p.0));
        }
        let name = |p: &mut Problems, path: String, name: &str| {
            if name.trim().is_empty() {
                p.push(path, "must not be empty");
            } else if name.chars().count() > MAX_NAME {
                p.push(
                    path,
                    format!(
                        "must be at most {MAX_NAME} characters (got {})",
                        name.chars().count()
                    ),
                );
            }
        };
        // Point layout.
        let mut points = Vec::with_capacity(d.points.len());
        let mut moving = 0;
        for (i, pt) in d.points.iter().enumerate() {
            name(&mut p, format!("points[{i}].name"), &pt.name);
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
        let point_names = || {
            d.points
                .iter()
                .map(|x| x.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let find_point = |name: &str| d.points.iter().position(|x| x.name == name);
        let mut bars = Vec::with_capacity(d.bars.len() + d.bodies.len());
        let mut rigid = Vec::new();
        let element_names = || {
            d.bars
                .iter()
                .map(|x| x.name.as_str())
                .chain(d.bodies.iter().map(|x| x.name.as_str()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let duplicate = |p: &mut Problems, path: String, n: &str, earlier: usize| {
            let before = d
                .bars
                .iter()
                .map(|x| &x.name)
                .chain(d.bodies.iter().map(|x| &x.name));
            if before.take(earlier).any(|o| o == n) {
                p.push(path, format!("duplicate bar or body name \"{n}\""));
            }
        };
        // The distance of two described points, checked as a length when it
        // stands for one (`length` not given).
        let described_length = |p: &mut Problems, path: String, f: usize, t: usize| {
            let (pf, pt) = (&d.points[f], &d.points[t]);
            let dist = ((pf.x - pt.x).powi(2) + (pf.y - pt.y).powi(2)).sqrt();
            if !(dist > 0.0) {
                p.push(path, "the initial points coincide: give the length");
            } else if dist.is_finite() && !(MIN_LENGTH..=MAX_LENGTH).contains(&dist) {
                p.push(
                    path,
                    format!("the initial points are {dist} m apart: bars must be between {MIN_LENGTH} and {MAX_LENGTH} m long"),
                );
            }
            dist
        };
        for (i, b) in d.bars.iter().enumerate() {
            name(&mut p, format!("bars[{i}].name"), &b.name);
            duplicate(&mut p, format!("bars[{i}].name"), &b.name, i);
            let from = find_point(&b.from);
            let to = find_point(&b.to);
            if from.is_none() {
                p.push(
                    format!("bars[{i}].from"),
                    format!(
                        "no point named \"{}\"; points are {}",
                        b.from,
                        point_names()
                    ),
                );
            }
            if to.is_none() {
                p.push(
                    format!("bars[{i}].to"),
                    format!("no point named \"{}\"; points are {}", b.to, point_names()),
                );
            }
            Ranged::Mass.check(&mut p, format!("bars[{i}].mass"), b.mass);
            if let Some(l) = b.length {
                Ranged::Length.check(&mut p, format!("bars[{i}].length"), l);
            }
            if let (Some(f), Some(t)) = (from, to) {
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
                    None if f != t => described_length(&mut p, format!("bars[{i}].length"), f, t),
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
        }
        for (i, body) in d.bodies.iter().enumerate() {
            let at = |field: &str| format!("bodies[{i}].{field}");
            name(&mut p, at("name"), &body.name);
            duplicate(&mut p, at("name"), &body.name, d.bars.len() + i);
            Ranged::Mass.check(&mut p, at("mass"), body.mass);
            if let Some(l) = body.length {
                Ranged::Length.check(&mut p, at("length"), l);
            }
            if let Some(c) = body.centre {
                for (k, ck) in c.iter().enumerate() {
                    p.magnitude_at_most(format!("bodies[{i}].centre[{k}]"), *ck, MAX_LENGTH);
                }
            }
            if let Some(inertia) = body.inertia {
                Ranged::Inertia.check(&mut p, at("inertia"), inertia);
            }
            if body.points.len() < 2 || body.points.len() > MAX_BODY_POINTS {
                p.push(
                    at("points"),
                    format!(
                        "a body needs 2 to {MAX_BODY_POINTS} points (got {})",
                        body.points.len()
                    ),
                );
                continue;
            }
            let mut members = Vec::with_capacity(body.points.len());
            for (k, pn) in body.points.iter().enumerate() {
                match find_point(pn) {
                    None => p.push(
                        format!("bodies[{i}].points[{k}]"),
                        format!("no point named \"{pn}\"; points are {}", point_names()),
                    ),
                    Some(f) if members.contains(&f) => p.push(
                        format!("bodies[{i}].points[{k}]"),
                        format!("point \"{pn}\" is already in this body"),
                    ),
                    Some(f) => members.push(f),
                }
            }
            if members.len() != body.points.len() {
                continue;
            }
            if members.iter().filter(|&&m| d.points[m].fixed).count() > 1 {
                p.push(
                    at("points"),
                    "two fixed points hold the body still: the ground is implicit, leave it out or free all but one point",
                );
                continue;
            }
            let (f, t) = (members[0], members[1]);
            let length = match body.length {
                Some(l) => l,
                None => described_length(&mut p, at("length"), f, t),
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
        let mut dofs = Vec::new();
        let mut initial_angles = Vec::new();
        let mut initial_velocities = Vec::new();
        for (i, dof) in d.dofs.iter().enumerate() {
            Ranged::Velocity.check(&mut p, format!("dofs[{i}].velocity"), dof.velocity);
            Ranged::Torque.check(&mut p, format!("dofs[{i}].torque"), dof.torque);
            Ranged::Damping.check(&mut p, format!("dofs[{i}].damping"), dof.damping);
            if let Some(a) = dof.angle {
                Ranged::Angle.check(&mut p, format!("dofs[{i}].angle"), a);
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
                        unknown_element(d, &dof.bar, &element_names()),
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
                        format!("bar \"{}\" is not hinged at a fixed point (exactly one end must be fixed)", dof.bar)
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
        let constraints = d.bars.len() + d.bodies.len() + 2 * rigid.len() + d.dofs.len();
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
        p.into_result(())?;
        let g = dofs.len();
        let n = 2 * moving + g;
        let mut mass = DMatrix::zeros(n, n);
        let mut gravity_force = DVector::zeros(n);
        for b in &bars {
            add_body_mass(b, d.gravity, &mut mass, &mut gravity_force);
        }
        let mut initial_guess = Vec::with_capacity(n);
        for pt in d.points.iter().filter(|x| !x.fixed) {
            initial_guess.extend([pt.x, pt.y]);
        }
        initial_guess.extend(&initial_angles);
        Ok(Linkage {
            description: d.clone(),
            points,
            bars,
            rigid,
            dofs,
            gravity: d.gravity,
            moving,
            mass_rows: SparseRows::from_dense(&mass),
            mass,
            gravity_force,
            initial_angles,
            initial_velocities,
            initial_guess,
        })
    }

    /// Number of coordinates n.
    pub fn n(&self) -> usize {
        2 * self.moving + self.dofs.len()
    }

    /// Number of degrees of freedom g.
    pub fn g(&self) -> usize {
        self.dofs.len()
    }

    /// Number of dependent coordinates (= constraints), 2K.
    pub fn n_dependent(&self) -> usize {
        2 * self.moving
    }

    /// The first constraint row of the DOFs: after one distance row per
    /// bar and body and two rows per rigid point.
    pub fn dof_rows(&self) -> usize {
        self.bars.len() + 2 * self.rigid.len()
    }

    /// The description field whose constraint is row `row` of `Phi`
    /// (`bars[1]`, `bodies[0]`, `dofs[0]`), to name it in an error.
    pub fn constraint_field(&self, row: usize) -> String {
        let nb = self.description.bars.len();
        if row < nb {
            return format!("bars[{row}]");
        }
        if row < self.bars.len() {
            return format!("bodies[{}]", row - nb);
        }
        if row < self.dof_rows() {
            // Rigid points are stored body by body.
            let mut k = (row - self.bars.len()) / 2;
            for (j, b) in self.bars[nb..].iter().enumerate() {
                let extra = b.members.len() - 2;
                if k < extra {
                    return format!("bodies[{j}].points[{}]", k + 2);
                }
                k -= extra;
            }
        }
        format!("dofs[{}]", row.saturating_sub(self.dof_rows()))
    }

    /// A label per coordinate of `q`: `P1.x`, `P1.y`, ..., `crank.angle`.
    pub fn coordinate_labels(&self) -> Vec<String> {
        let moving = self.description.points.iter().filter(|p| !p.fixed);
        let mut out: Vec<String> = moving
            .flat_map(|p| [format!("{}.x", p.name), format!("{}.y", p.name)])
            .collect();
        out.extend(
            self.dofs
                .iter()
                .map(|dof| format!("{}.angle", self.bars[dof.bar].name)),
        );
        out
    }

    /// Index of bar `name`.
    pub fn bar_index(&self, name: &str) -> Option<usize> {
        self.bars.iter().position(|b| b.name == name)
    }

    /// The message for a bar or body `name` that `self` lacks.
    pub fn unknown_bar(&self, name: &str) -> String {
        unknown_element(&self.description, name, &self.bar_names())
    }

    /// The names of the bars and bodies, comma-separated (for error
    /// messages).
    pub fn bar_names(&self) -> String {
        self.bars
            .iter()
            .map(|b| b.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The constant mass matrix `M` (n x n) in natural coordinates; the
    /// DOF angles carry no mass (their rows and columns are zero).
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// `M` by rows of its non-zeros.
    pub fn mass_rows(&self) -> &SparseRows {
        &self.mass_rows
    }

    /// Mechanical energy: kinetic `qd^T M qd / 2` plus the gravity potential
    /// `-Q_g . q` (J).
    pub fn energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let n = self.n();
        let mut kinetic = 0.0;
        for i in 0..n {
            for j in 0..n {
                kinetic += 0.5 * qd[i] * self.mass[(i, j)] * qd[j];
            }
        }
        let potential: f64 = (0..n).map(|i| -self.gravity_force[i] * q[i]).sum();
        kinetic + potential
    }
}

/// "no bar named ..." (or "no bar or body named ..." once `d` has bodies),
/// listing `names`.
fn unknown_element(d: &LinkageDescription, name: &str, names: &str) -> String {
    if d.bodies.is_empty() {
        format!("no bar named \"{name}\"; bars are {names}")
    } else {
        format!("no bar or body named \"{name}\"; they are {names}")
    }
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

/// Adds a bar's or body's constant mass matrix and gravity force on its two
/// basic points `i = from`, `j = to` (docs/ALGORITHMS.md, "Rigid bodies").
/// With `a = along / L`, `b = across / L` of the centre and `I_i` the
/// moment of inertia about `i`:
///
/// `M_ii = (m - 2 m a + I_i / L^2) I`, `M_jj = (I_i / L^2) I`,
/// `M_ij = (m a - I_i / L^2) I + m b J`, `J` the rotation by +90 degrees;
/// `Q_i = m ((1 - a) g + b J g)`, `Q_j = m (a g - b J g)`.
///
/// A slender bar keeps the exact `m/3`, `m/6` and `m g / 2`.
fn add_body_mass(b: &Bar, gravity: [f64; 2], mass: &mut DMatrix<f64>, force: &mut DVector<f64>) {
    let ends = [b.from, b.to];
    let m = b.mass;
    // The 2 x 2 blocks [[s, -t], [t, s]] = s I + t J: (s, t) per pair.
    let (blocks, weights) = if b.slender {
        (
            [
                [m / 3.0, 0.0],
                [m / 6.0, 0.0],
                [m / 6.0, 0.0],
                [m / 3.0, 0.0],
            ],
            [[0.5, 0.0], [0.5, 0.0]],
        )
    } else {
        let l2 = b.length * b.length;
        let (a, c) = (b.centre[0] / b.length, b.centre[1] / b.length);
        let about_i = (b.inertia + m * (b.centre[0].powi(2) + b.centre[1].powi(2))) / l2;
        (
            [
                [m - 2.0 * m * a + about_i, 0.0],
                [m * a - about_i, m * c],
                [m * a - about_i, -m * c],
                [about_i, 0.0],
            ],
            // Q_i = m ((1 - a) g + b J g), Q_j = m (a g - b J g).
            [[1.0 - a, c], [a, -c]],
        )
    };
    for (ka, ea) in ends.iter().enumerate() {
        let PointRef::Moving(ia) = *ea else { continue };
        let [s, t] = weights[ka];
        // J g = (-g_y, g_x).
        force[ia] += m * (s * gravity[0] - t * gravity[1]);
        force[ia + 1] += m * (s * gravity[1] + t * gravity[0]);
        for (kb, eb) in ends.iter().enumerate() {
            let PointRef::Moving(ib) = *eb else { continue };
            let [s, t] = blocks[2 * ka + kb];
            mass[(ia, ib)] += s;
            mass[(ia + 1, ib + 1)] += s;
            mass[(ia, ib + 1)] -= t;
            mass[(ia + 1, ib)] += t;
        }
    }
}
