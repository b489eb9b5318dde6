//! The continuous-time EKF (src/filter/continuous/) against references
//! written here independently with plain nalgebra:
//!
//! - the continuous algebraic Riccati equation, solved twice (the matrix sign
//!   function of the Hamiltonian matrix, and Newton-Kleinman with Lyapunov
//!   equations by Kronecker vectorization): the steady state of `P`;
//! - the Riccati equation's exact solution `P(T) = Y X^-1`, `[X; Y]` from the
//!   matrix exponential of the Hamiltonian: the order of each rule in `P`;
//! - RK4 on the joint ODE of `(x, P)` at a fine step: the order in the state;
//! - the open-loop trapezoid and the Lyapunov equation of `P` for
//!   `step(None)`;
//! - a model without the sensor for a NaN reading;
//! - a counting allocator: nothing allocated per step;
//! - CEKF's reading intensity per sensor kind (`filter.readingTime`):
//!   against the same observer given each sensor's std already scaled by
//!   `sqrt(tau)`, and the paper's sensor sets run to the end with the
//!   presets' choices where `Rc = Rv` fails.

use mbkf::filter::{ContinuousFilter, ContinuousModel, CovarianceRule};
use nalgebra::{DMatrix, DVector};

use CovarianceRule::{Euler, Trapezoidal};

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

// ---------------------------------------------------------------- models

/// `x_dot = A x`, `y = C x`.
#[derive(Debug, Clone)]
struct Linear {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    std: Vec<f64>,
}

impl ContinuousModel for Linear {
    fn state_len(&self) -> usize {
        self.a.nrows()
    }
    fn reading_len(&self) -> usize {
        self.c.nrows()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn derivative(
        &mut self,
        x: &[f64],
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = (0..x.len()).map(|j| self.a[(i, j)] * x[j]).sum();
        }
        jac.copy_from(&self.a);
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = (0..x.len()).map(|j| self.c[(i, j)] * x[j]).sum();
        }
        h.copy_from(&self.c);
        Ok(())
    }
}

/// A damped oscillator, one position reading.
fn oscillator() -> (Linear, DMatrix<f64>, DMatrix<f64>) {
    let model = Linear {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.4]),
        c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        std: vec![0.3],
    };
    let qc = DMatrix::from_row_slice(2, 2, &[0.02, 0.01, 0.01, 0.5]);
    let p0 = DMatrix::from_row_slice(2, 2, &[1.0, 0.2, 0.2, 2.0]);
    (model, qc, p0)
}

/// Two coupled damped oscillators (4 states), a position and a velocity
/// read, a full plant-noise intensity `L L^T`.
fn coupled() -> (Linear, DMatrix<f64>, DMatrix<f64>) {
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -3.0, 1.0, -0.2, 0.05,
        1.0, -2.0, 0.0, -0.3,
    ]);
    #[rustfmt::skip]
    let c = DMatrix::from_row_slice(2, 4, &[
        1.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
    ]);
    #[rustfmt::skip]
    let l = DMatrix::from_row_slice(4, 4, &[
        0.1, 0.0, 0.0, 0.0,
        0.05, 0.2, 0.0, 0.0,
        -0.1, 0.1, 0.6, 0.0,
        0.2, -0.05, 0.3, 0.4,
    ]);
    let qc = &l * l.transpose();
    let p0 = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.5, 2.0, 1.5]));
    let model = Linear {
        a,
        c,
        std: vec![0.3, 0.5],
    };
    (model, qc, p0)
}

/// A pendulum `theta_dd = -a sin(theta) - c theta_d`, state
/// `[theta, theta_d]`; sensors chosen from `sin(theta)` (0) and `theta_d` (1).
#[derive(Debug, Clone)]
struct Pendulum {
    sensors: Vec<usize>,
    std: Vec<f64>,
}

const PA: f64 = 4.0;
const PC: f64 = 0.3;
const PSTD: [f64; 2] = [0.3, 0.5];

impl Pendulum {
    fn new(sensors: &[usize]) -> Self {
        Self {
            sensors: sensors.to_vec(),
            std: sensors.iter().map(|&s| PSTD[s]).collect(),
        }
    }
}

fn pendulum_f(x: &[f64]) -> [f64; 2] {
    [x[1], -PA * x[0].sin() - PC * x[1]]
}

fn pendulum_jac(x: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -PA * x[0].cos(), -PC])
}

/// `h` of sensor `s` and its row of `H`.
fn pendulum_h(s: usize, x: &[f64]) -> (f64, [f64; 2]) {
    match s {
        0 => (x[0].sin(), [x[0].cos(), 0.0]),
        _ => (x[1], [0.0, 1.0]),
    }
}

impl ContinuousModel for Pendulum {
    fn state_len(&self) -> usize {
        2
    }
    fn reading_len(&self) -> usize {
        self.sensors.len()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn derivative(
        &mut self,
        x: &[f64],
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        f.copy_from_slice(&pendulum_f(x));
        jac[(0, 0)] = 0.0;
        jac[(0, 1)] = 1.0;
        jac[(1, 0)] = -PA * x[0].cos();
        jac[(1, 1)] = -PC;
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        for (i, &s) in self.sensors.iter().enumerate() {
            let (v, row) = pendulum_h(s, x);
            y[i] = v;
            h[(i, 0)] = row[0];
            h[(i, 1)] = row[1];
        }
        Ok(())
    }
}

fn pendulum_qc() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[0.01, 0.005, 0.005, 0.2])
}

fn pendulum_p0() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[0.5, 0.1, 0.1, 0.8])
}

