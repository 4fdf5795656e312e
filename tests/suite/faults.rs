//! Faults: what furi does when the file system works against it. The capture folder
//! is never written (checksummed before and after); a reports folder that cannot be
//! written loses no session and is retried; files that vanish, are cut short or are
//! replaced while queued or analysed; symbolic-link loops and links out of the
//! folder; a file that cannot be read; a process killed while it writes a report.
//!
//! The watcher runs headless (tests/support: the TUI's loop on a TestBackend).
//! Waits are bounded and poll the state; nothing asserts on timing. The folder
//! deleted and made again is in tests/watch_e2e.rs.

use crate::util::live::{
    Live, capture_folder, drop_in, fingerprint, report_on_disk, row, rows, sample_session, settled,
};
use furi::app::config::WatchSettings;
use furi::app::gate::WorkerGate;
use furi::report::{self, Report};
use std::os::unix::fs::{MetadataExt, PermissionsExt, symlink};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn furi(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_furi"))
        .args(args)
        .output()
        .unwrap()
}

fn is_root() -> bool {
    std::fs::metadata("/proc/self").is_ok_and(|m| m.uid() == 0)
}

#[test]
fn the_capture_folder_is_never_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("capture");
    crate::util::live::copy_tree(&crate::util::samples(), &dir);
    let before = fingerprint(&dir);
    let sessions = before
        .keys()
        .filter(|p| p.starts_with("sessions") && p.extension().is_some())
        .count();
    assert_eq!(sessions, 14);

    let live = Live::start(WatchSettings::new(&dir));
    live.wait_until("every sample analysed", |app| {
        let r = rows(app);
        r.len() == sessions && r.iter().all(|r| r.status == "done" && !r.unwritten)
    });
    live.stop();
    assert_eq!(
        fingerprint(&dir),
        before,
        "the watcher wrote outside reports/"
    );
    // Reports hold the JSON and CSV of each session, no temporary file.
    let mut reports = Vec::new();
    let mut stack = vec![dir.join("reports")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.file_type().unwrap().is_dir() {
                stack.push(e.path());
            } else {
                reports.push(e.file_name().to_string_lossy().into_owned());
            }
        }
    }
    // A JSON, CSV and page per session, and a page per student of each story
    // (s1, s2, s3 in both), nothing else.
    let students = reports
        .iter()
        .filter(|n| n.ends_with(".student.html"))
        .count();
    assert_eq!(students, 6, "{reports:?}");
    assert_eq!(reports.len(), 3 * sessions + students, "{reports:?}");
    assert!(
        reports
            .iter()
            .all(|n| n.ends_with(".json") || n.ends_with(".csv") || n.ends_with(".html")),
        "{reports:?}"
    );

    // The headless commands only read it either (their output goes elsewhere).
    let out_dir = tempfile::tempdir().unwrap();
    let session = dir.join("sessions/fuji_musume/s1_take1.csv");
    let teacher = dir.join("teacher/fuji_musume");
    let converted = out_dir.path().join("converted.csv");
    for args in [
        vec![
            "analyze",
            session.to_str().unwrap(),
            "--teacher",
            teacher.to_str().unwrap(),
            "--json",
        ],
        vec!["info", session.to_str().unwrap()],
        vec!["angles", session.to_str().unwrap(), "--csv"],
        vec![
            "convert",
            session.to_str().unwrap(),
            "--to",
            "csv",
            "-o",
            converted.to_str().unwrap(),
        ],
        vec!["eval", dir.to_str().unwrap()],
    ] {
        let out = furi(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(converted.is_file());
    assert_eq!(
        fingerprint(&dir),
        before,
        "a command wrote in the capture folder"
    );
}

#[test]
fn a_reports_folder_that_cannot_be_written_loses_no_session_and_is_retried() {
    let tmp = capture_folder();
    let dir = tmp.path();
    // Root writes through read-only permissions, so a file stands where the reports
    // folder must go: creating it fails for anyone.
    std::fs::write(dir.join("reports"), "in the way").unwrap();
    let live = Live::start(WatchSettings::new(dir));
    let names = ["s1_take1.csv", "s2_take1.csv"];
    for n in names {
        drop_in(
            &dir.join("sessions/fuji_musume").join(n),
            &sample_session("fuji_musume", n),
        );
    }
    live.wait_until("both analysed, neither written", |app| {
        let r = rows(app);
        r.len() == 2 && r.iter().all(|r| r.status == "done" && r.unwritten)
    });
    {
        let app = live.app();
        assert_eq!(app.sessions.counts().unwritten, 2);
        for s in app.sessions.sorted() {
            // The row shows why, in one line; the report is kept in memory.
            let cell = furi::app::tui::widgets::sessions_table::status_cell(s).to_string();
            assert!(cell.starts_with("done, report not written: "), "{cell}");
            assert!(s.report.is_some());
        }
    }
    let screen = live.screen(120, 40);
    assert!(screen.contains("2 unsaved"), "{screen}");
    assert!(screen.contains("report not written"), "{screen}");
    assert!(!dir.join("reports/fuji_musume").exists());

    // The folder can be written again: the retry (every 10 s) writes both reports,
    // without analysing anything again.
    std::fs::remove_file(dir.join("reports")).unwrap();
    live.wait_until("both written after a retry", |app| {
        app.sessions.counts().unwritten == 0
    });
    for n in names {
        let stem = n.trim_end_matches(".csv");
        let report = report_on_disk(dir, "fuji_musume", stem).expect("report written");
        assert_eq!(
            report.session.file_size,
            sample_session("fuji_musume", n).len() as u64
        );
    }
    let log = live.log();
    assert_eq!(log.written_after_retry, 2);
    assert!(log.analysed.values().all(|&n| n == 1), "{:?}", log.analysed);
    assert_eq!(log.write_errors.len(), 2, "{:?}", log.write_errors);
    drop(log);
    live.stop();
}

/// A live app whose analyses wait at a closed gate, so that a test can hold a
/// session in "analysing" and queue others behind it.
fn gated(dir: &Path) -> (Live, WorkerGate) {
    let gate = WorkerGate::closed();
    let mut settings = WatchSettings::new(dir);
    settings.gate = Some(gate.clone());
    let live = Live::start(settings);
    live.wait_until("the watcher listed the folder", |app| app.mode.is_some());
    (live, gate)
}

fn status_of(app: &furi::app::tui::state::App, name: &str) -> Option<String> {
    row(&rows(app), name).map(|r| r.status.clone())
}

#[test]
fn files_that_vanish_are_cut_short_or_replaced_while_queued_or_analysed() {
    let tmp = capture_folder();
    let dir = tmp.path();
    let folder = dir.join("sessions/fuji_musume");
    let (live, gate) = gated(dir);

    let take = sample_session("fuji_musume", "s1_take1.csv");
    let other = sample_session("fuji_musume", "s2_take1.csv");
    drop_in(&folder.join("busy.csv"), &take);
    live.wait_until("the first one held in analysis", |app| {
        status_of(app, "fuji_musume/busy.csv").as_deref() == Some("analysing")
    });
    let five = [
        "gone.csv",
        "cut.csv",
        "header.csv",
        "replaced.csv",
        "kept.csv",
    ];
    for n in five {
        drop_in(&folder.join(n), &take);
    }
    live.wait_until("all five queued behind it", |app| {
        five.iter()
            .all(|n| status_of(app, &format!("fuji_musume/{n}")).as_deref() == Some("queued"))
    });
    std::fs::remove_file(folder.join("gone.csv")).unwrap();
    drop_in(&folder.join("cut.csv"), &take[..take.len() / 2]);
    let header_end = take.iter().position(|&b| b == b'\n').unwrap() + 1;
    drop_in(&folder.join("header.csv"), &take[..header_end]);
    drop_in(&folder.join("replaced.csv"), &other);
    // The one in analysis changes: its analysis is cancelled, and it is analysed
    // again once complete, for its new content.
    drop_in(&folder.join("busy.csv"), &other);
    live.wait_until("the change to the held one seen", |app| {
        status_of(app, "fuji_musume/busy.csv").is_some_and(|s| s != "analysing")
    });
    gate.open();

    live.wait_until("everything settled", |app| settled(app, 5));
    let r = rows(&live.app());
    assert!(row(&r, "fuji_musume/gone.csv").is_none(), "{r:#?}");
    let status = |name: &str| row(&r, name).unwrap().status.clone();
    assert!(
        status("fuji_musume/cut.csv").starts_with("error: line "),
        "{r:#?}"
    );
    assert!(
        status("fuji_musume/header.csv").contains("0 frames"),
        "{r:#?}"
    );
    for replaced in ["replaced", "busy"] {
        let name = format!("fuji_musume/{replaced}.csv");
        assert_eq!(status(&name), "done");
        assert_eq!(
            row(&r, &name).unwrap().report_size,
            Some(other.len() as u64)
        );
        let on_disk = report_on_disk(dir, "fuji_musume", replaced).unwrap();
        assert_eq!(on_disk.session.file_size, other.len() as u64);
    }
    assert_eq!(status("fuji_musume/kept.csv"), "done");
    let log = live.log();
    let busy = folder.join("busy.csv");
    assert!(log.started[&busy] >= 2, "{:?}", log.started);
    assert_eq!(log.analysed[&busy], 1, "{:?}", log.analysed);
    assert!(!log.analysed.contains_key(&folder.join("gone.csv")));
    drop(log);
    live.stop();
}

#[test]
fn a_session_deleted_while_analysed_leaves_no_report() {
    let tmp = capture_folder();
    let dir = tmp.path();
    let folder = dir.join("sessions/fuji_musume");
    let (live, gate) = gated(dir);
    let take = sample_session("fuji_musume", "s1_take1.csv");
    drop_in(&folder.join("deleted.csv"), &take);
    live.wait_until("being analysed", |app| {
        status_of(app, "fuji_musume/deleted.csv").as_deref() == Some("analysing")
    });
    std::fs::remove_file(folder.join("deleted.csv")).unwrap();
    live.wait_until("its removal seen", |app| {
        status_of(app, "fuji_musume/deleted.csv").is_none()
    });
    gate.open();
    // The watcher goes on: a session dropped after it is analysed.
    drop_in(&folder.join("next.csv"), &take);
    live.wait_until("the next one done, the deleted one gone", |app| {
        let r = rows(app);
        r.len() == 1 && r[0].name == "fuji_musume/next.csv" && r[0].status == "done"
    });
    live.stop();
    assert!(report_on_disk(dir, "fuji_musume", "deleted").is_none());
}

#[test]
fn links_out_of_the_folder_and_link_loops_are_not_followed() {
    let outside = tempfile::tempdir().unwrap();
    let tmp = capture_folder();
    let dir = tmp.path();
    let folder = dir.join("sessions/fuji_musume");
    // Outside: a session, a teacher file, a furi.toml and a folder of sessions.
    let take = sample_session("fuji_musume", "s1_take1.csv");
    std::fs::write(outside.path().join("secret.csv"), &take).unwrap();
    std::fs::copy(
        dir.join("teacher/fuji_musume/01_sashi_ogi.csv"),
        outside.path().join("00_extra.csv"),
    )
    .unwrap();
    std::fs::write(
        outside.path().join("furi.toml"),
        "[analysis]\nstanding = 3.0\n",
    )
    .unwrap();
    std::fs::create_dir(outside.path().join("more")).unwrap();
    std::fs::write(outside.path().join("more/take9.csv"), &take).unwrap();
    symlink(outside.path().join("secret.csv"), folder.join("leak.csv")).unwrap();
    symlink(outside.path().join("more"), folder.join("more")).unwrap();
    symlink(
        outside.path().join("more"),
        dir.join("sessions/haru_no_umi"),
    )
    .unwrap();
    symlink(
        outside.path().join("00_extra.csv"),
        dir.join("teacher/fuji_musume/00_extra.csv"),
    )
    .unwrap();
    symlink(outside.path().join("furi.toml"), dir.join("furi.toml")).unwrap();
    // Loops: a folder linked to itself and to its parent.
    symlink(&folder, folder.join("loop")).unwrap();
    symlink(dir.join("sessions"), folder.join("up")).unwrap();
    // A link inside the folder to a file inside it is taken.
    std::fs::write(folder.join("take1.csv"), &take).unwrap();
    symlink(folder.join("take1.csv"), folder.join("alias.csv")).unwrap();

    let live = Live::start(WatchSettings::new(dir));
    live.wait_until("the two inside analysed", |app| {
        let r = rows(app);
        r.len() == 2 && r.iter().all(|r| r.status == "done")
    });
    let names: Vec<String> = rows(&live.app()).into_iter().map(|r| r.name).collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, ["fuji_musume/alias.csv", "fuji_musume/take1.csv"]);
    // The furi.toml out of the folder is not read: its standing pose is not used,
    // and the status line says why.
    let app = live.app();
    assert_eq!(app.sessions.options().standing.0, 0.5);
    assert!(
        app.config_error
            .as_deref()
            .is_some_and(|e| e.contains("symbolic link out of the capture folder")),
        "{:?}",
        app.config_error
    );
    drop(app);
    live.stop();
    // The teacher file linked from outside is not part of the story.
    let report = report_on_disk(dir, "fuji_musume", "take1").unwrap();
    let refs: Vec<&str> = report
        .story
        .references
        .iter()
        .map(|r| r.name.as_str())
        .collect();
    assert_eq!(refs, ["01_sashi_ogi", "02_mikaeri", "03_kazashi"]);
    assert!(report_on_disk(dir, "fuji_musume", "leak").is_none());
    assert!(!dir.join("reports/fuji_musume/more").exists());
    assert!(!dir.join("reports/haru_no_umi").exists());
    // Nothing was written outside.
    let outside_names: Vec<String> = std::fs::read_dir(outside.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(outside_names.len(), 4, "{outside_names:?}");
}

/// The child side of [`a_file_that_cannot_be_read_is_an_error_on_its_row`]: run
/// as a user without the right to read the file.
#[test]
#[ignore = "run by a_file_that_cannot_be_read_is_an_error_on_its_row as another user"]
fn unreadable_child() {
    let Ok(dir) = std::env::var("FURI_UNREADABLE_DIR") else {
        return;
    };
    let dir = PathBuf::from(dir);
    let live = Live::start(WatchSettings::new(&dir));
    live.wait_until("one done, one failed", |app| {
        let r = rows(app);
        r.len() == 2
            && row(&r, "fuji_musume/readable.csv").is_some_and(|r| r.status == "done")
            && row(&r, "fuji_musume/locked.csv").is_some_and(|r| r.status.starts_with("error"))
    });
    let r = rows(&live.app());
    let locked = row(&r, "fuji_musume/locked.csv").unwrap();
    assert!(
        locked.status.contains("cannot read") && locked.status.contains("Permission denied"),
        "{r:#?}"
    );
    live.stop();
}

#[test]
fn a_file_that_cannot_be_read_is_an_error_on_its_row() {
    let tmp = capture_folder();
    let dir = tmp.path();
    let folder = dir.join("sessions/fuji_musume");
    let take = sample_session("fuji_musume", "s1_take1.csv");
    std::fs::write(folder.join("readable.csv"), &take).unwrap();
    std::fs::write(folder.join("locked.csv"), &take).unwrap();
    std::fs::set_permissions(
        folder.join("locked.csv"),
        std::fs::Permissions::from_mode(0o000),
    )
    .unwrap();
    if !is_root() {
        // The permission bits stop this process itself.
        unreadable_here(dir);
        return;
    }
    // Root reads whatever the bits say, so the check runs as `nobody`, in a child
    // process of this test binary, through setpriv. The folder must be open to it.
    assert!(
        std::fs::read(folder.join("locked.csv")).is_ok(),
        "root reads 000 files"
    );
    let setpriv = Path::new("/usr/bin/setpriv");
    assert!(
        setpriv.is_file(),
        "running as root: a mode-000 file is readable, and setpriv (util-linux) is needed to check as another user"
    );
    let open = |p: &Path, mode: u32| {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(mode)).unwrap()
    };
    for p in [
        tmp.path().to_path_buf(),
        dir.join("sessions"),
        folder.clone(),
    ] {
        open(&p, 0o777);
    }
    // reports/ is made by the child; teacher files must be readable by it.
    let mut stack = vec![dir.join("teacher")];
    while let Some(d) = stack.pop() {
        open(&d, 0o755);
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.file_type().unwrap().is_dir() {
                stack.push(e.path());
            } else {
                open(&e.path(), 0o644);
            }
        }
    }
    open(&folder.join("readable.csv"), 0o644);
    // Copies of the binaries where the other user can run them (the build folder
    // may be in a home it cannot enter).
    let bins = tempfile::tempdir().unwrap();
    open(bins.path(), 0o755);
    let copy = |from: &Path| {
        let to = bins.path().join(from.file_name().unwrap());
        std::fs::copy(from, &to).unwrap();
        open(&to, 0o755);
        to
    };
    let test_exe = copy(&std::env::current_exe().unwrap());
    let furi_exe = copy(Path::new(env!("CARGO_BIN_EXE_furi")));
    let out = Command::new(setpriv)
        .args(["--reuid=65534", "--regid=65534", "--clear-groups", "--"])
        .arg(&test_exe)
        .args([
            "--exact",
            "faults::unreadable_child",
            "--ignored",
            "--nocapture",
        ])
        .env("FURI_UNREADABLE_DIR", dir)
        .env("HOME", "/tmp")
        .env_remove("XDG_STATE_HOME")
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("1 passed"), "{text}");
    // And the command line says the same in one line.
    let out = Command::new(setpriv)
        .args(["--reuid=65534", "--regid=65534", "--clear-groups", "--"])
        .arg(&furi_exe)
        .arg("info")
        .arg(folder.join("locked.csv"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("locked.csv: cannot read: Permission denied"),
        "{stderr}"
    );
}

