//! Bad inputs: any format.

use super::*;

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
