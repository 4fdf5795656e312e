//! Readers for marker files. The format is chosen from the content; the extension
//! only breaks ties.

pub mod bvh;
pub mod c3d;
mod decimal;
pub mod motive_csv;
pub mod native_csv;
pub mod qualisys_tsv;
mod row_lanes;
mod rows;
mod text;
pub mod trc;
pub mod vicon_csv;

use crate::error::{Error, ReadError};
use crate::recording::{Format, Recording, UpAxis};
use std::path::Path;

/// Choices a reader cannot make from the file alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Treat a sample whose three coordinates are exactly 0 as missing (some tools
    /// write 0 0 0 for an occluded marker).
    pub zeros_missing: bool,
}

/// Reads a marker file of any supported format, in file coordinates and millimetres.
pub fn read_path(path: &Path) -> Result<Recording, Error> {
    read_path_with(path, &ReadOptions::default())
}

/// [`read_path`] with options. furi's own CSV is read as a stream (it is the format
/// long takes are converted to); the other formats from memory.
pub fn read_path_with(path: &Path, options: &ReadOptions) -> Result<Recording, Error> {
    use std::io::Read;
    let fail = |e: std::io::Error| Error::read(path, ReadError::Io(e));
    let mut file = std::fs::File::open(path).map_err(fail)?;
    let mut head = Vec::with_capacity(DETECT_BYTES);
    (&mut file)
        .take(DETECT_BYTES as u64)
        .read_to_end(&mut head)
        .map_err(fail)?;
    let extension = extension_of(path);
    let format = detect_format(&head, extension.as_deref()).map_err(|e| Error::read(path, e))?;
    if format == Format::NativeCsv && !options.zeros_missing {
        let size = file_size(path);
        let stream = std::io::Cursor::new(&head).chain(&mut file);
        if let Some(recording) =
            native_csv::read_stream_fast(stream, size).map_err(|e| Error::read(path, e))?
        {
            return Ok(recording);
        }
        // A file for the csv-crate reader: read again from the start.
        use std::io::Seek;
        file.seek(std::io::SeekFrom::Start(0)).map_err(fail)?;
        let stream = std::io::BufReader::with_capacity(1 << 16, file);
        return native_csv::read_from_sized(stream, size).map_err(|e| Error::read(path, e));
    }
    let mut bytes = head;
    file.read_to_end(&mut bytes).map_err(fail)?;
    read_bytes_with(&bytes, extension, options).map_err(|e| Error::read(path, e))
}

