//! A catalogue of bad inputs, each with what furi must say about it.
//!
//! Through the command line (`furi info`, `furi analyze`): a non-zero exit that is
//! never 101 (a panic), and exactly one line on standard error that names the file
//! and says what is wrong. Where the data is still usable, a warning instead and the
//! file analysed. Inputs are made in temporary folders from small hand-written text,
//! from the bundled samples and from the real capture files in
//! `tests/data/real/`, changed in one way each.

mod common;

use furi::readers::{self, ReadOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use tempfile::TempDir;

fn furi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_furi"))
        .args(args)
        .output()
        .expect("furi runs")
}

fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
}

fn teacher() -> PathBuf {
    samples().join("teacher").join("fuji_musume")
}

fn real(name: &str) -> PathBuf {
    common::real(name)
}

fn s(path: &Path) -> &str {
    path.to_str().expect("UTF-8 temporary path")
}

/// furi failed cleanly: exit 1 (or clap's 2), one stderr line naming `file` and
/// containing `what`. Returns the line.
#[track_caller]
fn fails(out: &Output, file: &str, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    assert!(
        matches!(code, Some(c) if c != 0 && c != 101),
        "exit {code:?}, stderr: {stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line expected: {stderr}");
    let line = lines[0];
    assert!(line.contains(file), "'{file}' not named: {line}");
    assert!(line.contains(what), "'{what}' not said: {line}");
    line.to_string()
}

/// furi succeeded and printed a warning containing `what` (`info` in its output,
/// `analyze` on standard error).
#[track_caller]
fn warns(out: &Output, what: &str) {
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stdout.contains(what)
            || stderr
                .lines()
                .any(|l| l.contains("warning") && l.contains(what)),
        "no warning '{what}' in: {stdout}{stderr}"
    );
}

fn info(path: &Path) -> Output {
    furi(&["info", s(path)])
}

fn analyze(path: &Path) -> Output {
    furi(&["analyze", s(path), "--teacher", s(&teacher())])
}

fn write(dir: &TempDir, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A sample session as cells, to damage one way at a time.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn sample() -> Table {
        let text =
            std::fs::read_to_string(samples().join("sessions/fuji_musume/s1_take1.csv")).unwrap();
        let mut lines = text
            .lines()
            .map(|l| l.split(',').map(String::from).collect());
        Table {
            header: lines.next().unwrap(),
            rows: lines.collect(),
        }
    }

    fn columns(&self, label: &str) -> [usize; 3] {
        ["x", "y", "z"].map(|a| {
            self.header
                .iter()
                .position(|h| *h == format!("{label}_{a}"))
                .unwrap()
        })
    }

    fn hide(&mut self, label: &str, frames: std::ops::Range<usize>) {
        let cols = self.columns(label);
        for row in &mut self.rows[frames] {
            for &c in &cols {
                row[c].clear();
            }
        }
    }

    fn drop_marker(&mut self, label: &str) {
        let cols = self.columns(label);
        let filter = |cells: &[String]| -> Vec<String> {
            cells
                .iter()
                .enumerate()
                .filter(|(i, _)| !cols.contains(i))
                .map(|(_, c)| c.clone())
                .collect()
        };
        let header = filter(&self.header);
        let rows = self.rows.iter().map(|r| filter(r)).collect();
        self.header = header;
        self.rows = rows;
    }

    fn text(&self) -> String {
        let mut out = self.header.join(",");
        out.push('\n');
        for r in &self.rows {
            out.push_str(&r.join(","));
            out.push('\n');
        }
        out
    }
}

// ---------------------------------------------------------------- any format

#[test]
fn an_empty_file() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "take.csv", "");
    fails(&info(&path), "take.csv", "the file is empty");
    fails(&analyze(&path), "take.csv", "the file is empty");
}

#[test]
fn binary_garbage_named_csv() {
    let dir = TempDir::new().unwrap();
    // Deterministic noise, with the NUL bytes and control codes binary files have.
    let mut x = 0x2545_f491_u32;
    let bytes: Vec<u8> = (0..8192)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 24) as u8
        })
        .collect();
    let path = write(&dir, "take.csv", &bytes);
    fails(&info(&path), "take.csv", "binary data");
}

#[test]
fn a_folder_or_a_missing_file_given_as_the_session() {
    let dir = TempDir::new().unwrap();
    let folder = dir.path().join("take.csv");
    std::fs::create_dir(&folder).unwrap();
    fails(&info(&folder), "take.csv", "cannot read");
    let missing = dir.path().join("gone.csv");
    fails(&analyze(&missing), "gone.csv", "cannot read");
}

#[test]
fn a_file_of_comments_only() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "take.csv", "# studio B\n# take 3\n");
    fails(&info(&path), "take.csv", "not a marker file");
}

// ---------------------------------------------------------------- furi CSV

#[test]
fn a_header_without_rows() {
    let dir = TempDir::new().unwrap();
    let table = Table::sample();
    let path = write(&dir, "take.csv", table.header.join(",") + "\n");
    fails(&info(&path), "take.csv", "0 frames");
}

#[test]
fn truncated_in_the_middle_of_a_row() {
    let dir = TempDir::new().unwrap();
    let text = Table::sample().text();
    // Cut 40 cells into row 100.
    let row_start: usize = text.lines().take(100).map(|l| l.len() + 1).sum();
    let cut = row_start + text[row_start..].match_indices(',').nth(40).unwrap().0;
    let path = write(&dir, "take.csv", &text[..cut]);
    fails(
        &analyze(&path),
        "take.csv",
        "line 101: 41 cells, the header has 98",
    );
}

