use super::AnalysisArgs;
use clap::Args;
use furi::evaluation::{Evaluation, Overall, evaluate};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// A capture folder with teacher/, sessions/ and ground_truth.json.
    pub dir: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

pub fn run(args: &EvalArgs) -> anyhow::Result<ExitCode> {
    let options = args.analysis.options_for(&args.dir)?;
    let evaluation = evaluate(&args.dir, &options)?;
    if args.json {
        super::print_stdout(serde_json::to_string_pretty(&evaluation)? + "\n")?;
    } else {
        super::print_stdout(table(&evaluation))?;
    }
    Ok(if evaluation.errors.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn overall_row(name: &str, o: &Overall) -> String {
    format!(
        "{:<16} {:>4} {:>4} {:>4} {:>5.3} {:>6.3} {:>7.4} {:>7.4} {:>+7.4} {:>7.4} {:>+7.4} {:>7.4} {:>+6.2} {:>5.3}\n",
        name,
        o.true_furi,
        o.found_furi,
        o.hits,
        o.presence_precision,
        o.presence_recall,
        o.median_abs_boundary_error_s,
        o.max_abs_boundary_error_s,
        o.mean_signed_start_error_s,
        o.mean_abs_start_error_s,
        o.mean_signed_end_error_s,
        o.mean_abs_end_error_s,
        o.mean_signed_duration_error_pct,
        o.mean_iou
    )
}

fn table(e: &Evaluation) -> String {
    let mut out = format!("criterion: {}\n\n", e.criterion);
    out.push_str(&format!(
        "{:<40} {:<18} {:>6} {:>8} {:>8} {:>8} {:>8} {:>+8} {:>6}\n",
        "session", "furi", "result", "start_s", "end_s", "d_start", "d_end", "d_dur%", "iou"
    ));
    let opt = |v: Option<f64>, w: usize| {
        v.map(|x| format!("{x:>w$.3}"))
            .unwrap_or_else(|| format!("{:>w$}", "-"))
    };
    for i in &e.instances {
        out.push_str(&format!(
            "{:<40} {:<18} {:>6} {} {} {} {} {} {}\n",
            i.session,
            i.name,
            i.outcome,
            opt(i.found_start_s.or(i.true_start_s), 8),
            opt(i.found_end_s.or(i.true_end_s), 8),
            opt(i.start_error_s, 8),
            opt(i.end_error_s, 8),
            opt(i.duration_error_pct, 8),
            opt(i.iou, 6)
        ));
    }
    out.push_str(&format!(
        "\n{:<16} {:>4} {:>4} {:>4} {:>5} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>6} {:>5}\n",
        "furi",
        "true",
        "fnd",
        "hit",
        "prec",
        "recall",
        "med|e|",
        "max|e|",
        "start",
        "|start|",
        "end",
        "|end|",
        "dur_%",
        "iou"
    ));
    for (name, o) in &e.per_furi {
        out.push_str(&overall_row(name, o));
    }
    out.push_str(&overall_row("overall", &e.overall));
    for err in &e.errors {
        out.push_str(&format!("error: {err}\n"));
    }
    out
}
