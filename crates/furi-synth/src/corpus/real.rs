//! Real motion cut into phrases: the evaluation corpus's cases that no generator made.
//!
//! A real take (a dance, a whole-body inertial-suit take, a tennis serve) is cut into
//! contiguous phrases, at arbitrary points or near minima of its speed. The teacher's
//! file of each phrase is either the take from its start to a second after the phrase
//! ("prefix", the span in story.toml), or the take's first second spliced to the
//! phrase and its last pose held for a second ("splice": the pose jumps at the splice,
//! as it does where a file was cut and joined). The student is the whole take played
//! with a tempo that changes smoothly (0.75-1.33, also inside a phrase), turned about
//! the vertical, moved, resampled at another rate and with marker noise and short
//! occlusions. The truth follows from the construction.
//!
//! Every file is written with the paper's labels (the roles of the take's marker set,
//! virtual markers as their means), y up, so that one capture folder can hold takes of
//! different marker sets.

use crate::rng::Rng;
use furi_core::compare::truth::round6;
use furi_core::error::Error;
use furi_core::read::marker_set::{MarkerSet, Role, presets};
use furi_core::read::prepare::Options;
use furi_core::read::readers;
use furi_core::read::{gaps, vertical};
use furi_core::recording::{Format, Recording, SourceMeta};
use furi_core::units::{Frame, FrameSpan, Hz, Seconds};
use glam::{Mat3, Vec3};
use std::path::Path;

/// A real take the corpus cuts phrases from.
#[derive(Clone, Copy, Debug)]
pub struct RealTake {
    /// File name in the real-data folder.
    pub file: &'static str,
    /// The marker set that gives the file's markers their roles.
    pub markers: Markers,
    /// The short name stories are named by.
    pub name: &'static str,
}

/// A marker set by preset name, or as the text of a marker-set TOML file.
#[derive(Clone, Copy, Debug)]
pub enum Markers {
    Preset(&'static str),
    Toml(&'static str),
}

/// The Phoenix dance names no landmark: its channels were identified by hand (the
/// file says how), and the corpus carries that mapping within.
const PHOENIX_MARKERS: &str =
    include_str!("../../../../tests/fixtures/phoenix_dance1_markers.toml");

pub const XSENS: RealTake = RealTake {
    file: "xsens_mvn_real.c3d",
    markers: Markers::Preset("xsens-mvn"),
    name: "xsens",
};
pub const PHOENIX: RealTake = RealTake {
    file: "phoenix_dance1.c3d",
    markers: Markers::Toml(PHOENIX_MARKERS),
    name: "phoenix",
};
pub const TENNIS: RealTake = RealTake {
    file: "motive22_tennis_serve.c3d",
    markers: Markers::Preset("plug-in-gait"),
    name: "tennis",
};

/// A take's role positions in the method's device frame (y up, mm), gaps filled.
#[derive(Clone, Debug)]
pub struct RealMotion {
    pub rate: Hz,
    /// Per frame, the position of each role (NaN where the role is missing).
    pub points: Vec<[Vec3; Role::COUNT]>,
}

impl RealMotion {
    pub fn duration(&self) -> f64 {
        (self.points.len().saturating_sub(1)) as f64 / self.rate.0
    }

    /// The roles at take time `t`, linearly interpolated (NaN next to a missing sample).
    fn at(&self, t: f64) -> [Vec3; Role::COUNT] {
        let x = (t * self.rate.0).clamp(0.0, (self.points.len() - 1) as f64);
        let i = (x.floor() as usize).min(self.points.len().saturating_sub(2));
        let w = (x - i as f64) as f32;
        let (a, b) = (
            &self.points[i],
            &self.points[(i + 1).min(self.points.len() - 1)],
        );
        std::array::from_fn(|r| a[r] + (b[r] - a[r]) * w)
    }

    /// How fast the body moves at each frame: the mean speed of its roles, mm/s.
    fn speed(&self) -> Vec<f64> {
        let n = self.points.len();
        (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(2), (i + 2).min(n - 1));
                let dt = (b - a).max(1) as f64 / self.rate.0;
                let (sum, count) = (0..Role::COUNT)
                    .map(|r| (self.points[b][r] - self.points[a][r]).length())
                    .filter(|d| d.is_finite())
                    .fold((0.0, 0), |(s, c), d| (s + f64::from(d), c + 1));
                if count == 0 {
                    0.0
                } else {
                    sum / count as f64 / dt
                }
            })
            .collect()
    }
}

