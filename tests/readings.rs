//! Recorded readings (src/experiment/readings/): the readings of a
//! three-simulation run written with `--readings-out` and observed again
//! reproduce the run bit for bit; a dropped reading is a step without
//! that sensor; times off the grid go to their nearest step, the latest
//! reading of a sensor in a step kept; every bad file is an error naming
//! its row and column.
#![cfg(not(target_arch = "wasm32"))]

use mbkf::experiment::readings::{self, max_steps, ObservedRun};
use mbkf::experiment::run::{run, NativeClock, RunResult, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::{Scenario, MAX_STEPS};
use mbkf::experiment::simulation::Setup;
use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn scenario(json: &str) -> Scenario {
    Scenario::from_json(json).expect("a valid scenario")
}

/// Two accelerometers, a reading every other step, every method.
const TWO_SENSORS: &str = r#"{"sensors": "accelerometers", "duration": 6, "warmup": 1, "sampleEvery": 2,
    "methods": ["errorEKF", "AerrorEKF", "AerrorEKF_SH", "errorEKF_SHaug"],
    "filter": {"mlWindow": 100, "shWindow": 100}}"#;

fn observe_text(sc: &Scenario, text: &str) -> mbkf::Result<ObservedRun> {
    readings::observe_readings(
        sc,
        text.as_bytes(),
        None,
        usize::MAX,
        &mut NativeClock::default(),
    )
}

/// The readings CSV of a run, as `run --readings-out` writes it.
fn readings_of(sc: &Scenario) -> String {
    let setup = Setup::new(sc).unwrap();
    let steps = setup.steps;
    let sims = mbkf::experiment::run::ThreeSimulations::new(
        setup,
        steps,
        mbkf::experiment::run::OpenLoop::Simulate,
        &mut NativeClock::default(),
    )
    .unwrap();
    let mut out = Vec::new();
    readings::write_readings(&mut out, &sims, true).unwrap();
    String::from_utf8(out).unwrap()
}

/// `text` without the columns whose names start with `prefix`.
fn drop_columns(text: &str, prefix: &str) -> String {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<bool> = header.iter().map(|h| !h.starts_with(prefix)).collect();
    let pick = |l: &str| {
        l.split(',')
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(c, _)| c)
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut out = pick(&header.join(","));
    out.push('\n');
    for l in lines {
        out.push_str(&pick(l));
        out.push('\n');
    }
    out
}

/// Estimates, innovations and adaptation histories identical, bit for bit.
fn same_estimates(a: &RunResult, b: &RunResult) {
    assert_eq!(a.history.time, b.history.time);
    assert_eq!(a.history.model, b.history.model, "the model with errors");
    assert_eq!(a.methods.len(), b.methods.len());
    for (x, y) in a.history.methods.iter().zip(&b.history.methods) {
        let name = x.method.name();
        assert_eq!(x.motion, y.motion, "{name}: estimates");
        // NaN != NaN: compare the bits.
        let bits = |v: &Vec<Vec<f64>>| -> Vec<Vec<u64>> {
            v.iter()
                .map(|s| s.iter().map(|x| x.to_bits()).collect())
                .collect()
        };
        assert_eq!(
            bits(&x.innovation),
            bits(&y.innovation),
            "{name}: innovations"
        );
        assert_eq!(x.plant_noise, y.plant_noise, "{name}: plant noise");
        assert_eq!(x.psi, y.psi, "{name}: psi");
        assert_eq!(x.covariance, y.covariance, "{name}: P");
        assert_eq!(x.periodograms, y.periodograms, "{name}: periodograms");
    }
    for (x, y) in a.methods.iter().zip(&b.methods) {
        assert_eq!(x.innovation, y.innovation, "{}: whiteness", x.method.name());
    }
}

