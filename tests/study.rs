//! The paper's studies: scenarios, the window sweep on shared simulations,
//! the reference values against the rendered tables, and the Markdown
//! tables. (How numbers are written: `src/study/report.rs`'s tests.)

use mbkf::experiment::run::{run, run_method, Monitor, NativeClock, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::Setup;
use mbkf::observers::Method;
use mbkf::study::{self, PaperStudy, SWEEP_ML, SWEEP_SH};
use mbkf::Error;

#[path = "common/recompute.rs"]
mod recompute;
use recompute::{check_statistics, Truth};

fn short(mut sc: Scenario, duration: f64, warmup: f64) -> Scenario {
    sc.duration = duration;
    sc.warmup = warmup;
    sc
}

#[test]
fn paper_scenarios_are_the_eight_of_section_3_2() {
    let all = study::paper_scenarios();
    assert_eq!(all.len(), 8);
    for (i, a) in all.iter().enumerate() {
        for b in &all[..i] {
            assert_ne!(a, b, "scenarios must be distinct");
        }
        assert_eq!(a.methods, mbkf::observers::PAPER_METHODS.to_vec());
        assert_eq!((a.duration, a.warmup, a.dt), (180.0, 20.0, 0.005));
        assert_eq!((a.filter.ml_window, a.filter.sh_window), (500, 500));
        assert_eq!(a.model_errors, Scenario::default().model_errors);
        Setup::new(a).expect("every paper scenario is valid");
    }
    for mech in ["four-bar", "five-bar"] {
        for sensors in mbkf::model::sensors::SET_NAMES {
            let n = all
                .iter()
                .filter(|s| {
                    s.mechanism == Mechanism::Preset(mech.into())
                        && s.sensors == Sensors::Named(sensors.into())
                })
                .count();
            assert_eq!(n, 1, "{mech} with {sensors}");
        }
    }
}

#[test]
fn a_short_sweep_shares_one_set_of_simulations() {
    let sc = short(study::sweep_scenario("five-bar", "gyro-crank"), 10.0, 2.0);
    let sweep = study::run_sweep(&sc, &SWEEP_SH, &SWEEP_ML, &mut NativeClock::default()).unwrap();
    assert_eq!(sweep.cells.len(), 12);
    assert_eq!(sweep.sh_windows, SWEEP_SH.to_vec());
    assert_eq!(sweep.ml_windows, SWEEP_ML.to_vec());
    assert_eq!(sweep.dofs, vec!["left-crank", "right-crank"]);
    assert_eq!(sweep.sensor_labels.len(), 2);
    // Row-major order, every cell once.
    for (i, c) in sweep.cells.iter().enumerate() {
        assert_eq!(
            (c.sh_window, c.ml_window),
            (SWEEP_SH[i / 3], SWEEP_ML[i % 3])
        );
        assert!(c
            .rmse
            .position
            .iter()
            .chain(&c.rmse.force)
            .all(|x| x.is_finite()));
        assert_eq!(c.innovation.samples, 1601);
    }
    // The same readings as a plain run of the scenario: its errorEKF and
    // its AerrorEKF_SH (windows 500/500) give the sweep's statistics,
    // recomputed here from the run's stride-1 histories.
    let plain = run(&sc, MAX_HISTORY_POINTS, &mut NativeClock::default()).unwrap();
    let h = &plain.history;
    assert_eq!(h.stride, 1);
    let truth = Truth {
        levels: [
            &h.truth.position,
            &h.truth.velocity,
            &h.truth.acceleration,
            &h.truth.force,
        ],
    };
    let w = recompute::warmup_step(sc.warmup, sc.dt);
    let history = |m: Method| h.methods.iter().find(|x| x.method == m).unwrap();
    check_statistics(
        "errorEKF",
        &sweep.error_ekf.rmse,
        &sweep.error_ekf.innovation,
        history(Method::ERROR_EKF),
        &truth,
        w,
    );
    let cell = sweep.cell(500, 500).unwrap();
    check_statistics(
        "cell (500, 500)",
        &cell.rmse,
        &cell.innovation,
        history(Method::AERROR_EKF_SH),
        &truth,
        w,
    );
    // The windows matter.
    assert_ne!(sweep.cell(50, 50).unwrap().rmse, cell.rmse);
    assert_ne!(
        sweep
            .cell(750, 500)
            .unwrap()
            .innovation
            .lag1_autocorrelation,
        cell.innovation.lag1_autocorrelation
    );
}

#[test]
fn cells_run_in_any_order_give_the_same_sweep() {
    let sc = short(study::sweep_scenario("four-bar", "encoder"), 5.0, 1.0);
    let mut clock = NativeClock::default();
    let sims = study::sweep_simulations(&sc, &mut clock).unwrap();
    let (sh, ml) = ([50, 250], [50, 100]);
    let mut cells = Vec::new();
    for &s in sh.iter().rev() {
        for &m in ml.iter().rev() {
            cells.push(study::sweep_cell(&sims, s, m, &mut clock).unwrap());
        }
    }
    let reference = study::sweep_reference(&sims, &mut clock).unwrap();
    let sweep = study::assemble_sweep(&sims, &sh, &ml, cells, reference);
    let order: Vec<(usize, usize)> = sweep
        .cells
        .iter()
        .map(|c| (c.sh_window, c.ml_window))
        .collect();
    assert_eq!(order, vec![(50, 50), (50, 100), (250, 50), (250, 100)]);
    let again = study::sweep_cell(&sims, 250, 100, &mut clock).unwrap();
    assert_eq!(
        sweep.cell(250, 100).unwrap().rmse,
        again.rmse,
        "a cell is deterministic"
    );
}

#[test]
fn summarize_gives_the_statistics_of_the_histories() {
    let sc = short(
        Scenario {
            sensors: Sensors::Named("accelerometers".into()),
            ..Scenario::default()
        },
        5.0,
        1.0,
    );
    let mut clock = NativeClock::default();
    let sims = study::sweep_simulations(&sc, &mut clock).unwrap();
    let g = sims.setup.model.g();
    let levels = [
        recompute::columns(&sims.truth.z, g),
        recompute::columns(&sims.truth.zd, g),
        recompute::columns(&sims.truth.zdd, g),
        recompute::columns(&sims.reference_force, g),
    ];
    let truth = Truth {
        levels: [&levels[0], &levels[1], &levels[2], &levels[3]],
    };
    let w = recompute::warmup_step(sc.warmup, sc.dt);
    for m in mbkf::observers::PAPER_METHODS {
        // Stride 1: the whole history, from which the test recomputes.
        let (_, history) = run_method(&sims, m, 1, &mut clock, (0.0, 1.0)).unwrap();
        let ours =
            study::summarize(&sims, m, study::default_options(&sims, m), &mut clock).unwrap();
        check_statistics(m.name(), &ours.rmse, &ours.innovation, &history, &truth, w);
    }
}

#[test]
fn bad_windows_name_their_field() {
    let sc = short(study::sweep_scenario("four-bar", "encoder"), 5.0, 1.0);
    let mut clock = NativeClock::default();
    let sims = study::sweep_simulations(&sc, &mut clock).unwrap();
    let e = study::sweep_cell(&sims, 1, 50, &mut clock).unwrap_err();
    assert_eq!(e.field_errors().len(), 1, "{e}");
    assert_eq!(e.field_errors()[0].path, "filter.shWindow");
    let e = study::sweep_cell(&sims, 50, 5000, &mut clock).unwrap_err();
    assert_eq!(e.field_errors()[0].path, "filter.mlWindow", "{e}");
    let e = study::run_sweep(&sc, &[], &[50], &mut clock).unwrap_err();
    assert_eq!(e.field_errors()[0].path, "shWindows");
    // A bad base scenario is reported before anything runs.
    let e = study::sweep_simulations(&study::sweep_scenario("four-bar", "sonar"), &mut clock)
        .unwrap_err();
    assert!(
        e.to_string().contains("sensors") && e.to_string().contains("sonar"),
        "{e}"
    );
}

struct CancelAfter(usize);

impl Monitor for CancelAfter {
    fn progress(&mut self, _: f64, _: &str) -> bool {
        self.0 = self.0.saturating_sub(1);
        self.0 > 0
    }
    fn now(&self) -> f64 {
        0.0
    }
}

#[test]
fn a_cell_can_be_cancelled() {
    let sc = short(study::sweep_scenario("four-bar", "encoder"), 10.0, 1.0);
    let sims = study::sweep_simulations(&sc, &mut NativeClock::default()).unwrap();
    let e = study::sweep_cell(&sims, 50, 50, &mut CancelAfter(2)).unwrap_err();
    assert_eq!(e, Error::Cancelled);
}

/// A handful of the reference table's values, read off the paper's text
/// by a reader (Table 3: the encoder's noise; Tables 4 and 5; the cost
/// ratios of the discussion of Figure 16). The rest of the table is held
/// to what the rendered tables print, below.
#[test]
fn the_paper_reference_spot_checked_against_the_papers_text() {
    let r = study::paper_reference();
    let t4 = r.sweep("four-bar", "encoder").unwrap();
    assert_eq!(t4.table, "Table 4");
    assert_eq!(t4.lag1_at(50, 50), Some(vec![0.0566]));
    assert_eq!(t4.error_ekf_lag1, vec![0.0034]);
    let t5 = r.sweep("five-bar", "gyro-crank").unwrap();
    assert_eq!(t5.table, "Table 5");
    assert_eq!(t5.lag1_at(50, 50), Some(vec![0.628, 0.187]));
    assert_eq!(t5.error_ekf_lag1, vec![0.824, 0.443]);
    assert_eq!(r.cost_ratio("five-bar", Method::AERROR_EKF_SH), Some(2.62));
    assert_eq!(r.encoder_std, 1.745e-2);
    // Section 3.2 runs at the (500, 500) cell; errorEKF is the cost's unit.
    assert_eq!(
        r.lag1("five-bar", "gyro-crank", Method::AERROR_EKF_SH),
        t5.lag1_at(500, 500)
    );
    assert_eq!(r.lag1("four-bar", "encoder", Method::AERROR_EKF), None);
    assert_eq!(r.cost_ratio("five-bar", Method::ERROR_EKF), Some(1.0));
    assert!(r.sweep("five-bar", "encoder").is_none());
}

/// Every value of the reference table is the one the page's tables show
/// (before any run: the paper's side only) and the comparison CSV holds.
#[test]
fn the_page_tables_show_every_value_of_the_reference_table() {
    use mbkf::study::tables::{paper_tables, Cell};
    let r = study::paper_reference();
    let t = paper_tables(&[], &[], None);
    let paper_of = |c: &Cell| match c {
        Cell::Pair { paper, .. } => *paper,
        c => panic!("not ours over the paper's: {c:?}"),
    };
    // The window groups follow the reference's tables, one table per sensor.
    for (sw, group) in r.sweeps.iter().zip(&t.groups) {
        assert!(group.title.contains(&sw.table), "{}", group.title);
        assert_eq!(group.tables.len(), sw.error_ekf_lag1.len());
        for (j, table) in group.tables.iter().enumerate() {
            assert_eq!(table.rows.len(), sw.sh_windows.len());
            for (a, row) in table.rows.iter().enumerate() {
                for (b, cell) in row[1..=sw.ml_windows.len()].iter().enumerate() {
                    assert_eq!(
                        paper_of(cell),
                        Some(sw.lag1[j][a][b]),
                        "{} ({a}, {b})",
                        sw.table
                    );
                }
            }
            assert_eq!(
                paper_of(&table.rows[0][sw.ml_windows.len() + 1]),
                Some(sw.error_ekf_lag1[j])
            );
        }
    }
    let cost = &t.groups[r.sweeps.len()].tables[0];
    for row in &cost.rows {
        let Cell::Head { text: mechanism } = &row[0] else {
            panic!("{row:?}")
        };
        for (cell, m) in row[1..]
            .iter()
            .zip([Method::AERROR_EKF, Method::AERROR_EKF_SH])
        {
            assert_eq!(paper_of(cell), r.cost_ratio(mechanism, m), "{mechanism}");
        }
    }
    // The comparison CSV's cost rows name the same ratios.
    let json = serde_json::to_value(&t).unwrap();
    for (row, mechanism) in json["csv"]
        .as_array()
        .unwrap()
        .iter()
        .zip(["four-bar", "five-bar"])
    {
        let paper = [Method::AERROR_EKF, Method::AERROR_EKF_SH]
            .map(|m| r.cost_ratio(mechanism, m).unwrap().to_string())
            .join(" / ");
        assert_eq!(row[7], serde_json::json!(paper));
    }
}

fn two_short_runs() -> PaperStudy {
    let scenarios: Vec<Scenario> = study::paper_scenarios()
        .into_iter()
        .filter(|s| {
            matches!((&s.mechanism, &s.sensors), (Mechanism::Preset(m), Sensors::Named(n))
                if (m == "four-bar" && n == "encoder") || (m == "five-bar" && n == "gyro-crank"))
        })
        .map(|s| short(s, 5.0, 1.0))
        .collect();
    assert_eq!(scenarios.len(), 2);
    let runs: Vec<_> = scenarios
        .iter()
        .map(|s| study::run_paper_scenario(s, &mut NativeClock::default()).unwrap())
        .collect();
    PaperStudy::from_runs(&runs)
}

#[test]
fn the_paper_tables_show_our_values_next_to_the_papers() {
    let st = two_short_runs();
    assert_eq!(st.rows.len(), 6);
    let row = st.row("five-bar", "gyro-crank", Method::ERROR_EKF).unwrap();
    assert_eq!(row.dofs, vec!["left-crank", "right-crank"]);
    assert_eq!(row.summary.rmse.position.len(), 2);
    assert_eq!(row.sensor_labels.len(), 2);
    let md = study::paper_markdown(&st);
    for needle in ["### four-bar: RMSE", "### five-bar: innovation whiteness"] {
        assert!(md.contains(needle), "missing {needle:?} in\n{md}");
    }
    // The reference's lag-1 values of the runs' configurations and its
    // cost ratios, as the tables print them.
    let r = study::paper_reference();
    let mut needles = Vec::new();
    for sw in &r.sweeps {
        for m in [Method::ERROR_EKF, Method::AERROR_EKF_SH] {
            for x in r.lag1(&sw.mechanism, &sw.sensors, m).unwrap() {
                needles.push(format!("| {} ", sw.format(x)));
            }
        }
    }
    for c in &r.cost_ratios {
        needles.push(format!("| {:.2} ", c.ratio));
    }
    assert_eq!(needles.len(), 2 * (1 + 2) + 4);
    for needle in needles {
        assert!(md.contains(&needle), "missing {needle:?} in\n{md}");
    }
    // Our lag-1 of the five-bar errorEKF, first gyro, in the table.
    let ours = study::corr4(row.summary.innovation.lag1_autocorrelation[0]);
    assert!(
        md.contains(&format!("| {ours} ")),
        "missing our value {ours}"
    );
    // Every Markdown table row has the same number of cells as its header.
    for block in md.split("\n\n").filter(|b| b.starts_with('|')) {
        let cells: Vec<usize> = block.lines().map(|l| l.matches('|').count()).collect();
        assert!(
            cells.iter().all(|&c| c == cells[0]),
            "ragged table:\n{block}"
        );
    }
    let json = serde_json::to_value(&st).unwrap();
    let first = &json["rows"][0];
    for key in [
        "mechanism",
        "sensors",
        "method",
        "dofs",
        "sensorLabels",
        "summary",
    ] {
        assert!(first.get(key).is_some(), "row key {key}");
    }
    assert!(first["summary"]["innovation"]["lag1Autocorrelation"].is_array());
}

#[test]
fn the_sweep_tables_have_the_layout_of_tables_4_and_5() {
    let sc = short(study::sweep_scenario("five-bar", "gyro-crank"), 5.0, 1.0);
    let sweep = study::run_sweep(&sc, &SWEEP_SH, &SWEEP_ML, &mut NativeClock::default()).unwrap();
    let md = study::sweep_markdown(&sweep);
    assert!(md.contains("| SH \\ ML | 50 "), "{md}");
    // Every value of Table 5, in parentheses after ours.
    let t5 = study::paper_reference();
    let t5 = t5.sweep("five-bar", "gyro-crank").unwrap();
    for x in t5.lag1.iter().flatten().flatten().chain(&t5.error_ekf_lag1) {
        assert!(md.contains(&format!(" ({})", t5.format(*x))), "{x} in {md}");
    }
    // 2 lag-1 tables + 4 levels x 2 DOFs of RMSE.
    assert_eq!(md.matches("### ").count(), 2 + 8);
    let first_table = md.split("\n\n").find(|b| b.starts_with('|')).unwrap();
    assert_eq!(first_table.lines().count(), 2 + SWEEP_SH.len());
    let value = serde_json::to_value(&sweep).unwrap();
    assert_eq!(value["cells"].as_array().unwrap().len(), 12);
    for key in ["scenario", "shWindows", "mlWindows", "cells", "errorEkf"] {
        assert!(value.get(key).is_some(), "sweep key {key}");
    }
    assert!(
        value["cells"][0].get("shWindow").is_some() && value["cells"][0].get("mlWindow").is_some()
    );
}
