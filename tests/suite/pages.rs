//! The report pages as the watcher writes them: every sample session's page beside
//! its JSON and CSV with every part the page promises, a page per student linking
//! their takes, the page key of the TUI, and pages made again for reports written
//! before there were pages. The capture folder is given as a relative path (as
//! `cargo run` does with samples/), where the teacher's files must still be found
//! for the stick figures.

use crate::util::live::{Live, rows};
use furi::app::config::WatchSettings;
use furi::app::event::AppEvent;
use furi::report::Report;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent};
use std::path::{Path, PathBuf};

/// The samples copied into a folder under target/, named relative to the working
/// folder of the tests (the package root).
fn relative_samples() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let dir = tmp.path().join("capture");
    crate::util::live::copy_tree(
        &crate::util::samples().join("teacher"),
        &dir.join("teacher"),
    );
    crate::util::live::copy_tree(
        &crate::util::samples().join("sessions"),
        &dir.join("sessions"),
    );
    let cwd = std::env::current_dir().unwrap();
    let relative = dir
        .strip_prefix(&cwd)
        .expect("target/ is below the package root")
        .to_path_buf();
    assert!(relative.is_relative());
    (tmp, relative)
}

fn all_done(app: &furi::app::tui::state::App, n: usize) -> bool {
    let r = rows(app);
    r.len() == n && r.iter().all(|r| r.status == "done")
}

