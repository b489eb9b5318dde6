//! Encoders, gyroscopes, accelerometers, inclinometers, markers, angular
//! accelerometers, and on sliders linear encoders and accelerometers along
//! the guide (docs/ALGORITHMS.md, "Sensors"): the measurement
//! `h(q, qd, qdd)` and its Jacobian with respect to the filter state
//! `[z, zd, zdd]`.
//!
//! A sensor sits on a body, today a two-point bar: its place is given in
//! the body's frame (`distance` along the bar from its `from` point,
//! `offsetAcross` normal to it), so a rigid body of more points only has to
//! supply the frame; or on a slider, in its guide's frame.
//!
//! One file per kind holds its default noise, its row of the catalogue
//! (label, unit, derivative order, CEKF's reading time, the editor's
//! fields), its checks, its reading `h`, its tangent and its label;
//! `kind.rs` says what a row holds, `catalogue.rs` lists the rows,
//! `spec.rs` holds the serde form of every kind, and this file dispatches
//! a sensor set to its kinds.

mod accelerometer;
mod angular_accelerometer;
mod catalogue;
mod encoder;
mod gyroscope;
mod inclinometer;
mod jacobian;
mod kind;
mod linear_encoder;
mod marker;
mod marker_velocity;
mod sets;
mod slider_accelerometer;
mod spec;

pub use accelerometer::ACCELEROMETER_STD;
pub use angular_accelerometer::ANGULAR_ACCELEROMETER_STD;
pub use catalogue::{CATALOGUE, SENSOR_KINDS};
pub use encoder::ENCODER_STD;
pub use gyroscope::GYROSCOPE_STD;
pub use inclinometer::{BRANCH_MARGIN, INCLINOMETER_STD};
pub use jacobian::MeasurementJacobian;
pub use kind::{KindRow, SensorField, SensorKind, LITERATURE_READING_TIME};
pub use linear_encoder::LINEAR_ENCODER_STD;
pub use marker::MARKER_STD;
pub use marker_velocity::MARKER_VELOCITY_STD;
pub use sets::{all_set_names, named_set, SET_NAMES, SLIDER_SET_NAMES};
pub use spec::{sensor_label, Axis, SensorSpec};

use crate::error::{Problems, Result};
use crate::model::linkage::{Guide, Linkage, MotionState, PointRef};
use std::f64::consts::TAU;

/// At most this many sensors (readings) per scenario: the observer factors
/// an `m x m` innovation covariance every reading.
pub const MAX_SENSORS: usize = 64;
/// Largest noise standard deviation (in the reading's unit).
pub const MAX_STD: f64 = 1e6;
/// Largest |axisAngle| of an accelerometer (rad).
pub const MAX_AXIS_ANGLE: f64 = 1e3;
/// Largest |offsetAcross| of a sensor off its bar's line (m).
pub const MAX_OFFSET: f64 = 1e3;

/// A sensor checked against its linkage, as its kind's file models it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Model {
    Encoder(encoder::Encoder),
    Gyroscope(gyroscope::Gyroscope),
    Accelerometer(accelerometer::Accelerometer),
    Inclinometer(inclinometer::Inclinometer),
    /// A marker or a marker's velocity (`marker_velocity.rs`).
    Marker(marker::Marker),
    AngularAccelerometer(angular_accelerometer::AngularAccelerometer),
    LinearEncoder(linear_encoder::LinearEncoder),
    SliderAccelerometer(slider_accelerometer::SliderAccelerometer),
}

/// Validated sensors on one linkage, with the nominal gravity the
/// accelerometer model uses (also inside the observer).
#[derive(Debug, Clone)]
pub struct SensorSet {
    models: Vec<Model>,
    pub specs: Vec<SensorSpec>,
    /// Standard deviations of the reading noise.
    pub stds: Vec<f64>,
    pub gravity: [f64; 2],
}

/// Where sensor `i` is checked: the linkage, whether a distance must be on
/// the bar, and the field paths `sensors[i].field`.
struct Site<'a> {
    l: &'a Linkage,
    on_bar: bool,
    i: usize,
}

