//! `mbkf tune`: the plant-noise search of a method on a preset, the one
//! that gives the force-free methods their defaults
//! (`study/tuning.rs`; docs/RESULTS.md, "Which observer").

use super::failure::{Failure, Res};
use super::flags::{set_mechanism, Given, Timing, TIMING};
use super::output::print;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::observers::Method;
use mbkf::study::observers::run_compare_scenario;
use mbkf::study::tuning::{tune, tuning_markdown, TuneSpec};
use rayon::prelude::*;

pub const EXAMPLES: &str = "Examples:
  mbkf tune --method errorEKF_CF --mechanism four-bar
  mbkf tune --method errorEKF_EJ --mechanism five-bar --grid 0.1,1,10 --json";

#[derive(Args)]
pub struct TuneArgs {
    #[arg(long, help = method_help())]
    method: String,
    /// The preset whose paper scenario it is tuned on.
    #[arg(long, value_name = "PRESET")]
    mechanism: String,
    /// The plant noises to try, comma-separated [default: 1e-4 to 1e4 in half-decades].
    #[arg(long, value_name = "LIST")]
    grid: Option<String>,
    /// Print JSON {method, mechanism, sensors, unit, grid: [{plantNoise, score, rmse, failure}], chosen, judged, judgedScore}.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    timing: Timing,
}

fn method_help() -> String {
    format!("The method to tune ({})", Method::names())
}

pub fn execute(a: TuneArgs) -> Res<()> {
    let method = Method::from_name(a.method.trim()).ok_or_else(|| {
        Failure::Input(format!(
            "--method: unknown method \"{}\"; methods are {}",
            a.method,
            Method::names()
        ))
    })?;
    let mut spec = TuneSpec::new(method, &a.mechanism);
    let mut given = Given::default();
    set_mechanism(&mut spec.base, Some(&a.mechanism))?;
    given.apply(TIMING, &a.timing, &mut spec.base)?;
    if let Some(text) = &a.grid {
        spec.grid = text
            .split(',')
            .map(|s| match s.trim().parse::<f64>() {
                Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
                _ => Err(Failure::Input(format!(
                    "--grid: \"{}\" is not a positive plant noise",
                    s.trim()
                ))),
            })
            .collect::<Res<_>>()?;
    }
    Setup::new(&spec.trial(spec.grid[0], 1)).map_err(|e| given.failure(e))?;
    let mut run = |scenarios: &[Scenario]| {
        let progress = Progress::new(scenarios.len(), "tune");
        let runs = scenarios
            .par_iter()
            .map(|sc| run_compare_scenario(sc, &mut progress.piece()))
            .collect();
        progress.finish();
        runs
    };
    let tuning = tune(&spec, &mut run)?;
    print(a.json, &tuning, || tuning_markdown(&tuning))
}
