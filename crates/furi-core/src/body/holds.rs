//! Holds (ma): the stretches inside a furi where the body stays still.
//!
//! The body's activity is the root mean square over its markers of their speed in the
//! room, in body heights per second, so that it is the same for a tall and a small
//! dancer, wherever they stand and whichever way they face; each speed is the
//! least-squares slope of the position over [`HoldParams::half_window`] either side,
//! which averages the marker noise down. The floor is the median activity of the
//! standing pose at the start of the recording (marker noise and sway), taken off
//! in quadrature: `E = sqrt(max(A^2 - floor^2, 0))`. A hold is a stretch where `E`
//! stays below `max(still, floor_factor * floor)` for at least `min_hold`. Its edges are then placed between frames where the movement
//! before it comes to rest and the movement after it leaves rest
//! ([`crate::body::onset`], fitted through the activity's own window), since a
//! threshold alone finds a hold late at its start and early at its end by however
//! long the speed takes to cross it.

use crate::body::body_frame::BodyMotion;
use crate::body::onset::{comes_to_rest_smoothed, leaves_rest_smoothed};
use crate::read::marker_set::Role;
use crate::units::{FrameSpan, Frames, Hz, Seconds};
use glam::Vec3;

/// What makes a hold. The defaults were chosen on the dev split of the generated
/// holds (`crate::synth::holds`), and measured on its test split (docs/method.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldParams {
    /// Activity above the floor below this is still, however quiet the standing
    /// pose was (body heights per second).
    pub still_bh_per_s: f64,
    /// ...and so is activity above the floor below this many times the floor (the
    /// noise of the activity grows with the floor).
    pub floor_factor: f64,
    /// The shortest stillness that counts as a hold.
    pub min_hold: Seconds,
    /// Speeds are slopes fitted over this much time either side.
    pub half_window: Seconds,
    /// A rise above the level shorter than this does not end a hold: noise, not a
    /// movement.
    pub min_rise: Seconds,
}

impl Default for HoldParams {
    fn default() -> Self {
        HoldParams {
            still_bh_per_s: 0.02,
            floor_factor: 1.5,
            min_hold: Seconds(0.2),
            half_window: Seconds(0.05),
            min_rise: Seconds(0.05),
        }
    }
}

/// One hold, seconds from the first frame of the stretch it was found in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold {
    pub start: Seconds,
    pub end: Seconds,
}

impl Hold {
    pub fn duration(&self) -> Seconds {
        self.end - self.start
    }
}

/// The body's activity (body heights per second) at every frame of `range`, from
/// those frames only. A frame where no marker's speed can be measured (no body frame
/// in the window) has activity NaN, which is never still.
pub fn activity(
    body: &BodyMotion,
    range: std::ops::Range<usize>,
    half_window: Seconds,
) -> Vec<f64> {
    let range = range.start.min(body.frame_count())..range.end.min(body.frame_count());
    let device = device_positions(body, range.clone());
    let height = f64::from(crate::body::features::body_height_mm(body).max(1.0));
    let k = ((half_window.0 * body.rate.0).round() as usize).max(1);
    let n = device.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(k), (i + k).min(n.saturating_sub(1)));
            rms_speed(&device[a..=b], body.rate) / height
        })
        .collect()
}

/// Every role's position in the room (device coordinates), NaN where unknown.
fn device_positions(body: &BodyMotion, range: std::ops::Range<usize>) -> Vec<[Vec3; Role::COUNT]> {
    body.transforms()
        .zip(body.posture.iter())
        .skip(range.start)
        .take(range.len())
        .map(|(t, posture)| match t {
            Some(t) => {
                let back = t.0.inverse();
                posture.map(|p| {
                    if p.0.is_finite() {
                        back.transform_point3(p.0)
                    } else {
                        Vec3::NAN
                    }
                })
            }
            None => [Vec3::NAN; Role::COUNT],
        })
        .collect()
}

/// The RMS over roles of the least-squares velocity at the window's centre (mm/s);
/// a role with a gap in the window is left out.
fn rms_speed(window: &[[Vec3; Role::COUNT]], rate: Hz) -> f64 {
    let centre = (window.len() as f64 - 1.0) / 2.0;
    let norm: f64 = (0..window.len()).map(|f| (f as f64 - centre).powi(2)).sum();
    if norm <= 0.0 {
        return f64::NAN;
    }
    // Every role's weighted sum, each summed over the frames in order. A sum of
    // finite f32 values times weights this small is finite in f64, and a NaN or an
    // infinity in the window leaves it NaN or infinite: so a role whose sum is not
    // finite had a gap in the window.
    // The coordinates of every role side by side, so that the sums run in vector
    // lanes, each still in frame order.
    let mut sums = [0.0f64; 3 * Role::COUNT];
    for (f, roles) in window.iter().enumerate() {
        let w = f as f64 - centre;
        let coordinates: &[f32] = bytemuck::cast_slice(roles.as_slice());
        for (sum, &x) in sums.iter_mut().zip(coordinates) {
            *sum += f64::from(x) * w;
        }
    }
    let mut sum = 0.0;
    let mut roles = 0usize;
    for weighted in sums.chunks_exact(3).map(glam::DVec3::from_slice) {
        if !weighted.is_finite() {
            continue;
        }
        let slope = weighted * (rate.0 / norm);
        sum += slope.length_squared();
        roles += 1;
    }
    if roles == 0 {
        f64::NAN
    } else {
        (sum / roles as f64).sqrt()
    }
}

