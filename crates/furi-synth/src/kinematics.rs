//! Forward kinematics: from a pose to the 32 marker positions.
//!
//! The skeleton is a pelvis root, a two-joint spine (lumbar and thoracic, each taking
//! half of the trunk's bend), a neck joint carrying the head, shoulder-elbow-wrist
//! arms, and hip-knee-ankle legs. The legs are solved backwards from the feet (which
//! stand on the floor where the pose puts them): the pelvis height follows from the
//! koshi, and each knee from the two-link triangle, turned about the hip-ankle line.
//!
//! Device frame: y up, x and z on the floor, right-handed, millimetres. At heading 0
//! the dancer faces +z with the left side towards +x.

use super::body::{Body, MARKERS, Placement, marker};
use super::pose::{Dof, Pose};
use glam::{DMat3, DVec3};

/// How much each foot's toes turn in (nihon buyo's closed feet).
const TOE_IN_DEG: f64 = 8.0;
/// Width of the smooth minimum that sets the pelvis on the lower of the two legs.
const SOFTMIN_MM: f64 = 8.0;

fn rx(deg: f64) -> DMat3 {
    DMat3::from_rotation_x(deg.to_radians())
}
fn ry(deg: f64) -> DMat3 {
    DMat3::from_rotation_y(deg.to_radians())
}
fn rz(deg: f64) -> DMat3 {
    DMat3::from_rotation_z(deg.to_radians())
}

/// The left-right mirror (x to -x) of a body-local rotation: M R M.
fn mirror_rotation(r: DMat3) -> DMat3 {
    let m = DMat3::from_diagonal(DVec3::new(-1.0, 1.0, 1.0));
    m * r * m
}

fn mirror(p: DVec3) -> DVec3 {
    DVec3::new(-p.x, p.y, p.z)
}

/// A smooth minimum: equals min(a, b) when they are far apart, without a kink.
fn softmin(a: f64, b: f64, width: f64) -> f64 {
    let lo = a.min(b);
    lo - width * (1.0 + (-(a - b).abs() / width).exp()).ln()
}

/// Writes marker positions: a nominal point plus the marker's placement offset
/// turned with its segment.
struct Markers<'a> {
    placement: &'a Placement,
    out: [DVec3; MARKERS],
}

impl Markers<'_> {
    fn put(&mut self, number: usize, point: DVec3, segment: DMat3) {
        let i = marker(number);
        self.out[i] = point + segment * self.placement.offsets[i];
    }
}

