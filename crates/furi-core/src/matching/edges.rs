//! Both boundaries of one found furi, at the full rate: by the pass through the
//! boundary pose where the student flows through it ([`super::pass`]), else by the
//! movement profile ([`super::boundary`]) or, where it cannot tell two places apart,
//! towards the pose trajectory's place ([`super::trajectory`]) by how little it can,
//! else where the first pass put them.

use super::boundary::{self, BoundaryFit, Edge, Profile, Search};
use super::pass::{Around, PassRule, pass_through};
use super::trajectory::{self, Poses};
use crate::body::features::{self, Features};
use crate::units::{Hz, Seconds};

/// How far a boundary may move from the first pass: at least this,
const WINDOW_S: f64 = 0.5;
/// or this share of the furi.
const WINDOW_SHARE: f64 = 0.15;
/// The movement-profile template: at least this long,
const TEMPLATE_MIN_S: f64 = 0.3;
/// at most this long where the teacher's movement rises to a peak,
const TEMPLATE_MAX_S: f64 = 1.0;
/// the peak being one of at least this share of the furi's fastest movement;
const TEMPLATE_PEAK_SHARE: f64 = 0.5;
/// where no such peak comes that soon (a still start), long enough to hold this
/// share of the movement of an average [`TEMPLATE_MAX_S`] of the furi, up to half
/// the furi.
const TEMPLATE_MOVEMENT_SHARE: f64 = 0.5;
/// A pass through the boundary pose is looked for this far from where the movement
/// profile put the boundary,
const PASS_REACH_S: f64 = 0.3;
/// closer to the pose than this share of how far the teacher moves from it within
/// the template,
const PASS_CLOSE_SHARE: f64 = 0.1;
/// with the distance growing by this many times the student's standing noise within
const PASS_RISE_NOISE: f64 = 1.0;
/// this much time on both sides, the side outside the furi by at least this share
/// of the side inside,
const PASS_SIDE_S: f64 = 0.15;
const PASS_BALANCE: f64 = 0.2;
/// An outside that rises this many times the standing noise is a pass, balanced or
/// not. Chosen on the dev splits among 1, 1.5, 2, 2.5 and 3 (and never, as before):
/// at 1.5, of the 60-story split's boundaries 14 came nearer the truth by more than
/// 0.02 s and 3 went further (more than 0.05 s off: 63 -> 54), and of its 422 takes
/// 45 went beyond the metamorphic limit at 0.8x or 1.25x, against 51 (the large dev
/// split 22 of 160 against 27); 2 did about as well (12 / 3, 46 and 24), 1 (no
/// balance at all) worse (16 / 5, a synthetic maximum 0.162 -> 0.175 s, 25 of 160).
/// (Chosen with the noise taken frame by frame, before it was seen through the
/// pass's mean.)
const PASS_CLEAR_NOISE: f64 = 1.5;
/// and the student moving at least this share of the teacher's mean speed there.
const PASS_MOVING_SHARE: f64 = 0.2;
/// A dancer stands still at the start of her recording if she moves there at less
/// than this share of her mean speed (summed part speeds; the student's over her
/// session, the teacher's over her furi): a share of her own speed, so that the
/// same take played slower or faster stands or moves alike. On the dev split the
/// synthetic dancers stood at 0.13-0.19 (students, with their marker noise) and
/// 0.04-0.08 (teachers), the real takes cut into phrases began at 0.61-0.85 (the
/// Phoenix dance) and 1.1-3.5 (the Xsens teachers' slow furi); halfway was taken,
/// not tuned. (A first version against the teacher's speed at each boundary
/// flipped with the tempo where a boundary was slow: one synthetic take at 1.25x
/// moved by 0.11 s.)
const STANDING_STILL_SHARE: f64 = 0.5;
/// The distance to the pose is averaged over this much time either side.
const PASS_SMOOTH_S: f64 = 0.02;
/// Where the teacher's file goes on beyond her boundary moving, the movement-profile
/// template is also begun this far outside it ([`Outward`]),
pub const OUTWARD_S: f64 = 1.0;
/// and its fit taken if it costs at most this many times the fit from the boundary
/// inwards,
const OUTWARD_COST_SHARE: f64 = 1.5;
/// at a tempo within this factor of the furi's either way: the boundary lies a second
/// of the teacher's time from where the template begins, and a tempo off by a tenth
/// moves it by a tenth of a second. Chosen on the large dev split's real cuts (their
/// fits alone, before any later step) among 1.1, 1.15, 1.22 and the whole 1.3 of the
/// tempos tried, with costs of 1, 1.5, 2 and 3 times: at 1.1 and 1.5, 13 of 36 such
/// fits came nearer the truth by more than 0.02 s and none went further; at 1.15, 15
/// and 5 (one 0.57 s off), at the whole band 18 and 8.
const OUTWARD_TEMPO_BAND: f64 = 1.1;
/// Not where her file goes on for less than this share of [`OUTWARD_S`]: a few
/// frames outside tell nothing the template from the boundary does not.
pub const OUTWARD_LEAST_SHARE: f64 = 0.5;
/// The student's part speeds at a boundary are fitted over the teacher's window
/// times the furi's tempo (the window her template has as it is slid at that tempo:
/// the same take played slower or faster is then seen through the same window of
/// its movement), except where the student's time to the neighbouring furi beyond
/// the boundary is less than this much of the teacher's time: a slow student's
/// wider window blurs a short ma (a repeat's end and the next furi's start 0.2 s
/// apart crossed by 0.04 s). Chosen on the dev splits among 0 (everywhere), 0.25,
/// 0.5 and 1: see docs/matching.md.
const SCALED_WINDOW_LEAST_GAP_S: f64 = 0.25;

