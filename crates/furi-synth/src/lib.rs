//! A deterministic generator of nihon buyo motion capture: a forward-kinematics
//! dancer wearing the paper's 32 markers, dancing two stories of three furi.
//!
//! It makes the bundled `samples/` capture folder (`furi make-samples`), with the
//! true furi spans in `ground_truth.json`, and recordings of any length for tests
//! and benchmarks. Everything is seeded by names through the project's own
//! [`rng::Rng`], so the output never changes with a dependency's version.
//!
//! - [`stories`]: the choreography (key poses, minimum-jerk between them).
//! - [`Dancer`]: the teacher and the students (body size, marker placement, tempo,
//!   timing, amplitude, posture, sway, noise, occlusions).
//! - [`render_teacher`], [`render_session`]: one file of the samples, with its truth.
//! - [`write_samples`]: the whole capture folder.
//! - [`long_session`], [`reference`]: recordings of a given length for benchmarks.
//!
//! Coordinates: the method's device frame (y up, x and z on the floor,
//! right-handed), millimetres; labels "1".."32" with the roles of METHOD.md.

pub mod body;
pub mod capture;
pub mod choreography;
pub mod corpus;
pub mod dancer;
pub mod holds;
pub mod kinematics;
pub mod pose;
pub mod rng;
pub mod samples;
pub mod teacher_takes;
pub mod timeline;

pub use body::{Body, MARKERS, Placement};
pub use choreography::{Furi, Key, Story, stories};
pub use dancer::{Dancer, Performance, Style};
pub use furi_core::compare::truth::{GroundTruth, SessionTruth, TeacherTruth, TruthSpan};
pub use pose::{Dof, Pose};
pub use samples::{SessionPlan, sample_sessions, write_samples};

use capture::{capture, plan_occlusions};
use furi_core::error::AnalysisError;
use furi_core::recording::Recording;
use furi_core::units::{Hz, Seconds};
use rng::Rng;
use timeline::{Placing, TimelineBuilder};

/// The rate of the bundled samples.
pub const SAMPLE_RATE: Hz = Hz(60.0);

/// How long the teacher stands still before and after her furi, seconds.
pub const TEACHER_LEAD_S: f64 = 1.2;
pub const TEACHER_TAIL_S: f64 = 1.0;

fn check_rate(rate: Hz) -> Result<(), AnalysisError> {
    if rate.is_usable() {
        Ok(())
    } else {
        Err(AnalysisError::Invalid(format!(
            "frame rate {} is not a positive number",
            rate.0
        )))
    }
}

/// Frames from 0 up to and including the end of the motion.
pub(crate) fn frames_for(duration: f64, rate: Hz) -> usize {
    ((duration * rate.0 + 1e-9).floor() as usize + 1).max(2)
}

/// A random place in the capture volume: within `half_width_mm` of its centre,
/// facing anywhere.
pub(crate) fn random_placing(rng: &mut Rng, half_width_mm: f64) -> Placing {
    Placing {
        x: rng.symmetric(half_width_mm),
        z: rng.symmetric(half_width_mm),
        yaw: rng.range(-180.0, 180.0),
    }
}

/// The teacher's recording of one furi: the standing pose for
/// [`TEACHER_LEAD_S`], the furi, the standing pose for [`TEACHER_TAIL_S`]; and the
/// furi's span in it.
pub fn render_teacher(
    dancer: &Dancer,
    story: &Story,
    furi: usize,
    rate: Hz,
) -> Result<(Recording, TruthSpan), AnalysisError> {
    render_teacher_file(dancer, story, furi, 1, rate, |f| {
        format!("teacher {} {}", story.name, f.name)
    })
}

/// Take `take` of one furi laid out as a teacher's file (standing, the furi,
/// standing), placed in the room and noised by a generator seeded with `seed_label`.
pub(crate) fn render_teacher_file(
    dancer: &Dancer,
    story: &Story,
    furi: usize,
    take: u32,
    rate: Hz,
    seed_label: impl Fn(&Furi) -> String,
) -> Result<(Recording, TruthSpan), AnalysisError> {
    check_rate(rate)?;
    let f = story.furi.get(furi).ok_or_else(|| {
        AnalysisError::Invalid(format!(
            "story {} has no furi number {}",
            story.name,
            furi + 1
        ))
    })?;
    let mut rng = Rng::derive(dancer.seed, &seed_label(f));
    let mut builder = TimelineBuilder::new(
        dancer,
        random_placing(&mut rng, 1000.0),
        Rng::derive(rng.next_u64(), "sway"),
    );
    builder.hold(TEACHER_LEAD_S);
    builder.furi(f, &dancer.performance(f, take, 0));
    builder.hold(TEACHER_TAIL_S);
    let (timeline, spans) = builder.finish();
    let frames = frames_for(timeline.duration(), rate);
    let mut noise = Rng::derive(rng.next_u64(), "noise");
    let recording = capture(dancer, &timeline, rate, frames, &mut noise, &[])?;
    let span = spans
        .first()
        .map(|s| TruthSpan::on_frames(&s.name, s.start, s.end, rate))
        .ok_or_else(|| AnalysisError::Invalid("the teacher's timeline has no furi".into()))?;
    Ok((recording, span))
}

