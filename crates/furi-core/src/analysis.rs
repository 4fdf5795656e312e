//! The whole analysis of one session against one story, from file to report.

use crate::body::features::{self, FeatureSet, Features};
use crate::body::holds::{Hold, HoldParams};
use crate::compare::ma::Side;
use crate::compare::{against_teacher, band};
use crate::error::{AnalysisError, Error};
use crate::matching::{
    self, Reference as KernelReference, align, anchored, boundary::Edge, confidence, edges, kernel,
    placement,
};
use crate::report::{self, FuriResult, Report};
use crate::story::{Reference, Story};
use crate::units::{Frames, Hz, Seconds};
use rayon::prelude::*;
use std::path::Path;

pub use crate::read::prepare::{
    Criterion, FileFacts, Options, PreparedRecording, prepare, prepare_recording,
};

/// What the matcher needs of one reference against one session.
struct Matched<'a> {
    reference: &'a Reference,
    candidates: placement::Candidates,
    /// The reference's furi features at the session's rate, at the matching rate,
    /// played at the story's tempo where the student's is beyond the kernel's reach
    /// ([`story_stretch`]): what the first pass matched and the alignment follows.
    features: Features,
    /// How many frames the teacher's furi lasts at the matching rate, not played at
    /// the story's tempo: what a furi's tempo is measured against.
    teacher_frames: usize,
    /// The teacher's furi features at her own rate ([`teacher_features`]), kept to
    /// play them at the story's tempo and let go once the story is placed.
    own_features: Option<Features>,
    /// What the boundaries are placed by, at the session's full rate.
    edges: edges::Teacher,
    /// The holds of the teacher's furi (as [`teacher_side`] finds them).
    teacher_holds: Vec<Hold>,
    /// Index into the session feature sets computed.
    session_features: usize,
}

/// The matcher runs at about this rate (a whole number of frames averaged into one):
/// a furi's shape lives well below 15 Hz, and the boundaries are then placed at the
/// full rate by [`edges`]. It makes matching 16 times cheaper at 120 Hz.
const MATCH_RATE_HZ: f64 = 30.0;

/// How many frames make one matching frame at this rate.
fn match_factor(rate: Hz) -> usize {
    ((rate.0 / MATCH_RATE_HZ).round() as usize).max(1)
}

/// Session features, one per distinct feature set (usually one for the whole story).
struct SessionFeatures {
    set: FeatureSet,
    /// At the matching rate.
    features: Features,
    /// At the full rate, for the boundaries.
    full: Features,
    /// How fast each part moves, at the full rate ([`features::speeds`]).
    speeds: Features,
    /// The mean features of the standing pose.
    standing: Vec<f32>,
    /// How much the pose features jitter while standing: their noise.
    standing_noise: f64,
    /// How fast she moves over the standing pose, as a share of how fast she
    /// moves over the whole session (mean summed part speeds).
    standing_stillness: f64,
}

impl SessionFeatures {
    fn student(&self) -> edges::Student<'_> {
        edges::Student {
            features: &self.full,
            speeds: &self.speeds,
            parts: self.set.parts(),
            standing: &self.standing,
            standing_noise: self.standing_noise,
            standing_stillness: self.standing_stillness,
        }
    }
}

/// Analyses one session file against a story. `progress` receives the fraction done
/// (0..1) and returns false to cancel.
pub fn analyze_session(
    path: &Path,
    story: &Story,
    options: &Options,
    progress: &mut dyn FnMut(f32) -> bool,
) -> Result<Report, Error> {
    let cancelled = || Error::analysis(path, AnalysisError::Cancelled);
    if !progress(0.0) {
        return Err(cancelled());
    }
    let session = prepare(path, options)?;
    if !progress(0.1) {
        return Err(cancelled());
    }
    analyze_prepared(&session, story, options, progress)
}

