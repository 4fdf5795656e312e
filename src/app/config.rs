//! What the watcher is told: the command line's settings and the capture folder's
//! optional `furi.toml`.
//!
//! ```toml
//! [markers]            # the marker-set file format (preset + [markers.roles])
//! preset = "paper32"
//!
//! [analysis]           # every key optional; defaults as `furi analyze`
//! up = "z"             # x, y, z, -x, -y, -z
//! standing = 0.5       # seconds
//! max_gap = 0.25       # seconds
//! lowpass = 6.0        # Hz
//! criterion = "features"   # or "anchored"
//!
//! [watch]
//! settle = 0.75        # seconds a file must be left alone before it is complete
//!
//! [students]
//! pattern = "{student}_{take}"   # how a session's file stem names its student
//! ```
//!
//! `--markers` on the command line wins over `[markers]`. The command line reads the
//! same file for a session inside a capture folder ([`folder_options`]).

use super::gate::WorkerGate;
use furi_core::analysis::{Criterion, Options};
use furi_core::read::marker_set::{MarkerSet, MarkerSetFile};
use furi_core::recording::UpAxis;
use furi_core::units::Seconds;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How `furi watch` was started.
#[derive(Clone, Debug)]
pub struct WatchSettings {
    /// The capture folder.
    pub dir: PathBuf,
    /// Poll every interval instead of native file events.
    pub poll: Option<Duration>,
    /// A marker set from the command line, over furi.toml's.
    pub markers: Option<MarkerSet>,
    /// Holds each analysis while closed (tests only).
    pub gate: Option<WorkerGate>,
}

