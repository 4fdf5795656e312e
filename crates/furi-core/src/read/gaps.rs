//! Gap filling of marker trajectories (occlusions), in file coordinates.
//!
//! Three steps, in this order, for every marker:
//! 1. Rigid body: a marker of a rigid cluster (pelvis, head; see
//!    [`crate::read::marker_set::presets::rigid_clusters`]) that is missing where three other
//!    markers of its cluster are seen is put back where it sits relative to those three
//!    in the nearest frames before and after the gap where all four were seen (blended
//!    across the gap by time, so it joins both ends). Exact for a rigid cluster, however
//!    long the gap; only originally seen samples are used.
//! 2. Cubic spline: what is still missing, in gaps of at most `max_gap` frames with
//!    samples on both sides, is interpolated by a natural cubic spline through four
//!    samples on each side.
//! 3. Everything else (longer gaps, gaps at the very start or end, which are never
//!    extrapolated) stays missing and is reported.

use crate::recording::Recording;
use crate::report::GapNote;
use crate::units::{Frame, FrameSpan, Frames};
use glam::{DVec3, Vec3};

/// Samples the spline takes on each side of a gap.
const SPLINE_SIDE_KNOTS: usize = 4;

/// Three markers whose triangle is this flat (sine of its sharpest angle at the first
/// marker) do not fix a frame.
const MIN_TRIANGLE_SINE: f64 = 0.05;

/// Why a missing stretch was left missing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unfilled {
    /// Longer than the spline's limit and not (wholly) fillable from a cluster.
    TooLong,
    /// At the start of the take: no sample before it.
    AtStart,
    /// At the end of the take: no sample after it.
    AtEnd,
    /// The marker is never seen.
    NeverSeen,
}

impl Unfilled {
    pub fn describe(self) -> &'static str {
        match self {
            Unfilled::TooLong => "too long to interpolate",
            Unfilled::AtStart => "at the start of the take",
            Unfilled::AtEnd => "at the end of the take",
            Unfilled::NeverSeen => "never seen",
        }
    }
}

/// What gap filling did for one marker.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MarkerGaps {
    pub marker: usize,
    pub label: String,
    /// Missing samples before filling.
    pub missing: usize,
    /// Samples filled from the marker's rigid cluster.
    pub rigid: usize,
    /// Samples filled by the cubic spline.
    pub spline: usize,
    /// Stretches still missing, with why.
    pub unfilled: Vec<(FrameSpan, Unfilled)>,
    /// The stretches missing before filling (for the share of each furi filled).
    pub runs: Vec<FrameSpan>,
    /// The stretches filled from the rigid cluster (the rest of `runs` that is not
    /// `unfilled` was filled by the spline).
    pub rigid_runs: Vec<FrameSpan>,
}

impl MarkerGaps {
    pub fn unfilled_frames(&self) -> usize {
        self.unfilled.iter().map(|(span, _)| span.len().0).sum()
    }

    pub fn filled(&self) -> usize {
        self.rigid + self.spline
    }

    /// How the marker was filled: "rigid body", "spline", "rigid body + spline" or "none".
    pub fn method(&self) -> &'static str {
        method_of(self.rigid > 0, self.spline > 0)
    }

    /// The report's per-marker entry.
    pub fn note(&self) -> GapNote {
        GapNote {
            marker: self.label.clone(),
            filled: self.filled(),
            unfilled_frames: self.unfilled_frames(),
            method: self.method().to_string(),
            gaps: self.runs.iter().map(|s| [s.start.0, s.end.0]).collect(),
            unfilled: self
                .unfilled
                .iter()
                .map(|(s, _)| [s.start.0, s.end.0])
                .collect(),
            rigid: self
                .rigid_runs
                .iter()
                .map(|s| [s.start.0, s.end.0])
                .collect(),
        }
    }
}

