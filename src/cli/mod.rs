//! Command-line parsing and the subcommands. Each subcommand only calls the core.

mod analyze;
mod angles;
mod compare;
mod convert;
mod eval;
mod info;
pub(crate) mod memory;
mod plot;
mod report;
mod samples;
mod watch;
mod workload;

use anyhow::Context;
use clap::{Args, Parser, Subcommand, ValueEnum};
use furi::analysis::{Criterion, Options, PreparedRecording, analyze_prepared, prepare};
use furi::marker_set::{MarkerSet, presets};
use furi::recording::UpAxis;
use furi::report::Report;
use furi::story::{Story, load_story};
use furi::units::Seconds;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(name = "furi", version, about = "Find each furi of a nihon buyo story in a student's motion capture and compare it with the teacher's.", long_about = None)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Watch a capture folder and show every session as it is recorded (the default, on the bundled samples).
    Watch(watch::WatchArgs),
    /// Find the story's furi in a session and compare them with the teacher's.
    Analyze(analyze::AnalyzeArgs),
    /// Print the bone angles of every frame.
    Angles(angles::AnglesArgs),
    /// Describe a marker file: format, rate, frames, markers, units, vertical axis, gaps.
    Info(info::InfoArgs),
    /// Convert a marker file to furi's native CSV, TRC or C3D.
    Convert(convert::ConvertArgs),
    /// Analyse one session and write its page (self-contained HTML with the figures).
    Report(report::ReportArgs),
    /// Write the figures of a report's page as SVG files.
    Plot(plot::PlotArgs),
    /// Compare two takes of the same student furi by furi (consistency).
    Compare(compare::CompareArgs),
    /// Compare the furi found in a capture folder with its ground-truth file.
    Eval(eval::EvalArgs),
    /// Write a synthetic benchmark workload (a long session and three references).
    #[command(hide = true)]
    BenchWorkload(workload::WorkloadArgs),
    /// Write the synthetic sample capture folder (deterministic).
    MakeSamples(samples::MakeSamplesArgs),
    /// Write the evaluation corpus: synthetic and real-motion capture folders with ground truth (deterministic).
    MakeCorpus(samples::MakeCorpusArgs),
}

/// Options of every command that reads a recording. A recording inside a capture
/// folder is read with that folder's furi.toml (as the watcher reads it); each
/// option given here overrides furi.toml's.
#[derive(Debug, Clone, Args)]
pub(crate) struct PrepareArgs {
    /// Marker set: a preset name (paper32, plug-in-gait, cmu41, xsens-mvn, bvh, bvh-xsens, bvh-neuron, bvh-rokoko) or a TOML file.
    #[arg(long, value_name = "PRESET|FILE")]
    pub markers: Option<String>,
    /// The file's vertical axis (x, y, z, -x, -y, -z); default y for furi CSV, else detected.
    #[arg(long, value_name = "AXIS")]
    pub up: Option<UpAxis>,
    /// Length of the standing pose at the start of each recording, seconds [default: 0.5].
    #[arg(long, value_name = "SECS")]
    pub standing: Option<f64>,
    /// Longest gap filled by interpolation, seconds [default: 0.25].
    #[arg(long, value_name = "SECS")]
    pub max_gap: Option<f64>,
    /// Zero-lag Butterworth low-pass filter cut-off, Hz (after gap filling).
    #[arg(long, value_name = "HZ")]
    pub lowpass: Option<f64>,
    /// Ignore the capture folder's furi.toml: defaults and the options given here only.
    #[arg(long)]
    pub no_config: bool,
}

/// Options shared by every command that analyses a session: how it is read, and the
/// matching criterion.
#[derive(Debug, Clone, Args)]
pub(crate) struct AnalysisArgs {
    #[command(flatten)]
    pub prepare: PrepareArgs,
    /// Matching criterion [default: features].
    #[arg(long, value_enum)]
    pub criterion: Option<CriterionArg>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum CriterionArg {
    /// Anchor-free features, one-pass subsequence DTW.
    Features,
    /// The paper's literal anchored-coordinates criterion on the best candidates.
    Anchored,
}

impl PrepareArgs {
    /// The options given here over `base` (furi.toml's, or the defaults).
    pub(crate) fn over(&self, base: Options) -> anyhow::Result<Options> {
        let mut o = base;
        if let Some(s) = self.standing {
            if !(s.is_finite() && s > 0.0) {
                anyhow::bail!("--standing must be a positive number of seconds");
            }
            o.standing = Seconds(s);
        }
        if let Some(g) = self.max_gap {
            if !(g.is_finite() && g >= 0.0) {
                anyhow::bail!("--max-gap must be zero or a positive number of seconds");
            }
            o.max_gap = Seconds(g);
        }
        if let Some(hz) = self.lowpass {
            if !(hz.is_finite() && hz > 0.0) {
                anyhow::bail!("--lowpass must be a positive frequency in Hz");
            }
            o.lowpass_hz = Some(hz);
        }
        if self.up.is_some() {
            o.up = self.up;
        }
        if let Some(m) = self.markers.as_deref() {
            o.markers = Some(load_marker_set(m)?);
        }
        Ok(o)
    }

    /// The options for a recording at `path`: its capture folder's furi.toml (unless
    /// `--no-config`), said on standard error, with the options given here over it.
    pub(crate) fn options_for(&self, path: &Path) -> anyhow::Result<Options> {
        self.over(self.folder_base(path)?)
    }

