//! Rigid bodies of two or more points (docs/ALGORITHMS.md, "Rigid
//! bodies"): the constant mass matrix and gravity force against the
//! rigid body's own energy, a hinged body against the physical pendulum's
//! equation, the rigid points' places, and the errors of bad bodies.

use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::model::linkage::{Dynamics, Linkage, LinkageDescription, MotionState};

#[path = "common/linkages.rs"]
mod linkages;

/// `J v`, the rotation by +90 degrees.
fn perp(v: [f64; 2]) -> [f64; 2] {
    [-v[1], v[0]]
}

fn point(l: &Linkage, v: &[f64], name: &str, is_position: bool) -> [f64; 2] {
    let k = l
        .description
        .points
        .iter()
        .position(|p| p.name == name)
        .unwrap();
    l.points[k].get(v, is_position)
}

/// Kinetic and potential energy of one body from its rigid motion alone:
/// `m |v_G|^2 / 2 + I_G w^2 / 2` and `-m g . r_G`, with the frame on its
/// first two points (`length` apart) and the centre `c` in that frame.
fn rigid_energy(
    s: &MotionState,
    l: &Linkage,
    ends: [&str; 2],
    mass: f64,
    centre: [f64; 2],
    inertia: f64,
) -> (f64, f64) {
    let (ri, rj) = (point(l, &s.q, ends[0], true), point(l, &s.q, ends[1], true));
    let (vi, vj) = (
        point(l, &s.qd, ends[0], false),
        point(l, &s.qd, ends[1], false),
    );
    let u = [rj[0] - ri[0], rj[1] - ri[1]];
    let len = (u[0] * u[0] + u[1] * u[1]).sqrt();
    let e = [u[0] / len, u[1] / len];
    let n = perp(e);
    let w = (u[0] * (vj[1] - vi[1]) - u[1] * (vj[0] - vi[0])) / (len * len);
    let rel = [
        centre[0] * e[0] + centre[1] * n[0],
        centre[0] * e[1] + centre[1] * n[1],
    ];
    let rg = [ri[0] + rel[0], ri[1] + rel[1]];
    let vg = [vi[0] - w * rel[1], vi[1] + w * rel[0]];
    let kinetic = 0.5 * mass * (vg[0] * vg[0] + vg[1] * vg[1]) + 0.5 * inertia * w * w;
    let g = l.gravity;
    (kinetic, -mass * (g[0] * rg[0] + g[1] * rg[1]))
}

/// States along the free motion of `l`, every `stride` steps of 5 ms.
fn trajectory(l: &Linkage, steps: usize, stride: usize) -> Vec<MotionState> {
    let g = l.g();
    let mut dy = Dynamics::new(l);
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    dy.settle(l, &l.initial_velocities, &vec![0.0; g], &mut s)
        .unwrap();
    let mut next = s.clone();
    let mut out = vec![s.clone()];
    for k in 1..=steps {
        dy.step(l, &s, &vec![0.0; g], 0.005, &mut next).unwrap();
        std::mem::swap(&mut s, &mut next);
        if k % stride == 0 {
            out.push(s.clone());
        }
    }
    out
}

