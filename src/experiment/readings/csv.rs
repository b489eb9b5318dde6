//! The readings CSV text (docs/READINGS.md, "The format"): the parser,
//! which reads line by line from any [`BufRead`] into columns of numbers
//! (the text is never held whole) and stops at the first problem, naming
//! its row (the line of the file, the header being row 1) and column
//! (each row's time goes to its step by `timing.rs`); [`RowReader`], the
//! same rows one line at a time for a stream; and the writer of a
//! three-simulation run's readings.

use super::layout::{columns_of, Column, Layout};
use super::timing::Clock;
use super::{max_steps, Readings};
use crate::error::{Error, Result};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::run::{Observations, ThreeSimulations};
use std::io::{self, BufRead, Read, Write};

/// Longest line of a readings file (bytes).
pub const MAX_LINE_BYTES: usize = 1 << 16;

/// One line (without its end) into `buf`; false at the end of the input.
fn next_line<R: BufRead>(input: &mut R, buf: &mut Vec<u8>, row: usize) -> Result<bool> {
    buf.clear();
    let read = input
        .by_ref()
        .take(MAX_LINE_BYTES as u64 + 1)
        .read_until(b'\n', buf)
        .map_err(|e| Error::field(format!("row {row}"), format!("cannot be read: {e}")))?;
    if read == 0 {
        return Ok(false);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
    } else if buf.len() > MAX_LINE_BYTES {
        return Err(Error::field(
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

/// A number of a cell; `None` for an empty cell.
fn number(cell: &[u8], path: impl Fn() -> String) -> Result<Option<f64>> {
    let text = std::str::from_utf8(cell)
        .map_err(|_| Error::field(path(), "is not text (not UTF-8)"))?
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
        .map_err(|_| Error::field(path(), format!("\"{}\" is not a number", shown())))?;
    if v.is_nan() {
        return Err(Error::field(
            path(),
            format!(
                "\"{}\" is not a reading: leave the cell empty where there is none",
                shown()
            ),
        ));
    }
    if v.is_infinite() {
        return Err(Error::field(
            path(),
            format!("\"{}\" is not finite", shown()),
        ));
    }
    Ok(Some(v))
}

/// Reads a readings file for `setup` (docs/READINGS.md, "The format").
/// `progress(bytes)` is called every few thousand rows with the bytes
/// read so far; false cancels.
pub fn parse<R: BufRead>(
    mut input: R,
    setup: &CheckedScenario,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<Readings> {
    let layout = Layout::new(setup);
    let m = layout.sensors.len();
    let mut line = Vec::new();
    let header = read_header(&mut input, &mut line, &layout, setup.model.g())?;
    let mut bytes = line.len() as u64 + 1;
    let tc = header.truth_columns.len();
    let limit = max_steps(setup, tc);
    let width = header.target.len();
    let mut out = Readings {
        m,
        step: Vec::new(),
        values: Vec::new(),
        truth_columns: header.truth_columns,
        truth: Vec::new(),
        truth_index: header.truth_index,
        counts: vec![0; m],
        replaced: 0,
        off_grid: 0,
        gaps: Default::default(),
    };
    let mut cells = vec![f64::NAN; width];
    let mut clock = Clock::new(layout.dt, limit);
    let mut row = 1;
    loop {
        row += 1;
        if !next_line(&mut input, &mut line, row)? {
            break;
        }
        bytes += line.len() as u64 + 1;
        if line.iter().all(|b| b.is_ascii_whitespace()) {
            continue;
        }
        read_cells(&line, row, &header.labels, &mut cells)?;
        let placed = clock
            .place(cells[0])
            .map_err(|m| Error::field(format!("row {row}, column t"), m))?;
        if !placed.same_step {
            out.step.push(placed.step as u32);
        }
        store_row(&mut out, &header.target, &cells, tc, placed.same_step);
        let row_values = &out.values[out.values.len() - m..];
        if row_values.iter().any(|v| !v.is_nan()) {
            clock.reading_at(placed.step);
        }
        if !placed.same_step && out.step.len() % 4096 == 0 && !progress(bytes) {
            return Err(Error::Cancelled);
        }
    }
    out.off_grid = clock.off_grid;
    out.gaps = clock.gaps();
    check_rows(&out)?;
    progress(bytes);
    Ok(out)
}

/// What the header row says: its labels, where each cell of a row goes
/// (the time, a sensor or a truth column), and the truth columns.
struct Header {
    labels: Vec<String>,
    target: Vec<Column>,
    truth_columns: Vec<(String, usize, usize)>,
    /// Per quantity and DOF, its truth column (if the file has it).
    truth_index: [Vec<Option<usize>>; 4],
}

/// Row 1 (left in `line`): the header's cells against the layout of the
/// scenario's columns, for a model of `g` DOFs.
fn read_header<R: BufRead>(
    input: &mut R,
    line: &mut Vec<u8>,
    layout: &Layout,
    g: usize,
) -> Result<Header> {
    if !next_line(input, line, 1)? {
        return Err(Error::field(
            "readings",
            format!(
                "the file is empty: expected a header row with the columns {}",
                layout.described()
            ),
        ));
    }
    header_of(line, layout, g)
}

/// The header `line` (row 1) against the layout of the scenario's columns,
/// for a model of `g` DOFs.
fn header_of(line: &[u8], layout: &Layout, g: usize) -> Result<Header> {
    // A UTF-8 byte-order mark (spreadsheets write one).
    let text = line.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(line);
    let text = std::str::from_utf8(text)
        .map_err(|_| Error::field("row 1", "the header is not text (not UTF-8)"))?;
    let labels = header_cells(text).map_err(|e| Error::field("row 1", e))?;
    let columns = columns_of(&labels, layout)?;
    let truth_columns: Vec<(String, usize, usize)> = columns
        .iter()
        .filter_map(|c| match c {
            Column::Truth(t) => Some(layout.truth[*t].clone()),
            _ => None,
        })
        .collect();
    let mut truth_index: [Vec<Option<usize>>; 4] = Default::default();
    for v in &mut truth_index {
        *v = vec![None; g];
    }
    for (i, (_, q, dof)) in truth_columns.iter().enumerate() {
        truth_index[*q][*dof] = Some(i);
    }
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
    Ok(Header {
        labels,
        target,
        truth_columns,
        truth_index,
    })
}

/// The numbers of a data row into `cells` (NaN for an empty cell): as many
/// cells as the header has columns.
fn read_cells(line: &[u8], row: usize, labels: &[String], cells: &mut [f64]) -> Result<()> {
    let count = line.split(|&b| b == b',').count();
    if count != cells.len() {
        return Err(Error::field(
            format!("row {row}"),
            format!(
                "has {count} cell(s), the header has {} column(s)",
                cells.len()
            ),
        ));
    }
    for (c, cell) in line.split(|&b| b == b',').enumerate() {
        let path = || format!("row {row}, column {}", labels[c]);
        cells[c] = number(cell, path)?.unwrap_or(f64::NAN);
    }
    Ok(())
}

/// A readings CSV read one line at a time, as a live source gives it
/// (docs/READINGS.md, "Following a stream"): the header's line first, then
/// each row's time with its readings and truth in the layout's order. A
/// bad row is an error naming it, and the reader goes on with the next.
pub struct RowReader {
    header: Header,
    cells: Vec<f64>,
    /// `layout.truth`'s index of each truth column of the file.
    truth_at: Vec<usize>,
    row: usize,
    /// The last row's readings, one per sensor (NaN: none).
    pub values: Vec<f64>,
    /// The last row's truth, one per column of `layout.truth` (NaN:
    /// unknown).
    pub truth: Vec<f64>,
}

impl RowReader {
    /// The reader of a file whose header (row 1) is `line`.
    pub fn new(line: &[u8], layout: &Layout, g: usize) -> Result<Self> {
        let header = header_of(line, layout, g)?;
        let truth_at = header
            .truth_columns
            .iter()
            .map(|(name, _, _)| layout.truth.iter().position(|(n, _, _)| n == name))
            .collect::<Option<Vec<usize>>>()
            .ok_or_else(|| Error::field("row 1", "a truth column is not of the layout"))?;
        Ok(Self {
            cells: vec![f64::NAN; header.target.len()],
            header,
            truth_at,
            row: 1,
            values: vec![f64::NAN; layout.sensors.len()],
            truth: vec![f64::NAN; layout.truth.len()],
        })
    }

    /// The columns of `layout.truth` the file gives.
    pub fn truth_given(&self) -> &[usize] {
        &self.truth_at
    }

    /// The row number of the last line read (the header is row 1).
    pub fn row(&self) -> usize {
        self.row
    }

    /// The next line (without its end): its time, with `values` and
    /// `truth` filled; `None` for a blank line.
    pub fn read(&mut self, line: &[u8]) -> Result<Option<f64>> {
        self.row += 1;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if line.len() > MAX_LINE_BYTES {
            return Err(Error::field(
                format!("row {}", self.row),
                format!("is longer than {MAX_LINE_BYTES} bytes (is the input CSV text?)"),
            ));
        }
        if line.iter().all(|b| b.is_ascii_whitespace()) {
            return Ok(None);
        }
        read_cells(line, self.row, &self.header.labels, &mut self.cells)?;
        self.values.fill(f64::NAN);
        self.truth.fill(f64::NAN);
        for (c, target) in self.header.target.iter().enumerate() {
            match *target {
                Column::Time => {}
                Column::Sensor(j) => self.values[j] = self.cells[c],
                Column::Truth(i) => self.truth[self.truth_at[i]] = self.cells[c],
            }
        }
        Ok(Some(self.cells[0]))
    }
}

/// A row's cells into the readings and the `tc` truth columns: a new row,
/// or into the last one when `same_step` (docs/READINGS.md, "Readings at
/// their own times": a later reading of a sensor in the same step
/// replaces the earlier one, an empty cell keeps it).
fn store_row(out: &mut Readings, target: &[Column], cells: &[f64], tc: usize, same_step: bool) {
    if !same_step {
        out.values.resize(out.values.len() + out.m, f64::NAN);
        out.truth.resize(out.truth.len() + tc, f64::NAN);
    }
    let base = out.values.len() - out.m;
    let tbase = out.truth.len() - tc;
    for (c, target) in target.iter().enumerate() {
        if cells[c].is_nan() {
            continue;
        }
        match *target {
            Column::Time => {}
            Column::Sensor(j) => {
                if out.values[base + j].is_nan() {
                    out.counts[j] += 1;
                } else {
                    out.replaced += 1;
                }
                out.values[base + j] = cells[c];
            }
            Column::Truth(i) => out.truth[tbase + i] = cells[c],
        }
    }
}

/// A file with rows, and a reading in one of them at least.
fn check_rows(out: &Readings) -> Result<()> {
    if out.step.is_empty() {
        return Err(Error::field(
            "readings",
            "the file has a header but no rows: expected one row per step with readings",
        ));
    }
    if out.counts.iter().all(|&c| c == 0) {
        return Err(Error::field(
            "readings",
            "no row has a reading: every sensor cell is empty",
        ));
    }
    Ok(())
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
    let layout = Layout::new(&sims.setup);
    let m = layout.sensors.len();
    let mut header: Vec<String> = vec!["t".into()];
    header.extend(layout.sensors.iter().map(|s| quoted(s)));
    if truth {
        header.extend(layout.truth.iter().map(|(s, _, _)| quoted(s)));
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
            for (_, q, dof) in &layout.truth {
                let _ = write!(line, ",{}", Observations::truth(sims, k, *q, *dof));
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}
