//! The presets beyond the paper's (pendulum, crank-rocker, heavy
//! five-bar): their geometry pinned by numbers worked out by hand (not
//! read back from the builders), and every method run briefly on each of
//! them with its tuned plant noise.
//!
//! docs/ALGORITHMS.md, "Mechanisms" lists the presets with their data.

use mbkf::experiment::run::{run, NativeClock, RunResult, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::Setup;
use mbkf::model::linkage::{presets, Linkage};
use mbkf::model::sensors::{named_set, ENCODER_STD};
use mbkf::observers::{tuned, Method, PlantNoiseMeaning};
use std::f64::consts::PI;

const NEW: [&str; 5] = [
    "pendulum",
    "crank-rocker",
    "heavy-five-bar",
    "disc-crank-four-bar",
    "watt-six-bar",
];

fn linkage(name: &str) -> Linkage {
    Linkage::new(&presets::by_name(name).unwrap()).unwrap()
}

/// The assembled position of every point, by name.
fn assembled(name: &str) -> Vec<(String, [f64; 2])> {
    let l = linkage(name);
    let s = Setup::initial_state(&l, name).unwrap();
    l.description
        .points
        .iter()
        .zip(&l.points)
        .map(|(p, r)| (p.name.clone(), r.get(&s.q, true)))
        .collect()
}

fn at(points: &[(String, [f64; 2])], name: &str) -> [f64; 2] {
    points.iter().find(|(n, _)| n == name).unwrap().1
}

fn close(what: &str, a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{what}: {a} against {b} (tol {tol})");
}

/// (name, length, mass) of every bar, as the linkage has them.
fn bars(name: &str) -> Vec<(String, f64, f64)> {
    linkage(name)
        .bars
        .iter()
        .map(|b| (b.name.clone(), b.length, b.mass))
        .collect()
}

#[test]
fn the_table_lists_the_paper_presets_first_and_apart() {
    assert_eq!(
        presets::NAMES,
        [
            "four-bar",
            "five-bar",
            "pendulum",
            "crank-rocker",
            "heavy-five-bar",
            "disc-crank-four-bar",
            "watt-six-bar",
            "slider-crank",
            "offset-slider-crank",
            "inverted-slider-crank"
        ]
    );
    assert_eq!(presets::PAPER_NAMES, ["four-bar", "five-bar"]);
    assert_eq!(mbkf::study::PAPER_MECHANISMS, presets::PAPER_NAMES);
    for p in presets::PRESETS {
        // Each default sensor set expands on its preset, and the builder's
        // name is the row's.
        let l = linkage(p.name);
        assert_eq!(l.description.name, p.name);
        named_set(p.default_sensors, &l).unwrap();
        assert!(!p.label.is_empty());
        assert!(tuned::random_walk(p.name).unwrap() > 0.0, "{}", p.name);
    }
    // The paper's values are MBDE's, untouched.
    assert_eq!(tuned::random_walk("four-bar"), Some(2.2907e-3));
    assert_eq!(tuned::random_walk("five-bar"), Some(0.10996));
    assert_eq!(
        tuned::augmented_noise("five-bar"),
        Some(vec![7.1105e-4, 2.1196e-4])
    );
    assert_eq!(tuned::augmented_noise("pendulum"), None);
}

#[test]
fn the_pendulum_hangs_from_the_origin_sixty_degrees_out() {
    let p = assembled("pendulum");
    assert_eq!(at(&p, "O"), [0.0, 0.0]);
    // 2 m at -30 degrees from +x: (2 cos 30, -2 sin 30) = (sqrt 3, -1).
    let tip = at(&p, "P");
    close("P.x", tip[0], 3f64.sqrt(), 1e-12);
    close("P.y", tip[1], -1.0, 1e-12);
    assert_eq!(bars("pendulum"), [("rod".to_string(), 2.0, 5.0)]);
    let l = linkage("pendulum");
    assert_eq!(l.dofs.len(), 1);
    // At rest the energy is the potential m g y_centre = 5 * 9.81 * (-0.5).
    let s = Setup::initial_state(&l, "pendulum").unwrap();
    close("energy", l.energy(&s.q, &vec![0.0; l.n()]), -24.525, 1e-9);
}

#[test]
fn the_crank_rocker_starts_at_whole_number_points_and_is_grashof() {
    let p = assembled("crank-rocker");
    assert_eq!(at(&p, "A"), [0.0, 0.0]);
    assert_eq!(at(&p, "B"), [4.0, 0.0]);
    for (name, want) in [("P1", [1.0, 0.0]), ("P2", [4.0, 2.0])] {
        let got = at(&p, name);
        close(&format!("{name}.x"), got[0], want[0], 1e-9);
        close(&format!("{name}.y"), got[1], want[1], 1e-9);
    }
    let b = bars("crank-rocker");
    let want = [
        ("crank", 1.0, 1.0),
        ("coupler", 3.605551275463989, 4.0),
        ("rocker", 2.0, 2.0),
    ];
    for ((name, length, mass), (wn, wl, wm)) in b.iter().zip(want) {
        assert_eq!(name, wn);
        close(&format!("{name} length"), *length, wl, 1e-12);
        assert_eq!(*mass, wm, "{name} mass");
    }
    // Grashof with the shortest link as the crank: 1 + 4 <= 2 + sqrt(13).
    let mut lengths: Vec<f64> = b.iter().map(|x| x.1).chain([4.0]).collect();
    lengths.sort_by(f64::total_cmp);
    assert!(lengths[0] + lengths[3] < lengths[1] + lengths[2]);
    assert_eq!(lengths[0], 1.0, "the crank is the shortest link");
}

#[test]
fn the_heavy_five_bar_is_the_five_bar_with_ten_times_the_masses() {
    assert_eq!(assembled("heavy-five-bar"), assembled("five-bar"));
    let want = [
        ("left-crank", 0.5, 30.0),
        ("left-coupler", 4.25f64.sqrt(), 10.0),
        ("right-coupler", 10.25f64.sqrt(), 20.0),
        ("right-crank", 0.5, 30.0),
    ];
    for ((name, length, mass), (wn, wl, wm)) in bars("heavy-five-bar").iter().zip(want) {
        assert_eq!(name, wn);
        close(&format!("{name} length"), *length, wl, 1e-12);
        assert_eq!(*mass, wm, "{name} mass");
    }
}

fn go(mechanism: &str, methods: Vec<Method>, duration: f64, errors: bool) -> RunResult {
    let mut sc = Scenario {
        mechanism: Mechanism::Preset(mechanism.into()),
        sensors: Sensors::Named(presets::preset(mechanism).unwrap().default_sensors.into()),
        methods,
        duration,
        warmup: 5.0,
        ..Scenario::default()
    };
    if !errors {
        sc.model_errors.initial_angle = 0.0;
    }
    run(&sc, MAX_HISTORY_POINTS, &mut NativeClock::default()).expect("runs")
}

/// The pendulum swings between -30 and -150 degrees (energy kept by the
/// trapezoidal rule) with the period of a uniform bar at 60 degrees'
/// amplitude: `T = 4 K(sin 30) / omega`, `omega = sqrt(3 g / 2 L)`,
/// `K(0.5) = 1.685750`, so 2.48588 s (2.32 s at small amplitude).
#[test]
fn the_pendulum_swings_with_the_period_of_a_uniform_bar() {
    let r = go("pendulum", vec![Method::ERROR_EKF], 10.0, false);
    assert_eq!(r.history.stride, 1);
    let theta = &r.history.truth.position[0];
    let (lo, hi) = theta
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &t| (a.min(t), b.max(t)));
    close("highest angle", hi, -PI / 6.0, 1e-3);
    close("lowest angle", lo, -5.0 * PI / 6.0, 1e-3);
    // Upward crossings of the hanging angle -pi/2: a period apart.
    let t = &r.history.time;
    let up: Vec<f64> = (1..theta.len())
        .filter(|&i| theta[i - 1] < -PI / 2.0 && theta[i] >= -PI / 2.0)
        .map(|i| t[i])
        .collect();
    assert!(up.len() >= 3, "{up:?}");
    let omega = (3.0 * 9.81 / 4.0f64).sqrt();
    let period = 4.0 * 1.685_750_354_812_596 / omega;
    for w in up.windows(2) {
        close("period", w[1] - w[0], period, 2.0 * r.scenario.dt);
    }
}

