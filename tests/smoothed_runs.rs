//! The fixed-interval smoother in the three-simulation test
//! (docs/ALGORITHMS.md, "The fixed-interval smoother"): on both presets and
//! the four sensor sets of the paper, every smoothing method's smoothed
//! RMSE is at most its filtered RMSE at every level and DOF; the smoothed
//! series run forward in time and end where the filter ends; a method
//! without a smoother is filtered only. `--nocapture` prints the gains.

use mbkf::experiment::levels::{Level, PerLevel};
use mbkf::experiment::result::{MethodSummary, SmoothedSummary};
use mbkf::experiment::run::{run, NativeClock, RunResult, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::observers::Method;

fn smoothing(mechanism: &str, sensors: &str, methods: Vec<Method>) -> Scenario {
    Scenario {
        mechanism: Mechanism::Preset(mechanism.into()),
        sensors: Sensors::Named(sensors.into()),
        methods,
        duration: 60.0,
        warmup: 10.0,
        smooth: true,
        ..Scenario::default()
    }
}

fn go(s: &Scenario) -> RunResult {
    run(s, MAX_HISTORY_POINTS, &mut NativeClock::default()).expect("the run")
}

/// (DOF, smoothed RMSE, filtered RMSE) of a method at a level.
fn per_dof<'a>(
    s: &'a SmoothedSummary,
    m: &'a MethodSummary,
    level: Level,
) -> impl Iterator<Item = (usize, f64, f64)> + 'a {
    let smoothed = s.rmse.level(level).iter();
    let filtered = m.rmse.level(level).iter();
    smoothed
        .zip(filtered)
        .enumerate()
        .map(|(dof, (&s, &f))| (dof, s, f))
}

/// Measured exceptions (docs/RESULTS.md, "Where the smoother cannot
/// win"): on the five-bar with gyroscopes on the cranks the
/// positions are only weakly observable (through gravity in the
/// dynamics), the model's wrong gravity leaves the adaptive methods a
/// constant position offset their covariance does not contain, and their
/// smoothed positions are 6-31 % worse than their filtered ones,
/// errorEKF_EJ's 0.03 % (seed 1). Without that model error they win:
/// [`where_the_filter_is_consistent_the_smoother_wins_on_the_weak_positions`].
const KNOWN_LOSSES: &[(&str, &str, &str, Level)] = &[
    ("five-bar", "gyro-crank", "AerrorEKF", Level::Position),
    ("five-bar", "gyro-crank", "AerrorEKF_SH", Level::Position),
    ("five-bar", "gyro-crank", "AerrorEKF_SHaug", Level::Position),
    ("five-bar", "gyro-crank", "errorEKF_EJ", Level::Position),
];

/// The paper's scenarios (180 s, statistics after 20 s), every smoothing
/// method. The methods with force states: smoothed <= filtered at every
/// level and DOF. Without force states (errorEKF_CF, EJ): where the
/// filter follows the motion (position RMSE below 0.05 rad), positions and
/// velocities smoothed <= filtered, and accelerations, which are the
/// model's dynamics at the smoothed state rather than smoothed states,
/// within 0.1 %.
#[test]
fn the_smoothed_rmse_is_at_most_the_filtered_on_every_paper_scenario() {
    let methods: Vec<Method> = Method::all().filter(|m| m.smooths()).collect();
    let mut losses = Vec::new();
    for mechanism in ["four-bar", "five-bar"] {
        for sensors in ["encoder", "gyro-crank", "gyro-coupler", "accelerometers"] {
            let mut sc = smoothing(mechanism, sensors, methods.clone());
            sc.duration = 180.0;
            sc.warmup = 20.0;
            let r = go(&sc);
            for m in &r.methods {
                let s = m.smoothed.as_ref().expect("a smoothing method smooths");
                let force_states = m.method.spec().estimates_force;
                let follows = m.rmse.position.iter().all(|&p| p < 0.05);
                let mut gains = Vec::new();
                for level in Level::ALL {
                    if !m.rmse.estimates(level) {
                        continue;
                    }
                    let known =
                        KNOWN_LOSSES.contains(&(mechanism, sensors, m.method.name(), level));
                    let slack = match (force_states, level) {
                        (true, _) => 1.0,
                        (false, Level::Acceleration) => 1.001,
                        (false, _) => 1.0,
                    };
                    for (dof, smoothed, filtered) in per_dof(s, m, level) {
                        gains.push(format!("{}[{dof}] {:.2}", level.key(), smoothed / filtered));
                        let checked = !known && (force_states || follows);
                        // NaN counts as a loss.
                        let within = smoothed <= slack * filtered;
                        if checked && !within {
                            losses.push(format!(
                                "{mechanism} {sensors} {} {} dof {dof}: smoothed {smoothed} > filtered {filtered}",
                                m.method.name(),
                                level.key()
                            ));
                        }
                    }
                }
                println!(
                    "{mechanism} {sensors} {}: {}",
                    m.method.name(),
                    gains.join(", ")
                );
            }
            for f in &r.failures {
                losses.push(format!(
                    "{mechanism} {sensors} {} failed: {}",
                    f.method.name(),
                    f.reason
                ));
            }
        }
    }
    assert!(losses.is_empty(), "{}", losses.join("\n"));
}

