//! Encoders, gyroscopes, accelerometers, inclinometers, markers and angular
//! accelerometers (docs/ALGORITHMS.md, "Sensors"): the measurement
//! `h(q, qd, qdd)` and its Jacobian with respect to the filter state
//! `[z, zd, zdd]`.
//!
//! A sensor sits on a body, today a two-point bar: its place is given in
//! the body's frame (`distance` along the bar from its `from` point,
//! `offsetAcross` normal to it), so a rigid body of more points only has to
//! supply the frame.

use crate::error::{Problems, Result};
use crate::model::linkage::{Dynamics, Linkage, MotionState, PointRef};
use nalgebra::DMatrix;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Noise standard deviations of the paper's sensors (Table 3).
pub const ENCODER_STD: f64 = 1.745e-2;
/// rad/s
pub const GYROSCOPE_STD: f64 = 9.839e-4;
/// m/s^2
pub const ACCELEROMETER_STD: f64 = 5.638e-2;
/// rad: the paper's encoder (about 1 degree), so that an inclinometer set
/// compares with the paper's encoder set (docs/ALGORITHMS.md, "Sensors").
pub const INCLINOMETER_STD: f64 = ENCODER_STD;
/// m: a camera that resolves a thousandth of its field, the four-bar's
/// 10 m (about the paper's encoder at the crank's 2 m tip, 3.5 cm).
pub const MARKER_STD: f64 = 1e-2;
/// m/s: a linear encoder's velocity output, or a camera's marker tracked
/// over its frames, to a centimetre per second.
pub const MARKER_VELOCITY_STD: f64 = 1e-2;
/// rad/s^2: two of the paper's accelerometers 1 m apart, normal to the
/// bar, their difference over the baseline: `sqrt(2) ACCELEROMETER_STD`.
pub const ANGULAR_ACCELEROMETER_STD: f64 = 7.973e-2;

/// At most this many sensors (readings) per scenario: the observer factors
/// an `m x m` innovation covariance every reading.
pub const MAX_SENSORS: usize = 64;
/// Largest noise standard deviation (in the reading's unit).
pub const MAX_STD: f64 = 1e6;
/// Largest |axisAngle| of an accelerometer (rad).
pub const MAX_AXIS_ANGLE: f64 = 1e3;
/// Largest |offsetAcross| of a sensor off its bar's line (m).
pub const MAX_OFFSET: f64 = 1e3;
/// How close (rad) the true angle of an inclinometer on a bar that is not
/// a DOF's may come to its branch cut, `theta0 +- pi`, before the readings
/// are refused (`SensorSet::near_branch_cut`): an estimate that far off
/// has diverged anyway, and one nearer could read the other branch.
pub const BRANCH_MARGIN: f64 = 0.5;

/// The `kind` of each [`SensorSpec`] variant, in their order (the scenario
/// parser checks it as it reads it: `SensorEntry` in
/// `experiment/scenario/forms.rs`).
pub const SENSOR_KINDS: [&str; 7] = [
    "encoder",
    "gyroscope",
    "accelerometer",
    "inclinometer",
    "marker",
    "markerVelocity",
    "angularAccelerometer",
];

/// A coordinate axis of the plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "camelCase")]
pub enum Axis {
    X,
    Y,
}

impl Axis {
    fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
        }
    }
}