const PX0: [f64; 2] = [0.3, 0.0];

/// A smooth reading signal for the pendulum's two sensors.
fn smooth_reading(t: f64) -> [f64; 2] {
    [(0.8 * (2.0 * t).cos()).sin(), -1.6 * (2.0 * t).sin()]
}

fn pendulum_filter(sensors: &[usize], dt: f64, rule: CovarianceRule) -> ContinuousFilter<Pendulum> {
    ContinuousFilter::new(
        Pendulum::new(sensors),
        PX0.to_vec(),
        pendulum_p0(),
        pendulum_qc(),
        dt,
        rule,
    )
    .unwrap()
}

// ------------------------------------------------------------ references

/// `A X + X A^T = C` by Kronecker vectorization:
/// `(I (x) A + A (x) I) vec X = vec C`.
fn lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let i = DMatrix::<f64>::identity(n, n);
    let k = i.kronecker(a) + a.kronecker(&i);
    let v = k
        .lu()
        .solve(&DVector::from_column_slice(c.as_slice()))
        .expect("the Lyapunov operator is singular");
    DMatrix::from_column_slice(n, n, v.as_slice())
}

/// The filter's CARE `A P + P A^T + Q - P G P = 0` by Newton-Kleinman from
/// `P = 0` (`A` stable): `(A - P_k G) P + P (A - P_k G)^T = -(Q + P_k G P_k)`.
fn care_kleinman(a: &DMatrix<f64>, q: &DMatrix<f64>, g: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut p = DMatrix::zeros(n, n);
    for _ in 0..100 {
        let ak = a - &p * g;
        let next = lyapunov(&ak, &(-(q + &p * g * &p)));
        let done = (&next - &p).amax() <= 1e-15 * next.amax();
        p = next;
        if done {
            break;
        }
    }
    p
}

/// The same CARE by the matrix sign function of the Hamiltonian
/// `Z = [A^T, -G; -Q, -A]`: `(sign(Z) + I) [I; P] = 0` on its stable
/// invariant subspace, solved for `P` by least squares.
fn care_sign(a: &DMatrix<f64>, q: &DMatrix<f64>, g: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(&a.transpose());
    z.view_mut((0, n), (n, n)).copy_from(&(-g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a));
    for _ in 0..200 {
        let inv = z
            .clone()
            .try_inverse()
            .expect("the Hamiltonian is singular");
        let next = (&z + inv) * 0.5;
        let done = (&next - &z).amax() <= 1e-14 * next.amax();
        z = next;
        if done {
            break;
        }
    }
    let id = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + &id));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + &id)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    let p = lhs.svd(true, true).solve(&rhs, 1e-14).unwrap();
    (&p + p.transpose()) * 0.5
}

fn riccati_residual(a: &DMatrix<f64>, q: &DMatrix<f64>, g: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    (a * p + p * a.transpose() + q - p * g * p).amax()
}

/// `G = C^T Rc^-1 C`.
fn information(m: &Linear) -> DMatrix<f64> {
    let w = DMatrix::from_diagonal(&DVector::from_iterator(
        m.std.len(),
        m.std.iter().map(|s| 1.0 / (s * s)),
    ));
    m.c.transpose() * w * &m.c
}

/// The Riccati equation's solution at `t`: `P = Y X^-1` with
/// `[X; Y] = exp(t [-A^T, G; Q, A]) [I; P0]`.
fn riccati_exact(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    g: &DMatrix<f64>,
    p0: &DMatrix<f64>,
    t: f64,
) -> DMatrix<f64> {
    let n = a.nrows();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&(-a.transpose()));
    h.view_mut((0, n), (n, n)).copy_from(g);
    h.view_mut((n, 0), (n, n)).copy_from(q);
    h.view_mut((n, n), (n, n)).copy_from(a);
    let e = (h * t).exp();
    let mut start = DMatrix::zeros(2 * n, n);
    start
        .view_mut((0, 0), (n, n))
        .copy_from(&DMatrix::<f64>::identity(n, n));
    start.view_mut((n, 0), (n, n)).copy_from(p0);
    let xy = e * start;
    let x = xy.view((0, 0), (n, n)).clone_owned();
    let y = xy.view((n, 0), (n, n)).clone_owned();
    y * x.try_inverse().unwrap()
}

/// The pendulum filter's joint ODE: `(x_dot, P_dot)` with reading `y` of
/// the sensors `sensors`.
fn pendulum_rates(
    x: &[f64],
    p: &DMatrix<f64>,
    y: &[f64],
    sensors: &[usize],
) -> (DVector<f64>, DMatrix<f64>) {
    let f = pendulum_f(x);
    let jac = pendulum_jac(x);
    let m = sensors.len();
    let mut h = DMatrix::zeros(m, 2);
    let mut dy = DVector::zeros(m);
    let mut w = DMatrix::zeros(m, m);
    for (i, &s) in sensors.iter().enumerate() {
        let (v, row) = pendulum_h(s, x);
        h[(i, 0)] = row[0];
        h[(i, 1)] = row[1];
        dy[i] = y[i] - v;
        w[(i, i)] = 1.0 / (PSTD[s] * PSTD[s]);
    }
    let k = p * h.transpose() * &w;
    let xd = DVector::from_column_slice(&f) + &k * dy;
    let pd = &jac * p + p * jac.transpose() + pendulum_qc() - &k * &h * p;
    (xd, pd)
}

