//! furi's native CSV: `frame,time,<label>_x,<label>_y,<label>_z,...`, millimetres.
//!
//! `frame` is optional, `time` is in seconds; a label may contain `_` (the axis is the
//! suffix after the last `_`); an empty cell or `NaN` is a missing sample; lines that
//! start with `#` before the header are comments.

use crate::error::ReadError;
use crate::recording::{Beyond, Format, LengthUnit, Recording, SourceMeta, WithinVolume};
use crate::units::Hz;
use glam::Vec3;

mod fast;

/// Whether a line is a native CSV header.
pub(crate) fn looks_like_header(line: &str) -> bool {
    let cells: Vec<&str> = line
        .split(',')
        .map(|c| c.trim().trim_matches('"'))
        .collect();
    let start = match cells.first() {
        Some(c) if c.eq_ignore_ascii_case("frame") => 1,
        _ => 0,
    };
    cells
        .get(start)
        .is_some_and(|c| c.eq_ignore_ascii_case("time"))
        && cells.len() > start + 1
        && cells[start + 1..].iter().all(|c| axis_suffix(c).is_some())
}

fn axis_suffix(cell: &str) -> Option<(&str, usize)> {
    let (label, axis) = cell.rsplit_once('_')?;
    let axis = match axis {
        "x" | "X" => 0,
        "y" | "Y" => 1,
        "z" | "Z" => 2,
        _ => return None,
    };
    (!label.is_empty()).then_some((label, axis))
}

struct Header {
    has_frame: bool,
    labels: Vec<String>,
}

fn parse_header(cells: &csv::StringRecord, line: usize) -> Result<Header, ReadError> {
    let cells: Vec<&str> = cells.iter().map(str::trim).collect();
    let has_frame = cells
        .first()
        .is_some_and(|c| c.eq_ignore_ascii_case("frame"));
    let start = usize::from(has_frame);
    if !cells
        .get(start)
        .is_some_and(|c| c.eq_ignore_ascii_case("time"))
    {
        return Err(ReadError::syntax(
            line,
            "the header must start with 'frame,time' or 'time'",
        ));
    }
    let coords = &cells[start + 1..];
    if coords.is_empty() || !coords.len().is_multiple_of(3) {
        return Err(ReadError::syntax(
            line,
            format!("{} coordinate columns is not a multiple of 3", coords.len()),
        ));
    }
    let mut labels = Vec::with_capacity(coords.len() / 3);
    for (m, triple) in coords.chunks(3).enumerate() {
        let mut label = None;
        for (axis, cell) in triple.iter().enumerate() {
            match axis_suffix(cell) {
                Some((l, a)) if a == axis && label.is_none_or(|prev| prev == l) => label = Some(l),
                _ => {
                    return Err(ReadError::syntax(
                        line,
                        format!(
                            "column {} is '{cell}', expected '{}_{}'",
                            start + 2 + m * 3 + axis,
                            label.unwrap_or("<label>"),
                            ["x", "y", "z"][axis]
                        ),
                    ));
                }
            }
        }
        let label = label.unwrap_or_default().to_string();
        if labels.contains(&label) {
            return Err(ReadError::syntax(
                line,
                format!("marker '{label}' appears twice in the header"),
            ));
        }
        labels.push(label);
    }
    Ok(Header { has_frame, labels })
}

/// A number cell; NaN for a missing sample. Parsed as f64 so that a long time column
/// keeps its printed precision (the rate is measured from it).
fn parse_cell(cell: &[u8], line: usize, column: usize) -> Result<f64, ReadError> {
    let cell = cell.trim_ascii();
    if cell.is_empty() || cell.eq_ignore_ascii_case(b"nan") {
        return Ok(f64::NAN);
    }
    fast_float2::parse::<f64, _>(cell)
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            ReadError::syntax(
                line,
                format!(
                    "column {column}: '{}' is not a number",
                    String::from_utf8_lossy(cell)
                ),
            )
        })
}