/// A student's session: the standing pose for 1-1.8 s, the furi of `order` (indices
/// into the story, any order, repeats allowed) with 0.5-2 s of standing between
/// them (sometimes with a small repositioning step), and about 1 s of standing at
/// the end. `take` changes the room position, the gaps, the occlusions and a little
/// of the dancing. Returns the recording and the true span of each furi danced.
pub fn render_session(
    dancer: &Dancer,
    story: &Story,
    order: &[usize],
    take: u32,
    rate: Hz,
) -> Result<(Recording, Vec<TruthSpan>), AnalysisError> {
    check_rate(rate)?;
    let mut rng = Rng::derive(dancer.seed, &format!("session {} take {take}", story.name));
    let mut builder = TimelineBuilder::new(
        dancer,
        random_placing(&mut rng, 1600.0),
        Rng::derive(rng.next_u64(), "sway"),
    );
    builder.hold(rng.range(1.0, 1.6));
    for (i, &index) in order.iter().enumerate() {
        let furi = story.furi.get(index).ok_or_else(|| {
            AnalysisError::Invalid(format!(
                "story {} has no furi number {}",
                story.name,
                index + 1
            ))
        })?;
        let occurrence = order[..i].iter().filter(|&&j| j == index).count();
        builder.furi(furi, &dancer.performance(furi, take, occurrence));
        if i + 1 < order.len() {
            gap(&mut builder, &mut rng);
        }
    }
    builder.hold(rng.range(0.85, 1.05));
    let (timeline, spans) = builder.finish();
    let frames = frames_for(timeline.duration(), rate);
    let occlusions = if dancer.style.occlusions {
        plan_occlusions(&mut Rng::derive(rng.next_u64(), "occlusions"), frames, rate)
    } else {
        Vec::new()
    };
    let mut noise = Rng::derive(rng.next_u64(), "noise");
    let recording = capture(dancer, &timeline, rate, frames, &mut noise, &occlusions)?;
    let truth = spans
        .iter()
        .map(|s| TruthSpan::on_frames(&s.name, s.start, s.end, rate))
        .collect();
    Ok((recording, truth))
}

/// Standing between two furi, 0.5-2 s (longer gaps would only make the samples
/// bigger); in a gap over 1.65 s, half the time, small steps that move the dancer
/// 5-20 cm and turn her 10-35 degrees, then at least 0.5 s of stillness.
fn gap(builder: &mut TimelineBuilder, rng: &mut Rng) {
    let seconds = rng.range(0.5, 2.0);
    if seconds > 1.65 && rng.chance(0.5) {
        // A moment of stillness after the furi, and at least half a second after
        // the step, before the next furi.
        let step = rng.range(0.7, 0.8);
        let before = rng.range(0.35, seconds - step - 0.5);
        builder.hold(before);
        let (distance, direction) = (
            rng.range(50.0, 200.0),
            rng.range(0.0, std::f64::consts::TAU),
        );
        builder.step(
            distance * direction.cos(),
            distance * direction.sin(),
            rng.sign() * rng.range(10.0, 35.0),
            step,
        );
        builder.hold(seconds - step - before);
    } else {
        builder.hold(seconds);
    }
}

/// Every furi of both stories in turn, forever: what long recordings dance.
fn furi_cycle() -> impl Iterator<Item = Furi> {
    let all: Vec<Furi> = stories().into_iter().flat_map(|s| s.furi).collect();
    all.into_iter().cycle()
}

/// Recording frames in `duration` (at least 2).
fn frame_count(duration: Seconds, rate: Hz) -> usize {
    rate.frames_in(duration).0.max(2)
}

/// A long student session for benchmarks (e.g. 3 min at 120 Hz): a student drawn
/// from `seed` dancing the furi of both stories in turn, with gaps, noise and
/// occlusions, exactly `duration` long.
pub fn long_session(seed: u64, rate: Hz, duration: Seconds) -> Result<Recording, AnalysisError> {
    check_rate(rate)?;
    let dancer = Dancer::random_student(seed);
    let mut rng = Rng::derive(seed, "long session");
    let mut builder = TimelineBuilder::new(
        &dancer,
        random_placing(&mut rng, 1000.0),
        Rng::derive(rng.next_u64(), "sway"),
    );
    builder.hold(rng.range(1.0, 2.0));
    for (take, furi) in furi_cycle().enumerate() {
        let performance = dancer.performance(&furi, take as u32, 0);
        if builder.time() + performance.duration() + 1.0 > duration.0 {
            break;
        }
        builder.furi(&furi, &performance);
        gap(&mut builder, &mut rng);
    }
    builder.hold((duration.0 - builder.time()).max(0.0) + 1.0);
    let (timeline, _) = builder.finish();
    let frames = frame_count(duration, rate);
    let occlusions = plan_occlusions(&mut Rng::derive(rng.next_u64(), "occlusions"), frames, rate);
    capture(
        &dancer,
        &timeline,
        rate,
        frames,
        &mut Rng::derive(rng.next_u64(), "noise"),
        &occlusions,
    )
}

/// A teacher-like reference for benchmarks (e.g. 20 s): 0.6 s of standing, then furi
/// of both stories back to back from one chosen by `seed`, exactly `duration` long.
pub fn reference(seed: u64, rate: Hz, duration: Seconds) -> Result<Recording, AnalysisError> {
    check_rate(rate)?;
    let dancer = Dancer::teacher();
    let mut rng = Rng::derive(seed, "reference");
    let mut builder = TimelineBuilder::new(
        &dancer,
        random_placing(&mut rng, 1000.0),
        Rng::derive(rng.next_u64(), "sway"),
    );
    builder.hold(0.6);
    for furi in furi_cycle().skip((seed % 6) as usize) {
        if builder.time() >= duration.0 {
            break;
        }
        builder.furi(&furi, &Performance::exact(&furi));
    }
    builder.hold(0.5);
    let (timeline, _) = builder.finish();
    capture(
        &dancer,
        &timeline,
        rate,
        frame_count(duration, rate),
        &mut Rng::derive(rng.next_u64(), "noise"),
        &[],
    )
}

#[cfg(test)]
mod tests;
