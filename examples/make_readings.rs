//! Writes `examples/readings/four-bar-friction.csv` (docs/READINGS.md): the
//! readings of a four-bar the presets do not contain — the coupler 1.5x
//! heavier (12 kg) and viscous friction of 2 N m s/rad at the crank joint —
//! from an encoder on the crank and a gyroscope on the coupler, recorded
//! at 100 Hz (every other 5 ms step) for 40 s, with dropouts: each reading
//! missing with probability 2 %, and no row at all from 25 s to 26 s.
//! Readings and the truth columns (crank angle and velocity) are rounded to
//! 7 significant digits, as a recorder would write them.
//!
//! `cargo run --release --example make_readings > examples/readings/four-bar-friction.csv`

use mbkf::experiment::run::{NativeClock, OpenLoop, ThreeSimulations};
use mbkf::experiment::scenario::{Mechanism, Scenario};
use mbkf::experiment::simulation::{Gaussian, Setup};
use mbkf::model::linkage::presets;
use std::io::Write;

/// The rig: what the readings come from.
fn rig() -> Scenario {
    let mut d = presets::four_bar();
    d.name = "four-bar, heavy coupler, crank friction".into();
    d.bars[1].mass = 12.0;
    Scenario::from_json(
        r#"{"sensors": [{"kind": "encoder", "dof": 0}, {"kind": "gyroscope", "bar": "coupler"}],
            "duration": 40, "warmup": 10, "sampleEvery": 2, "seed": 7,
            "methods": ["errorEKF"], "filter": {"plantNoise": 1},
            "modelErrors": {"gravity": 0, "initialAngle": 0, "damping": 2}}"#,
    )
    .map(|mut s| {
        s.mechanism = Mechanism::Custom(Box::new(d));
        s
    })
    .expect("the rig's scenario")
}

fn sig7(x: f64) -> f64 {
    format!("{x:.6e}").parse().expect("a number")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let setup = Setup::new(&rig())?;
    let steps = setup.steps;
    let dt = setup.scenario.dt;
    let sims = ThreeSimulations::new(setup, steps, OpenLoop::Skip, &mut NativeClock::default())?;
    // Dropouts from their own seeded stream: |N(0,1)| > 2.326 has probability 2 %.
    let mut drop = Gaussian::new(99);
    let out = std::io::stdout();
    let mut out = out.lock();
    writeln!(
        out,
        "t,reading.0,reading.1,gt.crank.position,gt.crank.velocity"
    )?;
    for k in 1..=steps {
        let Some(r) = sims.reading(k) else { continue };
        let t = k as f64 * dt;
        let gap = (25.0..26.0).contains(&t);
        let cells: Vec<String> = r
            .iter()
            .map(|&v| {
                if drop.sample().abs() > 2.326 {
                    String::new()
                } else {
                    format!("{}", sig7(v))
                }
            })
            .collect();
        if gap {
            continue;
        }
        let (z, zd) = (sims.truth.z[k], sims.truth.zd[k]);
        writeln!(
            out,
            "{t:.2},{},{},{},{}",
            cells[0],
            cells[1],
            sig7(z),
            sig7(zd)
        )?;
    }
    Ok(())
}