/// A row's bytes must be UTF-8; the error names the first byte that is not, by its
/// column in the line.
fn check_utf8(row: &csv::ByteRecord, line: usize) -> Result<(), ReadError> {
    let Err(e) = std::str::from_utf8(row.as_slice()) else {
        return Ok(());
    };
    let bad = e.valid_up_to();
    // `as_slice` holds the fields without their delimiters: add one per field before.
    let mut seen = 0;
    let mut delimiters = 0;
    for field in row.iter() {
        if bad < seen + field.len() {
            break;
        }
        seen += field.len();
        delimiters += 1;
    }
    let byte = row
        .as_slice()
        .get(bad)
        .map_or("?".to_string(), |b| format!("0x{b:02x}"));
    Err(ReadError::syntax(
        line,
        format!(
            "byte {byte} at column {} is not UTF-8 text (furi CSV is UTF-8)",
            bad + delimiters + 1
        ),
    ))
}

/// Reads a native CSV file from memory: by the fast reader, or by the csv-crate
/// reader where the fast one is not sure (see `fast`), with the same result.
pub fn read(bytes: &[u8]) -> Result<Recording, ReadError> {
    match read_fast(bytes) {
        Some((header, times, positions)) => finish(header, times, positions),
        None => read_with_csv_crate(bytes),
    }
}

/// The fast reader alone, `None` where it hands the file to the csv-crate reader:
/// for the tests that hold the two to the same bits, and the benchmarks.
pub fn read_fast_only(bytes: &[u8]) -> Option<Result<Recording, ReadError>> {
    read_fast(bytes).map(|(header, times, positions)| finish(header, times, positions))
}

fn read_fast(bytes: &[u8]) -> Option<(Header, Vec<f64>, WithinVolume)> {
    let layout = fast::find_header(bytes).ok()??;
    let (mut times, mut positions) = (Vec::new(), Vec::new());
    let beyond = fast::parse_data(
        &bytes[layout.data_start..],
        &layout.header,
        &mut times,
        &mut positions,
    )
    .ok()?;
    Some((
        layout.header,
        times,
        WithinVolume::checked(positions, beyond),
    ))
}

/// Reads a native CSV file from memory with the csv crate, a row at a time: the
/// reader that defines the format's results and errors (the fast reader is tested
/// against it, and hands it every file it is not sure of).
pub fn read_with_csv_crate(bytes: &[u8]) -> Result<Recording, ReadError> {
    read_from_sized(bytes, bytes.len() as u64)
}

/// How much of a stream the fast reader parses at a time. Each chunk is one hand-out
/// of pieces to the thread pool: at 64 KiB (the csv-crate reader's buffer) that
/// overhead was a quarter of `furi info`'s CPU time on the 3-minute session; at
/// 256 KiB the peak of `furi info` is 0.4 MiB higher, that of `furi analyze` the
/// same, and at 1 MiB `furi info`'s was 2.2 MiB higher. (A second buffer, to read
/// the next chunk while one is parsed, measured 0.3 MiB more at the peak of `furi
/// analyze` for no time to speak of.)
const STREAM_CHUNK: usize = 256 * 1024;

/// How far into a stream the header is looked for.
const HEADER_SEARCH_BYTES: usize = 4 * 1024 * 1024;

/// Appends up to a chunk of `source` to `buffer`; whether the stream has ended.
fn fill(source: &mut impl std::io::Read, buffer: &mut Vec<u8>) -> Result<bool, ReadError> {
    use std::io::Read;
    let got = source.take(STREAM_CHUNK as u64).read_to_end(buffer)?;
    Ok(got == 0)
}

