//! Which observer: every chosen method on the same mechanisms, sensor sets
//! and seeds, as the multibody-observer literature compares them
//! (docs/RESULTS.md, "Which observer"): RMSE at the four levels (mean and
//! std over seeds), lag-1 autocorrelation and KS distance of the
//! innovations, observer time per step and relative to errorEKF's, and
//! failures (a method that fails on one seed is recorded as failed there,
//! the other methods' and seeds' results are kept). A seed on which a
//! method lost track (docs/ALGORITHMS.md, "Lost track") is listed in its
//! row and left out of the row's statistics: they are a working
//! observer's figures, never averaged with a lost one's.
//!
//! One piece of work is a [`CompareRun`]: the three simulations of one
//! scenario (mechanism, sensor set, seed) and every method on their
//! readings; the CLI runs the pieces in parallel.

use crate::error::{Error, Result};
use crate::experiment::checked::CheckedScenario;
use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::result::every_angle;
use crate::experiment::run::{run_method, Monitor, OpenLoop, ThreeSimulations};
use crate::experiment::scenario::{Mechanism, Scenario, Sensors};
use crate::observers::Method;
use crate::study::seeds::Stat;
use crate::study::{mechanism_name, sensors_name, PAPER_HISTORY_POINTS};
use crate::trust::lost_track::LostTrack;
use serde::Serialize;

/// The columns of a table of run events (a failure, a lost track): where,
/// which method and seed, when, and why.
pub const RUN_EVENT_COLUMNS: [&str; 6] = [
    "mechanism",
    "sensors",
    "method",
    "seed",
    "time (s)",
    "reason",
];

/// What the comparison runs: the product of these.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareSpec {
    pub mechanisms: Vec<String>,
    pub sensors: Vec<String>,
    pub methods: Vec<Method>,
    pub seeds: Vec<u32>,
    /// The scenario every run starts from (duration, warmup, filter
    /// fields); its mechanism, sensors, methods and seed are replaced.
    pub base: Scenario,
}

impl CompareSpec {
    /// One scenario per mechanism, sensor set and seed, with every method.
    /// A named set that a preset cannot carry (the gyroscope on the
    /// coupler of the pendulum, which has none) is left out for it.
    pub fn scenarios(&self) -> Vec<Scenario> {
        let mut out = Vec::new();
        for mechanism in &self.mechanisms {
            let linkage = crate::model::linkage::presets::by_name(mechanism)
                .and_then(|d| crate::model::linkage::Linkage::new(&d).ok());
            for sensors in &self.sensors {
                let carried = linkage.as_ref().map_or(true, |l| {
                    crate::model::sensors::named_set(sensors, l).is_ok()
                });
                if !carried {
                    continue;
                }
                for &seed in &self.seeds {
                    out.push(Scenario {
                        mechanism: Mechanism::Preset(mechanism.clone()),
                        sensors: Sensors::Named(sensors.clone()),
                        methods: self.methods.clone(),
                        seed,
                        ..self.base.clone()
                    });
                }
            }
        }
        out
    }
}

/// A method that failed on one scenario of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MethodFailure {
    pub mechanism: String,
    pub sensors: String,
    pub method: Method,
    pub seed: u32,
    /// When it failed (s); NaN when it could not start.
    pub time: f64,
    pub reason: String,
}

/// One scenario: each method's summary, or its failure.
#[derive(Debug, Clone)]
pub struct CompareRun {
    pub scenario: Scenario,
    pub dofs: Vec<String>,
    /// Each DOF's kind (`Labels::dof_kinds`).
    pub dof_kinds: Vec<String>,
    pub sensor_labels: Vec<String>,
    pub steps: usize,
    pub results: Vec<std::result::Result<crate::experiment::run::MethodSummary, MethodFailure>>,
}

/// Runs one scenario of the comparison: the simulations once, then each
/// method on their readings; a method's numerical failure is kept as its
/// result, an invalid scenario is an error.
pub fn run_compare_scenario(scenario: &Scenario, monitor: &mut dyn Monitor) -> Result<CompareRun> {
    let setup = CheckedScenario::with_history(scenario, PAPER_HISTORY_POINTS)?;
    let steps = setup.steps;
    let stride = (steps + 1).div_ceil(PAPER_HISTORY_POINTS).max(1);
    let sims = ThreeSimulations::new(setup, stride, OpenLoop::Skip, monitor)?;
    let methods = &scenario.methods;
    let mut results = Vec::with_capacity(methods.len());
    for (i, &method) in methods.iter().enumerate() {
        let span = 0.8 / methods.len() as f64;
        let range = (0.2 + span * i as f64, span);
        results.push(
            match run_method(&sims, method, stride, &mut *monitor, range) {
                Ok((summary, _)) => Ok(summary),
                Err(Error::Cancelled) => return Err(Error::Cancelled),
                Err(e) => Err(MethodFailure {
                    mechanism: mechanism_name(scenario),
                    sensors: sensors_name(scenario),
                    method,
                    seed: scenario.seed,
                    time: match &e {
                        Error::Numerical { time, .. } => *time,
                        _ => f64::NAN,
                    },
                    reason: match &e {
                        Error::Numerical { cause, .. } => cause.clone(),
                        other => other.to_string(),
                    },
                }),
            },
        );
    }
    let labels = crate::experiment::run::Labels::of(&sims.setup);
    Ok(CompareRun {
        scenario: scenario.clone(),
        dofs: labels.dofs,
        dof_kinds: labels.dof_kinds,
        sensor_labels: labels.sensors,
        steps,
        results,
    })
}

