//! Issue 4's end-to-end check on real captures: `furi angles` with a marker set gives
//! finite, plausible angles, the vertical axis is found, and a file the set does not
//! fit gets a short error that names the missing labels.
//!
//! Files (tests/data/real/, see its README): the ballet TRC (CMU waist markers,
//! y up, detected as cmu41), the Phoenix dance C3D (40 unnamed LEDs, x up, mapped by
//! tests/fixtures/phoenix_dance1_markers.toml, which says how each channel was
//! identified), the Motive tennis serve C3D (Plug-in Gait, metres, z up) and the
//! Nexus 2.4 upper-body trial (no preset fits).

use furi::analysis::{Options, prepare};
use furi::angles::{self, AngleKind};
use furi::body_frame::WaistFrame;
use furi::marker_set::{MarkerSet, Role};
use furi::readers;
use furi::recording::UpAxis;
use furi::units::{Frame, FrameSpan};
use furi::vertical;
use glam::Vec3;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn real(name: &str) -> PathBuf {
    crate::util::real(name)
}

fn phoenix_markers() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/phoenix_dance1_markers.toml")
}

fn phoenix_set() -> MarkerSet {
    let text = std::fs::read_to_string(phoenix_markers()).unwrap();
    MarkerSet::from_toml(&text).unwrap()
}

fn furi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_furi"))
        .args(args)
        .output()
        .expect("the furi binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn ok_stdout(args: &[&str]) -> String {
    let out = furi(args);
    assert!(
        out.status.success(),
        "furi {args:?} failed: {}",
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// `furi angles --csv` output: the column names after `time`, and per row the time
/// and the cells (None where empty).
struct AngleCsv {
    names: Vec<String>,
    times: Vec<f64>,
    rows: Vec<Vec<Option<f64>>>,
}

impl AngleCsv {
    fn parse(csv: &str) -> AngleCsv {
        for bad in ["nan", "inf"] {
            assert!(
                !csv.to_ascii_lowercase().contains(bad),
                "'{bad}' in the angle CSV"
            );
        }
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
        assert_eq!(header[0], "time");
        let names: Vec<String> = header[1..].iter().map(|s| s.to_string()).collect();
        let mut times = Vec::new();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), header.len(), "row {i}: {line}");
            times.push(cells[0].parse().unwrap());
            rows.push(
                cells[1..]
                    .iter()
                    .map(|c| {
                        (!c.is_empty()).then(|| {
                            let v: f64 = c.parse().unwrap_or_else(|e| panic!("row {i}: {c}: {e}"));
                            assert!(v.is_finite(), "row {i}: {c}");
                            v
                        })
                    })
                    .collect(),
            );
        }
        AngleCsv { names, times, rows }
    }

    fn column(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }

    /// The share of frames with a value, per column.
    fn present_share(&self, name: &str) -> f64 {
        let c = self.column(name);
        self.rows.iter().filter(|r| r[c].is_some()).count() as f64 / self.rows.len() as f64
    }

    /// The values of a column in the frames before `until_s`.
    fn values_before(&self, name: &str, until_s: f64) -> Vec<f64> {
        let c = self.column(name);
        self.times
            .iter()
            .zip(&self.rows)
            .filter(|(t, _)| **t < until_s)
            .filter_map(|(_, r)| r[c])
            .collect()
    }

    fn range(&self, name: &str) -> (f64, f64) {
        let values = self.values_before(name, f64::INFINITY);
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (min, max)
    }
}

/// Every column's values lie in the range its kind allows, and every column but
/// the fan's (no file has one) has a value in at least `share` of the frames.
fn check_columns(csv: &AngleCsv, share: f64) {
    for def in angles::all() {
        let (min, max) = csv.range(def.name);
        if def.name.starts_with("fan") {
            assert_eq!(csv.present_share(def.name), 0.0, "{}", def.name);
            continue;
        }
        assert!(
            csv.present_share(def.name) >= share,
            "{}: values in {:.3} of the frames",
            def.name,
            csv.present_share(def.name)
        );
        let (lo, hi) = match def.kind {
            AngleKind::Between => (0.0, 180.0),
            AngleKind::Elevation => (-90.0, 90.0),
            AngleKind::Azimuth => (-180.0, 180.0),
        };
        assert!(
            min >= lo && max <= hi,
            "{}: {min}..{max} outside {lo}..{hi}",
            def.name
        );
    }
}

