//! Benchmarks of the multibody core and the observers (run on demand:
//! `cargo bench`; figures in docs/PERFORMANCE.md).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use mbkf::experiment::run::{NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, Scenario};
use mbkf::experiment::simulation::{simulate, Setup};
use mbkf::model::linkage::{presets, Dynamics, Linkage};
use mbkf::model::sensors::{named_set, MeasurementJacobian, SensorSet, SET_NAMES};
use nalgebra::DMatrix;
use std::hint::black_box;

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

fn observers(c: &mut Criterion) {
    let mut group = c.benchmark_group("observer");
    const STEPS: usize = 2_000;
    group.throughput(Throughput::Elements(STEPS as u64));
    group.sample_size(20);
    for mechanism in ["four-bar", "five-bar"] {
        let scenario = Scenario {
            mechanism: Mechanism::Preset(mechanism.into()),
            duration: 40.0,
            ..Scenario::default()
        };
        let sims = ThreeSimulations::new(
            Setup::new(&scenario).unwrap(),
            1000,
            OpenLoop::Skip,
            &mut NativeClock::default(),
        )
        .unwrap();
        for method in mbkf::observers::PAPER_METHODS {
            group.bench_function(format!("{mechanism} {}", method.name()), |b| {
                b.iter_batched(
                    || sims.observer(method).unwrap(),
                    |mut obs| {
                        for k in 1..=STEPS {
                            obs.step(sims.reading(k), method.name()).unwrap();
                        }
                        obs
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, integrator, jacobians, observers);
criterion_main!(benches);
