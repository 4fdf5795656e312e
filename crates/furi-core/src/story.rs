//! A story: the teacher's recordings of its furi, one file per furi, in story order
//! (by file name); a furi's name is its file stem.
//!
//! Each teacher file starts with the standing pose. The furi inside it is the span
//! given by an optional `story.toml` in the folder:
//!
//! ```toml
//! [furi.01_hiraki]
//! start_s = 1.20
//! end_s = 6.35
//! ```
//!
//! or else found by the motion rule of [`motion_span`].
//!
//! `NN_<furi>.take2.csv`, `.take3.csv`, ... are more takes of the same furi
//! ([`takes`]): they make the teacher's band ([`crate::compare::band`]). Takes named
//! otherwise are listed under their furi (their own spans, if given, under their
//! own stems; without start_s and end_s a furi's span is found by the motion rule):
//!
//! ```toml
//! [furi.01_hiraki]
//! takes = ["hiraki_monday.c3d", "hiraki_tuesday.c3d"]
//! ```

pub mod takes;

use crate::body::features::{self, FeatureSet};
use crate::body::onset;
use crate::error::Error;
use crate::read::prepare::{Options, PreparedRecording, prepare};
use crate::units::{Frame, FrameSpan, Hz, Seconds};
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
pub use takes::TakeChoice;

/// Where a reference's span came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrimSource {
    StoryToml,
    Motion,
}

impl TrimSource {
    pub fn name(self) -> &'static str {
        match self {
            TrimSource::StoryToml => "story.toml",
            TrimSource::Motion => "motion",
        }
    }
}

/// One teacher furi.
#[derive(Clone, Debug)]
pub struct Reference {
    pub name: String,
    pub file: PathBuf,
    /// The furi inside the teacher's file: first frame and one past the last.
    pub span: FrameSpan,
    /// The furi's first and last instant, seconds from the file's first frame: between
    /// frames where story.toml says so.
    pub exact: (Seconds, Seconds),
    pub trimmed_by: TrimSource,
    pub prepared: PreparedRecording,
    /// The furi's other takes in the teacher's folder (empty with one take).
    pub takes: Vec<Reference>,
    /// The teacher's mean and spread over all takes, with two or more.
    pub band: Option<Arc<crate::compare::band::Band>>,
    /// The takes' DTW barycenter on the first take's frames and the feature set it
    /// is in, when the takes are matched by it ([`TakeChoice::Barycenter`]).
    pub barycenter: Option<Arc<(FeatureSet, features::Features)>>,
}

impl Reference {
    /// A reference whose furi is the whole frames of `span`.
    pub fn on_frames(
        name: String,
        file: PathBuf,
        span: FrameSpan,
        trimmed_by: TrimSource,
        prepared: PreparedRecording,
    ) -> Reference {
        let rate = prepared.body.rate;
        let exact = (
            rate.time_of(span.start),
            rate.time_of(Frame(span.end.0.saturating_sub(1))),
        );
        Reference {
            name,
            file,
            span,
            exact,
            trimmed_by,
            prepared,
            takes: Vec::new(),
            band: None,
            barycenter: None,
        }
    }

    pub fn rate(&self) -> Hz {
        self.prepared.body.rate
    }

    pub fn start(&self) -> Seconds {
        self.exact.0
    }

    /// The furi's last instant.
    pub fn end(&self) -> Seconds {
        self.exact.1
    }

    pub fn duration(&self) -> Seconds {
        self.end() - self.start()
    }
}

/// A story's references in story order.
#[derive(Clone, Debug)]
pub struct Story {
    pub name: String,
    pub dir: PathBuf,
    pub references: Vec<Reference>,
    /// What was odd in the folder itself (an entry named like a marker file that is
    /// not a file), each naming the entry.
    pub folder_warnings: Vec<String>,
}

impl Story {
    /// Every warning of the teacher's folder and files, each naming its file: what
    /// a session's report lists besides its own.
    pub fn warnings(&self) -> Vec<String> {
        let files = self.references.iter().flat_map(|r| {
            r.prepared
                .warnings
                .iter()
                .map(move |w| format!("teacher file {}: {w}", r.file.display()))
        });
        self.folder_warnings.iter().cloned().chain(files).collect()
    }
}

