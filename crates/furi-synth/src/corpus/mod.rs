//! The evaluation corpus (`furi make-corpus OUT`): capture folders made to break the
//! assumptions of the bundled samples, to measure furi on motion it was not designed
//! around.
//!
//! Two splits with disjoint seeds and takes: `dev`, to try methods and parameters on,
//! and `test`, only to measure. Each is a capture folder with `ground_truth.json`
//! for `furi eval`:
//!
//! - **synthetic stories** of random furi ([`phrases`]) danced by a flowing dancer
//!   ([`flow`]): furi that flow into each other through small "ma" movements or
//!   follow at once (no held pose between them), or are separated by a short hold or
//!   a repositioning step; tempo 0.7-1.4 that changes inside a furi, and every key's
//!   timing jittered; amplitude 70-100 %; body heights 1.45-1.83 m; waist markers
//!   misplaced by up to 15 mm; marker noise 0.4-1.5 mm; short occlusions on any marker
//!   and long ones on the waist markers; a skipped furi and a repeated one in every
//!   story; teacher and student at different rates (60, 100, 120 Hz); every other
//!   story without story.toml (the motion rule sets the teacher's spans); every third
//!   danced stopping for a moment at every key (as the samples are), the others
//!   flowing through their keys.
//! - **real motion** ([`real`]): phrases cut from real takes, the student the same
//!   take warped in time, turned, moved, resampled and with noise. `dev` cuts the
//!   Phoenix dance and the Xsens take; `test` cuts the Xsens take at other points and
//!   the Motive tennis serve, which `dev` never sees.
//!
//! With [`Pauses::Short`] (`--short-pauses`) the ma and holds between furi are short,
//! the stories otherwise the same.
//!
//! Truth is the continuous time (microseconds) of each furi's first and last key in
//! the student's take, not snapped to frames.

pub mod flow;
pub mod phrases;
pub mod real;

use super::body::{Body, MARKERS, Placement, marker};
use super::capture::{Occlusion, capture_motion};
use super::choreography::Furi;
use super::dancer::{Dancer, Style};
use super::kinematics::markers;
use super::pose::Dof;
use super::rng::{Rng, fnv1a};
use super::timeline::Placing;
use flow::{Dancing, FlowBuilder};
use furi_core::compare::truth::{GroundTruth, SessionTruth, TeacherTruth, TruthSpan, round6};
use furi_core::read::readers::native_csv::write_with_precision;
use furi_core::recording::Recording;
use furi_core::units::{Hz, Seconds};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

/// Which part of the corpus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// Methods and parameters are chosen on this split.
    Dev,
    /// Only measured.
    Test,
}

impl Split {
    pub fn name(self) -> &'static str {
        match self {
            Split::Dev => "dev",
            Split::Test => "test",
        }
    }
}

/// How big a corpus to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size {
    pub stories: usize,
    /// Real cases per real take.
    pub real_cases: usize,
}

impl Size {
    /// The corpus docs/matching.md reports.
    pub const FULL: Size = Size {
        stories: 5,
        real_cases: 3,
    };
    /// A smaller one for `cargo test`.
    pub const SMALL: Size = Size {
        stories: 2,
        real_cases: 1,
    };
}

/// How long what students do between two furi lasts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pauses {
    /// The corpus's own: a ma of 0.4-1.2 s, a hold of 0.2-0.8 s.
    Corpus,
    /// A ma of 0.1-0.35 s, a hold of 0.1-0.3 s: between two furi the student is
    /// hardly apart from a cut, which a boundary rule must not mistake for one. The
    /// same draws as [`Pauses::Corpus`], so the stories are otherwise the same.
    Short,
}

impl Pauses {
    fn ma_s(self) -> (f64, f64) {
        match self {
            Pauses::Corpus => (0.4, 1.2),
            Pauses::Short => (0.1, 0.35),
        }
    }

    fn hold_s(self) -> (f64, f64) {
        match self {
            Pauses::Corpus => (0.2, 0.8),
            Pauses::Short => (0.1, 0.3),
        }
    }
}

/// The rates teacher and student files are captured at.
const RATES: [f64; 3] = [60.0, 100.0, 120.0];

/// One synthetic story: its furi, its teacher, whether story.toml is written.
struct StoryPlan {
    name: String,
    furi: Vec<Furi>,
    teacher: Dancer,
    teacher_rate: Hz,
    story_toml: bool,
    /// Whether everybody stops at every key of this story (else they flow through).
    rests_at_keys: bool,
    seed: u64,
    pauses: Pauses,
}

