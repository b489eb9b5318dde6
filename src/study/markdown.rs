//! The studies as Markdown (the CLI's output, the wasm API's `markdown`,
//! docs/RESULTS.md): every table is a [`Table`] of the one table model,
//! headed by a `###` line.

use crate::experiment::levels::{Level, PerLevel};
use crate::observers::Method;
use crate::study::paper::{PaperRow, PaperStudy};
use crate::study::reference::paper_reference;
use crate::study::report::{markdown_table, sig3, Cell, NumberFormat, Table};
use crate::study::seeds::{SeedsRow, SeedsStudy, SeedsSweep, SeedsSweepCell, Stat};
use crate::study::units::DofUnits;
use crate::study::window::{Sweep, SweepCell};
use crate::study::{level_column, mechanism_name, sensors_name};
use std::fmt::Write as _;

const FOUR_DECIMALS: NumberFormat = NumberFormat::Decimals { decimals: 4 };

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn yes_no(b: bool) -> Cell {
    Cell::text(if b { "yes" } else { "no" })
}

/// The mechanisms of `rows`, in the order they first appear.
fn mechanisms<'a>(rows: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for m in rows {
        if !out.contains(&m) {
            out.push(m);
        }
    }
    out
}

/// "sensors", "method", then one column per level and DOF (with the unit
/// when `units`).
fn level_header(dofs: &[String], units: bool) -> Vec<String> {
    let mut header = strings(&["sensors", "method"]);
    for l in Level::ALL {
        for d in dofs {
            header.push(level_column(
                l.key(),
                d,
                dofs.len() > 1,
                units.then(|| l.unit()),
            ));
        }
    }
    header
}

/// The comparison of Section 3.2 as Markdown: per mechanism, the RMSE
/// (per level and DOF), the innovation whiteness with the paper's lag-1
/// values alongside where it gives numbers, the encoder claim, and the
/// observer cost with the paper's ratios.
pub fn paper_markdown(study: &PaperStudy) -> String {
    let reference = paper_reference();
    let mut out = String::new();
    for mech in mechanisms(study.rows.iter().map(|r| r.mechanism.as_str())) {
        let rows: Vec<&PaperRow> = study.rows.iter().filter(|r| r.mechanism == mech).collect();
        let Some(first) = rows.first() else { continue };
        let sc_note = match first.summary.innovation.samples {
            0 => String::new(),
            n => format!(" ({n} innovation samples per sensor)"),
        };
        let _ = writeln!(out, "### {mech}: RMSE after the warm-up{sc_note}\n");
        let mut t = Table::new(level_header(&first.dofs, true), NumberFormat::Sig3);
        for r in &rows {
            let mut cells = vec![Cell::text(&r.sensors), Cell::text(r.method.name())];
            for l in Level::ALL {
                cells.extend(
                    r.summary
                        .rmse
                        .level(l)
                        .iter()
                        .map(|&x| Cell::value(Some(x))),
                );
            }
            t.rows.push(cells);
        }
        out.push_str(&t.to_markdown());
        let _ = writeln!(
            out,
            "\nThe paper gives these RMSE as bar charts only (Figures 10 and 15), no numbers.\n"
        );

        let _ = writeln!(out, "### {mech}: innovation whiteness\n");
        let mut t = Table::new(
            strings(&[
                "sensors",
                "method",
                "sensor",
                "lag-1 (ours)",
                "lag-1 (paper)",
                "KS distance",
                "95% band",
                "white?",
            ]),
            NumberFormat::Sig3,
        );
        for r in &rows {
            let paper = reference.lag1(&r.mechanism, &r.sensors, r.method);
            let table = reference.sweep(&r.mechanism, &r.sensors);
            let w = &r.summary.innovation;
            for (j, label) in r.sensor_labels.iter().enumerate() {
                let ks = w.ks_distance.get(j).copied().unwrap_or(f64::NAN);
                let band = w.band.get(j).copied().unwrap_or(f64::NAN);
                let lag1 = w.lag1_autocorrelation.get(j).copied().unwrap_or(f64::NAN);
                let theirs = match (paper.as_ref().and_then(|p| p.get(j)), table) {
                    (Some(&x), Some(sw)) => Cell::number(Some(x), sw.number_format()),
                    _ => Cell::value(None),
                };
                t.rows.push(vec![
                    Cell::text(&r.sensors),
                    Cell::text(r.method.name()),
                    Cell::text(label),
                    Cell::number(Some(lag1), FOUR_DECIMALS),
                    theirs,
                    Cell::value(Some(ks)),
                    Cell::value(Some(band)),
                    yes_no(ks <= band),
                ]);
            }
        }
        out.push_str(&t.to_markdown());
        let _ = writeln!(
            out,
            "\nPaper values: Tables 4 and 5 (AerrorEKF_SH at SH = ML = 500, the windows of Section 3.2); the paper gives no lag-1 numbers for the other configurations.\n"
        );

        let enc: Vec<&&PaperRow> = rows.iter().filter(|r| r.sensors == "encoder").collect();
        if !enc.is_empty() {
            let _ = writeln!(
                out,
                "### {mech}: position with the encoder against the encoder's noise ({} rad)\n",
                sig3(reference.encoder_std)
            );
            let mut t = Table::new(
                strings(&["method", "position RMSE (rad)", "below the encoder noise?"]),
                NumberFormat::Sig3,
            );
            for r in &enc {
                let p = &r.summary.rmse.position;
                let list: Vec<String> = p.iter().map(|&x| sig3(x)).collect();
                t.rows.push(vec![
                    Cell::text(r.method.name()),
                    Cell::text(list.join(", ")),
                    yes_no(p.iter().all(|&x| x < reference.encoder_std)),
                ]);
            }
            out.push_str(&t.to_markdown());
            out.push('\n');
        }

        let _ = writeln!(
            out,
            "### {mech}: observer cost (sum over the sensor sets)\n"
        );
        let mut t = Table::new(
            strings(&[
                "method",
                "observer time (s)",
                "ratio to errorEKF (ours)",
                "ratio (paper, MATLAB)",
            ]),
            NumberFormat::Decimals { decimals: 2 },
        );
        let total = |m: Method| {
            rows.iter()
                .filter(|r| r.method == m)
                .map(|r| r.summary.observer_seconds)
                .sum::<f64>()
        };
        let base = total(Method::ERROR_EKF);
        for m in Method::all() {
            if !rows.iter().any(|r| r.method == m) {
                continue;
            }
            let seconds = total(m);
            t.rows.push(vec![
                Cell::text(m.name()),
                Cell::number(Some(seconds), NumberFormat::Decimals { decimals: 3 }),
                Cell::value((base > 0.0).then_some(seconds / base)),
                Cell::value(reference.cost_ratio(mech, m)),
            ]);
        }
        out.push_str(&t.to_markdown());
        out.push('\n');
    }
    out
}