#[test]
fn a_runs_readings_observed_again_reproduce_the_run() {
    let sc = scenario(TWO_SENSORS);
    let ran = run(&sc, usize::MAX, &mut NativeClock::default()).unwrap();
    let text = readings_of(&sc);
    assert!(text.starts_with("t,reading.0,reading.1,gt.crank.position,gt.crank.velocity,"));
    let observed = observe_text(&sc, &text).unwrap();
    same_estimates(&ran, &observed.run);
    for (x, y) in ran.methods.iter().zip(&observed.run.methods) {
        assert_eq!(
            x.rmse,
            y.rmse,
            "{}: RMSE with the truth columns",
            x.method.name()
        );
    }
    // The truth histories are the file's truth columns: the run's truth
    // and reference force (without t = 0, which the file has no row for).
    let truth = &observed.run.history.truth;
    assert_eq!(truth.position[0][1..], ran.history.truth.position[0][1..]);
    assert_eq!(truth.force[0][1..], ran.history.truth.force[0][1..]);
    assert!(truth.position[0][0].is_nan());
    let info = &observed.readings;
    assert_eq!((info.rows, info.steps, info.duration), (1200, 1200, 6.0));
    assert_eq!(info.readings, vec![600, 600]);
    assert_eq!(info.truth_columns.len(), 4);
}

#[test]
fn without_truth_columns_the_same_estimates_and_no_rmse() {
    let sc = scenario(TWO_SENSORS);
    let ran = run(&sc, usize::MAX, &mut NativeClock::default()).unwrap();
    // The rows between readings are left with empty cells only: no reading.
    let text = drop_columns(&readings_of(&sc), "gt.");
    assert!(text.lines().nth(1).unwrap() == "0.005,,");
    let observed = observe_text(&sc, &text).unwrap();
    same_estimates(&ran, &observed.run);
    for m in &observed.run.methods {
        let r = &m.rmse;
        for v in [&r.position, &r.velocity, &r.acceleration, &r.force] {
            assert!(v.iter().all(|x| x.is_nan()), "no truth, no RMSE: {v:?}");
        }
    }
    let truth = &observed.run.history.truth;
    assert!(truth.position.is_empty() && truth.coordinates.is_empty());
    // Only the positions given: only the position RMSE, the run's.
    let text = drop_columns(&readings_of(&sc), "gt.crank.v");
    let text = drop_columns(&text, "gt.crank.a");
    let text = drop_columns(&text, "gt.crank.f");
    let observed = observe_text(&sc, &text).unwrap();
    for (x, y) in ran.methods.iter().zip(&observed.run.methods) {
        assert_eq!(x.rmse.position, y.rmse.position);
        assert!(y.rmse.velocity[0].is_nan() && y.rmse.force[0].is_nan());
    }
}

#[test]
fn an_empty_cell_is_that_sensor_absent_and_columns_go_in_any_order() {
    // Sensor 1 never reads: the same as a scenario without it, on the same
    // readings of sensor 0.
    let sc = scenario(
        r#"{"sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "crank"}],
            "duration": 6, "warmup": 1, "sampleEvery": 2, "filter": {"mlWindow": 100, "shWindow": 100}}"#,
    );
    let full = drop_columns(&readings_of(&sc), "gt.");
    let blanked: String = full
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                // Sensor 1 first, named by its label: any order, either name.
                "t,gyro crank,reading.0\n".to_string()
            } else {
                let c: Vec<&str> = l.split(',').collect();
                format!("{},,{}\n", c[0], c[1])
            }
        })
        .collect();
    let one = drop_columns(&full, "reading.1");
    let mut single = sc.clone();
    let setup = Setup::new(&sc).unwrap();
    single.sensors =
        mbkf::experiment::scenario::Sensors::Custom(vec![setup.truth_sensors.specs[0].clone()]);
    for m in [
        mbkf::observers::Method::ERROR_EKF,
        mbkf::observers::Method::AERROR_EKF,
    ] {
        let (mut a, mut b) = (sc.clone(), single.clone());
        a.methods = vec![m];
        b.methods = vec![m];
        let x = observe_text(&a, &blanked).unwrap();
        let y = observe_text(&b, &one).unwrap();
        let (hx, hy) = (&x.run.history.methods[0], &y.run.history.methods[0]);
        assert_eq!(hx.motion, hy.motion, "{}: estimates", m.name());
        assert_eq!(hx.plant_noise, hy.plant_noise);
        assert_eq!(
            x.run.methods[0].innovation.lag1_autocorrelation[0],
            y.run.methods[0].innovation.lag1_autocorrelation[0]
        );
        // The absent sensor: no innovations, no whiteness.
        assert!(hx.innovation[1].iter().all(|v| v.is_nan()));
        assert!(x.run.methods[0].innovation.ks_distance[1].is_nan());
        assert_eq!(x.readings.readings, vec![600, 0]);
    }
}

