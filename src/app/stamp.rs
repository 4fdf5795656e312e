//! A file's size and modification time: what tells whether a report is current and
//! whether a file is still being written.

use furi_core::report::Report;
use std::fs::Metadata;
use std::path::Path;
use std::time::UNIX_EPOCH;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FileStamp {
    pub size: u64,
    /// Milliseconds since the Unix epoch; None where the file system has no times.
    pub modified_ms: Option<i64>,
}

impl FileStamp {
    pub fn of_metadata(meta: &Metadata) -> FileStamp {
        let modified_ms = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
            .and_then(|d| i64::try_from(d.as_millis()).ok());
        FileStamp {
            size: meta.len(),
            modified_ms,
        }
    }

    /// The stamp of a file, following a symbolic link to its target.
    pub fn of_path(path: &Path) -> std::io::Result<FileStamp> {
        std::fs::metadata(path).map(|m| FileStamp::of_metadata(&m))
    }

    /// Whether `report` was made from a file with this stamp.
    pub fn matches(&self, report: &Report) -> bool {
        report.session.file_size == self.size && report.session.modified_unix_ms == self.modified_ms
    }

    /// Records this stamp in a report, so that [`FileStamp::matches`] recognises it later.
    pub fn record_in(&self, report: &mut Report) {
        report.session.file_size = self.size;
        report.session.modified_unix_ms = self.modified_ms;
    }
}
