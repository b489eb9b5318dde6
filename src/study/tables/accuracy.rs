//! The accuracy of each mechanism over the sensor sets (the paper's
//! Figures 10 and 15): the charts' data, the claims and the CSV's RMSE rows.

use super::{at, AccuracySection, Category, LevelChart, Runs};
use crate::experiment::levels::Level;
use crate::experiment::run::MethodSummary;
use crate::model::sensors::SET_NAMES;
use crate::observers::{Method, PAPER_METHODS};
use crate::study::claims::{encoder_claim, majority_claim, median, median_claim, Claims};
use crate::study::level_column;
use crate::study::reference::PaperReference;
use crate::study::report::{Cell, Table};

/// The accuracy section of `mechanism` from the single-seed runs, and its
/// CSV rows.
pub(super) fn section(
    runs: &Runs,
    reference: &PaperReference,
    mechanism: &str,
    csv: &mut Table,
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
    let charts = Level::ALL
        .iter()
        .map(|&l| LevelChart {
            level: l.key().into(),
            label: l.label().into(),
            unit: l.unit().into(),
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
        for l in Level::ALL {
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
                let item = level_column(l.key(), dof, true, Some(l.unit()));
                let mut row = vec![
                    Cell::text("rmse"),
                    Cell::text(mechanism),
                    Cell::text(s),
                    Cell::text(item),
                ];
                row.extend(PAPER_METHODS.iter().map(|&m| Cell::value(v(get(m)))));
                row.push(Cell::text(""));
                csv.rows.push(row);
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
        claims.push(majority_claim(
            "AerrorEKF_SH beats AerrorEKF in most cases".into(),
            format!("{wins} of {cases} (sensor set × level × DOF)"),
            wins,
            cases,
        ));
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
