//! The watcher thread: native file events (notify with its debouncer, recursive,
//! close-after-write included) or polling, fed through the readiness rules; it
//! tells the session model which sessions are waiting, ready, current or gone.
//!
//! It only reads the capture folder. It falls back to polling when native events
//! cannot be had, notices the folder disappearing and coming back, and restarts
//! itself after an internal error.

pub mod readiness;
pub mod scan;

use super::config::{DEFAULT_SETTLE, WatchSettings, load_config};
use super::event::{AppEvent, WatchEvent, WatcherMode};
use super::layout::{CaptureLayout, Kind, ReportPaths};
use super::stamp::FileStamp;
use furi_core::report::Report;
use notify_debouncer_full::notify::event::{
    AccessKind, AccessMode, CreateKind, ModifyKind, RenameMode,
};
use notify_debouncer_full::notify::{
    self, EventKind, EventKindMask, RecommendedWatcher, RecursiveMode,
};
use notify_debouncer_full::{
    DebounceEventResult, DebouncedEvent, Debouncer, RecommendedCache, new_debouncer_opt,
};
use readiness::{Decision, Input, Readiness, ReadinessConfig};
use std::collections::{BTreeSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The thread's name; the panic hook knows its panics are caught.
pub const THREAD_NAME: &str = "furi-watch";

/// Polling interval when native events fail and no `--poll` was given.
pub const FALLBACK_POLL: Duration = Duration::from_secs(2);

/// How often the capture folder itself is checked (deleted, replaced).
const HEALTH_INTERVAL: Duration = Duration::from_secs(2);

/// Debounce time of native events.
const DEBOUNCE: Duration = Duration::from_millis(250);

enum Control {
    Fs(DebounceEventResult),
    Stop,
}

/// The running watcher; dropping it does not stop it, `stop` does.
pub struct WatcherHandle {
    control: Sender<Control>,
    thread: Option<JoinHandle<()>>,
}

impl WatcherHandle {
    pub fn stop(mut self) {
        let _ = self.control.send(Control::Stop);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Starts the watcher thread; its events go to `out`.
pub fn spawn(settings: WatchSettings, out: Sender<AppEvent>) -> std::io::Result<WatcherHandle> {
    let (control, rx) = channel();
    let tx = control.clone();
    let thread = std::thread::Builder::new()
        .name(THREAD_NAME.into())
        .spawn(move || supervise(settings, out, tx, rx))?;
    Ok(WatcherHandle {
        control,
        thread: Some(thread),
    })
}

/// Runs the watcher, and runs it again after a panic: the watcher never stops.
fn supervise(
    settings: WatchSettings,
    out: Sender<AppEvent>,
    tx: Sender<Control>,
    rx: Receiver<Control>,
) {
    loop {
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut w = Watcher::new(settings.clone(), out.clone(), tx.clone());
            w.run(&rx)
        }));
        match result {
            Ok(()) => return,
            Err(panic) => {
                let message = super::worker::panic_message(&panic);
                log::error!("watcher panicked: {message}; restarting");
                let event = WatchEvent::Problem(format!(
                    "watcher restarted after an internal error: {message}"
                ));
                if out.send(AppEvent::Watch(event)).is_err() {
                    return;
                }
                std::thread::sleep(Duration::from_secs(1));
            }
        }
    }
}

struct Watcher {
    layout: CaptureLayout,
    settings: WatchSettings,
    out: Sender<AppEvent>,
    tx: Sender<Control>,
    start: Instant,
    readiness: Readiness,
    native: Option<Debouncer<RecommendedWatcher, RecommendedCache>>,
    mode: WatcherMode,
    next_poll: Option<Duration>,
    next_health: Duration,
    root_identity: Option<RootIdentity>,
    root_missing: bool,
    /// The receiver of our events is gone: stop.
    closed: bool,
    /// furi.toml's `[watch] settle`, for native events.
    settle: Duration,
}

