//! The plant-noise search that gives each force-free method its default per
//! preset (`mbkf tune`; docs/RESULTS.md, "Which observer"), the same
//! procedure for every method:
//!
//! 1. the preset's paper scenario (its default sensors, 180 s, seed 1) is
//!    run with the method at every value of a grid of plant noises
//!    (half-decades, [`TUNING_GRID`]);
//! 2. each run is scored against errorEKF with its hand-tuned plant noise
//!    on the same readings: the geometric mean over the DOFs and the
//!    levels position, velocity, acceleration of `RMSE / RMSE_errorEKF`
//!    (unit-free, each level weighted alike; lower is better); a run that
//!    fails scores infinity;
//! 3. the grid point with the lowest score is chosen, and judged on seeds
//!    2-10 (its score there, mean and std): tuned on one seed, judged on
//!    others.
//!
//! The same search tunes CEKF's and CEKF_TR's reading time
//! (`filter.readingTime`, [`Tuned::ReadingTime`], its own grid
//! [`READING_TIME_GRID`]) on a named sensor set, the plant noise at the
//! method's default.

pub mod likelihood;
mod markdown;
pub mod scenario;
pub mod search;

pub use markdown::scenario_markdown;

use crate::error::Result;
use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::run::{Monitor, Rmse};
use crate::experiment::scenario::{Mechanism, Scenario, Sensors};
use crate::observers::Method;
use crate::study::compare::{run_compare_scenario, CompareRun};
use crate::study::seeds::Stat;
use crate::study::units::DofUnits;
use serde::Serialize;

/// The plant noises tried: 1e-4 to 1e4 in half-decades.
pub const TUNING_GRID: [f64; 17] = [
    1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 3e3, 1e4,
];
/// The reading times tried (s): 1 (the literature's `Rc = Rv`) to 1e5 in
/// half-decades.
pub const READING_TIME_GRID: [f64; 11] =
    [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 3e3, 1e4, 3e4, 1e5];
/// The seed the choice is made on.
pub const TUNING_SEED: u32 = 1;
/// The seeds the choice is judged on.
pub const JUDGING_SEEDS: std::ops::RangeInclusive<u32> = 2..=10;

/// The scenario field a search varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Tuned {
    /// `filter.plantNoise`.
    PlantNoise,
    /// `filter.readingTime` (CEKF, CEKF_TR), s.
    ReadingTime,
}

/// What a search runs.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSpec {
    pub method: Method,
    pub mechanism: String,
    pub tuned: Tuned,
    pub grid: Vec<f64>,
    /// The preset's scenario (duration, warmup, sensors); mechanism,
    /// methods, seed and plant noise are set per run.
    pub base: Scenario,
    /// Named sensor sets to run `base` with, each in place of its sensors
    /// (empty: `base`'s own).
    pub sets: Vec<String>,
}

impl TuneSpec {
    /// The search of `method` on `mechanism`'s paper scenario.
    pub fn new(method: Method, mechanism: &str) -> Self {
        Self {
            method,
            mechanism: mechanism.into(),
            tuned: Tuned::PlantNoise,
            grid: TUNING_GRID.to_vec(),
            base: Scenario {
                mechanism: Mechanism::Preset(mechanism.into()),
                sensors: Sensors::Named(
                    crate::model::linkage::presets::preset(mechanism)
                        .map_or("encoder", |p| p.default_sensors)
                        .into(),
                ),
                ..Scenario::default()
            },
            sets: Vec::new(),
        }
    }

    /// `base` with each of `sets` (or `base` alone).
    pub fn bases(&self) -> Vec<Scenario> {
        if self.sets.is_empty() {
            return vec![self.base.clone()];
        }
        self.sets
            .iter()
            .map(|name| Scenario {
                sensors: Sensors::Named(name.clone()),
                ..self.base.clone()
            })
            .collect()
    }

    /// errorEKF (its own plant noise) on `seed`: the reference.
    pub fn reference(&self, seed: u32) -> Scenario {
        Scenario {
            methods: vec![Method::ERROR_EKF],
            seed,
            ..self.base.clone()
        }
    }

    /// The search of `method`'s reading time on `mechanism`'s paper
    /// scenario with the named sensor sets `sets`.
    pub fn reading_time(method: Method, mechanism: &str, sets: &[&str]) -> Self {
        let mut spec = Self::new(method, mechanism);
        spec.tuned = Tuned::ReadingTime;
        spec.grid = READING_TIME_GRID.to_vec();
        spec.sets = sets.iter().map(|s| s.to_string()).collect();
        spec
    }

    /// The method with the tuned field at `q` on `seed` (on `base`).
    pub fn trial(&self, q: f64, seed: u32) -> Scenario {
        self.trial_on(&self.base, q, seed)
    }

    /// errorEKF on `seed` with the sensors of `base`.
    fn reference_on(&self, base: &Scenario, seed: u32) -> Scenario {
        Scenario {
            methods: vec![Method::ERROR_EKF],
            seed,
            ..base.clone()
        }
    }

