use super::AnalysisArgs;
use clap::Args;
use furi::evaluation::{Evaluation, Overall, evaluate_choosing};
use furi::story::TakeChoice;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct EvalArgs {
    /// Capture folders with teacher/, sessions/ and ground_truth.json (a corpus's
    /// dev and test splits, the samples): each is evaluated and summed apart.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Print only the summary rows and calibration tables, not every furi.
    #[arg(long)]
    pub summary: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Which teacher take a furi with several is matched by: the first
    /// (`NN_<furi>.csv`), the medoid (the take closest to the others), or the
    /// takes' DTW barycenter (found by it, compared with the first).
    #[arg(long, value_parser = ["first", "medoid", "barycenter"], default_value = "first")]
    pub teacher_take: String,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

pub(super) fn run(args: &EvalArgs) -> anyhow::Result<ExitCode> {
    let mut evaluations = Vec::with_capacity(args.dirs.len());
    for dir in &args.dirs {
        // Each capture folder with its own furi.toml, as the watcher reads it.
        let options = args.analysis.options_for(dir)?;
        let choice = match args.teacher_take.as_str() {
            "medoid" => TakeChoice::Medoid,
            "barycenter" => TakeChoice::Barycenter,
            _ => TakeChoice::First,
        };
        evaluations.push((dir, evaluate_choosing(dir, &options, choice)?));
    }
    if args.json {
        // One folder prints its evaluation; several, an object keyed by folder.
        let text = match evaluations.as_slice() {
            [(_, one)] => serde_json::to_string_pretty(one)?,
            many => {
                let keyed: std::collections::BTreeMap<String, &Evaluation> = many
                    .iter()
                    .map(|(dir, e)| (dir.display().to_string(), e))
                    .collect();
                serde_json::to_string_pretty(&keyed)?
            }
        };
        super::print_stdout(text + "\n")?;
    } else {
        let mut out = String::new();
        for (dir, e) in &evaluations {
            if evaluations.len() > 1 {
                out.push_str(&format!("== {}\n", dir.display()));
            }
            out.push_str(&table(e, args.summary));
            out.push('\n');
        }
        super::print_stdout(out)?;
    }
    Ok(if evaluations.iter().all(|(_, e)| e.errors.is_empty()) {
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

fn calibration_table(o: &Overall) -> String {
    let mut out = format!(
        "confidence    shown  right  share  mean_conf   (right: both boundaries within {} s)\n",
        furi::evaluation::RIGHT_WITHIN_S
    );
    for bin in &o.calibration {
        let share = if bin.shown > 0 {
            format!("{:>5.3}", bin.right as f64 / bin.shown as f64)
        } else {
            format!("{:>5}", "-")
        };
        out.push_str(&format!(
            "{:.2}-{:.2}  {:>7} {:>6}  {share}  {:>9.3}\n",
            bin.from, bin.to, bin.shown, bin.right, bin.mean_confidence
        ));
    }
    out
}

fn table(e: &Evaluation, summary: bool) -> String {
    let mut out = format!("criterion: {}\n\n", e.criterion);
    if summary {
        out.push_str(&summaries(e, false));
        return out;
    }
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
    out.push('\n');
    out.push_str(&summaries(e, true));
    out
}

/// The summary rows (per furi if asked, per kind, overall), the calibration table
/// and the errors.
fn summaries(e: &Evaluation, per_furi: bool) -> String {
    let mut out = summary_header();
    if per_furi {
        for (name, o) in &e.per_furi {
            out.push_str(&overall_row(name, o));
        }
    }
    for (kind, o) in &e.per_kind {
        out.push_str(&overall_row(kind, o));
    }
    out.push_str(&overall_row("overall", &e.overall));
    out.push('\n');
    out.push_str(&calibration_table(&e.overall));
    for err in &e.errors {
        out.push_str(&format!("error: {err}\n"));
    }
    out
}

fn summary_header() -> String {
    format!(
        "{:<16} {:>4} {:>4} {:>4} {:>5} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>6} {:>5}\n",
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
    )
}
