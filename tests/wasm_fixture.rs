//! Native results for the WebAssembly equality test (`tests/wasm.rs`).
//!
//! Runs a few short scenarios (every method, both mechanisms) natively and
//! compares a digest of the results with `tests/fixtures/native-results.json`
//! to 1e-9; `tests/wasm.rs` runs the same scenarios through the wasm API
//! and compares its results with the same file.
//!
//! Regenerate after a change of the core's numerics:
//! `MBKF_UPDATE_FIXTURE=1 cargo test --test wasm_fixture`.
#![cfg(not(target_arch = "wasm32"))]

use mbkf::experiment::run::{run, Motion, NativeClock, RunResult, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::Scenario;
use serde_json::{json, Value};

/// The sweep grid of the fixture (windows up to the 300 readings after warm-up).
const SWEEP_SH: [usize; 2] = [50, 100];
const SWEEP_ML: [usize; 2] = [50, 150];

/// The torque error of the torque-only case (N m).
const TORQUE: f64 = 2.5;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/native-results.json"
);

/// The scenarios: short runs of every method on both mechanisms, with
/// every kind of sensor and model error between them.
fn cases() -> Vec<(&'static str, Value)> {
    let filter = json!({ "mlWindow": 100, "shWindow": 100 });
    vec![
        (
            "four-bar encoder",
            json!({ "mechanism": "four-bar", "sensors": "encoder", "duration": 2.0, "warmup": 0.5, "seed": 7, "filter": filter }),
        ),
        (
            "five-bar gyro-crank",
            json!({ "mechanism": "five-bar", "sensors": "gyro-crank", "duration": 2.0, "warmup": 0.5, "seed": 11, "filter": filter }),
        ),
        (
            "five-bar accelerometers, bar errors, onset, sampleEvery 2",
            json!({
                "mechanism": "five-bar", "sensors": "accelerometers", "duration": 2.0, "warmup": 0.5, "seed": 3,
                "sampleEvery": 2, "filter": { "mlWindow": 60, "shWindow": 60 },
                "modelErrors": { "bars": [{ "bar": "left-coupler", "massScale": 1.2 }], "damping": 0.1,
                                 "onset": { "time": 1.0, "torque": 0.5 } }
            }),
        ),
        (
            "four-bar gyro-coupler",
            json!({ "mechanism": "four-bar", "sensors": "gyro-coupler", "duration": 2.0, "warmup": 0.5, "seed": 5, "filter": filter }),
        ),
        (
            // Gravity and angle errors zero: the reference force is the
            // torque error (`fixture_numbers_follow_from_the_equations`).
            "four-bar encoder, torque error only",
            json!({
                "mechanism": "four-bar", "sensors": "encoder", "duration": 1.0, "warmup": 0.5, "seed": 9,
                "filter": filter, "modelErrors": { "gravity": 0, "initialAngle": 0, "torque": TORQUE }
            }),
        ),
    ]
}

fn sum(v: &[f64]) -> f64 {
    v.iter().filter(|x| !x.is_nan()).sum()
}

fn last(v: &[f64]) -> f64 {
    v.last().copied().unwrap_or(f64::NAN)
}

/// The digest of a series (`tests/common/json_compare.rs`, shared with
/// `tests/wasm.rs`): sum and sum of magnitudes (NaNs skipped), last value,
/// length, the position-weighted sum and sampled values (which a shift or
/// a reordering inside the series changes).
fn series_digest(s: &[f64]) -> Value {
    let abs: f64 = s.iter().filter(|x| !x.is_nan()).map(|x| x.abs()).sum();
    json!({
        "sum": sum(s), "abs": abs, "last": last(s), "len": s.len(),
        "weighted": json_compare::weighted_sum(s),
        "samples": json_compare::sampled(s),
    })
}

fn digest_series(list: &[Vec<f64>]) -> Value {
    json!(list.iter().map(|s| series_digest(s)).collect::<Vec<_>>())
}

fn digest_motion(m: &Motion) -> Value {
    json!({
        "position": digest_series(&m.position),
        "velocity": digest_series(&m.velocity),
        "acceleration": digest_series(&m.acceleration),
        "force": digest_series(&m.force),
        "coordinates": digest_series(&m.coordinates),
    })
}