/// One sensor as a user describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(
    tag = "kind",
    rename_all = "camelCase",
    rename_all_fields = "camelCase",
    deny_unknown_fields
)]
pub enum SensorSpec {
    /// The angle of DOF `dof` (0-based), rad.
    Encoder {
        dof: usize,
        /// Noise standard deviation (rad).
        #[serde(default = "encoder_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The angular velocity of a bar, rad/s.
    Gyroscope {
        bar: String,
        /// Noise standard deviation (rad/s).
        #[serde(default = "gyroscope_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The specific force (or, with `gravity: false`, the acceleration)
    /// along an axis at `distance` (m) from the bar's `from` point along
    /// the bar and `offsetAcross` (m) normal to it (+90 degrees from the
    /// bar's direction), the axis at `axisAngle` (rad) from the bar
    /// direction (0: along the bar, pi/2: normal to it), m/s^2.
    Accelerometer {
        bar: String,
        /// At most the bar's length.
        #[schemars(range(min = 0.0))]
        distance: f64,
        /// Normal to the bar, +90 degrees from its direction (m); default 0.
        #[serde(default, skip_serializing_if = "is_zero")]
        #[schemars(range(min = -MAX_OFFSET, max = MAX_OFFSET))]
        offset_across: f64,
        #[schemars(range(min = -MAX_AXIS_ANGLE, max = MAX_AXIS_ANGLE))]
        axis_angle: f64,
        /// true (default): the specific force, which reads `-g` at rest;
        /// false: the kinematic acceleration only.
        #[serde(default = "yes", skip_serializing_if = "is_true")]
        gravity: bool,
        /// Noise standard deviation (m/s^2).
        #[serde(default = "accelerometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The absolute angle of a bar's direction (from `from` to `to`, rad
    /// from +x), on the branch continuous with the motion
    /// (docs/ALGORITHMS.md, "Sensors").
    Inclinometer {
        bar: String,
        /// Noise standard deviation (rad).
        #[serde(default = "inclinometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The `axis` coordinate (m) of a point: a linkage point (`point`) or
    /// a point of a bar (`bar`, `distance` along it from its `from` point,
    /// `offsetAcross` normal to it).
    Marker {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bar: Option<String>,
        /// With `bar`: along it from its `from` point (m), default 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = 0.0))]
        distance: Option<f64>,
        /// With `bar`: normal to it, +90 degrees from its direction (m),
        /// default 0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = -MAX_OFFSET, max = MAX_OFFSET))]
        offset_across: Option<f64>,
        axis: Axis,
        /// Noise standard deviation (m).
        #[serde(default = "marker_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The `axis` velocity (m/s) of a point, placed as a marker's.
    MarkerVelocity {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        point: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        bar: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = 0.0))]
        distance: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schemars(range(min = -MAX_OFFSET, max = MAX_OFFSET))]
        offset_across: Option<f64>,
        axis: Axis,
        /// Noise standard deviation (m/s).
        #[serde(default = "marker_velocity_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
    /// The angular acceleration of a bar, rad/s^2.
    AngularAccelerometer {
        bar: String,
        /// Noise standard deviation (rad/s^2).
        #[serde(default = "angular_accelerometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
fn is_true(v: &bool) -> bool {
    *v
}
fn yes() -> bool {
    true
}
fn inclinometer_std() -> f64 {
    INCLINOMETER_STD
}
fn marker_std() -> f64 {
    MARKER_STD
}
fn marker_velocity_std() -> f64 {
    MARKER_VELOCITY_STD
}
fn angular_accelerometer_std() -> f64 {
    ANGULAR_ACCELEROMETER_STD
}

fn encoder_std() -> f64 {
    ENCODER_STD
}
fn gyroscope_std() -> f64 {
    GYROSCOPE_STD
}
fn accelerometer_std() -> f64 {
    ACCELEROMETER_STD
}

impl SensorSpec {
    pub fn std(&self) -> f64 {
        match self {
            SensorSpec::Encoder { std, .. }
            | SensorSpec::Gyroscope { std, .. }
            | SensorSpec::Accelerometer { std, .. }
            | SensorSpec::Inclinometer { std, .. }
            | SensorSpec::Marker { std, .. }
            | SensorSpec::MarkerVelocity { std, .. }
            | SensorSpec::AngularAccelerometer { std, .. } => *std,
        }
    }

    /// The unit of the reading.
    pub fn unit(&self) -> &'static str {
        match self {
            SensorSpec::Encoder { .. } | SensorSpec::Inclinometer { .. } => "rad",
            SensorSpec::Gyroscope { .. } => "rad/s",
            SensorSpec::Accelerometer { .. } => "m/s^2",
            SensorSpec::Marker { .. } => "m",
            SensorSpec::MarkerVelocity { .. } => "m/s",
            SensorSpec::AngularAccelerometer { .. } => "rad/s^2",
        }
    }

    /// The kind (the JSON `kind`, one of [`SENSOR_KINDS`]).
    pub fn kind(&self) -> &'static str {
        match self {
            SensorSpec::Encoder { .. } => "encoder",
            SensorSpec::Gyroscope { .. } => "gyroscope",
            SensorSpec::Accelerometer { .. } => "accelerometer",
            SensorSpec::Inclinometer { .. } => "inclinometer",
            SensorSpec::Marker { .. } => "marker",
            SensorSpec::MarkerVelocity { .. } => "markerVelocity",
            SensorSpec::AngularAccelerometer { .. } => "angularAccelerometer",
        }
    }

    /// The highest time derivative of the coordinates the reading depends
    /// on: 0 (positions), 1 (velocities), 2 (accelerations).
    pub fn derivative_order(&self) -> usize {
        match self {
            SensorSpec::Encoder { .. }
            | SensorSpec::Inclinometer { .. }
            | SensorSpec::Marker { .. } => 0,
            SensorSpec::Gyroscope { .. } | SensorSpec::MarkerVelocity { .. } => 1,
            SensorSpec::Accelerometer { .. } | SensorSpec::AngularAccelerometer { .. } => 2,
        }
    }
}

/// The paper's named sensor sets (Figure 2), defined for any linkage from
/// its DOF bars ("cranks"): `encoder` (one per DOF), `gyro-crank` (on each
/// crank), `gyro-coupler` (on the bar hinged at each crank's tip),
/// `accelerometers` (normal and longitudinal at each crank's tip).
pub const SET_NAMES: [&str; 4] = ["encoder", "gyro-crank", "gyro-coupler", "accelerometers"];

/// The sensors of the named set `name` on `l`.
pub fn named_set(name: &str, l: &Linkage) -> Result<Vec<SensorSpec>> {
    let d = &l.description;
    let mut out = Vec::new();
    for (k, dof) in l.dofs.iter().enumerate() {
        let crank = &l.bars[dof.bar];
        // The crank runs from its fixed end to its tip.
        let forward = d.points[crank.members[0]].fixed;
        let tip = crank.members[usize::from(forward)];
        match name {
            "encoder" => out.push(SensorSpec::Encoder {
                dof: k,
                std: ENCODER_STD,
            }),
            "gyro-crank" => out.push(SensorSpec::Gyroscope {
                bar: crank.name.clone(),
                std: GYROSCOPE_STD,
            }),
            "gyro-coupler" => {
                let coupler = l
                    .bars
                    .iter()
                    .find(|b| b.name != crank.name && b.members.contains(&tip));
                let Some(coupler) = coupler else {
                    return Err(crate::Error::field(
                        "sensors",
                        format!("no bar is hinged at the tip of \"{}\"", crank.name),
                    ));
                };
                out.push(SensorSpec::Gyroscope {
                    bar: coupler.name.clone(),
                    std: GYROSCOPE_STD,
                });
            }
            "accelerometers" => {
                let length = crank.length;
                // At the tip, whichever way the bar was described.
                let (distance, flip) = if forward {
                    (length, 0.0)
                } else {
                    (0.0, std::f64::consts::PI)
                };
                for axis in [FRAC_PI_2, 0.0] {
                    out.push(SensorSpec::Accelerometer {
                        bar: crank.name.clone(),
                        distance,
                        offset_across: 0.0,
                        axis_angle: axis + flip,
                        gravity: true,
                        std: ACCELEROMETER_STD,
                    });
                }
            }
            _ => {
                return Err(crate::Error::field(
                    "sensors",
                    format!(
                        "unknown sensor set \"{name}\"; sets are {}",
                        SET_NAMES.join(", ")
                    ),
                ))
            }
        }
    }
    Ok(out)
}

/// Which branch of `atan2` an inclinometer reads.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Branch {
    /// On a DOF's bar: the branch of the DOF's angle `q[coord]` plus
    /// `offset` (0, or pi when the bar runs from its moving end to its
    /// pivot): the reading follows the DOF through any number of turns.
    Dof { coord: usize, offset: f64 },
    /// On another bar: `(theta0 - pi, theta0 + pi]`, `theta0` the bar's
    /// angle between its described points (the assembly's initial guess).
    Fixed { theta0: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Encoder {
        coord: usize,
    },
    Gyroscope {
        from: PointRef,
        to: PointRef,
    },
    Accelerometer {
        from: PointRef,
        to: PointRef,
        distance: f64,
        across: f64,
        cos: f64,
        sin: f64,
        gravity: bool,
    },
    Inclinometer {
        from: PointRef,
        to: PointRef,
        branch: Branch,
    },
    /// The point `from + along d + across perp(d)`, `d = to - from`,
    /// `perp` the +90 degree rotation: a constant combination of two
    /// points, as natural coordinates place any point of a rigid body
    /// (`from == to`, `along = across = 0` for a linkage point).
    Marker {
        from: PointRef,
        to: PointRef,
        along: f64,
        across: f64,
        axis: usize,
        velocity: bool,
    },
    AngularAccelerometer {
        from: PointRef,
        to: PointRef,
    },
}

/// `x` wrapped into `[-pi, pi]`.
#[inline]
fn wrap(x: f64) -> f64 {
    x - TAU * libm::round(x / TAU)
}

/// Validated sensors on one linkage, with the nominal gravity the
/// accelerometer model uses (also inside the observer).
#[derive(Debug, Clone)]
pub struct SensorSet {
    kinds: Vec<Kind>,
    pub specs: Vec<SensorSpec>,
    /// Standard deviations of the reading noise.
    pub stds: Vec<f64>,
    pub gravity: [f64; 2],
}

/// Where a marker is, as its spec gives it.
struct Place<'a> {
    point: &'a Option<String>,
    bar: &'a Option<String>,
    distance: &'a Option<f64>,
    across: &'a Option<f64>,
}

impl SensorSet {
    /// Validates `specs` against `l` (paths `sensors[i].field`).
    pub fn new(specs: &[SensorSpec], l: &Linkage, gravity: [f64; 2]) -> Result<Self> {
        Self::build(specs, l, gravity, true)
    }