/// Fills what can be filled (see the module comment) and returns one entry per
/// marker that had missing samples, in marker order. `clusters` are groups of marker
/// indices on one rigid segment; indices out of range are ignored.
pub fn fill_gaps(
    recording: &mut Recording,
    max_gap: Frames,
    clusters: &[Vec<usize>],
) -> Vec<MarkerGaps> {
    let markers = recording.marker_count();
    let missing = missing_counts(recording);
    if missing.iter().all(|&n| n == 0) {
        return Vec::new();
    }
    // Only the markers with gaps get a mask or a copy of their trajectory: a whole
    // copy of the recording would be the peak of a session's memory.
    let seen: Vec<Option<Vec<bool>>> = (0..markers)
        .map(|m| (missing[m] > 0).then(|| seen_mask(recording, m)))
        .collect();
    let mut reports: Vec<MarkerGaps> = (0..markers)
        .map(|m| MarkerGaps {
            marker: m,
            label: recording.labels().get(m).cloned().unwrap_or_default(),
            missing: missing[m],
            rigid: 0,
            spline: 0,
            unfilled: Vec::new(),
            runs: if missing[m] > 0 {
                missing_runs(&recording.trajectory(m))
            } else {
                Vec::new()
            },
            rigid_runs: Vec::new(),
        })
        .collect();

    for cluster in clusters {
        let members: Vec<usize> = unique_in_range(cluster, markers);
        if members.len() < 4 {
            continue;
        }
        for &m in &members {
            if reports[m].missing == 0 {
                continue;
            }
            let others: Vec<usize> = members.iter().copied().filter(|&o| o != m).collect();
            let filled = rigid_fill(m, &others, recording, &seen);
            if filled.is_empty() {
                continue;
            }
            let mut trajectory = recording.trajectory(m);
            for &(f, p) in &filled {
                trajectory[f] = p;
            }
            recording.set_trajectory(m, &trajectory);
            reports[m].rigid += filled.len();
            reports[m].rigid_runs = frame_runs(filled.iter().map(|&(f, _)| f));
        }
    }

    for (m, report) in reports.iter_mut().enumerate() {
        if report.missing == 0 {
            continue;
        }
        let mut trajectory = recording.trajectory(m);
        let (filled, unfilled) = spline_fill(&mut trajectory, max_gap);
        report.spline = filled;
        report.unfilled = unfilled;
        recording.set_trajectory(m, &trajectory);
    }
    reports.retain(|r| r.missing > 0);
    reports
}

fn missing_counts(recording: &Recording) -> Vec<usize> {
    let markers = recording.marker_count();
    let mut counts = vec![0; markers];
    if markers == 0 {
        return counts;
    }
    for frame in recording.positions().chunks_exact(markers) {
        for (count, p) in counts.iter_mut().zip(frame) {
            *count += usize::from(!p.is_finite());
        }
    }
    counts
}

fn seen_mask(recording: &Recording, marker: usize) -> Vec<bool> {
    let markers = recording.marker_count();
    recording
        .positions()
        .chunks_exact(markers)
        .map(|frame| frame[marker].is_finite())
        .collect()
}

/// [`fill_gaps`] as the report's notes.
pub fn fill(recording: &mut Recording, max_gap: Frames, clusters: &[Vec<usize>]) -> Vec<GapNote> {
    fill_gaps(recording, max_gap, clusters)
        .iter()
        .map(MarkerGaps::note)
        .collect()
}

/// Counts the frames `runs` of a marker's note as filled from its rigid cluster where
/// the note had them still missing (a waist marker the body put back from the other
/// two, [`crate::body::waist_fill`]): its angles there are then weighed as filled,
/// not left out as missing.
pub(crate) fn note_cluster_fill(note: &mut GapNote, runs: &[FrameSpan]) {
    let spline = note.filled - note.rigid.iter().map(|[a, b]| b - a).sum::<usize>();
    let mut unfilled = Vec::with_capacity(note.unfilled.len());
    for &[u0, u1] in &note.unfilled {
        let mut from = u0;
        for run in runs {
            let (a, b) = (run.start.0.max(from), run.end.0.min(u1));
            if a >= b {
                continue;
            }
            if from < a {
                unfilled.push([from, a]);
            }
            note.rigid.push([a, b]);
            note.filled += b - a;
            note.unfilled_frames -= b - a;
            from = b;
        }
        if from < u1 {
            unfilled.push([from, u1]);
        }
    }
    note.unfilled = unfilled;
    note.rigid.sort_unstable();
    note.method = method_of(!note.rigid.is_empty(), spline > 0).to_string();
}

/// How a marker was filled, by whether its cluster and the spline filled any of it.
fn method_of(rigid: bool, spline: bool) -> &'static str {
    match (rigid, spline) {
        (true, true) => "rigid body + spline",
        (true, false) => "rigid body",
        (false, true) => "spline",
        (false, false) => "none",
    }
}