/// How many frames at `rate` the distance to the pose is averaged over either side
/// ([`PASS_SMOOTH_S`]), and so the scale the student's standing noise is measured at
/// ([`Student::standing_noise`]).
pub(crate) fn pass_smoothing(rate: Hz) -> usize {
    (PASS_SMOOTH_S * rate.0).round() as usize
}

/// The student's side: full-rate features (pose dimensions first), the speed of each
/// part ([`crate::body::features::speeds`]), and her standing pose.
#[derive(Clone, Copy, Debug)]
pub struct Student<'a> {
    pub features: &'a Features,
    pub speeds: &'a Features,
    /// Body parts: the pose takes `3 * parts` dimensions, the speeds `parts`.
    pub parts: usize,
    /// The mean features of the standing pose.
    pub standing: &'a [f32],
    /// How much the pose jitters while standing (feature units), seen through the
    /// pass's mean over [`pass_smoothing`] frames either side.
    pub standing_noise: f64,
    /// How fast she moves over the standing pose, as a share of how fast she
    /// moves over the whole session (mean summed part speeds).
    pub standing_stillness: f64,
}

/// What one boundary of the teacher's furi is placed by.
#[derive(Clone, Debug)]
pub struct TeacherEdge {
    /// The speed of each part from the boundary inwards, at the session's rate.
    pub speeds: Features,
    /// The pose at the boundary (pose dimensions only).
    pub pose: Vec<f32>,
    /// How far the teacher moves from that pose within the template.
    pub reach: f64,
    /// The teacher's mean summed part speed within the template (rad/s).
    pub mean_speed: f64,
    /// Her features over the template, for the pose trajectory.
    pub poses: Features,
    /// The template begun outside the furi, where she moves there.
    pub outward: Option<Outward>,
}

/// A movement-profile template begun [`OUTWARD_S`] outside the teacher's furi: where
/// her file goes on beyond the boundary with the movement that leads into it (a furi
/// marked in a recording of the whole story, story.toml giving its span), the
/// student makes that movement too, and it places a boundary that falls in near
/// stillness, where the template from the boundary inwards has only the stillness
/// and the movement after it to go by.
#[derive(Clone, Debug)]
pub struct Outward {
    /// The speed of each part from `outside` frames outside the boundary inwards, at
    /// the session's rate, as long inside as the template from the boundary.
    pub speeds: Features,
    /// How many of its first frames lie outside the furi.
    pub outside: usize,
}

/// The teacher's two boundaries and standing pose.
#[derive(Clone, Debug)]
pub struct Teacher {
    pub start: TeacherEdge,
    pub end: TeacherEdge,
    pub standing: Vec<f32>,
    /// How fast she moves over the standing pose, as a share of how fast she
    /// moves over her furi (mean summed part speeds).
    pub standing_stillness: f64,
}

impl Teacher {
    /// What her boundary `edge` is placed by.
    fn edge(&self, edge: Edge) -> &TeacherEdge {
        match edge {
            Edge::Start => &self.start,
            Edge::End => &self.end,
        }
    }
}

fn summed(row: &[f32], parts: usize) -> f64 {
    row[..parts].iter().map(|v| f64::from(*v)).sum()
}

