//! Bone-segment angles (METHOD.md section 5, Table 1), in degrees, computed in the
//! corrected body frame of the same frame (posture coordinates).
//!
//! Definitions (exact, so that results can be checked):
//! - joint angle a-b-c: the angle at b between a-b and c-b, 0..180 (180 = straight);
//! - normal of triangle a-b-c: the unit vector of (b - a) x (c - a);
//! - a direction is given by `_elev`, degrees above the body frame's horizontal x-z
//!   plane (-90..90), and `_azim`, degrees in the x-z plane from +z (the front)
//!   towards +x (the left), -180..180;
//! - twist: the angle between two triangle normals, 0..180.

use crate::body::body_frame::BodyPos;
use crate::read::marker_set::Role;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::{Arc, OnceLock};

/// How an angle's values behave, which decides how two of them are compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AngleKind {
    /// An angle 0..180 between two segments or two normals.
    Between,
    /// Elevation of a direction, -90..90.
    Elevation,
    /// Azimuth of a direction, -180..180, circular.
    Azimuth,
}

impl AngleKind {
    /// Student minus teacher, wrapped into -180..180 for an azimuth.
    pub fn difference(self, a: f32, b: f32) -> f32 {
        let d = a - b;
        match self {
            AngleKind::Azimuth => (d + 180.0).rem_euclid(360.0) - 180.0,
            _ => d,
        }
    }
}

/// What an angle is measured from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Measure {
    Joint(Role, Role, Role),
    NormalElev(Role, Role, Role),
    NormalAzim(Role, Role, Role),
    SegmentElev(Role, Role),
    SegmentAzim(Role, Role),
    Twist([Role; 3], [Role; 3]),
}

/// One angle column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AngleDef {
    pub name: &'static str,
    pub kind: AngleKind,
    measure: Measure,
}

use Role::*;

const fn joint(name: &'static str, a: Role, b: Role, c: Role) -> AngleDef {
    AngleDef {
        name,
        kind: AngleKind::Between,
        measure: Measure::Joint(a, b, c),
    }
}

const fn twist(name: &'static str, first: [Role; 3], second: [Role; 3]) -> AngleDef {
    AngleDef {
        name,
        kind: AngleKind::Between,
        measure: Measure::Twist(first, second),
    }
}

macro_rules! normal {
    ($elev:literal, $azim:literal, $a:expr, $b:expr, $c:expr) => {
        [
            AngleDef {
                name: $elev,
                kind: AngleKind::Elevation,
                measure: Measure::NormalElev($a, $b, $c),
            },
            AngleDef {
                name: $azim,
                kind: AngleKind::Azimuth,
                measure: Measure::NormalAzim($a, $b, $c),
            },
        ]
    };
}

macro_rules! segment {
    ($elev:literal, $azim:literal, $a:expr, $b:expr) => {
        [
            AngleDef {
                name: $elev,
                kind: AngleKind::Elevation,
                measure: Measure::SegmentElev($a, $b),
            },
            AngleDef {
                name: $azim,
                kind: AngleKind::Azimuth,
                measure: Measure::SegmentAzim($a, $b),
            },
        ]
    };
}

const JOINTS: [AngleDef; 8] = [
    joint("r_elbow", RHand, RElbow, RShoulder),
    joint("r_upper_arm", RElbow, RShoulder, Chest),
    joint("l_elbow", LHand, LElbow, LShoulder),
    joint("l_upper_arm", LElbow, LShoulder, Chest),
    joint("r_knee", RFoot, RKnee, WaistRight),
    joint("r_thigh", RKnee, WaistRight, WaistLeft),
    joint("l_knee", LFoot, LKnee, WaistLeft),
    joint("l_thigh", LKnee, WaistLeft, WaistRight),
];

