//! The observers without force states (errorEKF_CF, errorEKF_EJ, DEKF, UKF,
//! CEKF, CEKF_TR; docs/ALGORITHMS.md, "The observer family"), each as a
//! whole on a linkage, against a textbook filter written out here in plain
//! nalgebra on the linkage's own equation of motion.
//!
//! The linkage is a nonlinear pendulum: one uniform bar of mass `M` and
//! length `LEN` from a fixed point to a moving point, its angle `theta` (from
//! the x axis) the DOF, gravity `-G` along y and viscous damping `C` at the
//! DOF. The mass model of `src/model/linkage/compile/mass.rs` (a uniform rod: `m/3`
//! on each moving end's axes, `m g / 2` of gravity at it) gives the moving
//! end `M/3` on each axis, hence the kinetic energy `1/2 (M LEN^2 / 3)
//! thetad^2`, and the generalized gravity force `(M/2)(-G) LEN cos theta`:
//!
//! ```text
//! theta_dd = f(theta, omega) = -(3 G / (2 LEN)) cos theta - (3 C / (M LEN^2)) omega
//! ```
//!
//! checked first against the model's accelerations and exact Jacobians at
//! many states (`pendulum_is_the_models_equation`). The model equals the
//! truth (no model errors but the initial angle), the readings are the
//! scenario's simulated ones, every step has one. Relative deviations are
//! measured as `|a - b| / max(|b|, 1)` for the states (theta ~ 1 rad, omega ~
//! a few rad/s) and `|a - b| / |b|` for the variances.

use mbkf::experiment::run::{NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use mbkf::model::at_state::LinkageAt;
use mbkf::observers::{Method, Observer};
use nalgebra::{DMatrix, Matrix2, RowVector2, Vector2};

/// The bar's length (m), mass (kg), the DOF's damping (N m s/rad), gravity
/// (m/s^2), its initial angle (rad) and the step (s).
const LEN: f64 = 1.3;
const M: f64 = 2.0;
const C: f64 = 0.4;
const G: f64 = 9.81;
const THETA0: f64 = 1.0;
const DT: f64 = 0.005;
/// Steps of the long comparisons (10 s).
const STEPS: usize = 2000;
/// The model's initial angle error (rad): the filters start off the truth.
const ANGLE_ERROR: f64 = 0.05;
const PLANT_NOISE: f64 = 0.5;
const P0: f64 = 0.01;
/// The variances' tolerance of the discrete EKFs and the CEKFs: with a
/// gyroscope `P+ = (I - K H) P- (...)^T` cancels about `P-/P+` (measured
/// worst: 2.7e-12 over 2,000 steps; 1.2e-11 for CEKF_TR's one step).
const P_TOLERANCE: f64 = 1e-10;

const A_GRAVITY: f64 = 3.0 * G / (2.0 * LEN);
const B_DAMPING: f64 = 3.0 * C / (M * LEN * LEN);

/// `theta_dd = f(theta, omega)`.
fn f(theta: f64, omega: f64) -> f64 {
    -A_GRAVITY * theta.cos() - B_DAMPING * omega
}

/// `df/dtheta`.
fn f_theta(theta: f64) -> f64 {
    A_GRAVITY * theta.sin()
}

/// `df/domega`.
fn f_omega() -> f64 {
    -B_DAMPING
}

/// Which sensor is on the bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sensor {
    Encoder,
    Gyroscope,
}

impl Sensor {
    const BOTH: [Sensor; 2] = [Sensor::Encoder, Sensor::Gyroscope];

    fn json(self) -> &'static str {
        match self {
            Sensor::Encoder => r#"{"kind": "encoder", "dof": 0}"#,
            Sensor::Gyroscope => r#"{"kind": "gyroscope", "bar": "bar"}"#,
        }
    }

    /// `h(x)`.
    fn h(self, x: &Vector2<f64>) -> f64 {
        match self {
            Sensor::Encoder => x[0],
            Sensor::Gyroscope => x[1],
        }
    }

    /// `H = dh/dx`.
    fn jacobian(self) -> RowVector2<f64> {
        match self {
            Sensor::Encoder => RowVector2::new(1.0, 0.0),
            Sensor::Gyroscope => RowVector2::new(0.0, 1.0),
        }
    }
}

