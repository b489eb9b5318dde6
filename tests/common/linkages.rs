//! Linkages beyond the presets, shared by the tests.

/// A seven-bar with three DOFs: two five-bars sharing the middle crank
/// (cranks at A, B, C; couplers P1-P2-P3 and P3-P4-P5), lengths the
/// distances of the initial points.
pub fn seven_bar() -> mbkf::model::linkage::LinkageDescription {
    serde_json::from_value(serde_json::json!({
        "name": "seven-bar",
        "points": [
            {"name": "A", "x": 0.0, "y": 0.0, "fixed": true},
            {"name": "B", "x": 3.0, "y": 0.0, "fixed": true},
            {"name": "C", "x": 6.0, "y": 0.0, "fixed": true},
            {"name": "P1", "x": 0.5, "y": 0.0},
            {"name": "P2", "x": 0.0, "y": 2.0},
            {"name": "P3", "x": 2.5, "y": 0.0},
            {"name": "P4", "x": 4.5, "y": 2.0},
            {"name": "P5", "x": 6.5, "y": 0.0}
        ],
        "bars": [
            {"name": "left-crank", "from": "A", "to": "P1", "mass": 3.0},
            {"name": "c1", "from": "P1", "to": "P2", "mass": 1.0},
            {"name": "c2", "from": "P2", "to": "P3", "mass": 2.0},
            {"name": "middle-crank", "from": "B", "to": "P3", "mass": 3.0},
            {"name": "c3", "from": "P3", "to": "P4", "mass": 2.0},
            {"name": "c4", "from": "P4", "to": "P5", "mass": 1.0},
            {"name": "right-crank", "from": "C", "to": "P5", "mass": 3.0}
        ],
        "dofs": [
            {"bar": "left-crank", "angle": 0.0},
            {"bar": "middle-crank", "angle": std::f64::consts::PI},
            {"bar": "right-crank", "angle": 0.0}
        ]
    }))
    .expect("a linkage description")
}
