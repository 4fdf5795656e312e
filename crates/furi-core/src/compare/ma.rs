//! Ma inside a found furi: the teacher's holds mapped to the student's through the
//! warping path, the holds one of them made and the other did not, the share of
//! the furi spent moving, and the tempo in each third of the teacher's furi (jo, ha,
//! kyu).

use crate::body::holds::{self, Hold, HoldParams};
use crate::compare::against_teacher::FramePath;
use crate::report::ma::{FuriMa, HoldDiff, HoldSpan, TempoParts};
use crate::units::{Frames, Hz, Seconds};

/// A mapped teacher hold and a student hold pair up when they overlap, with this
/// much slack either side: the path inside a hold, where both bodies are still, can
/// put the still frames anywhere against each other.
const PAIRING_SLACK: Seconds = Seconds(0.1);

/// One side of a comparison: a body and the furi's frames in it.
pub struct Side<'a> {
    pub body: &'a crate::body::body_frame::BodyMotion,
    /// The furi's first and last frame.
    pub first: usize,
    pub last: usize,
    /// The furi's first and last instant, between frames where they are known so.
    pub span: (Seconds, Seconds),
    /// The standing pose at the recording's start (the still body's activity).
    pub standing: Frames,
}

impl Side<'_> {
    /// The holds inside the furi, seconds from the recording's first frame.
    pub fn holds(&self, params: &HoldParams) -> Vec<Hold> {
        let offset = self.first as f64 / self.body.rate.0;
        holds::in_range(self.body, self.first..self.last + 1, self.standing, params)
            .into_iter()
            .map(|h| Hold {
                start: Seconds(h.start.0 + offset),
                end: Seconds(h.end.0 + offset),
            })
            .collect()
    }
}

/// The ma of a furi found at `student` against the teacher's furi at `teacher`
/// (whose holds, by [`Side::holds`], are `t_holds`: the same for every furi found),
/// with the warping path (session frame, teacher file frame) between them.
pub fn of_furi(
    student: &Side,
    teacher: &Side,
    t_holds: &[Hold],
    path: &FramePath,
    params: &HoldParams,
) -> FuriMa {
    let s_holds = student.holds(params);
    let map = |t: Seconds| student_time_at(path, t, teacher.body.rate, student.body.rate);
    let (pairs, skipped, added) = pair_holds(t_holds, &s_holds, &map);
    FuriMa {
        holds: pairs
            .iter()
            .map(|&(t, s)| HoldDiff {
                teacher_start_s: t.start.0,
                teacher_end_s: t.end.0,
                teacher_duration_s: t.duration().0,
                student_start_s: s.start.0,
                student_end_s: s.end.0,
                student_duration_s: s.duration().0,
                duration_diff_s: s.duration().0 - t.duration().0,
            })
            .collect(),
        skipped_holds: skipped.iter().map(span_of).collect(),
        added_holds: added.iter().map(span_of).collect(),
        moving_share: moving_share(&s_holds, student.span),
        teacher_moving_share: moving_share(t_holds, teacher.span),
        tempo_parts_pct: tempo_parts(teacher.span, student.span, &map),
    }
}

fn span_of(h: &Hold) -> HoldSpan {
    HoldSpan {
        start_s: h.start.0,
        end_s: h.end.0,
        duration_s: h.duration().0,
    }
}

/// 1 minus the holds' share of the furi's time; None for a furi of no time.
pub fn moving_share(holds: &[Hold], (start, end): (Seconds, Seconds)) -> Option<f64> {
    let length = end.0 - start.0;
    // A NaN length (a furi with no time) has no share either.
    if length.is_nan() || length <= 0.0 {
        return None;
    }
    let held: f64 = holds
        .iter()
        .map(|h| (h.end.0.min(end.0) - h.start.0.max(start.0)).max(0.0))
        .sum();
    Some((1.0 - held / length).clamp(0.0, 1.0))
}

/// The student's relative tempo (percent, + faster) over each third of the teacher's
/// furi time; the thirds' inner edges reach the student through `map`, the outer ones
/// are the furi's boundaries.
pub fn tempo_parts(
    (t0, t1): (Seconds, Seconds),
    (s0, s1): (Seconds, Seconds),
    map: &dyn Fn(Seconds) -> Option<Seconds>,
) -> Option<TempoParts> {
    let third = (t1.0 - t0.0) / 3.0;
    if third.is_nan() || third <= 0.0 {
        return None;
    }
    let teacher = [t0.0, t0.0 + third, t0.0 + 2.0 * third, t1.0];
    let student = [
        s0.0,
        map(Seconds(teacher[1]))?.0,
        map(Seconds(teacher[2]))?.0,
        s1.0,
    ];
    let part = |k: usize| {
        let s = student[k + 1] - student[k];
        (s > 0.0).then(|| (third / s - 1.0) * 100.0)
    };
    Some(TempoParts {
        jo: part(0)?,
        ha: part(1)?,
        kyu: part(2)?,
    })
}

/// The session time the path reaches at teacher time `t` (linear between the path's
/// points; where the path stays on the teacher frame, the middle of the student's
/// frames there). None for an empty path.
pub fn student_time_at(
    path: &FramePath,
    t: Seconds,
    teacher_rate: Hz,
    student_rate: Hz,
) -> Option<Seconds> {
    let (first, last) = (path.first()?, path.last()?);
    if !teacher_rate.is_usable() || !student_rate.is_usable() {
        return None;
    }
    let frame = t.0 * teacher_rate.0;
    let student_frame = if frame <= first.1 as f64 {
        first.0 as f64
    } else if frame >= last.1 as f64 {
        last.0 as f64
    } else {
        let after = path.partition_point(|p| (p.1 as f64) < frame);
        let before = path.partition_point(|p| (p.1 as f64) <= frame);
        if before > after {
            // The path holds the teacher frame over student frames after..before.
            (path[after].0 + path[before - 1].0) as f64 / 2.0
        } else {
            let (a, b) = (path[after - 1], path[after]);
            let w = (frame - a.1 as f64) / (b.1 - a.1) as f64;
            a.0 as f64 + w * (b.0 as f64 - a.0 as f64)
        }
    };
    Some(Seconds(student_frame / student_rate.0))
}

