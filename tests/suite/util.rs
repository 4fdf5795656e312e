//! What the integration tests share: the bundled samples, the real files copied
//! into the repository and the built binary; [`live`] runs the app without a terminal.

pub(crate) mod live;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The real capture files copied into the repository (`tests/data/real`, with their
/// licences in its README). Tests read real files from here only.
pub(crate) fn real_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real")
}

/// One real capture file; its absence is a failure, not a skip.
pub(crate) fn real(name: &str) -> PathBuf {
    let path = real_dir().join(name);
    assert!(
        path.is_file(),
        "the real capture file {} is missing",
        path.display()
    );
    path
}

/// The evaluation corpus of `split` and `size`, written into a new temporary folder
/// (the folder goes when the first value is dropped), with its ground truth.
pub(crate) fn written_corpus(
    split: furi::synth::corpus::Split,
    size: furi::synth::corpus::Size,
) -> (tempfile::TempDir, furi::evaluation::GroundTruth) {
    let dir = tempfile::tempdir().unwrap();
    furi::synth::corpus::write_corpus(dir.path(), split, size, &real_dir()).unwrap();
    let truth = furi::evaluation::read_ground_truth(dir.path()).unwrap();
    (dir, truth)
}

/// The bundled sample capture folder.
pub(crate) fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
}

/// The first session of the samples' ground truth and its story folder.
pub(crate) fn first_session() -> (PathBuf, PathBuf) {
    let truth = furi::evaluation::read_ground_truth(&samples()).expect("samples/ground_truth.json");
    let s = &truth.sessions[0];
    (
        samples().join(&s.file),
        samples().join("teacher").join(&s.story),
    )
}

/// A command for the built `furi`, to add arguments to.
pub(crate) fn furi() -> Command {
    Command::new(env!("CARGO_BIN_EXE_furi"))
}

/// Runs a command that must succeed (its standard error shown if not); its output.
pub(crate) fn stdout_of(command: &mut Command) -> Vec<u8> {
    let out = command.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// [`stdout_of`], parsed as JSON.
pub(crate) fn json_of(command: &mut Command) -> serde_json::Value {
    serde_json::from_slice(&stdout_of(command)).unwrap()
}
