//! Statistics over noise seeds of the paper's comparison and window study:
//! the same scenarios run with several seeds, every RMSE and lag-1
//! reported as mean, standard deviation and the per-seed values, with the
//! per-seed ratios between the methods of a sensor set. Their Markdown is
//! in [`crate::study::markdown`] (re-exported here).
//!
//! Like the rest of [`crate::study`], nothing here runs threads: the CLI
//! runs the scenarios of [`seeded_scenarios`] in parallel and hands the
//! results to [`SeedsStudy::from_runs`].

use crate::error::{Error, Problems, Result};
use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::run::{MethodSummary, Rmse, RunResult, Whiteness};
use crate::experiment::scenario::Scenario;
use crate::filter::ShapingRule;
use crate::observers::Method;
use crate::study::{mechanism_name, sensors_name, Sweep};
use serde::Serialize;

pub use crate::study::markdown::{seeds_markdown, seeds_sweep_markdown};

/// Most seeds of one study.
pub const MAX_SEEDS: usize = 1000;

/// A figure over seeds: mean, sample standard deviation (0 for one seed)
/// and the value of every seed, in the order of the study's seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
    pub seeds: Vec<f64>,
}

impl Stat {
    pub fn of(values: Vec<f64>) -> Self {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = if values.len() > 1 {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Self {
            mean,
            std,
            seeds: values,
        }
    }
}

/// Parses `--seeds`: `N` (seeds 1..=N) or a comma-separated list.
pub fn parse_seeds(text: &str) -> Result<Vec<u32>> {
    let mut p = Problems::default();
    let t = text.trim();
    let seeds: Vec<u32> = if t.contains(',') {
        let mut v = Vec::new();
        for part in t.split(',') {
            match part.trim().parse::<u32>() {
                Ok(k) => v.push(k),
                Err(_) => p.push(
                    "seeds",
                    format!(
                        "'{}' is not a seed (a whole number 0..=4294967295)",
                        part.trim()
                    ),
                ),
            }
        }
        v
    } else {
        match t.parse::<usize>() {
            Ok(n) if (1..=MAX_SEEDS).contains(&n) => (1..=n as u32).collect(),
            _ => {
                p.push(
                    "seeds",
                    format!("give a count 1..={MAX_SEEDS} or a list like 3,7,11 (got '{t}')"),
                );
                Vec::new()
            }
        }
    };
    if seeds.len() > MAX_SEEDS {
        p.push(
            "seeds",
            format!("at most {MAX_SEEDS} seeds (got {})", seeds.len()),
        );
    }
    for (i, s) in seeds.iter().enumerate() {
        if seeds[..i].contains(s) {
            p.push("seeds", format!("seed {s} is listed twice"));
        }
    }
    p.into_result(seeds)
}

/// Every scenario of `base` with every seed, and for each shaping rule
/// after the first, AerrorEKF_SH alone with that rule (the other methods do
/// not depend on the rule). Order: seed-major.
pub fn seeded_scenarios(base: &[Scenario], seeds: &[u32], rules: &[ShapingRule]) -> Vec<Scenario> {
    let mut out = Vec::new();
    for &seed in seeds {
        for sc in base {
            for (i, &rule) in rules.iter().enumerate() {
                let mut s = sc.clone();
                s.seed = seed;
                s.filter.shaping_rule = rule;
                if i > 0 {
                    if !s.methods.contains(&Method::AERROR_EKF_SH) {
                        continue;
                    }
                    s.methods = vec![Method::AERROR_EKF_SH];
                }
                out.push(s);
            }
        }
    }
    out
}

/// RMSE per level and DOF over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RmseStats {
    pub position: Vec<Stat>,
    pub velocity: Vec<Stat>,
    pub acceleration: Vec<Stat>,
    pub force: Vec<Stat>,
}

impl PerLevel<Stat> for RmseStats {
    fn level(&self, level: Level) -> &[Stat] {
        match level {
            Level::Position => &self.position,
            Level::Velocity => &self.velocity,
            Level::Acceleration => &self.acceleration,
            Level::Force => &self.force,
        }
    }
}

impl RmseStats {
    /// From per-seed values `f(seed index, level, dof)`.
    fn build(seeds: usize, dofs: usize, f: impl Fn(usize, Level, usize) -> f64) -> Self {
        let level = |l: Level| {
            (0..dofs)
                .map(|d| Stat::of((0..seeds).map(|s| f(s, l, d)).collect()))
                .collect()
        };
        Self {
            position: level(Level::Position),
            velocity: level(Level::Velocity),
            acceleration: level(Level::Acceleration),
            force: level(Level::Force),
        }
    }
}

/// The RMSE of `level` and `dof` (one function for runs, sweep cells and
/// the errorEKF column: all carry an [`Rmse`]).
fn rmse_of(r: &Rmse, level: Level, dof: usize) -> f64 {
    r.level(level)[dof]
}

