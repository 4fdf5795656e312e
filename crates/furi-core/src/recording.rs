//! The recording model: marker trajectories sampled at a fixed rate.
//!
//! Positions are millimetres in the capture system's coordinates as the file stores
//! them ("file coordinates"); [`UpAxis`] says which of its axes points up, and
//! [`Recording::to_y_up`] turns them into the method's device frame (x, z on the
//! floor, y up, right-handed).

use crate::error::ReadError;
use crate::units::{Frame, Frames, Hz, Seconds};
use glam::{Mat3, Vec3};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The file formats furi reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    NativeCsv,
    Trc,
    C3d,
    MotiveCsv,
    ViconCsv,
    QualisysTsv,
    Bvh,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Format::NativeCsv => "native-csv",
            Format::Trc => "trc",
            Format::C3d => "c3d",
            Format::MotiveCsv => "motive-csv",
            Format::ViconCsv => "vicon-csv",
            Format::QualisysTsv => "qualisys-tsv",
            Format::Bvh => "bvh",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A coordinate axis of the capture system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    X,
    Y,
    Z,
}

/// Which axis of the file's coordinates points up, with its sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct UpAxis {
    pub axis: Axis,
    pub positive: bool,
}

impl UpAxis {
    pub const Y: UpAxis = UpAxis {
        axis: Axis::Y,
        positive: true,
    };
    pub const Z: UpAxis = UpAxis {
        axis: Axis::Z,
        positive: true,
    };
    pub const X: UpAxis = UpAxis {
        axis: Axis::X,
        positive: true,
    };

    /// The proper rotation (determinant +1) that takes file coordinates to the
    /// method's device frame, where y is up. A cyclic permutation of the axes keeps a
    /// right-handed frame right-handed; a downward axis is turned over about a
    /// horizontal axis.
    pub fn to_y_up(self) -> Mat3 {
        let permute = match self.axis {
            // (x, y, z) -> (x, y, z)
            Axis::Y => Mat3::IDENTITY,
            // z up: new x = old y, new y = old z, new z = old x
            Axis::Z => Mat3::from_cols(Vec3::Z, Vec3::X, Vec3::Y),
            // x up: new x = old z, new y = old x, new z = old y
            Axis::X => Mat3::from_cols(Vec3::Y, Vec3::Z, Vec3::X),
        };
        if self.positive {
            permute
        } else {
            Mat3::from_diagonal(Vec3::new(1.0, -1.0, -1.0)) * permute
        }
    }

    pub fn name(self) -> String {
        let sign = if self.positive { "+" } else { "-" };
        let axis = match self.axis {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        };
        format!("{sign}{axis}")
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for UpAxis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let lower = s.trim().to_ascii_lowercase();
        let (positive, rest) = match lower.strip_prefix('-') {
            Some(rest) => (false, rest),
            None => (true, lower.strip_prefix('+').unwrap_or(&lower)),
        };
        let axis = match rest {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => {
                return Err(format!(
                    "unknown vertical axis '{s}' (use x, y, z, -x, -y or -z)"
                ));
            }
        };
        Ok(UpAxis { axis, positive })
    }
}

impl Serialize for UpAxis {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.name())
    }
}

impl<'de> Deserialize<'de> for UpAxis {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// Length units a file may store positions in. Recordings always hold millimetres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    Mm,
    Cm,
    M,
}

impl LengthUnit {
    pub fn to_mm(self) -> f32 {
        match self {
            LengthUnit::Mm => 1.0,
            LengthUnit::Cm => 10.0,
            LengthUnit::M => 1000.0,
        }
    }

    /// Parses the unit names that real files use ("mm", "Millimeters", "m", ...).
    pub fn parse(text: &str) -> Option<LengthUnit> {
        match text.trim().trim_matches('"').to_ascii_lowercase().as_str() {
            "mm" | "millimeters" | "millimetres" | "millimeter" | "millimetre" => {
                Some(LengthUnit::Mm)
            }
            "cm" | "centimeters" | "centimetres" | "centimeter" | "centimetre" => {
                Some(LengthUnit::Cm)
            }
            "m" | "meters" | "metres" | "meter" | "metre" => Some(LengthUnit::M),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Mm => "mm",
            LengthUnit::Cm => "cm",
            LengthUnit::M => "m",
        }
    }
}