impl Watcher {
    fn new(settings: WatchSettings, out: Sender<AppEvent>, tx: Sender<Control>) -> Self {
        let layout = CaptureLayout::new(settings.dir.clone());
        let config = match settings.poll {
            Some(interval) => ReadinessConfig::polling(interval),
            None => ReadinessConfig::native(),
        };
        Watcher {
            readiness: Readiness::new(layout.root.clone(), config),
            layout,
            settings,
            out,
            tx,
            start: Instant::now(),
            native: None,
            mode: WatcherMode::Native,
            next_poll: None,
            next_health: HEALTH_INTERVAL,
            root_identity: None,
            root_missing: false,
            closed: false,
            settle: DEFAULT_SETTLE,
        }
    }

    fn now(&self) -> Duration {
        self.start.elapsed()
    }

    fn send(&mut self, event: WatchEvent) {
        if self.out.send(AppEvent::Watch(event)).is_err() {
            self.closed = true;
        }
    }

    fn run(&mut self, rx: &Receiver<Control>) {
        self.send_config();
        self.send(WatchEvent::Stories(scan::stories(&self.layout)));
        self.start_source();
        self.root_identity = RootIdentity::of(&self.layout.root);
        self.initial_listing();
        while !self.closed {
            let now = self.now();
            let mut wait = self.next_health.saturating_sub(now);
            if let Some(d) = self.readiness.next_deadline() {
                wait = wait.min(d.saturating_sub(now));
            }
            if let Some(p) = self.next_poll {
                wait = wait.min(p.saturating_sub(now));
            }
            match rx.recv_timeout(wait) {
                Ok(Control::Stop) | Err(RecvTimeoutError::Disconnected) => return,
                Ok(Control::Fs(Ok(events))) => {
                    let inputs: Vec<Input> =
                        events.iter().flat_map(|e| self.translate(e)).collect();
                    for input in inputs {
                        self.feed(input);
                    }
                }
                Ok(Control::Fs(Err(errors))) => self.native_errors(errors),
                Err(RecvTimeoutError::Timeout) => {}
            }
            self.timed();
        }
    }

    /// What time alone brings: settled files, stats due, polls, the folder's health.
    fn timed(&mut self) {
        let now = self.now();
        let decisions = self.readiness.tick(now);
        self.apply(decisions);
        for path in self.readiness.stats_due(now) {
            let input =
                match scan::file_entry(&self.layout, &path, self.canonical_root().as_deref()) {
                    Some(found) => Input::Stat(path, found.stamp),
                    None => Input::Removed(path),
                };
            self.feed(input);
        }
        if let Some(p) = self.next_poll
            && now >= p
        {
            let interval = self.poll_interval();
            self.next_poll = Some(now + interval);
            self.apply(vec![Decision::List(self.layout.root.clone())]);
        }
        if now >= self.next_health {
            self.next_health = now + HEALTH_INTERVAL;
            self.check_root();
        }
    }

    /// The stamp of a regular file inside the capture folder; None for anything else.
    fn inside(&self, path: &Path) -> Option<FileStamp> {
        scan::file_entry(&self.layout, path, self.canonical_root().as_deref()).map(|f| f.stamp)
    }

    fn poll_interval(&self) -> Duration {
        match &self.mode {
            WatcherMode::Polling { interval, .. } => *interval,
            WatcherMode::Native => FALLBACK_POLL,
        }
    }

    fn canonical_root(&self) -> Option<PathBuf> {
        self.layout.root.canonicalize().ok()
    }

    fn send_config(&mut self) {
        let loaded = load_config(&self.layout.config_path(), self.settings.markers.as_ref());
        if let Some(e) = &loaded.error {
            log::warn!("{e}");
        }
        self.settle = loaded.config.settle;
        if self.mode == WatcherMode::Native {
            self.readiness.set_config(self.native_readiness());
        }
        self.send(WatchEvent::Config {
            options: Arc::new(loaded.config.options),
            error: loaded.error,
            from_file: loaded.from_file,
            settle: loaded.config.settle,
            students: loaded.config.student_pattern,
        });
    }

    fn native_readiness(&self) -> ReadinessConfig {
        ReadinessConfig {
            settle: self.settle,
            ..ReadinessConfig::native()
        }
    }