#[test]
fn cells_separated_by_semicolons() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "take.csv", Table::sample().text().replace(',', ";"));
    fails(&info(&path), "take.csv", "separated by ';'");
    let path = write(&dir, "tabs.csv", Table::sample().text().replace(',', "\t"));
    fails(&info(&path), "tabs.csv", "separated by tabs");
}

#[test]
fn a_byte_that_is_not_utf8() {
    let dir = TempDir::new().unwrap();
    let mut bytes = Table::sample().text().into_bytes();
    let line_3: usize = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(1)
        .unwrap()
        .0;
    bytes[line_3 + 3] = 0xff;
    let path = write(&dir, "take.csv", &bytes);
    fails(
        &info(&path),
        "take.csv",
        "line 3: byte 0xff at column 3 is not UTF-8",
    );
    // In the header too.
    let mut bytes = Table::sample().text().into_bytes();
    bytes[11] = 0xff;
    let path = write(&dir, "header.csv", &bytes);
    fails(
        &info(&path),
        "header.csv",
        "line 1: byte 0xff at column 12 is not UTF-8",
    );
}

#[test]
fn a_marker_twice_in_the_header() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    for (c, axis) in table.columns("5").into_iter().zip(["x", "y", "z"]) {
        table.header[c] = format!("19_{axis}");
    }
    let path = write(&dir, "take.csv", table.text());
    fails(
        &info(&path),
        "take.csv",
        "line 1: marker '19' appears twice in the header",
    );
}

#[test]
fn a_waist_marker_column_missing() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.drop_marker("20");
    let path = write(&dir, "take.csv", table.text());
    fails(&analyze(&path), "take.csv", "waist_left needs 20");
}

#[test]
fn a_header_column_that_is_not_label_axis() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "take.csv", "time,a_x,a_z,a_y\n0,1,2,3\n0.1,1,2,3\n");
    fails(&info(&path), "take.csv", "expected 'a_y'");
}

#[test]
fn a_cell_that_is_not_a_number() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.rows[7][5] = "1.2.3".into();
    let path = write(&dir, "take.csv", table.text());
    fails(
        &info(&path),
        "take.csv",
        "line 9: column 6: '1.2.3' is not a number",
    );
    table.rows[7][5] = "inf".into();
    let path = write(&dir, "inf.csv", table.text());
    fails(&info(&path), "inf.csv", "'inf' is not a number");
}

#[test]
fn every_value_nan() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    for row in &mut table.rows {
        for cell in row.iter_mut().skip(2) {
            *cell = "NaN".into();
        }
    }
    let path = write(&dir, "take.csv", table.text());
    // Readable (every sample is a missing one), but nothing to analyse.
    let out = info(&path);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("41472 of 41472 samples"));
    fails(
        &analyze(&path),
        "take.csv",
        "waist_back missing in the whole recording",
    );
}

#[test]
fn a_waist_marker_absent_for_the_whole_take() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    let n = table.rows.len();
    table.hide("19", 0..n);
    let path = write(&dir, "take.csv", table.text());
    fails(
        &analyze(&path),
        "take.csv",
        "waist_back missing in the whole recording",
    );
}

#[test]
fn a_waist_marker_absent_for_a_long_stretch_is_a_warning() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.hide("19", 300..700);
    let path = write(&dir, "take.csv", table.text());
    let out = analyze(&path);
    warns(
        &out,
        "waist triangle missing at 5.000-11.667 s (400 frames): those frames have no body frame",
    );
    // Still analysed: the furi outside the stretch are found.
    let table_out = String::from_utf8_lossy(&out.stdout);
    assert!(table_out.contains("found "), "{table_out}");
}

#[test]
fn no_standing_pose_the_waist_hidden_in_the_first_half_second() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.hide("21", 0..40);
    let path = write(&dir, "take.csv", table.text());
    let line = fails(
        &analyze(&path),
        "take.csv",
        "waist markers are not visible during the standing pose (0.00-0.50 s: waist_right seen in 0 of 30 frames)",
    );
    assert!(line.contains("--standing"), "{line}");
}

#[test]
fn a_collinear_waist_triangle() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    let [b, l, r] = [
        table.columns("19"),
        table.columns("20"),
        table.columns("21"),
    ];
    for row in &mut table.rows {
        for k in 0..3 {
            if let (Ok(left), Ok(right)) = (row[l[k]].parse::<f64>(), row[r[k]].parse::<f64>()) {
                row[b[k]] = format!("{:.1}", (left + right) / 2.0);
            }
        }
    }
    let path = write(&dir, "take.csv", table.text());
    fails(
        &analyze(&path),
        "take.csv",
        "the waist triangle is degenerate in the standing pose",
    );
}

#[test]
fn time_that_goes_back_or_repeats() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    let (a, b) = (table.rows[100][1].clone(), table.rows[101][1].clone());
    table.rows[100][1] = b;
    table.rows[101][1] = a;
    let path = write(&dir, "back.csv", table.text());
    fails(
        &info(&path),
        "back.csv",
        "time does not increase at data row 102 (1.683333 then 1.666667)",
    );
    let mut table = Table::sample();
    table.rows[101][1] = table.rows[100][1].clone();
    let path = write(&dir, "again.csv", table.text());
    fails(
        &info(&path),
        "again.csv",
        "time does not increase at data row 102",
    );
}