const DIRECTIONS: [[AngleDef; 2]; 11] = [
    normal!("head_elev", "head_azim", HeadLeft, HeadRight, HeadTop),
    normal!(
        "r_forearm_plane_elev",
        "r_forearm_plane_azim",
        RHand,
        RElbow,
        RShoulder
    ),
    normal!(
        "r_arm_plane_elev",
        "r_arm_plane_azim",
        RElbow,
        RShoulder,
        Chest
    ),
    normal!(
        "r_shoulder_plane_elev",
        "r_shoulder_plane_azim",
        RShoulder,
        Chest,
        ShoulderRef
    ),
    normal!(
        "r_leg_plane_elev",
        "r_leg_plane_azim",
        RKnee,
        WaistRight,
        WaistLeft
    ),
    normal!(
        "l_forearm_plane_elev",
        "l_forearm_plane_azim",
        LHand,
        LElbow,
        LShoulder
    ),
    normal!(
        "l_arm_plane_elev",
        "l_arm_plane_azim",
        LElbow,
        LShoulder,
        Chest
    ),
    normal!(
        "l_leg_plane_elev",
        "l_leg_plane_azim",
        LKnee,
        WaistLeft,
        WaistRight
    ),
    segment!("kamae_elev", "kamae_azim", WaistBack, HeadTop),
    segment!("spine_elev", "spine_azim", WaistBack, Chest),
    segment!("fan_elev", "fan_azim", RHand, Fan),
];

const TWISTS: [AngleDef; 3] = [
    twist(
        "r_forearm_twist",
        [RHand, RElbow, RShoulder],
        [RElbow, RShoulder, Chest],
    ),
    twist(
        "l_forearm_twist",
        [LHand, LElbow, LShoulder],
        [LElbow, LShoulder, Chest],
    ),
    twist(
        "uchiwa",
        [RKnee, WaistRight, WaistLeft],
        [LKnee, WaistLeft, WaistRight],
    ),
];

/// Every angle furi computes, in output column order.
pub fn all() -> Vec<AngleDef> {
    JOINTS
        .iter()
        .copied()
        .chain(DIRECTIONS.iter().flatten().copied())
        .chain(TWISTS.iter().copied())
        .collect()
}

/// Angle groups for chain-level comparison (METHOD.md section 6).
pub const CHAINS: [(&str, &[&str]); 4] = [
    (
        "r_arm_chain",
        &[
            "r_elbow",
            "r_upper_arm",
            "r_forearm_twist",
            "r_arm_plane_elev",
            "r_arm_plane_azim",
        ],
    ),
    (
        "l_arm_chain",
        &[
            "l_elbow",
            "l_upper_arm",
            "l_forearm_twist",
            "l_arm_plane_elev",
            "l_arm_plane_azim",
        ],
    ),
    (
        "r_leg_chain",
        &["r_knee", "r_thigh", "r_leg_plane_elev", "r_leg_plane_azim"],
    ),
    (
        "l_leg_chain",
        &[
            "l_knee",
            "l_thigh",
            "l_leg_plane_elev",
            "l_leg_plane_azim",
            "uchiwa",
        ],
    ),
];

/// Shortest segment or triangle side (mm) that still defines a direction: markers
/// closer than this are a marker swap or a collapse, not a bone.
const MIN_SEGMENT_MM: f32 = 1.0;

/// The angle at b between a-b and c-b, degrees.
pub fn joint_angle(a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    angle_between(a - b, c - b)
}

/// The angle between two vectors, degrees 0..180.
pub fn angle_between(u: Vec3, v: Vec3) -> Option<f32> {
    let (lu, lv) = (u.length(), v.length());
    if !(lu >= MIN_SEGMENT_MM && lv >= MIN_SEGMENT_MM) {
        return None;
    }
    // atan2 of |u x v| and u.v is accurate near 0 and 180, where acos is not.
    Some(u.cross(v).length().atan2(u.dot(v)).to_degrees())
}

/// The unit normal (b - a) x (c - a) of a triangle.
pub fn triangle_normal(a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    let n = (b - a).cross(c - a);
    let scale = (b - a).length() * (c - a).length();
    // A near-collinear triangle has no normal worth reporting.
    (n.is_finite() && scale > 0.0 && n.length() >= 1e-3 * scale && n.length() > 0.0)
        .then(|| n.normalize())
}

