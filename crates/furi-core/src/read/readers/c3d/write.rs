//! Writes a recording as C3D: Intel processor type (little-endian IEEE), float storage, millimetres;
//! a missing sample has residual -1. Past 65,535 frames the header's last frame is
//! 65,535 and the count is in TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD and a
//! float POINT:FRAMES, as Vicon Nexus writes it.

use crate::recording::Recording;

const POINT: i8 = 1;
const ANALOG: i8 = 2;
const TRIAL: i8 = 3;
const MANUFACTURER: i8 = 4;

/// Most labels one LABELS parameter holds (a dimension is one byte).
const LABELS_PER_PARAMETER: usize = 255;

/// Writes `recording` as C3D; an error when it has more markers than C3D can count.
pub fn write(recording: &Recording, out: &mut impl std::io::Write) -> std::io::Result<()> {
    let points = recording.marker_count();
    if points > i16::MAX as usize {
        return Err(std::io::Error::other(format!(
            "{points} markers: a C3D file holds at most {}",
            i16::MAX
        )));
    }
    let frames = recording.frame_count();
    let rate = recording.rate().0 as f32;
    let mut entries: Vec<Vec<u8>> = vec![
        group(POINT, "POINT"),
        group(ANALOG, "ANALOG"),
        group(TRIAL, "TRIAL"),
        group(MANUFACTURER, "MANUFACTURER"),
        param(POINT, "USED", 2, &[], &le_i16(points as i16)),
        param(POINT, "SCALE", 4, &[], &le_f32(-1.0)),
        param(POINT, "RATE", 4, &[], &le_f32(rate)),
        param(POINT, "UNITS", -1, &[2], b"mm"),
        param(ANALOG, "USED", 2, &[], &le_i16(0)),
        param(ANALOG, "RATE", 4, &[], &le_f32(rate)),
        param(MANUFACTURER, "COMPANY", -1, &[4], b"furi"),
        param(
            MANUFACTURER,
            "VERSION",
            -1,
            &[env!("CARGO_PKG_VERSION").len() as u8],
            env!("CARGO_PKG_VERSION").as_bytes(),
        ),
    ];
    if frames <= i16::MAX as usize {
        entries.push(param(POINT, "FRAMES", 2, &[], &le_i16(frames as i16)));
    } else {
        entries.push(param(POINT, "FRAMES", 4, &[], &le_f32(frames as f32)));
    }
    if frames > usize::from(u16::MAX) {
        let words = |v: u32| [le_i16(v as u16 as i16), le_i16((v >> 16) as u16 as i16)].concat();
        let last = u32::try_from(frames).unwrap_or(u32::MAX);
        entries.push(param(TRIAL, "ACTUAL_START_FIELD", 2, &[2], &words(1)));
        entries.push(param(TRIAL, "ACTUAL_END_FIELD", 2, &[2], &words(last)));
    }
    let width = recording
        .labels()
        .iter()
        .map(|l| l.len())
        .max()
        .unwrap_or(1)
        .clamp(1, 255);
    for (i, chunk) in recording.labels().chunks(LABELS_PER_PARAMETER).enumerate() {
        let mut bytes = Vec::with_capacity(width * chunk.len());
        for label in chunk {
            let mut cell = label.as_bytes()[..label.len().min(width)].to_vec();
            cell.resize(width, b' ');
            bytes.extend(cell);
        }
        let name = if i == 0 {
            "LABELS".to_string()
        } else {
            format!("LABELS{}", i + 1)
        };
        entries.push(param(
            POINT,
            &name,
            -1,
            &[width as u8, chunk.len() as u8],
            &bytes,
        ));
    }
    let mut params = vec![0u8, 0x50, 0, 84];
    let count = entries.len();
    for (i, mut entry) in entries.into_iter().enumerate() {
        if i + 1 == count {
            // The last parameter's offset 0 ends the list.
            let at = 2 + usize::from(entry[0]);
            entry[at..at + 2].copy_from_slice(&[0, 0]);
        }
        params.extend(entry);
    }
    let param_blocks = params.len().div_ceil(512);
    params[2] = u8::try_from(param_blocks)
        .map_err(|_| std::io::Error::other("too many labels for a C3D parameter section"))?;
    params.resize(param_blocks * 512, 0);

    let mut header = vec![0u8; 512];
    header[0] = 2;
    header[1] = 0x50;
    let mut put16 =
        |word: usize, v: u16| header[2 * word - 2..2 * word].copy_from_slice(&le_i16(v as i16));
    put16(2, points as u16);
    put16(3, 0);
    put16(4, 1);
    put16(5, frames.min(usize::from(u16::MAX)) as u16);
    put16(9, (2 + param_blocks) as u16);
    put16(10, 1);
    header[12..16].copy_from_slice(&le_f32(-1.0));
    header[20..24].copy_from_slice(&le_f32(rate));
    out.write_all(&header)?;
    out.write_all(&params)?;

    let mut frame_bytes = Vec::with_capacity(points * 16);
    for f in 0..frames {
        frame_bytes.clear();
        for sample in recording.frame_points(crate::units::Frame(f)) {
            let (xyz, residual) = if sample.is_finite() {
                ([sample.x, sample.y, sample.z], 0.0)
            } else {
                ([0.0; 3], -1.0)
            };
            for v in xyz.into_iter().chain([residual]) {
                frame_bytes.extend(le_f32(v));
            }
        }
        out.write_all(&frame_bytes)?;
    }
    // The data ends on a whole block, as readers that read by blocks expect.
    let data_bytes = frames * points * 16;
    out.write_all(&vec![0u8; data_bytes.next_multiple_of(512) - data_bytes])?;
    Ok(())
}

