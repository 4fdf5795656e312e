//! The report files of a session in `reports/`: its CSV, its page and its JSON, each
//! written atomically, and the page of its student, made again from the reports of
//! that student's takes on disk (so that it holds takes analysed in earlier runs).

use super::layout::{CaptureLayout, ReportPaths};
use furi_core::analysis::Options;
use furi_core::page::{self, PageInput, StudentTake};
use furi_core::report::{self, Report};
use furi_core::skeleton::SessionFigures;
use furi_core::students::take_name;
use std::path::{Component, Path, PathBuf};

/// Writes the report's CSV, page and JSON atomically, creating reports/<story>/ if
/// needed. The JSON last: it is what says a report is there and current, so once it
/// is, its CSV and page are too.
pub fn write_report(report: &Report, paths: &ReportPaths, page: &str) -> Result<(), String> {
    write(&paths.csv, report.furi_csv().as_bytes())?;
    write(&paths.html, page.as_bytes())?;
    write(&paths.json, report.to_json_compact().as_bytes())
}

/// One file of a report, atomically, its folder made if needed; the error as the
/// session's row shows it.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("report not written: {}: {e}", dir.display()))?;
    }
    report::write_atomic(path, bytes)
        .map_err(|e| format!("report not written: {}: {e}", path.display()))
}

/// The story a session's reports are filed under.
fn story_of(report: &Report, paths: &ReportPaths, layout: &CaptureLayout) -> String {
    paths
        .html
        .strip_prefix(layout.reports_dir())
        .ok()
        .and_then(|p| p.components().next())
        .and_then(|c| c.as_os_str().to_str())
        .map_or_else(|| report.story.name.clone(), str::to_string)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The session's page, linked to its student's page. A figure that cannot be drawn
/// (a bug, never the data's doing) leaves a page that says so, and the report's
/// other files are written all the same.
pub fn session_page(
    report: &Report,
    options: &Options,
    figures: Result<&SessionFigures, &str>,
    layout: &CaptureLayout,
    paths: &ReportPaths,
) -> String {
    let story = story_of(report, paths, layout);
    let student = take_name(&stem(&paths.html)).student;
    let href = relative_href(&paths.html, &layout.student_page(&story, &student));
    let drawn = page::session_page(&PageInput {
        report,
        options,
        figures,
        student_page: Some(&href),
    });
    drawn.unwrap_or_else(|e| {
        log::error!("{}: {e}", layout.display(&paths.html));
        page::failed_page(report, &e.to_string())
    })
}

/// Makes the page of the student of the session whose report is at `paths` again,
/// from every report of that student's takes of the story; its path.
pub fn write_student_page(
    report: &Report,
    layout: &CaptureLayout,
    paths: &ReportPaths,
) -> Result<PathBuf, String> {
    let story = story_of(report, paths, layout);
    let student = take_name(&stem(&paths.html)).student;
    let target = layout.student_page(&story, &student);
    let takes = takes_of(&layout.story_reports_dir(&story), &student);
    let entries: Vec<StudentTake> = takes
        .iter()
        .map(|t| StudentTake {
            label: t.label.clone(),
            href: relative_href(&target, &t.json.with_extension("html")),
            report: &t.report,
        })
        .collect();
    let html = page::student_page(&student, &story, &entries).map_err(|e| e.to_string())?;
    write(&target, html.as_bytes())?;
    Ok(target)
}

struct TakeReport {
    json: PathBuf,
    label: String,
    /// Sub-folders below the story's reports folder (a day, say), then the take's
    /// number: the order takes are shown in.
    order: (String, Option<u64>),
    report: Report,
}

/// Every report of the student's takes under a story's reports folder (sub-folders
/// too: takes of several days), by folder and take number (the operator's own
/// order, which copying files does not change), then in the order recorded. Reports
/// that cannot be read are left out.
fn takes_of(story_dir: &Path, student: &str) -> Vec<TakeReport> {
    let mut takes: Vec<TakeReport> = walkdir::WalkDir::new(story_dir)
        .follow_links(false)
        .max_depth(16)
        .into_iter()
        .filter_entry(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .flatten()
        .filter(|e| e.file_type().is_file())
        .map(|e| e.into_path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .filter(|p| take_name(&stem(p)).student == student)
        .filter_map(|json| {
            let report = Report::from_json(&std::fs::read_to_string(&json).ok()?).ok()?;
            let rel = json.strip_prefix(story_dir).ok()?;
            let name = take_name(&stem(&json));
            let folder = rel.parent().map(slashed).unwrap_or_default();
            let label = if folder.is_empty() {
                name.take.clone()
            } else {
                format!("{folder}/{}", name.take)
            };
            Some(TakeReport {
                json,
                label,
                order: (folder, name.number()),
                report,
            })
        })
        .collect();
    takes.sort_by(|a, b| {
        let when = |t: &TakeReport| t.report.session.modified_unix_ms.unwrap_or(i64::MAX);
        a.order
            .cmp(&b.order)
            .then_with(|| when(a).cmp(&when(b)))
            .then_with(|| a.label.cmp(&b.label))
    });
    takes
}

/// A relative path with `/` between its parts.
fn slashed(path: &Path) -> String {
    path.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// The link from the page at `from` to the file at `to`: a relative URL, so that
/// the reports folder can be moved or mailed whole.
pub fn relative_href(from: &Path, to: &Path) -> String {
    let from_dir: Vec<Component> = from
        .parent()
        .map_or(Vec::new(), |p| p.components().collect());
    let to_parts: Vec<Component> = to.components().collect();
    let common = from_dir
        .iter()
        .zip(&to_parts)
        .take_while(|(a, b)| a == b)
        .count();
    let ups = std::iter::repeat_n("..".to_string(), from_dir.len() - common);
    let downs = to_parts[common..]
        .iter()
        .map(|c| url_escape(&c.as_os_str().to_string_lossy()));
    ups.chain(downs).collect::<Vec<_>>().join("/")
}

/// Percent-encodes what a file name may hold but a URL path segment may not (`#`,
/// `?`, `%`, spaces, non-ASCII...): the one escaping rule the links need, too small
/// for a crate.
fn url_escape(segment: &str) -> String {
    let mut out = String::with_capacity(segment.len());
    for b in segment.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_between_pages_are_relative() {
        let student = Path::new("/cap/reports/s/anna.student.html");
        assert_eq!(
            relative_href(student, Path::new("/cap/reports/s/day 2/anna_take1.html")),
            "day%202/anna_take1.html"
        );
        assert_eq!(
            relative_href(Path::new("/cap/reports/s/day2/a/anna_take1.html"), student),
            "../../anna.student.html"
        );
        assert_eq!(
            relative_href(Path::new("/cap/reports/s/anna_take1.html"), student),
            "anna.student.html"
        );
        assert_eq!(url_escape("a#b?c%é"), "a%23b%3Fc%25%C3%A9");
    }
}
