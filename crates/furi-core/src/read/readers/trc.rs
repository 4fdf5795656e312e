//! TRC (OpenSim, Cortex, Motive, BTK, FiLMBOX...) as tools really write it.
//!
//! Line 1 `PathFileType ...`; a line of keys (`DataRate CameraRate NumFrames
//! NumMarkers Units ...`) and a line of their values; the `Frame# Time` line with
//! each label over three columns; the `X1 Y1 Z1 ...` line; then one row per frame.
//! Tab separated, sometimes comma separated. The header lines are found by content;
//! the data rows are read by column position, because blank cells in them are
//! missing samples. Counts in the header are checked against the data, never used
//! to size anything.

use super::row_lanes::{self, RowLanes, WithLanes};
use super::text::{self, cells};
use super::{ReadOptions, unique_labels};
use crate::error::ReadError;
use crate::recording::{
    Beyond, Format, LengthUnit, Recording, SourceMeta, WithinVolume, any_beyond_volume,
    keep_within_volume,
};
use crate::units::Hz;

/// Whether a file's first line is a TRC's.
pub(crate) fn looks_like_trc(first_line: &str) -> bool {
    first_line
        .trim_start()
        .get(..12)
        .is_some_and(|s| s.eq_ignore_ascii_case("PathFileType"))
}

/// The values of the key line, by key name.
struct HeaderValues<'a> {
    pairs: Vec<(&'a str, &'a str)>,
}

impl HeaderValues<'_> {
    fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| *v)
            .filter(|v| !v.is_empty())
    }

    fn count(&self, key: &str) -> Option<usize> {
        self.get(key)
            .and_then(text::number)
            .filter(|v| *v >= 0.0)
            .map(|v| v as usize)
    }
}

/// Reads a TRC file, its data rows on every core.
pub fn read(bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    read_by(bytes, options, read_rows_parallel)
}

/// Reads a TRC file a line at a time: the reader that defines the results (the
/// parallel one is tested against it to the bit).
pub fn read_line_by_line(bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    read_by(bytes, options, read_rows)
}

type RowsReader = fn(&[&str], usize, char, usize, f32, &ReadOptions) -> Result<Rows, ReadError>;

fn read_by(
    bytes: &[u8],
    options: &ReadOptions,
    read_rows: RowsReader,
) -> Result<Recording, ReadError> {
    let text = text::decode(bytes);
    let lines = text::lines(&text);
    if !lines.first().is_some_and(|l| looks_like_trc(l)) {
        return Err(ReadError::syntax(
            1,
            "a TRC file starts with 'PathFileType'",
        ));
    }
    let keys_at = find_line(&lines, 1, |l| {
        l.split(['\t', ','])
            .any(|c| c.trim().eq_ignore_ascii_case("DataRate"))
    })
    .ok_or_else(|| ReadError::invalid("no 'DataRate NumFrames NumMarkers Units' header line"))?;
    let separator = if lines[keys_at].contains('\t') {
        '\t'
    } else {
        ','
    };
    let keys = cells(lines[keys_at], separator);
    let values = lines
        .get(keys_at + 1)
        .map(|l| cells(l, separator))
        .unwrap_or_default();
    let header = HeaderValues {
        pairs: keys.into_iter().zip(values).collect(),
    };
    let labels_at = find_line(&lines, keys_at + 2, |l| {
        cells(l, separator)
            .first()
            .is_some_and(|c| c.to_ascii_lowercase().starts_with("frame"))
    })
    .ok_or_else(|| ReadError::invalid("no 'Frame# Time' line with the marker labels"))?;
    let mut meta = SourceMeta::new(Format::Trc);
    let labels = marker_labels(&cells(lines[labels_at], separator));
    if labels.is_empty() {
        return Err(ReadError::syntax(
            labels_at + 1,
            "no marker labels after 'Frame# Time'",
        ));
    }
    let labels = unique_labels(labels, &mut meta.warnings);
    meta.units = match header.get("Units") {
        Some(u) => LengthUnit::parse(u).unwrap_or_else(|| {
            meta.warnings
                .push(format!("unknown Units '{u}', taken as millimetres"));
            LengthUnit::Mm
        }),
        None => {
            meta.warnings
                .push("no Units in the header, taken as millimetres".into());
            LengthUnit::Mm
        }
    };
    // The X1 Y1 Z1 line follows the labels; data starts after it.
    let has_axes_line = lines.get(labels_at + 1).is_some_and(|l| {
        cells(l, separator)
            .iter()
            .any(|c| c.eq_ignore_ascii_case("X1"))
    });
    let data_at = labels_at + 1 + usize::from(has_axes_line);
    let data = read_rows(
        &lines,
        data_at,
        separator,
        labels.len(),
        meta.units.to_mm(),
        options,
    )?;
    meta.warnings.extend(data.warnings);
    if let Some(first) = data.first_frame {
        meta.first_frame = first;
    }
    check_counts(&header, labels.len(), data.frames, &mut meta.warnings);
    let rate = match header.get("DataRate").and_then(text::number) {
        Some(rate) if rate > 0.0 => Hz(rate),
        _ => {
            if let Some(row) = data.times.iter().position(|t| t.is_nan()) {
                return Err(ReadError::invalid(format!(
                    "no usable DataRate in the header, and no time at data row {} to take the rate from",
                    row + 1
                )));
            }
            meta.warnings
                .push("no usable DataRate, the rate is taken from the Time column".into());
            super::native_csv::rate_from_times(&data.times)?
        }
    };
    Recording::within_volume(rate, labels, data.positions, meta)
}

