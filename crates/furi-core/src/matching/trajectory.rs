//! Places a boundary by the pose trajectory: the teacher's poses from her boundary
//! inwards, slid rigidly along the student's.
//!
//! The movement profile ([`super::boundary`]) needs the speeds to change near the
//! boundary. Where the dancer moves slowly and evenly through it (a phrase cut out
//! of continuous motion at a speed minimum), the profile fits almost as well a
//! quarter second either way, and the pass ([`super::pass`]) finds no sharp minimum
//! of the distance to one pose. The way through the poses still says where she is:
//! a whole template of poses matches in one place only, so long as she moves at all.
//! Poses trade the size of a movement for its timing as speeds do not (a student who
//! moves less far fits best a little early or late), so this decides only where the
//! profile could not.

use super::boundary::{Edge, Profile, Search, sample, tempos_around};

/// The profile cannot decide when its best place more than
/// [`super::boundary::RIVAL_S`] away fits less than this many times worse again
/// (margin = rival / best - 1), and the pose may move the boundary only to where
/// the profile fits no worse than that either. Chosen on the large dev split (`furi
/// make-corpus --split dev --stories 20 --real-cases 10`, 1,108 boundaries): any
/// margin from 0.5 to 1.5 did about as well (boundaries more than 0.25 s off: 12
/// before, 7 with the pose deciding); never on the test split.
pub const UNDECIDED_MARGIN: f64 = 1.0;

/// The pose decides wholly below [`UNDECIDED_MARGIN`] less this, not at all above
/// it plus this, and in between by a share that falls evenly with the margin; so
/// too for how much worse the profile fits at the pose's place (up to `1 +
/// UNDECIDED_MARGIN` times its best, either side by this). A margin or a fit that
/// crosses the limit as the same take is played slower or faster then moves the
/// boundary by a little, not by the whole way between the two places (a large dev
/// synthetic take at 1.25x moved 0.22 s, now 0.09 s). The band spans the margins
/// that did about as well (above); the fit's takes the same width, not tuned.
pub const UNDECIDED_BAND: f64 = 0.5;

/// How much the pose's place counts against the movement profile's, 0-1
/// ([`UNDECIDED_BAND`]): by the profile's `margin` there and by `worse`, how many
/// times the profile's best cost it costs at the pose's place.
pub fn pose_share(margin: f64, worse: f64) -> f64 {
    let falling = |x: f64, limit: f64| {
        ((limit + UNDECIDED_BAND - x) / (2.0 * UNDECIDED_BAND)).clamp(0.0, 1.0)
    };
    let share = falling(margin, UNDECIDED_MARGIN) * falling(worse, 1.0 + UNDECIDED_MARGIN);
    if share.is_nan() { 0.0 } else { share }
}

/// The two pose trajectories.
#[derive(Clone, Copy, Debug)]
pub struct Poses<'a> {
    /// The student's features, pose dimensions first.
    pub student: Profile<'a>,
    /// The teacher's features from her boundary inwards, over the template.
    pub template: Profile<'a>,
    /// How many of the first dimensions of each row are the pose.
    pub dims: usize,
    /// A fixed posture offset per pose dimension, or None to take the mean
    /// difference over the template at each place tried.
    pub posture: Option<&'a [f64]>,
}

