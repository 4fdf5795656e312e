//! Property tests: whatever bytes a file holds, the readers and parsers answer with
//! a recording or a one-line error, never a panic; preparation of any recording a
//! reader could give answers the same way. Case counts are bounded so the suite
//! stays fast (`FURI_PROPTEST_CASES=N` searches longer; the fuzz targets in fuzz/
//! far longer still).

use furi::analysis::{Options, prepare_recording};
use furi::app::config::parse_furi_toml;
use furi::marker_set::MarkerSet;
use furi::readers::{self, ReadOptions};
use furi::recording::{Format, Recording, SourceMeta, UpAxis};
use furi::units::{Hz, Seconds};
use glam::Vec3;
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The case count, or `FURI_PROPTEST_CASES` for a longer search.
fn cases(default: u32) -> u32 {
    std::env::var("FURI_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

const EXTENSIONS: [&str; 6] = ["csv", "trc", "c3d", "tsv", "bvh", "txt"];

fn real(name: &str) -> PathBuf {
    crate::util::real(name)
}

/// A fixture of tests/data (QTM TSV and BVH written from the formats' documentation).
fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// Real files, each cut to a size a mutation test can go through quickly, with the
/// extension it came with.
fn corpus() -> &'static [(Vec<u8>, &'static str)] {
    static FILES: OnceLock<Vec<(Vec<u8>, &'static str)>> = OnceLock::new();
    FILES.get_or_init(|| {
        let sample =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/sessions/fuji_musume/s1_take1.csv");
        let lines = |path: &Path, n: usize| -> Vec<u8> {
            let text = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let end = text
                .iter()
                .enumerate()
                .filter(|(_, b)| **b == b'\n')
                .nth(n - 1)
                .map_or(text.len(), |(i, _)| i + 1);
            text[..end].to_vec()
        };
        vec![
            (lines(&sample, 60), "csv"),
            (lines(&real("opensim_blanks.trc"), 40), "trc"),
            (lines(&real("pyomeca_comma.trc"), 20), "trc"),
            (lines(&real("nexus24_trial.csv"), 30), "csv"),
            (
                std::fs::read(real("c3dorg_sample01_Eb015pi.c3d")).unwrap(),
                "c3d",
            ),
            (
                std::fs::read(real("c3dorg_sample01_Eb015vr.c3d")).unwrap(),
                "c3d",
            ),
            (
                std::fs::read(real("c3dorg_sample01_Eb015si.c3d")).unwrap(),
                "c3d",
            ),
            (motive_text().into_bytes(), "csv"),
            (
                lines(&fixture("qualisys/qtm_frame_time_header.tsv"), 16),
                "tsv",
            ),
            (
                lines(&fixture("qualisys/qtm_types_per_frame.tsv"), 16),
                "tsv",
            ),
            (
                lines(&fixture("qualisys/qtm_coordinates_only.tsv"), 14),
                "tsv",
            ),
            (lines(&fixture("bvh/cmu_zyx.bvh"), 160), "bvh"),
            (
                lines(&fixture("bvh/neuron_yxz_displacement.bvh"), 180),
                "bvh",
            ),
        ]
    })
}

fn motive_text() -> String {
    "Format Version,1.23,Take Name,t,Capture Frame Rate,120,Export Frame Rate,60,Total Exported Frames,3,Length Units,Meters\n\n\
     ,Type,Rigid Body,Rigid Body,Rigid Body,Marker,Marker,Marker\n,Name,Fan,Fan,Fan,D:LFHD,D:LFHD,D:LFHD\n\
     ,ID,1,1,1,2,2,2\n,,Position,Position,Position,Position,Position,Position\n\
     Frame,Time (Seconds),X,Y,Z,X,Y,Z\n0,0,9,9,9,0.1,1.5,0.2\n1,0.016667,9,9,9,,,\n2,0.033333,9,9,9,0.12,1.5,0.2\n"
        .to_string()
}

/// What a reader gave back is whole: sizes agree, the rate is usable, and an error
/// is one line.
fn check(result: Result<Recording, furi::ReadError>) {
    match result {
        Ok(rec) => {
            assert!(rec.frame_count() > 0);
            assert!(rec.marker_count() > 0);
            assert_eq!(
                rec.positions().len(),
                rec.frame_count() * rec.marker_count()
            );
            assert!(rec.rate().0.is_finite() && rec.rate().0 > 0.0);
        }
        Err(e) => {
            let text = e.to_string();
            assert!(!text.contains('\n') && !text.contains('\r'), "{text:?}");
            assert!(!text.is_empty());
        }
    }
}

/// One change to a file.
#[derive(Clone, Debug)]
enum Mutation {
    Flip { at: usize, value: u8 },
    Truncate { at: usize },
    InsertLine { at: usize, line: String },
    Duplicate { at: usize, len: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(at, value)| Mutation::Flip { at, value }),
        1 => any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        2 => (any::<usize>(), "[ -~\t]{0,40}").prop_map(|(at, line)| Mutation::InsertLine { at, line }),
        1 => (any::<usize>(), 0usize..2000).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    if bytes.is_empty() {
        return;
    }
    match m {
        Mutation::Flip { at, value } => {
            let i = at % bytes.len();
            bytes[i] = *value;
        }
        Mutation::Truncate { at } => bytes.truncate(at % bytes.len()),
        Mutation::InsertLine { at, line } => {
            let i = at % bytes.len();
            // At the start of the line `i` is in.
            let start = bytes[..i]
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |p| p + 1);
            let mut text = line.clone().into_bytes();
            text.push(b'\n');
            bytes.splice(start..start, text);
        }
        Mutation::Duplicate { at, len } => {
            let i = at % bytes.len();
            let end = (i + len).min(bytes.len());
            let copy = bytes[i..end].to_vec();
            bytes.splice(end..end, copy);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(256), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2048), ext in 0usize..7, zeros in any::<bool>()) {
        let ext = EXTENSIONS.get(ext).map(|e| e.to_string());
        check(readers::read_bytes_with(&bytes, ext, &ReadOptions { zeros_missing: zeros }));
    }

    #[test]
    fn random_text_lines_never_panic(lines in proptest::collection::vec("[ -~\t]{0,60}", 0..20), ext in 0usize..6) {
        let text = lines.join("\n");
        check(readers::read_bytes(text.as_bytes(), Some(EXTENSIONS[ext].to_string())));
    }

    #[test]
    fn mutated_real_files_never_panic(file in 0usize..13, mutations in proptest::collection::vec(mutation(), 1..6), zeros in any::<bool>()) {
        let (original, ext) = &corpus()[file];
        let mut bytes = original.clone();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        let options = ReadOptions { zeros_missing: zeros };
        check(readers::read_bytes_with(&bytes, Some(ext.to_string()), &options));
        // And straight into each reader, past format detection.
        check(readers::native_csv::read(&bytes));
        check(readers::trc::read(&bytes, &options));
        check(readers::c3d::read(&bytes, &options));
        check(readers::motive_csv::read(&bytes, &options));
        check(readers::vicon_csv::read(&bytes, &options));
        check(readers::qualisys_tsv::read(&bytes, &options));
        check(readers::bvh::read(&bytes, &options));
    }

    /// Random recordings through furi's own writers and back: the TRC and C3D
    /// writers keep every f32, and what the BVH writer makes of them reads again.
    #[test]
    fn random_recordings_survive_the_writers(
        markers in 1usize..5,
        frames in 2usize..20,
        values in proptest::collection::vec(prop_oneof![4 => -5e3f32..5e3, 1 => Just(f32::NAN)], 60..300),
    ) {
        let positions: Vec<Vec3> = (0..markers * frames)
            .map(|i| {
                let v = |k: usize| values[(3 * i + k) % values.len()];
                let p = Vec3::new(v(0), v(1), v(2));
                if p.is_finite() { p } else { Vec3::NAN }
            })
            .collect();
        let labels = (0..markers).map(|m| format!("m{m}")).collect();
        let rec = Recording::new(Hz(120.0), labels, positions, SourceMeta::new(Format::NativeCsv)).unwrap();
        let mut trc = Vec::new();
        readers::trc::write(&rec, &mut trc).unwrap();
        let mut c3d = Vec::new();
        readers::c3d::write::write(&rec, &mut c3d).unwrap();
        for (bytes, ext) in [(trc, "trc"), (c3d, "c3d")] {
            let back = readers::read_bytes(&bytes, Some(ext.into())).unwrap();
            prop_assert_eq!(back.labels(), rec.labels());
            prop_assert_eq!(back.rate(), rec.rate());
            for (a, b) in back.positions().iter().zip(rec.positions()) {
                prop_assert!(a.is_nan() && b.is_nan() || a == b, "{}: {} against {}", ext, a, b);
            }
        }
        let mut bvh = Vec::new();
        readers::bvh::write_point_cloud(&rec, &mut bvh).unwrap();
        check(readers::read_bytes(&bvh, Some("bvh".into())));
    }
}