fn find_line(lines: &[&str], from: usize, wanted: impl Fn(&str) -> bool) -> Option<usize> {
    (from..lines.len()).find(|&i| wanted(lines[i]))
}

/// The labels of the `Frame# Time` line. Normally each label heads its three
/// columns; some writers shift them or put one empty cell between labels, so when
/// the labels are not on every third column they are taken in order.
fn marker_labels(cells: &[&str]) -> Vec<String> {
    let rest = cells.get(2..).unwrap_or(&[]);
    let named: Vec<(usize, &str)> = rest
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.is_empty())
        .map(|(i, c)| (i, *c))
        .collect();
    if named.iter().all(|(i, _)| i % 3 == 0) {
        let count = named.last().map_or(0, |(i, _)| i / 3 + 1);
        (0..count)
            .map(|k| rest.get(3 * k).copied().unwrap_or("").to_string())
            .collect()
    } else {
        named.into_iter().map(|(_, c)| c.to_string()).collect()
    }
}

/// What one data line holds.
enum Line {
    /// Every cell empty: no frame.
    Blank,
    Row {
        frame: i64,
        time: f64,
        /// Fewer cells than the labelled markers need.
        shorter: bool,
        /// Values in cells beyond the labelled markers.
        wider: bool,
    },
}

/// Reads one data line, its samples into `out` (one per marker).
fn parse_line<'a>(
    line: &'a str,
    line_no: usize,
    separator: char,
    to_mm: f32,
    options: &ReadOptions,
    row: &mut Vec<&'a str>,
    out: &mut [glam::Vec3],
) -> Result<Line, ReadError> {
    let width = 2 + 3 * out.len();
    text::cells_into(line, separator, row);
    if text::is_blank(row) {
        return Ok(Line::Blank);
    }
    let frame = row
        .first()
        .and_then(|c| text::number(c))
        .ok_or_else(|| {
            ReadError::syntax(
                line_no,
                format!(
                    "frame number '{}' is not a number",
                    row.first().copied().unwrap_or("")
                ),
            )
        })?
        .round() as i64;
    let time = row.get(1).and_then(|c| text::number(c)).unwrap_or(f64::NAN);
    let shorter = row.len() < width;
    let wider = !shorter && row[width..].iter().any(|c| !c.is_empty());
    for (m, sample) in out.iter_mut().enumerate() {
        let c = 2 + 3 * m;
        let x = text::coordinate(row.get(c), line_no, c + 1, false)?;
        let y = text::coordinate(row.get(c + 1), line_no, c + 2, false)?;
        let z = text::coordinate(row.get(c + 2), line_no, c + 3, false)?;
        *sample = text::sample(x, y, z, to_mm, options.zeros_missing);
    }
    Ok(Line::Row {
        frame,
        time,
        shorter,
        wider,
    })
}

