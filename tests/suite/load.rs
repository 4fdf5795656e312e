//! Load: many sessions at once, a long session written slowly, a long run. The
//! watcher runs headless (tests/support: the TUI's own loop, drawing into a
//! TestBackend), keys go in through the same channel a terminal's would.
//!
//! The long ones are ignored by default; run them with
//! `cargo test --test load -- --ignored --nocapture`:
//! - `two_hundred_sessions_at_once_with_keys_answered_within_100ms` (about a minute),
//! - `a_twenty_minute_session_written_in_64k_chunks_over_30s_is_analysed_once`
//!   (about two minutes),
//! - `soak_a_session_every_few_seconds_for_ten_minutes` (ten minutes; its length in
//!   seconds from `FURI_SOAK_SECS`, at least 600 unless set lower by hand).

use crate::util::live::{Live, capture_folder, row, rows, sample_session};
use furi::app::config::WatchSettings;
use furi::app::event::AppEvent;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The sample sessions of fuji_musume, to copy under many names.
fn takes() -> Vec<Vec<u8>> {
    [
        "s1_take1.csv",
        "s1_take2.csv",
        "s2_take1.csv",
        "s2_take2.csv",
        "s2_take3.csv",
        "s3_take1.csv",
        "s3_take2.csv",
    ]
    .iter()
    .map(|n| sample_session("fuji_musume", n))
    .collect()
}

fn key(code: KeyCode) -> AppEvent {
    AppEvent::Input(Event::Key(KeyEvent::new(code, KeyModifiers::NONE)))
}

struct Burst {
    /// Latency of each key sent while the worker was busy.
    latencies: Vec<Duration>,
    /// Keys handled before the last session was analysed.
    handled_while_busy: usize,
}

