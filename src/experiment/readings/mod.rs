//! Recorded readings: the observers on a real mechanism's sensors
//! (docs/READINGS.md; the file, its columns and rows, under "The format").
//!
//! - `layout.rs`: the columns a scenario's readings file has and how a
//!   header names them.
//! - `csv.rs`: the readings CSV text: the streaming parser and the writer.
//! - `timing.rs`: the one rule that puts a reading's time on a step.
//! - `observe.rs`: running the scenario's methods on parsed readings.
//! - `live.rs`: the streaming observer, one reading at a time.
//!
//! This file: what parsed readings are, as the observers see them, and
//! the memory they may take.

mod csv;
mod layout;
mod live;
mod observe;
mod timing;

pub use csv::{parse, write_readings, RowReader, MAX_LINE_BYTES};
pub use layout::{Layout, QUANTITIES};
pub use live::{Live, LiveSummary};
pub use observe::{observe_readings, read, run_readings, ObservedRun, ReadingsInfo};
pub use timing::{Clock, Gaps, Placed, GRID_TOLERANCE};

use crate::experiment::checked::{CheckedScenario, MAX_RUN_BYTES};
use crate::experiment::evaluation::PERIODOGRAM_F64_PER_SAMPLE;
use crate::experiment::run::{history_stride, Observations, MAX_HISTORY_POINTS};
use crate::experiment::scenario::MAX_STEPS;

/// Parsed readings: one row per line of data, in columns of numbers.
#[derive(Debug, Clone)]
pub struct Readings {
    /// Sensors (m).
    pub m: usize,
    /// The step of each row (increasing, >= 1).
    pub step: Vec<u32>,
    /// rows x m, row-major; NaN: no reading.
    pub values: Vec<f64>,
    /// The truth columns present: (name, quantity, dof).
    pub truth_columns: Vec<(String, usize, usize)>,
    /// rows x truth_columns, row-major; NaN: unknown.
    pub truth: Vec<f64>,
    /// `[quantity][dof]` -> the truth column.
    truth_index: [Vec<Option<usize>>; 4],
    /// Readings per sensor.
    pub counts: Vec<usize>,
    /// Readings replaced by a later one of the same sensor in the same
    /// step (docs/READINGS.md, "Readings at their own times").
    pub replaced: usize,
    /// Rows off the grid of dt, applied at their nearest step.
    pub off_grid: usize,
    /// The gaps between rows.
    pub gaps: Gaps,
}

impl Readings {
    pub fn rows(&self) -> usize {
        self.step.len()
    }

    /// The step of the last row.
    pub fn last_step(&self) -> usize {
        self.step.last().map_or(0, |&k| k as usize)
    }

    fn row_of(&self, k: usize) -> Option<usize> {
        let k = u32::try_from(k).ok()?;
        self.step.binary_search(&k).ok()
    }

    /// Whether a truth column of `quantity` exists for some DOF.
    pub fn has_truth(&self, quantity: usize) -> bool {
        self.truth_index[quantity].iter().any(Option::is_some)
    }

    /// The truth of `quantity` per DOF at the steps recorded every
    /// `stride` steps up to `steps` (NaN where unknown); empty when no DOF
    /// has that column.
    fn truth_series(&self, quantity: usize, steps: usize, stride: usize) -> Vec<Vec<f64>> {
        if !self.has_truth(quantity) {
            return Vec::new();
        }
        (0..self.truth_index[quantity].len())
            .map(|dof| {
                (0..=steps)
                    .step_by(stride)
                    .map(|k| self.truth(k, quantity, dof))
                    .collect()
            })
            .collect()
    }
}

impl Observations for Readings {
    fn reading(&self, k: usize) -> Option<&[f64]> {
        let r = self.row_of(k)?;
        let row = &self.values[r * self.m..(r + 1) * self.m];
        row.iter().any(|v| !v.is_nan()).then_some(row)
    }

    fn truth(&self, k: usize, quantity: usize, dof: usize) -> f64 {
        let (Some(Some(c)), Some(r)) =
            (self.truth_index[quantity].get(dof).copied(), self.row_of(k))
        else {
            return f64::NAN;
        };
        self.truth[r * self.truth_columns.len() + c]
    }

    fn readings_from(&self, from: usize) -> usize {
        let first = self.step.partition_point(|&k| (k as usize) < from);
        self.rows() - first
    }
}

/// An upper bound of the bytes observing `rows` rows of readings over
/// `steps` steps holds at its peak, in the manner of
/// [`CheckedScenario::memory_estimate`]: the parsed columns (twice, for their
/// growth), the model's trajectory, the innovations and their
/// periodogram, every history, and the smoother's record when it smooths.
pub fn memory_estimate(
    setup: &CheckedScenario,
    steps: usize,
    rows: usize,
    truth_columns: usize,
    max_points: usize,
) -> usize {
    let (g, n, m) = (setup.model.g(), setup.model.n(), setup.model_sensors.len());
    let f = std::mem::size_of::<f64>();
    let parsed = 2 * rows * (4 + (m + truth_columns) * f);
    let stride = history_stride(steps, max_points);
    let recorded = steps / stride + 1;
    let model = ((steps + 1) * 3 * g + recorded * (n + 1)) * f;
    let innovations = 2 * rows * m * f;
    let periodogram = rows * PERIODOGRAM_F64_PER_SAMPLE * f;
    let methods = setup.scenario.methods.len();
    let histories = recorded * f * (1 + 2 * (4 * g + n) + methods * (11 * g + n + m));
    let (record, smoothed) = setup.smoothing_bytes(steps, recorded);
    parsed + model + innovations + periodogram.max(record) + histories + smoothed
}

/// The most steps of readings (one row per step) that fit in
/// [`MAX_RUN_BYTES`] with `truth_columns` truth columns, at most
/// [`MAX_STEPS`].
pub fn max_steps(setup: &CheckedScenario, truth_columns: usize) -> usize {
    let fits =
        |s: usize| memory_estimate(setup, s, s, truth_columns, MAX_HISTORY_POINTS) <= MAX_RUN_BYTES;
    if fits(MAX_STEPS) {
        return MAX_STEPS;
    }
    let (mut lo, mut hi) = (0, MAX_STEPS);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}
