//! Joint placement of a whole story's furi in a session: every furi in story order,
//! without overlap, with gaps of any length between them, each present or not, and
//! repeated where the student danced it again. A one-pass dynamic programme over the
//! per-end candidates of every reference, so that one good match cannot steal the
//! frames of another.
//!
//! Each candidate is judged by its cost relative to the reference's chance level
//! (the median cost of matching it anywhere in the session): a real furi matches far
//! below chance. An instance is worth placing when that ratio, plus a penalty for a
//! length far from the reference's, is below the presence threshold; the programme
//! maximises the total margin below it. The story is then placed again with only
//! the instances the judgement of the reported spans could show as present
//! ([`place_as_shown`]): a total margin lets two false instances outweigh one true.

use super::confidence::{RELATIVE_COST_LIMIT, TEMPO_BAND_LN, median};
use super::kernel::EndMatch;

/// The candidates of one story item.
#[derive(Clone, Debug)]
pub struct Candidates {
    /// One per session frame taken as the end of the match.
    pub ends: Vec<EndMatch>,
    /// The reference's length, in session frames.
    pub reference_frames: usize,
    /// The median cost of the reference anywhere in the session.
    pub chance: f32,
}

/// Parameters of the presence decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PresenceRule {
    /// A match is present when cost / chance (plus length penalty) is below this.
    pub threshold: f32,
    /// Weight of ln(length / reference length)^2.
    pub length_weight: f32,
    /// The width of the confidence curve around the threshold, as a fraction of it.
    pub softness: f32,
}

impl Default for PresenceRule {
    fn default() -> Self {
        PresenceRule {
            threshold: 0.45,
            length_weight: 0.0,
            softness: 0.15,
        }
    }
}

impl PresenceRule {
    /// The evidence against presence of a candidate: cost / chance plus the length
    /// penalty. Below the threshold means present.
    pub fn score(&self, candidate: &Candidates, end: usize) -> f32 {
        let m = candidate.ends[end];
        if !m.cost.is_finite() || candidate.chance <= 0.0 {
            return f32::INFINITY;
        }
        let length = (end + 1 - m.start as usize) as f32;
        let ratio = (length / candidate.reference_frames.max(1) as f32).ln();
        m.cost / candidate.chance + self.length_weight * ratio * ratio
    }

    /// Confidence (0..1) that a candidate with this score is the furi.
    pub fn confidence(&self, score: f32) -> f64 {
        if !score.is_finite() {
            return 0.0;
        }
        let width = (self.threshold * self.softness).max(1e-6);
        1.0 / (1.0 + (f64::from(score - self.threshold) / f64::from(width)).exp())
    }

    /// How much further below the threshold a furi's second and later instances
    /// must come: a student dancing a furi twice is rarer than dancing it once.
    pub fn repeat_margin(&self) -> f32 {
        self.threshold * 0.5
    }
}

/// The median of the finite costs: how well the reference matches anywhere.
pub(crate) fn chance_level(ends: &[EndMatch]) -> f32 {
    let mut costs: Vec<f32> = ends
        .iter()
        .map(|e| e.cost)
        .filter(|c| c.is_finite())
        .collect();
    if costs.is_empty() {
        return f32::INFINITY;
    }
    let mid = costs.len() / 2;
    *costs.select_nth_unstable_by(mid, f32::total_cmp).1
}

/// One placed furi.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    /// Index of the story item.
    pub item: usize,
    /// First and last session frame (inclusive).
    pub start: usize,
    pub end: usize,
    pub cost: f32,
    pub score: f32,
}

/// How a cell of the programme was reached.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Choice {
    /// The frame before i is not the end of an instance of this item.
    Carry,
    /// An instance of this item ends at i - 1, the first of this item.
    First,
    /// An instance ends at i - 1, after another instance of the same item.
    Repeat,
}

/// What the story's own placement says of every instance: the student's tempo over
/// the story and how well its furi match, each the median over the placed furi.
#[derive(Clone, Copy, Debug, PartialEq)]
struct StoryNorms {
    /// ln(length / reference length).
    ln_tempo: f32,
    /// The score ([`PresenceRule::score`]).
    score: f32,
}

impl StoryNorms {
    /// None if nothing is placed.
    fn of(items: &[Candidates], placed: &[Placed]) -> Option<StoryNorms> {
        let tempos = placed
            .iter()
            .map(|p| ln_tempo(&items[p.item], p.start, p.end));
        Some(StoryNorms {
            ln_tempo: finite_median(tempos)?,
            score: finite_median(placed.iter().map(|p| p.score))?,
        })
    }