/// Entries of a story folder named like marker files that are not files (a folder
/// `02_x.csv`): skipped, and said so.
fn entries_not_files(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| is_marker_file(p) && !p.is_file())
        .map(|p| {
            format!(
                "{}: named like a teacher file but not a file (a folder?): skipped",
                p.display()
            )
        })
        .collect();
    out.sort();
    out
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct StoryToml {
    #[serde(default)]
    furi: BTreeMap<String, SpanToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpanToml {
    start_s: Option<f64>,
    end_s: Option<f64>,
    /// More takes of this furi: files of the folder, by name (or stem).
    #[serde(default)]
    takes: Vec<String>,
}

impl SpanToml {
    /// The span given, if any: both times or neither.
    fn given(&self, path: &Path, name: &str) -> Result<Option<(f64, f64)>, Error> {
        match (self.start_s, self.end_s) {
            (Some(start), Some(end)) => Ok(Some((start, end))),
            (None, None) => Ok(None),
            _ => Err(Error::config(
                path,
                format!("[furi.{name}]: give both start_s and end_s, or neither (the motion rule)"),
            )),
        }
    }
}

/// The files story.toml lists as more takes of a furi: file stem -> (the furi, its
/// place in the list). Every entry must name one file of the folder that is neither
/// the furi's own nor listed twice nor a furi with takes of its own.
fn listed_takes(
    path: &Path,
    spans: &BTreeMap<String, SpanToml>,
    files: &[PathBuf],
) -> Result<BTreeMap<String, (String, u32)>, Error> {
    let mut listed: BTreeMap<String, (String, u32)> = BTreeMap::new();
    for (furi, span) in spans {
        for (k, entry) in span.takes.iter().enumerate() {
            let named = |f: &&PathBuf| {
                f.file_name().and_then(|n| n.to_str()) == Some(entry.as_str())
                    || file_stem(f) == *entry
            };
            let Some(file) = files.iter().find(named) else {
                return Err(Error::config(
                    path,
                    format!("[furi.{furi}] takes: '{entry}' names no teacher file in the folder"),
                ));
            };
            let stem = file_stem(file);
            let problem = if stem == *furi {
                Some("is the furi's own file".to_string())
            } else if let Some((other, _)) = listed.get(&stem) {
                Some(format!("is already a take of furi '{other}'"))
            } else if spans.get(&stem).is_some_and(|s| !s.takes.is_empty()) {
                Some("is a furi with takes of its own".to_string())
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(Error::config(
                    path,
                    format!("[furi.{furi}] takes: '{entry}' {problem}"),
                ));
            }
            listed.insert(stem, (furi.clone(), k as u32));
        }
    }
    Ok(listed)
}

/// Whether a folder entry is a marker file furi should read (not a temporary or
/// hidden file still being written).
pub fn is_marker_file(path: &Path) -> bool {
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
        return false;
    };
    if name.starts_with('.')
        || name.ends_with(".part")
        || name.ends_with(".tmp")
        || name.ends_with('~')
    {
        return false;
    }
    matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("csv" | "trc" | "c3d" | "tsv" | "bvh")
    )
}

/// The marker files of a folder, sorted by name.
pub fn marker_files(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    marker_files_within(dir, None)
}

/// [`marker_files`] without symbolic links that lead out of `within`.
fn marker_files_within(dir: &Path, within: Option<&Path>) -> Result<Vec<PathBuf>, Error> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_file() && is_marker_file(p) && stays_within(p, within))
        .collect();
    files.sort();
    Ok(files)
}

/// Whether a path is not a symbolic link to somewhere outside `within` (the capture
/// folder, for the watcher: nothing outside it is read through a link).
fn stays_within(path: &Path, within: Option<&Path>) -> bool {
    let Some(root) = within else {
        return true;
    };
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => match (path.canonicalize(), root.canonicalize()) {
            (Ok(target), Ok(root)) => target.starts_with(root),
            _ => false,
        },
        Ok(_) => true,
        Err(_) => false,
    }
}

/// Loads every teacher file of a story folder.
pub fn load_story(dir: &Path, options: &Options) -> Result<Story, Error> {
    load_story_within(dir, options, None)
}

/// [`load_story`] reading nothing through a symbolic link out of `within`.
pub fn load_story_within(
    dir: &Path,
    options: &Options,
    within: Option<&Path>,
) -> Result<Story, Error> {
    load_story_choosing(dir, options, within, TakeChoice::First)
}

