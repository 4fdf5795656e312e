//! Where a student flows through a furi's boundary pose without stopping.
//!
//! A furi begins in a pose and ends in one. A student who holds there starts the furi
//! where the movement starts, which the movement profile ([`super::boundary`]) places;
//! a student who flows on from the movement before (no held pose between two furi, or
//! a phrase cut out of continuous motion) starts it at the moment of passing through
//! that pose: the movement before it is not the teacher's, so no profile of the
//! teacher's can say when, but the pose can. Her pose is compared with the teacher's
//! boundary pose moved by the difference of their standing poses where both stood
//! still (a body or a marker placement of its own shifts every pose alike), and the
//! pass is a sharp minimum of their distance: it falls on both sides, which the edge
//! of a held pose the student leaves does not, and she is moving there.

use super::boundary::Profile;

/// What counts as passing through the pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassRule {
    /// The distance at the pass is below this (feature units).
    pub close: f64,
    /// It grows by at least this on both sides within `side` frames (read between
    /// frames: a take played slower reads it at the same moment of the movement, not
    /// at a rounding's nearest frame, which moved the balance below by a tenth),
    pub rise: f64,
    pub side: f64,
    /// and on its side outside the furi (before a start, after an end) by at least
    /// this share of its side inside: a student who steps towards the pose as she
    /// leaves a hold makes a minimum that hardly rises on the hold's side, one who
    /// flows through it rises on both. Only the outside is held to the inside: a
    /// student who slows into a furi's last pose and goes on fast into the next
    /// makes a minimum that rises far more outside, and is passing through the pose.
    /// (The rise alone is measured against the standing noise, which a take
    /// resampled in time has a little less of.)
    pub balance: f64,
    /// An outside that rises by at least this (feature units) is a pass whatever
    /// the inside: a student who flows through the pose slowly and on into the furi
    /// fast rises well clear of the noise outside and far more inside, and the
    /// balance alone flipped such a pass with the tempo (one take played at 1.25x
    /// fell from 0.21 of its inside to 0.17, and its start moved 0.06 s to where the
    /// movement profile put it).
    pub clear: f64,
    /// The student's summed part speed there (rad/s) is at least this.
    pub moving: f64,
    /// The distance is averaged over this many frames either side.
    pub smooth: usize,
}

/// Where a pass is looked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Around {
    /// The movement profile's boundary, session frames;
    pub guess: f64,
    /// how far from it, frames;
    pub reach: usize,
    /// +1 into the furi from a start, -1 from an end.
    pub inwards: f64,
}

