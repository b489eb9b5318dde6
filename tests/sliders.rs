//! Sliders (docs/ALGORITHMS.md, "Sliders"): the piston of the slider-crank
//! presets against the closed form, energy without damping, the
//! constraint, state and measurement Jacobians against finite
//! differences on every slider preset, a slider DOF against a block on an
//! incline solved here, every method on every slider preset, and the bad
//! descriptions' errors at their fields.

use mbkf::experiment::run::{run, NativeClock, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::model::linkage::presets::{self, SliderCrank, OFFSET_SLIDER_CRANK, SLIDER_CRANK};
use mbkf::model::linkage::{DofKind, Dynamics, Linkage, LinkageDescription};
use mbkf::model::sensors::{Axis, MeasurementJacobian, SensorSet, SensorSpec};
use mbkf::observers::Method;
use nalgebra::DMatrix;
use serde_json::json;

#[path = "common/differences.rs"]
mod differences;
#[path = "common/jacobians.rs"]
mod jacobians;
use jacobians::simulate;

const SLIDER_PRESETS: [&str; 3] = [
    "slider-crank",
    "offset-slider-crank",
    "inverted-slider-crank",
];

fn linkage(name: &str) -> Linkage {
    Linkage::new(&presets::by_name(name).unwrap()).unwrap()
}

/// The piston's `x`, `dx/dtheta`, `d2x/dtheta2` at crank angle `theta`,
/// from `x = r cos(theta) + sqrt(l^2 - w^2)`, `w = r sin(theta) - e`:
/// `x' = -r sin - w r cos / S`, `x'' = -r cos - (r^2 cos^2 - w r sin) / S
/// - w^2 r^2 cos^2 / S^3`, `S = sqrt(l^2 - w^2)`.
fn closed_form(k: &SliderCrank, theta: f64) -> [f64; 3] {
    let (r, l, e) = (k.crank, k.rod, k.offset);
    let (s, c) = (theta.sin(), theta.cos());
    let w = r * s - e;
    let root = (l * l - w * w).sqrt();
    let x = r * c + root;
    let d1 = -r * s - w * r * c / root;
    let d2 = -r * c - (r * r * c * c - w * r * s) / root - w * w * r * r * c * c / root.powi(3);
    [x, d1, d2]
}

/// The piston B (the third point, the second moving one: q[2], q[3]) of
/// both slider-cranks follows the closed form in the crank angle read off
/// the crank tip A (q[0], q[1]): position, velocity and acceleration, with
/// the guide's offset (0 and 0.2 m), whichever coordinate is the DOF.
#[test]
fn the_piston_follows_the_closed_form() {
    for (name, k) in [
        ("slider-crank", SLIDER_CRANK),
        ("offset-slider-crank", OFFSET_SLIDER_CRANK),
    ] {
        let l = linkage(name);
        let mut worst = [0.0_f64; 3];
        for s in simulate(&l, 0.005, 600).iter().step_by(7) {
            let (a, va, aa) = ([s.q[0], s.q[1]], [s.qd[0], s.qd[1]], [s.qdd[0], s.qdd[1]]);
            let r2 = k.crank * k.crank;
            let theta = a[1].atan2(a[0]);
            // theta' = (A x A') / r^2, theta'' = (A x A'') / r^2.
            let w = (a[0] * va[1] - a[1] * va[0]) / r2;
            let alpha = (a[0] * aa[1] - a[1] * aa[0]) / r2;
            let [x, d1, d2] = closed_form(&k, theta);
            let want = [x, d1 * w, d2 * w * w + d1 * alpha];
            let got = [s.q[2], s.qd[2], s.qdd[2]];
            for i in 0..3 {
                worst[i] = worst[i].max((got[i] - want[i]).abs() / (1.0 + want[i].abs()));
            }
            assert!((s.q[3] - k.offset).abs() < 1e-12, "{name}: B on its guide");
        }
        eprintln!("{name}: worst relative x, v, a {worst:?}");
        assert!(worst.iter().all(|e| *e < 1e-9), "{name}: {worst:?}");
        let swing = simulate(&l, 0.005, 600);
        let span = swing.iter().map(|s| s.q[2]).fold(f64::MIN, f64::max)
            - swing.iter().map(|s| s.q[2]).fold(f64::MAX, f64::min);
        assert!(span > 0.3, "{name}: the piston moves ({span} m)");
    }
}

/// Without damping the trapezoidal rule keeps the energy to second order
/// (the drift quarters with half the step), piston and block included.
#[test]
fn energy_is_conserved_on_every_slider_preset() {
    for name in SLIDER_PRESETS {
        let l = linkage(name);
        let drift = |dt: f64| {
            let states = simulate(&l, dt, (2.0 / dt).round() as usize);
            let e0 = l.energy(&states[0].q, &states[0].qd);
            let potential: Vec<f64> = states
                .iter()
                .map(|s| l.energy(&s.q, &vec![0.0; l.n()]))
                .collect();
            let range = potential.iter().cloned().fold(f64::MIN, f64::max)
                - potential.iter().cloned().fold(f64::MAX, f64::min);
            let d = states
                .iter()
                .map(|s| (l.energy(&s.q, &s.qd) - e0).abs())
                .fold(0.0, f64::max);
            (d, range)
        };
        let ((d1, range), (d2, _)) = (drift(0.01), drift(0.005));
        assert!(range > 1.0, "{name}: it moves ({range} J)");
        // Measured at dt = 0.005 s: 2.2e-3 of the range on the inverted
        // slider-crank, whose block swings fastest; the ratio below is the
        // sharper test.
        eprintln!(
            "{name}: drift {d2:.2e} of {range:.2} J, ratio {:.2}",
            d1 / d2
        );
        assert!(d2 < 5e-3 * range, "{name}: drift {d2} of {range} J");
        let ratio = d1 / d2;
        assert!((3.0..5.5).contains(&ratio), "{name}: drift ratio {ratio}");
    }
}

/// `Phi_q` and `(dPhi_q/dt) qd` against central differences of `Phi` and
/// of `Phi_q qd` on every slider preset, mid-swing; the velocities satisfy
/// `Phi_q qd = 0`.
#[test]
fn constraint_jacobians_agree_with_finite_differences() {
    for name in SLIDER_PRESETS {
        let l = linkage(name);
        jacobians::check_constraint_jacobians(&l, &simulate(&l, 0.005, 150)[150]);
    }
}

/// The state Jacobians `A = dzdd/dz`, `B = dzdd/dzd` against central
/// differences of the dynamics solved afresh, on every slider preset, with
/// damping at the DOF (the piston's in N s/m).
#[test]
fn state_jacobians_agree_with_finite_differences() {
    for name in SLIDER_PRESETS {
        let mut d = presets::by_name(name).unwrap();
        d.dofs[0].damping = 2.0;
        d.dofs[0].velocity = 0.5;
        let l = Linkage::new(&d).unwrap();
        jacobians::check_state_jacobians(&l, &simulate(&l, 0.005, 100)[100]);
    }
}

/// Sensors on the sliding parts of each slider preset: the DOF's encoder,
/// markers and marker velocities at the sliding point (x and y), a
/// gyroscope, an inclinometer, accelerometers and an angular accelerometer
/// on the bar through it.
fn sliding_sensors(l: &Linkage) -> SensorSet {
    let d = &l.description;
    let point = d.sliders[0].point.clone();
    let bar = l.bars[l.dofs[0].bar].name.clone();
    let mut specs = vec![SensorSpec::Encoder { dof: 0, std: 1.0 }];
    for axis in [Axis::X, Axis::Y] {
        specs.push(SensorSpec::Marker {
            point: Some(point.clone()),
            bar: None,
            distance: None,
            offset_across: None,
            axis,
            std: 1.0,
        });
        specs.push(SensorSpec::MarkerVelocity {
            point: Some(point.clone()),
            bar: None,
            distance: None,
            offset_across: None,
            axis,
            std: 1.0,
        });
    }
    for b in l.bars.iter().map(|b| b.name.clone()).chain([bar]) {
        specs.push(SensorSpec::Gyroscope {
            bar: b.clone(),
            std: 1.0,
        });
        specs.push(SensorSpec::Inclinometer {
            bar: b.clone(),
            std: 1.0,
        });
        specs.push(SensorSpec::AngularAccelerometer {
            bar: b.clone(),
            std: 1.0,
        });
        for axis_angle in [0.0, 1.0] {
            specs.push(SensorSpec::Accelerometer {
                bar: b.clone(),
                distance: 0.3,
                offset_across: 0.1,
                axis_angle,
                gravity: true,
                std: 1.0,
            });
        }
    }
    SensorSet::new(&specs, l, l.gravity).unwrap()
}

/// `H` of every kind on the sliding parts against finite differences
/// through the kinematics, on every slider preset.
#[test]
fn measurement_jacobians_agree_with_finite_differences() {
    for name in SLIDER_PRESETS {
        let mut d = presets::by_name(name).unwrap();
        d.dofs[0].velocity = 0.7;
        let l = Linkage::new(&d).unwrap();
        let set = sliding_sensors(&l);
        let s = &simulate(&l, 0.005, 120)[120];
        let (m, g) = (set.len(), l.g());
        let mut h = DMatrix::zeros(m, 3 * g);
        MeasurementJacobian::new(&l, m)
            .compute(&set, &l, &mut Dynamics::new(&l), s, &mut h)
            .unwrap();
        let fd = differences::measurement_jacobian(&l, &set, s);
        for i in 0..m {
            for c in 0..3 * g {
                let (a, b) = (h[(i, c)], fd[(i, c)]);
                assert!(
                    (a - b).abs() < 1e-6 * (1.0 + b.abs()),
                    "{name}: {} column {c}: {a} vs {b}",
                    set.specs[i].label()
                );
            }
        }
    }
}

/// A block of mass m (a bar P-Q along the guide, both ends on sliders)
/// on a frictionless incline at 30 degrees, its DOF the displacement of P,
/// with damping c and a constant force F along the guide:
/// `s'' = (F - m g sin(a) - c s') / m`, solved here in closed form.
#[test]
fn a_slider_dof_is_a_block_on_an_incline() {
    let (m, c, force, g) = (2.0, 1.5, 4.0, 9.81_f64);
    let a = 30f64.to_radians();
    let u = [a.cos(), a.sin()];
    let desc: LinkageDescription = serde_json::from_value(json!({
        "points": [
            {"name": "P", "x": 0.0, "y": 0.0},
            {"name": "Q", "x": u[0], "y": u[1]}
        ],
        "bars": [{"name": "block", "from": "P", "to": "Q", "mass": m}],
        "sliders": [
            {"name": "p", "point": "P", "through": [0.0, 0.0], "direction": [2.0 * u[0], 2.0 * u[1]]},
            {"name": "q", "point": "Q", "through": [0.0, 0.0], "direction": u}
        ],
        "dofs": [{"slider": "p", "position": 0.0, "velocity": 3.0, "damping": c, "torque": force}]
    }))
    .unwrap();
    let l = Linkage::new(&desc).unwrap();
    assert_eq!(l.dofs[0].kind, DofKind::Slider);
    assert_eq!(l.coordinate_labels()[4], "p.displacement");
    let k = c / m;
    let v_end = (force - m * g * a.sin()) / c;
    let exact = |t: f64| {
        let decay = (-k * t).exp();
        let s = v_end * t + (3.0 - v_end) * (1.0 - decay) / k;
        [s, v_end + (3.0 - v_end) * decay]
    };
    let dt = 1e-3;
    let states = simulate(&l, dt, 2000);
    let mut worst = 0.0_f64;
    for (i, s) in states.iter().enumerate() {
        let [z, zd] = exact(i as f64 * dt);
        worst = worst.max((s.q[4] - z).abs()).max((s.qd[4] - zd).abs());
        // P on the guide at its displacement.
        assert!((s.q[0] - s.q[4] * u[0]).abs() < 1e-9);
    }
    eprintln!("incline: worst error {worst:.1e}");
    assert!(worst < 1e-6, "{worst}");
}

/// Every method of the table for 20 s on preset `name` with the named set
/// `set`, its tuned values and the paper's model errors; no run fails.
fn every_method_for_20_s(name: &str, set: &str) -> mbkf::experiment::result::RunResult {
    let sc = Scenario {
        mechanism: Mechanism::Preset(name.into()),
        sensors: Sensors::Named(set.into()),
        methods: Method::all().collect(),
        duration: 20.0,
        warmup: 5.0,
        ..Scenario::default()
    };
    let r = run(&sc, MAX_HISTORY_POINTS, &mut NativeClock::default()).expect("runs");
    assert!(r.failures.is_empty(), "{name} {set}: {:?}", r.failures);
    r
}

/// Every method of the table runs 20 s on every slider preset with its
/// tuned values and the paper's model errors; the estimates are finite.
#[test]
fn every_method_runs_on_every_slider_preset() {
    for name in SLIDER_PRESETS {
        let r = every_method_for_20_s(name, "encoder");
        for m in &r.methods {
            for v in [&m.rmse.position, &m.rmse.velocity, &m.rmse.acceleration] {
                assert!(
                    v.iter().all(|x| x.is_finite()),
                    "{name} {:?}: {v:?}",
                    m.method
                );
            }
            assert!(
                m.rmse.position[0] < 0.05,
                "{name} {:?}: {:?}",
                m.method,
                m.rmse.position
            );
        }
    }
}

/// The problems of `d` as (path, message).
fn problems(d: serde_json::Value) -> Vec<(String, String)> {
    let d: LinkageDescription = serde_json::from_value(d).unwrap();
    let err = Linkage::new(&d).unwrap_err();
    err.field_errors()
        .iter()
        .map(|e| (e.path.clone(), e.message.clone()))
        .collect()
}

/// The offset slider-crank as JSON, to break.
fn piston_driven() -> serde_json::Value {
    serde_json::to_value(presets::offset_slider_crank()).unwrap()
}

#[test]
fn bad_sliders_name_their_fields() {
    let expect = |d: serde_json::Value, path: &str, words: &str| {
        let p = problems(d);
        assert!(
            p.iter().any(|(at, m)| at == path && m.contains(words)),
            "{path} '{words}': {p:?}"
        );
    };
    let mut d = piston_driven();
    d["sliders"][0]["direction"] = json!([0.0, 0.0]);
    expect(d, "sliders[0].direction", "must not be zero");
    let mut d = piston_driven();
    d["sliders"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "again", "point": "B", "through": [0, 1], "direction": [0, 1]}));
    expect(d, "sliders[1].point", "already slides on sliders[0]");
    let mut d = piston_driven();
    d["sliders"][0]["bar"] = json!("crank");
    expect(d, "sliders[0].bar", "not both");
    let mut d = piston_driven();
    d["sliders"][0]["point"] = json!("O");
    expect(d, "sliders[0].point", "is fixed");
    // A slider DOF on a moving guide, and on a name that is no slider.
    let mut d = serde_json::to_value(presets::inverted_slider_crank()).unwrap();
    d["dofs"][0] = json!({"slider": "block"});
    expect(d, "dofs[0].slider", "moving guide");
    let mut d = piston_driven();
    d["dofs"][0]["slider"] = json!("crank");
    expect(d, "dofs[0].slider", "no slider named \"crank\"");
    let mut d = piston_driven();
    d["dofs"][0]["angle"] = json!(1.0);
    expect(d, "dofs[0].angle", "give position");
    // The count: without the slider the piston is free.
    let mut d = serde_json::to_value(presets::slider_crank()).unwrap();
    d["sliders"] = json!([]);
    expect(d, "bars", "under-constrained");
    let mut d = serde_json::to_value(presets::slider_crank()).unwrap();
    d["sliders"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "more", "point": "A", "through": [0, 0], "direction": [1, 1]}));
    expect(d, "bars", "over-constrained");
}

