//! The paper's literal criterion (METHOD.md section 3): for a candidate start t, the
//! student's markers of interest from t on are put in anchored coordinates (the body
//! transform of frame t applied to every later frame) and DP-matched, from t, against
//! the teacher's furi anchored at its own start; the evaluation value is the best
//! cost over the ends. Evaluated on candidate starts around the first-pass match only
//! (a full search would repeat a whole DTW for every frame).

use crate::body::body_frame::BodyMotion;
use crate::units::{Frame, FrameSpan};
use rayon::prelude::*;

/// The markers of interest.
pub use crate::body::body_frame::ANCHORED_ROLES as MARKERS;

/// The anchored series of the markers of interest over `frames`, anchored at
/// `anchor`, scaled by `scale`, row-major (3 values per marker). None when the
/// anchor frame has no body frame.
pub(crate) fn anchored_series(
    body: &BodyMotion,
    anchor: Frame,
    frames: FrameSpan,
    scale: f32,
) -> Option<Vec<f32>> {
    let coords = body.anchored(anchor, frames)?;
    let mut out = Vec::with_capacity(coords.len() * MARKERS.len() * 3);
    let mut last = vec![0.0f32; MARKERS.len() * 3];
    for row in coords {
        for (m, pos) in row.iter().enumerate() {
            let p = pos.0 * scale;
            // A missing sample repeats the last seen one, so that it adds no cost spike.
            if p.is_finite() {
                last[m * 3..m * 3 + 3].copy_from_slice(&p.to_array());
            }
        }
        out.extend_from_slice(&last);
    }
    Some(out)
}

/// Closed-begin, open-end DTW of `segment` (which starts at the candidate start)
/// against the whole `reference`, with the kernel's step pattern: the best
/// normalised cost over the ends and the end offset.
pub(crate) fn open_end_cost(
    segment: &[f32],
    reference: &[f32],
    dims: usize,
) -> Option<(f32, usize)> {
    let (n, m) = (segment.len() / dims, reference.len() / dims);
    if n == 0 || m == 0 {
        return None;
    }
    let d = |i: usize, j: usize| -> f32 {
        segment[i * dims..(i + 1) * dims]
            .iter()
            .zip(&reference[j * dims..(j + 1) * dims])
            .map(|(a, b)| (a - b) * (a - b))
            .sum()
    };
    let inf = f32::INFINITY;
    let (mut prev2, mut prev, mut cur) = (vec![inf; m], vec![inf; m], vec![inf; m]);
    let mut local_prev = vec![inf; m];
    let mut local_cur = vec![inf; m];
    let mut best: Option<(f32, usize)> = None;
    for i in 0..n {
        for (j, l) in local_cur.iter_mut().enumerate() {
            *l = d(i, j);
        }
        for j in 0..m {
            let dd = local_cur[j];
            let mut v = inf;
            if i == 0 && j == 0 {
                v = 2.0 * dd;
            }
            if i >= 1 && j >= 1 {
                v = v.min(prev[j - 1] + 2.0 * dd);
            }
            if i >= 2 && j >= 1 {
                v = v.min(prev2[j - 1] + 2.0 * local_prev[j] + dd);
            }
            if i >= 1 && j >= 2 {
                v = v.min(prev[j - 2] + 2.0 * local_cur[j - 1] + dd);
            }
            cur[j] = v;
        }
        let norm = cur[m - 1] / (i + 1 + m) as f32;
        if norm.is_finite() && best.is_none_or(|(b, _)| norm < b) {
            best = Some((norm, i));
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
        std::mem::swap(&mut local_prev, &mut local_cur);
    }
    best
}

/// The best candidate start in `starts` by the anchored criterion: (start, end,
/// cost), frames of the session (end inclusive).
pub fn best_start(
    session: &BodyMotion,
    starts: std::ops::Range<usize>,
    reference: &[f32],
    reference_frames: usize,
    scale: f32,
) -> Option<(usize, usize, f32)> {
    let dims = MARKERS.len() * 3;
    let n = session.frame_count();
    starts
        .into_par_iter()
        .filter_map(|t| {
            let end = (t + 2 * reference_frames).min(n);
            let segment = anchored_series(
                session,
                Frame(t),
                FrameSpan::new(Frame(t), Frame(end)),
                scale,
            )?;
            let (cost, offset) = open_end_cost(&segment, reference, dims)?;
            Some((t, t + offset, cost))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_end_finds_where_the_reference_ends() {
        let reference: Vec<f32> = (0..10).map(|i| i as f32).collect();
        let mut segment = reference.clone();
        segment.extend((0..10).map(|i| 100.0 + i as f32));
        let (cost, end) = open_end_cost(&segment, &reference, 1).unwrap();
        assert_eq!(cost, 0.0);
        assert_eq!(end, 9);
    }
}
