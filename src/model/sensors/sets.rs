//! The named sensor sets: the paper's (Figure 2), on any linkage, and the
//! sliders' (docs/ALGORITHMS.md, "Sliders"), on a linkage with sliders.

use super::{SensorSpec, ACCELEROMETER_STD, ENCODER_STD, GYROSCOPE_STD, LINEAR_ENCODER_STD};
use crate::error::Result;
use crate::model::linkage::Linkage;
use std::f64::consts::FRAC_PI_2;

/// The paper's named sensor sets (Figure 2), defined for any linkage from
/// its DOF bars ("cranks"): `encoder` (one per DOF), `gyro-crank` (on each
/// crank), `gyro-coupler` (on the bar hinged at each crank's tip, or the
/// moving guide its tip slides on),
/// `accelerometers` (normal and longitudinal at each crank's tip).
pub const SET_NAMES: [&str; 4] = ["encoder", "gyro-crank", "gyro-coupler", "accelerometers"];

/// The sets of a linkage with sliders, beside [`SET_NAMES`] (which the
/// paper's studies loop over): `piston`, a linear encoder on each slider.
pub const SLIDER_SET_NAMES: [&str; 1] = ["piston"];

/// Every named set: [`SET_NAMES`], then [`SLIDER_SET_NAMES`].
pub fn all_set_names() -> impl Iterator<Item = &'static str> {
    SET_NAMES.into_iter().chain(SLIDER_SET_NAMES)
}

/// The sensors of the named set `name` on `l`.
pub fn named_set(name: &str, l: &Linkage) -> Result<Vec<SensorSpec>> {
    if name == "piston" {
        return piston(l);
    }
    let d = &l.description;
    let mut out = Vec::new();
    for (k, dof) in l.dofs.iter().enumerate() {
        let crank = &l.bars[dof.bar];
        // The crank runs from its fixed end to its tip.
        let forward = d.points[crank.members[0]].fixed;
        let tip = crank.members[usize::from(forward)];
        match name {
            "encoder" => out.push(SensorSpec::Encoder {
                dof: k,
                std: ENCODER_STD,
            }),
            "gyro-crank" => out.push(SensorSpec::Gyroscope {
                bar: crank.name.clone(),
                std: GYROSCOPE_STD,
            }),
            "gyro-coupler" => {
                // Else the guide a block at the tip slides on (the inverted
                // slider-crank's turning guide).
                let guide = || {
                    let name = &d.points[tip].name;
                    let s = d.sliders.iter().find(|s| &s.point == name)?;
                    let bar = s.bar.as_ref()?;
                    l.bars.iter().find(|b| &b.name == bar)
                };
                let coupler = l
                    .bars
                    .iter()
                    .find(|b| b.name != crank.name && b.members.contains(&tip))
                    .or_else(guide);
                let Some(coupler) = coupler else {
                    return Err(crate::Error::field(
                        "sensors",
                        format!("no bar is hinged at the tip of \"{}\"", crank.name),
                    ));
                };
                out.push(SensorSpec::Gyroscope {
                    bar: coupler.name.clone(),
                    std: GYROSCOPE_STD,
                });
            }
            "accelerometers" => {
                let length = crank.length;
                // At the tip, whichever way the bar was described.
                let (distance, flip) = if forward {
                    (length, 0.0)
                } else {
                    (0.0, std::f64::consts::PI)
                };
                for axis in [FRAC_PI_2, 0.0] {
                    out.push(SensorSpec::Accelerometer {
                        bar: crank.name.clone(),
                        distance,
                        offset_across: 0.0,
                        axis_angle: axis + flip,
                        gravity: true,
                        std: ACCELEROMETER_STD,
                    });
                }
            }
            _ => {
                return Err(crate::Error::field(
                    "sensors",
                    format!(
                        "unknown sensor set \"{name}\"; sets are {}",
                        all_set_names().collect::<Vec<_>>().join(", ")
                    ),
                ))
            }
        }
    }
    Ok(out)
}

/// `piston`: on each slider its displacement along the guide, a linear
/// encoder. Without an accelerometer along the guide: every method runs on
/// the set, and the SCKF's constraint passes lose their covariance with
/// any accelerometer at the piston (docs/ALGORITHMS.md, "Sliders").
fn piston(l: &Linkage) -> Result<Vec<SensorSpec>> {
    if l.sliders.is_empty() {
        return Err(crate::Error::field(
            "sensors",
            "the sensor set \"piston\" needs a slider: the linkage has none",
        ));
    }
    let encoders = l.sliders.iter().map(|s| SensorSpec::LinearEncoder {
        slider: s.name.clone(),
        std: LINEAR_ENCODER_STD,
    });
    Ok(encoders.collect())
}