/// `qd^T M qd / 2` and `-Q_g . q` of the natural coordinates equal the sum
/// over the bodies of their rigid-body energies, on the triangle coupler
/// (centre off its line: the `m b J` block and the across gravity term) at
/// states along its motion (kinetic and potential parts apart).
#[test]
fn the_mass_matrix_and_gravity_force_give_the_rigid_body_energy() {
    let l = Linkage::new(&linkages::triangle_coupler_four_bar()).unwrap();
    let zero = vec![0.0; l.n()];
    let mut most: f64 = 0.0;
    for s in trajectory(&l, 600, 60).iter().skip(1) {
        let bodies = [
            (["A", "P1"], 2.0, [1.0, 0.0], 2.0 * 4.0 / 12.0),
            (["B", "P2"], 5.0, [2.5, 0.0], 5.0 * 25.0 / 12.0),
            (["P1", "P2"], 8.0, [3.0, 1.5], 40.0),
        ];
        let (mut kinetic, mut potential) = (0.0, 0.0);
        for (ends, m, c, i) in bodies {
            let (t, v) = rigid_energy(s, &l, ends, m, c, i);
            kinetic += t;
            potential += v;
        }
        let lib_potential = l.energy(&s.q, &zero);
        let lib_kinetic = l.energy(&s.q, &s.qd) - lib_potential;
        assert!(
            (lib_kinetic - kinetic).abs() < 1e-9 * (1.0 + kinetic),
            "kinetic {lib_kinetic} vs {kinetic}"
        );
        // The fixed points' share of -m g . r_G is a constant, zero here
        // (A and B on y = 0, g along y).
        assert!(
            (lib_potential - potential).abs() < 1e-9 * (1.0 + potential.abs()),
            "potential {lib_potential} vs {potential}"
        );
        most = most.max(kinetic);
    }
    assert!(most > 10.0, "the linkage moves: {most} J");
}

