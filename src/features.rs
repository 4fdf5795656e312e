//! Matching features: what the matcher compares frame by frame.
//!
//! They must not depend on where in the room the dancer stands, which way they face,
//! or their body size (METHOD.md section 3): so they are unit directions of bone
//! segments and triangle normals in the corrected body frame of the same frame
//! (posture coordinates), plus the body's own turning rate and its travel velocity
//! expressed in its own frame and in body heights per second. None of them depends on
//! an anchor frame, so one pass of the kernel serves every candidate start.

use crate::angles::{direction, triangle_normal};
use crate::body_frame::{BodyMotion, BodyPos};
use crate::marker_set::Role;
use crate::units::{Frame, Hz};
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
    /// Frames whose features were interpolated over missing markers.
    pub interpolated: usize,
}

impl Features {
    pub fn frames(&self) -> usize {
        self.data.len().checked_div(self.dims).unwrap_or(0)
    }

    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.dims..(i + 1) * self.dims]
    }

    pub fn series(&self) -> crate::matching::Series<'_> {
        crate::matching::Series::new(&self.data, self.dims)
    }

    /// The frames in `range`.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Features {
        let end = range.end.min(self.frames());
        let start = range.start.min(end);
        Features {
            rate: self.rate,
            dims: self.dims,
            data: self.data[start * self.dims..end * self.dims].to_vec(),
            interpolated: 0,
        }
    }

    /// Every `factor` frames averaged into one (a box filter, so that the coarse series
    /// does not alias), at `rate / factor`.
    pub fn decimated(&self, factor: usize) -> Features {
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
            interpolated: self.interpolated,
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
        let mut data = Vec::with_capacity(out_frames * self.dims);
        for f in 0..out_frames {
            let t = f as f64 / rate.0 * self.rate.0;
            let i = (t.floor() as usize).min(n - 2);
            let w = (t - i as f64).clamp(0.0, 1.0) as f32;
            let (a, b) = (self.row(i), self.row(i + 1));
            data.extend(a.iter().zip(b).map(|(x, y)| x + (y - x) * w));
        }
        Features {
            rate,
            dims: self.dims,
            data,
            interpolated: self.interpolated,
        }
    }
}

/// Computes the features of a body motion.
pub fn compute(body: &BodyMotion, set: &FeatureSet) -> Features {
    let frames = body.frame_count();
    let dims = set.dims();
    // Row-major from the start: a column-major copy as well would double the peak.
    let mut data = vec![f32::NAN; frames * dims];
    if dims == 0 {
        return Features {
            rate: body.rate,
            dims,
            data,
            interpolated: 0,
        };
    }
    // Frames are independent: on every core.
    data.par_chunks_exact_mut(dims)
        .zip(&body.posture)
        .for_each(|(row, posture)| {
            for (p, &part) in set.parts.iter().enumerate() {
                let v = PARTS[part].1.measure(posture).unwrap_or(Vec3::NAN);
                row[p * 3..p * 3 + 3].copy_from_slice(&v.to_array());
            }
        });
    if set.motion {
        let [yaw, vx, vz] = body_motion_rates(body);
        let base = set.parts.len() * 3;
        for (f, row) in data.chunks_exact_mut(dims).enumerate() {
            row[base] = yaw[f] * YAW_RATE_WEIGHT;
            row[base + 1] = vx[f] * TRAVEL_WEIGHT;
            row[base + 2] = vz[f] * TRAVEL_WEIGHT;
        }
    }
    let mut interpolated = vec![false; frames];
    // One pass finds the columns with a gap; only those are walked (a strided walk
    // per column is a pass over the whole table each).
    let mut has_gap = vec![false; dims];
    for row in data.chunks_exact(dims) {
        for (gap, v) in has_gap.iter_mut().zip(row) {
            *gap |= !v.is_finite();
        }
    }
    for d in (0..dims).filter(|&d| has_gap[d]) {
        fill_missing(&mut data, dims, d, &mut interpolated);
    }
    Features {
        rate: body.rate,
        dims,
        data,
        interpolated: interpolated.iter().filter(|&&b| b).count(),
    }
}

/// Linear interpolation over NaN runs of column `d` of row-major `data` (`dims` wide),
/// holding the nearest value at the ends; a column with no value at all becomes zeros.
fn fill_missing(data: &mut [f32], dims: usize, d: usize, marked: &mut [bool]) {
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
        marked[i] = true;
    }
    for pair in known.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        for i in a + 1..b {
            let w = (i - a) as f32 / (b - a) as f32;
            data[at(i)] = data[at(a)] + (data[at(b)] - data[at(a)]) * w;
            marked[i] = true;
        }
    }
}