/// How many frames of `speeds` (summed part speeds, from the boundary inwards) the
/// movement-profile template takes: to the first fast peak, or as much movement as
/// an average second, within bounds.
fn template_frames(speeds: &[f64], rate: Hz) -> usize {
    let n = speeds.len();
    let shortest = ((TEMPLATE_MIN_S * rate.0).round() as usize).clamp(2, n.max(2));
    let longest = ((TEMPLATE_MAX_S * rate.0).round() as usize).max(shortest);
    let fastest = speeds.iter().copied().fold(0.0, f64::max);
    let first_peak = (shortest.max(1)..longest.min(n.saturating_sub(1))).find(|&l| {
        speeds[l] >= TEMPLATE_PEAK_SHARE * fastest
            && speeds[l] >= speeds[l - 1]
            && speeds[l] >= speeds[l + 1]
    });
    if let Some(peak) = first_peak {
        return peak + 1;
    }
    let mean = speeds.iter().sum::<f64>() / n.max(1) as f64;
    let needed = TEMPLATE_MOVEMENT_SHARE * mean * longest as f64;
    let cap = (n / 2).max(longest).min(n);
    let mut sum = 0.0;
    for (l, v) in speeds.iter().enumerate().take(cap) {
        sum += v;
        if l + 1 >= longest && sum >= needed {
            return l + 1;
        }
    }
    cap.max(2).min(n)
}

/// The pose trajectory's template: at least this long (a short stretch of slow
/// movement hardly moves), and no longer than half the furi.
const POSE_TEMPLATE_S: f64 = 1.0;

fn pose_template_frames(speed_frames: usize, features: &Features) -> usize {
    let least = (POSE_TEMPLATE_S * features.rate.0).round() as usize;
    speed_frames
        .max(least.min(features.frames() / 2))
        .min(features.frames())
}

impl TeacherEdge {
    /// The edge of the teacher's furi: `features` and `speeds` are its frames from
    /// the boundary inwards at the session's rate (all of the furi).
    pub fn new(features: &Features, speeds: &Features, parts: usize) -> TeacherEdge {
        let summed_speeds: Vec<f64> = (0..speeds.frames())
            .map(|j| summed(speeds.row(j), parts))
            .collect();
        let frames = template_frames(&summed_speeds, speeds.rate);
        let pose_dims = parts * 3;
        let pose = features.row(0)[..pose_dims].to_vec();
        let reach = (0..frames.min(features.frames()))
            .map(|j| distance(&features.row(j)[..pose_dims], &pose))
            .fold(0.0, f64::max);
        let mean_speed = summed_speeds[..frames].iter().sum::<f64>() / frames.max(1) as f64;
        TeacherEdge {
            speeds: speeds.slice(0..frames),
            pose,
            reach,
            mean_speed,
            poses: features.slice(0..pose_template_frames(frames, features)),
            outward: None,
        }
    }

    /// How many frames the movement-profile template has.
    pub fn template_frames(&self) -> usize {
        self.speeds.frames()
    }

    /// Takes `speeds` (part speeds from `outside` frames outside the boundary inwards)
    /// as the outward template, if she moves outside the boundary: at no less than
    /// [`STANDING_STILL_SHARE`] of her mean speed over her furi (`furi_speed`), the
    /// share below which a dancer stands still. A teacher recorded alone stands
    /// there, and the student does something else (the furi before, a ma).
    pub fn with_outward(
        mut self,
        speeds: Features,
        outside: usize,
        (parts, furi_speed): (usize, f64),
    ) -> TeacherEdge {
        if outside == 0 || speeds.frames() <= outside {
            return self;
        }
        let moving = features::mean_summed_speed(&speeds, parts, outside);
        if moving >= STANDING_STILL_SHARE * furi_speed {
            self.outward = Some(Outward { speeds, outside });
        }
        self
    }
}

