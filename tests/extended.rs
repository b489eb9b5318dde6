//! The total-state EKF and the SCKF's constraint passes
//! (src/filter/extended.rs) against references written here plainly
//! (nalgebra, `try_inverse`):
//!
//! - a nonlinear pendulum (forward Euler, nonlinear readings, full Q)
//!   against a textbook EKF: mean and P to 1e-12 (relative) over 1,000 steps;
//! - a linear system with linear equality constraints (the vehicle of Simon
//!   and Chia, IEEE TAES 2002) against the projected Kalman filter;
//! - a point on a circle (|p|^2 = r^2, p . v = 0): the residual below the
//!   tolerance after every step;
//! - absent sensors, bad parameters, lost positive definiteness, and no
//!   allocation per step.

use mbkf::filter::extended::{DiscreteModel, ExtendedFilter, SmoothConstraints};
use nalgebra::{DMatrix, DVector};

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

/// Deterministic Gaussian noise (xorshift64* and Box-Muller): both filters
/// of a test see the same numbers.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((r >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

fn close(a: &[f64], b: &[f64], tol: f64, what: &str, k: usize) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let scale = x.abs().max(y.abs()).max(1.0);
        assert!(
            (x - y).abs() <= tol * scale,
            "step {k}: {what}[{i}] = {x} here, {y} in the reference"
        );
    }
}

// ---------------------------------------------------------------------------
// The pendulum: theta_dd = -(g/l) sin theta - c theta_d, forward Euler.

const G_L: f64 = 9.81;
const LEN: f64 = 1.0;
const DAMP: f64 = 0.3;
const DT: f64 = 0.01;

/// `f(x)` and `F = df/dx` at `x = [theta, theta_d]`.
fn pendulum_f(x: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
    let [th, w] = x;
    let fx = [th + DT * w, w + DT * (-G_L * th.sin() - DAMP * w)];
    let fj = [[1.0, DT], [-DT * G_L * th.cos(), 1.0 - DT * DAMP]];
    (fx, fj)
}

/// The readings: the bob's horizontal position and velocity,
/// `h = [l sin theta, l theta_d cos theta]`, and `H`.
fn pendulum_h(x: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
    let [th, w] = x;
    let hx = [LEN * th.sin(), LEN * w * th.cos()];
    let hj = [[LEN * th.cos(), 0.0], [-LEN * w * th.sin(), LEN * th.cos()]];
    (hx, hj)
}

const PENDULUM_STD: [f64; 2] = [0.05, 0.1];

/// The pendulum with a choice of its two sensors (`sensors` indexes
/// `pendulum_h`'s rows).
#[derive(Clone)]
struct Pendulum {
    sensors: Vec<usize>,
    std: Vec<f64>,
}

impl Pendulum {
    fn new(sensors: &[usize]) -> Self {
        Pendulum {
            sensors: sensors.to_vec(),
            std: sensors.iter().map(|&i| PENDULUM_STD[i]).collect(),
        }
    }
}

impl DiscreteModel for Pendulum {
    fn state_len(&self) -> usize {
        2
    }
    fn reading_len(&self) -> usize {
        self.sensors.len()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let (fx, fj) = pendulum_f([x[0], x[1]]);
        x.copy_from_slice(&fx);
        for i in 0..2 {
            for j in 0..2 {
                f[(i, j)] = fj[i][j];
            }
        }
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let (hx, hj) = pendulum_h([x[0], x[1]]);
        for (r, &s) in self.sensors.iter().enumerate() {
            y[r] = hx[s];
            for j in 0..2 {
                h[(r, j)] = hj[s][j];
            }
        }
        Ok(())
    }
}

/// The plant noise of a white acceleration of intensity `q` over one step
/// (Van Loan's integral for a double integrator): full, off-diagonal terms.
fn pendulum_q(q: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(
        2,
        2,
        &[
            q * DT.powi(3) / 3.0,
            q * DT * DT / 2.0,
            q * DT * DT / 2.0,
            q * DT,
        ],
    )
}

/// The truth (a finer Euler with a disturbance) and its noisy readings.
fn pendulum_readings(steps: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut noise = Noise(seed);
    let mut x: [f64; 2] = [1.0, 0.0];
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        for _ in 0..10 {
            let (th, w) = (x[0], x[1]);
            let a = -G_L * th.sin() - DAMP * w + 0.5 * noise.gauss();
            x = [th + 0.1 * DT * w, w + 0.1 * DT * a];
        }
        let (hx, _) = pendulum_h(x);
        out.push([
            hx[0] + PENDULUM_STD[0] * noise.gauss(),
            hx[1] + PENDULUM_STD[1] * noise.gauss(),
        ]);
    }
    out
}

/// The textbook EKF (Simon, "Optimal State Estimation", Chapter 13),
/// plainly: x- = f(x), P- = F P F^T + Q, K = P- H^T S^-1, Joseph P+;
/// absent sensors (NaN) are left out.
struct TextbookEkf {
    x: DVector<f64>,
    p: DMatrix<f64>,
    q: DMatrix<f64>,
    innovation: Vec<f64>,
}

