//! Checks that the synthetic motion is a plausible human body.

use super::*;
use furi_core::units::Frame;
use glam::Vec3;

fn clean(mut dancer: Dancer) -> Dancer {
    dancer.style.noise_mm = 0.0;
    dancer.style.occlusions = false;
    dancer
}

fn p(rec: &Recording, f: usize, n: usize) -> Vec3 {
    rec.frame_points(Frame(f))[n - 1]
}

fn angle_at(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    (a - b).angle_between(c - b).to_degrees()
}

/// Every take of the samples, without noise or gaps.
fn clean_sessions() -> Vec<(String, Recording, Vec<TruthSpan>)> {
    let stories = stories();
    let mut out = Vec::new();
    for (i, story) in stories.iter().enumerate() {
        for f in 0..story.furi.len() {
            let (rec, span) =
                render_teacher(&clean(Dancer::teacher()), story, f, SAMPLE_RATE).unwrap();
            out.push((format!("teacher {i} {f}"), rec, vec![span]));
        }
    }
    for plan in sample_sessions() {
        let story = &stories[plan.story];
        let (rec, truth) = render_session(
            &clean(Dancer::student(plan.student)),
            story,
            &plan.order,
            plan.take,
            SAMPLE_RATE,
        )
        .unwrap();
        out.push((plan.file(story), rec, truth));
    }
    out
}

#[test]
fn motion_is_humanly_possible() {
    for (name, rec, _) in clean_sessions() {
        let rate = rec.rate().0 as f32;
        let mut min_knee = f32::MAX;
        let mut max_speed = (0.0f32, 0, 0);
        let standing = (p(&rec, 0, 26).y, p(&rec, 0, 27).y);
        for f in 0..rec.frame_count() {
            for (a, b, c) in [(21, 25, 27), (20, 24, 26)] {
                let knee = angle_at(p(&rec, f, a), p(&rec, f, b), p(&rec, f, c));
                min_knee = min_knee.min(knee);
                assert!(
                    (90.0..=180.0).contains(&knee),
                    "{name} frame {f}: knee {a}-{b}-{c} at {knee}"
                );
            }
            let pts = rec.frame_points(Frame(f));
            assert!(
                pts.iter().all(|q| q.y > 5.0),
                "{name} frame {f}: a marker at the floor"
            );
            // One foot always on the floor (its ankle marker at its standing height).
            let (left, right) = (p(&rec, f, 26).y - standing.0, p(&rec, f, 27).y - standing.1);
            assert!(
                left.min(right) < 2.0,
                "{name} frame {f}: both feet up ({left}, {right})"
            );
            assert!(
                left.max(right) < 40.0,
                "{name} frame {f}: a foot lifted high ({left}, {right})"
            );
            assert!(
                left.min(right) > -2.0,
                "{name} frame {f}: a foot in the floor ({left}, {right})"
            );
            // The waist triangle keeps its shape.
            let (back, left, right) = (p(&rec, f, 19), p(&rec, f, 20), p(&rec, f, 21));
            let width = (left - right).length();
            let depth = (left - right).cross(back - right).length() / width;
            assert!(
                (180.0..300.0).contains(&width) && depth > 120.0,
                "{name} frame {f}: waist {width} x {depth}"
            );
            if f > 0 {
                for (m, (q0, q1)) in rec.frame_points(Frame(f - 1)).iter().zip(pts).enumerate() {
                    let speed = (*q1 - *q0).length() * rate;
                    if speed > max_speed.0 {
                        max_speed = (speed, m + 1, f);
                    }
                }
            }
        }
        let (speed, fastest, at) = max_speed;
        eprintln!(
            "{name}: fastest marker {fastest} at {speed:.0} mm/s, frame {at}; knees down to {min_knee:.0} deg"
        );
        assert!(
            speed < 5000.0,
            "{name}: marker {fastest} moves at {speed} mm/s at frame {at}"
        );
        assert!(
            min_knee < 150.0,
            "{name}: the knees never bend ({min_knee})"
        );
    }
}

#[test]
fn rendering_is_deterministic() {
    let story = &stories()[1];
    let a = render_session(&Dancer::student(1), story, &[0, 1, 2], 1, SAMPLE_RATE).unwrap();
    let b = render_session(&Dancer::student(1), story, &[0, 1, 2], 1, SAMPLE_RATE).unwrap();
    assert_eq!(a.1, b.1);
    assert!(
        a.0.positions()
            .iter()
            .zip(b.0.positions())
            .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
    );
}

#[test]
fn sessions_have_their_furi_in_order_with_gaps_and_occlusions() {
    let story = &stories()[0];
    let (rec, truth) =
        render_session(&Dancer::student(3), story, &[0, 1, 2], 2, SAMPLE_RATE).unwrap();
    assert_eq!(
        truth.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(),
        ["01_sashi_ogi", "02_mikaeri", "03_kazashi"]
    );
    assert!(truth[0].start.0 >= 1.0 && truth[0].start.0 <= 2.0);
    for w in truth.windows(2) {
        let gap = w[1].start.0 - w[0].end.0;
        assert!((0.45..=2.05).contains(&gap), "gap {gap}");
    }
    assert!(rec.duration().0 - truth[2].end.0 > 0.8);
    assert!(rec.duration().0 - truth[2].end.0 < 1.1);
    assert!(rec.missing_per_marker().iter().sum::<usize>() > 30);
    let waist_missing: usize = rec.missing_per_marker()[18..21].iter().sum();
    assert!(waist_missing > 0 && waist_missing < 12);
}

#[test]
fn students_place_themselves_anywhere_and_travel() {
    let story = &stories()[0];
    let mut headings = Vec::new();
    for s in 1..=3 {
        for take in 1..=2 {
            let (rec, truth) = render_session(
                &clean(Dancer::student(s)),
                story,
                &[0, 1, 2],
                take,
                SAMPLE_RATE,
            )
            .unwrap();
            let frame = |t: Seconds| rec.rate().frame_at(t).0;
            let sacrum = p(&rec, 0, 19);
            assert!(sacrum.x.abs() < 1800.0 && sacrum.z.abs() < 1800.0);
            let front = p(&rec, 0, 20) - p(&rec, 0, 21);
            headings.push(front.z.atan2(front.x).to_degrees());
            // The mikaeri travels some 40 cm.
            let travel = p(&rec, frame(truth[1].end), 19) - p(&rec, frame(truth[1].start), 19);
            assert!(
                Vec3::new(travel.x, 0.0, travel.z).length() > 250.0,
                "travel {travel}"
            );
        }
    }
    let spread = headings.iter().cloned().fold(f32::MIN, f32::max)
        - headings.iter().cloned().fold(f32::MAX, f32::min);
    assert!(spread > 90.0, "{headings:?}");
}

#[test]
fn long_session_and_reference_have_the_asked_length() {
    let long = long_session(7, Hz(120.0), Seconds(40.0)).unwrap();
    assert_eq!(long.frame_count(), 4800);
    assert_eq!(long.rate(), Hz(120.0));
    let reference = reference(3, Hz(120.0), Seconds(20.0)).unwrap();
    assert_eq!(reference.frame_count(), 2400);
    // Motion all along: the fan moves in every 5 s window.
    for start in (0..2400 - 600).step_by(600) {
        let moved = (start..start + 600)
            .map(|f| p(&reference, f, 32))
            .fold((f32::MAX, f32::MIN), |(lo, hi), q| {
                (lo.min(q.y), hi.max(q.y))
            });
        assert!(moved.1 - moved.0 > 50.0, "window at {start}");
    }
    assert!(long_session(1, Hz(0.0), Seconds(1.0)).is_err());
}
