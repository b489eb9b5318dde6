//! The observers against the paper's claims, and the reference force.

use mbkf::experiment::run::{run, NativeClock, RunResult, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::Setup;
use mbkf::model::linkage::{Dynamics, MotionState};
use mbkf::observers::Method;

fn scenario(mechanism: &str, sensors: &str, duration: f64) -> Scenario {
    Scenario {
        mechanism: Mechanism::Preset(mechanism.into()),
        sensors: Sensors::Named(sensors.into()),
        duration,
        ..Scenario::default()
    }
}

fn go(s: &Scenario) -> RunResult {
    run(s, MAX_HISTORY_POINTS, &mut NativeClock::default()).unwrap()
}

/// RMSE per DOF of the model with errors against the ground truth, after
/// the warm-up, from the histories.
fn bad_model_rmse(r: &RunResult, level: usize) -> Vec<f64> {
    let h = &r.history;
    let pick = |m: &mbkf::experiment::run::Motion| match level {
        0 => m.position.clone(),
        1 => m.velocity.clone(),
        _ => m.acceleration.clone(),
    };
    let (t, b) = (pick(&h.truth), pick(&h.model));
    t.iter()
        .zip(&b)
        .map(|(t, b)| {
            let pairs: Vec<(f64, f64)> = h
                .time
                .iter()
                .zip(t.iter().zip(b))
                .filter(|(time, _)| **time >= r.scenario.warmup)
                .map(|(_, (t, b))| (*t, *b))
                .collect();
            (pairs.iter().map(|(t, b)| (t - b).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
        })
        .collect()
}

#[test]
fn every_method_corrects_the_bad_model_by_orders_of_magnitude() {
    for mechanism in ["four-bar", "five-bar"] {
        let r = go(&scenario(mechanism, "encoder", 60.0));
        let bad_pos = bad_model_rmse(&r, 0);
        let bad_vel = bad_model_rmse(&r, 1);
        for m in &r.methods {
            for (dof, (est, bad)) in m.rmse.position.iter().zip(&bad_pos).enumerate() {
                assert!(
                    est * 20.0 < *bad,
                    "{mechanism} {} dof {dof}: position {est} vs bad model {bad}",
                    m.method.name()
                );
                // The paper: better than the encoder's own noise.
                assert!(
                    *est < mbkf::study::paper_reference().encoder_std,
                    "{mechanism} {}: {est}",
                    m.method.name()
                );
            }
            for (est, bad) in m.rmse.velocity.iter().zip(&bad_vel) {
                assert!(
                    est * 10.0 < *bad,
                    "{mechanism} {}: velocity {est} vs {bad}",
                    m.method.name()
                );
            }
            assert!(m.rmse.force.iter().all(|f| f.is_finite()));
        }
    }
}

#[test]
fn gyroscopes_and_accelerometers_also_observe() {
    for (mechanism, sensors) in [("four-bar", "gyro-coupler"), ("five-bar", "accelerometers")] {
        let mut s = scenario(mechanism, sensors, 40.0);
        s.methods = vec![Method::AERROR_EKF_SH];
        let r = go(&s);
        let bad = bad_model_rmse(&r, 1);
        for (est, bad) in r.methods[0].rmse.velocity.iter().zip(&bad) {
            assert!(
                est * 10.0 < *bad,
                "{mechanism} {sensors}: velocity {est} vs {bad}"
            );
        }
    }
}

#[test]
fn shaping_whitens_the_five_bar_gyroscope_innovations() {
    let mut s = scenario("five-bar", "gyro-crank", 180.0);
    s.methods = vec![Method::ERROR_EKF, Method::AERROR_EKF_SH];
    let r = go(&s);
    let (e, sh) = (
        &r.methods[0].innovation.lag1_autocorrelation,
        &r.methods[1].innovation.lag1_autocorrelation,
    );
    for i in 0..2 {
        // Our errorEKF's autocorrelation is negative where the paper's is
        // positive (docs/RESULTS.md); whiteness compares magnitudes.
        assert!(
            sh[i].abs() * 2.0 < e[i].abs(),
            "sensor {i}: SH {} vs errorEKF {}",
            sh[i],
            e[i]
        );
    }
    // The run is exactly Table 5's (500, 500) cell of the reference table:
    // the agreement we have, per sensor.
    assert_eq!((s.filter.ml_window, s.filter.sh_window), (500, 500));
    let paper = mbkf::study::paper_reference();
    let table5 = paper
        .sweep("five-bar", "gyro-crank")
        .and_then(|t| t.lag1_at(500, 500))
        .expect("Table 5 has the (500, 500) cell");
    for (i, (ours, theirs)) in sh.iter().zip(&table5).enumerate() {
        assert!(
            (ours - theirs).abs() < 0.015,
            "sensor {i}: SH lag-1 {ours} vs the paper's {theirs}"
        );
    }
    // psi's acceleration part (the part that acts, Eq. 20) stays in [0, 1]
    // and moved away from its initial 0 where the innovation is coloured.
    let g = r.labels.dofs.len();
    let psi_a = &r.history.methods[1].psi[2 * g..3 * g];
    for (dof, p) in psi_a.iter().enumerate() {
        assert!(p.iter().all(|v| (0.0..=1.0).contains(v)), "dof {dof}");
        assert!(p.iter().any(|v| *v > 0.05), "dof {dof}: psi_a never left 0");
    }
}

#[test]
fn adaptation_estimates_a_plant_noise_and_errorekf_keeps_it() {
    let r = go(&scenario("four-bar", "encoder", 40.0));
    let h = &r.history.methods;
    let q0 = mbkf::observers::tuned::random_walk("four-bar").unwrap();
    assert!(h[0].plant_noise[0].iter().all(|v| *v == q0));
    let last = *h[1].plant_noise[0].last().unwrap();
    assert!(last > 0.0 && last.is_finite() && last != q0);
    // Same readings for every method: the innovations at step 1 agree to
    // the first correction.
    assert_eq!(h[0].innovation[0][1], h[1].innovation[0][1]);
}

#[test]
fn the_reference_force_of_a_gravity_error_is_rt_times_the_gravity_difference() {
    for mechanism in ["four-bar", "five-bar"] {
        let mut s = scenario(mechanism, "encoder", 2.0);
        s.methods = vec![Method::ERROR_EKF];
        s.warmup = 0.5;
        s.filter.ml_window = 100;
        s.filter.sh_window = 100;
        s.model_errors.initial_angle = 0.0;
        let r = go(&s);
        let setup = Setup::new(&s).unwrap();
        let (truth, model) = (&setup.truth, &setup.model);
        let mut dy = Dynamics::new(model);
        let g = model.g();
        for k in [0, 100, 399] {
            let mut st = MotionState::zeros(model.n());
            for (i, c) in r.history.truth.coordinates.iter().enumerate() {
                st.q[i] = c[k];
            }
            let zd: Vec<f64> = r.history.truth.velocity.iter().map(|v| v[k]).collect();
            dy.kinematics_at(model, &zd, &mut st).unwrap();
            for i in 0..g {
                let expected: f64 = (0..model.n())
                    .map(|c| dy.r[(c, i)] * (truth.gravity_force[c] - model.gravity_force[c]))
                    .sum();
                let got = r.history.truth.force[i][k];
                assert!(
                    (got - expected).abs() < 1e-8 * (1.0 + expected.abs()),
                    "{mechanism} step {k} dof {i}: {got} vs {expected}"
                );
            }
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_results() {
    let mut s = scenario("four-bar", "gyro-crank", 10.0);
    s.warmup = 1.0;
    let (a, b) = (go(&s), go(&s));
    for (x, y) in a.methods.iter().zip(&b.methods) {
        assert_eq!(x.rmse, y.rmse);
    }
    s.seed = 2;
    let c = go(&s);
    assert_ne!(a.methods[0].rmse, c.methods[0].rmse);
}

#[test]
fn readings_every_other_step_still_observe() {
    let mut s = scenario("four-bar", "encoder", 30.0);
    s.sample_every = 2;
    s.methods = vec![Method::ERROR_EKF];
    let r = go(&s);
    assert!(r.methods[0].rmse.position[0] < mbkf::model::sensors::ENCODER_STD);
    let inn = &r.history.methods[0].innovation[0];
    assert!(inn[1].is_nan() && inn[2].is_finite());
}

#[test]
fn an_onset_fault_is_tracked_by_the_force_estimate() {
    let mut s = scenario("four-bar", "gyro-crank", 40.0);
    s.model_errors.onset = Some(mbkf::experiment::scenario::Onset {
        time: 20.0,
        damping: 0.0,
        torque: 30.0,
    });
    let r = go(&s);
    let h = &r.history;
    let at = |t: f64| h.time.iter().position(|x| *x >= t).unwrap();
    // The reference force jumps by the torque; the estimates follow it.
    let jump = h.truth.force[0][at(20.5)] - h.truth.force[0][at(19.5)];
    assert!((jump - 30.0).abs() < 5.0, "reference jump {jump}");
    for (m, tracked) in h.methods.iter().zip([0.9, 0.9, 0.6]) {
        let (est, reference) = (&m.motion.force[0], &h.truth.force[0]);
        let bias = |a: f64, b: f64| {
            (at(a)..at(b)).map(|k| est[k] - reference[k]).sum::<f64>() / (at(b) - at(a)) as f64
        };
        let shift = bias(25.0, 40.0) - bias(10.0, 19.9);
        // The random-walk force model (errorEKF, AerrorEKF) follows a step
        // without bias; the shaping filter's psi < 1 leaks part of it.
        assert!(
            shift.abs() < (1.0 - tracked) * 30.0,
            "{}: bias moved by {shift} after the step",
            m.method.name()
        );
    }
}
