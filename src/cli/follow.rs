//! `mbkf observe SCENARIO.json --readings - --follow`: the streaming
//! observer (src/experiment/readings/live.rs; docs/READINGS.md,
//! "Following a stream") on CSV lines from standard input, or from a file
//! as it grows. One line of estimates per step as soon as its readings
//! are in (CSV, or NDJSON with `--json`), flushed; a malformed line is
//! skipped and named on standard error; the end of the input (standard
//! input's end, or a line `end`) ends the run with its summary.

use super::failure::{Failure, Res};
use super::input::{is_stdin, shown};
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::levels::Level;
use mbkf::experiment::readings::{Layout, Live, LiveSummary, RowReader, MAX_LINE_BYTES};
use mbkf::experiment::scenario::Scenario;
use mbkf::study::units::DofUnits;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::path::Path;
use std::time::Duration;

/// How long a followed file is left before it is read again at its end.
const POLL: Duration = Duration::from_millis(50);

/// The line that ends a followed file (a file has no end of its own).
pub const END_LINE: &[u8] = b"end";

/// Lines of the input: standard input ends at its end; a file is waited
/// on at its end (a line is whole at its newline) until a line `end`.
struct Lines {
    input: BufReader<Box<dyn Read>>,
    grows: bool,
    partial: Vec<u8>,
}

impl Lines {
    fn next(&mut self) -> io::Result<Option<Vec<u8>>> {
        loop {
            let room = (MAX_LINE_BYTES + 2).saturating_sub(self.partial.len()) as u64;
            let read = (&mut self.input)
                .take(room)
                .read_until(b'\n', &mut self.partial)?;
            if self.partial.last() == Some(&b'\n') {
                self.partial.pop();
                return Ok(Some(std::mem::take(&mut self.partial)));
            }
            if self.partial.len() > MAX_LINE_BYTES {
                // Too long: given as it is (the reader names it), the rest
                // of it comes as the next line.
                return Ok(Some(std::mem::take(&mut self.partial)));
            }
            if read == 0 {
                if !self.grows {
                    let rest = std::mem::take(&mut self.partial);
                    return Ok((!rest.is_empty()).then_some(rest));
                }
                std::thread::sleep(POLL);
            }
        }
    }
}

/// Where the estimates go: CSV or NDJSON lines on standard output.
struct Printer {
    out: io::StdoutLock<'static>,
    /// With `--json`: each column's `"name":` (JSON-escaped).
    keys: Option<Vec<String>>,
    line: String,
    failed: Option<io::Error>,
}

impl Printer {
    fn row(&mut self, values: &[f64]) {
        use std::fmt::Write as _;
        self.line.clear();
        match &self.keys {
            None => {
                for (c, x) in values.iter().enumerate() {
                    if c > 0 {
                        self.line.push(',');
                    }
                    // As `observe --history` writes a number.
                    if x.is_nan() {
                        self.line.push_str("NaN");
                    } else {
                        let _ = write!(self.line, "{x}");
                    }
                }
            }
            Some(keys) => {
                self.line.push('{');
                for (c, (key, x)) in keys.iter().zip(values).enumerate() {
                    if c > 0 {
                        self.line.push(',');
                    }
                    self.line.push_str(key);
                    if x.is_finite() {
                        let _ = write!(self.line, "{x}");
                    } else {
                        self.line.push_str("null");
                    }
                }
                self.line.push('}');
            }
        }
        self.line.push('\n');
        if self.failed.is_none() {
            if let Err(e) = self.out.write_all(self.line.as_bytes()) {
                self.failed = Some(e);
            }
        }
    }

    fn flush(&mut self) -> Res<()> {
        if self.failed.is_none() {
            if let Err(e) = self.out.flush() {
                self.failed = Some(e);
            }
        }
        match self.failed.take() {
            None => Ok(()),
            Some(e) if e.kind() == io::ErrorKind::BrokenPipe => Err(Failure::Closed),
            Some(e) => Err(Failure::Numerical(format!("standard output: {e}"))),
        }
    }
}

