//! CEKF and CEKF_TR: the continuous-time EKF on `x = [z; zd]`, the first
//! multibody observer (Cuadrado, Dopico, Barreiro, Delgado, J. Mech. Sci.
//! Technol. 23, 2009); docs/ALGORITHMS.md, "CEKF and CEKF_TR". On
//! `filter::ContinuousFilter`:
//!
//! ```text
//! f(x) = [zd; zdd(z, zd)],   F = [0, I; A, B]   (A, B exact)
//! h(x), H = dh/d(z, zd)      (accelerometers through A, B)
//! Qc = per DOF [0, 0; 0, sigma2]   (a white acceleration of intensity sigma2)
//! Rc = diag(tau_k Rv)              (Rv the sensor's variance, tau_k a time
//!                                   per sensor kind: [`ReadingTimes`])
//! ```
//!
//! CEKF integrates `P` by forward Euler over the step, CEKF_TR by the
//! trapezoidal rule inside the state's Newton loop; the state, gain term
//! included, by the trapezoidal rule in both.

use super::{leading_block, leading_diagonal, Estimator, InnovationStatistics, ObserverInput};
use crate::filter::{ContinuousFilter, ContinuousModel, CovarianceRule};
use crate::model::linkage::{Dynamics, Linkage, MotionState};
use crate::model::sensors::{MeasurementJacobian, SensorKind, SensorSet, SensorSpec};
use nalgebra::DMatrix;

/// The reading intensity of CEKF and CEKF_TR per sensor kind, as a time
/// `tau` (s): a sensor of variance `Rv` has the intensity `Rc = tau Rv`
/// (unit² s). `tau = dt` is the intensity of the discrete reading itself
/// (a discrete filter's `R = Rv`); the literature's `Rc = Rv` is 1 s. A
/// longer time trusts the readings less and slows the filter: with a
/// precise sensor it is what keeps the gain's rate `|K H|` resolved by the
/// step (docs/ALGORITHMS.md, "CEKF and CEKF_TR"). One time per row of the
/// sensor catalogue, in its order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadingTimes([f64; SensorKind::COUNT]);

impl Default for ReadingTimes {
    /// Each kind's reading time in the catalogue (the literature's
    /// `Rc = Rv`).
    fn default() -> Self {
        Self::from_fn(|kind| kind.row().reading_time)
    }
}

impl ReadingTimes {
    /// The same time for every kind.
    pub fn all(tau: f64) -> Self {
        Self([tau; SensorKind::COUNT])
    }

    /// The time `tau(kind)` for each kind.
    pub fn from_fn(mut tau: impl FnMut(SensorKind) -> f64) -> Self {
        let mut times = [0.0; SensorKind::COUNT];
        for kind in SensorKind::all() {
            times[kind.index()] = tau(kind);
        }
        Self(times)
    }

    /// These times with `tau` for `kind`.
    pub fn with(mut self, kind: SensorKind, tau: f64) -> Self {
        self.0[kind.index()] = tau;
        self
    }

    /// The time of the kind `kind`.
    pub fn of_kind(&self, kind: SensorKind) -> f64 {
        self.0[kind.index()]
    }

    /// The time of `sensor`'s kind.
    pub fn of(&self, sensor: &SensorSpec) -> f64 {
        self.of_kind(sensor.sensor_kind())
    }

    /// The square roots of `Rc`'s diagonal for sensors of standard
    /// deviations `stds`: `std sqrt(tau)`.
    pub fn intensity_stds(&self, specs: &[SensorSpec], stds: &[f64]) -> Vec<f64> {
        specs
            .iter()
            .zip(stds)
            .map(|(s, std)| std * self.of(s).sqrt())
            .collect()
    }
}

/// The relative residual at which the state's Newton iterations stop.
const NEWTON_TOLERANCE: f64 = 1e-10;

/// The CEKF row's constructor (`P` by forward Euler).
pub fn build_euler(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    build(input, CovarianceRule::Euler)
}

/// The CEKF_TR row's constructor (`P` by the trapezoidal rule).
pub fn build_trapezoidal(input: &ObserverInput) -> Result<Box<dyn Estimator>, String> {
    build(input, CovarianceRule::Trapezoidal)
}

