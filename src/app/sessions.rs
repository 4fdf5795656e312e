//! The sessions of a capture folder and what is happening to each: a pure model.
//! Watcher and worker events come in with the time; effects (jobs to start or
//! cancel) go out. The TUI and the headless runner both drive it.

use super::event::{
    AnalyseJob, Effect, JobId, Outcome, PoseSource, StoryRef, WatchEvent, WorkerEvent, WriteJob,
};
use super::layout::{CaptureLayout, ReportPaths};
use super::stamp::FileStamp;
use furi_core::analysis::Options;
use furi_core::report::Report;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// How long a failed report write waits before it is tried again.
pub const WRITE_RETRY: Duration = Duration::from_secs(10);

/// The least wait before a file that did not parse while it may still have been
/// written is tried again.
const RECHECK_LEAST: Duration = Duration::from_millis(200);

#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// The file is still being written.
    Waiting,
    Queued,
    /// Fraction done, 0..1.
    Analysing(f32),
    Done,
    /// The one-line reason.
    Error(String),
}

/// Whether the session's report reached the disk.
#[derive(Clone, Debug, PartialEq)]
pub enum WriteState {
    Written,
    Failed {
        error: String,
        retry_at: Duration,
        job: Option<JobId>,
    },
}

#[derive(Clone, Debug)]
pub struct Session {
    pub path: PathBuf,
    /// The path below `sessions/`, `/`-separated.
    pub name: String,
    /// The folder's story; None for a file directly under `sessions/`.
    pub folder_story: Option<String>,
    pub status: Status,
    pub report: Option<Arc<Report>>,
    pub stamp: Option<FileStamp>,
    /// Order of first sight, for sorting files without a time.
    pub seen: u64,
    pub job: Option<JobId>,
    pub write: WriteState,
    /// The report was loaded from reports/, not made in this run.
    pub from_report: bool,
    /// A file that did not parse while its writer may have paused is tried again then.
    pub recheck_at: Option<Duration>,
}

impl Session {
    /// The story shown: the folder's, or the one the report matched best.
    pub fn story(&self) -> Option<&str> {
        self.folder_story
            .as_deref()
            .or_else(|| self.report.as_ref().map(|r| r.story.name.as_str()))
    }

    pub fn is_busy(&self) -> bool {
        matches!(self.status, Status::Queued | Status::Analysing(_))
    }
}

/// Session counts by status, for the status line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    pub total: usize,
    pub waiting: usize,
    pub queued: usize,
    pub analysing: usize,
    pub done: usize,
    pub error: usize,
    pub unwritten: usize,
}

#[derive(Clone, Debug)]
pub struct Sessions {
    layout: CaptureLayout,
    rows: BTreeMap<PathBuf, Session>,
    stories: Vec<String>,
    story_generation: BTreeMap<String, u64>,
    config_generation: u64,
    configured: bool,
    options: Arc<Options>,
    /// Whether `options` are furi.toml's.
    options_from_file: bool,
    settle: Duration,
    students: Option<furi_core::students::StemPattern>,
    next_job: u64,
    seen: u64,
}

impl Sessions {
    pub fn new(layout: CaptureLayout) -> Self {
        Sessions {
            layout,
            rows: BTreeMap::new(),
            stories: Vec::new(),
            story_generation: BTreeMap::new(),
            config_generation: 0,
            configured: false,
            options: Arc::new(Options::default()),
            options_from_file: false,
            settle: super::config::DEFAULT_SETTLE,
            students: None,
            next_job: 1,
            seen: 0,
        }
    }

    /// Whether the options in effect are furi.toml's (else the defaults).
    pub fn options_from_file(&self) -> bool {
        self.options_from_file
    }

    /// furi.toml's settle time.
    pub fn settle(&self) -> Duration {
        self.settle
    }

    /// furi.toml's pattern for students' names, if any.
    pub fn student_pattern(&self) -> Option<&furi_core::students::StemPattern> {
        self.students.as_ref()
    }