impl TextbookEkf {
    fn step(&mut self, y: Option<&[f64]>) {
        let (fx, fj) = pendulum_f([self.x[0], self.x[1]]);
        let f = DMatrix::from_fn(2, 2, |i, j| fj[i][j]);
        self.x = DVector::from_column_slice(&fx);
        self.p = &f * &self.p * f.transpose() + &self.q;
        let Some(y) = y else {
            self.innovation = vec![0.0; 2];
            return;
        };
        let rows: Vec<usize> = (0..y.len()).filter(|&i| !y[i].is_nan()).collect();
        let (hx, hj) = pendulum_h([self.x[0], self.x[1]]);
        let h = DMatrix::from_fn(rows.len(), 2, |r, j| hj[rows[r]][j]);
        let r = DMatrix::from_fn(rows.len(), rows.len(), |a, b| {
            if a == b {
                PENDULUM_STD[rows[a]].powi(2)
            } else {
                0.0
            }
        });
        let innovation = DVector::from_fn(rows.len(), |r, _| y[rows[r]] - hx[rows[r]]);
        let s = &h * &self.p * h.transpose() + &r;
        let k = &self.p * h.transpose() * s.try_inverse().expect("S invertible");
        self.innovation = vec![0.0; y.len()];
        for (r, &i) in rows.iter().enumerate() {
            self.innovation[i] = innovation[r];
        }
        self.x += &k * innovation;
        let ikh = DMatrix::identity(2, 2) - &k * &h;
        self.p = &ikh * &self.p * ikh.transpose() + &k * &r * k.transpose();
    }
}

/// Step `k`'s reading: none every fifth step, the first sensor absent every
/// third, the second every seventh.
fn pendulum_reading(k: usize, y: [f64; 2]) -> Option<Vec<f64>> {
    if k % 5 == 0 {
        return None;
    }
    let mut y = y.to_vec();
    if k % 3 == 0 {
        y[0] = f64::NAN;
    }
    if k % 7 == 0 {
        y[1] = f64::NAN;
    }
    Some(y)
}

#[test]
fn the_pendulum_filter_is_the_textbook_ekf() {
    let x0 = vec![0.7, 0.3];
    let p0 = DMatrix::from_row_slice(2, 2, &[0.2, 0.01, 0.01, 0.5]);
    let q = pendulum_q(0.5);
    let mut filter = ExtendedFilter::new(
        Pendulum::new(&[0, 1]),
        x0.clone(),
        p0.clone(),
        q.clone(),
        None,
    )
    .unwrap();
    let mut book = TextbookEkf {
        x: DVector::from_vec(x0),
        p: p0,
        q,
        innovation: vec![],
    };
    let readings = pendulum_readings(1000, 7);
    let mut corrected = 0;
    for (k, &y) in readings.iter().enumerate() {
        let y = pendulum_reading(k, y);
        corrected += y.is_some() as usize;
        filter.step(y.as_deref()).unwrap();
        book.step(y.as_deref());
        close(filter.state(), book.x.as_slice(), 1e-12, "x", k);
        close(
            filter.covariance().as_slice(),
            book.p.as_slice(),
            1e-12,
            "P",
            k,
        );
        close(
            filter.innovation(),
            &book.innovation,
            1e-12,
            "innovation",
            k,
        );
        let r = filter.constraint_residual();
        assert_eq!((r.max, r.rms, r.passes), (0.0, 0.0, 0));
    }
    assert_eq!(corrected, 800);
    // The filter tracks: it is the estimate, not only the same numbers.
    let truth_th = readings[999][0].asin();
    assert!((filter.state()[0] - truth_th).abs() < 0.2);
}

#[test]
fn the_plant_noise_can_be_set_between_steps() {
    let (x0, p0) = (vec![0.7, 0.3], DMatrix::identity(2, 2) * 0.1);
    let mut filter = ExtendedFilter::new(
        Pendulum::new(&[0, 1]),
        x0.clone(),
        p0.clone(),
        pendulum_q(0.5),
        None,
    )
    .unwrap();
    let mut book = TextbookEkf {
        x: DVector::from_vec(x0),
        p: p0,
        q: pendulum_q(0.5),
        innovation: vec![],
    };
    for (k, y) in pendulum_readings(200, 3).iter().enumerate() {
        if k == 100 {
            *filter.plant_noise_mut() = pendulum_q(20.0);
            book.q = pendulum_q(20.0);
        }
        filter.step(Some(y)).unwrap();
        book.step(Some(y));
        close(filter.state(), book.x.as_slice(), 1e-12, "x", k);
        close(
            filter.covariance().as_slice(),
            book.p.as_slice(),
            1e-12,
            "P",
            k,
        );
    }
    assert_eq!(filter.plant_noise(), &pendulum_q(20.0));
}

