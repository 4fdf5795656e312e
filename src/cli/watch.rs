use clap::Args;
use furi::app::config::WatchSettings;
use furi::app::{logging, tui};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, Args)]
pub(crate) struct WatchArgs {
    /// The capture folder (with teacher/ and sessions/).
    pub dir: PathBuf,
    /// Poll every SECS seconds instead of native file events (network shares).
    #[arg(long, value_name = "SECS")]
    pub poll: Option<f64>,
    /// Marker set: a preset name or a TOML file (else furi.toml's, else detected).
    #[arg(long, value_name = "PRESET|FILE")]
    pub markers: Option<String>,
    /// Log file (default $XDG_STATE_HOME/furi.log, else /tmp/furi-$USER.log).
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
}

impl WatchArgs {
    pub(crate) fn on(dir: PathBuf) -> Self {
        WatchArgs {
            dir,
            poll: None,
            markers: None,
            log: None,
        }
    }
}

pub(super) fn run(args: &WatchArgs) -> anyhow::Result<ExitCode> {
    let poll = match args.poll {
        None => None,
        Some(s) if s.is_finite() && (0.05..=3600.0).contains(&s) => {
            Some(Duration::from_secs_f64(s))
        }
        Some(_) => anyhow::bail!("--poll must be a number of seconds between 0.05 and 3600"),
    };
    if !args.dir.is_dir() {
        anyhow::bail!(
            "{}: not a folder (a capture folder has teacher/ and sessions/)",
            args.dir.display()
        );
    }
    let markers = args
        .markers
        .as_deref()
        .map(super::load_marker_set)
        .transpose()?;
    let log_path = args.log.clone().unwrap_or_else(logging::default_log_path);
    logging::init(&log_path)
        .map_err(|e| anyhow::anyhow!("{}: cannot open the log: {e}", log_path.display()))?;
    log::info!(
        "furi {} watching {}",
        env!("CARGO_PKG_VERSION"),
        args.dir.display()
    );
    let settings = WatchSettings {
        dir: args.dir.clone(),
        poll,
        markers,
        gate: None,
    };
    tui::run(&settings, args.dir.display().to_string())?;
    Ok(ExitCode::SUCCESS)
}