impl StoryPlan {
    /// A take of this story by `dancer`, starting at `start`.
    fn builder<'a>(&self, dancer: &'a Dancer, start: Placing) -> FlowBuilder<'a> {
        let builder = FlowBuilder::new(dancer, start);
        if self.rests_at_keys {
            builder.resting_at_keys()
        } else {
            builder
        }
    }
}

fn story_plan(split: Split, index: usize, pauses: Pauses) -> StoryPlan {
    let seed = fnv1a(&format!("corpus {} story {index}", split.name()));
    let mut rng = Rng::derive(seed, "story");
    let count = 3 + rng.below(2);
    let furi = phrases::random_story(&mut rng, count);
    let teacher_seed = Rng::derive(seed, "teacher").next_u64();
    let mut teacher = Dancer::teacher();
    teacher.name = format!("teacher {index}");
    teacher.seed = teacher_seed;
    teacher.body = Body::varied(
        rng.range(1540.0, 1700.0),
        &mut Rng::derive(teacher_seed, "body"),
    );
    teacher.placement = Placement::random(&mut Rng::derive(teacher_seed, "placement"), 3.0);
    StoryPlan {
        name: format!("{}_{}", split.name(), index + 1),
        furi,
        teacher,
        teacher_rate: Hz(RATES[rng.below(RATES.len())]),
        // Every other story leaves the teacher's spans to the motion rule; every third
        // is danced stopping at each key.
        story_toml: index.is_multiple_of(2),
        rests_at_keys: index % 3 == 2,
        seed,
        pauses,
    }
}

/// A student of the corpus: body, marker placement (waist markers up to 15 mm off)
/// and style.
fn student(seed: u64, name: String) -> Dancer {
    let mut rng = Rng::derive(seed, "student");
    let mut amplitude = [0.0; 5];
    let overall = rng.range(0.7, 1.0);
    for a in &mut amplitude {
        *a = (overall + rng.symmetric(0.05)).clamp(0.7, 1.0);
    }
    let mut offsets = [0.0; Dof::COUNT];
    for dof in Dof::ALL {
        offsets[dof.index()] = match dof.group() {
            super::pose::DofGroup::Travel | super::pose::DofGroup::Turn => 0.0,
            _ => rng.symmetric(3.0),
        };
    }
    let mut placement = Placement::random(&mut Rng::derive(seed, "placement"), 4.0);
    for m in [marker(19), marker(20), marker(21)] {
        placement.offsets[m] = glam::DVec3::new(
            rng.symmetric(15.0),
            rng.symmetric(15.0),
            rng.symmetric(15.0),
        );
    }
    Dancer {
        name,
        seed,
        body: Body::varied(rng.range(1450.0, 1830.0), &mut Rng::derive(seed, "body")),
        placement,
        style: Style {
            tempo: rng.range(0.7, 1.4),
            timing_jitter: 0.12,
            warp: 0.0,
            amplitude,
            offsets,
            sway: rng.range(0.5, 1.5),
            noise_mm: rng.range(0.4, 1.5),
            occlusions: true,
            take_spread: 0.03,
        },
    }
}

/// How a student dances one furi in one take: the tempo changes once inside the furi
/// (at a random key, from one factor to another, both within 0.7-1.4), every key's
/// timing strays by up to 12 %, the amplitude by 3 % from take to take.
fn dancing(dancer: &Dancer, furi: &Furi, rng: &mut Rng) -> Dancing {
    let style = &dancer.style;
    let tempo = |rng: &mut Rng| (style.tempo * rng.range(0.85, 1.18)).clamp(0.7, 1.4);
    let (before, after) = (tempo(rng), tempo(rng));
    let change = rng.below(furi.keys.len());
    let keys = furi
        .keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let factor = if k < change { before } else { after };
            let jitter = |rng: &mut Rng| 1.0 + rng.symmetric(style.timing_jitter);
            (
                key.transition * factor * jitter(rng),
                key.hold * factor * jitter(rng),
            )
        })
        .collect();
    let amplitude = style
        .amplitude
        .map(|a| a * (1.0 + rng.symmetric(style.take_spread)));
    Dancing { keys, amplitude }
}

