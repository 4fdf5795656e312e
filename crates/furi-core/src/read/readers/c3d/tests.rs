//! Hand-built C3D files for the quirks real writers have.

use super::*;
use crate::units::Frame;

const POINT: i8 = 1;
const ANALOG: i8 = 2;
const TRIAL: i8 = 3;
const FORCE_PLATFORM: i8 = 4;

/// How the parameter list ends.
#[derive(Clone, Copy, PartialEq)]
enum End {
    /// The last parameter's offset is 0 (the standard).
    ZeroOffset,
    /// A zero-length name after the last parameter (Motive).
    ZeroName,
}

#[derive(Clone)]
struct Spec {
    processor: Processor,
    float: bool,
    scale: f32,
    labels: Vec<String>,
    /// frames x points, `None` for an invalid sample.
    frames: Vec<Vec<Option<[f32; 3]>>>,
    analog_channels: usize,
    analog_ratio: usize,
    units: Option<&'static str>,
    end: End,
    first_frame: u16,
    /// Overrides the header's last frame (to promise more than is there).
    header_last_frame: Option<u16>,
    trial_fields: Option<(u32, u32)>,
    /// Write POINT:FRAMES as a float, as Nexus does past 65,535 frames.
    frames_as_float: bool,
    extra_bytes: usize,
}

impl Spec {
    fn new(processor: Processor, float: bool) -> Spec {
        Spec {
            processor,
            float,
            scale: if float { -0.5 } else { 0.5 },
            labels: vec!["Sub:A".into(), "Sub:B".into()],
            frames: vec![
                vec![Some([1.0, 2.0, 3.5]), Some([-4.0, 5.5, 600.0])],
                vec![None, Some([7.0, 8.0, 9.0])],
                vec![Some([10.0, 11.0, 12.0]), Some([0.0, 0.0, 0.0])],
            ],
            analog_channels: 2,
            analog_ratio: 3,
            units: Some("mm"),
            end: End::ZeroOffset,
            first_frame: 1,
            header_last_frame: None,
            trial_fields: None,
            frames_as_float: false,
            extra_bytes: 0,
        }
    }

