//! Named marker-set presets: the paper's numbering and two standard full-body sets.
//!
//! Each preset maps every required role of the method (METHOD.md) to a label or to a
//! virtual marker (the mean of several labels), so that every Table 1 angle is
//! defined. The fan is optional and neither standard set has one.
//!
//! Directions the mapping gives, for a dancer standing upright (body frame x left,
//! y up, z front):
//! - head triangle 2-3-4 = back-left head, back-right head, centre of the four head
//!   markers: its normal (b - a) x (c - a) points UP out of the crown (the centre is
//!   in front of the back pair), i.e. it is the head's own vertical axis; a nod tilts
//!   it to the front, a side bend to that side. The four head markers of both sets lie
//!   on one band round the head, so no triangle of them faces the front: turning the
//!   head about the vertical leaves this normal unchanged.
//! - waist 19-20-21 = mid back pelvis, left front pelvis, right front pelvis: the
//!   waist frame's x (20 - 21) points left and its y up (tested in `tests`).
//! - shoulder triangle 12-6-18 = right shoulder, chest, sternum: its normal points
//!   backwards and downwards (on the Motive Plug-in Gait take, some 40-50 degrees
//!   below the waist frame's horizontal, towards the back).

use super::{MarkerSet, MarkerSource, Role, find_label};
use crate::read::readers::bvh::naming::{NAMINGS, Naming};

/// The names `--markers` and `furi.toml` accept.
/// The BVH presets come in the order of `readers::bvh::naming::NAMINGS`, most
/// particular first, so that a tie in [`detect`] goes to the naming the reader chose.
pub const NAMES: &[&str] = &[
    "paper32",
    "plug-in-gait",
    "cmu41",
    "xsens-mvn",
    "bvh-xsens",
    "bvh-rokoko",
    "bvh-neuron",
    "bvh",
];

pub fn by_name(name: &str) -> Result<MarkerSet, String> {
    match name.trim().to_ascii_lowercase().as_str() {
        "paper32" => Ok(MarkerSet::paper32()),
        "plug-in-gait" => Ok(plug_in_gait()),
        "cmu41" => Ok(cmu41()),
        "xsens-mvn" => Ok(xsens_mvn()),
        other => match NAMINGS.iter().find(|n| n.preset == other) {
            Some(naming) => Ok(bvh(naming)),
            None => Err(format!(
                "unknown marker-set preset '{name}' (presets: {})",
                NAMES.join(", ")
            )),
        },
    }
}

/// A BVH skeleton of one joint naming: the joints for the limbs, neck and thorax,
/// and the virtual waist and head markers the BVH reader adds from the hips' and
/// head's orientation (see `readers::bvh`).
pub fn bvh(naming: &Naming) -> MarkerSet {
    MarkerSet::new(
        naming.preset,
        vec![
            (Role::HeadLeft, label("head_left")),
            (Role::HeadRight, label("head_right")),
            (Role::HeadTop, label("head_centre")),
            (Role::Chest, label(naming.neck)),
            (Role::LShoulder, label(naming.l_shoulder)),
            (Role::LElbow, label(naming.l_elbow)),
            (Role::LHand, label(naming.l_wrist)),
            (Role::RShoulder, label(naming.r_shoulder)),
            (Role::RElbow, label(naming.r_elbow)),
            (Role::RHand, label(naming.r_wrist)),
            (Role::ShoulderRef, label(naming.thorax)),
            (Role::WaistBack, label("waist_back")),
            (Role::WaistLeft, label("waist_left")),
            (Role::WaistRight, label("waist_right")),
            (Role::LKnee, label(naming.l_knee)),
            (Role::RKnee, label(naming.r_knee)),
            (Role::LFoot, label(naming.l_ankle)),
            (Role::RFoot, label(naming.r_ankle)),
        ],
    )
}

