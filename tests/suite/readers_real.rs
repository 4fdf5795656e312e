//! Every real capture file in `tests/data/real/` is read and checked against
//! `expected.json` there (values taken with independent readers: ezc3d for C3D,
//! plain text parsing for TRC).
//!
//! How expected.json states its values: positions in the file's own units (so
//! Motive's C3D is in metres), rounded to 3 or 4 decimals; frame indices count from
//! 0 in stored order; C3D `first_frame` is ezc3d's, which counts from 0, where the
//! C3D header (and `meta.first_frame`) counts from 1.

use furi::readers::{self, ReadOptions};
use furi::recording::Recording;
use furi::units::Frame;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The folder of real files. Its absence is a failure, not a skip: these tests are
/// the only check of the readers on real exports.
fn real_dir() -> PathBuf {
    crate::util::real_dir()
}

fn expected() -> serde_json::Map<String, Value> {
    let path = real_dir().join("expected.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match serde_json::from_str(&text) {
        Ok(Value::Object(map)) => map,
        other => panic!("{}: not a JSON object: {other:?}", path.display()),
    }
}

fn read(name: &str) -> Recording {
    let path = real_dir().join(name);
    readers::read_path(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// expected.json's format names, as furi names them.
fn format_name(expected: &str) -> &str {
    match expected {
        "vicon-nexus-csv" => "vicon-csv",
        other => other,
    }
}

fn close(actual: f64, expected: f64) -> bool {
    // expected.json rounds to 3 decimals (4 for TRC); f32 storage adds ~1e-7 relative.
    (actual - expected).abs() <= 5.1e-4 + 1e-6 * expected.abs()
}

/// Checks one file against its entry; returns what disagrees.
fn check_file(name: &str, want: &Value) -> Vec<String> {
    let mut problems = Vec::new();
    let mut fail = |m: String| problems.push(format!("{name}: {m}"));
    let path = real_dir().join(name);
    let rec = match readers::read_path(&path) {
        Ok(rec) => rec,
        Err(e) => return vec![format!("{name}: not read: {e}")],
    };
    if let Some(f) = want["format"].as_str()
        && rec.meta.format.name() != format_name(f)
    {
        fail(format!("format {} instead of {f}", rec.meta.format));
    }
    if want.get("same_as").is_some() {
        // Checked point for point against its twin in its own test.
        return problems;
    }
    let frames = want["frames"].as_u64().unwrap_or(0) as usize;
    if rec.frame_count() != frames {
        fail(format!("{} frames instead of {frames}", rec.frame_count()));
    }
    let rate = want["rate_hz"].as_f64().unwrap_or(f64::NAN);
    if (rec.rate().0 - rate).abs() > 1e-9 * rate {
        fail(format!("rate {} instead of {rate}", rec.rate().0));
    }
    let points = want["points"].as_u64().unwrap_or(0) as usize;
    if rec.marker_count() != points {
        fail(format!("{} points instead of {points}", rec.marker_count()));
    }
    let labels: Vec<&str> = want["labels"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .collect();
    if rec.labels() != labels.as_slice() {
        fail(format!("labels {:?} instead of {labels:?}", rec.labels()));
    }
    let units = want["units"].as_str().unwrap_or("?");
    if rec.meta.units.name() != units {
        fail(format!(
            "units {} instead of {units}",
            rec.meta.units.name()
        ));
    }
    if let Some(missing) = want.get("missing_samples").and_then(Value::as_u64) {
        let total: usize = rec.missing_per_marker().iter().sum();
        if total as u64 != missing {
            fail(format!("{total} missing samples instead of {missing}"));
        }
    }
    if let Some(first) = want.get("first_frame").and_then(Value::as_i64)
        && rec.meta.first_frame != first + 1
    {
        fail(format!(
            "first frame {} instead of {} (ezc3d's {first} + 1)",
            rec.meta.first_frame,
            first + 1
        ));
    }
    for (key, what) in [
        ("header_frames", "NumFrames"),
        ("header_markers", "NumMarkers"),
    ] {
        let Some(claimed) = want
            .get(key)
            .and_then(Value::as_str)
            .and_then(|s| s.trim().parse::<usize>().ok())
        else {
            continue;
        };
        let actual = if key == "header_frames" {
            frames
        } else {
            points
        };
        let warned = rec
            .meta
            .warnings
            .iter()
            .any(|w| w.contains(what) && w.contains(&claimed.to_string()));
        if (claimed != actual) != warned {
            fail(format!(
                "{what} {claimed} vs {actual} in the data, but warnings are {:?}",
                rec.meta.warnings
            ));
        }
    }
    let to_file_units = 1.0 / f64::from(rec.meta.units.to_mm());
    for sample in want["samples"].as_array().into_iter().flatten() {
        let point = sample["point"].as_u64().unwrap_or(u64::MAX) as usize;
        let frame = sample["frame"].as_u64().unwrap_or(u64::MAX) as usize;
        if point >= rec.marker_count() || frame >= rec.frame_count() {
            fail(format!(
                "sample at point {point} frame {frame} is outside the recording"
            ));
            continue;
        }
        if rec.labels().get(point).map(String::as_str) != sample["label"].as_str() {
            fail(format!(
                "point {point} is {:?}, not {}",
                rec.labels().get(point),
                sample["label"]
            ));
        }
        let got = rec.point(Frame(frame), point);
        match (sample["xyz"].as_array(), got) {
            (None, None) => {}
            (None, Some(p)) => fail(format!(
                "point {point} frame {frame}: {p} where expected missing"
            )),
            (Some(_), None) => fail(format!(
                "point {point} frame {frame}: missing, expected {}",
                sample["xyz"]
            )),
            (Some(xyz), Some(p)) => {
                let want: Vec<f64> = xyz.iter().filter_map(Value::as_f64).collect();
                let got = [p.x, p.y, p.z].map(|v| f64::from(v) * to_file_units);
                if want.len() != 3 || !got.iter().zip(&want).all(|(g, w)| close(*g, *w)) {
                    fail(format!(
                        "point {point} frame {frame}: {got:?} instead of {want:?}"
                    ));
                }
            }
        }
    }
    problems
}

#[test]
fn every_real_file_is_read_as_its_independent_reader_reads_it() {
    let expected = expected();
    let mut files: Vec<String> = std::fs::read_dir(real_dir())
        .expect("the real files folder is readable")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "README.md" && n != "expected.json")
        .collect();
    files.sort();
    assert!(
        files.len() >= 17,
        "only {} real files: {files:?}",
        files.len()
    );
    let mut problems = Vec::new();
    for name in &files {
        match expected.get(name) {
            Some(want) => problems.extend(check_file(name, want)),
            None => problems.push(format!("{name}: no entry in expected.json")),
        }
    }
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// Largest coordinate difference between two recordings of the same trial, after
/// checking that they have the same shape and the same samples missing.
fn max_difference(a: &Recording, b: &Recording, what: &str) -> f32 {
    assert_eq!(a.labels(), b.labels(), "{what}: labels");
    assert_eq!(a.frame_count(), b.frame_count(), "{what}: frames");
    assert_eq!(a.rate(), b.rate(), "{what}: rate");
    let mut worst = 0.0f32;
    for (i, (p, q)) in a.positions().iter().zip(b.positions()).enumerate() {
        assert_eq!(
            p.is_finite(),
            q.is_finite(),
            "{what}: sample {i} missing in only one ({p} vs {q})"
        );
        if p.is_finite() {
            worst = worst.max((*p - *q).abs().max_element());
        }
    }
    worst
}

#[test]
fn the_six_c3d_org_processor_variants_agree() {
    let reference = read("c3dorg_sample01_Eb015pi.c3d");
    for variant in ["pr", "vi", "vr", "si", "sr"] {
        let name = format!("c3dorg_sample01_Eb015{variant}.c3d");
        let other = read(&name);
        let worst = max_difference(&reference, &other, &name);
        // Integer storage is in steps of the 0.083 mm scale; the float files hold the same values.
        assert!(
            worst < 1e-3,
            "{name}: differs from the Intel integer file by {worst} mm"
        );
    }
}

#[test]
fn the_nexus_c3d_and_its_csv_export_agree_point_for_point() {
    let c3d = read("nexus24_trial.c3d");
    let csv = read("nexus24_trial.csv");
    let worst = max_difference(&c3d, &csv, "nexus24_trial");
    // The CSV prints 6 significant digits: 0.005 mm at a metre.
    assert!(
        worst < 0.006,
        "the CSV differs from the C3D by up to {worst} mm"
    );
    assert_eq!(csv.meta.first_frame, c3d.meta.first_frame);
    // Nexus writes Z up, in both formats.
    assert_eq!(c3d.meta.declared_up, Some(furi::recording::UpAxis::Z));
    assert_eq!(csv.meta.declared_up, Some(furi::recording::UpAxis::Z));
    assert_eq!(read("phoenix_dance1.c3d").meta.declared_up, None);
    assert_eq!(
        c3d.meta.producer.as_deref(),
        Some("Vicon Nexus 2.4.0.91647h")
    );
}

#[test]
fn producers_units_and_stored_labels_are_reported() {
    let motive = read("motive22_tennis_serve.c3d");
    assert_eq!(
        motive.meta.producer.as_deref(),
        Some("OptiTrack Motive 2.2.0 Final")
    );
    assert_eq!(motive.meta.units.name(), "m");
    assert_eq!(
        motive.labels()[0],
        "Derrick:C7",
        "labels are kept as stored"
    );
    // Converted to millimetres: the first sample is -0.372 m in expected.json.
    let p = motive.point(Frame(0), 0).expect("a sample");
    assert!((p.x + 372.0).abs() < 0.6, "{p}");
    let nexus18 = read("nexus18_walking_gaps.c3d");
    assert_eq!(
        nexus18.meta.producer.as_deref(),
        Some("Vicon Nexus 1.8.2.49787h")
    );
    let phoenix = read("phoenix_dance1.c3d");
    assert_eq!(phoenix.meta.producer, None);
    // Its POINT:DATA_START (1) and POINT:FRAMES (499) are stale; the header wins, and says so.
    let warnings = phoenix.meta.warnings.join(" | ");
    assert!(warnings.contains("POINT:DATA_START is 1"), "{warnings}");
    assert!(warnings.contains("POINT:FRAMES is 499"), "{warnings}");
}

#[test]
fn the_exact_zeros_option_only_adds_missing_samples() {
    let path = real_dir().join("nexus18_walking_gaps.c3d");
    let plain = readers::read_path(&path).unwrap();
    let zeros = readers::read_path_with(
        &path,
        &ReadOptions {
            zeros_missing: true,
        },
    )
    .unwrap();
    let plain_missing: usize = plain.missing_per_marker().iter().sum();
    let zeros_missing: usize = zeros.missing_per_marker().iter().sum();
    assert!(zeros_missing >= plain_missing);
    for (p, q) in plain.positions().iter().zip(zeros.positions()) {
        assert!(p == q || (q.is_nan() && (p.is_nan() || *p == glam::Vec3::ZERO)));
    }
}

#[test]
fn a_copy_of_a_real_file_is_detected_by_content_whatever_its_name() {
    let dir = tempfile::tempdir().unwrap();
    for (name, format) in [
        ("ballet_reduced.trc", "trc"),
        ("nexus24_trial.csv", "vicon-csv"),
        ("art_human.c3d", "c3d"),
    ] {
        let copy = dir.path().join("renamed.dat");
        std::fs::copy(real_dir().join(name), &copy).unwrap();
        let rec = readers::read_path(Path::new(&copy)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(rec.meta.format.name(), format, "{name}");
    }
}
