//! The decimal numbers motion-capture text files hold (`-123.4`, `0.008333`), parsed
//! in one pass with the same bits as the correctly rounded parser they stand in for
//! (fast-float), and a refusal for anything else, which the caller then hands to
//! that parser.
//!
//! Written by hand because no crate offers a fused "parse a plain decimal and tell
//! me where it ended" that is also exact: fast-float's own fast path is this one
//! (Clinger's), behind a general front end that costs more than the arithmetic on
//! cells of six or seven characters.
//!
//! Exactness: a mantissa m below 2^53 and a power 10^d with d <= 22 are both exact
//! in f64, and one IEEE division rounds correctly, so m / 10^d is the correctly
//! rounded f64 of the decimal. For f32 that f64 is rounded again, which is exact
//! unless the f64 fell exactly on a midpoint between two f32 (the only place where
//! rounding twice can differ from rounding once: every such midpoint is an f64, so
//! no midpoint lies strictly between the decimal and its nearest f64); those, and
//! f32 subnormals, are refused.

/// 10^0 ..= 10^22, each exact in f64.
const POWERS: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a plain decimal `-?[0-9]+(.[0-9]+)?` at the start of `bytes`; returns the
/// value and the number of bytes it took, or `None` when the text is not of that
/// form within its first bytes or has too many digits to be exact here. What
/// follows the number is the caller's business (a separator, the line's end).
#[inline(always)]
pub(crate) fn parse_f64_prefix(bytes: &[u8]) -> Option<(f64, usize)> {
    parse_parts_prefix(bytes).map(|(parts, used)| (parts.value(), used))
}

/// A decimal as its digits and point, before the division that makes it a number:
/// a row's cells are found first and divided after, in a loop of their own, so that
/// no cell's scan waits behind the previous cell's division.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Parts {
    mantissa: u64,
    /// Digits after the point; [`Parts::EXACT`] when `mantissa` holds a value's bits.
    decimals: u8,
    negative: bool,
}

impl Parts {
    const EXACT: u8 = u8::MAX;

    /// A value found some other way, kept as it is.
    pub(super) fn exact(value: f64) -> Parts {
        Parts {
            mantissa: value.to_bits(),
            decimals: Self::EXACT,
            negative: false,
        }
    }

    /// The correctly rounded f64 (see the module comment).
    #[inline(always)]
    pub(super) fn value(self) -> f64 {
        if self.decimals == Self::EXACT {
            return f64::from_bits(self.mantissa);
        }
        let value = self.mantissa as f64 / POWERS[usize::from(self.decimals).min(22)];
        f64::from_bits(value.to_bits() | (u64::from(self.negative) << 63))
    }
}

/// [`parse_f64_prefix`] up to the division.
#[inline(always)]
pub(crate) fn parse_parts_prefix(bytes: &[u8]) -> Option<(Parts, usize)> {
    if bytes.len() >= WORD_BYTES
        && let Some(parsed) = parse_word(bytes)
    {
        return Some(parsed);
    }
    if bytes.len() >= SWAR_BYTES
        && let Some(parsed) = parse_swar(bytes)
    {
        return Some(parsed);
    }
    parse_scalar(bytes)
}

/// What [`parse_word`] reads: a sign and one 8-byte word.
const WORD_BYTES: usize = 9;

