//! Property and fuzz tests of the whole input path: JSON text ->
//! `Scenario::from_json` -> `Setup::new` -> a short `run`, and random
//! linkages -> `Linkage::new` -> assembly -> a 1 s simulation.
//!
//! `cargo fuzz` needs a nightly toolchain, so these use proptest. The number
//! of cases comes from `PROPTEST_CASES` (each test has a default sized for a
//! run of the whole file in about 20 s in the dev profile);
//! `FUZZ_SECONDS` bounds each campaign's time; `scripts/fuzz-smoke.sh` runs
//! more cases for about a minute, and docs/RELIABILITY.md explains how to
//! run longer campaigns (`FUZZ_VERBOSE=1` prints every error met).
//!
//! The seed is pinned (`PINNED_SEED`): `cargo test` draws the same inputs
//! every run; `PROPTEST_RNG_SEED=<u64>` picks another, `=random` a fresh
//! one (longer campaigns). A failing input is appended to
//! `tests/fuzz-regressions.jsonl` (commit it) and replayed before every
//! later campaign of the same name.
//!
//! Every case runs on a watchdog thread: a panic becomes a test failure
//! that prints the input, and so does a case that takes longer than
//! `CASE_LIMIT` (a hang).

use mbkf::error::{Error, FieldError};
use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::{simulate, Setup, Trajectory};
use mbkf::model::linkage::{BarSpec, DofSpec, Kinematics, Linkage, LinkageDescription, PointSpec};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{RngSeed, TestCaseError, TestError, TestRunner};
use serde_json::{json, Map, Value};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;
use std::time::Duration;

#[path = "common/results.rs"]
mod results;
use results::{all_finite, check_result};

/// A case that takes longer than this is reported as a hang.
const CASE_LIMIT: Duration = Duration::from_secs(120);
/// Short runs are clamped to at most this many steps (and 2 s).
const SHORT_STEPS: usize = 400;

// ---------------------------------------------------------------------------
// Harness

/// `PROPTEST_CASES`, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

/// `FUZZ_SECONDS`: the time each campaign may take (it stops after the
/// case that exceeds it), for runs bounded by time.
fn time_budget() -> Option<Duration> {
    std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .map(Duration::from_secs_f64)
}

/// The seed of every campaign unless `PROPTEST_RNG_SEED` gives one (a
/// number, or `random` for a fresh seed each run, as longer campaigns
/// want): `cargo test` draws the same inputs on every run.
const PINNED_SEED: u64 = 0x6d62_6b66_2014;

fn config(default: u32) -> ProptestConfig {
    let rng_seed = match std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .as_deref()
        .map(str::trim)
    {
        None => RngSeed::Fixed(PINNED_SEED),
        Some("random") => RngSeed::Random,
        Some(v) => RngSeed::Fixed(
            v.parse()
                .unwrap_or_else(|_| panic!("PROPTEST_RNG_SEED={v}: a u64 or `random`")),
        ),
    };
    ProptestConfig {
        cases: cases(default),
        rng_seed,
        // The campaigns keep their failures themselves, as inputs
        // (`REGRESSIONS`), replayed first; the worst also became the named
        // regression tests of tests/validation.rs.
        failure_persistence: None,
        max_shrink_iters: 256,
        ..ProptestConfig::default()
    }
}

/// Inputs that failed a campaign, one JSON line each
/// (`{"campaign": name, "input": text}`), committed and replayed before
/// every campaign's random inputs; a new failure is appended.
const REGRESSIONS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fuzz-regressions.jsonl");

/// The stored failing inputs of `campaign`.
fn regressions(campaign: &str) -> Vec<String> {
    let text = std::fs::read_to_string(REGRESSIONS).unwrap_or_default();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("{REGRESSIONS}: {e}: {l}"))
        })
        .filter(|v| v["campaign"] == campaign)
        .map(|v| v["input"].as_str().expect("an input string").to_string())
        .collect()
}

/// Appends a failing input of `campaign` to [`REGRESSIONS`].
fn keep_regression(campaign: &str, input: &str) {
    use std::io::Write;
    let line = json!({ "campaign": campaign, "input": input }).to_string();
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(REGRESSIONS);
    if let Ok(mut f) = file {
        let _ = writeln!(f, "{line}");
    }
}

/// Runs `f` on a watchdog thread: a panic or a case slower than
/// `CASE_LIMIT` fails the test case with `input` in the message.
fn guarded(
    input: &str,
    f: impl FnOnce() -> Result<(), String> + Send + 'static,
) -> Result<(), TestCaseError> {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("fuzz case".into())
        .spawn(move || {
            let outcome = catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
                payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "a panic without a message".into())
            });
            let _ = tx.send(outcome);
        })
        .expect("spawn the case thread");
    match rx.recv_timeout(CASE_LIMIT) {
        Ok(Ok(Ok(()))) => Ok(()),
        Ok(Ok(Err(why))) => Err(TestCaseError::fail(format!("{why}\ninput: {input}"))),
        Ok(Err(panic)) => Err(TestCaseError::fail(format!(
            "PANIC: {panic}\ninput: {input}"
        ))),
        Err(_) => Err(TestCaseError::fail(format!(
            "no answer within {CASE_LIMIT:?} (a hang?)\ninput: {input}"
        ))),
    }
}

// ---------------------------------------------------------------------------
// Field paths

