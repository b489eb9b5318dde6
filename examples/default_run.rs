//! Runs the paper's default scenario (four-bar, encoder, three methods,
//! 180 s) and prints the RMSE and whiteness of each method.
//!
//! `cargo run --release --example default_run [SCENARIO.json]`

use mbkf::experiment::run::{run, NativeClock, MAX_HISTORY_POINTS};
use mbkf::experiment::scenario::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = match std::env::args().nth(1) {
        Some(path) => Scenario::from_json(&std::fs::read_to_string(path)?)?,
        None => Scenario::default(),
    };
    let result = run(&scenario, MAX_HISTORY_POINTS, &mut NativeClock::default())?;
    for m in &result.methods {
        println!(
            "{:<13} rmse pos {:?} vel {:?} acc {:?} force {:?} | lag1 {:?} ks {:?} | {:.3} s",
            m.method.name(),
            m.rmse.position,
            m.rmse.velocity,
            m.rmse.acceleration,
            m.rmse.force,
            m.innovation.lag1_autocorrelation,
            m.innovation.ks_distance,
            m.observer_seconds
        );
    }
    Ok(())
}
