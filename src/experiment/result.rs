//! What a run gives back ([`RunResult`]): the labels, one summary per
//! method (RMSE at every level, innovation whiteness, cost) and the
//! histories for plots. The CLI's tables and JSON, the wasm API and the
//! page read these types; `experiment/run.rs` fills them.

use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::scenario::Scenario;
use crate::model::sensors::SensorSpec;
use crate::observers::Method;
use crate::trust::consistency::Averaged;
use crate::trust::lost_track::LostTrack;
use serde::Serialize;

/// Names of the DOFs, sensors and coordinates, for tables and plots.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Labels {
    pub dofs: Vec<String>,
    /// Each DOF's kind, `angle` (rad, N m) or `slider` (m, N)
    /// (`model::linkage::DofKind`); left out of JSON when every DOF is an
    /// angle, so that a reader takes `angle` when it is absent.
    #[serde(default, skip_serializing_if = "every_angle")]
    pub dof_kinds: Vec<String>,
    pub sensors: Vec<String>,
    pub sensor_units: Vec<String>,
    pub coordinates: Vec<String>,
}

/// Whether every kind is an angle (the JSON then leaves the kinds out).
pub fn every_angle(kinds: &[String]) -> bool {
    kinds.iter().all(|k| k == "angle")
}

/// RMSE per DOF over t >= warmup.
///
/// A level the method does not estimate (the force of a filter without
/// force states) is listed in `not_estimated`; its values are NaN here and
/// it is written as the marker [`NOT_ESTIMATED`] in JSON and for
/// JavaScript, never as a number (docs/API.md, "Levels a method does not
/// estimate").
#[derive(Debug, Clone, PartialEq)]
pub struct Rmse {
    /// rad
    pub position: Vec<f64>,
    /// rad/s
    pub velocity: Vec<f64>,
    /// rad/s^2
    pub acceleration: Vec<f64>,
    /// N m (estimated force against the reference force)
    pub force: Vec<f64>,
    /// The levels the method does not estimate.
    pub not_estimated: Vec<Level>,
}

/// What a level the method does not estimate is written as.
pub const NOT_ESTIMATED: &str = "not estimated";

impl Rmse {
    /// Whether the method estimates `level`.
    pub fn estimates(&self, level: Level) -> bool {
        !self.not_estimated.contains(&level)
    }
}

impl PerLevel<f64> for Rmse {
    fn level(&self, level: Level) -> &[f64] {
        match level {
            Level::Position => &self.position,
            Level::Velocity => &self.velocity,
            Level::Acceleration => &self.acceleration,
            Level::Force => &self.force,
        }
    }
}

impl Serialize for Rmse {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Rmse", 4)?;
        for level in Level::ALL {
            if self.estimates(level) {
                st.serialize_field(level.key(), self.level(level))?;
            } else {
                st.serialize_field(level.key(), NOT_ESTIMATED)?;
            }
        }
        st.end()
    }
}

impl<'de> serde::Deserialize<'de> for Rmse {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Value {
            Values(Vec<f64>),
            Marker(String),
        }
        #[derive(serde::Deserialize)]
        struct Fields {
            position: Value,
            velocity: Value,
            acceleration: Value,
            force: Value,
        }
        let f = Fields::deserialize(d)?;
        let g = [&f.position, &f.velocity, &f.acceleration, &f.force]
            .iter()
            .find_map(|v| match v {
                Value::Values(v) => Some(v.len()),
                Value::Marker(_) => None,
            })
            .unwrap_or(0);
        let mut not_estimated = Vec::new();
        let mut take = |level: Level, v: Value| match v {
            Value::Values(v) => Ok(v),
            Value::Marker(m) if m == NOT_ESTIMATED => {
                not_estimated.push(level);
                Ok(vec![f64::NAN; g])
            }
            Value::Marker(m) => Err(serde::de::Error::custom(format!(
                "rmse.{}: expected numbers or \"{NOT_ESTIMATED}\", got \"{m}\"",
                level.key()
            ))),
        };
        Ok(Rmse {
            position: take(Level::Position, f.position)?,
            velocity: take(Level::Velocity, f.velocity)?,
            acceleration: take(Level::Acceleration, f.acceleration)?,
            force: take(Level::Force, f.force)?,
            not_estimated,
        })
    }
}

/// Whiteness of each innovation component over t >= warmup.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Whiteness {
    pub lag1_autocorrelation: Vec<f64>,
    /// Kolmogorov-Smirnov distance of the cumulative periodogram from the
    /// white-noise line.
    pub ks_distance: Vec<f64>,
    /// The 95% band of the KS distance, 1.36 / sqrt(q).
    pub band: Vec<f64>,
    pub samples: usize,
}

