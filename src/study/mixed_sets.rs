//! Mixed sensor sets: two kinds of sensor in one set, the sets users build
//! beyond the paper's four (docs/RESULTS.md, "The robust rule on mixed
//! sets"). One table, [`MIXED_SETS`]; a set is made of pieces of the paper's
//! named sets (the sensors of one kind at each crank, [`named_set`]) and of
//! one piece of its own (accelerometers on the coupler), each on all DOFs or
//! split between the first DOF and the others.
//!
//! `mbkf robust-eval --print-set NAME --mechanism M` prints a set as the
//! scenario's `sensors` list, so one can be run with `mbkf run`.

use crate::error::{Error, Result};
use crate::model::linkage::{presets, Linkage};
use crate::model::sensors::{named_set, SensorKind, SensorSpec, ACCELEROMETER_STD};
use std::f64::consts::FRAC_PI_2;

/// The sensors of one kind at each crank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Piece {
    /// The crank's angle (the paper's `encoder`).
    Encoder,
    /// A gyroscope on the crank (`gyro-crank`).
    GyroCrank,
    /// A gyroscope on the bar hinged at the crank's tip (`gyro-coupler`).
    GyroCoupler,
    /// Normal and longitudinal accelerometers at the crank's tip
    /// (`accelerometers`).
    AccelerometersCrank,
    /// Normal and longitudinal accelerometers at the middle of the bar
    /// hinged at the crank's tip (the `gyro-coupler` bar).
    AccelerometersCoupler,
}

impl Piece {
    /// The kind of sensor of the piece.
    pub fn kind(self) -> &'static str {
        match self {
            Piece::Encoder => SensorKind::Encoder.name(),
            Piece::GyroCrank | Piece::GyroCoupler => SensorKind::Gyroscope.name(),
            Piece::AccelerometersCrank | Piece::AccelerometersCoupler => {
                SensorKind::Accelerometer.name()
            }
        }
    }
}

/// Which DOFs (cranks) a piece is placed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum At {
    /// Every DOF.
    All,
    /// DOF 0 only.
    First,
    /// Every DOF but the first.
    Others,
}

/// One row of [`MIXED_SETS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixedSet {
    /// The name `robust-eval --sets` takes.
    pub name: &'static str,
    /// Whether the two kinds are on the same bar of each crank.
    pub same_body: bool,
    /// The pieces, in the order of the readings.
    pub pieces: &'static [(Piece, At)],
    /// Fewest DOFs the set needs (a split set needs two).
    pub min_dofs: usize,
    pub description: &'static str,
}

/// Every mixed set. The first six are defined on both presets (every pair
/// of sensor kinds, on the same body and on different bodies); the split
/// sets (`a/b`: `a` at DOF 0, `b` at the others) need two DOFs (five-bar).
pub const MIXED_SETS: &[MixedSet] = &[
    MixedSet {
        name: "encoder+gyro-crank",
        same_body: true,
        pieces: &[(Piece::Encoder, At::All), (Piece::GyroCrank, At::All)],
        min_dofs: 1,
        description: "an encoder and a gyroscope on each crank",
    },
    MixedSet {
        name: "encoder+gyro-coupler",
        same_body: false,
        pieces: &[(Piece::Encoder, At::All), (Piece::GyroCoupler, At::All)],
        min_dofs: 1,
        description: "an encoder on each crank, a gyroscope on the bar at its tip",
    },
    MixedSet {
        name: "encoder+accelerometers",
        same_body: true,
        pieces: &[
            (Piece::Encoder, At::All),
            (Piece::AccelerometersCrank, At::All),
        ],
        min_dofs: 1,
        description:
            "an encoder and two accelerometers (normal, longitudinal) at the tip of each crank",
    },
    MixedSet {
        name: "encoder+accelerometers-coupler",
        same_body: false,
        pieces: &[
            (Piece::Encoder, At::All),
            (Piece::AccelerometersCoupler, At::All),
        ],
        min_dofs: 1,
        description:
            "an encoder on each crank, two accelerometers at the middle of the bar at its tip",
    },
    MixedSet {
        name: "gyro-crank+accelerometers",
        same_body: true,
        pieces: &[
            (Piece::GyroCrank, At::All),
            (Piece::AccelerometersCrank, At::All),
        ],
        min_dofs: 1,
        description: "a gyroscope and two accelerometers at the tip of each crank",
    },
    MixedSet {
        name: "gyro-coupler+accelerometers",
        same_body: false,
        pieces: &[
            (Piece::GyroCoupler, At::All),
            (Piece::AccelerometersCrank, At::All),
        ],
        min_dofs: 1,
        description: "two accelerometers at the tip of each crank, a gyroscope on the bar there",
    },
    MixedSet {
        name: "encoder/gyro-crank",
        same_body: false,
        pieces: &[(Piece::Encoder, At::First), (Piece::GyroCrank, At::Others)],
        min_dofs: 2,
        description: "an encoder on the first crank, a gyroscope on the others",
    },
    MixedSet {
        name: "gyro-crank/encoder",
        same_body: false,
        pieces: &[(Piece::GyroCrank, At::First), (Piece::Encoder, At::Others)],
        min_dofs: 2,
        description: "a gyroscope on the first crank, an encoder on the others",
    },
    MixedSet {
        name: "encoder/accelerometers",
        same_body: false,
        pieces: &[
            (Piece::Encoder, At::First),
            (Piece::AccelerometersCrank, At::Others),
        ],
        min_dofs: 2,
        description: "an encoder on the first crank, accelerometers at the tip of the others",
    },
    MixedSet {
        name: "accelerometers/encoder",
        same_body: false,
        pieces: &[
            (Piece::AccelerometersCrank, At::First),
            (Piece::Encoder, At::Others),
        ],
        min_dofs: 2,
        description: "accelerometers at the tip of the first crank, an encoder on the others",
    },
    MixedSet {
        name: "gyro-crank/accelerometers",
        same_body: false,
        pieces: &[
            (Piece::GyroCrank, At::First),
            (Piece::AccelerometersCrank, At::Others),
        ],
        min_dofs: 2,
        description: "a gyroscope on the first crank, accelerometers at the tip of the others",
    },
    MixedSet {
        name: "accelerometers/gyro-crank",
        same_body: false,
        pieces: &[
            (Piece::AccelerometersCrank, At::First),
            (Piece::GyroCrank, At::Others),
        ],
        min_dofs: 2,
        description: "accelerometers at the tip of the first crank, a gyroscope on the others",
    },
];