    /// Whether an instance from `start` to `end` of `item` could be shown as
    /// present ([`super::confidence::of_story`]) for its tempo: within the band
    /// about the story's.
    fn in_tempo_band(&self, item: &Candidates, (start, end): (usize, usize)) -> bool {
        f64::from((ln_tempo(item, start, end) - self.ln_tempo).abs()) <= TEMPO_BAND_LN
    }

    /// Whether a furi placed more than once could show this instance as present
    /// for its score: within [`RELATIVE_COST_LIMIT`] times the story's (the
    /// judgement holds a repeat to it).
    fn like_the_story(&self, placed: &Placed) -> bool {
        f64::from(placed.score) <= RELATIVE_COST_LIMIT * f64::from(self.score)
    }
}

/// What the second placement leaves out.
struct Admission<'a> {
    norms: StoryNorms,
    /// (item, start frame) of matches refused: every end the match was carried to
    /// from that start.
    refused: &'a [(usize, usize)],
}

impl Admission<'_> {
    fn admits(&self, k: usize, item: &Candidates, span: (usize, usize)) -> bool {
        self.norms.in_tempo_band(item, span) && !self.refused.contains(&(k, span.0))
    }
}

/// The instances of furi placed more than once that are not like the story's
/// ([`StoryNorms::like_the_story`]).
fn unlike_repeated(placed: &[Placed], norms: &StoryNorms) -> Vec<(usize, usize)> {
    placed
        .iter()
        .filter(|p| placed.iter().filter(|q| q.item == p.item).count() > 1)
        .filter(|p| !norms.like_the_story(p))
        .map(|p| (p.item, p.start))
        .collect()
}

/// The median of the finite values; None if there are none. Taken in f64 and
/// rounded back, it is the f32 median to the bit where the two middle values lie
/// within 2^29 of each other (their sum is then exact in f64, and halving commutes
/// with rounding), as tempos and scores of one story do.
fn finite_median(values: impl Iterator<Item = f32>) -> Option<f32> {
    median(values.map(f64::from).filter(|v| v.is_finite())).map(|m| m as f32)
}

/// ln(length / reference length) of a match from `start` to `end` (inclusive).
fn ln_tempo(item: &Candidates, start: usize, end: usize) -> f32 {
    ((end + 1 - start) as f32 / item.reference_frames.max(1) as f32).ln()
}

/// Places the story items in order (`n` is the session length in frames), each
/// instance one the judgement of the reported spans ([`super::confidence`]) could
/// show as present: the story is placed once, its tempo and its furi's scores are
/// the medians of what was placed, and it is placed again from the candidates
/// within the tempo band about it, each repeat with a score within
/// [`RELATIVE_COST_LIMIT`] times the story's. The programme maximises the total
/// margin below the threshold, which two instances can outweigh one: a furi cut
/// short, the rest of it taken by a repeat of the next that matched ten times worse
/// than the story's furi, each of which the judgement then refused, while the furi
/// whole had its frames (a real take played at 1.25x).
pub fn place_as_shown(items: &[Candidates], n: usize, rule: &PresenceRule) -> Vec<Placed> {
    let mut placed = place_within(items, n, rule, None);
    let mut refused = Vec::new();
    // The norms of a placement with false instances are not the story's: each
    // round takes them from the round before, until the placement keeps to them.
    for _ in 0..REFUSAL_ROUNDS {
        let Some(norms) = StoryNorms::of(items, &placed) else {
            break;
        };
        let admission = Admission {
            norms,
            refused: &refused,
        };
        let next = place_within(items, n, rule, Some(&admission));
        let unlike = unlike_repeated(&next, &norms);
        let settled = unlike.is_empty() && next == placed;
        refused.extend(unlike);
        placed = next;
        if settled {
            break;
        }
    }
    placed
}

/// The student's tempo over the story (the median over the placed furi of length /
/// reference length); None if nothing is placed.
pub fn story_tempo(items: &[Candidates], placed: &[Placed]) -> Option<f64> {
    StoryNorms::of(items, placed).map(|norms| f64::from(norms.ln_tempo).exp())
}

/// How many times the story is placed again at most.
const REFUSAL_ROUNDS: usize = 6;

/// Places the story items in order. `n` is the session length in frames.
pub fn place(items: &[Candidates], n: usize, rule: &PresenceRule) -> Vec<Placed> {
    place_within(items, n, rule, None)
}

