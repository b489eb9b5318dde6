//! Identities the results must satisfy, recomputed here independently of
//! the code that produced them:
//!
//! - the reference force of a pure model error (gravity and angle errors
//!   zero): the torque for a torque error, `-c zd` for a damping error,
//!   0 before an onset and its torque after (docs/ALGORITHMS.md, "Evaluation");
//! - every method's force RMSE well below the reference force's RMS;
//! - `simulate --model bad` is `simulate --linkage` of the description
//!   edited by hand with the default errors;
//! - a model bar shortened by `lengthScale` keeps its accelerometer at
//!   the real distance;
//! - readings every 3 steps: the noise at the reading steps, the sample
//!   count, and the summary's RMSE and lag-1 autocorrelation recomputed
//!   from the stride-1 histories over the warm-up window.

use mbkf::experiment::run::{run, NativeClock, RunResult, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::model::linkage::{presets, Dynamics, MotionState};
use mbkf::model::sensors::{SensorSet, SensorSpec, GYROSCOPE_STD};
use serde_json::json;
use std::f64::consts::PI;

fn go(text: &serde_json::Value) -> RunResult {
    let s = Scenario::from_json(&text.to_string()).expect("a valid scenario");
    run(&s, MAX_HISTORY_POINTS, &mut NativeClock::default()).expect("runs")
}

#[path = "common/recompute.rs"]
mod recompute;
use recompute::{check_summary, lag1, rms, Truth};

/// The first recorded step at or after the warm-up (stride-1 histories:
/// index = step).
fn warmup_step(r: &RunResult) -> usize {
    assert_eq!(r.history.stride, 1, "stride-1 histories");
    recompute::warmup_step(r.scenario.warmup, r.scenario.dt)
}

// ---------------------------------------------------------------------------
// Item 3: force and model-error identities

fn pure_errors(extra: serde_json::Value) -> serde_json::Value {
    let mut e = json!({"gravity": 0, "initialAngle": 0});
    for (k, v) in extra.as_object().unwrap() {
        e[k] = v.clone();
    }
    json!({"mechanism": "four-bar", "sensors": "gyro-crank", "duration": 6, "warmup": 1,
           "filter": {"mlWindow": 100, "shWindow": 100}, "modelErrors": e})
}

/// The reference force re-assembles the model at the truth's angles (the
/// position problem converges to ~1e-12 m), which leaves up to ~2e-8 N m in
/// it (measured after the Newton integrator); a wrong sign or a dropped term
/// is of the order of the force itself.
const TOL: f64 = 1e-7;

#[test]
fn the_reference_force_of_a_pure_model_error_is_that_error() {
    // 1e-8 (relative) below: the reference force re-assembles the truth's
    // positions (Newton to its tolerance), which moves it by 1e-9 to 1e-8.
    let torque = 3.5;
    let r = go(&pure_errors(json!({"torque": torque})));
    for (k, f) in r.history.truth.force[0].iter().enumerate() {
        assert!(
            (f - torque).abs() < TOL * (1.0 + torque.abs()),
            "step {k}: {f} vs torque {torque}"
        );
    }

    let c = 0.4;
    let r = go(&pure_errors(json!({"damping": c})));
    let zd = &r.history.truth.velocity[0];
    assert!(zd.iter().any(|v| v.abs() > 1.0), "the crank moves");
    for (k, f) in r.history.truth.force[0].iter().enumerate() {
        assert!(
            (f + c * zd[k]).abs() < TOL * (1.0 + (c * zd[k]).abs()),
            "step {k}: {f} vs -c zd {}",
            -c * zd[k]
        );
    }

    let (t0, torque) = (3.0, -2.0);
    let r = go(&pure_errors(
        json!({"onset": {"time": t0, "torque": torque}}),
    ));
    let h = &r.history;
    for (k, (t, f)) in h.time.iter().zip(&h.truth.force[0]).enumerate() {
        // The step at the onset itself may count on either side.
        if (t - t0).abs() < 1.5 * r.scenario.dt {
            continue;
        }
        let want = if *t < t0 { 0.0 } else { torque };
        assert!(
            (f - want).abs() < TOL * (1.0 + want.abs()),
            "step {k} (t = {t}): {f} vs {want}"
        );
    }
}

#[test]
fn every_method_estimates_the_force_well_below_its_size() {
    // The default errors (gravity +1, angles +pi/16) and a torque error.
    let mut worst = Vec::new();
    for (mechanism, sensors) in [("four-bar", "encoder"), ("five-bar", "gyro-crank")] {
        let r = go(
            &json!({"mechanism": mechanism, "sensors": sensors, "duration": 30, "warmup": 5,
                          "modelErrors": {"torque": 1.0}}),
        );
        let w = warmup_step(&r);
        for (dof, reference) in r.history.truth.force.iter().enumerate() {
            let size = rms(reference[w..].iter().copied());
            for m in &r.methods {
                let err = m.rmse.force[dof];
                println!(
                    "{mechanism} {sensors} {} dof {dof}: force RMSE {err:.4} / reference RMS {size:.4} = {:.3}",
                    m.method.name(),
                    err / size
                );
                worst.push((
                    err / size,
                    format!("{mechanism} {sensors} {} dof {dof}", m.method.name()),
                ));
            }
        }
    }
    for (ratio, what) in &worst {
        // Measured (30 s): five-bar gyro-crank 0.05-0.15; four-bar encoder
        // 0.75 for errorEKF and AerrorEKF, 0.99 for AerrorEKF_SH, whose
        // paper rule lets psi_a fall and forget the force
        // (docs/ALGORITHMS.md, "AerrorEKF_SH"): no bound for that one.
        let bound = if what.starts_with("five-bar") {
            0.25
        } else if what.contains("AerrorEKF_SH") {
            continue;
        } else {
            0.85
        };
        assert!(
            *ratio < bound,
            "{what}: force RMSE / reference RMS = {ratio}"
        );
    }
}

#[test]
fn simulate_bad_is_simulate_of_the_hand_edited_description() {
    let mut d = serde_json::to_value(presets::four_bar()).unwrap();
    d["gravity"] = json!([0.0, -8.81]);
    d["dofs"][0]["angle"] = json!(PI / 3.0 + PI / 16.0);
    let path = std::env::temp_dir().join(format!("mbkf-identities-{}.json", std::process::id()));
    std::fs::write(&path, d.to_string()).unwrap();
    let out = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_mbkf"))
            .args(args)
            .output()
            .expect("runs mbkf");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let bad = out(&["simulate", "--model", "bad", "--duration", "2"]);
    let edited = out(&[
        "simulate",
        "--linkage",
        path.to_str().unwrap(),
        "--duration",
        "2",
    ]);
    let _ = std::fs::remove_file(&path);
    let parse = |t: &str| -> Vec<Vec<f64>> {
        t.lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let (a, b) = (parse(&bad), parse(&edited));
    assert_eq!(bad.lines().next(), edited.lines().next(), "same columns");
    assert_eq!(a.len(), 401);
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        for (c, (x, y)) in x.iter().zip(y).enumerate() {
            assert!(
                (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
                "row {k} column {c}: bad {x} vs edited description {y}"
            );
        }
    }
}

#[test]
fn a_shortened_model_bar_keeps_its_accelerometer_at_the_real_distance() {
    let s = Scenario::from_json(
        r#"{"sensors": "accelerometers", "modelErrors": {"bars": [{"bar": "crank", "lengthScale": 0.9}]}}"#,
    )
    .unwrap();
    let setup = Setup::new(&s).expect("assembles");
    let (model, truth) = (&setup.model, &setup.truth);
    let crank = model.bar_index("crank").unwrap();
    assert!((model.bars[crank].length - 0.9 * truth.bars[crank].length).abs() < 1e-12);
    // A consistent model state with motion, so every term of the reading acts.
    let mut st = MotionState::zeros(model.n());
    st.q.copy_from_slice(&model.initial_guess);
    let mut dy = Dynamics::new(model);
    dy.settle(model, &[2.0], &[0.0], &mut st).unwrap();
    let mut got = vec![0.0; setup.model_sensors.len()];
    setup.model_sensors.measure(&st, &mut got);
    // The reading is affine in the distance r: from r = 0 and r = 1 (both
    // on the shortened bar) to the real r.
    for (i, spec) in setup.model_sensors.specs.iter().enumerate() {
        let SensorSpec::Accelerometer { distance, .. } = spec else {
            panic!("accelerometers only");
        };
        assert_eq!(spec, &setup.truth_sensors.specs[i], "the real sensor");
        assert!(
            *distance > model.bars[crank].length,
            "beyond the model's crank tip"
        );
        let at = |r: f64| {
            let mut sp = spec.clone();
            if let SensorSpec::Accelerometer { distance, .. } = &mut sp {
                *distance = r;
            }
            let set = SensorSet::new(&[sp], model, setup.model_sensors.gravity).unwrap();
            let mut v = [0.0];
            set.measure(&st, &mut v);
            v[0]
        };
        let (a0, a1) = (at(0.0), at(1.0));
        let want = a0 + distance * (a1 - a0);
        let scaled = a0 + 0.9 * distance * (a1 - a0);
        assert!(
            (got[i] - want).abs() < 1e-9 * (1.0 + want.abs()),
            "sensor {i}: {} vs {want}",
            got[i]
        );
        assert!(
            (want - scaled).abs() > 1e-3,
            "sensor {i}: the test tells the two apart"
        );
    }
}

// ---------------------------------------------------------------------------
// Item 6: readings every k steps

#[test]
fn readings_every_three_steps_carry_the_noise_at_their_steps() {
    let every = 3;
    let text = json!({"mechanism": "four-bar", "sensors": "gyro-crank", "duration": 40, "warmup": 2,
                      "sampleEvery": every, "methods": ["errorEKF", "AerrorEKF"],
                      "filter": {"mlWindow": 200}});
    let r = go(&text);
    let s = Scenario::from_json(&text.to_string()).unwrap();
    let sims = mbkf::experiment::run::ThreeSimulations::new(
        Setup::new(&s).unwrap(),
        1,
        mbkf::experiment::run::OpenLoop::Skip,
        &mut NativeClock::default(),
    )
    .unwrap();
    let steps = sims.setup.steps;
    let zd = &r.history.truth.velocity[0];
    // A gyroscope on the grounded crank reads its DOF velocity.
    let noise = |shift: isize| {
        let errs: Vec<f64> = (1..=steps)
            .filter(|k| k % every == 0)
            .filter_map(|k| {
                let j = k as isize + shift;
                let o = sims.reading(k).expect("a reading at multiples of 3")[0];
                (j >= 0 && (j as usize) <= steps).then(|| o - zd[j as usize])
            })
            .collect();
        rms(errs.into_iter())
    };
    let at_readings = noise(0);
    assert!(
        (at_readings / GYROSCOPE_STD - 1.0).abs() < 0.05,
        "reading minus truth {at_readings} vs the gyroscope's std {GYROSCOPE_STD}"
    );
    for shift in [-1, 1] {
        let shifted = noise(shift);
        assert!(
            shifted > 3.0 * GYROSCOPE_STD,
            "shifted by {shift}: {shifted}"
        );
    }
    for k in 1..=steps {
        assert_eq!(sims.reading(k).is_some(), k % every == 0, "step {k}");
    }

    // The statistics count the readings at or after the warm-up step.
    let w = warmup_step(&r);
    let expected = (w..=steps).filter(|k| k % every == 0).count();
    let h = &r.history;
    for (m, mh) in r.methods.iter().zip(&h.methods) {
        let name = m.method.name();
        assert_eq!(m.innovation.samples, expected, "{name}");
        let inn: Vec<f64> = mh.innovation[0][w..]
            .iter()
            .copied()
            .filter(|v| !v.is_nan())
            .collect();
        assert_eq!(
            inn.len(),
            expected,
            "{name}: innovations recorded at the readings"
        );
        for (k, v) in mh.innovation[0].iter().enumerate() {
            assert_eq!(v.is_nan(), k == 0 || k % every != 0, "{name} step {k}");
        }
        assert!(lag1(&inn).is_finite());
        let truth = Truth {
            levels: [
                &h.truth.position,
                &h.truth.velocity,
                &h.truth.acceleration,
                &h.truth.force,
            ],
        };
        check_summary(m, mh, &truth, w);
    }
}

// ---------------------------------------------------------------------------
// Item 5: linkages beyond the presets

#[test]
fn the_presets_fed_as_custom_linkages_give_the_same_results() {
    for (mechanism, sensors) in [("four-bar", "gyro-coupler"), ("five-bar", "accelerometers")] {
        let preset = json!({"mechanism": mechanism, "sensors": sensors, "duration": 3, "warmup": 1,
                            "filter": {"mlWindow": 100, "shWindow": 100}});
        let mut custom = preset.clone();
        custom["mechanism"] = serde_json::to_value(presets::by_name(mechanism).unwrap()).unwrap();
        // A custom linkage has no tuned plant noise: the preset's.
        custom["filter"]["plantNoise"] =
            json!(mbkf::observers::tuned::random_walk(mechanism).unwrap());
        let (a, b) = (go(&preset), go(&custom));
        assert_eq!(a.labels, b.labels, "{mechanism}");
        // As JSON, where NaN (no reading) is null and equals itself;
        // shortest round-trip floats, so equal text is equal bits.
        let text = |r: &RunResult| serde_json::to_string(&r.history).unwrap();
        assert!(text(&a) == text(&b), "{mechanism}: bit-identical histories");
        for (x, y) in a.methods.iter().zip(&b.methods) {
            assert_eq!(x.rmse, y.rmse, "{mechanism} {}", x.method.name());
            assert_eq!(
                x.innovation.lag1_autocorrelation,
                y.innovation.lag1_autocorrelation
            );
        }
    }
}

#[path = "common/linkages.rs"]
mod linkages;

/// The observers on a linkage with three DOFs (the seven-bar of
/// `tests/common/linkages.rs`), an encoder on each crank: better than the encoders' own
/// noise, and far better than the model without observer.
#[test]
fn the_observers_follow_a_linkage_with_three_dofs() {
    let mech = serde_json::to_value(linkages::seven_bar()).unwrap();
    let sensors: Vec<_> = (0..3)
        .map(|dof| json!({"kind": "encoder", "dof": dof}))
        .collect();
    let r = go(
        &json!({"mechanism": mech, "sensors": sensors, "duration": 20, "warmup": 5,
                      "filter": {"plantNoise": 0.1, "mlWindow": 200, "shWindow": 200}}),
    );
    let w = warmup_step(&r);
    let h = &r.history;
    for m in &r.methods {
        for dof in 0..3 {
            let bad = rms(h.model.position[dof][w..]
                .iter()
                .zip(&h.truth.position[dof][w..])
                .map(|(a, b)| a - b));
            let est = m.rmse.position[dof];
            assert!(
                est < mbkf::model::sensors::ENCODER_STD,
                "{} dof {dof}: {est}",
                m.method.name()
            );
            assert!(
                est * 10.0 < bad,
                "{} dof {dof}: {est} vs model {bad}",
                m.method.name()
            );
        }
    }
}

/// Skipping the model's open-loop simulation changes nothing but its
/// history: every method's results are bit for bit those of the full run
/// (the truth, readings and reference force do not depend on it), and the
/// model's series are empty.
#[test]
fn a_run_without_the_open_loop_model_differs_only_in_its_history() {
    use mbkf::experiment::run::{run, run_with, OpenLoop};
    let text = json!({"mechanism": "five-bar", "sensors": "accelerometers", "duration": 6, "warmup": 1,
                      "modelErrors": {"onset": {"time": 2, "torque": 1.5}}});
    let s = Scenario::from_json(&text.to_string()).unwrap();
    let full = run(&s, 500, &mut NativeClock::default()).unwrap();
    let skipped = run_with(&s, 500, OpenLoop::Skip, &mut NativeClock::default()).unwrap();
    assert!(!full.history.model.position[0].is_empty());
    assert!(skipped.history.model.position.iter().all(Vec::is_empty));
    assert!(skipped.history.model.coordinates.iter().all(Vec::is_empty));
    let without_time = |r: &mbkf::experiment::run::RunResult| {
        let mut methods = serde_json::to_value(&r.methods).unwrap();
        for m in methods.as_array_mut().unwrap() {
            m.as_object_mut().unwrap().remove("observerSeconds");
            m.as_object_mut().unwrap().remove("costRatio");
        }
        let h = &r.history;
        let histories = serde_json::to_value((&h.time, &h.truth, &h.methods)).unwrap();
        (methods, histories)
    };
    assert_eq!(without_time(&skipped), without_time(&full));
}
