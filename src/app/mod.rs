//! The live application on top of the core: the capture folder's layout and
//! configuration, the watcher with its readiness rules, the analysis workers, the
//! session model, and the terminal UI. It only calls the analysis core, and writes
//! nothing in the capture folder but `reports/`.

pub mod config;
pub mod event;
pub mod forced_panic;
pub mod gate;
pub mod layout;
pub mod logging;
pub mod pages;
pub mod runtime;
pub mod sessions;
pub mod stamp;
pub mod tui;
pub mod watch;
pub mod worker;
