//! `mbkf compare`: which observer. Every chosen method on the chosen
//! presets and sensor sets (default: both presets, the paper's four sets,
//! every method), once per seed (docs/RESULTS.md, "Which observer").

use super::failure::{Failure, Res};
use super::flags::{parse_methods, Given, SeedsArg, Timing, TIMING};
use super::output::print;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::scenario::Scenario;
use mbkf::model::linkage::presets;
use mbkf::model::sensors::{all_set_names, SET_NAMES};
use mbkf::observers::Method;
use mbkf::study::compare::{run_compare_scenario, CompareSpec, ObserverComparison};
use mbkf::study::markdown::compare_markdown;
use rayon::prelude::*;
use std::time::Instant;

pub const EXAMPLES: &str = "Examples:
  mbkf compare > which-observer.md
  mbkf compare --mechanism four-bar --sensors encoder --method errorEKF,errorEKF_CF --seeds 3
  mbkf compare --duration 60 --warmup 10 --json";

#[derive(Args)]
pub struct CompareArgs {
    /// Print JSON {rows: [{mechanism, sensors, method, dofs, dofKinds (absent when every DOF is an angle), sensorLabels, seeds, rmse, lag1Autocorrelation, ksDistance, microsecondsPerStep, costRatio, lostTrack: [{seed, dof, time, reason}], inconsistentSeeds}], failures: [{mechanism, sensors, method, seed, time, reason}]}.
    #[arg(long)]
    json: bool,
    /// Presets, comma-separated (any preset) [default: the paper's, four-bar,five-bar].
    #[arg(long, value_name = "LIST")]
    mechanism: Option<String>,
    /// Sensor sets, comma-separated (piston too, on a slider preset) [default: the paper's four].
    #[arg(long, value_name = "LIST")]
    sensors: Option<String>,
    #[arg(long, value_name = "LIST", help = methods_help())]
    method: Option<String>,
    #[command(flatten)]
    seeds: SeedsArg,
    #[command(flatten)]
    timing: Timing,
}

fn methods_help() -> String {
    format!(
        "Methods ({}), comma-separated, all or paper [default: all]",
        Method::names()
    )
}

/// A comma-separated list of names from `known` (none given: `default`).
fn names(
    text: Option<&str>,
    known: &[&str],
    default: &[&str],
    flag: &str,
    what: &str,
) -> Res<Vec<String>> {
    let Some(text) = text else {
        return Ok(default.iter().map(|s| s.to_string()).collect());
    };
    text.split(',')
        .map(|s| {
            let s = s.trim();
            if known.contains(&s) {
                Ok(s.to_string())
            } else {
                Err(Failure::Input(format!(
                    "{flag}: unknown {what} \"{s}\"; they are {}",
                    known.join(", ")
                )))
            }
        })
        .collect()
}

pub fn execute(a: CompareArgs) -> Res<()> {
    let mut base = Scenario::default();
    let mut given = Given::default();
    given.apply(TIMING, &a.timing, &mut base)?;
    let spec = CompareSpec {
        mechanisms: names(
            a.mechanism.as_deref(),
            &presets::NAMES,
            &presets::PAPER_NAMES,
            "--mechanism",
            "mechanism",
        )?,
        sensors: names(
            a.sensors.as_deref(),
            &all_set_names().collect::<Vec<_>>(),
            &SET_NAMES,
            "--sensors",
            "sensor set",
        )?,
        methods: match &a.method {
            Some(t) => parse_methods(t)?,
            None => Method::all().collect(),
        },
        seeds: a.seeds.parse()?.unwrap_or_else(|| vec![1]),
        base,
    };
    let scenarios = spec.scenarios();
    for sc in &scenarios {
        CheckedScenario::new(sc).map_err(|e| given.failure(e))?;
    }
    let started = Instant::now();
    let progress = Progress::new(scenarios.len(), "compare");
    let runs = scenarios
        .par_iter()
        .map(|sc| run_compare_scenario(sc, &mut progress.piece()))
        .collect::<Result<Vec<_>, _>>()?;
    progress.finish();
    let study = ObserverComparison::from_runs(&runs);
    let lost: usize = study.rows.iter().map(|r| r.lost_track.len()).sum();
    eprintln!(
        "mbkf compare: {} scenarios x {} methods in {:.1} s on {} threads; {} failed, {} lost track (left out of their rows' figures)",
        scenarios.len(),
        spec.methods.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        study.failures.len(),
        lost
    );
    print(a.json, &study, || compare_markdown(&study))
}
