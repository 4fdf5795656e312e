//! The `furi` command: the live TUI (default) and the headless subcommands.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    cli::memory::give_freed_buffers_back();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("furi: {err}");
            ExitCode::from(1)
        }
    }
}