fn distance(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from(x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// How far (frames) a pass may lie from the movement profile's place for the same
/// boundary before the two are in dispute: half the pass's reach, at the furi's
/// tempo (session frames per teacher frame).
pub(crate) fn disputed_beyond(rate: Hz, tempo: f64) -> f64 {
    0.5 * PASS_REACH_S * rate.0 * tempo
}

/// How a boundary was placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Placing {
    /// Where the student passes through the boundary pose; the movement profile
    /// had put it at `profile.frame`.
    Pass { profile: BoundaryFit },
    /// By the movement profile, with its fit.
    Profile(BoundaryFit),
    /// By the pose trajectory, where the movement profile (`profile`) fitted as
    /// well elsewhere.
    Pose { profile: BoundaryFit },
    /// By the movement profile over samples filled where the student was not seen.
    Filled(BoundaryFit),
    /// Where the first pass put it: nothing fitted.
    FirstPass,
    /// Onto the neighbouring furi's boundary, more certain, that this one crossed
    /// (`fit` is the neighbour's).
    Neighbour(BoundaryFit),
}

impl Placing {
    /// How the report names it.
    pub fn name(self) -> &'static str {
        match self {
            Placing::Pass { .. } => "pass",
            Placing::Profile(_) => "movement",
            Placing::Pose { .. } => "pose",
            Placing::Filled(_) => "filled",
            Placing::FirstPass => "first pass",
            Placing::Neighbour(_) => "neighbour",
        }
    }

    /// The movement profile's fit near the boundary, if one was made.
    pub fn fit(self) -> Option<BoundaryFit> {
        match self {
            Placing::Pass { profile: fit }
            | Placing::Pose { profile: fit }
            | Placing::Profile(fit)
            | Placing::Filled(fit)
            | Placing::Neighbour(fit) => Some(fit),
            Placing::FirstPass => None,
        }
    }
}

/// The student's time to the furi found before one and to the one found after it in
/// her session (None: none there).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Beside {
    pub before: Option<Seconds>,
    pub after: Option<Seconds>,
}

/// One placed boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    /// Session frames, fractional.
    pub frame: f64,
    pub placing: Placing,
}

impl Placed {
    /// The same boundary `frames` later: placed in a part of the session that
    /// begins there.
    fn later_by(self, frames: f64) -> Placed {
        let later = |fit: BoundaryFit| BoundaryFit {
            frame: fit.frame + frames,
            ..fit
        };
        Placed {
            frame: self.frame + frames,
            placing: match self.placing {
                Placing::Pass { profile } => Placing::Pass {
                    profile: later(profile),
                },
                Placing::Profile(fit) => Placing::Profile(later(fit)),
                Placing::Pose { profile } => Placing::Pose {
                    profile: later(profile),
                },
                Placing::Filled(fit) => Placing::Filled(later(fit)),
                Placing::FirstPass => Placing::FirstPass,
                Placing::Neighbour(fit) => Placing::Neighbour(later(fit)),
            },
        }
    }
}

/// Where the student was not seen near the boundary, the movement profile over the
/// samples filled over the gap, a better guess than the first pass's coarse frame;
/// else the first pass's. A fit at the window's edge says only that the best place
/// lies beyond it: over filled samples that is no place at all.
fn placed_over_filled(
    speeds: Profile<'_>,
    template: Profile<'_>,
    edge: Edge,
    search: Search,
) -> Placed {
    fn over_filled<'a>(p: Profile<'a>) -> Profile<'a> {
        Profile { filled: &[], ..p }
    }
    let inside = |fit: &BoundaryFit| (fit.frame - search.guess).abs() < search.window as f64 - 1.0;
    let fit = boundary::place(&over_filled(speeds), &over_filled(template), edge, search);
    match fit.filter(inside) {
        // The fit saw the filled samples as if seen: its certainty must not.
        Some(fit) => Placed {
            frame: fit.frame,
            placing: Placing::Filled(BoundaryFit {
                unseen_share: boundary::unseen_share(&speeds, &template, edge, search),
                ..fit
            }),
        },
        None => Placed {
            frame: search.guess,
            placing: Placing::FirstPass,
        },
    }
}

/// The posture offset of the student from the teacher, per pose dimension: the
/// difference of their standing poses (another body or marker placement shifts
/// every pose alike), if both stood still there ([`STANDING_STILL_SHARE`]); else
/// None, not known. A take that does not begin standing has no standing pose: the
/// mean of its first moments is a pose of the movement, another one at another
/// tempo, and an offset from it moves the boundaries with the tempo (a real take cut
/// into phrases played at 0.75x: the distance at every pass rose from 0.11 to 0.35,
/// above the pass's limit). A stillness that is not a number (a recording with no
/// movement at all) is not still.
fn posture_offset(student: &Student<'_>, teacher: &Teacher, dims: usize) -> Option<Vec<f32>> {
    let still = student.standing_stillness < STANDING_STILL_SHARE
        && teacher.standing_stillness < STANDING_STILL_SHARE;
    still.then(|| {
        (0..dims)
            .map(|d| student.standing[d] - teacher.standing[d])
            .collect()
    })
}

