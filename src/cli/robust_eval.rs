//! `mbkf robust-eval`: the robust shaping rule's evaluation. AerrorEKF and
//! AerrorEKF_SH (`shapingRule: "robust"`) on the paper's eight sets and the
//! mixed sets on both presets, over seeds 1-10 (tuning) and 11-20
//! (judging), with per-DOF ratios and pass/fail against the criteria
//! (docs/RESULTS.md, "The robust rule on mixed sets").

use super::failure::{Failure, Res};
use super::flags::{Given, Timing, TIMING};
use super::output::print;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::scenario::Scenario;
use mbkf::model::linkage::presets;
use mbkf::study::mixed_sets::{preset_mixed_specs, MIXED_SETS};
use mbkf::study::robust_eval::{
    evaluation_pieces, evaluation_sets, robust_eval_markdown, run_compare_scenario,
    RobustEvaluation, SeedRange,
};
use rayon::prelude::*;
use std::time::Instant;

pub const EXAMPLES: &str = "Examples:
  mbkf robust-eval > robust-eval.md                 every set, seeds 1-10 and 11-20
  mbkf robust-eval --range tuning --mechanism five-bar --sets encoder,encoder/gyro-crank
  mbkf robust-eval --print-set encoder+gyro-coupler --mechanism four-bar   the set's sensors (JSON)";

#[derive(Args)]
pub struct RobustEvalArgs {
    /// Print JSON {results: [{mechanism, set, paper, range, seeds, dofs, sensorLabels, force, acceleration, position, lag1Excess, failures, misses}]}.
    #[arg(long)]
    json: bool,
    /// The paper's presets, comma-separated [default: four-bar,five-bar].
    #[arg(long, value_name = "LIST")]
    mechanism: Option<String>,
    /// Sets, comma-separated: the paper's (encoder, gyro-crank, gyro-coupler, accelerometers)
    /// and the mixed ones (see --print-set) [default: every set of each preset].
    #[arg(long, value_name = "LIST")]
    sets: Option<String>,
    /// Seeds: tuning (1-10), judging (11-20) or both [default: both].
    #[arg(long, value_name = "RANGE")]
    range: Option<String>,
    /// Print the sensors of a mixed set on the --mechanism (a scenario's "sensors" list) and exit.
    #[arg(long, value_name = "SET")]
    print_set: Option<String>,
    #[command(flatten)]
    timing: Timing,
}

fn list(text: Option<&str>) -> Option<Vec<String>> {
    text.map(|t| t.split(',').map(|s| s.trim().to_string()).collect())
}

pub fn execute(a: RobustEvalArgs) -> Res<()> {
    let mechanisms = list(a.mechanism.as_deref());
    if let Some(bad) = mechanisms
        .iter()
        .flatten()
        .find(|m| !presets::PAPER_NAMES.contains(&m.as_str()))
    {
        return Err(Failure::Input(format!(
            "--mechanism: unknown mechanism \"{bad}\"; the evaluation's presets are {}",
            presets::PAPER_NAMES.join(", ")
        )));
    }
    if let Some(name) = &a.print_set {
        let [mechanism] = mechanisms.as_deref().unwrap_or_default() else {
            return Err(Failure::Input(
                "--print-set: give one preset with --mechanism".into(),
            ));
        };
        let specs = preset_mixed_specs(name, mechanism)
            .map_err(|e| Failure::Input(format!("--print-set: {}", message(e))))?;
        return print(true, &specs, String::new);
    }
    let ranges = match a.range.as_deref() {
        None | Some("both") => SeedRange::BOTH.to_vec(),
        Some(t) => vec![SeedRange::from_name(t).ok_or_else(|| {
            Failure::Input(format!(
                "--range: unknown range \"{t}\"; they are tuning, judging, both"
            ))
        })?],
    };
    let all = evaluation_sets()?;
    let wanted = list(a.sets.as_deref());
    if let Some(bad) = wanted
        .iter()
        .flatten()
        .find(|s| !all.iter().any(|e| &e.set == *s))
    {
        let mut known: Vec<&str> = mbkf::model::sensors::SET_NAMES.to_vec();
        known.extend(MIXED_SETS.iter().map(|s| s.name));
        return Err(Failure::Input(format!(
            "--sets: unknown set \"{bad}\"; they are {}",
            known.join(", ")
        )));
    }
    let sets: Vec<_> = all
        .into_iter()
        .filter(|s| {
            mechanisms
                .as_ref()
                .map_or(true, |m| m.contains(&s.mechanism))
        })
        .filter(|s| wanted.as_ref().map_or(true, |w| w.contains(&s.set)))
        .collect();
    if sets.is_empty() {
        return Err(Failure::Input(
            "--sets: none of these sets is defined on these presets".into(),
        ));
    }
    let mut base = Scenario::default();
    let mut given = Given::default();
    given.apply(TIMING, &a.timing, &mut base)?;
    let pieces = evaluation_pieces(&sets, &ranges, &base);
    for p in &pieces {
        CheckedScenario::new(&p.scenario).map_err(|e| given.failure(e))?;
    }
    let started = Instant::now();
    let progress = Progress::new(pieces.len(), "robust-eval");
    let runs = pieces
        .par_iter()
        .map(|p| run_compare_scenario(&p.scenario, &mut progress.piece()))
        .collect::<Result<Vec<_>, _>>()?;
    progress.finish();
    let study = RobustEvaluation::from_runs(&sets, &pieces, &runs);
    eprintln!(
        "mbkf robust-eval: {} sets, {} scenarios in {:.1} s on {} threads; {} of {} results pass",
        sets.len(),
        pieces.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        study.results.iter().filter(|r| r.passes()).count(),
        study.results.len()
    );
    print(a.json, &study, || robust_eval_markdown(&study))
}

fn message(e: mbkf::Error) -> String {
    match &e {
        mbkf::Error::Invalid(list) => list
            .iter()
            .map(|f| f.message.clone())
            .collect::<Vec<_>>()
            .join("; "),
        _ => e.to_string(),
    }
}
