//! Multibody core: assembly, constraints, energy, order of accuracy and
//! Jacobians against finite differences.

use mbkf::model::linkage::{presets, Dynamics, Kinematics, Linkage, MotionState};

#[path = "common/jacobians.rs"]
mod jacobians;
use jacobians::{initial_state, simulate as run};
#[path = "common/differences.rs"]
mod differences;
#[path = "common/linkages.rs"]
mod linkages;
use linkages::{disc_crank_four_bar, seven_bar, triangle_coupler_four_bar, watt_six_bar};

/// The presets, a linkage with three DOFs and three with rigid bodies (a
/// triangle coupler, a disc crank, a Watt six-bar's ternary rocker).
fn presets_linkages() -> Vec<Linkage> {
    let l = vec![
        Linkage::new(&presets::four_bar()).unwrap(),
        Linkage::new(&presets::five_bar()).unwrap(),
        Linkage::new(&seven_bar()).unwrap(),
        Linkage::new(&triangle_coupler_four_bar()).unwrap(),
        Linkage::new(&disc_crank_four_bar()).unwrap(),
        Linkage::new(&watt_six_bar()).unwrap(),
    ];
    assert_eq!(l[2].g(), 3);
    assert_eq!(l[5].rigid.len(), 1);
    l
}

#[test]
fn four_bar_assembles_on_the_upper_branch() {
    let l = Linkage::new(&presets::four_bar()).unwrap();
    let mut dy = Dynamics::new(&l);
    let s = initial_state(&l, &mut dy);
    assert!((s.q[0] - 1.0).abs() < 1e-12 && (s.q[1] - 3f64.sqrt()).abs() < 1e-12);
    assert!(s.q[3] > 0.0, "P2 above the x axis");
    let d1 = ((s.q[2] - s.q[0]).powi(2) + (s.q[3] - s.q[1]).powi(2)).sqrt();
    assert!((d1 - 8.0).abs() < 1e-12);
}

#[test]
fn constraint_residuals_stay_small() {
    for l in presets_linkages() {
        let states = run(&l, 0.005, 4000);
        let mut phi = vec![0.0; l.n_dependent()];
        for s in &states {
            Kinematics::constraints(&l, &s.q, &mut phi);
            assert!(
                phi.iter().all(|v| v.abs() < 1e-10),
                "{}: {phi:?}",
                l.description.name
            );
        }
        // Something actually moved.
        let nd = l.n_dependent();
        let swing = states
            .iter()
            .map(|s| (s.q[nd] - states[0].q[nd]).abs())
            .fold(0.0, f64::max);
        assert!(swing > 0.1, "{}: swing {swing}", l.description.name);
    }
}

