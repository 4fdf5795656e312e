//! The worker threads: analysis of sessions (one at a time, off the UI thread, with
//! progress and cancel; the session's page is drawn there from the recordings the
//! analysis has in memory), and a light lane for report-write retries, the stick
//! figure's poses and pages asked for, so that those never wait behind a long
//! analysis.
//!
//! A job that panics is reported as an error on its session; the thread goes on.

use super::event::{
    AnalyseJob, AppEvent, Effect, FigureJob, JobId, Outcome, PageJob, PoseSource, SessionFigures,
    StoryRef, WorkerEvent, WriteJob,
};
use super::gate::WorkerGate;
use super::layout::{CaptureLayout, ReportPaths};
use super::pages;
use super::stamp::FileStamp;
use furi_core::analysis::{self, Options, PreparedRecording};
use furi_core::error::{AnalysisError, Error};
use furi_core::report::{self, Report};
use furi_core::skeleton;
use furi_core::story::{self, Story};
use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

/// Worker threads are named with this prefix; the panic hook knows their panics are caught.
pub const THREAD_PREFIX: &str = "furi-worker";

enum Job {
    Analyse(AnalyseJob, Arc<AtomicBool>),
    Write(WriteJob),
    Figures(FigureJob),
    Page(PageJob),
}

/// The two lanes and the cancel flags of the jobs in flight.
pub struct Workers {
    analyse: Option<Sender<Job>>,
    light: Option<Sender<Job>>,
    cancels: HashMap<JobId, Arc<AtomicBool>>,
    threads: Vec<JoinHandle<()>>,
}

/// Names the threads the analysis core computes on (rayon's pool) as worker
/// threads, so that the panic hook treats a panic there as a worker's: caught and
/// shown on the session's row, not the end of the terminal session. The pool is
/// made once per process; a pool already made is left as it is.
fn name_compute_threads() {
    let built = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("{THREAD_PREFIX}-compute-{i}"))
        .build_global();
    if let Err(e) = built {
        log::debug!("compute threads not renamed: {e}");
    }
}

impl Workers {
    pub fn spawn(events: Sender<AppEvent>, gate: Option<WorkerGate>) -> std::io::Result<Workers> {
        name_compute_threads();
        let (analyse_tx, analyse_rx) = channel();
        let (light_tx, light_rx) = channel();
        let a = spawn_lane("analyse", analyse_rx, events.clone(), gate)?;
        let l = spawn_lane("light", light_rx, events, None)?;
        Ok(Workers {
            analyse: Some(analyse_tx),
            light: Some(light_tx),
            cancels: HashMap::new(),
            threads: vec![a, l],
        })
    }

    /// Carries out one effect of the session model.
    pub fn apply(&mut self, effect: Effect) {
        match effect {
            Effect::Analyse(job) => {
                let flag = Arc::new(AtomicBool::new(false));
                self.cancels.insert(job.id, flag.clone());
                send(&self.analyse, Job::Analyse(job, flag));
            }
            Effect::Cancel(id) => {
                if let Some(flag) = self.cancels.remove(&id) {
                    flag.store(true, Ordering::Relaxed);
                }
            }
            Effect::Write(job) => send(&self.light, Job::Write(job)),
            Effect::Figures(job) => send(&self.light, Job::Figures(job)),
            Effect::Page(job) => send(&self.light, Job::Page(job)),
        }
    }

    /// Forgets the cancel flag of a job that has finished.
    pub fn observe(&mut self, event: &WorkerEvent) {
        if let WorkerEvent::Finished { job, .. } = event {
            self.cancels.remove(job);
        }
    }

    /// Cancels everything; with `wait`, waits for the threads to finish their job in hand.
    pub fn stop(mut self, wait: bool) {
        for flag in self.cancels.values() {
            flag.store(true, Ordering::Relaxed);
        }
        self.analyse = None;
        self.light = None;
        if wait {
            for t in self.threads.drain(..) {
                let _ = t.join();
            }
        }
    }
}

fn send(lane: &Option<Sender<Job>>, job: Job) {
    if let Some(tx) = lane
        && tx.send(job).is_err()
    {
        log::error!("a worker thread is gone; job dropped");
    }
}

