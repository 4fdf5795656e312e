//! Matching features: what the matcher compares frame by frame.
//!
//! They must not depend on where in the room the dancer stands, which way they face,
//! or their body size (METHOD.md section 3): so they are unit directions of bone
//! segments and triangle normals in the corrected body frame of the same frame
//! (posture coordinates), plus the body's own turning rate and its travel velocity
//! expressed in its own frame and in body heights per second. None of them depends on
//! an anchor frame, so one pass of the kernel serves every candidate start.

use crate::body::angles::{direction, triangle_normal};
use crate::body::body_frame::{BodyMotion, BodyPos};
use crate::read::marker_set::Role;
use crate::units::Hz;
use glam::Vec3;
use rayon::prelude::*;

use Role::*;

/// A unit vector the features follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Segment(Role, Role),
    Normal(Role, Role, Role),
}

const PARTS: [(&str, Part); 13] = [
    ("r_upper_arm", Part::Segment(RShoulder, RElbow)),
    ("r_forearm", Part::Segment(RElbow, RHand)),
    ("l_upper_arm", Part::Segment(LShoulder, LElbow)),
    ("l_forearm", Part::Segment(LElbow, LHand)),
    ("r_thigh", Part::Segment(WaistRight, RKnee)),
    ("r_shank", Part::Segment(RKnee, RFoot)),
    ("l_thigh", Part::Segment(WaistLeft, LKnee)),
    ("l_shank", Part::Segment(LKnee, LFoot)),
    ("spine", Part::Segment(WaistBack, Chest)),
    ("neck", Part::Segment(Chest, HeadTop)),
    ("shoulders", Part::Segment(RShoulder, LShoulder)),
    ("head", Part::Normal(HeadLeft, HeadRight, HeadTop)),
    ("fan", Part::Segment(RHand, Fan)),
];

/// Weight of the turning rate (rad/s) against a unit-vector component.
const YAW_RATE_WEIGHT: f32 = 0.5;
/// Weight of the travel velocity (body heights per second).
const TRAVEL_WEIGHT: f32 = 1.0;
/// Finite differences span this much time either side, so that they measure the
/// motion rather than the marker noise.
const DERIVATIVE_HALF_WINDOW_S: f64 = 0.05;

impl Part {
    fn measure(self, posture: &[BodyPos; Role::COUNT]) -> Option<Vec3> {
        let p = |r: Role| Some(posture[r.index()].0).filter(|v| v.is_finite());
        match self {
            Part::Segment(a, b) => direction(p(a)?, p(b)?),
            Part::Normal(a, b, c) => triangle_normal(p(a)?, p(b)?, p(c)?),
        }
    }

    fn roles(self) -> Vec<Role> {
        match self {
            Part::Segment(a, b) => vec![a, b],
            Part::Normal(a, b, c) => vec![a, b, c],
        }
    }
}

/// Which features to use: the parts both recordings can measure.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeatureSet {
    parts: Vec<usize>,
    pub motion: bool,
}

impl FeatureSet {
    /// Every part whose markers both recordings have.
    pub fn common(a: &BodyMotion, b: &BodyMotion) -> FeatureSet {
        let parts = (0..PARTS.len())
            .filter(|&i| PARTS[i].1.roles().iter().all(|&r| a.has(r) && b.has(r)))
            .collect();
        FeatureSet {
            parts,
            motion: true,
        }
    }

    pub fn dims(&self) -> usize {
        self.parts.len() * 3 + if self.motion { 3 } else { 0 }
    }

    /// How many body parts (unit directions) the set follows.
    pub fn parts(&self) -> usize {
        self.parts.len()
    }

    pub fn describe(&self) -> String {
        let names: Vec<&str> = self.parts.iter().map(|&i| PARTS[i].0).collect();
        format!(
            "unit directions in the body frame ({}){}",
            names.join(", "),
            if self.motion {
                " + turning rate and travel velocity in the body frame"
            } else {
                ""
            }
        )
    }
}