/// Every field path of a scenario, indices written `[]`.
const FIELD_PATHS: &[&str] = &[
    "dt",
    "duration",
    "warmup",
    "seed",
    "sampleEvery",
    "methods",
    "methods[]",
    "mechanism",
    "mechanism.name",
    "mechanism.gravity",
    "mechanism.gravity[]",
    "mechanism.points",
    "mechanism.points[]",
    "mechanism.points[].name",
    "mechanism.points[].x",
    "mechanism.points[].y",
    "mechanism.points[].fixed",
    "mechanism.bars",
    "mechanism.bars[]",
    "mechanism.bars[].name",
    "mechanism.bars[].from",
    "mechanism.bars[].to",
    "mechanism.bars[].mass",
    "mechanism.bars[].length",
    "mechanism.dofs",
    "mechanism.dofs[]",
    "mechanism.dofs[].bar",
    "mechanism.dofs[].angle",
    "mechanism.dofs[].velocity",
    "mechanism.dofs[].damping",
    "mechanism.dofs[].torque",
    "sensors",
    "sensors[]",
    "sensors[].kind",
    "sensors[].dof",
    "sensors[].bar",
    "sensors[].std",
    "sensors[].distance",
    "sensors[].axisAngle",
    "sensors[].offsetAcross",
    "sensors[].gravity",
    "sensors[].point",
    "sensors[].axis",
    "filter",
    "filter.plantNoise",
    "filter.initialCovariance",
    "filter.mlWindow",
    "filter.shWindow",
    "filter.initialPsi",
    "filter.shThreshold",
    "filter.shapingRule",
    "modelErrors",
    "modelErrors.gravity",
    "modelErrors.initialAngle",
    "modelErrors.initialVelocity",
    "modelErrors.damping",
    "modelErrors.torque",
    "modelErrors.bars",
    "modelErrors.bars[]",
    "modelErrors.bars[].bar",
    "modelErrors.bars[].massScale",
    "modelErrors.bars[].lengthScale",
    "modelErrors.onset",
    "modelErrors.onset.time",
    "modelErrors.onset.damping",
    "modelErrors.onset.torque",
];

#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// `a.b[2].c` -> segments; None if malformed.
fn parse_path(path: &str) -> Option<Vec<Seg>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() {
            return None;
        }
        out.push(Seg::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            out.push(Seg::Index(rest.get(1..close)?.parse().ok()?));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return None;
            }
        }
    }
    Some(out)
}

/// Whether `path` names a field of a scenario and, in `input` (the JSON the
/// scenario was read from), points inside it: every index exists, and no
/// segment goes inside a value that is not an object or array (a field left
/// out, which takes its default, is fine).
fn check_path(path: &str, input: &Value) -> Result<(), String> {
    let segs = parse_path(path).ok_or_else(|| format!("malformed field path {path:?}"))?;
    let pattern: String = segs
        .iter()
        .enumerate()
        .map(|(i, s)| match s {
            Seg::Key(k) if i == 0 => k.clone(),
            Seg::Key(k) => format!(".{k}"),
            Seg::Index(_) => "[]".into(),
        })
        .collect();
    if !FIELD_PATHS.contains(&pattern.as_str()) {
        return Err(format!("field path {path:?} names no field of a scenario"));
    }
    let mut at = Some(input);
    for s in &segs {
        let Some(v) = at else { break };
        at = match (s, v) {
            (Seg::Key(k), Value::Object(m)) => m.get(k),
            (Seg::Index(i), Value::Array(a)) => Some(a.get(*i).ok_or_else(|| {
                format!("field path {path:?}: index {i} is out of the input's list")
            })?),
            _ => {
                return Err(format!(
                    "field path {path:?} goes inside a value that has no such field ({v})"
                ))
            }
        };
    }
    Ok(())
}

/// An error is well formed: a non-empty message; for `Invalid`, at least
/// one problem, each with a non-empty message and a real field path.
fn check_error(e: &Error, input: Option<&Value>) -> Result<(), String> {
    if e.to_string().trim().is_empty() {
        return Err(format!("empty error message: {e:?}"));
    }
    match e {
        Error::Invalid(list) => {
            if list.is_empty() {
                return Err("Invalid without any problem".into());
            }
            for FieldError { path, message } in list {
                if path.is_empty() || message.trim().is_empty() {
                    return Err(format!(
                        "a problem without a path or a message: {path:?}: {message:?}"
                    ));
                }
                if let Some(v) = input {
                    check_path(path, v)?;
                }
            }
            Ok(())
        }
        Error::Numerical {
            context,
            time,
            cause,
        } => {
            if context.is_empty() || cause.is_empty() || !time.is_finite() || *time < 0.0 {
                return Err(format!("malformed numerical error {e:?}"));
            }
            Ok(())
        }
        Error::Parse(_) => Ok(()),
        Error::Cancelled => Err("cancelled without a request".into()),
    }
}

// ---------------------------------------------------------------------------
// Scenario text -> validation -> short run

/// The scenario clamped to a short run (at most 2 s and `SHORT_STEPS`
/// steps), with the warm-up, reading interval, windows and onset adjusted
/// to stay valid. A scenario that is already short is unchanged.
fn shorten(s: &Scenario) -> Scenario {
    let mut s = s.clone();
    let limit = 2.0_f64.min(SHORT_STEPS as f64 * s.dt);
    if s.duration <= limit {
        return s;
    }
    s.duration = limit;
    let steps = s.steps();
    if s.warmup >= 0.5 * s.duration {
        s.warmup = 0.25 * s.duration;
    }
    if s.sample_every > steps / 4 {
        s.sample_every = (steps / 4).max(1);
    }
    let readings = steps / s.sample_every;
    s.filter.ml_window = s.filter.ml_window.clamp(2, readings);
    s.filter.sh_window = s.filter.sh_window.clamp(2, readings);
    if let Some(o) = &mut s.model_errors.onset {
        o.time = o.time.min(0.5 * s.duration);
    }
    s
}

/// Equal trees, numbers equal to a few units in the last place.
fn nearly_equal(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => {
                x == y || (x - y).abs() <= 8.0 * f64::EPSILON * x.abs().max(y.abs())
            }
            _ => x == y,
        },
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| nearly_equal(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| nearly_equal(v, w)))
        }
        _ => a == b,
    }
}

/// What happened to one input (for the statistics printed at the end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    ParseError,
    Invalid,
    NumericalError,
    Ran,
}

