//! `mbkf sweep`: the window study of the paper's Section 3.1 (Tables 4-5)
//! on one mechanism and sensor set, with the paper's values; with
//! `--seeds`, once per seed.

use super::failure::{Failure, Res};
use super::flags::{
    parse_rules, set_mechanism, set_sensors, FieldFlag, Given, SeedsArg, Timing, TIMING,
};
use super::output::print;
use super::progress::Progress;
use clap::Args;
use mbkf::experiment::run::MethodSummary;
use mbkf::experiment::scenario::Scenario;
use mbkf::study::{self, seeds, ReferenceSweep, Sweep, SweepCell, SWEEP_ML, SWEEP_SH};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

pub const EXAMPLES: &str = "Examples:
  mbkf sweep --mechanism four-bar --sensors encoder
  mbkf sweep --mechanism five-bar --sensors gyro-crank --duration 60 --warmup 10 --json";

#[derive(Args)]
pub struct SweepArgs {
    /// Preset mechanism: four-bar or five-bar (the paper's), pendulum, crank-rocker,
    /// heavy-five-bar, disc-crank-four-bar, watt-six-bar,
    /// slider-crank, offset-slider-crank (its DOF a slider's, in m) or inverted-slider-crank.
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
        apply: |a, sc| set_mechanism(sc, Some(&a.mechanism)),
    },
    FieldFlag {
        flag: "--sensors",
        field: "sensors",
        apply: |a, sc| set_sensors(sc, Some(&a.sensors)),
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

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct SweepOutput<'a> {
    #[serde(flatten)]
    sweep: &'a Sweep,
    paper_reference: Option<ReferenceSweep>,
}

/// The window study's scenario with the flags applied.
pub fn scenario(a: &SweepArgs) -> Res<(Scenario, Given)> {
    let mut sc = study::sweep_scenario(&a.mechanism, &a.sensors);
    let mut given = Given::default();
    given.apply(SWEEP, a, &mut sc)?;
    given.apply(TIMING, &a.timing, &mut sc)?;
    Ok((sc, given))
}

pub fn execute(a: SweepArgs) -> Res<()> {
    let (sc, given) = scenario(&a)?;
    let started = Instant::now();
    if let Some(seeds) = a.seeds.parse()? {
        let study = seeds::SeedsSweep::from_sweeps(&seeds, &sweeps(&sc, &seeds, &given)?)?;
        eprintln!(
            "mbkf sweep: {} cells + errorEKF x {} seeds in {:.1} s on {} threads",
            SWEEP_SH.len() * SWEEP_ML.len(),
            seeds.len(),
            started.elapsed().as_secs_f64(),
            rayon::current_num_threads()
        );
        return print(a.json, &study, || seeds::seeds_sweep_markdown(&study));
    }
    let sweep = sweeps(&sc, &[sc.seed], &given)?.remove(0);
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

/// One piece of a sweep's work: errorEKF's run or one cell's, of a seed.
enum Piece {
    Reference(usize, Box<MethodSummary>),
    Cell(usize, Box<SweepCell>),
}

/// The window study of `base` once per seed, one sweep per seed in their
/// order: the shared simulations of every seed, then errorEKF and every
/// cell of every seed, in parallel.
fn sweeps(base: &Scenario, seeds: &[u32], given: &Given) -> Res<Vec<Sweep>> {
    let cells: Vec<(usize, usize)> = SWEEP_SH
        .iter()
        .flat_map(|&sh| SWEEP_ML.iter().map(move |&ml| (sh, ml)))
        .collect();
    // Pieces of each seed: the shared simulations (about one observer
    // run's worth), the errorEKF and every cell.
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
    let pieces: Result<Vec<Piece>, mbkf::Error> = tasks
        .par_iter()
        .map(|&(i, task)| match task {
            None => study::sweep_reference(&sims[i], &mut progress.piece())
                .map(|s| Piece::Reference(i, Box::new(s))),
            Some((sh, ml)) => study::sweep_cell(&sims[i], sh, ml, &mut progress.piece())
                .map(|c| Piece::Cell(i, Box::new(c))),
        })
        .collect();
    progress.finish();
    let mut refs: Vec<Option<MethodSummary>> = vec![None; seeds.len()];
    let mut cells_of: Vec<Vec<SweepCell>> = vec![Vec::new(); seeds.len()];
    for p in pieces? {
        match p {
            Piece::Reference(i, s) => refs[i] = Some(*s),
            Piece::Cell(i, c) => cells_of[i].push(*c),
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
    Ok(sweeps)
}
