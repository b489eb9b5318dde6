//! The three-simulation experiment: the scenario format, the set-up of the
//! ground truth and the model with errors, the seeded readings, running
//! every method on them, and the evaluation (RMSE, whiteness).

pub mod columns;
pub mod evaluation;
pub mod json_path;
pub mod levels;
pub mod monitor;
pub mod parameters;
pub mod readings;
pub mod result;
pub mod run;
pub mod scenario;
pub mod simulation;