/// Analyses a prepared session against a story.
pub fn analyze_prepared(
    session: &PreparedRecording,
    story: &Story,
    options: &Options,
    progress: &mut dyn FnMut(f32) -> bool,
) -> Result<Report, Error> {
    let path = session.path.as_path();
    let fail = |e: AnalysisError| Error::analysis(path, e);
    if story.references.is_empty() {
        return Err(Error::config(&story.dir, "the story has no furi"));
    }
    let rate = session.body.rate;
    let factor = match_factor(rate);
    // One session feature set per distinct set of parts (usually one for the story).
    let mut session_sets: Vec<SessionFeatures> = Vec::new();
    let mut set_of_reference = Vec::with_capacity(story.references.len());
    for reference in &story.references {
        let set = FeatureSet::common(&reference.prepared.body, &session.body);
        let index = match session_sets.iter().position(|s| s.set == set) {
            Some(i) => i,
            None => {
                session_sets.push(session_features(session, set, factor, options));
                session_sets.len() - 1
            }
        };
        set_of_reference.push(index);
    }
    if !progress(0.2) {
        return Err(fail(AnalysisError::Cancelled));
    }
    // The references are matched on both cores; errors and warnings in story order.
    let outcomes: Vec<Result<(Matched, Option<String>), Error>> = story
        .references
        .par_iter()
        .zip(&set_of_reference)
        .map(|(reference, &index)| {
            match_reference(
                session,
                reference,
                &session_sets[index],
                index,
                factor,
                options,
            )
        })
        .collect();
    let mut matched: Vec<Matched> = Vec::with_capacity(outcomes.len());
    let mut story_warnings: Vec<String> = Vec::new();
    for outcome in outcomes {
        let (m, warning) = outcome?;
        story_warnings.extend(warning);
        matched.push(m);
    }
    if !progress(0.8) {
        return Err(fail(AnalysisError::Cancelled));
    }
    let rule = placement::PresenceRule::default();
    let items = candidates_of(&matched);
    let coarse_n = session_sets.first().map_or(0, |s| s.features.frames());
    let mut placed = placement::place_as_shown(&items, coarse_n, &rule);
    if let Some(stretch) = story_stretch(&items, &placed) {
        match_again_at_tempo(session, &mut matched, &session_sets, factor, stretch);
        placed = placement::place_as_shown(&candidates_of(&matched), coarse_n, &rule);
    }
    // Kept past here, they raised the peak (the spans' comparisons come next).
    for m in &mut matched {
        m.own_features = None;
    }
    let mut furi = Vec::new();
    let mut found: Vec<(&Matched, &placement::Placed)> = Vec::new();
    for (k, m) in matched.iter().enumerate() {
        let instances: Vec<&placement::Placed> = placed.iter().filter(|p| p.item == k).collect();
        if instances.is_empty() {
            let score = placement::best_free_score(&m.candidates, &placed, &rule);
            furi.push(absent_result(m.reference, 1.0 - rule.confidence(score)));
        }
        found.extend(instances.into_iter().map(|p| (m, p)));
    }
    let beside = gaps_beside(&found, factor, session.body.rate);
    let mut spans: Vec<FoundSpan> = found
        .par_iter()
        .zip(&beside)
        .map(|(&(m, coarse), &beside)| {
            let sf = &session_sets[m.session_features];
            found_span(session, m, sf, coarse, factor, options, beside)
        })
        .collect();
    resolve_neighbours(&mut spans, session.body.rate);
    // `found` holds each furi's instances in time order: any after the first is a
    // repeat.
    let repeats: Vec<bool> = (0..found.len())
        .map(|k| (0..k).any(|j| std::ptr::eq(found[j].0, found[k].0)))
        .collect();
    let (shown, evidence): (Vec<FuriResult>, Vec<confidence::Evidence>) = found
        .par_iter()
        .zip(&spans)
        .zip(&repeats)
        .map(|((&(m, _), span), &repeat)| {
            let sf = &session_sets[m.session_features];
            found_result(session, m, sf, span, repeat, options)
        })
        .unzip();
    let judgements = confidence::of_story(&rule, &evidence);
    // A span its own evidence does not hold as present is not shown: the furi is
    // absent unless another instance of it is present.
    for (k, (mut f, judgement)) in shown
        .into_iter()
        .zip(judgements.iter().copied())
        .enumerate()
    {
        f.confidence = judgement.confidence;
        if judgement.present {
            furi.push(f);
            continue;
        }
        let of_same = |j: usize| std::ptr::eq(found[j].0, found[k].0);
        let another_present =
            (0..found.len()).any(|j| j != k && of_same(j) && judgements[j].present);
        let already_absent = furi.iter().any(|a| !a.present && a.name == f.name);
        if !another_present && !already_absent {
            furi.push(absent_result(
                found[k].0.reference,
                1.0 - judgement.confidence,
            ));
        }
    }
    order_in_story(&mut furi, story);
    if !progress(1.0) {
        return Err(fail(AnalysisError::Cancelled));
    }
    let feature_note = session_sets
        .first()
        .map(|s| s.set.describe())
        .unwrap_or_default();
    let mut report = build_report(session, story, options, &feature_note, furi);
    report.warnings.extend(story.warnings());
    report.warnings.extend(story_warnings);
    Ok(report)
}

/// Every reference's candidates, in story order, for the placement.
fn candidates_of(matched: &[Matched]) -> Vec<placement::Candidates> {
    matched.iter().map(|m| m.candidates.clone()).collect()
}

/// The session's features for one set of parts: at the full rate and at the
/// matching rate, with the speeds and the standing pose the boundaries need.
fn session_features(
    session: &PreparedRecording,
    set: FeatureSet,
    factor: usize,
    options: &Options,
) -> SessionFeatures {
    let full = features::compute(&session.body, &set);
    let standing_frames = session.body.rate.frames_in(options.standing).0;
    let speeds = features::speeds(&full, &set);
    let standing = features::mean_of_first(&full, standing_frames);
    let standing_noise = features::pose_noise(
        &full,
        &set,
        standing_frames,
        edges::pass_smoothing(session.body.rate),
    );
    let standing_stillness = features::mean_summed_speed(&speeds, set.parts(), standing_frames)
        / features::mean_summed_speed(&speeds, set.parts(), speeds.frames());
    SessionFeatures {
        set,
        features: full.decimated(factor),
        full,
        speeds,
        standing,
        standing_noise,
        standing_stillness,
    }
}

/// Matches one reference against the session: its candidates over the whole
/// session, with a warning when the session is too short to hold it whole.
fn match_reference<'a>(
    session: &PreparedRecording,
    reference: &'a Reference,
    sf: &SessionFeatures,
    session_features: usize,
    factor: usize,
    options: &Options,
) -> Result<(Matched<'a>, Option<String>), Error> {
    let path = session.path.as_path();
    let rate = session.body.rate;
    let n = session.body.frame_count();
    let too_short = || {
        Error::analysis(
            path,
            AnalysisError::Invalid(format!(
                "the session ({:.2} s) is less than half as long as the teacher's furi '{}' ({:.2} s)",
                rate.duration_of(Frames(n)).0,
                reference.name,
                reference.duration().0
            )),
        )
    };
    // Checked before resampling, which sizes its output from the two rates.
    let at_session_rate = reference.span.len().0 as f64 * rate.0 / reference.rate().0;
    if at_session_rate > 2.0 * n as f64 + 1.0 {
        return Err(too_short());
    }
    let frames = teacher_frames(reference, rate);
    let (own, full) = teacher_features(reference, &sf.set, rate, &frames);
    let ref_features = full.decimated(factor);
    if ref_features.frames() < 2 {
        return Err(Error::config(
            &reference.file,
            "the furi span is shorter than two frames",
        ));
    }
    let coarse_n = sf.features.frames();
    if ref_features.frames() > 2 * coarse_n {
        return Err(too_short());
    }
    let warning = (ref_features.frames() > coarse_n).then(|| {
        format!(
            "the session ({:.2} s) is shorter than the teacher's furi '{}' ({:.2} s): it cannot be found whole",
            rate.duration_of(Frames(n)).0,
            reference.name,
            reference.duration().0
        )
    });
    // The teacher's edges and holds need the teacher alone: they are found beside the
    // search, and the holds once for the furi, not again for each instance found.
    let ((ends, reference_frames), (edges, teacher_holds)) = rayon::join(
        || search_session(reference, &ref_features, sf, rate, factor),
        || {
            rayon::join(
                || teacher_edges(reference, (&own, &full), &frames, &sf.set, options),
                || teacher_side(reference, options).holds(&HoldParams::default()),
            )
        },
    );
    let chance = placement::chance_level(&ends);
    let matched = Matched {
        reference,
        candidates: placement::Candidates {
            ends,
            reference_frames,
            chance,
        },
        teacher_frames: ref_features.frames(),
        features: ref_features,
        own_features: Some(own),
        edges,
        teacher_holds,
        session_features,
    };
    Ok((matched, warning))
}

