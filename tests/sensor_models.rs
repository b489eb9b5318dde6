//! The inclinometer, the markers (position and velocity), the accelerometer
//! off the bar's line and without gravity, the angular accelerometer, and
//! on sliders the linear encoder and the accelerometer along the guide
//! (docs/ALGORITHMS.md, "Sensors"): their values against a hand computation
//! of the four-bar's kinematics, their tangent against central differences
//! (through the kinematics, as the filters use `H`, and off the
//! constraints, as the SCKF uses it), their branch, their validation, and
//! a run of every method with each of them.

use mbkf::error::Error;
use mbkf::experiment::levels::{Level, PerLevel};
use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::model::linkage::{presets, Dynamics, Linkage, LinkageDescription, MotionState};
use mbkf::model::sensors::{Axis, MeasurementJacobian, SensorSet, SensorSpec, MAX_SENSORS};
use mbkf::observers::METHODS;
use nalgebra::DMatrix;
use std::f64::consts::PI;

#[path = "common/differences.rs"]
mod differences;
#[path = "common/linkages.rs"]
mod linkages;
use differences::{derivative, state_at};

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

const G: [f64; 2] = [0.0, -9.81];

fn incl(bar: &str) -> SensorSpec {
    SensorSpec::Inclinometer {
        bar: bar.into(),
        std: 0.01,
    }
}

fn marker_at(point: &str, axis: Axis, velocity: bool) -> SensorSpec {
    if velocity {
        SensorSpec::MarkerVelocity {
            point: Some(point.into()),
            bar: None,
            distance: None,
            offset_across: None,
            axis,
            std: 0.01,
        }
    } else {
        SensorSpec::Marker {
            point: Some(point.into()),
            bar: None,
            distance: None,
            offset_across: None,
            axis,
            std: 0.01,
        }
    }
}

fn marker_on(bar: &str, distance: f64, across: f64, axis: Axis, velocity: bool) -> SensorSpec {
    let (point, bar, distance, offset_across) =
        (None, Some(bar.to_string()), Some(distance), Some(across));
    if velocity {
        SensorSpec::MarkerVelocity {
            point,
            bar,
            distance,
            offset_across,
            axis,
            std: 0.01,
        }
    } else {
        SensorSpec::Marker {
            point,
            bar,
            distance,
            offset_across,
            axis,
            std: 0.01,
        }
    }
}

fn accel(bar: &str, distance: f64, across: f64, axis_angle: f64, gravity: bool) -> SensorSpec {
    SensorSpec::Accelerometer {
        bar: bar.into(),
        distance,
        offset_across: across,
        axis_angle,
        gravity,
        std: 0.01,
    }
}

fn angular(bar: &str) -> SensorSpec {
    SensorSpec::AngularAccelerometer {
        bar: bar.into(),
        std: 0.01,
    }
}

/// Every new kind on every bar and at every point of `l`, at random
/// places off the bars' lines.
fn new_sensors(l: &Linkage, rng: &mut Rng) -> Vec<SensorSpec> {
    let mut out = Vec::new();
    for p in &l.description.points {
        for (axis, velocity) in [
            (Axis::X, false),
            (Axis::Y, false),
            (Axis::X, true),
            (Axis::Y, true),
        ] {
            out.push(marker_at(&p.name, axis, velocity));
        }
    }
    for (k, b) in l.bars.iter().enumerate() {
        out.push(incl(&b.name));
        out.push(angular(&b.name));
        let (r, c) = (rng.uniform(0.0, b.length), rng.uniform(-1.0, 1.0));
        let axis = if k % 2 == 0 { Axis::X } else { Axis::Y };
        out.push(marker_on(&b.name, r, c, axis, false));
        out.push(marker_on(&b.name, r, c, axis, true));
        out.push(accel(&b.name, r, c, rng.uniform(-3.2, 3.2), k % 2 == 0));
        out.push(accel(&b.name, r, -c, rng.uniform(-3.2, 3.2), k % 2 == 1));
    }
    for (k, s) in l.sliders.iter().enumerate() {
        out.push(SensorSpec::LinearEncoder {
            slider: s.name.clone(),
            std: 0.01,
        });
        out.push(SensorSpec::SliderAccelerometer {
            slider: s.name.clone(),
            gravity: k % 2 == 0,
            std: 0.01,
        });
    }
    out
}