/// A table of the window grid: rows SH windows, columns ML windows, then
/// the errorEKF column (`last`).
fn grid_table(
    sh_windows: &[usize],
    ml_windows: &[usize],
    format: NumberFormat,
    cell: impl Fn(usize, usize) -> Cell,
    last: Cell,
) -> Table {
    let mut header = vec!["SH \\ ML".to_string()];
    header.extend(ml_windows.iter().map(|w| w.to_string()));
    header.push("errorEKF".into());
    let mut t = Table::new(header, format);
    for &sh in sh_windows {
        let mut r = vec![Cell::text(sh.to_string())];
        r.extend(ml_windows.iter().map(|&ml| cell(sh, ml)));
        r.push(last.clone());
        t.rows.push(r);
    }
    t
}

/// The window study as Markdown, in the layout of Tables 4-5 (rows: SH
/// window, columns: ML window, then errorEKF): the lag-1 autocorrelation of
/// each innovation component (with the paper's value in parentheses where
/// the paper has the table), then the RMSE of each level and DOF.
pub fn sweep_markdown(sweep: &Sweep) -> String {
    let reference = paper_reference();
    let mech = mechanism_name(&sweep.scenario);
    let sensors = sensors_name(&sweep.scenario);
    let paper = reference.sweep(&mech, &sensors);
    let paper_format = paper.map(|p| p.number_format());
    let mut out = String::new();
    let grid = |format: NumberFormat, cell: &dyn Fn(&SweepCell) -> Cell, last: Cell| {
        grid_table(
            &sweep.sh_windows,
            &sweep.ml_windows,
            format,
            |sh, ml| sweep.cell(sh, ml).map_or(Cell::value(None), cell),
            last,
        )
        .to_markdown()
    };
    for (j, label) in sweep.sensor_labels.iter().enumerate() {
        let _ = writeln!(
            out,
            "### {mech}, {sensors}: lag-1 autocorrelation of the innovation of {label}\n"
        );
        let pair = |ours: f64, theirs: Option<f64>| Cell::Pair {
            value: Some(ours),
            paper: theirs,
            rowspan: 1,
            paper_format: paper_format.clone(),
        };
        let cell = |c: &SweepCell| {
            let theirs = paper
                .and_then(|p| p.lag1_at(c.sh_window, c.ml_window))
                .and_then(|v| v.get(j).copied());
            pair(c.innovation.lag1_autocorrelation[j], theirs)
        };
        let ekf = pair(
            sweep.error_ekf.innovation.lag1_autocorrelation[j],
            paper.and_then(|p| p.error_ekf_lag1.get(j).copied()),
        );
        out.push_str(&grid(FOUR_DECIMALS, &cell, ekf));
        match paper {
            Some(p) => {
                let _ = writeln!(out, "\nOurs (paper, {}).\n", p.table);
            }
            None => out.push('\n'),
        }
    }
    let units = DofUnits::of_scenario(&sweep.scenario);
    for l in Level::ALL {
        for (d, dof) in sweep.dofs.iter().enumerate() {
            let _ = writeln!(
                out,
                "### {mech}, {sensors}: RMSE of {} of {dof} ({})\n",
                l.key(),
                units.unit(d, l)
            );
            let cell = |c: &SweepCell| Cell::value(Some(c.rmse.level(l)[d]));
            let ekf = Cell::value(Some(sweep.error_ekf.rmse.level(l)[d]));
            out.push_str(&grid(NumberFormat::Sig3, &cell, ekf));
            out.push('\n');
        }
    }
    if paper.is_none() {
        let _ = writeln!(
            out,
            "The paper reports no numbers for this configuration (its Figures 3-5 plot the window study's RMSE of the four-bar with the encoder and of the five-bar with gyroscopes or accelerometers on the cranks).\n"
        );
    } else {
        let _ = writeln!(out, "The paper gives the RMSE of the window study as figures only (Figures 3-5), no numbers.\n");
    }
    out
}

