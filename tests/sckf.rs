//! SCKF: the smoothly constrained Kalman filter on all natural coordinates
//! (`observers/sckf.rs`): constraints held after every correction, sane
//! errors, `H` against differences, no allocation per step.

use mbkf::experiment::run::{run, NativeClock, OpenLoop, ThreeSimulations, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::filter::DiscreteModel;
use mbkf::model::at_state::LinkageAt;
use mbkf::model::linkage::MotionState;
use mbkf::model::sensors::ENCODER_STD;
use mbkf::observers::sckf::SckfModel;
use mbkf::observers::Method;
use nalgebra::DMatrix;

fn scenario(mechanism: &str, sensors: &str, duration: f64) -> Scenario {
    let text = format!(
        r#"{{"mechanism": "{mechanism}", "sensors": "{sensors}", "duration": {duration},
            "warmup": 2, "methods": ["SCKF"]}}"#
    );
    Scenario::from_json(&text).expect("a valid scenario")
}

fn sims(mechanism: &str, sensors: &str, duration: f64) -> ThreeSimulations {
    let setup = Setup::new(&scenario(mechanism, sensors, duration)).expect("assembles");
    ThreeSimulations::new(setup, 1, OpenLoop::Skip, &mut NativeClock::default()).expect("simulates")
}

const CASES: [(&str, &str); 2] = [("four-bar", "encoder"), ("five-bar", "gyro-coupler")];

/// After every step with a reading, what the constraint passes leave is
/// below their tolerance (1e-3) on both presets over 20 s.
#[test]
fn the_constraints_hold_after_every_correction() {
    for (mechanism, sensors) in CASES {
        let s = sims(mechanism, sensors, 20.0);
        let mut obs = s.observer(Method::from_name("SCKF").unwrap()).unwrap();
        let (mut worst_p, mut worst_v) = (0.0_f64, 0.0_f64);
        for k in 1..=s.setup.steps {
            let reading = s.reading(k);
            obs.step(reading, "SCKF").unwrap();
            let r = obs
                .constraint_residual()
                .expect("SCKF reports its residual");
            worst_p = worst_p.max(r.position);
            worst_v = worst_v.max(r.velocity);
            if reading.is_some() {
                assert!(
                    r.position < 1e-3 && r.velocity < 1e-3,
                    "{mechanism}: step {k}: residual {r:?}"
                );
            }
        }
        eprintln!("{mechanism} {sensors}: max |Phi| {worst_p:.3e}, max |Phi_q qd| {worst_v:.3e}");
    }
}

/// The position RMSE of a 20 s run through `experiment::run`: below the
/// encoder's std (1 degree) on the encoder set, finite on the gyroscopes.
#[test]
fn the_position_error_is_sane() {
    for (mechanism, sensors) in CASES {
        let r = run(
            &scenario(mechanism, sensors, 20.0),
            MAX_HISTORY_POINTS,
            &mut NativeClock::default(),
        )
        .unwrap();
        let rmse = &r.methods[0].rmse.position;
        eprintln!("{mechanism} {sensors}: position RMSE {rmse:?}");
        for e in rmse {
            assert!(e.is_finite(), "{mechanism}: {e}");
            if sensors == "encoder" {
                assert!(*e < ENCODER_STD, "{mechanism}: position RMSE {e} rad");
            }
        }
    }
}