#[test]
fn energy_is_conserved_and_the_integrator_is_second_order() {
    for l in presets_linkages() {
        let duration = 2.0;
        let energy_drift = |dt: f64| {
            let steps = (duration / dt).round() as usize;
            let states = run(&l, dt, steps);
            let e0 = l.energy(&states[0].q, &states[0].qd);
            let drift = states
                .iter()
                .map(|s| (l.energy(&s.q, &s.qd) - e0).abs())
                .fold(0.0, f64::max);
            (drift, states.last().unwrap().clone())
        };
        let (d1, s1) = energy_drift(0.01);
        let (d2, s2) = energy_drift(0.005);
        let (_, s8) = energy_drift(0.01 / 8.0);
        let potential_range = {
            let states = run(&l, 0.005, 400);
            let v: Vec<f64> = states
                .iter()
                .map(|s| l.energy(&s.q, &vec![0.0; l.n()]))
                .collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        let name = &l.description.name;
        // Measured at dt = 0.005 s: 4e-4 of the range (four-bar, five-bar,
        // seven-bar, the bodies' four-bars), 1.2e-3 (the Watt six-bar, whose
        // light links swing fastest); the order below is the sharper test.
        assert!(
            d2 < 2e-3 * potential_range,
            "{name}: drift {d2} vs range {potential_range}"
        );
        let ratio = d1 / d2;
        assert!(
            (3.0..5.5).contains(&ratio),
            "{name}: energy drift ratio {ratio} ({d1} / {d2})"
        );
        let nd = l.n_dependent();
        let e1 = (s1.q[nd] - s8.q[nd]).abs();
        let e2 = (s2.q[nd] - s8.q[nd]).abs();
        let ratio = e1 / e2;
        assert!(
            (3.0..5.5).contains(&ratio),
            "{name}: error ratio {ratio} ({e1} / {e2})"
        );
    }
}

#[test]
fn constraint_jacobians_agree_with_finite_differences() {
    for l in presets_linkages() {
        let states = run(&l, 0.005, 300);
        jacobians::check_constraint_jacobians(&l, &states[300]);
    }
}

#[test]
fn state_jacobians_agree_with_finite_differences() {
    for l in presets_linkages() {
        let states = run(&l, 0.005, 250);
        jacobians::check_state_jacobians(&l, &states[250]);
    }
}

#[test]
fn damping_shows_in_the_velocity_jacobian() {
    // At rest B = -c / Mbar for one DOF; the crank's Mbar at rest comes
    // from the dynamics workspace.
    let mut d = presets::four_bar();
    d.dofs[0].damping = 3.0;
    let l = Linkage::new(&d).unwrap();
    let mut dy = Dynamics::new(&l);
    let s = initial_state(&l, &mut dy);
    let mbar = dy.mbar[(0, 0)];
    let mut work = s.clone();
    let (mut a, mut b) = (
        nalgebra::DMatrix::zeros(1, 1),
        nalgebra::DMatrix::zeros(1, 1),
    );
    dy.state_jacobians(&l, &s, &[0.0], &mut work, &mut a, &mut b)
        .unwrap();
    assert!(
        (b[(0, 0)] + 3.0 / mbar).abs() < 1e-6,
        "B = {} vs {}",
        b[(0, 0)],
        -3.0 / mbar
    );
}

mod sensors {
    use super::*;
    use mbkf::model::sensors::{named_set, MeasurementJacobian, SensorSet, SensorSpec};
    use std::f64::consts::FRAC_PI_2;

    fn crank_sensors(l: &Linkage) -> SensorSet {
        let specs = vec![
            SensorSpec::Encoder { dof: 0, std: 0.01 },
            SensorSpec::Gyroscope {
                bar: "crank".into(),
                std: 0.01,
            },
            SensorSpec::Accelerometer {
                bar: "crank".into(),
                distance: 2.0,
                axis_angle: FRAC_PI_2,
                offset_across: 0.0,
                gravity: true,
                std: 0.01,
            },
            SensorSpec::Accelerometer {
                bar: "crank".into(),
                distance: 2.0,
                axis_angle: 0.0,
                offset_across: 0.0,
                gravity: true,
                std: 0.01,
            },
            SensorSpec::Gyroscope {
                bar: "coupler".into(),
                std: 0.01,
            },
        ];
        SensorSet::new(&specs, l, l.gravity).unwrap()
    }

    #[test]
    fn accelerometers_at_rest_read_gravity() {
        let l = Linkage::new(&presets::four_bar()).unwrap();
        let mut dy = Dynamics::new(&l);
        let mut s = initial_state(&l, &mut dy);
        s.qdd.fill(0.0); // a pose held still
        let set = crank_sensors(&l);
        let mut h = vec![0.0; 5];
        set.measure(&s, &mut h);
        let theta = std::f64::consts::PI / 3.0;
        assert!((h[0] - theta).abs() < 1e-12);
        assert!(h[1].abs() < 1e-12 && h[4].abs() < 1e-12);
        // Specific force = -g: normal axis n = (-sin, cos), along u = (cos, sin).
        assert!((h[2] - 9.81 * theta.cos()).abs() < 1e-12, "{}", h[2]);
        assert!((h[3] - 9.81 * theta.sin()).abs() < 1e-12, "{}", h[3]);
    }

    #[test]
    fn crank_sensors_match_hand_computed_values_and_jacobians() {
        let l = Linkage::new(&presets::four_bar()).unwrap();
        let states = run(&l, 0.005, 200);
        let s = &states[200];
        let nd = l.n_dependent();
        let (th, w, al) = (s.q[nd], s.qd[nd], s.qdd[nd]);
        let set = crank_sensors(&l);
        let mut h = vec![0.0; 5];
        set.measure(s, &mut h);
        let r = 2.0;
        assert!((h[1] - w).abs() < 1e-12, "gyro {} vs {w}", h[1]);
        assert!(
            (h[2] - (r * al + 9.81 * th.cos())).abs() < 1e-9,
            "normal accel"
        );
        assert!(
            (h[3] - (-w * w * r + 9.81 * th.sin())).abs() < 1e-9,
            "longitudinal accel"
        );
        let mut dy = Dynamics::new(&l);
        let mut jac = MeasurementJacobian::new(&l, 5);
        let mut hm = nalgebra::DMatrix::zeros(5, 3);
        jac.compute(&set, &l, &mut dy, s, &mut hm).unwrap();
        let expect = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-9.81 * th.sin(), 0.0, r],
            [9.81 * th.cos(), -2.0 * r * w, 0.0],
        ];
        for (i, row) in expect.iter().enumerate() {
            for (c, e) in row.iter().enumerate() {
                assert!(
                    (hm[(i, c)] - e).abs() < 1e-6,
                    "H[{i},{c}] = {} vs {e}",
                    hm[(i, c)]
                );
            }
        }
        // The coupler gyro through the kinematics: against fresh finite
        // differences of h(q(z), R zd, R zdd + Rdot zd).
        let fresh = |z: f64, zd: f64, zdd: f64| {
            let mut dy = Dynamics::new(&l);
            let mut st = s.clone();
            st.q[nd] = z;
            dy.settle(&l, &[zd], &[0.0], &mut st).unwrap();
            dy.kinematics_at(&l, &[zd], &mut st).unwrap();
            for i in 0..l.n() {
                st.qdd[i] += dy.r[(i, 0)] * zdd;
            }
            let mut out = vec![0.0; 5];
            set.measure(&st, &mut out);
            out[4]
        };
        let e = 1e-5;
        let fd = [
            (fresh(th + e, w, al) - fresh(th - e, w, al)) / (2.0 * e),
            (fresh(th, w + e, al) - fresh(th, w - e, al)) / (2.0 * e),
            (fresh(th, w, al + e) - fresh(th, w, al - e)) / (2.0 * e),
        ];
        for c in 0..3 {
            assert!(
                (hm[(4, c)] - fd[c]).abs() < 1e-6 * (1.0 + fd[c].abs()),
                "coupler H[{c}] = {} vs {}",
                hm[(4, c)],
                fd[c]
            );
        }
    }

    #[test]
    fn named_sets_are_the_papers() {
        let four = Linkage::new(&presets::four_bar()).unwrap();
        let five = Linkage::new(&presets::five_bar()).unwrap();
        assert_eq!(named_set("encoder", &five).unwrap().len(), 2);
        assert_eq!(
            named_set("gyro-coupler", &five).unwrap(),
            vec![
                SensorSpec::Gyroscope {
                    bar: "left-coupler".into(),
                    std: mbkf::model::sensors::GYROSCOPE_STD
                },
                SensorSpec::Gyroscope {
                    bar: "right-coupler".into(),
                    std: mbkf::model::sensors::GYROSCOPE_STD
                },
            ]
        );
        let acc = named_set("accelerometers", &four).unwrap();
        assert_eq!(
            acc,
            vec![
                SensorSpec::Accelerometer {
                    bar: "crank".into(),
                    distance: 2.0,
                    axis_angle: FRAC_PI_2,
                    offset_across: 0.0,
                    gravity: true,
                    std: mbkf::model::sensors::ACCELEROMETER_STD
                },
                SensorSpec::Accelerometer {
                    bar: "crank".into(),
                    distance: 2.0,
                    axis_angle: 0.0,
                    offset_across: 0.0,
                    gravity: true,
                    std: mbkf::model::sensors::ACCELEROMETER_STD
                },
            ]
        );
        assert_eq!(named_set("accelerometers", &five).unwrap().len(), 4);
        assert!(named_set("gyro", &four)
            .unwrap_err()
            .to_string()
            .contains("unknown sensor set \"gyro\""));
    }

    #[test]
    fn bad_sensors_name_the_field() {
        let l = Linkage::new(&presets::four_bar()).unwrap();
        let specs = vec![
            SensorSpec::Gyroscope {
                bar: "cuopler".into(),
                std: 0.01,
            },
            SensorSpec::Encoder { dof: 3, std: 0.01 },
            SensorSpec::Accelerometer {
                bar: "crank".into(),
                distance: 5.0,
                axis_angle: 0.0,
                offset_across: 0.0,
                gravity: true,
                std: -1.0,
            },
        ];
        let msg = SensorSet::new(&specs, &l, l.gravity)
            .unwrap_err()
            .to_string();
        for part in [
            "sensors[0].bar: no bar named \"cuopler\"; bars are crank, coupler, rocker",
            "sensors[1].dof",
            "sensors[2].std",
            "sensors[2].distance",
        ] {
            assert!(msg.contains(part), "{part} missing in: {msg}");
        }
    }
}

