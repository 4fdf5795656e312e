//! Places a found furi's boundaries at the full rate by the teacher's own movement.
//!
//! The first pass (the kernel at the matching rate, then the story's placement) finds
//! each furi to within a few tenths of a second. Its ends are loose where they are
//! least determined: a length-normalised cost gains from every cheap frame it takes
//! in, so a match runs on into a held pose as far as the step pattern's slope lets it.
//!
//! Each boundary is placed again in two ways, and [`super::pass`] decides between them:
//!
//! - **by the movement profile** (here): how fast each body part moves, near the
//!   boundary, as the teacher moves from hers; slid rigidly along the student's
//!   profile near the first-pass boundary, at tempos around the furi's own. The fit
//!   is the squared cosine between the two profiles, so a student who moves less far
//!   or more slowly (whose speeds are all smaller) fits as well as one who moves as
//!   the teacher does, and a posture offset does not change a speed at all: unlike
//!   poses, speeds do not trade the size of a movement for its timing. The template
//!   has the same frames at every offset, so no offset is favoured for taking in more
//!   or fewer frames, and they must match in order at one tempo, so a held pose cannot
//!   absorb slack as DTW's free warping lets it: where the student holds before the
//!   furi, the teacher's onset has to meet the student's.
//! - **by the boundary pose** ([`super::pass`]): where the student flows through the
//!   furi's first (last) pose without stopping, the moment of passing it.
//!
//! Interpolated samples (over missing markers) are left out of the fit; a boundary
//! whose surroundings were not seen stays where the first pass put it.

use super::kernel::Series;
use super::valley::{self, Bounds, Lowest};
use crate::units::{Hz, Seconds};
use rayon::prelude::*;

/// Which end of the furi is placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    Start,
    End,
}

impl Edge {
    /// +1 into the furi from a start, -1 from an end.
    pub(crate) fn inwards(self) -> f64 {
        match self {
            Edge::Start => 1.0,
            Edge::End => -1.0,
        }
    }
}

/// A feature series with its interpolated samples marked.
#[derive(Clone, Copy, Debug)]
pub struct Profile<'a> {
    pub series: Series<'a>,
    /// Per frame, the dimensions interpolated over missing markers (bit d); empty if
    /// none were.
    pub filled: &'a [u64],
}

impl Profile<'_> {
    pub(crate) fn filled_at(&self, i: usize) -> u64 {
        self.filled.get(i).copied().unwrap_or(0)
    }
}

/// Where a boundary was placed by the movement profile, and how well it fits there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryFit {
    /// The boundary, in session frames (fractional).
    pub frame: f64,
    /// The share of the profile the fit leaves unexplained (0 perfect, 1 none).
    pub cost: f32,
    /// Session frames per teacher frame in the template.
    pub tempo: f64,
    /// The best cost of the coarse offsets more than [`RIVAL_S`] from this one
    /// (infinite if none): a rival place that fits almost as well makes the boundary
    /// uncertain.
    pub rival_cost: f32,
    /// The share of the places tried in the window that could not be judged because
    /// too little of the student was seen there: the boundary may be hidden there.
    pub unseen_share: f64,
    /// How far the fit moved the boundary from the first pass's: where the two
    /// disagree by much, one of them is wrong.
    pub moved: Seconds,
}

/// Margins are taken between these bounds (a unique place fits a thousand times
/// better than anywhere else; the cost of a perfect fit is no smaller than this).
const MARGIN_RANGE: (f64, f64) = (1e-3, 1e3);
const SMALLEST_FIT_COST: f64 = 1e-3;

impl BoundaryFit {
    /// How much worse the rival place fits, over the fit's own cost: near 0 the two
    /// places fit alike.
    pub fn margin(&self) -> f64 {
        let cost = f64::from(self.cost);
        let rival = f64::from(self.rival_cost);
        let margin = if rival.is_finite() {
            (rival - cost) / cost.max(SMALLEST_FIT_COST)
        } else {
            MARGIN_RANGE.1
        };
        margin.clamp(MARGIN_RANGE.0, MARGIN_RANGE.1)
    }
}

/// How far (seconds, at the furi's tempo) another place must lie to be a rival.
pub const RIVAL_S: f64 = 0.25;