/// What the student does between two furi.
fn between(builder: &mut FlowBuilder, rng: &mut Rng, pauses: Pauses) {
    let kind = rng.uniform();
    if kind < 0.35 {
        // Straight on: the next furi starts as this one ends, without stopping.
    } else if kind < 0.7 {
        let (shortest, longest) = pauses.ma_s();
        let seconds = rng.range(shortest, longest);
        builder.ma(rng, seconds);
    } else if kind < 0.85 {
        let (shortest, longest) = pauses.hold_s();
        builder.hold(rng.range(shortest, longest));
    } else {
        builder.hold(rng.range(0.3, 0.8));
        let (distance, direction) = (
            rng.range(60.0, 200.0),
            rng.range(0.0, std::f64::consts::TAU),
        );
        builder.step(
            distance * direction.cos(),
            distance * direction.sin(),
            rng.sign() * rng.range(10.0, 35.0),
            0.8,
        );
        builder.hold(rng.range(0.4, 1.0));
    }
}

fn random_placing(rng: &mut Rng) -> Placing {
    Placing {
        x: rng.symmetric(1500.0),
        z: rng.symmetric(1500.0),
        yaw: rng.range(-180.0, 180.0),
    }
}

/// Occlusions of a corpus take, none in its first second: four to seven short gaps
/// (0.03-0.2 s) on any marker, one of them on a waist marker; often a long gap
/// (0.3-0.9 s) on a waist marker, which leaves those frames without a body frame; and
/// sometimes a long gap (0.5-1.2 s) on an arm or head marker.
fn occlusions(rng: &mut Rng, frames: usize, rate: Hz) -> Vec<Occlusion> {
    let first = rate.frames_in(Seconds(1.0)).0;
    let last = frames.saturating_sub(rate.frames_in(Seconds(0.3)).0);
    if last <= first + rate.frames_in(Seconds(1.5)).0 {
        return Vec::new();
    }
    let waist = [marker(19), marker(20), marker(21)];
    let mut gaps = Vec::new();
    let mut gap = |m: usize, seconds: f64, rng: &mut Rng| {
        let len = ((seconds * rate.0).round() as usize).max(1);
        let start = first + rng.below(last.saturating_sub(first + len).max(1));
        gaps.push(Occlusion {
            marker: m,
            frames: start..(start + len).min(frames),
        });
    };
    gap(waist[rng.below(3)], rng.range(0.03, 0.2), rng);
    for _ in 0..3 + rng.below(4) {
        gap(rng.below(MARKERS), rng.range(0.03, 0.2), rng);
    }
    if rng.chance(0.6) {
        gap(waist[rng.below(3)], rng.range(0.3, 0.9), rng);
    }
    if rng.chance(0.5) {
        let limbs = [2, 3, 4, 9, 10, 14, 15, 32].map(marker);
        gap(limbs[rng.below(limbs.len())], rng.range(0.5, 1.2), rng);
    }
    gaps
}

/// Renders a flowing take of `dancer` to a recording at `rate`.
fn render(
    dancer: &Dancer,
    builder: FlowBuilder,
    rate: Hz,
    rng: &mut Rng,
    occluded: bool,
) -> io::Result<(Recording, Vec<super::timeline::FuriTime>)> {
    let (flow, spans) = builder.finish(&mut Rng::derive(rng.next_u64(), "sway"));
    let frames = (flow.duration() * rate.0).floor() as usize + 1;
    let gaps = if occluded {
        occlusions(&mut Rng::derive(rng.next_u64(), "occlusions"), frames, rate)
    } else {
        Vec::new()
    };
    let at = |t: f64| markers(&dancer.body, &dancer.placement, &flow.sample(t));
    let recording = capture_motion(
        &at,
        dancer.style.noise_mm,
        rate,
        frames,
        &mut Rng::derive(rng.next_u64(), "noise"),
        &gaps,
    )
    .map_err(io::Error::other)?;
    Ok((recording, spans))
}

/// One teacher file: standing 1-2 s, the furi as written, standing 1 s.
fn render_teacher(plan: &StoryPlan, furi: &Furi) -> io::Result<(Recording, TruthSpan)> {
    let mut rng = Rng::derive(plan.seed, &format!("teacher {}", furi.name));
    let mut builder = plan.builder(&plan.teacher, random_placing(&mut rng));
    builder.hold(rng.range(1.0, 2.0));
    builder.furi(furi, &Dancing::exact(furi));
    builder.hold(1.0);
    let (recording, spans) = render(&plan.teacher, builder, plan.teacher_rate, &mut rng, false)?;
    let span = spans
        .first()
        .map(|s| exact_span(&s.name, s.start, s.end))
        .ok_or_else(|| io::Error::other("the teacher's take has no furi"))?;
    Ok((recording, span))
}

