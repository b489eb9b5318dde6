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
    ]
}

fn sum(v: &[f64]) -> f64 {
    v.iter().filter(|x| !x.is_nan()).sum()
}

fn last(v: &[f64]) -> f64 {
    v.last().copied().unwrap_or(f64::NAN)
}

/// The digest of a series: sum and sum of magnitudes (NaNs skipped), last
/// value, length. Sums and last values are compared relative to the mean
/// magnitude of the series.
fn series_digest(s: &[f64]) -> Value {
    let abs: f64 = s.iter().filter(|x| !x.is_nan()).map(|x| x.abs()).sum();
    json!({ "sum": sum(s), "abs": abs, "last": last(s), "len": s.len() })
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
