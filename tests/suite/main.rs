//! furi's integration tests, one binary (`cargo test` builds and links it once).
//! Each module is one subject; [`util`] is what they share. Tests that need a
//! process of their own (a forced panic, an unreadable file) run this binary again
//! with `--exact MODULE::TEST --ignored` under the environment they need.
//!
//! Run one subject with `cargo test --test suite MODULE::`, e.g.
//! `cargo test --test suite bad_inputs::`.

mod util;

mod bad_inputs;
mod band;
mod cli_analyze;
mod cli_eval;
mod cli_info_convert;
mod cli_report;
mod corpus;
mod faults;
mod figures;
mod formats_tsv_bvh;
mod holds;
mod kernel_paths;
mod layering;
mod load;
mod metamorphic;
mod operator;
mod pages;
mod panics;
mod pipeline;
mod presets_real;
mod properties;
mod readers_fast;
mod readers_real;
mod real_angles;
mod samples;
mod tui_snapshots;
mod watch_e2e;
mod watch_readiness;
