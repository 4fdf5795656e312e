use super::AnalysisArgs;
use clap::Args;
use furi::report::Report;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// The student's session file.
    pub session: PathBuf,
    /// The story folder with the teacher's furi, one file per furi.
    #[arg(long, value_name = "STORY_DIR")]
    pub teacher: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

pub fn run(args: &AnalyzeArgs) -> anyhow::Result<ExitCode> {
    let options = args.analysis.options()?;
    let (_, _, report) = super::analyse(&args.session, &args.teacher, &options)?;
    if args.json {
        super::print_stdout(report.to_json() + "\n")?;
    } else {
        super::print_stdout(table(&report))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The human-readable furi table.
pub fn table(report: &Report) -> String {
    let mut out = format!(
        "{}  story {}  {:.2} s at {} Hz  markers {}  score {:.0}\n\n",
        report.session.file,
        report.story.name,
        report.session.duration_s,
        report.session.rate_hz,
        report.session.marker_set,
        report.summary.score
    );
    out.push_str(&format!(
        "{:<20} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>8} {:>5} {:>5}\n",
        "furi",
        "present",
        "start_s",
        "end_s",
        "dur_s",
        "teach_s",
        "diff_s",
        "diff_%",
        "cost",
        "conf",
        "score"
    ));
    for f in &report.furi {
        if f.present {
            out.push_str(&format!(
                "{:<20} {:>7} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>+8.3} {:>+7.1} {:>8.4} {:>5.2} {:>5.0}\n",
                f.name,
                "yes",
                f.start_s,
                f.end_s,
                f.duration_s,
                f.teacher_duration_s,
                f.duration_diff_s,
                f.duration_diff_pct,
                f.cost,
                f.confidence,
                f.score
            ));
        } else {
            out.push_str(&format!(
                "{:<20} {:>7} {:>8} {:>8} {:>8} {:>8.3} {:>8} {:>7} {:>8} {:>5.2} {:>5}\n",
                f.name, "no", "-", "-", "-", f.teacher_duration_s, "-", "-", "-", f.confidence, "-"
            ));
        }
    }
    out.push_str(&format!(
        "\nfound {} of {} furi; total duration difference {:+.3} s, mean absolute {:.3} s\n",
        report.summary.furi_found,
        report.summary.furi_expected,
        report.summary.total_duration_diff_s,
        report.summary.mean_abs_duration_diff_s
    ));
    for w in &report.warnings {
        out.push_str(&format!("warning: {w}\n"));
    }
    out
}
