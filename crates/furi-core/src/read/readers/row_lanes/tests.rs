use super::*;
use crate::read::readers::decimal::random::{random_text, xorshift};

/// What a cell's text means to the readers' reference parser, as the f32 they keep.
fn reference(cell: &[u8]) -> Option<f32> {
    let text = std::str::from_utf8(cell).ok()?;
    text.parse::<f64>().ok().map(|v| v as f32)
}

/// A line of `cells` joined by `sep`, after a first cell long enough that every
/// group ends eight bytes or more into the line, and the bounds of each group of
/// four.
fn line_of(cells: &[Vec<u8>], sep: u8) -> (Vec<u8>, Vec<[usize; 5]>) {
    let mut line = b"12345678".to_vec();
    let mut bounds = vec![line.len()];
    for cell in cells {
        line.push(sep);
        line.extend_from_slice(cell);
        bounds.push(line.len());
    }
    // A bound is where a cell ends: at the separator before the next.
    let groups = bounds
        .windows(5)
        .step_by(4)
        .map(|w| [w[0], w[1], w[2], w[3], w[4]])
        .collect();
    (line, groups)
}

/// Every implementation on this CPU gives, for a group it accepts, the reference's
/// bits for each cell; and `check` is told whether it accepted.
fn agrees_with_the_reference(cells: &[Vec<u8>], mut check: impl FnMut(&str, bool)) {
    let (line, groups) = line_of(cells, b',');
    for (g, bounds) in groups.iter().enumerate() {
        let texts = &cells[4 * g..4 * g + 4];
        let expected: Option<Vec<f32>> = texts.iter().map(|c| reference(c)).collect();
        let mut results = vec![("scalar", Scalar.four_cells(&line, bounds))];
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = avx2::Avx2::new() {
            results.push(("avx2", avx2.four_cells(&line, bounds)));
        }
        for (name, got) in results {
            let shown = texts
                .iter()
                .map(|c| String::from_utf8_lossy(c).into_owned())
                .collect::<Vec<_>>()
                .join(",");
            if let Some(got) = got {
                let expected = expected
                    .clone()
                    .unwrap_or_else(|| panic!("{name} accepted {shown}, which is no number"));
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(&expected), "{name}: {shown}");
            }
            check(name, got.is_some());
        }
    }
}

#[test]
fn plain_short_decimals_are_accepted_with_the_reference_bits() {
    let cells: Vec<Vec<u8>> = [
        "1632.3", "-62.8", "0.008333", "-0.00833", "7", "-7", "12345678", "-1234567", "0.5", "-0",
        "0000.001", "99999.99", "1.234567", "-1.23456", "100", "-2.5",
    ]
    .iter()
    .map(|c| c.as_bytes().to_vec())
    .collect();
    agrees_with_the_reference(&cells, |name, accepted| {
        assert!(accepted, "{name} refused a group of plain decimals");
    });
}

#[test]
fn anything_else_in_a_group_makes_it_refused() {
    for odd in [
        "",
        "-",
        ".",
        ".5",
        "-.5",
        "5.",
        "1.2.3",
        "+5",
        "1e3",
        " 12",
        "12 ",
        "123456789",
        "-12345678",
        "1,5",
        "--5",
        "5-",
        "nan",
        "0x10",
    ] {
        let mut cells: Vec<Vec<u8>> = ["1.5", "-2.25", "3"]
            .iter()
            .map(|c| c.as_bytes().to_vec())
            .collect();
        cells.push(odd.as_bytes().to_vec());
        if odd.contains(',') {
            // A separator inside would make another cell: it is no cell.
            continue;
        }
        agrees_with_the_reference(&cells, |name, accepted| {
            assert!(
                !accepted || name == "scalar" && odd.len() == 9,
                "{name} accepted {odd:?}"
            );
        });
    }
}

#[test]
fn random_cells_are_the_reference_bits_or_refused() {
    let mut next = xorshift(0x2545_f491_4f6c_dd1d);
    let (mut by_scalar, mut by_vector) = (0, 0);
    let groups = 100_000;
    for _ in 0..groups {
        let cells: Vec<Vec<u8>> = (0..4)
            .map(|_| {
                let mut cell = random_text(&mut next, 11, b".-+e ", 5);
                if next().is_multiple_of(3) && !cell.is_empty() {
                    cell[0] = b'-';
                }
                cell
            })
            .collect();
        agrees_with_the_reference(&cells, |name, ok| match name {
            "scalar" => by_scalar += usize::from(ok),
            _ => by_vector += usize::from(ok),
        });
    }
    // The vector parser takes nearly all that the scalar one does (it refuses a
    // minus before eight digits).
    #[cfg(target_arch = "x86_64")]
    if avx2::Avx2::new().is_some() {
        assert!(
            by_vector * 10 >= by_scalar * 9 && by_scalar > 500,
            "vector {by_vector}, scalar {by_scalar} of {groups}"
        );
    }
}