/// RK4 on the pendulum filter's joint ODE over `[0, t_end]` in `steps`
/// steps, the reading of a stage at time `t` of the step with midpoint
/// `mid` given by `reading(t, mid)`.
fn pendulum_rk4(
    t_end: f64,
    steps: usize,
    reading: impl Fn(f64, f64) -> [f64; 2],
) -> (DVector<f64>, DMatrix<f64>) {
    let sensors = [0, 1];
    let h = t_end / steps as f64;
    let mut x = DVector::from_column_slice(&PX0);
    let mut p = pendulum_p0();
    for k in 0..steps {
        let t = k as f64 * h;
        let rates = |x: &DVector<f64>, p: &DMatrix<f64>, t: f64| {
            pendulum_rates(
                x.as_slice(),
                p,
                &reading(t, k as f64 * h + h / 2.0),
                &sensors,
            )
        };
        let (k1x, k1p) = rates(&x, &p, t);
        let (k2x, k2p) = rates(
            &(&x + &k1x * (h / 2.0)),
            &(&p + &k1p * (h / 2.0)),
            t + h / 2.0,
        );
        let (k3x, k3p) = rates(
            &(&x + &k2x * (h / 2.0)),
            &(&p + &k2p * (h / 2.0)),
            t + h / 2.0,
        );
        let (k4x, k4p) = rates(&(&x + &k3x * h), &(&p + &k3p * h), t + h);
        x += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
        p += (k1p + k2p * 2.0 + k3p * 2.0 + k4p) * (h / 6.0);
    }
    (x, p)
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

// ----------------------------------------------------------------- tests

/// The two CARE solutions agree and solve the equation: the reference is
/// sound before anything is compared with it.
#[test]
fn the_two_care_references_agree() {
    for (model, qc, _) in [oscillator(), coupled()] {
        let g = information(&model);
        let (pk, ps) = (
            care_kleinman(&model.a, &qc, &g),
            care_sign(&model.a, &qc, &g),
        );
        assert!(rel(&pk, &ps) < 1e-10, "{pk} vs {ps}");
        assert!(riccati_residual(&model.a, &qc, &g, &pk) < 1e-11 * pk.amax() * g.amax());
        // Stabilizing: A - P G has eigenvalues in the left half-plane.
        let cl = &model.a - &pk * &g;
        assert!(cl.complex_eigenvalues().iter().all(|e| e.re < 0.0));
    }
}

/// With a reading every step on an LTI system, P converges to the CARE's
/// stabilizing solution, for both rules. Both rules' fixed points are
/// exactly the equilibria of the Riccati ODE (`P1 = P0` iff `Pdot = 0`,
/// `F` and `H` not depending on `x`), so the tolerance does not scale with
/// `dt`: 1e-9 relative after 60 s, what is left of the transient and the
/// round-off of 1e4-6e4 steps.
#[test]
fn covariance_converges_to_the_care_solution() {
    for (name, (model, qc, p0)) in [("oscillator", oscillator()), ("coupled", coupled())] {
        let g = information(&model);
        let care = care_kleinman(&model.a, &qc, &g);
        let (n, m) = (model.a.nrows(), model.c.nrows());
        for rule in [Euler, Trapezoidal] {
            for dt in [1e-2, 1e-3] {
                let mut f = ContinuousFilter::new(
                    model.clone(),
                    vec![0.1; n],
                    p0.clone(),
                    qc.clone(),
                    dt,
                    rule,
                )
                .unwrap();
                let steps = (60.0 / dt) as usize;
                for k in 0..steps {
                    let y: Vec<f64> = (0..m).map(|i| (0.01 * (k + i) as f64).sin()).collect();
                    f.step(Some(&y)).unwrap();
                }
                // Symmetrized exactly after every step.
                assert_eq!(f.covariance(), &f.covariance().transpose());
                let e = rel(f.covariance(), &care);
                assert!(e < 1e-9, "{name} {rule:?} dt {dt}: relative error {e:e}");
            }
        }
    }
}

/// P(T) at T = 1 s (a transient) against the exact Riccati solution: the
/// Euler rule is first order (error ratio ~2 per halving of dt), the
/// trapezoidal rule second order (~4), and Trapezoidal at dt = 1e-3 is
/// within 1e-5 relative.
#[test]
fn covariance_follows_the_riccati_solution_at_each_rules_order() {
    for (name, (model, qc, p0)) in [("oscillator", oscillator()), ("coupled", coupled())] {
        let g = information(&model);
        let exact = riccati_exact(&model.a, &qc, &g, &p0, 1.0);
        let (n, m) = (model.a.nrows(), model.c.nrows());
        for (rule, lo, hi) in [(Euler, 1.8, 2.2), (Trapezoidal, 3.6, 4.4)] {
            let mut errors = vec![];
            for dt in [4e-3, 2e-3, 1e-3] {
                let mut f = ContinuousFilter::new(
                    model.clone(),
                    vec![0.0; n],
                    p0.clone(),
                    qc.clone(),
                    dt,
                    rule,
                )
                .unwrap();
                let steps = (1.0 / dt).round() as usize;
                for _ in 0..steps {
                    f.step(Some(&vec![0.5; m])).unwrap();
                }
                errors.push(rel(f.covariance(), &exact));
            }
            let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
            println!("{name} {rule:?}: P errors {errors:?}, ratios {ratios:.3?}");
            for r in ratios {
                assert!(r > lo && r < hi, "{name} {rule:?}: ratios {ratios:?}");
            }
            if rule == Trapezoidal {
                assert!(errors[2] < 1e-5, "{name}: {errors:?}");
            }
        }
    }
}

/// The coarse step of the order studies, and their span.
const DT0: f64 = 0.02;
const SPAN: f64 = 1.0;

/// The pendulum filter over `SPAN` at `DT0 / refine`, readings from
/// `reading(k)` for its step `k` (1-based: the step ending at `k dt`).
fn run_pendulum(
    rule: CovarianceRule,
    refine: usize,
    reading: impl Fn(usize, f64) -> [f64; 2],
) -> ContinuousFilter<Pendulum> {
    let dt = DT0 / refine as f64;
    let mut f = pendulum_filter(&[0, 1], dt, rule);
    let steps = (SPAN / DT0).round() as usize * refine;
    for k in 1..=steps {
        f.step(Some(&reading(k, dt))).unwrap();
    }
    f
}

fn state_error(f: &ContinuousFilter<Pendulum>, x: &DVector<f64>) -> f64 {
    (DVector::from_column_slice(f.state()) - x).amax()
}

/// The readings held constant over each coarse step (the value of its end,
/// as the filter holds a reading), so the held reading is the same signal at
/// every dt and the integrator's own order shows: against RK4 on the joint
/// `(x, P)` ODE (200 steps per coarse step), the state's error ratios per
/// halving of dt are ~4 for Trapezoidal and ~2 for Euler (P0 in the gain
/// and P first order), and P's the same.
#[test]
fn state_converges_at_the_integrators_order() {
    // The value of the coarse step that the RK4 step (its midpoint) is in.
    let coarse = |_t: f64, mid: f64| smooth_reading((mid / DT0).ceil() * DT0);
    let steps = (SPAN / DT0).round() as usize;
    let (x_ref, p_ref) = pendulum_rk4(SPAN, 200 * steps, coarse);
    for (rule, lo, hi) in [(Euler, 1.8, 2.2), (Trapezoidal, 3.6, 4.4)] {
        let (mut ex, mut ep) = (vec![], vec![]);
        for refine in [1, 2, 4] {
            let f = run_pendulum(rule, refine, |k, _| {
                smooth_reading(k.div_ceil(refine) as f64 * DT0)
            });
            ex.push(state_error(&f, &x_ref));
            ep.push(rel(f.covariance(), &p_ref));
        }
        let rx = [ex[0] / ex[1], ex[1] / ex[2]];
        let rp = [ep[0] / ep[1], ep[1] / ep[2]];
        println!("{rule:?}: x errors {ex:?} ratios {rx:.3?}; P errors {ep:?} ratios {rp:.3?}");
        for r in rx.iter().chain(&rp) {
            assert!(
                *r > lo && *r < hi,
                "{rule:?}: x ratios {rx:?}, P ratios {rp:?}"
            );
        }
    }
}

/// A smoothly varying reading, sampled at each step's end and held over the
/// step, against RK4 with the reading at each stage's time: the hold shifts
/// the reading by about dt/2, so both rules' state errors are first order
/// (ratio ~2 per halving), the trapezoidal rule's smaller than Euler's.
#[test]
fn a_held_smooth_reading_makes_the_state_first_order() {
    let steps = (SPAN / DT0).round() as usize;
    let (x_ref, _) = pendulum_rk4(SPAN, 200 * steps, |t, _| smooth_reading(t));
    let mut finest = vec![];
    for rule in [Euler, Trapezoidal] {
        let mut ex = vec![];
        for refine in [1, 2, 4] {
            let f = run_pendulum(rule, refine, |k, dt| smooth_reading(k as f64 * dt));
            ex.push(state_error(&f, &x_ref));
        }
        let rx = [ex[0] / ex[1], ex[1] / ex[2]];
        println!("{rule:?}, held smooth reading: x errors {ex:?} ratios {rx:.3?}");
        for r in rx {
            assert!(r > 1.7 && r < 2.3, "{rule:?}: ratios {rx:?}");
        }
        finest.push(ex[2]);
    }
    assert!(finest[1] < finest[0], "{finest:?}");
}

/// `(1/2 I - dt/2 F) P1 + P1 (1/2 I - dt/2 F)^T = C`: the trapezoid's `P1`
/// of a Lyapunov equation with `F` at the step's end.
fn lyapunov_trapezoid(f1: &DMatrix<f64>, dt: f64, c: &DMatrix<f64>) -> DMatrix<f64> {
    let n = f1.nrows();
    let l = DMatrix::<f64>::identity(n, n) * 0.5 - f1 * (dt / 2.0);
    lyapunov(&l, c)
}

/// Without readings (after ten steps with readings): the open-loop trapezoid of `f` and the Lyapunov
/// equation `P_dot = F P + P F^T + Qc` (Euler, or trapezoidal solved exactly
/// by Kronecker), on the 4-state LTI system (the trapezoid in closed form,
/// `(I - dt/2 A)^-1 (I + dt/2 A)`) and the pendulum (the trapezoid solved
/// here by fixed-point iteration), 1e-12 relative over 50 steps.
#[test]
fn step_without_a_reading_is_the_open_loop_trapezoid_and_the_lyapunov_equation() {
    let dt = 0.01;
    let (model, qc, p0) = coupled();
    let n = 4;
    let id = DMatrix::<f64>::identity(n, n);
    let a = model.a.clone();
    let phi = (&id - &a * (dt / 2.0)).try_inverse().unwrap() * (&id + &a * (dt / 2.0));
    for rule in [Euler, Trapezoidal] {
        let x0 = vec![0.4, -0.2, 0.1, 0.3];
        let mut f =
            ContinuousFilter::new(model.clone(), x0, p0.clone(), qc.clone(), dt, rule).unwrap();
        // Readings first, so nothing of a correction may linger.
        for _ in 0..10 {
            f.step(Some(&[0.3, -0.1])).unwrap();
        }
        let (mut x, mut p) = (
            DVector::from_column_slice(f.state()),
            f.covariance().clone(),
        );
        for _ in 0..50 {
            f.step(None).unwrap();
            x = &phi * x;
            let pdot = &a * &p + &p * a.transpose() + &qc;
            p = match rule {
                Euler => &p + pdot * dt,
                Trapezoidal => lyapunov_trapezoid(&a, dt, &(&p + (pdot + &qc) * (dt / 2.0))),
            };
        }
        let ex = (DVector::from_column_slice(f.state()) - &x).amax() / x.amax();
        assert!(ex < 1e-12, "{rule:?}: x {ex:e}");
        assert!(
            rel(f.covariance(), &p) < 1e-12,
            "{rule:?}: P {:e}",
            rel(f.covariance(), &p)
        );
        assert!(f.innovation().iter().all(|&v| v == 0.0));
    }
    for rule in [Euler, Trapezoidal] {
        let mut f = pendulum_filter(&[0, 1], dt, rule);
        // The default tolerance (1e-12 relative on the residual) may leave
        // that much per step: tighter, to compare at 1e-12 after 50 steps.
        f.set_newton(1e-14, 50).unwrap();
        for _ in 0..10 {
            f.step(Some(&[0.2, 0.1])).unwrap();
        }
        let (mut x, mut p) = (
            DVector::from_column_slice(f.state()),
            f.covariance().clone(),
        );
        let qc = pendulum_qc();
        for _ in 0..50 {
            f.step(None).unwrap();
            let f0 = DVector::from_column_slice(&pendulum_f(x.as_slice()));
            let mut x1 = &x + &f0 * dt;
            for _ in 0..200 {
                x1 = &x
                    + (&f0 + DVector::from_column_slice(&pendulum_f(x1.as_slice()))) * (dt / 2.0);
            }
            let j0 = pendulum_jac(x.as_slice());
            let pdot = &j0 * &p + &p * j0.transpose() + &qc;
            p = match rule {
                Euler => &p + pdot * dt,
                Trapezoidal => lyapunov_trapezoid(
                    &pendulum_jac(x1.as_slice()),
                    dt,
                    &(&p + (pdot + &qc) * (dt / 2.0)),
                ),
            };
            x = x1;
        }
        let ex = (DVector::from_column_slice(f.state()) - &x).amax() / x.amax();
        assert!(ex < 1e-12, "pendulum {rule:?}: x {ex:e}");
        assert!(
            rel(f.covariance(), &p) < 1e-12,
            "pendulum {rule:?}: P {:e}",
            rel(f.covariance(), &p)
        );
    }
}

/// One step of the joint trapezoid, checked against the equations it
/// solves (computed here): `x1 = x0 + dt/2 (g0 + g1)` with the gain of
/// each rule, and `P1` by each rule, to 1e-12.
#[test]
fn a_step_solves_the_trapezoid_with_each_rules_gain() {
    let dt = 0.02;
    let sensors = [0, 1];
    let y = [0.2, -0.5];
    for rule in [Euler, Trapezoidal] {
        let mut f = pendulum_filter(&sensors, dt, rule);
        for k in 0..5 {
            let (x0, p0) = (f.state().to_vec(), f.covariance().clone());
            f.step(Some(&y)).unwrap();
            let (x1, p1) = (f.state().to_vec(), f.covariance().clone());
            let (g0, pd0) = pendulum_rates(&x0, &p0, &y, &sensors);
            let p_gain = match rule {
                Euler => &p0,
                Trapezoidal => &p1,
            };
            let (g1, pd1) = pendulum_rates(&x1, p_gain, &y, &sensors);
            let r = DVector::from_column_slice(&x1)
                - DVector::from_column_slice(&x0)
                - (g0 + g1) * (dt / 2.0);
            // The filter's tolerance is 1e-12 (1 + max|x1|).
            assert!(r.amax() < 1e-11, "{rule:?} step {k}: residual {r}");
            // Symmetrized exactly.
            assert_eq!(p1, p1.transpose(), "{rule:?} step {k}");
            let expected = match rule {
                Euler => &p0 + pd0 * dt,
                Trapezoidal => &p0 + (pd0 + pd1) * (dt / 2.0),
            };
            assert!(
                rel(&p1, &expected) < 1e-12,
                "{rule:?} step {k}: {p1} vs {expected}"
            );
            // The innovation is y - h(x0), at the step's start.
            let h0 = [x0[0].sin(), x0[1]];
            for i in 0..2 {
                assert!((f.innovation()[i] - (y[i] - h0[i])).abs() < 1e-15);
            }
        }
    }
}

/// A NaN reading is that sensor absent: each such step equals the step of a
/// model without the sensor from the same state (1e-14), and a sensor
/// always NaN equals a run without it; its innovation is 0.
#[test]
fn a_nan_reading_equals_the_run_without_that_sensor() {
    let dt = 0.01;
    for rule in [Euler, Trapezoidal] {
        let mut both = pendulum_filter(&[0, 1], dt, rule);
        for k in 1..=200 {
            let y = smooth_reading(k as f64 * dt);
            if k % 3 == 0 {
                for (absent, kept) in [(1, 0), (0, 1)] {
                    let mut with_nan = both.clone();
                    let mut reading = y;
                    reading[absent] = f64::NAN;
                    with_nan.step(Some(&reading)).unwrap();
                    let mut single = ContinuousFilter::new(
                        Pendulum::new(&[kept]),
                        both.state().to_vec(),
                        both.covariance().clone(),
                        pendulum_qc(),
                        dt,
                        rule,
                    )
                    .unwrap();
                    single.step(Some(&[y[kept]])).unwrap();
                    let dx = (DVector::from_column_slice(with_nan.state())
                        - DVector::from_column_slice(single.state()))
                    .amax();
                    assert!(dx < 1e-14, "{rule:?} step {k}: x differs by {dx:e}");
                    let dp = rel(with_nan.covariance(), single.covariance());
                    assert!(dp < 1e-14, "{rule:?} step {k}: P differs by {dp:e}");
                    assert_eq!(with_nan.innovation()[absent], 0.0);
                    assert_eq!(with_nan.innovation()[kept], single.innovation()[0]);
                }
            }
            both.step(Some(&y)).unwrap();
        }
        // Always absent: the whole run.
        let mut nan = pendulum_filter(&[0, 1], dt, rule);
        let mut single = pendulum_filter(&[0], dt, rule);
        for k in 1..=300 {
            let y = smooth_reading(k as f64 * dt);
            nan.step(Some(&[y[0], f64::NAN])).unwrap();
            single.step(Some(&[y[0]])).unwrap();
        }
        let dx = (DVector::from_column_slice(nan.state())
            - DVector::from_column_slice(single.state()))
        .amax();
        assert!(dx < 1e-14 && rel(nan.covariance(), single.covariance()) < 1e-14);
        // And the absent sensor did matter: with it the run differs.
        assert!(
            (DVector::from_column_slice(both.state()) - DVector::from_column_slice(single.state()))
                .amax()
                > 1e-6
        );
    }
}

fn expect_err<T>(r: Result<T, String>, words: &[&str]) {
    match r {
        Ok(_) => panic!("expected an error containing {words:?}"),
        Err(e) => {
            for w in words {
                assert!(e.contains(w), "{e:?} should contain {w:?}");
            }
        }
    }
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let (model, qc, p0) = oscillator();
    let new = |x0: Vec<f64>, p0: DMatrix<f64>, qc: DMatrix<f64>, dt: f64| {
        ContinuousFilter::new(model.clone(), x0, p0, qc, dt, Euler)
    };
    let x0 = vec![0.0, 0.0];
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        expect_err(
            new(x0.clone(), p0.clone(), qc.clone(), dt),
            &["dt must be > 0", &format!("{dt}")],
        );
    }
    expect_err(
        new(vec![0.0], p0.clone(), qc.clone(), 0.01),
        &["x0 has 1 values, expected 2"],
    );
    expect_err(
        new(vec![0.0, f64::NAN], p0.clone(), qc.clone(), 0.01),
        &["x0[1]", "finite"],
    );
    for (name, which) in [("p0", 0), ("qc", 1)] {
        let with = |m: DMatrix<f64>| {
            if which == 0 {
                new(x0.clone(), m, qc.clone(), 0.01)
            } else {
                new(x0.clone(), p0.clone(), m, 0.01)
            }
        };
        expect_err(
            with(DMatrix::zeros(3, 3)),
            &[name, "must be 2 x 2, got 3 x 3"],
        );
        expect_err(
            with(DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.2, 1.0])),
            &[name, "symmetric", &format!("{name}[1,0] = 0.2")],
        );
        expect_err(
            with(DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -0.5])),
            &[&format!("{name}[1,1] must be >= 0"), "-0.5"],
        );
        expect_err(
            with(DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0])),
            &[&format!("{name}[0,0]")],
        );
    }
    for s in [0.0, -0.1, f64::NAN] {
        let mut m = model.clone();
        m.std = vec![s];
        expect_err(
            ContinuousFilter::new(m, x0.clone(), p0.clone(), qc.clone(), 0.01, Euler),
            &["reading_std[0] must be > 0"],
        );
    }
    let mut m = model.clone();
    m.std = vec![0.1, 0.1];
    expect_err(
        ContinuousFilter::new(m, x0.clone(), p0.clone(), qc.clone(), 0.01, Euler),
        &["reading_std has 2 values, expected 1"],
    );
    let mut f = new(x0.clone(), p0.clone(), qc.clone(), 0.01).unwrap();
    expect_err(
        f.step(Some(&[1.0, 2.0])),
        &["a reading has 2 values, expected 1"],
    );
    expect_err(
        f.step(Some(&[f64::INFINITY])),
        &["reading[0] is not finite"],
    );
    expect_err(f.set_newton(0.0, 10), &["tolerance must be > 0"]);
    expect_err(f.set_newton(1e-10, 0), &["max_iterations must be >= 1"]);
    expect_err(
        f.set_plant_noise(DMatrix::zeros(1, 1)),
        &["qc must be 2 x 2"],
    );
    // Nothing moved.
    assert_eq!(f.state(), &[0.0, 0.0]);
    f.set_plant_noise(DMatrix::identity(2, 2)).unwrap();
    assert_eq!(f.plant_noise(), &DMatrix::identity(2, 2));
    f.plant_noise_mut()[(0, 0)] = 3.0;
    assert_eq!(f.plant_noise()[(0, 0)], 3.0);
}

