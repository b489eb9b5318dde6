//! The `mbkf` binary: output formats, round trips and bad input.

use mbkf::experiment::scenario::Scenario;
use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn mbkf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 stdout")
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("UTF-8 stderr")
}

/// Runs and requires success; returns stdout.
fn ok(args: &[&str]) -> String {
    let o = mbkf(args);
    assert!(o.status.success(), "mbkf {args:?} failed: {}", stderr(&o));
    stdout(&o)
}

/// Runs and requires exit code `code` with a message naming every `needle`.
fn fails(args: &[&str], code: i32, needles: &[&str]) {
    let o = mbkf(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "mbkf {args:?}: {err}");
    assert!(err.starts_with("error: "), "mbkf {args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "mbkf {args:?}: {n:?} not in {err:?}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "nothing on stdout on failure");
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbkf-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn simulate_prints_the_documented_csv() {
    let (header, rows) = csv(&ok(&[
        "simulate",
        "--mechanism",
        "four-bar",
        "--model",
        "gt",
        "--duration",
        "2",
    ]));
    assert_eq!(
        header.join(","),
        "t,theta1,omega1,alpha1,p1x,p1y,p2x,p2y,energy"
    );
    assert_eq!(rows.len(), 401, "t = 0, 0.005, ..., 2");
    assert!(rows
        .iter()
        .all(|r| r.len() == header.len() && r.iter().all(|x| x.is_finite())));
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[400][0] - 2.0).abs() < 1e-12);
    assert!(
        (rows[0][1] - std::f64::consts::FRAC_PI_3).abs() < 1e-12,
        "crank at pi/3"
    );
    // The crank tip P1 is 2 m from A at the crank angle.
    for r in &rows {
        assert!((r[4] - 2.0 * r[1].cos()).abs() < 1e-9 && (r[5] - 2.0 * r[1].sin()).abs() < 1e-9);
    }
    // Gravity only: the energy is conserved.
    let e0 = rows[0][8];
    assert!(rows
        .iter()
        .all(|r| (r[8] - e0).abs() < 1e-3 * e0.abs().max(1.0)));
    // The motion is not trivial.
    assert!(rows.iter().any(|r| r[2].abs() > 0.1));

    let (header, rows) = csv(&ok(&[
        "simulate",
        "--mechanism",
        "five-bar",
        "--duration",
        "0.5",
        "--dt",
        "0.01",
    ]));
    assert_eq!(
        header.join(","),
        "t,theta1,omega1,alpha1,theta2,omega2,alpha2,p1x,p1y,p2x,p2y,p3x,p3y,energy"
    );
    assert_eq!(rows.len(), 51);
    assert!((rows[1][0] - 0.01).abs() < 1e-12);
}

#[test]
fn simulate_bad_model_has_the_default_errors() {
    let (_, gt) = csv(&ok(&["simulate", "--model", "gt", "--duration", "1"]));
    let (_, bad) = csv(&ok(&["simulate", "--model", "bad", "--duration", "1"]));
    let pi = std::f64::consts::PI;
    assert!(
        (bad[0][1] - (pi / 3.0 + pi / 16.0)).abs() < 1e-12,
        "initial angle + pi/16"
    );
    // Weaker gravity in the model: different accelerations at the same angle
    // would need the same angle; just check the trajectories differ.
    assert!((bad[100][1] - gt[100][1]).abs() > 1e-3);
}

#[test]
fn simulate_json_is_an_object_of_equal_arrays() {
    let v: Value = serde_json::from_str(&ok(&[
        "simulate",
        "--mechanism",
        "five-bar",
        "--duration",
        "0.1",
        "--format",
        "json",
    ]))
    .unwrap();
    let obj = v.as_object().unwrap();
    let keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    for k in ["t", "theta1", "omega2", "alpha2", "p3x", "p3y", "energy"] {
        assert!(keys.contains(&k), "{k} in {keys:?}");
    }
    assert!(obj.values().all(|a| a.as_array().map(Vec::len) == Some(21)));
}

