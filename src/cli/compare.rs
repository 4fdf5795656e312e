use super::AnalysisArgs;
use clap::Args;
use furi::analysis::{analyze_prepared, prepare};
use furi::compare::between_takes::{TakeConsistency, compare_takes};
use furi::report::Report;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct CompareArgs {
    /// The first take.
    pub take_a: PathBuf,
    /// The second take of the same student and story.
    pub take_b: PathBuf,
    /// The story folder with the teacher's furi.
    #[arg(long, value_name = "STORY_DIR")]
    pub teacher: PathBuf,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

pub(super) fn run(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    same_story(&args.take_a, &args.take_b)?;
    let options = args.analysis.options_for(&args.take_a)?;
    let story = super::load_teacher(&args.teacher, &options)?;
    let a = prepare(&args.take_a, &options)?;
    let b = prepare(&args.take_b, &options)?;
    let ra = analyze_prepared(&a, &story, &options, &mut |_| true)?;
    let rb = analyze_prepared(&b, &story, &options, &mut |_| true)?;
    let takes = compare_takes(&a, &ra, &b, &rb);
    let left_out = left_out(&ra, &rb, &takes, &args.take_a, &args.take_b);
    if takes.is_empty() {
        anyhow::bail!(
            "no furi of story '{}' was found in both takes ({}): nothing to compare",
            story.name,
            left_out.join("; ")
        );
    }
    for line in &left_out {
        eprintln!("furi: left out: {line}");
    }
    if args.json {
        super::print_stdout(serde_json::to_string_pretty(&takes)? + "\n")?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut text = format!(
        "{:<20} {:>8} {:>8} {:>8} {:>9} {:>6}\n",
        "furi", "dur_a_s", "dur_b_s", "diff_s", "angle_rms", "score"
    );
    for t in &takes {
        text.push_str(&format!(
            "{:<20} {:>8.3} {:>8.3} {:>8} {:>9.2} {:>6.1}\n",
            t.name,
            t.duration_a_s,
            t.duration_b_s,
            furi::app::tui::widgets::signed(t.duration_diff_s, 3),
            t.angle_rms_deg,
            t.score
        ));
    }
    super::print_stdout(text)?;
    Ok(ExitCode::SUCCESS)
}

/// Takes in capture folders of two different stories cannot be compared.
fn same_story(a: &Path, b: &Path) -> anyhow::Result<()> {
    let story = |p: &Path| super::capture_story(p).and_then(|(_, story)| story);
    if let (Some(x), Some(y)) = (story(a), story(b))
        && x != y
    {
        anyhow::bail!(
            "{} is a take of story '{x}' and {} of story '{y}': only takes of one story can be compared",
            a.display(),
            b.display()
        );
    }
    Ok(())
}

/// The furi of the story that are not in the comparison, and why.
fn left_out(
    ra: &Report,
    rb: &Report,
    compared: &[TakeConsistency],
    a: &Path,
    b: &Path,
) -> Vec<String> {
    let mut names: Vec<&str> = Vec::new();
    for r in &ra.story.references {
        if !names.contains(&r.name.as_str()) {
            names.push(&r.name);
        }
    }
    let found = |r: &Report, n: &str| r.furi.iter().any(|f| f.present && f.name == n);
    names
        .into_iter()
        .filter(|n| !compared.iter().any(|t| t.name == *n))
        .map(|n| match (found(ra, n), found(rb, n)) {
            (true, false) => format!("{n} (absent from {})", b.display()),
            (false, true) => format!("{n} (absent from {})", a.display()),
            (false, false) => format!("{n} (absent from both)"),
            (true, true) => format!("{n} (the takes could not be aligned)"),
        })
        .collect()
}
