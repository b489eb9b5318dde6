//! The streaming observer (src/experiment/readings/live.rs) and
//! `mbkf observe --follow` (src/cli/follow.rs): the rows it gives are the
//! batch history's, bit for bit; `--follow` prints a step before its input
//! ends; bad lines are skipped with their message; bad streams are clear
//! errors.
#![cfg(not(target_arch = "wasm32"))]

use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::readings::{self, Layout, Live, RowReader};
use mbkf::experiment::run::{NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::Scenario;
use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

/// Two sensors at every other step, four methods of three families.
const SCENARIO: &str = r#"{"sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "coupler"}], "duration": 4, "warmup": 1, "sampleEvery": 2,
    "methods": ["errorEKF", "AerrorEKF_SH", "DEKF", "UKF"],
    "filter": {"mlWindow": 100, "shWindow": 100}}"#;

fn scenario() -> Scenario {
    Scenario::from_json(SCENARIO).unwrap()
}

/// The readings CSV of a run with its truth columns.
fn readings_of(sc: &Scenario) -> String {
    let setup = CheckedScenario::new(sc).unwrap();
    let steps = setup.steps;
    let sims =
        ThreeSimulations::new(setup, steps, OpenLoop::Skip, &mut NativeClock::default()).unwrap();
    let mut out = Vec::new();
    readings::write_readings(&mut out, &sims, true).unwrap();
    String::from_utf8(out).unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbkf-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn the_live_rows_are_the_batch_history_bit_for_bit() {
    let sc = scenario();
    let text = readings_of(&sc);
    let batch = readings::observe_readings(
        &sc,
        text.as_bytes(),
        None,
        usize::MAX,
        &mut NativeClock::default(),
    )
    .unwrap();
    let setup = CheckedScenario::new(&sc).unwrap();
    let layout = Layout::new(&setup);
    let mut lines = text.lines();
    let mut reader = RowReader::new(lines.next().unwrap().as_bytes(), &layout, 1).unwrap();
    let mut live = Live::new(setup, reader.truth_given()).unwrap();
    let names = live.column_names();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for line in lines {
        let t = reader.read(line.as_bytes()).unwrap().unwrap();
        live.push(t, &reader.values, &reader.truth, &mut |r| {
            rows.push(r.to_vec())
        })
        .unwrap();
    }
    let summary = live.close(&mut |r| rows.push(r.to_vec())).unwrap();
    let h = &batch.run.history;
    assert_eq!(rows.len() + 1, h.time.len(), "a row per step after t = 0");
    let column = |name: &str| names.iter().position(|n| n == name).unwrap();
    for (k, mh) in h.methods.iter().enumerate() {
        let name = mh.method.name();
        let series = [
            (format!("{name}.crank.position"), &mh.motion.position[0]),
            (format!("{name}.crank.velocity"), &mh.motion.velocity[0]),
            (
                format!("{name}.crank.acceleration"),
                &mh.motion.acceleration[0],
            ),
            (format!("{name}.innovation.1"), &mh.innovation[1]),
            (format!("{name}.P.crank.velocity"), &mh.covariance[1]),
            (format!("{name}.psi.crank.acceleration"), &mh.psi[2]),
        ];
        for (col, values) in series {
            let c = column(&col);
            for (step, row) in rows.iter().enumerate() {
                assert_eq!(
                    row[c].to_bits(),
                    values[step + 1].to_bits(),
                    "{col} at step {}",
                    step + 1
                );
            }
        }
        // NaN != NaN: the texts.
        assert_eq!(
            format!("{:?}", summary.methods[k].rmse),
            format!("{:?}", batch.run.methods[k].rmse),
            "{name}: RMSE"
        );
    }
    assert_eq!(summary.readings, batch.readings.readings);
    assert_eq!(summary.steps, batch.readings.steps);
    assert!(!names.iter().any(|n| n.starts_with("model.")));
}

fn mbkf(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// `--follow` fed slowly: its first rows come out while its input is
/// still open; then the whole stream's numbers are `--history`'s.
#[test]
fn follow_prints_before_its_input_ends_and_gives_the_batch_numbers() {
    let s = temp("s.json");
    std::fs::write(&s, SCENARIO).unwrap();
    let s = s.to_str().unwrap();
    let text = readings_of(&scenario());
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(["observe", s, "--readings", "-", "--follow"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let lines: Vec<&str> = text.lines().collect();
    for l in &lines[..4] {
        writeln!(stdin, "{l}").unwrap();
    }
    stdin.flush().unwrap();
    // Three rows given: the header and the first two steps are out.
    let mut out = Vec::new();
    for _ in 0..3 {
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        out.push(line);
    }
    assert!(out[1].starts_with("0.005,"), "{out:?}");
    assert!(out[2].starts_with("0.01,"), "{out:?}");
    // The rest from another thread: the pipes' buffers are smaller than
    // the stream.
    let rest_of_input: Vec<String> = lines[4..].iter().map(|l| format!("{l}\n")).collect();
    let writer = std::thread::spawn(move || {
        for l in rest_of_input {
            stdin.write_all(l.as_bytes()).unwrap();
        }
    });
    let mut rest = String::new();
    for line in stdout.lines() {
        rest.push_str(&line.unwrap());
        rest.push('\n');
    }
    writer.join().unwrap();
    let done = child.wait_with_output().unwrap();
    assert!(done.status.success());
    let stderr = String::from_utf8(done.stderr).unwrap();
    assert!(stderr.contains("800 rows over 4 s (800 steps"), "{stderr}");
    let followed: String = out.concat() + &rest;

    let r = temp("r.csv");
    let h = temp("h.csv");
    std::fs::write(&r, &text).unwrap();
    let batch = mbkf(
        &[
            "observe",
            s,
            "--readings",
            r.to_str().unwrap(),
            "--history",
            h.to_str().unwrap(),
        ],
        "",
    );
    assert!(batch.status.success());
    let history = std::fs::read_to_string(&h).unwrap();
    let table = |text: &str| -> Vec<(String, Vec<String>)> {
        let mut lines = text.lines();
        let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        names
            .iter()
            .enumerate()
            .map(|(c, n)| (n.clone(), rows.iter().map(|r| r[c].to_string()).collect()))
            .collect()
    };
    let followed = table(&followed);
    let history = table(&history);
    assert_eq!(
        followed.len(),
        history.len() - 8,
        "all but the model's 8 columns"
    );
    for (name, values) in &followed {
        let (_, batch) = history.iter().find(|(n, _)| n == name).unwrap();
        assert_eq!(values[..], batch[1..], "{name}");
    }
}

#[test]
fn follow_skips_bad_lines_naming_them_and_goes_on() {
    let s = temp("s2.json");
    std::fs::write(
        &s,
        r#"{"duration": 10, "warmup": 0.01, "methods": ["errorEKF"]}"#,
    )
    .unwrap();
    let s = s.to_str().unwrap();
    let input = "t,reading.0\n0.005,0.1\n0.01,abc\n0.01,0.1,7\n0.012,0.11\n0.004,0.1\n\n0.0151,0.12\nend\n0.02,0.2\n";
    let out = mbkf(&["observe", s, "--readings", "-", "--follow"], input);
    assert!(out.status.success());
    let stderr = String::from_utf8(out.stderr).unwrap();
    for message in [
        "skipped row 3, column reading.0: \"abc\" is not a number",
        "skipped row 4: has 3 cell(s), the header has 2 column(s)",
        "skipped row 6, column t: 0.004 s is before the previous row's 0.012 s: times must not go back (the line is refused)",
        "3 rows over 0.015 s (3 steps; readings per sensor: encoder 0: 3); 2 off the grid, 0 replaced in their step, 0 gap(s) (longest 0.005 s), 3 line(s) skipped",
    ] {
        assert!(stderr.contains(message), "{message}\nin\n{stderr}");
    }
    let stdout = String::from_utf8(out.stdout).unwrap();
    let times: Vec<&str> = stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(times, ["0.005", "0.01", "0.015"], "the line `end` ends it");

    let json = mbkf(
        &["observe", s, "--readings", "-", "--follow", "--json"],
        input,
    );
    let text = String::from_utf8(json.stdout).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0]["t"], 0.005);
    assert!(lines[0]["errorEKF.crank.position"].is_number());
    assert_eq!(
        lines[1]["reading.0"], 0.11,
        "0.012 s applied at its nearest step"
    );
    let summary = &lines[3]["summary"];
    assert_eq!(summary["skipped"], 3);
    assert_eq!(summary["offGrid"], 2);
}

#[test]
fn bad_streams_are_clear_errors() {
    let s = temp("s3.json");
    std::fs::write(
        &s,
        r#"{"duration": 10, "warmup": 0.01, "methods": ["errorEKF"]}"#,
    )
    .unwrap();
    let s = s.to_str().unwrap();
    let fails = |input: &str, message: &str| {
        let out = mbkf(&["observe", s, "--readings", "-", "--follow"], input);
        assert_eq!(out.status.code(), Some(2), "{input:?}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert!(stderr.contains(message), "{message}\nin\n{stderr}");
    };
    fails("", "--readings (standard input): the input is empty: expected a header row with the columns t, then reading.0 (encoder 0)");
    fails("t,reading.0\n", "no row was read");
    fails("t,reading.0\n0.01,x\n", "no row was read");
    fails("time,reading.0\n0.01,1\n", "row 1, column 1: must be t");
    // The batch observer reads standard input too.
    let out = mbkf(
        &["observe", s, "--readings", "-"],
        "t,reading.0\n0.005,0.1\n0.0101,0.1\n",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(
        table.contains("times: 1 rows off the grid of dt"),
        "{table}"
    );
}
