//! The field flags (flags.rs): every flag is declared as setting a field or
//! not, and every field flag's bad value is reported under the flag.

use super::failure::Failure;
use super::flags::Given;
use super::{paper, run, simulate, sweep, Cli, Command};
use clap::{CommandFactory, Parser};
use mbkf::experiment::checked::CheckedScenario;
use mbkf::filter::ShapingRule;
use mbkf::model::linkage::presets;
use mbkf::observers::Method;

/// Flags that set no scenario field: outputs, files, the seeds list,
/// clap's own.
const NOT_FIELDS: &[&str] = &[
    "--json",
    "--history",
    "--print-default-scenario",
    "--readings-out",
    "--readings",
    "--seeds",
    "--grid",
    // tune: which field the grid is of (filter.readingTime instead of filter.plantNoise).
    "--reading-time",
    // tune SCENARIO.json: merges the patch into the file.
    "--write",
    "--format",
    // robust-eval: prints a set and exits.
    "--print-set",
    // run, observe: a switch that turns `smooth` on (no value to be bad).
    "--smooth",
    // observe: readings as they come (a mode, no field).
    "--follow",
    "--model",
    "--help",
    "--version",
];

/// The arguments every parse of a command needs.
fn base(command: &str) -> Vec<&'static str> {
    match command {
        "simulate" => vec!["mbkf", "simulate", "--duration", "1"],
        "sweep" => vec![
            "mbkf",
            "sweep",
            "--mechanism",
            "four-bar",
            "--sensors",
            "encoder",
        ],
        "run" => vec!["mbkf", "run"],
        "paper" => vec!["mbkf", "paper"],
        other => panic!("no arguments for {other}"),
    }
}

/// A bad value of every field flag of every command.
const BAD: &[(&str, &str, &str)] = &[
    ("simulate", "--duration", "0"),
    ("simulate", "--dt", "0"),
    ("simulate", "--mechanism", "six-bar"),
    ("simulate", "--linkage", "/nonexistent/linkage.json"),
    ("run", "--mechanism", "six-bar"),
    ("run", "--sensors", "sonar"),
    ("run", "--method", "EKF"),
    ("run", "--duration", "-3"),
    ("run", "--warmup", "-1"),
    ("run", "--dt", "0"),
    ("run", "--ml-window", "1"),
    ("run", "--sh-window", "1"),
    // Every u32 is a seed: only clap can refuse one.
    ("run", "--seed", "minus-one"),
    ("paper", "--duration", "0"),
    ("paper", "--warmup", "-1"),
    ("paper", "--method", "EKF"),
    ("paper", "--shaping-rule", "best"),
    ("sweep", "--mechanism", "six-bar"),
    ("sweep", "--sensors", "sonar"),
    ("sweep", "--duration", "0"),
    ("sweep", "--warmup", "-1"),
    ("sweep", "--shaping-rule", "paper,robust"),
];

fn message(f: Failure) -> String {
    match f {
        Failure::Input(m) => m,
        Failure::Numerical(m) => panic!("not an input error: {m}"),
        Failure::Closed => panic!("not an input error: closed"),
    }
}

/// The scenarios of `args` with the command's field flags, validated as the
/// command validates them before running; `Err`: the message.
fn check(args: &[&str]) -> (Given, Result<(), String>) {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => return (Given::default(), Err(e.to_string())),
    };
    let built = match &cli.command {
        Command::Simulate(a) => simulate::scenario(a).map(|(sc, g)| (vec![sc], g)),
        Command::Run(a) => run::scenario(a).map(|(sc, g)| (vec![sc], g)),
        Command::Paper(a) => paper::scenarios(a),
        Command::Sweep(a) => sweep::scenario(a).map(|(sc, g)| (vec![sc], g)),
        _ => panic!("not a command with field flags: {args:?}"),
    };
    let (scenarios, given) = match built {
        Ok(b) => b,
        Err(f) => return (Given::default(), Err(message(f))),
    };
    let simulate = matches!(cli.command, Command::Simulate(_));
    for sc in &scenarios {
        if let Err(e) = CheckedScenario::new(sc) {
            let e = if simulate { given.only_flagged(e) } else { e };
            let m = message(given.failure(e));
            return (given, Err(m));
        }
    }
    (given, Ok(()))
}

fn rows(command: &str) -> Vec<(&'static str, &'static str)> {
    let (given, result) = check(&base(command));
    assert_eq!(result, Ok(()), "{command} without flags is valid");
    given.rows().collect()
}

#[test]
fn clap_accepts_the_definitions() {
    Cli::command().debug_assert();
}

