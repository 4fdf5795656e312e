//! A teacher who never dances a furi twice the same way: takes of one furi that
//! differ in tempo, in the timing of each key, in the warp inside the furi and in
//! amplitude, as a teacher's own takes do (a few percent), for the teacher's band.

use super::capture::capture;
use super::dancer::{Dancer, Style};
use super::rng::Rng;
use super::timeline::TimelineBuilder;
use super::{Story, TEACHER_LEAD_S, TEACHER_TAIL_S, TruthSpan, frames_for, random_placing};
use furi_core::error::AnalysisError;
use furi_core::recording::Recording;
use furi_core::units::Hz;

/// The teacher's style from take to take: tempo within +-6 %, each key's timing
/// within +-3 % of its own (the 30 % of the jitter that changes by take), a warp
/// inside the furi within +-2.5 %, amplitude within +-3 %. The takes are drawn
/// from `seed`: the samples' teacher is `varying_teacher("teacher")`.
pub fn varying_teacher(seed: &str) -> Dancer {
    let mut teacher = Dancer::teacher();
    teacher.seed = super::rng::fnv1a(seed);
    teacher.style = Style {
        timing_jitter: 0.10,
        warp: 0.10,
        take_spread: 0.06,
        ..Style::exact()
    };
    teacher
}

/// Take `take` (1, 2, ...) of one furi by `dancer`, laid out as the teacher's files
/// are (standing, the furi, standing), somewhere else in the room each take.
pub fn render_teacher_take(
    dancer: &Dancer,
    story: &Story,
    furi: usize,
    take: u32,
    rate: Hz,
) -> Result<(Recording, TruthSpan), AnalysisError> {
    if !rate.is_usable() {
        return Err(AnalysisError::Invalid(format!(
            "frame rate {} is not a positive number",
            rate.0
        )));
    }
    let f = story.furi.get(furi).ok_or_else(|| {
        AnalysisError::Invalid(format!(
            "story {} has no furi number {}",
            story.name,
            furi + 1
        ))
    })?;
    let mut rng = Rng::derive(
        dancer.seed,
        &format!("teacher take {take} {} {}", story.name, f.name),
    );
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