/// The whole path for one JSON text; `Err` describes a broken property.
fn check_text(text: &str) -> Result<Outcome, String> {
    let scenario = match Scenario::from_json(text) {
        Ok(s) => s,
        Err(e) => {
            check_error(&e, None)?;
            return match e {
                Error::Parse(_) => Ok(Outcome::ParseError),
                other => Err(format!("from_json returned a non-parse error: {other:?}")),
            };
        }
    };
    let input: Value = serde_json::from_str(text)
        .map_err(|e| format!("serde_json rejects what Scenario accepted: {e}"))?;
    if let Err(e) = Setup::new(&scenario) {
        check_error(&e, Some(&input))?;
        if std::env::var_os("FUZZ_VERBOSE").is_some() {
            println!("invalid: {e}");
        }
        return match e {
            Error::Invalid(_) => Ok(Outcome::Invalid),
            other => Err(format!(
                "Setup::new returned a non-validation error: {other:?}"
            )),
        };
    }
    // Round trip: the scenario's own JSON reads back to the same scenario,
    // up to the last bits of its numbers (serde_json's default float parser
    // is not correctly rounded; see docs/RELIABILITY.md).
    let again = Scenario::from_json(&scenario.to_json())
        .map_err(|e| format!("to_json does not read back: {e}"))?;
    let (a, b) = (
        serde_json::to_value(&scenario).unwrap(),
        serde_json::to_value(&again).unwrap(),
    );
    if !nearly_equal(&a, &b) {
        return Err(format!(
            "to_json/from_json round trip changed the scenario:\n{again:?}"
        ));
    }
    let short = shorten(&scenario);
    Setup::new(&short)
        .map_err(|e| format!("the shortened scenario is invalid ({e}); shorten() is wrong"))?;
    match run(&short, 500, &mut NativeClock::default()) {
        Ok(r) => {
            check_result(&r).map_err(|e| format!("{e} (shortened: {})", short.to_json()))?;
            Ok(Outcome::Ran)
        }
        Err(e) => {
            check_error(&e, None)?;
            match e {
                Error::Numerical { time, .. } if time <= short.duration + 1e-9 => {
                    if std::env::var_os("FUZZ_VERBOSE").is_some() {
                        println!("numerical: {e}\n  input: {text}");
                    }
                    Ok(Outcome::NumericalError)
                }
                other => Err(format!(
                    "run failed after a valid Setup with {other:?} (shortened: {})",
                    short.to_json()
                )),
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Generators: valid scenarios

const FOUR_BAR_BARS: [&str; 3] = ["crank", "coupler", "rocker"];
const FIVE_BAR_BARS: [&str; 4] = ["left-crank", "left-coupler", "right-coupler", "right-crank"];
const FOUR_BAR_POINTS: [&str; 4] = ["A", "B", "P1", "P2"];
const FIVE_BAR_POINTS: [&str; 5] = ["A", "B", "P1", "P2", "P3"];
const SETS: [&str; 4] = ["encoder", "gyro-crank", "gyro-coupler", "accelerometers"];
const METHODS: [&str; 3] = ["errorEKF", "AerrorEKF", "AerrorEKF_SH"];

/// A sensor list on bars `bars`, points `points` and `dofs` DOFs (bars of
/// the crank first), of every sensor kind.
fn sensor_list(
    bars: Vec<String>,
    points: Vec<String>,
    dofs: usize,
) -> impl Strategy<Value = Value> {
    let n = bars.len().max(1);
    let one = (
        0..7u8,
        0..n,
        0..dofs.max(1),
        0.0..1.0f64,
        -3.2..3.2f64,
        prop::option::of(1e-4..1.0f64),
        (-0.5..0.5f64, any::<bool>(), 0..points.len().max(1)),
    );
    prop::collection::vec(one, 1..4).prop_map(move |list| {
        Value::Array(
            list.into_iter()
                .map(|(kind, bar, dof, at, angle, std, (across, flag, point))| {
                    let bar = &bars[bar % bars.len()];
                    let axis = if flag { "x" } else { "y" };
                    // The other kind of marker: at a point of a bar.
                    let marker = |kind: &str| {
                        if flag {
                            json!({"kind": kind, "point": points[point % points.len()], "axis": axis})
                        } else {
                            json!({"kind": kind, "bar": bar, "distance": at * 0.5, "offsetAcross": across, "axis": axis})
                        }
                    };
                    let mut s = match kind {
                        0 => json!({"kind": "encoder", "dof": dof}),
                        1 => json!({"kind": "gyroscope", "bar": bar}),
                        // distance: a fraction of a metre: on every bar of the presets
                        2 => json!({"kind": "accelerometer", "bar": bar, "distance": at * 0.5, "axisAngle": angle, "offsetAcross": across, "gravity": flag}),
                        3 => json!({"kind": "inclinometer", "bar": bar}),
                        4 => marker("marker"),
                        5 => marker("markerVelocity"),
                        _ => json!({"kind": "angularAccelerometer", "bar": bar}),
                    };
                    if let Some(std) = std {
                        s["std"] = json!(std);
                    }
                    s
                })
                .collect(),
        )
    })
}

/// A valid, short scenario on one of the presets.
fn preset_scenario() -> impl Strategy<Value = Value> {
    let mechanism = prop_oneof![Just(("four-bar", 1usize)), Just(("five-bar", 2usize))];
    mechanism
        .prop_flat_map(|(name, dofs)| {
            let bars: Vec<String> = if dofs == 1 {
                FOUR_BAR_BARS.iter()
            } else {
                FIVE_BAR_BARS.iter()
            }
            .map(|s| s.to_string())
            .collect();
            let points: Vec<String> = if dofs == 1 {
                FOUR_BAR_POINTS.iter()
            } else {
                FIVE_BAR_POINTS.iter()
            }
            .map(|s| s.to_string())
            .collect();
            let sensors = prop_oneof![
                prop::sample::select(SETS.to_vec()).prop_map(|s| json!(s)),
                sensor_list(bars.clone(), points, dofs),
            ];
            (
                Just(name),
                sensors,
                scenario_body(bars, vec![0.002, 0.005, 0.01, 0.02, 0.05]),
            )
        })
        .prop_map(|(name, sensors, mut body)| {
            body["mechanism"] = json!(name);
            body["sensors"] = sensors;
            body
        })
}

/// The scalar fields of a short, valid scenario on bars `bars`.
fn scenario_body(bars: Vec<String>, steps: Vec<f64>) -> impl Strategy<Value = Value> {
    let methods = prop::sample::subsequence(METHODS.to_vec(), 1..=3);
    let timing = (
        prop::sample::select(steps),
        0.2..2.0f64,
        0.0..0.5f64,
        1..4usize,
    );
    let filter = (
        prop::option::of(1e-4..1.0f64),
        1e-4..1.0f64,
        0.0..1.0f64,
        0.0..1.0f64,
        0.0..1.0f64,
        0.0..4.0f64,
    );
    let nb = bars.len();
    let bar_errors = prop::collection::vec((0..nb, 0.5..2.0f64, 0.9..1.1f64), 0..2);
    let errors = (
        -3.0..3.0f64,
        -0.4..0.4f64,
        -1.0..1.0f64,
        bar_errors,
        0.0..2.0f64,
        -2.0..2.0f64,
        prop::option::of((0.0..1.0f64, 0.0..2.0f64, -2.0..2.0f64)),
    );
    (methods, timing, filter, errors, any::<u32>()).prop_map(move |(methods, (dt, duration, warm, every, ), f, e, seed)| {
        let duration = (duration / dt).round().max(10.0) * dt;
        let steps = (duration / dt).round() as usize;
        let readings = (steps / every).max(1);
        let window = |x: f64| ((x * readings as f64) as usize).clamp(2, readings.max(2));
        let every = if readings < 2 { 1 } else { every };
        let mut filter = json!({
            "initialCovariance": f.1,
            "mlWindow": window(f.2),
            "shWindow": window(f.3),
            "initialPsi": f.4,
            "shThreshold": f.5,
        });
        if let Some(q) = f.0 {
            filter["plantNoise"] = json!(q);
        }
        let mut errors = json!({
            "gravity": e.0, "initialAngle": e.1, "initialVelocity": e.2,
            "bars": e.3.iter().take(1).map(|(b, m, l)| json!({"bar": bars[*b], "massScale": m, "lengthScale": l})).collect::<Vec<_>>(),
            "damping": e.4, "torque": e.5,
        });
        if let Some((t, d, q)) = e.6 {
            errors["onset"] = json!({"time": t * duration, "damping": d, "torque": q});
        }
        json!({
            "methods": methods,
            "dt": dt,
            "duration": duration,
            "warmup": warm * duration,
            "sampleEvery": every,
            "seed": seed,
            "filter": filter,
            "modelErrors": errors,
        })
    })
}

/// A random planar four-bar description: mostly one that assembles at its
/// initial angle (the coupler and rocker lengths taken from a random
/// second moving point), else random lengths (it may not assemble) or a
/// toggle position (see [`four_bar_description`]).
fn four_bar() -> impl Strategy<Value = LinkageDescription> {
    (
        (0.05..20.0f64, 0.05..20.0f64, 0.05..20.0f64, 0.05..20.0f64),
        (0.01..100.0f64, 0.01..100.0f64, 0.01..100.0f64),
        (
            -3.2..3.2f64,
            -10.0..10.0f64,
            any::<bool>(),
            prop_oneof![4 => Just(4u8), 1 => 0..4u8],
        ),
        (-20.0..20.0f64, -20.0..0.0f64, 0.0..2.0f64, -5.0..5.0f64),
        (-20.0..20.0f64, -20.0..20.0f64),
    )
        .prop_map(
            |(
                (ground, crank, coupler, rocker),
                masses,
                (angle, velocity, upper, mode),
                (gx, gy, damping, torque),
                p2,
            )| {
                let (coupler, rocker) = if mode == 4 {
                    let p1 = [crank * angle.cos(), crank * angle.sin()];
                    let c = ((p2.0 - p1[0]).powi(2) + (p2.1 - p1[1]).powi(2)).sqrt();
                    let r = ((p2.0 - ground).powi(2) + p2.1.powi(2)).sqrt();
                    (c.max(0.05), r.max(0.05))
                } else {
                    (coupler, rocker)
                };
                four_bar_description(
                    ground,
                    crank,
                    coupler,
                    rocker,
                    masses,
                    angle,
                    velocity,
                    upper,
                    mode,
                    [gx, gy],
                    damping,
                    torque,
                )
            },
        )
}

/// Where circles (c1, r1) and (c2, r2) meet (the `upper` one), or None.
fn intersect(c1: [f64; 2], r1: f64, c2: [f64; 2], r2: f64, upper: bool) -> Option<[f64; 2]> {
    let (dx, dy) = (c2[0] - c1[0], c2[1] - c1[1]);
    let d = (dx * dx + dy * dy).sqrt();
    if d.is_nan() || d <= 0.0 || d > r1 + r2 || d < (r1 - r2).abs() {
        return None;
    }
    let a = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
    let h = (r1 * r1 - a * a).max(0.0).sqrt();
    let (mx, my) = (c1[0] + a * dx / d, c1[1] + a * dy / d);
    let s = if upper { 1.0 } else { -1.0 };
    Some([mx - s * h * dy / d, my + s * h * dx / d])
}

fn point(name: &str, [x, y]: [f64; 2], fixed: bool) -> PointSpec {
    PointSpec {
        name: name.into(),
        x,
        y,
        fixed,
    }
}

fn bar(name: &str, from: &str, to: &str, mass: f64, length: f64) -> BarSpec {
    BarSpec {
        name: name.into(),
        from: from.into(),
        to: to.into(),
        mass,
        length: Some(length),
    }
}

/// `toggle`: 0 random lengths; 1 the rocker makes coupler and rocker
/// collinear (extended) at the initial angle; 2 collinear folded; 3 just
/// short of the extended toggle.
#[allow(clippy::too_many_arguments)]
fn four_bar_description(
    ground: f64,
    crank: f64,
    coupler: f64,
    mut rocker: f64,
    masses: (f64, f64, f64),
    angle: f64,
    velocity: f64,
    upper: bool,
    toggle: u8,
    gravity: [f64; 2],
    damping: f64,
    torque: f64,
) -> LinkageDescription {
    let (a, b) = ([0.0, 0.0], [ground, 0.0]);
    let p1 = [crank * angle.cos(), crank * angle.sin()];
    let reach = ((b[0] - p1[0]).powi(2) + (b[1] - p1[1]).powi(2)).sqrt();
    match toggle {
        1 if reach > coupler + 1e-3 => rocker = reach - coupler,
        2 => rocker = reach + coupler,
        3 if reach > coupler + 2e-3 => rocker = reach - coupler + 1e-9,
        _ => {}
    }
    let p2 = intersect(p1, coupler, b, rocker, upper).unwrap_or_else(|| {
        // Cannot assemble (or exactly at a toggle): guess along P1 -> B.
        let t = coupler / reach.max(1e-9);
        [p1[0] + t * (b[0] - p1[0]), p1[1] + t * (b[1] - p1[1])]
    });
    LinkageDescription {
        name: "random four-bar".into(),
        gravity,
        points: vec![
            point("A", a, true),
            point("B", b, true),
            point("P1", p1, false),
            point("P2", p2, false),
        ],
        bars: vec![
            bar("crank", "A", "P1", masses.0, crank),
            bar("coupler", "P1", "P2", masses.1, coupler),
            bar("rocker", "B", "P2", masses.2, rocker),
        ],
        bodies: vec![],
        dofs: vec![DofSpec {
            bar: "crank".into(),
            slider: None,
            position: None,
            angle: Some(angle),
            velocity,
            damping,
            torque,
        }],
        sliders: vec![],
    }
}

/// A random planar five-bar description (2 DOFs): mostly one that
/// assembles (the coupler lengths from a random middle point), else random
/// lengths.
fn five_bar() -> impl Strategy<Value = LinkageDescription> {
    (
        (
            0.05..10.0f64,
            0.05..10.0f64,
            0.05..10.0f64,
            0.05..10.0f64,
            0.05..10.0f64,
        ),
        prop::array::uniform4(0.01..50.0f64),
        (
            -3.2..3.2f64,
            -3.2..3.2f64,
            -5.0..5.0f64,
            -5.0..5.0f64,
            any::<bool>(),
        ),
        (-20.0..0.0f64, 0.0..1.0f64),
        prop::option::weighted(0.8, (-10.0..10.0f64, -10.0..10.0f64)),
    )
        .prop_map(
            |(
                (ground, l1, mut l2, mut l3, l4),
                masses,
                (t1, t2, w1, w2, upper),
                (gy, damping),
                middle,
            )| {
                let (a, b) = ([0.0, 0.0], [ground, 0.0]);
                let p1 = [l1 * t1.cos(), l1 * t1.sin()];
                let p3 = [ground + l4 * t2.cos(), l4 * t2.sin()];
                if let Some((x, y)) = middle {
                    l2 = ((x - p1[0]).powi(2) + (y - p1[1]).powi(2)).sqrt().max(0.05);
                    l3 = ((x - p3[0]).powi(2) + (y - p3[1]).powi(2)).sqrt().max(0.05);
                }
                let p2 = intersect(p1, l2, p3, l3, upper)
                    .unwrap_or([0.5 * (p1[0] + p3[0]), 0.5 * (p1[1] + p3[1]) + 0.1]);
                let dof = |bar: &str, angle, velocity| DofSpec {
                    bar: bar.into(),
                    slider: None,
                    position: None,
                    angle: Some(angle),
                    velocity,
                    damping,
                    torque: 0.0,
                };
                LinkageDescription {
                    name: "random five-bar".into(),
                    gravity: [0.0, gy],
                    points: vec![
                        point("A", a, true),
                        point("B", b, true),
                        point("P1", p1, false),
                        point("P2", p2, false),
                        point("P3", p3, false),
                    ],
                    bars: vec![
                        bar("left-crank", "A", "P1", masses[0], l1),
                        bar("left-coupler", "P1", "P2", masses[1], l2),
                        bar("right-coupler", "P2", "P3", masses[2], l3),
                        bar("right-crank", "B", "P3", masses[3], l4),
                    ],
                    bodies: vec![],
                    dofs: vec![dof("left-crank", t1, w1), dof("right-crank", t2, w2)],
                    sliders: vec![],
                }
            },
        )
}

/// A valid, short scenario on a random custom linkage.
fn custom_scenario() -> impl Strategy<Value = Value> {
    prop_oneof![four_bar(), five_bar()]
        .prop_flat_map(|d| {
            let bars: Vec<String> = d.bars.iter().map(|b| b.name.clone()).collect();
            let points: Vec<String> = d.points.iter().map(|p| p.name.clone()).collect();
            let dofs = d.dofs.len();
            let sensors = prop_oneof![
                prop::sample::select(SETS.to_vec()).prop_map(|s| json!(s)),
                sensor_list(bars.clone(), points, dofs)
            ];
            (
                Just(d),
                sensors,
                scenario_body(bars, vec![0.001, 0.002, 0.005]),
                1e-4..1.0f64,
            )
        })
        .prop_map(|(d, sensors, mut body, q)| {
            body["mechanism"] = serde_json::to_value(&d).unwrap();
            body["sensors"] = sensors;
            body["filter"]["plantNoise"] = json!(q);
            body
        })
}

// ---------------------------------------------------------------------------
// Generators: mutations

/// Values that break fields: zero, negatives, extremes, non-numbers spelled
/// as strings, wrong types, unknown names.
fn nasty_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        prop::sample::select(vec![
            json!(0),
            json!(-1),
            json!(-0.0),
            json!(1),
            json!(2),
            json!(1e308),
            json!(-1e308),
            json!(5e-324),
            json!(1e-300),
            json!(1e20),
            json!(1e9),
            json!(1e6),
            json!(4294967296u64),
            json!(u64::MAX),
            json!(i64::MIN),
            json!(0.05000001),
            json!(3600),
            json!(1440001),
            json!("NaN"),
            json!("Infinity"),
            json!("-Infinity"),
            json!("cuopler"),
            json!(""),
            json!("crank"),
            json!("coupler"),
            json!("four-bar"),
            json!("five-bar"),
            json!("encoder"),
            json!("accelerometers"),
            json!("errorEKF"),
            json!(null),
            json!(true),
            json!([]),
            json!({}),
            json!([1, 2]),
            json!({"kind": "encoder", "dof": 7}),
            json!({"kind": "gyroscope", "bar": "nope"}),
            json!({"kind": "accelerometer", "bar": "crank", "distance": 1e9, "axisAngle": 0}),
            json!({"kind": "thermometer"}),
            json!({"kind": "inclinometer", "bar": "nope"}),
            json!({"kind": "marker", "point": "P1", "bar": "crank", "axis": "x"}),
            json!({"kind": "marker", "axis": "z", "point": "P1"}),
            json!({"kind": "markerVelocity", "bar": "crank", "distance": -1, "axis": "y"}),
            json!({"kind": "accelerometer", "bar": "crank", "distance": 0, "axisAngle": 0, "offsetAcross": 1e9, "gravity": false}),
            json!({"kind": "angularAccelerometer", "bar": "coupler", "std": 0}),
            json!({"bar": "crank", "massScale": 0}),
            json!({"name": "X", "x": 0, "y": 0}),
        ]),
        any::<f64>().prop_filter_map("finite", |x| serde_json::Number::from_f64(x)
            .map(Value::Number)),
        any::<i64>().prop_map(|x| json!(x)),
        "[a-zA-Z_-]{0,12}".prop_map(Value::String),
    ]
}

/// Numbers that stress numeric fields without changing their type.
fn nasty_number() -> impl Strategy<Value = Value> {
    prop_oneof![
        prop::sample::select(vec![
            json!(0),
            json!(0.0),
            json!(-1),
            json!(-1e-9),
            json!(1),
            json!(2),
            json!(3),
            json!(1e308),
            json!(-1e308),
            json!(5e-324),
            json!(1e-300),
            json!(1e20),
            json!(1e9),
            json!(1e6),
            json!(1000001),
            json!(1e3),
            json!(0.05),
            json!(0.05000001),
            json!(1e-7),
            json!(3600),
            json!(7200),
            json!(1440001),
            json!(4294967295u64),
            json!(u64::MAX),
            json!(6.3),
            json!(100),
        ]),
        (-1e4..1e4f64).prop_map(|x| json!(x)),
        (0..10_000u64).prop_map(|x| json!(x)),
    ]
}

/// Names: real ones of the presets and of the format, and wrong ones.
fn nasty_name() -> impl Strategy<Value = Value> {
    prop::sample::select(vec![
        "",
        " ",
        "cuopler",
        "crank",
        "coupler",
        "rocker",
        "left-crank",
        "right-coupler",
        "A",
        "B",
        "P1",
        "P2",
        "P3",
        "four-bar",
        "five-bar",
        "six-bar",
        "encoder",
        "gyro-crank",
        "gyro-coupler",
        "accelerometers",
        "errorEKF",
        "AerrorEKF",
        "AerrorEKF_SH",
        "gyroscope",
        "accelerometer",
        "inclinometer",
        "marker",
        "markerVelocity",
        "angularAccelerometer",
        "NaN",
        "Infinity",
    ])
    .prop_map(|s| json!(s))
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Replaces a number with another number.
    Number(Index, Value),
    /// Replaces a string with another string.
    Name(Index, Value),
    Delete(Index),
    Replace(Index, Value),
    /// Adds a key (known to some other object, or unknown) to an object.
    Insert(Index, String, Value),
    /// Duplicates an element of a list.
    Duplicate(Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let key = prop_oneof![
        prop::sample::select(vec![
            "dt",
            "duration",
            "warmup",
            "bars",
            "dofs",
            "points",
            "mass",
            "length",
            "std",
            "bar",
            "dof",
            "onset",
            "time",
            "extra",
            "massScale",
            "kind",
            "fixed",
            "gravity",
            "angle",
        ])
        .prop_map(String::from),
        "[a-z]{1,8}",
    ];
    prop_oneof![
        4 => (any::<Index>(), nasty_number()).prop_map(|(i, v)| Mutation::Number(i, v)),
        2 => (any::<Index>(), nasty_name()).prop_map(|(i, v)| Mutation::Name(i, v)),
        1 => any::<Index>().prop_map(Mutation::Delete),
        1 => (any::<Index>(), nasty_value()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        1 => (any::<Index>(), key, nasty_value()).prop_map(|(i, k, v)| Mutation::Insert(i, k, v)),
        1 => any::<Index>().prop_map(Mutation::Duplicate),
    ]
}

/// Paths (as JSON pointers) of every value in `v`, root excluded.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                let p = format!("{at}/{}", k.replace('~', "~0").replace('/', "~1"));
                out.push(p.clone());
                pointers(c, p, out);
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                let p = format!("{at}/{i}");
                out.push(p.clone());
                pointers(c, p, out);
            }
        }
        _ => {}
    }
}

