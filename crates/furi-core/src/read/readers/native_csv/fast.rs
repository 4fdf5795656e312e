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
use crate::read::readers::row_lanes::{self, RowLanes, WithLanes};
use crate::read::readers::rows;
use crate::recording::{Beyond, any_beyond_volume, keep_within_volume};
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

/// Parses whole lines of data into `times` and `positions`, on every core, each
/// row made usable by [`keep_within_volume`]; what that found.
pub(crate) fn parse_data(
    data: &[u8],
    header: &Header,
    times: &mut Vec<f64>,
    positions: &mut Vec<Vec3>,
) -> Result<Beyond, Unusual> {
    let pieces = rows::pieces(data, rows::piece_bytes(data.len()));
    let markers = header.labels.len();
    let beyond = rows::parse_parallel(
        &pieces,
        |piece| rows::line_count(piece),
        markers,
        times,
        positions,
        |piece, times, positions| parse_piece(piece, header.has_frame, markers, times, positions),
    )?;
    Ok(beyond.into_iter().fold(Beyond::default(), Beyond::then))
}

fn parse_piece(
    piece: &[u8],
    has_frame: bool,
    markers: usize,
    times: &mut [f64],
    positions: &mut [Vec3],
) -> Result<(usize, Beyond), Unusual> {
    row_lanes::with_fastest(Piece {
        piece,
        has_frame,
        markers,
        times,
        positions,
    })
}

/// A piece to parse, with the [`RowLanes`] the CPU has best.
struct Piece<'a> {
    piece: &'a [u8],
    has_frame: bool,
    markers: usize,
    times: &'a mut [f64],
    positions: &'a mut [Vec3],
}

impl WithLanes for Piece<'_> {
    type Output = Result<(usize, Beyond), Unusual>;

    #[inline(always)]
    fn run<L: RowLanes>(self, lanes: L) -> Self::Output {
        let mut rows = 0;
        let mut beyond = Beyond::default();
        let mut bounds = Vec::new();
        let mut rest = self.piece;
        while !rest.is_empty() {
            let (commas, end) = row_lanes::line_separators(lanes, rest, b',', &mut bounds);
            let line = &rest[..end];
            rest = rest.get(end + 1..).unwrap_or_default();
            let line = line.strip_suffix(b"\r").unwrap_or(line);
            if line.is_empty() || line[0] == b'#' {
                continue;
            }
            let row = &mut self.positions[rows * self.markers..(rows + 1) * self.markers];
            match parse_row(lanes, line, commas, self.has_frame, &mut bounds, row) {
                Some((time, all_by_lanes)) if !time.is_nan() => {
                    // Four-cell groups hold no NaN: only a coordinate too large needs
                    // the sample-by-sample check.
                    if !all_by_lanes || any_beyond_volume(row) {
                        keep_within_volume(row, &mut beyond);
                    }
                    self.times[rows] = time;
                    rows += 1;
                }
                _ if is_blank(line) => {}
                _ => return Err(Unusual),
            }
        }
        Ok((rows, beyond))
    }
}

/// One data row: its time, its samples into `row`, and whether all of them were
/// parsed four at a time; `None` where the fast reader cannot be sure. Its `commas`
/// were found first (into `bounds`), so that each cell's parse starts where the cell
/// does, not where the cell before it ended (no cell waits for the one before); the
/// samples are parsed four at a time, and any four that are not all short plain
/// decimals one by one.
#[inline(always)]
fn parse_row(
    lanes: impl RowLanes,
    line: &[u8],
    commas: usize,
    has_frame: bool,
    bounds: &mut [usize],
    row: &mut [Vec3],
) -> Option<(f64, bool)> {
    // A row of another width is the csv-crate reader's to judge.
    if commas != 3 * row.len() + usize::from(has_frame) {
        return None;
    }
    bounds[commas] = line.len();
    let bounds = &bounds[..=commas];
    let mut start = 0;
    if has_frame {
        // The csv-crate reader never parses the frame cell, only checks that the row
        // is text: any printable ASCII is what it reads too.
        let end = bounds[0];
        if !line[..end]
            .iter()
            .all(|&b| (0x20..0x7f).contains(&b) && b != b'"' || b == b'\t')
        {
            return None;
        }
        start = end + 1;
    }
    let time_bound = usize::from(has_frame);
    let time = cell(line, start, bounds[time_bound])?.value();
    // bounds[k] is the comma before sample k, bounds[k + 1] where it ends.
    let bounds = &bounds[time_bound..];
    let all_by_lanes = row_lanes::parse_samples(
        lanes,
        line,
        bounds,
        bytemuck::cast_slice_mut(row),
        |start, end| Some(cell(line, start, end)?.value() as f32),
    )?;
    Some((time, all_by_lanes))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A piece parsed into buffers of its own.
    struct Owned {
        piece: Vec<u8>,
        markers: usize,
    }

    impl WithLanes for Owned {
        type Output = (Result<(usize, Beyond), ()>, Vec<u64>, Vec<u32>);

        fn run<L: RowLanes>(self, lanes: L) -> Self::Output {
            let rows = rows::line_count(&self.piece);
            let mut times = vec![f64::NAN; rows];
            let mut positions = vec![Vec3::NAN; rows * self.markers];
            let parsed = Piece {
                piece: &self.piece,
                has_frame: true,
                markers: self.markers,
                times: &mut times,
                positions: &mut positions,
            }
            .run(lanes)
            .map_err(|_| ());
            let coordinates: &[f32] = bytemuck::cast_slice(&positions);
            (
                parsed,
                times.iter().map(|t| t.to_bits()).collect(),
                coordinates.iter().map(|v| v.to_bits()).collect(),
            )
        }
    }

    #[test]
    fn the_scalar_and_the_vector_lanes_parse_a_piece_to_the_same_bits() {
        // Cells the four-at-a-time parse takes and cells it hands on: gaps, long
        // decimals, exponents, a sign, a coordinate beyond any capture volume, a
        // comment, a blank row, carriage returns.
        let mut text = String::new();
        for f in 0..200u32 {
            text.push_str(&format!("{f},{:.6}", f64::from(f) / 120.0));
            for m in 0..5u32 {
                let v = f64::from(f * 7 + m * 13);
                match (f + m) % 9 {
                    0 => text.push_str(",,,"),
                    1 => text.push_str(&format!(",{:.9},-{v:.1},{v}", v / 1e3)),
                    2 => text.push_str(&format!(",{v:e},-0,1e9")),
                    _ => text.push_str(&format!(",{v:.1},-{:.2},{:.3}", v / 3.0, v / 7.0)),
                }
            }
            text.push_str(match f % 50 {
                10 => "\r\n",
                20 => "\n# a comment\n",
                30 => "\n,,,,,,,,,,,,,,,,\n",
                _ => "\n",
            });
        }
        let results = row_lanes::with_each(|| Owned {
            piece: text.clone().into_bytes(),
            markers: 5,
        });
        let (first, rest) = results.split_first().expect("the scalar lanes");
        assert_eq!(first.0, Ok((200, first.0.unwrap().1)));
        assert!(
            first.0.unwrap().1 != Beyond::default(),
            "no coordinate beyond the volume"
        );
        for other in rest {
            assert_eq!(other, first);
        }
    }
}