    /// The sensors `specs`, validated on the real mechanism, on the model
    /// `l` of it: an accelerometer or a marker keeps its distance from the
    /// bar's `from` point even where the model's bar is shorter (a length
    /// error).
    pub fn on_model(specs: &[SensorSpec], l: &Linkage, gravity: [f64; 2]) -> Result<Self> {
        Self::build(specs, l, gravity, false)
    }

    fn build(specs: &[SensorSpec], l: &Linkage, gravity: [f64; 2], on_bar: bool) -> Result<Self> {
        let mut p = Problems::default();
        if specs.is_empty() {
            p.push("sensors", "at least one sensor is needed");
        }
        if specs.len() > MAX_SENSORS {
            p.push(
                "sensors",
                format!(
                    "at most {MAX_SENSORS} sensors are supported (got {})",
                    specs.len()
                ),
            );
            return Err(crate::Error::Invalid(p.0));
        }
        let mut kinds = Vec::new();
        let nd = l.n_dependent();
        let bar_at = |bar: &str, i: usize, p: &mut Problems| match l.bar_index(bar) {
            Some(b) => Some(b),
            None => {
                p.push(format!("sensors[{i}].bar"), l.unknown_bar(bar));
                None
            }
        };
        let ends = |bar: &str, i: usize, p: &mut Problems| {
            bar_at(bar, i, p).map(|b| (l.bars[b].from, l.bars[b].to, l.bars[b].length))
        };
        // A distance along a bar: from its `from` point to its other end.
        let along = |distance: f64, length: f64, i: usize, p: &mut Problems| {
            let ahead = distance.is_finite() && distance >= 0.0;
            if !ahead || (on_bar && distance > length * (1.0 + 1e-12)) {
                p.push(
                    format!("sensors[{i}].distance"),
                    format!(
                        "must be on the bar, between 0 and {length} m (got {})",
                        crate::error::show(distance)
                    ),
                );
            }
        };
        let place = |at: Place,
                     i: usize,
                     p: &mut Problems|
         -> Option<(PointRef, PointRef, f64, f64)> {
            match (at.point, at.bar) {
                (Some(_), Some(_)) => {
                    p.push(
                        format!("sensors[{i}].point"),
                        "give either a point or a bar (a point of a bar), not both",
                    );
                    None
                }
                (None, None) => {
                    p.push(
                        format!("sensors[{i}].point"),
                        "missing: the name of a point, or a bar (with distance and offsetAcross)",
                    );
                    None
                }
                (Some(name), None) => {
                    for (field, given) in [("distance", at.distance), ("offsetAcross", at.across)] {
                        if given.is_some() {
                            p.push(
                                format!("sensors[{i}].{field}"),
                                "only with a bar: a linkage point has no offset",
                            );
                        }
                    }
                    let found = l.description.points.iter().position(|q| &q.name == name);
                    match found {
                        Some(k) => Some((l.points[k], l.points[k], 0.0, 0.0)),
                        None => {
                            let names: Vec<&str> = l
                                .description
                                .points
                                .iter()
                                .map(|q| q.name.as_str())
                                .collect();
                            p.push(
                                format!("sensors[{i}].point"),
                                format!(
                                    "no point named \"{name}\"; points are {}",
                                    names.join(", ")
                                ),
                            );
                            None
                        }
                    }
                }
                (None, Some(bar)) => {
                    let (distance, across) = (at.distance.unwrap_or(0.0), at.across.unwrap_or(0.0));
                    p.magnitude_at_most(format!("sensors[{i}].offsetAcross"), across, MAX_OFFSET);
                    let (from, to, length) = ends(bar, i, p)?;
                    along(distance, length, i, p);
                    // The bar's own length: |d| = length on the constraints.
                    Some((from, to, distance / length, across / length))
                }
            }
        };
        for (i, s) in specs.iter().enumerate() {
            p.positive_at_most(format!("sensors[{i}].std"), s.std(), MAX_STD);
            match s {
                SensorSpec::Encoder { dof, .. } => {
                    if *dof >= l.g() {
                        p.push(
                            format!("sensors[{i}].dof"),
                            format!("no DOF {dof}; the linkage has {} (0-based)", l.g()),
                        );
                    } else {
                        kinds.push(Kind::Encoder { coord: nd + dof });
                    }
                }
                SensorSpec::Gyroscope { bar, .. } => {
                    if let Some((from, to, _)) = ends(bar, i, &mut p) {
                        kinds.push(Kind::Gyroscope { from, to });
                    }
                }
                SensorSpec::AngularAccelerometer { bar, .. } => {
                    if let Some((from, to, _)) = ends(bar, i, &mut p) {
                        kinds.push(Kind::AngularAccelerometer { from, to });
                    }
                }
                SensorSpec::Inclinometer { bar, .. } => {
                    if let Some(b) = bar_at(bar, i, &mut p) {
                        let (from, to) = (l.bars[b].from, l.bars[b].to);
                        let branch = match l.dofs.iter().position(|d| d.bar == b) {
                            Some(k) => Branch::Dof {
                                coord: nd + k,
                                // The DOF's angle runs from the pivot.
                                offset: if matches!(from, PointRef::Fixed(_)) {
                                    0.0
                                } else {
                                    PI
                                },
                            },
                            None => {
                                let d = diff(to, from, &l.initial_guess, true);
                                Branch::Fixed {
                                    theta0: libm::atan2(d[1], d[0]),
                                }
                            }
                        };
                        kinds.push(Kind::Inclinometer { from, to, branch });
                    }
                }
                SensorSpec::Marker {
                    point,
                    bar,
                    distance,
                    offset_across,
                    axis,
                    ..
                }
                | SensorSpec::MarkerVelocity {
                    point,
                    bar,
                    distance,
                    offset_across,
                    axis,
                    ..
                } => {
                    let at = Place {
                        point,
                        bar,
                        distance,
                        across: offset_across,
                    };
                    if let Some((from, to, along, across)) = place(at, i, &mut p) {
                        kinds.push(Kind::Marker {
                            from,
                            to,
                            along,
                            across,
                            axis: axis.index(),
                            velocity: matches!(s, SensorSpec::MarkerVelocity { .. }),
                        });
                    }
                }
                SensorSpec::Accelerometer {
                    bar,
                    distance,
                    offset_across,
                    axis_angle,
                    gravity,
                    ..
                } => {
                    p.magnitude_at_most(
                        format!("sensors[{i}].axisAngle"),
                        *axis_angle,
                        MAX_AXIS_ANGLE,
                    );
                    p.magnitude_at_most(
                        format!("sensors[{i}].offsetAcross"),
                        *offset_across,
                        MAX_OFFSET,
                    );
                    if let Some((from, to, length)) = ends(bar, i, &mut p) {
                        along(*distance, length, i, &mut p);
                        kinds.push(Kind::Accelerometer {
                            from,
                            to,
                            distance: *distance,
                            across: *offset_across,
                            cos: libm::cos(*axis_angle),
                            sin: libm::sin(*axis_angle),
                            gravity: *gravity,
                        });
                    }
                }
            }
        }
        p.into_result(())?;
        Ok(Self {
            kinds,
            specs: specs.to_vec(),
            stds: specs.iter().map(SensorSpec::std).collect(),
            gravity,
        })
    }

