//! The fixed-interval smoother (src/filter/smoother.rs, through
//! `KalmanFilter::keep_for_smoothing` and `smooth`) on linear models,
//! against a textbook Rauch-Tung-Striebel smoother written here
//! independently (plain nalgebra: a Kalman filter forward keeping x-, P-,
//! x+, P+; backward C = P+_k A^T (P-_(k+1))^-1, xs_k = x+_k + C (xs_(k+1) -
//! x-_(k+1)), Ps_k = P+_k + C (Ps_(k+1) - P-_(k+1)) C^T): the same smoothed
//! states and covariances to 1e-12, whether the model absorbs its error
//! (the errorEKF's way), keeps it (a plain Kalman filter) or keeps part of
//! it (the augmented model's noise states), with and without readings.

use mbkf::filter::augmented::{AugmentedModel, AugmentedShaping};
use mbkf::filter::{ErrorStateModel, KalmanFilter};
use nalgebra::{DMatrix, DVector};

#[path = "common/augmented.rs"]
mod augmented;
use augmented::augmented_system;

/// How the model treats the corrected error.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Keeps {
    /// Into the nominal state `xhat` (x- = 0): the errorEKF's way.
    Nothing,
    /// As its mean (no nominal motion): x- = A x+.
    Everything,
}

/// `x' = A x`, `y = C x`, plant noise on the last state.
#[derive(Debug, Clone)]
struct Oscillator {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    std: Vec<f64>,
    keeps: Keeps,
    /// The nominal state (stays 0 when everything is kept).
    xhat: DVector<f64>,
    /// The kept mean (stays 0 when nothing is kept).
    mean: DVector<f64>,
}

impl ErrorStateModel for Oscillator {
    fn state_len(&self) -> usize {
        3
    }
    fn reading_len(&self) -> usize {
        2
    }
    fn noise_states(&self) -> std::ops::Range<usize> {
        2..3
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn predict(&mut self, x_prior: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        self.xhat = &self.a * &self.xhat;
        let prior = &self.a * &self.mean;
        x_prior.copy_from_slice(prior.as_slice());
        f.copy_from(&self.a);
        Ok(())
    }
    fn observe(&mut self, expected: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        expected.copy_from_slice((&self.c * &self.xhat).as_slice());
        h.copy_from(&self.c);
        Ok(())
    }
    fn absorb(&mut self, x: &[f64]) -> Result<(), String> {
        match self.keeps {
            Keeps::Nothing => self.xhat += DVector::from_column_slice(x),
            Keeps::Everything => self.mean.copy_from_slice(x),
        }
        Ok(())
    }
    fn skip_correction(&mut self, x_prior: &[f64]) -> Result<(), String> {
        self.absorb(x_prior)
    }
    fn retained_mean(&self, out: &mut [f64]) {
        out.copy_from_slice(self.mean.as_slice());
    }
    fn nominal_len(&self) -> usize {
        3
    }
    fn save_nominal(&self, out: &mut [f64]) {
        out.copy_from_slice(self.xhat.as_slice());
    }
    /// The estimate is `xhat + dx`, kept in `mean` for the test to read.
    fn compose(&mut self, nominal: &[f64], dx: &[f64]) -> Result<(), String> {
        for i in 0..3 {
            self.mean[i] = nominal[i] + dx[i];
        }
        Ok(())
    }
}

fn oscillator(dt: f64, keeps: Keeps, x0: &DVector<f64>) -> Oscillator {
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(3, 3, &[
        1.0, dt, 0.5 * dt * dt,
        -0.4 * dt, 1.0 - 0.2 * dt, dt,
        0.0, 0.0, 1.0,
    ]);
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.3, 1.0, 0.0]);
    let (xhat, mean) = match keeps {
        Keeps::Nothing => (x0.clone(), DVector::zeros(3)),
        Keeps::Everything => (DVector::zeros(3), x0.clone()),
    };
    Oscillator {
        a,
        c,
        std: vec![0.04, 0.25],
        keeps,
        xhat,
        mean,
    }
}

/// Readings of a motion the model does not know exactly; every seventh
/// step has none, every fifth misses its second sensor.
fn reading(k: usize) -> Option<Vec<f64>> {
    let t = k as f64 * 0.01;
    if k % 7 == 0 {
        return None;
    }
    let second = if k % 5 == 0 {
        f64::NAN
    } else {
        2.0 * (2.0 * t).cos() + 0.2 * (41.0 * t).sin()
    };
    Some(vec![(2.0 * t).sin() + 0.05 * (29.0 * t).cos(), second])
}

/// The textbook filter and smoother on `x' = A x + w`, `y = C x + v`.
struct Textbook {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
}

struct Smoothed {
    x: Vec<DVector<f64>>,
    p: Vec<DMatrix<f64>>,
}

