use clap::{Args, ValueEnum};
use furi::error::Error;
use furi::readers::{self, ReadOptions, c3d, native_csv, trc};
use furi::recording::Recording;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct ConvertArgs {
    /// A marker file of any supported format.
    pub file: PathBuf,
    /// The output format.
    #[arg(long, value_enum)]
    pub to: ConvertTarget,
    /// Output file (written atomically); standard output if absent.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Write samples at exactly 0,0,0 as missing (some tools write them for occlusions).
    #[arg(long)]
    pub zeros_missing: bool,
    /// The file's vertical axis, instead of detecting it (CSV output is turned to y
    /// up, as furi CSV is read).
    #[arg(long, value_name = "AXIS")]
    pub up: Option<furi::recording::UpAxis>,
    /// Marker set for finding the vertical axis from the standing pose (a preset or
    /// a TOML file); default: the preset the labels fit.
    #[arg(long, value_name = "PRESET|FILE")]
    pub markers: Option<String>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum ConvertTarget {
    /// furi's native CSV.
    Csv,
    /// TRC (tab separated, millimetres), as OpenSim reads it.
    Trc,
    /// C3D (Intel, float storage, millimetres).
    C3d,
}

pub(super) fn run(args: &ConvertArgs) -> anyhow::Result<ExitCode> {
    let options = ReadOptions {
        zeros_missing: args.zeros_missing,
    };
    let recording = readers::read_path_with(&args.file, &options)?;
    let recording = readers::without_subject_prefixes(&recording);
    // furi CSV is read as y up; TRC and C3D keep the file's axes, which their
    // readers find again.
    let (recording, turned) = match args.to {
        ConvertTarget::Csv => y_up(recording, args)?,
        ConvertTarget::Trc | ConvertTarget::C3d => (recording, Vec::new()),
    };
    let (recording, renamed) = csv_safe_labels(recording);
    for warning in recording
        .meta
        .warnings
        .iter()
        .chain(&renamed)
        .chain(&turned)
    {
        eprintln!("furi: {}: warning: {warning}", args.file.display());
    }
    let mut out = Vec::new();
    match args.to {
        ConvertTarget::Csv => native_csv::write(&recording, &mut out)?,
        ConvertTarget::Trc => trc::write(&recording, &mut out)?,
        ConvertTarget::C3d => {
            c3d::write::write(&recording, &mut out).map_err(|e| Error::io(&args.file, e))?
        }
    }
    match &args.output {
        Some(path) => furi::report::write_atomic(path, &out).map_err(|e| Error::io(path, e))?,
        None => super::print_stdout(&out)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// The recording turned so that y is up, as furi CSV is read (its vertical axis found
/// as `furi info` finds it), with a note of the turn when there was one.
fn y_up(recording: Recording, args: &ConvertArgs) -> anyhow::Result<(Recording, Vec<String>)> {
    let set = match &args.markers {
        Some(spec) => Some(super::load_marker_set(spec)?),
        None => furi::marker_set::presets::detect(recording.labels()),
    };
    let (up, source) = super::info::vertical_axis(&recording, args.up, set.as_ref());
    if up == furi::recording::UpAxis::Y {
        return Ok((recording, Vec::new()));
    }
    let note = format!("turned to y up: the file's vertical axis is {up} ({source})");
    Ok((recording.to_y_up(up), vec![note]))
}

/// Labels every writer's header can hold: no separators (commas, tabs), quotes or
/// line breaks.
fn csv_safe_labels(recording: Recording) -> (Recording, Vec<String>) {
    let unsafe_char = |c: char| c == ',' || c == '"' || c.is_control();
    if !recording.labels().iter().any(|l| l.contains(unsafe_char)) {
        return (recording, Vec::new());
    }
    let mut notes = Vec::new();
    let labels: Vec<String> = recording
        .labels()
        .iter()
        .map(|l| {
            let safe: String = l
                .chars()
                .map(|c| if unsafe_char(c) { '_' } else { c })
                .collect();
            if &safe != l {
                notes.push(format!("label '{l}' written as '{safe}'"));
            }
            safe
        })
        .collect();
    match Recording::new(
        recording.rate(),
        labels,
        recording.positions().to_vec(),
        recording.meta.clone(),
    ) {
        Ok(safe) => (safe, notes),
        Err(_) => (recording, Vec::new()),
    }
}