/// The per-seed ratio of a row's RMSE to another method's on the same set.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Ratio {
    pub to: Method,
    /// The other row's shaping rule (AerrorEKF_SH only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_rule: Option<ShapingRule>,
    pub rmse: RmseStats,
}

/// One method (and, for AerrorEKF_SH, rule) on one set, over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SeedsRow {
    pub mechanism: String,
    pub sensors: String,
    pub method: Method,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shaping_rule: Option<ShapingRule>,
    pub dofs: Vec<String>,
    pub sensor_labels: Vec<String>,
    pub rmse: RmseStats,
    pub lag1_autocorrelation: Vec<Stat>,
    pub ks_distance: Vec<Stat>,
    /// Innovation samples per sensor (the same for every seed).
    pub samples: usize,
    /// Against every other row of the same set.
    pub ratios: Vec<Ratio>,
}

impl SeedsRow {
    /// "AerrorEKF_SH (robust)" or the method's name.
    pub fn label(&self) -> String {
        match self.shaping_rule {
            Some(r) => format!("{} ({})", self.method.name(), r.name()),
            None => self.method.name().to_string(),
        }
    }

    /// The ratio to `method` (and `rule` for AerrorEKF_SH).
    pub fn ratio_to(&self, method: Method, rule: Option<ShapingRule>) -> Option<&Ratio> {
        self.ratios
            .iter()
            .find(|r| r.to == method && r.to_rule == rule)
    }
}

/// The comparison over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SeedsStudy {
    pub seeds: Vec<u32>,
    pub rows: Vec<SeedsRow>,
}

type Key = (String, String, Method, Option<ShapingRule>);
/// DOF names, sensor labels and, per seed index, the run's summary.
type Group = (Vec<String>, Vec<String>, Vec<Option<MethodSummary>>);

impl SeedsStudy {
    /// Groups the runs (any order) by set, method and rule; every group
    /// must have exactly one run per seed of `seeds`.
    pub fn from_runs(seeds: &[u32], results: &[RunResult]) -> Result<Self> {
        let mut keys: Vec<Key> = Vec::new();
        // For each key: (dofs, labels, per seed index the summary).
        let mut groups: Vec<Group> = Vec::new();
        let mut p = Problems::default();
        for r in results {
            let Some(si) = seeds.iter().position(|&s| s == r.scenario.seed) else {
                p.push(
                    "seeds",
                    format!("a run has seed {} outside the study", r.scenario.seed),
                );
                continue;
            };
            for s in &r.methods {
                let rule = s
                    .method
                    .uses_shaping_rule()
                    .then_some(r.scenario.filter.shaping_rule);
                let key = (
                    mechanism_name(&r.scenario),
                    sensors_name(&r.scenario),
                    s.method,
                    rule,
                );
                let gi = match keys.iter().position(|k| *k == key) {
                    Some(i) => i,
                    None => {
                        keys.push(key);
                        groups.push((
                            r.labels.dofs.clone(),
                            r.labels.sensors.clone(),
                            vec![None; seeds.len()],
                        ));
                        keys.len() - 1
                    }
                };
                if groups[gi].2[si].replace(s.clone()).is_some() {
                    p.push(
                        "seeds",
                        format!("seed {} ran twice for one method", seeds[si]),
                    );
                }
            }
        }
        let mut full: Vec<Vec<MethodSummary>> = Vec::new();
        for (k, g) in keys.iter().zip(&groups) {
            let v: Vec<MethodSummary> = g.2.iter().flatten().cloned().collect();
            if v.len() != seeds.len() {
                p.push(
                    "seeds",
                    format!("{} {} {}: a seed is missing", k.0, k.1, k.2.name()),
                );
            }
            full.push(v);
        }
        p.into_result(())?;
        let n = seeds.len();
        let mut rows = Vec::new();
        for (gi, (k, g)) in keys.iter().zip(&groups).enumerate() {
            let runs = &full[gi];
            let dofs = g.0.len();
            let sensors = g.1.len();
            let ratios = keys
                .iter()
                .enumerate()
                .filter(|(oi, o)| *oi != gi && o.0 == k.0 && o.1 == k.1)
                .map(|(oi, o)| Ratio {
                    to: o.2,
                    to_rule: o.3,
                    rmse: RmseStats::build(n, dofs, |s, l, d| {
                        rmse_of(&runs[s].rmse, l, d) / rmse_of(&full[oi][s].rmse, l, d)
                    }),
                })
                .collect();
            let per_sensor = |f: &dyn Fn(&MethodSummary, usize) -> f64| -> Vec<Stat> {
                (0..sensors)
                    .map(|c| Stat::of(runs.iter().map(|r| f(r, c)).collect()))
                    .collect()
            };
            rows.push(SeedsRow {
                mechanism: k.0.clone(),
                sensors: k.1.clone(),
                method: k.2,
                shaping_rule: k.3,
                dofs: g.0.clone(),
                sensor_labels: g.1.clone(),
                rmse: RmseStats::build(n, dofs, |s, l, d| rmse_of(&runs[s].rmse, l, d)),
                lag1_autocorrelation: per_sensor(&|r, c| r.innovation.lag1_autocorrelation[c]),
                ks_distance: per_sensor(&|r, c| r.innovation.ks_distance[c]),
                samples: runs.first().map_or(0, |r| r.innovation.samples),
                ratios,
            });
        }
        Ok(Self {
            seeds: seeds.to_vec(),
            rows,
        })
    }