/// The pendulum scenario with one sensor and the UKF's `alpha`.
fn scenario(sensor: Sensor, duration: f64, alpha: f64) -> Scenario {
    scenario_with(sensor, duration, alpha, None)
}

/// The same with the sensor's noise std set (the default otherwise).
fn scenario_with(sensor: Sensor, duration: f64, alpha: f64, std: Option<f64>) -> Scenario {
    let spec = match std {
        Some(v) => sensor.json().replace('}', &format!(r#", "std": {v}}}"#)),
        None => sensor.json().to_string(),
    };
    let (px, py) = (LEN * THETA0.cos(), LEN * THETA0.sin());
    let text = format!(
        r#"{{"mechanism": {{"name": "pendulum", "gravity": [0, -{G}],
              "points": [{{"name": "O", "x": 0, "y": 0, "fixed": true}},
                         {{"name": "P", "x": {px}, "y": {py}}}],
              "bars": [{{"name": "bar", "from": "O", "to": "P", "mass": {M}, "length": {LEN}}}],
              "dofs": [{{"bar": "bar", "angle": {THETA0}, "damping": {C}}}]}},
            "sensors": [{spec}], "methods": ["errorEKF"], "dt": {DT},
            "duration": {duration}, "warmup": 0, "seed": 7,
            "filter": {{"plantNoise": {PLANT_NOISE}, "initialCovariance": {P0},
                        "mlWindow": 10, "shWindow": 10,
                        "ukfAlpha": {alpha}, "ukfBeta": 2, "ukfKappa": 0}},
            "modelErrors": {{"gravity": 0, "damping": 0, "torque": 0,
                             "initialAngle": {ANGLE_ERROR}, "initialVelocity": 0}}}}"#
    );
    Scenario::from_json(&text).expect("a valid pendulum scenario")
}

fn simulations(sc: &Scenario) -> ThreeSimulations {
    let setup = Setup::new(sc).expect("assembles");
    ThreeSimulations::new(setup, 1, OpenLoop::Skip, &mut NativeClock::default()).expect("simulates")
}

/// `[theta; omega]` of an observer's estimate.
fn estimate(obs: &Observer) -> Vector2<f64> {
    let s = obs.state();
    let nd = s.q.len() - 1;
    Vector2::new(s.q[nd], s.qd[nd])
}

/// `|a - b| / max(|b|, 1)`, the worst over the entries.
fn deviation(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (0..2)
        .map(|i| (a[i] - b[i]).abs() / b[i].abs().max(1.0))
        .fold(0.0, f64::max)
}

/// `|a - b| / |b|` over the variances.
fn variance_deviation(obs: &Observer, p: &Matrix2<f64>) -> f64 {
    let mut d = [0.0; 2];
    obs.covariance_diagonal(&mut d);
    (0..2)
        .map(|i| (d[i] - p[(i, i)]).abs() / p[(i, i)].abs())
        .fold(0.0, f64::max)
}

/// Van Loan's discretization of a white acceleration of intensity sigma2.
fn van_loan(sigma2: f64) -> Matrix2<f64> {
    sigma2 * Matrix2::new(DT.powi(3) / 3.0, DT.powi(2) / 2.0, DT.powi(2) / 2.0, DT)
}

/// One trapezoidal step of the pendulum from `x` (its acceleration
/// `f(x)`): `z1 = z + dt zd + dt^2/4 (zdd + zdd1)`, `zd1 = zd + dt/2 (zdd +
/// zdd1)`, `zdd1 = f(z1, zd1)`, solved for `zdd1` by Newton's method.
fn trapezoidal(x: &Vector2<f64>) -> Vector2<f64> {
    let (z, zd) = (x[0], x[1]);
    let zdd = f(z, zd);
    let h2 = DT * DT / 4.0;
    let at = |a: f64| (z + DT * zd + h2 * (zdd + a), zd + DT / 2.0 * (zdd + a));
    let mut a = zdd;
    for _ in 0..50 {
        let (z1, zd1) = at(a);
        let r = a - f(z1, zd1);
        let slope = 1.0 - h2 * f_theta(z1) - DT / 2.0 * f_omega();
        let step = r / slope;
        a -= step;
        if step.abs() <= 1e-17 * (1.0 + a.abs()) {
            break;
        }
    }
    let (z1, zd1) = at(a);
    Vector2::new(z1, zd1)
}