fn linkages() -> Vec<Linkage> {
    vec![
        Linkage::new(&presets::four_bar()).unwrap(),
        Linkage::new(&presets::five_bar()).unwrap(),
        Linkage::new(&linkages::seven_bar()).unwrap(),
        Linkage::new(&linkages::triangle_coupler_four_bar()).unwrap(),
        Linkage::new(&linkages::watt_six_bar()).unwrap(),
        // On fixed guides (a crank DOF, a piston DOF) and a moving one.
        Linkage::new(&presets::slider_crank()).unwrap(),
        Linkage::new(&presets::offset_slider_crank()).unwrap(),
        Linkage::new(&presets::inverted_slider_crank()).unwrap(),
        Linkage::new(&block_on_two_guides()).unwrap(),
    ]
}

/// An elliptic trammel: a bar P-Q (1 m) whose ends slide on two crossing
/// fixed guides, neither through the origin, the DOF P's displacement,
/// without gravity; moving away from its dead points (P at x = 0 or 1)
/// over the states the tests take.
fn block_on_two_guides() -> LinkageDescription {
    serde_json::from_value(serde_json::json!({
        "name": "trammel",
        "gravity": [0.0, 0.0],
        "points": [
            {"name": "P", "x": 0.8, "y": 0.0},
            {"name": "Q", "x": 0.0, "y": 0.6}
        ],
        "bars": [{"name": "trammel", "from": "P", "to": "Q", "mass": 2.0}],
        "sliders": [
            {"name": "p", "point": "P", "through": [-1.0, 0.0], "direction": [1.0, 0.0], "mass": 1.0},
            {"name": "q", "point": "Q", "through": [0.0, -0.5], "direction": [0.0, 2.0], "mass": 0.5}
        ],
        "dofs": [{"slider": "p", "position": 1.8, "velocity": -0.5}]
    }))
    .expect("a linkage description")
}

/// Consistent states along the free motion, with random velocities and
/// accelerations.
fn random_states(l: &Linkage, rng: &mut Rng, count: usize) -> Vec<MotionState> {
    let g = l.g();
    let mut dy = Dynamics::new(l);
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    dy.settle(l, &l.initial_velocities, &vec![0.0; g], &mut s)
        .unwrap();
    let mut next = s.clone();
    let mut out = Vec::new();
    for k in 1..=40 * count {
        dy.step(l, &s, &vec![0.0; g], 0.005, &mut next).unwrap();
        std::mem::swap(&mut s, &mut next);
        if k % 40 == 0 {
            let zd: Vec<f64> = (0..g).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let zdd: Vec<f64> = (0..g).map(|_| rng.uniform(-10.0, 10.0)).collect();
            let nd = l.n_dependent();
            out.push(state_at(l, &s.q, &s.q[nd..], &zd, &zdd));
        }
    }
    out
}

/// `specs` in sets of at most `MAX_SENSORS`.
fn chunks(specs: &[SensorSpec], l: &Linkage) -> Vec<(Vec<SensorSpec>, SensorSet)> {
    specs
        .chunks(MAX_SENSORS)
        .map(|c| (c.to_vec(), SensorSet::new(c, l, G).unwrap()))
        .collect()
}

/// `|got - fd| <= 1e-6 (|fd| + 1e-3 max|fd| of the row) + floor`, naming
/// the sensor of a wrong row.
fn check(what: &str, specs: &[SensorSpec], got: &DMatrix<f64>, fd: &DMatrix<f64>, floor: f64) {
    for i in 0..fd.nrows() {
        let scale = fd.row(i).amax();
        for j in 0..fd.ncols() {
            let (x, e) = (got[(i, j)], fd[(i, j)]);
            assert!(
                (x - e).abs() <= 1e-6 * (e.abs() + 1e-3 * scale) + floor,
                "{what}[{i},{j}] = {x}, finite differences {e}: {:?}",
                specs[i]
            );
        }
    }
}