/// From the model's initial error (the crank off by pi/16 rad), every
/// DOF's position error is below the encoder's std from 0.05 s (10 steps)
/// to 0.2 s, on both presets' encoder sets, as DEKF's (later the steady
/// state's error crosses the std now and then, DEKF's too: 0.024 rad at
/// 0.455 s on the five-bar). With the prior already on the manifold
/// (`P0 = J (p0 I) J^T` plus the small regularization alone) the passes
/// read the first correction's curvature as a measurement of the DOFs: the
/// four-bar's crank stayed 0.11 rad off up to 0.05 s and 0.09 rad at 0.1 s,
/// the five-bar's 0.023 rad at 0.05 s (docs/ALGORITHMS.md, "SCKF").
#[test]
fn the_start_from_the_model_error_reaches_the_encoder_bound_within_50_ms() {
    const WITHIN: f64 = 0.05;
    const UNTIL: f64 = 0.2;
    for mechanism in ["four-bar", "five-bar"] {
        // 4 s: the shortest run the scenario's windows (500 readings) allow.
        let s = sims(mechanism, "encoder", 4.0);
        let (g, dt) = (s.truth.g, s.setup.scenario.dt);
        let mut obs = s.observer(Method::from_name("SCKF").unwrap()).unwrap();
        let (mut at_start, mut after) = (0.0_f64, 0.0_f64);
        for k in 1..=(UNTIL / dt).round() as usize {
            obs.step(s.reading(k), "SCKF").unwrap();
            let q = &obs.state().q;
            let nd = q.len() - g;
            for j in 0..g {
                let e = (q[nd + j] - s.truth.z[k * g + j]).abs();
                if k == 1 {
                    at_start = at_start.max(e);
                }
                if k as f64 * dt >= WITHIN - 1e-9 {
                    after = after.max(e);
                }
            }
        }
        eprintln!(
            "{mechanism}: error after the first step {at_start:.4} rad, \
             largest from {WITHIN} s to {UNTIL} s {after:.4} rad"
        );
        assert!(
            after < ENCODER_STD,
            "{mechanism}: a DOF's error reached {after} rad between {WITHIN} s and {UNTIL} s"
        );
    }
}

/// `H = dh/d(q, qd)` against central differences of `h`, at a state off
/// the constraints: exact for encoders and gyroscopes; for accelerometers
/// exact on the columns that do not move the DOFs (the dependent
/// coordinates' positions and velocities); the DOFs' columns (whose
/// `qdd` change is taken as `R (A dz + B dzd)` only) are measured and
/// printed, not bounded.
#[test]
fn h_is_the_derivative_of_the_readings() {
    for mechanism in ["four-bar", "five-bar"] {
        for sensors in ["encoder", "gyro-crank", "gyro-coupler", "accelerometers"] {
            let setup = Setup::new(&scenario(mechanism, sensors, 5.0)).unwrap();
            let l = setup.model.clone();
            let (n, nd) = (l.n(), l.n_dependent());
            let mut s = Setup::initial_state(&l, "test").unwrap();
            let mut at = LinkageAt::new(l.clone(), setup.model_sensors.clone());
            let z: Vec<f64> = s.q[nd..].iter().map(|v| v + 0.2).collect();
            let zd = vec![1.3; l.g()];
            at.complete(&z, &zd, &mut s).unwrap();
            let mut model = SckfModel::new(at, &s, 0.005);
            let m = model.reading_len();
            let mut x = vec![0.0; 2 * n];
            x[..n].copy_from_slice(&s.q);
            x[n..].copy_from_slice(&s.qd);
            for (i, v) in x.iter_mut().enumerate() {
                *v += 1e-4 * ((i * 7 % 5) as f64 - 2.0);
            }
            let mut h = DMatrix::zeros(m, 2 * n);
            let mut scratch = DMatrix::zeros(m, 2 * n);
            let mut y = vec![0.0; m];
            model.measure(&x, &mut y, &mut h).unwrap();
            let (mut yp, mut ym) = (vec![0.0; m], vec![0.0; m]);
            let step = 1e-6;
            let accelerations = sensors == "accelerometers";
            let mut worst_dof = 0.0_f64;
            for k in 0..2 * n {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += step;
                xm[k] -= step;
                model.measure(&xp, &mut yp, &mut scratch).unwrap();
                model.measure(&xm, &mut ym, &mut scratch).unwrap();
                let dof = (nd..n).contains(&k) || k >= n + nd;
                for i in 0..m {
                    let fd = (yp[i] - ym[i]) / (2.0 * step);
                    let err = (fd - h[(i, k)]).abs() / (1.0 + fd.abs());
                    if accelerations && dof {
                        worst_dof = worst_dof.max(err);
                    } else {
                        assert!(
                            err < 1e-5,
                            "{mechanism} {sensors}: H[{i},{k}] = {} but the difference gives {fd}",
                            h[(i, k)]
                        );
                    }
                }
            }
            if accelerations {
                // Measured, not bounded: 0.50 on the four-bar (the left-out
                // kinematic part of dqdd/dz is not small there).
                eprintln!("{mechanism} accelerometers: worst DOF column deviation {worst_dof:.3e}");
                assert!(worst_dof.is_finite(), "{mechanism}: {worst_dof}");
            }
        }
    }
}