/// Ascending frames as maximal runs.
pub(crate) fn frame_runs(frames: impl Iterator<Item = usize>) -> Vec<FrameSpan> {
    let mut runs: Vec<FrameSpan> = Vec::new();
    for f in frames {
        match runs.last_mut() {
            Some(run) if run.end.0 == f => run.end = Frame(f + 1),
            _ => runs.push(FrameSpan::new(Frame(f), Frame(f + 1))),
        }
    }
    runs
}

/// The maximal runs of missing samples of a trajectory.
pub(crate) fn missing_runs(trajectory: &[Vec3]) -> Vec<FrameSpan> {
    FrameSpan::runs_where(trajectory.iter().map(|p| !p.is_finite()))
}

fn unique_in_range(cluster: &[usize], markers: usize) -> Vec<usize> {
    let mut members: Vec<usize> = cluster.iter().copied().filter(|&m| m < markers).collect();
    members.sort_unstable();
    members.dedup();
    members
}

// ---- rigid body ---------------------------------------------------------------------

/// A right-handed orthonormal frame on three markers: origin at the first, x towards
/// the second, y towards the third across it.
#[derive(Clone, Copy)]
pub(crate) struct Triad {
    origin: DVec3,
    axes: [DVec3; 3],
}

impl Triad {
    pub(crate) fn new(a: Vec3, b: Vec3, c: Vec3) -> Option<Triad> {
        let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
        let (ab, ac) = (b - a, c - a);
        let normal = ab.cross(ac);
        let scale = ab.length() * ac.length();
        if !scale.is_finite() || scale <= 0.0 || normal.length() < MIN_TRIANGLE_SINE * scale {
            return None;
        }
        let x = ab.normalize();
        let z = normal.normalize();
        Some(Triad {
            origin: a,
            axes: [x, z.cross(x), z],
        })
    }

    pub(crate) fn to_local(self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(
            d.dot(self.axes[0]),
            d.dot(self.axes[1]),
            d.dot(self.axes[2]),
        )
    }

    pub(crate) fn to_global(self, local: DVec3) -> DVec3 {
        self.origin + self.axes[0] * local.x + self.axes[1] * local.y + self.axes[2] * local.z
    }
}

/// The marker's position in the local frame of `triple` at a frame where all four are
/// seen.
fn local_at(m: usize, triple: [usize; 3], f: usize, t: &Recording) -> Option<DVec3> {
    let triad = Triad::new(
        at(t, triple[0], f),
        at(t, triple[1], f),
        at(t, triple[2], f),
    )?;
    Some(triad.to_local(at(t, m, f).as_dvec3()))
}

/// A marker's sample, NaN where missing; `m` and `f` are in range by construction.
fn at(t: &Recording, m: usize, f: usize) -> Vec3 {
    t.positions()[f * t.marker_count() + m]
}

/// One way of filling a gap: three other cluster markers and the marker's place
/// relative to them before and after the gap.
struct Reference {
    triple: [usize; 3],
    /// (frame, local position) of the nearest frame before the gap with all four seen.
    before: Option<(usize, DVec3)>,
    after: Option<(usize, DVec3)>,
}

impl Reference {
    fn position(&self, f: usize, t: &Recording) -> Option<Vec3> {
        let [a, b, c] = self.triple;
        let triad = Triad::new(at(t, a, f), at(t, b, f), at(t, c, f))?;
        let local = match (self.before, self.after) {
            (Some((fb, lb)), Some((fa, la))) => {
                let w = (f as f64 - fb as f64) / (fa as f64 - fb as f64);
                lb.lerp(la, w.clamp(0.0, 1.0))
            }
            (Some((_, l)), None) | (None, Some((_, l))) => l,
            (None, None) => return None,
        };
        let p = triad.to_global(local).as_vec3();
        p.is_finite().then_some(p)
    }
}

