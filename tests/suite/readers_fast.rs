//! The fast text readers give the bits the reference readers give: furi CSV against
//! the csv-crate reader, TRC against the line-by-line reader, on every sample, on the
//! real TRC files, and on generated files with every oddity the formats allow (gaps,
//! NaN cells, padding, CRLF, comments, blank lines, many digits, exponents, negative
//! zeros). Where the fast reader hands a file over, the answer must still be the
//! reference's, error messages included.

use furi::readers::{ReadOptions, native_csv, trc};
use furi::recording::Recording;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
}

fn csv_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            if !path.ends_with("reports") {
                csv_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "csv") {
            out.push(path);
        }
    }
}

/// Same labels, rate, metadata and every coordinate's bits (NaN as NaN).
fn assert_same_bits(a: &Recording, b: &Recording, what: &str) {
    assert_eq!(a.labels(), b.labels(), "{what}");
    assert_eq!(a.rate().0.to_bits(), b.rate().0.to_bits(), "{what}");
    assert_eq!(a.meta, b.meta, "{what}");
    assert_eq!(a.positions().len(), b.positions().len(), "{what}");
    for (i, (p, q)) in a.positions().iter().zip(b.positions()).enumerate() {
        let same = |x: f32, y: f32| x.to_bits() == y.to_bits() || x.is_nan() && y.is_nan();
        assert!(
            same(p.x, q.x) && same(p.y, q.y) && same(p.z, q.z),
            "{what}: sample {i}: {p} against {q}"
        );
    }
}

fn same_answer_csv(bytes: &[u8], what: &str) {
    let reference = native_csv::read_with_csv_crate(bytes);
    let answer = native_csv::read(bytes);
    match (&answer, &reference) {
        (Ok(a), Ok(b)) => assert_same_bits(a, b, what),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
        _ => panic!("{what}: fast {answer:?}, reference {reference:?}"),
    }
}

#[test]
fn every_sample_reads_to_the_same_bits_by_the_fast_path() {
    let mut files = Vec::new();
    csv_files(&samples(), &mut files);
    assert!(files.len() >= 20, "{files:?}");
    for file in files {
        let bytes = std::fs::read(&file).unwrap();
        let what = file.display().to_string();
        let fast = native_csv::read_fast_only(&bytes)
            .unwrap_or_else(|| panic!("{what}: the fast reader handed a sample over"))
            .unwrap();
        assert_same_bits(
            &fast,
            &native_csv::read_with_csv_crate(&bytes).unwrap(),
            &what,
        );
        // And through the file path, which streams in chunks.
        assert_same_bits(&furi::readers::read_path(&file).unwrap(), &fast, &what);
    }
}

#[test]
fn the_benchmark_session_reads_to_the_same_bits_in_one_piece_and_streamed() {
    let rec =
        furi::synth::long_session(7, furi::units::Hz(120.0), furi::units::Seconds(30.0)).unwrap();
    for decimals in [1, 2, 6] {
        let mut bytes = Vec::new();
        native_csv::write_with_precision(&rec, decimals, &mut bytes).unwrap();
        let fast = native_csv::read_fast_only(&bytes).unwrap().unwrap();
        let reference = native_csv::read_with_csv_crate(&bytes).unwrap();
        assert_same_bits(&fast, &reference, &format!("{decimals} decimals"));
        // Streamed a chunk at a time: lines cut at chunk ends are whole again.
        let streamed = native_csv::read_stream_fast(&bytes[..], bytes.len() as u64)
            .unwrap()
            .unwrap();
        assert_same_bits(
            &streamed,
            &reference,
            &format!("{decimals} decimals, streamed"),
        );
    }
}

#[test]
fn oddities_are_read_alike_or_handed_over() {
    let cases: &[&str] = &[
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,5,6\n",
        "time,a_x,a_y,a_z\r\n0,1,2,3\r\n0.5,,,\r\n1.0,NaN,nan, 7 \r\n",
        "# c\n\nframe,time,a_x,a_y,a_z\n0,0,1e3,-0,-0.0\n# mid\n\n,,,,\n1,0.5,+4,5.,.5\n",
        "frame,time,a_x,a_y,a_z\nx,0,1,2,3\n1,0.5,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n\"0\",0,\"1\",2,3\n1,0.5,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\r1,0.5,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,5\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,5,6,7\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,x,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,inf,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,\u{e9},6\n",
        "frame,time,a_x,a_y,a_z\n\u{e9},0,1,2,3\n1,0.5,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,12345678901234567890.5,0.1234567890123456789012,3\n1,0.5,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n0,0,1,2,3\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n",
        "frame;time;a_x;a_y;a_z\n0;0;1;2;3\n",
        "\u{feff}frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,5,6\n",
        "frame,time,a_x,a_y,a_z\n0,0,1,2,3\n1,0.5,4,5,6",
        "frame,time,a_x,a_y,a_z,a_x,a_y,a_z\n",
    ];
    for (i, text) in cases.iter().enumerate() {
        same_answer_csv(text.as_bytes(), &format!("case {i}: {text:?}"));
    }
    let invalid_utf8 = b"frame,time,a_x,a_y,a_z\n0,0,1,2,3\n\xff,0.5,4,5,6\n";
    same_answer_csv(invalid_utf8, "a byte that is not UTF-8 in the frame cell");
}

