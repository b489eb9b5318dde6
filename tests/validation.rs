//! Input validation and its messages: the failures the fuzz campaigns
//! (`tests/fuzz.rs`) found, one test each (docs/RELIABILITY.md, "Failures
//! found and fixed"). Each pins what the input path now says: a parse
//! error, a problem at its field path, or a run of a valid scenario.

use mbkf::error::Error;
use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use serde_json::{json, Value};

#[path = "common/results.rs"]
mod results;
use results::check_result;

fn invalid_paths(text: &str) -> Vec<String> {
    match Setup::new(&Scenario::from_json(text).unwrap()) {
        Err(Error::Invalid(list)) => list.into_iter().map(|f| format!("{f}")).collect(),
        Err(other) => panic!("not a validation error: {other}"),
        Ok(_) => panic!("{text} was accepted"),
    }
}

#[test]
fn text_after_the_scenario_is_an_error() {
    for text in [
        r#"{"dt": 0.01} x"#,
        r#"{"dt": 0.01}}"#,
        r#"{"warmup": 0}.5}"#,
    ] {
        let e = Scenario::from_json(text).unwrap_err();
        assert!(
            matches!(&e, Error::Parse(m) if m.contains("trailing")),
            "{text}: {e}"
        );
    }
    assert!(Scenario::from_json("  {\"dt\": 0.01}\n ").is_ok());
}