/// One method on one mechanism and sensor set, over the seeds it ran.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct CompareRow {
    pub mechanism: String,
    pub sensors: String,
    pub method: Method,
    pub dofs: Vec<String>,
    /// Each DOF's kind, `angle` or `slider`; left out of JSON when every
    /// DOF is an angle, as in a run's labels.
    #[serde(skip_serializing_if = "every_angle")]
    pub dof_kinds: Vec<String>,
    pub sensor_labels: Vec<String>,
    /// The seeds it completed.
    pub seeds: Vec<u32>,
    /// Per level, per DOF; `None` for a level the method does not estimate.
    pub rmse: RmseStats,
    /// Per sensor.
    pub lag1_autocorrelation: Vec<Stat>,
    pub ks_distance: Vec<Stat>,
    /// Observer time per step (µs).
    pub microseconds_per_step: Stat,
    /// Observer time relative to errorEKF's on the same seed (when errorEKF
    /// ran and completed there).
    pub cost_ratio: Option<Stat>,
    /// The seeds on which the method completed but lost track: not in
    /// `seeds` nor in any statistic of the row.
    pub lost_track: Vec<LostSeed>,
    /// The seeds (of `seeds`) on which its NEES or NIS lay outside its band.
    pub inconsistent_seeds: Vec<u32>,
}

/// A seed on which a method lost track, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LostSeed {
    pub seed: u32,
    #[serde(flatten)]
    pub lost: LostTrack,
}

/// RMSE statistics per level; a level the method does not estimate is
/// written "not estimated".
#[derive(Debug, Clone, PartialEq)]
pub struct RmseStats {
    pub levels: Vec<(Level, Option<Vec<Stat>>)>,
}

impl Serialize for RmseStats {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.levels.len()))?;
        for (level, stats) in &self.levels {
            match stats {
                Some(v) => map.serialize_entry(level.key(), v)?,
                None => {
                    map.serialize_entry(level.key(), crate::experiment::result::NOT_ESTIMATED)?
                }
            }
        }
        map.end()
    }
}

impl RmseStats {
    /// The statistics of `level`, `None` when not estimated.
    pub fn level(&self, level: Level) -> Option<&[Stat]> {
        self.levels
            .iter()
            .find(|(l, _)| *l == level)
            .and_then(|(_, v)| v.as_deref())
    }
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ObserverComparison {
    pub rows: Vec<CompareRow>,
    pub failures: Vec<MethodFailure>,
}

impl ObserverComparison {
    /// The rows of the runs: one per mechanism, sensor set and method, in
    /// the order of first appearance.
    pub fn from_runs(runs: &[CompareRun]) -> Self {
        let mut keys: Vec<(String, String, Method)> = Vec::new();
        let mut failures = Vec::new();
        for r in runs {
            for (i, res) in r.results.iter().enumerate() {
                let key = (
                    mechanism_name(&r.scenario),
                    sensors_name(&r.scenario),
                    r.scenario.methods[i],
                );
                if !keys.contains(&key) {
                    keys.push(key);
                }
                if let Err(f) = res {
                    failures.push(f.clone());
                }
            }
        }
        let rows = keys
            .into_iter()
            .map(|(mechanism, sensors, method)| {
                let of_key: Vec<&CompareRun> = runs
                    .iter()
                    .filter(|r| {
                        mechanism_name(&r.scenario) == mechanism
                            && sensors_name(&r.scenario) == sensors
                    })
                    .collect();
                row(&mechanism, &sensors, method, &of_key)
            })
            .collect();
        Self { rows, failures }
    }

