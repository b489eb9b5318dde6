//! The page's Paper view, built here so that the page only renders them:
//! from the runs of the comparison (one seed), the parts of the window
//! studies and, optionally, the study over seeds and rules, the figures'
//! data, the tables with the paper's values alongside, the paper's claims
//! with their verdicts ([`crate::study::claims`]), and the rows of the
//! comparison CSV, all in the one table model ([`crate::study::report`]).
//!
//! Any subset of the runs may be given (the page draws while its workers
//! still run): a missing value is `None` and a claim is checked on the
//! runs there are. Lookups never index out of range, so malformed input
//! gives missing values, not a panic.

mod accuracy;
mod seeds;
mod windows;

use crate::experiment::levels::{Level, PerLevel};
use crate::experiment::run::{MethodSummary, Rmse, RunResult};
use crate::model::sensors::SET_NAMES;
use crate::observers::Method;
use crate::study::claims::Claims;
use crate::study::reference::PaperReference;
use crate::study::report::th;
use crate::study::seeds::SeedsStudy;
use crate::study::window::Sweep;
use crate::study::{mechanism_name, paper_reference, sensors_name, PAPER_MECHANISMS};
use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};

pub use crate::study::claims::{Claim, Piece};
pub use crate::study::report::{Cell, HeaderCell, NumberFormat, Table};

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

/// The header of the comparison CSV: one column per method of
/// [`PAPER_METHODS`](crate::observers::PAPER_METHODS) between the item and the paper's value.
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
#[derive(Debug, Clone, PartialEq)]
pub struct PaperTables {
    /// Per mechanism of the paper, in its order.
    pub accuracy: Vec<AccuracySection>,
    /// The study over seeds (per mechanism), the window tables (Tables
    /// 4-5), the cost (Figure 16), in this order.
    pub groups: Vec<TableGroup>,
    /// The comparison CSV, columns [`CSV_HEADER`]; the page receives it
    /// as `csvHeader` and `csv` ([`Table::csv_rows`]).
    pub csv: Table,
}

impl Serialize for PaperTables {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("PaperTables", 4)?;
        st.serialize_field("accuracy", &self.accuracy)?;
        st.serialize_field("groups", &self.groups)?;
        st.serialize_field("csvHeader", &self.csv.column_names())?;
        st.serialize_field("csv", &self.csv.csv_rows())?;
        st.end()
    }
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

/// The RMSE of `level` and `dof`, if the summary has that DOF.
fn at(r: &Rmse, level: Level, dof: usize) -> Option<f64> {
    r.level(level).get(dof).copied()
}

/// The observer cost relative to errorEKF (Figure 16): ours the mean of
/// the runs' cost ratios over the sensor sets.
fn cost_group(runs: &Runs, reference: &PaperReference, csv: &mut Table) -> TableGroup {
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
        csv.rows.push(vec![
            Cell::text("cost"),
            Cell::text(mechanism),
            Cell::text("mean of the four sets"),
            Cell::text("ratio to errorEKF: AerrorEKF, AerrorEKF_SH"),
            Cell::text(""),
            Cell::value(Some(ours[0])),
            Cell::value(Some(ours[1])),
            Cell::text(paper_text),
        ]);
        let mut cells = vec![Cell::head(mechanism)];
        cells.extend((0..2).map(|j| Cell::pair(Some(ours[j]), theirs[j])));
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
            format: NumberFormat::Fixed {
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
    let mut csv = Table::new(
        CSV_HEADER.iter().map(|s| s.to_string()).collect(),
        NumberFormat::Sig3,
    );
    let accuracy = PAPER_MECHANISMS
        .iter()
        .map(|m| accuracy::section(&runs, &reference, m, &mut csv))
        .collect();
    let mut groups = Vec::new();
    if let Some(study) = seeds {
        groups.extend(seeds::groups(study, &reference, &mut csv));
    }
    groups.extend(windows::groups(&runs, sweeps, &reference, &mut csv));
    groups.push(cost_group(&runs, &reference, &mut csv));
    PaperTables {
        accuracy,
        groups,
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
        assert_eq!(t.csv.rows.len(), 2);
        assert!(matches!(t.csv.rows[0][5], Cell::Value { value: Some(x), .. } if x.is_nan()));
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["csvHeader"], serde_json::json!(CSV_HEADER));
        assert_eq!(json["csv"][0][5], serde_json::Value::Null);
    }
}