/// Positions (frame, point) for the missing samples of marker `m` that three seen
/// `others` can give.
fn rigid_fill(
    m: usize,
    others: &[usize],
    t: &Recording,
    seen: &[Option<Vec<bool>>],
) -> Vec<(usize, Vec3)> {
    let frames = t.frame_count();
    // A marker without a mask has no gaps.
    let is_seen = |o: usize, f: usize| seen[o].as_ref().is_none_or(|s| s[f]);
    let triples = triples_of(others);
    let all_seen =
        |f: usize, triple: [usize; 3]| is_seen(m, f) && triple.iter().all(|&o| is_seen(o, f));
    let mut filled = Vec::new();
    for run in missing_runs(&t.trajectory(m)) {
        let mut references: Vec<Reference> = triples
            .iter()
            .map(|&triple| {
                // The nearest frames with all four seen and a proper triangle.
                let reference = |f: usize| {
                    if all_seen(f, triple) {
                        local_at(m, triple, f, t).map(|l| (f, l))
                    } else {
                        None
                    }
                };
                let before = (0..run.start.0).rev().find_map(reference);
                let after = (run.end.0..frames).find_map(reference);
                Reference {
                    triple,
                    before,
                    after,
                }
            })
            .filter(|r| r.before.is_some() || r.after.is_some())
            .collect();
        // Prefer the triple seen through most of the gap, so the fill rarely switches.
        references.sort_by_key(|r| {
            std::cmp::Reverse(
                run.range()
                    .filter(|&f| r.triple.iter().all(|&o| is_seen(o, f)))
                    .count(),
            )
        });
        for f in run.range() {
            let position = references
                .iter()
                .filter(|r| r.triple.iter().all(|&o| is_seen(o, f)))
                .find_map(|r| r.position(f, t));
            if let Some(p) = position {
                filled.push((f, p));
            }
        }
    }
    filled
}

fn triples_of(others: &[usize]) -> Vec<[usize; 3]> {
    let mut triples = Vec::new();
    for i in 0..others.len() {
        for j in i + 1..others.len() {
            for k in j + 1..others.len() {
                triples.push([others[i], others[j], others[k]]);
            }
        }
    }
    triples
}

// ---- cubic spline -------------------------------------------------------------------

/// Fills the interior gaps of at most `max_gap` frames; returns the count filled and
/// the stretches left missing.
fn spline_fill(trajectory: &mut [Vec3], max_gap: Frames) -> (usize, Vec<(FrameSpan, Unfilled)>) {
    let len = trajectory.len();
    let mut filled = 0;
    let mut unfilled = Vec::new();
    for run in missing_runs(trajectory) {
        let reason = if run.start.0 == 0 && run.end.0 == len {
            Some(Unfilled::NeverSeen)
        } else if run.start.0 == 0 {
            Some(Unfilled::AtStart)
        } else if run.end.0 == len {
            Some(Unfilled::AtEnd)
        } else if run.len() > max_gap {
            Some(Unfilled::TooLong)
        } else {
            None
        };
        if let Some(reason) = reason {
            unfilled.push((run, reason));
            continue;
        }
        let knots = knots_around(trajectory, run);
        match NaturalSpline::new(&knots) {
            Some(spline) => {
                for f in run.range() {
                    trajectory[f] = spline.at(f as f64).as_vec3();
                }
                filled += run.len().0;
            }
            None => unfilled.push((run, Unfilled::TooLong)),
        }
    }
    (filled, unfilled)
}

/// Up to [`SPLINE_SIDE_KNOTS`] seen samples on each side of a gap, spaced by about a
/// quarter of the gap (at least one frame), so that the slopes at the gap's ends come
/// from the motion around it rather than from one frame's noise. In frame order.
fn knots_around(trajectory: &[Vec3], gap: FrameSpan) -> Vec<(f64, DVec3)> {
    let step = (gap.len().0 / SPLINE_SIDE_KNOTS).max(1);
    let mut knots = Vec::with_capacity(2 * SPLINE_SIDE_KNOTS);
    for i in (0..SPLINE_SIDE_KNOTS).rev() {
        let Some(f) = (gap.start.0).checked_sub(1 + i * step) else {
            continue;
        };
        if let Some(p) = trajectory.get(f).filter(|p| p.is_finite()) {
            knots.push((f as f64, p.as_dvec3()));
        }
    }
    for i in 0..SPLINE_SIDE_KNOTS {
        let f = gap.end.0 + i * step;
        if let Some(p) = trajectory.get(f).filter(|p| p.is_finite()) {
            knots.push((f as f64, p.as_dvec3()));
        }
    }
    knots
}

