//! The comparison tables of the page's Paper view, built here so that the
//! page only renders them (issue 9, "one source of truth"): from the runs
//! of the comparison (one seed), the parts of the window studies and,
//! optionally, the study over seeds and rules, the figures' data, the
//! tables with the paper's values alongside, the paper's claims with their
//! verdicts, and the rows of the comparison CSV.
//!
//! Any subset of the runs may be given (the page draws while its workers
//! still run): a missing value is `None` and a claim is checked on the
//! runs there are. Lookups never index out of range, so malformed input
//! gives missing values, not a panic.

use crate::experiment::run::{MethodSummary, Rmse, RunResult};
use crate::filter::Method;
use crate::model::sensors::SET_NAMES;
use crate::study::seeds::{SeedsStudy, Stat};
use crate::study::{
    mechanism_name, paper_reference, rmse_level, sensors_name, PaperReference, Sweep, SweepCell,
    PAPER_MECHANISMS,
};
use serde::Serialize;

/// The RMSE levels as the page names them: key, label, unit.
pub const LEVELS: [(&str, &str, &str); 4] = [
    ("position", "Position", "rad"),
    ("velocity", "Velocity", "rad/s"),
    ("acceleration", "Acceleration", "rad/s²"),
    ("force", "Force", "N m"),
];

/// The three methods of the comparison's CSV columns, in order.
const CSV_METHODS: [Method; 3] = [Method::ERROR_EKF, Method::AERROR_EKF, Method::AERROR_EKF_SH];

/// How the page writes a number.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "camelCase")]
pub enum Format {
    /// Three significant digits (the page's `num`).
    Sig3,
    /// Fixed decimals with a typographic minus, then `suffix`.
    Fixed { decimals: usize, suffix: String },
    /// Fixed decimals as the paper prints them (ASCII minus).
    Decimals { decimals: usize },
}

/// A piece of a claim's detail: text, or a number with its format.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Piece {
    Text { text: String },
    Number { value: f64, format: Format },
}

fn text(t: impl Into<String>) -> Piece {
    Piece::Text { text: t.into() }
}

/// One of the paper's statements, checked on the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Claim {
    pub statement: String,
    pub detail: Vec<Piece>,
    pub holds: bool,
}

/// The claims checked on one set of runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Claims {
    pub caption: String,
    pub claims: Vec<Claim>,
}

/// A header cell (`colspan`, `rowspan` 1 when not spanning).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct HeaderCell {
    pub text: String,
    pub colspan: usize,
    pub rowspan: usize,
}

fn th(t: impl Into<String>) -> HeaderCell {
    HeaderCell {
        text: t.into(),
        colspan: 1,
        rowspan: 1,
    }
}

/// A body cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "camelCase")]
pub enum Cell {
    /// The row's header.
    Head {
        text: String,
    },
    Text {
        text: String,
    },
    /// A value in the table's format, `mean ± std` when `std` is given.
    Value {
        value: Option<f64>,
        std: Option<f64>,
    },
    /// Ours over the paper's, spanning `rowspan` rows.
    Pair {
        value: Option<f64>,
        paper: Option<f64>,
        rowspan: usize,
    },
}

/// A table: `id` names it for the page (its `data-testid`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Table {
    pub id: String,
    pub caption: Option<String>,
    pub header: Vec<Vec<HeaderCell>>,
    pub rows: Vec<Vec<Cell>>,
    pub format: Format,
}

/// A titled group of tables, with the claims checked on them.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TableGroup {
    pub title: String,
    pub note: Option<String>,
    /// Tables wider than the page scroll on their own.
    pub wide: bool,
    pub tables: Vec<Table>,
    pub claims: Option<Claims>,
}

/// A category of the accuracy charts: a sensor set and a DOF.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Category {
    pub sensors: String,
    pub dof: String,
}

/// The bar chart of one RMSE level: `values[method][category]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LevelChart {
    pub level: String,
    pub label: String,
    pub unit: String,
    pub values: Vec<Vec<Option<f64>>>,
}

/// The accuracy of one mechanism over the sensor sets (Figures 10, 15).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct AccuracySection {
    pub mechanism: String,
    pub title: String,
    pub dofs: Vec<String>,
    pub categories: Vec<Category>,
    pub methods: Vec<Method>,
    pub charts: Vec<LevelChart>,
    pub claims: Claims,
}