    /// The highest time derivative of the coordinates the readings depend
    /// on: 0 (encoders, inclinometers, markers), 1 (gyroscopes, marker
    /// velocities), 2 (accelerometers, angular accelerometers).
    pub fn derivative_order(&self) -> usize {
        self.specs
            .iter()
            .map(SensorSpec::derivative_order)
            .max()
            .unwrap_or(0)
    }

    /// Number of readings m.
    pub fn len(&self) -> usize {
        self.kinds.len()
    }

    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }

    /// The first inclinometer, on a bar that is not a DOF's, whose angle at
    /// `s` is within [`BRANCH_MARGIN`] of its branch cut `theta0 +- pi`:
    /// its index and the angle from `theta0`. The readings of the ground
    /// truth are refused there (`experiment/simulation.rs` `readings`).
    pub fn near_branch_cut(&self, s: &MotionState) -> Option<(usize, f64)> {
        self.kinds.iter().enumerate().find_map(|(i, k)| match *k {
            Kind::Inclinometer {
                from,
                to,
                branch: Branch::Fixed { theta0 },
            } => {
                let d = diff(to, from, &s.q, true);
                let off = wrap(libm::atan2(d[1], d[0]) - theta0);
                (off.abs() > PI - BRANCH_MARGIN).then_some((i, off))
            }
            _ => None,
        })
    }

