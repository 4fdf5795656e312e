//! The readiness rules, driven by scripted event sequences with injected time.

use furi::app::stamp::FileStamp;
use furi::app::watch::readiness::{Decision, Input, Readiness, ReadinessConfig};
use std::path::{Path, PathBuf};
use std::time::Duration;

const ROOT: &str = "/cap";

fn config() -> ReadinessConfig {
    ReadinessConfig {
        settle: ms(1000),
        stable: ms(2000),
        quiet: ms(10_000),
    }
}

fn ms(t: u64) -> Duration {
    Duration::from_millis(t)
}

fn p(rel: &str) -> PathBuf {
    Path::new(ROOT).join(rel)
}

fn stamp(size: u64, ms: i64) -> FileStamp {
    FileStamp {
        size,
        modified_ms: Some(ms),
    }
}

/// Feeds inputs at given times, and ticks at given times, collecting every decision.
struct Script {
    r: Readiness,
    log: Vec<(u64, Decision)>,
}

impl Script {
    fn new() -> Self {
        Script {
            r: Readiness::new(ROOT, config()),
            log: Vec::new(),
        }
    }

    fn at(&mut self, t: u64, input: Input) -> Vec<Decision> {
        let d = self.r.handle(input, ms(t));
        self.log.extend(d.iter().cloned().map(|d| (t, d)));
        d
    }

    fn tick(&mut self, t: u64) -> Vec<Decision> {
        let d = self.r.tick(ms(t));
        self.log.extend(d.iter().cloned().map(|d| (t, d)));
        d
    }

    fn ready_times(&self, path: &Path) -> Vec<u64> {
        self.log
            .iter()
            .filter(|(_, d)| *d == Decision::Ready(path.to_path_buf()))
            .map(|(t, _)| *t)
            .collect()
    }
}

#[test]
fn slow_writer_is_ready_only_after_close_and_settle() {
    let mut s = Script::new();
    let f = p("sessions/s1/take1.csv");
    assert_eq!(
        s.at(0, Input::Written(f.clone())),
        vec![Decision::Waiting(f.clone())]
    );
    // A writer that keeps the file open and writes for a long time.
    for i in 1..=40 {
        let t = i * 500;
        assert!(
            s.at(t, Input::Written(f.clone())).is_empty(),
            "no decision while writing"
        );
        assert!(
            s.tick(t + 250).is_empty(),
            "not ready while writing, at {t}"
        );
    }
    s.at(20500, Input::Closed(f.clone()));
    assert!(s.tick(21000).is_empty(), "settle time not over");
    assert_eq!(s.r.next_deadline(), Some(ms(21500)));
    assert_eq!(s.tick(21500), vec![Decision::Ready(f.clone())]);
    assert!(s.tick(30000).is_empty(), "ready once");
    assert_eq!(s.ready_times(&f), vec![21_500]);
    assert!(s.r.is_complete(&f));
}

#[test]
fn writer_that_reopens_per_chunk_is_ready_once_after_the_last_chunk() {
    let mut s = Script::new();
    let f = p("sessions/s1/take2.csv");
    for i in 0..10 {
        let t = i * 400;
        s.at(t, Input::Written(f.clone()));
        s.at(t + 100, Input::Closed(f.clone()));
        s.tick(t + 300);
    }
    // Last close at 3.7: ready at 4.7, not before.
    assert!(s.tick(4600).is_empty());
    assert_eq!(s.tick(4700), vec![Decision::Ready(f.clone())]);
    assert_eq!(s.ready_times(&f), vec![4700]);
    let waiting = s
        .log
        .iter()
        .filter(|(_, d)| matches!(d, Decision::Waiting(_)))
        .count();
    assert_eq!(waiting, 1, "waiting is announced once: {:?}", s.log);
}