/// A guide beyond the rod's reach: the position problem fails and names
/// the slider or the rod, the constraints it cannot close.
#[test]
fn a_start_that_does_not_assemble_names_the_element() {
    let mut d = presets::slider_crank();
    d.sliders[0].through = Some([0.0, 3.0]);
    let mut s = Scenario {
        mechanism: Mechanism::Custom(Box::new(d)),
        duration: 10.0,
        warmup: 1.0,
        ..Scenario::default()
    };
    s.filter.plant_noise = Some(0.01.into());
    let err = mbkf::experiment::simulation::Setup::new(&s).unwrap_err();
    let paths: Vec<&str> = err.field_errors().iter().map(|e| e.path.as_str()).collect();
    assert!(
        paths.contains(&"mechanism.sliders[0]") || paths.contains(&"mechanism.bars[1]"),
        "{paths:?}: {err}"
    );
}

/// The linear encoder and the accelerometer along the guide on both
/// slider-cranks against the closed form: the piston's displacement from
/// the guide's `through` (moved back 1 m along the same line: `x + 1`),
/// and its acceleration `x'' = d2 w^2 + d1 alpha`, which is the specific
/// force along the horizontal guide (gravity has no component along it).
/// On the offset slider-crank the linear encoder is the DOF's encoder; on
/// the inverted one, the block's distance from the guide bar's hinge C.
#[test]
fn the_piston_s_sensors_read_the_closed_form() {
    let piston = |gravity: bool| SensorSpec::SliderAccelerometer {
        slider: "piston".into(),
        gravity,
        std: 1.0,
    };
    let specs = [
        SensorSpec::LinearEncoder {
            slider: "piston".into(),
            std: 1.0,
        },
        piston(true),
        piston(false),
        SensorSpec::Encoder { dof: 0, std: 1.0 },
    ];
    for (name, k) in [
        ("slider-crank", SLIDER_CRANK),
        ("offset-slider-crank", OFFSET_SLIDER_CRANK),
    ] {
        let mut d = presets::by_name(name).unwrap();
        d.sliders[0].through = Some([-1.0, k.offset]);
        if let Some(x) = &mut d.dofs[0].position {
            *x += 1.0;
        }
        let l = Linkage::new(&d).unwrap();
        let set = SensorSet::new(&specs, &l, l.gravity).unwrap();
        let mut worst = [0.0_f64; 3];
        for s in simulate(&l, 0.005, 600).iter().step_by(7) {
            let (a, va, aa) = ([s.q[0], s.q[1]], [s.qd[0], s.qd[1]], [s.qdd[0], s.qdd[1]]);
            let r2 = k.crank * k.crank;
            let theta = a[1].atan2(a[0]);
            let w = (a[0] * va[1] - a[1] * va[0]) / r2;
            let alpha = (a[0] * aa[1] - a[1] * aa[0]) / r2;
            let [x, d1, d2] = closed_form(&k, theta);
            let mut y = [0.0; 4];
            set.measure(s, &mut y);
            let acceleration = d2 * w * w + d1 * alpha;
            worst[0] = worst[0].max((y[0] - (x + 1.0)).abs());
            worst[1] = worst[1].max((y[1] - acceleration).abs() / (1.0 + acceleration.abs()));
            assert_eq!(y[1], y[2], "{name}: no gravity along the guide");
            if name == "offset-slider-crank" {
                worst[2] = worst[2].max((y[0] - y[3]).abs());
            }
        }
        eprintln!("{name}: worst displacement, acceleration, encoder {worst:?}");
        assert!(worst.iter().all(|e| *e < 1e-9), "{name}: {worst:?}");
    }
    let l = linkage("inverted-slider-crank");
    let on_block = |gravity: bool| SensorSpec::SliderAccelerometer {
        slider: "block".into(),
        gravity,
        std: 1.0,
    };
    let block = [
        SensorSpec::LinearEncoder {
            slider: "block".into(),
            std: 1.0,
        },
        on_block(true),
        on_block(false),
    ];
    let set = SensorSet::new(&block, &l, l.gravity).unwrap();
    for s in simulate(&l, 0.005, 300).iter().step_by(11) {
        // A (q[0], q[1]) from C = (1.5, 0), along the guide C-D (D: q[2], q[3]).
        let want = (s.q[0] - 1.5).hypot(s.q[1]);
        let mut y = [0.0; 3];
        set.measure(s, &mut y);
        assert!((y[0] - want).abs() < 1e-9, "{} vs {want}", y[0]);
        // The specific force is the acceleration less g along the guide.
        let u_y = s.q[3] / (s.q[2] - 1.5).hypot(s.q[3]);
        let less_g = y[1] - y[2];
        assert!(
            (less_g - 9.81 * u_y).abs() < 1e-12,
            "{less_g} vs {}",
            9.81 * u_y
        );
    }
}

