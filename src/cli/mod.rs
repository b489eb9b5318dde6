//! The `mbkf` command-line tool: simulate a linkage, run the observers on a
//! scenario, and reproduce the paper's studies (Sections 3.1 and 3.2).
//!
//! Exit codes: 0 success, 2 bad input (the message names the field or the
//! flag), 1 numerical failure (the message names the method and the time).

use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mbkf::experiment::columns::history_columns;
use mbkf::experiment::run::{run, History, Monitor, RunResult};
use mbkf::experiment::scenario::{parse_located, Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::{readings, simulate, Setup};
use mbkf::filter::{Method, ShapingRule, PAPER_METHODS};
use mbkf::model::linkage::{presets, LinkageDescription};
use mbkf::model::sensors::{SensorSpec, ENCODER_STD, SET_NAMES};
use mbkf::study::{
    self, corr4, markdown_table, seeds, sig3, PaperReference, PaperStudy, ReferenceSweep, Sweep,
    SWEEP_ML, SWEEP_SH,
};
use rayon::prelude::*;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

mod flags;
mod observe;
#[cfg(test)]
mod tests;

use flags::{FieldFlag, Given, MethodArg, SeedsArg, Timing, METHOD, TIMING};

// A macro, not a const: `mbkf run --help` shows it after the examples (concat!).
macro_rules! history_columns {
    () => {
        "\
History CSV (--history FILE.csv): one row per integration step (t = 0, dt, 2 dt, ...), every \
series at every step, 'NaN' where a series has no value at a step (readings and innovations at \
steps without a reading, e.g. t = 0). Columns, in this order:
  t                               time (s)
  gt.<dof>.position               ground truth DOF angle (rad)
  gt.<dof>.velocity               ground truth DOF angular velocity (rad/s)
  gt.<dof>.acceleration           ground truth DOF angular acceleration (rad/s^2)
  gt.<dof>.force                  reference force: the DOF torque the bad model needs to follow the ground truth (N m)
  gt.q.<coordinate>               every natural coordinate of the ground truth (<point>.x, <point>.y in m; <dof>.angle in rad)
  model.<dof>.position|velocity|acceleration   the model with errors, without observer
  model.q.<coordinate>            every natural coordinate of the model with errors
  reading.<j>                     the noisy reading of sensor j (0-based index in the sensor list; rad, rad/s or m/s^2)
then for each method run (<method> = errorEKF, AerrorEKF, AerrorEKF_SH):
  <method>.<dof>.position|velocity|acceleration   the observer's estimate
  <method>.<dof>.force            the estimated DOF force Qm (N m)
  <method>.q.<coordinate>         the observer's natural coordinates
  <method>.innovation.<j>         innovation (reading minus prediction) of sensor j
  <method>.plantNoise.<dof>       plant-noise variance of the DOF acceleration (rad^2/s^4)
  <method>.psi.<dof>.<level>      shaping weight psi of the state <level> (position, velocity, acceleration) of <dof>
  <method>.P.<dof>.<level>        diagonal of the state covariance P for that state
<dof> is the name of the DOF's bar (crank; left-crank, right-crank for the five-bar)."
    };
}

#[derive(Parser)]
#[command(
    name = "mbkf",
    version,
    about = "State and force observers (errorEKF, AerrorEKF, AerrorEKF_SH) on planar multibody linkages",
    long_about = "State and force observers (errorEKF, AerrorEKF, AerrorEKF_SH) on planar multibody linkages: \
the three-simulation method of Rodriguez, Sanjurjo and Naya (Sensors 2025).\n\n\
Exit codes: 0 success, 2 bad input (the message names the field), 1 numerical failure.\n\n\
A file argument `-` is standard input.",
    after_help = "Examples:\n  \
mbkf run                                   the paper's default scenario, as a table\n  \
mbkf run --print-default-scenario > s.json && mbkf run s.json\n  \
mbkf run - < s.json                        the scenario from standard input\n  \
mbkf completions bash > ~/.local/share/bash-completion/completions/mbkf"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a linkage (ground truth or model with errors) and print its trajectory.
    #[command(after_help = SIMULATE_EXAMPLES)]
    Simulate(SimulateArgs),
    /// Run the observers on a scenario (the paper's default: four-bar, encoder, its three methods, 180 s).
    #[command(after_help = RUN_EXAMPLES, after_long_help = RUN_LONG_HELP)]
    Run(RunArgs),
    /// The comparison of the paper's Section 3.2: 2 mechanisms x 4 sensor sets x 3 methods.
    #[command(after_help = PAPER_EXAMPLES)]
    Paper(PaperArgs),
    /// The window study of the paper's Section 3.1 (Tables 4-5): SH {50,250,500,750} x ML {50,250,500}.
    #[command(after_help = SWEEP_EXAMPLES)]
    Sweep(SweepArgs),
    /// Run the scenario's methods on recorded readings (CSV): a real mechanism's sensors.
    #[command(after_long_help = observe::READINGS_FORMAT)]
    Observe(observe::ObserveArgs),
    /// Print the JSON Schema of the scenario format (docs/scenario.schema.json).
    #[command(after_help = SCHEMA_EXAMPLES)]
    Schema,
    /// Print a shell completion script.
    #[command(after_help = COMPLETIONS_EXAMPLES)]
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

const SIMULATE_EXAMPLES: &str = "Examples:
  mbkf simulate --mechanism four-bar --model gt --duration 10 > gt.csv
  mbkf simulate --linkage my-linkage.json --duration 5 --format json
  cat my-linkage.json | mbkf simulate --linkage - --duration 5";

macro_rules! run_examples {
    () => {
        "Examples:
  mbkf run                                        the paper's default scenario
  mbkf run --mechanism five-bar --sensors gyro-crank --method AerrorEKF_SH --json
  mbkf run --print-default-scenario > s.json      edit it, then: mbkf run s.json
  mbkf run - --duration 30 --warmup 5 < s.json    the scenario from standard input"
    };
}
const RUN_EXAMPLES: &str = run_examples!();
const RUN_LONG_HELP: &str = concat!(run_examples!(), "\n\n", history_columns!());

const PAPER_EXAMPLES: &str = "Examples:
  mbkf paper > comparison.md
  mbkf paper --duration 60 --warmup 10 --json";

const SWEEP_EXAMPLES: &str = "Examples:
  mbkf sweep --mechanism four-bar --sensors encoder
  mbkf sweep --mechanism five-bar --sensors gyro-crank --duration 60 --warmup 10 --json";

const SCHEMA_EXAMPLES: &str = "Examples:
  mbkf schema > scenario.schema.json
  In a scenario file, editors that read JSON Schema (VS Code: \"json.schemas\") can map
  *.scenario.json to it for completion and range checks.";

const COMPLETIONS_EXAMPLES: &str = "Examples:
  mbkf completions bash > ~/.local/share/bash-completion/completions/mbkf
  mbkf completions zsh > ~/.zfunc/_mbkf
  mbkf completions fish > ~/.config/fish/completions/mbkf.fish";

#[derive(Clone, Copy, ValueEnum)]
enum ModelKind {
    /// The mechanism as specified (ground truth).
    Gt,
    /// The model with the scenario's default errors: gravity +1 m/s^2, initial angles +pi/16.
    Bad,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Csv,
    Json,
}

#[derive(Args)]
struct SimulateArgs {
    /// Preset mechanism: four-bar or five-bar.
    #[arg(long, default_value = "four-bar", conflicts_with = "linkage")]
    mechanism: String,
    /// Which simulation.
    #[arg(long, value_enum, default_value = "gt")]
    model: ModelKind,
    /// Simulated time (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    duration: f64,
    /// Integration step (s).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.005,
        allow_negative_numbers = true
    )]
    dt: f64,
    /// Output format. CSV columns: t,theta1,omega1,alpha1[,theta2,omega2,alpha2],<point>x,<point>y,...,energy
    /// (the DOF angles, velocities and accelerations, the x,y of each moving point in description
    /// order, lower-case names, then the mechanical energy in J). JSON: one object of arrays with the same keys.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// A linkage description (JSON: points, bars, dofs) instead of a preset; `-`: standard input.
    #[arg(long, value_name = "FILE.json")]
    linkage: Option<PathBuf>,
}