/// A body hinged at its first point, with a third point and its centre off
/// both axes, swings as `I_O theta'' = (r_G x m g)_z`, integrated apart by
/// RK4; its third point keeps its place in the body's frame.
#[test]
fn a_hinged_body_swings_as_the_physical_pendulum() {
    let (mass, centre, inertia) = (3.0, [0.6, -0.25], 0.4);
    let d: LinkageDescription = serde_json::from_value(serde_json::json!({
        "name": "hinged plate",
        "points": [
            {"name": "O", "x": 0.0, "y": 0.0, "fixed": true},
            {"name": "A", "x": 1.0, "y": 0.0},
            {"name": "C", "x": 0.3, "y": 0.8}
        ],
        "bars": [],
        "bodies": [{"name": "plate", "points": ["O", "A", "C"], "mass": mass,
                    "centre": centre, "inertia": inertia}],
        "dofs": [{"bar": "plate", "angle": 0.3, "velocity": 1.0}]
    }))
    .unwrap();
    let l = Linkage::new(&d).unwrap();
    assert_eq!((l.n(), l.rigid.len()), (5, 1));
    let g = l.gravity;
    let about_o = inertia + mass * (centre[0] * centre[0] + centre[1] * centre[1]);
    let accel = |theta: f64| {
        let (s, c) = theta.sin_cos();
        let rg = [centre[0] * c - centre[1] * s, centre[0] * s + centre[1] * c];
        mass * (rg[0] * g[1] - rg[1] * g[0]) / about_o
    };
    let (dt, steps) = (0.005, 400);
    let states = trajectory(&l, steps, 1);
    // RK4 at a tenth of the step: its error is far below the trapezoidal
    // rule's O(dt^2).
    let (mut th, mut w) = (0.3, 1.0);
    let h = dt / 10.0;
    let nd = l.n_dependent();
    let mut worst: f64 = 0.0;
    for s in states.iter().skip(1) {
        for _ in 0..10 {
            let f = |th: f64, w: f64| (w, accel(th));
            let k1 = f(th, w);
            let k2 = f(th + h / 2.0 * k1.0, w + h / 2.0 * k1.1);
            let k3 = f(th + h / 2.0 * k2.0, w + h / 2.0 * k2.1);
            let k4 = f(th + h * k3.0, w + h * k3.1);
            th += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            w += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        worst = worst.max((s.q[nd] - th).abs());
        // C at (0.3, 0.8) in the frame of O -> A, A at 1 m.
        let (sn, cs) = s.q[nd].sin_cos();
        let c = point(&l, &s.q, "C", true);
        let want = [0.3 * cs - 0.8 * sn, 0.3 * sn + 0.8 * cs];
        assert!(
            (c[0] - want[0]).abs() < 1e-9 && (c[1] - want[1]).abs() < 1e-9,
            "C at {c:?}, want {want:?}"
        );
    }
    let swing = states.iter().map(|s| s.q[nd]).fold(f64::MIN, f64::max)
        - states.iter().map(|s| s.q[nd]).fold(f64::MAX, f64::min);
    assert!(swing > 1.0, "it swings: {swing} rad");
    // The trapezoidal rule's error at 5 ms over 2 s: about 1e-4 rad.
    assert!(worst < 1e-3, "angle off the pendulum's by {worst} rad");
}

/// Without `centre` and `inertia`, a body's mass lies evenly along its
/// outline: a right triangle with legs 3 and 4 (sides 3, 4, 5) has its
/// centre at the side midpoints weighted by length, and the sides'
/// `m_k l_k^2 / 12` plus their offsets; a two-point body is the slender
/// bar, bit for bit.
#[test]
fn a_body_s_default_centre_and_inertia_are_its_outline_s() {
    let d: LinkageDescription = serde_json::from_value(serde_json::json!({
        "points": [
            {"name": "O", "x": 0.0, "y": 0.0, "fixed": true},
            {"name": "A", "x": 3.0, "y": 0.0},
            {"name": "C", "x": 0.0, "y": 4.0}
        ],
        "bars": [],
        "bodies": [{"name": "t", "points": ["O", "A", "C"], "mass": 12.0}],
        "dofs": [{"bar": "t"}]
    }))
    .unwrap();
    let l = Linkage::new(&d).unwrap();
    // Sides O-A (3, mid (1.5, 0)), A-C (5, mid (1.5, 2)), C-O (4, mid (0, 2)),
    // mass 1 per metre; in the frame of O -> A, which is the drawing's.
    let sides: [(f64, [f64; 2]); 3] = [(3.0, [1.5, 0.0]), (5.0, [1.5, 2.0]), (4.0, [0.0, 2.0])];
    let centre = [
        (3.0 * 1.5 + 5.0 * 1.5) / 12.0,
        (5.0 * 2.0 + 4.0 * 2.0) / 12.0,
    ];
    let inertia: f64 = sides
        .iter()
        .map(|(len, m)| {
            let d2 = (m[0] - centre[0]).powi(2) + (m[1] - centre[1]).powi(2);
            len * (len * len / 12.0 + d2)
        })
        .sum();
    let b = &l.bars[0];
    assert!((b.centre[0] - centre[0]).abs() < 1e-12 && (b.centre[1] - centre[1]).abs() < 1e-12);
    assert!(
        (b.inertia - inertia).abs() < 1e-12,
        "{} vs {inertia}",
        b.inertia
    );
    assert!(!b.slender);

    let four_bar = mbkf::model::linkage::presets::four_bar();
    let mut as_body = four_bar.clone();
    let crank = as_body.bars.remove(0);
    as_body.bodies.push(serde_json::from_value(serde_json::json!({
        "name": "crank", "points": [crank.from, crank.to], "mass": crank.mass, "length": crank.length
    })).unwrap());
    let (a, b) = (
        Linkage::new(&four_bar).unwrap(),
        Linkage::new(&as_body).unwrap(),
    );
    // Same coordinates (points keep their order); the crank's row moves
    // after the other bars, M and Q_g do not change.
    assert_eq!(a.mass(), b.mass());
    assert_eq!(a.gravity_force, b.gravity_force);
}

fn problems(d: serde_json::Value) -> Vec<String> {
    let d: LinkageDescription = serde_json::from_value(d).unwrap();
    match Linkage::new(&d) {
        Ok(_) => vec![],
        Err(mbkf::Error::Invalid(fields)) => fields
            .into_iter()
            .map(|f| format!("{}: {}", f.path, f.message))
            .collect(),
        Err(e) => vec![e.to_string()],
    }
}

fn with_bodies(
    points: serde_json::Value,
    bars: serde_json::Value,
    bodies: serde_json::Value,
    dofs: serde_json::Value,
) -> serde_json::Value {
    serde_json::json!({"points": points, "bars": bars, "bodies": bodies, "dofs": dofs})
}

/// Bad bodies are errors at their field, before any run.
#[test]
fn a_bad_body_is_an_error_at_its_field() {
    let points = serde_json::json!([
        {"name": "O", "x": 0.0, "y": 0.0, "fixed": true},
        {"name": "G", "x": 2.0, "y": 0.0, "fixed": true},
        {"name": "A", "x": 1.0, "y": 0.0},
        {"name": "C", "x": 0.3, "y": 0.8}
    ]);
    let cases = [
        (
            serde_json::json!([{"name": "p", "points": ["O", "A", "X"], "mass": 1.0}]),
            serde_json::json!([{"bar": "p"}]),
            "bodies[0].points[2]: no point named \"X\"",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["O", "A", "A"], "mass": 1.0}]),
            serde_json::json!([{"bar": "p"}]),
            "bodies[0].points[2]: point \"A\" is already in this body",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["O", "A", "G"], "mass": 1.0}]),
            serde_json::json!([{"bar": "p"}]),
            "bodies[0].points: two fixed points hold the body still",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["A", "C", "O"], "mass": 1.0}]),
            serde_json::json!([{"bar": "p"}]),
            "dofs[0].bar: body \"p\" is not hinged at a fixed point by its first two points",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["O", "A"], "mass": 1.0}]),
            serde_json::json!([{"bar": "p"}]),
            "bodies: 2 moving points need 3 bars for 1 DOF(s) (2 x points - DOFs), found 1 (bars, and 2 x points - 3 for each body): the linkage is under-constrained",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["O"], "mass": 1.0}]),
            serde_json::json!([{"bar": "p"}]),
            "bodies[0].points: a body needs 2 to 16 points (got 1)",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["O", "A", "C"], "mass": 1.0, "inertia": 0.0}]),
            serde_json::json!([{"bar": "p"}]),
            "bodies[0].inertia:",
        ),
        (
            serde_json::json!([{"name": "p", "points": ["O", "A", "C"], "mass": 1.0}]),
            serde_json::json!([{"bar": "q"}]),
            "dofs[0].bar: no bar or body named \"q\"; they are p",
        ),
    ];
    for (bodies, dofs, want) in cases {
        let got = problems(with_bodies(
            points.clone(),
            serde_json::json!([]),
            bodies.clone(),
            dofs,
        ));
        assert!(
            got.iter().any(|g| g.starts_with(want)),
            "{bodies}: want {want}, got {got:?}"
        );
    }
    // A bar and a body of the same name.
    let got = problems(with_bodies(
        points,
        serde_json::json!([{"name": "p", "from": "O", "to": "C", "mass": 1.0}]),
        serde_json::json!([{"name": "p", "points": ["O", "A"], "mass": 1.0}]),
        serde_json::json!([{"bar": "p"}]),
    ));
    assert!(
        got.iter()
            .any(|g| g.starts_with("bodies[0].name: duplicate bar or body name \"p\"")),
        "{got:?}"
    );
}

