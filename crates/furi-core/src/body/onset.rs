//! Where a movement leaves a still pose, between frames.
//!
//! A threshold on the speed finds a movement late by however long the speed takes to
//! reach it, which depends on how gently the movement starts; a threshold on a
//! windowed activity finds it early by the window. But the way out of rest follows a
//! power of the time since it began, v = c (t - t0)^q (q = 1 where the movement sets
//! off with a push, 2 where it eases out of rest as minimum jerk does), whatever c
//! and q are. The speed rises through three levels L, 2L and 4L at t1, t2, t3, one
//! factor 2^(1/q) apart, and the geometric series of their gaps (Aitken's
//! extrapolation) gives t0 = t1 - (t2 - t1)^2 / (t3 - 2 t2 + t1) without knowing q.
//! Where the gaps do not shrink as a power law would (noise, a movement that stops
//! and goes again), a straight line through t1 and t2 (q = 1) is taken instead.
//!
//! A speed measured as a slope over a window is no power law near t0: it rises up to
//! half a window before the movement does, and the extrapolation of its crossings
//! comes out early. `leaves_rest_smoothed` starts from that extrapolation and takes
//! the t0 whose power law, put through the same window, fits the speed best.
//! Written here: a three-parameter fit whose model is the measurement itself, a few
//! hundred evaluations in a bounded range, is no job for an optimisation crate.

/// A speed that must hold a level this many frames to have reached it.
const SUSTAIN_FRAMES: usize = 3;

/// The first time (fractional index) in `from..to` at which `speed` rises through
/// `level` and stays above it for [`SUSTAIN_FRAMES`].
fn rise_through(speed: &[f64], from: usize, to: usize, level: f64) -> Option<f64> {
    let to = to.min(speed.len());
    (from.max(1)..to).find_map(|i| {
        let held = speed[i..(i + SUSTAIN_FRAMES).min(speed.len())]
            .iter()
            .all(|&v| v >= level);
        if speed[i - 1] < level && held {
            let (a, b) = (speed[i - 1], speed[i]);
            let t = if b > a { (level - a) / (b - a) } else { 1.0 };
            Some(i as f64 - 1.0 + t.clamp(0.0, 1.0))
        } else {
            None
        }
    })
}

/// Where the movement in `speed` (above its noise floor) that begins after `from`
/// and before `to` left rest, in fractional indices; `level` is the lowest of the
/// three levels (above the noise). None if the speed does not rise through them.
pub(crate) fn leaves_rest(speed: &[f64], from: usize, to: usize, level: f64) -> Option<f64> {
    if level <= 0.0 {
        return None;
    }
    let t1 = rise_through(speed, from, to, level)?;
    let after = t1.floor() as usize;
    let t2 = rise_through(speed, after, to, 2.0 * level)?;
    let t3 = rise_through(speed, t2.floor() as usize, to, 4.0 * level);
    let linear = (2.0 * t1 - t2).max(from as f64);
    let Some(t3) = t3 else {
        return Some(linear);
    };
    let (g1, g2) = (t2 - t1, t3 - t2);
    let shrinking = g2 - g1;
    if g1 <= 0.0 || shrinking <= f64::EPSILON {
        return Some(linear);
    }
    let t0 = t1 - g1 * g1 / shrinking;
    // The gaps grow by 2^(1/q), so t0 lies 1/(2^(1/q) - 1) gaps before t1: one for
    // q = 1, 2.4 for q = 2. Further out than 3 (q > 2.4) the gaps barely differ and
    // the noise in them decides, so the line is safer.
    if t0 < t1 - 3.0 * g1 || t0 < from as f64 {
        return Some(linear);
    }
    Some(t0)
}

/// Powers of the way out of rest tried by [`leaves_rest_smoothed`]: a push, minimum
/// jerk's easing, and between.
const POWERS: [Power; 3] = [Power::One, Power::OneAndAHalf, Power::Two];
/// Its starts are tried a frame apart, this many windows either side of the
/// extrapolated one,
const FIT_REACH_WINDOWS: f64 = 1.0;
/// then this many frames apart within a frame of the best.
const FIT_STEP_FRAMES: f64 = 0.1;