/// The subsequence matches of the teacher's furi (its features at the matching
/// rate, or the barycenter of its takes) over the whole session, and the frames of
/// what was matched. `rate` is the session's, or the rate the teacher's furi is
/// played at to match the story's tempo ([`matched_at_tempo`]).
fn search_session(
    reference: &Reference,
    ref_features: &Features,
    sf: &SessionFeatures,
    rate: Hz,
    factor: usize,
) -> (Vec<matching::EndMatch>, usize) {
    // With several takes matched by their barycenter, the furi is found by it; the
    // boundaries and the comparison stay on the first take.
    let barycenter = reference
        .barycenter
        .as_ref()
        .filter(|b| b.0 == sf.set)
        .map(|b| b.1.resampled(rate).decimated(factor))
        .filter(|b| b.frames() >= 2 && b.dims == ref_features.dims);
    let found_by = barycenter.as_ref().unwrap_or(ref_features);
    let kernel_ref = KernelReference::new(found_by.series());
    (
        matching::subsequence(&kernel_ref, sf.features.series()),
        found_by.frames(),
    )
}

/// The tempo (session frames per teacher frame) to play the teacher's furi at
/// before matching the story again, or None to keep the first pass. The kernel
/// follows a match only within its slope limits ([`kernel::SLOPE_LIMIT`]) of the
/// reference's tempo, and the judgement admits any furi within its tempo band
/// ([`confidence::TEMPO_BAND_LN`]) of the student's over the story: where that band
/// about her tempo leaves the kernel's reach, her furi danced faster or slower than
/// the rest of her story cannot be matched whole, and are shown absent however well
/// they match. Played at her tempo, the kernel's reach is centred on her.
fn story_stretch(items: &[placement::Candidates], placed: &[placement::Placed]) -> Option<f64> {
    let tempo = placement::story_tempo(items, placed)?;
    (tempo.ln().abs() + confidence::TEMPO_BAND_LN > kernel::SLOPE_LIMIT.ln()).then_some(tempo)
}

/// Every reference matched again with the teacher's furi played at `stretch`
/// ([`matched_at_tempo`]), on both cores; one that cannot be keeps its first pass.
fn match_again_at_tempo(
    session: &PreparedRecording,
    matched: &mut [Matched],
    session_sets: &[SessionFeatures],
    factor: usize,
    stretch: f64,
) {
    let again: Vec<Option<(Features, placement::Candidates)>> = matched
        .par_iter()
        .map(|m| {
            let sf = &session_sets[m.session_features];
            matched_at_tempo(session, m, sf, factor, stretch)
        })
        .collect();
    for (m, again) in matched.iter_mut().zip(again) {
        if let Some((features, candidates)) = again {
            m.features = features;
            m.candidates = candidates;
        }
    }
}

/// The teacher's furi played at `stretch` (session frames per teacher frame) and its
/// matches over the session, as [`match_reference`] finds them at her own tempo; the
/// candidates' reference length stays hers, so that tempos keep their meaning. None
/// where the furi played so would not fit the session twice over.
fn matched_at_tempo(
    session: &PreparedRecording,
    m: &Matched,
    sf: &SessionFeatures,
    factor: usize,
    stretch: f64,
) -> Option<(Features, placement::Candidates)> {
    let played_at = Hz(session.body.rate.0 * stretch);
    let frames = teacher_frames(m.reference, played_at);
    let features = m
        .own_features
        .as_ref()?
        .sampled_at(played_at, frames.forwards())
        .decimated(factor);
    if features.frames() < 2 || features.frames() > 2 * sf.features.frames() {
        return None;
    }
    let (ends, _) = search_session(m.reference, &features, sf, played_at, factor);
    let chance = placement::chance_level(&ends);
    let candidates = placement::Candidates {
        ends,
        chance,
        ..m.candidates
    };
    Some((features, candidates))
}

/// The teacher's furi features computed from the furi's own frames only (the held
/// pose around it, or the other side of a splice, is not the furi), and those at the
/// session's `rate` from its exact start to its exact end. (Her speeds are measured
/// over half a window beyond them: [`speeds_at_the_furi`].)
fn teacher_features(
    reference: &Reference,
    set: &FeatureSet,
    rate: Hz,
    frames: &TeacherFrames,
) -> (Features, Features) {
    let own = features::compute_range(&reference.prepared.body, set, reference.span.range());
    let full = own.sampled_at(rate, frames.forwards());
    (own, full)
}

/// The teacher's exact span in her own frames, at the session's rate.
struct TeacherFrames {
    first: f64,
    last: f64,
    step: f64,
    frames: usize,
}

impl TeacherFrames {
    fn forwards(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.frames).map(|f| self.first + f as f64 * self.step)
    }

    fn backwards(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.frames).map(|f| self.last - f as f64 * self.step)
    }
}

fn teacher_frames(reference: &Reference, rate: Hz) -> TeacherFrames {
    let teacher_rate = reference.rate().0;
    let first = reference.start().0 * teacher_rate - reference.span.start.0 as f64;
    let last = reference.end().0 * teacher_rate - reference.span.start.0 as f64;
    let step = teacher_rate / rate.0;
    let frames = ((last - first) / step + 1e-9).floor().max(0.0) as usize + 1;
    TeacherFrames {
        first,
        last,
        step,
        frames,
    }
}

