//! `mbkf run`: the observers on one scenario (the default, a file or
//! standard input, with flags over it), as tables or JSON; optionally its
//! whole history and its readings as CSV files.

use super::failure::{Failure, Res};
use super::flags::{
    set_mechanism, set_sensors, FieldFlag, Given, MethodArg, Timing, METHOD, TIMING,
};
use super::history::{max_points, write_run_history};
use super::input::read_scenario;
use super::output::create;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::levels::{Level, PerLevel};
use mbkf::experiment::readings::write_readings;
use mbkf::experiment::result::MethodSummary;
use mbkf::experiment::run::{run_checked, NativeClock, OpenLoop, RunResult, ThreeSimulations};
use mbkf::experiment::scenario::Scenario;
use mbkf::study::units::DofUnits;
use mbkf::study::{self, corr4, markdown_table, sig3};
use mbkf::trust::consistency::Averaged;
use std::io::{self, Write};
use std::path::PathBuf;

// Macros, not consts: `mbkf run --help` shows the history columns after
// the examples (concat!).
macro_rules! examples {
    () => {
        "Examples:
  mbkf run                                        the paper's default scenario
  mbkf run --mechanism five-bar --sensors gyro-crank --method AerrorEKF_SH --json
  mbkf run --print-default-scenario > s.json      edit it, then: mbkf run s.json
  mbkf run - --duration 30 --warmup 5 < s.json    the scenario from standard input"
    };
}

