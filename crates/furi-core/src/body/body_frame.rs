//! Body frames (METHOD.md eqs 3-20): the waist frame of every frame, the corrected
//! body frame from the standing pose, and the whole transform T_bwo(n).
//!
//! Device coordinates are the method's capture frame (y up, mm, see
//! [`crate::recording::UpAxis`]); body coordinates are the corrected body frame
//! (origin the waist centroid, x left, y up, z the front). The two are different
//! types so that one cannot be used for the other.

use super::waist_fill::{FilledWaistMarker, fill_hidden_waist_marker};
use crate::error::AnalysisError;
use crate::read::marker_set::{Role, RoleTrajectories};
use crate::units::{Frame, FrameSpan, Hz};
use glam::{Affine3A, Mat3, Mat3A, Vec3, Vec3A};
use rayon::prelude::*;
use std::sync::Arc;

/// A position in device coordinates (y up), millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DevicePos(pub Vec3);

/// A position in a corrected body frame, millimetres.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BodyPos(pub Vec3);

impl BodyPos {
    pub const MISSING: BodyPos = BodyPos(Vec3::NAN);

    pub(crate) fn is_present(self) -> bool {
        self.0.is_finite()
    }
}

/// The smallest waist-triangle side and height (mm) accepted as a real triangle: a
/// pelvis is some 200 mm wide, so anything this small is a marker swap or a collapse.
const MIN_WAIST_SIDE_MM: f32 = 20.0;
const MIN_WAIST_HEIGHT_MM: f32 = 5.0;

/// The waist frame of one frame: its axes in device coordinates and its origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaistFrame {
    /// Rows are e_wx, e_wy, e_wz (eq 8): device (already moved to o_g) to waist.
    pub rotation: Mat3,
    /// o_g (eq 7), device coordinates.
    pub origin: Vec3,
}

/// Why a frame has no waist frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaistProblem {
    Missing,
    Degenerate,
}

impl WaistFrame {
    /// Eqs 3-7 from the back (19), left (20) and right (21) waist markers.
    pub fn from_markers(back: Vec3, left: Vec3, right: Vec3) -> Result<WaistFrame, WaistProblem> {
        if !(back.is_finite() && left.is_finite() && right.is_finite()) {
            return Err(WaistProblem::Missing);
        }
        let across = left - right;
        let to_back = back - right;
        let normal = across.cross(to_back);
        let side = across.length();
        // Height of the triangle over the left-right side.
        let height = if side > 0.0 {
            normal.length() / side
        } else {
            0.0
        };
        if side < MIN_WAIST_SIDE_MM || height < MIN_WAIST_HEIGHT_MM {
            return Err(WaistProblem::Degenerate);
        }
        let ex = across / side;
        let ey = normal.normalize();
        let ez = ex.cross(ey);
        Ok(WaistFrame {
            rotation: Mat3::from_cols(ex, ey, ez).transpose(),
            origin: (back + left + right) / 3.0,
        })
    }
}

/// T_b (eqs 9-14): the constant rotation from the waist frame to the corrected body
/// frame, taken from the standing pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Correction {
    pub rotation: Mat3,
}

impl Correction {
    /// From the mean standing-pose waist markers. The left-right line is projected on
    /// the floor (eq 9); y is the vertical (eq 11); z the front (eq 12).
    pub(crate) fn from_standing(
        back: Vec3,
        left: Vec3,
        right: Vec3,
    ) -> Result<Correction, AnalysisError> {
        let waist = WaistFrame::from_markers(back, left, right).map_err(|p| {
            AnalysisError::StandingPose(match p {
                WaistProblem::Missing => {
                    "the waist markers are missing in the standing pose".into()
                }
                WaistProblem::Degenerate => {
                    "the waist triangle is degenerate in the standing pose (its three markers are nearly on one line or under 20 mm apart)".into()
                }
            })
        })?;
        let across = Vec3::new(left.x - right.x, 0.0, left.z - right.z);
        if across.length() < MIN_WAIST_SIDE_MM {
            return Err(AnalysisError::StandingPose(
                "the left-right waist line is nearly vertical; is the vertical axis right (--up)?"
                    .into(),
            ));
        }
        let bx = across.normalize();
        let by = Vec3::Y;
        let bz = bx.cross(by);
        // A waist frame whose y points down means the vertical axis is wrong or the
        // waist markers are swapped: the corrected frame would be upside down.
        if waist.rotation.row(1).dot(Vec3::Y) < 0.3 {
            return Err(AnalysisError::StandingPose(
                "the waist triangle does not face up in the standing pose (wrong --up, or left/right waist markers swapped?)"
                    .into(),
            ));
        }
        let body = Mat3::from_cols(bx, by, bz).transpose();
        // eq 13: T_b = [e_b rows] (e_w columns) = body * waist^T
        Ok(Correction {
            rotation: body * waist.rotation.transpose(),
        })
    }
}

