//! The evaluation corpus, small: both splits written from scratch (synthetic
//! stories furi did not tune on, phrases cut from the real takes in
//! `tests/data/real`), analysed, and held to what `furi eval` measures on the full
//! corpus (docs/matching.md, "Accuracy"). The bounds are the full corpus's
//! figures with a margin for the smaller sample, not the targets where those
//! are not met.

use furi::analysis::Options;
use furi::evaluation::{Evaluation, evaluate};
use furi::synth::corpus::{Pauses, Shape, Size, Split, write_corpus_shaped};

fn evaluated(split: Split) -> Evaluation {
    let (dir, _) = crate::util::written_corpus(split, Size::SMALL);
    let evaluation = evaluate(dir.path(), &Options::default()).unwrap();
    assert!(evaluation.errors.is_empty(), "{:?}", evaluation.errors);
    evaluation
}

fn holds_up(e: &Evaluation) {
    let o = &e.overall;
    assert!(o.true_furi >= 30, "{} furi", o.true_furi);
    assert_eq!(o.presence_recall, 1.0, "every furi danced is found");
    assert_eq!(
        o.presence_precision, 1.0,
        "no furi is found that was not danced"
    );
    assert!(
        o.median_abs_boundary_error_s <= 1.0 / 60.0,
        "median {}",
        o.median_abs_boundary_error_s
    );
    assert!(
        o.max_abs_boundary_error_s <= 0.8,
        "max {}",
        o.max_abs_boundary_error_s
    );
    assert!(
        o.mean_signed_duration_error_pct.abs() <= 1.0,
        "duration {} %",
        o.mean_signed_duration_error_pct
    );
    for kind in ["synthetic", "real"] {
        assert!(e.per_kind.contains_key(kind), "no {kind} sessions");
    }
    // The bound for real motion, met on these small splits (0.07 s and
    // 0.09 s, measured) though not on the full test split (0.24 s).
    let real = &e.per_kind["real"];
    assert!(
        real.max_abs_boundary_error_s <= 0.15,
        "real-motion max {}",
        real.max_abs_boundary_error_s
    );
}

/// Of the furi shown with confidence >= 0.9, at least 95 % have both boundaries
/// within 0.25 s.
fn confidence_keeps_its_promise(e: &Evaluation) {
    let bins = &e.overall.calibration;
    let (shown, right) = bins
        .iter()
        .filter(|b| b.from >= 0.9)
        .fold((0, 0), |(s, r), b| (s + b.shown, r + b.right));
    assert!(shown > 0);
    assert!(
        right as f64 >= 0.95 * shown as f64,
        "{right} of {shown} right at >= 0.9"
    );
}

/// A furi with a boundary more than half a second off is not shown as more likely
/// right than wrong; and the furi found at all are the ones there, so how many of
/// them count says the check was not empty.
fn large_errors_are_doubted(e: &Evaluation) -> usize {
    let mut hits = 0;
    for i in e.instances.iter().filter(|i| i.outcome == "hit") {
        hits += 1;
        let worst = i
            .start_error_s
            .unwrap_or(0.0)
            .abs()
            .max(i.end_error_s.unwrap_or(0.0).abs());
        if worst > 0.5 {
            let confidence = i.confidence.unwrap_or(1.0);
            assert!(
                confidence < 0.5,
                "{} {}: {worst:.3} s off at confidence {confidence:.2}",
                i.session,
                i.name
            );
        }
    }
    hits
}

#[test]
fn the_dev_split_is_found_as_measured() {
    let e = evaluated(Split::Dev);
    holds_up(&e);
    confidence_keeps_its_promise(&e);
    assert!(large_errors_are_doubted(&e) >= 30);
}

#[test]
fn the_test_split_is_found_as_measured() {
    let e = evaluated(Split::Test);
    holds_up(&e);
    confidence_keeps_its_promise(&e);
    assert!(large_errors_are_doubted(&e) >= 30);
}

#[test]
fn the_substituted_and_skipped_furi_are_absent() {
    let (dir, truth) = crate::util::written_corpus(Split::Dev, Size::SMALL);
    let e = evaluate(dir.path(), &Options::default()).unwrap();
    // The sessions where a furi of the story is not in the truth: skipped, or
    // replaced by another movement.
    let short: Vec<&str> = truth
        .sessions
        .iter()
        .filter(|s| s.kind.as_deref() == Some("synthetic"))
        .filter(|s| {
            let names: std::collections::BTreeSet<&str> =
                s.furi.iter().map(|f| f.name.as_str()).collect();
            let story = truth.sessions.iter().filter(|o| o.story == s.story);
            story
                .flat_map(|o| o.furi.iter())
                .any(|f| !names.contains(f.name.as_str()))
        })
        .map(|s| s.file.as_str())
        .collect();
    assert!(short.len() >= 4, "{short:?}");
    let false_found = e.instances.iter().filter(|i| i.outcome == "false").count();
    assert_eq!(false_found, 0);
}

