//! `mbkf observe SCENARIO.json --readings FILE.csv`: the scenario's methods
//! on recorded readings (src/experiment/readings/, docs/READINGS.md);
//! `mbkf run --readings-out FILE.csv` writes a run's readings in that
//! format; `--follow` is the streaming observer (follow.rs).

use super::failure::{Failure, Res};
use super::history::{max_points, write_observed_history};
use super::input::{is_stdin, read_text, shown};
use super::output::{create, print};
use super::progress::Progress;
use super::run::{consistency_table, rmse_table, smoothed_table, whiteness_and_cost_tables};
use clap::Args;
use mbkf::experiment::readings::{self, ObservedRun};
use mbkf::experiment::run::Monitor;
use mbkf::experiment::scenario::Scenario;
use std::fs::File;
use std::io::{self, BufReader, Read, Write};
use std::path::PathBuf;

pub const READINGS_FORMAT: &str = "\
Readings CSV (--readings FILE.csv; docs/READINGS.md): a header, then one row per step with a reading.
  t                        time (s) after t = 0 (the initial state), never going back: a reading is applied at
                           the nearest step of the scenario's dt; a later reading of a sensor in the same step
                           replaces the earlier
  reading.<j>              sensor j of the scenario (0-based; or its label, e.g. 'encoder 0'), in rad, rad/s,
                           m (an encoder on a slider DOF) or m/s^2; an empty cell: no reading of that sensor
                           at that step
  gt.<dof>.position|velocity|acceleration|force   optional truth (the --history labels and units: rad, rad/s,
                           rad/s^2, N m; m, m/s, m/s^2, N for a slider DOF): turns on the RMSE
Steps without a row, and rows whose reading cells are all empty, have no reading. The run lasts until the
last row (the scenario's duration is replaced); the model is the scenario's model with errors from its
initial state.

--follow (with --readings - for standard input, or a file as it grows): one line of estimates per step
as soon as its readings are in (the columns of --history without model.*; NDJSON with --json), flushed;
a malformed line is skipped and named on standard error. Standard input ends at its end, a file at a
line `end`; then the summary (standard error; the last NDJSON line with --json).";

#[derive(Args)]
pub struct ObserveArgs {
    /// The scenario (JSON): the mechanism as the user models it (model errors included), its
    /// sensors, methods, dt, warm-up and filter settings.
    #[arg(value_name = "SCENARIO.json")]
    scenario: PathBuf,
    /// The readings (CSV; the format: see `mbkf observe --help`); `-` is standard input.
    #[arg(long, value_name = "FILE.csv")]
    readings: PathBuf,
    /// Observe the readings as they come, one line of estimates per step (standard input until
    /// its end, or a file as it grows until a line `end`); --json prints NDJSON.
    #[arg(long, conflicts_with_all = ["smooth", "history"])]
    follow: bool,
    /// Also run the fixed-interval smoother of each method that has one over the whole record
    /// (scenario field `smooth`): the smoothed estimates join the history and, with truth
    /// columns, the RMSE.
    #[arg(long)]
    smooth: bool,
    /// Print one JSON object {scenario, labels, methods, readings: {rows, steps, duration, readings, truthColumns}}.
    #[arg(long)]
    json: bool,
    /// Write every history, every step, as CSV (the columns of `mbkf run --history`, the truth
    /// only where the readings give it).
    #[arg(long, value_name = "FILE.csv")]
    history: Option<PathBuf>,
}

pub fn execute(a: ObserveArgs) -> Res<()> {
    let text = read_text(&a.scenario, "scenario")?;
    let mut scenario = Scenario::from_json(&text)
        .map_err(|e| Failure::Input(format!("{}: {e}", a.scenario.display())))?;
    if a.follow {
        return super::follow::execute(&scenario, &a.scenario, &a.readings, a.json);
    }
    scenario.smooth |= a.smooth;
    // Standard input's size is not known: its progress stays at 0.
    let (input, size): (Box<dyn Read>, f64) = if is_stdin(&a.readings) {
        (Box::new(io::stdin()), f64::INFINITY)
    } else {
        let file = File::open(&a.readings).map_err(|e| {
            Failure::Input(format!(
                "--readings {}: cannot read: {e}",
                a.readings.display()
            ))
        })?;
        let size = file.metadata().map(|m| m.len()).unwrap_or(0).max(1);
        (Box::new(file), size as f64)
    };
    let progress = Progress::new(2, "observe");
    let mut parsing = progress.piece();
    let read = readings::read(&scenario, BufReader::new(input), &mut |bytes| {
        parsing.progress(bytes as f64 / size, "reading")
    });
    let (setup, data) = read.map_err(|e| {
        progress.finish();
        let at = match &e {
            // Problems of the file name its row; of the scenario, its field.
            mbkf::Error::Invalid(list)
                if list
                    .iter()
                    .any(|f| f.path.starts_with("row") || f.path == "readings") =>
            {
                format!("--readings {}", shown(&a.readings))
            }
            _ => a.scenario.display().to_string(),
        };
        Failure::Input(format!("{at}: {e}"))
    })?;
    let mut history_file = match &a.history {
        Some(path) => Some(create(path, "--history")?),
        None => None,
    };
    let points = max_points(a.history.is_some());
    let result = readings::run_readings(&setup, &data, points, &mut progress.piece());
    progress.finish();
    let result = result?;
    if let (Some(file), Some(path)) = (history_file.as_mut(), &a.history) {
        let fail = |e: io::Error| Failure::Numerical(format!("--history {}: {e}", path.display()));
        write_observed_history(file, &result, &data).map_err(fail)?;
        file.flush().map_err(fail)?;
    }
    print(a.json, &result, || table(&result))
}

/// `run`'s table with a header about the readings, the RMSE only where
/// truth columns were given.
fn table(r: &ObservedRun) -> String {
    let info = &r.readings;
    let run = &r.run;
    let sc = &run.scenario;
    let counts: Vec<String> = run
        .labels
        .sensors
        .iter()
        .zip(&info.readings)
        .map(|(s, n)| format!("{s}: {n}"))
        .collect();
    let mut out = format!(
        "{} rows of readings over {} s at dt = {} s (readings per sensor: {}), statistics over t >= {} s\n",
        info.rows,
        info.duration,
        sc.dt,
        counts.join(", "),
        sc.warmup
    );
    // Only what the rule for off-grid times did: an on-grid file's table
    // is as it always was.
    if info.off_grid > 0 || info.replaced > 0 {
        out.push_str(&format!(
            "times: {} rows off the grid of dt applied at their nearest step, {} readings replaced by a later one in the same step, {} gap(s) between rows (longest {} s)\n",
            info.off_grid, info.replaced, info.gaps, info.longest_gap
        ));
    }
    if info.truth_columns.is_empty() {
        out.push_str("no truth columns: no RMSE\n");
    } else {
        out.push_str(&format!(
            "truth columns: {} (RMSE NaN where a series has none)\n\n",
            info.truth_columns.join(", ")
        ));
        out.push_str(&rmse_table(run));
        out.push_str(&smoothed_table(run));
    }
    out.push_str(&whiteness_and_cost_tables(run));
    out.push_str(&consistency_table(run));
    out
}
