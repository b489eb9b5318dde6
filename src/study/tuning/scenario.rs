//! Tuning on any scenario (`mbkf tune SCENARIO.json`, wasm
//! `tuneScenario`; docs/ALGORITHMS.md, "Tuning on any scenario"): every
//! chosen method's `filter.plantNoise`, and CEKF's and CEKF_TR's
//! `filter.readingTime` after it, each by the coarse-to-fine search of
//! `search.rs`, on the user's own linkage, sensors and model errors.
//!
//! - The reference is the scenario as given: each method at its own
//!   starting values (its key, the number, or the tuned default) on the
//!   same readings. A value's score is the geometric mean over the DOFs
//!   and the levels of `RMSE / RMSE_reference` on [`TUNING_SEED`] (1: as
//!   good as the start); on recorded readings, where there is no truth,
//!   the innovations' negative log-likelihood (`likelihood.rs`).
//! - One scenario run tries a value of every method at once (per-method
//!   values), so a round costs as many runs as it has values per method.
//! - The choice is judged on [`JUDGING_SEEDS`] against the reference on
//!   each seed (not on recorded readings: one record).
//!
//! [`ScenarioSearch`] only proposes batches of scenarios and reads their
//! outcomes: the CLI runs a batch in parallel, the wasm API one run at a
//! time between its progress reports.

use super::search::{LogSearch, Tried};
use super::{score, Tuned, JUDGING_SEEDS, READING_TIME_GRID, TUNING_GRID, TUNING_SEED};
use crate::error::{Error, Result};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::run::Rmse;
use crate::experiment::scenario::{takes_reading_time, PerMethod, Scenario};
use crate::observers::Method;
use crate::study::compare::CompareRun;
use crate::study::seeds::Stat;
use crate::study::units::DofUnits;
use serde::Serialize;

/// What one method's run gives the search.
#[derive(Debug, Clone, PartialEq)]
pub enum Measure {
    /// Its RMSE against the ground truth.
    Rmse(Rmse),
    /// The innovations' negative log-likelihood on recorded readings.
    Nll(f64),
}

/// One method's outcome in a run (`Err`: why it failed).
pub type Outcome = std::result::Result<Measure, String>;

/// Each scenario's outcomes of a batch (one list per scenario).
pub type BatchOutcomes = Vec<Vec<Outcome>>;

/// Values of some methods, by index into the search's methods.
type Values = Vec<(usize, f64)>;

/// Each method's outcome of a compared run, in its scenario's order.
pub fn outcomes_of(run: &CompareRun) -> Vec<Outcome> {
    run.results
        .iter()
        .map(|r| match r {
            Ok(s) => Ok(Measure::Rmse(s.rmse.clone())),
            Err(f) => Err(format!("at t = {:.3} s: {}", f.time, f.reason)),
        })
        .collect()
}

/// The search of one field of one method, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FieldTuning {
    pub tuned: Tuned,
    pub unit: String,
    /// The value the scenario starts from (`None`: the tuned reading time
    /// of each sensor kind).
    pub start: Option<f64>,
    /// Every value tried on the tuning seed, in order.
    pub tried: Vec<Tried>,
    pub chosen: f64,
}

/// One method's tuning.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodTuning {
    pub method: Method,
    pub plant_noise: FieldTuning,
    /// CEKF and CEKF_TR only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reading_time: Option<FieldTuning>,
    /// The chosen values' score on each judging seed (`None`: failed);
    /// empty on recorded readings.
    pub judged: Vec<(u32, Option<f64>)>,
    /// Mean and std of the judged scores that completed.
    pub judged_score: Option<Stat>,
}

/// The result: each method's search and the scenario patch of the chosen
/// values (`{"filter": {"plantNoise": {...}, "readingTime": {...}}}`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ScenarioTuning {
    /// "rmse" (against the reference) or "nll" (recorded readings).
    pub score: &'static str,
    pub methods: Vec<MethodTuning>,
    pub patch: serde_json::Value,
    /// Scenario runs made.
    pub runs: usize,
}

/// What a scenario of a batch is for.
#[derive(Debug, Clone)]
enum Slot {
    /// The scenario's own values on a seed.
    Reference(u32),
    /// Values of `tuned` on the tuning seed: (method index, value).
    Trial(Tuned, Vec<(usize, f64)>),
    /// The chosen values on a judging seed.
    Judge(u32),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    Start,
    Searching(Tuned),
    Judging,
    Done,
}

#[derive(Debug, Clone)]
struct MethodState {
    method: Method,
    start_plant: f64,
    plant: LogSearch,
    reading: Option<LogSearch>,
    chosen_plant: Option<f64>,
    chosen_reading: Option<f64>,
    judged: Vec<(u32, Option<f64>)>,
}