/// The search around one first-pass boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// The first-pass boundary, session frames.
    pub guess: f64,
    /// The furi's mean tempo: session frames per teacher frame.
    pub tempo: f64,
    /// How far from the guess the boundary may move, frames.
    pub window: usize,
    /// How far another place must lie to be a rival, frames.
    pub rival_frames: f64,
    /// The session's.
    pub rate: Hz,
}

impl Search {
    /// The window's offsets, from the session's first frame at the earliest.
    pub(crate) fn offsets(&self) -> std::ops::RangeInclusive<i64> {
        let centre = self.guess.round() as i64;
        let window = self.window as i64;
        (centre - window).max(0)..=centre + window
    }

    /// From a grid's best place (`offset`, `tempo` and the `cost` there), the floor
    /// of the valley of offset and tempo that `cost` makes inside the window and the
    /// tempos tried ([`valley`]): the simplex's first steps a frame and half a
    /// tempo step.
    pub(crate) fn floor_from(
        &self,
        cost: &dyn Fn(f64, f64) -> Option<f64>,
        (offset, tempo, at_best): (i64, f64, f64),
    ) -> Lowest {
        let offsets = self.offsets();
        valley::lowest(
            cost,
            Lowest {
                offset: offset as f64,
                tempo,
                cost: at_best,
            },
            (1.0, tempo_step().sqrt()),
            Bounds {
                offsets: (*offsets.start() as f64, *offsets.end() as f64),
                tempos: (self.tempo / TEMPO_SPREAD, self.tempo * TEMPO_SPREAD),
            },
        )
    }
}

/// Tempos tried around the furi's mean: within a factor of this either way,
pub(crate) const TEMPO_SPREAD: f64 = 1.3;
/// in this many steps each way, then refined between the steps.
const TEMPO_STEPS: i32 = 4;
/// The offsets are first tried this many times over the template's length,
const COARSE_STEPS_PER_TEMPLATE: f64 = 16.0;
/// then every offset around this many of the best of them, and then the best of
/// those along the valley of offset and tempo ([`valley`]).
const REFINED_BASINS: usize = 6;

/// The student's feature row at a fractional frame, linearly interpolated, into
/// `out`, and the dimensions filled in either neighbour; None outside the session.
pub(crate) fn sample(student: &Profile<'_>, x: f64, out: &mut [f32]) -> Option<u64> {
    let n = student.series.frames();
    if n < 2 || !(0.0..=(n - 1) as f64).contains(&x) {
        return None;
    }
    let (row, filled) = Between::at_frame(student, x);
    for (d, o) in out.iter_mut().enumerate() {
        *o = row.at(d);
    }
    Some(filled)
}

/// How badly the template fits with its boundary frame at session frame `at`, at
/// `tempo` session frames per teacher frame: one minus the squared cosine between
/// template and student over the samples both saw. The template's row 0 is the
/// teacher's boundary, its later rows go into the furi. None if the template leaves
/// the session or less than half of it was seen.
fn template_cost(
    student: &Profile<'_>,
    template: &Profile<'_>,
    edge: Edge,
    at: f64,
    tempo: f64,
) -> Option<f32> {
    let placed = TemplateAt {
        student,
        template,
        edge,
        at,
        tempo,
    };
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked on the line above.
        return unsafe { cost_avx2(placed) };
    }
    cost_of(placed)
}

/// The template placed with its boundary frame at session frame `at`, at `tempo`
/// session frames per teacher frame.
#[derive(Clone, Copy)]
struct TemplateAt<'p, 'a> {
    student: &'p Profile<'a>,
    template: &'p Profile<'a>,
    edge: Edge,
    at: f64,
    tempo: f64,
}

/// [`template_cost`] compiled for AVX2, whose vectors hold four of the sums' f64
/// where the baseline's hold two. The same operations in the same order (no fused
/// multiply-add: it is not enabled), so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cost_avx2(placed: TemplateAt<'_, '_>) -> Option<f32> {
    cost_of(placed)
}