#[test]
fn the_allowed_length_follows_the_memory_limit() {
    let sc = scenario(r#"{"duration": 10, "warmup": 1}"#);
    let setup = Setup::new(&sc).unwrap();
    assert_eq!(
        max_steps(&setup, 4),
        MAX_STEPS,
        "one encoder: the step limit"
    );
    let text = format!(
        "t,reading.0\n0.005,1.0\n{},1.0\n",
        (MAX_STEPS + 1) as f64 * 0.005
    );
    let e = observe_text(&sc, &text).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "row 3, column t: 7200.005 s is step 1440001 of dt: at most 1440000 steps (7200 s)"
        ),
        "{e}"
    );
    assert!(e.contains("the scenario's step limit"), "{e}");
    // 64 gyroscopes: the memory limit binds first.
    let gyros = vec![r#"{"kind": "gyroscope", "bar": "crank"}"#; 64].join(",");
    let sc = scenario(&format!(
        r#"{{"duration": 10, "warmup": 1, "sensors": [{gyros}], "methods": ["errorEKF"]}}"#
    ));
    let setup = Setup::new(&sc).unwrap();
    let limit = max_steps(&setup, 0);
    assert!(limit < MAX_STEPS && limit > 100_000, "{limit}");
    let bytes = readings::memory_estimate(&setup, limit, limit, 0, MAX_HISTORY_POINTS);
    assert!(bytes <= mbkf::experiment::simulation::MAX_RUN_BYTES);
    let header: Vec<String> = (0..64).map(|j| format!("reading.{j}")).collect();
    let cells = vec!["0.1"; 64].join(",");
    let text = format!(
        "t,{}\n0.005,{cells}\n{},{cells}\n",
        header.join(","),
        (limit + 1) as f64 * 0.005
    );
    let e = observe_text(&sc, &text).unwrap_err().to_string();
    assert!(
        e.contains(&format!("at most {limit} steps")) && e.contains("the memory limit of 1024 MB"),
        "{e}"
    );
}