/// The positions of the 32 markers (device frame, mm) for a pose in stage coordinates.
pub fn markers(body: &Body, placement: &Placement, pose: &Pose) -> [DVec3; MARKERS] {
    let h = body.height;
    let mut m = Markers {
        placement,
        out: [DVec3::ZERO; MARKERS],
    };
    let heading = ry(pose[Dof::Yaw]);
    let pelvis_rot = heading * rx(pose[Dof::PelvisPitch]) * rz(pose[Dof::PelvisRoll]);
    let root = DVec3::new(pose[Dof::RootX], 0.0, pose[Dof::RootZ]);

    // Feet where the pose puts them; the pelvis as high as the koshi allows.
    let feet = [Side::Left, Side::Right].map(|side| {
        let s = side.sign();
        let (fx, fz, lift) = side.foot(pose);
        let ankle =
            root + heading * DVec3::new(s * fx, 0.0, fz) + DVec3::Y * (body.ankle_height + lift);
        let hip_offset = pelvis_rot * DVec3::new(s * body.hip_half, 0.0, 0.0);
        (ankle, hip_offset)
    });
    let reach = body.leg_reach(pose[Dof::Koshi]);
    let height_for = |(ankle, hip_offset): (DVec3, DVec3)| {
        let d = root + hip_offset - ankle;
        let horizontal = DVec3::new(d.x, 0.0, d.z).length();
        ankle.y - hip_offset.y + (reach * reach - horizontal * horizontal).max(0.0).sqrt()
    };
    let pelvis_y = softmin(height_for(feet[0]), height_for(feet[1]), SOFTMIN_MM);
    let pelvis = DVec3::new(root.x, pelvis_y, root.z);

    // Waist: sacrum and the two front waist markers (ASIS), after Bell et al.
    let pw = body.pelvis_width;
    m.put(
        19,
        pelvis + pelvis_rot * DVec3::new(0.0, 0.26 * pw, -0.48 * pw),
        pelvis_rot,
    );
    m.put(
        20,
        pelvis + pelvis_rot * DVec3::new(0.5 * pw, 0.30 * pw, 0.22 * pw),
        pelvis_rot,
    );
    m.put(
        21,
        pelvis + pelvis_rot * DVec3::new(-0.5 * pw, 0.30 * pw, 0.22 * pw),
        pelvis_rot,
    );

    for (side, (ankle, hip_offset)) in [Side::Left, Side::Right].into_iter().zip(feet) {
        leg(
            &mut m,
            body,
            pose,
            side,
            pelvis + hip_offset,
            ankle,
            heading,
        );
    }

    // Trunk: the bend is shared by the lumbar and the thoracic joint.
    let half = ry(0.5 * pose[Dof::SpineTwist])
        * rz(-0.5 * pose[Dof::SpineSide])
        * rx(0.5 * pose[Dof::SpineFlex]);
    let lumbar = pelvis + pelvis_rot * DVec3::new(0.0, body.lumbar, -0.02 * h);
    let lumbar_rot = pelvis_rot * half;
    m.put(
        7,
        lumbar + lumbar_rot * DVec3::new(0.0, 0.10 * h, -0.05 * h),
        lumbar_rot,
    );
    let thorax = lumbar + lumbar_rot * DVec3::new(0.0, body.thoracic, -0.01 * h);
    let thorax_rot = lumbar_rot * half;
    let at_thorax = |p: DVec3| thorax + thorax_rot * p;
    m.put(
        6,
        at_thorax(DVec3::new(0.0, 0.09 * h, -0.015 * h)),
        thorax_rot,
    );
    m.put(
        18,
        at_thorax(DVec3::new(0.0, 0.065 * h, 0.075 * h)),
        thorax_rot,
    );
    m.put(
        16,
        at_thorax(DVec3::new(0.065 * h, 0.025 * h, -0.035 * h)),
        thorax_rot,
    );
    m.put(
        17,
        at_thorax(DVec3::new(-0.065 * h, 0.025 * h, -0.035 * h)),
        thorax_rot,
    );

    // Head on the neck joint.
    let neck = at_thorax(DVec3::new(0.0, body.neck, 0.0));
    let head_rot =
        thorax_rot * ry(pose[Dof::HeadYaw]) * rx(pose[Dof::HeadPitch]) * rz(-pose[Dof::HeadRoll]);
    let at_head = |p: DVec3| neck + head_rot * p;
    m.put(1, at_head(DVec3::new(0.0, 0.085 * h, 0.065 * h)), head_rot);
    m.put(
        2,
        at_head(DVec3::new(0.048 * h, 0.08 * h, 0.03 * h)),
        head_rot,
    );
    m.put(
        3,
        at_head(DVec3::new(-0.048 * h, 0.08 * h, 0.03 * h)),
        head_rot,
    );
    m.put(4, at_head(DVec3::new(0.0, 0.13 * h, -0.005 * h)), head_rot);
    m.put(5, at_head(DVec3::new(0.0, 0.07 * h, -0.058 * h)), head_rot);

    for side in [Side::Left, Side::Right] {
        arm(&mut m, body, pose, side, thorax, thorax_rot);
    }
    m.out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 for the left (towards +x in the body), -1 for the right.
    fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    fn foot(self, pose: &Pose) -> (f64, f64, f64) {
        match self {
            Side::Left => (pose[Dof::LFootX], pose[Dof::LFootZ], pose[Dof::LFootLift]),
            Side::Right => (pose[Dof::RFootX], pose[Dof::RFootZ], pose[Dof::RFootLift]),
        }
    }

    fn knee_in(self, pose: &Pose) -> f64 {
        match self {
            Side::Left => pose[Dof::LKneeIn],
            Side::Right => pose[Dof::RKneeIn],
        }
    }

    /// Elevation, plane, rotation, elbow, pronation, wrist.
    fn arm(self, pose: &Pose) -> [f64; 6] {
        let dofs = match self {
            Side::Left => [
                Dof::LElev,
                Dof::LPlane,
                Dof::LRot,
                Dof::LElbow,
                Dof::LPron,
                Dof::LWrist,
            ],
            Side::Right => [
                Dof::RElev,
                Dof::RPlane,
                Dof::RRot,
                Dof::RElbow,
                Dof::RPron,
                Dof::RWrist,
            ],
        };
        dofs.map(|d| pose[d])
    }

    /// Marker numbers: knee, ankle, thigh, shank, toe.
    fn leg_markers(self) -> [usize; 5] {
        match self {
            Side::Left => [24, 26, 22, 28, 30],
            Side::Right => [25, 27, 23, 29, 31],
        }
    }
}

/// An orthonormal frame with `up` along a segment and `front` turned as close to the
/// given direction as the segment allows; its x is the body's left.
fn segment_frame(up: DVec3, front: DVec3) -> DMat3 {
    let up = up.normalize_or(DVec3::Y);
    let front = (front - up * front.dot(up)).normalize_or(DVec3::Z);
    DMat3::from_cols(up.cross(front), up, front)
}

