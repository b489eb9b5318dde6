//! The layout of a scenario's readings file: its columns, and how the
//! names of a header row map onto them (docs/READINGS.md, "The format").

use crate::error::{Error, Result};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::run::Labels;

/// The truth quantities, in the order of `Observations::truth`.
pub const QUANTITIES: [&str; 4] = ["position", "velocity", "acceleration", "force"];

/// The columns a scenario's readings file has.
#[derive(Debug, Clone)]
pub struct Layout {
    /// `reading.<j>` per sensor.
    pub sensors: Vec<String>,
    /// The sensors' labels (`encoder 0`, `gyro coupler`), accepted too.
    pub labels: Vec<String>,
    /// `gt.<dof>.<quantity>`: (name, quantity, dof).
    pub truth: Vec<(String, usize, usize)>,
    pub dt: f64,
}

impl Layout {
    pub fn new(setup: &CheckedScenario) -> Self {
        let l = Labels::of(setup);
        let mut truth = Vec::new();
        for (i, d) in l.dofs.iter().enumerate() {
            for (q, name) in QUANTITIES.iter().enumerate() {
                truth.push((format!("gt.{d}.{name}"), q, i));
            }
        }
        Self {
            sensors: (0..l.sensors.len())
                .map(|j| format!("reading.{j}"))
                .collect(),
            labels: l.sensors,
            truth,
            dt: setup.scenario.dt,
        }
    }

    /// The columns in words, for messages.
    pub fn described(&self) -> String {
        let sensors: Vec<String> = self
            .sensors
            .iter()
            .zip(&self.labels)
            .map(|(c, l)| format!("{c} ({l})"))
            .collect();
        let truth: Vec<&str> = self.truth.iter().map(|(n, _, _)| n.as_str()).collect();
        format!(
            "t, then {}; optionally {}",
            sensors.join(", "),
            truth.join(", ")
        )
    }
}

/// What a column of the file holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Column {
    Time,
    Sensor(usize),
    Truth(usize),
}

pub(super) fn columns_of(header: &[String], layout: &Layout) -> Result<Vec<Column>> {
    let at = |c: usize| format!("row 1, column {}", c + 1);
    match header.first().map(String::as_str) {
        Some("t") => {}
        other => {
            return Err(Error::field(
                at(0),
                format!(
                    "must be t (the time in s), found \"{}\"; the columns are {}",
                    other.unwrap_or(""),
                    layout.described()
                ),
            ))
        }
    }
    let mut columns = vec![Column::Time];
    for (c, name) in header.iter().enumerate().skip(1) {
        let label_match: Vec<usize> = layout
            .labels
            .iter()
            .enumerate()
            .filter(|(_, l)| *l == name)
            .map(|(j, _)| j)
            .collect();
        let column = if let Some(j) = layout.sensors.iter().position(|s| s == name) {
            Column::Sensor(j)
        } else if let Some(t) = layout.truth.iter().position(|(s, _, _)| s == name) {
            Column::Truth(t)
        } else if label_match.len() == 1 {
            Column::Sensor(label_match[0])
        } else if label_match.len() > 1 {
            return Err(Error::field(
                format!("{} \"{name}\"", at(c)),
                format!(
                    "{} sensors have this label: name them by index (reading.<j>)",
                    label_match.len()
                ),
            ));
        } else {
            return Err(Error::field(
                format!("{} \"{name}\"", at(c)),
                format!("unknown column; the columns are {}", layout.described()),
            ));
        };
        if let Some(first) = columns.iter().position(|x| *x == column) {
            return Err(Error::field(
                format!("{} \"{name}\"", at(c)),
                format!(
                    "the same column as column {} \"{}\"",
                    first + 1,
                    header[first]
                ),
            ));
        }
        columns.push(column);
    }
    for (j, s) in layout.sensors.iter().enumerate() {
        if !columns.contains(&Column::Sensor(j)) {
            return Err(Error::field(
                "row 1",
                format!(
                    "no column for sensor {j} ({}): add a column {s} (empty cells where it has no reading); the columns are {}",
                    layout.labels[j],
                    layout.described()
                ),
            ));
        }
    }
    Ok(columns)
}
