//! The four levels at which an estimate is judged (docs/ALGORITHMS.md,
//! "Evaluation"): position, velocity, acceleration and force of every DOF.
//! This table is the one home of their keys, labels and units: the CLI
//! tables, the study tables, the exports and the page (wasm
//! `presets().levels`) read it.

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
