//! Which axis of a file's coordinates points up.
//!
//! Two rules, both on file coordinates (millimetres):
//! - [`detect_up`], with a marker set: the axis (X, Y or Z, with its sign) along
//!   which the head is farthest above the feet during the standing pose. Head = mean
//!   of the head roles (2, 3, 4), feet = mean of the foot roles (26, 27), both per
//!   frame; the head-minus-feet vector is averaged over the standing frames where both
//!   are seen (over the whole take if none are). Its largest component names the axis
//!   and that component's sign the direction.
//! - [`detect_up_label_free`], when no marker set fits (for `furi info`): the signed
//!   axis along which the lowest markers stand at the origin (the floor), else the
//!   axis of the largest body extent (see there).

use crate::error::AnalysisError;
use crate::read::marker_set::{ResolvedMarkerSet, Role, RoleTrajectories};
use crate::recording::{Axis, Recording, UpAxis};
use crate::units::{Frame, FrameSpan};
use glam::Vec3;
use std::fmt;

/// A head less than this far from the feet is not a standing person (or the file's
/// units are wrong).
const MIN_HEAD_ABOVE_FEET_MM: f32 = 300.0;

/// The feet-to-head line must be within about 30 degrees (cos 0.85) of one axis to
/// name it: a standing person is upright to a few degrees.
const MIN_ALIGNMENT: f32 = 0.85;

/// How an up axis was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpRule {
    /// Head above the feet, from the standing pose (`true`) or, because the standing
    /// pose had no frame with both, from the whole take (`false`).
    HeadAboveFeet { standing: bool },
    /// The label-free rule: the lowest markers along this axis stand at the origin
    /// (the floor), and of such axes the markers spread farthest along this one.
    FloorAtOrigin,
    /// The label-free rule without a floor: the axis of the largest marker spread,
    /// its direction from the side of the origin the body's middle lies on
    /// (`offset: true`) or from the side most markers lie on (`false`).
    MarkerSpread { offset: bool },
}

/// A detected up axis and what it rests on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpEstimate {
    pub up: UpAxis,
    pub rule: UpRule,
    /// Head above feet (head rule) or median body extent (label-free rule) along
    /// `up`, millimetres.
    pub height_mm: f32,
    /// How closely the measured direction lies along `up`: the cosine of the angle
    /// between them (head rule), or the body extent along `up` over the next largest
    /// axis extent (label-free rule, above 1).
    pub alignment: f32,
    /// Frames the estimate used.
    pub frames: usize,
}

impl UpEstimate {
    /// One line for `furi info` and reports.
    pub fn describe(&self) -> String {
        match self.rule {
            UpRule::HeadAboveFeet { standing } => format!(
                "{} (head {:.0} mm above the feet, {:.0} deg off the axis, {} {} frames)",
                self.up,
                self.height_mm,
                self.alignment.clamp(-1.0, 1.0).acos().to_degrees(),
                if standing {
                    "standing pose,"
                } else {
                    "whole take,"
                },
                self.frames
            ),
            UpRule::FloorAtOrigin => format!(
                "{} (the lowest markers at the origin, a floor; marker spread {:.0} mm, {:.1}x the next axis; no marker set)",
                self.up, self.height_mm, self.alignment,
            ),
            UpRule::MarkerSpread { offset } => format!(
                "{} (no floor at the origin; largest marker spread, {:.0} mm, {:.1}x the next axis; direction from {}; no marker set)",
                self.up,
                self.height_mm,
                self.alignment,
                if offset {
                    "the side of the origin the body lies on"
                } else {
                    "the side most markers lie on"
                }
            ),
        }
    }
}

impl fmt::Display for UpEstimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}

/// The up axis of a recording in file coordinates, from its marker set's head and
/// foot roles during `standing` (clamped to the recording).
pub fn detect_up(
    recording: &Recording,
    set: &ResolvedMarkerSet,
    standing: FrameSpan,
) -> Result<UpEstimate, AnalysisError> {
    // The standing pose usually tells: the whole recording is extracted only if not.
    let standing_roles = set.extract_frames(recording, standing.start.0..standing.end.0);
    if mean_head_rise(&standing_roles.points).is_some() {
        let whole = FrameSpan::new(Frame(0), Frame(standing_roles.frame_count()));
        return detect_up_from_roles(&standing_roles, whole);
    }
    detect_up_from_roles(&set.extract(recording), standing)
}