/// A generated cell: a number printed in one of the ways files print them, or a gap.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (-1e6f64..1e6, 0usize..8).prop_map(|(v, d)| format!("{v:.d$}")),
        1 => (-1e6f32..1e6).prop_map(|v| format!("{v}")),
        1 => (-1e3f64..1e3).prop_map(|v| format!("{v:e}")),
        1 => Just(String::new()),
        1 => prop_oneof![Just("NaN"), Just("nan"), Just(" 1.5 "), Just("-0"), Just("007.25")]
            .prop_map(str::to_string),
    ]
}

fn generated_file() -> impl Strategy<Value = String> {
    (
        1usize..4,
        2usize..30,
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_flat_map(|(markers, frames, has_frame, crlf, comments)| {
            proptest::collection::vec(proptest::collection::vec(cell(), markers * 3), frames)
                .prop_map(move |rows| {
                    let eol = if crlf { "\r\n" } else { "\n" };
                    let mut text = String::new();
                    if comments {
                        text.push_str(&format!("# generated{eol}{eol}"));
                    }
                    if has_frame {
                        text.push_str("frame,");
                    }
                    text.push_str("time");
                    for m in 0..markers {
                        text.push_str(&format!(",m{m}_x,m{m}_y,m{m}_z"));
                    }
                    text.push_str(eol);
                    for (f, row) in rows.iter().enumerate() {
                        if comments && f == 1 {
                            text.push_str(&format!("# between rows{eol}{eol}"));
                        }
                        if has_frame {
                            text.push_str(&format!("{f},"));
                        }
                        text.push_str(&format!("{:.6}", f as f64 / 120.0));
                        for c in row {
                            text.push(',');
                            text.push_str(c);
                        }
                        text.push_str(eol);
                    }
                    text
                })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn generated_csv_reads_to_the_reference_bits(text in generated_file()) {
        same_answer_csv(text.as_bytes(), &text);
    }

    #[test]
    fn generated_trc_reads_to_the_reference_bits(text in generated_file(), zeros in any::<bool>()) {
        let rec = native_csv::read_with_csv_crate(text.as_bytes());
        if let Ok(rec) = rec {
            let mut bytes = Vec::new();
            trc::write(&rec, &mut bytes).unwrap();
            same_answer_trc(&bytes, zeros, "generated");
        }
    }
}

fn same_answer_trc(bytes: &[u8], zeros_missing: bool, what: &str) {
    let options = ReadOptions { zeros_missing };
    let reference = trc::read_line_by_line(bytes, &options);
    let answer = trc::read(bytes, &options);
    match (&answer, &reference) {
        (Ok(a), Ok(b)) => assert_same_bits(a, b, what),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
        _ => panic!("{what}: fast {answer:?}, reference {reference:?}"),
    }
}

#[test]
fn trc_files_and_oddities_read_to_the_reference_bits() {
    // The real TRC exports the other reader tests use.
    let real = crate::util::real_dir();
    let mut seen = 0;
    for entry in std::fs::read_dir(&real).expect("tests/data/real is in the repository") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "trc") {
            let bytes = std::fs::read(&path).unwrap();
            for zeros in [false, true] {
                same_answer_trc(&bytes, zeros, &path.display().to_string());
            }
            seen += 1;
        }
    }
    assert!(seen >= 4, "{seen} TRC files");
    let rec =
        furi::synth::long_session(3, furi::units::Hz(120.0), furi::units::Seconds(20.0)).unwrap();
    let mut bytes = Vec::new();
    trc::write(&rec, &mut bytes).unwrap();
    for zeros in [false, true] {
        same_answer_trc(&bytes, zeros, "synthetic session");
    }
    let header = "PathFileType\t4\t(X/Y/Z)\tt.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t3\t2\tm\nFrame#\tTime\tA\t\t\tB\t\t\nX1\tY1\tZ1\tX2\tY2\tZ2\n\n";
    for rows in [
        "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t\t\t\t4\t5\t6\n3\t0.02\t0\t0\t0\t1e-3\t5\t6\n",
        "1\t0\t1\t2\t3\n2\t0.01\t1\t2\t3\t4\t5\t6\t7\n5\t0.02\t 1 \t\"2\"\tNaN\t4\t5\t6\n",
        "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\tx\t3\t4\t5\t6\n",
        "1\t0\t1\t2\t3\t4\t5\t6\nz\t0.01\t1\t2\t3\t4\t5\t6\n",
        "1\t0\t1.000000059604644775390625\t2\t3\t4\t5\t6\r\n2\t0.01\t0.1\t0.2\t0.3\t4\t5\t6\r\n",
    ] {
        for zeros in [false, true] {
            same_answer_trc(format!("{header}{rows}").as_bytes(), zeros, rows);
        }
    }
}

#[test]
fn generated_positions_survive_the_trc_writer() {
    let rec =
        furi::synth::long_session(5, furi::units::Hz(60.0), furi::units::Seconds(5.0)).unwrap();
    let mut bytes = Vec::new();
    trc::write(&rec, &mut bytes).unwrap();
    let back = trc::read(&bytes, &ReadOptions::default()).unwrap();
    assert_eq!(back.labels(), rec.labels());
    assert_eq!(back.rate(), rec.rate());
    for (a, b) in back.positions().iter().zip(rec.positions()) {
        assert!(
            a.is_nan() && b.is_nan() || (*a - *b).length() < 1e-3,
            "{a} {b}"
        );
    }
}