/// The pendulum whose `absorb` wraps the angle into [-pi, pi), counting
/// its calls.
#[derive(Clone)]
struct Wrapping {
    inner: Pendulum,
    absorbed: usize,
}

impl DiscreteModel for Wrapping {
    fn state_len(&self) -> usize {
        2
    }
    fn reading_len(&self) -> usize {
        self.inner.reading_len()
    }
    fn reading_std(&self) -> &[f64] {
        self.inner.reading_std()
    }
    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        self.inner.predict(x, f)
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        self.inner.measure(x, y, h)
    }
    fn absorb(&mut self, x: &mut [f64]) -> Result<(), String> {
        use std::f64::consts::PI;
        x[0] = (x[0] + PI).rem_euclid(2.0 * PI) - PI;
        self.absorbed += 1;
        Ok(())
    }
}

#[test]
fn the_model_absorbs_every_step() {
    use std::f64::consts::PI;
    // Spinning over the top: the angle wraps. The readings (periodic in the
    // angle) do not see the wrap, so the wrapped filter equals the textbook
    // filter with its angle wrapped after each step.
    let (x0, p0, q) = (
        vec![3.0, 8.0],
        DMatrix::identity(2, 2) * 0.01,
        pendulum_q(0.1),
    );
    let model = Wrapping {
        inner: Pendulum::new(&[0, 1]),
        absorbed: 0,
    };
    let mut filter = ExtendedFilter::new(model, x0.clone(), p0.clone(), q.clone(), None).unwrap();
    let mut book = TextbookEkf {
        x: DVector::from_vec(x0),
        p: p0,
        q,
        innovation: vec![],
    };
    let mut wrapped = 0;
    for k in 0..300 {
        let (hx, _) = pendulum_h([book.x[0] + 0.01, book.x[1]]);
        let y = (k % 3 != 0).then_some(hx);
        filter.step(y.as_ref().map(|y| &y[..])).unwrap();
        book.step(y.as_ref().map(|y| &y[..]));
        if book.x[0] >= PI {
            book.x[0] -= 2.0 * PI;
            wrapped += 1;
        }
        close(filter.state(), book.x.as_slice(), 1e-12, "x", k);
    }
    assert!(wrapped > 0);
    assert_eq!(filter.model.absorbed, 300);
}

#[test]
fn a_nan_reading_equals_the_step_without_that_sensor() {
    let (x0, p0, q) = (
        vec![0.7, 0.3],
        DMatrix::identity(2, 2) * 0.3,
        pendulum_q(0.5),
    );
    let mut both = ExtendedFilter::new(
        Pendulum::new(&[0, 1]),
        x0.clone(),
        p0.clone(),
        q.clone(),
        None,
    )
    .unwrap();
    let mut second = ExtendedFilter::new(Pendulum::new(&[1]), x0, p0, q, None).unwrap();
    for (k, y) in pendulum_readings(300, 11).iter().enumerate() {
        both.step(Some(&[f64::NAN, y[1]])).unwrap();
        second.step(Some(&[y[1]])).unwrap();
        close(both.state(), second.state(), 1e-14, "x", k);
        close(
            both.covariance().as_slice(),
            second.covariance().as_slice(),
            1e-14,
            "P",
            k,
        );
        assert_eq!(both.innovation()[0], 0.0);
        assert_eq!(both.innovation()[1], second.innovation()[0]);
    }
    // All absent: the step is a prediction.
    let mut none = both.clone();
    both.step(Some(&[f64::NAN, f64::NAN])).unwrap();
    none.step(None).unwrap();
    assert_eq!(both.state(), none.state());
    assert_eq!(both.covariance(), none.covariance());
    assert_eq!(both.innovation(), &[0.0, 0.0]);
}

// ---------------------------------------------------------------------------
// Linear constraints: the vehicle of Simon and Chia (IEEE TAES 2002): north
// and east positions and velocities, x = [n, e, vn, ve], on a road of
// heading theta: n = tan(theta) e and vn = tan(theta) ve, i.e. D x = 0.

const HEADING: f64 = std::f64::consts::FRAC_PI_3;
const VDT: f64 = 0.1;

fn vehicle_a() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        4,
        4,
        &[
            1.0, 0.0, VDT, 0.0, //
            0.0, 1.0, 0.0, VDT, //
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0,
        ],
    )
}

/// The input matrix of an acceleration along the road.
fn vehicle_b() -> DVector<f64> {
    let (s, c) = HEADING.sin_cos();
    DVector::from_column_slice(&[0.5 * VDT * VDT * s, 0.5 * VDT * VDT * c, VDT * s, VDT * c])
}

fn vehicle_d() -> DMatrix<f64> {
    let t = HEADING.tan();
    DMatrix::from_row_slice(2, 4, &[1.0, -t, 0.0, 0.0, 0.0, 0.0, 1.0, -t])
}

