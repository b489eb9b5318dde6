//! `innovation_statistics` of the total-state filters (src/filter/
//! extended.rs, unscented.rs, continuous/innovation.rs) on the linear
//! system of tests/common/linear.rs, against `S` built by hand from `P`,
//! `H` and `R` (docs/ALGORITHMS.md, "Consistency: NEES and NIS"); the
//! error-state filter's is pinned against the textbook filter in
//! tests/kalman.rs.

use mbkf::filter::extended::{DiscreteModel, ExtendedFilter};
use mbkf::filter::unscented::{UnscentedFilter, UnscentedModel, UnscentedParameters};
use mbkf::filter::{ContinuousFilter, ContinuousModel, CovarianceRule};
use mbkf::observers::InnovationStatistics;
use nalgebra::{DMatrix, DVector};

#[path = "common/linear.rs"]
mod linear;
use linear::{system, Textbook};

/// `x' = A x`, `y = C x` as a total-state model of each filter: `A` the
/// discrete transition (or, for the continuous filter, `dx/dt = A x`).
#[derive(Debug, Clone)]
struct Total {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    std: Vec<f64>,
}

impl Total {
    fn apply(m: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
        let v = m * DVector::from_column_slice(x);
        out.copy_from_slice(v.as_slice());
    }
}

impl DiscreteModel for Total {
    fn state_len(&self) -> usize {
        self.a.nrows()
    }
    fn reading_len(&self) -> usize {
        self.c.nrows()
    }
    fn reading_std(&self) -> &[f64] {
        &self.std
    }
    fn predict(&mut self, x: &mut [f64], f: &mut DMatrix<f64>) -> Result<(), String> {
        let before = x.to_vec();
        Total::apply(&self.a, &before, x);
        f.copy_from(&self.a);
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        Total::apply(&self.c, x, y);
        h.copy_from(&self.c);
        Ok(())
    }
}

impl UnscentedModel for Total {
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
        let before = x.to_vec();
        Total::apply(&self.a, &before, x);
        Ok(())
    }
    fn measure(&mut self, _point: usize, x: &[f64], y: &mut [f64]) -> Result<(), String> {
        Total::apply(&self.c, x, y);
        Ok(())
    }
}

impl ContinuousModel for Total {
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
        Total::apply(&self.a, x, f);
        jac.copy_from(&self.a);
        Ok(())
    }
    fn measure(&mut self, x: &[f64], y: &mut [f64], h: &mut DMatrix<f64>) -> Result<(), String> {
        Total::apply(&self.c, x, y);
        h.copy_from(&self.c);
        Ok(())
    }
}

const DT: f64 = 0.01;

/// Readings with a gap every 5th step in the second sensor and none at
/// every 7th step.
fn reading(k: usize) -> Option<Vec<f64>> {
    let t = k as f64 * DT;
    let mut y = vec![
        (3.0 * t).sin() + 0.03 * (37.0 * t).cos(),
        3.0 * (3.0 * t).cos(),
    ];
    if k % 5 == 0 {
        y[1] = f64::NAN;
    }
    (k % 7 != 0).then_some(y)
}

/// `tolerance`: relative, on `1 + |value|`.
fn assert_same(
    got: Option<InnovationStatistics>,
    want: Option<(f64, f64, usize)>,
    tolerance: f64,
    what: &str,
    k: usize,
) {
    match (got, want) {
        (None, None) => {}
        (Some(got), Some(want)) => {
            let close = |a: f64, b: f64| (a - b).abs() <= tolerance * (1.0 + b.abs());
            assert!(
                close(got.normalized, want.0) && close(got.log_det, want.1),
                "{what}, step {k}: {got:?}, by hand {want:?}"
            );
            assert_eq!(got.dimension, want.2, "{what}, step {k}");
        }
        other => panic!("{what}, step {k}: {other:?}"),
    }
}

fn textbook(q: &DMatrix<f64>) -> (Total, Textbook, DMatrix<f64>) {
    let (a, c, std) = system(DT);
    let p0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[0.5, 0.2, 0.1]));
    let r = DMatrix::from_diagonal(&DVector::from_iterator(2, std.iter().map(|s| s * s)));
    let book = Textbook::new(
        a.clone(),
        c.clone(),
        q.clone(),
        r,
        DVector::zeros(3),
        p0.clone(),
    );
    (Total { a, c, std }, book, p0)
}

