//! C3D, read by hand: the 512-byte header, the parameter section and the 3D point
//! data, for the three processor types and both integer and float storage. Analog
//! samples interleaved with the points are stepped over, never read as points.
//!
//! The header decides the layout (as ezc3d and most readers do: some writers leave
//! stale POINT:DATA_START or POINT:FRAMES parameters), except where it cannot hold
//! the value: more than 65,535 frames come from TRIAL:ACTUAL_*_FIELD or a float
//! POINT:FRAMES, as Vicon Nexus writes them. Nothing is allocated before the file
//! is known to hold the data the header promises.

mod params;
mod processor;
pub mod write;

use super::{ReadOptions, unique_labels};
use crate::error::ReadError;
use crate::recording::{Format, LengthUnit, Recording, SourceMeta};
use crate::units::Hz;
use glam::Vec3;
use params::Parameters;
pub use processor::Processor;

/// Whether the bytes start like a C3D file: byte 2 is 0x50 and byte 1 points at a
/// parameter section whose processor byte is valid (or the extension says .c3d, so
/// that a damaged file gets a C3D error rather than "unknown format").
pub(crate) fn looks_like_c3d(bytes: &[u8], c3d_extension: bool) -> bool {
    let (Some(&block), Some(&key)) = (bytes.first(), bytes.get(1)) else {
        return false;
    };
    if key != 0x50 || block < 2 {
        return false;
    }
    let processor_ok = bytes
        .get((usize::from(block) - 1) * 512 + 3)
        .is_some_and(|&p| Processor::from_code(p).is_some());
    // No text file starts with a control byte other than tab/newline.
    processor_ok || c3d_extension || block < 9
}

/// The header words furi uses (1-based word numbers in the comments).
struct Header {
    /// Word 2.
    points: usize,
    /// Word 3: analog samples per 3D frame, all channels together.
    analog_per_frame: usize,
    /// Words 4 and 5.
    first_frame: u16,
    last_frame: u16,
    /// Words 7-8: negative means float storage.
    scale: f32,
    /// Word 9: 1-based block of the data.
    data_start: usize,
    /// Words 11-12.
    rate: f32,
}

impl Header {
    fn parse(bytes: &[u8], p: Processor) -> Result<Header, ReadError> {
        let h = bytes.get(..512).ok_or_else(|| {
            ReadError::Truncated(format!(
                "the 512-byte header ({} bytes in the file)",
                bytes.len()
            ))
        })?;
        let word = |n: usize| p.u16([h[2 * n - 2], h[2 * n - 1]]);
        let float = |n: usize| p.f32([h[2 * n - 2], h[2 * n - 1], h[2 * n], h[2 * n + 1]]);
        Ok(Header {
            points: usize::from(word(2)),
            analog_per_frame: usize::from(word(3)),
            first_frame: word(4),
            last_frame: word(5),
            scale: float(7),
            data_start: usize::from(word(9)),
            rate: float(11),
        })
    }

    fn frames(&self) -> usize {
        if self.last_frame >= self.first_frame {
            usize::from(self.last_frame - self.first_frame) + 1
        } else {
            0
        }
    }
}

/// Where and how the point data lies.
#[derive(Clone, Copy, Debug)]
struct Layout {
    points: usize,
    analog_per_frame: usize,
    float: bool,
    scale: f32,
    data_offset: usize,
    frames: usize,
    first_frame: i64,
}

impl Layout {
    fn frame_bytes(&self) -> Option<usize> {
        let words = self
            .points
            .checked_mul(4)?
            .checked_add(self.analog_per_frame)?;
        words.checked_mul(if self.float { 4 } else { 2 })
    }

    fn fits(&self, file_len: usize) -> bool {
        self.frame_bytes()
            .and_then(|b| b.checked_mul(self.frames))
            .and_then(|b| b.checked_add(self.data_offset))
            .is_some_and(|end| end <= file_len)
    }
}

/// Reads a C3D file.
pub fn read(bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    let block = usize::from(
        *bytes
            .first()
            .ok_or_else(|| ReadError::invalid("the file is empty"))?,
    );
    if bytes.get(1) != Some(&0x50) {
        return Err(ReadError::invalid("not a C3D file (byte 2 is not 0x50)"));
    }
    let params = Parameters::parse(bytes, block)?;
    let header = Header::parse(bytes, params.processor)?;
    let mut meta = SourceMeta::new(Format::C3d);
    meta.warnings.extend(params.warnings.iter().cloned());
    let layout = layout(&header, &params, bytes.len(), &mut meta.warnings)?;
    meta.first_frame = layout.first_frame;
    meta.units = units(&params, &mut meta.warnings);
    meta.producer = producer(&params);
    // Vicon Nexus always writes Z up (its CSV export says so too); other producers
    // let the user choose on export, so the file does not tell.
    if meta
        .producer
        .as_deref()
        .is_some_and(|p| p.starts_with("Vicon"))
    {
        meta.declared_up = Some(crate::recording::UpAxis::Z);
    }
    let rate = match params.first_number("POINT", "RATE") {
        Some(r) if r > 0.0 => r,
        _ => f64::from(header.rate),
    };
    let labels = unique_labels(
        labels(&params, layout.points, &mut meta.warnings),
        &mut meta.warnings,
    );
    let positions = points(
        bytes,
        &layout,
        params.processor,
        meta.units.to_mm(),
        options,
    );
    Recording::new(Hz(rate), labels, positions, meta)
}

