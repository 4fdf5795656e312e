//! The teacher's own variation: several takes of one furi aligned onto the first
//! (the reference matched), and at every frame of its furi and for every angle the
//! takes' mean and spread. A student's differences are then also given in spreads
//! (z-scores): 6 deg off is a fault where the teacher's takes agree within 2 deg and
//! nothing where they spread over 10 deg.
//!
//! With `n` takes and, at teacher frame `j`, take `k`'s angle `x_k(j)` (the mean of
//! the take's frames the warping path pairs with `j`):
//!
//! - mean `m(j) = (1/n) sum_k x_k(j)`, variance `v(j) = sum_k (x_k(j) - m(j))^2 / (n-1)`;
//! - the spread `s(j)` is the square root of `v` averaged over
//!   [`SPREAD_SMOOTHING_S`] either side (three takes give two degrees of freedom at one
//!   frame: too few to divide by), then floored at [`TEACHER_SD_FLOOR_DEG`];
//! - a student frame paired with teacher frame `j`: `z = (y - m(j)) / (s(j) sqrt(1 + 1/n))`
//!   (`sqrt(1 + 1/n)`: the mean of `n` takes is itself uncertain, so that a student
//!   dancing like one more take of the teacher has `z` of spread 1).

use crate::body::angles::{AngleKind, AngleSeries, CHAINS};
use crate::compare::against_teacher::{self, FramePath};
use crate::report::{AngleBand, AngleDiff, ChainZ, FuriBand, TraceBand};
use crate::units::{FrameSpan, Hz, Seconds};

/// Smallest spread an angle is divided by, degrees: markers placed again on the same
/// body and soft tissue alone move a bone angle by about a degree, so a teacher who
/// repeats herself better than that is not measured to be.
pub const TEACHER_SD_FLOOR_DEG: f64 = 1.0;
/// Smallest duration spread, seconds: a furi's boundaries are not placed better.
pub const TEACHER_DURATION_SD_FLOOR_S: f64 = 0.05;
/// Smallest tempo spread, percent.
pub const TEACHER_TEMPO_SD_FLOOR_PCT: f64 = 2.0;
/// How far either side the variance is averaged, seconds (chosen on the dev seeds of
/// the band tests).
pub const SPREAD_SMOOTHING_S: f64 = 0.15;
/// A student duration within this many spreads of the teacher's mean is "within the
/// teacher's range" (about 95 % of the teacher's own takes).
pub const WITHIN_RANGE_Z: f64 = 2.0;

/// One more take of a furi, aligned onto the first.
pub struct AlignedTake<'a> {
    pub angles: &'a AngleSeries,
    /// (first take's file frame, this take's file frame), both increasing.
    pub path: Vec<(usize, usize)>,
    pub rate: Hz,
    pub duration: Seconds,
}

/// The teacher's mean and spread at every frame of the first take's furi.
#[derive(Clone, Debug)]
pub struct Band {
    /// Takes it was built from, the first included.
    pub takes: usize,
    /// The first take's furi frames the band covers.
    pub span: FrameSpan,
    angles: usize,
    kinds: Vec<AngleKind>,
    /// `[frame * angles + angle]`, degrees; NaN where fewer than two takes measure it.
    mean_deg: Vec<f32>,
    /// Smoothed, not floored; degrees.
    sd_deg: Vec<f32>,
    /// Every take's furi duration, the first take's first.
    pub durations_s: Vec<f64>,
    /// Every take's tempo relative to the first along the furi (percent, the first's
    /// all zero), at [`against_teacher::TEMPO_POINTS`] points.
    tempo_pct: Vec<Vec<f64>>,
}

/// Mean and sample standard deviation (n - 1); None for fewer than two values.
fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    if values.len() < 2 {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    Some((mean, var.sqrt()))
}