/// The short decimal of most marker files (`1632.3`, `-62.8`): a number whose
/// digits, point and the byte after it fit in one 8-byte word after the sign,
/// found with one exact test of every byte of the word and converted with the point
/// taken out, in one multiplication; `None` for anything else.
#[inline(always)]
fn parse_word(bytes: &[u8]) -> Option<(Parts, usize)> {
    let negative = bytes[0] == b'-';
    let start = usize::from(negative);
    let word = u64::from_le_bytes(bytes[start..start + 8].try_into().ok()?);
    let others = non_digits(word);
    let point = first_marked(others);
    if point == 0 || point == 8 {
        return None;
    }
    if (word >> (8 * point)) as u8 != b'.' {
        let parts = Parts {
            mantissa: digits_value(word, point),
            decimals: 0,
            negative,
        };
        return Some((parts, start + point));
    }
    if point == 7 {
        // The fraction starts past the word.
        return None;
    }
    let after_point = others & !((1u64 << (8 * point + 8)) - 1);
    let end = first_marked(after_point);
    if after_point == 0 || end == point + 1 {
        return None;
    }
    // The digits after the point move down a byte, over it.
    let below = (1u64 << (8 * point)) - 1;
    let digits = (word & below) | ((word >> 8) & !below);
    let parts = Parts {
        mantissa: digits_value(digits, end - 1),
        decimals: (end - point - 1) as u8,
        negative,
    };
    Some((parts, start + end))
}

/// The high bit of every byte of `word` that is no ASCII digit, exactly (no carry
/// crosses a byte: the seven low bits are tested apart from the high one).
#[inline(always)]
fn non_digits(word: u64) -> u64 {
    const LOW: u64 = 0x7F7F_7F7F_7F7F_7F7F;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    let x = word ^ 0x3030_3030_3030_3030;
    // A digit leaves 0..=9 here, which stays below 0x80 when 0x76 is added.
    (((x & LOW).wrapping_add(0x7676_7676_7676_7676)) | x) & HIGH
}

/// What [`parse_swar`] may read: a sign, 8 bytes of integer part, the point and 8
/// bytes of fraction.
const SWAR_BYTES: usize = 18;

/// 10^0 ..= 10^7 as integers.
const POWERS_U64: [u64; 8] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000];

/// [`parse_scalar`] without a branch that depends on the digits: the integer and
/// the fraction (up to 7 digits each) are found and converted 8 bytes at a time in a
/// 64-bit register (SWAR), so that numbers of varying length do not mispredict.
/// `None` for anything else, left to the scalar loop.
#[inline(always)]
fn parse_swar(bytes: &[u8]) -> Option<(Parts, usize)> {
    let negative = bytes[0] == b'-';
    let start = usize::from(negative);
    let word = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap_or([0; 8]));
    let int_word = word(start);
    let int_digits = digit_run(int_word);
    if int_digits == 0 || int_digits == 8 {
        return None;
    }
    let int = digits_value(int_word, int_digits);
    let after = start + int_digits;
    let (mantissa, decimals, used) = if bytes[after] == b'.' {
        let frac_word = word(after + 1);
        let frac_digits = digit_run(frac_word);
        if frac_digits == 0 || frac_digits == 8 {
            return None;
        }
        (
            int * POWERS_U64[frac_digits] + digits_value(frac_word, frac_digits),
            frac_digits,
            after + 1 + frac_digits,
        )
    } else {
        (int, 0, after)
    };
    // At most 14 digits: below 2^53, and 10^7 at most: both exact.
    let parts = Parts {
        mantissa,
        decimals: decimals as u8,
        negative,
    };
    Some((parts, used))
}

/// How many of a word's bytes, from its first (lowest), are ASCII digits (8: all).
#[inline(always)]
fn digit_run(word: u64) -> usize {
    first_marked(non_digits(word))
}

/// The first (lowest) byte whose high bit `marks` sets (8: none).
#[inline(always)]
fn first_marked(marks: u64) -> usize {
    (marks.trailing_zeros() / 8) as usize
}

/// The value of a word's first `digits` bytes (1 to 7 ASCII digits, the first the
/// most significant), by Lemire's eight-digit multiplication.
#[inline(always)]
fn digits_value(word: u64, digits: usize) -> u64 {
    let values = word.wrapping_sub(0x3030_3030_3030_3030) & ((1u64 << (8 * digits)) - 1);
    // Leading zeros in front: the digits move to the word's last bytes.
    eight_digits(values << (8 * (8 - digits)))
}