#[test]
fn dropped_frames_in_the_time_column() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.rows.drain(200..230);
    let path = write(&dir, "take.csv", table.text());
    fails(
        &info(&path),
        "take.csv",
        "frames dropped or not evenly spaced",
    );
}

#[test]
fn rate_zero_every_time_the_same() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    for row in &mut table.rows {
        row[1] = "0".into();
    }
    let path = write(&dir, "take.csv", table.text());
    fails(
        &info(&path),
        "take.csv",
        "time does not increase at data row 2",
    );
}

#[test]
fn a_time_cell_left_empty() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.rows[3][1].clear();
    let path = write(&dir, "take.csv", table.text());
    fails(&info(&path), "take.csv", "line 5: the time cell is empty");
}

#[test]
fn native_csv_rates_are_whole_when_the_times_say_so() {
    // Times printed to 1 us over 21.6 s are 60 Hz, not 60.0000035 Hz (f32 times were).
    let rec = readers::read_path(&samples().join("sessions/fuji_musume/s1_take1.csv")).unwrap();
    assert_eq!(rec.rate().0, 60.0);
}

#[test]
fn a_recording_shorter_than_the_standing_pose() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.rows.truncate(5);
    let path = write(&dir, "take.csv", table.text());
    fails(
        &analyze(&path),
        "take.csv",
        "the recording (5 frames) is shorter than the standing pose",
    );
    fails(
        &furi(&["angles", s(&path), "--csv"]),
        "take.csv",
        "shorter than the standing pose",
    );
}

// ---------------------------------------------------------------- TRC

#[test]
fn trc_counts_that_disagree_with_the_data_are_warnings() {
    let out = info(&real("pyomeca_comma.trc"));
    warns(
        &out,
        "header NumFrames is 652 but the file holds 93 frames; the data is used",
    );
    let rec = readers::read_path(&real("btk_gait_counts_mismatch.trc")).unwrap();
    assert!(
        rec.meta
            .warnings
            .iter()
            .any(|w| w.contains("header NumMarkers is 66 but the labels line names 33")),
        "{:?}",
        rec.meta.warnings
    );
}

const TRC_HEAD: &str =
    "PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n";

#[test]
fn trc_rate_zero_is_taken_from_the_time_column() {
    let dir = TempDir::new().unwrap();
    let text = format!(
        "{TRC_HEAD}0\t0\t3\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n2\t0.01\t1\t2\t3\n3\t0.02\t1\t2\t3\n"
    );
    let path = write(&dir, "take.trc", text);
    warns(
        &info(&path),
        "no usable DataRate, the rate is taken from the Time column",
    );
}

#[test]
fn trc_without_rate_nor_time() {
    let dir = TempDir::new().unwrap();
    let text = format!(
        "{TRC_HEAD}\t\t3\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n1\t\t1\t2\t3\n2\t\t1\t2\t3\n"
    );
    let path = write(&dir, "take.trc", text);
    fails(
        &info(&path),
        "take.trc",
        "no usable DataRate in the header, and no time at data row 1",
    );
}

#[test]
fn trc_with_a_frame_number_that_is_not_one() {
    let dir = TempDir::new().unwrap();
    let text = format!(
        "{TRC_HEAD}100\t100\t2\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\nx\t0.01\t1\t2\t3\n"
    );
    let path = write(&dir, "take.trc", text);
    fails(
        &info(&path),
        "take.trc",
        "line 7: frame number 'x' is not a number",
    );
}

#[test]
fn trc_with_headers_only() {
    let dir = TempDir::new().unwrap();
    let text = format!("{TRC_HEAD}100\t100\t0\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n");
    let path = write(&dir, "take.trc", text);
    fails(&info(&path), "take.trc", "no frames");
    let path = write(
        &dir,
        "nolabels.trc",
        format!("{TRC_HEAD}100\t100\t0\t1\tmm\n"),
    );
    fails(&info(&path), "nolabels.trc", "no 'Frame# Time' line");
}

#[test]
fn trc_truncated_in_the_middle_of_a_row_keeps_the_cells_it_has() {
    // A TRC row may be short (blank trailing cells are missing samples): a warning.
    let text = std::fs::read_to_string(real("opensim_blanks.trc")).unwrap();
    let cut = text.len() - 200;
    let rec = readers::read_bytes(&text.as_bytes()[..cut], Some("trc".into())).unwrap();
    assert!(
        rec.meta
            .warnings
            .iter()
            .any(|w| w.contains("rows have fewer than")),
        "{:?}",
        rec.meta.warnings
    );
}

// ---------------------------------------------------------------- Motive and Vicon CSV

#[test]
fn motive_csv_without_a_frame_rate() {
    let dir = TempDir::new().unwrap();
    let text = "Format Version,1.23,Length Units,Meters\n\n,Type,Marker,Marker,Marker\n,Name,D:A,D:A,D:A\n\
                ,ID,1,1,1\n,,Position,Position,Position\nFrame,Time (Seconds),X,Y,Z\n0,0,1,2,3\n1,0.01,1,2,3\n";
    let path = write(&dir, "take.csv", text);
    fails(
        &info(&path),
        "take.csv",
        "line 1: no usable 'Export Frame Rate' or 'Capture Frame Rate'",
    );
}

