use clap::Args;
use furi::readers::native_csv;
use furi::report::write_atomic;
use furi::synth;
use furi::units::{Hz, Seconds};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Args)]
pub(crate) struct WorkloadArgs {
    /// Folder to write `session.csv` and `teacher/` into.
    pub out: PathBuf,
    /// Session length, seconds.
    #[arg(long, default_value_t = 180.0)]
    pub session_s: f64,
    /// Length of each of the three teacher furi, seconds.
    #[arg(long, default_value_t = 20.0)]
    pub reference_s: f64,
    /// Frame rate, Hz.
    #[arg(long, default_value_t = 120.0)]
    pub rate: f64,
}

/// Writes a synthetic benchmark workload: one long session and a story of three
/// references (32 markers), for timing `furi analyze` as a whole process.
pub(super) fn run(args: &WorkloadArgs) -> anyhow::Result<ExitCode> {
    let rate = Hz(args.rate);
    let teacher = args.out.join("teacher");
    std::fs::create_dir_all(&teacher)?;
    let write = |path: PathBuf, rec: &furi::recording::Recording| -> anyhow::Result<()> {
        let mut bytes = Vec::new();
        native_csv::write_with_precision(rec, 1, &mut bytes)?;
        write_atomic(&path, &bytes)?;
        Ok(())
    };
    let session = synth::long_session(7, rate, Seconds(args.session_s))?;
    write(args.out.join("session.csv"), &session)?;
    for k in 0..3u64 {
        let reference = synth::reference(k, rate, Seconds(args.reference_s))?;
        write(teacher.join(format!("{:02}_furi.csv", k + 1)), &reference)?;
    }
    Ok(ExitCode::SUCCESS)
}