impl Site<'_> {
    fn path(&self, field: &str) -> String {
        format!("sensors[{}].{field}", self.i)
    }

    fn bar_at(&self, bar: &str, p: &mut Problems) -> Option<usize> {
        let found = self.l.bar_index(bar);
        if found.is_none() {
            p.push(self.path("bar"), self.l.unknown_bar(bar));
        }
        found
    }

    /// The bar's `from` and `to` points and its length.
    fn ends(&self, bar: &str, p: &mut Problems) -> Option<(PointRef, PointRef, f64)> {
        let b = &self.l.bars[self.bar_at(bar, p)?];
        Some((b.from, b.to, b.length))
    }

    /// Slider `name`'s point and guide (field `slider`).
    fn slider(&self, name: &str, p: &mut Problems) -> Option<(PointRef, Guide)> {
        let sliders = &self.l.sliders;
        if let Some(s) = sliders.iter().find(|s| s.name == name) {
            return Some((PointRef::Moving(s.point), s.guide));
        }
        let message = if sliders.is_empty() {
            format!("no slider named \"{name}\": the linkage has no sliders")
        } else {
            let names: Vec<&str> = sliders.iter().map(|s| s.name.as_str()).collect();
            format!(
                "no slider named \"{name}\"; sliders are {}",
                names.join(", ")
            )
        };
        p.push(self.path("slider"), message);
        None
    }

    /// A distance along a bar: from its `from` point to its other end.
    fn along(&self, distance: f64, length: f64, p: &mut Problems) {
        let ahead = distance.is_finite() && distance >= 0.0;
        if !ahead || (self.on_bar && distance > length * (1.0 + 1e-12)) {
            p.push(
                self.path("distance"),
                format!(
                    "must be on the bar, between 0 and {length} m (got {})",
                    crate::error::show(distance)
                ),
            );
        }
    }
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
        let mut models = Vec::new();
        for (i, s) in specs.iter().enumerate() {
            p.positive_at_most(format!("sensors[{i}].std"), s.std(), MAX_STD);
            let at = Site { l, on_bar, i };
            models.extend(Self::model(s, &at, &mut p));
        }
        p.into_result(())?;
        Ok(Self {
            models,
            specs: specs.to_vec(),
            stds: specs.iter().map(SensorSpec::std).collect(),
            gravity,
        })
    }

    /// The model of `s` at `at`, or `None` with its problems in `p`.
    fn model(s: &SensorSpec, at: &Site, p: &mut Problems) -> Option<Model> {
        match s {
            SensorSpec::Encoder { dof, .. } => {
                encoder::Encoder::new(*dof, at, p).map(Model::Encoder)
            }
            SensorSpec::Gyroscope { bar, .. } => {
                gyroscope::Gyroscope::new(bar, at, p).map(Model::Gyroscope)
            }
            SensorSpec::Accelerometer {
                bar,
                distance,
                offset_across,
                axis_angle,
                gravity,
                ..
            } => {
                let place = accelerometer::Mount {
                    bar,
                    distance: *distance,
                    offset_across: *offset_across,
                    axis_angle: *axis_angle,
                    gravity: *gravity,
                };
                accelerometer::Accelerometer::new(&place, at, p).map(Model::Accelerometer)
            }
            SensorSpec::Inclinometer { bar, .. } => {
                inclinometer::Inclinometer::new(bar, at, p).map(Model::Inclinometer)
            }
            SensorSpec::Marker {
                point,
                bar,
                distance,
                offset_across,
                axis,
                ..
            } => {
                let place = marker::place(point, bar, distance, offset_across);
                marker::Marker::new(&place, *axis, false, at, p).map(Model::Marker)
            }
            SensorSpec::MarkerVelocity {
                point,
                bar,
                distance,
                offset_across,
                axis,
                ..
            } => {
                let place = marker::place(point, bar, distance, offset_across);
                marker_velocity::new(&place, *axis, at, p).map(Model::Marker)
            }
            SensorSpec::AngularAccelerometer { bar, .. } => {
                angular_accelerometer::AngularAccelerometer::new(bar, at, p)
                    .map(Model::AngularAccelerometer)
            }
            SensorSpec::LinearEncoder { slider, .. } => {
                linear_encoder::LinearEncoder::new(slider, at, p).map(Model::LinearEncoder)
            }
            SensorSpec::SliderAccelerometer {
                slider, gravity, ..
            } => slider_accelerometer::SliderAccelerometer::new(slider, *gravity, at, p)
                .map(Model::SliderAccelerometer),
        }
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
        self.models.len()
    }

    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }

    /// The first inclinometer, on a bar that is not a DOF's, whose angle at
    /// `s` is within [`BRANCH_MARGIN`] of its branch cut `theta0 +- pi`:
    /// its index and the angle from `theta0`. The readings of the ground
    /// truth are refused there (`experiment/simulation.rs` `readings`).
    pub fn near_branch_cut(&self, s: &MotionState) -> Option<(usize, f64)> {
        self.models.iter().enumerate().find_map(|(i, m)| match m {
            Model::Inclinometer(k) => k.near_branch_cut(s).map(|off| (i, off)),
            _ => None,
        })
    }

    /// Noise-free readings `h(q, qd, qdd)`.
    pub fn measure(&self, s: &MotionState, out: &mut [f64]) {
        for (o, m) in out.iter_mut().zip(&self.models) {
            *o = match m {
                Model::Encoder(k) => k.measure(s),
                Model::Gyroscope(k) => k.measure(s),
                Model::Accelerometer(k) => k.measure(s, self.gravity),
                Model::Inclinometer(k) => k.measure(s),
                Model::Marker(k) => k.measure(s),
                Model::AngularAccelerometer(k) => k.measure(s),
                Model::LinearEncoder(k) => k.measure(s),
                Model::SliderAccelerometer(k) => k.measure(s, self.gravity),
            };
        }
    }

    /// The change of the noise-free readings along the tangent `ds` of the
    /// motion `s` (forward-mode derivative of [`SensorSet::measure`]).
    pub fn measure_tangent(&self, s: &MotionState, ds: &MotionState, out: &mut [f64]) {
        for (o, m) in out.iter_mut().zip(&self.models) {
            *o = match m {
                Model::Encoder(k) => k.tangent(ds),
                Model::Gyroscope(k) => k.tangent(s, ds),
                Model::Accelerometer(k) => k.tangent(s, ds, self.gravity),
                Model::Inclinometer(k) => k.tangent(s, ds),
                Model::Marker(k) => k.tangent(ds),
                Model::AngularAccelerometer(k) => k.tangent(s, ds),
                Model::LinearEncoder(k) => k.tangent(s, ds),
                Model::SliderAccelerometer(k) => k.tangent(s, ds, self.gravity),
            };
        }
    }
}

/// `x` wrapped into `[-pi, pi]`.
#[inline]
fn wrap(x: f64) -> f64 {
    x - TAU * libm::round(x / TAU)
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