/// Features of every frame, row-major, never NaN.
#[derive(Clone, Debug)]
pub struct Features {
    pub rate: Hz,
    pub dims: usize,
    pub data: Vec<f32>,
    /// Per frame, the dimensions (bit d for dimension d < 64) interpolated over missing
    /// markers: what the data does not show. Empty when nothing was.
    pub filled: Vec<u64>,
}

impl Features {
    pub fn frames(&self) -> usize {
        self.data.len().checked_div(self.dims).unwrap_or(0)
    }

    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.dims..(i + 1) * self.dims]
    }

    /// The dimensions of frame `i` that were interpolated (bit d for dimension d).
    pub(crate) fn filled_at(&self, i: usize) -> u64 {
        self.filled.get(i).copied().unwrap_or(0)
    }

    /// How many frames have an interpolated dimension.
    pub fn interpolated(&self) -> usize {
        self.filled.iter().filter(|&&m| m != 0).count()
    }

    /// The masks of every frame, or none if nothing was filled.
    fn masks_from(&self, each: impl Iterator<Item = u64>) -> Vec<u64> {
        if self.filled.is_empty() {
            Vec::new()
        } else {
            each.collect()
        }
    }

    pub fn series(&self) -> crate::matching::Series<'_> {
        crate::matching::Series::new(&self.data, self.dims)
    }

    /// The frames in `range`.
    pub(crate) fn slice(&self, range: std::ops::Range<usize>) -> Features {
        let end = range.end.min(self.frames());
        let start = range.start.min(end);
        Features {
            rate: self.rate,
            dims: self.dims,
            data: self.data[start * self.dims..end * self.dims].to_vec(),
            filled: self.masks_from((start..end).map(|i| self.filled_at(i))),
        }
    }

    /// Every `factor` frames averaged into one (a box filter, so that the coarse series
    /// does not alias), at `rate / factor`.
    pub(crate) fn decimated(&self, factor: usize) -> Features {
        if factor <= 1 {
            return self.clone();
        }
        let coarse = self.frames() / factor;
        let mut data = Vec::with_capacity(coarse * self.dims);
        for c in 0..coarse {
            for d in 0..self.dims {
                let sum: f32 = (0..factor)
                    .map(|k| self.data[(c * factor + k) * self.dims + d])
                    .sum();
                data.push(sum / factor as f32);
            }
        }
        Features {
            rate: Hz(self.rate.0 / factor as f64),
            dims: self.dims,
            data,
            filled: self.masks_from(
                (0..coarse).map(|c| (0..factor).fold(0, |m, k| m | self.filled_at(c * factor + k))),
            ),
        }
    }

    /// The features at fractional frames `positions` (linear interpolation; a position
    /// outside the frames takes the nearest one), at `rate`.
    pub(crate) fn sampled_at(&self, rate: Hz, positions: impl Iterator<Item = f64>) -> Features {
        let n = self.frames();
        let mut data = Vec::new();
        let mut filled = Vec::new();
        if n == 0 {
            return Features {
                rate,
                dims: self.dims,
                data,
                filled,
            };
        }
        for x in positions {
            let x = x.clamp(0.0, (n - 1) as f64);
            let i = (x.floor() as usize).min(n.saturating_sub(2));
            let j = (i + 1).min(n - 1);
            let w = (x - i as f64).clamp(0.0, 1.0) as f32;
            let (a, b) = (self.row(i), self.row(j));
            data.extend(a.iter().zip(b).map(|(p, q)| p + (q - p) * w));
            filled.push(self.filled_at(i) | self.filled_at(j));
        }
        let any = filled.iter().any(|&m| m != 0);
        Features {
            rate,
            dims: self.dims,
            data,
            filled: if any { filled } else { Vec::new() },
        }
    }

    /// The same features at another rate (linear interpolation in time).
    pub fn resampled(&self, rate: Hz) -> Features {
        if rate == self.rate || self.frames() < 2 {
            return self.clone();
        }
        let n = self.frames();
        let duration = (n - 1) as f64 / self.rate.0;
        let out_frames = (duration * rate.0).floor() as usize + 1;
        let positions = (0..out_frames).map(|f| f as f64 / rate.0 * self.rate.0);
        self.sampled_at(rate, positions)
    }
}

