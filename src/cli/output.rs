//! What the tool writes: JSON or a text table on stdout, columns of
//! numbers as CSV or JSON, and the files it creates.

use super::failure::{output_error, Failure, Res};
use clap::ValueEnum;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The format of columns of numbers (`simulate --format`).
#[derive(Clone, Copy, ValueEnum)]
pub enum OutputFormat {
    Csv,
    Json,
}

/// Prints `value` as JSON (`--json`), or else the text `table` makes.
pub fn print(json: bool, value: &impl Serialize, table: impl FnOnce() -> String) -> Res<()> {
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    if json {
        serde_json::to_writer_pretty(&mut out, value).map_err(|e| output_error(e.into()))?;
        writeln!(out).map_err(output_error)?;
    } else {
        out.write_all(table().as_bytes()).map_err(output_error)?;
    }
    out.flush().map_err(output_error)
}

/// Prints named columns of `rows` numbers: CSV, or one JSON object of
/// arrays with the same keys in the same order.
pub fn print_columns(format: OutputFormat, cols: &[(String, Vec<f64>)], rows: usize) -> Res<()> {
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    match format {
        OutputFormat::Json => {
            serde_json::to_writer(&mut out, &Columns(cols)).map_err(|e| output_error(e.into()))?;
            writeln!(out).map_err(output_error)?;
        }
        OutputFormat::Csv => write_csv(
            &mut out,
            &cols
                .iter()
                .map(|(k, v)| (k.clone(), v.as_slice()))
                .collect::<Vec<_>>(),
            rows,
        )
        .map_err(output_error)?,
    }
    out.flush().map_err(output_error)
}

/// An object of named arrays, keys in order.
struct Columns<'a>(&'a [(String, Vec<f64>)]);

impl Serialize for Columns<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// A header of the column names, then `rows` lines; a value a column
/// lacks, or NaN, is written `NaN`.
pub fn write_csv(out: &mut dyn Write, cols: &[(String, &[f64])], rows: usize) -> io::Result<()> {
    let header: Vec<&str> = cols.iter().map(|(k, _)| k.as_str()).collect();
    writeln!(out, "{}", header.join(","))?;
    let mut line = String::new();
    for k in 0..rows {
        line.clear();
        for (c, (_, v)) in cols.iter().enumerate() {
            if c > 0 {
                line.push(',');
            }
            let x = v.get(k).copied().unwrap_or(f64::NAN);
            if x.is_nan() {
                line.push_str("NaN");
            } else {
                use std::fmt::Write as _;
                let _ = write!(line, "{x}");
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// A file to write, created before the work so that a bad path fails at
/// once; `flag` names it in the message.
pub fn create(path: &Path, flag: &str) -> Res<BufWriter<File>> {
    File::create(path)
        .map(BufWriter::new)
        .map_err(|e| Failure::Input(format!("{flag} {}: cannot create: {e}", path.display())))
}
