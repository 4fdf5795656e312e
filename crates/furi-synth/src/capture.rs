//! The capture system: samples the motion at a fixed rate, adds marker noise and
//! occlusion gaps, and makes a [`Recording`].

use super::body::{MARKERS, labels, marker};
use super::dancer::Dancer;
use super::kinematics::markers;
use super::rng::Rng;
use super::timeline::Timeline;
use furi_core::error::AnalysisError;
use furi_core::recording::{Format, Recording, SourceMeta};
use furi_core::units::Hz;
use glam::Vec3;
use std::ops::Range;

/// A marker missing for a run of frames.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Occlusion {
    /// Index into the 32 markers (paper number minus one).
    pub marker: usize,
    pub frames: Range<usize>,
}

/// The waist markers (19, 20, 21) as indices.
const WAIST: [usize; 3] = [marker(19), marker(20), marker(21)];

/// Occlusions of a take: four to six short gaps (under 0.2 s) on random markers, the
/// first on a waist marker, and one long gap (0.5-1 s) on a marker off the waist. None
/// in the first second, so that the standing pose is seen whole.
pub fn plan_occlusions(rng: &mut Rng, frames: usize, rate: Hz) -> Vec<Occlusion> {
    let first = rate.frames_in(furi_core::units::Seconds(1.0)).0;
    let last = frames.saturating_sub(rate.frames_in(furi_core::units::Seconds(0.5)).0);
    if last <= first + 1 {
        return Vec::new();
    }
    let mut gaps = Vec::new();
    let mut gap = |marker: usize, seconds: f64, rng: &mut Rng| {
        let len = ((seconds * rate.0).round() as usize).max(1);
        let start = first + rng.below(last.saturating_sub(first + len).max(1));
        gaps.push(Occlusion {
            marker,
            frames: start..(start + len).min(frames),
        });
    };
    let short_frames_max = 0.19;
    gap(WAIST[rng.below(3)], rng.range(0.03, short_frames_max), rng);
    for _ in 0..3 + rng.below(3) {
        gap(rng.below(MARKERS), rng.range(0.03, short_frames_max), rng);
    }
    let off_waist: Vec<usize> = (0..MARKERS).filter(|m| !WAIST.contains(m)).collect();
    let long_marker = off_waist
        .get(rng.below(off_waist.len()))
        .copied()
        .unwrap_or(0);
    gap(long_marker, rng.range(0.5, 1.0), rng);
    gaps
}

/// Samples a timeline at `rate` for `frames` frames.
pub fn capture(
    dancer: &Dancer,
    timeline: &Timeline,
    rate: Hz,
    frames: usize,
    noise: &mut Rng,
    occlusions: &[Occlusion],
) -> Result<Recording, AnalysisError> {
    let markers_at = |t: f64| markers(&dancer.body, &dancer.placement, &timeline.sample(t));
    capture_motion(
        &markers_at,
        dancer.style.noise_mm,
        rate,
        frames,
        noise,
        occlusions,
    )
}

/// Samples any motion (marker positions at a time, seconds) at `rate` for `frames`
/// frames, with Gaussian marker noise of `noise_mm` per coordinate and the occlusions.
pub fn capture_motion(
    markers_at: &dyn Fn(f64) -> [glam::DVec3; MARKERS],
    noise_mm: f64,
    rate: Hz,
    frames: usize,
    noise: &mut Rng,
    occlusions: &[Occlusion],
) -> Result<Recording, AnalysisError> {
    if !rate.is_usable() {
        return Err(AnalysisError::Invalid(format!(
            "frame rate {} is not a positive number",
            rate.0
        )));
    }
    let mut positions = Vec::with_capacity(frames * MARKERS);
    for f in 0..frames {
        for p in markers_at(f as f64 / rate.0) {
            let jitter =
                glam::DVec3::new(noise.gaussian(), noise.gaussian(), noise.gaussian()) * noise_mm;
            positions.push((p + jitter).as_vec3());
        }
    }
    for gap in occlusions {
        for f in gap.frames.clone().take_while(|&f| f < frames) {
            if let Some(p) = positions.get_mut(f * MARKERS + gap.marker) {
                *p = Vec3::NAN;
            }
        }
    }
    let mut meta = SourceMeta::new(Format::NativeCsv);
    meta.producer = Some("furi make-samples".into());
    meta.first_frame = 0;
    Recording::new(rate, labels(), positions, meta)
        .map_err(|e| AnalysisError::Invalid(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occlusions_follow_the_brief() {
        let rate = Hz(60.0);
        for seed in 0..20 {
            let gaps = plan_occlusions(&mut Rng::new(seed), 1200, rate);
            let (long, short): (Vec<_>, Vec<_>) = gaps.iter().partition(|g| g.frames.len() >= 30);
            assert_eq!(long.len(), 1);
            assert!(long[0].frames.len() <= 60 && !WAIST.contains(&long[0].marker));
            assert!(
                short.len() >= 4
                    && short
                        .iter()
                        .all(|g| g.frames.len() < 12 && !g.frames.is_empty())
            );
            assert!(WAIST.contains(&short[0].marker));
            assert!(
                gaps.iter()
                    .all(|g| g.frames.start >= 60 && g.frames.end <= 1200)
            );
        }
    }
}