/// `x_k(j) - x_first(j)` for one take: the mean difference of the take's frames the
/// path pairs with each first-take frame (wrapped for an azimuth); NaN where none.
fn offsets_of_take(
    first: &AngleSeries,
    take: &AlignedTake,
    span: FrameSpan,
    angle: usize,
    kind: AngleKind,
) -> Vec<f64> {
    let mut sum = vec![0.0; span.len().0];
    let mut count = vec![0usize; span.len().0];
    for &(p, t) in &take.path {
        if !span.contains(crate::units::Frame(p)) {
            continue;
        }
        if let (Some(a), Some(b)) = (take.angles.get(t, angle), first.get(p, angle)) {
            sum[p - span.start.0] += f64::from(kind.difference(a, b));
            count[p - span.start.0] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
        .collect()
}

/// Moving average over `half` frames either side, skipping NaN.
fn smoothed(values: &[f64], half: usize) -> Vec<f64> {
    (0..values.len())
        .map(|i| {
            let window = &values[i.saturating_sub(half)..(i + half + 1).min(values.len())];
            let known: Vec<f64> = window.iter().copied().filter(|v| v.is_finite()).collect();
            if known.is_empty() {
                f64::NAN
            } else {
                known.iter().sum::<f64>() / known.len() as f64
            }
        })
        .collect()
}

impl Band {
    /// The band of the first take's furi `span` (frames of its file at `rate`) with
    /// the other takes aligned onto it.
    pub fn build(
        first: &AngleSeries,
        span: FrameSpan,
        rate: Hz,
        duration: Seconds,
        others: &[AlignedTake],
    ) -> Band {
        let angles = first.defs.len();
        let frames = span.len().0;
        let takes = others.len() + 1;
        let mut mean_deg = vec![f32::NAN; frames * angles];
        let mut sd_deg = vec![f32::NAN; frames * angles];
        let half = (SPREAD_SMOOTHING_S * rate.0).round() as usize;
        for (a, def) in first.defs.iter().enumerate() {
            let offsets: Vec<Vec<f64>> = others
                .iter()
                .map(|t| offsets_of_take(first, t, span, a, def.kind))
                .collect();
            let mut variance = vec![f64::NAN; frames];
            for j in 0..frames {
                let Some(base) = first.get(span.start.0 + j, a) else {
                    continue;
                };
                let mut values = vec![0.0];
                values.extend(offsets.iter().map(|o| o[j]).filter(|v| v.is_finite()));
                if let Some((mean, sd)) = mean_sd(&values) {
                    mean_deg[j * angles + a] = (f64::from(base) + mean) as f32;
                    variance[j] = sd * sd;
                }
            }
            for (j, v) in smoothed(&variance, half).into_iter().enumerate() {
                if mean_deg[j * angles + a].is_finite() {
                    sd_deg[j * angles + a] = v.sqrt() as f32;
                }
            }
        }
        let mut durations_s = vec![duration.0];
        durations_s.extend(others.iter().map(|t| t.duration.0));
        let mut tempo_pct = vec![vec![0.0; against_teacher::TEMPO_POINTS]];
        tempo_pct.extend(others.iter().map(|t| {
            let take_first: Vec<(usize, usize)> = t.path.iter().map(|&(p, q)| (q, p)).collect();
            against_teacher::tempo_curve(&take_first, t.rate, rate)
        }));
        Band {
            takes,
            span,
            angles,
            kinds: first.defs.iter().map(|d| d.kind).collect(),
            mean_deg,
            sd_deg,
            durations_s,
            tempo_pct,
        }
    }

    fn at(&self, values: &[f32], frame: usize, angle: usize) -> Option<f64> {
        if angle >= self.angles || !self.span.contains(crate::units::Frame(frame)) {
            return None;
        }
        let v = values[(frame - self.span.start.0) * self.angles + angle];
        v.is_finite().then_some(f64::from(v))
    }

    /// The teacher's mean angle at a frame of the first take's file, degrees.
    pub fn mean_deg(&self, frame: usize, angle: usize) -> Option<f64> {
        self.at(&self.mean_deg, frame, angle)
    }

    /// The teacher's spread at a frame of the first take's file, degrees, not floored.
    pub fn sd_deg(&self, frame: usize, angle: usize) -> Option<f64> {
        self.at(&self.sd_deg, frame, angle)
    }

    /// The spread a difference is divided by: floored, and widened for the mean's
    /// own uncertainty.
    fn divisor(&self, sd: f64) -> f64 {
        sd.max(TEACHER_SD_FLOOR_DEG) * (1.0 + 1.0 / self.takes as f64).sqrt()
    }

    /// One angle's typical spread over the furi: the root of its mean variance,
    /// degrees, not floored (what the teacher's takes say of themselves).
    pub fn angle_sd_deg(&self, angle: usize) -> Option<f64> {
        let v: Vec<f64> = (0..self.span.len().0)
            .filter_map(|j| self.sd_deg(self.span.start.0 + j, angle))
            .map(|s| s * s)
            .collect();
        (!v.is_empty()).then(|| (v.iter().sum::<f64>() / v.len() as f64).sqrt())
    }

    /// The z-score of a student angle `value` at first-take frame `frame`.
    pub fn z(&self, value: f32, frame: usize, angle: usize) -> Option<f64> {
        let mean = self.mean_deg(frame, angle)?;
        let sd = self.sd_deg(frame, angle)?;
        let kind = *self.kinds.get(angle)?;
        let d = f64::from(kind.difference(value, mean as f32));
        Some(d / self.divisor(sd))
    }

    /// Every z along a warping path (student frame, first-take frame), per angle.
    pub fn z_along(&self, student: &AngleSeries, path: &FramePath) -> Vec<Vec<f64>> {
        (0..self.angles)
            .map(|a| {
                path.iter()
                    .filter_map(|&(s, t)| self.z(student.get(s, a)?, t, a))
                    .collect()
            })
            .collect()
    }

    /// The teacher's mean duration and its spread (floored), seconds.
    pub fn duration_mean_sd_s(&self) -> (f64, f64) {
        let (mean, sd) = mean_sd(&self.durations_s).unwrap_or((self.durations_s[0], 0.0));
        (mean, sd.max(TEACHER_DURATION_SD_FLOOR_S))
    }

    /// A student duration in the teacher's duration spreads.
    pub fn duration_z(&self, duration_s: f64) -> f64 {
        let (mean, sd) = self.duration_mean_sd_s();
        (duration_s - mean) / (sd * (1.0 + 1.0 / self.takes as f64).sqrt())
    }

    /// The teacher's tempo spread (floored) at each tempo point, percent, and a
    /// student tempo curve (relative to the first take) in those spreads.
    fn tempo(&self, student_pct: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let widen = (1.0 + 1.0 / self.takes as f64).sqrt();
        (0..student_pct.len().min(against_teacher::TEMPO_POINTS))
            .map(|q| {
                let values: Vec<f64> = self
                    .tempo_pct
                    .iter()
                    .filter_map(|t| t.get(q))
                    .copied()
                    .collect();
                let (mean, sd) = mean_sd(&values).unwrap_or((0.0, 0.0));
                let sd = sd.max(TEACHER_TEMPO_SD_FLOOR_PCT);
                (round2(sd), round2((student_pct[q] - mean) / (sd * widen)))
            })
            .unzip()
    }

    /// What a found furi's report adds with several takes: per angle, per chain,
    /// duration, tempo, and the band at the trace points. Sets each angle's `band`.
    pub fn furi_band(
        &self,
        student: &AngleSeries,
        path: &FramePath,
        angles: &mut [AngleDiff],
        duration_s: f64,
        tempo_pct: &[f64],
        aligned_frames: &[[usize; 2]],
    ) -> FuriBand {
        let z = self.z_along(student, path);
        for diff in angles.iter_mut() {
            let Some(a) = student.defs.iter().position(|d| d.name == diff.name) else {
                continue;
            };
            let (Some(sd), false) = (self.angle_sd_deg(a), z[a].is_empty()) else {
                continue;
            };
            let n = z[a].len() as f64;
            diff.band = Some(AngleBand {
                teacher_sd_deg: round3(sd.max(TEACHER_SD_FLOOR_DEG)),
                z: round3(z[a].iter().sum::<f64>() / n),
                z_rms: round3((z[a].iter().map(|v| v * v).sum::<f64>() / n).sqrt()),
            });
        }
        let (mean, sd) = self.duration_mean_sd_s();
        let duration_z = self.duration_z(duration_s);
        let (teacher_tempo_sd_pct, tempo_z) = self.tempo(tempo_pct);
        FuriBand {
            teacher_takes: self.takes,
            teacher_durations_s: self.durations_s.iter().map(|&d| round6(d)).collect(),
            teacher_duration_mean_s: round6(mean),
            teacher_duration_sd_s: round6(sd),
            duration_z: round3(duration_z),
            within_teacher_range: duration_z.abs() <= WITHIN_RANGE_Z,
            chains_z: chain_z_rms(angles),
            teacher_tempo_sd_pct,
            tempo_z,
            trace_band: self.trace_band(student, aligned_frames),
        }
    }

    /// The band's mean and floored spread at the trace points (degrees, 0.01).
    fn trace_band(&self, student: &AngleSeries, aligned: &[[usize; 2]]) -> Vec<TraceBand> {
        let step = |v: f64| ((v * 100.0).round() / 100.0) as f32;
        student
            .defs
            .iter()
            .enumerate()
            .filter(|(a, _)| aligned.iter().any(|&[_, t]| self.mean_deg(t, *a).is_some()))
            .map(|(a, def)| TraceBand {
                name: def.name.to_string(),
                teacher_mean: aligned
                    .iter()
                    .map(|&[_, t]| self.mean_deg(t, a).map(step))
                    .collect(),
                teacher_sd: aligned
                    .iter()
                    .map(|&[_, t]| self.sd_deg(t, a).map(|s| step(s.max(TEACHER_SD_FLOOR_DEG))))
                    .collect(),
            })
            .collect()
    }
}

/// Each chain's z: the root mean square of its angles' `z_rms`.
fn chain_z_rms(angles: &[AngleDiff]) -> Vec<ChainZ> {
    CHAINS
        .iter()
        .filter_map(|(name, members)| {
            let z: Vec<f64> = angles
                .iter()
                .filter(|a| members.contains(&a.name.as_str()))
                .filter_map(|a| a.band.as_ref().map(|b| b.z_rms))
                .collect();
            (!z.is_empty()).then(|| {
                let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
                ChainZ {
                    name: name.to_string(),
                    z_rms: round3(rms),
                }
            })
        })
        .collect()
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// z (in spreads) at which the posture term of the score with several takes falls
/// to 1/e: ten spreads, as 25 deg is ten of a typical 2.5 deg spread.
pub const SCORE_Z_SCALE: f64 = 10.0;
/// Duration z at which the timing term falls to 1/e.
pub const SCORE_DURATION_Z_SCALE: f64 = 10.0;

/// The furi score with several takes:
/// `100 * exp(-Z / 10) * exp(-|duration_z| / 10)`, Z the root mean square over the
/// joint angles and twists of their `z_rms`.
pub fn furi_score(angles: &[AngleDiff], student: &AngleSeries, duration_z: f64) -> f64 {
    let z: Vec<f64> = angles
        .iter()
        .filter(|a| {
            student
                .defs
                .iter()
                .any(|d| d.name == a.name && d.kind == AngleKind::Between)
        })
        .filter_map(|a| a.band.as_ref().map(|b| b.z_rms))
        .collect();
    let posture = if z.is_empty() {
        0.0
    } else {
        (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt()
    };
    100.0 * (-posture / SCORE_Z_SCALE).exp() * (-duration_z.abs() / SCORE_DURATION_Z_SCALE).exp()
}
