//! `mbkf simulate`: one simulation of a linkage (the ground truth or the
//! model with errors), its trajectory as CSV or JSON columns.

use super::failure::{Failure, Res};
use super::flags::{set_mechanism, FieldFlag, Given};
use super::input::{read_text, shown};
use super::output::{print_columns, OutputFormat};
use super::progress::Progress;
use clap::{Args, ValueEnum};
use mbkf::experiment::checked::CheckedScenario;
use mbkf::experiment::run::Monitor;
use mbkf::experiment::scenario::{parse_located, Mechanism, Scenario, Sensors};
use mbkf::experiment::simulation::simulate;
use mbkf::model::linkage::{DofKind, LinkageDescription};
use mbkf::model::sensors::{SensorSpec, ENCODER_STD};
use std::path::{Path, PathBuf};

pub const EXAMPLES: &str = "Examples:
  mbkf simulate --mechanism four-bar --model gt --duration 10 > gt.csv
  mbkf simulate --linkage my-linkage.json --duration 5 --format json
  cat my-linkage.json | mbkf simulate --linkage - --duration 5";

#[derive(Clone, Copy, ValueEnum)]
enum ModelKind {
    /// The mechanism as specified (ground truth).
    Gt,
    /// The model with the scenario's default errors: gravity +1 m/s^2, initial angles +pi/16.
    Bad,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// Preset mechanism: four-bar or five-bar (the paper's), pendulum, crank-rocker,
    /// heavy-five-bar, disc-crank-four-bar, watt-six-bar,
    /// slider-crank, offset-slider-crank (its DOF a slider's, in m) or inverted-slider-crank.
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
    /// (the DOF angles, velocities and accelerations in rad, rad/s, rad/s², a slider DOF's
    /// displacement as s1,sdot1,sddot1 in m, m/s, m/s²; the x,y of each moving point in description
    /// order, lower-case names, then the mechanical energy in J). JSON: one object of arrays with the same keys.
    #[arg(long, value_enum, default_value = "csv")]
    format: OutputFormat,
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
        apply: |a, sc| match a.linkage {
            Some(_) => Ok(false),
            None => set_mechanism(sc, Some(&a.mechanism)),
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

/// A linkage description file (`--linkage`), its problems located in it.
fn read_linkage(path: &Path) -> Res<LinkageDescription> {
    let text = read_text(path, "--linkage")?;
    parse_located(&text, "after the linkage: ")
        .map_err(|e| Failure::Input(format!("--linkage {}: {e}", shown(path))))
}

/// The scenario `simulate` validates and builds its linkages from: the
/// mechanism, the default model errors, dt and the duration; the filter
/// fields are placeholders.
pub fn scenario(a: &SimulateArgs) -> Res<(Scenario, Given)> {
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
        sc.filter.plant_noise = Some(1.0.into());
    }
    Ok((sc, given))
}

pub fn execute(a: SimulateArgs) -> Res<()> {
    let (sc, given) = scenario(&a)?;
    let setup = CheckedScenario::new(&sc).map_err(|e| given.failure(given.only_flagged(e)))?;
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
    for (i, dof) in linkage.dofs.iter().enumerate().take(g) {
        let pick = |v: &[f64]| (0..rows).map(|k| v[k * g + i]).collect::<Vec<_>>();
        // An angle's columns, or a slider's displacement s and its rates.
        let names = match dof.kind {
            DofKind::Angle => ["theta", "omega", "alpha"],
            DofKind::Slider => ["s", "sdot", "sddot"],
        };
        for (name, values) in names.iter().zip([&traj.z, &traj.zd, &traj.zdd]) {
            cols.push((format!("{name}{}", i + 1), pick(values)));
        }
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
    print_columns(a.format, &cols, rows)
}

/// `k dt` to the nanosecond: the times without the product's round-off
/// digits.
fn round_time(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}
