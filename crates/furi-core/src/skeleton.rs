//! The stick figure: the body at one point of a furi as bones between markers, seen
//! from the front or the side, for the student and the teacher at the aligned points
//! of the warping path. The TUI's braille figure and the report page's SVG strip
//! draw the same bones from the same poses.

use crate::body::body_frame::BodyPos;
use crate::read::marker_set::Role;
use crate::read::prepare::PreparedRecording;
use crate::report::{FuriResult, ReferenceInfo, Report};
use crate::story::Story;
use glam::Vec3;
use std::borrow::Borrow;

/// The body at one point of a furi, corrected body frame (mm, x left, y up, z front).
pub type Pose = [BodyPos; Role::COUNT];

/// Student and teacher poses at each trace point of one furi.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FuriFigure {
    pub student: Vec<Pose>,
    pub teacher: Vec<Pose>,
}

/// The poses of every furi of a session (None for an absent furi).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SessionFigures {
    pub furi: Vec<Option<FuriFigure>>,
}

/// A point of the figure: a role, or the mean of a few (the head, the pelvis).
#[derive(Clone, Copy, Debug)]
pub enum Joint {
    At(Role),
    Head,
    Pelvis,
}

use Joint::{At, Head, Pelvis};

/// The bones drawn, as pairs of joints.
pub const BONES: &[(Joint, Joint)] = &[
    (At(Role::HeadLeft), At(Role::HeadRight)),
    (At(Role::HeadRight), At(Role::HeadTop)),
    (At(Role::HeadTop), At(Role::HeadLeft)),
    (At(Role::Chest), Head),
    (Pelvis, At(Role::Chest)),
    (At(Role::Chest), At(Role::RShoulder)),
    (At(Role::RShoulder), At(Role::RElbow)),
    (At(Role::RElbow), At(Role::RHand)),
    (At(Role::Chest), At(Role::LShoulder)),
    (At(Role::LShoulder), At(Role::LElbow)),
    (At(Role::LElbow), At(Role::LHand)),
    (At(Role::RHand), At(Role::Fan)),
    (At(Role::WaistLeft), At(Role::WaistRight)),
    (At(Role::WaistBack), At(Role::WaistLeft)),
    (At(Role::WaistBack), At(Role::WaistRight)),
    (At(Role::WaistRight), At(Role::RKnee)),
    (At(Role::RKnee), At(Role::RFoot)),
    (At(Role::WaistLeft), At(Role::LKnee)),
    (At(Role::LKnee), At(Role::LFoot)),
];

/// Where a joint is in a pose; None when its markers are missing.
pub fn position(pose: &Pose, joint: Joint) -> Option<Vec3> {
    let mean = |roles: &[Role]| -> Option<Vec3> {
        let ps: Vec<Vec3> = roles
            .iter()
            .map(|r| pose[r.index()])
            .filter(|p| p.is_present())
            .map(|p| p.0)
            .collect();
        (!ps.is_empty()).then(|| ps.iter().sum::<Vec3>() / ps.len() as f32)
    };
    match joint {
        At(role) => Some(pose[role.index()])
            .filter(|p| p.is_present())
            .map(|p| p.0),
        Head => mean(&[Role::HeadLeft, Role::HeadRight, Role::HeadTop]),
        Pelvis => mean(&[Role::WaistBack, Role::WaistLeft, Role::WaistRight]),
    }
}

/// Front view: seen from the front, the dancer's left (+x) on the right. Side view:
/// seen from the dancer's right, the front (+z) on the right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    Front,
    Side,
}

impl View {
    pub const BOTH: [View; 2] = [View::Front, View::Side];

    pub fn name(self) -> &'static str {
        match self {
            View::Front => "front",
            View::Side => "side",
        }
    }

    /// The view's horizontal and vertical coordinate (mm, up positive).
    pub fn project(self, p: Vec3) -> (f64, f64) {
        match self {
            View::Front => (f64::from(p.x), f64::from(p.y)),
            View::Side => (f64::from(p.z), f64::from(p.y)),
        }
    }
}

/// The bones of a pose that can be drawn, projected: ((x1, y1), (x2, y2)) in mm.
pub fn segments(pose: &Pose, view: View) -> impl Iterator<Item = ((f64, f64), (f64, f64))> + '_ {
    BONES.iter().filter_map(move |(a, b)| {
        let (p, q) = (position(pose, *a)?, position(pose, *b)?);
        Some((view.project(p), view.project(q)))
    })
}