/// `simulate`'s field flags; the rest of its scenario is placeholders.
const SIMULATE: &[FieldFlag<SimulateArgs>] = &[
    FieldFlag {
        flag: "--duration",
        field: "duration",
        apply: |a, sc| {
            sc.duration = a.duration;
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--dt",
        field: "dt",
        apply: |a, sc| {
            sc.dt = a.dt;
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--mechanism",
        field: "mechanism",
        apply: |a, sc| {
            if a.linkage.is_some() {
                return Ok(false);
            }
            check_mechanism("--mechanism", &a.mechanism)?;
            sc.mechanism = Mechanism::Preset(a.mechanism.clone());
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--linkage",
        field: "mechanism",
        apply: |a, sc| {
            let Some(path) = &a.linkage else {
                return Ok(false);
            };
            sc.mechanism = Mechanism::Custom(Box::new(read_linkage(path)?));
            Ok(true)
        },
    },
];

#[derive(Args)]
struct RunArgs {
    /// A scenario (JSON, camelCase keys; see --print-default-scenario); `-`: standard input. Flags override it.
    #[arg(value_name = "SCENARIO.json")]
    scenario: Option<PathBuf>,
    /// Preset mechanism: four-bar or five-bar.
    #[arg(long, value_name = "M")]
    mechanism: Option<String>,
    /// Named sensor set: encoder, gyro-crank, gyro-coupler or accelerometers.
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
    /// Print one JSON object {scenario, labels, methods: [{method, rmse, innovation, observerSeconds, ...}]}.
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
        apply: |a, sc| {
            let Some(m) = &a.mechanism else {
                return Ok(false);
            };
            check_mechanism("--mechanism", m)?;
            sc.mechanism = Mechanism::Preset(m.clone());
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--sensors",
        field: "sensors",
        apply: |a, sc| {
            let Some(s) = &a.sensors else {
                return Ok(false);
            };
            check_sensors("--sensors", s)?;
            sc.sensors = Sensors::Named(s.clone());
            Ok(true)
        },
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

#[derive(Args)]
struct PaperArgs {
    /// Print JSON {rows: [{mechanism, sensors, method, dofs, sensorLabels, summary}], paperReference}.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    timing: Timing,
    #[command(flatten)]
    seeds: SeedsArg,
    /// Shaping rule of AerrorEKF_SH: paper (default) or robust; with --seeds also a list
    /// (paper,robust: AerrorEKF_SH once per rule).
    #[arg(long, value_name = "RULE")]
    shaping_rule: Option<String>,
    #[command(flatten)]
    method: MethodArg,
}

/// `paper`'s own field flag: the first rule (a list runs once per rule).
const PAPER: &[FieldFlag<PaperArgs>] = &[FieldFlag {
    flag: "--shaping-rule",
    field: "filter.shapingRule",
    apply: |a, sc| {
        let Some(t) = &a.shaping_rule else {
            return Ok(false);
        };
        sc.filter.shaping_rule = parse_rules(t)?[0];
        Ok(true)
    },
}];

#[derive(Args)]
struct SweepArgs {
    /// Preset mechanism: four-bar or five-bar.
    #[arg(long, value_name = "M")]
    mechanism: String,
    /// Named sensor set: encoder, gyro-crank, gyro-coupler or accelerometers.
    #[arg(long, value_name = "S")]
    sensors: String,
    /// Print JSON {scenario, dofs, sensorLabels, shWindows, mlWindows, cells, errorEkf, paperReference}.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    timing: Timing,
    #[command(flatten)]
    seeds: SeedsArg,
    /// Shaping rule of AerrorEKF_SH: paper (default) or robust.
    #[arg(long, value_name = "RULE")]
    shaping_rule: Option<String>,
}

/// `sweep`'s own field flags (its windows are the study's, not flags).
const SWEEP: &[FieldFlag<SweepArgs>] = &[
    FieldFlag {
        flag: "--mechanism",
        field: "mechanism",
        apply: |a, sc| {
            check_mechanism("--mechanism", &a.mechanism)?;
            sc.mechanism = Mechanism::Preset(a.mechanism.clone());
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--sensors",
        field: "sensors",
        apply: |a, sc| {
            check_sensors("--sensors", &a.sensors)?;
            sc.sensors = Sensors::Named(a.sensors.clone());
            Ok(true)
        },
    },
    FieldFlag {
        flag: "--shaping-rule",
        field: "filter.shapingRule",
        apply: |a, sc| {
            let Some(t) = &a.shaping_rule else {
                return Ok(false);
            };
            let rules = parse_rules(t)?;
            if rules.len() > 1 {
                return Err(Failure::Input(
                    "--shaping-rule: give one rule for a sweep".into(),
                ));
            }
            sc.filter.shaping_rule = rules[0];
            Ok(true)
        },
    },
];

/// Why the tool stops: bad input (exit 2) or a failure (exit 1).
enum Failure {
    Input(String),
    Numerical(String),
    /// stdout was closed (e.g. `| head`): stop quietly.
    Closed,
}

impl From<mbkf::Error> for Failure {
    fn from(e: mbkf::Error) -> Self {
        match e {
            mbkf::Error::Invalid(_) | mbkf::Error::Parse(_) => Failure::Input(e.to_string()),
            mbkf::Error::Numerical { .. } | mbkf::Error::Cancelled => {
                Failure::Numerical(e.to_string())
            }
        }
    }
}

fn output_error(e: io::Error) -> Failure {
    if e.kind() == io::ErrorKind::BrokenPipe {
        Failure::Closed
    } else {
        Failure::Numerical(format!("writing the output: {e}"))
    }
}

type Res<T> = std::result::Result<T, Failure>;

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(a) => cmd_simulate(a),
        Command::Run(a) => cmd_run(a),
        Command::Paper(a) => cmd_paper(a),
        Command::Sweep(a) => cmd_sweep(a),
        Command::Observe(a) => observe::cmd_observe(a),
        Command::Schema => cmd_schema(),
        Command::Completions { shell } => cmd_completions(shell),
    };
    match result {
        Ok(()) | Err(Failure::Closed) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Numerical(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

fn cmd_schema() -> Res<()> {
    print(
        true,
        &mbkf::experiment::scenario::json_schema(),
        String::new,
    )
}

fn cmd_completions(shell: clap_complete::Shell) -> Res<()> {
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    clap_complete::generate(shell, &mut Cli::command(), "mbkf", &mut out);
    out.flush().map_err(output_error)
}

// -- input ---------------------------------------------------------------

fn check_mechanism(flag: &str, name: &str) -> Res<()> {
    if presets::NAMES.contains(&name) {
        Ok(())
    } else {
        Err(Failure::Input(format!(
            "{flag}: unknown mechanism \"{name}\"; presets are {}",
            presets::NAMES.join(", ")
        )))
    }
}

fn check_sensors(flag: &str, name: &str) -> Res<()> {
    if SET_NAMES.contains(&name) {
        Ok(())
    } else {
        Err(Failure::Input(format!(
            "{flag}: unknown sensor set \"{name}\"; sets are {}",
            SET_NAMES.join(", ")
        )))
    }
}

fn parse_methods(text: &str) -> Res<Vec<Method>> {
    if text == "all" {
        return Ok(Method::all().collect());
    }
    if text == "paper" {
        return Ok(PAPER_METHODS.to_vec());
    }
    let names = Method::names;
    text.split(',')
        .map(|s| {
            Method::from_name(s.trim()).ok_or_else(|| {
                Failure::Input(format!(
                    "--method: unknown method \"{}\"; methods are {} (or all, or paper)",
                    s.trim(),
                    names()
                ))
            })
        })
        .collect()
}

/// `-` is standard input (the Unix convention for a file argument).
fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// How messages name a file argument.
fn shown(path: &Path) -> String {
    if is_stdin(path) {
        "(standard input)".into()
    } else {
        path.display().to_string()
    }
}

fn read_text(path: &Path, what: &str) -> Res<String> {
    let fail = |e: io::Error| Failure::Input(format!("{what} {}: cannot read: {e}", shown(path)));
    if is_stdin(path) {
        let mut text = String::new();
        io::stdin().lock().read_to_string(&mut text).map_err(fail)?;
        Ok(text)
    } else {
        std::fs::read_to_string(path).map_err(fail)
    }
}

// -- progress ------------------------------------------------------------

/// A progress bar on stderr, shown once the work has taken a second
/// (indicatif hides it when stderr is not a terminal). Clones share the
/// bar; each clone reports the fraction of its own piece of the work.
#[derive(Clone)]
struct Progress {
    bar: ProgressBar,
    start: Instant,
    shown: Arc<AtomicBool>,
    /// Units of this piece (the bar counts pieces x UNITS).
    last: u64,
}

const UNITS: u64 = 1000;

impl Progress {
    fn new(pieces: usize, prefix: &str) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(pieces as u64 * UNITS),
            ProgressDrawTarget::hidden(),
        );
        if let Ok(style) =
            ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {elapsed} {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(prefix.to_string());
        Self {
            bar,
            start: Instant::now(),
            shown: Arc::new(AtomicBool::new(false)),
            last: 0,
        }
    }

    /// A monitor of one more piece of the work.
    fn piece(&self) -> Self {
        Self {
            last: 0,
            ..self.clone()
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Monitor for Progress {
    fn progress(&mut self, fraction: f64, stage: &str) -> bool {
        let units = (fraction.clamp(0.0, 1.0) * UNITS as f64) as u64;
        if units > self.last {
            self.bar.inc(units - self.last);
            self.last = units;
        }
        if !self.shown.load(Ordering::Relaxed) && self.start.elapsed() > Duration::from_secs(1) {
            self.shown.store(true, Ordering::Relaxed);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        self.bar.set_message(stage.to_string());
        true
    }

    fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

// -- simulate ------------------------------------------------------------

/// An object of named arrays, keys in order.
struct Columns<'a>(&'a [(String, Vec<f64>)]);

impl Serialize for Columns<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// A linkage description file (`--linkage`), its problems located in it.
fn read_linkage(path: &Path) -> Res<LinkageDescription> {
    let text = read_text(path, "--linkage")?;
    parse_located(&text, "after the linkage: ")
        .map_err(|e| Failure::Input(format!("--linkage {}: {e}", shown(path))))
}

/// The scenario `simulate` validates and builds its linkages from: the
/// mechanism, the default model errors, dt and the duration; the filter
/// fields are placeholders.
fn simulate_scenario(a: &SimulateArgs) -> Res<(Scenario, Given)> {
    let mut sc = Scenario {
        warmup: 0.0,
        ..Scenario::default()
    };
    let mut given = Given::default();
    given.apply(SIMULATE, a, &mut sc)?;
    sc.sensors = Sensors::Custom(vec![SensorSpec::Encoder {
        dof: 0,
        std: ENCODER_STD,
    }]);
    sc.filter.ml_window = 2;
    sc.filter.sh_window = 2;
    if matches!(sc.mechanism, Mechanism::Custom(_)) {
        sc.filter.plant_noise = Some(1.0);
    }
    Ok((sc, given))
}

fn cmd_simulate(a: SimulateArgs) -> Res<()> {
    let (sc, given) = simulate_scenario(&a)?;
    let setup = Setup::new(&sc).map_err(|e| given.failure(given.only_flagged(e)))?;
    let (linkage, context) = match a.model {
        ModelKind::Gt => (&setup.truth, "ground truth"),
        ModelKind::Bad => (&setup.model, "model with errors"),
    };
    let progress = Progress::new(1, "simulate");
    let mut monitor = progress.piece();
    let steps = setup.steps;
    let traj = simulate(linkage, sc.dt, steps, 1, None, context, &mut |k| {
        monitor.progress(k as f64 / steps as f64, context)
    })?;
    progress.finish();
    let g = traj.g;
    let rows = traj.len();
    let mut cols: Vec<(String, Vec<f64>)> = Vec::new();
    cols.push((
        "t".into(),
        (0..rows).map(|k| round_time(k as f64 * sc.dt)).collect(),
    ));
    for i in 0..g {
        let pick = |v: &[f64]| (0..rows).map(|k| v[k * g + i]).collect::<Vec<_>>();
        cols.push((format!("theta{}", i + 1), pick(&traj.z)));
        cols.push((format!("omega{}", i + 1), pick(&traj.zd)));
        cols.push((format!("alpha{}", i + 1), pick(&traj.zdd)));
    }
    let n = traj.n;
    let moving = linkage.description.points.iter().filter(|p| !p.fixed);
    for (j, p) in moving.enumerate() {
        let name = p.name.to_lowercase();
        cols.push((
            format!("{name}x"),
            (0..rows).map(|k| traj.q[k * n + 2 * j]).collect(),
        ));
        cols.push((
            format!("{name}y"),
            (0..rows).map(|k| traj.q[k * n + 2 * j + 1]).collect(),
        ));
    }
    cols.push(("energy".into(), traj.energy.clone()));
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    match a.format {
        Format::Json => {
            serde_json::to_writer(&mut out, &Columns(&cols)).map_err(|e| output_error(e.into()))?;
            writeln!(out).map_err(output_error)?;
        }
        Format::Csv => write_csv(
            &mut out,
            &cols
                .iter()
                .map(|(k, v)| (k.clone(), v.as_slice()))
                .collect::<Vec<_>>(),
            rows,
        )
        .map_err(output_error)?,
    }
    out.flush().map_err(output_error)
}

fn round_time(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

fn write_csv(out: &mut dyn Write, cols: &[(String, &[f64])], rows: usize) -> io::Result<()> {
    let header: Vec<&str> = cols.iter().map(|(k, _)| k.as_str()).collect();
    writeln!(out, "{}", header.join(","))?;
    let mut line = String::new();
    for k in 0..rows {
        line.clear();
        for (c, (_, v)) in cols.iter().enumerate() {
            if c > 0 {
                line.push(',');
            }
            let x = v.get(k).copied().unwrap_or(f64::NAN);
            if x.is_nan() {
                line.push_str("NaN");
            } else {
                use std::fmt::Write as _;
                let _ = write!(line, "{x}");
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

// -- run -----------------------------------------------------------------

/// The scenario of `run`: the file's (or the default) with the flags applied.
fn run_scenario(a: &RunArgs) -> Res<(Scenario, Given)> {
    let mut sc = match &a.scenario {
        Some(path) => {
            let text = read_text(path, "scenario")?;
            Scenario::from_json(&text)
                .map_err(|e| Failure::Input(format!("{}: {e}", shown(path))))?
        }
        None => Scenario::default(),
    };
    let mut given = Given::default();
    given.apply(RUN, a, &mut sc)?;
    given.apply(METHOD, &a.method, &mut sc)?;
    given.apply(TIMING, &a.timing, &mut sc)?;
    Ok((sc, given))
}

fn cmd_run(a: RunArgs) -> Res<()> {
    if a.print_default_scenario {
        println!("{}", Scenario::default().to_json());
        return Ok(());
    }
    let (sc, given) = run_scenario(&a)?;
    // Validate first (all problems at once) so that the history file is
    // not created for a bad scenario.
    Setup::new(&sc).map_err(|e| given.failure(e))?;
    let mut history_file = match &a.history {
        Some(path) => Some(BufWriter::new(std::fs::File::create(path).map_err(
            |e| Failure::Input(format!("--history {}: cannot create: {e}", path.display())),
        )?)),
        None => None,
    };
    let mut readings_out = match &a.readings_out {
        Some(path) => Some(observe::create_readings_out(path)?),
        None => None,
    };
    let progress = Progress::new(1, "run");
    let max_points = if a.history.is_some() {
        usize::MAX
    } else {
        mbkf::experiment::run::MAX_HISTORY_POINTS
    };
    let result = run(&sc, max_points, &mut progress.piece());
    progress.finish();
    let result = result.map_err(|e| given.failure(e))?;
    if let (Some(file), Some(path)) = (history_file.as_mut(), &a.history) {
        let fail = |e: io::Error| Failure::Numerical(format!("--history {}: {e}", path.display()));
        write_history(file, &result, &fail)?;
        file.flush().map_err(fail)?;
    }
    if let (Some(file), Some(path)) = (readings_out.as_mut(), &a.readings_out) {
        observe::write_run_readings(file, path, &result.scenario)?;
    }
    print(a.json, &result, || run_table(&result))
}

/// Prints `value` as JSON (`--json`), or else the text `table` makes.
fn print(json: bool, value: &impl Serialize, table: impl FnOnce() -> String) -> Res<()> {
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    if json {
        serde_json::to_writer_pretty(&mut out, value).map_err(|e| output_error(e.into()))?;
        writeln!(out).map_err(output_error)?;
    } else {
        out.write_all(table().as_bytes()).map_err(output_error)?;
    }
    out.flush().map_err(output_error)
}

fn run_table(r: &RunResult) -> String {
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
    out.push_str(&whiteness_and_cost_tables(r));
    out
}

/// The RMSE of every method and DOF (`run`'s table, and `observe`'s with
/// truth columns).
fn rmse_table(r: &RunResult) -> String {
    let mut out = String::new();
    let header: Vec<String> = [
        "method",
        "DOF",
        "position (rad)",
        "velocity (rad/s)",
        "acceleration (rad/s²)",
        "force (N m)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut body = Vec::new();
    for m in &r.methods {
        for (i, d) in r.labels.dofs.iter().enumerate() {
            let rm = &m.rmse;
            body.push(vec![
                m.method.name().into(),
                d.clone(),
                sig3(rm.position[i]),
                sig3(rm.velocity[i]),
                sig3(rm.acceleration[i]),
                sig3(rm.force[i]),
            ]);
        }
    }
    out.push_str("RMSE\n\n");
    out.push_str(&markdown_table(&header, &body));
    out
}

/// The innovation whiteness and the cost of every method.
fn whiteness_and_cost_tables(r: &RunResult) -> String {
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

/// The readings of the run (the core's history does not keep them):
/// the same seeded draw on the same ground truth, so the same numbers.
fn run_readings(r: &RunResult) -> Res<(Vec<f64>, usize)> {
    let setup = Setup::new(&r.scenario)?;
    let sc = &setup.scenario;
    let onset = sc.model_errors.onset.as_ref();
    let truth = simulate(
        &setup.truth,
        sc.dt,
        setup.steps,
        setup.steps.max(1),
        onset,
        "ground truth",
        &mut |_| true,
    )?;
    let values = readings(
        &setup.truth,
        &truth,
        &setup.truth_sensors,
        sc.dt,
        sc.sample_every,
        sc.seed,
    )?;
    Ok((values, setup.truth_sensors.len()))
}

fn write_history(
    out: &mut dyn Write,
    r: &RunResult,
    fail: &dyn Fn(io::Error) -> Failure,
) -> Res<()> {
    let h: &History = &r.history;
    if h.stride != 1 {
        return Err(Failure::Numerical(format!(
            "history recorded every {} steps instead of every step",
            h.stride
        )));
    }
    let rows = h.time.len();
    let (values, m) = run_readings(r)?;
    let every = r.scenario.sample_every.max(1);
    let reading: Vec<Vec<f64>> = (0..m)
        .map(|j| {
            (0..rows)
                .map(|k| {
                    if k > 0 && k % every == 0 {
                        values
                            .get((k / every - 1) * m + j)
                            .copied()
                            .unwrap_or(f64::NAN)
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect();
    let methods: Vec<_> = h.methods.iter().map(|mh| mh.method).collect();
    let mut cols: Vec<(String, &[f64])> = Vec::new();
    for c in history_columns(&r.labels, &methods, m) {
        let Some(v) = c.series.values(h, &reading) else {
            return Err(Failure::Numerical(format!(
                "history column {} is missing",
                c.name
            )));
        };
        cols.push((c.name, v));
    }
    if let Some((name, v)) = cols.iter().find(|(_, v)| v.len() != rows) {
        return Err(Failure::Numerical(format!(
            "history column {name} has {} rows instead of {rows}",
            v.len()
        )));
    }
    write_csv(out, &cols, rows).map_err(fail)
}

// -- paper ---------------------------------------------------------------

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PaperOutput<'a> {
    #[serde(flatten)]
    study: &'a PaperStudy,
    paper_reference: PaperReference,
}

fn parse_rules(text: &str) -> Res<Vec<ShapingRule>> {
    let mut rules = Vec::new();
    for part in text.split(',') {
        let rule = ShapingRule::from_name(part.trim()).ok_or_else(|| {
            Failure::Input(format!(
                "--shaping-rule: unknown rule \"{}\"; rules are paper, robust",
                part.trim()
            ))
        })?;
        if rules.contains(&rule) {
            return Err(Failure::Input(format!(
                "--shaping-rule: \"{}\" is listed twice",
                rule.name()
            )));
        }
        rules.push(rule);
    }
    Ok(rules)
}

/// The paper's scenarios with the flags applied.
fn paper_scenarios(a: &PaperArgs) -> Res<(Vec<Scenario>, Given)> {
    let mut scenarios = study::paper_scenarios();
    let mut given = Given::default();
    for sc in &mut scenarios {
        given.apply(PAPER, a, sc)?;
        given.apply(METHOD, &a.method, sc)?;
        given.apply(TIMING, &a.timing, sc)?;
    }
    Ok((scenarios, given))
}

fn cmd_paper(a: PaperArgs) -> Res<()> {
    let (scenarios, given) = paper_scenarios(&a)?;
    let rules = match &a.shaping_rule {
        Some(t) => parse_rules(t)?,
        None => vec![ShapingRule::PAPER],
    };
    let seeds = a.seeds.parse()?;
    if seeds.is_none() && rules.len() > 1 {
        return Err(Failure::Input(
            "--shaping-rule: a list of rules needs --seeds (the rows name their rule there)".into(),
        ));
    }
    for sc in &scenarios {
        Setup::new(sc).map_err(|e| given.failure(e))?;
    }
    if let Some(seeds) = seeds {
        return paper_seeds(&a, &scenarios, &seeds, &rules);
    }
    let started = Instant::now();
    let progress = Progress::new(scenarios.len(), "paper");
    let results: Result<Vec<RunResult>, mbkf::Error> = scenarios
        .par_iter()
        .map(|sc| study::run_paper_scenario(sc, &mut progress.piece()))
        .collect();
    progress.finish();
    let results = results?;
    let study = PaperStudy::from_runs(&results);
    eprintln!(
        "mbkf paper: {} method runs ({} scenarios) in {:.1} s on {} threads",
        study.rows.len(),
        scenarios.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let output = PaperOutput {
        study: &study,
        paper_reference: study::paper_reference(),
    };
    print(a.json, &output, || study::paper_markdown(&study))
}

/// `paper --seeds`: the (validated) scenarios once per seed and rule.
fn paper_seeds(a: &PaperArgs, base: &[Scenario], seeds: &[u32], rules: &[ShapingRule]) -> Res<()> {
    let scenarios = seeds::seeded_scenarios(base, seeds, rules);
    let started = Instant::now();
    let progress = Progress::new(scenarios.len(), "paper");
    let results: Result<Vec<RunResult>, mbkf::Error> = scenarios
        .par_iter()
        .map(|sc| study::run_paper_scenario(sc, &mut progress.piece()))
        .collect();
    progress.finish();
    let study = seeds::SeedsStudy::from_runs(seeds, &results?)?;
    eprintln!(
        "mbkf paper: {} scenario runs ({} seeds) in {:.1} s on {} threads",
        scenarios.len(),
        seeds.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    print(a.json, &study, || seeds::seeds_markdown(&study))
}

// -- sweep ---------------------------------------------------------------

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SweepOutput<'a> {
    #[serde(flatten)]
    sweep: &'a Sweep,
    paper_reference: Option<ReferenceSweep>,
}

/// The window study's scenario with the flags applied.
fn sweep_scenario(a: &SweepArgs) -> Res<(Scenario, Given)> {
    let mut sc = study::sweep_scenario(&a.mechanism, &a.sensors);
    let mut given = Given::default();
    given.apply(SWEEP, a, &mut sc)?;
    given.apply(TIMING, &a.timing, &mut sc)?;
    Ok((sc, given))
}

fn cmd_sweep(a: SweepArgs) -> Res<()> {
    let (sc, given) = sweep_scenario(&a)?;
    if let Some(seeds) = a.seeds.parse()? {
        return sweep_seeds(&a, &sc, &seeds, &given);
    }
    let started = Instant::now();
    let cells: Vec<(usize, usize)> = SWEEP_SH
        .iter()
        .flat_map(|&sh| SWEEP_ML.iter().map(move |&ml| (sh, ml)))
        .collect();
    // Pieces: the shared simulations (about one observer run's worth),
    // the errorEKF and every cell.
    let progress = Progress::new(cells.len() + 2, "sweep");
    let sims =
        study::sweep_simulations(&sc, &mut progress.piece()).map_err(|e| given.failure(e))?;
    for &(sh, ml) in &cells {
        study::check_windows(&sims, sh, ml).map_err(|e| given.failure(e))?;
    }
    enum Piece {
        Reference(mbkf::experiment::run::MethodSummary),
        Cell(study::SweepCell),
    }
    let tasks: Vec<Option<(usize, usize)>> = std::iter::once(None)
        .chain(cells.iter().copied().map(Some))
        .collect();
    let pieces: Result<Vec<Piece>, mbkf::Error> = tasks
        .par_iter()
        .map(|task| match *task {
            None => study::sweep_reference(&sims, &mut progress.piece()).map(Piece::Reference),
            Some((sh, ml)) => {
                study::sweep_cell(&sims, sh, ml, &mut progress.piece()).map(Piece::Cell)
            }
        })
        .collect();
    progress.finish();
    let mut error_ekf = None;
    let mut cells = Vec::new();
    for p in pieces? {
        match p {
            Piece::Reference(s) => error_ekf = Some(s),
            Piece::Cell(c) => cells.push(c),
        }
    }
    let error_ekf = error_ekf
        .ok_or_else(|| Failure::Numerical("the errorEKF reference run is missing".into()))?;
    let sweep = study::assemble_sweep(&sims, &SWEEP_SH, &SWEEP_ML, cells, error_ekf);
    eprintln!(
        "mbkf sweep: {} cells + errorEKF in {:.1} s on {} threads",
        sweep.cells.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let output = SweepOutput {
        sweep: &sweep,
        paper_reference: study::paper_reference()
            .sweep(&a.mechanism, &a.sensors)
            .cloned(),
    };
    print(a.json, &output, || study::sweep_markdown(&sweep))
}

/// The window study once per seed (the cells of all seeds in parallel),
/// reported as mean ± std over the seeds.
fn sweep_seeds(a: &SweepArgs, base: &Scenario, seeds: &[u32], given: &Given) -> Res<()> {
    let started = Instant::now();
    let cells: Vec<(usize, usize)> = SWEEP_SH
        .iter()
        .flat_map(|&sh| SWEEP_ML.iter().map(move |&ml| (sh, ml)))
        .collect();
    let progress = Progress::new(seeds.len() * (cells.len() + 2), "sweep");
    let sims: Result<Vec<_>, mbkf::Error> = seeds
        .par_iter()
        .map(|&seed| {
            let mut sc = base.clone();
            sc.seed = seed;
            study::sweep_simulations(&sc, &mut progress.piece())
        })
        .collect();
    let sims = sims.map_err(|e| given.failure(e))?;
    for s in &sims {
        for &(sh, ml) in &cells {
            study::check_windows(s, sh, ml).map_err(|e| given.failure(e))?;
        }
    }
    // Task (seed index, None: errorEKF | Some(cell)).
    let tasks: Vec<(usize, Option<(usize, usize)>)> = (0..seeds.len())
        .flat_map(|i| std::iter::once((i, None)).chain(cells.iter().map(move |&c| (i, Some(c)))))
        .collect();
    enum Piece {
        Reference(usize, mbkf::experiment::run::MethodSummary),
        Cell(usize, study::SweepCell),
    }
    let pieces: Result<Vec<Piece>, mbkf::Error> = tasks
        .par_iter()
        .map(|&(i, task)| match task {
            None => study::sweep_reference(&sims[i], &mut progress.piece())
                .map(|s| Piece::Reference(i, s)),
            Some((sh, ml)) => study::sweep_cell(&sims[i], sh, ml, &mut progress.piece())
                .map(|c| Piece::Cell(i, c)),
        })
        .collect();
    progress.finish();
    let mut refs: Vec<Option<mbkf::experiment::run::MethodSummary>> = vec![None; seeds.len()];
    let mut cells_of: Vec<Vec<study::SweepCell>> = vec![Vec::new(); seeds.len()];
    for p in pieces? {
        match p {
            Piece::Reference(i, s) => refs[i] = Some(s),
            Piece::Cell(i, c) => cells_of[i].push(c),
        }
    }
    let mut sweeps = Vec::with_capacity(seeds.len());
    for (i, s) in sims.iter().enumerate() {
        let r = refs[i]
            .take()
            .ok_or_else(|| Failure::Numerical("the errorEKF reference run is missing".into()))?;
        sweeps.push(study::assemble_sweep(
            s,
            &SWEEP_SH,
            &SWEEP_ML,
            std::mem::take(&mut cells_of[i]),
            r,
        ));
    }
    let study = seeds::SeedsSweep::from_sweeps(seeds, &sweeps)?;
    eprintln!(
        "mbkf sweep: {} cells + errorEKF x {} seeds in {:.1} s on {} threads",
        cells.len(),
        seeds.len(),
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    print(a.json, &study, || seeds::seeds_sweep_markdown(&study))
}