/// Every method runs on the linkages with bodies, with the named sensor
/// sets found on them (a gyroscope on the body hinged at the crank's tip).
/// CEKF and CEKF_TR run with the four-bar preset's tuned intensity (3
/// rad^2/s^3) and gyroscope reading time (100 s): at the custom linkage's
/// defaults (`plantNoise`, 1 s) they lose the covariance's definiteness on
/// a custom four-bar of bars alone too.
#[test]
fn every_method_runs_on_linkages_with_bodies() {
    let names: Vec<&str> = mbkf::observers::METHODS.iter().map(|m| m.name).collect();
    let (cekf, others): (Vec<&str>, Vec<&str>) = names.iter().partition(|m| m.starts_with("CEKF"));
    for d in [
        linkages::triangle_coupler_four_bar(),
        linkages::watt_six_bar(),
        linkages::disc_crank_four_bar(),
    ] {
        for sensors in ["encoder", "gyro-coupler"] {
            for (methods, filter) in [
                (&others, serde_json::json!({"plantNoise": 0.01})),
                (
                    &cekf,
                    if sensors == "encoder" {
                        serde_json::json!({"plantNoise": 3.0})
                    } else {
                        serde_json::json!({"plantNoise": 3.0, "readingTime": 100.0})
                    },
                ),
            ] {
                let text = serde_json::json!({
                    "mechanism": d, "sensors": sensors, "methods": methods,
                    "duration": 3, "warmup": 1, "filter": filter
                });
                let sc = Scenario::from_json(&text.to_string()).unwrap();
                let r = run(&sc, 200, &mut NativeClock::default())
                    .unwrap_or_else(|e| panic!("{} {sensors}: {e}", d.name));
                let failed: Vec<String> = r
                    .failures
                    .iter()
                    .map(|f| format!("{} at {} s: {}", f.method.name(), f.time, f.reason))
                    .collect();
                assert!(failed.is_empty(), "{} {sensors}: {failed:?}", d.name);
                assert_eq!(r.methods.len(), methods.len());
            }
        }
    }
}