/// `text` observed on the one-encoder scenario fails with exactly `message`.
fn bad(text: &str, message: &str) {
    let sc = scenario(r#"{"duration": 10, "warmup": 0.01, "methods": ["errorEKF"]}"#);
    match observe_text(&sc, text) {
        Ok(_) => panic!("accepted: {text:?}"),
        Err(e) => {
            assert!(
                matches!(e, mbkf::Error::Invalid(_)),
                "an input error: {e:?}"
            );
            assert_eq!(e.to_string(), message, "for {text:?}");
        }
    }
}

const COLUMNS: &str = "t, then reading.0 (encoder 0); optionally gt.crank.position, gt.crank.velocity, gt.crank.acceleration, gt.crank.force";

#[test]
fn every_bad_file_names_its_row_and_column() {
    bad(
        "",
        &format!("readings: the file is empty: expected a header row with the columns {COLUMNS}"),
    );
    bad(
        "t,reading.0\n",
        "readings: the file has a header but no rows: expected one row per step with readings",
    );
    bad(
        "t,reading.0\n\n0.005,\n0.01,\n",
        "readings: no row has a reading: every sensor cell is empty",
    );
    bad(
        "time,reading.0\n0.005,1\n",
        &format!(
            "row 1, column 1: must be t (the time in s), found \"time\"; the columns are {COLUMNS}"
        ),
    );
    bad(
        "t,reading.0,gyro crank\n",
        &format!("row 1, column 3 \"gyro crank\": unknown column; the columns are {COLUMNS}"),
    );
    bad("t,gt.crank.position\n", &format!("row 1: no column for sensor 0 (encoder 0): add a column reading.0 (empty cells where it has no reading); the columns are {COLUMNS}"));
    bad(
        "t,reading.0,encoder 0\n",
        "row 1, column 3 \"encoder 0\": the same column as column 2 \"reading.0\"",
    );
    bad("t,\"reading.0\n", "row 1: column 2: unclosed quote");
    bad(
        "t,reading.0\n0.005,1\n0.01,1,2\n",
        "row 3: has 3 cell(s), the header has 2 column(s)",
    );
    bad(
        "t,reading.0\n0.005\n",
        "row 2: has 1 cell(s), the header has 2 column(s)",
    );
    bad(
        "t,reading.0\n0.005,1.0.1\n",
        "row 2, column reading.0: \"1.0.1\" is not a number",
    );
    bad("t,reading.0\n0.005,NaN\n", "row 2, column reading.0: \"NaN\" is not a reading: leave the cell empty where there is none");
    bad(
        "t,reading.0\n0.005,1\n0.01,-inf\n",
        "row 3, column reading.0: \"-inf\" is not finite",
    );
    bad(
        "t,reading.0\n0.005,1\n,2\n",
        "row 3, column t: is empty: every row needs its time (s)",
    );
    bad("t,reading.0\n0.002,1\n", "row 2, column t: 0.002 s: readings start at t = dt = 0.005 s (t = 0 is the observer's initial state; a time is applied at its nearest step)");
    bad(
        "t,reading.0\n0.01,1\n0.0099,2\n",
        "row 3, column t: 0.0099 s is before the previous row's 0.01 s: times must not go back (the line is refused)",
    );
    bad(
        "t,reading.0\n0.005,1\n0.01,\u{1F600}\n",
        "row 3, column reading.0: \"\u{1F600}\" is not a number",
    );
    let sc = scenario(r#"{"duration": 10, "warmup": 0.01}"#);
    let latin1: &[u8] = b"t,reading.0\n0.005,\xb51\n";
    let e = readings::observe_readings(&sc, latin1, None, 100, &mut NativeClock::default());
    assert_eq!(
        e.unwrap_err().to_string(),
        "row 2, column reading.0: is not text (not UTF-8)"
    );
    let long = format!("t,reading.0\n0.005,{}\n", "1".repeat(70_000));
    bad(
        &long,
        "row 2: is longer than 65536 bytes (is the file CSV text?)",
    );
    // The warm-up of the scenario must end before the readings do.
    let sc = scenario(r#"{"duration": 10, "warmup": 1}"#);
    let e = observe_text(&sc, "t,reading.0\n0.005,1\n0.5,1\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "warmup: 1 s leaves no step for the statistics: the readings end at t = 0.5 s"
    );
}

#[test]
fn spreadsheet_habits_are_read() {
    // A byte-order mark, CRLF line ends, spaces around cells, quoted
    // header labels, blank lines, a time written with fewer digits.
    let sc = scenario(r#"{"duration": 10, "warmup": 0.005, "methods": ["errorEKF"]}"#);
    let text = "\u{FEFF}t, \"reading.0\" \r\n0.005, 1.05\r\n\r\n0.0100000001,1.04 \r\n";
    let r = observe_text(&sc, text).unwrap();
    assert_eq!((r.readings.rows, r.readings.steps), (2, 2));
    assert_eq!(r.run.scenario.duration, 0.01);
}

// -- the CLI ----------------------------------------------------------------

fn mbkf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbkf-readings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn cli_readings_out_then_observe_gives_the_runs_json() {
    let s = temp("s.json");
    std::fs::write(&s, TWO_SENSORS).unwrap();
    let r = temp("r.csv");
    let (s, r) = (s.to_str().unwrap(), r.to_str().unwrap());
    let ran = mbkf(&["run", s, "--json", "--readings-out", r]);
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    let observed = mbkf(&["observe", s, "--readings", r, "--json"]);
    assert!(
        observed.status.success(),
        "{}",
        String::from_utf8_lossy(&observed.stderr)
    );
    let a: Value = serde_json::from_slice(&ran.stdout).unwrap();
    let b: Value = serde_json::from_slice(&observed.stdout).unwrap();
    let strip = |v: &Value| -> Vec<Value> {
        v["methods"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                let mut m = m.clone();
                let o = m.as_object_mut().unwrap();
                o.remove("observerSeconds");
                o.remove("costRatio");
                m
            })
            .collect()
    };
    assert_eq!(strip(&a), strip(&b), "RMSE and whiteness");
    assert_eq!(b["readings"]["rows"], 1200);
    // The table, and the history with the file's readings.
    let h = temp("h.csv");
    let table = mbkf(&[
        "observe",
        s,
        "--readings",
        r,
        "--history",
        h.to_str().unwrap(),
    ]);
    let table = String::from_utf8(table.stdout).unwrap();
    assert!(
        table.starts_with("1200 rows of readings over 6 s at dt = 0.005 s"),
        "{table}"
    );
    assert!(
        table.contains("RMSE") && table.contains("Innovation whiteness"),
        "{table}"
    );
    let history = std::fs::read_to_string(&h).unwrap();
    let header = history.lines().next().unwrap();
    assert!(header.starts_with("t,gt.crank.position,gt.crank.velocity,gt.crank.acceleration,gt.crank.force,model.crank.position"), "{header}");
    assert!(header.contains(",reading.0,reading.1,errorEKF.crank.position,"));
    assert_eq!(history.lines().count(), 1202);
}

#[test]
fn cli_bad_readings_exit_2_naming_the_file_row_and_column() {
    let s = temp("s1.json");
    std::fs::write(&s, r#"{"duration": 10, "warmup": 0.01}"#).unwrap();
    let r = temp("bad.csv");
    std::fs::write(&r, "t,reading.0\n0.005,1\n0.01,abc\n").unwrap();
    let o = mbkf(&[
        "observe",
        s.to_str().unwrap(),
        "--readings",
        r.to_str().unwrap(),
    ]);
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(
        err.trim_end(),
        format!(
            "error: --readings {}: row 3, column reading.0: \"abc\" is not a number",
            r.display()
        )
    );
    assert!(o.stdout.is_empty());
    let o = mbkf(&[
        "observe",
        s.to_str().unwrap(),
        "--readings",
        "/nonexistent.csv",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = mbkf(&[
        "run",
        "--duration",
        "1",
        "--warmup",
        "0.5",
        "--ml-window",
        "50",
        "--sh-window",
        "50",
        "--readings-out",
        "/nonexistent/x.csv",
    ]);
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--readings-out /nonexistent/x.csv: cannot create"),
        "{err}"
    );
}

/// A jitter in [-amplitude, amplitude] for row `i`, the same every run.
fn jitter(i: usize, amplitude: f64) -> f64 {
    let mut x = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= x >> 29;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 32;
    amplitude * (2.0 * (x >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
}

/// `text` with each row's time `t` replaced by `time(row, t)`.
fn retimed(text: &str, time: impl Fn(usize, f64) -> String) -> String {
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for (i, l) in lines.enumerate() {
        let (t, rest) = l.split_once(',').unwrap();
        out.push_str(&format!("{},{rest}\n", time(i, t.parse().unwrap())));
    }
    out
}

#[test]
fn times_off_the_grid_are_applied_at_their_nearest_step() {
    let sc = scenario(TWO_SENSORS);
    let dt = sc.dt;
    let text = readings_of(&sc);
    let on_grid = observe_text(&sc, &text).unwrap();
    assert_eq!(on_grid.readings.off_grid, 0);
    // A rig's clock: up to 30 % of dt either way, and rows close to half
    // a step on either side of their step.
    for amplitude in [0.3, 0.499] {
        let shifted = retimed(&text, |i, t| format!("{}", t + jitter(i, amplitude) * dt));
        let off = observe_text(&sc, &shifted).unwrap();
        same_estimates(&on_grid.run, &off.run);
        for (a, b) in off.run.methods.iter().zip(&on_grid.run.methods) {
            assert_eq!(
                (&a.rmse, &a.innovation),
                (&b.rmse, &b.innovation),
                "the RMSE and whiteness"
            );
        }
        assert!(off.readings.off_grid > off.readings.rows * 9 / 10);
        assert_eq!(off.readings.steps, on_grid.readings.steps);
    }
}

#[test]
fn the_latest_reading_of_a_sensor_in_a_step_is_kept() {
    let sc = scenario(TWO_SENSORS);
    let dt = sc.dt;
    let text = drop_columns(&readings_of(&sc), "gt.");
    let on_grid = observe_text(&sc, &text).unwrap();
    // Before each row, a wrong reading earlier in its step; after it, a
    // row of the same step whose empty cells keep what it had.
    let mut lines = text.lines();
    let mut doubled = format!("{}\n", lines.next().unwrap());
    let mut readings = 0;
    for l in lines {
        let (t, rest) = l.split_once(',').unwrap();
        let t: f64 = t.parse().unwrap();
        let wrong: Vec<String> = rest
            .split(',')
            .map(|c| {
                if c.is_empty() {
                    String::new()
                } else {
                    readings += 1;
                    format!("{}", c.parse::<f64>().unwrap() + 1.0)
                }
            })
            .collect();
        doubled.push_str(&format!(
            "{},{}\n{l}\n{},,\n",
            t - 0.4 * dt,
            wrong.join(","),
            t + 0.2 * dt
        ));
    }
    let r = observe_text(&sc, &doubled).unwrap();
    same_estimates(&on_grid.run, &r.run);
    assert_eq!(r.readings.rows, on_grid.readings.rows, "one row per step");
    assert_eq!(r.readings.readings, on_grid.readings.readings);
    assert_eq!(r.readings.replaced, readings);
}

#[test]
fn gaps_between_readings_are_counted_not_refused() {
    let sc = scenario(TWO_SENSORS);
    let text = readings_of(&sc);
    let full = observe_text(&sc, &text).unwrap();
    assert_eq!((full.readings.gaps, full.readings.longest_gap), (0, 0.01));
    // No row from 2 s to 2.5 s, nor from 4 s to 4.1 s (readings every 10 ms).
    let cut: String = text
        .lines()
        .filter(|l| {
            let t: f64 = l.split(',').next().unwrap().parse().unwrap_or(-1.0);
            !(2.0..2.5).contains(&t) && !(4.0..4.1).contains(&t)
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let r = observe_text(&sc, &cut).unwrap();
    assert_eq!(r.readings.gaps, 2);
    assert!(
        (r.readings.longest_gap - 0.51).abs() < 1e-9,
        "{}",
        r.readings.longest_gap
    );
}

/// The RMSE of errorEKF (position, velocity of the crank) on readings
/// taken at the steps of dt, or up to 30 % of dt off them, from one
/// simulation on a grid ten times finer.
#[test]
fn readings_taken_at_jittered_times_give_an_rmse_close_to_the_grids() {
    let fine = scenario(
        r#"{"dt": 0.0005, "duration": 8, "warmup": 2, "sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "coupler"}], "methods": ["errorEKF"]}"#,
    );
    let coarse = scenario(
        r#"{"dt": 0.005, "duration": 8, "warmup": 2, "sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "coupler"}], "methods": ["errorEKF"]}"#,
    );
    let text = readings_of(&fine);
    let rows: Vec<&str> = text.lines().collect();
    let header = rows[0];
    let m = 2;
    let file = |offset: &dyn Fn(usize) -> i64| {
        let mut out = format!("{header}\n");
        for k in 1..(rows.len() - 4) / 10 {
            let at = (10 * k as i64 + offset(k)) as usize;
            let taken: Vec<&str> = rows[at].split(',').collect();
            let truth: Vec<&str> = rows[10 * k].split(',').collect();
            out.push_str(&format!(
                "{},{},{}\n",
                taken[0],
                taken[1..=m].join(","),
                truth[m + 1..].join(",")
            ));
        }
        out
    };
    let rmse = |text: &str| {
        let r = observe_text(&coarse, text).unwrap();
        let e = &r.run.methods[0].rmse;
        (e.position[0], e.velocity[0])
    };
    let (p0, v0) = rmse(&file(&|_| 0));
    let (p1, v1) = rmse(&file(&|k| (jitter(k, 3.49)).round() as i64));
    eprintln!("on the grid: {p0:e} rad, {v0:e} rad/s; jittered: {p1:e}, {v1:e}");
    // Measured 2.15 times for both (2026-12-24): the offset's error, the
    // rates times up to 1.5 ms, is of the order of the sensors' noise.
    assert!(p1 < 2.5 * p0 && v1 < 2.5 * v0, "within 2.5 times");
    assert!(p1 != p0, "the readings differ");
}
