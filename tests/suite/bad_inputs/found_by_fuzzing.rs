//! Bad inputs: found by fuzzing (fuzz/).

use super::c3d::C3d;
use super::trc::TRC_HEAD;
use super::*;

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