/// Every method of the table runs 20 s on every slider preset with the
/// `piston` set (a linear encoder on each slider), which only a linkage
/// with sliders has.
#[test]
fn every_method_runs_on_the_piston_set() {
    for name in SLIDER_PRESETS {
        let r = every_method_for_20_s(name, "piston");
        for m in &r.methods {
            let p = &m.rmse.position;
            assert!(p.iter().all(|x| x.is_finite()), "{name} {:?}", m.method);
            // The continuous filters trust the 10 µm encoder a million
            // times less (its reading time); 0.017 rad measured.
            assert!(p[0] < 0.05, "{name} {:?}: {p:?}", m.method);
        }
    }
    let four_bar = linkage("four-bar");
    let err = mbkf::model::sensors::named_set("piston", &four_bar).unwrap_err();
    assert!(err.to_string().contains("needs a slider"), "{err}");
}

/// A sensor on a slider names its field: a slider the linkage lacks lists
/// the sliders it has; the `piston` set on a linkage without sliders says
/// so.
#[test]
fn a_sensor_on_a_missing_slider_names_its_field() {
    let bad = Scenario::from_json(
        r#"{"mechanism": "slider-crank", "sensors": [{"kind": "sliderAccelerometer", "slider": "pistn"}]}"#,
    )
    .unwrap();
    let err = mbkf::experiment::simulation::Setup::new(&bad).unwrap_err();
    let found: Vec<(String, String)> = err
        .field_errors()
        .iter()
        .map(|e| (e.path.clone(), e.message.clone()))
        .collect();
    assert!(
        found.contains(&(
            "sensors[0].slider".into(),
            "no slider named \"pistn\"; sliders are piston".into()
        )),
        "{found:?}"
    );
    let on_four_bar = Scenario::from_json(r#"{"sensors": "piston"}"#).unwrap();
    let err = mbkf::experiment::simulation::Setup::new(&on_four_bar).unwrap_err();
    assert!(
        err.field_errors()
            .iter()
            .any(|e| e.path == "sensors" && e.message.contains("needs a slider")),
        "{err}"
    );
}

/// Every named set a slider preset carries (the paper's four and `piston`)
/// runs with the errorEKF family and the discrete force-free filters
/// (20 s) to the end: the offset slider-crank's gyroscope and
/// accelerometer sets exist. Its full runs
/// stop at CEKF (no reading time tuned for these kinds beyond the paper's
/// presets) and at the SCKF, whose position drifts past the piston's dead
/// centre (docs/ALGORITHMS.md, "Sliders").
#[test]
fn every_set_a_slider_preset_carries_runs() {
    use mbkf::model::sensors::{all_set_names, named_set};
    let methods = [
        Method::ErrorEkf,
        Method::AerrorEkf,
        Method::ErrorEkfEj,
        Method::Ukf,
    ];
    for name in SLIDER_PRESETS {
        let l = linkage(name);
        let sets: Vec<&str> = all_set_names()
            .filter(|s| named_set(s, &l).is_ok())
            .collect();
        assert_eq!(sets.len(), 5, "{name}: {sets:?}");
        for set in sets {
            let sc = Scenario {
                mechanism: Mechanism::Preset(name.into()),
                sensors: Sensors::Named(set.into()),
                methods: methods.to_vec(),
                duration: 20.0,
                warmup: 5.0,
                ..Scenario::default()
            };
            let r = run(&sc, MAX_HISTORY_POINTS, &mut NativeClock::default()).expect("runs");
            assert!(r.failures.is_empty(), "{name} {set}: {:?}", r.failures);
            // Finite; not all close: on the offset slider-crank errorEKF
            // loses track on gyro-coupler (0.069 m) and accelerometers
            // (0.058 m), where errorEKF_EJ and the UKF keep 0.0023 m and
            // lose it (0.32 m) respectively.
            let position: Vec<f64> = r.methods.iter().map(|m| m.rmse.position[0]).collect();
            assert!(position.iter().all(|x| x.is_finite()), "{name} {set}");
        }
    }
}
