//! How the process asks the system allocator for memory.
//!
//! glibc's malloc raises its mmap threshold each time a large block is freed (up to
//! 32 MiB), so once a recording's first buffers are freed, the next ones of the same
//! size come from the heap, and what is freed there stays with the process. A fixed
//! threshold keeps every large buffer in a mapping of its own, given back to the
//! system when it is freed: the process's peak is then what is alive at once, for one
//! `furi analyze` as for a day of sessions in the watcher.

/// Large blocks (a marker trajectory of a few seconds and up) get their own mapping.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const MMAP_THRESHOLD_BYTES: libc::c_int = 128 * 1024;

pub(crate) fn give_freed_buffers_back() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a malloc parameter; it is called first thing in main,
    // before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES);
    }
}