/// `H = dh/d[z, zd, zdd]` (`MeasurementJacobian::compute`, which every
/// error-state filter uses, and the total-state filters through
/// `LinkageAt::reading_jacobian`) against central differences of `h` on
/// states rebuilt through the kinematics.
#[test]
fn the_jacobian_of_each_new_sensor_is_the_derivative_of_its_reading() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for l in linkages() {
        let g = l.g();
        let all = new_sensors(&l, &mut rng);
        let states = random_states(&l, &mut rng, 4);
        for ((specs, set), s) in chunks(&all, &l)
            .iter()
            .flat_map(|c| states.iter().map(move |s| (c, s)))
        {
            let m = set.len();
            let mut dy = Dynamics::new(&l);
            let mut jac = MeasurementJacobian::new(&l, m);
            let mut h = DMatrix::zeros(m, 3 * g);
            jac.compute(set, &l, &mut dy, s, &mut h).unwrap();
            let fd = differences::measurement_jacobian(&l, set, s);
            // The slider presets' positions are assembled to Newton's
            // tolerance, which differences over 1e-3 see as up to 1.4e-7
            // (an angular accelerometer on the slider-crank's crank).
            let floor = if l.sliders.is_empty() { 1e-12 } else { 1e-6 };
            check(&format!("{}: H", l.description.name), specs, &h, &fd, floor);
        }
    }
}

/// `measure_tangent` along any change of the natural coordinates, off the
/// constraints (the SCKF's estimates are), against central differences of
/// `measure` along the same change.
#[test]
fn the_tangent_of_each_new_sensor_is_exact_off_the_constraints() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for l in linkages() {
        let n = l.n();
        let all = new_sensors(&l, &mut rng);
        let states = random_states(&l, &mut rng, 3);
        for ((specs, set), s) in chunks(&all, &l)
            .iter()
            .flat_map(|c| states.iter().map(move |s| (c, s)))
        {
            let m = set.len();
            let mut s = s.clone();
            for v in s.q.iter_mut() {
                *v += rng.uniform(-1e-2, 1e-2);
            }
            let mut ds = MotionState::zeros(n);
            for k in 0..n {
                ds.q[k] = rng.uniform(-1.0, 1.0);
                ds.qd[k] = rng.uniform(-1.0, 1.0);
                ds.qdd[k] = rng.uniform(-1.0, 1.0);
            }
            let mut got = vec![0.0; m];
            set.measure_tangent(&s, &ds, &mut got);
            let fd = derivative(
                &mut |e| {
                    let mut st = s.clone();
                    for k in 0..n {
                        st.q[k] += e * ds.q[k];
                        st.qd[k] += e * ds.qd[k];
                        st.qdd[k] += e * ds.qdd[k];
                    }
                    let mut out = vec![0.0; m];
                    set.measure(&st, &mut out);
                    out
                },
                1e-4,
            );
            check(
                &format!("{}: tangent", l.description.name),
                specs,
                &DMatrix::from_column_slice(m, 1, &got),
                &DMatrix::from_column_slice(m, 1, &fd),
                1e-12,
            );
        }
    }
}

/// The four-bar's positions, velocities and accelerations at crank angle
/// `t1`, rate `w1`, acceleration `a1`, by hand: P1 on the crank's circle,
/// P2 where the coupler's circle about P1 meets the rocker's about B (the
/// upper intersection), then the velocity and acceleration loops
/// `v1 + w2 perp(d2) = w3 perp(d3)` and
/// `acc1 + a2 perp(d2) - w2^2 d2 = a3 perp(d3) - w3^2 d3`, by Cramer's rule.
struct FourBarByHand {
    p1: [f64; 2],
    p2: [f64; 2],
    v1: [f64; 2],
    acc1: [f64; 2],
    /// The coupler P1 -> P2 and the rocker B -> P2.
    d2: [f64; 2],
    d3: [f64; 2],
    w2: f64,
    w3: f64,
    a2: f64,
    a3: f64,
}