/// The moment, within `reach` frames of `guess`, when the student passes through
/// `target` (a pose: the first `target.len()` dimensions of `pose`), by the rule; of
/// several passes, the one furthest in the direction `inwards` (+1 into the furi from
/// a start, -1 from an end), or her [`last_visit`] to the pose beyond it; None if she
/// does not pass through it there. `speed` holds the summed speed of the parts in its
/// first `parts` dimensions.
pub(crate) fn pass_through(
    pose: &Profile<'_>,
    speed: &Profile<'_>,
    parts: usize,
    target: &[f32],
    rule: PassRule,
    Around {
        guess,
        reach,
        inwards,
    }: Around,
) -> Option<f64> {
    let n = pose.series.frames();
    if n < 3 || target.is_empty() || target.len() > pose.series.dims {
        return None;
    }
    let pose_bits = if target.len() >= 64 {
        u64::MAX
    } else {
        (1u64 << target.len()) - 1
    };
    let raw = |i: usize| -> f64 {
        if pose.filled.get(i).is_some_and(|m| m & pose_bits != 0) {
            return f64::INFINITY;
        }
        pose.series.row(i)[..target.len()]
            .iter()
            .zip(target)
            .map(|(p, t)| f64::from(p - t).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    // Marker noise makes a local minimum of every other frame: the distance is
    // averaged over a few frames either side first.
    let h = rule.smooth;
    let distance = |i: usize| -> f64 {
        let (a, b) = (i.saturating_sub(h), (i + h).min(n - 1));
        (a..=b).map(raw).sum::<f64>() / (b - a + 1) as f64
    };
    // At a fractional frame, clamped to the take: linear between the frames either
    // side (unseen if either is).
    let distance_between = |x: f64| -> f64 {
        let x = x.clamp(0.0, (n - 1) as f64);
        let (j, t) = (x.floor() as usize, x.fract());
        let a = distance(j);
        if t == 0.0 {
            return a;
        }
        a + (distance((j + 1).min(n - 1)) - a) * t
    };
    let summed_speed = |i: usize| -> f64 {
        speed
            .series
            .row(i.min(speed.series.frames().saturating_sub(1)))[..parts]
            .iter()
            .map(|v| f64::from(*v))
            .sum()
    };
    let centre = (guess.round().max(0.0) as usize).min(n - 1);
    let (lo, hi) = (
        centre.saturating_sub(reach).max(1),
        (centre + reach).min(n - 2),
    );
    let mut best: Option<usize> = None;
    for i in lo..=hi {
        let d = distance(i);
        let is_minimum = d.is_finite() && d <= distance(i - 1) && d < distance(i + 1);
        let (before, after) = (
            distance_between(i as f64 - rule.side),
            distance_between(i as f64 + rule.side),
        );
        if !is_minimum || d >= rule.close || summed_speed(i) < rule.moving {
            continue;
        }
        // A side that was not seen (filled over missing markers) says nothing of a
        // rise: the minimum may as well be the edge of a held pose.
        let (outer, inner) = if inwards > 0.0 {
            (before - d, after - d)
        } else {
            (after - d, before - d)
        };
        if !before.is_finite()
            || !after.is_finite()
            || outer.min(inner) < rule.rise
            || (outer < rule.balance * inner && outer < rule.clear)
        {
            continue;
        }
        // Of several passes, the one nearest the inside of the furi: a student who
        // comes back to the pose in a ma between two furi passes it twice, and the
        // furi starts where she leaves it for the last time (ends where she first
        // arrives).
        if best.is_none_or(|b: usize| (i as f64 - b as f64) * inwards > 0.0) {
            best = Some(i);
        }
    }
    let i = last_visit(best?, (lo, hi), inwards, rule, &distance, &summed_speed);
    Some(moment_of_pass(i, n, rule, &distance))
}

/// The moment of the pass at frame `i` (a minimum of `distance`, one of `n`
/// frames), between frames.
fn moment_of_pass(i: usize, n: usize, rule: PassRule, distance: &impl Fn(usize) -> f64) -> f64 {
    let d = distance(i);
    // The pass is the middle of where she lingers near the pose (a student who
    // passes slowly stays near it, and the frame nearest to it is then any of several
    // that noise decides between): the centroid of how far the distance dips below
    // half the rise above its least, over the stretch around the pass that stays
    // within the whole rise of it. A small bump in that stretch weighs little either
    // way: a stretch cut where the distance first rose past half the rise moved the
    // pass by half the stretch when the bump did.
    let level = d + rule.rise / 2.0;
    let extent = d + rule.rise;
    let last_near = |step: isize| -> Option<usize> {
        let mut j = i;
        loop {
            let next = j.checked_add_signed(step).filter(|&k| k < n)?;
            if next.abs_diff(i) as f64 > 2.0 * rule.side {
                return None;
            }
            let b = distance(next);
            if !b.is_finite() {
                return None;
            }
            if b >= extent {
                return Some(j);
            }
            j = next;
        }
    };
    let (Some(first), Some(last)) = (last_near(-1), last_near(1)) else {
        return i as f64;
    };
    let (mut area, mut moment) = (0.0, 0.0);
    for j in first.saturating_sub(1)..=last.min(n - 2) {
        let (a, m) = dip_below(level, distance(j), distance(j + 1));
        area += a;
        moment += a * j as f64 + m;
    }
    if area > 0.0 { moment / area } else { i as f64 }
}

/// The area by which a line from `a` (at 0) to `b` (at 1) dips below `level`, and its
/// first moment about 0.
fn dip_below(level: f64, a: f64, b: f64) -> (f64, f64) {
    if !(a.is_finite() && b.is_finite()) || (a >= level && b >= level) {
        return (0.0, 0.0);
    }
    // Where the line meets the level, if it does (then a != b).
    let meets = || ((level - a) / (b - a)).clamp(0.0, 1.0);
    let (x0, x1) = if a < level && b < level {
        (0.0, 1.0)
    } else if a < level {
        (0.0, meets())
    } else {
        (meets(), 1.0)
    };
    let depth = |x: f64| level - (a + (b - a) * x);
    let (g0, g1) = (depth(x0), depth(x1));
    let width = x1 - x0;
    (
        (g0 + g1) / 2.0 * width,
        width * (g0 * (2.0 * x0 + x1) + g1 * (x0 + 2.0 * x1)) / 6.0,
    )
}

/// The student's last visit to the pose before the furi (first after it), from the
/// pass at `i` inwards: a local minimum closer than `rule.close` where she is moving,
/// after a rise of at least `rule.rise` above it since the visit before. The furi
/// starts where she leaves the pose for the last time (ends where she first arrives):
/// a later visit that cannot be judged a pass by itself (its far side not seen, or a
/// ma's small movement before it) makes the earlier pass the end of the furi before.
fn last_visit(
    i: usize,
    (lo, hi): (usize, usize),
    inwards: f64,
    rule: PassRule,
    distance: &impl Fn(usize) -> f64,
    summed_speed: &impl Fn(usize) -> f64,
) -> usize {
    let step = if inwards > 0.0 { 1 } else { -1 };
    let inner = (1..).map_while(|k| {
        i.checked_add_signed(k * step)
            .filter(|j| (lo..=hi).contains(j))
    });
    let (mut last, mut highest) = (i, distance(i));
    for j in inner {
        let d = distance(j);
        if !d.is_finite() {
            continue;
        }
        highest = highest.max(d);
        let is_minimum = d <= distance(j - 1) && d < distance(j + 1);
        if is_minimum
            && d < rule.close
            && highest - d >= rule.rise
            && summed_speed(j) >= rule.moving
        {
            (last, highest) = (j, d);
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::Series;

    fn rule() -> PassRule {
        PassRule {
            close: 0.2,
            rise: 0.05,
            side: 5.0,
            balance: 0.2,
            // The balance alone: its own test below.
            clear: f64::INFINITY,
            moving: 0.5,
            smooth: 1,
        }
    }

    /// One dimension of pose and one of speed: the pose at `x(i)`, its speed.
    fn track(x: impl Fn(f64) -> f64, n: usize) -> (Vec<f32>, Vec<f32>) {
        let pose: Vec<f32> = (0..n).map(|i| x(i as f64) as f32).collect();
        let speed: Vec<f32> = (0..n)
            .map(|i| ((x(i as f64 + 0.5) - x(i as f64 - 0.5)).abs() * 100.0) as f32)
            .collect();
        (pose, speed)
    }

    fn find(pose: &[f32], speed: &[f32], guess: f64) -> Option<f64> {
        find_from(pose, speed, guess, 1.0)
    }

    fn find_from(pose: &[f32], speed: &[f32], guess: f64, inwards: f64) -> Option<f64> {
        let around = Around {
            guess,
            reach: 30,
            inwards,
        };
        find_seen(pose, speed, &[], rule(), around)
    }

    /// The pass through 0.3 by `rule`, the pose's frames marked in `filled` unseen.
    fn find_seen(
        pose: &[f32],
        speed: &[f32],
        filled: &[u64],
        rule: PassRule,
        around: Around,
    ) -> Option<f64> {
        pass_through(
            &Profile {
                series: Series::new(pose, 1),
                filled,
            },
            &Profile {
                series: Series::new(speed, 1),
                filled: &[],
            },
            1,
            &[0.3],
            rule,
            around,
        )
    }

    #[test]
    fn of_two_passes_the_one_inside_the_furi_is_taken() {
        // Through the pose at frames 30.25 and 50.25, away from it in a ma between.
        let (pose, speed) = track(
            |i| 0.3 + 0.02 * (i - 30.25).abs().min((i - 50.25).abs()),
            100,
        );
        let start = find_from(&pose, &speed, 40.0, 1.0).unwrap();
        let end = find_from(&pose, &speed, 40.0, -1.0).unwrap();
        assert!((start - 50.25).abs() < 0.1, "{start}");
        assert!((end - 30.25).abs() < 0.1, "{end}");
    }

    /// The pose passed at frames 30.25 and 50.25, away from it in a ma between, and
    /// the frames `unseen` filled over missing markers.
    fn two_visits_one_half_seen(unseen: std::ops::Range<usize>, inwards: f64) -> Option<f64> {
        let (pose, speed) = track(
            |i| 0.3 + 0.02 * (i - 30.25).abs().min((i - 50.25).abs()),
            100,
        );
        let mut filled = vec![0u64; 100];
        for f in &mut filled[unseen] {
            *f = 1;
        }
        let around = Around {
            guess: 40.0,
            reach: 30,
            inwards,
        };
        find_seen(&pose, &speed, &filled, rule(), around)
    }

    #[test]
    fn a_visit_to_the_pose_nearer_the_inside_is_the_boundary_though_half_unseen() {
        // The later visit's inside is not seen, so it is no pass by itself; but she
        // left the pose for the last time there, not at the earlier pass (the end of
        // the furi before).
        let start = two_visits_one_half_seen(53..61, 1.0).expect("a start");
        assert!((start - 50.25).abs() < 1.0, "{start}");
        // And an end where she first arrives, though the inside before it is unseen.
        let end = two_visits_one_half_seen(20..28, -1.0).expect("an end");
        assert!((end - 30.25).abs() < 1.0, "{end}");
    }

    #[test]
    fn the_sides_are_read_between_frames() {
        // Arriving at 0.05 per frame from a plateau 0.138 away, leaving at 0.1 per
        // frame: 4.5 frames out, the outer side has risen by 0.088 and the inner by
        // 0.4, a pass by the balance (0.2); 5 frames out, where 4.5 rounds to, the
        // inner has risen by 0.45 and it is none.
        let (pose, speed) = track(
            |i| {
                0.3 + if i < 50.0 {
                    (0.05 * (50.0 - i)).min(0.138)
                } else {
                    0.1 * (i - 50.0)
                }
            },
            100,
        );
        let around = Around {
            guess: 50.0,
            reach: 10,
            inwards: 1.0,
        };
        let with_side =
            |side: f64| find_seen(&pose, &speed, &[], PassRule { side, ..rule() }, around);
        assert!(with_side(4.5).is_some_and(|at| (at - 50.0).abs() < 1.0));
        assert_eq!(with_side(5.0), None);
    }

    #[test]
    fn a_small_bump_where_she_lingers_moves_the_pass_little() {
        // Near the pose from frame 40 to 60 (nearest at 50), with a bump of 0.035 at
        // 43-46, between half the rise (0.025) and the rise: the stretch cut at the
        // bump would put the pass at 53.7, the middle of 46.5-61.
        let (pose, speed) = track(
            |i| {
                let near = if i < 40.0 {
                    0.01 + 0.02 * (40.0 - i)
                } else if i > 60.0 {
                    0.005 + 0.02 * (i - 60.0)
                } else {
                    0.0005 * (i - 50.0).abs()
                        + if (43.0..=46.0).contains(&i) {
                            0.035
                        } else {
                            0.0
                        }
                };
                0.3 + near
            },
            100,
        );
        let around = Around {
            guess: 50.0,
            reach: 10,
            inwards: 1.0,
        };
        let lingering = PassRule {
            side: 15.0,
            moving: 0.0,
            ..rule()
        };
        let at = find_seen(&pose, &speed, &[], lingering, around).unwrap();
        assert!((at - 50.0).abs() < 2.0, "{at}");
    }

    #[test]
    fn the_dip_below_a_level_is_its_area_and_moment() {
        // From 0 to 2 under a level of 1: a triangle over 0..0.5, 1 deep at 0.
        let (area, moment) = dip_below(1.0, 0.0, 2.0);
        assert!((area - 0.25).abs() < 1e-12 && (moment / area - 1.0 / 6.0).abs() < 1e-12);
        assert_eq!(dip_below(1.0, 1.0, 3.0), (0.0, 0.0));
        let (area, moment) = dip_below(1.0, 0.5, 0.5);
        assert!((area - 0.5).abs() < 1e-12 && (moment / area - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_pass_through_the_pose_is_found_between_frames() {
        // Through 0.3 at frame 40.25, moving 0.02 per frame.
        let (pose, speed) = track(|i| 0.3 + 0.02 * (i - 40.25), 100);
        let at = find(&pose, &speed, 50.0).unwrap();
        assert!((at - 40.25).abs() < 0.05, "{at}");
    }

    #[test]
    fn leaving_a_held_pose_is_not_a_pass() {
        // Held at 0.3 until frame 40, then away.
        let (pose, speed) = track(|i| 0.3 + 0.02 * (i - 40.0).max(0.0), 100);
        assert_eq!(find(&pose, &speed, 45.0), None);
    }

    #[test]
    fn a_step_towards_the_pose_before_moving_away_is_not_a_pass() {
        // Comes 0.1 closer over 10 frames, then leaves 10 times as fast.
        let (pose, speed) = track(
            |i| {
                if i < 40.0 {
                    0.3 + 0.01 * (40.0 - i).min(10.0)
                } else {
                    0.3 + 0.1 * (i - 40.0)
                }
            },
            100,
        );
        assert_eq!(find(&pose, &speed, 45.0), None);
    }

    /// Comes to the pose at 0.15 of the speed she leaves it with, at frame 40.
    fn slow_arrival_fast_departure() -> (Vec<f32>, Vec<f32>) {
        track(
            |i| {
                if i < 40.0 {
                    0.3 + 0.015 * (40.0 - i)
                } else {
                    0.3 + 0.1 * (i - 40.0)
                }
            },
            100,
        )
    }

    #[test]
    fn slowing_into_the_last_pose_and_going_on_fast_is_a_pass_at_an_end() {
        // Comes to the pose at 0.15 of the speed she leaves it with, at frame 40:
        // the end of a furi she slows into and the start of the next she goes on
        // into fast. At an end the outer side is the fast one: a pass. At a start
        // the same minimum is one that hardly rises outside: a step towards the
        // pose before moving away.
        let (pose, speed) = slow_arrival_fast_departure();
        let end = find_from(&pose, &speed, 45.0, -1.0).expect("a pass at the end");
        // Midway between where the distance crosses half the rise on either side,
        // so the slow side's farther crossing draws it about a frame early.
        assert!((end - 40.0).abs() < 1.5, "{end}");
        assert_eq!(find_from(&pose, &speed, 45.0, 1.0), None);
    }

    #[test]
    fn an_outside_clear_of_the_noise_is_a_pass_at_a_start_though_unbalanced() {
        // The slow arrival of the test above, read at a start: the smoothed distance
        // is least at frame 39, its outside rises by 0.075 in 5 frames, less than
        // the balance of its inside (0.2 of 0.385), but more than a `clear` of 0.06.
        let (pose, speed) = slow_arrival_fast_departure();
        let around = Around {
            guess: 45.0,
            reach: 30,
            inwards: 1.0,
        };
        let with_clear =
            |clear: f64| find_seen(&pose, &speed, &[], PassRule { clear, ..rule() }, around);
        let start = with_clear(0.06).expect("a pass at the start");
        assert!((start - 40.0).abs() < 1.5, "{start}");
        assert_eq!(with_clear(0.09), None);
    }

    #[test]
    fn a_side_not_seen_is_no_rise() {
        let (pose, speed) = track(|i| 0.3 + 0.02 * (i - 40.25), 100);
        let mut filled = vec![0u64; 100];
        for f in &mut filled[25..36] {
            *f = 1;
        }
        let around = Around {
            guess: 45.0,
            reach: 30,
            inwards: 1.0,
        };
        assert_eq!(find_seen(&pose, &speed, &filled, rule(), around), None);
    }

    #[test]
    fn a_pose_passed_far_from_the_target_is_not_a_pass() {
        let (pose, speed) = track(|i| 0.3 + 0.5 + 0.02 * (i - 40.0).abs(), 100);
        assert_eq!(find(&pose, &speed, 45.0), None);
    }
}