    fn folder_base(&self, path: &Path) -> anyhow::Result<Options> {
        if self.no_config {
            return Ok(Options::default());
        }
        match furi::app::config::folder_options(path).map_err(anyhow::Error::msg)? {
            Some((file, config)) => {
                let here = std::env::current_dir().unwrap_or_default();
                let shown = file.strip_prefix(&here).unwrap_or(&file);
                eprintln!(
                    "furi: options from {} (options given on the command line override it; --no-config ignores it)",
                    shown.display()
                );
                Ok(config.options)
            }
            None => Ok(Options::default()),
        }
    }
}

impl AnalysisArgs {
    /// The options from the command line alone, over the defaults.
    pub(crate) fn options(&self) -> anyhow::Result<Options> {
        self.with_criterion(self.prepare.over(Options::default())?)
    }

    /// The options for a session or capture folder at `path`: its furi.toml's, with
    /// the command line's over them ([`PrepareArgs::options_for`]).
    pub(crate) fn options_for(&self, path: &Path) -> anyhow::Result<Options> {
        self.with_criterion(self.prepare.options_for(path)?)
    }

    fn with_criterion(&self, mut options: Options) -> anyhow::Result<Options> {
        if let Some(c) = self.criterion {
            options.criterion = match c {
                CriterionArg::Features => Criterion::Features,
                CriterionArg::Anchored => Criterion::Anchored,
            };
        }
        Ok(options)
    }
}

/// Reads the story and the session (at the same time) and analyses the one against
/// the other.
pub(crate) fn analyse(
    session: &Path,
    teacher: &Path,
    options: &Options,
) -> anyhow::Result<(Story, PreparedRecording, Report)> {
    let (story, session) = rayon::join(
        || load_teacher(teacher, options),
        || prepare(session, options),
    );
    let (story, session) = (story?, session?);
    let report = analyze_prepared(&session, &story, options, &mut |_| true)?;
    Ok((story, session, report))
}

/// A story folder's teacher files; a folder that holds story folders instead (a
/// capture folder's `teacher/`) is an error that names them.
pub(crate) fn load_teacher(dir: &Path, options: &Options) -> anyhow::Result<Story> {
    match load_story(dir, options) {
        Ok(story) => Ok(story),
        Err(e) => {
            let stories = story_folders(dir);
            if stories.is_empty() {
                return Err(e.into());
            }
            let first = dir.join(&stories[0]);
            anyhow::bail!(
                "{}: holds story folders, not a story's teacher files: {} (give one, as --teacher {})",
                dir.display(),
                stories.join(", "),
                first.display()
            )
        }
    }
}

/// The folders of `dir` that hold marker files (stories), by name.
fn story_folders(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.is_dir()
                && furi::story::marker_files(p)
                    .map(|f| !f.is_empty())
                    .unwrap_or(false)
        })
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    names
}

/// The capture folder a file is in, and the story of its folder under `sessions/`
/// (None for a file directly there or elsewhere in the folder).
pub(crate) fn capture_story(
    path: &Path,
) -> Option<(furi::app::layout::CaptureLayout, Option<String>)> {
    use furi::app::layout::{CaptureLayout, Kind};
    let root = furi::app::config::capture_folder_of(path)?;
    let layout = CaptureLayout::new(&root);
    let absolute = std::env::current_dir().ok()?.join(path);
    let story = match layout.classify(&absolute, false) {
        Kind::Session { story } => story,
        _ => None,
    };
    Some((layout, story))
}

/// A preset name, or the path of a marker-set TOML file.
pub(crate) fn load_marker_set(spec: &str) -> anyhow::Result<MarkerSet> {
    let path = Path::new(spec);
    if presets::NAMES.contains(&spec) || !path.exists() {
        return presets::by_name(spec).map_err(anyhow::Error::msg);
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    MarkerSet::from_toml(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
}

/// The bundled sample capture folder: `./samples` if there is one, else the one
/// beside the sources furi was built from.
pub(crate) fn bundled_samples() -> PathBuf {
    let local = PathBuf::from("samples");
    if local.join("teacher").is_dir() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
    }
}

/// Writes to standard output; a reader that stops early (`| head`) is not an error.
pub(crate) fn print_stdout(bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_all(bytes.as_ref())
        .and_then(|()| stdout.flush());
    Ok(unless_reader_left(written)?)
}

/// A write to standard output cut short because its reader stopped early is done.
pub(crate) fn unless_reader_left(written: std::io::Result<()>) -> std::io::Result<()> {
    match written {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

impl Cli {
    /// The watcher (also the default) runs for hours; every other command once.
    pub(crate) fn runs_for(&self) -> memory::Run {
        match self.command {
            None | Some(Command::Watch(_)) => memory::Run::LongLived,
            Some(_) => memory::Run::Once,
        }
    }
}

pub(crate) fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        None => watch::run(&watch::WatchArgs::on(bundled_samples())),
        Some(Command::Watch(args)) => watch::run(&args),
        Some(Command::Analyze(args)) => analyze::run(&args),
        Some(Command::Angles(args)) => angles::run(&args),
        Some(Command::Info(args)) => info::run(&args),
        Some(Command::Convert(args)) => convert::run(&args),
        Some(Command::Report(args)) => report::run(&args),
        Some(Command::Plot(args)) => plot::run(&args),
        Some(Command::Compare(args)) => compare::run(&args),
        Some(Command::Eval(args)) => eval::run(&args),
        Some(Command::MakeSamples(args)) => samples::run(&args),
        Some(Command::MakeCorpus(args)) => samples::run_corpus(&args),
        Some(Command::BenchWorkload(args)) => workload::run(&args),
    }
}