/// The unit direction from a to b.
pub fn direction(a: Vec3, b: Vec3) -> Option<Vec3> {
    let d = b - a;
    (d.is_finite() && d.length() >= MIN_SEGMENT_MM).then(|| d.normalize())
}

/// Elevation above the x-z plane, degrees -90..90.
pub fn elevation(unit: Vec3) -> f32 {
    unit.y.clamp(-1.0, 1.0).asin().to_degrees()
}

/// Azimuth in the x-z plane from +z towards +x, degrees -180..180.
pub fn azimuth(unit: Vec3) -> f32 {
    unit.x.atan2(unit.z).to_degrees()
}

impl AngleDef {
    /// The roles a value of this angle is made of: its own, and for an elevation or
    /// azimuth the waist's too, whose frame it is measured in.
    pub fn roles(&self) -> Vec<Role> {
        let waist = [Role::WaistBack, Role::WaistLeft, Role::WaistRight];
        match self.measure {
            Measure::Joint(a, b, c) => vec![a, b, c],
            Measure::Twist(x, y) => x.into_iter().chain(y).collect(),
            Measure::NormalElev(a, b, c) | Measure::NormalAzim(a, b, c) => {
                [a, b, c].into_iter().chain(waist).collect()
            }
            Measure::SegmentElev(a, b) | Measure::SegmentAzim(a, b) => {
                [a, b].into_iter().chain(waist).collect()
            }
        }
    }

    /// The direction an elevation or azimuth column is measured on.
    fn direction(&self, posture: &[BodyPos; Role::COUNT]) -> Option<Vec3> {
        let p = |r: Role| {
            let v = posture[r.index()].0;
            v.is_finite().then_some(v)
        };
        match self.measure {
            Measure::NormalElev(a, b, c) | Measure::NormalAzim(a, b, c) => {
                triangle_normal(p(a)?, p(b)?, p(c)?)
            }
            Measure::SegmentElev(a, b) | Measure::SegmentAzim(a, b) => direction(p(a)?, p(b)?),
            _ => None,
        }
    }

    /// The angle in one frame's posture, None where a marker is missing.
    pub fn measure(&self, posture: &[BodyPos; Role::COUNT]) -> Option<f32> {
        let p = |r: Role| {
            let v = posture[r.index()].0;
            v.is_finite().then_some(v)
        };
        match self.measure {
            Measure::Joint(a, b, c) => joint_angle(p(a)?, p(b)?, p(c)?),
            Measure::NormalElev(..) | Measure::SegmentElev(..) => {
                self.direction(posture).map(elevation)
            }
            Measure::NormalAzim(..) | Measure::SegmentAzim(..) => {
                self.direction(posture).map(azimuth)
            }
            Measure::Twist([a, b, c], [d, e, f]) => {
                let n1 = triangle_normal(p(a)?, p(b)?, p(c)?)?;
                let n2 = triangle_normal(p(d)?, p(e)?, p(f)?)?;
                angle_between(n1 * 1000.0, n2 * 1000.0)
            }
        }
    }
}

/// Frames measured at once: a block is measured the first time one of its frames is
/// asked for, or (measuring all of them) by one parallel task, enough frames to
/// outweigh handing the task over.
const FRAMES_PER_BLOCK: usize = 256;

