//! [`RowLanes`] on AVX2: separators and line feeds marked 32 bytes at a time by a
//! byte compare and a mask move; and four cells parsed at once, each 64-bit lane
//! holding the eight bytes of the line that end where one cell does, so that the
//! cell is the lane's last bytes, as in
//! [`decimal::parse_cell_ending`](crate::read::readers::decimal::parse_cell_ending).
//! The digits become an integer by two multiply-adds of adjacent bytes and one
//! multiplication of the two halves (at most eight digits, so below 2^27 and exact in
//! f64), which is multiplied by the f64 nearest 10^-decimals. A `usize` is 64 bits
//! here, so a group's five bounds load as two vectors of four.

use std::arch::x86_64::*;

use super::{RowLanes, WithLanes};

/// The proof that this CPU has AVX2: made only by [`Avx2::new`].
#[derive(Clone, Copy)]
pub(super) struct Avx2(());

impl Avx2 {
    pub(super) fn new() -> Option<Self> {
        is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }

    pub(super) fn run<W: WithLanes>(self, work: W) -> W::Output {
        // SAFETY: an `Avx2` is made only where the CPU has AVX2.
        unsafe { run_avx2(self, work) }
    }
}

/// The entry point: `work` compiled with AVX2, where the row's operations inline.
#[target_feature(enable = "avx2")]
fn run_avx2<W: WithLanes>(lanes: Avx2, work: W) -> W::Output {
    work.run(lanes)
}

impl RowLanes for Avx2 {
    #[inline(always)]
    fn block_marks(self, block: &[u8; 32], separator: u8) -> (u32, u32) {
        // SAFETY: an `Avx2` is made only where the CPU has AVX2.
        unsafe { block_marks_avx2(block, separator) }
    }

    #[inline(always)]
    fn four_cells(self, line: &[u8], bounds: &[usize; 5]) -> Option<[f32; 4]> {
        // SAFETY: an `Avx2` is made only where the CPU has AVX2.
        unsafe { four_cells_avx2(line, bounds) }
    }
}

#[target_feature(enable = "avx2")]
#[inline]
fn block_marks_avx2(block: &[u8; 32], separator: u8) -> (u32, u32) {
    // SAFETY: `block` is 32 bytes, the load's width (unaligned).
    let bytes = unsafe { _mm256_loadu_si256(block.as_ptr().cast()) };
    let separators = _mm256_cmpeq_epi8(bytes, _mm256_set1_epi8(separator as i8));
    let breaks = _mm256_cmpeq_epi8(bytes, _mm256_set1_epi8(b'\n' as i8));
    (
        _mm256_movemask_epi8(separators) as u32,
        _mm256_movemask_epi8(breaks) as u32,
    )
}

/// 10^-d rounded to f64 in each lane, for d in 0..=7: taken from two registers of
/// four by the 32-bit halves' permutation (a gather from a table costs as much as
/// the rest of the parse).
#[target_feature(enable = "avx2")]
#[inline]
fn tenth_power(d: __m256i) -> __m256d {
    let low = _mm256_castpd_si256(_mm256_setr_pd(1e0, 1e-1, 1e-2, 1e-3));
    let high = _mm256_castpd_si256(_mm256_setr_pd(1e-4, 1e-5, 1e-6, 1e-7));
    // Halves 2d and 2d + 1 (of eight: d mod 4 in either register).
    let halves = _mm256_or_si256(
        _mm256_or_si256(_mm256_slli_epi64::<1>(d), _mm256_slli_epi64::<33>(d)),
        _mm256_set1_epi64x(1 << 32),
    );
    let from_low = _mm256_permutevar8x32_epi32(low, halves);
    let from_high = _mm256_permutevar8x32_epi32(high, halves);
    let is_high = _mm256_cmpgt_epi64(d, _mm256_set1_epi64x(3));
    _mm256_castsi256_pd(_mm256_blendv_epi8(from_low, from_high, is_high))
}

/// The eight bytes of `line` that end at `end`, as a little-endian word.
#[inline(always)]
fn word_ending(line: &[u8], end: usize) -> Option<i64> {
    let bytes: [u8; 8] = line.get(end.checked_sub(8)?..end)?.try_into().ok()?;
    Some(i64::from_le_bytes(bytes))
}