/// The commanded acceleration at step `k` (known to the filter).
fn command(k: usize) -> f64 {
    1.0 + (0.05 * k as f64).sin()
}

/// Both positions measured.
fn vehicle_c() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
}

const VEHICLE_STD: [f64; 2] = [3.0, 3.0];

#[derive(Clone)]
struct Vehicle {
    k: usize,
    std: Vec<f64>,
    d: DMatrix<f64>,
}

impl DiscreteModel for Vehicle {
    fn state_len(&self) -> usize {
        4
    }
    fn reading_len(&self) -> usize {
        2
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let a = vehicle_a();
        let next = &a * DVector::from_column_slice(x) + vehicle_b() * command(self.k);
        x.copy_from_slice(next.as_slice());
        f.copy_from(&a);
        self.k += 1;
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let c = vehicle_c();
        y.copy_from_slice((&c * DVector::from_column_slice(x)).as_slice());
        h.copy_from(&c);
        Ok(())
    }
    fn constraint_len(&self) -> usize {
        self.d.nrows()
    }
    fn constraints(
        &mut self,
        x: &[f64],
        c: &mut [f64],
        cj: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        c.copy_from_slice((&self.d * DVector::from_column_slice(x)).as_slice());
        cj.copy_from(&self.d);
        Ok(())
    }
}

/// The projected Kalman filter (Simon and Chia): the unconstrained Kalman
/// filter, and its estimate projected onto D x = 0 with its own P,
/// x_p = x - P D^T (D P D^T)^-1 D x. With `feedback`, the projection and
/// the projected P = P - P D^T (D P D^T)^-1 D P are the next step's prior
/// (the projection at every step, with or without a reading).
struct Projected {
    x: DVector<f64>,
    p: DMatrix<f64>,
    q: DMatrix<f64>,
    d: DMatrix<f64>,
    feedback: bool,
    k: usize,
}

impl Projected {
    /// One step; returns the projected estimate.
    fn step(&mut self, y: Option<&[f64]>) -> DVector<f64> {
        let a = vehicle_a();
        self.x = &a * &self.x + vehicle_b() * command(self.k);
        self.k += 1;
        self.p = &a * &self.p * a.transpose() + &self.q;
        if let Some(y) = y {
            let c = vehicle_c();
            let r = DMatrix::from_diagonal(&DVector::from_iterator(
                2,
                VEHICLE_STD.iter().map(|s| s * s),
            ));
            let s = &c * &self.p * c.transpose() + &r;
            let k = &self.p * c.transpose() * s.try_inverse().unwrap();
            self.x += &k * (DVector::from_column_slice(y) - &c * &self.x);
            let ikc = DMatrix::identity(4, 4) - &k * &c;
            self.p = &ikc * &self.p * ikc.transpose() + &k * &r * k.transpose();
        }
        let dpd = &self.d * &self.p * self.d.transpose();
        let gain = &self.p * self.d.transpose() * dpd.try_inverse().unwrap();
        let xp = &self.x - &gain * (&self.d * &self.x);
        if self.feedback {
            self.p = &self.p - &gain * &self.d * &self.p;
            self.x = xp.clone();
        }
        xp
    }
}

/// The vehicle's truth (on the road, an acceleration noise along it) and
/// its position readings.
fn vehicle_readings(steps: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut noise = Noise(seed);
    let (mut s, mut v) = (0.0, 5.0);
    let (sin, cos) = HEADING.sin_cos();
    (0..steps)
        .map(|k| {
            let a = command(k) + 0.3 * noise.gauss();
            s += VDT * v + 0.5 * VDT * VDT * a;
            v += VDT * a;
            [
                s * sin + VEHICLE_STD[0] * noise.gauss(),
                s * cos + VEHICLE_STD[1] * noise.gauss(),
            ]
        })
        .collect()
}

/// Runs the SCKF and the projected filter side by side; returns the largest
/// gap between their estimates (relative to the state's size) and the
/// passes taken over all steps.
fn run_vehicle(q: DMatrix<f64>, feedback: bool, sc: SmoothConstraints, gaps: bool) -> (f64, usize) {
    let d = vehicle_d();
    // Off the road, with a prior that knows nothing of it.
    let x0 = vec![2.0, -1.0, 4.0, 3.0];
    let p0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[25.0, 25.0, 4.0, 4.0]));
    let model = Vehicle {
        k: 0,
        std: VEHICLE_STD.to_vec(),
        d: d.clone(),
    };
    let mut sckf = ExtendedFilter::new(model, x0.clone(), p0.clone(), q.clone(), Some(sc)).unwrap();
    let mut reference = Projected {
        x: DVector::from_vec(x0),
        p: p0,
        q,
        d,
        feedback,
        k: 0,
    };
    let (mut gap, mut passes) = (0.0f64, 0);
    for (k, y) in vehicle_readings(500, 5).iter().enumerate() {
        let y = (!gaps || k % 4 != 3).then_some(&y[..]);
        sckf.step(y).unwrap();
        let xp = reference.step(y);
        let scale = xp.amax().max(1.0);
        for i in 0..4 {
            gap = gap.max((sckf.state()[i] - xp[i]).abs() / scale);
        }
        let r = sckf.constraint_residual();
        assert!(
            r.max <= sc.tolerance && r.rms <= r.max && r.passes <= sc.passes,
            "step {k}: {r:?}"
        );
        passes += r.passes;
    }
    println!(
        "feedback {feedback}, tolerance {}: gap {gap:e}, passes {passes}",
        sc.tolerance
    );
    (gap, passes)
}

