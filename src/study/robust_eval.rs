//! The robust shaping rule's evaluation (docs/RESULTS.md, "The robust rule
//! on mixed sets"; `mbkf robust-eval`): AerrorEKF and AerrorEKF_SH with
//! `shapingRule: "robust"` on the paper's eight sets and every mixed set of
//! [`MIXED_SETS`](super::mixed_sets::MIXED_SETS) on both presets, over the
//! tuning seeds 1-10 and the judging seeds 11-20, each set judged against
//! the criteria fixed before tuning ([`MAX_RATIO`], [`ENCODER_MAX_RATIO`],
//! [`LAG1_BANDS`]).
//!
//! One piece of work is one scenario (set and seed) with both methods,
//! [`EvalPiece`], run by [`run_compare_scenario`]; the CLI runs them in
//! parallel and [`RobustEvaluation::from_runs`] assembles them.

use super::compare::CompareRun;
use super::mixed_sets::{mixed_set_names, preset_mixed_specs};
use crate::error::Result;
use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::result::MethodSummary;
use crate::experiment::scenario::{Mechanism, Scenario, Sensors};
use crate::filter::ShapingRule;
use crate::model::linkage::{presets, Linkage};
use crate::model::sensors::SET_NAMES;
use crate::observers::Method;
use serde::Serialize;

pub use super::compare::run_compare_scenario;

/// Force and acceleration RMSE of AerrorEKF_SH (mean over the seeds) over
/// AerrorEKF's, on every DOF of every set: at most this.
pub const MAX_RATIO: f64 = 1.02;
/// ... and on the paper's encoder sets at most this (what the rule gives
/// there before the mixed sets).
pub const ENCODER_MAX_RATIO: f64 = 0.90;
/// |lag-1| of each innovation (mean over seeds) above AerrorEKF's by at most
/// this many white-noise bands 1.96/sqrt(samples).
pub const LAG1_BANDS: f64 = 1.0;

/// The two ranges of seeds: tuning and judging.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum SeedRange {
    /// Seeds 1-10: rule changes are tried on these.
    Tuning,
    /// Seeds 11-20: the rule is judged on these.
    Judging,
}

impl SeedRange {
    pub const BOTH: [SeedRange; 2] = [SeedRange::Tuning, SeedRange::Judging];

    pub fn seeds(self) -> Vec<u32> {
        match self {
            SeedRange::Tuning => (1..=10).collect(),
            SeedRange::Judging => (11..=20).collect(),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SeedRange::Tuning => "tuning",
            SeedRange::Judging => "judging",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::BOTH.into_iter().find(|r| r.name() == name)
    }
}

/// One set of the evaluation on one preset.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalSet {
    pub mechanism: String,
    /// A name of the paper's [`SET_NAMES`] or of the mixed sets.
    pub set: String,
    /// One of the paper's eight.
    pub paper: bool,
    pub sensors: Sensors,
}

impl EvalSet {
    /// A paper set whose sensors are encoders only (the encoder criterion).
    pub fn encoder_set(&self) -> bool {
        self.paper && self.set == "encoder"
    }
}

/// Every set of the evaluation: per preset, the paper's four, then the
/// mixed sets defined on it.
pub fn evaluation_sets() -> Result<Vec<EvalSet>> {
    let mut out = Vec::new();
    for mechanism in presets::PAPER_NAMES {
        let d = presets::by_name(mechanism).expect("a preset name");
        let g = Linkage::new(&d)?.dofs.len();
        for set in SET_NAMES {
            out.push(EvalSet {
                mechanism: mechanism.into(),
                set: set.into(),
                paper: true,
                sensors: Sensors::Named(set.into()),
            });
        }
        for set in mixed_set_names(g) {
            out.push(EvalSet {
                mechanism: mechanism.into(),
                set: set.into(),
                paper: false,
                sensors: Sensors::Custom(preset_mixed_specs(set, mechanism)?),
            });
        }
    }
    Ok(out)
}

/// One scenario of the evaluation: set `set` (an index into the sets) and
/// one seed of `range`, with AerrorEKF and AerrorEKF_SH (robust).
#[derive(Debug, Clone)]
pub struct EvalPiece {
    pub set: usize,
    pub range: SeedRange,
    pub scenario: Scenario,
}

