//! Observability before a run (src/trust/, docs/ALGORITHMS.md,
//! "Observability"): the Gramian against the rank of the textbook
//! observability matrix on linear systems, the covariance recursion with
//! plant noise on a linear system whose answer is known, and the verdicts
//! on linkages whose answer is known by hand.

use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::trust::gramian::Gramian;
use mbkf::trust::observability::{observability, Family, Observability, Verdict};
use mbkf::trust::riccati::Riccati;
use nalgebra::DMatrix;

fn of(json: &str) -> Observability {
    let sc = Scenario::from_json(json).unwrap();
    observability(&Setup::new(&sc).unwrap()).unwrap()
}

/// The rank of `O = [H; H F; ...; H F^(n-1)]` by SVD, independently of
/// the Gramian.
fn observability_matrix_rank(f: &DMatrix<f64>, h: &DMatrix<f64>) -> usize {
    let n = f.nrows();
    let mut rows = Vec::new();
    let mut hf = h.clone();
    for _ in 0..n {
        rows.push(hf.clone());
        hf = &hf * f;
    }
    let mut o = DMatrix::zeros(n * h.nrows(), n);
    for (k, r) in rows.iter().enumerate() {
        o.view_mut((k * h.nrows(), 0), (h.nrows(), n)).copy_from(r);
    }
    o.rank(1e-9)
}

/// A constant system over `steps` steps, a reading after each.
fn gramian_of(f: &DMatrix<f64>, h: &DMatrix<f64>, std: &[f64], steps: usize) -> Gramian {
    let mut g = Gramian::new(f.nrows(), h.nrows());
    for _ in 0..steps {
        g.propagate(f);
        g.observe(h, std);
    }
    g
}

#[test]
fn the_gramians_rank_is_the_observability_matrixs_on_linear_systems() {
    let dt = 0.01;
    // Position and velocity of a double integrator read by position, and a
    // third state nothing reads: rank 2.
    let f = DMatrix::from_row_slice(3, 3, &[1.0, dt, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.9]);
    let h = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
    let s = gramian_of(&f, &h, &[0.01], 200).summary(&[1.0; 3]);
    assert_eq!(observability_matrix_rank(&f, &h), 2);
    assert_eq!(s.rank, 2);
    assert!(s.condition.is_infinite());
    assert!(
        s.variance_ratio[0] < 1e-3 && s.variance_ratio[1] < 1e-2,
        "{s:?}"
    );
    assert_eq!(s.variance_ratio[2], 1.0);
    // The third state driving the velocity: rank 3, finite conditioning.
    let mut f3 = f.clone();
    f3[(1, 2)] = dt;
    let s = gramian_of(&f3, &h, &[0.01], 200).summary(&[1.0; 3]);
    assert_eq!(observability_matrix_rank(&f3, &h), 3);
    assert_eq!(s.rank, 3);
    assert!(s.condition.is_finite() && s.condition > 1.0);
    assert!(s.variance_ratio.iter().all(|&r| r < 0.9), "{s:?}");
    // Two states read only by their sum: rank 1 of 2, neither observed.
    let f2 = DMatrix::identity(2, 2);
    let h2 = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let s = gramian_of(&f2, &h2, &[0.01], 100).summary(&[1.0; 2]);
    assert_eq!((observability_matrix_rank(&f2, &h2), s.rank), (1, 1));
    assert!(s.variance_ratio.iter().all(|&r| r > 0.49), "{s:?}");
}

#[test]
fn the_gramian_is_the_sum_of_phi_h_r_h_phi() {
    let f = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, -0.2, 0.95]);
    let h = DMatrix::from_row_slice(1, 2, &[0.5, 1.0]);
    let std = 0.2;
    let g = gramian_of(&f, &h, &[std], 3);
    let mut w = DMatrix::zeros(2, 2);
    let mut phi = DMatrix::identity(2, 2);
    for _ in 0..3 {
        phi = &f * phi;
        w += phi.transpose() * h.transpose() * &h * &phi / (std * std);
    }
    assert!((g.matrix() - w).abs().max() < 1e-12);
}

