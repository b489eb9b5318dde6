//! Per-method filter values (`filter.plantNoise`, `filter.readingTime`:
//! a number or an object keyed by method name) and the tuning on any
//! scenario (src/study/tuning/: the coarse-to-fine search, the score
//! against the scenario's own values, the innovations' likelihood on
//! recorded readings; docs/ALGORITHMS.md, "Tuning on any scenario").

use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::readings;
use mbkf::experiment::run::{run, NativeClock, OpenLoop, Rmse, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, PerMethod, Scenario};
use mbkf::experiment::simulation::Gaussian;
use mbkf::filter::KalmanFilter;
use mbkf::model::linkage::presets;
use mbkf::observers::cekf::ReadingTimes;
use mbkf::observers::{tuned, Method};
use mbkf::study::compare::run_compare_scenario;
use mbkf::study::tuning::likelihood::{check_sensors_read, outcomes_on_readings};
use mbkf::study::tuning::scenario::{
    merge_patch, outcomes_of, tune_scenario, Measure, Outcome, ScenarioSearch,
};
use mbkf::study::tuning::search::{LogSearch, MAX_RUNS};
use nalgebra::{DMatrix, DVector};
use serde_json::json;

#[path = "common/linear.rs"]
mod linear;
use linear::{system, Linear};

fn m(name: &str) -> Method {
    Method::from_name(name).unwrap()
}

fn scenario(v: serde_json::Value) -> Scenario {
    Scenario::from_json(&v.to_string()).unwrap()
}

/// The problems of a scenario as (path, message).
fn problems(v: serde_json::Value) -> Vec<(String, String)> {
    let sc = match Scenario::parse(&v.to_string()) {
        Ok(sc) => sc,
        Err(fe) => return vec![(fe.path, fe.message)],
    };
    match CheckedScenario::new(&sc) {
        Ok(_) => Vec::new(),
        Err(mbkf::Error::Invalid(list)) => list.into_iter().map(|f| (f.path, f.message)).collect(),
        Err(e) => panic!("{e}"),
    }
}

fn short(extra: serde_json::Value) -> serde_json::Value {
    let mut v = json!({"mechanism": "pendulum", "duration": 10.0, "warmup": 2.0});
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    v
}

#[test]
fn per_method_values_parse_and_round_trip() {
    let sc = scenario(short(json!({
        "methods": ["errorEKF", "DEKF", "CEKF"],
        "filter": {"plantNoise": {"DEKF": 0.5, "errorEKF": 0.01}, "readingTime": {"CEKF": 7.0}},
    })));
    assert_eq!(
        sc.filter.plant_noise,
        Some(PerMethod::Each(vec![
            (m("DEKF"), 0.5),
            (m("errorEKF"), 0.01)
        ]))
    );
    let text = sc.to_json();
    assert_eq!(Scenario::from_json(&text).unwrap(), sc);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        v["filter"]["plantNoise"],
        json!({"DEKF": 0.5, "errorEKF": 0.01})
    );
    // A number stays a number.
    let sc = scenario(short(
        json!({"filter": {"plantNoise": 0.01, "readingTime": 3}}),
    ));
    assert_eq!(sc.filter.plant_noise, Some(PerMethod::All(0.01)));
    assert_eq!(sc.filter.reading_time, Some(PerMethod::All(3.0)));
    let v: serde_json::Value = serde_json::from_str(&sc.to_json()).unwrap();
    assert_eq!(v["filter"]["plantNoise"], json!(0.01));
    assert_eq!(v["filter"]["readingTime"], json!(3.0));
}

