//! End to end: the watcher and workers (no terminal) on a temporary capture folder.
//! A small story is synthesised here (a teacher file per furi with its story.toml
//! span; sessions that dance them with pauses); sessions are written the ways capture
//! software writes them (slowly in chunks, to a .part name then renamed, directly
//! under sessions/), and their reports must appear. Waits are bounded (60 s), by
//! polling the file system; nothing asserts on timing.

use furi::app::config::WatchSettings;
use furi::app::event::{AppEvent, WatchEvent};
use furi::app::runtime::run_headless;
use furi::readers::native_csv;
use furi::recording::{Format, Recording, SourceMeta};
use furi::report::Report;
use furi::units::Hz;
use glam::Vec3;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const RATE: f64 = 120.0;
const STORY: &str = "hanami";
const WAIT: Duration = Duration::from_secs(60);

/// Joint angles of the synthetic dancer at one instant (radians).
#[derive(Clone, Copy, Default)]
struct Pose {
    right_arm_out: f32,
    left_arm_forward: f32,
    knee_bend: f32,
}

/// A furi: the pose over its own time 0..duration.
#[derive(Clone, Copy)]
enum Furi {
    /// The right arm raised sideways and lowered twice.
    Age,
    /// The left arm swung forward while the knees bend.
    Mawashi,
}

impl Furi {
    fn name(self) -> &'static str {
        match self {
            Furi::Age => "01_age",
            Furi::Mawashi => "02_mawashi",
        }
    }

    fn duration(self) -> f32 {
        match self {
            Furi::Age => 2.5,
            Furi::Mawashi => 3.0,
        }
    }

    fn pose(self, t: f32) -> Pose {
        let u = (t / self.duration()).clamp(0.0, 1.0);
        let bump = |k: f32| (1.0 - (std::f32::consts::TAU * k * u).cos()) / 2.0;
        match self {
            Furi::Age => Pose {
                right_arm_out: 1.3 * bump(2.0),
                ..Pose::default()
            },
            Furi::Mawashi => Pose {
                left_arm_forward: 1.1 * bump(1.0),
                knee_bend: 0.5 * bump(3.0),
                ..Pose::default()
            },
        }
    }
}

/// The paper's markers (label = paper number) for a pose, device frame y up, mm,
/// facing +z (the dancer's left is +x).
fn markers(p: Pose) -> Vec<(u8, Vec3)> {
    let v = Vec3::new;
    let r_shoulder = v(-180.0, 1420.0, 0.0);
    let r_dir = v(-p.right_arm_out.sin(), -p.right_arm_out.cos(), 0.0);
    let r_elbow = r_shoulder + 270.0 * r_dir;
    let r_hand = r_elbow + 250.0 * r_dir + v(0.0, 0.0, 30.0);
    let l_shoulder = v(180.0, 1420.0, 0.0);
    let l_dir = v(0.0, -p.left_arm_forward.cos(), p.left_arm_forward.sin());
    let l_elbow = l_shoulder + 270.0 * l_dir;
    let l_hand = l_elbow + 250.0 * l_dir + v(0.0, 0.0, 30.0);
    let knee_z = 40.0 + 180.0 * p.knee_bend.sin();
    let drop = 60.0 * p.knee_bend.sin();
    vec![
        (2, v(60.0, 1600.0, 60.0)),
        (3, v(-60.0, 1600.0, 60.0)),
        (4, v(0.0, 1700.0, 0.0)),
        (6, v(0.0, 1400.0, 0.0)),
        (8, l_shoulder),
        (9, l_elbow),
        (10, l_hand),
        (12, r_shoulder),
        (14, r_elbow),
        (15, r_hand),
        (18, v(60.0, 1440.0, -60.0)),
        (19, v(0.0, 1000.0 - drop, -80.0)),
        (20, v(120.0, 1000.0 - drop, 20.0)),
        (21, v(-120.0, 1000.0 - drop, 20.0)),
        (24, v(100.0, 550.0 - drop / 2.0, knee_z)),
        (25, v(-100.0, 550.0 - drop / 2.0, knee_z)),
        (26, v(100.0, 80.0, 0.0)),
        (27, v(-100.0, 80.0, 0.0)),
        (32, r_hand + 100.0 * r_dir),
    ]
}

