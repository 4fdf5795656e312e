//! The live app without a terminal, for the fault and load tests: the runtime
//! (watcher and workers) and the TUI's state driven by the same loop as the TUI's
//! (block on the channel, handle a batch of at most 256 events, draw once, tick),
//! drawing into ratatui's TestBackend. Tests look at the state through a mutex and
//! send keys through the runtime's channel.

use super::samples;
use furi::app::config::WatchSettings;
use furi::app::event::{AppEvent, Outcome, WatchEvent, WorkerEvent};
use furi::app::layout::CaptureLayout;
use furi::app::runtime::Runtime;
use furi::app::sessions::{Status, WriteState};
use furi::app::tui::state::App;
use furi::app::tui::ui;
use furi::report::Report;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::collections::BTreeMap;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, Sender, TryRecvError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a test waits for something before it fails.
pub(crate) const WAIT: Duration = Duration::from_secs(90);

/// What happened, per session path, as the loop saw it.
#[derive(Default, Debug)]
pub(crate) struct Log {
    pub ready: BTreeMap<PathBuf, usize>,
    pub started: BTreeMap<PathBuf, usize>,
    pub analysed: BTreeMap<PathBuf, usize>,
    pub failed: BTreeMap<PathBuf, Vec<String>>,
    pub write_errors: Vec<String>,
    pub written_after_retry: usize,
    /// When each key event was handled, in order.
    pub keys_handled: Vec<Instant>,
    pub problems: Vec<String>,
    /// Longest time one batch of events plus its draw took on the loop.
    pub longest_batch: Duration,
}

pub(crate) struct Live {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    pub app: Arc<Mutex<App>>,
    pub log: Arc<Mutex<Log>>,
    pub sender: Sender<AppEvent>,
}

impl Live {
    pub(crate) fn start(settings: WatchSettings) -> Live {
        let stop = Arc::new(AtomicBool::new(false));
        let layout = CaptureLayout::new(settings.dir.clone());
        let app = Arc::new(Mutex::new(App::new(
            layout,
            settings.dir.display().to_string(),
        )));
        let log = Arc::new(Mutex::new(Log::default()));
        let (tx, rx) = std::sync::mpsc::channel();
        let (s, a, l) = (stop.clone(), app.clone(), log.clone());
        let thread = std::thread::spawn(move || {
            let mut runtime = Runtime::start(&settings).expect("the runtime starts");
            tx.send(runtime.sender()).unwrap();
            event_loop(&mut runtime, &a, &l, &s);
            runtime.stop(true);
        });
        let sender = rx.recv().expect("the runtime started");
        Live {
            stop,
            thread: Some(thread),
            app,
            log,
            sender,
        }
    }