/// The search over a scenario, batch by batch.
#[derive(Debug, Clone)]
pub struct ScenarioSearch {
    base: Scenario,
    /// On recorded readings: scores are likelihoods, no judging seeds.
    recorded: bool,
    states: Vec<MethodState>,
    stage: Stage,
    pending: Vec<Slot>,
    /// (seed, each method's reference outcome).
    references: Vec<(u32, Vec<Outcome>)>,
    runs: usize,
}

impl ScenarioSearch {
    /// The search of `methods` (each one of `base.methods`; empty: all of
    /// them) on `base`, checked here; `recorded`: on recorded readings.
    pub fn new(base: &Scenario, methods: &[Method], recorded: bool) -> Result<Self> {
        let setup = CheckedScenario::new(base)?;
        for m in methods {
            if !base.methods.contains(m) {
                return Err(Error::field(
                    "methods",
                    format!(
                        "{} is not a method of the scenario ({}): add it to its methods to tune it",
                        m.name(),
                        names(&base.methods)
                    ),
                ));
            }
        }
        let chosen: Vec<Method> = base
            .methods
            .iter()
            .copied()
            .filter(|m| methods.is_empty() || methods.contains(m))
            .collect();
        let range = |g: &[f64]| LogSearch::new(g[0], g[g.len() - 1]);
        let states = chosen
            .iter()
            .map(|&method| MethodState {
                method,
                start_plant: setup.plant_noise_of(method),
                plant: range(&TUNING_GRID),
                reading: takes_reading_time(method).then(|| range(&READING_TIME_GRID)),
                chosen_plant: None,
                chosen_reading: None,
                judged: Vec::new(),
            })
            .collect();
        Ok(Self {
            base: base.clone(),
            recorded,
            states,
            stage: Stage::Start,
            pending: Vec::new(),
            references: Vec::new(),
            runs: 0,
        })
    }

    /// The next batch of scenarios to run (`None`: the search is over).
    pub fn next_batch(&mut self) -> Option<Vec<Scenario>> {
        let mut slots = Vec::new();
        if self.stage == Stage::Start {
            let seeds: Vec<u32> = if self.recorded {
                vec![self.base.seed]
            } else {
                std::iter::once(TUNING_SEED).chain(JUDGING_SEEDS).collect()
            };
            slots.extend(seeds.into_iter().map(Slot::Reference));
            self.stage = Stage::Searching(Tuned::PlantNoise);
        }
        while let Stage::Searching(tuned) = self.stage {
            let rounds: Vec<Vec<f64>> = self
                .states
                .iter_mut()
                .map(|s| match tuned {
                    Tuned::PlantNoise => s.plant.next_round(),
                    Tuned::ReadingTime => {
                        s.reading.as_mut().map_or_else(Vec::new, |r| r.next_round())
                    }
                })
                .collect();
            let width = rounds.iter().map(Vec::len).max().unwrap_or(0);
            if width > 0 {
                for j in 0..width {
                    let values = (rounds.iter().enumerate())
                        .filter_map(|(i, r)| r.get(j).map(|&v| (i, v)))
                        .collect();
                    slots.push(Slot::Trial(tuned, values));
                }
                break;
            }
            // The stage is over once no method has a value left to try
            // (its choices are taken when its outcomes are recorded).
            self.stage = match tuned {
                Tuned::PlantNoise if self.states.iter().any(|s| s.reading.is_some()) => {
                    Stage::Searching(Tuned::ReadingTime)
                }
                _ if self.recorded => Stage::Done,
                _ => Stage::Judging,
            };
        }
        if slots.is_empty() && self.stage == Stage::Judging {
            slots.extend(JUDGING_SEEDS.map(Slot::Judge));
            self.stage = Stage::Done;
        }
        if slots.is_empty() {
            return None;
        }
        let batch = slots.iter().map(|s| self.scenario_of(s)).collect();
        self.pending = slots;
        Some(batch)
    }

    /// The scenario of a slot: the base, its methods those the slot runs,
    /// each at the slot's values (the per-method keys of other methods
    /// dropped, as the check wants).
    fn scenario_of(&self, slot: &Slot) -> Scenario {
        let all: Vec<usize> = (0..self.states.len()).collect();
        let (seed, indices, plant, reading): (u32, Vec<usize>, Values, Values) = match slot {
            Slot::Reference(seed) => (*seed, all, Vec::new(), Vec::new()),
            Slot::Trial(tuned, values) => {
                let indices: Vec<usize> = values.iter().map(|e| e.0).collect();
                let chosen = self.chosen_plants(&indices);
                match tuned {
                    Tuned::PlantNoise => (self.tuning_seed(), indices, values.clone(), Vec::new()),
                    Tuned::ReadingTime => (self.tuning_seed(), indices, chosen, values.clone()),
                }
            }
            Slot::Judge(seed) => {
                let reading = (all.iter())
                    .filter_map(|&i| self.states[i].chosen_reading.map(|v| (i, v)))
                    .collect();
                (*seed, all.clone(), self.chosen_plants(&all), reading)
            }
        };
        let methods: Vec<Method> = indices.iter().map(|&i| self.states[i].method).collect();
        let mut sc = Scenario {
            methods: methods.clone(),
            seed,
            ..self.base.clone()
        };
        let f = &mut sc.filter;
        f.plant_noise = with_values(&f.plant_noise, &methods, self.named(&plant));
        f.reading_time = with_values(&f.reading_time, &methods, self.named(&reading));
        sc
    }