fn leg(
    m: &mut Markers,
    body: &Body,
    pose: &Pose,
    side: Side,
    hip: DVec3,
    ankle: DVec3,
    heading: DMat3,
) {
    let (h, s) = (body.height, side.sign());
    let (t, sh) = (body.thigh, body.shank);
    let to_ankle = ankle - hip;
    let u = to_ankle.normalize_or(-DVec3::Y);
    // A leg cannot reach further than straight nor fold closer than its bones allow.
    let d = to_ankle.length().clamp((t - sh).abs() + 1.0, t + sh - 1e-6);
    let ankle = hip + u * d;
    let foot_rot = heading * ry(-s * TOE_IN_DEG);
    let forward = foot_rot * DVec3::Z;
    let pole = (forward - u * forward.dot(u)).normalize_or(DVec3::Z);
    // Rodrigues about u: a positive angle turns the pole towards -x at rest.
    let turn = (s * side.knee_in(pose)).to_radians();
    let pole = pole * turn.cos() + u.cross(pole) * turn.sin();
    let along = (t * t - sh * sh + d * d) / (2.0 * d);
    let knee = hip + u * along + pole * (t * t - along * along).max(0.0).sqrt();

    let thigh_rot = segment_frame(hip - knee, pole);
    let shank_rot = segment_frame(knee - ankle, pole);
    let lateral_thigh = thigh_rot.x_axis * s;
    let lateral_shank = shank_rot.x_axis * s;
    let lateral_foot = foot_rot * DVec3::new(s, 0.0, 0.0);
    let [n_knee, n_ankle, n_thigh, n_shank, n_toe] = side.leg_markers();
    m.put(n_knee, knee + lateral_thigh * 0.032 * h, thigh_rot);
    m.put(
        n_thigh,
        hip.lerp(knee, 0.55) + lateral_thigh * 0.04 * h + thigh_rot.z_axis * 0.02 * h,
        thigh_rot,
    );
    m.put(
        n_shank,
        knee.lerp(ankle, 0.5) + lateral_shank * 0.03 * h + shank_rot.z_axis * 0.012 * h,
        shank_rot,
    );
    m.put(n_ankle, ankle + lateral_foot * 0.022 * h, foot_rot);
    let toe = foot_rot * DVec3::new(0.0, -(body.ankle_height - 0.012 * h), 0.105 * h);
    m.put(n_toe, ankle + toe, foot_rot);
}