/// [`load_story_within`] with the take of each furi matched chosen by `choice`.
pub fn load_story_choosing(
    dir: &Path,
    options: &Options,
    within: Option<&Path>,
    choice: TakeChoice,
) -> Result<Story, Error> {
    let files = marker_files_within(dir, within)?;
    if files.is_empty() {
        return Err(Error::config(
            dir,
            "the teacher folder holds no marker files (.csv, .trc, .c3d, .tsv, .bvh)",
        ));
    }
    let toml_path = dir.join("story.toml");
    let spans = if stays_within(&toml_path, within) || !toml_path.exists() {
        read_story_toml(&toml_path)?
    } else {
        return Err(Error::config(
            &toml_path,
            "a symbolic link out of the capture folder (not followed)",
        ));
    };
    for stem in spans.keys() {
        if !files.iter().any(|f| file_stem(f) == *stem) {
            return Err(Error::config(
                &toml_path,
                format!("[furi.{stem}] names no teacher file in the folder"),
            ));
        }
    }
    let listed = listed_takes(&toml_path, &spans, &files)?;
    // The teacher's files are read and prepared on both cores; the first error in
    // file order is the one reported.
    let references: Vec<Result<Reference, Error>> = files
        .into_par_iter()
        .map(|file| {
            let prepared = prepare(&file, options)?;
            let name = file_stem(&file);
            let given = match spans.get(&name) {
                Some(span) => span.given(&toml_path, &name)?,
                None => None,
            };
            let (span, exact, trimmed_by) = match given {
                Some((start_s, end_s)) => (
                    toml_span(&toml_path, &name, (start_s, end_s), &prepared)?,
                    (Seconds(start_s), Seconds(end_s)),
                    TrimSource::StoryToml,
                ),
                None => {
                    let (span, exact) =
                        motion_span(&prepared, options).map_err(|m| Error::config(&file, m))?;
                    (span, exact, TrimSource::Motion)
                }
            };
            Ok(Reference {
                name,
                file,
                span,
                exact,
                trimmed_by,
                prepared,
                takes: Vec::new(),
                band: None,
                barycenter: None,
            })
        })
        .collect();
    let references = references.into_iter().collect::<Result<Vec<_>, _>>()?;
    let (references, take_warnings) = takes::group_listed(references, choice, &listed)?;
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("story")
        .to_string();
    Ok(Story {
        name,
        dir: dir.to_path_buf(),
        references,
        folder_warnings: entries_not_files(dir)
            .into_iter()
            .chain(take_warnings)
            .collect(),
    })
}

fn file_stem(path: &Path) -> String {
    path.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default()
        .to_string()
}

