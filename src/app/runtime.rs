//! Wiring: one channel into the event loop, the watcher and worker threads feeding
//! it, and the effects of the model carried out. The TUI and the headless runner
//! share it.

use super::config::WatchSettings;
use super::event::{AppEvent, Effect};
use super::layout::CaptureLayout;
use super::sessions::Sessions;
use super::watch::{self, WatcherHandle};
use super::worker::Workers;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::{Duration, Instant};

pub struct Runtime {
    pub events: Receiver<AppEvent>,
    sender: Sender<AppEvent>,
    workers: Workers,
    watcher: WatcherHandle,
    start: Instant,
}

impl Runtime {
    /// Starts the workers and the watcher on the settings' folder.
    pub fn start(settings: &WatchSettings) -> std::io::Result<Runtime> {
        if !settings.dir.is_dir() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!(
                    "{}: not a folder (a capture folder has teacher/ and sessions/)",
                    settings.dir.display()
                ),
            ));
        }
        let (sender, events) = channel();
        let workers = Workers::spawn(sender.clone(), settings.gate.clone())?;
        let watcher = watch::spawn(settings.clone(), sender.clone())?;
        Ok(Runtime {
            events,
            sender,
            workers,
            watcher,
            start: Instant::now(),
        })
    }

    /// A sender into the event loop (for the terminal input thread).
    pub fn sender(&self) -> Sender<AppEvent> {
        self.sender.clone()
    }

    /// Time since the start, the clock the model is driven by.
    pub fn now(&self) -> Duration {
        self.start.elapsed()
    }

    pub fn apply(&mut self, effects: Vec<Effect>) {
        for e in effects {
            self.workers.apply(e);
        }
    }

    pub fn observe(&mut self, event: &AppEvent) {
        if let AppEvent::Worker(w) = event {
            self.workers.observe(w);
        }
    }

    /// Stops the watcher and the workers, waiting for the job in hand when `wait`.
    pub fn stop(self, wait: bool) {
        self.watcher.stop();
        self.workers.stop(wait);
    }
}

/// Feeds one event to the session model; what it gives back is to be applied.
pub fn dispatch(sessions: &mut Sessions, event: AppEvent, now: Duration) -> Vec<Effect> {
    match event {
        AppEvent::Watch(w) => sessions.on_watch(w, now),
        AppEvent::Worker(w) => sessions.on_worker(w, now),
        AppEvent::Input(_) | AppEvent::Fatal(_) => Vec::new(),
    }
}

/// Watches and analyses without a terminal until `stop` is set: reports are written
/// exactly as the TUI writes them.
///
/// `observe` sees every event before the model does (tests follow the run with it).
pub fn run_headless(
    settings: &WatchSettings,
    stop: &AtomicBool,
    observe: &mut dyn FnMut(&AppEvent),
) -> std::io::Result<()> {
    let mut runtime = Runtime::start(settings)?;
    let mut sessions = Sessions::new(CaptureLayout::new(settings.dir.clone()));
    while !stop.load(Ordering::Relaxed) {
        let now = runtime.now();
        // Wakes now and then to see `stop`; the TUI blocks instead.
        let mut wait = Duration::from_millis(200);
        if let Some(d) = sessions.next_deadline() {
            wait = wait.min(d.saturating_sub(now));
        }
        match runtime.events.recv_timeout(wait) {
            Ok(event) => {
                observe(&event);
                runtime.observe(&event);
                let effects = dispatch(&mut sessions, event, runtime.now());
                runtime.apply(effects);
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        let effects = sessions.tick(runtime.now());
        runtime.apply(effects);
    }
    runtime.stop(true);
    Ok(())
}
