//! A data row's separators found and its samples parsed on SIMD registers where the
//! CPU has them: the text readers' rows are mostly short plain decimals (`1632.3`,
//! `-62.8`) between commas or tabs, and finding and parsing those one by one was
//! most of a read.
//!
//! Written by hand because no crate parses several delimited decimals at once into
//! the bits a correctly rounded parser gives. The vector parse is the scalar
//! [`decimal::parse_cell_ending`] done on four cells side by side: the digits as an
//! integer m below 10^8, made an f64 exactly, and rounded to the f32 the readers
//! keep. The scalar parser divides by 10^d (d <= 7 decimals), one correctly rounded
//! IEEE division; the vector one multiplies by the f64 nearest 10^-d, which is not
//! always the same f64, but it is always the same f32, and that f32 is the
//! decimal's correctly rounded one (no inexact quotient falls on a midpoint between
//! two f32), which is what the TRC reader keeps: both checked for every m below
//! 10^8 and every d
//! (`the_vector_parse_gives_the_correctly_rounded_f32_for_every_short_decimal`, run
//! with `--ignored`; a sample of it runs in every test run). The division cost
//! about a sixteenth of a read.
//!
//! Anything that is not such a cell (an empty cell, a sign other than a leading
//! `-`, more than eight bytes) makes the group return `None`, and the caller parses
//! its four cells one by one as before. The separators and the line's end are found
//! in one pass, 32 bytes at a time (in words of 8 on the scalar path), and the
//! separators' offsets written out without a branch per separator.
//!
//! The row loop is written once over [`RowLanes`], which each instruction set
//! implements ([`Scalar`] everywhere, AVX2 on x86_64), and is compiled inside that
//! set's entry point, where the intrinsics inline (as the matching kernel's
//! `Lanes` are).

use crate::read::readers::decimal;

/// The operations a row is parsed with.
pub(crate) trait RowLanes: Copy {
    /// Bit i of the first mask is set where `block[i]` is `separator`, of the second
    /// where it is a line feed.
    fn block_marks(self, block: &[u8; 32], separator: u8) -> (u32, u32);

    /// Parses four adjacent cells of a line: cell k is
    /// `line[bounds[k] + 1..bounds[k + 1]]` (each bound is the separator before the
    /// next cell, the first the one before the group), as f32 of the correctly
    /// rounded f64; `None` if any of them is not a plain decimal of at most eight
    /// bytes that ends eight bytes or more into the line.
    fn four_cells(self, line: &[u8], bounds: &[usize; 5]) -> Option<[f32; 4]>;
}

/// The line at the start of `text`: the offsets of its separators, in order, into
/// the first entries of `out` (which grows as needed and keeps room for at least one
/// more), and how many there are; and where the line ends (its line feed, or the
/// text's end). One pass of whole blocks, so that neither the line's end nor its
/// last bytes need a search of their own.
#[inline(always)]
pub(crate) fn line_separators(
    lanes: impl RowLanes,
    text: &[u8],
    separator: u8,
    out: &mut Vec<usize>,
) -> (usize, usize) {
    let mut n = 0;
    let mut at = 0;
    loop {
        let rest = &text[at.min(text.len())..];
        let (mut separators, breaks) = match rest.first_chunk::<32>() {
            Some(block) => lanes.block_marks(block, separator),
            None => last_marks(lanes, text, rest.len(), separator),
        };
        if breaks != 0 {
            let line_feed = breaks.trailing_zeros();
            separators &= (1u32 << line_feed) - 1;
            n = write_marks(out, n, at, separators);
            return (n, at + line_feed as usize);
        }
        n = write_marks(out, n, at, separators);
        at += 32;
        if at >= text.len() {
            return (n, text.len());
        }
    }
}

/// [`RowLanes::block_marks`] of the last `rest` (fewer than 32) bytes of `text`.
#[inline(always)]
fn last_marks(lanes: impl RowLanes, text: &[u8], rest: usize, separator: u8) -> (u32, u32) {
    match text
        .len()
        .checked_sub(32)
        .and_then(|at| text[at..].first_chunk())
    {
        Some(block) => {
            // As the end of the text's last 32 bytes, the bytes before them shifted
            // out (no copy, as a line of a text split into lines ends in one).
            let (separators, breaks) = lanes.block_marks(block, separator);
            let before = 32 - rest as u32;
            (separators >> before, breaks >> before)
        }
        None => {
            // The whole text, padded; nothing is marked past it.
            let mut block = [0; 32];
            block[..rest].copy_from_slice(&text[text.len() - rest..]);
            let (separators, breaks) = lanes.block_marks(&block, separator);
            let within = (1u32 << rest) - 1;
            (separators & within, breaks & within)
        }
    }
}