    fn build(&self) -> Vec<u8> {
        let p = self.processor;
        let points = self.labels.len();
        let analog = self.analog_channels * self.analog_ratio;
        let mut params = vec![0u8, 0x50, 0, 83 + code(p)];
        let mut entries: Vec<Vec<u8>> = Vec::new();
        for (id, name) in [
            (POINT, "POINT"),
            (ANALOG, "ANALOG"),
            (TRIAL, "TRIAL"),
            (FORCE_PLATFORM, "FORCE_PLATFORM"),
        ] {
            entries.push(group(p, id, name));
        }
        entries.push(param(
            p,
            POINT,
            "USED",
            2,
            &[],
            &p.encode_i16(points as i16),
        ));
        entries.push(param(p, POINT, "SCALE", 4, &[], &p.encode_f32(self.scale)));
        entries.push(param(p, POINT, "RATE", 4, &[], &p.encode_f32(100.0)));
        if self.frames_as_float {
            entries.push(param(
                p,
                POINT,
                "FRAMES",
                4,
                &[],
                &p.encode_f32(self.frames.len() as f32),
            ));
        } else {
            entries.push(param(
                p,
                POINT,
                "FRAMES",
                2,
                &[],
                &p.encode_i16(self.frames.len() as i16),
            ));
        }
        // Up to 255 labels a parameter: LABELS, LABELS2, LABELS3...
        let width = 8;
        for (i, chunk) in self.labels.chunks(255).enumerate() {
            let mut label_bytes = Vec::new();
            for l in chunk {
                label_bytes.extend(format!("{l:<width$}").bytes());
            }
            let name = if i == 0 {
                "LABELS".to_string()
            } else {
                format!("LABELS{}", i + 1)
            };
            entries.push(param(
                p,
                POINT,
                &name,
                -1,
                &[width as u8, chunk.len() as u8],
                &label_bytes,
            ));
        }
        if let Some(u) = self.units {
            entries.push(param(p, POINT, "UNITS", -1, &[u.len() as u8], u.as_bytes()));
        }
        entries.push(param(
            p,
            ANALOG,
            "USED",
            2,
            &[],
            &p.encode_i16(self.analog_channels as i16),
        ));
        entries.push(param(
            p,
            ANALOG,
            "RATE",
            4,
            &[],
            &p.encode_f32(100.0 * self.analog_ratio as f32),
        ));
        // Vicon Nexus writes a zero-sized dimension here.
        entries.push(param(p, FORCE_PLATFORM, "CORNERS", 4, &[3, 4, 0], &[]));
        if let Some((start, end)) = self.trial_fields {
            let words = |v: u32| {
                [
                    p.encode_i16(v as u16 as i16),
                    p.encode_i16((v >> 16) as u16 as i16),
                ]
                .concat()
            };
            entries.push(param(
                p,
                TRIAL,
                "ACTUAL_START_FIELD",
                2,
                &[2],
                &words(start),
            ));
            entries.push(param(p, TRIAL, "ACTUAL_END_FIELD", 2, &[2], &words(end)));
        }
        let count = entries.len();
        for (i, mut e) in entries.into_iter().enumerate() {
            if i + 1 == count && self.end == End::ZeroOffset {
                set_offset(&mut e, p, 0);
            }
            params.extend(e);
        }
        if self.end == End::ZeroName {
            params.extend([0, 0]);
        }
        let param_blocks = params.len().div_ceil(512);
        params[2] = param_blocks as u8;
        params.resize(param_blocks * 512, 0);
        let data_start = 2 + param_blocks;

        let mut header = vec![0u8; 512];
        header[0] = 2;
        header[1] = 0x50;
        let mut put16 = |word: usize, v: u16| {
            header[2 * word - 2..2 * word].copy_from_slice(&p.encode_i16(v as i16));
        };
        put16(2, points as u16);
        put16(3, analog as u16);
        put16(4, self.first_frame);
        let last = self.first_frame as usize + self.frames.len() - 1;
        put16(5, self.header_last_frame.unwrap_or(last.min(65535) as u16));
        put16(9, data_start as u16);
        put16(10, self.analog_ratio as u16);
        header[12..16].copy_from_slice(&p.encode_f32(self.scale));
        header[20..24].copy_from_slice(&p.encode_f32(100.0));

        let mut data = Vec::new();
        for (f, frame) in self.frames.iter().enumerate() {
            for sample in frame {
                let (xyz, residual) = match sample {
                    Some(xyz) => (*xyz, 1.0),
                    None => ([0.0; 3], -1.0),
                };
                for v in xyz {
                    self.put_value(&mut data, v, true);
                }
                self.put_value(&mut data, residual, false);
            }
            // Analog samples that would be points if misread: large, non-zero.
            for a in 0..analog {
                self.put_value(&mut data, 1000.0 + (f * analog + a) as f32, false);
            }
        }
        let mut file = header;
        file.extend(params);
        file.extend(data);
        file.extend(std::iter::repeat_n(0u8, self.extra_bytes));
        file
    }

    fn put_value(&self, out: &mut Vec<u8>, v: f32, scaled: bool) {
        if self.float {
            out.extend(self.processor.encode_f32(v));
        } else {
            let raw = if scaled { v / self.scale.abs() } else { v };
            out.extend(self.processor.encode_i16(raw.round() as i16));
        }
    }
}

fn code(p: Processor) -> u8 {
    match p {
        Processor::Intel => 1,
        Processor::Dec => 2,
        Processor::Mips => 3,
    }
}

fn group(p: Processor, id: i8, name: &str) -> Vec<u8> {
    let mut out = vec![name.len() as u8, (-id) as u8];
    out.extend(name.bytes());
    out.extend(p.encode_i16(3));
    out.push(0);
    out
}

fn param(p: Processor, group: i8, name: &str, kind: i8, dims: &[u8], data: &[u8]) -> Vec<u8> {
    let mut out = vec![name.len() as u8, group as u8];
    out.extend(name.bytes());
    let body = 2 + dims.len() + data.len() + 1;
    out.extend(p.encode_i16((2 + body) as i16));
    out.push(kind as u8);
    out.push(dims.len() as u8);
    out.extend(dims);
    out.extend(data);
    out.push(0);
    out
}

fn set_offset(entry: &mut [u8], p: Processor, offset: i16) {
    let at = 2 + usize::from(entry[0]);
    entry[at..at + 2].copy_from_slice(&p.encode_i16(offset));
}

fn read_spec(spec: &Spec) -> Result<Recording, ReadError> {
    read(&spec.build(), &ReadOptions::default())
}