#[inline(always)]
fn cost_of(placed: TemplateAt<'_, '_>) -> Option<f32> {
    let TemplateAt {
        student,
        template,
        edge,
        at,
        tempo,
    } = placed;
    let dims = template.series.dims;
    let frames = template.series.frames();
    let n = student.series.frames();
    let position = |j: usize| at + edge.inwards() * j as f64 * tempo;
    let inside = |x: f64| (0.0..=(n - 1) as f64).contains(&x);
    // The positions run one way, so the template is inside if both its ends are.
    if n < 2 || frames == 0 || !inside(position(0)) || !inside(position(frames - 1)) {
        return None;
    }
    let mut sums = CosineSums::default();
    let mut seen = 0usize;
    for j in 0..frames {
        let (student_at, filled) = Between::at_frame(student, position(j));
        seen += sums.add(
            student_at,
            template.series.row(j),
            filled | template.filled_at(j),
        );
    }
    if seen * 2 < frames * dims {
        return None;
    }
    let (ss, tt, st) = sums.totals();
    if ss <= f64::EPSILON || tt <= f64::EPSILON {
        return Some(1.0);
    }
    Some((1.0 - st.max(0.0).powi(2) / (ss * tt)) as f32)
}

/// A feature row between two frames, linearly interpolated.
#[derive(Clone, Copy)]
struct Between<'a> {
    before: &'a [f32],
    after: &'a [f32],
    /// 0 at `before`, 1 at `after`.
    weight: f32,
}

/// Lanes of [`CosineSums`]: a feature row is summed this many dimensions at a time,
/// each lane on its own, so that the compiler keeps them in vector registers (the
/// fit is most of the boundary placement's time).
const SUM_LANES: usize = 8;

/// The sums of squares and products of student and template samples, per lane.
#[derive(Default)]
struct CosineSums {
    ss: [f64; SUM_LANES],
    tt: [f64; SUM_LANES],
    st: [f64; SUM_LANES],
}

impl CosineSums {
    /// Adds the student's row and the template's, leaving out the dimensions marked
    /// filled (bit d, for the first 64); returns how many dimensions it added.
    #[inline(always)]
    fn add(&mut self, s: Between<'_>, t: &[f32], filled: u64) -> usize {
        if filled != 0 {
            return self.add_seen(s, t, filled);
        }
        let (a, b, t_lanes) = (
            s.before.chunks_exact(SUM_LANES),
            s.after.chunks_exact(SUM_LANES),
            t.chunks_exact(SUM_LANES),
        );
        let rest = a.remainder().len();
        for ((a, b), t) in a.zip(b).zip(t_lanes) {
            let s: [f64; SUM_LANES] =
                std::array::from_fn(|l| f64::from(a[l] + (b[l] - a[l]) * s.weight));
            let t: [f64; SUM_LANES] = std::array::from_fn(|l| f64::from(t[l]));
            for (sum, s) in self.ss.iter_mut().zip(&s) {
                *sum += s * s;
            }
            for (sum, t) in self.tt.iter_mut().zip(&t) {
                *sum += t * t;
            }
            for ((sum, s), t) in self.st.iter_mut().zip(&s).zip(&t) {
                *sum += s * t;
            }
        }
        let first_rest = t.len() - rest;
        for (d, t) in t.iter().enumerate().skip(first_rest) {
            self.push(d % SUM_LANES, s.at(d), *t);
        }
        t.len()
    }

    fn add_seen(&mut self, s: Between<'_>, t: &[f32], filled: u64) -> usize {
        let mut seen = 0;
        for (d, t) in t.iter().enumerate() {
            if d < 64 && filled & (1 << d) != 0 {
                continue;
            }
            self.push(d % SUM_LANES, s.at(d), *t);
            seen += 1;
        }
        seen
    }

    fn push(&mut self, lane: usize, s: f32, t: f32) {
        let (s, t) = (f64::from(s), f64::from(t));
        self.ss[lane] += s * s;
        self.tt[lane] += t * t;
        self.st[lane] += s * t;
    }

    fn totals(&self) -> (f64, f64, f64) {
        let total = |lanes: &[f64; SUM_LANES]| lanes.iter().sum::<f64>();
        (total(&self.ss), total(&self.tt), total(&self.st))
    }
}

impl<'a> Between<'a> {
    /// The student's row at fractional frame `x` (inside the session, which has two
    /// frames or more), and the dimensions filled in either neighbour.
    #[inline(always)]
    fn at_frame(student: &Profile<'a>, x: f64) -> (Between<'a>, u64) {
        // x >= 0 here, where truncation is floor (and no call into libm).
        let i = (x as usize).min(student.series.frames() - 2);
        let row = Between {
            before: student.series.row(i),
            after: student.series.row(i + 1),
            weight: (x - i as f64) as f32,
        };
        (row, student.filled_at(i) | student.filled_at(i + 1))
    }

