//! `furi info` and `furi convert`, run as the built binary on real files.

use furi::readers;
use furi::recording::Recording;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn real(name: &str) -> PathBuf {
    crate::util::real(name)
}

fn furi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_furi"))
        .args(args)
        .output()
        .expect("the furi binary runs")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn info_json(args: &[&str]) -> Value {
    let out = furi(args);
    assert!(
        out.status.success(),
        "furi {args:?} failed: {}",
        stderr(&out)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", stdout(&out)))
}

#[test]
fn info_json_has_the_contract_keys_with_the_files_values() {
    let file = real("nexus24_trial.c3d");
    let info = info_json(&["info", "--json", file.to_str().unwrap()]);
    for key in [
        "format",
        "rate_hz",
        "frames",
        "labels",
        "units",
        "up",
        "producer",
        "duration_s",
        "missing",
        "warnings",
    ] {
        assert!(info.get(key).is_some(), "no '{key}' in {info}");
    }
    assert_eq!(info["format"], "c3d");
    assert_eq!(info["rate_hz"], 100.0);
    assert_eq!(info["frames"], 580);
    assert_eq!(info["duration_s"], 5.8);
    assert_eq!(info["units"], "mm");
    assert_eq!(info["up"], "+z");
    assert_eq!(info["producer"], "Vicon Nexus 2.4.0.91647h");
    let labels = info["labels"].as_array().unwrap();
    assert_eq!(labels.len(), 51);
    assert_eq!(labels[0], "boite:gauche_ext");
    let missing: u64 = info["missing"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["samples"].as_u64().unwrap())
        .sum();
    assert_eq!(missing, 305);
    assert_eq!(info["missing_total"], 305);
}

#[test]
fn info_reports_metres_the_declared_axis_and_up_given_by_flag() {
    let motive = real("motive22_tennis_serve.c3d");
    let info = info_json(&["info", "--json", motive.to_str().unwrap()]);
    assert_eq!(info["units"], "m");
    assert_eq!(info["producer"], "OptiTrack Motive 2.2.0 Final");
    // A preset fits its Plug-in Gait labels, so the standing pose decides.
    assert_eq!(info["up"], "+z");
    assert!(
        info["up_source"]
            .as_str()
            .unwrap()
            .starts_with("standing pose"),
        "{info}"
    );
    let ballet = real("ballet_reduced.trc");
    let info = info_json(&["info", "--json", ballet.to_str().unwrap()]);
    assert_eq!(info["up"], "+y");
    let csv = real("nexus24_trial.csv");
    let info = info_json(&["info", "--json", csv.to_str().unwrap()]);
    assert_eq!(info["format"], "vicon-csv");
    assert_eq!(info["up"], "+z");
    assert_eq!(info["up_source"], "declared by the file (Vicon Nexus)");
    let phoenix = real("phoenix_dance1.c3d");
    let info = info_json(&["info", "--json", "--up", "x", phoenix.to_str().unwrap()]);
    assert_eq!(info["up"], "+x");
    assert_eq!(info["up_source"], "--up");
    assert_eq!(info["first_frame"], 2);
    assert_eq!(info["warnings"].as_array().unwrap().len(), 2);
}

#[test]
fn info_prints_an_aligned_block() {
    let file = real("pyomeca_comma.trc");
    let out = furi(&["info", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    for line in [
        "format      trc",
        "rate        100 Hz",
        "frames      93 ",
        "units       mm",
        "markers     51",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(line)),
            "no line '{line}' in:\n{text}"
        );
    }
    assert!(
        text.contains("header NumFrames is 652 but the file holds 93 frames"),
        "{text}"
    );
    // Every marker is listed, its count in one column.
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("  ") && l.ends_with('%'))
        .collect();
    assert_eq!(rows.len(), 51, "{text}");
    let column = rows[0].find('%');
    assert!(rows.iter().all(|r| r.find('%') == column), "{text}");
}

