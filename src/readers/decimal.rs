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
#[inline]
pub fn parse_f64_prefix(bytes: &[u8]) -> Option<(f64, usize)> {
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
    let value = mantissa as f64 / POWERS[decimals];
    Some((if negative { -value } else { value }, i))
}

/// [`parse_f64_prefix`] rounded to f32 with the bits of a correctly rounded f32
/// parse, or `None` where rounding twice could differ (see the module comment).
#[inline]
pub fn parse_f32_prefix(bytes: &[u8]) -> Option<(f32, usize)> {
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

#[cfg(test)]
mod tests {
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
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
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