/// The speed of each part over the teacher's furi, fitted over the same window as
/// the student's: on both sides of her boundaries where her file goes on beyond them.
/// The student's speeds at a boundary are fitted over her frames on both sides of it;
/// a teacher's fitted over her furi's frames only would, within half a window of the
/// boundary, be slopes over the frames inside it alone, which belong to a later
/// moment (an earlier, before the end): she would seem to move sooner after her start
/// than she does, and the student's start would be placed late by it.
fn speeds_at_the_furi(reference: &Reference, set: &FeatureSet) -> Features {
    let body = &reference.prepared.body;
    let span = reference.span.range();
    let reach = features::speed_half_window(reference.rate());
    let around = span.start.saturating_sub(reach)..(span.end + reach).min(body.frame_count());
    let speeds = features::speeds(&features::compute_range(body, set, around.clone()), set);
    speeds.slice(span.start - around.start..span.end - around.start)
}

/// The teacher's part speeds at the session's rate from up to [`edges::OUTWARD_S`]
/// outside her boundary `edge` (as far as her file goes on beyond it) to `inside`
/// frames inside it, fitted as the student's are, and how many of them lie outside;
/// None where her file goes on for less than [`edges::OUTWARD_LEAST_SHARE`] of it.
fn outward_speeds(
    reference: &Reference,
    (set, rate): (&FeatureSet, Hz),
    frames: &TeacherFrames,
    edge: Edge,
    inside: usize,
) -> Option<(Features, usize)> {
    let body = &reference.prepared.body;
    let n = body.frame_count();
    let span_start = reference.span.start.0 as f64;
    let step = frames.step;
    // The boundary, and how far the file goes on beyond it, in the teacher's frames.
    let (boundary, beyond) = match edge {
        Edge::Start => (span_start + frames.first, span_start + frames.first),
        Edge::End => {
            let at = span_start + frames.last;
            (at, n.saturating_sub(1) as f64 - at)
        }
    };
    let most = edges::OUTWARD_S * reference.rate().0;
    if beyond < edges::OUTWARD_LEAST_SHARE * most {
        return None;
    }
    let outside = (beyond.min(most) / step).floor() as usize;
    let position = |j: usize| boundary + edge.inwards() * (j as f64 - outside as f64) * step;
    let frames_taken = outside + inside;
    let (a, b) = (position(0), position(frames_taken.saturating_sub(1)));
    // The frames the template reads, and the slopes' reach around them.
    let reach = features::speed_half_window(reference.rate());
    let first = (a.min(b).floor().max(0.0) as usize).saturating_sub(reach);
    let last = ((a.max(b).ceil().max(0.0) as usize) + reach + 2).min(n);
    if outside == 0 || first >= last {
        return None;
    }
    let speeds = features::speeds(&features::compute_range(body, set, first..last), set);
    let from_first = (0..frames_taken).map(|j| position(j) - first as f64);
    Some((speeds.sampled_at(rate, from_first), outside))
}

/// What the teacher's boundaries are placed by, from her furi's own features `own`
/// and those at the session's rate, `full` (at `frames`).
fn teacher_edges(
    reference: &Reference,
    (own, full): (&Features, &Features),
    frames: &TeacherFrames,
    set: &FeatureSet,
    options: &Options,
) -> edges::Teacher {
    let rate = full.rate;
    let body = &reference.prepared.body;
    let standing_frames = reference.rate().frames_in(options.standing).0.max(1);
    let standing_features = features::compute_range(body, set, 0..standing_frames);
    let own_speeds = speeds_at_the_furi(reference, set);
    let parts = set.parts();
    let start =
        edges::TeacherEdge::new(full, &own_speeds.sampled_at(rate, frames.forwards()), parts);
    let end = edges::TeacherEdge::new(
        &own.sampled_at(rate, frames.backwards()),
        &own_speeds.sampled_at(rate, frames.backwards()),
        parts,
    );
    let furi_speed = features::mean_summed_speed(&own_speeds, parts, own_speeds.frames());
    let with_outward = |teacher_edge: edges::TeacherEdge, edge: Edge| {
        let inside = teacher_edge.template_frames();
        match outward_speeds(reference, (set, rate), frames, edge, inside) {
            Some((speeds, outside)) => {
                teacher_edge.with_outward(speeds, outside, (parts, furi_speed))
            }
            None => teacher_edge,
        }
    };
    let (start, end) = (
        with_outward(start, Edge::Start),
        with_outward(end, Edge::End),
    );
    let standing = features::mean_of_first(&standing_features, standing_frames);
    let standing_stillness = features::mean_summed_speed(
        &features::speeds(&standing_features, set),
        parts,
        standing_frames,
    ) / furi_speed;
    edges::Teacher {
        start,
        end,
        standing,
        standing_stillness,
    }
}

/// A found furi's span at the full rate: its boundaries, how each was placed, the
/// first pass's span (full-rate frames) and its mean tempo (session frames per
/// teacher frame).
#[derive(Clone, Debug)]
struct FoundSpan {
    start: f64,
    end: f64,
    placings: [Option<edges::Placing>; 2],
    first_pass: placement::Placed,
    tempo: f64,
}

/// The student's time from each first-pass instance in `found` to the one before it
/// and to the one after it in the session (`factor` full-rate frames a coarse
/// frame).
fn gaps_beside(
    found: &[(&Matched, &placement::Placed)],
    factor: usize,
    rate: Hz,
) -> Vec<edges::Beside> {
    let seconds = |coarse: usize| Seconds((coarse * factor) as f64 / rate.0);
    found
        .iter()
        .map(|&(_, p)| {
            let before = found
                .iter()
                .map(|(_, q)| q.end)
                .filter(|&e| e < p.start)
                .max();
            let after = found
                .iter()
                .map(|(_, q)| q.start)
                .filter(|&s| s > p.end)
                .min();
            edges::Beside {
                before: before.map(|e| seconds(p.start - e)),
                after: after.map(|s| seconds(s - p.end)),
            }
        })
        .collect()
}