    fn at(&self, d: usize) -> f32 {
        let (p, q) = (self.before[d], self.after[d]);
        p + (q - p) * self.weight
    }
}

/// An offset (frames), the tempo fitted there, and the fit's cost.
pub(crate) type Fitted = (i64, f64, f32);

/// The factor between neighbouring tempos of [`tempos_around`].
pub(crate) fn tempo_step() -> f64 {
    TEMPO_SPREAD.powf(1.0 / f64::from(TEMPO_STEPS))
}

/// The tempos tried at every offset: the furi's own, and steps of a factor up to
/// [`TEMPO_SPREAD`] either way.
pub(crate) fn tempos_around(tempo: f64) -> impl Iterator<Item = f64> {
    let step = tempo_step();
    (-TEMPO_STEPS..=TEMPO_STEPS).map(move |k| tempo * step.powi(k))
}

/// The best of [`tempos_around`] the furi's at one offset; None where no tempo's
/// template was seen enough there.
pub(crate) fn best_tempo_among(
    student: &Profile<'_>,
    template: &Profile<'_>,
    edge: Edge,
    search: Search,
    offset: i64,
) -> Option<Fitted> {
    tempos_around(search.tempo)
        .filter_map(|t| {
            template_cost(student, template, edge, offset as f64, t).map(|c| (offset, t, c))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
}

/// The window's offsets tried first, every `stride` from its first, with their fits.
struct Coarse {
    grid: Vec<(i64, Option<Fitted>)>,
    stride: i64,
}

/// Every `stride` offsets across the window (the speeds are smooth over a tenth
/// of the template), each at its best tempo.
fn coarse_grid(
    student: &Profile<'_>,
    template: &Profile<'_>,
    edge: Edge,
    search: Search,
) -> Coarse {
    let stride = ((template.series.frames() as f64 * search.tempo / COARSE_STEPS_PER_TEMPLATE)
        .floor() as i64)
        .max(1);
    // The offsets are independent: on every core.
    let offsets: Vec<i64> = search.offsets().step_by(stride as usize).collect();
    let grid = offsets
        .into_par_iter()
        .map(|x| (x, best_tempo_among(student, template, edge, search, x)))
        .collect();
    Coarse { grid, stride }
}

/// The share of the grid's offsets, inside the session, where too little of the
/// student was seen to judge the template.
fn share_unseen(
    student: &Profile<'_>,
    template: &Profile<'_>,
    edge: Edge,
    tempo: f64,
    grid: &[(i64, Option<Fitted>)],
) -> f64 {
    let inside_session = |x: i64| {
        let far = x as f64 + edge.inwards() * (template.series.frames() - 1) as f64 * tempo;
        let last = (student.series.frames() - 1) as f64;
        (0.0..=last).contains(&(x as f64)) && (0.0..=last).contains(&far)
    };
    let unseen = grid
        .iter()
        .filter(|(x, fit)| fit.is_none() && inside_session(*x))
        .count();
    unseen as f64 / grid.len().max(1) as f64
}

/// The share of the window where the student was not seen enough to judge the
/// template at the furi's tempos (as in [`place`]): for a boundary placed over
/// samples filled there, the share of the window where it may lie unseen.
pub fn unseen_share(
    student: &Profile<'_>,
    template: &Profile<'_>,
    edge: Edge,
    search: Search,
) -> f64 {
    if template.series.frames() < 2 || student.series.frames() < 2 || search.tempo <= 0.0 {
        return 1.0;
    }
    let grid = coarse_grid(student, template, edge, search).grid;
    share_unseen(student, template, edge, search.tempo, &grid)
}

/// Places one boundary by the movement profile: the offset (within the window) and
/// tempo whose template fits best. `template` is the teacher's profile from its
/// boundary inwards (forwards from a start, backwards from an end), at the session's
/// rate. None when the student is not seen where the first pass put the boundary
/// (an occlusion hides it: the first place that can be seen is no better a guess),
/// or no offset keeps the template inside the session.
pub fn place(
    student: &Profile<'_>,
    template: &Profile<'_>,
    edge: Edge,
    search: Search,
) -> Option<BoundaryFit> {
    if template.series.frames() < 2 || student.series.frames() < 2 || search.tempo <= 0.0 {
        return None;
    }
    template_cost(student, template, edge, search.guess.max(0.0), search.tempo)?;
    let (first, last) = search.offsets().into_inner();
    let best_tempo_at = |offset: i64| best_tempo_among(student, template, edge, search, offset);
    let Coarse { grid, stride } = coarse_grid(student, template, edge, search);
    let unseen_share = share_unseen(student, template, edge, search.tempo, &grid);
    let mut coarse: Vec<Fitted> = grid.into_iter().filter_map(|(_, fit)| fit).collect();
    coarse.sort_by(|a, b| a.2.total_cmp(&b.2));
    // Basins next to one another share offsets: each is fitted once (a repeat could
    // only tie, which never replaces the best).
    let mut fitted = vec![false; (last - first + 1).max(0) as usize];
    let mut best: Option<Fitted> = None;
    for &(around, _, _) in coarse.iter().take(REFINED_BASINS) {
        let near = (around - stride + 1).max(first)..=(around + stride - 1).min(last);
        for offset in near {
            let seen = &mut fitted[(offset - first) as usize];
            if std::mem::replace(seen, true) {
                continue;
            }
            if let Some(candidate) = best_tempo_at(offset)
                && best.is_none_or(|(_, _, b)| candidate.2 < b)
            {
                best = Some(candidate);
            }
        }
    }
    let (offset, grid_tempo, grid_cost) = best?;
    let floor = search.floor_from(
        &|x, tempo| template_cost(student, template, edge, x, tempo).map(f64::from),
        (offset, grid_tempo, f64::from(grid_cost)),
    );
    let frame = floor.offset;
    let rival_beyond = search.rival_frames;
    let rival_cost = coarse
        .iter()
        .filter(|c| (c.0 as f64 - frame).abs() > rival_beyond)
        .map(|c| c.2)
        .fold(f32::INFINITY, f32::min);
    Some(BoundaryFit {
        frame,
        cost: floor.cost as f32,
        tempo: floor.tempo,
        rival_cost,
        unseen_share,
        moved: Seconds((frame - search.guess).abs() / search.rate.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A speed profile: still for `still` frames, then a bell of `bell` frames, then
    /// a smaller bell, scaled by `size` and played `speed` times as fast.
    fn profile(still: usize, bell: usize, size: f32, speed: f64) -> Vec<f32> {
        let mut v = vec![0.0f32; still];
        let length = ((2 * bell) as f64 / speed) as usize;
        for i in 0..length {
            let t = i as f64 * speed;
            let u = (t / bell as f64).fract();
            let height = if t < bell as f64 { 1.0 } else { 0.5 };
            v.push(size * (height * 30.0 * u * u * (1.0 - u) * (1.0 - u)) as f32);
        }
        v
    }

    fn place_in(
        student: &[f32],
        template: &[f32],
        edge: Edge,
        search: Search,
    ) -> Option<BoundaryFit> {
        place(
            &Profile {
                series: Series::new(student, 1),
                filled: &[],
            },
            &Profile {
                series: Series::new(template, 1),
                filled: &[],
            },
            edge,
            search,
        )
    }

    #[test]
    fn the_teachers_onset_meets_the_students_after_a_hold_whatever_the_size() {
        let teacher = profile(0, 40, 1.0, 1.0);
        // The student holds 50 frames, then moves 30 % less far at 80 % speed.
        let student = profile(50, 40, 0.7, 0.8);
        let fit = place_in(
            &student,
            &teacher[..40],
            Edge::Start,
            Search {
                guess: 35.0,
                tempo: 1.25,
                window: 30,
                rival_frames: 10.0,
                rate: Hz(100.0),
            },
        )
        .unwrap();
        assert!((fit.frame - 50.0).abs() < 0.5, "{fit:?}");
        assert!((fit.tempo - 1.25).abs() < 0.05, "{fit:?}");
        assert!(fit.cost < 1e-3, "{fit:?}");
    }

    #[test]
    fn the_same_movement_played_slower_or_faster_is_placed_where_the_tempo_says() {
        let teacher = profile(0, 40, 1.0, 1.0);
        // The student holds for 50 frames at her own tempo and moves 30 % less far;
        // played at 0.8, 1.0 and 1.2 times the length, the onset is at 50 k.
        for (still, k) in [(40, 0.8), (50, 1.0), (60, 1.2)] {
            let student = profile(still, (40.0 * k) as usize, 0.7, 1.0);
            let fit = place_in(
                &student,
                &teacher[..40],
                Edge::Start,
                Search {
                    guess: still as f64 - 12.0 * k,
                    tempo: k,
                    window: (30.0 * k) as usize,
                    rival_frames: 10.0 * k,
                    rate: Hz(100.0),
                },
            )
            .unwrap();
            assert!((fit.frame - still as f64).abs() < 0.1, "{k}: {fit:?}");
            assert!((fit.tempo - k).abs() < 0.02 * k, "{k}: {fit:?}");
        }
    }

    #[test]
    fn the_end_is_placed_by_the_last_frames() {
        let teacher = profile(0, 40, 1.0, 1.0);
        let mut student = profile(20, 40, 1.0, 1.0);
        let end = student.len() as f64 - 1.0;
        student.extend(vec![0.0; 40]);
        let backwards: Vec<f32> = teacher.iter().rev().take(40).copied().collect();
        let fit = place_in(
            &student,
            &backwards,
            Edge::End,
            Search {
                guess: end + 15.0,
                tempo: 1.0,
                window: 25,
                rival_frames: 10.0,
                rate: Hz(100.0),
            },
        )
        .unwrap();
        assert!((fit.frame - end).abs() < 0.5, "{fit:?} {end}");
    }

    #[test]
    fn a_boundary_hidden_by_an_occlusion_is_not_moved() {
        let teacher = profile(0, 40, 1.0, 1.0);
        let student = profile(50, 40, 1.0, 1.0);
        // Everything from frame 45 to 120 was interpolated.
        let filled: Vec<u64> = (0..student.len())
            .map(|i| u64::from((45..120).contains(&i)))
            .collect();
        let search = Search {
            guess: 50.0,
            tempo: 1.0,
            window: 40,
            rival_frames: 10.0,
            rate: Hz(100.0),
        };
        let fit = place(
            &Profile {
                series: Series::new(&student, 1),
                filled: &filled,
            },
            &Profile {
                series: Series::new(&teacher[..40], 1),
                filled: &[],
            },
            Edge::Start,
            search,
        );
        assert!(fit.is_none(), "{fit:?}");
    }

    #[test]
    fn a_template_that_cannot_fit_gives_none() {
        let teacher = profile(0, 40, 1.0, 1.0);
        let student = vec![0.0f32; 10];
        let search = Search {
            guess: 5.0,
            tempo: 1.0,
            window: 3,
            rival_frames: 10.0,
            rate: Hz(100.0),
        };
        assert!(place_in(&student, &teacher[..40], Edge::Start, search).is_none());
    }

    #[test]
    fn the_avx2_fit_gives_the_baselines_bits() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut state = 0x2545_f491_4f6c_dd1du64;
            let mut next = || {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 40) as f32 / (1u64 << 24) as f32
            };
            // 19 dimensions: two whole lanes of eight and a remainder.
            let dims = 19;
            let student: Vec<f32> = (0..300 * dims).map(|_| next()).collect();
            let template: Vec<f32> = (0..40 * dims).map(|_| next()).collect();
            let filled: Vec<u64> = (0..300u64)
                .map(|i| if i % 17 == 0 { 1 << (i % 19) } else { 0 })
                .collect();
            let student = Profile {
                series: Series::new(&student, dims),
                filled: &filled,
            };
            let template = Profile {
                series: Series::new(&template, dims),
                filled: &[],
            };
            let mut fitted = 0;
            for k in 0..400 {
                let placed = TemplateAt {
                    student: &student,
                    template: &template,
                    edge: if k % 2 == 0 { Edge::Start } else { Edge::End },
                    at: 20.0 + f64::from(k) * 0.61,
                    tempo: 0.7 + f64::from(k % 13) * 0.05,
                };
                // SAFETY: the CPU has AVX2, checked above.
                let avx2 = unsafe { cost_avx2(placed) };
                assert_eq!(
                    avx2.map(f32::to_bits),
                    cost_of(placed).map(f32::to_bits),
                    "{k}"
                );
                fitted += usize::from(avx2.is_some());
            }
            assert!(fitted > 300, "{fitted}");
        }
    }
}