macro_rules! history_columns {
    () => {
        "\
History CSV (--history FILE.csv): one row per integration step (t = 0, dt, 2 dt, ...), every \
series at every step, 'NaN' where a series has no value at a step (readings and innovations at \
steps without a reading, e.g. t = 0). Columns, in this order:
  t                               time (s)
  gt.<dof>.position               ground truth DOF angle (rad; a slider DOF's displacement, m)
  gt.<dof>.velocity               ground truth DOF angular velocity (rad/s; a slider DOF's, m/s)
  gt.<dof>.acceleration           ground truth DOF angular acceleration (rad/s^2; a slider DOF's, m/s^2)
  gt.<dof>.force                  reference force: the DOF torque the bad model needs to follow the ground truth (N m; a slider DOF's force, N)
  gt.q.<coordinate>               every natural coordinate of the ground truth (<point>.x, <point>.y in m; <dof>.angle in rad; <slider>.displacement in m)
  model.<dof>.position|velocity|acceleration   the model with errors, without observer
  model.q.<coordinate>            every natural coordinate of the model with errors
  reading.<j>                     the noisy reading of sensor j (0-based index in the sensor list; rad, rad/s, m or m/s^2)
then for each method run (<method> = errorEKF, AerrorEKF, AerrorEKF_SH):
  <method>.<dof>.position|velocity|acceleration   the observer's estimate
  <method>.<dof>.force            the estimated DOF force Qm (N m; N for a slider DOF)
  <method>.q.<coordinate>         the observer's natural coordinates
  <method>.innovation.<j>         innovation (reading minus prediction) of sensor j
  <method>.plantNoise.<dof>       plant-noise variance of the DOF acceleration (rad^2/s^4; m^2/s^4 for a slider DOF)
  <method>.psi.<dof>.<level>      shaping weight psi of the state <level> (position, velocity, acceleration) of <dof>
  <method>.P.<dof>.<level>        diagonal of the state covariance P for that state
with --smooth, after them for each method that has a smoother:
  <method>.smoothed.<dof>.position|velocity|acceleration|force   the fixed-interval smoother's estimate
  <method>.smoothed.P.<dof>.<level>   diagonal of the smoothed covariance
<dof> is the name of the DOF's bar (crank; left-crank, right-crank for the five-bar) or slider (piston on the offset-slider-crank)."
    };
}

pub const EXAMPLES: &str = examples!();
pub const LONG_HELP: &str = concat!(examples!(), "\n\n", history_columns!());

#[derive(Args)]
pub struct RunArgs {
    /// A scenario (JSON, camelCase keys; see --print-default-scenario); `-`: standard input. Flags override it.
    #[arg(value_name = "SCENARIO.json")]
    scenario: Option<PathBuf>,
    /// Preset mechanism: four-bar or five-bar (the paper's), pendulum, crank-rocker,
    /// heavy-five-bar, disc-crank-four-bar, watt-six-bar,
    /// slider-crank, offset-slider-crank (its DOF a slider's, in m) or inverted-slider-crank.
    #[arg(long, value_name = "M")]
    mechanism: Option<String>,
    /// Named sensor set: encoder, gyro-crank, gyro-coupler or accelerometers; piston (a linear encoder on each slider) on a slider preset.
    #[arg(long, value_name = "S")]
    sensors: Option<String>,
    #[command(flatten)]
    method: MethodArg,
    #[command(flatten)]
    timing: Timing,
    /// Integration step of the simulations and the observers (s) [default: 0.005, the paper's;
    /// `run SCENARIO.json`: the file's].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    dt: Option<f64>,
    /// ML window N (corrections) of AerrorEKF and AerrorEKF_SH.
    #[arg(long, value_name = "N")]
    ml_window: Option<usize>,
    /// Shaping-filter window n (innovations) of AerrorEKF_SH.
    #[arg(long, value_name = "n")]
    sh_window: Option<usize>,
    /// Seed of the sensor noise.
    #[arg(long, value_name = "K")]
    seed: Option<u32>,
    /// Also run the fixed-interval smoother of each method that has one (the error-state
    /// filters) and evaluate its estimates beside the filtered ones (scenario field `smooth`).
    #[arg(long)]
    smooth: bool,
    /// Print one JSON object {scenario, labels, methods: [{method, rmse, innovation, observerSeconds, smoothed?, ...}]}.
    #[arg(long)]
    json: bool,
    /// Write every history, every step, as CSV (columns: see `mbkf run --help`).
    #[arg(long, value_name = "FILE.csv")]
    history: Option<PathBuf>,
    /// Print the default scenario (JSON) and exit.
    #[arg(long)]
    print_default_scenario: bool,
    /// Write the run's readings as a readings CSV with its truth columns (input of `mbkf observe`).
    #[arg(long, value_name = "FILE.csv")]
    readings_out: Option<PathBuf>,
}

/// `run`'s own field flags (`--method`, `--duration`, `--warmup`: the groups').
const RUN: &[FieldFlag<RunArgs>] = &[
    FieldFlag {
        flag: "--mechanism",
        field: "mechanism",
        apply: |a, sc| set_mechanism(sc, a.mechanism.as_deref()),
    },
    FieldFlag {
        flag: "--sensors",
        field: "sensors",
        apply: |a, sc| set_sensors(sc, a.sensors.as_deref()),
    },
    FieldFlag {
        flag: "--dt",
        field: "dt",
        apply: |a, sc| Ok(a.dt.map(|dt| sc.dt = dt).is_some()),
    },
    FieldFlag {
        flag: "--ml-window",
        field: "filter.mlWindow",
        apply: |a, sc| Ok(a.ml_window.map(|n| sc.filter.ml_window = n).is_some()),
    },
    FieldFlag {
        flag: "--sh-window",
        field: "filter.shWindow",
        apply: |a, sc| Ok(a.sh_window.map(|n| sc.filter.sh_window = n).is_some()),
    },
    FieldFlag {
        flag: "--seed",
        field: "seed",
        apply: |a, sc| Ok(a.seed.map(|k| sc.seed = k).is_some()),
    },
];

/// The scenario of `run`: the file's (or the default) with the flags applied.
pub fn scenario(a: &RunArgs) -> Res<(Scenario, Given)> {
    let mut sc = match &a.scenario {
        Some(path) => read_scenario(path)?,
        None => Scenario::default(),
    };
    let mut given = Given::default();
    given.apply(RUN, a, &mut sc)?;
    given.apply(METHOD, &a.method, &mut sc)?;
    given.apply(TIMING, &a.timing, &mut sc)?;
    // A switch: it turns the field on and has no value to be bad.
    sc.smooth |= a.smooth;
    Ok((sc, given))
}

pub fn execute(a: RunArgs) -> Res<()> {
    if a.print_default_scenario {
        println!("{}", Scenario::default().to_json());
        return Ok(());
    }
    let (sc, given) = scenario(&a)?;
    // Check first (all problems at once) so that no file is created for
    // a bad scenario.
    let checked = CheckedScenario::new(&sc).map_err(|e| given.failure(e))?;
    let mut history_file = match &a.history {
        Some(path) => Some(create(path, "--history")?),
        None => None,
    };
    let mut readings_file = match &a.readings_out {
        Some(path) => Some(create(path, "--readings-out")?),
        None => None,
    };
    let progress = Progress::new(1, "run");
    let result = run_checked(
        checked.clone(),
        max_points(a.history.is_some()),
        OpenLoop::Simulate,
        &mut progress.piece(),
    );
    progress.finish();
    let result = result.map_err(|e| given.failure(e))?;
    if history_file.is_some() || readings_file.is_some() {
        let sims = simulations(checked)?;
        if let (Some(file), Some(path)) = (history_file.as_mut(), &a.history) {
            let fail =
                |e: io::Error| Failure::Numerical(format!("--history {}: {e}", path.display()));
            write_run_history(file, &result, &sims, &fail)?;
            file.flush().map_err(fail)?;
        }
        if let (Some(file), Some(path)) = (readings_file.as_mut(), &a.readings_out) {
            let fail = |e: io::Error| {
                Failure::Numerical(format!("--readings-out {}: {e}", path.display()))
            };
            write_readings(file, &sims, true).map_err(fail)?;
            file.flush().map_err(fail)?;
        }
    }
    super::trust::print_run(a.json, &result, || table(&result))?;
    // The others' results are printed; the exit code says one failed.
    match result.failures.first() {
        None => Ok(()),
        Some(f) => Err(Failure::Numerical(format!(
            "{} at t = {:.3} s: {}{}",
            f.method.name(),
            f.time,
            f.reason,
            if result.failures.len() > 1 {
                format!(
                    " (and {} more failures, listed above)",
                    result.failures.len() - 1
                )
            } else {
                String::new()
            }
        ))),
    }
}

/// The run's ground truth and readings once more (the core's history does
/// not keep the readings): the same seeded draw on the same ground truth,
/// so the same numbers.
fn simulations(setup: CheckedScenario) -> Res<ThreeSimulations> {
    let stride = setup.steps.max(1);
    Ok(ThreeSimulations::new(
        setup,
        stride,
        OpenLoop::Skip,
        &mut NativeClock::default(),
    )?)
}

fn table(r: &RunResult) -> String {
    let sc = &r.scenario;
    let mut out = format!(
        "{} with sensors {} ({}), {} s at dt = {} s, statistics over t >= {} s, seed {}\n\n",
        study::mechanism_name(sc),
        study::sensors_name(sc),
        r.labels.sensors.join(", "),
        sc.duration,
        sc.dt,
        sc.warmup,
        sc.seed
    );
    out.push_str(&rmse_table(r));
    out.push_str(&smoothed_table(r));
    out.push_str(&whiteness_and_cost_tables(r));
    out.push_str(&constraint_residual_table(r));
    out.push_str(&consistency_table(r));
    if !r.failures.is_empty() {
        out.push_str("\nFailed (the other methods' results above are kept)\n\n");
        let header: Vec<String> = ["method", "time (s)", "reason"]
            .iter()
            .map(|h| h.to_string())
            .collect();
        let body: Vec<Vec<String>> = r
            .failures
            .iter()
            .map(|f| {
                vec![
                    f.method.name().to_string(),
                    format!("{:.3}", f.time),
                    f.reason.clone(),
                ]
            })
            .collect();
        out.push_str(&markdown_table(&header, &body));
    }
    out
}

/// The RMSE of every method and DOF at every level (`run`'s table, and
/// `observe`'s with truth columns).
pub fn rmse_table(r: &RunResult) -> String {
    let units = DofUnits::of_labels(&r.labels);
    let mut header: Vec<String> = vec!["method".into(), "DOF".into()];
    header.extend(Level::ALL.iter().map(|&l| units.heading(l)));
    let mut body = Vec::new();
    for m in &r.methods {
        for i in 0..r.labels.dofs.len() {
            let mut row = vec![method_cell(m), units.dof_cell(i, &r.labels.dofs[i])];
            row.extend(Level::ALL.iter().map(|&l| {
                if m.rmse.estimates(l) {
                    sig3(m.rmse.level(l)[i])
                } else {
                    NOT_ESTIMATED_CELL.to_string()
                }
            }));
            body.push(row);
        }
    }
    let mut out = String::from("RMSE\n\n");
    out.push_str(&markdown_table(&header, &body));
    if r.methods.iter().any(|m| m.lost_track()) {
        out.push_str(&format!(
            "\n{LOST_TRACK_MARK}: the method lost track (below, Consistency): its figures are not a working observer's\n"
        ));
    }
    if r.methods.iter().any(|m| !m.rmse.not_estimated.is_empty()) {
        out.push_str(&format!(
            "\n{NOT_ESTIMATED_CELL}: not estimated by the method (no force states)\n"
        ));
    }
    out
}

/// The smoothed estimates' RMSE and its ratio to the filtered one, per
/// method, DOF and level, when the scenario smooths; which methods have no
/// smoother. Empty otherwise.
pub fn smoothed_table(r: &RunResult) -> String {
    if !r.scenario.smooth {
        return String::new();
    }
    let units = DofUnits::of_labels(&r.labels);
    let mut header: Vec<String> = vec!["method".into(), "DOF".into()];
    header.extend(Level::ALL.iter().map(|&l| units.heading(l)));
    header.push("backward pass (s)".into());
    let mut body = Vec::new();
    for m in &r.methods {
        let Some(s) = &m.smoothed else { continue };
        for i in 0..r.labels.dofs.len() {
            let mut row = vec![
                m.method.name().to_string(),
                units.dof_cell(i, &r.labels.dofs[i]),
            ];
            row.extend(Level::ALL.iter().map(|&l| {
                if s.rmse.estimates(l) {
                    let (smoothed, filtered) = (s.rmse.level(l)[i], m.rmse.level(l)[i]);
                    // NaN: the recorded readings have no truth for it.
                    if smoothed.is_nan() || filtered.is_nan() {
                        sig3(smoothed)
                    } else {
                        format!("{} ({:.2}x)", sig3(smoothed), smoothed / filtered)
                    }
                } else {
                    NOT_ESTIMATED_CELL.to_string()
                }
            }));
            row.push(if i == 0 {
                format!("{:.3}", s.seconds)
            } else {
                String::new()
            });
            body.push(row);
        }
    }
    let mut out = String::from(
        "\nSmoothed RMSE (fixed-interval smoother; in parentheses: smoothed / filtered)\n\n",
    );
    out.push_str(&markdown_table(&header, &body));
    let without: Vec<&str> = r
        .methods
        .iter()
        .filter(|m| m.smoothed.is_none())
        .map(|m| m.method.name())
        .collect();
    if !without.is_empty() {
        out.push_str(&format!(
            "\nno smoother (filtered only): {}\n",
            without.join(", ")
        ));
    }
    out
}

/// What the methods that enforce the constraints as measurements (SCKF)
/// leave of them; empty when no such method ran.
pub fn constraint_residual_table(r: &RunResult) -> String {
    let body: Vec<Vec<String>> = r
        .methods
        .iter()
        .filter_map(|m| {
            m.constraint_residual.map(|c| {
                vec![
                    m.method.name().to_string(),
                    sig3(c.position_max),
                    sig3(c.position_rms),
                    sig3(c.velocity_max),
                    sig3(c.velocity_rms),
                ]
            })
        })
        .collect();
    if body.is_empty() {
        return String::new();
    }
    let header: Vec<String> = [
        "method",
        "max abs Phi",
        "RMS Phi",
        "max abs Phi_q qd",
        "RMS Phi_q qd",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut out = String::from("\nConstraint residual after each step (t >= warmup)\n\n");
    out.push_str(&markdown_table(&header, &body));
    out
}

/// What marks a method that lost track in the tables.
pub const LOST_TRACK_MARK: &str = "(lost track)";

/// A method's name, marked when it lost track.
fn method_cell(m: &MethodSummary) -> String {
    if m.lost_track() {
        format!("{} {LOST_TRACK_MARK}", m.method.name())
    } else {
        m.method.name().to_string()
    }
}

/// Every method's time-averaged NEES and NIS with their 95 % bands and its
/// flags, the flags' reasons below (docs/ALGORITHMS.md, "Consistency: NEES
/// and NIS" and "Lost track"); `run`'s and `observe`'s.
pub fn consistency_table(r: &RunResult) -> String {
    let averaged = |a: &Option<Averaged>| {
        a.as_ref().map_or("—".to_string(), |a| {
            format!("{} [{}, {}]", sig3(a.average), sig3(a.lower), sig3(a.upper))
        })
    };
    let header: Vec<String> = ["method", "NEES [95% band]", "NIS [95% band]", "flags"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut reasons = Vec::new();
    let body: Vec<Vec<String>> = r
        .methods
        .iter()
        .map(|m| {
            let mut flags = Vec::new();
            if let Some(l) = &m.flags.lost_track {
                flags.push("lost track");
                reasons.push(format!("{} lost track: {}", m.method.name(), l.reason));
            }
            if let Some(why) = &m.flags.inconsistent {
                flags.push("inconsistent");
                reasons.push(format!("{} inconsistent: {why}", m.method.name()));
            }
            vec![
                m.method.name().to_string(),
                averaged(&m.consistency.nees),
                averaged(&m.consistency.nis),
                if flags.is_empty() {
                    "none".into()
                } else {
                    flags.join(", ")
                },
            ]
        })
        .collect();
    let mut out =
        String::from("\nConsistency (t >= warmup; NEES on the DOF blocks, — without a truth)\n\n");
    out.push_str(&markdown_table(&header, &body));
    if !reasons.is_empty() {
        out.push('\n');
        for reason in reasons {
            out.push_str(&format!("- {reason}\n"));
        }
    }
    out
}

/// A table's cell for a level the method does not estimate.
pub const NOT_ESTIMATED_CELL: &str = "—";

/// The innovation whiteness and the cost of every method.
pub fn whiteness_and_cost_tables(r: &RunResult) -> String {
    let mut out = String::new();
    let header: Vec<String> = [
        "method",
        "sensor",
        "lag-1 autocorrelation",
        "KS distance",
        "95% band",
        "white?",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut body = Vec::new();
    for m in &r.methods {
        let w = &m.innovation;
        for (j, s) in r.labels.sensors.iter().enumerate() {
            body.push(vec![
                m.method.name().into(),
                s.clone(),
                corr4(w.lag1_autocorrelation[j]),
                sig3(w.ks_distance[j]),
                sig3(w.band[j]),
                if w.ks_distance[j] <= w.band[j] {
                    "yes".into()
                } else {
                    "no".into()
                },
            ]);
        }
    }
    out.push_str("\nInnovation whiteness\n\n");
    out.push_str(&markdown_table(&header, &body));
    let header: Vec<String> = ["method", "observer time (s)", "ratio to errorEKF"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let body: Vec<Vec<String>> = r
        .methods
        .iter()
        .map(|m| {
            vec![
                m.method.name().into(),
                format!("{:.3}", m.observer_seconds),
                m.cost_ratio.map_or("—".into(), |x| format!("{x:.2}")),
            ]
        })
        .collect();
    out.push_str("\nCost\n\n");
    out.push_str(&markdown_table(&header, &body));
    out
}
