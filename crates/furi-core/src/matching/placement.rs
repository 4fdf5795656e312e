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
//! maximises the total margin below it.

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

/// Places the story items in order. `n` is the session length in frames.
///
/// `last[k][i]` is the best total over frames [0, i) when the last instance placed is
/// of item k; `upto[k][i] = min(upto[k-1][i], last[k][i])` allows items to be absent.
/// A repeat must beat the threshold by [`PresenceRule::repeat_margin`] more than a
/// first instance.
pub fn place(items: &[Candidates], n: usize, rule: &PresenceRule) -> Vec<Placed> {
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
                if gain < 0.0 && upto_prev[s] + gain < value {
                    value = upto_prev[s] + gain;
                    c = Choice::First;
                }
                if gain + repeat_margin < 0.0 && last[row + s] + gain + repeat_margin < value {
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
        let placed = place(&[a, b, c], 120, &PresenceRule::default());
        assert_eq!(
            placed.iter().map(|p| p.item).collect::<Vec<_>>(),
            vec![0, 1, 1, 2]
        );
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
