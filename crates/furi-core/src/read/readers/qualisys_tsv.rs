//! Qualisys Track Manager's 3D TSV export.
//!
//! A block of `KEY<TAB>value` lines (`NO_OF_FRAMES`, `NO_OF_CAMERAS`,
//! `NO_OF_MARKERS`, `FREQUENCY`, `NO_OF_ANALOG`, `ANALOG_FREQUENCY`, `DESCRIPTION`,
//! `TIME_STAMP`, `DATA_INCLUDED`, `MARKER_NAMES`, `TRAJECTORY_TYPES`, and `EVENT`
//! lines when events are exported), then, depending on the export options, a
//! column-header line (`Frame Time <name> X <name> Y <name> Z ...`), and one row per
//! frame with or without the `Frame` and `Time` columns, optionally with a type
//! column per marker (`<name> Type`) after its three coordinates.
//!
//! Positions are millimetres. QTM writes 0.000 0.000 0.000 for a frame in which a
//! marker has no data; with per-frame types a type of `-` (or an empty cell) says so
//! instead, and the zeros are then taken as zeros only where the type says there is
//! data. Empty and NaN cells are missing too. The 6DOF (rigid body) and skeleton
//! exports share the header block and are refused by name. Counts in the header are
//! compared with the data, never used to size anything.

use super::text;
use super::{ReadOptions, unique_labels};
use crate::error::ReadError;
use crate::recording::{Format, LengthUnit, Recording, SourceMeta};
use crate::units::Hz;
use glam::Vec3;

/// The keys of QTM's header block, in the order it writes them.
const KEYS: &[&str] = &[
    "NO_OF_FRAMES",
    "NO_OF_CAMERAS",
    "NO_OF_MARKERS",
    "FREQUENCY",
    "NO_OF_ANALOG",
    "ANALOG_FREQUENCY",
    "DESCRIPTION",
    "TIME_STAMP",
    "DATA_INCLUDED",
    "MARKER_NAMES",
    "TRAJECTORY_TYPES",
];

/// Keys only the 6DOF and skeleton exports have.
const BODY_KEYS: &[&str] = &["NO_OF_BODIES", "BODY_NAMES", "BODY_FILTERS"];
const SKELETON_KEYS: &[&str] = &[
    "NO_OF_SKELETONS",
    "SKELETON_NAMES",
    "SKELETON",
    "SEGMENT_NAMES",
];

/// Whether a file's first line is a QTM TSV header line.
pub(crate) fn looks_like_qualisys(first_line: &str) -> bool {
    let key = first_line.split(['\t', ' ']).next().unwrap_or("");
    KEYS.iter()
        .chain(BODY_KEYS)
        .chain(SKELETON_KEYS)
        .any(|k| key.eq_ignore_ascii_case(k))
}

/// The header block: each key's cells after the key, in file order.
struct HeaderBlock<'a> {
    entries: Vec<(&'a str, Vec<&'a str>)>,
    /// Index of the first line after the block.
    end: usize,
}

impl<'a> HeaderBlock<'a> {
    fn get(&self, key: &str) -> Option<&[&'a str]> {
        self.entries
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| v.as_slice())
    }

    fn first(&self, key: &str) -> Option<&'a str> {
        self.get(key)
            .and_then(|v| v.first().copied())
            .filter(|v| !v.is_empty())
    }

    fn count(&self, key: &str) -> Option<usize> {
        self.first(key)
            .and_then(text::number)
            .filter(|v| *v >= 0.0)
            .map(|v| v as usize)
    }

    fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }
}

/// A header line is an upper-case key (letters, digits, `_`) and its values.
fn header_line(line: &str) -> Option<(&str, Vec<&str>)> {
    let mut cells = line.split('\t');
    let key = cells.next()?.trim();
    let is_key = !key.is_empty()
        && key.starts_with(|c: char| c.is_ascii_uppercase())
        && key
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_');
    is_key.then(|| (key, cells.map(str::trim).collect()))
}

fn header_block<'a>(lines: &[&'a str]) -> HeaderBlock<'a> {
    let mut entries = Vec::new();
    let mut end = 0;
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            end = i + 1;
            continue;
        }
        match header_line(line) {
            Some(entry) => {
                entries.push(entry);
                end = i + 1;
            }
            None => break,
        }
    }
    HeaderBlock { entries, end }
}