/// The whole transform T_bwo(n) (eq 20) of one frame: device to body coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyTransform(pub Affine3A);

impl BodyTransform {
    pub fn new(correction: Correction, waist: WaistFrame) -> Self {
        let rotation = Mat3A::from(correction.rotation * waist.rotation);
        let translation = -(rotation * Vec3A::from(waist.origin));
        BodyTransform(Affine3A::from_mat3_translation(
            Mat3::from(rotation),
            Vec3::from(translation),
        ))
    }

    pub fn apply(&self, p: DevicePos) -> BodyPos {
        if p.0.is_finite() {
            BodyPos(self.0.transform_point3(p.0))
        } else {
            BodyPos::MISSING
        }
    }
}

/// A frame's transform as kept for every frame: 48 bytes where the SIMD affine takes
/// 64 (its columns padded to 16); exact both ways.
#[derive(Clone, Copy, Debug)]
struct StoredTransform {
    matrix: Mat3,
    translation: Vec3,
}

impl From<BodyTransform> for StoredTransform {
    fn from(t: BodyTransform) -> Self {
        StoredTransform {
            matrix: Mat3::from(t.0.matrix3),
            translation: Vec3::from(t.0.translation),
        }
    }
}

impl StoredTransform {
    fn load(self) -> BodyTransform {
        BodyTransform(Affine3A::from_mat3_translation(
            self.matrix,
            self.translation,
        ))
    }
}

/// Body motion of a whole recording: the transform of every frame (None where the
/// waist triangle is missing or degenerate) and the roles in posture coordinates.
#[derive(Clone, Debug)]
pub struct BodyMotion {
    pub rate: Hz,
    pub correction: Correction,
    /// Per frame, None where the waist triangle is missing or degenerate.
    transforms: Vec<Option<StoredTransform>>,
    /// Each role in the body frame of the same frame (posture coordinates).
    /// Shared with the angles, which are measured from it when asked for.
    pub posture: Arc<Vec<[BodyPos; Role::COUNT]>>,
    /// Frames without a usable waist frame, as spans, with the reason.
    pub waist_gaps: Vec<(FrameSpan, WaistProblem)>,
    /// The runs of those frames short enough (up to [`BRIDGED_GAP_S`]) that their
    /// posture is measured in a body frame interpolated across them.
    pub bridged: Vec<FrameSpan>,
    /// The waist markers hidden while the other two were seen, put back from them
    /// before the waist frames were taken.
    pub waist_filled: Vec<FilledWaistMarker>,
    /// Which roles have any sample in the recording.
    present: [bool; Role::COUNT],
    /// The device positions of [`ANCHORED_ROLES`], every frame: all the anchored
    /// criterion needs of the device coordinates (the other roles are not kept).
    anchored_device: Vec<[Vec3; ANCHORED_ROLES.len()]>,
}

/// The roles the anchored criterion follows: both hands and the head top carry most
/// of a furi.
pub const ANCHORED_ROLES: [Role; 3] = [Role::RHand, Role::LHand, Role::HeadTop];

impl BodyMotion {
    /// Builds the body motion; `standing` is the span of the standing pose.
    pub fn new(
        mut device: RoleTrajectories,
        standing: FrameSpan,
    ) -> Result<BodyMotion, AnalysisError> {
        let waist_filled = fill_hidden_waist_marker(&mut device);
        let correction = standing_correction(&device, standing)?;
        // Frames are independent: on every core.
        let mut transforms = Vec::new();
        let mut posture = Vec::new();
        device
            .points
            .par_iter()
            .map(|roles| match waist_of(roles) {
                Ok(w) => {
                    let t = BodyTransform::new(correction, w);
                    (
                        Some(StoredTransform::from(t)),
                        roles.map(|p| t.apply(DevicePos(p))),
                    )
                }
                Err(_) => (None, [BodyPos::MISSING; Role::COUNT]),
            })
            .unzip_into_vecs(&mut transforms, &mut posture);
        let waist_gaps = waist_gaps(&device, &transforms);
        let bridged = bridge_waist_gaps(&device, &transforms, &mut posture);
        if transforms.iter().all(Option::is_none) {
            return Err(AnalysisError::Waist(
                "is missing or degenerate in every frame".into(),
            ));
        }
        let present = Role::ALL.map(|role| device.has(role));
        let anchored_device = device
            .points
            .iter()
            .map(|roles| ANCHORED_ROLES.map(|role| roles[role.index()]))
            .collect();
        Ok(BodyMotion {
            rate: device.rate,
            correction,
            transforms,
            posture: Arc::new(posture),
            waist_gaps,
            bridged,
            waist_filled,
            present,
            anchored_device,
        })
    }

