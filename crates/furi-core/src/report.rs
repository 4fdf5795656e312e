//! The furi report: what `furi analyze --json` prints and the watcher stores in
//! `reports/`. Field names are a contract (docs/report.md documents them).

use serde::{Deserialize, Serialize};
use std::path::Path;

pub mod ma;
pub mod quality;

pub const SCHEMA_VERSION: u32 = 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    pub schema: u32,
    pub furi_version: String,
    pub session: SessionInfo,
    pub story: StoryInfo,
    pub method: MethodInfo,
    /// One entry per furi of the story, in story order.
    pub furi: Vec<FuriResult>,
    pub summary: Summary,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionInfo {
    pub file: String,
    pub format: String,
    /// Size and modification time of the file analysed, to know whether a report is current.
    pub file_size: u64,
    pub modified_unix_ms: Option<i64>,
    pub rate_hz: f64,
    pub frames: usize,
    pub duration_s: f64,
    pub marker_set: String,
    /// Where the marker set came from: "given" (furi.toml or `--markers`), "chosen
    /// from the labels", or the default. Empty in reports made before it was kept.
    #[serde(default)]
    pub marker_set_source: String,
    /// How many markers the file holds (0 in older reports).
    #[serde(default)]
    pub markers: usize,
    pub up: String,
    /// Which rule decided the vertical axis ("given", "furi CSV is y up", "standing
    /// pose: ...", "declared by the file"). Empty in older reports.
    #[serde(default)]
    pub up_source: String,
    /// What gap filling did, per marker.
    pub gaps: Vec<GapNote>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GapNote {
    pub marker: String,
    pub filled: usize,
    pub unfilled_frames: usize,
    pub method: String,
    /// The marker's missing stretches before filling, session frames `[first, one
    /// past the last]` (empty in older reports).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gaps: Vec<[usize; 2]>,
    /// The stretches still missing after filling, the same way.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unfilled: Vec<[usize; 2]>,
    /// The stretches filled from the marker's rigid cluster, the same way (what else
    /// of `gaps` is not `unfilled` the spline filled).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rigid: Vec<[usize; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoryInfo {
    pub name: String,
    pub dir: String,
    pub references: Vec<ReferenceInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceInfo {
    pub name: String,
    pub file: String,
    /// The furi inside the teacher's file, seconds from its first frame.
    pub start_s: f64,
    pub end_s: f64,
    pub duration_s: f64,
    /// "story.toml" or "motion" (the trimming rule).
    pub trimmed_by: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodInfo {
    pub criterion: String,
    pub features: String,
    pub step_pattern: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuriResult {
    pub name: String,
    pub present: bool,
    pub confidence: f64,
    /// Seconds from the session's first frame; NaN (null in the JSON) for an absent
    /// furi, which is nowhere.
    #[serde(with = "nan_as_null")]
    pub start_s: f64,
    #[serde(with = "nan_as_null")]
    pub end_s: f64,
    pub duration_s: f64,
    pub teacher_duration_s: f64,
    /// Student minus teacher.
    pub duration_diff_s: f64,
    pub duration_diff_pct: f64,
    /// Length-normalised matching cost (lower is closer).
    pub cost: f64,
    pub start_frame: usize,
    pub end_frame: usize,
    /// Imitation score 0..100.
    pub score: f64,
    /// Per angle, the difference from the teacher along the warping path.
    pub angles: Vec<AngleDiff>,
    /// Chain-level differences (arm chains, leg chains as a whole).
    pub chains: Vec<ChainDiff>,
    /// Student tempo relative to the teacher along the furi, percent (positive: faster).
    pub tempo_pct: Vec<f64>,
    /// Angle traces for display, resampled to a fixed number of points.
    pub traces: Vec<AngleTrace>,
    /// For each trace point, the aligned (session frame, teacher file frame).
    pub aligned_frames: Vec<[usize; 2]>,
    /// How each boundary was placed: "pass" (where the student passes through the
    /// furi's first or last pose), "movement" (by the teacher's movement profile),
    /// "pose" (by the teacher's pose trajectory, where the movement profile fitted
    /// as well elsewhere; at least half way from the profile's place to the pose's,
    /// "movement" where less),
    /// "filled" (the student was not seen there: by the movement profile over the
    /// samples filled over the gap), "first pass" (nothing fitted: where the first
    /// pass put it), "neighbour" (it crossed the neighbouring furi's boundary, which
    /// was more certain, and was moved onto it),
    /// "anchored" (the paper's criterion); empty for an absent furi.
    #[serde(default)]
    pub start_placed_by: String,
    #[serde(default)]
    pub end_placed_by: String,
    /// Against the teacher's spread over several takes of the furi; absent with one
    /// take (see [`crate::compare::band`]).
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub band: Option<FuriBand>,
    /// Holds and tempo by thirds (`holds`, `skipped_holds`, `added_holds`,
    /// `moving_share`, `teacher_moving_share`, `tempo_parts_pct`).
    #[serde(flatten)]
    pub ma: ma::FuriMa,
    /// Data quality per angle (`angle_quality`, `score_unweighted`).
    #[serde(flatten)]
    pub data_quality: quality::FuriQuality,
}

/// A found furi against the teacher's several takes (keys of the furi's object).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuriBand {
    /// How many takes of the furi the teacher's folder holds, the first included.
    pub teacher_takes: usize,
    /// Each take's furi duration, the first take (the reference matched) first.
    pub teacher_durations_s: Vec<f64>,
    pub teacher_duration_mean_s: f64,
    /// Standard deviation (n - 1) of the takes' durations, floored at 0.05 s.
    pub teacher_duration_sd_s: f64,
    /// (duration - teacher mean) / (sd * sqrt(1 + 1/n)).
    pub duration_z: f64,
    /// |duration_z| <= 2.
    pub within_teacher_range: bool,
    /// Per chain, the root mean square of its angles' `z_rms`.
    pub chains_z: Vec<ChainZ>,
    /// The teacher's tempo spread over the takes at each `tempo_pct` point, percent
    /// (floored at 2).
    pub teacher_tempo_sd_pct: Vec<f64>,
    /// The student's tempo at each point in those spreads, from the takes' mean tempo.
    pub tempo_z: Vec<f64>,
    /// The teacher's mean and spread at the trace points, per angle.
    pub trace_band: Vec<TraceBand>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainZ {
    pub name: String,
    pub z_rms: f64,
}

/// One angle against the teacher's spread (keys of the angle's object).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleBand {
    /// The teacher's spread over the furi: the root of the mean variance over the
    /// takes, floored at 1 deg.
    pub teacher_sd_deg: f64,
    /// The mean along the path of (student - teacher mean) / spread: signed.
    pub z: f64,
    /// The root mean square of the same: about 1 for a student inside the teacher's
    /// own variation.
    pub z_rms: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceBand {
    pub name: String,
    /// The mean of the teacher's takes at the trace points, degrees.
    pub teacher_mean: Vec<Option<f32>>,
    /// Their spread there, degrees (floored at 1).
    pub teacher_sd: Vec<Option<f32>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleDiff {
    pub name: String,
    pub mean_abs_diff_deg: f64,
    pub rms_diff_deg: f64,
    /// Mean of student minus teacher (signed).
    pub mean_diff_deg: f64,
    /// Against the teacher's spread, with several takes.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub band: Option<AngleBand>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainDiff {
    pub name: String,
    pub angles: Vec<String>,
    pub rms_diff_deg: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleTrace {
    pub name: String,
    /// Student's angle over the furi (degrees, NaN-free: gaps as null).
    pub student: Vec<Option<f32>>,
    /// Teacher's angle at the aligned points of the warping path.
    pub teacher: Vec<Option<f32>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub furi_found: usize,
    pub furi_expected: usize,
    /// Session imitation score 0..100 (mean of present furi's scores, 0 for absent ones).
    pub score: f64,
    pub total_duration_diff_s: f64,
    pub mean_abs_duration_diff_s: f64,
}

impl Report {
    /// Indented, for people (`furi analyze --json`).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// On one line, for the report files: the traces are most of a report, and
    /// indenting them more than doubles its size.
    pub fn to_json_compact(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    pub fn from_json(text: &str) -> Result<Report, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    /// The teacher reference of the `index`th furi: by position when the report lists
    /// one reference per furi, else by name (a furi danced twice).
    pub fn reference_of(&self, index: usize) -> Option<&ReferenceInfo> {
        let furi = self.furi.get(index)?;
        let refs = &self.story.references;
        refs.get(index)
            .filter(|r| refs.len() == self.furi.len() && r.name == furi.name)
            .or_else(|| refs.iter().find(|r| r.name == furi.name))
    }

    /// The furi table as CSV (one row per furi).
    pub fn furi_csv(&self) -> String {
        let mut out = String::from(
            "name,present,confidence,start_s,end_s,duration_s,teacher_duration_s,duration_diff_s,duration_diff_pct,cost,score\n",
        );
        for f in &self.furi {
            out.push_str(&format!(
                "{},{},{:.3},{},{},{:.4},{:.4},{:.4},{:.2},{:.5},{:.1}\n",
                csv_field(&f.name),
                f.present,
                f.confidence,
                csv_time(f.start_s),
                csv_time(f.end_s),
                f.duration_s,
                f.teacher_duration_s,
                f.duration_diff_s,
                f.duration_diff_pct,
                f.cost,
                f.score
            ));
        }
        out
    }
}

/// A time that may be undefined: NaN in memory, null in the JSON (older reports' 0
/// is read as it is).
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub(crate) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// A time to four decimals, empty where there is none (an absent furi).
fn csv_time(t: f64) -> String {
    if t.is_finite() {
        format!("{t:.4}")
    } else {
        String::new()
    }
}

/// How much of a furi's samples gap filling made up, and how much is still missing:
/// shares of all its samples (frames x markers), and the marker most made up.
#[derive(Clone, Debug, PartialEq)]
pub struct Quality {
    pub filled: f64,
    pub missing: f64,
    /// The marker with the most samples filled or missing in the furi: its label,
    /// and its filled and missing shares of the furi's frames.
    pub worst: Option<(String, f64, f64)>,
}

/// Frames of `spans` (`[first, one past the last]`) inside `[a, b)`.
fn overlap(spans: &[[usize; 2]], a: usize, b: usize) -> usize {
    spans
        .iter()
        .map(|&[s, e]| e.min(b).saturating_sub(s.max(a)))
        .sum()
}

impl Report {
    /// The data quality inside a present furi; None for an absent one or a report
    /// made before furi kept the gaps' places.
    pub fn quality(&self, furi: &FuriResult) -> Option<Quality> {
        let markers = self.session.markers;
        if !furi.present || markers == 0 {
            return None;
        }
        let (a, b) = (furi.start_frame, furi.end_frame + 1);
        let frames = b.saturating_sub(a).max(1);
        let mut filled = 0;
        let mut missing = 0;
        let mut worst: Option<(String, usize, usize)> = None;
        for g in &self.session.gaps {
            let left = overlap(&g.unfilled, a, b);
            let made_up = overlap(&g.gaps, a, b).saturating_sub(left);
            filled += made_up;
            missing += left;
            if made_up + left > 0 && worst.as_ref().is_none_or(|w| w.1 + w.2 < made_up + left) {
                worst = Some((g.marker.clone(), made_up, left));
            }
        }
        let samples = (frames * markers) as f64;
        Some(Quality {
            filled: filled as f64 / samples,
            missing: missing as f64 / samples,
            worst: worst.map(|(m, f, l)| (m, f as f64 / frames as f64, l as f64 / frames as f64)),
        })
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// A file a report names, found again from wherever furi runs now. A report records
/// paths as they were given when it was made, relative to the working folder of that
/// run; so the file's name is looked for first in each of `folders` (the folders
/// the caller knows hold it: a story's teacher folder, say), and only then the path
/// as recorded. None when it is in none of them.
pub fn locate(recorded: &str, folders: &[&Path]) -> Option<std::path::PathBuf> {
    let recorded = Path::new(recorded);
    let name = recorded.file_name()?;
    folders
        .iter()
        .map(|dir| dir.join(name))
        .chain(std::iter::once(recorded.to_path_buf()))
        .find(|p| p.is_file())
}

/// Writes a file atomically: a temporary file in the same folder, synced, then renamed
/// over the target, so a crash leaves the old file or the new one, never half of one.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut builder = tempfile::Builder::new();
    builder.prefix(".furi-").suffix(".tmp");
    // A report is read by others (the lab's scripts, a colleague): the permissions
    // of any new file under the umask, not the temporary file's private 0600.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder.tempfile_in(dir)?;
    tmp.write_all(contents)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The process's umask, from /proc (Linux).
    #[cfg(target_os = "linux")]
    fn umask() -> u32 {
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let line = status.lines().find(|l| l.starts_with("Umask:")).unwrap();
        u32::from_str_radix(line["Umask:".len()..].trim(), 8).unwrap()
    }

    #[test]
    fn a_recorded_path_is_found_again_from_another_working_folder() {
        let dir = tempfile::tempdir().unwrap();
        let story = dir.path().join("capture/teacher/sakura");
        std::fs::create_dir_all(&story).unwrap();
        std::fs::write(story.join("01_hiraki.csv"), "x").unwrap();
        // Recorded relative to a working folder that is not this one.
        let recorded = "capture/teacher/sakura/01_hiraki.csv";
        assert_eq!(locate(recorded, &[]), None);
        assert_eq!(
            locate(recorded, &[Path::new("/nowhere"), &story]),
            Some(story.join("01_hiraki.csv"))
        );
        // An absolute path that still holds is taken as it is.
        let absolute = story.join("01_hiraki.csv");
        assert_eq!(
            locate(absolute.to_str().unwrap(), &[]),
            Some(absolute.clone())
        );
        assert_eq!(locate("", &[&story]), None);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn an_atomic_write_gives_a_new_file_s_permissions_and_leaves_no_temporary() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("take1.json");
        write_atomic(&path, b"old").unwrap();
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o666 & !umask());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["take1.json"]);
    }
}