/// Places one boundary near the first pass's `guess` (frames); `tempo` is the furi's
/// mean (session frames per teacher frame), `window` how far it may move.
fn place_edge(
    student: &Student<'_>,
    teacher: &Teacher,
    edge: Edge,
    guess: usize,
    tempo: f64,
    window: usize,
) -> Placed {
    let rate = student.features.rate;
    let of_edge = teacher.edge(edge);
    let speeds = Profile {
        series: student.speeds.series(),
        filled: &student.speeds.filled,
    };
    let template = Profile {
        series: of_edge.speeds.series(),
        filled: &of_edge.speeds.filled,
    };
    let search = Search {
        guess: guess as f64,
        tempo,
        window,
        rival_frames: boundary::RIVAL_S * rate.0 * tempo,
        rate,
    };
    let Some(inward) = boundary::place(&speeds, &template, edge, search) else {
        return placed_over_filled(speeds, template, edge, search);
    };
    let fit = of_edge
        .outward
        .as_ref()
        .and_then(|outward| fitted_from_outside(&speeds, outward, edge, search, inward))
        .unwrap_or(inward);
    let posture = posture_offset(student, teacher, of_edge.pose.len());
    let target: Vec<f32> = match &posture {
        Some(offset) => of_edge
            .pose
            .iter()
            .zip(offset)
            .map(|(p, o)| p + o)
            .collect(),
        None => of_edge.pose.clone(),
    };
    // The pass is judged at the student's own tempo over the furi, so that the same
    // take played slower or faster passes or rests alike; not at the profile fit's
    // tempo, which is only as sure as the fit and slides along the valley of offset
    // and tempo where it fits about as well.
    let rule = PassRule {
        close: PASS_CLOSE_SHARE * of_edge.reach,
        rise: PASS_RISE_NOISE * student.standing_noise,
        side: (PASS_SIDE_S * rate.0 * tempo).max(1.0),
        balance: PASS_BALANCE,
        clear: PASS_CLEAR_NOISE * student.standing_noise,
        moving: PASS_MOVING_SHARE * of_edge.mean_speed / tempo,
        smooth: pass_smoothing(rate),
    };
    let pose = Profile {
        series: student.features.series(),
        filled: &student.features.filled,
    };
    let reach = (PASS_REACH_S * rate.0 * tempo).round() as usize;
    match pass_through(
        &pose,
        &speeds,
        student.parts,
        &target,
        rule,
        Around {
            guess: fit.frame,
            reach,
            inwards: if edge == Edge::Start { 1.0 } else { -1.0 },
        },
    ) {
        Some(frame) => Placed {
            frame,
            placing: Placing::Pass { profile: fit },
        },
        None => placed_by_pose_if_undecided(
            student,
            of_edge,
            Undecided {
                speeds,
                template,
                edge,
                fit,
                search,
                posture_known: posture.is_some(),
                profile_cost: inward.cost,
            },
        ),
    }
}

/// The fit of the template begun outside the furi, as a fit of the boundary, where it
/// fits about as well as the template from the boundary (`inward`) and at about the
/// furi's tempo ([`OUTWARD_COST_SHARE`], [`OUTWARD_TEMPO_BAND`]).
fn fitted_from_outside(
    speeds: &Profile<'_>,
    outward: &Outward,
    edge: Edge,
    search: Search,
    inward: BoundaryFit,
) -> Option<BoundaryFit> {
    let template = Profile {
        series: outward.speeds.series(),
        filled: &outward.speeds.filled,
    };
    // The template's first frame lies `outside` of the teacher's frames outwards.
    let inwards_from_first = |tempo: f64| edge.inwards() * outward.outside as f64 * tempo;
    let shifted = Search {
        guess: search.guess - inwards_from_first(search.tempo),
        ..search
    };
    let fit = boundary::place(speeds, &template, edge, shifted)?;
    let tempo_ratio = fit.tempo / search.tempo;
    let agrees = f64::from(fit.cost) <= OUTWARD_COST_SHARE * f64::from(inward.cost)
        && tempo_ratio.ln().abs() <= OUTWARD_TEMPO_BAND.ln();
    agrees.then(|| {
        let frame = fit.frame + inwards_from_first(fit.tempo);
        BoundaryFit {
            frame,
            moved: Seconds((frame - search.guess).abs() / search.rate.0),
            ..fit
        }
    })
}