/// The Joseph form of a scalar reading's update.
fn joseph(p: &Matrix2<f64>, k: &Vector2<f64>, h: &RowVector2<f64>, r: f64) -> Matrix2<f64> {
    let ikh = Matrix2::identity() - k * h;
    ikh * p * ikh.transpose() + k * r * k.transpose()
}

/// How closely the model's accelerations can equal `f`: the position
/// problem stops at `|Phi| < 1e-12 scale^2` (kinematics.rs `assemble`) and
/// `R` is taken at its last factored iterate, so a completion from a start
/// 4 rad away (the first state below) is off by 1.05e-11 relative, the
/// others by at most 3.3e-12. Not 1e-12: the model's own floor, not an
/// error of `f` (which would show at every state, at O(1)).
const EQUATION_TOLERANCE: f64 = 2e-11;

/// The model's accelerations and `A`, `B` at many states equal the
/// pendulum's `f`, `f_theta`, `f_omega` (to `EQUATION_TOLERANCE`).
#[test]
fn pendulum_is_the_models_equation() {
    let sims = simulations(&scenario(Sensor::Encoder, 1.0, 1.0));
    let l = sims.setup.model.clone();
    assert_eq!((l.n(), l.g()), (3, 1), "one moving point, one DOF");
    let nd = l.n_dependent();
    let mut at = LinkageAt::new(l, sims.setup.model_sensors.clone());
    let mut s = sims.model_initial.clone();
    let (mut a, mut b) = (DMatrix::zeros(1, 1), DMatrix::zeros(1, 1));
    let mut worst = 0.0_f64;
    for i in 0..60 {
        let theta = -3.0 + 0.1 * i as f64;
        let omega = -4.0 + 0.15 * i as f64;
        at.complete(&[theta], &[omega], &mut s).expect("completes");
        at.jacobians(&s, &mut a, &mut b).expect("jacobians");
        for (got, want) in [
            (s.qdd[nd], f(theta, omega)),
            (a[(0, 0)], f_theta(theta)),
            (b[(0, 0)], f_omega()),
        ] {
            let d = (got - want).abs() / want.abs().max(1.0);
            assert!(
                d <= EQUATION_TOLERANCE,
                "theta {theta}, omega {omega}: model {got}, pendulum {want} ({d:.1e})"
            );
            worst = worst.max(d);
        }
    }
    println!("pendulum equation: worst relative deviation {worst:.2e}");
}

/// The initial estimate of every observer: the model's initial state.
fn initial(sims: &ThreeSimulations) -> Vector2<f64> {
    let s = &sims.model_initial;
    let nd = s.q.len() - 1;
    let x = Vector2::new(s.q[nd], s.qd[nd]);
    assert!((x[0] - THETA0 - ANGLE_ERROR).abs() < 1e-15 && x[1] == 0.0);
    x
}

/// DEKF against the textbook discrete EKF: forward Euler, `F = [1, dt; dt
/// f_theta, 1 + dt f_omega]` at the corrected state, Van Loan `Q`, `R =
/// std^2`, Joseph form; 2,000 steps, 1e-12.
#[test]
fn dekf_is_the_textbook_discrete_ekf() {
    for sensor in Sensor::BOTH {
        let sims = simulations(&scenario(sensor, STEPS as f64 * DT, 1.0));
        let mut obs = sims
            .observer(Method::from_name("DEKF").unwrap())
            .expect("DEKF");
        let std = sims.setup.model_sensors.stds[0];
        let (q, r, h) = (van_loan(PLANT_NOISE), std * std, sensor.jacobian());
        let mut x = initial(&sims);
        let mut p = Matrix2::identity() * P0;
        let (mut worst, mut worst_p) = (0.0_f64, 0.0_f64);
        for k in 1..=STEPS {
            let o = sims.reading(k).expect("a reading every step");
            let f_mat = Matrix2::new(1.0, DT, DT * f_theta(x[0]), 1.0 + DT * f_omega());
            let prior = Vector2::new(x[0] + DT * x[1], x[1] + DT * f(x[0], x[1]));
            let p_prior = f_mat * p * f_mat.transpose() + q;
            let s = (h * p_prior * h.transpose())[0] + r;
            let gain = p_prior * h.transpose() / s;
            x = prior + gain * (o[0] - sensor.h(&prior));
            p = joseph(&p_prior, &gain, &h, r);
            obs.step(Some(o), "DEKF").expect("steps");
            let d = deviation(&estimate(&obs), &x);
            let dp = variance_deviation(&obs, &p);
            assert!(
                d <= 1e-12 && dp <= P_TOLERANCE,
                "{sensor:?} step {k}: DEKF {:?} vs {x:?} ({d:.2e}), P {dp:.2e}",
                estimate(&obs)
            );
            worst = worst.max(d);
            worst_p = worst_p.max(dp);
        }
        println!("DEKF {sensor:?}: worst {worst:.2e} (state), {worst_p:.2e} (P diagonal)");
    }
}