/// Follows `readings` for `scenario` (its duration is not used: the
/// stream decides), printing as `json` says.
pub fn execute(scenario: &Scenario, scenario_path: &Path, readings: &Path, json: bool) -> Res<()> {
    let at = format!("--readings {}", shown(readings));
    let setup = CheckedScenario::new(scenario)
        .map_err(|e| Failure::Input(format!("{}: {e}", scenario_path.display())))?;
    let input: Box<dyn Read> = if is_stdin(readings) {
        Box::new(io::stdin())
    } else {
        Box::new(
            File::open(readings).map_err(|e| Failure::Input(format!("{at}: cannot read: {e}")))?,
        )
    };
    let mut lines = Lines {
        input: BufReader::new(input),
        grows: !is_stdin(readings),
        partial: Vec::new(),
    };
    let read_fail = |e: io::Error| Failure::Input(format!("{at}: cannot be read: {e}"));
    let layout = Layout::new(&setup);
    let units = DofUnits::new(setup.truth.dofs.iter().map(|d| d.kind).collect());
    let Some(header) = lines.next().map_err(read_fail)? else {
        return Err(Failure::Input(format!(
            "{at}: the input is empty: expected a header row with the columns {}",
            layout.described()
        )));
    };
    let mut reader = RowReader::new(&header, &layout, setup.model.g())
        .map_err(|e| Failure::Input(format!("{at}: {e}")))?;
    // The rows show the truth columns the header names.
    let mut live = Live::new(setup, reader.truth_given())?;
    let names = live.column_names();
    let mut printer = Printer {
        out: io::stdout().lock(),
        keys: json.then(|| {
            names
                .iter()
                .map(|n| format!("{}:", serde_json::Value::from(n.as_str())))
                .collect()
        }),
        line: String::new(),
        failed: None,
    };
    if !json {
        printer.line = format!("{}\n", names.join(","));
        if let Err(e) = printer.out.write_all(printer.line.as_bytes()) {
            printer.failed = Some(e);
        }
    }
    printer.flush()?;
    while let Some(line) = lines.next().map_err(read_fail)? {
        if line.trim_ascii() == END_LINE {
            break;
        }
        let pushed = match reader.read(&line) {
            Ok(None) => continue,
            Ok(Some(t)) => live.push(t, &reader.values, &reader.truth, &mut |r| printer.row(r)),
            Err(e) => {
                live.skip();
                Err(e)
            }
        };
        match pushed {
            Ok(_) => {}
            Err(mbkf::Error::Invalid(list)) => {
                for p in list {
                    let path = if p.path.starts_with("row") {
                        p.path
                    } else {
                        format!("row {}, column {}", reader.row(), p.path)
                    };
                    eprintln!("mbkf observe --follow: skipped {path}: {}", p.message);
                }
            }
            Err(e) => {
                printer.flush()?;
                return Err(e.into());
            }
        }
        printer.flush()?;
    }
    let summary = live.close(&mut |r| printer.row(r))?;
    printer.flush()?;
    if summary.rows == 0 {
        return Err(Failure::Input(format!(
            "{at}: no row was read: expected one row per step with readings after the header"
        )));
    }
    if json {
        let text = serde_json::json!({ "summary": summary }).to_string();
        printer.line = format!("{text}\n");
        if let Err(e) = printer.out.write_all(printer.line.as_bytes()) {
            printer.failed = Some(e);
        }
        printer.flush()
    } else {
        eprint!("{}", described(&summary, &layout, &units));
        Ok(())
    }
}

/// The summary in words, on standard error after a CSV stream.
fn described(s: &LiveSummary, layout: &Layout, units: &DofUnits) -> String {
    let counts: Vec<String> = layout
        .labels
        .iter()
        .zip(&s.readings)
        .map(|(l, n)| format!("{l}: {n}"))
        .collect();
    let mut out = format!(
        "mbkf observe --follow: {} rows over {} s ({} steps; readings per sensor: {}); {} off the grid, {} replaced in their step, {} gap(s) (longest {} s), {} line(s) skipped\n",
        s.rows,
        s.duration,
        s.steps,
        counts.join(", "),
        s.off_grid,
        s.replaced,
        s.gaps,
        s.longest_gap,
        s.skipped
    );
    for m in &s.methods {
        let r = &m.rmse;
        if r.position.iter().chain(&r.velocity).any(|v| !v.is_nan()) {
            out.push_str(&format!(
                "  {} RMSE: position {:?} {}, velocity {:?} {}\n",
                m.method.name(),
                r.position,
                unit_of(units, Level::Position, r.position.len()),
                r.velocity,
                unit_of(units, Level::Velocity, r.velocity.len())
            ));
        }
    }
    out
}

/// The unit after a level's list of `g` RMSE: the DOFs' one unit, or each
/// DOF's in a list like the values' when they have both kinds.
fn unit_of(units: &DofUnits, level: Level, g: usize) -> String {
    match units.shared() {
        Some(_) => units.unit(0, level).to_string(),
        None => {
            let each: Vec<&str> = (0..g).map(|i| units.unit(i, level)).collect();
            format!("[{}]", each.join(", "))
        }
    }
}
