//! Qualisys TSV and BVH, end to end: every variant of tests/data reads, is chosen
//! from its content, shows its header in `furi info`, converts to CSV, TRC and C3D
//! and reads back; a BVH skeleton's joints come out where forward kinematics puts
//! them, whatever its rotation order and naming, and its virtual waist and head make
//! body frames and angles work; a sample session as QTM TSV is analysed as its CSV.
//! `furi convert --to c3d` of the real C3D files reads back to the values of their
//! expected.json (ezc3d's).

use furi::marker_set::presets;
use furi::readers;
use furi::recording::{Format, Recording};
use furi::units::Frame;
use glam::Vec3;
use std::path::{Path, PathBuf};

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

fn read(path: &str) -> Recording {
    readers::read_path(&data(path)).unwrap_or_else(|e| panic!("{e}"))
}

const TSV_VARIANTS: [&str; 4] = [
    "qualisys/qtm_frame_time_header.tsv",
    "qualisys/qtm_types_per_frame.tsv",
    "qualisys/qtm_frame_time_no_header.tsv",
    "qualisys/qtm_coordinates_only.tsv",
];

#[test]
fn every_tsv_variant_reads_to_the_sample_it_was_made_from() {
    let sample =
        readers::read_path(&crate::util::samples().join("sessions/fuji_musume/s1_take1.csv"))
            .unwrap();
    for name in TSV_VARIANTS {
        let rec = read(name);
        assert_eq!(rec.meta.format, Format::QualisysTsv, "{name}");
        assert_eq!(rec.labels(), sample.labels(), "{name}");
        assert_eq!(rec.rate().0, 60.0, "{name}");
        assert_eq!(rec.frame_count(), 40, "{name}");
        // QTM's z-up frame: (x, y, z) of the sample is (y, z, x) in the file.
        for f in 0..40 {
            for (m, (p, q)) in rec
                .frame_points(Frame(f))
                .iter()
                .zip(sample.frame_points(Frame(f)))
                .enumerate()
            {
                let back = Vec3::new(p.y, p.z, p.x);
                assert!(
                    back.is_nan() && q.is_nan() || back == *q,
                    "{name}: frame {f} marker {m}: {back} against {q}"
                );
            }
        }
        assert!(
            rec.meta
                .facts
                .iter()
                .any(|(k, v)| k == "no_of_cameras" && v == "12")
        );
    }
}

#[test]
fn six_dof_and_skeleton_exports_are_refused_by_the_binary_in_one_line() {
    for (name, says) in [
        ("qualisys/qtm_6dof.tsv", "6DOF (rigid body) export"),
        ("qualisys/qtm_skeleton.tsv", "skeleton export"),
    ] {
        let out = crate::util::furi()
            .arg("info")
            .arg(data(name))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(says) && err.lines().count() == 1,
            "{name}: {err}"
        );
        assert!(err.starts_with("furi: ") && err.contains(name), "{err}");
    }
}

#[test]
fn info_shows_the_tsv_header_facts_and_the_standing_pose_finds_z_up() {
    let text = String::from_utf8(crate::util::stdout_of(
        crate::util::furi().arg("info").arg(data(TSV_VARIANTS[0])),
    ))
    .unwrap();
    for wanted in [
        "qualisys-tsv",
        "Qualisys Track Manager",
        "no of cameras",
        "2024-03-18, 14:02:51.120 5321.40219876",
        "trajectory types",
        "+z (standing pose",
        "paper32",
    ] {
        assert!(text.contains(wanted), "{wanted}: {text}");
    }
    let json = crate::util::json_of(
        crate::util::furi()
            .args(["info", "--json"])
            .arg(data(TSV_VARIANTS[1])),
    );
    assert_eq!(
        json["header"]["columns"],
        "Frame, Time, X Y Z and type per marker"
    );
    assert_eq!(json["header"]["events"], "1");
}