    /// Noise-free readings `h(q, qd, qdd)`.
    pub fn measure(&self, s: &MotionState, out: &mut [f64]) {
        for (o, k) in out.iter_mut().zip(&self.kinds) {
            *o = match *k {
                Kind::Encoder { coord } => s.q[coord],
                Kind::Gyroscope { from, to } => {
                    let (d, dd) = (diff(to, from, &s.q, true), diff(to, from, &s.qd, false));
                    cross(d, dd) / dot(d, d)
                }
                Kind::AngularAccelerometer { from, to } => {
                    let (d, ddd) = (diff(to, from, &s.q, true), diff(to, from, &s.qdd, false));
                    cross(d, ddd) / dot(d, d)
                }
                Kind::Inclinometer { from, to, branch } => {
                    let d = diff(to, from, &s.q, true);
                    let reference = match branch {
                        Branch::Dof { coord, offset } => s.q[coord] + offset,
                        Branch::Fixed { theta0 } => theta0,
                    };
                    reference + wrap(libm::atan2(d[1], d[0]) - reference)
                }
                Kind::Marker {
                    from,
                    to,
                    along,
                    across,
                    axis,
                    velocity,
                } => {
                    let (v, position) = if velocity {
                        (&s.qd, false)
                    } else {
                        (&s.q, true)
                    };
                    marker(from, to, along, across, axis, v, position)
                }
                Kind::Accelerometer {
                    from,
                    to,
                    distance,
                    across,
                    cos,
                    sin,
                    gravity,
                } => {
                    let d = diff(to, from, &s.q, true);
                    let (dd, ddd) = (diff(to, from, &s.qd, false), diff(to, from, &s.qdd, false));
                    let len2 = dot(d, d);
                    let len = len2.sqrt();
                    let u = [d[0] / len, d[1] / len];
                    let nrm = [-u[1], u[0]];
                    let omega = cross(d, dd) / len2;
                    let alpha = cross(d, ddd) / len2;
                    let a1 = from.get(&s.qdd, false);
                    let g = if gravity { self.gravity } else { [0.0; 2] };
                    let mut a = [0.0; 2];
                    for c in 0..2 {
                        let mut v = a1[c] + distance * (alpha * nrm[c] - omega * omega * u[c]);
                        // Skipped at 0 so that an accelerometer on the bar's
                        // line reads bit for bit what it read before offsets.
                        if across != 0.0 {
                            v += across * (-alpha * u[c] - omega * omega * nrm[c]);
                        }
                        a[c] = v - g[c];
                    }
                    let axis = [cos * u[0] + sin * nrm[0], cos * u[1] + sin * nrm[1]];
                    dot(a, axis)
                }
            };
        }
    }
}

