//! Memory: the runs' and the periodogram's peak allocations, measured
//! with a counting allocator, against their estimates
//! (docs/RELIABILITY.md, "Memory").

use mbkf::experiment::run::{run, NativeClock};
use mbkf::experiment::scenario::Scenario;
use mbkf::experiment::simulation::Setup;
use serde_json::json;

#[path = "common/results.rs"]
mod results;
use results::check_result;

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static ALLOCATOR: counting::Counting = counting::Counting;

/// Peak bytes during `run` above what was live before, and bytes the
/// `RunResult` keeps.
fn measure(s: &Scenario, max_points: usize) -> (f64, f64) {
    let before = counting::live();
    counting::reset_peak();
    let r = run(s, max_points, &mut NativeClock::default()).unwrap();
    let peak = (counting::peak() - before) as f64;
    let kept = (counting::live() - before) as f64;
    drop(r);
    (peak, kept)
}

fn scenario(mechanism: &str, sensors: &str, duration: f64) -> Scenario {
    Scenario::from_json(
        &json!({"mechanism": mechanism, "sensors": sensors, "duration": duration, "warmup": 1.0})
            .to_string(),
    )
    .unwrap()
}

/// Memory per simulated second at 200 Hz with all three methods, for each
/// mechanism: the slope between a 10 s and a 20 s run, the history kept
/// small (the intermediate trajectories and statistics) and full (every
/// step recorded, as for runs up to 200 s with the default 40,000 points).
/// `--nocapture` prints the table of docs/RELIABILITY.md.
#[test]
fn memory_per_simulated_second() {
    println!("| mechanism, sensors | peak, history capped (bytes/s) | peak, full history (bytes/s) | kept, full history (bytes/s) |");
    for (mechanism, sensors) in [
        ("four-bar", "encoder"),
        ("four-bar", "accelerometers"),
        ("five-bar", "encoder"),
        ("five-bar", "accelerometers"),
    ] {
        let (t1, t2) = (10.0, 20.0);
        let capped = |t| measure(&scenario(mechanism, sensors, t), 100);
        let full = |t| measure(&scenario(mechanism, sensors, t), 1_000_000);
        let ((p1, _), (p2, _)) = (capped(t1), capped(t2));
        let ((fp1, k1), (fp2, k2)) = (full(t1), full(t2));
        for (max_points, measured) in [(100, p2), (1_000_000, fp2)] {
            let estimate = Setup::new(&scenario(mechanism, sensors, t2))
                .unwrap()
                .memory_estimate(max_points) as f64;
            println!("  estimate {estimate:.0} B, measured {measured:.0} B ({mechanism}, {sensors}, {t2} s, {max_points} points)");
            assert!(
                measured <= estimate && estimate <= 2.5 * measured,
                "estimate {estimate} vs measured {measured}"
            );
        }
        let per = |a: f64, b: f64| (b - a) / (t2 - t1);
        let (peak, full_peak, kept) = (per(p1, p2), per(fp1, fp2), per(k1, k2));
        println!("| {mechanism}, {sensors} | {peak:.0} | {full_peak:.0} | {kept:.0} |");
        // Sized up front: a 1-hour run with a capped history stays small.
        // The periodogram holds up to 36 f64 per reading at its end (radix-4
        // and Bluestein: PERIODOGRAM_F64_PER_SAMPLE), some 80 of the 308 MB
        // of the largest preset run (five-bar, accelerometers).
        let hour = p2 + peak * (3600.0 - t2);
        assert!(
            hour < 320e6,
            "{mechanism}/{sensors}: a 1-hour run would peak at {:.0} MB",
            hour / 1e6
        );
        assert!(peak > 0.0 && full_peak >= peak && kept > 0.0);
    }
}

/// A smoothing run (the three paper methods, 20 s, every step recorded)
/// peaks within its estimate, which now holds the smoother's record and
/// the smoothed histories; the same run without smoothing holds less by
/// at least the record of one method (`SmootherRecord::bytes`).
#[test]
fn a_smoothing_run_stays_within_its_estimate() {
    use mbkf::filter::SmootherRecord;
    for (mechanism, sensors) in [("four-bar", "encoder"), ("five-bar", "accelerometers")] {
        let mut s = scenario(mechanism, sensors, 20.0);
        s.smooth = true;
        let (measured, _) = measure(&s, 1_000_000);
        let setup = Setup::new(&s).unwrap();
        let estimate = setup.memory_estimate(1_000_000) as f64;
        println!("  smoothing: estimate {estimate:.0} B, measured {measured:.0} B ({mechanism}, {sensors})");
        assert!(
            measured <= estimate && estimate <= 2.5 * measured,
            "{mechanism} {sensors}: estimate {estimate} vs measured {measured}"
        );
        s.smooth = false;
        let (plain, _) = measure(&s, 1_000_000);
        let (n, g) = (setup.model.n(), setup.model.g());
        // The errorEKF's record: 3g error states, n + 3g nominal values.
        let record = SmootherRecord::bytes(3 * g, n + 3 * g, setup.steps) as f64;
        assert!(
            measured - plain >= record,
            "{mechanism} {sensors}: smoothing added {} B, its record alone is {record} B",
            measured - plain
        );
    }
}

