//! The four levels at which an estimate is judged (docs/ALGORITHMS.md,
//! "Evaluation"): position, velocity, acceleration and force of every DOF.
//! This table is the one home of their keys, labels and units: the CLI
//! tables, the study tables, the exports and the page (wasm
//! `presets().levels`) read it.

use crate::experiment::result::Rmse;
use serde::Serialize;

/// One level of the evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Level {
    Position,
    Velocity,
    Acceleration,
    Force,
}

impl Level {
    /// Every level, in the order of the tables.
    pub const ALL: [Level; 4] = [
        Level::Position,
        Level::Velocity,
        Level::Acceleration,
        Level::Force,
    ];

    /// The key of the level in JSON results and URLs (`rmse.position`).
    pub fn key(self) -> &'static str {
        match self {
            Level::Position => "position",
            Level::Velocity => "velocity",
            Level::Acceleration => "acceleration",
            Level::Force => "force",
        }
    }

    /// The label of the level as a heading (`Position`).
    pub fn label(self) -> &'static str {
        match self {
            Level::Position => "Position",
            Level::Velocity => "Velocity",
            Level::Acceleration => "Acceleration",
            Level::Force => "Force",
        }
    }

    /// The unit of an RMSE at this level for a rotational DOF (the DOFs of
    /// every linkage are crank angles).
    pub fn unit(self) -> &'static str {
        match self {
            Level::Position => "rad",
            Level::Velocity => "rad/s",
            Level::Acceleration => "rad/s²",
            Level::Force => "N m",
        }
    }
}

/// A record with one vector per level (an RMSE, its statistics over seeds).
pub trait PerLevel<T> {
    fn level(&self, level: Level) -> &[T];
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

/// A level as the page and the npm package receive it.
#[derive(Debug, Clone, Serialize)]
pub struct LevelInfo {
    pub key: &'static str,
    pub label: &'static str,
    pub unit: &'static str,
}

/// The levels table for a front end.
pub fn level_infos() -> Vec<LevelInfo> {
    Level::ALL
        .iter()
        .map(|&l| LevelInfo {
            key: l.key(),
            label: l.label(),
            unit: l.unit(),
        })
        .collect()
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
