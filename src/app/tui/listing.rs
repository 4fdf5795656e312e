//! Which sessions the list shows and in what order: a filter typed after `/`
//! (words that must all be found in the session's story, student, take, file name
//! or status), a sort by time, score or name, and errors first on request.

use crate::app::sessions::{Session, Status};
use furi_core::students::{StemPattern, TakeName, take_name_with};

/// What the list is sorted by.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SortKey {
    /// Newest first (by modification time).
    #[default]
    Time,
    /// Highest score first; sessions without one last.
    Score,
    /// By story, then name.
    Name,
}

impl SortKey {
    pub fn next(self) -> SortKey {
        match self {
            SortKey::Time => SortKey::Score,
            SortKey::Score => SortKey::Name,
            SortKey::Name => SortKey::Time,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SortKey::Time => "newest",
            SortKey::Score => "score",
            SortKey::Name => "name",
        }
    }
}

/// The student and take a session's file names.
pub fn take_of(session: &Session, pattern: Option<&StemPattern>) -> TakeName {
    let stem = session
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    take_name_with(&stem, pattern)
}

/// The words a filter can match for a session, lower case.
fn words(session: &Session, pattern: Option<&StemPattern>) -> Vec<String> {
    let take = take_of(session, pattern);
    let mut words = vec![
        session.name.clone(),
        session.story().unwrap_or_default().to_string(),
        take.student,
        take.take,
        status_word(session).to_string(),
    ];
    if session
        .report
        .as_ref()
        .is_some_and(|r| !r.warnings.is_empty())
    {
        words.push("warning".into());
    }
    words.into_iter().map(|w| w.to_lowercase()).collect()
}

/// The status as one word, for the filter.
pub fn status_word(session: &Session) -> &'static str {
    match session.status {
        Status::Waiting => "waiting",
        Status::Queued => "queued",
        Status::Analysing(_) => "analysing",
        Status::Done => "done",
        Status::Error(_) => "error",
    }
}

/// Whether every word of the filter is found in one of the session's words.
pub fn matches(session: &Session, filter: &str, pattern: Option<&StemPattern>) -> bool {
    let terms: Vec<String> = filter.split_whitespace().map(str::to_lowercase).collect();
    if terms.is_empty() {
        return true;
    }
    let words = words(session, pattern);
    terms
        .iter()
        .all(|t| words.iter().any(|w| w.contains(t.as_str())))
}

/// `rows` (newest first, as the model gives them) in the order asked for; stable, so
/// that equal keys stay newest first.
pub fn arrange(rows: &mut [&Session], sort: SortKey, errors_first: bool) {
    match sort {
        SortKey::Time => {}
        SortKey::Score => rows.sort_by(|a, b| {
            let score = |s: &Session| s.report.as_ref().map(|r| r.summary.score);
            match (score(a), score(b)) {
                (Some(x), Some(y)) => y.total_cmp(&x),
                (Some(_), None) => std::cmp::Ordering::Less,
                (None, Some(_)) => std::cmp::Ordering::Greater,
                (None, None) => std::cmp::Ordering::Equal,
            }
        }),
        SortKey::Name => {
            rows.sort_by(|a, b| (a.story(), a.name.as_str()).cmp(&(b.story(), b.name.as_str())))
        }
    }
    if errors_first {
        rows.sort_by_key(|s| !matches!(s.status, Status::Error(_)));
    }
}