type Pairs = (Vec<(Hold, Hold)>, Vec<Hold>, Vec<Hold>);

/// Each teacher hold paired with the student hold its mapped span overlaps most
/// (largest overlaps first, each hold once); what is left is skipped (teacher) or
/// added (student).
fn pair_holds(
    teacher: &[Hold],
    student: &[Hold],
    map: &dyn Fn(Seconds) -> Option<Seconds>,
) -> Pairs {
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for (i, t) in teacher.iter().enumerate() {
        let (Some(a), Some(b)) = (map(t.start), map(t.end)) else {
            continue;
        };
        let (a, b) = (a.0 - PAIRING_SLACK.0, b.0 + PAIRING_SLACK.0);
        for (j, s) in student.iter().enumerate() {
            let overlap = s.end.0.min(b) - s.start.0.max(a);
            if overlap > 0.0 {
                candidates.push((overlap, i, j));
            }
        }
    }
    candidates.sort_by(|x, y| y.0.total_cmp(&x.0));
    let (mut t_used, mut s_used) = (vec![false; teacher.len()], vec![false; student.len()]);
    let mut pairs = Vec::new();
    for (_, i, j) in candidates {
        if !t_used[i] && !s_used[j] {
            t_used[i] = true;
            s_used[j] = true;
            pairs.push((teacher[i], student[j]));
        }
    }
    pairs.sort_by(|x, y| x.0.start.0.total_cmp(&y.0.start.0));
    let left = |holds: &[Hold], used: &[bool]| {
        holds
            .iter()
            .zip(used)
            .filter(|(_, u)| !**u)
            .map(|(h, _)| *h)
            .collect::<Vec<Hold>>()
    };
    (pairs, left(teacher, &t_used), left(student, &s_used))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hold(a: f64, b: f64) -> Hold {
        Hold {
            start: Seconds(a),
            end: Seconds(b),
        }
    }

    /// A student at 80 % of the teacher's speed: student frame 100 + 1.25 t.
    fn slower_path() -> Vec<(usize, usize)> {
        (0..=100).map(|t| (100 + t * 5 / 4, t)).collect()
    }

    #[test]
    fn the_path_maps_teacher_time_to_session_time() {
        let path = slower_path();
        let at = |t: f64| {
            student_time_at(&path, Seconds(t), Hz(100.0), Hz(100.0))
                .unwrap()
                .0
        };
        assert!((at(0.4) - (100.0 + 50.0) / 100.0).abs() < 0.011);
        assert_eq!(at(-1.0), 1.0);
        assert!((at(5.0) - 2.25).abs() < 1e-9);
        // Where the path stays on a teacher frame, the middle of the student's frames.
        let flat = [(10, 0), (11, 1), (12, 1), (13, 1), (14, 2)];
        let t = student_time_at(&flat, Seconds(0.01), Hz(100.0), Hz(100.0)).unwrap();
        assert!((t.0 - 0.12).abs() < 1e-9);
        assert!(student_time_at(&[], Seconds(0.0), Hz(100.0), Hz(100.0)).is_none());
    }

    #[test]
    fn a_student_slower_throughout_is_slower_in_each_third() {
        let path = slower_path();
        let map = |t: Seconds| student_time_at(&path, t, Hz(100.0), Hz(100.0));
        let parts = tempo_parts(
            (Seconds(0.0), Seconds(1.0)),
            (Seconds(1.0), Seconds(2.25)),
            &map,
        )
        .unwrap();
        for p in [parts.jo, parts.ha, parts.kyu] {
            assert!((p + 20.0).abs() < 1.5, "{parts:?}");
        }
        assert!(
            tempo_parts(
                (Seconds(1.0), Seconds(1.0)),
                (Seconds(0.0), Seconds(1.0)),
                &map
            )
            .is_none()
        );
    }

    #[test]
    fn holds_pair_through_the_path_and_the_rest_are_skipped_or_added() {
        let path = slower_path();
        let map = |t: Seconds| student_time_at(&path, t, Hz(100.0), Hz(100.0));
        // Teacher holds at 0.2-0.3 and 0.6-0.7 s; the student holds the first
        // (mapped to 1.25-1.375 s) and one the teacher does not make.
        let teacher = [hold(0.2, 0.3), hold(0.6, 0.7)];
        let student = [hold(1.24, 1.40), hold(2.0, 2.2)];
        let (pairs, skipped, added) = pair_holds(&teacher, &student, &map);
        assert_eq!(pairs, vec![(teacher[0], student[0])]);
        assert_eq!(skipped, vec![teacher[1]]);
        assert_eq!(added, vec![student[1]]);
    }

    #[test]
    fn the_moving_share_leaves_out_the_holds() {
        let share = moving_share(
            &[hold(1.0, 1.5), hold(2.0, 2.5)],
            (Seconds(0.0), Seconds(4.0)),
        );
        assert_eq!(share, Some(0.75));
        assert_eq!(moving_share(&[], (Seconds(1.0), Seconds(1.0))), None);
    }
}