/// The gaps between one furi's end and the next one's start in every synthetic
/// session of a split written with `pauses` (two stories, no real cases), with the
/// sessions' furi, and the folder (kept alive).
fn pauses_of(pauses: Pauses) -> (Vec<f64>, Vec<Vec<String>>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let real = crate::util::real_dir();
    let size = Size {
        stories: 2,
        real_cases: 0,
    };
    let shape = Shape {
        teacher_takes: 1,
        pauses,
    };
    write_corpus_shaped(dir.path(), Split::Dev, size, &real, shape).unwrap();
    let truth = furi::evaluation::read_ground_truth(dir.path()).unwrap();
    let mut gaps = Vec::new();
    let mut furi = Vec::new();
    for s in &truth.sessions {
        let mut spans: Vec<(f64, f64)> = s.furi.iter().map(|f| (f.start.0, f.end.0)).collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        gaps.extend(spans.windows(2).map(|w| w[1].0 - w[0].1));
        furi.push(s.furi.iter().map(|f| f.name.clone()).collect());
    }
    (gaps, furi, dir)
}

#[test]
fn short_pauses_keep_the_stories_and_are_found_as_well() {
    let (corpus_gaps, corpus_furi, _kept) = pauses_of(Pauses::Corpus);
    let (gaps, furi, dir) = pauses_of(Pauses::Short);
    assert_eq!(furi, corpus_furi, "the same sessions, the same furi");
    // The corpus's ma last 0.4-1.2 s; the short ones 0.1-0.35 s and their holds
    // 0.1-0.3 s; a repositioning step takes more than 1.5 s in both.
    let between = |gaps: &[f64], a: f64, b: f64| gaps.iter().filter(|&&g| a < g && g < b).count();
    assert!(between(&corpus_gaps, 0.4, 1.3) > 0, "{corpus_gaps:?}");
    assert_eq!(between(&gaps, 0.36, 1.4), 0, "{gaps:?}");
    assert!(between(&gaps, 0.05, 0.36) > 0, "{gaps:?}");
    let e = evaluate(dir.path(), &Options::default()).unwrap();
    assert!(e.errors.is_empty(), "{:?}", e.errors);
    let o = &e.overall;
    assert_eq!((o.presence_precision, o.presence_recall), (1.0, 1.0));
    assert!(
        o.median_abs_boundary_error_s <= 1.0 / 60.0,
        "median {}",
        o.median_abs_boundary_error_s
    );
    confidence_keeps_its_promise(&e);
    assert!(large_errors_are_doubted(&e) >= 20);
}

/// Teacher files without a story.toml are trimmed by the motion rule: where her
/// movement leaves rest and comes back to it. The corpus knows where it does. The
/// rule's start and end must be as near as measured, and not lean one way: a lean
/// moves every student's boundary with it.
#[test]
fn teacher_spans_by_the_motion_rule_are_where_her_movement_is() {
    let ten_stories = Size {
        stories: 10,
        real_cases: 1,
    };
    let (dir, truth) = crate::util::written_corpus(Split::Dev, ten_stories);
    let (mut starts, mut ends) = (Vec::new(), Vec::new());
    let mut stories: Vec<&str> = truth.teacher.iter().map(|t| t.story.as_str()).collect();
    stories.dedup();
    for story in stories {
        let story =
            furi::story::load_story(&dir.path().join("teacher").join(story), &Options::default())
                .unwrap();
        for reference in &story.references {
            if reference.trimmed_by != furi::story::TrimSource::Motion {
                continue;
            }
            let t = truth
                .teacher
                .iter()
                .find(|t| t.story == story.name && t.name == reference.name)
                .unwrap();
            starts.push(reference.start().0 - t.start_s);
            ends.push(reference.end().0 - t.end_s);
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let worst = |v: &[f64]| v.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    // Measured on these ten stories: means +0.006 s (start) and -0.009 s (end),
    // worst 0.040 s; the plain extrapolation of the levels had -0.03 s and +0.03 s
    // and 0.09 s over the twenty of the large dev split.
    assert!(
        starts.len() >= 10,
        "{} spans by the motion rule",
        starts.len()
    );
    for (what, errors) in [("start", &starts), ("end", &ends)] {
        assert!(
            mean(errors).abs() <= 0.015 && worst(errors) <= 0.06,
            "{what}: mean {:+.4} s, worst {:.4} s over {} spans",
            mean(errors),
            worst(errors),
            errors.len()
        );
    }
}
