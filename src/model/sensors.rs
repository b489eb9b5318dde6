//! Encoders, gyroscopes and accelerometers (docs/ALGORITHMS.md, "Sensors"):
//! the measurement `h(q, qd, qdd)` and its Jacobian with respect to the
//! filter state `[z, zd, zdd]`.

use crate::error::{Problems, Result};
use crate::model::linkage::{Dynamics, Linkage, MotionState, PointRef};
use nalgebra::DMatrix;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Noise standard deviations of the paper's sensors (Table 3).
pub const ENCODER_STD: f64 = 1.745e-2;
/// rad/s
pub const GYROSCOPE_STD: f64 = 9.839e-4;
/// m/s^2
pub const ACCELEROMETER_STD: f64 = 5.638e-2;

/// At most this many sensors (readings) per scenario: the observer factors
/// an `m x m` innovation covariance every reading.
pub const MAX_SENSORS: usize = 64;
/// Largest noise standard deviation (in the reading's unit).
pub const MAX_STD: f64 = 1e6;
/// Largest |axisAngle| of an accelerometer (rad).
pub const MAX_AXIS_ANGLE: f64 = 1e3;

/// The `kind` of each [`SensorSpec`] variant, in their order (the scenario
/// parser checks it as it reads it: `SensorEntry` in
/// `experiment/scenario/forms.rs`).
pub const SENSOR_KINDS: [&str; 3] = ["encoder", "gyroscope", "accelerometer"];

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
    /// The specific force along an axis at `distance` (m) from the bar's
    /// `from` point, the axis at `axis_angle` (rad) from the bar direction
    /// (0: along the bar, pi/2: normal to it), m/s^2.
    Accelerometer {
        bar: String,
        /// At most the bar's length.
        #[schemars(range(min = 0.0))]
        distance: f64,
        #[schemars(range(min = -MAX_AXIS_ANGLE, max = MAX_AXIS_ANGLE))]
        axis_angle: f64,
        /// Noise standard deviation (m/s^2).
        #[serde(default = "accelerometer_std")]
        #[schemars(range(max = MAX_STD), extend("exclusiveMinimum" = 0.0))]
        std: f64,
    },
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
            | SensorSpec::Accelerometer { std, .. } => *std,
        }
    }

    /// The unit of the reading.
    pub fn unit(&self) -> &'static str {
        match self {
            SensorSpec::Encoder { .. } => "rad",
            SensorSpec::Gyroscope { .. } => "rad/s",
            SensorSpec::Accelerometer { .. } => "m/s^2",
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
        let crank = &d.bars[dof.bar];
        // The crank runs from its fixed end to its tip.
        let tip = if d.points.iter().any(|p| p.name == crank.from && p.fixed) {
            &crank.to
        } else {
            &crank.from
        };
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
                let coupler = d
                    .bars
                    .iter()
                    .find(|b| b.name != crank.name && (&b.from == tip || &b.to == tip));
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
                let forward = &crank.to == tip;
                let length = l.bars[dof.bar].length;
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
                        axis_angle: axis + flip,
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
        cos: f64,
        sin: f64,
    },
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

impl SensorSet {
    /// Validates `specs` against `l` (paths `sensors[i].field`).
    pub fn new(specs: &[SensorSpec], l: &Linkage, gravity: [f64; 2]) -> Result<Self> {
        Self::build(specs, l, gravity, true)
    }

    /// The sensors `specs`, validated on the real mechanism, on the model
    /// `l` of it: an accelerometer keeps its distance from the bar's `from`
    /// point even where the model's bar is shorter (a length error).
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
        let ends = |bar: &str, i: usize, p: &mut Problems| match l.bar_index(bar) {
            Some(b) => Some((l.bars[b].from, l.bars[b].to, l.bars[b].length)),
            None => {
                p.push(
                    format!("sensors[{i}].bar"),
                    format!("no bar named \"{bar}\"; bars are {}", l.bar_names()),
                );
                None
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
                SensorSpec::Accelerometer {
                    bar,
                    distance,
                    axis_angle,
                    ..
                } => {
                    p.magnitude_at_most(
                        format!("sensors[{i}].axisAngle"),
                        *axis_angle,
                        MAX_AXIS_ANGLE,
                    );
                    if let Some((from, to, length)) = ends(bar, i, &mut p) {
                        let ahead = distance.is_finite() && *distance >= 0.0;
                        if !ahead || (on_bar && *distance > length * (1.0 + 1e-12)) {
                            p.push(
                                format!("sensors[{i}].distance"),
                                format!(
                                    "must be on the bar, between 0 and {length} m (got {})",
                                    crate::error::show(*distance)
                                ),
                            );
                        }
                        kinds.push(Kind::Accelerometer {
                            from,
                            to,
                            distance: *distance,
                            cos: libm::cos(*axis_angle),
                            sin: libm::sin(*axis_angle),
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
    /// on: 0 (encoders only), 1 (gyroscopes), 2 (accelerometers).
    pub fn derivative_order(&self) -> usize {
        self.kinds
            .iter()
            .map(|k| match k {
                Kind::Encoder { .. } => 0,
                Kind::Gyroscope { .. } => 1,
                Kind::Accelerometer { .. } => 2,
            })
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

    /// Noise-free readings `h(q, qd, qdd)`.
    pub fn measure(&self, s: &MotionState, out: &mut [f64]) {
        for (o, k) in out.iter_mut().zip(&self.kinds) {
            *o = match *k {
                Kind::Encoder { coord } => s.q[coord],
                Kind::Gyroscope { from, to } => {
                    let (d, dd) = (diff(to, from, &s.q, true), diff(to, from, &s.qd, false));
                    cross(d, dd) / dot(d, d)
                }
                Kind::Accelerometer {
                    from,
                    to,
                    distance,
                    cos,
                    sin,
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
                    let a = [
                        a1[0] + distance * (alpha * nrm[0] - omega * omega * u[0])
                            - self.gravity[0],
                        a1[1] + distance * (alpha * nrm[1] - omega * omega * u[1])
                            - self.gravity[1],
                    ];
                    let axis = [cos * u[0] + sin * nrm[0], cos * u[1] + sin * nrm[1]];
                    dot(a, axis)
                }
            };
        }
    }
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
                Kind::Accelerometer {
                    from,
                    to,
                    distance,
                    cos,
                    sin,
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
                    let mut a = [0.0; 2];
                    let mut da = [0.0; 2];
                    for c in 0..2 {
                        a[c] = a1[c] + distance * (alpha * nrm[c] - omega * omega * u[c])
                            - self.gravity[c];
                        da[c] = da1[c]
                            + distance
                                * (dalpha * nrm[c] + alpha * dnrm[c]
                                    - 2.0 * omega * domega * u[c]
                                    - omega * omega * du[c]);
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
                axis_angle: 0.0,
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
    }
}
