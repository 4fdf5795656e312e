//! Metamorphic tests of the boundaries: they need no ground truth. The same take
//! played slower or faster must give boundaries that scale with the tempo; turned
//! about the vertical and moved, the same boundaries; cut one second after its last
//! furi, the same boundaries.
//!
//! Where the bound (one frame plus 0.02 s for tempo, one frame for the rest)
//! is met, it is asserted: on the samples, at all four tempos. Where it is not yet
//! met (the tempo on the evaluation corpus, whose flowing and real-motion takes move
//! a boundary between the pass, the movement profile and the pose), the bound
//! asserted is the one measured today, so that a change that makes it worse fails;
//! docs/matching.md's matching section gives both.

use furi::analysis::{Options, analyze_session};
use furi::readers::native_csv::write_with_precision;
use furi::readers::read_path;
use furi::recording::Recording;
use furi::report::Report;
use furi::story::{Story, load_story};
use furi::synth::corpus::{Size, Split};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// The same take `k` times as long (played slower for k > 1), at the same rate:
/// each new frame linearly interpolated between the two nearest old ones, a
/// missing marker missing wherever either is.
fn at_tempo(recording: &Recording, k: f64) -> Recording {
    let n = recording.frame_count();
    let markers = recording.marker_count();
    let m = ((n - 1) as f64 * k).round() as usize + 1;
    let positions = recording.positions();
    let mut out = Vec::with_capacity(m * markers);
    for j in 0..m {
        let t = j as f64 / k;
        let lo = (t.floor() as usize).min(n - 1);
        let hi = (lo + 1).min(n - 1);
        let w = (t - lo as f64) as f32;
        for marker in 0..markers {
            let (a, b) = (
                positions[lo * markers + marker],
                positions[hi * markers + marker],
            );
            out.push(a + (b - a) * w);
        }
    }
    Recording::new(
        recording.rate(),
        recording.labels().to_vec(),
        out,
        recording.meta.clone(),
    )
    .unwrap()
}

/// The take turned about the vertical (Y in furi's CSV) and moved on the floor.
fn turned_and_moved(recording: &Recording, degrees: f32, shift: Vec3) -> Recording {
    let turn = glam::Mat3::from_rotation_y(degrees.to_radians());
    let positions = recording
        .positions()
        .iter()
        .map(|p| turn * *p + shift)
        .collect();
    Recording::new(
        recording.rate(),
        recording.labels().to_vec(),
        positions,
        recording.meta.clone(),
    )
    .unwrap()
}

fn analyse(recording: &Recording, story: &Story, dir: &Path, name: &str) -> Report {
    let path = dir.join(name);
    let mut bytes = Vec::new();
    write_with_precision(recording, 3, &mut bytes).unwrap();
    std::fs::write(&path, bytes).unwrap();
    analyze_session(&path, story, &Options::default(), &mut |_| true).unwrap()
}

/// The furi found, by name and instance, with their boundaries (s).
fn boundaries(report: &Report) -> Vec<(String, f64, f64)> {
    let mut found: Vec<(String, f64, f64)> = report
        .furi
        .iter()
        .filter(|f| f.present)
        .map(|f| (f.name.clone(), f.start_s, f.end_s))
        .collect();
    found.sort_by(|a, b| a.1.total_cmp(&b.1));
    found
}

/// The worst boundary deviation of `variant` from `base` scaled by `k`; infinite if
/// the two found other furi.
fn worst_deviation(base: &[(String, f64, f64)], variant: &[(String, f64, f64)], k: f64) -> f64 {
    if base.len() != variant.len() || base.iter().zip(variant).any(|(a, b)| a.0 != b.0) {
        return f64::INFINITY;
    }
    base.iter()
        .zip(variant)
        .flat_map(|(a, b)| [(b.1 - k * a.1).abs(), (b.2 - k * a.2).abs()])
        .fold(0.0, f64::max)
}

/// The furi found, in time order.
fn furi_names(report: &Report) -> Vec<String> {
    boundaries(report).into_iter().map(|b| b.0).collect()
}

/// One session and the bounds it is held to.
struct Case {
    session: PathBuf,
    story: PathBuf,
}

struct Bounds {
    /// Tempo factors with their bound beyond one frame.
    tempos: Vec<(f64, f64)>,
    /// The bound beyond one frame for turned/moved and for the cut (infinite: not
    /// tried).
    same: f64,
}