#[test]
fn motive_csv_without_its_type_row() {
    let dir = TempDir::new().unwrap();
    let text = "Format Version,1.23,Export Frame Rate,100\n\n,Name,D:A,D:A,D:A\nFrame,Time (Seconds),X,Y,Z\n0,0,1,2,3\n";
    let path = write(&dir, "take.csv", text);
    fails(&info(&path), "take.csv", "no ',Type,' row");
}

#[test]
fn vicon_csv_without_trajectories() {
    let dir = TempDir::new().unwrap();
    let text = "Devices\r\n1000\r\n,,Force plate\r\nFrame,Sub Frame,Fx\r\n,,N\r\n1,0,0.5\r\n";
    let path = write(&dir, "take.csv", text);
    fails(
        &info(&path),
        "take.csv",
        "no Trajectories section (the file has: Devices)",
    );
}

#[test]
fn vicon_csv_with_a_rate_that_is_not_a_number() {
    // Real Nexus export, with its rate line replaced.
    let text = std::fs::read_to_string(real("nexus24_trial.csv")).unwrap();
    let mut lines: Vec<&str> = text.split("\r\n").collect();
    let at = lines
        .iter()
        .position(|l| l.starts_with("Trajectories"))
        .unwrap();
    lines[at + 1] = "fast";
    let err = readers::read_bytes(lines.join("\r\n").as_bytes(), Some("csv".into()))
        .unwrap_err()
        .to_string();
    // Not a Vicon file any more by its content: the rate line is how it is told.
    assert!(err.contains("not a marker file"), "{err}");
    let mut changed = lines.clone();
    changed[at + 1] = "0";
    let err = readers::vicon_csv::read(changed.join("\r\n").as_bytes(), &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert_eq!(err, format!("line {}: '0' is not a frame rate", at + 2));
}

// ---------------------------------------------------------------- C3D

/// A small Intel float C3D file: one parameter block, data from block 3.
struct C3d {
    labels: Vec<&'static str>,
    frames: usize,
    rate: f32,
    header_last_frame: Option<u16>,
    frames_param: Option<f32>,
    last_param_offset: Option<i16>,
}

impl C3d {
    fn new() -> C3d {
        C3d {
            labels: vec!["A", "B", "C"],
            frames: 4,
            rate: 100.0,
            header_last_frame: None,
            frames_param: None,
            last_param_offset: None,
        }
    }

    fn entry(name: &str, id: i8, body: &[u8], next: Option<i16>) -> Vec<u8> {
        let mut e = vec![name.len() as u8, id as u8];
        e.extend(name.bytes());
        // The offset counts from its own first byte: itself, the body, the description length.
        let next = next.unwrap_or((2 + body.len() + 1) as i16);
        e.extend(next.to_le_bytes());
        e.extend(body);
        e.push(0);
        e
    }

    fn param(kind: i8, dims: &[u8], data: &[u8]) -> Vec<u8> {
        let mut body = vec![kind as u8, dims.len() as u8];
        body.extend(dims);
        body.extend(data);
        body
    }

    fn build(&self) -> Vec<u8> {
        let points = self.labels.len();
        let mut header = vec![0u8; 512];
        header[0] = 2;
        header[1] = 0x50;
        let mut word =
            |n: usize, v: u16| header[2 * n - 2..2 * n].copy_from_slice(&v.to_le_bytes());
        word(2, points as u16);
        word(3, 0);
        word(4, 1);
        word(5, self.header_last_frame.unwrap_or(self.frames as u16));
        word(9, 3);
        header[12..16].copy_from_slice(&(-1.0f32).to_le_bytes());
        header[20..24].copy_from_slice(&self.rate.to_le_bytes());
        let mut labels = Vec::new();
        for l in &self.labels {
            labels.extend(format!("{l:<4}").bytes());
        }
        let frames_param = match self.frames_param {
            Some(f) => C3d::param(4, &[], &f.to_le_bytes()),
            None => C3d::param(2, &[], &(self.frames as u16).to_le_bytes()),
        };
        let entries = [
            C3d::entry("POINT", -1, &[], None),
            C3d::entry(
                "USED",
                1,
                &C3d::param(2, &[], &(points as u16).to_le_bytes()),
                None,
            ),
            C3d::entry(
                "SCALE",
                1,
                &C3d::param(4, &[], &(-1.0f32).to_le_bytes()),
                None,
            ),
            C3d::entry(
                "RATE",
                1,
                &C3d::param(4, &[], &self.rate.to_le_bytes()),
                None,
            ),
            C3d::entry("FRAMES", 1, &frames_param, None),
            C3d::entry(
                "DATA_START",
                1,
                &C3d::param(2, &[], &3u16.to_le_bytes()),
                None,
            ),
            C3d::entry(
                "LABELS",
                1,
                &C3d::param(-1, &[4, points as u8], &labels),
                None,
            ),
            C3d::entry(
                "UNITS",
                1,
                &C3d::param(-1, &[2], b"mm"),
                Some(self.last_param_offset.unwrap_or(0)),
            ),
        ];
        let mut params = vec![1u8, 0x50, 1, 84];
        for e in entries {
            params.extend(e);
        }
        assert!(params.len() <= 512);
        params.resize(512, 0);
        let mut out = header;
        out.extend(params);
        for f in 0..self.frames {
            for m in 0..points {
                for v in [f as f32, m as f32 * 100.0, 1000.0, 0.0] {
                    out.extend(v.to_le_bytes());
                }
            }
        }
        out
    }
}

#[test]
fn the_hand_made_c3d_reads() {
    let rec = readers::read_bytes(&C3d::new().build(), Some("c3d".into())).unwrap();
    assert_eq!(rec.labels(), ["A", "B", "C"]);
    assert_eq!(rec.frame_count(), 4);
    assert_eq!(rec.rate().0, 100.0);
}

#[test]
fn c3d_truncated_in_the_middle_of_a_data_block() {
    let dir = TempDir::new().unwrap();
    let bytes = std::fs::read(real("c3dorg_sample01_Eb015pi.c3d")).unwrap();
    let path = write(&dir, "take.c3d", &bytes[..100_000 + 77]);
    fails(
        &info(&path),
        "take.c3d",
        "truncated: the header promises 450 frames of 26 points and 64 analog samples (336 bytes each) from byte 5120, but the 100077-byte file holds only 282 whole frames",
    );
}

#[test]
fn c3d_claiming_billions_of_frames() {
    let dir = TempDir::new().unwrap();
    let c3d = C3d {
        header_last_frame: Some(u16::MAX),
        frames_param: Some(4.0e9),
        ..C3d::new()
    };
    let path = write(&dir, "take.c3d", c3d.build());
    fails(
        &info(&path),
        "take.c3d",
        "truncated: the header promises 4000000000 frames of 3 points",
    );
}

#[test]
fn c3d_whose_parameter_section_is_past_the_end() {
    let dir = TempDir::new().unwrap();
    let mut bytes = C3d::new().build();
    bytes[0] = 200;
    let path = write(&dir, "take.c3d", &bytes);
    fails(
        &info(&path),
        "take.c3d",
        "the parameter section (block 200) (byte 101888, 4 bytes) is past the end of the file (1216 bytes)",
    );
}

#[test]
fn c3d_whose_parameter_points_past_the_end() {
    let dir = TempDir::new().unwrap();
    let c3d = C3d {
        last_param_offset: Some(30_000),
        ..C3d::new()
    };
    let path = write(&dir, "take.c3d", c3d.build());
    fails(&info(&path), "take.c3d", "parameter 'UNITS' points to byte");
}

#[test]
fn c3d_cut_inside_its_parameter_section() {
    let dir = TempDir::new().unwrap();
    let bytes = C3d::new().build();
    let path = write(&dir, "take.c3d", &bytes[..512 + 100]);
    fails(
        &info(&path),
        "take.c3d",
        "is past the end of the file (612 bytes)",
    );
}

#[test]
fn c3d_with_an_unknown_processor() {
    let dir = TempDir::new().unwrap();
    let mut bytes = C3d::new().build();
    bytes[512 + 3] = 99;
    let path = write(&dir, "take.c3d", &bytes);
    fails(&info(&path), "take.c3d", "unknown processor type 99");
}

#[test]
fn c3d_with_rate_zero() {
    let dir = TempDir::new().unwrap();
    let c3d = C3d {
        rate: 0.0,
        ..C3d::new()
    };
    let path = write(&dir, "take.c3d", c3d.build());
    fails(
        &info(&path),
        "take.c3d",
        "frame rate 0 is not a positive number",
    );
}

#[test]
fn c3d_parameter_names_of_garbage_stay_on_one_line() {
    // A real file whose first offset points into the middle of the section: the
    // "names" read there are any bytes, newlines included.
    let dir = TempDir::new().unwrap();
    let mut bytes = std::fs::read(real("c3dorg_sample01_Eb015pi.c3d")).unwrap();
    let first = 512 + 4;
    let name_len = usize::from(bytes[first] & 0x7f);
    let offset_at = first + 2 + name_len;
    bytes[offset_at..offset_at + 2].copy_from_slice(&0x7fffi16.to_le_bytes());
    let path = write(&dir, "take.c3d", &bytes);
    let out = info(&path);
    fails(&out, "take.c3d", "parameter '");
}

// ---------------------------------------------------------------- teacher folder and story.toml

fn teacher_copy(dir: &TempDir) -> PathBuf {
    let t = dir.path().join("fuji_musume");
    std::fs::create_dir(&t).unwrap();
    for e in std::fs::read_dir(teacher()).unwrap().flatten() {
        std::fs::copy(e.path(), t.join(e.file_name())).unwrap();
    }
    t
}

fn session() -> PathBuf {
    samples().join("sessions/fuji_musume/s1_take1.csv")
}

#[test]
fn a_teacher_folder_with_no_files() {
    let dir = TempDir::new().unwrap();
    let out = furi(&["analyze", s(&session()), "--teacher", s(dir.path())]);
    fails(
        &out,
        s(dir.path()),
        "the teacher folder holds no marker files",
    );
}

#[test]
fn a_teacher_folder_that_does_not_exist() {
    let dir = TempDir::new().unwrap();
    let missing = dir.path().join("no_story");
    let out = furi(&["analyze", s(&session()), "--teacher", s(&missing)]);
    fails(&out, "no_story", "No such file");
}

#[test]
fn a_malformed_story_toml() {
    let dir = TempDir::new().unwrap();
    let t = teacher_copy(&dir);
    std::fs::write(t.join("story.toml"), "[furi.01_sashi_ogi\nstart_s = 1\n").unwrap();
    let out = furi(&["analyze", s(&session()), "--teacher", s(&t)]);
    fails(&out, "story.toml", "line 1: unclosed table");
    std::fs::write(
        t.join("story.toml"),
        "[furi.01_sashi_ogi]\nstart_s = 1.0\nend = 2.0\n",
    )
    .unwrap();
    let out = furi(&["analyze", s(&session()), "--teacher", s(&t)]);
    fails(&out, "story.toml", "unknown field `end`");
}

#[test]
fn a_story_toml_naming_a_missing_file() {
    let dir = TempDir::new().unwrap();
    let t = teacher_copy(&dir);
    std::fs::write(
        t.join("story.toml"),
        "[furi.99_none]\nstart_s = 1.0\nend_s = 2.0\n",
    )
    .unwrap();
    let out = furi(&["analyze", s(&session()), "--teacher", s(&t)]);
    fails(
        &out,
        "story.toml",
        "[furi.99_none] names no teacher file in the folder",
    );
}

#[test]
fn a_story_toml_span_past_the_end_or_backwards() {
    let dir = TempDir::new().unwrap();
    let t = teacher_copy(&dir);
    std::fs::write(
        t.join("story.toml"),
        "[furi.01_sashi_ogi]\nstart_s = 1.0\nend_s = 99.0\n",
    )
    .unwrap();
    let out = furi(&["analyze", s(&session()), "--teacher", s(&t)]);
    fails(
        &out,
        "story.toml",
        "end_s = 99 is after the file's last frame",
    );
    std::fs::write(
        t.join("story.toml"),
        "[furi.01_sashi_ogi]\nstart_s = 3.0\nend_s = 2.0\n",
    )
    .unwrap();
    let out = furi(&["analyze", s(&session()), "--teacher", s(&t)]);
    fails(&out, "story.toml", "start_s must be >= 0 and before end_s");
}

#[test]
fn a_session_less_than_half_as_long_as_a_reference() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.rows.truncate(100);
    let path = write(&dir, "take.csv", table.text());
    fails(
        &analyze(&path),
        "take.csv",
        "the session (1.67 s) is less than half as long as the teacher's furi '01_sashi_ogi' (4.20 s)",
    );
}