mod bad_input {
    use super::*;

    fn message(d: &mbkf::model::linkage::LinkageDescription) -> String {
        Linkage::new(d).unwrap_err().to_string()
    }

    #[test]
    fn inconsistent_descriptions_name_the_field() {
        let mut d = presets::four_bar();
        d.bars[1].to = "P9".into();
        d.bars[0].mass = 0.0;
        d.bars[2].length = Some(-1.0);
        let msg = message(&d);
        for part in [
            "bars[1].to: no point named \"P9\"",
            "bars[0].mass",
            "bars[2].length",
        ] {
            assert!(msg.contains(part), "{part} missing in: {msg}");
        }
        let mut d = presets::four_bar();
        d.dofs[0].bar = "coupler".into();
        assert!(message(&d).contains("dofs[0].bar: bar \"coupler\" is not hinged at a fixed point"));
        let mut d = presets::four_bar();
        d.bars.pop();
        assert!(message(&d).contains("under-constrained"));
        let mut d = presets::four_bar();
        d.points[1].name = "A".into();
        assert!(message(&d).contains("points[1].name: duplicate point name"));
    }

    #[test]
    fn a_linkage_that_cannot_assemble_is_an_error() {
        // A coupler too short to reach the rocker.
        let mut d = presets::four_bar();
        d.bars[1].length = Some(1.0);
        let l = Linkage::new(&d).unwrap();
        let mut dy = Dynamics::new(&l);
        let mut s = MotionState::zeros(l.n());
        s.q.copy_from_slice(&l.initial_guess);
        let err = dy.settle(&l, &[0.0], &[0.0], &mut s).unwrap_err();
        assert!(
            err.contains("position problem") || err.contains("singular"),
            "{err}"
        );
    }