    pub fn row(
        &self,
        mechanism: &str,
        sensors: &str,
        method: Method,
        rule: Option<ShapingRule>,
    ) -> Option<&SeedsRow> {
        self.rows.iter().find(|r| {
            r.mechanism == mechanism
                && r.sensors == sensors
                && r.method == method
                && r.shaping_rule == rule
        })
    }
}

/// One cell of the window study (or the errorEKF column) over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SeedsSweepCell {
    /// Absent for the errorEKF column.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sh_window: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ml_window: Option<usize>,
    pub rmse: RmseStats,
    pub lag1_autocorrelation: Vec<Stat>,
    /// Per-seed RMSE over the errorEKF's (absent for the errorEKF column).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio_to_error_ekf: Option<RmseStats>,
}

/// The window study over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SeedsSweep {
    pub seeds: Vec<u32>,
    /// The scenario of the first seed.
    pub scenario: Scenario,
    pub dofs: Vec<String>,
    pub sensor_labels: Vec<String>,
    pub sh_windows: Vec<usize>,
    pub ml_windows: Vec<usize>,
    pub cells: Vec<SeedsSweepCell>,
    pub error_ekf: SeedsSweepCell,
}

impl SeedsSweep {
    /// `sweeps[i]` is the sweep of `seeds[i]`; all on the same windows.
    pub fn from_sweeps(seeds: &[u32], sweeps: &[Sweep]) -> Result<Self> {
        let mut p = Problems::default();
        if sweeps.is_empty() || sweeps.len() != seeds.len() {
            p.push(
                "seeds",
                format!("{} sweeps for {} seeds", sweeps.len(), seeds.len()),
            );
            return Err(Error::Invalid(p.0));
        }
        let first = &sweeps[0];
        for (s, w) in seeds.iter().zip(sweeps) {
            if w.scenario.seed != *s || w.cells.len() != first.cells.len() {
                p.push("seeds", format!("the sweep of seed {s} does not match"));
            }
        }
        p.into_result(())?;
        let n = seeds.len();
        let dofs = first.dofs.len();
        let sensors = first.sensor_labels.len();
        let reference = |s: usize| &sweeps[s].error_ekf;
        let lag1 = |f: &dyn Fn(usize) -> Whiteness| -> Vec<Stat> {
            (0..sensors)
                .map(|c| Stat::of((0..n).map(|s| f(s).lag1_autocorrelation[c]).collect()))
                .collect()
        };
        let cells = first
            .cells
            .iter()
            .enumerate()
            .map(|(ci, c)| SeedsSweepCell {
                sh_window: Some(c.sh_window),
                ml_window: Some(c.ml_window),
                rmse: RmseStats::build(n, dofs, |s, l, d| rmse_of(&sweeps[s].cells[ci].rmse, l, d)),
                lag1_autocorrelation: lag1(&|s| sweeps[s].cells[ci].innovation.clone()),
                ratio_to_error_ekf: Some(RmseStats::build(n, dofs, |s, l, d| {
                    rmse_of(&sweeps[s].cells[ci].rmse, l, d) / rmse_of(&reference(s).rmse, l, d)
                })),
            })
            .collect();
        let error_ekf = SeedsSweepCell {
            sh_window: None,
            ml_window: None,
            rmse: RmseStats::build(n, dofs, |s, l, d| rmse_of(&reference(s).rmse, l, d)),
            lag1_autocorrelation: lag1(&|s| reference(s).innovation.clone()),
            ratio_to_error_ekf: None,
        };
        Ok(Self {
            seeds: seeds.to_vec(),
            scenario: first.scenario.clone(),
            dofs: first.dofs.clone(),
            sensor_labels: first.sensor_labels.clone(),
            sh_windows: first.sh_windows.clone(),
            ml_windows: first.ml_windows.clone(),
            cells,
            error_ekf,
        })
    }

    pub fn cell(&self, sh: usize, ml: usize) -> Option<&SeedsSweepCell> {
        self.cells
            .iter()
            .find(|c| c.sh_window == Some(sh) && c.ml_window == Some(ml))
    }
}
