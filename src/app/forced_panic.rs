//! Panics on request, for the tests of what a panic leaves behind: the terminal
//! restored, the reports already written intact, a worker's panic kept to its
//! session's row. Only in debug builds (what `cargo test` builds); a release binary
//! never reads the variable.
//!
//! `FURI_FORCE_PANIC=ui:N` panics on the UI thread once N reports are written;
//! `FURI_FORCE_PANIC=worker:NAME` panics in the analysis of the session file NAME.

use super::event::{AppEvent, Outcome, WorkerEvent};
use std::path::Path;

const VARIABLE: &str = "FURI_FORCE_PANIC";

#[derive(Clone, Debug, PartialEq)]
enum Request {
    UiAfterReports(usize),
    WorkerOn(String),
}

fn parse(text: &str) -> Option<Request> {
    let (site, arg) = text.split_once(':')?;
    match site {
        "ui" => arg.parse().ok().map(Request::UiAfterReports),
        "worker" => Some(Request::WorkerOn(arg.to_string())),
        _ => None,
    }
}

fn request() -> Option<Request> {
    if !cfg!(debug_assertions) {
        return None;
    }
    parse(&std::env::var(VARIABLE).ok()?)
}

/// Counts the reports written as the UI thread sees them, and panics at the count asked for.
#[derive(Debug, Default)]
pub struct UiTrigger {
    after: Option<usize>,
    written: usize,
}

impl UiTrigger {
    pub fn from_env() -> Self {
        match request() {
            Some(Request::UiAfterReports(n)) => UiTrigger {
                after: Some(n),
                written: 0,
            },
            _ => UiTrigger::default(),
        }
    }

    pub fn observe(&mut self, event: &AppEvent) {
        let Some(after) = self.after else { return };
        if let AppEvent::Worker(WorkerEvent::Finished {
            outcome: Outcome::Analysed {
                write_error: None, ..
            },
            ..
        }) = event
        {
            self.written += 1;
        }
        if self.written >= after {
            panic!(
                "forced by {VARIABLE} after {} reports written",
                self.written
            );
        }
    }
}

/// Panics if the analysis of `session` was asked to.
pub fn in_worker(session: &Path) {
    if let Some(Request::WorkerOn(name)) = request()
        && session.file_name().is_some_and(|n| n == name.as_str())
    {
        panic!("forced by {VARIABLE} in the analysis of {name}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_are_read_from_the_variable_s_text() {
        assert_eq!(parse("ui:3"), Some(Request::UiAfterReports(3)));
        assert_eq!(
            parse("worker:take1.csv"),
            Some(Request::WorkerOn("take1.csv".into()))
        );
        assert_eq!(parse("ui:three"), None);
        assert_eq!(parse("elsewhere:1"), None);
        assert_eq!(parse(""), None);
    }

    #[test]
    fn the_ui_trigger_fires_at_the_count_of_reports_written() {
        let written = |write_error: Option<String>| {
            AppEvent::Worker(WorkerEvent::Finished {
                job: super::super::event::JobId(1),
                outcome: Outcome::Analysed {
                    report: crate::app::sessions::tests::report(),
                    story: "fuji_musume".into(),
                    write_error,
                },
            })
        };
        let mut trigger = UiTrigger {
            after: Some(2),
            written: 0,
        };
        trigger.observe(&written(None));
        trigger.observe(&written(Some("read-only".into())));
        trigger.observe(&AppEvent::Fatal("not a report".into()));
        assert_eq!(trigger.written, 1);
        let fired = std::panic::catch_unwind(move || trigger.observe(&written(None)));
        assert!(fired.is_err());
        let mut unarmed = UiTrigger::default();
        unarmed.observe(&written(None));
        assert_eq!(unarmed.written, 0);
    }
}