/// Places both boundaries of one first-pass instance at the full rate.
fn found_span(
    session: &PreparedRecording,
    m: &Matched,
    sf: &SessionFeatures,
    coarse: &placement::Placed,
    factor: usize,
    options: &Options,
    beside: edges::Beside,
) -> FoundSpan {
    let n = session.body.frame_count();
    let tempo = (coarse.end - coarse.start) as f64 / (m.teacher_frames.max(2) - 1) as f64;
    // Back to full-rate frames: the coarse frame c covers [c f, (c + 1) f).
    let p = &placement::Placed {
        start: coarse.start * factor,
        end: (coarse.end * factor + factor - 1).min(n - 1),
        ..*coarse
    };
    let (start, end, placings) = match options.criterion {
        Criterion::Features => {
            let (start, end) =
                edges::place(&sf.student(), &m.edges, (p.start, p.end), tempo, beside);
            (
                start.frame,
                end.frame,
                [Some(start.placing), Some(end.placing)],
            )
        }
        Criterion::Anchored => {
            let (s, e) = anchored_boundaries(session, m.reference, p).unwrap_or((p.start, p.end));
            (s as f64, e as f64, [None; 2])
        }
    };
    FoundSpan {
        start,
        end,
        placings,
        first_pass: *p,
        tempo,
    }
}

/// How far two found furi may overlap before one of their boundaries is moved: the
/// boundaries of contiguous furi, placed apart, cross by a few frames as often as
/// not. Chosen on the large dev split: at 0.025 and 0.05 s more synthetic boundaries
/// ended more than 0.05 s off (128, 126 against 124); at 0.1 s none did, and the real
/// cuts' boundaries more than 0.25 s off went from 9 to 5 of 140.
const OVERLAP_SLACK_S: f64 = 0.1;

/// Two found furi this close apart, with a gap between them, meet: where the student
/// flows from one into the next the two boundaries are one moment, placed twice,
/// and both move to one place between them ([`resolve_neighbours`]). Tried on the large dev split
/// at 0.05, 0.1, 0.15 and 0.2 s: at 0.1 s 12 boundaries came nearer the truth by
/// more than 0.02 s and 3 went further (the real cuts' median 0.0174 to 0.0169 s);
/// 0.15 s did as well; at 0.2 s a furi with a short ma before the next was shown at
/// 0.99 with its end 0.27 s late. Taken at the overlap's slack, so that a student
/// who stops between two furi for less than that is moved by less than that. (Small
/// overlaps are left alone, as measured above: there both boundaries are near.)
const GAP_MET_S: f64 = 0.1;

/// Found furi whose spans overlap by more than [`OVERLAP_SLACK_S`] (the placement's
/// first-pass spans never overlap) have at least one boundary wrong, and those less
/// than [`GAP_MET_S`] apart meet (contiguous furi meet there): both boundaries move
/// to one place between them, weighted by the odds of each being right
/// ([`confidence::boundary_certainty`]), and the less certain is then placed by its
/// neighbour. Weighted rather than onto the more certain alone: two boundaries about
/// as certain would otherwise jump from one to the other as the certainties cross,
/// between two takes of one dance played at other tempos. Chosen on the large dev
/// split against the more certain alone, a mean by certainty and by the odds squared
/// and to the fourth: by the odds, the real cuts' median went from 0.0169 to 0.0133 s
/// and the synthetic one from 0.0131 to 0.0126 s, the maxima the same to a
/// millisecond.
fn resolve_neighbours(spans: &mut [FoundSpan], rate: Hz) {
    let (slack, gap) = (OVERLAP_SLACK_S * rate.0, GAP_MET_S * rate.0);
    let mut order: Vec<usize> = (0..spans.len()).collect();
    order.sort_by(|&a, &b| spans[a].start.total_cmp(&spans[b].start));
    let certainty = |p: Option<edges::Placing>| {
        p.and_then(edges::Placing::fit)
            .map_or(0.0, |fit| confidence::boundary_certainty(&fit))
    };
    let neighbour = |p: Option<edges::Placing>| {
        p.and_then(edges::Placing::fit)
            .map(edges::Placing::Neighbour)
    };
    for pair in order.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let apart = spans[b].start - spans[a].end;
        let crossed = apart < -slack;
        let nearly_met = (0.0..=gap).contains(&apart);
        if !crossed && !nearly_met {
            continue;
        }
        let (end_a, start_b) = (spans[a].placings[1], spans[b].placings[0]);
        let (certain_a, certain_b) = (certainty(end_a), certainty(start_b));
        let inside = |at: f64| spans[a].start < at && at < spans[b].end;
        let weighted = meeting_place((spans[a].end, certain_a), (spans[b].start, certain_b));
        let a_surer = certain_a >= certain_b;
        let more_certain = if a_surer {
            spans[a].end
        } else {
            spans[b].start
        };
        let Some(meet) = [weighted, more_certain].into_iter().find(|&at| inside(at)) else {
            continue;
        };
        spans[a].end = meet;
        spans[b].start = meet;
        if a_surer {
            spans[b].placings[0] = neighbour(end_a);
        } else {
            spans[a].placings[1] = neighbour(start_b);
        }
    }
}

/// Where two boundaries (frame, certainty) meet: their mean weighted by the odds of
/// each certainty (one with no fit, certainty 0, weighs nothing against one with).
fn meeting_place((at_a, certain_a): (f64, f64), (at_b, certain_b): (f64, f64)) -> f64 {
    let odds = |c: f64| {
        let c = c.clamp(1e-9, 1.0 - 1e-9);
        c / (1.0 - c)
    };
    let (weight_a, weight_b) = (odds(certain_a), odds(certain_b));
    (weight_a * at_a + weight_b * at_b) / (weight_a + weight_b)
}

