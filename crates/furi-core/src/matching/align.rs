//! The full alignment of one found furi with its reference: closed-begin,
//! closed-end DTW with the kernel's step pattern, keeping the warping path (one byte
//! per cell) for the comparison along it.

use super::kernel::{Reference, Series, squared_distances};

/// A warping path: pairs (session frame offset, reference frame), both increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    pub path: Vec<(usize, usize)>,
    /// Accumulated cost divided by the path weight n + M.
    pub cost: f32,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Step {
    None,
    Diagonal,
    LongSession,
    LongReference,
    Session,
    Reference,
}

/// Aligns all of `segment` with all of `reference`. With the slope-limited pattern
/// when the lengths allow it (ratio within 1/2..2), otherwise with the unconstrained
/// symmetric pattern. None when either is empty.
pub(crate) fn align(segment: Series<'_>, reference: Series<'_>) -> Option<Alignment> {
    let (n, m) = (segment.frames(), reference.frames());
    if n == 0 || m == 0 || segment.dims != reference.dims {
        return None;
    }
    let slope_limited = n - 1 <= 2 * (m - 1) && m - 1 <= 2 * (n - 1);
    let by_dim = Reference::new(reference);
    let mut steps = vec![Step::None; n * m];
    let inf = f32::INFINITY;
    let mut prev2 = vec![inf; m];
    let mut prev = vec![inf; m];
    let mut cur = vec![inf; m];
    let mut local_prev = vec![inf; m];
    let mut local_cur = vec![inf; m];
    for i in 0..n {
        squared_distances(&by_dim, segment.row(i), &mut local_cur);
        for j in 0..m {
            let d = local_cur[j];
            let mut best = inf;
            let mut step = Step::None;
            let mut offer = |value: f32, s: Step| {
                if value < best {
                    best = value;
                    step = s;
                }
            };
            if i == 0 && j == 0 {
                offer(2.0 * d, Step::Diagonal);
            }
            if i >= 1 && j >= 1 {
                offer(prev[j - 1] + 2.0 * d, Step::Diagonal);
            }
            if slope_limited {
                if i >= 2 && j >= 1 {
                    offer(prev2[j - 1] + 2.0 * local_prev[j] + d, Step::LongSession);
                }
                if i >= 1 && j >= 2 {
                    offer(
                        prev[j - 2] + 2.0 * local_cur[j - 1] + d,
                        Step::LongReference,
                    );
                }
            } else {
                if i >= 1 {
                    offer(prev[j] + d, Step::Session);
                }
                if j >= 1 {
                    offer(cur[j - 1] + d, Step::Reference);
                }
            }
            cur[j] = best;
            steps[i * m + j] = step;
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
        std::mem::swap(&mut local_prev, &mut local_cur);
    }
    let total = prev[m - 1];
    if !total.is_finite() {
        return None;
    }
    let mut path = Vec::with_capacity(n + m);
    let (mut i, mut j) = (n - 1, m - 1);
    loop {
        path.push((i, j));
        match steps[i * m + j] {
            Step::Diagonal if i == 0 && j == 0 => break,
            Step::Diagonal => {
                i -= 1;
                j -= 1;
            }
            Step::LongSession => {
                path.push((i - 1, j));
                i -= 2;
                j -= 1;
            }
            Step::LongReference => {
                path.push((i, j - 1));
                i -= 1;
                j -= 2;
            }
            Step::Session => i -= 1,
            Step::Reference => j -= 1,
            Step::None => return None,
        }
    }
    path.reverse();
    Some(Alignment {
        path,
        cost: total / (n + m) as f32,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_series_align_on_the_diagonal() {
        let a: Vec<f32> = (0..20).map(|i| (i as f32 * 0.3).sin()).collect();
        let al = align(Series::new(&a, 1), Series::new(&a, 1)).unwrap();
        // The dot-product form of the local cost leaves rounding residues of about
        // 2^-24 of the squared values, not exact zeros.
        assert!(al.cost < 1e-6, "{}", al.cost);
        assert_eq!(al.path, (0..20).map(|i| (i, i)).collect::<Vec<_>>());
    }

    #[test]
    fn a_doubled_series_maps_two_frames_to_one() {
        let r: Vec<f32> = (0..15).map(|i| (i as f32 * 0.4).sin()).collect();
        let s: Vec<f32> = r.iter().flat_map(|v| [*v, *v]).collect();
        let al = align(Series::new(&s, 1), Series::new(&r, 1)).unwrap();
        assert!(al.cost < 1e-3, "{}", al.cost);
        assert_eq!(al.path.first(), Some(&(0, 0)));
        assert_eq!(al.path.last(), Some(&(29, 14)));
        for w in al.path.windows(2) {
            assert!(w[1].0 >= w[0].0 && w[1].1 >= w[0].1 && w[1] != w[0]);
        }
    }

    #[test]
    fn very_different_lengths_still_align() {
        let r: Vec<f32> = (0..5).map(|i| i as f32).collect();
        let s: Vec<f32> = (0..40).map(|i| i as f32 / 8.0).collect();
        let al = align(Series::new(&s, 1), Series::new(&r, 1)).unwrap();
        assert_eq!(al.path.last(), Some(&(39, 4)));
    }
}