#[test]
fn an_unobservable_random_walk_keeps_its_open_loop_variance() {
    // A position read directly and a random walk nothing reads or feeds:
    // the readings pin the first down, the second keeps its open-loop
    // variance (prior plus the steps' plant noise). Without the plant
    // noise the first would read as observed too, but so would a drifting
    // state; with it the first's filtered variance stays bounded.
    let f = DMatrix::<f64>::identity(2, 2);
    let h = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let r = DMatrix::from_element(1, 1, 1e-4);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e-3, 1e-3]));
    let mut k = Riccati::new(DMatrix::identity(2, 2), q, vec![f64::INFINITY; 2]);
    for step in 1..=200 {
        k.propagate(&f);
        k.observe(&h, &r);
        if step > 100 {
            k.judge();
        }
    }
    let ratio = k.variance_ratio();
    assert!(ratio[0] < 0.01, "{ratio:?}");
    assert_eq!(ratio[1], 1.0, "{ratio:?}");
    assert!((k.open_loop()[(1, 1)] - 1.2).abs() < 1e-12);
    assert!((k.filtered()[(1, 1)] - 1.2).abs() < 1e-12);
    // Read by its sum with the first, the walk is observed: the first is
    // known, so the sum gives the second.
    let h2 = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 1.0]);
    let r2 = DMatrix::identity(2, 2) * 1e-4;
    let q = DMatrix::identity(2, 2) * 1e-3;
    let mut k = Riccati::new(DMatrix::identity(2, 2), q, vec![f64::INFINITY; 2]);
    for _ in 0..200 {
        k.propagate(&f);
        k.observe(&h2, &r2);
        k.judge();
    }
    assert!(k.variance_ratio()[1] < 0.5, "{:?}", k.variance_ratio());
}

#[test]
fn a_pendulum_with_an_encoder_observes_everything() {
    let o = of(r#"{"mechanism": "pendulum", "sensors": "encoder"}"#);
    assert_eq!(o.readings, 1200);
    for f in &o.families {
        assert_eq!(f.rank, f.states, "{:?}", f.family);
        assert!(f.condition.is_finite());
        let d = &f.dofs[0];
        assert_eq!(d.dof, "rod");
        assert_eq!(d.position.verdict, Verdict::Observed);
        assert_eq!(d.velocity.verdict, Verdict::Observed);
        let force = d.force.map(|s| s.verdict);
        let expected = (f.family == Family::ForceStates).then_some(Verdict::Observed);
        assert_eq!(force, expected);
        assert_eq!(d.reason, None);
    }
    assert!(o.text().contains("every DOF observed"), "{}", o.text());
}

#[test]
fn an_accelerometer_on_the_pivot_without_gravity_observes_nothing() {
    // It reads the pivot's acceleration, zero whatever the motion: no
    // state enters its row of H.
    let o = of(r#"{"mechanism": "pendulum", "sensors": [
        {"kind": "accelerometer", "bar": "rod", "distance": 0, "axisAngle": 0, "gravity": false}]}"#);
    for f in &o.families {
        assert_eq!(f.rank, 0, "{:?}", f.family);
        let d = &f.dofs[0];
        assert_eq!(d.position.verdict, Verdict::NotObserved);
        assert_eq!(d.velocity.verdict, Verdict::NotObserved);
        let reason = d.reason.as_deref().unwrap();
        assert!(reason.starts_with("rod: position not observed"), "{reason}");
        assert!(
            reason.contains("no sensor's reading depends on it (accel rod @0 m 0° no g)"),
            "{reason}"
        );
    }
    // The text lists the families of the scenario's methods (the paper's:
    // with force states).
    let text = o.text();
    assert!(
        text.contains("with force states rank 0 of 3, 1 DOF(s) not fully observed"),
        "{text}"
    );
    assert!(
        text.contains("\n  with force states: rod: position not observed"),
        "{text}"
    );
}

