//! Holds on generated furi with known holds (`furi::synth::holds`): the parameters
//! are chosen on the dev split (`dev_grid`, ignored: it prints), measured here on the
//! test split, whose seeds the dev split never sees.

use furi::body::holds::HoldParams;
use furi::read::prepare::PreparedRecording;
use furi::synth::corpus::Split;
use furi::synth::holds::{HoldCase, HoldScore, HoldSpec, found, found_in, prepared, render};
use furi::units::Seconds;

const CASES: usize = 80;

/// A split's cases, rendered and prepared once.
fn cases(split: Split) -> Vec<(HoldSpec, HoldCase, PreparedRecording)> {
    cases_n(split, CASES)
}

fn cases_n(split: Split, n: usize) -> Vec<(HoldSpec, HoldCase, PreparedRecording)> {
    (0..n)
        .map(|i| {
            let spec = HoldSpec::draw(split, i);
            let case = render(&spec).unwrap();
            let prepared = prepared(&case).unwrap();
            (spec, case, prepared)
        })
        .collect()
}

/// The score over a split's cases, with the flowing cases' false holds apart and
/// the number of swaying cases.
fn measure(
    cases: &[(HoldSpec, HoldCase, PreparedRecording)],
    params: &HoldParams,
) -> (HoldScore, usize, usize) {
    let mut score = HoldScore::default();
    let (mut flowing_false, mut swaying_cases) = (0, 0);
    for (spec, case, prepared) in cases {
        let holds = found_in(prepared, case, params);
        let s = HoldScore::of(&holds, &case.holds);
        if spec.flowing {
            flowing_false += s.false_holds;
        }
        if spec.sway > 0.0 {
            swaying_cases += 1;
        }
        score.add(s);
    }
    (score, flowing_false, swaying_cases)
}

fn print(name: &str, params: &HoldParams, (s, flowing_false, _): &(HoldScore, usize, usize)) {
    let mut e = s.edge_errors.clone();
    e.sort_by(f64::total_cmp);
    let p90 = e.get(e.len() * 9 / 10).copied().unwrap_or(f64::NAN);
    println!(
        "{name} still {:.3} factor {:.1} min {:.2} hw {:.3} rise {:.3}: edges {} median {:.4} p90 {:.4}, missed {} (longest {:.3} s), false {} (in flowing furi {})",
        params.still_bh_per_s,
        params.floor_factor,
        params.min_hold.0,
        params.half_window.0,
        params.min_rise.0,
        e.len(),
        s.median_edge_error(),
        p90,
        s.missed.len(),
        s.longest_missed(),
        s.false_holds,
        flowing_false
    );
}

#[test]
#[ignore = "prints the dev split's grid: cargo test --release --test holds -- --ignored --nocapture"]
fn dev_grid() {
    let dev = cases_n(Split::Dev, 300);
    for still in [0.02, 0.05] {
        for factor in [1.0, 1.5, 2.0] {
            for hw in [0.025, 1.0 / 30.0, 0.05] {
                for rise in [0.025, 0.05, 0.1] {
                    let params = HoldParams {
                        still_bh_per_s: still,
                        floor_factor: factor,
                        min_hold: Seconds(0.2),
                        half_window: Seconds(hw),
                        min_rise: Seconds(rise),
                    };
                    print("dev", &params, &measure(&dev, &params));
                }
            }
        }
    }
}

#[test]
fn on_the_test_split_holds_are_placed_within_10_ms_and_none_longer_than_300_ms_is_missed() {
    let params = HoldParams::default();
    let result = measure(&cases(Split::Test), &params);
    print("test", &params, &result);
    let (score, flowing_false, swaying) = result;
    assert!(swaying >= CASES / 3, "the split has swaying cases");
    assert!(score.edge_errors.len() >= 40, "{}", score.edge_errors.len());
    // Measured 0.0034 s (0.034 s before the edges were fitted through the window).
    assert!(score.median_edge_error() < 0.01, "{score:?}");
    assert!(score.longest_missed() <= 0.3, "{:?}", score.missed);
    assert_eq!(flowing_false, 0, "no hold in flowing furi");
    assert_eq!(score.false_holds, 0, "{score:?}");
}

/// The first held, swaying case of the test split with a hold of 0.5 s or more.
fn swaying_held_spec() -> HoldSpec {
    (0..CASES)
        .map(|i| HoldSpec::draw(Split::Test, i))
        .filter(|s| !s.flowing && s.sway > 0.0)
        .find(|s| {
            render(s)
                .unwrap()
                .holds
                .iter()
                .any(|h| h.1.0 - h.0.0 >= 0.5)
        })
        .unwrap()
}

