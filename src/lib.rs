//! furi: find each furi (phrase) of a nihon buyo story in a student's motion capture,
//! and compare its duration, timing and bone-segment angles with the teacher's.
//!
//! This crate is the pure analysis core: recording model, readers, body frames,
//! angles, matching, comparison and reports. It knows nothing of terminals or
//! watched folders; the `furi` binary's watcher and TUI only call it.

pub mod analysis;
pub mod angles;
pub mod app;
pub mod body_frame;
pub mod comparison;
pub mod consistency;
pub mod error;
pub mod evaluation;
pub mod features;
pub mod figures;
pub mod filter;
pub mod gaps;
pub mod grade;
pub mod marker_set;
pub mod matching;
pub mod onset;
pub mod page;
pub mod readers;
pub mod recording;
pub mod report;
pub mod skeleton;
pub mod story;
pub mod students;
pub mod synth;
pub mod units;
pub mod vertical;

pub use error::{AnalysisError, Error, ReadError, Result};
