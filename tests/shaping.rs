//! The shaping rules: `paper` stays the default and the robust rule's
//! mechanics; the multi-seed aggregation. Statistics of the rules live in
//! docs/RESULTS.md, "The shaping rules: paper and robust", not
//! here.

use mbkf::experiment::run::{run, NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::Setup;
use mbkf::filter::{Shaping, ShapingRule};
use mbkf::observers::{ErrorStateOptions, Method, ObserverOptions, OwnOptions};
use mbkf::study::seeds::{parse_seeds, seeded_scenarios, SeedsStudy, Stat};

fn scenario(mechanism: &str, sensors: &str, duration: f64) -> Scenario {
    Scenario {
        mechanism: Mechanism::Preset(mechanism.into()),
        sensors: Sensors::Named(sensors.into()),
        duration,
        warmup: 1.0,
        ..Scenario::default()
    }
}

fn sims(sc: &Scenario) -> ThreeSimulations {
    let setup = Setup::new(sc).unwrap();
    let stride = setup.steps;
    ThreeSimulations::new(
        setup,
        stride,
        OpenLoop::Simulate,
        &mut NativeClock::default(),
    )
    .unwrap()
}

fn options(sims: &ThreeSimulations, rule: Option<ShapingRule>) -> ObserverOptions {
    options_frozen(sims, rule, false)
}

fn options_frozen(
    sims: &ThreeSimulations,
    rule: Option<ShapingRule>,
    frozen: bool,
) -> ObserverOptions {
    let f = &sims.setup.scenario.filter;
    ObserverOptions {
        plant_noise: sims.setup.plant_noise,
        initial_covariance: f.initial_covariance,
        own: OwnOptions::ErrorState(ErrorStateOptions {
            adaptation: Some(f.ml_window),
            shaping: rule.map(|rule| Shaping {
                window: f.sh_window,
                initial_psi: f.initial_psi,
                threshold: f.sh_threshold,
                rule,
                dt: sims.setup.scenario.dt,
                frozen,
            }),
            augmented: None,
        }),
    }
}

#[test]
fn the_default_rule_is_the_papers_and_an_unknown_rule_names_the_field() {
    assert_eq!(Scenario::default().filter.shaping_rule, ShapingRule::PAPER);
    let sc = Scenario::from_json(r#"{"filter": {"shapingRule": "robust"}}"#).unwrap();
    assert_eq!(sc.filter.shaping_rule, ShapingRule::ROBUST);
    let e = Scenario::from_json(r#"{"filter": {"shapingRule": "Robust"}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("filter.shapingRule"), "{e}");
    assert!(e.contains("paper") && e.contains("robust"), "{e}");
}

/// The robust rule only ever acts through psi_a: frozen at its neutral
/// start psi = 1 it is AerrorEKF exactly; unfrozen it moves psi_a (and
/// only psi_a) inside [1 - dt / 0.25 s, 1] and changes the estimate.
#[test]
fn a_frozen_robust_rule_is_aerrorekf_and_a_free_one_moves_only_psi_a() {
    for (mechanism, sensors) in [("four-bar", "encoder"), ("five-bar", "gyro-coupler")] {
        let s = sims(&scenario(mechanism, sensors, 6.0));
        let mut a = s
            .observer_with(Method::AERROR_EKF_SH, options(&s, None))
            .unwrap();
        let mut frozen = s
            .observer_with(
                Method::AERROR_EKF_SH,
                options_frozen(&s, Some(ShapingRule::ROBUST), true),
            )
            .unwrap();
        let mut free = s
            .observer_with(
                Method::AERROR_EKF_SH,
                options(&s, Some(ShapingRule::ROBUST)),
            )
            .unwrap();
        assert!(free.psi().iter().all(|&p| p == 1.0));
        let g = s.setup.model.g();
        let mut moved = false;
        for k in 1..=s.setup.steps {
            let o = s.reading(k);
            a.step(o, "AerrorEKF").unwrap();
            frozen.step(o, "frozen").unwrap();
            free.step(o, "robust").unwrap();
            assert_eq!(a.state().q, frozen.state().q, "{mechanism} step {k}");
            assert_eq!(
                a.force().unwrap(),
                frozen.force().unwrap(),
                "{mechanism} step {k}"
            );
            for (i, &p) in free.psi().iter().enumerate() {
                if i < 2 * g {
                    assert_eq!(p, 1.0, "{mechanism}: psi[{i}] is not psi_a");
                } else {
                    assert!((1.0 - 0.005 / 0.25 - 1e-15..=1.0).contains(&p), "psi {p}");
                    moved |= p < 1.0;
                }
            }
        }
        assert!(moved, "{mechanism} {sensors}: psi_a never left 1");
        assert_ne!(a.force().unwrap(), free.force().unwrap());
    }
}

/// The paper's rule does not see the robust one: with `paper` the options
/// carry the rule and the observer is the one of before (the fixture test
/// `wasm_fixture` pins its numbers); here, both rules differ from each
/// other and from AerrorEKF on the same readings.
#[test]
fn the_two_rules_are_different_observers() {
    let s = sims(&scenario("four-bar", "gyro-crank", 4.0));
    let mut obs: Vec<_> = [None, Some(ShapingRule::PAPER), Some(ShapingRule::ROBUST)]
        .into_iter()
        .map(|r| {
            s.observer_with(Method::AERROR_EKF_SH, options(&s, r))
                .unwrap()
        })
        .collect();
    for k in 1..=s.setup.steps {
        for o in &mut obs {
            o.step(s.reading(k), "x").unwrap();
        }
    }
    // The paper's rule starts at psi = 0 (initialPsi): the force is gone
    // after one step, and psi_a is far from the robust rule's.
    let psi_a = |o: &mbkf::observers::Observer| o.psi()[2];
    assert!(psi_a(&obs[1]) < 0.9, "{}", psi_a(&obs[1]));
    assert!(psi_a(&obs[2]) > 0.97, "{}", psi_a(&obs[2]));
    assert_ne!(obs[0].force().unwrap(), obs[1].force().unwrap());
    assert_ne!(obs[1].force().unwrap(), obs[2].force().unwrap());
}

#[test]
fn seeds_parse_as_a_count_or_a_list() {
    assert_eq!(parse_seeds("3").unwrap(), vec![1, 2, 3]);
    assert_eq!(parse_seeds("3, 7,11").unwrap(), vec![3, 7, 11]);
    for bad in ["0", "x", "1,,2", "2,2", "-1", "1001"] {
        let e = parse_seeds(bad).unwrap_err().to_string();
        assert!(e.contains("seeds"), "{bad}: {e}");
    }
}

#[test]
fn a_stat_is_the_mean_and_the_sample_std() {
    let s = Stat::of(vec![1.0, 2.0, 3.0, 4.0]);
    assert_eq!(s.mean, 2.5);
    // sqrt(((1.5^2 + 0.5^2) * 2) / 3)
    assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    assert_eq!(s.seeds, vec![1.0, 2.0, 3.0, 4.0]);
    assert_eq!(Stat::of(vec![7.0]).std, 0.0);
}

/// The study groups the runs by set, method and rule and keeps every
/// seed's value in the order of the seeds, whatever the order of the runs.
#[test]
fn seeds_aggregate_the_single_runs() {
    let mut base = scenario("four-bar", "gyro-crank", 3.0);
    base.methods = vec![Method::AERROR_EKF, Method::AERROR_EKF_SH];
    let seeds = [5, 2];
    let scenarios = seeded_scenarios(
        std::slice::from_ref(&base),
        &seeds,
        &[ShapingRule::PAPER, ShapingRule::ROBUST],
    );
    assert_eq!(scenarios.len(), 4);
    // The second rule runs AerrorEKF_SH alone.
    assert_eq!(scenarios[1].methods, vec![Method::AERROR_EKF_SH]);
    assert_eq!(scenarios[1].filter.shaping_rule, ShapingRule::ROBUST);
    let mut results: Vec<_> = scenarios
        .iter()
        .map(|sc| run(sc, 2, &mut NativeClock::default()).unwrap())
        .collect();
    results.reverse();
    let study = SeedsStudy::from_runs(&seeds, &results).unwrap();
    assert_eq!(study.rows.len(), 3);
    // Single runs of seed 5 and seed 2 (paper rule, all methods).
    let single = |seed: u32, rule| {
        let mut sc = base.clone();
        sc.seed = seed;
        sc.filter.shaping_rule = rule;
        run(&sc, 2, &mut NativeClock::default()).unwrap()
    };
    let (r5, r2) = (single(5, ShapingRule::PAPER), single(2, ShapingRule::PAPER));
    let rob5 = single(5, ShapingRule::ROBUST);
    let a = study
        .row("four-bar", "gyro-crank", Method::AERROR_EKF, None)
        .unwrap();
    let f5 = r5.methods[0].rmse.force[0];
    let f2 = r2.methods[0].rmse.force[0];
    assert_eq!(a.rmse.force[0].seeds, vec![f5, f2]);
    assert_eq!(a.rmse.force[0].mean, (f5 + f2) / 2.0);
    let l5 = r5.methods[0].innovation.lag1_autocorrelation[0];
    assert_eq!(a.lag1_autocorrelation[0].seeds[0], l5);
    let sh = study
        .row(
            "four-bar",
            "gyro-crank",
            Method::AERROR_EKF_SH,
            Some(ShapingRule::ROBUST),
        )
        .unwrap();
    let robust5 = rob5.methods[1].rmse.acceleration[0];
    assert_eq!(sh.rmse.acceleration[0].seeds[0], robust5);
    let q = sh.ratio_to(Method::AERROR_EKF, None).unwrap();
    assert_eq!(
        q.rmse.acceleration[0].seeds[0],
        robust5 / r5.methods[0].rmse.acceleration[0]
    );
    // A missing seed is an error naming the seeds.
    let e = SeedsStudy::from_runs(&[5, 2, 9], &results)
        .unwrap_err()
        .to_string();
    assert!(e.contains("seeds"), "{e}");
}

/// The window study over seeds keeps each seed's cell and errorEKF values.
#[test]
fn sweep_seeds_aggregate_the_single_sweeps() {
    use mbkf::study::run_sweep;
    use mbkf::study::seeds::SeedsSweep;
    let seeds = [3, 4];
    let sweeps: Vec<_> = seeds
        .iter()
        .map(|&seed| {
            let mut sc = mbkf::study::sweep_scenario("four-bar", "gyro-crank");
            sc.duration = 3.0;
            sc.warmup = 1.0;
            sc.seed = seed;
            run_sweep(&sc, &[50, 100], &[50], &mut NativeClock::default()).unwrap()
        })
        .collect();
    let sw = SeedsSweep::from_sweeps(&seeds, &sweeps).unwrap();
    let c = sw.cell(100, 50).unwrap();
    let v: Vec<f64> = sweeps
        .iter()
        .map(|s| s.cell(100, 50).unwrap().rmse.force[0])
        .collect();
    assert_eq!(c.rmse.force[0].seeds, v);
    let e: Vec<f64> = sweeps.iter().map(|s| s.error_ekf.rmse.force[0]).collect();
    assert_eq!(sw.error_ekf.rmse.force[0].seeds, e);
    let q = c.ratio_to_error_ekf.as_ref().unwrap();
    assert_eq!(q.force[0].seeds[1], v[1] / e[1]);
    // Sweeps of other seeds than announced are an error.
    assert!(SeedsSweep::from_sweeps(&[4, 3], &sweeps).is_err());
}