/// Reads a real take and turns it to y up with its gaps filled, as furi's own
/// preparation does.
pub fn load(dir: &Path, take: &RealTake) -> Result<RealMotion, Error> {
    let path = dir.join(take.file);
    let mut recording = readers::read_path(&path)?;
    let fail = |e| Error::analysis(&path, e);
    let set = marker_set(take.markers).map_err(|m| Error::config(&path, m))?;
    let resolved = set.resolve(recording.labels()).map_err(fail)?;
    let options = Options::default();
    let standing = FrameSpan::new(
        Frame(0),
        Frame(recording.rate().frames_in(options.standing).0.max(1)),
    );
    let up = vertical::detect_up(&recording, &resolved, standing)
        .map_err(fail)?
        .up;
    let clusters = presets::rigid_clusters(recording.labels());
    let max_gap = recording.rate().frames_in(options.max_gap);
    gaps::fill(&mut recording, max_gap, &clusters);
    let recording = recording.to_y_up(up);
    let roles = resolved.extract(&recording);
    Ok(RealMotion {
        rate: roles.rate,
        points: roles.points,
    })
}

fn marker_set(markers: Markers) -> Result<MarkerSet, String> {
    match markers {
        Markers::Toml(text) => MarkerSet::from_toml(text).map_err(|e| e.to_string()),
        Markers::Preset(name) => presets::by_name(name),
    }
}

/// The roles a file of the corpus carries, by the paper's numbers.
fn written_roles(motion: &RealMotion) -> Vec<Role> {
    Role::ALL
        .into_iter()
        .filter(|r| motion.points.iter().any(|p| p[r.index()].is_finite()))
        .collect()
}

/// A recording with the paper's labels from role positions per frame.
fn paper_recording(
    rate: Hz,
    roles: &[Role],
    frames: &[[Vec3; Role::COUNT]],
) -> Result<Recording, String> {
    let labels = roles.iter().map(|r| r.paper_number().to_string()).collect();
    let positions = frames
        .iter()
        .flat_map(|f| roles.iter().map(|r| f[r.index()]))
        .collect();
    let mut meta = SourceMeta::new(Format::NativeCsv);
    meta.producer = Some("furi make-corpus".into());
    meta.first_frame = 0;
    Recording::new(rate, labels, positions, meta).map_err(|e| e.to_string())
}

/// A turn about the vertical and a move on the floor, as a room would place a take.
#[derive(Clone, Copy, Debug)]
struct Placement {
    turn: Mat3,
    offset: Vec3,
}

impl Placement {
    fn random(rng: &mut Rng) -> Placement {
        Placement {
            turn: Mat3::from_rotation_y(rng.range(-180.0, 180.0).to_radians() as f32),
            offset: Vec3::new(
                rng.symmetric(1200.0) as f32,
                0.0,
                rng.symmetric(1200.0) as f32,
            ),
        }
    }

    fn apply(&self, frame: &mut [Vec3; Role::COUNT], noise_mm: f64, rng: &mut Rng) {
        for p in frame.iter_mut().filter(|p| p.is_finite()) {
            let jitter = Vec3::new(
                rng.gaussian() as f32,
                rng.gaussian() as f32,
                rng.gaussian() as f32,
            ) * noise_mm as f32;
            *p = self.turn * *p + self.offset + jitter;
        }
    }
}

/// A smooth time warp of a take: student seconds per take second, between 0.75 and
/// 1.33, drifting slowly (periods of 4-12 s) and changing inside a phrase (1.5-4 s).
struct Warp {
    /// Student time at take times `k * step`.
    student_at: Vec<f64>,
    step: f64,
}