#[test]
fn rename_into_place_is_ready_and_temporary_names_are_ignored() {
    let mut s = Script::new();
    let part = p("sessions/s1/take3.csv.part");
    let tmp = p("sessions/s1/take3.tmp");
    let dot = p("sessions/s1/.take3.csv");
    let fin = p("sessions/s1/take3.csv");
    for t in [part.clone(), tmp.clone(), dot.clone()] {
        assert!(s.at(0, Input::Written(t.clone())).is_empty());
        assert!(s.at(500, Input::Closed(t.clone())).is_empty());
        assert!(s.at(600, Input::Stat(t.clone(), stamp(10, 1))).is_empty());
        assert!(!s.r.is_tracked(&t));
    }
    assert!(
        s.at(2000, Input::Removed(part.clone())).is_empty(),
        "an untracked file vanishing is no news"
    );
    assert_eq!(
        s.at(2000, Input::RenamedInto(fin.clone())),
        vec![Decision::Waiting(fin.clone())]
    );
    assert!(s.tick(2900).is_empty());
    assert_eq!(s.tick(3000), vec![Decision::Ready(fin.clone())]);
}

#[test]
fn polling_needs_two_equal_stats_apart() {
    let mut s = Script::new();
    let f = p("sessions/s1/take4.c3d");
    assert_eq!(
        s.at(0, Input::Stat(f.clone(), stamp(100, 1_000))),
        vec![Decision::Waiting(f.clone())]
    );
    assert_eq!(s.r.stats_due(ms(1000)), Vec::<PathBuf>::new());
    assert_eq!(s.r.stats_due(ms(2000)), vec![f.clone()]);
    // Still growing.
    assert!(
        s.at(2000, Input::Stat(f.clone(), stamp(200, 2_000)))
            .is_empty()
    );
    // Same stamp but too soon after the change: not yet.
    assert!(
        s.at(3000, Input::Stat(f.clone(), stamp(200, 2_000)))
            .is_empty()
    );
    assert_eq!(
        s.at(4000, Input::Stat(f.clone(), stamp(200, 2_000))),
        vec![Decision::Ready(f.clone())]
    );
    assert!(
        s.at(6000, Input::Stat(f.clone(), stamp(200, 2_000)))
            .is_empty(),
        "unchanged: no news"
    );
    // Changed again after it was complete (overwritten): waits, then ready again.
    assert_eq!(
        s.at(8000, Input::Stat(f.clone(), stamp(300, 8_000))),
        vec![Decision::Waiting(f.clone())]
    );
    assert_eq!(
        s.at(10000, Input::Stat(f.clone(), stamp(300, 8_000))),
        vec![Decision::Ready(f.clone())]
    );
    assert_eq!(s.ready_times(&f), vec![4000, 10_000]);
}

#[test]
fn modification_time_alone_counts_as_a_change() {
    let mut s = Script::new();
    let f = p("sessions/s1/take5.csv");
    s.at(0, Input::Stat(f.clone(), stamp(100, 1_000)));
    assert!(
        s.at(2000, Input::Stat(f.clone(), stamp(100, 1_900)))
            .is_empty()
    );
    assert_eq!(
        s.at(4000, Input::Stat(f.clone(), stamp(100, 1_900))),
        vec![Decision::Ready(f)]
    );
}

#[test]
fn listing_finds_new_files_and_drops_vanished_ones() {
    let mut s = Script::new();
    let a = p("sessions/s1/a.csv");
    let b = p("sessions/s1/b.csv");
    let c = p("sessions/s2/c.csv");
    let listing = |files: Vec<(PathBuf, FileStamp)>| Input::Listing { dir: p(""), files };
    let d = s.at(
        0,
        listing(vec![(a.clone(), stamp(1, 1)), (b.clone(), stamp(2, 2))]),
    );
    assert_eq!(
        d,
        vec![Decision::Waiting(a.clone()), Decision::Waiting(b.clone())]
    );
    let d = s.at(
        2000,
        listing(vec![(a.clone(), stamp(1, 1)), (b.clone(), stamp(2, 2))]),
    );
    assert_eq!(
        d,
        vec![Decision::Ready(a.clone()), Decision::Ready(b.clone())]
    );
    // b deleted, c appeared, between two listings (polling, or a rescan).
    let d = s.at(
        4000,
        listing(vec![(a.clone(), stamp(1, 1)), (c.clone(), stamp(3, 3))]),
    );
    assert_eq!(
        d,
        vec![Decision::Gone(b.clone()), Decision::Waiting(c.clone())]
    );
    // A listing of one folder leaves the others alone.
    let d = s.at(
        5000,
        Input::Listing {
            dir: p("sessions/s2"),
            files: vec![],
        },
    );
    assert_eq!(d, vec![Decision::Gone(c)]);
    assert!(s.r.is_tracked(&a));
}

