//! The `mbkf` command-line tool: simulate a linkage, run the observers on a
//! scenario, and reproduce the paper's studies (Sections 3.1 and 3.2).
//!
//! One file per subcommand (its arguments, help texts and `execute`);
//! the parts they share: `flags.rs` (the flags that set scenario fields),
//! `input.rs` (files and standard input), `output.rs` (JSON, tables, CSV),
//! `history.rs` (the history CSV), `progress.rs` (the progress bar) and
//! `failure.rs` (errors and exit codes: 0 success, 2 bad input, 1
//! numerical failure).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod compare;
mod completions;
mod failure;
mod flags;
mod follow;
mod history;
mod input;
mod observe;
mod output;
mod paper;
mod progress;
mod robust_eval;
mod run;
mod schema;
mod simulate;
mod sweep;
#[cfg(test)]
mod tests;
mod trust;
mod tune;
mod tune_scenario;

#[derive(Parser)]
#[command(
    name = "mbkf",
    version,
    about = "State and force observers (errorEKF, AerrorEKF, AerrorEKF_SH) on planar multibody linkages",
    long_about = "State and force observers (errorEKF, AerrorEKF, AerrorEKF_SH) on planar multibody linkages: \
the three-simulation method of Rodriguez, Sanjurjo and Naya (Sensors 2025).\n\n\
Exit codes: 0 success, 2 bad input (the message names the field), 1 numerical failure.\n\n\
A file argument `-` is standard input.",
    after_help = "Examples:\n  \
mbkf run                                   the paper's default scenario, as a table\n  \
mbkf run --print-default-scenario > s.json && mbkf run s.json\n  \
mbkf run - < s.json                        the scenario from standard input\n  \
mbkf completions bash > ~/.local/share/bash-completion/completions/mbkf"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a linkage (ground truth or model with errors) and print its trajectory.
    #[command(after_help = simulate::EXAMPLES)]
    Simulate(simulate::SimulateArgs),
    /// Run the observers on a scenario (the paper's default: four-bar, encoder, its three methods, 180 s).
    #[command(after_help = run::EXAMPLES, after_long_help = run::LONG_HELP)]
    Run(run::RunArgs),
    /// The comparison of the paper's Section 3.2: 2 mechanisms x 4 sensor sets x 3 methods.
    #[command(after_help = paper::EXAMPLES)]
    Paper(paper::PaperArgs),
    /// The window study of the paper's Section 3.1 (Tables 4-5): SH {50,250,500,750} x ML {50,250,500}.
    #[command(after_help = sweep::EXAMPLES)]
    Sweep(sweep::SweepArgs),
    /// Which observer: every method on both presets and the paper's four sensor sets, over seeds.
    #[command(after_help = compare::EXAMPLES)]
    Compare(compare::CompareArgs),
    /// The robust shaping rule's evaluation: AerrorEKF and AerrorEKF_SH (robust) on the paper's and the mixed sensor sets, seeds 1-10 and 11-20, pass/fail.
    #[command(name = "robust-eval", after_help = robust_eval::EXAMPLES)]
    RobustEval(robust_eval::RobustEvalArgs),
    /// The plant-noise search of a method on a preset (its default's origin).
    #[command(after_help = tune::EXAMPLES)]
    Tune(tune::TuneArgs),
    /// Run the scenario's methods on recorded readings (CSV): a real mechanism's sensors.
    #[command(after_long_help = observe::READINGS_FORMAT)]
    Observe(observe::ObserveArgs),
    /// Print the JSON Schema of the scenario format (docs/scenario.schema.json).
    #[command(after_help = schema::EXAMPLES)]
    Schema,
    /// Print a shell completion script.
    #[command(after_help = completions::EXAMPLES)]
    Completions(completions::CompletionsArgs),
}

pub fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Simulate(a) => simulate::execute(a),
        Command::Run(a) => run::execute(a),
        Command::Paper(a) => paper::execute(a),
        Command::Sweep(a) => sweep::execute(a),
        Command::Compare(a) => compare::execute(a),
        Command::RobustEval(a) => robust_eval::execute(a),
        Command::Tune(a) => tune::execute(a),
        Command::Observe(a) => observe::execute(a),
        Command::Schema => schema::execute(),
        Command::Completions(a) => completions::execute(a),
    };
    failure::exit_code(result)
}