/// Computes the features of a body motion.
pub fn compute(body: &BodyMotion, set: &FeatureSet) -> Features {
    compute_range(body, set, 0..body.frame_count())
}

/// Computes the features of the frames in `range` from those frames alone: the rates
/// at its edges are one-sided, so that nothing outside the range (a held pose before a
/// teacher's furi, the other side of a splice) leaks into them.
pub(crate) fn compute_range(
    body: &BodyMotion,
    set: &FeatureSet,
    range: std::ops::Range<usize>,
) -> Features {
    let range = range.start.min(body.frame_count())..range.end.min(body.frame_count());
    let frames = range.len();
    let dims = set.dims();
    // Row-major from the start: a column-major copy as well would double the peak.
    let mut data = vec![f32::NAN; frames * dims];
    if dims == 0 {
        return Features {
            rate: body.rate,
            dims,
            data,
            filled: Vec::new(),
        };
    }
    // Frames are independent: on every core.
    data.par_chunks_exact_mut(dims)
        .zip(&body.posture[range.clone()])
        .for_each(|(row, posture)| {
            for (p, &part) in set.parts.iter().enumerate() {
                let v = PARTS[part].1.measure(posture).unwrap_or(Vec3::NAN);
                row[p * 3..p * 3 + 3].copy_from_slice(&v.to_array());
            }
        });
    if set.motion {
        let [yaw, vx, vz] = body_motion_rates(body, range);
        let base = set.parts.len() * 3;
        for (f, row) in data.chunks_exact_mut(dims).enumerate() {
            row[base] = yaw[f] * YAW_RATE_WEIGHT;
            row[base + 1] = vx[f] * TRAVEL_WEIGHT;
            row[base + 2] = vz[f] * TRAVEL_WEIGHT;
        }
    }
    let mut filled = vec![0u64; frames];
    // One pass finds the columns with a gap; only those are walked (a strided walk
    // per column is a pass over the whole table each).
    let mut has_gap = vec![false; dims];
    for row in data.chunks_exact(dims) {
        for (gap, v) in has_gap.iter_mut().zip(row) {
            *gap |= !v.is_finite();
        }
    }
    for d in (0..dims).filter(|&d| has_gap[d]) {
        fill_missing(&mut data, dims, d, &mut filled);
    }
    let any = filled.iter().any(|&m| m != 0);
    Features {
        rate: body.rate,
        dims,
        data,
        filled: if any { filled } else { Vec::new() },
    }
}

/// How fast each part turns (rad/s: the speed of its unit direction), with the body's
/// turning rate and travel velocity as they are, from features of `set`: a profile of
/// the movement that a posture offset does not change and a smaller or bigger
/// movement only scales. Each is the least-squares slope over
/// [`SPEED_HALF_WINDOW_S`] either side, one-sided at the ends; a part whose samples
/// there were interpolated is marked filled.
pub(crate) fn speeds(features: &Features, set: &FeatureSet) -> Features {
    speeds_over(features, set.parts.len(), speed_half_window(features.rate))
}

/// [`speeds`] of features whose first `3 * parts` dimensions are the parts'
/// directions, each fitted over `k` frames either side.
pub(crate) fn speeds_over(features: &Features, parts: usize, k: usize) -> Features {
    let n = features.frames();
    let dims = features.dims;
    let extra = dims - parts * 3;
    let out_dims = parts + extra;
    let window = |i: usize| (i.saturating_sub(k), (i + k).min(n.saturating_sub(1)));
    let mut data = vec![0.0f32; n * out_dims];
    // Frames are independent: on every core.
    data.par_chunks_exact_mut(out_dims.max(1))
        .enumerate()
        .for_each(|(i, row)| {
            let (a, b) = window(i);
            part_speeds(features, parts, (a, b), &mut row[..parts]);
            row[parts..].copy_from_slice(&features.row(i)[parts * 3..]);
        });
    let filled = if features.filled.is_empty() {
        Vec::new()
    } else {
        (0..n)
            .map(|i| {
                // A part's speed is unknown if any of its samples in the window was
                // filled.
                let (a, b) = window(i);
                let window = (a..=b).fold(0u64, |m, f| m | features.filled_at(f));
                let mut mask = 0u64;
                for p in 0..parts {
                    if window & (0b111 << (p * 3)) != 0 {
                        mask |= 1 << p;
                    }
                }
                for e in 0..extra {
                    if features.filled_at(i) & (1 << (parts * 3 + e)) != 0 {
                        mask |= 1 << (parts + e);
                    }
                }
                mask
            })
            .collect()
    };
    Features {
        rate: features.rate,
        dims: out_dims,
        data,
        filled,
    }
}