fn perp(v: [f64; 2]) -> [f64; 2] {
    [-v[1], v[0]]
}

fn four_bar_by_hand(t1: f64, w1: f64, a1: f64) -> FourBarByHand {
    let (crank, coupler, rocker, b) = (2.0, 8.0, 5.0, [10.0, 0.0]);
    let p1 = [crank * t1.cos(), crank * t1.sin()];
    let e = [b[0] - p1[0], b[1] - p1[1]];
    let dist = (e[0] * e[0] + e[1] * e[1]).sqrt();
    let along = (coupler * coupler - rocker * rocker + dist * dist) / (2.0 * dist);
    let up = (coupler * coupler - along * along).sqrt();
    let p2 = [
        p1[0] + (along * e[0] - up * e[1]) / dist,
        p1[1] + (along * e[1] + up * e[0]) / dist,
    ];
    let d2 = [p2[0] - p1[0], p2[1] - p1[1]];
    let d3 = [p2[0] - b[0], p2[1] - b[1]];
    // [d2 | -d3] [x; y] = r, after turning the loop by -90 degrees.
    let solve = |r: [f64; 2]| {
        let det = d2[0] * -d3[1] - -d3[0] * d2[1];
        (
            (r[0] * -d3[1] - -d3[0] * r[1]) / det,
            (d2[0] * r[1] - r[0] * d2[1]) / det,
        )
    };
    let unperp = |v: [f64; 2]| [v[1], -v[0]];
    let v1 = [w1 * perp(p1)[0], w1 * perp(p1)[1]];
    let (w2, w3) = solve(unperp([-v1[0], -v1[1]]));
    let acc1 = [
        a1 * perp(p1)[0] - w1 * w1 * p1[0],
        a1 * perp(p1)[1] - w1 * w1 * p1[1],
    ];
    let rhs = [
        -acc1[0] + w2 * w2 * d2[0] - w3 * w3 * d3[0],
        -acc1[1] + w2 * w2 * d2[1] - w3 * w3 * d3[1],
    ];
    let (a2, a3) = solve(unperp(rhs));
    FourBarByHand {
        p1,
        p2,
        v1,
        acc1,
        d2,
        d3,
        w2,
        w3,
        a2,
        a3,
    }
}