fn layout(
    header: &Header,
    params: &Parameters,
    file_len: usize,
    warnings: &mut Vec<String>,
) -> Result<Layout, ReadError> {
    let used = params.first_number("POINT", "USED").map(|v| v as usize);
    let points = match used {
        Some(u) if header.points == 0 && u > 0 => u,
        Some(u) if u != header.points => {
            warnings.push(format!(
                "POINT:USED is {u} but the header has {} points; the header is used",
                header.points
            ));
            header.points
        }
        _ => header.points,
    };
    if points == 0 {
        return Err(ReadError::invalid(
            "the file has no 3D points (header word 2 and POINT:USED are 0)",
        ));
    }
    let scale = if header.scale.is_finite() && header.scale != 0.0 {
        header.scale
    } else {
        params
            .first_number("POINT", "SCALE")
            .map_or(-1.0, |s| s as f32)
    };
    let data_start = match params
        .first_number("POINT", "DATA_START")
        .map(|v| v as usize)
    {
        Some(p) if header.data_start < 2 && p >= 2 => p,
        Some(p) if p != header.data_start => {
            warnings.push(format!(
                "POINT:DATA_START is {p} but the header says block {}; the header is used",
                header.data_start
            ));
            header.data_start
        }
        _ => header.data_start,
    };
    if data_start < 2 {
        return Err(ReadError::invalid(format!(
            "the point data starts at block {data_start}, inside the header"
        )));
    }
    let (frames, first_frame) = frame_count(header, params, warnings);
    let mut layout = Layout {
        points,
        analog_per_frame: header.analog_per_frame,
        float: scale < 0.0,
        scale: scale.abs(),
        // POINT:DATA_START may be any number a damaged file holds.
        data_offset: (data_start - 1).checked_mul(512).ok_or_else(|| {
            ReadError::invalid(format!(
                "the point data starts at block {data_start}, past any file"
            ))
        })?,
        frames,
        first_frame,
    };
    if let Some(analog) = analog_from_parameters(params)
        && analog != layout.analog_per_frame
    {
        let header_fits = layout.fits(file_len);
        let with_params = Layout {
            analog_per_frame: analog,
            ..layout
        };
        if !header_fits && with_params.fits(file_len) {
            warnings.push(format!(
                "the header has {} analog samples per frame, ANALOG:USED and ANALOG:RATE give {analog}, which fits the file; those are used",
                header.analog_per_frame
            ));
            layout = with_params;
        } else {
            warnings.push(format!(
                "the header has {} analog samples per frame but ANALOG:USED and ANALOG:RATE give {analog}; the header is used",
                header.analog_per_frame
            ));
            layout = Layout {
                analog_per_frame: header.analog_per_frame,
                ..with_params
            };
        }
    }
    check_size(&layout, file_len)?;
    Ok(layout)
}

/// Frames and the first frame number, from the header unless it cannot hold them.
fn frame_count(header: &Header, params: &Parameters, warnings: &mut Vec<String>) -> (usize, i64) {
    let header_frames = header.frames();
    let field = |name: &str| {
        params
            .numbers("TRIAL", name)
            .and_then(|w| match w.as_slice() {
                // Two 16-bit words; anything bigger is a damaged file, not a frame count.
                [low, high, ..] => (*low as u64).checked_add((*high as u64).checked_mul(1 << 16)?),
                [low] => Some(*low as u64),
                [] => None,
            })
    };
    let trial = match (field("ACTUAL_START_FIELD"), field("ACTUAL_END_FIELD")) {
        (Some(start), Some(end)) if end >= start => {
            Some((usize::try_from(end - start + 1).ok(), start))
        }
        _ => None,
    };
    let point_frames = params
        .first_number("POINT", "FRAMES")
        .filter(|v| *v >= 0.0)
        .map(|v| v.round() as usize);
    let header_full = header.last_frame == u16::MAX || header_frames == 0;
    if let Some((Some(n), start)) = trial
        && n > header_frames
        && (header_full || n > usize::from(u16::MAX))
    {
        return (n, start as i64);
    }
    if let Some(n) = point_frames
        && n > header_frames
        && (header_full || n > usize::from(u16::MAX))
    {
        return (n, i64::from(header.first_frame));
    }
    if let Some(n) = point_frames
        && n != header_frames
    {
        warnings.push(format!(
            "POINT:FRAMES is {n} but the header has {header_frames} frames; the header is used"
        ));
    }
    (header_frames, i64::from(header.first_frame))
}

/// Analog samples per 3D frame from ANALOG:USED and the rate ratio, where both are there.
fn analog_from_parameters(params: &Parameters) -> Option<usize> {
    let used = params.first_number("ANALOG", "USED")?;
    if used == 0.0 {
        return Some(0);
    }
    let ratio = params.first_number("ANALOG", "RATE")? / params.first_number("POINT", "RATE")?;
    (ratio.is_finite() && ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-3)
        .then(|| (used as usize).checked_mul(ratio.round() as usize))
        .flatten()
}