/// The speed of each part over the frames `a..=b` into `out`: the least-squares
/// slope over the window, far less noisy than the difference of its two ends.
fn part_speeds(features: &Features, parts: usize, (a, b): (usize, usize), out: &mut [f32]) {
    let centre = (a + b) as f64 / 2.0;
    let mut norm = 0.0f64;
    let mut slope = [0.0f64; MAX_SPEED_DIMS];
    let slope = &mut slope[..parts * 3];
    for f in a..=b {
        let w = f as f64 - centre;
        norm += w * w;
        for (v, x) in slope.iter_mut().zip(&features.row(f)[..parts * 3]) {
            *v += w * f64::from(*x);
        }
    }
    let scale = if norm > 0.0 {
        features.rate.0 / norm
    } else {
        0.0
    };
    for (p, o) in out.iter_mut().enumerate() {
        let d: f64 = (0..3).map(|c| (slope[p * 3 + c] * scale).powi(2)).sum();
        *o = d.sqrt() as f32;
    }
}

/// The most pose dimensions a feature set has (three for each of its parts).
const MAX_SPEED_DIMS: usize = 3 * PARTS.len();

/// The mean over the first `frames` rows of `speeds` ([`speeds`]) of the summed
/// speed of its `parts` (rad/s): how fast she moves there.
pub(crate) fn mean_summed_speed(speeds: &Features, parts: usize, frames: usize) -> f64 {
    let n = frames.min(speeds.frames());
    if n == 0 {
        return 0.0;
    }
    let total: f64 = (0..n)
        .map(|i| {
            speeds.row(i)[..parts]
                .iter()
                .map(|v| f64::from(*v))
                .sum::<f64>()
        })
        .sum();
    total / n as f64
}

/// The mean of the first `frames` rows (the standing pose, at the start of every
/// recording).
pub(crate) fn mean_of_first(features: &Features, frames: usize) -> Vec<f32> {
    let n = frames.min(features.frames()).max(1).min(features.frames());
    let mut mean = vec![0.0f32; features.dims];
    for i in 0..n {
        for (m, v) in mean.iter_mut().zip(features.row(i)) {
            *m += v / n as f32;
        }
    }
    mean
}

/// How much the pose dimensions of the first `frames` rows jitter, as seen through
/// a mean over `smooth` frames either side (the scale a rule measured against the
/// noise reads the pose at): the root mean square deviation of that mean from the
/// mean over [`NOISE_HALF_WINDOW_S`] either side, scaled to the deviation of one
/// frame of white noise (by 1 / (1/n - 1/N) for means over n and N frames, which is
/// N / (N - 1) at `smooth` 0), the marker noise of a still pose without its slow
/// sway. Not the step from one frame to the next: a take played slower by
/// interpolating its frames has its steps shrunk far more than its deviations (two
/// frames between the same two originals barely differ), and a rule measured
/// against the noise then judged the same take at two tempos differently. Nor one
/// frame's deviation alone where the rule reads a mean: the interpolation averages
/// neighbouring samples, so one frame of the slower take jitters less (0.78 of the
/// noise on a dev take at 1.25x) but a mean over a few frames hardly less (0.94),
/// for they share their originals.
pub(crate) fn pose_noise(
    features: &Features,
    set: &FeatureSet,
    frames: usize,
    smooth: usize,
) -> f64 {
    let n = frames.min(features.frames());
    let h = ((NOISE_HALF_WINDOW_S * features.rate.0).round() as usize)
        .max(1)
        .max(smooth + 1);
    let reach = h + smooth;
    if n < 2 * reach + 1 {
        return 0.0;
    }
    let dims = set.parts.len() * 3;
    let (inner, outer) = ((2 * smooth + 1) as f64, (2 * h + 1) as f64);
    let mean = |i: usize, half: usize, d: usize, width: f64| {
        (i - half..=i + half)
            .map(|j| f64::from(features.row(j)[d]))
            .sum::<f64>()
            / width
    };
    let deviations: f64 = (reach..n - reach)
        .map(|i| {
            (0..dims)
                .map(|d| (mean(i, smooth, d, inner) - mean(i, h, d, outer)).powi(2))
                .sum::<f64>()
        })
        .sum();
    (deviations / (n - 2 * reach) as f64 / (1.0 / inner - 1.0 / outer)).sqrt()
}