fn durations(holds: &[(Seconds, Seconds)]) -> Vec<f64> {
    holds.iter().map(|h| h.1.0 - h.0.0).collect()
}

#[test]
fn the_same_furi_danced_slower_holds_proportionally_longer() {
    let params = HoldParams::default();
    let spec = swaying_held_spec();
    let slower = HoldSpec {
        tempo: spec.tempo * 1.4,
        ..spec.clone()
    };
    let (a, b) = (render(&spec).unwrap(), render(&slower).unwrap());
    let (found_a, found_b) = (found(&a, &params).unwrap(), found(&b, &params).unwrap());
    assert!(!found_a.is_empty());
    assert_eq!(found_a.len(), found_b.len(), "{found_a:?} {found_b:?}");
    for (da, db) in durations(&found_a).iter().zip(durations(&found_b)) {
        // The edges are within a few hundredths either way.
        assert!((db - 1.4 * da).abs() < 0.08, "{da} -> {db}");
    }
}

#[test]
fn the_same_furi_turned_and_moved_has_the_same_holds() {
    let params = HoldParams::default();
    let spec = swaying_held_spec();
    let mut moved = spec.clone();
    moved.placing.x += 900.0;
    moved.placing.z -= 700.0;
    moved.placing.yaw += 135.0;
    let (a, b) = (render(&spec).unwrap(), render(&moved).unwrap());
    let (found_a, found_b) = (found(&a, &params).unwrap(), found(&b, &params).unwrap());
    assert!(!found_a.is_empty());
    assert_eq!(found_a.len(), found_b.len());
    // The marker noise is the same draw in the room's axes, so it meets the turned
    // motion differently: the edges agree to the accuracy holds are placed with.
    for (x, y) in found_a.iter().zip(&found_b) {
        assert!(
            (x.0.0 - y.0.0).abs() < 0.05 && (x.1.0 - y.1.0).abs() < 0.05,
            "{x:?} {y:?}"
        );
    }
}

/// The whole analysis on a student who dances the teacher's furi with its holds 1.25
/// times slower, elsewhere in the room: every teacher hold is paired with the
/// student's, each a quarter longer, none skipped or added, and each third of the
/// furi 20 % slower.
#[test]
fn a_slower_student_s_holds_pair_with_the_teacher_s_and_are_longer() {
    use furi::analysis::{Options, analyze_prepared};
    use furi::story::{Reference, Story, TrimSource};
    use furi::units::{Frame, FrameSpan};
    let teacher_spec = swaying_held_spec();
    let mut student_spec = HoldSpec {
        tempo: teacher_spec.tempo * 1.25,
        ..teacher_spec.clone()
    };
    student_spec.placing.x -= 800.0;
    student_spec.placing.yaw -= 90.0;
    let teacher = render(&teacher_spec).unwrap();
    let student = render(&student_spec).unwrap();
    let prepared_teacher = prepared(&teacher).unwrap();
    let rate = prepared_teacher.body.rate.0;
    let span = FrameSpan::new(
        Frame((teacher.furi.0.0 * rate).round() as usize),
        Frame((teacher.furi.1.0 * rate).round() as usize + 1),
    );
    let story = Story {
        name: "holds".into(),
        dir: "teacher/holds".into(),
        references: vec![Reference::on_frames(
            "01_furi".into(),
            "teacher/holds/01_furi.csv".into(),
            span,
            TrimSource::StoryToml,
            prepared_teacher,
        )],
        folder_warnings: Vec::new(),
    };
    let session = prepared(&student).unwrap();
    let report = analyze_prepared(&session, &story, &Options::default(), &mut |_| true).unwrap();
    let furi = &report.furi[0];
    assert!(furi.present);
    let ma = &furi.ma;
    assert!(!ma.holds.is_empty());
    assert!(
        ma.skipped_holds.is_empty() && ma.added_holds.is_empty(),
        "{ma:?}"
    );
    for h in &ma.holds {
        assert!(
            (h.duration_diff_s - 0.25 * h.teacher_duration_s).abs() < 0.1,
            "{h:?}"
        );
    }
    let parts = ma.tempo_parts_pct.unwrap();
    for p in [parts.jo, parts.ha, parts.kyu] {
        assert!((p + 20.0).abs() < 8.0, "{parts:?}");
    }
    let (moving, teacher_moving) = (ma.moving_share.unwrap(), ma.teacher_moving_share.unwrap());
    assert!(moving > 0.0 && moving < 1.0 && (moving - teacher_moving).abs() < 0.05);
    assert_eq!(
        furi.data_quality.score_unweighted,
        Some(furi.score),
        "no sample filled"
    );
}