/// Every angle of one frame into `row`, NaN where it cannot be measured.
fn measure_frame(defs: &[AngleDef], frame: &[BodyPos; Role::COUNT], row: &mut [f32]) {
    // An azimuth follows the elevation of the same direction: one direction serves
    // both (a third of the time of measuring every column alone).
    let mut last_direction: Option<(Measure, Option<Vec3>)> = None;
    for (d, out) in defs.iter().zip(row) {
        let value = match d.measure {
            Measure::NormalElev(..) | Measure::SegmentElev(..) => {
                let dir = d.direction(frame);
                last_direction = Some((d.measure, dir));
                dir.map(elevation)
            }
            Measure::NormalAzim(a, b, c) => match last_direction {
                Some((Measure::NormalElev(x, y, z), dir)) if (x, y, z) == (a, b, c) => {
                    dir.map(azimuth)
                }
                _ => d.measure(frame),
            },
            Measure::SegmentAzim(a, b) => match last_direction {
                Some((Measure::SegmentElev(x, y), dir)) if (x, y) == (a, b) => dir.map(azimuth),
                _ => d.measure(frame),
            },
            _ => d.measure(frame),
        };
        *out = value.unwrap_or(f32::NAN);
    }
}

/// Every angle at every frame, NaN where it cannot be measured (a marker missing),
/// measured a block of frames at a time when first asked for: a session's analysis
/// reads the angles only inside the furi it finds (measuring every frame was a
/// tenth of its CPU time, and held them all at once). The same values, to the bit,
/// as measuring every frame at once.
#[derive(Clone, Debug)]
pub struct AngleSeries {
    pub defs: Vec<AngleDef>,
    posture: Arc<Vec<[BodyPos; Role::COUNT]>>,
    /// `FRAMES_PER_BLOCK` frames each (the last fewer), `frame * defs.len() + angle`
    /// within.
    blocks: Vec<OnceLock<Box<[f32]>>>,
}

impl AngleSeries {
    /// Every frame's angles, measured now on every core.
    pub fn compute(posture: &[[BodyPos; Role::COUNT]]) -> AngleSeries {
        let series = AngleSeries::when_asked(Arc::new(posture.to_vec()));
        series.measure_all();
        series
    }

    /// Measures every block not yet measured, on every core: for a reader of every
    /// frame.
    pub fn measure_all(&self) {
        self.blocks.par_iter().enumerate().for_each(|(b, block)| {
            block.get_or_init(|| self.measure_block(b));
        });
    }

    /// The angles of `posture`, each block measured when first asked for.
    pub fn when_asked(posture: Arc<Vec<[BodyPos; Role::COUNT]>>) -> AngleSeries {
        let blocks = (0..posture.len().div_ceil(FRAMES_PER_BLOCK))
            .map(|_| OnceLock::new())
            .collect();
        AngleSeries {
            defs: all(),
            posture,
            blocks,
        }
    }

    fn measure_block(&self, b: usize) -> Box<[f32]> {
        let width = self.defs.len();
        let frames = &self.posture
            [b * FRAMES_PER_BLOCK..((b + 1) * FRAMES_PER_BLOCK).min(self.posture.len())];
        let mut values = vec![f32::NAN; frames.len() * width];
        for (row, frame) in values.chunks_exact_mut(width.max(1)).zip(frames) {
            measure_frame(&self.defs, frame, row);
        }
        values.into_boxed_slice()
    }

    pub fn frame_count(&self) -> usize {
        self.posture.len()
    }

    /// One angle at one frame, None where it cannot be measured.
    pub fn get(&self, frame: usize, angle: usize) -> Option<f32> {
        if frame >= self.frame_count() {
            return None;
        }
        let v = *self.frame(frame).get(angle)?;
        v.is_finite().then_some(v)
    }

    /// All angles of one frame (NaN where missing).
    pub fn frame(&self, frame: usize) -> &[f32] {
        let (b, within) = (frame / FRAMES_PER_BLOCK, frame % FRAMES_PER_BLOCK);
        let block = self.blocks[b].get_or_init(|| self.measure_block(b));
        let n = self.defs.len();
        &block[within * n..(within + 1) * n]
    }

    /// Whether an angle has any value at all (the fan angles need a fan marker).
    pub fn is_measured(&self, angle: usize) -> bool {
        (0..self.frame_count()).any(|f| self.get(f, angle).is_some())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-3
    }