    /// The seed of the search's runs (the recorded readings' own seed is
    /// not used: their noise is what it was).
    fn tuning_seed(&self) -> u32 {
        if self.recorded {
            self.base.seed
        } else {
            TUNING_SEED
        }
    }

    fn chosen_plants(&self, indices: &[usize]) -> Vec<(usize, f64)> {
        (indices.iter())
            .filter_map(|&i| self.states[i].chosen_plant.map(|v| (i, v)))
            .collect()
    }

    fn named(&self, values: &[(usize, f64)]) -> Vec<(Method, f64)> {
        values
            .iter()
            .map(|&(i, v)| (self.states[i].method, v))
            .collect()
    }

    /// Reads the outcomes of the last batch, one list per scenario in its
    /// methods' order. An error when a method's reference fails or every
    /// value of a method fails (each value's failure listed).
    pub fn record(&mut self, outcomes: BatchOutcomes) -> Result<()> {
        let slots = std::mem::take(&mut self.pending);
        self.runs += outcomes.len();
        for (slot, outcome) in slots.iter().zip(outcomes) {
            match slot {
                Slot::Reference(seed) => self.references.push((*seed, outcome)),
                Slot::Trial(tuned, values) => {
                    for (&(i, v), o) in values.iter().zip(outcome) {
                        let s = self.score_of(i, self.tuning_seed(), o)?;
                        let state = &mut self.states[i];
                        match tuned {
                            Tuned::PlantNoise => state.plant.record(v, s),
                            Tuned::ReadingTime => state
                                .reading
                                .as_mut()
                                .expect("a reading search")
                                .record(v, s),
                        }
                    }
                }
                Slot::Judge(seed) => {
                    for (i, o) in outcome.into_iter().enumerate() {
                        let s = self.score_of(i, *seed, o)?.ok();
                        self.states[i].judged.push((*seed, s));
                    }
                }
            }
        }
        self.take_choices()
    }