#[target_feature(enable = "avx2")]
#[inline]
fn four_cells_avx2(line: &[u8], bounds: &[usize; 5]) -> Option<[f32; 4]> {
    // Lane k: the word that ends where cell k does.
    let words = _mm256_setr_epi64x(
        word_ending(line, bounds[1])?,
        word_ending(line, bounds[2])?,
        word_ending(line, bounds[3])?,
        word_ending(line, bounds[4])?,
    );
    let one = _mm256_set1_epi64x(1);
    let zero = _mm256_setzero_si256();
    // SAFETY: `bounds` holds five usize (64-bit here): four from its start and four
    // from its second, each the load's width (unaligned).
    let (befores, ends) = unsafe {
        let at = bounds.as_ptr();
        (
            _mm256_loadu_si256(at.cast()),
            _mm256_loadu_si256(at.add(1).cast()),
        )
    };
    let lens = _mm256_sub_epi64(_mm256_sub_epi64(ends, befores), one);
    // len - 1 outside 0..=7 (an empty cell wraps round) sets a bit above the three.
    let bad_len = _mm256_andnot_si256(_mm256_set1_epi64x(7), _mm256_sub_epi64(lens, one));

    // The cell's bytes: the lane's last `len` (a shift of 64 or more gives none).
    let cell = _mm256_sllv_epi64(
        _mm256_set1_epi64x(-1),
        _mm256_sub_epi64(_mm256_set1_epi64x(64), _mm256_slli_epi64::<3>(lens)),
    );
    let first = _mm256_andnot_si256(_mm256_slli_epi64::<8>(cell), cell);
    let minus = _mm256_and_si256(
        _mm256_cmpeq_epi8(words, _mm256_set1_epi8(b'-' as i8)),
        first,
    );
    let digits_and_point = _mm256_xor_si256(cell, minus);
    let values = _mm256_xor_si256(words, _mm256_set1_epi8(0x30));
    let digit = _mm256_cmpeq_epi8(_mm256_min_epu8(values, _mm256_set1_epi8(9)), values);
    let point = _mm256_and_si256(
        _mm256_cmpeq_epi8(words, _mm256_set1_epi8(b'.' as i8)),
        digits_and_point,
    );
    let first_digit =
        _mm256_andnot_si256(_mm256_slli_epi64::<8>(digits_and_point), digits_and_point);
    let point_bit = _mm256_and_si256(point, _mm256_set1_epi8(1));
    let points = _mm256_sad_epu8(point_bit, zero);

    // Refused: a byte that is no digit, point or leading minus; a last byte that is no
    // digit (a cell of a minus alone, or ending in its point); a point first; two points.
    let foreign = _mm256_andnot_si256(_mm256_or_si256(_mm256_or_si256(digit, point), minus), cell);
    let last_not_digit = _mm256_andnot_si256(digit, _mm256_set1_epi64x(0xFF << 56));
    let point_first = _mm256_and_si256(point, first_digit);
    let two_points = _mm256_cmpgt_epi64(points, one);
    let refused = _mm256_or_si256(
        _mm256_or_si256(bad_len, foreign),
        _mm256_or_si256(last_not_digit, _mm256_or_si256(point_first, two_points)),
    );
    if _mm256_testz_si256(refused, refused) == 0 {
        return None;
    }

    // The bytes before the point move up a byte, over it (none without a point).
    let no_point = _mm256_cmpeq_epi64(point_bit, zero);
    let before = _mm256_andnot_si256(no_point, _mm256_sub_epi64(point_bit, one));
    let digits = _mm256_andnot_si256(point, _mm256_and_si256(values, digits_and_point));
    let digits = _mm256_or_si256(
        _mm256_slli_epi64::<8>(_mm256_and_si256(digits, before)),
        _mm256_andnot_si256(before, digits),
    );
    // Pairs of digits, then fours, then the two fours of each lane.
    let pairs = _mm256_maddubs_epi16(digits, _mm256_set1_epi16(0x010A));
    let fours = _mm256_madd_epi16(pairs, _mm256_set1_epi32(0x0001_0064));
    let mantissa = _mm256_add_epi64(
        _mm256_mul_epu32(fours, _mm256_set1_epi64x(10_000)),
        _mm256_srli_epi64::<32>(fours),
    );
    // The decimals: the bytes after the point.
    let after = _mm256_andnot_si256(
        _mm256_or_si256(_mm256_or_si256(before, point), no_point),
        _mm256_set1_epi8(1),
    );
    let decimals = _mm256_sad_epu8(after, zero);

    // The integer to f64 exactly (it is below 2^52).
    let magic = _mm256_set1_epi64x(0x4330_0000_0000_0000);
    let mantissa = _mm256_sub_pd(
        _mm256_castsi256_pd(_mm256_or_si256(mantissa, magic)),
        _mm256_castsi256_pd(magic),
    );
    // The f32 of this product is the f32 of the division (see the parent module).
    let value = _mm256_mul_pd(mantissa, tenth_power(decimals));
    let sign = _mm256_andnot_si256(
        _mm256_cmpeq_epi64(minus, zero),
        _mm256_set1_epi64x(i64::MIN),
    );
    let value = _mm256_or_pd(value, _mm256_castsi256_pd(sign));
    let mut out = [0.0f32; 4];
    // SAFETY: `out` holds four f32, the store's width.
    unsafe { _mm_storeu_ps(out.as_mut_ptr(), _mm256_cvtpd_ps(value)) };
    Some(out)
}