#[test]
fn a_session_shorter_than_a_reference_is_analysed_with_a_warning() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.rows.truncate(250);
    let path = write(&dir, "take.csv", table.text());
    let out = analyze(&path);
    warns(
        &out,
        "the session (4.17 s) is shorter than the teacher's furi '02_mikaeri' (4.95 s): it cannot be found whole",
    );
}

// ---------------------------------------------------------------- marker sets and options

#[test]
fn an_unknown_preset() {
    let out = furi(&[
        "analyze",
        s(&session()),
        "--teacher",
        s(&teacher()),
        "--markers",
        "nope",
    ]);
    fails(&out, "nope", "unknown marker-set preset 'nope'");
}

#[test]
fn a_marker_set_file_with_an_unknown_label_role_or_value() {
    let dir = TempDir::new().unwrap();
    let run = |text: &str| {
        let path = write(&dir, "markers.toml", text);
        furi(&[
            "analyze",
            s(&session()),
            "--teacher",
            s(&teacher()),
            "--markers",
            s(&path),
        ])
    };
    // The label is not in the files: the first file read is named.
    fails(
        &run("preset = \"paper32\"\n[roles]\nwaist_back = \"NOPE\"\n"),
        "01_sashi_ogi.csv",
        "marker set: 'paper32 (customised)' does not fit this file: waist_back needs NOPE",
    );
    fails(
        &run("[roles]\nwaist_butt = \"19\"\n"),
        "markers.toml",
        "unknown role 'waist_butt'",
    );
    fails(
        &run("preset = \"paper32\"\n[roles]\nfan = 3\n"),
        "markers.toml",
        "line 3: invalid type: integer `3`, expected a marker label",
    );
    fails(
        &run("preset = \"paper32\"\n[roles]\nwaist_back = []\n"),
        "markers.toml",
        "role 'waist_back' has an empty list of labels",
    );
    fails(
        &run("preset = \"nope\"\n"),
        "markers.toml",
        "unknown marker-set preset 'nope'",
    );
}

