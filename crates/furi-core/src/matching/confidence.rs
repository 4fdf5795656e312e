//! What a found furi's confidence is made of, on the span that is reported.
//!
//! The placement decides presence on the first pass's span; the boundaries then
//! move. So the reported span is scored again with the kernel's own step pattern
//! and normalisation (cost over the path weight, divided by the reference's chance
//! level), and the presence curve of [`PresenceRule::confidence`] is read at that
//! score. Three things the cost does not see lower it further, each by a factor
//! that is 1 where nothing is wrong:
//!
//! - **tempo**: a span much longer or shorter than the teacher's, judged against the
//!   student's own tempo over the story (a slow student's furi are all long); one
//!   outside half to one and a half times that tempo cannot be a confident match;
//! - **cost against the story's other furi**: a furi matched several times worse
//!   than the rest of the take is more likely another movement that looks alike;
//! - **boundaries the student was not seen at** (placed where the first pass put
//!   them): they are a few tenths of a second off as often as not;
//! - **boundaries in dispute**: placed by the pass through the boundary pose more
//!   than half the pass's reach from where the movement profile put them (a pose
//!   the story's furi share can be passed at the end of one and the start of the
//!   next).

use super::boundary::BoundaryFit;
use super::placement::PresenceRule;

/// How far the tempo may stray from the story's before the confidence halves:
/// ln(1.5), a span half as long again as the student's tempo gives.
pub(crate) const TEMPO_BAND_LN: f64 = 0.405;
/// How sharply the confidence falls beyond it (in ln units).
const TEMPO_SOFTNESS_LN: f64 = 0.06;
/// The score, as a multiple of the median of the story's furi, at which the
/// confidence halves,
pub(crate) const RELATIVE_COST_LIMIT: f64 = 3.0;
/// and how sharply it falls beyond that.
const RELATIVE_COST_SOFTNESS: f64 = 0.4;
/// The factor for each boundary placed where the first pass put it, and for each
/// placed by the pass far from where the movement profile put it.
const UNSEEN_BOUNDARY: f64 = 0.85;
const DISPUTED_BOUNDARY: f64 = 0.85;

/// The evidence about one found furi.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evidence {
    /// The reported span's cost over the reference's chance level.
    pub score: f32,
    /// The span's duration over the teacher's.
    pub tempo_ratio: f64,
    /// How many of its two boundaries stayed where the first pass put them.
    pub unseen_boundaries: u8,
    /// How many were placed by the pass far from the movement profile's place: two
    /// estimates of one moment that disagree say it is uncertain.
    pub disputed_boundaries: u8,
    /// The product of [`boundary_certainty`] over the boundaries the movement profile
    /// was fitted at (1 where none was).
    pub boundary_certainty: f64,
    /// Whether an instance of the same furi comes before it: the placement let it in
    /// only by [`PresenceRule::repeat_margin`] more, and so must its own span.
    pub repeat: bool,
}

/// The movement profile's rival place, its fit and its move, as odds that the
/// boundary is within a quarter second: ln odds = 5.8 + 0.65 ln(margin) - 3.0 fit
/// cost - 8.9 moved, where the margin is how much worse the best place more than
/// [`super::boundary::RIVAL_S`] away fits, over the fit's own cost, and `moved` is
/// how far (seconds) the fit moved the boundary from where the first pass put it
/// (two estimates of one moment that disagree). Fitted by logistic regression on a
/// dev split of 20 synthetic stories and 20 real-motion cases (`furi make-corpus
/// --split dev --stories 20 --real-cases 10`, 1,108 boundaries); never on the test
/// split.
const CERTAINTY_INTERCEPT: f64 = 5.8;
const CERTAINTY_PER_LN_MARGIN: f64 = 0.65;
const CERTAINTY_PER_FIT_COST: f64 = -3.0;
const CERTAINTY_PER_SECOND_MOVED: f64 = -8.9;

/// How likely a boundary placed near this fit is within a quarter second: the odds
/// above, times the share of the window where the student was seen enough to judge
/// a place (the boundary may lie where she was not).
pub fn boundary_certainty(fit: &BoundaryFit) -> f64 {
    let ln_odds = CERTAINTY_INTERCEPT
        + CERTAINTY_PER_LN_MARGIN * fit.margin().ln()
        + CERTAINTY_PER_FIT_COST * f64::from(fit.cost)
        + CERTAINTY_PER_SECOND_MOVED * fit.moved.0;
    (1.0 - fit.unseen_share) / (1.0 + (-ln_odds).exp())
}