/// Each new sensor on the four-bar at its initial crank angle (pi/3, and
/// pi/3 + 4 pi: two turns later), moving, against the hand computation.
#[test]
fn the_new_sensors_read_the_hand_computed_four_bar() {
    let l = Linkage::new(&presets::four_bar()).unwrap();
    let (w1, a1) = (1.3, -0.7);
    let (r, c, phi) = (3.0, 0.5, 0.3);
    let specs = vec![
        incl("crank"),
        incl("coupler"),
        incl("rocker"),
        marker_at("P2", Axis::X, false),
        marker_at("P2", Axis::Y, false),
        marker_at("P1", Axis::Y, false),
        marker_at("A", Axis::X, false),
        marker_on("coupler", r, c, Axis::X, false),
        marker_on("coupler", r, -c, Axis::Y, false),
        marker_at("P2", Axis::X, true),
        marker_at("P1", Axis::Y, true),
        marker_on("coupler", r, c, Axis::Y, true),
        angular("crank"),
        angular("coupler"),
        angular("rocker"),
        accel("coupler", r, c, phi, true),
        accel("coupler", r, c, phi, false),
        accel("coupler", r, -c, phi, true),
        accel("crank", 2.0, 0.0, PI / 2.0, true),
    ];
    let set = SensorSet::new(&specs, &l, G).unwrap();
    let hand = four_bar_by_hand(PI / 3.0, w1, a1);
    let FourBarByHand {
        p1,
        p2,
        v1,
        acc1,
        d2,
        d3,
        w2,
        w3,
        a2,
        a3,
    } = hand;
    let u2 = [d2[0] / 8.0, d2[1] / 8.0];
    let n2 = perp(u2);
    // A point of the coupler at r along, `across` normal: position,
    // velocity, acceleration (rigid-body kinematics of the coupler).
    let rho = |across: f64| [r * u2[0] + across * n2[0], r * u2[1] + across * n2[1]];
    let at = |across: f64| [p1[0] + rho(across)[0], p1[1] + rho(across)[1]];
    let vel = |across: f64| {
        let q = perp(rho(across));
        [v1[0] + w2 * q[0], v1[1] + w2 * q[1]]
    };
    let acc = |across: f64| {
        let (q, p) = (perp(rho(across)), rho(across));
        [
            acc1[0] + a2 * q[0] - w2 * w2 * p[0],
            acc1[1] + a2 * q[1] - w2 * w2 * p[1],
        ]
    };
    let axis = [
        phi.cos() * u2[0] + phi.sin() * n2[0],
        phi.cos() * u2[1] + phi.sin() * n2[1],
    ];
    let read = |a: [f64; 2], gravity: bool| {
        let g = if gravity { G } else { [0.0, 0.0] };
        (a[0] - g[0]) * axis[0] + (a[1] - g[1]) * axis[1]
    };
    // The crank's tip, normal axis: its tangential acceleration plus
    // gravity's share, `-g . nrm`.
    let crank_normal = a1 * 2.0 - G[0] * -(PI / 3.0).sin() - G[1] * (PI / 3.0).cos();
    let want = [
        PI / 3.0,
        d2[1].atan2(d2[0]),
        d3[1].atan2(d3[0]),
        p2[0],
        p2[1],
        3.0_f64.sqrt(),
        0.0,
        at(c)[0],
        at(-c)[1],
        w3 * perp(d3)[0],
        v1[1],
        vel(c)[1],
        a1,
        a2,
        a3,
        read(acc(c), true),
        read(acc(c), false),
        read(acc(-c), true),
        crank_normal,
    ];
    for turns in [0.0, 2.0] {
        let t = PI / 3.0 + 2.0 * PI * turns;
        let s = state_at(&l, &l.initial_guess, &[t], &[w1], &[a1]);
        let mut got = vec![0.0; set.len()];
        set.measure(&s, &mut got);
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            // The crank's inclinometer follows the turns.
            let w = if i == 0 { w + 2.0 * PI * turns } else { *w };
            assert!(
                (g - w).abs() < 1e-9 * (1.0 + w.abs()),
                "{:?} at {turns} turns: {g}, by hand {w}",
                specs[i]
            );
        }
    }
}

/// A crank described from its tip to its pivot reads the DOF's angle plus
/// pi, on the DOF's branch through any number of turns; a bar that is not
/// a DOF's is refused near `theta0 +- pi`.
#[test]
fn the_inclinometer_s_branch_follows_the_dof_or_stays_away_from_its_cut() {
    let mut d: LinkageDescription = presets::four_bar();
    d.bars[0].from = "P1".into();
    d.bars[0].to = "A".into();
    let l = Linkage::new(&d).unwrap();
    let set = SensorSet::new(&[incl("crank"), incl("coupler")], &l, G).unwrap();
    let g0 = &l.initial_guess;
    let theta0 = (g0[3] - g0[1]).atan2(g0[2] - g0[0]);
    // Two turns each way from the initial angle, each position assembled
    // from the last.
    for dir in [1.0, -1.0] {
        let mut guess = l.initial_guess.clone();
        for k in 0..=130 {
            let t = PI / 3.0 + dir * 0.1 * k as f64;
            let s = state_at(&l, &guess, &[t], &[0.0], &[0.0]);
            guess.copy_from_slice(&s.q);
            let mut got = [0.0; 2];
            set.measure(&s, &mut got);
            assert!((got[0] - (t + PI)).abs() < 1e-9, "at {t}: {}", got[0]);
            assert!(
                (got[1] - theta0).abs() < PI / 2.0,
                "the coupler at {t}: {}",
                got[1]
            );
            assert_eq!(set.near_branch_cut(&s), None, "at {t}");
        }
    }
    // Turn the coupler's far end to `theta0 + pi - 0.3` (off the
    // constraints: the check reads the positions alone).
    let mut s = state_at(&l, &l.initial_guess, &[PI / 3.0], &[0.0], &[0.0]);
    let turned = theta0 + PI - 0.3;
    s.q[2] = s.q[0] + 8.0 * turned.cos();
    s.q[3] = s.q[1] + 8.0 * turned.sin();
    let (i, off) = set.near_branch_cut(&s).expect("within the margin");
    assert_eq!(i, 1);
    assert!((off - (PI - 0.3)).abs() < 1e-12, "{off}");
}

