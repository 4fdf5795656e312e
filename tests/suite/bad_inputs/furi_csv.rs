//! Bad inputs: furi CSV.

use super::*;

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
fn a_waist_marker_absent_for_a_long_stretch_is_put_back_from_the_other_two() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.hide("19", 300..700);
    let path = write(&dir, "take.csv", table.text());
    let out = analyze(&path);
    warns(
        &out,
        "waist marker waist_back (19) hidden at 5.000-11.667 s (400 frames, 400 filled): put back from the other two, its tilt about them interpolated",
    );
    // The body frame is kept there: every furi is found.
    let table_out = String::from_utf8_lossy(&out.stdout);
    assert!(table_out.contains("found 3 of 3 furi"), "{table_out}");
}

#[test]
fn two_waist_markers_absent_for_a_long_stretch_is_a_warning() {
    let dir = TempDir::new().unwrap();
    let mut table = Table::sample();
    table.hide("19", 300..700);
    table.hide("20", 300..700);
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
