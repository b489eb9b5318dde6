//! The history CSV of `run --history` and `observe --history`: one row per
//! integration step, the columns of experiment/columns.rs (listed in
//! `mbkf run --help`).

use super::failure::{Failure, Res};
use super::output::write_csv;
use mbkf::experiment::columns::history_columns;
use mbkf::experiment::readings::{ObservedRun, Readings};
use mbkf::experiment::run::{Observations, RunResult, ThreeSimulations, MAX_HISTORY_POINTS};
use std::io::{self, Write};

/// How many points of each series a run keeps: all of them for a history
/// file, else what a table or JSON needs.
pub fn max_points(history: bool) -> usize {
    if history {
        usize::MAX
    } else {
        MAX_HISTORY_POINTS
    }
}

/// The `m` readings columns over `rows` steps: sensor j's reading at step
/// k, NaN at steps without one.
fn reading_columns(m: usize, rows: usize, source: &dyn Observations) -> Vec<Vec<f64>> {
    (0..m)
        .map(|j| {
            (0..rows)
                .map(|k| source.reading(k).map_or(f64::NAN, |r| r[j]))
                .collect()
        })
        .collect()
}

/// `run`'s history, every column, the readings those of `sims` (the
/// run's own: the core's history does not keep them).
pub fn write_run_history(
    out: &mut dyn Write,
    r: &RunResult,
    sims: &ThreeSimulations,
    fail: &dyn Fn(io::Error) -> Failure,
) -> Res<()> {
    let h = &r.history;
    if h.stride != 1 {
        return Err(Failure::Numerical(format!(
            "history recorded every {} steps instead of every step",
            h.stride
        )));
    }
    let rows = h.time.len();
    let m = sims.setup.truth_sensors.len();
    let reading = reading_columns(m, rows, sims);
    let methods: Vec<_> = h.methods.iter().map(|mh| mh.method).collect();
    let mut cols: Vec<(String, &[f64])> = Vec::new();
    for c in history_columns(&r.labels, &methods, m, r.scenario.smooth) {
        let Some(v) = c.series.values(h, &reading) else {
            return Err(Failure::Numerical(format!(
                "history column {} is missing",
                c.name
            )));
        };
        cols.push((c.name, v));
    }
    if let Some((name, v)) = cols.iter().find(|(_, v)| v.len() != rows) {
        return Err(Failure::Numerical(format!(
            "history column {name} has {} rows instead of {rows}",
            v.len()
        )));
    }
    write_csv(out, &cols, rows).map_err(fail)
}

/// `observe`'s history: the truth only for the truth columns given (the
/// series the file does not give are left out), the readings from the
/// file.
pub fn write_observed_history(
    out: &mut dyn Write,
    r: &ObservedRun,
    data: &Readings,
) -> io::Result<()> {
    let run = &r.run;
    let h = &run.history;
    let rows = h.time.len();
    let m = run.labels.sensors.len();
    let reading = reading_columns(m, rows, data);
    let methods: Vec<_> = h.methods.iter().map(|mh| mh.method).collect();
    let cols: Vec<(String, &[f64])> =
        history_columns(&run.labels, &methods, m, run.scenario.smooth)
            .into_iter()
            .filter_map(|c| {
                let v = c.series.values(h, &reading)?;
                (v.len() == rows).then_some((c.name, v))
            })
            .collect();
    write_csv(out, &cols, rows)
}
