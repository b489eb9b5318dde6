//! Recorded readings: the observers on a real mechanism's sensors
//! (docs/READINGS.md).
//!
//! The format is CSV with a header: `t` (s) first, then one column per
//! sensor of the scenario, `reading.<j>` as in the CLI's `--history` (or
//! the sensor's label, e.g. `encoder 0`), in any order, and optionally
//! truth columns `gt.<dof>.position|velocity|acceleration|force` (the
//! `--history` labels), which turn on the RMSE. Every time is a step of
//! the scenario's dt after t = 0 (the observer's initial state), rows in
//! increasing time; steps without a row have no reading. An empty cell is
//! no reading of that sensor (no truth) at that step; a row whose reading
//! cells are all empty has no reading.
//!
//! The parser reads line by line from any [`BufRead`] into columns of
//! numbers (the text is never held whole) and stops at the first problem,
//! which names its row (the line of the file, the header being row 1) and
//! column.

use crate::error::{show, Error, FieldError, Result};
use crate::experiment::evaluation::PERIODOGRAM_F64_PER_SAMPLE;
use crate::experiment::run::{
    history_stride, new_observer, observe, observer_options, recorded_times, set_cost_ratios,
    trajectory_motion, History, Labels, Monitor, Motion, Observations, RunResult, Scaled,
    ThreeSimulations, MAX_HISTORY_POINTS,
};
use crate::experiment::scenario::{Scenario, MAX_STEPS};
use crate::experiment::simulation::{simulate, Setup, MAX_RUN_BYTES};
use serde::Serialize;
use std::io::{self, BufRead, Read, Write};

/// Longest line of a readings file (bytes).
pub const MAX_LINE_BYTES: usize = 1 << 16;
/// A time is on the grid when it is within this fraction of dt of a step.
pub const GRID_TOLERANCE: f64 = 1e-3;
/// The truth quantities, in the order of `Observations::truth`.
pub const QUANTITIES: [&str; 4] = ["position", "velocity", "acceleration", "force"];

/// The columns a scenario's readings file has.
#[derive(Debug, Clone)]
pub struct Format {
    /// `reading.<j>` per sensor.
    pub sensors: Vec<String>,
    /// The sensors' labels (`encoder 0`, `gyro coupler`), accepted too.
    pub labels: Vec<String>,
    /// `gt.<dof>.<quantity>`: (name, quantity, dof).
    pub truth: Vec<(String, usize, usize)>,
    pub dt: f64,
}

impl Format {
    pub fn new(setup: &Setup) -> Self {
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
    fn described(&self) -> String {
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
enum Column {
    Time,
    Sensor(usize),
    Truth(usize),
}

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
/// [`Setup::memory_estimate`]: the parsed columns (twice, for their
/// growth), the model's trajectory, the innovations and their
/// periodogram, every history.
pub fn memory_estimate(
    setup: &Setup,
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
    parsed + model + innovations + periodogram + histories
}

/// The most steps of readings (one row per step) that fit in
/// [`MAX_RUN_BYTES`] with `truth_columns` truth columns, at most
/// [`MAX_STEPS`].
pub fn max_steps(setup: &Setup, truth_columns: usize) -> usize {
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

fn problem(path: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Invalid(vec![FieldError::new(path, message)])
}

/// One line (without its end) into `buf`; false at the end of the input.
fn next_line<R: BufRead>(input: &mut R, buf: &mut Vec<u8>, row: usize) -> Result<bool> {
    buf.clear();
    let read = input
        .by_ref()
        .take(MAX_LINE_BYTES as u64 + 1)
        .read_until(b'\n', buf)
        .map_err(|e| problem(format!("row {row}"), format!("cannot be read: {e}")))?;
    if read == 0 {
        return Ok(false);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
    } else if buf.len() > MAX_LINE_BYTES {
        return Err(problem(
            format!("row {row}"),
            format!("is longer than {MAX_LINE_BYTES} bytes (is the file CSV text?)"),
        ));
    }
    if buf.last() == Some(&b'\r') {
        buf.pop();
    }
    Ok(true)
}

/// The cells of a header line: comma-separated, optionally in double
/// quotes (`""` inside quotes is a quote), spaces around them trimmed.
fn header_cells(line: &str) -> std::result::Result<Vec<String>, String> {
    let mut cells = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
            chars.next();
        }
        let mut cell = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    None => return Err(format!("column {}: unclosed quote", cells.len() + 1)),
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        cell.push('"');
                    }
                    Some('"') => break,
                    Some(c) => cell.push(c),
                }
            }
            while chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
                chars.next();
            }
            match chars.peek() {
                None | Some(',') => {}
                Some(_) => {
                    return Err(format!(
                        "column {}: text after the closing quote",
                        cells.len() + 1
                    ))
                }
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c == ',' {
                    break;
                }
                cell.push(c);
                chars.next();
            }
            cell = cell.trim_end().to_string();
        }
        cells.push(cell);
        match chars.next() {
            Some(',') => continue,
            _ => return Ok(cells),
        }
    }
}