/// The row named `name`.
pub fn mixed_set(name: &str) -> Option<&'static MixedSet> {
    MIXED_SETS.iter().find(|s| s.name == name)
}

/// The names of the mixed sets defined on a preset with `dofs` DOFs.
pub fn mixed_set_names(dofs: usize) -> Vec<&'static str> {
    MIXED_SETS
        .iter()
        .filter(|s| dofs >= s.min_dofs)
        .map(|s| s.name)
        .collect()
}

/// The sensors of one piece at DOF `k` of `l`.
fn piece_at(piece: Piece, k: usize, l: &Linkage) -> Result<Vec<SensorSpec>> {
    let per_dof = |name: &str| -> Result<Vec<SensorSpec>> {
        let all = named_set(name, l)?;
        let each = all.len() / l.dofs.len();
        Ok(all[k * each..(k + 1) * each].to_vec())
    };
    Ok(match piece {
        Piece::Encoder => per_dof("encoder")?,
        Piece::GyroCrank => per_dof("gyro-crank")?,
        Piece::GyroCoupler => per_dof("gyro-coupler")?,
        Piece::AccelerometersCrank => per_dof("accelerometers")?,
        Piece::AccelerometersCoupler => {
            let mut out = Vec::new();
            for s in per_dof("gyro-coupler")? {
                let SensorSpec::Gyroscope { bar, .. } = s else {
                    unreachable!("gyro-coupler is made of gyroscopes")
                };
                let b = l
                    .bar_index(&bar)
                    .expect("the gyro-coupler bar is a bar of the linkage");
                let distance = 0.5 * l.bars[b].length;
                for axis_angle in [FRAC_PI_2, 0.0] {
                    out.push(SensorSpec::Accelerometer {
                        bar: bar.clone(),
                        distance,
                        offset_across: 0.0,
                        axis_angle,
                        gravity: true,
                        std: ACCELEROMETER_STD,
                    });
                }
            }
            out
        }
    })
}

/// The sensors of the mixed set `set` on `l`: each piece in the table's
/// order, DOF by DOF.
pub fn mixed_specs(set: &MixedSet, l: &Linkage) -> Result<Vec<SensorSpec>> {
    let g = l.dofs.len();
    if g < set.min_dofs {
        return Err(Error::field(
            "sensors",
            format!(
                "the set \"{}\" needs {} DOFs, the linkage has {g}",
                set.name, set.min_dofs
            ),
        ));
    }
    let mut out = Vec::new();
    for &(piece, at) in set.pieces {
        let dofs = match at {
            At::All => 0..g,
            At::First => 0..1,
            At::Others => 1..g,
        };
        for k in dofs {
            out.extend(piece_at(piece, k, l)?);
        }
    }
    Ok(out)
}

/// The sensors of the mixed set `name` on the preset `mechanism`.
pub fn preset_mixed_specs(name: &str, mechanism: &str) -> Result<Vec<SensorSpec>> {
    let set = mixed_set(name).ok_or_else(|| {
        Error::field(
            "sensors",
            format!(
                "unknown mixed set \"{name}\"; they are {}",
                MIXED_SETS
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    // The mixed sets are defined on the paper's presets alone.
    let paper = presets::PAPER_NAMES.contains(&mechanism);
    let d = presets::by_name(mechanism)
        .filter(|_| paper)
        .ok_or_else(|| {
            Error::field(
                "mechanism",
                format!(
                    "unknown mechanism \"{mechanism}\"; the mixed sets are defined on {}",
                    presets::PAPER_NAMES.join(", ")
                ),
            )
        })?;
    mixed_specs(set, &Linkage::new(&d)?)
}