fn parent_and_last(pointer: &str) -> (&str, String) {
    let i = pointer.rfind('/').unwrap_or(0);
    (
        &pointer[..i],
        pointer[i + 1..].replace("~1", "/").replace("~0", "~"),
    )
}

fn apply(v: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    pointers(v, String::new(), &mut all);
    match m {
        Mutation::Number(i, new) | Mutation::Name(i, new) => {
            let numbers = matches!(m, Mutation::Number(..));
            let leaves: Vec<&String> = all
                .iter()
                .filter(|p| {
                    v.pointer(p).is_some_and(|x| {
                        if numbers {
                            x.is_number()
                        } else {
                            x.is_string()
                        }
                    })
                })
                .collect();
            if !leaves.is_empty() {
                let target = i.get(&leaves).to_string();
                if let Some(t) = v.pointer_mut(&target) {
                    *t = new.clone();
                }
            }
        }
        Mutation::Delete(i) | Mutation::Replace(i, _) | Mutation::Duplicate(i)
            if !all.is_empty() =>
        {
            let target = i.get(&all).clone();
            let (parent, last) = parent_and_last(&target);
            let Some(p) = v.pointer_mut(parent) else {
                return;
            };
            match (m, p) {
                (Mutation::Delete(_), Value::Object(o)) => {
                    o.remove(&last);
                }
                (Mutation::Delete(_), Value::Array(a)) => {
                    if let Ok(k) = last.parse::<usize>() {
                        if k < a.len() {
                            a.remove(k);
                        }
                    }
                }
                (Mutation::Duplicate(_), Value::Array(a)) => {
                    if let Ok(k) = last.parse::<usize>() {
                        if k < a.len() {
                            let c = a[k].clone();
                            a.push(c);
                        }
                    }
                }
                (Mutation::Replace(_, new), _) => {
                    if let Some(t) = v.pointer_mut(&target) {
                        *t = new.clone();
                    }
                }
                _ => {}
            }
        }
        Mutation::Insert(i, key, new) => {
            let objects: Vec<String> = std::iter::once(String::new())
                .chain(all)
                .filter(|p| v.pointer(p).is_some_and(Value::is_object))
                .collect();
            let target = i.get(&objects).clone();
            if let Some(Value::Object(o)) = v.pointer_mut(&target) {
                o.insert(key.clone(), new.clone());
            }
        }
        _ => {}
    }
}