/// What the reader learnt about the file besides the trajectories.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceMeta {
    pub format: Format,
    /// The software that wrote the file, where the file says.
    pub producer: Option<String>,
    /// The unit the file stored positions in (they are converted to mm on reading).
    pub units: LengthUnit,
    /// The file's own number of its first stored frame.
    pub first_frame: i64,
    /// Things that were odd but did not stop the reading.
    pub warnings: Vec<String>,
    /// The vertical axis the format or the file itself declares (Motive CSV: y,
    /// Vicon CSV: z); `None` where it says nothing.
    #[serde(default)]
    pub declared_up: Option<UpAxis>,
    /// What the file's header says besides the trajectories (QTM's cameras and time
    /// stamp, a BVH skeleton's joints and naming), as `furi info` shows it.
    #[serde(default)]
    pub facts: Vec<(String, String)>,
}

impl SourceMeta {
    pub fn new(format: Format) -> Self {
        SourceMeta {
            format,
            producer: None,
            units: LengthUnit::Mm,
            first_frame: 1,
            warnings: Vec::new(),
            declared_up: None,
            facts: Vec::new(),
        }
    }
}

/// The highest frame rate a recording may have.
pub const MAX_RATE_HZ: f64 = 100_000.0;

/// No capture volume is this large (millimetres from the origin, on any axis): a
/// coordinate beyond it is a damaged value, not a position.
pub const MAX_COORDINATE_MM: f32 = 100_000.0;

/// Samples found beyond any capture volume and made missing, for the warning.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Beyond {
    samples: usize,
    largest: f32,
}

impl Beyond {
    /// Both tallies as one.
    pub(crate) fn then(self, other: Beyond) -> Beyond {
        Beyond {
            samples: self.samples + other.samples,
            largest: self.largest.max(other.largest),
        }
    }

    fn warn(self, warnings: &mut Vec<String>) {
        if self.samples == 0 {
            return;
        }
        let size = if self.largest.is_finite() {
            format!("up to {:.3e} mm", f64::from(self.largest))
        } else {
            "too large for a number".to_string()
        };
        warnings.push(format!(
            "{} sample{} beyond any capture volume (more than 100 m from the origin, {size}) read as missing",
            self.samples,
            if self.samples == 1 { "" } else { "s" }
        ));
    }
}

/// Makes every sample of `samples` missing (all three coordinates NaN) that has a
/// NaN coordinate or one beyond any capture volume (|x| > 100 m on an axis, or a
/// value too large for the file's numbers), and counts the latter into `beyond`.
#[inline]
pub(crate) fn keep_within_volume(samples: &mut [Vec3], beyond: &mut Beyond) {
    for p in samples {
        let reach = p.abs();
        let nan = p.x.is_nan() | p.y.is_nan() | p.z.is_nan();
        let far = (reach.x > MAX_COORDINATE_MM)
            | (reach.y > MAX_COORDINATE_MM)
            | (reach.z > MAX_COORDINATE_MM);
        if nan | far {
            if !nan {
                beyond.samples += 1;
                beyond.largest = beyond.largest.max(reach.max_element());
            }
            *p = Vec3::NAN;
        }
    }
}

/// Whether any coordinate of `samples` is beyond any capture volume (NaN is not):
/// without a branch on the data, so that it is vector code.
#[inline]
pub(crate) fn any_beyond_volume(samples: &[Vec3]) -> bool {
    let coordinates: &[f32] = bytemuck::cast_slice(samples);
    coordinates
        .iter()
        .fold(false, |far, v| far | (v.abs() > MAX_COORDINATE_MM))
}

/// Positions that [`keep_within_volume`] has made usable, with what it found.
pub(crate) struct WithinVolume {
    positions: Vec<Vec3>,
    beyond: Beyond,
}

impl WithinVolume {
    /// Checks every sample.
    pub(crate) fn check(mut positions: Vec<Vec3>) -> WithinVolume {
        let mut beyond = Beyond::default();
        keep_within_volume(&mut positions, &mut beyond);
        WithinVolume { positions, beyond }
    }

    /// Positions whose every sample a reader has already passed through
    /// [`keep_within_volume`] (row by row, while the row was in cache), with its
    /// tally.
    pub(crate) fn checked(positions: Vec<Vec3>, beyond: Beyond) -> WithinVolume {
        WithinVolume { positions, beyond }
    }

    /// Gives back the reserved room the samples did not fill (a remap, not a copy).
    pub(crate) fn shrink_to_fit(&mut self) {
        self.positions.shrink_to_fit();
    }
}

