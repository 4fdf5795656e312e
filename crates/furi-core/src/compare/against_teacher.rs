//! Comparing a found furi with the teacher's along the warping path: duration,
//! tempo inside the furi, every angle, the chains as a whole, and a score.

use crate::body::angles::{AngleKind, AngleSeries, CHAINS};
use crate::report::{AngleDiff, AngleTrace, ChainDiff};
use crate::units::Hz;

/// A warping path in absolute frames: (session frame, teacher file frame).
pub type FramePath = [(usize, usize)];

/// Per-angle differences along the path (student minus teacher).
pub(crate) fn angle_differences(
    student: &AngleSeries,
    teacher: &AngleSeries,
    path: &FramePath,
) -> Vec<AngleDiff> {
    let mut out = Vec::new();
    for (a, def) in student.defs.iter().enumerate() {
        let diffs: Vec<f64> = path
            .iter()
            .filter_map(|&(s, t)| {
                Some(f64::from(
                    def.kind.difference(student.get(s, a)?, teacher.get(t, a)?),
                ))
            })
            .collect();
        if diffs.is_empty() {
            continue;
        }
        let n = diffs.len() as f64;
        out.push(AngleDiff {
            name: def.name.to_string(),
            mean_abs_diff_deg: diffs.iter().map(|d| d.abs()).sum::<f64>() / n,
            rms_diff_deg: (diffs.iter().map(|d| d * d).sum::<f64>() / n).sqrt(),
            mean_diff_deg: diffs.iter().sum::<f64>() / n,
            band: None,
        });
    }
    out
}

/// Chain-level differences: the RMS over all of a chain's angles together.
pub(crate) fn chain_differences(angles: &[AngleDiff]) -> Vec<ChainDiff> {
    CHAINS
        .iter()
        .filter_map(|(name, members)| {
            let found: Vec<&AngleDiff> = angles
                .iter()
                .filter(|a| members.contains(&a.name.as_str()))
                .collect();
            if found.is_empty() {
                return None;
            }
            let mean_sq = found
                .iter()
                .map(|a| a.rms_diff_deg * a.rms_diff_deg)
                .sum::<f64>()
                / found.len() as f64;
            Some(ChainDiff {
                name: name.to_string(),
                angles: found.iter().map(|a| a.name.clone()).collect(),
                rms_diff_deg: mean_sq.sqrt(),
            })
        })
        .collect()
}

/// How many points the tempo curve and the traces have.
pub const TEMPO_POINTS: usize = 40;
pub const TRACE_POINTS: usize = 120;

/// The student's tempo relative to the teacher along the furi, percent (+ faster),
/// from the local slope of the path over a window of a tenth of the furi.
pub(crate) fn tempo_curve(path: &FramePath, student_rate: Hz, teacher_rate: Hz) -> Vec<f64> {
    let Some(teacher_at) = teacher_frames(path, Pick::Last) else {
        return Vec::new();
    };
    let span = (teacher_at.len() - 1).max(1);
    let half = (span / 20).max(1);
    (0..TEMPO_POINTS)
        .map(|p| {
            let centre = p * span / (TEMPO_POINTS - 1).max(1);
            let (a, b) = (
                centre.saturating_sub(half),
                (centre + half).min(teacher_at.len() - 1),
            );
            let student_s = (b - a) as f64 / student_rate.0;
            let teacher_s = (teacher_at[b] - teacher_at[a]) / teacher_rate.0;
            if student_s > 0.0 {
                (teacher_s / student_s - 1.0) * 100.0
            } else {
                0.0
            }
        })
        .collect()
}

/// Which teacher frame stands for a student frame the path holds several of.
#[derive(Clone, Copy)]
enum Pick {
    First,
    Last,
}