fn spawn_lane(
    name: &str,
    jobs: Receiver<Job>,
    events: Sender<AppEvent>,
    gate: Option<WorkerGate>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name(format!("{THREAD_PREFIX}-{name}"))
        .spawn(move || {
            let mut lane = Lane {
                gate,
                ..Lane::default()
            };
            for job in jobs {
                let id = job_id(&job);
                let result = catch_unwind(AssertUnwindSafe(|| lane.run(job, &events)));
                if let Err(panic) = result {
                    let message = panic_message(&panic);
                    log::error!("worker job {id:?} panicked: {message}");
                    let reason = format!("internal error: {message} (see the log)");
                    let _ = events.send(AppEvent::Worker(WorkerEvent::Finished {
                        job: id,
                        outcome: Outcome::Failed(reason),
                    }));
                }
            }
        })
}

fn job_id(job: &Job) -> JobId {
    match job {
        Job::Analyse(j, _) => j.id,
        Job::Write(j) => j.id,
        Job::Figures(j) => j.id,
        Job::Page(j) => j.id,
    }
}

pub fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// A worker thread's caches.
#[derive(Default)]
struct Lane {
    stories: HashMap<String, CachedStory>,
    teachers: HashMap<(PathBuf, Option<FileStamp>, u64), Arc<PreparedRecording>>,
    gate: Option<WorkerGate>,
}

struct CachedStory {
    generation: (u64, u64),
    story: Result<Arc<Story>, String>,
}

impl Lane {
    fn run(&mut self, job: Job, events: &Sender<AppEvent>) {
        let event = match job {
            Job::Analyse(job, cancel) => {
                let outcome = self.analyse(&job, &cancel, events);
                WorkerEvent::Finished {
                    job: job.id,
                    outcome,
                }
            }
            Job::Write(job) => WorkerEvent::Written {
                job: job.id,
                error: self.rewrite(&job).err(),
            },
            Job::Figures(job) => WorkerEvent::Figures {
                job: job.id,
                result: self.figures(&job.report, &job.source).map(Arc::new),
            },
            Job::Page(job) => WorkerEvent::PageWritten {
                job: job.id,
                path: job.paths.html.clone(),
                error: self.page(&job).err(),
            },
        };
        let _ = events.send(AppEvent::Worker(event));
    }

    fn story(
        &mut self,
        story: &StoryRef,
        options: &Options,
        layout: &CaptureLayout,
    ) -> Result<Arc<Story>, String> {
        let generation = (story.story_generation, story.config_generation);
        if let Some(cached) = self.stories.get(&story.name)
            && cached.generation == generation
        {
            return cached.story.clone();
        }
        let loaded = if story.dir.is_dir() {
            story::load_story_within(&story.dir, options, Some(&layout.root))
                .map(Arc::new)
                .map_err(|e| describe(&e, layout, None))
        } else {
            Err(format!(
                "no teacher folder for story '{}' ({})",
                story.name,
                layout.display(&story.dir)
            ))
        };
        self.stories.insert(
            story.name.clone(),
            CachedStory {
                generation,
                story: loaded.clone(),
            },
        );
        loaded
    }