/// A movement profile's fit, with what it was fitted on.
struct Undecided<'a> {
    speeds: Profile<'a>,
    template: Profile<'a>,
    edge: Edge,
    fit: BoundaryFit,
    search: Search,
    /// Whether the posture offset is known ([`posture_offset`]).
    posture_known: bool,
    /// The cost of the template's fit from the boundary inwards (`fit` may be the
    /// outward template's, [`fitted_from_outside`]): what its cost elsewhere is
    /// measured against.
    profile_cost: f32,
}

/// The movement profile's place, unless a rival place fits almost as well: then
/// towards the pose trajectory's ([`trajectory`]), within the same window around the
/// first pass, by how little the profile tells its places apart and how nearly as
/// well it fits at the pose's ([`trajectory::pose_share`]: the pose decides only
/// between places the profile cannot tell apart).
fn placed_by_pose_if_undecided(
    student: &Student<'_>,
    of_edge: &TeacherEdge,
    undecided: Undecided<'_>,
) -> Placed {
    let Undecided { fit, search, .. } = undecided;
    let by_profile = Placed {
        frame: fit.frame,
        placing: Placing::Profile(fit),
    };
    if trajectory::pose_share(fit.margin(), 1.0) == 0.0 {
        return by_profile;
    }
    // Where the posture offset is known, the mean difference over the template is
    // taken for it; where it is not, the mean would take up a slow, even drift of the
    // pose, which is what a shift in time looks like there: none is taken, as for
    // the pass.
    let no_offset = vec![0.0f64; of_edge.pose.len()];
    let poses = Poses {
        student: Profile {
            series: student.features.series(),
            filled: &student.features.filled,
        },
        template: Profile {
            series: of_edge.poses.series(),
            filled: &of_edge.poses.filled,
        },
        dims: of_edge.pose.len(),
        posture: if undecided.posture_known {
            None
        } else {
            Some(&no_offset)
        },
    };
    let edge = undecided.edge;
    // How many times its best the profile costs at a place.
    let worse_at = |frame: f64| {
        let offset = frame.round() as i64;
        boundary::best_tempo_among(&undecided.speeds, &undecided.template, edge, search, offset)
            .map_or(f64::INFINITY, |(_, _, cost)| {
                f64::from(cost)
                    / f64::from(undecided.profile_cost).max(f64::from(f32::MIN_POSITIVE))
            })
    };
    let Some(by_pose) = trajectory::place(&poses, edge, search) else {
        return by_profile;
    };
    let share = trajectory::pose_share(fit.margin(), worse_at(by_pose));
    if share == 0.0 {
        return by_profile;
    }
    Placed {
        frame: fit.frame + share * (by_pose - fit.frame),
        placing: if share >= 0.5 {
            Placing::Pose { profile: fit }
        } else {
            Placing::Profile(fit)
        },
    }
}

/// The student's part speeds fitted over the teacher's window
/// ([`features::SPEED_HALF_WINDOW_S`]) times the furi's `tempo`, in whole frames: the
/// window her template has as it is slid at that tempo,
/// in the frames of the session a boundary near `guess` is placed from (`reach`
/// either side): her copy of those frames and their first frame. None where the
/// window is the session's own, or where `gap`, her time to the neighbouring furi
/// beyond the boundary (None: none there), is shorter than
/// [`SCALED_WINDOW_LEAST_GAP_S`] of the teacher's time.
fn at_tempo(
    student: &Student<'_>,
    tempo: f64,
    gap: Option<Seconds>,
    (guess, reach): (usize, usize),
) -> Option<(usize, Features, Features)> {
    let rate = student.features.rate;
    let own = features::speed_half_window(rate);
    let k = ((features::SPEED_HALF_WINDOW_S * tempo * rate.0).round() as usize).max(1);
    let short_ma = gap.is_some_and(|gap| gap.0 / tempo < SCALED_WINDOW_LEAST_GAP_S);
    if k == own || short_ma {
        return None;
    }
    let n = student.features.frames();
    // And the speeds' window beyond them, so that each is fitted as over the session.
    let first = guess.saturating_sub(reach + k);
    let frames = student
        .features
        .slice(first..(guess + reach + k + 1).min(n));
    let speeds = features::speeds_over(&frames, student.parts, k);
    Some((first, frames, speeds))
}