/// As [`leaves_rest`], for a speed that is a least-squares slope over `half` frames
/// either side. Such a speed rises before the movement does, by up to the window
/// (the window takes in movement while its middle is still at rest), so the levels
/// are crossed early and their extrapolation puts the start early. Here the start
/// is the one whose power law, put through the same slope over the same window,
/// fits the speed best from rest to where it has risen through all three levels:
/// what was measured is compared with what the measurement makes of the model.
pub(crate) fn leaves_rest_smoothed(
    speed: &[f64],
    (from, to): (usize, usize),
    level: f64,
    half: usize,
) -> Option<f64> {
    let first = leaves_rest(speed, from, to, level)?;
    let risen = rise_through(speed, first.floor() as usize, to, 4.0 * level)
        .or_else(|| rise_through(speed, first.floor() as usize, to, 2.0 * level))?;
    let reach = FIT_REACH_WINDOWS * half as f64;
    // From a window before the earliest start tried, so that the fit sees the rest
    // the movement leaves as well as its rise.
    let lo = (first - reach - half as f64).floor().max(from as f64) as usize;
    let hi = (risen.ceil() as usize).min(speed.len().saturating_sub(1));
    if hi <= lo + 2 {
        return Some(first);
    }
    let mut fit = PowerFit::new(&speed[lo..=hi], lo, half);
    let earliest = (first - reach).max(from as f64);
    let whole_frames = (first + reach - earliest).floor().max(0.0) as usize;
    POWERS
        .into_iter()
        .filter_map(|q| {
            let mut best = |t0s: &mut dyn Iterator<Item = f64>| {
                t0s.map(|t0| (fit.misfit(t0, q), t0))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
            };
            let (_, coarse) = best(&mut (0..=whole_frames).map(|s| earliest + s as f64))?;
            let steps = (1.0 / FIT_STEP_FRAMES).round() as i32;
            best(
                &mut (-steps..=steps)
                    .map(|s| coarse + f64::from(s) * FIT_STEP_FRAMES)
                    .filter(|&t0| t0 >= earliest),
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, t0)| t0)
}

/// A power of the time since the movement began.
#[derive(Clone, Copy)]
enum Power {
    One,
    OneAndAHalf,
    Two,
}

impl Power {
    /// The position (t - t0)^(q + 1) of a speed (t - t0)^q, up to its scale, by
    /// products (this runs for every frame of every start tried).
    fn position(self, u: f64) -> f64 {
        if u <= 0.0 {
            return 0.0;
        }
        match self {
            Power::One => u * u,
            Power::OneAndAHalf => u * u * u.sqrt(),
            Power::Two => u * u * u,
        }
    }
}

/// The speed observed from frame `lo`, and what a power law's start is judged by:
/// its position put through the least-squares slope over `half` frames either side,
/// by running sums (so each frame costs the same whatever the window).
struct PowerFit<'a> {
    observed: &'a [f64],
    lo: usize,
    half: usize,
    /// Running sums of the position and of the position times its frame.
    sums: Vec<(f64, f64)>,
}