/// Places the story items in order, each instance one that `admission` admits if
/// it is given.
///
/// `last[k][i]` is the best total over frames [0, i) when the last instance placed is
/// of item k; `upto[k][i] = min(upto[k-1][i], last[k][i])` allows items to be absent.
/// A repeat must beat the threshold by [`PresenceRule::repeat_margin`] more than a
/// first instance.
fn place_within(
    items: &[Candidates],
    n: usize,
    rule: &PresenceRule,
    admission: Option<&Admission<'_>>,
) -> Vec<Placed> {
    let k_count = items.len();
    if k_count == 0 || n == 0 {
        return Vec::new();
    }
    let width = n + 1;
    let repeat_margin = rule.repeat_margin();
    let mut last = vec![f32::INFINITY; k_count * width];
    let mut choice = vec![Choice::Carry; k_count * width];
    let mut upto_prev = vec![0.0f32; width];
    let mut upto_all = Vec::with_capacity(k_count);
    for (k, item) in items.iter().enumerate() {
        let row = k * width;
        for i in 1..=n {
            let mut value = last[row + i - 1];
            let mut c = Choice::Carry;
            let end = i - 1;
            if let Some(m) = item.ends.get(end).filter(|m| m.start as usize <= end) {
                let gain = rule.score(item, end) - rule.threshold;
                let s = m.start as usize;
                let admitted = admission.is_none_or(|a| a.admits(k, item, (s, end)));
                if gain < 0.0 && upto_prev[s] + gain < value && admitted {
                    value = upto_prev[s] + gain;
                    c = Choice::First;
                }
                if gain + repeat_margin < 0.0
                    && last[row + s] + gain + repeat_margin < value
                    && admitted
                {
                    value = last[row + s] + gain + repeat_margin;
                    c = Choice::Repeat;
                }
            }
            last[row + i] = value;
            choice[row + i] = c;
        }
        let upto: Vec<f32> = (0..width)
            .map(|i| upto_prev[i].min(last[row + i]))
            .collect();
        upto_all.push(upto_prev);
        upto_prev = upto;
    }
    // Backtrack from the best overall: find which item's `last` gives upto[K-1][n].
    let mut placed = Vec::new();
    let mut i = n;
    let mut k = k_count;
    // `in_last` says whether we are in last[k] (true) or in upto[k] (false).
    let mut in_last = false;
    while i > 0 && k > 0 {
        if !in_last {
            // upto[k-1][i] = min(upto[k-2][i], last[k-1][i])
            let kk = k - 1;
            if last[kk * width + i] <= upto_all[kk][i] && last[kk * width + i].is_finite() {
                k = kk + 1;
                in_last = true;
            } else {
                k = kk;
            }
            continue;
        }
        let kk = k - 1;
        match choice[kk * width + i] {
            Choice::Carry => {
                i -= 1;
                if !last[kk * width + i].is_finite() {
                    break;
                }
            }
            Choice::First | Choice::Repeat => {
                let end = i - 1;
                let m = items[kk].ends[end];
                placed.push(Placed {
                    item: kk,
                    start: m.start as usize,
                    end,
                    cost: m.cost,
                    score: rule.score(&items[kk], end),
                });
                i = m.start as usize;
                if choice[kk * width + end + 1] == Choice::First {
                    in_last = false;
                    k = kk;
                }
            }
        }
    }
    placed.reverse();
    placed
}