/// [`parse_line`] in one pass over a line of plain decimals and empty cells (what
/// writers write); `None` for any other line, which [`parse_line`] then reads.
#[inline]
fn parse_line_plain(
    line: &str,
    separator: u8,
    to_mm: f32,
    options: &ReadOptions,
    out: &mut [glam::Vec3],
) -> Option<Line> {
    let mut rest = line.as_bytes();
    if rest.is_empty() || !rest.is_ascii() {
        return None;
    }
    let (frame, used) = super::decimal::parse_f64_prefix(rest)?;
    rest = plain_cell_end(rest, used, separator)?;
    let (time, used) = match super::decimal::parse_f64_prefix(rest) {
        Some(parsed) => parsed,
        None if rest.first() == Some(&separator) => (f64::NAN, 0),
        None => return None,
    };
    let mut rest = Some(plain_cell_end(rest, used, separator)?);
    let mut cells = 2;
    for sample in out.iter_mut() {
        let mut xyz = [f32::NAN; 3];
        for value in &mut xyz {
            let Some(bytes) = rest else {
                break;
            };
            cells += 1;
            let used = match super::decimal::parse_f32_prefix(bytes) {
                Some((v, used)) => {
                    *value = v;
                    used
                }
                None => 0,
            };
            rest = match bytes.get(used) {
                None => None,
                Some(&b) if b == separator => Some(&bytes[used + 1..]),
                Some(_) => return None,
            };
        }
        *sample = text::sample(xyz[0], xyz[1], xyz[2], to_mm, options.zeros_missing);
    }
    let width = 2 + 3 * out.len();
    let shorter = cells < width;
    // What is left after the last marker's cells: values there make the row wider.
    let wider = rest.is_some_and(|tail| tail.iter().any(|&b| b != separator));
    if rest.is_some_and(|tail| tail.iter().any(|b| b.is_ascii_whitespace() || *b == b'"')) {
        return None;
    }
    Some(Line::Row {
        frame: frame.round() as i64,
        time,
        shorter,
        wider,
    })
}

/// The rest of a line after a cell of `used` bytes and its separator; `None` when
/// the cell does not end there (or the line ends, which only the caller may allow).
#[inline]
fn plain_cell_end(bytes: &[u8], used: usize, separator: u8) -> Option<&[u8]> {
    (bytes.get(used) == Some(&separator)).then(|| &bytes[used + 1..])
}

/// What the rows of a stretch of lines told besides their samples.
#[derive(Default)]
struct Tally {
    first_frame: Option<i64>,
    last_frame: Option<i64>,
    jumps: usize,
    wider: usize,
    shorter: usize,
    /// The samples made missing as beyond any capture volume.
    beyond: Beyond,
}

impl Tally {
    fn count(&mut self, frame: i64, shorter: bool, wider: bool) {
        if self.first_frame.is_none() {
            self.first_frame = Some(frame);
        }
        // Frame numbers are any number the file holds: no overflow at i64::MAX.
        if self
            .last_frame
            .is_some_and(|p| p.checked_add(1) != Some(frame))
        {
            self.jumps += 1;
        }
        self.last_frame = Some(frame);
        self.shorter += usize::from(shorter);
        self.wider += usize::from(wider);
    }

    /// This tally followed by `next`'s.
    fn then(mut self, next: Tally) -> Tally {
        if let (Some(last), Some(first)) = (self.last_frame, next.first_frame)
            && last.checked_add(1) != Some(first)
        {
            self.jumps += 1;
        }
        Tally {
            first_frame: self.first_frame.or(next.first_frame),
            last_frame: next.last_frame.or(self.last_frame),
            jumps: self.jumps + next.jumps,
            wider: self.wider + next.wider,
            shorter: self.shorter + next.shorter,
            beyond: self.beyond.then(next.beyond),
        }
    }
}

struct Rows {
    positions: WithinVolume,
    times: Vec<f64>,
    frames: usize,
    first_frame: Option<i64>,
    warnings: Vec<String>,
}