    /// The transform of one frame; None where it has no waist frame (or is past the end).
    pub(crate) fn transform(&self, frame: Frame) -> Option<BodyTransform> {
        self.transforms
            .get(frame.0)
            .copied()
            .flatten()
            .map(StoredTransform::load)
    }

    /// The transform of every frame, in order.
    pub(crate) fn transforms(&self) -> impl Iterator<Item = Option<BodyTransform>> + '_ {
        self.transforms.iter().map(|t| t.map(StoredTransform::load))
    }

    /// Whether the role has any sample at all.
    pub fn has(&self, role: Role) -> bool {
        self.present[role.index()]
    }

    pub fn frame_count(&self) -> usize {
        self.posture.len()
    }

    /// Anchored coordinates of [`ANCHORED_ROLES`]: every frame's positions through the
    /// transform of `anchor`. None when the anchor frame has no waist frame.
    pub fn anchored(
        &self,
        anchor: Frame,
        frames: FrameSpan,
    ) -> Option<Vec<[BodyPos; ANCHORED_ROLES.len()]>> {
        let t = self.transform(anchor)?;
        Some(
            self.anchored_device
                .get(frames.range())?
                .iter()
                .map(|roles| roles.map(|p| t.apply(DevicePos(p))))
                .collect(),
        )
    }
}

/// The waist frame of one frame's roles.
fn waist_of(roles: &[Vec3; Role::COUNT]) -> Result<WaistFrame, WaistProblem> {
    WaistFrame::from_markers(
        roles[Role::WaistBack.index()],
        roles[Role::WaistLeft.index()],
        roles[Role::WaistRight.index()],
    )
}

/// The longest run of frames without a waist frame whose posture is measured in a
/// body frame interpolated between the frames either side: the pelvis turns and
/// travels little in a second. Chosen before it was measured, not tuned.
pub const BRIDGED_GAP_S: f64 = 1.0;

/// The posture inside short runs of frames without a waist frame, in the body frame
/// interpolated between the frames either side (its rotation by slerp, the waist's
/// origin linearly): the limbs are seen there, only the waist is not. The transforms
/// stay missing (the body's own turning and travel there are not known); returns
/// the runs bridged.
fn bridge_waist_gaps(
    device: &RoleTrajectories,
    transforms: &[Option<StoredTransform>],
    posture: &mut [[BodyPos; Role::COUNT]],
) -> Vec<FrameSpan> {
    let longest = (BRIDGED_GAP_S * device.rate.0).round() as usize;
    let mut bridged = Vec::new();
    let missing = FrameSpan::runs_where(transforms.iter().map(Option::is_none));
    for (start, end) in missing.into_iter().map(|run| (run.start.0, run.end.0)) {
        if start == 0 || end == transforms.len() || end - start > longest {
            continue;
        }
        let (Some(before), Some(after)) = (transforms[start - 1], transforms[end]) else {
            continue;
        };
        let ((r0, o0), (r1, o1)) = (body_pose(before), body_pose(after));
        let steps = (end - start + 1) as f32;
        let frames = posture[start..end]
            .iter_mut()
            .zip(&device.points[start..end]);
        for (k, (posture, roles)) in frames.enumerate() {
            let s = (k + 1) as f32 / steps;
            let rotation = Mat3A::from_quat(r0.slerp(r1, s).normalize());
            let t = BodyTransform(Affine3A::from_mat3_translation(
                Mat3::from(rotation),
                Vec3::from(-(rotation * o0.lerp(o1, s))),
            ));
            *posture = roles.map(|p| t.apply(DevicePos(p)));
        }
        bridged.push(FrameSpan::new(Frame(start), Frame(end)));
    }
    bridged
}

/// A transform as the body's rotation and the waist origin in device coordinates.
fn body_pose(t: StoredTransform) -> (glam::Quat, Vec3A) {
    let t = t.load().0;
    let rotation = glam::Quat::from_mat3a(&t.matrix3);
    (rotation, -(t.matrix3.transpose() * t.translation))
}