#[test]
fn a_gyroscope_on_one_of_two_free_pendulums_leaves_the_other_unobserved() {
    // Two pendulums in one linkage share nothing: the second DOF's states
    // are in the Gramian's null space, and the reason names the sensor
    // that reads only the first.
    let o = of(r#"{"mechanism": {"points": [
          {"name": "O1", "x": 0, "y": 0, "fixed": true}, {"name": "P1", "x": 1, "y": 0},
          {"name": "O2", "x": 3, "y": 0, "fixed": true}, {"name": "P2", "x": 4, "y": 0}],
        "bars": [{"name": "a", "from": "O1", "to": "P1", "mass": 1},
                 {"name": "b", "from": "O2", "to": "P2", "mass": 1}],
        "dofs": [{"bar": "a", "angle": -0.5}, {"bar": "b", "angle": -0.3}]},
      "sensors": [{"kind": "gyroscope", "bar": "a"}], "filter": {"plantNoise": 1e-3}}"#);
    for f in &o.families {
        assert_eq!(f.rank, f.states / 2, "{:?}", f.family);
        assert_eq!(f.dofs[0].reason, None, "{:?}", f.dofs[0]);
        let b = &f.dofs[1];
        assert_eq!(b.position.verdict, Verdict::NotObserved);
        assert_eq!(b.velocity.verdict, Verdict::NotObserved);
        assert!(
            b.reason.as_deref().unwrap().contains("(gyro a)"),
            "{:?}",
            b.reason
        );
    }
}

#[test]
fn a_five_bar_with_one_crank_gyroscope_loses_the_other_crank() {
    // The linearized five-bar couples its cranks (the A block of F): the
    // Gramian alone, without plant noise, calls the left crank observed
    // through the right crank's gyroscope. With each family's plant noise
    // the readings cannot keep the left crank's angle within its prior,
    // which is what the runs show (it drifts). The right crank stays
    // observed in the family with force states.
    let right = of(
        r#"{"mechanism": "five-bar", "sensors": [{"kind": "gyroscope", "bar": "right-crank"}]}"#,
    );
    for f in &right.families {
        let (left, own) = (&f.dofs[0], &f.dofs[1]);
        assert_eq!(
            (left.dof.as_str(), own.dof.as_str()),
            ("left-crank", "right-crank")
        );
        assert_eq!(
            left.position.verdict,
            Verdict::NotObserved,
            "{:?}",
            f.family
        );
        assert!(left.position.gramian_ratio < 0.1, "{left:?}");
        let reason = left.reason.as_deref().unwrap();
        assert!(
            reason.starts_with("left-crank: position not observed"),
            "{reason}"
        );
        assert!(
            reason.contains("only gyro right-crank depends on it, through the coupling"),
            "{reason}"
        );
        assert_eq!(own.velocity.verdict, Verdict::Observed, "{own:?}");
    }
    assert_eq!(right.families[0].dofs[1].reason, None);
    assert!(
        right.text().contains("1 DOF(s) not fully observed"),
        "{}",
        right.text()
    );
    // Both cranks' gyroscopes (the paper's set): both observed.
    let both = of(r#"{"mechanism": "five-bar", "sensors": "gyro-crank"}"#);
    for f in &both.families {
        assert!(f.all_observed(), "{:?}: {:?}", f.family, f.dofs);
    }
}

#[test]
fn the_four_bars_accelerometers_fix_the_angle_far_better_with_the_force_estimated() {
    // An accelerometer reads the acceleration: with force states it is a
    // state the readings pin down; without them it is the dynamics' plus
    // the plant noise's white acceleration, which the readings carry as
    // noise. The force-free family keeps fifty times more of the angle's
    // variance (measured: 0.0018 and 0.090 of its prior).
    let o = of(r#"{"mechanism": "four-bar", "sensors": "accelerometers"}"#);
    let (full, free) = (&o.families[0], &o.families[1]);
    assert_eq!(
        (full.family, free.family),
        (Family::ForceStates, Family::ForceFree)
    );
    let (a, b) = (
        full.dofs[0].position.variance_ratio,
        free.dofs[0].position.variance_ratio,
    );
    assert!(b > 20.0 * a, "with force states {a}, force-free {b}");
    assert_eq!(full.representative, "errorEKF");
    assert_eq!(free.representative, "errorEKF_CF");
    assert_eq!(free.plant_noise, 3e-2);
}