fn build(input: &ObserverInput, rule: CovarianceRule) -> Result<Box<dyn Estimator>, String> {
    let l = input.linkage;
    let (g, nd) = (l.g(), l.n_dependent());
    let mut x0 = input.initial.q[nd..].to_vec();
    x0.extend_from_slice(&input.initial.qd[nd..]);
    let m = input.sensors.len();
    let model = CekfModel {
        dy: Dynamics::new(l),
        hjac: MeasurementJacobian::new(l, m),
        work: MotionState::zeros(l.n()),
        zeros: vec![0.0; g],
        zd: vec![0.0; g],
        h3: DMatrix::zeros(m, 3 * g),
        linkage: l.clone(),
        sensors: input.sensors.clone(),
        state: input.initial.clone(),
        completed_at: vec![f64::NAN; 2 * g],
        jacobians_at: vec![f64::NAN; 2 * g],
        a: DMatrix::zeros(g, g),
        b: DMatrix::zeros(g, g),
        plant_noise: vec![input.options.plant_noise; g],
        ones: vec![1.0; 3 * g],
        intensity_stds: input
            .options
            .reading_times()?
            .intensity_stds(&input.sensors.specs, &input.sensors.stds),
    };
    let mut p0 = DMatrix::identity(2 * g, 2 * g);
    p0 *= input.options.initial_covariance;
    let mut qc = DMatrix::zeros(2 * g, 2 * g);
    for j in 0..g {
        qc[(g + j, g + j)] = input.options.plant_noise;
    }
    let mut filter = ContinuousFilter::new(model, x0, p0, qc, input.dt, rule)?;
    // Each evaluation solves the position problem to its own tolerance
    // (1e-12 of the bars' squared lengths): the state's residual stalls
    // near 1e-12, so Newton stops at 1e-10.
    filter.set_newton(NEWTON_TOLERANCE, 50)?;
    filter.set_reading_variance_std(&input.sensors.stds)?;
    Ok(Box::new(filter))
}

/// The linkage as the continuous filter's model: what `LinkageAt` does
/// for the other total-state filters (the same calls on one `Dynamics`),
/// with `A`, `B` computed once per iterate for both `F` and an
/// accelerometer's row of `H`.
#[derive(Debug, Clone)]
pub struct CekfModel {
    linkage: Linkage,
    sensors: SensorSet,
    dy: Dynamics,
    hjac: MeasurementJacobian,
    work: MotionState,
    zeros: Vec<f64>,
    zd: Vec<f64>,
    /// `dh/d(z, zd, zdd)` (m x 3g).
    h3: DMatrix<f64>,
    /// The consistent motion at `completed_at`.
    state: MotionState,
    completed_at: Vec<f64>,
    /// Where `a` and `b` were computed (NaN: nowhere yet).
    jacobians_at: Vec<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    plant_noise: Vec<f64>,
    ones: Vec<f64>,
    /// `sqrt(Rc)` per sensor: its std times `sqrt(tau)` of its kind.
    intensity_stds: Vec<f64>,
}

/// `a` and `b` hold the same bits.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits())
}

impl CekfModel {
    fn g(&self) -> usize {
        self.linkage.g()
    }

    /// `state` at `x`, solved again only when `x` changed (Newton evaluates
    /// `f` and `h` at the same iterate): `LinkageAt::complete`.
    fn complete(&mut self, x: &[f64]) -> Result<(), String> {
        if same_bits(&self.completed_at, x) {
            return Ok(());
        }
        let g = self.g();
        let nd = self.linkage.n_dependent();
        self.completed_at.fill(f64::NAN);
        // `A`, `B` belong to this completion (the position problem starts
        // from the last one's dependent coordinates).
        self.jacobians_at.fill(f64::NAN);
        self.state.q[nd..].copy_from_slice(&x[..g]);
        self.zd.copy_from_slice(&x[g..]);
        self.dy
            .settle(&self.linkage, &self.zd, &self.zeros, &mut self.state)?;
        self.completed_at.copy_from_slice(x);
        Ok(())
    }

    /// [`CekfModel::complete`] and [`CekfModel::jacobians`] at a new `x`:
    /// `Dynamics::state_jacobians` solves the velocity and acceleration
    /// problems itself (on `work`), so they are taken from there instead
    /// of solving them once more in `settle` first (the same calls on the
    /// same positions: the same bits).
    fn complete_with_jacobians(&mut self, x: &[f64]) -> Result<(), String> {
        if same_bits(&self.completed_at, x) {
            return self.jacobians(x);
        }
        let g = self.g();
        let nd = self.linkage.n_dependent();
        self.completed_at.fill(f64::NAN);
        self.jacobians_at.fill(f64::NAN);
        self.state.q[nd..].copy_from_slice(&x[..g]);
        self.state.qd[nd..].copy_from_slice(&x[g..]);
        self.dy.kin.assemble(&self.linkage, &mut self.state.q)?;
        self.state_jacobians()?;
        self.state.qd.copy_from_slice(&self.work.qd);
        self.state.qdd.copy_from_slice(&self.work.qdd);
        self.completed_at.copy_from_slice(x);
        self.jacobians_at.copy_from_slice(x);
        Ok(())
    }

