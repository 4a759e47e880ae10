//! What the store keeps of a calibration, and what `report --calibration` and `chart
//! calibration` read: the rounds as they ran (points, seeds, job keys, the values used),
//! the posterior after each round with the surrogates' curves, the outcome and the
//! validation runs.

use super::{Outcome, Parameter, RoundKind, Summary, Target};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationRecord {
    pub name: String,
    pub file: String,
    pub parameters: Vec<Parameter>,
    pub targets: Vec<Target>,
    pub rounds: Vec<RoundRecord>,
    /// The posterior after each round and, once the calibration has stopped (converged
    /// or out of budget), its outcome.
    pub summary: Summary,
    /// The accepted point run on fresh seeds, once done (`None` while running, or when
    /// the file asks for no validation).
    pub validation: Option<PointRecord>,
    pub validation_seeds: u32,
    /// Warnings about the file (e.g. a default that follows a calibrated value).
    pub file_warnings: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoundRecord {
    pub round: u32,
    pub kind: RoundKind,
    pub points: Vec<PointRecord>,
}

/// One point of a round: its runs and the values each target took (settled runs only).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    pub x: Vec<f64>,
    pub seeds: Vec<u64>,
    pub keys: Vec<String>,
    /// `values[t]`: target `t`'s values over the point's settled runs.
    pub values: Vec<Vec<f64>>,
    /// Runs that gave no value: failed, not settled or unstable.
    pub excluded: u32,
}

impl CalibrationRecord {
    pub fn runs(&self) -> usize {
        self.rounds
            .iter()
            .flat_map(|r| &r.points)
            .map(|p| p.keys.len())
            .sum()
    }

    /// The validation's runs too.
    pub fn runs_in_all(&self) -> usize {
        self.runs() + self.validation.as_ref().map_or(0, |v| v.keys.len())
    }

    /// Set once the calibration has stopped (converged or out of budget).
    pub fn outcome(&self) -> Option<&Outcome> {
        self.summary.outcome.as_ref()
    }

    pub fn is_done(&self) -> bool {
        self.outcome().is_some() && (self.validation.is_some() || self.validation_seeds == 0)
    }
}
