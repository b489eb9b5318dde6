//! The three-simulation experiment: the scenario format and its check
//! (the ground truth and the model with errors built from it), the seeded
//! readings, running every method on them, and the evaluation (RMSE,
//! whiteness).

pub mod assembly;
pub mod checked;
pub mod columns;
pub mod evaluation;
pub mod json_path;
pub mod levels;
pub mod model_errors;
pub mod monitor;
pub mod parameters;
pub mod readings;
pub mod result;
pub mod run;
pub mod scenario;
pub mod simulation;
pub mod statistics;