    /// Native events unless polling was asked for or native events cannot be had.
    fn start_source(&mut self) {
        self.native = None;
        let mode = match self.settings.poll {
            Some(interval) => WatcherMode::Polling {
                interval,
                reason: None,
            },
            None => match self.start_native() {
                Ok(d) => {
                    self.native = Some(d);
                    self.readiness.set_config(self.native_readiness());
                    WatcherMode::Native
                }
                Err(reason) => {
                    log::warn!(
                        "native file events unavailable ({reason}); polling every {FALLBACK_POLL:?}"
                    );
                    self.readiness
                        .set_config(ReadinessConfig::polling(FALLBACK_POLL));
                    WatcherMode::Polling {
                        interval: FALLBACK_POLL,
                        reason: Some(reason),
                    }
                }
            },
        };
        self.next_poll = match &mode {
            WatcherMode::Polling { interval, .. } => Some(self.now() + *interval),
            WatcherMode::Native => None,
        };
        if self.mode != mode || self.native.is_some() {
            log::info!("watching {} ({})", self.layout.root.display(), mode.label());
        }
        self.mode = mode.clone();
        self.send(WatchEvent::Mode(mode));
    }

    fn start_native(&self) -> Result<Debouncer<RecommendedWatcher, RecommendedCache>, String> {
        let tx = self.tx.clone();
        // The default mask drops close-after-write, the surest sign a file is complete.
        let notify_config = notify::Config::default()
            .with_event_kinds(EventKindMask::CORE | EventKindMask::ACCESS_CLOSE)
            .with_follow_symlinks(false);
        let config = notify_debouncer_full::Config::default()
            .with_timeout(DEBOUNCE)
            .with_notify_config(notify_config);
        let handler = move |result: DebounceEventResult| {
            let _ = tx.send(Control::Fs(result));
        };
        let mut debouncer = new_debouncer_opt::<_, RecommendedWatcher, RecommendedCache>(
            config,
            handler,
            RecommendedCache::new(),
        )
        .map_err(|e| e.to_string())?;
        debouncer
            .watch(&self.layout.root, RecursiveMode::Recursive)
            .map_err(|e| e.to_string())?;
        Ok(debouncer)
    }

    fn native_errors(&mut self, errors: Vec<notify::Error>) {
        let mut fall_back = None;
        for e in &errors {
            log::warn!("file events: {e}");
            if matches!(e.kind, notify::ErrorKind::MaxFilesWatch) {
                fall_back = Some(e.to_string());
            }
        }
        if let Some(reason) = fall_back {
            self.native = None;
            self.readiness
                .set_config(ReadinessConfig::polling(FALLBACK_POLL));
            self.mode = WatcherMode::Polling {
                interval: FALLBACK_POLL,
                reason: Some(reason),
            };
            self.next_poll = Some(self.now());
            let mode = self.mode.clone();
            self.send(WatchEvent::Mode(mode));
        } else if let Some(e) = errors.first() {
            self.send(WatchEvent::Problem(format!(
                "file events: {e}; folder listed again"
            )));
        }
        // Events may have been lost either way.
        self.feed(Input::Rescan);
    }

    /// The folder deleted (and maybe made again), or replaced by another.
    fn check_root(&mut self) {
        let identity = RootIdentity::of(&self.layout.root);
        match identity {
            None if !self.root_missing => {
                self.root_missing = true;
                self.native = None;
                log::warn!("{} is gone", self.layout.root.display());
                self.send(WatchEvent::Notice(format!(
                    "{} is gone; waiting for it",
                    self.layout.root.display()
                )));
                self.feed(Input::Removed(self.layout.root.clone()));
            }
            Some(id) if self.root_missing || self.root_identity != Some(id) => {
                self.root_missing = false;
                self.root_identity = Some(id);
                log::info!("{} is back", self.layout.root.display());
                self.send(WatchEvent::Notice(format!(
                    "{} is back",
                    self.layout.root.display()
                )));
                self.start_source();
                self.send_config();
                self.send(WatchEvent::Stories(scan::stories(&self.layout)));
                self.feed(Input::Rescan);
            }
            _ => {}
        }
    }