/// How badly the poses fit with the template's boundary at session frame `at`, at
/// `tempo` session frames per teacher frame: the summed squared distance between the
/// student's poses and the teacher's, less their mean difference (a posture offset
/// of another body or marker placement shifts every pose alike) or the fixed offset
/// given ([`Poses::posture`]), over how far the teacher's poses spread about their
/// mean (so 1 is as far off as the template's own movement; `mean` is the
/// template's mean pose, [`mean_pose`]). Samples filled over missing markers are
/// left out; None if the template leaves the session or less than half of it was
/// seen.
fn misfit(poses: &Poses<'_>, mean: &[f64], edge: Edge, at: f64, tempo: f64) -> Option<f64> {
    let dims = poses.dims;
    let template = poses.template.series;
    let frames = template.frames();
    let pose_bits = if dims >= 64 {
        u64::MAX
    } else {
        (1u64 << dims) - 1
    };
    // The student's poses less the teacher's, per template row seen; their mean is
    // a posture offset (another body, markers placed otherwise), not a misfit.
    let mut row = vec![0.0f32; poses.student.series.dims];
    let mut differences: Vec<f64> = Vec::with_capacity(frames * dims);
    let mut spread = 0.0f64;
    for j in 0..frames {
        let filled = sample(
            &poses.student,
            at + edge.inwards() * j as f64 * tempo,
            &mut row,
        )? | poses.template.filled_at(j);
        if filled & pose_bits != 0 {
            continue;
        }
        for (d, t) in template.row(j)[..dims].iter().enumerate() {
            differences.push(f64::from(row[d]) - f64::from(*t));
            spread += (f64::from(*t) - mean[d]).powi(2);
        }
    }
    let seen = differences.len() / dims.max(1);
    let mut offset = vec![0.0f64; dims];
    if let Some(fixed) = poses.posture {
        offset.copy_from_slice(fixed);
    } else {
        for (k, difference) in differences.iter().enumerate() {
            offset[k % dims] += difference / seen.max(1) as f64;
        }
    }
    let miss: f64 = differences
        .iter()
        .enumerate()
        .map(|(k, difference)| (difference - offset[k % dims]).powi(2))
        .sum();
    if seen * 2 < frames || spread <= f64::EPSILON {
        return None;
    }
    Some(miss / spread)
}

/// The template's mean pose over all its rows: the same at every offset tried.
fn mean_pose(poses: &Poses<'_>) -> Vec<f64> {
    let template = poses.template.series;
    let frames = template.frames();
    let mut mean = vec![0.0f64; poses.dims];
    for j in 0..frames {
        for (m, t) in mean.iter_mut().zip(template.row(j)) {
            *m += f64::from(*t) / frames as f64;
        }
    }
    mean
}

