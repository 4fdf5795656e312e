//! Bad inputs: Qualisys TSV.

use super::*;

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
