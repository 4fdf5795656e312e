//! Rendered frames of the TUI on ratatui's TestBackend, at 80x24 and 120x40. The
//! state is driven by scripted watcher and worker events with injected time; the
//! reports are fixtures built here (the data the panes render), not analysis results.

use furi::analysis::Options;
use furi::app::event::{
    AppEvent, Effect, FuriFigure, JobId, Outcome, Pose, SessionFigures, WatchEvent, WatcherMode,
    WorkerEvent,
};
use furi::app::layout::CaptureLayout;
use furi::app::stamp::FileStamp;
use furi::app::tui::state::App;
use furi::app::tui::ui;
use furi::body_frame::BodyPos;
use furi::marker_set::Role;
use furi::report::{
    AngleDiff, AngleTrace, FuriResult, MethodInfo, ReferenceInfo, Report, SessionInfo, StoryInfo,
    Summary,
};
use glam::Vec3;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

const DIR: &str = "/lab/capture";
const SIZES: [(u16, u16); 2] = [(80, 24), (120, 40)];
const POINTS: usize = 60;

fn session(rel: &str) -> PathBuf {
    PathBuf::from(DIR).join("sessions").join(rel)
}

fn stamp(ms: i64) -> FileStamp {
    FileStamp {
        size: 1_000_000 + ms as u64,
        modified_ms: Some(1_700_000_000_000 + ms),
    }
}

fn t(s: u64) -> Duration {
    Duration::from_secs(s)
}

struct FuriSpec {
    name: &'static str,
    start: f64,
    end: f64,
    teacher: f64,
    present: bool,
    confidence: f64,
    score: f64,
}

fn wave(n: usize, amp: f32, phase: f32, offset: f32) -> Vec<Option<f32>> {
    (0..n)
        .map(|i| Some(offset + amp * (i as f32 / n as f32 * std::f32::consts::TAU + phase).sin()))
        .collect()
}

fn furi_result(i: usize, s: &FuriSpec, rate: f64) -> FuriResult {
    let duration = s.end - s.start;
    let diff = duration - s.teacher;
    let (traces, angles, tempo, aligned) = if s.present {
        let names = [
            "r_elbow",
            "l_elbow",
            "r_knee",
            "spine_elevation",
            "head_azimuth",
        ];
        let traces: Vec<AngleTrace> = names
            .iter()
            .enumerate()
            .map(|(k, n)| AngleTrace {
                name: n.to_string(),
                student: wave(POINTS, 30.0, k as f32, 90.0),
                teacher: wave(POINTS, 25.0, k as f32 + 0.3, 95.0),
            })
            .collect();
        let angles = names
            .iter()
            .enumerate()
            .map(|(k, n)| AngleDiff {
                name: n.to_string(),
                mean_abs_diff_deg: 4.0 + 2.5 * k as f64,
                rms_diff_deg: 5.0 + 3.0 * k as f64,
                mean_diff_deg: -1.0 + k as f64,
            })
            .collect();
        let tempo = (0..POINTS)
            .map(|k| 12.0 * ((k as f64) / 9.0 + i as f64).sin())
            .collect();
        let start_frame = (s.start * rate) as usize;
        let frames = ((s.end - s.start) * rate) as usize;
        let aligned = (0..POINTS)
            .map(|k| [start_frame + k * frames / POINTS, 120 + k * 5])
            .collect();
        (traces, angles, tempo, aligned)
    } else {
        (Vec::new(), Vec::new(), Vec::new(), Vec::new())
    };
    FuriResult {
        name: s.name.to_string(),
        present: s.present,
        confidence: s.confidence,
        start_s: s.start,
        end_s: s.end,
        duration_s: if s.present { duration } else { 0.0 },
        teacher_duration_s: s.teacher,
        duration_diff_s: diff,
        duration_diff_pct: diff / s.teacher * 100.0,
        cost: 0.08 + 0.01 * i as f64,
        start_frame: (s.start * rate) as usize,
        end_frame: (s.end * rate) as usize,
        score: s.score,
        angles,
        chains: Vec::new(),
        tempo_pct: tempo,
        traces,
        aligned_frames: aligned,
        start_placed_by: "movement".into(),
        end_placed_by: "movement".into(),
    }
}

