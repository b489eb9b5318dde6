//! A small linear system for the tests of the generic Kalman step: the
//! model as an error state ([`Linear`]), the textbook filter written
//! independently in plain nalgebra ([`Textbook`]) and the system itself
//! ([`system`]).
#![allow(dead_code)]

use mbkf::filter::ErrorStateModel;
use nalgebra::{DMatrix, DVector};
use std::ops::Range;

/// x_{k+1} = A x_k (+ plant noise), y = C x (+ reading noise), observed as
/// an error state: the nominal `xhat` moves by A, the error is absorbed.
#[derive(Debug, Clone)]
pub struct Linear {
    pub a: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub std: Vec<f64>,
    pub xhat: DVector<f64>,
    pub noise: Range<usize>,
}

impl Linear {
    /// `x' = A x`, `y = C x` with reading noise `std`, from `xhat`; the plant
    /// noise acts on the last state (the shape of [`system`]'s).
    pub fn new(a: &DMatrix<f64>, c: &DMatrix<f64>, std: &[f64], xhat: DVector<f64>) -> Self {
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

/// The textbook filter, with the last correction's `nu^T S^-1 nu`,
/// `ln det S` and reading count by the explicit inverse and determinant.
pub struct Textbook {
    pub a: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub q: DMatrix<f64>,
    pub r: DMatrix<f64>,
    pub x: DVector<f64>,
    pub p: DMatrix<f64>,
    pub statistics: Option<(f64, f64, usize)>,
}

impl Textbook {
    pub fn new(
        a: DMatrix<f64>,
        c: DMatrix<f64>,
        q: DMatrix<f64>,
        r: DMatrix<f64>,
        x: DVector<f64>,
        p: DMatrix<f64>,
    ) -> Self {
        Self {
            a,
            c,
            q,
            r,
            x,
            p,
            statistics: None,
        }
    }

    pub fn step(&mut self, y: Option<&[f64]>) {
        self.x = &self.a * &self.x;
        self.p = &self.a * &self.p * self.a.transpose() + &self.q;
        self.statistics = None;
        let Some(y) = y else { return };
        // Sensors without a reading (NaN) are left out.
        let rows: Vec<usize> = (0..y.len()).filter(|&i| !y[i].is_nan()).collect();
        let c = self.c.select_rows(&rows);
        let r = self.r.select_rows(&rows).select_columns(&rows);
        let y = DVector::from_iterator(rows.len(), rows.iter().map(|&i| y[i]));
        let s = &c * &self.p * c.transpose() + &r;
        let s_inverse = s.clone().try_inverse().expect("S invertible");
        let nu = &y - &c * &self.x;
        if !rows.is_empty() {
            let normalized = (nu.transpose() * &s_inverse * &nu)[(0, 0)];
            self.statistics = Some((normalized, s.determinant().ln(), rows.len()));
        }
        let k = &self.p * c.transpose() * s_inverse;
        self.x = &self.x + &k * nu;
        let i_kc = DMatrix::identity(self.x.len(), self.x.len()) - &k * &c;
        self.p = &i_kc * &self.p * i_kc.transpose() + &k * &r * k.transpose();
    }
}

/// A damped oscillator with a third, random-walk state (position, velocity,
/// acceleration-like), observed by two sensors.
pub fn system(dt: f64) -> (DMatrix<f64>, DMatrix<f64>, Vec<f64>) {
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