/// Take `take` (2, 3, ...) of one furi by the teacher, laid out as her first: she
/// never dances it twice the same way (tempo within +-6 %, each key's timing within
/// +-3 %, amplitude within +-3 %).
fn render_teacher_take(
    plan: &StoryPlan,
    furi: &Furi,
    take: u32,
) -> io::Result<(Recording, TruthSpan)> {
    let mut rng = Rng::derive(plan.seed, &format!("teacher {} take {take}", furi.name));
    let tempo = 1.0 + rng.symmetric(0.06);
    let keys = furi
        .keys
        .iter()
        .map(|k| {
            (
                k.transition * tempo * (1.0 + rng.symmetric(0.03)),
                k.hold * tempo * (1.0 + rng.symmetric(0.03)),
            )
        })
        .collect();
    let amplitude = [1.0; 5].map(|a: f64| a * (1.0 + rng.symmetric(0.03)));
    let mut builder = plan.builder(&plan.teacher, random_placing(&mut rng));
    builder.hold(rng.range(1.0, 2.0));
    builder.furi(furi, &Dancing { keys, amplitude });
    builder.hold(1.0);
    let (recording, spans) = render(&plan.teacher, builder, plan.teacher_rate, &mut rng, false)?;
    let span = spans
        .first()
        .map(|s| exact_span(&format!("{}.take{take}", s.name), s.start, s.end))
        .ok_or_else(|| io::Error::other("the teacher's take has no furi"))?;
    Ok((recording, span))
}

fn exact_span(name: &str, start: f64, end: f64) -> TruthSpan {
    TruthSpan {
        name: name.to_string(),
        start: Seconds(round6(start)),
        end: Seconds(round6(end)),
    }
}

/// What one session of a story dances.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Order {
    All,
    Skip(usize),
    Repeat(usize),
    /// Another movement, not of the story, danced in the place of this furi: the
    /// furi is absent and nothing may be found there.
    Substitute(usize),
}

impl Order {
    fn indices(&self, count: usize) -> Vec<usize> {
        match *self {
            Order::All | Order::Substitute(_) => (0..count).collect(),
            Order::Skip(k) => (0..count).filter(|&i| i != k).collect(),
            Order::Repeat(k) => (0..count)
                .flat_map(|i| if i == k { vec![i, i] } else { vec![i] })
                .collect(),
        }
    }
}

/// A student session: standing 1-2 s, the furi of `order` with what students do
/// between them, standing 0.8-1.5 s; the furi `substitute` replaced by another
/// movement of about its length, which the truth leaves out.
fn render_session(
    plan: &StoryPlan,
    dancer: &Dancer,
    order: &[usize],
    substitute: Option<usize>,
    take: u32,
) -> io::Result<(Recording, Vec<TruthSpan>)> {
    let mut rng = Rng::derive(dancer.seed, &format!("{} take {take}", plan.name));
    let rate = Hz(RATES[rng.below(RATES.len())]);
    let mut builder = plan.builder(dancer, random_placing(&mut rng));
    builder.hold(rng.range(1.0, 2.0));
    let other = substitute.map(|_| {
        let mut of_other = Rng::derive(dancer.seed, &format!("{} substitute", plan.name));
        let flowing = of_other.chance(0.5);
        phrases::random_furi(&mut of_other, 99, flowing)
    });
    for (i, &k) in order.iter().enumerate() {
        let furi = match &other {
            Some(other) if substitute == Some(k) => other,
            _ => &plan.furi[k],
        };
        builder.furi(furi, &dancing(dancer, furi, &mut rng));
        if i + 1 < order.len() {
            between(&mut builder, &mut rng, plan.pauses);
        }
    }
    builder.hold(rng.range(0.8, 1.5));
    let (recording, spans) = render(dancer, builder, rate, &mut rng, true)?;
    let of_story = |name: &str| plan.furi.iter().any(|f| f.name == name);
    let truth = spans
        .iter()
        .filter(|s| of_story(&s.name))
        .map(|s| exact_span(&s.name, s.start, s.end))
        .collect();
    Ok((recording, truth))
}