/// [`pose_noise`] measures deviations from the mean over this much time either side.
const NOISE_HALF_WINDOW_S: f64 = 0.05;

/// The speeds of [`speeds`] are slopes fitted over this much time either side.
pub(crate) const SPEED_HALF_WINDOW_S: f64 = 0.08;

/// How many frames at `rate` the speeds of [`speeds`] are fitted over either side.
pub(crate) fn speed_half_window(rate: Hz) -> usize {
    ((SPEED_HALF_WINDOW_S * rate.0).round() as usize).max(1)
}

/// Linear interpolation over NaN runs of column `d` of row-major `data` (`dims` wide),
/// holding the nearest value at the ends; a column with no value at all becomes zeros.
fn fill_missing(data: &mut [f32], dims: usize, d: usize, marked: &mut [u64]) {
    let bit = if d < 64 { 1u64 << d } else { 0 };
    let rows = data.len() / dims;
    let at = |i: usize| i * dims + d;
    let known: Vec<usize> = (0..rows).filter(|&i| data[at(i)].is_finite()).collect();
    let (Some(&first), Some(&last)) = (known.first(), known.last()) else {
        for i in 0..rows {
            data[at(i)] = 0.0;
        }
        return;
    };
    for i in (0..first).chain(last + 1..rows) {
        let nearest = if i < first { first } else { last };
        data[at(i)] = data[at(nearest)];
        marked[i] |= bit;
    }
    for pair in known.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        for i in a + 1..b {
            let w = (i - a) as f32 / (b - a) as f32;
            data[at(i)] = data[at(a)] + (data[at(b)] - data[at(a)]) * w;
            marked[i] |= bit;
        }
    }
}

/// The body's turning rate (rad/s) and travel velocity in its own frame (body heights
/// per second, left and forward), from the per-frame transforms, for the frames of
/// `range` and from those frames only.
fn body_motion_rates(body: &BodyMotion, range: std::ops::Range<usize>) -> [Vec<f32>; 3] {
    let n = range.len();
    let height = body_height_mm(body).max(1.0);
    let transforms: Vec<_> = body.transforms().skip(range.start).take(n).collect();
    // Frames are independent: on every core.
    let heading: Vec<Option<f32>> = transforms
        .par_iter()
        .map(|t| {
            t.map(|t| {
                // Row 2 of the rotation is the body's front in device coordinates.
                let front = Vec3::from(t.0.matrix3.row(2));
                front.x.atan2(front.z)
            })
        })
        .collect();
    let origin: Vec<Option<Vec3>> = transforms
        .par_iter()
        .map(|t| t.map(|t| Vec3::from(t.0.inverse().translation)))
        .collect();
    let k = ((DERIVATIVE_HALF_WINDOW_S * body.rate.0).round() as usize).max(1);
    let rates: Vec<[f32; 3]> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut rates = [f32::NAN; 3];
            let (a, b) = (i.saturating_sub(k), (i + k).min(n.saturating_sub(1)));
            if b <= a {
                return rates;
            }
            let dt = ((b - a) as f64 / body.rate.0) as f32;
            if let (Some(h0), Some(h1)) = (heading[a], heading[b]) {
                let dh = (h1 - h0 + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                    - std::f32::consts::PI;
                rates[0] = dh / dt;
            }
            if let (Some(o0), Some(o1), Some(t)) = (origin[a], origin[b], transforms[i]) {
                let v = Vec3::from(t.0.matrix3 * glam::Vec3A::from((o1 - o0) / dt)) / height;
                rates[1] = v.x;
                rates[2] = v.z;
            }
            rates
        })
        .collect();
    [0, 1, 2].map(|c| rates.iter().map(|r| r[c]).collect())
}

