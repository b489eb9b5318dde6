//! The WebAssembly API (wasm-bindgen): the same core and scenario format
//! as the CLI, for the browser, bundlers and Node. See `docs/API.md`.
//!
//! - Structured values (scenarios, presets, summaries) cross the boundary
//!   as plain JS objects (camelCase, the same as the JSON).
//! - Long series (histories, periodograms) cross as `Float64Array`s.
//! - Every failure is thrown as a JS `Error` whose message names the
//!   field; invalid input also carries `kind` and a `problems` array of
//!   `{path, message}`. Input is validated so that no panic can happen;
//!   `console_error_panic_hook` is installed once as a safety net.
//!
//! Scenarios given as objects are turned into JSON (`JSON.stringify`, with
//! non-finite numbers kept as the strings "NaN"/"Infinity" so that their
//! error names the field) and parsed by the CLI's parser
//! (`Scenario::parse`): unknown fields are rejected and the numbers are
//! exactly those the native build reads from the same JSON.
//!
//! The modules, one concern each; this file only lists them.

mod api;
mod convert;
mod linkage_check;
mod live;
pub mod observe;
mod presets;
mod progress;
mod seeds;
mod session;
mod tables;
mod trust;
mod tune;

pub use api::*;
pub use convert::{run_result_to_js, MethodNameArg, ProgressCallback, RunOptionsArg, SweepGridArg};
pub use linkage_check::check_linkage;
pub use live::LiveObserver;
pub use seeds::{seeded_scenarios, seeds_study};
pub use session::Session;
pub use tables::paper_tables;
pub use trust::observability;
pub use tune::{tune_scenario, TuneOptionsArg};

// The TypeScript definitions of the structured values (appended to
// mbkf.d.ts; tests/npm type-checks them with tsc).
#[wasm_bindgen::prelude::wasm_bindgen(typescript_custom_section)]
const TYPESCRIPT: &str = concat!(
    include_str!("types.d.ts"),
    "\n",
    include_str!("types-studies.d.ts")
);
