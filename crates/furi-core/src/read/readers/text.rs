//! What the text formats share: decoding, cells, numbers, missing samples.

use crate::error::ReadError;
use glam::Vec3;
use std::borrow::Cow;

/// The file as text: UTF-8 (without a byte-order mark) when it is, else Latin-1,
/// which older Windows tools write and which cannot fail to decode.
pub(crate) fn decode(bytes: &[u8]) -> Cow<'_, str> {
    let text = match std::str::from_utf8(bytes) {
        Ok(text) => Cow::Borrowed(text),
        // A cut in the middle of a multi-byte character (only in a head read for
        // detection) is still UTF-8.
        Err(e) if e.error_len().is_none() && e.valid_up_to() + 4 > bytes.len() => {
            Cow::Borrowed(std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or(""))
        }
        Err(_) => Cow::Owned(bytes.iter().map(|&b| char::from(b)).collect()),
    };
    match text {
        Cow::Borrowed(t) => Cow::Borrowed(t.trim_start_matches('\u{feff}')),
        Cow::Owned(t) => Cow::Owned(t.trim_start_matches('\u{feff}').to_string()),
    }
}

/// The lines of `text`, as [`str::lines`] gives them (split at `\n`, one `\r`
/// before it dropped, no empty line after a final line break), found by memchr on
/// SIMD registers: `str::lines` searches a word at a time, a tenth of a fast TRC
/// read.
pub(crate) fn lines(text: &str) -> Vec<&str> {
    // Grown by doubling: the slices are 16 bytes a line (a few per cent of the
    // text), and counting the lines first was a second pass over it.
    let mut out = Vec::new();
    let mut start = 0;
    for end in memchr::memchr_iter(b'\n', text.as_bytes()) {
        // A line feed is one byte and never inside a character: `start..end` are
        // character boundaries.
        let line = &text[start..end];
        out.push(line.strip_suffix('\r').unwrap_or(line));
        start = end + 1;
    }
    if start < text.len() {
        out.push(&text[start..]);
    }
    out
}

/// One line split into trimmed cells. Quotes around a whole cell are removed (no
/// text format furi reads puts a separator inside quotes).
pub(super) fn cells(line: &str, separator: char) -> Vec<&str> {
    let mut out = Vec::new();
    cells_into(line, separator, &mut out);
    out
}

/// [`cells`] into a vector kept from row to row (no allocation per row).
pub(crate) fn cells_into<'a>(line: &'a str, separator: char, out: &mut Vec<&'a str>) {
    out.clear();
    out.extend(line.split(separator).map(unquoted));
}

/// A cell trimmed, and without the quotes around it if it has them.
fn unquoted(cell: &str) -> &str {
    let cell = cell.trim();
    if cell.starts_with('"') || cell.ends_with('"') {
        cell.trim_matches('"').trim()
    } else {
        cell
    }
}

/// Whether every cell of a row is empty.
pub(crate) fn is_blank(cells: &[&str]) -> bool {
    cells.iter().all(|c| c.is_empty())
}

/// A coordinate cell: a number, or missing when empty or NaN.
pub(super) fn coordinate(
    cell: Option<&&str>,
    line: usize,
    column: usize,
    decimal_comma: bool,
) -> Result<f32, ReadError> {
    let cell = cell.map(|c| c.trim()).unwrap_or("");
    if cell.is_empty() {
        return Ok(f32::NAN);
    }
    // fast-float and the standard library both round correctly: the same values,
    // several times faster.
    let parsed = if decimal_comma {
        fast_float2::parse::<f32, _>(cell.replace(',', "."))
    } else {
        fast_float2::parse::<f32, _>(cell)
    };
    match parsed {
        Ok(v) if v.is_finite() => Ok(v),
        // The spellings of a missing sample, looked at only when a cell is no number.
        _ if cell.eq_ignore_ascii_case("nan")
            || cell.eq_ignore_ascii_case("-nan")
            || cell.eq_ignore_ascii_case("1.#qnan") =>
        {
            Ok(f32::NAN)
        }
        _ => Err(ReadError::syntax(
            line,
            format!("column {column}: '{cell}' is not a number"),
        )),
    }
}

/// A sample from three coordinates, missing when any coordinate is, or (by option)
/// when all three are exactly zero.
pub(super) fn sample(x: f32, y: f32, z: f32, scale: f32, zeros_missing: bool) -> Vec3 {
    let p = Vec3::new(x, y, z);
    if !p.is_finite() || (zeros_missing && p == Vec3::ZERO) {
        Vec3::NAN
    } else {
        p * scale
    }
}

/// A number cell that must be there (frame numbers, rates).
pub(super) fn number(cell: &str) -> Option<f64> {
    fast_float2::parse::<f64, _>(cell.trim())
        .ok()
        .filter(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_those_of_str_lines() {
        for text in [
            "",
            "\n",
            "\n\n",
            "a",
            "a\n",
            "a\r\n",
            "a\r",
            "\r",
            "\r\n\r\n",
            "a\r\r\nb",
            "a\nb\r\nc",
            "a\rb\nc\r",
            "é\nü\r\n",
        ] {
            assert_eq!(lines(text), text.lines().collect::<Vec<_>>(), "{text:?}");
        }
    }

    #[test]
    fn latin1_and_bom_are_decoded() {
        assert_eq!(decode(b"\xef\xbb\xbfab"), "ab");
        assert_eq!(decode(b"arri\xe8re"), "arrière");
    }

    #[test]
    fn padded_nan_and_blank_cells_are_missing() {
        for cell in ["", "  ", " NaN ", "nan", "-nan"] {
            assert!(
                coordinate(Some(&cell), 1, 1, false).unwrap().is_nan(),
                "{cell:?}"
            );
        }
        assert!(coordinate(None, 1, 1, false).unwrap().is_nan());
        assert_eq!(coordinate(Some(&" 12.5 "), 1, 1, false).unwrap(), 12.5);
        assert_eq!(coordinate(Some(&"12,5"), 1, 1, true).unwrap(), 12.5);
        assert!(coordinate(Some(&"x"), 3, 4, false).is_err());
        assert!(sample(0.0, 0.0, 0.0, 1.0, true).is_nan());
        assert_eq!(sample(0.0, 0.0, 0.0, 1.0, false), Vec3::ZERO);
        assert_eq!(
            sample(1.0, 2.0, 3.0, 10.0, true),
            Vec3::new(10.0, 20.0, 30.0)
        );
    }
}
