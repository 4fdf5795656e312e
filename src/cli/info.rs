use clap::Args;
use furi::marker_set::{MarkerSet, presets};
use furi::readers::{self, ReadOptions};
use furi::recording::{Format, Recording, UpAxis};
use furi::units::{Frame, FrameSpan};
use furi::vertical;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct InfoArgs {
    /// A marker file.
    pub file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The file's vertical axis, instead of detecting it.
    #[arg(long, value_name = "AXIS")]
    pub up: Option<UpAxis>,
    /// Count samples at exactly 0,0,0 as missing (some tools write them for occlusions).
    #[arg(long)]
    pub zeros_missing: bool,
    /// Marker set to check against the file (a preset name or a TOML file); default:
    /// the preset the labels fit, if any.
    #[arg(long, value_name = "PRESET|FILE")]
    pub markers: Option<String>,
}

/// What `furi info --json` prints. Field names are a contract.
#[derive(Debug, Serialize)]
struct Info {
    file: String,
    format: String,
    producer: Option<String>,
    rate_hz: f64,
    frames: usize,
    /// The file's own number of its first frame.
    first_frame: i64,
    duration_s: f64,
    markers: usize,
    labels: Vec<String>,
    /// The unit the file stores positions in (furi converts them to mm).
    units: String,
    up: String,
    /// Where `up` comes from.
    up_source: String,
    /// The marker set: the one `--markers` gave, else the preset the labels fit, if any.
    marker_set: Option<String>,
    /// Where `marker_set` comes from: "--markers" or "labels".
    marker_set_source: Option<String>,
    missing_total: usize,
    missing: Vec<Missing>,
    /// What the file's header says besides the trajectories (QTM TSV, BVH).
    #[serde(skip_serializing_if = "serde_json::Map::is_empty")]
    header: serde_json::Map<String, serde_json::Value>,
    warnings: Vec<String>,
}

#[derive(Debug, Serialize)]
struct Missing {
    label: String,
    samples: usize,
    percent: f64,
}