fn read_story_toml(path: &Path) -> Result<BTreeMap<String, SpanToml>, Error> {
    match std::fs::read_to_string(path) {
        Ok(text) => toml::from_str::<StoryToml>(&text)
            .map(|t| t.furi)
            .map_err(|e| Error::config(path, crate::error::toml_message(&text, &e))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(BTreeMap::new()),
        Err(e) => Err(Error::io(path, e)),
    }
}

fn toml_span(
    path: &Path,
    name: &str,
    (start_s, end_s): (f64, f64),
    prepared: &PreparedRecording,
) -> Result<FrameSpan, Error> {
    let rate = prepared.body.rate;
    let frames = prepared.body.frame_count();
    let duration = rate.time_of(Frame(frames.saturating_sub(1))).0;
    if !(start_s.is_finite() && end_s.is_finite() && 0.0 <= start_s && start_s < end_s) {
        return Err(Error::config(
            path,
            format!("[furi.{name}]: start_s must be >= 0 and before end_s"),
        ));
    }
    if end_s > duration + 0.5 / rate.0 {
        return Err(Error::config(
            path,
            format!(
                "[furi.{name}]: end_s = {} is after the file's last frame at {duration:.3} s",
                end_s
            ),
        ));
    }
    let start = rate.frame_at(Seconds(start_s));
    let end = Frame((rate.frame_at(Seconds(end_s)).0 + 1).min(frames));
    Ok(FrameSpan::new(start, end))
}

/// Share of the file's peak activity (95th percentile) above which the dancer is
/// moving; a held pose with marker noise stays well below it.
const MOTION_THRESHOLD: f32 = 0.10;
/// Motion must last this long to count, so that a twitch in the hold does not.
const MOTION_MIN_S: f64 = 0.2;

/// The motion rule: the furi is the movement after the standing pose. The activity
/// (feature speed, see [`features::activity`]) finds it: it is moving from the first
/// frame after the standing pose from which the activity stays above 10 % of the
/// file's peak for at least 0.2 s, to the last frame from which, going backwards from
/// the end of the file, the same holds. The activity is a difference of windows
/// 0.1 s either side, so those frames come early (late) by as much as the window, or
/// late (early) where a movement starts (ends) gently: the boundaries are then placed
/// where the parts' speed leaves (reaches) its noise floor ([`onset`]), within 0.5 s
/// of them. Returns the frames and the exact times.
pub(crate) fn motion_span(
    prepared: &PreparedRecording,
    options: &Options,
) -> Result<(FrameSpan, (Seconds, Seconds)), String> {
    let body = &prepared.body;
    let rate = body.rate;
    let set = FeatureSet::common(body, body);
    let feats = features::compute(body, &set);
    let activity = features::activity(&feats);
    let standing = rate.frames_in(options.standing).0.min(activity.len());
    let moving = &activity[standing..];
    let mut sorted: Vec<f32> = moving.to_vec();
    sorted.sort_by(f32::total_cmp);
    let Some(&peak) = sorted.get(sorted.len() * 95 / 100) else {
        return Err("the teacher file is no longer than its standing pose".into());
    };
    let threshold = peak * MOTION_THRESHOLD;
    let run = rate.frames_in(Seconds(MOTION_MIN_S)).0.max(1);
    let sustained =
        |i: usize| i + run <= moving.len() && moving[i..i + run].iter().all(|&a| a > threshold);
    let sustained_back =
        |i: usize| i + 1 >= run && moving[i + 1 - run..=i].iter().all(|&a| a > threshold);
    let first = (0..moving.len()).find(|&i| sustained(i));
    let last = (0..moving.len()).rev().find(|&i| sustained_back(i));
    let (a, b) = match (first, last) {
        (Some(a), Some(b)) if b > a && peak > 0.0 => (standing + a, standing + b),
        _ => {
            return Err(
                "no motion found after the standing pose (give the furi's span in story.toml)"
                    .into(),
            );
        }
    };
    let (start, end) = rest_boundaries(&feats, &set, standing, (a, b), rate);
    let span = FrameSpan::new(
        Frame(start.floor() as usize),
        Frame(((end.ceil() as usize) + 1).min(body.frame_count())),
    );
    Ok((span, (Seconds(start / rate.0), Seconds(end / rate.0))))
}

/// How far from the activity's frames the movement's own boundaries may lie.
const REST_SEARCH_S: f64 = 0.5;
/// The lowest level the speed must rise through: this many times its noise,
const REST_LEVEL_NOISE: f64 = 4.0;
/// and at least this share of the file's fast movement.
const REST_LEVEL_SHARE: f64 = 0.03;

/// Where the movement between the activity's frames `(a, b)` leaves rest and comes
/// back to it (fractional frames); each stays at the activity's frame where the
/// speed does not say.
fn rest_boundaries(
    feats: &features::Features,
    set: &FeatureSet,
    standing: usize,
    (a, b): (usize, usize),
    rate: Hz,
) -> (f64, f64) {
    let speeds = features::speeds(feats, set);
    let parts = set.parts();
    let summed: Vec<f64> = (0..speeds.frames())
        .map(|i| speeds.row(i)[..parts].iter().map(|v| f64::from(*v)).sum())
        .collect();
    let still = &summed[..standing.clamp(1, summed.len())];
    let mean = still.iter().sum::<f64>() / still.len() as f64;
    let noise = (still.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / still.len() as f64).sqrt();
    let above: Vec<f64> = summed.iter().map(|v| (v - mean).max(0.0)).collect();
    let mut sorted = above[standing.min(above.len())..].to_vec();
    sorted.sort_by(f64::total_cmp);
    let fast = sorted.get(sorted.len() * 95 / 100).copied().unwrap_or(0.0);
    let level = (REST_LEVEL_NOISE * noise).max(REST_LEVEL_SHARE * fast);
    let reach = (REST_SEARCH_S * rate.0).round() as usize;
    let n = above.len();
    let near = |t: f64, at: usize| (t - at as f64).abs() <= reach as f64;
    let half = features::speed_half_window(rate);
    let start = onset::leaves_rest_smoothed(
        &above,
        (a.saturating_sub(reach).max(standing), (a + reach).min(n)),
        level,
        half,
    )
    .filter(|&t| near(t, a))
    .unwrap_or(a as f64);
    let end = onset::comes_to_rest_smoothed(
        &above,
        (b.saturating_sub(reach), (b + reach + 1).min(n)),
        level,
        half,
    )
    .filter(|&t| near(t, b))
    .unwrap_or(b as f64);
    if end > start {
        (start, end)
    } else {
        (a as f64, b as f64)
    }
}