/// The vertical axis `furi info` finds for a file.
fn info_up(file: &Path) -> furi::recording::UpAxis {
    let out = furi(&["info", file.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["up"].as_str().unwrap().parse().unwrap()
}

/// What `furi convert` writes for `file`: its recording turned to y up (furi CSV is
/// read as y up), by the axis `furi info` finds.
fn y_up(file: &Path) -> Recording {
    readers::read_path(file).unwrap().to_y_up(info_up(file))
}

/// Same shape, same samples missing, positions within the 0.005 mm the CSV prints.
fn assert_same(original: &Recording, converted: &Recording) {
    let bare: Vec<&str> = original
        .labels()
        .iter()
        .map(|l| readers::strip_subject_prefix(l))
        .collect();
    assert_eq!(converted.labels(), bare.as_slice());
    assert_eq!(converted.frame_count(), original.frame_count());
    assert!((converted.rate().0 - original.rate().0).abs() < 1e-6 * original.rate().0);
    for (i, (a, b)) in original
        .positions()
        .iter()
        .zip(converted.positions())
        .enumerate()
    {
        assert_eq!(a.is_finite(), b.is_finite(), "sample {i}");
        if a.is_finite() {
            assert!(
                (*a - *b).abs().max_element() <= 0.0051,
                "sample {i}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn convert_to_stdout_reads_back_as_the_original() {
    for name in [
        "nexus24_trial.c3d",
        "phoenix_dance1.c3d",
        "opensim_blanks.trc",
    ] {
        let file = real(name);
        let out = furi(&["convert", file.to_str().unwrap(), "--to", "csv"]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        let converted = readers::read_bytes(&out.stdout, Some("csv".into()))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(converted.meta.format.name(), "native-csv");
        assert_same(&y_up(&file), &converted);
    }
}

#[test]
fn convert_to_a_file_writes_millimetres_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("serve.csv");
    let file = real("motive22_tennis_serve.c3d");
    let out = furi(&[
        "convert",
        file.to_str().unwrap(),
        "--to",
        "csv",
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout.is_empty(), "nothing on stdout with -o");
    let converted = readers::read_path(&out_path).unwrap();
    assert_same(&y_up(&file), &converted);
    // Metres became millimetres: the first C7 sample is about -0.372 m on the file's x.
    let original = readers::read_path(&file).unwrap();
    assert!(
        (original.positions()[0].x + 372.0).abs() < 0.6,
        "{}",
        original.positions()[0]
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers,
        [std::ffi::OsString::from("serve.csv")],
        "no temporary file left behind"
    );
}

/// A bad input: a clean non-zero exit (not a panic's 101) and one stderr line naming the file.
fn assert_clean_failure(args: &[&str], file: &Path) {
    let out = furi(args);
    let code = out.status.code();
    assert!(
        code.is_some_and(|c| c != 0 && c != 101),
        "furi {args:?} exited with {code:?}"
    );
    let err = stderr(&out);
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "furi {args:?} stderr is not one line: {err}"
    );
    assert!(
        err.contains(&file.display().to_string()),
        "furi {args:?} stderr does not name the file: {err}"
    );
}

#[test]
fn bad_files_fail_cleanly_with_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let not_marker = real("expected.json");
    let truncated = dir.path().join("cut.c3d");
    let bytes = std::fs::read(real("nexus24_trial.c3d")).unwrap();
    std::fs::write(&truncated, &bytes[..100_000]).unwrap();
    let absent = dir.path().join("absent.trc");
    let empty = dir.path().join("empty.trc");
    std::fs::write(&empty, b"").unwrap();
    for file in [&not_marker, &truncated, &absent, &empty] {
        let f = file.to_str().unwrap();
        assert_clean_failure(&["info", f], file);
        assert_clean_failure(&["info", "--json", f], file);
        let out_path = dir.path().join("out.csv");
        assert_clean_failure(
            &[
                "convert",
                f,
                "--to",
                "csv",
                "-o",
                out_path.to_str().unwrap(),
            ],
            file,
        );
        assert!(!out_path.exists(), "no output is written for a bad input");
    }
    let err = stderr(&furi(&["info", truncated.to_str().unwrap()]));
    assert!(
        err.contains("truncated: the header promises 580 frames"),
        "{err}"
    );
}
