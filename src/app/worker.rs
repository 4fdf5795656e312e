//! The worker threads: analysis of sessions (one at a time, off the UI thread, with
//! progress and cancel), and a light lane for report-write retries and the stick
//! figure's poses, so that those never wait behind a long analysis.
//!
//! A job that panics is reported as an error on its session; the thread goes on.

use super::event::{
    AnalyseJob, AppEvent, Effect, FigureJob, FuriFigure, JobId, Outcome, Pose, SessionFigures,
    StoryRef, WorkerEvent, WriteJob,
};
use super::gate::WorkerGate;
use super::layout::{CaptureLayout, ReportPaths};
use super::stamp::FileStamp;
use crate::analysis::{self, Options, PreparedRecording};
use crate::body_frame::BodyPos;
use crate::error::{AnalysisError, Error};
use crate::marker_set::Role;
use crate::report::{self, Report};
use crate::story::{self, Story};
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
                error: write_report(&job.report, &job.paths).err(),
            },
            Job::Figures(job) => WorkerEvent::Figures {
                job: job.id,
                result: self.figures(&job).map(Arc::new),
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
        let mut best: Option<(String, Report)> = None;
        let mut errors: Vec<String> = Vec::new();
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
            match analysis::analyze_session(&job.session, &story, &job.options, &mut progress) {
                Ok(report) => {
                    let better = best
                        .as_ref()
                        .is_none_or(|(_, b)| report.summary.score > b.summary.score);
                    if better {
                        best = Some((story_ref.name.clone(), report));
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
        let Some((story, mut report)) = best else {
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
        let paths = job.layout.report_paths(&job.session, &story);
        let write_error = write_report(&report, &paths).err();
        if let Some(e) = &write_error {
            log::warn!("{}: {e}", job.layout.display(&paths.json));
        }
        Outcome::Analysed {
            report: Arc::new(report),
            story,
            write_error,
        }
    }

    fn teacher(&mut self, file: &Path, job: &FigureJob) -> Result<Arc<PreparedRecording>, String> {
        let key = (
            file.to_path_buf(),
            FileStamp::of_path(file).ok(),
            job.config_generation,
        );
        if let Some(p) = self.teachers.get(&key) {
            return Ok(p.clone());
        }
        let prepared = analysis::prepare(file, &job.options)
            .map(Arc::new)
            .map_err(|e| describe(&e, &job.layout, None))?;
        // Teacher files are few and short; keep only the current ones.
        self.teachers
            .retain(|(p, _, g), _| p != file && *g == job.config_generation);
        self.teachers.insert(key, prepared.clone());
        Ok(prepared)
    }

    fn figures(&mut self, job: &FigureJob) -> Result<SessionFigures, String> {
        let session = analysis::prepare(&job.session, &job.options)
            .map_err(|e| describe(&e, &job.layout, Some(&job.session)))?;
        let mut furi = Vec::with_capacity(job.report.furi.len());
        for (i, f) in job.report.furi.iter().enumerate() {
            if !f.present || f.aligned_frames.is_empty() {
                furi.push(None);
                continue;
            }
            let Some(file) = reference_file(&job.report, i, &job.layout) else {
                furi.push(None);
                continue;
            };
            let teacher = self.teacher(&file, job)?;
            furi.push(Some(FuriFigure {
                student: f
                    .aligned_frames
                    .iter()
                    .map(|[s, _]| pose_at(&session, *s))
                    .collect(),
                teacher: f
                    .aligned_frames
                    .iter()
                    .map(|[_, t]| pose_at(&teacher, *t))
                    .collect(),
            }));
        }
        Ok(SessionFigures { furi })
    }
}

fn pose_at(p: &PreparedRecording, frame: usize) -> Pose {
    p.body
        .posture
        .get(frame)
        .copied()
        .unwrap_or([BodyPos::MISSING; Role::COUNT])
}

/// The teacher file of the report's `index`th furi: by position when the report
/// lists one reference per furi, else by name; relative paths tried against the
/// story folder the report names, then the capture folder's.
pub fn reference_file(report: &Report, index: usize, layout: &CaptureLayout) -> Option<PathBuf> {
    let furi = report.furi.get(index)?;
    let refs = &report.story.references;
    let reference = refs
        .get(index)
        .filter(|r| refs.len() == report.furi.len() && r.name == furi.name)
        .or_else(|| refs.iter().find(|r| r.name == furi.name))?;
    let file = Path::new(&reference.file);
    if file.is_absolute() {
        return Some(file.to_path_buf());
    }
    [
        Path::new(&report.story.dir).join(file),
        layout.story_dir(&report.story.name).join(file),
        layout.root.join(file),
    ]
    .into_iter()
    .find(|p| p.is_file())
}

/// Writes the report's CSV and JSON atomically, creating reports/<story>/ if needed.
pub fn write_report(report: &Report, paths: &ReportPaths) -> Result<(), String> {
    let write = |path: &Path, text: String| -> Result<(), String> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("report not written: {}: {e}", dir.display()))?;
        }
        report::write_atomic(path, text.as_bytes())
            .map_err(|e| format!("report not written: {}: {e}", path.display()))
    };
    // The CSV first: the JSON is what says a report is there and current, so once it
    // is, its CSV is too.
    write(&paths.csv, report.furi_csv())?;
    write(&paths.json, report.to_json_compact())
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
    use crate::error::ReadError;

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
        };
        let report = crate::report::Report::from_json(&sample_report_json()).unwrap();
        let e = write_report(&report, &paths).unwrap_err();
        assert!(e.starts_with("report not written: "), "{e}");
        assert!(!e.contains('\n'));
        // And a writable one gets both files, with no temporary left.
        let ok = ReportPaths {
            json: dir.path().join("r/a/t.json"),
            csv: dir.path().join("r/a/t.csv"),
        };
        write_report(&report, &ok).unwrap();
        let names: Vec<String> = std::fs::read_dir(dir.path().join("r/a"))
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        let mut names = names;
        names.sort();
        assert_eq!(names, ["t.csv", "t.json"]);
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
        let report = crate::report::Report::from_json(&sample_report_json()).unwrap();
        assert_eq!(
            reference_file(&report, 0, &layout),
            Some(layout.story_dir("a").join("01.csv"))
        );
        assert_eq!(reference_file(&report, 1, &layout), None);
    }
}