/// As a user the permission bits stop: the watcher in this process.
fn unreadable_here(dir: &Path) {
    let live = Live::start(WatchSettings::new(dir));
    live.wait_until("one done, one failed", |app| {
        let r = rows(app);
        r.len() == 2
            && row(&r, "fuji_musume/readable.csv").is_some_and(|r| r.status == "done")
            && row(&r, "fuji_musume/locked.csv")
                .is_some_and(|r| r.status.contains("Permission denied"))
    });
    live.stop();
}

/// The child side of [`a_report_write_killed_at_any_moment_leaves_old_or_new`]:
/// writes two versions of a large report over one path, forever, until killed.
#[test]
#[ignore = "run by a_report_write_killed_at_any_moment_leaves_old_or_new, which kills it"]
fn report_writer_child() {
    let Ok(target) = std::env::var("FURI_REPORT_TARGET") else {
        return;
    };
    let target = PathBuf::from(target);
    let versions = report_versions();
    let texts: Vec<String> = versions.iter().map(Report::to_json).collect();
    for i in 0.. {
        report::write_atomic(&target, texts[i % 2].as_bytes()).unwrap();
    }
}

/// Two reports that differ in size (about 1 and 2 MB) and content.
fn report_versions() -> Vec<Report> {
    let samples = crate::util::samples();
    let story = furi::story::load_story(
        &samples.join("teacher/fuji_musume"),
        &furi::analysis::Options::default(),
    )
    .unwrap();
    let report = furi::analysis::analyze_session(
        &samples.join("sessions/fuji_musume/s1_take1.csv"),
        &story,
        &furi::analysis::Options::default(),
        &mut |_| true,
    )
    .unwrap();
    [8_000usize, 16_000]
        .into_iter()
        .map(|n| {
            let mut r = report.clone();
            r.warnings = (0..n).map(|i| format!("padding {i} of {n}")).collect();
            r
        })
        .collect()
}

