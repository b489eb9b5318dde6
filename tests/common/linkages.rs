//! Linkages beyond the presets, shared by the tests.

/// A seven-bar with three DOFs: two five-bars sharing the middle crank
/// (cranks at A, B, C; couplers P1-P2-P3 and P3-P4-P5), lengths the
/// distances of the initial points.
#[allow(dead_code)]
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

/// The paper's four-bar with its coupler a rigid triangle P1-P2-C (C off
/// the line P1-P2, its centre of mass off that line too), so that every
/// block of a body's mass matrix, the across term `m b J` among them, and
/// the rigid point's rows on two moving points are in play.
#[allow(dead_code)]
pub fn triangle_coupler_four_bar() -> mbkf::model::linkage::LinkageDescription {
    serde_json::from_value(serde_json::json!({
        "name": "triangle-coupler four-bar",
        "points": [
            {"name": "A", "x": 0.0, "y": 0.0, "fixed": true},
            {"name": "B", "x": 10.0, "y": 0.0, "fixed": true},
            {"name": "P1", "x": 0.0, "y": 2.0},
            {"name": "P2", "x": 10.0, "y": 5.0},
            {"name": "C", "x": 4.0, "y": 8.0}
        ],
        "bars": [
            {"name": "crank", "from": "A", "to": "P1", "mass": 2.0, "length": 2.0},
            {"name": "rocker", "from": "B", "to": "P2", "mass": 5.0, "length": 5.0}
        ],
        "bodies": [
            {"name": "coupler", "points": ["P1", "P2", "C"], "mass": 8.0, "length": 8.0,
             "centre": [3.0, 1.5], "inertia": 40.0}
        ],
        "dofs": [{"bar": "crank", "angle": std::f64::consts::FRAC_PI_3}]
    }))
    .expect("a linkage description")
}

/// The disc-crank four-bar preset (a two-point body with its own centre
/// and inertia).
#[allow(dead_code)]
pub fn disc_crank_four_bar() -> mbkf::model::linkage::LinkageDescription {
    mbkf::model::linkage::presets::disc_crank_four_bar()
}

/// The Watt six-bar preset (the ternary rocker keeps its outline's centre
/// and inertia).
#[allow(dead_code)]
pub fn watt_six_bar() -> mbkf::model::linkage::LinkageDescription {
    mbkf::model::linkage::presets::watt_six_bar()
}
