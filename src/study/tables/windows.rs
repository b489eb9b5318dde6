//! The window tables (the paper's Tables 4-5), ours over the paper's, and
//! the CSV's rows of them.

use super::{Runs, TableGroup};
use crate::observers::Method;
use crate::study::reference::PaperReference;
use crate::study::report::{th, Cell, HeaderCell, Table};
use crate::study::window::{Sweep, SweepCell};
use crate::study::{mechanism_name, sensors_name};

/// The window tables (Tables 4-5) from the sweep parts, ours over the
/// paper's; the errorEKF column from the sweep, else from the comparison.
pub(super) fn groups(
    runs: &Runs,
    sweeps: &[Sweep],
    reference: &PaperReference,
    csv: &mut Table,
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
                        let mut cells = vec![Cell::head(sh.to_string())];
                        for (b, &ml) in sw.ml_windows.iter().enumerate() {
                            let c = cell(sh, ml);
                            let ours = lag1(c);
                            let theirs = sw.lag1.get(j).and_then(|t| t.get(a)?.get(b).copied());
                            if c.is_some() {
                                csv.rows.push(vec![
                                    Cell::text(&sw.table),
                                    Cell::text(mech),
                                    Cell::text(sens),
                                    Cell::text(format!("sensor {} SH {sh} ML {ml}", j + 1)),
                                    Cell::text(""),
                                    Cell::text(""),
                                    Cell::value(ours),
                                    Cell::value(theirs),
                                ]);
                            }
                            cells.push(Cell::pair(ours, theirs));
                        }
                        if a == 0 {
                            cells.push(Cell::Pair {
                                value: e.and_then(|e| {
                                    e.innovation.lag1_autocorrelation.get(j).copied()
                                }),
                                paper: Some(paper_e),
                                rowspan: sw.sh_windows.len(),
                                paper_format: None,
                            });
                        }
                        cells
                    })
                    .collect();
                if let Some(e) = e {
                    csv.rows.push(vec![
                        Cell::text(&sw.table),
                        Cell::text(mech),
                        Cell::text(sens),
                        Cell::text(format!("sensor {} errorEKF", j + 1)),
                        Cell::value(e.innovation.lag1_autocorrelation.get(j).copied()),
                        Cell::text(""),
                        Cell::text(""),
                        Cell::value(Some(paper_e)),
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
                    format: sw.number_format(),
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