    #[test]
    fn a_step_that_does_not_converge_is_an_error() {
        let l = Linkage::new(&presets::five_bar()).unwrap();
        let mut dy = Dynamics::new(&l);
        let s = initial_state(&l, &mut dy);
        let mut next = s.clone();
        // 50 s in one step (Newton solves the 5 s step of 500 N m).
        let err = dy
            .step(&l, &s, &[500.0, -500.0], 50.0, &mut next)
            .unwrap_err();
        assert!(err.contains("did not converge"), "{err}");
    }
}

#[test]
fn a_scenario_whose_linkage_cannot_assemble_names_the_field() {
    use mbkf::experiment::scenario::{Mechanism, Scenario};
    let mut d = presets::four_bar();
    d.bars[1].length = Some(1.0);
    let mut s = Scenario {
        mechanism: Mechanism::Custom(Box::new(d)),
        duration: 10.0,
        warmup: 1.0,
        ..Scenario::default()
    };
    s.filter.plant_noise = Some(0.01.into());
    s.filter.ml_window = 100;
    s.filter.sh_window = 100;
    let err = mbkf::experiment::simulation::Setup::new(&s).unwrap_err();
    let paths: Vec<&str> = err.field_errors().iter().map(|e| e.path.as_str()).collect();
    // The short coupler's is the constraint left open: the editor marks it.
    assert_eq!(paths, ["mechanism", "mechanism.bars[1]"], "{err}");
    // A model error that breaks the model's assembly names modelErrors.
    let mut s = Scenario {
        duration: 10.0,
        warmup: 1.0,
        ..Scenario::default()
    };
    s.filter.ml_window = 100;
    s.filter.sh_window = 100;
    s.model_errors.bars = vec![mbkf::experiment::scenario::BarError {
        bar: "coupler".into(),
        mass_scale: 1.0,
        length_scale: 0.2,
        inertia_scale: 1.0,
    }];
    let err = mbkf::experiment::simulation::Setup::new(&s).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("modelErrors: the model with errors cannot be assembled"),
        "{err}"
    );
}

/// Exact Jacobians (A, B, H) against finite differences on random states.
mod exact_jacobians {
    use super::differences::{derivative, state_at};
    use super::*;
    use mbkf::model::linkage::{BarSpec, DofSpec, LinkageDescription, PointSpec};
    use mbkf::model::sensors::{MeasurementJacobian, SensorSet, SensorSpec};
    use nalgebra::DMatrix;

    /// A small deterministic generator (xorshift), uniform in [lo, hi).
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    fn point(name: &str, x: f64, y: f64, fixed: bool) -> PointSpec {
        PointSpec {
            name: name.into(),
            x,
            y,
            fixed,
        }
    }
    fn bar(name: &str, from: &str, to: &str, mass: f64) -> BarSpec {
        BarSpec {
            name: name.into(),
            from: from.into(),
            to: to.into(),
            mass,
            length: None,
        }
    }
    fn dof(bar: &str, velocity: f64, damping: f64) -> DofSpec {
        DofSpec {
            bar: bar.into(),
            slider: None,
            position: None,
            angle: None,
            velocity,
            damping,
            torque: 0.0,
        }
    }