/// A 1-hour record at 200 Hz with the paper's three methods, smoothed:
/// within the run's memory limit on both presets (the estimate says so
/// before the run; `one_hour_three_methods` measures the unsmoothed run).
#[test]
fn an_hour_at_200_hz_smoothed_fits_the_limit() {
    use mbkf::experiment::simulation::MAX_RUN_BYTES;
    for mechanism in ["four-bar", "five-bar"] {
        let mut s = scenario(mechanism, "accelerometers", 3600.0);
        s.smooth = true;
        // Setup::new refuses a run whose estimate is over the limit.
        let setup = Setup::new(&s).expect("fits the limit");
        let estimate = setup.memory_estimate(mbkf::experiment::run::MAX_HISTORY_POINTS);
        println!(
            "{mechanism}, accelerometers, 3600 s smoothed: estimate {:.0} MB of {} MB",
            estimate as f64 / 1e6,
            MAX_RUN_BYTES >> 20
        );
    }
}

/// `PERIODOGRAM_F64_PER_SAMPLE` (the periodogram's share of the runs'
/// memory estimates) against the measured peak of
/// `cumulative_periodogram`: at the lengths where Bluestein's inner FFT is
/// largest relative to `N` (just above a power of two, where the bound is
/// tight) and at a power of two and a composite length.
#[test]
fn the_periodogram_stays_within_its_memory_bound() {
    use mbkf::experiment::evaluation::{cumulative_periodogram, PERIODOGRAM_F64_PER_SAMPLE};
    for n in [1025, 4097, 32_769, 4096, 36_000] {
        let x: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1000) as f64 * 1e-3).collect();
        let before = counting::live();
        counting::reset_peak();
        let p = cumulative_periodogram(&x).expect("a periodogram");
        let peak = (counting::peak() - before) as usize;
        drop(p);
        let bound = n * PERIODOGRAM_F64_PER_SAMPLE * std::mem::size_of::<f64>();
        println!(
            "N = {n}: peak {peak} B, {:.1} f64 per sample",
            peak as f64 / (8 * n) as f64
        );
        assert!(peak <= bound, "N = {n}: peak {peak} B > bound {bound} B");
        if (n - 1).is_power_of_two() {
            assert!(
                10 * peak > 9 * bound,
                "N = {n}: peak {peak} B, bound {bound} B: loose"
            );
        }
    }
}

/// The paper's 1-hour, 200 Hz run with the three methods (720,000 steps):
/// time and peak memory. Slow in the dev profile:
/// `cargo test --release --test memory one_hour -- --ignored --nocapture`.
#[test]
#[ignore]
fn one_hour_three_methods() {
    for mechanism in ["four-bar", "five-bar"] {
        let s = scenario(mechanism, "encoder", 3600.0);
        let t = std::time::Instant::now();
        let before = counting::live();
        counting::reset_peak();
        let r = run(
            &s,
            mbkf::experiment::run::MAX_HISTORY_POINTS,
            &mut NativeClock::default(),
        )
        .unwrap();
        let peak = counting::peak() - before;
        let kept = counting::live() - before;
        check_result(&r).unwrap();
        let estimate = Setup::new(&s)
            .unwrap()
            .memory_estimate(mbkf::experiment::run::MAX_HISTORY_POINTS);
        println!(
            "{mechanism}, encoder, 3600 s at 200 Hz, 3 methods: {:.1} s, peak {:.1} MB (estimate {:.1} MB), result {:.1} MB",
            t.elapsed().as_secs_f64(),
            peak as f64 / 1e6,
            estimate as f64 / 1e6,
            kept as f64 / 1e6
        );
        assert!(peak as usize <= estimate, "the estimate is an upper bound");
    }
}

/// Every method's step allocates nothing once the observer is built (the
/// filters preallocate their workspaces): over 200 steps after a warm-up
/// of 10, with readings and, every other step, without, the allocator's
/// peak never rises above what was live before. A `Vec` made and dropped
/// inside a step would raise it.
#[test]
fn no_method_allocates_in_a_step() {
    use mbkf::experiment::run::{OpenLoop, ThreeSimulations};
    use mbkf::experiment::simulation::Setup;
    use mbkf::observers::Method;
    // Encoders: the sets on which every method runs (CEKF's Euler covariance
    // fails on the gyroscope and accelerometer sets, docs/ALGORITHMS.md,
    // "CEKF and CEKF_TR").
    for (mechanism, sensors) in [("four-bar", "encoder"), ("five-bar", "encoder")] {
        let mut sc = scenario(mechanism, sensors, 2.0);
        sc.sample_every = 2;
        sc.filter.ml_window = 50;
        sc.filter.sh_window = 50;
        let setup = Setup::new(&sc).unwrap();
        let sims =
            ThreeSimulations::new(setup, 1, OpenLoop::Skip, &mut NativeClock::default()).unwrap();
        // Each method plain, and each smoothing method keeping its record
        // (preallocated for the run's steps).
        let smoothing = Method::all().filter(|m| m.smooths()).map(|m| (m, true));
        for (method, smooth) in Method::all().map(|m| (m, false)).chain(smoothing) {
            let mut obs = sims.observer(method).unwrap();
            if smooth {
                obs.keep_for_smoothing(210, method.name()).unwrap();
            }
            for k in 1..=10 {
                obs.step(sims.reading(k), method.name()).unwrap();
            }
            let before = counting::live();
            counting::reset_peak();
            for k in 11..=210 {
                obs.step(sims.reading(k), method.name()).unwrap();
            }
            assert_eq!(
                counting::peak(),
                before,
                "{} on {mechanism} {sensors} allocated in a step (keeping the smoother's record: {smooth})",
                method.name()
            );
        }
    }
}