/// `modelErrors.bars` names a body too: the model's body is the real one
/// scaled (length, centre, the rigid point's place, inertia by mass x
/// length^2 x inertiaScale); an inertia factor on a bar is an error at
/// its field.
#[test]
fn model_errors_scale_a_body_as_a_whole() {
    use mbkf::experiment::simulation::Setup;
    let scenario = |errors: serde_json::Value| {
        let text = serde_json::json!({
            "mechanism": linkages::triangle_coupler_four_bar(), "sensors": "encoder",
            "methods": ["errorEKF"], "duration": 3, "warmup": 1,
            "filter": {"plantNoise": 0.01}, "modelErrors": {"bars": errors}
        });
        Scenario::from_json(&text.to_string()).and_then(|sc| Setup::new(&sc))
    };
    let s = scenario(serde_json::json!([
        {"bar": "coupler", "massScale": 1.5, "lengthScale": 1.1, "inertiaScale": 2.0}
    ]))
    .unwrap();
    let (t, m) = (&s.truth.bars[2], &s.model.bars[2]);
    assert_eq!(t.name, "coupler");
    assert!((m.mass - 12.0).abs() < 1e-12);
    assert!((m.length - 8.8).abs() < 1e-12);
    assert!((m.centre[0] - 3.3).abs() < 1e-12 && (m.centre[1] - 1.65).abs() < 1e-12);
    assert!(
        (m.inertia - 40.0 * 1.5 * 1.21 * 2.0).abs() < 1e-9,
        "{}",
        m.inertia
    );
    // The rigid point keeps its place per unit length.
    let (tr, mr) = (&s.truth.rigid[0], &s.model.rigid[0]);
    assert_eq!((tr.a, tr.b), (mr.a, mr.b));
    let err = scenario(serde_json::json!([{"bar": "crank", "inertiaScale": 2.0}])).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("modelErrors.bars[0].inertiaScale"), "{text}");
}

/// A body whose third point cannot reach the links it drives (the Watt
/// six-bar's rocker with E drawn 20 m up, beyond the reach of E-F-G): the
/// scenario is refused before any run, at the mechanism and at one of the
/// second loop's elements.
#[test]
fn a_body_that_cannot_stay_rigid_with_the_others_is_refused_at_an_element() {
    let mut d = linkages::watt_six_bar();
    // The links keep the lengths of the drawing (their described ends).
    d.bars[2].length = Some((1.5f64.powi(2) + 1.0).sqrt());
    d.bars[3].length = Some((1.0f64 + 3.5 * 3.5).sqrt());
    let e = d.points.iter_mut().find(|p| p.name == "E").unwrap();
    e.y = 20.0;
    let text = serde_json::json!({
        "mechanism": d, "sensors": "encoder", "methods": ["errorEKF"],
        "duration": 3, "warmup": 1, "filter": {"plantNoise": 0.01}
    });
    let err = Scenario::from_json(&text.to_string())
        .and_then(|sc| mbkf::experiment::simulation::Setup::new(&sc))
        .unwrap_err();
    let paths: Vec<&str> = err.field_errors().iter().map(|e| e.path.as_str()).collect();
    assert_eq!(paths[0], "mechanism", "{err}");
    let second_loop = [
        "mechanism.bars[2]",
        "mechanism.bars[3]",
        "mechanism.bodies[0].points[2]",
    ];
    assert!(paths.len() == 2 && second_loop.contains(&paths[1]), "{err}");
}