/// Every `href="..."` of a page.
fn links(html: &str) -> Vec<String> {
    html.split("href=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next())
        .map(str::to_string)
        .collect()
}

fn check_session_page(html: &str, report: &Report, page: &Path) {
    let name = page.display();
    assert!(html.starts_with("<!DOCTYPE html>"), "{name}");
    // Self-contained: nothing to run, nothing to fetch.
    for outside in [
        "<script", "<link", "<img", "<iframe", "@import", "url(", "src=",
    ] {
        assert!(!html.contains(outside), "{name}: {outside}");
    }
    for part in [
        "<h2>Timeline</h2>",
        "<h2>Furi</h2>",
        "<h2>Warnings</h2>",
        "<h2>Data quality</h2>",
        "<h2>Options in effect</h2>",
        "<h2>Method and version</h2>",
        "seconds into the take",
    ] {
        assert!(html.contains(part), "{name}: no {part}");
    }
    assert!(
        html.contains(&format!("furi {}", report.furi_version)),
        "{name}: no version"
    );
    assert!(
        html.contains(&report.method.step_pattern),
        "{name}: no method"
    );
    for (i, f) in report.furi.iter().enumerate() {
        let id = format!("id=\"furi-{}\"", i + 1);
        let at = html
            .find(&id)
            .unwrap_or_else(|| panic!("{name}: no section {id}"));
        let section = &html[at..];
        let section = &section[..section[1..].find("<section").unwrap_or(section.len() - 1) + 1];
        assert!(section.contains(&f.name), "{name}: {id} is not {}", f.name);
        if f.present {
            assert!(
                section.contains("Tempo against the teacher"),
                "{name} {}: no tempo",
                f.name
            );
            assert!(
                section.contains("Angles, the most different first"),
                "{name} {}",
                f.name
            );
            // Every angle the report traces, each with its mean |Δ|.
            for t in &f.traces {
                assert!(
                    section.contains(&format!("{} · mean |Δ|", t.name)),
                    "{name} {}: {}",
                    f.name,
                    t.name
                );
            }
            // The poses were found: the teacher's file from a relative capture folder.
            assert!(
                section.contains("Poses at five points of the furi"),
                "{name} {}: no stick figures: {}",
                f.name,
                section
                    .split("No stick figures")
                    .nth(1)
                    .unwrap_or("")
                    .chars()
                    .take(200)
                    .collect::<String>()
            );
        } else {
            assert!(section.contains("Absent"), "{name} {}", f.name);
        }
    }
    if report.furi.iter().any(|f| !f.present) {
        assert!(html.contains("<strong>Absent: </strong>"), "{name}");
    }
}

#[test]
fn every_sample_session_gets_a_page_with_every_part_and_every_student_one_page() {
    let (_tmp, dir) = relative_samples();
    let live = Live::start(WatchSettings::new(&dir));
    live.wait_until("every sample analysed", |app| all_done(app, 14));
    let reports = dir.join("reports");
    let mut pages = 0;
    let mut students = std::collections::BTreeMap::<PathBuf, Vec<PathBuf>>::new();
    for story in ["fuji_musume", "haru_no_umi"] {
        for e in std::fs::read_dir(dir.join("sessions").join(story))
            .unwrap()
            .flatten()
        {
            let stem = e.path().file_stem().unwrap().to_string_lossy().into_owned();
            let json = reports.join(story).join(format!("{stem}.json"));
            let report = Report::from_json(&std::fs::read_to_string(&json).unwrap()).unwrap();
            let page = json.with_extension("html");
            let html = std::fs::read_to_string(&page).unwrap();
            check_session_page(&html, &report, &page);
            // Its link to the student's page, which exists and links back.
            let student = links(&html)
                .into_iter()
                .find(|l| l.ends_with(".student.html"))
                .unwrap_or_else(|| panic!("{}: no student link", page.display()));
            let student = page.parent().unwrap().join(student);
            assert!(student.is_file(), "{}", student.display());
            students.entry(student).or_default().push(page.clone());
            pages += 1;
        }
    }
    assert_eq!(pages, 14);
    // Kept under target/ to be looked at.
    let kept = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pages");
    let _ = std::fs::remove_dir_all(&kept);
    crate::util::live::copy_tree(&reports, &kept);
    assert_eq!(students.len(), 6, "{students:?}");
    for (student, takes) in &students {
        let html = std::fs::read_to_string(student).unwrap();
        let linked: Vec<PathBuf> = links(&html)
            .into_iter()
            .filter(|l| l.ends_with(".html"))
            .map(|l| student.parent().unwrap().join(l))
            .collect();
        for take in takes {
            assert!(
                linked.contains(take),
                "{}: no link to {}",
                student.display(),
                take.display()
            );
        }
        // The small multiples: per furi, score, duration and tempo over the takes.
        assert!(html.contains("Session score"), "{}", student.display());
        assert_eq!(html.matches("Duration against the teacher\n").count(), 3);
        assert_eq!(html.matches("Tempo: mean, and its range").count(), 3);
    }

    // The page key: writes the selected session's page and shows where.
    let selected = live.app().selected.clone().unwrap();
    let stem = selected.file_stem().unwrap().to_string_lossy().into_owned();
    let story = selected
        .parent()
        .unwrap()
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let page = reports.join(&story).join(format!("{stem}.html"));
    std::fs::remove_file(&page).unwrap();
    live.sender
        .send(AppEvent::Input(Event::Key(KeyEvent::from(KeyCode::Char(
            'p',
        )))))
        .unwrap();
    live.wait_until("the page written again", |app| {
        app.last_event
            .as_ref()
            .is_some_and(|e| e.text.contains(".html"))
    });
    let note = live.app().last_event.clone().unwrap();
    assert!(!note.problem, "{note:?}");
    assert!(page.is_file());
    assert!(
        note.text.ends_with(&page.display().to_string()),
        "{} does not show {}",
        note.text,
        page.display()
    );
    live.stop();
}

#[test]
fn a_report_from_before_pages_is_analysed_again_and_gets_its_page() {
    let (_tmp, dir) = relative_samples();
    // One story is enough.
    std::fs::remove_dir_all(dir.join("sessions/haru_no_umi")).unwrap();
    let live = Live::start(WatchSettings::new(&dir));
    live.wait_until("every session analysed", |app| all_done(app, 7));
    live.stop();
    let page = dir.join("reports/fuji_musume/s1_take2.html");
    std::fs::remove_file(&page).unwrap();
    let live = Live::start(WatchSettings::new(&dir));
    live.wait_until("loaded and analysed", |app| {
        all_done(app, 7) && page.is_file()
    });
    let app = live.app();
    for s in app.sessions.sorted() {
        let again = s.name.ends_with("s1_take2.csv");
        assert_eq!(s.from_report, !again, "{}", s.name);
    }
    drop(app);
    live.stop();
}