fn plant_noise() -> DMatrix<f64> {
    DMatrix::from_row_slice(3, 3, &[1e-4, 0.0, 0.0, 0.0, 2e-4, 1e-5, 0.0, 1e-5, 0.4])
}

#[test]
fn the_extended_filters_statistics_are_its_s() {
    let q = plant_noise();
    let (model, mut book, p0) = textbook(&q);
    let mut filter = ExtendedFilter::new(model, vec![0.0; 3], p0, q, None).unwrap();
    for k in 1..=200 {
        let y = reading(k);
        filter.step(y.as_deref()).unwrap();
        book.step(y.as_deref());
        assert_same(
            filter.innovation_statistics(),
            book.statistics,
            1e-9,
            "ExtendedFilter",
            k,
        );
    }
}

/// For a linear model the UKF's `Pyy` is `C P- C^T + R` (and `P-`
/// `A P A^T + Q`): the textbook filter's `S`, to the sigma points'
/// round-off (alpha = 1e-3: the central weight is about -1e6).
#[test]
fn the_unscented_filters_statistics_are_its_pyy() {
    let q = plant_noise();
    let (model, mut book, p0) = textbook(&q);
    let params = UnscentedParameters::default();
    let mut filter = UnscentedFilter::new(model, vec![0.0; 3], p0, q, params).unwrap();
    for k in 1..=200 {
        let y = reading(k);
        filter.step(y.as_deref()).unwrap();
        book.step(y.as_deref());
        assert_same(
            filter.innovation_statistics(),
            book.statistics,
            1e-7,
            "UnscentedFilter",
            k,
        );
    }
}

/// The continuous filter's, at the discrete reading of variance `Rv`:
/// `nu = y - C x0 - dt C A x0`, `S = C P- C^T + Rv`,
/// `P- = P0 + dt (A P0 + P0 A^T + Qc)`, from the state and covariance
/// before each step.
#[test]
fn the_continuous_filters_statistics_are_the_discrete_readings() {
    let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, -0.4, 1.0, 0.0, 0.0, -0.1]);
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.2, 1.0, 0.0]);
    let (intensity, rv_std) = (vec![0.3, 0.5], vec![0.05, 0.2]);
    let qc = plant_noise();
    let p0 = DMatrix::from_diagonal(&DVector::from_column_slice(&[0.5, 0.2, 0.1]));
    let model = Total {
        a: a.clone(),
        c: c.clone(),
        std: intensity,
    };
    for rule in [CovarianceRule::Euler, CovarianceRule::Trapezoidal] {
        let mut filter = ContinuousFilter::new(
            model.clone(),
            vec![0.1, 0.0, 0.0],
            p0.clone(),
            qc.clone(),
            DT,
            rule,
        )
        .unwrap();
        assert!(filter.innovation_statistics().is_none());
        filter.set_reading_variance_std(&rv_std).unwrap();
        for k in 1..=200 {
            let y = reading(k);
            let x0 = DVector::from_column_slice(filter.state());
            let p = filter.covariance().clone();
            filter.step(y.as_deref()).unwrap();
            let want = y.as_ref().map(|y| {
                let rows: Vec<usize> = (0..2).filter(|&i| !y[i].is_nan()).collect();
                let p_minus = &p + DT * (&a * &p + &p * a.transpose() + &qc);
                let moved = &c * (&x0 + DT * &a * &x0);
                let ci = c.select_rows(&rows);
                let rv = DMatrix::from_diagonal(&DVector::from_iterator(
                    rows.len(),
                    rows.iter().map(|&i| rv_std[i] * rv_std[i]),
                ));
                let s = &ci * p_minus * ci.transpose() + rv;
                let nu = DVector::from_iterator(rows.len(), rows.iter().map(|&i| y[i] - moved[i]));
                let normalized = (nu.transpose() * s.clone().try_inverse().unwrap() * &nu)[(0, 0)];
                (normalized, s.determinant().ln(), rows.len())
            });
            assert_same(
                filter.innovation_statistics(),
                want,
                1e-9,
                "ContinuousFilter",
                k,
            );
        }
    }
}