#[test]
fn a_report_write_killed_at_any_moment_leaves_old_or_new() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("take1.json");
    let versions = report_versions();
    let texts: Vec<String> = versions.iter().map(Report::to_json).collect();
    // What was there before the first kill.
    report::write_atomic(&target, versions[0].to_json().as_bytes()).unwrap();
    let mut seen = [0usize; 2];
    let mut x = 0x9e37_79b9u32;
    for _ in 0..25 {
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "faults::report_writer_child",
                "--ignored",
                "--nocapture",
            ])
            .env("FURI_REPORT_TARGET", &target)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // A moment from 50 to 550 ms: before, during and after any one write.
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        std::thread::sleep(Duration::from_millis(50 + u64::from(x % 500)));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let text = std::fs::read_to_string(&target).unwrap();
        let report = Report::from_json(&text).expect("the report parses after a kill");
        let which = texts
            .iter()
            .position(|t| *t == text)
            .expect("the report is one of the two versions, whole");
        assert_eq!(report.warnings.len(), versions[which].warnings.len());
        seen[which] += 1;
    }
    // Kills land in writes of both versions (a 1-2 MB report takes milliseconds).
    assert!(seen.iter().sum::<usize>() == 25, "{seen:?}");
    // A killed writer may leave its temporary file (named .furi-*.tmp, which the
    // watcher ignores); never a partial report under the report's name.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| n == "take1.json" || (n.starts_with(".furi-") && n.ends_with(".tmp"))),
        "{names:?}"
    );
    eprintln!(
        "25 kills: old/new version found {seen:?}; {} temporary files left",
        names.len() - 1
    );
}