/// TOML-ish text built from the keys the parsers know, so that cases get past the
/// TOML syntax into the marker-set and option checks.
fn config_text() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        Just("preset".to_string()),
        Just("up".to_string()),
        Just("standing".to_string()),
        Just("max_gap".to_string()),
        Just("lowpass".to_string()),
        Just("criterion".to_string()),
        Just("waist_back".to_string()),
        Just("fan".to_string()),
        Just("head_top".to_string()),
        "[a-z_]{1,10}",
    ];
    let value = prop_oneof![
        Just("\"paper32\"".to_string()),
        Just("\"plug-in-gait\"".to_string()),
        Just("\"cmu41\"".to_string()),
        Just("\"z\"".to_string()),
        Just("\"-x\"".to_string()),
        Just("\"anchored\"".to_string()),
        Just("[\"LPSI\", \"RPSI\"]".to_string()),
        Just("[]".to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        "\"[ -~]{0,12}\"",
    ];
    let table = prop_oneof![
        Just(String::new()),
        Just("[markers]\n".to_string()),
        Just("[markers.roles]\n".to_string()),
        Just("[roles]\n".to_string()),
        Just("[analysis]\n".to_string()),
        "\\[[a-z.]{1,12}\\]\n",
    ];
    proptest::collection::vec((table, key, value), 0..8).prop_map(|entries| {
        entries
            .into_iter()
            .map(|(t, k, v)| format!("{t}{k} = {v}\n"))
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(512), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn config_parsers_never_panic(text in config_text()) {
        let labels: Vec<String> = (1..=32).map(|n| n.to_string()).collect();
        match MarkerSet::from_toml(&text) {
            Ok(set) => { let _ = set.resolve(&labels); }
            Err(e) => prop_assert!(!e.contains('\n'), "{e}"),
        }
        match parse_furi_toml(&text) {
            Ok(o) => {
                prop_assert!(o.standing.0.is_finite() && o.standing.0 > 0.0);
                prop_assert!(o.max_gap.0.is_finite() && o.max_gap.0 >= 0.0);
                prop_assert!(o.lowpass_hz.is_none_or(|hz| hz.is_finite() && hz > 0.0));
            }
            Err(e) => prop_assert!(!e.contains('\n'), "{e}"),
        }
    }

    #[test]
    fn arbitrary_text_to_the_config_parsers_never_panics(text in "[ -~\n\t]{0,200}") {
        let _ = MarkerSet::from_toml(&text);
        let _ = parse_furi_toml(&text);
    }
}

/// A recording a reader could give: the paper's labels (or some of them, or
/// others), any rate, frames of positions near a standing body or anywhere, with
/// missing samples.
fn recording() -> impl Strategy<Value = Recording> {
    let labels = prop_oneof![
        4 => Just((1..=32).map(|n| n.to_string()).collect::<Vec<_>>()),
        1 => proptest::collection::vec("[0-9A-Z]{1,3}", 1..40),
    ];
    (
        labels,
        2usize..240,
        prop_oneof![Just(60.0), Just(120.0), 0.5f64..2000.0],
        0.0f32..0.6,
        any::<u64>(),
        prop_oneof![Just(1.0f32), 0.0f32..10_000.0],
    )
        .prop_map(|(labels, frames, rate, missing, seed, spread)| {
            let mut x = seed | 1;
            let mut next = move || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 40) as f32 / (1u64 << 24) as f32
            };
            let n = labels.len();
            let mut positions = Vec::with_capacity(frames * n);
            for _ in 0..frames {
                for m in 0..n {
                    if next() < missing {
                        positions.push(Vec3::NAN);
                    } else {
                        // Markers spread about a body-sized column, y up.
                        let base = Vec3::new(
                            (m % 5) as f32 * 60.0,
                            200.0 + m as f32 * 45.0,
                            (m % 3) as f32 * 50.0,
                        );
                        let jitter = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * spread;
                        positions.push(base + jitter);
                    }
                }
            }
            Recording::new(Hz(rate), labels, positions, SourceMeta::new(Format::Trc))
                .expect("sizes agree by construction")
        })
}

fn options() -> impl Strategy<Value = Options> {
    (
        prop_oneof![Just(0.5f64), 0.001f64..5.0],
        prop_oneof![Just(0.25f64), 0.0f64..2.0],
        prop_oneof![Just(None), (0.1f64..500.0).prop_map(Some)],
        prop_oneof![
            Just(None),
            Just(Some(UpAxis::Y)),
            Just(Some(UpAxis::Z)),
            Just(Some(UpAxis::X))
        ],
    )
        .prop_map(|(standing, max_gap, lowpass_hz, up)| Options {
            standing: Seconds(standing),
            max_gap: Seconds(max_gap),
            lowpass_hz,
            up,
            ..Options::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(96), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn prepare_recording_never_panics(rec in recording(), options in options()) {
        let frames = rec.frame_count();
        match prepare_recording(Path::new("random.trc"), rec, &options) {
            Ok(prepared) => {
                prop_assert_eq!(prepared.body.frame_count(), frames);
                prop_assert_eq!(prepared.angles.frame_count(), frames);
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.starts_with("random.trc: "), "{}", text);
                prop_assert!(!text.contains('\n'), "{}", text);
            }
        }
    }
}
