//! `mbkf tune SCENARIO.json` (a file, `-`, `--write`, `--readings`,
//! `--json`) and its bad inputs, through the binary.

use serde_json::{json, Value};
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn mbkf(args: &[&str], input: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdin = child.stdin.take().unwrap();
    // A command that stops before reading its input closes the pipe.
    let _ = stdin.write_all(input.unwrap_or("").as_bytes());
    drop(stdin);
    child.wait_with_output().unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbkf-tuning-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A short pendulum scenario with a field the tool must keep.
fn scenario() -> Value {
    json!({
        "$schema": "../docs/scenario.schema.json",
        "mechanism": "pendulum",
        "methods": ["errorEKF", "DEKF"],
        "duration": 6.0,
        "warmup": 1.0,
        "seed": 42,
        "filter": {"plantNoise": 0.5, "mlWindow": 100},
    })
}

fn write(name: &str, v: &Value) -> PathBuf {
    let path = temp(name);
    std::fs::write(&path, serde_json::to_string_pretty(v).unwrap()).unwrap();
    path
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8(o.stdout.clone()).unwrap(),
        String::from_utf8(o.stderr.clone()).unwrap(),
    )
}

#[test]
fn tune_a_file_prints_the_tables_and_the_patch() {
    let path = write("s.json", &scenario());
    let o = mbkf(&["tune", path.to_str().unwrap()], None);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("## errorEKF") && out.contains("## DEKF"),
        "{out}"
    );
    assert!(out.contains("| chosen |"), "{out}");
    let patch = out
        .split("```json\n")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let patch: Value = serde_json::from_str(patch).unwrap();
    assert!(patch["filter"]["plantNoise"]["DEKF"].is_f64(), "{patch}");

    // The same from standard input, as JSON.
    let o = mbkf(&["tune", "-", "--json"], Some(&scenario().to_string()));
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["patch"], patch);
    assert_eq!(v["score"], "rmse");
    assert_eq!(v["methods"][1]["method"], "DEKF");
    assert_eq!(v["methods"][1]["judged"].as_array().unwrap().len(), 9);
}

#[test]
fn write_merges_the_patch_and_keeps_every_other_field() {
    let path = write("w.json", &scenario());
    let o = mbkf(
        &[
            "tune",
            path.to_str().unwrap(),
            "--method",
            "DEKF",
            "--write",
            "--json",
        ],
        None,
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let result: Value = serde_json::from_str(&out).unwrap();
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let chosen = &result["patch"]["filter"]["plantNoise"]["DEKF"];
    // errorEKF was not tuned: it keeps the number it had.
    assert_eq!(
        file["filter"]["plantNoise"],
        json!({"errorEKF": 0.5, "DEKF": chosen})
    );
    let mut rest = file.clone();
    let mut want = scenario();
    rest["filter"].as_object_mut().unwrap().remove("plantNoise");
    want["filter"].as_object_mut().unwrap().remove("plantNoise");
    assert_eq!(rest, want, "every other field kept");
    // The file still runs, with the value chosen.
    let o = mbkf(&["run", path.to_str().unwrap(), "--json"], None);
    assert!(o.status.success(), "{}", text(&o).1);
}

#[test]
fn bad_inputs_are_clear_errors() {
    let fails = |args: &[&str], input: Option<&str>, needle: &str| {
        let o = mbkf(args, input);
        let (_, err) = text(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
    };
    let path = write("b.json", &scenario());
    let p = path.to_str().unwrap();
    fails(
        &["tune", p, "--method", "UKF"],
        None,
        "--method: UKF is not a method of the scenario (errorEKF, DEKF)",
    );
    fails(
        &["tune", p, "--method", "XKF"],
        None,
        "--method: unknown method \"XKF\"",
    );
    fails(
        &["tune", "-", "--write"],
        Some("{}"),
        "--write: the scenario comes from standard input",
    );
    fails(
        &["tune", p, "--mechanism", "four-bar"],
        None,
        "cannot be used with",
    );
    let mut bad = scenario();
    bad["filter"]["plantNoise"] = json!({"UKF": 1.0});
    let bad = write("bad.json", &bad);
    fails(
        &["tune", bad.to_str().unwrap()],
        None,
        "filter.plantNoise.UKF: UKF is not a method of the scenario",
    );
    // The old form still asks for its method.
    fails(&["tune", "--mechanism", "four-bar"], None, "--method");
}

#[test]
fn tune_on_recorded_readings_by_the_likelihood() {
    let path = write("r.json", &scenario());
    let csv = temp("r.csv");
    let o = mbkf(
        &[
            "run",
            path.to_str().unwrap(),
            "--readings-out",
            csv.to_str().unwrap(),
        ],
        None,
    );
    assert!(o.status.success(), "{}", text(&o).1);
    let o = mbkf(
        &[
            "tune",
            path.to_str().unwrap(),
            "--readings",
            csv.to_str().unwrap(),
            "--json",
        ],
        None,
    );
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["score"], "nll");
    assert!(v["methods"][0]["judged"].as_array().unwrap().is_empty());
    // A file without the scenario's sensor column.
    let header_only = temp("h.csv");
    std::fs::write(&header_only, "t,gt.rod.position\n0.005,0.1\n").unwrap();
    let o = mbkf(
        &[
            "tune",
            path.to_str().unwrap(),
            "--readings",
            header_only.to_str().unwrap(),
        ],
        None,
    );
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("--readings"), "{err}");
}
