//! The report's ma of a furi: its holds against the teacher's, and its tempo by
//! thirds (jo, ha, kyu). Keys documented in docs/report.md.

use serde::{Deserialize, Serialize};

/// Holds and tempo parts of one furi; empty (and null) for an absent furi and in
/// reports made before furi measured them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FuriMa {
    /// Each teacher hold with the student's hold the warping path maps it to.
    #[serde(default)]
    pub holds: Vec<HoldDiff>,
    /// Teacher holds the student did not make (teacher file seconds).
    #[serde(default)]
    pub skipped_holds: Vec<HoldSpan>,
    /// Student holds the teacher did not make (session seconds).
    #[serde(default)]
    pub added_holds: Vec<HoldSpan>,
    /// The share of the student's furi time spent moving (0..1).
    #[serde(default)]
    pub moving_share: Option<f64>,
    /// The same for the teacher's furi.
    #[serde(default)]
    pub teacher_moving_share: Option<f64>,
    /// The student's tempo relative to the teacher's in each third of the teacher's
    /// furi time, percent (+ faster), as `tempo_pct`.
    #[serde(default)]
    pub tempo_parts_pct: Option<TempoParts>,
}

/// A teacher hold and the student's: teacher times in the teacher file's seconds,
/// the student's in the session's. With several teacher takes (the band of part 1
/// of issue 18), the takes' spread of `teacher_duration_s` belongs beside it here.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HoldDiff {
    pub teacher_start_s: f64,
    pub teacher_end_s: f64,
    pub teacher_duration_s: f64,
    pub student_start_s: f64,
    pub student_end_s: f64,
    pub student_duration_s: f64,
    /// Student minus teacher.
    pub duration_diff_s: f64,
}

/// A hold of one side only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HoldSpan {
    pub start_s: f64,
    pub end_s: f64,
    pub duration_s: f64,
}

/// Relative tempo, percent (+ faster), in the first, middle and last third.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TempoParts {
    pub jo: f64,
    pub ha: f64,
    pub kyu: f64,
}
