//! Bad inputs: Motive and Vicon CSV.

use super::*;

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