#[test]
fn rescan_and_new_folders_ask_for_listings() {
    let mut s = Script::new();
    assert_eq!(s.at(0, Input::Rescan), vec![Decision::List(p(""))]);
    assert_eq!(
        s.at(0, Input::FolderAppeared(p("sessions/s9"))),
        vec![Decision::List(p("sessions/s9"))]
    );
}

#[test]
fn deletion_while_queued_or_waiting_is_dropped_quietly() {
    let mut s = Script::new();
    let queued = p("sessions/s1/q.csv");
    let writing = p("sessions/s1/w.csv");
    let settling = p("sessions/s2/x.csv");
    s.at(0, Input::Closed(queued.clone()));
    s.tick(1000);
    assert!(s.r.is_complete(&queued));
    s.at(0, Input::Written(writing.clone()));
    s.at(0, Input::Stat(settling.clone(), stamp(5, 5)));
    assert_eq!(
        s.at(1500, Input::Removed(queued.clone())),
        vec![Decision::Gone(queued.clone())]
    );
    assert!(
        s.at(1500, Input::Removed(queued.clone())).is_empty(),
        "gone once"
    );
    assert_eq!(
        s.at(1600, Input::Removed(writing.clone())),
        vec![Decision::Gone(writing.clone())]
    );
    // A whole folder deleted takes its files with it.
    assert_eq!(
        s.at(1700, Input::Removed(p("sessions/s2"))),
        vec![Decision::Gone(settling.clone())]
    );
    assert_eq!(s.r.pending().count(), 0);
    assert!(s.tick(100000).is_empty());
    assert_eq!(s.r.next_deadline(), None);
}

#[test]
fn change_after_complete_waits_again() {
    let mut s = Script::new();
    let f = p("sessions/s1/take6.csv");
    s.at(0, Input::Closed(f.clone()));
    assert_eq!(s.tick(1000), vec![Decision::Ready(f.clone())]);
    assert_eq!(
        s.at(3000, Input::Written(f.clone())),
        vec![Decision::Waiting(f.clone())]
    );
    s.at(4000, Input::Closed(f.clone()));
    assert_eq!(s.tick(5000), vec![Decision::Ready(f.clone())]);
}

#[test]
fn accounted_files_are_complete_until_they_change() {
    let mut s = Script::new();
    let f = p("sessions/s1/old.csv");
    assert!(
        s.at(0, Input::Accounted(f.clone(), stamp(10, 10)))
            .is_empty()
    );
    assert!(s.r.is_complete(&f));
    assert!(s.at(5000, Input::Stat(f.clone(), stamp(10, 10))).is_empty());
    assert_eq!(
        s.at(6000, Input::Stat(f.clone(), stamp(11, 12))),
        vec![Decision::Waiting(f.clone())]
    );
}

#[test]
fn a_writer_that_never_closes_falls_back_to_stats_after_quiet() {
    let mut s = Script::new();
    let f = p("sessions/s1/stuck.csv");
    s.at(0, Input::Written(f.clone()));
    assert_eq!(s.r.next_deadline(), Some(ms(10000)));
    assert!(s.tick(9000).is_empty());
    assert!(
        s.r.stats_due(ms(9000)).is_empty(),
        "writing files are not judged by stats"
    );
    assert!(s.tick(10000).is_empty());
    assert_eq!(s.r.stats_due(ms(10000)), vec![f.clone()]);
    assert!(
        s.at(10000, Input::Stat(f.clone(), stamp(50, 50)))
            .is_empty()
    );
    assert_eq!(
        s.at(12000, Input::Stat(f.clone(), stamp(50, 50))),
        vec![Decision::Ready(f)]
    );
}

#[test]
fn polling_config_waits_about_one_interval() {
    let c = ReadinessConfig::polling(ms(2000));
    assert!(c.stable < ms(2000) && c.stable > ms(1500), "{c:?}");
    let mut r = Readiness::new(ROOT, c);
    let f = p("sessions/s1/n.csv");
    r.handle(Input::Stat(f.clone(), stamp(1, 1)), ms(0));
    // The next poll, a little early as timers are, still counts.
    assert_eq!(
        r.handle(Input::Stat(f.clone(), stamp(1, 1)), ms(1950)),
        vec![Decision::Ready(f)]
    );
}
