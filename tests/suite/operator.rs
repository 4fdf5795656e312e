//! What a lab operator runs, end to end (issue 15): the README's default command on
//! the relative samples/ folder in a real pseudo-terminal, the command line inside a
//! capture folder (its furi.toml, the story from the session's folder, a whole
//! folder at once), and the problems that used to pass in silence.

use crate::util::live::copy_tree;
use crate::util::{furi, json_of, samples, stdout_of};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A copy of the bundled samples (teacher, sessions, ground truth) under `dir/samples`.
fn samples_copy(dir: &Path) -> PathBuf {
    let to = dir.join("samples");
    copy_tree(&samples().join("teacher"), &to.join("teacher"));
    copy_tree(&samples().join("sessions"), &to.join("sessions"));
    std::fs::copy(
        samples().join("ground_truth.json"),
        to.join("ground_truth.json"),
    )
    .unwrap();
    to
}

fn count_reports(dir: &Path) -> usize {
    walkdir::WalkDir::new(dir)
        .into_iter()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
        .count()
}

/// Runs furi in an 80x24 pseudo-terminal (util-linux `script`), in `cwd` with `args`;
/// `keys` is called with its input once it runs. The terminal's output.
fn in_terminal(cwd: &Path, args: &str, keys: impl FnOnce(&mut dyn Write)) -> Option<String> {
    in_terminal_with(cwd, args, &[], keys)
}

/// [`in_terminal`] with more environment (`NO_COLOR`, `TERM`).
fn in_terminal_with(
    cwd: &Path,
    args: &str,
    env: &[(&str, &str)],
    keys: impl FnOnce(&mut dyn Write),
) -> Option<String> {
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("util-linux `script` is not installed; skipped");
        return None;
    }
    let shell = format!(
        "stty rows 24 cols 80; '{}' {args}; echo furi-exit=$?",
        env!("CARGO_BIN_EXE_furi")
    );
    let mut child = Command::new("script")
        .args(["--quiet", "--return", "--command", &shell, "/dev/null"])
        .current_dir(cwd)
        .env("TERM", "xterm-256color")
        .env_remove("NO_COLOR")
        .envs(env.iter().copied())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    keys(&mut input);
    drop(input);
    let out = child.wait_with_output().unwrap();
    Some(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn wait_for(what: &str, ok: impl Fn() -> bool) {
    let start = Instant::now();
    while !ok() {
        assert!(
            start.elapsed() < crate::util::live::WAIT,
            "{what}: not after {:?}",
            crate::util::live::WAIT
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn braille(text: &str) -> usize {
    text.chars()
        .filter(|c| ('\u{2801}'..='\u{28ff}').contains(c))
        .count()
}

/// Defect 1: `cargo run --release` (`furi` with no arguments) watches the relative
/// `samples/`; the stick figure has its poses, the reports name their files relative
/// to the capture folder, and a later run from another working folder finds them.
#[test]
fn the_default_command_on_the_relative_samples_shows_the_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = samples_copy(tmp.path());
    let reports = dir.join("reports");
    let sessions = walkdir::WalkDir::new(dir.join("sessions"))
        .into_iter()
        .flatten()
        .filter(|e| e.file_type().is_file())
        .count();
    let Some(screen) = in_terminal(tmp.path(), "", |keys| {
        wait_for("every session's report", || {
            count_reports(&reports) == sessions
        });
        std::thread::sleep(Duration::from_millis(500));
        // The detail pane to the figure, then quit once it is drawn.
        keys.write_all(b"vv").unwrap();
        keys.flush().unwrap();
        std::thread::sleep(Duration::from_secs(3));
        keys.write_all(b"q").unwrap();
    }) else {
        return;
    };
    assert!(screen.contains("furi-exit=0"), "{screen}");
    assert!(!screen.contains("No poses for this furi"), "{screen}");
    // The screen is drawn as differences, so words may be split by cursor moves; the
    // braille cells are the figure's.
    assert!(braille(&screen) > 8, "{screen}");
    // The reports name the session and the teacher's files under the capture folder.
    let json = walkdir::WalkDir::new(&reports)
        .into_iter()
        .flatten()
        .find(|e| e.path().extension().is_some_and(|x| x == "json"))
        .unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json.path()).unwrap()).unwrap();
    let session = report["session"]["file"].as_str().unwrap();
    assert!(session.starts_with("sessions/"), "{session}");
    assert!(dir.join(session).is_file());
    for r in report["story"]["references"].as_array().unwrap() {
        let file = r["file"].as_str().unwrap();
        assert!(file.starts_with("teacher/"), "{file}");
        assert!(dir.join(file).is_file(), "{file}");
    }
    // From another working folder, on the absolute path: loaded from the reports, and
    // the figure still has its poses.
    let absolute = dir.display().to_string();
    let Some(again) = in_terminal(Path::new("/"), &format!("watch '{absolute}'"), |keys| {
        std::thread::sleep(Duration::from_secs(4));
        keys.write_all(b"vv").unwrap();
        keys.flush().unwrap();
        std::thread::sleep(Duration::from_secs(3));
        keys.write_all(b"q").unwrap();
    }) else {
        return;
    };
    assert!(again.contains("done (report)"), "{again}");
    assert!(!again.contains("No poses for this furi"), "{again}");
    assert!(braille(&again) > 8, "{again}");
}

/// Defect 3, in a real terminal: with `NO_COLOR` the selection is sent in reverse
/// video and no colour sequence follows it (crossterm writes NO_COLOR's colour
/// sequences empty, `ESC[;m`, which resets every attribute).
#[test]
fn no_color_keeps_reverse_video_in_the_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = samples_copy(tmp.path());
    let args = format!("watch '{}'", dir.display());
    let Some(screen) = in_terminal_with(Path::new("/"), &args, &[("NO_COLOR", "1")], |keys| {
        std::thread::sleep(Duration::from_secs(3));
        keys.write_all(b"q").unwrap();
    }) else {
        return;
    };
    assert!(screen.contains("furi-exit=0"), "{screen}");
    assert!(
        screen.contains(";7m") || screen.contains("[7m"),
        "no reverse video: {screen:?}"
    );
    assert!(
        !screen.contains("\x1b[;m"),
        "a colour sequence that resets reverse video: {screen:?}"
    );
    assert!(!screen.contains("\x1b[38;"), "a colour: {screen:?}");
}