impl Rows {
    fn new(positions: Vec<glam::Vec3>, times: Vec<f64>, tally: Tally, markers: usize) -> Rows {
        let width = 2 + 3 * markers;
        let mut warnings = Vec::new();
        if tally.wider > 0 {
            warnings.push(format!(
                "{} rows have values beyond the {markers} labelled markers; those columns are ignored",
                tally.wider
            ));
        }
        if tally.shorter > 0 {
            warnings.push(format!(
                "{} rows have fewer than {width} cells; the cells they lack are missing samples",
                tally.shorter
            ));
        }
        if tally.jumps > 0 {
            warnings.push(format!(
                "frame numbers do not increase by 1 at {} rows (dropped frames?)",
                tally.jumps
            ));
        }
        Rows {
            frames: times.len(),
            // Every row was made usable as it was parsed.
            positions: WithinVolume::checked(positions, tally.beyond),
            times,
            first_frame: tally.first_frame,
            warnings,
        }
    }
}

/// Room for the rows of `data`: sized from the lines actually there (not from a
/// header count), and never past what their bytes could hold ("x,y,z," takes six
/// at least).
fn reserve_for(data: &[&str], markers: usize) -> (Vec<glam::Vec3>, Vec<f64>) {
    let data_bytes: usize = data.iter().map(|l| l.len() + 1).sum();
    (
        Vec::with_capacity(data.len().saturating_mul(markers).min(data_bytes / 6)),
        Vec::with_capacity(data.len()),
    )
}

fn read_rows(
    lines: &[&str],
    from: usize,
    separator: char,
    markers: usize,
    to_mm: f32,
    options: &ReadOptions,
) -> Result<Rows, ReadError> {
    let data = lines.get(from..).unwrap_or(&[]);
    let (mut positions, mut times) = reserve_for(data, markers);
    let mut tally = Tally::default();
    let mut row: Vec<&str> = Vec::with_capacity(2 + 3 * markers);
    let mut out = vec![glam::Vec3::NAN; markers];
    for (i, line) in data.iter().enumerate() {
        let line_no = from + i + 1;
        match parse_line(line, line_no, separator, to_mm, options, &mut row, &mut out)? {
            Line::Blank => {}
            Line::Row {
                frame,
                time,
                shorter,
                wider,
            } => {
                tally.count(frame, shorter, wider);
                keep_within_volume(&mut out, &mut tally.beyond);
                times.push(time);
                positions.extend_from_slice(&out);
            }
        }
    }
    Ok(Rows::new(positions, times, tally, markers))
}

/// [`read_rows`] on every core: stretches of lines parsed apart (plain lines in
/// one pass), their tallies joined in order; the first error in the file's order.
fn read_rows_parallel(
    lines: &[&str],
    from: usize,
    separator: char,
    markers: usize,
    to_mm: f32,
    options: &ReadOptions,
) -> Result<Rows, ReadError> {
    let data = lines.get(from..).unwrap_or(&[]);
    let (mut positions, mut times) = reserve_for(data, markers);
    let data_bytes: usize = data.iter().map(|l| l.len() + 1).sum();
    let piece_bytes = super::rows::piece_bytes(data_bytes);
    let per_piece = (piece_bytes * data.len() / data_bytes.max(1)).max(64);
    let pieces: Vec<(usize, &[&str])> = data
        .chunks(per_piece)
        .enumerate()
        .map(|(k, chunk)| (from + k * per_piece, chunk))
        .collect();
    let tallies = super::rows::parse_parallel(
        &pieces,
        |(_, chunk)| chunk.len(),
        markers,
        &mut times,
        &mut positions,
        |&(first, chunk), times, positions| {
            row_lanes::with_fastest(Stretch {
                first,
                lines: chunk,
                separator,
                markers,
                to_mm,
                options,
                times,
                positions,
            })
        },
    )?;
    let tally = tallies.into_iter().fold(Tally::default(), Tally::then);
    Ok(Rows::new(positions, times, tally, markers))
}

/// A stretch of data lines to parse (the first is line `first + 1` of the file),
/// with the [`RowLanes`] the CPU has best.
struct Stretch<'a, 'l> {
    first: usize,
    lines: &'a [&'l str],
    separator: char,
    markers: usize,
    to_mm: f32,
    options: &'a ReadOptions,
    times: &'a mut [f64],
    positions: &'a mut [glam::Vec3],
}