/// errorEKF_CF and errorEKF_EJ against the textbook error-state EKF: the
/// nominal state by the core's trapezoidal rule, `F_CF = [1, dt; 0, 1]`,
/// `F_EJ = I + dt [0, 1; f_theta, f_omega]` at the corrected state, Van
/// Loan `Q`, `H` constant, Joseph form, the correction added to the
/// nominal state; 2,000 steps, 1e-12.
#[test]
fn force_free_error_state_ekfs_are_the_textbook_error_state_ekf() {
    for (name, exact) in [("errorEKF_CF", false), ("errorEKF_EJ", true)] {
        for sensor in Sensor::BOTH {
            let sims = simulations(&scenario(sensor, STEPS as f64 * DT, 1.0));
            let mut obs = sims
                .observer(Method::from_name(name).unwrap())
                .expect("observer");
            let std = sims.setup.model_sensors.stds[0];
            let (q, r, h) = (van_loan(PLANT_NOISE), std * std, sensor.jacobian());
            let mut x = initial(&sims);
            let mut p = Matrix2::identity() * P0;
            let (mut worst, mut worst_p) = (0.0_f64, 0.0_f64);
            for k in 1..=STEPS {
                let o = sims.reading(k).expect("a reading every step");
                let f_mat = if exact {
                    Matrix2::new(1.0, DT, DT * f_theta(x[0]), 1.0 + DT * f_omega())
                } else {
                    Matrix2::new(1.0, DT, 0.0, 1.0)
                };
                let nominal = trapezoidal(&x);
                let p_prior = f_mat * p * f_mat.transpose() + q;
                let s = (h * p_prior * h.transpose())[0] + r;
                let gain = p_prior * h.transpose() / s;
                let dx = gain * (o[0] - sensor.h(&nominal));
                x = nominal + dx;
                p = joseph(&p_prior, &gain, &h, r);
                obs.step(Some(o), name).expect("steps");
                let d = deviation(&estimate(&obs), &x);
                let dp = variance_deviation(&obs, &p);
                assert!(
                    d <= 1e-12 && dp <= P_TOLERANCE,
                    "{name} {sensor:?} step {k}: {:?} vs {x:?} ({d:.2e}), P {dp:.2e}",
                    estimate(&obs)
                );
                worst = worst.max(d);
                worst_p = worst_p.max(dp);
            }
            println!("{name} {sensor:?}: worst {worst:.2e} (state), {worst_p:.2e} (P diagonal)");
        }
    }
}

/// The lower Cholesky factor of a 2 x 2 symmetric positive definite matrix.
fn cholesky(a: &Matrix2<f64>) -> Matrix2<f64> {
    let l00 = a[(0, 0)].sqrt();
    let l10 = a[(1, 0)] / l00;
    let l11 = (a[(1, 1)] - l10 * l10).sqrt();
    assert!(l11.is_finite() && l11 > 0.0, "P positive definite");
    Matrix2::new(l00, 0.0, l10, l11)
}