#[test]
fn simulate_a_linkage_file() {
    let path = temp("pendulum-four-bar.json");
    let mut d = serde_json::to_value(mbkf::model::linkage::presets::four_bar()).unwrap();
    d["points"][2]["name"] = "Tip".into();
    d["bars"][0]["to"] = "Tip".into();
    d["bars"][1]["from"] = "Tip".into();
    std::fs::write(&path, d.to_string()).unwrap();
    let (header, rows) = csv(&ok(&[
        "simulate",
        "--linkage",
        path.to_str().unwrap(),
        "--duration",
        "0.5",
    ]));
    assert_eq!(
        header.join(","),
        "t,theta1,omega1,alpha1,tipx,tipy,p2x,p2y,energy"
    );
    assert_eq!(rows.len(), 101);
    // A description with an error names its field.
    d["bars"][0]["mass"] = "heavy".into();
    std::fs::write(&path, d.to_string()).unwrap();
    fails(
        &[
            "simulate",
            "--linkage",
            path.to_str().unwrap(),
            "--duration",
            "1",
        ],
        2,
        &["--linkage", "bars[0].mass"],
    );
    d["bars"][0]["mass"] = (-2.0).into();
    std::fs::write(&path, d.to_string()).unwrap();
    fails(
        &[
            "simulate",
            "--linkage",
            path.to_str().unwrap(),
            "--duration",
            "1",
        ],
        2,
        &["--linkage", "bars[0].mass"],
    );
}

