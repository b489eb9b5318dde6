//! The generic Kalman step (src/filter/kalman.rs) on small linear models,
//! against a textbook Kalman filter written here independently (plain
//! nalgebra: x- = A x, P- = A P A^T + Q, K = P- C^T S^-1, x = x- + K (y - C x-),
//! P = (I - K C) P- (I - K C)^T + K R K^T): the same estimates and
//! covariances to 1e-12.

use mbkf::filter::augmented::{AugmentedModel, AugmentedShaping};
use mbkf::filter::{Correction, ErrorStateModel, Hook, KalmanFilter};
use nalgebra::{DMatrix, DVector};
use std::ops::Range;

#[path = "common/augmented.rs"]
mod augmented;
use augmented::augmented_system;

/// x_{k+1} = A x_k (+ plant noise), y = C x (+ reading noise), observed as
/// an error state: the nominal `xhat` moves by A, the error is absorbed.
#[derive(Debug, Clone)]
struct Linear {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    std: Vec<f64>,
    xhat: DVector<f64>,
    noise: Range<usize>,
}

impl Linear {
    /// `x' = A x`, `y = C x` with reading noise `std`, from `xhat`; the plant
    /// noise acts on the last state (the shape of [`system`]'s).
    fn new(a: &DMatrix<f64>, c: &DMatrix<f64>, std: &[f64], xhat: DVector<f64>) -> Self {
        Linear {
            a: a.clone(),
            c: c.clone(),
            std: std.to_vec(),
            xhat,
            noise: 2..3,
        }
    }
}

impl ErrorStateModel for Linear {
    fn state_len(&self) -> usize {
        self.a.nrows()
    }
    fn reading_len(&self) -> usize {
        self.c.nrows()
    }
    fn noise_states(&self) -> Range<usize> {
        self.noise.clone()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn predict(&mut self, x_prior: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        self.xhat = &self.a * &self.xhat;
        x_prior.fill(0.0);
        f.copy_from(&self.a);
        Ok(())
    }
    fn observe(&mut self, expected: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        expected.copy_from_slice((&self.c * &self.xhat).as_slice());
        h.copy_from(&self.c);
        Ok(())
    }
    fn absorb(&mut self, x: &[f64]) -> Result<(), String> {
        self.xhat += DVector::from_column_slice(x);
        Ok(())
    }
    fn skip_correction(&mut self, _x_prior: &[f64]) -> Result<(), String> {
        Ok(())
    }
}

/// The textbook filter.
struct Textbook {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    x: DVector<f64>,
    p: DMatrix<f64>,
}

impl Textbook {
    fn step(&mut self, y: Option<&[f64]>) {
        self.x = &self.a * &self.x;
        self.p = &self.a * &self.p * self.a.transpose() + &self.q;
        let Some(y) = y else { return };
        // Sensors without a reading (NaN) are left out.
        let rows: Vec<usize> = (0..y.len()).filter(|&i| !y[i].is_nan()).collect();
        let c = self.c.select_rows(&rows);
        let r = self.r.select_rows(&rows).select_columns(&rows);
        let y = DVector::from_iterator(rows.len(), rows.iter().map(|&i| y[i]));
        let s = &c * &self.p * c.transpose() + &r;
        let k = &self.p * c.transpose() * s.try_inverse().expect("S invertible");
        self.x = &self.x + &k * (y - &c * &self.x);
        let i_kc = DMatrix::identity(self.x.len(), self.x.len()) - &k * &c;
        self.p = &i_kc * &self.p * i_kc.transpose() + &k * &r * k.transpose();
    }
}

/// A damped oscillator with a third, random-walk state (position, velocity,
/// acceleration-like), observed by two sensors.
fn system(dt: f64) -> (DMatrix<f64>, DMatrix<f64>, Vec<f64>) {
    let a = DMatrix::from_row_slice(
        3,
        3,
        &[
            1.0,
            dt,
            0.5 * dt * dt,
            -0.3 * dt,
            1.0 - 0.1 * dt,
            dt,
            0.0,
            0.0,
            1.0,
        ],
    );
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.2, 1.0, 0.0]);
    (a, c, vec![0.05, 0.2])
}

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
    let mut book = Textbook {
        a,
        c,
        q: qm,
        r: DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s))),
        x: x0,
        p: p0,
    };
    for k in 1..=400 {
        let y = readings(k);
        filter.step(y.as_deref()).expect("the filter steps");
        book.step(y.as_deref());
        close(filter.model.xhat.as_slice(), book.x.as_slice(), "x", k);
        close(filter.covariance().as_slice(), book.p.as_slice(), "P", k);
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
    let mut book = Textbook {
        a,
        c,
        q: DMatrix::zeros(3, 3),
        r: DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s))),
        x: x0,
        p: p0,
    };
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
    let mut book = Textbook {
        a: fa,
        c: ca,
        q: qa,
        r: DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s))),
        x: DVector::zeros(6),
        p: p0,
    };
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
