//! What the paper reports as numbers (docs/ALGORITHMS.md, "What the paper
//! reports"): the one table of them that the code and the tests read.
//! Its RMSE are bar charts only (Figures 10 and 15), so the numbers are
//! the lag-1 autocorrelations of Tables 4 and 5, the cost ratios of
//! Figure 16 and the encoder's noise, which its position RMSE beats.

use crate::model::sensors::ENCODER_STD;
use crate::observers::Method;
use crate::study::report::NumberFormat;
use crate::study::{PAPER_MECHANISMS, SWEEP_ML, SWEEP_SH};
use serde::Serialize;

/// A window-study table of the paper: lag-1 autocorrelation of each
/// innovation component.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ReferenceSweep {
    /// "Table 4", "Table 5".
    pub table: String,
    pub mechanism: String,
    pub sensors: String,
    pub sh_windows: Vec<usize>,
    pub ml_windows: Vec<usize>,
    /// AerrorEKF_SH, `[sensor][sh][ml]`.
    pub lag1: Vec<Vec<Vec<f64>>>,
    /// errorEKF, per sensor.
    pub error_ekf_lag1: Vec<f64>,
    /// Decimals the paper prints (4 in Table 4, 3 in Table 5).
    pub decimals: usize,
}

impl ReferenceSweep {
    /// The paper's number format in this table (its decimals).
    pub fn number_format(&self) -> NumberFormat {
        NumberFormat::Decimals {
            decimals: self.decimals,
        }
    }

    /// A value with the paper's number of decimals.
    pub fn format(&self, x: f64) -> String {
        self.number_format().write(x)
    }

    /// AerrorEKF_SH's lag-1 autocorrelation per sensor at windows (sh, ml).
    pub fn lag1_at(&self, sh: usize, ml: usize) -> Option<Vec<f64>> {
        let i = self.sh_windows.iter().position(|&w| w == sh)?;
        let j = self.ml_windows.iter().position(|&w| w == ml)?;
        Some(self.lag1.iter().map(|t| t[i][j]).collect())
    }
}

/// The paper's observer cost relative to errorEKF (Figure 16, MATLAB).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ReferenceCost {
    pub mechanism: String,
    pub method: Method,
    pub ratio: f64,
}

/// Everything the paper reports as numbers (its RMSE are bar charts only,
/// Figures 10 and 15; the one quantitative accuracy claim is that the
/// position estimate with the encoder beats the encoder's own noise).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperReference {
    /// Tables 4 and 5.
    pub sweeps: Vec<ReferenceSweep>,
    /// Figure 16.
    pub cost_ratios: Vec<ReferenceCost>,
    /// The encoder's noise std (rad): the paper's position RMSE with the
    /// encoder is below it.
    pub encoder_std: f64,
    /// The windows of Section 3.2 (N = n = 500).
    pub sh_window: usize,
    pub ml_window: usize,
}

impl PaperReference {
    /// The window table of a mechanism and sensor set, if the paper has one.
    pub fn sweep(&self, mechanism: &str, sensors: &str) -> Option<&ReferenceSweep> {
        self.sweeps
            .iter()
            .find(|s| s.mechanism == mechanism && s.sensors == sensors)
    }

    /// The paper's lag-1 autocorrelations of `method` in the comparison of
    /// Section 3.2 (windows 500/500), where it gives numbers: errorEKF and
    /// AerrorEKF_SH on the configurations of Tables 4 and 5.
    pub fn lag1(&self, mechanism: &str, sensors: &str, method: Method) -> Option<Vec<f64>> {
        let s = self.sweep(mechanism, sensors)?;
        match method {
            Method::ERROR_EKF => Some(s.error_ekf_lag1.clone()),
            Method::AERROR_EKF_SH => s.lag1_at(self.sh_window, self.ml_window),
            _ => None,
        }
    }

    /// The paper's cost ratio of `method` on `mechanism` (1 for errorEKF).
    pub fn cost_ratio(&self, mechanism: &str, method: Method) -> Option<f64> {
        if method == Method::ERROR_EKF && PAPER_MECHANISMS.contains(&mechanism) {
            return Some(1.0);
        }
        self.cost_ratios
            .iter()
            .find(|c| c.mechanism == mechanism && c.method == method)
            .map(|c| c.ratio)
    }
}

/// The values the paper reports.
pub fn paper_reference() -> PaperReference {
    let table4 = vec![vec![
        vec![0.0566, 0.0038, 0.0075],
        vec![0.0567, 0.0040, 0.0080],
        vec![0.0559, 0.0038, 0.0074],
        vec![0.0563, 0.0038, 0.0074],
    ]];
    let table5 = vec![
        vec![
            vec![0.628, 0.135, 0.116],
            vec![0.222, 0.126, 0.113],
            vec![0.221, 0.126, 0.110],
            vec![0.221, 0.126, 0.110],
        ],
        vec![
            vec![0.187, 0.064, 0.056],
            vec![0.109, 0.067, 0.061],
            vec![0.108, 0.065, 0.059],
            vec![0.108, 0.064, 0.059],
        ],
    ];
    let cost = |mechanism: &str, method, ratio| ReferenceCost {
        mechanism: mechanism.into(),
        method,
        ratio,
    };
    PaperReference {
        sweeps: vec![
            ReferenceSweep {
                table: "Table 4".into(),
                mechanism: "four-bar".into(),
                sensors: "encoder".into(),
                sh_windows: SWEEP_SH.to_vec(),
                ml_windows: SWEEP_ML.to_vec(),
                lag1: table4,
                error_ekf_lag1: vec![0.0034],
                decimals: 4,
            },
            ReferenceSweep {
                table: "Table 5".into(),
                mechanism: "five-bar".into(),
                sensors: "gyro-crank".into(),
                sh_windows: SWEEP_SH.to_vec(),
                ml_windows: SWEEP_ML.to_vec(),
                lag1: table5,
                error_ekf_lag1: vec![0.824, 0.443],
                decimals: 3,
            },
        ],
        cost_ratios: vec![
            cost("four-bar", Method::AERROR_EKF, 1.82),
            cost("five-bar", Method::AERROR_EKF, 1.92),
            cost("four-bar", Method::AERROR_EKF_SH, 2.41),
            cost("five-bar", Method::AERROR_EKF_SH, 2.62),
        ],
        encoder_std: ENCODER_STD,
        sh_window: 500,
        ml_window: 500,
    }
}
