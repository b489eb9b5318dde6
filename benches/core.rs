//! Benchmarks of the multibody core and the observers (run on demand:
//! `cargo bench`; figures in docs/PERFORMANCE.md; the observers' ratios by
//! `scripts/bench-observers.sh`).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use mbkf::experiment::run::{NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::{simulate, Setup};
use mbkf::model::at_state::LinkageAt;
use mbkf::model::linkage::{presets, Dynamics, Linkage};
use mbkf::model::sensors::{named_set, MeasurementJacobian, SensorSet, SET_NAMES};
use mbkf::observers::{Method, Observer};
use nalgebra::DMatrix;
use std::hint::black_box;
use std::time::Duration;

fn linkages() -> Vec<Linkage> {
    vec![
        Linkage::new(&presets::four_bar()).unwrap(),
        Linkage::new(&presets::five_bar()).unwrap(),
    ]
}

fn integrator(c: &mut Criterion) {
    let mut group = c.benchmark_group("integrator");
    for l in linkages() {
        let name = l.description.name.clone();
        let s = Setup::initial_state(&l, "bench").unwrap();
        // A state in motion, 2 s into the run.
        let traj = simulate(&l, 0.005, 400, 400, None, "bench", &mut |_| true).unwrap();
        let mut from = s.clone();
        from.q.copy_from_slice(&traj.q[traj.n..2 * traj.n]);
        let mut dy = Dynamics::new(&l);
        let nd = l.n_dependent();
        let zd: Vec<f64> = traj.zd[400 * l.g()..401 * l.g()].to_vec();
        dy.settle(&l, &zd, &vec![0.0; l.g()], &mut from).unwrap();
        let mut to = from.clone();
        let ext = vec![0.0; l.g()];
        group.throughput(Throughput::Elements(1));
        group.bench_function(format!("{name} step"), |b| {
            b.iter(|| dy.step(&l, black_box(&from), &ext, 0.005, &mut to).unwrap())
        });
        assert!(to.q[nd].is_finite());
        group.throughput(Throughput::Elements(36_000));
        group.sample_size(10);
        group.bench_function(format!("{name} 180 s run"), |b| {
            b.iter(|| simulate(&l, 0.005, 36_000, 36_000, None, "bench", &mut |_| true).unwrap())
        });
        group.sample_size(100);
    }
    group.finish();
}

/// `A`, `B` and `H` (encoders, gyroscopes and accelerometers of the paper's
/// sets together) at a state in motion: the model-side cost of an observer
/// step besides the integrator.
fn jacobians(c: &mut Criterion) {
    let mut group = c.benchmark_group("jacobians");
    for l in linkages() {
        let name = l.description.name.clone();
        let (nd, g) = (l.n_dependent(), l.g());
        let traj = simulate(&l, 0.005, 400, 400, None, "bench", &mut |_| true).unwrap();
        let mut s = Setup::initial_state(&l, "bench").unwrap();
        s.q.copy_from_slice(&traj.q[traj.n..2 * traj.n]);
        let mut dy = Dynamics::new(&l);
        let zd: Vec<f64> = traj.zd[400 * g..401 * g].to_vec();
        let ext = vec![0.0; g];
        dy.settle(&l, &zd, &ext, &mut s).unwrap();
        let mut work = s.clone();
        let (mut a, mut b) = (DMatrix::zeros(g, g), DMatrix::zeros(g, g));
        group.bench_function(format!("{name} A, B"), |bench| {
            bench.iter(|| {
                dy.state_jacobians(&l, black_box(&s), &ext, &mut work, &mut a, &mut b)
                    .unwrap()
            })
        });
        let specs: Vec<_> = SET_NAMES
            .iter()
            .flat_map(|set| named_set(set, &l).unwrap())
            .collect();
        let sensors = SensorSet::new(&specs, &l, l.gravity).unwrap();
        let mut jac = MeasurementJacobian::new(&l, sensors.len());
        let mut h = DMatrix::zeros(sensors.len(), 3 * g);
        group.bench_function(format!("{name} H ({} readings)", sensors.len()), |bench| {
            bench.iter(|| {
                jac.compute(&sensors, &l, &mut dy, black_box(&s), &mut h)
                    .unwrap()
            })
        });
        assert!(s.q[nd].is_finite());
    }
    group.finish();
}

/// The sensor sets the observer benchmarks run on (of the paper's four).
const BENCH_SETS: [&str; 3] = ["encoder", "gyro-coupler", "accelerometers"];
/// Observer steps run before timing (the filters past their start).
const WARM_STEPS: usize = 1_000;
/// Observer steps per timed iteration.
const STEPS: usize = 400;

/// The three simulations of a preset's default scenario with a named sensor
/// set (40 s, its readings), the open loop skipped.
fn simulations(mechanism: &str, sensors: &str) -> ThreeSimulations {
    let scenario = Scenario {
        mechanism: Mechanism::Preset(mechanism.into()),
        sensors: Sensors::Named(sensors.into()),
        duration: 40.0,
        ..Scenario::default()
    };
    ThreeSimulations::new(
        Setup::new(&scenario).unwrap(),
        1000,
        OpenLoop::Skip,
        &mut NativeClock::default(),
    )
    .unwrap()
}