    fn analyse(
        &mut self,
        job: &AnalyseJob,
        cancel: &AtomicBool,
        events: &Sender<AppEvent>,
    ) -> Outcome {
        if cancel.load(Ordering::Relaxed) {
            return Outcome::Cancelled;
        }
        let _ = events.send(AppEvent::Worker(WorkerEvent::Started { job: job.id }));
        if let Some(gate) = &self.gate {
            gate.pass(cancel);
            if cancel.load(Ordering::Relaxed) {
                return Outcome::Cancelled;
            }
        }
        let before = match FileStamp::of_path(&job.session) {
            Ok(s) => s,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Outcome::Gone,
            Err(e) => return Outcome::Failed(format!("cannot read: {e}")),
        };
        super::forced_panic::in_worker(&job.session);
        let n = job.stories.len().max(1);
        let mut best: Option<(String, Report, Arc<Story>)> = None;
        let mut errors: Vec<String> = Vec::new();
        // Read and prepared once for every story; kept for the page's stick figures.
        let mut session: Option<Result<PreparedRecording, String>> = None;
        for (i, story_ref) in job.stories.iter().enumerate() {
            let story = match self.story(story_ref, &job.options, &job.layout) {
                Ok(s) => s,
                Err(e) => {
                    errors.push(e);
                    continue;
                }
            };
            let mut last_sent = -1.0f32;
            let mut progress = |fraction: f32| -> bool {
                let total = (i as f32 + fraction.clamp(0.0, 1.0)) / n as f32;
                if total - last_sent >= 0.01 || (fraction >= 1.0 && total > last_sent) {
                    last_sent = total;
                    let _ = events.send(AppEvent::Worker(WorkerEvent::Progress {
                        job: job.id,
                        fraction: total,
                    }));
                }
                !cancel.load(Ordering::Relaxed)
            };
            if !progress(0.0) {
                return Outcome::Cancelled;
            }
            let prepared = session.get_or_insert_with(|| {
                analysis::prepare(&job.session, &job.options)
                    .map_err(|e| describe(&e, &job.layout, Some(&job.session)))
            });
            let prepared = match prepared {
                Ok(p) => &*p,
                Err(line) => {
                    if cancel.load(Ordering::Relaxed) {
                        return Outcome::Cancelled;
                    }
                    errors.push(if n > 1 {
                        format!("{}: {line}", story_ref.name)
                    } else {
                        line.clone()
                    });
                    continue;
                }
            };
            if !progress(0.1) {
                return Outcome::Cancelled;
            }
            match analysis::analyze_prepared(prepared, &story, &job.options, &mut progress) {
                Ok(report) => {
                    let better = best
                        .as_ref()
                        .is_none_or(|(_, b, _)| report.summary.score > b.summary.score);
                    if better {
                        best = Some((story_ref.name.clone(), report, story.clone()));
                    }
                }
                Err(Error::Analysis {
                    source: AnalysisError::Cancelled,
                    ..
                }) => return Outcome::Cancelled,
                Err(e) => {
                    if cancel.load(Ordering::Relaxed) {
                        return Outcome::Cancelled;
                    }
                    let line = describe(&e, &job.layout, Some(&job.session));
                    errors.push(if n > 1 {
                        format!("{}: {line}", story_ref.name)
                    } else {
                        line
                    });
                }
            }
        }
        if cancel.load(Ordering::Relaxed) {
            return Outcome::Cancelled;
        }
        let unreadable = matches!(session, Some(Err(_)));
        let (Some((story_name, mut report, story)), Some(Ok(session))) = (best, session) else {
            if unreadable && let Some(wait) = still_written(&job.session, before, job.settle) {
                let reason = errors.join("; ");
                log::info!(
                    "{}: not complete yet ({reason})",
                    job.layout.display(&job.session)
                );
                return Outcome::Unsettled { reason, wait };
            }
            return Outcome::Failed(if errors.is_empty() {
                "no story to analyse against".into()
            } else {
                errors.join("; ")
            });
        };
        match FileStamp::of_path(&job.session) {
            Ok(after) if after == before => {}
            // It changed while being read: the watcher sends it again once complete.
            Ok(_) => return Outcome::Cancelled,
            Err(_) => return Outcome::Gone,
        }
        // The stamp taken before reading, so the report is current exactly for that content.
        before.record_in(&mut report);
        relative_to_capture_folder(&mut report, &job.layout);
        let paths = job.layout.report_paths(&job.session, &story_name);
        let figures = skeleton::story_figures(&report, &session, &story);
        drop(session);
        let page = pages::session_page(&report, &job.options, Ok(&figures), &job.layout, &paths);
        let write_error = write_all(&report, &paths, &page, &job.layout).err();
        if let Some(e) = &write_error {
            log::warn!("{}: {e}", job.layout.display(&paths.json));
        }
        Outcome::Analysed {
            report: Arc::new(report),
            story: story_name,
            write_error,
        }
    }

    fn teacher(
        &mut self,
        file: &Path,
        source: &PoseSource,
    ) -> Result<Arc<PreparedRecording>, String> {
        let key = (
            file.to_path_buf(),
            FileStamp::of_path(file).ok(),
            source.config_generation,
        );
        if let Some(p) = self.teachers.get(&key) {
            return Ok(p.clone());
        }
        let prepared = analysis::prepare(file, &source.options)
            .map(Arc::new)
            .map_err(|e| describe(&e, &source.layout, None))?;
        // Teacher files are few and short; keep only the current ones.
        self.teachers
            .retain(|(p, _, g), _| p != file && *g == source.config_generation);
        self.teachers.insert(key, prepared.clone());
        Ok(prepared)
    }

    /// The poses of a report's furi, from the session's and the teachers' files.
    fn figures(&mut self, report: &Report, source: &PoseSource) -> Result<SessionFigures, String> {
        let session = analysis::prepare(&source.session, &source.options)
            .map_err(|e| describe(&e, &source.layout, Some(&source.session)))?;
        skeleton::session_figures(report, &session, |reference| {
            match reference_file(report, reference, &source.layout) {
                Some(file) => self.teacher(&file, source).map(Some),
                None => Ok(None),
            }
        })
    }

