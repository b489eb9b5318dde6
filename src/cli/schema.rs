//! `mbkf schema`: the JSON Schema of the scenario format, as published in
//! docs/scenario.schema.json.

use super::failure::Res;
use super::output::print;

pub const EXAMPLES: &str = "Examples:
  mbkf schema > scenario.schema.json
  In a scenario file, editors that read JSON Schema (VS Code: \"json.schemas\") can map
  *.scenario.json to it for completion and range checks.";

pub fn execute() -> Res<()> {
    print(
        true,
        &mbkf::experiment::scenario::json_schema(),
        String::new,
    )
}
