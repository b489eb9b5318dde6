//! The units of a slider DOF in everything the CLI prints (docs/CLI.md,
//! "Units"): the real binary on the offset slider-crank, whose DOF is the
//! piston's displacement, says m, m/s, m/s², N (and m²/s⁴ for a plant
//! noise) and never rad or N m; the four-bar still says rad; a linkage
//! with both kinds gives each DOF's units beside its name.

use serde_json::Value;
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

const SHORT: [&str; 4] = ["--duration", "10", "--warmup", "2"];

fn mbkf(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Written from a thread: `--follow` prints while it reads, and a full
    // pipe each way would wait forever.
    let mut input = child.stdin.take().unwrap();
    let text = stdin.unwrap_or("").to_string();
    let writer = std::thread::spawn(move || input.write_all(text.as_bytes()).unwrap());
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    assert!(
        out.status.success(),
        "mbkf {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Standard output and standard error as one text.
fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The angle units in `text`: every word `rad`, `rad/s`, `rad²/s⁴`, ...
/// and every `N m`.
fn angle_units(text: &str) -> Vec<String> {
    let words: Vec<&str> = text
        .split(|c: char| !(c.is_alphanumeric() || "/^²³⁴".contains(c)))
        .filter(|w| !w.is_empty())
        .collect();
    let mut found: Vec<String> = words
        .iter()
        .filter(|w| **w == "rad" || w.starts_with("rad/") || w.starts_with("rad²"))
        .map(|w| w.to_string())
        .collect();
    found.extend(
        words
            .windows(2)
            .filter(|p| p == &["N", "m"])
            .map(|_| "N m".to_string()),
    );
    found
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("mbkf-slider-units-{}-{name}", std::process::id()))
}

/// The default scenario on `mechanism`, short, with two methods.
fn scenario(mechanism: Value) -> String {
    let out = mbkf(&["run", "--print-default-scenario"], None);
    let mut sc: Value = serde_json::from_slice(&out.stdout).unwrap();
    sc["mechanism"] = mechanism;
    sc["duration"] = 10.into();
    sc["warmup"] = 2.into();
    sc["methods"] = serde_json::json!(["errorEKF", "DEKF"]);
    sc.to_string()
}

/// Every output of every subcommand that takes a mechanism, on `mechanism`
/// (a preset's name), named by its command.
fn every_output(mechanism: &str) -> Vec<(String, String)> {
    let m = ["--mechanism", mechanism];
    let sc = scenario(mechanism.into());
    let sc_path = temp(&format!("{mechanism}.json"));
    std::fs::write(&sc_path, &sc).unwrap();
    let readings = temp(&format!("{mechanism}-readings.csv"));
    let history = temp(&format!("{mechanism}-history.csv"));
    let run = |extra: &[&str]| {
        let mut args = vec!["run"];
        args.extend(m);
        args.extend(SHORT);
        args.extend(extra);
        text(&mbkf(&args, None))
    };
    let mut out = vec![
        ("run".into(), run(&["--method", "all", "--smooth"])),
        ("run --json".into(), run(&["--json"])),
    ];
    run(&[
        "--history",
        history.to_str().unwrap(),
        "--readings-out",
        readings.to_str().unwrap(),
    ]);
    let header = |p: &PathBuf| {
        let t = std::fs::read_to_string(p).unwrap();
        t.lines().next().unwrap_or_default().to_string()
    };
    out.push(("--history header".into(), header(&history)));
    out.push(("--readings-out header".into(), header(&readings)));
    let recorded = std::fs::read_to_string(&readings).unwrap();
    let (sc_arg, r_arg) = (sc_path.to_str().unwrap(), readings.to_str().unwrap());
    out.push((
        "observe".into(),
        text(&mbkf(&["observe", sc_arg, "--readings", r_arg], None)),
    ));
    out.push((
        "observe --follow".into(),
        text(&mbkf(
            &["observe", sc_arg, "--readings", "-", "--follow"],
            Some(&recorded),
        )),
    ));
    for method in ["errorEKF", "DEKF"] {
        let mut args = vec!["tune", "--method", method, "--grid", "1e-3,1e-2"];
        args.extend(m);
        args.extend(SHORT);
        out.push((format!("tune {method}"), text(&mbkf(&args, None))));
        args.push("--json");
        out.push((format!("tune {method} --json"), text(&mbkf(&args, None))));
    }
    out.push((
        "tune SCENARIO".into(),
        text(&mbkf(&["tune", sc_arg, "--method", "DEKF"], None)),
    ));
    for seeds in ["1", "2"] {
        let mut args = vec!["sweep", "--sensors", "encoder", "--seeds", seeds];
        args.extend(m);
        args.extend(SHORT);
        out.push((format!("sweep --seeds {seeds}"), text(&mbkf(&args, None))));
    }
    let mut args = vec![
        "compare",
        "--sensors",
        "encoder",
        "--method",
        "errorEKF,DEKF",
    ];
    args.extend(m);
    args.extend(SHORT);
    out.push(("compare".into(), text(&mbkf(&args, None))));
    args.push("--json");
    out.push(("compare --json".into(), text(&mbkf(&args, None))));
    let mut args = vec!["simulate", "--duration", "0.1"];
    args.extend(m);
    out.push(("simulate".into(), text(&mbkf(&args, None))));
    for p in [sc_path, readings, history] {
        let _ = std::fs::remove_file(p);
    }
    out
}

fn find<'a>(outputs: &'a [(String, String)], command: &str) -> &'a str {
    &outputs.iter().find(|(c, _)| c == command).unwrap().1
}