fn csv_bytes(recording: &Recording) -> io::Result<Vec<u8>> {
    let mut out = Vec::with_capacity(recording.frame_count() * 700);
    write_with_precision(recording, 1, &mut out)?;
    Ok(out)
}

fn write_file(dir: &Path, relative: &str, bytes: &[u8]) -> io::Result<PathBuf> {
    let path = dir.join(relative);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::write(&path, bytes)?;
    Ok(path)
}

fn story_toml(spans: &[(String, f64, f64)]) -> String {
    let mut text = String::from("# Written by `furi make-corpus`: each furi's span in its file.\n");
    for (name, start, end) in spans {
        // A take's stem has a dot, which a bare TOML key would split at.
        let key = if name.contains('.') {
            format!("\"{name}\"")
        } else {
            name.clone()
        };
        let _ = write!(
            text,
            "\n[furi.{key}]\nstart_s = {start:.6}\nend_s = {end:.6}\n"
        );
    }
    text
}

/// Everything one split writes, before it is written.
struct Files {
    files: Vec<(String, Vec<u8>)>,
    sessions: Vec<SessionTruth>,
    teacher: Vec<TeacherTruth>,
}

fn synthetic_story(split: Split, index: usize, shape: Shape) -> io::Result<Files> {
    let plan = story_plan(split, index, shape.pauses);
    let teacher_takes = shape.teacher_takes;
    let mut files = Vec::new();
    let mut teacher = Vec::new();
    let mut rendered: Vec<(Recording, TruthSpan)> = plan
        .furi
        .par_iter()
        .map(|f| render_teacher(&plan, f))
        .collect::<io::Result<_>>()?;
    let more: Vec<(Recording, TruthSpan)> = plan
        .furi
        .iter()
        .flat_map(|f| (2..=teacher_takes).map(move |k| (f, k)))
        .collect::<Vec<_>>()
        .par_iter()
        .map(|&(f, k)| render_teacher_take(&plan, f, k))
        .collect::<io::Result<_>>()?;
    rendered.extend(more);
    for (recording, span) in &rendered {
        let file = format!("teacher/{}/{}.csv", plan.name, span.name);
        files.push((file.clone(), csv_bytes(recording)?));
        teacher.push(TeacherTruth {
            file,
            story: plan.name.clone(),
            name: span.name.clone(),
            start_s: span.start.0,
            end_s: span.end.0,
        });
    }
    if plan.story_toml {
        let spans: Vec<(String, f64, f64)> = rendered
            .iter()
            .map(|(_, s)| (s.name.clone(), s.start.0, s.end.0))
            .collect();
        files.push((
            format!("teacher/{}/story.toml", plan.name),
            story_toml(&spans).into_bytes(),
        ));
    }
    let count = plan.furi.len();
    let mut rng = Rng::derive(plan.seed, "sessions");
    let orders = [
        Order::All,
        Order::All,
        Order::All,
        Order::All,
        Order::Skip(rng.below(count)),
        Order::Repeat(rng.below(count)),
        Order::Substitute(rng.below(count)),
    ];
    let sessions: Vec<(SessionTruth, Vec<u8>)> = orders
        .par_iter()
        .enumerate()
        .map(|(i, order)| {
            let number = 1 + i as u32 % 3;
            let take = 1 + i as u32 / 3;
            let seed = fnv1a(&format!("{} student {number}", plan.name));
            let dancer = student(seed, format!("s{number}"));
            let substitute = match *order {
                Order::Substitute(k) => Some(k),
                _ => None,
            };
            let (recording, furi) =
                render_session(&plan, &dancer, &order.indices(count), substitute, take)?;
            let file = format!("sessions/{}/s{number}_take{take}.csv", plan.name);
            Ok((
                SessionTruth {
                    file,
                    story: plan.name.clone(),
                    student: dancer.name.clone(),
                    take,
                    furi,
                    kind: Some("synthetic".into()),
                },
                csv_bytes(&recording)?,
            ))
        })
        .collect::<io::Result<_>>()?;
    let mut truth = Vec::new();
    for (t, bytes) in sessions {
        files.push((t.file.clone(), bytes));
        truth.push(t);
    }
    Ok(Files {
        files,
        sessions: truth,
        teacher,
    })
}