#[test]
fn lists_are_not_objects() {
    for (text, path) in [
        ("[]", "JSON object"),
        (r#"[""]"#, "JSON object"),
        (r#"{"filter": [0.1, 0.2]}"#, "filter:"),
        (
            r#"{"modelErrors": {"bars": [["crank", 2, 1]]}}"#,
            "modelErrors.bars[0]:",
        ),
        (
            r#"{"mechanism": {"points": [["A", 0, 0, true]], "bars": [], "dofs": []}}"#,
            "mechanism.points[0]:",
        ),
    ] {
        let e = Scenario::from_json(text).unwrap_err();
        assert!(
            matches!(&e, Error::Parse(m) if m.contains(path)),
            "{text}: {e}"
        );
    }
}

#[test]
fn scenario_paths_have_no_leading_dot() {
    let e = invalid_paths(
        r#"{"sensors": [{"kind": "gyroscope", "bar": "cuopler"}], "mechanism": "four-bar"}"#,
    );
    assert_eq!(
        e,
        ["sensors[0].bar: no bar named \"cuopler\"; bars are crank, coupler, rocker"]
    );
    let e = invalid_paths(r#"{"mechanism": "six-bar"}"#);
    assert_eq!(
        e,
        ["mechanism: unknown mechanism \"six-bar\"; presets are four-bar, five-bar, pendulum, crank-rocker, heavy-five-bar, disc-crank-four-bar, watt-six-bar, slider-crank, offset-slider-crank, inverted-slider-crank"],
        "no plant-noise complaint either"
    );
}

#[test]
fn accelerometers_stay_on_a_shortened_model_bar() {
    let text = r#"{"sensors": "accelerometers", "duration": 0.5, "warmup": 0.1, "filter": {"mlWindow": 20, "shWindow": 20},
        "modelErrors": {"bars": [{"bar": "crank", "lengthScale": 0.9}]}}"#;
    let s = Scenario::from_json(text).unwrap();
    Setup::new(&s).expect("the model's sensors sit where they are on the real bars");
    check_result(&run(&s, 100, &mut NativeClock::default()).unwrap()).unwrap();
}

#[test]
fn the_four_bar_model_assembles_below_the_y_form_switch() {
    // The model's crank at pi/3 - 0.3 rad: from the preset's guess (crank
    // tip at (0, 2)) the Jacobian was singular for every angle < 0.775 rad.
    for e in [-0.3, -0.6, -1.0] {
        let text = json!({"duration": 0.5, "warmup": 0.1, "filter": {"mlWindow": 20, "shWindow": 20}, "modelErrors": {"initialAngle": e}});
        let r = run(
            &Scenario::from_json(&text.to_string()).unwrap(),
            100,
            &mut NativeClock::default(),
        );
        check_result(&r.unwrap_or_else(|err| panic!("initialAngle {e}: {err}"))).unwrap();
    }
}

#[test]
fn a_warmup_that_leaves_no_step_is_invalid() {
    // 10 steps (0.104 s rounds to 10 of 0.01 s), warm-up at step 11: the
    // statistics loop of run_method subtracted past zero (a panic with
    // overflow checks, empty statistics without).
    let e = invalid_paths(
        r#"{"dt": 0.01, "duration": 0.104, "warmup": 0.102, "filter": {"mlWindow": 5, "shWindow": 5}}"#,
    );
    assert!(
        e.len() == 1 && e[0].starts_with("warmup: leaves no step"),
        "{e:?}"
    );
    let ok = Scenario::from_json(r#"{"dt": 0.01, "duration": 0.104, "warmup": 0.1, "filter": {"mlWindow": 5, "shWindow": 5}}"#).unwrap();
    check_result(&run(&ok, 100, &mut NativeClock::default()).unwrap()).unwrap();
}

#[test]
fn a_reading_interval_longer_than_the_run_is_invalid() {
    let e = invalid_paths(
        r#"{"duration": 1, "warmup": 0, "sampleEvery": 1000, "filter": {"mlWindow": 2, "shWindow": 2}}"#,
    );
    assert!(
        e.iter()
            .any(|m| m.starts_with("sampleEvery: must not exceed the number of steps (200)")),
        "{e:?}"
    );
}

#[test]
fn huge_inputs_are_rejected_at_once() {
    let points: Vec<Value> = (0..100_000)
        .map(|i| json!({"name": format!("p{i}"), "x": 0, "y": i}))
        .collect();
    let text = json!({"mechanism": {"points": points, "bars": [], "dofs": []}, "filter": {"plantNoise": 1}}).to_string();
    assert!(invalid_paths(&text)
        .contains(&"mechanism.points: at most 64 are supported (got 100000)".to_string()));
    let sensors: Vec<Value> = (0..100_000)
        .map(|_| json!({"kind": "encoder", "dof": 0}))
        .collect();
    let text = json!({ "sensors": sensors }).to_string();
    assert_eq!(
        invalid_paths(&text),
        ["sensors: at most 64 sensors are supported (got 100000)"]
    );
    let methods: Vec<&str> = vec!["errorEKF"; 100_000];
    let text = json!({ "methods": methods }).to_string();
    assert_eq!(invalid_paths(&text).len(), 1);
}

#[test]
fn model_errors_are_blamed_on_their_field() {
    let e = invalid_paths(r#"{"modelErrors": {"bars": [{"bar": "rocker", "massScale": 1e-9}]}}"#);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(
        e[0].starts_with("modelErrors.bars[0].massScale: makes the model's bars[2].mass invalid"),
        "{e:?}"
    );
    let e = invalid_paths(r#"{"modelErrors": {"gravity": -995}}"#);
    assert!(
        e.len() == 1
            && e[0].starts_with("modelErrors.gravity: makes the model's gravity[1] invalid"),
        "{e:?}"
    );
    let e = invalid_paths(
        r#"{"modelErrors": {"bars": [{"bar": "crank"}, {"bar": "crank", "massScale": 2}]}}"#,
    );
    assert_eq!(
        e,
        ["modelErrors.bars[1].bar: bar \"crank\" is listed twice"]
    );
}

#[test]
fn runs_that_would_exhaust_memory_are_invalid() {
    let sensors: Vec<Value> = (0..64)
        .map(|i| json!({"kind": "encoder", "dof": i % 2}))
        .collect();
    let text = json!({"mechanism": "five-bar", "sensors": sensors, "duration": 7200}).to_string();
    let e = invalid_paths(&text);
    assert!(
        e.len() == 1 && e[0].starts_with("duration: the run would hold about 4"),
        "{e:?}"
    );
    // The paper's presets at the longest run fit.
    for text in [
        r#"{"mechanism": "five-bar", "sensors": "accelerometers", "duration": 7200}"#,
        r#"{"duration": 7200}"#,
    ] {
        let setup = Setup::new(&Scenario::from_json(text).unwrap()).unwrap();
        assert!(
            setup.memory_estimate(mbkf::experiment::run::MAX_HISTORY_POINTS)
                < mbkf::experiment::simulation::MAX_RUN_BYTES,
            "{text}"
        );
    }
}

#[test]
fn huge_numbers_are_shown_short() {
    let e = invalid_paths(r#"{"modelErrors": {"torque": 1e308}}"#);
    assert_eq!(
        e,
        ["modelErrors.torque: must be between -1000000 and 1000000 (got 1e308)"]
    );
}