/// A tmpfs mounted over a folder for one test (root only), unmounted when dropped.
struct Tmpfs {
    at: PathBuf,
}

impl Tmpfs {
    /// None, with the reason printed, where mounting is not allowed.
    fn mount(at: &Path, options: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(at).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(at)
            .output();
        match out {
            Ok(o) if o.status.success() => Some(Tmpfs {
                at: at.to_path_buf(),
            }),
            Ok(o) => {
                eprintln!(
                    "skipped: cannot mount a tmpfs ({})",
                    String::from_utf8_lossy(&o.stderr).trim()
                );
                None
            }
            Err(e) => {
                eprintln!("skipped: no mount command ({e})");
                None
            }
        }
    }

    fn remount(&self, options: &str) {
        let out = Command::new("mount")
            .args(["-o", &format!("remount,{options}")])
            .arg(&self.at)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.at).status();
    }
}

/// Reports that cannot be written because of the file system itself (read-only,
/// full): the rows say so, the reports are kept and written once it is possible.
fn reports_blocked_then_freed(mount_options: &str, expected: &str, free: &str) {
    let tmp = capture_folder();
    let dir = tmp.path();
    let Some(fs) = Tmpfs::mount(&dir.join("reports"), mount_options) else {
        return;
    };
    let live = Live::start(WatchSettings::new(dir));
    let take = sample_session("fuji_musume", "s1_take1.csv");
    drop_in(&dir.join("sessions/fuji_musume/take1.csv"), &take);
    live.wait_until("analysed, not written", |app| {
        let r = rows(app);
        r.len() == 1 && r[0].status == "done" && r[0].unwritten
    });
    let error = live.log().write_errors.join("; ");
    assert!(error.contains(expected), "{error}");
    let screen = live.screen(120, 40);
    assert!(screen.contains("1 unsaved"), "{screen}");
    fs.remount(free);
    live.wait_until("written after a retry", |app| {
        app.sessions.counts().unwritten == 0
    });
    let report = report_on_disk(dir, "fuji_musume", "take1").expect("written");
    assert_eq!(report.session.file_size, take.len() as u64);
    assert_eq!(live.log().analysed.values().sum::<usize>(), 1);
    live.stop();
    drop(fs);
}

#[test]
fn a_read_only_reports_folder_is_retried_once_writable() {
    if !is_root() {
        eprintln!("skipped: mounting a read-only file system needs root");
        return;
    }
    // Read-only for root too (permission bits are not).
    reports_blocked_then_freed("ro,size=4m", "Read-only file system", "rw");
}

#[test]
fn a_full_disk_is_retried_once_there_is_room() {
    if !is_root() {
        eprintln!("skipped: mounting a small file system needs root");
        return;
    }
    // Room for the story folder but not the report (some 100 KB of JSON).
    reports_blocked_then_freed("size=16k", "No space left on device", "size=64m");
}
