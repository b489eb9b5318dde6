//! The RMSE over seeds per mechanism (mean ± std), the claims checked on
//! the means for every shaping rule, and the CSV's rows of them.

use super::TableGroup;
use crate::experiment::levels::{Level, PerLevel};
use crate::observers::{Method, PAPER_METHODS};
use crate::study::claims::{encoder_claim, majority_claim, median, median_claim, Claims};
use crate::study::reference::PaperReference;
use crate::study::report::{th, Cell, NumberFormat, Table};
use crate::study::seeds::SeedsStudy;
use crate::study::{level_column, PAPER_MECHANISMS};

/// Per mechanism: the RMSE over seeds (mean ± std) and the claims checked
/// on the means for every rule.
pub(super) fn groups(
    study: &SeedsStudy,
    reference: &PaperReference,
    csv: &mut Table,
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
        let cols: Vec<(Level, usize)> = Level::ALL
            .iter()
            .flat_map(|&l| (0..dofs.len()).map(move |i| (l, i)))
            .collect();
        let mut header = vec![th("sensors"), th("method")];
        header.extend(cols.iter().map(|&(l, i)| {
            th(level_column(
                l.label(),
                &dofs[i],
                dofs.len() > 1,
                Some(l.unit()),
            ))
        }));
        let mut rows = Vec::new();
        for r in &mrows {
            let stat = |l: Level, i: usize| r.rmse.level(l).get(i);
            for &(l, i) in &cols {
                let rule = r
                    .shaping_rule
                    .map_or(String::new(), |x| format!(", {} rule", x.name()));
                let dof = dofs.get(i).map_or("", String::as_str);
                let mut row = vec![
                    Cell::text("seeds"),
                    Cell::text(mechanism),
                    Cell::text(&r.sensors),
                    Cell::text(format!(
                        "{} mean ± std over {n} seeds{rule}",
                        level_column(l.key(), dof, true, Some(l.unit()))
                    )),
                ];
                // In the method's column of the CSV.
                row.extend(PAPER_METHODS.iter().map(|&m| match stat(l, i) {
                    Some(s) if m == r.method => Cell::mean_std(Some(s.mean), Some(s.std)),
                    _ => Cell::text(""),
                }));
                row.push(Cell::text(""));
                csv.rows.push(row);
            }
            let mut cells = vec![Cell::text(&r.sensors), Cell::head(r.label())];
            cells.extend(cols.iter().map(|&(l, i)| {
                Cell::mean_std(stat(l, i).map(|s| s.mean), stat(l, i).map(|s| s.std))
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
                for l in Level::ALL {
                    for i in 0..dofs.len() {
                        if let Some(q) = a.and_then(|a| a.rmse.level(l).get(i)) {
                            cases += 1;
                            if q.mean < 1.0 {
                                wins += 1;
                            }
                        }
                        if let Some(q) = e.and_then(|e| e.rmse.level(l).get(i)) {
                            to_e.push(q.mean);
                        }
                    }
                }
            }
            let name = rule.name();
            if cases > 0 {
                claims.push(majority_claim(
                    format!("AerrorEKF_SH ({name}) beats AerrorEKF in most cases"),
                    format!("{wins} of {cases} with a mean per-seed RMSE ratio below 1"),
                    wins,
                    cases,
                ));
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
                format: NumberFormat::Sig3,
            }],
            claims: (!claims.is_empty()).then(|| Claims {
                caption: format!("The paper’s statements, checked on the means over {n} seeds"),
                claims,
            }),
        });
    }
    out
}
