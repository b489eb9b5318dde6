//! What `mbkf run` says of when to trust its results: the observability of
//! the scenario's sensor set, a line before the tables and the field
//! `observability` of `--json` (docs/ALGORITHMS.md, "Observability").

use super::failure::Res;
use super::output::print;
use mbkf::experiment::result::RunResult;
use mbkf::experiment::simulation::Setup;
use mbkf::trust::{observability, Observability};
use serde::Serialize;

/// The run's result with its observability, as `--json` writes it.
#[derive(Serialize)]
struct WithObservability<'a> {
    #[serde(flatten)]
    result: &'a RunResult,
    /// `null` when the model's motion could not be linearized.
    observability: Option<Observability>,
}

/// Prints `result` as JSON with its `observability` field, or else the
/// observability's lines and then the text `table` makes.
pub fn print_run(json: bool, result: &RunResult, table: impl FnOnce() -> String) -> Res<()> {
    let (found, line) = match Setup::new(&result.scenario).and_then(|s| observability(&s)) {
        Ok(o) => {
            let line = o.text();
            (Some(o), line)
        }
        Err(e) => (None, format!("Observability: not computed ({e})\n")),
    };
    let value = WithObservability {
        result,
        observability: found,
    };
    print(json, &value, || format!("{line}\n{}", table()))
}