    /// A hand-built posture: standing, facing +z (left = +x), right arm bent 90 degrees
    /// forward at the elbow, left arm straight down, knees straight.
    pub(crate) fn hand_built() -> [BodyPos; Role::COUNT] {
        let mut p = [BodyPos::MISSING; Role::COUNT];
        let mut put = |r: Role, x: f32, y: f32, z: f32| p[r.index()] = BodyPos(Vec3::new(x, y, z));
        put(WaistBack, 0.0, 0.0, -100.0);
        put(WaistLeft, 120.0, 0.0, 0.0);
        put(WaistRight, -120.0, 0.0, 0.0);
        put(Chest, 0.0, 450.0, -80.0);
        put(ShoulderRef, 0.0, 420.0, 60.0);
        put(RShoulder, -180.0, 420.0, 0.0);
        put(RElbow, -180.0, 120.0, 0.0);
        put(RHand, -180.0, 120.0, 250.0);
        put(LShoulder, 180.0, 420.0, 0.0);
        put(LElbow, 180.0, 120.0, 0.0);
        put(LHand, 180.0, -130.0, 0.0);
        put(HeadLeft, 70.0, 650.0, 80.0);
        put(HeadRight, -70.0, 650.0, 80.0);
        put(HeadTop, 0.0, 720.0, 0.0);
        put(RKnee, -120.0, -450.0, 0.0);
        put(RFoot, -120.0, -900.0, 0.0);
        put(LKnee, 120.0, -450.0, 30.0);
        put(LFoot, 120.0, -900.0, 0.0);
        p
    }

    fn value(name: &str) -> Option<f32> {
        let def = all().into_iter().find(|d| d.name == name).unwrap();
        def.measure(&hand_built())
    }

    #[test]
    fn joint_angles_on_a_hand_built_pose() {
        assert!(close(value("r_elbow").unwrap(), 90.0));
        assert!(close(value("l_elbow").unwrap(), 180.0));
        assert!(close(value("r_knee").unwrap(), 180.0));
        // Upper arm straight down from a shoulder level with the chest's side.
        let expected = joint_angle(
            Vec3::new(-180.0, 120.0, 0.0),
            Vec3::new(-180.0, 420.0, 0.0),
            Vec3::new(0.0, 450.0, -80.0),
        )
        .unwrap();
        assert!(close(value("r_upper_arm").unwrap(), expected));
        // Thigh straight down from the hip: 90 degrees to the hip line.
        assert!(close(value("r_thigh").unwrap(), 90.0));
        // The left knee is bent slightly forward: atan(30/450) from straight.
        let bend = (30.0f32 / 450.0).atan().to_degrees();
        assert!((value("l_knee").unwrap() - (180.0 - 2.0 * bend)).abs() < 0.2);
    }

    #[test]
    fn directions_on_a_hand_built_pose() {
        // Forearm plane 15-14-12: (14-15) x (12-15) = (0,0,-250) x (0,300,-250) = (75000,0,0): +x, the left.
        assert!(close(value("r_forearm_plane_elev").unwrap(), 0.0));
        assert!(close(value("r_forearm_plane_azim").unwrap(), 90.0));
        // The spine line 19 -> 6 leans 20 mm forward over 450 mm: azimuth 0, the front.
        assert!(close(
            value("spine_elev").unwrap(),
            (450.0f32).atan2(20.0).to_degrees()
        ));
        assert!(close(value("spine_azim").unwrap(), 0.0));
        // Head triangle 2-3-4: (3-2) x (4-2) = (-140,0,0) x (-70,70,-80) = (0,-11200,-9800).
        let n = Vec3::new(0.0, -11200.0, -9800.0).normalize();
        assert!(close(value("head_elev").unwrap(), elevation(n)));
        assert!(close(
            AngleKind::Azimuth.difference(value("head_azim").unwrap(), azimuth(n)),
            0.0
        ));
        assert!(close(
            value("kamae_elev").unwrap(),
            (720.0f32).atan2(100.0).to_degrees()
        ));
        assert_eq!(value("fan_elev"), None, "no fan marker");
    }