/// Over the run the crank-rocker's transmission angle (between coupler
/// and rocker) stays in 56-124 degrees: `|cos mu| <= 8 / (4 sqrt 13)`.
#[test]
fn the_crank_rockers_transmission_angle_stays_far_from_a_dead_point() {
    let r = go("crank-rocker", vec![Method::ERROR_EKF], 20.0, false);
    let c = &r.history.truth.coordinates;
    let bound = 8.0 / (4.0 * 13f64.sqrt());
    let crank = &r.history.truth.position[0];
    let (lo, hi) = crank
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &t| (a.min(t), b.max(t)));
    assert!(hi - lo > 0.5, "the crank moves: {lo}..{hi}");
    let steps = c[0].iter().zip(&c[1]).zip(c[2].iter().zip(&c[3]));
    for (i, ((&x1, &y1), (&x2, &y2))) in steps.enumerate() {
        let coupler = [x1 - x2, y1 - y2];
        let rocker = [4.0 - x2, -y2];
        let cos_mu = (coupler[0] * rocker[0] + coupler[1] * rocker[1]) / (13f64.sqrt() * 2.0);
        assert!(cos_mu.abs() <= bound + 1e-6, "step {i}: cos mu = {cos_mu}");
    }
}

/// Under gravity alone the heavy five-bar moves as the five-bar: the same
/// truth angles (mass matrix and gravity force both ten times).
#[test]
fn the_heavy_five_bar_moves_as_the_five_bar() {
    let a = go("five-bar", vec![Method::ERROR_EKF], 10.0, false);
    let b = go("heavy-five-bar", vec![Method::ERROR_EKF], 10.0, false);
    for (x, y) in a
        .history
        .truth
        .position
        .iter()
        .zip(&b.history.truth.position)
    {
        for (u, v) in x.iter().zip(y) {
            close("angle", *u, *v, 1e-9);
        }
    }
}

