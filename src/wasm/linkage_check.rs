//! `checkLinkage`: a linkage description checked as the page's editor
//! needs it, before any run: the core's own validation (`Linkage::new`,
//! every problem at once with its path inside the description), then the
//! assembly at the initial DOF angles (`assembly::initial_state`, the check
//! `validateScenario` does under `mechanism`), and the assembled positions
//! of the points to draw. Every outcome is a value: it never throws for a
//! bad description and never panics.

use super::convert::{hook, read_with, to_js};
use super::presets::{points_at, PointInfo};
use crate::error::{Error, FieldError};
use crate::experiment::assembly::{farthest_constraint, initial_state};
use crate::experiment::scenario::parse_located;
use crate::model::linkage::{Linkage, LinkageDescription};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// What `checkLinkage` answers.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct LinkageCheck {
    /// The core's problems, paths relative to the description
    /// (`bars[2].from`); an assembly failure has the path `""`, followed by
    /// the element whose constraint it left farthest from closure.
    problems: Vec<FieldError>,
    /// Whether the linkage is valid and assembles at its initial angles.
    assembles: bool,
    /// Moving points, DOFs and bars as the core counted them (valid
    /// descriptions only).
    moving: Option<usize>,
    /// The points at the assembled initial position (when it assembles).
    points: Option<Vec<PointInfo>>,
}

/// Checks a linkage description (object or JSON string): the core's
/// problems at their paths, whether it assembles at its initial angles
/// and, if so, where its points are then.
#[wasm_bindgen(js_name = checkLinkage, unchecked_return_type = "LinkageCheck")]
pub fn check_linkage(
    #[wasm_bindgen(unchecked_param_type = "LinkageDescription | string")] description: JsValue,
) -> Result<JsValue, JsValue> {
    hook();
    to_js(&check(&description))
}

fn check(input: &JsValue) -> LinkageCheck {
    let failed = |problems| LinkageCheck {
        problems,
        assembles: false,
        moving: None,
        points: None,
    };
    let description: LinkageDescription = match read_with(
        input,
        "",
        "a linkage description object or a JSON string",
        |text| parse_located(text, "after the linkage: "),
    ) {
        Ok(d) => d,
        Err(e) => return failed(vec![e]),
    };
    let linkage = match Linkage::new(&description) {
        Ok(l) => l,
        Err(Error::Invalid(list)) => return failed(list),
        Err(other) => return failed(vec![FieldError::new("", other.to_string())]),
    };
    match initial_state(&linkage, "the linkage") {
        Ok(state) => LinkageCheck {
            problems: Vec::new(),
            assembles: true,
            moving: Some(linkage.moving),
            points: Some(points_at(&description, &linkage, &state.q)),
        },
        Err(e) => {
            let cause = match e {
                Error::Numerical { cause, .. } => cause,
                other => other.to_string(),
            };
            let mut problems = vec![FieldError::new(
                "",
                format!("the linkage cannot be assembled at its initial angles: {cause}"),
            )];
            // The element to look at first, as validateScenario names it.
            if let Some(field) = farthest_constraint(&linkage) {
                problems.push(FieldError::new(
                    field,
                    "its constraint is the one farthest from closure where the assembly stopped: look here first",
                ));
            }
            LinkageCheck {
                problems,
                assembles: false,
                moving: Some(linkage.moving),
                points: None,
            }
        }
    }
}
