//! Rendered frames of the TUI on ratatui's TestBackend, at 80x24, 120x40 and 200x50,
//! in full colour, with the 16 base colours and without colour (`NO_COLOR`). The
//! state is driven by scripted watcher and worker events with injected time; the
//! reports are fixtures built here (the data the panes render), not analysis results.
//!
//! The styled snapshots (`*_nocolor_*`, `*_16colours_*`) give each row's text and then,
//! indented, its styled runs: `columns style`, the style being its colours and
//! modifiers (`rev` reverse video, `bold`, `ul` underline).

use furi::analysis::Options;
use furi::app::event::{
    AppEvent, Effect, FuriFigure, JobId, Outcome, Pose, SessionFigures, WatchEvent, WatcherMode,
    WorkerEvent,
};
use furi::app::layout::CaptureLayout;
use furi::app::stamp::FileStamp;
use furi::app::tui::state::{App, View};
use furi::app::tui::theme::ColorMode;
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
const SIZES: [(u16, u16); 3] = [(80, 24), (120, 40), (200, 50)];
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
                band: None,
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
        band: None,
        ma: Default::default(),
        data_quality: Default::default(),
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
            marker_set_source: "chosen from the labels".into(),
            markers: 32,
            up: "+y".into(),
            up_source: "furi CSV is y up".into(),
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
            from_file: false,
            settle: Duration::from_millis(750),
            students: None,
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
            from_file: false,
            settle: Duration::from_millis(750),
            students: None,
        }),
        t(2),
    );
    let frame = render(&app, size);
    assert!(frame.contains("polling 2s (fallback)"), "{frame}");
    // Shortened, not cut; `d` shows it whole.
    assert!(
        frame.contains("furi.toml cannot be used: defaults (d)"),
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

/// The style of a cell as the styled snapshots write it; empty for the default.
fn style_key(cell: &ratatui::buffer::Cell) -> String {
    use ratatui::style::{Color, Modifier};
    let mut parts = Vec::new();
    if cell.fg != Color::Reset {
        parts.push(format!("{:?}", cell.fg).to_lowercase());
    }
    if cell.bg != Color::Reset {
        parts.push(format!("on-{:?}", cell.bg).to_lowercase());
    }
    for (m, name) in [
        (Modifier::REVERSED, "rev"),
        (Modifier::BOLD, "bold"),
        (Modifier::UNDERLINED, "ul"),
        (Modifier::ITALIC, "it"),
        (Modifier::DIM, "dim"),
    ] {
        if cell.modifier.contains(m) {
            parts.push(name.to_string());
        }
    }
    parts.join("+")
}

/// Each row's text, then its styled runs.
fn render_styled(app: &App, size: (u16, u16)) -> (String, ratatui::buffer::Buffer) {
    let mut terminal = Terminal::new(TestBackend::new(size.0, size.1)).unwrap();
    terminal.draw(|f| ui::draw(app, f)).unwrap();
    let buf = terminal.backend().buffer().clone();
    let mut out = String::new();
    for y in 0..size.1 {
        let text: String = (0..size.0).map(|x| buf[(x, y)].symbol()).collect();
        out.push_str(&format!("{y:>2} {text}\n"));
        let mut runs = Vec::new();
        let mut x = 0;
        while x < size.0 {
            let key = style_key(&buf[(x, y)]);
            let start = x;
            while x < size.0 && style_key(&buf[(x, y)]) == key {
                x += 1;
            }
            if !key.is_empty() {
                runs.push(format!("{start}-{} {key}", x - 1));
            }
        }
        if !runs.is_empty() {
            out.push_str(&format!("     {}\n", runs.join(", ")));
        }
    }
    (out, buf)
}

fn styled_snapshot(name: &str, app: &App, size: (u16, u16)) -> ratatui::buffer::Buffer {
    let (text, buf) = render_styled(app, size);
    insta::assert_snapshot!(format!("{name}_{}x{}", size.0, size.1), text);
    buf
}

/// Defect 3: without colour the selection still shows (reverse video), no cell keeps
/// a colour (crossterm writes NO_COLOR's colour sequences empty, which resets reverse
/// video), and the student and teacher lines are told apart in text.
#[test]
fn without_colour_the_selection_shows_and_no_colour_is_sent() {
    use ratatui::style::{Color, Modifier};
    for size in SIZES {
        let mut app = finished(size);
        app.colors = ColorMode::None;
        let buf = styled_snapshot("finished_nocolor", &app, size);
        assert!(
            buf.content
                .iter()
                .all(|c| c.fg == Color::Reset && c.bg == Color::Reset),
            "a colour at {size:?}"
        );
        // The selected session's row is in reverse video.
        let frame = render(&app, size);
        let (row, _) = frame
            .lines()
            .enumerate()
            .find(|(_, l)| l.contains("take1.csv") && l.contains("53.7"))
            .unwrap();
        let reversed = (0..size.0)
            .filter(|&x| buf[(x, row as u16)].modifier.contains(Modifier::REVERSED))
            .count();
        assert!(
            reversed > 20,
            "{reversed} reversed cells on the selected row"
        );
        // The student's and the teacher's traces are labelled.
        assert!(frame.contains("S ") && frame.contains("T "), "{frame}");
    }
}

#[test]
fn sixteen_colours_only_and_labels_in_the_default_colour() {
    use ratatui::style::Color;
    for size in SIZES {
        let mut app = finished(size);
        app.colors = ColorMode::Basic;
        let buf = styled_snapshot("finished_16colours", &app, size);
        for c in &buf.content {
            assert!(
                !matches!(c.fg, Color::Rgb(..) | Color::Indexed(_) | Color::DarkGray),
                "{:?} at {size:?}",
                c.fg
            );
            assert!(!matches!(c.bg, Color::Rgb(..) | Color::Indexed(_)));
        }
    }
}

/// Two takes of one student in a story with a long name, as the issue found them.
fn takes_of_a_long_story(size: (u16, u16)) -> App {
    let mut app = app(size);
    for (i, rel) in [
        "story404/student1-take1.csv",
        "story404/student1-take2.csv",
        "story404/day2/student1-take3.csv",
    ]
    .iter()
    .enumerate()
    {
        app.handle(
            AppEvent::Watch(WatchEvent::SessionWaiting {
                path: session(rel),
                story: Some("story404".into()),
                stamp: Some(stamp(100 * i as i64)),
            }),
            t(1),
        );
    }
    app
}

/// Defect 2: takes are told apart, the file name first, at every size.
#[test]
fn takes_are_told_apart_by_their_file_names() {
    for size in SIZES {
        let app = takes_of_a_long_story(size);
        let frame = render(&app, size);
        for name in [
            "student1-take1.csv",
            "student1-take2.csv",
            "student1-take3.csv",
        ] {
            assert!(frame.contains(name), "{name} at {size:?}: {frame}");
        }
        // The sub-folder follows the file name where there is room for it.
        if size.0 != 120 {
            assert!(frame.contains("student1-take3.csv · day2"), "{frame}");
        }
        snapshot("long_story_takes", &app, size);
    }
    // Where nothing else fits, the name is cut in the middle: both ends show.
    let size = (44, 12);
    let frame = render(&takes_of_a_long_story(size), size);
    assert!(
        frame.contains("student1…ake3.csv") && frame.contains("student1…ake2.csv"),
        "{frame}"
    );
}

fn with_warnings(report: &Report) -> Arc<Report> {
    let mut r = report.clone();
    r.warnings = vec![
        "waist triangle missing at 5.000-11.667 s (400 frames): those frames have no body frame"
            .into(),
        "teacher file teacher/hanami/02_sashi.csv: header NumFrames is 2000000000 but the file holds 652 frames; the data is used".into(),
    ];
    r.session.gaps = vec![furi::report::GapNote {
        marker: "20".into(),
        filled: 30,
        unfilled_frames: 400,
        method: "spline".into(),
        gaps: vec![[600, 1400], [1500, 1530]],
        unfilled: vec![[600, 1000]],
        rigid: Vec::new(),
    }];
    Arc::new(r)
}

fn finished_with_warnings(size: (u16, u16)) -> App {
    let mut app = app(size);
    let job = ready(&mut app, "hanami/take1.csv", Some("hanami"), 1_000, t(2));
    let outcome = Outcome::Analysed {
        report: with_warnings(&hanami_take1()),
        story: "hanami".into(),
        write_error: None,
    };
    worker(&mut app, WorkerEvent::Finished { job, outcome }, t(3));
    app
}

/// Defect 4 and the details view: a session with warnings has a mark on its row, and
/// `d` lists them, with the options, sources, teacher spans, gaps and quality.
#[test]
fn warnings_are_marked_on_the_row_and_listed_in_the_details() {
    for size in SIZES {
        let mut app = finished_with_warnings(size);
        let frame = render(&app, size);
        assert!(frame.contains("done !2"), "{frame}");
        key(&mut app, KeyCode::Char('d'), t(4));
        assert_eq!(app.view, Some(View::Details));
        let frame = render(&app, size);
        for text in [
            "waist triangle missing",
            "Options in effect (defaults (no furi.toml))",
            "paper32 (chosen from the labels)",
            "+y (furi CSV is y up)",
            "set by story.toml",
            "Data quality per furi",
        ] {
            if size.1 >= 40 {
                assert!(frame.contains(text), "{text} at {size:?}: {frame}");
            }
        }
        snapshot("details", &app, size);
        key(&mut app, KeyCode::Esc, t(5));
        assert_eq!(app.view, None);
    }
    // At 80x24 the view scrolls to the rest.
    let size = (80, 24);
    let mut app = finished_with_warnings(size);
    key(&mut app, KeyCode::Char('d'), t(4));
    for _ in 0..30 {
        key(&mut app, KeyCode::Char('j'), t(4));
    }
    let frame = render(&app, size);
    assert!(frame.contains("Data quality per furi"), "{frame}");
    // 02_sashi (frames 1176 to 2148) holds 224 + 30 frames of marker 20's gaps, all
    // of them filled: 254 of 973 x 32 samples.
    assert!(frame.contains("filled 0.8% · missing 0.0%"), "{frame}");
    snapshot("details_scrolled", &app, size);
}

/// A furi.toml error is shown whole in the details view, shortened in the status line.
#[test]
fn a_furi_toml_error_is_whole_in_the_details() {
    let size = (80, 24);
    let mut app = app(size);
    let error =
        "furi.toml: [analysis] unknown criterion 'best' (features or anchored) (defaults used)";
    app.handle(
        AppEvent::Watch(WatchEvent::Config {
            options: Arc::new(Options::default()),
            error: Some(error.into()),
            from_file: false,
            settle: Duration::from_millis(750),
            students: None,
        }),
        t(2),
    );
    let frame = render(&app, size);
    let status = frame.lines().last().unwrap();
    assert!(status.contains("furi.toml cannot be used") || status.contains("furi.toml!"));
    assert!(
        status.contains("0 sessions"),
        "the counts still show: {status}"
    );
    key(&mut app, KeyCode::Char('d'), t(3));
    let frame = render(&app, size);
    assert!(
        frame.contains("unknown criterion 'best' (features or anchored)"),
        "{frame}"
    );
}

/// Defect 7: numbers are rounded to fit, never cut, and angle names keep both ends.
#[test]
fn narrow_panes_round_numbers_and_keep_both_ends_of_names() {
    let size = (80, 24);
    let app = finished(size);
    let frame = render(&app, size);
    assert!(frame.contains("+14.1%"), "{frame}");
    assert!(frame.contains("+1.00"), "{frame}");
    assert!(
        !frame.contains("-0.00") && !frame.contains("Σ-0.00"),
        "{frame}"
    );
    // A pane too narrow for two decimals rounds to one.
    let size = (60, 24);
    let frame = render(&finished(size), size);
    assert!(!frame.contains("+14.") || frame.contains("+14.1%") || frame.contains("+14%"));
    // Angle names: r_forearm_plane_elev and _azim are told apart.
    let mut report = (*hanami_take1()).clone();
    for (k, name) in ["r_forearm_plane_elev", "r_forearm_plane_azim"]
        .iter()
        .enumerate()
    {
        report.furi[1].traces[k].name = name.to_string();
        report.furi[1].angles[k].name = name.to_string();
    }
    let mut app = app_with(size, Arc::new(report));
    key(&mut app, KeyCode::Char(']'), t(3));
    let frame = render(&app, size);
    assert!(
        frame.contains("_elev") && frame.contains("_azim"),
        "{frame}"
    );
}

/// An app with one analysed session of the given report.
fn app_with(size: (u16, u16), report: Arc<Report>) -> App {
    let mut app = app(size);
    let job = ready(&mut app, "hanami/take1.csv", Some("hanami"), 1_000, t(2));
    let outcome = Outcome::Analysed {
        report,
        story: "hanami".into(),
        write_error: None,
    };
    let effects = worker(&mut app, WorkerEvent::Finished { job, outcome }, t(2));
    answer_figures(&mut app, effects, t(2));
    app
}

/// Defect 8: a steady direction near the back is a flat trace, not a square wave
/// between +180 and -180; a near-vertical one is a gap and ranked last.
#[test]
fn azimuths_are_unwrapped_and_near_vertical_ones_are_gaps() {
    let size = (120, 40);
    let mut report = (*hanami_take1()).clone();
    let furi = &mut report.furi[0];
    let n = furi.traces[0].student.len();
    furi.traces[0].name = "head_azim".into();
    furi.traces[0].student = (0..n)
        .map(|i| Some(if i % 2 == 0 { 179.0 } else { -179.0 }))
        .collect();
    furi.traces[0].teacher = (0..n).map(|_| Some(178.0)).collect();
    furi.traces[1].name = "head_elev".into();
    furi.traces[1].student = vec![Some(10.0); n];
    furi.traces[1].teacher = vec![Some(10.0); n];
    furi.traces[2].name = "spine_azim".into();
    furi.traces[3].name = "spine_elev".into();
    furi.traces[3].student = vec![Some(88.0); n];
    furi.traces[3].teacher = vec![Some(88.0); n];
    furi.angles[0].name = "head_azim".into();
    furi.angles[1].name = "head_elev".into();
    furi.angles[2].name = "spine_azim".into();
    furi.angles[2].mean_abs_diff_deg = 90.0;
    furi.angles[3].name = "spine_elev".into();
    let mut app = app_with(size, Arc::new(report));
    let frame = render(&app, size);
    let lines: Vec<&str> = frame.lines().collect();
    let row = lines
        .iter()
        .position(|l| l.contains("head_azim"))
        .expect("head_azim shown");
    let bars: String = lines[row]
        .chars()
        .filter(|c| ('▁'..='█').contains(c))
        .collect();
    let distinct: std::collections::BTreeSet<char> = bars.chars().collect();
    assert!(
        distinct.len() <= 2,
        "a steady azimuth jumps: {bars} ({})",
        lines[row]
    );
    // spine_azim: near vertical throughout, a gap, and ranked last by `w`.
    let spine = lines.iter().find(|l| l.contains("spine_azim")).unwrap();
    assert!(!spine.contains('█'), "{spine}");
    key(&mut app, KeyCode::Char('w'), t(3));
    let order = app.angle_order();
    let names: Vec<&str> = order
        .iter()
        .map(|&k| app.selected_furi().unwrap().traces[k].name.as_str())
        .collect();
    assert_eq!(names.last(), Some(&"spine_azim"), "{names:?}");
    snapshot("azimuths", &app, size);
}

/// Worst first: `w` sorts the angles by mean |Δ| and shows the worst; the cursor's
/// time is in the titles.
#[test]
fn worst_angle_first_and_the_cursor_time_in_the_titles() {
    let size = (120, 40);
    let mut app = finished(size);
    key(&mut app, KeyCode::Char('w'), t(20));
    let frame = render(&app, size);
    assert!(
        frame.contains("· by |Δ|"),
        "the order in the title: {frame}"
    );
    // head_azimuth has the largest mean |Δ| of the fixture (14.0°).
    let first = frame
        .lines()
        .find(|l| l.contains("│|Δ|"))
        .expect("an angle shown");
    assert!(first.contains("14.0°"), "{first}");
    // The cursor at point 20 of 60 of 02_sashi: frame 1176 + 20 * 971 / 60 = 1499,
    // 12.49 s at 120 Hz.
    assert!(frame.contains("t 12.49s"), "{frame}");
    snapshot("worst_first", &app, size);
}

/// The figure is usable at 80x24: `z` gives the detail pane the whole screen.
#[test]
fn the_figure_fills_the_screen_at_80x24() {
    let size = (80, 24);
    let mut app = finished(size);
    key(&mut app, KeyCode::Char('v'), t(16));
    let effects = key(&mut app, KeyCode::Char('v'), t(16));
    answer_figures(&mut app, effects, t(16));
    let effects = key(&mut app, KeyCode::Char('z'), t(16));
    answer_figures(&mut app, effects, t(16));
    assert!(app.zoom);
    let frame = render(&app, size);
    assert!(
        frame.contains("Figure") && frame.contains("front"),
        "{frame}"
    );
    let braille = frame
        .chars()
        .filter(|c| ('\u{2801}'..='\u{28ff}').contains(c))
        .count();
    assert!(braille > 60, "{braille} braille cells: {frame}");
    snapshot("figure_zoomed", &app, size);
    let mut plain = finished(size);
    plain.colors = ColorMode::None;
    key(&mut plain, KeyCode::Char('v'), t(16));
    let effects = key(&mut plain, KeyCode::Char('v'), t(16));
    answer_figures(&mut plain, effects, t(16));
    key(&mut plain, KeyCode::Char('z'), t(16));
    let frame = render(&plain, size);
    assert!(frame.contains("• teacher"), "{frame}");
    assert!(frame.contains('•'), "the teacher in dots: {frame}");
    snapshot("figure_zoomed_nocolor", &plain, size);
    key(&mut app, KeyCode::Esc, t(17));
    assert!(!app.zoom);
}

/// Filter and sort: `/` types a filter over story, student, take and status; `s`
/// sorts by score; `e` puts errors first.
#[test]
fn the_sessions_filter_and_sort() {
    let size = (120, 40);
    let mut app = finished(size);
    let job = ready(
        &mut app,
        "momiji/anna-take1.csv",
        Some("momiji"),
        2_000,
        t(20),
    );
    worker(
        &mut app,
        WorkerEvent::Finished {
            job,
            outcome: Outcome::Failed("line 9: column 6: '1.2.3' is not a number".into()),
        },
        t(21),
    );
    let names = |app: &App| -> Vec<String> { app.rows().iter().map(|s| s.name.clone()).collect() };
    assert_eq!(names(&app)[0], "momiji/anna-take1.csv");
    key(&mut app, KeyCode::Char('s'), t(22));
    assert_eq!(
        names(&app),
        [
            "hanami/take0.csv",
            "hanami/take1.csv",
            "momiji/anna-take1.csv"
        ],
        "by score"
    );
    key(&mut app, KeyCode::Char('e'), t(22));
    assert_eq!(names(&app)[0], "momiji/anna-take1.csv", "errors first");
    key(&mut app, KeyCode::Char('/'), t(23));
    for c in "hanami take1".chars() {
        key(&mut app, KeyCode::Char(c), t(23));
    }
    assert_eq!(names(&app), ["hanami/take1.csv"]);
    let frame = render(&app, size);
    assert!(frame.contains("1 of 3"), "{frame}");
    snapshot("filtered", &app, size);
    key(&mut app, KeyCode::Enter, t(24));
    // q is a key again once the filter is typed; Esc clears the filter.
    key(&mut app, KeyCode::Esc, t(24));
    assert_eq!(names(&app).len(), 3);
    key(&mut app, KeyCode::Char('/'), t(25));
    for c in "error".chars() {
        key(&mut app, KeyCode::Char(c), t(25));
    }
    assert_eq!(names(&app), ["momiji/anna-take1.csv"]);
    assert!(!app.quit);
}

/// The history of a student: their takes with score, duration difference and tempo
/// per furi as sparklines.
#[test]
fn the_history_of_a_student_over_their_takes() {
    for size in SIZES {
        let mut app = finished(size);
        key(&mut app, KeyCode::Char('H'), t(20));
        assert_eq!(app.view, Some(View::History));
        let frame = render(&app, size);
        assert!(frame.contains("story hanami · 2 takes analysed"), "{frame}");
        assert!(frame.contains("02_sashi"), "{frame}");
        // 04_ogi was absent from take1: a gap in its sparkline.
        let ogi = frame.lines().find(|l| l.contains("04_ogi")).unwrap();
        assert!(ogi.contains('·'), "{ogi}");
        snapshot("history", &app, size);
    }
}

/// Defect 12: an error row says why there are no furi, and a furi danced twice has
/// one colour on the timeline.
#[test]
fn error_rows_say_why_and_a_repeated_furi_keeps_its_colour() {
    let size = (80, 24);
    let mut app = app(size);
    let job = ready(&mut app, "hanami/broken.csv", Some("hanami"), 2_000, t(3));
    worker(
        &mut app,
        WorkerEvent::Finished {
            job,
            outcome: Outcome::Failed("line 412: expected 59 columns, found 17".into()),
        },
        t(4),
    );
    let frame = render(&app, size);
    assert!(
        !frame.contains("No furi until the session is analysed"),
        "{frame}"
    );
    assert!(frame.contains("could not be analysed"), "{frame}");
    let mut report = (*hanami_take1()).clone();
    let mut again = report.furi[0].clone();
    again.start_s = 24.0;
    again.end_s = 30.0;
    report.furi.insert(3, again);
    let colours: Vec<_> = report
        .furi
        .iter()
        .map(|f| furi::app::tui::widgets::furi_colour(&report, &f.name))
        .collect();
    assert_eq!(colours[0], colours[3], "01_hiraki twice, one colour");
    assert_ne!(colours[0], colours[1]);
}

/// With several teacher takes: each angle's label gives its z_rms, and the student's
/// bars more than two of the teacher's spreads from her mean are light red, the
/// others in the student's colour.
#[test]
fn the_teacher_band_marks_the_students_bars_outside_it() {
    use furi::report::{AngleBand, FuriBand, TraceBand};
    use ratatui::style::Color;
    let size = (120, 40);
    let mut report = (*hanami_take1()).clone();
    let furi = &mut report.furi[0];
    let trace = furi.traces[0].clone();
    furi.angles[0].band = Some(AngleBand {
        teacher_sd_deg: 1.0,
        z: 0.4,
        z_rms: 2.5,
    });
    furi.band = Some(FuriBand {
        teacher_takes: 3,
        teacher_durations_s: vec![4.0, 4.1, 3.9],
        teacher_duration_mean_s: 4.0,
        teacher_duration_sd_s: 0.1,
        duration_z: 0.5,
        within_teacher_range: true,
        chains_z: Vec::new(),
        teacher_tempo_sd_pct: Vec::new(),
        tempo_z: Vec::new(),
        trace_band: vec![TraceBand {
            name: trace.name.clone(),
            // The band around the student's own line in the first half, 10 deg
            // off it in the second.
            teacher_mean: trace
                .student
                .iter()
                .enumerate()
                .map(|(i, s)| s.map(|s| if i < POINTS / 2 { s } else { s + 10.0 }))
                .collect(),
            teacher_sd: vec![Some(1.0); trace.student.len()],
        }],
    });
    let app = app_with(size, Arc::new(report));
    let (text, buf) = render_styled(&app, size);
    let row = text
        .lines()
        .filter(|l| !l.starts_with("     "))
        .position(|l| l.contains(&format!("{} ", trace.name)) && l.contains(" S "))
        .unwrap_or_else(|| panic!("{} shown: {text}", trace.name)) as u16;
    assert!(text.contains("z2.5"), "{text}");
    let (mut outside, mut inside) = (0, 0);
    for x in 0..size.0 {
        let cell = &buf[(x, row)];
        if ('▁'..='█').contains(&cell.symbol().chars().next().unwrap_or(' ')) {
            if cell.fg == Color::LightRed {
                outside += 1;
            } else {
                inside += 1;
            }
        }
    }
    assert!(
        outside > 10 && inside > 10,
        "outside {outside}, inside {inside}"
    );
    // The band's own row under the teacher's: 2 spreads widened for three takes,
    // 2 x 1 x sqrt(4/3) = 2.3 deg, on the plot's scale, and its width in the label.
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with("     ")).collect();
    let band_row = lines[row as usize + 2];
    assert!(band_row.contains(" ± "), "{band_row}");
    assert!(band_row.contains("band ±2.3°"), "{band_row}");
    assert!(
        lines[row as usize + 1].contains(" T "),
        "{}",
        lines[row as usize + 1]
    );
    snapshot("teacher_band", &app, size);
}