/// The textbook scaled UKF on the pendulum, one step: sigma points
/// `x +- columns of chol((L + lambda) P)`, each propagated by the same
/// trapezoidal step, the weighted sums, the readings of the propagated
/// points (not redrawn), `K = Pxy / Pyy`, `P+ = P- - K Pyy K^T`.
///
/// As in `src/filter/unscented.rs`, and so not quite the textbook: the
/// propagated points do not carry the plant noise `Q` added to `P-`, so its
/// share is added to `Pyy` and `Pxy` through the points' statistical
/// linearization of the readings, `G = P0^-1 Pxy0` with `P0 = P- - Q`:
/// `Pxy = Pxy0 + Q G`, `Pyy = Pyy0 + G^T Q G + R`.
///
/// The sums are the textbook's `sum W_i (X_i - x-)(...)^T`, with each
/// `X_i - x-` formed as `(X_i - X_0) - (x- - X_0)` and `x- = X_0 + sum Wm_i
/// (X_i - X_0)` (`sum Wm_i = 1`): algebraically the same, but at alpha =
/// 1e-3 (`Wm_0 ~ -1e6`) the plain `sum Wm_i X_i` loses six digits of x.
struct TextbookUkf {
    x: Vector2<f64>,
    p: Matrix2<f64>,
    q: Matrix2<f64>,
    r: f64,
    spread: f64,
    wm: [f64; 5],
    wc: [f64; 5],
}

impl TextbookUkf {
    fn new(x: Vector2<f64>, r: f64, alpha: f64) -> Self {
        let (n, beta, kappa) = (2.0, 2.0, 0.0);
        let spread = alpha * alpha * (n + kappa);
        let lambda = spread - n;
        let w = 1.0 / (2.0 * spread);
        let wm0 = lambda / spread;
        let wc0 = wm0 + 1.0 - alpha * alpha + beta;
        Self {
            x,
            p: Matrix2::identity() * P0,
            q: van_loan(PLANT_NOISE),
            r,
            spread,
            wm: [wm0, w, w, w, w],
            wc: [wc0, w, w, w, w],
        }
    }

    fn step(&mut self, sensor: Sensor, y: f64) {
        let s = cholesky(&(self.spread * self.p));
        let drawn = [
            self.x,
            self.x + s.column(0),
            self.x + s.column(1),
            self.x - s.column(0),
            self.x - s.column(1),
        ];
        let points: Vec<Vector2<f64>> = drawn.iter().map(trapezoidal).collect();
        let readings: Vec<f64> = points.iter().map(|p| sensor.h(p)).collect();
        let e: Vec<Vector2<f64>> = points.iter().map(|p| p - points[0]).collect();
        let d: Vec<f64> = readings.iter().map(|v| v - readings[0]).collect();
        let mean_e: Vector2<f64> = (0..5).map(|i| self.wm[i] * e[i]).sum();
        let mean_d: f64 = (0..5).map(|i| self.wm[i] * d[i]).sum();
        let prior = points[0] + mean_e;
        let y_mean = readings[0] + mean_d;
        let mut p0 = Matrix2::zeros();
        let mut pxy0 = Vector2::zeros();
        let mut pyy0 = 0.0;
        for i in 0..5 {
            let (dx, dy) = (e[i] - mean_e, d[i] - mean_d);
            p0 += self.wc[i] * dx * dx.transpose();
            pxy0 += self.wc[i] * dx * dy;
            pyy0 += self.wc[i] * dy * dy;
        }
        let p_prior = p0 + self.q;
        let g = p0.try_inverse().expect("P0 invertible") * pxy0;
        let pxy = pxy0 + self.q * g;
        let pyy = pyy0 + (g.transpose() * self.q * g)[0] + self.r;
        let gain = pxy / pyy;
        self.x = prior + gain * (y - y_mean);
        self.p = p_prior - gain * pyy * gain.transpose();
    }
}

