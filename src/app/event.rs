//! The messages between the watcher, the workers and the session model. Every
//! change of state comes in as one of these, so the model and the screen can be
//! driven by scripted events in tests.

use super::layout::{CaptureLayout, ReportPaths};
use super::stamp::FileStamp;
use furi_core::analysis::Options;
use furi_core::report::Report;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// How the watcher learns of changes.
#[derive(Clone, Debug, PartialEq)]
pub enum WatcherMode {
    Native,
    /// Polling every interval; `reason` when it fell back from native events.
    Polling {
        interval: Duration,
        reason: Option<String>,
    },
}

impl WatcherMode {
    pub fn label(&self) -> String {
        match self {
            WatcherMode::Native => "native".into(),
            WatcherMode::Polling {
                interval,
                reason: None,
            } => format!("polling {}s", trim_secs(*interval)),
            WatcherMode::Polling {
                interval,
                reason: Some(_),
            } => format!("polling {}s (fallback)", trim_secs(*interval)),
        }
    }
}

fn trim_secs(d: Duration) -> String {
    let s = format!("{:.1}", d.as_secs_f64());
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// What the watcher reports.
#[derive(Clone, Debug)]
pub enum WatchEvent {
    Mode(WatcherMode),
    /// The options to analyse with (furi.toml's or the defaults) and, when furi.toml
    /// could not be used, why.
    Config {
        options: Arc<Options>,
        error: Option<String>,
        /// Whether the options are furi.toml's (else the defaults).
        from_file: bool,
        /// How long a file is left alone before it is complete (`[watch] settle`).
        settle: Duration,
        /// How the lab's file stems name their student (`[students] pattern`).
        students: Option<furi_core::students::StemPattern>,
    },
    /// The stories there are (folders under teacher/).
    Stories(Vec<String>),
    /// A story's teacher folder changed: its sessions must be analysed again.
    TeacherChanged {
        story: String,
        stories: Vec<String>,
    },
    /// A session is being written.
    SessionWaiting {
        path: PathBuf,
        story: Option<String>,
        stamp: Option<FileStamp>,
    },
    /// A session is complete and must be analysed.
    SessionReady {
        path: PathBuf,
        story: Option<String>,
        stamp: FileStamp,
    },
    /// A session whose report is current, loaded from it.
    SessionCurrent {
        path: PathBuf,
        story: Option<String>,
        stamp: FileStamp,
        report: Arc<Report>,
    },
    SessionGone {
        path: PathBuf,
    },
    /// Something worth a line in the status bar.
    Notice(String),
    /// A problem of the watcher itself (it goes on).
    Problem(String),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct JobId(pub u64);

/// A story to analyse against; the generations change when its teacher folder or
/// the options change, so a worker knows when its loaded copy is stale.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StoryRef {
    pub name: String,
    pub dir: PathBuf,
    pub story_generation: u64,
    pub config_generation: u64,
}

#[derive(Clone, Debug)]
pub struct AnalyseJob {
    pub id: JobId,
    pub session: PathBuf,
    /// One story, or every story for a session of unknown story (the best score wins).
    pub stories: Vec<StoryRef>,
    pub options: Arc<Options>,
    pub layout: CaptureLayout,
    /// A file that does not parse and was changed within this long is not broken
    /// yet: its writer may only have paused.
    pub settle: Duration,
}

/// A session file and how it is read, to find the poses of its report's furi again
/// (the session's and the teacher's files are read on the light lane).
#[derive(Clone, Debug)]
pub struct PoseSource {
    pub session: PathBuf,
    pub options: Arc<Options>,
    pub config_generation: u64,
    pub layout: CaptureLayout,
}

/// Writing a report again after it failed (read-only folder, full disk): its JSON,
/// CSV and page, the page's poses read again from `source`.
#[derive(Clone, Debug)]
pub struct WriteJob {
    pub id: JobId,
    pub report: Arc<Report>,
    pub paths: ReportPaths,
    pub source: PoseSource,
}

/// The stick-figure poses of a session's furi.
#[derive(Clone, Debug)]
pub struct FigureJob {
    pub id: JobId,
    pub report: Arc<Report>,
    pub source: PoseSource,
}

/// Writing a session's page (the operator asked), with the poses already found or,
/// when None, found again from `source`.
#[derive(Clone, Debug)]
pub struct PageJob {
    pub id: JobId,
    pub report: Arc<Report>,
    pub paths: ReportPaths,
    pub source: PoseSource,
    pub figures: Option<Arc<SessionFigures>>,
}

/// What the model asks the runtime to do.
#[derive(Clone, Debug)]
pub enum Effect {
    Analyse(AnalyseJob),
    Cancel(JobId),
    Write(WriteJob),
    Figures(FigureJob),
    Page(PageJob),
}

pub use furi_core::skeleton::{FuriFigure, Pose, SessionFigures};

#[derive(Clone, Debug)]
pub enum Outcome {
    Analysed {
        report: Arc<Report>,
        story: String,
        write_error: Option<String>,
    },
    Failed(String),
    /// The file did not read, but it grew while it was read or was changed only
    /// moments ago: a writer that paused, not an error yet. Tried again after `wait`
    /// (the reason is for the log).
    Unsettled {
        reason: String,
        wait: Duration,
    },
    /// Cancelled, or the file changed while it was analysed.
    Cancelled,
    /// The file disappeared.
    Gone,
}

/// What the workers report.
#[derive(Clone, Debug)]
pub enum WorkerEvent {
    Started {
        job: JobId,
    },
    Progress {
        job: JobId,
        fraction: f32,
    },
    Finished {
        job: JobId,
        outcome: Outcome,
    },
    Written {
        job: JobId,
        error: Option<String>,
    },
    Figures {
        job: JobId,
        result: Result<Arc<SessionFigures>, String>,
    },
    /// A session's page was written (at `path`), or why not.
    PageWritten {
        job: JobId,
        path: PathBuf,
        error: Option<String>,
    },
}

/// Everything the event loop receives.
#[derive(Clone, Debug)]
pub enum AppEvent {
    Watch(WatchEvent),
    Worker(WorkerEvent),
    Input(ratatui::crossterm::event::Event),
    /// The terminal input failed: the TUI must stop.
    Fatal(String),
}