pub(super) fn run(args: &InfoArgs) -> anyhow::Result<ExitCode> {
    let options = ReadOptions {
        zeros_missing: args.zeros_missing,
    };
    let recording = readers::read_path_with(&args.file, &options)?;
    let chosen = match &args.markers {
        Some(spec) => {
            let set = super::load_marker_set(spec)?;
            // A set that does not fit is the answer the user asked for: say why.
            set.resolve(recording.labels())
                .map_err(|e| furi::error::Error::analysis(&args.file, e))?;
            Some((set, "--markers"))
        }
        None => presets::detect(recording.labels()).map(|set| (set, "labels")),
    };
    let (up, up_source) = vertical_axis(&recording, args.up, chosen.as_ref().map(|c| &c.0));
    let chosen = chosen.map(|(set, from)| (set.name, from));
    let info = Info::of(&args.file, &recording, (up, up_source), chosen);
    let text = if args.json {
        serde_json::to_string_pretty(&info)? + "\n"
    } else {
        info.text()
    };
    super::print_stdout(text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// The one place `info` decides the vertical axis, in the order the analysis uses:
/// `--up`; y for furi's own CSV; the standing pose (head above the feet) when a
/// marker set fits (`--markers`, or the preset the labels fit); what the file
/// declares; a label-free guess from how the markers spread; the habit of the format.
pub(super) fn vertical_axis(
    recording: &Recording,
    given: Option<UpAxis>,
    set: Option<&MarkerSet>,
) -> (UpAxis, String) {
    if let Some(up) = given {
        return (up, "--up".into());
    }
    if recording.meta.format == Format::NativeCsv {
        return (UpAxis::Y, "furi CSV is y up".into());
    }
    let standing_s = furi::analysis::Options::default().standing;
    let standing = FrameSpan::new(
        Frame(0),
        Frame(recording.rate().frames_in(standing_s).0.max(1)),
    );
    let from_pose = set
        .and_then(|set| set.resolve(recording.labels()).ok())
        .and_then(|resolved| vertical::detect_up(recording, &resolved, standing).ok());
    if let Some(estimate) = from_pose {
        return (
            estimate.up,
            format!("standing pose: {}", estimate.describe()),
        );
    }
    if let Some(up) = recording.meta.declared_up {
        let by =
            (recording.meta.producer.clone()).unwrap_or_else(|| recording.meta.format.to_string());
        return (up, format!("declared by the file ({by})"));
    }
    match vertical::detect_up_label_free(recording) {
        Ok(estimate) => (estimate.up, format!("guessed: {}", estimate.describe())),
        Err(_) => (
            readers::conventional_up(recording),
            format!("usual for {} files", recording.meta.format),
        ),
    }
}

impl Info {
    /// `marker_set`: the set's name and where it comes from.
    fn of(
        path: &Path,
        recording: &Recording,
        (up, up_source): (UpAxis, String),
        marker_set: Option<(String, &str)>,
    ) -> Info {
        let frames = recording.frame_count();
        let missing: Vec<Missing> = recording
            .labels()
            .iter()
            .zip(recording.missing_per_marker())
            .map(|(label, samples)| Missing {
                label: label.clone(),
                samples,
                percent: 100.0 * samples as f64 / frames.max(1) as f64,
            })
            .collect();
        Info {
            file: path.display().to_string(),
            format: recording.meta.format.name().to_string(),
            producer: recording.meta.producer.clone(),
            rate_hz: recording.rate().0,
            frames,
            first_frame: recording.meta.first_frame,
            duration_s: recording.duration().0,
            markers: recording.marker_count(),
            labels: recording.labels().to_vec(),
            units: recording.meta.units.name().to_string(),
            up: up.name(),
            up_source,
            marker_set_source: marker_set.as_ref().map(|(_, from)| from.to_string()),
            marker_set: marker_set.map(|(name, _)| name),
            missing_total: missing.iter().map(|m| m.samples).sum(),
            missing,
            header: recording
                .meta
                .facts
                .iter()
                .map(|(k, v)| (k.clone(), serde_json::Value::String(v.clone())))
                .collect(),
            warnings: recording.meta.warnings.clone(),
        }
    }

    /// The human block: one aligned `name  value` line per item, then the markers
    /// with their missing samples, then the warnings.
    fn text(&self) -> String {
        let mut out = String::new();
        let mut line = |name: &str, value: String| {
            let _ = writeln!(out, "{name:<12}{value}");
        };
        line("file", self.file.clone());
        line("format", self.format.clone());
        line(
            "producer",
            self.producer.clone().unwrap_or_else(|| "not stated".into()),
        );
        line(
            "rate",
            format!(
                "{} Hz",
                furi::app::tui::widgets::details::trim_rate(self.rate_hz)
            ),
        );
        let last = self.first_frame + self.frames as i64 - 1;
        line(
            "frames",
            format!(
                "{} (numbered {} to {last} in the file)",
                self.frames, self.first_frame
            ),
        );
        line("duration", format!("{:.3} s", self.duration_s));
        let converted = if self.units == "mm" {
            ""
        } else {
            ", read as mm"
        };
        line("units", format!("{}{converted}", self.units));
        line("vertical", format!("{} ({})", self.up, self.up_source));
        line(
            "marker set",
            match (&self.marker_set, self.marker_set_source.as_deref()) {
                (Some(name), Some("--markers")) => format!("{name} (from --markers)"),
                (Some(name), _) => format!("{name} (preset chosen from the labels)"),
                (None, _) => format!(
                    "none: no preset ({}) fits the labels; map them with --markers FILE",
                    presets::NAMES.join(", ")
                ),
            },
        );
        line(
            "missing",
            format!(
                "{} of {} samples ({:.1}%)",
                self.missing_total,
                self.frames * self.markers,
                100.0 * self.missing_total as f64 / (self.frames * self.markers).max(1) as f64
            ),
        );
        for (key, value) in &self.header {
            line(
                &key.replace('_', " "),
                value.as_str().unwrap_or_default().to_string(),
            );
        }
        line("markers", self.markers.to_string());
        let width = self
            .missing
            .iter()
            .map(|m| m.label.chars().count())
            .max()
            .unwrap_or(0)
            .max(5);
        let _ = writeln!(out, "  {:<width$}  {:>7}  {:>6}", "label", "missing", "");
        for m in &self.missing {
            let _ = writeln!(
                out,
                "  {:<width$}  {:>7}  {:>5.1}%",
                m.label, m.samples, m.percent
            );
        }
        if self.warnings.is_empty() {
            let _ = writeln!(out, "{:<12}none", "warnings");
        } else {
            let _ = writeln!(out, "warnings");
            for w in &self.warnings {
                let _ = writeln!(out, "  - {w}");
            }
        }
        out
    }
}
