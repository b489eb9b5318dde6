//! The multibody model: a planar linkage in natural coordinates
//! (`linkage/`: description, kinematics, matrix-R dynamics, the paper's
//! presets) and the sensors on it (`sensors.rs`).

pub mod linkage;
pub mod sensors;