/// UKF against the textbook UKF (above) on the pendulum, beta = 2, kappa =
/// 0, 2,000 steps: alpha = 1 and 1e-1 to 1e-9 in the estimate, 1e-6 in the
/// variances; alpha = 1e-3 to 5e-7 and 1e-3.
///
/// Not 1e-9 at alpha = 1e-3: there the filter amplifies its own round-off.
/// The points are `alpha sqrt(2 P)` apart (~1e-6 in omega with a
/// gyroscope) and the model completes each (position and velocity
/// problems) only to ~1e-12 (`EQUATION_TOLERANCE`); the covariances are
/// their squared deviations divided by the spread (`Wc ~ 1/alpha^2`), and
/// `P+ = P- - K Pyy K^T` cancels `P-/P+ ~ 2,500` with a gyroscope. The same
/// happens between the filter and itself: propagating every point by the
/// core's own step (one `LinkageAt` per point, completed as
/// `observers/ukf.rs` does) instead of `trapezoidal` left the deviations
/// where they are (gyroscope: 1.07e-7 in the state, 1.45e-4 in P, a
/// transient at step 35 that decays to 1e-9 by step 200; encoder: 2.8e-8
/// against 3.9e-8), and the textbook against itself with `theta0` moved by
/// 1e-15 differs by 2e-8. The deviation grows as 1/alpha^2: 6e-14 at
/// alpha = 1, 2.2e-11 at 1e-1, 1.1e-9 at 1e-2 (measured once, not run).
#[test]
fn ukf_is_the_textbook_ukf() {
    for (alpha, tol, p_tol) in [(1.0, 1e-9, 1e-6), (1e-1, 1e-9, 1e-6), (1e-3, 5e-7, 1e-3)] {
        for sensor in Sensor::BOTH {
            let sims = simulations(&scenario(sensor, STEPS as f64 * DT, alpha));
            let mut obs = sims
                .observer(Method::from_name("UKF").unwrap())
                .expect("UKF");
            let std = sims.setup.model_sensors.stds[0];
            let mut ukf = TextbookUkf::new(initial(&sims), std * std, alpha);
            let (mut worst, mut worst_p) = (0.0_f64, 0.0_f64);
            for k in 1..=STEPS {
                let o = sims.reading(k).expect("a reading every step");
                ukf.step(sensor, o[0]);
                obs.step(Some(o), "UKF").expect("steps");
                let d = deviation(&estimate(&obs), &ukf.x);
                let dp = variance_deviation(&obs, &ukf.p);
                assert!(
                    d <= tol && dp <= p_tol,
                    "alpha {alpha} {sensor:?} step {k}: UKF {:?} vs {:?} ({d:.2e}), P {dp:.2e}",
                    estimate(&obs),
                    ukf.x
                );
                worst = worst.max(d);
                worst_p = worst_p.max(dp);
            }
            println!(
                "UKF alpha {alpha} {sensor:?}: worst {worst:.2e} (state), {worst_p:.2e} (P diagonal)"
            );
        }
    }
}

