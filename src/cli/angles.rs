use super::PrepareArgs;
use clap::Args;
use furi::analysis::prepare;
use furi::units::Frame;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct AnglesArgs {
    /// A marker file.
    pub file: PathBuf,
    /// One CSV row per frame (degrees); without it, a summary per angle.
    #[arg(long)]
    pub csv: bool,
    #[command(flatten)]
    pub prepare: PrepareArgs,
}

pub(super) fn run(args: &AnglesArgs) -> anyhow::Result<ExitCode> {
    let options = args.prepare.options_for(&args.file)?;
    let prepared = prepare(&args.file, &options)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    super::unless_reader_left(write_angles(&mut out, args, &prepared))?;
    Ok(ExitCode::SUCCESS)
}

fn write_angles(
    out: &mut impl Write,
    args: &AnglesArgs,
    prepared: &furi::analysis::PreparedRecording,
) -> std::io::Result<()> {
    let angles = &prepared.angles;
    // Every frame is written: measured on every core first, not block by block.
    angles.measure_all();
    let rate = prepared.body.rate;
    if args.csv {
        let mut line = String::from("time");
        for d in &angles.defs {
            line.push(',');
            line.push_str(d.name);
        }
        writeln!(out, "{line}")?;
        for f in 0..angles.frame_count() {
            line.clear();
            line.push_str(&format!("{:.6}", rate.time_of(Frame(f)).0));
            for v in angles.frame(f) {
                if v.is_finite() {
                    line.push_str(&format!(",{v:.3}"));
                } else {
                    line.push(',');
                }
            }
            writeln!(out, "{line}")?;
        }
    } else {
        writeln!(
            out,
            "{}: {} frames at {} Hz, markers {}",
            args.file.display(),
            angles.frame_count(),
            rate.0,
            prepared.marker_set
        )?;
        writeln!(
            out,
            "{:<24} {:>9} {:>9} {:>9} {:>8}",
            "angle", "min", "mean", "max", "missing"
        )?;
        for (a, d) in angles.defs.iter().enumerate() {
            let values: Vec<f32> = (0..angles.frame_count())
                .filter_map(|f| angles.get(f, a))
                .collect();
            let missing = angles.frame_count() - values.len();
            if values.is_empty() {
                writeln!(
                    out,
                    "{:<24} {:>9} {:>9} {:>9} {:>8}",
                    d.name, "-", "-", "-", missing
                )?;
                continue;
            }
            let min = values.iter().copied().fold(f32::INFINITY, f32::min);
            let max = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let mean = values.iter().sum::<f32>() / values.len() as f32;
            writeln!(
                out,
                "{:<24} {:>9.2} {:>9.2} {:>9.2} {:>8}",
                d.name, min, mean, max, missing
            )?;
        }
    }
    out.flush()
}
