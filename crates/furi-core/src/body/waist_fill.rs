//! A waist marker hidden while the other two are seen, put back from them.
//!
//! The waist triangle (markers 19, 20, 21) fixes the body frame, and the method's
//! marker set has no fourth pelvis marker: the rigid-cluster fill of
//! [`crate::read::gaps`] (three others of the cluster seen) cannot put one back, and a
//! gap longer than the spline's leaves its frames without a body frame (bridged by
//! interpolating the whole frame up to [`super::body_frame::BRIDGED_GAP_S`], lost
//! beyond it). Two seen markers fix the pelvis but for its rotation about the line
//! through them: the hidden marker is placed where it sits in a frame of that line and
//! the vertical, its place there interpolated between the frames either side of the
//! gap where all three were seen. The pelvis's turning and travel are then measured
//! however long the gap, and only its tilt about that line is interpolated; a take
//! played slower does not lose a body frame it had at its own tempo. Written here, not
//! in the file-level gap filling, because it needs the method's roles in device
//! coordinates (y up).

use crate::read::gaps::{Triad, frame_runs};
use crate::read::marker_set::{Role, RoleTrajectories};
use crate::units::FrameSpan;
use glam::Vec3;

/// The waist roles, in the order of the triangle (back, left, right).
const WAIST: [Role; 3] = [Role::WaistBack, Role::WaistLeft, Role::WaistRight];

/// A line through the two seen markers closer to the vertical than this (cosine of
/// the angle between them) fixes no frame with it: the rotation about the line would
/// be the body's turning, which is measured, not interpolated.
const MAX_LINE_VERTICAL_COS: f32 = 0.9;

/// One waist marker's gap put back from the other two.
#[derive(Clone, Debug, PartialEq)]
pub struct FilledWaistMarker {
    pub role: Role,
    /// The frames it was hidden in;
    pub span: FrameSpan,
    /// the runs of them filled (not those with a second waist marker hidden, or the
    /// two seen on a line too near the vertical).
    pub filled: Vec<FrameSpan>,
}

impl FilledWaistMarker {
    /// How many frames were filled.
    pub fn frames(&self) -> usize {
        self.filled.iter().map(|s| s.len().0).sum()
    }
}

/// The frame of the line through two seen markers and the vertical (the rigid
/// cluster's frame on them and a point above the first): x along the line, y the
/// vertical's part across it. None for a line closer to the vertical than
/// [`MAX_LINE_VERTICAL_COS`].
fn line_frame(a: Vec3, b: Vec3) -> Option<Triad> {
    let along = (b - a).try_normalize()?;
    if along.y.abs() > MAX_LINE_VERTICAL_COS {
        return None;
    }
    Triad::new(a, b, a + Vec3::Y)
}

/// Puts back every waist marker hidden while the other two are seen, between frames
/// either side where all three were; returns what was filled. Only originally seen
/// samples are used, so the order of the markers does not matter.
pub(crate) fn fill_hidden_waist_marker(device: &mut RoleTrajectories) -> Vec<FilledWaistMarker> {
    let hidden = |roles: &[Vec3; Role::COUNT]| WAIST.iter().any(|w| !roles[w.index()].is_finite());
    if !device.points.iter().any(hidden) {
        // Nothing to fill: no copy of the waist's samples either.
        return Vec::new();
    }
    let seen: Vec<[Vec3; 3]> = device
        .points
        .iter()
        .map(|roles| WAIST.map(|role| roles[role.index()]))
        .collect();
    let mut filled = Vec::new();
    for (k, role) in WAIST.into_iter().enumerate() {
        let hidden = FrameSpan::runs_where(seen.iter().map(|w| !w[k].is_finite()));
        for span in hidden {
            let mut frames = Vec::new();
            fill_gap(&seen, k, span, |f, p| {
                device.points[f][role.index()] = p;
                frames.push(f);
            });
            if !frames.is_empty() {
                filled.push(FilledWaistMarker {
                    role,
                    span,
                    filled: frame_runs(frames.into_iter()),
                });
            }
        }
    }
    filled
}