#[test]
fn a_wrong_command_line_is_clap_s_exit_2_not_a_panic() {
    let out = furi(&[
        "analyze",
        s(&session()),
        "--teacher",
        s(&teacher()),
        "--up",
        "w",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = furi(&[
        "analyze",
        s(&session()),
        "--teacher",
        s(&teacher()),
        "--standing=-1",
    ]);
    fails(&out, "--standing", "must be a positive number of seconds");
}

#[test]
fn a_malformed_furi_toml_gives_the_defaults_and_one_line() {
    use furi::app::config::{load_options, parse_furi_toml};
    let dir = TempDir::new().unwrap();
    let path = dir.path().join("furi.toml");
    for (text, what) in [
        ("[analysis\nup = \"z\"\n", "furi.toml: line 1: "),
        ("[analysis]\nup = \"w\"\n", "unknown vertical axis 'w'"),
        (
            "[analysis]\nstanding = -1\n",
            "standing must be a positive number",
        ),
        ("[analysis]\nspeed = 2\n", "unknown field `speed`"),
        (
            "[markers]\npreset = \"nope\"\n",
            "[markers]: unknown marker-set preset 'nope'",
        ),
        (
            "[markers.roles]\nfan = [1]\n",
            "line 2: invalid type: integer `1`, expected a string",
        ),
    ] {
        std::fs::write(&path, text).unwrap();
        let (options, error) = load_options(&path, None);
        let error = error.unwrap_or_else(|| panic!("{text:?} was accepted"));
        assert!(error.starts_with("furi.toml: "), "{error}");
        assert!(error.contains(what), "{text:?}: {error}");
        assert!(error.ends_with("(defaults used)"), "{error}");
        assert!(!error.contains('\n'), "{error}");
        assert_eq!(options.standing.0, 0.5);
        assert!(parse_furi_toml(text).is_err());
    }
}

// ---------------------------------------------------------------- found by fuzzing (fuzz/)

#[test]
fn trc_frame_numbers_at_the_end_of_the_integers() {
    // Found by the trc target: `frame + 1` overflowed (a panic with overflow checks,
    // a wrapped comparison without).
    let text = format!(
        "{TRC_HEAD}100\t100\t3\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\
         1e300\t0\t1\t2\t3\n1e300\t0.01\t1\t2\t3\n9223372036854775807\t0.02\t1\t2\t3\n"
    );
    let rec = readers::read_bytes(text.as_bytes(), Some("trc".into())).unwrap();
    assert_eq!(rec.frame_count(), 3);
    assert!(
        rec.meta
            .warnings
            .iter()
            .any(|w| w.contains("frame numbers do not increase by 1")),
        "{:?}",
        rec.meta.warnings
    );
}

#[test]
fn c3d_with_tens_of_thousands_of_unlabelled_points_and_no_frames() {
    // Found by the c3d target (a timeout): 28,003 points without labels were named
    // one by one against every name before, 400 million comparisons.
    let mut bytes = C3d {
        frames: 0,
        ..C3d::new()
    }
    .build();
    bytes[2..4].copy_from_slice(&60_000u16.to_le_bytes());
    let err = readers::read_bytes(&bytes, Some("c3d".into()))
        .unwrap_err()
        .to_string();
    assert_eq!(err, "no frames");
    // With a frame, all 60,000 are there, those without a label named after their place.
    let mut bytes = C3d {
        frames: 1,
        ..C3d::new()
    }
    .build();
    bytes[2..4].copy_from_slice(&60_000u16.to_le_bytes());
    bytes.resize(1024 + 60_000 * 16, 0);
    let rec = readers::read_bytes(&bytes, Some("c3d".into())).unwrap();
    assert_eq!(rec.marker_count(), 60_000);
    assert_eq!(rec.labels()[..4], ["A", "B", "C", "M4"]);
    assert_eq!(rec.labels()[59_999], "M60000");
}

#[test]
fn a_frame_rate_no_capture_system_has() {
    // Sizing the resampled teacher from such a rate would take all memory.
    let dir = TempDir::new().unwrap();
    let text = format!(
        "{TRC_HEAD}1e12\t1e12\t2\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n2\t0\t1\t2\t3\n"
    );
    let path = write(&dir, "take.trc", text);
    fails(
        &info(&path),
        "take.trc",
        "frame rate 1000000000000 Hz is not a motion capture rate",
    );
}

// ---- Qualisys TSV ---------------------------------------------------------------

const QTM_HEAD: &str = "NO_OF_FRAMES\t3\nNO_OF_CAMERAS\t8\nNO_OF_MARKERS\t2\nFREQUENCY\t100\nNO_OF_ANALOG\t0\nANALOG_FREQUENCY\t0\nDESCRIPTION\t--\nTIME_STAMP\t2024-01-01, 10:00:00\nDATA_INCLUDED\t3D\nMARKER_NAMES\tA\tB\n";

fn qtm_data(rows: &str) -> String {
    format!("{QTM_HEAD}{rows}")
}

#[test]
fn qtm_6dof_and_skeleton_exports() {
    let dir = TempDir::new().unwrap();
    let sixdof = write(
        &dir,
        "body.tsv",
        "NO_OF_FRAMES\t2\nFREQUENCY\t100\nDATA_INCLUDED\t6D\nNO_OF_BODIES\t1\nBODY_NAMES\tfan\n1\t2\t3\n",
    );
    fails(&info(&sixdof), "body.tsv", "6DOF (rigid body) export");
    let skeleton = write(
        &dir,
        "skel.tsv",
        "NO_OF_FRAMES\t2\nFREQUENCY\t100\nDATA_INCLUDED\tSkeleton\nSKELETON\tQ\n1\t2\t3\n",
    );
    fails(&info(&skeleton), "skel.tsv", "skeleton export");
    let two_d = write(
        &dir,
        "2d.tsv",
        "NO_OF_FRAMES\t2\nFREQUENCY\t100\nDATA_INCLUDED\t2D\nMARKER_NAMES\tA\n1\t2\n",
    );
    fails(&info(&two_d), "2d.tsv", "DATA_INCLUDED is '2D'");
}

#[test]
fn qtm_without_marker_names_or_rows() {
    let dir = TempDir::new().unwrap();
    let path = write(
        &dir,
        "nonames.tsv",
        "NO_OF_FRAMES\t2\nFREQUENCY\t100\nDATA_INCLUDED\t3D\n1\t2\t3\n",
    );
    fails(&info(&path), "nonames.tsv", "no MARKER_NAMES line");
    let path = write(&dir, "norows.tsv", QTM_HEAD);
    fails(
        &info(&path),
        "norows.tsv",
        "the file has a header and no data",
    );
}

#[test]
fn qtm_rows_of_a_width_no_layout_has() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "width.tsv", qtm_data("1\t2\t3\t4\n"));
    fails(
        &info(&path),
        "width.tsv",
        "4 cells, but 2 markers take 6 (or 8 with the Frame and Time columns)",
    );
}