/// `x_dot = x^2`: blows up at t = 1 from x = 1.
#[derive(Debug, Clone)]
struct BlowUp;

impl ContinuousModel for BlowUp {
    fn state_len(&self) -> usize {
        1
    }
    fn reading_len(&self) -> usize {
        1
    }
    fn reading_std(&self) -> &[f64] {
        &[0.01]
    }
    fn derivative(
        &mut self,
        x: &[f64],
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        f[0] = x[0] * x[0];
        jac[(0, 0)] = 2.0 * x[0];
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        y[0] = x[0];
        h[(0, 0)] = 1.0;
        Ok(())
    }
}

/// Divergence is an `Err`, and the filter keeps the last good step.
#[test]
fn divergence_is_an_error() {
    let one = DMatrix::from_element(1, 1, 1.0);
    let zero = DMatrix::zeros(1, 1);
    // The Euler rule over-corrects P with a precise sensor and a long step:
    // P1 = 1 - 0.1 * 1e4 < 0.
    let (mut lin, _, _) = oscillator();
    lin.a = zero.clone();
    lin.c = one.clone();
    lin.std = vec![0.01];
    let mut f = ContinuousFilter::new(
        lin.clone(),
        vec![0.0],
        one.clone(),
        zero.clone(),
        0.1,
        Euler,
    )
    .unwrap();
    expect_err(
        f.step(Some(&[0.0])),
        &["the state covariance lost positive definiteness", "P[0,0]"],
    );
    assert_eq!(f.covariance()[(0, 0)], 1.0);
    // The trapezoid for P1 has no real solution there (its quadratic
    // 0.05 W P1^2 + P1 - (P0 - 0.05 W P0^2) has a negative discriminant):
    // Newton cannot converge, and says so.
    let mut f =
        ContinuousFilter::new(lin, vec![0.0], one.clone(), zero.clone(), 0.1, Trapezoidal).unwrap();
    expect_err(
        f.step(Some(&[0.0])),
        &["did not converge", "last change of P"],
    );
    assert_eq!(f.covariance()[(0, 0)], 1.0);
    // The open-loop blow-up: the trapezoid has no solution past the
    // singularity.
    for rule in [Euler, Trapezoidal] {
        // P0 = 0, Qc = 0: P stays 0, only the state diverges.
        let mut f =
            ContinuousFilter::new(BlowUp, vec![1.0], zero.clone(), zero.clone(), 0.01, rule)
                .unwrap();
        let mut err = None;
        for _ in 0..1000 {
            if let Err(e) = f.step(None) {
                err = Some(e);
                break;
            }
        }
        let e = err.expect("the blow-up must be an error");
        assert!(
            e.contains("did not converge") || e.contains("singular") || e.contains("not finite"),
            "{e}"
        );
        assert!(f.state()[0].is_finite());
    }
    // The iteration cap: one evaluation never meets the tolerance on a
    // nonlinear step.
    let mut f = pendulum_filter(&[0, 1], 0.01, Trapezoidal);
    f.set_newton(1e-12, 1).unwrap();
    expect_err(
        f.step(Some(&[0.1, 0.2])),
        &["did not converge in 1 Newton iterations", "residual"],
    );
    assert_eq!(f.state(), &PX0);
}