/// A natural cubic spline (zero curvature at the outer knots) through 3-D points.
struct NaturalSpline {
    x: Vec<f64>,
    y: Vec<DVec3>,
    /// Second derivatives at the knots.
    m: Vec<DVec3>,
}

impl NaturalSpline {
    /// None with fewer than two knots or knots not strictly increasing.
    fn new(knots: &[(f64, DVec3)]) -> Option<NaturalSpline> {
        let n = knots.len();
        if n < 2
            || knots
                .windows(2)
                .any(|w| w[1].0 <= w[0].0 || !w[1].0.is_finite())
        {
            return None;
        }
        let x: Vec<f64> = knots.iter().map(|k| k.0).collect();
        let y: Vec<DVec3> = knots.iter().map(|k| k.1).collect();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let mut m = vec![DVec3::ZERO; n];
        if n > 2 {
            // Tridiagonal system for m[1..n-1] (Thomas algorithm); m[0] = m[n-1] = 0.
            let inner = n - 2;
            let mut diag = vec![0.0; inner];
            let mut upper = vec![0.0; inner];
            let mut rhs = vec![DVec3::ZERO; inner];
            for i in 0..inner {
                let k = i + 1;
                diag[i] = 2.0 * (h[k - 1] + h[k]);
                upper[i] = h[k];
                rhs[i] = 6.0 * ((y[k + 1] - y[k]) / h[k] - (y[k] - y[k - 1]) / h[k - 1]);
            }
            for i in 1..inner {
                let lower = h[i];
                let factor = lower / diag[i - 1];
                diag[i] -= factor * upper[i - 1];
                rhs[i] = rhs[i] - rhs[i - 1] * factor;
            }
            m[inner] = rhs[inner - 1] / diag[inner - 1];
            for i in (0..inner - 1).rev() {
                m[i + 1] = (rhs[i] - m[i + 2] * upper[i]) / diag[i];
            }
        }
        Some(NaturalSpline { x, y, m })
    }