    /// The first listing: sessions with a current report are loaded from it, teacher
    /// and config files as they are now are the baseline (no reload for them).
    fn initial_listing(&mut self) {
        let mut problems = Vec::new();
        let found = scan::list(&self.layout, &self.layout.root.clone(), &mut problems);
        for p in problems {
            self.send(WatchEvent::Problem(p));
        }
        for f in &found {
            if !matches!(f.kind, Kind::Session { .. }) {
                let decisions = self
                    .readiness
                    .handle(Input::Accounted(f.path.clone(), f.stamp), self.now());
                self.apply(decisions);
            }
        }
        self.account_current(&found);
        let files = found.into_iter().map(|f| (f.path, f.stamp)).collect();
        self.feed(Input::Listing {
            dir: self.layout.root.clone(),
            files,
        });
        let n = self.readiness.pending().count();
        self.send(WatchEvent::Notice(format!(
            "listed {}",
            self.layout.root.display()
        )));
        log::info!("initial listing: {n} files pending");
    }

    /// Sessions new to the rules whose report is current: loaded, not analysed again.
    fn account_current(&mut self, found: &[scan::Found]) {
        for f in found {
            let Kind::Session { story } = &f.kind else {
                continue;
            };
            if self.readiness.is_tracked(&f.path) {
                continue;
            }
            if let Some(report) = self.current_report(&f.path, story.as_deref(), f.stamp) {
                let now = self.now();
                let _ = self
                    .readiness
                    .handle(Input::Accounted(f.path.clone(), f.stamp), now);
                self.send(WatchEvent::SessionCurrent {
                    path: f.path.clone(),
                    story: story.clone(),
                    stamp: f.stamp,
                    report: Arc::new(report),
                });
            }
        }
    }

    fn current_report(
        &self,
        session: &Path,
        story: Option<&str>,
        stamp: FileStamp,
    ) -> Option<Report> {
        let candidates: Vec<ReportPaths> = match story {
            Some(s) => vec![self.layout.report_paths(session, s)],
            // A session of unknown story may have been matched to any story.
            None => std::fs::read_dir(self.layout.reports_dir())
                .map(|entries| {
                    entries
                        .flatten()
                        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                        .filter_map(|e| {
                            e.file_name()
                                .to_str()
                                .map(|s| self.layout.report_paths(session, s))
                        })
                        .collect()
                })
                .unwrap_or_default(),
        };
        let name = session.file_name()?;
        candidates.into_iter().find_map(|paths| {
            // A report from before furi wrote pages has none: analysed again, it gets one.
            if !paths.html.is_file() {
                return None;
            }
            let text = std::fs::read_to_string(&paths.json).ok()?;
            let report = Report::from_json(&text).ok()?;
            let same_file = Path::new(&report.session.file).file_name() == Some(name);
            (same_file && stamp.matches(&report)).then_some(report)
        })
    }

    /// Native events as inputs of the rules; only paths furi cares about.
    fn translate(&self, event: &DebouncedEvent) -> Vec<Input> {
        if event.need_rescan() {
            return vec![Input::Rescan];
        }
        let paths = &event.paths;
        let Some(first) = paths.first().cloned() else {
            return Vec::new();
        };
        let into = |p: PathBuf| {
            if p.is_dir() {
                Input::FolderAppeared(p)
            } else {
                Input::RenamedInto(p)
            }
        };
        let inputs = match event.kind {
            EventKind::Create(CreateKind::Folder) => vec![Input::FolderAppeared(first)],
            EventKind::Create(_) if first.is_dir() => vec![Input::FolderAppeared(first)],
            EventKind::Create(_) => vec![Input::Written(first)],
            EventKind::Modify(ModifyKind::Name(RenameMode::Both)) => {
                let mut v = vec![Input::Removed(first)];
                v.extend(paths.get(1).cloned().map(into));
                v
            }
            EventKind::Modify(ModifyKind::Name(RenameMode::From)) => vec![Input::Removed(first)],
            EventKind::Modify(ModifyKind::Name(RenameMode::To)) => vec![into(first)],
            EventKind::Modify(ModifyKind::Name(_)) if first.exists() => vec![into(first)],
            EventKind::Modify(ModifyKind::Name(_)) => vec![Input::Removed(first)],
            // chmod and the like change no content.
            EventKind::Modify(ModifyKind::Metadata(_)) => Vec::new(),
            EventKind::Modify(_) if first.is_dir() => Vec::new(),
            EventKind::Modify(_) => vec![Input::Written(first)],
            EventKind::Access(AccessKind::Close(AccessMode::Write)) => vec![Input::Closed(first)],
            EventKind::Remove(_) => vec![Input::Removed(first)],
            EventKind::Access(_) | EventKind::Any | EventKind::Other => Vec::new(),
        };
        inputs.into_iter().filter(|i| self.concerns(i)).collect()
    }