/// The `axis` coordinate of `from + along d + across perp(d)` in `v`
/// (positions with `position`, else velocities, accelerations or a
/// tangent: fixed points contribute nothing).
#[inline]
fn marker(
    from: PointRef,
    to: PointRef,
    along: f64,
    across: f64,
    axis: usize,
    v: &[f64],
    position: bool,
) -> f64 {
    let (p, d) = (from.get(v, position), diff(to, from, v, position));
    let perp = [-d[1], d[0]];
    p[axis] + along * d[axis] + across * perp[axis]
}

#[inline]
fn diff(to: PointRef, from: PointRef, v: &[f64], position: bool) -> [f64; 2] {
    let (a, b) = (to.get(v, position), from.get(v, position));
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl SensorSet {
    /// The change of the noise-free readings along the tangent `ds` of the
    /// motion `s` (forward-mode derivative of [`SensorSet::measure`]).
    pub fn measure_tangent(&self, s: &MotionState, ds: &MotionState, out: &mut [f64]) {
        for (o, k) in out.iter_mut().zip(&self.kinds) {
            *o = match *k {
                Kind::Encoder { coord } => ds.q[coord],
                Kind::Gyroscope { from, to } => {
                    let (d, dd) = (diff(to, from, &s.q, true), diff(to, from, &s.qd, false));
                    let (t, td) = (diff(to, from, &ds.q, false), diff(to, from, &ds.qd, false));
                    let len2 = dot(d, d);
                    let omega = cross(d, dd) / len2;
                    (cross(t, dd) + cross(d, td) - omega * 2.0 * dot(d, t)) / len2
                }
                Kind::AngularAccelerometer { from, to } => {
                    let (d, ddd) = (diff(to, from, &s.q, true), diff(to, from, &s.qdd, false));
                    let (t, tdd) = (diff(to, from, &ds.q, false), diff(to, from, &ds.qdd, false));
                    let len2 = dot(d, d);
                    let alpha = cross(d, ddd) / len2;
                    (cross(t, ddd) + cross(d, tdd) - alpha * 2.0 * dot(d, t)) / len2
                }
                // The branch is constant where the reading is continuous:
                // the change is atan2's, whatever the reference.
                Kind::Inclinometer { from, to, .. } => {
                    let (d, t) = (diff(to, from, &s.q, true), diff(to, from, &ds.q, false));
                    cross(d, t) / dot(d, d)
                }
                // Linear in the coordinates: the same combination of the
                // tangent's (fixed points do not move).
                Kind::Marker {
                    from,
                    to,
                    along,
                    across,
                    axis,
                    velocity,
                } => {
                    let v = if velocity { &ds.qd } else { &ds.q };
                    marker(from, to, along, across, axis, v, false)
                }
                Kind::Accelerometer {
                    from,
                    to,
                    distance,
                    across,
                    cos,
                    sin,
                    gravity,
                } => {
                    let d = diff(to, from, &s.q, true);
                    let (dd, ddd) = (diff(to, from, &s.qd, false), diff(to, from, &s.qdd, false));
                    let t = diff(to, from, &ds.q, false);
                    let (td, tdd) = (
                        diff(to, from, &ds.qd, false),
                        diff(to, from, &ds.qdd, false),
                    );
                    let len2 = dot(d, d);
                    let dlen2 = 2.0 * dot(d, t);
                    let len = len2.sqrt();
                    let dlen = dlen2 / (2.0 * len);
                    let u = [d[0] / len, d[1] / len];
                    let du = [(t[0] - u[0] * dlen) / len, (t[1] - u[1] * dlen) / len];
                    let (nrm, dnrm) = ([-u[1], u[0]], [-du[1], du[0]]);
                    let omega = cross(d, dd) / len2;
                    let domega = (cross(t, dd) + cross(d, td) - omega * dlen2) / len2;
                    let alpha = cross(d, ddd) / len2;
                    let dalpha = (cross(t, ddd) + cross(d, tdd) - alpha * dlen2) / len2;
                    let a1 = from.get(&s.qdd, false);
                    let da1 = from.get(&ds.qdd, false);
                    let g = if gravity { self.gravity } else { [0.0; 2] };
                    let mut a = [0.0; 2];
                    let mut da = [0.0; 2];
                    for c in 0..2 {
                        let mut v = a1[c] + distance * (alpha * nrm[c] - omega * omega * u[c]);
                        da[c] = da1[c]
                            + distance
                                * (dalpha * nrm[c] + alpha * dnrm[c]
                                    - 2.0 * omega * domega * u[c]
                                    - omega * omega * du[c]);
                        // As in `measure`: nothing added on the bar's line.
                        if across != 0.0 {
                            v += across * (-alpha * u[c] - omega * omega * nrm[c]);
                            da[c] += across
                                * (-dalpha * u[c]
                                    - alpha * du[c]
                                    - 2.0 * omega * domega * nrm[c]
                                    - omega * omega * dnrm[c]);
                        }
                        a[c] = v - g[c];
                    }
                    let axis = [cos * u[0] + sin * nrm[0], cos * u[1] + sin * nrm[1]];
                    let daxis = [cos * du[0] + sin * dnrm[0], cos * du[1] + sin * dnrm[1]];
                    dot(da, axis) + dot(a, daxis)
                }
            };
        }
    }
}

/// Workspace for the measurement Jacobian `H = dh/d[z, zd, zdd]` (m x 3g).
#[derive(Debug, Clone)]
pub struct MeasurementJacobian {
    r0: DMatrix<f64>,
    tangent: MotionState,
    column: Vec<f64>,
    unit: Vec<f64>,
    zeros: Vec<f64>,
}

impl MeasurementJacobian {
    pub fn new(l: &Linkage, m: usize) -> Self {
        Self {
            r0: DMatrix::zeros(l.n(), l.g()),
            tangent: MotionState::zeros(l.n()),
            column: vec![0.0; m],
            unit: vec![0.0; l.g()],
            zeros: vec![0.0; l.g()],
        }
    }

    /// `R` at the state of the last [`MeasurementJacobian::compute`].
    pub fn r(&self) -> &DMatrix<f64> {
        &self.r0
    }

    /// `H` at the consistent state `s` (`s.qdd = R zdd + Rdot zd`), exact:
    /// the tangent of the motion along each of `z`, `zd`, `zdd`
    /// ([`Kinematics::tangent`](crate::model::linkage::Kinematics::tangent))
    /// through the derivative of every sensor model. Leaves `dy.r` and
    /// `dy.mbar` at the positions of `s`.
    pub fn compute(
        &mut self,
        sensors: &SensorSet,
        l: &Linkage,
        dy: &mut Dynamics,
        s: &MotionState,
        h: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        let g = l.g();
        // Only the tangent's derivatives the sensors read.
        let order = sensors.derivative_order();
        dy.evaluate(l, &s.q)?;
        self.r0.as_mut_slice().copy_from_slice(dy.r.as_slice());
        for block in 0..3 {
            for j in 0..g {
                self.unit.fill(0.0);
                self.unit[j] = 1.0;
                let (u, z) = (&self.unit, &self.zeros);
                let (dz, dzd, dzdd) = match block {
                    0 => (u, z, z),
                    1 => (z, u, z),
                    _ => (z, z, u),
                };
                dy.kin
                    .tangent_up_to(l, &self.r0, s, dz, dzd, dzdd, order, &mut self.tangent);
                sensors.measure_tangent(s, &self.tangent, &mut self.column);
                for i in 0..sensors.len() {
                    h[(i, block * g + j)] = self.column[i];
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod kinds {
    use super::*;

    /// [`SENSOR_KINDS`] are the variants' tags, as serde writes them.
    #[test]
    fn sensor_kinds_are_the_variants_tags() {
        let one_of_each = [
            SensorSpec::Encoder { dof: 0, std: 1.0 },
            SensorSpec::Gyroscope {
                bar: "b".into(),
                std: 1.0,
            },
            SensorSpec::Accelerometer {
                bar: "b".into(),
                distance: 0.0,
                offset_across: 0.0,
                axis_angle: 0.0,
                gravity: true,
                std: 1.0,
            },
            SensorSpec::Inclinometer {
                bar: "b".into(),
                std: 1.0,
            },
            SensorSpec::Marker {
                point: Some("p".into()),
                bar: None,
                distance: None,
                offset_across: None,
                axis: Axis::X,
                std: 1.0,
            },
            SensorSpec::MarkerVelocity {
                point: Some("p".into()),
                bar: None,
                distance: None,
                offset_across: None,
                axis: Axis::Y,
                std: 1.0,
            },
            SensorSpec::AngularAccelerometer {
                bar: "b".into(),
                std: 1.0,
            },
        ];
        let tags: Vec<String> = one_of_each
            .iter()
            .map(|s| {
                serde_json::to_value(s).unwrap()["kind"]
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect();
        assert_eq!(tags, SENSOR_KINDS);
        let kinds: Vec<&str> = one_of_each.iter().map(SensorSpec::kind).collect();
        assert_eq!(kinds, SENSOR_KINDS);
    }
}