fn file_size(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

/// How much of a file format detection looks at.
const DETECT_BYTES: usize = 64 * 1024;

fn extension_of(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

/// Reads a marker file from memory; `extension` is only a hint.
pub fn read_bytes(bytes: &[u8], extension: Option<String>) -> Result<Recording, ReadError> {
    read_bytes_with(bytes, extension, &ReadOptions::default())
}

/// [`read_bytes`] with options.
pub fn read_bytes_with(
    bytes: &[u8],
    extension: Option<String>,
    options: &ReadOptions,
) -> Result<Recording, ReadError> {
    match detect_format(bytes, extension.as_deref())? {
        Format::NativeCsv => native_csv::read(bytes).map(|rec| {
            if options.zeros_missing {
                zeros_to_missing(&rec)
            } else {
                rec
            }
        }),
        Format::Trc => trc::read(bytes, options),
        Format::C3d => c3d::read(bytes, options),
        Format::MotiveCsv => motive_csv::read(bytes, options),
        Format::ViconCsv => vicon_csv::read(bytes, options),
        Format::QualisysTsv => qualisys_tsv::read(bytes, options),
        Format::Bvh => bvh::read(bytes, options),
    }
}

/// Decides the format from the first bytes of the file.
pub(crate) fn detect_format(bytes: &[u8], extension: Option<&str>) -> Result<Format, ReadError> {
    if bytes.is_empty() {
        return Err(ReadError::invalid("the file is empty"));
    }
    if c3d::looks_like_c3d(bytes, extension == Some("c3d")) {
        return Ok(Format::C3d);
    }
    let head = &bytes[..bytes.len().min(DETECT_BYTES)];
    let hint = extension
        .map(|e| format!(", extension .{e}"))
        .unwrap_or_default();
    if looks_binary(head) {
        return Err(ReadError::UnknownFormat(format!(
            "binary data, not a C3D file nor text{hint}"
        )));
    }
    let text = text::decode(head);
    let text = text.trim_start_matches('\u{feff}');
    let mut lines = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let first_line = lines.next().unwrap_or("");
    let second_line = lines.next().unwrap_or("");
    if trc::looks_like_trc(first_line) {
        return Ok(Format::Trc);
    }
    if qualisys_tsv::looks_like_qualisys(first_line) {
        return Ok(Format::QualisysTsv);
    }
    if bvh::looks_like_bvh(first_line) {
        return Ok(Format::Bvh);
    }
    if motive_csv::looks_like_motive(first_line) {
        return Ok(Format::MotiveCsv);
    }
    if vicon_csv::looks_like_vicon(first_line, second_line) {
        return Ok(Format::ViconCsv);
    }
    if native_csv::looks_like_header(first_line) {
        return Ok(Format::NativeCsv);
    }
    let shown: String = first_line
        .chars()
        .filter(|c| !c.is_control())
        .take(40)
        .collect();
    // A furi CSV saved by a spreadsheet in a locale that separates with ';' (or tabs).
    if let Some(sep) = [';', '\t']
        .into_iter()
        .find(|&sep| native_csv::looks_like_header(&first_line.replace(sep, ",")))
    {
        let name = if sep == ';' { "';'" } else { "tabs" };
        return Err(ReadError::UnknownFormat(format!(
            "first line '{shown}' is a furi CSV header with cells separated by {name}; furi CSV separates them with ','{hint}"
        )));
    }
    Err(ReadError::UnknownFormat(format!(
        "first line '{shown}'{hint}"
    )))
}

/// Whether the start of a file is binary: a NUL byte, or more than one byte in ten a
/// control character other than tab, CR and LF (text in any 8-bit encoding has few).
fn looks_binary(head: &[u8]) -> bool {
    let sample = &head[..head.len().min(4096)];
    let control = sample
        .iter()
        .filter(|&&b| b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | 0x0c))
        .count();
    sample.contains(&0) || control * 10 > sample.len()
}

/// The vertical axis to use when neither the user nor the standing pose says: what
/// the file declares, else the habit of its format (C3D producers write Z up,
/// OpenSim-style TRC and furi's own CSV Y up; QTM Z up by its default, BVH Y up).
pub fn conventional_up(recording: &Recording) -> UpAxis {
    recording
        .meta
        .declared_up
        .unwrap_or(match recording.meta.format {
            Format::C3d | Format::ViconCsv | Format::QualisysTsv => UpAxis::Z,
            Format::NativeCsv | Format::Trc | Format::MotiveCsv | Format::Bvh => UpAxis::Y,
        })
}

/// A label without the `Subject:` prefix that Nexus, Motive and others put before it.
pub fn strip_subject_prefix(label: &str) -> &str {
    match label.rsplit_once(':') {
        Some((_, bare)) if !bare.trim().is_empty() => bare.trim(),
        _ => label.trim(),
    }
}

/// The same recording with subject prefixes removed from its labels; a label that
/// would then clash with another keeps its prefix.
pub fn without_subject_prefixes(recording: &Recording) -> Recording {
    let bare: Vec<&str> = recording
        .labels()
        .iter()
        .map(|l| strip_subject_prefix(l))
        .collect();
    let labels: Vec<String> = recording
        .labels()
        .iter()
        .zip(&bare)
        .map(|(full, b)| {
            if bare.iter().filter(|o| *o == b).count() > 1 {
                full.clone()
            } else {
                (*b).to_string()
            }
        })
        .collect();
    rebuild(recording, labels, recording.positions().to_vec())
}

/// A copy with samples whose three coordinates are exactly zero marked missing.
fn zeros_to_missing(recording: &Recording) -> Recording {
    let positions = recording
        .positions()
        .iter()
        .map(|p| {
            if *p == glam::Vec3::ZERO {
                glam::Vec3::NAN
            } else {
                *p
            }
        })
        .collect();
    rebuild(recording, recording.labels().to_vec(), positions)
}

fn rebuild(recording: &Recording, labels: Vec<String>, positions: Vec<glam::Vec3>) -> Recording {
    // The sizes and rate come from a valid recording, so this cannot fail; fall back
    // to the original rather than panic.
    Recording::new(recording.rate(), labels, positions, recording.meta.clone())
        .unwrap_or_else(|_| recording.clone())
}

/// Makes labels unique (`LABEL`, `LABEL#2`, ...) and names empty ones after their
/// position, saying so in `warnings`.
pub(crate) fn unique_labels(labels: Vec<String>, warnings: &mut Vec<String>) -> Vec<String> {
    // Sets, not scans: a C3D header may claim 65,535 points, all unlabelled or alike.
    let mut out: Vec<String> = Vec::with_capacity(labels.len());
    let mut used: std::collections::HashSet<String> = std::collections::HashSet::new();
    let mut next_suffix: std::collections::HashMap<String, usize> =
        std::collections::HashMap::new();
    // The first five renamings are told, the others counted.
    let mut shown: Vec<String> = Vec::new();
    let mut more = 0usize;
    let mut note = |text: String| {
        if shown.len() < 5 {
            shown.push(text);
        } else {
            more += 1;
        }
    };
    for (i, label) in labels.into_iter().enumerate() {
        let label = label.trim().to_string();
        let base = if label.is_empty() {
            note(format!("marker {} has no label, named M{}", i + 1, i + 1));
            format!("M{}", i + 1)
        } else {
            label
        };
        let mut candidate = base.clone();
        if used.contains(&candidate) {
            let n = next_suffix.entry(base.clone()).or_insert(2);
            while used.contains(&format!("{base}#{n}")) {
                *n += 1;
            }
            candidate = format!("{base}#{n}");
            *n += 1;
            note(format!("duplicate label '{base}' renamed '{candidate}'"));
        }
        used.insert(candidate.clone());
        out.push(candidate);
    }
    if !shown.is_empty() {
        let tail = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        warnings.push(format!("{}{tail}", shown.join("; ")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_content_is_a_clear_error() {
        let err = detect_format(b"hello,world\n1,2\n", Some("csv"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a marker file"), "{err}");
        assert!(err.contains("hello,world"), "{err}");
        assert!(err.contains(".csv"), "{err}");
        assert!(detect_format(b"", None).is_err());
    }

    #[test]
    fn formats_are_told_apart_by_content_not_extension() {
        let trc = b"PathFileType\t4\t(X/Y/Z)\tx.trc\n";
        assert_eq!(detect_format(trc, Some("csv")).unwrap(), Format::Trc);
        let motive = "\u{feff}Format Version,1.23,Take Name,t\n";
        assert_eq!(
            detect_format(motive.as_bytes(), Some("trc")).unwrap(),
            Format::MotiveCsv
        );
        let vicon = b"Trajectories\r\n100\r\n,,S:A,,,\r\n";
        assert_eq!(detect_format(vicon, Some("txt")).unwrap(), Format::ViconCsv);
        let native = b"frame,time,a_x,a_y,a_z\n";
        assert_eq!(
            detect_format(native, Some("trc")).unwrap(),
            Format::NativeCsv
        );
        let mut c3d = vec![0u8; 1024];
        c3d[0] = 2;
        c3d[1] = 0x50;
        c3d[512 + 3] = 84;
        assert_eq!(detect_format(&c3d, None).unwrap(), Format::C3d);
    }

    #[test]
    fn labels_are_made_unique_with_a_warning() {
        let mut warnings = Vec::new();
        let labels = unique_labels(
            vec!["A".into(), "B".into(), "A".into(), " ".into(), "A".into()],
            &mut warnings,
        );
        assert_eq!(labels, ["A", "B", "A#2", "M4", "A#3"]);
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("'A#2'"), "{warnings:?}");
    }

    #[test]
    fn subject_prefixes_are_stripped_unless_labels_would_clash() {
        assert_eq!(strip_subject_prefix("Male:LFWT"), "LFWT");
        assert_eq!(strip_subject_prefix("LFWT"), "LFWT");
        assert_eq!(strip_subject_prefix("odd:"), "odd:");
        let rec = Recording::new(
            crate::units::Hz(10.0),
            vec!["a:X".into(), "b:X".into(), "b:Y".into()],
            vec![glam::Vec3::ONE; 3],
            crate::recording::SourceMeta::new(Format::C3d),
        )
        .unwrap();
        assert_eq!(without_subject_prefixes(&rec).labels(), ["a:X", "b:X", "Y"]);
    }
}