#[test]
fn bad_per_method_values_are_errors_at_their_field() {
    let p = problems(short(
        json!({"filter": {"plantNoise": {"errorEKF": 0.1, "DEKFX": 1.0}}}),
    ));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].0, "filter.plantNoise.DEKFX", "{p:?}");
    assert!(
        p[0].1.contains("unknown variant `DEKFX`") && p[0].1.contains("`UKF`"),
        "{p:?}"
    );

    let twice = r#"{"filter": {"plantNoise": {"errorEKF": 0.1, "errorEKF": 1.0}}}"#;
    let fe = Scenario::parse(twice).unwrap_err();
    assert_eq!(fe.path, "filter.plantNoise.errorEKF", "{fe:?}");
    assert!(fe.message.contains("errorEKF is given twice"), "{fe:?}");

    // Every problem at once, each at its key.
    let p = problems(short(json!({
        "methods": ["errorEKF", "AerrorEKF"],
        "filter": {
            "plantNoise": {"DEKF": 0.1, "errorEKF": 0.0, "AerrorEKF": 2e6},
            "readingTime": {"errorEKF": 10.0, "CEKF": 10.0},
        },
    })));
    let at = |path: &str| -> String {
        p.iter()
            .filter(|(q, _)| q == path)
            .map(|(_, msg)| msg.clone())
            .collect::<Vec<_>>()
            .join(" | ")
    };
    assert!(
        at("filter.plantNoise.DEKF").contains("not a method of the scenario (errorEKF, AerrorEKF)"),
        "{p:?}"
    );
    assert!(at("filter.plantNoise.errorEKF").contains("> 0"), "{p:?}");
    assert!(
        at("filter.plantNoise.AerrorEKF").contains("1000000"),
        "{p:?}"
    );
    assert!(
        at("filter.readingTime.errorEKF").contains("takes no reading time (only CEKF, CEKF_TR do)"),
        "{p:?}"
    );
    assert!(
        at("filter.readingTime.CEKF").contains("not a method of the scenario"),
        "{p:?}"
    );
    assert_eq!(p.len(), 5, "{p:?}");

    // A custom linkage needs a value for each of its methods.
    let pendulum = serde_json::to_value(presets::by_name("pendulum").unwrap()).unwrap();
    let p = problems(short(json!({
        "mechanism": pendulum,
        "methods": ["errorEKF", "DEKF", "UKF"],
        "filter": {"plantNoise": {"errorEKF": 0.01}},
    })));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].0, "filter.plantNoise");
    assert!(p[0].1.contains("gives no value for DEKF, UKF"), "{p:?}");
}

/// Its own key, else the number, else the tuned default.
#[test]
fn each_method_resolves_its_own_key_then_the_number_then_the_default() {
    let setup = |filter: serde_json::Value| {
        CheckedScenario::new(&scenario(json!({
            "mechanism": "four-bar",
            "methods": ["errorEKF", "AerrorEKF", "DEKF", "CEKF", "CEKF_TR"],
            "filter": filter,
        })))
        .unwrap()
    };
    let s = setup(
        json!({"plantNoise": {"DEKF": 0.5, "AerrorEKF": 0.25}, "readingTime": {"CEKF": 7.0}}),
    );
    assert_eq!(s.plant_noise_of(m("DEKF")), 0.5);
    assert_eq!(s.plant_noise_of(m("AerrorEKF")), 0.25);
    assert_eq!(
        s.plant_noise_of(m("errorEKF")),
        tuned::random_walk("four-bar").unwrap()
    );
    assert_eq!(
        s.plant_noise_of(m("CEKF")),
        tuned::intensity("four-bar", m("CEKF")).unwrap()
    );
    assert_eq!(s.reading_times_of(m("CEKF")), ReadingTimes::all(7.0));
    let s0 = setup(json!({}));
    assert_eq!(
        s.reading_times_of(m("CEKF_TR")),
        s0.reading_times_of(m("CEKF_TR"))
    );
    let s = setup(json!({"plantNoise": 0.2, "readingTime": 3.0}));
    for name in ["errorEKF", "AerrorEKF", "DEKF", "CEKF"] {
        assert_eq!(s.plant_noise_of(m(name)), 0.2, "{name}");
    }
    assert_eq!(s.reading_times_of(m("CEKF_TR")), ReadingTimes::all(3.0));
}

/// A number is every method's value: the same results as the object that
/// gives each method that number.
#[test]
fn a_number_is_the_object_with_it_for_every_method() {
    let methods = json!(["errorEKF", "AerrorEKF_SH", "errorEKF_SHaug", "DEKF", "CEKF"]);
    let number =
        short(json!({"methods": methods, "filter": {"plantNoise": 0.02, "readingTime": 5.0}}));
    let object = short(json!({"methods": methods, "filter": {
        "plantNoise": {"errorEKF": 0.02, "AerrorEKF_SH": 0.02, "errorEKF_SHaug": 0.02, "DEKF": 0.02, "CEKF": 0.02},
        "readingTime": {"CEKF": 5.0},
    }}));
    let a = run(&scenario(number), 100, &mut NativeClock::default()).unwrap();
    let b = run(&scenario(object), 100, &mut NativeClock::default()).unwrap();
    assert_eq!(a.methods.len(), 5);
    for (x, y) in a.methods.iter().zip(&b.methods) {
        let (r, q) = (&x.rmse, &y.rmse);
        assert_eq!(r.position, q.position, "{:?}", x.method);
        assert_eq!(r.velocity, q.velocity, "{:?}", x.method);
        assert_eq!(r.acceleration, q.acceleration, "{:?}", x.method);
    }
}