/// Marker trajectories: `frames` samples of `labels.len()` markers at `rate`.
///
/// A missing sample (occlusion) is stored as NaN in all three coordinates and read
/// back as `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    rate: Hz,
    labels: Vec<String>,
    frames: usize,
    /// Frame-major: `positions[frame * markers + marker]`, millimetres.
    positions: Vec<Vec3>,
    pub meta: SourceMeta,
}

impl Recording {
    /// Builds a recording, checking that the sizes agree and the rate is usable;
    /// samples with a NaN coordinate or beyond any capture volume are made missing,
    /// the latter with a warning that says how many.
    pub fn new(
        rate: Hz,
        labels: Vec<String>,
        positions: Vec<Vec3>,
        meta: SourceMeta,
    ) -> Result<Self, ReadError> {
        Self::within_volume(rate, labels, WithinVolume::check(positions), meta)
    }

    /// [`Recording::new`] of positions already made usable.
    pub(crate) fn within_volume(
        rate: Hz,
        labels: Vec<String>,
        within: WithinVolume,
        meta: SourceMeta,
    ) -> Result<Self, ReadError> {
        let positions = within.positions;
        if !rate.is_usable() {
            return Err(ReadError::invalid(format!(
                "frame rate {} is not a positive number",
                rate.0
            )));
        }
        // Motion capture runs at tens to thousands of Hz; a rate past this is a damaged
        // header, and sizing anything from it (resampling) would take all memory.
        if rate.0 > MAX_RATE_HZ {
            return Err(ReadError::invalid(format!(
                "frame rate {} Hz is not a motion capture rate (above {MAX_RATE_HZ} Hz)",
                rate.0
            )));
        }
        if labels.is_empty() {
            return Err(ReadError::invalid("no markers"));
        }
        if !positions.len().is_multiple_of(labels.len()) {
            return Err(ReadError::invalid(format!(
                "{} positions do not divide into {} markers",
                positions.len(),
                labels.len()
            )));
        }
        let frames = positions.len() / labels.len();
        if frames == 0 {
            return Err(ReadError::invalid("no frames"));
        }
        let mut meta = meta;
        within.beyond.warn(&mut meta.warnings);
        Ok(Recording {
            rate,
            labels,
            frames,
            positions,
            meta,
        })
    }

    pub fn rate(&self) -> Hz {
        self.rate
    }

    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    pub fn frames(&self) -> Frames {
        Frames(self.frames)
    }

    pub fn frame_count(&self) -> usize {
        self.frames
    }

    pub fn marker_count(&self) -> usize {
        self.labels.len()
    }

    /// Duration from the first to one past the last frame.
    pub fn duration(&self) -> Seconds {
        self.rate.duration_of(self.frames())
    }

    pub fn marker_index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The position of one marker at one frame, `None` where it is missing.
    pub fn point(&self, frame: Frame, marker: usize) -> Option<Vec3> {
        let p = self.positions[frame.0 * self.labels.len() + marker];
        p.is_finite().then_some(p)
    }

    /// All markers at one frame, NaN where missing.
    pub fn frame_points(&self, frame: Frame) -> &[Vec3] {
        let n = self.labels.len();
        &self.positions[frame.0 * n..(frame.0 + 1) * n]
    }

    /// One marker's trajectory, NaN where missing.
    pub fn trajectory(&self, marker: usize) -> Vec<Vec3> {
        (0..self.frames)
            .map(|f| self.positions[f * self.labels.len() + marker])
            .collect()
    }

    /// Replaces one marker's trajectory (gap filling, filtering).
    pub fn set_trajectory(&mut self, marker: usize, trajectory: &[Vec3]) {
        let n = self.labels.len();
        for (f, p) in trajectory.iter().enumerate().take(self.frames) {
            self.positions[f * n + marker] = if p.is_finite() { *p } else { Vec3::NAN };
        }
    }

