//! mbkf: state and force observers on planar multibody models.
//!
//! See `ARCHITECTURE.md` for the map of modules and the flow of data.

pub mod error;
pub mod evaluation;
pub mod linalg;
pub mod linkage;
pub mod observer;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod simulation;
pub mod study;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};
