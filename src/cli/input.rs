//! The files the tool reads: `-` is standard input (the Unix convention
//! for a file argument), and how messages name a file argument.

use super::failure::{Failure, Res};
use mbkf::experiment::scenario::Scenario;
use std::io::{self, Read};
use std::path::Path;

/// Whether the file argument is `-`, standard input.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// How messages name a file argument.
pub fn shown(path: &Path) -> String {
    if is_stdin(path) {
        "(standard input)".into()
    } else {
        path.display().to_string()
    }
}

/// The text of the file (or standard input); `what` names the argument
/// in the message when it cannot be read.
pub fn read_text(path: &Path, what: &str) -> Res<String> {
    let fail = |e: io::Error| Failure::Input(format!("{what} {}: cannot read: {e}", shown(path)));
    if is_stdin(path) {
        let mut text = String::new();
        io::stdin().lock().read_to_string(&mut text).map_err(fail)?;
        Ok(text)
    } else {
        std::fs::read_to_string(path).map_err(fail)
    }
}

/// A scenario file, its problems named by the file and the field
/// (`s.json: filter.mlWindow: ...`).
pub fn read_scenario(path: &Path) -> Res<Scenario> {
    let text = read_text(path, "scenario")?;
    Scenario::from_json(&text).map_err(|e| Failure::Input(format!("{}: {e}", shown(path))))
}