/// What the evidence says of one found furi.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Judgement {
    pub confidence: f64,
    /// Whether it is present at all: its own span's cost, within the tempo band, is
    /// more likely a match than not (for a repeat, against the repeat's bar and with
    /// its cost against the story's as well). Otherwise the cost against the story's
    /// and the unseen boundaries lower the confidence only: they doubt the span, not
    /// the furi.
    pub present: bool,
}

/// The judgement of every found furi of one session, in the order given.
pub fn of_story(rule: &PresenceRule, found: &[Evidence]) -> Vec<Judgement> {
    let story_tempo = median(
        found
            .iter()
            .map(|e| e.tempo_ratio.ln())
            .filter(|v| v.is_finite()),
    );
    let story_score = median(
        found
            .iter()
            .map(|e| f64::from(e.score))
            .filter(|v| v.is_finite()),
    );
    found
        .iter()
        .map(|e| {
            let bar = if e.repeat { rule.repeat_margin() } else { 0.0 };
            let presence = rule.confidence(e.score + bar);
            let tempo = story_tempo.map_or(1.0, |t| tempo_factor(e.tempo_ratio.ln() - t));
            let cost = story_score.map_or(1.0, |s| cost_factor(f64::from(e.score), s));
            let unseen = UNSEEN_BOUNDARY.powi(i32::from(e.unseen_boundaries));
            let disputed = DISPUTED_BOUNDARY.powi(i32::from(e.disputed_boundaries));
            Judgement {
                confidence: presence * tempo * cost * unseen * disputed * e.boundary_certainty,
                // A repeat is rarer than a first instance: all its evidence must
                // hold, its cost against the story's too.
                present: presence * tempo * if e.repeat { cost } else { 1.0 } >= 0.5,
            }
        })
        .collect()
}

/// 1 inside the tempo band, falling to 1/2 at its edge and on to 0.
fn tempo_factor(ln_deviation: f64) -> f64 {
    if !ln_deviation.is_finite() {
        return 0.0;
    }
    falling(ln_deviation.abs(), TEMPO_BAND_LN, TEMPO_SOFTNESS_LN)
}

/// 1 for a score like the story's, 1/2 at [`RELATIVE_COST_LIMIT`] times it.
fn cost_factor(score: f64, story: f64) -> f64 {
    if story <= f64::EPSILON || !score.is_finite() {
        return 1.0;
    }
    falling(score / story, RELATIVE_COST_LIMIT, RELATIVE_COST_SOFTNESS)
}

/// A logistic step down through 1/2 at `at`, of width `softness`.
fn falling(x: f64, at: f64, softness: f64) -> f64 {
    1.0 / (1.0 + ((x - at) / softness).exp())
}