/// Places one boundary as [`place_edge`] does, with the student's speeds fitted at
/// the furi's tempo where [`at_tempo`] gives them.
fn place_edge_at_tempo(
    student: &Student<'_>,
    teacher: &Teacher,
    edge: Edge,
    (guess, gap): (usize, Option<Seconds>),
    tempo: f64,
    window: usize,
) -> Placed {
    let of_edge = teacher.edge(edge);
    let rate = student.features.rate;
    // Every frame the fits read, and a second more: the window, the longer template
    // slid at the slowest tempo tried, the pass's reach and its sides.
    let template = of_edge
        .outward
        .as_ref()
        .map_or(0, |o| o.speeds.frames())
        .max(of_edge.speeds.frames()) as f64;
    let beyond =
        (template * boundary::TEMPO_SPREAD + (PASS_REACH_S + PASS_SIDE_S + 1.0) * rate.0) * tempo;
    let reach = window + beyond.ceil() as usize;
    let Some((first, frames, speeds)) = at_tempo(student, tempo, gap, (guess, reach)) else {
        return place_edge(student, teacher, edge, guess, tempo, window);
    };
    let local = Student {
        features: &frames,
        speeds: &speeds,
        ..*student
    };
    place_edge(&local, teacher, edge, guess - first, tempo, window).later_by(first as f64)
}