/// How the data rows are laid out, from the column-header line or their width.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Columns {
    frame_and_time: bool,
    /// A type cell after each marker's three coordinates.
    types: bool,
}

impl Columns {
    fn per_marker(self) -> usize {
        if self.types { 4 } else { 3 }
    }

    fn first_marker(self) -> usize {
        if self.frame_and_time { 2 } else { 0 }
    }

    fn width(self, markers: usize) -> usize {
        self.first_marker() + markers * self.per_marker()
    }

    /// From a column-header line (`Frame Time A X A Y A Z [A Type] ...`).
    fn from_names(cells: &[&str]) -> Option<Columns> {
        let first = cells.first()?;
        let frame_and_time = first.eq_ignore_ascii_case("Frame");
        let start = if frame_and_time { 2 } else { 0 };
        let rest = cells.get(start..)?;
        let axis = |cell: &str, suffix: &str| {
            cell.rsplit_once(' ')
                .is_some_and(|(_, s)| s.eq_ignore_ascii_case(suffix))
        };
        if !rest.first().is_some_and(|c| axis(c, "X")) {
            return None;
        }
        let types = rest.get(3).is_some_and(|c| axis(c, "Type"));
        Some(Columns {
            frame_and_time,
            types,
        })
    }

    /// From a data row's width, for files without the column-header line.
    fn from_width(width: usize, markers: usize) -> Option<Columns> {
        [(false, false), (true, false), (false, true), (true, true)]
            .into_iter()
            .map(|(frame_and_time, types)| Columns {
                frame_and_time,
                types,
            })
            .find(|c| c.width(markers) == width)
    }
}

/// Reads a QTM 3D TSV export.
pub fn read(bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    let text = text::decode(bytes);
    let lines = text::lines(&text);
    let header = header_block(&lines);
    refuse_other_exports(&header)?;
    let names = header
        .get("MARKER_NAMES")
        .ok_or_else(|| ReadError::invalid("no MARKER_NAMES line in the header"))?;
    let names: Vec<String> = names
        .iter()
        .rev()
        .skip_while(|n| n.is_empty())
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .map(|n| n.to_string())
        .collect();
    if names.is_empty() {
        return Err(ReadError::invalid("MARKER_NAMES names no marker"));
    }
    let mut meta = SourceMeta::new(Format::QualisysTsv);
    meta.producer = Some("Qualisys Track Manager".into());
    meta.units = LengthUnit::Mm;
    let labels = unique_labels(names, &mut meta.warnings);
    let markers = labels.len();
    let mut data_at = header.end;
    while lines.get(data_at).is_some_and(|l| l.trim().is_empty()) {
        data_at += 1;
    }
    let named = lines
        .get(data_at)
        .map(|l| text::cells(l, '\t'))
        .and_then(|cells| Columns::from_names(&cells));
    let columns = match named {
        Some(columns) => {
            data_at += 1;
            columns
        }
        None => {
            let first_row = lines[data_at.min(lines.len())..]
                .iter()
                .find(|l| !l.trim().is_empty())
                .ok_or_else(|| ReadError::invalid("0 frames: the file has a header and no data"))?;
            let width = trimmed_width(first_row);
            Columns::from_width(width, markers).ok_or_else(|| {
                ReadError::syntax(
                    data_at + 1,
                    format!(
                        "{width} cells, but {markers} markers take {} (or {} with the Frame and Time columns)",
                        3 * markers,
                        3 * markers + 2
                    ),
                )
            })?
        }
    };
    let rows = read_rows(&lines, data_at, columns, markers, options)?;
    meta.warnings.extend(rows.warnings);
    meta.first_frame = rows.first_frame.unwrap_or(1);
    check_counts(&header, markers, rows.frames, &mut meta.warnings);
    meta.facts = facts(&header, columns);
    let rate = match header.first("FREQUENCY").and_then(text::number) {
        Some(rate) if rate > 0.0 => Hz(rate),
        _ if columns.frame_and_time && !rows.times.iter().any(|t| t.is_nan()) => {
            meta.warnings
                .push("no usable FREQUENCY, the rate is taken from the Time column".into());
            super::native_csv::rate_from_times(&rows.times)?
        }
        _ => {
            return Err(ReadError::invalid(
                "no usable FREQUENCY in the header, and no Time column to take the rate from",
            ));
        }
    };
    Recording::new(rate, labels, rows.positions, meta)
}

