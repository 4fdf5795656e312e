//! furi, the application: the capture folder's watcher, the session model, the
//! analysis workers and the TUI ([`app`]), over the analysis core.
//!
//! The core is the `furi-core` crate (readers to report, no terminal code); a script
//! that only analyses recordings depends on it alone. The generator of the samples
//! and of the evaluation corpus is `furi-synth`. Both are re-exported here under their
//! old paths (`furi::report`, `furi::readers`, `furi::synth`, ...) for the binary,
//! the tests and the benchmarks.

pub mod app;

pub use furi_core::*;
pub use furi_synth as synth;