/// Runs `check` with each implementation on this CPU, by name.
fn every_lanes(mut check: impl FnMut(&str, &dyn Fn(&[u8], u8, &mut Vec<usize>) -> (usize, usize))) {
    check("scalar", &|text, sep, out| {
        line_separators(Scalar, text, sep, out)
    });
    #[cfg(target_arch = "x86_64")]
    if let Some(avx2) = avx2::Avx2::new() {
        check("avx2", &|text, sep, out| {
            line_separators(avx2, text, sep, out)
        });
    }
}

#[test]
fn separators_and_the_lines_end_are_found_in_blocks_and_nothing_else_is() {
    let dense = vec![b','; 77];
    let mut mixed = Vec::new();
    for i in 0..300u32 {
        mixed.push(if i % 7 == 3 || i % 11 == 0 {
            b','
        } else {
            b'0' + (i % 10) as u8
        });
    }
    let tabs: Vec<u8> = b"1.5\t-2.25\t\t3".repeat(9);
    let lines: Vec<&[u8]> = vec![
        b"",
        b",",
        b"1,2",
        b"0,0.008333,229.1,1632.3,-62.8,,7",
        b",,,,,,,,,,,,,,,,,",
        // Bytes one off a comma ('+', '-') or a line feed, and bytes with the high
        // bit set.
        b"+-,\xac\xff,\x2c\x2b\x2d\x8c,\x0b\x09\x8a,",
        &dense,
        &mixed,
        &tabs,
    ];
    // Each line alone, followed by another, and at every offset from a block's start
    // (a line after another starts anywhere in a block).
    let mut texts = Vec::new();
    for line in &lines {
        for before in [0, 1, 13, 31, 32, 33] {
            for after in [&b""[..], b"\n", b"\r\n", b"\n1,2\n", b"\n\n,"] {
                // The line's end is its line feed, after any carriage return.
                let end = before + line.len() + usize::from(after.starts_with(b"\r"));
                texts.push((
                    before,
                    end,
                    line.to_vec(),
                    [&vec![b'7'; before][..], line, after].concat(),
                ));
            }
        }
    }
    every_lanes(|name, separators| {
        // One list for every line, as a reader keeps it: what is past the count
        // from a longer line before must not matter.
        let mut out = Vec::new();
        for (before, line_end, line, text) in texts.iter().rev().chain(texts.iter()) {
            for sep in [b',', b'\t'] {
                let (n, end) = separators(text, sep, &mut out);
                let expected: Vec<usize> = (0..line.len())
                    .filter(|&i| line[i] == sep)
                    .map(|i| i + before)
                    .collect();
                let shown = String::from_utf8_lossy(text);
                assert_eq!(&out[..n], &expected[..], "{name}: {shown:?}");
                assert_eq!(end, *line_end, "{name}: {shown:?}");
                assert!(out.len() > n, "{name}: no room for the line's end");
            }
        }
    });
}

/// For the mantissas m given and every d of at most seven decimals, how many of
/// m / 10^d have an f32 from the vector parse that is not the scalar parse's
/// (m * the f64 nearest 10^-d against m / 10^d), or not the decimal's correctly
/// rounded f32 (an inexact quotient on a midpoint between two f32, where rounding
/// twice differs from rounding once: the TRC reader keeps the correctly rounded
/// f32).
fn short_decimal_faults(mantissas: impl Iterator<Item = u64> + Clone) -> usize {
    const POWERS: [f64; 8] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7];
    const TENTHS: [f64; 8] = [1e0, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
    let mut faults = 0;
    for d in 0..8 {
        assert_eq!(TENTHS[d], 1.0 / POWERS[d], "10^-{d} is not the nearest f64");
        for m in mantissas.clone() {
            let m = m as f64;
            let quotient = m / POWERS[d];
            let product = m * TENTHS[d];
            let on_midpoint = quotient.to_bits() & 0x1FFF_FFFF == 0x1000_0000;
            let inexact = (-quotient).mul_add(POWERS[d], m) != 0.0;
            faults += usize::from(
                (quotient as f32).to_bits() != (product as f32).to_bits() || on_midpoint && inexact,
            );
        }
    }
    faults
}

#[test]
fn the_vector_parse_gives_the_correctly_rounded_f32_for_a_sample_of_short_decimals() {
    // Every mantissa below 10^5, and a stride through the rest up to 10^8.
    let sample = (0..100_000u64)
        .chain((100_000..100_000_000).step_by(9_973))
        .chain([99_999_999]);
    assert_eq!(short_decimal_faults(sample), 0);
}

#[test]
#[ignore = "8 * 10^8 cases: a second or two in release, minutes in debug"]
fn the_vector_parse_gives_the_correctly_rounded_f32_for_every_short_decimal() {
    assert_eq!(short_decimal_faults(0..100_000_000u64), 0);
}