impl Warp {
    fn random(rng: &mut Rng, take_duration: f64) -> Warp {
        let base = rng.range(0.8, 1.25_f64).ln();
        let slow = (
            rng.range(0.05, 0.15),
            rng.range(4.0, 12.0),
            rng.range(0.0, 6.3),
        );
        let fast = (
            rng.range(0.03, 0.12),
            rng.range(1.5, 4.0),
            rng.range(0.0, 6.3),
        );
        let step = 1e-3;
        let n = (take_duration / step).ceil() as usize + 2;
        let mut student_at = Vec::with_capacity(n);
        let mut s = 0.0;
        for k in 0..n {
            student_at.push(s);
            let t = k as f64 * step;
            let wave =
                |(a, p, phase): (f64, f64, f64)| a * (std::f64::consts::TAU * t / p + phase).sin();
            let factor = (base + wave(slow) + wave(fast)).exp().clamp(0.75, 1.33);
            s += factor * step;
        }
        Warp { student_at, step }
    }

    /// Student time of take time `t`.
    fn student(&self, t: f64) -> f64 {
        let x = (t / self.step).max(0.0);
        let i = (x.floor() as usize).min(self.student_at.len() - 2);
        let w = x - i as f64;
        self.student_at[i] + (self.student_at[i + 1] - self.student_at[i]) * w
    }

    /// Take time of student time `s`.
    fn take(&self, s: f64) -> f64 {
        let i = self
            .student_at
            .partition_point(|&v| v <= s)
            .clamp(1, self.student_at.len() - 1);
        let (a, b) = (self.student_at[i - 1], self.student_at[i]);
        let w = if b > a { (s - a) / (b - a) } else { 0.0 };
        ((i - 1) as f64 + w.clamp(0.0, 1.0)) * self.step
    }
}

/// How a real case's teacher files are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TeacherCut {
    /// The take from its start to a second after the phrase; the span in story.toml.
    Prefix,
    /// The take's first second, the phrase, its last pose held for a second.
    Splice,
}

/// One teacher file of a real case.
pub struct RealTeacher {
    pub name: String,
    pub recording: Recording,
    /// The phrase in the file, seconds from its first frame.
    pub start_s: f64,
    pub end_s: f64,
}

/// One real case: a story of phrases and one student session dancing them all.
pub struct RealCase {
    pub story: String,
    pub teachers: Vec<RealTeacher>,
    pub session: Recording,
    /// (name, start, end) of each phrase in the session, seconds.
    pub truth: Vec<(String, f64, f64)>,
    pub cut: TeacherCut,
}

/// Phrase boundaries in take frames: contiguous phrases of 2-6 s (shorter in a short
/// take) from 1-2 s into the
/// take, cut at arbitrary frames or (if `at_rest`) at the slowest frame within 0.4 s
/// of one, leaving at least 1.5 s of the take after the last.
fn cut_points(rng: &mut Rng, motion: &RealMotion, at_rest: bool, most: usize) -> Vec<usize> {
    let rate = motion.rate.0;
    let speed = motion.speed();
    let last = motion.points.len().saturating_sub((1.5 * rate) as usize);
    let snap = |f: usize| -> usize {
        if !at_rest {
            return f;
        }
        let w = (0.4 * rate) as usize;
        let range = f.saturating_sub(w)..(f + w + 1).min(speed.len());
        range
            .min_by(|&a, &b| speed[a].total_cmp(&speed[b]))
            .unwrap_or(f)
    };
    let mut cuts = vec![snap((rng.range(1.0, 2.0) * rate) as usize)];
    // A short take gets shorter phrases, so that it still holds two.
    let room = last.saturating_sub(cuts[0]) as f64 / rate;
    let longest = (room / 2.0).min(6.0);
    let shortest = (0.6 * longest).min(2.0);
    while cuts.len() <= most {
        let next = snap(cuts[cuts.len() - 1] + (rng.range(shortest, longest) * rate) as usize);
        if next >= last || next <= cuts[cuts.len() - 1] + rate as usize {
            break;
        }
        cuts.push(next);
    }
    cuts
}

