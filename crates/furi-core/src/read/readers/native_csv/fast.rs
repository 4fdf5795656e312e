//! furi CSV at the speed of memory: lines found by memchr, each line's cells parsed
//! in one pass (a plain decimal by [`decimal`], anything else as the csv-crate
//! reader parses a cell), pieces of the file on every core.
//!
//! It reads what the csv-crate reader reads, with the same bits, or says it cannot
//! ([`Unusual`]): a quote, a lone carriage return, a cell that is no number, a row
//! of the wrong width, bytes that are not text. The caller then reads the file with
//! the csv-crate reader, whose answer (a recording or the error it names) is the
//! format's definition; so every error message stays the one it was.

use super::{Header, parse_cell, parse_header};
use crate::read::readers::decimal::{self, Parts};
use crate::read::readers::rows;
use glam::Vec3;

/// The file is not one the fast reader is sure to read as the csv-crate reader
/// does: read it with that one.
#[derive(Debug)]
pub(super) struct Unusual;

/// The header and where the data starts.
pub(super) struct Layout {
    pub header: Header,
    pub data_start: usize,
}

/// Finds the header line: the first that is neither empty, a `#` comment nor blank
/// cells; `None` if the head holds none (yet) or it is unusual.
pub(crate) fn find_header(bytes: &[u8]) -> Result<Option<Layout>, Unusual> {
    let mut at = 0;
    while at < bytes.len() {
        let Some(end) = memchr::memchr(b'\n', &bytes[at..]).map(|i| at + i) else {
            // A header must end with a line break to be known whole.
            return Ok(None);
        };
        let line = &bytes[at..end];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let next = end + 1;
        if line.is_empty() || line[0] == b'#' || is_blank(line) {
            at = next;
            continue;
        }
        if line.iter().any(|&b| b == b'"' || b == b'\r') {
            return Err(Unusual);
        }
        let text = std::str::from_utf8(line).map_err(|_| Unusual)?;
        let record = csv::StringRecord::from(text.split(',').collect::<Vec<_>>());
        let header = parse_header(&record, 0).map_err(|_| Unusual)?;
        return Ok(Some(Layout {
            header,
            data_start: next,
        }));
    }
    Ok(None)
}

/// A row whose cells are all empty or spaces, which the csv-crate reader skips.
fn is_blank(line: &[u8]) -> bool {
    line.iter().all(|&b| b == b',' || b.is_ascii_whitespace())
}

/// Parses whole lines of data into `times` and `positions`, on every core.
pub(crate) fn parse_data(
    data: &[u8],
    header: &Header,
    times: &mut Vec<f64>,
    positions: &mut Vec<Vec3>,
) -> Result<(), Unusual> {
    let pieces = rows::pieces(data, rows::piece_bytes(data.len()));
    let markers = header.labels.len();
    rows::parse_parallel(
        &pieces,
        |piece| rows::line_count(piece),
        markers,
        times,
        positions,
        |piece, times, positions| parse_piece(piece, header.has_frame, markers, times, positions),
    )?;
    Ok(())
}

fn parse_piece(
    piece: &[u8],
    has_frame: bool,
    markers: usize,
    times: &mut [f64],
    positions: &mut [Vec3],
) -> Result<(usize, ()), Unusual> {
    let mut rows = 0;
    let mut cells = vec![Parts::default(); 1 + 3 * markers];
    for line in rows::lines(piece) {
        if line.is_empty() || line[0] == b'#' {
            continue;
        }
        let row = &mut positions[rows * markers..(rows + 1) * markers];
        match parse_row(line, has_frame, &mut cells, row) {
            Some(time) if !time.is_nan() => {
                times[rows] = time;
                rows += 1;
            }
            _ if is_blank(line) => {}
            _ => return Err(Unusual),
        }
    }
    Ok((rows, ()))
}

/// One data row: its time, and its samples into `row`; `None` where the fast
/// reader cannot be sure. The cells are found first (into `cells`, one for the
/// time and three a sample), then turned into numbers.
#[inline]
fn parse_row(line: &[u8], has_frame: bool, cells: &mut [Parts], row: &mut [Vec3]) -> Option<f64> {
    let mut rest = line;
    if has_frame {
        // The csv-crate reader never parses the frame cell, only checks that the row
        // is text: any printable ASCII is what it reads too.
        let end = memchr::memchr(b',', rest)?;
        if !rest[..end]
            .iter()
            .all(|&b| (0x20..0x7f).contains(&b) && b != b'"' || b == b'\t')
        {
            return None;
        }
        rest = &rest[end + 1..];
    }
    let last = cells.len() - 1;
    for (k, parts) in cells.iter_mut().enumerate() {
        *parts = cell(&mut rest, k == last)?;
    }
    for (sample, xyz) in row.iter_mut().zip(cells[1..].chunks_exact(3)) {
        *sample = Vec3::new(
            xyz[0].value() as f32,
            xyz[1].value() as f32,
            xyz[2].value() as f32,
        );
    }
    Some(cells[0].value())
}

/// The cell at the start of `rest`, moving past it and its comma; the last cell of
/// a row must end the line. NaN for a missing sample.
#[inline(always)]
fn cell(rest: &mut &[u8], last: bool) -> Option<Parts> {
    let bytes = *rest;
    let (parts, used) = match decimal::parse_parts_prefix(bytes) {
        Some((parts, used)) if ends_cell(bytes, used, last) => (parts, used),
        _ => {
            let end = if last {
                if memchr::memchr(b',', bytes).is_some() {
                    return None;
                }
                bytes.len()
            } else {
                memchr::memchr(b',', bytes)?
            };
            (Parts::exact(parse_cell(&bytes[..end], 0, 0).ok()?), end)
        }
    };
    *rest = if last {
        &bytes[used..]
    } else {
        &bytes[used + 1..]
    };
    Some(parts)
}

#[inline(always)]
fn ends_cell(bytes: &[u8], used: usize, last: bool) -> bool {
    if last {
        used == bytes.len()
    } else {
        bytes.get(used) == Some(&b',')
    }
}