/// As [`detect_up`], from role trajectories already extracted in file coordinates.
pub(crate) fn detect_up_from_roles(
    roles: &RoleTrajectories,
    standing: FrameSpan,
) -> Result<UpEstimate, AnalysisError> {
    let end = standing.end.0.min(roles.frame_count());
    let start = standing.start.0.min(end);
    let (rise, frames, from_standing) = match mean_head_rise(&roles.points[start..end]) {
        Some((rise, n)) => (rise, n, true),
        None => match mean_head_rise(&roles.points) {
            Some((rise, n)) => (rise, n, false),
            None => {
                return Err(AnalysisError::Invalid(
                    "cannot find the vertical axis: no frame shows both the head and the feet (give --up)".into(),
                ));
            }
        },
    };
    let (up, along) = dominant_axis(rise);
    let length = rise.length();
    if along < MIN_HEAD_ABOVE_FEET_MM {
        return Err(AnalysisError::Invalid(format!(
            "cannot find the vertical axis: the head is only {along:.0} mm from the feet along any axis (give --up)"
        )));
    }
    let alignment = along / length;
    if alignment < MIN_ALIGNMENT {
        return Err(AnalysisError::Invalid(format!(
            "cannot find the vertical axis: the feet-to-head line is {:.0} deg away from every axis (give --up)",
            alignment.acos().to_degrees()
        )));
    }
    Ok(UpEstimate {
        up,
        rule: UpRule::HeadAboveFeet {
            standing: from_standing,
        },
        height_mm: along,
        alignment,
        frames,
    })
}

/// The mean head-minus-feet vector over the frames where both are seen, and their count.
fn mean_head_rise(frames: &[[Vec3; Role::COUNT]]) -> Option<(Vec3, usize)> {
    let mut sum = Vec3::ZERO;
    let mut n = 0usize;
    for roles in frames {
        let (Some(head), Some(feet)) = (
            mean_of(roles, &[Role::HeadLeft, Role::HeadRight, Role::HeadTop]),
            mean_of(roles, &[Role::LFoot, Role::RFoot]),
        ) else {
            continue;
        };
        sum += head - feet;
        n += 1;
    }
    (n > 0).then(|| (sum / n as f32, n))
}

/// The mean of the roles seen in this frame, None if none is.
fn mean_of(roles: &[Vec3; Role::COUNT], which: &[Role]) -> Option<Vec3> {
    let seen: Vec<Vec3> = which
        .iter()
        .map(|r| roles[r.index()])
        .filter(|p| p.is_finite())
        .collect();
    (!seen.is_empty()).then(|| seen.iter().sum::<Vec3>() / seen.len() as f32)
}

/// The signed axis of the vector's largest component, and that component's size.
fn dominant_axis(v: Vec3) -> (UpAxis, f32) {
    let candidates = [(Axis::X, v.x), (Axis::Y, v.y), (Axis::Z, v.z)];
    let (axis, value) = candidates.into_iter().fold((Axis::X, v.x), |best, c| {
        if c.1.abs() > best.1.abs() { c } else { best }
    });
    (
        UpAxis {
            axis,
            positive: value >= 0.0,
        },
        value.abs(),
    )
}

/// Per-frame marker statistics along one axis, over the frames with enough markers.
struct AxisSpread {
    /// Median over frames of (highest - lowest marker).
    extent: f32,
    /// Median over frames of the midpoint of lowest and highest marker.
    middle: f32,
    /// Median over frames of (median marker - midpoint).
    skew: f32,
    /// How low the lowest marker of a frame goes: the 2nd percentile over frames of
    /// the per-frame minimum (a few frames with a ghost marker do not count).
    low: f32,
    /// How high the highest marker goes: the 98th percentile of the per-frame maxima.
    high: f32,
}

/// Fewest markers a frame must show to count in the label-free rule.
const MIN_MARKERS_PER_FRAME: usize = 3;

