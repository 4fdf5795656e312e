//! Marker-set presets, vertical axis, gap filling and filtering on real capture files
//! from `tests/data/real/` (labels from its expected.json; the ballet TRC read
//! here with a few lines of tab splitting, so that these tests do not wait for the
//! TRC and C3D readers).

use furi::angles::{joint_angle, triangle_normal};
use furi::body_frame::{BodyMotion, WaistFrame};
use furi::marker_set::{Role, presets};
use furi::recording::{Format, Recording, SourceMeta, UpAxis};
use furi::units::{Frame, FrameSpan, Frames, Hz};
use furi::{filter, gaps, vertical};
use glam::Vec3;
use std::path::PathBuf;

fn real_dir() -> PathBuf {
    crate::util::real_dir()
}

fn expected() -> serde_json::Value {
    let path = real_dir().join("expected.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn labels_of(file: &str) -> Vec<String> {
    expected()[file]["labels"]
        .as_array()
        .unwrap_or_else(|| panic!("{file} has no labels in expected.json"))
        .iter()
        .map(|l| l.as_str().unwrap().to_string())
        .collect()
}

/// The ballet take: 41 CMU markers, 100 frames at 30 Hz, millimetres, y up.
fn ballet() -> Recording {
    let path = real_dir().join("ballet_reduced.trc");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let lines: Vec<&str> = text.lines().collect();
    let labels: Vec<String> = lines[3]
        .split('\t')
        .skip(2)
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(String::from)
        .collect();
    let mut positions = Vec::new();
    for line in lines[5..].iter().filter(|l| !l.trim().is_empty()) {
        let values: Vec<f32> = line
            .split('\t')
            .skip(2)
            .take(3 * labels.len())
            .map(|v| v.trim().parse().unwrap())
            .collect();
        assert_eq!(values.len(), 3 * labels.len());
        positions.extend(values.chunks(3).map(|c| Vec3::new(c[0], c[1], c[2])));
    }
    Recording::new(Hz(30.0), labels, positions, SourceMeta::new(Format::Trc)).unwrap()
}

#[test]
fn real_label_lists_pick_the_preset_they_belong_to() {
    let pick = |file: &str| presets::detect(&labels_of(file)).map(|s| s.name);
    assert_eq!(
        pick("motive22_tennis_serve.c3d").as_deref(),
        Some("plug-in-gait")
    );
    assert_eq!(pick("ballet_reduced.trc").as_deref(), Some("cmu41"));
    // Lower body and trunk only, or other sets: no preset fits.
    for file in [
        "nexus18_walking_gaps.c3d",
        "c3dorg_sample01_Eb015pi.c3d",
        "art_human.c3d",
        "phoenix_dance1.c3d",
    ] {
        assert_eq!(pick(file), None, "{file}");
    }
}

#[test]
fn a_partial_plug_in_gait_file_names_what_is_missing() {
    let err = presets::plug_in_gait()
        .resolve(&labels_of("nexus18_walking_gaps.c3d"))
        .unwrap_err()
        .to_string();
    // Ten roles lack labels: the message names the twelve labels, not role by role.
    assert!(
        err.contains(
            "12 of its labels missing: LSHO, LELB, LWRA, LWRB, RSHO, RELB, RWRA, RWRB and 4 more (10 of 18 roles left empty)"
        ),
        "{err}"
    );
    assert!(!err.contains("LASI"), "the pelvis is there: {err}");
}

#[test]
fn real_files_have_their_rigid_clusters() {
    let motive = labels_of("motive22_tennis_serve.c3d");
    let names = |labels: &[String], cluster: &[usize]| -> Vec<String> {
        cluster
            .iter()
            .map(|&i| labels[i].rsplit(':').next().unwrap().to_string())
            .collect()
    };
    let clusters = presets::rigid_clusters(&motive);
    assert_eq!(clusters.len(), 2);
    let mut all: Vec<String> = clusters.iter().flat_map(|c| names(&motive, c)).collect();
    all.sort();
    assert_eq!(
        all,
        [
            "LASI", "LBHD", "LFHD", "LPSI", "RASI", "RBHD", "RFHD", "RPSI"
        ]
    );
    let ballet = labels_of("ballet_reduced.trc");
    let clusters = presets::rigid_clusters(&ballet);
    assert_eq!(clusters.len(), 2);
    assert!(
        clusters
            .iter()
            .any(|c| names(&ballet, c).contains(&"LBWT".to_string()))
    );
}

#[test]
fn ballet_is_y_up_by_both_rules() {
    let rec = ballet();
    let set = presets::detect(rec.labels())
        .unwrap()
        .resolve(rec.labels())
        .unwrap();
    let standing = FrameSpan::new(Frame(0), Frame(15));
    let found = vertical::detect_up(&rec, &set, standing).unwrap();
    assert_eq!(found.up, UpAxis::Y, "{}", found.describe());
    assert!(
        found.height_mm > 1300.0 && found.height_mm < 1700.0,
        "{}",
        found.describe()
    );
    let guess = vertical::detect_up_label_free(&rec).unwrap();
    assert_eq!(guess.up, UpAxis::Y, "{}", guess.describe());
}

#[test]
fn cmu_roles_on_the_ballet_take_point_the_documented_ways() {
    let rec = ballet();
    let roles = presets::cmu41()
        .resolve(rec.labels())
        .unwrap()
        .extract(&rec);
    let mut knees = Vec::new();
    for f in 0..roles.frame_count() {
        let at = |r: Role| roles.at(Frame(f), r);
        let waist = WaistFrame::from_markers(
            at(Role::WaistBack),
            at(Role::WaistLeft),
            at(Role::WaistRight),
        )
        .unwrap();
        assert!(
            waist.rotation.row(1).dot(Vec3::Y) > 0.95,
            "frame {f}: waist y {}",
            waist.rotation.row(1)
        );
        // x points to the dancer's left: from the right shoulder towards the left one.
        let across = at(Role::LShoulder) - at(Role::RShoulder);
        assert!(
            waist.rotation.row(0).dot(across.normalize()) > 0.7,
            "frame {f}"
        );
        let head =
            triangle_normal(at(Role::HeadLeft), at(Role::HeadRight), at(Role::HeadTop)).unwrap();
        assert!(head.dot(Vec3::Y) > 0.9, "frame {f}: head normal {head}");
        knees.push(joint_angle(at(Role::RFoot), at(Role::RKnee), at(Role::WaistRight)).unwrap());
        knees.push(joint_angle(at(Role::LFoot), at(Role::LKnee), at(Role::WaistLeft)).unwrap());
    }
    assert!(
        knees.iter().all(|k| (90.0..=180.0).contains(k)),
        "{knees:?}"
    );
    // The corrected body frame can be built from the first half second.
    let motion = BodyMotion::new(roles, FrameSpan::new(Frame(0), Frame(15))).unwrap();
    assert!(motion.waist_gaps.is_empty());
}

#[test]
fn ballet_gaps_are_refilled_from_the_pelvis_and_by_spline() {
    let original = ballet();
    let mut rec = original.clone();
    let lbwt = rec.labels().iter().position(|l| l == "LBWT").unwrap();
    let lelb = rec.labels().iter().position(|l| l == "LELB").unwrap();
    for (m, frames) in [(lbwt, 30..60), (lelb, 40..44)] {
        let mut t = rec.trajectory(m);
        t[frames].fill(Vec3::NAN);
        rec.set_trajectory(m, &t);
    }
    let clusters = presets::rigid_clusters(rec.labels());
    let report = gaps::fill_gaps(&mut rec, Frames(6), &clusters);
    assert_eq!(report.len(), 2);
    assert_eq!(
        (report[0].label.as_str(), report[0].rigid, report[0].spline),
        ("LELB", 0, 4)
    );
    assert_eq!(
        (report[1].label.as_str(), report[1].rigid, report[1].spline),
        ("LBWT", 30, 0)
    );
    // The CMU waist markers sit on a belt, nearly rigid.
    let pelvis_error = (30..60)
        .map(|f| {
            (rec.point(Frame(f), lbwt).unwrap() - original.point(Frame(f), lbwt).unwrap()).length()
        })
        .fold(0.0, f32::max);
    assert!(pelvis_error < 2.0, "pelvis error {pelvis_error} mm");
    let elbow_error = (40..44)
        .map(|f| {
            (rec.point(Frame(f), lelb).unwrap() - original.point(Frame(f), lelb).unwrap()).length()
        })
        .fold(0.0, f32::max);
    assert!(
        elbow_error < 20.0,
        "elbow error {elbow_error} mm over 4 frames at 30 Hz"
    );
}

#[test]
fn ballet_filters_to_finite_values_near_the_raw_ones() {
    let original = ballet();
    let mut rec = original.clone();
    let text = filter::lowpass(&mut rec, Hz(6.0)).unwrap();
    assert!(text.contains("4th order zero-lag"), "{text}");
    let worst = original
        .positions()
        .iter()
        .zip(rec.positions())
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f32::max);
    assert!(
        worst.is_finite() && worst < 25.0,
        "largest change {worst} mm"
    );
    assert!(
        filter::lowpass(&mut rec, Hz(15.0))
            .unwrap_err()
            .to_string()
            .contains("Nyquist")
    );
}