/// Reads native CSV from a stream of about `size_hint` bytes with the fast reader,
/// a chunk at a time (its rows on every core); `Ok(None)` when the
/// file is one for the csv-crate reader (read it again from the start with
/// [`read_from_sized`]).
pub fn read_stream_fast(
    mut source: impl std::io::Read,
    size_hint: u64,
) -> Result<Option<Recording>, ReadError> {
    let mut buffer: Vec<u8> = Vec::with_capacity(STREAM_CHUNK + 4096);
    let mut at_end = false;
    let layout = loop {
        match fast::find_header(&buffer) {
            Ok(Some(layout)) => break layout,
            Ok(None) if !at_end && buffer.len() < HEADER_SEARCH_BYTES => {
                at_end = fill(&mut source, &mut buffer)?
            }
            _ => return Ok(None),
        }
    };
    buffer.drain(..layout.data_start);
    let header = layout.header;
    let most_samples = usize::try_from(size_hint / 6).unwrap_or(0);
    let mut times = Vec::new();
    let mut positions = Vec::with_capacity(most_samples);
    let mut beyond = Beyond::default();
    loop {
        if !at_end && buffer.len() < STREAM_CHUNK {
            at_end = fill(&mut source, &mut buffer)?;
            continue;
        }
        let whole = if at_end {
            buffer.len()
        } else {
            match memchr::memrchr(b'\n', &buffer) {
                Some(i) => i + 1,
                // A line longer than the buffer: read on until it ends.
                None => {
                    at_end = fill(&mut source, &mut buffer)?;
                    continue;
                }
            }
        };
        match fast::parse_data(&buffer[..whole], &header, &mut times, &mut positions) {
            Ok(chunk) => beyond = beyond.then(chunk),
            Err(_) => return Ok(None),
        }
        buffer.drain(..whole);
        if at_end {
            break;
        }
    }
    finish(header, times, WithinVolume::checked(positions, beyond)).map(Some)
}

/// Reads a native CSV file from a stream of about `size_hint` bytes, one row at a
/// time, so that a long take is never held in memory as text; room for the samples is
/// reserved once (never touched beyond what the file fills), instead of growing by
/// doubling, which would hold two copies at the peak.
pub(crate) fn read_from_sized(
    source: impl std::io::Read,
    size_hint: u64,
) -> Result<Recording, ReadError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(source);
    // Byte records: the numbers are ASCII, and UTF-8 checks on every cell cost more
    // than the parsing.
    let mut row = csv::ByteRecord::new();
    let line_of = |row: &csv::ByteRecord| row.position().map_or(0, |p| p.line() as usize);
    let csv_error = |e: csv::Error| match e.kind() {
        csv::ErrorKind::Utf8 { pos, .. } => ReadError::syntax(
            pos.as_ref().map_or(0, |p| p.line() as usize),
            "not UTF-8 text",
        ),
        csv::ErrorKind::Io(_) => ReadError::Io(std::io::Error::other(e.to_string())),
        _ => ReadError::syntax(e.position().map_or(0, |p| p.line() as usize), e.to_string()),
    };
    let header = loop {
        if !reader.read_byte_record(&mut row).map_err(csv_error)? {
            return Err(ReadError::invalid("no header line"));
        }
        if !row.iter().all(|c| c.trim_ascii().is_empty()) {
            let line = line_of(&row);
            check_utf8(&row, line)?;
            let text = csv::StringRecord::from_byte_record(row.clone())
                .map_err(|_| ReadError::syntax(line, "not UTF-8 text"))?;
            break parse_header(&text, line)?;
        }
    };
    let time_col = usize::from(header.has_frame);
    let width = time_col + 1 + header.labels.len() * 3;
    // A sample is at least "x,y,z," with one digit each: the hint's bound on samples.
    let most_samples = usize::try_from(size_hint / 6).unwrap_or(0);
    let mut times = Vec::new();
    let mut positions = Vec::with_capacity(most_samples);
    while reader.read_byte_record(&mut row).map_err(csv_error)? {
        let line = line_of(&row);
        if row.iter().all(|c| c.trim_ascii().is_empty()) {
            continue;
        }
        check_utf8(&row, line)?;
        if row.len() != width {
            return Err(ReadError::syntax(
                line,
                format!("{} cells, the header has {width}", row.len()),
            ));
        }
        let time = parse_cell(&row[time_col], line, time_col + 1)?;
        if time.is_nan() {
            return Err(ReadError::syntax(line, "the time cell is empty"));
        }
        times.push(time);
        for m in 0..header.labels.len() {
            let c = time_col + 1 + m * 3;
            positions.push(Vec3::new(
                parse_cell(&row[c], line, c + 1)? as f32,
                parse_cell(&row[c + 1], line, c + 2)? as f32,
                parse_cell(&row[c + 2], line, c + 3)? as f32,
            ));
        }
    }
    finish(header, times, WithinVolume::check(positions))
}