#[test]
fn qtm_a_cell_that_is_not_a_number() {
    let dir = TempDir::new().unwrap();
    let path = write(
        &dir,
        "cell.tsv",
        qtm_data("1\t2\t3\t4\t5\t6\n1\t2\t3\t4\tfive\t6\n"),
    );
    fails(
        &info(&path),
        "cell.tsv",
        "line 12: column 5: 'five' is not a number",
    );
}

#[test]
fn qtm_without_frequency_or_time() {
    let dir = TempDir::new().unwrap();
    let head = QTM_HEAD.replace("FREQUENCY\t100", "FREQUENCY\t0");
    let path = write(
        &dir,
        "rate.tsv",
        format!("{head}1\t2\t3\t4\t5\t6\n1\t2\t3\t4\t5\t6\n"),
    );
    fails(
        &info(&path),
        "rate.tsv",
        "no usable FREQUENCY in the header, and no Time column",
    );
    let path = write(
        &dir,
        "rate_time.tsv",
        format!("{head}1\t0.0\t1\t2\t3\t4\t5\t6\n2\t0.5\t1\t2\t3\t4\t5\t6\n"),
    );
    warns(
        &info(&path),
        "no usable FREQUENCY, the rate is taken from the Time column",
    );
}

#[test]
fn qtm_counts_that_disagree_and_zeros_are_warnings() {
    let dir = TempDir::new().unwrap();
    let path = write(
        &dir,
        "counts.tsv",
        qtm_data("1\t2\t3\t0.000\t0.000\t0.000\n1\t2\t3\t4\t5\t6\n"),
    );
    let out = info(&path);
    warns(&out, "header NO_OF_FRAMES is 3 but the file holds 2 frames");
    warns(&out, "1 samples at 0.000 0.000 0.000");
}