    /// The raw frame-major position buffer, NaN where missing.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Count of missing samples for each marker.
    pub fn missing_per_marker(&self) -> Vec<usize> {
        let n = self.labels.len();
        let mut missing = vec![0; n];
        for (i, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                missing[i % n] += 1;
            }
        }
        missing
    }

    /// The same recording in the method's device frame (y up).
    pub fn to_y_up(mut self, up: UpAxis) -> Recording {
        let rotation = up.to_y_up();
        if rotation != Mat3::IDENTITY {
            for p in &mut self.positions {
                if p.is_finite() {
                    *p = rotation * *p;
                }
            }
        }
        self
    }

    /// A copy of the frames in `range` (used for teacher trimming and tests).
    pub fn slice_frames(&self, range: std::ops::Range<usize>) -> Recording {
        let n = self.labels.len();
        let end = range.end.min(self.frames);
        let start = range.start.min(end);
        Recording {
            rate: self.rate,
            labels: self.labels.clone(),
            frames: end - start,
            positions: self.positions[start * n..end * n].to_vec(),
            meta: self.meta.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn up_axis_rotations_are_proper_and_put_up_on_y() {
        for text in ["x", "y", "z", "-x", "-y", "-z"] {
            let up: UpAxis = text.parse().unwrap();
            let r = up.to_y_up();
            assert!((r.determinant() - 1.0).abs() < 1e-6, "{text}");
            let file_up = match up.axis {
                Axis::X => Vec3::X,
                Axis::Y => Vec3::Y,
                Axis::Z => Vec3::Z,
            } * if up.positive { 1.0 } else { -1.0 };
            assert!((r * file_up - Vec3::Y).length() < 1e-6, "{text}");
            assert_eq!(up.name().trim_start_matches('+'), text);
        }
    }

    #[test]
    fn samples_beyond_the_volume_or_partly_nan_are_missing_and_the_far_ones_counted() {
        let far = MAX_COORDINATE_MM * 2.0;
        let mut samples = vec![
            Vec3::new(1.0, f32::NAN, 2.0),
            Vec3::new(0.0, -far, 0.0),
            Vec3::new(f32::INFINITY, 0.0, 0.0),
            Vec3::new(f32::NAN, far, 0.0),
            Vec3::splat(MAX_COORDINATE_MM),
            Vec3::new(-1.0, 2.0, -3.0),
        ];
        assert!(any_beyond_volume(&samples));
        assert!(!any_beyond_volume(&samples[4..]));
        let mut beyond = Beyond::default();
        keep_within_volume(&mut samples[..3], &mut beyond);
        keep_within_volume(&mut samples[3..], &mut beyond);
        for p in &samples[..4] {
            assert!(p.x.is_nan() && p.y.is_nan() && p.z.is_nan(), "{p}");
        }
        assert_eq!(
            &samples[4..],
            &[Vec3::splat(MAX_COORDINATE_MM), Vec3::new(-1.0, 2.0, -3.0)]
        );
        // The partly NaN one is missing without being counted.
        assert_eq!(beyond.samples, 2);
        let mut warnings = Vec::new();
        beyond.warn(&mut warnings);
        assert_eq!(warnings.len(), 1);
        assert!(
            warnings[0].starts_with("2 samples beyond any capture volume"),
            "{warnings:?}"
        );
        assert!(
            warnings[0].contains("too large for a number"),
            "{warnings:?}"
        );
        let mut one = Beyond::default();
        keep_within_volume(&mut [Vec3::new(0.0, 0.0, far)], &mut one);
        let mut warnings = Vec::new();
        Beyond::default().then(one).warn(&mut warnings);
        assert!(warnings[0].starts_with("1 sample beyond"), "{warnings:?}");
        assert!(warnings[0].contains("up to 2.000e5 mm"), "{warnings:?}");
    }

    #[test]
    fn missing_samples_read_back_as_none() {
        let rec = Recording::new(
            Hz(100.0),
            vec!["a".into(), "b".into()],
            vec![
                Vec3::ONE,
                Vec3::new(f32::NAN, 0.0, 0.0),
                Vec3::ZERO,
                Vec3::X,
            ],
            SourceMeta::new(Format::NativeCsv),
        )
        .unwrap();
        assert_eq!(rec.frame_count(), 2);
        assert_eq!(rec.point(Frame(0), 1), None);
        assert_eq!(rec.point(Frame(1), 1), Some(Vec3::X));
        assert_eq!(rec.missing_per_marker(), vec![0, 1]);
    }

    #[test]
    fn sizes_that_disagree_are_an_error() {
        let err = Recording::new(
            Hz(100.0),
            vec!["a".into(), "b".into()],
            vec![Vec3::ONE; 3],
            SourceMeta::new(Format::Trc),
        );
        assert!(err.is_err());
        let err = Recording::new(
            Hz(0.0),
            vec!["a".into()],
            vec![Vec3::ONE],
            SourceMeta::new(Format::Trc),
        );
        assert!(err.is_err());
    }
}
