//! furi CSV at the speed of memory: lines found by memchr, each line's commas found
//! eight bytes at a time and then its cells parsed (a plain decimal by [`decimal`],
//! anything else as the csv-crate reader parses a cell), pieces of the file on every
//! core.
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
    let mut commas = Vec::with_capacity(cells.len() + 1);
    for line in rows::lines(piece) {
        if line.is_empty() || line[0] == b'#' {
            continue;
        }
        let row = &mut positions[rows * markers..(rows + 1) * markers];
        match parse_row(line, has_frame, &mut cells, &mut commas, row) {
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
/// reader cannot be sure. The commas are found first (into `commas`), so that each
/// cell's parse starts where the cell does, not where the cell before it ended
/// (no cell waits for the one before), then the cells are parsed (into `cells`, one
/// for the time and three a sample), then turned into numbers.
#[inline]
fn parse_row(
    line: &[u8],
    has_frame: bool,
    cells: &mut [Parts],
    commas: &mut Vec<usize>,
    row: &mut [Vec3],
) -> Option<f64> {
    find_commas(line, commas);
    // A row of another width is the csv-crate reader's to judge.
    if commas.len() != cells.len() - 1 + usize::from(has_frame) {
        return None;
    }
    let mut ends = commas.iter().copied().chain(std::iter::once(line.len()));
    let mut start = 0;
    if has_frame {
        // The csv-crate reader never parses the frame cell, only checks that the row
        // is text: any printable ASCII is what it reads too.
        let end = ends.next()?;
        if !line[..end]
            .iter()
            .all(|&b| (0x20..0x7f).contains(&b) && b != b'"' || b == b'\t')
        {
            return None;
        }
        start = end + 1;
    }
    for (parts, end) in cells.iter_mut().zip(ends) {
        *parts = cell(line, start, end)?;
        start = end + 1;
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

/// The cell `line[start..end]`: a plain decimal read from the word that ends where
/// the cell does, else from the line onwards (whose bytes after the cell the word
/// parser may look at), else as the csv-crate reader parses a cell. NaN for a
/// missing sample.
#[inline(always)]
fn cell(line: &[u8], start: usize, end: usize) -> Option<Parts> {
    if let Some(parts) = decimal::parse_cell_ending(line, start, end) {
        return Some(parts);
    }
    match decimal::parse_parts_prefix(&line[start..]) {
        Some((parts, used)) if used == end - start => Some(parts),
        _ => Some(Parts::exact(parse_cell(&line[start..end], 0, 0).ok()?)),
    }
}

/// The offsets of the commas of `line`, in order, into `commas`: eight bytes at a
/// time, each comma one bit of a word.
#[inline]
fn find_commas(line: &[u8], commas: &mut Vec<usize>) {
    commas.clear();
    let words = line.chunks_exact(8);
    let tail = words.remainder();
    for (w, word) in words.enumerate() {
        let mut marks = commas_in(u64::from_le_bytes(word.try_into().unwrap_or([0; 8])));
        while marks != 0 {
            commas.push(w * 8 + (marks.trailing_zeros() / 8) as usize);
            marks &= marks - 1;
        }
    }
    let tail_start = line.len() - tail.len();
    commas.extend(
        tail.iter()
            .enumerate()
            .filter(|&(_, &b)| b == b',')
            .map(|(i, _)| tail_start + i),
    );
}

/// The high bit of every byte of `word` that is a comma, exactly (no carry crosses a
/// byte: the seven low bits are tested apart from the high one).
#[inline(always)]
fn commas_in(word: u64) -> u64 {
    const LOW: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    let x = word ^ 0x2C2C_2C2C_2C2C_2C2C;
    // A zero byte (a comma) is the only one that stays below 0x80 here.
    !(((x & LOW).wrapping_add(LOW)) | x) & !LOW
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commas_are_found_in_words_and_in_the_tail_and_nothing_else_is() {
        let mut commas = Vec::new();
        for line in [
            &b""[..],
            b",",
            b"1,2",
            b"0,0.008333,229.1,1632.3,-62.8,,7",
            b",,,,,,,,,,,,,,,,,",
            // Bytes one off a comma ('+', '-'), and bytes with the high bit set.
            b"+-,\xac\xff,\x2c\x2b\x2d\x8c,",
        ] {
            find_commas(line, &mut commas);
            let expected: Vec<usize> = (0..line.len()).filter(|&i| line[i] == b',').collect();
            assert_eq!(commas, expected, "{}", String::from_utf8_lossy(line));
        }
    }
}