#[test]
fn a_slider_dof_is_never_labelled_in_rad() {
    let outputs = every_output("offset-slider-crank");
    for (command, out) in &outputs {
        let wrong = angle_units(out);
        assert!(wrong.is_empty(), "{command}: {wrong:?} in\n{out}");
    }
    let has = |command: &str, wanted: &str| {
        let out = find(&outputs, command);
        assert!(out.contains(wanted), "{command}: no {wanted:?} in\n{out}");
    };
    has(
        "run",
        "| position (m) | velocity (m/s) | acceleration (m/s²) | force (N) |",
    );
    has("run", "| piston |");
    has("run", "Smoothed RMSE");
    has("run", "piston: velocity weakly observed");
    has("observe", "position (m)");
    has("observe --follow", "] m, velocity [");
    has(
        "tune errorEKF",
        "| plant noise (m²/s⁴) | score | position (m) |",
    );
    has("tune errorEKF --json", r#""unit": "m²/s⁴""#);
    has("tune DEKF --json", r#""unit": "m²/s³""#);
    has("tune SCENARIO", "Plant noise (m²/s³)");
    has("sweep --seeds 1", "RMSE of force of piston (N)");
    has("sweep --seeds 2", "RMSE of velocity of piston (m/s)");
    has("compare", "| force (N) |");
    // The JSON on standard output, before the summary on standard error.
    let json = |command: &str| -> Value {
        let mut values = serde_json::Deserializer::from_str(find(&outputs, command)).into_iter();
        values.next().unwrap().unwrap()
    };
    let slider = serde_json::json!(["slider"]);
    assert_eq!(json("run --json")["labels"]["dofKinds"], slider);
    assert_eq!(json("compare --json")["rows"][0]["dofKinds"], slider);
    has("simulate", "t,s1,sdot1,sddot1,");
}

#[test]
fn the_four_bar_still_says_rad() {
    let outputs = every_output("four-bar");
    let has = |command: &str, wanted: &str| {
        let out = find(&outputs, command);
        assert!(out.contains(wanted), "{command}: no {wanted:?} in\n{out}");
    };
    has(
        "run",
        "| position (rad) | velocity (rad/s) | acceleration (rad/s²) | force (N m) |",
    );
    has("run", "| errorEKF        | crank |");
    has("observe --follow", "] rad, velocity [");
    has(
        "tune errorEKF",
        "| plant noise (rad²/s⁴) | score | position (rad) |",
    );
    has("tune DEKF --json", r#""unit": "rad²/s³""#);
    has("tune SCENARIO", "Plant noise (rad²/s³)");
    has("sweep --seeds 1", "RMSE of force of crank (N m)");
    has("compare", "| position (rad) |");
    has("simulate", "t,theta1,omega1,alpha1,");
    for command in ["run --json", "compare --json"] {
        let out = find(&outputs, command);
        assert!(!out.contains("dofKinds"), "{command}: {out}");
    }
}

/// A pendulum and a block on a guide: the tables' level headers lose their
/// units, each DOF's cell has its own.
#[test]
fn both_kinds_give_each_dofs_units_beside_it() {
    let mechanism = serde_json::json!({
        "name": "pendulum-and-block",
        "points": [
            {"name": "O", "x": 0, "y": 0, "fixed": true},
            {"name": "A", "x": 1, "y": 0},
            {"name": "P", "x": 3, "y": 0},
            {"name": "Q", "x": 4, "y": 0}
        ],
        "bars": [
            {"name": "pendulum", "from": "O", "to": "A", "mass": 1},
            {"name": "block", "from": "P", "to": "Q", "mass": 2}
        ],
        "sliders": [
            {"name": "p", "point": "P", "through": [0, 0], "direction": [1, 0]},
            {"name": "q", "point": "Q", "through": [0, 0], "direction": [1, 0]}
        ],
        "dofs": [
            {"bar": "pendulum", "angle": 0.0},
            {"slider": "p", "position": 3.0, "velocity": 1.0, "damping": 0.5}
        ]
    });
    let mut sc: Value = serde_json::from_str(&scenario(mechanism)).unwrap();
    sc["sensors"] = serde_json::json!([
        {"kind": "encoder", "dof": 0},
        {"kind": "encoder", "dof": 1}
    ]);
    sc["filter"]["plantNoise"] = 1e-2.into();
    let run = text(&mbkf(&["run", "-"], Some(&sc.to_string())));
    for wanted in [
        "| method   | DOF                                | position | velocity | acceleration | force |",
        "| errorEKF | pendulum (rad, rad/s, rad/s², N m) |",
        "| errorEKF | p (m, m/s, m/s², N)                |",
    ] {
        assert!(run.contains(wanted), "no {wanted:?} in\n{run}");
    }
    let json: Value =
        serde_json::from_slice(&mbkf(&["run", "-", "--json"], Some(&sc.to_string())).stdout)
            .unwrap();
    assert_eq!(
        json["labels"]["dofKinds"],
        serde_json::json!(["angle", "slider"])
    );
}

/// `--sensors piston` (the slider presets' linear encoders) is taken by
/// every subcommand with `--sensors`, and refused with a clear message
/// on a linkage without sliders.
#[test]
fn the_piston_set_is_taken_by_the_flags() {
    let short = "--method errorEKF --duration 4 --warmup 1";
    let args = |line: String| -> Vec<String> { line.split(' ').map(String::from).collect() };
    let mbkf_line = |line: String| {
        let a = args(line);
        text(&mbkf(
            &a.iter().map(String::as_str).collect::<Vec<_>>(),
            None,
        ))
    };
    let run = mbkf_line(format!(
        "run --mechanism offset-slider-crank --sensors piston {short}"
    ));
    assert!(run.contains("linear encoder"), "{run}");
    let compare = mbkf_line(format!(
        "compare --mechanism slider-crank --sensors piston {short}"
    ));
    assert!(compare.contains("slider-crank, piston"), "{compare}");
    let tune = mbkf_line(format!(
        "tune --mechanism slider-crank --sensors piston --grid 0.01,0.1 {short}"
    ));
    assert!(tune.contains("piston"), "{tune}");
    let four_bar = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args(format!(
            "run --mechanism four-bar --sensors piston {short}"
        )))
        .output()
        .unwrap();
    assert!(!four_bar.status.success());
    let message = String::from_utf8_lossy(&four_bar.stderr);
    assert!(
        message.contains("piston") && message.contains("slider"),
        "{message}"
    );
}
