//! Benchmarks of everything but the kernel (benches/kernel.rs): reading each format,
//! the angles, a whole session's analysis, its report page, and drawing the TUI. The
//! readers of furi CSV and TRC run on rayon's pool: `RAYON_NUM_THREADS=1` measures
//! one core.
//!
//! Workload: a synthetic 3 min, 120 Hz, 32-marker session and three 20 s references
//! (`furi::synth`), as the speed issue specifies; the real C3D and TRC files of
//! tests/data/real for the binary and TRC readers.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use furi::analysis::{Options, analyze_prepared, prepare_recording};
use furi::angles::AngleSeries;
use furi::readers::{self, native_csv, trc};
use furi::recording::Recording;
use furi::story::{Reference, Story, TrimSource};
use furi::units::{Frame, FrameSpan, Hz, Seconds};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

const RATE: Hz = Hz(120.0);

fn csv_bytes(rec: &Recording) -> Vec<u8> {
    let mut bytes = Vec::new();
    native_csv::write_with_precision(rec, 1, &mut bytes).expect("writing to memory");
    bytes
}

fn session() -> Recording {
    furi::synth::long_session(7, RATE, Seconds(180.0)).expect("synthetic session")
}

/// A story of three 20 s references; the furi span is each whole file after its
/// first half second (the standing pose).
fn story(options: &Options) -> Story {
    let references = (0..3u64)
        .map(|k| {
            let rec = furi::synth::reference(k, RATE, Seconds(20.0)).expect("synthetic reference");
            let frames = rec.frame_count();
            let name = format!("{:02}_furi", k + 1);
            let file = PathBuf::from(format!("{name}.csv"));
            let prepared = prepare_recording(&file, rec, options).expect("reference prepares");
            let span = FrameSpan::new(Frame(60), Frame(frames));
            Reference::on_frames(name, file, span, TrimSource::StoryToml, prepared)
        })
        .collect();
    Story {
        name: "bench".into(),
        dir: PathBuf::from("bench"),
        references,
        folder_warnings: Vec::new(),
    }
}

fn real(name: &str) -> Vec<u8> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real");
    std::fs::read(dir.join(name)).expect("tests/data/real is in the repository")
}

fn readers_bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("read");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    let session = session();
    let csv = csv_bytes(&session);
    group.throughput(Throughput::Bytes(csv.len() as u64));
    group.bench_function("native_csv_3min_120hz", |b| {
        b.iter(|| native_csv::read(black_box(&csv)).unwrap())
    });
    // The reader before the fast one, which still defines the results (and reads
    // the files the fast one hands over).
    group.bench_function("native_csv_3min_120hz_csv_crate", |b| {
        b.iter(|| native_csv::read_with_csv_crate(black_box(&csv)).unwrap())
    });
    let mut trc_bytes = Vec::new();
    trc::write_with_precision(&session, Some(1), &mut trc_bytes).expect("writing to memory");
    let options = readers::ReadOptions::default();
    group.throughput(Throughput::Bytes(trc_bytes.len() as u64));
    group.bench_function("trc_3min_120hz", |b| {
        b.iter(|| trc::read(black_box(&trc_bytes), &options).unwrap())
    });
    group.bench_function("trc_3min_120hz_line_by_line", |b| {
        b.iter(|| trc::read_line_by_line(black_box(&trc_bytes), &options).unwrap())
    });
    for (name, ext) in [
        ("nexus24_trial.c3d", "c3d"),
        ("ballet_reduced.trc", "trc"),
        ("nexus24_trial.csv", "csv"),
    ] {
        let bytes = real(name);
        group.throughput(Throughput::Bytes(bytes.len() as u64));
        group.bench_function(name, |b| {
            b.iter(|| readers::read_bytes(black_box(&bytes), Some(ext.to_string())).unwrap())
        });
    }
    group.finish();
}

fn analysis_bench(c: &mut Criterion) {
    let options = Options::default();
    let prepared =
        prepare_recording(Path::new("session.csv"), session(), &options).expect("session prepares");
    let story = story(&options);
    let mut group = c.benchmark_group("analysis");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    group.bench_function("angles_3min_120hz", |b| {
        b.iter(|| AngleSeries::compute(black_box(&prepared.body.posture)))
    });
    group.bench_function("prepare_3min_120hz", |b| {
        b.iter_batched(
            session,
            |rec| prepare_recording(Path::new("session.csv"), rec, &options).unwrap(),
            criterion::BatchSize::LargeInput,
        )
    });
    group.bench_function("analyze_3min_120hz_3x20s", |b| {
        b.iter(|| analyze_prepared(black_box(&prepared), &story, &options, &mut |_| true).unwrap())
    });
    group.finish();
}

/// The watcher's page of the 3-minute session: every figure drawn, the HTML made and
/// written atomically beside the report (the target: under 100 ms).
fn page_bench(c: &mut Criterion) {
    use furi::page::{PageInput, session_page};
    let options = Options::default();
    let prepared =
        prepare_recording(Path::new("session.csv"), session(), &options).expect("session prepares");
    let story = story(&options);
    let report = analyze_prepared(&prepared, &story, &options, &mut |_| true).unwrap();
    let figures = furi::skeleton::story_figures(&report, &prepared, &story);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let target = dir.path().join("session.html");
    let page = |report| {
        session_page(&PageInput {
            report,
            options: &options,
            figures: Ok(&figures),
            student_page: Some("bench.student.html"),
        })
        .unwrap()
    };
    let html = page(&report);
    eprintln!(
        "page of the 3-minute session: {} furi found, {} bytes",
        report.furi.iter().filter(|f| f.present).count(),
        html.len()
    );
    let mut group = c.benchmark_group("page");
    group.sample_size(20);
    group.bench_function("session_page_3min_120hz_3x20s", |b| {
        b.iter(|| {
            let html = page(black_box(&report));
            furi::report::write_atomic(&target, html.as_bytes()).unwrap();
        })
    });
    group.finish();
}

fn tui_bench(c: &mut Criterion) {
    use furi::app::event::{AppEvent, WatchEvent, WatcherMode};
    use furi::app::layout::CaptureLayout;
    use furi::app::stamp::FileStamp;
    use furi::app::tui::{state::App, ui};
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;
    use ratatui::crossterm::event::Event;
    let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let options = Options::default();
    let story = furi::story::load_story(&samples.join("teacher/fuji_musume"), &options)
        .expect("samples story");
    let session = samples.join("sessions/fuji_musume/s1_take1.csv");
    let report = furi::analysis::analyze_session(&session, &story, &options, &mut |_| true)
        .expect("analysis");
    let mut app = App::new(CaptureLayout::new(&samples), "samples");
    let t = Duration::from_secs(1);
    app.handle(AppEvent::Input(Event::Resize(120, 40)), t);
    app.handle(AppEvent::Watch(WatchEvent::Mode(WatcherMode::Native)), t);
    app.handle(
        AppEvent::Watch(WatchEvent::SessionCurrent {
            path: session,
            story: Some("fuji_musume".into()),
            stamp: FileStamp {
                size: 1,
                modified_ms: Some(1),
            },
            report: std::sync::Arc::new(report),
        }),
        t,
    );
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).expect("test backend");
    c.bench_function("tui/draw_120x40", |b| {
        b.iter(|| terminal.draw(|f| ui::draw(&app, f)).unwrap().area)
    });
}

criterion_group!(
    benches,
    readers_bench,
    analysis_bench,
    page_bench,
    tui_bench
);
criterion_main!(benches);