fn mutated(base: impl Strategy<Value = Value>) -> impl Strategy<Value = String> {
    (base, prop::collection::vec(mutation(), 1..5)).prop_map(|(mut v, ms)| {
        for m in &ms {
            apply(&mut v, m);
        }
        v.to_string()
    })
}

/// Random JSON trees whose keys are mostly real field names.
fn json_tree() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        nasty_value(),
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        (-1e3..1e3f64).prop_map(|x| json!(x))
    ];
    let key = prop::sample::select(vec![
        "mechanism",
        "sensors",
        "methods",
        "modelErrors",
        "dt",
        "duration",
        "warmup",
        "seed",
        "sampleEvery",
        "filter",
        "points",
        "bars",
        "dofs",
        "name",
        "x",
        "y",
        "fixed",
        "from",
        "to",
        "mass",
        "length",
        "bar",
        "angle",
        "velocity",
        "kind",
        "dof",
        "std",
        "distance",
        "axisAngle",
        "gravity",
        "onset",
        "time",
        "massScale",
        "lengthScale",
        "mlWindow",
        "shWindow",
        "plantNoise",
        "zzz",
    ]);
    leaf.prop_recursive(5, 64, 6, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::vec((key.clone(), inner), 0..6).prop_map(|kv| Value::Object(
                kv.into_iter()
                    .map(|(k, v)| (k.to_string(), v))
                    .collect::<Map<_, _>>()
            )),
        ]
    })
}