impl WatchSettings {
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        WatchSettings {
            dir: dir.into(),
            poll: None,
            markers: None,
            gate: None,
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FuriToml {
    markers: Option<MarkerSetFile>,
    #[serde(default)]
    analysis: AnalysisTable,
    #[serde(default)]
    watch: WatchTable,
    #[serde(default)]
    students: StudentsTable,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct WatchTable {
    settle: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudentsTable {
    pattern: Option<String>,
}

/// How long a file must be left alone after its writer closed it before it is taken
/// as complete (native events), and before a file that does not parse is an error.
pub const DEFAULT_SETTLE: Duration = Duration::from_millis(750);

/// Everything a furi.toml sets.
#[derive(Clone, Debug)]
pub struct FolderConfig {
    pub options: Options,
    pub settle: Duration,
    /// `[students] pattern`, checked.
    pub student_pattern: Option<furi_core::students::StemPattern>,
}

impl Default for FolderConfig {
    fn default() -> Self {
        FolderConfig {
            options: Options::default(),
            settle: DEFAULT_SETTLE,
            student_pattern: None,
        }
    }
}

/// A capture folder's configuration as the watcher loaded it.
#[derive(Clone, Debug, Default)]
pub struct LoadedConfig {
    pub config: FolderConfig,
    /// Why furi.toml could not be used (the defaults are), whole.
    pub error: Option<String>,
    /// Whether a furi.toml was read (and used).
    pub from_file: bool,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AnalysisTable {
    up: Option<UpAxis>,
    standing: Option<f64>,
    max_gap: Option<f64>,
    lowpass: Option<f64>,
    criterion: Option<String>,
}

/// The options a furi.toml text gives, or the one-line reason it is wrong.
pub fn parse_furi_toml(text: &str) -> Result<Options, String> {
    parse_config(text).map(|c| c.options)
}

/// Everything a furi.toml text sets, or the one-line reason it is wrong.
pub fn parse_config(text: &str) -> Result<FolderConfig, String> {
    let file: FuriToml =
        toml::from_str(text).map_err(|e| furi_core::error::toml_message(text, &e))?;
    let settle = match file.watch.settle {
        None => DEFAULT_SETTLE,
        Some(s) if s.is_finite() && (0.0..=600.0).contains(&s) => Duration::from_secs_f64(s),
        Some(_) => return Err("[watch] settle must be 0 to 600 seconds".into()),
    };
    let student_pattern = match &file.students.pattern {
        None => None,
        Some(p) => Some(
            furi_core::students::StemPattern::parse(p)
                .map_err(|e| format!("[students] pattern: {e}"))?,
        ),
    };
    Ok(FolderConfig {
        options: analysis_options(&file)?,
        settle,
        student_pattern,
    })
}

fn analysis_options(file: &FuriToml) -> Result<Options, String> {
    let mut options = Options::default();
    if let Some(markers) = &file.markers {
        options.markers =
            Some(MarkerSet::from_file(markers).map_err(|e| format!("[markers]: {e}"))?);
    }
    let a = &file.analysis;
    options.up = a.up;
    if let Some(s) = a.standing {
        if !(s.is_finite() && s > 0.0) {
            return Err("[analysis] standing must be a positive number of seconds".into());
        }
        options.standing = Seconds(s);
    }
    if let Some(g) = a.max_gap {
        if !(g.is_finite() && g >= 0.0) {
            return Err("[analysis] max_gap must be zero or a positive number of seconds".into());
        }
        options.max_gap = Seconds(g);
    }
    if let Some(hz) = a.lowpass {
        if !(hz.is_finite() && hz > 0.0) {
            return Err("[analysis] lowpass must be a positive frequency in Hz".into());
        }
        options.lowpass_hz = Some(hz);
    }
    options.criterion = match a.criterion.as_deref() {
        None | Some("features") => Criterion::Features,
        Some("anchored") => Criterion::Anchored,
        Some(other) => {
            return Err(format!(
                "[analysis] unknown criterion '{other}' (features or anchored)"
            ));
        }
    };
    Ok(options)
}

/// The options of a capture folder: furi.toml's (defaults when there is none), with
/// `--markers` over them. A furi.toml that cannot be used gives the defaults and its
/// error, to be shown.
pub fn load_options(config: &Path, markers: Option<&MarkerSet>) -> (Options, Option<String>) {
    let loaded = load_config(config, markers);
    (loaded.config.options, loaded.error)
}

/// [`load_options`] with the rest of furi.toml (settle time, student pattern).
pub fn load_config(config: &Path, markers: Option<&MarkerSet>) -> LoadedConfig {
    let mut loaded = match read_inside(config) {
        Ok(text) => match parse_config(&text) {
            Ok(c) => LoadedConfig {
                config: c,
                error: None,
                from_file: true,
            },
            Err(e) => LoadedConfig {
                error: Some(format!("furi.toml: {e} (defaults used)")),
                ..LoadedConfig::default()
            },
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => LoadedConfig::default(),
        Err(e) => LoadedConfig {
            error: Some(format!("furi.toml: cannot read: {e} (defaults used)")),
            ..LoadedConfig::default()
        },
    };
    if let Some(m) = markers {
        loaded.config.options.markers = Some(m.clone());
    }
    loaded
}

/// The capture folder a file or folder is in: the nearest folder at or above it that
/// holds it under `sessions/` or `teacher/`, or that has a `teacher/` folder itself
/// (a capture folder given as it is). None outside any.
pub fn capture_folder_of(path: &Path) -> Option<PathBuf> {
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    if path.is_dir() && path.join(super::layout::TEACHER).is_dir() {
        return Some(path);
    }
    let mut child: Option<&Path> = None;
    for dir in path.ancestors() {
        if let Some(c) = child
            && let Some(name) = c.file_name().and_then(|n| n.to_str())
            && (name == super::layout::SESSIONS || name == super::layout::TEACHER)
            && dir.join(super::layout::TEACHER).is_dir()
        {
            return Some(dir.to_path_buf());
        }
        child = Some(dir);
    }
    None
}

/// The furi.toml the command line uses for `path` (a session, a teacher folder or a
/// capture folder): its capture folder's, read strictly (a furi.toml that cannot be
/// used is an error naming it, not a silent default). `Ok(None)` when the path is in
/// no capture folder or the folder has no furi.toml. `furi eval` and `furi analyze`
/// share it, so the command line scores a file as the watcher does.
pub fn folder_options(path: &Path) -> Result<Option<(PathBuf, FolderConfig)>, String> {
    let Some(folder) = capture_folder_of(path) else {
        return Ok(None);
    };
    let config = folder.join(CONFIG_NAME);
    match read_inside(&config) {
        Ok(text) => parse_config(&text)
            .map(|c| Some((config.clone(), c)))
            .map_err(|e| format!("{}: {e}", shown(&config))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: cannot read: {e}", shown(&config))),
    }
}

const CONFIG_NAME: &str = super::layout::CONFIG;

/// A path as the user would write it: relative to the working folder when under it.
fn shown(path: &Path) -> String {
    let here = std::env::current_dir().unwrap_or_default();
    path.strip_prefix(&here)
        .unwrap_or(path)
        .display()
        .to_string()
}

/// The file's text, unless it is a symbolic link out of its folder (the capture
/// folder): nothing outside it is read through a link.
fn read_inside(config: &Path) -> std::io::Result<String> {
    let is_link = std::fs::symlink_metadata(config).is_ok_and(|m| m.file_type().is_symlink());
    if is_link {
        let folder = config.parent().and_then(|p| p.canonicalize().ok());
        let target = config.canonicalize()?;
        if !folder.is_some_and(|f| target.starts_with(f)) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::PermissionDenied,
                "a symbolic link out of the capture folder, not followed",
            ));
        }
    }
    std::fs::read_to_string(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_markers_and_analysis_tables() {
        let o = parse_furi_toml(
            "[markers]\npreset = \"paper32\"\n[markers.roles]\nwaist_back = [\"LPSI\", \"RPSI\"]\n\n[analysis]\nup = \"z\"\nstanding = 1.0\nlowpass = 6\ncriterion = \"anchored\"\n",
        )
        .unwrap();
        assert_eq!(o.up, Some(UpAxis::Z));
        assert_eq!(o.standing, Seconds(1.0));
        assert_eq!(o.lowpass_hz, Some(6.0));
        assert_eq!(o.criterion, Criterion::Anchored);
        assert_eq!(o.markers.unwrap().name, "paper32 (customised)");
        assert_eq!(o.max_gap, Options::default().max_gap);
    }

    #[test]
    fn malformed_files_say_what_is_wrong() {
        assert!(
            parse_furi_toml("[analysis]\nstanding = -1")
                .unwrap_err()
                .contains("standing")
        );
        assert!(
            parse_furi_toml("[analysis]\ncriterion = \"best\"")
                .unwrap_err()
                .contains("unknown criterion")
        );
        assert!(
            parse_furi_toml("[analysis]\nspeed = 2")
                .unwrap_err()
                .contains("speed")
        );
        assert!(
            parse_furi_toml("[markers]\npreset = \"nope\"")
                .unwrap_err()
                .contains("unknown marker-set preset")
        );
        assert!(parse_furi_toml("[analysis\n").is_err());
        assert!(parse_furi_toml("").is_ok());
    }

    #[test]
    fn missing_file_gives_defaults_and_broken_file_gives_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("furi.toml");
        let (o, e) = load_options(&path, None);
        assert!(e.is_none());
        assert_eq!(o.criterion, Criterion::Features);
        std::fs::write(&path, "[analysis]\nup = \"w\"").unwrap();
        let (o, e) = load_options(&path, Some(&MarkerSet::paper32()));
        assert!(e.unwrap().starts_with("furi.toml: "));
        assert_eq!(o.markers.unwrap().name, "paper32");
    }
}