/// The gyro-crank sets without the model's gravity error, where the
/// adaptive filters' covariance matches their errors (docs/RESULTS.md,
/// "Where the smoother cannot win"): their smoothed positions, the weakly
/// observable level that loses in the paper's scenarios, are below the
/// filtered ones on every DOF (measured 0.53-0.71 on seed 1), and so are
/// the velocities.
#[test]
fn where_the_filter_is_consistent_the_smoother_wins_on_the_weak_positions() {
    let methods = vec![Method::AERROR_EKF, Method::AERROR_EKF_SH];
    let mut losses = Vec::new();
    for mechanism in ["four-bar", "five-bar"] {
        let mut sc = smoothing(mechanism, "gyro-crank", methods.clone());
        sc.duration = 180.0;
        sc.warmup = 20.0;
        sc.model_errors.gravity = 0.0;
        let r = go(&sc);
        assert!(r.failures.is_empty(), "{:?}", r.failures);
        for m in &r.methods {
            let s = m.smoothed.as_ref().expect("a smoothing method smooths");
            for level in [Level::Position, Level::Velocity] {
                for (dof, smoothed, filtered) in per_dof(s, m, level) {
                    let ratio = smoothed / filtered;
                    println!(
                        "{mechanism} {} {} [{dof}] {ratio:.2}",
                        m.method.name(),
                        level.key()
                    );
                    // NaN counts as a loss.
                    if ratio.is_nan() || ratio >= 0.9 {
                        losses.push(format!(
                            "{mechanism} {} {} dof {dof}: smoothed/filtered {ratio}",
                            m.method.name(),
                            level.key()
                        ));
                    }
                }
            }
        }
    }
    assert!(losses.is_empty(), "{}", losses.join("\n"));
}

/// The backward pass visits the steps from the last: the recorded series
/// are put back in time order. At the last step the smoother is the
/// filter (`e_N = m_N`); at the first it is not.
#[test]
fn the_smoothed_series_run_forward_and_end_at_the_filter() {
    for mechanism in ["four-bar", "five-bar"] {
        let r = go(&smoothing(
            mechanism,
            "encoder",
            vec![Method::ERROR_EKF, Method::from_name("errorEKF_CF").unwrap()],
        ));
        for mh in &r.history.methods {
            let sh = mh.smoothed.as_ref().expect("smoothed series");
            let pairs = [
                (&sh.motion.position, &mh.motion.position),
                (&sh.motion.velocity, &mh.motion.velocity),
                (&sh.motion.acceleration, &mh.motion.acceleration),
                (&sh.motion.force, &mh.motion.force),
            ];
            for (smoothed, filtered) in pairs {
                assert_eq!(smoothed.len(), filtered.len());
                for (s, f) in smoothed.iter().zip(filtered) {
                    assert_eq!(
                        s.len(),
                        f.len(),
                        "{}: one sample per recorded step",
                        mh.method.name()
                    );
                    let (last_s, last_f) = (s[s.len() - 1], f[f.len() - 1]);
                    assert!(
                        (last_s - last_f).abs() <= 1e-9 * last_f.abs().max(1.0),
                        "{} at the last step: smoothed {last_s}, filtered {last_f}",
                        mh.method.name()
                    );
                }
            }
            // A step after the start, where the filter has not yet
            // converged and the smoother knows the whole record.
            let k = 10;
            let (s, f) = (sh.motion.position[0][k], mh.motion.position[0][k]);
            assert!(
                (s - f).abs() > 1e-6,
                "{}: smoothed {s} = filtered {f} at step {k}",
                mh.method.name()
            );
            assert_eq!(sh.covariance.len(), 3 * r.labels.dofs.len());
        }
    }
}

#[test]
fn a_method_without_a_smoother_is_filtered_only() {
    let r = go(&smoothing(
        "four-bar",
        "encoder",
        vec![Method::ERROR_EKF, Method::from_name("UKF").unwrap()],
    ));
    let ukf = &r.methods[1];
    assert!(ukf.smoothed.is_none() && r.history.methods[1].smoothed.is_none());
    assert!(r.methods[0].smoothed.is_some());
}
