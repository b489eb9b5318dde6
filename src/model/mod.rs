//! The multibody model: a planar linkage in natural coordinates
//! (`linkage/`: description, kinematics, matrix-R dynamics, the paper's
//! presets) and the sensors on it (`sensors.rs`); the two as the
//! error-state filters' model (`observed.rs`) and at any state a
//! total-state filter chooses (`at_state.rs`).

pub mod at_state;
pub mod linkage;
pub mod observed;
pub mod sensors;