    /// A four-bar of another shape, its crank described tip-first, with
    /// damping and a torque.
    fn custom_four_bar() -> LinkageDescription {
        let mut crank = dof("crank", 2.0, 0.7);
        crank.torque = 1.5;
        LinkageDescription {
            name: "custom four-bar".into(),
            gravity: [0.5, -9.81],
            points: vec![
                point("A", 0.0, 0.0, true),
                point("P1", 0.3, 1.0, false),
                point("P2", 3.5, 2.0, false),
                point("B", 4.0, -0.5, true),
            ],
            bars: vec![
                bar("crank", "P1", "A", 1.5),
                bar("coupler", "P1", "P2", 4.0),
                bar("rocker", "B", "P2", 2.5),
            ],
            bodies: vec![],
            dofs: vec![crank],
            sliders: vec![],
        }
    }

    /// Three DOFs: two five-bars sharing the middle crank.
    fn three_dof() -> LinkageDescription {
        LinkageDescription {
            name: "three-dof".into(),
            gravity: [0.0, -9.81],
            points: vec![
                point("A", 0.0, 0.0, true),
                point("B", 2.0, 0.0, true),
                point("C", 4.0, 0.0, true),
                point("P1", 0.1, 0.5, false),
                point("P2", 2.0, 0.5, false),
                point("P3", 3.9, 0.5, false),
                point("P4", 1.0, 2.0, false),
                point("P5", 3.0, 2.1, false),
            ],
            bars: vec![
                bar("c1", "A", "P1", 1.0),
                bar("c2", "B", "P2", 1.5),
                bar("c3", "C", "P3", 2.0),
                bar("l1", "P1", "P4", 1.0),
                bar("l2", "P2", "P4", 0.8),
                bar("l3", "P2", "P5", 1.2),
                bar("l4", "P3", "P5", 0.9),
            ],
            bodies: vec![],
            dofs: vec![
                dof("c1", 1.0, 0.0),
                dof("c2", -0.5, 0.2),
                dof("c3", 0.8, 0.0),
            ],
            sliders: vec![],
        }
    }

    fn linkages() -> Vec<Linkage> {
        let mut out = presets_linkages();
        out.push(Linkage::new(&custom_four_bar()).unwrap());
        out.push(Linkage::new(&three_dof()).unwrap());
        out
    }

    /// States along a trajectory, each given random velocities, a random
    /// external force and random accelerations (an observer's state need
    /// not satisfy the dynamics): `(state, external)`.
    fn random_states(l: &Linkage, rng: &mut Rng, count: usize) -> Vec<(MotionState, Vec<f64>)> {
        let traj = run(l, 0.005, 40 * count);
        let (nd, g) = (l.n_dependent(), l.g());
        let mut dy = Dynamics::new(l);
        (1..=count)
            .map(|k| {
                let mut s = traj[40 * k].clone();
                let zd: Vec<f64> = (0..g).map(|_| rng.uniform(-3.0, 3.0)).collect();
                let ext: Vec<f64> = (0..g).map(|_| rng.uniform(-20.0, 20.0)).collect();
                let zdd: Vec<f64> = (0..g).map(|_| rng.uniform(-10.0, 10.0)).collect();
                dy.kinematics_at(l, &zd, &mut s).unwrap();
                for i in 0..l.n() {
                    for (c, v) in zdd.iter().enumerate() {
                        s.qdd[i] += dy.r[(i, c)] * v;
                    }
                }
                assert_eq!(&s.qd[nd..], &zd[..]);
                (s, ext)
            })
            .collect()
    }

    /// `|got - fd| <= 1e-6 (|fd| + 1e-3 max|fd|)`: relative 1e-6, with a
    /// floor for entries that vanish against the rest of the matrix.
    fn check(name: &str, what: &str, got: &DMatrix<f64>, fd: &DMatrix<f64>) -> f64 {
        let scale = fd.amax();
        let mut worst = 0.0_f64;
        for i in 0..fd.nrows() {
            for j in 0..fd.ncols() {
                let (x, e) = (got[(i, j)], fd[(i, j)]);
                let bound = 1e-6 * (e.abs() + 1e-3 * scale);
                worst = worst.max((x - e).abs() / (e.abs() + 1e-3 * scale));
                assert!(
                    (x - e).abs() <= bound,
                    "{name}: {what}[{i},{j}] = {x}, finite differences {e}"
                );
            }
        }
        worst
    }