/// The preset whose labels a recording has: among the presets that fill every
/// required role, the one with the largest share of its labels present (ties go to
/// the earlier name in [`NAMES`]). None when no preset fits.
pub fn detect(labels: &[String]) -> Option<MarkerSet> {
    let mut best: Option<(MarkerSet, f64)> = None;
    for set in NAMES.iter().filter_map(|n| by_name(n).ok()) {
        if set.resolve(labels).is_err() {
            continue;
        }
        let (found, total) = set.coverage(labels);
        let share = found as f64 / total.max(1) as f64;
        if best.as_ref().is_none_or(|(_, s)| share > *s) {
            best = Some((set, share));
        }
    }
    best.map(|(set, _)| set)
}

fn label(name: &str) -> MarkerSource {
    MarkerSource::Label(name.to_string())
}

fn mean(names: &[&str]) -> MarkerSource {
    MarkerSource::Mean(names.iter().map(|n| n.to_string()).collect())
}

/// The roles both Vicon-style sets share (same head, trunk, arm and knee labels).
fn common_roles() -> Vec<(Role, MarkerSource)> {
    vec![
        // The back pair as 2 and 3 and the centre of all four as 4: a triangle whose
        // normal is the head's vertical axis (see the module comment), and a posture
        // line 19-4 that ends at the middle of the head, as the paper's top marker does.
        (Role::HeadLeft, label("LBHD")),
        (Role::HeadRight, label("RBHD")),
        (Role::HeadTop, mean(&["LFHD", "RFHD", "LBHD", "RBHD"])),
        // The midpoint of C7 (back) and CLAV (front) is the top of the thorax on the
        // body's midline, level with and between the shoulder markers: the arm chain
        // 15-14-12-6-8-9 then crosses the body as a straight collar line, so the upper-arm
        // angle reads as raising the arm, and the spine line 19-6 runs from the sacrum up
        // the trunk's middle. C7 alone would put 6 behind the shoulders (the collar line
        // would point backwards); CLAV alone in front of them.
        (Role::Chest, mean(&["C7", "CLAV"])),
        (Role::LShoulder, label("LSHO")),
        (Role::LElbow, label("LELB")),
        // The middle of the two wrist markers is the wrist joint: 15-14 is the forearm.
        (Role::LHand, mean(&["LWRA", "LWRB"])),
        (Role::RShoulder, label("RSHO")),
        (Role::RElbow, label("RELB")),
        (Role::RHand, mean(&["RWRA", "RWRB"])),
        // The sternum (xiphoid) is an anatomical landmark of the thorax in both sets;
        // the scapula marker (RBAK / RBAC) is placed anywhere on the right shoulder
        // blade only to break the set's symmetry, so a triangle with it would differ
        // between a teacher and a student for no reason of posture.
        (Role::ShoulderRef, label("STRN")),
        (Role::LKnee, label("LKNE")),
        (Role::RKnee, label("RKNE")),
        // The ankle (lateral malleolus) ends the shank, so 26-24 and 27-25 are shank
        // bones and the knee angle is the knee's own.
        (Role::LFoot, label("LANK")),
        (Role::RFoot, label("RANK")),
    ]
}

/// Vicon Plug-in Gait full body: pelvis LASI RASI LPSI RPSI.
pub fn plug_in_gait() -> MarkerSet {
    let mut roles = common_roles();
    roles.extend([
        (Role::WaistBack, mean(&["LPSI", "RPSI"])),
        (Role::WaistLeft, label("LASI")),
        (Role::WaistRight, label("RASI")),
    ]);
    MarkerSet::new("plug-in-gait", roles)
}

/// The CMU motion-capture lab's 41-marker set: pelvis LFWT RFWT LBWT RBWT (front and
/// back waist), otherwise Plug-in Gait's labels (RBAC for the scapula marker).
pub fn cmu41() -> MarkerSet {
    let mut roles = common_roles();
    roles.extend([
        (Role::WaistBack, mean(&["LBWT", "RBWT"])),
        (Role::WaistLeft, label("LFWT")),
        (Role::WaistRight, label("RFWT")),
    ]);
    MarkerSet::new("cmu41", roles)
}

