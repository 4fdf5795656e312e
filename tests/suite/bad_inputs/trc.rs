//! Bad inputs: TRC.

use super::*;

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

pub(super) const TRC_HEAD: &str =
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
