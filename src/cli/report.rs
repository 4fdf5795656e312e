use super::AnalysisArgs;
use anyhow::Context;
use clap::Args;
use furi::page::{PageInput, session_page};
use furi::report::write_atomic;
use furi::skeleton::story_figures;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct ReportArgs {
    /// The student's session file.
    pub session: PathBuf,
    /// The story folder with the teacher's furi, one file per furi.
    #[arg(long, value_name = "STORY_DIR")]
    pub teacher: PathBuf,
    /// Where to write the session's page (self-contained HTML).
    #[arg(long, value_name = "OUT.html")]
    pub html: PathBuf,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

/// Analyses one session and writes its page, as the watcher writes it beside the
/// report (without the link to the student's page, which only a reports folder has).
pub(super) fn run(args: &ReportArgs) -> anyhow::Result<ExitCode> {
    let options = args.analysis.options_for(&args.session)?;
    let (story, session, report) = super::analyse(&args.session, &args.teacher, &options)?;
    let figures = story_figures(&report, &session, &story);
    let html = session_page(&PageInput {
        report: &report,
        options: &options,
        figures: Ok(&figures),
        student_page: None,
    })?;
    write_atomic(&args.html, html.as_bytes())
        .with_context(|| format!("{}: cannot write", args.html.display()))?;
    super::print_stdout(format!("{}\n", args.html.display()))?;
    Ok(ExitCode::SUCCESS)
}