/// A header label written so that [`header_cells`] reads it back.
fn quoted(label: &str) -> String {
    if label.contains([',', '"']) || label.trim() != label {
        format!("\"{}\"", label.replace('"', "\"\""))
    } else {
        label.to_string()
    }
}

fn columns_of(header: &[String], format: &Format) -> Result<Vec<Column>> {
    let at = |c: usize| format!("row 1, column {}", c + 1);
    match header.first().map(String::as_str) {
        Some("t") => {}
        other => {
            return Err(problem(
                at(0),
                format!(
                    "must be t (the time in s), found \"{}\"; the columns are {}",
                    other.unwrap_or(""),
                    format.described()
                ),
            ))
        }
    }
    let mut columns = vec![Column::Time];
    for (c, name) in header.iter().enumerate().skip(1) {
        let label_match: Vec<usize> = format
            .labels
            .iter()
            .enumerate()
            .filter(|(_, l)| *l == name)
            .map(|(j, _)| j)
            .collect();
        let column = if let Some(j) = format.sensors.iter().position(|s| s == name) {
            Column::Sensor(j)
        } else if let Some(t) = format.truth.iter().position(|(s, _, _)| s == name) {
            Column::Truth(t)
        } else if label_match.len() == 1 {
            Column::Sensor(label_match[0])
        } else if label_match.len() > 1 {
            return Err(problem(
                format!("{} \"{name}\"", at(c)),
                format!(
                    "{} sensors have this label: name them by index (reading.<j>)",
                    label_match.len()
                ),
            ));
        } else {
            return Err(problem(
                format!("{} \"{name}\"", at(c)),
                format!("unknown column; the columns are {}", format.described()),
            ));
        };
        if let Some(first) = columns.iter().position(|x| *x == column) {
            return Err(problem(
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
    for (j, s) in format.sensors.iter().enumerate() {
        if !columns.contains(&Column::Sensor(j)) {
            return Err(problem(
                "row 1",
                format!(
                    "no column for sensor {j} ({}): add a column {s} (empty cells where it has no reading); the columns are {}",
                    format.labels[j],
                    format.described()
                ),
            ));
        }
    }
    Ok(columns)
}

/// A number of a cell; `None` for an empty cell.
fn number(cell: &[u8], path: impl Fn() -> String) -> Result<Option<f64>> {
    let text = std::str::from_utf8(cell)
        .map_err(|_| problem(path(), "is not text (not UTF-8)"))?
        .trim();
    if text.is_empty() {
        return Ok(None);
    }
    let shown = || {
        let mut s: String = text.chars().take(40).collect();
        if s.len() < text.len() {
            s.push('…');
        }
        s
    };
    let v: f64 = text
        .parse()
        .map_err(|_| problem(path(), format!("\"{}\" is not a number", shown())))?;
    if v.is_nan() {
        return Err(problem(
            path(),
            format!(
                "\"{}\" is not a reading: leave the cell empty where there is none",
                shown()
            ),
        ));
    }
    if v.is_infinite() {
        return Err(problem(path(), format!("\"{}\" is not finite", shown())));
    }
    Ok(Some(v))
}

/// Reads a readings file for `setup` (see the module documentation).
/// `progress(bytes)` is called every few thousand rows with the bytes
/// read so far; false cancels.
pub fn parse<R: BufRead>(
    mut input: R,
    setup: &Setup,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<Readings> {
    let format = Format::new(setup);
    let m = format.sensors.len();
    let mut line = Vec::new();
    let mut row = 1;
    if !next_line(&mut input, &mut line, row)? {
        return Err(problem(
            "readings",
            format!(
                "the file is empty: expected a header row with the columns {}",
                format.described()
            ),
        ));
    }
    let mut bytes = line.len() as u64 + 1;
    // A UTF-8 byte-order mark (spreadsheets write one).
    let text = line.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&line);
    let text = std::str::from_utf8(text)
        .map_err(|_| problem("row 1", "the header is not text (not UTF-8)"))?;
    let header = header_cells(text).map_err(|e| problem("row 1", e))?;
    let columns = columns_of(&header, &format)?;
    let truth_columns: Vec<(String, usize, usize)> = columns
        .iter()
        .filter_map(|c| match c {
            Column::Truth(t) => Some(format.truth[*t].clone()),
            _ => None,
        })
        .collect();
    let tc = truth_columns.len();
    let g = setup.model.g();
    let mut truth_index: [Vec<Option<usize>>; 4] = Default::default();
    for v in &mut truth_index {
        *v = vec![None; g];
    }
    for (i, (_, q, dof)) in truth_columns.iter().enumerate() {
        truth_index[*q][*dof] = Some(i);
    }
    // Where each cell of a row goes: the time, a sensor or a truth column.
    let target: Vec<Column> = {
        let mut next_truth = 0;
        columns
            .iter()
            .map(|c| match c {
                Column::Truth(_) => {
                    next_truth += 1;
                    Column::Truth(next_truth - 1)
                }
                other => *other,
            })
            .collect()
    };
    let dt = format.dt;
    let limit = max_steps(setup, tc);
    let mut out = Readings {
        m,
        step: Vec::new(),
        values: Vec::new(),
        truth_columns,
        truth: Vec::new(),
        truth_index,
        counts: vec![0; m],
    };
    let mut cells = vec![f64::NAN; columns.len()];
    let mut previous: Option<(f64, usize)> = None;
    loop {
        row += 1;
        if !next_line(&mut input, &mut line, row)? {
            break;
        }
        bytes += line.len() as u64 + 1;
        if line.iter().all(|b| b.is_ascii_whitespace()) {
            continue;
        }
        let count = line.split(|&b| b == b',').count();
        if count != columns.len() {
            return Err(problem(
                format!("row {row}"),
                format!(
                    "has {count} cell(s), the header has {} column(s)",
                    columns.len()
                ),
            ));
        }
        for (c, cell) in line.split(|&b| b == b',').enumerate() {
            let path = || format!("row {row}, column {}", header[c]);
            cells[c] = number(cell, path)?.unwrap_or(f64::NAN);
        }
        let t = cells[0];
        let at_t = || format!("row {row}, column t");
        if t.is_nan() {
            return Err(problem(at_t(), "is empty: every row needs its time (s)"));
        }
        let k = (t / dt).round();
        if (t / dt - k).abs() > GRID_TOLERANCE {
            return Err(problem(
                at_t(),
                format!(
                    "{} s is not on the grid of the scenario's dt = {} s (the nearest step is t = {} s)",
                    show(t),
                    show(dt),
                    show(k * dt)
                ),
            ));
        }
        if k < 1.0 {
            return Err(problem(
                at_t(),
                format!(
                    "{} s: readings start at t = dt = {} s (t = 0 is the observer's initial state)",
                    show(t),
                    show(dt)
                ),
            ));
        }
        if k > limit as f64 {
            return Err(problem(
                at_t(),
                format!(
                    "{} s is step {} of dt: at most {limit} steps ({} s) of readings are allowed{}",
                    show(t),
                    show(k),
                    show(limit as f64 * dt),
                    if limit < MAX_STEPS {
                        format!(
                            " with these columns (the memory limit of {} MB)",
                            MAX_RUN_BYTES >> 20
                        )
                    } else {
                        " (the scenario's step limit)".into()
                    }
                ),
            ));
        }
        let k = k as usize;
        if let Some((t0, k0)) = previous {
            if k <= k0 {
                return Err(problem(
                    at_t(),
                    format!(
                        "{} s is not after the previous row's {} s: times must increase",
                        show(t),
                        show(t0)
                    ),
                ));
            }
        }
        previous = Some((t, k));
        out.step.push(k as u32);
        let base = out.values.len();
        out.values.resize(base + m, f64::NAN);
        let tbase = out.truth.len();
        out.truth.resize(tbase + tc, f64::NAN);
        for (c, target) in target.iter().enumerate() {
            match *target {
                Column::Time => {}
                Column::Sensor(j) => {
                    out.values[base + j] = cells[c];
                    if !cells[c].is_nan() {
                        out.counts[j] += 1;
                    }
                }
                Column::Truth(i) => out.truth[tbase + i] = cells[c],
            }
        }
        if out.step.len() % 4096 == 0 && !progress(bytes) {
            return Err(Error::Cancelled);
        }
    }
    if out.step.is_empty() {
        return Err(problem(
            "readings",
            "the file has a header but no rows: expected one row per step with readings",
        ));
    }
    if out.counts.iter().all(|&c| c == 0) {
        return Err(problem(
            "readings",
            "no row has a reading: every sensor cell is empty",
        ));
    }
    progress(bytes);
    Ok(out)
}

/// Facts about the readings a run observed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ReadingsInfo {
    pub rows: usize,
    /// Steps observed: the step of the last row.
    pub steps: usize,
    /// The time of the last row (s): the run's duration.
    pub duration: f64,
    /// Readings per sensor (the rest of the rows have none of it).
    pub readings: Vec<usize>,
    /// The truth columns given (none: no RMSE).
    pub truth_columns: Vec<String>,
}

/// A run of the scenario's methods on recorded readings: the same result
/// as [`crate::experiment::run::run`] (RMSE NaN where no truth is given;
/// the truth histories hold only the truth columns given), and what the
/// readings were.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ObservedRun {
    #[serde(flatten)]
    pub run: RunResult,
    pub readings: ReadingsInfo,
}

/// Validates `scenario` and reads its readings from `input`: the set-up
/// for the run (its steps and duration those of the last row) and the
/// readings. `progress(bytes)` as in [`parse`].
pub fn read<R: BufRead>(
    scenario: &Scenario,
    input: R,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<(Setup, Readings)> {
    let mut setup = Setup::new(scenario)?;
    let readings = parse(input, &setup, progress)?;
    let steps = readings.last_step();
    let sc = &mut setup.scenario;
    // The readings decide how long the run is.
    sc.duration = steps as f64 * sc.dt;
    if sc.warmup_step() > steps {
        return Err(problem(
            "warmup",
            format!(
                "{} s leaves no step for the statistics: the readings end at t = {} s",
                show(sc.warmup),
                show(sc.duration)
            ),
        ));
    }
    setup.steps = steps;
    Ok((setup, readings))
}

/// Runs every method of `setup` on `readings`, with the model with errors
/// from its initial state, keeping at most `max_points` samples per
/// history series.
pub fn run_readings(
    setup: &Setup,
    readings: &Readings,
    max_points: usize,
    monitor: &mut dyn Monitor,
) -> Result<ObservedRun> {
    let sc = &setup.scenario;
    let steps = setup.steps;
    let stride = history_stride(steps, max_points);
    let total = steps as f64;
    let model = simulate(
        &setup.model,
        sc.dt,
        steps,
        stride,
        None,
        "model with errors",
        &mut |k| monitor.progress(0.1 * k as f64 / total, "model with errors"),
    )?;
    let initial = Setup::initial_state(&setup.model, "observer")?;
    let methods = &sc.methods;
    let mut summaries = Vec::new();
    let mut histories = Vec::new();
    for (i, &method) in methods.iter().enumerate() {
        let span = 0.9 / methods.len() as f64;
        let observer = new_observer(setup, &initial, &observer_options(setup, method));
        let (summary, history) = observe(
            readings,
            setup,
            observer,
            method,
            stride,
            monitor,
            (0.1 + span * i as f64, span),
        )?;
        summaries.push(summary);
        histories.push(history);
    }
    set_cost_ratios(&mut summaries);
    let truth = Motion {
        position: readings.truth_series(0, steps, stride),
        velocity: readings.truth_series(1, steps, stride),
        acceleration: readings.truth_series(2, steps, stride),
        force: readings.truth_series(3, steps, stride),
        coordinates: Vec::new(),
    };
    let run = RunResult {
        scenario: sc.clone(),
        labels: Labels::of(setup),
        methods: summaries,
        sensors: setup.truth_sensors.specs.clone(),
        history: History {
            stride,
            time: recorded_times(setup, stride),
            truth,
            model: trajectory_motion(&model, None),
            methods: histories,
        },
    };
    Ok(ObservedRun {
        run,
        readings: ReadingsInfo {
            rows: readings.rows(),
            steps,
            duration: sc.duration,
            readings: readings.counts.clone(),
            truth_columns: readings
                .truth_columns
                .iter()
                .map(|(n, _, _)| n.clone())
                .collect(),
        },
    })
}

/// [`read`] then [`run_readings`]; progress: reading the `size` bytes of
/// `input` (when known) the first tenth, the run the rest.
pub fn observe_readings<R: BufRead>(
    scenario: &Scenario,
    input: R,
    size: Option<u64>,
    max_points: usize,
    monitor: &mut dyn Monitor,
) -> Result<ObservedRun> {
    let total = size.unwrap_or(0).max(1) as f64;
    let known = size.is_some();
    let (setup, readings) = read(scenario, input, &mut |bytes| {
        let fraction = if known {
            (bytes as f64 / total).min(1.0)
        } else {
            0.0
        };
        monitor.progress(0.1 * fraction, "reading")
    })?;
    let mut rest = Scaled {
        inner: monitor,
        start: 0.1,
        span: 0.9,
    };
    run_readings(&setup, &readings, max_points, &mut rest)
}

/// Decimals that write every multiple of `dt` on its grid exactly enough.
fn time_decimals(dt: f64) -> usize {
    let text = format!("{dt}");
    text.split_once('.').map_or(0, |(_, d)| d.len()).min(17)
}

/// Writes the readings of a three-simulation run in the readings format:
/// a row per step with a reading, and with `truth`, a row per step (empty
/// reading cells between readings) with the truth columns of every DOF
/// (the reference force as the force), so that `observe` on it reproduces
/// the run and its RMSE.
pub fn write_readings(out: &mut dyn Write, sims: &ThreeSimulations, truth: bool) -> io::Result<()> {
    let format = Format::new(&sims.setup);
    let m = format.sensors.len();
    let mut header: Vec<String> = vec!["t".into()];
    header.extend(format.sensors.iter().map(|s| quoted(s)));
    if truth {
        header.extend(format.truth.iter().map(|(s, _, _)| quoted(s)));
    }
    writeln!(out, "{}", header.join(","))?;
    let dt = sims.setup.scenario.dt;
    let decimals = time_decimals(dt);
    let mut line = String::new();
    use std::fmt::Write as _;
    for k in 1..=sims.setup.steps {
        let reading = sims.reading(k);
        if reading.is_none() && !truth {
            continue;
        }
        line.clear();
        let _ = write!(line, "{:.*}", decimals, k as f64 * dt);
        for j in 0..m {
            line.push(',');
            if let Some(r) = reading {
                // Rust writes the shortest text that reads back exactly.
                let _ = write!(line, "{}", r[j]);
            }
        }
        if truth {
            for (_, q, dof) in &format.truth {
                let _ = write!(line, ",{}", Observations::truth(sims, k, *q, *dof));
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}