/// The recording from the rows both readers parse.
fn finish(
    header: Header,
    times: Vec<f64>,
    mut positions: WithinVolume,
) -> Result<Recording, ReadError> {
    positions.shrink_to_fit();
    let rate = rate_from_times(&times)?;
    let mut meta = SourceMeta::new(Format::NativeCsv);
    meta.units = LengthUnit::Mm;
    meta.first_frame = 0;
    Recording::within_volume(rate, header.labels, positions, meta)
}

/// The sampling rate from a time column, which must increase steadily.
pub(crate) fn rate_from_times(times: &[f64]) -> Result<Hz, ReadError> {
    if times.len() < 2 {
        return Err(ReadError::invalid(format!(
            "{} frames: at least 2 are needed to know the rate",
            times.len()
        )));
    }
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if let Some(bad) = steps.iter().position(|&d| d.is_nan() || d <= 0.0) {
        return Err(ReadError::invalid(format!(
            "time does not increase at data row {} ({} then {})",
            bad + 2,
            times[bad],
            times[bad + 1]
        )));
    }
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    // Times are printed rounded; a step far from the median means dropped or repeated frames.
    if let Some(bad) = times
        .windows(2)
        .position(|w| ((w[1] - w[0]) - median).abs() > 0.5 * median)
    {
        return Err(ReadError::invalid(format!(
            "time step at data row {} is {:.6} s, the file's usual step is {:.6} s (frames dropped or not evenly spaced)",
            bad + 2,
            times[bad + 1] - times[bad],
            median
        )));
    }
    let duration = times[times.len() - 1] - times[0];
    let rate = (times.len() - 1) as f64 / duration;
    Ok(Hz(round_rate(rate, time_resolution(times) / duration)))
}

/// The decimal step the times were printed with (1 ms for `0.001`, `0.034`...).
fn time_resolution(times: &[f64]) -> f64 {
    (0..=9)
        .map(|d| 10f64.powi(-d))
        .find(|r| {
            times
                .iter()
                .all(|t| ((t / r) - (t / r).round()).abs() < 1e-3)
        })
        .unwrap_or(1e-9)
}