/// The value of eight digit values (0 to 9, one a byte, the first the most
/// significant), by Lemire's multiplications.
#[inline(always)]
fn eight_digits(v: u64) -> u64 {
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    let low = (v & 0x0000_00FF_0000_00FF).wrapping_mul(0x000F_4240_0000_0064);
    let high = ((v >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(0x0000_2710_0000_0001);
    low.wrapping_add(high) >> 32
}

/// The plain decimal `-?[0-9]+(.[0-9]+)?` that
/// is all of `line[start..end]`, where the caller already knows the cell's end (a
/// separator found beforehand): read from the one word of the line's eight bytes
/// that end where the cell does, the cell's bytes being its last ones, so that
/// neither its end nor its point needs a search of its own. At most eight bytes
/// after the sign and at least eight bytes into the line; `None` for anything else.
#[inline(always)]
pub(crate) fn parse_cell_ending(line: &[u8], start: usize, end: usize) -> Option<Parts> {
    let negative = line.get(start) == Some(&b'-');
    let len = end.checked_sub(start + usize::from(negative))?;
    if len == 0 || len > 8 || end < 8 {
        return None;
    }
    let word = u64::from_le_bytes(line.get(end - 8..end)?.try_into().ok()?);
    // The cell's bytes are the word's last `len`.
    let cell = u64::MAX << (8 * (8 - len));
    let others = non_digits(word) & cell;
    // Exclusive or, not subtraction: the point byte must not borrow from a digit's.
    let values = (word ^ 0x3030_3030_3030_3030) & cell;
    if others == 0 {
        let parts = Parts {
            mantissa: eight_digits(values),
            decimals: 0,
            negative,
        };
        return Some(parts);
    }
    let point = first_marked(others);
    let first = 8 - len;
    if others.count_ones() != 1
        || (word >> (8 * point)) as u8 != b'.'
        || point <= first
        || point == 7
    {
        return None;
    }
    // The bytes before the point move up a byte, over it.
    let before = (1u64 << (8 * point)) - 1;
    let values = ((values & before) << 8) | (values & (u64::MAX << (8 * point + 8)));
    Some(Parts {
        mantissa: eight_digits(values),
        decimals: (7 - point) as u8,
        negative,
    })
}

/// The plain decimal parser, a byte at a time.
#[inline]
fn parse_scalar(bytes: &[u8]) -> Option<(Parts, usize)> {
    let mut i = 0;
    let negative = bytes.first() == Some(&b'-');
    if negative {
        i = 1;
    }
    let start = i;
    let mut mantissa: u64 = 0;
    while let Some(&b) = bytes.get(i) {
        let digit = b.wrapping_sub(b'0');
        if digit > 9 {
            break;
        }
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(digit));
        i += 1;
    }
    let int_digits = i - start;
    if int_digits == 0 {
        return None;
    }
    let mut decimals = 0;
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        let frac_start = i;
        while let Some(&b) = bytes.get(i) {
            let digit = b.wrapping_sub(b'0');
            if digit > 9 {
                break;
            }
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(digit));
            i += 1;
        }
        decimals = i - frac_start;
        if decimals == 0 {
            return None;
        }
    }
    // 19 digits never overflow a u64; the test below then bounds the value itself.
    if int_digits + decimals > 19 || mantissa > (1u64 << 53) || decimals > 22 {
        return None;
    }
    let parts = Parts {
        mantissa,
        decimals: decimals as u8,
        negative,
    };
    Some((parts, i))
}

