//! The generic Kalman step (src/filter/kalman.rs) on small linear models,
//! against a textbook Kalman filter written here independently (plain
//! nalgebra: x- = A x, P- = A P A^T + Q, K = P- C^T S^-1, x = x- + K (y - C x-),
//! P = (I - K C) P- (I - K C)^T + K R K^T): the same estimates and
//! covariances to 1e-12.

use mbkf::filter::augmented::{AugmentedModel, AugmentedShaping};
use mbkf::filter::{Correction, Hook, KalmanFilter};
use nalgebra::{DMatrix, DVector};

#[path = "common/augmented.rs"]
mod augmented;
#[path = "common/linear.rs"]
mod linear;
use augmented::augmented_system;
use linear::{system, Linear, Textbook};

/// Deterministic pseudo-readings (no randomness needed: both filters see
/// the same numbers).
fn reading(k: usize) -> Vec<f64> {
    let t = k as f64 * 0.01;
    vec![
        (3.0 * t).sin() + 0.03 * (37.0 * t).cos(),
        3.0 * (3.0 * t).cos() + 0.1 * (53.0 * t).sin(),
    ]
}

fn close(a: &[f64], b: &[f64], what: &str, k: usize) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let scale = x.abs().max(y.abs()).max(1.0);
        assert!(
            (x - y).abs() <= 1e-12 * scale,
            "step {k}: {what}[{i}] = {x} here, {y} in the textbook filter"
        );
    }
}

fn run_against_textbook(q: Vec<f64>, readings: impl Fn(usize) -> Option<Vec<f64>>) {
    let dt = 0.01;
    let (a, c, std) = system(dt);
    let x0 = DVector::from_column_slice(&[0.3, -0.2, 0.1]);
    let p0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[0.5, 0.2, 0.1]));
    let model = Linear::new(&a, &c, &std, x0.clone());
    let mut filter = KalmanFilter::new(model, (), p0.clone(), q.clone());
    let mut qm = DMatrix::zeros(3, 3);
    qm[(2, 2)] = q[0];
    let mut book = Textbook::new(
        a,
        c,
        qm,
        DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s))),
        x0,
        p0,
    );
    for k in 1..=400 {
        let y = readings(k);
        filter.step(y.as_deref()).expect("the filter steps");
        book.step(y.as_deref());
        close(filter.model.xhat.as_slice(), book.x.as_slice(), "x", k);
        close(filter.covariance().as_slice(), book.p.as_slice(), "P", k);
        let got = filter
            .innovation_statistics()
            .map(|s| (s.normalized, s.log_det, s.dimension));
        match (got, book.statistics) {
            (None, None) => {}
            (Some(got), Some(want)) => {
                close(
                    &[got.0, got.1],
                    &[want.0, want.1],
                    "nu^T S^-1 nu, ln det S",
                    k,
                );
                assert_eq!(got.2, want.2, "step {k}: the readings present");
            }
            other => panic!("step {k}: the statistics {other:?}"),
        }
    }
}

#[test]
fn the_step_is_a_textbook_kalman_filter() {
    run_against_textbook(vec![0.4], |k| Some(reading(k)));
}

#[test]
fn steps_without_readings_only_predict() {
    run_against_textbook(vec![0.4], |k| (k % 3 == 0).then(|| reading(k)));
}

#[test]
fn a_nan_reading_leaves_that_sensor_out() {
    run_against_textbook(vec![0.4], |k| {
        let mut y = reading(k);
        if k % 2 == 0 {
            y[1] = f64::NAN;
        }
        if k % 7 == 0 {
            y[0] = f64::NAN;
        }
        Some(y)
    });
}

/// A hook that doubles the plant noise before every prediction: the filter
/// then equals the textbook filter with Q doubled step by step.
#[derive(Clone)]
struct Doubling {
    /// The model's state when the hook last ran (after the absorption).
    absorbed: DVector<f64>,
}

impl Hook<Linear> for Doubling {
    fn before_prediction(&mut self, _m: &mut Linear, q: &mut [f64]) {
        for v in q {
            *v *= 2.0;
        }
    }
    /// The hook sees this step's gain and innovation: its correction is
    /// `K y` of them (recomputed here), and the model has absorbed it.
    fn after_correction(&mut self, m: &mut Linear, c: &Correction<'_>, _q: &mut [f64]) {
        let ky = c.gain * DVector::from_column_slice(c.innovation);
        for i in 0..c.x.len() {
            assert!((ky[i] - c.correction[i]).abs() <= 1e-12 * (1.0 + ky[i].abs()));
        }
        self.absorbed = m.xhat.clone();
    }
}

#[test]
fn hooks_run_at_their_points() {
    let dt = 0.01;
    let (a, c, std) = system(dt);
    let x0 = DVector::zeros(3);
    let p0 = DMatrix::identity(3, 3);
    let model = Linear::new(&a, &c, &std, x0.clone());
    let hook = Doubling {
        absorbed: DVector::zeros(3),
    };
    let mut filter = KalmanFilter::new(model, hook, p0.clone(), vec![1e-3]);
    let mut book = Textbook::new(
        a,
        c,
        DMatrix::zeros(3, 3),
        DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s))),
        x0,
        p0,
    );
    for k in 1..=20 {
        book.q[(2, 2)] = 1e-3 * 2f64.powi(k as i32);
        let y = reading(k);
        filter.step(Some(&y)).expect("steps");
        book.step(Some(&y));
        close(filter.model.xhat.as_slice(), book.x.as_slice(), "x", k);
        close(filter.covariance().as_slice(), book.p.as_slice(), "P", k);
        assert_eq!(filter.plant_noise(), &[1e-3 * 2f64.powi(k as i32)]);
        // after_correction runs after the absorption, not before it.
        assert_eq!(filter.hooks.absorbed, filter.model.xhat);
    }
}

/// The augmented model (src/filter/augmented.rs) with constant weights is
/// the textbook filter on the augmented linear system
/// `[x; w]' = [[A, I], [0, W]] [x; w]`, `y = [C 0] [x; w]`, noise on the
/// noise states' last entry: its nominal state plus the noise states' part
/// of the prior is the textbook estimate of `x`.
#[test]
fn the_augmented_model_is_a_textbook_filter_on_the_augmented_system() {
    let dt = 0.01;
    let (a, c, std) = system(dt);
    let weight = 0.7;
    let params = AugmentedShaping {
        window: 250,
        initial_weight: weight,
        noise: vec![0.3],
        initial_noise_covariance: 1e-3,
    };
    let inner = Linear::new(&a, &c, &std, DVector::zeros(3));
    let model = AugmentedModel::new(inner, &params);
    let p0 = model.initial_covariance(0.5, &params);
    let mut filter = KalmanFilter::new(model, (), p0.clone(), params.noise.clone());
    let (fa, ca, qa) = augmented_system(&a, &c, weight, 0.3);
    let mut book = Textbook::new(
        fa,
        ca,
        qa,
        DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s))),
        DVector::zeros(6),
        p0,
    );
    for k in 1..=300 {
        let y = reading(k);
        filter.step(Some(&y)).expect("steps");
        book.step(Some(&y));
        // After a correction the error state is absorbed: x = xhat, and the
        // noise states are the posterior's second half.
        close(
            filter.model.inner().xhat.as_slice(),
            &book.x.as_slice()[..3],
            "x",
            k,
        );
        close(&filter.posterior()[3..], &book.x.as_slice()[3..], "w", k);
        close(filter.covariance().as_slice(), book.p.as_slice(), "P", k);
    }
}