/// Knee angles (foot-knee-waist, 180 straight) of the standing pose: between 90 and
/// 180 degrees, and a leg that stands is nearly straight.
fn check_standing_knees(csv: &AngleCsv, standing_s: f64, straight_above: f64) {
    for knee in ["r_knee", "l_knee"] {
        let values = csv.values_before(knee, standing_s);
        assert!(
            values.len() >= 10,
            "{knee}: {} standing frames",
            values.len()
        );
        assert!(
            values.iter().all(|v| (90.0..=180.0).contains(v)),
            "{knee}: {values:?}"
        );
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        assert!(mean > straight_above, "{knee}: standing mean {mean:.1}");
    }
}

/// The waist frame's y axis (METHOD.md eqs 3-8) in file coordinates, against the
/// file's up axis: the cosine at every frame where the waist triangle is seen.
fn waist_up_cosines(path: &Path, set: &MarkerSet, up: UpAxis) -> Vec<f32> {
    let rec = readers::read_path(path).unwrap();
    let roles = set.resolve(rec.labels()).unwrap().extract(&rec);
    let file_up = up.to_y_up().transpose() * Vec3::Y;
    (0..roles.frame_count())
        .filter_map(|f| {
            let at = |r: Role| roles.at(Frame(f), r);
            WaistFrame::from_markers(
                at(Role::WaistBack),
                at(Role::WaistLeft),
                at(Role::WaistRight),
            )
            .ok()
        })
        .map(|w| w.rotation.row(1).dot(file_up))
        .collect()
}

fn median(values: &[f32]) -> f32 {
    let mut v = values.to_vec();
    v.sort_by(f32::total_cmp);
    v[v.len() / 2]
}

fn info_json(args: &[&str]) -> Value {
    serde_json::from_str(&ok_stdout(args)).unwrap()
}

#[test]
fn ballet_angles_with_the_detected_cmu41_preset_are_plausible() {
    let file = real("ballet_reduced.trc");
    let path = file.to_str().unwrap();
    let summary = ok_stdout(&["angles", path]);
    assert!(
        summary.lines().next().unwrap().ends_with("markers cmu41"),
        "{summary}"
    );
    let csv = AngleCsv::parse(&ok_stdout(&["angles", path, "--csv"]));
    assert_eq!(csv.rows.len(), 100);
    // No marker is missing in this take: every angle at every frame.
    check_columns(&csv, 1.0);
    check_standing_knees(&csv, 0.5, 150.0);
    let info = info_json(&["info", "--json", path]);
    assert_eq!(info["marker_set"], "cmu41");
    assert_eq!(info["marker_set_source"], "labels");
    assert_eq!(info["up"], "+y");
    assert!(
        info["up_source"]
            .as_str()
            .unwrap()
            .starts_with("standing pose")
    );
    let prepared = prepare(&file, &Options::default()).unwrap();
    assert_eq!(prepared.up, UpAxis::Y);
    assert_eq!(prepared.marker_set, "cmu41");
    let set = furi::marker_set::presets::cmu41();
    let cosines = waist_up_cosines(&file, &set, UpAxis::Y);
    assert_eq!(cosines.len(), 100);
    assert!(
        cosines.iter().all(|c| *c > 0.95),
        "waist y against +y: {cosines:?}"
    );
}