/// The spans of frames without a transform, each with its reason.
fn waist_gaps(
    device: &RoleTrajectories,
    transforms: &[Option<StoredTransform>],
) -> Vec<(FrameSpan, WaistProblem)> {
    let mut gaps: Vec<(FrameSpan, WaistProblem)> = Vec::new();
    for (f, (roles, t)) in device.points.iter().zip(transforms).enumerate() {
        if t.is_some() {
            continue;
        }
        let Err(problem) = waist_of(roles) else {
            continue;
        };
        match gaps.last_mut() {
            Some((span, p)) if *p == problem && span.end.0 == f => span.end = Frame(f + 1),
            _ => gaps.push((FrameSpan::new(Frame(f), Frame(f + 1)), problem)),
        }
    }
    gaps
}

fn standing_correction(
    device: &RoleTrajectories,
    standing: FrameSpan,
) -> Result<Correction, AnalysisError> {
    let rate = device.rate;
    let span = || {
        format!(
            "{:.2}-{:.2} s",
            rate.time_of(standing.start).0,
            rate.time_of(standing.end).0
        )
    };
    // The caller keeps the span inside the recording; a shorter one is an error, not a panic.
    let frames = device.points.get(standing.range()).ok_or_else(|| {
        AnalysisError::StandingPose(format!(
            "the recording ({} frames) is shorter than the standing pose ({})",
            device.frame_count(),
            span()
        ))
    })?;
    let seen = |role: Role| {
        frames
            .iter()
            .map(|r| r[role.index()])
            .filter(|p| p.is_finite())
            .collect::<Vec<Vec3>>()
    };
    // Half the standing pose must be seen, or its mean is not the pose.
    let enough = |samples: &[Vec3]| samples.len() * 2 >= standing.len().0.max(1);
    let waist = [Role::WaistBack, Role::WaistLeft, Role::WaistRight].map(|role| (role, seen(role)));
    let hidden: Vec<String> = waist
        .iter()
        .filter(|(_, samples)| !enough(samples))
        .map(|(role, samples)| {
            let anywhere = device.points.iter().any(|r| r[role.index()].is_finite());
            if anywhere {
                format!(
                    "{} seen in {} of {} frames",
                    role.key(),
                    samples.len(),
                    frames.len()
                )
            } else {
                format!("{} missing in the whole recording", role.key())
            }
        })
        .collect();
    if !hidden.is_empty() {
        return Err(AnalysisError::StandingPose(format!(
            "the waist markers are not visible during the standing pose ({}: {}); the recording must start with the dancer standing still, waist visible (see --standing)",
            span(),
            hidden.join(", ")
        )));
    }
    let mean = |samples: &[Vec3]| samples.iter().sum::<Vec3>() / samples.len() as f32;
    let [(_, back), (_, left), (_, right)] = &waist;
    Correction::from_standing(mean(back), mean(left), mean(right))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_orthonormal_right_handed(m: Mat3) {
        let (x, y, z) = (m.row(0), m.row(1), m.row(2));
        for (a, b) in [(x, y), (y, z), (z, x)] {
            assert!(a.dot(b).abs() < 1e-5);
        }
        for v in [x, y, z] {
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
        assert!((x.cross(y) - z).length() < 1e-5, "right-handed");
    }

    #[test]
    fn waist_frame_is_orthonormal_right_handed_and_faces_front() {
        // Pelvis facing +z: left is +x, back marker behind.
        let back = Vec3::new(0.0, 1000.0, -80.0);
        let left = Vec3::new(120.0, 1000.0, 20.0);
        let right = Vec3::new(-120.0, 1000.0, 20.0);
        let w = WaistFrame::from_markers(back, left, right).unwrap();
        assert_orthonormal_right_handed(w.rotation);
        assert!((w.rotation.row(0) - Vec3::X).length() < 1e-5);
        assert!((w.rotation.row(1) - Vec3::Y).length() < 1e-5);
        assert!((w.rotation.row(2) - Vec3::Z).length() < 1e-5);
    }

    #[test]
    fn correction_levels_a_tilted_waist_frame() {
        // Markers placed so that the waist triangle tilts forward.
        let back = Vec3::new(0.0, 1050.0, -80.0);
        let left = Vec3::new(120.0, 990.0, 20.0);
        let right = Vec3::new(-120.0, 1000.0, 20.0);
        let c = Correction::from_standing(back, left, right).unwrap();
        let w = WaistFrame::from_markers(back, left, right).unwrap();
        let t = BodyTransform::new(c, w);
        assert_orthonormal_right_handed(Mat3::from(t.0.matrix3));
        // In the standing pose the body frame's y is the device vertical.
        let up = t.apply(DevicePos(w.origin + Vec3::Y * 100.0)).0;
        assert!((up - Vec3::new(0.0, 100.0, 0.0)).length() < 1e-3, "{up}");
        // And its origin the waist centroid.
        assert!(t.apply(DevicePos(w.origin)).0.length() < 1e-3);
    }

    #[test]
    fn degenerate_and_missing_waists_are_refused() {
        let p = Vec3::new(0.0, 1000.0, 0.0);
        assert_eq!(
            WaistFrame::from_markers(p, p + Vec3::X * 100.0, p - Vec3::X * 100.0),
            Err(WaistProblem::Degenerate)
        );
        assert_eq!(
            WaistFrame::from_markers(Vec3::NAN, p, p),
            Err(WaistProblem::Missing)
        );
    }

    /// A pelvis turning and travelling steadily after a still second, with a hand
    /// held still against it; the waist markers hidden in the frames `hidden`.
    fn turning_body(hidden: std::ops::Range<usize>) -> RoleTrajectories {
        turning_body_hiding(
            hidden,
            &[Role::WaistBack, Role::WaistLeft, Role::WaistRight],
        )
    }

    /// [`turning_body`] with only the waist markers `roles` hidden.
    fn turning_body_hiding(hidden: std::ops::Range<usize>, roles: &[Role]) -> RoleTrajectories {
        let rate = 100.0;
        let points = (0..400)
            .map(|f| {
                let t = (f.max(100) - 100) as f32 / rate;
                let turn = glam::Quat::from_rotation_y(0.6 * t);
                let origin = Vec3::new(300.0 * t, 1000.0, 100.0 * t);
                let at = |v: Vec3| origin + turn * v;
                let mut points = [Vec3::NAN; Role::COUNT];
                points[Role::WaistBack.index()] = at(Vec3::new(0.0, 0.0, -80.0));
                points[Role::WaistLeft.index()] = at(Vec3::new(120.0, 0.0, 20.0));
                points[Role::WaistRight.index()] = at(Vec3::new(-120.0, 0.0, 20.0));
                if hidden.contains(&f) {
                    for role in roles {
                        points[role.index()] = Vec3::NAN;
                    }
                }
                points[Role::RHand.index()] = at(Vec3::new(-300.0, 200.0, 250.0));
                points
            })
            .collect();
        RoleTrajectories {
            rate: Hz(rate as f64),
            points,
        }
    }

    #[test]
    fn a_short_waist_gap_is_bridged_by_an_interpolated_body_frame_and_a_long_one_is_not() {
        let standing = FrameSpan::new(Frame(0), Frame(50));
        let hand = |body: &BodyMotion, f: usize| body.posture[f][Role::RHand.index()].0;
        // Half a second hidden while the body turns and travels.
        let body = BodyMotion::new(turning_body(200..250), standing).unwrap();
        assert_eq!(body.bridged, vec![FrameSpan::new(Frame(200), Frame(250))]);
        assert!(
            body.transform(Frame(220)).is_none(),
            "the gap keeps no transform"
        );
        let seen = hand(&body, 199);
        for f in 200..250 {
            let bridged = hand(&body, f);
            // The hand is still against the pelvis: only the interpolation's error.
            assert!(
                (bridged - seen).length() < 5.0,
                "{f}: {bridged} against {seen}"
            );
        }
        // A second and a half is not bridged: no posture there.
        let body = BodyMotion::new(turning_body(200..350), standing).unwrap();
        assert!(body.bridged.is_empty());
        assert!(!hand(&body, 250).is_finite());
        // Nor is a gap that reaches the recording's end.
        let body = BodyMotion::new(turning_body(350..400), standing).unwrap();
        assert!(body.bridged.is_empty());
        assert!(!hand(&body, 380).is_finite());
    }

    #[test]
    fn one_waist_marker_hidden_however_long_leaves_a_measured_body_frame() {
        // Two seconds and a half, more than the bridge, the body turning 86 degrees.
        let standing = FrameSpan::new(Frame(0), Frame(50));
        let body =
            BodyMotion::new(turning_body_hiding(120..370, &[Role::WaistRight]), standing).unwrap();
        assert!(body.waist_gaps.is_empty() && body.bridged.is_empty());
        assert_eq!(body.waist_filled.len(), 1);
        let whole = BodyMotion::new(turning_body(0..0), standing).unwrap();
        for f in 120..370 {
            let (got, want) = (body.posture[f], whole.posture[f]);
            for role in [Role::RHand, Role::WaistRight] {
                let (g, w) = (got[role.index()].0, want[role.index()].0);
                assert!((g - w).length() < 0.5, "{f} {role:?}: {g} against {w}");
            }
            assert!(body.transform(Frame(f)).is_some());
        }
    }
}