    #[test]
    fn state_jacobians_are_the_derivatives_of_the_dynamics() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for l in linkages() {
            let (nd, g) = (l.n_dependent(), l.g());
            let name = l.description.name.clone();
            let mut dy = Dynamics::new(&l);
            let mut worst = 0.0_f64;
            for (s, ext) in random_states(&l, &mut rng, 6) {
                let mut work = s.clone();
                let (mut a, mut b) = (DMatrix::zeros(g, g), DMatrix::zeros(g, g));
                dy.state_jacobians(&l, &s, &ext, &mut work, &mut a, &mut b)
                    .unwrap();
                let zdd_at = |z: &[f64], zd: &[f64]| {
                    let mut dy = Dynamics::new(&l);
                    let mut st = s.clone();
                    st.q[nd..].copy_from_slice(z);
                    dy.settle(&l, zd, &ext, &mut st).unwrap();
                    st.qdd[nd..].to_vec()
                };
                let (mut fa, mut fb) = (DMatrix::zeros(g, g), DMatrix::zeros(g, g));
                for j in 0..g {
                    let col = derivative(
                        &mut |e| {
                            let mut z = s.q[nd..].to_vec();
                            z[j] += e;
                            zdd_at(&z, &s.qd[nd..])
                        },
                        1e-3,
                    );
                    fa.column_mut(j).copy_from_slice(&col);
                    let col = derivative(
                        &mut |e| {
                            let mut zd = s.qd[nd..].to_vec();
                            zd[j] += e;
                            zdd_at(&s.q[nd..], &zd)
                        },
                        1e-3,
                    );
                    fb.column_mut(j).copy_from_slice(&col);
                }
                worst = worst.max(check(&name, "A", &a, &fa));
                worst = worst.max(check(&name, "B", &b, &fb));
            }
            eprintln!("{name}: A, B worst relative error {worst:.1e}");
        }
    }

    /// Every sensor kind on every bar: encoders, gyroscopes, and
    /// accelerometers at random distances and axes.
    fn all_sensors(l: &Linkage, rng: &mut Rng) -> SensorSet {
        let mut specs: Vec<SensorSpec> = (0..l.g())
            .map(|dof| SensorSpec::Encoder { dof, std: 0.01 })
            .collect();
        for b in &l.bars {
            specs.push(SensorSpec::Gyroscope {
                bar: b.name.clone(),
                std: 0.01,
            });
            specs.push(SensorSpec::Accelerometer {
                bar: b.name.clone(),
                distance: rng.uniform(0.0, b.length),
                axis_angle: rng.uniform(-3.2, 3.2),
                offset_across: 0.0,
                gravity: true,
                std: 0.01,
            });
        }
        SensorSet::new(&specs, l, l.gravity).unwrap()
    }

    #[test]
    fn measurement_jacobian_is_the_derivative_of_the_readings() {
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        for l in linkages() {
            let (nd, g) = (l.n_dependent(), l.g());
            let name = l.description.name.clone();
            let set = all_sensors(&l, &mut rng);
            let m = set.len();
            let mut dy = Dynamics::new(&l);
            let mut jac = MeasurementJacobian::new(&l, m);
            let mut worst = 0.0_f64;
            for (s, _) in random_states(&l, &mut rng, 6) {
                let mut h = DMatrix::zeros(m, 3 * g);
                jac.compute(&set, &l, &mut dy, &s, &mut h).unwrap();
                // The interface: R and R^T M R at s's positions.
                let fresh = state_at(&l, &s.q, &s.q[nd..], &s.qd[nd..], &s.qdd[nd..]);
                let mut dyf = Dynamics::new(&l);
                let mut sf = fresh.clone();
                dyf.kinematics_at(&l, &s.qd[nd..], &mut sf).unwrap();
                assert!((jac.r() - &dyf.r).amax() < 1e-12);
                assert!((&dy.r - &dyf.r).amax() < 1e-12);
                assert!((&dy.mbar - &dyf.mbar).amax() < 1e-9);
                let fd = differences::measurement_jacobian(&l, &set, &s);
                worst = worst.max(check(&name, "H", &h, &fd));
            }
            eprintln!("{name}: H worst relative error {worst:.1e}");
        }
    }

    /// `H` follows the motion's tangent only as far as the sensors read it
    /// (positions for encoders, velocities for gyroscopes): each sensor's
    /// row alone, bit for bit, equals its row among every kind of sensor.
    #[test]
    fn a_sensor_s_jacobian_row_does_not_depend_on_the_other_sensors() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for l in linkages() {
            let g = l.g();
            let set = all_sensors(&l, &mut rng);
            let m = set.len();
            for (s, _) in random_states(&l, &mut rng, 2) {
                let mut h = DMatrix::zeros(m, 3 * g);
                MeasurementJacobian::new(&l, m)
                    .compute(&set, &l, &mut Dynamics::new(&l), &s, &mut h)
                    .unwrap();
                for (i, spec) in set.specs.iter().enumerate() {
                    let alone = SensorSet::new(std::slice::from_ref(spec), &l, l.gravity).unwrap();
                    let mut dy = Dynamics::new(&l);
                    let mut row = DMatrix::from_element(1, 3 * g, f64::NAN);
                    MeasurementJacobian::new(&l, 1)
                        .compute(&alone, &l, &mut dy, &s, &mut row)
                        .unwrap();
                    for c in 0..3 * g {
                        assert_eq!(
                            row[(0, c)].to_bits(),
                            h[(i, c)].to_bits(),
                            "{}: sensor {i} ({spec:?}), column {c}: {} vs {}",
                            l.description.name,
                            row[(0, c)],
                            h[(i, c)]
                        );
                    }
                }
            }
        }
    }
}