/// A cell of the comparison CSV.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum CsvCell {
    Empty,
    Text(String),
    Number(f64),
    /// Written `mean ± std` like the tables.
    MeanStd {
        mean: f64,
        std: f64,
    },
}

impl From<&str> for CsvCell {
    fn from(s: &str) -> Self {
        CsvCell::Text(s.into())
    }
}

impl From<String> for CsvCell {
    fn from(s: String) -> Self {
        CsvCell::Text(s)
    }
}

impl From<Option<f64>> for CsvCell {
    fn from(v: Option<f64>) -> Self {
        v.map_or(CsvCell::Empty, CsvCell::Number)
    }
}

/// The header of the comparison CSV.
pub const CSV_HEADER: [&str; 8] = [
    "section",
    "mechanism",
    "sensors",
    "item",
    "errorEKF",
    "AerrorEKF",
    "AerrorEKF_SH",
    "paper",
];

/// Everything the Paper view shows of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperTables {
    /// Per mechanism of the paper, in its order.
    pub accuracy: Vec<AccuracySection>,
    /// The study over seeds (per mechanism), the window tables (Tables
    /// 4-5), the cost (Figure 16), in this order.
    pub groups: Vec<TableGroup>,
    /// The comparison CSV: [`CSV_HEADER`] and its rows.
    pub csv_header: Vec<String>,
    pub csv: Vec<Vec<CsvCell>>,
}

/// The runs of one sensor set: the first run of each (mechanism, set).
struct Runs<'a>(&'a [RunResult]);

impl<'a> Runs<'a> {
    fn run(&self, mechanism: &str, sensors: &str) -> Option<&'a RunResult> {
        self.0.iter().find(|r| {
            mechanism_name(&r.scenario) == mechanism && sensors_name(&r.scenario) == sensors
        })
    }
    fn method(&self, mechanism: &str, sensors: &str, m: Method) -> Option<&'a MethodSummary> {
        self.run(mechanism, sensors)?
            .methods
            .iter()
            .find(|x| x.method == m)
    }
}

fn at(r: &Rmse, level: usize, dof: usize) -> Option<f64> {
    rmse_level(r, level).get(dof).copied()
}