impl Textbook {
    fn smooth(&self, x0: DVector<f64>, p0: DMatrix<f64>, steps: usize) -> Smoothed {
        let n = x0.len();
        let (mut xf, mut pf) = (vec![x0], vec![p0]);
        let (mut xp, mut pp) = (vec![DVector::zeros(n)], vec![DMatrix::zeros(n, n)]);
        for k in 1..=steps {
            let x = &self.a * &xf[k - 1];
            let p = &self.a * &pf[k - 1] * self.a.transpose() + &self.q;
            xp.push(x.clone());
            pp.push(p.clone());
            let (mut x, mut p) = (x, p);
            if let Some(y) = reading(k) {
                let rows: Vec<usize> = (0..y.len()).filter(|&i| !y[i].is_nan()).collect();
                let c = self.c.select_rows(&rows);
                let r = self.r.select_rows(&rows).select_columns(&rows);
                let y = DVector::from_iterator(rows.len(), rows.iter().map(|&i| y[i]));
                let s = &c * &p * c.transpose() + &r;
                let gain = &p * c.transpose() * s.try_inverse().expect("S invertible");
                x = &x + &gain * (y - &c * &x);
                let ikc = DMatrix::identity(n, n) - &gain * &c;
                p = &ikc * &p * ikc.transpose() + &gain * &r * gain.transpose();
            }
            xf.push(x);
            pf.push(p);
        }
        let (mut xs, mut ps) = (xf.clone(), pf.clone());
        for k in (0..steps).rev() {
            let inverse = pp[k + 1].clone().try_inverse().expect("P- invertible");
            let gain = &pf[k] * self.a.transpose() * inverse;
            xs[k] = &xf[k] + &gain * (&xs[k + 1] - &xp[k + 1]);
            ps[k] = &pf[k] + &gain * (&ps[k + 1] - &pp[k + 1]) * gain.transpose();
        }
        Smoothed { x: xs, p: ps }
    }
}

fn close(a: &[f64], b: &[f64], what: &str, k: usize) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let scale = x.abs().max(y.abs()).max(1.0);
        assert!(
            (x - y).abs() <= 1e-12 * scale,
            "step {k}: smoothed {what}[{i}] = {x} here, {y} in the textbook smoother"
        );
    }
}

const STEPS: usize = 300;

fn diagonal(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(v))
}

fn check(keeps: Keeps) {
    let dt = 0.01;
    let x0 = DVector::from_column_slice(&[0.2, 1.5, -0.3]);
    let p0 = diagonal(&[0.5, 0.3, 0.2]);
    let q = 0.6;
    let model = oscillator(dt, keeps, &x0);
    let book = Textbook {
        a: model.a.clone(),
        c: model.c.clone(),
        q: diagonal(&[0.0, 0.0, q]),
        r: diagonal(&[0.04 * 0.04, 0.25 * 0.25]),
    };
    let expected = book.smooth(x0, p0.clone(), STEPS);
    let mut filter = KalmanFilter::new(model, (), p0, vec![q]);
    filter.keep_for_smoothing(STEPS).expect("a smoother");
    for k in 1..=STEPS {
        filter
            .step(reading(k).as_deref())
            .expect("the filter steps");
    }
    let mut visited = Vec::new();
    filter
        .smooth(&mut |k, model, ps| {
            close(model.mean.as_slice(), expected.x[k].as_slice(), "x", k);
            close(ps.as_slice(), expected.p[k].as_slice(), "P", k);
            visited.push(k);
            Ok(())
        })
        .expect("the smoother runs");
    assert_eq!(visited, (0..=STEPS).rev().collect::<Vec<_>>());
}

#[test]
fn the_smoother_of_an_absorbing_model_is_the_textbook_smoother() {
    check(Keeps::Nothing);
}

#[test]
fn the_smoother_of_a_model_that_keeps_its_mean_is_the_textbook_smoother() {
    check(Keeps::Everything);
}

/// The augmented model keeps its noise states' mean and absorbs the rest:
/// the smoothed `xhat + e` is the textbook smoother's on `[A I; 0 W]`.
#[test]
fn the_smoother_of_the_augmented_model_is_the_textbook_smoother() {
    let dt = 0.01;
    let weight = 0.8;
    let params = AugmentedShaping {
        window: 250,
        initial_weight: weight,
        noise: vec![0.4],
        initial_noise_covariance: 1e-2,
    };
    let x0 = DVector::from_column_slice(&[0.2, 1.5, -0.3]);
    let inner = oscillator(dt, Keeps::Nothing, &x0);
    let (a, c) = (inner.a.clone(), inner.c.clone());
    let model = AugmentedModel::new(inner, &params);
    let p0 = model.initial_covariance(0.5, &params);
    let (fa, ca, qa) = augmented_system(&a, &c, weight, 0.4);
    let book = Textbook {
        a: fa,
        c: ca,
        q: qa,
        r: diagonal(&[0.04 * 0.04, 0.25 * 0.25]),
    };
    let mut x0a = DVector::zeros(6);
    x0a.rows_mut(0, 3).copy_from(&x0);
    // The noise states without plant noise lose their variance as
    // weight^2k: few enough steps that P- stays well conditioned.
    let steps = 20;
    let expected = book.smooth(x0a, p0.clone(), steps);
    let mut filter = KalmanFilter::new(model, (), p0, params.noise.clone());
    filter.keep_for_smoothing(steps).expect("a smoother");
    for k in 1..=steps {
        filter
            .step(reading(k).as_deref())
            .expect("the filter steps");
    }
    filter
        .smooth(&mut |k, model, ps| {
            close(
                model.inner().mean.as_slice(),
                &expected.x[k].as_slice()[..3],
                "x",
                k,
            );
            close(ps.as_slice(), expected.p[k].as_slice(), "P", k);
            Ok(())
        })
        .expect("the smoother runs");
}

/// A model without a smoother says so, and the record starts before the
/// first step.
#[test]
fn the_record_is_asked_for_before_the_first_step() {
    let x0 = DVector::from_column_slice(&[0.2, 1.5, -0.3]);
    let mut filter = KalmanFilter::new(
        oscillator(0.01, Keeps::Nothing, &x0),
        (),
        diagonal(&[0.5, 0.3, 0.2]),
        vec![0.6],
    );
    filter.step(reading(1).as_deref()).expect("steps");
    let e = filter.keep_for_smoothing(10).unwrap_err();
    assert!(e.contains("before the first step"), "{e}");
    let e = filter.smooth(&mut |_, _, _| Ok(())).unwrap_err();
    assert!(e.contains("keep_for_smoothing"), "{e}");
}