    /// `A`, `B` of the dynamics without force at `self.state`; also leaves
    /// its velocity and acceleration problems' solution in `self.work`.
    fn state_jacobians(&mut self) -> Result<(), String> {
        self.dy.state_jacobians(
            &self.linkage,
            &self.state,
            &self.zeros,
            &mut self.work,
            &mut self.a,
            &mut self.b,
        )
    }

    /// `A`, `B` at `x` (completed), computed again only when `x` changed:
    /// `LinkageAt::jacobians`.
    fn jacobians(&mut self, x: &[f64]) -> Result<(), String> {
        if same_bits(&self.jacobians_at, x) {
            return Ok(());
        }
        self.jacobians_at.fill(f64::NAN);
        self.state_jacobians()?;
        self.jacobians_at.copy_from_slice(x);
        Ok(())
    }
}

impl ContinuousModel for CekfModel {
    fn state_len(&self) -> usize {
        2 * self.g()
    }

    fn reading_len(&self) -> usize {
        self.sensors.len()
    }

    fn reading_std(&self) -> &[f64] {
        &self.intensity_stds
    }

    fn derivative(
        &mut self,
        x: &[f64],
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), String> {
        self.complete_with_jacobians(x)?;
        let g = self.g();
        let nd = self.linkage.n_dependent();
        f[..g].copy_from_slice(&x[g..]);
        f[g..].copy_from_slice(&self.state.qdd[nd..]);
        jac.as_mut_slice().fill(0.0);
        for i in 0..g {
            jac[(i, g + i)] = 1.0;
            for j in 0..g {
                jac[(g + i, j)] = self.a[(i, j)];
                jac[(g + i, g + j)] = self.b[(i, j)];
            }
        }
        Ok(())
    }

    /// `h` and `H = dh/d(z, zd)`: `LinkageAt::readings` and
    /// `LinkageAt::reading_jacobian`, an accelerometer's row through the
    /// `A`, `B` of `derivative` at the same `x` (the filter evaluates both
    /// at each iterate) instead of computing them again.
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        self.complete(x)?;
        self.sensors.measure(&self.state, y);
        let accelerations = self.sensors.derivative_order() == 2;
        if accelerations {
            self.jacobians(x)?;
        }
        let g = self.g();
        self.hjac.compute(
            &self.sensors,
            &self.linkage,
            &mut self.dy,
            &self.state,
            &mut self.h3,
        )?;
        for i in 0..self.sensors.len() {
            for j in 0..g {
                let (mut hz, mut hzd) = (self.h3[(i, j)], self.h3[(i, g + j)]);
                if accelerations {
                    for k in 0..g {
                        hz += self.h3[(i, 2 * g + k)] * self.a[(k, j)];
                        hzd += self.h3[(i, 2 * g + k)] * self.b[(k, j)];
                    }
                }
                h[(i, j)] = hz;
                h[(i, g + j)] = hzd;
            }
        }
        Ok(())
    }

    fn absorb(&mut self, x: &mut [f64]) -> Result<(), String> {
        self.complete(x)
    }
}

impl Estimator for ContinuousFilter<CekfModel> {
    fn step(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        ContinuousFilter::step(self, reading)
    }
    fn state(&self) -> &MotionState {
        &self.model.state
    }
    fn force(&self) -> Option<&[f64]> {
        None
    }
    fn innovation(&self) -> &[f64] {
        ContinuousFilter::innovation(self)
    }
    fn plant_noise(&self) -> &[f64] {
        &self.model.plant_noise
    }
    fn weights(&self) -> &[f64] {
        &self.model.ones
    }
    fn covariance_diagonal(&self, out: &mut [f64]) {
        leading_diagonal(ContinuousFilter::covariance(self), out)
    }
    /// At the discrete readings (`filter/continuous/innovation.rs`).
    fn innovation_statistics(&self) -> Option<InnovationStatistics> {
        ContinuousFilter::innovation_statistics(self)
    }
    fn dof_covariance(&self, out: &mut DMatrix<f64>) -> usize {
        leading_block(ContinuousFilter::covariance(self), 2 * self.model.g(), out)
    }
    fn clone_box(&self) -> Box<dyn Estimator> {
        Box::new(self.clone())
    }
}
