//! A gate the analysis lane waits at before each analysis, while it is closed.
//!
//! Tests close it to hold a session in "analysing" and queue others behind it, so
//! that what they check (a file changed, removed or replaced while queued or being
//! analysed) does not depend on how long an analysis takes on the machine. The
//! watcher started from the command line has none.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Duration;

#[derive(Clone, Debug, Default)]
pub struct WorkerGate {
    shared: Arc<(Mutex<bool>, Condvar)>,
}

/// How often a held analysis looks at its cancel flag.
const CANCEL_CHECK: Duration = Duration::from_millis(20);

impl WorkerGate {
    /// A gate that holds analyses until `open` is called.
    pub fn closed() -> Self {
        let gate = WorkerGate::default();
        gate.set_closed(true);
        gate
    }

    pub fn open(&self) {
        self.set_closed(false);
    }

    pub fn close(&self) {
        self.set_closed(true);
    }

    fn set_closed(&self, closed: bool) {
        let (lock, wake) = &*self.shared;
        *lock.lock().unwrap_or_else(PoisonError::into_inner) = closed;
        wake.notify_all();
    }

    /// Waits while the gate is closed, or until `cancel` is set.
    pub fn pass(&self, cancel: &AtomicBool) {
        let (lock, wake) = &*self.shared;
        let mut closed = lock.lock().unwrap_or_else(PoisonError::into_inner);
        while *closed && !cancel.load(Ordering::Relaxed) {
            closed = wake
                .wait_timeout(closed, CANCEL_CHECK)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn a_closed_gate_holds_until_opened() {
        let gate = WorkerGate::closed();
        let cancel = AtomicBool::new(false);
        let opener = {
            let gate = gate.clone();
            std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(100));
                gate.open();
            })
        };
        let start = Instant::now();
        gate.pass(&cancel);
        assert!(start.elapsed() >= Duration::from_millis(100));
        opener.join().unwrap();
    }

    #[test]
    fn a_cancelled_analysis_is_not_held() {
        let gate = WorkerGate::closed();
        let cancel = AtomicBool::new(true);
        gate.pass(&cancel);
        let open = WorkerGate::default();
        open.pass(&AtomicBool::new(false));
    }
}