// ---------------------------------------------------------------------------
// Part (a): scenario texts

/// Runs `cases` inputs of `strategy` through `check_text` and prints how
/// they ended (`--nocapture` shows it); returns the counts.
fn campaign<S>(name: &str, default_cases: u32, strategy: S) -> Counts
where
    S: Strategy<Value = String>,
{
    campaign_with(
        name,
        default_cases,
        strategy,
        (|t| t.clone(), |t| Some(t.to_string())),
        |t| check_text(t),
    )
}

/// How a campaign prints an input and reads a stored one back.
type ShowParse<V> = (fn(&V) -> String, fn(&str) -> Option<V>);

/// Runs the stored failures of campaign `name`, then `cases` inputs of
/// `strategy`, through `check` on the watchdog (`show` prints an input,
/// `parse` reads a stored one back), prints how they ended and returns the
/// counts. A failing input, shrunk, is appended to [`REGRESSIONS`].
fn campaign_with<S>(
    name: &str,
    default_cases: u32,
    strategy: S,
    (show, parse): ShowParse<S::Value>,
    check: fn(&S::Value) -> Result<Outcome, String>,
) -> Counts
where
    S: Strategy,
    S::Value: Send + 'static,
{
    let counts = std::sync::Arc::new(std::sync::Mutex::new(Counts::default()));
    for input in regressions(name) {
        let value =
            parse(&input).unwrap_or_else(|| panic!("{name}: unreadable regression {input}"));
        let c = counts.clone();
        let shown = show(&value);
        let outcome = guarded(&shown, move || {
            let o = check(&value)?;
            c.lock().unwrap().add(o);
            Ok(())
        });
        if let Err(e) = outcome {
            panic!("{name}: a stored regression ({REGRESSIONS}) fails again: {e}");
        }
    }
    let mut runner = TestRunner::new(config(default_cases));
    let start = std::time::Instant::now();
    let budget = time_budget();
    for _ in 0..runner.config().cases {
        if budget.is_some_and(|b| start.elapsed() > b) {
            break;
        }
        let tree = strategy.new_tree(&mut runner).expect("an input");
        let c = counts.clone();
        // Shrinks a failing input to a small one, then fails with it.
        let result = runner.run_one(tree, move |value| {
            let input = show(&value);
            let (tx, rx) = mpsc::channel();
            guarded(&input, move || {
                let outcome = check(&value)?;
                let _ = tx.send(outcome);
                Ok(())
            })?;
            if let Ok(o) = rx.try_recv() {
                c.lock().unwrap().add(o);
            }
            Ok(())
        });
        if let Err(e) = result {
            if let TestError::Fail(_, value) = &e {
                keep_regression(name, &show(value));
            }
            panic!("{name} (kept in {REGRESSIONS}): {e}");
        }
    }
    let counts = *counts.lock().unwrap();
    println!("{name}: {counts} ({:.1} s)", start.elapsed().as_secs_f64());
    counts
}