/// Drops `n` sessions into the folder at once, sends a key every 20 ms while they
/// are analysed, and checks that each was analysed exactly once.
fn burst(n: usize) -> Burst {
    let tmp = capture_folder();
    let dir = tmp.path();
    let folder = dir.join("sessions/fuji_musume");
    let live = Live::start(WatchSettings::new(dir));
    live.wait_until("the watcher started", |app| app.mode.is_some());
    let takes = takes();
    let paths: Vec<PathBuf> = (0..n)
        .map(|i| folder.join(format!("take{i:03}.csv")))
        .collect();
    for (i, p) in paths.iter().enumerate() {
        std::fs::write(p, &takes[i % takes.len()]).unwrap();
    }
    // Keys while the worker is busy: the time each was sent.
    let mut sent = Vec::new();
    let start = Instant::now();
    loop {
        let (busy, all_done) = {
            let app = live.app();
            let c = app.sessions.counts();
            (
                c.queued + c.analysing + c.waiting > 0 || c.total < n,
                c.done == n,
            )
        };
        if all_done {
            break;
        }
        if busy {
            let code = if sent.len() % 2 == 0 {
                KeyCode::Down
            } else {
                KeyCode::Up
            };
            sent.push(Instant::now());
            live.sender.send(key(code)).unwrap();
        }
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "not all analysed: {:?}",
            live.app().sessions.counts()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let finished = Instant::now();
    // Let the last keys through.
    std::thread::sleep(Duration::from_millis(300));
    let log = live.log();
    for p in &paths {
        assert_eq!(log.ready.get(p), Some(&1), "{} ready once", p.display());
        assert_eq!(log.started.get(p), Some(&1), "{} started once", p.display());
        assert_eq!(
            log.analysed.get(p),
            Some(&1),
            "{} analysed once",
            p.display()
        );
    }
    assert!(log.failed.is_empty(), "{:?}", log.failed);
    assert_eq!(log.keys_handled.len(), sent.len());
    let latencies: Vec<Duration> = sent
        .iter()
        .zip(&log.keys_handled)
        .map(|(s, h)| h.duration_since(*s))
        .collect();
    let handled_while_busy = log.keys_handled.iter().filter(|h| **h < finished).count();
    let longest_batch = log.longest_batch;
    drop(log);
    let reports = std::fs::read_dir(dir.join("reports/fuji_musume"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".json"))
        .count();
    assert_eq!(reports, n);
    live.stop();
    let mut sorted = latencies.clone();
    sorted.sort();
    eprintln!(
        "{n} sessions in {:.1} s; {} keys, latency median {:?}, max {:?}; longest batch with its draw {longest_batch:?}",
        finished.duration_since(start).as_secs_f64(),
        sorted.len(),
        sorted.get(sorted.len() / 2),
        sorted.last()
    );
    Burst {
        latencies,
        handled_while_busy,
    }
}

#[test]
fn thirty_sessions_at_once_are_each_analysed_once_and_keys_get_through() {
    let b = burst(30);
    // The UI thread is not behind the worker: keys sent while it analysed were
    // handled while it still had sessions to analyse.
    assert!(b.handled_while_busy >= 10, "{} keys", b.handled_while_busy);
    assert!(!b.latencies.is_empty());
}

#[test]
#[ignore = "200 analyses at once (seconds to a minute); asserts the 100 ms key latency"]
fn two_hundred_sessions_at_once_with_keys_answered_within_100ms() {
    let b = burst(200);
    assert!(b.handled_while_busy >= 50, "{} keys", b.handled_while_busy);
    let worst = b.latencies.iter().max().copied().unwrap_or_default();
    assert!(worst < Duration::from_millis(100), "a key waited {worst:?}");
}

#[test]
#[ignore = "a 20-minute session (about 50 MB) written over 30 s; under a minute"]
fn a_twenty_minute_session_written_in_64k_chunks_over_30s_is_analysed_once() {
    let rec =
        furi::synth::long_session(11, furi::units::Hz(60.0), furi::units::Seconds(1200.0)).unwrap();
    let mut text = Vec::new();
    furi::readers::native_csv::write(&rec, &mut text).unwrap();
    let tmp = capture_folder();
    let dir = tmp.path();
    let path = dir.join("sessions/fuji_musume/long.csv");
    let live = Live::start(WatchSettings::new(dir));
    live.wait_until("the watcher started", |app| app.mode.is_some());
    let chunks: Vec<&[u8]> = text.chunks(64 * 1024).collect();
    let pause = Duration::from_secs(30) / chunks.len() as u32;
    let mut file = std::fs::File::create(&path).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    let start = Instant::now();
    for chunk in &chunks {
        file.write_all(chunk).unwrap();
        file.flush().unwrap();
        if let Some(r) = row(&rows(&live.app()), "fuji_musume/long.csv") {
            seen.insert(r.status.clone());
        }
        std::thread::sleep(pause);
    }
    drop(file);
    let written = start.elapsed();
    live.wait_until("the long session analysed", |app| {
        row(&rows(app), "fuji_musume/long.csv").is_some_and(|r| r.status == "done")
    });
    let analysed = start.elapsed();
    let r = rows(&live.app());
    assert_eq!(
        row(&r, "fuji_musume/long.csv").unwrap().report_size,
        Some(text.len() as u64)
    );
    let log = live.log();
    assert_eq!(log.ready.get(&path), Some(&1), "{:?}", log.ready);
    assert_eq!(log.started.get(&path), Some(&1), "{:?}", log.started);
    assert_eq!(log.analysed.get(&path), Some(&1));
    drop(log);
    live.stop();
    // While it was written it only ever waited: never queued, never analysed half-way.
    assert!(seen.iter().all(|s| s == "waiting"), "{seen:?}");
    let report = crate::util::live::report_on_disk(dir, "fuji_musume", "long").unwrap();
    assert_eq!(report.session.frames, rec.frame_count());
    eprintln!(
        "{} bytes in {} chunks written in {:.1} s; report {:.1} s after the start ({} furi found)",
        text.len(),
        chunks.len(),
        written.as_secs_f64(),
        analysed.as_secs_f64(),
        report.summary.furi_found
    );
}

#[test]
#[ignore = "ten minutes (FURI_SOAK_SECS): memory and file handles over a long run"]
fn soak_a_session_every_few_seconds_for_ten_minutes() {
    let secs: u64 = std::env::var("FURI_SOAK_SECS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(600);
    let tmp = capture_folder();
    let dir = tmp.path();
    let folder = dir.join("sessions/fuji_musume");
    let live = Live::start(WatchSettings::new(dir));
    live.wait_until("the watcher started", |app| app.mode.is_some());
    let takes = takes();
    let every = Duration::from_secs(3);
    // The folder keeps the last few sessions, as an operator clearing old takes
    // would; the model then stays the same size, so growth would be a leak.
    let keep = 5;
    let start = Instant::now();
    let mut samples: Vec<(u64, u64, usize)> = Vec::new();
    let mut dropped: Vec<PathBuf> = Vec::new();
    let mut next_sample = Duration::ZERO;
    let mut i = 0usize;
    while start.elapsed() < Duration::from_secs(secs) {
        let path = folder.join(format!("soak{i:04}.csv"));
        crate::util::live::drop_in(&path, &takes[i % takes.len()]);
        dropped.push(path);
        if dropped.len() > keep {
            std::fs::remove_file(&dropped[dropped.len() - keep - 1]).unwrap();
        }
        i += 1;
        if start.elapsed() >= next_sample {
            samples.push((
                start.elapsed().as_secs(),
                crate::util::live::rss_kib(),
                crate::util::live::open_fds(),
            ));
            next_sample += Duration::from_secs(30);
        }
        std::thread::sleep(every);
    }
    live.wait_until("the last sessions analysed", |app| {
        let r = rows(app);
        r.len() == keep && r.iter().all(|r| r.status == "done")
    });
    samples.push((
        start.elapsed().as_secs(),
        crate::util::live::rss_kib(),
        crate::util::live::open_fds(),
    ));
    let log = live.log();
    let analysed: usize = log.analysed.values().sum();
    let twice = log.analysed.values().filter(|&&n| n > 1).count();
    assert!(log.failed.is_empty(), "{:?}", log.failed);
    drop(log);
    live.stop();
    eprintln!("{i} sessions over {secs} s; analysed {analysed}; (seconds, VmRSS KiB, fds):");
    for s in &samples {
        eprintln!("  {s:?}");
    }
    assert_eq!(twice, 0, "a session was analysed twice");
    assert!(analysed + keep >= i, "{analysed} analysed of {i}");
    // Warmed up after the first minute: from then on no growth beyond noise.
    let warm = samples
        .iter()
        .find(|s| s.0 >= 60.min(secs / 2))
        .copied()
        .unwrap_or(samples[0]);
    let last = *samples.last().unwrap();
    // Holding on to one session's recording (0.7 MB of text, more prepared) per
    // session would pass this bound after a dozen sessions; allocator noise does not.
    assert!(
        last.1 <= warm.1 + 8 * 1024,
        "VmRSS grew from {} KiB to {} KiB",
        warm.1,
        last.1
    );
    assert!(
        last.2 <= warm.2 + 2,
        "open files grew from {} to {}",
        warm.2,
        last.2
    );
}