    #[test]
    fn twists_on_a_hand_built_pose() {
        // Right arm plane 14-12-6 and forearm plane 15-14-12.
        let n1 = triangle_normal(
            Vec3::new(-180.0, 120.0, 250.0),
            Vec3::new(-180.0, 120.0, 0.0),
            Vec3::new(-180.0, 420.0, 0.0),
        )
        .unwrap();
        let n2 = triangle_normal(
            Vec3::new(-180.0, 120.0, 0.0),
            Vec3::new(-180.0, 420.0, 0.0),
            Vec3::new(0.0, 450.0, -80.0),
        )
        .unwrap();
        let expected = n1.angle_between(n2).to_degrees();
        assert!((value("r_forearm_twist").unwrap() - expected).abs() < 1e-2);
        // Both leg planes are the frontal plane; their normals point opposite ways
        // because the left triangle is wound the other way round.
        assert!((value("uchiwa").unwrap() - 180.0).abs() < 5.0);
    }

    #[test]
    fn azimuth_difference_wraps() {
        assert!(close(AngleKind::Azimuth.difference(170.0, -170.0), -20.0));
        assert!(close(AngleKind::Azimuth.difference(-170.0, 170.0), 20.0));
        assert!(close(AngleKind::Between.difference(10.0, 30.0), -20.0));
    }

    #[test]
    fn degenerate_geometry_gives_none_not_nan() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(joint_angle(p, p, p + Vec3::X), None);
        assert_eq!(triangle_normal(p, p + Vec3::X, p + 2.0 * Vec3::X), None);
        assert_eq!(direction(p, p), None);
    }

    #[test]
    fn column_names_are_unique_and_complete() {
        let names: Vec<_> = all().iter().map(|d| d.name).collect();
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        for required in [
            "r_elbow",
            "r_upper_arm",
            "l_elbow",
            "l_upper_arm",
            "r_knee",
            "r_thigh",
            "l_knee",
            "l_thigh",
            "head_elev",
            "head_azim",
            "r_forearm_plane_elev",
            "r_arm_plane_azim",
            "r_shoulder_plane_elev",
            "r_leg_plane_azim",
            "l_forearm_plane_elev",
            "l_arm_plane_azim",
            "l_leg_plane_elev",
            "kamae_elev",
            "kamae_azim",
            "spine_elev",
            "spine_azim",
            "r_forearm_twist",
            "l_forearm_twist",
            "uchiwa",
        ] {
            assert!(names.contains(&required), "{required}");
        }
        for (_, members) in CHAINS {
            for m in members {
                assert!(names.contains(m), "{m}");
            }
        }
    }

    #[test]
    fn angles_measured_when_asked_are_the_ones_measured_at_once() {
        // Blocks and a short last one, the hand-built posture turned a little more
        // at each frame, every tenth frame missing its right hand.
        let frames = 2 * FRAMES_PER_BLOCK + 17;
        let posture: Vec<[BodyPos; Role::COUNT]> = (0..frames)
            .map(|f| {
                let turn = glam::Quat::from_rotation_y(f as f32 * 0.01);
                let mut p = hand_built().map(|r| BodyPos(turn * r.0));
                if f % 10 == 0 {
                    p[Role::RHand.index()] = BodyPos::MISSING;
                }
                p
            })
            .collect();
        let at_once = AngleSeries::compute(&posture);
        let when_asked = AngleSeries::when_asked(Arc::new(posture));
        assert_eq!(when_asked.frame_count(), frames);
        // Asked for from the last frame back, across the blocks' edges.
        for f in (0..frames).rev() {
            let (a, b) = (at_once.frame(f), when_asked.frame(f));
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(b) {
                assert!(x.to_bits() == y.to_bits(), "frame {f}: {x} {y}");
            }
        }
        assert_eq!(when_asked.get(frames, 0), None);
        assert_eq!(when_asked.get(0, at_once.defs.len()), None);
    }
}