/// How the inputs of a campaign ended (shrinking runs included).
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    parse: usize,
    invalid: usize,
    numerical: usize,
    ran: usize,
}

impl Counts {
    fn add(&mut self, o: Outcome) {
        match o {
            Outcome::ParseError => self.parse += 1,
            Outcome::Invalid => self.invalid += 1,
            Outcome::NumericalError => self.numerical += 1,
            Outcome::Ran => self.ran += 1,
        }
    }

    fn total(&self) -> usize {
        self.parse + self.invalid + self.numerical + self.ran
    }
}

impl std::fmt::Display for Counts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} inputs: {} parse errors, {} invalid, {} numerical errors, {} ran",
            self.total(),
            self.parse,
            self.invalid,
            self.numerical,
            self.ran
        )
    }
}

/// Any bytes at all.
#[test]
fn arbitrary_text() {
    let bytes = prop::collection::vec(any::<u8>(), 0..200);
    campaign(
        "arbitrary text",
        512,
        bytes.prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    );
}

/// Random JSON trees with the scenario's field names.
#[test]
fn arbitrary_json() {
    campaign(
        "arbitrary JSON",
        512,
        json_tree().prop_map(|v| v.to_string()),
    );
}

/// A valid scenario's text cut or spliced at random.
#[test]
fn broken_text() {
    let cut = (
        preset_scenario(),
        any::<Index>(),
        0..20usize,
        "[\\[\\]{}\",:0-9a-z.eE+-]{0,6}",
    );
    campaign(
        "broken text",
        512,
        cut.prop_map(|(base, cut, len, junk)| {
            let text = base.to_string();
            let at = cut.index(text.len() + 1);
            let mut s = text.as_bytes()[..at].to_vec();
            s.extend_from_slice(junk.as_bytes());
            s.extend_from_slice(&text.as_bytes()[(at + len).min(text.len())..]);
            String::from_utf8_lossy(&s).into_owned()
        }),
    );
}

