//! The linkage observer's step recomputed by hand: AerrorEKF_SH on the
//! four-bar (each sensor set) and the five-bar, ML windows 1-3, shaping window 3, a few
//! steps with the run's readings. Every quantity of the step is recomputed
//! here with plain nalgebra from the model's public pieces (the dynamics'
//! `A`, `B`, the trapezoidal step, the measurement Jacobian) and the
//! equations of docs/ALGORITHMS.md ("errorEKF with force estimation" to "AerrorEKF_SH"), written out again:
//!
//! - `F` from `A`, `B` ("Transition and covariance prediction"), `P- = F P F^T + diag(0, 0, q)`;
//! - `S = H P- H^T + R`, `K = P- H^T S^-1`, `x+ = K y`;
//! - `P+` in the Joseph form, symmetric, and close to `(I - K H) P-`;
//! - the ML sample `x+_i^2 + P+_ii - (F P F^T)_ii` over the last `N`
//!   corrections, its absolute value ("AerrorEKF");
//! - `rho` over the last 3 innovations, the dead band, `psi += K_j / |K_j|
//!   rho_j / n`, the clamp to [0, 1] ("The paper's rule");
//! - the force carried as `psi_a Qm` and corrected by `Mbar dzdd` (Eq. 13),
//!   the DOF coordinates moved by `dz`, `dzd`, `dzdd`.
//!
//! The covariance, plant noise, psi and force are carried by the test
//! itself; only the motion state before each step, and the force and psi
//! fed to the nonlinear pieces, are the filter's (equal to the test's to
//! rounding, which those pieces would amplify beyond 1e-12).

use mbkf::experiment::run::{observer_options, NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::model::linkage::{Dynamics, Kinematics};
use mbkf::observers::Method;
use nalgebra::{DMatrix, DVector};

#[path = "common/by_hand.rs"]
mod by_hand;
use by_hand::{adaptive_shaping_filter, close, close_matrix, predict, Prediction};

/// The shaping window of every case.
const SH_WINDOW: usize = 3;
/// Steps checked per case.
const STEPS: usize = 14;
/// The scenario: AerrorEKF_SH with ML window `ml`, shaping window 3 and a
/// threshold low enough (0.5 / sqrt(3)) that some autocorrelations pass the
/// dead band and some do not; psi starts inside (0, 1).
fn scenario(mechanism: &str, sensors: &str, ml: usize) -> Scenario {
    let text = format!(
        r#"{{"mechanism": "{mechanism}", "sensors": "{sensors}", "duration": 0.1,
            "warmup": 0.05, "seed": 4, "methods": ["AerrorEKF_SH"],
            "filter": {{"mlWindow": {}, "shWindow": {SH_WINDOW}, "initialPsi": 0.6,
                        "shThreshold": 0.5}}}}"#,
        // Scenarios take windows from 2 on; the filter takes 1 as well.
        ml.max(2)
    );
    Scenario::from_json(&text).expect("a valid scenario")
}

/// Lag-1 autocorrelation of `y` (Eq. 21), 0 below 3 values or without
/// variance.
fn lag1(y: &[f64]) -> f64 {
    let n = y.len();
    if n < 3 {
        return 0.0;
    }
    let mean = y.iter().sum::<f64>() / n as f64;
    let den: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let num: f64 = (1..n).map(|i| (y[i] - mean) * (y[i - 1] - mean)).sum();
    if den == 0.0 {
        0.0
    } else {
        num / den
    }
}

/// Which branches of the adaptive rules the steps went through, so that
/// the test cannot pass by never reaching them.
#[derive(Debug, Default)]
struct Coverage {
    dead_band: usize,
    moved: usize,
    clamped: usize,
    negative_ml_mean: usize,
}