/// What the wasm test recomputes from the JS result (same layout).
fn digest(r: &RunResult) -> Value {
    let h = &r.history;
    json!({
        "labels": r.labels,
        "methods": r.methods.iter().map(|m| json!({
            "method": m.method,
            "rmse": m.rmse,
            "lag1Autocorrelation": m.innovation.lag1_autocorrelation,
            "ksDistance": m.innovation.ks_distance,
            "band": m.innovation.band,
            "samples": m.innovation.samples,
        })).collect::<Vec<_>>(),
        "history": {
            "stride": h.stride,
            "time": series_digest(&h.time),
            "truth": digest_motion(&h.truth),
            "model": digest_motion(&h.model),
            "methods": h.methods.iter().map(|m| json!({
                "method": m.method,
                "motion": digest_motion(&m.motion),
                "innovation": digest_series(&m.innovation),
                "plantNoise": digest_series(&m.plant_noise),
                "psi": digest_series(&m.psi),
                "covariance": digest_series(&m.covariance),
                "periodograms": m.periodograms.iter().map(|p| p.as_ref().map(|p| json!({
                    "frequencies": series_digest(&p.frequencies),
                    "values": series_digest(&p.values),
                    "band": p.band,
                    "ksDistance": p.ks_distance,
                }))).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        },
    })
}

#[path = "common/json_compare.rs"]
mod json_compare;
use json_compare::{compare, Diffs};

#[test]
fn native_results_match_the_fixture() {
    let mut computed = Vec::new();
    for (name, scenario) in cases() {
        let sc =
            Scenario::from_json(&scenario.to_string()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = run(&sc, MAX_HISTORY_POINTS, &mut NativeClock::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        computed.push(json!({ "name": name, "scenario": scenario, "digest": digest(&r) }));
    }
    // The window study on the first case, on a small grid.
    let (_, scenario) = &cases()[0];
    let sc = Scenario::from_json(&scenario.to_string()).expect("valid");
    let sweep = mbkf::study::run_sweep(&sc, &SWEEP_SH, &SWEEP_ML, &mut NativeClock::default())
        .expect("sweep runs");
    let sweep = json!({
        "scenario": scenario,
        "grid": { "shWindows": SWEEP_SH, "mlWindows": SWEEP_ML },
        "cells": sweep.cells.iter().map(|c| json!({
            "shWindow": c.sh_window, "mlWindow": c.ml_window, "rmse": c.rmse,
            "lag1Autocorrelation": c.innovation.lag1_autocorrelation, "ksDistance": c.innovation.ks_distance,
        })).collect::<Vec<_>>(),
        "errorEkf": { "rmse": sweep.error_ekf.rmse, "lag1Autocorrelation": sweep.error_ekf.innovation.lag1_autocorrelation },
    });
    let computed = json!({
        "sweep": sweep,
        "about": "Digests of native results for tests/wasm.rs; regenerate with MBKF_UPDATE_FIXTURE=1 cargo test --test wasm_fixture",
        "cases": computed,
    });
    let update = std::env::var_os("MBKF_UPDATE_FIXTURE").is_some();
    match std::fs::read_to_string(FIXTURE) {
        // A missing fixture is a failure, never a fixture written by the
        // code under test: regenerating is the explicit command above.
        Err(e) if !update => panic!(
            "cannot read {FIXTURE} ({e}); regenerate it with MBKF_UPDATE_FIXTURE=1 cargo test --test wasm_fixture"
        ),
        Ok(text) if !update => {
            let stored: Value = serde_json::from_str(&text).expect("the fixture is JSON");
            let mut diffs = Diffs::default();
            compare("", &stored["cases"], &computed["cases"], 1e-9, &mut diffs);
            compare(
                "sweep",
                &stored["sweep"],
                &computed["sweep"],
                1e-9,
                &mut diffs,
            );
            assert!(diffs.out.is_empty(), "native results differ from {FIXTURE} (regenerate with MBKF_UPDATE_FIXTURE=1 if intended):\n{}", diffs.out.join("\n"));
        }
        _ => {
            let text = serde_json::to_string_pretty(&computed).expect("serializes");
            std::fs::create_dir_all(
                std::path::Path::new(FIXTURE)
                    .parent()
                    .expect("has a parent"),
            )
            .expect("creates tests/fixtures");
            std::fs::write(FIXTURE, text + "\n").expect("writes the fixture");
        }
    }
}

/// The stored fixture's numbers that follow from the equations and the
/// specification's constants (docs/ALGORITHMS.md, "errorEKF with force estimation" to "Evaluation"), whatever
/// the code computes: a fixture regenerated after a wrong change of these
/// fails here.
#[test]
fn fixture_numbers_follow_from_the_equations() {
    let text = std::fs::read_to_string(FIXTURE).unwrap_or_else(|e| panic!("{FIXTURE}: {e}"));
    let stored: Value = serde_json::from_str(&text).expect("the fixture is JSON");
    let cases = stored["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), cases_len(), "one stored case per scenario");
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let near = |what: &str, got: f64, want: f64, tol: f64| {
        assert!(
            (got - want).abs() <= tol * want.abs().max(1e-300),
            "{what}: stored {got:e}, expected {want:e}"
        );
    };
    // Section 6: the hand-tuned plant noise and P0 = (5 degrees)^2 I.
    let tuned = |mechanism: &str| match mechanism {
        "four-bar" => 2.2907e-3,
        "five-bar" => 0.10996,
        other => panic!("no tuned plant noise for {other}"),
    };
    let p0 = 7.6154e-3;
    let dt = 0.005;
    let mut torque_case = false;
    for case in cases {
        let name = case["name"].as_str().expect("a name");
        let mechanism = case["scenario"]["mechanism"].as_str().expect("a preset");
        let h = &case["digest"]["history"];
        let stride = h["stride"].as_u64().expect("a stride") as f64;
        // The recorded times are k * stride * dt.
        let time = &h["time"];
        let len = num(&time["len"]);
        near(
            &format!("{name}: time sum"),
            num(&time["sum"]),
            dt * stride * len * (len - 1.0) / 2.0,
            1e-12,
        );
        let weighted: f64 = (0..len as usize)
            .map(|i| (i + 1) as f64 / len * i as f64 * stride * dt)
            .sum();
        near(
            &format!("{name}: time weighted"),
            num(&time["weighted"]),
            weighted,
            1e-12,
        );
        for m in h["methods"].as_array().expect("methods") {
            let method = m["method"].as_str().expect("a method name");
            let what = format!("{name}, {method}");
            let series = |key: &str| m[key].as_array().expect("series").clone();
            for p in series("covariance") {
                near(&format!("{what}: P0"), num(&p["samples"][0]), p0, 0.0);
                assert_eq!(num(&p["sum"]), num(&p["abs"]), "{what}: a variance < 0");
            }
            for inn in series("innovation") {
                assert!(inn["samples"][0].is_null(), "{what}: a reading at t = 0");
            }
            for f in m["motion"]["force"].as_array().expect("force") {
                assert_eq!(
                    num(&f["samples"][0]),
                    0.0,
                    "{what}: no force estimate at t = 0"
                );
            }
            for q in series("plantNoise") {
                near(
                    &format!("{what}: initial plant noise"),
                    num(&q["samples"][0]),
                    tuned(mechanism),
                    0.0,
                );
                assert_eq!(num(&q["sum"]), num(&q["abs"]), "{what}: |ML mean| < 0");
                if method == "errorEKF" {
                    near(
                        &format!("{what}: constant plant noise"),
                        num(&q["sum"]),
                        len * tuned(mechanism),
                        1e-12,
                    );
                }
            }
            for psi in series("psi") {
                let samples: Vec<f64> = psi["samples"]
                    .as_array()
                    .expect("samples")
                    .iter()
                    .map(num)
                    .collect();
                if method == "AerrorEKF_SH" {
                    // Section 8: psi starts at 0 and stays in [0, 1].
                    assert_eq!(samples[0], 0.0, "{what}: initial psi");
                    assert!(
                        samples.iter().all(|v| (0.0..=1.0).contains(v)),
                        "{what}: psi {samples:?}"
                    );
                    assert!(num(&psi["sum"]) <= len, "{what}: psi above 1");
                } else {
                    assert_eq!(
                        num(&psi["sum"]),
                        len,
                        "{what}: psi of a method without shaping"
                    );
                }
            }
        }
        // Section 9 with gravity and angle errors zero: the reference force
        // of a torque error is the torque, at every step.
        if case["scenario"]["modelErrors"]["torque"].is_number() {
            torque_case = true;
            for f in h["truth"]["force"].as_array().expect("reference force") {
                near(
                    &format!("{name}: reference force sum"),
                    num(&f["sum"]),
                    len * TORQUE,
                    1e-9,
                );
                for v in f["samples"].as_array().expect("samples") {
                    near(&format!("{name}: reference force"), num(v), TORQUE, 1e-9);
                }
            }
        }
    }
    assert!(torque_case, "the fixture has the torque-only case");
}

fn cases_len() -> usize {
    cases().len()
}

/// The digest sees what sums cannot: two values swapped inside a series,
/// or a series shifted by one step (same sum, magnitude, last value and
/// length).
#[test]
fn the_digest_sees_a_reordering_and_a_shift() {
    let s: Vec<f64> = (0..401)
        .map(|k| (k as f64 * 0.05).sin() + 0.1 * k as f64)
        .collect();
    let mut swapped = s.clone();
    swapped.swap(100, 200);
    let mut shifted = s.clone();
    // One step later, the first value moved to just before the last.
    shifted[..400].rotate_left(1);
    for (what, other) in [("swapped", &swapped), ("shifted", &shifted)] {
        let (a, b) = (series_digest(&s), series_digest(other));
        for key in ["len", "last"] {
            assert_eq!(a[key], b[key], "{what}: {key}");
        }
        for key in ["sum", "abs"] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!((x - y).abs() < 1e-9 * x.abs(), "{what}: {key}");
        }
        let mut diffs = Diffs::default();
        compare(what, &a, &b, 1e-9, &mut diffs);
        assert!(!diffs.out.is_empty(), "{what}: the digest misses it");
    }
}