fn run(args: &[&str], cwd: &Path) -> Output {
    furi().args(args).current_dir(cwd).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Defect 6: the command line uses the capture folder's furi.toml, says so, and an
/// option given overrides it; `furi eval DIR` too.
#[test]
fn the_command_line_uses_the_capture_folders_furi_toml() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = samples_copy(tmp.path());
    std::fs::write(
        dir.join("furi.toml"),
        "[analysis]\ncriterion = \"anchored\"\n",
    )
    .unwrap();
    let session = "samples/sessions/fuji_musume/s1_take1.csv";
    let out = run(&["analyze", session, "--json"], tmp.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["method"]["criterion"], "anchored");
    assert!(
        text(&out.stderr).contains("options from samples/furi.toml"),
        "{}",
        text(&out.stderr)
    );
    let out = run(
        &["analyze", session, "--json", "--criterion", "features"],
        tmp.path(),
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["method"]["criterion"], "features", "the option wins");
    let out = run(&["analyze", session, "--json", "--no-config"], tmp.path());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["method"]["criterion"], "features");
    // eval reads it too.
    let out = run(&["eval", "samples", "--json"], tmp.path());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["criterion"], "anchored", "{}", text(&out.stderr));
    // A furi.toml that cannot be used is an error naming it, not a silent default.
    std::fs::write(dir.join("furi.toml"), "[analysis]\ncriterion = \"best\"\n").unwrap();
    let out = run(&["analyze", session], tmp.path());
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("samples/furi.toml") && err.contains("unknown criterion 'best'"),
        "{err}"
    );
}