/// The preset four-bar's equation of motion in its crank angle, written
/// here from the loop-closure equations (nothing of the library's
/// kinematics): `theta'' = -(Mbar'/2 theta'^2 + V') / Mbar`.
mod four_bar_by_hand {
    /// Ground A = (0, 0), B = (10, 0); crank 2 m 2 kg, coupler 8 m 8 kg,
    /// rocker 5 m 5 kg; g = 9.81 down; the rocker's tip above the x axis.
    const L: [f64; 3] = [2.0, 8.0, 5.0];
    const M: [f64; 3] = [2.0, 8.0, 5.0];
    const B: [f64; 2] = [10.0, 0.0];

    fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
        a[0] * b[0] + a[1] * b[1]
    }
    /// Solves `[r1; r2] x = [b1; b2]` (rows r1, r2) by Cramer's rule.
    fn solve2(r1: [f64; 2], r2: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        let det = r1[0] * r2[1] - r1[1] * r2[0];
        [
            (b[0] * r2[1] - r1[1] * b[1]) / det,
            (r1[0] * b[1] - b[0] * r2[0]) / det,
        ]
    }

    pub fn acceleration(theta: f64, omega: f64) -> f64 {
        let (c, s) = (theta.cos(), theta.sin());
        let p1 = [L[0] * c, L[0] * s];
        // P2: circle(P1, coupler) meets circle(B, rocker), upper branch.
        let v = [B[0] - p1[0], B[1] - p1[1]];
        let d = dot(v, v).sqrt();
        let a = (L[1] * L[1] - L[2] * L[2] + d * d) / (2.0 * d);
        let h = (L[1] * L[1] - a * a).sqrt();
        let p2 = [
            p1[0] + (a * v[0] - h * v[1]) / d,
            p1[1] + (a * v[1] + h * v[0]) / d,
        ];
        // dP/dtheta and d2P/dtheta2 from |P2-P1| = L2, |P2-B| = L3.
        let j1 = [-L[0] * s, L[0] * c];
        let k1 = [-L[0] * c, -L[0] * s];
        let (e, f) = ([p2[0] - p1[0], p2[1] - p1[1]], [p2[0] - B[0], p2[1] - B[1]]);
        let j2 = solve2(e, f, [dot(e, j1), 0.0]);
        let dj = [j2[0] - j1[0], j2[1] - j1[1]];
        let k2 = solve2(e, f, [dot(e, k1) - dot(dj, dj), -dot(j2, j2)]);
        // Uniform rods: T = m/6 (v_i^2 + v_i.v_j + v_j^2).
        let mbar = M[0] / 3.0 * dot(j1, j1)
            + M[1] / 3.0 * (dot(j1, j1) + dot(j1, j2) + dot(j2, j2))
            + M[2] / 3.0 * dot(j2, j2);
        let half_dmbar = M[0] / 3.0 * dot(j1, k1)
            + M[1] / 3.0 * (dot(j1, k1) + 0.5 * (dot(k1, j2) + dot(j1, k2)) + dot(j2, k2))
            + M[2] / 3.0 * dot(j2, k2);
        let dv = 9.81 * (M[0] / 2.0 * j1[1] + M[1] / 2.0 * (j1[1] + j2[1]) + M[2] / 2.0 * j2[1]);
        -(half_dmbar * omega * omega + dv) / mbar
    }

    /// The trapezoidal scheme on (theta, omega), each step solved by
    /// fixed-point iteration until the acceleration stops changing.
    pub fn trajectory(theta0: f64, omega0: f64, dt: f64, steps: usize) -> Vec<f64> {
        let (mut th, mut om) = (theta0, omega0);
        let mut al = acceleration(th, om);
        let mut out = vec![th];
        for _ in 0..steps {
            let mut x = al;
            for it in 0.. {
                let th1 = th + dt * om + dt * dt / 4.0 * (al + x);
                let om1 = om + dt / 2.0 * (al + x);
                let new = acceleration(th1, om1);
                let change = (new - x).abs();
                x = new;
                if change <= 1e-15 * (1.0 + x.abs()) || it > 200 {
                    break;
                }
            }
            th += dt * om + dt * dt / 4.0 * (al + x);
            om += dt / 2.0 * (al + x);
            al = x;
            out.push(th);
        }
        out
    }
}