/// Share of frames whose lowest (highest) marker may pass beyond `AxisSpread::low`
/// (`high`): ghost markers and reflections, not the body.
const OUTLIER_FRAME_SHARE: f32 = 0.02;

/// The lowest markers stand on the floor when they come within this share of the
/// body extent above the origin: feet (or, seated, hands on a table at the origin's
/// level) reach it; horizontally the origin is anywhere.
const FLOOR_ABOVE_SHARE: f32 = 0.15;

/// ... and go no lower than this below it (marker radius, calibration error): a body
/// does not pass through the floor.
const FLOOR_BELOW_SHARE: f32 = 0.03;
const FLOOR_BELOW_MIN_MM: f32 = 30.0;

/// Without a floor: a midpoint this far from the origin, as a share of the body
/// extent, puts the origin clearly nearer one end of the body.
const OFFSET_SHARE: f32 = 0.25;

/// Whether markers whose lowest level along an axis is `low` stand on a floor at the
/// origin, for a body `extent` tall along it.
fn stands_on_floor(low: f32, extent: f32) -> bool {
    let below = (FLOOR_BELOW_SHARE * extent).max(FLOOR_BELOW_MIN_MM);
    low >= -below && low <= FLOOR_ABOVE_SHARE * extent
}

/// The up axis of a recording without knowing what its markers are.
///
/// First the floor: capture systems put the origin on the floor, so along the up
/// axis the lowest markers of the take sit at the origin's level and none goes
/// well below it, while along a horizontal axis the origin is wherever the lab put
/// it. Of the signed axes that pass (see [`stands_on_floor`]), the one along which the
/// markers of a frame spread farthest is up. This holds for a seated subject
/// reaching towards an object (Vicon upper-body trials), where the widest spread is
/// horizontal and the largest-spread rule alone picks a wrong axis.
///
/// Without a floor: the axis of the largest spread (a person standing or dancing is
/// taller than wide or deep most of the time); up is the side of the origin the
/// body's middle lies on if it lies well away from it (by more than a quarter of the
/// extent), else the side the median marker lies on (trunk, arms and head against
/// the feet). The result is a guess and says which rule made it.
pub fn detect_up_label_free(recording: &Recording) -> Result<UpEstimate, AnalysisError> {
    let spreads = [Axis::X, Axis::Y, Axis::Z].map(|axis| (axis, axis_spread(recording, axis)));
    let usable: Vec<(Axis, AxisSpread, usize)> = spreads
        .into_iter()
        .filter_map(|(axis, s)| s.map(|(spread, n)| (axis, spread, n)))
        .collect();
    if usable.len() < 3 {
        return Err(AnalysisError::Invalid(format!(
            "cannot guess the vertical axis: no frame shows {MIN_MARKERS_PER_FRAME} markers (give --up)"
        )));
    }
    let widest = usable
        .iter()
        .map(|u| u.1.extent)
        .fold(f32::NEG_INFINITY, f32::max);
    if !widest.is_finite() || widest <= 0.0 {
        return Err(AnalysisError::Invalid(
            "cannot guess the vertical axis: the markers do not move apart".into(),
        ));
    }
    // (index into `usable`, up is its positive side, rule)
    let on_floor = usable
        .iter()
        .enumerate()
        .flat_map(|(i, (_, s, _))| {
            [(true, s.low), (false, -s.high)]
                .into_iter()
                .filter(|(_, low)| stands_on_floor(*low, s.extent))
                .map(move |(positive, _)| (i, positive))
        })
        .max_by(|a, b| usable[a.0].1.extent.total_cmp(&usable[b.0].1.extent));
    let (chosen, positive, rule) = match on_floor {
        Some((i, positive)) => (i, positive, UpRule::FloorAtOrigin),
        None => {
            let i = (0..usable.len())
                .max_by(|&a, &b| usable[a].1.extent.total_cmp(&usable[b].1.extent))
                .unwrap_or(0);
            let s = &usable[i].1;
            let offset = s.middle.abs() > OFFSET_SHARE * s.extent;
            let positive = if offset {
                s.middle > 0.0
            } else {
                s.skew >= 0.0
            };
            (i, positive, UpRule::MarkerSpread { offset })
        }
    };
    let (axis, spread, frames) = &usable[chosen];
    let axis = *axis;
    let next = usable
        .iter()
        .filter(|u| u.0 != axis)
        .map(|u| u.1.extent)
        .fold(0.0f32, f32::max);
    Ok(UpEstimate {
        up: UpAxis { axis, positive },
        rule,
        height_mm: spread.extent,
        alignment: if next > 0.0 {
            spread.extent / next
        } else {
            f32::INFINITY
        },
        frames: *frames,
    })
}

