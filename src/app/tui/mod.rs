//! The terminal UI: state (`state`), pure drawing (`ui`, `widgets`), and here the
//! event loop. One channel brings watcher, worker and key events; the loop blocks on
//! it (no busy loop) and redraws only after events. The terminal is restored on quit,
//! on error and on a panic.

pub mod listing;
pub mod state;
pub mod theme;
pub mod ui;
pub mod widgets;

use super::config::WatchSettings;
use super::event::AppEvent;
use super::layout::CaptureLayout;
use super::runtime::Runtime;
use super::{forced_panic, watch, worker};
use ratatui::DefaultTerminal;
use state::App;
use std::sync::mpsc::{RecvTimeoutError, Sender, TryRecvError};

/// The terminal input thread; its panics are caught and end the TUI cleanly.
pub const INPUT_THREAD: &str = "furi-input";

/// Events handled between two redraws at most (a burst of 200 new sessions is drawn
/// once, not 200 times, and keys still get through).
const BATCH: usize = 256;

/// Runs the TUI on the settings' folder until the operator quits.
pub fn run(settings: &WatchSettings, dir_label: String) -> std::io::Result<()> {
    let mut runtime = Runtime::start(settings)?;
    let mut app = App::new(CaptureLayout::new(settings.dir.clone()), dir_label);
    app.colors = theme::ColorMode::from_env();
    let mut terminal = ratatui::try_init()?;
    install_panic_hook();
    let result = (|| {
        let size = terminal.size()?;
        app.size = (size.width, size.height);
        spawn_input(runtime.sender())?;
        event_loop(&mut terminal, &mut app, &mut runtime)
    })();
    ratatui::restore();
    // Reports are written atomically: nothing half-written is left by not waiting.
    runtime.stop(false);
    match (result, app.fatal) {
        (Err(e), _) => Err(e),
        (Ok(()), Some(reason)) => Err(std::io::Error::other(reason)),
        (Ok(()), None) => Ok(()),
    }
}

fn event_loop(
    terminal: &mut DefaultTerminal,
    app: &mut App,
    runtime: &mut Runtime,
) -> std::io::Result<()> {
    let mut dirty = true;
    let mut forced_panic = forced_panic::UiTrigger::from_env();
    while !app.quit {
        if dirty {
            terminal.draw(|frame| ui::draw(app, frame))?;
            dirty = false;
        }
        let now = runtime.now();
        let first = match app.sessions.next_deadline() {
            Some(deadline) => match runtime.events.recv_timeout(deadline.saturating_sub(now)) {
                Ok(e) => Some(e),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => return Err(stopped()),
            },
            None => Some(runtime.events.recv().map_err(|_| stopped())?),
        };
        let mut next = first;
        let mut handled = 0;
        while let Some(event) = next.take() {
            runtime.observe(&event);
            forced_panic.observe(&event);
            let effects = app.handle(event, runtime.now());
            runtime.apply(effects);
            dirty = true;
            handled += 1;
            if handled >= BATCH || app.quit {
                break;
            }
            next = match runtime.events.try_recv() {
                Ok(e) => Some(e),
                Err(TryRecvError::Empty) => None,
                Err(TryRecvError::Disconnected) => return Err(stopped()),
            };
        }
        let effects = app.sessions.tick(runtime.now());
        if !effects.is_empty() {
            runtime.apply(effects);
            dirty = true;
        }
    }
    Ok(())
}

fn stopped() -> std::io::Error {
    std::io::Error::other("the watcher and workers stopped (see the log)")
}

fn spawn_input(tx: Sender<AppEvent>) -> std::io::Result<()> {
    std::thread::Builder::new()
        .name(INPUT_THREAD.into())
        .spawn(move || {
            let result = std::panic::catch_unwind(|| {
                loop {
                    match ratatui::crossterm::event::read() {
                        Ok(event) => {
                            if tx.send(AppEvent::Input(event)).is_err() {
                                return None;
                            }
                        }
                        Err(e) => return Some(format!("terminal input failed: {e}")),
                    }
                }
            });
            let reason = match result {
                Ok(reason) => reason,
                Err(panic) => Some(format!(
                    "terminal input panicked: {}",
                    worker::panic_message(&panic)
                )),
            };
            if let Some(reason) = reason {
                log::error!("{reason}");
                let _ = tx.send(AppEvent::Fatal(reason));
            }
        })?;
    Ok(())
}

/// Panics in the worker, watcher and input threads are caught there (the session
/// shows an error, the watcher restarts, the TUI stops cleanly): they are only
/// logged. Any other panic restores the terminal first (ratatui's hook) and then
/// prints as usual.
fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let thread = std::thread::current();
        let name = thread.name().unwrap_or("");
        log::error!("panic in thread '{name}': {info}");
        let caught = name.starts_with(worker::THREAD_PREFIX)
            || name == watch::THREAD_NAME
            || name == INPUT_THREAD;
        if !caught {
            previous(info);
        }
    }));
}
