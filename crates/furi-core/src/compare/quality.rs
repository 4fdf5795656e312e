//! Data quality per furi and per angle: how much of each angle's samples inside the
//! furi were measured, filled from the rigid cluster, filled by the spline, or are
//! missing (from the session's gap notes), and the weights that make filled samples
//! count less in the score.
//!
//! A sample of an angle is as good as the worst of the markers it is made of (an
//! elevation or azimuth is measured in the waist's frame, so the waist markers count
//! too): missing if one is missing, else spline if one was spline-filled, else rigid
//! if one was filled from its cluster, else measured. In the score each sample
//! weighs [`WEIGHT_MEASURED`], [`WEIGHT_RIGID`] or [`WEIGHT_SPLINE`] (a missing one
//! is not compared): a rigid fill is exact while the cluster stays rigid, a spline
//! only guesses the path between the samples around the gap. A difference weighs as
//! the worse of the student's sample and the teacher's it is aligned with: a gap in
//! the teacher's file makes the comparison there as uncertain as one in the
//! student's.

use crate::body::angles::{AngleDef, AngleKind, AngleSeries};
use crate::compare::against_teacher::FramePath;
use crate::report::GapNote;
use crate::report::quality::AngleQuality;

pub const WEIGHT_MEASURED: f64 = 1.0;
pub const WEIGHT_RIGID: f64 = 0.8;
pub const WEIGHT_SPLINE: f64 = 0.4;
/// An angle whose samples inside a furi are filled more than this share is flagged.
pub const FLAG_FILLED_SHARE: f64 = 0.2;

/// What one sample is made of, best first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Sample {
    Measured,
    Rigid,
    Spline,
    Missing,
}

impl Sample {
    pub fn weight(self) -> f64 {
        match self {
            Sample::Measured => WEIGHT_MEASURED,
            Sample::Rigid => WEIGHT_RIGID,
            Sample::Spline => WEIGHT_SPLINE,
            Sample::Missing => 0.0,
        }
    }
}

/// Per session frame of `first..=last`, what each angle's sample is made of.
pub struct FuriSamples {
    first: usize,
    /// `kinds[angle][frame - first]`.
    kinds: Vec<Vec<Sample>>,
}

impl FuriSamples {
    /// From the gap notes; `role_labels` are the labels playing each role.
    pub fn new(
        defs: &[AngleDef],
        role_labels: &[Vec<String>],
        gaps: &[GapNote],
        (first, last): (usize, usize),
    ) -> FuriSamples {
        let frames = (last + 1).saturating_sub(first);
        let marker =
            |label: &str| marker_samples(gaps.iter().find(|g| g.marker == label), first, frames);
        let kinds = defs
            .iter()
            .map(|def| {
                let mut kind = vec![Sample::Measured; frames];
                for role in def.roles() {
                    for label in role_labels.get(role.index()).into_iter().flatten() {
                        for (k, m) in kind.iter_mut().zip(marker(label)) {
                            *k = (*k).max(m);
                        }
                    }
                }
                kind
            })
            .collect();
        FuriSamples { first, kinds }
    }

    /// What angle `angle`'s sample at session frame `frame` is made of.
    pub fn at(&self, angle: usize, frame: usize) -> Sample {
        frame
            .checked_sub(self.first)
            .and_then(|f| self.kinds.get(angle)?.get(f).copied())
            .unwrap_or(Sample::Measured)
    }

    /// The shares per angle, for the angles `series` measures at all.
    pub fn shares(&self, series: &AngleSeries) -> Vec<AngleQuality> {
        self.kinds
            .iter()
            .zip(&series.defs)
            .enumerate()
            .filter(|(a, _)| series.is_measured(*a))
            .map(|(_, (kinds, def))| {
                let n = kinds.len().max(1) as f64;
                let share = |s: Sample| kinds.iter().filter(|&&k| k == s).count() as f64 / n;
                let (rigid, spline) = (share(Sample::Rigid), share(Sample::Spline));
                AngleQuality {
                    name: def.name.to_string(),
                    measured_share: share(Sample::Measured),
                    rigid_share: rigid,
                    spline_share: spline,
                    missing_share: share(Sample::Missing),
                    mostly_filled: rigid + spline > FLAG_FILLED_SHARE,
                }
            })
            .collect()
    }
}

