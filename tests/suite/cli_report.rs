//! `furi report` (one session's page from the command line) and `furi plot` (a
//! report's figures as SVG files), as a user runs them.

use crate::util::*;
use std::path::Path;

fn svg_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn report_writes_a_self_contained_page_of_the_session() {
    let (session, teacher) = first_session();
    let out = tempfile::tempdir().unwrap();
    let page = out.path().join("take.html");
    let stdout = stdout_of(
        furi()
            .arg("report")
            .arg(&session)
            .arg("--teacher")
            .arg(&teacher)
            .arg("--html")
            .arg(&page),
    );
    assert_eq!(
        String::from_utf8(stdout).unwrap().trim(),
        page.display().to_string()
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for part in [
        "Timeline",
        "Furi",
        "Tempo against the teacher",
        "Poses at five points",
        "Warnings",
        "Data quality",
        "Options in effect",
        "Method and version",
    ] {
        assert!(html.contains(part), "no {part}");
    }
    // No temporary file is left beside it.
    assert_eq!(svg_names(out.path()), ["take.html"]);
}

#[test]
fn report_of_a_bad_session_is_one_line_naming_the_file() {
    let (_, teacher) = first_session();
    let out = tempfile::tempdir().unwrap();
    let bad = out.path().join("bad.csv");
    std::fs::write(&bad, "frame,time\n").unwrap();
    let page = out.path().join("bad.html");
    let run = furi()
        .arg("report")
        .arg(&bad)
        .arg("--teacher")
        .arg(&teacher)
        .arg("--html")
        .arg(&page)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8(run.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("furi: ") && err.contains("bad.csv"),
        "{err}"
    );
    assert!(!page.exists());
}

/// A capture folder of one story and one session, analysed with `furi analyze` from
/// its parent folder with relative paths (so the report records relative paths).
fn relative_report() -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let capture = tmp.path().join("capture");
    let (session, teacher) = first_session();
    let story = teacher.file_name().unwrap();
    let teacher_copy = capture.join("teacher").join(story);
    std::fs::create_dir_all(&teacher_copy).unwrap();
    for e in std::fs::read_dir(&teacher).unwrap().flatten() {
        std::fs::copy(e.path(), teacher_copy.join(e.file_name())).unwrap();
    }
    let sessions = capture.join("sessions").join(story);
    std::fs::create_dir_all(&sessions).unwrap();
    std::fs::copy(&session, sessions.join(session.file_name().unwrap())).unwrap();
    let rel = |p: &Path| p.strip_prefix(tmp.path()).unwrap().to_path_buf();
    let json = stdout_of(
        furi()
            .current_dir(tmp.path())
            .arg("analyze")
            .arg(rel(&sessions.join(session.file_name().unwrap())))
            .arg("--teacher")
            .arg(rel(&teacher_copy))
            .arg("--json"),
    );
    let reports = capture.join("reports").join(story);
    std::fs::create_dir_all(&reports).unwrap();
    let stem = session.file_stem().unwrap().to_string_lossy().into_owned();
    let report = reports.join(format!("{stem}.json"));
    std::fs::write(&report, json).unwrap();
    (tmp, report)
}

#[test]
fn plot_writes_every_figure_and_finds_the_files_of_a_report_made_elsewhere() {
    let (_tmp, report) = relative_report();
    let text = std::fs::read_to_string(&report).unwrap();
    let parsed = furi::report::Report::from_json(&text).unwrap();
    assert!(
        Path::new(&parsed.session.file).is_relative(),
        "{}",
        parsed.session.file
    );
    let out = tempfile::tempdir().unwrap();
    // From another working folder than the one the report was made in.
    let run = furi()
        .current_dir(out.path())
        .arg("plot")
        .arg(&report)
        .arg("--out")
        .arg("figs")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    let names = svg_names(&out.path().join("figs"));
    let present = parsed.furi.iter().filter(|f| f.present).count();
    let traces: usize = parsed
        .furi
        .iter()
        .filter(|f| f.present)
        .map(|f| f.traces.len())
        .sum();
    assert_eq!(names.len(), 1 + 2 * present + traces, "{names:?}");
    assert!(names.contains(&"timeline.svg".to_string()));
    assert_eq!(
        names.iter().filter(|n| n.ends_with("_poses.svg")).count(),
        present
    );
    assert!(names.iter().all(|n| n.ends_with(".svg")), "{names:?}");
    for n in &names {
        let svg = std::fs::read_to_string(out.path().join("figs").join(n)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{n}"
        );
    }
}

#[test]
fn plot_without_the_session_file_writes_the_other_figures_and_says_why() {
    let (tmp, report) = relative_report();
    std::fs::remove_dir_all(tmp.path().join("capture/sessions")).unwrap();
    let out = tempfile::tempdir().unwrap();
    let run = furi()
        .arg("plot")
        .arg(&report)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("stick figures left out") && stderr.contains("not found"),
        "{stderr}"
    );
    let names = svg_names(out.path());
    assert!(names.contains(&"timeline.svg".to_string()));
    assert!(
        !names.iter().any(|n| n.ends_with("_poses.svg")),
        "{names:?}"
    );
}

#[test]
fn plot_of_a_file_that_is_not_a_report_is_one_line() {
    let out = tempfile::tempdir().unwrap();
    let not = out.path().join("not.json");
    std::fs::write(&not, "{\"schema\": 1}").unwrap();
    let run = furi()
        .arg("plot")
        .arg(&not)
        .arg("--out")
        .arg(out.path().join("f"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8(run.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("not.json: not a furi report"), "{err}");
    assert!(!out.path().join("f").exists());
}