impl WithLanes for Stretch<'_, '_> {
    type Output = Result<(usize, Tally), ReadError>;

    #[inline(always)]
    fn run<L: RowLanes>(self, lanes: L) -> Self::Output {
        let markers = self.markers;
        let sep = u8::try_from(self.separator).unwrap_or(b'\t');
        let mut tally = Tally::default();
        let mut row: Vec<&str> = Vec::with_capacity(2 + 3 * markers);
        let mut bounds = Vec::new();
        let mut rows = 0;
        for (i, line) in self.lines.iter().enumerate() {
            let out = &mut self.positions[rows * markers..(rows + 1) * markers];
            let lanes_parse =
                parse_line_lanes(lanes, line, sep, self.to_mm, self.options, &mut bounds, out);
            let (parsed, all_by_lanes) = match lanes_parse {
                Some(parsed) => parsed,
                None => match parse_line_plain(line, sep, self.to_mm, self.options, out) {
                    Some(parsed) => (parsed, false),
                    None => (
                        parse_line(
                            line,
                            self.first + i + 1,
                            self.separator,
                            self.to_mm,
                            self.options,
                            &mut row,
                            out,
                        )?,
                        false,
                    ),
                },
            };
            if let Line::Row {
                frame,
                time,
                shorter,
                wider,
            } = parsed
            {
                tally.count(frame, shorter, wider);
                // Four-cell groups hold no NaN: only a coordinate too large needs the
                // sample-by-sample check.
                if !all_by_lanes || any_beyond_volume(out) {
                    keep_within_volume(out, &mut tally.beyond);
                }
                self.times[rows] = time;
                rows += 1;
            }
        }
        Ok((rows, tally))
    }
}

/// [`parse_line_plain`] for a line of exactly the labelled markers' cells, its
/// separators found first and its samples parsed four at a time
/// ([`row_lanes`]), and whether all of them were; `None` for any other line.
#[inline(always)]
fn parse_line_lanes(
    lanes: impl RowLanes,
    line: &str,
    separator: u8,
    to_mm: f32,
    options: &ReadOptions,
    bounds: &mut Vec<usize>,
    out: &mut [glam::Vec3],
) -> Option<(Line, bool)> {
    let line = line.as_bytes();
    let (count, end) = row_lanes::line_separators(lanes, line, separator, bounds);
    if end != line.len() || count != 1 + 3 * out.len() {
        return None;
    }
    bounds[count] = line.len();
    let bounds = &bounds[..=count];
    let (frame, used) = super::decimal::parse_f64_prefix(line)?;
    if used != bounds[0] {
        return None;
    }
    let time = match bounds[1] - bounds[0] - 1 {
        0 => f64::NAN,
        len => match super::decimal::parse_f64_prefix(&line[bounds[0] + 1..]) {
            Some((time, used)) if used == len => time,
            _ => return None,
        },
    };
    // bounds[k + 1] is the separator before sample k, bounds[k + 2] where it ends.
    let all_by_lanes = row_lanes::parse_samples(
        lanes,
        line,
        &bounds[1..],
        bytemuck::cast_slice_mut(out),
        |start, end| match super::decimal::parse_f32_prefix(&line[start..]) {
            _ if start == end => Some(f32::NAN),
            Some((v, used)) if used == end - start => Some(v),
            _ => None,
        },
    )?;
    if all_by_lanes {
        // Every sample is finite: text::sample, without a branch per sample, and
        // nothing to do at all for millimetres without zeros as missing (x * 1 is x).
        if options.zeros_missing {
            for sample in out.iter_mut() {
                *sample = if *sample == glam::Vec3::ZERO {
                    glam::Vec3::NAN
                } else {
                    *sample
                };
            }
        }
        if to_mm != 1.0 {
            for sample in out.iter_mut() {
                *sample *= to_mm;
            }
        }
    } else {
        for sample in out.iter_mut() {
            *sample = text::sample(sample.x, sample.y, sample.z, to_mm, options.zeros_missing);
        }
    }
    let row = Line::Row {
        frame: frame.round() as i64,
        time,
        shorter: false,
        wider: false,
    };
    Some((row, all_by_lanes))
}