/// Nothing is allocated per step after a warm-up step, both rules, with
/// readings, absent sensors and no reading.
#[test]
fn a_step_allocates_nothing() {
    for rule in [Euler, Trapezoidal] {
        let mut f = pendulum_filter(&[0, 1], 0.01, rule);
        let (model, qc, p0) = coupled();
        let mut g = ContinuousFilter::new(model, vec![0.1; 4], p0, qc, 0.01, rule).unwrap();
        f.step(Some(&[0.1, 0.2])).unwrap();
        g.step(Some(&[0.1, 0.2])).unwrap();
        let readings = [[0.1, 0.2], [f64::NAN, 0.3], [0.2, f64::NAN]];
        let before = counting::allocations();
        for k in 0..100 {
            let y = readings[k % 3];
            let y = if k % 7 == 0 { None } else { Some(&y[..]) };
            f.step(y).unwrap();
            g.step(y).unwrap();
        }
        assert_eq!(counting::allocations() - before, 0, "{rule:?}");
    }
}

/// The iterations start from the trapezoid linearized at the step's start,
/// `x0 + (I - dt/2 (F0 - K0 H0))^-1 dt g0`: on a linear model with the
/// Euler rule (P fixed over the step) that is the step's solution, so every
/// step takes one evaluation at its end, which confirms it; a start matrix
/// without its `K0 H0` takes two. (Newton's own matrix is not exercised
/// here: without its `K H` it fails
/// `the_presets_reading_times_run_the_precise_sensor_sets`.)
#[test]
fn the_linearized_start_solves_a_linear_step() {
    let (model, qc, p0) = coupled();
    let mut f = ContinuousFilter::new(model, vec![0.1; 4], p0, qc, 0.01, Euler).unwrap();
    for k in 0..100 {
        let y = [0.2 * k as f64, 0.1];
        f.step(if k % 5 == 0 { None } else { Some(&y[..]) })
            .unwrap();
        assert_eq!(f.iterations(), 1, "step {k}");
    }
}

