//! `mbkf paper`: the comparison of the paper's Section 3.2 (two mechanisms
//! x four sensor sets x its three methods), with the paper's values; with
//! `--seeds`, every scenario once per seed (and rule).

use super::failure::{Failure, Res};
use super::flags::{parse_rules, FieldFlag, Given, MethodArg, SeedsArg, Timing, METHOD, TIMING};
use super::output::print;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::run::RunResult;
use mbkf::experiment::scenario::Scenario;
use mbkf::filter::ShapingRule;
use mbkf::study::{self, seeds, PaperReference, PaperStudy};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

pub const EXAMPLES: &str = "Examples:
  mbkf paper > comparison.md
  mbkf paper --duration 60 --warmup 10 --json";

#[derive(Args)]
pub struct PaperArgs {
    /// Print JSON {rows: [{mechanism, sensors, method, dofs, sensorLabels, summary}], paperReference}.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    timing: Timing,
    #[command(flatten)]
    seeds: SeedsArg,
    /// Shaping rule of AerrorEKF_SH: paper (default) or robust; with --seeds also a list
    /// (paper,robust: AerrorEKF_SH once per rule).
    #[arg(long, value_name = "RULE")]
    shaping_rule: Option<String>,
    #[command(flatten)]
    method: MethodArg,
}

/// `paper`'s own field flag: the first rule (a list runs once per rule).
const PAPER: &[FieldFlag<PaperArgs>] = &[FieldFlag {
    flag: "--shaping-rule",
    field: "filter.shapingRule",
    apply: |a, sc| {
        let Some(t) = &a.shaping_rule else {
            return Ok(false);
        };
        sc.filter.shaping_rule = parse_rules(t)?[0];
        Ok(true)
    },
}];

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PaperOutput<'a> {
    #[serde(flatten)]
    study: &'a PaperStudy,
    paper_reference: PaperReference,
}

/// The paper's scenarios with the flags applied.
pub fn scenarios(a: &PaperArgs) -> Res<(Vec<Scenario>, Given)> {
    let mut scenarios = study::paper_scenarios();
    let mut given = Given::default();
    for sc in &mut scenarios {
        given.apply(PAPER, a, sc)?;
        given.apply(METHOD, &a.method, sc)?;
        given.apply(TIMING, &a.timing, sc)?;
    }
    Ok((scenarios, given))
}

pub fn execute(a: PaperArgs) -> Res<()> {
    let (scenarios, given) = scenarios(&a)?;
    let rules = match &a.shaping_rule {
        Some(t) => parse_rules(t)?,
        None => vec![ShapingRule::PAPER],
    };
    let seeds = a.seeds.parse()?;
    if seeds.is_none() && rules.len() > 1 {
        return Err(Failure::Input(
            "--shaping-rule: a list of rules needs --seeds (the rows name their rule there)".into(),
        ));
    }
    for sc in &scenarios {
        CheckedScenario::new(sc).map_err(|e| given.failure(e))?;
    }
    if let Some(seeds) = seeds {
        return execute_seeds(&a, &scenarios, &seeds, &rules);
    }
    let started = Instant::now();
    let study = PaperStudy::from_runs(&run_all(&scenarios)?);
    eprintln!(
        "mbkf paper: {} method runs ({} scenarios) in {:.1} s on {} threads",
        study.rows.len(),
        scenarios.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let output = PaperOutput {
        study: &study,
        paper_reference: study::paper_reference(),
    };
    print(a.json, &output, || study::paper_markdown(&study))
}

/// `paper --seeds`: the (validated) scenarios once per seed and rule.
fn execute_seeds(
    a: &PaperArgs,
    base: &[Scenario],
    seeds: &[u32],
    rules: &[ShapingRule],
) -> Res<()> {
    let scenarios = seeds::seeded_scenarios(base, seeds, rules);
    let started = Instant::now();
    let study = seeds::SeedsStudy::from_runs(seeds, &run_all(&scenarios)?)?;
    eprintln!(
        "mbkf paper: {} scenario runs ({} seeds) in {:.1} s on {} threads",
        scenarios.len(),
        seeds.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    print(a.json, &study, || seeds::seeds_markdown(&study))
}

/// Every scenario's run, in parallel, one piece of the progress bar each.
fn run_all(scenarios: &[Scenario]) -> Result<Vec<RunResult>, mbkf::Error> {
    let progress = Progress::new(scenarios.len(), "paper");
    let results = scenarios
        .par_iter()
        .map(|sc| study::run_paper_scenario(sc, &mut progress.piece()))
        .collect();
    progress.finish();
    results
}