/// Checks every variant of every case; the failures, one line each.
fn check(cases: &[Case], bounds: &Bounds) -> Vec<String> {
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for case in cases {
        let story = load_story(&case.story, &Options::default()).unwrap();
        let recording = read_path(&case.session).unwrap();
        let frame = 1.0 / recording.rate().0;
        let base_report = analyse(&recording, &story, tmp.path(), "base.csv");
        let base = boundaries(&base_report);
        assert!(
            !base.is_empty(),
            "{}: no furi found",
            case.session.display()
        );
        let mut check_one = |what: String, variant: &Recording, k: f64, bound: f64| {
            let found = boundaries(&analyse(variant, &story, tmp.path(), "variant.csv"));
            let worst = worst_deviation(&base, &found, k);
            if worst > frame + bound {
                failures.push(format!(
                    "{} {what}: worst boundary deviation {worst:.3} s (limit {:.3} s); {base:?} then {found:?}",
                    case.session.display(),
                    frame + bound
                ));
            }
        };
        for &(k, bound) in &bounds.tempos {
            check_one(format!("tempo x{k}"), &at_tempo(&recording, k), k, bound);
        }
        if bounds.same.is_infinite() {
            continue;
        }
        let turned = turned_and_moved(&recording, 137.0, Vec3::new(900.0, 0.0, -650.0));
        check_one(
            "turned 137 deg, moved 1.1 m".into(),
            &turned,
            1.0,
            bounds.same,
        );
        let last_end = base.iter().map(|b| b.2).fold(0.0, f64::max);
        let keep = recording
            .rate()
            .frame_at(furi::units::Seconds(last_end + 1.0))
            .0
            + 1;
        if keep < recording.frame_count() {
            let cut = recording.slice_frames(0..keep);
            check_one("cut 1 s after its last furi".into(), &cut, 1.0, bounds.same);
        }
    }
    failures
}

fn sample_cases() -> Vec<Case> {
    let samples = crate::util::samples();
    let truth = furi::evaluation::read_ground_truth(&samples).unwrap();
    truth
        .sessions
        .iter()
        .map(|s| Case {
            session: samples.join(&s.file),
            story: samples.join("teacher").join(&s.story),
        })
        .collect()
}