/// The dancer's size: the median distance from the waist centroid to the head top,
/// which scales travel to body heights whatever the body's size.
pub(crate) fn body_height_mm(body: &BodyMotion) -> f32 {
    let mut d: Vec<f32> = body
        .posture
        .iter()
        .map(|p| p[HeadTop.index()].0.length())
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    if d.is_empty() {
        return 1000.0;
    }
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f32::total_cmp).1
}

/// Activity is measured over this much time either side: long enough to average
/// out marker noise, short enough to place a boundary within a few frames.
const ACTIVITY_HALF_WINDOW_S: f64 = 0.1;

/// Dimensions whose prefix sums [`activity`] holds at once.
const ACTIVITY_BLOCK: usize = 4;

/// How fast the features change at every frame (feature units per second): the
/// distance between the mean features of the windows just after and just before the
/// frame, over the time between their centres. Near the noise floor in a held pose,
/// large inside a furi.
pub(crate) fn activity(features: &Features) -> Vec<f32> {
    let n = features.frames();
    let dims = features.dims;
    let k = ((ACTIVITY_HALF_WINDOW_S * features.rate.0).round() as usize).max(1);
    // A prefix sum per dimension makes every window mean O(1). Dimensions go in
    // blocks, so that the table is read row by row (a strided pass per dimension is a
    // pass over the whole table each) while only a block's sums are held at once; the
    // squares still add up in dimension order.
    let mut sq = vec![0.0f64; n];
    let mut prefix = vec![0.0f64; ACTIVITY_BLOCK * (n + 1)];
    for block in (0..dims).step_by(ACTIVITY_BLOCK) {
        let width = ACTIVITY_BLOCK.min(dims - block);
        for i in 0..n {
            let row = &features.data[i * dims + block..i * dims + block + width];
            for (j, &v) in row.iter().enumerate() {
                let p = &mut prefix[j * (n + 1)..(j + 1) * (n + 1)];
                p[i + 1] = p[i] + f64::from(v);
            }
        }
        for (i, acc) in sq.iter_mut().enumerate() {
            let (a, b) = (i.saturating_sub(k), (i + k + 1).min(n));
            if i > a && b > i + 1 {
                for j in 0..width {
                    let p = &prefix[j * (n + 1)..(j + 1) * (n + 1)];
                    let before = (p[i] - p[a]) / (i - a) as f64;
                    let after = (p[b] - p[i + 1]) / (b - i - 1) as f64;
                    *acc += (after - before).powi(2);
                }
            }
        }
    }
    sq.iter()
        .enumerate()
        .map(|(i, &d2)| {
            let (a, b) = (i.saturating_sub(k), (i + k + 1).min(n));
            if i <= a || b <= i + 1 {
                return 0.0;
            }
            // Windows [a, i) and [i+1, b): their centres are (b + i)/2 - (a + i)/2 apart.
            let dt = ((b + i) as f64 / 2.0 - (a + i) as f64 / 2.0) / features.rate.0;
            (d2.sqrt() / dt) as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_interpolates_and_holds() {
        // Column 1 of two; column 0 is left alone.
        let column = [f32::NAN, 1.0, f32::NAN, f32::NAN, 4.0, f32::NAN];
        let mut data: Vec<f32> = column.iter().flat_map(|&v| [7.0, v]).collect();
        let mut marked = vec![0u64; 6];
        fill_missing(&mut data, 2, 1, &mut marked);
        let filled: Vec<f32> = data.iter().skip(1).step_by(2).copied().collect();
        assert_eq!(filled, vec![1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
        assert!(data.iter().step_by(2).all(|&v| v == 7.0));
        assert_eq!(marked, vec![2, 0, 2, 2, 0, 2]);
        let mut empty = vec![f32::NAN; 3];
        fill_missing(&mut empty, 1, 0, &mut marked);
        assert_eq!(empty, vec![0.0; 3]);
    }

    #[test]
    fn a_still_pose_played_slower_keeps_its_noise() {
        // One part (three dimensions) of white noise, 0.5 s at 120 Hz, and the same
        // played 1.25 times slower by interpolating between its frames.
        let set = FeatureSet {
            parts: vec![0],
            motion: false,
        };
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut noise = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let frames = 60;
        let data: Vec<f32> = (0..frames * 3).map(|_| noise() as f32).collect();
        let slower: Vec<f32> = (0..(frames as f64 * 1.25) as usize - 1)
            .flat_map(|i| {
                let x = i as f64 / 1.25;
                let (a, w) = (x.floor() as usize, (x - x.floor()) as f32);
                let data = &data;
                (0..3).map(move |d| data[a * 3 + d] * (1.0 - w) + data[(a + 1) * 3 + d] * w)
            })
            .collect();
        let of = |data: &[f32], smooth: usize| {
            let f = Features {
                rate: Hz(120.0),
                dims: 3,
                data: data.to_vec(),
                filled: Vec::new(),
            };
            let n = f.frames();
            pose_noise(&f, &set, n, smooth)
        };
        let step = |data: &[f32]| {
            let rows: Vec<&[f32]> = data.chunks_exact(3).collect();
            let sum: f64 = rows
                .windows(2)
                .map(|w| {
                    (0..3)
                        .map(|d| f64::from(w[1][d] - w[0][d]).powi(2))
                        .sum::<f64>()
                })
                .sum();
            (sum / (rows.len() - 1) as f64 / 2.0).sqrt()
        };
        let (steps_before, steps_after) = (step(&data), step(&slower));
        let (before, after) = (of(&data, 0), of(&slower, 0));
        let (seen_before, seen_after) = (of(&data, 2), of(&slower, 2));
        // Either way the white noise's own deviation (uniform over a unit: sqrt(3 /
        // 12) over three dimensions), to the estimate's own spread over 60 frames.
        for estimate in [before, seen_before] {
            assert!((estimate / 0.5 - 1.0).abs() < 0.15, "{estimate}");
        }
        // Through a mean over two frames either side (the pass's at 120 Hz) the
        // slower take hardly differs: its neighbouring frames share their originals.
        assert!(
            (seen_after / seen_before - 1.0).abs() < 0.05,
            "{seen_before} -> {seen_after}"
        );
        // One frame of it jitters less: the interpolation averages neighbouring
        // samples, so a little is lost; the step from frame to frame loses far more.
        assert!(
            after > 0.75 * before && after < 1.05 * before,
            "{before} -> {after}"
        );
        assert!(
            steps_after < 0.75 * steps_before,
            "{steps_before} -> {steps_after}"
        );
    }

    #[test]
    fn decimation_averages_blocks() {
        let f = Features {
            rate: Hz(120.0),
            dims: 1,
            data: (0..9).map(|i| i as f32).collect(),
            filled: Vec::new(),
        };
        let d = f.decimated(4);
        assert_eq!(d.rate, Hz(30.0));
        assert_eq!(d.data, vec![1.5, 5.5]);
    }

    #[test]
    fn resampling_keeps_a_linear_ramp() {
        let f = Features {
            rate: Hz(60.0),
            dims: 1,
            data: (0..61).map(|i| i as f32).collect(),
            filled: Vec::new(),
        };
        let r = f.resampled(Hz(120.0));
        assert_eq!(r.frames(), 121);
        assert!((r.row(1)[0] - 0.5).abs() < 1e-6);
        assert!((r.row(120)[0] - 60.0).abs() < 1e-4);
    }
}
