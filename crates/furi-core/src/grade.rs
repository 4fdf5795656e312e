//! How a figure of the report is judged where it is shown in colour (the TUI's
//! tables, the report page): the thresholds live here once.

/// Good, fair or poor; unknown for a value that is not a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grade {
    Good,
    Fair,
    Poor,
    Unknown,
}

impl Grade {
    /// A duration difference (percent): within 5 % good, within 15 % fair, beyond poor.
    pub fn of_duration_pct(pct: f64) -> Grade {
        let a = pct.abs();
        if !a.is_finite() {
            Grade::Unknown
        } else if a <= 5.0 {
            Grade::Good
        } else if a <= 15.0 {
            Grade::Fair
        } else {
            Grade::Poor
        }
    }

    /// A score 0..100: 80 and more good, 60 and more fair, below poor.
    pub fn of_score(score: f64) -> Grade {
        if !score.is_finite() {
            Grade::Unknown
        } else if score >= 80.0 {
            Grade::Good
        } else if score >= 60.0 {
            Grade::Fair
        } else {
            Grade::Poor
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Grade::Good => "good",
            Grade::Fair => "fair",
            Grade::Poor => "poor",
            Grade::Unknown => "unknown",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_are_inclusive_on_the_better_side() {
        assert_eq!(Grade::of_duration_pct(-5.0), Grade::Good);
        assert_eq!(Grade::of_duration_pct(15.0), Grade::Fair);
        assert_eq!(Grade::of_duration_pct(-15.1), Grade::Poor);
        assert_eq!(Grade::of_duration_pct(f64::NAN), Grade::Unknown);
        assert_eq!(Grade::of_score(80.0), Grade::Good);
        assert_eq!(Grade::of_score(60.0), Grade::Fair);
        assert_eq!(Grade::of_score(59.9), Grade::Poor);
    }
}