fn report(file: &str, story: &str, duration: f64, specs: &[FuriSpec]) -> Arc<Report> {
    let rate = 120.0;
    let furi: Vec<FuriResult> = specs
        .iter()
        .enumerate()
        .map(|(i, s)| furi_result(i, s, rate))
        .collect();
    let present: Vec<&FuriResult> = furi.iter().filter(|f| f.present).collect();
    let score = furi
        .iter()
        .map(|f| if f.present { f.score } else { 0.0 })
        .sum::<f64>()
        / furi.len() as f64;
    Arc::new(Report {
        schema: 1,
        furi_version: "0.1.0".into(),
        session: SessionInfo {
            file: session(file).display().to_string(),
            format: "native-csv".into(),
            file_size: 1,
            modified_unix_ms: Some(1),
            rate_hz: rate,
            frames: (duration * rate) as usize,
            duration_s: duration,
            marker_set: "paper32".into(),
            up: "+y".into(),
            gaps: Vec::new(),
        },
        story: StoryInfo {
            name: story.into(),
            dir: format!("{DIR}/teacher/{story}"),
            references: specs
                .iter()
                .map(|s| ReferenceInfo {
                    name: s.name.into(),
                    file: format!("{}.csv", s.name),
                    start_s: 1.0,
                    end_s: 1.0 + s.teacher,
                    duration_s: s.teacher,
                    trimmed_by: "story.toml".into(),
                })
                .collect(),
        },
        method: MethodInfo {
            criterion: "features".into(),
            features: "posture".into(),
            step_pattern: "symmetric".into(),
        },
        summary: Summary {
            furi_found: present.len(),
            furi_expected: furi.len(),
            score,
            total_duration_diff_s: present.iter().map(|f| f.duration_diff_s).sum(),
            mean_abs_duration_diff_s: present.iter().map(|f| f.duration_diff_s.abs()).sum::<f64>()
                / present.len().max(1) as f64,
        },
        furi,
        warnings: Vec::new(),
    })
}

fn hanami_take1() -> Arc<Report> {
    report(
        "hanami/take1.csv",
        "hanami",
        31.5,
        &[
            FuriSpec {
                name: "01_hiraki",
                start: 2.10,
                end: 8.45,
                teacher: 6.20,
                present: true,
                confidence: 0.97,
                score: 88.4,
            },
            FuriSpec {
                name: "02_sashi",
                start: 9.80,
                end: 17.90,
                teacher: 7.10,
                present: true,
                confidence: 0.91,
                score: 71.2,
            },
            FuriSpec {
                name: "03_kaeshi",
                start: 19.20,
                end: 23.00,
                teacher: 4.60,
                present: true,
                confidence: 0.84,
                score: 55.0,
            },
            FuriSpec {
                name: "04_ogi",
                start: 0.0,
                end: 0.0,
                teacher: 5.00,
                present: false,
                confidence: 0.12,
                score: 0.0,
            },
        ],
    )
}

fn hanami_take0() -> Arc<Report> {
    report(
        "hanami/take0.csv",
        "hanami",
        28.0,
        &[
            FuriSpec {
                name: "01_hiraki",
                start: 1.90,
                end: 8.00,
                teacher: 6.20,
                present: true,
                confidence: 0.95,
                score: 92.0,
            },
            FuriSpec {
                name: "02_sashi",
                start: 8.90,
                end: 16.20,
                teacher: 7.10,
                present: true,
                confidence: 0.93,
                score: 84.5,
            },
            FuriSpec {
                name: "03_kaeshi",
                start: 16.90,
                end: 21.60,
                teacher: 4.60,
                present: true,
                confidence: 0.90,
                score: 80.1,
            },
            FuriSpec {
                name: "04_ogi",
                start: 22.10,
                end: 27.00,
                teacher: 5.00,
                present: true,
                confidence: 0.88,
                score: 77.3,
            },
        ],
    )
}