    fn concerns(&self, input: &Input) -> bool {
        match input {
            Input::Removed(_) | Input::Rescan => true,
            Input::FolderAppeared(p) => self.layout.classify(p, true) == Kind::Folder,
            Input::Written(p) | Input::Closed(p) | Input::RenamedInto(p) => {
                !matches!(self.layout.classify(p, false), Kind::Ignored | Kind::Folder)
            }
            _ => true,
        }
    }

    fn feed(&mut self, input: Input) {
        let decisions = self.readiness.handle(input, self.now());
        self.apply(decisions);
    }

    /// Acts on decisions (listing folders feeds more inputs, hence the queue).
    fn apply(&mut self, decisions: Vec<Decision>) {
        let mut queue = VecDeque::from(decisions);
        let mut teachers = BTreeSet::new();
        let mut config = false;
        while let Some(d) = queue.pop_front() {
            match d {
                Decision::Waiting(p) => {
                    if let Kind::Session { story } = self.layout.classify(&p, false) {
                        let stamp = FileStamp::of_path(&p).ok();
                        self.send(WatchEvent::SessionWaiting {
                            path: p,
                            story,
                            stamp,
                        });
                    }
                }
                Decision::Ready(p) => match self.layout.classify(&p, false) {
                    // Only a regular file inside the folder (a link out of it is not followed).
                    Kind::Session { story } => match self.inside(&p) {
                        Some(stamp) => {
                            // Records the stamp the analysis starts from.
                            queue.extend(
                                self.readiness
                                    .handle(Input::Stat(p.clone(), stamp), self.now()),
                            );
                            log::info!("ready: {}", self.layout.display(&p));
                            self.send(WatchEvent::SessionReady {
                                path: p,
                                story,
                                stamp,
                            });
                        }
                        None => queue.extend(self.readiness.handle(Input::Removed(p), self.now())),
                    },
                    Kind::Teacher { story } => {
                        teachers.insert(story);
                    }
                    Kind::Config => config = true,
                    _ => {}
                },
                Decision::Gone(p) => match self.layout.classify(&p, false) {
                    Kind::Session { .. } => {
                        log::info!("gone: {}", self.layout.display(&p));
                        self.send(WatchEvent::SessionGone { path: p });
                    }
                    Kind::Teacher { story } => {
                        teachers.insert(story);
                    }
                    Kind::Config => config = true,
                    _ => {}
                },
                Decision::List(dir) => {
                    let mut problems = Vec::new();
                    let found = scan::list(&self.layout, &dir, &mut problems);
                    for p in problems {
                        self.send(WatchEvent::Problem(p));
                    }
                    self.account_current(&found);
                    let files = found.into_iter().map(|f| (f.path, f.stamp)).collect();
                    queue.extend(
                        self.readiness
                            .handle(Input::Listing { dir, files }, self.now()),
                    );
                }
            }
        }
        if config {
            log::info!("furi.toml changed");
            self.send_config();
        }
        for story in teachers {
            log::info!("teacher folder of '{story}' changed");
            let stories = scan::stories(&self.layout);
            self.send(WatchEvent::Notice(format!(
                "teacher/{story} changed: its sessions are analysed again"
            )));
            self.send(WatchEvent::TeacherChanged { story, stories });
        }
    }
}

/// Which folder the root is, to notice it deleted and made again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct RootIdentity {
    device: u64,
    inode: u64,
}

impl RootIdentity {
    fn of(path: &Path) -> Option<RootIdentity> {
        let meta = std::fs::metadata(path).ok()?;
        if !meta.is_dir() {
            return None;
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            Some(RootIdentity {
                device: meta.dev(),
                inode: meta.ino(),
            })
        }
        #[cfg(not(unix))]
        {
            Some(RootIdentity {
                device: 0,
                inode: 0,
            })
        }
    }
}
