//! Data rows parsed on every core: a text is cut into pieces of whole lines (found
//! with memchr, which runs on SIMD registers), each piece is parsed on its own
//! thread straight into its own part of the recording's buffers, and the parts are
//! joined without copying unless a piece held lines that were no rows (blank lines,
//! comments).

use glam::Vec3;
use rayon::prelude::*;

/// Most bytes per piece: large enough that a piece costs far more than handing it
/// to a thread, small enough that two cores share a file evenly.
pub(super) const PIECE_BYTES: usize = 256 * 1024;

/// The piece size for `len` bytes: at most [`PIECE_BYTES`], and small enough that
/// every thread of the pool gets two pieces or more (a chunk of a stream too).
pub(crate) fn piece_bytes(len: usize) -> usize {
    (len / (2 * rayon::current_num_threads()).max(1)).clamp(16 * 1024, PIECE_BYTES)
}

/// Cuts `data` into pieces of whole lines of about `target` bytes (the last piece
/// may end without a line break).
pub(crate) fn pieces(data: &[u8], target: usize) -> Vec<&[u8]> {
    let mut out = Vec::with_capacity(data.len() / target.max(1) + 1);
    let mut rest = data;
    while rest.len() > target {
        let cut = match memchr::memchr(b'\n', &rest[target..]) {
            Some(i) => target + i + 1,
            None => rest.len(),
        };
        let (piece, tail) = rest.split_at(cut);
        out.push(piece);
        rest = tail;
    }
    if !rest.is_empty() {
        out.push(rest);
    }
    out
}

/// How many lines a piece holds: a bound on its rows.
pub(crate) fn line_count(piece: &[u8]) -> usize {
    memchr::memchr_iter(b'\n', piece).count()
        + usize::from(piece.last().is_some_and(|&b| b != b'\n'))
}

/// Parses `pieces` in parallel and appends their rows to `times` and `positions`
/// (`markers` samples a row). `bound(piece)` is the most rows a piece can give;
/// `parse(piece, times, positions)` fills the first rows of the slices it is given
/// and returns how many it filled, with anything else it found. The results come
/// back in the pieces' order; the first error (in that order) is returned.
pub(crate) fn parse_parallel<P, R, E>(
    pieces: &[P],
    bound: impl Fn(&P) -> usize + Sync,
    markers: usize,
    times: &mut Vec<f64>,
    positions: &mut Vec<Vec3>,
    parse: impl Fn(&P, &mut [f64], &mut [Vec3]) -> Result<(usize, R), E> + Sync,
) -> Result<Vec<R>, E>
where
    P: Sync,
    R: Send,
    E: Send,
{
    let bounds: Vec<usize> = pieces.par_iter().map(&bound).collect();
    let total: usize = bounds.iter().sum();
    let first_row = times.len();
    debug_assert_eq!(positions.len(), first_row * markers);
    times.resize(first_row + total, f64::NAN);
    positions.resize((first_row + total) * markers, Vec3::NAN);
    let mut jobs = Vec::with_capacity(pieces.len());
    let mut times_rest = &mut times[first_row..];
    let mut positions_rest = &mut positions[first_row * markers..];
    for (piece, &rows) in pieces.iter().zip(&bounds) {
        let (t, t_tail) = std::mem::take(&mut times_rest).split_at_mut(rows);
        let (p, p_tail) = std::mem::take(&mut positions_rest).split_at_mut(rows * markers);
        jobs.push((piece, t, p));
        times_rest = t_tail;
        positions_rest = p_tail;
    }
    let results: Vec<Result<(usize, R), E>> = jobs
        .into_par_iter()
        .map(|(piece, t, p)| parse(piece, t, p))
        .collect();
    let mut written = first_row;
    let mut reserved = first_row;
    let mut extras = Vec::with_capacity(results.len());
    for (result, rows_bound) in results.into_iter().zip(bounds) {
        let (rows, extra) = result?;
        if written != reserved {
            times.copy_within(reserved..reserved + rows, written);
            positions.copy_within(
                reserved * markers..(reserved + rows) * markers,
                written * markers,
            );
        }
        written += rows;
        reserved += rows_bound;
        extras.push(extra);
    }
    times.truncate(written);
    positions.truncate(written * markers);
    Ok(extras)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lines of a piece, each without its `\n` and one `\r` before it.
    fn lines(piece: &[u8]) -> impl Iterator<Item = &[u8]> {
        let mut rest = piece;
        std::iter::from_fn(move || {
            if rest.is_empty() {
                return None;
            }
            let (line, tail) = match memchr::memchr(b'\n', rest) {
                Some(i) => (&rest[..i], &rest[i + 1..]),
                None => (rest, &rest[rest.len()..]),
            };
            rest = tail;
            Some(line.strip_suffix(b"\r").unwrap_or(line))
        })
    }

    #[test]
    fn pieces_end_at_line_breaks_and_cover_the_text() {
        let text = b"a,1\nbb,2\r\nccc,3\n\nd";
        for target in 1..text.len() + 2 {
            let cut = pieces(text, target);
            assert_eq!(cut.concat(), text.to_vec());
            for piece in &cut[..cut.len() - 1] {
                assert_eq!(piece.last(), Some(&b'\n'));
            }
            let lines: Vec<&[u8]> = cut.iter().flat_map(|p| lines(p)).collect();
            assert_eq!(lines, [&b"a,1"[..], b"bb,2", b"ccc,3", b"", b"d"]);
            assert_eq!(cut.iter().map(|p| line_count(p)).sum::<usize>(), 5);
        }
    }

    #[test]
    fn rows_of_all_pieces_are_joined_in_order_without_the_lines_that_were_none() {
        let text = b"1\n#\n2\n3\n\n4\n5\n";
        let cut = pieces(text, 3);
        let mut times = vec![0.5];
        let mut positions = vec![Vec3::ZERO];
        let counts = parse_parallel(
            &cut,
            |p| line_count(p),
            1,
            &mut times,
            &mut positions,
            |piece, t, p| {
                let mut rows = 0;
                for line in lines(piece) {
                    let Ok(v) = std::str::from_utf8(line).unwrap().parse::<f64>() else {
                        continue;
                    };
                    t[rows] = v;
                    p[rows] = Vec3::splat(v as f32);
                    rows += 1;
                }
                Ok::<_, ()>((rows, rows))
            },
        )
        .unwrap();
        assert_eq!(times, [0.5, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(positions[5], Vec3::splat(5.0));
        assert_eq!(counts.iter().sum::<usize>(), 5);
    }
}