/// The smallest box (mm, lower and upper corner) that holds every marker of the
/// given poses in a view; None when no marker is present.
pub fn extent<'a>(
    poses: impl IntoIterator<Item = &'a Pose>,
    view: View,
) -> Option<((f64, f64), (f64, f64))> {
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for pose in poses {
        for p in pose.iter().filter(|p| p.is_present()) {
            let (x, y) = view.project(p.0);
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
    }
    (lo.0.is_finite() && hi.0.is_finite()).then_some((lo, hi))
}

impl FuriFigure {
    /// The extent of every pose of the furi, student and teacher: a figure drawn in it
    /// does not jump while moving along the furi.
    pub fn extent(&self, view: View) -> Option<((f64, f64), (f64, f64))> {
        extent(self.student.iter().chain(&self.teacher), view)
    }
}

/// The pose of a recording at a frame; all markers missing past its end.
pub(crate) fn pose_at(p: &PreparedRecording, frame: usize) -> Pose {
    p.body
        .posture
        .get(frame)
        .copied()
        .unwrap_or([BodyPos::MISSING; Role::COUNT])
}

/// The student's and the teacher's poses at every aligned point of a found furi
/// (`aligned_frames`: session frame, teacher file frame).
pub(crate) fn furi_figure(
    furi: &FuriResult,
    session: &PreparedRecording,
    teacher: &PreparedRecording,
) -> FuriFigure {
    FuriFigure {
        student: furi
            .aligned_frames
            .iter()
            .map(|[s, _]| pose_at(session, *s))
            .collect(),
        teacher: furi
            .aligned_frames
            .iter()
            .map(|[_, t]| pose_at(teacher, *t))
            .collect(),
    }
}

/// The poses of every furi of a report: the session's at the student frames, and the
/// teacher's recording of each furi, which `teacher` gives for the report's
/// reference of that furi (None: no figure for it).
pub fn session_figures<T: Borrow<PreparedRecording>, E>(
    report: &Report,
    session: &PreparedRecording,
    mut teacher: impl FnMut(&ReferenceInfo) -> Result<Option<T>, E>,
) -> Result<SessionFigures, E> {
    let mut furi = Vec::with_capacity(report.furi.len());
    for (i, f) in report.furi.iter().enumerate() {
        let reference = report
            .reference_of(i)
            .filter(|_| f.present && !f.aligned_frames.is_empty());
        let figure = match reference {
            Some(r) => teacher(r)?.map(|t| furi_figure(f, session, t.borrow())),
            None => None,
        };
        furi.push(figure);
    }
    Ok(SessionFigures { furi })
}

/// [`session_figures`] with the teacher's recordings of a story in memory.
pub fn story_figures(
    report: &Report,
    session: &PreparedRecording,
    story: &Story,
) -> SessionFigures {
    let found = session_figures(report, session, |r| {
        let reference = story.references.iter().find(|s| s.name == r.name);
        Ok::<_, std::convert::Infallible>(reference.map(|s| &s.prepared))
    });
    match found {
        Ok(figures) => figures,
        Err(never) => match never {},
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose_with(role: Role, p: Vec3) -> Pose {
        let mut pose = [BodyPos::MISSING; Role::COUNT];
        pose[role.index()] = BodyPos(p);
        pose
    }

    #[test]
    fn views_put_the_dancers_left_and_front_on_the_right() {
        let p = Vec3::new(100.0, 1500.0, -50.0);
        assert_eq!(View::Front.project(p), (100.0, 1500.0));
        assert_eq!(View::Side.project(p), (-50.0, 1500.0));
    }

    #[test]
    fn a_bone_is_drawn_only_where_both_ends_are_seen() {
        let mut pose = pose_with(Role::RElbow, Vec3::new(-200.0, 1200.0, 0.0));
        assert_eq!(segments(&pose, View::Front).count(), 0);
        pose[Role::RHand.index()] = BodyPos(Vec3::new(-250.0, 1000.0, 100.0));
        let bones: Vec<_> = segments(&pose, View::Side).collect();
        assert_eq!(bones, [((0.0, 1200.0), (100.0, 1000.0))]);
    }

    #[test]
    fn the_extent_holds_every_present_marker() {
        let a = pose_with(Role::HeadTop, Vec3::new(10.0, 1600.0, 5.0));
        let b = pose_with(Role::RFoot, Vec3::new(-120.0, 0.0, 80.0));
        assert_eq!(
            extent([&a, &b], View::Front),
            Some(((-120.0, 0.0), (10.0, 1600.0)))
        );
        assert_eq!(
            extent([&a, &b], View::Side),
            Some(((5.0, 0.0), (80.0, 1600.0)))
        );
        let none = [BodyPos::MISSING; Role::COUNT];
        assert_eq!(extent([&none], View::Front), None);
    }
}
