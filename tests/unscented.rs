//! The scaled unscented Kalman filter (src/filter/unscented.rs) against
//! references written here independently in plain nalgebra: a textbook
//! Kalman filter on a linear system (the unscented transform is exact
//! there), a textbook unscented filter (the plain weighted sums) on a
//! nonlinear one, and a double-double evaluation of the sums on the filter's
//! own sigma points far from the origin. Also: the propagation order changes
//! no bit, a NaN reading equals the step without that sensor, bad
//! parameters are errors naming the field, and a step allocates nothing.

use mbkf::filter::unscented::{UnscentedFilter, UnscentedModel, UnscentedParameters};
use nalgebra::{DMatrix, DVector};

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

fn params(alpha: f64, beta: f64, kappa: f64) -> UnscentedParameters {
    UnscentedParameters { alpha, beta, kappa }
}

/// A full (non-diagonal) symmetric positive-definite matrix `scale G G^T`.
fn full_spd(n: usize, scale: f64, seed: f64) -> DMatrix<f64> {
    let g = DMatrix::from_fn(n, n, |i, j| {
        let v = ((i * 5 + j * 3) as f64 + seed).sin();
        if i == j {
            1.0 + 0.5 * v
        } else {
            0.4 * v
        }
    });
    &g * g.transpose() * scale
}

/// Largest `|a - b|` over the largest `|b|`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

fn bits(a: &[f64]) -> Vec<u64> {
    a.iter().map(|v| v.to_bits()).collect()
}

// ---------------------------------------------------------------------------
// The linear system and the textbook Kalman filter.

#[derive(Debug, Clone)]
struct Linear {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    std: Vec<f64>,
    out: DVector<f64>,
}

impl UnscentedModel for Linear {
    fn state_len(&self) -> usize {
        self.a.nrows()
    }
    fn reading_len(&self) -> usize {
        self.c.nrows()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn propagate(&mut self, _point: usize, x: &mut [f64]) -> Result<(), String> {
        let n = x.len();
        for r in 0..n {
            self.out[r] = (0..n).map(|c| self.a[(r, c)] * x[c]).sum();
        }
        x.copy_from_slice(&self.out.as_slice()[..n]);
        Ok(())
    }
    fn measure(&mut self, _point: usize, x: &[f64], y: &mut [f64]) -> Result<(), String> {
        for (r, v) in y.iter_mut().enumerate() {
            *v = (0..x.len()).map(|c| self.c[(r, c)] * x[c]).sum();
        }
        Ok(())
    }
}

/// Two coupled, lightly damped oscillators (L = 4), two readings.
fn linear_system() -> Linear {
    let dt = 0.05;
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        1.0, dt, 0.0, 0.0,
        -2.0 * dt, 1.0 - 0.05 * dt, 0.5 * dt, 0.0,
        0.0, 0.0, 1.0, dt,
        0.5 * dt, 0.0, -3.0 * dt, 1.0 - 0.02 * dt,
    ]);
    let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.3, 0.0, 0.0, 0.2, 1.0, 0.0]);
    Linear {
        a,
        c,
        std: vec![0.05, 0.1],
        out: DVector::zeros(4),
    }
}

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

/// Deterministic pseudo-readings (both filters see the same numbers).
fn linear_reading(k: usize) -> Vec<f64> {
    let t = k as f64 * 0.05;
    vec![
        (1.3 * t).sin() + 0.04 * (37.0 * t).cos(),
        0.7 * (0.9 * t).cos() + 0.08 * (53.0 * t).sin(),
    ]
}

