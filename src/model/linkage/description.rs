//! The serde description of a linkage, as a user writes it (points, bars,
//! bodies, sliders, DOF angles and displacements), with its schema and the valid ranges of its values.
//! `compile/` turns it into a [`Linkage`](super::Linkage).

use crate::error::Problems;
use limits::*;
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

/// A prismatic joint (docs/ALGORITHMS.md, "Sliders"): a moving point that
/// slides along a guide. The guide is either fixed, the line through
/// `through` along `direction`, or moving, the line through the first two
/// points of bar or body `bar` (a slider block on a rotating guide). Give
/// `through` and `direction`, or `bar`. Guides are whole lines: they have
/// no ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct SliderSpec {
    #[schemars(length(min = 1, max = MAX_NAME))]
    pub name: String,
    /// The name of the moving point that slides.
    pub point: String,
    /// A fixed guide: a point of its line (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = -MAX_COORDINATE, max = MAX_COORDINATE)))]
    pub through: Option<[f64; 2]>,
    /// A fixed guide: its direction, any length but zero; a slider DOF's
    /// displacement is positive along it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(inner(range(min = -MAX_COORDINATE, max = MAX_COORDINATE)))]
    pub direction: Option<[f64; 2]>,
    /// A moving guide: the name of a bar or body; the point slides along the
    /// line through its first two points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bar: Option<String>,
    /// Mass of the slider block, a point mass at `point` (kg); default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    #[schemars(range(min = 0.0, max = MAX_MASS))]
    pub mass: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// A degree of freedom: the angle (rad, from +x) of a bar hinged at a fixed
/// point, measured from the fixed end to the moving end; for a body, of the
/// line through its first two points, one of them fixed. Or, with `slider`
/// instead of `bar`, the displacement (m) of a slider on a fixed guide
/// along its direction from the guide's `through` point
/// (docs/ALGORITHMS.md, "Sliders").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct DofSpec {
    /// The name of a bar with exactly one fixed end, or of a body whose
    /// first or second point is fixed (an angle DOF).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub bar: String,
    /// The name of a slider on a fixed guide (a slider DOF), instead of
    /// `bar`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slider: Option<String>,
    /// Initial angle (rad) of an angle DOF; default: the angle of the
    /// initial points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = -MAX_ANGLE, max = MAX_ANGLE))]
    pub angle: Option<f64>,
    /// Initial displacement (m) of a slider DOF; default: that of the
    /// sliding point's initial position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = -MAX_COORDINATE, max = MAX_COORDINATE))]
    pub position: Option<f64>,
    /// Initial velocity (rad/s; m/s for a slider DOF).
    #[serde(default)]
    #[schemars(range(min = -MAX_VELOCITY, max = MAX_VELOCITY))]
    pub velocity: f64,
    /// Viscous damping at this DOF (N m s/rad; N s/m for a slider DOF):
    /// the force `-c * zdot`.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = MAX_DAMPING))]
    pub damping: f64,
    /// Constant torque at this DOF (N m; a force along the guide, N, for a
    /// slider DOF).
    #[serde(default)]
    #[schemars(range(min = -MAX_TORQUE, max = MAX_TORQUE))]
    pub torque: f64,
}

impl DofSpec {
    /// The element the DOF is of: its slider's name, or its bar's.
    pub fn element(&self) -> &str {
        self.slider.as_deref().unwrap_or(&self.bar)
    }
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
    /// Prismatic joints: points sliding along fixed or moving guides.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schemars(length(max = MAX_BARS))]
    pub sliders: Vec<SliderSpec>,
}