fn assert_expected_points(rec: &Recording) {
    assert_eq!(rec.labels(), ["Sub:A", "Sub:B"]);
    assert_eq!(rec.frame_count(), 3);
    assert_eq!(rec.rate(), Hz(100.0));
    assert_eq!(rec.point(Frame(0), 0), Some(Vec3::new(1.0, 2.0, 3.5)));
    assert_eq!(rec.point(Frame(0), 1), Some(Vec3::new(-4.0, 5.5, 600.0)));
    assert_eq!(rec.point(Frame(1), 0), None);
    assert_eq!(rec.point(Frame(1), 1), Some(Vec3::new(7.0, 8.0, 9.0)));
    assert_eq!(rec.point(Frame(2), 1), Some(Vec3::ZERO));
    assert_eq!(rec.missing_per_marker(), vec![1, 0]);
}

#[test]
fn all_processor_types_and_storages_read_the_same_points_past_the_analog_samples() {
    for processor in [Processor::Intel, Processor::Dec, Processor::Mips] {
        for float in [false, true] {
            let rec = read_spec(&Spec::new(processor, float))
                .unwrap_or_else(|e| panic!("{processor:?} {float}: {e}"));
            assert_expected_points(&rec);
            assert_eq!(rec.meta.units, LengthUnit::Mm);
            assert!(rec.meta.warnings.is_empty(), "{:?}", rec.meta.warnings);
        }
    }
}

#[test]
fn motive_terminator_metres_and_first_frame() {
    let mut spec = Spec::new(Processor::Intel, true);
    spec.end = End::ZeroName;
    spec.units = Some("m\0\0\0");
    spec.first_frame = 5;
    let rec = read_spec(&spec).unwrap();
    assert_eq!(rec.meta.units, LengthUnit::M);
    assert_eq!(rec.meta.first_frame, 5);
    assert_eq!(
        rec.point(Frame(0), 0),
        Some(Vec3::new(1000.0, 2000.0, 3500.0))
    );
}

#[test]
fn absent_units_are_millimetres_with_a_warning() {
    let mut spec = Spec::new(Processor::Intel, false);
    spec.units = None;
    let rec = read_spec(&spec).unwrap();
    assert_eq!(rec.meta.units, LengthUnit::Mm);
    assert!(
        rec.meta
            .warnings
            .iter()
            .any(|w| w.contains("no POINT:UNITS")),
        "{:?}",
        rec.meta.warnings
    );
}

#[test]
fn exact_zeros_are_missing_only_by_option() {
    let bytes = Spec::new(Processor::Intel, false).build();
    let rec = read(
        &bytes,
        &ReadOptions {
            zeros_missing: true,
        },
    )
    .unwrap();
    assert_eq!(rec.point(Frame(2), 1), None);
    assert_eq!(rec.missing_per_marker(), vec![1, 1]);
}

#[test]
fn duplicate_labels_are_made_unique_with_a_warning() {
    let mut spec = Spec::new(Processor::Intel, false);
    spec.labels = vec!["LASI".into(), "LASI".into()];
    let rec = read_spec(&spec).unwrap();
    assert_eq!(rec.labels(), ["LASI", "LASI#2"]);
    assert!(
        rec.meta
            .warnings
            .iter()
            .any(|w| w.contains("duplicate label 'LASI'"))
    );
}

#[test]
fn more_than_65535_frames_come_from_the_trial_parameters() {
    let mut spec = Spec::new(Processor::Intel, false);
    spec.labels = vec!["A".into()];
    spec.analog_channels = 0;
    spec.frames = (0..70_000)
        .map(|f| vec![Some([(f % 1000) as f32, 0.0, 1.0])])
        .collect();
    spec.header_last_frame = Some(65535);
    spec.trial_fields = Some((1, 70_000));
    let rec = read_spec(&spec).unwrap();
    assert_eq!(rec.frame_count(), 70_000);
    assert_eq!(
        rec.point(Frame(69_999), 0),
        Some(Vec3::new(999.0, 0.0, 1.0))
    );
}

#[test]
fn more_than_65535_frames_come_from_a_float_point_frames() {
    let mut spec = Spec::new(Processor::Intel, true);
    spec.labels = vec!["A".into()];
    spec.analog_channels = 0;
    spec.frames = (0..66_000)
        .map(|f| vec![Some([f as f32, 0.0, 1.0])])
        .collect();
    spec.header_last_frame = Some(65535);
    spec.frames_as_float = true;
    let rec = read_spec(&spec).unwrap();
    assert_eq!(rec.frame_count(), 66_000);
    assert_eq!(
        rec.point(Frame(65_999), 0),
        Some(Vec3::new(65_999.0, 0.0, 1.0))
    );
}