/// Every method runs on every new preset with the default sensors and
/// the paper's model errors (initial angle pi/16 off): 20 s, statistics
/// after 5 s. Each finishes with finite RMSE, and its position RMSE is
/// (a) below the encoder's own noise std (1 degree): a filter that tracks
/// averages many readings of a smooth motion; (b) below 2.5 times
/// errorEKF's on the same readings. The continuous filters come closest,
/// as on the paper's five-bar (docs/RESULTS.md, "Which observer": 2.2
/// times errorEKF's): CEKF's left crank on the heavy five-bar has 0.0158
/// rad, 2.3 times errorEKF's 0.0070; every other is 0.005-0.010 rad. Each
/// starts from its preset's tuned plant noise (the force-free methods'
/// `mbkf tune` row, the errorEKF family's value), never another unit's.
#[test]
fn every_method_runs_on_every_new_preset() {
    for name in NEW {
        let r = go(name, Method::all().collect(), 20.0, true);
        assert!(r.failures.is_empty(), "{name}: {:?}", r.failures);
        let g = linkage(name).dofs.len();
        let reference = r.methods[0].rmse.position.clone();
        assert_eq!(r.methods[0].method, Method::ERROR_EKF);
        for m in &r.methods {
            let who = format!("{name} {}", m.method.name());
            // The errorEKF family's unit (rad²/s⁴) or an intensity, which
            // must have its own row (else it would run with the variance).
            let want = match m.method.spec().plant_noise {
                PlantNoiseMeaning::RandomWalk => tuned::random_walk(name).unwrap(),
                PlantNoiseMeaning::Intensity => tuned::intensity(name, m.method)
                    .unwrap_or_else(|| panic!("{who}: no INTENSITIES row")),
            };
            assert_eq!(m.plant_noise, vec![want; g], "{who}: plant noise");
            for v in [&m.rmse.position, &m.rmse.velocity, &m.rmse.acceleration] {
                assert!(v.iter().all(|x| x.is_finite()), "{who}: {v:?}");
            }
            for (p, e) in m.rmse.position.iter().zip(&reference) {
                assert!(*p < ENCODER_STD, "{who}: position RMSE {p}");
                assert!(*p < 2.5 * e, "{who}: position RMSE {p}, errorEKF's {e}");
            }
        }
    }
}

fn mbkf(args: &[&str]) -> serde_json::Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mbkf"))
        .args(args)
        .output()
        .expect("mbkf runs");
    assert!(
        out.status.success(),
        "mbkf {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// The CLI takes every preset by name; `mbkf compare` leaves out the set
/// the pendulum cannot carry (it has no coupler), and without
/// `--mechanism` runs the paper's two alone.
#[test]
fn the_cli_takes_the_new_presets() {
    let short = ["--duration", "3", "--warmup", "1", "--json"];
    for name in NEW {
        let r = mbkf(&[&["run", "--mechanism", name][..], &short].concat());
        assert_eq!(r["scenario"]["mechanism"], name);
        assert_eq!(r["methods"].as_array().unwrap().len(), 3, "{name}");
    }
    let c = mbkf(
        &[
            &["compare", "--mechanism", "pendulum", "--method", "errorEKF"][..],
            &short,
        ]
        .concat(),
    );
    let sets: Vec<&str> = c["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["sensors"].as_str().unwrap())
        .collect();
    assert_eq!(sets, ["encoder", "gyro-crank", "accelerometers"]);
    let c = mbkf(
        &[
            &["compare", "--sensors", "encoder", "--method", "errorEKF"][..],
            &short,
        ]
        .concat(),
    );
    let mechanisms: Vec<&str> = c["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["mechanism"].as_str().unwrap())
        .collect();
    assert_eq!(mechanisms, presets::PAPER_NAMES);
}
