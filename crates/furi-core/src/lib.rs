//! furi: find each furi (phrase) of a nihon buyo story in a student's motion capture,
//! and compare its duration, timing and bone-segment angles with the teacher's.
//!
//! The analysis core, in the order a recording flows through it:
//!
//! 1. [`read`]: readers of every format into a [`recording::Recording`], marker sets,
//!    the vertical axis, gaps, low-pass, and [`read::prepare`] for all of it;
//! 2. [`body`]: body frames, bone angles, the matching features, movement onsets;
//! 3. [`story`]: the teacher's furi (story.toml spans or the motion rule);
//! 4. [`matching`]: the subsequence kernel, the story's placement, the boundaries at
//!    the full rate, the alignment and confidence of each found furi;
//! 5. [`compare`]: differences along the warping path, consistency between takes,
//!    evaluation against ground truth;
//! 6. [`report`], [`figures`], [`page`]: JSON, CSV, SVG and HTML.
//!
//! [`analysis`] runs 1-6 for one session. This crate knows nothing of terminals,
//! worker threads or watched folders and depends on neither ratatui nor notify: the
//! application (the `furi` crate: watcher, session model, workers, TUI, command
//! line) and the generator of samples and test data (`furi-synth`) sit on top.

pub mod analysis;
pub mod body;
pub mod compare;
pub mod error;
pub mod figures;
pub mod grade;
pub mod matching;
pub mod page;
pub mod read;
pub mod recording;
pub mod report;
pub mod skeleton;
pub mod story;
pub mod students;
pub mod units;

// The stages' modules by their own names too, as before the tree was grouped.
pub use body::{angles, body_frame, features, onset};
pub use compare::evaluation;
pub use read::{filter, gaps, marker_set, readers, vertical};

pub use error::{AnalysisError, Error, ReadError, Result};