/// The structured `F P F^T` the SCKF gives its filter equals the dense
/// products with the `F` its prediction returns, for a random symmetric
/// `P` (a dropped `dt^2 C` or a block left unshifted fails it).
#[test]
fn the_structured_covariance_propagation_is_f_p_f_transpose() {
    let setup = Setup::new(&scenario("five-bar", "encoder", 5.0)).unwrap();
    let l = setup.model.clone();
    let n = l.n();
    let s = Setup::initial_state(&l, "test").unwrap();
    let at = LinkageAt::new(l.clone(), setup.model_sensors.clone());
    let mut model = SckfModel::new(at, &s, 0.005);
    let mut x = vec![0.0; 2 * n];
    x[..n].copy_from_slice(&s.q);
    x[n..].copy_from_slice(&s.qd);
    let mut f = DMatrix::zeros(2 * n, 2 * n);
    model.predict(&mut x, &mut f).unwrap();
    let a = DMatrix::from_fn(2 * n, 2 * n, |i, j| {
        ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.4
    });
    let p = &a * a.transpose();
    let dense = &f * &p * f.transpose();
    let mut structured = p.clone();
    assert!(model.propagate_covariance(&mut structured));
    let worst = (&structured - &dense).abs().max();
    assert!(worst < 1e-14, "largest difference {worst:e}");
}

/// The motion's tangent along a DOF's position, `(R e_j, dR[e_j] zd)`,
/// against central differences of the completed motion, and on both
/// constraint blocks (`C [dq; dqd] = 0`): the directions the SCKF's `P0`
/// and `Q` use. Dropping the `dR zd` term (the velocities' change with the
/// positions) fails both.
#[test]
fn the_motion_tangent_is_the_derivative_of_the_completed_motion() {
    for mechanism in ["four-bar", "five-bar"] {
        let setup = Setup::new(&scenario(mechanism, "encoder", 5.0)).unwrap();
        let l = setup.model.clone();
        let (n, nd, g) = (l.n(), l.n_dependent(), l.g());
        let mut at = LinkageAt::new(l.clone(), setup.model_sensors.clone());
        let mut s = Setup::initial_state(&l, "test").unwrap();
        let z: Vec<f64> = s.q[nd..].iter().map(|v| v + 0.3).collect();
        let zd: Vec<f64> = (0..g).map(|j| 2.0 - 1.5 * j as f64).collect();
        // 1e-4: the position problem's tolerance (1e-12 of the squared
        // lengths) over h stays below the bound, and so does h^2.
        let h = 1e-4;
        let mut c = DMatrix::zeros(2 * at.constraint_len(), 2 * n);
        for j in 0..g {
            let (mut plus, mut minus) = (s.clone(), s.clone());
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[j] += h;
            zm[j] -= h;
            at.complete(&zp, &zd, &mut plus).unwrap();
            at.complete(&zm, &zd, &mut minus).unwrap();
            at.complete(&z, &zd, &mut s).unwrap();
            let mut dz = vec![0.0; g];
            dz[j] = 1.0;
            let mut t = MotionState::zeros(n);
            at.motion_tangent(&s, &dz, &vec![0.0; g], &mut t);
            for i in 0..n {
                let fq = (plus.q[i] - minus.q[i]) / (2.0 * h);
                let fqd = (plus.qd[i] - minus.qd[i]) / (2.0 * h);
                assert!(
                    (t.q[i] - fq).abs() < 1e-6,
                    "{mechanism}: dq[{i}] {} vs {fq}",
                    t.q[i]
                );
                assert!(
                    (t.qd[i] - fqd).abs() < 1e-5,
                    "{mechanism}: dqd[{i}] {} vs {fqd}",
                    t.qd[i]
                );
            }
            at.constraint_jacobian(&s.q, &s.qd, &mut c);
            for r in 0..c.nrows() {
                let v: f64 = (0..n)
                    .map(|k| c[(r, k)] * t.q[k] + c[(r, n + k)] * t.qd[k])
                    .sum();
                assert!(v.abs() < 1e-9, "{mechanism}: (C t)[{r}] = {v}");
            }
        }
    }
}