/// An observer of `method` after `WARM_STEPS` steps, or why it fails
/// before the end of the timed steps (a method that diverges on a sensor
/// set is left out of the benchmarks, with its error printed).
fn warm_observer(sims: &ThreeSimulations, method: Method) -> Result<Observer, String> {
    let mut obs = sims.observer(method).map_err(|e| e.to_string())?;
    for k in 1..=WARM_STEPS {
        obs.step(sims.reading(k), method.name())
            .map_err(|e| e.to_string())?;
    }
    let mut trial = obs.clone();
    for k in WARM_STEPS + 1..=WARM_STEPS + STEPS {
        trial
            .step(sims.reading(k), method.name())
            .map_err(|e| e.to_string())?;
    }
    Ok(obs)
}

/// One observer step of every method of `METHODS` (`STEPS` steps an
/// iteration, from a warm observer, on the same readings: the ratios to
/// errorEKF's are the figures, docs/PERFORMANCE.md, "The observer family"),
/// and the UKF's bare sigma-point propagation: per step, `4g + 1` x
/// (`LinkageAt::complete` + `LinkageAt::step`) from the points the UKF
/// draws around its estimate, each point with its own `LinkageAt`, as the
/// UKF's model does, without the filter's algebra.
fn observers(c: &mut Criterion) {
    for mechanism in presets::PAPER_NAMES {
        for set in BENCH_SETS {
            let sims = simulations(mechanism, set);
            let mut group = c.benchmark_group("observer step");
            group.throughput(Throughput::Elements(STEPS as u64));
            group.sample_size(10);
            group.warm_up_time(Duration::from_millis(300));
            group.measurement_time(Duration::from_secs(1));
            for method in Method::all() {
                let warm = match warm_observer(&sims, method) {
                    Ok(obs) => obs,
                    Err(e) => {
                        eprintln!(
                            "observer step/{mechanism} {set} {}: fails: {e}",
                            method.name()
                        );
                        continue;
                    }
                };
                group.bench_function(format!("{mechanism} {set} {}", method.name()), |b| {
                    b.iter_batched(
                        || warm.clone(),
                        |mut obs| {
                            for k in WARM_STEPS + 1..=WARM_STEPS + STEPS {
                                obs.step(sims.reading(k), method.name()).unwrap();
                            }
                            obs
                        },
                        BatchSize::LargeInput,
                    )
                });
            }
            group.finish();
            sigma_points(c, &sims, mechanism, set);
        }
    }
}

/// The bare propagation of the UKF's sigma points along its own estimate:
/// the points of steps `WARM_STEPS + 1 ..= WARM_STEPS + STEPS` (the mean's
/// consistent motion and `x +- sqrt((L + lambda) P_ii) e_i`, the diagonal
/// of the UKF's covariance: the points' spread, not their exact directions),
/// recorded from a UKF run, then propagated by `4g + 1` `LinkageAt`s.
fn sigma_points(c: &mut Criterion, sims: &ThreeSimulations, mechanism: &str, set: &str) {
    let ukf = Method::from_name("UKF").unwrap();
    let model = &sims.setup.model;
    let (g, nd) = (model.g(), model.n_dependent());
    let l = 2 * g;
    let a = &sims.setup.scenario.filter;
    let spread = a.ukf_alpha * a.ukf_alpha * (l as f64 + a.ukf_kappa);
    let mut obs = warm_observer(sims, ukf).unwrap();
    // Per step: the mean's motion (the start of every point's position
    // problem) and the 2L + 1 points.
    let mut means = Vec::with_capacity(STEPS);
    let mut points = Vec::with_capacity(STEPS);
    let mut diag = vec![0.0; 3 * g];
    for k in WARM_STEPS + 1..=WARM_STEPS + STEPS {
        let s = obs.state().clone();
        obs.covariance_diagonal(&mut diag);
        let mut x = s.q[nd..].to_vec();
        x.extend_from_slice(&s.qd[nd..]);
        let mut step = vec![x.clone()];
        for sign in [1.0, -1.0] {
            for i in 0..l {
                let mut p = x.clone();
                p[i] += sign * (spread * diag[i]).sqrt();
                step.push(p);
            }
        }
        means.push(s);
        points.push(step);
        obs.step(sims.reading(k), "UKF").unwrap();
    }
    assert_eq!(points[0].len(), 4 * g + 1);
    let at = LinkageAt::new(model.clone(), sims.setup.model_sensors.clone());
    let mut ats = vec![at; 4 * g + 1];
    let mut starts = vec![means[0].clone(); 4 * g + 1];
    let mut ends = starts.clone();
    let dt = sims.setup.scenario.dt;
    let mut group = c.benchmark_group("sigma points");
    group.throughput(Throughput::Elements(STEPS as u64));
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(300));
    group.measurement_time(Duration::from_secs(1));
    group.bench_function(
        format!("{mechanism} {set} {}x complete+step", 4 * g + 1),
        |b| {
            b.iter(|| {
                for (mean, step) in means.iter().zip(&points) {
                    for (i, x) in step.iter().enumerate() {
                        starts[i].q.copy_from_slice(&mean.q);
                        ats[i].complete(&x[..g], &x[g..], &mut starts[i]).unwrap();
                        ats[i].step(&starts[i], dt, &mut ends[i]).unwrap();
                    }
                }
                black_box(ends[0].q[nd])
            })
        },
    );
    group.finish();
}

criterion_group!(benches, integrator, jacobians, observers);
criterion_main!(benches);