/// The element at `floor(n / 2)` of the sorted values (the page's median).
fn median(mut v: Vec<f64>) -> f64 {
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

fn encoder_claim(reference: &PaperReference, worst: f64, suffix: &str) -> Claim {
    Claim {
        statement: format!(
            "Position RMSE with the encoder is below the encoder’s own noise ({} rad){suffix}",
            reference.encoder_std
        ),
        detail: vec![
            text("largest: "),
            Piece::Number {
                value: worst,
                format: Format::Sig3,
            },
            text(" rad"),
        ],
        holds: worst < reference.encoder_std,
    }
}

fn median_claim(statement: String, what: &str, med: f64) -> Claim {
    Claim {
        statement,
        detail: vec![
            text(what),
            Piece::Number {
                value: med,
                format: Format::Fixed {
                    decimals: 2,
                    suffix: String::new(),
                },
            },
        ],
        holds: med < 1.5,
    }
}

/// The accuracy section of `mechanism` from the single-seed runs, and its
/// CSV rows.
fn accuracy(
    runs: &Runs,
    reference: &PaperReference,
    mechanism: &str,
    csv: &mut Vec<Vec<CsvCell>>,
) -> AccuracySection {
    let first = SET_NAMES.iter().find_map(|s| runs.run(mechanism, s));
    let dofs = first.map_or(Vec::new(), |r| r.labels.dofs.clone());
    let methods: Vec<Method> =
        first.map_or(Vec::new(), |r| r.methods.iter().map(|m| m.method).collect());
    let categories = SET_NAMES
        .iter()
        .flat_map(|s| {
            dofs.iter().map(|d| Category {
                sensors: (*s).into(),
                dof: d.clone(),
            })
        })
        .collect();
    let charts = LEVELS
        .iter()
        .enumerate()
        .map(|(l, (key, label, unit))| LevelChart {
            level: (*key).into(),
            label: (*label).into(),
            unit: (*unit).into(),
            values: methods
                .iter()
                .map(|&m| {
                    SET_NAMES
                        .iter()
                        .flat_map(|s| {
                            let summary = runs.method(mechanism, s, m);
                            (0..dofs.len()).map(move |i| summary.and_then(|x| at(&x.rmse, l, i)))
                        })
                        .collect()
                })
                .collect(),
        })
        .collect();

    let mut claims = Vec::new();
    let (mut wins, mut cases) = (0usize, 0usize);
    let mut ratios = Vec::new();
    for s in SET_NAMES {
        let Some(r) = runs.run(mechanism, s) else {
            continue;
        };
        let get = |m| runs.method(mechanism, s, m);
        let (e, a, sh) = (
            get(Method::ERROR_EKF),
            get(Method::AERROR_EKF),
            get(Method::AERROR_EKF_SH),
        );
        for (l, (key, _, unit)) in LEVELS.iter().enumerate() {
            for (i, dof) in r.labels.dofs.iter().enumerate() {
                let v = |x: Option<&MethodSummary>| x.and_then(|x| at(&x.rmse, l, i));
                if let (Some(a), Some(sh)) = (v(a), v(sh)) {
                    cases += 1;
                    if sh < a {
                        wins += 1;
                    }
                }
                if let (Some(e), Some(sh)) = (v(e), v(sh)) {
                    ratios.push(sh / e);
                }
                let mut row: Vec<CsvCell> = vec![
                    "rmse".into(),
                    mechanism.into(),
                    s.into(),
                    format!("{key} {dof} ({unit})").into(),
                ];
                row.extend(CSV_METHODS.iter().map(|&m| v(get(m)).into()));
                row.push(CsvCell::Text(String::new()));
                csv.push(row);
            }
        }
    }
    if let Some(enc) = runs.run(mechanism, "encoder") {
        let worst = enc
            .methods
            .iter()
            .flat_map(|m| m.rmse.position.iter().copied())
            .fold(f64::NEG_INFINITY, f64::max);
        claims.push(encoder_claim(reference, worst, ""));
    }
    if cases > 0 {
        claims.push(Claim {
            statement: "AerrorEKF_SH beats AerrorEKF in most cases".into(),
            detail: vec![text(format!(
                "{wins} of {cases} (sensor set × level × DOF)"
            ))],
            holds: 2 * wins > cases,
        });
    }
    if !ratios.is_empty() {
        claims.push(median_claim(
            "AerrorEKF_SH reaches about the errorEKF’s (hand-tuned) accuracy".into(),
            "median RMSE ratio AerrorEKF_SH / errorEKF: ",
            median(ratios),
        ));
    }
    AccuracySection {
        mechanism: mechanism.into(),
        title: format!(
            "Accuracy, {mechanism} (paper Figure {})",
            if mechanism == "four-bar" { 10 } else { 15 }
        ),
        dofs,
        categories,
        methods,
        charts,
        claims: Claims {
            caption: "The paper’s statements, checked on these runs".into(),
            claims,
        },
    }
}

fn stat_level(r: &crate::study::seeds::RmseStats, l: usize) -> &[Stat] {
    match l {
        0 => &r.position,
        1 => &r.velocity,
        2 => &r.acceleration,
        _ => &r.force,
    }
}

/// Per mechanism: the RMSE over seeds (mean ± std) and the claims checked
/// on the means for every rule.
fn seeds_groups(
    study: &SeedsStudy,
    reference: &PaperReference,
    csv: &mut Vec<Vec<CsvCell>>,
) -> Vec<TableGroup> {
    let n = study.seeds.len();
    let mut rules = Vec::new();
    for r in study.rows.iter().filter_map(|r| r.shaping_rule) {
        if !rules.contains(&r) {
            rules.push(r);
        }
    }
    let mut out = Vec::new();
    for mechanism in PAPER_MECHANISMS {
        let mrows: Vec<_> = study
            .rows
            .iter()
            .filter(|r| r.mechanism == mechanism)
            .collect();
        let Some(first) = mrows.first() else { continue };
        let dofs = &first.dofs;
        let cols: Vec<(usize, usize)> = (0..LEVELS.len())
            .flat_map(|l| (0..dofs.len()).map(move |i| (l, i)))
            .collect();
        let mut header = vec![th("sensors"), th("method")];
        header.extend(cols.iter().map(|&(l, i)| {
            let (_, label, unit) = LEVELS[l];
            th(if dofs.len() > 1 {
                format!("{label} {} ({unit})", dofs[i])
            } else {
                format!("{label} ({unit})")
            })
        }));
        let mut rows = Vec::new();
        for r in &mrows {
            let stat = |l: usize, i: usize| stat_level(&r.rmse, l).get(i);
            for &(l, i) in &cols {
                let (key, _, unit) = LEVELS[l];
                let rule = r
                    .shaping_rule
                    .map_or(String::new(), |x| format!(", {} rule", x.name()));
                let mut row: Vec<CsvCell> = vec![
                    "seeds".into(),
                    mechanism.into(),
                    r.sensors.as_str().into(),
                    format!(
                        "{key} {} ({unit}) mean ± std over {n} seeds{rule}",
                        dofs.get(i).map_or("", String::as_str)
                    )
                    .into(),
                ];
                // In the method's column of the CSV.
                row.extend(CSV_METHODS.iter().map(|&m| match stat(l, i) {
                    Some(s) if m == r.method => CsvCell::MeanStd {
                        mean: s.mean,
                        std: s.std,
                    },
                    _ => CsvCell::Text(String::new()),
                }));
                row.push(CsvCell::Text(String::new()));
                csv.push(row);
            }
            let mut cells = vec![
                Cell::Text {
                    text: r.sensors.clone(),
                },
                Cell::Head { text: r.label() },
            ];
            cells.extend(cols.iter().map(|&(l, i)| Cell::Value {
                value: stat(l, i).map(|s| s.mean),
                std: stat(l, i).map(|s| s.std),
            }));
            rows.push(cells);
        }
        let mut claims = Vec::new();
        let enc: Vec<_> = mrows.iter().filter(|r| r.sensors == "encoder").collect();
        if !enc.is_empty() {
            let worst = enc
                .iter()
                .flat_map(|r| r.rmse.position.iter().map(|s| s.mean))
                .fold(f64::NEG_INFINITY, f64::max);
            claims.push(encoder_claim(reference, worst, ", mean over seeds"));
        }
        for &rule in &rules {
            let (mut wins, mut cases) = (0usize, 0usize);
            let mut to_e = Vec::new();
            for r in mrows
                .iter()
                .filter(|r| r.method == Method::AERROR_EKF_SH && r.shaping_rule == Some(rule))
            {
                let a = r.ratios.iter().find(|x| x.to == Method::AERROR_EKF);
                let e = r.ratios.iter().find(|x| x.to == Method::ERROR_EKF);
                for l in 0..LEVELS.len() {
                    for i in 0..dofs.len() {
                        if let Some(q) = a.and_then(|a| stat_level(&a.rmse, l).get(i)) {
                            cases += 1;
                            if q.mean < 1.0 {
                                wins += 1;
                            }
                        }
                        if let Some(q) = e.and_then(|e| stat_level(&e.rmse, l).get(i)) {
                            to_e.push(q.mean);
                        }
                    }
                }
            }
            let name = rule.name();
            if cases > 0 {
                claims.push(Claim {
                    statement: format!("AerrorEKF_SH ({name}) beats AerrorEKF in most cases"),
                    detail: vec![text(format!(
                        "{wins} of {cases} with a mean per-seed RMSE ratio below 1"
                    ))],
                    holds: 2 * wins > cases,
                });
            }
            if !to_e.is_empty() {
                claims.push(median_claim(
                    format!(
                        "AerrorEKF_SH ({name}) reaches about the errorEKF’s (hand-tuned) accuracy"
                    ),
                    "median of the mean per-seed RMSE ratios to errorEKF: ",
                    median(to_e),
                ));
            }
        }
        out.push(TableGroup {
            title: format!(
                "{mechanism}: RMSE over {n} seed{} (mean ± std)",
                if n > 1 { "s" } else { "" }
            ),
            note: None,
            wide: true,
            tables: vec![Table {
                id: format!("paper-seeds-{mechanism}"),
                caption: None,
                header: vec![header],
                rows,
                format: Format::Sig3,
            }],
            claims: (!claims.is_empty()).then(|| Claims {
                caption: format!("The paper’s statements, checked on the means over {n} seeds"),
                claims,
            }),
        });
    }
    out
}

/// The window tables (Tables 4-5) from the sweep parts, ours over the
/// paper's; the errorEKF column from the sweep, else from the comparison.
fn window_groups(
    runs: &Runs,
    sweeps: &[Sweep],
    reference: &PaperReference,
    csv: &mut Vec<Vec<CsvCell>>,
) -> Vec<TableGroup> {
    let mut out = Vec::new();
    for sw in &reference.sweeps {
        let (mech, sens) = (sw.mechanism.as_str(), sw.sensors.as_str());
        let parts: Vec<&Sweep> = sweeps
            .iter()
            .filter(|p| mechanism_name(&p.scenario) == mech && sensors_name(&p.scenario) == sens)
            .collect();
        let cell = |sh: usize, ml: usize| -> Option<&SweepCell> {
            parts.iter().find_map(|p| p.cell(sh, ml))
        };
        let e = parts
            .first()
            .map(|p| &p.error_ekf)
            .or_else(|| runs.method(mech, sens, Method::ERROR_EKF));
        let labels = runs
            .run(mech, sens)
            .map(|r| &r.labels.sensors)
            .or_else(|| parts.first().map(|p| &p.sensor_labels));
        let id = format!(
            "paper-{}",
            sw.table
                .replace(char::is_whitespace, "")
                .to_ascii_lowercase()
        );
        let many = sw.error_ekf_lag1.len() > 1;
        let tables = sw
            .error_ekf_lag1
            .iter()
            .enumerate()
            .map(|(j, &paper_e)| {
                let lag1 = |c: Option<&SweepCell>| {
                    c.and_then(|c| c.innovation.lag1_autocorrelation.get(j).copied())
                };
                let rows = sw
                    .sh_windows
                    .iter()
                    .enumerate()
                    .map(|(a, &sh)| {
                        let mut cells = vec![Cell::Head {
                            text: sh.to_string(),
                        }];
                        for (b, &ml) in sw.ml_windows.iter().enumerate() {
                            let c = cell(sh, ml);
                            let ours = lag1(c);
                            let theirs = sw.lag1.get(j).and_then(|t| t.get(a)?.get(b).copied());
                            if c.is_some() {
                                csv.push(vec![
                                    sw.table.as_str().into(),
                                    mech.into(),
                                    sens.into(),
                                    format!("sensor {} SH {sh} ML {ml}", j + 1).into(),
                                    "".into(),
                                    "".into(),
                                    ours.into(),
                                    theirs.into(),
                                ]);
                            }
                            cells.push(Cell::Pair {
                                value: ours,
                                paper: theirs,
                                rowspan: 1,
                            });
                        }
                        if a == 0 {
                            cells.push(Cell::Pair {
                                value: e.and_then(|e| {
                                    e.innovation.lag1_autocorrelation.get(j).copied()
                                }),
                                paper: Some(paper_e),
                                rowspan: sw.sh_windows.len(),
                            });
                        }
                        cells
                    })
                    .collect();
                if let Some(e) = e {
                    csv.push(vec![
                        sw.table.as_str().into(),
                        mech.into(),
                        sens.into(),
                        format!("sensor {} errorEKF", j + 1).into(),
                        e.innovation.lag1_autocorrelation.get(j).copied().into(),
                        "".into(),
                        "".into(),
                        Some(paper_e).into(),
                    ]);
                }
                let label = labels
                    .and_then(|l| l.get(j).cloned())
                    .unwrap_or_else(|| format!("sensor {}", j + 1));
                Table {
                    id: id.clone(),
                    caption: Some(if many {
                        format!("({}) {label}", ['a', 'b', 'c', 'd'].get(j).unwrap_or(&'?'))
                    } else {
                        label
                    }),
                    header: vec![
                        vec![
                            HeaderCell {
                                rowspan: 2,
                                ..th("SH ↓")
                            },
                            HeaderCell {
                                colspan: sw.ml_windows.len(),
                                ..th("AerrorEKF_SH, ML →")
                            },
                            HeaderCell {
                                rowspan: 2,
                                ..th("errorEKF")
                            },
                        ],
                        sw.ml_windows.iter().map(|ml| th(ml.to_string())).collect(),
                    ],
                    rows,
                    format: Format::Decimals {
                        decimals: sw.decimals,
                    },
                }
            })
            .collect();
        out.push(TableGroup {
            title: format!(
                "Lag-1 autocorrelation of the innovation, {mech} with {sens} (paper {})",
                sw.table
            ),
            note: Some("Ours in bold, the paper’s below, with the paper’s decimals.".into()),
            wide: false,
            tables,
            claims: None,
        });
    }
    out
}

/// The observer cost relative to errorEKF (Figure 16): ours the mean of
/// the runs' cost ratios over the sensor sets.
fn cost_group(runs: &Runs, reference: &PaperReference, csv: &mut Vec<Vec<CsvCell>>) -> TableGroup {
    let methods = [Method::AERROR_EKF, Method::AERROR_EKF_SH];
    let mut rows = Vec::new();
    for mechanism in PAPER_MECHANISMS {
        let mean = |m: Method| {
            let xs: Vec<f64> = SET_NAMES
                .iter()
                .filter_map(|s| runs.method(mechanism, s, m)?.cost_ratio)
                .filter(|x| x.is_finite())
                .collect();
            if xs.is_empty() {
                f64::NAN
            } else {
                xs.iter().sum::<f64>() / xs.len() as f64
            }
        };
        let ours = methods.map(mean);
        let theirs = methods.map(|m| reference.cost_ratio(mechanism, m));
        let paper_text = theirs
            .iter()
            .map(|t| t.map_or("–".to_string(), |x| x.to_string()))
            .collect::<Vec<_>>()
            .join(" / ");
        csv.push(vec![
            "cost".into(),
            mechanism.into(),
            "mean of the four sets".into(),
            "ratio to errorEKF: AerrorEKF, AerrorEKF_SH".into(),
            "".into(),
            CsvCell::Number(ours[0]),
            CsvCell::Number(ours[1]),
            paper_text.into(),
        ]);
        let mut cells = vec![Cell::Head {
            text: mechanism.into(),
        }];
        cells.extend((0..2).map(|j| Cell::Pair {
            value: Some(ours[j]),
            paper: theirs[j],
            rowspan: 1,
        }));
        rows.push(cells);
    }
    TableGroup {
        title: "Cost relative to errorEKF (paper Figure 16; ours: mean over the four sensor sets)".into(),
        note: Some("Ours: WebAssembly, each run on one worker (several runs at once share the cores). The paper’s: MATLAB, whose windows are recomputed every step; here they are kept with running sums.".into()),
        wide: false,
        tables: vec![Table {
            id: "paper-cost".into(),
            caption: None,
            header: vec![vec![th(""), th("AerrorEKF"), th("AerrorEKF_SH")]],
            rows,
            format: Format::Fixed {
                decimals: 2,
                suffix: "×".into(),
            },
        }],
        claims: None,
    }
}

/// The Paper view's tables from the single-seed comparison runs `runs`
/// (any subset of the paper's scenarios, any order; the first run of a
/// mechanism and set counts), the window-study parts `sweeps` (any subset)
/// and, when the study ran over seeds or rules, its statistics.
pub fn paper_tables(
    runs: &[RunResult],
    sweeps: &[Sweep],
    seeds: Option<&SeedsStudy>,
) -> PaperTables {
    let reference = paper_reference();
    let runs = Runs(runs);
    let mut csv = Vec::new();
    let accuracy = PAPER_MECHANISMS
        .iter()
        .map(|m| accuracy(&runs, &reference, m, &mut csv))
        .collect();
    let mut groups = Vec::new();
    if let Some(study) = seeds {
        groups.extend(seeds_groups(study, &reference, &mut csv));
    }
    groups.extend(window_groups(&runs, sweeps, &reference, &mut csv));
    groups.push(cost_group(&runs, &reference, &mut csv));
    PaperTables {
        accuracy,
        groups,
        csv_header: CSV_HEADER.iter().map(|s| s.to_string()).collect(),
        csv,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_ran_yet_gives_empty_tables_and_no_claims() {
        let t = paper_tables(&[], &[], None);
        assert_eq!(t.accuracy.len(), 2);
        for a in &t.accuracy {
            assert!(a.claims.claims.is_empty() && a.methods.is_empty() && a.categories.is_empty());
        }
        // Tables 4 and 5 with the paper's values and none of ours, the cost.
        assert_eq!(t.groups.len(), 3);
        let t5 = &t.groups[1];
        assert_eq!(t5.tables.len(), 2, "two gyroscopes");
        assert_eq!(t5.tables[1].caption.as_deref(), Some("(b) sensor 2"));
        match &t5.tables[1].rows[0][1] {
            Cell::Pair { value, paper, .. } => assert_eq!((*value, *paper), (None, Some(0.187))),
            c => panic!("{c:?}"),
        }
        // Only the cost rows, with no ratio of ours.
        assert_eq!(t.csv.len(), 2);
        assert!(matches!(t.csv[0][5], CsvCell::Number(x) if x.is_nan()));
    }
}