    pub fn layout(&self) -> &CaptureLayout {
        &self.layout
    }

    pub fn options(&self) -> &Arc<Options> {
        &self.options
    }

    pub fn config_generation(&self) -> u64 {
        self.config_generation
    }

    pub fn stories(&self) -> &[String] {
        &self.stories
    }

    pub fn get(&self, path: &Path) -> Option<&Session> {
        self.rows.get(path)
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    pub fn new_job_id(&mut self) -> JobId {
        let id = JobId(self.next_job);
        self.next_job += 1;
        id
    }

    /// Newest first: by modification time, files still without one first, then by name.
    pub fn sorted(&self) -> Vec<&Session> {
        let mut rows: Vec<&Session> = self.rows.values().collect();
        rows.sort_by(|a, b| {
            let key = |s: &Session| s.stamp.and_then(|t| t.modified_ms).unwrap_or(i64::MAX);
            key(b)
                .cmp(&key(a))
                .then(b.seen.cmp(&a.seen))
                .then(a.name.cmp(&b.name))
        });
        rows
    }

    pub fn counts(&self) -> Counts {
        let mut c = Counts {
            total: self.rows.len(),
            ..Counts::default()
        };
        for s in self.rows.values() {
            match s.status {
                Status::Waiting => c.waiting += 1,
                Status::Queued => c.queued += 1,
                Status::Analysing(_) => c.analysing += 1,
                Status::Done => c.done += 1,
                Status::Error(_) => c.error += 1,
            }
            if matches!(s.write, WriteState::Failed { .. }) {
                c.unwritten += 1;
            }
        }
        c
    }

    fn upsert(
        &mut self,
        path: &Path,
        story: Option<String>,
        stamp: Option<FileStamp>,
    ) -> &mut Session {
        let name = path
            .strip_prefix(self.layout.sessions_dir())
            .map(|p| {
                p.components()
                    .map(|c| c.as_os_str().to_string_lossy())
                    .collect::<Vec<_>>()
                    .join("/")
            })
            .unwrap_or_else(|_| self.layout.display(path));
        let seen = self.seen;
        let row = self
            .rows
            .entry(path.to_path_buf())
            .or_insert_with(|| Session {
                path: path.to_path_buf(),
                name,
                folder_story: story.clone(),
                status: Status::Waiting,
                report: None,
                stamp: None,
                seen,
                job: None,
                write: WriteState::Written,
                from_report: false,
                recheck_at: None,
            });
        if row.seen == seen {
            self.seen += 1;
        }
        // The watcher has news of the file: it decides when it is complete again.
        row.recheck_at = None;
        row.folder_story = story;
        if stamp.is_some() {
            row.stamp = stamp;
        }
        row
    }

    pub fn on_watch(&mut self, event: WatchEvent, _now: Duration) -> Vec<Effect> {
        let mut out = Vec::new();
        match event {
            WatchEvent::Config {
                options,
                from_file,
                settle,
                students,
                ..
            } => {
                self.options = options;
                self.options_from_file = from_file;
                self.settle = settle;
                self.students = students;
                if self.configured {
                    self.config_generation += 1;
                    self.resubmit(|_| true, &mut out);
                }
                self.configured = true;
            }
            WatchEvent::Stories(stories) => self.stories = stories,
            WatchEvent::TeacherChanged { story, stories } => {
                self.stories = stories;
                *self.story_generation.entry(story.clone()).or_default() += 1;
                self.resubmit(
                    |s| {
                        s.folder_story.is_none()
                            || s.folder_story.as_deref() == Some(story.as_str())
                    },
                    &mut out,
                );
            }
            WatchEvent::SessionWaiting { path, story, stamp } => {
                let row = self.upsert(&path, story, stamp);
                if let Some(job) = row.job.take() {
                    out.push(Effect::Cancel(job));
                }
                row.status = Status::Waiting;
            }
            WatchEvent::SessionReady { path, story, stamp } => {
                self.upsert(&path, story, Some(stamp));
                self.submit(&path, &mut out);
            }
            WatchEvent::SessionCurrent {
                path,
                story,
                stamp,
                report,
            } => {
                let row = self.upsert(&path, story, Some(stamp));
                if let Some(job) = row.job.take() {
                    out.push(Effect::Cancel(job));
                }
                row.report = Some(report);
                row.status = Status::Done;
                row.from_report = true;
                row.write = WriteState::Written;
            }
            WatchEvent::SessionGone { path } => {
                if let Some(row) = self.rows.remove(&path) {
                    out.extend(row.job.map(Effect::Cancel));
                }
            }
            WatchEvent::Mode(_) | WatchEvent::Notice(_) | WatchEvent::Problem(_) => {}
        }
        out
    }

    fn find_job(&mut self, job: JobId) -> Option<&mut Session> {
        self.rows.values_mut().find(|s| s.job == Some(job))
    }

    pub fn on_worker(&mut self, event: WorkerEvent, now: Duration) -> Vec<Effect> {
        match event {
            WorkerEvent::Started { job } => {
                if let Some(row) = self.find_job(job) {
                    row.status = Status::Analysing(0.0);
                }
            }
            WorkerEvent::Progress { job, fraction } => {
                if let Some(row) = self.find_job(job) {
                    row.status = Status::Analysing(fraction.clamp(0.0, 1.0));
                }
            }
            WorkerEvent::Finished { job, outcome } => {
                let Some(row) = self.find_job(job) else {
                    return Vec::new();
                };
                match outcome {
                    Outcome::Analysed {
                        report,
                        write_error,
                        ..
                    } => {
                        row.job = None;
                        row.report = Some(report);
                        row.status = Status::Done;
                        row.from_report = false;
                        row.write = match write_error {
                            None => WriteState::Written,
                            Some(error) => WriteState::Failed {
                                error,
                                retry_at: now + WRITE_RETRY,
                                job: None,
                            },
                        };
                    }
                    Outcome::Unsettled { wait, .. } => {
                        row.job = None;
                        row.status = Status::Waiting;
                        // Tried again once the file has been left alone long enough,
                        // unless the watcher sees it change first.
                        row.recheck_at = Some(now + wait.max(RECHECK_LEAST));
                    }
                    Outcome::Failed(reason) => {
                        row.job = None;
                        // The old report described the file as it was; it is not kept.
                        row.report = None;
                        row.status = Status::Error(reason);
                        row.write = WriteState::Written;
                    }
                    // The watcher has news for these (a change or a removal) and sends it.
                    Outcome::Cancelled => {
                        row.job = None;
                        row.status = Status::Waiting;
                    }
                    Outcome::Gone => {
                        let path = row.path.clone();
                        self.rows.remove(&path);
                    }
                }
            }
            WorkerEvent::Written { job, error } => {
                let row = self.rows.values_mut().find(
                    |s| matches!(s.write, WriteState::Failed { job: Some(j), .. } if j == job),
                );
                if let Some(row) = row {
                    row.write = match error {
                        None => WriteState::Written,
                        Some(error) => WriteState::Failed {
                            error,
                            retry_at: now + WRITE_RETRY,
                            job: None,
                        },
                    };
                }
            }
            WorkerEvent::Figures { .. } | WorkerEvent::PageWritten { .. } => {}
        }
        Vec::new()
    }

    /// Analyse a session again (the operator asked).
    pub fn reanalyse(&mut self, path: &Path) -> Vec<Effect> {
        let mut out = Vec::new();
        if self.rows.contains_key(path) {
            self.submit(path, &mut out);
        }
        out
    }

    /// Retries of report writes and files to look at again that are due.
    pub fn tick(&mut self, now: Duration) -> Vec<Effect> {
        let mut out = self.rechecks(now);
        out.extend(self.write_retries(now));
        out
    }

    /// Files that did not parse while they may have been written, analysed again now
    /// that they were left alone.
    fn rechecks(&mut self, now: Duration) -> Vec<Effect> {
        let due: Vec<PathBuf> = self
            .rows
            .values()
            .filter(|s| s.recheck_at.is_some_and(|t| t <= now))
            .map(|s| s.path.clone())
            .collect();
        let mut out = Vec::new();
        for path in due {
            if let Some(row) = self.rows.get_mut(&path) {
                row.recheck_at = None;
            }
            self.submit(&path, &mut out);
        }
        out
    }

    fn write_retries(&mut self, now: Duration) -> Vec<Effect> {
        let due: Vec<PathBuf> = self
            .rows
            .values()
            .filter(|s| matches!(s.write, WriteState::Failed { retry_at, job: None, .. } if retry_at <= now))
            .map(|s| s.path.clone())
            .collect();
        let mut out = Vec::new();
        for path in due {
            let id = self.new_job_id();
            let source = self.pose_source(&path);
            let layout = self.layout.clone();
            let Some(row) = self.rows.get_mut(&path) else {
                continue;
            };
            let Some(report) = row.report.clone() else {
                row.write = WriteState::Written;
                continue;
            };
            let story = row.story().unwrap_or(&report.story.name).to_string();
            if let WriteState::Failed { job, .. } = &mut row.write {
                *job = Some(id);
            }
            out.push(Effect::Write(WriteJob {
                id,
                paths: layout.report_paths(&path, &story),
                report,
                source,
            }));
        }
        out
    }

    /// Where the poses of a session's report are read from: its file, with the
    /// options in effect.
    pub fn pose_source(&self, session: &Path) -> PoseSource {
        PoseSource {
            session: session.to_path_buf(),
            options: self.options.clone(),
            config_generation: self.config_generation,
            layout: self.layout.clone(),
        }
    }

    /// Where a session's report files go: under the story of its folder, else the
    /// one its report matched.
    pub fn report_paths(&self, session: &Session, report: &Report) -> ReportPaths {
        let story = session.story().unwrap_or(&report.story.name);
        self.layout.report_paths(&session.path, story)
    }

    /// When `tick` has something to do next.
    pub fn next_deadline(&self) -> Option<Duration> {
        let retries = self.rows.values().filter_map(|s| match s.write {
            WriteState::Failed {
                retry_at,
                job: None,
                ..
            } => Some(retry_at),
            _ => None,
        });
        let rechecks = self.rows.values().filter_map(|s| s.recheck_at);
        retries.chain(rechecks).min()
    }

    fn resubmit(&mut self, which: impl Fn(&Session) -> bool, out: &mut Vec<Effect>) {
        let paths: Vec<PathBuf> = self
            .rows
            .values()
            .filter(|s| s.status != Status::Waiting && which(s))
            .map(|s| s.path.clone())
            .collect();
        for p in paths {
            self.submit(&p, out);
        }
    }

    fn story_ref(&self, name: &str) -> StoryRef {
        StoryRef {
            name: name.to_string(),
            dir: self.layout.story_dir(name),
            story_generation: self.story_generation.get(name).copied().unwrap_or(0),
            config_generation: self.config_generation,
        }
    }

    fn submit(&mut self, path: &Path, out: &mut Vec<Effect>) {
        let id = self.new_job_id();
        let Some(folder_story) = self.rows.get(path).map(|r| r.folder_story.clone()) else {
            return;
        };
        let stories: Result<Vec<StoryRef>, String> = match &folder_story {
            Some(s) if self.stories.contains(s) => Ok(vec![self.story_ref(s)]),
            Some(s) => Err(format!("no teacher folder for story '{s}' (teacher/{s}/)")),
            None if self.stories.is_empty() => {
                Err("no stories: teacher/ has no story folders".into())
            }
            None => Ok(self.stories.iter().map(|s| self.story_ref(s)).collect()),
        };
        let options = self.options.clone();
        let layout = self.layout.clone();
        let Some(row) = self.rows.get_mut(path) else {
            return;
        };
        if let Some(old) = row.job.take() {
            out.push(Effect::Cancel(old));
        }
        match stories {
            Ok(stories) => {
                row.status = Status::Queued;
                row.job = Some(id);
                out.push(Effect::Analyse(AnalyseJob {
                    id,
                    session: path.to_path_buf(),
                    stories,
                    options,
                    layout,
                    settle: self.settle,
                }));
            }
            Err(reason) => {
                row.report = None;
                row.status = Status::Error(reason);
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::app::event::WorkerEvent;

    fn t(s: u64) -> Duration {
        Duration::from_secs(s)
    }

    fn stamp(ms: i64) -> FileStamp {
        FileStamp {
            size: 10,
            modified_ms: Some(ms),
        }
    }

    fn model() -> Sessions {
        let mut s = Sessions::new(CaptureLayout::new("/cap"));
        s.on_watch(
            WatchEvent::Config {
                options: Arc::new(Options::default()),
                error: None,
                from_file: false,
                settle: crate::app::config::DEFAULT_SETTLE,
                students: None,
            },
            t(0),
        );
        s.on_watch(WatchEvent::Stories(vec!["a".into(), "b".into()]), t(0));
        s
    }

    fn ready(s: &mut Sessions, path: &str, story: Option<&str>) -> AnalyseJob {
        let effects = s.on_watch(
            WatchEvent::SessionReady {
                path: path.into(),
                story: story.map(String::from),
                stamp: stamp(1),
            },
            t(1),
        );
        match effects.as_slice() {
            [Effect::Analyse(job)] => job.clone(),
            other => panic!("{other:?}"),
        }
    }

    pub(crate) fn report() -> Arc<Report> {
        use furi_core::report::{MethodInfo, SessionInfo, StoryInfo, Summary};
        Arc::new(Report {
            schema: 1,
            furi_version: "test".into(),
            session: SessionInfo {
                file: "take1.csv".into(),
                format: "native-csv".into(),
                file_size: 10,
                modified_unix_ms: Some(1),
                rate_hz: 120.0,
                frames: 1200,
                duration_s: 10.0,
                marker_set: "paper32".into(),
                marker_set_source: "chosen from the labels".into(),
                markers: 32,
                up: "+y".into(),
                up_source: "furi CSV is y up".into(),
                gaps: Vec::new(),
            },
            story: StoryInfo {
                name: "a".into(),
                dir: "/cap/teacher/a".into(),
                references: Vec::new(),
            },
            method: MethodInfo {
                criterion: "features".into(),
                features: String::new(),
                step_pattern: String::new(),
            },
            furi: Vec::new(),
            summary: Summary {
                furi_found: 0,
                furi_expected: 0,
                score: 0.0,
                total_duration_diff_s: 0.0,
                mean_abs_duration_diff_s: 0.0,
            },
            warnings: Vec::new(),
        })
    }

    fn analysed(s: &mut Sessions, job: JobId, write_error: Option<String>, now: Duration) {
        let outcome = Outcome::Analysed {
            report: report(),
            story: "a".into(),
            write_error,
        };
        assert!(
            s.on_worker(WorkerEvent::Finished { job, outcome }, now)
                .is_empty()
        );
    }

    #[test]
    fn a_story_session_is_analysed_against_its_story_and_a_loose_one_against_all() {
        let mut s = model();
        let job = ready(&mut s, "/cap/sessions/a/take1.csv", Some("a"));
        assert_eq!(
            job.stories
                .iter()
                .map(|r| r.name.as_str())
                .collect::<Vec<_>>(),
            ["a"]
        );
        assert_eq!(job.stories[0].dir, PathBuf::from("/cap/teacher/a"));
        let loose = ready(&mut s, "/cap/sessions/take9.csv", None);
        assert_eq!(loose.stories.len(), 2);
        assert_eq!(
            s.get(Path::new("/cap/sessions/a/take1.csv")).unwrap().name,
            "a/take1.csv"
        );
        assert_eq!(s.counts().queued, 2);
    }

    #[test]
    fn progress_and_results_follow_the_current_job_only() {
        let mut s = model();
        let path = Path::new("/cap/sessions/a/take1.csv");
        let old = ready(&mut s, "/cap/sessions/a/take1.csv", Some("a"));
        // Changed again: the old job is cancelled, a new one queued.
        let effects = s.on_watch(
            WatchEvent::SessionWaiting {
                path: path.into(),
                story: Some("a".into()),
                stamp: None,
            },
            t(2),
        );
        assert!(matches!(effects.as_slice(), [Effect::Cancel(j)] if *j == old.id));
        assert_eq!(s.get(path).unwrap().status, Status::Waiting);
        let new = ready(&mut s, "/cap/sessions/a/take1.csv", Some("a"));
        s.on_worker(
            WorkerEvent::Progress {
                job: old.id,
                fraction: 0.9,
            },
            t(3),
        );
        assert_eq!(
            s.get(path).unwrap().status,
            Status::Queued,
            "stale progress ignored"
        );
        s.on_worker(
            WorkerEvent::Progress {
                job: new.id,
                fraction: 0.5,
            },
            t(3),
        );
        assert_eq!(s.get(path).unwrap().status, Status::Analysing(0.5));
        analysed(&mut s, old.id, None, t(4));
        assert!(
            s.get(path).unwrap().report.is_none(),
            "a stale result is ignored"
        );
        analysed(&mut s, new.id, None, t(4));
        assert_eq!(s.get(path).unwrap().status, Status::Done);
    }

    #[test]
    fn a_session_gone_while_analysed_is_dropped_and_its_job_cancelled() {
        let mut s = model();
        let job = ready(&mut s, "/cap/sessions/a/take1.csv", Some("a"));
        let effects = s.on_watch(
            WatchEvent::SessionGone {
                path: "/cap/sessions/a/take1.csv".into(),
            },
            t(2),
        );
        assert!(matches!(effects.as_slice(), [Effect::Cancel(j)] if *j == job.id));
        assert!(s.is_empty());
        // The worker's late answer changes nothing.
        analysed(&mut s, job.id, None, t(3));
        assert!(s.is_empty());
    }

    #[test]
    fn teacher_and_config_changes_analyse_the_affected_sessions_again() {
        let mut s = model();
        for (p, story) in [
            ("/cap/sessions/a/1.csv", Some("a")),
            ("/cap/sessions/b/2.csv", Some("b")),
            ("/cap/sessions/3.csv", None),
        ] {
            let job = ready(&mut s, p, story);
            analysed(&mut s, job.id, None, t(2));
        }
        let effects = s.on_watch(
            WatchEvent::TeacherChanged {
                story: "a".into(),
                stories: vec!["a".into(), "b".into()],
            },
            t(3),
        );
        let mut again: Vec<(PathBuf, u64)> = effects
            .iter()
            .filter_map(|e| match e {
                Effect::Analyse(j) => Some((j.session.clone(), j.stories[0].story_generation)),
                _ => None,
            })
            .collect();
        again.sort();
        // Story a's session and the loose one (matched against every story), not story b's.
        assert_eq!(
            again,
            [
                (PathBuf::from("/cap/sessions/3.csv"), 1),
                (PathBuf::from("/cap/sessions/a/1.csv"), 1)
            ]
        );
        let effects = s.on_watch(
            WatchEvent::Config {
                options: Arc::new(Options::default()),
                error: None,
                from_file: false,
                settle: crate::app::config::DEFAULT_SETTLE,
                students: None,
            },
            t(4),
        );
        let analyses = effects
            .iter()
            .filter(|e| matches!(e, Effect::Analyse(_)))
            .count();
        assert_eq!(analyses, 3, "a new furi.toml: everything again");
        assert_eq!(s.config_generation(), 1);
    }

    #[test]
    fn a_story_without_teacher_folder_is_an_error_until_the_folder_appears() {
        let mut s = model();
        let effects = s.on_watch(
            WatchEvent::SessionReady {
                path: "/cap/sessions/c/1.csv".into(),
                story: Some("c".into()),
                stamp: stamp(1),
            },
            t(1),
        );
        assert!(effects.is_empty());
        let row = s.get(Path::new("/cap/sessions/c/1.csv")).unwrap();
        assert!(
            matches!(&row.status, Status::Error(e) if e.contains("teacher/c/")),
            "{:?}",
            row.status
        );
        let effects = s.on_watch(
            WatchEvent::TeacherChanged {
                story: "c".into(),
                stories: vec!["a".into(), "c".into()],
            },
            t(2),
        );
        assert!(matches!(effects.as_slice(), [Effect::Analyse(j)] if j.stories[0].name == "c"));
    }

    #[test]
    fn a_report_that_could_not_be_written_is_kept_and_retried() {
        let mut s = model();
        let path = Path::new("/cap/sessions/a/take1.csv");
        let job = ready(&mut s, "/cap/sessions/a/take1.csv", Some("a"));
        analysed(
            &mut s,
            job.id,
            Some("report not written: read-only".into()),
            t(5),
        );
        let row = s.get(path).unwrap();
        assert_eq!(row.status, Status::Done);
        assert!(row.report.is_some(), "the session is not lost");
        assert_eq!(s.counts().unwritten, 1);
        assert_eq!(s.next_deadline(), Some(t(5) + WRITE_RETRY));
        assert!(s.tick(t(6)).is_empty());
        let effects = s.tick(t(5) + WRITE_RETRY);
        let Some(Effect::Write(w)) = effects.first() else {
            panic!("{effects:?}")
        };
        assert_eq!(w.paths.json, PathBuf::from("/cap/reports/a/take1.json"));
        assert!(s.tick(t(100)).is_empty(), "one retry in flight at a time");
        s.on_worker(
            WorkerEvent::Written {
                job: w.id,
                error: Some("still read-only".into()),
            },
            t(20),
        );
        assert_eq!(s.next_deadline(), Some(t(20) + WRITE_RETRY));
        let effects = s.tick(t(40));
        let Some(Effect::Write(w)) = effects.first() else {
            panic!("{effects:?}")
        };
        s.on_worker(
            WorkerEvent::Written {
                job: w.id,
                error: None,
            },
            t(41),
        );
        assert_eq!(s.counts().unwritten, 0);
        assert_eq!(s.next_deadline(), None);
    }

    #[test]
    fn newest_first() {
        let mut s = model();
        for (p, ms) in [
            ("/cap/sessions/a/old.csv", 1),
            ("/cap/sessions/a/new.csv", 9),
            ("/cap/sessions/a/mid.csv", 5),
        ] {
            s.on_watch(
                WatchEvent::SessionWaiting {
                    path: p.into(),
                    story: Some("a".into()),
                    stamp: Some(stamp(ms)),
                },
                t(1),
            );
        }
        s.on_watch(
            WatchEvent::SessionWaiting {
                path: "/cap/sessions/a/unstamped.csv".into(),
                story: Some("a".into()),
                stamp: None,
            },
            t(1),
        );
        let names: Vec<&str> = s.sorted().iter().map(|r| r.name.as_str()).collect();
        assert_eq!(
            names,
            ["a/unstamped.csv", "a/new.csv", "a/mid.csv", "a/old.csv"]
        );
    }
}