fn invalid(text: &str) -> Vec<String> {
    match Scenario::from_json(text).map(|sc| Setup::new(&sc)) {
        Ok(Err(Error::Invalid(list))) => list.into_iter().map(|f| format!("{f}")).collect(),
        Ok(Err(other)) => panic!("not a validation error: {other}"),
        Ok(Ok(_)) => panic!("{text} was accepted"),
        Err(e) => vec![format!("{e}")],
    }
}

/// Each problem at its field.
#[test]
fn a_bad_new_sensor_is_an_error_at_its_field() {
    let cases = [
        (
            r#"{"kind": "inclinometer", "bar": "x"}"#,
            "sensors[0].bar: no bar named \"x\"; bars are crank, coupler, rocker",
        ),
        (
            r#"{"kind": "marker", "point": "Q", "axis": "x"}"#,
            "sensors[0].point: no point named \"Q\"; points are A, B, P1, P2",
        ),
        (
            r#"{"kind": "marker", "axis": "x"}"#,
            "sensors[0].point: missing: the name of a point, or a bar (with distance and offsetAcross)",
        ),
        (
            r#"{"kind": "markerVelocity", "point": "P1", "bar": "crank", "axis": "y"}"#,
            "sensors[0].point: give either a point or a bar (a point of a bar), not both",
        ),
        (
            r#"{"kind": "marker", "point": "P1", "offsetAcross": 1, "axis": "y"}"#,
            "sensors[0].offsetAcross: only with a bar: a linkage point has no offset",
        ),
        (
            r#"{"kind": "marker", "bar": "crank", "distance": 3, "axis": "y"}"#,
            "sensors[0].distance: must be on the bar, between 0 and 2 m (got 3)",
        ),
        (
            r#"{"kind": "accelerometer", "bar": "crank", "distance": 1, "axisAngle": 0, "offsetAcross": 2e3}"#,
            "sensors[0].offsetAcross:",
        ),
        (
            r#"{"kind": "angularAccelerometer", "bar": "coupler", "std": 0}"#,
            "sensors[0].std:",
        ),
        (
            r#"{"kind": "linearEncoder", "slider": "piston"}"#,
            "sensors[0].slider: no slider named \"piston\": the linkage has no sliders",
        ),
        (
            r#"{"kind": "sliderAccelerometer", "slider": "piston", "std": -1}"#,
            "sensors[0].std:",
        ),
        (r#"{"kind": "linearEncoder", "bar": "crank"}"#, "sensors[0]"),
        (r#"{"kind": "marker", "point": "P1"}"#, "sensors[0]"),
        (r#"{"kind": "marker", "point": "P1", "axis": "z"}"#, "sensors[0]"),
        (r#"{"kind": "inclinometer", "bar": "crank", "dof": 0}"#, "sensors[0]"),
    ];
    for (sensor, want) in cases {
        let text = format!(r#"{{"sensors": [{sensor}]}}"#);
        let got = invalid(&text);
        assert!(
            got.iter().any(|g| g.starts_with(want)),
            "{sensor}: {got:?}, want {want}"
        );
    }
    // The parse errors say what is wrong.
    let missing = invalid(r#"{"sensors": [{"kind": "marker", "point": "P1"}]}"#);
    assert!(missing[0].contains("axis"), "{missing:?}");
    let unknown = invalid(r#"{"sensors": [{"kind": "inclinometer", "bar": "crank", "dof": 0}]}"#);
    assert!(unknown[0].contains("dof"), "{unknown:?}");
}

/// Today's accelerometer JSON still reads, and writes back as it was.
#[test]
fn an_accelerometer_without_the_new_fields_is_today_s() {
    let text = r#"{"kind":"accelerometer","bar":"crank","distance":2.0,"axisAngle":0.5,"std":0.1}"#;
    let spec: SensorSpec = serde_json::from_str(text).unwrap();
    assert_eq!(spec, accel("crank", 2.0, 0.0, 0.5, true).with_std(0.1));
    assert_eq!(serde_json::to_string(&spec).unwrap(), text);
}

trait WithStd {
    fn with_std(self, std: f64) -> Self;
}
impl WithStd for SensorSpec {
    fn with_std(mut self, v: f64) -> Self {
        if let SensorSpec::Accelerometer { std, .. } = &mut self {
            *std = v;
        }
        self
    }
}

/// Every method of the table runs on the four-bar with each new sensor, to
/// the end, with finite results: alone where it reads positions or
/// velocities, beside the paper's encoder where it reads accelerations
/// alone (which leave the position unobservable).
#[test]
fn every_method_runs_with_each_new_sensor() {
    let methods: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
    let sensors = [
        r#"{"kind": "inclinometer", "bar": "coupler"}"#,
        r#"{"kind": "inclinometer", "bar": "crank"}"#,
        r#"{"kind": "marker", "point": "P2", "axis": "x"}"#,
        r#"{"kind": "marker", "bar": "coupler", "distance": 4, "offsetAcross": 0.5, "axis": "x"}"#,
        r#"{"kind": "marker", "point": "P2", "axis": "y"}"#,
        r#"{"kind": "markerVelocity", "point": "P1", "axis": "y"}"#,
        r#"{"kind": "encoder", "dof": 0}, {"kind": "accelerometer", "bar": "crank", "distance": 2, "offsetAcross": 0.3, "axisAngle": 1, "gravity": false}"#,
        r#"{"kind": "accelerometer", "bar": "crank", "distance": 2, "offsetAcross": -0.3, "axisAngle": 1.5708}, {"kind": "accelerometer", "bar": "crank", "distance": 2, "offsetAcross": -0.3, "axisAngle": 0, "gravity": false}"#,
        r#"{"kind": "encoder", "dof": 0}, {"kind": "angularAccelerometer", "bar": "coupler"}"#,
    ];
    for sensor in sensors {
        let text = format!(
            r#"{{"mechanism": "four-bar", "sensors": [{sensor}], "methods": {}, "duration": 3, "warmup": 1}}"#,
            serde_json::to_string(&methods).unwrap()
        );
        let sc = Scenario::from_json(&text).unwrap();
        let r =
            run(&sc, 200, &mut NativeClock::default()).unwrap_or_else(|e| panic!("{sensor}: {e}"));
        let failed: Vec<String> = r
            .failures
            .iter()
            .map(|f| format!("{} at {} s: {}", f.method.name(), f.time, f.reason))
            .collect();
        assert!(failed.is_empty(), "{sensor}: {failed:?}");
        assert_eq!(r.methods.len(), methods.len());
        for m in &r.methods {
            for level in Level::ALL {
                if m.rmse.estimates(level) {
                    let v = m.rmse.level(level);
                    assert!(
                        v.iter().all(|x| x.is_finite()),
                        "{sensor}: {} {}: {v:?}",
                        m.method.name(),
                        level.key()
                    );
                }
            }
        }
    }
}