/// The median; None if there are no values.
pub(crate) fn median(values: impl Iterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Seconds;

    fn confidences(rule: &PresenceRule, found: &[Evidence]) -> Vec<f64> {
        of_story(rule, found).iter().map(|j| j.confidence).collect()
    }

    #[test]
    fn only_the_tempo_band_and_the_own_cost_make_a_furi_absent() {
        let rule = PresenceRule::default();
        let found = [
            evidence(0.1, 1.2),
            evidence(0.1, 1.2),
            evidence(0.1, 0.6),
            evidence(0.3, 1.2),
        ];
        let j = of_story(&rule, &found);
        assert!(!j[2].present, "{j:?}");
        // Three times the story's cost: doubted, still present.
        assert!(j[3].present && j[3].confidence < 0.6, "{j:?}");
        let mut far = evidence(0.9, 1.2);
        far.unseen_boundaries = 2;
        assert!(!of_story(&rule, &[far])[0].present);
    }

    #[test]
    fn a_repeat_must_clear_the_placements_higher_bar_on_its_own_span() {
        let rule = PresenceRule::default();
        // Between the repeat's bar (0.225) and the first instance's (0.45).
        let first = evidence(0.3, 1.0);
        let repeat = Evidence {
            repeat: true,
            ..first
        };
        let j = of_story(&rule, &[first, repeat]);
        assert!(j[0].present && !j[1].present, "{j:?}");
        let clear = Evidence {
            score: 0.1,
            ..repeat
        };
        assert!(of_story(&rule, &[first, clear])[1].present);
    }

    fn evidence(score: f32, tempo_ratio: f64) -> Evidence {
        Evidence {
            score,
            tempo_ratio,
            unseen_boundaries: 0,
            disputed_boundaries: 0,
            boundary_certainty: 1.0,
            repeat: false,
        }
    }

    #[test]
    fn a_story_danced_evenly_keeps_the_presence_confidence() {
        let rule = PresenceRule::default();
        let found = [
            evidence(0.1, 1.3),
            evidence(0.12, 1.25),
            evidence(0.09, 1.35),
        ];
        let c = confidences(&rule, &found);
        for (c, e) in c.iter().zip(&found) {
            assert!((c - rule.confidence(e.score)).abs() < 0.02, "{c}");
            assert!(*c > 0.9);
        }
    }

    #[test]
    fn a_furi_far_off_the_students_tempo_is_not_confident() {
        let rule = PresenceRule::default();
        // The student dances at 1.2; one furi came out at 0.6: a span cut short.
        let found = [
            evidence(0.1, 1.2),
            evidence(0.1, 1.2),
            evidence(0.1, 0.6),
            evidence(0.1, 1.15),
        ];
        let c = confidences(&rule, &found);
        assert!(c[2] < 0.5, "{c:?}");
        assert!(c[0] > 0.9 && c[3] > 0.9, "{c:?}");
    }

    #[test]
    fn a_furi_matched_far_worse_than_the_rest_is_not_confident() {
        let rule = PresenceRule::default();
        let found = [
            evidence(0.05, 1.0),
            evidence(0.06, 1.0),
            evidence(0.3, 1.0),
            evidence(0.05, 1.0),
        ];
        let c = confidences(&rule, &found);
        assert!(c[2] < 0.5, "{c:?}");
        assert!(c[1] > 0.9, "{c:?}");
    }

    #[test]
    fn unseen_boundaries_lower_the_confidence_below_a_shown_certainty() {
        let rule = PresenceRule::default();
        let mut e = evidence(0.05, 1.0);
        e.unseen_boundaries = 1;
        let c = confidences(&rule, &[e, evidence(0.05, 1.0)]);
        assert!(c[0] < 0.9 && c[0] > 0.5, "{c:?}");
        assert!(c[1] > 0.9);
    }

    #[test]
    fn a_boundary_in_dispute_is_not_shown_as_certain() {
        let rule = PresenceRule::default();
        let mut e = evidence(0.05, 1.0);
        e.disputed_boundaries = 1;
        let c = confidences(&rule, &[e, evidence(0.05, 1.0)]);
        assert!(c[0] < 0.9 && c[0] > 0.5, "{c:?}");
        assert!(of_story(&rule, &[e])[0].present);
    }

    fn fit(cost: f32, rival_cost: f32, unseen_share: f64) -> BoundaryFit {
        BoundaryFit {
            frame: 100.0,
            cost,
            tempo: 1.0,
            rival_cost,
            unseen_share,
            moved: Seconds(0.0),
        }
    }

    #[test]
    fn a_boundary_with_a_rival_place_that_fits_as_well_is_uncertain() {
        let unique = boundary_certainty(&fit(0.01, 0.5, 0.0));
        let rivalled = boundary_certainty(&fit(0.01, 0.0101, 0.0));
        let near_rival = boundary_certainty(&fit(0.01, 0.011, 0.0));
        let alone = boundary_certainty(&fit(0.01, f32::INFINITY, 0.0));
        assert!(unique > 0.99 && alone >= unique, "{unique} {alone}");
        // A tie costs about three parts in a hundred at this fit: the dev split
        // rarely saw a rival this close at a boundary the fit did not move.
        assert!(
            rivalled < near_rival && near_rival < unique && rivalled < 0.95,
            "{rivalled} {near_rival}"
        );
        // The margin is relative: the same difference over a poor fit says less.
        assert!(
            boundary_certainty(&fit(0.3, 0.35, 0.0)) < boundary_certainty(&fit(0.01, 0.06, 0.0))
        );
    }

    #[test]
    fn a_boundary_the_fit_moved_far_from_the_first_pass_is_uncertain() {
        let moved = |s: f64| {
            boundary_certainty(&BoundaryFit {
                moved: Seconds(s),
                ..fit(0.05, 0.5, 0.0)
            })
        };
        assert!(moved(0.0) > 0.99, "{}", moved(0.0));
        assert!(moved(0.3) < moved(0.1) && moved(0.1) < moved(0.0));
        // A second from the first pass, a good fit is more likely wrong than right.
        assert!(moved(1.0) < 0.5, "{}", moved(1.0));
    }

    #[test]
    fn a_window_half_unseen_halves_the_certainty() {
        let seen = boundary_certainty(&fit(0.01, 0.5, 0.0));
        let half = boundary_certainty(&fit(0.01, 0.5, 0.5));
        assert!((half - seen / 2.0).abs() < 1e-12, "{seen} {half}");
    }

    #[test]
    fn a_lone_furi_is_judged_by_its_own_cost() {
        let rule = PresenceRule::default();
        let c = confidences(&rule, &[evidence(0.2, 0.7)]);
        // Its own score is the story's median: the cost factor is 1/(1 + e^-5).
        assert!((c[0] - rule.confidence(0.2)).abs() < 0.01, "{c:?}");
    }
}