/// The body's turning rate (rad/s) and travel velocity in its own frame (body heights
/// per second, left and forward), from the per-frame transforms.
fn body_motion_rates(body: &BodyMotion) -> [Vec<f32>; 3] {
    let n = body.frame_count();
    let height = body_height_mm(body).max(1.0);
    let heading: Vec<Option<f32>> = body
        .transforms()
        .map(|t| {
            t.map(|t| {
                // Row 2 of the rotation is the body's front in device coordinates.
                let front = Vec3::from(t.0.matrix3.row(2));
                front.x.atan2(front.z)
            })
        })
        .collect();
    let origin: Vec<Option<Vec3>> = body
        .transforms()
        .map(|t| t.map(|t| Vec3::from(t.0.inverse().translation)))
        .collect();
    let k = ((DERIVATIVE_HALF_WINDOW_S * body.rate.0).round() as usize).max(1);
    let mut yaw = vec![f32::NAN; n];
    let mut vx = vec![f32::NAN; n];
    let mut vz = vec![f32::NAN; n];
    for i in 0..n {
        let (a, b) = (i.saturating_sub(k), (i + k).min(n - 1));
        if b <= a {
            continue;
        }
        let dt = ((b - a) as f64 / body.rate.0) as f32;
        if let (Some(h0), Some(h1)) = (heading[a], heading[b]) {
            let dh = (h1 - h0 + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                - std::f32::consts::PI;
            yaw[i] = dh / dt;
        }
        if let (Some(o0), Some(o1), Some(t)) = (origin[a], origin[b], body.transform(Frame(i))) {
            let v = Vec3::from(t.0.matrix3 * glam::Vec3A::from((o1 - o0) / dt)) / height;
            vx[i] = v.x;
            vz[i] = v.z;
        }
    }
    [yaw, vx, vz]
}

/// The dancer's size: the median distance from the waist centroid to the head top,
/// which scales travel to body heights whatever the body's size.
pub fn body_height_mm(body: &BodyMotion) -> f32 {
    let mut d: Vec<f32> = body
        .posture
        .iter()
        .map(|p| p[HeadTop.index()].0.length())
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    if d.is_empty() {
        return 1000.0;
    }
    d.sort_by(f32::total_cmp);
    d[d.len() / 2]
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
pub fn activity(features: &Features) -> Vec<f32> {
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

/// The activity of a held pose: the median over the standing pose at the start.
pub fn noise_floor(activity: &[f32], standing: crate::units::Frames) -> f32 {
    let end = standing.0.min(activity.len());
    let mut held: Vec<f32> = activity[..end]
        .iter()
        .copied()
        .filter(|a| a.is_finite())
        .collect();
    if held.is_empty() {
        return 0.0;
    }
    let mid = held.len() / 2;
    *held.select_nth_unstable_by(mid, f32::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_interpolates_and_holds() {
        // Column 1 of two; column 0 is left alone.
        let column = [f32::NAN, 1.0, f32::NAN, f32::NAN, 4.0, f32::NAN];
        let mut data: Vec<f32> = column.iter().flat_map(|&v| [7.0, v]).collect();
        let mut marked = vec![false; 6];
        fill_missing(&mut data, 2, 1, &mut marked);
        let filled: Vec<f32> = data.iter().skip(1).step_by(2).copied().collect();
        assert_eq!(filled, vec![1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
        assert!(data.iter().step_by(2).all(|&v| v == 7.0));
        assert_eq!(marked, vec![true, false, true, true, false, true]);
        let mut empty = vec![f32::NAN; 3];
        fill_missing(&mut empty, 1, 0, &mut marked);
        assert_eq!(empty, vec![0.0; 3]);
    }

    #[test]
    fn decimation_averages_blocks() {
        let f = Features {
            rate: Hz(120.0),
            dims: 1,
            data: (0..9).map(|i| i as f32).collect(),
            interpolated: 0,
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
            interpolated: 0,
        };
        let r = f.resampled(Hz(120.0));
        assert_eq!(r.frames(), 121);
        assert!((r.row(1)[0] - 0.5).abs() < 1e-6);
        assert!((r.row(120)[0] - 60.0).abs() < 1e-4);
    }
}