/// A new flag is either a row of a field table or listed in NOT_FIELDS.
#[test]
fn every_flag_sets_a_declared_field_or_none() {
    for sub in Cli::command().get_subcommands() {
        let name = sub.get_name();
        let fields = match name {
            "simulate" | "run" | "paper" | "sweep" => rows(name),
            // Lists of presets, sets and methods, and the timing flags of
            // flags.rs TIMING.
            "compare" | "tune" => [
                "--mechanism",
                "--sensors",
                "--method",
                "--duration",
                "--warmup",
            ]
            .map(|f| (f, ""))
            .to_vec(),
            // Lists of presets and sets, the range of seeds, the timing flags.
            "robust-eval" => ["--mechanism", "--sets", "--range", "--duration", "--warmup"]
                .map(|f| (f, ""))
                .to_vec(),
            _ => Vec::new(),
        };
        for arg in sub.get_arguments() {
            let Some(long) = arg.get_long() else {
                continue;
            };
            let flag = format!("--{long}");
            let declared = fields.iter().any(|(f, _)| *f == flag);
            assert!(
                declared || NOT_FIELDS.contains(&flag.as_str()),
                "{name} {flag}: declare its field (flags.rs FieldFlag) or list it in NOT_FIELDS"
            );
            assert!(
                !(declared && NOT_FIELDS.contains(&flag.as_str())),
                "{name} {flag}: both"
            );
        }
    }
}

/// Every field flag's bad value is reported under the flag: by the tool's
/// own parse of the value, by clap, or by the scenario's validation, which
/// adds the field (`--dt (dt): ...`).
#[test]
fn every_field_flag_reports_its_bad_value_under_its_name() {
    for command in ["simulate", "run", "paper", "sweep"] {
        for (flag, field) in rows(command) {
            let Some(&(_, _, bad)) = BAD.iter().find(|b| b.0 == command && b.1 == flag) else {
                panic!("{command} {flag}: add a bad value to BAD");
            };
            let mut args = base(command);
            args.extend([flag, bad]);
            let (_, result) = check(&args);
            let Err(m) = result else {
                panic!("{args:?} is accepted");
            };
            let by_validation = m.contains(&format!("{flag} ({field}"));
            let by_parse = m.starts_with(&format!("{flag}:"))
                || m.starts_with(&format!("{flag} "))
                || m.contains(&format!("'{flag} <"));
            assert!(by_validation || by_parse, "{args:?}: {m}");
        }
    }
}

#[test]
fn a_bad_flag_says_which_and_why() {
    let (_, r) = check(&["mbkf", "run", "--dt", "0"]);
    assert_eq!(
        r,
        Err("--dt (dt): must be in (0, 0.05] s (got 0)".to_string())
    );
    // A default warm-up follows a shorter duration (min(20 s, duration /
    // 5): `scenario::default_warmup`), so a 10 s study is accepted; a
    // warm-up given for a longer run does not fit, and the message points
    // to the flag that sets it.
    let (_, r) = check(&["mbkf", "paper", "--duration", "10"]);
    assert_eq!(r, Ok(()));
    let (_, r) = check(&["mbkf", "paper", "--duration", "10", "--warmup", "12"]);
    let m = r.unwrap_err();
    assert!(m.starts_with("--warmup (warmup): "), "{m}");
    let (_, r) = check(&["mbkf", "run", "--duration", "10", "--warmup", "12"]);
    let m = r.unwrap_err();
    assert!(m.starts_with("--warmup (warmup): "), "{m}");
    // Inside a flag's value: the field's path within it.
    let path = std::env::temp_dir().join(format!("mbkf-cli-unit-{}.json", std::process::id()));
    let mut d = serde_json::to_value(presets::four_bar()).unwrap();
    d["bars"][0]["mass"] = (-2.0).into();
    std::fs::write(&path, d.to_string()).unwrap();
    let p = path.to_str().unwrap();
    let (_, r) = check(&["mbkf", "simulate", "--duration", "1", "--linkage", p]);
    let m = r.unwrap_err();
    assert!(m.starts_with("--linkage: bars[0].mass: "), "{m}");
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_scenario_file_error_names_the_field() {
    let path = std::env::temp_dir().join(format!(
        "mbkf-cli-unit-{}.scenario.json",
        std::process::id()
    ));
    std::fs::write(&path, r#"{"duration": 10, "warmup": 12}"#).unwrap();
    let p = path.to_str().unwrap();
    let (_, r) = check(&["mbkf", "run", p]);
    let m = r.unwrap_err();
    assert!(
        m.starts_with("warmup: "),
        "no flag given, no flag named: {m}"
    );
    let (_, r) = check(&["mbkf", "run", p, "--seed", "3"]);
    let m = r.unwrap_err();
    assert!(m.starts_with("warmup (set it with --warmup): "), "{m}");
    let (_, r) = check(&["mbkf", "run", p, "--warmup", "2"]);
    assert_eq!(r, Ok(()));
    std::fs::remove_file(&path).ok();
}

/// Every `--method` and `--shaping-rule` help names every method and rule
/// of their tables (the text is written by hand: a new row must be added).
#[test]
fn the_method_and_rule_helps_name_every_row() {
    let cmd = Cli::command();
    let mut seen = 0;
    for c in cmd.get_subcommands() {
        for a in c.get_arguments() {
            let help = a.get_help().map(ToString::to_string).unwrap_or_default();
            let names: Vec<&str> = match a.get_long() {
                Some("method") => Method::all().map(Method::name).collect(),
                Some("shaping-rule") => ShapingRule::all().map(ShapingRule::name).collect(),
                _ => continue,
            };
            seen += 1;
            for n in names {
                assert!(
                    help.contains(n),
                    "{} --{}: {n}",
                    c.get_name(),
                    a.get_long().unwrap()
                );
            }
        }
    }
    assert!(seen >= 4, "{seen} helps checked");
}
