//! `furi analyze`: one session against a story (its capture folder's when no
//! `--teacher` is given), or every session of a capture folder with a line each.

use super::AnalysisArgs;
use clap::Args;
use furi::app::config::capture_folder_of;
use furi::app::layout::{CaptureLayout, Kind};
use furi::report::Report;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct AnalyzeArgs {
    /// The student's session file; or a capture folder (or a folder in its sessions/),
    /// to analyse every session in it with a one-line summary each.
    pub session: PathBuf,
    /// The story folder with the teacher's furi, one file per furi. Default: for a
    /// session in a capture folder, teacher/<story>/ of its story folder.
    #[arg(long, value_name = "STORY_DIR")]
    pub teacher: Option<PathBuf>,
    /// Print one JSON object instead of the table (for a folder: an array).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

pub(super) fn run(args: &AnalyzeArgs) -> anyhow::Result<ExitCode> {
    if args.session.is_dir() {
        return run_folder(args);
    }
    let options = args.analysis.options_for(&args.session)?;
    let teacher = match &args.teacher {
        Some(t) => t.clone(),
        None => story_dir_of(&args.session)?,
    };
    let (_, _, report) = super::analyse(&args.session, &teacher, &options)?;
    if args.json {
        super::print_stdout(report.to_json() + "\n")?;
    } else {
        super::print_stdout(table(&report))?;
        warn(&report);
    }
    Ok(ExitCode::SUCCESS)
}

/// The warnings of a report on standard error, one line each, naming the session.
fn warn(report: &Report) {
    for w in &report.warnings {
        eprintln!("furi: {}: warning: {w}", report.session.file);
    }
}

/// The teacher folder of a session in a capture folder: `teacher/<story>/` for
/// `sessions/<story>/...`.
fn story_dir_of(session: &Path) -> anyhow::Result<PathBuf> {
    let Some((layout, story)) = super::capture_story(session) else {
        anyhow::bail!(
            "{}: not in a capture folder (DIR/sessions/<story>/): give the story's teacher folder with --teacher",
            session.display()
        );
    };
    let Some(story) = story else {
        anyhow::bail!(
            "{}: not in a story's folder (sessions/<story>/): give the story's teacher folder with --teacher",
            session.display()
        );
    };
    let dir = layout.story_dir(&story);
    let dir = shown_path(&dir, session, &layout.root);
    if !dir.is_dir() {
        anyhow::bail!(
            "{}: no teacher folder for story '{story}' ({})",
            session.display(),
            dir.display()
        );
    }
    Ok(dir)
}

fn absolute(path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    }
}

/// A path under the capture folder as the user would write it: relative when the
/// session was given relative.
fn shown_path(path: &Path, given: &Path, root: &Path) -> PathBuf {
    if given.is_absolute() {
        return path.to_path_buf();
    }
    let here = std::env::current_dir().unwrap_or_default();
    match path.strip_prefix(&here) {
        Ok(rel) => rel.to_path_buf(),
        Err(_) => root.join(path.strip_prefix(root).unwrap_or(path)),
    }
}

/// Every session of a capture folder, or of a folder inside its `sessions/`, by path.
fn sessions_in(dir: &Path) -> anyhow::Result<(CaptureLayout, Vec<PathBuf>)> {
    let Some(root) = capture_folder_of(dir) else {
        anyhow::bail!(
            "{}: not a capture folder (it has no teacher/ folder, and is not inside one)",
            dir.display()
        );
    };
    let layout = CaptureLayout::new(&root);
    let start = absolute(dir);
    let start = if start == root {
        layout.sessions_dir()
    } else {
        start
    };
    let mut files: Vec<PathBuf> = walkdir::WalkDir::new(&start)
        .follow_links(false)
        .into_iter()
        .flatten()
        .filter(|e| e.file_type().is_file())
        .map(|e| e.into_path())
        .filter(|p| matches!(layout.classify(p, false), Kind::Session { .. }))
        .collect();
    files.sort();
    Ok((layout, files))
}

/// One session of a folder: its report, or why there is none.
struct Outcome {
    name: String,
    result: Result<Report, String>,
}