/// A sample session written as QTM TSV (z up, 0.000 for gaps) in `dir`.
fn as_qtm_tsv(rec: &Recording, dir: &Path, name: &str) -> PathBuf {
    use std::fmt::Write as _;
    let mut text = String::new();
    let _ = writeln!(text, "NO_OF_FRAMES\t{}", rec.frame_count());
    let _ = writeln!(
        text,
        "NO_OF_CAMERAS\t8\nNO_OF_MARKERS\t{}",
        rec.marker_count()
    );
    let _ = writeln!(
        text,
        "FREQUENCY\t{}\nNO_OF_ANALOG\t0\nANALOG_FREQUENCY\t0",
        rec.rate().0
    );
    let _ = writeln!(
        text,
        "DESCRIPTION\t--\nTIME_STAMP\t2024-01-01, 10:00:00\nDATA_INCLUDED\t3D"
    );
    let _ = writeln!(text, "MARKER_NAMES\t{}", rec.labels().join("\t"));
    for f in 0..rec.frame_count() {
        let cells: Vec<String> = rec
            .frame_points(Frame(f))
            .iter()
            .map(|p| {
                if p.is_nan() {
                    "0.000\t0.000\t0.000".into()
                } else {
                    format!("{:.3}\t{:.3}\t{:.3}", p.z, p.x, p.y)
                }
            })
            .collect();
        let _ = writeln!(
            text,
            "{}\t{:.5}\t{}",
            f + 1,
            f as f64 / rec.rate().0,
            cells.join("\t")
        );
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_session_as_qtm_tsv_is_analysed_as_its_csv() {
    let (session, story_dir) = crate::util::first_session();
    let rec = readers::read_path(&session).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let tsv = as_qtm_tsv(&rec, dir.path(), "take.tsv");
    let analyse = |path: &Path| {
        crate::util::json_of(
            crate::util::furi()
                .args(["analyze", "--json", "--teacher"])
                .arg(&story_dir)
                .arg(path),
        )
    };
    let (from_csv, from_tsv) = (analyse(&session), analyse(&tsv));
    assert_eq!(from_tsv["session"]["format"], "qualisys-tsv");
    assert_eq!(from_tsv["session"]["up"], "+z");
    for (a, b) in from_csv["furi"]
        .as_array()
        .unwrap()
        .iter()
        .zip(from_tsv["furi"].as_array().unwrap())
    {
        assert_eq!(a["name"], b["name"]);
        assert_eq!(a["present"], b["present"]);
        assert_eq!(a["start_frame"], b["start_frame"], "{}", a["name"]);
        assert_eq!(a["end_frame"], b["end_frame"], "{}", a["name"]);
        let (sa, sb) = (a["score"].as_f64().unwrap(), b["score"].as_f64().unwrap());
        assert!((sa - sb).abs() < 0.5, "{}: {sa} against {sb}", a["name"]);
    }
}

/// (file, naming, preset, rate, unit) of each BVH fixture.
const BVH: [(&str, &str, &str, f64, &str); 4] = [
    ("bvh/cmu_zyx.bvh", "CMU/MotionBuilder", "bvh", 120.0, "cm"),
    (
        "bvh/xsens_zxy_crlf.bvh",
        "Xsens MVN",
        "bvh-xsens",
        60.0,
        "cm",
    ),
    (
        "bvh/neuron_yxz_displacement.bvh",
        "Perception Neuron",
        "bvh-neuron",
        60.0,
        "cm",
    ),
    (
        "bvh/rokoko_xyz_metres.bvh",
        "Rokoko",
        "bvh-rokoko",
        100.0,
        "m",
    ),
];

fn fact<'a>(rec: &'a Recording, key: &str) -> &'a str {
    rec.meta
        .facts
        .iter()
        .find(|(k, _)| k == key)
        .map_or("", |(_, v)| v.as_str())
}

fn joint(rec: &Recording, f: usize, label: &str) -> Vec3 {
    let m = rec
        .marker_index(label)
        .unwrap_or_else(|| panic!("no {label}"));
    rec.point(Frame(f), m).unwrap()
}

#[test]
fn every_bvh_naming_is_recognised_and_its_preset_chosen() {
    for (name, naming, preset, rate, unit) in BVH {
        let rec = read(name);
        assert_eq!(rec.meta.format, Format::Bvh, "{name}");
        assert_eq!(fact(&rec, "joint_naming"), naming, "{name}");
        assert_eq!(rec.rate().0, rate, "{name}");
        assert_eq!(rec.meta.units.name(), unit, "{name}");
        let set = presets::detect(rec.labels()).unwrap_or_else(|| panic!("{name}: no preset"));
        assert_eq!(set.name, preset, "{name}");
    }
}

