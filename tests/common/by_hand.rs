//! The pieces the by-hand tests of the filter share (`tests/filter_by_hand.rs`,
//! `tests/robust_by_hand.rs`): the transition matrix written out from its
//! blocks, and entrywise comparisons at a stated tolerance.
#![allow(dead_code)]

use mbkf::experiment::run::ThreeSimulations;
use mbkf::filter::adaptation::MlPlantNoise;
use mbkf::filter::shaping::PsiShaping;
use mbkf::filter::{ErrorStateModel, KalmanFilter};
use mbkf::model::linkage::{Dynamics, Linkage, MotionState};
use mbkf::model::observed::LinkageModel;
use mbkf::model::sensors::{MeasurementJacobian, SensorSet};
use mbkf::observers::ObserverOptions;
use mbkf::observers::{Method, Observer};
use nalgebra::DMatrix;

/// AerrorEKF_SH as a plain generic filter over the linkage model, its
/// add-ons visible.
pub type Filter = KalmanFilter<LinkageModel, (Option<MlPlantNoise>, Option<PsiShaping>)>;

/// AerrorEKF_SH with `options` (ML window and shaping set) on the run's
/// model, built from its pieces, and the same method as the run builds it
/// (which must give the same numbers, bit for bit).
pub fn adaptive_shaping_filter(
    sims: &ThreeSimulations,
    options: &ObserverOptions,
) -> (Filter, Observer) {
    let (l, sensors) = (&sims.setup.model, &sims.setup.model_sensors);
    let (g, m, n) = (l.g(), sensors.len(), 3 * l.g());
    let dt = sims.setup.scenario.dt;
    let add_ons = options.error_state().expect("an errorEKF-family method");
    let ml = add_ons.adaptation.expect("an adaptive method");
    let shaping = add_ons.shaping.expect("a shaping method");
    let model = LinkageModel::new(l.clone(), sensors.clone(), sims.model_initial.clone(), dt);
    let hooks = (
        Some(MlPlantNoise::new(model.noise_states(), ml)),
        Some(PsiShaping::new(shaping, n, g, m)),
    );
    let p0 = DMatrix::identity(n, n) * options.initial_covariance;
    let kf = KalmanFilter::new(model, hooks, p0, vec![options.plant_noise; g]);
    (
        kf,
        sims.observer_with(Method::AERROR_EKF_SH, options.clone())
            .unwrap(),
    )
}

/// One prediction of the linkage model recomputed from the model's public
/// pieces: `F` from `A`, `B` at `state` with the `carried` force, the
/// integrator's step, `H` and the predicted readings there.
pub struct Prediction {
    pub f: DMatrix<f64>,
    pub predicted: MotionState,
    pub h: DMatrix<f64>,
    pub expected: Vec<f64>,
}

/// `dy` is the run's one dynamics workspace: the integrator's first
/// iterate depends on its last steps (src/model/linkage/predictor.rs), and
/// a fresh workspace would stop at another point within the step's
/// round-off tolerance.
pub fn predict(
    l: &Linkage,
    sensors: &SensorSet,
    dy: &mut Dynamics,
    state: &MotionState,
    carried: &[f64],
    dt: f64,
) -> Prediction {
    let (g, m) = (l.g(), sensors.len());
    let mut work = MotionState::zeros(l.n());
    let (mut a, mut b) = (DMatrix::zeros(g, g), DMatrix::zeros(g, g));
    dy.state_jacobians(l, state, carried, &mut work, &mut a, &mut b)
        .expect("Jacobians");
    let f = transition(&a, &b, dt);
    let mut predicted = MotionState::zeros(l.n());
    dy.step(l, state, carried, dt, &mut predicted)
        .expect("step");
    let mut h = DMatrix::zeros(m, 3 * g);
    MeasurementJacobian::new(l, m)
        .compute(sensors, l, dy, &predicted, &mut h)
        .expect("H");
    let mut expected = vec![0.0; m];
    sensors.measure(&predicted, &mut expected);
    Prediction {
        f,
        predicted,
        h,
        expected,
    }
}

/// Relative agreement required of every recomputed quantity. The test's
/// P and the filter's are accumulated over 14 steps by different product
/// orders; with ML window 1 the plant noise is one correction squared,
/// which doubles their rounding: 1.1e-12 measured there (four-bar
/// gyro-crank), at most 6e-13 in every other case. A wrong term moves the
/// numbers by 1e-6 or more (docs/MUTATIONS.md).
pub const TOL: f64 = 2e-12;

/// `|a - b| <= TOL * scale` entrywise, with `scale` the larger magnitude
/// of the two entries or `floor`, whichever is larger.
pub fn close(what: &str, k: usize, a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len(), "{what}");
    let mut worst = 0.0_f64;
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let scale = x.abs().max(y.abs()).max(floor);
        let r = (x - y).abs() / scale;
        assert!(
            r <= TOL,
            "step {k}, {what}[{i}]: filter {x:e}, by hand {y:e} (relative {r:e})"
        );
        worst = worst.max(r);
    }
    worst
}

/// Entrywise closeness of matrices, the floor relative to the largest
/// entry of the row and the column (so that small blocks of P are compared
/// at their own scale, not at that of the acceleration block).
pub fn close_matrix(what: &str, k: usize, a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape(), "{what}");
    let mut worst = 0.0_f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let diag = (b[(i, i.min(b.ncols() - 1))].abs() * b[(j.min(b.nrows() - 1), j)].abs())
                .sqrt()
                .max(1e-300);
            let floor = if a.is_square() {
                diag
            } else {
                b.row(i).amax().max(1e-300)
            };
            let r = (a[(i, j)] - b[(i, j)]).abs() / a[(i, j)].abs().max(b[(i, j)].abs()).max(floor);
            assert!(
                r <= TOL,
                "step {k}, {what}[{i},{j}]: filter {:e}, by hand {:e} (relative {r:e})",
                a[(i, j)],
                b[(i, j)]
            );
            worst = worst.max(r);
        }
    }
    worst
}

/// `F` of docs/ALGORITHMS.md, "Transition and covariance prediction", block
/// by block:
/// `[[I + dt^2/2 A, dt I + dt^2/2 B, dt^2/2 I], [dt A, I + dt B, dt I], [0, 0, I]]`.
pub fn transition(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> DMatrix<f64> {
    let g = a.nrows();
    let i = DMatrix::<f64>::identity(g, g);
    let h2 = 0.5 * dt * dt;
    let blocks = [
        [&i + a * h2, &i * dt + b * h2, &i * h2],
        [a * dt, &i + b * dt, &i * dt],
        [DMatrix::zeros(g, g), DMatrix::zeros(g, g), i.clone()],
    ];
    let mut f = DMatrix::zeros(3 * g, 3 * g);
    for (r, row) in blocks.iter().enumerate() {
        for (c, block) in row.iter().enumerate() {
            f.view_mut((r * g, c * g), (g, g)).copy_from(block);
        }
    }
    f
}
