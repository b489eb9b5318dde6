//! The observer: one errorEKF with force estimation (paper Section 2.2,
//! ALGORITHMS.md section 6) and two optional add-ons:
//!
//! - **adaptation** (AerrorEKF, section 7): the plant noise `Sigma^P` is the
//!   maximum-likelihood estimate over a sliding window of `N` corrections
//!   (Eq. 18);
//! - **shaping** (AerrorEKF_SH, section 8): a weight `psi` in [0, 1] per
//!   state scales the force carried to the next step (Eq. 20) and follows
//!   the lag-1 autocorrelation of the innovation over a window of `n`
//!   steps (Eqs. 21-23).
//!
//! The filter state is the error `x = [dz, dzd, dzdd]` of the model's DOFs;
//! after each correction it is absorbed into the model and reset to zero.

pub mod robust;
pub mod window;

use crate::error::{Error, Result};
use crate::linalg::{mul_into, Cholesky};
use crate::model::linkage::{Dynamics, Linkage, MotionState};
use crate::model::sensors::{MeasurementJacobian, SensorSet};
use nalgebra::DMatrix;
pub use robust::ShapingRule;
use robust::{RobustParams, RobustShaping};
use serde::{Deserialize, Serialize};
use window::{Lag1Autocorrelation, SlidingMean};

/// The three methods of the paper: one filter with optional add-ons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Method {
    #[serde(rename = "errorEKF")]
    ErrorEkf,
    #[serde(rename = "AerrorEKF")]
    AErrorEkf,
    #[serde(rename = "AerrorEKF_SH")]
    AErrorEkfSh,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::ErrorEkf, Method::AErrorEkf, Method::AErrorEkfSh];

    /// The paper's name.
    pub fn name(self) -> &'static str {
        match self {
            Method::ErrorEkf => "errorEKF",
            Method::AErrorEkf => "AerrorEKF",
            Method::AErrorEkfSh => "AerrorEKF_SH",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether the plant noise is estimated by maximum likelihood.
    pub fn adapts(self) -> bool {
        !matches!(self, Method::ErrorEkf)
    }

    /// Whether the shaping filter weights the force carry-over.
    pub fn shapes(self) -> bool {
        matches!(self, Method::AErrorEkfSh)
    }
}

/// The shaping filter's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaping {
    /// Window n of innovations for the lag-1 autocorrelation.
    pub window: usize,
    /// Initial psi for every state.
    pub initial_psi: f64,
    /// Autocorrelations with |rho| < threshold / sqrt(n) count as white
    /// (1.96: the 95% band of white noise).
    pub threshold: f64,
    /// Which rule moves psi (`robust`: [`robust`]; it starts at psi = 1 and
    /// uses none of `window`, `initial_psi`, `threshold`).
    pub rule: ShapingRule,
}

/// How the observer is configured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverOptions {
    /// Initial (errorEKF: constant) plant-noise variance of every DOF's
    /// acceleration, `sigma_a` (rad^2/s^4).
    pub plant_noise: f64,
    /// Initial covariance `P0 = p0 I`.
    pub initial_covariance: f64,
    /// The ML window N, when the plant noise adapts.
    pub adaptation: Option<usize>,
    pub shaping: Option<Shaping>,
}

/// The error-state EKF with force estimation on a multibody model.
#[derive(Debug, Clone)]
pub struct Observer {
    model: Linkage,
    sensors: SensorSet,
    options: ObserverOptions,
    dy: Dynamics,
    hjac: MeasurementJacobian,
    dt: f64,
    time: f64,
    /// Corrected model state.
    state: MotionState,
    /// The model's prediction (before correction).
    predicted: MotionState,
    work: MotionState,
    /// Force correction `Qm` at the DOFs (N m).
    force: Vec<f64>,
    p: DMatrix<f64>,
    f: DMatrix<f64>,
    ft: DMatrix<f64>,
    fp: DMatrix<f64>,
    fpf: DMatrix<f64>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    h: DMatrix<f64>,
    ht: DMatrix<f64>,
    pht: DMatrix<f64>,
    s: DMatrix<f64>,
    k: DMatrix<f64>,
    ikh: DMatrix<f64>,
    ikht: DMatrix<f64>,
    tmp: DMatrix<f64>,
    chol: Cholesky,
    x: Vec<f64>,
    innovation: Vec<f64>,
    expected: Vec<f64>,
    sigma_p: Vec<f64>,
    psi: Vec<f64>,
    rho: Vec<f64>,
    sample: Vec<f64>,
    row: Vec<f64>,
    zd: Vec<f64>,
    ml: Option<SlidingMean>,
    sh: Option<Lag1Autocorrelation>,
    robust: Option<RobustShaping>,
}

