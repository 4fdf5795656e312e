//! Preparation: a marker file read and made ready for matching. The marker set
//! (from the labels), the vertical axis, gap filling (rigid-body, then spline for
//! short gaps), an optional low-pass, the method's device frame (y up), body frames
//! and angles; and the options all of it takes.

use crate::body::angles::AngleSeries;
use crate::body::body_frame::BodyMotion;
use crate::error::{AnalysisError, Error};
use crate::read::marker_set::Role;
use crate::read::marker_set::{MarkerSet, presets};
use crate::read::{filter, gaps, readers, vertical};
use crate::recording::{Format, Recording, UpAxis};
use crate::report::GapNote;
use crate::units::{Frame, FrameSpan, Hz, Seconds};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which matching criterion extracts the furi.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// Anchor-free features, one-pass subsequence DTW (default).
    Features,
    /// The paper's literal criterion: anchored coordinates at each candidate start.
    Anchored,
}

impl Criterion {
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Features => "features",
            Criterion::Anchored => "anchored",
        }
    }
}

/// Options of the analysis; `Default` gives the documented defaults.
#[derive(Clone, Debug)]
pub struct Options {
    /// The file's vertical axis; None: y for furi's own CSV, else detected.
    pub up: Option<UpAxis>,
    /// None: the preset that fits the labels, else paper32.
    pub markers: Option<MarkerSet>,
    /// Length of the standing pose at the start of every recording.
    pub standing: Seconds,
    /// Gaps up to this long are filled by interpolation.
    pub max_gap: Seconds,
    pub criterion: Criterion,
    pub lowpass_hz: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            up: None,
            markers: None,
            standing: Seconds(0.5),
            max_gap: Seconds(0.25),
            criterion: Criterion::Features,
            lowpass_hz: None,
        }
    }
}

/// A recording ready for matching: in device coordinates, gaps filled, body motion.
#[derive(Clone, Debug)]
pub struct PreparedRecording {
    pub path: PathBuf,
    /// The file's size and modification time as it was read (none for a recording
    /// that has no file), which the report records so that a later run knows it.
    pub file: FileFacts,
    /// What the reader learnt of the file (format, producer, units, warnings).
    pub source: crate::recording::SourceMeta,
    pub marker_set: String,
    /// Where the marker set came from (given, chosen from the labels, the default).
    pub marker_set_source: String,
    /// The number of markers (labels) in the file.
    pub markers: usize,
    pub up: UpAxis,
    /// Which rule decided the vertical axis.
    pub up_source: String,
    pub gaps: Vec<GapNote>,
    /// Per role (by [`Role::index`]), the labels of the markers that play it, to
    /// find what gap filling did to each angle.
    pub role_labels: Vec<Vec<String>>,
    pub body: BodyMotion,
    pub angles: AngleSeries,
    pub warnings: Vec<String>,
}

/// What the file system said of a file when it was read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FileFacts {
    pub size_bytes: u64,
    pub modified_unix_ms: Option<i64>,
}

impl FileFacts {
    /// The file at `path` as it is now; zero and none where it cannot be seen.
    pub fn of(path: &Path) -> FileFacts {
        let meta = std::fs::metadata(path).ok();
        FileFacts {
            size_bytes: meta.as_ref().map_or(0, |m| m.len()),
            modified_unix_ms: meta
                .as_ref()
                .and_then(|m| m.modified().ok())
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map(|d| d.as_millis() as i64),
        }
    }
}

/// Reads and prepares one marker file.
pub fn prepare(path: &Path, options: &Options) -> Result<PreparedRecording, Error> {
    let recording = readers::read_path(path)?;
    prepare_recording(path, recording, options)
}