    fn at(&self, t: f64) -> DVec3 {
        let last = self.x.len() - 1;
        let j = self
            .x
            .partition_point(|&xk| xk <= t)
            .saturating_sub(1)
            .min(last - 1);
        let (x0, x1) = (self.x[j], self.x[j + 1]);
        let h = x1 - x0;
        let (a, b) = ((x1 - t) / h, (t - x0) / h);
        self.y[j] * a
            + self.y[j + 1] * b
            + (self.m[j] * (a * a * a - a) + self.m[j + 1] * (b * b * b - b)) * (h * h / 6.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::{Format, SourceMeta};
    use crate::units::Hz;
    use glam::Quat;

    fn recording(
        labels: &[&str],
        frames: usize,
        position: impl Fn(usize, usize) -> Vec3,
    ) -> Recording {
        let mut positions = Vec::new();
        for f in 0..frames {
            positions.extend((0..labels.len()).map(|m| position(f, m)));
        }
        Recording::new(
            Hz(100.0),
            labels.iter().map(|l| l.to_string()).collect(),
            positions,
            SourceMeta::new(Format::C3d),
        )
        .unwrap()
    }

    fn cut(rec: &mut Recording, marker: usize, frames: std::ops::Range<usize>) {
        let mut t = rec.trajectory(marker);
        t[frames].fill(Vec3::NAN);
        rec.set_trajectory(marker, &t);
    }

    /// A 1 Hz sine of 100 mm amplitude on x, 0.7 Hz on y, at 100 Hz.
    fn sine(f: usize) -> Vec3 {
        let t = f as f32 / 100.0;
        Vec3::new(
            100.0 * (std::f32::consts::TAU * t).sin(),
            1000.0 + 60.0 * (std::f32::consts::TAU * 0.7 * t + 0.3).sin(),
            5.0 * t,
        )
    }

    #[test]
    fn spline_restores_a_cut_sine() {
        let mut rec = recording(&["a"], 300, |f, _| sine(f));
        cut(&mut rec, 0, 100..120);
        let notes = fill(&mut rec, Frames(25), &[]);
        assert_eq!(
            notes,
            vec![GapNote {
                marker: "a".into(),
                filled: 20,
                unfilled_frames: 0,
                method: "spline".into(),
                gaps: vec![[100, 120]],
                unfilled: Vec::new(),
                rigid: Vec::new(),
            }]
        );
        let worst = (100..120)
            .map(|f| (rec.point(Frame(f), 0).unwrap() - sine(f)).length())
            .fold(0.0, f32::max);
        assert!(worst < 1.0, "worst error {worst} mm over a 0.2 s gap");
        // The samples around the gap are untouched.
        assert_eq!(rec.point(Frame(99), 0), Some(sine(99)));
        assert_eq!(rec.point(Frame(120), 0), Some(sine(120)));
    }

    #[test]
    fn spline_of_a_one_frame_gap_next_to_another_gap() {
        // Two samples between gaps: the knots skip what is missing.
        let mut rec = recording(&["a"], 200, |f, _| sine(f));
        cut(&mut rec, 0, 50..51);
        cut(&mut rec, 0, 53..58);
        let report = fill_gaps(&mut rec, Frames(10), &[]);
        assert_eq!(report[0].spline, 6);
        for f in (50..51).chain(53..58) {
            assert!(
                (rec.point(Frame(f), 0).unwrap() - sine(f)).length() < 0.1,
                "frame {f}"
            );
        }
    }

    #[test]
    fn long_and_end_gaps_stay_missing_and_are_reported() {
        let mut rec = recording(&["a", "b", "c"], 200, |f, m| sine(f) + Vec3::X * m as f32);
        cut(&mut rec, 0, 0..10);
        cut(&mut rec, 0, 60..70);
        cut(&mut rec, 0, 190..200);
        cut(&mut rec, 1, 80..131);
        let before_c = rec.trajectory(2);
        let report = fill_gaps(&mut rec, Frames(20), &[]);
        assert_eq!(report.len(), 2, "c had no gap and is not listed");
        let a = &report[0];
        assert_eq!((a.missing, a.spline, a.rigid), (30, 10, 0));
        assert_eq!(
            a.unfilled,
            vec![
                (FrameSpan::new(Frame(0), Frame(10)), Unfilled::AtStart),
                (FrameSpan::new(Frame(190), Frame(200)), Unfilled::AtEnd)
            ]
        );
        assert_eq!(a.note().unfilled_frames, 20);
        let b = &report[1];
        assert_eq!(
            b.unfilled,
            vec![(FrameSpan::new(Frame(80), Frame(131)), Unfilled::TooLong)]
        );
        assert_eq!(
            b.note(),
            GapNote {
                marker: "b".into(),
                filled: 0,
                unfilled_frames: 51,
                method: "none".into(),
                gaps: vec![[80, 131]],
                unfilled: vec![[80, 131]],
                rigid: Vec::new(),
            }
        );
        assert!(
            (0..10)
                .chain(190..200)
                .all(|f| rec.point(Frame(f), 0).is_none()),
            "no extrapolation"
        );
        assert!((80..131).all(|f| rec.point(Frame(f), 1).is_none()));
        assert_eq!(rec.trajectory(2), before_c);
    }

    #[test]
    fn a_marker_never_seen_is_reported_as_such() {
        let mut rec = recording(
            &["a", "b"],
            20,
            |f, m| if m == 1 { Vec3::NAN } else { sine(f) },
        );
        let report = fill_gaps(&mut rec, Frames(5), &[]);
        assert_eq!(report.len(), 1);
        assert_eq!(
            report[0].unfilled,
            vec![(FrameSpan::new(Frame(0), Frame(20)), Unfilled::NeverSeen)]
        );
    }

    /// Four markers of a rigid pelvis moving and turning through the room.
    fn rigid_pose(f: usize, m: usize) -> Vec3 {
        let local = [
            Vec3::new(120.0, 0.0, 90.0),
            Vec3::new(-120.0, 0.0, 90.0),
            Vec3::new(50.0, 30.0, -110.0),
            Vec3::new(-50.0, 30.0, -110.0),
        ];
        let t = f as f32 / 100.0;
        let turn = Quat::from_rotation_y(1.5 * t) * Quat::from_rotation_x(0.3 * (2.0 * t).sin());
        turn * local[m % 4] + Vec3::new(800.0 * t, 1000.0 + 40.0 * (5.0 * t).sin(), -300.0 * t)
    }

    #[test]
    fn rigid_fill_is_exact_for_a_rigid_cluster_even_for_long_gaps() {
        let mut rec = recording(&["LASI", "RASI", "LPSI", "RPSI"], 400, rigid_pose);
        cut(&mut rec, 2, 50..250);
        cut(&mut rec, 0, 300..305);
        cut(&mut rec, 0, 390..400);
        let report = fill_gaps(&mut rec, Frames(20), &[vec![0, 1, 2, 3]]);
        let lpsi = report.iter().find(|r| r.label == "LPSI").unwrap();
        assert_eq!(
            (lpsi.rigid, lpsi.spline, lpsi.unfilled_frames()),
            (200, 0, 0)
        );
        assert_eq!(lpsi.method(), "rigid body");
        let lasi = report.iter().find(|r| r.label == "LASI").unwrap();
        assert_eq!(lasi.rigid, 15, "the end gap has a reference before it");
        for (m, frames) in [(2, 50..250), (0, 300..305), (0, 390..400)] {
            for f in frames {
                let error = (rec.point(Frame(f), m).unwrap() - rigid_pose(f, m)).length();
                assert!(error < 0.05, "marker {m} frame {f}: {error} mm");
            }
        }
    }

    #[test]
    fn rigid_fill_needs_three_others_seen_and_then_spline_takes_over() {
        let mut rec = recording(&["LASI", "RASI", "LPSI", "RPSI"], 200, rigid_pose);
        // LPSI out 50..70; RASI out 55..60 too, so only 50..55 and 60..70 have three others.
        cut(&mut rec, 2, 50..70);
        cut(&mut rec, 1, 55..60);
        let report = fill_gaps(&mut rec, Frames(10), &[vec![0, 1, 2, 3]]);
        let lpsi = report.iter().find(|r| r.label == "LPSI").unwrap();
        assert_eq!((lpsi.rigid, lpsi.spline), (15, 5));
        assert_eq!(lpsi.note().rigid, vec![[50, 55], [60, 70]]);
        assert_eq!(lpsi.method(), "rigid body + spline");
        // RASI's others are not all seen while it is out (LPSI is out too): spline only.
        let rasi = report.iter().find(|r| r.label == "RASI").unwrap();
        assert_eq!((rasi.rigid, rasi.spline), (0, 5));
        for f in 50..70 {
            let error = (rec.point(Frame(f), 2).unwrap() - rigid_pose(f, 2)).length();
            assert!(error < 2.0, "frame {f}: {error} mm");
        }
    }

    #[test]
    fn clusters_with_bad_indices_or_too_few_markers_are_ignored() {
        let mut rec = recording(&["a", "b", "c"], 50, rigid_pose);
        cut(&mut rec, 0, 10..40);
        let report = fill_gaps(
            &mut rec,
            Frames(5),
            &[vec![0, 1, 2, 7, 9], vec![0, 0, 1, 2]],
        );
        assert_eq!((report[0].rigid, report[0].spline), (0, 0));
    }

    #[test]
    fn frames_put_back_from_the_cluster_move_from_unfilled_to_rigid_in_the_note() {
        let mut note = GapNote {
            marker: "19".into(),
            filled: 10,
            unfilled_frames: 30,
            method: "spline".into(),
            gaps: vec![[10, 20], [30, 60]],
            unfilled: vec![[30, 60]],
            rigid: vec![],
        };
        let span = |a, b| FrameSpan::new(Frame(a), Frame(b));
        note_cluster_fill(&mut note, &[span(35, 45), span(50, 60)]);
        assert_eq!(note.unfilled, vec![[30, 35], [45, 50]]);
        assert_eq!(note.rigid, vec![[35, 45], [50, 60]]);
        assert_eq!((note.filled, note.unfilled_frames), (30, 10));
        assert_eq!(note.method, "rigid body + spline");
        // Frames the note had filled already are not counted twice.
        note_cluster_fill(&mut note, &[span(10, 20)]);
        assert_eq!((note.filled, note.unfilled_frames), (30, 10));
    }

    #[test]
    fn missing_runs_are_maximal() {
        let t = [
            Vec3::NAN,
            Vec3::ONE,
            Vec3::NAN,
            Vec3::NAN,
            Vec3::ONE,
            Vec3::NAN,
        ];
        assert_eq!(
            missing_runs(&t),
            vec![
                FrameSpan::new(Frame(0), Frame(1)),
                FrameSpan::new(Frame(2), Frame(4)),
                FrameSpan::new(Frame(5), Frame(6))
            ]
        );
    }
}
