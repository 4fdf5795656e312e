//! A panic anywhere, forced (debug builds read FURI_FORCE_PANIC, see
//! src/app/forced_panic.rs): on the UI thread the terminal is restored (the
//! alternate screen left, the cursor shown, cooked mode back) and the reports already
//! written stay whole; in a worker the panic is an error on that session's row and
//! the watcher goes on with the others.
//!
//! The TUI runs in a real pseudo-terminal made by util-linux's `script`.

use crate::util::live::{
    Live, capture_folder, drop_in, report_on_disk, row, rows, sample_session, settled,
};
use furi::app::config::WatchSettings;
use furi::report::Report;
use std::path::Path;
use std::process::Command;

const TAKES: [&str; 3] = ["s1_take1.csv", "s2_take1.csv", "s3_take1.csv"];

fn capture_folder_with_takes() -> tempfile::TempDir {
    let tmp = capture_folder();
    for take in TAKES {
        let to = tmp.path().join("sessions/fuji_musume").join(take);
        std::fs::write(to, sample_session("fuji_musume", take)).unwrap();
    }
    tmp
}

fn position(haystack: &str, needle: &str) -> usize {
    haystack
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the terminal's output:\n{haystack}"))
}

#[test]
fn a_panic_on_the_ui_thread_restores_the_terminal_and_keeps_the_reports() {
    if !cfg!(debug_assertions) {
        eprintln!("forced panics exist only in debug builds; nothing to test");
        return;
    }
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("util-linux `script` is not installed; skipped");
        return;
    }
    let tmp = capture_folder_with_takes();
    let dir = tmp.path();
    // After furi: the exit code, then the terminal's modes as furi left them.
    let shell = format!(
        "stty rows 40 cols 120; '{}' watch '{}'; echo furi-exit=$?; stty -a",
        env!("CARGO_BIN_EXE_furi"),
        dir.display()
    );
    let out = Command::new("script")
        .args(["--quiet", "--return", "--command", &shell, "/dev/null"])
        .env("FURI_FORCE_PANIC", "ui:2")
        .env("RUST_BACKTRACE", "0")
        .env("TERM", "xterm-256color")
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);

    let entered = position(&text, "\x1b[?1049h");
    let panicked = position(&text, "forced by FURI_FORCE_PANIC after 2 reports written");
    let left = position(&text, "\x1b[?1049l");
    assert!(entered < left && left < panicked, "{text}");
    assert!(text[left..].contains("\x1b[?25h"), "cursor not shown again");
    assert!(text.contains("furi-exit=101"), "{text}");
    let modes: Vec<&str> = text[position(&text, "furi-exit=")..]
        .split_whitespace()
        .collect();
    for mode in ["icanon", "echo", "icrnl", "opost"] {
        assert!(modes.contains(&mode), "{mode} not restored: {modes:?}");
    }

    // The reports written before the panic are whole, and nothing half-written is
    // left under a report's name.
    let reports = dir.join("reports/fuji_musume");
    let mut whole = 0;
    for entry in std::fs::read_dir(&reports).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        match path.extension().and_then(|e| e.to_str()) {
            Some("json") => {
                let report = Report::from_json(&std::fs::read_to_string(&path).unwrap())
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                let take = format!("{}.csv", name.trim_end_matches(".json"));
                assert_eq!(
                    report.session.file_size,
                    sample_session("fuji_musume", &take).len() as u64
                );
                assert!(!report.furi.is_empty());
                whole += 1;
            }
            Some("csv" | "html") => {}
            // A report being written when the process died stays a temporary
            // file under furi's own name, never a report.
            Some("tmp") if name.starts_with(".furi-") => {}
            _ => panic!("{name} left in the reports folder"),
        }
    }
    assert!(whole >= 2, "{whole} reports");
}

#[test]
fn a_panic_in_a_worker_is_an_error_on_its_row_and_the_watcher_goes_on() {
    if !cfg!(debug_assertions) {
        eprintln!("forced panics exist only in debug builds; nothing to test");
        return;
    }
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "panics::worker_panic_child",
            "--ignored",
            "--nocapture",
        ])
        .env("FURI_FORCE_PANIC", "worker:s2_take1.csv")
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap();
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{log}");
    assert!(log.contains("1 passed"), "{log}");
}

#[test]
#[ignore = "run by a_panic_in_a_worker_is_an_error_on_its_row_and_the_watcher_goes_on, with FURI_FORCE_PANIC set"]
fn worker_panic_child() {
    assert!(std::env::var("FURI_FORCE_PANIC").is_ok());
    let tmp = capture_folder();
    let dir = tmp.path();
    let live = Live::start(WatchSettings::new(dir));
    // The threads the analysis computes on are worker threads to the panic hook.
    let names = rayon::broadcast(|_| std::thread::current().name().map(str::to_string));
    for name in names {
        assert!(
            name.as_deref()
                .is_some_and(|n| n.starts_with(furi::app::worker::THREAD_PREFIX)),
            "{name:?}"
        );
    }
    live.wait_until("the watcher listed the folder", |app| app.mode.is_some());
    let folder = dir.join("sessions/fuji_musume");
    for take in TAKES {
        drop_in(&folder.join(take), &sample_session("fuji_musume", take));
    }
    live.wait_until("all three settled", |app| settled(app, 3));
    let r = rows(&live.app());
    let status = |take: &str| {
        row(&r, &format!("fuji_musume/{take}"))
            .unwrap()
            .status
            .clone()
    };
    assert_eq!(
        status("s2_take1.csv"),
        "error: internal error: forced by FURI_FORCE_PANIC in the analysis of s2_take1.csv (see the log)"
    );
    assert_eq!(status("s1_take1.csv"), "done");
    assert_eq!(status("s3_take1.csv"), "done");
    assert!(report_on_disk(dir, "fuji_musume", "s2_take1").is_none());
    live.stop();
    assert!(Path::new(&dir.join("reports/fuji_musume/s3_take1.json")).is_file());
}