impl Observer {
    /// An observer of `model` (the model with errors) starting from its
    /// consistent state `initial` at time 0, stepping by `dt` (s).
    pub fn new(
        model: Linkage,
        sensors: SensorSet,
        initial: MotionState,
        dt: f64,
        options: ObserverOptions,
    ) -> Self {
        let (g, m) = (model.g(), sensors.len());
        let ns = 3 * g;
        let mut p = DMatrix::identity(ns, ns);
        p *= options.initial_covariance;
        let robust = options
            .shaping
            .filter(|s| s.rule == ShapingRule::Robust)
            .map(|_| {
                let params = RobustParams {
                    dt,
                    initial_psi: 1.0,
                    frozen: false,
                };
                RobustShaping::new(params, ns, m)
            });
        let psi0 = match (&robust, options.shaping) {
            (Some(r), _) => r.initial_psi(),
            (None, Some(s)) => s.initial_psi,
            (None, None) => 1.0,
        };
        Self {
            dy: Dynamics::new(&model),
            hjac: MeasurementJacobian::new(&model, m),
            work: initial.clone(),
            predicted: initial.clone(),
            state: initial,
            force: vec![0.0; g],
            p,
            f: DMatrix::zeros(ns, ns),
            ft: DMatrix::zeros(ns, ns),
            fp: DMatrix::zeros(ns, ns),
            fpf: DMatrix::zeros(ns, ns),
            a: DMatrix::zeros(g, g),
            b: DMatrix::zeros(g, g),
            h: DMatrix::zeros(m, ns),
            ht: DMatrix::zeros(ns, m),
            pht: DMatrix::zeros(ns, m),
            s: DMatrix::zeros(m, m),
            k: DMatrix::zeros(ns, m),
            ikh: DMatrix::zeros(ns, ns),
            ikht: DMatrix::zeros(ns, ns),
            tmp: DMatrix::zeros(ns, ns),
            chol: Cholesky::new(m),
            x: vec![0.0; ns],
            innovation: vec![0.0; m],
            expected: vec![0.0; m],
            sigma_p: vec![options.plant_noise; g],
            psi: vec![psi0; ns],
            rho: vec![0.0; m],
            sample: vec![0.0; g],
            row: vec![0.0; m],
            zd: vec![0.0; g],
            ml: options.adaptation.map(|n| SlidingMean::new(g, n)),
            sh: options
                .shaping
                .filter(|s| s.rule == ShapingRule::Paper)
                .map(|s| Lag1Autocorrelation::new(m, s.window)),
            robust,
            model,
            sensors,
            options,
            dt,
            time: 0.0,
        }
    }

    /// One step: predict with the model, correct with `reading` (if any).
    /// `context` names the method in errors.
    pub fn step(&mut self, reading: Option<&[f64]>, context: &str) -> Result<()> {
        let t = self.time + self.dt;
        self.advance(reading)
            .map_err(|cause| Error::numerical(context, t, cause))?;
        self.time = t;
        Ok(())
    }