/// A plant noise that keeps the truth on the road (D Q D^T = 0), as in
/// Simon and Chia's setting: the SCKF (which feeds its constrained estimate
/// back) then equals the unconstrained filter projected, in the limit of
/// many passes.
fn road_noise() -> DMatrix<f64> {
    let b = vehicle_b();
    &b * b.transpose() * 0.09
}

#[test]
fn the_sckf_is_the_projected_kalman_filter() {
    // Readings at three steps of four.
    let (gap, passes) = run_vehicle(road_noise(), false, SmoothConstraints::default(), true);
    // Measured: a gap of 1.4e-5 (relative to the state's size) at the
    // default tolerance 1e-3, in 5 passes (the first steps only: the road
    // noise keeps the estimate on the road afterwards).
    assert!(gap < 1e-3, "gap {gap}");
    assert!(
        passes >= 2,
        "the constraints were not enforced: {passes} passes"
    );
    // A tighter tolerance closes the gap (measured: 3e-11 in 7 passes).
    let tight = SmoothConstraints {
        tolerance: 1e-9,
        ..Default::default()
    };
    let (gap, _) = run_vehicle(road_noise(), false, tight, true);
    assert!(gap < 1e-9, "gap {gap}");
}

#[test]
fn the_sckf_is_the_projected_filter_fed_back_for_any_plant_noise() {
    // A full Q that moves the truth off the road: the passes run at every
    // step, and the SCKF is the projection fed back into the filter.
    let q = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.02, 0.005, 0.01, 0.0, //
            0.005, 0.03, 0.0, 0.01, //
            0.01, 0.0, 0.05, 0.01, //
            0.0, 0.01, 0.01, 0.04,
        ],
    );
    // A reading at every step: the passes run only while the estimate is
    // off the constraints, and this prediction keeps D x = 0, so after a
    // step without a reading the SCKF's P would keep the plant noise's
    // share across the constraints that the reference projects away (a
    // gap of 1e-6 at any tolerance, measured).
    let (gap, passes) = run_vehicle(q.clone(), true, SmoothConstraints::default(), false);
    // Measured: 7.3e-5 at the default tolerance, 727 passes in 500 steps.
    assert!(gap < 1e-3, "gap {gap}");
    assert!(passes >= 500, "passes {passes}");
    let tight = SmoothConstraints {
        tolerance: 1e-9,
        ..Default::default()
    };
    // Measured: 2.5e-11.
    let (gap, _) = run_vehicle(q, true, tight, false);
    assert!(gap < 1e-9, "gap {gap}");
}

// ---------------------------------------------------------------------------
// A nonlinear constraint: a point moving on a circle of radius R,
// x = [px, py, vx, vy], c = [|p|^2 - R^2, p . v], forward Euler on the
// centripetal acceleration a = -(|v|^2 / |p|^2) p (which drifts outward).

const RADIUS: f64 = 1.0;
const CDT: f64 = 0.01;
const BEACON: [f64; 2] = [2.0, 0.5];

#[derive(Clone)]
struct Circle {
    std: [f64; 2],
}

impl DiscreteModel for Circle {
    fn state_len(&self) -> usize {
        4
    }
    fn reading_len(&self) -> usize {
        2
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let (p, v) = ([x[0], x[1]], [x[2], x[3]]);
        let pp = p[0] * p[0] + p[1] * p[1];
        let vv = v[0] * v[0] + v[1] * v[1];
        f.fill(0.0);
        for i in 0..2 {
            x[i] = p[i] + CDT * v[i];
            x[2 + i] = v[i] - CDT * vv / pp * p[i];
            f[(i, i)] = 1.0;
            f[(i, 2 + i)] = CDT;
            f[(2 + i, 2 + i)] = 1.0;
            for j in 0..2 {
                // d(-(vv/pp) p_i)/dp_j and /dv_j.
                let delta = if i == j { 1.0 } else { 0.0 };
                let dp = -vv * (delta / pp - 2.0 * p[i] * p[j] / (pp * pp));
                let dv = -2.0 * p[i] * v[j] / pp;
                f[(2 + i, j)] += CDT * dp;
                f[(2 + i, 2 + j)] += CDT * dv;
            }
        }
        Ok(())
    }
    /// The range to a beacon and the height.
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        let (dx, dy) = (x[0] - BEACON[0], x[1] - BEACON[1]);
        let range = (dx * dx + dy * dy).sqrt();
        y[0] = range;
        y[1] = x[1];
        h.fill(0.0);
        h[(0, 0)] = dx / range;
        h[(0, 1)] = dy / range;
        h[(1, 1)] = 1.0;
        Ok(())
    }
    fn constraint_len(&self) -> usize {
        2
    }
    fn constraints(
        &mut self,
        x: &[f64],
        c: &mut [f64],
        cj: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        c[0] = x[0] * x[0] + x[1] * x[1] - RADIUS * RADIUS;
        c[1] = x[0] * x[2] + x[1] * x[3];
        cj.copy_from_slice(&[2.0 * x[0], x[2], 2.0 * x[1], x[3], 0.0, x[0], 0.0, x[1]]);
        Ok(())
    }
}