/// The teacher frame the path reaches at every student frame from its first to its
/// last, linear between the student frames the path has: a path stretched back from
/// the matching rate has one only every few frames. None for an empty path.
fn teacher_frames(path: &FramePath, pick: Pick) -> Option<Vec<f64>> {
    let (first, last) = (path.first()?.0, path.last()?.0);
    let mut known: Vec<(usize, usize)> = Vec::with_capacity(path.len());
    for &(s, t) in path {
        match known.last_mut() {
            Some(k) if k.0 == s => {
                if matches!(pick, Pick::Last) {
                    k.1 = t;
                }
            }
            _ => known.push((s, t)),
        }
    }
    let mut at = vec![0.0; last - first + 1];
    for pair in known.windows(2) {
        let ((s0, t0), (s1, t1)) = (pair[0], pair[1]);
        for s in s0..s1 {
            let w = (s - s0) as f64 / (s1 - s0) as f64;
            at[s - first] = t0 as f64 + (t1 as f64 - t0 as f64) * w;
        }
    }
    if let Some(&(s, t)) = known.last() {
        at[s - first] = t as f64;
    }
    Some(at)
}

/// Trace values are kept to 1/TRACE_STEPS_PER_DEG degree (0.01°), far below what
/// markers resolve: printed with all of an f32's digits, the traces would be most of
/// a report's size.
const TRACE_STEPS_PER_DEG: f32 = 100.0;

fn to_trace_step(deg: f32) -> f32 {
    // Dividing by a whole number gives the f32 nearest to the rounded value, which
    // prints as it.
    (deg * TRACE_STEPS_PER_DEG).round() / TRACE_STEPS_PER_DEG
}

/// Traces of every measured angle at evenly spaced student frames, with the aligned
/// teacher frames.
pub fn traces(
    student: &AngleSeries,
    teacher: &AngleSeries,
    path: &FramePath,
) -> (Vec<AngleTrace>, Vec<[usize; 2]>) {
    let (Some(first), Some(teacher_at)) = (path.first(), teacher_frames(path, Pick::First)) else {
        return (Vec::new(), Vec::new());
    };
    let span = teacher_at.len() - 1;
    let points = TRACE_POINTS.min(span + 1);
    let aligned: Vec<[usize; 2]> = (0..points)
        .map(|p| {
            let offset = if points > 1 {
                p * span / (points - 1)
            } else {
                0
            };
            [first.0 + offset, teacher_at[offset].round() as usize]
        })
        .collect();
    let traces = student
        .defs
        .iter()
        .enumerate()
        .filter(|(a, _)| aligned.iter().any(|&[s, _]| student.get(s, *a).is_some()))
        .map(|(a, def)| AngleTrace {
            name: def.name.to_string(),
            student: aligned
                .iter()
                .map(|&[s, _]| student.get(s, a).map(to_trace_step))
                .collect(),
            teacher: aligned
                .iter()
                .map(|&[_, t]| teacher.get(t, a).map(to_trace_step))
                .collect(),
        })
        .collect();
    (traces, aligned)
}

/// Angles that enter the score: those between segments (joint angles and twists),
/// which mean the same on every body and never wrap.
fn is_scored(diff: &AngleDiff, student: &AngleSeries) -> bool {
    student
        .defs
        .iter()
        .any(|d| d.name == diff.name && d.kind == AngleKind::Between)
}

/// Angle RMS (degrees) at which the posture term of the score falls to 1/e.
pub const SCORE_ANGLE_SCALE_DEG: f64 = 25.0;
/// |ln(duration ratio)| at which the timing term falls to 1/e.
pub const SCORE_DURATION_SCALE: f64 = 1.0;

/// The RMS (degrees) over the joint angles and twists of a comparison.
pub(crate) fn joint_rms(angles: &[AngleDiff], series: &AngleSeries) -> f64 {
    let scored: Vec<f64> = angles
        .iter()
        .filter(|a| is_scored(a, series))
        .map(|a| a.rms_diff_deg)
        .collect();
    if scored.is_empty() {
        0.0
    } else {
        (scored.iter().map(|v| v * v).sum::<f64>() / scored.len() as f64).sqrt()
    }
}

/// The imitation score 0..100 of one furi:
/// `100 * exp(-R / 25) * exp(-|ln(d_student / d_teacher)| / 1)`, where R is the RMS
/// (degrees) over the joint angles and twists along the warping path.
pub(crate) fn furi_score(
    angles: &[AngleDiff],
    student: &AngleSeries,
    duration_s: f64,
    teacher_duration_s: f64,
) -> f64 {
    score_of(joint_rms(angles, student), duration_s, teacher_duration_s)
}