/// The arm is built as a left arm in the thorax frame and mirrored for the right.
fn arm(m: &mut Markers, body: &Body, pose: &Pose, side: Side, thorax: DVec3, thorax_rot: DMat3) {
    let h = body.height;
    let [elev, plane, rot, elbow, pron, wrist] = side.arm(pose);
    // Above the horizontal the shoulder girdle rises with the arm.
    let shrug = 0.02 * h * ((elev - 90.0) / 80.0).clamp(0.0, 1.0);
    let shoulder = DVec3::new(body.shoulder_half, 0.07 * h + shrug, 0.025 * h);
    // Elevation is a single turn about the horizontal axis across the plane of
    // elevation, so that rotation 0 is the neutral arm in every plane (the forearm
    // flexes forwards from a sideways arm and upwards from a forward one).
    let upper_rot = ry(-plane) * rz(elev) * ry(plane) * ry(-rot);
    let elbow_joint = shoulder + upper_rot * DVec3::new(0.0, -body.upper_arm, 0.0);
    let fore_rot = upper_rot * rx(-elbow) * ry(-pron);
    let wrist_joint = elbow_joint + fore_rot * DVec3::new(0.0, -body.forearm, 0.0);
    let hand_rot = fore_rot * rz(-wrist);

    // Canonical (left) local points and the segment each rides on.
    let mut local: Vec<(usize, DVec3, DMat3)> = Vec::with_capacity(6);
    let acromion = shoulder + DVec3::new(0.013 * h, 0.012 * h, 0.0);
    let elbow_marker = elbow_joint + upper_rot * DVec3::new(0.02 * h, 0.0, -0.004 * h);
    let hand_marker = wrist_joint + hand_rot * DVec3::new(0.012 * h, -0.04 * h, 0.0);
    match side {
        Side::Left => {
            local.push((8, acromion, DMat3::IDENTITY));
            local.push((9, elbow_marker, upper_rot));
            local.push((10, hand_marker, hand_rot));
            let forearm_marker =
                elbow_joint + fore_rot * DVec3::new(0.02 * h, -0.55 * body.forearm, 0.0);
            local.push((11, forearm_marker, fore_rot));
        }
        Side::Right => {
            local.push((12, acromion, DMat3::IDENTITY));
            let upper_marker =
                shoulder + upper_rot * DVec3::new(0.028 * h, -0.55 * body.upper_arm, 0.0);
            local.push((13, upper_marker, upper_rot));
            local.push((14, elbow_marker, upper_rot));
            local.push((15, hand_marker, hand_rot));
            // The closed fan, gripped between thumb and fingers.
            let grip = wrist_joint + hand_rot * DVec3::new(-0.004 * h, -0.045 * h, 0.012 * h);
            let fan_rot = hand_rot * rx(pose[Dof::Fan]);
            local.push((32, grip + fan_rot * DVec3::new(0.0, 0.0, body.fan), fan_rot));
        }
    }
    for (number, point, segment) in local {
        let (point, segment) = match side {
            Side::Left => (point, segment),
            Side::Right => (mirror(point), mirror_rotation(segment)),
        };
        m.put(number, thorax + thorax_rot * point, thorax_rot * segment);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base_markers() -> (Body, [DVec3; MARKERS]) {
        let body = Body::standard(1650.0);
        let pts = markers(&body, &Placement::exact(), &Pose::base());
        (body, pts)
    }

    #[test]
    fn base_pose_stands_on_the_floor_facing_plus_z() {
        let (body, p) = base_markers();
        let head_top = p[marker(4)].y;
        assert!(
            (head_top - body.height).abs() < 60.0,
            "head top at {head_top}"
        );
        for n in [26, 27] {
            assert!(
                (p[marker(n)].y - body.ankle_height).abs() < 1.0,
                "ankle {n} at {}",
                p[marker(n)].y
            );
        }
        for n in [30, 31] {
            assert!(
                (10.0..35.0).contains(&p[marker(n)].y),
                "toe {n} at {}",
                p[marker(n)].y
            );
        }
        // Lower numbers on the left (+x); the front waist markers ahead of the sacrum.
        for (l, r) in [
            (2, 3),
            (8, 12),
            (9, 14),
            (10, 15),
            (20, 21),
            (24, 25),
            (26, 27),
            (22, 23),
            (28, 29),
            (16, 17),
        ] {
            assert!(p[marker(l)].x > 40.0 && p[marker(r)].x < -40.0, "{l} / {r}");
        }
        // The toes turn in a little (nihon buyo's closed feet).
        assert!(p[marker(30)].x > 10.0 && p[marker(30)].x < p[marker(26)].x - 10.0);
        assert!(p[marker(20)].z > p[marker(19)].z + 100.0);
        assert!(
            p[marker(18)].z > p[marker(6)].z + 100.0,
            "sternum in front of C7"
        );
    }

    #[test]
    fn symmetric_pose_gives_mirrored_markers() {
        let (_, p) = base_markers();
        for (l, r) in [
            (8, 12),
            (9, 14),
            (10, 15),
            (20, 21),
            (24, 25),
            (26, 27),
            (2, 3),
        ] {
            let (a, b) = (p[marker(l)], mirror(p[marker(r)]));
            assert!((a - b).length() < 1e-6, "{l} vs {r}: {a} {b}");
        }
    }

    #[test]
    fn koshi_lowers_the_pelvis_and_bends_the_knee() {
        let body = Body::standard(1650.0);
        let knee_angle = |pose: &Pose| {
            let p = markers(&body, &Placement::exact(), pose);
            let (a, b, c) = (p[marker(21)], p[marker(25)], p[marker(27)]);
            (a - b).angle_between(c - b).to_degrees()
        };
        let base = Pose::base();
        let deep = base.with(Dof::Koshi, 60.0);
        let y = |pose: &Pose| markers(&body, &Placement::exact(), pose)[marker(19)].y;
        assert!(y(&deep) < y(&base) - 80.0);
        let (straight, bent) = (knee_angle(&base), knee_angle(&deep));
        assert!(
            straight > 150.0 && bent < straight - 30.0 && bent > 90.0,
            "{straight} {bent}"
        );
    }

    #[test]
    fn heading_turns_the_whole_body_about_the_vertical() {
        let body = Body::standard(1600.0);
        let pose = Pose::base().with(Dof::RElev, 90.0).with(Dof::RPlane, 90.0);
        let a = markers(&body, &Placement::exact(), &pose);
        let b = markers(&body, &Placement::exact(), &pose.with(Dof::Yaw, 90.0));
        let turn = ry(90.0);
        for (pa, pb) in a.iter().zip(&b) {
            assert!((turn * *pa - *pb).length() < 1e-6);
        }
        // The right arm raised forwards points to the front (+z) of the unturned body.
        assert!(a[marker(15)].z > 400.0, "{}", a[marker(15)]);
    }
}