#[test]
fn run_json_has_finite_statistics_for_the_requested_method() {
    let text = ok(&[
        "run",
        "--method",
        "AerrorEKF_SH",
        "--duration",
        "10",
        "--warmup",
        "2",
        "--json",
    ]);
    let v: Value = serde_json::from_str(&text).expect("stdout is one JSON object");
    let methods = v["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 1);
    let m = &methods[0];
    assert_eq!(m["method"], "AerrorEKF_SH");
    for level in ["position", "velocity", "acceleration", "force"] {
        let a = m["rmse"][level].as_array().unwrap();
        assert_eq!(a.len(), 1, "one DOF");
        assert!(
            a[0].as_f64().unwrap().is_finite() && a[0].as_f64().unwrap() > 0.0,
            "{level}"
        );
    }
    assert!(
        m["rmse"]["position"][0].as_f64().unwrap() < 1.745e-2,
        "below the encoder noise"
    );
    let lag1 = m["innovation"]["lag1Autocorrelation"].as_array().unwrap();
    assert_eq!(lag1.len(), 1);
    assert!(lag1[0].as_f64().unwrap().abs() < 1.0);
    assert_eq!(m["innovation"]["ksDistance"].as_array().unwrap().len(), 1);
    assert!(m["observerSeconds"].as_f64().unwrap() > 0.0);
    assert_eq!(v["scenario"]["duration"], 10.0);
    assert_eq!(
        v["scenario"]["methods"],
        serde_json::json!(["AerrorEKF_SH"])
    );
    // The sensor set's observability (docs/ALGORITHMS.md, "Observability").
    let families = v["observability"]["families"].as_array().unwrap();
    assert_eq!(families.len(), 2, "with force states, force-free");
    assert_eq!(families[0]["methods"], serde_json::json!(["AerrorEKF_SH"]));
    assert_eq!(families[0]["dofs"][0]["position"]["verdict"], "observed");
    assert_eq!(families[1]["dofs"][0]["force"], Value::Null);
}

#[test]
fn run_flags_override_the_scenario_file() {
    let path = temp("scenario.json");
    let sc = Scenario {
        duration: 8.0,
        warmup: 1.0,
        seed: 7,
        ..Scenario::default()
    };
    std::fs::write(&path, sc.to_json()).unwrap();
    let p = path.to_str().unwrap();
    let v: Value = serde_json::from_str(&ok(&[
        "run",
        p,
        "--mechanism",
        "five-bar",
        "--sensors",
        "gyro-crank",
        "--method",
        "errorEKF,AerrorEKF",
        "--ml-window",
        "100",
        "--sh-window",
        "200",
        "--seed",
        "3",
        "--dt",
        "0.01",
        "--json",
    ]))
    .unwrap();
    let s = &v["scenario"];
    assert_eq!(
        (s["mechanism"].as_str(), s["sensors"].as_str()),
        (Some("five-bar"), Some("gyro-crank"))
    );
    assert_eq!(
        (
            s["duration"].as_f64(),
            s["warmup"].as_f64(),
            s["seed"].as_u64(),
            s["dt"].as_f64()
        ),
        (Some(8.0), Some(1.0), Some(3), Some(0.01))
    );
    assert_eq!(
        (
            s["filter"]["mlWindow"].as_u64(),
            s["filter"]["shWindow"].as_u64()
        ),
        (Some(100), Some(200))
    );
    let names: Vec<&str> = v["methods"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(names, vec!["errorEKF", "AerrorEKF"]);
    assert_eq!(
        v["methods"][0]["rmse"]["position"]
            .as_array()
            .unwrap()
            .len(),
        2,
        "two DOFs"
    );
    // The seed changes the readings, hence the statistics.
    let other: Value = serde_json::from_str(&ok(&[
        "run",
        p,
        "--mechanism",
        "five-bar",
        "--sensors",
        "gyro-crank",
        "--method",
        "errorEKF",
        "--seed",
        "4",
        "--json",
    ]))
    .unwrap();
    assert_ne!(other["methods"][0]["rmse"], v["methods"][0]["rmse"]);
}

#[test]
fn run_prints_a_readable_table() {
    let text = ok(&["run", "--duration", "5", "--warmup", "1", "--method", "all"]);
    for needle in [
        "RMSE",
        "errorEKF",
        "AerrorEKF_SH",
        "crank",
        "lag-1 autocorrelation",
        "observer time (s)",
        "encoder 0",
        "Observability over the first 5 s (1000 readings): with force states rank 3 of 3, every DOF observed",
    ] {
        assert!(text.contains(needle), "{needle} in\n{text}");
    }
}

#[test]
fn the_default_scenario_round_trips() {
    let text = ok(&["run", "--print-default-scenario"]);
    let sc = Scenario::from_json(&text).expect("parses");
    assert_eq!(sc, Scenario::default());
}

#[test]
fn bad_input_names_the_field() {
    fails(
        &["run", "--method", "foo"],
        2,
        &[
            "--method",
            "unknown method \"foo\"",
            "errorEKF, AerrorEKF, AerrorEKF_SH",
        ],
    );
    fails(
        &["run", "--sensors", "sonar"],
        2,
        &["--sensors", "sonar", "gyro-crank"],
    );
    fails(
        &["run", "--mechanism", "six-bar"],
        2,
        &["--mechanism", "six-bar", "four-bar, five-bar"],
    );
    fails(
        &[
            "run",
            "--duration",
            "5",
            "--warmup",
            "1",
            "--ml-window",
            "1",
        ],
        2,
        &["--ml-window", "filter.mlWindow"],
    );
    fails(
        &[
            "run",
            "--duration",
            "5",
            "--warmup",
            "1",
            "--sh-window",
            "5000",
        ],
        2,
        &["--sh-window", "filter.shWindow"],
    );
    // The default warm-up follows the duration; one given for a longer
    // run is refused at its flag.
    fails(
        &["run", "--duration", "5", "--warmup", "6"],
        2,
        &["warmup", "--warmup"],
    );
    fails(&["run", "--duration", "-3"], 2, &["--duration"]);
    fails(&["run", "--duration", "nan"], 2, &["--duration"]);
    fails(
        &["run", "/nonexistent/scenario.json"],
        2,
        &["/nonexistent/scenario.json"],
    );
    fails(
        &["run", "--dt", "0"],
        2,
        &["--dt (dt): must be in (0, 0.05]"],
    );
    fails(&["simulate", "--duration", "0"], 2, &["--duration"]);
    fails(&["simulate", "--duration", "1", "--dt", "1"], 2, &["--dt"]);
    fails(
        &["simulate", "--duration", "1", "--mechanism", "x"],
        2,
        &["--mechanism", "\"x\""],
    );
    fails(
        &["sweep", "--mechanism", "four-bar", "--sensors", "radar"],
        2,
        &["--sensors", "radar"],
    );
    fails(
        &[
            "sweep",
            "--mechanism",
            "four-bar",
            "--sensors",
            "encoder",
            "--duration",
            "3",
            "--warmup",
            "1",
        ],
        2,
        &["filter.shWindow", "750"],
    );
    fails(
        &["paper", "--duration", "10", "--warmup", "12"],
        2,
        &["--warmup", "warmup"],
    );
    let path = temp("bad-scenario.json");
    std::fs::write(&path, r#"{"filter": {"mlWindow": "big"}}"#).unwrap();
    fails(&["run", path.to_str().unwrap()], 2, &["filter.mlWindow"]);
    std::fs::write(
        &path,
        r#"{"duration": 5, "warmup": 1, "sensors": [{"kind": "gyroscope", "bar": "wing"}]}"#,
    )
    .unwrap();
    fails(
        &["run", path.to_str().unwrap()],
        2,
        &["sensors[0].bar", "wing"],
    );
    std::fs::write(&path, r#"{"methods": ["errorEKF", "EKF"]}"#).unwrap();
    fails(&["run", path.to_str().unwrap()], 2, &["methods[1]"]);
    // clap's own usage errors also exit with 2.
    let o = mbkf(&["run", "--seed", "minus-one"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--seed"));
}

#[test]
fn a_numerical_failure_exits_with_1() {
    let path = temp("diverging.json");
    // A model spun at 900 rad/s (inside the accepted range): its trapezoidal
    // iteration stops converging within the first second.
    std::fs::write(&path, r#"{"duration": 5, "warmup": 1, "methods": ["errorEKF"], "modelErrors": {"initialVelocity": 900}}"#).unwrap();
    fails(
        &["run", path.to_str().unwrap()],
        1,
        &["model with errors", "at t = "],
    );
}

#[test]
fn history_writes_the_documented_columns() {
    let path = temp("history.csv");
    let p = path.to_str().unwrap();
    ok(&[
        "run",
        "--mechanism",
        "five-bar",
        "--sensors",
        "gyro-crank",
        "--duration",
        "5",
        "--warmup",
        "1",
        "--history",
        p,
    ]);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 1001, "every step: nothing decimated");
    assert!(rows.iter().all(|r| r.len() == header.len()));
    // Every column is an instance of a pattern documented in `run --help`.
    let help = ok(&["run", "--help"]);
    let dofs = ["left-crank", "right-crank"];
    let coordinates = [
        "P1.x",
        "P1.y",
        "P2.x",
        "P2.y",
        "P3.x",
        "P3.y",
        "left-crank.angle",
        "right-crank.angle",
    ];
    let mut expected = vec!["t".to_string()];
    for prefix in ["gt", "model", "errorEKF", "AerrorEKF", "AerrorEKF_SH"] {
        let tag = if prefix == "gt" || prefix == "model" {
            prefix
        } else {
            "<method>"
        };
        for d in dofs {
            for level in ["position", "velocity", "acceleration"] {
                expected.push(format!("{prefix}.{d}.{level}"));
            }
            if prefix != "model" {
                assert!(
                    help.contains(&format!("{tag}.<dof>.force")),
                    "{tag}.<dof>.force documented"
                );
                expected.push(format!("{prefix}.{d}.force"));
            }
        }
        assert!(help.contains(&format!("{tag}.q.<coordinate>")));
        expected.extend(coordinates.iter().map(|c| format!("{prefix}.q.{c}")));
        if prefix == "model" {
            assert!(help.contains("reading.<j>"));
            expected.extend(["reading.0".to_string(), "reading.1".to_string()]);
        }
        if tag == "<method>" {
            assert!(help.contains("<method>.innovation.<j>"));
            expected.extend((0..2).map(|j| format!("{prefix}.innovation.{j}")));
            assert!(help.contains("<method>.plantNoise.<dof>"));
            expected.extend(dofs.iter().map(|d| format!("{prefix}.plantNoise.{d}")));
            for what in ["psi", "P"] {
                assert!(help.contains(&format!("<method>.{what}.<dof>.<level>")));
                for level in ["position", "velocity", "acceleration"] {
                    for d in dofs {
                        expected.push(format!("{prefix}.{what}.{d}.{level}"));
                    }
                }
            }
        }
    }
    assert_eq!(
        header, expected,
        "the history columns, in the documented order"
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Time runs by dt; the readings are the ground truth plus the gyroscope's noise.
    assert_eq!(rows[0][col("t")], 0.0);
    assert!((rows[1000][col("t")] - 5.0).abs() < 1e-9);
    assert!(rows[0][col("reading.0")].is_nan() && rows[0][col("errorEKF.innovation.1")].is_nan());
    let noise: Vec<f64> = rows[1..]
        .iter()
        .map(|r| r[col("reading.0")] - r[col("gt.left-crank.velocity")])
        .collect();
    let std = (noise.iter().map(|x| x * x).sum::<f64>() / noise.len() as f64).sqrt();
    assert!((std / 9.839e-4 - 1.0).abs() < 0.1, "gyro noise std {std}");
    // psi: 1 (unused) for errorEKF, in [0, 1] for AerrorEKF_SH.
    assert!(rows
        .iter()
        .all(|r| r[col("errorEKF.psi.left-crank.acceleration")] == 1.0));
    assert!(rows
        .iter()
        .all(|r| (0.0..=1.0).contains(&r[col("AerrorEKF_SH.psi.right-crank.acceleration")])));
    // The estimate follows the truth better than the bad model.
    let last = &rows[1000];
    let est =
        (last[col("AerrorEKF_SH.left-crank.position")] - last[col("gt.left-crank.position")]).abs();
    let bad = (last[col("model.left-crank.position")] - last[col("gt.left-crank.position")]).abs();
    assert!(est < bad / 10.0, "estimate error {est} vs bad model {bad}");
}

#[test]
fn paper_json_has_24_rows_and_the_reference() {
    let v: Value = serde_json::from_str(&ok(&[
        "paper",
        "--json",
        "--duration",
        "3",
        "--warmup",
        "1",
    ]))
    .unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 24);
    let mut seen = std::collections::HashSet::new();
    for r in rows {
        let key = (
            r["mechanism"].as_str().unwrap().to_string(),
            r["sensors"].as_str().unwrap().to_string(),
            r["method"].as_str().unwrap().to_string(),
        );
        assert!(seen.insert(key), "each (mechanism, sensors, method) once");
        let g = if r["mechanism"] == "five-bar" { 2 } else { 1 };
        assert_eq!(r["summary"]["rmse"]["force"].as_array().unwrap().len(), g);
        assert!(r["summary"]["rmse"]["position"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x.as_f64().unwrap().is_finite()));
    }
    assert_eq!(v["paperReference"]["sweeps"].as_array().unwrap().len(), 2);
    let md = ok(&["paper", "--duration", "3", "--warmup", "1"]);
    assert!(md.contains("### five-bar: innovation whiteness") && md.contains("| 0.824 "));
}

#[test]
fn sweep_json_has_the_twelve_cells() {
    let v: Value = serde_json::from_str(&ok(&[
        "sweep",
        "--mechanism",
        "five-bar",
        "--sensors",
        "gyro-crank",
        "--duration",
        "5",
        "--warmup",
        "1",
        "--json",
    ]))
    .unwrap();
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 12);
    let windows: Vec<(u64, u64)> = cells
        .iter()
        .map(|c| {
            (
                c["shWindow"].as_u64().unwrap(),
                c["mlWindow"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(windows[0], (50, 50));
    assert_eq!(windows[11], (750, 500));
    assert_eq!(v["errorEkf"]["method"], "errorEKF");
    assert_eq!(v["paperReference"]["table"], "Table 5");
    let v: Value = serde_json::from_str(&ok(&[
        "sweep",
        "--mechanism",
        "four-bar",
        "--sensors",
        "gyro-coupler",
        "--duration",
        "5",
        "--warmup",
        "1",
        "--json",
    ]))
    .unwrap();
    assert!(
        v["paperReference"].is_null(),
        "no paper table for this configuration"
    );
}

/// Runs with `input` on standard input.
fn mbkf_stdin(args: &[&str], input: &str) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn a_dash_reads_the_scenario_from_stdin() {
    let scenario = r#"{"mechanism": "five-bar", "sensors": "gyro-crank", "methods": ["AerrorEKF"],
        "duration": 2, "warmup": 0.5, "seed": 9, "filter": {"mlWindow": 50, "shWindow": 50}}"#;
    let file = temp("stdin-scenario.json");
    std::fs::write(&file, scenario).unwrap();
    let from_file = ok(&["run", file.to_str().unwrap(), "--json"]);
    let o = mbkf_stdin(&["run", "-", "--json"], scenario);
    assert!(o.status.success(), "{}", stderr(&o));
    let a: Value = serde_json::from_str(&from_file).unwrap();
    let b: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(a["methods"][0]["rmse"], b["methods"][0]["rmse"]);
    assert_eq!(b["scenario"]["seed"], 9);
    assert_eq!(b["labels"]["dofs"].as_array().unwrap().len(), 2, "five-bar");
    // Errors name standard input, and a flag still overrides the input.
    let o = mbkf_stdin(&["run", "-"], r#"{"filter": {"mlWindow": "big"}}"#);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("(standard input): filter.mlWindow"), "{err}");
    let o = mbkf_stdin(&["run", "-", "--duration", "0"], scenario);
    assert!(stderr(&o).contains("--duration"), "{}", stderr(&o));
}

#[test]
fn a_dash_reads_the_linkage_from_stdin() {
    let d = serde_json::to_string(&mbkf::model::linkage::presets::four_bar()).unwrap();
    let args = ["simulate", "--linkage", "-", "--duration", "1"];
    let o = mbkf_stdin(&args, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let from_preset = ok(&["simulate", "--mechanism", "four-bar", "--duration", "1"]);
    assert_eq!(
        stdout(&o),
        from_preset,
        "the preset's description gives the preset's run"
    );
    let o = mbkf_stdin(&args, "{}");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--linkage (standard input)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn version_and_help_with_examples() {
    assert_eq!(
        ok(&["--version"]).trim(),
        format!("mbkf {}", env!("CARGO_PKG_VERSION"))
    );
    for cmd in ["simulate", "run", "paper", "sweep", "schema", "completions"] {
        for flag in ["-h", "--help"] {
            let help = ok(&[cmd, flag]);
            assert!(help.contains("Usage: mbkf"), "{cmd} {flag}: {help}");
            assert!(
                help.contains(&format!("Examples:\n  mbkf {cmd}")),
                "{cmd} {flag} has an example: {help}"
            );
        }
    }
    // The long help of run keeps the history columns after the examples.
    let long = ok(&["run", "--help"]);
    assert!(long.find("Examples:").unwrap() < long.find("History CSV").unwrap());
    assert!(ok(&["--help"]).contains("mbkf run - < s.json"));
}

#[test]
fn completions_for_each_shell() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef mbkf"),
        ("fish", "complete -c mbkf"),
        ("elvish", "edit:completion"),
        ("powershell", "Register-ArgumentCompleter"),
    ] {
        let script = ok(&["completions", shell]);
        assert!(script.contains(marker), "{shell}: {script}");
        for sub in ["simulate", "run", "paper", "sweep", "schema"] {
            assert!(script.contains(sub), "{shell} completes {sub}");
        }
        assert!(script.contains("print-default-scenario"), "{shell}: flags");
    }
    let o = mbkf(&["completions", "tcsh"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn schema_prints_the_generated_schema() {
    let printed: Value = serde_json::from_str(&ok(&["schema"])).unwrap();
    assert_eq!(printed, mbkf::experiment::scenario::json_schema());
    assert_eq!(printed["title"], "mbkf scenario");
}