/// Builds one real case from a loaded take.
pub fn make_case(
    motion: &RealMotion,
    take: &RealTake,
    index: usize,
    seed: u64,
) -> Result<RealCase, String> {
    let mut rng = Rng::derive(seed, &format!("real {} {index}", take.name));
    let cut = if rng.chance(0.5) {
        TeacherCut::Prefix
    } else {
        TeacherCut::Splice
    };
    let at_rest = rng.chance(0.5);
    let cuts = cut_points(&mut rng, motion, at_rest, 5);
    if cuts.len() < 3 {
        return Err(format!("{}: too short for two phrases", take.file));
    }
    let roles = written_roles(motion);
    let rate = motion.rate;
    let story = format!("real_{}_{index}", take.name);
    let mut teachers = Vec::new();
    for (k, pair) in cuts.windows(2).enumerate() {
        let (a, b) = (pair[0], pair[1]);
        let name = format!("{:02}_{}", k + 1, take.name);
        let second = rate.0.round() as usize;
        let (mut frames, start_s, end_s): (Vec<[Vec3; Role::COUNT]>, f64, f64) = match cut {
            TeacherCut::Prefix => {
                let end = (b + second + 1).min(motion.points.len());
                (
                    motion.points[..end].to_vec(),
                    a as f64 / rate.0,
                    b as f64 / rate.0,
                )
            }
            TeacherCut::Splice => {
                let mut f = motion.points[..second].to_vec();
                f.extend_from_slice(&motion.points[a..=b]);
                f.extend(std::iter::repeat_n(motion.points[b], second));
                (f, second as f64 / rate.0, (second + b - a) as f64 / rate.0)
            }
        };
        let placement = Placement::random(&mut rng);
        let mut noise = Rng::derive(rng.next_u64(), "teacher noise");
        for f in &mut frames {
            placement.apply(f, 0.3, &mut noise);
        }
        teachers.push(RealTeacher {
            name,
            recording: paper_recording(rate, &roles, &frames)?,
            start_s: round6(start_s),
            end_s: round6(end_s),
        });
    }
    let warp = Warp::random(&mut rng, motion.duration());
    let student_rate = Hz([60.0, 100.0, 120.0, rate.0][rng.below(4)]);
    let student_frames = (warp.student(motion.duration()) * student_rate.0).floor() as usize;
    let placement = Placement::random(&mut rng);
    let noise_mm = rng.range(0.3, 1.0);
    let mut noise = Rng::derive(rng.next_u64(), "student noise");
    let mut frames: Vec<[Vec3; Role::COUNT]> = (0..student_frames)
        .map(|j| {
            let mut f = motion.at(warp.take(j as f64 / student_rate.0));
            placement.apply(&mut f, noise_mm, &mut noise);
            f
        })
        .collect();
    occlude(&mut frames, &roles, student_rate, &mut rng);
    let truth = cuts
        .windows(2)
        .enumerate()
        .map(|(k, pair)| {
            (
                format!("{:02}_{}", k + 1, take.name),
                round6(warp.student(pair[0] as f64 / rate.0)),
                round6(warp.student(pair[1] as f64 / rate.0)),
            )
        })
        .collect();
    Ok(RealCase {
        story,
        teachers,
        session: paper_recording(student_rate, &roles, &frames)?,
        truth,
        cut,
    })
}

/// Three to six short occlusions (0.03-0.2 s) on random roles after the first second.
fn occlude(frames: &mut [[Vec3; Role::COUNT]], roles: &[Role], rate: Hz, rng: &mut Rng) {
    let n = frames.len();
    let first = rate.frames_in(Seconds(1.0)).0;
    if n <= first + 20 || roles.is_empty() {
        return;
    }
    for _ in 0..3 + rng.below(4) {
        let role = roles[rng.below(roles.len())];
        let len = ((rng.range(0.03, 0.2) * rate.0) as usize).max(1);
        let start = first + rng.below(n - first - len);
        for f in &mut frames[start..start + len] {
            f[role.index()] = Vec3::NAN;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_warp_and_its_inverse_agree_and_stay_in_the_tempo_band() {
        let warp = Warp::random(&mut Rng::new(5), 30.0);
        for k in 0..300 {
            let t = k as f64 * 0.1;
            let s = warp.student(t);
            assert!((warp.take(s) - t).abs() < 1e-6, "{t} {s}");
        }
        for w in warp.student_at.windows(2) {
            let factor = (w[1] - w[0]) / warp.step;
            assert!((0.75 - 1e-9..=1.33 + 1e-9).contains(&factor), "{factor}");
        }
    }
}