    /// The method with the tuned field at `q` on `seed`, on `base`.
    pub fn trial_on(&self, base: &Scenario, q: f64, seed: u32) -> Scenario {
        let mut sc = Scenario {
            methods: vec![self.method],
            seed,
            ..base.clone()
        };
        match self.tuned {
            Tuned::PlantNoise => sc.filter.plant_noise = Some(q.into()),
            Tuned::ReadingTime => sc.filter.reading_time = Some(q.into()),
        }
        sc
    }
}

/// One grid point on the tuning seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct GridPoint {
    /// The tuned field's value (plant noise or reading time).
    pub value: f64,
    /// `None` when the run failed.
    pub score: Option<f64>,
    /// One per sensor set of the search.
    pub rmse: Option<Vec<Rmse>>,
    pub failure: Option<String>,
}

/// The search's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Tuning {
    pub method: Method,
    pub mechanism: String,
    pub sensors: String,
    /// The field varied.
    pub tuned: Tuned,
    /// The unit of its values.
    pub unit: String,
    /// The kinds of the DOFs, for the units of the RMSE.
    #[serde(skip)]
    pub units: DofUnits,
    pub grid: Vec<GridPoint>,
    /// The chosen value (`None`: every grid point failed).
    pub chosen: Option<f64>,
    /// The chosen value's score on each judging seed (`None`: failed).
    pub judged: Vec<(u32, Option<f64>)>,
    /// Mean and std of the judged scores that completed.
    pub judged_score: Option<Stat>,
}

/// A run's score against errorEKF's (see the module's step 2).
pub fn score(method: &Rmse, reference: &Rmse) -> f64 {
    let mut log_sum = 0.0;
    let mut count = 0;
    for level in [Level::Position, Level::Velocity, Level::Acceleration] {
        for (m, r) in method.level(level).iter().zip(reference.level(level)) {
            log_sum += (m / r).ln();
            count += 1;
        }
    }
    let s = (log_sum / count as f64).exp();
    if s.is_finite() {
        s
    } else {
        f64::INFINITY
    }
}

fn rmse_of(run: &CompareRun) -> std::result::Result<Rmse, String> {
    match &run.results[0] {
        Ok(s) => Ok(s.rmse.clone()),
        Err(f) => Err(format!("at t = {:.3} s: {}", f.time, f.reason)),
    }
}

/// The search in sequence: `run` runs a list of scenarios (the CLI in
/// parallel, [`run_in_sequence`] here). With several sensor sets
/// ([`TuneSpec::sets`]) a value's score is the geometric mean of its
/// scores on the sets, and a failure on any set fails it.
pub fn tune(
    spec: &TuneSpec,
    run: &mut dyn FnMut(&[Scenario]) -> Result<Vec<CompareRun>>,
) -> Result<Tuning> {
    let bases = spec.bases();
    let sets = bases.len();
    // Phase 1: the references on every seed, the grid on the tuning seed,
    // set by set.
    let seeds: Vec<u32> = std::iter::once(TUNING_SEED).chain(JUDGING_SEEDS).collect();
    let mut first: Vec<Scenario> = Vec::new();
    for b in &bases {
        first.extend(seeds.iter().map(|&s| spec.reference_on(b, s)));
    }
    for &q in &spec.grid {
        first.extend(bases.iter().map(|b| spec.trial_on(b, q, TUNING_SEED)));
    }
    let runs = run(&first)?;
    let (references, trials) = runs.split_at(seeds.len() * sets);
    let reference = |set: usize, seed: u32| -> std::result::Result<Rmse, String> {
        let i = seeds.iter().position(|&s| s == seed).expect("a seed run");
        rmse_of(&references[set * seeds.len() + i])
    };
    let tuning_references = (0..sets)
        .map(|k| reference(k, TUNING_SEED))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| crate::Error::numerical("errorEKF (the tuning's reference)", f64::NAN, e))?;
    let grid: Vec<GridPoint> = spec
        .grid
        .iter()
        .zip(trials.chunks(sets))
        .map(|(&q, runs)| {
            match runs
                .iter()
                .map(rmse_of)
                .collect::<std::result::Result<Vec<_>, _>>()
            {
                Ok(rmse) => GridPoint {
                    value: q,
                    score: Some(mean_score(
                        rmse.iter()
                            .zip(&tuning_references)
                            .map(|(m, e)| score(m, e)),
                    )),
                    rmse: Some(rmse),
                    failure: None,
                },
                Err(e) => GridPoint {
                    value: q,
                    score: None,
                    rmse: None,
                    failure: Some(e),
                },
            }
        })
        .collect();
    let chosen = grid
        .iter()
        .filter_map(|p| p.score.map(|s| (p.value, s)))
        .filter(|(_, s)| s.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(q, _)| q);
    // Phase 2: the choice on the judging seeds.
    let mut judged = Vec::new();
    if let Some(q) = chosen {
        let second: Vec<Scenario> = JUDGING_SEEDS
            .flat_map(|s| bases.iter().map(move |b| (b, s)))
            .map(|(b, s)| spec.trial_on(b, q, s))
            .collect();
        let runs = run(&second)?;
        for (seed, runs) in JUDGING_SEEDS.zip(runs.chunks(sets)) {
            let scores: Option<Vec<f64>> = runs
                .iter()
                .enumerate()
                .map(|(k, r)| match (rmse_of(r), reference(k, seed)) {
                    (Ok(m), Ok(e)) => Some(score(&m, &e)),
                    _ => None,
                })
                .collect();
            judged.push((seed, scores.map(|s| mean_score(s.into_iter()))));
        }
    }
    let done: Vec<f64> = judged.iter().filter_map(|(_, s)| *s).collect();
    let units = DofUnits::of_scenario(&spec.base);
    Ok(Tuning {
        method: spec.method,
        mechanism: spec.mechanism.clone(),
        sensors: bases
            .iter()
            .map(crate::study::sensors_name)
            .collect::<Vec<_>>()
            .join(","),
        tuned: spec.tuned,
        unit: match spec.tuned {
            Tuned::PlantNoise => units.plant_noise(spec.method.spec().plant_noise),
            Tuned::ReadingTime => "s".into(),
        },
        units,
        grid,
        chosen,
        judged,
        judged_score: (!done.is_empty()).then(|| Stat::of(done)),
    })
}