/// A standing body, the arms moved by `lift` (mm), corrected body frame.
fn pose(lift: f32, lean: f32) -> Pose {
    let mut p = [BodyPos::MISSING; Role::COUNT];
    let mut set = |r: Role, x: f32, y: f32, z: f32| p[r.index()] = BodyPos(Vec3::new(x, y, z));
    set(Role::WaistBack, 0.0, 0.0, -90.0);
    set(Role::WaistLeft, 130.0, 0.0, 30.0);
    set(Role::WaistRight, -130.0, 0.0, 30.0);
    set(Role::Chest, 0.0, 420.0, lean);
    set(Role::ShoulderRef, 40.0, 440.0, lean - 60.0);
    set(Role::LShoulder, 190.0, 430.0, lean);
    set(Role::LElbow, 230.0, 170.0 + lift * 0.3, lean + 40.0);
    set(Role::LHand, 240.0, -60.0 + lift * 0.6, lean + 120.0);
    set(Role::RShoulder, -190.0, 430.0, lean);
    set(Role::RElbow, -260.0, 200.0 + lift, lean + 60.0);
    set(Role::RHand, -300.0, -20.0 + lift * 2.0, lean + 150.0);
    set(Role::Fan, -320.0, 40.0 + lift * 2.0, lean + 230.0);
    set(Role::HeadLeft, 70.0, 620.0, lean + 60.0);
    set(Role::HeadRight, -70.0, 620.0, lean + 60.0);
    set(Role::HeadTop, 0.0, 720.0, lean);
    set(Role::LKnee, 110.0, -450.0, 60.0);
    set(Role::RKnee, -110.0, -450.0, 60.0);
    set(Role::LFoot, 120.0, -900.0, 0.0);
    set(Role::RFoot, -120.0, -900.0, 0.0);
    p
}

fn figures(report: &Report) -> SessionFigures {
    SessionFigures {
        furi: report
            .furi
            .iter()
            .map(|f| {
                f.present.then(|| FuriFigure {
                    student: (0..POINTS).map(|k| pose(k as f32 * 6.0, 20.0)).collect(),
                    teacher: (0..POINTS).map(|k| pose(k as f32 * 5.0, 0.0)).collect(),
                })
            })
            .collect(),
    }
}

/// An app on the folder, sized, with the watcher's opening events.
fn app(size: (u16, u16)) -> App {
    let mut app = App::new(CaptureLayout::new(DIR), DIR);
    app.handle(AppEvent::Input(Event::Resize(size.0, size.1)), t(0));
    app.handle(AppEvent::Watch(WatchEvent::Mode(WatcherMode::Native)), t(0));
    app.handle(
        AppEvent::Watch(WatchEvent::Config {
            options: Arc::new(Options::default()),
            error: None,
        }),
        t(0),
    );
    app.handle(
        AppEvent::Watch(WatchEvent::Stories(vec!["hanami".into(), "momiji".into()])),
        t(0),
    );
    app.handle(
        AppEvent::Watch(WatchEvent::Notice(format!("listed {DIR}"))),
        t(1),
    );
    app
}

fn analyse_jobs(effects: &[Effect]) -> Vec<JobId> {
    effects
        .iter()
        .filter_map(|e| match e {
            Effect::Analyse(j) => Some(j.id),
            _ => None,
        })
        .collect()
}

/// Answers the figure requests the app made, with poses for the report.
fn answer_figures(app: &mut App, effects: Vec<Effect>, now: Duration) {
    for e in effects {
        if let Effect::Figures(job) = e {
            let result = Ok(Arc::new(figures(&job.report)));
            let more = app.handle(
                AppEvent::Worker(WorkerEvent::Figures {
                    job: job.id,
                    result,
                }),
                now,
            );
            assert!(more.is_empty());
        }
    }
}

fn ready(app: &mut App, rel: &str, story: Option<&str>, ms: i64, now: Duration) -> JobId {
    let effects = app.handle(
        AppEvent::Watch(WatchEvent::SessionReady {
            path: session(rel),
            story: story.map(String::from),
            stamp: stamp(ms),
        }),
        now,
    );
    let jobs = analyse_jobs(&effects);
    assert_eq!(jobs.len(), 1, "one analysis per ready session: {effects:?}");
    jobs[0]
}

fn worker(app: &mut App, event: WorkerEvent, now: Duration) -> Vec<Effect> {
    app.handle(AppEvent::Worker(event), now)
}

fn key(app: &mut App, code: KeyCode, now: Duration) -> Vec<Effect> {
    app.handle(
        AppEvent::Input(Event::Key(KeyEvent::new(code, KeyModifiers::NONE))),
        now,
    )
}

fn render(app: &App, size: (u16, u16)) -> String {
    let mut terminal = Terminal::new(TestBackend::new(size.0, size.1)).unwrap();
    terminal.draw(|f| ui::draw(app, f)).unwrap();
    terminal.backend().to_string()
}