/// A row's samples into `samples`: sample k is the cell
/// `line[bounds[k] + 1..bounds[k + 1]]`. Four at a time by [`RowLanes::four_cells`],
/// and any four it refuses one at a time by `one(start, end)` (`None`: the row is
/// not one the caller's fast reader reads). Whether all were parsed four at a
/// time (then none is NaN).
#[inline(always)]
pub(crate) fn parse_samples(
    lanes: impl RowLanes,
    line: &[u8],
    bounds: &[usize],
    samples: &mut [f32],
    mut one: impl FnMut(usize, usize) -> Option<f32>,
) -> Option<bool> {
    let mut all_by_lanes = true;
    for (k, values) in samples.chunks_mut(4).enumerate() {
        let group = &bounds[4 * k..];
        if let (Ok(four_bounds), Ok(values)) = (
            <&[usize; 5]>::try_from(group.get(..5).unwrap_or(&[])),
            <&mut [f32; 4]>::try_from(&mut *values),
        ) && let Some(parsed) = lanes.four_cells(line, four_bounds)
        {
            *values = parsed;
            continue;
        }
        all_by_lanes = false;
        for (i, value) in values.iter_mut().enumerate() {
            *value = one(group[i] + 1, group[i + 1])?;
        }
    }
    Some(all_by_lanes)
}

/// Eight bytes at a time, and one cell at a time by [`decimal::parse_cell_ending`].
#[derive(Clone, Copy)]
pub(crate) struct Scalar;

impl RowLanes for Scalar {
    #[inline(always)]
    fn block_marks(self, block: &[u8; 32], separator: u8) -> (u32, u32) {
        let (mut separators, mut breaks) = (0, 0);
        for (w, word) in block.chunks_exact(8).enumerate() {
            let word = u64::from_le_bytes(word.try_into().unwrap_or([0; 8]));
            separators |= compact(bytes_equal(word, separator)) << (8 * w);
            breaks |= compact(bytes_equal(word, b'\n')) << (8 * w);
        }
        (separators, breaks)
    }

    #[inline(always)]
    fn four_cells(self, line: &[u8], bounds: &[usize; 5]) -> Option<[f32; 4]> {
        let mut out = [0.0; 4];
        for (k, value) in out.iter_mut().enumerate() {
            let parts = decimal::parse_cell_ending(line, bounds[k] + 1, bounds[k + 1])?;
            *value = parts.value() as f32;
        }
        Some(out)
    }
}

/// Writes `base` plus the offset of each set bit of `marks` into `out[n..]` and
/// returns the new count: eight at a time whatever their number (the writes past
/// the count are overwritten later), so that no branch waits on each.
#[inline(always)]
fn write_marks(out: &mut Vec<usize>, n: usize, base: usize, mut marks: u32) -> usize {
    if out.len() < n + 32 {
        out.resize(n + 32, 0);
    }
    let count = marks.count_ones() as usize;
    let mut at = n;
    while at < n + count {
        for slot in &mut out[at..at + 8] {
            *slot = base + marks.trailing_zeros() as usize;
            marks &= marks.wrapping_sub(1);
        }
        at += 8;
    }
    n + count
}

/// The high bit of every byte of `word` equal to `byte`, exactly (no carry crosses a
/// byte: the seven low bits are tested apart from the high one).
#[inline(always)]
fn bytes_equal(word: u64, byte: u8) -> u64 {
    const LOW: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    let x = word ^ (u64::from(byte) * 0x0101_0101_0101_0101);
    // A zero byte (a match) is the only one that stays below 0x80 here.
    !(((x & LOW).wrapping_add(LOW)) | x) & !LOW
}

/// The high bits of a word's bytes as the eight low bits, bit i for byte i.
#[inline(always)]
fn compact(high_bits: u64) -> u32 {
    ((high_bits >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56) as u32
}

/// Work to run with a [`RowLanes`]: [`with_fastest`] runs it with the fastest one
/// the CPU has. `run` should be `#[inline(always)]`, so that it is compiled inside
/// that instruction set's entry point.
pub(crate) trait WithLanes {
    type Output;
    fn run<L: RowLanes>(self, lanes: L) -> Self::Output;
}

/// Runs `work` with the fastest [`RowLanes`] of this CPU.
pub(crate) fn with_fastest<W: WithLanes>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(lanes) = avx2::Avx2::new() {
        return lanes.run(work);
    }
    work.run(Scalar)
}

/// Runs `make()` with every [`RowLanes`] this CPU has, the scalar one first: for
/// the readers' tests, which hold the paths to the same results.
#[cfg(test)]
pub(crate) fn with_each<W: WithLanes>(make: impl Fn() -> W) -> Vec<W::Output> {
    let mut out = vec![make().run(Scalar)];
    #[cfg(target_arch = "x86_64")]
    if let Some(lanes) = avx2::Avx2::new() {
        out.push(lanes.run(make()));
    }
    out
}

#[cfg(target_arch = "x86_64")]
mod avx2;

#[cfg(test)]
mod tests;
