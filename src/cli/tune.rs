//! `mbkf tune`: the plant-noise search of a method on a preset, the one
//! that gives the force-free methods their defaults
//! (`study/tuning/mod.rs`; docs/RESULTS.md, "Which observer"), and with
//! `--reading-time` the same search of CEKF's reading time on a sensor set;
//! `mbkf tune SCENARIO.json` tunes every chosen method on the user's own
//! scenario (`tune_scenario.rs`).

use super::failure::{Failure, Res};
use super::flags::{set_mechanism, Given, Timing, TIMING};
use super::output::print;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::scenario::Scenario;
use mbkf::model::linkage::presets;
use mbkf::model::sensors::all_set_names;
use mbkf::observers::Method;
use mbkf::study::compare::run_compare_scenario;
use mbkf::study::tuning::{tune, tuning_markdown, TuneSpec};
use rayon::prelude::*;
use std::path::PathBuf;

pub const EXAMPLES: &str = "Examples:
  mbkf tune my-linkage.json
  mbkf tune my-linkage.json --method DEKF,UKF --write
  mbkf tune recorded.json --readings recorded.csv
  mbkf tune --method errorEKF_CF --mechanism four-bar
  mbkf tune --method errorEKF_EJ --mechanism five-bar --grid 0.1,1,10 --json
  mbkf tune --method CEKF --mechanism four-bar --reading-time --sensors gyro-crank,gyro-coupler";

#[derive(Args)]
pub struct TuneArgs {
    /// A scenario file (`-`: standard input) to tune every chosen method on: its linkage, sensors and model errors [the other form: --mechanism].
    #[arg(value_name = "SCENARIO.json", conflicts_with_all = ["mechanism", "grid", "reading_time", "sensors"])]
    pub(super) scenario: Option<PathBuf>,
    #[arg(long, help = method_help())]
    pub(super) method: Option<String>,
    /// The preset whose paper scenario it is tuned on.
    #[arg(long, value_name = "PRESET", required_unless_present = "scenario")]
    mechanism: Option<String>,
    /// With SCENARIO: tune on these recorded readings (CSV, as `mbkf observe`), scored by the innovations' negative log-likelihood.
    #[arg(long, value_name = "FILE.csv", requires = "scenario")]
    pub(super) readings: Option<PathBuf>,
    /// With SCENARIO (a file, not `-`): merge the chosen values into it, keeping every other field.
    #[arg(long, requires = "scenario")]
    pub(super) write: bool,
    /// The values to try, comma-separated [default: plant noises 1e-4 to 1e4, reading times 1 to 1e5 s, in half-decades].
    #[arg(long, value_name = "LIST")]
    grid: Option<String>,
    /// Search CEKF's and CEKF_TR's reading time filter.readingTime (s) instead of the plant noise (the plant noise at the method's default).
    #[arg(long)]
    reading_time: bool,
    /// Named sensor sets, comma-separated (encoder, gyro-crank, gyro-coupler, accelerometers; piston on a slider preset): a value's score is the geometric mean of its scores on them [default: the preset's default set, encoder on every preset].
    #[arg(long, value_name = "LIST")]
    sensors: Option<String>,
    /// Print JSON: with --mechanism {method, mechanism, sensors, tuned, unit, grid: [{value, score, rmse, failure}], chosen, judged, judgedScore}; with SCENARIO {score, methods: [{method, plantNoise, readingTime, judged, judgedScore}], patch, runs}.
    #[arg(long)]
    pub(super) json: bool,
    #[command(flatten)]
    pub(super) timing: Timing,
}

fn method_help() -> String {
    format!(
        "The method to tune ({}); with SCENARIO: `all` (the default: every method of the scenario) or a comma-separated list of the scenario's methods",
        Method::names()
    )
}

pub fn execute(a: TuneArgs) -> Res<()> {
    if a.scenario.is_some() {
        return super::tune_scenario::execute(a);
    }
    let (Some(method), Some(mechanism)) = (a.method.as_deref(), a.mechanism.as_deref()) else {
        return Err(Failure::Input(
            "--method: give the method to tune on the preset (--mechanism)".into(),
        ));
    };
    let method = Method::from_name(method.trim()).ok_or_else(|| {
        Failure::Input(format!(
            "--method: unknown method \"{}\"; methods are {}",
            method,
            Method::names()
        ))
    })?;
    let sets: Vec<&str> = a
        .sensors
        .as_deref()
        .or_else(|| presets::preset(mechanism).map(|p| p.default_sensors))
        .unwrap_or("encoder")
        .split(',')
        .map(str::trim)
        .collect();
    if let Some(bad) = sets.iter().find(|s| !all_set_names().any(|n| n == **s)) {
        return Err(Failure::Input(format!(
            "--sensors: unknown sensor set \"{bad}\"; sets are {}",
            all_set_names().collect::<Vec<_>>().join(", ")
        )));
    }
    let mut spec = if a.reading_time {
        TuneSpec::reading_time(method, mechanism, &sets)
    } else {
        let mut spec = TuneSpec::new(method, mechanism);
        spec.sets = sets.iter().map(|s| s.to_string()).collect();
        spec
    };
    let mut given = Given::default();
    set_mechanism(&mut spec.base, Some(mechanism))?;
    given.apply(TIMING, &a.timing, &mut spec.base)?;
    if let Some(text) = &a.grid {
        spec.grid = text
            .split(',')
            .map(|s| match s.trim().parse::<f64>() {
                Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
                _ => Err(Failure::Input(format!(
                    "--grid: \"{}\" is not a positive value",
                    s.trim()
                ))),
            })
            .collect::<Res<_>>()?;
    }
    for base in spec.bases() {
        CheckedScenario::new(&spec.trial_on(&base, spec.grid[0], 1))
            .map_err(|e| given.failure(e))?;
    }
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