#[test]
fn joints_are_where_forward_kinematics_puts_them_in_every_rotation_order() {
    // Rest (frame 0): the right elbow at hips + spine + thorax + chest + clavicle +
    // upper arm, all OFFSETs of the skeleton (cm), in mm.
    let cmu = read(BVH[0].0);
    let elbow = joint(&cmu, 0, "RightForeArm");
    assert!(
        (elbow - Vec3::new(-450.0, 1400.0, 0.0)).length() < 1e-3,
        "{elbow}"
    );
    // At 1 s every file holds the same pose: the right elbow bent to 90 degrees, the
    // left arm 70 degrees down, the knees bent, the hips turned 30 degrees, walked
    // 8 cm forward. The four files differ in naming, rotation order, rate, unit and
    // whether every joint has position channels.
    let at_one_second = |rec: &Recording| rec.rate().frames_in(furi::units::Seconds(1.0)).0;
    let roles = [
        ["RightForeArm", "RightElbow", "RightForeArm", "RightForeArm"],
        ["RightHand", "RightWrist", "RightHand", "RightHand"],
        ["LeftHand", "LeftWrist", "LeftHand", "LeftHand"],
        ["LeftLeg", "LeftKnee", "LeftLeg", "LeftShin"],
        ["Head_end", "Head_end", "Head_end", "Head_end"],
    ];
    let recs: Vec<Recording> = BVH.iter().map(|(name, ..)| read(name)).collect();
    for role in roles {
        let reference = joint(&recs[0], at_one_second(&recs[0]), role[0]);
        for (k, rec) in recs.iter().enumerate().skip(1) {
            let p = joint(rec, at_one_second(rec), role[k]);
            assert!(
                (p - reference).length() < 0.05,
                "{}: {} at {p}, {} at {reference}",
                BVH[k].0,
                role[k],
                role[0]
            );
        }
    }
    let (s, e, w) = (
        joint(&cmu, 120, "RightArm"),
        joint(&cmu, 120, "RightForeArm"),
        joint(&cmu, 120, "RightHand"),
    );
    let angle = (s - e).angle_between(w - e).to_degrees();
    assert!((angle - 90.0).abs() < 1e-3, "{angle}");
}

#[test]
fn the_virtual_waist_gives_body_frames_and_the_angles_of_the_skeleton() {
    for (name, ..) in BVH {
        let out = crate::util::stdout_of(
            crate::util::furi()
                .args(["angles", "--csv"])
                .arg(data(name)),
        );
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
        let column = |n: &str| {
            let i = header.iter().position(|h| *h == n).unwrap();
            last[i]
                .parse::<f64>()
                .unwrap_or_else(|_| panic!("{name}: {n} is '{}'", last[i]))
        };
        // The joint angles of the skeleton: the right elbow at 90, the left straight,
        // the knees bent by 20 degrees (160).
        assert!(
            (column("r_elbow") - 90.0).abs() < 0.5,
            "{name}: {}",
            column("r_elbow")
        );
        assert!(
            (column("l_elbow") - 180.0).abs() < 0.5,
            "{name}: {}",
            column("l_elbow")
        );
        // The posture line 19-4 stands up in the body frame.
        assert!(
            column("kamae_elev") > 60.0,
            "{name}: {}",
            column("kamae_elev")
        );
    }
}

#[test]
fn info_shows_the_skeleton() {
    let text = String::from_utf8(crate::util::stdout_of(
        crate::util::furi().arg("info").arg(data(BVH[1].0)),
    ))
    .unwrap();
    for wanted in [
        "bvh",
        "joint naming",
        "Xsens MVN",
        "rotation orders",
        "ZXY",
        "bvh-xsens",
        "+y",
    ] {
        assert!(text.contains(wanted), "{wanted}: {text}");
    }
}

fn same_within(a: &Recording, b: &Recording, tolerance: f32, what: &str) {
    assert_eq!(a.labels(), b.labels(), "{what}");
    assert_eq!(a.rate(), b.rate(), "{what}");
    assert_eq!(a.frame_count(), b.frame_count(), "{what}");
    for (p, q) in a.positions().iter().zip(b.positions()) {
        assert!(
            p.is_nan() && q.is_nan() || (*p - *q).abs().max_element() <= tolerance,
            "{what}: {p} against {q}"
        );
    }
}