/// The cells of a row without the empty ones QTM leaves after the last.
fn trimmed_width(line: &str) -> usize {
    let cells = text::cells(line, '\t');
    cells.len() - cells.iter().rev().take_while(|c| c.is_empty()).count()
}

fn refuse_other_exports(header: &HeaderBlock) -> Result<(), ReadError> {
    let included = header.first("DATA_INCLUDED").unwrap_or("3D");
    let body = BODY_KEYS.iter().any(|k| header.has(k)) || included.eq_ignore_ascii_case("6D");
    if body {
        return Err(ReadError::invalid(
            "a Qualisys 6DOF (rigid body) export; furi reads marker trajectories: export them from QTM as 3D data (DATA_INCLUDED 3D)",
        ));
    }
    let skeleton = SKELETON_KEYS.iter().any(|k| header.has(k))
        || included.to_ascii_lowercase().contains("skeleton");
    if skeleton {
        return Err(ReadError::invalid(
            "a Qualisys skeleton export (segment poses); furi reads marker trajectories: export them from QTM as 3D data (DATA_INCLUDED 3D)",
        ));
    }
    if !included.eq_ignore_ascii_case("3D") {
        return Err(ReadError::invalid(format!(
            "DATA_INCLUDED is '{included}'; furi reads QTM's 3D export (DATA_INCLUDED 3D)"
        )));
    }
    if !header.has("MARKER_NAMES") && !header.has("NO_OF_FRAMES") {
        return Err(ReadError::invalid(
            "no QTM header (NO_OF_FRAMES, MARKER_NAMES)",
        ));
    }
    Ok(())
}

struct Rows {
    positions: Vec<Vec3>,
    times: Vec<f64>,
    frames: usize,
    first_frame: Option<i64>,
    warnings: Vec<String>,
}

fn read_rows(
    lines: &[&str],
    from: usize,
    columns: Columns,
    markers: usize,
    options: &ReadOptions,
) -> Result<Rows, ReadError> {
    let data = lines.get(from..).unwrap_or(&[]);
    let data_bytes: usize = data.iter().map(|l| l.len() + 1).sum();
    let mut rows = Rows {
        positions: Vec::with_capacity(data.len().saturating_mul(markers).min(data_bytes / 6)),
        times: Vec::with_capacity(data.len()),
        frames: 0,
        first_frame: None,
        warnings: Vec::new(),
    };
    let width = columns.width(markers);
    let first = columns.first_marker();
    let per = columns.per_marker();
    let (mut shorter, mut zeros) = (0usize, 0usize);
    let mut cells: Vec<&str> = Vec::with_capacity(width);
    for (i, line) in data.iter().enumerate() {
        let line_no = from + i + 1;
        text::cells_into(line, '\t', &mut cells);
        if text::is_blank(&cells) {
            continue;
        }
        if columns.frame_and_time {
            let frame = text::number(cells[0]).ok_or_else(|| {
                ReadError::syntax(
                    line_no,
                    format!("frame number '{}' is not a number", cells[0]),
                )
            })?;
            rows.first_frame.get_or_insert(frame.round() as i64);
            let time = cells
                .get(1)
                .and_then(|c| text::number(c))
                .unwrap_or(f64::NAN);
            rows.times.push(time);
        }
        if cells.len() < width {
            shorter += 1;
        }
        for m in 0..markers {
            let c = first + m * per;
            let x = text::coordinate(cells.get(c), line_no, c + 1, false)?;
            let y = text::coordinate(cells.get(c + 1), line_no, c + 2, false)?;
            let z = text::coordinate(cells.get(c + 2), line_no, c + 3, false)?;
            let p = Vec3::new(x, y, z);
            let sample = if columns.types {
                let kind = cells.get(c + 3).copied().unwrap_or("");
                if kind.is_empty() || kind == "-" {
                    Vec3::NAN
                } else {
                    text::sample(x, y, z, 1.0, options.zeros_missing)
                }
            } else if p == Vec3::ZERO {
                zeros += 1;
                Vec3::NAN
            } else {
                text::sample(x, y, z, 1.0, false)
            };
            rows.positions.push(sample);
        }
        rows.frames += 1;
    }
    if shorter > 0 {
        rows.warnings.push(format!(
            "{shorter} rows have fewer than {width} cells; the cells they lack are missing samples"
        ));
    }
    if zeros > 0 {
        rows.warnings.push(format!(
            "{zeros} samples at 0.000 0.000 0.000 (QTM's mark of a frame without data) are missing"
        ));
    }
    Ok(rows)
}