/// `furi analyze SESSION` without `--teacher` in a capture folder, and `furi analyze
/// DIR`: one line per session.
#[test]
fn analyze_finds_the_story_and_takes_a_whole_folder() {
    let here = samples();
    let session = here.join("sessions/fuji_musume/s1_take1.csv");
    let out = stdout_of(furi().arg("analyze").arg(&session).arg("--json"));
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["story"]["name"], "fuji_musume");
    let out = run(&["analyze", "/etc/hostname"], Path::new("/"));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("--teacher"),
        "{}",
        text(&out.stderr)
    );
    let table = text(&stdout_of(furi().arg("analyze").arg(&here)));
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 15, "{table}");
    assert!(
        lines[0].starts_with("sessions/fuji_musume/s1_take1.csv")
            && lines[0].contains("fuji_musume")
            && lines[0].contains("score")
            && lines[0].contains("3/3 found"),
        "{table}"
    );
    assert!(
        table.contains("2/3 found"),
        "s2_take3 leaves a furi out: {table}"
    );
    assert_eq!(lines[14], "14 sessions, 14 analysed, 0 failed");
    assert!(!table.contains("-0.00"), "{table}");
}

/// Defect 12: an absent furi has null times (it is nowhere) and its confidence is
/// the probability that it is absent; `-0.000` is never printed.
#[test]
fn an_absent_furi_has_null_times() {
    let session = samples().join("sessions/fuji_musume/s2_take3.csv");
    let v = json_of(furi().arg("analyze").arg(&session).arg("--json"));
    let absent: Vec<&serde_json::Value> = v["furi"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["present"] == false)
        .collect();
    assert_eq!(absent.len(), 1);
    assert!(absent[0]["start_s"].is_null() && absent[0]["end_s"].is_null());
    let c = absent[0]["confidence"].as_f64().unwrap();
    assert!((0.5..=1.0).contains(&c), "{c}");
    let table = text(&stdout_of(furi().arg("analyze").arg(&session)));
    assert!(!table.contains("-0.000"), "{table}");
    // The reports the watcher loads again read the nulls back.
    let report = furi::report::Report::from_json(&serde_json::to_string(&v).unwrap()).unwrap();
    assert!(report.furi.iter().any(|f| !f.present && f.start_s.is_nan()));
}