/// [`parse_f64_prefix`] rounded to f32 with the bits of a correctly rounded f32
/// parse, or `None` where rounding twice could differ (see the module comment).
#[inline]
pub(crate) fn parse_f32_prefix(bytes: &[u8]) -> Option<(f32, usize)> {
    let (value, used) = parse_f64_prefix(bytes)?;
    let magnitude = value.abs();
    // Below f32's smallest normal number (but not zero) the midpoints are spaced
    // differently; above 2^127 lies overflow. Neither is a marker coordinate.
    if magnitude != 0.0 && !(f64::from(f32::MIN_POSITIVE)..1.7e38).contains(&magnitude) {
        return None;
    }
    // An f32 keeps 24 of the f64's 53 significand bits: the 29 dropped bits at
    // exactly one half are a midpoint between two f32.
    if value.to_bits() & 0x1FFF_FFFF == 0x1000_0000 {
        return None;
    }
    Some((value as f32, used))
}

/// Random text for the parsers' tests, the same on every machine.
#[cfg(test)]
pub(crate) mod random {
    /// Marsaglia's xorshift from `state`: the same numbers on every machine.
    pub(crate) fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// Up to `longest - 1` bytes: digits, and one byte in `one_in` from `alphabet`.
    pub(crate) fn random_text(
        next: &mut impl FnMut() -> u64,
        longest: u64,
        alphabet: &[u8],
        one_in: u64,
    ) -> Vec<u8> {
        let len = (next() % longest) as usize;
        (0..len)
            .map(|_| {
                let r = next();
                if r.is_multiple_of(one_in) {
                    alphabet[(r >> 8) as usize % alphabet.len()]
                } else {
                    b'0' + (r >> 8) as u8 % 10
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::random::{random_text, xorshift};
    use super::*;

    fn reference_f64(text: &str) -> f64 {
        fast_float2::parse::<f64, _>(text).unwrap()
    }

    #[test]
    fn plain_decimals_have_the_correctly_rounded_bits() {
        for text in [
            "0",
            "-0",
            "0.0",
            "-0.0",
            "1",
            "12.5",
            "-123.4",
            "0.008333",
            "1002.4",
            "999999.9",
            "0.1",
            "0.3",
            "7.000000000000001",
            "9007199254740992",
            "123456789.1234567",
            "1.7976",
            "-80.3",
            "00012.50",
        ] {
            let (value, used) = parse_f64_prefix(text.as_bytes()).unwrap();
            assert_eq!(used, text.len(), "{text}");
            assert_eq!(value.to_bits(), reference_f64(text).to_bits(), "{text}");
            if let Some((v32, _)) = parse_f32_prefix(text.as_bytes()) {
                let reference = fast_float2::parse::<f32, _>(text).unwrap();
                assert_eq!(v32.to_bits(), reference.to_bits(), "{text}");
            }
        }
    }

    #[test]
    fn the_word_at_a_time_parser_agrees_with_the_byte_at_a_time_one() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        for _ in 0..300_000 {
            let mut text = random_text(&mut next, 20, b"0123456789.-,e+ \t\n/:", 3);
            text.extend_from_slice(b",0.5,-12.25,7,\n");
            assert_eq!(
                parse_f64_prefix(&text).map(|(v, n)| (v.to_bits(), n)),
                parse_scalar(&text).map(|(p, n)| (p.value().to_bits(), n)),
                "{}",
                String::from_utf8_lossy(&text)
            );
        }
        // One word: the point's place, a fraction past the word, no fraction.
        let word = |text: &[u8]| parse_word(text).map(|(p, n)| (p.value(), n));
        assert_eq!(word(b"-1632.3,12"), Some((-1632.3, 7)));
        assert_eq!(word(b"12345.6,12"), Some((12345.6, 7)));
        assert_eq!(word(b"123456.7,1"), None);
        assert_eq!(word(b"1234567.5,"), None);
        assert_eq!(word(b"12.,45678,"), None);
        assert_eq!(word(b"0.008333,1"), None);
        assert_eq!(word(b"42,5678901"), Some((42.0, 2)));
        assert_eq!(digit_run(u64::from_le_bytes(*b"1234.5,x")), 4);
        assert_eq!(digits_value(u64::from_le_bytes(*b"1234.5,x"), 4), 1234);
        assert_eq!(digits_value(u64::from_le_bytes(*b"9876543,"), 7), 9_876_543);
    }

    #[test]
    fn a_cell_read_from_its_end_agrees_with_the_byte_at_a_time_parser() {
        let mut next = xorshift(0x6a09_e667_f3bc_c908);
        let mut read = 0;
        for _ in 0..300_000 {
            let cell = random_text(&mut next, 11, b"0123456789.-e+ \t/:", 4);
            // Bytes of other cells before it, which the word it is read from holds.
            let mut line = b"-9.87654,".to_vec();
            let start = line.len();
            line.extend_from_slice(&cell);
            let end = line.len();
            let whole = parse_scalar(&cell).filter(|&(_, used)| used == cell.len());
            match parse_cell_ending(&line, start, end) {
                Some(parts) => {
                    read += 1;
                    assert_eq!(
                        Some(parts.value().to_bits()),
                        whole.map(|(p, _)| p.value().to_bits()),
                        "{}",
                        String::from_utf8_lossy(&cell)
                    );
                }
                // Refused: not a plain decimal, or longer than a word after its sign.
                None => assert!(
                    whole.is_none() || cell.len() - usize::from(cell[0] == b'-') > 8,
                    "{}",
                    String::from_utf8_lossy(&cell)
                ),
            }
        }
        assert!(read > 10_000, "{read}");
        let at_end = |cell: &str| {
            let line = format!("0,1,2,3,4,{cell}");
            parse_cell_ending(line.as_bytes(), line.len() - cell.len(), line.len())
                .map(Parts::value)
        };
        assert_eq!(at_end("-1632.3"), Some(-1632.3));
        assert_eq!(at_end("0.008333"), Some(0.008333));
        assert_eq!(at_end("12345678"), Some(12_345_678.0));
        assert_eq!(at_end("-0.0").map(f64::to_bits), Some((-0.0f64).to_bits()));
        for refused in ["", "-", ".5", "1.", "1.2.3", "123456789", "1e5", " 1"] {
            assert_eq!(at_end(refused), None, "{refused}");
        }
    }

    #[test]
    fn anything_else_is_refused_or_stops_at_the_first_foreign_byte() {
        for text in [
            "",
            "-",
            ".5",
            "1.",
            "+1",
            "nan",
            "1e5x",
            "12345678901234567890",
            "9007199254740993",
        ] {
            let parsed = parse_f64_prefix(text.as_bytes());
            assert!(
                parsed.is_none() || parsed.unwrap().1 < text.len(),
                "{text}: {parsed:?}"
            );
        }
        assert_eq!(parse_f64_prefix(b"12.5,3"), Some((12.5, 4)));
        assert_eq!(parse_f64_prefix(b"1e5"), Some((1.0, 1)));
    }

    #[test]
    fn f32_midpoints_are_refused_not_rounded_twice() {
        // 1 + 2^-24 is exactly halfway between the f32 1.0 and its successor.
        let midpoint = "1.000000059604644775390625";
        assert!(parse_f64_prefix(midpoint.as_bytes()).is_none()); // 25 digits
        // A random sweep: wherever the fast path answers, it agrees with fast-float.
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        for _ in 0..200_000 {
            let state = next();
            let digits = (state % 9_999_999_999) as i64 - 4_999_999_999;
            let decimals = (state >> 40) as usize % 9;
            let text = format!("{}", digits as f64 / 10f64.powi(decimals as i32));
            if let Some((v, used)) = parse_f32_prefix(text.as_bytes())
                && used == text.len()
            {
                let reference = fast_float2::parse::<f32, _>(&text).unwrap();
                assert_eq!(v.to_bits(), reference.to_bits(), "{text}");
            }
            if let Some((v, used)) = parse_f64_prefix(text.as_bytes())
                && used == text.len()
            {
                assert_eq!(v.to_bits(), reference_f64(&text).to_bits(), "{text}");
            }
        }
    }
}