fn check_counts(header: &HeaderBlock, markers: usize, frames: usize, warnings: &mut Vec<String>) {
    if let Some(n) = header.count("NO_OF_FRAMES")
        && n != frames
    {
        warnings.push(format!(
            "header NO_OF_FRAMES is {n} but the file holds {frames} frames; the data is used"
        ));
    }
    if let Some(n) = header.count("NO_OF_MARKERS")
        && n != markers
    {
        warnings.push(format!(
            "header NO_OF_MARKERS is {n} but MARKER_NAMES names {markers} markers; the names are used"
        ));
    }
}

/// The header's facts besides the trajectories, for `furi info`.
fn facts(header: &HeaderBlock, columns: Columns) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for key in [
        "NO_OF_CAMERAS",
        "NO_OF_ANALOG",
        "ANALOG_FREQUENCY",
        "DESCRIPTION",
        "DATA_INCLUDED",
    ] {
        if let Some(value) = header.first(key) {
            out.push((key.to_ascii_lowercase(), value.to_string()));
        }
    }
    if let Some(stamp) = header.get("TIME_STAMP") {
        let stamp: Vec<&str> = stamp.iter().copied().filter(|s| !s.is_empty()).collect();
        out.push(("time_stamp".into(), stamp.join(" ")));
    }
    if let Some(types) = header.get("TRAJECTORY_TYPES") {
        let mut counts: Vec<(&str, usize)> = Vec::new();
        for t in types.iter().filter(|t| !t.is_empty()) {
            match counts.iter_mut().find(|(name, _)| name == t) {
                Some((_, n)) => *n += 1,
                None => counts.push((t, 1)),
            }
        }
        let summary: Vec<String> = counts.iter().map(|(t, n)| format!("{n} {t}")).collect();
        out.push(("trajectory_types".into(), summary.join(", ")));
    }
    let events = header
        .entries
        .iter()
        .filter(|(k, _)| k.eq_ignore_ascii_case("EVENT"))
        .count();
    if events > 0 {
        out.push(("events".into(), events.to_string()));
    }
    let layout = match (columns.frame_and_time, columns.types) {
        (true, true) => "Frame, Time, X Y Z and type per marker",
        (true, false) => "Frame, Time, X Y Z per marker",
        (false, true) => "X Y Z and type per marker",
        (false, false) => "X Y Z per marker",
    };
    out.push(("columns".into(), layout.into()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Frame;

    const HEAD: &str = "NO_OF_FRAMES\t3\nNO_OF_CAMERAS\t8\nNO_OF_MARKERS\t2\nFREQUENCY\t100\n\
        NO_OF_ANALOG\t0\nANALOG_FREQUENCY\t0\nDESCRIPTION\t--\n\
        TIME_STAMP\t2024-05-02, 10:04:02.123\t1234.567\nDATA_INCLUDED\t3D\n\
        MARKER_NAMES\tHead\tLeft Hip\n";

    fn read_default(text: &str) -> Recording {
        read(text.as_bytes(), &ReadOptions::default()).unwrap()
    }

    #[test]
    fn every_layout_reads_to_the_same_samples() {
        let plain = format!(
            "{HEAD}1.000\t2.000\t3.000\t4\t5\t6\n0.000\t0.000\t0.000\t4\t5\t6\n7\t8\t9\t4\t5\t6\n"
        );
        let framed = format!(
            "{HEAD}1\t0.000\t1.000\t2.000\t3.000\t4\t5\t6\n2\t0.010\t0.000\t0.000\t0.000\t4\t5\t6\n3\t0.020\t7\t8\t9\t4\t5\t6\n"
        );
        let named = format!(
            "{HEAD}TRAJECTORY_TYPES\tMeasured\tGap-filled\nFrame\tTime\tHead X\tHead Y\tHead Z\tLeft Hip X\tLeft Hip Y\tLeft Hip Z\t\n\
             1\t0.000\t1.000\t2.000\t3.000\t4\t5\t6\t\n2\t0.010\t0\t0\t0\t4\t5\t6\t\n3\t0.020\t7\t8\t9\t4\t5\t6\t\n"
        );
        let typed = format!(
            "{HEAD}Frame\tTime\tHead X\tHead Y\tHead Z\tHead Type\tLeft Hip X\tLeft Hip Y\tLeft Hip Z\tLeft Hip Type\n\
             1\t0.000\t1.000\t2.000\t3.000\tMeasured\t4\t5\t6\tMeasured\n2\t0.010\t0.000\t0.000\t0.000\t-\t4\t5\t6\tGap-filled\n\
             3\t0.020\t7\t8\t9\tMeasured\t4\t5\t6\tMeasured\n"
        );
        for text in [plain, framed, named, typed] {
            let rec = read_default(&text);
            assert_eq!(rec.labels(), ["Head", "Left Hip"]);
            assert_eq!(rec.rate(), Hz(100.0));
            assert_eq!(rec.frame_count(), 3);
            assert_eq!(rec.point(Frame(0), 0), Some(Vec3::new(1.0, 2.0, 3.0)));
            assert_eq!(rec.point(Frame(1), 0), None, "{text}");
            assert_eq!(rec.point(Frame(2), 1), Some(Vec3::new(4.0, 5.0, 6.0)));
            assert_eq!(rec.meta.format, Format::QualisysTsv);
            assert!(
                rec.meta
                    .facts
                    .iter()
                    .any(|(k, v)| k == "no_of_cameras" && v == "8")
            );
        }
    }

    #[test]
    fn zeros_with_a_type_that_says_measured_are_zeros() {
        let text = format!(
            "{HEAD}Frame\tTime\tHead X\tHead Y\tHead Z\tHead Type\tLeft Hip X\tLeft Hip Y\tLeft Hip Z\tLeft Hip Type\n\
             1\t0\t0\t0\t0\tMeasured\t4\t5\t6\tMeasured\n2\t0.01\t1\t1\t1\tMeasured\t\t\t\t-\n"
        );
        let rec = read_default(&text);
        assert_eq!(rec.point(Frame(0), 0), Some(Vec3::ZERO));
        assert_eq!(rec.point(Frame(1), 1), None);
    }

    #[test]
    fn six_dof_and_skeleton_exports_are_refused_by_name() {
        let sixdof = "NO_OF_FRAMES\t2\nFREQUENCY\t100\nDATA_INCLUDED\t6D\nNO_OF_BODIES\t1\nBODY_NAMES\tfan\n1\t2\t3\n";
        let err = read(sixdof.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("6DOF"), "{err}");
        let skeleton =
            "NO_OF_FRAMES\t2\nFREQUENCY\t100\nDATA_INCLUDED\tSkeleton\nSKELETON\tQ\n1\t2\t3\n";
        let err = read(skeleton.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("skeleton"), "{err}");
    }

    #[test]
    fn counts_that_disagree_and_widths_that_fit_no_layout_are_told() {
        let text = format!("{HEAD}1\t2\t3\t4\t5\t6\n1\t2\t3\t4\t5\t6\n");
        let rec = read_default(&text);
        assert!(
            rec.meta
                .warnings
                .iter()
                .any(|w| w.contains("NO_OF_FRAMES is 3"))
        );
        let text = format!("{HEAD}1\t2\t3\t4\n");
        let err = read(text.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("4 cells, but 2 markers take 6"), "{err}");
        let err = read(
            format!("{HEAD}1\t2\tx\t4\t5\t6\n").as_bytes(),
            &ReadOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert_eq!(err, "line 11: column 3: 'x' is not a number");
    }

    #[test]
    fn detected_from_its_first_line() {
        assert!(looks_like_qualisys("NO_OF_FRAMES\t3"));
        assert!(!looks_like_qualisys("frame,time,a_x"));
    }
}