/// The activity of a still body: the median over the standing pose's frames.
pub fn floor(activity: &[f64]) -> f64 {
    let mut v: Vec<f64> = activity.iter().copied().filter(|a| a.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The holds in `activity` (at `rate`, `floor` the still body's activity), inside the
/// stretch only: a stillness that reaches its first or last frame is the rest before
/// or after a furi, not a hold inside it.
pub fn find(activity: &[f64], rate: Hz, floor: f64, params: &HoldParams) -> Vec<Hold> {
    if !rate.is_usable() || activity.len() < 3 {
        return Vec::new();
    }
    let floor = if floor.is_finite() {
        floor.max(0.0)
    } else {
        0.0
    };
    let level = params.still_bh_per_s.max(params.floor_factor * floor);
    let activity = &excess(activity, floor);
    let n = activity.len();
    let min_rise = ((params.min_rise.0 * rate.0).round() as usize).max(1);
    let half = ((params.half_window.0 * rate.0).round() as usize).max(1);
    still_runs(activity, level, min_rise)
        .into_iter()
        .filter(|&(a, b)| a > 0 && b < n)
        .filter_map(|(a, b)| {
            // The search starts from the hold's far end: the edge extrapolated from
            // the movement's crossings lies inside the still run, before the first
            // frame below the level.
            let start = comes_to_rest_smoothed(activity, (0, b), level, half).unwrap_or(a as f64);
            let end = leaves_rest_smoothed(activity, (a, n), level, half).unwrap_or(b as f64);
            let (start, end) = (start.max(0.0), end.min((n - 1) as f64));
            let hold = Hold {
                start: Seconds(start / rate.0),
                end: Seconds(end / rate.0),
            };
            (hold.duration().0 >= params.min_hold.0).then_some(hold)
        })
        .collect()
}

/// The holds inside the frames `range` of a recording, seconds from the range's
/// first frame; the floor is the activity of its first `standing` frames.
pub fn in_range(
    body: &BodyMotion,
    range: std::ops::Range<usize>,
    standing: Frames,
    params: &HoldParams,
) -> Vec<Hold> {
    let still = floor(&activity(body, 0..standing.0.max(2), params.half_window));
    find(
        &activity(body, range, params.half_window),
        body.rate,
        still,
        params,
    )
}

/// The activity above the floor: noise and sway add to the movement's speed in
/// quadrature, so they are taken off the same way, which leaves a still body near
/// zero and a movement's rise out of rest close to the power law the onset rule
/// extrapolates.
fn excess(activity: &[f64], floor: f64) -> Vec<f64> {
    activity
        .iter()
        .map(|&a| (a * a - floor * floor).max(0.0).sqrt())
        .collect()
}

/// Runs `[first, one past the last]` where the activity is below `level`.
fn still_runs(activity: &[f64], level: f64, min_rise: usize) -> Vec<(usize, usize)> {
    let runs = FrameSpan::runs_where(activity.iter().map(|&a| a < level))
        .into_iter()
        .map(|run| (run.start.0, run.end.0));
    let mut merged: Vec<(usize, usize)> = Vec::with_capacity(runs.len());
    for run in runs {
        match merged.last_mut() {
            Some(last) if run.0 - last.1 < min_rise => last.1 = run.1,
            _ => merged.push(run),
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Activity that ramps down into a hold and up out of it, linear in time.
    fn ramp_hold(rate: Hz, hold: (f64, f64), slope: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 / rate.0;
                let away = if t < hold.0 {
                    hold.0 - t
                } else if t > hold.1 {
                    t - hold.1
                } else {
                    0.0
                };
                (slope * away).min(0.3) + 0.001
            })
            .collect()
    }

    #[test]
    fn a_hold_between_two_movements_is_found_between_frames() {
        let rate = Hz(60.0);
        let activity = ramp_hold(rate, (1.013, 1.62), 1.0, 180);
        let holds = find(&activity, rate, 0.001, &HoldParams::default());
        assert_eq!(holds.len(), 1, "{holds:?}");
        assert!((holds[0].start.0 - 1.013).abs() < 0.01, "{holds:?}");
        assert!((holds[0].end.0 - 1.62).abs() < 0.01, "{holds:?}");
    }

    #[test]
    fn stillness_at_the_edges_and_short_pauses_are_not_holds() {
        let rate = Hz(60.0);
        let params = HoldParams::default();
        // Still from the first frame: the rest before the furi.
        let mut activity = vec![0.001; 30];
        activity.extend(vec![0.2; 60]);
        assert!(find(&activity, rate, 0.001, &params).is_empty());
        // A pause shorter than the shortest hold.
        let short = ramp_hold(rate, (1.0, 1.1), 1.0, 180);
        assert!(find(&short, rate, 0.001, &params).is_empty());
    }

    #[test]
    fn bad_input_gives_no_holds() {
        let params = HoldParams::default();
        assert!(find(&[], Hz(60.0), 0.0, &params).is_empty());
        assert!(find(&[f64::NAN; 100], Hz(60.0), f64::NAN, &params).is_empty());
        assert!(find(&[0.0; 100], Hz(0.0), 0.0, &params).is_empty());
        assert_eq!(floor(&[f64::NAN]), 0.0);
    }
}
