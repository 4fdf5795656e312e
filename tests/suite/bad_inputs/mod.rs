//! A catalogue of bad inputs, each with what furi must say about it.
//!
//! Through the command line (`furi info`, `furi analyze`): a non-zero exit that is
//! never 101 (a panic), and exactly one line on standard error that names the file
//! and says what is wrong. Where the data is still usable, a warning instead and the
//! file analysed. Inputs are made in temporary folders from small hand-written text,
//! from the bundled samples and from the real capture files in
//! `tests/data/real/`, changed in one way each.

mod any_format;
mod bvh;
mod c3d;
mod found_by_fuzzing;
mod furi_csv;
mod options;
mod qualisys_tsv;
mod story;
mod trc;
mod vendor_csv;

use crate::util::{real, samples};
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

fn teacher() -> PathBuf {
    samples().join("teacher").join("fuji_musume")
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
