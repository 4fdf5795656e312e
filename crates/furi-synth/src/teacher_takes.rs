//! A teacher who never dances a furi twice the same way: takes of one furi that
//! differ in tempo, in the timing of each key, in the warp inside the furi and in
//! amplitude, as a teacher's own takes do (a few percent), for the teacher's band.

use super::dancer::{Dancer, Style};
use super::{Story, TruthSpan, render_teacher_file};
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
    render_teacher_file(dancer, story, furi, take, rate, |f| {
        format!("teacher take {take} {} {}", story.name, f.name)
    })
}
