//! How the process asks the system allocator for memory.
//!
//! glibc's malloc raises its mmap threshold each time a large block is freed (up to
//! 32 MiB), so once a recording's first buffers are freed, the next ones of the same
//! size come from the heap, and what is freed there stays with the process. The
//! watcher, which runs for a day of sessions, keeps a low fixed threshold: every
//! large buffer gets a mapping of its own, given back to the system when it is
//! freed, so that its peak is what is alive at once. A command that runs once and
//! exits takes its large buffers from the heap instead (a fixed threshold at glibc's
//! highest): freed buffers are used again rather than mapped anew and faulted in,
//! and what the heap keeps is given back at exit. On the 3-minute workload `furi
//! analyze` ran 0.87 times as long so, and its peak was 1 MiB lower, not higher:
//! blocks from the heap are not rounded up to pages.

/// What the process is run for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Run {
    /// The watcher and its TUI: sessions come and go for hours.
    LongLived,
    /// One command over its files, then exit.
    Once,
}

/// Large blocks (a marker trajectory of a few seconds and up) get their own mapping
/// in a long-lived process,
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const LONG_LIVED_MMAP_THRESHOLD_BYTES: libc::c_int = 128 * 1024;
/// and come from the heap, up to glibc's largest threshold, in one that runs once.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const ONCE_MMAP_THRESHOLD_BYTES: libc::c_int = 32 * 1024 * 1024;

/// Sets how large blocks are asked for, for a process `run` so; called first thing
/// in main, before any other thread exists.
pub(crate) fn allocate_for(run: Run) {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        let threshold = match run {
            Run::LongLived => LONG_LIVED_MMAP_THRESHOLD_BYTES,
            Run::Once => ONCE_MMAP_THRESHOLD_BYTES,
        };
        // SAFETY: mallopt only sets a malloc parameter; it is called before any
        // other thread exists.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, threshold);
        }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    let _ = run;
}
