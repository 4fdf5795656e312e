//! Bad inputs: teacher folder and story.toml.

use super::*;

fn teacher_copy(dir: &TempDir) -> PathBuf {
    let t = dir.path().join("fuji_musume");
    std::fs::create_dir(&t).unwrap();
    for e in std::fs::read_dir(teacher()).unwrap().flatten() {
        std::fs::copy(e.path(), t.join(e.file_name())).unwrap();
    }
    t
}

pub(super) fn session() -> PathBuf {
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