/// Valid preset scenarios run to a finite result or a numerical error.
#[test]
fn valid_preset_scenarios() {
    let c = campaign(
        "valid preset scenarios",
        48,
        preset_scenario().prop_map(|v| v.to_string()),
    );
    assert!(
        c.ran * 2 >= c.total(),
        "most valid scenarios should run: {c}"
    );
}

/// Mutations of valid preset scenarios: deleted fields, swapped types,
/// extreme numbers, unknown names, extra keys, duplicated entries.
#[test]
fn mutated_preset_scenarios() {
    campaign("mutated preset scenarios", 64, mutated(preset_scenario()));
}

/// Random custom linkages with random sensors, valid and mutated.
#[test]
fn custom_scenarios() {
    campaign(
        "custom scenarios",
        48,
        custom_scenario().prop_map(|v| v.to_string()),
    );
}

#[test]
fn mutated_custom_scenarios() {
    campaign("mutated custom scenarios", 64, mutated(custom_scenario()));
}

// ---------------------------------------------------------------------------
// Part (b): random linkages, assembly and a 1 s simulation

/// The largest constraint residual of `t` (bars in m^2 relative to
/// max(1, L^2), DOF rows in m relative to max(1, L)).
fn worst_residual(l: &Linkage, t: &Trajectory) -> f64 {
    let mut phi = vec![0.0; l.n_dependent()];
    let scale = l.bars.iter().map(|b| b.length).fold(1.0_f64, f64::max);
    let nb = l.bars.len();
    let mut worst = 0.0_f64;
    for q in t.q.chunks_exact(t.n) {
        Kinematics::constraints(l, q, &mut phi);
        for (r, v) in phi.iter().enumerate() {
            let rel = if r < nb {
                v.abs() / (scale * scale)
            } else {
                v.abs() / scale
            };
            worst = worst.max(if rel.is_nan() { f64::INFINITY } else { rel });
        }
    }
    worst
}

fn check_linkage(d: &LinkageDescription) -> Result<Outcome, String> {
    let l = match Linkage::new(d) {
        Ok(l) => l,
        Err(e) => {
            check_error(&e, None)?;
            return Ok(Outcome::Invalid);
        }
    };
    let (dt, steps) = (0.005, 200);
    match simulate(&l, dt, steps, 1, None, "fuzz", &mut |_| true) {
        Ok(t) => {
            if t.len() != steps + 1 {
                return Err(format!("{} states for {steps} steps", t.len()));
            }
            for (what, v) in [
                ("z", &t.z),
                ("zd", &t.zd),
                ("zdd", &t.zdd),
                ("q", &t.q),
                ("energy", &t.energy),
            ] {
                all_finite(what, v)?;
            }
            let worst = worst_residual(&l, &t);
            if worst.is_nan() || worst >= 1e-9 {
                return Err(format!(
                    "constraint residual {worst:e} after a successful simulation"
                ));
            }
            Ok(Outcome::Ran)
        }
        Err(e) => {
            check_error(&e, None)?;
            if std::env::var_os("FUZZ_VERBOSE").is_some() {
                println!("numerical: {e}\n  input: {}", linkage_json(d));
            }
            match e {
                Error::Numerical { time, .. } if time <= steps as f64 * dt + 1e-9 => {
                    Ok(Outcome::NumericalError)
                }
                other => Err(format!("simulate failed with {other:?}")),
            }
        }
    }
}

fn linkage_json(d: &LinkageDescription) -> String {
    serde_json::to_string(d).unwrap()
}

fn parse_linkage(text: &str) -> Option<LinkageDescription> {
    serde_json::from_str(text).ok()
}

/// Random four-bars (assembling, not assembling, at and near toggles):
/// a 1 s simulation that satisfies the constraints, or an error.
#[test]
fn random_four_bars() {
    let c = campaign_with(
        "random four-bars",
        128,
        four_bar(),
        (linkage_json, parse_linkage),
        check_linkage,
    );
    assert!(c.ran > 0, "no random four-bar ran: {c}");
}

#[test]
fn random_five_bars() {
    let c = campaign_with(
        "random five-bars",
        128,
        five_bar(),
        (linkage_json, parse_linkage),
        check_linkage,
    );
    assert!(c.ran > 0, "no random five-bar ran: {c}");
}