fn check_size(layout: &Layout, file_len: usize) -> Result<(), ReadError> {
    if layout.fits(file_len) {
        return Ok(());
    }
    let frame_bytes = layout.frame_bytes().unwrap_or(usize::MAX);
    let complete = file_len
        .saturating_sub(layout.data_offset)
        .checked_div(frame_bytes)
        .unwrap_or(0);
    Err(ReadError::Truncated(format!(
        "the header promises {} frames of {} points and {} analog samples ({frame_bytes} bytes each) from byte {}, \
         but the {file_len}-byte file holds only {complete} whole frames",
        layout.frames, layout.points, layout.analog_per_frame, layout.data_offset
    )))
}

fn units(params: &Parameters, warnings: &mut Vec<String>) -> LengthUnit {
    match params.text("POINT", "UNITS") {
        Some(text) => LengthUnit::parse(&text).unwrap_or_else(|| {
            warnings.push(format!(
                "unknown POINT:UNITS '{text}', taken as millimetres"
            ));
            LengthUnit::Mm
        }),
        None => {
            warnings.push("no POINT:UNITS, taken as millimetres".into());
            LengthUnit::Mm
        }
    }
}

/// "Company Software Version" from the MANUFACTURER group, without repeating words.
fn producer(params: &Parameters) -> Option<String> {
    let company = params.text("MANUFACTURER", "COMPANY");
    let software = params.text("MANUFACTURER", "SOFTWARE");
    let version = params.text("MANUFACTURER", "VERSION_LABEL").or_else(|| {
        params
            .numbers("MANUFACTURER", "VERSION")
            .filter(|v| !v.is_empty())
            .map(|v| {
                v.iter()
                    .map(|n| n.to_string())
                    .collect::<Vec<_>>()
                    .join(".")
            })
    });
    let mut parts: Vec<String> = Vec::new();
    match (company, software) {
        (Some(c), Some(s)) if s.contains(&c) => parts.push(s),
        (c, s) => parts.extend(c.into_iter().chain(s)),
    }
    parts.extend(version);
    (!parts.is_empty()).then(|| parts.join(" "))
}

/// POINT:LABELS, then LABELS2, LABELS3... (over 255 points), as stored.
fn labels(params: &Parameters, points: usize, warnings: &mut Vec<String>) -> Vec<String> {
    let mut labels: Vec<String> = Vec::new();
    for n in 1.. {
        let name = if n == 1 {
            "LABELS".to_string()
        } else {
            format!("LABELS{n}")
        };
        match params.strings("POINT", &name) {
            Some(list) => labels.extend(list),
            None => break,
        }
        if labels.len() >= points {
            break;
        }
    }
    if labels.len() < points {
        warnings.push(format!(
            "{} points but only {} labels; the others are named after their position",
            points,
            labels.len()
        ));
    }
    labels.resize(points, String::new());
    labels
}

/// The point samples, frame-major, in millimetres, NaN where missing. The caller
/// has checked that the file holds them all.
fn points(
    bytes: &[u8],
    layout: &Layout,
    p: Processor,
    to_mm: f32,
    options: &ReadOptions,
) -> Vec<Vec3> {
    let frame_bytes = layout.frame_bytes().unwrap_or(0);
    let mut out = Vec::with_capacity(layout.frames * layout.points);
    for f in 0..layout.frames {
        let start = layout.data_offset + f * frame_bytes;
        for m in 0..layout.points {
            out.push(sample(
                bytes,
                start,
                m,
                layout,
                p,
                to_mm,
                options.zeros_missing,
            ));
        }
    }
    out
}

fn sample(
    bytes: &[u8],
    frame_start: usize,
    marker: usize,
    layout: &Layout,
    p: Processor,
    to_mm: f32,
    zeros_missing: bool,
) -> Vec3 {
    let (xyz, residual) = if layout.float {
        let at = frame_start + marker * 16;
        let v = |k: usize| {
            bytes
                .get(at + 4 * k..at + 4 * k + 4)
                .map_or(f32::NAN, |b| p.f32([b[0], b[1], b[2], b[3]]))
        };
        (Vec3::new(v(0), v(1), v(2)), v(3))
    } else {
        let at = frame_start + marker * 8;
        let v = |k: usize| {
            bytes
                .get(at + 2 * k..at + 2 * k + 2)
                .map_or(f32::NAN, |b| f32::from(p.i16([b[0], b[1]])))
        };
        (Vec3::new(v(0), v(1), v(2)) * layout.scale, v(3))
    };
    // A negative residual word marks an invalid sample (so does a NaN one, never written).
    if residual.is_nan()
        || residual < 0.0
        || !xyz.is_finite()
        || (zeros_missing && xyz == Vec3::ZERO)
    {
        Vec3::NAN
    } else {
        xyz * to_mm
    }
}

#[cfg(test)]
mod tests;