/// The anatomical points of an Xsens MVN C3D export (`pSacrum`, `pLeftASI`, ...): the
/// inertial suit's model writes landmarks, not markers, so every role has one.
///
/// The head triangle is left ear, right ear, top of head: its normal points to the
/// back of the head (the suit gives no landmark in front of the ears), and it tilts
/// and turns with the head as the paper's does. The chest point is the midpoint of
/// C7 and the jugular notch (IJ), as the Vicon presets take C7 and CLAV; the sternum
/// role is the xiphoid process (PX). Elbows, wrists, knees and ankles are the
/// midpoints of their lateral and medial landmarks: the joint centres.
pub(crate) fn xsens_mvn() -> MarkerSet {
    MarkerSet::new(
        "xsens-mvn",
        [
            (Role::HeadLeft, label("pLeftAuricularis")),
            (Role::HeadRight, label("pRightAuricularis")),
            (Role::HeadTop, label("pTopOfHead")),
            (Role::Chest, mean(&["pC7SpinalProcess", "pIJ"])),
            (Role::ShoulderRef, label("pPX")),
            (Role::LShoulder, label("pLeftAcromion")),
            (
                Role::LElbow,
                mean(&["pLeftArmLatEpicondyle", "pLeftArmMedEpicondyle"]),
            ),
            (
                Role::LHand,
                mean(&["pLeftUlnarStyloid", "pLeftRadialStyloid"]),
            ),
            (Role::RShoulder, label("pRightAcromion")),
            (
                Role::RElbow,
                mean(&["pRightArmLatEpicondyle", "pRightArmMedEpicondyle"]),
            ),
            (
                Role::RHand,
                mean(&["pRightUlnarStyloid", "pRightRadialStyloid"]),
            ),
            (Role::WaistBack, label("pSacrum")),
            (Role::WaistLeft, label("pLeftASI")),
            (Role::WaistRight, label("pRightASI")),
            (
                Role::LKnee,
                mean(&["pLeftKneeLatEpicondyle", "pLeftKneeMedEpicondyle"]),
            ),
            (
                Role::LFoot,
                mean(&["pLeftLatMalleolus", "pLeftMedMalleolus"]),
            ),
            (
                Role::RKnee,
                mean(&["pRightKneeLatEpicondyle", "pRightKneeMedEpicondyle"]),
            ),
            (
                Role::RFoot,
                mean(&["pRightLatMalleolus", "pRightMedMalleolus"]),
            ),
        ],
    )
}

/// Groups of labels on one rigid segment, for rigid-body gap filling: the pelvis of
/// each set and the head. Trunk and limb markers are left out: the skin between them
/// moves, so three of them do not fix the fourth.
pub const RIGID_CLUSTERS: &[&[&str]] = &[
    &["LASI", "RASI", "LPSI", "RPSI"],
    &["LFWT", "RFWT", "LBWT", "RBWT"],
    &["LFHD", "RFHD", "LBHD", "RBHD"],
];

