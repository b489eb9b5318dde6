//! Planar linkages of slender bars, rigid bodies and sliders in natural
//! coordinates.
//!
//! A [`LinkageDescription`] is the serde form a user writes (points, bars,
//! bodies, sliders, DOFs); [`Linkage::new`] validates it and compiles it
//! into the coordinate layout the kinematics and dynamics work on:
//!
//! `q = [x1, y1, ..., xK, yK, z1, ..., zg]`
//!
//! the x, y of every moving point followed by one independent coordinate
//! per degree of freedom: a bar's angle or a slider's displacement
//! ([`DofKind`]). Constraints (docs/ALGORITHMS.md, "Rigid bodies" and
//! "Sliders") are one per bar and per body (the constant distance of its
//! first two points), two per further point of a body (its place in the
//! body's frame, linear in `q`), one per slider (its point on its guide)
//! and one per DOF (the angle of its bar, or the displacement along its
//! guide), `2K` in all.
//!
//! `description.rs` holds the serde types, their schema and ranges;
//! `compile/` the compilation, one file per stage (points, bars, bodies,
//! sliders, DOFs, the mass matrix and gravity force); this file the
//! compiled [`Linkage`] and what it answers.

mod compile;
mod description;
mod dynamics;
mod kinematics;
mod predictor;
pub mod presets;

pub use description::{
    limits, BarSpec, BodySpec, DofSpec, LinkageDescription, PointSpec, Ranged, SliderSpec,
};
pub use dynamics::Dynamics;
pub use kinematics::{mul_r, Kinematics, MotionState};

use crate::linalg::SparseRows;
use nalgebra::{DMatrix, DVector};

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

/// The guide of a compiled slider (docs/ALGORITHMS.md, "Sliders").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Guide {
    /// The fixed line through `through` along the unit `direction`: one
    /// linear constraint `n . (P - through) = 0`, `n = J direction`.
    Fixed {
        through: [f64; 2],
        direction: [f64; 2],
    },
    /// The line through a bar's or body's first two points `from`, `to`:
    /// `(P - from) x (to - from) = 0`, quadratic.
    Moving { from: PointRef, to: PointRef },
}

/// A compiled prismatic joint: the moving point `point` (the index of its
/// x in `q`) on `guide`, with a point mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Slider {
    pub name: String,
    pub point: usize,
    pub guide: Guide,
    pub mass: f64,
}

/// What a DOF's independent coordinate is, and so its units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofKind {
    /// The angle of a bar hinged at a fixed point (rad, N m).
    Angle,
    /// The displacement of a slider along its fixed guide (m, N).
    Slider,
}

impl DofKind {
    /// The JSON name of the kind (`presets()`, the run's labels).
    pub fn name(self) -> &'static str {
        match self {
            DofKind::Angle => "angle",
            DofKind::Slider => "slider",
        }
    }

    /// The units of the DOF's position, velocity, acceleration and force.
    pub fn units(self) -> [&'static str; 4] {
        match self {
            DofKind::Angle => ["rad", "rad/s", "rad/s²", "N m"],
            DofKind::Slider => ["m", "m/s", "m/s²", "N"],
        }
    }
}

/// A compiled degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Dof {
    pub kind: DofKind,
    /// The name of its bar, or of its slider.
    pub name: String,
    /// Index of the bar; for a slider DOF, of the first bar or body
    /// through the sliding point (the named sensor sets put sensors on it).
    pub bar: usize,
    /// Position of the fixed end; for a slider DOF, the guide's `through`.
    pub pivot: [f64; 2],
    /// Index of the moving end's x in `q`; for a slider DOF, the sliding
    /// point's.
    pub tip: usize,
    /// The bar's length; 0 for a slider DOF.
    pub length: f64,
    /// A slider DOF's unit guide direction; zero for an angle DOF.
    pub direction: [f64; 2],
    pub damping: f64,
    pub torque: f64,
}

impl Dof {
    /// The place of the tip at the DOF's coordinate `z`: on the circle of
    /// the bar, or on the guide.
    pub fn tip_at(&self, z: f64) -> [f64; 2] {
        match self.kind {
            DofKind::Angle => [
                self.pivot[0] + self.length * libm::cos(z),
                self.pivot[1] + self.length * libm::sin(z),
            ],
            DofKind::Slider => [
                self.pivot[0] + z * self.direction[0],
                self.pivot[1] + z * self.direction[1],
            ],
        }
    }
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
    /// The prismatic joints, in description order.
    pub sliders: Vec<Slider>,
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

    /// The first constraint row of the sliders: after one distance row per
    /// bar and body and two rows per rigid point.
    pub fn slider_rows(&self) -> usize {
        self.bars.len() + 2 * self.rigid.len()
    }

    /// The first constraint row of the DOFs: after the sliders' rows, one
    /// each.
    pub fn dof_rows(&self) -> usize {
        self.slider_rows() + self.sliders.len()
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
        if row >= self.slider_rows() && row < self.dof_rows() {
            return format!("sliders[{}]", row - self.slider_rows());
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

    /// A label per coordinate of `q`: `P1.x`, `P1.y`, ..., `crank.angle`
    /// (`piston.displacement` for a slider DOF).
    pub fn coordinate_labels(&self) -> Vec<String> {
        let moving = self.description.points.iter().filter(|p| !p.fixed);
        let mut out: Vec<String> = moving
            .flat_map(|p| [format!("{}.x", p.name), format!("{}.y", p.name)])
            .collect();
        out.extend(self.dofs.iter().map(|dof| match dof.kind {
            DofKind::Angle => format!("{}.angle", dof.name),
            DofKind::Slider => format!("{}.displacement", dof.name),
        }));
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