/// One placed instance of a furi: its boundaries placed at the full rate, then its
/// comparison with the teacher, and the evidence its confidence is made of (on the
/// span reported, see [`confidence`]).
fn found_result(
    session: &PreparedRecording,
    m: &Matched,
    sf: &SessionFeatures,
    span: &FoundSpan,
    repeat: bool,
    options: &Options,
) -> (FuriResult, confidence::Evidence) {
    let FoundSpan {
        start,
        end,
        placings,
        tempo,
        ..
    } = *span;
    let p = &span.first_pass;
    let mut result = present_result(session, m, &sf.features, (start, end), p, options);
    let name = |placing: Option<edges::Placing>| placing.map_or("anchored", edges::Placing::name);
    result.start_placed_by = name(placings[0]).to_string();
    result.end_placed_by = name(placings[1]).to_string();
    let chance = m.candidates.chance;
    let evidence = confidence::Evidence {
        score: if chance > 0.0 {
            result.cost as f32 / chance
        } else {
            f32::INFINITY
        },
        tempo_ratio: result.duration_s / result.teacher_duration_s,
        unseen_boundaries: placings
            .iter()
            .filter(|p| {
                matches!(
                    p,
                    Some(edges::Placing::FirstPass | edges::Placing::Filled(_))
                )
            })
            .count() as u8,
        boundary_certainty: placings
            .iter()
            .filter_map(|p| p.and_then(edges::Placing::fit))
            .map(|fit| confidence::boundary_certainty(&fit))
            .product(),
        disputed_boundaries: [start, end]
            .iter()
            .zip(&placings)
            .filter(|(at, placing)| match placing {
                Some(edges::Placing::Pass { profile }) => {
                    (*at - profile.frame).abs() > edges::disputed_beyond(session.body.rate, tempo)
                }
                _ => false,
            })
            .count() as u8,
        repeat,
    };
    (result, evidence)
}

/// The paper's anchored criterion on candidate starts within half a second of the
/// first-pass start.
fn anchored_boundaries(
    session: &PreparedRecording,
    reference: &Reference,
    p: &placement::Placed,
) -> Option<(usize, usize)> {
    let rate = session.body.rate;
    let teacher = &reference.prepared.body;
    let series = anchored::anchored_series(teacher, reference.span.start, reference.span, 1.0)?;
    let dims = anchored::MARKERS.len() * 3;
    let at_session_rate = Features {
        rate: teacher.rate,
        dims,
        data: series,
        filled: Vec::new(),
    }
    .resampled(rate);
    let scale = features::body_height_mm(teacher) / features::body_height_mm(&session.body);
    let window = rate.frames_in(Seconds(0.5)).0;
    let starts =
        p.start.saturating_sub(window)..(p.start + window + 1).min(session.body.frame_count());
    let (start, end, _) = anchored::best_start(
        &session.body,
        starts,
        &at_session_rate.data,
        at_session_rate.frames(),
        scale,
    )?;
    Some((start, end))
}

/// Furi in story order: present ones by time, absent ones at their story position.
fn order_in_story(furi: &mut Vec<FuriResult>, story: &Story) {
    let position = |name: &str| {
        story
            .references
            .iter()
            .position(|r| r.name == name)
            .unwrap_or(usize::MAX)
    };
    let mut present: Vec<FuriResult> = furi.iter().filter(|f| f.present).cloned().collect();
    present.sort_by_key(|f| f.start_frame);
    let absent: Vec<FuriResult> = furi.iter().filter(|f| !f.present).cloned().collect();
    let mut out = Vec::with_capacity(furi.len());
    let mut absent_iter = absent.into_iter().peekable();
    for f in present {
        while let Some(a) = absent_iter.next_if(|a| position(&a.name) < position(&f.name)) {
            out.push(a);
        }
        out.push(f);
    }
    out.extend(absent_iter);
    *furi = out;
}

fn absent_result(reference: &Reference, confidence: f64) -> FuriResult {
    FuriResult {
        name: reference.name.clone(),
        present: false,
        confidence,
        // Not anywhere: null in the JSON.
        start_s: f64::NAN,
        end_s: f64::NAN,
        duration_s: 0.0,
        teacher_duration_s: reference.duration().0,
        duration_diff_s: 0.0,
        duration_diff_pct: 0.0,
        cost: f64::from(f32::MAX),
        start_frame: 0,
        end_frame: 0,
        score: 0.0,
        angles: Vec::new(),
        chains: Vec::new(),
        tempo_pct: Vec::new(),
        traces: Vec::new(),
        aligned_frames: Vec::new(),
        start_placed_by: String::new(),
        end_placed_by: String::new(),
        band: None,
        ma: Default::default(),
        data_quality: Default::default(),
    }
}

