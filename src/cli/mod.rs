//! Command-line parsing and the subcommands. Each subcommand only calls the core.

mod analyze;
mod angles;
mod compare;
mod convert;
mod eval;
mod info;
pub mod memory;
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
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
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

/// Options shared by every command that analyses a recording.
#[derive(Debug, Clone, Args)]
pub struct AnalysisArgs {
    /// Marker set: a preset name (paper32, plug-in-gait, cmu41, bvh, bvh-xsens, bvh-neuron, bvh-rokoko) or a TOML file.
    #[arg(long, value_name = "PRESET|FILE")]
    pub markers: Option<String>,
    /// The file's vertical axis (x, y, z, -x, -y, -z); default y for furi CSV, else detected.
    #[arg(long, value_name = "AXIS")]
    pub up: Option<UpAxis>,
    /// Length of the standing pose at the start of each recording, seconds.
    #[arg(long, value_name = "SECS", default_value_t = 0.5)]
    pub standing: f64,
    /// Longest gap filled by interpolation, seconds.
    #[arg(long, value_name = "SECS", default_value_t = 0.25)]
    pub max_gap: f64,
    /// Zero-lag Butterworth low-pass filter cut-off, Hz (after gap filling).
    #[arg(long, value_name = "HZ")]
    pub lowpass: Option<f64>,
    /// Matching criterion.
    #[arg(long, value_enum, default_value_t = CriterionArg::Features)]
    pub criterion: CriterionArg,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CriterionArg {
    /// Anchor-free features, one-pass subsequence DTW.
    Features,
    /// The paper's literal anchored-coordinates criterion on the best candidates.
    Anchored,
}

impl AnalysisArgs {
    pub fn options(&self) -> anyhow::Result<Options> {
        if !(self.standing.is_finite() && self.standing > 0.0) {
            anyhow::bail!("--standing must be a positive number of seconds");
        }
        if !(self.max_gap.is_finite() && self.max_gap >= 0.0) {
            anyhow::bail!("--max-gap must be zero or a positive number of seconds");
        }
        if let Some(hz) = self.lowpass
            && !(hz.is_finite() && hz > 0.0)
        {
            anyhow::bail!("--lowpass must be a positive frequency in Hz");
        }
        Ok(Options {
            up: self.up,
            markers: self.markers.as_deref().map(load_marker_set).transpose()?,
            standing: Seconds(self.standing),
            max_gap: Seconds(self.max_gap),
            criterion: match self.criterion {
                CriterionArg::Features => Criterion::Features,
                CriterionArg::Anchored => Criterion::Anchored,
            },
            lowpass_hz: self.lowpass,
        })
    }
}

/// Reads the story and the session (at the same time) and analyses the one against
/// the other.
pub fn analyse(
    session: &Path,
    teacher: &Path,
    options: &Options,
) -> anyhow::Result<(Story, PreparedRecording, Report)> {
    let (story, session) = rayon::join(
        || load_story(teacher, options),
        || prepare(session, options),
    );
    let (story, session) = (story?, session?);
    let report = analyze_prepared(&session, &story, options, &mut |_| true)?;
    Ok((story, session, report))
}

/// A preset name, or the path of a marker-set TOML file.
pub fn load_marker_set(spec: &str) -> anyhow::Result<MarkerSet> {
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
pub fn bundled_samples() -> PathBuf {
    let local = PathBuf::from("samples");
    if local.join("teacher").is_dir() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
    }
}

/// Writes to standard output; a reader that stops early (`| head`) is not an error.
pub fn print_stdout(bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_all(bytes.as_ref())
        .and_then(|()| stdout.flush());
    Ok(unless_reader_left(written)?)
}

/// A write to standard output cut short because its reader stopped early is done.
pub fn unless_reader_left(written: std::io::Result<()>) -> std::io::Result<()> {
    match written {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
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
