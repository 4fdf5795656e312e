use super::AnalysisArgs;
use anyhow::Context;
use clap::Args;
use furi::analysis::{Options, PreparedRecording, prepare};
use furi::page::session::figure_files;
use furi::report::{Report, locate, write_atomic};
use furi::skeleton::{SessionFigures, session_figures};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Debug, Args)]
pub(crate) struct PlotArgs {
    /// A furi report (`furi analyze --json`, or a JSON file of a reports/ folder).
    pub report: PathBuf,
    /// The folder to write the SVG figures into (made if needed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// How the session and teacher files are read again for the stick figures.
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

/// Writes every figure of a report's page as an SVG file. The stick figures need
/// the session's and the teacher's files: when they cannot be found or read, the
/// other figures are written and a warning says why.
pub(super) fn run(args: &PlotArgs) -> anyhow::Result<ExitCode> {
    let path = &args.report;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let report = Report::from_json(&text)
        .map_err(|e| anyhow::anyhow!("{}: not a furi report: {e}", path.display()))?;
    let options = args.analysis.options()?;
    let figures = match poses(&report, path, &options) {
        Ok(f) => Some(f),
        Err(reason) => {
            eprintln!("furi: {}: stick figures left out: {reason}", path.display());
            None
        }
    };
    let files = figure_files(&report, figures.as_ref())?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot make the folder", args.out.display()))?;
    for (name, svg) in &files {
        let target = args.out.join(name);
        write_atomic(&target, svg.as_bytes())
            .with_context(|| format!("{}: cannot write", target.display()))?;
    }
    super::print_stdout(format!(
        "{} figures in {}\n",
        files.len(),
        args.out.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// The capture folder a report in its `reports/` folder belongs to.
fn capture_folder(report_json: &Path) -> Option<PathBuf> {
    let absolute = std::path::absolute(report_json).ok()?;
    let reports = absolute
        .ancestors()
        .find(|a| a.file_name().is_some_and(|n| n == "reports"))?;
    reports.parent().map(Path::to_path_buf)
}

/// The poses of the report's furi, from its session's and teacher's files, looked
/// for as recorded and, for a report in a capture folder's reports/, in its
/// sessions/ and teacher/ folders.
fn poses(report: &Report, report_json: &Path, options: &Options) -> Result<SessionFigures, String> {
    let capture = capture_folder(report_json);
    let story = &report.story.name;
    let session_dirs: Vec<PathBuf> = capture
        .iter()
        .flat_map(|c| {
            let sessions = c.join("sessions");
            // reports/<story>/a/b/x.json was made from sessions/<story>/a/b/x.*
            let below = report_json
                .parent()
                .and_then(|p| std::path::absolute(p).ok())
                .and_then(|p| {
                    p.strip_prefix(c.join("reports").join(story))
                        .ok()
                        .map(Path::to_path_buf)
                })
                .unwrap_or_default();
            [sessions.join(story).join(below), sessions]
        })
        .collect();
    let session_dirs: Vec<&Path> = session_dirs.iter().map(PathBuf::as_path).collect();
    let session_file = locate(&report.session.file, &session_dirs)
        .ok_or_else(|| format!("the session file {} is not found", report.session.file))?;
    let session = prepare(&session_file, options).map_err(|e| e.to_string())?;
    let teacher_dirs: Vec<PathBuf> = capture
        .iter()
        .map(|c| c.join("teacher").join(story))
        .chain([PathBuf::from(&report.story.dir)])
        .collect();
    let teacher_dirs: Vec<&Path> = teacher_dirs.iter().map(PathBuf::as_path).collect();
    // A furi danced twice has one teacher file.
    let mut read: HashMap<PathBuf, Arc<PreparedRecording>> = HashMap::new();
    session_figures(report, &session, |reference| {
        let file = locate(&reference.file, &teacher_dirs)
            .ok_or_else(|| format!("the teacher file {} is not found", reference.file))?;
        if let Some(p) = read.get(&file) {
            return Ok(Some(p.clone()));
        }
        let prepared = Arc::new(prepare(&file, options).map_err(|e| e.to_string())?);
        read.insert(file, prepared.clone());
        Ok(Some(prepared))
    })
}
