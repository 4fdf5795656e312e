use super::AnalysisArgs;
use clap::Args;
use furi::analysis::{analyze_prepared, prepare};
use furi::consistency::compare_takes;
use furi::story::load_story;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct CompareArgs {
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

pub fn run(args: &CompareArgs) -> anyhow::Result<ExitCode> {
    let options = args.analysis.options()?;
    let story = load_story(&args.teacher, &options)?;
    let a = prepare(&args.take_a, &options)?;
    let b = prepare(&args.take_b, &options)?;
    let ra = analyze_prepared(&a, &story, &options, &mut |_| true)?;
    let rb = analyze_prepared(&b, &story, &options, &mut |_| true)?;
    let takes = compare_takes(&a, &ra, &b, &rb);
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
            "{:<20} {:>8.3} {:>8.3} {:>+8.3} {:>9.2} {:>6.1}\n",
            t.name, t.duration_a_s, t.duration_b_s, t.duration_diff_s, t.angle_rms_deg, t.score
        ));
    }
    super::print_stdout(text)?;
    Ok(ExitCode::SUCCESS)
}