/// "seeds 1-5" for a run of three or more, else the list.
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

/// A statistic as `mean ± std` in the table's format.
fn mean_std(s: &Stat) -> Cell {
    Cell::mean_std(Some(s.mean), Some(s.std))
}

/// The study as Markdown: per mechanism the RMSE (mean ± std), the ratios
/// to AerrorEKF (mean ± std over the per-seed ratios, with min and max) and
/// the lag-1 autocorrelations.
pub fn seeds_markdown(study: &SeedsStudy) -> String {
    let mut out = String::new();
    let what = seeds_text(&study.seeds);
    for mech in mechanisms(study.rows.iter().map(|r| r.mechanism.as_str())) {
        let rows: Vec<&SeedsRow> = study.rows.iter().filter(|r| r.mechanism == mech).collect();
        let Some(first) = rows.first() else { continue };
        let _ = writeln!(
            out,
            "### {mech}: RMSE after the warm-up, mean ± std over {what}\n"
        );
        let mut t = Table::new(level_header(&first.dofs, true), NumberFormat::Sig3);
        for r in &rows {
            let mut c = vec![Cell::text(&r.sensors), Cell::text(r.label())];
            for l in Level::ALL {
                c.extend(r.rmse.level(l).iter().map(mean_std));
            }
            t.rows.push(c);
        }
        out.push_str(&t.to_markdown());
        let _ = writeln!(
            out,
            "\n### {mech}: RMSE over AerrorEKF's, per seed (mean ± std [min, max]) over {what}\n"
        );
        let mut t = Table::new(
            level_header(&first.dofs, false),
            NumberFormat::Decimals { decimals: 3 },
        );
        let ratio_cell = |s: &Stat| {
            let lo = s.seeds.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = s.seeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            Cell::Value {
                value: Some(s.mean),
                std: Some(s.std),
                range: Some([lo, hi]),
                format: None,
            }
        };
        for r in &rows {
            let Some(q) = r.ratio_to(Method::AERROR_EKF, None) else {
                continue;
            };
            let mut c = vec![Cell::text(&r.sensors), Cell::text(r.label())];
            for l in Level::ALL {
                c.extend(q.rmse.level(l).iter().map(ratio_cell));
            }
            t.rows.push(c);
        }
        if t.rows.is_empty() {
            out.push_str("(AerrorEKF did not run: no ratios.)\n");
        } else {
            out.push_str(&t.to_markdown());
        }
        let _ = writeln!(
            out,
            "\n### {mech}: innovation lag-1 autocorrelation, mean ± std over {what}\n"
        );
        let mut t = Table::new(
            strings(&["sensors", "method", "sensor", "lag-1", "95% band"]),
            FOUR_DECIMALS,
        );
        for r in &rows {
            for (c, name) in r.sensor_labels.iter().enumerate() {
                t.rows.push(vec![
                    Cell::text(&r.sensors),
                    Cell::text(r.label()),
                    Cell::text(name),
                    mean_std(&r.lag1_autocorrelation[c]),
                    Cell::value(Some(1.96 / (r.samples.max(1) as f64).sqrt())),
                ]);
            }
        }
        out.push_str(&t.to_markdown());
        out.push('\n');
    }
    out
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
    let grid = |format: NumberFormat, f: &dyn Fn(&SeedsSweepCell) -> Cell| {
        grid_table(
            &sw.sh_windows,
            &sw.ml_windows,
            format,
            |sh, ml| sw.cell(sh, ml).map_or_else(|| Cell::text(""), f),
            f(&sw.error_ekf),
        )
        .to_markdown()
    };
    for (c, name) in sw.sensor_labels.iter().enumerate() {
        let _ = writeln!(
            out,
            "### {mech}, {sens} ({rule} rule): lag-1 autocorrelation of {name}, mean ± std over {what}\n"
        );
        out.push_str(&grid(FOUR_DECIMALS, &|cell| {
            mean_std(&cell.lag1_autocorrelation[c])
        }));
        out.push('\n');
    }
    let units = DofUnits::of_scenario(&sw.scenario);
    for l in Level::ALL {
        for (d, dof) in sw.dofs.iter().enumerate() {
            let _ = writeln!(
                out,
                "### {mech}, {sens} ({rule} rule): RMSE of {} of {dof} ({}), mean ± std over {what}\n",
                l.key(),
                units.unit(d, l)
            );
            out.push_str(&grid(NumberFormat::Sig3, &|cell| {
                mean_std(&cell.rmse.level(l)[d])
            }));
            out.push('\n');
        }
    }
    out
}