    fn advance(&mut self, reading: Option<&[f64]>) -> Result<(), String> {
        let l = &self.model;
        let g = l.g();
        let ns = 3 * g;
        let dt = self.dt;
        // Shaping: only the fraction psi_a of the force carries over (Eq. 20).
        if self.options.shaping.is_some() {
            for k in 0..g {
                self.force[k] *= self.psi[2 * g + k];
            }
        }
        // Transition Jacobian at the corrected state.
        self.dy.state_jacobians(
            l,
            &self.state,
            &self.force,
            &mut self.work,
            &mut self.a,
            &mut self.b,
        )?;
        self.dy
            .step(l, &self.state, &self.force, dt, &mut self.predicted)?;
        self.f.fill_with_identity();
        let h2 = 0.5 * dt * dt;
        for i in 0..g {
            self.f[(i, g + i)] += dt;
            self.f[(i, 2 * g + i)] += h2;
            self.f[(g + i, 2 * g + i)] += dt;
            for j in 0..g {
                self.f[(i, j)] += h2 * self.a[(i, j)];
                self.f[(i, g + j)] += h2 * self.b[(i, j)];
                self.f[(g + i, j)] += dt * self.a[(i, j)];
                self.f[(g + i, g + j)] += dt * self.b[(i, j)];
            }
        }
        if let Some(r) = &mut self.robust {
            r.predict(&self.f, &self.force, &self.dy.mbar, &self.psi);
        }
        self.f.transpose_to(&mut self.ft);
        // P- = F P F^T + Sigma^P (Eq. 6, 15).
        mul_into(&mut self.fp, 1.0, &self.f, &self.p);
        mul_into(&mut self.fpf, 1.0, &self.fp, &self.ft);
        self.p.copy_from(&self.fpf);
        for k in 0..g {
            self.p[(2 * g + k, 2 * g + k)] += self.sigma_p[k];
        }
        let Some(o) = reading else {
            self.state.copy_from(&self.predicted);
            self.x.fill(0.0);
            return Ok(());
        };
        // Innovation and gain (Eqs. 7-9).
        self.hjac
            .compute(&self.sensors, l, &mut self.dy, &self.predicted, &mut self.h)?;
        self.sensors.measure(&self.predicted, &mut self.expected);
        let m = self.sensors.len();
        for i in 0..m {
            self.innovation[i] = o[i] - self.expected[i];
        }
        self.h.transpose_to(&mut self.ht);
        mul_into(&mut self.pht, 1.0, &self.p, &self.ht);
        mul_into(&mut self.s, 1.0, &self.h, &self.pht);
        for i in 0..m {
            self.s[(i, i)] += self.sensors.stds[i] * self.sensors.stds[i];
        }
        self.chol
            .factor(&self.s)
            .map_err(|_| "the innovation covariance S lost positive definiteness".to_string())?;
        // K = P- H^T S^-1, row by row: S k_i^T = (P- H^T)_i^T (S symmetric).
        for i in 0..ns {
            for j in 0..m {
                self.row[j] = self.pht[(i, j)];
            }
            self.chol.solve_in_place(&mut self.row);
            for j in 0..m {
                self.k[(i, j)] = self.row[j];
            }
        }
        // x+ = K y (Eq. 10); P+ in Joseph form (Eq. 11).
        for i in 0..ns {
            self.x[i] = (0..m).map(|j| self.k[(i, j)] * self.innovation[j]).sum();
        }
        mul_into(&mut self.ikh, -1.0, &self.k, &self.h);
        for i in 0..ns {
            self.ikh[(i, i)] += 1.0;
        }
        self.ikh.transpose_to(&mut self.ikht);
        mul_into(&mut self.tmp, 1.0, &self.ikh, &self.p);
        mul_into(&mut self.p, 1.0, &self.tmp, &self.ikht);
        for i in 0..ns {
            for j in 0..ns {
                let mut v = 0.0;
                for c in 0..m {
                    v += self.k[(i, c)]
                        * self.sensors.stds[c]
                        * self.sensors.stds[c]
                        * self.k[(j, c)];
                }
                self.p[(i, j)] += v;
            }
        }
        for i in 0..ns {
            for j in 0..i {
                let v = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
                self.p[(i, j)] = v;
                self.p[(j, i)] = v;
            }
            if !(self.p[(i, i)] > 0.0 && self.p[(i, i)].is_finite()) {
                return Err(format!(
                    "the state covariance lost positive definiteness (P[{i},{i}] = {})",
                    self.p[(i, i)]
                ));
            }
        }
        if self.x.iter().any(|v| !v.is_finite()) {
            return Err("the state correction is not finite".into());
        }
        self.absorb()?;
        if let Some(r) = &mut self.robust {
            // S is intact: the Cholesky factor solved into scratch rows only.
            r.correct(&self.innovation, &self.h, &self.s, &self.k, &mut self.psi);
        }
        self.adapt(o);
        Ok(())
    }