#[test]
fn over_255_points_take_their_labels_from_labels2_and_labels3() {
    let mut spec = Spec::new(Processor::Mips, false);
    spec.labels = (0..600).map(|i| format!("M{i:03}")).collect();
    spec.frames = vec![(0..600).map(|i| Some([i as f32, 1.0, 2.0])).collect(); 2];
    let rec = read_spec(&spec).unwrap();
    assert_eq!(rec.marker_count(), 600);
    assert_eq!(rec.labels()[254], "M254");
    assert_eq!(rec.labels()[255], "M255");
    assert_eq!(rec.labels()[599], "M599");
    assert_eq!(rec.point(Frame(1), 599), Some(Vec3::new(599.0, 1.0, 2.0)));
}

#[test]
fn fewer_labels_than_points_name_the_rest_with_a_warning() {
    let spec = Spec::new(Processor::Intel, false);
    let mut bytes = spec.build();
    // Shrink POINT:LABELS to one label by editing its second dimension (8 x 2 -> 8 x 1).
    let at = bytes.windows(6).position(|w| w == b"LABELS").unwrap() + 6 + 2 + 2;
    assert_eq!(&bytes[at..at + 2], &[8, 2]);
    bytes[at + 1] = 1;
    let rec = read(&bytes, &ReadOptions::default()).unwrap();
    assert_eq!(rec.labels(), ["Sub:A", "M2"]);
    assert!(
        rec.meta
            .warnings
            .iter()
            .any(|w| w.contains("2 points but only 1 labels")),
        "{:?}",
        rec.meta.warnings
    );
}

#[test]
fn a_header_promising_more_frames_than_the_file_holds_is_truncated() {
    let mut spec = Spec::new(Processor::Intel, false);
    spec.header_last_frame = Some(10);
    let err = read_spec(&spec).unwrap_err().to_string();
    assert!(
        err.starts_with(
            "truncated: the header promises 10 frames of 2 points and 6 analog samples"
        ),
        "{err}"
    );
    assert!(err.contains("holds only 3 whole frames"), "{err}");
}

#[test]
fn a_cut_data_block_is_truncated() {
    let bytes = Spec::new(Processor::Mips, true).build();
    let err = read(&bytes[..bytes.len() - 10], &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("truncated:"), "{err}");
    assert!(err.contains("holds only 2 whole frames"), "{err}");
}

#[test]
fn billions_of_frames_are_an_error_without_allocating() {
    let mut spec = Spec::new(Processor::Intel, false);
    spec.header_last_frame = Some(65535);
    spec.trial_fields = Some((1, 4_000_000_000));
    let err = read_spec(&spec).unwrap_err().to_string();
    assert!(
        err.starts_with("truncated: the header promises 4000000000 frames"),
        "{err}"
    );
}

#[test]
fn a_parameter_pointing_past_the_end_is_an_error() {
    let spec = Spec::new(Processor::Intel, false);
    let mut bytes = spec.build();
    // The first group's offset (bytes 512+4 .. : len, id, "POINT", offset).
    let at = 512 + 4 + 2 + 5;
    bytes[at..at + 2].copy_from_slice(&30000i16.to_le_bytes());
    let err = read(&bytes, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("truncated: parameter 'POINT' points to byte"),
        "{err}"
    );
}

#[test]
fn a_parameter_section_past_the_end_is_an_error() {
    let mut bytes = Spec::new(Processor::Intel, false).build();
    bytes[0] = 200;
    let err = read(&bytes, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("truncated: the parameter section (block 200)"),
        "{err}"
    );
    let err = read(&bytes[..100], &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("truncated:"), "{err}");
}

#[test]
fn an_unknown_processor_is_an_error() {
    let mut bytes = Spec::new(Processor::Intel, false).build();
    bytes[512 + 3] = 90;
    let err = read(&bytes, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown processor type 90"), "{err}");
}

#[test]
fn garbage_never_panics() {
    let good = Spec::new(Processor::Dec, false).build();
    // Flip bytes all over the header and parameter section; any result but a panic is fine.
    for at in (0..good.len().min(1536)).step_by(7) {
        for v in [0u8, 0x7f, 0x80, 0xff] {
            let mut bad = good.clone();
            bad[at] = v;
            let _ = read(&bad, &ReadOptions::default());
        }
    }
    for len in 0..good.len() {
        let _ = read(&good[..len], &ReadOptions::default());
    }
}