/// Defect 12: `angles --help` has no `--criterion`; a capture folder's `teacher/`
/// given as the story folder names the stories in it.
#[test]
fn angles_has_no_criterion_and_teacher_suggests_the_stories() {
    let help = text(&stdout_of(furi().args(["angles", "--help"])));
    assert!(!help.contains("--criterion"), "{help}");
    assert!(help.contains("--no-config"), "{help}");
    let session = samples().join("sessions/fuji_musume/s1_take1.csv");
    let out = furi()
        .arg("analyze")
        .arg(&session)
        .arg("--teacher")
        .arg(samples().join("teacher"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("fuji_musume, haru_no_umi") && err.contains("teacher/fuji_musume"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// A TRC of a sample session turned so that z is up (the Vicon habit).
fn z_up_trc(session: &Path) -> String {
    let csv = std::fs::read_to_string(session).unwrap();
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let labels: Vec<&str> = header[2..]
        .chunks(3)
        .map(|c| c[0].strip_suffix("_x").unwrap())
        .collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let rate = 60;
    let mut out = format!(
        "PathFileType\t4\t(X/Y/Z)\tz_up.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n{rate}\t{rate}\t{}\t{}\tmm\nFrame#\tTime",
        rows.len(),
        labels.len()
    );
    for l in &labels {
        out.push_str(&format!("\t{l}\t\t"));
    }
    out.push_str("\n\t");
    for i in 1..=labels.len() {
        out.push_str(&format!("\tX{i}\tY{i}\tZ{i}"));
    }
    out.push('\n');
    for (f, row) in rows.iter().enumerate() {
        out.push_str(&format!("{}\t{}", f + 1, row[1]));
        for xyz in row[2..].chunks(3) {
            // y up to z up: (x, y, z) -> (x, -z, y).
            match (
                xyz[0].parse::<f64>(),
                xyz[1].parse::<f64>(),
                xyz[2].parse::<f64>(),
            ) {
                (Ok(x), Ok(y), Ok(z)) => out.push_str(&format!("\t{x}\t{}\t{y}", -z)),
                _ => out.push_str("\t\t\t"),
            }
        }
        out.push('\n');
    }
    out
}

/// Defect 5: `furi convert` of a z-up file writes y up, as furi CSV is read, so the
/// converted file works in `furi angles`.
#[test]
fn convert_turns_a_z_up_file_to_y_up() {
    let tmp = tempfile::tempdir().unwrap();
    let trc = tmp.path().join("take.trc");
    let session = samples().join("sessions/fuji_musume/s1_take1.csv");
    std::fs::write(&trc, z_up_trc(&session)).unwrap();
    let csv = tmp.path().join("take.csv");
    let out = furi()
        .arg("convert")
        .arg(&trc)
        .args(["--to", "csv", "-o"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("turned to y up"),
        "{}",
        text(&out.stderr)
    );
    let converted = text(&stdout_of(furi().arg("angles").arg(&csv)));
    let original = text(&stdout_of(furi().arg("angles").arg(&session)));
    // The same angles as the original y-up session (the first line names the file).
    assert_eq!(
        converted.lines().skip(1).collect::<Vec<_>>(),
        original.lines().skip(1).collect::<Vec<_>>()
    );
}

/// Defect 10: takes of different stories are an error (exit 1); a furi missing from
/// one take is named.
#[test]
fn compare_says_what_it_cannot_compare() {
    let s = samples();
    let a = s.join("sessions/fuji_musume/s2_take1.csv");
    let other = s.join("sessions/haru_no_umi/s1_take1.csv");
    let out = furi()
        .arg("compare")
        .arg(&a)
        .arg(&other)
        .arg("--teacher")
        .arg(s.join("teacher/fuji_musume"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("of story 'fuji_musume'")
            && text(&out.stderr).contains("of story 'haru_no_umi'"),
        "{}",
        text(&out.stderr)
    );
    // Outside a capture folder the stories are not known: still nothing in common.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::copy(&a, tmp.path().join("a.csv")).unwrap();
    std::fs::copy(&other, tmp.path().join("b.csv")).unwrap();
    let out = furi()
        .arg("compare")
        .arg(tmp.path().join("a.csv"))
        .arg(tmp.path().join("b.csv"))
        .arg("--teacher")
        .arg(s.join("teacher/fuji_musume"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    assert!(
        text(&out.stderr).contains("nothing to compare"),
        "{}",
        text(&out.stderr)
    );
    // s2_take3 leaves 02_mikaeri out: named, the rest compared.
    let out = furi()
        .arg("compare")
        .arg(&a)
        .arg(s.join("sessions/fuji_musume/s2_take3.csv"))
        .arg("--teacher")
        .arg(s.join("teacher/fuji_musume"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("left out: 02_mikaeri (absent from"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        text(&out.stdout).lines().count(),
        3,
        "{}",
        text(&out.stdout)
    );
}

/// Defect 11: a teacher file's problems are warned, naming the file: a TRC header
/// claiming 2,000,000,000 frames, values of 1e308 mm (missing samples, not numbers),
/// waist markers missing for a long stretch, and a folder named like a teacher file.
#[test]
fn teacher_files_problems_are_warned() {
    let tmp = tempfile::tempdir().unwrap();
    let story = tmp.path().join("story");
    std::fs::create_dir_all(&story).unwrap();
    let teacher = samples().join("teacher/fuji_musume");
    // 01: a value of 1e308 mm in a cell.
    let text01 = std::fs::read_to_string(teacher.join("01_sashi_ogi.csv")).unwrap();
    let mut lines: Vec<String> = text01.lines().map(String::from).collect();
    let at = lines.len() / 2;
    let mut cells: Vec<String> = lines[at].split(',').map(String::from).collect();
    cells[5] = "1e308".into();
    lines[at] = cells.join(",");
    std::fs::write(story.join("01_sashi_ogi.csv"), lines.join("\n") + "\n").unwrap();
    // 02: the waist markers (19, 20, 21) missing for a long stretch.
    let text02 = std::fs::read_to_string(teacher.join("02_mikaeri.csv")).unwrap();
    let mut lines: Vec<String> = text02.lines().map(String::from).collect();
    let header: Vec<String> = lines[0].split(',').map(String::from).collect();
    let waist: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| ["19_", "20_", "21_"].iter().any(|p| h.starts_with(p)))
        .map(|(i, _)| i)
        .collect();
    let n = lines.len();
    for line in lines.iter_mut().take(n * 3 / 4).skip(n / 2) {
        let mut cells: Vec<String> = line.split(',').map(String::from).collect();
        for &i in &waist {
            cells[i].clear();
        }
        *line = cells.join(",");
    }
    std::fs::write(story.join("02_mikaeri.csv"), lines.join("\n") + "\n").unwrap();
    // 03: a TRC whose header claims 2,000,000,000 frames.
    let trc = z_up_trc(&teacher.join("03_kazashi.csv"));
    let frames = trc
        .lines()
        .nth(2)
        .unwrap()
        .split('\t')
        .nth(2)
        .unwrap()
        .to_string();
    let trc = trc.replacen(&format!("\t{frames}\t"), "\t2000000000\t", 1);
    std::fs::write(story.join("03_kazashi.trc"), trc).unwrap();
    // A folder named like a teacher file.
    std::fs::create_dir_all(story.join("04_x.csv")).unwrap();
    std::fs::copy(teacher.join("story.toml"), story.join("story.toml")).unwrap();
    let session = samples().join("sessions/fuji_musume/s1_take1.csv");
    let out = furi()
        .arg("analyze")
        .arg(&session)
        .arg("--teacher")
        .arg(&story)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    let has = |file: &str, what: &str| {
        warnings
            .iter()
            .any(|w| w.contains(file) && w.contains(what))
    };
    assert!(
        has("01_sashi_ogi.csv", "beyond any capture volume"),
        "{warnings:#?}"
    );
    assert!(
        has("02_mikaeri.csv", "waist triangle missing"),
        "{warnings:#?}"
    );
    assert!(has("03_kazashi.trc", "2000000000"), "{warnings:#?}");
    assert!(has("04_x.csv", "not a file"), "{warnings:#?}");
    // Without --json, on standard error.
    let out = furi()
        .arg("analyze")
        .arg(&session)
        .arg("--teacher")
        .arg(&story)
        .output()
        .unwrap();
    let err = text(&out.stderr);
    assert!(
        err.lines()
            .any(|l| l.contains("warning") && l.contains("01_sashi_ogi.csv")),
        "{err}"
    );
}

/// Defect 9: a writer that pauses longer than the settle time between chunks leaves
/// the session `waiting`, never an error, until it is complete; and furi.toml sets
/// the settle time.
#[test]
fn a_writer_pausing_between_chunks_never_makes_an_error() {
    use furi::app::config::WatchSettings;
    let tmp = crate::util::live::capture_folder();
    let dir = tmp.path().to_path_buf();
    std::fs::write(dir.join("furi.toml"), "[watch]\nsettle = 0.5\n").unwrap();
    let live = crate::util::live::Live::start(WatchSettings::new(&dir));
    live.wait_until("the settle time is read", |app| {
        app.sessions.settle() == Duration::from_millis(500)
    });
    let bytes = crate::util::live::sample_session("fuji_musume", "s1_take1.csv");
    // Cut in the middle of a row: the first half does not parse.
    let mut cut = bytes.len() / 2;
    while bytes[cut] != b',' {
        cut += 1;
    }
    let path = dir.join("sessions/fuji_musume/s1_take1.csv");
    std::fs::write(&path, &bytes[..cut]).unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    file.write_all(&bytes[cut..]).unwrap();
    drop(file);
    live.wait_until("the whole take analysed", |app| {
        crate::util::live::settled(app, 1)
            && crate::util::live::rows(app)[0].report_size == Some(bytes.len() as u64)
    });
    let log = live.log();
    assert!(
        log.failed.is_empty(),
        "an error was shown: {:?}",
        log.failed
    );
    drop(log);
    live.stop();
}