/// The summary of one method.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodSummary {
    pub method: Method,
    pub rmse: Rmse,
    pub innovation: Whiteness,
    /// Wall time of the observer loop alone (s).
    pub observer_seconds: f64,
    /// Observer time relative to errorEKF's (when errorEKF ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_ratio: Option<f64>,
    /// The plant noise the method started with, per DOF (the scenario's
    /// `filter.plantNoise` or the preset's value for the method), in the
    /// method's unit (`MethodSpec::plant_noise`).
    #[serde(default)]
    pub plant_noise: Vec<f64>,
    /// What the method leaves of the constraints over the statistics
    /// window, for the methods that enforce them as measurements (SCKF);
    /// absent for the others (their states are on the constraints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraint_residual: Option<ConstraintResidualSummary>,
    /// The smoother's results, when the scenario smooths and the method
    /// has a smoother; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothed: Option<SmoothedSummary>,
    /// The time-averaged NEES and NIS over the statistics window, with
    /// their 95 % bands (docs/ALGORITHMS.md, "Consistency: NEES and NIS").
    #[serde(default)]
    pub consistency: Consistency,
    /// Whether the method lost the mechanism or its covariance does not
    /// match its errors (docs/ALGORITHMS.md, "Lost track").
    #[serde(default)]
    pub flags: Flags,
}

impl MethodSummary {
    /// Whether the method lost track: its figures are not those of a
    /// working observer, and no ranking takes them.
    pub fn lost_track(&self) -> bool {
        self.flags.lost_track.is_some()
    }
}

/// A method's consistency over the statistics window: the NEES of its
/// DOF blocks against the truth (absent without a truth, or for a filter
/// that does not give that covariance) and the NIS of its corrections
/// (absent without one).
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Consistency {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nees: Option<Averaged>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nis: Option<Averaged>,
}

/// The flags of a run's method, each absent when it does not apply.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Flags {
    /// The estimate left the mechanism: the DOF, when, and why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lost_track: Option<LostTrack>,
    /// Why the NEES or the NIS lies outside its band.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inconsistent: Option<String>,
}

/// What the fixed-interval smoother gives of a run: the RMSE of its
/// estimates over the same steps as the filter's, and the wall time of
/// its backward pass.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SmoothedSummary {
    pub rmse: Rmse,
    /// Wall time of the backward pass (s).
    pub seconds: f64,
}

/// The smoothed series of a method at the recorded steps.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SmoothedHistory {
    /// Positions, velocities, accelerations and (where estimated) forces
    /// of the DOFs; no coordinates.
    pub motion: Motion,
    /// Diagonal of the smoothed covariance per state (3g; NaN where the
    /// filter has no state).
    pub covariance: Vec<Vec<f64>>,
}

/// The constraints' residual after each step of a run (t >= warmup):
/// the largest `|Phi(q)|` and `|Phi_q q_dot|` of any constraint at any
/// step, and their RMS over constraints and steps.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ConstraintResidualSummary {
    pub position_max: f64,
    pub position_rms: f64,
    pub velocity_max: f64,
    pub velocity_rms: f64,
}

/// Per-DOF series (one Vec per DOF) at the recorded steps.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Motion {
    pub position: Vec<Vec<f64>>,
    pub velocity: Vec<Vec<f64>>,
    pub acceleration: Vec<Vec<f64>>,
    /// Truth: the reference force; a method: its estimate; model: empty.
    pub force: Vec<Vec<f64>>,
    /// Every coordinate of q (one Vec per coordinate), for drawing.
    pub coordinates: Vec<Vec<f64>>,
}

/// A plotted cumulative periodogram.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Periodogram {
    /// cycles per sample
    pub frequencies: Vec<f64>,
    pub values: Vec<f64>,
    pub band: f64,
    pub ks_distance: f64,
}

/// The histories of one method.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodHistory {
    pub method: Method,
    pub motion: Motion,
    /// Per sensor; NaN at steps without a reading.
    pub innovation: Vec<Vec<f64>>,
    /// Plant-noise variance per DOF.
    pub plant_noise: Vec<Vec<f64>>,
    /// psi per state (3g).
    pub psi: Vec<Vec<f64>>,
    /// Diagonal of P per state (3g).
    pub covariance: Vec<Vec<f64>>,
    /// Per sensor.
    pub periodograms: Vec<Option<Periodogram>>,
    /// The smoother's series, when the method smoothed.
    pub smoothed: Option<SmoothedHistory>,
}

/// Everything recorded, every `stride` steps.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct History {
    pub stride: usize,
    pub time: Vec<f64>,
    pub truth: Motion,
    pub model: Motion,
    pub methods: Vec<MethodHistory>,
}

/// A method that failed during a run: the others' results are kept.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodFailure {
    pub method: Method,
    /// When it failed (s).
    pub time: f64,
    pub reason: String,
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RunResult {
    pub scenario: Scenario,
    pub labels: Labels,
    /// The methods that completed, in the scenario's order.
    pub methods: Vec<MethodSummary>,
    /// The methods that failed (numerically), with when and why.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub failures: Vec<MethodFailure>,
    /// The sensors read (a named set expanded by the core), for drawing.
    #[serde(skip)]
    pub sensors: Vec<SensorSpec>,
    #[serde(skip)]
    pub history: History,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_the_rmse_fields() {
        let rmse = Rmse {
            position: vec![1.0],
            velocity: vec![2.0],
            acceleration: vec![3.0],
            force: vec![4.0],
            not_estimated: vec![],
        };
        let json = serde_json::to_value(&rmse).unwrap();
        for (i, l) in Level::ALL.iter().enumerate() {
            assert_eq!(json[l.key()][0], (i + 1) as f64, "{}", l.key());
            assert_eq!(rmse.level(*l), &[(i + 1) as f64]);
        }
    }
}