/// Fills marker `k` of the waist over `span` (a maximal run where it is hidden) by
/// `put`, frame by frame. A gap at the take's start or end is not extrapolated.
fn fill_gap(seen: &[[Vec3; 3]], k: usize, span: FrameSpan, mut put: impl FnMut(usize, Vec3)) {
    let (start, end) = (span.start.0, span.end.0);
    if start == 0 || end >= seen.len() {
        return;
    }
    let (a, b) = ((k + 1) % 3, (k + 2) % 3);
    let line = |f: usize| line_frame(seen[f][a], seen[f][b]);
    let (before, after) = (start - 1, end);
    let (Some(first), Some(last)) = (line(before), line(after)) else {
        return;
    };
    let (from, to) = (
        first.to_local(seen[before][k].as_dvec3()),
        last.to_local(seen[after][k].as_dvec3()),
    );
    let steps = (after - before) as f64;
    for f in start..end {
        if let Some(here) = line(f) {
            let s = (f - before) as f64 / steps;
            put(f, here.to_global(from.lerp(to, s)).as_vec3());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{Frame, Hz};
    use glam::Quat;

    /// A pelvis turning about the vertical at 0.6 rad/s, travelling, and tilting
    /// forwards by `tilt` rad/s, 100 Hz; `role` hidden in the frames `hidden`. With
    /// the true positions of every frame.
    fn pelvis(
        tilt: f32,
        role: Role,
        hidden: std::ops::Range<usize>,
    ) -> (RoleTrajectories, RoleTrajectories) {
        let points: Vec<[Vec3; Role::COUNT]> = (0..400)
            .map(|f| {
                let t = f as f32 / 100.0;
                let turn = Quat::from_rotation_y(0.6 * t) * Quat::from_rotation_x(tilt * t);
                let origin = Vec3::new(300.0 * t, 1000.0, 100.0 * t);
                let at = |v: Vec3| origin + turn * v;
                let mut roles = [Vec3::NAN; Role::COUNT];
                roles[Role::WaistBack.index()] = at(Vec3::new(0.0, 0.0, -80.0));
                roles[Role::WaistLeft.index()] = at(Vec3::new(120.0, 0.0, 20.0));
                roles[Role::WaistRight.index()] = at(Vec3::new(-120.0, 0.0, 20.0));
                roles
            })
            .collect();
        let truth = RoleTrajectories {
            rate: Hz(100.0),
            points: points.clone(),
        };
        let mut seen = RoleTrajectories {
            rate: Hz(100.0),
            points,
        };
        for f in hidden {
            seen.points[f][role.index()] = Vec3::NAN;
        }
        (seen, truth)
    }

    #[test]
    fn a_marker_hidden_while_the_pelvis_turns_and_travels_is_put_back_exactly() {
        // Two seconds hidden, more than the body frame's bridge, turning 69 degrees.
        let (mut seen, truth) = pelvis(0.0, Role::WaistRight, 100..300);
        let filled = fill_hidden_waist_marker(&mut seen);
        assert_eq!(
            filled,
            vec![FilledWaistMarker {
                role: Role::WaistRight,
                span: FrameSpan::new(Frame(100), Frame(300)),
                filled: vec![FrameSpan::new(Frame(100), Frame(300))],
            }]
        );
        for f in 100..300 {
            let (got, want) = (
                seen.at(Frame(f), Role::WaistRight),
                truth.at(Frame(f), Role::WaistRight),
            );
            assert!((got - want).length() < 0.1, "{f}: {got} against {want}");
        }
    }

    #[test]
    fn only_the_tilt_about_the_seen_markers_line_is_interpolated() {
        // Tilting forwards at 0.1 rad/s, back marker hidden: the left-right line is
        // the tilt's axis, so the back marker's place is the interpolation's, which
        // for a steady tilt is off only by the chord of the arc (a few mm).
        let (mut seen, truth) = pelvis(0.1, Role::WaistBack, 100..300);
        fill_hidden_waist_marker(&mut seen);
        let worst = (100..300)
            .map(|f| {
                (seen.at(Frame(f), Role::WaistBack) - truth.at(Frame(f), Role::WaistBack)).length()
            })
            .fold(0.0f32, f32::max);
        assert!(worst > 0.0 && worst < 3.0, "{worst}");
    }

    #[test]
    fn a_gap_at_an_end_or_with_a_second_marker_hidden_is_not_filled_there() {
        let (mut seen, _) = pelvis(0.0, Role::WaistLeft, 350..400);
        assert!(fill_hidden_waist_marker(&mut seen).is_empty());
        assert!(!seen.at(Frame(380), Role::WaistLeft).is_finite());
        let (mut seen, _) = pelvis(0.0, Role::WaistLeft, 100..200);
        for f in 140..160 {
            seen.points[f][Role::WaistBack.index()] = Vec3::NAN;
        }
        let filled = fill_hidden_waist_marker(&mut seen);
        assert_eq!(filled.len(), 1);
        assert_eq!(filled[0].frames(), 80);
        assert!(!seen.at(Frame(150), Role::WaistLeft).is_finite());
        assert!(seen.at(Frame(120), Role::WaistLeft).is_finite());
        // The back marker's own gap has the left one hidden at both its edges.
        assert!(!seen.at(Frame(150), Role::WaistBack).is_finite());
    }
}