/// The scenarios of `sets` over the seeds of `ranges`, from `base` (its
/// duration, warm-up and filter fields; the methods, rule, mechanism,
/// sensors and seed are replaced).
pub fn evaluation_pieces(
    sets: &[EvalSet],
    ranges: &[SeedRange],
    base: &Scenario,
) -> Vec<EvalPiece> {
    let mut out = Vec::new();
    for (i, s) in sets.iter().enumerate() {
        for &range in ranges {
            for seed in range.seeds() {
                let mut sc = Scenario {
                    mechanism: Mechanism::Preset(s.mechanism.clone()),
                    sensors: s.sensors.clone(),
                    methods: vec![Method::AERROR_EKF, Method::AERROR_EKF_SH],
                    seed,
                    ..base.clone()
                };
                sc.filter.shaping_rule = ShapingRule::ROBUST;
                out.push(EvalPiece {
                    set: i,
                    range,
                    scenario: sc,
                });
            }
        }
    }
    out
}

/// One set over one range of seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SetResult {
    pub mechanism: String,
    pub set: String,
    pub paper: bool,
    pub range: SeedRange,
    /// The seeds both methods completed.
    pub seeds: Vec<u32>,
    pub dofs: Vec<String>,
    pub sensor_labels: Vec<String>,
    /// Per DOF: AerrorEKF_SH's RMSE (mean over the seeds) over AerrorEKF's.
    pub force: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub position: Vec<f64>,
    /// Per sensor: |lag-1| of AerrorEKF_SH's innovation (mean over the
    /// seeds) minus AerrorEKF's, in bands 1.96/sqrt(samples).
    pub lag1_excess: Vec<f64>,
    /// Seeds on which a method failed ("seed: method: reason"); a seed on
    /// which AerrorEKF failed is left out of the ratios.
    pub failures: Vec<String>,
    /// Seeds on which AerrorEKF_SH failed and AerrorEKF did not (a miss).
    pub shaping_failed: Vec<u32>,
    /// The criteria this set misses (empty: it passes).
    pub misses: Vec<String>,
}

impl SetResult {
    pub fn passes(&self) -> bool {
        self.misses.is_empty()
    }

    /// The largest force and acceleration ratio over the DOFs.
    pub fn worst(&self) -> (f64, f64) {
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (max(&self.force), max(&self.acceleration))
    }
}

/// The criteria `r` misses: every ratio at most [`MAX_RATIO`] (at most
/// [`ENCODER_MAX_RATIO`] on `encoder_set`), every lag-1 excess at most
/// [`LAG1_BANDS`], AerrorEKF_SH completing wherever AerrorEKF does.
pub fn misses(r: &SetResult, encoder_set: bool) -> Vec<String> {
    let mut out = Vec::new();
    let limit = if encoder_set {
        ENCODER_MAX_RATIO
    } else {
        MAX_RATIO
    };
    for (level, values) in [("force", &r.force), ("acceleration", &r.acceleration)] {
        for (d, &v) in values.iter().enumerate() {
            // NaN (nothing ran) is a miss too.
            if !(v <= limit) {
                out.push(format!("{level} {} {v:.3} > {limit}", r.dofs[d]));
            }
        }
    }
    for (j, &e) in r.lag1_excess.iter().enumerate() {
        if !(e <= LAG1_BANDS) {
            out.push(format!(
                "lag-1 {} +{e:.2} bands > {LAG1_BANDS}",
                r.sensor_labels[j]
            ));
        }
    }
    if !r.shaping_failed.is_empty() {
        out.push(format!(
            "AerrorEKF_SH failed where AerrorEKF ran: seeds {:?}",
            r.shaping_failed
        ));
    }
    if r.seeds.is_empty() {
        out.push("no seed completed".into());
    }
    out
}

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RobustEvaluation {
    /// One per set and range, in the order of the sets, then the ranges.
    pub results: Vec<SetResult>,
}

impl RobustEvaluation {
    /// Assembles the runs of `pieces` (`runs[i]` is the run of `pieces[i]`).
    pub fn from_runs(sets: &[EvalSet], pieces: &[EvalPiece], runs: &[CompareRun]) -> Self {
        let mut keys: Vec<(usize, SeedRange)> = Vec::new();
        for p in pieces {
            if !keys.contains(&(p.set, p.range)) {
                keys.push((p.set, p.range));
            }
        }
        let results = keys
            .into_iter()
            .map(|(set, range)| {
                let of: Vec<&CompareRun> = pieces
                    .iter()
                    .zip(runs)
                    .filter(|(p, _)| p.set == set && p.range == range)
                    .map(|(_, r)| r)
                    .collect();
                set_result(&sets[set], range, &of)
            })
            .collect();
        Self { results }
    }