    /// The session's page, its stick figures from `figures` or, failing that, without
    /// them and saying why.
    fn page_html(
        &mut self,
        report: &Report,
        paths: &ReportPaths,
        source: &PoseSource,
        figures: Option<Arc<SessionFigures>>,
    ) -> String {
        let figures = match figures {
            Some(f) => Ok(f),
            None => self.figures(report, source).map(Arc::new),
        };
        let figures = figures.as_ref().map(|f| &**f).map_err(String::as_str);
        pages::session_page(report, &source.options, figures, &source.layout, paths)
    }

    /// A report written again after a failed write, page and all.
    fn rewrite(&mut self, job: &WriteJob) -> Result<(), String> {
        let page = self.page_html(&job.report, &job.paths, &job.source, None);
        write_all(&job.report, &job.paths, &page, &job.source.layout)
    }

    /// A session's page, as the operator asked, and its student's page.
    fn page(&mut self, job: &PageJob) -> Result<(), String> {
        let page = self.page_html(&job.report, &job.paths, &job.source, job.figures.clone());
        pages::write(&job.paths.html, page.as_bytes())?;
        pages::write_student_page(&job.report, &job.source.layout, &job.paths).map(|_| ())
    }
}

/// How long after its last change a session that does not read is still taken as
/// being written (its writer paused between chunks): four settle times, 3 s at least.
pub fn read_error_grace(settle: std::time::Duration) -> std::time::Duration {
    (settle * 4).max(std::time::Duration::from_secs(3))
}

/// Whether a session that did not read may still be being written: it changed while
/// it was read, or its last change is within [`read_error_grace`]. Then, how long
/// to wait before trying again.
fn still_written(
    path: &Path,
    before: FileStamp,
    settle: std::time::Duration,
) -> Option<std::time::Duration> {
    let now = FileStamp::of_path(path).ok()?;
    let grace = read_error_grace(settle);
    if now != before {
        return Some(settle);
    }
    let modified = std::time::UNIX_EPOCH
        + std::time::Duration::from_millis(u64::try_from(now.modified_ms?).ok()?);
    let age = std::time::SystemTime::now()
        .duration_since(modified)
        .unwrap_or_default();
    (age < grace).then(|| grace - age)
}

/// Writes a session's report files, then its student's page.
fn write_all(
    report: &Report,
    paths: &ReportPaths,
    page: &str,
    layout: &CaptureLayout,
) -> Result<(), String> {
    pages::write_report(report, paths, page)?;
    pages::write_student_page(report, layout, paths).map(|_| ())
}

/// The report's paths made relative to the capture folder (`sessions/...`,
/// `teacher/<story>/...`), so that the report finds its files again from any working
/// folder and after the folder is moved; its warnings name files the same way.
pub fn relative_to_capture_folder(report: &mut Report, layout: &CaptureLayout) {
    let relative = |path: &str| -> String {
        Path::new(path)
            .strip_prefix(&layout.root)
            .map(|p| p.display().to_string())
            .unwrap_or_else(|_| path.to_string())
    };
    report.session.file = relative(&report.session.file);
    report.story.dir = relative(&report.story.dir);
    for r in &mut report.story.references {
        r.file = relative(&r.file);
    }
    let root = format!("{}/", layout.root.display());
    if root != "/" {
        for w in &mut report.warnings {
            *w = w.replace(&root, "");
        }
    }
}

/// The file of one of a report's teacher references: by its name in the story's
/// teacher folder of this capture folder, then in the story folder the report
/// names, then as recorded (see [`report::locate`]: recorded paths are relative to
/// the working folder of the run that made the report).
pub fn reference_file(
    report: &Report,
    reference: &report::ReferenceInfo,
    layout: &CaptureLayout,
) -> Option<PathBuf> {
    let here = layout.story_dir(&report.story.name);
    // Recorded relative to the capture folder (or, by older runs, to their working
    // folder, or absolute).
    let recorded_dir = layout.root.join(&report.story.dir);
    report::locate(
        &reference.file,
        &[&here, &recorded_dir, Path::new(&report.story.dir)],
    )
}

