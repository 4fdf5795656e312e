//! Bad inputs: C3D.

use super::*;

/// A small Intel float C3D file: one parameter block, data from block 3.
pub(super) struct C3d {
    pub(super) labels: Vec<&'static str>,
    pub(super) frames: usize,
    pub(super) rate: f32,
    pub(super) header_last_frame: Option<u16>,
    pub(super) frames_param: Option<f32>,
    pub(super) last_param_offset: Option<i16>,
}

impl C3d {
    pub(super) fn new() -> C3d {
        C3d {
            labels: vec!["A", "B", "C"],
            frames: 4,
            rate: 100.0,
            header_last_frame: None,
            frames_param: None,
            last_param_offset: None,
        }
    }

    fn entry(name: &str, id: i8, body: &[u8], next: Option<i16>) -> Vec<u8> {
        let mut e = vec![name.len() as u8, id as u8];
        e.extend(name.bytes());
        // The offset counts from its own first byte: itself, the body, the description length.
        let next = next.unwrap_or((2 + body.len() + 1) as i16);
        e.extend(next.to_le_bytes());
        e.extend(body);
        e.push(0);
        e
    }

    fn param(kind: i8, dims: &[u8], data: &[u8]) -> Vec<u8> {
        let mut body = vec![kind as u8, dims.len() as u8];
        body.extend(dims);
        body.extend(data);
        body
    }

    pub(super) fn build(&self) -> Vec<u8> {
        let points = self.labels.len();
        let mut header = vec![0u8; 512];
        header[0] = 2;
        header[1] = 0x50;
        let mut word =
            |n: usize, v: u16| header[2 * n - 2..2 * n].copy_from_slice(&v.to_le_bytes());
        word(2, points as u16);
        word(3, 0);
        word(4, 1);
        word(5, self.header_last_frame.unwrap_or(self.frames as u16));
        word(9, 3);
        header[12..16].copy_from_slice(&(-1.0f32).to_le_bytes());
        header[20..24].copy_from_slice(&self.rate.to_le_bytes());
        let mut labels = Vec::new();
        for l in &self.labels {
            labels.extend(format!("{l:<4}").bytes());
        }
        let frames_param = match self.frames_param {
            Some(f) => C3d::param(4, &[], &f.to_le_bytes()),
            None => C3d::param(2, &[], &(self.frames as u16).to_le_bytes()),
        };
        let entries = [
            C3d::entry("POINT", -1, &[], None),
            C3d::entry(
                "USED",
                1,
                &C3d::param(2, &[], &(points as u16).to_le_bytes()),
                None,
            ),
            C3d::entry(
                "SCALE",
                1,
                &C3d::param(4, &[], &(-1.0f32).to_le_bytes()),
                None,
            ),
            C3d::entry(
                "RATE",
                1,
                &C3d::param(4, &[], &self.rate.to_le_bytes()),
                None,
            ),
            C3d::entry("FRAMES", 1, &frames_param, None),
            C3d::entry(
                "DATA_START",
                1,
                &C3d::param(2, &[], &3u16.to_le_bytes()),
                None,
            ),
            C3d::entry(
                "LABELS",
                1,
                &C3d::param(-1, &[4, points as u8], &labels),
                None,
            ),
            C3d::entry(
                "UNITS",
                1,
                &C3d::param(-1, &[2], b"mm"),
                Some(self.last_param_offset.unwrap_or(0)),
            ),
        ];
        let mut params = vec![1u8, 0x50, 1, 84];
        for e in entries {
            params.extend(e);
        }
        assert!(params.len() <= 512);
        params.resize(512, 0);
        let mut out = header;
        out.extend(params);
        for f in 0..self.frames {
            for m in 0..points {
                for v in [f as f32, m as f32 * 100.0, 1000.0, 0.0] {
                    out.extend(v.to_le_bytes());
                }
            }
        }
        out
    }
}