/// The real takes each split cuts, in order.
fn real_takes(split: Split) -> [real::RealTake; 2] {
    match split {
        Split::Dev => [real::PHOENIX, real::XSENS],
        Split::Test => [real::XSENS, real::TENNIS],
    }
}

fn real_cases(split: Split, size: Size, real_dir: &Path) -> io::Result<Files> {
    let mut out = Files {
        files: Vec::new(),
        sessions: Vec::new(),
        teacher: Vec::new(),
    };
    for take in real_takes(split) {
        let motion = real::load(real_dir, &take).map_err(io::Error::other)?;
        for i in 0..size.real_cases {
            let seed = fnv1a(&format!("corpus {} real", split.name()));
            let case = real::make_case(&motion, &take, i + 1, seed).map_err(io::Error::other)?;
            let mut spans = Vec::new();
            for t in &case.teachers {
                let file = format!("teacher/{}/{}.csv", case.story, t.name);
                out.files.push((file.clone(), csv_bytes(&t.recording)?));
                out.teacher.push(TeacherTruth {
                    file,
                    story: case.story.clone(),
                    name: t.name.clone(),
                    start_s: t.start_s,
                    end_s: t.end_s,
                });
                spans.push((t.name.clone(), t.start_s, t.end_s));
            }
            out.files.push((
                format!("teacher/{}/story.toml", case.story),
                story_toml(&spans).into_bytes(),
            ));
            let file = format!("sessions/{}/take.csv", case.story);
            out.files.push((file.clone(), csv_bytes(&case.session)?));
            out.sessions.push(SessionTruth {
                file,
                story: case.story.clone(),
                student: format!("{} ({:?} teacher files)", take.name, case.cut),
                take: 1,
                furi: case
                    .truth
                    .iter()
                    .map(|(n, s, e)| exact_span(n, *s, *e))
                    .collect(),
                kind: Some("real".into()),
            });
        }
    }
    Ok(out)
}

/// Writes one split of the corpus into `dir` (a capture folder, created if needed);
/// `real_dir` holds the real takes (the repository's `tests/data/real`). Returns the
/// paths written.
pub fn write_corpus(
    dir: &Path,
    split: Split,
    size: Size,
    real_dir: &Path,
) -> io::Result<Vec<PathBuf>> {
    write_corpus_with_takes(dir, split, size, real_dir, 1)
}

/// [`write_corpus`] with `teacher_takes` takes of every furi of the synthetic
/// stories (`NN_<furi>.take2.csv`, ...; the first take as [`write_corpus`] writes it).
pub fn write_corpus_with_takes(
    dir: &Path,
    split: Split,
    size: Size,
    real_dir: &Path,
    teacher_takes: u32,
) -> io::Result<Vec<PathBuf>> {
    let shape = Shape {
        teacher_takes,
        pauses: Pauses::Corpus,
    };
    write_corpus_shaped(dir, split, size, real_dir, shape)
}

/// What the synthetic stories are made of beyond their number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    /// Takes of every teacher furi (see [`write_corpus_with_takes`]).
    pub teacher_takes: u32,
    /// How long what students do between two furi lasts.
    pub pauses: Pauses,
}

/// [`write_corpus`] with the synthetic stories shaped by `shape`.
pub fn write_corpus_shaped(
    dir: &Path,
    split: Split,
    size: Size,
    real_dir: &Path,
    shape: Shape,
) -> io::Result<Vec<PathBuf>> {
    let mut parts = Vec::new();
    for index in 0..size.stories {
        parts.push(synthetic_story(split, index, shape)?);
    }
    if size.real_cases > 0 {
        parts.push(real_cases(split, size, real_dir)?);
    }
    let mut written = Vec::new();
    let mut sessions = Vec::new();
    let mut teacher = Vec::new();
    for part in parts {
        for (file, bytes) in &part.files {
            written.push(write_file(dir, file, bytes)?);
        }
        sessions.extend(part.sessions);
        teacher.extend(part.teacher);
    }
    let truth = GroundTruth {
        rate_hz: None,
        generator: format!("furi make-corpus ({} split)", split.name()),
        sessions,
        teacher,
    };
    let mut json = serde_json::to_string_pretty(&truth).map_err(io::Error::other)?;
    json.push('\n');
    written.push(write_file(dir, "ground_truth.json", json.as_bytes())?);
    Ok(written)
}