fn circle_truth(k: usize) -> [f64; 4] {
    let t = k as f64 * CDT;
    let w = 1.3;
    let (s, c) = (w * t).sin_cos();
    [RADIUS * c, RADIUS * s, -RADIUS * w * s, RADIUS * w * c]
}

fn circle_filter(sc: Option<SmoothConstraints>) -> ExtendedFilter<Circle> {
    // Off the circle and off the velocity constraint.
    let x0 = vec![1.1, 0.1, 0.2, 1.0];
    let p0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[0.05, 0.05, 0.2, 0.2]));
    let q = DMatrix::from_fn(4, 4, |i, j| {
        // Van Loan's Q of a white acceleration on each axis.
        let (ai, aj) = (i % 2, j % 2);
        if ai != aj {
            return 0.0;
        }
        let qa = 0.05;
        match (i / 2, j / 2) {
            (0, 0) => qa * CDT.powi(3) / 3.0,
            (1, 1) => qa * CDT,
            _ => qa * CDT * CDT / 2.0,
        }
    });
    ExtendedFilter::new(Circle { std: [0.02, 0.02] }, x0, p0, q, sc).unwrap()
}

fn circle_reading(k: usize, noise: &mut Noise) -> [f64; 2] {
    let x = circle_truth(k);
    let range = ((x[0] - BEACON[0]).powi(2) + (x[1] - BEACON[1]).powi(2)).sqrt();
    [range + 0.02 * noise.gauss(), x[1] + 0.02 * noise.gauss()]
}

#[test]
fn a_point_on_a_circle_stays_on_it() {
    let sc = SmoothConstraints::default();
    let mut filter = circle_filter(Some(sc));
    let mut noise = Noise(17);
    let (mut passes, mut stepped, mut sq_error) = ([0usize; 6], 0, 0.0);
    for k in 1..=10_000 {
        let y = circle_reading(k, &mut noise);
        filter.step(Some(&y)).unwrap();
        let r = filter.constraint_residual();
        assert!(r.max < sc.tolerance, "step {k}: {r:?}");
        assert!(r.rms <= r.max && r.passes <= sc.passes, "step {k}: {r:?}");
        passes[r.passes] += 1;
        // The residual reported is c at the state reported.
        let mut c = [0.0; 2];
        let mut cj = DMatrix::zeros(2, 4);
        filter
            .model
            .clone()
            .constraints(filter.state(), &mut c, &mut cj)
            .unwrap();
        let (max, rms) = (
            c[0].abs().max(c[1].abs()),
            ((c[0] * c[0] + c[1] * c[1]) / 2.0).sqrt(),
        );
        assert!(
            (r.max - max).abs() <= 1e-15 && (r.rms - rms).abs() <= 1e-15,
            "step {k}: {r:?}"
        );
        if k > 1000 {
            let t = circle_truth(k);
            sq_error += (filter.state()[0] - t[0]).powi(2) + (filter.state()[1] - t[1]).powi(2);
            stepped += 1;
        }
    }
    // Sane counts: the first steps need passes, and the Euler drift now
    // and then; a pass or two suffices (the shrink of Xi is exp(-10)), never
    // the maximum.
    assert!(passes[0] > 0 && passes[1] + passes[2] > 0, "{passes:?}");
    assert_eq!(passes[5], 0, "{passes:?}");
    // And it still estimates.
    let rms = (sq_error / stepped as f64).sqrt();
    println!("passes histogram {passes:?}, position RMS {rms}");
    assert!(rms < 0.02, "position RMS {rms}");
}

#[test]
fn the_passes_also_run_after_a_step_without_a_reading() {
    // Readings every 50 steps: without the passes in between, the
    // prediction's drift leaves the circle (the unconstrained filter shows
    // it); with them, every step ends on it.
    let sc = SmoothConstraints::default();
    let mut on = circle_filter(Some(sc));
    let mut off = circle_filter(None);
    let mut noise = Noise(23);
    let (mut passes_without_reading, mut drift) = (0, 0.0f64);
    for k in 1..=2_000 {
        let y = circle_reading(k, &mut noise);
        let y = (k % 50 == 0).then_some(&y[..]);
        on.step(y).unwrap();
        off.step(y).unwrap();
        let r = on.constraint_residual();
        assert!(r.max < sc.tolerance, "step {k}: {r:?}");
        if y.is_none() {
            passes_without_reading += r.passes;
        }
        let r = off.constraint_residual();
        assert_eq!(r.passes, 0);
        drift = drift.max(r.max);
    }
    assert!(passes_without_reading > 0);
    println!("passes without a reading {passes_without_reading}, drift without passes {drift}");
    assert!(drift > 10.0 * sc.tolerance, "drift {drift}");
}

