//! Benchmarks of the multibody core and the observers (run on demand:
//! `cargo bench`; figures in docs/PERFORMANCE.md).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use mbkf::experiment::run::{NativeClock, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, Scenario};
use mbkf::experiment::simulation::{simulate, Setup};
use mbkf::model::linkage::{presets, Dynamics, Linkage};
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
            &mut NativeClock::default(),
        )
        .unwrap();
        for method in mbkf::filter::PAPER_METHODS {
            group.bench_function(format!("{mechanism} {}", method.name()), |b| {
                b.iter_batched(
                    || sims.observer(method),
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

criterion_group!(benches, integrator, observers);
criterion_main!(benches);
