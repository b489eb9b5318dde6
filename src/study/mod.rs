//! The paper's studies, one file per concern (a subcommand's study is
//! named for it):
//!
//! - `paper.rs`: Section 3.2, both mechanisms x the four sensor sets
//!   x the three methods (`mbkf paper`);
//! - `window.rs`: Section 3.1, the window study (Tables 4-5, `mbkf sweep`);
//! - `reference.rs`: the values the paper reports, the one table of them;
//! - `seeds.rs`: statistics of both studies over noise seeds;
//! - `compare.rs`: which observer, every method compared on the same
//!   scenarios (`mbkf compare`); `tuning/`: the plant-noise search
//!   (`mbkf tune`);
//! - `mixed_sets.rs`: sensor sets of two kinds; `robust_eval.rs`: the
//!   robust shaping rule on them and on the paper's sets (`mbkf robust-eval`);
//! - `units.rs`: the units of the DOFs' levels, from each DOF's kind;
//! - `report.rs`: the one table model (columns, cells, number format),
//!   written as Markdown, JSON and CSV;
//! - `markdown.rs`: the studies as Markdown (the CLI, the wasm API,
//!   docs/RESULTS.md);
//! - `tables/` and `claims.rs`: the page's Paper view (its tables, the
//!   paper's claims checked on the runs, the comparison CSV).
//!
//! Nothing here spawns threads, touches files or reads a clock: every
//! function takes a [`Monitor`](crate::experiment::run::Monitor), and the
//! independent pieces (the scenarios of [`paper_scenarios`], the cells of a
//! sweep) are exposed separately so that the caller may run them in
//! parallel. [`run_paper`] and [`run_sweep`] run everything in sequence
//! (for WebAssembly).

pub mod claims;
pub mod compare;
pub mod markdown;
pub mod mixed_sets;
pub mod paper;
pub mod reference;
pub mod report;
pub mod robust_eval;
pub mod seeds;
pub mod tables;
pub mod tuning;
pub mod units;
pub mod window;

pub use markdown::{paper_markdown, sweep_markdown};
pub use paper::{paper_scenarios, run_paper, run_paper_scenario, PaperRow, PaperStudy};
pub use reference::{paper_reference, PaperReference, ReferenceCost, ReferenceSweep};
pub use report::{corr4, markdown_table, sig3};
pub use window::{
    assemble_sweep, check_windows, default_options, run_sweep, summarize, sweep_cell,
    sweep_reference, sweep_scenario, sweep_simulations, Sweep, SweepCell,
};

use crate::experiment::scenario::{Mechanism, Scenario, Sensors};

/// Shaping-filter windows n of the window study (rows of Tables 4-5).
pub const SWEEP_SH: [usize; 4] = [50, 250, 500, 750];
/// ML windows N of the window study (columns of Tables 4-5).
pub const SWEEP_ML: [usize; 3] = [50, 250, 500];
/// The paper's mechanisms, in the order of its figures.
pub const PAPER_MECHANISMS: [&str; 2] = crate::model::linkage::presets::PAPER_NAMES;
/// Histories kept per series by the paper runs (they only need summaries).
pub const PAPER_HISTORY_POINTS: usize = 2;

/// The name of a scenario's mechanism (a preset name or the description's).
pub fn mechanism_name(sc: &Scenario) -> String {
    match &sc.mechanism {
        Mechanism::Preset(name) => name.clone(),
        Mechanism::Custom(d) if !d.name.is_empty() => d.name.clone(),
        Mechanism::Custom(_) => "custom".into(),
    }
}

/// The name of a scenario's sensor set ("custom" for a list).
pub fn sensors_name(sc: &Scenario) -> String {
    match &sc.sensors {
        Sensors::Named(name) => name.clone(),
        Sensors::Custom(_) => "custom".into(),
    }
}
/// The column of one RMSE level and DOF, e.g. "position crank (rad)":
/// the DOF named only when the linkage has `several`, the unit when given.
pub(crate) fn level_column(name: &str, dof: &str, several: bool, unit: Option<&str>) -> String {
    let column = if several {
        format!("{name} {dof}")
    } else {
        name.to_string()
    };
    match unit {
        Some(unit) => format!("{column} ({unit})"),
        None => column,
    }
}