fn present_result(
    session: &PreparedRecording,
    m: &Matched,
    session_features: &Features,
    (start_f, end_f): (f64, f64),
    p: &placement::Placed,
    options: &Options,
) -> FuriResult {
    let rate = session.body.rate;
    let reference = m.reference;
    // The alignment works on whole frames at the matching rate; the times keep the
    // sub-frame boundaries, and the path is stretched back onto full-rate frames with
    // its ends on the refined boundaries and on the teacher's span.
    let (start, end) = (start_f.round() as usize, end_f.round() as usize);
    let factor = match_factor(rate);
    let (coarse_start, coarse_end) = (start / factor, (end / factor).max(start / factor + 1));
    let segment = session_features.slice(coarse_start..coarse_end + 1);
    let teacher_rate = reference.rate();
    let alignment = align::align(segment.series(), m.features.series());
    let stretch = |i: usize, of: usize, first: usize, last: usize| -> usize {
        first + ((i as f64 / of.max(1) as f64) * (last - first) as f64).round() as usize
    };
    let (ref_first, ref_last) = (
        reference.span.start.0,
        reference.span.end.0.saturating_sub(1),
    );
    let path: Vec<(usize, usize)> = alignment
        .as_ref()
        .map(|a| {
            let (n_seg, n_ref) = (segment.frames() - 1, m.features.frames() - 1);
            a.path
                .iter()
                .map(|&(i, j)| {
                    (
                        stretch(i, n_seg, start, end),
                        stretch(j, n_ref, ref_first, ref_last),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let teacher_angles = &reference.prepared.angles;
    let mut angles = against_teacher::angle_differences(&session.angles, teacher_angles, &path);
    let chains = against_teacher::chain_differences(&angles);
    let tempo_pct = against_teacher::tempo_curve(&path, rate, teacher_rate);
    let (traces, aligned_frames) = against_teacher::traces(&session.angles, teacher_angles, &path);
    let start_s = start_f / rate.0;
    let end_s = end_f / rate.0;
    let duration_s = end_s - start_s;
    let teacher_duration_s = reference.duration().0;
    let unweighted =
        against_teacher::furi_score(&angles, &session.angles, duration_s, teacher_duration_s);
    let samples = crate::compare::quality::FuriSamples::new(
        &session.angles.defs,
        &session.role_labels,
        &session.gaps,
        (start, end),
    );
    // The teacher's samples by the same angle definitions, so that indices agree.
    let teacher_samples = crate::compare::quality::FuriSamples::new(
        &session.angles.defs,
        &reference.prepared.role_labels,
        &reference.prepared.gaps,
        (
            reference.span.start.0,
            reference.span.end.0.saturating_sub(1),
        ),
    );
    let band_result = reference.band.as_ref().map(|teacher_band| {
        teacher_band.furi_band(
            &session.angles,
            &path,
            &mut angles,
            duration_s,
            &tempo_pct,
            &aligned_frames,
        )
    });
    let score = match &band_result {
        // With several takes the score is on z (every sample alike).
        Some(result) => band::furi_score(&angles, &session.angles, result.duration_z),
        // Filled samples weigh less in the score; `angles` keep every sample alike.
        None => crate::compare::quality::weighted_joint_rms(
            &session.angles,
            teacher_angles,
            &path,
            &samples,
            &teacher_samples,
        )
        .map_or(unweighted, |r| {
            against_teacher::score_of(r, duration_s, teacher_duration_s)
        }),
    };
    let data_quality = report::quality::FuriQuality {
        angle_quality: samples.shares(&session.angles),
        score_unweighted: Some(unweighted),
    };
    let ma = furi_ma(session, m, (start_f, end_f), &path, options);
    FuriResult {
        name: reference.name.clone(),
        present: true,
        // Set from the whole story's evidence (see `confidence::of_story`).
        confidence: 0.0,
        start_s,
        end_s,
        duration_s,
        teacher_duration_s,
        duration_diff_s: duration_s - teacher_duration_s,
        duration_diff_pct: if teacher_duration_s > 0.0 {
            (duration_s / teacher_duration_s - 1.0) * 100.0
        } else {
            0.0
        },
        cost: alignment
            .as_ref()
            .map_or(f64::from(p.cost), |a| f64::from(a.cost)),
        start_frame: start,
        end_frame: end,
        score,
        angles,
        chains,
        tempo_pct,
        traces,
        aligned_frames,
        start_placed_by: String::new(),
        end_placed_by: String::new(),
        band: band_result,
        ma,
        data_quality,
    }
}

/// The holds and tempo thirds of a furi found from session frame `start` to `end`
/// (fractional).
fn furi_ma(
    session: &PreparedRecording,
    m: &Matched,
    (start, end): (f64, f64),
    path: &against_teacher::FramePath,
    options: &Options,
) -> report::ma::FuriMa {
    let rate = session.body.rate;
    let student = Side {
        body: &session.body,
        first: start.round() as usize,
        last: end.round() as usize,
        span: (Seconds(start / rate.0), Seconds(end / rate.0)),
        standing: session.body.rate.frames_in(options.standing),
    };
    crate::compare::ma::of_furi(
        &student,
        &teacher_side(m.reference, options),
        &m.teacher_holds,
        path,
        &HoldParams::default(),
    )
}

/// The teacher's furi as one side of the ma.
fn teacher_side<'a>(reference: &'a Reference, options: &Options) -> Side<'a> {
    Side {
        body: &reference.prepared.body,
        first: reference.span.start.0,
        last: reference.span.end.0.saturating_sub(1),
        span: reference.exact,
        standing: reference.rate().frames_in(options.standing),
    }
}

fn build_report(
    session: &PreparedRecording,
    story: &Story,
    options: &Options,
    features: &str,
    furi: Vec<FuriResult>,
) -> Report {
    let expected = story.references.len();
    let mut best_per_item: Vec<f64> = vec![0.0; expected];
    for f in furi.iter().filter(|f| f.present) {
        if let Some(k) = story.references.iter().position(|r| r.name == f.name) {
            best_per_item[k] = best_per_item[k].max(f.score);
        }
    }
    let present: Vec<&FuriResult> = furi.iter().filter(|f| f.present).collect();
    let found = story
        .references
        .iter()
        .filter(|r| present.iter().any(|f| f.name == r.name))
        .count();
    let total_diff: f64 = present.iter().map(|f| f.duration_diff_s).sum();
    let mean_abs = if present.is_empty() {
        0.0
    } else {
        present.iter().map(|f| f.duration_diff_s.abs()).sum::<f64>() / present.len() as f64
    };
    let rate = session.body.rate;
    Report {
        schema: report::SCHEMA_VERSION,
        furi_version: env!("CARGO_PKG_VERSION").to_string(),
        session: report::SessionInfo {
            file: session.path.display().to_string(),
            format: session.source.format.name().to_string(),
            file_size: session.file.size_bytes,
            modified_unix_ms: session.file.modified_unix_ms,
            rate_hz: rate.0,
            frames: session.body.frame_count(),
            duration_s: rate.duration_of(Frames(session.body.frame_count())).0,
            marker_set: session.marker_set.clone(),
            marker_set_source: session.marker_set_source.clone(),
            markers: session.markers,
            up: session.up.name(),
            up_source: session.up_source.clone(),
            gaps: session.gaps.clone(),
        },
        story: report::StoryInfo {
            name: story.name.clone(),
            dir: story.dir.display().to_string(),
            references: story
                .references
                .iter()
                .map(|r| report::ReferenceInfo {
                    name: r.name.clone(),
                    file: r.file.display().to_string(),
                    start_s: r.start().0,
                    end_s: r.end().0,
                    duration_s: r.duration().0,
                    trimmed_by: r.trimmed_by.name().to_string(),
                })
                .collect(),
        },
        method: report::MethodInfo {
            criterion: options.criterion.name().to_string(),
            features: features.to_string(),
            step_pattern:
                "symmetric, slope 1/2..2 (Sakoe-Chiba P=1), cost normalised by path weight n+M"
                    .into(),
        },
        summary: report::Summary {
            furi_found: found,
            furi_expected: expected,
            score: best_per_item.iter().sum::<f64>() / expected.max(1) as f64,
            total_duration_diff_s: total_diff,
            mean_abs_duration_diff_s: mean_abs,
        },
        warnings: session.warnings.clone(),
        furi,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::boundary::BoundaryFit;

    /// A story of furi of 100 frames each, placed at `lengths`.
    fn story_at(lengths: &[usize]) -> Option<f64> {
        let items: Vec<placement::Candidates> = lengths
            .iter()
            .map(|_| placement::Candidates {
                ends: Vec::new(),
                reference_frames: 100,
                chance: 1.0,
            })
            .collect();
        let mut start = 0;
        let placed: Vec<placement::Placed> = lengths
            .iter()
            .enumerate()
            .map(|(item, &length)| {
                let p = placement::Placed {
                    item,
                    start,
                    end: start + length - 1,
                    cost: 0.1,
                    score: 0.1,
                };
                start += length;
                p
            })
            .collect();
        story_stretch(&items, &placed)
    }

    #[test]
    fn the_teacher_is_played_at_the_story_tempo_only_beyond_the_kernels_reach() {
        // The band of ln 1.5 about the story's tempo stays within the slope limit
        // of 2 up to a tempo of 2 / 1.5, either way.
        assert_eq!(story_at(&[100, 120, 130]), None);
        assert_eq!(story_at(&[80, 78, 76]), None);
        let slow = story_at(&[130, 140, 150]).unwrap();
        assert!((slow - 1.4).abs() < 1e-6, "{slow}");
        let fast = story_at(&[60, 70, 80]).unwrap();
        assert!((fast - 0.7).abs() < 1e-6, "{fast}");
        assert_eq!(story_at(&[]), None);
    }

    fn fit(cost: f32, rival_cost: f32) -> Option<edges::Placing> {
        Some(edges::Placing::Profile(BoundaryFit {
            frame: 0.0,
            cost,
            tempo: 1.0,
            rival_cost,
            unseen_share: 0.0,
            moved: Seconds(0.0),
        }))
    }

    fn span(start: f64, end: f64, placings: [Option<edges::Placing>; 2]) -> FoundSpan {
        FoundSpan {
            start,
            end,
            placings,
            first_pass: placement::Placed {
                item: 0,
                start: start as usize,
                end: end as usize,
                cost: 0.0,
                score: 0.0,
            },
            tempo: 1.0,
        }
    }

    #[test]
    fn of_two_crossing_boundaries_the_less_certain_moves_near_the_other() {
        let rate = Hz(100.0);
        let (sure, unsure) = (fit(0.01, 0.5), fit(0.3, 0.31));
        // The second furi's start, unsure, 0.8 s before the first's end, sure.
        let mut spans = vec![
            span(1500.0, 2500.0, [sure, unsure]),
            span(100.0, 1000.0, [sure, sure]),
        ];
        spans.push(span(920.0, 1400.0, [unsure, sure]));
        resolve_neighbours(&mut spans, rate);
        assert_eq!(spans[2].start, spans[1].end, "they meet");
        assert!(
            (995.0..1000.0).contains(&spans[1].end),
            "near the sure one: {}",
            spans[1].end
        );
        assert!(matches!(
            spans[2].placings[0],
            Some(edges::Placing::Neighbour(_))
        ));
        // The other way round: the end is the one that yields.
        let (end, start) = unsure_end_then_sure_start(1000.0, 920.0);
        assert_eq!(end, start);
        assert!((920.0..925.0).contains(&end), "{end}");
        // Within a tenth of a second they are left as placed.
        assert_eq!(unsure_end_then_sure_start(1000.0, 991.0), (1000.0, 991.0));
    }

    /// A furi whose end is unsure, then one whose start is sure, at 100 Hz, after
    /// their boundaries are resolved: that end and that start.
    fn unsure_end_then_sure_start(end: f64, start: f64) -> (f64, f64) {
        let (sure, unsure) = (fit(0.01, 0.5), fit(0.3, 0.31));
        let mut spans = vec![
            span(100.0, end, [sure, unsure]),
            span(start, 1400.0, [sure, sure]),
        ];
        resolve_neighbours(&mut spans, Hz(100.0));
        if spans[0].end != end {
            assert!(matches!(
                spans[0].placings[1],
                Some(edges::Placing::Neighbour(_))
            ));
        }
        (spans[0].end, spans[1].start)
    }

    #[test]
    fn boundaries_placed_a_little_apart_meet_near_the_more_certain() {
        // 0.08 s apart: the unsure end moves near the sure start.
        let (end, start) = unsure_end_then_sure_start(1000.0, 1008.0);
        assert_eq!(end, start);
        assert!((1007.0..1008.0).contains(&end), "{end}");
        // 0.3 s apart (a ma between them): left as placed.
        assert_eq!(unsure_end_then_sure_start(1000.0, 1030.0), (1000.0, 1030.0));
    }

    #[test]
    fn boundaries_meet_by_the_odds_of_their_certainties() {
        assert_eq!(meeting_place((1000.0, 0.9), (1010.0, 0.9)), 1005.0);
        // Odds 9 against odds 1: a tenth of the way from the surer one.
        let at = meeting_place((1000.0, 0.9), (1010.0, 0.5));
        assert!((at - 1001.0).abs() < 1e-9, "{at}");
        // A boundary with no fit weighs nothing.
        let at = meeting_place((1000.0, 0.0), (1010.0, 0.6));
        assert!((at - 1010.0).abs() < 1e-6, "{at}");
        // As one certainty grows past the other the place moves towards it a little
        // at a time, never by a jump (two takes of one dance differ a little): by
        // less than a tenth of a frame for a thousandth of certainty.
        let mut last = meeting_place((1000.0, 0.5), (1010.0, 0.9));
        for step in 1..=499 {
            let certain_a = 0.5 + f64::from(step) * 0.001;
            let at = meeting_place((1000.0, certain_a), (1010.0, 0.9));
            assert!(at <= last && last - at < 0.1, "{certain_a}: {last} -> {at}");
            last = at;
        }
    }
}