fn check_counts(header: &HeaderValues, markers: usize, frames: usize, warnings: &mut Vec<String>) {
    if let Some(n) = header.count("NumFrames")
        && n != frames
    {
        warnings.push(format!(
            "header NumFrames is {n} but the file holds {frames} frames; the data is used"
        ));
    }
    if let Some(n) = header.count("NumMarkers")
        && n != markers
    {
        warnings.push(format!(
            "header NumMarkers is {n} but the labels line names {markers} markers; the labels are used"
        ));
    }
}

/// Writes a recording as TRC (tab separated, millimetres, missing samples as empty
/// cells, each coordinate as the shortest decimal that reads back to the same f32).
pub fn write(recording: &Recording, out: &mut impl std::io::Write) -> std::io::Result<()> {
    write_with_precision(recording, None, out)
}

/// [`write`] with `decimals` digits after the point, or the shortest exact decimal.
pub fn write_with_precision(
    recording: &Recording,
    decimals: Option<usize>,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    use std::fmt::Write as _;
    let frames = recording.frame_count();
    let markers = recording.marker_count();
    let rate = recording.rate().0;
    let mut text = String::new();
    let _ = writeln!(text, "PathFileType\t4\t(X/Y/Z)\tfuri.trc");
    let _ = writeln!(
        text,
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames"
    );
    let _ = writeln!(
        text,
        "{rate}\t{rate}\t{frames}\t{markers}\tmm\t{rate}\t1\t{frames}"
    );
    text.push_str("Frame#\tTime");
    for label in recording.labels() {
        let _ = write!(text, "\t{label}\t\t");
    }
    text.push_str("\n\t");
    for m in 1..=markers {
        let _ = write!(text, "\tX{m}\tY{m}\tZ{m}");
    }
    text.push_str("\n\n");
    out.write_all(text.as_bytes())?;
    for f in 0..frames {
        text.clear();
        let time = recording.rate().time_of(crate::units::Frame(f)).0;
        let _ = write!(text, "{}\t{time:.6}", f + 1);
        for p in recording.frame_points(crate::units::Frame(f)) {
            if !p.is_finite() {
                text.push_str("\t\t\t");
                continue;
            }
            for v in [p.x, p.y, p.z] {
                let _ = match decimals {
                    Some(d) => write!(text, "\t{v:.d$}"),
                    None => write!(text, "\t{v}"),
                };
            }
        }
        text.push('\n');
        out.write_all(text.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Frame;
    use glam::Vec3;

    fn read_default(text: &str) -> Recording {
        read(text.as_bytes(), &ReadOptions::default()).unwrap()
    }

    const HEADER: &str = "PathFileType\t4\t(X/Y/Z)\tt.trc\n\
        DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";

    #[test]
    fn reads_tabs_doubled_and_trailing_with_spaces_in_labels() {
        let text = format!(
            "{HEADER}100.00\t100.00\t   2\t2\tmm\t100\t1\t2\t\n\
             Frame#\tTime\tR Knee\t\t\tL.Knee\t\t\t\n\
             \t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\n\
             \n\
             1\t0.000\t1.5\t2\t3\t4\t5\t6\t\n\
             2\t0.010\t 7 \t8\t9\t\t\t\t\n"
        );
        let rec = read_default(&text);
        assert_eq!(rec.labels(), ["R Knee", "L.Knee"]);
        assert_eq!(rec.rate(), Hz(100.0));
        assert_eq!(rec.frame_count(), 2);
        assert_eq!(rec.point(Frame(0), 0), Some(Vec3::new(1.5, 2.0, 3.0)));
        assert_eq!(rec.point(Frame(1), 0), Some(Vec3::new(7.0, 8.0, 9.0)));
        assert_eq!(rec.point(Frame(1), 1), None);
        assert!(rec.meta.warnings.is_empty(), "{:?}", rec.meta.warnings);
    }

    #[test]
    fn labels_shifted_by_an_extra_tab_are_taken_in_order() {
        // opensim-core writes `Frame#\tTime\t\tA\t\tB` (one empty cell between labels).
        let text = format!(
            "{HEADER}250\t250\t1\t2\tmm\t250\t1\t1\n\
             Frame#\tTime\t\tA\t\tB\n\
             \t\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
             \n\
             1\t0\t1\t2\t3\t4\t5\t6\n\
             2\t0.004\tNaN\t nan \tNaN\t4\t5\t6\n"
        );
        let rec = read_default(&text);
        assert_eq!(rec.labels(), ["A", "B"]);
        assert_eq!(rec.point(Frame(0), 1), Some(Vec3::new(4.0, 5.0, 6.0)));
        assert_eq!(rec.point(Frame(1), 0), None);
    }

    #[test]
    fn comma_trc_with_crlf_metres_and_a_first_frame_other_than_one() {
        let text = "PathFileType,4,(X/Y/Z),t.trc,,,\r\n\
             DataRate,CameraRate,NumFrames,NumMarkers,Units,OrigDataRate,OrigDataStartFrame,OrigNumFrames,,\r\n\
             50,50,2,1,m,50,0,2,,\r\n\
             Frame#,Time,A,,,\r\n\
             ,,X1,Y1,Z1,\r\n\
             ,,,,,\r\n\
             7,0,0.001,0.002,0.5\r\n\
             8,0.02,0.001,0.002,0.5\r\n";
        let rec = read_default(text);
        assert_eq!(rec.meta.units, LengthUnit::M);
        assert_eq!(rec.meta.first_frame, 7);
        assert_eq!(rec.rate(), Hz(50.0));
        let p = rec.point(Frame(1), 0).unwrap();
        assert!((p - Vec3::new(1.0, 2.0, 500.0)).length() < 1e-3, "{p}");
    }

    #[test]
    fn counts_that_disagree_with_the_data_are_a_warning_not_an_allocation() {
        let text = format!(
            "{HEADER}100\t100\t4000000000\t66\tmm\t100\t1\t4000000000\n\
             Frame#\tTime\tA\t\t\n\
             \t\tX1\tY1\tZ1\n\
             1\t0\t1\t2\t3\t9\t9\t9\n\
             2\t0.01\t1\t2\t3\n"
        );
        let rec = read_default(&text);
        assert_eq!(rec.frame_count(), 2);
        assert_eq!(rec.marker_count(), 1);
        let warnings = rec.meta.warnings.join(" | ");
        assert!(
            warnings.contains("NumFrames is 4000000000 but the file holds 2"),
            "{warnings}"
        );
        assert!(
            warnings.contains("NumMarkers is 66 but the labels line names 1"),
            "{warnings}"
        );
        assert!(warnings.contains("1 rows have values beyond"), "{warnings}");
    }

    #[test]
    fn a_byte_order_mark_and_crlf_are_accepted() {
        let text = format!(
            "\u{feff}{}100\t100\t1\t1\tmm\r\nFrame#\tTime\tA\t\t\r\n\t\tX1\tY1\tZ1\r\n\r\n1\t0\t1\t2\t3\r\n",
            HEADER.replace('\n', "\r\n")
        );
        assert_eq!(
            super::super::detect_format(text.as_bytes(), None).unwrap(),
            Format::Trc
        );
        let rec = read_default(&text);
        assert_eq!(rec.labels(), ["A"]);
        assert_eq!(rec.point(Frame(0), 0), Some(Vec3::new(1.0, 2.0, 3.0)));
        assert!(rec.meta.warnings.is_empty(), "{:?}", rec.meta.warnings);
    }

    #[test]
    fn zeros_are_missing_only_by_option() {
        let text = format!(
            "{HEADER}10\t10\t2\t1\tmm\t10\t1\t2\n\
             Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\
             1\t0\t0\t0\t0\n2\t0.1\t0\t1\t0\n"
        );
        let rec = read_default(&text);
        assert_eq!(rec.point(Frame(0), 0), Some(Vec3::ZERO));
        let rec = read(
            text.as_bytes(),
            &ReadOptions {
                zeros_missing: true,
            },
        )
        .unwrap();
        assert_eq!(rec.point(Frame(0), 0), None);
        assert_eq!(rec.point(Frame(1), 0), Some(Vec3::Y));
    }

    #[test]
    fn bad_cells_and_missing_header_lines_are_errors_that_say_where() {
        let text = format!(
            "{HEADER}10\t10\t2\t1\tmm\n\
             Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\
             1\t0\t0\tx\t0\n"
        );
        let err = read(text.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert_eq!(err, "line 6: column 4: 'x' is not a number");
        let err = read(b"PathFileType\t4\n1\t2\n", &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("DataRate"), "{err}");
        let text = format!("{HEADER}10\t10\t2\t1\tmm\nFrame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n");
        let err = read(text.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("no frames"), "{err}");
    }

    #[test]
    fn missing_rate_comes_from_the_time_column() {
        let text = format!(
            "{HEADER}\t\t3\t1\tmm\n\
             Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\
             1\t0\t1\t1\t1\n2\t0.5\t1\t1\t1\n3\t1.0\t1\t1\t1\n"
        );
        let rec = read_default(&text);
        assert_eq!(rec.rate(), Hz(2.0));
        assert!(rec.meta.warnings.iter().any(|w| w.contains("DataRate")));
    }

    /// A stretch parsed into buffers of its own, as its coordinates' bits.
    struct Owned {
        lines: Vec<String>,
        to_mm: f32,
        options: ReadOptions,
    }

    type Parsed = (usize, usize, usize, Beyond, Vec<u64>, Vec<u32>);

    impl WithLanes for Owned {
        type Output = Parsed;

        fn run<L: RowLanes>(self, lanes: L) -> Parsed {
            let lines: Vec<&str> = self.lines.iter().map(String::as_str).collect();
            let mut times = vec![f64::NAN; lines.len()];
            let mut positions = vec![Vec3::NAN; lines.len() * 3];
            let (rows, tally) = Stretch {
                first: 0,
                lines: &lines,
                separator: '\t',
                markers: 3,
                to_mm: self.to_mm,
                options: &self.options,
                times: &mut times,
                positions: &mut positions,
            }
            .run(lanes)
            .unwrap();
            let coordinates: &[f32] = bytemuck::cast_slice(&positions);
            (
                rows,
                tally.shorter,
                tally.wider,
                tally.beyond,
                times.iter().map(|t| t.to_bits()).collect(),
                coordinates.iter().map(|v| v.to_bits()).collect(),
            )
        }
    }

    #[test]
    fn the_scalar_and_the_vector_lanes_parse_a_stretch_to_the_same_bits() {
        let mut lines = Vec::new();
        for f in 0..120u32 {
            let mut line = format!("{}\t{:.6}", f + 1, f64::from(f) / 100.0);
            for m in 0..3u32 {
                let v = f64::from(f * 11 + m * 5);
                line.push_str(&match (f + m) % 7 {
                    0 => "\t\t\t".to_string(),
                    1 => format!("\t{:.9}\t0\t0", v / 1e3),
                    2 => format!("\t{v:e}\t-0\t2e8"),
                    3 => "\t0\t0\t0".to_string(),
                    _ => format!("\t{v:.1}\t-{:.2}\t{:.3}", v / 3.0, v / 7.0),
                });
            }
            // Rows shorter and wider than the labels, now and then.
            match f % 40 {
                13 => line.truncate(line.rfind('\t').unwrap_or(0)),
                27 => line.push_str("\t5"),
                _ => {}
            }
            lines.push(line);
        }
        for (to_mm, zeros_missing) in [(1.0, false), (1.0, true), (1000.0, false)] {
            let results = row_lanes::with_each(|| Owned {
                lines: lines.clone(),
                to_mm,
                options: ReadOptions { zeros_missing },
            });
            let (first, rest) = results.split_first().expect("the scalar lanes");
            assert_eq!(
                (first.0, first.1, first.2),
                (120, 3, 3),
                "{to_mm} {zeros_missing}"
            );
            assert!(
                first.3 != Beyond::default(),
                "no coordinate beyond the volume"
            );
            for other in rest {
                assert_eq!(other, first, "{to_mm} {zeros_missing}");
            }
        }
    }
}