// ---------------------------------------------------------------------------
// Errors.

#[test]
fn bad_constraint_parameters_name_the_field() {
    let cases = [
        (
            SmoothConstraints {
                a: -1.0,
                ..Default::default()
            },
            "a must",
        ),
        (
            SmoothConstraints {
                a: 0.0,
                ..Default::default()
            },
            "a must",
        ),
        (
            SmoothConstraints {
                a: f64::INFINITY,
                ..Default::default()
            },
            "a must",
        ),
        (
            SmoothConstraints {
                b: -0.5,
                ..Default::default()
            },
            "b must",
        ),
        (
            SmoothConstraints {
                b: f64::NAN,
                ..Default::default()
            },
            "b must",
        ),
        (
            SmoothConstraints {
                passes: 0,
                ..Default::default()
            },
            "passes must",
        ),
        (
            SmoothConstraints {
                tolerance: 0.0,
                ..Default::default()
            },
            "tolerance must",
        ),
        (
            SmoothConstraints {
                tolerance: f64::NAN,
                ..Default::default()
            },
            "tolerance must",
        ),
    ];
    for (sc, field) in cases {
        let e = sc.check().unwrap_err();
        assert!(e.starts_with(field), "{e}");
        let model = Circle { std: [0.02, 0.02] };
        let p = DMatrix::identity(4, 4);
        let e = ExtendedFilter::new(model, vec![1.0, 0.0, 0.0, 1.0], p.clone(), p, Some(sc))
            .err()
            .unwrap();
        assert!(e.starts_with(field), "{e}");
    }
    assert_eq!(
        SmoothConstraints::default(),
        SmoothConstraints {
            a: 0.1,
            b: 10.0,
            passes: 5,
            tolerance: 1e-3
        }
    );
    assert!(SmoothConstraints {
        b: 0.0,
        passes: 1,
        ..Default::default()
    }
    .check()
    .is_ok());
}

#[test]
fn bad_filter_parameters_name_the_parameter() {
    let new = |x0: Vec<f64>, p0: DMatrix<f64>, q: DMatrix<f64>| {
        ExtendedFilter::new(Pendulum::new(&[0, 1]), x0, p0, q, None)
            .err()
            .unwrap()
    };
    let (i2, q) = (DMatrix::identity(2, 2), pendulum_q(1.0));
    let e = new(vec![0.0; 3], i2.clone(), q.clone());
    assert!(e.starts_with("x0 has 3 values"), "{e}");
    let e = new(vec![f64::NAN, 0.0], i2.clone(), q.clone());
    assert!(e.starts_with("x0[0] must be finite"), "{e}");
    let e = new(vec![0.0; 2], DMatrix::identity(3, 3), q.clone());
    assert!(e.starts_with("p0 is 3 x 3"), "{e}");
    let e = new(
        vec![0.0; 2],
        i2.clone(),
        DMatrix::from_element(2, 2, f64::NAN),
    );
    assert!(e.starts_with("q must be finite"), "{e}");
    let e = new(
        vec![0.0; 2],
        i2.clone(),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]),
    );
    assert!(e.starts_with("q must be symmetric"), "{e}");
    let e = new(vec![0.0; 2], -&i2, q.clone());
    assert!(e.starts_with("p0 must have a diagonal >= 0"), "{e}");
    let mut bad_std = Pendulum::new(&[0, 1]);
    bad_std.std[1] = -1.0;
    let e = ExtendedFilter::new(bad_std, vec![0.0; 2], i2.clone(), q.clone(), None)
        .err()
        .unwrap();
    assert!(e.starts_with("reading_std[1] must be"), "{e}");

    let mut f = ExtendedFilter::new(Pendulum::new(&[0, 1]), vec![0.5, 0.0], i2, q, None).unwrap();
    let e = f.step(Some(&[0.0])).unwrap_err();
    assert!(e.starts_with("a reading has 1 values, expected 2"), "{e}");
    let e = f.step(Some(&[0.0, f64::INFINITY])).unwrap_err();
    assert!(e.starts_with("reading[1] is not finite"), "{e}");
    // The rejected readings left the filter as it was.
    assert_eq!(f.state(), &[0.5, 0.0]);
    *f.plant_noise_mut() = DMatrix::identity(3, 3);
    let e = f.step(None).unwrap_err();
    assert!(e.starts_with("the plant noise q is 3 x 3"), "{e}");
}