/// Holds are marked on the timeline (student and teacher rows) and in the tempo pane
/// (bars along its foot, the tempo by thirds and the count of holds in its title);
/// a furi with an angle mostly filled has a data-quality mark in the furi table.
#[test]
fn holds_and_data_quality_are_marked() {
    use furi::report::ma::{FuriMa, HoldDiff, HoldSpan, TempoParts};
    use furi::report::quality::{AngleQuality, FuriQuality};
    let size = (200, 50);
    let mut report = (*hanami_take1()).clone();
    let quality = |name: &str, filled: f64| AngleQuality {
        name: name.into(),
        measured_share: 1.0 - filled,
        rigid_share: 0.0,
        spline_share: filled,
        missing_share: 0.0,
        mostly_filled: filled > 0.2,
    };
    for f in report.furi.iter_mut().filter(|f| f.present) {
        f.data_quality = FuriQuality {
            angle_quality: vec![quality("r_elbow", 0.0), quality("l_elbow", 0.0)],
            score_unweighted: Some(f.score),
        };
    }
    let furi = &mut report.furi[0];
    furi.data_quality.angle_quality[0] = quality("r_elbow", 0.35);
    // 01_hiraki: 2.10-8.45 s; its teacher furi starts at 1.0 s in the teacher's file.
    furi.ma = FuriMa {
        holds: vec![HoldDiff {
            teacher_start_s: 2.0,
            teacher_end_s: 2.6,
            teacher_duration_s: 0.6,
            student_start_s: 3.2,
            student_end_s: 3.9,
            student_duration_s: 0.7,
            duration_diff_s: 0.1,
        }],
        skipped_holds: vec![HoldSpan {
            start_s: 5.0,
            end_s: 5.4,
            duration_s: 0.4,
        }],
        added_holds: vec![HoldSpan {
            start_s: 6.0,
            end_s: 6.5,
            duration_s: 0.5,
        }],
        moving_share: Some(0.8),
        teacher_moving_share: Some(0.84),
        tempo_parts_pct: Some(TempoParts {
            jo: 5.0,
            ha: -8.0,
            kyu: 12.0,
        }),
    };
    let app = app_with(size, Arc::new(report));
    let frame = render(&app, size);
    let lines: Vec<&str> = frame.lines().collect();
    let student_row = lines.iter().find(|l| l.contains("│student")).unwrap();
    let teacher_row = lines.iter().find(|l| l.contains("│teacher")).unwrap();
    // The paired hold falls under the label (underlined there); the added and the
    // skipped ones after it.
    assert!(student_row.contains('▄'), "{student_row}");
    assert!(teacher_row.contains('▄'), "{teacher_row}");
    // The tempo pane is 48 wide at 200x50: the student's holds against the teacher's.
    assert!(
        frame.contains("jo +5% ha -8% kyu +12% · ▄ 2/2 ┘"),
        "{frame}"
    );
    // The hold bars along the tempo pane's foot, just above its lowest label.
    let foot = lines.iter().position(|l| l.contains("│-20%│")).unwrap();
    let above = lines[foot - 1];
    let tempo = &above[above.find("│    │").unwrap()..];
    let tempo = &tempo[..tempo.find("││").unwrap()];
    assert!(tempo.contains('█'), "{tempo}");
    let header = lines.iter().find(|l| l.contains("conf")).unwrap();
    assert!(header.contains("data"), "{header}");
    assert!(frame.contains("◐1"), "{frame}");
    snapshot("holds_and_quality", &app, size);
}