/// A take: standing, then furi at `tempo` (1.1: 10 % slower) separated by pauses.
/// Returns the native CSV text.
fn take(parts: &[(Option<Furi>, f32)], tempo: f32) -> String {
    let mut poses = Vec::new();
    for (furi, seconds) in parts {
        let frames = (seconds * tempo * RATE as f32).round() as usize;
        for f in 0..frames {
            let t = f as f32 / RATE as f32 / tempo;
            poses.push(furi.map(|k| k.pose(t)).unwrap_or_default());
        }
    }
    let labels: Vec<String> = markers(Pose::default())
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    let positions: Vec<Vec3> = poses
        .iter()
        .enumerate()
        .flat_map(|(i, p)| {
            // A little deterministic wobble, as real markers have.
            let wobble = 0.3 * (i as f32 * 0.7).sin();
            markers(*p)
                .into_iter()
                .map(move |(_, m)| m + Vec3::splat(wobble))
        })
        .collect();
    let rec = Recording::new(
        Hz(RATE),
        labels,
        positions,
        SourceMeta::new(Format::NativeCsv),
    )
    .unwrap();
    let mut out = Vec::new();
    native_csv::write(&rec, &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

fn teacher_story(dir: &Path) {
    let story = dir.join("teacher").join(STORY);
    std::fs::create_dir_all(&story).unwrap();
    let mut toml = String::new();
    for furi in [Furi::Age, Furi::Mawashi] {
        let text = take(
            &[(None, 1.0), (Some(furi), furi.duration()), (None, 1.0)],
            1.0,
        );
        std::fs::write(story.join(format!("{}.csv", furi.name())), text).unwrap();
        toml.push_str(&format!(
            "[furi.{}]\nstart_s = 1.0\nend_s = {:.3}\n",
            furi.name(),
            1.0 + furi.duration()
        ));
    }
    std::fs::write(story.join("story.toml"), toml).unwrap();
}

fn session_text(tempo: f32) -> String {
    take(
        &[
            (None, 1.0),
            (Some(Furi::Age), Furi::Age.duration()),
            (None, 0.8),
            (Some(Furi::Mawashi), Furi::Mawashi.duration()),
            (None, 1.0),
        ],
        tempo,
    )
}

/// Writes like a capture program that keeps the file open: chunk after chunk.
fn write_slowly(path: &Path, text: &str, chunks: usize, pause: Duration) {
    let mut file = std::fs::File::create(path).unwrap();
    let bytes = text.as_bytes();
    let size = bytes.len().div_ceil(chunks);
    for chunk in bytes.chunks(size) {
        file.write_all(chunk).unwrap();
        file.flush().unwrap();
        std::thread::sleep(pause);
    }
}

/// Waits (bounded) for a report of `size` bytes of session to be written.
fn wait_for_report(path: &Path, size: usize) -> Report {
    let start = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(path)
            && let Ok(report) = Report::from_json(&text)
            && report.session.file_size == size as u64
        {
            return report;
        }
        assert!(
            start.elapsed() < WAIT,
            "no report {} after {WAIT:?}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The headless watcher on a folder, with a log of what it reported.
struct Watcher {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<std::io::Result<()>>>,
    events: Arc<Mutex<Vec<String>>>,
}

impl Watcher {
    fn start(settings: WatchSettings) -> Watcher {
        let stop = Arc::new(AtomicBool::new(false));
        let events = Arc::new(Mutex::new(Vec::new()));
        let (s, e) = (stop.clone(), events.clone());
        let thread = std::thread::spawn(move || {
            run_headless(&settings, &s, &mut |event| {
                let line = match event {
                    AppEvent::Watch(WatchEvent::SessionReady { path, .. }) => {
                        format!("ready {}", path.display())
                    }
                    AppEvent::Watch(WatchEvent::SessionCurrent { path, .. }) => {
                        format!("current {}", path.display())
                    }
                    AppEvent::Watch(WatchEvent::Mode(m)) => format!("mode {}", m.label()),
                    _ => return,
                };
                e.lock().unwrap().push(line);
            })
        });
        Watcher {
            stop,
            thread: Some(thread),
            events,
        }
    }

    fn events(&self) -> Vec<String> {
        self.events.lock().unwrap().clone()
    }

    fn wait_until(&self, what: &str, ok: impl Fn(&[String]) -> bool) {
        let start = Instant::now();
        while !ok(&self.events()) {
            assert!(start.elapsed() < WAIT, "{what}: {:?}", self.events());
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn stop(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.join().unwrap().unwrap();
        }
    }
}

fn check_report(report: &Report, session: &Path) {
    assert_eq!(report.story.name, STORY);
    assert_eq!(
        report.furi.len(),
        2,
        "{:?}",
        report.furi.iter().map(|f| &f.name).collect::<Vec<_>>()
    );
    assert_eq!(
        Path::new(&report.session.file).file_name(),
        session.file_name()
    );
    let meta = std::fs::metadata(session).unwrap();
    assert_eq!(
        report.session.file_size,
        meta.len(),
        "the report is for the complete file"
    );
}

#[test]
fn sessions_written_in_chunks_renamed_or_loose_get_reports() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    teacher_story(&dir);
    std::fs::create_dir_all(dir.join("sessions").join(STORY)).unwrap();
    let watcher = Watcher::start(WatchSettings::new(&dir));
    watcher.wait_until("the watcher starts", |e| {
        e.iter().any(|l| l.starts_with("mode"))
    });

    // 1. Written slowly into place, the file kept open.
    let take1 = dir.join("sessions").join(STORY).join("take1.csv");
    let text1 = session_text(1.1);
    write_slowly(&take1, &text1, 8, Duration::from_millis(150));
    // 2. Written to a temporary name, then renamed into place.
    let take2 = dir.join("sessions").join(STORY).join("take2.csv");
    let part = take2.with_extension("csv.part");
    let text2 = session_text(0.95);
    write_slowly(&part, &text2, 4, Duration::from_millis(50));
    std::fs::rename(&part, &take2).unwrap();
    // 3. Directly under sessions/: analysed against every story, the best one kept.
    let take3 = dir.join("sessions").join("take3.csv");
    let text3 = session_text(1.0);
    std::fs::write(&take3, &text3).unwrap();

    let reports = dir.join("reports").join(STORY);
    for (session, text) in [(&take1, &text1), (&take2, &text2), (&take3, &text3)] {
        let stem = session.file_stem().unwrap().to_str().unwrap();
        let report = wait_for_report(&reports.join(format!("{stem}.json")), text.len());
        check_report(&report, session);
        let csv = std::fs::read_to_string(reports.join(format!("{stem}.csv"))).unwrap();
        assert_eq!(csv.lines().count(), 1 + report.furi.len(), "{csv}");
    }
    let before = crate::util::live::fingerprint(&dir);
    watcher.stop();
    // Nothing but reports/ was written, and no temporary file is left there.
    assert_eq!(crate::util::live::fingerprint(&dir), before);
    let leftovers: Vec<_> = std::fs::read_dir(&reports)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // The capture folder holds exactly what the test wrote.
    let expected: Vec<PathBuf> = vec![
        dir.join("sessions").join(STORY).join("take1.csv"),
        dir.join("sessions").join(STORY).join("take2.csv"),
        dir.join("sessions").join("take3.csv"),
        dir.join("teacher").join(STORY).join("01_age.csv"),
        dir.join("teacher").join(STORY).join("02_mawashi.csv"),
        dir.join("teacher").join(STORY).join("story.toml"),
    ];
    let mut found: Vec<PathBuf> = before
        .keys()
        .map(|k| dir.join(k))
        .filter(|p| p.is_file())
        .collect();
    found.sort();
    let mut expected_sorted = expected;
    expected_sorted.sort();
    assert_eq!(found, expected_sorted);

    // Started again: every session is loaded from its current report, none analysed.
    let again = Watcher::start(WatchSettings::new(&dir));
    again.wait_until("all three loaded from their reports", |e| {
        e.iter().filter(|l| l.starts_with("current")).count() == 3
    });
    let reanalysed: Vec<String> = again
        .events()
        .into_iter()
        .filter(|l| l.starts_with("ready"))
        .collect();
    again.stop();
    assert!(reanalysed.is_empty(), "{reanalysed:?}");
}

#[test]
fn polling_sees_a_slow_writer_through() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    teacher_story(&dir);
    let mut settings = WatchSettings::new(&dir);
    settings.poll = Some(Duration::from_millis(300));
    let watcher = Watcher::start(settings);
    watcher.wait_until("the watcher starts polling", |e| {
        e.iter().any(|l| l == "mode polling 0.3s")
    });
    // The sessions folder appears only now, as on a share mounted late.
    let folder = dir.join("sessions").join(STORY);
    std::fs::create_dir_all(&folder).unwrap();
    let take = folder.join("take1.csv");
    let text = session_text(1.05);
    write_slowly(&take, &text, 6, Duration::from_millis(100));
    let json = dir.join("reports").join(STORY).join("take1.json");
    let report = wait_for_report(&json, text.len());
    check_report(&report, &take);
    let end_of_first = |r: &Report| r.story.references[0].end_s;
    assert!(
        (end_of_first(&report) - 3.5).abs() < 0.02,
        "{}",
        end_of_first(&report)
    );
    // The teacher's story.toml changes: the story is loaded again and the session
    // analysed against it again.
    let toml = dir.join("teacher").join(STORY).join("story.toml");
    let changed =
        std::fs::read_to_string(&toml)
            .unwrap()
            .replacen("end_s = 3.500", "end_s = 3.400", 1);
    std::fs::write(&toml, changed).unwrap();
    let start = Instant::now();
    loop {
        let text = std::fs::read_to_string(&json).unwrap_or_default();
        let report = Report::from_json(&text).ok();
        if report.is_some_and(|r| (end_of_first(&r) - 3.4).abs() < 0.02) {
            break;
        }
        assert!(
            start.elapsed() < WAIT,
            "report not redone after the teacher changed"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    watcher.stop();
}

#[test]
fn the_folder_deleted_and_made_again_is_watched_again() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("capture");
    teacher_story(&dir);
    let watcher = Watcher::start(WatchSettings::new(&dir));
    watcher.wait_until("the watcher starts", |e| {
        e.iter().any(|l| l.starts_with("mode"))
    });
    std::fs::remove_dir_all(&dir).unwrap();
    // Long enough for the folder check to see it gone (it looks every 2 s).
    std::thread::sleep(Duration::from_secs(3));
    teacher_story(&dir);
    let folder = dir.join("sessions").join(STORY);
    std::fs::create_dir_all(&folder).unwrap();
    let take = folder.join("take1.csv");
    let text = session_text(1.0);
    std::fs::write(&take, &text).unwrap();
    let report = wait_for_report(
        &dir.join("reports").join(STORY).join("take1.json"),
        text.len(),
    );
    check_report(&report, &take);
    watcher.stop();
}