/// The geometric mean of scores (infinity if one is).
fn mean_score(scores: impl Iterator<Item = f64>) -> f64 {
    let (mut log_sum, mut count) = (0.0, 0);
    for s in scores {
        log_sum += s.ln();
        count += 1;
    }
    let s = (log_sum / f64::from(count)).exp();
    if s.is_finite() {
        s
    } else {
        f64::INFINITY
    }
}

/// Runs scenarios one after the other (for WebAssembly and tests).
pub fn run_in_sequence(
    scenarios: &[Scenario],
    monitor: &mut dyn Monitor,
) -> Result<Vec<CompareRun>> {
    scenarios
        .iter()
        .map(|sc| run_compare_scenario(sc, &mut *monitor))
        .collect()
}

/// The search as Markdown: the grid, the choice and its judgement.
pub fn tuning_markdown(t: &Tuning) -> String {
    use crate::study::report::{markdown_table, sig3};
    let what = match t.tuned {
        Tuned::PlantNoise => "plant noise",
        Tuned::ReadingTime => "reading time",
    };
    let mut out = format!(
        "# {} of {} on the {} ({} sensors)\n\nScore: geometric mean of RMSE / RMSE_errorEKF over the DOFs at position, velocity and acceleration, on seed {TUNING_SEED} (lower is better).\n\n",
        if t.tuned == Tuned::PlantNoise { "Plant noise" } else { "Reading time" },
        t.method.name(),
        t.mechanism,
        t.sensors
    );
    // The RMSE shown are the first DOF's.
    let rmse_heading = |l: Level| format!("{} ({})", l.key(), t.units.unit(0, l));
    let header: Vec<String> = [
        format!("{what} ({})", t.unit),
        "score".into(),
        rmse_heading(Level::Position),
        rmse_heading(Level::Velocity),
        rmse_heading(Level::Acceleration),
        String::new(),
    ]
    .to_vec();
    let body: Vec<Vec<String>> = t
        .grid
        .iter()
        .map(|p| {
            let first = |l: Level| {
                p.rmse
                    .as_ref()
                    .map_or_else(|| "failed".into(), |r| sig3(r[0].level(l)[0]))
            };
            vec![
                format!("{:e}", p.value),
                p.score.map_or_else(|| "failed".into(), sig3),
                first(Level::Position),
                first(Level::Velocity),
                first(Level::Acceleration),
                if Some(p.value) == t.chosen {
                    "chosen".into()
                } else {
                    p.failure.clone().unwrap_or_default()
                },
            ]
        })
        .collect();
    out.push_str(&markdown_table(&header, &body));
    match (t.chosen, &t.judged_score) {
        (Some(q), Some(s)) => out.push_str(&format!(
            "\nChosen: {q:e} {}. Judged on seeds {}-{}: score {} ± {} ({} of {} seeds completed).\n",
            t.unit,
            JUDGING_SEEDS.start(),
            JUDGING_SEEDS.end(),
            sig3(s.mean),
            sig3(s.std),
            s.seeds.len(),
            t.judged.len()
        )),
        (Some(q), None) => out.push_str(&format!(
            "\nChosen: {q:e} {}; it failed on every judging seed.\n",
            t.unit
        )),
        _ => out.push_str("\nEvery grid point failed: no choice.\n"),
    }
    out
}