#[test]
fn tsv_and_bvh_convert_to_csv_trc_and_c3d_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    for name in [TSV_VARIANTS[1], BVH[0].0, BVH[3].0] {
        let original = read(name);
        for (to, tolerance) in [("csv", 0.0051), ("trc", 0.0), ("c3d", 0.0)] {
            let out = dir.path().join(format!("out.{to}"));
            crate::util::stdout_of(
                crate::util::furi()
                    .arg("convert")
                    .arg(data(name))
                    .args(["--to", to, "-o"])
                    .arg(&out),
            );
            let back = readers::read_path(&out).unwrap();
            // CSV is written y up, as furi CSV is read; TRC and C3D keep the axes.
            let expected = if to == "csv" {
                original.clone().to_y_up(info_up(&data(name)))
            } else {
                original.clone()
            };
            same_within(&back, &expected, tolerance, &format!("{name} as {to}"));
        }
    }
}

/// The vertical axis `furi info` finds for a file.
fn info_up(file: &Path) -> furi::recording::UpAxis {
    let out = crate::util::stdout_of(crate::util::furi().arg("info").arg(file).arg("--json"));
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    v["up"].as_str().unwrap().parse().unwrap()
}

fn real_dir() -> PathBuf {
    crate::util::real_dir()
}

#[test]
fn real_c3d_files_converted_to_c3d_read_back_to_their_expected_values() {
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(real_dir().join("expected.json")).unwrap())
            .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for (name, want) in expected.as_object().unwrap() {
        if !name.ends_with(".c3d") || want.get("samples").is_none() {
            continue;
        }
        let original = readers::read_path(&real_dir().join(name)).unwrap();
        let out = dir.path().join("out.c3d");
        crate::util::stdout_of(
            crate::util::furi()
                .arg("convert")
                .arg(real_dir().join(name))
                .args(["--to", "c3d", "-o"])
                .arg(&out),
        );
        let back = readers::read_bytes(&std::fs::read(&out).unwrap(), Some("c3d".into())).unwrap();
        // Labels lose their subject prefix on conversion (as for CSV).
        let bare = readers::without_subject_prefixes(&original);
        same_within(&back, &bare, 0.0, name);
        let to_mm = original.meta.units.to_mm();
        for sample in want["samples"].as_array().unwrap() {
            let frame = sample["frame"].as_u64().unwrap() as usize;
            let point = sample["point"].as_u64().unwrap() as usize;
            // `null` where the sample is missing.
            let xyz: Vec<f64> = sample["xyz"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|v| v.as_f64())
                .collect();
            let got = back.point(Frame(frame), point);
            match (got, xyz.len()) {
                (Some(p), 3) => {
                    for (g, w) in [p.x, p.y, p.z].iter().zip(&xyz) {
                        let w = w * f64::from(to_mm);
                        assert!(
                            (f64::from(*g) - w).abs() <= 5.1e-4 * f64::from(to_mm) + 1e-6 * w.abs(),
                            "{name}: {sample}: {p}"
                        );
                    }
                }
                (None, 0) => {}
                other => panic!("{name}: {sample}: {other:?}"),
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "{checked} C3D files");
}

#[test]
fn the_watcher_and_teacher_folders_take_tsv_and_bvh() {
    for name in ["take.tsv", "take.BVH", "take.csv", "take.trc", "take.c3d"] {
        assert!(furi::story::is_marker_file(Path::new(name)), "{name}");
    }
    assert!(!furi::story::is_marker_file(Path::new("take.tsv.part")));
    let layout = furi::app::layout::CaptureLayout::new(Path::new("/cap"));
    for name in ["take.tsv", "take.bvh"] {
        assert!(
            matches!(
                layout.classify(&Path::new("/cap/sessions").join(name), false),
                furi::app::layout::Kind::Session { .. }
            ),
            "{name}"
        );
    }
}

#[test]
fn tsv_and_bvh_are_detected_by_content_whatever_their_name() {
    let dir = tempfile::tempdir().unwrap();
    for (name, format) in [
        (TSV_VARIANTS[0], Format::QualisysTsv),
        (TSV_VARIANTS[3], Format::QualisysTsv),
        (BVH[1].0, Format::Bvh),
    ] {
        let copy = dir.path().join("renamed.csv");
        std::fs::copy(data(name), &copy).unwrap();
        let rec = readers::read_path(&copy).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(rec.meta.format, format, "{name}");
    }
}
