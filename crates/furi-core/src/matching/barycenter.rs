//! A DTW barycenter (DBA, Petitjean et al. 2011) of several takes' features: starting
//! from the first take, each iteration aligns every take onto the current average
//! and replaces each average frame by the mean of the take frames paired with it.
//! The average keeps the first take's length, so that it stands for the first take in
//! matching without changing the reference's frame count.

use super::align;
use crate::body::features::Features;

/// Iterations: with three takes a few percent of a furi apart the average moves
/// little after the second.
pub const DBA_ITERATIONS: usize = 4;

/// The barycenter of `takes` (the first the initial average), all at one rate and
/// with the same dimensions; the first take itself when there is nothing to average.
pub fn barycenter(takes: &[&Features]) -> Option<Features> {
    let first = *takes.first()?;
    let dims = first.dims;
    if takes.iter().any(|t| t.dims != dims || t.frames() < 2) || dims == 0 {
        return Some(first.clone());
    }
    let mut average = first.clone();
    average.filled = Vec::new();
    for _ in 0..DBA_ITERATIONS {
        let n = average.frames();
        let mut sum = vec![0.0f64; n * dims];
        let mut count = vec![0usize; n];
        for take in takes {
            let alignment = align::align(take.series(), average.series())?;
            for &(i, j) in &alignment.path {
                for (s, v) in sum[j * dims..(j + 1) * dims].iter_mut().zip(take.row(i)) {
                    *s += f64::from(*v);
                }
                count[j] += 1;
            }
        }
        for j in 0..n {
            if count[j] == 0 {
                continue;
            }
            for d in 0..dims {
                average.data[j * dims + d] = (sum[j * dims + d] / count[j] as f64) as f32;
            }
        }
    }
    Some(average)
}