/// Prepares a recording already in memory (`path` names it in errors).
///
/// Order: marker set (from the labels), vertical axis, gap filling (rigid-body, then
/// spline for short gaps), optional low-pass, then the method's device frame (y up),
/// body frames and angles.
pub fn prepare_recording(
    path: &Path,
    recording: Recording,
    options: &Options,
) -> Result<PreparedRecording, Error> {
    let fail = |e: AnalysisError| Error::analysis(path, e);
    let mut recording = recording;
    let mut warnings = recording.meta.warnings.clone();
    let (marker_set, marker_set_source) = match &options.markers {
        Some(set) => (set.clone(), "given"),
        None => match presets::detect(recording.labels()) {
            Some(set) => (set, "chosen from the labels"),
            None => (
                MarkerSet::paper32(),
                "the default (no preset fits the labels)",
            ),
        },
    };
    let resolved = marker_set.resolve(recording.labels()).map_err(fail)?;
    let standing = FrameSpan::new(
        Frame(0),
        Frame(recording.rate().frames_in(options.standing).0.max(1)),
    );
    let (up, up_source) =
        choose_up(&recording, &resolved, standing, options, &mut warnings).map_err(fail)?;
    let markers = recording.marker_count();
    let max_gap = recording.rate().frames_in(options.max_gap);
    let clusters = presets::rigid_clusters(recording.labels());
    let mut gaps = gaps::fill(&mut recording, max_gap, &clusters);
    if let Some(hz) = options.lowpass_hz {
        let note = filter::lowpass(&mut recording, Hz(hz)).map_err(fail)?;
        warnings.push(format!("filtered: {note}"));
    }
    let recording = recording.to_y_up(up);
    let roles = resolved.extract(&recording);
    let role_labels: Vec<Vec<String>> = Role::ALL
        .iter()
        .map(|&role| {
            resolved
                .markers_of(role)
                .iter()
                .filter_map(|&m| recording.labels().get(m).cloned())
                .collect()
        })
        .collect();
    // Only the roles go on: the whole marker set is not kept for the analysis.
    let source = recording.meta.clone();
    drop(recording);
    let body = BodyMotion::new(roles, standing).map_err(fail)?;
    note_waist_fill(&body, &role_labels, &mut gaps, &mut warnings);
    for (span, problem) in &body.waist_gaps {
        let bridged = body
            .bridged
            .iter()
            .any(|b| b.start <= span.start && span.end <= b.end);
        warnings.push(format!(
            "waist triangle {} at {:.3}-{:.3} s ({} frames): {}",
            match problem {
                crate::body::body_frame::WaistProblem::Missing => "missing",
                crate::body::body_frame::WaistProblem::Degenerate => "degenerate",
            },
            body.rate.time_of(span.start).0,
            body.rate.time_of(span.end).0,
            span.len().0,
            if bridged {
                "their body frame is interpolated from the frames either side"
            } else {
                "those frames have no body frame"
            }
        ));
    }
    let angles = AngleSeries::when_asked(Arc::clone(&body.posture));
    Ok(PreparedRecording {
        file: FileFacts::of(path),
        path: path.to_path_buf(),
        source,
        marker_set: resolved.name.clone(),
        marker_set_source: marker_set_source.to_string(),
        markers,
        up,
        up_source,
        gaps,
        role_labels,
        body,
        angles,
        warnings,
    })
}

/// The waist markers the body put back from the other two: counted as filled from
/// their cluster in their gap notes (where one label plays the role), and told.
fn note_waist_fill(
    body: &BodyMotion,
    role_labels: &[Vec<String>],
    gaps: &mut [GapNote],
    warnings: &mut Vec<String>,
) {
    for filled in &body.waist_filled {
        if let [label] = role_labels[filled.role.index()].as_slice()
            && let Some(note) = gaps.iter_mut().find(|g| &g.marker == label)
        {
            gaps::note_cluster_fill(note, &filled.filled);
        }
        warnings.push(format!(
            "waist marker {} ({}) hidden at {:.3}-{:.3} s ({} frames, {} filled): put back \
             from the other two, its tilt about them interpolated",
            filled.role.key(),
            role_labels[filled.role.index()].join("+"),
            body.rate.time_of(filled.span.start).0,
            body.rate.time_of(filled.span.end).0,
            filled.span.len().0,
            filled.frames(),
        ));
    }
}

/// The vertical axis: `--up` if given; y for furi's own CSV (the method's capture
/// frame), with a warning if the standing pose says otherwise; else detected from the
/// standing pose, else what the file declares. With the axis, which rule decided.
fn choose_up(
    recording: &Recording,
    resolved: &crate::read::marker_set::ResolvedMarkerSet,
    standing: FrameSpan,
    options: &Options,
    warnings: &mut Vec<String>,
) -> Result<(UpAxis, String), AnalysisError> {
    if let Some(up) = options.up {
        return Ok((up, "given".into()));
    }
    let detected = vertical::detect_up(recording, resolved, standing);
    if recording.meta.format == Format::NativeCsv {
        if let Ok(d) = &detected
            && d.up != UpAxis::Y
        {
            warnings.push(format!(
                "the standing pose suggests {} is up, not y ({}); give --up if so",
                d.up,
                d.describe()
            ));
        }
        return Ok((UpAxis::Y, "furi CSV is y up".into()));
    }
    match (detected, declared_up(recording)) {
        (Ok(d), _) => Ok((d.up, format!("standing pose: {}", d.describe()))),
        (Err(_), Some(declared)) => {
            warnings.push(format!(
                "vertical axis {declared} as the file declares it (the standing pose did not tell)"
            ));
            Ok((declared, "declared by the file".into()))
        }
        (Err(e), None) => Err(e),
    }
}

fn declared_up(recording: &Recording) -> Option<UpAxis> {
    recording.meta.declared_up
}