/// The score of a furi from its joint RMS `r` (degrees) and the two durations.
pub fn score_of(r: f64, duration_s: f64, teacher_duration_s: f64) -> f64 {
    let timing = if duration_s > 0.0 && teacher_duration_s > 0.0 {
        (duration_s / teacher_duration_s).ln().abs()
    } else {
        1.0
    };
    100.0 * (-r / SCORE_ANGLE_SCALE_DEG).exp() * (-timing / SCORE_DURATION_SCALE).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tempo_of_a_student_at_half_speed_is_minus_fifty_percent() {
        let path: Vec<(usize, usize)> = (0..200).map(|s| (100 + s, s / 2)).collect();
        let tempo = tempo_curve(&path, Hz(100.0), Hz(100.0));
        assert_eq!(tempo.len(), TEMPO_POINTS);
        for t in &tempo[2..TEMPO_POINTS - 2] {
            assert!((t + 50.0).abs() < 6.0, "{t}");
        }
    }

    #[test]
    fn a_path_with_student_frames_only_every_few_frames_has_a_steady_tempo() {
        // Stretched from a quarter-rate alignment: a student frame every 4, the
        // teacher at 80% of the student's frames.
        let path: Vec<(usize, usize)> = (0..=100).map(|c| (50 + 4 * c, (16 * c) / 5)).collect();
        let tempo = tempo_curve(&path, Hz(120.0), Hz(120.0));
        assert_eq!(tempo.len(), TEMPO_POINTS);
        for t in &tempo {
            assert!((t + 20.0).abs() < 2.5, "{tempo:?}");
        }
        let at = teacher_frames(&path, Pick::First).unwrap();
        assert_eq!(at.len(), 401);
        assert_eq!((at[0], at[400]), (0.0, 320.0));
        assert!(at.windows(2).all(|w| w[1] >= w[0]));
        assert!((at[2] - 1.5).abs() < 1e-9);
    }

    #[test]
    fn where_the_path_holds_several_teacher_frames_the_pick_says_which() {
        let path = [(10, 0), (10, 1), (10, 2), (11, 3), (13, 5)];
        assert_eq!(
            teacher_frames(&path, Pick::First).unwrap(),
            vec![0.0, 3.0, 4.0, 5.0]
        );
        assert_eq!(
            teacher_frames(&path, Pick::Last).unwrap(),
            vec![2.0, 3.0, 4.0, 5.0]
        );
        assert!(teacher_frames(&[], Pick::Last).is_none());
    }

    #[test]
    fn score_is_100_for_a_perfect_copy_and_falls_with_errors() {
        let student = AngleSeries::compute(&[]);
        let perfect = vec![AngleDiff {
            name: "r_elbow".into(),
            mean_abs_diff_deg: 0.0,
            rms_diff_deg: 0.0,
            mean_diff_deg: 0.0,
            band: None,
        }];
        assert!((furi_score(&perfect, &student, 5.0, 5.0) - 100.0).abs() < 1e-9);
        let off = vec![AngleDiff {
            name: "r_elbow".into(),
            mean_abs_diff_deg: 25.0,
            rms_diff_deg: 25.0,
            mean_diff_deg: 0.0,
            band: None,
        }];
        assert!((furi_score(&off, &student, 5.0, 5.0) - 100.0 / std::f64::consts::E).abs() < 1e-6);
        assert!(furi_score(&perfect, &student, 10.0, 5.0) < 60.0);
    }

    #[test]
    fn chains_combine_their_angles() {
        let a = |n: &str, r: f64| AngleDiff {
            name: n.into(),
            mean_abs_diff_deg: r,
            rms_diff_deg: r,
            mean_diff_deg: 0.0,
            band: None,
        };
        let chains = chain_differences(&[a("r_elbow", 3.0), a("r_upper_arm", 4.0)]);
        let arm = chains.iter().find(|c| c.name == "r_arm_chain").unwrap();
        assert!((arm.rms_diff_deg - (12.5f64).sqrt()).abs() < 1e-9);
    }
}