/// The boundary (session frames, fractional) where the teacher's poses fit the
/// student's best: every offset within the window around the first pass's guess,
/// each at the best of the tempos around the furi's, then the best of them along the
/// valley of offset and tempo ([`valley`]).
/// None where no offset could be judged.
pub fn place(poses: &Poses<'_>, edge: Edge, search: Search) -> Option<f64> {
    if poses.template.series.frames() < 2 || poses.dims == 0 || search.tempo <= 0.0 {
        return None;
    }
    let mean = mean_pose(poses);
    let mut best: Option<(i64, f64, f64)> = None;
    for x in search.offsets() {
        for tempo in tempos_around(search.tempo) {
            if let Some(cost) =
                misfit(poses, &mean, edge, x as f64, tempo).filter(|c| c.is_finite())
                && best.is_none_or(|(_, _, b)| cost < b)
            {
                best = Some((x, tempo, cost));
            }
        }
    }
    // Along the valley of offset and tempo to its floor, as the movement profile's:
    // a tempo a step off moves the best offset with it, and would not scale with
    // the take's.
    let floor = search.floor_from(&|x, tempo| misfit(poses, &mean, edge, x, tempo), best?);
    Some(floor.offset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matching::kernel::Series;
    use crate::units::Hz;

    /// One pose dimension that moves evenly (no speed change at all) along a curve
    /// that never comes back: x(t) = sin(t / 40) + t / 100.
    fn even_movement(frames: usize, from: f64, speed: f64) -> Vec<f32> {
        (0..frames)
            .map(|i| {
                let t = from + i as f64 * speed;
                ((t / 40.0).sin() + t / 100.0) as f32
            })
            .collect()
    }

    fn along<'a>(student: &'a [f32], template: &'a [f32]) -> Poses<'a> {
        Poses {
            student: Profile {
                series: Series::new(student, 1),
                filled: &[],
            },
            template: Profile {
                series: Series::new(template, 1),
                filled: &[],
            },
            dims: 1,
            posture: None,
        }
    }

    fn around(guess: f64, tempo: f64, window: usize) -> Search {
        Search {
            guess,
            tempo,
            window,
            rival_frames: 10.0,
            rate: Hz(100.0),
        }
    }

    #[test]
    fn the_pose_counts_less_as_the_profile_decides_more() {
        // Wholly inside the band's low side, half at the limits, none beyond.
        assert_eq!(pose_share(0.0, 1.0), 1.0);
        assert_eq!(pose_share(UNDECIDED_MARGIN, 1.0), 0.5);
        assert_eq!(pose_share(UNDECIDED_MARGIN + UNDECIDED_BAND, 1.0), 0.0);
        assert_eq!(pose_share(0.0, 1.0 + UNDECIDED_MARGIN), 0.5);
        assert_eq!(
            pose_share(0.0, 1.0 + UNDECIDED_MARGIN + UNDECIDED_BAND),
            0.0
        );
        assert_eq!(pose_share(f64::NAN, 1.0), 0.0);
        // No step anywhere: a hundredth more of margin moves the share by no more
        // than a hundredth over the band's width.
        for i in 0..300 {
            let m = f64::from(i) / 100.0;
            for worse in [1.0, 1.8, 2.2] {
                let step = (pose_share(m + 0.01, worse) - pose_share(m, worse)).abs();
                assert!(step <= 0.01 / (2.0 * UNDECIDED_BAND) + 1e-12, "{m} {worse}");
            }
        }
    }

    #[test]
    fn even_movement_is_placed_where_the_poses_match() {
        // The student is the teacher's movement from frame 0 at 0.8 of her speed;
        // the teacher's furi starts at her frame 120, the student's at 150.
        let student = even_movement(400, 0.0, 0.8);
        let template = even_movement(60, 120.0, 1.0);
        let at = place(
            &along(&student, &template),
            Edge::Start,
            around(170.0, 1.25, 40),
        )
        .unwrap();
        assert!((at - 150.0).abs() < 0.5, "{at}");
    }

    #[test]
    fn a_posture_offset_does_not_move_the_boundary() {
        let student: Vec<f32> = even_movement(400, 0.0, 1.0)
            .iter()
            .map(|v| v + 0.3)
            .collect();
        let template = even_movement(60, 200.0, 1.0);
        let at = place(
            &along(&student, &template),
            Edge::Start,
            around(190.0, 1.0, 30),
        )
        .unwrap();
        assert!((at - 200.0).abs() < 0.5, "{at}");
    }

    #[test]
    fn a_fixed_offset_keeps_a_slow_even_drift_from_sliding_the_template() {
        // Where the pose drifts slowly and evenly, a template slid along it differs
        // from it by nearly a constant, which a mean difference takes up: it fits
        // as well anywhere. With the offset fixed (here none: the student is the
        // teacher's take, less a small jitter of hers) the place is found. Her furi
        // starts at frame 200.
        let student: Vec<f32> = (0..400).map(|i| (f64::from(i) / 100.0) as f32).collect();
        let template: Vec<f32> = (0..60)
            .map(|i| ((200.0 + f64::from(i)) / 100.0 + 1e-3 * (1.7 * f64::from(i)).sin()) as f32)
            .collect();
        let free = along(&student, &template);
        let fixed = Poses {
            posture: Some(&[0.0]),
            ..free
        };
        let at = place(&fixed, Edge::Start, around(215.0, 1.0, 30)).unwrap();
        assert!((at - 200.0).abs() < 0.5, "{at}");
        let slid = place(&free, Edge::Start, around(215.0, 1.0, 30)).unwrap();
        assert!(
            (slid - 200.0).abs() > 2.0,
            "the mean difference found {slid}"
        );
    }
}
