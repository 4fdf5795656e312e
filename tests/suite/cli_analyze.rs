//! `furi analyze` and `furi angles` as a user runs them.

use crate::util::*;

#[test]
fn analyze_json_has_the_contract_keys() {
    let (session, teacher) = first_session();
    let v = json_of(
        furi()
            .arg("analyze")
            .arg(&session)
            .arg("--teacher")
            .arg(&teacher)
            .arg("--json"),
    );
    let furi = v["furi"].as_array().unwrap();
    assert!(!furi.is_empty());
    for f in furi {
        for key in [
            "name",
            "start_s",
            "end_s",
            "duration_s",
            "teacher_duration_s",
            "duration_diff_s",
            "cost",
            "present",
            "confidence",
        ] {
            assert!(f.get(key).is_some(), "missing {key}");
        }
        if f["present"].as_bool().unwrap() {
            let d = f["duration_s"].as_f64().unwrap();
            let diff = f["duration_diff_s"].as_f64().unwrap();
            let t = f["teacher_duration_s"].as_f64().unwrap();
            assert!((d - t - diff).abs() < 1e-9);
            assert!(
                f["angles"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|a| a["name"] == "r_elbow" && a["rms_diff_deg"].is_number())
            );
        }
    }
    // Story order.
    let names: Vec<&str> = furi.iter().map(|f| f["name"].as_str().unwrap()).collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(names, sorted);
}

#[test]
fn analyze_prints_a_table_by_default() {
    let (session, teacher) = first_session();
    let stdout = stdout_of(
        furi()
            .arg("analyze")
            .arg(&session)
            .arg("--teacher")
            .arg(&teacher),
    );
    let text = String::from_utf8(stdout).unwrap();
    assert!(
        text.contains("present") && text.contains("diff_s"),
        "{text}"
    );
}

#[test]
fn angles_csv_has_a_row_per_frame() {
    let (session, _) = first_session();
    let stdout = stdout_of(furi().arg("angles").arg(&session).arg("--csv"));
    let text = String::from_utf8(stdout).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("time,r_elbow,"), "{header}");
    let rec = furi::readers::read_path(&session).unwrap();
    assert_eq!(lines.count(), rec.frame_count());
}

fn assert_one_line_error(out: &std::process::Output, names: &str, says: &str) {
    assert!(!out.status.success());
    assert_ne!(out.status.code(), Some(101), "a panic");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(names), "{err}");
    assert!(err.contains(says), "{err}");
}

#[test]
fn bad_input_is_a_one_line_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (_, teacher) = first_session();
    let broken = dir.path().join("broken.csv");
    std::fs::write(
        &broken,
        "frame,time,19_x,19_y,19_z\n0,0,1,2,3\n1,0.01,1,oops,3\n",
    )
    .unwrap();
    let out = furi()
        .arg("analyze")
        .arg(&broken)
        .arg("--teacher")
        .arg(&teacher)
        .output()
        .unwrap();
    assert_one_line_error(&out, "broken.csv", "line 3");

    let missing = dir.path().join("few.csv");
    std::fs::write(&missing, "time,19_x,19_y,19_z\n0,1,2,3\n0.01,1,2,3\n").unwrap();
    let out = furi()
        .arg("angles")
        .arg(&missing)
        .arg("--csv")
        .output()
        .unwrap();
    assert_one_line_error(&out, "few.csv", "17 of its labels missing: 2, 3, 4, 6,");

    let out = furi()
        .arg("angles")
        .arg(dir.path().join("absent.csv"))
        .output()
        .unwrap();
    assert_one_line_error(&out, "absent.csv", "cannot read");

    let empty = dir.path().join("empty_story");
    std::fs::create_dir(&empty).unwrap();
    let (session, _) = first_session();
    let out = furi()
        .arg("analyze")
        .arg(&session)
        .arg("--teacher")
        .arg(&empty)
        .output()
        .unwrap();
    assert_one_line_error(&out, "empty_story", "no marker files");
}

/// `furi analyze --json | head` and the like: a reader that stops early ends the
/// command quietly (exit 0), never with a panic's 101.
#[test]
fn a_reader_that_stops_early_is_not_an_error() {
    let (session, teacher) = first_session();
    let runs: [Vec<std::ffi::OsString>; 2] = [
        vec![
            "analyze".into(),
            session.clone().into(),
            "--teacher".into(),
            teacher.into(),
            "--json".into(),
        ],
        vec!["angles".into(), "--csv".into(), session.into()],
    ];
    for args in runs {
        let mut child = furi()
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Closed before a byte is read: the output (far more than a pipe holds)
        // meets a closed pipe.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