#[test]
fn on_a_linear_system_it_is_the_textbook_kalman_filter() {
    let l = 4;
    for alpha in [1e-3, 0.1, 1.0] {
        for kappa in [0.0, 3.0 - l as f64] {
            let model = linear_system();
            let x0 = vec![0.3, -0.2, 0.1, 0.4];
            let p0 = full_spd(l, 0.2, 1.0);
            let q = full_spd(l, 1e-3, 2.0);
            assert!(q[(0, 1)].abs() > 1e-5, "Q is full");
            let mut book = Textbook {
                a: model.a.clone(),
                c: model.c.clone(),
                q: q.clone(),
                r: DMatrix::from_diagonal(&DVector::from_iterator(
                    2,
                    model.std.iter().map(|s| s * s),
                )),
                x: DVector::from_column_slice(&x0),
                p: p0.clone(),
            };
            let mut filter =
                UnscentedFilter::new(model, x0, p0, q, params(alpha, 2.0, kappa)).unwrap();
            for k in 1..=200 {
                // Every 5th step without a reading, every 7th with one NaN.
                let y = (k % 5 != 0).then(|| {
                    let mut y = linear_reading(k);
                    if k % 7 == 0 {
                        y[1] = f64::NAN;
                    }
                    y
                });
                filter.step(y.as_deref()).unwrap();
                book.step(y.as_deref());
                let (ex, ep) = (
                    relative(filter.mean(), book.x.as_slice()),
                    relative(filter.covariance().as_slice(), book.p.as_slice()),
                );
                assert!(
                    ex <= 1e-9 && ep <= 1e-9,
                    "alpha {alpha} kappa {kappa} step {k}: relative error {ex:e} in x, {ep:e} in P"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------
// A nonlinear model: two unit masses on a line joined by a pendulum-like
// spring (force -k sin(p2 - p1 - l0) - c (v2 - v1)); x = [p1, p2, v1, v2].
// Readings, chosen by `sensors`: 0 the position p1, 1 an accelerometer on
// mass 2, 2 the gap p2 - p1. Translation-invariant: a large offset of both
// positions changes nothing in exact arithmetic.

const DT: f64 = 0.01;
const STIFFNESS: f64 = 4.0;
const DAMPING: f64 = 0.1;
const REST: f64 = 1.0;
const STD: [f64; 3] = [0.01, 0.05, 0.01];

/// Acceleration of mass 2 (mass 1's is its opposite).
fn acceleration(x: &[f64]) -> f64 {
    -STIFFNESS * (x[1] - x[0] - REST).sin() - DAMPING * (x[3] - x[2])
}

/// One symplectic Euler step.
fn euler(x: &mut [f64]) {
    let a = acceleration(x);
    x[2] -= DT * a;
    x[3] += DT * a;
    x[0] += DT * x[2];
    x[1] += DT * x[3];
}

fn sensor(s: usize, x: &[f64], a2: f64) -> f64 {
    match s {
        0 => x[0],
        1 => a2,
        _ => x[1] - x[0],
    }
}

/// The propagated points and their readings, by point.
type Record = (Vec<[f64; 4]>, Vec<[f64; 3]>);

#[derive(Debug, Clone)]
struct Masses {
    sensors: Vec<usize>,
    std: Vec<f64>,
    /// Per point: the trapezoidal integrator's last acceleration (its next
    /// starting iterate), or `None` for the stateless symplectic Euler.
    history: Option<Vec<f64>>,
    /// Per point: the acceleration stored at the propagation, read by the
    /// accelerometer.
    stored: Vec<f64>,
    /// The order of the last propagation calls (preallocated).
    calls: Vec<usize>,
    /// Records the propagated points and their readings (9 each).
    record: Option<Record>,
    /// Puts the mean back on v1 + v2 = 0 after a correction.
    zero_momentum: bool,
}

impl Masses {
    fn new(sensors: &[usize]) -> Self {
        Masses {
            sensors: sensors.to_vec(),
            std: sensors.iter().map(|&s| STD[s]).collect(),
            history: None,
            stored: vec![0.0; 9],
            calls: Vec::with_capacity(9),
            record: None,
            zero_momentum: false,
        }
    }
    fn with_history(mut self) -> Self {
        self.history = Some(vec![0.0; 9]);
        self
    }
}

impl UnscentedModel for Masses {
    fn state_len(&self) -> usize {
        4
    }
    fn reading_len(&self) -> usize {
        self.sensors.len()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn propagate(&mut self, point: usize, x: &mut [f64]) -> Result<(), String> {
        if self.calls.len() == 9 {
            self.calls.clear();
        }
        self.calls.push(point);
        match &mut self.history {
            None => euler(x),
            Some(h) => {
                // Trapezoidal rule by two fixed-point iterations started at
                // this point's last acceleration: its result depends on that
                // point's own past, in the last bits.
                let (x0, a0) = ([x[0], x[1], x[2], x[3]], acceleration(x));
                let mut a1 = h[point];
                for _ in 0..2 {
                    x[2] = x0[2] - 0.5 * DT * (a0 + a1);
                    x[3] = x0[3] + 0.5 * DT * (a0 + a1);
                    x[0] = x0[0] + 0.5 * DT * (x0[2] + x[2]);
                    x[1] = x0[1] + 0.5 * DT * (x0[3] + x[3]);
                    a1 = acceleration(x);
                }
                h[point] = a1;
            }
        }
        self.stored[point] = acceleration(x);
        if let Some((points, _)) = &mut self.record {
            points[point].copy_from_slice(x);
        }
        Ok(())
    }
    fn measure(&mut self, point: usize, x: &[f64], y: &mut [f64]) -> Result<(), String> {
        for (v, &s) in y.iter_mut().zip(&self.sensors) {
            *v = sensor(s, x, self.stored[point]);
        }
        if let Some((_, readings)) = &mut self.record {
            readings[point][..y.len()].copy_from_slice(y);
        }
        Ok(())
    }
    fn absorb(&mut self, x: &mut [f64]) -> Result<(), String> {
        if self.zero_momentum {
            let v = 0.5 * (x[2] - x[3]);
            x[2] = v;
            x[3] = -v;
        }
        Ok(())
    }
}

fn masses_q() -> DMatrix<f64> {
    full_spd(4, 1e-6, 3.0)
}

fn masses_p0() -> DMatrix<f64> {
    full_spd(4, 1e-3, 4.0)
}

/// The truth from `[offset, offset + 1.3, 0.4, -0.4]` (symplectic Euler),
/// read by all three sensors with deterministic pseudo-noise.
fn masses_truth(offset: f64, steps: usize) -> Vec<Vec<f64>> {
    let mut x = [offset, offset + REST + 0.3, 0.4, -0.4];
    (1..=steps)
        .map(|k| {
            euler(&mut x);
            let t = k as f64;
            let noise = [
                0.01 * (0.37 * t).sin(),
                0.05 * (1.91 * t).cos(),
                0.01 * (2.63 * t).sin(),
            ];
            (0..3)
                .map(|s| sensor(s, &x, acceleration(&x)) + noise[s])
                .collect()
        })
        .collect()
}

fn masses_x0(offset: f64) -> Vec<f64> {
    vec![offset + 0.02, offset + REST + 0.25, 0.35, -0.3]
}

/// The textbook unscented filter: the plain weighted sums, nalgebra's
/// Cholesky and inverse, sensors without a reading (NaN) dropped; the
/// points not redrawn, the plant noise's share of Pyy and Pxy through the
/// points' linearization of h (`H = Pxy0^T P0^-1`).
struct TextbookUkf {
    x: DVector<f64>,
    p: DMatrix<f64>,
    q: DMatrix<f64>,
    std: Vec<f64>,
    alpha: f64,
    beta: f64,
    kappa: f64,
}

/// The weights (Wm_0, Wc_0, W_i) computed plainly.
fn textbook_weights(l: usize, alpha: f64, beta: f64, kappa: f64) -> (f64, f64, f64) {
    let lf = l as f64;
    let lambda = alpha * alpha * (lf + kappa) - lf;
    let wm0 = lambda / (lf + lambda);
    (
        wm0,
        wm0 + 1.0 - alpha * alpha + beta,
        1.0 / (2.0 * (lf + lambda)),
    )
}

impl TextbookUkf {
    /// One step with the model `f` (propagation) and `h` (readings).
    fn step(&mut self, f: impl Fn(&mut [f64]), h: impl Fn(&[f64]) -> Vec<f64>, y: Option<&[f64]>) {
        let l = self.x.len();
        let (wm0, wc0, wi) = textbook_weights(l, self.alpha, self.beta, self.kappa);
        let lambda = self.alpha * self.alpha * (l as f64 + self.kappa) - l as f64;
        let s = (&self.p * (l as f64 + lambda))
            .cholesky()
            .expect("P positive definite")
            .l();
        let mut points = vec![self.x.clone()];
        for i in 0..l {
            points.push(&self.x + s.column(i));
        }
        for i in 0..l {
            points.push(&self.x - s.column(i));
        }
        for p in &mut points {
            f(p.as_mut_slice());
        }
        let wm = |i: usize| if i == 0 { wm0 } else { wi };
        let wc = |i: usize| if i == 0 { wc0 } else { wi };
        let mut x = DVector::zeros(l);
        for (i, p) in points.iter().enumerate() {
            x += p * wm(i);
        }
        let mut p0 = DMatrix::zeros(l, l);
        for (i, pt) in points.iter().enumerate() {
            p0 += (pt - &x) * (pt - &x).transpose() * wc(i);
        }
        self.x = x;
        self.p = &p0 + &self.q;
        let Some(y) = y else { return };
        let rows: Vec<usize> = (0..y.len()).filter(|&i| !y[i].is_nan()).collect();
        let ys: Vec<DVector<f64>> = points
            .iter()
            .map(|p| {
                let all = h(p.as_slice());
                DVector::from_iterator(rows.len(), rows.iter().map(|&r| all[r]))
            })
            .collect();
        let mut ym = DVector::zeros(rows.len());
        for (i, v) in ys.iter().enumerate() {
            ym += v * wm(i);
        }
        let mut pyy = DMatrix::from_diagonal(&DVector::from_iterator(
            rows.len(),
            rows.iter().map(|&r| self.std[r] * self.std[r]),
        ));
        let mut pxy = DMatrix::zeros(l, rows.len());
        for (i, (pt, v)) in points.iter().zip(&ys).enumerate() {
            pyy += (v - &ym) * (v - &ym).transpose() * wc(i);
            pxy += (pt - &self.x) * (v - &ym).transpose() * wc(i);
        }
        // Q's share through the points' linearization H = Pxy0^T P0^-1.
        let h = pxy.transpose() * p0.try_inverse().expect("P0 invertible");
        pyy += &h * &self.q * h.transpose();
        pxy += &self.q * h.transpose();
        let k = &pxy * pyy.clone().try_inverse().expect("Pyy invertible");
        let yv = DVector::from_iterator(rows.len(), rows.iter().map(|&r| y[r]));
        self.x = &self.x + &k * (yv - ym);
        self.p = &self.p - &k * pyy * k.transpose();
    }
}

fn masses_h(sensors: &[usize]) -> impl Fn(&[f64]) -> Vec<f64> + '_ {
    move |x| {
        sensors
            .iter()
            .map(|&s| sensor(s, x, acceleration(x)))
            .collect()
    }
}

#[test]
fn on_a_nonlinear_model_it_is_the_textbook_unscented_filter() {
    let sensors = [0, 1, 2];
    let truth = masses_truth(0.0, 300);
    // Moderate alphas: there the plain sums are accurate too. beta = 0 and
    // beta = 2 weigh the central point differently.
    for (alpha, beta, kappa) in [(1.0, 2.0, 0.0), (0.5, 0.0, -1.0), (0.3, 2.0, 1.0)] {
        let mut filter = UnscentedFilter::new(
            Masses::new(&sensors),
            masses_x0(0.0),
            masses_p0(),
            masses_q(),
            params(alpha, beta, kappa),
        )
        .unwrap();
        let mut book = TextbookUkf {
            x: DVector::from_vec(masses_x0(0.0)),
            p: masses_p0(),
            q: masses_q(),
            std: STD.to_vec(),
            alpha,
            beta,
            kappa,
        };
        for (k, y) in truth.iter().enumerate() {
            let mut y = y.clone();
            if k % 4 == 1 {
                y[k % 3] = f64::NAN;
            }
            let y = (k % 6 != 5).then_some(y);
            filter.step(y.as_deref()).unwrap();
            book.step(euler, masses_h(&sensors), y.as_deref());
            let (ex, ep) = (
                relative(filter.mean(), book.x.as_slice()),
                relative(filter.covariance().as_slice(), book.p.as_slice()),
            );
            assert!(
                ex <= 1e-10 && ep <= 1e-9,
                "alpha {alpha} beta {beta} kappa {kappa} step {k}: relative error {ex:e} in x, {ep:e} in P"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Round-off far from the origin.

/// Double-double arithmetic (Dekker, Knuth): `hi + lo` to about 106 bits.
#[derive(Debug, Clone, Copy)]
struct Dd(f64, f64);

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    let ((ah, al), (bh, bl)) = (split(a), split(b));
    Dd(p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl std::ops::Add for Dd {
    type Output = Dd;
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.0, o.0);
        let lo = s.1 + self.1 + o.1;
        let hi = s.0 + lo;
        Dd(hi, lo - (hi - s.0))
    }
}

impl Dd {
    /// `v - self`, rounded once (v is close to self).
    fn from(self, v: f64) -> f64 {
        (v - self.0) - self.1
    }
}

/// The exact weighted mean `sum Wm_i v_i` of 9 values, with `Wm_i = w` and
/// `Wm_0 = 1 - 8 w` (the weights summing to 1 exactly).
fn dd_mean(v: &[f64], w: f64) -> Dd {
    let mut acc = Dd(v[0], 0.0) + two_prod(-8.0 * w, v[0]);
    for &x in &v[1..] {
        acc = acc + two_prod(w, x);
    }
    acc
}

/// The plain weighted sums (`Wm_0` about -1e6) on the same points.
fn plain_mean(v: &[f64], wm0: f64, w: f64) -> f64 {
    v.iter()
        .enumerate()
        .map(|(i, x)| if i == 0 { wm0 * x } else { w * x })
        .sum()
}

#[test]
fn the_deviation_form_keeps_the_digits_the_plain_sums_lose_far_from_the_origin() {
    let offset = 1e6;
    let (alpha, beta, kappa) = (1e-3, 2.0, 0.0);
    // The plain sums with the textbook's weights; the reference with the
    // exact ones (L + lambda = alpha^2 (L + kappa) is formed without the
    // cancellation of L + (alpha^2 (L + kappa) - L), which alone costs 10
    // digits of the weights at alpha = 1e-3).
    let (wm0, plain_wc0, plain_w) = textbook_weights(4, alpha, beta, kappa);
    assert!(wm0 < -9e5, "the central weight is about -1e6 ({wm0})");
    let w = 1.0 / (2.0 * alpha * alpha * 4.0);
    let wc0 = (1.0 - 8.0 * w) + 1.0 - alpha * alpha + beta;
    let mut model = Masses::new(&[0, 1, 2]);
    model.record = Some((vec![[0.0; 4]; 9], vec![[0.0; 3]; 9]));
    let q = masses_q();
    let mut prior = UnscentedFilter::new(
        model,
        masses_x0(offset),
        masses_p0(),
        q.clone(),
        params(alpha, beta, kappa),
    )
    .unwrap();
    let mut posterior = prior.clone();
    let y = masses_truth(offset, 1)[0].clone();
    prior.step(None).unwrap();
    posterior.step(Some(&y)).unwrap();
    let (points, readings) = posterior.model.record.clone().unwrap();

    // The mean of the propagated points.
    let (mut dev, mut plain) = (0.0f64, 0.0f64);
    let mut centred = vec![[0.0; 4]; 9];
    let mut plain_centred = vec![[0.0; 4]; 9];
    for r in 0..4 {
        let v: Vec<f64> = points.iter().map(|p| p[r]).collect();
        let exact = dd_mean(&v, w);
        let naive = plain_mean(&v, wm0, plain_w);
        dev = dev.max(exact.from(prior.mean()[r]).abs());
        plain = plain.max(exact.from(naive).abs());
        for i in 0..9 {
            centred[i][r] = exact.from(v[i]);
            plain_centred[i][r] = v[i] - naive;
        }
    }
    // One rounding of a value near 1e6 is 6e-11.
    assert!(dev <= 2e-10, "deviation form: mean error {dev:e}");
    assert!(
        plain >= 1e3 * dev.max(1e-11),
        "the plain sums should lose digits: {plain:e} vs {dev:e}"
    );

    // The covariance: the exact mean's deviations (accurate, small) in the
    // plain sum are the reference.
    let cov = |c: &[[f64; 4]], wc0: f64, w: f64| {
        let mut p = q.clone();
        for (i, v) in c.iter().enumerate() {
            let v = DVector::from_column_slice(v);
            p += &v * v.transpose() * if i == 0 { wc0 } else { w };
        }
        p
    };
    let reference = cov(&centred, wc0, w);
    let e_dev = relative(prior.covariance().as_slice(), reference.as_slice());
    let plain_p = cov(&plain_centred, plain_wc0, plain_w);
    let e_plain = relative(plain_p.as_slice(), reference.as_slice());
    assert!(e_dev <= 1e-12, "deviation form: P error {e_dev:e}");
    assert!(
        e_plain >= 1e3 * e_dev.max(1e-16),
        "the plain sums should lose digits in P: {e_plain:e} vs {e_dev:e}"
    );

    // The innovation y - y_mean (p1 is read near 1e6).
    let (mut dev, mut plain) = (0.0f64, 0.0f64);
    for s in 0..3 {
        let v: Vec<f64> = readings.iter().map(|p| p[s]).collect();
        let exact = dd_mean(&v, w);
        let innovation = exact.from(y[s]);
        dev = dev.max((posterior.innovation()[s] - innovation).abs());
        plain = plain.max(((y[s] - plain_mean(&v, wm0, plain_w)) - innovation).abs());
    }
    assert!(dev <= 2e-10, "deviation form: innovation error {dev:e}");
    assert!(
        plain >= 1e3 * dev.max(1e-11),
        "the plain sums should lose digits in y_mean: {plain:e} vs {dev:e}"
    );
}

#[test]
fn alpha_1e_3_far_from_the_origin_keeps_p_positive_definite_over_36000_steps() {
    let steps = 36_000;
    let run = |offset: f64| {
        let truth = masses_truth(offset, steps);
        let mut f = UnscentedFilter::new(
            Masses::new(&[0, 1, 2]),
            masses_x0(offset),
            masses_p0(),
            masses_q(),
            UnscentedParameters::default(),
        )
        .unwrap();
        let mut history = Vec::with_capacity(steps);
        for (k, y) in truth.iter().enumerate() {
            f.step(Some(y)).unwrap_or_else(|e| panic!("step {k}: {e}"));
            let p = f.covariance();
            for r in 0..4 {
                for c in 0..r {
                    assert_eq!(p[(r, c)], p[(c, r)], "step {k}: P symmetric");
                }
            }
            assert!(
                p.clone().cholesky().is_some(),
                "step {k}: P positive definite"
            );
            history.push((f.mean().to_vec(), p.clone()));
        }
        history
    };
    let near = run(0.0);
    // Far from the origin, the same filter up to the rounding of the points
    // at the offset (6e-11 at 1e6), which the mean's second difference
    // divides by alpha^2: whatever the sums' form, an error proportional to
    // the offset, here a tenth of a standard deviation at 1e6.
    let worst = |offset: f64| {
        let far = run(offset);
        let mut worst = (0.0f64, 0.0f64);
        for ((xf, pf), (xn, pn)) in far.iter().zip(&near) {
            for r in 0..4 {
                let shift = if r < 2 { offset } else { 0.0 };
                let d = ((xf[r] - shift) - xn[r]).abs() / pn[(r, r)].sqrt();
                worst.0 = worst.0.max(d);
            }
            worst.1 = worst.1.max(relative(pf.as_slice(), pn.as_slice()));
        }
        worst
    };
    let (far, nearer) = (worst(1e6), worst(1e3));
    assert!(
        far.0 < 0.25 && far.1 < 1e-2,
        "offset 1e6: the mean differs by {} standard deviations, P by {:e}",
        far.0,
        far.1
    );
    assert!(
        nearer.0 < 1e-2 * far.0 && nearer.1 < 1e-2 * far.1,
        "offset 1e3: {nearer:?} vs 1e6: {far:?}"
    );
}

// ---------------------------------------------------------------------------
// The propagation order.

fn masses_run(order: Option<&[usize]>, model: Masses, steps: usize) -> (Vec<u64>, Vec<u64>) {
    let truth = masses_truth(0.0, steps);
    let mut f = UnscentedFilter::new(
        model,
        masses_x0(0.0),
        masses_p0(),
        masses_q(),
        UnscentedParameters::default(),
    )
    .unwrap();
    if let Some(order) = order {
        f.set_propagation_order(order).unwrap();
    }
    for (k, y) in truth.iter().enumerate() {
        f.step((k % 10 != 9).then_some(y.as_slice())).unwrap();
        if let Some(order) = order {
            assert_eq!(f.model.calls, order, "the points go in the order set");
        }
    }
    (bits(f.mean()), bits(f.covariance().as_slice()))
}

/// A model whose histories are handed to other points from step to step
/// (as a filter mixing up the indices would): it must change the bits, or
/// the order test below could not see such a mistake.
#[derive(Debug, Clone)]
struct Swapped(Masses, usize);

impl UnscentedModel for Swapped {
    fn state_len(&self) -> usize {
        4
    }
    fn reading_len(&self) -> usize {
        self.0.reading_len()
    }
    fn reading_std(&self) -> &[f64] {
        self.0.reading_std()
    }
    fn propagate(&mut self, point: usize, x: &mut [f64]) -> Result<(), String> {
        if point == 0 {
            self.1 += 1;
        }
        self.0.propagate((point + self.1) % 9, x)
    }
    fn measure(&mut self, point: usize, x: &[f64], y: &mut [f64]) -> Result<(), String> {
        self.0.measure((point + self.1) % 9, x, y)
    }
}

#[test]
fn the_propagation_order_changes_no_bit() {
    let model = || Masses::new(&[0, 1, 2]).with_history();
    let steps = 100;
    let reference = masses_run(None, model(), steps);
    let reverse: Vec<usize> = (0..9).rev().collect();
    // A fixed shuffle (Fisher-Yates with a small LCG).
    let mut shuffle: Vec<usize> = (0..9).collect();
    let mut s = 12345u64;
    for i in (1..9).rev() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        shuffle.swap(i, (s >> 33) as usize % (i + 1));
    }
    assert_ne!(shuffle, (0..9).collect::<Vec<_>>());
    for order in [&reverse, &shuffle] {
        assert_eq!(
            masses_run(Some(order), model(), steps),
            reference,
            "order {order:?}"
        );
    }
    // The per-point histories do reach the bits.
    let swapped = {
        let truth = masses_truth(0.0, steps);
        let mut f = UnscentedFilter::new(
            Swapped(model(), 0),
            masses_x0(0.0),
            masses_p0(),
            masses_q(),
            UnscentedParameters::default(),
        )
        .unwrap();
        for (k, y) in truth.iter().enumerate() {
            f.step((k % 10 != 9).then_some(y.as_slice())).unwrap();
        }
        (bits(f.mean()), bits(f.covariance().as_slice()))
    };
    assert_ne!(swapped, reference, "histories handed to other points");
}

// ---------------------------------------------------------------------------
// Missing readings.

#[test]
fn a_nan_reading_equals_the_step_without_that_sensor() {
    let truth = masses_truth(0.0, 90);
    for missing in 0..3 {
        let kept: Vec<usize> = (0..3).filter(|&s| s != missing).collect();
        let mut all = UnscentedFilter::new(
            Masses::new(&[0, 1, 2]),
            masses_x0(0.0),
            masses_p0(),
            masses_q(),
            params(0.2, 2.0, 0.0),
        )
        .unwrap();
        for (k, y) in truth.iter().enumerate() {
            if k % 3 != 0 {
                all.step(Some(y)).unwrap();
                continue;
            }
            // The filter without that sensor, at the same state.
            let mut without = UnscentedFilter::new(
                Masses::new(&kept),
                all.mean().to_vec(),
                all.covariance().clone(),
                masses_q(),
                all.parameters(),
            )
            .unwrap();
            let mut y_nan = y.clone();
            y_nan[missing] = f64::NAN;
            let y_kept: Vec<f64> = kept.iter().map(|&s| y[s]).collect();
            all.step(Some(&y_nan)).unwrap();
            without.step(Some(&y_kept)).unwrap();
            let what = format!("sensor {missing} missing at step {k}");
            assert_eq!(bits(all.mean()), bits(without.mean()), "{what}: x");
            assert_eq!(
                bits(all.covariance().as_slice()),
                bits(without.covariance().as_slice()),
                "{what}: P"
            );
            assert_eq!(all.innovation()[missing], 0.0, "{what}");
            for r in 0..4 {
                assert_eq!(all.gain()[(r, missing)], 0.0, "{what}: K");
            }
        }
    }
    // No sensor read: the prediction alone, as `step(None)`.
    let mut a = UnscentedFilter::new(
        Masses::new(&[0, 1, 2]),
        masses_x0(0.0),
        masses_p0(),
        masses_q(),
        UnscentedParameters::default(),
    )
    .unwrap();
    let mut b = a.clone();
    a.step(Some(&[f64::NAN; 3])).unwrap();
    b.step(None).unwrap();
    assert_eq!(bits(a.mean()), bits(b.mean()));
    assert_eq!(
        bits(a.covariance().as_slice()),
        bits(b.covariance().as_slice())
    );
}

// ---------------------------------------------------------------------------
// The model's adjustment of the mean.

#[test]
fn absorb_adjusts_the_corrected_mean() {
    let mut model = Masses::new(&[0, 1, 2]);
    model.zero_momentum = true;
    let mut f = UnscentedFilter::new(
        model,
        masses_x0(0.0),
        masses_p0(),
        masses_q(),
        UnscentedParameters::default(),
    )
    .unwrap();
    let mut plain = UnscentedFilter::new(
        Masses::new(&[0, 1, 2]),
        masses_x0(0.0),
        masses_p0(),
        masses_q(),
        UnscentedParameters::default(),
    )
    .unwrap();
    let y = &masses_truth(0.0, 1)[0];
    f.step(Some(y)).unwrap();
    plain.step(Some(y)).unwrap();
    let (x, x_plain) = (f.mean(), plain.mean());
    assert_eq!(x[2], -x[3], "absorbed: v1 + v2 = 0");
    assert_ne!(x_plain[2], -x_plain[3], "the adjustment is the model's");
    assert_eq!(x[2], 0.5 * (x_plain[2] - x_plain[3]));
    assert_eq!(&x[..2], &x_plain[..2]);
}

// ---------------------------------------------------------------------------
// Parameters and errors.

#[test]
fn parameters_default_and_weights() {
    assert_eq!(UnscentedParameters::default(), params(1e-3, 2.0, 0.0));
    let p = params(0.5, 2.0, 1.0);
    let w = p.weights(4);
    let (wm0, wc0, wi) = textbook_weights(4, 0.5, 2.0, 1.0);
    assert_eq!((w.mean0, w.covariance0, w.other), (wm0, wc0, wi));
    assert!((w.mean0 + 8.0 * w.other - 1.0).abs() < 1e-15);
}

#[test]
fn bad_parameters_are_errors_naming_the_field() {
    let err = |p: UnscentedParameters, l| p.check(l).unwrap_err();
    assert_eq!(
        err(params(-1.0, 2.0, 0.0), 4),
        "alpha must be finite and > 0, got -1"
    );
    assert!(err(params(0.0, 2.0, 0.0), 4).contains("alpha"));
    assert!(err(params(f64::NAN, 2.0, 0.0), 4).contains("alpha"));
    assert!(err(params(f64::INFINITY, 2.0, 0.0), 4).contains("alpha"));
    assert!(err(params(1e200, 2.0, 0.0), 4).starts_with("alpha = 1"));
    assert_eq!(
        err(params(1e-3, f64::NAN, 0.0), 4),
        "beta must be finite, got NaN"
    );
    assert_eq!(
        err(params(1e-3, 2.0, -5.0), 4),
        "kappa = -5 makes L + lambda = -0.000001 <= 0 for L = 4"
    );
    assert!(err(params(1.0, 2.0, -4.0), 4).starts_with("kappa = -4"));
    assert!(err(params(1.0, 2.0, f64::NAN), 4).contains("kappa"));
    assert!(params(1.0, 2.0, -1.0).check(4).is_ok());
    assert!(UnscentedParameters::default().check(1).is_ok());

    // Through `new`.
    let new = |x0: Vec<f64>, p0: DMatrix<f64>, q: DMatrix<f64>, p: UnscentedParameters| {
        UnscentedFilter::new(Masses::new(&[0, 1]), x0, p0, q, p).map(|_| ())
    };
    let d = UnscentedParameters::default();
    let e = new(
        masses_x0(0.0),
        masses_p0(),
        masses_q(),
        params(-1.0, 2.0, 0.0),
    );
    assert_eq!(e.unwrap_err(), "alpha must be finite and > 0, got -1");
    let e = new(vec![0.0; 3], masses_p0(), masses_q(), d).unwrap_err();
    assert!(e.contains("x0"), "{e}");
    let e = new(masses_x0(0.0), DMatrix::identity(3, 3), masses_q(), d).unwrap_err();
    assert!(e.contains("P0"), "{e}");
    let mut q = masses_q();
    q[(0, 1)] += 1.0;
    let e = new(masses_x0(0.0), masses_p0(), q, d).unwrap_err();
    assert!(e.starts_with("Q is not symmetric"), "{e}");
    let mut p0 = masses_p0();
    p0[(0, 0)] = -1.0;
    let e = new(masses_x0(0.0), p0, masses_q(), d).unwrap_err();
    assert!(
        e.contains("P0") && e.contains("not positive definite"),
        "{e}"
    );
    let mut x0 = masses_x0(0.0);
    x0[1] = f64::NAN;
    assert!(new(x0, masses_p0(), masses_q(), d)
        .unwrap_err()
        .contains("x0"));
}

#[test]
fn a_covariance_that_is_not_positive_definite_is_an_error_naming_it() {
    let make = || {
        UnscentedFilter::new(
            Masses::new(&[0, 1, 2]),
            masses_x0(0.0),
            masses_p0(),
            masses_q(),
            UnscentedParameters::default(),
        )
        .unwrap()
    };
    // A negative plant noise: P- is indefinite, the next draw impossible.
    let mut f = make();
    let (x, p) = (f.mean().to_vec(), f.covariance().clone());
    *f.plant_noise_mut() = -DMatrix::identity(4, 4);
    let e = f.step(None).unwrap_err();
    assert!(
        e.contains("covariance P ") && e.contains("not positive definite"),
        "{e}"
    );
    assert_eq!((f.mean(), f.covariance()), (&x[..], &p), "state kept");

    // Readings that do not depend on the state, without noise: Pyy = 0.
    #[derive(Clone)]
    struct Constant(bool);
    impl UnscentedModel for Constant {
        fn state_len(&self) -> usize {
            2
        }
        fn reading_len(&self) -> usize {
            1
        }
        fn reading_std(&self) -> &[f64] {
            &[0.0]
        }
        fn propagate(&mut self, point: usize, x: &mut [f64]) -> Result<(), String> {
            if self.0 && point == 3 {
                x[1] = f64::INFINITY;
            }
            Ok(())
        }
        fn measure(&mut self, _: usize, _: &[f64], y: &mut [f64]) -> Result<(), String> {
            y[0] = 1.0;
            Ok(())
        }
    }
    let i2 = DMatrix::identity(2, 2);
    let mut c = UnscentedFilter::new(
        Constant(false),
        vec![0.0; 2],
        i2.clone(),
        i2.clone() * 0.1,
        params(1.0, 2.0, 0.0),
    )
    .unwrap();
    let e = c.step(Some(&[1.0])).unwrap_err();
    assert_eq!(e, "the reading covariance Pyy is not positive definite");

    // Wrong reading length, a bad order, a non-finite propagation.
    let mut f = make();
    assert!(f.step(Some(&[1.0])).unwrap_err().contains("expected 3"));
    assert!(f.set_propagation_order(&[0, 1]).is_err());
    let e = f
        .set_propagation_order(&[0, 1, 2, 3, 4, 5, 6, 7, 7])
        .unwrap_err();
    assert!(e.contains("not a permutation"), "{e}");
    assert!(f
        .set_propagation_order(&[0, 1, 2, 3, 4, 5, 6, 7, 9])
        .is_err());
    assert_eq!(f.propagation_order(), (0..9).collect::<Vec<_>>());
    let mut nan = UnscentedFilter::new(
        Constant(true),
        vec![0.0; 2],
        i2.clone(),
        i2 * 0.1,
        params(1.0, 2.0, 0.0),
    )
    .unwrap();
    let e = nan.step(None).unwrap_err();
    assert_eq!(e, "sigma point 3 was propagated to a non-finite state");
}

// ---------------------------------------------------------------------------
// Memory.

#[test]
fn a_step_allocates_nothing() {
    let truth = masses_truth(0.0, 101);
    let mut f = UnscentedFilter::new(
        Masses::new(&[0, 1, 2]).with_history(),
        masses_x0(0.0),
        masses_p0(),
        masses_q(),
        UnscentedParameters::default(),
    )
    .unwrap();
    let reverse: Vec<usize> = (0..9).rev().collect();
    f.set_propagation_order(&reverse).unwrap();
    let mut ys = truth.clone();
    for (k, y) in ys.iter_mut().enumerate() {
        if k % 4 == 2 {
            y[k % 3] = f64::NAN;
        }
    }
    f.step(Some(&ys[0])).unwrap(); // warm-up
    let before = counting::allocations();
    for (k, y) in ys[1..].iter().enumerate() {
        f.step((k % 5 != 4).then_some(y.as_slice())).unwrap();
        f.plant_noise_mut()[(0, 0)] *= 1.0;
    }
    let n = counting::allocations() - before;
    assert_eq!(n, 0, "{n} allocations in 100 steps");
}