/// `STEPS` steps of the filter with ML window `ml`, each recomputed by
/// hand; returns the worst relative deviation seen.
fn check_case(mechanism: &str, sensors: &str, ml: usize, coverage: &mut Coverage) -> f64 {
    let sc = scenario(mechanism, sensors, ml);
    let setup = Setup::new(&sc).expect("assembles");
    let sims = ThreeSimulations::new(setup, 1, OpenLoop::Simulate, &mut NativeClock::default())
        .expect("simulates");
    let mut options = observer_options(&sims.setup, Method::AERROR_EKF_SH);
    let add_ons = options.error_state_mut().expect("AerrorEKF_SH has add-ons");
    add_ons.adaptation = Some(ml);
    let shaping = add_ons.shaping.expect("AerrorEKF_SH shapes");
    let (l, sensors) = (&sims.setup.model, &sims.setup.model_sensors);
    let dt = sc.dt;
    let (g, m, nd) = (l.g(), sensors.len(), l.n_dependent());
    let n = 3 * g;

    let (mut kf, mut observer) = adaptive_shaping_filter(&sims, &options);

    // What the test carries itself.
    let mut p = kf.covariance().clone();
    let mut q = vec![options.plant_noise; g];
    let mut psi = vec![shaping.initial_psi; n];
    let mut force = vec![0.0; g];
    let mut ml_samples: Vec<Vec<f64>> = Vec::new();
    let mut innovations: Vec<Vec<f64>> = Vec::new();
    let r = DMatrix::from_diagonal(&DVector::from_iterator(
        m,
        sensors.stds.iter().map(|s| s * s),
    ));
    let mut worst = 0.0_f64;
    // One dynamics workspace for the run (`by_hand::predict`).
    let mut dy = Dynamics::new(l);

    for k in 1..=STEPS {
        let before = kf.model.clone();
        worst = worst.max(close(
            "force before the step",
            k,
            before.force(),
            &force,
            1e-9,
        ));

        worst = worst.max(close("psi before the step", k, kf.weights(), &psi, 1.0));
        // Eq. 20: only psi_a of the force carries over. The nonlinear
        // pieces (finite-difference Jacobians, the trapezoidal iteration)
        // take the filter's own force and psi, which equal the test's to
        // rounding (checked just above): a change in the last bit moves
        // their results by more than 1e-12.
        let carried: Vec<f64> = (0..g)
            .map(|i| before.force()[i] * kf.weights()[2 * g + i])
            .collect();
        let mine: Vec<f64> = (0..g).map(|i| force[i] * psi[2 * g + i]).collect();
        worst = worst.max(close("carried force", k, &carried, &mine, 1e-9));
        let Prediction {
            f,
            predicted,
            h,
            expected,
        } = predict(l, sensors, &mut dy, before.state(), &carried, dt);

        let propagated = &f * &p * f.transpose();
        let mut p_minus = propagated.clone();
        for i in 0..g {
            p_minus[(2 * g + i, 2 * g + i)] += q[i];
        }
        let o = sims.reading(k).expect("a reading every step");
        let y = DVector::from_iterator(m, (0..m).map(|j| o[j] - expected[j]));
        let s = &h * &p_minus * h.transpose() + &r;
        let gain = &p_minus * h.transpose() * s.clone().try_inverse().expect("S invertible");
        let x = &gain * &y;
        let ikh = DMatrix::identity(n, n) - &gain * &h;
        let p_plus = &ikh * &p_minus * ikh.transpose() + &gain * &r * gain.transpose();

        kf.step(Some(o)).expect("the filter steps");
        observer
            .step(Some(o), "by hand")
            .expect("the observer steps");

        worst = worst.max(close("innovation", k, kf.innovation(), y.as_slice(), 1e-9));
        worst = worst.max(close_matrix("K", k, kf.gain(), &gain));
        worst = worst.max(close("x+", k, kf.posterior(), x.as_slice(), 1e-12));
        worst = worst.max(close_matrix("P+ (Joseph)", k, kf.covariance(), &p_plus));
        let pk = kf.covariance();
        assert_eq!(pk, &pk.transpose(), "step {k}: P+ is symmetric");
        // With the optimal gain the Joseph form equals (I - K H) P-, which
        // the filter does not compute: agreement to rounding.
        let short_form = &ikh * &p_minus;
        for i in 0..n {
            for j in 0..n {
                let scale = (p_plus[(i, i)] * p_plus[(j, j)]).sqrt();
                assert!(
                    (pk[(i, j)] - short_form[(i, j)]).abs() <= 1e-9 * scale,
                    "step {k}: P+[{i},{j}] {} vs (I - K H) P- {}",
                    pk[(i, j)],
                    short_form[(i, j)]
                );
            }
        }
        // P+ is smaller than P- (the reading informs every observed state).
        for i in 0..n {
            assert!(pk[(i, i)] <= p_minus[(i, i)], "step {k}: P+[{i},{i}]");
        }

        // AerrorEKF: the ML sample over the last `ml` corrections, |mean|.
        let sample: Vec<f64> = (0..g)
            .map(|i| {
                let s = 2 * g + i;
                x[s] * x[s] + p_plus[(s, s)] - propagated[(s, s)]
            })
            .collect();
        ml_samples.push(sample);
        let window = &ml_samples[ml_samples.len().saturating_sub(ml)..];
        for i in 0..g {
            let mean = window.iter().map(|s| s[i]).sum::<f64>() / window.len() as f64;
            coverage.negative_ml_mean += usize::from(mean < 0.0);
            q[i] = mean.abs();
        }
        worst = worst.max(close("plant noise", k, kf.plant_noise(), &q, 1e-300));

        // The paper's rule: rho over the last n innovations, the dead band, the
        // step along each unit gain column, the clamp.
        innovations.push(y.iter().copied().collect());
        let recent = &innovations[innovations.len().saturating_sub(SH_WINDOW)..];
        let band = shaping.threshold / (recent.len() as f64).sqrt();
        for j in 0..m {
            let series: Vec<f64> = recent.iter().map(|v| v[j]).collect();
            let rho = lag1(&series);
            if rho.abs() < band {
                coverage.dead_band += 1;
                continue;
            }
            coverage.moved += 1;
            let column = gain.column(j);
            let norm = column.norm();
            for i in 0..n {
                psi[i] += column[i] / norm * rho / SH_WINDOW as f64;
            }
        }
        for v in psi.iter_mut() {
            if *v < 0.0 || *v > 1.0 {
                coverage.clamped += 1;
            }
            *v = v.clamp(0.0, 1.0);
        }
        worst = worst.max(close("psi", k, kf.weights(), &psi, 1.0));

        // Absorbing the correction: the DOF coordinates moved by the correction, the
        // force by Mbar dzdd at the corrected positions.
        let st = kf.model.state();
        for i in 0..g {
            let pairs = [
                (st.q[nd + i], predicted.q[nd + i] + x[i], "z"),
                (st.qd[nd + i], predicted.qd[nd + i] + x[g + i], "zd"),
                (st.qdd[nd + i], predicted.qdd[nd + i] + x[2 * g + i], "zdd"),
            ];
            for (got, want, what) in pairs {
                worst = worst.max(close(what, k, &[got], &[want], 1.0));
            }
        }
        let mut phi = vec![0.0; nd];
        Kinematics::constraints(l, &st.q, &mut phi);
        assert!(
            phi.iter().all(|v| v.abs() < 1e-9),
            "step {k}: corrected positions on the constraints: {phi:?}"
        );
        let mut at = st.clone();
        let mut dy2 = Dynamics::new(l);
        dy2.kinematics_at(l, &st.qd[nd..], &mut at)
            .expect("kinematics");
        let dzdd = x.rows(2 * g, g);
        let correction = &dy2.mbar * dzdd;
        for i in 0..g {
            force[i] = carried[i] + correction[i];
        }
        worst = worst.max(close("force", k, kf.model.force(), &force, 1e-9));

        // The run's observer: the same step.
        assert_eq!(observer.innovation(), kf.innovation(), "step {k}");
        assert_eq!(observer.plant_noise(), kf.plant_noise(), "step {k}");
        assert_eq!(observer.psi(), kf.weights(), "step {k}");
        assert_eq!(observer.force().unwrap(), kf.model.force(), "step {k}");
        assert_eq!(observer.state(), kf.model.state(), "step {k}");
        let mut diag = vec![0.0; n];
        observer.covariance_diagonal(&mut diag);
        let kd: Vec<f64> = (0..n).map(|i| kf.covariance()[(i, i)]).collect();
        assert_eq!(diag, kd, "step {k}");

        p = p_plus;
    }
    worst
}

#[test]
fn the_adaptive_shaping_step_with_the_paper_rule_is_its_equations() {
    let mut coverage = Coverage::default();
    // The four-bar with each sensor set; the five-bar (two DOFs: the
    // off-diagonal blocks of A, B and Mbar act) with two.
    let cases = ["accelerometers", "encoder", "gyro-crank", "gyro-coupler"]
        .map(|s| ("four-bar", s))
        .into_iter()
        .chain([("five-bar", "gyro-crank"), ("five-bar", "accelerometers")]);
    for (mechanism, sensors) in cases {
        for ml in 1..=3 {
            let worst = check_case(mechanism, sensors, ml, &mut coverage);
            println!(
                "{mechanism} {sensors}, ML window {ml}: largest relative deviation {worst:.1e}, {coverage:?}"
            );
        }
    }
    println!("{coverage:?}");
    // The steps went through every branch of the rules.
    assert!(coverage.dead_band > 0, "{coverage:?}");
    assert!(coverage.moved > 0, "{coverage:?}");
    assert!(coverage.clamped > 0, "{coverage:?}");
    assert!(coverage.negative_ml_mean > 0, "{coverage:?}");
}