    pub(crate) fn app(&self) -> MutexGuard<'_, App> {
        self.app.lock().unwrap()
    }

    pub(crate) fn log(&self) -> MutexGuard<'_, Log> {
        self.log.lock().unwrap()
    }

    /// Waits (bounded) until `ok` holds of the app.
    #[track_caller]
    pub(crate) fn wait_until(&self, what: &str, ok: impl Fn(&App) -> bool) {
        let start = Instant::now();
        loop {
            if ok(&self.app()) {
                return;
            }
            if start.elapsed() > WAIT {
                let rows = rows(&self.app());
                panic!("{what}: not after {WAIT:?}; rows {rows:#?}");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The screen as text, at a size.
    pub(crate) fn screen(&self, width: u16, height: u16) -> String {
        let mut app = self.app();
        app.size = (width, height);
        let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
        terminal.draw(|f| ui::draw(&app, f)).unwrap();
        terminal.backend().to_string()
    }

    pub(crate) fn stop(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.join().expect("the loop thread ends cleanly");
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// A session's row, as text.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Row {
    pub name: String,
    pub status: String,
    pub report_size: Option<u64>,
    pub unwritten: bool,
}

/// Whether the app lists exactly `count` sessions and each is done or an error.
pub(crate) fn settled(app: &App, count: usize) -> bool {
    let r = rows(app);
    r.len() == count
        && r.iter()
            .all(|r| r.status == "done" || r.status.starts_with("error"))
}

pub(crate) fn rows(app: &App) -> Vec<Row> {
    app.sessions
        .sorted()
        .into_iter()
        .map(|s| Row {
            name: s.name.clone(),
            status: match &s.status {
                Status::Waiting => "waiting".into(),
                Status::Queued => "queued".into(),
                Status::Analysing(_) => "analysing".into(),
                Status::Done => "done".into(),
                Status::Error(e) => format!("error: {e}"),
            },
            report_size: s.report.as_ref().map(|r| r.session.file_size),
            unwritten: matches!(s.write, WriteState::Failed { .. }),
        })
        .collect()
}

pub(crate) fn row<'a>(rows: &'a [Row], name: &str) -> Option<&'a Row> {
    rows.iter().find(|r| r.name == name)
}

/// The TUI's loop, drawing into a TestBackend.
fn event_loop(runtime: &mut Runtime, app: &Mutex<App>, log: &Mutex<Log>, stop: &AtomicBool) {
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    while !stop.load(Ordering::Relaxed) {
        let now = runtime.now();
        let mut wait = Duration::from_millis(100);
        if let Some(d) = app.lock().unwrap().sessions.next_deadline() {
            wait = wait.min(d.saturating_sub(now));
        }
        let mut next = match runtime.events.recv_timeout(wait) {
            Ok(e) => Some(e),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => return,
        };
        let batch_start = Instant::now();
        let mut handled = 0;
        let mut app = app.lock().unwrap();
        while let Some(event) = next.take() {
            record(&app, &event, &mut log.lock().unwrap());
            runtime.observe(&event);
            let effects = app.handle(event, runtime.now());
            runtime.apply(effects);
            handled += 1;
            if handled >= 256 {
                break;
            }
            next = match runtime.events.try_recv() {
                Ok(e) => Some(e),
                Err(TryRecvError::Empty) => None,
                Err(TryRecvError::Disconnected) => return,
            };
        }
        let effects = app.sessions.tick(runtime.now());
        runtime.apply(effects);
        if handled > 0 {
            terminal.draw(|f| ui::draw(&app, f)).unwrap();
            let took = batch_start.elapsed();
            let mut log = log.lock().unwrap();
            log.longest_batch = log.longest_batch.max(took);
        }
    }
}

fn record(app: &App, event: &AppEvent, log: &mut Log) {
    let path_of = |job| {
        app.sessions
            .sorted()
            .into_iter()
            .find(|s| s.job == Some(job))
            .map(|s| s.path.clone())
    };
    match event {
        AppEvent::Watch(WatchEvent::SessionReady { path, .. }) => {
            *log.ready.entry(path.clone()).or_default() += 1;
        }
        AppEvent::Watch(WatchEvent::Problem(p)) => log.problems.push(p.clone()),
        AppEvent::Worker(WorkerEvent::Started { job }) => {
            if let Some(p) = path_of(*job) {
                *log.started.entry(p).or_default() += 1;
            }
        }
        AppEvent::Worker(WorkerEvent::Finished { job, outcome }) => {
            let Some(p) = path_of(*job) else { return };
            match outcome {
                Outcome::Analysed { write_error, .. } => {
                    *log.analysed.entry(p).or_default() += 1;
                    log.write_errors.extend(write_error.clone());
                }
                Outcome::Failed(reason) => log.failed.entry(p).or_default().push(reason.clone()),
                Outcome::Cancelled | Outcome::Gone | Outcome::Unsettled { .. } => {}
            }
        }
        AppEvent::Worker(WorkerEvent::Written { error: None, .. }) => log.written_after_retry += 1,
        AppEvent::Input(_) => log.keys_handled.push(Instant::now()),
        _ => {}
    }
}

/// A capture folder made from the bundled samples: the teacher folders and, under
/// `sessions/`, nothing (tests drop sessions in).
pub(crate) fn capture_folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_tree(&samples().join("teacher"), &dir.path().join("teacher"));
    std::fs::create_dir_all(dir.path().join("sessions/fuji_musume")).unwrap();
    dir
}

/// A sample session's bytes.
pub(crate) fn sample_session(story: &str, name: &str) -> Vec<u8> {
    std::fs::read(samples().join("sessions").join(story).join(name)).unwrap()
}

pub(crate) fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// Writes a file the way capture software finishing a take does: to a temporary
/// name, then renamed into place (one complete file appears).
pub(crate) fn drop_in(path: &Path, bytes: &[u8]) {
    let part = path.with_extension("csv.part");
    std::fs::write(&part, bytes).unwrap();
    std::fs::rename(&part, path).unwrap();
}

/// Everything that says a file or folder was written: type, size, mode, modification
/// time and a hash of the bytes, for every entry outside reports/. A folder's entry
/// includes its modification time, so a file created and removed again shows too.
pub(crate) fn fingerprint(dir: &Path) -> BTreeMap<PathBuf, String> {
    fn hash(bytes: &[u8]) -> u64 {
        // FNV-1a: enough to see a change.
        bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
        })
    }
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p == dir.join("reports") {
                continue;
            }
            let m = std::fs::symlink_metadata(&p).unwrap();
            let mut line = format!(
                "{:?} {} {:o} {}.{}",
                m.file_type(),
                m.len(),
                m.mode(),
                m.mtime(),
                m.mtime_nsec()
            );
            if m.is_dir() {
                stack.push(p.clone());
            } else if m.is_file() {
                line.push_str(&format!(" {:x}", hash(&std::fs::read(&p).unwrap())));
            }
            out.insert(p.strip_prefix(dir).unwrap().to_path_buf(), line);
        }
    }
    out
}

/// The report furi wrote for a session of `story`.
pub(crate) fn report_on_disk(dir: &Path, story: &str, stem: &str) -> Option<Report> {
    let text =
        std::fs::read_to_string(dir.join("reports").join(story).join(format!("{stem}.json")))
            .ok()?;
    Report::from_json(&text).ok()
}

/// Resident memory and open file descriptors of this process (Linux /proc).
pub(crate) fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}

pub(crate) fn open_fds() -> usize {
    std::fs::read_dir("/proc/self/fd").unwrap().count()
}