/// The rigid clusters a recording has, as marker indices: every cluster of
/// [`RIGID_CLUSTERS`] with at least four of its labels present (one missing marker
/// needs three others). Labels match as in [`MarkerSet::resolve`].
pub fn rigid_clusters(labels: &[String]) -> Vec<Vec<usize>> {
    let mut clusters = Vec::new();
    for names in RIGID_CLUSTERS {
        let mut found: Vec<usize> = names.iter().filter_map(|n| find_label(labels, n)).collect();
        found.sort_unstable();
        found.dedup();
        if found.len() >= 4 && !clusters.contains(&found) {
            clusters.push(found);
        }
    }
    clusters
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::body_frame::WaistFrame;
    use crate::recording::{Format, Recording, SourceMeta};
    use crate::units::{Frame, Hz};
    use glam::Vec3;

    fn labels(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    const PIG: &[&str] = &[
        "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "LELB",
        "LWRA", "LWRB", "LFIN", "RSHO", "RELB", "RWRA", "RWRB", "RFIN", "LASI", "RASI", "LPSI",
        "RPSI", "LTHI", "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RTIB", "RANK",
        "RHEE", "RTOE",
    ];

    /// An upright Plug-in Gait subject facing +z with its left on +x, y up (mm).
    fn standing_pig() -> Vec<(&'static str, Vec3)> {
        vec![
            ("LFHD", Vec3::new(70.0, 1620.0, 80.0)),
            ("RFHD", Vec3::new(-70.0, 1620.0, 80.0)),
            ("LBHD", Vec3::new(65.0, 1630.0, -90.0)),
            ("RBHD", Vec3::new(-65.0, 1630.0, -90.0)),
            ("C7", Vec3::new(0.0, 1440.0, -90.0)),
            ("T10", Vec3::new(0.0, 1200.0, -120.0)),
            ("CLAV", Vec3::new(0.0, 1400.0, 70.0)),
            ("STRN", Vec3::new(0.0, 1230.0, 100.0)),
            ("RBAK", Vec3::new(-80.0, 1300.0, -130.0)),
            ("LSHO", Vec3::new(190.0, 1420.0, 0.0)),
            ("LELB", Vec3::new(230.0, 1130.0, -20.0)),
            ("LWRA", Vec3::new(250.0, 870.0, 30.0)),
            ("LWRB", Vec3::new(210.0, 870.0, 0.0)),
            ("LFIN", Vec3::new(240.0, 780.0, 20.0)),
            ("RSHO", Vec3::new(-190.0, 1420.0, 0.0)),
            ("RELB", Vec3::new(-230.0, 1130.0, -20.0)),
            ("RWRA", Vec3::new(-250.0, 870.0, 30.0)),
            ("RWRB", Vec3::new(-210.0, 870.0, 0.0)),
            ("RFIN", Vec3::new(-240.0, 780.0, 20.0)),
            ("LASI", Vec3::new(120.0, 1000.0, 90.0)),
            ("RASI", Vec3::new(-120.0, 1000.0, 90.0)),
            ("LPSI", Vec3::new(50.0, 1030.0, -110.0)),
            ("RPSI", Vec3::new(-50.0, 1030.0, -110.0)),
            ("LTHI", Vec3::new(150.0, 750.0, 30.0)),
            ("LKNE", Vec3::new(140.0, 520.0, 0.0)),
            ("LTIB", Vec3::new(130.0, 300.0, 20.0)),
            ("LANK", Vec3::new(130.0, 80.0, -20.0)),
            ("LHEE", Vec3::new(110.0, 50.0, -80.0)),
            ("LTOE", Vec3::new(120.0, 40.0, 130.0)),
            ("RTHI", Vec3::new(-150.0, 750.0, 30.0)),
            ("RKNE", Vec3::new(-140.0, 520.0, 0.0)),
            ("RTIB", Vec3::new(-130.0, 300.0, 20.0)),
            ("RANK", Vec3::new(-130.0, 80.0, -20.0)),
            ("RHEE", Vec3::new(-110.0, 50.0, -80.0)),
            ("RTOE", Vec3::new(-120.0, 40.0, 130.0)),
        ]
    }

    fn recording(points: &[(&str, Vec3)]) -> Recording {
        Recording::new(
            Hz(100.0),
            points.iter().map(|(l, _)| format!("Subject:{l}")).collect(),
            points.iter().map(|(_, p)| *p).collect(),
            SourceMeta::new(Format::C3d),
        )
        .unwrap()
    }

    #[test]
    fn names_all_build_and_unknown_names_list_them() {
        for name in NAMES {
            assert_eq!(by_name(name).unwrap().name, *name);
        }
        let err = by_name("helen-hayes").unwrap_err();
        for name in NAMES {
            assert!(err.contains(name), "{err}");
        }
        assert!(err.contains("'helen-hayes'"), "{err}");
    }

    #[test]
    fn every_required_role_is_mapped() {
        for name in NAMES {
            let set = by_name(name).unwrap();
            for role in Role::ALL.into_iter().filter(|r| !r.is_optional()) {
                assert!(
                    set.source(role).is_some(),
                    "{name} leaves {} unmapped",
                    role.key()
                );
            }
        }
    }

    #[test]
    fn detect_picks_the_set_the_labels_belong_to() {
        let pig: Vec<String> = PIG.iter().map(|l| format!("Derrick:{l}")).collect();
        assert_eq!(detect(&pig).map(|s| s.name), Some("plug-in-gait".into()));
        let cmu: Vec<String> = PIG
            .iter()
            .map(|l| match *l {
                "LASI" => "LFWT",
                "RASI" => "RFWT",
                "LPSI" => "LBWT",
                "RPSI" => "RBWT",
                other => other,
            })
            .map(String::from)
            .collect();
        assert_eq!(detect(&cmu).map(|s| s.name), Some("cmu41".into()));
        let numbered: Vec<String> = (1..=32).map(|n| n.to_string()).collect();
        assert_eq!(detect(&numbered).map(|s| s.name), Some("paper32".into()));
        assert!(detect(&labels(&["LASI", "RASI", "LPSI"])).is_none());
    }

    #[test]
    fn a_missing_label_is_named() {
        let without: Vec<String> = PIG
            .iter()
            .filter(|l| **l != "RWRB")
            .map(|l| l.to_string())
            .collect();
        let err = plug_in_gait().resolve(&without).unwrap_err().to_string();
        assert!(err.contains("r_hand needs RWRB"), "{err}");
    }

    #[test]
    fn standing_pose_gives_left_x_up_y_waist_and_a_head_normal_up() {
        let rec = recording(&standing_pig());
        let roles = plug_in_gait().resolve(rec.labels()).unwrap().extract(&rec);
        let at = |r: Role| roles.at(Frame(0), r);
        let waist = WaistFrame::from_markers(
            at(Role::WaistBack),
            at(Role::WaistLeft),
            at(Role::WaistRight),
        )
        .unwrap();
        assert!(
            waist.rotation.row(0).dot(Vec3::X) > 0.95,
            "waist x points left"
        );
        assert!(
            waist.rotation.row(1).dot(Vec3::Y) > 0.95,
            "waist y points up"
        );
        let head = crate::body::angles::triangle_normal(
            at(Role::HeadLeft),
            at(Role::HeadRight),
            at(Role::HeadTop),
        )
        .unwrap();
        assert!(head.dot(Vec3::Y) > 0.95, "head normal {head} points up");
        let shoulder = crate::body::angles::triangle_normal(
            at(Role::RShoulder),
            at(Role::Chest),
            at(Role::ShoulderRef),
        )
        .unwrap();
        assert!(
            shoulder.z < -0.3 && shoulder.y < -0.3 && shoulder.x.abs() < 0.2,
            "shoulder normal {shoulder}"
        );
        // The collar line 12-6-8 is nearly straight across the body.
        let (r, c, l) = (at(Role::RShoulder), at(Role::Chest), at(Role::LShoulder));
        assert!((c - r).normalize().dot((l - c).normalize()) > 0.95);
        // The spine line 19-6 is nearly vertical.
        assert!(
            (at(Role::Chest) - at(Role::WaistBack))
                .normalize()
                .dot(Vec3::Y)
                > 0.95
        );
    }

    #[test]
    fn rigid_clusters_need_four_present_labels() {
        let rec = recording(&standing_pig());
        let clusters = rigid_clusters(rec.labels());
        assert_eq!(clusters.len(), 2, "pelvis and head: {clusters:?}");
        for cluster in &clusters {
            let names: Vec<&str> = cluster.iter().map(|&i| rec.labels()[i].as_str()).collect();
            assert!(
                names.iter().all(|n| n.contains("SI") || n.contains("HD")),
                "{names:?}"
            );
        }
        assert!(rigid_clusters(&labels(&["LFHD", "RFHD", "LBHD"])).is_empty());
    }
}