/// An error as one line for a session's row: without the session's own path (the row
/// names it), other paths relative to the capture folder.
pub fn describe(err: &Error, layout: &CaptureLayout, session: Option<&Path>) -> String {
    let line = err.to_string();
    let path = err.path();
    let prefix = format!("{}: ", path.display());
    match line.strip_prefix(&prefix) {
        Some(rest) if session == Some(path) => rest.to_string(),
        Some(rest) => format!("{}: {rest}", layout.display(path)),
        None => line,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use furi_core::error::ReadError;

    #[test]
    fn errors_on_a_row_drop_the_sessions_own_path() {
        let layout = CaptureLayout::new("/cap");
        let session = Path::new("/cap/sessions/a/take1.csv");
        let e = Error::read(
            session,
            ReadError::syntax(3, "expected 58 columns, found 12"),
        );
        assert_eq!(
            describe(&e, &layout, Some(session)),
            "line 3: expected 58 columns, found 12"
        );
        let teacher = Path::new("/cap/teacher/a/01.csv");
        let e = Error::config(teacher, "the furi span is shorter than two frames");
        assert_eq!(
            describe(&e, &layout, Some(session)),
            "teacher/a/01.csv: the furi span is shorter than two frames"
        );
    }

    #[test]
    fn an_unwritable_report_folder_is_a_one_line_error() {
        let dir = tempfile::tempdir().unwrap();
        // A file where the story's report folder should be.
        std::fs::write(dir.path().join("a"), "not a folder").unwrap();
        let paths = ReportPaths {
            json: dir.path().join("a").join("t.json"),
            csv: dir.path().join("a").join("t.csv"),
            html: dir.path().join("a").join("t.html"),
        };
        let report = furi_core::report::Report::from_json(&sample_report_json()).unwrap();
        let e = pages::write_report(&report, &paths, "<p>page</p>").unwrap_err();
        assert!(e.starts_with("report not written: "), "{e}");
        assert!(!e.contains('\n'));
        // And a writable one gets both files, with no temporary left.
        let ok = ReportPaths {
            json: dir.path().join("r/a/t.json"),
            csv: dir.path().join("r/a/t.csv"),
            html: dir.path().join("r/a/t.html"),
        };
        pages::write_report(&report, &ok, "<p>page</p>").unwrap();
        let names: Vec<String> = std::fs::read_dir(dir.path().join("r/a"))
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        let mut names = names;
        names.sort();
        assert_eq!(names, ["t.csv", "t.html", "t.json"]);
    }

    fn sample_report_json() -> String {
        serde_json::json!({
            "schema": 1, "furi_version": "t",
            "session": {"file": "t.csv", "format": "native-csv", "file_size": 1, "modified_unix_ms": 1,
                "rate_hz": 120.0, "frames": 1, "duration_s": 1.0, "marker_set": "paper32", "up": "+y", "gaps": []},
            "story": {"name": "a", "dir": "teacher/a", "references": [
                {"name": "01", "file": "01.csv", "start_s": 1.0, "end_s": 2.0, "duration_s": 1.0, "trimmed_by": "motion"}]},
            "method": {"criterion": "features", "features": "", "step_pattern": ""},
            "furi": [{"name": "01", "present": true, "confidence": 1.0, "start_s": 0.0, "end_s": 1.0,
                "duration_s": 1.0, "teacher_duration_s": 1.0, "duration_diff_s": 0.0, "duration_diff_pct": 0.0,
                "cost": 0.1, "start_frame": 0, "end_frame": 120, "score": 90.0, "angles": [], "chains": [],
                "tempo_pct": [], "traces": [], "aligned_frames": []}],
            "summary": {"furi_found": 1, "furi_expected": 1, "score": 90.0, "total_duration_diff_s": 0.0,
                "mean_abs_duration_diff_s": 0.0},
            "warnings": []
        })
        .to_string()
    }

    #[test]
    fn reference_files_resolve_against_the_story_folder() {
        let dir = tempfile::tempdir().unwrap();
        let layout = CaptureLayout::new(dir.path());
        std::fs::create_dir_all(layout.story_dir("a")).unwrap();
        std::fs::write(layout.story_dir("a").join("01.csv"), "x").unwrap();
        let mut report = furi_core::report::Report::from_json(&sample_report_json()).unwrap();
        let reference = report.story.references[0].clone();
        assert_eq!(
            reference_file(&report, &reference, &layout),
            Some(layout.story_dir("a").join("01.csv"))
        );
        // As recorded by a run on a relative capture folder: the path is relative to
        // that run's working folder, and the story folder is too.
        report.story.dir = "samples/teacher/a".into();
        let recorded = furi_core::report::ReferenceInfo {
            file: "samples/teacher/a/01.csv".into(),
            ..reference.clone()
        };
        assert_eq!(
            reference_file(&report, &recorded, &layout),
            Some(layout.story_dir("a").join("01.csv"))
        );
        let missing = furi_core::report::ReferenceInfo {
            file: "02.csv".into(),
            ..reference
        };
        assert_eq!(reference_file(&report, &missing, &layout), None);
    }
}
