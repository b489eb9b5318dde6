//! Planar linkages of uniform slender bars in natural coordinates.
//!
//! A [`LinkageDescription`] is the serde form a user writes (points, bars,
//! DOF angles); [`Linkage::new`] validates it and compiles it into the
//! coordinate layout the kinematics and dynamics work on:
//!
//! `q = [x1, y1, ..., xK, yK, theta1, ..., thetag]`
//!
//! the x, y of every moving point followed by one angle per degree of freedom
//! (the independent coordinates `z`). Constraints are one per bar (constant
//! distance) and one per DOF (the angle of its bar), `2K` in all, so a
//! well-formed linkage has `2K - g` bars.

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

/// A degree of freedom: the angle (rad, from +x) of a bar hinged at a fixed
/// point, measured from the fixed end to the moving end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct DofSpec {
    /// The name of a bar with exactly one fixed end.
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
    /// Bars of a description.
    pub const MAX_BARS: usize = 128;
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

/// A compiled bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    pub name: String,
    pub from: PointRef,
    pub to: PointRef,
    pub mass: f64,
    pub length: f64,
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
    pub bars: Vec<Bar>,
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
            ("dofs", d.dofs.len(), MAX_DOFS),
        ] {
            if len > max {
                p.push(path, format!("at most {max} are supported (got {len})"));
            }
        }
        if d.points.len() > MAX_POINTS || d.bars.len() > MAX_BARS || d.dofs.len() > MAX_DOFS {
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
        let mut bars = Vec::with_capacity(d.bars.len());
        for (i, b) in d.bars.iter().enumerate() {
            name(&mut p, format!("bars[{i}].name"), &b.name);
            if d.bars[..i].iter().any(|o| o.name == b.name) {
                p.push(
                    format!("bars[{i}].name"),
                    format!("duplicate bar name \"{}\"", b.name),
                );
            }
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
                let (pf, pt) = (&d.points[f], &d.points[t]);
                let dist = ((pf.x - pt.x).powi(2) + (pf.y - pt.y).powi(2)).sqrt();
                let length = b.length.unwrap_or(dist);
                if b.length.is_none() && !(dist > 0.0) {
                    p.push(
                        format!("bars[{i}].length"),
                        "the initial points coincide: give the length",
                    );
                } else if b.length.is_none()
                    && dist.is_finite()
                    && !(MIN_LENGTH..=MAX_LENGTH).contains(&dist)
                {
                    p.push(
                        format!("bars[{i}].length"),
                        format!("the initial points are {dist} m apart: bars must be between {MIN_LENGTH} and {MAX_LENGTH} m long"),
                    );
                }
                bars.push(Bar {
                    name: b.name.clone(),
                    from: points[f],
                    to: points[t],
                    mass: b.mass,
                    length,
                });
            }
        }
        let bar_names = || {
            d.bars
                .iter()
                .map(|x| x.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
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
            let Some(bi) = d.bars.iter().position(|b| b.name == dof.bar) else {
                p.push(
                    format!("dofs[{i}].bar"),
                    format!("no bar named \"{}\"; bars are {}", dof.bar, bar_names()),
                );
                continue;
            };
            let b = &d.bars[bi];
            let (Some(f), Some(t)) = (find_point(&b.from), find_point(&b.to)) else {
                continue;
            };
            let (fixed, tip) = match (d.points[f].fixed, d.points[t].fixed) {
                (true, false) => (f, t),
                (false, true) => (t, f),
                _ => {
                    p.push(format!("dofs[{i}].bar"), format!("bar \"{}\" is not hinged at a fixed point (exactly one end must be fixed)", dof.bar));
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
            let length = bars
                .iter()
                .find(|x| x.name == b.name)
                .map_or(1.0, |x| x.length);
            dofs.push(Dof {
                bar: bi,
                pivot: [pf.x, pf.y],
                tip: tip_index,
                length,
                damping: dof.damping,
                torque: dof.torque,
            });
            initial_angles.push(angle);
            initial_velocities.push(dof.velocity);
        }
        if d.bars.len() + d.dofs.len() != 2 * moving && p.is_empty() {
            p.push(
                "bars",
                format!(
                    "{} moving points need {} bars for {} DOF(s) (2 x points - DOFs), found {}: the linkage is {}",
                    moving,
                    (2 * moving).saturating_sub(d.dofs.len()),
                    d.dofs.len(),
                    d.bars.len(),
                    if d.bars.len() + d.dofs.len() < 2 * moving { "under-constrained" } else { "over-constrained" }
                ),
            );
        }
        p.into_result(())?;
        let g = dofs.len();
        let n = 2 * moving + g;
        let mut mass = DMatrix::zeros(n, n);
        let mut gravity_force = DVector::zeros(n);
        for b in &bars {
            // Uniform rod: kinetic energy m/6 (v_i^2 + v_i.v_j + v_j^2).
            let ends = [b.from, b.to];
            for (a, ea) in ends.iter().enumerate() {
                let PointRef::Moving(ia) = *ea else { continue };
                for axis in 0..2 {
                    mass[(ia + axis, ia + axis)] += b.mass / 3.0;
                    gravity_force[ia + axis] += b.mass * d.gravity[axis] / 2.0;
                }
                if let PointRef::Moving(ib) = ends[1 - a] {
                    for axis in 0..2 {
                        mass[(ia + axis, ib + axis)] += b.mass / 6.0;
                    }
                }
            }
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

    /// The names of the bars, comma-separated (for error messages).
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