// ------------------------------------------- CEKF's reading intensity

use mbkf::experiment::run::{NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::Setup;
use mbkf::model::sensors::{SensorKind, SensorSpec, ACCELEROMETER_STD, ENCODER_STD, GYROSCOPE_STD};
use mbkf::observers::cekf::ReadingTimes;
use mbkf::observers::Method;

fn four_bar_sims(sensors: Sensors, duration: f64) -> ThreeSimulations {
    let mut sc = Scenario {
        mechanism: Mechanism::Preset("four-bar".into()),
        sensors,
        methods: vec![Method::from_name("CEKF").unwrap()],
        duration,
        warmup: 0.0,
        ..Scenario::default()
    };
    sc.filter.ml_window = 100;
    sc.filter.sh_window = 100;
    let setup = Setup::new(&sc).unwrap();
    let stride = setup.steps;
    ThreeSimulations::new(setup, stride, OpenLoop::Skip, &mut NativeClock::default()).unwrap()
}

/// The positions and velocities of `method` over the run of `sims` (`None`
/// if the run fails).
fn cekf_path(sims: &ThreeSimulations, method: &str, times: ReadingTimes) -> Option<Vec<f64>> {
    let method = Method::from_name(method).unwrap();
    let mut options = mbkf::experiment::run::observer_options(&sims.setup, method);
    options.own = mbkf::observers::OwnOptions::ReadingTimes(times);
    let mut obs = sims.observer_with(method, options).unwrap();
    let mut path = Vec::new();
    for k in 1..=sims.setup.steps {
        obs.step(sims.reading(k), "test").ok()?;
        path.extend_from_slice(&obs.state().q);
        path.extend_from_slice(&obs.state().qd);
    }
    Some(path)
}

/// `Rc = tau Rv` of each sensor with its own kind's time: the same run as
/// the literature's `Rc = std^2` with each std multiplied by `sqrt(tau)` of
/// its kind, bit for bit; a time applied to another kind, one time for
/// every sensor, or `tau` on the std instead of its root, differ.
#[test]
fn the_reading_time_scales_each_sensors_intensity_by_its_kind() {
    let specs = vec![
        SensorSpec::Encoder {
            dof: 0,
            std: ENCODER_STD,
        },
        SensorSpec::Gyroscope {
            bar: "coupler".into(),
            std: GYROSCOPE_STD,
        },
        SensorSpec::Accelerometer {
            bar: "crank".into(),
            distance: 0.0,
            axis_angle: 0.0,
            offset_across: 0.0,
            gravity: true,
            std: ACCELEROMETER_STD,
        },
    ];
    let sims = four_bar_sims(Sensors::Custom(specs), 2.0);
    let (te, tg, ta) = (200.0, 300.0, 700.0);
    let times = ReadingTimes::default()
        .with(SensorKind::Encoder, te)
        .with(SensorKind::Gyroscope, tg)
        .with(SensorKind::Accelerometer, ta);
    let scaled_by = |f: &dyn Fn(f64) -> f64| {
        let mut scaled = four_bar_sims(sims.setup.scenario.sensors.clone(), 2.0);
        let stds = &mut scaled.setup.model_sensors.stds;
        stds[0] *= f(te);
        stds[1] *= f(tg);
        stds[2] *= f(ta);
        scaled
    };
    let scaled = scaled_by(&f64::sqrt);
    let on_std = scaled_by(&|t| t);
    for method in ["CEKF", "CEKF_TR"] {
        let by_kind = cekf_path(&sims, method, times);
        assert!(by_kind.is_some(), "{method} runs");
        let by_std = cekf_path(&scaled, method, ReadingTimes::default());
        assert_eq!(by_kind, by_std, "{method}");
        let permuted = ReadingTimes::default()
            .with(SensorKind::Encoder, ta)
            .with(SensorKind::Gyroscope, te)
            .with(SensorKind::Accelerometer, tg);
        assert_ne!(cekf_path(&sims, method, permuted), by_std, "{method}");
        let one = ReadingTimes::all(tg);
        assert_ne!(cekf_path(&sims, method, one), by_std, "{method}");
        let literature = cekf_path(&sims, method, ReadingTimes::default());
        assert_ne!(literature, by_std, "{method}");
        let root_missing = cekf_path(&on_std, method, ReadingTimes::default());
        assert_ne!(root_missing, by_std, "{method}");
    }
}

/// The presets' reading times run CEKF and CEKF_TR through the paper's
/// precise sensor sets, where the literature's `Rc = Rv` fails at the
/// first steps (Euler's `P` negative, or Newton on the stiff state).
#[test]
fn the_presets_reading_times_run_the_precise_sensor_sets() {
    use mbkf::experiment::levels::{Level, PerLevel};
    use mbkf::study::compare::run_compare_scenario;
    for mechanism in ["four-bar", "five-bar"] {
        for set in ["gyro-crank", "gyro-coupler", "accelerometers"] {
            for method in ["CEKF", "CEKF_TR"] {
                let mut sc = Scenario {
                    mechanism: Mechanism::Preset(mechanism.into()),
                    sensors: Sensors::Named(set.into()),
                    methods: vec![Method::from_name(method).unwrap()],
                    duration: 10.0,
                    warmup: 1.0,
                    ..Scenario::default()
                };
                let run = run_compare_scenario(&sc, &mut NativeClock::default()).unwrap();
                let what = format!("{method} on {mechanism}, {set}");
                let summary = run.results[0]
                    .as_ref()
                    .unwrap_or_else(|f| panic!("{what} failed at t = {} s: {}", f.time, f.reason));
                let position = summary.rmse.level(Level::Position);
                assert!(position.iter().all(|e| e.is_finite()), "{what}");
                if set == "gyro-crank" && mechanism == "four-bar" {
                    sc.filter.reading_time = Some(1.0.into());
                    let run = run_compare_scenario(&sc, &mut NativeClock::default()).unwrap();
                    assert!(run.results[0].is_err(), "{what} with Rc = Rv");
                }
            }
        }
    }
}
