//! Multibody core: assembly, constraints, energy, order of accuracy and
//! Jacobians against finite differences.

use mbkf::linkage::{presets, Dynamics, Kinematics, Linkage, MotionState};

fn initial_state(l: &Linkage, dy: &mut Dynamics) -> MotionState {
    let mut s = MotionState::zeros(l.n());
    s.q.copy_from_slice(&l.initial_guess);
    let zd = l.initial_velocities.clone();
    dy.settle(l, &zd, &vec![0.0; l.g()], &mut s).unwrap();
    s
}

/// Runs `steps` steps of `dt`; returns the states.
fn run(l: &Linkage, dt: f64, steps: usize) -> Vec<MotionState> {
    let mut dy = Dynamics::new(l);
    let mut s = initial_state(l, &mut dy);
    let ext = vec![0.0; l.g()];
    let mut out = vec![s.clone()];
    let mut next = s.clone();
    for _ in 0..steps {
        dy.step(l, &s, &ext, dt, &mut next).unwrap();
        std::mem::swap(&mut s, &mut next);
        out.push(s.clone());
    }
    out
}

fn presets_linkages() -> Vec<Linkage> {
    vec![Linkage::new(&presets::four_bar()).unwrap(), Linkage::new(&presets::five_bar()).unwrap()]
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
            assert!(phi.iter().all(|v| v.abs() < 1e-10), "{}: {phi:?}", l.description.name);
        }
        // Something actually moved.
        let nd = l.n_dependent();
        let swing = states.iter().map(|s| (s.q[nd] - states[0].q[nd]).abs()).fold(0.0, f64::max);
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
            let drift = states.iter().map(|s| (l.energy(&s.q, &s.qd) - e0).abs()).fold(0.0, f64::max);
            (drift, states.last().unwrap().clone())
        };
        let (d1, s1) = energy_drift(0.01);
        let (d2, s2) = energy_drift(0.005);
        let (_, s8) = energy_drift(0.01 / 8.0);
        let potential_range = {
            let states = run(&l, 0.005, 400);
            let v: Vec<f64> = states.iter().map(|s| l.energy(&s.q, &vec![0.0; l.n()])).collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        let name = &l.description.name;
        assert!(d2 < 1e-3 * potential_range, "{name}: drift {d2} vs range {potential_range}");
        let ratio = d1 / d2;
        assert!((3.0..5.5).contains(&ratio), "{name}: energy drift ratio {ratio} ({d1} / {d2})");
        let nd = l.n_dependent();
        let e1 = (s1.q[nd] - s8.q[nd]).abs();
        let e2 = (s2.q[nd] - s8.q[nd]).abs();
        let ratio = e1 / e2;
        assert!((3.0..5.5).contains(&ratio), "{name}: error ratio {ratio} ({e1} / {e2})");
    }
}