#[test]
fn the_hand_made_c3d_reads() {
    let rec = readers::read_bytes(&C3d::new().build(), Some("c3d".into())).unwrap();
    assert_eq!(rec.labels(), ["A", "B", "C"]);
    assert_eq!(rec.frame_count(), 4);
    assert_eq!(rec.rate().0, 100.0);
}

#[test]
fn c3d_truncated_in_the_middle_of_a_data_block() {
    let dir = TempDir::new().unwrap();
    let bytes = std::fs::read(real("c3dorg_sample01_Eb015pi.c3d")).unwrap();
    let path = write(&dir, "take.c3d", &bytes[..100_000 + 77]);
    fails(
        &info(&path),
        "take.c3d",
        "truncated: the header promises 450 frames of 26 points and 64 analog samples (336 bytes each) from byte 5120, but the 100077-byte file holds only 282 whole frames",
    );
}

#[test]
fn c3d_claiming_billions_of_frames() {
    let dir = TempDir::new().unwrap();
    let c3d = C3d {
        header_last_frame: Some(u16::MAX),
        frames_param: Some(4.0e9),
        ..C3d::new()
    };
    let path = write(&dir, "take.c3d", c3d.build());
    fails(
        &info(&path),
        "take.c3d",
        "truncated: the header promises 4000000000 frames of 3 points",
    );
}

#[test]
fn c3d_whose_parameter_section_is_past_the_end() {
    let dir = TempDir::new().unwrap();
    let mut bytes = C3d::new().build();
    bytes[0] = 200;
    let path = write(&dir, "take.c3d", &bytes);
    fails(
        &info(&path),
        "take.c3d",
        "the parameter section (block 200) (byte 101888, 4 bytes) is past the end of the file (1216 bytes)",
    );
}

#[test]
fn c3d_whose_parameter_points_past_the_end() {
    let dir = TempDir::new().unwrap();
    let c3d = C3d {
        last_param_offset: Some(30_000),
        ..C3d::new()
    };
    let path = write(&dir, "take.c3d", c3d.build());
    fails(&info(&path), "take.c3d", "parameter 'UNITS' points to byte");
}

#[test]
fn c3d_cut_inside_its_parameter_section() {
    let dir = TempDir::new().unwrap();
    let bytes = C3d::new().build();
    let path = write(&dir, "take.c3d", &bytes[..512 + 100]);
    fails(
        &info(&path),
        "take.c3d",
        "is past the end of the file (612 bytes)",
    );
}

#[test]
fn c3d_with_an_unknown_processor() {
    let dir = TempDir::new().unwrap();
    let mut bytes = C3d::new().build();
    bytes[512 + 3] = 99;
    let path = write(&dir, "take.c3d", &bytes);
    fails(&info(&path), "take.c3d", "unknown processor type 99");
}

#[test]
fn c3d_with_rate_zero() {
    let dir = TempDir::new().unwrap();
    let c3d = C3d {
        rate: 0.0,
        ..C3d::new()
    };
    let path = write(&dir, "take.c3d", c3d.build());
    fails(
        &info(&path),
        "take.c3d",
        "frame rate 0 is not a positive number",
    );
}

#[test]
fn c3d_parameter_names_of_garbage_stay_on_one_line() {
    // A real file whose first offset points into the middle of the section: the
    // "names" read there are any bytes, newlines included.
    let dir = TempDir::new().unwrap();
    let mut bytes = std::fs::read(real("c3dorg_sample01_Eb015pi.c3d")).unwrap();
    let first = 512 + 4;
    let name_len = usize::from(bytes[first] & 0x7f);
    let offset_at = first + 2 + name_len;
    bytes[offset_at..offset_at + 2].copy_from_slice(&0x7fffi16.to_le_bytes());
    let path = write(&dir, "take.c3d", &bytes);
    let out = info(&path);
    fails(&out, "take.c3d", "parameter '");
}