/// One marker's samples over `frames` frames from `first`: measured unless its notes
/// say otherwise.
fn marker_samples(note: Option<&GapNote>, first: usize, frames: usize) -> Vec<Sample> {
    let mut out = vec![Sample::Measured; frames];
    let Some(note) = note else {
        return out;
    };
    let mut mark = |spans: &[[usize; 2]], kind: Sample| {
        for &[a, b] in spans {
            let (a, b) = (
                a.max(first) - first,
                b.min(first + frames).saturating_sub(first),
            );
            for s in out.iter_mut().take(b).skip(a) {
                *s = kind;
            }
        }
    };
    // Whatever was missing is spline-filled unless the cluster filled it or it is
    // still missing.
    mark(&note.gaps, Sample::Spline);
    mark(&note.rigid, Sample::Rigid);
    mark(&note.unfilled, Sample::Missing);
    out
}

/// The RMS (degrees) over the joint angles and twists along the path with every
/// sample weighted by what it and the teacher's sample it is aligned with are made
/// of (the worse of the two): per angle `sqrt(sum w d^2 / sum w)`, then
/// the RMS over the angles as [`crate::compare::against_teacher::joint_rms`]. None when
/// no sample along the path was filled: then that RMS is the score's, to the bit.
pub fn weighted_joint_rms(
    student: &AngleSeries,
    teacher: &AngleSeries,
    path: &FramePath,
    samples: &FuriSamples,
    teacher_samples: &FuriSamples,
) -> Option<f64> {
    let mut per_angle = Vec::new();
    let mut any_filled = false;
    for (a, def) in student.defs.iter().enumerate() {
        if def.kind != AngleKind::Between {
            continue;
        }
        let (mut sum, mut weight) = (0.0, 0.0);
        for &(s, t) in path {
            let (Some(x), Some(y)) = (student.get(s, a), teacher.get(t, a)) else {
                continue;
            };
            // A difference is as good as the worse of its two samples.
            let w = samples.at(a, s).max(teacher_samples.at(a, t)).weight();
            any_filled |= w < WEIGHT_MEASURED;
            let d = f64::from(def.kind.difference(x, y));
            sum += w * d * d;
            weight += w;
        }
        if weight > 0.0 {
            per_angle.push(sum / weight);
        }
    }
    (any_filled && !per_angle.is_empty())
        .then(|| (per_angle.iter().sum::<f64>() / per_angle.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn note(
        marker: &str,
        gaps: Vec<[usize; 2]>,
        rigid: Vec<[usize; 2]>,
        unfilled: Vec<[usize; 2]>,
    ) -> GapNote {
        GapNote {
            marker: marker.into(),
            filled: 0,
            unfilled_frames: 0,
            method: String::new(),
            gaps,
            unfilled,
            rigid,
        }
    }

    #[test]
    fn a_marker_s_samples_are_told_apart_by_its_notes() {
        let n = note(
            "7",
            vec![[10, 20], [30, 40]],
            vec![[10, 15]],
            vec![[35, 40]],
        );
        let s = marker_samples(Some(&n), 5, 40);
        assert_eq!(s[4], Sample::Measured);
        assert_eq!(s[5], Sample::Rigid);
        assert_eq!(s[10], Sample::Spline);
        assert_eq!(s[25], Sample::Spline);
        assert_eq!(s[30], Sample::Missing);
        assert_eq!(s[35], Sample::Measured);
        assert!(
            marker_samples(None, 0, 3)
                .iter()
                .all(|&k| k == Sample::Measured)
        );
    }

    #[test]
    fn a_gap_in_the_teachers_file_weighs_as_one_in_the_students() {
        use crate::body::angles::tests::hand_built;
        use crate::body::body_frame::BodyPos;
        use crate::read::marker_set::Role;
        // The student's right elbow bent 90 degrees throughout; the teacher's straight
        // for the first 10 frames, then bent: 90 degrees apart, then none.
        let bent = hand_built();
        let mut straight = bent;
        straight[Role::RHand.index()] = BodyPos(glam::Vec3::new(-180.0, -130.0, 0.0));
        let student = AngleSeries::compute(&[bent; 20]);
        let teacher_frames: Vec<_> = (0..20)
            .map(|i| if i < 10 { straight } else { bent })
            .collect();
        let teacher = AngleSeries::compute(&teacher_frames);
        let path: Vec<(usize, usize)> = (0..20).map(|i| (i, i)).collect();
        let defs = crate::body::angles::all();
        let mut labels = vec![Vec::new(); Role::COUNT];
        labels[Role::RHand.index()] = vec!["hand".to_string()];
        let filled = [note("hand", vec![[0, 10]], vec![], vec![])];
        let none = FuriSamples::new(&defs, &labels, &[], (0, 19));
        let gappy = FuriSamples::new(&defs, &labels, &filled, (0, 19));
        assert_eq!(
            weighted_joint_rms(&student, &teacher, &path, &none, &none),
            None
        );
        let by_teacher = weighted_joint_rms(&student, &teacher, &path, &none, &gappy).unwrap();
        let by_student = weighted_joint_rms(&student, &teacher, &path, &gappy, &none).unwrap();
        let both = weighted_joint_rms(&student, &teacher, &path, &gappy, &gappy).unwrap();
        assert_eq!(by_teacher, by_student);
        assert_eq!(by_teacher, both, "the worse of the two, not their product");
        // Every angle made with the hand weighs 0.4 over the filled half.
        let mut mean_squares = Vec::new();
        for (a, def) in defs.iter().enumerate() {
            if def.kind != AngleKind::Between {
                continue;
            }
            let with_hand = def.roles().contains(&Role::RHand);
            let (mut sum, mut weight) = (0.0, 0.0);
            for i in 0..20 {
                let (Some(x), Some(y)) = (student.get(i, a), teacher.get(i, a)) else {
                    continue;
                };
                let w = if with_hand && i < 10 { 0.4 } else { 1.0 };
                let d = f64::from(def.kind.difference(x, y));
                sum += w * d * d;
                weight += w;
            }
            if weight > 0.0 {
                mean_squares.push(sum / weight);
            }
        }
        let expected = (mean_squares.iter().sum::<f64>() / mean_squares.len() as f64).sqrt();
        assert!(
            (by_teacher - expected).abs() < 1e-9,
            "{by_teacher} {expected}"
        );
        let unweighted = {
            let elbow = defs.iter().position(|d| d.name == "r_elbow").unwrap();
            let d = f64::from(student.get(0, elbow).unwrap() - teacher.get(0, elbow).unwrap());
            assert!((d.abs() - 90.0).abs() < 0.01, "{d}");
            d
        };
        assert!(by_teacher < unweighted.abs());
    }

    #[test]
    fn an_angle_is_as_good_as_its_worst_marker_and_its_shares_add_up() {
        let defs = crate::body::angles::all();
        let elbow = defs.iter().position(|d| d.name == "r_elbow").unwrap();
        let roles = defs[elbow].roles();
        let mut labels = vec![Vec::new(); crate::read::marker_set::Role::COUNT];
        for (k, r) in roles.iter().enumerate() {
            labels[r.index()] = vec![format!("m{k}")];
        }
        let gaps = [
            note("m0", vec![[0, 10]], vec![[0, 10]], vec![]),
            note("m1", vec![[5, 15]], vec![], vec![]),
        ];
        let samples = FuriSamples::new(&defs, &labels, &gaps, (0, 39));
        assert_eq!(samples.at(elbow, 2), Sample::Rigid);
        assert_eq!(samples.at(elbow, 7), Sample::Spline);
        assert_eq!(samples.at(elbow, 20), Sample::Measured);
    }
}
