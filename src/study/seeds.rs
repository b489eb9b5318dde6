//! Multi-seed statistics of the paper's comparison (issue 10, item 4): the
//! same scenarios run with several noise seeds, every RMSE and lag-1
//! reported as mean, standard deviation and the per-seed values, with the
//! per-seed ratios between the methods of a sensor set.
//!
//! Like the rest of [`crate::study`], nothing here runs threads: the CLI
//! runs the scenarios of [`seeded_scenarios`] in parallel and hands the
//! results to [`SeedsStudy::from_runs`].

use crate::error::{Error, Problems, Result};
use crate::experiment::run::{MethodSummary, Rmse, RunResult, Whiteness};
use crate::experiment::scenario::Scenario;
use crate::filter::{Method, ShapingRule};
use crate::study::{markdown_table, mechanism_name, rmse_level, sensors_name, sig3, Sweep};
use serde::Serialize;
use std::fmt::Write as _;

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

    /// `mean ± std` with 3 significant digits.
    pub fn show(&self) -> String {
        format!("{} ± {}", sig3(self.mean), sig3(self.std))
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

impl RmseStats {
    /// From per-seed values `f(seed index, level, dof)`.
    fn build(seeds: usize, dofs: usize, f: impl Fn(usize, usize, usize) -> f64) -> Self {
        let level = |l: usize| {
            (0..dofs)
                .map(|d| Stat::of((0..seeds).map(|s| f(s, l, d)).collect()))
                .collect()
        };
        Self {
            position: level(0),
            velocity: level(1),
            acceleration: level(2),
            force: level(3),
        }
    }
}

/// The RMSE of `level` and `dof` (one function for runs, sweep cells and
/// the errorEKF column: all carry an [`Rmse`]).
fn rmse_of(r: &Rmse, level: usize, dof: usize) -> f64 {
    rmse_level(r, level)[dof]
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

fn seeds_text(seeds: &[u32]) -> String {
    let contiguous = seeds
        .iter()
        .enumerate()
        .all(|(i, &s)| s == seeds[0] + i as u32);
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if contiguous && seeds.len() > 2 => format!("seeds {a}-{b}"),
        _ => format!(
            "seeds {}",
            seeds
                .iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

const LEVEL_NAMES: [(&str, &str); 4] = [
    ("position", "rad"),
    ("velocity", "rad/s"),
    ("acceleration", "rad/s²"),
    ("force", "N m"),
];

fn level(r: &RmseStats, l: usize) -> &[Stat] {
    match l {
        0 => &r.position,
        1 => &r.velocity,
        2 => &r.acceleration,
        _ => &r.force,
    }
}

/// The study as Markdown: per mechanism the RMSE (mean ± std), the ratios
/// to AerrorEKF (mean ± std over the per-seed ratios, with min and max) and
/// the lag-1 autocorrelations.
pub fn seeds_markdown(study: &SeedsStudy) -> String {
    let mut out = String::new();
    let mut mechanisms: Vec<&str> = Vec::new();
    for r in &study.rows {
        if !mechanisms.contains(&r.mechanism.as_str()) {
            mechanisms.push(&r.mechanism);
        }
    }
    let what = seeds_text(&study.seeds);
    for mech in mechanisms {
        let rows: Vec<&SeedsRow> = study.rows.iter().filter(|r| r.mechanism == mech).collect();
        let Some(first) = rows.first() else { continue };
        let multi = first.dofs.len() > 1;
        let dof_name = |name: &str, d: &str, unit: &str| {
            if multi {
                format!("{name} {d} ({unit})")
            } else {
                format!("{name} ({unit})")
            }
        };
        let _ = writeln!(
            out,
            "### {mech}: RMSE after the warm-up, mean ± std over {what}\n"
        );
        let mut header = vec!["sensors".to_string(), "method".to_string()];
        for (name, unit) in LEVEL_NAMES {
            for d in &first.dofs {
                header.push(dof_name(name, d, unit));
            }
        }
        let body: Vec<Vec<String>> = rows
            .iter()
            .map(|r| {
                let mut c = vec![r.sensors.clone(), r.label()];
                for l in 0..4 {
                    c.extend(level(&r.rmse, l).iter().map(Stat::show));
                }
                c
            })
            .collect();
        out.push_str(&markdown_table(&header, &body));
        let _ = writeln!(
            out,
            "\n### {mech}: RMSE over AerrorEKF's, per seed (mean ± std [min, max]) over {what}\n"
        );
        let mut header = vec!["sensors".to_string(), "method".to_string()];
        for (name, _) in LEVEL_NAMES {
            for d in &first.dofs {
                header.push(if multi {
                    format!("{name} {d}")
                } else {
                    name.to_string()
                });
            }
        }
        let ratio_cell = |s: &Stat| {
            let lo = s.seeds.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = s.seeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            format!("{:.3} ± {:.3} [{lo:.3}, {hi:.3}]", s.mean, s.std)
        };
        let body: Vec<Vec<String>> = rows
            .iter()
            .filter_map(|r| {
                let q = r.ratio_to(Method::AERROR_EKF, None)?;
                let mut c = vec![r.sensors.clone(), r.label()];
                for l in 0..4 {
                    c.extend(level(&q.rmse, l).iter().map(ratio_cell));
                }
                Some(c)
            })
            .collect();
        if body.is_empty() {
            out.push_str("(AerrorEKF did not run: no ratios.)\n");
        } else {
            out.push_str(&markdown_table(&header, &body));
        }
        let _ = writeln!(
            out,
            "\n### {mech}: innovation lag-1 autocorrelation, mean ± std over {what}\n"
        );
        let header: Vec<String> = ["sensors", "method", "sensor", "lag-1", "95% band"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut body = Vec::new();
        for r in &rows {
            for (c, name) in r.sensor_labels.iter().enumerate() {
                let s = &r.lag1_autocorrelation[c];
                body.push(vec![
                    r.sensors.clone(),
                    r.label(),
                    name.clone(),
                    format!("{:.4} ± {:.4}", s.mean, s.std),
                    format!("{:.4}", 1.96 / (r.samples.max(1) as f64).sqrt()),
                ]);
            }
        }
        out.push_str(&markdown_table(&header, &body));
        out.push('\n');
    }
    out
}

// ---------------------------------------------------------------------------
// The window study over seeds
// ---------------------------------------------------------------------------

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

/// The window study over seeds as Markdown: per sensor the lag-1, per DOF
/// the RMSE of each level, as mean ± std (rows SH windows, columns ML
/// windows, errorEKF in the last column).
pub fn seeds_sweep_markdown(sw: &SeedsSweep) -> String {
    let mut out = String::new();
    let mech = mechanism_name(&sw.scenario);
    let sens = sensors_name(&sw.scenario);
    let what = seeds_text(&sw.seeds);
    let rule = sw.scenario.filter.shaping_rule.name();
    let mut header = vec!["SH \\ ML".to_string()];
    header.extend(sw.ml_windows.iter().map(|m| m.to_string()));
    header.push("errorEKF".into());
    let table = |f: &dyn Fn(&SeedsSweepCell) -> String| -> String {
        let body: Vec<Vec<String>> = sw
            .sh_windows
            .iter()
            .map(|&sh| {
                let mut row = vec![sh.to_string()];
                for &ml in &sw.ml_windows {
                    row.push(sw.cell(sh, ml).map_or_else(String::new, f));
                }
                row.push(f(&sw.error_ekf));
                row
            })
            .collect();
        markdown_table(&header, &body)
    };
    for (c, name) in sw.sensor_labels.iter().enumerate() {
        let _ = writeln!(
            out,
            "### {mech}, {sens} ({rule} rule): lag-1 autocorrelation of {name}, mean ± std over {what}\n"
        );
        out.push_str(&table(&|cell| {
            let s = &cell.lag1_autocorrelation[c];
            format!("{:.4} ± {:.4}", s.mean, s.std)
        }));
        out.push('\n');
    }
    for (l, (level_name, unit)) in LEVEL_NAMES.iter().enumerate() {
        for (d, dof) in sw.dofs.iter().enumerate() {
            let _ = writeln!(
                out,
                "### {mech}, {sens} ({rule} rule): RMSE of {level_name} of {dof} ({unit}), mean ± std over {what}\n"
            );
            out.push_str(&table(&|cell| level(&cell.rmse, l)[d].show()));
            out.push('\n');
        }
    }
    out
}