// ---- BVH -----------------------------------------------------------------------

const BVH_SKELETON: &str = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 10 0\n\t\t}\n\t}\n}\n";

#[test]
fn bvh_without_motion_or_frame_time() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "nomotion.bvh", BVH_SKELETON);
    fails(
        &info(&path),
        "nomotion.bvh",
        "no MOTION line after the hierarchy",
    );
    let path = write(
        &dir,
        "notime.bvh",
        format!("{BVH_SKELETON}MOTION\nFrames: 1\n0 0 0 0 0 0 0 0 0\n"),
    );
    fails(
        &info(&path),
        "notime.bvh",
        "no 'Frame Time:' line after MOTION",
    );
    let path = write(
        &dir,
        "zerotime.bvh",
        format!("{BVH_SKELETON}MOTION\nFrames: 1\nFrame Time: 0\n"),
    );
    fails(
        &info(&path),
        "zerotime.bvh",
        "Frame Time '0' is not a positive number of seconds",
    );
}

#[test]
fn bvh_a_motion_line_with_too_few_values_or_a_word() {
    let dir = TempDir::new().unwrap();
    let motion = "MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0\n";
    let path = write(&dir, "short.bvh", format!("{BVH_SKELETON}{motion}"));
    fails(
        &info(&path),
        "short.bvh",
        "line 20: 8 values, the hierarchy has 9 channels",
    );
    let motion = "MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 x 0 0 0 0 0\n";
    let path = write(&dir, "word.bvh", format!("{BVH_SKELETON}{motion}"));
    fails(&info(&path), "word.bvh", "line 20: 'x' is not a number");
}

#[test]
fn bvh_a_hierarchy_cut_short_or_misspelt() {
    let dir = TempDir::new().unwrap();
    let cut = BVH_SKELETON.replace("\t}\n}\n", "");
    let path = write(
        &dir,
        "cut.bvh",
        format!("{cut}MOTION\nFrames: 1\nFrame Time: 0.01\n0\n"),
    );
    fails(&info(&path), "cut.bvh", "the hierarchy ends before MOTION");
    let bad = BVH_SKELETON.replace(
        "Zrotation Xrotation Yrotation\n\t\tEnd",
        "Zrotation Xrotation Wrotation\n\t\tEnd",
    );
    let path = write(
        &dir,
        "channel.bvh",
        format!("{bad}MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n"),
    );
    fails(
        &info(&path),
        "channel.bvh",
        "joint 'Spine': unknown channel 'Wrotation'",
    );
    let deep = format!(
        "HIERARCHY\nROOT a\n{}{}",
        "{ OFFSET 0 0 0 CHANNELS 0 JOINT a\n".repeat(600),
        "}\n".repeat(600)
    );
    let path = write(
        &dir,
        "deep.bvh",
        format!("{deep}MOTION\nFrames: 1\nFrame Time: 0.01\n\n"),
    );
    fails(&info(&path), "deep.bvh", "the hierarchy is deeper than 512");
}

#[test]
fn bvh_frames_that_disagree_and_an_unknown_naming_are_warnings() {
    let dir = TempDir::new().unwrap();
    let motion = "MOTION\nFrames: 5\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n";
    let path = write(&dir, "frames.bvh", format!("{BVH_SKELETON}{motion}"));
    let out = info(&path);
    warns(&out, "header Frames is 5 but the file holds 2 frames");
    warns(&out, "joint naming not one furi knows");
    // Analysed, the missing waist is then the marker set's error.
    fails(&analyze(&path), "frames.bvh", "marker set");
}