    /// The seeds on which a method lost track, as Markdown: which, when,
    /// why, and that the rows' figures leave them out; empty when none.
    pub fn lost_track_markdown(&self) -> String {
        let body: Vec<Vec<String>> = self
            .rows
            .iter()
            .flat_map(|r| {
                r.lost_track.iter().map(|l| {
                    vec![
                        r.mechanism.clone(),
                        r.sensors.clone(),
                        r.method.name().to_string(),
                        l.seed.to_string(),
                        format!("{:.2}", l.lost.time),
                        l.lost.reason.clone(),
                    ]
                })
            })
            .collect();
        if body.is_empty() {
            return String::new();
        }
        let header: Vec<String> = RUN_EVENT_COLUMNS.iter().map(|h| h.to_string()).collect();
        let mut out = String::from(
            "\n## Lost track\n\nThese methods completed but their estimates left the mechanism (docs/ALGORITHMS.md, \"Lost track\"): the seeds below are left out of their rows' figures, which are over the seeds where they kept track (a row without any says \"lost track\"), and a lost method is no candidate for the best observer.\n\n",
        );
        out.push_str(&crate::study::markdown_table(&header, &body));
        out
    }

    /// The row of a mechanism, sensor set and method.
    pub fn row(&self, mechanism: &str, sensors: &str, method: Method) -> Option<&CompareRow> {
        self.rows
            .iter()
            .find(|r| r.mechanism == mechanism && r.sensors == sensors && r.method == method)
    }
}

impl CompareRow {
    /// The method's name, marked with the seeds on which it lost track.
    pub fn marked_method(&self) -> String {
        if self.lost_track.is_empty() {
            return self.method.name().to_string();
        }
        let seeds: Vec<String> = self.lost_track.iter().map(|l| l.seed.to_string()).collect();
        format!(
            "{} (lost track: seed {})",
            self.method.name(),
            seeds.join(", ")
        )
    }
}

fn row(mechanism: &str, sensors: &str, method: Method, runs: &[&CompareRun]) -> CompareRow {
    let summary_of = |r: &CompareRun, m: Method| {
        r.scenario
            .methods
            .iter()
            .position(|&x| x == m)
            .and_then(|i| r.results[i].as_ref().ok())
            .cloned()
    };
    let completed: Vec<_> = runs
        .iter()
        .filter_map(|r| summary_of(r, method).map(|s| (*r, s)))
        .collect();
    let lost_track: Vec<LostSeed> = completed
        .iter()
        .filter_map(|(r, s)| {
            let lost = s.flags.lost_track.clone()?;
            Some(LostSeed {
                seed: r.scenario.seed,
                lost,
            })
        })
        .collect();
    let done: Vec<_> = completed
        .into_iter()
        .filter(|(_, s)| !s.lost_track())
        .collect();
    let (dofs, dof_kinds, sensor_labels) = runs
        .first()
        .map(|r| (r.dofs.clone(), r.dof_kinds.clone(), r.sensor_labels.clone()))
        .unwrap_or_default();
    let per = |values: &dyn Fn(usize) -> Vec<f64>, count: usize| -> Vec<Stat> {
        (0..count).map(|i| Stat::of(values(i))).collect()
    };
    let estimates = method.spec().estimates_force;
    let levels = Level::ALL
        .iter()
        .map(|&l| {
            let stats = (l != Level::Force || estimates).then(|| {
                per(
                    &|d| done.iter().map(|(_, s)| s.rmse.level(l)[d]).collect(),
                    dofs.len(),
                )
            });
            (l, stats)
        })
        .collect();
    let lag1 = per(
        &|j| {
            done.iter()
                .map(|(_, s)| s.innovation.lag1_autocorrelation[j])
                .collect()
        },
        sensor_labels.len(),
    );
    let ks = per(
        &|j| {
            done.iter()
                .map(|(_, s)| s.innovation.ks_distance[j])
                .collect()
        },
        sensor_labels.len(),
    );
    let us = Stat::of(
        done.iter()
            .map(|(r, s)| 1e6 * s.observer_seconds / r.steps as f64)
            .collect(),
    );
    let ratios: Vec<f64> = done
        .iter()
        .filter_map(|(r, s)| {
            let reference = summary_of(r, Method::ERROR_EKF)?;
            (reference.observer_seconds > 0.0)
                .then(|| s.observer_seconds / reference.observer_seconds)
        })
        .collect();
    CompareRow {
        mechanism: mechanism.into(),
        sensors: sensors.into(),
        method,
        seeds: done.iter().map(|(r, _)| r.scenario.seed).collect(),
        rmse: RmseStats { levels },
        lag1_autocorrelation: lag1,
        ks_distance: ks,
        microseconds_per_step: us,
        cost_ratio: (!ratios.is_empty()).then(|| Stat::of(ratios)),
        lost_track,
        inconsistent_seeds: done
            .iter()
            .filter(|(_, s)| s.flags.inconsistent.is_some())
            .map(|(r, _)| r.scenario.seed)
            .collect(),
        dofs,
        dof_kinds,
        sensor_labels,
    }
}