/// Rounds a rate measured from printed times to the whole rate it was recorded at,
/// when the printing alone (`relative_error`) explains the difference: 119.9976 Hz
/// from times printed to 1 us over 17 ms is 120 Hz, but 65.0364 Hz over 7 s is not 65.
fn round_rate(rate: f64, relative_error: f64) -> f64 {
    let nearest = rate.round();
    if (rate - nearest).abs() <= relative_error * rate + 1e-9 {
        nearest
    } else {
        rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Frame;

    #[test]
    fn reads_labels_with_underscores_missing_cells_and_comments() {
        let text = "# made by hand\nframe,time,L_ASI_x,L_ASI_y,L_ASI_z,b_x,b_y,b_z\n\
                    0,0.00,1,2,3,,NaN,\n1,0.01,4,5,6,7,8,9\n2,0.02,1,1,1,1,1,1\n";
        let rec = read(text.as_bytes()).unwrap();
        assert_eq!(rec.labels(), ["L_ASI", "b"]);
        assert_eq!(rec.rate(), Hz(100.0));
        assert_eq!(rec.point(Frame(0), 1), None);
        assert_eq!(rec.point(Frame(1), 1), Some(Vec3::new(7.0, 8.0, 9.0)));
    }

    #[test]
    fn rates_are_rounded_only_within_the_printing_precision() {
        // 65.0364 Hz printed to 6 decimals over 2 s stays 65.0364 Hz.
        let times: Vec<f64> = (0..131)
            .map(|f| (f as f64 / 65.036_42 * 1e6).round() / 1e6)
            .collect();
        let rate = rate_from_times(&times).unwrap().0;
        assert!((rate - 65.036_42).abs() < 1e-4, "{rate}");
        // 30 Hz printed to 3 decimals over 1 s is 30 Hz.
        let times: Vec<f64> = (0..31)
            .map(|f| (f as f64 / 30.0 * 1e3).round() / 1e3)
            .collect();
        assert_eq!(rate_from_times(&times).unwrap(), Hz(30.0));
    }

    #[test]
    fn time_only_header_is_accepted() {
        let rec = read(b"time,a_x,a_y,a_z\n0,1,2,3\n0.5,1,2,3\n").unwrap();
        assert_eq!(rec.rate(), Hz(2.0));
    }

    #[test]
    fn errors_say_where() {
        let err = read(b"time,a_x,a_y,a_z\n0,1,2,3\n0.1,1,x,3\n")
            .unwrap_err()
            .to_string();
        assert_eq!(err, "line 3: column 3: 'x' is not a number");
        let err = read(b"time,a_x,a_y,a_z\n0,1,2,3\n0.1,1,2\n")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("line 3: 3 cells"), "{err}");
        let err = read(b"time,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("does not increase"), "{err}");
        let err = read(b"time,a_x,a_z,a_y\n0,1,2,3\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("expected 'a_y'"), "{err}");
    }
}

/// Writes a recording as native CSV (millimetres, missing samples as empty cells,
/// one decimal more than the 0.1 mm that optical capture resolves).
pub fn write(recording: &Recording, out: &mut impl std::io::Write) -> std::io::Result<()> {
    write_with_precision(recording, 2, out)
}

/// Writes native CSV with `decimals` digits after the point.
pub fn write_with_precision(
    recording: &Recording,
    decimals: usize,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    let mut line = String::from("frame,time");
    for label in recording.labels() {
        line.push_str(&format!(",{label}_x,{label}_y,{label}_z"));
    }
    line.push('\n');
    out.write_all(line.as_bytes())?;
    let rate = recording.rate();
    for f in 0..recording.frame_count() {
        line.clear();
        let time = rate.time_of(crate::units::Frame(f)).0;
        line.push_str(&format!("{f},{time:.6}"));
        for p in recording.frame_points(crate::units::Frame(f)) {
            if p.is_finite() {
                line.push_str(&format!(
                    ",{:.d$},{:.d$},{:.d$}",
                    p.x,
                    p.y,
                    p.z,
                    d = decimals
                ));
            } else {
                line.push_str(",,,");
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod write_tests {
    use super::*;

    #[test]
    fn write_then_read_gives_the_same_recording() {
        let text = "frame,time,a_x,a_y,a_z,b_c_x,b_c_y,b_c_z\n0,0,1.5,2,3,,,\n1,0.008333,4,5,6,7,8,9\n2,0.016667,1,1,1,1,1,1\n";
        let rec = read(text.as_bytes()).unwrap();
        assert_eq!(rec.rate(), Hz(120.0));
        let mut out = Vec::new();
        write(&rec, &mut out).unwrap();
        let again = read(&out).unwrap();
        assert_eq!(again.labels(), rec.labels());
        assert_eq!(again.rate(), rec.rate());
        assert_eq!(again.positions().len(), rec.positions().len());
        for (a, b) in again.positions().iter().zip(rec.positions()) {
            assert!(a.is_nan() && b.is_nan() || (*a - *b).length() < 1e-3);
        }
    }
}