impl<'a> PowerFit<'a> {
    fn new(observed: &'a [f64], lo: usize, half: usize) -> PowerFit<'a> {
        PowerFit {
            observed,
            lo,
            half,
            sums: Vec::with_capacity(observed.len() + 2 * half + 1),
        }
    }

    /// The residual sum of squares of the observed speed against the model from
    /// `t0` at its best scale.
    fn misfit(&mut self, t0: f64, q: Power) -> f64 {
        let (h, n) = (self.half, self.observed.len());
        // Frame j of the sums is frame lo - h + j of the speed.
        let first = self.lo as f64 - h as f64;
        self.sums.clear();
        self.sums.push((0.0, 0.0));
        let (mut s0, mut s1) = (0.0, 0.0);
        for j in 0..n + 2 * h {
            let x = q.position(first + j as f64 - t0);
            s0 += x;
            s1 += j as f64 * x;
            self.sums.push((s0, s1));
        }
        let (mut mm, mut my, mut yy) = (0.0, 0.0, 0.0);
        for (i, &y) in self.observed.iter().enumerate() {
            // The window of frame i is j = i .. i + 2h, its middle c = i + h: the
            // slope's numerator is the sum of (j - c) x_j.
            let (a, b) = (self.sums[i], self.sums[i + 2 * h + 1]);
            let c = (i + h) as f64;
            let m = (b.1 - a.1) - c * (b.0 - a.0);
            mm += m * m;
            my += m * y;
            yy += y * y;
        }
        if mm <= 0.0 {
            yy
        } else {
            (yy - my * my / mm).max(0.0)
        }
    }
}

/// Where the movement that ends after `from` and before `to` comes to rest: the
/// same as [`leaves_rest_smoothed`] on the speed played backwards.
pub(crate) fn comes_to_rest_smoothed(
    speed: &[f64],
    (from, to): (usize, usize),
    level: f64,
    half: usize,
) -> Option<f64> {
    let n = speed.len();
    if n == 0 || to <= from {
        return None;
    }
    let reversed: Vec<f64> = speed.iter().rev().copied().collect();
    let (rfrom, rto) = (n - to.min(n), n - from);
    leaves_rest_smoothed(&reversed, (rfrom, rto), level, half).map(|t| (n - 1) as f64 - t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Speed zero until `t0`, then c (t - t0)^q, sampled at whole frames.
    fn power(t0: f64, q: f64, c: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| c * (i as f64 - t0).max(0.0).powf(q))
            .collect()
    }

    #[test]
    fn the_start_of_any_power_law_is_found_between_frames() {
        for q in [1.0, 1.5, 2.0] {
            // Reaches the lowest level 8 frames after it set off, whatever q.
            let speed = power(40.3, q, 0.02 / 8f64.powf(q), 200);
            let level = 0.02;
            let t0 = leaves_rest(&speed, 0, 200, level).unwrap();
            assert!((t0 - 40.3).abs() < 0.4, "q {q}: {t0}");
        }
    }

    /// The least-squares slope over `half` frames either side (as the body's speeds
    /// are measured) of a position whose speed is zero until `t0`, then
    /// (t - t0)^q.
    fn smoothed_power(t0: f64, q: f64, half: usize, n: usize) -> Vec<f64> {
        let position = |t: f64| (t - t0).max(0.0).powf(q + 1.0) / (q + 1.0);
        let h = half as i64;
        let norm: f64 = (-h..=h).map(|w| (w * w) as f64).sum();
        (0..n as i64)
            .map(|i| {
                if i < h || i + h >= n as i64 {
                    return 0.0;
                }
                (-h..=h)
                    .map(|w| w as f64 * position((i + w) as f64))
                    .sum::<f64>()
                    / norm
            })
            .collect()
    }

    #[test]
    fn a_start_measured_through_the_speed_window_is_not_found_early() {
        let half = 10;
        for q in [1.0, 1.5, 2.0] {
            let speed = smoothed_power(60.4, q, half, 200);
            // The lowest level is the speed three frames after the start, well
            // within the window: the window's own rise decides where the levels
            // are crossed.
            let level = 3f64.powf(q);
            let plain = leaves_rest(&speed, 0, 200, level).unwrap();
            let fitted = leaves_rest_smoothed(&speed, (0, 200), level, half).unwrap();
            assert!(plain < 60.4 - 1.0, "q {q}: the plain extrapolation {plain}");
            assert!((fitted - 60.4).abs() < 0.2, "q {q}: {fitted}");
            let mut backwards = speed.clone();
            backwards.reverse();
            let end = comes_to_rest_smoothed(&backwards, (0, 200), level, half).unwrap();
            assert!((end - (199.0 - 60.4)).abs() < 0.2, "q {q}: end {end}");
        }
    }

    #[test]
    fn a_speed_that_never_rises_has_no_start() {
        assert_eq!(leaves_rest(&[0.0; 50], 0, 50, 0.1), None);
    }
}