fn analyse_one(
    layout: &CaptureLayout,
    file: &Path,
    args: &AnalyzeArgs,
    options: &furi::analysis::Options,
) -> Outcome {
    let name = layout.display(file);
    let result = (|| {
        let teacher = match (&args.teacher, layout.classify(file, false)) {
            (Some(t), _) => t.clone(),
            (None, Kind::Session { story: Some(story) }) => layout.story_dir(&story),
            (None, _) => anyhow::bail!("directly under sessions/: no story (give --teacher)"),
        };
        let (_, _, report) = super::analyse(file, &teacher, options)?;
        Ok(report)
    })()
    .map_err(|e: anyhow::Error| {
        let text = e.to_string();
        let prefix = format!("{}: ", file.display());
        text.strip_prefix(&prefix)
            .map(str::to_string)
            .unwrap_or(text)
    });
    Outcome { name, result }
}

/// `furi analyze DIR`: a line per session; exit 1 if any could not be analysed.
fn run_folder(args: &AnalyzeArgs) -> anyhow::Result<ExitCode> {
    let (layout, files) = sessions_in(&args.session)?;
    if files.is_empty() {
        anyhow::bail!(
            "{}: no sessions (.csv, .trc, .c3d under sessions/)",
            args.session.display()
        );
    }
    // One furi.toml for the whole folder.
    let options = args.analysis.options_for(&args.session)?;
    let outcomes: Vec<Outcome> = files
        .iter()
        .map(|f| analyse_one(&layout, f, args, &options))
        .collect();
    let failed = outcomes.iter().filter(|o| o.result.is_err()).count();
    if args.json {
        let items: Vec<serde_json::Value> = outcomes
            .iter()
            .map(|o| match &o.result {
                Ok(r) => serde_json::json!({"session": o.name, "report": r}),
                Err(e) => serde_json::json!({"session": o.name, "error": e}),
            })
            .collect();
        super::print_stdout(serde_json::to_string_pretty(&items)? + "\n")?;
    } else {
        super::print_stdout(summary_lines(&outcomes))?;
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// One line per session: name, story, score, furi found, total duration difference,
/// warnings; or its error.
fn summary_lines(outcomes: &[Outcome]) -> String {
    let width = outcomes
        .iter()
        .map(|o| o.name.chars().count())
        .max()
        .unwrap_or(8);
    let mut out = String::new();
    for o in outcomes {
        match &o.result {
            Ok(r) => {
                let warnings = match r.warnings.len() {
                    0 => String::new(),
                    1 => "  1 warning".into(),
                    n => format!("  {n} warnings"),
                };
                out.push_str(&format!(
                    "{:<width$}  {:<14} score {:>5.1}  {}/{} found  Σ{} s{warnings}\n",
                    o.name,
                    r.story.name,
                    r.summary.score,
                    r.summary.furi_found,
                    r.summary.furi_expected,
                    signed(r.summary.total_duration_diff_s, 2)
                ));
            }
            Err(e) => out.push_str(&format!("{:<width$}  error: {e}\n", o.name)),
        }
    }
    let failed = outcomes.iter().filter(|o| o.result.is_err()).count();
    out.push_str(&format!(
        "{} sessions, {} analysed, {failed} failed\n",
        outcomes.len(),
        outcomes.len() - failed
    ));
    out
}

/// A signed number, never `-0.00`.
fn signed(v: f64, decimals: usize) -> String {
    furi::app::tui::widgets::signed(v, decimals)
}

/// The human-readable furi table (the warnings go to standard error).
pub(super) fn table(report: &Report) -> String {
    let mut out = format!(
        "{}  story {}  {:.2} s at {} Hz  markers {}  score {:.0}\n\n",
        report.session.file,
        report.story.name,
        report.session.duration_s,
        furi::app::tui::widgets::details::trim_rate(report.session.rate_hz),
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
                "{:<20} {:>7} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8} {:>7} {:>8.4} {:>5.2} {:>5.0}\n",
                f.name,
                "yes",
                f.start_s,
                f.end_s,
                f.duration_s,
                f.teacher_duration_s,
                signed(f.duration_diff_s, 3),
                signed(f.duration_diff_pct, 1),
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
        "\nfound {} of {} furi; total duration difference {} s, mean absolute {:.3} s\n",
        report.summary.furi_found,
        report.summary.furi_expected,
        signed(report.summary.total_duration_diff_s, 3),
        report.summary.mean_abs_duration_diff_s
    ));
    out
}
