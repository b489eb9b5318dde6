//! The NEES/NIS accumulators and their chi-square bands (src/trust/
//! consistency.rs) on a linear Kalman filter, and the lost-track test
//! (src/trust/lost_track.rs) on the four-bar with accelerometers alone
//! (docs/ALGORITHMS.md, "Consistency: NEES and NIS", "Lost track").

use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Gaussian;
use mbkf::filter::KalmanFilter;
use mbkf::trust::consistency::{
    chi_square_quantile, inconsistency, normalized_squared, Accumulator, Averaged, NeesWorkspace,
};
use mbkf::trust::lost_track::{lost_track, DofSeries};
use nalgebra::{DMatrix, DVector};

#[path = "common/linear.rs"]
mod linear;
use linear::Linear;

/// Tabulated chi-square points (p, k, value) from the standard tables.
const TABLE: [(f64, f64, f64); 10] = [
    (0.975, 1.0, 5.0239),
    (0.025, 1.0, 0.000982),
    (0.975, 2.0, 7.3778),
    (0.025, 2.0, 0.0506),
    (0.975, 10.0, 20.4832),
    (0.025, 10.0, 3.2470),
    (0.975, 100.0, 129.5612),
    (0.025, 100.0, 74.2219),
    (0.975, 1000.0, 1089.5309),
    (0.025, 1000.0, 914.2572),
];

#[test]
fn the_chi_square_quantile_matches_the_tables() {
    for (p, k, value) in TABLE {
        // Exact for k <= 2; Wilson-Hilferty within 1 % at k = 10 and
        // 1e-4 from k = 100 (the bands' degrees of freedom).
        let tolerance = match k as usize {
            1 | 2 => 1e-3,
            10 => 1e-2,
            _ => 1e-4,
        };
        let q = chi_square_quantile(p, k);
        assert!(
            ((q - value) / value).abs() < tolerance,
            "chi2_{p}({k}) = {q}, tabulated {value}"
        );
    }
}

#[test]
fn the_band_of_an_average_is_the_quantiles_of_the_total_over_n() {
    let mut acc = Accumulator::default();
    for _ in 0..50 {
        acc.add(3.0, 3);
    }
    acc.add(f64::NAN, 3);
    let a = acc.averaged().unwrap();
    assert_eq!(a.samples, 50);
    assert_eq!(a.average, 3.0);
    assert!((a.lower - chi_square_quantile(0.025, 150.0) / 50.0).abs() < 1e-12);
    assert!((a.upper - chi_square_quantile(0.975, 150.0) / 50.0).abs() < 1e-12);
    // 150 degrees: the band is 3 (1 -+ 1.96 sqrt(2/150)) to about 1 %.
    assert!((a.lower - 3.0 * (1.0 - 1.96 * (2.0f64 / 150.0).sqrt())).abs() < 0.05);
    assert!(a.inside());
    assert!(Accumulator::default().averaged().is_none());
}

#[test]
fn the_normalized_squared_error_is_e_p_inverse_e() {
    let p = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
    let e = [0.3, -1.2];
    let v = DVector::from_column_slice(&e);
    let by_inverse = (v.transpose() * p.clone().try_inverse().unwrap() * &v)[(0, 0)];
    assert!((normalized_squared(&e, &p).unwrap() - by_inverse).abs() < 1e-12);
    assert!(normalized_squared(&e, &(-p)).is_none());
}

const DT: f64 = 0.01;
const Q: f64 = 1e-4;
const STD: [f64; 2] = [0.05, 0.1];
const P0: f64 = 1e-2;
const STEPS: usize = 400;

/// One run of the filter that assumes `q_scale Q` and `std_scale STD` on a
/// system with the true `Q` and `STD`: the NEES of each step and the
/// run's time-averaged NIS.
fn run_once(seed: u32, q_scale: f64, std_scale: f64) -> (Vec<f64>, Averaged) {
    let a = DMatrix::from_row_slice(
        3,
        3,
        &[
            1.0,
            DT,
            0.5 * DT * DT,
            -0.3 * DT,
            1.0 - 0.1 * DT,
            DT,
            0.0,
            0.0,
            1.0,
        ],
    );
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.2, 1.0, 0.0]);
    let mut noise = Gaussian::new(seed);
    let mut truth = DVector::from_fn(3, |_, _| P0.sqrt() * noise.sample());
    let assumed: Vec<f64> = STD.iter().map(|s| s * std_scale).collect();
    let model = Linear::new(&a, &c, &assumed, DVector::zeros(3));
    let p0 = DMatrix::identity(3, 3) * P0;
    let mut kf = KalmanFilter::new(model, (), p0, vec![Q * q_scale]);
    let r = DMatrix::from_diagonal(&DVector::from_iterator(2, assumed.iter().map(|s| s * s)));
    let mut q = DMatrix::zeros(3, 3);
    q[(2, 2)] = Q * q_scale;
    let (mut nees, mut nis) = (Vec::new(), Accumulator::default());
    for _ in 0..STEPS {
        truth = &a * truth;
        truth[2] += Q.sqrt() * noise.sample();
        let reading: Vec<f64> = (0..2)
            .map(|i| (&c * &truth)[i] + STD[i] * noise.sample())
            .collect();
        // S from the filter's covariance before the step (P- = A P A^T + Q).
        let p_prior = &a * kf.covariance() * a.transpose() + &q;
        let s = &c * p_prior * c.transpose() + &r;
        kf.step(Some(&reading)).unwrap();
        // The filter's own statistics (what a run accumulates) are S's.
        let own = kf.innovation_statistics().unwrap();
        let by_hand = normalized_squared(kf.innovation(), &s).unwrap();
        assert!((own.normalized - by_hand).abs() <= 1e-9 * (1.0 + by_hand));
        nis.add(own.normalized, own.dimension);
        // The run's NEES workspace (no allocation) against nalgebra's.
        let mut w = NeesWorkspace::new(3);
        for (i, e) in w.error_mut().iter_mut().enumerate() {
            *e = truth[i] - kf.model.xhat[i];
        }
        let e: Vec<f64> = (0..3).map(|i| truth[i] - kf.model.xhat[i]).collect();
        let by_hand = normalized_squared(&e, kf.covariance()).unwrap();
        let v = w.sample(kf.covariance()).unwrap();
        assert!((v - by_hand).abs() <= 1e-9 * (1.0 + by_hand));
        nees.push(v);
    }
    (nees, nis.averaged().unwrap())
}