    /// The result of a set (mechanism and name) on a range.
    pub fn result(&self, mechanism: &str, set: &str, range: SeedRange) -> Option<&SetResult> {
        self.results
            .iter()
            .find(|r| r.mechanism == mechanism && r.set == set && r.range == range)
    }
}

fn set_result(s: &EvalSet, range: SeedRange, runs: &[&CompareRun]) -> SetResult {
    let (dofs, sensor_labels) = runs
        .first()
        .map(|r| (r.dofs.clone(), r.sensor_labels.clone()))
        .unwrap_or_default();
    let mut failures = Vec::new();
    let mut shaping_failed = Vec::new();
    let mut done = Vec::new();
    for r in runs {
        let mut ok = Vec::new();
        for res in &r.results {
            match res {
                Ok(summary) => ok.push(summary),
                Err(f) => failures.push(format!("{}: {}: {}", f.seed, f.method.name(), f.reason)),
            }
        }
        match (&r.results[..], &ok[..]) {
            (_, [a, sh]) => done.push((r.scenario.seed, *a, *sh)),
            ([Ok(_), Err(_)], _) => shaping_failed.push(r.scenario.seed),
            _ => {}
        }
    }
    let mean = |f: &dyn Fn(&MethodSummary) -> f64, sh: bool| {
        done.iter()
            .map(|(_, a, b)| f(if sh { b } else { a }))
            .sum::<f64>()
            / done.len() as f64
    };
    let ratio = |level: Level| -> Vec<f64> {
        (0..dofs.len())
            .map(|d| {
                let f = |m: &MethodSummary| m.rmse.level(level)[d];
                mean(&f, true) / mean(&f, false)
            })
            .collect()
    };
    let lag1_excess = (0..sensor_labels.len())
        .map(|j| {
            let f = |m: &MethodSummary| m.innovation.lag1_autocorrelation[j];
            let band = done
                .first()
                .map(|(_, a, _)| 1.96 / (a.innovation.samples as f64).sqrt())
                .unwrap_or(f64::NAN);
            (mean(&f, true).abs() - mean(&f, false).abs()) / band
        })
        .collect();
    let mut r = SetResult {
        mechanism: s.mechanism.clone(),
        set: s.set.clone(),
        paper: s.paper,
        range,
        seeds: done.iter().map(|(seed, _, _)| *seed).collect(),
        force: ratio(Level::Force),
        acceleration: ratio(Level::Acceleration),
        position: ratio(Level::Position),
        lag1_excess,
        failures,
        shaping_failed,
        misses: Vec::new(),
        dofs,
        sensor_labels,
    };
    r.misses = misses(&r, s.encoder_set());
    r
}

/// The evaluation as Markdown: per range, one row per set (per-DOF ratios,
/// the largest lag-1 excess, pass or the misses), then the count.
pub fn robust_eval_markdown(e: &RobustEvaluation) -> String {
    let mut out = String::new();
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for range in SeedRange::BOTH {
        let rows: Vec<&SetResult> = e.results.iter().filter(|r| r.range == range).collect();
        if rows.is_empty() {
            continue;
        }
        let seeds = range.seeds();
        out.push_str(&format!(
            "### {} seeds {}-{}: AerrorEKF_SH (robust) over AerrorEKF\n\n",
            range.name(),
            seeds[0],
            seeds[seeds.len() - 1]
        ));
        out.push_str(
            "| mechanism | set | force / AerrorEKF | acceleration / AerrorEKF | position / AerrorEKF | max lag-1 excess / band | result |\n\
             |---|---|---|---|---|---|---|\n",
        );
        for r in &rows {
            let lag = r
                .lag1_excess
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            out.push_str(&format!(
                "| {} | {}{} | {} | {} | {} | {:+.2} | {} |\n",
                r.mechanism,
                r.set,
                if r.paper { "" } else { " (mixed)" },
                list(&r.force),
                list(&r.acceleration),
                list(&r.position),
                lag,
                if r.passes() && r.failures.is_empty() {
                    "pass".to_string()
                } else if r.passes() {
                    format!(
                        "pass ({} of 10 seeds: AerrorEKF failed on the others)",
                        r.seeds.len()
                    )
                } else {
                    format!("FAIL: {}", r.misses.join("; "))
                }
            ));
        }
        let passed = rows.iter().filter(|r| r.passes()).count();
        let (f, a) = rows
            .iter()
            .fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |(f, a), r| {
                let (rf, ra) = r.worst();
                (f.max(rf), a.max(ra))
            });
        out.push_str(&format!(
            "\n{passed} of {} sets pass; largest force ratio {f:.3}, acceleration {a:.3}.\n\n",
            rows.len()
        ));
    }
    out
}