/// The best candidate of an item that overlaps none of the placed furi: the
/// evidence for an absent furi's confidence.
pub(crate) fn best_free_score(item: &Candidates, placed: &[Placed], rule: &PresenceRule) -> f32 {
    (0..item.ends.len())
        .filter(|&e| {
            let s = item.ends[e].start as usize;
            placed.iter().all(|p| e < p.start || s > p.end)
        })
        .map(|e| rule.score(item, e))
        .fold(f32::INFINITY, f32::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Candidates with a dip of cost `low` for the match [start, end] and chance 1 elsewhere.
    fn item(n: usize, m: usize, matches: &[(usize, usize, f32)]) -> Candidates {
        let mut ends = vec![
            EndMatch {
                cost: 1.0,
                start: 0
            };
            n
        ];
        for (e, end) in ends.iter_mut().enumerate() {
            end.start = e.saturating_sub(m - 1) as u32;
        }
        for &(s, e, low) in matches {
            ends[e] = EndMatch {
                cost: low,
                start: s as u32,
            };
        }
        Candidates {
            ends,
            reference_frames: m,
            chance: 1.0,
        }
    }

    #[test]
    fn places_items_in_order_even_when_a_later_item_matches_earlier() {
        let a = item(100, 10, &[(10, 19, 0.1)]);
        // Item b matches well at 5..14 (overlapping a) and less well at 40..49.
        let b = item(100, 10, &[(5, 14, 0.05), (40, 49, 0.2)]);
        let placed = place(&[a, b], 100, &PresenceRule::default());
        assert_eq!(placed.len(), 2);
        assert_eq!(
            (placed[0].item, placed[0].start, placed[0].end),
            (0, 10, 19)
        );
        assert_eq!(
            (placed[1].item, placed[1].start, placed[1].end),
            (1, 40, 49)
        );
    }

    #[test]
    fn a_furi_that_matches_nowhere_is_left_out() {
        let a = item(100, 10, &[(10, 19, 0.1)]);
        let b = item(100, 10, &[]);
        let c = item(100, 10, &[(60, 69, 0.1)]);
        let placed = place(&[a, b.clone(), c], 100, &PresenceRule::default());
        assert_eq!(
            placed.iter().map(|p| p.item).collect::<Vec<_>>(),
            vec![0, 2]
        );
        assert!(best_free_score(&b, &placed, &PresenceRule::default()) >= 1.0);
    }

    #[test]
    fn a_repeated_furi_is_placed_twice() {
        let a = item(120, 10, &[(10, 19, 0.1)]);
        let b = item(120, 10, &[(30, 39, 0.1), (50, 59, 0.12)]);
        let c = item(120, 10, &[(80, 89, 0.1)]);
        let items = [a, b, c];
        // A repeat like the story's furi is placed as shown too.
        for placed in [
            place(&items, 120, &PresenceRule::default()),
            place_as_shown(&items, 120, &PresenceRule::default()),
        ] {
            assert_eq!(
                placed.iter().map(|p| p.item).collect::<Vec<_>>(),
                vec![0, 1, 1, 2]
            );
        }
    }

    fn spans(placed: &[Placed]) -> Vec<(usize, usize, usize)> {
        placed.iter().map(|p| (p.item, p.start, p.end)).collect()
    }

    /// Furi a whole over 10..=33 and cut short over 10..=`short_end`; b's false
    /// instance over the rest of a (`false_match`: its reference length and cost)
    /// and b again from 34 to `b_end`; c over 50..=61. The placement alone cuts a
    /// short (the margins of the two outweigh a whole); placed as shown, a is whole.
    fn placed_whole_as_shown(short_end: usize, false_match: (usize, f32), b_end: usize) {
        let a = item(80, 20, &[(10, 33, 0.01), (10, short_end, 0.04)]);
        let (b_frames, false_cost) = false_match;
        let b = item(
            80,
            b_frames,
            &[(short_end + 1, 33, false_cost), (34, b_end, 0.01)],
        );
        let c = item(80, 10, &[(50, 61, 0.01)]);
        let items = [a, b, c];
        let rule = PresenceRule::default();
        assert_eq!(
            spans(&place(&items, 80, &rule)),
            vec![
                (0, 10, short_end),
                (1, short_end + 1, 33),
                (1, 34, b_end),
                (2, 50, 61)
            ],
            "the margins of the two outweigh a whole"
        );
        assert_eq!(
            spans(&place_as_shown(&items, 80, &rule)),
            vec![(0, 10, 33), (1, 34, b_end), (2, 50, 61)]
        );
    }

    #[test]
    fn a_furi_cut_short_beyond_the_tempo_band_is_placed_whole() {
        // Cut short, a runs at half the story's tempo: the judgement would refuse it,
        // and b's false instance (as like the story as a repeat must be) would have
        // taken the rest of it.
        placed_whole_as_shown(21, (10, 0.05), 45);
    }

    #[test]
    fn a_repeat_unlike_the_story_does_not_cut_the_furi_before_it_short() {
        // Cut short, a stays inside the tempo band (0.9 of the teacher's against a
        // story of 0.75 to 1.25), and so does b's instance over a's rest; but that
        // matches nine times worse than the story's furi, which a repeat may not.
        placed_whole_as_shown(27, (8, 0.09), 43);
    }

    #[test]
    fn confidence_is_one_half_at_the_threshold() {
        let rule = PresenceRule::default();
        assert!((rule.confidence(rule.threshold) - 0.5).abs() < 1e-9);
        assert!(rule.confidence(0.05) > 0.99);
        assert!(rule.confidence(1.0) < 0.01);
        assert_eq!(rule.confidence(f32::INFINITY), 0.0);
    }

    #[test]
    fn chance_level_is_the_median() {
        let ends: Vec<EndMatch> = [3.0, f32::INFINITY, 1.0, 2.0]
            .iter()
            .map(|&c| EndMatch { cost: c, start: 0 })
            .collect();
        assert_eq!(chance_level(&ends), 2.0);
    }
}