const SEEDS: u32 = 40;

/// Over 40 seeds: the fraction of steps whose NEES averaged over the runs
/// is inside its band (the errors of one run are correlated in time, so
/// NEES is averaged over independent runs, Bar-Shalom ch. 5), and the
/// number of runs whose time-averaged NIS is inside (innovations are
/// white: one run's time average is the textbook test).
fn consistency_over_seeds(q_scale: f64, std_scale: f64) -> (f64, usize, Vec<Averaged>) {
    let mut per_step = vec![Accumulator::default(); STEPS];
    let mut nis_inside = 0;
    for seed in 1..=SEEDS {
        let (nees, nis) = run_once(seed, q_scale, std_scale);
        for (acc, v) in per_step.iter_mut().zip(nees) {
            acc.add(v, 3);
        }
        nis_inside += usize::from(nis.inside());
    }
    let averaged: Vec<Averaged> = per_step.iter().map(|a| a.averaged().unwrap()).collect();
    let inside = averaged.iter().filter(|a| a.inside()).count() as f64 / STEPS as f64;
    (inside, nis_inside, averaged)
}

#[test]
fn a_kalman_filter_with_the_true_noises_is_inside_its_bands() {
    // 95 % bands: about 38 of 40 runs and 95 % of the steps.
    let (nees, nis, _) = consistency_over_seeds(1.0, 1.0);
    assert!(nees >= 0.88, "NEES inside at {nees} of the steps");
    assert!(nis >= 33, "NIS inside for {nis} of 40 seeds");
}

#[test]
fn a_kalman_filter_with_noises_ten_times_too_large_or_small_is_outside() {
    for (scale, what) in [(10.0, "ten times too large"), (0.1, "ten times too small")] {
        // Standard deviations 10x: variances 100x.
        let (nees, nis, averaged) = consistency_over_seeds(scale * scale, scale);
        assert!(
            nees <= 0.05,
            "noises {what}: NEES inside at {nees} of the steps"
        );
        assert!(nis <= 2, "noises {what}: NIS inside for {nis} of 40 seeds");
        let last = averaged.last().unwrap();
        let side = if scale > 1.0 {
            last.average < last.lower
        } else {
            last.average > last.upper
        };
        assert!(side, "noises {what}: {last:?}");
        // The flag's reason says which side.
        let why = inconsistency(Some(last), None).expect("outside its band");
        let which = if scale > 1.0 { "below" } else { "above" };
        assert!(why.starts_with("NEES") && why.contains(which), "{why}");
    }
}

/// The four-bar with its accelerometers alone, errorEKF and DEKF: the
/// lost-track test on each method's recorded crank angle and variance,
/// and the run's flags (tests/flags.rs: over seeds, and the front ends).
#[test]
fn dekf_loses_the_four_bar_with_accelerometers_alone_and_error_ekf_does_not() {
    let sc = Scenario::from_json(
        r#"{"mechanism": "four-bar", "sensors": "accelerometers", "duration": 60, "warmup": 10,
            "methods": ["errorEKF", "DEKF"]}"#,
    )
    .unwrap();
    let result = run(&sc, 20_000, &mut NativeClock::default()).unwrap();
    let h = &result.history;
    let g = result.labels.dofs.len();
    let lost: Vec<bool> = h
        .methods
        .iter()
        .map(|m| {
            (0..g).any(|k| {
                let series = DofSeries {
                    dof: &result.labels.dofs[k],
                    angle: true,
                    time: &h.time,
                    truth: &h.truth.position[k],
                    estimate: &m.motion.position[k],
                    variance: &m.covariance[k],
                };
                let lost = lost_track(&series, sc.warmup);
                if let Some(l) = &lost {
                    println!("{}: {}", m.method.name(), l.reason);
                }
                lost.is_some()
            })
        })
        .collect();
    assert_eq!(lost, [false, true], "errorEKF, DEKF");
    // The run's flags are this test on the same series.
    let flagged: Vec<bool> = result.methods.iter().map(|m| m.lost_track()).collect();
    assert_eq!(flagged, lost, "the summaries' flags");
}
