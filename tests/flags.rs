//! The lost-track and inconsistent flags of a run and where they show
//! (docs/ALGORITHMS.md, "Lost track"): the four-bar with its
//! accelerometers alone loses DEKF (its crank spins in the estimate) and
//! not errorEKF, over several seeds; `mbkf compare` leaves the lost seeds
//! out of the row's figures; `mbkf run` prints the flag and its reason;
//! every method gives a NEES and a NIS.

use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::observers::Method;
use mbkf::study::compare::{run_compare_scenario, CompareRun, ObserverComparison};
use serde_json::Value;
use std::process::Command;
use std::sync::OnceLock;

const ACCELEROMETERS: &str = r#"{"mechanism": "four-bar", "sensors": "accelerometers",
    "duration": 20, "warmup": 5, "methods": ["errorEKF", "DEKF"]"#;

fn accelerometers(seed: u32) -> Scenario {
    Scenario::from_json(&format!("{ACCELEROMETERS}, \"seed\": {seed}}}")).unwrap()
}

/// The accelerometer runs of seeds 1-3, made once for the tests that read
/// them.
fn accelerometer_runs() -> &'static [CompareRun] {
    static RUNS: OnceLock<Vec<CompareRun>> = OnceLock::new();
    RUNS.get_or_init(|| {
        (1..=3)
            .map(|seed| {
                run_compare_scenario(&accelerometers(seed), &mut NativeClock::default()).unwrap()
            })
            .collect()
    })
}

#[test]
fn dekf_loses_track_on_every_seed_and_error_ekf_on_none() {
    let runs = accelerometer_runs();
    for r in runs {
        let [ekf, dekf] = [0, 1].map(|i| r.results[i].as_ref().unwrap());
        assert!(
            ekf.flags.lost_track.is_none(),
            "errorEKF, seed {}: {:?}",
            r.scenario.seed,
            ekf.flags
        );
        let lost = dekf.flags.lost_track.as_ref().unwrap_or_else(|| {
            panic!(
                "DEKF, seed {}: not flagged ({:?})",
                r.scenario.seed, dekf.consistency
            )
        });
        assert_eq!(lost.dof, r.dofs[0]);
        assert!(
            lost.time >= 10.0 && lost.reason.contains(&lost.dof),
            "{lost:?}"
        );
        // A lost filter's covariance does not cover its errors either.
        assert!(dekf.flags.inconsistent.is_some(), "{:?}", dekf.consistency);
    }
    // The comparison: DEKF's seeds are left out of its figures, listed.
    let study = ObserverComparison::from_runs(runs);
    let dekf = study
        .row("four-bar", "accelerometers", Method::Dekf)
        .unwrap();
    assert!(
        dekf.seeds.is_empty() && dekf.lost_track.len() == 3,
        "{dekf:?}"
    );
    assert!(dekf
        .rmse
        .level(mbkf::experiment::levels::Level::Position)
        .unwrap()[0]
        .mean
        .is_nan());
    let ekf = study
        .row("four-bar", "accelerometers", Method::ERROR_EKF)
        .unwrap();
    assert_eq!((ekf.seeds.len(), ekf.lost_track.len()), (3, 0));
    let md = mbkf::study::markdown::compare_markdown(&study);
    assert!(
        md.contains("DEKF (lost track: seed 1, 2, 3)") && md.contains("## Lost track"),
        "{md}"
    );
}

/// `mbkf run`'s table marks DEKF and gives its reason; its `--json` is the
/// run's summaries as serialized here (seed 1's, shared with the test
/// above): the flag's fields, none for errorEKF, and the NIS band.
#[test]
fn mbkf_run_prints_the_flag_and_its_reason() {
    let out = Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args([
            "run",
            "--mechanism",
            "four-bar",
            "--sensors",
            "accelerometers",
        ])
        .args([
            "--method",
            "errorEKF,DEKF",
            "--duration",
            "20",
            "--warmup",
            "5",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("| DEKF (lost track) |"), "{text}");
    assert!(text.contains("- DEKF lost track: "), "{text}");
    assert!(!text.contains("errorEKF lost track"), "{text}");
    let seed_1 = &accelerometer_runs()[0];
    let methods: Vec<Value> = seed_1
        .results
        .iter()
        .map(|r| serde_json::to_value(r.as_ref().unwrap()).unwrap())
        .collect();
    assert!(methods[0]["flags"].get("lostTrack").is_none());
    let lost = &methods[1]["flags"]["lostTrack"];
    assert!(lost["dof"].is_string() && lost["time"].is_number() && lost["reason"].is_string());
    let nis = &methods[0]["consistency"]["nis"];
    assert!(nis["lower"].as_f64().unwrap() < nis["upper"].as_f64().unwrap());
}

/// Every method gives a NEES (the truth is known) and a NIS (it corrects)
/// with finite bands; a short run of the four-bar with its encoder.
#[test]
fn every_method_gives_a_nees_and_a_nis() {
    let methods: Vec<String> = Method::all().map(|m| format!("\"{}\"", m.name())).collect();
    let sc = Scenario::from_json(&format!(
        r#"{{"mechanism": "four-bar", "sensors": "encoder", "duration": 3, "warmup": 1,
            "methods": [{}]}}"#,
        methods.join(",")
    ))
    .unwrap();
    let r = run(&sc, 1000, &mut NativeClock::default()).unwrap();
    assert!(r.failures.is_empty(), "{:?}", r.failures);
    for m in &r.methods {
        let c = &m.consistency;
        let (nees, nis) = (c.nees.as_ref(), c.nis.as_ref());
        let name = m.method.name();
        let nees = nees.unwrap_or_else(|| panic!("{name}: no NEES"));
        let nis = nis.unwrap_or_else(|| panic!("{name}: no NIS"));
        assert!(
            nees.average.is_finite() && nees.lower < nees.upper,
            "{name}: {nees:?}"
        );
        assert_eq!(nis.dimension, 1.0, "{name}: one encoder reading a step");
        // t = 1 s to 3 s at 5 ms, both ends counted: 401 steps, each with
        // a reading.
        assert_eq!((nees.samples, nis.samples), (401, 401), "{name}");
        let blocks = if m.method.spec().estimates_force {
            3.0
        } else {
            2.0
        };
        assert_eq!(nees.dimension, blocks, "{name}: the DOF blocks it has");
    }
}