#[test]
fn sample_boundaries_ignore_turns_moves_and_cuts() {
    let bounds = Bounds {
        tempos: Vec::new(),
        same: 0.0,
    };
    let failures = check(&sample_cases(), &bounds);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn sample_boundaries_scale_with_the_tempo() {
    // The bound: one frame plus 0.02 s.
    let bounds = Bounds {
        tempos: vec![(0.75, 0.02), (0.8, 0.02), (1.25, 0.02), (1.33, 0.02)],
        same: 0.0,
    };
    let failures = check(&sample_cases(), &bounds);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A student who dances the whole story far faster than her teacher is matched at
/// her own tempo. The samples' students dance at 0.9-1.2 of the teacher's tempo;
/// played at 0.55x and 0.6x some furi last less than half the teacher's, beyond
/// the kernel's slope limit: before the teacher was played at the story's tempo, a
/// furi was lost or its boundary moved by up to 0.13 s more than the tempo says.
#[test]
fn a_story_danced_far_faster_scales_with_the_tempo() {
    let bounds = Bounds {
        tempos: vec![(0.55, 0.02), (0.6, 0.02)],
        same: f64::INFINITY,
    };
    let failures = check(&sample_cases(), &bounds);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The plainest change of all: none. Each teacher file of the samples, analysed as
/// a session, holds her furi where her story.toml says it is. Her speeds near a
/// boundary are measured as a student's are, over both sides of it: measured over
/// her furi's frames alone they seemed to move sooner (and stop later), and her own
/// take's furi was placed a third of a frame inside its span.
#[test]
fn a_teachers_own_take_gives_back_her_span() {
    let samples = crate::util::samples();
    let mut checked = 0;
    for story_dir in ["fuji_musume", "haru_no_umi"] {
        let dir = samples.join("teacher").join(story_dir);
        let story = load_story(&dir, &Options::default()).unwrap();
        for reference in &story.references {
            let report =
                analyze_session(&reference.file, &story, &Options::default(), &mut |_| true)
                    .unwrap();
            let found: Vec<_> = report.furi.iter().filter(|f| f.present).collect();
            assert_eq!(found.len(), 1, "{}: {found:?}", reference.file.display());
            let frame = 1.0 / reference.rate().0;
            let (start, end) = (reference.start().0, reference.end().0);
            assert_eq!(found[0].name, reference.name);
            for (what, got, want) in [
                ("start", found[0].start_s, start),
                ("end", found[0].end_s, end),
            ] {
                assert!(
                    (got - want).abs() < 0.1 * frame,
                    "{} {what}: {got:.4} s, her span {want:.4} s",
                    reference.file.display()
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}

#[test]
fn corpus_boundaries_stay_as_close_as_measured() {
    let (dir, truth) = crate::util::written_corpus(Split::Dev, Size::SMALL);
    // The first take of each story: a synthetic flowing or resting one, and a
    // real-motion cut.
    let mut cases: Vec<Case> = Vec::new();
    for s in &truth.sessions {
        if !cases.iter().any(|c| c.story.ends_with(&s.story)) {
            cases.push(Case {
                session: dir.path().join(&s.file),
                story: dir.path().join("teacher").join(&s.story),
            });
        }
    }
    assert!(cases.len() >= 3, "{} stories", cases.len());
    // Measured on this corpus (stop 31): up to 0.059 s at 0.75, 0.084 s at 0.8,
    // 0.061 s at 1.25 and 0.093 s at 1.33, all on the real Xsens cut, in slow
    // movement, where a boundary is placed by the pose in one take and by its
    // neighbour's or the pass in the other (before the posture offset was left out
    // for takes that begin moving: 0.060, 0.080, 0.075 and 0.093 s; the Phoenix cut
    // now within 0.002 s, before 0.015 s); turned and moved, within a frame.
    let bounds = Bounds {
        tempos: vec![(0.75, 0.1), (0.8, 0.1), (1.25, 0.1), (1.33, 0.12)],
        same: 0.0,
    };
    let failures = check(&cases, &bounds);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every take of the small dev corpus, played at 0.6x, finds the furi it finds at
/// its own tempo. Its students dance at 0.7-1.4 of the teacher's tempo, so at 0.6x
/// a furi may last less than half the teacher's: the kernel could not match it
/// whole, and it was shown absent at confidence up to 1.00 (23 furi in the dev
/// split's 41 takes).
#[test]
fn a_corpus_take_danced_far_faster_finds_the_same_furi() {
    let (dir, truth) = crate::util::written_corpus(Split::Dev, Size::SMALL);
    let mut lost = Vec::new();
    for s in &truth.sessions {
        let story = load_story(
            &dir.path().join("teacher").join(&s.story),
            &Options::default(),
        )
        .unwrap();
        let recording = read_path(&dir.path().join(&s.file)).unwrap();
        let base = furi_names(&analyse(&recording, &story, dir.path(), "base.csv"));
        let faster = furi_names(&analyse(
            &at_tempo(&recording, 0.6),
            &story,
            dir.path(),
            "variant.csv",
        ));
        if faster != base {
            lost.push(format!("{}: {base:?} then {faster:?}", s.file));
        }
    }
    assert!(lost.is_empty(), "{}", lost.join("\n"));
}

/// The dev split's first `cases` real-motion cuts of each real take, written.
fn dev_real_cuts(cases: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let size = Size {
        stories: 0,
        real_cases: cases,
    };
    furi::synth::corpus::write_corpus(dir.path(), Split::Dev, size, &crate::util::real_dir())
        .unwrap();
    dir
}

/// A take that begins moving has no standing pose: the mean of its first half
/// second is a pose of the movement, another one at another tempo. The dev split's
/// second cut of the Phoenix dance begins so; offsetting the teacher's boundary
/// poses by it moved the boundaries with the tempo by up to 0.077 s. Without it
/// they stay within the bound.
#[test]
fn a_take_that_begins_moving_scales_with_the_tempo() {
    let dir = dev_real_cuts(2);
    let case = Case {
        session: dir.path().join("sessions/real_phoenix_2/take.csv"),
        story: dir.path().join("teacher/real_phoenix_2"),
    };
    let bounds = Bounds {
        tempos: vec![(0.75, 0.02), (0.8, 0.02), (1.25, 0.02), (1.33, 0.02)],
        same: 0.0,
    };
    let failures = check(&[case], &bounds);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A real take played slower finds each of its furi once, as at its own tempo. The
/// dev split's fourth Xsens cut, played at 1.25x and 1.33x, had its first furi cut
/// short and the rest of it taken by a repeat of the second that matched ten times
/// worse than the story's furi: the two margins outweighed the first furi's whole,
/// and the judgement then refused both, so the first furi was shown absent at
/// confidence 0.999 (1.25x) or 1.8 s short (1.33x). Only the furi found are held
/// here: this cut's boundaries, in slow movement, move with the tempo by more than
/// the bound (docs/matching.md).
#[test]
fn a_real_take_played_slower_finds_each_furi_once() {
    let dir = dev_real_cuts(4);
    let story = load_story(
        &dir.path().join("teacher/real_xsens_4"),
        &Options::default(),
    )
    .unwrap();
    let recording = read_path(&dir.path().join("sessions/real_xsens_4/take.csv")).unwrap();
    let base = furi_names(&analyse(&recording, &story, dir.path(), "base.csv"));
    assert_eq!(base.len(), story.references.len(), "{base:?}");
    for k in [0.75, 0.8, 1.25, 1.33] {
        let found = furi_names(&analyse(
            &at_tempo(&recording, k),
            &story,
            dir.path(),
            "variant.csv",
        ));
        assert_eq!(found, base, "tempo x{k}");
    }
}