fn snapshot(name: &str, app: &App, size: (u16, u16)) {
    let frame = render(app, size);
    insta::assert_snapshot!(format!("{name}_{}x{}", size.0, size.1), frame);
}

#[test]
fn empty_folder() {
    for size in SIZES {
        let app = app(size);
        let frame = render(&app, size);
        assert!(frame.contains("No sessions yet"), "{frame}");
        assert!(frame.contains("0 sessions"));
        snapshot("empty", &app, size);
    }
}

/// Three sessions: one still being written, one analysing, one queued behind it.
fn loading(size: (u16, u16)) -> App {
    let mut app = app(size);
    app.handle(
        AppEvent::Watch(WatchEvent::SessionWaiting {
            path: session("hanami/take3.csv"),
            story: Some("hanami".into()),
            stamp: Some(stamp(3_000)),
        }),
        t(5),
    );
    let job = ready(&mut app, "hanami/take2.csv", Some("hanami"), 2_000, t(6));
    worker(&mut app, WorkerEvent::Started { job }, t(6));
    worker(
        &mut app,
        WorkerEvent::Progress {
            job,
            fraction: 0.42,
        },
        t(8),
    );
    ready(&mut app, "momiji/take1.trc", Some("momiji"), 1_000, t(9));
    // Select the session being analysed.
    key(&mut app, KeyCode::Down, t(9));
    app
}

#[test]
fn sessions_loading_with_progress() {
    for size in SIZES {
        let app = loading(size);
        let frame = render(&app, size);
        assert!(frame.contains("analysing  42%"), "{frame}");
        assert!(frame.contains("queued"));
        assert!(frame.contains("waiting"));
        snapshot("loading", &app, size);
    }
}

/// A finished session beside an older one loaded from its report.
fn finished(size: (u16, u16)) -> App {
    let mut app = app(size);
    app.handle(
        AppEvent::Watch(WatchEvent::SessionCurrent {
            path: session("hanami/take0.csv"),
            story: Some("hanami".into()),
            stamp: stamp(500),
            report: hanami_take0(),
        }),
        t(1),
    );
    let job = ready(&mut app, "hanami/take1.csv", Some("hanami"), 1_000, t(2));
    worker(&mut app, WorkerEvent::Started { job }, t(2));
    let report = hanami_take1();
    let outcome = Outcome::Analysed {
        report,
        story: "hanami".into(),
        write_error: None,
    };
    let effects = worker(&mut app, WorkerEvent::Finished { job, outcome }, t(14));
    answer_figures(&mut app, effects, t(14));
    // The second furi, a third of the way in.
    let effects = key(&mut app, KeyCode::Char(']'), t(15));
    answer_figures(&mut app, effects, t(15));
    for _ in 0..20 {
        key(&mut app, KeyCode::Right, t(15));
    }
    app
}

#[test]
fn finished_session_with_its_furi() {
    for size in SIZES {
        let app = finished(size);
        let frame = render(&app, size);
        assert!(frame.contains("02_sashi"), "{frame}");
        assert!(
            frame.contains("+14.1%"),
            "duration difference of 02_sashi: {frame}"
        );
        assert!(frame.contains("done (report)"));
        assert!(frame.contains("absent"));
        snapshot("finished", &app, size);
    }
}

#[test]
fn finished_session_detail_views_cycle_at_80x24() {
    let size = (80, 24);
    let mut app = finished(size);
    let effects = key(&mut app, KeyCode::Char('v'), t(16));
    assert!(effects.is_empty());
    let frame = render(&app, size);
    assert!(frame.contains("Tempo"), "{frame}");
    snapshot("finished_tempo", &app, size);
    let effects = key(&mut app, KeyCode::Char('v'), t(16));
    answer_figures(&mut app, effects, t(16));
    let frame = render(&app, size);
    assert!(frame.contains("Figure"), "{frame}");
    snapshot("finished_figure", &app, size);
}

