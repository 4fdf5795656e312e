//! Ground truth: where each furi really is in each file of a capture folder.
//! `ground_truth.json` is a contract: `furi eval` reads it, the samples' and the
//! evaluation corpus's generators write it, with these types.

use crate::units::{Hz, Seconds};
use serde::{Deserialize, Serialize};

/// One furi's true span in a file, seconds from the file's first frame: `start` is
/// the frame its motion leaves the base pose (the last frame still in it), `end` the
/// first frame it is back in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthSpan {
    pub name: String,
    #[serde(rename = "start_s")]
    pub start: Seconds,
    #[serde(rename = "end_s")]
    pub end: Seconds,
}

impl TruthSpan {
    /// The span of a motion from `start` to `end` seconds, on the frames of `rate`.
    pub fn on_frames(name: &str, start: f64, end: f64, rate: Hz) -> TruthSpan {
        // A hair of tolerance so that a time printed at a frame stays on that frame.
        let first = (start * rate.0 + 1e-6).floor();
        let last = (end * rate.0 - 1e-6).ceil();
        TruthSpan {
            name: name.to_string(),
            start: Seconds(round6(first / rate.0)),
            end: Seconds(round6(last / rate.0)),
        }
    }

    pub fn duration(&self) -> Seconds {
        self.end - self.start
    }
}

/// Times are written with microsecond precision.
pub fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// One student session of the samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionTruth {
    /// Path relative to the capture folder, `/`-separated.
    pub file: String,
    pub story: String,
    #[serde(default)]
    pub student: String,
    #[serde(default)]
    pub take: u32,
    /// The furi danced, in the order danced; a left-out furi is absent, a repeated
    /// one appears twice.
    pub furi: Vec<TruthSpan>,
    /// What kind of motion the session is made of ("synthetic", "real"), where a
    /// corpus mixes them; `furi eval` sums each kind apart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
}

/// One teacher file of the samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TeacherTruth {
    pub file: String,
    pub story: String,
    pub name: String,
    pub start_s: f64,
    pub end_s: f64,
}

/// The whole `ground_truth.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// The rate of every file, where they share one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    #[serde(default)]
    pub generator: String,
    pub sessions: Vec<SessionTruth>,
    /// The teacher files' true spans, where the generator knows them.
    #[serde(default)]
    pub teacher: Vec<TeacherTruth>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_snap_outwards_to_frames() {
        let s = TruthSpan::on_frames("x", 1.01, 2.99, Hz(10.0));
        assert_eq!((s.start, s.end), (Seconds(1.0), Seconds(3.0)));
        let exact = TruthSpan::on_frames("x", 1.2, 5.8, Hz(60.0));
        assert_eq!((exact.start, exact.end), (Seconds(1.2), Seconds(5.8)));
    }

    #[test]
    fn json_uses_the_contract_names() {
        let s = TruthSpan::on_frames("01_nami", 1.0, 2.5, Hz(60.0));
        let text = serde_json::to_string(&s).unwrap();
        assert_eq!(text, r#"{"name":"01_nami","start_s":1.0,"end_s":2.5}"#);
    }
}