/// Both boundaries of a first-pass furi `(start, end)` (inclusive full-rate frames);
/// `tempo` is its mean (session frames per teacher frame), `beside` the student's
/// time to the furi found next to it. A furi whose placed boundaries would cross
/// keeps the first pass's.
pub fn place(
    student: &Student<'_>,
    teacher: &Teacher,
    (start, end): (usize, usize),
    tempo: f64,
    beside: Beside,
) -> (Placed, Placed) {
    let rate = student.features.rate;
    let window = (rate.0 * WINDOW_S)
        .max(WINDOW_SHARE * (end - start) as f64)
        .round() as usize;
    let (s, e) = rayon::join(
        || {
            place_edge_at_tempo(
                student,
                teacher,
                Edge::Start,
                (start, beside.before),
                tempo,
                window,
            )
        },
        || {
            place_edge_at_tempo(
                student,
                teacher,
                Edge::End,
                (end, beside.after),
                tempo,
                window,
            )
        },
    );
    if e.frame > s.frame {
        (s, e)
    } else {
        let first = |frame: usize| Placed {
            frame: frame as f64,
            placing: Placing::FirstPass,
        };
        (first(start), first(end))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_ends_at_the_first_fast_peak() {
        let rate = Hz(100.0);
        // Still 10 frames, a bell to 10 at frame 50, a bigger bell later.
        let speeds: Vec<f64> = (0..300)
            .map(|i| {
                let x = i as f64;
                10.0 * (-((x - 50.0) / 15.0).powi(2)).exp()
                    + 12.0 * (-((x - 200.0) / 20.0).powi(2)).exp()
            })
            .collect();
        assert_eq!(template_frames(&speeds, rate), 51);
    }

    /// One part's speed at `t` teacher frames (100 Hz) from her start: the movement
    /// before the furi coming to rest half a second before it, stillness, the furi's
    /// first movement 1.2 s after it.
    fn speed_through_a_stillness(t: f64) -> f32 {
        let bell = |at: f64, width: f64| (-((t - at) / width).powi(2)).exp();
        (0.05 + 5.0 * bell(-80.0, 15.0) + 5.0 * bell(120.0, 15.0)) as f32
    }

    /// The student's speeds: the teacher's played at `tempo` with her boundary at
    /// frame 500 and a little noise, at 100 Hz.
    fn student_through_a_stillness(tempo: f64) -> Features {
        let data = (0..1200)
            .map(|i| {
                let noise = 0.02 * ((i as f64 * 12.9898).sin() * 43758.5453).fract() as f32;
                speed_through_a_stillness((i as f64 - 500.0) / tempo) + noise.abs()
            })
            .collect();
        Features {
            rate: Hz(100.0),
            dims: 1,
            data,
            filled: Vec::new(),
        }
    }

    /// The teacher's template from `outside` frames outside her start to `inside`
    /// frames inside it.
    fn teacher_from(outside: usize, inside: usize) -> Features {
        Features {
            rate: Hz(100.0),
            dims: 1,
            data: (0..outside + inside)
                .map(|j| speed_through_a_stillness(j as f64 - outside as f64))
                .collect(),
            filled: Vec::new(),
        }
    }

    /// The outward template's fit, if taken, of a student at `student_tempo`,
    /// searched for at `search_tempo`, the first pass 0.2 s late.
    fn outward_fit_through_a_stillness(
        student_tempo: f64,
        search_tempo: f64,
    ) -> Option<BoundaryFit> {
        let student = student_through_a_stillness(student_tempo);
        let speeds = Profile {
            series: student.series(),
            filled: &student.filled,
        };
        let inward = teacher_from(0, 160);
        let search = Search {
            guess: 520.0,
            tempo: search_tempo,
            window: 60,
            rival_frames: 25.0,
            rate: Hz(100.0),
        };
        let template = Profile {
            series: inward.series(),
            filled: &inward.filled,
        };
        let fit = boundary::place(&speeds, &template, Edge::Start, search).expect("a fit");
        let outward = Outward {
            speeds: teacher_from(100, 160),
            outside: 100,
        };
        fitted_from_outside(&speeds, &outward, Edge::Start, search, fit)
    }

    #[test]
    fn the_movement_before_a_still_start_places_it_at_the_furis_tempo() {
        let outward = outward_fit_through_a_stillness(1.05, 1.0)
            .expect("the outward template fits at the furi's tempo");
        assert!((outward.frame - 500.0).abs() < 2.0, "{}", outward.frame);
        assert!((outward.moved.0 - 0.2).abs() < 0.02, "{:?}", outward.moved);
        // Far from the furi's tempo the stillness could be any length: not taken.
        let outward = outward_fit_through_a_stillness(1.25, 1.0);
        assert!(outward.is_none(), "{outward:?}");
    }

    #[test]
    fn a_still_start_takes_a_longer_template() {
        let rate = Hz(100.0);
        // Nothing for 1.5 s, then movement.
        let speeds: Vec<f64> = (0..600).map(|i| if i < 150 { 0.01 } else { 5.0 }).collect();
        let frames = template_frames(&speeds, rate);
        assert!(frames > 150 && frames <= 300, "{frames}");
    }

    /// One part turning at an uneven rate, 100 Hz.
    fn one_part_turning(frames: usize) -> Features {
        let data = (0..frames)
            .flat_map(|i| {
                let t = i as f64 / 100.0;
                let angle = t + 0.3 * (3.0 * t).sin();
                [angle.cos() as f32, angle.sin() as f32, 0.0]
            })
            .collect();
        Features {
            rate: Hz(100.0),
            dims: 3,
            data,
            filled: Vec::new(),
        }
    }

    #[test]
    fn a_boundary_is_placed_on_speeds_fitted_over_the_teachers_window_at_the_furis_tempo() {
        let features = one_part_turning(2000);
        let own = features::speeds_over(&features, 1, features::speed_half_window(Hz(100.0)));
        let student = Student {
            features: &features,
            speeds: &own,
            parts: 1,
            standing: &[1.0, 0.0, 0.0],
            standing_noise: 0.0,
            standing_stillness: 0.1,
        };
        // 0.08 s at 1.25 times the teacher's tempo: 10 frames either side, not 8.
        let (first, frames, speeds) =
            at_tempo(&student, 1.25, None, (1000, 300)).expect("a window of its own");
        assert_eq!((first, frames.frames()), (690, 621));
        // Within reach of the boundary, as if fitted over the whole session.
        let over_the_session = features::speeds_over(&features, 1, 10);
        assert_eq!(
            speeds.data[700 - first..=1300 - first],
            over_the_session.data[700..=1300]
        );
        // At the teacher's tempo, or a ma of less than a quarter second of her time
        // beyond the boundary: the session's own speeds.
        assert!(at_tempo(&student, 1.0, None, (1000, 300)).is_none());
        assert!(at_tempo(&student, 1.25, Some(Seconds(0.3)), (1000, 300)).is_none());
        assert!(at_tempo(&student, 1.25, Some(Seconds(0.32)), (1000, 300)).is_some());
    }

    #[test]
    fn a_boundary_placed_in_a_part_of_the_session_keeps_its_fit_with_it() {
        let fit = BoundaryFit {
            frame: 9.5,
            cost: 0.1,
            tempo: 1.0,
            rival_cost: 1.0,
            unseen_share: 0.0,
            moved: Seconds(0.1),
        };
        let placed = Placed {
            frame: 10.0,
            placing: Placing::Pass { profile: fit },
        }
        .later_by(100.0);
        assert_eq!(placed.frame, 110.0);
        assert_eq!(placed.placing.fit().map(|f| f.frame), Some(109.5));
    }
}