/// UKF with alpha = 1e-3 on the default scenario (four-bar, encoder) for
/// 180 s: every step succeeds, the estimate stays finite, and the
/// covariance's diagonal stays positive and finite. The public API gives
/// only the diagonal (`Observer::covariance_diagonal`); the filter itself
/// checks the rest of P at every step (it factors `(L + lambda) P` by
/// Cholesky for the next draw, an `Err` if P is not positive definite, and
/// stores P symmetrized), so a step that succeeds has a symmetric positive
/// definite P.
#[test]
fn ukf_with_small_alpha_keeps_p_positive_for_180_s_on_the_four_bar() {
    let sc = Scenario::from_json(r#"{"methods": ["UKF"]}"#).expect("the default scenario");
    assert_eq!(sc.filter.ukf_alpha, 1e-3);
    assert_eq!(sc.duration, 180.0);
    let sims = simulations(&sc);
    let mut obs = sims
        .observer(Method::from_name("UKF").unwrap())
        .expect("UKF");
    let steps = sims.setup.steps;
    assert_eq!(steps, 36_000);
    let mut d = [0.0; 2];
    let (mut smallest, mut largest) = (f64::INFINITY, 0.0_f64);
    for k in 1..=steps {
        obs.step(sims.reading(k), "UKF")
            .unwrap_or_else(|e| panic!("step {k}: {e:?}"));
        obs.covariance_diagonal(&mut d);
        assert!(
            d.iter().all(|v| v.is_finite() && *v > 0.0),
            "step {k}: P diagonal {d:?}"
        );
        let s = obs.state();
        assert!(s.q.iter().chain(&s.qd).all(|v| v.is_finite()), "step {k}");
        smallest = smallest.min(d[0].min(d[1]));
        largest = largest.max(d[0].max(d[1]));
    }
    println!("UKF four-bar 180 s: P diagonal in [{smallest:.3e}, {largest:.3e}]");
}

/// The continuous filter's equations on the pendulum: `g(x, P) = f(x) + P
/// H^T W (y - h(x))`, `Pdot = F P + P F^T + Qc - P H^T W H P` with `W =
/// 1/std^2` (an intensity taken equal to the variance), `Qc = [0, 0; 0,
/// sigma2]`.
fn g_of(sensor: Sensor, x: &Vector2<f64>, p: &Matrix2<f64>, w: f64, y: f64) -> Vector2<f64> {
    let h = sensor.jacobian();
    Vector2::new(x[1], f(x[0], x[1])) + p * h.transpose() * w * (y - sensor.h(x))
}

fn p_dot(sensor: Sensor, x: &Vector2<f64>, p: &Matrix2<f64>, w: f64) -> Matrix2<f64> {
    let h = sensor.jacobian();
    let jac = Matrix2::new(0.0, 1.0, f_theta(x[0]), f_omega());
    let qc = Matrix2::new(0.0, 0.0, 0.0, PLANT_NOISE);
    jac * p + p * jac.transpose() + qc - p * h.transpose() * w * h * p
}

/// The gyroscope's std in the CEKF test: with the default 9.8e-4 rad/s,
/// `dt |F - K H| ~ dt P0 / std^2 ~ 52`, and the fixed-point iteration of
/// `P1` (CEKF_TR's, and the one here) diverges; see the report in
/// docs/MUTATIONS.md.
const CEKF_GYRO_STD: f64 = 0.05;

/// CEKF_TR and CEKF, one step from the observer's initial state, equal
/// the trapezoidal solution of the continuous filter's equations
/// (src/filter/continuous/), solved here by fixed-point iteration to
/// round-off; 1e-9 in the state (the observer's Newton tolerance), 1e-10 in the variances.
///
/// ```text
/// CEKF:    P1 = P0 + dt Pdot(x0, P0),          g1 = g(x1, P0)
/// CEKF_TR: P1 = P0 + dt/2 (Pdot0 + Pdot(x1, P1)), g1 = g(x1, P1)
/// x1 = x0 + dt/2 (g(x0, P0) + g1)
/// ```
#[test]
fn cekf_steps_are_the_trapezoidal_solution_of_the_continuous_filter() {
    for (name, trapezoidal_p) in [("CEKF_TR", true), ("CEKF", false)] {
        for sensor in Sensor::BOTH {
            let std = (sensor == Sensor::Gyroscope).then_some(CEKF_GYRO_STD);
            let sims = simulations(&scenario_with(sensor, 1.0, 1.0, std));
            let mut obs = sims
                .observer(Method::from_name(name).unwrap())
                .expect("observer");
            let std = sims.setup.model_sensors.stds[0];
            let w = 1.0 / (std * std);
            let y = sims.reading(1).expect("a reading")[0];
            let x0 = initial(&sims);
            let p0 = Matrix2::identity() * P0;
            let g0 = g_of(sensor, &x0, &p0, w, y);
            let pdot0 = p_dot(sensor, &x0, &p0, w);
            let (mut x1, mut p1) = (x0 + DT * g0, p0 + DT * pdot0);
            for _ in 0..200 {
                if trapezoidal_p {
                    p1 = p0 + DT / 2.0 * (pdot0 + p_dot(sensor, &x1, &p1, w));
                }
                let g1 = g_of(sensor, &x1, &if trapezoidal_p { p1 } else { p0 }, w, y);
                x1 = x0 + DT / 2.0 * (g0 + g1);
            }
            obs.step(Some(&[y]), name).expect("steps");
            let d = deviation(&estimate(&obs), &x1);
            let dp = variance_deviation(&obs, &p1);
            println!("{name} {sensor:?}: one step, {d:.2e} (state), {dp:.2e} (P diagonal)");
            // The observer's Newton stops at a relative residual of 1e-10
            // (observers/cekf.rs, NEWTON_TOLERANCE): a step agrees to about
            // that.
            assert!(
                d <= 1e-9 && dp <= P_TOLERANCE,
                "{name} {sensor:?}: {:?} vs {x1:?} ({d:.2e}), P {dp:.2e}",
                estimate(&obs)
            );
            // The step moved the estimate: the comparison is not vacuous.
            assert!(deviation(&x1, &x0) > 1e-6);
        }
    }
}