/// The search with the innovations' likelihood as its score, on a linear
/// system whose last state is a random walk of known variance: the
/// likelihood's minimum is the true variance, found within half a decade.
#[test]
fn the_likelihood_search_recovers_the_true_noise_of_a_linear_system() {
    let dt = 0.01;
    let (a, c, std) = system(dt);
    let steps = 6000;
    for q_true in [1e-3f64, 0.3, 20.0] {
        // The system: x' = A x + (0, 0, w), w ~ N(0, q_true); y = C x + v.
        let mut noise = Gaussian::new(7);
        let mut x = DVector::from_column_slice(&[0.1, 0.0, 0.0]);
        let mut readings = Vec::new();
        for _ in 0..steps {
            x = &a * &x;
            x[2] += q_true.sqrt() * noise.sample();
            let y = &c * &x;
            readings.push([
                y[0] + std[0] * noise.sample(),
                y[1] + std[1] * noise.sample(),
            ]);
        }
        let nll = |q: f64| -> Result<f64, String> {
            let model = Linear::new(&a, &c, &std, DVector::zeros(3));
            let mut kf = KalmanFilter::new(model, (), DMatrix::identity(3, 3), vec![q]);
            let mut sum = 0.0;
            for (k, y) in readings.iter().enumerate() {
                kf.step(Some(y))?;
                let s = kf.innovation_statistics().ok_or("no statistics")?;
                if k >= 500 {
                    sum += s.log_det + s.normalized;
                }
            }
            Ok(sum)
        };
        let mut search = LogSearch::new(1e-4, 1e4);
        loop {
            let round = search.next_round();
            if round.is_empty() {
                break;
            }
            for q in round {
                search.record(q, nll(q));
            }
        }
        let best = search.best().unwrap();
        assert!(search.tried.len() <= MAX_RUNS);
        assert!(
            (best / q_true).log10().abs() <= 0.5,
            "true {q_true}, chosen {best}"
        );
    }
}

/// Runs a batch one scenario after the other.
fn in_sequence(batch: &[Scenario]) -> mbkf::Result<Vec<Vec<Outcome>>> {
    batch
        .iter()
        .map(|sc| run_compare_scenario(sc, &mut NativeClock::default()).map(|r| outcomes_of(&r)))
        .collect()
}

/// On a custom linkage (the pendulum written out, a second bar's body
/// heavier in the model) with a poor starting plant noise, the values
/// chosen on seed 1 beat the start on the judging seeds.
#[test]
fn tuning_on_a_custom_linkage_beats_the_start_on_the_judging_seeds() {
    let linkage = serde_json::to_value(presets::by_name("crank-rocker").unwrap()).unwrap();
    let sc = scenario(json!({
        "mechanism": linkage,
        "sensors": "encoder",
        "methods": ["errorEKF", "DEKF"],
        "duration": 20.0,
        "warmup": 4.0,
        "filter": {"plantNoise": {"errorEKF": 10.0, "DEKF": 1e-3}},
    }));
    assert!(matches!(sc.mechanism, Mechanism::Custom(_)));
    let mut search = ScenarioSearch::new(&sc, &[], false).unwrap();
    let t = tune_scenario(&mut search, &mut in_sequence).unwrap();
    assert_eq!(t.score, "rmse");
    assert_eq!(t.methods.len(), 2);
    for mt in &t.methods {
        let name = mt.method.name();
        assert!(mt.plant_noise.tried.len() <= MAX_RUNS, "{name}");
        assert_eq!(mt.judged.len(), 9, "{name}");
        let judged = mt.judged_score.as_ref().unwrap();
        assert!(judged.mean < 0.95, "{name}: judged {}", judged.mean);
        assert_eq!(
            t.patch["filter"]["plantNoise"][name],
            json!(mt.plant_noise.chosen)
        );
    }
    // The patch applied: the scenario then runs with the chosen values.
    let mut file = serde_json::to_value(&sc).unwrap();
    merge_patch(&mut file, &t.patch, &sc.methods);
    let tuned = CheckedScenario::new(&scenario(file)).unwrap();
    for mt in &t.methods {
        assert_eq!(tuned.plant_noise_of(mt.method), mt.plant_noise.chosen);
    }
}

fn some_rmse() -> Rmse {
    Rmse {
        position: vec![1.0],
        velocity: vec![1.0],
        acceleration: vec![1.0],
        force: vec![1.0],
        not_estimated: Vec::new(),
    }
}