#[test]
fn lost_positive_definiteness_is_an_error_not_a_nan() {
    // A negative plant noise: P- is no covariance.
    let mut f = ExtendedFilter::new(
        Pendulum::new(&[0, 1]),
        vec![0.5, 0.0],
        DMatrix::identity(2, 2) * 1e-3,
        pendulum_q(1.0),
        None,
    )
    .unwrap();
    *f.plant_noise_mut() = -DMatrix::identity(2, 2);
    let e = f.step(None).unwrap_err();
    assert!(
        e.contains("predicted covariance P- lost positive definiteness"),
        "{e}"
    );

    // A noise-free sensor that sees nothing of the state: S = 0.
    let mut blind = Pendulum::new(&[0]);
    blind.std[0] = 0.0;
    let mut f = ExtendedFilter::new(
        blind,
        vec![std::f64::consts::FRAC_PI_2, 0.0],
        DMatrix::zeros(2, 2),
        DMatrix::zeros(2, 2),
        None,
    )
    .unwrap();
    let e = f.step(Some(&[1.0])).unwrap_err();
    assert!(
        e.contains("innovation covariance S is not positive definite"),
        "{e}"
    );

    // Two copies of one constraint: C P C^T + Xi is singular.
    #[derive(Clone)]
    struct Twice(Circle);
    impl DiscreteModel for Twice {
        fn state_len(&self) -> usize {
            4
        }
        fn reading_len(&self) -> usize {
            2
        }
        fn reading_std(&self) -> &[f64] {
            self.0.reading_std()
        }
        fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
            self.0.predict(x, f)
        }
        fn measure(
            &mut self,
            x: &[f64],
            y: &mut [f64],
            h: &mut DMatrix<f64>,
        ) -> Result<(), String> {
            self.0.measure(x, y, h)
        }
        fn constraint_len(&self) -> usize {
            2
        }
        fn constraints(
            &mut self,
            x: &[f64],
            c: &mut [f64],
            cj: &mut DMatrix<f64>,
        ) -> Result<(), String> {
            c[0] = x[0] * x[0] + x[1] * x[1] - RADIUS * RADIUS;
            c[1] = c[0];
            for j in 0..4 {
                let v = if j < 2 { 2.0 * x[j] } else { 0.0 };
                cj[(0, j)] = v;
                cj[(1, j)] = v;
            }
            Ok(())
        }
    }
    let mut f = ExtendedFilter::new(
        Twice(Circle { std: [0.02, 0.02] }),
        vec![1.2, 0.0, 0.0, 1.0],
        DMatrix::identity(4, 4) * 0.1,
        DMatrix::identity(4, 4) * 1e-4,
        Some(SmoothConstraints::default()),
    )
    .unwrap();
    let e = f.step(None).unwrap_err();
    assert!(e.contains("C P C^T + Xi is not positive definite"), "{e}");
    assert!(f.state().iter().all(|v| v.is_finite()));

    // A model whose prediction blows up (the circle's centre: 0/0).
    let mut zero = ExtendedFilter::new(
        Circle { std: [0.02, 0.02] },
        vec![0.0, 0.0, 1.0, 0.0],
        DMatrix::identity(4, 4),
        DMatrix::identity(4, 4),
        None,
    )
    .unwrap();
    let e = zero.step(None).unwrap_err();
    assert!(e.starts_with("the predicted state is not finite"), "{e}");
}

// ---------------------------------------------------------------------------
// Memory.

fn allocations_over(steps: usize, mut step: impl FnMut(usize)) -> usize {
    step(0);
    let before = counting::allocations();
    for k in 1..=steps {
        step(k);
    }
    counting::allocations() - before
}

#[test]
fn a_step_allocates_nothing() {
    let mut f = ExtendedFilter::new(
        Pendulum::new(&[0, 1]),
        vec![0.7, 0.3],
        DMatrix::identity(2, 2) * 0.1,
        pendulum_q(0.5),
        None,
    )
    .unwrap();
    let readings = pendulum_readings(101, 1);
    let n = allocations_over(100, |k| {
        let mut y = readings[k];
        if k % 3 == 0 {
            y[0] = f64::NAN;
        }
        f.step((k % 5 != 0).then_some(&y[..])).unwrap();
    });
    assert_eq!(n, 0, "EKF: {n} allocations in 100 steps");

    let mut f = circle_filter(Some(SmoothConstraints::default()));
    let mut noise = Noise(5);
    let ys: Vec<[f64; 2]> = (0..=100).map(|k| circle_reading(k, &mut noise)).collect();
    let mut passes = 0;
    let n = allocations_over(100, |k| {
        f.step((k % 4 != 0).then_some(&ys[k][..])).unwrap();
        passes += f.constraint_residual().passes;
    });
    assert_eq!(n, 0, "SCKF: {n} allocations in 100 steps");
    assert!(passes > 0, "the passes ran in the counted steps");
}