#[test]
fn error_rows_show_their_reason() {
    for size in SIZES {
        let mut app = app(size);
        let job = ready(&mut app, "hanami/broken.csv", Some("hanami"), 2_000, t(3));
        worker(&mut app, WorkerEvent::Started { job }, t(3));
        let reason = "line 412: expected 59 columns, found 17".to_string();
        worker(
            &mut app,
            WorkerEvent::Finished {
                job,
                outcome: Outcome::Failed(reason),
            },
            t(4),
        );
        // A story with no teacher folder fails without a job.
        let effects = app.handle(
            AppEvent::Watch(WatchEvent::SessionReady {
                path: session("sakura/take1.csv"),
                story: Some("sakura".into()),
                stamp: stamp(1_000),
            }),
            t(5),
        );
        assert!(analyse_jobs(&effects).is_empty());
        let frame = render(&app, size);
        assert!(frame.contains("error: line 412"), "{frame}");
        assert!(frame.contains("error: no teacher"), "{frame}");
        // The selected row's whole reason is in the timeline pane.
        assert!(
            frame.contains("│line 412: expected 59 columns, found 17"),
            "{frame}"
        );
        snapshot("error", &app, size);
    }
}

#[test]
fn help_overlay() {
    for size in SIZES {
        let mut app = finished(size);
        key(&mut app, KeyCode::Char('?'), t(20));
        let frame = render(&app, size);
        assert!(frame.contains("quit"), "{frame}");
        snapshot("help", &app, size);
        // Any key closes it, and does nothing else.
        let before = app.furi;
        key(&mut app, KeyCode::Char(']'), t(21));
        assert!(!app.help);
        assert_eq!(app.furi, before);
    }
}

#[test]
fn config_error_and_polling_fallback_show_in_the_status_line() {
    let size = (120, 40);
    let mut app = app(size);
    let mode = WatcherMode::Polling {
        interval: Duration::from_secs(2),
        reason: Some("inotify limit reached".into()),
    };
    app.handle(AppEvent::Watch(WatchEvent::Mode(mode)), t(2));
    let error = Some(
        "furi.toml: [analysis] unknown criterion 'best' (features or anchored) (defaults used)"
            .into(),
    );
    app.handle(
        AppEvent::Watch(WatchEvent::Config {
            options: Arc::new(Options::default()),
            error,
        }),
        t(2),
    );
    let frame = render(&app, size);
    assert!(frame.contains("polling 2s (fallback)"), "{frame}");
    assert!(
        frame.contains("furi.toml: [analysis] unknown criterion"),
        "{frame}"
    );
    snapshot("config_error", &app, size);
}

#[test]
fn newest_session_first_and_keys_move_the_selection() {
    let size = (80, 24);
    let mut app = finished(size);
    let sorted: Vec<String> = app
        .sessions
        .sorted()
        .iter()
        .map(|s| s.name.clone())
        .collect();
    assert_eq!(sorted, ["hanami/take1.csv", "hanami/take0.csv"]);
    assert_eq!(
        app.selected.as_deref(),
        Some(session("hanami/take1.csv").as_path())
    );
    key(&mut app, KeyCode::Char('j'), t(30));
    assert_eq!(
        app.selected.as_deref(),
        Some(session("hanami/take0.csv").as_path())
    );
    assert_eq!(
        (app.furi, app.point),
        (0, 0),
        "a new session starts at its first furi"
    );
    // Tab to the furi table, then j moves the furi.
    key(&mut app, KeyCode::Tab, t(30));
    key(&mut app, KeyCode::Char('j'), t(30));
    assert_eq!(app.furi, 1);
    // r asks for one analysis of the selected session.
    let effects = key(&mut app, KeyCode::Char('r'), t(31));
    assert_eq!(analyse_jobs(&effects).len(), 1);
    let quit = app.handle(
        AppEvent::Input(Event::Key(KeyEvent::new(
            KeyCode::Char('c'),
            KeyModifiers::CONTROL,
        ))),
        t(32),
    );
    assert!(quit.is_empty() && app.quit);
}

#[test]
fn nothing_is_garbled_at_small_sizes() {
    for size in [(40, 8), (60, 15), (80, 24), (100, 30), (39, 7)] {
        let app = finished(size);
        let frame = render(&app, size);
        let lines: Vec<&str> = frame.lines().collect();
        // TestBackend prints one quoted line per row, and names wide symbols drawn over.
        assert_eq!(lines.len(), size.1 as usize, "{frame}");
        for line in lines {
            assert!(
                line.starts_with('"') && line.ends_with('"'),
                "overdrawn cells at {size:?}: {line}"
            );
            assert_eq!(line.chars().count(), size.0 as usize + 2, "{line}");
        }
    }
}