    /// Absorbs the correction into the model (ALGORITHMS.md section 6.4) and
    /// adds the force correction `Mbar dzdd` (Eq. 13).
    fn absorb(&mut self) -> Result<(), String> {
        let l = &self.model;
        let (nd, g) = (l.n_dependent(), l.g());
        let r = self.hjac.r();
        // Positions: first order through R, then back onto the constraints.
        for i in 0..l.n() {
            let mut dq = 0.0;
            for k in 0..g {
                dq += r[(i, k)] * self.x[k];
            }
            self.state.q[i] = self.predicted.q[i] + dq;
        }
        self.dy.kin.assemble(l, &mut self.state.q)?;
        for k in 0..g {
            self.zd[k] = self.predicted.qd[nd + k] + self.x[g + k];
        }
        self.dy.kinematics_at(l, &self.zd, &mut self.state)?;
        for i in 0..g {
            for k in 0..g {
                self.force[i] += self.dy.mbar[(i, k)] * self.x[2 * g + k];
            }
        }
        for i in 0..l.n() {
            for k in 0..g {
                self.state.qdd[i] +=
                    self.dy.r[(i, k)] * (self.predicted.qdd[nd + k] + self.x[2 * g + k]);
            }
        }
        Ok(())
    }

    /// The ML plant-noise estimate (Eq. 18) and the shaping weights
    /// (Eqs. 21-23), after a correction with a reading.
    fn adapt(&mut self, _reading: &[f64]) {
        let g = self.model.g();
        if let Some(ml) = &mut self.ml {
            for k in 0..g {
                let i = 2 * g + k;
                self.sample[k] = self.x[i] * self.x[i] + self.p[(i, i)] - self.fpf[(i, i)];
            }
            ml.push(&self.sample);
            ml.mean(&mut self.sigma_p);
            for v in &mut self.sigma_p {
                *v = v.abs();
            }
        }
        if let (Some(sh), Some(shaping)) = (&mut self.sh, self.options.shaping) {
            sh.push(&self.innovation);
            sh.rho(&mut self.rho);
            let band = shaping.threshold / (sh.len() as f64).sqrt();
            for r in &mut self.rho {
                if r.abs() < band {
                    *r = 0.0;
                }
            }
            let n = shaping.window as f64;
            let m = self.sensors.len();
            for j in 0..m {
                if self.rho[j] == 0.0 {
                    continue;
                }
                let norm = (0..3 * g)
                    .map(|i| self.k[(i, j)] * self.k[(i, j)])
                    .sum::<f64>()
                    .sqrt();
                if norm > 0.0 {
                    for i in 0..3 * g {
                        self.psi[i] += self.k[(i, j)] / norm * self.rho[j] / n;
                    }
                }
            }
            for v in &mut self.psi {
                *v = v.clamp(0.0, 1.0);
            }
        }
    }

    /// Freezes the robust rule's psi at its current value (no effect with
    /// the paper's rule); for tests and studies of a fixed psi.
    pub fn freeze_shaping(&mut self) {
        if let Some(r) = &mut self.robust {
            r.set_frozen(true);
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// The corrected model state.
    pub fn state(&self) -> &MotionState {
        &self.state
    }

    pub fn model(&self) -> &Linkage {
        &self.model
    }

    /// The estimated force at the DOFs (N m): the carried correction `Qm`.
    pub fn force(&self) -> &[f64] {
        &self.force
    }

    /// The last innovation `o - h` (one per reading).
    pub fn innovation(&self) -> &[f64] {
        &self.innovation
    }

    /// The plant-noise variances of the DOF accelerations.
    pub fn plant_noise(&self) -> &[f64] {
        &self.sigma_p
    }

    /// The shaping weights psi (3g: position, velocity, acceleration).
    pub fn psi(&self) -> &[f64] {
        &self.psi
    }

    /// The diagonal of P (3g).
    pub fn covariance_diagonal(&self, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.p[(i, i)];
        }
    }

    pub fn sensors(&self) -> &SensorSet {
        &self.sensors
    }
}