/// The observers' comparison (`mbkf compare`): one table per mechanism and
/// sensor set, a row per method and DOF, then the failures.
pub fn compare_markdown(c: &crate::study::compare::ObserverComparison) -> String {
    use crate::experiment::levels::Level;
    let cell = |s: &Stat, seeds: usize| {
        if seeds > 1 {
            format!("{} ± {}", sig3(s.mean), sig3(s.std))
        } else {
            sig3(s.mean)
        }
    };
    let mut out = String::from("# Which observer\n");
    let mut groups: Vec<(&str, &str)> = Vec::new();
    for r in &c.rows {
        if !groups.contains(&(r.mechanism.as_str(), r.sensors.as_str())) {
            groups.push((&r.mechanism, &r.sensors));
        }
    }
    for (mechanism, sensors) in groups {
        out.push_str(&format!("\n## {mechanism}, {sensors}\n\n"));
        let units = c
            .rows
            .iter()
            .find(|r| r.mechanism == mechanism)
            .map_or(DofUnits::new(Vec::new()), |r| {
                DofUnits::of_names(&r.dof_kinds, r.dofs.len())
            });
        let mut header: Vec<String> = vec!["method".into(), "DOF".into()];
        header.extend(Level::ALL.iter().map(|&l| units.heading(l)));
        header.extend(
            ["lag-1", "KS", "µs/step", "× errorEKF", "seeds"]
                .iter()
                .map(|h| h.to_string()),
        );
        let mut body = Vec::new();
        for r in c
            .rows
            .iter()
            .filter(|r| r.mechanism == mechanism && r.sensors == sensors)
        {
            let n = r.seeds.len();
            for (d, dof) in r.dofs.iter().enumerate() {
                let mut row = vec![r.marked_method(), units.dof_cell(d, dof)];
                for &l in &Level::ALL {
                    row.push(match r.rmse.level(l) {
                        _ if n == 0 && !r.lost_track.is_empty() => "lost track".into(),
                        _ if n == 0 => "failed".into(),
                        Some(v) => cell(&v[d], n),
                        None => "—".into(),
                    });
                }
                let first = |v: &[Stat]| match v.first() {
                    Some(s) if d == 0 && n > 0 => cell(s, n),
                    _ => String::new(),
                };
                row.push(first(&r.lag1_autocorrelation));
                row.push(first(&r.ks_distance));
                row.push(if d == 0 && n > 0 {
                    cell(&r.microseconds_per_step, n)
                } else {
                    String::new()
                });
                row.push(match (&r.cost_ratio, d) {
                    (Some(s), 0) => cell(s, n),
                    _ => String::new(),
                });
                row.push(if d == 0 { n.to_string() } else { String::new() });
                body.push(row);
            }
        }
        out.push_str(&markdown_table(&header, &body));
    }
    out.push_str(
        "\n—: not estimated by the method (no force states). lag-1 and KS: the first sensor's innovations. µs/step: the observer's time per step; × errorEKF: relative to errorEKF's on the same seed.\n",
    );
    out.push_str(&c.lost_track_markdown());
    if !c.failures.is_empty() {
        out.push_str("\n## Failures\n\n");
        let header: Vec<String> = crate::study::compare::RUN_EVENT_COLUMNS
            .iter()
            .map(|h| h.to_string())
            .collect();
        let body: Vec<Vec<String>> = c
            .failures
            .iter()
            .map(|f| {
                vec![
                    f.mechanism.clone(),
                    f.sensors.clone(),
                    f.method.name().to_string(),
                    f.seed.to_string(),
                    format!("{:.3}", f.time),
                    f.reason.clone(),
                ]
            })
            .collect();
        out.push_str(&markdown_table(&header, &body));
    }
    out
}
