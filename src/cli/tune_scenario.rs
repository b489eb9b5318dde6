//! `mbkf tune SCENARIO.json` (or `-`): every chosen method tuned on the
//! user's scenario (`study/tuning/scenario.rs`), on its simulated readings
//! or, with `--readings FILE.csv`, on recorded ones; prints the values
//! tried and chosen, then the scenario patch; `--write` merges the patch
//! into the file.

use super::failure::{Failure, Res};
use super::flags::{Given, TIMING};
use super::input::{is_stdin, read_text, shown};
use super::output::print;
use super::progress::Progress;
use super::tune::TuneArgs;
use mbkf::experiment::readings;
use mbkf::experiment::run::Monitor;
use mbkf::experiment::scenario::Scenario;
use mbkf::observers::Method;
use mbkf::study::compare::run_compare_scenario;
use mbkf::study::tuning::likelihood::{check_sensors_read, outcomes_on_readings};
use mbkf::study::tuning::scenario::{
    merge_patch, outcomes_of, tune_scenario, Outcome, ScenarioSearch, ScenarioTuning,
};
use mbkf::study::tuning::scenario_markdown;
use rayon::prelude::*;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

pub fn execute(a: TuneArgs) -> Res<()> {
    let path = a.scenario.clone().expect("the scenario form");
    if a.write && is_stdin(&path) {
        return Err(Failure::Input(
            "--write: the scenario comes from standard input: give a file to write to".into(),
        ));
    }
    let text = read_text(&path, "scenario")?;
    let named = |e: mbkf::Error| Failure::Input(format!("{}: {e}", shown(&path)));
    let mut scenario = Scenario::from_json(&text).map_err(named)?;
    let mut given = Given::default();
    given.apply(TIMING, &a.timing, &mut scenario)?;
    let methods = chosen_methods(a.method.as_deref(), &scenario)?;
    let mut run = |batch: &[Scenario]| -> mbkf::Result<Vec<Vec<Outcome>>> {
        let progress = Progress::new(batch.len(), "tune");
        let runs: mbkf::Result<Vec<_>> = batch
            .par_iter()
            .map(|sc| run_compare_scenario(sc, &mut progress.piece()).map(|r| outcomes_of(&r)))
            .collect();
        progress.finish();
        runs
    };
    let tuning = match &a.readings {
        None => {
            let mut search = ScenarioSearch::new(&scenario, &methods, false)
                .map_err(|e| given.failure(e))
                .map_err(|f| renamed(f, &path))?;
            tune_scenario(&mut search, &mut run)?
        }
        Some(csv) => on_readings(&scenario, &methods, csv, &path)?,
    };
    if a.write {
        write_patch(&path, &text, &tuning, &scenario.methods)?;
    }
    print(a.json, &tuning, || scenario_markdown(&tuning))
}

/// A failure of the scenario named by its file.
fn renamed(f: Failure, path: &Path) -> Failure {
    match f {
        Failure::Input(m) => Failure::Input(format!("{}: {m}", shown(path))),
        other => other,
    }
}

/// `--method`: `all` (or absent) for every method of the scenario, else a
/// list of them.
fn chosen_methods(arg: Option<&str>, scenario: &Scenario) -> Res<Vec<Method>> {
    let arg = arg.unwrap_or("all").trim();
    if arg == "all" {
        return Ok(Vec::new());
    }
    arg.split(',')
        .map(str::trim)
        .map(|name| {
            let m = Method::from_name(name).ok_or_else(|| {
                Failure::Input(format!(
                    "--method: unknown method \"{name}\"; methods are all, {}",
                    Method::names()
                ))
            })?;
            if !scenario.methods.contains(&m) {
                return Err(Failure::Input(format!(
                    "--method: {name} is not a method of the scenario ({}): add it to its methods to tune it",
                    scenario.methods.iter().map(|m| m.name()).collect::<Vec<_>>().join(", ")
                )));
            }
            Ok(m)
        })
        .collect()
}

/// The search on the recorded readings of `csv`, scored by the
/// innovations' likelihood.
fn on_readings(
    scenario: &Scenario,
    methods: &[Method],
    csv: &Path,
    path: &Path,
) -> Res<ScenarioTuning> {
    let at = format!("--readings {}", csv.display());
    let file = File::open(csv).map_err(|e| Failure::Input(format!("{at}: cannot read: {e}")))?;
    let read = readings::read(scenario, BufReader::new(file), &mut |_| true);
    let (setup, data) = read.map_err(|e| {
        let file_problem = matches!(&e, mbkf::Error::Invalid(list)
            if list.iter().any(|f| f.path.starts_with("row") || f.path == "readings"));
        Failure::Input(if file_problem {
            format!("{at}: {e}")
        } else {
            format!("{}: {e}", shown(path))
        })
    })?;
    check_sensors_read(&setup, &data).map_err(|e| Failure::Input(format!("{at}: {e}")))?;
    let mut search = ScenarioSearch::new(&setup.scenario, methods, true)
        .map_err(|e| Failure::Input(format!("{}: {e}", shown(path))))?;
    let mut run = |batch: &[Scenario]| -> mbkf::Result<Vec<Vec<Outcome>>> {
        let progress = Progress::new(batch.len(), "tune");
        let runs = batch
            .par_iter()
            .map(|sc| {
                let mut piece = progress.piece();
                let out = outcomes_on_readings(&setup, &data, sc, &mut piece);
                piece.progress(1.0, "done");
                out
            })
            .collect();
        progress.finish();
        runs
    };
    Ok(tune_scenario(&mut search, &mut run)?)
}

/// Merges the patch into the scenario file, every other field kept.
fn write_patch(path: &Path, text: &str, t: &ScenarioTuning, methods: &[Method]) -> Res<()> {
    let mut file: serde_json::Value =
        serde_json::from_str(text).map_err(|e| Failure::Input(format!("{}: {e}", shown(path))))?;
    merge_patch(&mut file, &t.patch, methods);
    let out = serde_json::to_string_pretty(&file).expect("JSON serializes") + "\n";
    std::fs::write(path, out)
        .map_err(|e| Failure::Input(format!("--write {}: cannot write: {e}", path.display())))
}