fn coordinate(p: Vec3, axis: Axis) -> f32 {
    match axis {
        Axis::X => p.x,
        Axis::Y => p.y,
        Axis::Z => p.z,
    }
}

/// The median of a slice (sorted in place); None when empty.
fn median(values: &mut [f32]) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f32::total_cmp);
    let mid = values.len() / 2;
    Some(if values.len().is_multiple_of(2) {
        0.5 * (values[mid - 1] + values[mid])
    } else {
        values[mid]
    })
}

/// The value a share `q` (0..1) of the slice lies below (sorted in place, nearest
/// rank); None when empty.
fn quantile(values: &mut [f32], q: f32) -> Option<f32> {
    values.sort_by(f32::total_cmp);
    let last = values.len().checked_sub(1)?;
    let rank = (q.clamp(0.0, 1.0) * last as f32).round() as usize;
    values.get(rank.min(last)).copied()
}

fn axis_spread(recording: &Recording, axis: Axis) -> Option<(AxisSpread, usize)> {
    let mut extents = Vec::new();
    let mut middles = Vec::new();
    let mut skews = Vec::new();
    let mut lows = Vec::new();
    let mut highs = Vec::new();
    let mut heights = Vec::with_capacity(recording.marker_count());
    for f in 0..recording.frame_count() {
        heights.clear();
        heights.extend(
            recording
                .frame_points(crate::units::Frame(f))
                .iter()
                .filter(|p| p.is_finite())
                .map(|p| coordinate(*p, axis)),
        );
        if heights.len() < MIN_MARKERS_PER_FRAME {
            continue;
        }
        let Some(med) = median(&mut heights) else {
            continue;
        };
        // `median` sorted the heights.
        let (low, high) = (heights[0], heights[heights.len() - 1]);
        let middle = 0.5 * (low + high);
        extents.push(high - low);
        middles.push(middle);
        skews.push(med - middle);
        lows.push(low);
        highs.push(high);
    }
    let frames = extents.len();
    Some((
        AxisSpread {
            extent: median(&mut extents)?,
            middle: median(&mut middles)?,
            skew: median(&mut skews)?,
            low: quantile(&mut lows, OUTLIER_FRAME_SHARE)?,
            high: quantile(&mut highs, 1.0 - OUTLIER_FRAME_SHARE)?,
        },
        frames,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read::marker_set::{MarkerSet, MarkerSource};
    use crate::recording::{Format, SourceMeta};
    use crate::units::{Frame, Hz};
    use glam::Mat3;

    /// A small standing body in the method's frame (y up, floor at y = 0, facing +z):
    /// label, position.
    fn body_y_up() -> Vec<(&'static str, Vec3)> {
        vec![
            ("head_l", Vec3::new(70.0, 1650.0, -60.0)),
            ("head_r", Vec3::new(-70.0, 1650.0, -60.0)),
            ("head_t", Vec3::new(0.0, 1640.0, 20.0)),
            ("chest", Vec3::new(0.0, 1420.0, 0.0)),
            ("l_sho", Vec3::new(190.0, 1420.0, 0.0)),
            ("r_sho", Vec3::new(-190.0, 1420.0, 0.0)),
            ("l_elb", Vec3::new(230.0, 1130.0, -20.0)),
            ("r_elb", Vec3::new(-230.0, 1130.0, -20.0)),
            ("l_hand", Vec3::new(240.0, 860.0, 10.0)),
            ("r_hand", Vec3::new(-240.0, 860.0, 10.0)),
            ("strn", Vec3::new(0.0, 1230.0, 100.0)),
            ("back", Vec3::new(0.0, 1030.0, -110.0)),
            ("w_l", Vec3::new(120.0, 1000.0, 90.0)),
            ("w_r", Vec3::new(-120.0, 1000.0, 90.0)),
            ("l_knee", Vec3::new(140.0, 520.0, 0.0)),
            ("r_knee", Vec3::new(-140.0, 520.0, 0.0)),
            ("l_foot", Vec3::new(130.0, 80.0, -20.0)),
            ("r_foot", Vec3::new(-130.0, 80.0, -20.0)),
            ("l_toe", Vec3::new(120.0, 30.0, 130.0)),
            ("r_toe", Vec3::new(-120.0, 30.0, 130.0)),
        ]
    }

    fn set() -> MarkerSet {
        let roles = [
            (Role::HeadLeft, "head_l"),
            (Role::HeadRight, "head_r"),
            (Role::HeadTop, "head_t"),
            (Role::Chest, "chest"),
            (Role::LShoulder, "l_sho"),
            (Role::RShoulder, "r_sho"),
            (Role::LElbow, "l_elb"),
            (Role::RElbow, "r_elb"),
            (Role::LHand, "l_hand"),
            (Role::RHand, "r_hand"),
            (Role::ShoulderRef, "strn"),
            (Role::WaistBack, "back"),
            (Role::WaistLeft, "w_l"),
            (Role::WaistRight, "w_r"),
            (Role::LKnee, "l_knee"),
            (Role::RKnee, "r_knee"),
            (Role::LFoot, "l_foot"),
            (Role::RFoot, "r_foot"),
        ];
        MarkerSet::new(
            "test",
            roles.map(|(r, l)| (r, MarkerSource::Label(l.into()))),
        )
    }

    /// The rotation from the method's frame (y up) into a file whose `up` points up:
    /// the inverse of `UpAxis::to_y_up`.
    fn into_file(up: UpAxis) -> Mat3 {
        up.to_y_up().transpose()
    }

    /// `frames` frames of the body, swaying a little, rotated into `up` and moved by
    /// `offset` in file coordinates.
    fn recording(up: UpAxis, frames: usize, offset: Vec3) -> Recording {
        recording_of(&body_y_up(), up, frames, offset)
    }

    /// A seated subject's upper body (pelvis on a stool 180 mm above the origin's
    /// level, hands on a table at 60-100 mm) reaching towards a box that stands on a
    /// shelf 0.9-1.3 m in front: the widest spread is front to back, as in a Vicon
    /// upper-body trial.
    fn seated_reaching_y_up() -> Vec<(&'static str, Vec3)> {
        let mut points = vec![
            ("asis_l", Vec3::new(120.0, 190.0, 60.0)),
            ("asis_r", Vec3::new(-120.0, 180.0, 60.0)),
            ("psis_l", Vec3::new(50.0, 220.0, -110.0)),
            ("psis_r", Vec3::new(-50.0, 220.0, -110.0)),
            ("t10", Vec3::new(0.0, 480.0, -130.0)),
            ("xiph", Vec3::new(0.0, 430.0, 90.0)),
            ("t1", Vec3::new(0.0, 610.0, -100.0)),
            ("ster", Vec3::new(0.0, 600.0, 60.0)),
            ("clav_l", Vec3::new(90.0, 650.0, 40.0)),
            ("clav_r", Vec3::new(-90.0, 650.0, 40.0)),
            ("acro", Vec3::new(-190.0, 640.0, 0.0)),
            ("delt", Vec3::new(-220.0, 510.0, 40.0)),
            ("epic_l", Vec3::new(-250.0, 350.0, 200.0)),
            ("epic_m", Vec3::new(-190.0, 320.0, 210.0)),
            ("styl_r", Vec3::new(-260.0, 100.0, 380.0)),
            ("styl_u", Vec3::new(-200.0, 80.0, 380.0)),
            ("index", Vec3::new(-240.0, 60.0, 470.0)),
        ];
        for (i, name) in ["box_1", "box_2", "box_3", "box_4", "box_5", "box_6"]
            .into_iter()
            .enumerate()
        {
            let (x, z) = (
                -300.0 + 300.0 * (i % 3) as f32,
                900.0 + 400.0 * (i / 3) as f32,
            );
            points.push((name, Vec3::new(x, 700.0 + 5.0 * i as f32, z)));
        }
        points
    }

    fn recording_of(
        body: &[(&'static str, Vec3)],
        up: UpAxis,
        frames: usize,
        offset: Vec3,
    ) -> Recording {
        let r = into_file(up);
        let mut positions = Vec::new();
        for f in 0..frames {
            let sway = Vec3::new(
                30.0 * (f as f32 * 0.1).sin(),
                0.0,
                20.0 * (f as f32 * 0.07).cos(),
            );
            positions.extend(body.iter().map(|(_, p)| r * (*p + sway) + offset));
        }
        Recording::new(
            Hz(100.0),
            body.iter().map(|(l, _)| l.to_string()).collect(),
            positions,
            SourceMeta::new(Format::C3d),
        )
        .unwrap()
    }

    const ALL_UPS: [&str; 6] = ["x", "y", "z", "-x", "-y", "-z"];

    #[test]
    fn head_above_feet_finds_every_orientation() {
        for text in ALL_UPS {
            let up: UpAxis = text.parse().unwrap();
            let rec = recording(up, 50, Vec3::new(-3000.0, 500.0, 2000.0));
            let resolved = set().resolve(rec.labels()).unwrap();
            let found = detect_up(&rec, &resolved, FrameSpan::new(Frame(0), Frame(20))).unwrap();
            assert_eq!(found.up, up, "{text}: {}", found.describe());
            assert_eq!(found.rule, UpRule::HeadAboveFeet { standing: true });
            assert_eq!(found.frames, 20);
            assert!(
                (found.height_mm - 1567.0).abs() < 2.0,
                "{}",
                found.height_mm
            );
            assert!(found.alignment > 0.99);
        }
    }

    #[test]
    fn a_standing_pose_without_head_or_feet_falls_back_to_the_whole_take() {
        let up = UpAxis {
            axis: Axis::Z,
            positive: false,
        };
        let mut rec = recording(up, 40, Vec3::ZERO);
        let feet = [
            rec.marker_index("l_foot").unwrap(),
            rec.marker_index("r_foot").unwrap(),
        ];
        for m in feet {
            let mut t = rec.trajectory(m);
            t[..10].fill(Vec3::NAN);
            rec.set_trajectory(m, &t);
        }
        let resolved = set().resolve(rec.labels()).unwrap();
        let found = detect_up(&rec, &resolved, FrameSpan::new(Frame(0), Frame(10))).unwrap();
        assert_eq!(found.up, up);
        assert_eq!(found.rule, UpRule::HeadAboveFeet { standing: false });
        assert_eq!(found.frames, 30);
        // A standing span past the end is clamped, not an error.
        let found = detect_up(&rec, &resolved, FrameSpan::new(Frame(100), Frame(200))).unwrap();
        assert_eq!(found.up, up);
    }

    #[test]
    fn a_lying_or_tiny_body_is_refused() {
        let resolved_for = |rec: &Recording| set().resolve(rec.labels()).unwrap();
        // Lying at 45 degrees between y and z.
        let tilt = Mat3::from_rotation_x(std::f32::consts::FRAC_PI_4);
        let body = body_y_up();
        let rec = Recording::new(
            Hz(100.0),
            body.iter().map(|(l, _)| l.to_string()).collect(),
            body.iter().map(|(_, p)| tilt * *p).collect(),
            SourceMeta::new(Format::C3d),
        )
        .unwrap();
        let err = detect_up(
            &rec,
            &resolved_for(&rec),
            FrameSpan::new(Frame(0), Frame(1)),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("deg away from every axis") && err.contains("--up"),
            "{err}"
        );
        // A body in metres read as millimetres: 1.6 "mm" tall.
        let rec = Recording::new(
            Hz(100.0),
            body.iter().map(|(l, _)| l.to_string()).collect(),
            body.iter().map(|(_, p)| *p / 1000.0).collect(),
            SourceMeta::new(Format::C3d),
        )
        .unwrap();
        let err = detect_up(
            &rec,
            &resolved_for(&rec),
            FrameSpan::new(Frame(0), Frame(1)),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("only 2 mm"), "{err}");
        // No head at all.
        let mut rec = recording(UpAxis::Y, 5, Vec3::ZERO);
        for label in ["head_l", "head_r", "head_t"] {
            let m = rec.marker_index(label).unwrap();
            rec.set_trajectory(m, &[Vec3::NAN; 5]);
        }
        let err = detect_up(
            &rec,
            &resolved_for(&rec),
            FrameSpan::new(Frame(0), Frame(5)),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("no frame shows both the head and the feet"),
            "{err}"
        );
    }

    #[test]
    fn label_free_rule_finds_every_orientation_with_the_floor_at_the_origin() {
        for text in ALL_UPS {
            let up: UpAxis = text.parse().unwrap();
            // Floor at the origin; the dancer stands away from the room's centre.
            let floor_offset = into_file(up) * Vec3::new(800.0, 0.0, -1200.0);
            let found = detect_up_label_free(&recording(up, 30, floor_offset)).unwrap();
            assert_eq!(found.up, up, "{text}: {}", found.describe());
            assert_eq!(found.rule, UpRule::FloorAtOrigin);
            assert!(found.alignment > 2.0);
        }
    }

    #[test]
    fn label_free_rule_finds_a_seated_subject_whose_widest_spread_is_horizontal() {
        let body = seated_reaching_y_up();
        for text in ALL_UPS {
            let up: UpAxis = text.parse().unwrap();
            // The floor at the origin; horizontally the subject sits far from it.
            let offset = into_file(up) * Vec3::new(800.0, 0.0, -2000.0);
            let rec = recording_of(&body, up, 30, offset);
            let found = detect_up_label_free(&rec).unwrap();
            assert_eq!(found.up, up, "{text}: {}", found.describe());
            assert_eq!(found.rule, UpRule::FloorAtOrigin);
            // The largest-spread rule alone would pick the front-back axis.
            assert!(found.alignment < 1.0, "{}", found.describe());
        }
    }

    #[test]
    fn label_free_rule_floor_must_not_be_passed_through() {
        // The same standing body, sunk 200 mm below the origin's level along its up
        // axis: no axis has a floor, so the largest spread decides, from the side
        // most markers lie on.
        for text in ALL_UPS {
            let up: UpAxis = text.parse().unwrap();
            let sunk = into_file(up) * Vec3::new(0.0, -200.0, 0.0);
            let found = detect_up_label_free(&recording(up, 30, sunk)).unwrap();
            assert_eq!(found.up, up, "{text}: {}", found.describe());
            assert!(
                matches!(found.rule, UpRule::MarkerSpread { .. }),
                "{}",
                found.describe()
            );
        }
    }

    #[test]
    fn label_free_rule_without_a_floor_uses_where_most_markers_are() {
        for text in ALL_UPS {
            let up: UpAxis = text.parse().unwrap();
            // The origin at the body's middle height: no floor to go by.
            let centred = into_file(up) * Vec3::new(0.0, -840.0, 0.0);
            let found = detect_up_label_free(&recording(up, 30, centred)).unwrap();
            assert_eq!(found.up, up, "{text}: {}", found.describe());
            assert_eq!(found.rule, UpRule::MarkerSpread { offset: false });
        }
    }

    #[test]
    fn label_free_rule_needs_markers() {
        let rec = Recording::new(
            Hz(10.0),
            vec!["a".into(), "b".into()],
            vec![Vec3::ZERO, Vec3::Y],
            SourceMeta::new(Format::Trc),
        )
        .unwrap();
        let err = detect_up_label_free(&rec).unwrap_err().to_string();
        assert!(err.contains("no frame shows 3 markers"), "{err}");
    }

    #[test]
    fn description_names_the_axis_and_the_rule() {
        let rec = recording(UpAxis::Z, 10, Vec3::ZERO);
        let resolved = set().resolve(rec.labels()).unwrap();
        let text = detect_up(&rec, &resolved, FrameSpan::new(Frame(0), Frame(10)))
            .unwrap()
            .describe();
        assert!(
            text.starts_with("+z (head 1567 mm above the feet"),
            "{text}"
        );
        assert!(text.contains("standing pose, 10 frames"), "{text}");
    }
}