#[test]
fn the_integrator_solves_the_trapezoidal_scheme_to_round_off() {
    // 20 s of the preset four-bar against the same scheme on the crank
    // angle's own equation of motion: a fixed-point iteration stopped on
    // the positions alone leaves velocity errors of dt/2 times the
    // acceleration's, which grow to ~1e-3 rad here.
    let l = Linkage::new(&presets::four_bar()).unwrap();
    let (dt, steps) = (0.005, 4000);
    let nd = l.n_dependent();
    let states = run(&l, dt, steps);
    let first = four_bar_by_hand::acceleration(states[0].q[nd], 0.0);
    assert!(
        (first - states[0].qdd[nd]).abs() < 1e-10,
        "initial acceleration {first} vs {}",
        states[0].qdd[nd]
    );
    let reference = four_bar_by_hand::trajectory(states[0].q[nd], 0.0, dt, steps);
    let worst = states
        .iter()
        .zip(&reference)
        .map(|(s, r)| (s.q[nd] - r).abs())
        .fold(0.0, f64::max);
    eprintln!("largest crank-angle difference over 20 s: {worst:.2e} rad");
    assert!(worst < 1e-7, "largest difference {worst} rad");
}

/// `kinematics_at` reuses `R` and `Mbar` at the positions of its last call
/// (and `R zd`, `Rdot zd` for the same `zd`), but not once the
/// factorization has moved elsewhere (a position problem in between) or
/// `zd` changed: every value equals a fresh workspace's, bit for bit.
#[test]
fn a_repeated_evaluation_equals_a_fresh_one() {
    for l in presets_linkages() {
        let mut dy = Dynamics::new(&l);
        let states = run(&l, 0.005, 40);
        let (a, b) = (&states[10], &states[30]);
        let nd = l.n_dependent();
        let (zd_a, zd_b) = (a.qd[nd..].to_vec(), b.qd[nd..].to_vec());
        let fresh_with = |s: &MotionState, zd: &[f64]| {
            let mut d = Dynamics::new(&l);
            let mut w = s.clone();
            d.kinematics_at(&l, zd, &mut w).unwrap();
            (w, d.r.clone(), d.mbar.clone())
        };
        let fresh = |s: &MotionState| fresh_with(s, &s.qd[nd..]);
        let (want, want_r, want_mbar) = fresh(a);
        let mut w = a.clone();
        dy.kinematics_at(&l, &zd_a, &mut w).unwrap();
        // Again at the same point: reused.
        let mut again = a.clone();
        dy.kinematics_at(&l, &zd_a, &mut again).unwrap();
        assert_eq!((&again, &dy.r, &dy.mbar), (&want, &want_r, &want_mbar));
        // The same positions with other velocities: R reused, R zd and the
        // bias Rdot zd not.
        let mut other = a.clone();
        dy.kinematics_at(&l, &zd_b, &mut other).unwrap();
        assert_eq!(
            (&other, &dy.r, &dy.mbar),
            (&fresh_with(a, &zd_b).0, &want_r, &want_mbar)
        );
        // And the accelerations there equal a fresh workspace's.
        let ext = vec![0.0; l.g()];
        let mut acc = a.clone();
        dy.accelerations(&l, &zd_a, &ext, &mut acc).unwrap();
        let mut acc_fresh = a.clone();
        Dynamics::new(&l)
            .accelerations(&l, &zd_a, &ext, &mut acc_fresh)
            .unwrap();
        assert_eq!(acc, acc_fresh);
        // The factorization moves to b's positions; back at a's it must be
        // redone (the acceleration bias solves with it).
        let mut qb = b.q.clone();
        dy.kin.factor(&l, &qb).unwrap();
        dy.kin.assemble(&l, &mut qb).unwrap();
        let mut back = a.clone();
        dy.kinematics_at(&l, &zd_a, &mut back).unwrap();
        assert_eq!((&back, &dy.r, &dy.mbar), (&want, &want_r, &want_mbar));
    }
}