fn le_i16(v: i16) -> [u8; 2] {
    v.to_le_bytes()
}

fn le_f32(v: f32) -> [u8; 4] {
    v.to_le_bytes()
}

fn group(id: i8, name: &str) -> Vec<u8> {
    let mut out = vec![name.len() as u8, (-id) as u8];
    out.extend(name.bytes());
    // Offset to the next entry: itself (2 bytes) and the empty description's length.
    out.extend(3i16.to_le_bytes());
    out.push(0);
    out
}

fn param(group: i8, name: &str, kind: i8, dims: &[u8], data: &[u8]) -> Vec<u8> {
    let mut out = vec![name.len() as u8, group as u8];
    out.extend(name.bytes());
    let body = 2 + dims.len() + data.len() + 1;
    out.extend(((2 + body) as i16).to_le_bytes());
    out.push(kind as u8);
    out.push(dims.len() as u8);
    out.extend(dims);
    out.extend(data);
    out.push(0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read::readers::ReadOptions;
    use crate::read::readers::c3d::read;
    use crate::recording::{Format, SourceMeta};
    use crate::units::Hz;
    use glam::Vec3;

    fn recording(frames: usize, markers: usize) -> Recording {
        let labels = (0..markers).map(|m| format!("M{m}")).collect();
        let positions = (0..frames * markers)
            .map(|i| {
                if i % 7 == 3 {
                    Vec3::NAN
                } else {
                    Vec3::new(i as f32, -0.5 * i as f32, 1e3 + i as f32 / 8.0)
                }
            })
            .collect();
        Recording::new(
            Hz(120.0),
            labels,
            positions,
            SourceMeta::new(Format::NativeCsv),
        )
        .unwrap()
    }

    #[test]
    fn the_c3d_reader_reads_back_every_sample_label_and_the_rate() {
        for (frames, markers) in [(3, 2), (70_000, 1), (2, 300)] {
            let rec = recording(frames, markers);
            let mut bytes = Vec::new();
            write(&rec, &mut bytes).unwrap();
            let back = read(&bytes, &ReadOptions::default()).unwrap();
            assert_eq!(back.labels(), rec.labels());
            assert_eq!(back.rate(), rec.rate());
            assert_eq!(back.frame_count(), frames);
            assert_eq!(back.meta.first_frame, 1);
            for (a, b) in back.positions().iter().zip(rec.positions()) {
                assert!(a.is_nan() && b.is_nan() || a == b, "{a} {b}");
            }
            assert!(back.meta.warnings.is_empty(), "{:?}", back.meta.warnings);
        }
    }
}
