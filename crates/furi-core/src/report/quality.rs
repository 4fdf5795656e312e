//! The report's data quality of a furi per angle (see `compare::quality` for how
//! samples are told apart and weighted). Keys documented in docs/report.md.

use serde::{Deserialize, Serialize};

/// Per angle, and the score before the weights; empty for an absent furi and in
/// reports made before.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FuriQuality {
    #[serde(default)]
    pub angle_quality: Vec<AngleQuality>,
    /// The score with every sample weighing the same (as reports made before).
    #[serde(default)]
    pub score_unweighted: Option<f64>,
}

impl FuriQuality {
    /// The angles flagged as mostly filled.
    pub fn flagged(&self) -> impl Iterator<Item = &AngleQuality> {
        self.angle_quality.iter().filter(|a| a.mostly_filled)
    }
}

/// One angle's samples inside a furi, shares of the furi's frames (they add up to 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleQuality {
    pub name: String,
    pub measured_share: f64,
    pub rigid_share: f64,
    pub spline_share: f64,
    pub missing_share: f64,
    /// More than `FLAG_FILLED_SHARE` (0.2) of the samples filled.
    pub mostly_filled: bool,
}