    /// Each method's choice once its search is over.
    fn take_choices(&mut self) -> Result<()> {
        let Stage::Searching(now) = self.stage else {
            return Ok(());
        };
        for s in &mut self.states {
            let (search, chosen) = match now {
                Tuned::PlantNoise => (&s.plant, &mut s.chosen_plant),
                Tuned::ReadingTime => match &s.reading {
                    Some(r) => (r, &mut s.chosen_reading),
                    None => continue,
                },
            };
            *chosen = search.best();
            if chosen.is_none() && !search.tried.is_empty() {
                let what = match now {
                    Tuned::PlantNoise => "filter.plantNoise",
                    Tuned::ReadingTime => "filter.readingTime",
                };
                return Err(Error::field(
                    format!("{what}.{}", s.method.name()),
                    format!(
                        "every value tried failed, so there is nothing to choose: {}",
                        search.failures().join("; ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Method `i`'s score of outcome `o` on `seed` (`Err`: it failed).
    fn score_of(
        &self,
        i: usize,
        seed: u32,
        o: Outcome,
    ) -> Result<std::result::Result<f64, String>> {
        let measure = match o {
            Ok(m) => m,
            Err(e) => return Ok(Err(e)),
        };
        let reference = || {
            let (_, list) = self
                .references
                .iter()
                .find(|r| r.0 == seed)
                .expect("a reference");
            list[i].clone()
        };
        match measure {
            Measure::Nll(v) => Ok(Ok(v)),
            Measure::Rmse(rmse) => match reference() {
                Ok(Measure::Rmse(r)) => Ok(Ok(score(&rmse, &r))),
                Ok(Measure::Nll(_)) => Ok(Err("no reference RMSE".into())),
                Err(e) if seed == self.tuning_seed() => Err(Error::field(
                    format!("filter.plantNoise.{}", self.states[i].method.name()),
                    format!(
                        "the scenario's own values, the reference of the tuning, fail on seed {seed} ({e}): give this method a value that runs"
                    ),
                )),
                Err(e) => Ok(Err(format!("the reference fails on this seed: {e}"))),
            },
        }
    }

    /// The result, once [`ScenarioSearch::next_batch`] gave `None`.
    pub fn finish(&self) -> ScenarioTuning {
        let units = DofUnits::of_scenario(&self.base);
        let field =
            |tuned: Tuned, start: Option<f64>, search: &LogSearch, chosen: f64, m: Method| {
                FieldTuning {
                    tuned,
                    unit: match tuned {
                        Tuned::PlantNoise => units.plant_noise(m.spec().plant_noise),
                        Tuned::ReadingTime => "s".into(),
                    },
                    start,
                    tried: search.tried.clone(),
                    chosen,
                }
            };
        let mut plant = serde_json::Map::new();
        let mut reading = serde_json::Map::new();
        let methods = self
            .states
            .iter()
            .map(|s| {
                let m = s.method;
                let chosen_plant = s.chosen_plant.unwrap_or(s.start_plant);
                plant.insert(m.name().into(), chosen_plant.into());
                let reading_time = s.reading.as_ref().zip(s.chosen_reading).map(|(r, v)| {
                    reading.insert(m.name().into(), v.into());
                    field(Tuned::ReadingTime, self.base.reading_time_for(m), r, v, m)
                });
                let done: Vec<f64> = s.judged.iter().filter_map(|j| j.1).collect();
                MethodTuning {
                    method: m,
                    plant_noise: field(
                        Tuned::PlantNoise,
                        Some(s.start_plant),
                        &s.plant,
                        chosen_plant,
                        m,
                    ),
                    reading_time,
                    judged: s.judged.clone(),
                    judged_score: (!done.is_empty()).then(|| Stat::of(done)),
                }
            })
            .collect();
        let mut filter = serde_json::Map::new();
        filter.insert("plantNoise".into(), plant.into());
        if !reading.is_empty() {
            filter.insert("readingTime".into(), reading.into());
        }
        ScenarioTuning {
            score: if self.recorded { "nll" } else { "rmse" },
            methods,
            patch: serde_json::json!({ "filter": filter }),
            runs: self.runs,
        }
    }
}

/// `field` for a run of `methods`: the keys of other methods dropped, a
/// number kept, and `values` set (an object then).
fn with_values(
    field: &Option<PerMethod>,
    methods: &[Method],
    values: Vec<(Method, f64)>,
) -> Option<PerMethod> {
    let kept = match field {
        Some(PerMethod::Each(list)) => {
            let list: Vec<(Method, f64)> = list
                .iter()
                .copied()
                .filter(|(m, _)| methods.contains(m))
                .collect();
            (!list.is_empty()).then_some(PerMethod::Each(list))
        }
        other => other.clone(),
    };
    if values.is_empty() {
        return kept;
    }
    // A number stays every other method's value: written out per method.
    let mut list: Vec<(Method, f64)> = methods
        .iter()
        .filter_map(|&m| kept.as_ref().and_then(|k| k.of(m)).map(|v| (m, v)))
        .collect();
    for (m, v) in values {
        match list.iter_mut().find(|e| e.0 == m) {
            Some(e) => e.1 = v,
            None => list.push((m, v)),
        }
    }
    Some(PerMethod::Each(list))
}

fn names(methods: &[Method]) -> String {
    methods
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs the whole search with `run` (a batch of scenarios to each
/// scenario's outcomes).
pub fn tune_scenario(
    search: &mut ScenarioSearch,
    run: &mut dyn FnMut(&[Scenario]) -> Result<BatchOutcomes>,
) -> Result<ScenarioTuning> {
    while let Some(batch) = search.next_batch() {
        let outcomes = run(&batch)?;
        search.record(outcomes)?;
    }
    Ok(search.finish())
}

/// `patch` (a [`ScenarioTuning::patch`]) merged into a scenario file's
/// JSON `file`, every other field kept: a per-method field gains or
/// replaces the tuned methods' keys; a number becomes an object with it
/// for each of `methods` not tuned, so that they keep their value.
pub fn merge_patch(file: &mut serde_json::Value, patch: &serde_json::Value, methods: &[Method]) {
    use serde_json::Value;
    let (Some(root), Some(Value::Object(from))) = (file.as_object_mut(), patch.get("filter"))
    else {
        return;
    };
    let filter = root
        .entry("filter")
        .or_insert_with(|| Value::Object(Default::default()));
    let Some(filter) = filter.as_object_mut() else {
        return;
    };
    for (key, values) in from {
        let Value::Object(values) = values else {
            continue;
        };
        let mut merged = match filter.get(key) {
            Some(Value::Object(o)) => o.clone(),
            Some(n @ Value::Number(_)) => methods
                .iter()
                .filter(|m| key != "readingTime" || takes_reading_time(**m))
                .map(|m| (m.name().to_string(), n.clone()))
                .collect(),
            _ => serde_json::Map::new(),
        };
        for (m, v) in values {
            merged.insert(m.clone(), v.clone());
        }
        filter.insert(key.clone(), Value::Object(merged));
    }
}