/// Every value failing is an error at the method's field that lists each
/// value's failure; a reference that fails on the tuning seed names it.
#[test]
fn every_value_failing_is_an_error_listing_each_failure() {
    let sc = scenario(short(json!({"methods": ["errorEKF", "DEKF"]})));
    let base = sc.filter.plant_noise.clone();
    let mut search = ScenarioSearch::new(&sc, &[], false).unwrap();
    // The references run; every DEKF trial diverges.
    let mut run = |batch: &[Scenario]| -> mbkf::Result<Vec<Vec<Outcome>>> {
        Ok(batch
            .iter()
            .map(|s| {
                s.methods
                    .iter()
                    .map(|&meth| {
                        if s.filter.plant_noise == base || meth == m("errorEKF") {
                            Ok(Measure::Rmse(some_rmse()))
                        } else {
                            Err("at t = 1.000 s: diverged".to_string())
                        }
                    })
                    .collect()
            })
            .collect())
    };
    let e = tune_scenario(&mut search, &mut run)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("filter.plantNoise.DEKF: every value tried failed"),
        "{e}"
    );
    for v in ["1e-4", "1e-2", "1e0", "1e2", "1e4"] {
        assert!(
            e.contains(&format!("{v}: at t = 1.000 s: diverged")),
            "{v}: {e}"
        );
    }

    let mut search = ScenarioSearch::new(&sc, &[], false).unwrap();
    let mut failing = |batch: &[Scenario]| -> mbkf::Result<Vec<Vec<Outcome>>> {
        Ok(batch
            .iter()
            .map(|s| {
                // The references fail; every trial runs.
                s.methods
                    .iter()
                    .map(|_| match s.filter.plant_noise == base {
                        true => Err("diverged".to_string()),
                        false => Ok(Measure::Rmse(some_rmse())),
                    })
                    .collect()
            })
            .collect())
    };
    let e = tune_scenario(&mut search, &mut failing)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the scenario's own values, the reference of the tuning, fail"),
        "{e}"
    );
}

/// A method to tune must be one of the scenario's.
#[test]
fn only_the_scenarios_methods_are_tuned() {
    let sc = scenario(short(json!({"methods": ["errorEKF"]})));
    let e = ScenarioSearch::new(&sc, &[m("DEKF")], false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("methods: DEKF is not a method of the scenario (errorEKF)"),
        "{e}"
    );
}

/// The readings of a run of `sc` as the CSV `mbkf run --readings-out`
/// writes, without the truth.
fn recorded(sc: &Scenario) -> Vec<u8> {
    let setup = CheckedScenario::new(sc).unwrap();
    let sims =
        ThreeSimulations::new(setup, 1, OpenLoop::Skip, &mut NativeClock::default()).unwrap();
    let mut out = Vec::new();
    readings::write_readings(&mut out, &sims, false).unwrap();
    out
}

/// On recorded readings the score is the innovations' likelihood: every
/// value tried has a finite one, none is judged on other seeds, and a
/// file without readings of a sensor after the warm-up is refused.
#[test]
fn tuning_on_recorded_readings_scores_the_likelihood() {
    let sc = scenario(short(json!({
        "sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "rod"}],
        "methods": ["errorEKF", "UKF"],
    })));
    let csv = recorded(&sc);
    let (setup, data) = readings::read(&sc, &csv[..], &mut |_| true).unwrap();
    check_sensors_read(&setup, &data).unwrap();
    let mut search = ScenarioSearch::new(&setup.scenario, &[], true).unwrap();
    let mut run = |batch: &[Scenario]| -> mbkf::Result<Vec<Vec<Outcome>>> {
        batch
            .iter()
            .map(|s| outcomes_on_readings(&setup, &data, s, &mut NativeClock::default()))
            .collect()
    };
    let t = tune_scenario(&mut search, &mut run).unwrap();
    assert_eq!(t.score, "nll");
    for mt in &t.methods {
        assert!(mt.judged.is_empty());
        assert!(
            mt.plant_noise
                .tried
                .iter()
                .all(|p| p.score.is_some_and(f64::is_finite)),
            "{mt:?}"
        );
        let best = mt
            .plant_noise
            .tried
            .iter()
            .filter_map(|p| p.score)
            .fold(f64::INFINITY, f64::min);
        let chosen = mt
            .plant_noise
            .tried
            .iter()
            .find(|p| p.value == mt.plant_noise.chosen)
            .unwrap();
        assert_eq!(chosen.score, Some(best));
    }

    // The gyroscope's column emptied after the first rows.
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let gyro = header
        .split(',')
        .position(|h| h == "reading.1")
        .expect("the gyroscope's column");
    let mut cut = vec![header];
    for (i, line) in lines.enumerate() {
        let mut cells: Vec<&str> = line.split(',').collect();
        if i > 10 {
            cells[gyro] = "";
        }
        cut.push(cells.join(","));
    }
    let cut = cut.join("\n") + "\n";
    let (setup, data) = readings::read(&sc, cut.as_bytes(), &mut |_| true).unwrap();
    let e = check_sensors_read(&setup, &data).unwrap_err().to_string();
    assert!(
        e.starts_with("readings: no reading of gyro rod after the warm-up"),
        "{e}"
    );
}
