//! The `furi` command: the live TUI (default) and the headless subcommands.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    cli::memory::allocate_for(args.runs_for());
    match cli::run(args) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("furi: {err}");
            ExitCode::from(1)
        }
    }
}