#[test]
fn phoenix_dance_angles_with_the_fixture_marker_set_are_plausible() {
    let file = real("phoenix_dance1.c3d");
    let path = file.to_str().unwrap();
    let markers = phoenix_markers();
    let markers = markers.to_str().unwrap();
    let csv = AngleCsv::parse(&ok_stdout(&["angles", path, "--markers", markers, "--csv"]));
    assert_eq!(csv.rows.len(), 498);
    // All 40 LEDs are seen in every frame.
    check_columns(&csv, 1.0);
    // The knee point is a thigh LED above the knee and the hip point a waist-belt LED
    // inside the hip (see the fixture): a straight standing leg reads 150-165.
    check_standing_knees(&csv, 0.5, 145.0);
    // The dance bends the knees (a plié near 1 s, a leg lift near 5.7 s).
    assert!(csv.range("l_knee").0 < 100.0 && csv.range("r_knee").0 < 130.0);
    // Up: +x, found from the mapped head above the mapped feet.
    let prepared = prepare(
        &file,
        &Options {
            markers: Some(phoenix_set()),
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(prepared.up, UpAxis::X);
    let info = info_json(&["info", "--json", path, "--markers", markers]);
    assert_eq!(info["up"], "+x");
    assert_eq!(info["marker_set"], "custom");
    assert_eq!(info["marker_set_source"], "--markers");
    let source = info["up_source"].as_str().unwrap();
    assert!(source.starts_with("standing pose: +x (head"), "{source}");
    // The mapped waist stands upright along +x while the dancer stands, and mostly
    // so through the dance.
    let cosines = waist_up_cosines(&file, &phoenix_set(), UpAxis::X);
    assert_eq!(cosines.len(), 498);
    assert!(
        cosines[..33].iter().all(|c| *c > 0.95),
        "standing: {:?}",
        &cosines[..33]
    );
    assert!(median(&cosines) > 0.95, "median {}", median(&cosines));
}

#[test]
fn phoenix_fixture_puts_left_on_the_dancers_left_in_a_right_handed_frame() {
    // The fixture's one assumption: right-handed coordinates. Under it the mapped
    // waist's x (left) crossed with its y (up) is the front, and a bent knee must lie
    // in front of its hip-foot line. With the waist-up check above this pins the
    // pelvis mapping: swapping left and right (or front and back) turns the waist's
    // y down; swapping both keeps y up but turns the front backwards.
    let file = real("phoenix_dance1.c3d");
    let rec = readers::read_path(&file).unwrap();
    let roles = phoenix_set().resolve(rec.labels()).unwrap().extract(&rec);
    let mut bent = 0;
    for f in 0..roles.frame_count() {
        let at = |r: Role| roles.at(Frame(f), r);
        let waist = WaistFrame::from_markers(
            at(Role::WaistBack),
            at(Role::WaistLeft),
            at(Role::WaistRight),
        )
        .unwrap();
        let front = waist.rotation.row(2);
        for (hip, knee, foot) in [
            (Role::WaistLeft, Role::LKnee, Role::LFoot),
            (Role::WaistRight, Role::RKnee, Role::RFoot),
        ] {
            let angle = angles::joint_angle(at(foot), at(knee), at(hip)).unwrap();
            if angle < 130.0 {
                bent += 1;
                let line_mid = 0.5 * (at(hip) + at(foot));
                let forward = (at(knee) - line_mid).dot(front);
                assert!(
                    forward > 50.0,
                    "frame {f}: a knee bent to {angle:.0} deg lies {forward:.0} mm in front of its hip-foot line"
                );
            }
        }
    }
    assert!(bent > 20, "{bent} bent-knee frames");
}

#[test]
fn motive_tennis_serve_in_metres_gives_plausible_angles_with_plug_in_gait() {
    let file = real("motive22_tennis_serve.c3d");
    let path = file.to_str().unwrap();
    let summary = ok_stdout(&["angles", path]);
    assert!(
        summary
            .lines()
            .next()
            .unwrap()
            .ends_with("markers plug-in-gait"),
        "{summary}"
    );
    let csv = AngleCsv::parse(&ok_stdout(&["angles", path, "--csv"]));
    assert_eq!(csv.rows.len(), 1092);
    check_columns(&csv, 1.0);
    check_standing_knees(&csv, 0.5, 150.0);
    let prepared = prepare(&file, &Options::default()).unwrap();
    assert_eq!(prepared.up, UpAxis::Z);
    // Plug-in Gait's ASIS sit lower than its PSIS: the waist plane tilts 15-20 deg
    // forwards (cosine 0.95-0.97 standing), more when the serve bends the trunk.
    let cosines = waist_up_cosines(&file, &furi::marker_set::presets::plug_in_gait(), UpAxis::Z);
    assert!(
        cosines[..25].iter().all(|c| *c > 0.93),
        "standing: {:?}",
        &cosines[..25]
    );
    assert!(median(&cosines) > 0.9, "median {}", median(&cosines));
}

/// The error line on stderr, without the `furi: PATH: ` the caller adds.
fn error_message(out: &Output, path: &str) -> String {
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    let err = text(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    let prefix = format!("furi: {path}: ");
    err.trim_end()
        .strip_prefix(&prefix)
        .unwrap_or_else(|| panic!("no '{prefix}' in {err}"))
        .to_string()
}

#[test]
fn upper_body_nexus_trial_names_the_missing_labels_in_one_short_line() {
    let file = real("nexus24_trial.c3d");
    let path = file.to_str().unwrap();
    for args in [
        vec!["angles", path, "--markers", "plug-in-gait"],
        vec!["info", path, "--markers", "plug-in-gait"],
    ] {
        let message = error_message(&furi(&args), path);
        assert!(
            message.starts_with("marker set: 'plug-in-gait' does not fit this file: 23 of its labels missing: LBHD, RBHD, LFHD, RFHD, C7, CLAV, LSHO, LELB and 15 more (18 of 18 roles left empty)"),
            "{args:?}: {message}"
        );
        assert!(message.contains("--markers FILE"), "{message}");
        assert!(message.len() < 250, "{} chars: {message}", message.len());
    }
    // Without --markers no preset fits and paper32's numbers are missing.
    let message = error_message(&furi(&["angles", path, "--csv"]), path);
    assert!(
        message.contains("'paper32'") && message.contains("2, 3, 4"),
        "{message}"
    );
    // `info` still describes the file, and says that no preset fits.
    let info = info_json(&["info", "--json", path]);
    assert_eq!(info["marker_set"], Value::Null);
    assert!(
        ok_stdout(&["info", path])
            .contains("marker set  none: no preset (paper32, plug-in-gait, cmu41, xsens-mvn, bvh-xsens, bvh-rokoko, bvh-neuron, bvh) fits the labels")
    );
}

#[test]
fn the_label_free_vertical_guess_matches_every_real_file() {
    // The README's axes: X for the Phoenix dance, y for the ballet take (through
    // FiLMBOX), Z for Vicon, Qualisys, CMU and A.R.T. (and the OpenSim and BTK TRC
    // taken from Vicon trials). The Nexus 2.4 trial and its pyomeca TRC are a seated
    // upper body reaching for a box: the widest spread is horizontal, the floor rule
    // finds Z.
    let expected = [
        ("art_human.c3d", UpAxis::Z),
        ("ballet_reduced.trc", UpAxis::Y),
        ("btk_gait_counts_mismatch.trc", UpAxis::Z),
        ("c3dorg_sample01_Eb015pi.c3d", UpAxis::Z),
        ("c3dorg_sample01_Eb015vr.c3d", UpAxis::Z),
        ("c3dorg_sample01_Eb015sr.c3d", UpAxis::Z),
        ("motive22_tennis_serve.c3d", UpAxis::Z),
        ("nexus18_walking_gaps.c3d", UpAxis::Z),
        ("nexus24_trial.c3d", UpAxis::Z),
        ("nexus24_trial.csv", UpAxis::Z),
        ("opensim_blanks.trc", UpAxis::Z),
        ("opensim_walking2_nan.trc", UpAxis::Z),
        ("phoenix_dance1.c3d", UpAxis::X),
        ("pyomeca_comma.trc", UpAxis::Z),
    ];
    for (name, up) in expected {
        let rec = readers::read_path(&real(name)).unwrap();
        let guess = vertical::detect_up_label_free(&rec).unwrap();
        assert_eq!(guess.up, up, "{name}: {}", guess.describe());
        assert_eq!(
            guess.rule,
            vertical::UpRule::FloorAtOrigin,
            "{name}: {}",
            guess.describe()
        );
    }
    // And the head-above-feet rule agrees on the Phoenix dance with the fixture.
    let rec = readers::read_path(&real("phoenix_dance1.c3d")).unwrap();
    let resolved = phoenix_set().resolve(rec.labels()).unwrap();
    let found = vertical::detect_up(&rec, &resolved, FrameSpan::new(Frame(0), Frame(33))).unwrap();
    assert_eq!(found.up, UpAxis::X, "{}", found.describe());
    assert!(found.alignment > 0.99, "{}", found.describe());
}
